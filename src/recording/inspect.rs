//! `monodrive inspect`: a log's summary (topics, message counts, time range,
//! metadata, attachments) read with the `mcap` crate, and a check of its
//! structure — magic at both ends, chunk and attachment CRCs, the summary's
//! statistics and message indexes against the messages themselves, and every
//! message decoded with its channel's schema (protobuf through the schema's
//! own descriptors, with `prost-reflect`).

use crate::error::Error;
use prost_reflect::{DescriptorPool, DynamicMessage};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;

/// The largest log read \[bytes\]: the main job's longest is a few MB.
pub const MAX_LOG_BYTES: u64 = 1 << 30;

/// One topic of a log.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Topic {
    /// Its name.
    pub topic: String,
    /// Its schema's name.
    pub schema: String,
    /// Its message encoding.
    pub encoding: String,
    /// Messages on it.
    pub messages: u64,
}

/// What `inspect` reports.
#[derive(Debug, Clone, Serialize)]
pub struct LogSummary {
    /// The file.
    pub file: String,
    /// Every topic, by name.
    pub topics: Vec<Topic>,
    /// All messages.
    pub messages: u64,
    /// First and last log time \[ns since the Unix epoch\].
    pub time_range: (u64, u64),
    /// Chunks.
    pub chunks: u32,
    /// Metadata records by name.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// Attachments: (name, media type, bytes).
    pub attachments: Vec<(String, String, usize)>,
}

impl LogSummary {
    /// Duration of the log \[s\].
    pub fn duration(&self) -> f64 {
        (self.time_range.1 - self.time_range.0) as f64 * 1e-9
    }
}

impl fmt::Display for LogSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{}: {} messages on {} topics in {} chunks, {:.3} s (log time {} … {} ns)",
            self.file,
            self.messages,
            self.topics.len(),
            self.chunks,
            self.duration(),
            self.time_range.0,
            self.time_range.1
        )?;
        for t in &self.topics {
            writeln!(
                f,
                "  {:<32} {:>7}  {} ({})",
                t.topic, t.messages, t.schema, t.encoding
            )?;
        }
        for (name, record) in &self.metadata {
            writeln!(f, "metadata {name}:")?;
            for (k, v) in record {
                writeln!(f, "  {k} = {v}")?;
            }
        }
        for (name, media, size) in &self.attachments {
            writeln!(f, "attachment {name} ({media}, {size} bytes)")?;
        }
        Ok(())
    }
}

fn read(path: &Path) -> Result<Vec<u8>, Error> {
    crate::input::read_capped(path, MAX_LOG_BYTES).map_err(|e| Error::io(path, e))
}

fn bad(path: &Path, message: String) -> Error {
    Error::Io {
        file: path.display().to_string(),
        message: format!("not a valid MCAP log: {message}"),
    }
}

/// A log read once, with its framing checked once ([`super::framing::problems`]),
/// for [`Log::summary`] and [`Log::check`] to share.
pub struct Log {
    path: std::path::PathBuf,
    bytes: Vec<u8>,
    framing: Vec<String>,
}

impl Log {
    /// Reads the file at `path` and checks its framing.
    pub fn read(path: &Path) -> Result<Self, Error> {
        let bytes = read(path)?;
        Ok(Self {
            path: path.to_path_buf(),
            framing: super::framing::problems(&bytes),
            bytes,
        })
    }

    /// Its summary; an error naming the first framing problem if there is one
    /// (mcap's readers trust the framing, and can panic or allocate on a damaged one).
    pub fn summary(&self) -> Result<LogSummary, Error> {
        if let Some(problem) = self.framing.first() {
            return Err(bad(
                &self.path,
                format!("damaged: {problem} (inspect --check lists all)"),
            ));
        }
        summary_of(&self.bytes, &self.path)
    }

    /// Its check ([`check`]).
    pub fn check(&self) -> CheckReport {
        check_framed(&self.bytes, self.framing.clone())
    }
}

/// Reads a log's summary section (and its metadata and attachment records).
pub fn summarise(path: &Path) -> Result<LogSummary, Error> {
    Log::read(path)?.summary()
}

/// The summary of a log whose framing is sound.
fn summary_of(bytes: &[u8], path: &Path) -> Result<LogSummary, Error> {
    let summary = mcap::Summary::read(bytes)
        .map_err(|e| bad(path, e.to_string()))?
        .ok_or_else(|| bad(path, "it has no summary section".into()))?;
    let stats = summary
        .stats
        .as_ref()
        .ok_or_else(|| bad(path, "its summary has no statistics".into()))?;
    let mut topics: Vec<Topic> = summary
        .channels
        .values()
        .map(|c| Topic {
            topic: c.topic.clone(),
            schema: c.schema.as_ref().map_or(String::new(), |s| s.name.clone()),
            encoding: c.message_encoding.clone(),
            messages: stats
                .channel_message_counts
                .get(&c.id)
                .copied()
                .unwrap_or(0),
        })
        .collect();
    topics.sort_by(|a, b| a.topic.cmp(&b.topic));
    let mut metadata = BTreeMap::new();
    for index in &summary.metadata_indexes {
        let m = mcap::read::metadata(bytes, index).map_err(|e| bad(path, e.to_string()))?;
        metadata.insert(m.name, m.metadata);
    }
    let mut attachments = Vec::new();
    for index in &summary.attachment_indexes {
        let a = mcap::read::attachment(bytes, index).map_err(|e| bad(path, e.to_string()))?;
        attachments.push((a.name, a.media_type, a.data.len()));
    }
    Ok(LogSummary {
        file: path.display().to_string(),
        topics,
        messages: stats.message_count,
        time_range: (stats.message_start_time, stats.message_end_time),
        chunks: stats.chunk_count,
        metadata,
        attachments,
    })
}

/// Decodes one message with its schema: protobuf through the schema's
/// FileDescriptorSet (every byte must be a known field), JSON as JSON.
pub fn decode(
    schema: &mcap::Schema,
    encoding: &str,
    data: &[u8],
) -> Result<Option<DynamicMessage>, String> {
    match (encoding, schema.encoding.as_str()) {
        ("protobuf", "protobuf") => {
            let pool = DescriptorPool::decode(schema.data.as_ref())
                .map_err(|e| format!("schema {}: {e}", schema.name))?;
            let descriptor = pool
                .get_message_by_name(&schema.name)
                .ok_or_else(|| format!("schema {} does not describe a message {0}", schema.name))?;
            let message = DynamicMessage::decode(descriptor, data).map_err(|e| e.to_string())?;
            if message.unknown_fields().next().is_some() {
                return Err(format!("fields not in schema {}", schema.name));
            }
            Ok(Some(message))
        }
        ("json", _) => serde_json::from_slice::<serde_json::Value>(data)
            .map(|_| None)
            .map_err(|e| e.to_string()),
        (e, s) => Err(format!(
            "cannot decode message encoding {e:?} with schema encoding {s:?}"
        )),
    }
}

/// The outcome of [`check`].
#[derive(Debug, Clone, Serialize)]
pub struct CheckReport {
    /// Messages read.
    pub messages: u64,
    /// Messages decoded with their schema.
    pub decoded: u64,
    /// Index entries read from the chunks' message indexes.
    pub indexed: u64,
    /// What is wrong; empty for a valid file.
    pub problems: Vec<String>,
}

/// Checks a log's structure; problems are listed, not raised, so that one
/// run reports them all. I/O errors and unreadable files are errors.
///
/// The file's framing is checked first ([`super::framing::problems`]: magic,
/// record lengths, the data-section, summary and chunk CRCs, the summary
/// offsets), with every length bounded by the file's size, so that a damaged
/// length cannot make a reader allocate what the file cannot hold. A file whose
/// framing is damaged is reported as such and read no further.
pub fn check(path: &Path) -> Result<CheckReport, Error> {
    Ok(Log::read(path)?.check())
}

/// [`check`] of a log's bytes.
pub fn check_bytes(bytes: &[u8]) -> CheckReport {
    check_framed(bytes, super::framing::problems(bytes))
}

/// What a log's messages showed when read one by one.
struct Seen {
    messages: u64,
    decoded: u64,
    counts: BTreeMap<u16, u64>,
    first: u64,
    last: u64,
}

/// The check of a log given its framing's problems: reads no further if any.
fn check_framed(bytes: &[u8], framing: Vec<String>) -> CheckReport {
    let mut problems = framing;
    if !problems.is_empty() {
        return CheckReport {
            messages: 0,
            decoded: 0,
            indexed: 0,
            problems,
        };
    }
    let summary = match mcap::Summary::read(bytes) {
        Ok(Some(s)) => Some(s),
        Ok(None) => {
            problems.push("no summary section".into());
            None
        }
        Err(e) => {
            problems.push(format!("summary: {e}"));
            None
        }
    };
    let seen = read_messages(bytes, &mut problems);
    let mut indexed = 0u64;
    if let Some(summary) = &summary {
        check_statistics(summary, &seen, &mut problems);
        indexed = check_indexes(bytes, summary, &seen, &mut problems);
    }
    CheckReport {
        messages: seen.messages,
        decoded: seen.decoded,
        indexed,
        problems,
    }
}

/// Every message read and decoded by its channel's schema; one decoding
/// problem reported per channel.
fn read_messages(bytes: &[u8], problems: &mut Vec<String>) -> Seen {
    let mut seen = Seen {
        messages: 0,
        decoded: 0,
        counts: BTreeMap::new(),
        first: u64::MAX,
        last: 0,
    };
    let mut undecodable = std::collections::BTreeSet::new();
    match mcap::MessageStream::new(bytes) {
        Err(e) => problems.push(format!("cannot read messages: {e}")),
        Ok(stream) => {
            for m in stream {
                let m = match m {
                    Ok(m) => m,
                    Err(e) => {
                        problems.push(format!("after {} messages: {e}", seen.messages));
                        break;
                    }
                };
                seen.messages += 1;
                *seen.counts.entry(m.channel.id).or_default() += 1;
                (seen.first, seen.last) = (seen.first.min(m.log_time), seen.last.max(m.log_time));
                let Some(schema) = &m.channel.schema else {
                    problems.push(format!("{}: no schema", m.channel.topic));
                    continue;
                };
                match decode(schema, &m.channel.message_encoding, &m.data) {
                    Ok(_) => seen.decoded += 1,
                    Err(e) => {
                        if undecodable.insert(m.channel.id) {
                            problems.push(format!("{} at {} ns: {e}", m.channel.topic, m.log_time));
                        }
                    }
                }
            }
        }
    }
    seen
}

/// The summary's statistics against what the messages showed.
fn check_statistics(summary: &mcap::Summary, seen: &Seen, problems: &mut Vec<String>) {
    match &summary.stats {
        None => problems.push("no statistics in the summary".into()),
        Some(stats) => {
            if stats.message_count != seen.messages {
                problems.push(format!(
                    "statistics count {} messages, the file holds {}",
                    stats.message_count, seen.messages
                ));
            }
            if seen.messages > 0
                && (stats.message_start_time, stats.message_end_time) != (seen.first, seen.last)
            {
                problems.push(format!(
                    "statistics give the time range {}…{}, the messages {}…{}",
                    stats.message_start_time, stats.message_end_time, seen.first, seen.last
                ));
            }
            if stats.channel_message_counts != seen.counts {
                problems.push("per-channel message counts differ from the statistics".into());
            }
        }
    }
}

/// The chunk and message indexes, attachments and metadata the summary
/// points to; the number of messages the indexes list.
fn check_indexes(
    bytes: &[u8],
    summary: &mcap::Summary,
    seen: &Seen,
    problems: &mut Vec<String>,
) -> u64 {
    let mut indexed = 0u64;
    if summary.chunk_indexes.is_empty() && seen.messages > 0 {
        problems.push("no chunk indexes".into());
    }
    for index in &summary.chunk_indexes {
        match summary.read_message_indexes(bytes, index) {
            Err(e) => problems.push(format!(
                "chunk at {}: message index: {e}",
                index.chunk_start_offset
            )),
            Ok(entries) => {
                for e in entries.values().flatten() {
                    indexed += 1;
                    if e.log_time < index.message_start_time || e.log_time > index.message_end_time
                    {
                        problems.push(format!(
                            "chunk at {}: an index entry at {} ns lies outside the chunk's {}…{}",
                            index.chunk_start_offset,
                            e.log_time,
                            index.message_start_time,
                            index.message_end_time
                        ));
                    }
                }
            }
        }
    }
    if indexed != seen.messages {
        problems.push(format!(
            "message indexes list {indexed} messages, the file holds {}",
            seen.messages
        ));
    }
    for index in &summary.attachment_indexes {
        if let Err(e) = mcap::read::attachment(bytes, index) {
            problems.push(format!("attachment {}: {e}", index.name));
        }
    }
    for index in &summary.metadata_indexes {
        if let Err(e) = mcap::read::metadata(bytes, index) {
            problems.push(format!("metadata {}: {e}", index.name));
        }
    }
    indexed
}
