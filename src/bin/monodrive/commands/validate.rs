//! `monodrive validate` and `run`: jobs, report, logs and the accuracy baseline.

use super::Outcome;
use crate::cli::OutputArgs;
use monodrive::output::{OutputLock, Staging};
use monodrive::{scenario, validate, Error};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// Runs `jobs` with `--out` locked, prints the summary and writes the report.
/// The logs, plots and report are staged and moved into `--out` together once
/// all are written, so a failed run leaves the previous run's files as they were.
/// On a first SIGINT or SIGTERM no new job starts, the running ones finish and
/// the report of what finished is published, marked INTERRUPTED; a second signal
/// exits at once with 130, leaving `--out` as the previous run left it.
pub(crate) fn run(jobs: Vec<scenario::Job>, output: &OutputArgs) -> Result<Outcome, Error> {
    let clock = std::time::Instant::now();
    let _lock = OutputLock::acquire(&output.out)?;
    let staging = Staging::start(&output.out)?;
    let stop = stop_on_signals()?;
    let logs = (!output.no_logs).then(|| staging.dir().join("logs"));
    let finished =
        validate::validate_until(&jobs, output.jobs, !output.quiet, logs.as_deref(), &stop)?;
    let not_run: Vec<String> = jobs
        .iter()
        .zip(&finished)
        .filter(|(_, o)| o.is_none())
        .map(|(j, _)| j.name.clone())
        .collect();
    let outputs: Vec<validate::JobOutput> = finished.into_iter().flatten().collect();
    let wall = clock.elapsed().as_secs_f64();
    print!("{}", validate::report::summary_table(&outputs));
    let manifest =
        validate::report::write(staging.dir(), &outputs, wall, logs.is_some(), &not_run)?;
    staging.publish(&manifest, not_run.is_empty())?;
    let (pass, fail, diverged, unexpected) = validate::tally(&outputs);
    println!(
        "{} scenarios, {pass} PASS, {fail} FAIL, {diverged} DIVERGED; {unexpected} not as expected; {wall:.1} s; report in {}",
        outputs.len(),
        output.out.join("report.md").display()
    );
    if !not_run.is_empty() {
        eprintln!(
            "interrupted: {} scenario run(s) did not start; the report covers the {} that finished",
            not_run.len(),
            outputs.len()
        );
        return Ok(Outcome::Interrupted);
    }
    // The baseline is compared (or blessed) whatever the verdicts, as before the
    // exit codes were told apart; an unexpected verdict outranks a moved metric.
    let moved = match &output.baseline {
        Some(path) => !check_baseline(path, &outputs, output.bless)?,
        None => false,
    };
    Ok(if !validate::all_as_expected(&outputs) {
        Outcome::NotAsExpected
    } else if moved {
        Outcome::BaselineMoved
    } else {
        Outcome::Ok
    })
}

/// A flag set by the first SIGINT or SIGTERM; the second exits with 130.
fn stop_on_signals() -> Result<Arc<AtomicBool>, Error> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    use signal_hook::flag;
    let stop = Arc::new(AtomicBool::new(false));
    let register = |signal| {
        flag::register_conditional_shutdown(signal, 130, Arc::clone(&stop))?;
        flag::register(signal, Arc::clone(&stop))
    };
    for signal in [SIGINT, SIGTERM] {
        register(signal).map_err(|e| Error::Io {
            file: "<signals>".into(),
            message: format!("cannot handle signal {signal}: {e}"),
        })?;
    }
    Ok(stop)
}

/// Compares a run with a baseline, or with `bless` rewrites the run's entries.
fn check_baseline(
    path: &std::path::Path,
    outputs: &[validate::JobOutput],
    bless: bool,
) -> Result<bool, Error> {
    use validate::baseline::Baseline;
    if bless {
        Baseline::bless(path, outputs)?;
        println!(
            "baseline {} blessed for {} scenario runs",
            path.display(),
            outputs.len()
        );
        return Ok(true);
    }
    let drifts = Baseline::load(path)?.compare(outputs);
    if drifts.is_empty() {
        println!(
            "baseline {}: every metric within its tolerance",
            path.display()
        );
    } else {
        println!("baseline {}: {} change(s):", path.display(), drifts.len());
        for d in &drifts {
            println!("  {d}");
        }
    }
    Ok(drifts.is_empty())
}
