//! The URDF into Rapier: the entry points, then bodies, joints, DoF offsets,
//! couplings, springs, damping and friction, in that order.

use super::checks::{check_masses, check_references, cluster_mass, Tree};
use super::inertia::{balance_inertias, link_inertial, principal_mass_properties, urdf_pose};
use super::loaded::{
    Base, Coupling, JointKind, LoadOptions, LoadedJoint, LoadedLink, LoadedRobot, Spring,
};
use crate::error::Error;
use crate::robot::mesh::MeshSource;
use crate::robot::xml::UrdfXml;
use rapier3d_f64::math::{Pose, Rotation, Vector};
use rapier3d_f64::prelude::*;
use std::collections::HashMap;
use std::path::Path;

/// Loads a URDF file; relative mesh filenames are relative to its directory.
pub fn load_urdf_file(path: &Path, options: &LoadOptions) -> Result<LoadedRobot, Error> {
    let text = crate::robot::xml::read_urdf(path, options.allow_large)?;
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
    let mut robot = urdf_rs::read_from_string(text).map_err(|e| Error::Urdf {
        file: file.to_string(),
        line: None,
        element: "robot".into(),
        message: format!("not a valid URDF: {e}"),
    })?;
    let balanced = match options.balance_inertia {
        true => balance_inertias(&mut robot),
        false => Vec::new(),
    };
    let mut meshes = MeshSource::new(options);
    let mut loaded = build(&robot, &xml, options, &mut meshes)?;
    loaded.notes = meshes.notes().into_iter().chain(balanced).collect();
    Ok(loaded)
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
        notes: Vec::new(),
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
    gazebo: &crate::robot::xml::Gazebo,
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
                .restitution(0.0)
                .collision_groups(ROBOT_COLLISION_GROUPS);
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

/// A robot's links touch the world, never each other (Gazebo's `self_collide`
/// default; the multibody's self-contacts are off too). As a collision group the
/// broad phase drops their pairs before the narrow phase sees them: the 16 feet
/// of a wheel overlap their hub and their neighbours.
const ROBOT_COLLISION_GROUPS: InteractionGroups = InteractionGroups::new(
    Group::GROUP_1,
    Group::GROUP_1.complement(),
    InteractionTestMode::And,
);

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
    gazebo: &crate::robot::xml::Gazebo,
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
