//! Planar motion as both the reduced models and the planner speak it: the
//! pose (x, y, θ) and the open-loop commands (turn by A, straight by L;
//! thesis 5.1). A module of its own, so that `planning` (which runs the
//! reduced planar model) and `reduced` (which executes commands) do not
//! import each other.

use serde::{Deserialize, Serialize};

/// A planar pose.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pose {
    /// x \[m\].
    pub x: f64,
    /// y \[m\].
    pub y: f64,
    /// Heading θ \[rad\].
    pub theta: f64,
}

/// One open-loop command.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Command {
    /// Turn until θ has changed by `angle` (positive: left) \[rad\].
    Turn {
        /// A \[rad\].
        angle: f64,
    },
    /// Go straight for `length` \[m\] of path.
    Straight {
        /// L \[m\].
        length: f64,
    },
}

impl Command {
    /// The carriage position this command drives with.
    pub fn carriage_target(&self, d_max: f64) -> f64 {
        match *self {
            Command::Turn { angle } => d_max * angle.signum(),
            Command::Straight { .. } => 0.0,
        }
    }
}
