<?xml version="1.0"?>
<!-- arm7: a 7-DOF redundant arm, XL430-W250 at the shoulder, XL330-M288 beyond. -->
<robot name="arm7">
  <link name="base">
    <inertial><mass value="0.2"/><origin xyz="0 0 0"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <visual><origin xyz="0 0 0.005" rpy="0 0 0"/><geometry><box size="0.1 0.1 0.01"/></geometry><material name="plate"><color rgba="0.3 0.3 0.32 1"/></material></visual>
    <visual><origin xyz="0 0 0.03" rpy="0 0 0"/><geometry><box size="0.0285 0.034 0.0465"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <link name="link1">
    <inertial><mass value="0.03"/><origin xyz="0 0 0"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <visual><origin xyz="0 0 0.03" rpy="0 0 0"/><geometry><box size="0.02 0.02 0.06"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
    <visual><origin xyz="0 0 0.02325" rpy="0 0 0"/><geometry><box size="0.0285 0.034 0.0465"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0.055" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="1.4" velocity="5"/>
  </joint>
  <link name="link2">
    <inertial><mass value="0.03"/><origin xyz="0 0 0"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <visual><origin xyz="0 0 0.055" rpy="0 0 0"/><geometry><box size="0.02 0.02 0.11"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
    <visual><origin xyz="0 0 0.02325" rpy="0 0 0"/><geometry><box size="0.0285 0.034 0.0465"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.9" upper="1.9" effort="1.4" velocity="5"/>
  </joint>
  <link name="link3">
    <inertial><mass value="0.03"/><origin xyz="0 0 0"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <visual><origin xyz="0 0 0.04" rpy="0 0 0"/><geometry><box size="0.02 0.02 0.08"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
    <visual><origin xyz="0 0 0.017" rpy="0 0 0"/><geometry><box size="0.02 0.026 0.034"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0 0.11" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="0.52" velocity="8"/>
  </joint>
  <link name="link4">
    <inertial><mass value="0.03"/><origin xyz="0 0 0"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <visual><origin xyz="0 0 0.045" rpy="0 0 0"/><geometry><box size="0.02 0.02 0.09"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
    <visual><origin xyz="0 0 0.017" rpy="0 0 0"/><geometry><box size="0.02 0.026 0.034"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="0.1" effort="0.52" velocity="8"/>
  </joint>
  <link name="link5">
    <inertial><mass value="0.03"/><origin xyz="0 0 0"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <visual><origin xyz="0 0 0.035" rpy="0 0 0"/><geometry><box size="0.02 0.02 0.07"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
    <visual><origin xyz="0 0 0.017" rpy="0 0 0"/><geometry><box size="0.02 0.026 0.034"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0.09" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="0.52" velocity="8"/>
  </joint>
  <link name="link6">
    <inertial><mass value="0.03"/><origin xyz="0 0 0"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <visual><origin xyz="0 0 0.025" rpy="0 0 0"/><geometry><box size="0.02 0.02 0.05"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
    <visual><origin xyz="0 0 0.017" rpy="0 0 0"/><geometry><box size="0.02 0.026 0.034"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0.07" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.9" upper="1.9" effort="0.52" velocity="8"/>
  </joint>
  <link name="link7">
    <inertial><mass value="0.03"/><origin xyz="0 0 0"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <visual><origin xyz="0 0 0.015" rpy="0 0 0"/><geometry><box size="0.02 0.02 0.03"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
    <visual><origin xyz="0 0 0.017" rpy="0 0 0"/><geometry><box size="0.02 0.026 0.034"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <joint name="joint7" type="revolute">
    <parent link="link6"/>
    <child link="link7"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="0.52" velocity="8"/>
  </joint>
  <link name="tool">
    <inertial><mass value="0.005"/><origin xyz="0 0 0"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <visual><origin xyz="0 0 -0.015" rpy="0 0 0"/><geometry><cylinder radius="0.006" length="0.03"/></geometry><material name="tip"><color rgba="0.8 0.3 0.2 1"/></material></visual>
  </link>
  <joint name="tool_mount" type="fixed">
    <parent link="link7"/>
    <child link="tool"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
  </joint>
</robot>
