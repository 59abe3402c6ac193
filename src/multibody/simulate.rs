//! One `monodrive sim` run: the carriage ramps to d at d_dot, settles, then
//! the motor follows α_d = rate·(t − t_drive) (the thesis: α_d = 0.1 t).

use super::{summarise, Inputs, MultibodySim, Settings, Summary};
use crate::control::{AlphaProfile, CarriagePlan, MotorLaw};
use crate::error::Error;
use crate::state::State;

/// Settling time after the carriage reaches d, before the drive starts \[s\].
pub const SETTLE: f64 = 0.5;

/// What to run.
#[derive(Debug, Clone)]
pub struct SimRequest {
    /// Simulated time after the drive starts \[s\].
    pub duration: f64,
    /// Carriage position held during the drive \[m\].
    pub d: f64,
    /// α_d slope \[rad/s\].
    pub alpha_rate: f64,
    /// Motor torque law.
    pub law: MotorLaw,
    /// Solver settings.
    pub settings: Settings,
    /// Keep one sample every this many steps.
    pub sample_every: usize,
}

impl Default for SimRequest {
    fn default() -> Self {
        Self {
            duration: 20.0,
            d: 0.0,
            alpha_rate: 0.1,
            law: MotorLaw::Thesis { w: 10.0 },
            settings: Settings::default(),
            sample_every: 10,
        }
    }
}

/// A finished run.
pub struct SimRun {
    /// The samples.
    pub samples: Vec<State>,
    /// Its summary.
    pub summary: Summary,
    /// When the drive started \[s\].
    pub drive_start: f64,
}

/// Runs the robot of `urdf` (`file` names it in errors).
pub fn simulate(urdf: &str, file: &str, request: &SimRequest) -> Result<SimRun, Error> {
    let probe = MultibodySim::new(
        urdf,
        file,
        request.settings.clone(),
        inputs(request, 0.0, 1.0),
    )?;
    let description = probe.description.clone();
    drop(probe);
    if !(request.d.is_finite() && request.d.abs() <= description.carriage_travel) {
        return Err(Error::Param {
            name: "d",
            value: request.d,
            expected: format!(
                "|d| ≤ the carriage travel {} m (from the URDF's carriage_slide limits)",
                description.carriage_travel
            ),
        });
    }
    for (name, value) in [
        ("duration", request.duration),
        ("alpha_rate", request.alpha_rate),
    ] {
        if !value.is_finite() || (name == "duration" && value <= 0.0) {
            return Err(Error::Param {
                name,
                value,
                expected: "a finite number (duration > 0)".into(),
            });
        }
    }
    let plan = CarriagePlan::hold(request.d, description.d_dot);
    let drive_start = plan.settled_at() + SETTLE;
    let mut sim = MultibodySim::new(
        urdf,
        file,
        request.settings.clone(),
        inputs(request, drive_start, description.d_dot),
    )?;
    let mut samples = Vec::new();
    sim.run(drive_start + request.duration, request.sample_every, |s| {
        samples.push(*s)
    })?;
    let summary = summarise(&samples, drive_start, &description, request.settings.g);
    Ok(SimRun {
        samples,
        summary,
        drive_start,
    })
}

fn inputs(request: &SimRequest, start: f64, d_dot: f64) -> Inputs {
    Inputs {
        alpha: AlphaProfile::Ramp {
            rate: request.alpha_rate,
            start,
        },
        law: request.law,
        carriage: CarriagePlan::hold(request.d, d_dot),
    }
}
