//! The report's opening: what the runs show — which reduced variant the
//! multibody supports and by how much, and where the simplification stops
//! holding (validity maps over motor speed × d and over feet per wheel).
//! Every row names the scenario and metric it rests on.

use super::compare::{Judgement, Verdict};
use super::format::{percent, table, value};
use super::{JobRecord, Kind};
use crate::reduced::Variant;
use crate::scenario::{Metric, RunId};
use serde::Serialize;
use std::fmt::Write as _;

/// The file of the turning chart ([`super::plots::turning_chart`]) in `plots/`.
pub const TURNING_CHART: &str = "turning.svg";
/// One row: a model's error against the multibody next to the other's.
#[derive(Debug, Clone, Serialize)]
pub struct Finding {
    /// The scenario (job) it rests on.
    pub scenario: String,
    /// The metric.
    pub metric: Metric,
    /// `derived`'s value.
    pub derived: f64,
    /// `as_printed`'s value.
    pub as_printed: f64,
    /// `derived`'s verdict and `as_printed`'s.
    pub verdicts: (Verdict, Verdict),
}

/// A map of `derived`'s error against the multibody over two axes of a
/// scenario's `[grid]`, the grid's other axes held at `fixed`.
#[derive(Debug, Clone, Serialize)]
pub struct ValidityMap {
    /// The scenario whose grid fills it.
    pub scenario: String,
    /// The metric in the cells.
    pub metric: Metric,
    /// Row axis and values.
    pub rows: (String, Vec<f64>),
    /// Column axis and values.
    pub columns: (String, Vec<f64>),
    /// The grid's other axes and the values this map holds them at.
    pub fixed: Vec<(String, f64)>,
    /// cells\[row\]\[column\]: (value, verdict) where a case ran.
    pub cells: Vec<Vec<Option<(f64, Verdict)>>>,
    /// The claim's tolerance on the metric, where the cases give one.
    pub tolerance: Option<f64>,
    /// reference_limited\[row\]\[column\]: whether the two engines (with
    /// `--engines rapier,mujoco`) differ there by more than a third of the
    /// tolerance, so the reference is not sure enough to judge the claim.
    #[serde(default)]
    pub reference_limited: Vec<Vec<bool>>,
}

impl ValidityMap {
    /// Whether cell (row, column) is reference-limited.
    pub fn is_reference_limited(&self, row: usize, column: usize) -> bool {
        self.reference_limited
            .get(row)
            .and_then(|r| r.get(column))
            .copied()
            .unwrap_or(false)
    }

    /// A file name stem: `map-<scenario>-<rows>-<columns>[-<axis>-<value>…]`.
    pub fn stem(&self) -> String {
        let mut parts = vec![
            "map".to_string(),
            self.scenario.clone(),
            self.rows.0.clone(),
            self.columns.0.clone(),
        ];
        for (axis, value) in &self.fixed {
            parts.push(format!("{axis}-{value}"));
        }
        crate::scenario::file_stem(&parts.join("-"))
    }
}

/// A chapter 5 plan driven open loop on the multibody (`validate --full`).
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct PlanFinding {
    /// The scenario (job).
    pub scenario: String,
    /// How far the multibody ends from the plan's end, driven by derived's d(t) \[m\].
    pub multibody_miss: f64,
    /// Its heading there against the plan's \[rad\].
    pub multibody_heading_error: f64,
    /// How far `derived` itself ends from the plan on the real (ramped) d(t) \[m\].
    pub derived_miss: Option<f64>,
    /// How far the multibody ends from calibrated's plan, driven by its d(t) \[m\].
    pub calibrated_plan_miss: Option<f64>,
    /// Its heading there against that plan's \[rad\].
    pub calibrated_plan_heading_error: Option<f64>,
    /// How far the multibody ends from calibrated's plan under closed loop
    /// (`multibody/tracking`) \[m\].
    pub closed_loop_miss: Option<f64>,
    /// Its heading there against that plan's \[rad\].
    pub closed_loop_heading_error: Option<f64>,
    /// The claim's verdict.
    pub verdict: Verdict,
}

/// derived's and calibrated's error against the multibody in one comparison
/// (`validate --full`): calibrated has derived's equations on fitted radii, so
/// what it removes of derived's error was in the parameters, and what stays is
/// in the structure.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct ParameterFinding {
    /// The scenario (job).
    pub scenario: String,
    /// The metric.
    pub metric: Metric,
    /// derived's value.
    pub derived: f64,
    /// calibrated's value.
    pub calibrated: f64,
}

/// derived's error against each multibody engine beside the engines' own
/// difference, on the first bound of derived's claim (`--engines rapier,mujoco`).
#[derive(Debug, Clone, Serialize)]
pub struct EngineFinding {
    /// The scenario (job).
    pub scenario: String,
    /// The metric.
    pub metric: Metric,
    /// derived against Rapier, the multibody the verdicts use.
    pub against_rapier: f64,
    /// derived against MuJoCo.
    pub against_mujoco: f64,
    /// MuJoCo against Rapier.
    pub between_engines: f64,
}

/// Everything the opening says.
#[derive(Debug, Clone, Serialize)]
pub struct Findings {
    /// Per scenario: the headline metric of both variants against the multibody.
    pub variants: Vec<Finding>,
    /// In how many rows `derived` is closer to the multibody than `as_printed`.
    pub derived_closer: (usize, usize),
    /// Median of as_printed / derived over the rows.
    pub median_ratio: f64,
    /// Error over each pair of axes of each scenario's `[grid]`.
    pub maps: Vec<ValidityMap>,
    /// Every `derived` claim against the multibody that failed: (scenario, metrics beyond bound).
    pub derived_failures: Vec<(String, Vec<String>)>,
    /// The multibody's heading change over `derived`'s, per constant-d run that turns.
    pub turn_ratios: Vec<(String, f64)>,
    /// The chapter 5 plans the multibody drove (`validate --full`).
    pub plans: Vec<PlanFinding>,
    /// derived against both engines (`--engines rapier,mujoco`).
    pub engines: Vec<EngineFinding>,
    /// derived's error beside calibrated's (`validate --full`).
    pub parameters: Vec<ParameterFinding>,
    /// Each envelope's bisected boundary.
    pub boundaries: Vec<super::envelope::BoundaryFinding>,
    /// The assumption ledger.
    pub ledger: super::ledger::LedgerFinding,
    /// Both engines against the closed forms (the rimless wheel, tipping).
    pub closed_forms: Vec<super::closed_forms::ClosedFormFinding>,
}

/// The judgement of `model` against the multibody.
fn judgement<'a>(o: &'a JobRecord, model: &str) -> Option<&'a Judgement> {
    judgement_against(o, model, &RunId::Multibody.name())
}

/// The judgement of `model` against `against`.
fn judgement_against<'a>(o: &'a JobRecord, model: &str, against: &str) -> Option<&'a Judgement> {
    o.report
        .judgements
        .iter()
        .find(|j| j.model == model && j.against == against)
}

/// The headline metric of a scenario kind.
fn headline(o: &JobRecord) -> Vec<Metric> {
    if o.report.kind == Kind::Kinetostatic {
        vec![Metric::R1Max, Metric::R2Max]
    } else {
        vec![Metric::HeadingRateRelative, Metric::PositionFinalRelative]
    }
}

/// Computes the findings from the outputs.
pub fn findings(outputs: &[JobRecord]) -> Findings {
    let mut variants = Vec::new();
    for o in outputs {
        let (Some(d), Some(p)) = (
            judgement(o, &RunId::DERIVED.name()),
            judgement(o, &RunId::AS_PRINTED.name()),
        ) else {
            continue;
        };
        for metric in headline(o) {
            let (Some(&dv), Some(&pv)) = (d.metrics.get(&metric), p.metrics.get(&metric)) else {
                continue;
            };
            if dv.is_nan() || pv.is_nan() {
                continue;
            }
            variants.push(Finding {
                scenario: o.report.name.clone(),
                metric,
                derived: dv,
                as_printed: pv,
                verdicts: (d.verdict, p.verdict),
            });
        }
    }
    let closer = variants.iter().filter(|f| f.derived < f.as_printed).count();
    let median_ratio = median(
        variants
            .iter()
            .filter(|f| f.derived > 0.0)
            .map(|f| f.as_printed / f.derived)
            .collect(),
    );
    let derived_failures = outputs
        .iter()
        .filter_map(|o| {
            let j = judgement(o, &RunId::DERIVED.name()).filter(|j| j.verdict == Verdict::Fail)?;
            let beyond = j.beyond(value);
            Some((o.report.name.clone(), beyond))
        })
        .collect();
    let turn_ratios: Vec<(String, f64)> = outputs
        .iter()
        .filter_map(|o| Some((o.report.name.clone(), o.report.turn_ratio?)))
        .collect();
    let boundaries = super::envelope::boundaries(outputs);
    Findings {
        plans: plans(outputs),
        engines: engines(outputs),
        parameters: parameters(outputs),
        derived_failures,
        turn_ratios,
        derived_closer: (closer, variants.len()),
        median_ratio,
        variants,
        maps: maps(outputs),
        ledger: super::ledger::finding(outputs, edge_ledger(&boundaries)),
        boundaries,
        closed_forms: super::closed_forms::closed_forms(outputs),
    }
}

/// Per job with MuJoCo: derived's first bounded metric against both engines,
/// and the engines' difference in it.
fn engines(outputs: &[JobRecord]) -> Vec<EngineFinding> {
    let mujoco = crate::scenario::MUJOCO;
    outputs
        .iter()
        .filter_map(|o| {
            let rapier = judgement(o, &RunId::DERIVED.name())?;
            let metric = *rapier.tolerances.keys().next()?;
            let value = |j: &Judgement| j.metrics.get(&metric).copied();
            Some(EngineFinding {
                scenario: o.report.name.clone(),
                metric,
                against_rapier: value(rapier)?,
                against_mujoco: value(judgement_against(o, &RunId::DERIVED.name(), mujoco)?)?,
                between_engines: value(judgement_against(o, mujoco, &RunId::Multibody.name())?)?,
            })
        })
        .collect()
}

fn hold_d(o: &JobRecord) -> Option<f64> {
    o.job.scenario.dynamic.as_ref()?.held_d()
}

/// Per job judged with both: the headline metric of derived and of calibrated
/// against the multibody.
fn parameters(outputs: &[JobRecord]) -> Vec<ParameterFinding> {
    let mut rows = Vec::new();
    for o in outputs {
        let (Some(d), Some(c)) = (
            judgement(o, &RunId::DERIVED.name()),
            judgement(o, &RunId::CALIBRATED.name()),
        ) else {
            continue;
        };
        for metric in headline(o) {
            if let (Some(&dv), Some(&cv)) = (d.metrics.get(&metric), c.metrics.get(&metric)) {
                rows.push(ParameterFinding {
                    scenario: o.report.name.clone(),
                    metric,
                    derived: dv,
                    calibrated: cv,
                });
            }
        }
    }
    rows
}

/// The goal misses of the plans driven on the multibody: its judgement
/// against `derived/perfect`, with `derived`'s own.
fn plans(outputs: &[JobRecord]) -> Vec<PlanFinding> {
    let metric = |j: Option<&Judgement>, m: Metric| j.and_then(|j| j.metrics.get(&m).copied());
    outputs
        .iter()
        .filter_map(|o| {
            let mb =
                judgement_against(o, &RunId::Multibody.name(), &RunId::DERIVED_PERFECT.name())?;
            let calibrated = judgement_against(
                o,
                &RunId::MultibodyOn(Variant::Calibrated).name(),
                &RunId::CALIBRATED_PERFECT.name(),
            );
            let tracking = judgement_against(
                o,
                &RunId::Tracking(None).name(),
                &RunId::CALIBRATED_PERFECT.name(),
            );
            Some(PlanFinding {
                scenario: o.report.name.clone(),
                multibody_miss: *mb.metrics.get(&Metric::GoalMiss)?,
                multibody_heading_error: *mb.metrics.get(&Metric::GoalHeading)?,
                derived_miss: metric(
                    judgement_against(o, &RunId::DERIVED.name(), &RunId::DERIVED_PERFECT.name()),
                    Metric::GoalMiss,
                ),
                calibrated_plan_miss: metric(calibrated, Metric::GoalMiss),
                calibrated_plan_heading_error: metric(calibrated, Metric::GoalHeading),
                closed_loop_miss: metric(tracking, Metric::GoalMiss),
                closed_loop_heading_error: metric(tracking, Metric::GoalHeading),
                verdict: mb.verdict,
            })
        })
        .collect()
}

/// Every validity map: per gridded scenario, per pair of its axes (rows
/// before columns in the grid's order), per combination of its other axes.
fn maps(outputs: &[JobRecord]) -> Vec<ValidityMap> {
    let mut scenarios: Vec<&str> = Vec::new();
    for o in outputs.iter().filter(|o| o.job.grid.len() >= 2) {
        if !scenarios.contains(&o.job.scenario.name.as_str()) {
            scenarios.push(&o.job.scenario.name);
        }
    }
    let mut maps = Vec::new();
    for scenario in scenarios {
        let cases: Vec<&JobRecord> = outputs
            .iter()
            .filter(|o| o.job.scenario.name == scenario && o.job.grid.len() >= 2)
            .collect();
        let axes: Vec<&str> = cases[0].job.grid.iter().map(|(a, _)| a.as_str()).collect();
        for r in 0..axes.len() {
            for c in r + 1..axes.len() {
                let others = |o: &JobRecord| -> Vec<(String, f64)> {
                    let g = &o.job.grid;
                    (0..g.len())
                        .filter(|&k| k != r && k != c)
                        .map(|k| g[k].clone())
                        .collect()
                };
                let mut fixings: Vec<Vec<(String, f64)>> = Vec::new();
                for o in &cases {
                    if !fixings.contains(&others(o)) {
                        fixings.push(others(o));
                    }
                }
                for fixed in fixings {
                    let slice: Vec<&JobRecord> = cases
                        .iter()
                        .copied()
                        .filter(|o| others(o) == fixed)
                        .collect();
                    maps.extend(map(&slice, scenario, (r, c), fixed));
                }
            }
        }
    }
    maps
}

/// The map of `cases` over grid axes `(rows, columns)`.
fn map(
    cases: &[&JobRecord],
    scenario: &str,
    (r, c): (usize, usize),
    fixed: Vec<(String, f64)>,
) -> Option<ValidityMap> {
    let metric = Metric::HeadingRateRelative;
    let values: Vec<(f64, f64, f64, Verdict)> = cases
        .iter()
        .filter_map(|o| {
            let j = judgement(o, &RunId::DERIVED.name())?;
            let value = if hold_d(o) == Some(0.0) {
                *j.metrics.get(&Metric::PositionFinalRelative)?
            } else {
                *j.metrics.get(&metric)?
            };
            Some((o.job.grid[r].1, o.job.grid[c].1, value, j.verdict))
        })
        .collect();
    if values.is_empty() {
        return None;
    }
    let axis = |k: usize| {
        let mut v: Vec<f64> = cases.iter().map(|o| o.job.grid[k].1).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        (cases[0].job.grid[k].0.clone(), v)
    };
    let (rows, columns) = (axis(r), axis(c));
    let cells = over_cells(&rows.1, &columns.1, |rv, cv| {
        values
            .iter()
            .find(|x| x.0 == rv && x.1 == cv)
            .map(|x| (x.2, x.3))
    });
    let tolerance = cases.iter().find_map(|o| {
        judgement(o, &RunId::DERIVED.name())?
            .tolerances
            .get(&metric)
            .copied()
    });
    let limited = |o: &JobRecord| -> bool {
        let between = judgement_against(o, crate::scenario::MUJOCO, &RunId::Multibody.name());
        match (between.and_then(|j| j.metrics.get(&metric)), tolerance) {
            (Some(v), Some(t)) => v.abs() > t / 3.0,
            _ => false,
        }
    };
    let reference_limited = over_cells(&rows.1, &columns.1, |rv, cv| {
        cases
            .iter()
            .find(|o| o.job.grid[r].1 == rv && o.job.grid[c].1 == cv)
            .is_some_and(|o| limited(o))
    });
    Some(ValidityMap {
        scenario: scenario.to_string(),
        metric,
        rows,
        columns,
        fixed,
        cells,
        tolerance,
        reference_limited,
    })
}

/// `cell(row value, column value)` for every cell of a map, row by row.
fn over_cells<T>(rows: &[f64], columns: &[f64], cell: impl Fn(f64, f64) -> T) -> Vec<Vec<T>> {
    rows.iter()
        .map(|&rv| columns.iter().map(|&cv| cell(rv, cv)).collect())
        .collect()
}

/// The findings as the report's first section.
pub fn markdown(f: &Findings) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "## Findings\n");
    super::ledger::markdown(&mut md, &f.ledger);
    variants_markdown(&mut md, f);
    if !f.turn_ratios.is_empty() {
        let less = f.turn_ratios.iter().filter(|r| r.1 < 1.0).count();
        let list: Vec<String> = f
            .turn_ratios
            .iter()
            .map(|(s, r)| format!("{s} {:.0} %", 100.0 * r))
            .collect();
        let _ = writeln!(
            md,
            "**Turning**: the multibody turns less than `derived` predicts in {less} of the {} constant-d runs that turn; its heading change over its window, as a share of `derived`'s: {}.\n",
            f.turn_ratios.len(),
            list.join(", ")
        );
        let _ = writeln!(md, "![turning](plots/{TURNING_CHART})\n");
    }
    super::envelope::markdown(&mut md, &f.boundaries);
    if !f.derived_failures.is_empty() {
        let _ = writeln!(md, "**Where `derived` leaves its tolerance against the multibody** (each expected, a finding):\n");
        for (scenario, beyond) in &f.derived_failures {
            let _ = writeln!(md, "- {scenario}: {}", beyond.join("; "));
        }
        md.push('\n');
    }
    plans_markdown(&mut md, &f.plans);
    engines_markdown(&mut md, &f.engines);
    super::closed_forms::markdown(&mut md, &f.closed_forms);
    parameters_markdown(&mut md, &f.parameters);
    for m in &f.maps {
        map_markdown(&mut md, m);
    }
    md
}

/// The median of the finite values.
fn median(mut v: Vec<f64>) -> f64 {
    v.retain(|x| x.is_finite());
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

/// Which reduced variant the multibody supports, with the rows it rests on;
/// nothing when no scenario judged both against the multibody.
fn variants_markdown(md: &mut String, f: &Findings) {
    let (closer, of) = f.derived_closer;
    if of == 0 {
        return;
    }
    let _ = writeln!(
        md,
        "The multibody supports **`derived`**: its error is the smaller of the two variants' in {closer} of {of} comparisons, by a median factor of {:.1} (as_printed / derived).\n",
        f.median_ratio
    );
    let header = [
        "scenario",
        "metric (against the multibody)",
        "derived",
        "as_printed",
        "verdicts (derived, as_printed)",
    ];
    let rows = f.variants.iter().map(|r| {
        let verdicts = format!("{}, {}", r.verdicts.0.as_str(), r.verdicts.1.as_str());
        let (derived, printed) = (value(r.metric, r.derived), value(r.metric, r.as_printed));
        vec![
            r.scenario.clone(),
            r.metric.name(),
            derived,
            printed,
            verdicts,
        ]
    });
    table(md, &header, rows);
}

fn engines_markdown(md: &mut String, rows: &[EngineFinding]) {
    if rows.is_empty() {
        let _ = writeln!(md, "**A second engine**: not run; `--engines rapier,mujoco` runs MuJoCo on the same URDF and drive beside Rapier.\n");
        return;
    }
    let closer = rows
        .iter()
        .filter(|r| r.against_mujoco < r.against_rapier)
        .count();
    let med = |f: fn(&EngineFinding) -> f64| median(rows.iter().map(f).collect());
    let (rapier, mujoco) = (med(|r| r.against_rapier), med(|r| r.against_mujoco));
    let engines = med(|r| r.between_engines);
    let _ = writeln!(md, "### derived against two multibody engines\n");
    let _ = writeln!(
        md,
        "MuJoCo ran the same URDF and drive beside Rapier (its claims are reported, not held to a verdict). derived is closer to MuJoCo than to Rapier in {closer} of {} comparisons. Medians: derived is {} off Rapier and {} off MuJoCo, and the engines are {} apart, {} derived's error against the reference the verdicts use.\n",
        rows.len(),
        percent(rapier),
        percent(mujoco),
        percent(engines),
        if engines < rapier { "less than" } else { "as much as or more than" },
    );
    let header = [
        "scenario",
        "metric",
        "derived vs Rapier",
        "derived vs MuJoCo",
        "MuJoCo vs Rapier",
    ];
    let rows = rows.iter().map(|r| {
        let show = |x: f64| value(r.metric, x);
        vec![
            r.scenario.clone(),
            r.metric.name(),
            show(r.against_rapier),
            show(r.against_mujoco),
            show(r.between_engines),
        ]
    });
    table(md, &header, rows);
}

fn parameters_markdown(md: &mut String, rows: &[ParameterFinding]) {
    if rows.is_empty() {
        return;
    }
    let removed = median(
        rows.iter()
            .filter(|r| r.derived > 0.0 && r.derived.is_finite() && r.calibrated.is_finite())
            .map(|r| 1.0 - r.calibrated / r.derived)
            .collect(),
    );
    let _ = writeln!(md, "### derived's error: its parameters or its structure\n");
    let _ = writeln!(md, "`calibrated` is derived's equations on radii fitted to the multibody (`monodrive calibrate`, at each job's motor speed). What it removes of derived's error was in derived's parameters; what stays is in its structure. In the median comparison it removes {}.\n", percent(removed));
    let header = [
        "scenario",
        "metric (against the multibody)",
        "derived",
        "calibrated",
    ];
    let rows = rows.iter().map(|r| {
        let (derived, calibrated) = (value(r.metric, r.derived), value(r.metric, r.calibrated));
        vec![r.scenario.clone(), r.metric.name(), derived, calibrated]
    });
    table(md, &header, rows);
}

fn plans_markdown(md: &mut String, plans: &[PlanFinding]) {
    if plans.is_empty() {
        let _ = writeln!(md, "**Plans on the multibody**: not run; `validate --full` drives chapter 5's plans on the multibody.\n");
        return;
    }
    let _ = writeln!(md, "### Chapter 5's plans driven on the multibody\n");
    let _ = writeln!(md, "Each plan's d(t) (thesis 5.2), from `derived` and from `calibrated` (derived's equations on radii fitted to the multibody), driven open loop on the multibody to the plan's end; and closed loop, the carriage set from the pose's error to the commands' path on the calibrated radius (`multibody/tracking`, `src/tracking.rs`) until the robot passes the path's end. Each goal is the end of its plan (the variant on perfect steps); a miss is between the two runs' ends.\n");
    let header = [
        "scenario",
        "multibody goal miss, derived's plan",
        "heading error",
        "calibrated's plan",
        "heading error",
        "closed loop",
        "heading error",
        "derived's own miss (real ramps)",
        "verdict (derived's plan)",
    ];
    let mm = |m: Option<f64>| m.map_or("–".into(), |m| format!("{:.0} mm", 1000.0 * m));
    let mrad = |m: Option<f64>| m.map_or("–".into(), |m| format!("{:.0} mrad", 1000.0 * m));
    let rows = plans.iter().map(|p| {
        vec![
            p.scenario.clone(),
            mm(Some(p.multibody_miss)),
            mrad(Some(p.multibody_heading_error)),
            mm(p.calibrated_plan_miss),
            mrad(p.calibrated_plan_heading_error),
            mm(p.closed_loop_miss),
            mrad(p.closed_loop_heading_error),
            mm(p.derived_miss),
            p.verdict.as_str().to_string(),
        ]
    });
    table(md, &header, rows);
}

fn map_markdown(md: &mut String, m: &ValidityMap) {
    let (rows, columns) = (axis_label(&m.rows.0), axis_label(&m.columns.0));
    let fixed: Vec<String> = m.fixed.iter().map(|(a, v)| format!("{a} = {v}")).collect();
    let _ = writeln!(
        md,
        "### Validity map: `derived` against the multibody over {rows} × {columns} (`{}`{}{})\n",
        m.scenario,
        if fixed.is_empty() { "" } else { ", " },
        fixed.join(", ")
    );
    let _ = writeln!(md, "![{}](plots/{}.svg)\n", m.stem(), m.stem());
    let _ = writeln!(
        md,
        "Cells: {} (position_final_relative where d = 0, the path being straight), with the case's verdict; the chart's contours, interpolated between the cells' centres, mark 5 %, 10 %{} of error.\n",
        m.metric.name(),
        m.tolerance.map_or(String::new(), |t| format!(" and the claim's tolerance {}", percent(t)))
    );
    let _ = write!(md, "| {rows} \\ {columns} |");
    for c in &m.columns.1 {
        let _ = write!(md, " {c} |");
    }
    let _ = writeln!(md, "\n|---|{}", "---|".repeat(m.columns.1.len()));
    for (i, (r, row)) in m.rows.1.iter().zip(&m.cells).enumerate() {
        let _ = write!(md, "| {r} |");
        for (j, cell) in row.iter().enumerate() {
            let mark = if m.is_reference_limited(i, j) {
                " ‡"
            } else {
                ""
            };
            let _ = match cell {
                Some((v, verdict)) => write!(md, " {} {}{mark} |", percent(*v), verdict.as_str()),
                None => write!(md, " – |"),
            };
        }
        md.push('\n');
    }
    if m.reference_limited.iter().flatten().any(|&l| l) {
        let _ = writeln!(
            md,
            "\n‡ reference-limited: Rapier and MuJoCo differ there by more than a third of the claim's tolerance (`--engines rapier,mujoco`), so the verdict rests on which engine is right (docs/convergence.md: on the slow walk, Rapier's stance)."
        );
    }
    let first = |verdict: Verdict| {
        m.rows
            .1
            .iter()
            .zip(&m.cells)
            .find(|(_, row)| row.iter().flatten().any(|c| c.1 == verdict))
            .map(|(r, _)| r.to_string())
    };
    let _ = writeln!(
        md,
        "\n{} {}\n",
        match first(Verdict::Fail) {
            Some(r) => format!("`derived` leaves its tolerance from {rows} = {r} on."),
            None => "`derived` is within its tolerance over the whole map, so its boundary lies beyond the map's range: see the bisected boundaries above and the scenario's note for where the claim fails.".into(),
        },
        match first(Verdict::Diverged) {
            Some(r) => format!(
                "The multibody itself diverges from {rows} = {r} on, so the map ends there: beyond it the harness cannot judge the reduced model."
            ),
            None => String::new(),
        }
    );
}

/// An axis as a reader reads it: its symbol and unit.
pub fn axis_label(axis: &str) -> String {
    match axis {
        "d" => "d [m]".into(),
        "alpha_rate" => "α_d slope [rad/s]".into(),
        "feet" => "feet per wheel".into(),
        "dt" | "duration" | "multibody_duration" => format!("{axis} [s]"),
        _ => match crate::params::Params::SPECS.iter().find(|s| s.name == axis) {
            Some(spec) if !spec.unit.is_empty() && spec.unit != "-" => {
                format!("{axis} [{}]", spec.unit)
            }
            _ => axis.to_string(),
        },
    }
}

/// The ledger at the first boundary's far probe (the last that passes):
/// (scenario, `axis = value`, ledger).
fn edge_ledger(
    boundaries: &[super::envelope::BoundaryFinding],
) -> Option<(String, String, super::ledger::Ledger)> {
    boundaries.iter().find_map(|b| {
        let (_, far) = b.envelope.sides[0].boundary.pass_edge?;
        let probe = b.envelope.probe(far)?;
        let at = format!("{} = {}", b.envelope.axis, super::format::number(far));
        Some((b.scenario.clone(), at, probe.ledger.clone()?))
    })
}
