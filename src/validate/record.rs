//! What a job leaves: each run's report, the job's report and record (what
//! the report and the shards keep), and its output (the record with the
//! trajectories the plots and logs need).

use super::compare::{Judgement, RunFigures};
use super::{envelope, ledger};
use crate::motion::Pose;
use crate::multibody::{EnergyAudit, Indicators};
use crate::robot::Robot;
use crate::run::{Outcome, StaticPoint, Trajectory};
use crate::scenario::Job;
use crate::state::State;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// What one run of a job produced, for the report.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunReport {
    /// Which run.
    pub run: String,
    /// How it ended.
    pub outcome: Outcome,
    /// Simulated time reached \[s\].
    pub simulated: f64,
    /// Samples logged.
    pub samples: usize,
    /// Final pose (dynamic scenarios).
    pub final_pose: Option<Pose>,
    /// Path, heading change and turning radius (dynamic scenarios).
    pub figures: Option<RunFigures>,
    /// The multibody's energy audit.
    pub energy: Option<EnergyAudit>,
    /// Largest coupling error (multibody, m) or constraint violation (reduced).
    pub constraint_drift: f64,
    /// Largest and mean contact slip speed \[m/s\] (multibody).
    pub slip: Option<(f64, f64)>,
    /// The multibody's mechanism indicators, worst over the run once the
    /// carriage has settled.
    #[serde(default)]
    pub indicators: Option<Indicators>,
    /// Wall time \[s\]; reported, never compared.
    pub wall_seconds: f64,
}

/// A thesis range against the exact model's.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RangeCheck {
    /// What.
    pub quantity: crate::scenario::Quantity,
    /// Over the carriage positions d \[m\].
    pub d: Vec<f64>,
    /// The thesis' (min, max).
    pub thesis: (f64, f64),
    /// The exact model's (min, max) over the scenario's γ range.
    pub model: (f64, f64),
}

/// Which kind of scenario a job is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// Static equilibria (`[kinetostatic]`).
    Kinetostatic,
    /// Trajectories (`[dynamic]`).
    Dynamic,
}

/// A job's outcome as the report states it.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct JobReport {
    /// `name` or `name[case]`.
    pub name: String,
    /// The scenario file.
    pub file: String,
    /// The thesis reference.
    pub thesis: String,
    /// The file's note.
    pub note: String,
    /// `kinetostatic` or `dynamic`.
    pub kind: Kind,
    /// Each run.
    pub runs: Vec<RunReport>,
    /// Each comparison.
    pub judgements: Vec<Judgement>,
    /// Kinetostatic: each model's equilibria at the multibody's measured (d, γ).
    pub points: BTreeMap<String, Vec<StaticPoint>>,
    /// Kinetostatic: the thesis' ranges against the exact model's.
    pub ranges: Vec<RangeCheck>,
    /// An error that stopped the job (bad robot, no path, …).
    pub error: Option<String>,
    /// The multibody's heading change over `derived`'s, both over the
    /// multibody's window, when the carriage holds d ≠ 0 and `derived` turns.
    pub turn_ratio: Option<f64>,
    /// derived's heading over the multibody's, split by assumption
    /// ([`ledger`]), when both run on a held carriage.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ledger: Option<ledger::Ledger>,
    /// An envelope job's boundary and probes ([`envelope`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub envelope: Option<envelope::EnvelopeReport>,
}

/// What the report reads of a job once its plots are drawn and its log
/// written; it serialises, so that shards of a run can be merged
/// ([`shard`]) into the report one run would give.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct JobRecord {
    /// The job.
    pub job: Job,
    /// Its report.
    pub report: JobReport,
    /// Its plots' file names under `plots/`.
    pub plots: Vec<String>,
    /// Whether its log `logs/<stem>.mcap` was written.
    pub logged: bool,
}

impl JobRecord {
    /// Whether every verdict is the expected one and the job ran.
    pub fn as_expected(&self) -> bool {
        self.report.error.is_none()
            && self
                .report
                .judgements
                .iter()
                .all(|j| j.verdict.is_expected(j.expected))
    }
}

/// Dense kinetostatic curves for the plots: each model over d at γ = 0, and
/// over γ at each of the scenario's d.
#[derive(Debug, Clone, Default)]
pub struct Curves {
    /// (model, points over d).
    pub over_d: Vec<(String, Vec<StaticPoint>)>,
    /// (d, model, points over γ).
    pub over_gamma: Vec<(f64, String, Vec<StaticPoint>)>,
}

/// Everything a job produced.
#[derive(Debug, Clone)]
pub struct JobOutput {
    /// The job.
    pub job: Job,
    /// Its report.
    pub report: JobReport,
    /// Trajectories (dynamic: each run; kinetostatic: the multibody's).
    pub trajectories: Vec<Trajectory>,
    /// Kinetostatic curves.
    pub curves: Curves,
    /// The multibody's samples in start phases 1 … K−1 of an ensemble
    /// (phase 0's are in `trajectories`), for the plots' bands.
    pub ensemble: Vec<Vec<State>>,
    /// The robot the job ran (None when its parameters did not make one).
    pub robot: Option<Robot>,
}

impl JobOutput {
    /// Its record, without plots or log.
    pub fn record(&self) -> JobRecord {
        JobRecord {
            job: self.job.clone(),
            report: self.report.clone(),
            plots: Vec::new(),
            logged: false,
        }
    }
}

/// The records of `outputs`, without plots or logs.
pub fn records(outputs: &[JobOutput]) -> Vec<JobRecord> {
    outputs.iter().map(JobOutput::record).collect()
}
