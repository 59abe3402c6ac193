//! Every job of a run, in parallel ([`rayon`]) and costliest first, each
//! handed on as it finishes.

use super::{run_job_watched, JobOutput, JobRecord};
use crate::error::Error;
use crate::multibody::LinkTrack;
use crate::run::Progress;
use crate::scenario::Job;
use crate::state::State;
use rayon::prelude::*;

/// What runs on each job's output as soon as the job is done, on its worker
/// thread (the binary writes the job's MCAP log,
/// [`crate::recording::log_writer`]); an error becomes the job's error.
pub type AfterJob<'a> = &'a (dyn Fn(&JobOutput) -> Result<(), Error> + Sync);

/// What watches the jobs as they run (`validate --live`,
/// [`crate::recording::live::LiveJobs`]), on their worker threads.
pub trait Watch: Sync {
    /// Job `job`'s multibody sample `s` (of its first start phase), `links`
    /// ending with it.
    fn sample(&self, job: &Job, s: &State, links: &LinkTrack);
    /// Job `job` has finished, `done` of `total` jobs now.
    fn finished(&self, job: &Job, done: usize, total: usize);
}

/// A job's progress: its bar, and its samples to the watch.
struct JobProgress<'a> {
    job: &'a Job,
    bar: &'a indicatif::ProgressBar,
    watch: Option<&'a dyn Watch>,
}

impl Progress for JobProgress<'_> {
    fn done(&self, fraction: f64) {
        self.bar.set_position((fraction * 1000.0) as u64);
    }

    fn sample(&self, s: &State, links: &LinkTrack) {
        if let Some(watch) = self.watch {
            watch.sample(self.job, s, links);
        }
    }
}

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
    let outputs = validate_until(jobs, threads, progress, after_each, None, &never)?;
    Ok(outputs.into_iter().flatten().collect())
}

/// As [`validate`], with `watch` given each job's multibody samples as they
/// come and told when each job finishes; once `stop` is set no further job starts: the running
/// ones finish (and run `after_each`), and each job that never started is
/// `None`. An I/O error from `after_each` (a log that cannot be written) is
/// the run's error; any other is its job's.
pub fn validate_until(
    jobs: &[Job],
    threads: usize,
    progress: bool,
    after_each: Option<AfterJob>,
    watch: Option<&dyn Watch>,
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
                let mut out = run_job_watched(
                    job,
                    &JobProgress {
                        job,
                        bar: &bar,
                        watch,
                    },
                );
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
                if let Some(watch) = watch {
                    watch.finished(job, overall.position() as usize, jobs.len());
                }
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
pub(super) const MAX_THREADS: usize = 256;

/// Refuses, before anything runs, two jobs whose names map to the same log and
/// plot file names ([`Job::stem`]), which would overwrite each other's files.
pub(super) fn check_distinct_stems(jobs: &[Job]) -> Result<(), Error> {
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
/// simulated seconds in steps of the default dt, its step cost growing about linearly with the feet
/// (`cargo bench --bench multibody`: N^0.9 over 4–32 feet).
pub fn estimated_cost(job: &Job) -> f64 {
    let s = &job.scenario;
    let multibodies = s.runs().iter().filter(|r| r.is_multibody()).count();
    if multibodies == 0 {
        return 0.0;
    }
    let simulated = match (&s.kinetostatic, &s.dynamic) {
        (Some(k), _) => (k.d.len() * k.gamma.len()) as f64 * (k.hold + 1.0),
        // In steps of the default dt: a run at 0.25 ms costs four times one at 1 ms.
        (_, Some(d)) => {
            let steps = crate::multibody::Settings::default().dt / d.dt;
            d.phases as f64 * d.multibody_duration.unwrap_or(d.duration) * steps
        }
        _ => 0.0,
    };
    let probes = s.envelope.as_ref().map_or(1, |e| e.most_probes());
    (multibodies * probes) as f64 * simulated * f64::from(s.robot.feet) / 16.0
}

/// Whether every job's verdicts are as expected.
pub fn all_as_expected(records: &[JobRecord]) -> bool {
    records.iter().all(JobRecord::as_expected)
}
