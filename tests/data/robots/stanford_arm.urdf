<?xml version="1.0"?>
<!-- Stanford arm (Scheinman, 1969): RRP + spherical wrist. Shoulder height d1 = 0.412 m,
     shoulder offset d2 = 0.154 m along joint 2's axis, boom travel 0.2-1.0 m, tool 0.263 m
     past the wrist centre. At home the boom points along +x. Joints 1 and 2 meet at
     (0, 0, 0.412); joints 4-6 (roll, pitch, roll) meet at the wrist centre, on the
     boom's line. -->
<robot name="stanford_arm">
  <link name="base_link">
    <inertial><origin xyz="0 0 0.2"/><mass value="20"/>
      <inertia ixx="0.4" ixy="0" ixz="0" iyy="0.4" iyz="0" izz="0.2"/></inertial>
  </link>
  <link name="shoulder_link">
    <inertial><origin xyz="0 0.05 0"/><mass value="9.3"/>
      <inertia ixx="0.28" ixy="0" ixz="0" iyy="0.26" iyz="0" izz="0.07"/></inertial>
  </link>
  <link name="boom_sleeve">
    <inertial><origin xyz="0 0.154 0"/><mass value="4.8"/>
      <inertia ixx="0.11" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.02"/></inertial>
  </link>
  <link name="boom">
    <inertial><origin xyz="-0.4 0 0"/><mass value="2.1"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.3" iyz="0" izz="0.3"/></inertial>
  </link>
  <link name="wrist_1_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.8"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="wrist_2_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.34"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0003"/></inertial>
  </link>
  <link name="wrist_3_link">
    <inertial><origin xyz="0.1 0 0"/><mass value="0.36"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.004"/></inertial>
  </link>
  <link name="tool0"/>
  <joint name="waist" type="revolute">
    <parent link="base_link"/><child link="shoulder_link"/>
    <origin xyz="0 0 0.412" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.967" upper="2.967" effort="100" velocity="1.5"/>
  </joint>
  <joint name="shoulder" type="revolute">
    <parent link="shoulder_link"/><child link="boom_sleeve"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.745" upper="1.745" effort="100" velocity="1.5"/>
  </joint>
  <joint name="boom_extension" type="prismatic">
    <parent link="boom_sleeve"/><child link="boom"/>
    <origin xyz="0 0.154 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.2" upper="1.0" effort="500" velocity="0.5"/>
  </joint>
  <joint name="wrist_roll" type="revolute">
    <parent link="boom"/><child link="wrist_1_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-2.967" upper="2.967" effort="20" velocity="3"/>
  </joint>
  <joint name="wrist_pitch" type="revolute">
    <parent link="wrist_1_link"/><child link="wrist_2_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.745" upper="1.745" effort="20" velocity="3"/>
  </joint>
  <joint name="wrist_yaw" type="revolute">
    <parent link="wrist_2_link"/><child link="wrist_3_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-2.967" upper="2.967" effort="20" velocity="3"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="wrist_3_link"/><child link="tool0"/>
    <origin xyz="0.263 0 0" rpy="0 0 0"/>
  </joint>
</robot>
