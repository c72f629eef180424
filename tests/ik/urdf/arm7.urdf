<?xml version="1.0"?>
<!-- A 7-DOF redundant arm of servo-sized links (test model). -->
<robot name="arm7">
  <link name="base">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/base_collision.stl"/></geometry></collision>
  </link>
  <link name="link1">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/link1_collision.stl"/></geometry></collision>
  </link>
  <link name="link2">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/link2_collision.stl"/></geometry></collision>
  </link>
  <link name="link3">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/link3_collision.stl"/></geometry></collision>
  </link>
  <link name="link4">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/link4_collision.stl"/></geometry></collision>
  </link>
  <link name="link5">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/link5_collision.stl"/></geometry></collision>
  </link>
  <link name="link6">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/link6_collision.stl"/></geometry></collision>
  </link>
  <link name="link7">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/link7_collision.stl"/></geometry></collision>
  </link>
  <link name="tool">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/tool_collision.stl"/></geometry></collision>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="1.5" velocity="4.8"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.06" rpy="0 0 0.3"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.9" upper="1.9" effort="1.5" velocity="4.8"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0 0.12" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="1.5" velocity="4.8"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.01 0 0.08" rpy="0.1 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="0.1" effort="1.5" velocity="4.8"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="1.5" velocity="4.8"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0.09" rpy="0 0.05 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.9" upper="1.9" effort="1.5" velocity="4.8"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="joint7" type="revolute">
    <parent link="link6"/>
    <child link="link7"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="1.5" velocity="4.8"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <parent link="link7"/>
    <child link="tool"/>
    <origin xyz="0 0.01 0.06" rpy="1.5708 0 0.7854"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
</robot>
