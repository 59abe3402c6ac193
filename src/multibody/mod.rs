//! The multibody model: the robot's URDF loaded into a Rapier world with a
//! ground, driven by the shared controllers, sensed into [`crate::state::State`] records.

mod energy;
mod indicators;
mod links;
mod settings;
mod sim;
mod start;
mod summary;

pub use crate::control::Inputs;
pub use energy::{EnergyAudit, EnergyGuard};
pub use indicators::{Indicators, Mechanism};
pub use links::LinkTrack;
pub use settings::{Field, Settings};
pub use sim::MultibodySim;
pub use start::{put_on_ground, rest_pose, servo_gains};
pub use summary::{summarise, Summary};
