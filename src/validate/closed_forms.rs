//! Both engines against the closed forms: every claim of the multibody
//! against `rimless` (McGeer's rigid wheel) or `tipping` (the quasi-static
//! tipping law), each bounded metric beside MuJoCo's twin when it ran
//! (`--engines rapier,mujoco`), as a table and one chart.

use super::compare::{Judgement, Verdict};
use super::format::{table, value};
use super::JobRecord;
use crate::scenario::{Metric, RunId, MUJOCO, RIMLESS, TIPPING};
use serde::Serialize;
use std::fmt::Write as _;

/// The chart's file name under `plots/`.
pub const CLOSED_FORM_CHART: &str = "closed-forms.svg";

/// One bounded metric of a claim against a closed form, on both engines.
#[derive(Debug, Clone, Serialize)]
pub struct ClosedFormFinding {
    /// The scenario run.
    pub scenario: String,
    /// `rimless` or `tipping`.
    pub against: String,
    /// The metric.
    pub metric: Metric,
    /// Rapier's value (the verdict's).
    pub rapier: f64,
    /// MuJoCo's, when it ran and did not diverge.
    pub mujoco: Option<f64>,
    /// Whether MuJoCo's run diverged (its metrics then mean nothing).
    pub mujoco_diverged: bool,
    /// The claim's bound.
    pub bound: f64,
}

impl ClosedFormFinding {
    /// The row's name on the chart: the run and the metric.
    pub fn label(&self) -> String {
        format!("{}: {}", self.scenario, self.metric.name())
    }
}

/// Every bounded metric of every multibody claim against a closed form.
pub fn closed_forms(outputs: &[JobRecord]) -> Vec<ClosedFormFinding> {
    let mut rows = Vec::new();
    for o in outputs {
        for against in [RIMLESS, TIPPING] {
            let find = |model: &str| -> Option<&Judgement> {
                o.report
                    .judgements
                    .iter()
                    .find(|j| j.model == model && j.against == against)
            };
            let Some(rapier) = find(&RunId::Multibody.name()) else {
                continue;
            };
            let mujoco = find(MUJOCO);
            let mujoco_diverged = mujoco.is_some_and(|j| j.verdict == Verdict::Diverged);
            let mujoco = mujoco.filter(|_| !mujoco_diverged);
            for (&metric, &bound) in &rapier.tolerances {
                rows.push(ClosedFormFinding {
                    scenario: o.report.name.clone(),
                    against: against.into(),
                    metric,
                    rapier: rapier.metrics.get(&metric).copied().unwrap_or(f64::NAN),
                    mujoco: mujoco.and_then(|j| j.metrics.get(&metric).copied()),
                    mujoco_diverged,
                    bound,
                });
            }
        }
    }
    rows
}

/// The section: how close each engine comes, the table, the chart.
pub fn markdown(md: &mut String, rows: &[ClosedFormFinding]) {
    if rows.is_empty() {
        return;
    }
    let within = |v: Option<f64>, b: f64| v.is_some_and(|v| v <= b);
    let rapier = rows
        .iter()
        .filter(|r| within(Some(r.rapier), r.bound))
        .count();
    let ran: Vec<&ClosedFormFinding> = rows
        .iter()
        .filter(|r| r.mujoco.is_some() || r.mujoco_diverged)
        .collect();
    let mujoco = ran.iter().filter(|r| within(r.mujoco, r.bound)).count();
    let _ = writeln!(md, "### Both engines against the closed forms\n");
    let engines = match ran.len() {
        0 => "MuJoCo did not run (`--engines rapier,mujoco` judges it the same way).".to_string(),
        n => format!("MuJoCo, judged the same way, in {mujoco} of {n}."),
    };
    let _ = writeln!(
        md,
        "The rimless wheel's landings and gait and the quasi-static tipping law hold Rapier within the claims' bounds in {rapier} of {} metrics; {engines}\n",
        rows.len()
    );
    let header = ["scenario", "against", "metric", "Rapier", "MuJoCo", "bound"];
    let table_rows = rows.iter().map(|r| {
        let show = |x: f64| value(r.metric, x);
        vec![
            r.scenario.clone(),
            r.against.clone(),
            r.metric.name(),
            show(r.rapier),
            match (r.mujoco, r.mujoco_diverged) {
                (_, true) => "DIVERGED".into(),
                (Some(v), false) => show(v),
                (None, false) => "–".into(),
            },
            show(r.bound),
        ]
    });
    table(md, &header, table_rows);
    let _ = writeln!(
        md,
        "![both engines against the closed forms](plots/{CLOSED_FORM_CHART})\n"
    );
}
