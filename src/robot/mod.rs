//! The robot: URDF generation from parameters, the URDF → Rapier loader, and
//! the monodrive-specific description both models read from a loaded URDF.

mod built;
mod check;
mod description;
mod generate;
mod loader;
mod mesh;
pub mod names;
mod xml;

pub use built::Robot;
pub use check::{CheckReport, TreeEntry};
pub use description::{Description, Linear, Parts};
pub use generate::generate_urdf;
pub use loader::{
    load_urdf_file, load_urdf_str, Base, Coupling, JointKind, LoadOptions, LoadedJoint, LoadedLink,
    LoadedRobot, Spring,
};
pub use mesh::{package_path_from_env, resolve_mesh, MeshCollision, MAX_MESH_BYTES};
pub use names::{
    foot_joint, foot_link, hub_link, hub_mount, leader_joint, CARRIAGE, CARRIAGE_SLIDE, FRAME,
    MOTOR, SHAFT,
};
pub use xml::read_urdf;
