//! What a scenario file says: its tables (`[kinetostatic]` or `[dynamic]`,
//! the claims of `[[compare]]`, the metrics), with serde's defaults.

use super::EnvelopeSpec;
use super::RunId;
use crate::control::{AlphaProfile, MotorLaw};
use crate::motion::{Command, Pose};
use crate::multibody::Settings;
use crate::params::Params;
use crate::planning::Transitions;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// One scenario as written in its file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short unique name, e.g. `fig-4.2a`.
    pub name: String,
    /// What in the thesis it reproduces, e.g. "Fig. 4.2a: d = 0.3, circle".
    pub thesis: String,
    /// Why the inputs or duration differ from the thesis, if they do.
    #[serde(default)]
    pub note: String,
    /// Robot parameters (absent ones keep their defaults).
    #[serde(default)]
    pub robot: Params,
    /// A URDF file to run instead of the one `[robot]` generates, relative to
    /// this file and built like `robot/monodrive.urdf`; `[robot]` may then set
    /// only `g`. Its `package://` meshes are found through
    /// `ROS_PACKAGE_PATH` / `AMENT_PREFIX_PATH`.
    pub urdf: Option<String>,
    /// A kinetostatic scenario: static equilibria at (d, γ).
    pub kinetostatic: Option<StaticSpec>,
    /// A dynamic scenario: trajectories under α_d(t) and d(t).
    pub dynamic: Option<DynamicSpec>,
    /// What is compared, with tolerances and expected verdicts.
    #[serde(default)]
    pub compare: Vec<Comparison>,
    /// Variations of this scenario, each run as its own job; each table
    /// needs a `name` and overrides any of the scenario's tables.
    #[serde(default, skip_serializing)]
    pub case: Vec<toml::Table>,
    /// Axes whose cartesian product becomes the cases ([`grid`]); not with `[[case]]`.
    #[serde(default, skip_serializing)]
    pub grid: Option<toml::Table>,
    /// An axis to bisect for the value where the first claim's verdict
    /// changes ([`EnvelopeSpec`]); with a `[grid]`, in every cell.
    pub envelope: Option<EnvelopeSpec>,
    /// Lift the caps on durations, holds (3600 s) and kinetostatic points
    /// (10,000) 100-fold, for a scenario meant to be that large.
    #[serde(default)]
    pub allow_large: bool,
    /// Repair the `urdf`'s inertias that break the triangle inequality
    /// ([`crate::robot::LoadOptions::balance_inertia`]).
    #[serde(default)]
    pub balance_inertia: bool,
}

/// Static equilibria: the multibody holds each (d, γ) in turn — the carriage
/// servo at d, the motor at α = γ — and is measured at the end of each hold.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StaticSpec {
    /// Carriage positions \[m\] (outer loop).
    pub d: Vec<f64>,
    /// Pendulum angles \[rad\] (inner loop).
    #[serde(default = "zero_list")]
    pub gamma: Vec<f64>,
    /// Time the multibody holds each point before it is measured \[s\].
    #[serde(default = "default_hold")]
    pub hold: f64,
    /// γ range \[rad\] over which the reduced models' curves are drawn and
    /// the thesis' ranges checked (default: the thesis' −π/2 … π/2).
    #[serde(default = "default_gamma_range")]
    pub gamma_range: [f64; 2],
    /// Ranges read off the thesis' figures, checked against the exact model.
    #[serde(default)]
    pub reference: Vec<ThesisRange>,
    /// Time step of the multibody \[s\].
    #[serde(default = "default_dt")]
    pub dt: f64,
}

impl StaticSpec {
    /// The multibody's settings for this table: the statics' ([`Settings::statics`])
    /// at its dt.
    pub fn settings(&self) -> Settings {
        Settings::statics_at(self.dt)
    }
}

/// A range a thesis figure shows: `quantity` over the γ range at the carriage positions `d`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThesisRange {
    /// Which curve.
    pub quantity: Quantity,
    /// Carriage positions \[m\] the figure's curves are drawn for.
    pub d: Vec<f64>,
    /// Lowest value on the thesis' curve.
    pub min: f64,
    /// Highest value on the thesis' curve.
    pub max: f64,
}

/// A quantity of a static equilibrium.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// Wheel 1's radius \[m\].
    R1,
    /// Wheel 2's radius \[m\].
    R2,
    /// Shaft-centre height \[m\] (Fig. 3.5).
    Height,
    /// Ground reaction on wheel 1 \[N\].
    Load1,
    /// Ground reaction on wheel 2 \[N\].
    Load2,
}

/// A trajectory run.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DynamicSpec {
    /// α_d(t).
    pub alpha: AlphaProfile,
    /// The motor law (default: the thesis', w = 10 rad/s).
    #[serde(default = "thesis_law")]
    pub law: MotorLaw,
    /// d(t).
    pub carriage: CarriageSpec,
    /// Initial pose (the robot starts at rest).
    #[serde(default)]
    pub start: Pose,
    /// Simulated time of the reduced models \[s\].
    pub duration: f64,
    /// Simulated time of the multibody, when shorter (it runs ~0.6 simulated
    /// seconds per second) \[s\].
    pub multibody_duration: Option<f64>,
    /// Time step of the multibody \[s\].
    #[serde(default = "default_dt")]
    pub dt: f64,
    /// Solver substeps per multibody time step.
    #[serde(default = "default_substeps")]
    pub substeps: usize,
    /// PGS iterations inside each substep (default: `Settings::DEFAULT_PGS_ITERATIONS`).
    pub pgs_iterations: Option<usize>,
    /// Samples per simulated second, both models.
    #[serde(default = "default_log_rate")]
    pub log_rate: f64,
    /// Which reduced model runs the variants.
    #[serde(default)]
    pub reduced: ReducedKind,
    /// A disturbance on the multibody (the reduced models roll without slip
    /// and do not feel it).
    #[serde(default)]
    pub push: Option<crate::control::Push>,
    /// The ground's slope s about the y axis \[rad\], downhill ahead (+x) for
    /// s > 0 ([`Settings::slope`]); 0, level ground, by default.
    #[serde(default)]
    pub slope: f64,
    /// The wheels' rate at t = 0 \[rad/s\] ([`Settings::start_rate`]); 0 by default.
    #[serde(default)]
    pub start_rate: f64,
    /// Start phases K: with K > 1 every run of the job runs K times, the
    /// motor's ramp started k/K of a foot pitch's time later in run k, and
    /// each claim is judged over the K phases ([`DynamicSpec::phase`]).
    #[serde(default = "one")]
    pub phases: usize,
}

impl DynamicSpec {
    /// The multibody's solver settings for this table's dt, substeps and
    /// PGS iterations.
    pub fn settings(&self) -> Settings {
        Settings {
            slope: self.slope,
            start_rate: self.start_rate,
            ..Settings::with_steps(self.dt, self.substeps, self.pgs_iterations)
        }
    }

    /// Why MuJoCo's runner (`src/mujoco/engine.py`) cannot run this drive, or
    /// None when it can: it sends the thesis' law's controls ahead, unpushed.
    pub fn mujoco_cannot_run(&self) -> Option<&'static str> {
        if matches!(self.law, MotorLaw::ComputedTorque { .. }) {
            return Some(
                "the runner drives the thesis' motor law or none (computed torque needs γ in the loop)",
            );
        }
        self.push
            .is_some()
            .then_some("the runner does not apply pushes")
    }

    /// The spec of start phase `k` of [`Self::phases`]: the motor's ramp
    /// starts k/K of a foot pitch's time (2π/N over the ramp's rate) later,
    /// so the window ends at another point of the walk from foot to foot.
    pub fn phase(&self, k: usize, feet: u32) -> Self {
        let mut spec = self.clone();
        if let AlphaProfile::Ramp { rate, start } = &mut spec.alpha {
            let pitch_time = crate::control::foot_pitch_time(feet, *rate);
            *start += k as f64 / self.phases as f64 * pitch_time;
        }
        spec
    }

    /// The carriage position the run holds, when it holds one.
    pub fn held_d(&self) -> Option<f64> {
        match self.carriage {
            CarriageSpec::Hold { d } => Some(d),
            _ => None,
        }
    }

    /// When a held carriage has arrived, from d = 0 at `d_dot` (turning radii
    /// count from then); 0 when the carriage follows a plan.
    pub fn settled_at(&self, d_dot: f64) -> f64 {
        self.held_d().map_or(0.0, |d| d.abs() / d_dot)
    }
}

/// The reduced dynamic model of a scenario.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReducedKind {
    /// Thesis 4.1: the disk with pendulum, x, y, θ, φ, α.
    #[default]
    Full,
    /// Thesis 5.2.2: φ and α, with x, y, θ integrated alongside.
    Planar,
}

/// d(t) as a scenario gives it.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum CarriageSpec {
    /// Head for d from t = 0 at the carriage's d_dot, then hold it.
    Hold {
        /// \[m\].
        d: f64,
    },
    /// From each time t on, head for d (at d_dot, or jump with `perfect`).
    Steps {
        /// (t \[s\], d \[m\]) with increasing t.
        points: Vec<(f64, f64)>,
        /// Jumps or ramps (default: ramps at d_dot).
        #[serde(default = "real")]
        transitions: Transitions,
    },
    /// A command list (turn by A, straight by L), turned into d(t) by the
    /// planar `derived` model (thesis 5.2); every model then follows that d(t).
    Commands {
        /// The commands, in order.
        commands: Vec<Command>,
        /// Jumps or ramps (default: ramps at d_dot).
        #[serde(default = "real")]
        transitions: Transitions,
    },
    /// The shortest Dubins path from the start to a goal pose, for the
    /// `derived` model's minimum turning radius, as commands.
    Goal {
        /// The goal pose.
        to: Pose,
        /// Jumps or ramps (default: ramps at d_dot).
        #[serde(default = "real")]
        transitions: Transitions,
    },
}

/// A claim: `model` agrees with `against` within `tolerances`, or (with
/// `expect = "fail"`) it is known not to — a finding, not a bug.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Comparison {
    /// The run judged (`derived`, `as_printed`, `derived/perfect`, `exact`,
    /// `two_feet`, or `thesis` for a kinetostatic scenario's thesis ranges).
    pub model: String,
    /// The run it is judged against (default `multibody`).
    #[serde(default = "multibody")]
    pub against: String,
    /// The verdict the harness expects.
    pub expect: Expected,
    /// Upper bounds per metric.
    pub tolerances: BTreeMap<Metric, f64>,
    /// Why this is expected.
    #[serde(default)]
    pub why: String,
    /// A claim only `validate --full` makes: its runs are too long for the
    /// main job (chapter 5's plans driven on the multibody).
    #[serde(default)]
    pub full: bool,
}

/// An expected verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Expected {
    /// Every metric within its tolerance.
    Pass,
    /// At least one metric beyond its tolerance.
    Fail,
    /// A run it depends on is known to diverge.
    Diverged,
    /// Over a start-phase ensemble, the tolerance is known to lie inside the
    /// metric's spread.
    Inconclusive,
    /// Judged and reported, not held to a verdict: the claims against the
    /// second engine that `--engines rapier,mujoco` adds.
    Report,
}

/// A metric a tolerance can bound. Errors are absolute unless named relative.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Metric {
    /// RMS over time of the distance between the shaft centres \[m\].
    PositionRms,
    /// Largest distance \[m\].
    PositionMax,
    /// Distance at the end of the common window \[m\].
    PositionFinal,
    /// Final distance over the reference's path length \[-\].
    PositionFinalRelative,
    /// RMS heading error \[rad\].
    HeadingRms,
    /// Largest heading error \[rad\].
    HeadingMax,
    /// Heading error at the end \[rad\].
    HeadingFinal,
    /// Heading change relative to the reference's \[-\].
    HeadingChangeRelative,
    /// RMS wheel-angle error \[rad\].
    PhiRms,
    /// RMS pendulum-angle error \[rad\].
    GammaRms,
    /// RMS error of wheel 1's radius \[m\].
    R1Rms,
    /// RMS error of wheel 2's radius \[m\].
    R2Rms,
    /// Path length relative to the reference's \[-\].
    PathLengthRelative,
    /// Turning radius relative to the reference's (Δs/Δθ) \[-\].
    TurningRadiusRelative,
    /// Heading change over the reference's whole foot cycles (from the start
    /// to the last whole foot pitch of its φ), relative to the reference's:
    /// the walk's turning, not where in a step the window ends \[-\].
    HeadingRateRelative,
    /// Speed Δs/Δt over the same whole foot cycles, relative to the reference's \[-\].
    SpeedRelative,
    /// The mean ω⁺/ω⁻ of the landings over the second half of the run
    /// ([`crate::rimless::landings`]), relative to the reference's: the
    /// share of the rate each landing keeps \[-\].
    LandingRatioRelative,
    /// The mean ω⁻, the rate just before a landing, over the second half of
    /// the run, relative to the reference's \[-\].
    LandingRateRelative,
    /// Against `tipping`: |γ_tip − γ_law| / γ_law, the pendulum angle at the
    /// run's first tip onto its next feet ([`crate::tipping::first_tip`])
    /// against the quasi-static law on the stance it stood on then
    /// ([`crate::tipping::tipping_gamma`]) \[-\].
    TipGammaRelative,
    /// Distance between the two runs' end points, each at its own end: where
    /// a plan's commands finish, or a tracker is done (the goal miss) \[m\].
    GoalMiss,
    /// Heading error between the two runs' ends \[rad\].
    GoalHeading,
    /// Static: largest |Δr1| over the points \[m\].
    R1Max,
    /// Static: largest |Δr2| \[m\].
    R2Max,
    /// Static: largest |Δh| of the shaft centre \[m\].
    HeightMax,
    /// Static: largest |Δβ| \[rad\].
    BetaMax,
    /// Static: largest relative load error |ΔR|/R \[-\].
    LoadRelativeMax,
    /// Thesis ranges: largest distance of an end of the model's range from the thesis' \[quantity's unit\].
    ThesisRangeMax,
}

impl Metric {
    /// The metric's name in files.
    pub fn name(self) -> String {
        serde_json::to_value(self)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .expect("metrics serialise to their names")
    }

    /// Whether it reads the runs' landings ([`crate::rimless::landings`]),
    /// which need dense samples.
    pub fn reads_landings(self) -> bool {
        matches!(
            self,
            Metric::LandingRatioRelative | Metric::LandingRateRelative
        )
    }

    /// Whether it applies to kinetostatic scenarios (else to dynamic ones).
    pub fn is_static(self) -> bool {
        matches!(
            self,
            Metric::R1Max
                | Metric::R2Max
                | Metric::HeightMax
                | Metric::BetaMax
                | Metric::LoadRelativeMax
                | Metric::ThesisRangeMax
        )
    }
}

/// The model named `thesis` in a kinetostatic comparison: the figures' ranges.
pub const THESIS: &str = "thesis";

pub(super) fn one() -> usize {
    1
}

pub(super) fn zero_list() -> Vec<f64> {
    vec![0.0]
}

pub(super) fn default_hold() -> f64 {
    1.0
}

pub(super) fn default_gamma_range() -> [f64; 2] {
    [-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2]
}

pub(super) fn default_dt() -> f64 {
    Settings::default().dt
}

pub(super) fn default_substeps() -> usize {
    Settings::default().solver_iterations
}

pub(super) fn default_log_rate() -> f64 {
    100.0
}

pub(super) fn thesis_law() -> MotorLaw {
    crate::control::THESIS_DRIVE.law
}

pub(super) fn real() -> Transitions {
    Transitions::Real
}

pub(super) fn multibody() -> String {
    RunId::Multibody.name()
}
