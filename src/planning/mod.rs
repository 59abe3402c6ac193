//! Motion planning of thesis ch. 5: Dubins shortest paths for the robot's
//! minimum turning radius ([`dubins`]) and the open-loop commands that drive
//! them — turn by A, go straight by L — executed through the carriage d(t).
//!
//! The mapping (thesis 5.1–5.2.1): a turn by A sets the carriage target to
//! sign(A)·d_max (d > 0 loads wheel 2, which shrinks, and the robot turns
//! left, θ increasing) and ends when θ has changed by A; a straight by L sets
//! it to 0 and ends when the shaft centre has travelled L. "Perfect" d(t)
//! jumps to each target (d_dot = ∞, Fig. 5.2a); "real" d(t) moves at the
//! carriage's d_dot (5.2.1), so the robot keeps turning while the carriage
//! returns, and a turn's ramp counts towards its angle.

pub mod dubins;

use serde::{Deserialize, Serialize};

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

/// How the carriage moves between set points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Transitions {
    /// Steps: d jumps (Fig. 5.2a, solid).
    Perfect,
    /// Linear at d_dot (Fig. 5.2a, dashed; 5.2.1).
    Real,
}

impl Transitions {
    /// The carriage speed limit this means, for a carriage of speed `d_dot`.
    pub fn d_dot(self, d_dot: f64) -> f64 {
        match self {
            Transitions::Perfect => f64::INFINITY,
            Transitions::Real => d_dot,
        }
    }
}
