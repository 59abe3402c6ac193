//! MCAP logs: every written file read back with the `mcap` crate,
//! every message decoded with its schema; counts, time range, metadata and
//! attachments against the run; a diverged run's file; reproducible bytes;
//! `inspect --check` on damaged files.

use monodrive::recording::inspect::{self, decode};
use monodrive::recording::{write_job, write_sim, EPOCH_NS};
use monodrive::robot::{generate_urdf, LoadOptions, Robot};
use monodrive::run::{simulate, SimRequest};
use monodrive::scenario::{load_files, Job};
use monodrive::validate::{run_job, JobOutput};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn job(name: &str) -> Job {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/scenarios/good")
        .join(name);
    load_files(&[path], Default::default()).unwrap().remove(0)
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("monodrive-recording-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Every message of a file by topic: (log time, decoded fields as f64 where numeric).
fn messages(path: &Path) -> BTreeMap<String, Vec<(u64, prost_reflect::DynamicMessage)>> {
    let bytes = std::fs::read(path).unwrap();
    let mut out: BTreeMap<String, Vec<_>> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let schema = m.channel.schema.as_ref().unwrap();
        let decoded = decode(schema, &m.channel.message_encoding, &m.data)
            .unwrap_or_else(|e| panic!("{}: {e}", m.channel.topic))
            .unwrap();
        out.entry(m.channel.topic.clone())
            .or_default()
            .push((m.log_time, decoded));
    }
    out
}

/// The messages of a file's `/log` lines.
fn log_lines(
    by_topic: &BTreeMap<String, Vec<(u64, prost_reflect::DynamicMessage)>>,
) -> Vec<String> {
    by_topic["/log"]
        .iter()
        .map(|(_, m)| {
            m.get_field_by_name("message")
                .unwrap()
                .as_str()
                .unwrap()
                .to_string()
        })
        .collect()
}

fn field(m: &prost_reflect::DynamicMessage, name: &str) -> f64 {
    m.get_field_by_name(name)
        .and_then(|v| v.as_f64())
        .unwrap_or_else(|| panic!("no f64 field {name}"))
}

fn logged(job: &Job, name: &str) -> (JobOutput, PathBuf) {
    let out = run_job(job, &|_| {});
    let path = temp(name);
    write_job(&path, &out).unwrap();
    (out, path)
}

#[test]
fn a_log_reads_back_with_every_sample_metadata_and_attachment() {
    let job = job("small.toml");
    let (out, path) = logged(&job, "small.mcap");
    let check = inspect::check(&path).unwrap();
    assert!(check.problems.is_empty(), "{:?}", check.problems);
    assert_eq!(check.decoded, check.messages);
    assert_eq!(check.indexed, check.messages);

    let by_topic = messages(&path);
    let run = |name: &str| {
        out.trajectories
            .iter()
            .find(|t| t.run.name() == name)
            .unwrap()
    };
    for (topic, run_name) in [
        ("/multibody/state", "multibody"),
        ("/multibody/tf", "multibody"),
        ("/reduced/derived/state", "derived"),
        ("/reduced/as_printed/state", "as_printed"),
        ("/compare/derived/error", "derived"),
        ("/reduced/tf", "derived"),
    ] {
        assert_eq!(
            by_topic[topic].len(),
            run(run_name).samples.len(),
            "{topic}"
        );
    }
    // The states are the samples, field for field, at their simulated time.
    let mb = run("multibody");
    for ((time, m), s) in by_topic["/multibody/state"].iter().zip(&mb.samples) {
        assert_eq!(*time, EPOCH_NS + (s.t * 1e9).round() as u64);
        for (name, value) in [
            ("x", s.x),
            ("theta", s.theta),
            ("r1", s.r1),
            ("motor_work", s.motor_work),
        ] {
            assert_eq!(field(m, name), value, "{name} at {}", s.t);
        }
    }
    // Errors are the differences of the two runs' samples.
    let derived = run("derived");
    let (_, e) = &by_topic["/compare/derived/error"][100];
    let (a, b) = (&derived.samples[100], &mb.samples[100]);
    assert_eq!(field(e, "position"), (a.x - b.x).hypot(a.y - b.y));
    assert_eq!(field(e, "heading"), a.theta - b.theta);
    // One transform per URDF link, whose names the frames carry, and the
    // footprint: under the shaft centre, turned by the heading only.
    let (_, tf) = &by_topic["/multibody/tf"][100];
    let transforms = tf.get_field_by_name("transforms").unwrap();
    let transforms = transforms.as_list().unwrap();
    assert_eq!(transforms.len(), mb.links.links.len() + 1);
    let footprint = transforms.last().unwrap().as_message().unwrap();
    let child = footprint.get_field_by_name("child_frame_id").unwrap();
    assert_eq!(child.as_str(), Some("multibody/footprint"));
    let part = |name: &str, axis: &str| {
        let v = footprint.get_field_by_name(name).unwrap();
        field(v.as_message().unwrap(), axis)
    };
    assert_eq!(
        (part("translation", "x"), part("translation", "z")),
        (b.x, 0.0)
    );
    assert!((2.0 * part("rotation", "z").atan2(part("rotation", "w")) - b.theta).abs() < 1e-12);

    let summary = inspect::summarise(&path).unwrap();
    assert_eq!(summary.time_range, (EPOCH_NS, EPOCH_NS + 1_500_000_000));
    assert_eq!(summary.metadata["scenario"]["name"], "small");
    assert_eq!(summary.metadata["parameters"]["feet"], "16");
    assert_eq!(
        summary.metadata["verdicts"]["derived vs multibody"],
        "PASS (expected pass)"
    );
    let bytes = std::fs::read(&path).unwrap();
    let mcap_summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let attachment = |name: &str| {
        let index = mcap_summary
            .attachment_indexes
            .iter()
            .find(|a| a.name == name)
            .unwrap_or_else(|| panic!("no attachment {name}"));
        mcap::read::attachment(&bytes, index)
            .unwrap()
            .data
            .into_owned()
    };
    assert_eq!(
        attachment("robot.urdf"),
        generate_urdf(&job.scenario.robot).into_bytes()
    );
    assert_eq!(attachment("small.toml"), job.source.into_bytes());
    let (_, description) = &by_topic["/robot_description"][0];
    assert_eq!(
        description
            .get_field_by_name("data")
            .unwrap()
            .as_str()
            .unwrap(),
        generate_urdf(&job.scenario.robot)
    );
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn a_sim_of_a_urdf_file_logs_its_frames_states_and_summary() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("robot/monodrive.urdf");
    let robot = Robot::from_file(&file, LoadOptions::default(), 9.81).unwrap();
    let request = SimRequest {
        duration: 1.0,
        d: 0.2,
        ..SimRequest::default()
    };
    let run = simulate(&robot, &request).unwrap();
    let path = temp("sim.mcap");
    write_sim(&path, &robot, &request, &run).unwrap();
    let check = inspect::check(&path).unwrap();
    assert!(check.problems.is_empty(), "{:?}", check.problems);
    let by_topic = messages(&path);
    assert_eq!(by_topic["/multibody/state"].len(), run.samples.len());
    assert_eq!(by_topic["/multibody/tf"].len(), run.samples.len());
    let (_, last) = by_topic["/multibody/state"].last().unwrap();
    let end = run.samples.last().unwrap();
    assert_eq!((field(last, "x"), field(last, "r2")), (end.x, end.r2));
    // The root's world transform is the shaft's logged pose.
    let (_, tf) = by_topic["/multibody/tf"].last().unwrap();
    let transforms = tf.get_field_by_name("transforms").unwrap();
    let root = &transforms.as_list().unwrap()[0];
    let root = root.as_message().unwrap();
    let translation = root.get_field_by_name("translation").unwrap();
    let x = field(translation.as_message().unwrap(), "x");
    assert_eq!(x, run.links.poses.last().unwrap()[0][0]);
    let summary = inspect::summarise(&path).unwrap();
    assert_eq!(summary.metadata["sim"]["d"], "0.2");
    assert_eq!(summary.metadata["sim"]["urdf"], file.display().to_string());
    let logs = log_lines(&by_topic);
    assert!(
        logs.iter().any(|l| l.starts_with("r1, r2")),
        "the summary is logged: {logs:?}"
    );
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn a_diverged_run_leaves_a_valid_file_with_what_it_logged() {
    let (out, path) = logged(&job("diverging.toml"), "diverging.mcap");
    let check = inspect::check(&path).unwrap();
    assert!(check.problems.is_empty(), "{:?}", check.problems);
    let by_topic = messages(&path);
    let mb = out
        .trajectories
        .iter()
        .find(|t| t.run.name() == "multibody")
        .unwrap();
    assert!(mb.samples.len() < 50, "the multibody was stopped early");
    assert_eq!(by_topic["/multibody/state"].len(), mb.samples.len());
    let logs = log_lines(&by_topic);
    assert!(
        logs.iter().any(|l| l.contains("multibody DIVERGED")),
        "{logs:?}"
    );
    std::fs::remove_file(&path).unwrap();
}

/// Every message as (topic, log time, bytes), every metadata record and attachment.
type Content = (
    Vec<(String, u64, Vec<u8>)>,
    BTreeMap<String, BTreeMap<String, String>>,
    Vec<Vec<u8>>,
);

fn content(path: &Path) -> Content {
    let bytes = std::fs::read(path).unwrap();
    let messages = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            (m.channel.topic.clone(), m.log_time, m.data.into_owned())
        })
        .collect();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let attachments = summary
        .attachment_indexes
        .iter()
        .map(|i| mcap::read::attachment(&bytes, i).unwrap().data.into_owned())
        .collect();
    (
        messages,
        inspect::summarise(path).unwrap().metadata,
        attachments,
    )
}

#[test]
fn the_same_run_logs_the_same_messages() {
    // Byte-identical files are out of reach: the mcap writer orders the
    // summary's schema and channel records by a HashMap. Every record's
    // content is reproducible.
    let job = job("small.toml");
    let (a, b) = (temp("a.mcap"), temp("b.mcap"));
    write_job(&a, &run_job(&job, &|_| {})).unwrap();
    write_job(&b, &run_job(&job, &|_| {})).unwrap();
    let (ca, cb) = (content(&a), content(&b));
    assert!(!ca.0.is_empty());
    assert!(ca == cb, "the logs differ");
    std::fs::remove_file(&a).unwrap();
    std::fs::remove_file(&b).unwrap();
}

#[test]
fn check_finds_truncation_and_corruption_and_inspect_names_a_bad_file() {
    let (_, path) = logged(&job("small.toml"), "damaged.mcap");
    let bytes = std::fs::read(&path).unwrap();
    let truncated = temp("truncated.mcap");
    std::fs::write(&truncated, &bytes[..bytes.len() / 2]).unwrap();
    let report = inspect::check(&truncated).unwrap();
    assert!(
        report
            .problems
            .iter()
            .any(|p| p.contains("magic at the end")),
        "{:?}",
        report.problems
    );
    assert!(inspect::summarise(&truncated).is_err());
    // Flip a byte inside the first chunk's compressed records: its CRC no longer holds.
    let mut corrupt = bytes.clone();
    corrupt[200] ^= 0x55;
    let corrupted = temp("corrupt.mcap");
    std::fs::write(&corrupted, &corrupt).unwrap();
    let report = inspect::check(&corrupted).unwrap();
    assert!(!report.problems.is_empty(), "a flipped byte went unnoticed");
    let not_mcap =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/scenarios/good/small.toml");
    let err = inspect::summarise(&not_mcap).unwrap_err().to_string();
    assert!(
        err.contains("small.toml") && err.contains("not a valid MCAP log"),
        "{err}"
    );
    for p in [path, truncated, corrupted] {
        std::fs::remove_file(p).unwrap();
    }
}

#[test]
fn every_single_byte_flip_of_a_log_is_reported() {
    // Fig. 3.4's log (kinetostatics only, 43 KB): small enough to flip every byte.
    let fig_3_4 = monodrive::scenario::catalog(Some("fig-3.4"))
        .unwrap()
        .remove(0);
    let (_, path) = logged(&fig_3_4, "flips.mcap");
    let bytes = std::fs::read(&path).unwrap();
    assert!(monodrive::recording::framing::problems(&bytes).is_empty());
    for at in 0..bytes.len() {
        let mut damaged = bytes.clone();
        damaged[at] ^= 0x24;
        assert!(
            !monodrive::recording::framing::problems(&damaged).is_empty(),
            "a flip at byte {at} of {} went unnoticed",
            bytes.len()
        );
    }
    std::fs::remove_file(path).unwrap();
}

#[test]
fn a_claimed_chunk_size_beyond_the_file_is_refused_without_allocating_it() {
    let (_, path) = logged(&job("small.toml"), "claims.mcap");
    let mut bytes = std::fs::read(&path).unwrap();
    // The first chunk: magic, header record, then the chunk (opcode 0x06) whose
    // uncompressed_size follows its opcode, length and two timestamps.
    let header_len = u64::from_le_bytes(bytes[9..17].try_into().unwrap()) as usize;
    let chunk = mcap::MAGIC.len() + 9 + header_len;
    assert_eq!(bytes[chunk], 0x06, "a chunk follows the header");
    let size_at = chunk + 9 + 16;
    for claim in [1u64 << 31, 0x0031_0000_0000_0000] {
        bytes[size_at..size_at + 8].copy_from_slice(&claim.to_le_bytes());
        let damaged = temp("claims-damaged.mcap");
        std::fs::write(&damaged, &bytes).unwrap();
        let report = inspect::check(&damaged).unwrap();
        assert!(
            report
                .problems
                .iter()
                .any(|p| p.contains(&format!("claims {claim} bytes uncompressed, more than"))),
            "claim {claim}: {:?}",
            report.problems
        );
    }
    std::fs::remove_file(path).unwrap();
}

#[test]
fn damaged_logs_found_by_fuzzing_are_reported_not_a_panic_or_an_abort() {
    // Found by the `inspect` fuzz target, on files whose CRCs are zeroed ("not
    // available"): an attachment record shorter than its fields say (mcap's
    // parser sliced past it), and a record inside a chunk claiming 1.4e17 bytes
    // (mcap's linear reader tried to reserve them).
    for (file, expected) in [
        (
            "attachment_fields.mcap",
            "attachment at byte 41230: its fields do not fill the record",
        ),
        (
            "chunk_record_overrun.mcap",
            "chunk at byte 66, inside: record at byte 37340",
        ),
    ] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data/bad")
            .join(file);
        let report = inspect::check(&path).unwrap();
        assert!(
            report.problems.iter().any(|p| p.contains(expected)),
            "{file}: {:?}",
            report.problems
        );
        let err = inspect::summarise(&path).unwrap_err().to_string();
        assert!(err.contains("damaged:"), "{file}: {err}");
    }
}
