//! One job: its models run on identical inputs ([`crate::run`]), compared by
//! the scenario's metrics and judged against its claims' tolerances.

use super::compare::{diverged, static_metrics, Judgement};
use super::dynamic_job::{run_dynamic_job, run_report, turn_ratio};
use super::{envelope, Curves, JobOutput, JobReport, Kind, RangeCheck};
use crate::error::Error;
use crate::reduced::kinetostatic::Model as StaticModel;
use crate::robot::Robot;
use crate::run::Progress;
use crate::run::{self as runs, StaticPoint, Trajectory};
use crate::scenario::{Claim, Job, Metric, RunId, StaticSpec};
use std::collections::BTreeMap;

/// Runs one job; `progress` receives the fraction of its multibody run done.
pub fn run_job(job: &Job, progress: &(dyn Fn(f64) + Sync)) -> JobOutput {
    run_job_watched(job, &progress)
}

/// As [`run_job`], `progress` also given the multibody's samples as they
/// come (of the first start phase: `validate --live` streams them).
pub fn run_job_watched(job: &Job, progress: &dyn Progress) -> JobOutput {
    let s = &job.scenario;
    let mut report = JobReport {
        name: job.name.clone(),
        file: job.file.clone(),
        thesis: s.thesis.clone(),
        note: s.note.clone(),
        kind: if s.kinetostatic.is_some() {
            Kind::Kinetostatic
        } else {
            Kind::Dynamic
        },
        runs: Vec::new(),
        judgements: Vec::new(),
        points: BTreeMap::new(),
        ranges: Vec::new(),
        error: None,
        turn_ratio: None,
        ledger: None,
        envelope: None,
    };
    let robot = s
        .robot(&job.file)
        .and_then(|r| calibrated_if_needed(r, job));
    let result = robot.as_ref().map_err(|e| e.to_string()).and_then(|robot| {
        let (claims, ids) = (s.claims(), s.runs());
        match (&s.kinetostatic, &s.dynamic) {
            _ if s.envelope.is_some() => envelope::run_envelope_job(job, &mut report, progress),
            (Some(spec), _) => run_static_job(robot, spec, &claims, &ids, &mut report, progress)
                .map(|(trajectories, curves)| (trajectories, curves, Vec::new())),
            (_, Some(spec)) => run_dynamic_job(robot, spec, &claims, &ids, &mut report, progress),
            _ => unreachable!("checked: one kind"),
        }
        .map_err(|e| e.to_string())
    });
    let (trajectories, curves, ensemble) = result.unwrap_or_else(|e| {
        report.error = Some(format!("{}: {e}", job.file));
        Default::default()
    });
    report.turn_ratio = s
        .dynamic
        .as_ref()
        .and_then(|d| d.held_d())
        .filter(|&d| d != 0.0)
        .and_then(|_| turn_ratio(&trajectories));
    JobOutput {
        job: job.clone(),
        report,
        trajectories,
        curves,
        ensemble,
        robot: robot.ok(),
    }
}

/// `robot` with its radii fitted to the multibody ([`crate::calibrate::cached`])
/// at the job's motor speed, when a `calibrated` run needs them.
pub(super) fn calibrated_if_needed(mut robot: Robot, job: &Job) -> Result<Robot, Error> {
    let needs = job.scenario.runs().iter().any(|r| match r {
        RunId::Reduced { variant, .. } | RunId::MultibodyOn(variant) => {
            *variant == crate::reduced::Variant::Calibrated
        }
        // The tracker plans on, and inverts, calibrated's steering.
        RunId::Tracking(_) => true,
        RunId::Multibody | RunId::Static(_) | RunId::MuJoCo | RunId::Rimless | RunId::Tipping => {
            false
        }
    });
    if needs {
        let rate = match job.scenario.dynamic.as_ref().map(|d| &d.alpha) {
            Some(crate::control::AlphaProfile::Ramp { rate, .. }) => *rate,
            _ => crate::control::THESIS_ALPHA_RATE,
        };
        robot.description.calibrated = Some(crate::calibrate::cached(&robot, rate)?);
    }
    Ok(robot)
}

/// Points on a dense grid for curves and thesis ranges.
pub(super) const CURVE_POINTS: usize = 91;

pub(super) fn grid(lo: f64, hi: f64) -> impl Iterator<Item = f64> {
    (0..CURVE_POINTS).map(move |i| lo + (hi - lo) * i as f64 / (CURVE_POINTS - 1) as f64)
}

pub(super) fn run_static_job(
    robot: &Robot,
    spec: &StaticSpec,
    claims: &[Claim],
    ids: &[RunId],
    report: &mut JobReport,
    progress: &dyn Progress,
) -> Result<(Vec<Trajectory>, Curves), Error> {
    let mut trajectories = Vec::new();
    let mut points: BTreeMap<RunId, Vec<StaticPoint>> = BTreeMap::new();
    let mut at: Vec<(f64, f64)> = spec
        .d
        .iter()
        .flat_map(|&d| spec.gamma.iter().map(move |&g| (d, g)))
        .collect();
    let mut multibody_diverged = false;
    if ids.contains(&RunId::Multibody) {
        let (measured, trajectory) = runs::run_static_multibody(robot, spec, progress)?;
        at = measured.iter().map(|p| (p.d, p.gamma)).collect();
        multibody_diverged = diverged(&trajectory);
        report.runs.push(run_report(&trajectory, None, None));
        trajectories.push(trajectory);
        points.insert(RunId::Multibody, measured);
    }
    for (model, solved) in runs::solve_static(robot, &at)? {
        points.insert(RunId::Static(model), solved);
    }
    let travel = robot.description.carriage_travel;
    let gammas = || grid(spec.gamma_range[0], spec.gamma_range[1]);
    let mut curves = Curves::default();
    let over_d: Vec<(f64, f64)> = grid(-travel, travel).map(|d| (d, 0.0)).collect();
    for (model, solved) in runs::solve_static(robot, &over_d)? {
        curves.over_d.push((model.as_str().to_string(), solved));
    }
    let mut ds = spec.d.clone();
    ds.dedup();
    for &d in &ds {
        let over_gamma: Vec<(f64, f64)> = gammas().map(|g| (d, g)).collect();
        for (model, solved) in runs::solve_static(robot, &over_gamma)? {
            curves
                .over_gamma
                .push((d, model.as_str().to_string(), solved));
        }
    }
    for r in &spec.reference {
        let over_gamma: Vec<(f64, f64)> =
            r.d.iter()
                .flat_map(|&d| gammas().map(move |g| (d, g)))
                .collect();
        let values: Vec<f64> = runs::solve_static(robot, &over_gamma)?[&StaticModel::Exact]
            .iter()
            .map(|p| p.get(r.quantity))
            .collect();
        let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        report.ranges.push(RangeCheck {
            quantity: r.quantity,
            d: r.d.clone(),
            thesis: (r.min, r.max),
            model: (lo, hi),
        });
    }
    for claim in claims {
        let metrics = match claim.against {
            Some(against) => {
                let (a, b) = (&points[&claim.model], &points[&against]);
                let n = a.len().min(b.len());
                static_metrics(&a[..n], &b[..n])
            }
            None => BTreeMap::from([(
                Metric::ThesisRangeMax,
                report.ranges.iter().fold(0.0f64, |m, r| {
                    m.max((r.model.0 - r.thesis.0).abs())
                        .max((r.model.1 - r.thesis.1).abs())
                }),
            )]),
        };
        let involves_multibody =
            claim.model == RunId::Multibody || claim.against == Some(RunId::Multibody);
        report.judgements.push(Judgement::new(
            claim,
            metrics,
            involves_multibody && multibody_diverged,
        ));
    }
    report.points = points.into_iter().map(|(k, v)| (k.name(), v)).collect();
    Ok((trajectories, curves))
}
