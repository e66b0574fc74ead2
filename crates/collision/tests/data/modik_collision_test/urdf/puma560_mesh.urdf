<?xml version="1.0"?>
<!-- tests/data/cases/puma560 with every cylinder replaced by a scaled 16-gon prism mesh
     (crates/collision tests and benchmark); base_link uses the OBJ copy by a relative path -->
<robot name="puma560">
  <link name="base_link">
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><mesh filename="package://modik_collision_test/meshes/prism16.stl" scale="0.072 0.072 0.18"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><mesh filename="../meshes/prism16.obj" scale="0.072 0.072 0.18"/></geometry>
    </collision>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="0.0 0.0 0.6718299999999999" rpy="1.5707963267948966 0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" iyy="0.35" izz="0.0" ixy="0.0" iyz="0.0" ixz="0.0"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><mesh filename="package://modik_collision_test/meshes/prism16.stl" scale="0.048 0.048 0.12"/></geometry>
    </visual>
    <visual>
      <origin xyz="0.0 0.0 0.33591499999999996" rpy="0.0 0.0 0.0"/>
      <geometry><mesh filename="package://modik_collision_test/meshes/prism16.stl" scale="0.04 0.04 0.6718299999999999"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><mesh filename="package://modik_collision_test/meshes/prism16.stl" scale="0.048 0.048 0.12"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.0 0.0 0.33591499999999996" rpy="0.0 0.0 0.0"/>
      <geometry><mesh filename="package://modik_collision_test/meshes/prism16.stl" scale="0.04 0.04 0.6718299999999999"/></geometry>
    </collision>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="100.0" velocity="3.0"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.068 0.006 0.2275" rpy="0.0 0.0 0.0"/>
      <mass value="17.4"/>
      <inertia ixx="0.13" iyy="0.524" izz="0.539" ixy="0.0" iyz="0.0" ixz="0.0"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><mesh filename="package://modik_collision_test/meshes/prism16.stl" scale="0.048 0.048 0.12"/></geometry>
    </visual>
    <visual>
      <origin xyz="0.2159 0.0 0.0" rpy="0.0 1.5707963267948966 0.0"/>
      <geometry><mesh filename="package://modik_collision_test/meshes/prism16.stl" scale="0.04 0.04 0.4318"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><mesh filename="package://modik_collision_test/meshes/prism16.stl" scale="0.048 0.048 0.12"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.2159 0.0 0.0" rpy="0.0 1.5707963267948966 0.0"/>
      <geometry><mesh filename="package://modik_collision_test/meshes/prism16.stl" scale="0.04 0.04 0.4318"/></geometry>
    </collision>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.0 0.0 0.6718299999999999" rpy="1.5707963267948966 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="100.0" velocity="3.0"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0.0 0.07 0.16415" rpy="-1.5707963267948966 0.0 0.0"/>
      <mass value="4.8"/>
      <inertia ixx="0.066" iyy="0.086" izz="0.0125" ixy="0.0" iyz="0.0" ixz="0.0"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><mesh filename="package://modik_collision_test/meshes/prism16.stl" scale="0.048 0.048 0.12"/></geometry>
    </visual>
    <visual>
      <origin xyz="0.01015 0.0 0.075025" rpy="0.0 0.13447179528216185 0.0"/>
      <geometry><mesh filename="package://modik_collision_test/meshes/prism16.stl" scale="0.04 0.04 0.15141694918337245"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><mesh filename="package://modik_collision_test/meshes/prism16.stl" scale="0.048 0.048 0.12"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.01015 0.0 0.075025" rpy="0.0 0.13447179528216185 0.0"/>
      <geometry><mesh filename="package://modik_collision_test/meshes/prism16.stl" scale="0.04 0.04 0.15141694918337245"/></geometry>
    </collision>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.4318 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="100.0" velocity="3.0"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0.0 1.1634144591899855e-18 0.45080000000000003" rpy="1.5707963267948966 0.0 0.0"/>
      <mass value="0.82"/>
      <inertia ixx="0.0018" iyy="0.0013" izz="0.0018" ixy="0.0" iyz="0.0" ixz="0.0"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><mesh filename="package://modik_collision_test/meshes/prism16.stl" scale="0.048 0.048 0.12"/></geometry>
    </visual>
    <visual>
      <origin xyz="0.0 0.0 0.2159" rpy="0.0 0.0 0.0"/>
      <geometry><mesh filename="package://modik_collision_test/meshes/prism16.stl" scale="0.04 0.04 0.4318"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><mesh filename="package://modik_collision_test/meshes/prism16.stl" scale="0.048 0.048 0.12"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.0 0.0 0.2159" rpy="0.0 0.0 0.0"/>
      <geometry><mesh filename="package://modik_collision_test/meshes/prism16.stl" scale="0.04 0.04 0.4318"/></geometry>
    </collision>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.0203 0.0 0.15005" rpy="-1.5707963267948966 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="100.0" velocity="3.0"/>
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
      <mass value="0.34"/>
      <inertia ixx="0.0003" iyy="0.0004" izz="0.0003" ixy="0.0" iyz="0.0" ixz="0.0"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><mesh filename="package://modik_collision_test/meshes/prism16.stl" scale="0.048 0.048 0.12"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><mesh filename="package://modik_collision_test/meshes/prism16.stl" scale="0.048 0.048 0.12"/></geometry>
    </collision>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0.0 0.0 0.4318" rpy="1.5707963267948966 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="100.0" velocity="3.0"/>
  </joint>
  <link name="link6">
    <inertial>
      <origin xyz="0.0 0.0 0.032" rpy="0.0 0.0 0.0"/>
      <mass value="0.09"/>
      <inertia ixx="0.00015" iyy="0.00015" izz="4e-05" ixy="0.0" iyz="0.0" ixz="0.0"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><mesh filename="package://modik_collision_test/meshes/prism16.stl" scale="0.048 0.048 0.12"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><mesh filename="package://modik_collision_test/meshes/prism16.stl" scale="0.048 0.048 0.12"/></geometry>
    </collision>
  </link>
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0.0 0.0 0.0" rpy="-1.5707963267948966 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="100.0" velocity="3.0"/>
  </joint>
  <link name="tool0">
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><mesh filename="package://modik_collision_test/meshes/prism16.stl" scale="0.024 0.024 0.06"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><mesh filename="package://modik_collision_test/meshes/prism16.stl" scale="0.024 0.024 0.06"/></geometry>
    </collision>
  </link>
  <joint name="tool0_fixed_joint" type="fixed">
    <parent link="link6"/>
    <child link="tool0"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
  </joint>
</robot>
