//! Scenario files (`scenarios/*.toml`): one thesis simulation each — the
//! robot, the inputs, which models run, and what the harness claims about
//! them as tolerances with expected verdicts.
//!
//! A file is parsed strictly (unknown fields are errors that name the line and
//! the field), then checked for values serde cannot check (`checks.rs`:
//! positive durations, carriage positions within the travel, runs that compare
//! something). A file may hold `[[case]]` tables or a [`grid`]: each case is
//! merged over the file's own tables and becomes one job, so a parameter study
//! is one scenario (thesis Figs. 3.7–3.12). `catalog.rs` holds the embedded
//! scenarios and what `--scenarios` selects.

use crate::control::{AlphaProfile, MotorLaw};
use crate::error::Error;
use crate::motion::{Command, Pose};
use crate::multibody::Settings;
use crate::params::Params;
use crate::planning::Transitions;
use crate::reduced::kinetostatic::Model as StaticModel;
use crate::reduced::Variant;
use crate::robot::{package_path_from_env, LoadOptions, Robot};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;

mod catalog;
mod checks;
mod envelope;
pub mod grid;

pub use catalog::{catalog, catalog_with, load_files, select, CATALOG};
use checks::Caps;
pub use envelope::{EnvelopeSpec, Scale, Search};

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
        Settings {
            dt: self.dt,
            ..Settings::statics()
        }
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
        Settings::with_steps(self.dt, self.substeps, self.pgs_iterations)
    }

    /// Why MuJoCo's runner (`src/mujoco/engine.py`) cannot run this drive, or
    /// None when it can: it sends the thesis' law's controls ahead, unpushed.
    pub fn mujoco_cannot_run(&self) -> Option<&'static str> {
        if !matches!(self.law, MotorLaw::Thesis { .. }) {
            return Some(
                "the runner drives the thesis' motor law only (computed torque needs γ in the loop)",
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

/// The second engine's run name.
pub const MUJOCO: &str = "mujoco";

/// A run in a scenario: the multibody, a reduced variant (with `/perfect`,
/// the same variant on perfect carriage steps), or a kinetostatic solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum RunId {
    /// The Rapier multibody (on a planned d(t), `derived`'s plan).
    Multibody,
    /// The multibody driven by another variant's plan (`multibody/calibrated`).
    MultibodyOn(Variant),
    /// Closed-loop tracking of the commands' path ([`crate::tracking`]) on
    /// the multibody (`None`: `multibody/tracking`) or on a reduced variant
    /// (`derived/tracking`).
    Tracking(Option<Variant>),
    /// A reduced dynamic model; `perfect` replaces the carriage's ramps by steps.
    Reduced {
        /// Which variant.
        variant: Variant,
        /// On perfect steps.
        perfect: bool,
    },
    /// A kinetostatic solution (eq. 3.1–3.5 or a linearisation).
    Static(StaticModel),
    /// The second multibody engine: MuJoCo on the same URDF and drive
    /// ([`crate::mujoco`], `validate --engines rapier,mujoco`).
    MuJoCo,
}

impl RunId {
    /// The multibody's name, and the prefix of the runs on it.
    const MULTIBODY: &'static str = "multibody";

    /// The name used in files and reports.
    pub fn name(&self) -> String {
        match self {
            RunId::Multibody => Self::MULTIBODY.into(),
            RunId::MultibodyOn(v) => format!("multibody/{}", v.as_str()),
            RunId::Tracking(plant) => {
                format!(
                    "{}/tracking",
                    plant.map_or(Self::MULTIBODY, Variant::as_str)
                )
            }
            RunId::Reduced { variant, perfect } => {
                format!(
                    "{}{}",
                    variant.as_str(),
                    if *perfect { "/perfect" } else { "" }
                )
            }
            RunId::Static(m) => m.as_str().into(),
            RunId::MuJoCo => MUJOCO.into(),
        }
    }

    /// Parses a name for a scenario of the given kind.
    fn parse(s: &str, kinetostatic: bool) -> Option<Self> {
        let variant = |v: &str| Variant::ALL.into_iter().find(|x| x.as_str() == v);
        if s == Self::MULTIBODY {
            return Some(RunId::Multibody);
        }
        if s == MUJOCO && !kinetostatic {
            return Some(RunId::MuJoCo);
        }
        if kinetostatic {
            return StaticModel::ALL
                .into_iter()
                .find(|m| m.as_str() == s)
                .map(RunId::Static);
        }
        match s.split_once('/') {
            Some((Self::MULTIBODY, "tracking")) => Some(RunId::Tracking(None)),
            Some((v, "tracking")) => variant(v).map(|v| RunId::Tracking(Some(v))),
            Some((Self::MULTIBODY, v)) => variant(v)
                .filter(|v| *v != Variant::Derived)
                .map(RunId::MultibodyOn),
            Some((v, "perfect")) => variant(v).map(|variant| RunId::Reduced {
                variant,
                perfect: true,
            }),
            Some(_) => None,
            None => variant(s).map(|variant| RunId::Reduced {
                variant,
                perfect: false,
            }),
        }
    }
}

impl RunId {
    /// Whether it is a multibody run.
    pub fn is_multibody(self) -> bool {
        matches!(
            self,
            RunId::Multibody | RunId::MultibodyOn(_) | RunId::Tracking(None)
        )
    }
}

/// The colour of what is no run, or of a run given none of its own.
const GREY: [u8; 3] = [0x7f, 0x7f, 0x7f];

/// The colour (RGB) of the run named `name` ([`RunId::colour`]), grey for
/// a name that is no run.
pub fn run_colour(name: &str) -> [u8; 3] {
    RunId::from_name(name).map_or(GREY, RunId::colour)
}

impl RunId {
    /// `derived`, the reduced model re-derived from the thesis' assumptions.
    pub const DERIVED: RunId = RunId::Reduced {
        variant: Variant::Derived,
        perfect: false,
    };
    /// `as_printed`, the thesis' formulas literally.
    pub const AS_PRINTED: RunId = RunId::Reduced {
        variant: Variant::AsPrinted,
        perfect: false,
    };
    /// `calibrated`, derived's equations on the multibody's fitted radii.
    pub const CALIBRATED: RunId = RunId::Reduced {
        variant: Variant::Calibrated,
        perfect: false,
    };
    /// `derived/perfect`, derived on perfect carriage steps.
    pub const DERIVED_PERFECT: RunId = RunId::Reduced {
        variant: Variant::Derived,
        perfect: true,
    };

    /// The run a name (dynamic or kinetostatic) names.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::parse(name, false).or_else(|| Self::parse(name, true))
    }

    /// Whether `name` names a multibody run ([`Self::is_multibody`]).
    pub fn names_multibody(name: &str) -> bool {
        Self::from_name(name).is_some_and(Self::is_multibody)
    }

    /// The colour (RGB) the run is drawn in, the same in the report's plots
    /// and in the logs' 3D scenes; chosen apart from the URDF's own materials.
    /// A kinetostatic model and the reduced variant of its name share one.
    pub fn colour(self) -> [u8; 3] {
        use Variant::{AsPrinted, Calibrated, Derived};
        match self {
            RunId::Multibody => [0xe6, 0x80, 0x1a],
            RunId::MultibodyOn(Calibrated) => [0x99, 0x33, 0x00],
            RunId::Tracking(None) => [0xc0, 0x00, 0x30],
            RunId::Tracking(Some(Calibrated)) => [0x00, 0x90, 0x60],
            RunId::Reduced { variant, perfect } => match (variant, perfect) {
                (Calibrated, false) => [0x00, 0x60, 0xa0],
                (Derived, false) => [0x00, 0xc8, 0xff],
                (AsPrinted, false) => [0xff, 0x00, 0xc8],
                (Derived, true) => [0x2c, 0xa0, 0x2c],
                (AsPrinted, true) => [0xd4, 0xb0, 0x00],
                (Calibrated, true) => GREY,
            },
            RunId::MultibodyOn(_) | RunId::Tracking(Some(_)) => GREY,
            RunId::Static(StaticModel::Exact) => [0x94, 0x67, 0xbd],
            RunId::Static(StaticModel::TwoFeet) => [0x8c, 0x56, 0x4b],
            RunId::Static(StaticModel::AsPrinted) => Self::AS_PRINTED.colour(),
            RunId::Static(StaticModel::Derived) => Self::DERIVED.colour(),
            RunId::MuJoCo => [0x6a, 0x3d, 0x9a],
        }
    }
}

impl fmt::Display for RunId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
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

/// How scenario files are read.
#[derive(Debug, Clone, Copy, Default)]
pub struct Options {
    /// Lift the caps 100-fold, as `allow_large = true` in each file would (`--allow-large`).
    pub allow_large: bool,
    /// Keep the claims marked `full = true` (`--full`); without, they are dropped.
    pub full: bool,
    /// Run every dynamic job whose motor ramps over this many start phases,
    /// in place of its file's `phases` (`--phases K`).
    pub phases: Option<usize>,
    /// Add MuJoCo as a second multibody ([`Scenario::add_second_engine`];
    /// `--engines rapier,mujoco`).
    pub mujoco: bool,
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

fn one() -> usize {
    1
}
fn zero_list() -> Vec<f64> {
    vec![0.0]
}
fn default_hold() -> f64 {
    1.0
}
fn default_gamma_range() -> [f64; 2] {
    [-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2]
}
fn default_dt() -> f64 {
    Settings::default().dt
}
fn default_substeps() -> usize {
    Settings::default().solver_iterations
}
fn default_log_rate() -> f64 {
    100.0
}
fn thesis_law() -> MotorLaw {
    crate::control::THESIS_DRIVE.law
}
fn real() -> Transitions {
    Transitions::Real
}
fn multibody() -> String {
    RunId::Multibody.name()
}

/// A scenario ready to run: one file, or one case of a file.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Job {
    /// `name` or `name[case]`.
    pub name: String,
    /// The file it came from.
    pub file: String,
    /// The scenario with the case merged in.
    pub scenario: Scenario,
    /// The file's text (logged with the run).
    pub source: String,
    /// The case's name, if any.
    pub case: Option<String>,
    /// The case's grid coordinates (axis, value), when a `[grid]` made it.
    pub grid: Vec<(String, f64)>,
}

/// A checked comparison.
#[derive(Debug, Clone)]
pub struct Claim {
    /// The run judged.
    pub model: RunId,
    /// The run it is judged against; None for the thesis' ranges.
    pub against: Option<RunId>,
    /// The expected verdict.
    pub expect: Expected,
    /// Upper bounds per metric.
    pub tolerances: BTreeMap<Metric, f64>,
    /// Why.
    pub why: String,
}

impl Job {
    /// A file name stem for the job's outputs (its name, `[case]` and dots made safe).
    pub fn stem(&self) -> String {
        file_stem(&self.name)
    }
}

/// `name` as a file name stem: letters, digits and `-` kept, all else `_`.
pub fn file_stem(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// The largest scenario file \[bytes\] (the catalog's largest is 2.4 KiB), and
/// the longest `thesis` or `note`: each of a grid's cells holds both, so a
/// 4 MiB note over 1,000 cells took 7 GB.
pub(crate) const MAX_SCENARIO_BYTES: usize = 256 << 10;
const MAX_NOTE_BYTES: usize = 16 << 10;

/// Refuses a scenario text over [`MAX_SCENARIO_BYTES`], and (once read) a
/// `thesis` or `note` over [`MAX_NOTE_BYTES`].
fn check_text_sizes(text: &str, read: Option<&Scenario>) -> Result<(), String> {
    if text.len() > MAX_SCENARIO_BYTES {
        return Err(format!(
            "{} bytes: expected a scenario file of at most {MAX_SCENARIO_BYTES}",
            text.len()
        ));
    }
    for (field, value) in read
        .iter()
        .flat_map(|s| [("thesis", &s.thesis), ("note", &s.note)])
    {
        if value.len() > MAX_NOTE_BYTES {
            return Err(format!(
                "{field}: {} bytes, expected at most {MAX_NOTE_BYTES}",
                value.len()
            ));
        }
    }
    Ok(())
}

/// Refuses a name with control characters (an ANSI escape would be printed raw
/// to the terminal) or none at all.
fn printable_name(field: &str, name: &str) -> Result<(), String> {
    if name.trim().is_empty() {
        return Err(format!("{field}: expected a non-empty name"));
    }
    match name.chars().find(|c| c.is_control()) {
        Some(c) => Err(format!(
            "{field} {name:?}: expected printable characters, found {:?}",
            c
        )),
        None => Ok(()),
    }
}

impl Scenario {
    /// The robot the scenario runs: its `urdf` file (found from the scenario's
    /// `file`), or the one its `[robot]` parameters generate.
    pub fn robot(&self, file: &str) -> Result<Robot, Error> {
        let Some(urdf) = &self.urdf else {
            return Robot::new(&self.robot);
        };
        let path = Path::new(file).parent().unwrap_or(Path::new("")).join(urdf);
        let options = LoadOptions {
            package_path: package_path_from_env(),
            allow_large: self.allow_large,
            ..LoadOptions::default()
        };
        Robot::from_file(&path, options, self.robot.g)
    }

    /// Parses a scenario file's text (`file` names it in errors) into its jobs:
    /// one, or one per `[[case]]` or `[grid]` cell.
    pub fn parse(text: &str, file: &str) -> Result<Vec<Job>, Error> {
        Self::parse_with(text, file, Options::default())
    }

    /// As [`Scenario::parse`], read with `options`.
    pub fn parse_with(text: &str, file: &str, options: Options) -> Result<Vec<Job>, Error> {
        let mut jobs = Self::parse_all(text, file, options.allow_large)?;
        for job in &mut jobs {
            job.scenario.compare.retain(|c| options.full || !c.full);
            if let (Some(k), Some(d)) = (options.phases, job.scenario.dynamic.as_mut()) {
                if matches!(d.alpha, AlphaProfile::Ramp { rate, .. } if rate != 0.0) {
                    d.phases = k;
                }
            }
            if options.mujoco {
                job.scenario.add_second_engine();
            }
        }
        Ok(jobs)
    }

    /// Every job of the file, `full` claims included; with `allow_large`, as
    /// if the file said `allow_large = true`.
    fn parse_all(text: &str, file: &str, allow_large: bool) -> Result<Vec<Job>, Error> {
        let toml_error = |message: String| Error::Toml {
            file: file.to_string(),
            message,
        };
        check_text_sizes(text, None).map_err(toml_error)?;
        let mut base: Scenario = toml::from_str(text).map_err(|e| toml_error(e.to_string()))?;
        check_text_sizes(text, Some(&base)).map_err(toml_error)?;
        base.allow_large |= allow_large;
        base.check(file).map_err(|m| toml_error(m.to_string()))?;
        printable_name("name", &base.name).map_err(toml_error)?;
        if let Some(envelope) = &base.envelope {
            let table: toml::Table = toml::from_str(text).map_err(|e| toml_error(e.to_string()))?;
            envelope.check(&table).map_err(toml_error)?;
            if base.dynamic.is_none() {
                return Err(toml_error(
                    "envelope: expected a [dynamic] scenario (its claims are bisected over trajectories)".into(),
                ));
            }
            for x in envelope.range {
                base.at_envelope(x, file).map_err(toml_error)?;
            }
        }
        if base.case.is_empty() && base.grid.is_none() {
            return Ok(vec![Job {
                name: base.name.clone(),
                file: file.to_string(),
                scenario: base,
                source: text.to_string(),
                case: None,
                grid: Vec::new(),
            }]);
        }
        let table: toml::Table = toml::from_str(text).map_err(|e| toml_error(e.to_string()))?;
        let mut jobs: Vec<Job> = Vec::new();
        let mut stems = std::collections::HashMap::new();
        for (case_name, overrides, coordinates) in base.variations(&table).map_err(toml_error)? {
            let mut merged = table.clone();
            merged.remove("case");
            merged.remove("grid");
            merge(&mut merged, overrides);
            if base.allow_large {
                merged.insert("allow_large".into(), toml::Value::Boolean(true));
            }
            let in_case = |m: String| toml_error(format!("case {case_name:?}: {m}"));
            let scenario: Scenario = merged
                .try_into()
                .map_err(|e: toml::de::Error| in_case(e.message().to_string()))?;
            scenario.check(file).map_err(|m| in_case(m.to_string()))?;
            printable_name("case name", &case_name).map_err(toml_error)?;
            let job = Job {
                name: format!("{}[{case_name}]", base.name),
                file: file.to_string(),
                scenario,
                source: text.to_string(),
                case: Some(case_name),
                grid: coordinates,
            };
            if let Some(&other) = stems.get(&job.stem()) {
                let other: &Job = &jobs[other];
                return Err(toml_error(format!(
                    "cases {:?} and {:?} would write the same files (logs/{}.mcap): expected case names that differ in a letter, digit or '-'",
                    other.case.as_deref().unwrap_or_default(),
                    job.case.as_deref().unwrap_or_default(),
                    job.stem()
                )));
            }
            stems.insert(job.stem(), jobs.len());
            jobs.push(job);
        }
        Ok(jobs)
    }

    /// The file's variations as (case name, overrides, grid coordinates): its
    /// `[[case]]` tables or its `[grid]` cells.
    fn variations(&self, table: &toml::Table) -> Result<Vec<Variation>, String> {
        if let Some(g) = &self.grid {
            if !self.case.is_empty() {
                return Err("expected either [[case]] tables or a [grid], not both".into());
            }
            let cap = Caps::of(self.allow_large).cells;
            let cells = grid::cells(g, table, cap)?;
            return Ok(cells
                .into_iter()
                .map(|c| (c.name, c.overrides, c.coordinates))
                .collect());
        }
        self.case
            .iter()
            .enumerate()
            .map(|(i, case)| match case.get("name") {
                Some(toml::Value::String(name)) => {
                    let mut overrides = case.clone();
                    overrides.remove("name");
                    Ok((name.clone(), overrides, Vec::new()))
                }
                _ => Err(format!(
                    "case {}: expected a `name` (a string) in every [[case]]",
                    i + 1
                )),
            })
            .collect()
    }

    /// The comparisons, with run names resolved.
    pub fn claims(&self) -> Vec<Claim> {
        let kinetostatic = self.kinetostatic.is_some();
        self.compare
            .iter()
            .map(|c| {
                let thesis = kinetostatic && c.model == THESIS;
                Claim {
                    model: if thesis {
                        RunId::Static(StaticModel::Exact)
                    } else {
                        RunId::parse(&c.model, kinetostatic).expect("checked")
                    },
                    against: (!thesis)
                        .then(|| RunId::parse(&c.against, kinetostatic).expect("checked")),
                    expect: c.expect,
                    tolerances: c.tolerances.clone(),
                    why: c.why.clone(),
                }
            })
            .collect()
    }

    /// With MuJoCo as a second multibody: beside each dynamic claim against
    /// the multibody, the same claim against MuJoCo, and MuJoCo against the
    /// multibody by the same bounds (the cross-engine difference), all
    /// reported and not held to a verdict ([`Expected::Report`]). Only where
    /// MuJoCo can run the drive ([`DynamicSpec::mujoco_cannot_run`]).
    pub fn add_second_engine(&mut self) {
        let Some(spec) = &self.dynamic else { return };
        if spec.mujoco_cannot_run().is_some() {
            return;
        }
        let report = |c: &Comparison, model: &str, against: &str, why: String| Comparison {
            model: model.into(),
            against: against.into(),
            expect: Expected::Report,
            why,
            ..c.clone()
        };
        let on_multibody: Vec<Comparison> = self
            .compare
            .iter()
            .filter(|c| c.against == RunId::Multibody.name() && c.model != MUJOCO)
            .cloned()
            .collect();
        for c in &on_multibody {
            let why = format!("against the second engine, MuJoCo: {}", c.why);
            self.compare.push(report(c, &c.model, MUJOCO, why));
        }
        if let Some(c) = on_multibody.first() {
            let why = "the cross-engine difference: MuJoCo against Rapier on the same URDF and drive, by the bounds of the first claim".into();
            self.compare
                .push(report(c, MUJOCO, &RunId::Multibody.name(), why));
        }
    }

    /// Every run the comparisons need, in a fixed order.
    pub fn runs(&self) -> Vec<RunId> {
        let mut runs: Vec<RunId> = self
            .claims()
            .iter()
            .flat_map(|c| std::iter::once(c.model).chain(c.against))
            .collect();
        runs.sort();
        runs.dedup();
        runs
    }
}

/// A case name, the table it merges over the scenario's, its grid coordinates.
type Variation = (String, toml::Table, Vec<(String, f64)>);

/// Merges `over` into `base`: tables recursively, anything else replaced.
fn merge(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}
