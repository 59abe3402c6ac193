//! What a run leaves: its samples, its links' poses, how it ended and what
//! it cost; and its placing at the scenario's start pose.

use crate::motion::Pose;
use crate::multibody::LinkTrack;
use crate::scenario::RunId;
use crate::state::State;
use serde::Serialize;

/// How a run ended.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum Outcome {
    /// It reached its duration.
    Finished,
    /// Its state became non-finite, or it created energy, or (the second
    /// engine) it could not run at all: stopped at `time`.
    Diverged {
        /// Simulated time \[s\].
        time: f64,
        /// What happened.
        message: String,
    },
}

/// One model's samples.
#[derive(Debug, Clone)]
pub struct Trajectory {
    /// Which run.
    pub run: RunId,
    /// Samples at the scenario's log rate.
    pub samples: Vec<State>,
    /// The multibody's link poses at the same samples (empty for reduced models).
    pub links: LinkTrack,
    /// How it ended.
    pub outcome: Outcome,
    /// Wall time \[s\] (reported, never compared).
    pub wall_seconds: f64,
}

/// Moves a sample of a run started at the origin, heading 0, to `start`
/// (the ground is flat and isotropic, so this is the run started there).
pub(super) fn place(s: &mut State, start: Pose) {
    (s.x, s.y) = placed(start, s.x, s.y);
    s.theta += start.theta;
}

/// Moves the root link's world pose as [`place`] moves a sample (the other
/// links' frames are logged relative to their parents).
pub(super) fn place_link(pose: &mut [f64; 7], start: Pose) {
    use nalgebra::{Quaternion, UnitQuaternion};
    (pose[0], pose[1]) = placed(start, pose[0], pose[1]);
    let q = UnitQuaternion::from_euler_angles(0.0, 0.0, start.theta)
        * UnitQuaternion::from_quaternion(Quaternion::new(pose[6], pose[3], pose[4], pose[5]));
    [pose[3], pose[4], pose[5], pose[6]] = [q.i, q.j, q.k, q.w];
}

/// A point (x, y) of a run started at the origin, heading 0, as seen from `start`.
fn placed(start: Pose, x: f64, y: f64) -> (f64, f64) {
    let (sn, cs) = start.theta.sin_cos();
    (start.x + cs * x - sn * y, start.y + sn * x + cs * y)
}
