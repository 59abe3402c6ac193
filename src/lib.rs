//! monodrive: a validation harness for a single-actuator robot whose two
//! spring-loaded scissor wheels change diameter as a pendulum carriage shifts
//! its weight — so one motor both drives and steers it.
//!
//! The robot is described once ([`params`] → URDF via [`robot`]), simulated as
//! a full Rapier multibody with compliant, coupled joints ([`multibody`]), and
//! measured into one [`state::State`] record per sample. Conventions: [`frames`].

pub mod calibrate;
pub mod control;
pub mod error;
pub mod frames;
pub mod input;
pub mod metrics;
pub mod motion;
pub mod mujoco;
pub mod multibody;
pub mod output;
pub mod params;
pub mod planning;
pub mod recording;
pub mod reduced;
pub mod rimless;
pub mod robot;
pub mod run;
pub mod scenario;
pub mod state;
pub mod tipping;
pub mod tracking;
pub mod validate;

pub use error::Error;
