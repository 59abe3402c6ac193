<?xml version="1.0"?>
<!-- A pendulum hung from a root link named `world`, the ROS convention for a
     fixed base (bullet3's pendulum5.urdf is built this way). monodrive fixture. -->
<robot name="world_root">
  <link name="world"/>
  <link name="mount">
    <inertial>
      <mass value="2"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <joint name="world_to_mount" type="fixed">
    <origin xyz="0 0 1"/>
    <parent link="world"/>
    <child link="mount"/>
  </joint>
  <link name="bob">
    <inertial>
      <origin xyz="0 0 -0.5"/>
      <mass value="1"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <joint name="swing" type="continuous">
    <axis xyz="0 1 0"/>
    <parent link="mount"/>
    <child link="bob"/>
  </joint>
</robot>
