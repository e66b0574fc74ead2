<?xml version="1.0"?>
<!--
  KUKA LBR iiwa 14 R820, kinematics only, written for modik's tests.

  Origin: KUKA's published data for the LBR iiwa 14 R820 (product specification): base to
  shoulder 0.360 m, shoulder to elbow 0.420 m, elbow to wrist 0.400 m, wrist to flange
  0.126 m; axes A1, A3, A5, A7 along the arm, A2, A4, A6 across it (A4 turning the other
  way); limits A1/A3/A5 +-170 deg, A2/A4/A6 +-120 deg, A7 +-175 deg; velocity and torque
  limits from the same sheet. The split of each distance between the two links a joint
  joins (0.1575 + 0.2025, 0.2045 + 0.2155, 0.1845 + 0.2155, 0.081 + 0.045) follows the
  ROS-Industrial iiwa_stack description. Geometry is simple cylinders, not KUKA's CAD;
  inertials are rough (uniform cylinders, 17.5 kg in all), for tests only.

  At zero all joints line up vertically; axes 1-3 meet at the shoulder (0.36 m) and axes
  5-7 at the wrist (1.18 m), so with one joint locked the chain is a 6R with a spherical
  wrist (the IK-Geo/EAIK benchmark case "iiwa14 with joint 3 locked").
-->
<robot name="iiwa14">
  <link name="iiwa_link_0">
    <visual><origin xyz="0 0 0.075"/><geometry><cylinder radius="0.09" length="0.15"/></geometry></visual>
    <collision><origin xyz="0 0 0.075"/><geometry><cylinder radius="0.09" length="0.15"/></geometry></collision>
  </link>
  <link name="iiwa_link_1">
    <inertial><origin xyz="0 0 0.10125"/><mass value="4.0"/><inertia ixx="0.017269" ixy="0" ixz="0" iyy="0.017269" iyz="0" izz="0.007200"/></inertial>
    <visual><origin xyz="0 0 0.10125"/><geometry><cylinder radius="0.06" length="0.2025"/></geometry></visual>
    <collision><origin xyz="0 0 0.10125"/><geometry><cylinder radius="0.06" length="0.2025"/></geometry></collision>
  </link>
  <joint name="iiwa_joint_1" type="revolute">
    <parent link="iiwa_link_0"/><child link="iiwa_link_1"/>
    <origin xyz="0 0 0.1575" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.9670597284" upper="2.9670597284" effort="320" velocity="1.483530"/>
  </joint>
  <link name="iiwa_link_2">
    <inertial><origin xyz="0 0 0.10225"/><mass value="4.0"/><inertia ixx="0.017540" ixy="0" ixz="0" iyy="0.017540" iyz="0" izz="0.007200"/></inertial>
    <visual><origin xyz="0 0 0.10225"/><geometry><cylinder radius="0.06" length="0.2045"/></geometry></visual>
    <collision><origin xyz="0 0 0.10225"/><geometry><cylinder radius="0.06" length="0.2045"/></geometry></collision>
  </link>
  <joint name="iiwa_joint_2" type="revolute">
    <parent link="iiwa_link_1"/><child link="iiwa_link_2"/>
    <origin xyz="0 0 0.2025" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.0943951024" upper="2.0943951024" effort="320" velocity="1.483530"/>
  </joint>
  <link name="iiwa_link_3">
    <inertial><origin xyz="0 0 0.10775"/><mass value="3.0"/><inertia ixx="0.014310" ixy="0" ixz="0" iyy="0.014310" iyz="0" izz="0.005400"/></inertial>
    <visual><origin xyz="0 0 0.10775"/><geometry><cylinder radius="0.06" length="0.2155"/></geometry></visual>
    <collision><origin xyz="0 0 0.10775"/><geometry><cylinder radius="0.06" length="0.2155"/></geometry></collision>
  </link>
  <joint name="iiwa_joint_3" type="revolute">
    <parent link="iiwa_link_2"/><child link="iiwa_link_3"/>
    <origin xyz="0 0 0.2045" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.9670597284" upper="2.9670597284" effort="176" velocity="1.745329"/>
  </joint>
  <link name="iiwa_link_4">
    <inertial><origin xyz="0 0 0.09225"/><mass value="2.7"/><inertia ixx="0.010089" ixy="0" ixz="0" iyy="0.010089" iyz="0" izz="0.004860"/></inertial>
    <visual><origin xyz="0 0 0.09225"/><geometry><cylinder radius="0.06" length="0.1845"/></geometry></visual>
    <collision><origin xyz="0 0 0.09225"/><geometry><cylinder radius="0.06" length="0.1845"/></geometry></collision>
  </link>
  <joint name="iiwa_joint_4" type="revolute">
    <parent link="iiwa_link_3"/><child link="iiwa_link_4"/>
    <origin xyz="0 0 0.2155" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-2.0943951024" upper="2.0943951024" effort="176" velocity="1.308997"/>
  </joint>
  <link name="iiwa_link_5">
    <inertial><origin xyz="0 0 0.10775"/><mass value="1.7"/><inertia ixx="0.008109" ixy="0" ixz="0" iyy="0.008109" iyz="0" izz="0.003060"/></inertial>
    <visual><origin xyz="0 0 0.10775"/><geometry><cylinder radius="0.06" length="0.2155"/></geometry></visual>
    <collision><origin xyz="0 0 0.10775"/><geometry><cylinder radius="0.06" length="0.2155"/></geometry></collision>
  </link>
  <joint name="iiwa_joint_5" type="revolute">
    <parent link="iiwa_link_4"/><child link="iiwa_link_5"/>
    <origin xyz="0 0 0.1845" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.9670597284" upper="2.9670597284" effort="110" velocity="2.268928"/>
  </joint>
  <link name="iiwa_link_6">
    <inertial><origin xyz="0 0 0.04050"/><mass value="1.8"/><inertia ixx="0.002604" ixy="0" ixz="0" iyy="0.002604" iyz="0" izz="0.003240"/></inertial>
    <visual><origin xyz="0 0 0.04050"/><geometry><cylinder radius="0.06" length="0.0810"/></geometry></visual>
    <collision><origin xyz="0 0 0.04050"/><geometry><cylinder radius="0.06" length="0.0810"/></geometry></collision>
  </link>
  <joint name="iiwa_joint_6" type="revolute">
    <parent link="iiwa_link_5"/><child link="iiwa_link_6"/>
    <origin xyz="0 0 0.2155" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.0943951024" upper="2.0943951024" effort="40" velocity="2.356194"/>
  </joint>
  <link name="iiwa_link_7">
    <inertial><origin xyz="0 0 0.02250"/><mass value="0.3"/><inertia ixx="0.000171" ixy="0" ixz="0" iyy="0.000171" iyz="0" izz="0.000240"/></inertial>
    <visual><origin xyz="0 0 0.02250"/><geometry><cylinder radius="0.04" length="0.0450"/></geometry></visual>
    <collision><origin xyz="0 0 0.02250"/><geometry><cylinder radius="0.04" length="0.0450"/></geometry></collision>
  </link>
  <joint name="iiwa_joint_7" type="revolute">
    <parent link="iiwa_link_6"/><child link="iiwa_link_7"/>
    <origin xyz="0 0 0.081" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.0543261910" upper="3.0543261910" effort="40" velocity="2.356194"/>
  </joint>
  <link name="iiwa_link_ee"/>
  <joint name="iiwa_joint_ee" type="fixed">
    <parent link="iiwa_link_7"/><child link="iiwa_link_ee"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
  </joint>
</robot>
