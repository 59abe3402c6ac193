//! `monodrive urdf check`: what the loader made of a URDF (ROS's `check_urdf`).

use super::loader::{Coupling, JointKind, LoadedRobot, Spring};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt;

/// A loaded URDF, summarised.
#[derive(Debug, Clone, Serialize)]
pub struct CheckReport {
    /// The robot's name.
    pub name: String,
    /// Link tree, depth-first: (depth, link, joint kind from its parent, joint name).
    pub tree: Vec<TreeEntry>,
    /// Rigid bodies created (one per link).
    pub bodies: usize,
    /// Colliders created.
    pub colliders: usize,
    /// Colliders by shape: `box`, `cylinder`, `sphere`, `capsule`, and for
    /// meshes `convex hull` or `triangle mesh`.
    pub shapes: BTreeMap<&'static str, usize>,
    /// Whether the root is attached to the world (else it floats).
    pub fixed_base: bool,
    /// Degrees of freedom of the multibody (6 of them for a floating base).
    pub dofs: usize,
    /// Sum of the links' masses \[kg\].
    pub total_mass: f64,
    /// `<mimic>` couplings.
    pub couplings: Vec<Coupling>,
    /// Gazebo springs.
    pub springs: Vec<Spring>,
    /// What was read but not simulated.
    pub ignored: Vec<String>,
    /// What the loader inferred or repaired ([`LoadedRobot::notes`]).
    pub notes: Vec<String>,
}

/// One line of the link tree.
#[derive(Debug, Clone, Serialize)]
pub struct TreeEntry {
    /// Depth below the root.
    pub depth: usize,
    /// Link name.
    pub link: String,
    /// Joint from the parent (None for the root).
    pub joint: Option<String>,
    /// Its kind.
    pub kind: Option<JointKind>,
    /// Link mass \[kg\].
    pub mass: f64,
}

impl CheckReport {
    /// Summarises a loaded robot.
    pub fn new(robot: &LoadedRobot) -> Self {
        let mut tree = Vec::new();
        let mut stack = vec![(robot.root, 0usize)];
        while let Some((l, depth)) = stack.pop() {
            let joint = robot.joints.iter().find(|j| j.child == l);
            tree.push(TreeEntry {
                depth,
                link: robot.links[l].name.clone(),
                joint: joint.map(|j| j.name.clone()),
                kind: joint.map(|j| j.kind),
                mass: robot.links[l].mass,
            });
            let mut children: Vec<usize> = (0..robot.links.len())
                .filter(|&c| robot.links[c].parent == Some(l))
                .collect();
            children.reverse();
            stack.extend(children.into_iter().map(|c| (c, depth + 1)));
        }
        Self {
            name: robot.name.clone(),
            tree,
            bodies: robot.links.len(),
            colliders: robot.world.colliders.len(),
            shapes: shape_counts(robot),
            fixed_base: robot.world.bodies[robot.links[robot.root].body].is_fixed(),
            dofs: robot.ndofs(),
            total_mass: robot.links.iter().map(|l| l.mass).sum(),
            couplings: robot.couplings.clone(),
            springs: robot.springs.clone(),
            ignored: robot.ignored.clone(),
            notes: robot.notes.clone(),
        }
    }
}

/// How many colliders of each shape the robot has.
fn shape_counts(robot: &LoadedRobot) -> BTreeMap<&'static str, usize> {
    use rapier3d_f64::prelude::ShapeType;
    let mut counts = BTreeMap::new();
    for (_, c) in robot.world.colliders.iter() {
        let name = match c.shape().shape_type() {
            ShapeType::Cuboid => "box",
            ShapeType::Cylinder => "cylinder",
            ShapeType::Ball => "sphere",
            ShapeType::Capsule => "capsule",
            ShapeType::ConvexPolyhedron => "convex hull",
            ShapeType::TriMesh => "triangle mesh",
            _ => "other",
        };
        *counts.entry(name).or_insert(0) += 1;
    }
    counts
}

impl fmt::Display for CheckReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "robot {:?}: {} bodies, {} colliders, {} DoFs, total mass {:.6} kg",
            self.name, self.bodies, self.colliders, self.dofs, self.total_mass
        )?;
        let shapes: Vec<String> = self
            .shapes
            .iter()
            .map(|(s, n)| format!("{n} {s}"))
            .collect();
        if !shapes.is_empty() {
            writeln!(f, "colliders: {}", shapes.join(", "))?;
        }
        for e in &self.tree {
            let joint = match (&e.joint, e.kind) {
                (Some(j), Some(k)) => format!("  <- {j} ({})", k.as_str()),
                _ if self.fixed_base => "  (root, fixed to the world)".into(),
                _ => "  (root, floating)".into(),
            };
            writeln!(
                f,
                "{}{} [{} kg]{joint}",
                "  ".repeat(e.depth),
                e.link,
                e.mass
            )?;
        }
        writeln!(f, "couplings: {}", self.couplings.len())?;
        for c in &self.couplings {
            writeln!(
                f,
                "  {} = {}·{} + {}",
                c.follower, c.multiplier, c.leader, c.offset
            )?;
        }
        writeln!(f, "springs: {}", self.springs.len())?;
        for s in &self.springs {
            writeln!(
                f,
                "  {}: k = {}, rest = {}",
                s.joint, s.stiffness, s.reference
            )?;
        }
        writeln!(f, "ignored: {}", self.ignored.len())?;
        for i in &self.ignored {
            writeln!(f, "  {i}")?;
        }
        writeln!(f, "notes: {}", self.notes.len())?;
        for n in &self.notes {
            writeln!(f, "  {n}")?;
        }
        Ok(())
    }
}
