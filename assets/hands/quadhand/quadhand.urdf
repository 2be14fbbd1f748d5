<?xml version="1.0"?>
<!-- Four-finger hand, authored by GeoMatch Studio for testing the self-collision matrix (issue 47).
     Two pairs of fingers face each other across the palm (a1, a2 at y = +3.5 cm; b1, b2 at -3.5 cm);
     each finger is a knuckle (base) link and a distal link, both flexing about x towards the
     palm's middle. The knuckles of neighbouring fingers are 26 mm wide on a 22 mm pitch, so they
     overlap by 4 mm at every pose, as housings drawn as one mesh often do in published hands: a
     pair MoveIt's Setup Assistant disables as "default". Positive angles close the hand.
     Hand base frame: palm centre, approach +z. Units: metres, radians. -->
<robot name="quadhand">
  <material name="palm_grey"><color rgba="0.55 0.57 0.6 1"/></material>
  <material name="finger_green"><color rgba="0.3 0.65 0.45 1"/></material>

  <link name="palm">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.06 0.09 0.02"/></geometry>
      <material name="palm_grey"/>
    </visual>
  </link>

  <link name="a1_knuckle">
    <visual>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <geometry><box size="0.026 0.018 0.045"/></geometry>
      <material name="finger_green"/>
    </visual>
  </link>
  <joint name="a1_base_joint" type="revolute">
    <parent link="palm"/>
    <child link="a1_knuckle"/>
    <origin xyz="-0.011 0.035 0.01" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="10" velocity="1.0"/>
  </joint>
  <link name="a1_distal">
    <visual>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.016 0.016 0.04"/></geometry>
      <material name="finger_green"/>
    </visual>
  </link>
  <joint name="a1_tip_joint" type="revolute">
    <parent link="a1_knuckle"/>
    <child link="a1_distal"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.3" upper="0.9" effort="10" velocity="1.0"/>
  </joint>

  <link name="a2_knuckle">
    <visual>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <geometry><box size="0.026 0.018 0.045"/></geometry>
      <material name="finger_green"/>
    </visual>
  </link>
  <joint name="a2_base_joint" type="revolute">
    <parent link="palm"/>
    <child link="a2_knuckle"/>
    <origin xyz="0.011 0.035 0.01" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="10" velocity="1.0"/>
  </joint>
  <link name="a2_distal">
    <visual>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.016 0.016 0.04"/></geometry>
      <material name="finger_green"/>
    </visual>
  </link>
  <joint name="a2_tip_joint" type="revolute">
    <parent link="a2_knuckle"/>
    <child link="a2_distal"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.3" upper="0.9" effort="10" velocity="1.0"/>
  </joint>

  <link name="b1_knuckle">
    <visual>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <geometry><box size="0.026 0.018 0.045"/></geometry>
      <material name="finger_green"/>
    </visual>
  </link>
  <joint name="b1_base_joint" type="revolute">
    <parent link="palm"/>
    <child link="b1_knuckle"/>
    <origin xyz="-0.011 -0.035 0.01" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="10" velocity="1.0"/>
  </joint>
  <link name="b1_distal">
    <visual>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.016 0.016 0.04"/></geometry>
      <material name="finger_green"/>
    </visual>
  </link>
  <joint name="b1_tip_joint" type="revolute">
    <parent link="b1_knuckle"/>
    <child link="b1_distal"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.3" upper="0.9" effort="10" velocity="1.0"/>
  </joint>

  <link name="b2_knuckle">
    <visual>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <geometry><box size="0.026 0.018 0.045"/></geometry>
      <material name="finger_green"/>
    </visual>
  </link>
  <joint name="b2_base_joint" type="revolute">
    <parent link="palm"/>
    <child link="b2_knuckle"/>
    <origin xyz="0.011 -0.035 0.01" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="10" velocity="1.0"/>
  </joint>
  <link name="b2_distal">
    <visual>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.016 0.016 0.04"/></geometry>
      <material name="finger_green"/>
    </visual>
  </link>
  <joint name="b2_tip_joint" type="revolute">
    <parent link="b2_knuckle"/>
    <child link="b2_distal"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.3" upper="0.9" effort="10" velocity="1.0"/>
  </joint>
</robot>
