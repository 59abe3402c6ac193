<?xml version="1.0"?>
<!-- A 1 kg solid regular tetrahedron of edge a = 0.2 m: I = m·a²/20 about any
     axis through its centroid. Its collision mesh is found relative to this file. -->
<robot name="tetrahedron">
  <link name="tetrahedron">
    <inertial>
      <mass value="1"/>
      <inertia ixx="0.002" iyy="0.002" izz="0.002" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <geometry><mesh filename="tetrahedron.stl"/></geometry>
    </collision>
  </link>
</robot>
