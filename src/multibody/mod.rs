//! The multibody model: the robot's URDF loaded into a Rapier world with a
//! ground, driven by the shared controllers, sensed into [`crate::state::State`] records.

mod energy;
mod indicators;
mod links;
mod passive;
mod settings;
mod sim;
mod simulate;
mod start;
mod summary;

pub use crate::control::Inputs;
pub use energy::{EnergyAudit, EnergyGuard};
pub use indicators::{Indicators, Mechanism};
pub use links::LinkTrack;
pub use passive::{simulate_passive, PassiveRun};
pub use settings::{Field, Settings};
pub use sim::MultibodySim;
pub use simulate::{simulate, SimRequest, SimRun};
pub use start::{rest_pose, servo_gains};
pub use summary::{summarise, Summary};
