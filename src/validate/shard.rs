//! A run split over machines: `validate --shard K/N` runs a deterministic
//! share of the jobs and leaves its records in `--out`/[`SHARD_FILE`];
//! `monodrive merge` checks that the shards are one run, complete and
//! unrepeated, and reports them as one run would (same `report.json` apart
//! from wall times, same plots and logs). No scheduling of its own: Slurm
//! array tasks or Kubernetes indexed jobs each run one shard.

use super::JobRecord;
use crate::error::Error;
use crate::scenario::Job;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The file a shard leaves in its output directory for the merge (CBOR: the
/// records' floats, NaN included, read back to the bit).
pub const SHARD_FILE: &str = "shard.cbor";

/// Shard `index` of `count`, 0-based like `SLURM_ARRAY_TASK_ID` and
/// `JOB_COMPLETION_INDEX`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// Which shard, `0..count`.
    pub index: usize,
    /// How many.
    pub count: usize,
}

/// The most shards a run is split into.
pub const MAX_SHARDS: usize = 100_000;

impl std::str::FromStr for Shard {
    type Err = String;

    /// Parses `K/N` with 0 ≤ K < N ≤ [`MAX_SHARDS`].
    fn from_str(s: &str) -> Result<Self, String> {
        let expected = || format!("expected K/N with 0 ≤ K < N ≤ {MAX_SHARDS}, e.g. 0/4");
        let (k, n) = s.split_once('/').ok_or_else(expected)?;
        let (index, count) = match (k.trim().parse(), n.trim().parse()) {
            (Ok(k), Ok(n)) => (k, n),
            _ => return Err(expected()),
        };
        if count == 0 || index >= count || count > MAX_SHARDS {
            return Err(expected());
        }
        Ok(Self { index, count })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl Shard {
    /// The indices of this shard's jobs among `jobs`, in their order.
    pub fn jobs(&self, jobs: &[Job]) -> Vec<usize> {
        let shard_of = assign(jobs, self.count);
        (0..jobs.len())
            .filter(|&i| shard_of[i] == self.index)
            .collect()
    }
}

/// Each job's shard: longest first ([`super::estimated_cost`]), each to the
/// shard with the least estimated work so far (the lowest index on ties), so
/// the shards finish close together. Depends only on the jobs and `count`.
pub fn assign(jobs: &[Job], count: usize) -> Vec<usize> {
    let cost: Vec<f64> = jobs.iter().map(super::estimated_cost).collect();
    let mut order: Vec<usize> = (0..jobs.len()).collect();
    order.sort_by(|&a, &b| cost[b].total_cmp(&cost[a]).then(a.cmp(&b)));
    let mut load = vec![0.0f64; count];
    let mut shard_of = vec![0; jobs.len()];
    for i in order {
        let least = (0..count)
            .min_by(|&a, &b| load[a].total_cmp(&load[b]).then(a.cmp(&b)))
            .expect("at least one shard");
        // A free job (no multibody) still counts, so they spread too.
        load[least] += cost[i].max(1e-6);
        shard_of[i] = least;
    }
    shard_of
}

/// A job of the whole run as the shards must agree on it: its name and a
/// checksum of what it runs (its file's text and the scenario as read, so a
/// `--full` shard and another differ).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct JobKey {
    /// `name` or `name[case]`.
    pub name: String,
    /// The scenario file.
    pub file: String,
    /// CRC-32 of the file's text and of the scenario as read.
    pub source_crc: u32,
}

impl JobKey {
    /// The key of `job`.
    pub fn of(job: &Job) -> Self {
        Self {
            name: job.name.clone(),
            file: job.file.clone(),
            source_crc: {
                let mut h = crc32fast::Hasher::new();
                h.update(job.source.as_bytes());
                let read = serde_json::to_string(&job.scenario).expect("scenarios serialise");
                h.update(read.as_bytes());
                h.finalize()
            },
        }
    }
}

/// What a shard leaves for the merge.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ShardResult {
    /// The monodrive version that ran it.
    pub version: String,
    /// Which shard.
    pub shard: Shard,
    /// Every job of the whole run, in order.
    pub run: Vec<JobKey>,
    /// This shard's records, each with its index in `run`.
    pub records: Vec<(usize, JobRecord)>,
    /// The shard's wall time \[s\].
    pub wall_seconds: f64,
    /// Whether every job of the shard ran (false when it was interrupted).
    pub complete: bool,
}

impl ShardResult {
    /// Writes it to `dir/`[`SHARD_FILE`] (atomically).
    pub fn write(&self, dir: &Path) -> Result<(), Error> {
        let mut bytes = Vec::new();
        ciborium::into_writer(self, &mut bytes).map_err(|e| Error::Io {
            file: dir.join(SHARD_FILE).display().to_string(),
            message: format!("cannot encode the shard: {e}"),
        })?;
        crate::output::write_atomically(&dir.join(SHARD_FILE), &bytes)
    }

    /// Reads `dir/`[`SHARD_FILE`].
    pub fn read(dir: &Path) -> Result<Self, Error> {
        let path = dir.join(SHARD_FILE);
        let bytes = std::fs::read(&path).map_err(|e| {
            refuse(
                dir,
                format!("cannot read {SHARD_FILE} ({e}): expected the --out of a `validate --shard K/N` run that finished"),
            )
        })?;
        ciborium::from_reader(bytes.as_slice())
            .map_err(|e| refuse(dir, format!("{SHARD_FILE} is not a monodrive shard ({e})")))
    }
}

/// The shards' records, checked to be one run: the same version, shard count
/// and jobs; every shard once; each holding exactly its share. Returns each
/// record with the directory that holds its plots and log, in the run's job
/// order, and the longest shard's wall time.
pub fn merge(shards: &[(PathBuf, ShardResult)]) -> Result<(Vec<(PathBuf, JobRecord)>, f64), Error> {
    let Some((first_dir, first)) = shards.first() else {
        return Err(Error::Argument {
            flag: "merge",
            value: String::new(),
            message: "expected at least one shard directory".into(),
        });
    };
    let mut seen: Vec<Option<&Path>> = vec![None; first.shard.count];
    for (dir, s) in shards {
        if s.version != first.version {
            return Err(refuse(
                dir,
                format!(
                    "made by monodrive {}, expected {} like {}",
                    s.version,
                    first.version,
                    first_dir.display()
                ),
            ));
        }
        if s.shard.count != first.shard.count {
            return Err(refuse(
                dir,
                format!(
                    "is shard {}, expected one of {} shards like {}",
                    s.shard,
                    first.shard.count,
                    first_dir.display()
                ),
            ));
        }
        if let Some(job) = differing_job(&first.run, &s.run) {
            return Err(refuse(
                dir,
                format!(
                    "ran other scenarios than {} ({job}): expected shards of one run",
                    first_dir.display()
                ),
            ));
        }
        if let Some(other) = seen[s.shard.index].replace(dir) {
            return Err(refuse(
                dir,
                format!(
                    "is shard {}, and so is {}: expected each shard once",
                    s.shard,
                    other.display()
                ),
            ));
        }
    }
    let missing: Vec<String> = (0..first.shard.count)
        .filter(|&k| seen[k].is_none())
        .map(|k| format!("{k}/{}", first.shard.count))
        .collect();
    if !missing.is_empty() {
        return Err(refuse(
            first_dir,
            format!(
                "shard(s) {} missing: expected all {}",
                missing.join(", "),
                first.shard.count
            ),
        ));
    }
    let mut records: Vec<Option<(PathBuf, JobRecord)>> = vec![None; first.run.len()];
    for (dir, s) in shards {
        check_complete(dir, s)?;
        for (i, r) in &s.records {
            let key = first.run.get(*i).filter(|k| k.name == r.report.name);
            if key.is_none() {
                return Err(refuse(
                    dir,
                    format!(
                        "record {i} ({:?}) is not job {i} of the run: expected an unedited shard",
                        r.report.name
                    ),
                ));
            }
            if let Some((other, _)) = records[*i].replace((dir.clone(), r.clone())) {
                return Err(refuse(
                    dir,
                    format!(
                        "holds {:?}, and so does {}: expected each job in one shard",
                        r.report.name,
                        other.display()
                    ),
                ));
            }
        }
    }
    if let Some(i) = records.iter().position(Option::is_none) {
        return Err(refuse(
            first_dir,
            format!(
                "no shard holds {:?}: expected every job in one shard",
                first.run[i].name
            ),
        ));
    }
    let wall = shards
        .iter()
        .map(|(_, s)| s.wall_seconds)
        .fold(0.0, f64::max);
    Ok((records.into_iter().flatten().collect(), wall))
}

/// The first job two runs disagree on, if any.
fn differing_job(a: &[JobKey], b: &[JobKey]) -> Option<String> {
    if a.len() != b.len() {
        return Some(format!("{} jobs against {}", b.len(), a.len()));
    }
    a.iter().zip(b).find(|(x, y)| x != y).map(|(x, y)| {
        format!(
            "job {:?} of {} against {:?} of {}",
            y.name, y.file, x.name, x.file
        )
    })
}

/// Refuses a shard that was interrupted before all its jobs ran.
fn check_complete(dir: &Path, s: &ShardResult) -> Result<(), Error> {
    if s.complete {
        return Ok(());
    }
    Err(refuse(
        dir,
        format!(
            "shard {} was interrupted and holds {} of its jobs: expected a shard that finished (run it again)",
            s.shard,
            s.records.len()
        ),
    ))
}

/// The error refusing the shard in `dir`.
fn refuse(dir: &Path, message: String) -> Error {
    Error::Shard {
        dir: dir.display().to_string(),
        message,
    }
}
