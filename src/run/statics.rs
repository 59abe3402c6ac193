//! A kinetostatic scenario's runs: the multibody walked through its (d, γ)
//! points and held at each, and the statics' solutions at the same points.

use super::multibody::{run_multibody, MultibodyRun};
use super::trajectory::Trajectory;
use super::Progress;
use crate::control::{AlphaProfile, CarriagePlan, Inputs};
use crate::error::Error;
use crate::reduced::kinetostatic::{self, Model as StaticModel};
use crate::robot::Robot;
use crate::scenario::{RunId, StaticSpec};
use crate::state::State;
use serde::Serialize;
use std::collections::BTreeMap;
use std::time::Instant;

/// A static equilibrium as measured or solved.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct StaticPoint {
    /// Carriage position \[m\] (measured, for the multibody).
    pub d: f64,
    /// Pendulum angle \[rad\] (measured, for the multibody).
    pub gamma: f64,
    /// Wheel 1's radius \[m\].
    pub r1: f64,
    /// Wheel 2's radius \[m\].
    pub r2: f64,
    /// Shaft-centre height \[m\].
    pub height: f64,
    /// Shaft tilt \[rad\].
    pub beta: f64,
    /// Ground reaction on wheel 1 \[N\].
    pub load1: f64,
    /// Ground reaction on wheel 2 \[N\].
    pub load2: f64,
}

impl StaticPoint {
    fn of(d: f64, gamma: f64, s: &kinetostatic::Solution) -> Self {
        let e = &s.equilibrium;
        Self {
            d,
            gamma,
            r1: e.r1,
            r2: e.r2,
            height: s.height,
            beta: e.beta,
            load1: e.load1,
            load2: e.load2,
        }
    }

    /// The value of a quantity.
    pub fn get(&self, q: crate::scenario::Quantity) -> f64 {
        use crate::scenario::Quantity::*;
        match q {
            R1 => self.r1,
            R2 => self.r2,
            Height => self.height,
            Load1 => self.load1,
            Load2 => self.load2,
        }
    }
}

/// Rate at which the motor moves the pendulum between held angles \[rad/s\].
pub(super) const GAMMA_RATE: f64 = 0.5;

/// Every kinetostatic model's equilibria at the given (d, γ), solved once
/// per point ([`kinetostatic::solutions`] gives all four).
pub fn solve_static(
    robot: &Robot,
    at: &[(f64, f64)],
) -> Result<BTreeMap<StaticModel, Vec<StaticPoint>>, Error> {
    let mut out: BTreeMap<StaticModel, Vec<StaticPoint>> = BTreeMap::new();
    let travel = robot.description.carriage_travel;
    for &(d, gamma) in at {
        let d = d.clamp(-travel, travel);
        for s in kinetostatic::solutions(&robot.description, robot.g, d, gamma)? {
            out.entry(s.model)
                .or_default()
                .push(StaticPoint::of(d, gamma, &s));
        }
    }
    Ok(out)
}

/// The multibody's equilibria at each (d, γ) of `spec`, in order: the
/// carriage heads for d at d_dot and the motor for α = γ at [`GAMMA_RATE`],
/// then both hold for `spec.hold`; the last quarter of each hold is averaged.
/// Also returns the whole trajectory.
pub fn run_static_multibody(
    robot: &Robot,
    spec: &StaticSpec,
    progress: &dyn Progress,
) -> Result<(Vec<StaticPoint>, Trajectory), Error> {
    let clock = Instant::now();
    let d_dot = robot.description.d_dot;
    let (mut t, mut d, mut gamma) = (0.0, 0.0, 0.0);
    let mut targets = Vec::new();
    let mut alpha = vec![(0.0, 0.0)];
    let mut windows = Vec::new();
    for &dn in &spec.d {
        for &gn in &spec.gamma {
            let swing = (gn - gamma).abs() / GAMMA_RATE;
            let slide = (dn - d).abs() / d_dot;
            targets.push((t, dn));
            alpha.push((t, gamma));
            alpha.push((t + swing.max(1e-3), gn));
            let end = t + swing.max(slide) + spec.hold;
            windows.push((end - spec.hold / 4.0, end));
            (t, d, gamma) = (end, dn, gn);
        }
    }
    let inputs = Inputs {
        alpha: AlphaProfile::Piecewise { points: alpha },
        law: crate::control::THESIS_DRIVE.law,
        carriage: CarriagePlan { targets, d_dot },
    };
    let settings = spec.settings();
    let run = MultibodyRun {
        inputs,
        duration: t,
        every: 0.01,
        tracker: None,
        push: None,
    };
    let (samples, links, outcome) = run_multibody(robot, settings, run, progress)?;
    let mut points = Vec::new();
    for &(a, b) in &windows {
        let window: Vec<&State> = samples
            .iter()
            .filter(|s| s.t >= a - 1e-9 && s.t <= b + 1e-9)
            .collect();
        if window.is_empty() {
            break;
        }
        let mean =
            |f: fn(&State) -> f64| window.iter().map(|s| f(s)).sum::<f64>() / window.len() as f64;
        points.push(StaticPoint {
            d: mean(|s| s.d),
            gamma: mean(|s| s.gamma),
            r1: mean(|s| s.r1),
            r2: mean(|s| s.r2),
            height: mean(|s| s.height),
            beta: mean(|s| s.beta),
            load1: mean(|s| s.load1),
            load2: mean(|s| s.load2),
        });
    }
    Ok((
        points,
        Trajectory {
            run: RunId::Multibody,
            samples,
            links,
            outcome,
            wall_seconds: clock.elapsed().as_secs_f64(),
        },
    ))
}
