//! Where runs happen, one room used by `validate`, `calibrate`,
//! `speed-accuracy` and `sim` alike: the models a scenario names run on
//! identical inputs (trajectories for dynamic scenarios, measured equilibria
//! for kinetostatic ones), and `sim`'s runs of the multibody alone
//! ([`simulate`]) and of any URDF passively ([`simulate_passive`]). The
//! engines' own loops stay with their models: [`crate::reduced::run`],
//! [`crate::multibody::MultibodySim`] and [`crate::mujoco`].

mod dynamic;
mod mujoco;
mod multibody;
mod passive;
mod progress;
mod sim;
mod statics;
mod trajectory;

pub use dynamic::run_dynamic;
pub use passive::{simulate_passive, PassiveRun};
pub use progress::Progress;
pub use sim::{simulate, simulate_observed, SimRequest, SimRun};
pub use statics::{run_static_multibody, solve_static, StaticPoint};
pub use trajectory::{Outcome, Trajectory};
