<?xml version="1.0"?>
<!-- Parallel-jaw two-finger gripper, authored by GeoMatch Studio. Hand base frame: palm centre,
     approach direction +z, fingers close along x. Units: metres, radians. -->
<robot name="gripper2">
  <material name="palm_grey"><color rgba="0.55 0.57 0.6 1"/></material>
  <material name="finger_blue"><color rgba="0.25 0.45 0.8 1"/></material>

  <link name="palm">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.10 0.03 0.02"/></geometry>
      <material name="palm_grey"/>
    </visual>
  </link>

  <link name="left_finger">
    <visual>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><box size="0.01 0.025 0.06"/></geometry>
      <material name="finger_blue"/>
    </visual>
  </link>
  <joint name="left_finger_joint" type="prismatic">
    <parent link="palm"/>
    <child link="left_finger"/>
    <origin xyz="-0.045 0 0.01" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.04" effort="50" velocity="0.2"/>
  </joint>

  <link name="right_finger">
    <visual>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><box size="0.01 0.025 0.06"/></geometry>
      <material name="finger_blue"/>
    </visual>
  </link>
  <joint name="right_finger_joint" type="prismatic">
    <parent link="palm"/>
    <child link="right_finger"/>
    <origin xyz="0.045 0 0.01" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0" upper="0.04" effort="50" velocity="0.2"/>
  </joint>
</robot>
