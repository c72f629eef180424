<?xml version="1.0"?>
<!-- marionette: a 17-servo tabletop puppet of XL330-M288s. Primitive geometry sized like the servos and brackets. -->
<robot name="marionette">
  <link name="base">
    <inertial><mass value="0.2"/><origin xyz="0 0 0"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <visual><origin xyz="0 -0.03 -0.003" rpy="0 0 0"/><geometry><box size="0.16 0.12 0.006"/></geometry><material name="wood"><color rgba="0.55 0.42 0.3 1"/></material></visual>
  </link>
  <link name="l_foot">
    <inertial><mass value="0.01"/><origin xyz="0 0 0"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <visual><origin xyz="0.01 0 0.005" rpy="0 0 0"/><geometry><box size="0.06 0.03 0.01"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
  </link>
  <joint name="l_foot_mount" type="fixed">
    <parent link="base"/>
    <child link="l_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="l_shin">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <visual><origin xyz="0 0 0.035" rpy="0 0 0"/><geometry><box size="0.02 0.026 0.07"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
    <visual><origin xyz="0 0 0.017" rpy="0 0 0"/><geometry><box size="0.02 0.026 0.034"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <joint name="l_ankle" type="revolute">
    <parent link="l_foot"/>
    <child link="l_shin"/>
    <origin xyz="0 0 0.02" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.8" upper="0.8" effort="0.52" velocity="6"/>
  </joint>
  <link name="l_thigh">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <visual><origin xyz="0 0 0.035" rpy="0 0 0"/><geometry><box size="0.02 0.026 0.07"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
    <visual><origin xyz="0 0 0.017" rpy="0 0 0"/><geometry><box size="0.02 0.026 0.034"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <joint name="l_knee" type="revolute">
    <parent link="l_shin"/>
    <child link="l_thigh"/>
    <origin xyz="0 0 0.07" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="0.1" effort="0.52" velocity="6"/>
  </joint>
  <link name="pelvis">
    <inertial><mass value="0.03"/><origin xyz="0 0 0"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <visual><origin xyz="0 -0.03 0.015" rpy="0 0 0"/><geometry><box size="0.04 0.08 0.03"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.02 0.026 0.034"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <joint name="l_hip" type="revolute">
    <parent link="l_thigh"/>
    <child link="pelvis"/>
    <origin xyz="0 0 0.07" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="1.2" effort="0.52" velocity="6"/>
  </joint>
  <link name="r_thigh">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <visual><origin xyz="0 0 -0.035" rpy="0 0 0"/><geometry><box size="0.02 0.026 0.07"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
    <visual><origin xyz="0 0 -0.017" rpy="0 0 0"/><geometry><box size="0.02 0.026 0.034"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <joint name="r_hip" type="revolute">
    <parent link="pelvis"/>
    <child link="r_thigh"/>
    <origin xyz="0 -0.06 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="1.2" effort="0.52" velocity="6"/>
  </joint>
  <link name="r_shin">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <visual><origin xyz="0 0 -0.035" rpy="0 0 0"/><geometry><box size="0.02 0.026 0.07"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
    <visual><origin xyz="0 0 -0.017" rpy="0 0 0"/><geometry><box size="0.02 0.026 0.034"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <joint name="r_knee" type="revolute">
    <parent link="r_thigh"/>
    <child link="r_shin"/>
    <origin xyz="0 0 -0.07" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.1" upper="2" effort="0.52" velocity="6"/>
  </joint>
  <link name="r_foot">
    <inertial><mass value="0.01"/><origin xyz="0 0 0"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <visual><origin xyz="0.01 0 -0.015" rpy="0 0 0"/><geometry><box size="0.06 0.03 0.01"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
  </link>
  <joint name="r_ankle" type="revolute">
    <parent link="r_shin"/>
    <child link="r_foot"/>
    <origin xyz="0 0 -0.07" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.8" upper="0.8" effort="0.52" velocity="6"/>
  </joint>
  <link name="torso">
    <inertial><mass value="0.06"/><origin xyz="0 0 0"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <visual><origin xyz="0 0 0.04" rpy="0 0 0"/><geometry><box size="0.05 0.07 0.08"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
    <visual><origin xyz="0 0 0.017" rpy="0 0 0"/><geometry><box size="0.02 0.026 0.034"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <joint name="torso_yaw" type="revolute">
    <parent link="pelvis"/>
    <child link="torso"/>
    <origin xyz="0 -0.03 0.03" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" effort="0.52" velocity="6"/>
  </joint>
  <link name="neck">
    <inertial><mass value="0.01"/><origin xyz="0 0 0"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <visual><origin xyz="0 0 0.015" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.03"/></geometry><material name="servo"><color rgba="0.15 0.15 0.15 1"/></material></visual>
  </link>
  <joint name="head_pan" type="revolute">
    <parent link="torso"/>
    <child link="neck"/>
    <origin xyz="0 0 0.085" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" effort="0.52" velocity="6"/>
  </joint>
  <link name="head">
    <inertial><mass value="0.03"/><origin xyz="0 0 0"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <visual><origin xyz="0.005 0 0.03" rpy="0 0 0"/><geometry><box size="0.045 0.04 0.05"/></geometry><material name="face"><color rgba="0.95 0.8 0.65 1"/></material></visual>
  </link>
  <joint name="head_tilt" type="revolute">
    <parent link="neck"/>
    <child link="head"/>
    <origin xyz="0 0 0.03" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.7" upper="0.7" effort="0.52" velocity="6"/>
  </joint>
  <link name="l_shoulder">
    <inertial><mass value="0.015"/><origin xyz="0 0 0"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <visual><origin xyz="0 0.013 0" rpy="0 0 0"/><geometry><box size="0.02 0.026 0.034"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <joint name="l_shoulder_pitch" type="revolute">
    <parent link="torso"/>
    <child link="l_shoulder"/>
    <origin xyz="0 0.045 0.07" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="0.52" velocity="6"/>
  </joint>
  <link name="l_upper_arm">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <visual><origin xyz="0 0 -0.03" rpy="0 0 0"/><geometry><box size="0.02 0.026 0.06"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
    <visual><origin xyz="0 0 -0.045" rpy="0 0 0"/><geometry><box size="0.02 0.026 0.034"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <joint name="l_shoulder_roll" type="revolute">
    <parent link="l_shoulder"/>
    <child link="l_upper_arm"/>
    <origin xyz="0 0.026 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.2" upper="1.8" effort="0.52" velocity="6"/>
  </joint>
  <link name="l_forearm">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <visual><origin xyz="0 0 -0.025" rpy="0 0 0"/><geometry><box size="0.02 0.026 0.05"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
    <visual><origin xyz="0 0 -0.04" rpy="0 0 0"/><geometry><box size="0.02 0.026 0.034"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <joint name="l_elbow" type="revolute">
    <parent link="l_upper_arm"/>
    <child link="l_forearm"/>
    <origin xyz="0 0 -0.06" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.2" upper="0.1" effort="0.52" velocity="6"/>
  </joint>
  <link name="l_palm">
    <inertial><mass value="0.005"/><origin xyz="0 0 0"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <visual><origin xyz="0 0 -0.015" rpy="0 0 0"/><geometry><box size="0.012 0.025 0.03"/></geometry><material name="skin"><color rgba="0.95 0.8 0.65 1"/></material></visual>
  </link>
  <joint name="l_wrist" type="revolute">
    <parent link="l_forearm"/>
    <child link="l_palm"/>
    <origin xyz="0 0 -0.05" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="0.52" velocity="6"/>
  </joint>
  <link name="l_hand">
    <inertial><mass value="0.001"/><origin xyz="0 0 0"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
  </link>
  <joint name="l_hand_point" type="fixed">
    <parent link="l_palm"/>
    <child link="l_hand"/>
    <origin xyz="0 0 -0.03" rpy="0 0 0"/>
  </joint>
  <link name="r_shoulder">
    <inertial><mass value="0.015"/><origin xyz="0 0 0"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <visual><origin xyz="0 -0.013 0" rpy="0 0 0"/><geometry><box size="0.02 0.026 0.034"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <joint name="r_shoulder_pitch" type="revolute">
    <parent link="torso"/>
    <child link="r_shoulder"/>
    <origin xyz="0 -0.045 0.07" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="0.52" velocity="6"/>
  </joint>
  <link name="r_upper_arm">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <visual><origin xyz="0 0 -0.03" rpy="0 0 0"/><geometry><box size="0.02 0.026 0.06"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
    <visual><origin xyz="0 0 -0.045" rpy="0 0 0"/><geometry><box size="0.02 0.026 0.034"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <joint name="r_shoulder_roll" type="revolute">
    <parent link="r_shoulder"/>
    <child link="r_upper_arm"/>
    <origin xyz="0 -0.026 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.8" upper="0.2" effort="0.52" velocity="6"/>
  </joint>
  <link name="r_forearm">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <visual><origin xyz="0 0 -0.025" rpy="0 0 0"/><geometry><box size="0.02 0.026 0.05"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
    <visual><origin xyz="0 0 -0.04" rpy="0 0 0"/><geometry><box size="0.02 0.026 0.034"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <joint name="r_elbow" type="revolute">
    <parent link="r_upper_arm"/>
    <child link="r_forearm"/>
    <origin xyz="0 0 -0.06" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.2" upper="0.1" effort="0.52" velocity="6"/>
  </joint>
  <link name="r_palm">
    <inertial><mass value="0.005"/><origin xyz="0 0 0"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <visual><origin xyz="0 0 -0.015" rpy="0 0 0"/><geometry><box size="0.012 0.025 0.03"/></geometry><material name="skin"><color rgba="0.95 0.8 0.65 1"/></material></visual>
  </link>
  <joint name="r_wrist" type="revolute">
    <parent link="r_forearm"/>
    <child link="r_palm"/>
    <origin xyz="0 0 -0.05" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="0.52" velocity="6"/>
  </joint>
  <link name="r_hand">
    <inertial><mass value="0.001"/><origin xyz="0 0 0"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
  </link>
  <joint name="r_hand_point" type="fixed">
    <parent link="r_palm"/>
    <child link="r_hand"/>
    <origin xyz="0 0 -0.03" rpy="0 0 0"/>
  </joint>
</robot>
