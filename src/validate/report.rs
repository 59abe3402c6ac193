//! The validation report: a summary table for the terminal, `report.json`
//! (every number), `report.md` (findings first, then each scenario with
//! its plots) and the same as one page, `report.html` ([`super::html`]).

use super::findings::{self, Findings};
use super::format::{number, value};
use super::{plots, JobOutput, JobRecord, JobReport};
use crate::error::Error;
use crate::output::{write_atomically, Manifest};
use crate::scenario::RunId;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// The verdict table printed at the end of a run.
pub fn summary_table(outputs: &[JobRecord]) -> String {
    let mut out = String::new();
    let w = outputs
        .iter()
        .map(|o| o.report.name.chars().count())
        .max()
        .unwrap_or(0)
        .max(8);
    let _ = writeln!(
        out,
        "{:<w$} {:<30} {:<24} worst metric (value / bound)",
        "scenario", "model vs against", "verdict"
    );
    for o in outputs {
        if let Some(e) = &o.report.error {
            let _ = writeln!(out, "{:<w$} ERROR: {e}", o.report.name);
        }
        for j in &o.report.judgements {
            let worst = j
                .tolerances
                .iter()
                .map(|(m, b)| (m, j.metrics.get(m).copied().unwrap_or(f64::NAN), b))
                .max_by(|a, b| (a.1 / a.2).total_cmp(&(b.1 / b.2)))
                .map(|(m, v, b)| format!("{} {} / {}", m.name(), value(*m, v), value(*m, *b)))
                .unwrap_or_default();
            let _ = writeln!(
                out,
                "{:<w$} {:<30} {:<24} {worst}",
                o.report.name,
                j.label(),
                j.reading(),
            );
        }
    }
    out
}

/// The version of `report.json`'s layout (`docs/report-json.md`): raised
/// whenever a field is renamed, removed or changes its meaning or unit.
pub const REPORT_SCHEMA_VERSION: u32 = 2;

#[derive(Serialize)]
struct ReportJson<'a> {
    schema_version: u32,
    version: &'static str,
    wall_seconds: f64,
    /// Whether the run was interrupted (SIGINT/SIGTERM) before every job ran.
    interrupted: bool,
    /// The jobs that never started, when interrupted.
    not_run: &'a [String],
    findings: &'a Findings,
    scenarios: Vec<&'a super::JobReport>,
}

/// Draws each job's plots into `dir/plots`; returns the jobs' records, each
/// marked `logged` when `logged` and the job had a robot to log.
pub fn draw(dir: &Path, outputs: &[JobOutput], logged: bool) -> Result<Vec<JobRecord>, Error> {
    let plot_dir = dir.join("plots");
    std::fs::create_dir_all(&plot_dir).map_err(|e| Error::io(&plot_dir, e))?;
    outputs
        .iter()
        .map(|o| {
            Ok(JobRecord {
                plots: plots::scenario_plots(&plot_dir, o)?,
                logged: logged && o.robot.is_some(),
                ..o.record()
            })
        })
        .collect()
}

/// Writes the validity maps' plots, then `dir/report.json`, `dir/report.md`
/// and `dir/report.html` last; returns the [`Manifest`] of the run's files: these, the jobs' plots
/// and the logs of the jobs `logged`. An interrupted run's report says
/// INTERRUPTED and lists `not_run`, the jobs that never started.
pub fn write(
    dir: &Path,
    records: &[JobRecord],
    wall_seconds: f64,
    not_run: &[String],
) -> Result<Manifest, Error> {
    let plot_dir = dir.join("plots");
    std::fs::create_dir_all(&plot_dir).map_err(|e| Error::io(&plot_dir, e))?;
    let mut manifest = Manifest::default();
    for r in records {
        for p in &r.plots {
            manifest.add(Path::new("plots").join(p));
        }
        if r.logged {
            manifest.add(Path::new("logs").join(format!("{}.mcap", r.job.stem())));
        }
    }
    let findings = findings::findings(records);
    for m in &findings.maps {
        manifest.add(Path::new("plots").join(plots::validity_map(&plot_dir, m)?));
    }
    if findings.ledger.operating_point.is_some() {
        let chart = plots::ledger_chart(&plot_dir, &findings.ledger.bars())?;
        manifest.add(Path::new("plots").join(chart));
    }
    for b in &findings.boundaries {
        manifest.add(Path::new("plots").join(plots::boundary_plot(&plot_dir, b)?));
    }
    if !findings.turn_ratios.is_empty() {
        let chart = plots::turning_chart(&plot_dir, &findings.turn_ratios)?;
        manifest.add(Path::new("plots").join(chart));
    }
    if !findings.closed_forms.is_empty() {
        let chart = plots::closed_form_chart(&plot_dir, &findings.closed_forms)?;
        manifest.add(Path::new("plots").join(chart));
    }
    let json = ReportJson {
        schema_version: REPORT_SCHEMA_VERSION,
        version: env!("CARGO_PKG_VERSION"),
        wall_seconds,
        interrupted: !not_run.is_empty(),
        not_run,
        findings: &findings,
        scenarios: records.iter().map(|r| &r.report).collect(),
    };
    let text = serde_json::to_string_pretty(&json).expect("reports serialise");
    write_atomically(&dir.join("report.json"), text.as_bytes())?;
    let banner = match not_run.is_empty() {
        true => String::new(),
        false => interrupted_banner(not_run),
    };
    let md = banner.clone() + &markdown(records, &findings, wall_seconds);
    write_atomically(&dir.join("report.md"), md.as_bytes())?;
    let html = super::html::page(records, &findings, wall_seconds, &banner, &plot_dir)?;
    write_atomically(&dir.join("report.html"), html.as_bytes())?;
    manifest.add("report.json");
    manifest.add("report.md");
    manifest.add("report.html");
    Ok(manifest)
}

/// The first lines of an interrupted run's report.
fn interrupted_banner(not_run: &[String]) -> String {
    format!(
        "> **INTERRUPTED**: {} scenario run(s) did not start: {}. The verdicts below are those of the runs that finished.\n\n",
        not_run.len(),
        not_run.join(", ")
    )
}

fn markdown(outputs: &[JobRecord], findings: &Findings, wall: f64) -> String {
    let mut md = header(outputs, wall);
    md.push_str(&findings::markdown(findings));
    let _ = writeln!(md, "## Verdicts\n");
    let _ = writeln!(
        md,
        "| scenario | model | against | verdict | metrics beyond bound |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|");
    for row in verdict_rows(outputs) {
        let link = format!("[{}](#{})", row.scenario, anchor(&row.scenario));
        let _ = match &row.error {
            Some(e) => writeln!(md, "| {link} | – | – | ERROR | {e} |"),
            None if row.expected => writeln!(
                md,
                "| {link} | {} | {} | {} | {} |",
                row.model, row.against, row.reading, row.beyond
            ),
            None => writeln!(
                md,
                "| {link} | {} | {} | **{}** ⚠ | {} |",
                row.model, row.against, row.reading, row.beyond
            ),
        };
    }
    let _ = writeln!(md, "\n## Scenarios\n");
    for o in outputs {
        let _ = writeln!(md, "### {}\n", o.report.name);
        scenario_body(&mut md, o);
    }
    md
}

/// The report's title and the count that matters.
pub(super) fn header(outputs: &[JobRecord], wall: f64) -> String {
    let mut md = String::new();
    let tally = super::tally(outputs);
    let _ = writeln!(md, "# monodrive validation report\n");
    let _ = writeln!(
        md,
        "**{} of {} verdicts not as expected** ({tally}). monodrive {}; {} scenario runs; wall time {wall:.1} s.\n",
        tally.unexpected,
        tally.total(),
        env!("CARGO_PKG_VERSION"),
        outputs.len(),
    );
    let _ = writeln!(
        md,
        "Each claim says which verdict it expects: PASS where a model should agree within its tolerances, FAIL where it is known not to (the thesis' printed formulas failing is a finding, not a bug). So the number that flags a problem is the count of verdicts not as expected.\n"
    );
    md
}

/// One row of the verdict table: a claim's verdict, or a job's error.
pub(super) struct VerdictRow {
    /// The scenario run.
    pub(super) scenario: String,
    pub(super) model: String,
    /// What it is judged against (and where, for an envelope probe).
    pub(super) against: String,
    /// `PASS`, `FAIL`, `INCONCLUSIVE` or `ERROR`.
    pub(super) verdict: &'static str,
    /// The verdict as read ("as expected (PASS)", …).
    pub(super) reading: String,
    /// Whether the verdict is the one the claim expects.
    pub(super) expected: bool,
    /// The metrics beyond their bounds.
    pub(super) beyond: String,
    /// The job's error, when it failed to run.
    pub(super) error: Option<String>,
}

/// Every claim's row, and a row for each job that failed, in run order.
pub(super) fn verdict_rows(outputs: &[JobRecord]) -> Vec<VerdictRow> {
    let mut rows = Vec::new();
    for o in outputs {
        let scenario = o.report.name.clone();
        if let Some(e) = &o.report.error {
            rows.push(VerdictRow {
                scenario: scenario.clone(),
                model: "–".into(),
                against: "–".into(),
                verdict: "ERROR",
                reading: "ERROR".into(),
                expected: false,
                beyond: String::new(),
                error: Some(e.clone()),
            });
        }
        for j in &o.report.judgements {
            rows.push(VerdictRow {
                scenario: scenario.clone(),
                model: j.model.clone(),
                against: j
                    .at
                    .as_ref()
                    .map_or(j.against.clone(), |at| format!("{} (at {at})", j.against)),
                verdict: j.verdict.as_str(),
                reading: j.reading(),
                expected: j.verdict.is_expected(j.expected),
                beyond: j.beyond(value).join("; "),
                error: None,
            });
        }
    }
    rows
}

/// The anchor GitHub gives a heading.
pub(super) fn anchor(name: &str) -> String {
    name.chars()
        .filter_map(|c| match c {
            'a'..='z' | '0'..='9' | '-' | '_' => Some(c),
            'A'..='Z' => Some(c.to_ascii_lowercase()),
            ' ' => Some('-'),
            _ => None,
        })
        .collect()
}

/// A scenario run's section below its heading: what it is, its runs, its
/// claims, its tables and its plots.
pub(super) fn scenario_body(md: &mut String, o: &JobRecord) {
    let r = &o.report;
    let _ = writeln!(md, "{} (`{}`)\n", r.thesis, r.file);
    if !r.note.is_empty() {
        let _ = writeln!(md, "{}\n", r.note);
    }
    if let Some(urdf) = &o.job.scenario.urdf {
        let _ = writeln!(
            md,
            "Robot: the URDF file `{urdf}` (relative to the scenario file).\n"
        );
    }
    if let Some(e) = &r.error {
        let _ = writeln!(md, "**Error:** {e}\n");
        return;
    }
    runs_table(md, r);
    judgements(md, r);
    ranges_table(md, r);
    points_table(md, r);
    folded_plots(md, &o.plots);
}

/// Each run's outcome, path, heading change, radius, end pose, energy books,
/// drift, slip and wall time.
fn runs_table(md: &mut String, r: &JobReport) {
    if r.runs.is_empty() {
        return;
    }
    let _ = writeln!(
        md,
        "| run | outcome | simulated [s] | path [m] | Δθ [rad] | R = Δs/Δθ [m] | end (x, y, θ) | energy in / Δ(T+V) / dissipated [J] | drift | slip max / mean [m/s] | wall [s] |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|---|");
    for run in &r.runs {
        let outcome = match &run.outcome {
            crate::run::Outcome::Finished => "finished".to_string(),
            crate::run::Outcome::Diverged { time, message } => {
                format!("DIVERGED at {time:.3} s: {message}")
            }
        };
        let f = run.figures.as_ref();
        let _ = writeln!(
            md,
            "| {} | {outcome} | {:.2} | {} | {} | {} | {} | {} | {} | {} | {:.2} |",
            run.run,
            run.simulated,
            f.map_or("–".into(), |f| number(f.path_length)),
            f.map_or("–".into(), |f| number(f.heading_change)),
            f.and_then(|f| f.turning_radius).map_or("–".into(), number),
            run.final_pose.map_or("–".into(), |p| format!(
                "({}, {}, {})",
                number(p.x),
                number(p.y),
                number(p.theta)
            )),
            run.energy.map_or("–".into(), |e| format!(
                "{} / {} / {}",
                number(e.motor_work + e.carriage_work + e.push_work),
                number(e.energy_change),
                number(e.dissipated)
            )),
            number(run.constraint_drift),
            run.slip.map_or("–".into(), |(m, a)| format!(
                "{} / {}",
                number(m),
                number(a)
            )),
            run.wall_seconds
        );
    }
    md.push('\n');
}

/// Each claim's verdict and its metrics against their bounds (with the
/// ensemble's spread where there is one).
fn judgements(md: &mut String, r: &JobReport) {
    for j in &r.judgements {
        let _ = writeln!(
            md,
            "**{} vs {}**: {} (expected {:?}){}\n",
            j.model,
            j.against,
            j.verdict.as_str(),
            j.expected,
            if j.why.is_empty() {
                String::new()
            } else {
                format!(" — {}", j.why)
            }
        );
        if let Some(k) = j.spread.values().next().map(|s| s.phases) {
            let _ = writeln!(
                md,
                "Over {k} start phases: each value is the mean ± its standard error [min … max].\n"
            );
        }
        let _ = writeln!(md, "| metric | value | bound |\n|---|---|---|");
        for (m, v) in &j.metrics {
            let show = |x: f64| value(*m, x);
            let bound = j.tolerances.get(m).map_or(String::new(), |b| show(*b));
            let shown = j.spread.get(m).map_or(show(*v), |s| {
                format!(
                    "{} ± {} [{} … {}]",
                    show(s.mean),
                    show(s.standard_error),
                    show(s.min),
                    show(s.max)
                )
            });
            let _ = writeln!(md, "| {} | {shown} | {bound} |", m.name());
        }
        md.push('\n');
    }
}

/// A kinetostatic job's thesis ranges against the exact model's.
fn ranges_table(md: &mut String, r: &JobReport) {
    if !r.ranges.is_empty() {
        let _ = writeln!(
            md,
            "| thesis range | d [m] | thesis | exact model |\n|---|---|---|---|"
        );
        for g in &r.ranges {
            let _ = writeln!(
                md,
                "| {:?} | {:?} | {:.6} … {:.6} | {:.6} … {:.6} |",
                g.quantity, g.d, g.thesis.0, g.thesis.1, g.model.0, g.model.1
            );
        }
        md.push('\n');
    }
}

/// A kinetostatic job's measured points beside each model's.
fn points_table(md: &mut String, r: &JobReport) {
    if let Some(points) = r.points.get(&RunId::Multibody.name()) {
        let _ = writeln!(md, "| d | γ | multibody r1 | r2 | h | two_feet r1 | r2 | exact r1 | r2 | derived r1 | r2 |");
        let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|---|");
        let col = |name: &str, i: usize| r.points.get(name).and_then(|p| p.get(i)).copied();
        for (i, p) in points.iter().enumerate() {
            let pair = |name: &str| {
                col(name, i).map_or("– | –".into(), |q| {
                    format!("{} | {}", number(q.r1), number(q.r2))
                })
            };
            let _ = writeln!(
                md,
                "| {:.3} | {:.3} | {} | {} | {} | {} | {} | {} |",
                p.d,
                p.gamma,
                number(p.r1),
                number(p.r2),
                number(p.height),
                pair(&RunId::TWO_FEET.name()),
                pair(&RunId::EXACT.name()),
                pair(&RunId::DERIVED.name())
            );
        }
        md.push('\n');
    }
}

/// The job's plots, folded.
fn folded_plots(md: &mut String, plots: &[String]) {
    // Folded: the report reads as its findings and tables, and each
    // scenario's plots open where a reader wants them.
    if !plots.is_empty() {
        let _ = writeln!(md, "<details><summary>{} plots</summary>\n", plots.len());
        for p in plots {
            let _ = writeln!(md, "![{p}](plots/{p})\n");
        }
        let _ = writeln!(md, "</details>\n");
    }
}
