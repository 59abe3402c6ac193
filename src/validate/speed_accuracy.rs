//! The multibody's speed–accuracy study, which chose the default solver
//! settings: one dynamic scenario's
//! multibody run at a grid of solver settings (time step, substeps, PGS
//! iterations), each timed and compared with a reference run at the finest
//! setting that stays stable. The defaults in [`Settings`] are chosen from it.
//!
//! Runs are sequential, so each has a core to itself and its wall time means
//! what it says.

use super::compare::trajectory_metrics;
use super::plots;
use crate::error::Error;
use crate::multibody::{EnergyAudit, Settings};
use crate::run::{run_dynamic, Outcome, Trajectory};
use crate::scenario::{DynamicSpec, Job, Metric, RunId};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// One setting of the multibody's solver.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SolverPoint {
    /// Time step \[s\].
    pub dt: f64,
    /// Substeps per time step.
    pub substeps: usize,
    /// PGS iterations per substep.
    pub pgs_iterations: usize,
}

impl SolverPoint {
    /// The setting [`Settings::default`] holds.
    pub fn default_settings() -> Self {
        let s = Settings::default();
        Self {
            dt: s.dt,
            substeps: s.solver_iterations,
            pgs_iterations: s.pgs_iterations(),
        }
    }

    /// The substep length dt/substeps \[s\].
    pub fn substep(&self) -> f64 {
        self.dt / self.substeps as f64
    }

    /// "dt 1 ms × 2 substeps × 4 PGS".
    pub fn label(&self) -> String {
        format!(
            "dt {} ms × {} substeps × {} PGS",
            self.dt * 1e3,
            self.substeps,
            self.pgs_iterations
        )
    }
}

/// The PGS iterations a study of `job` starts from: the scenario's own, or
/// [`Settings::DEFAULT_PGS_ITERATIONS`].
pub fn base_pgs(job: &Job) -> usize {
    let pinned = job.scenario.dynamic.as_ref().and_then(|d| d.pgs_iterations);
    pinned.unwrap_or(Settings::DEFAULT_PGS_ITERATIONS)
}

/// The reference at `pgs` iterations: dt 0.25 ms × 2 substeps, the shortest
/// substep (125 µs) that stays stable on the default robot. 62.5 µs substeps
/// blow up within 0.12 s (measured), so finer is not finer.
pub fn reference(pgs: usize) -> SolverPoint {
    SolverPoint {
        dt: 0.25e-3,
        substeps: 2,
        pgs_iterations: pgs,
    }
}

/// The noise floor: the reference with twice its PGS iterations, a change that
/// should not matter. What it moves is how far the walk on discrete feet
/// amplifies any perturbation (which foot lands when), not a solver error.
pub fn noise_floor(pgs: usize) -> SolverPoint {
    reference(2 * pgs)
}

/// The settings a study of `job` sweeps: the noise floor, dt × substeps at
/// the base PGS iterations ([`base_pgs`]), and the PGS iterations 1, 2 and 8
/// at the default dt and substeps.
pub fn grid(job: &Job) -> Vec<SolverPoint> {
    let pgs = base_pgs(job);
    let mut points = vec![noise_floor(pgs)];
    for dt in [0.5e-3, 1e-3, 2e-3, 2.5e-3, 5e-3] {
        for substeps in [1, 2, 4] {
            points.push(SolverPoint {
                dt,
                substeps,
                pgs_iterations: pgs,
            });
        }
    }
    let default = SolverPoint::default_settings();
    for pgs_iterations in [1, 2, 8] {
        let point = SolverPoint {
            pgs_iterations,
            ..default
        };
        if !points.contains(&point) {
            points.push(point);
        }
    }
    points
}

/// The metrics each run is judged by against the reference, with their
/// column in the report, which gives them in thousandths (mm, mrad).
pub const METRICS: [(Metric, &str); 5] = [
    (Metric::PositionRms, "position RMS [mm]"),
    (Metric::PositionFinal, "final position [mm]"),
    (Metric::HeadingRms, "heading RMS [mrad]"),
    (Metric::R1Rms, "r1 RMS [mm]"),
    (Metric::R2Rms, "r2 RMS [mm]"),
];

/// One run of the study.
#[derive(Debug, Clone, Serialize)]
pub struct StudyRow {
    /// Its solver setting.
    pub point: SolverPoint,
    /// How it ended.
    pub outcome: Outcome,
    /// Wall time \[s\].
    pub wall_seconds: f64,
    /// Simulated time \[s\].
    pub simulated_seconds: f64,
    /// Simulated seconds per wall second.
    pub realtime_factor: f64,
    /// Time steps per wall second.
    pub steps_per_second: f64,
    /// [`METRICS`] against the reference (empty for the reference itself).
    pub errors: BTreeMap<Metric, f64>,
    /// Energy the run created: ΔT + ΔV − (motor + carriage work) at its end
    /// \[J\]. The robot is passive but for its servos, so > 0 is solver error
    /// (or the servo books' once-per-step error).
    pub energy_created: f64,
}

/// The whole study.
#[derive(Debug, Clone, Serialize)]
pub struct Study {
    /// The scenario job it ran.
    pub job: String,
    /// The reference run.
    pub reference: StudyRow,
    /// The swept runs, in grid order.
    pub rows: Vec<StudyRow>,
    /// What [`Settings::default`] holds.
    pub default: SolverPoint,
}

/// Runs the multibody of `job` (a dynamic scenario) at `reference_point` (the
/// command line's is [`reference`] at [`base_pgs`]) and at every point of
/// `grid`; `progress` gets (runs done, runs in all).
pub fn run_study(
    job: &Job,
    reference_point: SolverPoint,
    grid: &[SolverPoint],
    progress: &dyn Fn(usize, usize),
) -> Result<Study, Error> {
    let Some(spec) = &job.scenario.dynamic else {
        return Err(Error::Argument {
            flag: "--scenario",
            value: job.name.clone(),
            message: format!(
                "{} is a [kinetostatic] scenario; expected a [dynamic] one",
                job.file
            ),
        });
    };
    let robot = job.scenario.robot(&job.file)?;
    let run = |point: SolverPoint| -> Result<Trajectory, Error> {
        let spec = DynamicSpec {
            dt: point.dt,
            substeps: point.substeps,
            pgs_iterations: Some(point.pgs_iterations),
            ..spec.clone()
        };
        run_dynamic(&robot, &spec, RunId::Multibody, &|_| {})
    };
    let total = grid.len() + 1;
    progress(0, total);
    let reference = run(reference_point)?;
    progress(1, total);
    let turn_from = spec.settled_at(robot.description.d_dot);
    let row = |point: SolverPoint, t: &Trajectory, errors: BTreeMap<Metric, f64>| {
        let simulated = t.samples.last().map_or(0.0, |s| s.t);
        let energy_created = match (t.samples.first(), t.samples.last()) {
            (Some(a), Some(b)) => -EnergyAudit::between(a, b).dissipated,
            _ => 0.0,
        };
        StudyRow {
            energy_created,
            point,
            outcome: t.outcome.clone(),
            wall_seconds: t.wall_seconds,
            simulated_seconds: simulated,
            realtime_factor: simulated / t.wall_seconds,
            steps_per_second: simulated / point.dt / t.wall_seconds,
            errors,
        }
    };
    let mut rows = Vec::new();
    for (i, &point) in grid.iter().enumerate() {
        let t = run(point)?;
        let all = trajectory_metrics(&t, &reference, turn_from, robot.description.feet);
        let errors = METRICS.iter().map(|&(m, _)| (m, all[&m])).collect();
        rows.push(row(point, &t, errors));
        progress(i + 2, total);
    }
    Ok(Study {
        job: job.name.clone(),
        reference: row(reference_point, &reference, BTreeMap::new()),
        rows,
        default: SolverPoint::default_settings(),
    })
}

impl StudyRow {
    fn finished(&self) -> bool {
        self.outcome == Outcome::Finished
    }
}

/// Writes `dir/speed-accuracy.{md,json,svg}`; returns the files written.
pub fn write_study(dir: &Path, study: &Study) -> Result<Vec<String>, Error> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let json = dir.join("speed-accuracy.json");
    let text = serde_json::to_string_pretty(study).expect("serialisable");
    crate::output::write_atomically(&json, text.as_bytes())?;
    let svg = dir.join("speed-accuracy.svg");
    let base = study.reference.point.pgs_iterations;
    let floor_point = noise_floor(base);
    let point = |r: &StudyRow| {
        (
            (r.realtime_factor, 1e3 * r.errors[&Metric::PositionRms]),
            format!("{} ms", r.point.dt * 1e3),
        )
    };
    let mut series: Vec<plots::Series> = [1, 2, 4]
        .iter()
        .map(|&substeps| plots::Series {
            label: format!("{substeps} substep(s) × {base} PGS, dt as tagged"),
            points: study
                .rows
                .iter()
                .filter(|r| r.finished() && r.point.substeps == substeps)
                .filter(|r| r.point.pgs_iterations == base && r.point != study.default)
                .map(point)
                .collect(),
        })
        .collect();
    let d = study.default;
    series.push(plots::Series {
        label: format!(
            "dt {} ms × {} substeps, PGS as tagged",
            d.dt * 1e3,
            d.substeps
        ),
        points: study
            .rows
            .iter()
            .filter(|r| r.finished() && r.point.pgs_iterations != d.pgs_iterations)
            .filter(|r| r.point.dt == d.dt && r.point.substeps == d.substeps)
            .map(|r| (point(r).0, format!("PGS {}", r.point.pgs_iterations)))
            .collect(),
    });
    series.push(plots::Series {
        label: format!("default: {}", study.default.label()),
        points: study
            .rows
            .iter()
            .filter(|r| r.point == study.default && r.finished())
            .map(point)
            .collect(),
    });
    let floor = study
        .rows
        .iter()
        .find(|r| r.point == floor_point && r.finished())
        .map(|r| 1e3 * r.errors[&Metric::PositionRms]);
    let floor_label = format!("noise floor: {}", floor_point.label());
    plots::log_x_scatter(
        &svg,
        &format!(
            "{}: multibody position error against {} vs speed",
            study.job,
            study.reference.point.label()
        ),
        (
            "simulated seconds per wall second",
            "position RMS error [mm]",
        ),
        &series,
        floor.map(|y| (floor_label.as_str(), y)),
    )?;
    let md = dir.join("speed-accuracy.md");
    crate::output::write_atomically(&md, markdown(study).as_bytes())?;
    Ok([md, json, svg]
        .iter()
        .map(|p| p.display().to_string())
        .collect())
}

fn markdown(study: &Study) -> String {
    let mut s = String::new();
    let r = &study.reference;
    let _ = writeln!(s, "# Speed–accuracy of the multibody: {}\n", study.job);
    let _ = writeln!(
        s,
        "Reference: {} ({:.2} simulated s in {:.1} s wall, {:.3} J created). Default: {}.\n",
        r.point.label(),
        r.simulated_seconds,
        r.wall_seconds,
        r.energy_created,
        study.default.label()
    );
    if let Outcome::Diverged { time, message } = &r.outcome {
        let _ = writeln!(
            s,
            "**The reference diverged at t = {time:.3} s ({message}): the errors below are over its first {time:.2} s only, and mean little.**\n"
        );
    }
    let _ = writeln!(s, "![speed–accuracy](speed-accuracy.svg)\n");
    let columns = [
        "dt [ms]",
        "substeps",
        "PGS",
        "substep [µs]",
        "steps/s",
        "sim s / wall s",
        "energy created [J]",
    ];
    let columns: Vec<&str> = columns
        .into_iter()
        .chain(METRICS.iter().map(|&(_, c)| c))
        .collect();
    let _ = writeln!(s, "| {} |", columns.join(" | "));
    let _ = writeln!(s, "|{}", "---|".repeat(columns.len()));
    let floor_point = noise_floor(r.point.pgs_iterations);
    for row in &study.rows {
        let p = row.point;
        let mark = if p == study.default {
            " **(default)**"
        } else if p == floor_point {
            " (noise floor)"
        } else {
            ""
        };
        let _ = write!(
            s,
            "| {}{mark} | {} | {} | {:.0} | {:.0} | {:.3} | {:.3} |",
            p.dt * 1e3,
            p.substeps,
            p.pgs_iterations,
            p.substep() * 1e6,
            row.steps_per_second,
            row.realtime_factor,
            row.energy_created
        );
        match &row.outcome {
            Outcome::Finished => {
                for (m, _) in METRICS {
                    let _ = write!(s, " {:.3} |", 1e3 * row.errors[&m]);
                }
                let _ = writeln!(s);
            }
            Outcome::Diverged { time, message } => {
                let blanks = " |".repeat(METRICS.len() - 1);
                let _ = writeln!(s, " DIVERGED at t = {time:.3} s: {message} |{blanks}");
            }
        }
    }
    s
}
