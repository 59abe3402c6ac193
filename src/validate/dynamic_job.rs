//! A dynamic scenario's job: every model run over the job's start phases,
//! each run's report, and the claims judged over the ensemble.

use super::compare::{diverged, tipping_metrics, trajectory_metrics, Judgement, RunFigures};
use super::{ledger, Curves, JobReport, RunReport};
use crate::error::Error;
use crate::motion::Pose;
use crate::multibody::{EnergyAudit, Indicators};
use crate::robot::Robot;
use crate::run::Progress;
use crate::run::{self as runs, Outcome, Trajectory};
use crate::scenario::{Claim, RunId};
use crate::state::State;
use rayon::prelude::*;

/// The multibody's heading change over `derived`'s, both over the
/// multibody's window; None when `derived` turns less than 10 mrad or the
/// multibody diverged.
pub(super) fn turn_ratio(trajectories: &[Trajectory]) -> Option<f64> {
    let run = |id: RunId| trajectories.iter().find(|t| t.run == id);
    let (mb, derived) = (run(RunId::Multibody)?, run(RunId::DERIVED)?);
    let end = mb.samples.last()?.t;
    let change = |t: &Trajectory| {
        let last = t.samples.iter().take_while(|s| s.t <= end + 1e-9).last()?;
        Some(last.theta - t.samples.first()?.theta)
    };
    let (m_change, d_change) = (change(mb)?, change(derived)?);
    (d_change.abs() > 1e-2 && !matches!(mb.outcome, Outcome::Diverged { .. }))
        .then_some(m_change / d_change)
}

pub(super) fn run_report(
    t: &Trajectory,
    figures: Option<RunFigures>,
    indicators: Option<Indicators>,
) -> RunReport {
    let last = t.samples.last().copied().unwrap_or_default();
    let first = t.samples.first().copied().unwrap_or_default();
    let multibody = t.run.is_multibody();
    let slips: Vec<f64> = t.samples.iter().map(|s| s.slip1.max(s.slip2)).collect();
    RunReport {
        run: t.run.name(),
        outcome: t.outcome.clone(),
        simulated: last.t,
        samples: t.samples.len(),
        final_pose: figures.as_ref().map(|_| Pose {
            x: last.x,
            y: last.y,
            theta: last.theta,
        }),
        figures,
        energy: multibody.then(|| EnergyAudit::between(&first, &last)),
        constraint_drift: t
            .samples
            .iter()
            .fold(0.0, |m, s| m.max(s.coupling_error).max(s.constraint_error)),
        slip: multibody.then(|| {
            (
                slips.iter().fold(0.0, |a: f64, &b| a.max(b)),
                slips.iter().sum::<f64>() / slips.len().max(1) as f64,
            )
        }),
        indicators,
        wall_seconds: t.wall_seconds,
    }
}

/// What a job's runs give: the trajectories, the kinetostatic curves, and an
/// ensemble's other phases of the multibody ([`JobOutput::ensemble`]).
pub(super) type JobRuns = (Vec<Trajectory>, Curves, Vec<Vec<State>>);

pub(super) fn run_dynamic_job(
    robot: &Robot,
    spec: &crate::scenario::DynamicSpec,
    claims: &[Claim],
    ids: &[RunId],
    report: &mut JobReport,
    progress: &dyn Progress,
) -> Result<JobRuns, Error> {
    // Every (phase, run) in parallel; phase 0 is the scenario as written.
    let feet = robot.description.feet;
    let jobs: Vec<(usize, RunId)> = (0..spec.phases)
        .flat_map(|k| ids.iter().map(move |&id| (k, id)))
        .collect();
    let mut members: Vec<Vec<Trajectory>> = vec![Vec::new(); spec.phases];
    // The job's progress is the mean of its runs' fractions done.
    let done = std::sync::Mutex::new(vec![0.0; jobs.len()]);
    let report_part = |i: usize, f: f64| {
        let mut done = done.lock().unwrap_or_else(|e| e.into_inner());
        done[i] = f;
        progress.done(done.iter().sum::<f64>() / done.len() as f64);
    };
    let ran: Vec<(usize, Trajectory)> = jobs
        .par_iter()
        .enumerate()
        .map(|(i, &(k, id))| {
            let part = Part {
                i,
                report: &report_part,
                watched: (k == 0 && id == RunId::Multibody).then_some(progress),
            };
            Ok((
                k,
                runs::run_dynamic(robot, &spec.phase(k, feet), id, &part)?,
            ))
        })
        .collect::<Result<_, Error>>()?;
    for (k, t) in ran {
        members[k].push(t);
    }
    let turn_from = spec.settled_at(robot.description.d_dot);
    for claim in claims {
        let against = claim.against.expect("dynamic claims name a run");
        let (mut metrics, mut any_diverged) = (Vec::new(), false);
        for member in &members {
            let by_id = |id: RunId| member.iter().find(|t| t.run == id).expect("every run ran");
            let a = by_id(claim.model);
            if against == RunId::Tipping {
                metrics.push(tipping_metrics(a, &robot.description, turn_from));
                any_diverged |= diverged(a);
                continue;
            }
            let b = by_id(against);
            metrics.push(trajectory_metrics(a, b, turn_from, feet));
            any_diverged |= diverged(a) || diverged(b);
        }
        report.judgements.push(if spec.phases > 1 {
            Judgement::ensemble(claim, &metrics, any_diverged)
        } else {
            Judgement::new(claim, metrics.remove(0), any_diverged)
        });
    }
    report.ledger = ledger::of_job(robot, spec, &members);
    // The multibody's indicators, worst over the phases.
    let indicators = |id: RunId, phases: &[Vec<Trajectory>]| {
        let all: Vec<Indicators> = phases
            .iter()
            .filter_map(|m| m.iter().find(|t| t.run == id))
            .filter_map(|t| Indicators::of(&t.samples, turn_from, &robot.description, robot.g))
            .collect();
        Indicators::worst(&all)
    };
    let worst: Vec<Option<Indicators>> = members[0]
        .iter()
        .map(|t| {
            let phases = if t.run == RunId::Multibody {
                &members[..]
            } else {
                &members[..1]
            };
            t.run
                .is_multibody()
                .then(|| indicators(t.run, phases))
                .flatten()
        })
        .collect();
    let ensemble = members[1..]
        .iter_mut()
        .filter_map(|m| m.iter_mut().find(|t| t.run == RunId::Multibody))
        .map(|t| std::mem::take(&mut t.samples))
        .collect();
    let trajectories = members.swap_remove(0);
    for (t, indicators) in trajectories.iter().zip(worst) {
        let end = t.samples.last().map_or(0.0, |s| s.t);
        let figures = Some(RunFigures::new(&t.samples, end, turn_from));
        report.runs.push(run_report(t, figures, indicators));
    }
    Ok((trajectories, Curves::default(), ensemble))
}

/// One run's share of its job's progress: its fraction done reported as run
/// `i`'s, and its samples passed on when it is the `watched` one (the
/// multibody of the first start phase).
struct Part<'a> {
    i: usize,
    report: &'a (dyn Fn(usize, f64) + Sync),
    watched: Option<&'a dyn Progress>,
}

impl Progress for Part<'_> {
    fn done(&self, fraction: f64) {
        (self.report)(self.i, fraction);
    }

    fn sample(&self, s: &State, links: &crate::multibody::LinkTrack) {
        if let Some(job) = self.watched {
            job.sample(s, links);
        }
    }
}
