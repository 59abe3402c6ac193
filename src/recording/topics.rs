//! The log's topics and what they carry that the SDK's schemas do not: the
//! robot description, the errors against the multibody, the topic names.

use crate::scenario::RunId;
use crate::state::State;

/// The epoch simulated time counts from: 2026-01-01T00:00:00Z \[ns\].
pub const EPOCH_NS: u64 = 1_767_225_600_000_000_000;

/// The URDF text, as `std_msgs/String`-shaped viewers expect (`data`).
#[derive(Clone, foxglove::Encode)]
pub struct RobotDescription {
    /// The URDF.
    pub data: String,
}

/// A reduced run's errors against the multibody at one sample.
#[derive(Debug, Clone, Copy, PartialEq, foxglove::Encode)]
pub struct Errors {
    /// Simulated time \[s\].
    pub t: f64,
    /// Distance between the shaft centres \[m\].
    pub position: f64,
    /// θ − θ_multibody \[rad\].
    pub heading: f64,
    /// φ − φ_multibody \[rad\].
    pub phi: f64,
    /// γ − γ_multibody \[rad\].
    pub gamma: f64,
    /// r1 − r1_multibody \[m\].
    pub r1: f64,
    /// r2 − r2_multibody \[m\].
    pub r2: f64,
}

impl Errors {
    /// `a`'s errors against `reference`.
    pub fn new(a: &State, reference: &State) -> Self {
        Self {
            t: a.t,
            position: (a.x - reference.x).hypot(a.y - reference.y),
            heading: a.theta - reference.theta,
            phi: a.phi - reference.phi,
            gamma: a.gamma - reference.gamma,
            r1: a.r1 - reference.r1,
            r2: a.r2 - reference.r2,
        }
    }
}

/// The state topic of a run.
pub fn state_topic(run: RunId) -> String {
    match run {
        RunId::Multibody => "/multibody/state".into(),
        RunId::MultibodyOn(v) => format!("/multibody/{}/state", v.as_str()),
        RunId::Tracking(None) => "/multibody/tracking/state".into(),
        RunId::MuJoCo => "/mujoco/state".into(),
        RunId::Rimless => "/rimless/state".into(),
        RunId::Tipping => "/tipping/state".into(),
        other => format!("/reduced/{}/state", other.name()),
    }
}

/// The frame of a run drawn as a ghost: `reduced/<run>`, or `mujoco` for the
/// second engine's.
pub fn ghost_frame(run: RunId) -> String {
    match run {
        RunId::MuJoCo | RunId::Rimless | RunId::Tipping => run.name(),
        other => format!("reduced/{}", other.name()),
    }
}

/// The error topic of a reduced run.
pub fn error_topic(run: RunId) -> String {
    format!("/compare/{}/error", run.name())
}
