<?xml version="1.0"?>
<!-- Four-bar parallel gripper, authored by GeoMatch Studio for testing mimic joints. One actuated
     joint (finger_joint); the other five are mimic joints, as in common parallel grippers:
     - the outer and inner knuckles of each side turn together (a parallelogram), so
     - the pads, hung from the outer knuckles by joints that turn back by the same angle, stay
       parallel while the jaws open;
     - right_inner_finger_joint mimics right_outer_knuckle_joint (a mimic of a mimic).
     A positive finger_joint angle OPENS the jaws: 2 mm between the pads at 0, 74 mm at 0.8 rad.
     Hand base frame: palm centre top, approach +z, jaws close along x. Metres, radians. -->
<robot name="fourbar_gripper">
  <material name="palm_grey"><color rgba="0.55 0.57 0.6 1"/></material>
  <material name="bar_blue"><color rgba="0.25 0.45 0.8 1"/></material>
  <material name="pad_dark"><color rgba="0.2 0.2 0.22 1"/></material>

  <link name="palm">
    <visual>
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <geometry><box size="0.07 0.03 0.03"/></geometry>
      <material name="palm_grey"/>
    </visual>
  </link>
  <link name="left_outer_knuckle">
    <visual>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.006 0.02 0.05"/></geometry>
      <material name="bar_blue"/>
    </visual>
  </link>
  <link name="left_inner_knuckle">
    <visual>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.004 0.02 0.05"/></geometry>
      <material name="bar_blue"/>
    </visual>
  </link>
  <link name="left_inner_finger">
    <visual>
      <geometry><mesh filename="meshes/pad.obj"/></geometry>
      <material name="pad_dark"/>
    </visual>
  </link>
  <joint name="finger_joint" type="revolute">
    <parent link="palm"/>
    <child link="left_outer_knuckle"/>
    <origin xyz="-0.02 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.8" effort="20" velocity="2"/>
  </joint>
  <joint name="left_inner_knuckle_joint" type="revolute">
    <parent link="palm"/>
    <child link="left_inner_knuckle"/>
    <origin xyz="-0.01 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.8" effort="20" velocity="2"/>
    <mimic joint="finger_joint" multiplier="1" offset="0"/>
  </joint>
  <joint name="left_inner_finger_joint" type="revolute">
    <parent link="left_outer_knuckle"/>
    <child link="left_inner_finger"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.8" upper="0" effort="20" velocity="2"/>
    <mimic joint="finger_joint" multiplier="-1" offset="0"/>
  </joint>
  <link name="right_outer_knuckle">
    <visual>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.006 0.02 0.05"/></geometry>
      <material name="bar_blue"/>
    </visual>
  </link>
  <link name="right_inner_knuckle">
    <visual>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.004 0.02 0.05"/></geometry>
      <material name="bar_blue"/>
    </visual>
  </link>
  <link name="right_inner_finger">
    <visual>
      <geometry><mesh filename="meshes/pad.obj"/></geometry>
      <material name="pad_dark"/>
    </visual>
  </link>
  <joint name="right_outer_knuckle_joint" type="revolute">
    <parent link="palm"/>
    <child link="right_outer_knuckle"/>
    <origin xyz="0.02 0 0" rpy="0 0 3.14159265359"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.8" effort="20" velocity="2"/>
    <mimic joint="finger_joint" multiplier="1" offset="0"/>
  </joint>
  <joint name="right_inner_knuckle_joint" type="revolute">
    <parent link="palm"/>
    <child link="right_inner_knuckle"/>
    <origin xyz="0.01 0 0" rpy="0 0 3.14159265359"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.8" effort="20" velocity="2"/>
    <mimic joint="finger_joint" multiplier="1" offset="0"/>
  </joint>
  <joint name="right_inner_finger_joint" type="revolute">
    <parent link="right_outer_knuckle"/>
    <child link="right_inner_finger"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.8" upper="0" effort="20" velocity="2"/>
    <mimic joint="right_outer_knuckle_joint" multiplier="-1" offset="0"/>
  </joint>
</robot>
