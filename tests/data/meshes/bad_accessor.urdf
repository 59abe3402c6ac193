<?xml version="1.0"?>
<!-- A body whose collision mesh is bad_accessor.dae, on which mesh-loader
     0.1.13 asserts: `urdf check` must say so without a panic's message. -->
<robot name="bad_accessor">
  <link name="body">
    <inertial>
      <mass value="1"/>
      <inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <geometry><mesh filename="bad_accessor.dae"/></geometry>
    </collision>
  </link>
</robot>
