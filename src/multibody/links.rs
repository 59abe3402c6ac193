//! The link frames of a run, sampled for the logs.

use crate::robot::LoadedRobot;

/// The multibody's link frames over a run, for logging.
#[derive(Debug, Clone, Default)]
pub struct LinkTrack {
    /// (URDF link name, parent link index).
    pub links: Vec<(String, Option<usize>)>,
    /// Simulated time of each sample \[s\].
    pub times: Vec<f64>,
    /// Per sample, each link's world pose (x, y, z, qx, qy, qz, qw).
    pub poses: Vec<Vec<[f64; 7]>>,
}

impl LinkTrack {
    /// An empty track of `robot`'s links.
    pub fn of(robot: &LoadedRobot) -> Self {
        Self {
            links: robot
                .links
                .iter()
                .map(|l| (l.name.clone(), l.parent))
                .collect(),
            times: Vec::new(),
            poses: Vec::new(),
        }
    }

    /// Appends the robot's link poses at time `t`.
    pub fn record(&mut self, t: f64, robot: &LoadedRobot) {
        self.times.push(t);
        self.poses.push(robot.link_poses());
    }
}
