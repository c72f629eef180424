<?xml version="1.0"?>
<!-- koch-follower: the Koch v1.1 follower arm (LeRobot), XL430-W250 at the shoulder,
     XL330-M288 beyond; joint origins and axes from its CAD, masses of the printed
     parts (estimated) and of the servos (ROBOTIS), boxes for shapes. The gripper's
     servo is outside the IK: its moving jaw is drawn closed. -->
<robot name="koch-follower">
  <link name="base_link">
    <inertial><mass value="0.0795"/><origin xyz="0.012 0 0.02"/><inertia ixx="1.79e-05" ixy="0" ixz="0" iyy="1.79e-05" iyz="0" izz="1.79e-05"/></inertial>
    <visual><origin xyz="0.012 0 0.004" rpy="0 0 0"/><geometry><box size="0.08 0.07 0.008"/></geometry><material name="plate"><color rgba="0.92 0.92 0.9 1"/></material></visual>
    <visual><origin xyz="0.012 0 0.025" rpy="0 0 0"/><geometry><box size="0.034 0.0285 0.0465"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <link name="link_1">
    <inertial><mass value="0.0646"/><origin xyz="0 -0.02 0.015"/><inertia ixx="1.45e-05" ixy="0" ixz="0" iyy="1.45e-05" iyz="0" izz="1.45e-05"/></inertial>
    <visual><origin xyz="0 -0.021 0.015" rpy="0 0 0"/><geometry><box size="0.034 0.0465 0.0285"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <link name="link_2">
    <inertial><mass value="0.0403"/><origin xyz="-0.007 0.003 0.06"/><inertia ixx="9.07e-06" ixy="0" ixz="0" iyy="9.07e-06" iyz="0" izz="9.07e-06"/></inertial>
    <visual><origin xyz="-0.007 0.003 0.055" rpy="0 0 0"/><geometry><box size="0.024 0.028 0.08"/></geometry><material name="shell"><color rgba="0.92 0.92 0.9 1"/></material></visual>
    <visual><origin xyz="-0.0148 0.0065 0.1083" rpy="0 0 0"/><geometry><box size="0.026 0.034 0.02"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <link name="link_3">
    <inertial><mass value="0.0433"/><origin xyz="-0.05 0 0.002"/><inertia ixx="9.74e-06" ixy="0" ixz="0" iyy="9.74e-06" iyz="0" izz="9.74e-06"/></inertial>
    <visual><origin xyz="-0.055 0 0.002" rpy="0 0 0"/><geometry><box size="0.075 0.024 0.022"/></geometry><material name="shell"><color rgba="0.92 0.92 0.9 1"/></material></visual>
    <visual><origin xyz="-0.1005 0 0.0027" rpy="0 0 0"/><geometry><box size="0.026 0.02 0.034"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <link name="link_4">
    <inertial><mass value="0.0226"/><origin xyz="-0.03 0.01 0"/><inertia ixx="5.08e-06" ixy="0" ixz="0" iyy="5.08e-06" iyz="0" izz="5.08e-06"/></inertial>
    <visual><origin xyz="-0.03 0.013 0" rpy="0 0 0"/><geometry><box size="0.034 0.026 0.02"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <link name="link_5">
    <inertial><mass value="0.0368"/><origin xyz="-0.03 0 0.005"/><inertia ixx="8.28e-06" ixy="0" ixz="0" iyy="8.28e-06" iyz="0" izz="8.28e-06"/></inertial>
    <visual><origin xyz="-0.025 0 0.008" rpy="0 0 0"/><geometry><box size="0.03 0.026 0.034"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
    <visual><origin xyz="-0.06 0.008 0" rpy="0 0 0"/><geometry><box size="0.05 0.008 0.02"/></geometry><material name="jaw"><color rgba="0.92 0.92 0.9 1"/></material></visual>
    <visual><origin xyz="-0.06 -0.012 0" rpy="0 0 0"/><geometry><box size="0.05 0.008 0.02"/></geometry><material name="jaw"><color rgba="0.92 0.92 0.9 1"/></material></visual>
  </link>
  <link name="gripper_tip">
    <inertial><mass value="0.0001"/><origin xyz="0 0 0"/><inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/></inertial>
  </link>
  <joint name="shoulder_pan" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0.012 0 0.0409" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-2.2" upper="2.2" effort="1.4" velocity="5.9"/>
  </joint>
  <joint name="shoulder_lift" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0 -0.0209 0.0154" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.57" upper="0.6" effort="1.4" velocity="5.9"/>
  </joint>
  <joint name="elbow_flex" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="-0.0148 0.0065 0.1083" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.45" upper="1.57" effort="0.52" velocity="10.7"/>
  </joint>
  <joint name="wrist_flex" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="-0.10048 0.00005 0.0027" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="0.52" velocity="10.7"/>
  </joint>
  <joint name="wrist_roll" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="-0.045 0.013097 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.14" upper="3.14" effort="0.52" velocity="10.7"/>
  </joint>
  <joint name="tip" type="fixed">
    <parent link="link_5"/>
    <child link="gripper_tip"/>
    <origin xyz="-0.085 0 0" rpy="0 0 0"/>
  </joint>
</robot>
