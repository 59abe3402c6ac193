//! URDF → Rapier multibody loader, on urdf-rs plus our own read of the
//! Gazebo-classic extensions urdf-rs drops.
//!
//! What maps to what:
//! - link → dynamic rigid body whose mass properties are exactly its
//!   `<inertial>` (COM, mass, full tensor rotated by `<origin rpy>`); colliders
//!   have zero density so they add no mass;
//! - `<collision>` box / cylinder / sphere / capsule → parry shapes, and
//!   `<mesh>` (STL, OBJ, COLLADA; `package://` resolved) → its convex hull or
//!   its triangles ([`super::mesh`]);
//! - joint fixed / revolute / continuous / prismatic / planar / floating →
//!   multibody joint with the joint frame's x axis along `<axis>`, and limits;
//! - `<mimic joint multiplier offset>` → [`Multibody::add_dof_coupling`], exact
//!   (reduced coordinates) where the tree allows it;
//! - `<gazebo reference="J"><springStiffness>K</springStiffness><springReference>Q0</springReference>`
//!   → [`MultibodyJoint::set_spring`] (implicit joint spring);
//! - `<dynamics damping friction>` → the multibody's per-DoF damping and dry friction;
//! - `<gazebo reference="LINK"><mu1>` → that link's colliders' friction.
//!
//! Rapier's default 0.1 angular damping on multibody DoFs is zeroed, sleeping is
//! off, and links of one multibody never collide with each other.

mod checks;
mod inertia;
mod insert;
mod loaded;

pub use insert::{load_urdf_file, load_urdf_str};
pub use loaded::{
    Base, Coupling, JointKind, LoadOptions, LoadedJoint, LoadedLink, LoadedRobot, Spring,
};
