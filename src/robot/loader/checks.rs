//! The URDF's checks before anything is built: names, numbers, masses,
//! inertials, references and that the joints form one tree.

use super::inertia::inertia_rows;
use super::loaded::JointKind;
use crate::error::Error;
use crate::robot::xml::UrdfXml;
use rapier3d_f64::prelude::*;
use std::collections::HashMap;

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

/// A URDF's checked topology: links and joints by name, each link's parent joint,
/// the root, each link's child joints, the joints in depth-first order from the
/// root (parents before children) and each joint's kind.
pub(super) struct Tree<'a> {
    pub(super) index: HashMap<&'a str, usize>,
    pub(super) joint_names: HashMap<&'a str, usize>,
    pub(super) parent_joint: Vec<Option<usize>>,
    pub(super) root: usize,
    pub(super) children: Vec<Vec<usize>>,
    pub(super) order: Vec<usize>,
    pub(super) kinds: Vec<JointKind>,
}

impl<'a> Tree<'a> {
    /// Checks names, numbers and inertials, and that the joints form one tree.
    pub(super) fn check(
        robot: &'a urdf_rs::Robot,
        xml: &UrdfXml,
        allow_large: bool,
    ) -> Result<Self, Error> {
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

/// Moving links need mass: each rigid cluster (a link plus the links welded to it
/// by fixed joints) that moves must weigh something, and so must a floating base.
pub(super) fn check_masses(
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
pub(super) fn cluster_mass(robot: &urdf_rs::Robot, tree: &Tree, l: usize) -> f64 {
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
pub(super) fn check_references(
    robot: &urdf_rs::Robot,
    xml: &UrdfXml,
    tree: &Tree,
    gazebo: &crate::robot::xml::Gazebo,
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

pub(super) fn kind(t: &urdf_rs::JointType) -> Result<JointKind, String> {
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
                "<inertia ixx={} ixy={} ixz={} iyy={} iyz={} izz={}>: principal moments {:.6e}, {:.6e}, {:.6e} break the triangle inequality (a + b ≥ c); expected a rigid body's inertia (--balance-inertia, or balance_inertia = true in a scenario, scales the two smaller up to a + b = c)",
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

fn geometry_name(g: &urdf_rs::Geometry) -> String {
    match g {
        urdf_rs::Geometry::Box { .. } => "box".into(),
        urdf_rs::Geometry::Cylinder { .. } => "cylinder".into(),
        urdf_rs::Geometry::Capsule { .. } => "capsule".into(),
        urdf_rs::Geometry::Sphere { .. } => "sphere".into(),
        urdf_rs::Geometry::Mesh { filename, .. } => format!("mesh {filename:?}"),
    }
}
