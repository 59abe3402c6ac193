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

mod commands;
pub mod dubins;

pub use commands::{carriage_profile, Profile, Transitions};
