//! `monodrive validate` and `run`: jobs, report, logs and the accuracy baseline.

use crate::cli::OutputArgs;
use monodrive::{scenario, validate, Error};

/// Runs `jobs`, prints the summary, writes the report; false when a verdict
/// is not the expected one.
pub(crate) fn run(jobs: Vec<scenario::Job>, output: &OutputArgs) -> Result<bool, Error> {
    let clock = std::time::Instant::now();
    let logs = (!output.no_logs).then(|| output.out.join("logs"));
    let outputs = validate::validate(&jobs, output.jobs, !output.quiet, logs.as_deref())?;
    let wall = clock.elapsed().as_secs_f64();
    print!("{}", validate::report::summary_table(&outputs));
    validate::report::write(&output.out, &outputs, wall)?;
    let (pass, fail, diverged, unexpected) = validate::tally(&outputs);
    println!(
        "{} scenarios, {pass} PASS, {fail} FAIL, {diverged} DIVERGED; {unexpected} not as expected; {wall:.1} s; report in {}",
        outputs.len(),
        output.out.join("report.md").display()
    );
    let mut ok = validate::all_as_expected(&outputs);
    if let Some(path) = &output.baseline {
        ok &= check_baseline(path, &outputs, output.bless)?;
    }
    Ok(ok)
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
