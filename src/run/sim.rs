//! One `monodrive sim` run: the carriage ramps to d at d_dot, settles, then
//! the motor follows α_d = rate·(t − t_drive) (the thesis: α_d = 0.1 t).

use crate::control::{AlphaProfile, CarriagePlan, MotorLaw};
use crate::error::Error;
use crate::multibody::{summarise, Field, Inputs, LinkTrack, MultibodySim, Settings, Summary};
use crate::robot::{Description, Robot};
use crate::state::State;

/// Settling time after the carriage reaches d, before the drive starts \[s\].
const SETTLE: f64 = 0.5;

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
    /// Lift the step cap 100-fold and the URDF's size caps (`--allow-large`).
    pub allow_large: bool,
}

impl Default for SimRequest {
    fn default() -> Self {
        Self {
            duration: 20.0,
            d: 0.0,
            alpha_rate: crate::control::THESIS_ALPHA_RATE,
            law: crate::control::THESIS_DRIVE.law,
            settings: Settings::default(),
            sample_every: 10,
            allow_large: false,
        }
    }
}

impl SimRequest {
    /// Checks the request against the robot it will run on.
    pub fn validate(&self, robot: &Description) -> Result<(), Error> {
        robot.check_carriage_position(self.d)?;
        self.validate_run()
    }

    /// Checks what any run needs: a duration, a time step, a step count
    /// within the cap, solver iterations, and the drive's numbers.
    pub fn validate_run(&self) -> Result<(), Error> {
        let bad = |name: &'static str, value: f64, expected: String| {
            Err(Error::Param {
                name,
                value,
                expected,
            })
        };
        if !(self.duration.is_finite() && self.duration > 0.0) {
            return bad("duration", self.duration, "a finite number > 0 [s]".into());
        }
        if !self.alpha_rate.is_finite() {
            return bad(
                "alpha_rate",
                self.alpha_rate,
                "a finite number [rad/s]".into(),
            );
        }
        if let Some(w) = self.law.w().filter(|w| !(w.is_finite() && *w > 0.0)) {
            return bad("w", w, "a finite number > 0 [rad/s]".into());
        }
        let s = &self.settings;
        let max_steps = Settings::max_steps(self.allow_large);
        match s.check(self.duration, max_steps) {
            Ok(()) => Ok(()),
            Err((Field::Dt, expected)) => bad("dt", s.dt, expected),
            Err((Field::Slope, expected)) => bad("slope", s.slope, expected),
            Err((Field::StartRate, expected)) => bad("start_rate", s.start_rate, expected),
            Err((Field::Substeps, expected)) => {
                bad("substeps", s.solver_iterations as f64, expected)
            }
            Err((Field::PgsIterations, expected)) => {
                bad("pgs", s.pgs_iterations() as f64, expected)
            }
            Err((Field::Duration, expected)) => bad(
                "duration",
                self.duration,
                format!("{expected} (a run that long takes hours; --allow-large lifts the cap)"),
            ),
        }
    }
}

/// A finished run.
pub struct SimRun {
    /// The samples.
    pub samples: Vec<State>,
    /// The link frames at each sample.
    pub links: LinkTrack,
    /// Its summary.
    pub summary: Summary,
    /// When the drive started \[s\].
    pub drive_start: f64,
}

impl SimRun {
    /// The run of `robot` as `sim --samples FILE` writes it, the input of
    /// `benches/mujoco/side_by_side.py`: the request's drive (`d` \[m\],
    /// `alpha_rate` \[rad/s\], `law`, `drive_start`, `dt` \[s\], `g` \[m/s²\],
    /// `carriage_w` \[rad/s\], the servos' gains [`crate::multibody::servo_gains`], the mechanism's
    /// `names` [`crate::robot::names::as_json`]) and
    /// every sample ([`State`], SI units).
    pub fn samples_json(&self, robot: &Robot, request: &SimRequest) -> serde_json::Value {
        let settings = &request.settings;
        serde_json::json!({
            "servos": crate::multibody::servo_gains(&robot.description, request.law, settings, robot.g),
            "d": request.d,
            "alpha_rate": request.alpha_rate,
            "law": request.law,
            "drive_start": self.drive_start,
            "dt": settings.dt,
            "g": robot.g,
            "carriage_w": settings.carriage_w,
            "names": crate::robot::names::as_json(robot.description.feet),
            "samples": self.samples,
        })
    }
}

impl std::fmt::Display for SimRun {
    /// The summary as `monodrive sim` prints it; without a whole foot cycle
    /// after the drive starts it says so instead of giving rates and ratios
    /// that a part of a step would set.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let s = &self.summary;
        writeln!(
            f,
            "drive from t = {:.3} s to {:.3} s",
            self.drive_start, s.duration
        )?;
        if s.foot_cycles == 0 {
            writeln!(f, "too short to average whole foot cycles: the wheels turned less than one foot pitch (2π/N) in the drive; run longer (--duration)")?;
        } else {
            writeln!(
                f,
                "averages over {} whole foot cycles, from {:.3} s to {:.3} s",
                s.foot_cycles, s.window_start, s.window_end
            )?;
        }
        writeln!(f, "distance            {:.4} m", s.distance)?;
        if s.foot_cycles > 0 {
            writeln!(
                f,
                "net speed           {:.5} m/s  ({:.4} × c2·phi_dot)",
                s.net_speed, s.speed_ratio
            )?;
            writeln!(
                f,
                "heading change      {:.3}°  ({:.3}°/m)",
                s.heading_change_deg, s.heading_per_metre_deg
            )?;
        } else {
            writeln!(f, "heading change      {:.3}°", s.heading_change_deg)?;
        }
        writeln!(
            f,
            "r1, r2              {:.5} m, {:.5} m   (spring lengths {:.5}, {:.5} m)",
            s.r1, s.r2, s.q1, s.q2
        )?;
        writeln!(f, "loads R1, R2        {:.3} N, {:.3} N", s.load1, s.load2)?;
        match (s.turning_radius, s.cone_radius) {
            (Some(t), Some(c)) => writeln!(
                f,
                "turning radius      {t:.4} m  (cone formula from measured radii: {c:.4} m)"
            )?,
            _ if s.foot_cycles == 0 => {}
            _ => writeln!(f, "turning radius      straight")?,
        }
        writeln!(f, "max coupling error  {:.3e} m", s.max_coupling_error)?;
        writeln!(f, "max contact slip    {:.3e} m/s", s.max_slip)
    }
}

/// Runs `robot` as `request` asks (its `allow_large` lifts the step cap; the
/// URDF's own caps are the robot's load options).
pub fn simulate(robot: &Robot, request: &SimRequest) -> Result<SimRun, Error> {
    simulate_observed(robot, request, |_, _| {})
}

/// As [`simulate`], calling `observe` with each sample and the link track
/// that ends with it, as the run goes (`sim --live` streams them).
pub fn simulate_observed(
    robot: &Robot,
    request: &SimRequest,
    mut observe: impl FnMut(&State, &LinkTrack),
) -> Result<SimRun, Error> {
    let description = &robot.description;
    request.validate(description)?;
    let carriage = CarriagePlan::hold(request.d, description.d_dot);
    let drive_start = carriage.settled_at() + SETTLE;
    let inputs = Inputs {
        alpha: AlphaProfile::Ramp {
            rate: request.alpha_rate,
            start: drive_start,
        },
        law: request.law,
        carriage,
    };
    let settings = request.settings.clone();
    let mut sim = MultibodySim::from_loaded(
        robot.load()?,
        description.clone(),
        settings,
        robot.g,
        inputs,
    )?;
    let mut samples = Vec::new();
    let mut links = LinkTrack::of(sim.robot());
    sim.run(
        drive_start + request.duration,
        request.sample_every,
        |sim, s| {
            samples.push(*s);
            links.record(s.t, sim.robot());
            observe(s, &links);
        },
    )?;
    let summary = summarise(&samples, drive_start, description, robot.g);
    Ok(SimRun {
        samples,
        links,
        summary,
        drive_start,
    })
}
