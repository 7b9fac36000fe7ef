<?xml version="1.0"?>
<!-- HRP-2-like biped legs (hrp2like). Kinematics, joint ranges, total mass and CoM height follow
     published HRP-2 figures; link masses, inertias, velocity limits and visuals are assumptions.
     See README.md in this directory for every value and its source. -->
<robot name="hrp2like">
  <material name="grey"><color rgba="0.7 0.7 0.75 1"/></material>
  <material name="dark"><color rgba="0.3 0.3 0.35 1"/></material>
  <link name="WAIST_LINK">
    <inertial>
      <origin xyz="-0.0049 0 0.322" rpy="0 0 0"/>
      <mass value="41.6"/>
      <inertia ixx="3.08533" ixy="0" ixz="0" iyy="2.53067" iyz="0" izz="1.17867"/>
    </inertial>
    <visual>
      <origin xyz="-0.0049 0 0.322"/>
      <geometry><box size="0.30 0.40 0.80"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry><box size="0.14 0.26 0.10"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="RLEG_HIP_Y" type="revolute">
    <parent link="WAIST_LINK"/>
    <child link="RLEG_LINK0"/>
    <origin xyz="0 -0.06 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.7853981633974483" upper="0.5235987755982988" velocity="3.87" effort="300.0"/>
  </joint>
  <link name="RLEG_LINK0">
    <inertial>
      <origin xyz="0 -0.0175 0.02" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00109333" ixy="0" ixz="0" iyy="0.000853333" iyz="0" izz="0.00109333"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.0175 0.02"/><geometry><box size="0.08 0.10 0.08"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="RLEG_HIP_R" type="revolute">
    <parent link="RLEG_LINK0"/>
    <child link="RLEG_LINK1"/>
    <origin xyz="0 -0.035 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6108652381980153" upper="0.3490658503988659" velocity="5.8" effort="300.0"/>
  </joint>
  <link name="RLEG_LINK1">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00133333" ixy="0" ixz="0" iyy="0.00133333" iyz="0" izz="0.00133333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0"/><geometry><box size="0.10 0.10 0.10"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="RLEG_HIP_P" type="revolute">
    <parent link="RLEG_LINK1"/>
    <child link="RLEG_LINK2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.181661564992912" upper="0.7330382858376184" velocity="5.8" effort="300.0"/>
  </joint>
  <link name="RLEG_LINK2">
    <inertial>
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.0252" ixy="0" ixz="0" iyy="0.0252" iyz="0" izz="0.0054"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15"/><geometry><cylinder radius="0.06" length="0.30"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="RLEG_KNEE" type="revolute">
    <parent link="RLEG_LINK2"/>
    <child link="RLEG_LINK3"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.03490658503988659" upper="2.6179938779914944" velocity="7.0" effort="300.0"/>
  </joint>
  <link name="RLEG_LINK3">
    <inertial>
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.01625" ixy="0" ixz="0" iyy="0.01625" iyz="0" izz="0.0025"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15"/><geometry><cylinder radius="0.05" length="0.30"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="RLEG_ANKLE_P" type="revolute">
    <parent link="RLEG_LINK3"/>
    <child link="RLEG_LINK4"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.3089969389957472" upper="0.7330382858376184" velocity="5.8" effort="300.0"/>
  </joint>
  <link name="RLEG_LINK4">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.00024" ixy="0" ixz="0" iyy="0.00024" iyz="0" izz="0.00024"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0"/><geometry><box size="0.06 0.06 0.06"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="RLEG_ANKLE_R" type="revolute">
    <parent link="RLEG_LINK4"/>
    <child link="RLEG_LINK5"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.3490658503988659" upper="0.6108652381980153" velocity="4.8" effort="300.0"/>
  </joint>
  <link name="RLEG_LINK5">
    <inertial>
      <origin xyz="0.0315 0 -0.07" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.0023944" ixy="0" ixz="0" iyy="0.0051989" iyz="0" izz="0.0066133"/>
    </inertial>
    <visual>
      <origin xyz="0.0315 0 -0.07"/><geometry><box size="0.217 0.138 0.07"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="r_sole_joint" type="fixed">
    <parent link="RLEG_LINK5"/>
    <child link="r_sole"/>
    <origin xyz="0 0 -0.105" rpy="0 0 0"/>
  </joint>
  <link name="r_sole"/>
  <joint name="LLEG_HIP_Y" type="revolute">
    <parent link="WAIST_LINK"/>
    <child link="LLEG_LINK0"/>
    <origin xyz="0 0.06 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.5235987755982988" upper="0.7853981633974483" velocity="3.87" effort="300.0"/>
  </joint>
  <link name="LLEG_LINK0">
    <inertial>
      <origin xyz="0 0.0175 0.02" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00109333" ixy="0" ixz="0" iyy="0.000853333" iyz="0" izz="0.00109333"/>
    </inertial>
    <visual>
      <origin xyz="0 0.0175 0.02"/><geometry><box size="0.08 0.10 0.08"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="LLEG_HIP_R" type="revolute">
    <parent link="LLEG_LINK0"/>
    <child link="LLEG_LINK1"/>
    <origin xyz="0 0.035 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.3490658503988659" upper="0.6108652381980153" velocity="5.8" effort="300.0"/>
  </joint>
  <link name="LLEG_LINK1">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00133333" ixy="0" ixz="0" iyy="0.00133333" iyz="0" izz="0.00133333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0"/><geometry><box size="0.10 0.10 0.10"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="LLEG_HIP_P" type="revolute">
    <parent link="LLEG_LINK1"/>
    <child link="LLEG_LINK2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.181661564992912" upper="0.7330382858376184" velocity="5.8" effort="300.0"/>
  </joint>
  <link name="LLEG_LINK2">
    <inertial>
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.0252" ixy="0" ixz="0" iyy="0.0252" iyz="0" izz="0.0054"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15"/><geometry><cylinder radius="0.06" length="0.30"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="LLEG_KNEE" type="revolute">
    <parent link="LLEG_LINK2"/>
    <child link="LLEG_LINK3"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.03490658503988659" upper="2.6179938779914944" velocity="7.0" effort="300.0"/>
  </joint>
  <link name="LLEG_LINK3">
    <inertial>
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.01625" ixy="0" ixz="0" iyy="0.01625" iyz="0" izz="0.0025"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15"/><geometry><cylinder radius="0.05" length="0.30"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="LLEG_ANKLE_P" type="revolute">
    <parent link="LLEG_LINK3"/>
    <child link="LLEG_LINK4"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.3089969389957472" upper="0.7330382858376184" velocity="5.8" effort="300.0"/>
  </joint>
  <link name="LLEG_LINK4">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.00024" ixy="0" ixz="0" iyy="0.00024" iyz="0" izz="0.00024"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0"/><geometry><box size="0.06 0.06 0.06"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="LLEG_ANKLE_R" type="revolute">
    <parent link="LLEG_LINK4"/>
    <child link="LLEG_LINK5"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6108652381980153" upper="0.3490658503988659" velocity="4.8" effort="300.0"/>
  </joint>
  <link name="LLEG_LINK5">
    <inertial>
      <origin xyz="0.0315 0 -0.07" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.0023944" ixy="0" ixz="0" iyy="0.0051989" iyz="0" izz="0.0066133"/>
    </inertial>
    <visual>
      <origin xyz="0.0315 0 -0.07"/><geometry><box size="0.217 0.138 0.07"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="l_sole_joint" type="fixed">
    <parent link="LLEG_LINK5"/>
    <child link="l_sole"/>
    <origin xyz="0 0 -0.105" rpy="0 0 0"/>
  </joint>
  <link name="l_sole"/>
</robot>
