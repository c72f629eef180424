<?xml version="1.0"?>
<!-- A humanoid-like puppet: a branched tree with 30 actuated joints (test model). -->
<robot name="humanoid" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <link name="pelvis">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="package://humanoid_description/meshes/pelvis.stl" scale="0.001 0.001 0.001"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/pelvis_collision.stl"/></geometry></collision>
  </link>
  <link name="waist">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/waist_collision.stl"/></geometry></collision>
  </link>
  <link name="torso">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/torso_collision.stl"/></geometry></collision>
  </link>
  <link name="neck_base">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="package://humanoid_description/meshes/neck_base.stl" scale="0.001 0.001 0.001"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/neck_base_collision.stl"/></geometry></collision>
  </link>
  <link name="neck">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/neck_collision.stl"/></geometry></collision>
  </link>
  <link name="head">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/head_collision.stl"/></geometry></collision>
  </link>
  <link name="l_clavicle">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="package://humanoid_description/meshes/l_clavicle.stl" scale="0.001 0.001 0.001"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/l_clavicle_collision.stl"/></geometry></collision>
  </link>
  <link name="l_shoulder">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/l_shoulder_collision.stl"/></geometry></collision>
  </link>
  <link name="l_upper_arm_a">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/l_upper_arm_a_collision.stl"/></geometry></collision>
  </link>
  <link name="l_upper_arm">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="package://humanoid_description/meshes/l_upper_arm.stl" scale="0.001 0.001 0.001"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/l_upper_arm_collision.stl"/></geometry></collision>
  </link>
  <link name="l_forearm">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/l_forearm_collision.stl"/></geometry></collision>
  </link>
  <link name="l_wrist">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/l_wrist_collision.stl"/></geometry></collision>
  </link>
  <link name="l_hand">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="package://humanoid_description/meshes/l_hand.stl" scale="0.001 0.001 0.001"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/l_hand_collision.stl"/></geometry></collision>
  </link>
  <link name="l_palm_link">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/l_palm_link_collision.stl"/></geometry></collision>
  </link>
  <link name="l_finger_a">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/l_finger_a_collision.stl"/></geometry></collision>
  </link>
  <link name="l_finger_b">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="package://humanoid_description/meshes/l_finger_b.stl" scale="0.001 0.001 0.001"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/l_finger_b_collision.stl"/></geometry></collision>
  </link>
  <link name="l_hip">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/l_hip_collision.stl"/></geometry></collision>
  </link>
  <link name="l_hip_b">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/l_hip_b_collision.stl"/></geometry></collision>
  </link>
  <link name="l_thigh">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="package://humanoid_description/meshes/l_thigh.stl" scale="0.001 0.001 0.001"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/l_thigh_collision.stl"/></geometry></collision>
  </link>
  <link name="l_shin">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/l_shin_collision.stl"/></geometry></collision>
  </link>
  <link name="l_ankle">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/l_ankle_collision.stl"/></geometry></collision>
  </link>
  <link name="l_foot">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="package://humanoid_description/meshes/l_foot.stl" scale="0.001 0.001 0.001"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/l_foot_collision.stl"/></geometry></collision>
  </link>
  <link name="l_sole_link">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/l_sole_link_collision.stl"/></geometry></collision>
  </link>
  <link name="l_ear_link">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/l_ear_link_collision.stl"/></geometry></collision>
  </link>
  <link name="r_clavicle">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="package://humanoid_description/meshes/r_clavicle.stl" scale="0.001 0.001 0.001"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/r_clavicle_collision.stl"/></geometry></collision>
  </link>
  <link name="r_shoulder">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/r_shoulder_collision.stl"/></geometry></collision>
  </link>
  <link name="r_upper_arm_a">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/r_upper_arm_a_collision.stl"/></geometry></collision>
  </link>
  <link name="r_upper_arm">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="package://humanoid_description/meshes/r_upper_arm.stl" scale="0.001 0.001 0.001"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/r_upper_arm_collision.stl"/></geometry></collision>
  </link>
  <link name="r_forearm">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/r_forearm_collision.stl"/></geometry></collision>
  </link>
  <link name="r_wrist">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/r_wrist_collision.stl"/></geometry></collision>
  </link>
  <link name="r_hand">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="package://humanoid_description/meshes/r_hand.stl" scale="0.001 0.001 0.001"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/r_hand_collision.stl"/></geometry></collision>
  </link>
  <link name="r_palm_link">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/r_palm_link_collision.stl"/></geometry></collision>
  </link>
  <link name="r_finger_a">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/r_finger_a_collision.stl"/></geometry></collision>
  </link>
  <link name="r_finger_b">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="package://humanoid_description/meshes/r_finger_b.stl" scale="0.001 0.001 0.001"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/r_finger_b_collision.stl"/></geometry></collision>
  </link>
  <link name="r_hip">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/r_hip_collision.stl"/></geometry></collision>
  </link>
  <link name="r_hip_b">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/r_hip_b_collision.stl"/></geometry></collision>
  </link>
  <link name="r_thigh">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="package://humanoid_description/meshes/r_thigh.stl" scale="0.001 0.001 0.001"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/r_thigh_collision.stl"/></geometry></collision>
  </link>
  <link name="r_shin">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/r_shin_collision.stl"/></geometry></collision>
  </link>
  <link name="r_ankle">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/r_ankle_collision.stl"/></geometry></collision>
  </link>
  <link name="r_foot">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="package://humanoid_description/meshes/r_foot.stl" scale="0.001 0.001 0.001"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/r_foot_collision.stl"/></geometry></collision>
  </link>
  <link name="r_sole_link">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/r_sole_link_collision.stl"/></geometry></collision>
  </link>
  <link name="r_ear_link">
    <inertial><mass value="0.08"/><origin xyz="0 0 0"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.6 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/r_ear_link_collision.stl"/></geometry></collision>
  </link>
  <joint name="waist_yaw" type="revolute">
    <parent link="pelvis"/>
    <child link="waist"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" effort="1.5" velocity="5.0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="waist_pitch" type="revolute">
    <parent link="waist"/>
    <child link="torso"/>
    <origin xyz="0 0 0.05" rpy="0 0.1 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.6" upper="1.2" effort="1.5" velocity="5.0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="torso_to_neck" type="fixed">
    <parent link="torso"/>
    <child link="neck_base"/>
    <origin xyz="0 0 0.18" rpy="0 -0.1 0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="head_yaw" type="continuous">
    <parent link="neck_base"/>
    <child link="neck"/>
    <origin xyz="0 0 0.03" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="1.5" velocity="6.0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="head_pitch" type="revolute">
    <parent link="neck"/>
    <child link="head"/>
    <origin xyz="0 0 0.04" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.8" upper="0.8" effort="1.5" velocity="5.0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="l_shoulder_mount" type="fixed">
    <parent link="torso"/>
    <child link="l_clavicle"/>
    <origin xyz="0 0.1 0.15" rpy="0.25 0 0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="l_shoulder_pitch" type="revolute">
    <parent link="l_clavicle"/>
    <child link="l_shoulder"/>
    <origin xyz="0 0.03 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.0" upper="1.2" effort="1.5" velocity="5.0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="l_shoulder_roll" type="revolute">
    <parent link="l_shoulder"/>
    <child link="l_upper_arm_a"/>
    <origin xyz="0 0.02 -0.02" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.3" upper="2.5" effort="1.5" velocity="5.0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="l_shoulder_yaw" type="revolute">
    <parent link="l_upper_arm_a"/>
    <child link="l_upper_arm"/>
    <origin xyz="0 0 -0.06" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0" upper="2.0" effort="1.5" velocity="5.0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="l_elbow" type="revolute">
    <parent link="l_upper_arm"/>
    <child link="l_forearm"/>
    <origin xyz="0.01 0 -0.1" rpy="0 0.2 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="0.05" effort="1.5" velocity="5.0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="l_wrist_yaw" type="revolute">
    <parent link="l_forearm"/>
    <child link="l_wrist"/>
    <origin xyz="0 0 -0.09" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0" upper="2.0" effort="1.5" velocity="5.0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="l_wrist_pitch" type="revolute">
    <parent link="l_wrist"/>
    <child link="l_hand"/>
    <origin xyz="0 0 -0.04" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.3" upper="1.3" effort="1.5" velocity="5.0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="l_palm" type="fixed">
    <parent link="l_hand"/>
    <child link="l_palm_link"/>
    <origin xyz="0 0 -0.05" rpy="0 1.5708 0.3"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="l_finger" type="prismatic">
    <parent link="l_hand"/>
    <child link="l_finger_a"/>
    <origin xyz="0.015 0 -0.06" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0.0" upper="0.02" effort="1.5" velocity="0.1"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="l_finger_mirror" type="prismatic">
    <parent link="l_hand"/>
    <child link="l_finger_b"/>
    <origin xyz="-0.015 0 -0.06" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.02" upper="0.0" effort="1.5" velocity="0.1"/>
    <mimic joint="l_finger" multiplier="-1.0" offset="0.0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="l_hip_yaw" type="revolute">
    <parent link="pelvis"/>
    <child link="l_hip"/>
    <origin xyz="0 0.06 -0.04" rpy="0.05 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="1.5" velocity="5.0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="l_hip_roll" type="revolute">
    <parent link="l_hip"/>
    <child link="l_hip_b"/>
    <origin xyz="0 0 -0.03" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="1.5" velocity="5.0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="l_hip_pitch" type="revolute">
    <parent link="l_hip_b"/>
    <child link="l_thigh"/>
    <origin xyz="0 0 -0.02" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="0.6" effort="1.5" velocity="5.0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="l_knee" type="revolute">
    <parent link="l_thigh"/>
    <child link="l_shin"/>
    <origin xyz="0 0 -0.14" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.05" upper="2.4" effort="1.5" velocity="5.0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="l_ankle_pitch" type="revolute">
    <parent link="l_shin"/>
    <child link="l_ankle"/>
    <origin xyz="0 0 -0.14" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="1.0" effort="1.5" velocity="5.0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="l_ankle_roll" type="revolute">
    <parent link="l_ankle"/>
    <child link="l_foot"/>
    <origin xyz="0 0 -0.03" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="1.5" velocity="5.0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="l_sole" type="fixed">
    <parent link="l_foot"/>
    <child link="l_sole_link"/>
    <origin xyz="0.02 0 -0.03" rpy="0 0 0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="l_ear" type="fixed">
    <parent link="head"/>
    <child link="l_ear_link"/>
    <origin xyz="0 0.04 0.02" rpy="0 0 0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="r_shoulder_mount" type="fixed">
    <parent link="torso"/>
    <child link="r_clavicle"/>
    <origin xyz="0 -0.1 0.15" rpy="-0.25 0 0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="r_shoulder_pitch" type="revolute">
    <parent link="r_clavicle"/>
    <child link="r_shoulder"/>
    <origin xyz="0 -0.03 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.0" upper="1.2" effort="1.5" velocity="5.0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="r_shoulder_roll" type="revolute">
    <parent link="r_shoulder"/>
    <child link="r_upper_arm_a"/>
    <origin xyz="0 -0.02 -0.02" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.5" upper="0.3" effort="1.5" velocity="5.0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="r_shoulder_yaw" type="revolute">
    <parent link="r_upper_arm_a"/>
    <child link="r_upper_arm"/>
    <origin xyz="0 0 -0.06" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0" upper="2.0" effort="1.5" velocity="5.0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="r_elbow" type="revolute">
    <parent link="r_upper_arm"/>
    <child link="r_forearm"/>
    <origin xyz="0.01 0 -0.1" rpy="0 0.2 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="0.05" effort="1.5" velocity="5.0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="r_wrist_yaw" type="revolute">
    <parent link="r_forearm"/>
    <child link="r_wrist"/>
    <origin xyz="0 0 -0.09" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0" upper="2.0" effort="1.5" velocity="5.0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="r_wrist_pitch" type="revolute">
    <parent link="r_wrist"/>
    <child link="r_hand"/>
    <origin xyz="0 0 -0.04" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.3" upper="1.3" effort="1.5" velocity="5.0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="r_palm" type="fixed">
    <parent link="r_hand"/>
    <child link="r_palm_link"/>
    <origin xyz="0 0 -0.05" rpy="0 1.5708 -0.3"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="r_finger" type="prismatic">
    <parent link="r_hand"/>
    <child link="r_finger_a"/>
    <origin xyz="0.015 0 -0.06" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0.0" upper="0.02" effort="1.5" velocity="0.1"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="r_finger_mirror" type="prismatic">
    <parent link="r_hand"/>
    <child link="r_finger_b"/>
    <origin xyz="-0.015 0 -0.06" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.02" upper="0.0" effort="1.5" velocity="0.1"/>
    <mimic joint="r_finger" multiplier="-1.0" offset="0.0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="r_hip_yaw" type="revolute">
    <parent link="pelvis"/>
    <child link="r_hip"/>
    <origin xyz="0 -0.06 -0.04" rpy="-0.05 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="1.5" velocity="5.0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="r_hip_roll" type="revolute">
    <parent link="r_hip"/>
    <child link="r_hip_b"/>
    <origin xyz="0 0 -0.03" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="1.5" velocity="5.0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="r_hip_pitch" type="revolute">
    <parent link="r_hip_b"/>
    <child link="r_thigh"/>
    <origin xyz="0 0 -0.02" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="0.6" effort="1.5" velocity="5.0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="r_knee" type="revolute">
    <parent link="r_thigh"/>
    <child link="r_shin"/>
    <origin xyz="0 0 -0.14" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.05" upper="2.4" effort="1.5" velocity="5.0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="r_ankle_pitch" type="revolute">
    <parent link="r_shin"/>
    <child link="r_ankle"/>
    <origin xyz="0 0 -0.14" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="1.0" effort="1.5" velocity="5.0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="r_ankle_roll" type="revolute">
    <parent link="r_ankle"/>
    <child link="r_foot"/>
    <origin xyz="0 0 -0.03" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="1.5" velocity="5.0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="r_sole" type="fixed">
    <parent link="r_foot"/>
    <child link="r_sole_link"/>
    <origin xyz="0.02 0 -0.03" rpy="0 0 0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="r_ear" type="fixed">
    <parent link="head"/>
    <child link="r_ear_link"/>
    <origin xyz="0 -0.04 0.02" rpy="0 0 0"/>
    <dynamics damping="0.1" friction="0.01"/>
    <mimic joint="head_pitch" multiplier="1.0"/>
  </joint>
  <transmission name="l_elbow_tr"><type>transmission_interface/SimpleTransmission</type><joint name="l_elbow"><hardwareInterface>PositionJointInterface</hardwareInterface></joint><actuator name="l_elbow_motor"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>
  <gazebo reference="pelvis"><material>Gazebo/Grey</material></gazebo>
  <gazebo><plugin name="ros_control" filename="libgazebo_ros_control.so"/></gazebo>
</robot>
