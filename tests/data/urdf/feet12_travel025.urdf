<?xml version="1.0"?>
<!-- monodrive robot, generated from its parameters by `monodrive urdf`. M1 = 2 kg, M2 = 2 kg, ls = 0.6 m, k = 250 N/m, r0 = 0.15 m, lp = 0.07 m, N = 12 feet per wheel. -->
<robot name="monodrive">
  <material name="steel"><color rgba="0.6 0.6 0.65 1"/></material>
  <material name="hub"><color rgba="0.2 0.4 0.8 1"/></material>
  <material name="foot"><color rgba="0.1 0.1 0.1 1"/></material>
  <material name="frame"><color rgba="0.85 0.55 0.1 1"/></material>
  <material name="carriage"><color rgba="0.8 0.2 0.2 1"/></material>
  <link name="shaft">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1.46"/><inertia ixx="0.0438365" ixy="0" ixz="0" iyy="0.000073" iyz="0" izz="0.0438365"/></inertial>
    <visual><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.01" length="0.6"/></geometry><material name="steel"/></visual>
  </link>
  <link name="hub_1">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.1"/><inertia ixx="0.000023333333333333332" ixy="0" ixz="0" iyy="0.000044999999999999996" iyz="0" izz="0.000023333333333333332"/></inertial>
    <visual><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.03" length="0.01"/></geometry><material name="hub"/></visual>
  </link>
  <joint name="hub_1_mount" type="fixed">
    <parent link="shaft"/>
    <child link="hub_1"/>
    <origin xyz="0 -0.3 0" rpy="0 0 0"/>
  </joint>
  <link name="foot_1_0">
    <inertial><origin xyz="0 0 0.0015" rpy="0 0 0"/><mass value="0.01"/><inertia ixx="0.000000009000000000000001" ixy="0" ixz="0" iyy="0.000000009000000000000001" iyz="0" izz="0.000000009000000000000001"/></inertial>
    <visual><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry><material name="foot"/></visual>
    <visual><origin xyz="0 0 0.0375" rpy="0 0 0"/><geometry><cylinder radius="0.002" length="0.075"/></geometry><material name="steel"/></visual>
    <collision><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry></collision>
  </link>
  <joint name="foot_1_0_slide" type="prismatic">
    <parent link="hub_1"/>
    <child link="foot_1_0"/>
    <origin xyz="0 0 0" rpy="0 0.2617993877991494 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.003" upper="0.22499999999999998" effort="1000" velocity="100"/>
    <dynamics damping="10" friction="0"/>
  </joint>
  <link name="foot_1_1">
    <inertial><origin xyz="0 0 0.0015" rpy="0 0 0"/><mass value="0.01"/><inertia ixx="0.000000009000000000000001" ixy="0" ixz="0" iyy="0.000000009000000000000001" iyz="0" izz="0.000000009000000000000001"/></inertial>
    <visual><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry><material name="foot"/></visual>
    <visual><origin xyz="0 0 0.0375" rpy="0 0 0"/><geometry><cylinder radius="0.002" length="0.075"/></geometry><material name="steel"/></visual>
    <collision><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry></collision>
  </link>
  <joint name="foot_1_1_slide" type="prismatic">
    <parent link="hub_1"/>
    <child link="foot_1_1"/>
    <origin xyz="0 0 0" rpy="0 0.7853981633974483 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.003" upper="0.22499999999999998" effort="1000" velocity="100"/>
    <mimic joint="foot_1_0_slide" multiplier="1" offset="0"/>
  </joint>
  <link name="foot_1_2">
    <inertial><origin xyz="0 0 0.0015" rpy="0 0 0"/><mass value="0.01"/><inertia ixx="0.000000009000000000000001" ixy="0" ixz="0" iyy="0.000000009000000000000001" iyz="0" izz="0.000000009000000000000001"/></inertial>
    <visual><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry><material name="foot"/></visual>
    <visual><origin xyz="0 0 0.0375" rpy="0 0 0"/><geometry><cylinder radius="0.002" length="0.075"/></geometry><material name="steel"/></visual>
    <collision><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry></collision>
  </link>
  <joint name="foot_1_2_slide" type="prismatic">
    <parent link="hub_1"/>
    <child link="foot_1_2"/>
    <origin xyz="0 0 0" rpy="0 1.3089969389957472 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.003" upper="0.22499999999999998" effort="1000" velocity="100"/>
    <mimic joint="foot_1_0_slide" multiplier="1" offset="0"/>
  </joint>
  <link name="foot_1_3">
    <inertial><origin xyz="0 0 0.0015" rpy="0 0 0"/><mass value="0.01"/><inertia ixx="0.000000009000000000000001" ixy="0" ixz="0" iyy="0.000000009000000000000001" iyz="0" izz="0.000000009000000000000001"/></inertial>
    <visual><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry><material name="foot"/></visual>
    <visual><origin xyz="0 0 0.0375" rpy="0 0 0"/><geometry><cylinder radius="0.002" length="0.075"/></geometry><material name="steel"/></visual>
    <collision><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry></collision>
  </link>
  <joint name="foot_1_3_slide" type="prismatic">
    <parent link="hub_1"/>
    <child link="foot_1_3"/>
    <origin xyz="0 0 0" rpy="0 1.832595714594046 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.003" upper="0.22499999999999998" effort="1000" velocity="100"/>
    <mimic joint="foot_1_0_slide" multiplier="1" offset="0"/>
  </joint>
  <link name="foot_1_4">
    <inertial><origin xyz="0 0 0.0015" rpy="0 0 0"/><mass value="0.01"/><inertia ixx="0.000000009000000000000001" ixy="0" ixz="0" iyy="0.000000009000000000000001" iyz="0" izz="0.000000009000000000000001"/></inertial>
    <visual><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry><material name="foot"/></visual>
    <visual><origin xyz="0 0 0.0375" rpy="0 0 0"/><geometry><cylinder radius="0.002" length="0.075"/></geometry><material name="steel"/></visual>
    <collision><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry></collision>
  </link>
  <joint name="foot_1_4_slide" type="prismatic">
    <parent link="hub_1"/>
    <child link="foot_1_4"/>
    <origin xyz="0 0 0" rpy="0 2.356194490192345 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.003" upper="0.22499999999999998" effort="1000" velocity="100"/>
    <mimic joint="foot_1_0_slide" multiplier="1" offset="0"/>
  </joint>
  <link name="foot_1_5">
    <inertial><origin xyz="0 0 0.0015" rpy="0 0 0"/><mass value="0.01"/><inertia ixx="0.000000009000000000000001" ixy="0" ixz="0" iyy="0.000000009000000000000001" iyz="0" izz="0.000000009000000000000001"/></inertial>
    <visual><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry><material name="foot"/></visual>
    <visual><origin xyz="0 0 0.0375" rpy="0 0 0"/><geometry><cylinder radius="0.002" length="0.075"/></geometry><material name="steel"/></visual>
    <collision><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry></collision>
  </link>
  <joint name="foot_1_5_slide" type="prismatic">
    <parent link="hub_1"/>
    <child link="foot_1_5"/>
    <origin xyz="0 0 0" rpy="0 2.8797932657906435 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.003" upper="0.22499999999999998" effort="1000" velocity="100"/>
    <mimic joint="foot_1_0_slide" multiplier="1" offset="0"/>
  </joint>
  <link name="foot_1_6">
    <inertial><origin xyz="0 0 0.0015" rpy="0 0 0"/><mass value="0.01"/><inertia ixx="0.000000009000000000000001" ixy="0" ixz="0" iyy="0.000000009000000000000001" iyz="0" izz="0.000000009000000000000001"/></inertial>
    <visual><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry><material name="foot"/></visual>
    <visual><origin xyz="0 0 0.0375" rpy="0 0 0"/><geometry><cylinder radius="0.002" length="0.075"/></geometry><material name="steel"/></visual>
    <collision><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry></collision>
  </link>
  <joint name="foot_1_6_slide" type="prismatic">
    <parent link="hub_1"/>
    <child link="foot_1_6"/>
    <origin xyz="0 0 0" rpy="0 3.4033920413889427 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.003" upper="0.22499999999999998" effort="1000" velocity="100"/>
    <mimic joint="foot_1_0_slide" multiplier="1" offset="0"/>
  </joint>
  <link name="foot_1_7">
    <inertial><origin xyz="0 0 0.0015" rpy="0 0 0"/><mass value="0.01"/><inertia ixx="0.000000009000000000000001" ixy="0" ixz="0" iyy="0.000000009000000000000001" iyz="0" izz="0.000000009000000000000001"/></inertial>
    <visual><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry><material name="foot"/></visual>
    <visual><origin xyz="0 0 0.0375" rpy="0 0 0"/><geometry><cylinder radius="0.002" length="0.075"/></geometry><material name="steel"/></visual>
    <collision><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry></collision>
  </link>
  <joint name="foot_1_7_slide" type="prismatic">
    <parent link="hub_1"/>
    <child link="foot_1_7"/>
    <origin xyz="0 0 0" rpy="0 3.926990816987241 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.003" upper="0.22499999999999998" effort="1000" velocity="100"/>
    <mimic joint="foot_1_0_slide" multiplier="1" offset="0"/>
  </joint>
  <link name="foot_1_8">
    <inertial><origin xyz="0 0 0.0015" rpy="0 0 0"/><mass value="0.01"/><inertia ixx="0.000000009000000000000001" ixy="0" ixz="0" iyy="0.000000009000000000000001" iyz="0" izz="0.000000009000000000000001"/></inertial>
    <visual><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry><material name="foot"/></visual>
    <visual><origin xyz="0 0 0.0375" rpy="0 0 0"/><geometry><cylinder radius="0.002" length="0.075"/></geometry><material name="steel"/></visual>
    <collision><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry></collision>
  </link>
  <joint name="foot_1_8_slide" type="prismatic">
    <parent link="hub_1"/>
    <child link="foot_1_8"/>
    <origin xyz="0 0 0" rpy="0 4.4505895925855405 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.003" upper="0.22499999999999998" effort="1000" velocity="100"/>
    <mimic joint="foot_1_0_slide" multiplier="1" offset="0"/>
  </joint>
  <link name="foot_1_9">
    <inertial><origin xyz="0 0 0.0015" rpy="0 0 0"/><mass value="0.01"/><inertia ixx="0.000000009000000000000001" ixy="0" ixz="0" iyy="0.000000009000000000000001" iyz="0" izz="0.000000009000000000000001"/></inertial>
    <visual><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry><material name="foot"/></visual>
    <visual><origin xyz="0 0 0.0375" rpy="0 0 0"/><geometry><cylinder radius="0.002" length="0.075"/></geometry><material name="steel"/></visual>
    <collision><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry></collision>
  </link>
  <joint name="foot_1_9_slide" type="prismatic">
    <parent link="hub_1"/>
    <child link="foot_1_9"/>
    <origin xyz="0 0 0" rpy="0 4.974188368183839 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.003" upper="0.22499999999999998" effort="1000" velocity="100"/>
    <mimic joint="foot_1_0_slide" multiplier="1" offset="0"/>
  </joint>
  <link name="foot_1_10">
    <inertial><origin xyz="0 0 0.0015" rpy="0 0 0"/><mass value="0.01"/><inertia ixx="0.000000009000000000000001" ixy="0" ixz="0" iyy="0.000000009000000000000001" iyz="0" izz="0.000000009000000000000001"/></inertial>
    <visual><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry><material name="foot"/></visual>
    <visual><origin xyz="0 0 0.0375" rpy="0 0 0"/><geometry><cylinder radius="0.002" length="0.075"/></geometry><material name="steel"/></visual>
    <collision><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry></collision>
  </link>
  <joint name="foot_1_10_slide" type="prismatic">
    <parent link="hub_1"/>
    <child link="foot_1_10"/>
    <origin xyz="0 0 0" rpy="0 5.497787143782138 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.003" upper="0.22499999999999998" effort="1000" velocity="100"/>
    <mimic joint="foot_1_0_slide" multiplier="1" offset="0"/>
  </joint>
  <link name="foot_1_11">
    <inertial><origin xyz="0 0 0.0015" rpy="0 0 0"/><mass value="0.01"/><inertia ixx="0.000000009000000000000001" ixy="0" ixz="0" iyy="0.000000009000000000000001" iyz="0" izz="0.000000009000000000000001"/></inertial>
    <visual><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry><material name="foot"/></visual>
    <visual><origin xyz="0 0 0.0375" rpy="0 0 0"/><geometry><cylinder radius="0.002" length="0.075"/></geometry><material name="steel"/></visual>
    <collision><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry></collision>
  </link>
  <joint name="foot_1_11_slide" type="prismatic">
    <parent link="hub_1"/>
    <child link="foot_1_11"/>
    <origin xyz="0 0 0" rpy="0 6.021385919380436 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.003" upper="0.22499999999999998" effort="1000" velocity="100"/>
    <mimic joint="foot_1_0_slide" multiplier="1" offset="0"/>
  </joint>
  <link name="hub_2">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.1"/><inertia ixx="0.000023333333333333332" ixy="0" ixz="0" iyy="0.000044999999999999996" iyz="0" izz="0.000023333333333333332"/></inertial>
    <visual><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.03" length="0.01"/></geometry><material name="hub"/></visual>
  </link>
  <joint name="hub_2_mount" type="fixed">
    <parent link="shaft"/>
    <child link="hub_2"/>
    <origin xyz="0 0.3 0" rpy="0 0 0"/>
  </joint>
  <link name="foot_2_0">
    <inertial><origin xyz="0 0 0.0015" rpy="0 0 0"/><mass value="0.01"/><inertia ixx="0.000000009000000000000001" ixy="0" ixz="0" iyy="0.000000009000000000000001" iyz="0" izz="0.000000009000000000000001"/></inertial>
    <visual><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry><material name="foot"/></visual>
    <visual><origin xyz="0 0 0.0375" rpy="0 0 0"/><geometry><cylinder radius="0.002" length="0.075"/></geometry><material name="steel"/></visual>
    <collision><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry></collision>
  </link>
  <joint name="foot_2_0_slide" type="prismatic">
    <parent link="hub_2"/>
    <child link="foot_2_0"/>
    <origin xyz="0 0 0" rpy="0 0.2617993877991494 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.003" upper="0.22499999999999998" effort="1000" velocity="100"/>
    <dynamics damping="10" friction="0"/>
  </joint>
  <link name="foot_2_1">
    <inertial><origin xyz="0 0 0.0015" rpy="0 0 0"/><mass value="0.01"/><inertia ixx="0.000000009000000000000001" ixy="0" ixz="0" iyy="0.000000009000000000000001" iyz="0" izz="0.000000009000000000000001"/></inertial>
    <visual><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry><material name="foot"/></visual>
    <visual><origin xyz="0 0 0.0375" rpy="0 0 0"/><geometry><cylinder radius="0.002" length="0.075"/></geometry><material name="steel"/></visual>
    <collision><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry></collision>
  </link>
  <joint name="foot_2_1_slide" type="prismatic">
    <parent link="hub_2"/>
    <child link="foot_2_1"/>
    <origin xyz="0 0 0" rpy="0 0.7853981633974483 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.003" upper="0.22499999999999998" effort="1000" velocity="100"/>
    <mimic joint="foot_2_0_slide" multiplier="1" offset="0"/>
  </joint>
  <link name="foot_2_2">
    <inertial><origin xyz="0 0 0.0015" rpy="0 0 0"/><mass value="0.01"/><inertia ixx="0.000000009000000000000001" ixy="0" ixz="0" iyy="0.000000009000000000000001" iyz="0" izz="0.000000009000000000000001"/></inertial>
    <visual><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry><material name="foot"/></visual>
    <visual><origin xyz="0 0 0.0375" rpy="0 0 0"/><geometry><cylinder radius="0.002" length="0.075"/></geometry><material name="steel"/></visual>
    <collision><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry></collision>
  </link>
  <joint name="foot_2_2_slide" type="prismatic">
    <parent link="hub_2"/>
    <child link="foot_2_2"/>
    <origin xyz="0 0 0" rpy="0 1.3089969389957472 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.003" upper="0.22499999999999998" effort="1000" velocity="100"/>
    <mimic joint="foot_2_0_slide" multiplier="1" offset="0"/>
  </joint>
  <link name="foot_2_3">
    <inertial><origin xyz="0 0 0.0015" rpy="0 0 0"/><mass value="0.01"/><inertia ixx="0.000000009000000000000001" ixy="0" ixz="0" iyy="0.000000009000000000000001" iyz="0" izz="0.000000009000000000000001"/></inertial>
    <visual><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry><material name="foot"/></visual>
    <visual><origin xyz="0 0 0.0375" rpy="0 0 0"/><geometry><cylinder radius="0.002" length="0.075"/></geometry><material name="steel"/></visual>
    <collision><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry></collision>
  </link>
  <joint name="foot_2_3_slide" type="prismatic">
    <parent link="hub_2"/>
    <child link="foot_2_3"/>
    <origin xyz="0 0 0" rpy="0 1.832595714594046 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.003" upper="0.22499999999999998" effort="1000" velocity="100"/>
    <mimic joint="foot_2_0_slide" multiplier="1" offset="0"/>
  </joint>
  <link name="foot_2_4">
    <inertial><origin xyz="0 0 0.0015" rpy="0 0 0"/><mass value="0.01"/><inertia ixx="0.000000009000000000000001" ixy="0" ixz="0" iyy="0.000000009000000000000001" iyz="0" izz="0.000000009000000000000001"/></inertial>
    <visual><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry><material name="foot"/></visual>
    <visual><origin xyz="0 0 0.0375" rpy="0 0 0"/><geometry><cylinder radius="0.002" length="0.075"/></geometry><material name="steel"/></visual>
    <collision><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry></collision>
  </link>
  <joint name="foot_2_4_slide" type="prismatic">
    <parent link="hub_2"/>
    <child link="foot_2_4"/>
    <origin xyz="0 0 0" rpy="0 2.356194490192345 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.003" upper="0.22499999999999998" effort="1000" velocity="100"/>
    <mimic joint="foot_2_0_slide" multiplier="1" offset="0"/>
  </joint>
  <link name="foot_2_5">
    <inertial><origin xyz="0 0 0.0015" rpy="0 0 0"/><mass value="0.01"/><inertia ixx="0.000000009000000000000001" ixy="0" ixz="0" iyy="0.000000009000000000000001" iyz="0" izz="0.000000009000000000000001"/></inertial>
    <visual><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry><material name="foot"/></visual>
    <visual><origin xyz="0 0 0.0375" rpy="0 0 0"/><geometry><cylinder radius="0.002" length="0.075"/></geometry><material name="steel"/></visual>
    <collision><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry></collision>
  </link>
  <joint name="foot_2_5_slide" type="prismatic">
    <parent link="hub_2"/>
    <child link="foot_2_5"/>
    <origin xyz="0 0 0" rpy="0 2.8797932657906435 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.003" upper="0.22499999999999998" effort="1000" velocity="100"/>
    <mimic joint="foot_2_0_slide" multiplier="1" offset="0"/>
  </joint>
  <link name="foot_2_6">
    <inertial><origin xyz="0 0 0.0015" rpy="0 0 0"/><mass value="0.01"/><inertia ixx="0.000000009000000000000001" ixy="0" ixz="0" iyy="0.000000009000000000000001" iyz="0" izz="0.000000009000000000000001"/></inertial>
    <visual><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry><material name="foot"/></visual>
    <visual><origin xyz="0 0 0.0375" rpy="0 0 0"/><geometry><cylinder radius="0.002" length="0.075"/></geometry><material name="steel"/></visual>
    <collision><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry></collision>
  </link>
  <joint name="foot_2_6_slide" type="prismatic">
    <parent link="hub_2"/>
    <child link="foot_2_6"/>
    <origin xyz="0 0 0" rpy="0 3.4033920413889427 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.003" upper="0.22499999999999998" effort="1000" velocity="100"/>
    <mimic joint="foot_2_0_slide" multiplier="1" offset="0"/>
  </joint>
  <link name="foot_2_7">
    <inertial><origin xyz="0 0 0.0015" rpy="0 0 0"/><mass value="0.01"/><inertia ixx="0.000000009000000000000001" ixy="0" ixz="0" iyy="0.000000009000000000000001" iyz="0" izz="0.000000009000000000000001"/></inertial>
    <visual><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry><material name="foot"/></visual>
    <visual><origin xyz="0 0 0.0375" rpy="0 0 0"/><geometry><cylinder radius="0.002" length="0.075"/></geometry><material name="steel"/></visual>
    <collision><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry></collision>
  </link>
  <joint name="foot_2_7_slide" type="prismatic">
    <parent link="hub_2"/>
    <child link="foot_2_7"/>
    <origin xyz="0 0 0" rpy="0 3.926990816987241 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.003" upper="0.22499999999999998" effort="1000" velocity="100"/>
    <mimic joint="foot_2_0_slide" multiplier="1" offset="0"/>
  </joint>
  <link name="foot_2_8">
    <inertial><origin xyz="0 0 0.0015" rpy="0 0 0"/><mass value="0.01"/><inertia ixx="0.000000009000000000000001" ixy="0" ixz="0" iyy="0.000000009000000000000001" iyz="0" izz="0.000000009000000000000001"/></inertial>
    <visual><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry><material name="foot"/></visual>
    <visual><origin xyz="0 0 0.0375" rpy="0 0 0"/><geometry><cylinder radius="0.002" length="0.075"/></geometry><material name="steel"/></visual>
    <collision><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry></collision>
  </link>
  <joint name="foot_2_8_slide" type="prismatic">
    <parent link="hub_2"/>
    <child link="foot_2_8"/>
    <origin xyz="0 0 0" rpy="0 4.4505895925855405 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.003" upper="0.22499999999999998" effort="1000" velocity="100"/>
    <mimic joint="foot_2_0_slide" multiplier="1" offset="0"/>
  </joint>
  <link name="foot_2_9">
    <inertial><origin xyz="0 0 0.0015" rpy="0 0 0"/><mass value="0.01"/><inertia ixx="0.000000009000000000000001" ixy="0" ixz="0" iyy="0.000000009000000000000001" iyz="0" izz="0.000000009000000000000001"/></inertial>
    <visual><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry><material name="foot"/></visual>
    <visual><origin xyz="0 0 0.0375" rpy="0 0 0"/><geometry><cylinder radius="0.002" length="0.075"/></geometry><material name="steel"/></visual>
    <collision><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry></collision>
  </link>
  <joint name="foot_2_9_slide" type="prismatic">
    <parent link="hub_2"/>
    <child link="foot_2_9"/>
    <origin xyz="0 0 0" rpy="0 4.974188368183839 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.003" upper="0.22499999999999998" effort="1000" velocity="100"/>
    <mimic joint="foot_2_0_slide" multiplier="1" offset="0"/>
  </joint>
  <link name="foot_2_10">
    <inertial><origin xyz="0 0 0.0015" rpy="0 0 0"/><mass value="0.01"/><inertia ixx="0.000000009000000000000001" ixy="0" ixz="0" iyy="0.000000009000000000000001" iyz="0" izz="0.000000009000000000000001"/></inertial>
    <visual><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry><material name="foot"/></visual>
    <visual><origin xyz="0 0 0.0375" rpy="0 0 0"/><geometry><cylinder radius="0.002" length="0.075"/></geometry><material name="steel"/></visual>
    <collision><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry></collision>
  </link>
  <joint name="foot_2_10_slide" type="prismatic">
    <parent link="hub_2"/>
    <child link="foot_2_10"/>
    <origin xyz="0 0 0" rpy="0 5.497787143782138 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.003" upper="0.22499999999999998" effort="1000" velocity="100"/>
    <mimic joint="foot_2_0_slide" multiplier="1" offset="0"/>
  </joint>
  <link name="foot_2_11">
    <inertial><origin xyz="0 0 0.0015" rpy="0 0 0"/><mass value="0.01"/><inertia ixx="0.000000009000000000000001" ixy="0" ixz="0" iyy="0.000000009000000000000001" iyz="0" izz="0.000000009000000000000001"/></inertial>
    <visual><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry><material name="foot"/></visual>
    <visual><origin xyz="0 0 0.0375" rpy="0 0 0"/><geometry><cylinder radius="0.002" length="0.075"/></geometry><material name="steel"/></visual>
    <collision><origin xyz="0 0 0.0015" rpy="0 0 0"/><geometry><sphere radius="0.0015"/></geometry></collision>
  </link>
  <joint name="foot_2_11_slide" type="prismatic">
    <parent link="hub_2"/>
    <child link="foot_2_11"/>
    <origin xyz="0 0 0" rpy="0 6.021385919380436 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.003" upper="0.22499999999999998" effort="1000" velocity="100"/>
    <mimic joint="foot_2_0_slide" multiplier="1" offset="0"/>
  </joint>
  <link name="frame">
    <inertial><origin xyz="0 0 -0" rpy="0 0 0"/><mass value="0.1"/><inertia ixx="0.00008666666666666668" ixy="0" ixz="0" iyy="0.0000066666666666666675" iyz="0" izz="0.00008666666666666668"/></inertial>
    <visual><origin xyz="0 0 -0.07" rpy="0 0 0"/><geometry><box size="0.02 0.1 0.02"/></geometry><material name="frame"/></visual>
    <visual><origin xyz="0 0 -0.035" rpy="0 0 0"/><geometry><box size="0.01 0.01 0.07"/></geometry><material name="frame"/></visual>
  </link>
  <joint name="motor" type="continuous">
    <parent link="shaft"/>
    <child link="frame"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <!-- about -y, so that a positive motor angle swings the pendulum forward (+x) -->
    <axis xyz="0 -1 0"/>
    <limit effort="10" velocity="100"/>
  </joint>
  <link name="carriage">
    <inertial><origin xyz="0 0 -0.07" rpy="0 0 0"/><mass value="2"/><inertia ixx="0.0008666666666666666" ixy="0" ixz="0" iyy="0.0008666666666666666" iyz="0" izz="0.0012"/></inertial>
    <visual><origin xyz="0 0 -0.07" rpy="0 0 0"/><geometry><box size="0.06 0.06 0.04"/></geometry><material name="carriage"/></visual>
  </link>
  <joint name="carriage_slide" type="prismatic">
    <parent link="frame"/>
    <child link="carriage"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.25" upper="0.25" effort="1000" velocity="0.15"/>
  </joint>
  <gazebo reference="foot_1_0_slide">
    <springStiffness>250</springStiffness>
    <springReference>0.15</springReference>
  </gazebo>
  <gazebo reference="foot_2_0_slide">
    <springStiffness>250</springStiffness>
    <springReference>0.15</springReference>
  </gazebo>
  <gazebo reference="foot_1_0"><mu1>1</mu1><mu2>1</mu2></gazebo>
  <gazebo reference="foot_1_1"><mu1>1</mu1><mu2>1</mu2></gazebo>
  <gazebo reference="foot_1_2"><mu1>1</mu1><mu2>1</mu2></gazebo>
  <gazebo reference="foot_1_3"><mu1>1</mu1><mu2>1</mu2></gazebo>
  <gazebo reference="foot_1_4"><mu1>1</mu1><mu2>1</mu2></gazebo>
  <gazebo reference="foot_1_5"><mu1>1</mu1><mu2>1</mu2></gazebo>
  <gazebo reference="foot_1_6"><mu1>1</mu1><mu2>1</mu2></gazebo>
  <gazebo reference="foot_1_7"><mu1>1</mu1><mu2>1</mu2></gazebo>
  <gazebo reference="foot_1_8"><mu1>1</mu1><mu2>1</mu2></gazebo>
  <gazebo reference="foot_1_9"><mu1>1</mu1><mu2>1</mu2></gazebo>
  <gazebo reference="foot_1_10"><mu1>1</mu1><mu2>1</mu2></gazebo>
  <gazebo reference="foot_1_11"><mu1>1</mu1><mu2>1</mu2></gazebo>
  <gazebo reference="foot_2_0"><mu1>1</mu1><mu2>1</mu2></gazebo>
  <gazebo reference="foot_2_1"><mu1>1</mu1><mu2>1</mu2></gazebo>
  <gazebo reference="foot_2_2"><mu1>1</mu1><mu2>1</mu2></gazebo>
  <gazebo reference="foot_2_3"><mu1>1</mu1><mu2>1</mu2></gazebo>
  <gazebo reference="foot_2_4"><mu1>1</mu1><mu2>1</mu2></gazebo>
  <gazebo reference="foot_2_5"><mu1>1</mu1><mu2>1</mu2></gazebo>
  <gazebo reference="foot_2_6"><mu1>1</mu1><mu2>1</mu2></gazebo>
  <gazebo reference="foot_2_7"><mu1>1</mu1><mu2>1</mu2></gazebo>
  <gazebo reference="foot_2_8"><mu1>1</mu1><mu2>1</mu2></gazebo>
  <gazebo reference="foot_2_9"><mu1>1</mu1><mu2>1</mu2></gazebo>
  <gazebo reference="foot_2_10"><mu1>1</mu1><mu2>1</mu2></gazebo>
  <gazebo reference="foot_2_11"><mu1>1</mu1><mu2>1</mu2></gazebo>
</robot>
