//! Running the models a scenario names on identical inputs: trajectories for
//! dynamic scenarios, measured equilibria for kinetostatic ones.
//!
//! One room for where a run happens, used by `validate`, `calibrate` and
//! `speed-accuracy` alike: the reduced models' loop itself is
//! [`crate::reduced::run`], the multibody's [`crate::multibody::MultibodySim`]
//! and MuJoCo's [`crate::mujoco`]; this module runs them for a scenario.

mod dynamic;
mod mujoco;
mod multibody;
mod statics;
mod trajectory;

pub use dynamic::run_dynamic;
pub use statics::{run_static_multibody, solve_static, StaticPoint};
pub use trajectory::{Outcome, Trajectory};
