//! An MCAP file's framing, checked byte by byte before any reader trusts it,
//! so a flipped or truncated file is diagnosed, not read: every record's length within the file, every chunk decompressed
//! into no more than it claims (a claim bounded by the file's size) with its CRC,
//! the data-section and summary CRCs, and the summary-offset records. mcap's own
//! readers allocate a chunk's claimed size and can spin on a damaged zstd frame,
//! so `inspect --check` runs this first and reads no further when it fails.
//!
//! Layout (MCAP specification): magic, then records `opcode: u8, length: u64 LE,
//! body`; the data section ends with a DataEnd record, the summary section
//! follows, then the Footer record and the magic again.

/// How much larger than the whole file a chunk may claim to decompress to (zstd
/// on these logs gains 5–20×), and the most any chunk may claim \[bytes\].
const MAX_COMPRESSION_RATIO: u64 = 256;
const MAX_CHUNK: u64 = 1 << 30;

use mcap::records::op::{
    ATTACHMENT, ATTACHMENT_INDEX, CHANNEL, CHUNK, DATA_END, FOOTER, METADATA, METADATA_INDEX,
    SCHEMA, SUMMARY_OFFSET,
};
use std::io::{Read, Seek, SeekFrom, Write};
/// The footer record: opcode, length, summary_start, summary_offset_start, summary_crc.
const FOOTER_LEN: usize = 1 + 8 + 8 + 8 + 4;

/// One record: where it starts, its opcode, where its body starts and ends.
#[derive(Debug, Clone, Copy)]
struct Record {
    at: usize,
    opcode: u8,
    body: usize,
    end: usize,
}

/// Little-endian reads that fail past the end instead of panicking.
fn u32_at(bytes: &[u8], at: usize) -> Option<u32> {
    Some(u32::from_le_bytes(
        bytes.get(at..at.checked_add(4)?)?.try_into().ok()?,
    ))
}

fn u16_at(bytes: &[u8], at: usize) -> Option<u16> {
    Some(u16::from_le_bytes(
        bytes.get(at..at.checked_add(2)?)?.try_into().ok()?,
    ))
}

fn u64_at(bytes: &[u8], at: usize) -> Option<u64> {
    Some(u64::from_le_bytes(
        bytes.get(at..at.checked_add(8)?)?.try_into().ok()?,
    ))
}

/// The records from `from` up to `to`, or what is wrong with their framing.
fn records(bytes: &[u8], from: usize, to: usize) -> Result<Vec<Record>, String> {
    let mut out = Vec::new();
    let mut at = from;
    while at < to {
        let length = u64_at(bytes, at + 1)
            .ok_or_else(|| format!("record at byte {at}: its length runs past the file"))?;
        let end = (at as u64 + 9)
            .checked_add(length)
            .filter(|&end| end <= to as u64)
            .ok_or_else(|| format!("record at byte {at}: length {length} runs past byte {to}"))?
            as usize;
        out.push(Record {
            at,
            opcode: bytes[at],
            body: at + 9,
            end,
        });
        at = end;
    }
    Ok(out)
}

/// Puts the summary section's schema and channel records of the finished MCAP
/// `file` in id order, in place, and recomputes the summary CRC. The mcap
/// writer emits them in a `HashMap`'s order, so two identical runs would
/// otherwise differ in those bytes; each group keeps its length, so the
/// summary offsets stay true.
pub fn sort_summary(file: &mut std::fs::File) -> std::io::Result<()> {
    let len = file.seek(SeekFrom::End(0))?;
    let footer_at = len
        .checked_sub((mcap::MAGIC.len() + FOOTER_LEN) as u64)
        .ok_or_else(|| std::io::Error::other("not a finished MCAP"))?;
    let mut footer = [0u8; FOOTER_LEN];
    file.seek(SeekFrom::Start(footer_at))?;
    file.read_exact(&mut footer)?;
    let (Some(start), Some(offsets)) = (u64_at(&footer, 9), u64_at(&footer, 17)) else {
        unreachable!("the footer holds both fields")
    };
    if footer[0] != FOOTER || start == 0 || start > offsets || offsets > footer_at {
        return Ok(());
    }
    let mut tail = vec![0u8; (len - start) as usize - mcap::MAGIC.len()];
    file.seek(SeekFrom::Start(start))?;
    file.read_exact(&mut tail)?;
    let groups = records(&tail, 0, (offsets - start) as usize).map_err(std::io::Error::other)?;
    let mut sorted = tail.clone();
    let mut at = 0;
    for group in groups.chunk_by(|a, b| a.opcode == b.opcode) {
        let mut group = group.to_vec();
        if matches!(group[0].opcode, SCHEMA | CHANNEL) {
            group.sort_by_key(|r| u16_at(&tail, r.body));
        }
        for r in group {
            sorted[at..at + r.end - r.at].copy_from_slice(&tail[r.at..r.end]);
            at += r.end - r.at;
        }
    }
    let crc_at = sorted.len() - 4;
    if u32_at(&sorted, crc_at) != Some(0) {
        let crc = crc32fast::hash(&sorted[..crc_at]);
        sorted[crc_at..].copy_from_slice(&crc.to_le_bytes());
    }
    file.seek(SeekFrom::Start(start))?;
    file.write_all(&sorted)
}

/// Everything wrong with the file's framing; empty when it is sound.
pub fn problems(bytes: &[u8]) -> Vec<String> {
    let magic = mcap::MAGIC;
    if !bytes.starts_with(magic) {
        return vec!["no MCAP magic at the start".into()];
    }
    if !bytes.ends_with(magic) || bytes.len() < 2 * magic.len() + FOOTER_LEN {
        return vec!["no MCAP magic at the end (truncated?)".into()];
    }
    let footer = bytes.len() - magic.len() - FOOTER_LEN;
    if bytes[footer] != FOOTER || u64_at(bytes, footer + 1) != Some(20) {
        return vec![format!("no footer record at byte {footer}")];
    }
    let summary_start = u64_at(bytes, footer + 9).unwrap_or(0);
    let offsets_start = u64_at(bytes, footer + 17).unwrap_or(0);
    let summary_crc = u32_at(bytes, footer + 25).unwrap_or(0);
    let data_end = if summary_start == 0 {
        footer
    } else if summary_start as usize <= footer && summary_start >= magic.len() as u64 {
        summary_start as usize
    } else {
        return vec![format!(
            "the footer's summary_start {summary_start} lies outside the file"
        )];
    };
    // Every record up to the footer, as a linear reader walks them; the data
    // section is those before `summary_start`.
    let all = match records(bytes, magic.len(), footer) {
        Ok(r) => r,
        Err(e) => return vec![format!("records: {e}")],
    };
    let split = all.partition_point(|r| r.at < data_end);
    if all.get(split).is_some_and(|r| r.at != data_end)
        || (split == all.len() && data_end != footer)
    {
        return vec![format!(
            "the footer's summary_start {summary_start} is not a record boundary"
        )];
    }
    let (data, summary) = all.split_at(split);
    let mut problems = Vec::new();
    for r in &all {
        match r.opcode {
            CHUNK => problems.extend(chunk_problem(bytes, r)),
            ATTACHMENT => problems.extend(attachment_problem(bytes, r)),
            _ => {}
        }
    }
    match data.last() {
        Some(r) if r.opcode == DATA_END => {
            let saved = u32_at(bytes, r.body).unwrap_or(0);
            let computed = crc32fast::hash(&bytes[..r.at]);
            if saved != 0 && saved != computed {
                problems.push(format!(
                    "data section CRC {saved:#010x}, computed {computed:#010x}"
                ));
            }
        }
        _ => problems.push("the data section does not end with a DataEnd record".into()),
    }
    // The summary CRC covers the summary section (empty when there is none,
    // `data_end` then being the footer) and the footer's first two fields.
    let computed = crc32fast::hash(&bytes[data_end..footer + 25]);
    if summary_crc != 0 && summary_crc != computed {
        problems.push(format!(
            "summary CRC {summary_crc:#010x}, computed {computed:#010x}"
        ));
    }
    if summary
        .iter()
        .any(|r| matches!(r.opcode, CHUNK | ATTACHMENT | METADATA | DATA_END))
    {
        problems.push("the summary section holds a data record".into());
    }
    problems.extend(offset_problems(bytes, summary, offsets_start));
    problems.extend(index_problems(bytes, summary, data));
    problems
}

/// A chunk whose claimed size is beyond the bound, whose records do not
/// decompress into exactly that size, whose CRC does not match, or whose
/// records inside overrun its content.
fn chunk_problem(bytes: &[u8], r: &Record) -> Option<String> {
    let at = r.at;
    let fields = || -> Option<(u64, u32, &[u8], &[u8])> {
        let size = u64_at(bytes, r.body + 16)?;
        let crc = u32_at(bytes, r.body + 24)?;
        let name_len = u32_at(bytes, r.body + 28)? as usize;
        let name_at = r.body + 32;
        let name = bytes.get(name_at..name_at.checked_add(name_len)?)?;
        let data_at = name_at + name_len;
        let data_len = usize::try_from(u64_at(bytes, data_at)?).ok()?;
        let data = bytes.get(data_at + 8..(data_at + 8).checked_add(data_len)?)?;
        (data_at + 8 + data_len <= r.end).then_some((size, crc, name, data))
    };
    let Some((size, crc, compression, data)) = fields() else {
        return Some(format!(
            "chunk at byte {at}: its header runs past the record"
        ));
    };
    let bound = (bytes.len() as u64)
        .saturating_mul(MAX_COMPRESSION_RATIO)
        .min(MAX_CHUNK);
    if size > bound {
        return Some(format!(
            "chunk at byte {at}: claims {size} bytes uncompressed, more than {bound} (the file is {} bytes)",
            bytes.len()
        ));
    }
    let content = match compression {
        b"" => data.to_vec(),
        b"zstd" => match zstd::bulk::decompress(data, size as usize) {
            Ok(c) => c,
            Err(e) => return Some(format!("chunk at byte {at}: zstd: {e}")),
        },
        other => {
            return Some(format!(
                "chunk at byte {at}: compression {:?} is not supported",
                String::from_utf8_lossy(other)
            ))
        }
    };
    if content.len() as u64 != size {
        return Some(format!(
            "chunk at byte {at}: decompresses to {} bytes, claims {size}",
            content.len()
        ));
    }
    let computed = crc32fast::hash(&content);
    if crc != 0 && crc != computed {
        return Some(format!(
            "chunk at byte {at}: CRC {crc:#010x}, computed {computed:#010x}"
        ));
    }
    // The records inside: a reader reserves what each one's length claims.
    records(&content, 0, content.len())
        .err()
        .map(|e| format!("chunk at byte {at}, inside: {e}"))
}

/// An attachment record's fields must fill its body exactly: log and create
/// times, name, media type, data and CRC (mcap's parser slices by them).
fn attachment_problem(bytes: &[u8], r: &Record) -> Option<String> {
    let fits = || -> Option<bool> {
        let name_len = u32_at(bytes, r.body + 16)? as usize;
        let media_at = (r.body + 20).checked_add(name_len)?;
        let media_len = u32_at(bytes, media_at)? as usize;
        let data_at = (media_at + 4).checked_add(media_len)?;
        let data_len = usize::try_from(u64_at(bytes, data_at)?).ok()?;
        Some((data_at + 8).checked_add(data_len)?.checked_add(4)? == r.end)
    };
    (fits() != Some(true)).then(|| {
        format!(
            "attachment at byte {}: its fields do not fill the record",
            r.at
        )
    })
}

/// Each attachment and metadata index must point at a whole record of its kind
/// in the data section (its offset and length).
fn index_problems(bytes: &[u8], summary: &[Record], data: &[Record]) -> Vec<String> {
    let mut problems = Vec::new();
    for r in summary {
        let kind = match r.opcode {
            ATTACHMENT_INDEX => ATTACHMENT,
            METADATA_INDEX => METADATA,
            _ => continue,
        };
        let (Some(offset), Some(length)) = (u64_at(bytes, r.body), u64_at(bytes, r.body + 8))
        else {
            problems.push(format!("index at byte {}: truncated", r.at));
            continue;
        };
        let whole = data
            .iter()
            .any(|d| d.at as u64 == offset && (d.end - d.at) as u64 == length && d.opcode == kind);
        if !whole {
            problems.push(format!(
                "index at byte {}: bytes {offset}…+{length} are not a record of opcode {kind:#04x}",
                r.at
            ));
        }
    }
    problems
}

/// Each summary-offset record must point at a run of whole records of its
/// group's opcode within the summary section.
fn offset_problems(bytes: &[u8], summary: &[Record], offsets_start: u64) -> Vec<String> {
    let mut problems = Vec::new();
    for r in summary {
        if r.opcode != SUMMARY_OFFSET || (r.at as u64) < offsets_start {
            continue;
        }
        let group = bytes[r.body];
        let (Some(start), Some(length)) = (u64_at(bytes, r.body + 1), u64_at(bytes, r.body + 9))
        else {
            problems.push(format!("summary offset at byte {}: truncated", r.at));
            continue;
        };
        let end = start.saturating_add(length);
        let first = summary.iter().position(|s| s.at as u64 == start);
        let last = summary.iter().position(|s| s.end as u64 == end);
        let whole = match (first, last) {
            (Some(a), Some(b)) if a <= b => summary[a..=b].iter().all(|s| s.opcode == group),
            _ => false,
        };
        if !whole {
            problems.push(format!(
                "summary offset at byte {}: bytes {start}…{end} are not whole records of opcode {group:#04x}",
                r.at
            ));
        }
    }
    problems
}
