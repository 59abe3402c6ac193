<?xml version="1.0"?>
<!-- An excerpt of bullet3's xarm/xarm6_with_gripper.urdf (PyPI pybullet 3.2.7,
     pybullet_data; zlib licence, ./LICENSE): links link2 and link3 with their
     inertial blocks copied unchanged, their collision meshes replaced by
     boxes and joined to a massless fixed base as in the arm, so the fixture
     needs none of the arm's 3.3 MB of meshes. Both inertias break the
     triangle inequality (link2 by 0.7 per cent, link3 by 15). -->
<robot name="xarm6_link2_link3">
  <link name="link_base"/>
  <link name="link2">
    <collision><geometry><box size="0.1 0.3 0.1"/></geometry></collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0.03531 -0.21398 0.03386"/>
      <mass value="1.71"/>
      <inertia ixx="0.0248674" ixy="-0.00430651" ixz="-0.00067797" iyy="0.00485548" iyz="0.00457245" izz="0.02387827"/>
    </inertial>
  </link>
  <link name="link3">
    <collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0.06781 0.10749 0.01457"/>
      <mass value="1.384"/>
      <inertia ixx="0.0053694" ixy="0.0014185" ixz="-0.00092094" iyy="0.0032423" iyz="-0.00169178" izz="0.00501731"/>
    </inertial>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link_base"/>
    <child link="link2"/>
    <origin rpy="-1.5708 0 0" xyz="0 0 0.5"/>
    <axis xyz="0 0 1"/>
    <limit effort="50.0" lower="-2.059" upper="2.0944" velocity="3.14"/>
  </joint>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin rpy="0 0 0" xyz="0.0535 -0.2845 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="32.0" lower="-3.927" upper="0.19198" velocity="3.14"/>
  </joint>
</robot>
