<?xml version="1.0"?>
<!-- A cart-pole whose rail has no mass: the ROS and PyBullet convention for a
     fixed base (bullet3's cartpole.urdf is built this way). monodrive fixture. -->
<robot name="massless_root">
  <link name="rail">
    <inertial>
      <mass value="0"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
    </inertial>
  </link>
  <link name="cart">
    <collision>
      <geometry><box size="0.5 0.5 0.2"/></geometry>
    </collision>
    <inertial>
      <mass value="1"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
  </link>
  <joint name="rail_to_cart" type="prismatic">
    <axis xyz="1 0 0"/>
    <parent link="rail"/>
    <child link="cart"/>
    <limit effort="1000" lower="-15" upper="15" velocity="5"/>
  </joint>
  <link name="pole">
    <inertial>
      <origin xyz="0 0 0.5"/>
      <mass value="10"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
    </inertial>
  </link>
  <joint name="cart_to_pole" type="continuous">
    <axis xyz="0 1 0"/>
    <parent link="cart"/>
    <child link="pole"/>
  </joint>
</robot>
