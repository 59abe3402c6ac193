//! What a loaded URDF is: its links, joints, couplings and springs beside the
//! Rapier world that holds them, and the options it was loaded with.

use crate::robot::mesh::MeshCollision;
use rapier3d_f64::math::{Pose, Vector};
use rapier3d_f64::prelude::*;
use serde::Serialize;
use std::path::PathBuf;

/// Whether the root link floats or is attached to the world.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Base {
    /// The ROS and PyBullet convention: fixed when the root link is named
    /// `world` or has no mass (with nothing of mass fixed to it), else floating.
    #[default]
    Conventional,
    /// Attached to the world (`--fixed-base`).
    Fixed,
    /// Floating, so the root must have mass (`--floating-base`).
    Floating,
}

/// How a URDF is loaded.
#[derive(Debug, Clone)]
pub struct LoadOptions {
    /// Whether the root floats or is attached to the world.
    pub base: Base,
    /// Friction of colliders whose link has no `<gazebo><mu1>`.
    pub default_friction: f64,
    /// Lift the size caps (a URDF's and its meshes' bytes, its links) 16-,
    /// 16- and 100-fold, for a robot known to be that large (`--allow-large`).
    pub allow_large: bool,
    /// The directories `package://NAME/…` is looked up in, in order
    /// (`--package-path`, then [`super::package_path_from_env`]).
    pub package_path: Vec<PathBuf>,
    /// How `<collision><mesh>` is simulated.
    pub mesh_collision: MeshCollision,
    /// The directory relative mesh filenames are resolved from
    /// ([`load_urdf_file`] sets it to the file's).
    pub urdf_dir: Option<PathBuf>,
    /// Repair an inertia that breaks the triangle inequality
    /// (`--balance-inertia`, `balance_inertia = true`; MuJoCo's
    /// `balanceinertia`), with a note of what changed.
    pub balance_inertia: bool,
}

impl Default for LoadOptions {
    fn default() -> Self {
        Self {
            base: Base::Conventional,
            default_friction: 1.0,
            allow_large: false,
            package_path: Vec::new(),
            mesh_collision: MeshCollision::ConvexHull,
            urdf_dir: None,
            balance_inertia: false,
        }
    }
}

/// The kind of a URDF joint as simulated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum JointKind {
    /// No relative motion.
    Fixed,
    /// Rotation about the axis, limited.
    Revolute,
    /// Rotation about the axis, unlimited.
    Continuous,
    /// Translation along the axis.
    Prismatic,
    /// Translation in the plane normal to the axis and rotation about it.
    Planar,
    /// Six degrees of freedom.
    Floating,
}

impl JointKind {
    /// The URDF type name.
    pub fn as_str(self) -> &'static str {
        match self {
            JointKind::Fixed => "fixed",
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
            JointKind::Planar => "planar",
            JointKind::Floating => "floating",
        }
    }

    /// Number of degrees of freedom.
    pub fn ndofs(self) -> usize {
        match self {
            JointKind::Fixed => 0,
            JointKind::Revolute | JointKind::Continuous | JointKind::Prismatic => 1,
            JointKind::Planar => 3,
            JointKind::Floating => 6,
        }
    }

    /// Rapier spatial axis (0..6) of the first free DoF: x of the joint frame.
    pub(super) fn first_axis(self) -> usize {
        match self {
            JointKind::Revolute | JointKind::Continuous => JointAxis::AngX as usize,
            JointKind::Planar => JointAxis::LinY as usize,
            _ => JointAxis::LinX as usize,
        }
    }
}

/// One loaded link.
#[derive(Debug, Clone)]
pub struct LoadedLink {
    /// URDF link name.
    pub name: String,
    /// Its rigid body.
    pub body: RigidBodyHandle,
    /// Index of the parent link (None for the root).
    pub parent: Option<usize>,
    /// Mass from `<inertial>` \[kg\].
    pub mass: f64,
    /// COM in the link frame.
    pub com: Vector,
    /// Inertia tensor about the COM, in the link frame.
    pub inertia: [[f64; 3]; 3],
}

/// One loaded non-fixed or fixed joint.
#[derive(Debug, Clone)]
pub struct LoadedJoint {
    /// URDF joint name.
    pub name: String,
    /// Its kind.
    pub kind: JointKind,
    /// Index of the child link (the multibody link the joint belongs to).
    pub child: usize,
    /// Index of the first DoF in the multibody's generalized coordinates.
    pub dof: usize,
    /// Rapier spatial axis of the first DoF.
    pub axis: usize,
    /// Its multibody joint handle.
    pub handle: MultibodyJointHandle,
    /// Effort limit from `<limit effort>` (N or N·m; infinite when absent).
    pub effort: f64,
    /// Velocity limit from `<limit velocity>` (m/s or rad/s; infinite when absent).
    pub velocity: f64,
}

/// A `<mimic>` coupling as loaded.
#[derive(Debug, Clone, Serialize)]
pub struct Coupling {
    /// The joint that follows.
    pub follower: String,
    /// The joint it follows.
    pub leader: String,
    /// q_follower = multiplier · q_leader + offset.
    pub multiplier: f64,
    /// Offset.
    pub offset: f64,
}

/// A Gazebo joint spring as loaded.
#[derive(Debug, Clone, Serialize)]
pub struct Spring {
    /// The joint.
    pub joint: String,
    /// Stiffness (N/m or N·m/rad).
    pub stiffness: f64,
    /// Rest coordinate.
    pub reference: f64,
}

/// A URDF loaded into a Rapier world.
pub struct LoadedRobot {
    /// The physics world holding the robot (no ground; see [`crate::multibody`]).
    pub world: PhysicsWorld,
    /// Links, in URDF order.
    pub links: Vec<LoadedLink>,
    /// Joints, in URDF order.
    pub joints: Vec<LoadedJoint>,
    /// `<mimic>` couplings.
    pub couplings: Vec<Coupling>,
    /// Gazebo springs.
    pub springs: Vec<Spring>,
    /// What the loader read but does not simulate.
    pub ignored: Vec<String>,
    /// What the loader inferred or repaired: meshes found beside the URDF,
    /// balanced inertias.
    pub notes: Vec<String>,
    /// Index of the root link.
    pub root: usize,
    /// The robot's URDF name.
    pub name: String,
}

impl LoadedRobot {
    /// Index of the link named `name`.
    pub fn link(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// The joint named `name`.
    pub fn joint(&self, name: &str) -> Option<&LoadedJoint> {
        self.joints.iter().find(|j| j.name == name)
    }

    /// Index of the multibody holding the robot (None for a single-link URDF).
    fn multibody_index(&self) -> Option<MultibodyIndex> {
        let root = self.links[self.root].body;
        self.world
            .multibody_joints
            .rigid_body_link(root)
            .map(|id| id.multibody)
    }

    /// Whether the robot has any multibody joint (a single-link URDF has none).
    pub fn has_multibody(&self) -> bool {
        self.multibody_index().is_some()
    }

    /// The multibody holding the robot.
    pub fn multibody(&self) -> &Multibody {
        let id = self.multibody_index().expect("robot has a multibody");
        self.world
            .multibody_joints
            .get_multibody(id)
            .expect("the root's multibody exists")
    }

    /// The multibody, mutably.
    pub fn multibody_mut(&mut self) -> &mut Multibody {
        let id = self.multibody_index().expect("robot has a multibody");
        self.world
            .multibody_joints
            .get_multibody_mut(id)
            .expect("the root's multibody exists")
    }

    /// The multibody together with the rigid-bodies of its links, both mutably (as
    /// [`Multibody::free_accelerations`] needs them).
    pub fn multibody_and_bodies_mut(&mut self) -> (&mut Multibody, &mut RigidBodySet) {
        let id = self.multibody_index().expect("robot has a multibody");
        let mb = self
            .world
            .multibody_joints
            .get_multibody_mut(id)
            .expect("the root's multibody exists");
        (mb, &mut self.world.bodies)
    }

    /// Total number of multibody DoFs (6 for a floating root, plus every joint's).
    pub fn ndofs(&self) -> usize {
        if self.has_multibody() {
            self.multibody().ndofs()
        } else {
            6
        }
    }

    /// Generalized coordinate of a 1-DoF joint.
    pub fn joint_position(&self, joint: &LoadedJoint) -> f64 {
        let mb = self.multibody();
        let link = self.multibody_link_id(joint.child);
        mb.link(link).expect("joint link exists").joint().coords()[joint.axis]
    }

    /// Generalized velocity of a 1-DoF joint.
    pub fn joint_velocity(&self, joint: &LoadedJoint) -> f64 {
        self.multibody().generalized_velocity()[joint.dof]
    }

    /// Multibody-internal id of a link.
    pub fn multibody_link_id(&self, link: usize) -> usize {
        self.world
            .multibody_joints
            .rigid_body_link(self.links[link].body)
            .expect("link belongs to the multibody")
            .id
    }

    /// Whether `link` is `ancestor` or lies below it in the link tree.
    pub fn in_subtree(&self, mut link: usize, ancestor: usize) -> bool {
        loop {
            if link == ancestor {
                return true;
            }
            match self.links[link].parent {
                Some(p) => link = p,
                None => return false,
            }
        }
    }

    /// Displaces the generalized coordinates by `disp` (one entry per DoF) and
    /// moves the bodies accordingly: how initial joint positions are set.
    pub fn displace(&mut self, disp: &[f64]) {
        self.multibody_mut().apply_displacements(disp);
        self.refresh_kinematics();
    }

    /// Each link frame's world pose as (x, y, z, qx, qy, qz, qw), in URDF order
    /// (a link's rigid body is placed at its link frame).
    pub fn link_poses(&self) -> Vec<[f64; 7]> {
        self.links
            .iter()
            .map(|l| {
                let b = &self.world.bodies[l.body];
                let (p, q) = (b.translation(), b.rotation());
                [p.x, p.y, p.z, q.x, q.y, q.z, q.w]
            })
            .collect()
    }

    /// Places the root link at `pose`, carrying the whole robot with it.
    pub fn set_root_pose(&mut self, pose: Pose) {
        let root = self.links[self.root].body;
        self.world.bodies[root].set_position(pose, true);
        self.refresh_kinematics();
    }

    /// The robot's kinetic energy `Σ ½·m·v² + ½·ωᵀ·I·ω` (each link's COM velocity, its
    /// URDF inertia in the body frame) and potential energy `Σ −m·g⃗·c + ½·k·(q − q₀)²`
    /// (`−m·g⃗·c` for gravity `g⃗`, and the Gazebo joint springs) \[J\].
    pub fn energies(&self, gravity: rapier3d_f64::math::Vector) -> (f64, f64) {
        let bodies = &self.world.bodies;
        let (mut kinetic, mut potential) = (0.0, 0.0);
        for link in &self.links {
            let b = &bodies[link.body];
            let v = b.linvel();
            let r = rapier3d_f64::math::Matrix::from_quat(*b.rotation());
            let i = rapier3d_f64::math::Matrix::from_cols_array_2d(&link.inertia).transpose();
            let w_local = r.transpose() * b.angvel();
            kinetic += 0.5 * link.mass * v.dot(v) + 0.5 * w_local.dot(i * w_local);
            potential -= link.mass * gravity.dot(b.center_of_mass());
        }
        for s in &self.springs {
            let j = self
                .joint(&s.joint)
                .expect("a loaded spring names a loaded joint");
            let x = self.joint_position(j) - s.reference;
            potential += 0.5 * s.stiffness * x * x;
        }
        (kinetic, potential)
    }

    /// Re-runs forward kinematics from the root body's pose and moves every
    /// body to match the joint coordinates (this also resolves a fixed base's
    /// root joint, so DoF offsets are final).
    pub(super) fn refresh_kinematics(&mut self) {
        let Some(id) = self.multibody_index() else {
            return;
        };
        let (mbs, bodies) = (&mut self.world.multibody_joints, &mut self.world.bodies);
        let mb = mbs.get_multibody_mut(id).expect("multibody");
        mb.forward_kinematics(bodies, true);
        mb.update_rigid_bodies(bodies, true);
    }
}
