//! What both models know of the robot, read back from its URDF (never retyped):
//! the reduced model's M1, M2, lp, ls, r0, k (thesis Table 3.1) and the
//! multibody's feet, foot radius and carriage limits.

use super::loader::{LoadedJoint, LoadedRobot};
use super::names::{foot_joint, foot_link, hub_link, leader_joint, CARRIAGE_SLIDE, MOTOR, SHAFT};
use crate::error::Error;
use rapier3d_f64::math::Vector;
use serde::Serialize;

/// The monodrive robot as described by a URDF.
#[derive(Debug, Clone, Serialize)]
pub struct Description {
    /// M1: every link that does not move with d (shaft, wheels, frame) \[kg\].
    pub m1: f64,
    /// M2: the `carriage_slide` joint's subtree, the mass that moves with d \[kg\].
    pub m2: f64,
    /// lp: the pendulum's gravity moment arm, |Σ m·c| over the `motor`
    /// joint's subtree divided by M2, at d = 0 \[m\]. With the frame's COM on
    /// the shaft axis (the default) it is the carriage's COM distance; a frame
    /// off the axis lengthens it. Statics and the planar pendulum depend on the
    /// pendulum only through M1 + M2, M2·lp, the moment M2·d and its inertia
    /// about the axis, so this lumping is exact for them.
    pub lp: f64,
    /// ls: distance between the two hubs \[m\].
    pub ls: f64,
    /// r0: the wheel spring's rest radius \[m\].
    pub r0: f64,
    /// k: the wheel spring's stiffness \[N/m\].
    pub k: f64,
    /// N: feet per wheel.
    pub feet: u32,
    /// Radius of the ball feet \[m\].
    pub foot_radius: f64,
    /// The radius at which a wheel's spring bottoms out: its leader foot
    /// joint's lower limit (0 without one) \[m\].
    pub spring_stop: f64,
    /// Carriage travel, from the `carriage_slide` limits \[m\].
    pub carriage_travel: f64,
    /// d_dot: the carriage's speed limit, from `carriage_slide`'s `<limit velocity>` \[m/s\].
    pub d_dot: f64,
    /// Moment of inertia of the pendulum about the shaft axis at d = 0 \[kg·m²\].
    pub pendulum_inertia: f64,
    /// Inertia of the rolling side (everything but the pendulum) about the
    /// shaft axis with every foot at its hub \[kg·m²\].
    pub rolling_inertia: f64,
    /// Inertia of the rolling side about the vertical through the shaft
    /// midpoint (shaft level), feet at their hubs \[kg·m²\].
    pub yaw_inertia: f64,
    /// Mass of all feet of both wheels: what moves out to the wheel radius \[kg\].
    pub foot_mass: f64,
    /// Radii r1,2 = c2 ± c1·d fitted to the multibody (`monodrive calibrate`);
    /// not in the URDF, so None until a calibration sets it.
    pub calibrated: Option<Linear>,
    /// Where the mechanism's parts are in the loaded robot.
    #[serde(skip)]
    pub parts: Parts,
}

/// The linearised wheel radii r1 = c2 + c1·d, r2 = c2 − c1·d (thesis 3.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Linear {
    /// c1: radius change per metre of carriage travel (a length as printed).
    pub c1: f64,
    /// c2: both radii at d = 0 \[m\].
    pub c2: f64,
}

impl Linear {
    /// (r1, r2) at carriage position d.
    pub fn radii(&self, d: f64) -> (f64, f64) {
        (self.c2 + self.c1 * d, self.c2 - self.c1 * d)
    }
}

/// The mechanism's parts found by name in a loaded robot, each one missing
/// an error naming the URDF `file` ([`Error::NotMonodrive`]).
struct Lookup<'a> {
    robot: &'a LoadedRobot,
    file: &'a str,
}

impl Lookup<'_> {
    fn missing(&self, what: &str) -> Error {
        Error::NotMonodrive {
            file: self.file.to_string(),
            message: what.to_string(),
        }
    }

    fn joint_index(&self, name: &str) -> Result<usize, Error> {
        (self.robot.joints.iter().position(|j| j.name == name))
            .ok_or_else(|| self.missing(&format!("no joint named {name:?}")))
    }

    fn link(&self, name: &str) -> Result<usize, Error> {
        (self.robot.link(name)).ok_or_else(|| self.missing(&format!("no link named {name:?}")))
    }

    /// N: wheel 1's feet, counted from foot 0 (at least 3).
    fn feet(&self) -> Result<u32, Error> {
        let feet = (0..)
            .take_while(|&i| self.robot.joint(&foot_joint(1, i)).is_some())
            .count() as u32;
        if feet < 3 {
            return Err(self.missing("fewer than 3 feet on wheel 1"));
        }
        Ok(feet)
    }

    /// The radius of the leader foot's ball (wheel 1's foot 0).
    fn foot_radius(&self, parts: &Parts) -> Result<f64, Error> {
        let robot = self.robot;
        let foot = robot.joints[parts.feet[0][0]].child;
        robot.world.bodies[robot.links[foot].body]
            .colliders()
            .first()
            .and_then(|&c| robot.world.colliders[c].shape().as_ball().map(|b| b.radius))
            .ok_or_else(|| self.missing(&format!("{} has no ball collider", foot_link(1, 0))))
    }

    /// The parts' indices: the motor and the carriage first, then the hubs
    /// and each wheel's as many feet as wheel 1 has.
    fn parts(&self) -> Result<Parts, Error> {
        let (motor, carriage) = (self.joint_index(MOTOR)?, self.joint_index(CARRIAGE_SLIDE)?);
        let feet = self.feet()?;
        let wheel_feet = |w: u32| -> Result<Vec<usize>, Error> {
            (0..feet)
                .map(|i| self.joint_index(&foot_joint(w, i)))
                .collect()
        };
        Ok(Parts {
            motor,
            carriage,
            hubs: [self.link(&hub_link(1))?, self.link(&hub_link(2))?],
            feet: [wheel_feet(1)?, wheel_feet(2)?],
        })
    }
}

/// A prismatic joint's limits \[min, max\] along its axis, if it has them.
fn slide_limits(robot: &LoadedRobot, joint: &LoadedJoint) -> Option<[f64; 2]> {
    let (mb, id) = robot.world.multibody_joints.get(joint.handle)?;
    let joint = mb.link(id)?.joint();
    joint
        .data
        .limits(rapier3d_f64::prelude::JointAxis::LinX)
        .map(|l| [l.min, l.max])
}

/// The loaded robot's masses, moments and inertias in the shaft's frame at
/// the zero configuration, summed link by link (parallel-axis theorem):
/// what moves with the pendulum (the `pendulum` link's subtree) and with the
/// carriage (the `carriage` link's), and the rest, which rolls.
struct Masses {
    total: f64,
    m2: f64,
    /// Σ m·c over the pendulum \[kg·m\].
    moment: Vector,
    pendulum_inertia: f64,
    rolling_inertia: f64,
    yaw_inertia: f64,
}

impl Masses {
    fn of(robot: &LoadedRobot, pendulum: usize, carriage: usize) -> Self {
        let root_pose = *robot.world.bodies[robot.links[robot.root].body].position();
        let local_com = |l: usize| -> Vector {
            let b = &robot.world.bodies[robot.links[l].body];
            root_pose.inverse_transform_point(b.position().transform_point(robot.links[l].com))
        };
        // I_aa of link l about axis `a` of the shaft frame, through the link's COM.
        let central = |l: usize, a: Vector| -> f64 {
            let rel =
                root_pose.rotation.inverse() * *robot.world.bodies[robot.links[l].body].rotation();
            let a = rel.inverse() * a;
            let i = robot.links[l].inertia;
            (0..3)
                .map(|r| (0..3).map(|c| a[r] * i[r][c] * a[c]).sum::<f64>())
                .sum()
        };
        let mut m = Masses {
            total: 0.0,
            m2: 0.0,
            moment: Vector::ZERO,
            pendulum_inertia: 0.0,
            rolling_inertia: 0.0,
            yaw_inertia: 0.0,
        };
        // Inertias about the shaft axis (y) and the vertical (z) through the shaft
        // midpoint.
        for (l, info) in robot.links.iter().enumerate() {
            let c = local_com(l);
            let about_shaft = central(l, Vector::Y) + info.mass * (c.x * c.x + c.z * c.z);
            m.total += info.mass;
            if robot.in_subtree(l, pendulum) {
                m.moment += info.mass * c;
                m.pendulum_inertia += about_shaft;
                if robot.in_subtree(l, carriage) {
                    m.m2 += info.mass;
                }
            } else {
                m.rolling_inertia += about_shaft;
                m.yaw_inertia += central(l, Vector::Z) + info.mass * (c.x * c.x + c.y * c.y);
            }
        }
        m
    }
}

/// Where the mechanism's parts are in a loaded robot: indices into
/// [`LoadedRobot::joints`] and [`LoadedRobot::links`], the same for every
/// load of the same URDF, found once by name ([`super::names`]).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Parts {
    /// The motor joint.
    pub motor: usize,
    /// The carriage's slide joint.
    pub carriage: usize,
    /// Each wheel's hub link.
    pub hubs: [usize; 2],
    /// Each wheel's foot joints, the leader first.
    pub feet: [Vec<usize>; 2],
}

impl Description {
    /// What the torque laws need of the pendulum under gravity `g`: its inertia
    /// about the shaft and the gravity torque M2·g·lp it must hold at γ = π/2.
    pub fn pendulum(&self, g: f64) -> crate::control::Pendulum {
        crate::control::Pendulum {
            inertia: self.pendulum_inertia,
            gravity_torque: self.m2 * g * self.lp,
        }
    }

    /// Loads URDF text (named `file` in errors) and reads its description.
    pub fn from_urdf(text: &str, file: &str) -> Result<Self, Error> {
        let robot = super::loader::load_urdf_str(text, file, &super::LoadOptions::default())?;
        Self::from_loaded(&robot, file)
    }

    /// Checks a carriage position d against the carriage travel.
    pub fn check_carriage_position(&self, d: f64) -> Result<(), Error> {
        if d.is_finite() && d.abs() <= self.carriage_travel {
            return Ok(());
        }
        Err(Error::Param {
            name: "d",
            value: d,
            expected: format!(
                "|d| ≤ the carriage travel {} m (from the URDF's carriage_slide limits)",
                self.carriage_travel
            ),
        })
    }

    /// Reads the description from a freshly loaded robot (bodies at the zero
    /// configuration). `file` names the URDF in errors.
    pub fn from_loaded(robot: &LoadedRobot, file: &str) -> Result<Self, Error> {
        let find = Lookup { robot, file };
        let missing = |what: &str| find.missing(what);
        let parts = find.parts()?;
        let shaft = find.link(SHAFT)?;
        if robot.root != shaft {
            return Err(missing(&format!("the root link is not {SHAFT:?}")));
        }
        let (motor, carriage) = (&robot.joints[parts.motor], &robot.joints[parts.carriage]);
        let root_pose = *robot.world.bodies[robot.links[shaft].body].position();
        let Masses {
            total,
            m2,
            moment,
            pendulum_inertia,
            rolling_inertia,
            yaw_inertia,
        } = Masses::of(robot, motor.child, carriage.child);
        if m2 <= 0.0 {
            return Err(missing(
                "the carriage (the carriage_slide joint's subtree) has no mass",
            ));
        }
        let hub = |l: usize| {
            root_pose.inverse_transform_point(robot.world.bodies[robot.links[l].body].translation())
        };
        let ls = (hub(parts.hubs[1]) - hub(parts.hubs[0])).length();
        let spring = |w: u32| {
            robot
                .springs
                .iter()
                .find(|s| s.joint == leader_joint(w))
                .ok_or_else(|| missing(&format!("no spring on {:?}", leader_joint(w))))
        };
        let (s1, s2) = (spring(1)?, spring(2)?);
        if s1.stiffness != s2.stiffness || s1.reference != s2.reference {
            return Err(missing(
                "the two wheel springs differ; the reduced models assume equal wheels",
            ));
        }
        let foot_mass = (parts.feet.iter().flatten())
            .map(|&j| robot.links[robot.joints[j].child].mass)
            .sum();
        Ok(Self {
            m1: total - m2,
            m2,
            lp: (moment.x * moment.x + moment.z * moment.z).sqrt() / m2,
            ls,
            r0: s1.reference,
            k: s1.stiffness,
            feet: parts.feet[0].len() as u32,
            foot_radius: find.foot_radius(&parts)?,
            spring_stop: slide_limits(robot, &robot.joints[parts.feet[0][0]]).map_or(0.0, |l| l[0]),
            carriage_travel: slide_limits(robot, carriage).map_or(f64::INFINITY, |l| l[1]),
            d_dot: carriage.velocity,
            pendulum_inertia,
            rolling_inertia,
            yaw_inertia,
            foot_mass,
            calibrated: None,
            parts,
        })
    }
}
