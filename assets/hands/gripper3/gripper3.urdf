<?xml version="1.0"?>
<!-- Three-finger gripper, authored by GeoMatch Studio. Hand base frame: palm centre, approach
     direction +z; fingers a, b, c stand 120 deg apart and flex towards the palm axis.
     Units: metres, radians. -->
<robot name="gripper3">
  <material name="palm_grey"><color rgba="0.55 0.57 0.6 1"/></material>
  <material name="finger_orange"><color rgba="0.9 0.55 0.2 1"/></material>

  <link name="palm">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.02"/></geometry>
      <material name="palm_grey"/>
    </visual>
  </link>
  <link name="a_proximal">
    <visual>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.015 0.02 0.05"/></geometry>
      <material name="finger_orange"/>
    </visual>
  </link>
  <joint name="a_base_joint" type="revolute">
    <parent link="palm"/>
    <child link="a_proximal"/>
    <origin xyz="0.000000 0.055000 0.01" rpy="0 0 1.570796"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.3" upper="0.7" effort="10" velocity="1.0"/>
  </joint>
  <link name="a_distal">
    <visual>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.013 0.018 0.04"/></geometry>
      <material name="finger_orange"/>
    </visual>
  </link>
  <joint name="a_tip_joint" type="revolute">
    <parent link="a_proximal"/>
    <child link="a_distal"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.8" effort="10" velocity="1.0"/>
  </joint>
  <link name="b_proximal">
    <visual>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.015 0.02 0.05"/></geometry>
      <material name="finger_orange"/>
    </visual>
  </link>
  <joint name="b_base_joint" type="revolute">
    <parent link="palm"/>
    <child link="b_proximal"/>
    <origin xyz="-0.047631 -0.027500 0.01" rpy="0 0 3.665191"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.3" upper="0.7" effort="10" velocity="1.0"/>
  </joint>
  <link name="b_distal">
    <visual>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.013 0.018 0.04"/></geometry>
      <material name="finger_orange"/>
    </visual>
  </link>
  <joint name="b_tip_joint" type="revolute">
    <parent link="b_proximal"/>
    <child link="b_distal"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.8" effort="10" velocity="1.0"/>
  </joint>
  <link name="c_proximal">
    <visual>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.015 0.02 0.05"/></geometry>
      <material name="finger_orange"/>
    </visual>
  </link>
  <joint name="c_base_joint" type="revolute">
    <parent link="palm"/>
    <child link="c_proximal"/>
    <origin xyz="0.047631 -0.027500 0.01" rpy="0 0 5.759587"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.3" upper="0.7" effort="10" velocity="1.0"/>
  </joint>
  <link name="c_distal">
    <visual>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.013 0.018 0.04"/></geometry>
      <material name="finger_orange"/>
    </visual>
  </link>
  <joint name="c_tip_joint" type="revolute">
    <parent link="c_proximal"/>
    <child link="c_distal"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.8" effort="10" velocity="1.0"/>
  </joint>
</robot>
