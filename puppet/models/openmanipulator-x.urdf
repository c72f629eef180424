<?xml version="1.0"?>
<!-- openmanipulator-x: ROBOTIS OpenManipulator-X, four XM430-W350 joints (the gripper's
     servo is outside the IK), from ROBOTIS's published joint origins, limits and link
     masses, with boxes the size of its servos and links. -->
<robot name="openmanipulator-x">
  <link name="link1">
    <inertial><mass value="0.0791"/><origin xyz="0.0003 0 -0.0001"/><inertia ixx="3.16e-05" ixy="0" ixz="0" iyy="3.16e-05" iyz="0" izz="3.16e-05"/></inertial>
    <visual><origin xyz="0 0 -0.005" rpy="0 0 0"/><geometry><box size="0.12 0.12 0.01"/></geometry><material name="plate"><color rgba="0.75 0.76 0.78 1"/></material></visual>
    <visual><origin xyz="0.012 0 0.022" rpy="0 0 0"/><geometry><box size="0.034 0.0285 0.0465"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <link name="link2">
    <inertial><mass value="0.0984"/><origin xyz="-0.0003 0.0005 0.0474"/><inertia ixx="3.94e-05" ixy="0" ixz="0" iyy="3.94e-05" iyz="0" izz="3.94e-05"/></inertial>
    <visual><origin xyz="0 0 0.03" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.04"/></geometry><material name="shell"><color rgba="0.9 0.9 0.92 1"/></material></visual>
    <visual><origin xyz="0 0 0.0595" rpy="0 0 0"/><geometry><box size="0.0285 0.0465 0.034"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <link name="link3">
    <inertial><mass value="0.1385"/><origin xyz="0.0103 0.0004 0.1017"/><inertia ixx="5.54e-05" ixy="0" ixz="0" iyy="5.54e-05" iyz="0" izz="5.54e-05"/></inertial>
    <visual><origin xyz="0.012 0 0.064" rpy="0 0 0"/><geometry><box size="0.025 0.03 0.1"/></geometry><material name="shell"><color rgba="0.9 0.9 0.92 1"/></material></visual>
    <visual><origin xyz="0.024 0 0.128" rpy="0 0 0"/><geometry><box size="0.034 0.0465 0.0285"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <link name="link4">
    <inertial><mass value="0.1327"/><origin xyz="0.0909 0.0004 0.0002"/><inertia ixx="5.31e-05" ixy="0" ixz="0" iyy="5.31e-05" iyz="0" izz="5.31e-05"/></inertial>
    <visual><origin xyz="0.062 0 0" rpy="0 0 0"/><geometry><box size="0.09 0.03 0.025"/></geometry><material name="shell"><color rgba="0.9 0.9 0.92 1"/></material></visual>
    <visual><origin xyz="0.124 0 0" rpy="0 0 0"/><geometry><box size="0.034 0.0465 0.0285"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <link name="link5">
    <inertial><mass value="0.1433"/><origin xyz="0.0442 0 0.0089"/><inertia ixx="5.73e-05" ixy="0" ixz="0" iyy="5.73e-05" iyz="0" izz="5.73e-05"/></inertial>
    <visual><origin xyz="0.045 0 0" rpy="0 0 0"/><geometry><box size="0.05 0.06 0.03"/></geometry><material name="shell"><color rgba="0.9 0.9 0.92 1"/></material></visual>
    <visual><origin xyz="0.1 0.02 0" rpy="0 0 0"/><geometry><box size="0.04 0.008 0.02"/></geometry><material name="finger"><color rgba="0.12 0.12 0.13 1"/></material></visual>
    <visual><origin xyz="0.1 -0.02 0" rpy="0 0 0"/><geometry><box size="0.04 0.008 0.02"/></geometry><material name="finger"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <link name="end_effector_link">
    <inertial><mass value="0.001"/><origin xyz="0 0 0"/><inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/></inertial>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.012 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1416" upper="3.1416" effort="4.1" velocity="4.8"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0 0.0595" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="4.1" velocity="4.8"/>
  </joint>
  <joint name="joint3" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.024 0 0.128" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.4" effort="4.1" velocity="4.8"/>
  </joint>
  <joint name="joint4" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0.124 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.7" upper="1.97" effort="4.1" velocity="4.8"/>
  </joint>
  <joint name="end_effector_joint" type="fixed">
    <parent link="link5"/>
    <child link="end_effector_link"/>
    <origin xyz="0.126 0 0" rpy="0 0 0"/>
  </joint>
</robot>
