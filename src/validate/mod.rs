//! `monodrive validate`: every scenario's models run on identical inputs
//! (in parallel, [`rayon`]), compared by the scenario's metrics, judged against
//! its tolerances, and reported ([`report`], [`plots`], [`findings`]).

pub mod baseline;
pub mod bisect;
pub mod compare;
pub mod envelope;
pub mod findings;
pub mod format;
pub mod ledger;
pub mod plots;
pub mod report;
pub mod shard;
pub mod speed_accuracy;

use crate::error::Error;
use crate::motion::Pose;
use crate::multibody::{EnergyAudit, Indicators};
use crate::reduced::kinetostatic::Model as StaticModel;
use crate::robot::Robot;
use crate::run::{self as runs, Outcome, StaticPoint, Trajectory};
use crate::scenario::{Claim, Job, Metric, RunId, StaticSpec};
use crate::state::State;
use compare::{diverged, static_metrics, trajectory_metrics, Judgement, RunFigures, Verdict};
use rayon::prelude::*;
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

/// Runs one job; `progress` receives the fraction of its multibody run done.
pub fn run_job(job: &Job, progress: &(dyn Fn(f64) + Sync)) -> JobOutput {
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
fn calibrated_if_needed(mut robot: Robot, job: &Job) -> Result<Robot, Error> {
    let needs = job.scenario.runs().iter().any(|r| match r {
        RunId::Reduced { variant, .. } | RunId::MultibodyOn(variant) => {
            *variant == crate::reduced::Variant::Calibrated
        }
        // The tracker plans on, and inverts, calibrated's steering.
        RunId::Tracking(_) => true,
        RunId::Multibody | RunId::Static(_) | RunId::MuJoCo => false,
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

/// The multibody's heading change over `derived`'s, both over the
/// multibody's window; None when `derived` turns less than 10 mrad or the
/// multibody diverged.
fn turn_ratio(trajectories: &[Trajectory]) -> Option<f64> {
    let run = |name: &str| trajectories.iter().find(|t| t.run.name() == name);
    let (mb, derived) = (run(&RunId::Multibody.name())?, run(&RunId::DERIVED.name())?);
    let end = mb.samples.last()?.t;
    let change = |t: &Trajectory| {
        let last = t.samples.iter().take_while(|s| s.t <= end + 1e-9).last()?;
        Some(last.theta - t.samples.first()?.theta)
    };
    let (m_change, d_change) = (change(mb)?, change(derived)?);
    (d_change.abs() > 1e-2 && !matches!(mb.outcome, Outcome::Diverged { .. }))
        .then_some(m_change / d_change)
}

fn run_report(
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
type JobRuns = (Vec<Trajectory>, Curves, Vec<Vec<State>>);

fn run_dynamic_job(
    robot: &Robot,
    spec: &crate::scenario::DynamicSpec,
    claims: &[Claim],
    ids: &[RunId],
    report: &mut JobReport,
    progress: &(dyn Fn(f64) + Sync),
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
        progress(done.iter().sum::<f64>() / done.len() as f64);
    };
    let ran: Vec<(usize, Trajectory)> = jobs
        .par_iter()
        .enumerate()
        .map(|(i, &(k, id))| {
            let part = |f: f64| report_part(i, f);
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
            let (a, b) = (by_id(claim.model), by_id(against));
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

/// Points on a dense grid for curves and thesis ranges.
const CURVE_POINTS: usize = 91;

fn grid(lo: f64, hi: f64) -> impl Iterator<Item = f64> {
    (0..CURVE_POINTS).map(move |i| lo + (hi - lo) * i as f64 / (CURVE_POINTS - 1) as f64)
}

fn run_static_job(
    robot: &Robot,
    spec: &StaticSpec,
    claims: &[Claim],
    ids: &[RunId],
    report: &mut JobReport,
    progress: &(dyn Fn(f64) + Sync),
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

/// What runs on each job's output as soon as the job is done, on its worker
/// thread (the binary writes the job's MCAP log,
/// [`crate::recording::log_writer`]); an error becomes the job's error.
pub type AfterJob<'a> = &'a (dyn Fn(&JobOutput) -> Result<(), Error> + Sync);

/// Runs `jobs` on `threads` worker threads (0: one per core), showing
/// progress bars when `progress` is set, and calls `after_each` on each job's
/// output when given. The results are in the jobs' order and do not depend on
/// the thread count.
pub fn validate(
    jobs: &[Job],
    threads: usize,
    progress: bool,
    after_each: Option<AfterJob>,
) -> Result<Vec<JobOutput>, Error> {
    let never = std::sync::atomic::AtomicBool::new(false);
    let outputs = validate_until(jobs, threads, progress, after_each, &never)?;
    Ok(outputs.into_iter().flatten().collect())
}

/// As [`validate`], but once `stop` is set no further job starts: the running
/// ones finish (and run `after_each`), and each job that never started is
/// `None`. An I/O error from `after_each` (a log that cannot be written) is
/// the run's error; any other is its job's.
pub fn validate_until(
    jobs: &[Job],
    threads: usize,
    progress: bool,
    after_each: Option<AfterJob>,
    stop: &std::sync::atomic::AtomicBool,
) -> Result<Vec<Option<JobOutput>>, Error> {
    use std::sync::atomic::Ordering;
    check_distinct_stems(jobs)?;
    if threads > MAX_THREADS {
        return Err(Error::Argument {
            flag: "--jobs",
            value: threads.to_string(),
            message: format!("expected at most {MAX_THREADS} worker threads (0: one per core)"),
        });
    }
    use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Override {
            assignment: format!("--jobs {threads}"),
            message: e.to_string(),
        })?;
    let bars = MultiProgress::with_draw_target(if progress {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    });
    let overall = bars.add(ProgressBar::new(jobs.len() as u64));
    overall.set_style(
        ProgressStyle::with_template("{prefix:>12} [{bar:30}] {pos}/{len} done, {elapsed} elapsed")
            .expect("template")
            .progress_chars("=> "),
    );
    overall.set_prefix("scenarios");
    // Each job's bar follows its multibody's simulated time, with the ETA
    // that rate gives.
    let style = ProgressStyle::with_template(
        "{prefix:>12} [{bar:30}] {percent:>3}% simulated, eta {eta:>4}: {msg}",
    )
    .expect("template")
    .progress_chars("=> ");
    // Longest first, one job per task: the catalog's cost is dominated by a
    // few long multibody runs, which must not start last.
    let mut order: Vec<usize> = (0..jobs.len()).collect();
    order.sort_by(|&a, &b| estimated_cost(&jobs[b]).total_cmp(&estimated_cost(&jobs[a])));
    // A log that cannot be written (a full disk) stops the run: no new job starts.
    let failed = std::sync::Mutex::new(None);
    let mut outputs = pool.install(|| {
        order
            .par_iter()
            .with_max_len(1)
            .map(|&i| {
                if stop.load(Ordering::SeqCst) || failed.lock().is_ok_and(|f| f.is_some()) {
                    return (i, None);
                }
                let job = &jobs[i];
                let bar = bars.insert_before(&overall, ProgressBar::new(1000));
                bar.set_style(style.clone());
                bar.set_prefix("running");
                bar.set_message(job.name.clone());
                let mut out = run_job(job, &|f| bar.set_position((f * 1000.0) as u64));
                match after_each.map(|f| f(&out)) {
                    Some(Err(e @ Error::Io { .. })) => {
                        failed.lock().expect("no panic holds it").get_or_insert(e);
                    }
                    Some(Err(e)) => {
                        out.report.error.get_or_insert(e.to_string());
                    }
                    _ => {}
                }
                bar.finish_and_clear();
                bars.remove(&bar);
                overall.inc(1);
                (i, Some(out))
            })
            .collect::<Vec<_>>()
    });
    overall.finish_and_clear();
    if let Some(e) = failed.into_inner().expect("no panic holds it") {
        return Err(e);
    }
    outputs.sort_by_key(|(i, _)| *i);
    Ok(outputs.into_iter().map(|(_, o)| o).collect())
}

/// The most worker threads `validate` starts (`--jobs 100000` hung the machine).
const MAX_THREADS: usize = 256;

/// Refuses, before anything runs, two jobs whose names map to the same log and
/// plot file names ([`Job::stem`]), which would overwrite each other's files.
fn check_distinct_stems(jobs: &[Job]) -> Result<(), Error> {
    let mut seen = std::collections::HashMap::new();
    for job in jobs {
        if let Some(other) = seen.insert(job.stem(), &job.name) {
            return Err(Error::Argument {
                flag: "--scenarios",
                value: job.name.clone(),
                message: format!(
                    "this job and {other:?} would both write logs/{}.mcap; give one scenario or case another name",
                    job.stem()
                ),
            });
        }
    }
    Ok(())
}

/// A job's expected wall time, for scheduling only: the multibody's
/// simulated seconds, its step cost growing about linearly with the feet
/// (`cargo bench --bench multibody`: N^0.9 over 4–32 feet).
pub fn estimated_cost(job: &Job) -> f64 {
    let s = &job.scenario;
    let multibodies = s.runs().iter().filter(|r| r.is_multibody()).count();
    if multibodies == 0 {
        return 0.0;
    }
    let simulated = match (&s.kinetostatic, &s.dynamic) {
        (Some(k), _) => (k.d.len() * k.gamma.len()) as f64 * (k.hold + 1.0),
        (_, Some(d)) => d.phases as f64 * d.multibody_duration.unwrap_or(d.duration),
        _ => 0.0,
    };
    let probes = s.envelope.as_ref().map_or(1, |e| e.max_probes);
    (multibodies * probes) as f64 * simulated * f64::from(s.robot.feet) / 16.0
}

/// Whether every job's verdicts are as expected.
pub fn all_as_expected(records: &[JobRecord]) -> bool {
    records.iter().all(JobRecord::as_expected)
}

/// How many verdicts of each kind, and how many not as expected.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Tally {
    /// PASS verdicts.
    pub pass: usize,
    /// FAIL verdicts.
    pub fail: usize,
    /// DIVERGED verdicts.
    pub diverged: usize,
    /// INCONCLUSIVE verdicts (start-phase ensembles).
    pub inconclusive: usize,
    /// Verdicts not as expected.
    pub unexpected: usize,
    /// Verdicts reported and not held to one ([`crate::scenario::Expected::Report`]:
    /// the claims against the second engine), not in the counts above.
    pub reported: usize,
}

impl Tally {
    /// Every verdict counted.
    pub fn total(&self) -> usize {
        self.pass + self.fail + self.diverged + self.inconclusive
    }
}

impl std::fmt::Display for Tally {
    /// "44 PASS, 11 FAIL, 0 DIVERGED", with the INCONCLUSIVE and reported
    /// counts when there are any.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} PASS, {} FAIL, {} DIVERGED",
            self.pass, self.fail, self.diverged
        )?;
        if self.inconclusive > 0 {
            write!(f, ", {} INCONCLUSIVE", self.inconclusive)?;
        }
        if self.reported > 0 {
            write!(
                f,
                "; {} more reported, not held to a verdict",
                self.reported
            )?;
        }
        Ok(())
    }
}

/// The verdicts of `outputs`, counted.
pub fn tally(outputs: &[JobRecord]) -> Tally {
    let mut t = Tally::default();
    for j in outputs.iter().flat_map(|o| &o.report.judgements) {
        if j.expected == crate::scenario::Expected::Report {
            t.reported += 1;
            continue;
        }
        match j.verdict {
            Verdict::Pass => t.pass += 1,
            Verdict::Fail => t.fail += 1,
            Verdict::Diverged => t.diverged += 1,
            Verdict::Inconclusive => t.inconclusive += 1,
        }
        if !j.verdict.is_expected(j.expected) {
            t.unexpected += 1;
        }
    }
    t
}
