//! `monodrive calibrate`: the reduced model's effective radii r1,2 = c2 ± c1·d
//! fitted to the multibody, so that planning can use the radius the robot
//! actually drives, not the statics' radius.
//!
//! Each run holds the carriage at d and ramps the motor; over whole foot
//! cycles after the carriage settles it measures, from the window's ends only
//! (the walk wobbles within a cycle), the heading per wheel radian
//! κ = Δθ/Δφ and the distance along the arc per wheel radian
//! ρ = chord·(Δθ/2)/sin(Δθ/2)/Δφ. The rolling cone of thesis 3.2
//! (`reduced::steering`) has θ̇ = φ̇·sin β with tan β = 2·c1·d/ls, and
//! v = φ̇·cos²β·c2, so per run sin β = κ and c2 = ρ/cos²β. c1 is the
//! least-squares slope of ls·tan β/2 against d through the origin, c2 the mean. Each start phase
//! (the motor ramp's start, spread over one foot pitch) is fitted on its own,
//! and the spread of the phases' fits is the uncertainty.

pub mod cache;

use crate::control::{AlphaProfile, THESIS_DRIVE};
use crate::error::Error;
use crate::metrics::{whole_cycles, Spread};
use crate::motion::Pose;
use crate::reduced::kinetostatic::{Kinetostatic, Linear};
use crate::reduced::steering::Steering;
use crate::reduced::Variant;
use crate::robot::Robot;
use crate::run::run_dynamic;
use crate::scenario::{CarriageSpec, DynamicSpec, ReducedKind, RunId};
use rayon::prelude::*;
use serde::Serialize;

/// Which multibody runs a calibration makes.
#[derive(Debug, Clone)]
pub struct Plan {
    /// Held carriage positions \[m\] (≠ 0).
    pub d: Vec<f64>,
    /// Motor ramp slopes \[rad/s\]; the first is the one plans drive at.
    pub rates: Vec<f64>,
    /// Start phases per (d, rate).
    pub phases: usize,
    /// Foot pitches each run walks and measures, after the carriage settles
    /// and [`Plan::SKIPPED_PITCHES`] more (the robot starts from rest).
    pub pitches: f64,
}

impl Plan {
    /// Foot pitches walked before a run is measured: from rest, the first foot
    /// cycles turn wider than the walk that follows.
    pub const SKIPPED_PITCHES: f64 = 2.0;

    /// Three d up to the travel; the thesis' motor speed (chapter 5's plans)
    /// and 1 rad/s; three phases; 8 foot pitches measured per run.
    pub fn default_for(travel: f64) -> Self {
        Self {
            d: vec![travel / 3.0, 2.0 * travel / 3.0, travel],
            rates: vec![crate::control::THESIS_ALPHA_RATE, 1.0],
            phases: 3,
            pitches: 8.0,
        }
    }
}

/// One run's measurement.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Point {
    /// Carriage position \[m\].
    pub d: f64,
    /// Motor ramp slope \[rad/s\].
    pub rate: f64,
    /// Start phase index.
    pub phase: usize,
    /// Heading per wheel radian over whole foot cycles.
    pub kappa: f64,
    /// Distance along the arc per wheel radian \[m\].
    pub rho: f64,
}

/// A value and its standard error over the start phases.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Estimate {
    /// Mean over the phases.
    pub value: f64,
    /// Standard deviation of the phases' values over √phases.
    pub standard_error: f64,
}

/// The radii fitted at one motor speed.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Fit {
    /// The motor ramp's slope \[rad/s\].
    pub rate: f64,
    /// c1: radius change per metre of carriage travel.
    pub c1: Estimate,
    /// c2: both radii at d = 0 \[m\].
    pub c2: Estimate,
    /// The cone's turning radius at the full travel with the fitted radii \[m\].
    pub r_min: Estimate,
}

/// The fitted parameters per motor speed, beside derived's.
#[derive(Debug, Clone, Serialize)]
pub struct Calibration {
    /// One fit per motor speed of the plan, in its order (the first: the
    /// speed plans drive at).
    pub fits: Vec<Fit>,
    /// derived's (c1, c2, R_min) from the kinetostatics.
    pub derived: (f64, f64, f64),
    /// Every run.
    pub points: Vec<Point>,
}

/// Runs `plan` on the multibody of `robot` (in parallel) and fits the radii.
pub fn calibrate(robot: &Robot, plan: &Plan) -> Result<Calibration, Error> {
    let runs: Vec<(f64, f64, usize)> = plan
        .d
        .iter()
        .flat_map(|&d| {
            plan.rates
                .iter()
                .flat_map(move |&r| (0..plan.phases).map(move |k| (d, r, k)))
        })
        .collect();
    let points = runs
        .par_iter()
        .map(|&(d, rate, phase)| measure(robot, plan, d, rate, phase))
        .collect::<Result<Vec<_>, _>>()?;
    let d = &robot.description;
    let r_min = |l: &Linear| cone(*l, d.ls).turning_radius(d.carriage_travel);
    let mut fits = Vec::new();
    for &rate in &plan.rates {
        let per_phase: Vec<Linear> = (0..plan.phases)
            .map(|k| fit(&points, rate, k, d.ls))
            .collect::<Result<_, _>>()?;
        fits.push(Fit {
            rate,
            c1: estimate(per_phase.iter().map(|l| l.c1)),
            c2: estimate(per_phase.iter().map(|l| l.c2)),
            r_min: estimate(per_phase.iter().map(r_min)),
        });
    }
    let derived = Kinetostatic::from_description(d, robot.g).linear(Variant::Derived)?;
    Ok(Calibration {
        fits,
        derived: (derived.c1, derived.c2, r_min(&derived)),
        points,
    })
}

/// The rolling cone of radii `linear` (derived's formulas).
fn cone(linear: Linear, ls: f64) -> Steering {
    Steering {
        variant: Variant::Derived,
        linear,
        ls,
    }
}

/// One run: the carriage held at d from t = 0, the motor ramp starting at
/// `phase`/`phases` of a foot pitch's time; κ and R over whole foot cycles.
fn measure(robot: &Robot, plan: &Plan, d: f64, rate: f64, phase: usize) -> Result<Point, Error> {
    let desc = &robot.description;
    let settle = d.abs() / desc.d_dot;
    let pitch_time = crate::control::foot_pitch_time(desc.feet, rate);
    let start = phase as f64 / plan.phases as f64 * pitch_time;
    let from = settle + start + Plan::SKIPPED_PITCHES * pitch_time;
    let spec = DynamicSpec {
        alpha: AlphaProfile::Ramp { rate, start },
        law: THESIS_DRIVE.law,
        carriage: CarriageSpec::Hold { d },
        start: Pose::default(),
        duration: from + plan.pitches * pitch_time,
        multibody_duration: None,
        dt: crate::multibody::Settings::default().dt,
        substeps: crate::multibody::Settings::default().solver_iterations,
        pgs_iterations: None,
        log_rate: 100.0,
        reduced: ReducedKind::Full,
        push: None,
        slope: 0.0,
        start_rate: 0.0,
        phases: 1,
    };
    let run = run_dynamic(robot, &spec, RunId::Multibody, &|_| {})?;
    if let crate::run::Outcome::Diverged { time, message } = run.outcome {
        return Err(Error::Diverged { time, message });
    }
    let s = &run.samples;
    let (a, b, _) = whole_cycles(s, from, desc.feet);
    let (turn, roll) = (s[b].theta - s[a].theta, (s[b].phi - s[a].phi).abs());
    if turn.abs() < 1e-3 || roll < 1e-3 {
        return Err(Error::Argument {
            flag: "calibrate",
            value: format!("d = {d} m at {rate} rad/s"),
            message: format!(
                "turned {turn:.2e} rad over {roll:.2e} rad of wheel in {:.1} s: expected a turn to measure",
                s[b].t - s[a].t
            ),
        });
    }
    let chord = (s[b].x - s[a].x).hypot(s[b].y - s[a].y);
    let rho = chord * (turn / 2.0) / (turn / 2.0).sin() / roll;
    Ok(Point {
        d,
        rate,
        phase,
        kappa: turn.abs() / roll,
        rho,
    })
}

/// The radii fitted to the points of motor speed `rate` and phase `k`: c1
/// from tan β = 2·c1·d/ls through the origin, c2 = ρ/cos²β averaged.
fn fit(points: &[Point], rate: f64, k: usize, ls: f64) -> Result<Linear, Error> {
    let (mut dy, mut dd, mut c2, mut n) = (0.0, 0.0, 0.0, 0.0);
    for p in points.iter().filter(|p| p.phase == k && p.rate == rate) {
        let beta = p.kappa.clamp(0.0, 1.0).asin();
        let d = p.d.abs();
        dy += d * ls * beta.tan() / 2.0;
        dd += d * d;
        c2 += p.rho / beta.cos().powi(2);
        n += 1.0;
    }
    if n == 0.0 || dd == 0.0 {
        return Err(Error::Argument {
            flag: "calibrate",
            value: String::new(),
            message: "expected runs at carriage positions d ≠ 0".into(),
        });
    }
    Ok(Linear {
        c1: dy / dd,
        c2: c2 / n,
    })
}

/// The mean and standard error over the phases ([`Spread`]).
fn estimate(values: impl Iterator<Item = f64>) -> Estimate {
    let spread = Spread::of(&values.collect::<Vec<_>>());
    Estimate {
        value: spread.mean,
        standard_error: spread.standard_error,
    }
}

impl Calibration {
    /// The calibration as TOML, under the parameters' own names (`c1`, `c2`):
    /// `[calibrated]` at the speed plans drive at, `[derived]` for comparison,
    /// and one `[[by_rate]]` per motor speed.
    pub fn to_toml(&self) -> String {
        let (c1, c2, r) = self.derived;
        let f = &self.fits[0];
        let mut out = format!(
            "# monodrive calibrate: the reduced model's radii r1,2 = c2 ± c1·d fitted to {} multibody runs\n\
             # (± the standard error over the start phases); [calibrated] is at the first motor speed.\n\
             [calibrated]\n\
             rate = {}  # [rad/s], the motor ramp\n\
             c1 = {}  # ± {:.2e}\n\
             c2 = {}  # [m] ± {:.2e}\n\
             r_min = {}  # [m] ± {:.2e}, the cone's turning radius at the full travel\n\
             \n\
             [derived]  # from the kinetostatics, for comparison\n\
             c1 = {c1}\n\
             c2 = {c2}\n\
             r_min = {r}\n",
            self.points.len(),
            f.rate,
            f.c1.value,
            f.c1.standard_error,
            f.c2.value,
            f.c2.standard_error,
            f.r_min.value,
            f.r_min.standard_error,
        );
        for f in &self.fits {
            out += &format!(
                "\n[[by_rate]]\nrate = {}\nc1 = {}\nc2 = {}\nr_min = {}\nr_min_standard_error = {}\n",
                f.rate, f.c1.value, f.c2.value, f.r_min.value, f.r_min.standard_error
            );
        }
        out
    }
}

/// The radii of `robot` fitted at motor speed `rate` (the default plan, at that
/// one speed), each (URDF, rate) calibrated once per process: the jobs of a
/// run share the robots they drive.
pub fn cached(robot: &Robot, rate: f64) -> Result<Linear, Error> {
    use std::collections::HashMap;
    use std::sync::{Mutex, OnceLock};
    type Key = (String, u64);
    static CACHE: OnceLock<Mutex<HashMap<Key, Linear>>> = OnceLock::new();
    let cache = CACHE.get_or_init(Default::default);
    let key = (robot.urdf.clone(), rate.to_bits());
    if let Some(l) = cache.lock().expect("no panic holds the cache").get(&key) {
        return Ok(*l);
    }
    let plan = Plan {
        rates: vec![rate],
        ..Plan::default_for(robot.description.carriage_travel)
    };
    let fit = calibrate(robot, &plan)?.fits[0];
    let linear = Linear {
        c1: fit.c1.value,
        c2: fit.c2.value,
    };
    cache
        .lock()
        .expect("no panic holds the cache")
        .insert(key, linear);
    Ok(linear)
}

/// The `[calibrated]` radii of a file `calibrate --out` wrote.
pub fn read(path: &std::path::Path) -> Result<Linear, Error> {
    let file = path.display().to_string();
    let bad = |message: String| Error::Toml {
        file: file.clone(),
        message,
    };
    let text = crate::input::read_text_capped(path, crate::input::MAX_TEXT_BYTES)
        .map_err(|e| Error::io(path, e))?;
    let table: toml::Table = toml::from_str(&text).map_err(|e| bad(e.to_string()))?;
    let value = |key: &str| {
        table
            .get(&RunId::CALIBRATED.name())
            .and_then(|t| t.get(key))
            .and_then(toml::Value::as_float)
            .filter(|x| x.is_finite() && *x > 0.0)
            .ok_or_else(|| {
                bad(format!(
                    "field `calibrated.{key}`: expected a finite number > 0, as `monodrive calibrate --out` writes"
                ))
            })
    };
    Ok(Linear {
        c1: value("c1")?,
        c2: value("c2")?,
    })
}
