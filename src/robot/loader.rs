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

use super::mesh::{MeshCollision, MeshSource};
use super::xml::UrdfXml;
use crate::error::Error;
use rapier3d_f64::math::{Pose, Rotation, Vector};
use rapier3d_f64::prelude::*;
use serde::Serialize;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Bounds on a URDF's numbers, beyond which it describes no robot this harness
/// can simulate: masses \[kg\], coordinates, lengths and inertias (in m and
/// kg·m²), mimic multipliers.
const MAX_MASS: f64 = 1e6;
const MAX_COORDINATE: f64 = 1e6;
const MAX_MIMIC: f64 = 1e6;
/// The most links a URDF may have (a 10,000-link chain took 4.7 GB), and with
/// [`LoadOptions::allow_large`].
const MAX_LINKS: usize = 1000;
const MAX_LINKS_LARGE: usize = 100_000;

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
    fn first_axis(self) -> usize {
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
    fn refresh_kinematics(&mut self) {
        let Some(id) = self.multibody_index() else {
            return;
        };
        let (mbs, bodies) = (&mut self.world.multibody_joints, &mut self.world.bodies);
        let mb = mbs.get_multibody_mut(id).expect("multibody");
        mb.forward_kinematics(bodies, true);
        mb.update_rigid_bodies(bodies, true);
    }
}

/// Loads a URDF file; relative mesh filenames are relative to its directory.
pub fn load_urdf_file(path: &Path, options: &LoadOptions) -> Result<LoadedRobot, Error> {
    let text = super::xml::read_urdf(path, options.allow_large)?;
    let options = LoadOptions {
        urdf_dir: path.parent().map(Path::to_path_buf),
        ..options.clone()
    };
    load_urdf_str(&text, &path.display().to_string(), &options)
}

/// Loads URDF text; `file` names it in errors, and relative mesh filenames
/// are resolved from `options.urdf_dir`.
pub fn load_urdf_str(text: &str, file: &str, options: &LoadOptions) -> Result<LoadedRobot, Error> {
    let xml = UrdfXml::parse(text, file, options.allow_large)?;
    xml.check_limits()?;
    let robot = urdf_rs::read_from_string(text).map_err(|e| Error::Urdf {
        file: file.to_string(),
        line: None,
        element: "robot".into(),
        message: format!("not a valid URDF: {e}"),
    })?;
    build(&robot, &xml, options, &mut MeshSource::new(options))
}

/// A URDF's checked topology: links and joints by name, each link's parent joint,
/// the root, each link's child joints, the joints in depth-first order from the
/// root (parents before children) and each joint's kind.
struct Tree<'a> {
    index: HashMap<&'a str, usize>,
    joint_names: HashMap<&'a str, usize>,
    parent_joint: Vec<Option<usize>>,
    root: usize,
    children: Vec<Vec<usize>>,
    order: Vec<usize>,
    kinds: Vec<JointKind>,
}

impl<'a> Tree<'a> {
    /// Checks names, numbers and inertials, and that the joints form one tree.
    fn check(robot: &'a urdf_rs::Robot, xml: &UrdfXml, allow_large: bool) -> Result<Self, Error> {
        let err = |tag: &str, name: &str, message: String| xml.error(tag, name, message);
        let max_links = if allow_large {
            MAX_LINKS_LARGE
        } else {
            MAX_LINKS
        };
        if robot.links.len() > max_links {
            return Err(err(
                "robot",
                &robot.name,
                format!(
                    "has {} links; expected at most {max_links} (each link is a body of the multibody; --allow-large lifts the cap)",
                    robot.links.len()
                ),
            ));
        }

        // Links: unique names, finite numbers, physical inertials.
        let mut index = HashMap::new();
        for (i, link) in robot.links.iter().enumerate() {
            if index.insert(link.name.as_str(), i).is_some() {
                return Err(err(
                    "link",
                    &link.name,
                    "a second link with this name; link names must be unique".into(),
                ));
            }
            check_inertial(link).map_err(|m| err("link", &link.name, m))?;
        }
        if robot.links.is_empty() {
            return Err(err("robot", "", "no <link>; expected at least one".into()));
        }

        // Joints: known links, one parent per link, a single root, no loop.
        let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
        let mut joint_names = HashMap::new();
        for (j, joint) in robot.joints.iter().enumerate() {
            if joint_names.insert(joint.name.as_str(), j).is_some() {
                return Err(err(
                    "joint",
                    &joint.name,
                    "a second joint with this name; joint names must be unique".into(),
                ));
            }
            let parent = *index.get(joint.parent.link.as_str()).ok_or_else(|| {
                err(
                    "joint",
                    &joint.name,
                    format!("its parent link {:?} does not exist", joint.parent.link),
                )
            })?;
            let child = *index.get(joint.child.link.as_str()).ok_or_else(|| {
                err(
                    "joint",
                    &joint.name,
                    format!("its child link {:?} does not exist", joint.child.link),
                )
            })?;
            if parent == child {
                return Err(err(
                    "joint",
                    &joint.name,
                    "parent and child are the same link".into(),
                ));
            }
            if let Some(other) = parent_joint[child] {
                return Err(err(
                "joint",
                &joint.name,
                format!(
                    "link {:?} already has parent joint {:?}; a URDF is a tree (each link has at most one parent)",
                    joint.child.link, robot.joints[other].name
                ),
            ));
            }
            parent_joint[child] = Some(j);
            check_joint_numbers(joint).map_err(|m| err("joint", &joint.name, m))?;
        }
        let DepthFirst {
            root,
            children,
            order,
        } = depth_first_order(robot, xml, &index, &parent_joint)?;
        let kinds: Vec<JointKind> = robot
            .joints
            .iter()
            .map(|j| kind(&j.joint_type).map_err(|m| err("joint", &j.name, m)))
            .collect::<Result<_, _>>()?;
        Ok(Self {
            index,
            joint_names,
            parent_joint,
            root,
            children,
            order,
            kinds,
        })
    }
}

/// The one root link, each link's child joints, and the joints in depth-first order
/// from the root; a link never reached sits on a loop.
fn depth_first_order(
    robot: &urdf_rs::Robot,
    xml: &UrdfXml,
    index: &HashMap<&str, usize>,
    parent_joint: &[Option<usize>],
) -> Result<DepthFirst, Error> {
    let err = |tag: &str, name: &str, message: String| xml.error(tag, name, message);
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&l| parent_joint[l].is_none())
        .collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] => {
            return Err(err(
                "joint",
                &robot.joints[0].name,
                "every link has a parent, so the joints form a loop; expected a tree with one root link".into(),
            ))
        }
        many => {
            let names: Vec<_> = many.iter().map(|&l| robot.links[l].name.as_str()).collect();
            return Err(err(
                "robot",
                "",
                format!("{} root links ({}); expected exactly one link without a parent joint", many.len(), names.join(", ")),
            ));
        }
    };
    // Depth-first order from the root; a link never reached sits on a loop.
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    for (j, joint) in robot.joints.iter().enumerate() {
        children[index[joint.parent.link.as_str()]].push(j);
    }
    let mut order = Vec::with_capacity(robot.joints.len());
    let mut stack = vec![root];
    let mut seen = vec![false; robot.links.len()];
    seen[root] = true;
    while let Some(l) = stack.pop() {
        for &j in children[l].iter().rev() {
            let c = index[robot.joints[j].child.link.as_str()];
            if !seen[c] {
                seen[c] = true;
                order.push(j);
                stack.push(c);
            }
        }
    }
    if let Some(l) = (0..robot.links.len()).find(|&l| !seen[l]) {
        let j = parent_joint[l].expect("an unreached link has a parent");
        return Err(err(
            "joint",
            &robot.joints[j].name,
            format!(
                "link {:?} is on a loop of joints; expected a tree",
                robot.links[l].name
            ),
        ));
    }

    Ok(DepthFirst {
        root,
        children,
        order,
    })
}

/// What [`depth_first_order`] finds.
struct DepthFirst {
    root: usize,
    children: Vec<Vec<usize>>,
    order: Vec<usize>,
}

/// Builds the multibody in phases: the checks, the bodies, the joints, then DoF
/// offsets, couplings, springs, damping and friction.
fn build(
    robot: &urdf_rs::Robot,
    xml: &UrdfXml,
    options: &LoadOptions,
    meshes: &mut MeshSource,
) -> Result<LoadedRobot, Error> {
    let tree = Tree::check(robot, xml, options.allow_large)?;
    let fixed_base = match options.base {
        Base::Fixed => true,
        Base::Floating => false,
        Base::Conventional => {
            robot.links[tree.root].name == "world" || cluster_mass(robot, &tree, tree.root) <= 0.0
        }
    };
    check_masses(robot, xml, &tree, fixed_base)?;
    let gazebo = xml.gazebo()?;
    check_references(robot, xml, &tree, &gazebo)?;
    let shapes = collision_shapes(robot, xml, meshes)?;
    let (mut world, links) = insert_bodies(robot, &tree, &gazebo, options, fixed_base, shapes);
    let mut ignored = Vec::new();
    let handles = insert_joints(robot, xml, &tree, &mut world, &links, &mut ignored)?;
    let root = tree.root;
    let mut loaded = LoadedRobot {
        world,
        links,
        joints: Vec::new(),
        couplings: Vec::new(),
        springs: Vec::new(),
        ignored,
        root,
        name: robot.name.clone(),
    };
    // Bodies take their mass from `additional_mass_properties` only once recomputed.
    for link in &loaded.links {
        let world = &mut loaded.world;
        world.bodies[link.body].recompute_mass_properties_from_colliders(&world.colliders);
    }
    if !loaded.has_multibody() {
        return Ok(loaded);
    }
    configure_multibody(robot, &tree, &gazebo, &handles, &mut loaded);
    Ok(loaded)
}

/// Moving links need mass: each rigid cluster (a link plus the links welded to it
/// by fixed joints) that moves must weigh something, and so must a floating base.
fn check_masses(
    robot: &urdf_rs::Robot,
    xml: &UrdfXml,
    tree: &Tree,
    fixed_base: bool,
) -> Result<(), Error> {
    let err = |tag: &str, name: &str, message: String| xml.error(tag, name, message);
    let (index, kinds, root) = (&tree.index, &tree.kinds, tree.root);
    let cluster_mass = |l: usize| cluster_mass(robot, tree, l);
    for (j, joint) in robot.joints.iter().enumerate() {
        let c = index[joint.child.link.as_str()];
        if kinds[j] != JointKind::Fixed && cluster_mass(c) <= 0.0 {
            return Err(err(
                "link",
                &joint.child.link,
                format!(
                    "moves on {:?} joint {:?} but has no mass (and nothing of mass is fixed to it); expected an <inertial> with mass > 0",
                    kinds[j], joint.name
                ),
            ));
        }
    }
    if !fixed_base && cluster_mass(root) <= 0.0 {
        return Err(err(
            "link",
            &robot.links[root].name,
            "is the floating base (--floating-base) but has no mass; expected an <inertial> with mass > 0 (or load it with a fixed base)".into(),
        ));
    }

    Ok(())
}

/// The mass of link `l`'s rigid cluster: the link and every link welded to it
/// by fixed joints \[kg\].
fn cluster_mass(robot: &urdf_rs::Robot, tree: &Tree, l: usize) -> f64 {
    let mut total = 0.0;
    let mut stack = vec![l];
    while let Some(l) = stack.pop() {
        total += robot.links[l].inertial.mass.value;
        for &j in &tree.children[l] {
            if tree.kinds[j] == JointKind::Fixed {
                stack.push(tree.index[robot.joints[j].child.link.as_str()]);
            }
        }
    }
    total
}

/// `<mimic>` and Gazebo spring references name existing 1-DoF joints.
fn check_references(
    robot: &urdf_rs::Robot,
    xml: &UrdfXml,
    tree: &Tree,
    gazebo: &super::xml::Gazebo,
) -> Result<(), Error> {
    let err = |tag: &str, name: &str, message: String| xml.error(tag, name, message);
    let (joint_names, kinds) = (&tree.joint_names, &tree.kinds);
    // Mimic and gazebo references.
    for joint in &robot.joints {
        if let Some(m) = &joint.mimic {
            if m.joint == joint.name {
                return Err(err(
                    "joint",
                    &joint.name,
                    "<mimic> names the joint itself; expected another joint".into(),
                ));
            }
            let Some(&leader) = joint_names.get(m.joint.as_str()) else {
                return Err(err(
                    "joint",
                    &joint.name,
                    format!("<mimic> names joint {:?}, which does not exist", m.joint),
                ));
            };
            if kinds[leader].ndofs() != 1 {
                return Err(err(
                    "joint",
                    &joint.name,
                    format!(
                        "<mimic> names joint {:?}, which is not a 1-DoF joint",
                        m.joint
                    ),
                ));
            }
            if robot.joints[leader].mimic.is_some() {
                return Err(err("joint", &joint.name, format!("<mimic> names joint {:?}, which itself mimics another joint; expected a leader", m.joint)));
            }
            let (multiplier, offset) = (m.multiplier.unwrap_or(1.0), m.offset.unwrap_or(0.0));
            if !(multiplier.abs() <= MAX_MIMIC && offset.abs() <= MAX_COORDINATE) {
                return Err(err(
                    "joint",
                    &joint.name,
                    format!("<mimic multiplier={multiplier:e} offset={offset:e}>: expected a finite multiplier within ±{MAX_MIMIC:e} and offset within ±{MAX_COORDINATE:e}"),
                ));
            }
            let follower = joint_names[joint.name.as_str()];
            if kinds[follower].ndofs() != 1 {
                return Err(err(
                    "joint",
                    &joint.name,
                    format!(
                        "has a <mimic> but is a {:?} joint; expected a 1-DoF joint",
                        kinds[follower]
                    ),
                ));
            }
        }
    }
    for spring in &gazebo.springs {
        let Some(&j) = joint_names.get(spring.reference.as_str()) else {
            return Err(xml.error_at(
                spring.line,
                "gazebo",
                &spring.reference,
                format!(
                    "springStiffness refers to joint {:?}, which does not exist",
                    spring.reference
                ),
            ));
        };
        if kinds[j].ndofs() != 1 {
            return Err(xml.error_at(
                spring.line,
                "gazebo",
                &spring.reference,
                "springStiffness on a joint that is not 1-DoF".into(),
            ));
        }
    }

    Ok(())
}

/// Each link's collision shapes, in the link's `<collision>` order; a mesh that
/// cannot be found or read is an error naming the link.
fn collision_shapes(
    robot: &urdf_rs::Robot,
    xml: &UrdfXml,
    meshes: &mut MeshSource,
) -> Result<Vec<Vec<SharedShape>>, Error> {
    let mut shapes = Vec::with_capacity(robot.links.len());
    for link in &robot.links {
        let mut of_link = Vec::with_capacity(link.collision.len());
        for col in &link.collision {
            let shape = collision_shape(&col.geometry, meshes);
            of_link.push(shape.map_err(|e| xml.error("link", &link.name, e))?);
        }
        shapes.push(of_link);
    }
    Ok(shapes)
}

/// One dynamic (or, for a fixed base, fixed) body per link at its zero-configuration
/// world pose, with its `<inertial>` and its colliders (`shapes`, per link).
fn insert_bodies(
    robot: &urdf_rs::Robot,
    tree: &Tree,
    gazebo: &super::xml::Gazebo,
    options: &LoadOptions,
    fixed_base: bool,
    shapes: Vec<Vec<SharedShape>>,
) -> (PhysicsWorld, Vec<LoadedLink>) {
    let (index, order, root, parent_joint) =
        (&tree.index, &tree.order, tree.root, &tree.parent_joint);
    // Bodies at their zero-configuration world poses.
    let mut world = PhysicsWorld::new();
    let mut link_pose = vec![Pose::IDENTITY; robot.links.len()];
    for &j in order {
        let joint = &robot.joints[j];
        let p = index[joint.parent.link.as_str()];
        let c = index[joint.child.link.as_str()];
        link_pose[c] = link_pose[p] * urdf_pose(&joint.origin);
    }
    let mut links = Vec::with_capacity(robot.links.len());
    for ((i, link), shapes) in robot.links.iter().enumerate().zip(shapes) {
        let (mass, com, inertia) = link_inertial(link);
        let builder = if i == root && fixed_base {
            RigidBodyBuilder::fixed()
        } else {
            RigidBodyBuilder::dynamic()
        };
        let mprops = if mass > 0.0 {
            principal_mass_properties(com, mass, inertia)
        } else {
            MassProperties::default()
        };
        let body = world.insert_body(
            builder
                .pose(link_pose[i])
                .additional_mass_properties(mprops)
                .can_sleep(false)
                .angular_damping(0.0)
                .linear_damping(0.0),
        );
        let friction = gazebo
            .mu
            .get(&link.name)
            .copied()
            .unwrap_or(options.default_friction);
        for (col, shape) in link.collision.iter().zip(shapes) {
            let collider = ColliderBuilder::new(shape)
                .position(urdf_pose(&col.origin) * shape_frame(&col.geometry))
                .density(0.0)
                .friction(friction)
                .friction_combine_rule(CoefficientCombineRule::Min)
                .restitution(0.0);
            world.insert_collider(collider, Some(body));
        }
        links.push(LoadedLink {
            name: link.name.clone(),
            body,
            parent: parent_joint[i].map(|j| index[robot.joints[j].parent.link.as_str()]),
            mass,
            com,
            inertia,
        });
    }

    (world, links)
}

/// The multibody joints, parents before children.
fn insert_joints(
    robot: &urdf_rs::Robot,
    xml: &UrdfXml,
    tree: &Tree,
    world: &mut PhysicsWorld,
    links: &[LoadedLink],
    ignored: &mut Vec<String>,
) -> Result<HashMap<usize, MultibodyJointHandle>, Error> {
    let err = |tag: &str, name: &str, message: String| xml.error(tag, name, message);
    let (index, order, kinds) = (&tree.index, &tree.order, &tree.kinds);
    // Joints, parents before children.
    let mut handles: HashMap<usize, MultibodyJointHandle> = HashMap::new();
    for &j in order {
        let joint = &robot.joints[j];
        let p = index[joint.parent.link.as_str()];
        let c = index[joint.child.link.as_str()];
        let generic = generic_joint(joint, kinds[j]).map_err(|m| err("joint", &joint.name, m))?;
        let handle = world
            .multibody_joints
            .insert(links[p].body, links[c].body, generic, true)
            .ok_or_else(|| {
                err(
                    "joint",
                    &joint.name,
                    "Rapier refused the joint (it would close a loop)".into(),
                )
            })?;
        handles.insert(j, handle);
        if joint.safety_controller.is_some() {
            ignored.push(format!("joint {:?}: <safety_controller>", joint.name));
        }
    }

    Ok(handles)
}

/// Resolves the DoF offsets, then the couplings, springs, damping and friction of a
/// robot that has a multibody.
fn configure_multibody(
    robot: &urdf_rs::Robot,
    tree: &Tree,
    gazebo: &super::xml::Gazebo,
    handles: &HashMap<usize, MultibodyJointHandle>,
    loaded: &mut LoadedRobot,
) {
    let (index, kinds) = (&tree.index, &tree.kinds);
    loaded.refresh_kinematics();
    // Resolve DoF offsets, then couplings, springs, damping and friction; Rapier's
    // default 0.1 angular damping on every DoF is zeroed first. Links of the robot
    // touch the world only (Gazebo's `self_collide` default): neighbouring feet of a
    // shrunken wheel would otherwise be speculative self-contacts of the multibody.
    loaded.multibody_mut().damping_mut().fill(0.0);
    loaded.multibody_mut().set_self_contacts_enabled(false);
    // `<mimic>` couplings become exact reduced coordinates where Rapier can take them
    // (see `Multibody::is_dof_coupling_exact`); the rest stay velocity constraints.
    loaded.multibody_mut().set_exact_dof_couplings(true);
    for (j, joint) in robot.joints.iter().enumerate() {
        let c = index[joint.child.link.as_str()];
        let link_id = loaded.multibody_link_id(c);
        let dof = loaded
            .multibody()
            .link(link_id)
            .expect("link")
            .assembly_id();
        let limit = &joint.limit;
        loaded.joints.push(LoadedJoint {
            name: joint.name.clone(),
            kind: kinds[j],
            child: c,
            dof,
            axis: kinds[j].first_axis(),
            handle: handles[&j],
            effort: if limit.effort > 0.0 {
                limit.effort
            } else {
                f64::INFINITY
            },
            velocity: if limit.velocity > 0.0 {
                limit.velocity
            } else {
                f64::INFINITY
            },
        });
    }
    for joint in &robot.joints {
        let me = loaded.joint(&joint.name).expect("joint").clone();
        if let Some(d) = &joint.dynamics {
            let n = me.kind.ndofs();
            let mb = loaded.multibody_mut();
            for k in 0..n {
                mb.damping_mut()[me.dof + k] = d.damping;
                mb.frictions_mut()[me.dof + k] = d.friction;
            }
        }
        if let Some(m) = &joint.mimic {
            let leader = loaded.joint(&m.joint).expect("checked above").clone();
            let coupling = MultibodyDofCoupling {
                link1: loaded.multibody_link_id(leader.child),
                dof1: 0,
                axis1: leader.axis,
                link2: loaded.multibody_link_id(me.child),
                dof2: 0,
                axis2: me.axis,
                coeff: m.multiplier.unwrap_or(1.0),
                offset: m.offset.unwrap_or(0.0),
            };
            loaded.multibody_mut().add_dof_coupling(coupling);
            loaded.couplings.push(Coupling {
                follower: joint.name.clone(),
                leader: m.joint.clone(),
                multiplier: coupling.coeff,
                offset: coupling.offset,
            });
        }
    }
    for spring in &gazebo.springs {
        let joint = loaded
            .joint(&spring.reference)
            .expect("checked above")
            .clone();
        if let Some((mb, link)) = loaded.world.multibody_joints.get_mut(joint.handle) {
            mb.link_mut(link).expect("link").joint.set_spring(
                joint.axis,
                spring.stiffness,
                spring.reference_position,
            );
        }
        loaded.springs.push(Spring {
            joint: spring.reference.clone(),
            stiffness: spring.stiffness,
            reference: spring.reference_position,
        });
    }
    loaded.ignored.extend(gazebo.ignored.iter().cloned());
}

fn kind(t: &urdf_rs::JointType) -> Result<JointKind, String> {
    Ok(match t {
        urdf_rs::JointType::Fixed => JointKind::Fixed,
        urdf_rs::JointType::Revolute => JointKind::Revolute,
        urdf_rs::JointType::Continuous => JointKind::Continuous,
        urdf_rs::JointType::Prismatic => JointKind::Prismatic,
        urdf_rs::JointType::Planar => JointKind::Planar,
        urdf_rs::JointType::Floating => JointKind::Floating,
        urdf_rs::JointType::Spherical => {
            return Err("type \"spherical\" is not part of URDF; expected fixed, revolute, continuous, prismatic, planar or floating".into())
        }
    })
}

/// The multibody joint of a URDF joint: frame 1 = `<origin>` rotated so that
/// x runs along `<axis>`, frame 2 = the same rotation in the child (whose frame
/// is the joint frame, URDF's convention).
fn generic_joint(joint: &urdf_rs::Joint, kind: JointKind) -> Result<GenericJoint, String> {
    let axis = Vector::from_array(joint.axis.xyz.0);
    let norm = axis.length();
    if kind != JointKind::Fixed && kind != JointKind::Floating && norm < 1e-9 {
        return Err("<axis xyz> is zero; expected a non-zero direction".into());
    }
    let align = if norm > 0.0 {
        Rotation::from_rotation_arc(Vector::X, axis / norm)
    } else {
        Rotation::IDENTITY
    };
    let frame1 = urdf_pose(&joint.origin) * Pose::from_rotation(align);
    let frame2 = Pose::from_rotation(align);
    let locked = match kind {
        JointKind::Fixed => JointAxesMask::LOCKED_FIXED_AXES,
        JointKind::Revolute | JointKind::Continuous => JointAxesMask::LOCKED_REVOLUTE_AXES,
        JointKind::Prismatic => JointAxesMask::LOCKED_PRISMATIC_AXES,
        JointKind::Planar => JointAxesMask::LIN_X | JointAxesMask::ANG_Y | JointAxesMask::ANG_Z,
        JointKind::Floating => JointAxesMask::empty(),
    };
    let mut builder = GenericJointBuilder::new(locked)
        .local_frame1(frame1)
        .local_frame2(frame2)
        .contacts_enabled(false);
    let (lo, hi) = (joint.limit.lower, joint.limit.upper);
    let limited = matches!(kind, JointKind::Revolute | JointKind::Prismatic)
        && lo.is_finite()
        && hi.is_finite()
        && lo < hi;
    if limited {
        let axis = if kind == JointKind::Revolute {
            JointAxis::AngX
        } else {
            JointAxis::LinX
        };
        builder = builder.limits(axis, [lo, hi]);
    }
    Ok(builder.build())
}

fn check_joint_numbers(joint: &urdf_rs::Joint) -> Result<(), String> {
    let numbers = joint
        .origin
        .xyz
        .0
        .iter()
        .chain(joint.origin.rpy.0.iter())
        .chain(joint.axis.xyz.0.iter())
        .copied();
    if numbers.clone().any(|x| !x.is_finite()) {
        return Err("<origin> or <axis> has a non-finite number; expected finite numbers".into());
    }
    let l = &joint.limit;
    if l.lower.is_nan() || l.upper.is_nan() || l.effort.is_nan() || l.velocity.is_nan() {
        return Err("<limit> has NaN; expected numbers".into());
    }
    if l.effort < 0.0 || l.velocity < 0.0 {
        return Err(format!(
            "<limit effort={} velocity={}>: expected limits ≥ 0",
            l.effort, l.velocity
        ));
    }
    if numbers.clone().any(|x| x.abs() > MAX_COORDINATE) {
        return Err(format!(
            "<origin> or <axis> has a number beyond ±{MAX_COORDINATE:e}; expected a robot's dimensions in m"
        ));
    }
    if l.lower.is_finite() && l.upper.is_finite() && l.lower > l.upper {
        return Err(format!(
            "<limit lower={} upper={}>: expected lower ≤ upper",
            l.lower, l.upper
        ));
    }
    if let Some(d) = &joint.dynamics {
        if !(d.damping.is_finite()
            && d.damping >= 0.0
            && d.friction.is_finite()
            && d.friction >= 0.0)
        {
            return Err(format!(
                "<dynamics damping={} friction={}>: expected finite numbers ≥ 0",
                d.damping, d.friction
            ));
        }
    }
    Ok(())
}

fn check_inertial(link: &urdf_rs::Link) -> Result<(), String> {
    let i = &link.inertial;
    let numbers = [
        i.mass.value,
        i.inertia.ixx,
        i.inertia.ixy,
        i.inertia.ixz,
        i.inertia.iyy,
        i.inertia.iyz,
        i.inertia.izz,
    ]
    .into_iter()
    .chain(i.origin.xyz.0)
    .chain(i.origin.rpy.0);
    if numbers.clone().any(|x| !x.is_finite()) {
        return Err("<inertial> has a non-finite number; expected finite numbers".into());
    }
    if i.mass.value < 0.0 {
        return Err(format!(
            "<mass value={}>: expected a mass ≥ 0 kg",
            i.mass.value
        ));
    }
    if i.mass.value > MAX_MASS || numbers.clone().any(|x| x.abs() > MAX_COORDINATE) {
        return Err(format!(
            "<inertial> has a mass beyond {MAX_MASS:e} kg or a number beyond ±{MAX_COORDINATE:e}; expected a robot's masses, inertias and dimensions"
        ));
    }
    if i.mass.value > 0.0 {
        let t = &i.inertia;
        // Sylvester's criterion: all leading principal minors positive.
        let m1 = t.ixx;
        let m2 = t.ixx * t.iyy - t.ixy * t.ixy;
        let m3 = t.ixx * (t.iyy * t.izz - t.iyz * t.iyz) - t.ixy * (t.ixy * t.izz - t.iyz * t.ixz)
            + t.ixz * (t.ixy * t.iyz - t.iyy * t.ixz);
        if !(m1 > 0.0 && m2 > 0.0 && m3 > 0.0) {
            return Err(format!(
                "<inertia ixx={} ixy={} ixz={} iyy={} iyz={} izz={}> is not positive definite; expected a physical inertia tensor",
                t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz
            ));
        }
        // A rigid body's principal moments obey the triangle inequality, a + b ≥ c
        // (equality for a flat plate), up to rounding.
        let rows = inertia_rows(t);
        let tensor = nalgebra::Matrix3::from_fn(|r, c| rows[r][c]);
        let mut moments: Vec<f64> = tensor.symmetric_eigenvalues().iter().copied().collect();
        moments.sort_by(f64::total_cmp);
        if moments[0] + moments[1] < moments[2] * (1.0 - 1e-9) {
            return Err(format!(
                "<inertia ixx={} ixy={} ixz={} iyy={} iyz={} izz={}>: principal moments {:.6e}, {:.6e}, {:.6e} break the triangle inequality (a + b ≥ c); expected a rigid body's inertia",
                t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz, moments[0], moments[1], moments[2]
            ));
        }
    }
    let visuals = link
        .visual
        .iter()
        .map(|v| ("visual", &v.origin, &v.geometry));
    let collisions = link
        .collision
        .iter()
        .map(|c| ("collision", &c.origin, &c.geometry));
    for (what, origin, g) in visuals.chain(collisions) {
        let dims: Vec<f64> = match g {
            urdf_rs::Geometry::Box { size } => size.0.to_vec(),
            urdf_rs::Geometry::Cylinder { radius, length }
            | urdf_rs::Geometry::Capsule { radius, length } => vec![*radius, *length],
            urdf_rs::Geometry::Sphere { radius } => vec![*radius],
            urdf_rs::Geometry::Mesh { scale, .. } => {
                scale.as_ref().map(|s| s.0.to_vec()).unwrap_or_default()
            }
        };
        if origin
            .xyz
            .0
            .iter()
            .chain(origin.rpy.0.iter())
            .any(|x| !x.is_finite())
        {
            return Err(format!(
                "<{what}><origin> has a non-finite number; expected finite numbers"
            ));
        }
        if dims.iter().any(|x| !x.is_finite() || *x < 0.0) {
            return Err(format!(
                "<{what}> {} has a negative or non-finite size; expected finite sizes ≥ 0",
                geometry_name(g)
            ));
        }
    }
    Ok(())
}

/// A URDF `<inertia>` as the rows of its symmetric tensor.
fn inertia_rows(t: &urdf_rs::Inertia) -> [[f64; 3]; 3] {
    [
        [t.ixx, t.ixy, t.ixz],
        [t.ixy, t.iyy, t.iyz],
        [t.ixz, t.iyz, t.izz],
    ]
}

/// Mass, COM and inertia tensor (about the COM, in the link frame):
/// I_link = R · I_inertial · Rᵀ with R from `<inertial><origin rpy>`.
fn link_inertial(link: &urdf_rs::Link) -> (f64, Vector, [[f64; 3]; 3]) {
    let i = &link.inertial;
    let local = inertia_rows(&i.inertia);
    let r = rpy_matrix(i.origin.rpy.0);
    let mut out = [[0.0; 3]; 3];
    for a in 0..3 {
        for b in 0..3 {
            let mut s = 0.0;
            for c in 0..3 {
                for d in 0..3 {
                    s += r[a][c] * local[c][d] * r[b][d];
                }
            }
            out[a][b] = s;
        }
    }
    (i.mass.value, Vector::from_array(i.origin.xyz.0), out)
}

/// URDF's fixed-axis roll-pitch-yaw: R = Rz(yaw) · Ry(pitch) · Rx(roll).
fn rpy_rotation([roll, pitch, yaw]: [f64; 3]) -> Rotation {
    Rotation::from_rotation_z(yaw)
        * Rotation::from_rotation_y(pitch)
        * Rotation::from_rotation_x(roll)
}

fn rpy_matrix(rpy: [f64; 3]) -> [[f64; 3]; 3] {
    let m = rapier3d_f64::math::Matrix::from_quat(rpy_rotation(rpy));
    let c = m.to_cols_array_2d();
    // to_cols_array_2d gives columns; transpose to rows.
    [
        [c[0][0], c[1][0], c[2][0]],
        [c[0][1], c[1][1], c[2][1]],
        [c[0][2], c[1][2], c[2][2]],
    ]
}

/// Mass properties from a COM, a mass and an inertia tensor about the COM (link
/// frame), diagonalised by nalgebra. Parry's `MassProperties::with_inertia_matrix`
/// (glamx's eigensolver) pairs the moments with the wrong axes when two are equal:
/// the Franka Panda fingers' diag(a, a, b) came out as diag(b, a, a).
fn principal_mass_properties(com: Vector, mass: f64, rows: [[f64; 3]; 3]) -> MassProperties {
    let diagonal = rows[0][1] == 0.0 && rows[0][2] == 0.0 && rows[1][2] == 0.0;
    if diagonal {
        // Already principal: nothing to diagonalise, nothing to round.
        let moments = Vector::new(rows[0][0], rows[1][1], rows[2][2]).max(Vector::ZERO);
        return MassProperties::with_principal_inertia_frame(
            com,
            mass,
            moments,
            Rotation::IDENTITY,
        );
    }
    let eigen = nalgebra::Matrix3::from_fn(|r, c| rows[r][c]).symmetric_eigen();
    let (mut axes, mut moments) = (eigen.eigenvectors, eigen.eigenvalues);
    if axes.determinant() < 0.0 {
        axes.swap_columns(1, 2);
        moments.swap_rows(1, 2);
    }
    let q = nalgebra::UnitQuaternion::from_rotation_matrix(
        &nalgebra::Rotation3::from_matrix_unchecked(axes),
    );
    MassProperties::with_principal_inertia_frame(
        com,
        mass,
        Vector::new(
            moments[0].max(0.0),
            moments[1].max(0.0),
            moments[2].max(0.0),
        ),
        Rotation::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

/// A URDF `<origin>` as a pose.
fn urdf_pose(origin: &urdf_rs::Pose) -> Pose {
    Pose::from_parts(Vector::from_array(origin.xyz.0), rpy_rotation(origin.rpy.0))
}

/// A `<geometry>` as a parry shape (along parry's axes: see [`shape_frame`]).
fn collision_shape(g: &urdf_rs::Geometry, meshes: &mut MeshSource) -> Result<SharedShape, String> {
    Ok(match g {
        urdf_rs::Geometry::Box { size } => {
            SharedShape::cuboid(size.0[0] / 2.0, size.0[1] / 2.0, size.0[2] / 2.0)
        }
        urdf_rs::Geometry::Cylinder { radius, length } => {
            SharedShape::cylinder(length / 2.0, *radius)
        }
        urdf_rs::Geometry::Capsule { radius, length } => {
            SharedShape::capsule_y(length / 2.0, *radius)
        }
        urdf_rs::Geometry::Sphere { radius } => SharedShape::ball(*radius),
        urdf_rs::Geometry::Mesh { filename, scale } => {
            meshes.shape(filename, scale.as_ref().map_or([1.0; 3], |s| s.0))?
        }
    })
}

/// Parry's cylinders and capsules run along y, URDF's along z.
fn shape_frame(g: &urdf_rs::Geometry) -> Pose {
    match g {
        urdf_rs::Geometry::Cylinder { .. } | urdf_rs::Geometry::Capsule { .. } => {
            Pose::from_rotation(Rotation::from_rotation_x(std::f64::consts::FRAC_PI_2))
        }
        _ => Pose::IDENTITY,
    }
}

fn geometry_name(g: &urdf_rs::Geometry) -> String {
    match g {
        urdf_rs::Geometry::Box { .. } => "box".into(),
        urdf_rs::Geometry::Cylinder { .. } => "cylinder".into(),
        urdf_rs::Geometry::Capsule { .. } => "capsule".into(),
        urdf_rs::Geometry::Sphere { .. } => "sphere".into(),
        urdf_rs::Geometry::Mesh { filename, .. } => format!("mesh {filename:?}"),
    }
}
