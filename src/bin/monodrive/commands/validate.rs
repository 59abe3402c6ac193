//! `monodrive validate`, `run` and `merge`: jobs, report, logs and the accuracy baseline.

use super::Outcome;
use crate::cli::{BaselineArgs, MergeArgs, OutputArgs};
use monodrive::output::{OutputLock, Staging};
use monodrive::recording::live;
use monodrive::validate::shard::{self, JobKey, Shard, ShardResult};
use monodrive::validate::{self, JobRecord};
use monodrive::{scenario, Error};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// Runs `jobs` (with `shard`, only its share) with `--out` locked, prints the
/// summary and writes the report. The logs, plots and report are staged and
/// moved into `--out` together once all are written, so a failed run leaves
/// the previous run's files as they were. On a first SIGINT or SIGTERM no new
/// job starts, the running ones finish and the report of what finished is
/// published, marked INTERRUPTED (unless none finished: then nothing is); a
/// second signal exits at once with 130, leaving `--out` as the previous run
/// left it.
pub(crate) fn run(
    jobs: Vec<scenario::Job>,
    output: &OutputArgs,
    shard: Option<Shard>,
) -> Result<Outcome, Error> {
    let clock = std::time::Instant::now();
    let _lock = OutputLock::acquire(&output.out)?;
    let staging = Staging::start(&output.out)?;
    let stop = stop_on_signals()?;
    let logs = (!output.no_logs).then(|| staging.dir().join("logs"));
    let mine: Vec<usize> = shard.map_or_else(|| (0..jobs.len()).collect(), |s| s.jobs(&jobs));
    let selected: Vec<scenario::Job> = mine.iter().map(|&i| jobs[i].clone()).collect();
    let writer = logs
        .as_deref()
        .map(monodrive::recording::log_writer)
        .transpose()?;
    let live = output
        .live
        .options(None)
        .map(|o| live::start(&o))
        .transpose()?;
    let watch = live
        .as_ref()
        .map(|l| live::LiveJobs::new(l, selected.len()));
    let after_each = writer.as_ref().map(|w| w as validate::AfterJob);
    let watching = watch.as_ref().map(|w| w as &dyn validate::Watch);
    let finished = validate::validate_until(
        &selected,
        output.jobs,
        !output.quiet,
        after_each,
        watching,
        &stop,
    )?;
    let not_run: Vec<String> = selected
        .iter()
        .zip(&finished)
        .filter(|(_, o)| o.is_none())
        .map(|(j, _)| j.name.clone())
        .collect();
    drop(watch);
    if let Some(live) = live {
        eprintln!("{}", live.stop());
    }
    let (indices, outputs): (Vec<usize>, Vec<validate::JobOutput>) = mine
        .into_iter()
        .zip(finished)
        .filter_map(|(i, o)| Some((i, o?)))
        .unzip();
    if outputs.is_empty() && !not_run.is_empty() {
        eprintln!(
            "interrupted before any scenario finished: {} left as the previous run left it",
            output.out.display()
        );
        return Ok(Outcome::Interrupted);
    }
    let records = validate::report::draw(staging.dir(), &outputs, logs.is_some())?;
    drop(outputs);
    let wall = clock.elapsed().as_secs_f64();
    print!("{}", validate::report::summary_table(&records));
    let mut manifest = validate::report::write(staging.dir(), &records, wall, &not_run)?;
    if let Some(shard) = shard {
        let result = ShardResult {
            version: env!("CARGO_PKG_VERSION").into(),
            shard,
            run: jobs.iter().map(JobKey::of).collect(),
            records: indices.into_iter().zip(records.iter().cloned()).collect(),
            wall_seconds: wall,
            complete: not_run.is_empty(),
        };
        result.write(staging.dir())?;
        manifest.add(shard::SHARD_FILE);
    }
    staging.publish(&manifest, not_run.is_empty())?;
    conclude(&records, &output.out, wall, &not_run, &output.baseline)
}

/// Merges shard directories into `--out`: their records checked to be one
/// whole run ([`shard::merge`]), their plots and logs linked or copied, and
/// the report written from all records, as one run would have written it.
pub(crate) fn merge(args: &MergeArgs) -> Result<Outcome, Error> {
    let clock = std::time::Instant::now();
    let mut shards = Vec::new();
    for dir in &args.shards {
        refuse_out_among_shards(&args.out, dir)?;
        shards.push((dir.clone(), ShardResult::read(dir)?));
    }
    let (held, wall) = shard::merge(&shards)?;
    let _lock = OutputLock::acquire(&args.out)?;
    let staging = Staging::start(&args.out)?;
    for (dir, r) in &held {
        for p in &r.plots {
            let from = shard_file(dir, "plots", p)?;
            link_or_copy(&from, &staging.dir().join("plots").join(p))?;
        }
        if r.logged {
            let name = format!("{}.mcap", r.job.stem());
            let log = checked_log(dir, &shard_file(dir, "logs", &name)?)?;
            let to = staging.dir().join("logs").join(&name);
            create_parent(&to)?;
            monodrive::output::write_atomically(&to, &log)?;
        }
    }
    let records: Vec<JobRecord> = held.into_iter().map(|(_, r)| r).collect();
    print!("{}", validate::report::summary_table(&records));
    let manifest = validate::report::write(staging.dir(), &records, wall, &[])?;
    staging.publish(&manifest, true)?;
    println!(
        "merged {} shards in {:.1} s",
        shards.len(),
        clock.elapsed().as_secs_f64()
    );
    conclude(&records, &args.out, wall, &[], &args.baseline)
}

/// Refuses `--out` being a shard's own directory: publishing there would
/// remove the shard's files.
fn refuse_out_among_shards(out: &Path, dir: &Path) -> Result<(), Error> {
    let same = match (out.canonicalize(), dir.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if same {
        return Err(Error::Argument {
            flag: "--out",
            value: out.display().to_string(),
            message: "is one of the shards being merged: expected a directory of its own".into(),
        });
    }
    Ok(())
}

/// `dir/folder/name` of a shard, refused unless `folder` is a directory and
/// `name` a regular file there, neither a symlink (a shard's files are its own).
fn shard_file(dir: &Path, folder: &str, name: &str) -> Result<PathBuf, Error> {
    let refuse = |what: &Path, is: &str| Error::Shard {
        dir: dir.display().to_string(),
        message: format!("{} {is}: expected the shard's own file", what.display()),
    };
    let (folder, file) = (dir.join(folder), dir.join(folder).join(name));
    for (path, want_dir) in [(&folder, true), (&file, false)] {
        match std::fs::symlink_metadata(path) {
            Err(e) => return Err(refuse(path, &format!("cannot be read ({e})"))),
            Ok(m) if m.file_type().is_symlink() => return Err(refuse(path, "is a symlink")),
            Ok(m) if want_dir && !m.is_dir() => return Err(refuse(path, "is not a directory")),
            Ok(m) if !want_dir && !m.is_file() => {
                return Err(refuse(path, "is not a regular file"))
            }
            Ok(_) => {}
        }
    }
    Ok(file)
}

/// A shard's log, read (capped) and refused unless it passes the checks of
/// `inspect --check`: a damaged log is not merged into the run's.
fn checked_log(dir: &Path, path: &Path) -> Result<Vec<u8>, Error> {
    use monodrive::recording::inspect;
    let bytes = monodrive::input::read_capped(path, inspect::MAX_LOG_BYTES)
        .map_err(|e| Error::io(path, e))?;
    let problems = inspect::check_bytes(&bytes).problems;
    if let Some(first) = problems.first() {
        return Err(Error::Shard {
            dir: dir.display().to_string(),
            message: format!(
                "log {} fails its check ({} problem(s), first: {first}): expected an undamaged log (`monodrive inspect --check`)",
                path.display(),
                problems.len()
            ),
        });
    }
    Ok(bytes)
}

fn create_parent(path: &Path) -> Result<(), Error> {
    match path.parent() {
        Some(parent) => std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e)),
        None => Ok(()),
    }
}

/// Puts `from` at `to`: a hard link where the file system allows, else a copy.
fn link_or_copy(from: &Path, to: &Path) -> Result<(), Error> {
    create_parent(to)?;
    if std::fs::hard_link(from, to).is_ok() {
        return Ok(());
    }
    std::fs::copy(from, to)
        .map(|_| ())
        .map_err(|e| Error::io(from, e))
}

/// The run's last lines and its outcome: interrupted, a verdict not as
/// expected, a metric moved beyond the baseline, or all as expected.
fn conclude(
    records: &[JobRecord],
    out: &Path,
    wall: f64,
    not_run: &[String],
    baseline: &BaselineArgs,
) -> Result<Outcome, Error> {
    let tally = validate::tally(records);
    println!(
        "{} of {} verdicts not as expected ({tally}); {} scenarios, {wall:.1} s; report in {}",
        tally.unexpected,
        tally.total(),
        records.len(),
        out.join("report.md").display()
    );
    if !not_run.is_empty() {
        eprintln!(
            "interrupted: {} scenario run(s) did not start; the report covers the {} that finished",
            not_run.len(),
            records.len()
        );
        return Ok(Outcome::Interrupted);
    }
    // The baseline is compared (or blessed) whatever the verdicts, as before the
    // exit codes were told apart; an unexpected verdict outranks a moved metric.
    let moved = match &baseline.baseline {
        Some(path) => !check_baseline(path, records, baseline.bless)?,
        None => false,
    };
    Ok(if !validate::all_as_expected(records) {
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
    outputs: &[JobRecord],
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
