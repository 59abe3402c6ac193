//! The carriage's d(t) from a command list: jumps (perfect steps) or ramps
//! at the carriage's speed, as the planar model turns and runs (thesis 5.2).

use crate::control::{AlphaProfile, MotorLaw};
use crate::motion::{Command, Pose};
use serde::{Deserialize, Serialize};

/// How the carriage moves between set points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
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

/// The d(t) that drives a command list, found by running the planar model
/// of `variant` (5.2.2) on a motor drive (the thesis': [`crate::control::THESIS_DRIVE`]).
#[derive(Debug, Clone, Serialize)]
pub struct Profile {
    /// (t, d) set points and the speed d moves between them at.
    pub targets: Vec<(f64, f64)>,
    /// d_dot \[m/s\] (∞ for perfect steps).
    pub d_dot: f64,
    /// When the last command ended.
    pub finished_at: Option<f64>,
    /// The pose there (or at the time limit).
    pub end: Pose,
}

/// Runs `commands` from `start` as [`Profile`] says, under the motor drive
/// `(α_d, law)`, for at most `limit` simulated seconds.
#[allow(clippy::too_many_arguments)]
pub fn carriage_profile(
    description: &crate::robot::Description,
    g: f64,
    start: Pose,
    commands: &[Command],
    transitions: Transitions,
    variant: crate::reduced::Variant,
    drive: (&AlphaProfile, MotorLaw),
    limit: f64,
) -> Result<Profile, crate::Error> {
    use crate::control::{CarriagePlan, Inputs};
    use crate::reduced::run::{run, Drive, DEFAULT_STEPPING};
    let model = crate::reduced::planar::Planar::new(description, g, variant)?;
    let inputs = Inputs {
        alpha: drive.0.clone(),
        law: drive.1,
        carriage: CarriagePlan::hold(0.0, transitions.d_dot(description.d_dot)),
    };
    let out = run(
        &model,
        &Drive {
            inputs: &inputs,
            commands,
            d_max: description.carriage_travel,
            start,
            duration: limit,
            sample_every: limit,
            stepping: DEFAULT_STEPPING,
            tracker: None,
        },
    )?;
    let last = out.samples.last().expect("a run has its first sample");
    Ok(Profile {
        targets: out.carriage.targets,
        d_dot: out.carriage.d_dot,
        finished_at: out.commands_done_at,
        end: Pose {
            x: last.x,
            y: last.y,
            theta: last.theta,
        },
    })
}
