//! The multibody's solver and world settings: one type, one constructor
//! from a run's steps, one check.

use rapier3d_f64::math::Vector;

/// Solver and world settings of the multibody model. The defaults are chosen
/// by `monodrive speed-accuracy` (README, "Speed and accuracy").
#[derive(Debug, Clone)]
pub struct Settings {
    /// Time step \[s\].
    pub dt: f64,
    /// Slope s of the ground about the y axis \[rad\], as gravity tilted in
    /// the ground's frame, g·(sin s, 0, −cos s): positive s runs downhill
    /// ahead (+x). 0 is level ground.
    pub slope: f64,
    /// The wheels' rate at t = 0 \[rad/s\]: the robot starts rolling ahead
    /// about the ground point under its shaft, every joint at rest relative
    /// to the shaft. 0 starts it at rest; a rimless wheel on a gentle slope
    /// needs the push to walk.
    pub start_rate: f64,
    /// Rapier solver iterations per step (substeps of its TGS-soft solver).
    /// Each substep rebuilds and factors the multibody's mass matrix (in tree
    /// order, `vendor/PATCHES.md`), most of the cost, so the step rate scales
    /// as about 1/substeps.
    pub solver_iterations: usize,
    /// PGS iterations inside each substep; `None`: [`Settings::DEFAULT_PGS_ITERATIONS`].
    pub internal_pgs_iterations: Option<usize>,
    /// Natural frequency of contacts with the ground \[Hz\]. Rapier's default (60 Hz)
    /// scales with the light foot's mass and lets feet sink; 1000 Hz chatters at dt = 1 ms;
    /// 300 Hz holds the robot still with loads exact to 1e-5 (measured).
    pub contact_frequency: f64,
    /// Natural frequency of joint limits \[Hz\] (damping ratio 1). Rapier's default
    /// (10⁶ Hz, rigid) blows up at the carriage's end stop once a substep is
    /// 125 µs or shorter; 1000 Hz holds the stop without that (measured).
    pub limit_frequency: f64,
    /// Penetration the contact solver leaves uncorrected \[m\].
    pub allowed_penetration: f64,
    /// Natural frequency of the carriage servo \[rad/s\].
    pub carriage_w: f64,
}

impl Default for Settings {
    /// For trajectories: 1 ms × 2 substeps × 4 PGS, at 1.6× the step rate of 4
    /// substeps. Against a 0.25 ms × 2 reference on α_d = 1·t, d = 0.3 it walks
    /// 14.6 mm RMS off, within 1.3× of the noise floor (11.2 mm, how far the walk
    /// on discrete feet amplifies any perturbation), as 4 substeps do (14.5 mm).
    /// 1 substep is as close there (10.9 mm, 1.46× the step rate) but not on the
    /// other jobs measured: 23 against 9 mm at α_d = 3·t (floor 0.08 mm), 16
    /// against 14 mm at 0.3·t, d = 0.15 (`monodrive speed-accuracy`; no setting
    /// creates energy once the servo work is Rapier's own).
    fn default() -> Self {
        Self {
            dt: 1e-3,
            slope: 0.0,
            start_rate: 0.0,
            solver_iterations: 2,
            internal_pgs_iterations: None,
            contact_frequency: 300.0,
            limit_frequency: 1000.0,
            allowed_penetration: 1e-5,
            carriage_w: 60.0,
        }
    }
}

impl Settings {
    /// The defaults with a run's time step, substeps and PGS iterations, as a
    /// scenario's `[dynamic]` or `sim`'s flags give them.
    pub fn with_steps(dt: f64, substeps: usize, pgs_iterations: Option<usize>) -> Self {
        Self {
            dt,
            solver_iterations: substeps,
            internal_pgs_iterations: pgs_iterations,
            ..Self::default()
        }
    }

    /// The one check of a run's settings: the slope within ±π/2, the start
    /// rate within [`Self::MAX_START_RATE`], dt within [`Self::DT_RANGE`], substeps
    /// and PGS iterations in 1..=64, and at most `max_steps` steps of dt in
    /// `duration`. `Err` holds the field (as a scenario names it) and what
    /// was expected.
    pub fn check(&self, duration: f64, max_steps: f64) -> Result<(), (Field, String)> {
        if !(self.slope.is_finite() && self.slope.abs() < std::f64::consts::FRAC_PI_2) {
            return Err((
                Field::Slope,
                "an inclination in (−π/2, π/2) rad, downhill ahead for > 0".into(),
            ));
        }
        if !(self.start_rate.is_finite() && self.start_rate.abs() <= Self::MAX_START_RATE) {
            return Err((
                Field::StartRate,
                format!(
                    "a wheel rate of at most {} rad/s either way",
                    Self::MAX_START_RATE
                ),
            ));
        }
        if !Self::DT_RANGE.contains(&self.dt) {
            return Err((Field::Dt, Self::dt_expected()));
        }
        for (field, n) in [
            (Field::Substeps, Some(self.solver_iterations)),
            (Field::PgsIterations, self.internal_pgs_iterations),
        ] {
            if n.is_some_and(|n| !(1..=64).contains(&n)) {
                return Err((field, "a whole number in 1..=64".into()));
            }
        }
        if duration / self.dt > max_steps {
            return Err((
                Field::Duration,
                format!(
                    "at most {max_steps:e} steps of dt = {} s, {:.0} s",
                    self.dt,
                    max_steps * self.dt
                ),
            ));
        }
        Ok(())
    }

    /// The most steps a run may take: [`Self::MAX_STEPS`], 100 times that
    /// where it says it is meant to be large.
    pub fn max_steps(allow_large: bool) -> f64 {
        if allow_large {
            100.0 * Self::MAX_STEPS
        } else {
            Self::MAX_STEPS
        }
    }

    /// For static equilibria: 4 substeps. With 2 the ground loads read from
    /// Rapier's contact impulses are up to 7 % off the weight the robot carries
    /// (fig-3.2 at d = 0: 21.0 N per wheel against 19.62 N; 0.1 % with 4,
    /// measured) while its radii agree. A robot at rest cannot carry more than
    /// its weight on average, so it is the reported impulse that is off.
    pub fn statics() -> Self {
        Self::statics_at(Self::default().dt)
    }

    /// [`Self::statics`] at time step `dt`.
    pub fn statics_at(dt: f64) -> Self {
        Self::with_steps(dt, 4, None)
    }

    /// PGS iterations per substep whatever the feet per wheel. While the mimic
    /// couplings were velocity constraints, each leader foot carried a star of
    /// N − 1 of them and needed max(4, N/2 − 4) iterations (24 feet blew up on
    /// 4, 32 on 8). Exact couplings leave PGS only the contacts, limits and
    /// servos: 24 and 32 feet walk at α̇_d = 1 rad/s, d = 0.3 on 4 iterations,
    /// and on 2 their heading change moves by under 0.1 % (measured).
    pub const DEFAULT_PGS_ITERATIONS: usize = 4;

    /// The time steps a run may take \[s\]: beyond 10 ms the feet tunnel, and below
    /// 1 µs a run of any length takes hours. Scenarios and `sim` check against it.
    pub const DT_RANGE: std::ops::RangeInclusive<f64> = 1e-6..=0.01;

    /// The fastest start \[rad/s\]: the speed envelope's robot diverges near 60.
    pub const MAX_START_RATE: f64 = 100.0;

    /// The most steps one run may take (about 2.5 h of wall time at the default
    /// settings); 100 times that where a run says it is meant to be large.
    pub const MAX_STEPS: f64 = 1e8;

    /// What [`Self::DT_RANGE`] expects, for error messages.
    fn dt_expected() -> String {
        format!(
            "a time step in [{:e}, {}] s",
            Self::DT_RANGE.start(),
            Self::DT_RANGE.end()
        )
    }

    /// Gravity of magnitude `g` in the ground's frame: g·(sin s, 0, −cos s)
    /// for slope s. `g` is the robot's ([`crate::robot::Robot::g`]), passed
    /// in as Rapier's step takes it.
    pub fn gravity(&self, g: f64) -> Vector {
        g * Vector::new(self.slope.sin(), 0.0, -self.slope.cos())
    }

    /// The PGS iterations these settings use.
    pub fn pgs_iterations(&self) -> usize {
        self.internal_pgs_iterations
            .unwrap_or(Self::DEFAULT_PGS_ITERATIONS)
    }
}

/// The field of a run's settings a check refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Field {
    /// The time step.
    Dt,
    /// The solver's substeps per step.
    Substeps,
    /// PGS iterations per substep.
    PgsIterations,
    /// The run's length, too many steps of dt.
    Duration,
    /// The ground's slope.
    Slope,
    /// The wheels' rate at t = 0.
    StartRate,
}

impl Field {
    /// The field as a scenario's `[dynamic]` names it.
    pub fn scenario_name(self) -> &'static str {
        match self {
            Field::Dt => "dt",
            Field::Substeps => "substeps",
            Field::PgsIterations => "pgs_iterations",
            Field::Duration => "duration",
            Field::Slope => "slope",
            Field::StartRate => "start_rate",
        }
    }
}
