//! Any URDF run passively, as `monodrive sim` runs a robot that is not a
//! monodrive: its joints free (with their URDF damping, friction, limits,
//! Gazebo springs and `<mimic>` couplings), under gravity, on the ground of
//! the monodrive's runs, with no controller.

use crate::error::Error;
use crate::multibody::{put_on_ground, LinkTrack, Settings};
use crate::robot::LoadedRobot;
use rapier3d_f64::math::{Pose, Vector};
use std::fmt;

/// A finished passive run.
pub struct PassiveRun {
    /// The robot's name.
    pub name: String,
    /// The link frames at each sample.
    pub links: LinkTrack,
    /// (t \[s\], kinetic T \[J\], potential V \[J\]) at each sample.
    pub energy: Vec<[f64; 3]>,
    /// How far a floating root was raised so that no collider starts below
    /// the ground \[m\].
    pub lifted: f64,
    /// Gravity it ran under \[m/s²\].
    pub g: f64,
}

/// Runs `robot` passively for `duration` seconds with `settings` under
/// gravity `g` \[m/s²\], sampling
/// every `sample_every` steps; a non-finite pose stops it as diverged.
pub fn simulate_passive(
    mut robot: LoadedRobot,
    duration: f64,
    settings: &Settings,
    g: f64,
    sample_every: usize,
) -> Result<PassiveRun, Error> {
    let lifted = lift_above_ground(&mut robot);
    put_on_ground(&mut robot, settings, g);
    let steps = (duration / settings.dt).round() as usize;
    let mut links = LinkTrack::of(&robot);
    let mut energy = Vec::new();
    for k in 0..=steps {
        let t = k as f64 * settings.dt;
        if k % sample_every.max(1) == 0 || k == steps {
            links.record(t, &robot);
            let (kinetic, potential) = robot.energies(settings.gravity(g));
            energy.push([t, kinetic, potential]);
            let finite = links
                .poses
                .last()
                .into_iter()
                .flatten()
                .flatten()
                .all(|x| x.is_finite());
            if !(finite && kinetic.is_finite()) {
                return Err(Error::Diverged {
                    time: t,
                    message: format!(
                        "robot {:?}: a link pose or the energy is not finite",
                        robot.name
                    ),
                });
            }
        }
        if k < steps {
            robot.world.step();
        }
    }
    Ok(PassiveRun {
        name: robot.name.clone(),
        links,
        energy,
        lifted,
        g,
    })
}

/// Raises a floating root until its lowest collider touches z = 0, when one
/// starts below it; returns the rise \[m\].
fn lift_above_ground(robot: &mut LoadedRobot) -> f64 {
    let root = robot.links[robot.root].body;
    if robot.world.bodies[root].is_fixed() {
        return 0.0;
    }
    let lowest = robot
        .world
        .colliders
        .iter()
        .filter_map(|(_, c)| {
            let body = &robot.world.bodies[c.parent()?];
            let pose = body.position() * c.position_wrt_parent().copied().unwrap_or(Pose::IDENTITY);
            Some(c.shape().compute_aabb(&pose).mins.z)
        })
        .fold(f64::INFINITY, f64::min);
    if lowest >= 0.0 || !lowest.is_finite() {
        return 0.0;
    }
    let mut pose = *robot.world.bodies[root].position();
    pose.translation += Vector::new(0.0, 0.0, -lowest);
    robot.set_root_pose(pose);
    -lowest
}

impl fmt::Display for PassiveRun {
    /// What `monodrive sim` prints of a passive run.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (Some(first), Some(last)) = (self.energy.first(), self.energy.last()) else {
            return Ok(());
        };
        writeln!(
            f,
            "robot {:?}: {} links, run passively (joints free, gravity, ground) for {:.3} s",
            self.name,
            self.links.links.len(),
            last[0]
        )?;
        if self.lifted > 1e-6 {
            writeln!(
                f,
                "root raised {:.4} m so that nothing starts below the ground",
                self.lifted
            )?;
        }
        let at = |k: usize| self.links.poses.get(k).and_then(|p| p.first()).copied();
        if let (Some(a), Some(b)) = (at(0), at(self.links.poses.len().saturating_sub(1))) {
            writeln!(
                f,
                "root link           from ({:.4}, {:.4}, {:.4}) m to ({:.4}, {:.4}, {:.4}) m",
                a[0], a[1], a[2], b[0], b[1], b[2]
            )?;
        }
        let (start, end) = (first[1] + first[2], last[1] + last[2]);
        writeln!(
            f,
            "energy T + V        {start:.6} J at the start, {end:.6} J at the end ({:+.6} J: damping, friction and contacts take energy, the step's error adds or takes a little)",
            end - start
        )
    }
}
