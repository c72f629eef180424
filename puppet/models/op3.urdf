<?xml version="1.0"?>
<!-- op3: ROBOTIS OP3, 20 XM430-W350 servos. Joint layout, link offsets, masses and centres of
     mass are ROBOTIS's published description's; the geometry is boxes the size of its servos
     and brackets. The root (body_link) is a floating base; z = 0 is the floor at home. -->
<robot name="op3">
  <link name="body_link">
    <inertial><mass value="1.34928"/><origin xyz="-0.01501 0.00013 0.06582"/><inertia ixx="0.00341" ixy="0" ixz="0" iyy="0.00317" iyz="0" izz="0.00297"/></inertial>
    <visual><origin xyz="-0.012 0 0.06" rpy="0 0 0"/><geometry><box size="0.09 0.1 0.13"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
    <visual><origin xyz="-0.012 0 0" rpy="0 0 0"/><geometry><box size="0.05 0.1 0.02"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <link name="head_pan_link">
    <inertial><mass value="0.01176"/><origin xyz="0.00233 0 0.00823"/><inertia ixx="4.2e-06" ixy="0" ixz="0" iyy="3.6e-06" iyz="0" izz="1.7e-06"/></inertial>
    <visual><origin xyz="0 0 0.012" rpy="0 0 0"/><geometry><box size="0.02 0.03 0.02"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
  </link>
  <joint name="head_pan" type="revolute">
    <parent link="body_link"/>
    <child link="head_pan_link"/>
    <origin xyz="-0.001 0 0.1365" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="1.6" effort="4.1" velocity="4.8"/>
  </joint>
  <link name="head_tilt_link">
    <inertial><mass value="0.13631"/><origin xyz="0.0023 -0.01863 0.0277"/><inertia ixx="0.000107" ixy="0" ixz="0" iyy="8.7e-05" iyz="0" izz="4.4e-05"/></inertial>
    <visual><origin xyz="0.004 -0.019 0.03" rpy="0 0 0"/><geometry><box size="0.07 0.075 0.06"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
  </link>
  <joint name="head_tilt" type="revolute">
    <parent link="head_pan_link"/>
    <child link="head_tilt_link"/>
    <origin xyz="0.01 0.019 0.0285" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.9" upper="1" effort="4.1" velocity="4.8"/>
  </joint>
  <link name="head">
    <inertial><mass value="0.001"/><origin xyz="0 0 0"/><inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/></inertial>
  </link>
  <joint name="head_point" type="fixed">
    <parent link="head_tilt_link"/>
    <child link="head"/>
    <origin xyz="0.004 -0.019 0.03" rpy="0 0 0"/>
  </joint>
  <link name="l_sho_pitch_link">
    <inertial><mass value="0.01176"/><origin xyz="0 0.00823 -0.00233"/><inertia ixx="4.2e-06" ixy="0" ixz="0" iyy="3.6e-06" iyz="0" izz="1.7e-06"/></inertial>
    <visual><origin xyz="0 0.012 0" rpy="0 0 0"/><geometry><box size="0.02 0.02 0.03"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
  </link>
  <joint name="l_sho_pitch" type="revolute">
    <parent link="body_link"/>
    <child link="l_sho_pitch_link"/>
    <origin xyz="-0.001 0.06 0.111" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1" upper="3.1" effort="4.1" velocity="4.8"/>
  </joint>
  <link name="l_sho_roll_link">
    <inertial><mass value="0.17758"/><origin xyz="-0.01844 0.04514 0.00028"/><inertia ixx="0.00023" ixy="0" ixz="0" iyy="0.00023" iyz="0" izz="3e-05"/></inertial>
    <visual><origin xyz="-0.018 0.045 0" rpy="0 0 0"/><geometry><box size="0.034 0.07 0.04"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <joint name="l_sho_roll" type="revolute">
    <parent link="l_sho_pitch_link"/>
    <child link="l_sho_roll_link"/>
    <origin xyz="0.019 0.0285 -0.01" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-1" upper="1.6" effort="4.1" velocity="4.8"/>
  </joint>
  <link name="l_el_link">
    <inertial><mass value="0.04127"/><origin xyz="-0.019 0.07033 0.0038"/><inertia ixx="6.9e-05" ixy="0" ixz="0" iyy="6.2e-05" iyz="0" izz="1.2e-05"/></inertial>
    <visual><origin xyz="-0.019 0.065 0.002" rpy="0 0 0"/><geometry><box size="0.024 0.1 0.03"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
  </link>
  <joint name="l_el" type="revolute">
    <parent link="l_sho_roll_link"/>
    <child link="l_el_link"/>
    <origin xyz="0 0.0904 -0.0001" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.6" upper="0.3" effort="4.1" velocity="4.8"/>
  </joint>
  <link name="l_hand">
    <inertial><mass value="0.001"/><origin xyz="0 0 0"/><inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/></inertial>
  </link>
  <joint name="l_hand_point" type="fixed">
    <parent link="l_el_link"/>
    <child link="l_hand"/>
    <origin xyz="-0.019 0.125 0" rpy="0 0 0"/>
  </joint>
  <link name="r_sho_pitch_link">
    <inertial><mass value="0.01176"/><origin xyz="0 -0.00823 -0.00233"/><inertia ixx="4.2e-06" ixy="0" ixz="0" iyy="3.6e-06" iyz="0" izz="1.7e-06"/></inertial>
    <visual><origin xyz="0 -0.012 0" rpy="0 0 0"/><geometry><box size="0.02 0.02 0.03"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
  </link>
  <joint name="r_sho_pitch" type="revolute">
    <parent link="body_link"/>
    <child link="r_sho_pitch_link"/>
    <origin xyz="-0.001 -0.06 0.111" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.1" upper="3.1" effort="4.1" velocity="4.8"/>
  </joint>
  <link name="r_sho_roll_link">
    <inertial><mass value="0.17758"/><origin xyz="-0.01844 -0.04514 0.00028"/><inertia ixx="0.00023" ixy="0" ixz="0" iyy="0.00023" iyz="0" izz="3e-05"/></inertial>
    <visual><origin xyz="-0.018 -0.045 0" rpy="0 0 0"/><geometry><box size="0.034 0.07 0.04"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <joint name="r_sho_roll" type="revolute">
    <parent link="r_sho_pitch_link"/>
    <child link="r_sho_roll_link"/>
    <origin xyz="0.019 -0.0285 -0.01" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-1.6" upper="1" effort="4.1" velocity="4.8"/>
  </joint>
  <link name="r_el_link">
    <inertial><mass value="0.04127"/><origin xyz="-0.019 -0.07033 0.0038"/><inertia ixx="6.9e-05" ixy="0" ixz="0" iyy="6.2e-05" iyz="0" izz="1.2e-05"/></inertial>
    <visual><origin xyz="-0.019 -0.065 0.002" rpy="0 0 0"/><geometry><box size="0.024 0.1 0.03"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
  </link>
  <joint name="r_el" type="revolute">
    <parent link="r_sho_roll_link"/>
    <child link="r_el_link"/>
    <origin xyz="0 -0.0904 -0.0001" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.3" upper="1.6" effort="4.1" velocity="4.8"/>
  </joint>
  <link name="r_hand">
    <inertial><mass value="0.001"/><origin xyz="0 0 0"/><inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/></inertial>
  </link>
  <joint name="r_hand_point" type="fixed">
    <parent link="r_el_link"/>
    <child link="r_hand"/>
    <origin xyz="-0.019 -0.125 0" rpy="0 0 0"/>
  </joint>
  <link name="l_hip_yaw_link">
    <inertial><mass value="0.01181"/><origin xyz="-0.00157 0 -0.00774"/><inertia ixx="4.3e-06" ixy="0" ixz="0" iyy="4.1e-06" iyz="0" izz="1.5e-06"/></inertial>
    <visual><origin xyz="-0.012 0 -0.008" rpy="0 0 0"/><geometry><box size="0.045 0.02 0.012"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
  </link>
  <joint name="l_hip_yaw" type="revolute">
    <parent link="body_link"/>
    <child link="l_hip_yaw_link"/>
    <origin xyz="0 0.035 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-1" upper="1" effort="4.1" velocity="4.8"/>
  </joint>
  <link name="l_hip_roll_link">
    <inertial><mass value="0.17886"/><origin xyz="0.00388 0.00028 -0.01214"/><inertia ixx="0.000125" ixy="0" ixz="0" iyy="0.000109" iyz="0" izz="4.7e-05"/></inertial>
    <visual><origin xyz="0.002 0 -0.012" rpy="0 0 0"/><geometry><box size="0.05 0.034 0.03"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <joint name="l_hip_roll" type="revolute">
    <parent link="l_hip_yaw_link"/>
    <child link="l_hip_roll_link"/>
    <origin xyz="-0.024 0 -0.0285" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.6" upper="0.8" effort="4.1" velocity="4.8"/>
  </joint>
  <link name="l_hip_pitch_link">
    <inertial><mass value="0.11543"/><origin xyz="0.00059 -0.01901 -0.08408"/><inertia ixx="0.000105" ixy="0" ixz="0" iyy="9.6e-05" iyz="0" izz="2.5e-05"/></inertial>
    <visual><origin xyz="0 -0.019 -0.065" rpy="0 0 0"/><geometry><box size="0.034 0.045 0.075"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
  </link>
  <joint name="l_hip_pitch" type="revolute">
    <parent link="l_hip_roll_link"/>
    <child link="l_hip_pitch_link"/>
    <origin xyz="0.0241 0.019 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.8" upper="1.8" effort="4.1" velocity="4.8"/>
  </joint>
  <link name="l_knee_link">
    <inertial><mass value="0.04015"/><origin xyz="0 -0.02151 -0.055"/><inertia ixx="3.7e-05" ixy="0" ixz="0" iyy="2.8e-05" iyz="0" izz="1.5e-05"/></inertial>
    <visual><origin xyz="0 -0.019 -0.055" rpy="0 0 0"/><geometry><box size="0.03 0.04 0.06"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
  </link>
  <joint name="l_knee" type="revolute">
    <parent link="l_hip_pitch_link"/>
    <child link="l_knee_link"/>
    <origin xyz="0 0 -0.11015" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.05" upper="2.4" effort="4.1" velocity="4.8"/>
  </joint>
  <link name="l_ank_pitch_link">
    <inertial><mass value="0.17886"/><origin xyz="-0.02022 -0.01872 0.01214"/><inertia ixx="0.000125" ixy="0" ixz="0" iyy="0.000109" iyz="0" izz="4.7e-05"/></inertial>
    <visual><origin xyz="-0.022 -0.019 0.012" rpy="0 0 0"/><geometry><box size="0.05 0.034 0.03"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <joint name="l_ank_pitch" type="revolute">
    <parent link="l_knee_link"/>
    <child link="l_ank_pitch_link"/>
    <origin xyz="0 0 -0.11" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.4" upper="1.4" effort="4.1" velocity="4.8"/>
  </joint>
  <link name="l_ank_roll_link">
    <inertial><mass value="0.06934"/><origin xyz="0.02373 0.01037 -0.0276"/><inertia ixx="0.000116" ixy="0" ixz="0" iyy="7.9e-05" iyz="0" izz="4e-05"/></inertial>
    <visual><origin xyz="0.012 0 -0.012" rpy="0 0 0"/><geometry><box size="0.034 0.03 0.02"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
  </link>
  <joint name="l_ank_roll" type="revolute">
    <parent link="l_ank_pitch_link"/>
    <child link="l_ank_roll_link"/>
    <origin xyz="-0.0241 -0.019 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="0.6" effort="4.1" velocity="4.8"/>
  </joint>
  <link name="l_foot">
    <inertial><mass value="0.001"/><origin xyz="0 0 0"/><inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/></inertial>
    <visual><origin xyz="0 0 0.004" rpy="0 0 0"/><geometry><box size="0.12 0.074 0.008"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
  </link>
  <joint name="l_sole" type="fixed">
    <parent link="l_ank_roll_link"/>
    <child link="l_foot"/>
    <origin xyz="0.024 0.0125 -0.0305" rpy="0 0 0"/>
  </joint>
  <link name="r_hip_yaw_link">
    <inertial><mass value="0.01181"/><origin xyz="-0.00157 0 -0.00774"/><inertia ixx="4.3e-06" ixy="0" ixz="0" iyy="4.1e-06" iyz="0" izz="1.5e-06"/></inertial>
    <visual><origin xyz="-0.012 0 -0.008" rpy="0 0 0"/><geometry><box size="0.045 0.02 0.012"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
  </link>
  <joint name="r_hip_yaw" type="revolute">
    <parent link="body_link"/>
    <child link="r_hip_yaw_link"/>
    <origin xyz="0 -0.035 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-1" upper="1" effort="4.1" velocity="4.8"/>
  </joint>
  <link name="r_hip_roll_link">
    <inertial><mass value="0.17886"/><origin xyz="0.00388 -0.00028 -0.01214"/><inertia ixx="0.000125" ixy="0" ixz="0" iyy="0.000109" iyz="0" izz="4.7e-05"/></inertial>
    <visual><origin xyz="0.002 0 -0.012" rpy="0 0 0"/><geometry><box size="0.05 0.034 0.03"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <joint name="r_hip_roll" type="revolute">
    <parent link="r_hip_yaw_link"/>
    <child link="r_hip_roll_link"/>
    <origin xyz="-0.024 0 -0.0285" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.8" upper="0.6" effort="4.1" velocity="4.8"/>
  </joint>
  <link name="r_hip_pitch_link">
    <inertial><mass value="0.11543"/><origin xyz="0.00059 0.01901 -0.08408"/><inertia ixx="0.000105" ixy="0" ixz="0" iyy="9.6e-05" iyz="0" izz="2.5e-05"/></inertial>
    <visual><origin xyz="0 0.019 -0.065" rpy="0 0 0"/><geometry><box size="0.034 0.045 0.075"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
  </link>
  <joint name="r_hip_pitch" type="revolute">
    <parent link="r_hip_roll_link"/>
    <child link="r_hip_pitch_link"/>
    <origin xyz="0.0241 -0.019 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.8" upper="1.8" effort="4.1" velocity="4.8"/>
  </joint>
  <link name="r_knee_link">
    <inertial><mass value="0.04015"/><origin xyz="0 0.02151 -0.055"/><inertia ixx="3.7e-05" ixy="0" ixz="0" iyy="2.8e-05" iyz="0" izz="1.5e-05"/></inertial>
    <visual><origin xyz="0 0.019 -0.055" rpy="0 0 0"/><geometry><box size="0.03 0.04 0.06"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
  </link>
  <joint name="r_knee" type="revolute">
    <parent link="r_hip_pitch_link"/>
    <child link="r_knee_link"/>
    <origin xyz="0 0 -0.11015" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.4" upper="0.05" effort="4.1" velocity="4.8"/>
  </joint>
  <link name="r_ank_pitch_link">
    <inertial><mass value="0.17886"/><origin xyz="-0.02022 0.01872 0.01214"/><inertia ixx="0.000125" ixy="0" ixz="0" iyy="0.000109" iyz="0" izz="4.7e-05"/></inertial>
    <visual><origin xyz="-0.022 0.019 0.012" rpy="0 0 0"/><geometry><box size="0.05 0.034 0.03"/></geometry><material name="servo"><color rgba="0.12 0.12 0.13 1"/></material></visual>
  </link>
  <joint name="r_ank_pitch" type="revolute">
    <parent link="r_knee_link"/>
    <child link="r_ank_pitch_link"/>
    <origin xyz="0 0 -0.11" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.4" upper="1.4" effort="4.1" velocity="4.8"/>
  </joint>
  <link name="r_ank_roll_link">
    <inertial><mass value="0.06934"/><origin xyz="0.02373 -0.01037 -0.0276"/><inertia ixx="0.000116" ixy="0" ixz="0" iyy="7.9e-05" iyz="0" izz="4e-05"/></inertial>
    <visual><origin xyz="0.012 0 -0.012" rpy="0 0 0"/><geometry><box size="0.034 0.03 0.02"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
  </link>
  <joint name="r_ank_roll" type="revolute">
    <parent link="r_ank_pitch_link"/>
    <child link="r_ank_roll_link"/>
    <origin xyz="-0.0241 0.019 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.8" effort="4.1" velocity="4.8"/>
  </joint>
  <link name="r_foot">
    <inertial><mass value="0.001"/><origin xyz="0 0 0"/><inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/></inertial>
    <visual><origin xyz="0 0 0.004" rpy="0 0 0"/><geometry><box size="0.12 0.074 0.008"/></geometry><material name="shell"><color rgba="0.85 0.85 0.88 1"/></material></visual>
  </link>
  <joint name="r_sole" type="fixed">
    <parent link="r_ank_roll_link"/>
    <child link="r_foot"/>
    <origin xyz="0.024 -0.0125 -0.0305" rpy="0 0 0"/>
  </joint>
</robot>
