<?xml version="1.0"?>
<!-- Prismatic parallel gripper whose right finger mimics the left (multiplier -1 along the same
     axis), authored by GeoMatch Studio for testing mimic joints. One actuated joint; a positive
     value OPENS the jaws: 4 mm between the fingers at 0, 84 mm at 0.04 m.
     Hand base frame: palm centre top, approach +z, jaws close along x. Metres, radians. -->
<robot name="mimic_slider">
  <material name="palm_grey"><color rgba="0.55 0.57 0.6 1"/></material>
  <material name="finger_orange"><color rgba="0.85 0.5 0.2 1"/></material>

  <link name="palm">
    <visual>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <geometry><box size="0.10 0.03 0.02"/></geometry>
      <material name="palm_grey"/>
    </visual>
  </link>

  <link name="left_finger">
    <visual>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><box size="0.01 0.025 0.06"/></geometry>
      <material name="finger_orange"/>
    </visual>
  </link>
  <joint name="left_finger_joint" type="prismatic">
    <parent link="palm"/>
    <child link="left_finger"/>
    <origin xyz="-0.007 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0" upper="0.04" effort="50" velocity="0.2"/>
  </joint>

  <link name="right_finger">
    <visual>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.005" length="0.06"/></geometry>
      <material name="finger_orange"/>
    </visual>
  </link>
  <joint name="right_finger_joint" type="prismatic">
    <parent link="palm"/>
    <child link="right_finger"/>
    <origin xyz="0.007 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.04" upper="0" effort="50" velocity="0.2"/>
    <mimic joint="left_finger_joint" multiplier="-1" offset="0"/>
  </joint>
</robot>
