<?xml version="1.0"?>
<!-- A small spatial chain for the importer's test (tests/test_urdf_import.py): a revolute
     joint about a skewed axis, a prismatic joint along another, a continuous joint about
     (1 1 1)/√3, rpy origins, non-principal inertias, a fixed link merged, damping. -->
<robot name="spatial_mix">
  <link name="world"/>
  <joint name="yaw" type="revolute">
    <parent link="world"/>
    <child link="turret"/>
    <origin xyz="0.01 0.02 0.1" rpy="0.1 -0.2 0.3"/>
    <axis xyz="0.6 0 0.8"/>
    <limit lower="-2" upper="2" effort="10" velocity="5"/>
    <dynamics damping="0.05"/>
  </joint>
  <link name="turret">
    <inertial>
      <origin xyz="0.02 -0.01 0.05" rpy="0.3 0.2 -0.1"/>
      <mass value="2.0"/>
      <inertia ixx="0.02" ixy="0.002" ixz="-0.001" iyy="0.03" iyz="0.0015" izz="0.025"/>
    </inertial>
    <visual><geometry><box size="0.1 0.1 0.1"/></geometry></visual>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="turret"/>
    <child link="carriage"/>
    <origin xyz="0.0 0.05 0.12" rpy="0 0.4 0"/>
    <axis xyz="1 0.5 0"/>
    <limit lower="-0.3" upper="0.3" effort="50" velocity="1"/>
    <dynamics damping="0.8" friction="0.2"/>
  </joint>
  <link name="carriage">
    <inertial>
      <origin xyz="0.03 0.0 0.0"/>
      <mass value="0.9"/>
      <inertia ixx="0.004" ixy="-0.0005" ixz="0.0003" iyy="0.006" iyz="0.0" izz="0.005"/>
    </inertial>
  </link>
  <joint name="bracket_joint" type="fixed">
    <parent link="carriage"/>
    <child link="bracket"/>
    <origin xyz="0.05 0 0.02" rpy="0.5 0 0.2"/>
  </joint>
  <link name="bracket">
    <inertial>
      <origin xyz="0.01 0.01 0" rpy="0 0 0.7"/>
      <mass value="0.3"/>
      <inertia ixx="0.0006" ixy="0.0001" ixz="0" iyy="0.0008" iyz="0.00005" izz="0.0009"/>
    </inertial>
  </link>
  <joint name="spin" type="continuous">
    <parent link="bracket"/>
    <child link="rotor"/>
    <origin xyz="0.04 0.0 0.03" rpy="-0.2 0.1 0.6"/>
    <axis xyz="1 1 1"/>
    <dynamics damping="0.01"/>
  </joint>
  <link name="rotor">
    <inertial>
      <origin xyz="0.0 0.01 0.02" rpy="0.2 0.1 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.001" ixy="0.0002" ixz="0.0001" iyy="0.0015" iyz="-0.0001" izz="0.002"/>
    </inertial>
    <visual><geometry><cylinder radius="0.03" length="0.02"/></geometry></visual>
  </link>
</robot>
