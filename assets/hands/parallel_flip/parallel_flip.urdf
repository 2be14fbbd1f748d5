<?xml version="1.0"?>
<!-- Parallel gripper whose mimic limits contradict its multiplier, authored by GeoMatch Studio for
     testing (issue 47), as some published gripper URDFs have them: the right jaw mimics the left
     with multiplier -1 along the same axis, so it moves over [-0.04, 0], but its limits say
     [0, 0.04]. Taken at their word the limits leave the actuated joint no range (only 0); its
     profile (assets/hand_profiles/parallel_flip.json) sets "mimic_limits": "follow". A positive
     value OPENS the jaws: 4 mm between the pads at 0, 84 mm at 0.04 m.
     Hand base frame: palm centre top, approach +z, jaws close along x. Metres, radians. -->
<robot name="parallel_flip">
  <material name="palm_grey"><color rgba="0.55 0.57 0.6 1"/></material>
  <material name="jaw_blue"><color rgba="0.25 0.45 0.8 1"/></material>

  <link name="palm">
    <visual>
      <origin xyz="0 0 -0.012" rpy="0 0 0"/>
      <geometry><box size="0.11 0.04 0.024"/></geometry>
      <material name="palm_grey"/>
    </visual>
  </link>

  <link name="left_jaw">
    <visual>
      <origin xyz="-0.006 0 0.03" rpy="0 0 0"/>
      <geometry><box size="0.008 0.03 0.06"/></geometry>
      <material name="jaw_blue"/>
    </visual>
    <visual>
      <origin xyz="0.0 0 0.048" rpy="0 0 0"/>
      <geometry><box size="0.004 0.024 0.022"/></geometry>
      <material name="jaw_blue"/>
    </visual>
  </link>
  <joint name="left_jaw_joint" type="prismatic">
    <parent link="palm"/>
    <child link="left_jaw"/>
    <origin xyz="-0.004 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0" upper="0.04" effort="50" velocity="0.2"/>
  </joint>

  <link name="right_jaw">
    <visual>
      <origin xyz="0.006 0 0.03" rpy="0 0 0"/>
      <geometry><box size="0.008 0.03 0.06"/></geometry>
      <material name="jaw_blue"/>
    </visual>
    <visual>
      <origin xyz="0.0 0 0.048" rpy="0 0 0"/>
      <geometry><box size="0.004 0.024 0.022"/></geometry>
      <material name="jaw_blue"/>
    </visual>
  </link>
  <joint name="right_jaw_joint" type="prismatic">
    <parent link="palm"/>
    <child link="right_jaw"/>
    <origin xyz="0.004 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0" upper="0.04" effort="50" velocity="0.2"/>
    <mimic joint="left_jaw_joint" multiplier="-1" offset="0"/>
  </joint>
</robot>
