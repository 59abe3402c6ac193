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

/// The first bytes of [`SHARD_FILE`]; the format's version is its last byte.
const MAGIC: &[u8; 8] = b"MDSHARD\x02";

/// The largest [`SHARD_FILE`] read \[bytes\]: the main job's whole run is a few MB.
pub const MAX_SHARD_BYTES: u64 = 1 << 30;

/// The most jobs a run's key list may hold.
const MAX_JOBS: usize = 1_000_000;

/// The file's body: the result with each record sealed by its own checksum,
/// so a damaged record is named, not merged.
#[derive(Serialize, Deserialize)]
struct ShardFile {
    version: String,
    shard: Shard,
    run: Vec<JobKey>,
    records: Vec<SealedRecord>,
    wall_seconds: f64,
    complete: bool,
}

/// A record as written: its index in the run, CRC-32 of its CBOR, the CBOR.
#[derive(Serialize, Deserialize)]
struct SealedRecord {
    index: usize,
    crc: u32,
    cbor: ciborium::Value,
}

impl ShardResult {
    /// Writes it to `dir/`[`SHARD_FILE`] (atomically): [`MAGIC`], the CBOR
    /// body with every record sealed, and CRC-32 of all that before it.
    pub fn write(&self, dir: &Path) -> Result<(), Error> {
        let path = dir.join(SHARD_FILE);
        let encode_error = |e: String| Error::Io {
            file: path.display().to_string(),
            message: format!("cannot encode the shard: {e}"),
        };
        let records = self
            .records
            .iter()
            .map(|(index, record)| {
                let mut cbor = Vec::new();
                ciborium::into_writer(record, &mut cbor)
                    .map_err(|e| encode_error(e.to_string()))?;
                Ok(SealedRecord {
                    index: *index,
                    crc: crc32fast::hash(&cbor),
                    cbor: ciborium::Value::Bytes(cbor),
                })
            })
            .collect::<Result<Vec<_>, Error>>()?;
        let file = ShardFile {
            version: self.version.clone(),
            shard: self.shard,
            run: self.run.clone(),
            records,
            wall_seconds: self.wall_seconds,
            complete: self.complete,
        };
        let mut bytes = MAGIC.to_vec();
        ciborium::into_writer(&file, &mut bytes).map_err(|e| encode_error(e.to_string()))?;
        let crc = crc32fast::hash(&bytes);
        bytes.extend_from_slice(&crc.to_le_bytes());
        crate::output::write_atomically(&path, &bytes)
    }

    /// Reads `dir/`[`SHARD_FILE`] as untrusted input: its size checked before
    /// it is read, its checksum and each record's before anything is decoded,
    /// every count and index bounded, and every name a record gives a file
    /// checked to stay inside its folder.
    pub fn read(dir: &Path) -> Result<Self, Error> {
        let path = dir.join(SHARD_FILE);
        let bytes = crate::input::read_capped(&path, MAX_SHARD_BYTES).map_err(|e| {
            refuse(
                dir,
                format!("cannot read {SHARD_FILE} ({e}): expected the --out of a `validate --shard K/N` run that finished"),
            )
        })?;
        Self::decode(&bytes, dir)
    }

    /// Decodes the bytes of `dir`'s [`SHARD_FILE`], checked as [`Self::read`] says.
    pub fn decode(bytes: &[u8], dir: &Path) -> Result<Self, Error> {
        let not_a_shard = |why: String| {
            refuse(
                dir,
                format!("{SHARD_FILE} is not a monodrive shard ({why})"),
            )
        };
        let body = unseal(bytes).map_err(not_a_shard)?;
        let mut reader = body;
        let file: ShardFile =
            ciborium::from_reader(&mut reader).map_err(|e| not_a_shard(e.to_string()))?;
        if !reader.is_empty() {
            return Err(not_a_shard(format!(
                "{} bytes after its records",
                reader.len()
            )));
        }
        check_counts(&file).map_err(|why| refuse(dir, why))?;
        let records = file
            .records
            .iter()
            .map(|r| open_record(r, &file.run).map(|record| (r.index, record)))
            .collect::<Result<Vec<_>, String>>()
            .map_err(|why| refuse(dir, why))?;
        Ok(Self {
            version: file.version,
            shard: file.shard,
            run: file.run,
            records,
            wall_seconds: file.wall_seconds,
            complete: file.complete,
        })
    }
}

/// The body of a shard file: after [`MAGIC`], before the CRC-32 that must
/// match everything before it (so a flipped or appended byte fails).
fn unseal(bytes: &[u8]) -> Result<&[u8], String> {
    if bytes.len() < MAGIC.len() + 4 || &bytes[..MAGIC.len()] != MAGIC {
        return Err(format!(
            "expected it to start with {:?}",
            String::from_utf8_lossy(MAGIC)
        ));
    }
    let (sealed, crc) = bytes.split_at(bytes.len() - 4);
    let crc = u32::from_le_bytes(crc.try_into().expect("4 bytes"));
    if crc32fast::hash(sealed) != crc {
        return Err("its checksum does not match: the file was damaged or edited".into());
    }
    Ok(&sealed[MAGIC.len()..])
}

/// Refuses counts and indices out of range before any is used to index or allocate.
fn check_counts(file: &ShardFile) -> Result<(), String> {
    let Shard { index, count } = file.shard;
    if count == 0 || count > MAX_SHARDS || index >= count {
        return Err(format!(
            "claims to be shard {index} of {count}: expected 0 ≤ K < N ≤ {MAX_SHARDS}"
        ));
    }
    if file.run.len() > MAX_JOBS || file.records.len() > file.run.len() {
        return Err(format!(
            "holds {} records of a run of {} jobs: expected at most one record per job and at most {MAX_JOBS} jobs",
            file.records.len(),
            file.run.len()
        ));
    }
    Ok(())
}

/// A sealed record, checked: its checksum, its index in `run`, that its job
/// is the run's job there, and that the files it names stay in their folders.
fn open_record(sealed: &SealedRecord, run: &[JobKey]) -> Result<JobRecord, String> {
    let i = sealed.index;
    let key = run.get(i).ok_or_else(|| {
        format!(
            "record {i}: expected an index below the run's {} jobs",
            run.len()
        )
    })?;
    let ciborium::Value::Bytes(cbor) = &sealed.cbor else {
        return Err(format!(
            "record {i} ({:?}): expected its CBOR bytes",
            key.name
        ));
    };
    if crc32fast::hash(cbor) != sealed.crc {
        return Err(format!(
            "record {i} ({:?}): its checksum does not match: expected an unedited shard",
            key.name
        ));
    }
    let mut reader = cbor.as_slice();
    let record: JobRecord = ciborium::from_reader(&mut reader)
        .map_err(|e| format!("record {i} ({:?}) does not decode: {e}", key.name))?;
    if !reader.is_empty() || JobKey::of(&record.job) != *key || record.report.name != key.name {
        return Err(format!(
            "record {i} ({:?}) is not job {i} of the run: expected an unedited shard",
            record.report.name
        ));
    }
    if let Some(bad) = record.plots.iter().find(|p| !is_plain_file_name(p)) {
        return Err(format!(
            "record {i} ({:?}) names plot {bad:?}: expected a file name inside plots/ (no separators, `..` or control characters)",
            key.name
        ));
    }
    Ok(record)
}

/// Whether `name` is one file name of the kind the harness writes: ASCII
/// letters, digits, `-`, `_` and `.`, not starting with a dot, 1–255 bytes.
pub fn is_plain_file_name(name: &str) -> bool {
    (1..=255).contains(&name.len())
        && !name.starts_with('.')
        && name
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b"-_.".contains(&b))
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
        // Each index is below the run's length and names its job (`read`).
        for (i, r) in &s.records {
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
