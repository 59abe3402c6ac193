//! Writing a log: a [`Recording`] (what any run logs: the robot, its
//! trajectories, what to say at the start and the end, metadata and
//! attachments) to one MCAP file, atomically. A validation job's log and a
//! `monodrive sim` run's are both recordings.

use super::channels::{log_recording, Channels};
use super::EPOCH_NS;
use crate::error::Error;
use crate::multibody::Settings;
use crate::robot::{Description, LoadOptions, Robot};
use crate::run::{Outcome, Trajectory};
use crate::run::{PassiveRun, SimRequest, SimRun};
use crate::scenario::RunId;
use crate::validate::JobOutput;
use foxglove::messages::log::Level;
use foxglove::{Context, McapAttachment, McapCompression, McapWriteOptions};
use std::borrow::Cow;
use std::collections::BTreeMap;
use std::path::Path;

/// What one log holds, whatever run made it.
pub struct Recording<'a> {
    /// The robot's URDF (logged and attached).
    pub urdf: &'a str,
    /// How the URDF was loaded: its visual meshes are found the same way.
    pub options: &'a LoadOptions,
    /// What the reduced runs' ghosts are drawn from (None when there are none).
    pub description: Option<&'a Description>,
    /// The runs, the multibody's (if any) among them.
    pub trajectories: &'a [Trajectory],
    /// The ground's slope \[rad\] ([`crate::multibody::Settings::slope`]):
    /// the runs are in the ground's frame, `world`, drawn inclined under a
    /// gravity-level [`scene::LEVEL`] frame when it is not 0.
    pub slope: f64,
    /// `/log` lines at t = 0: what ran, with what.
    pub preamble: Vec<String>,
    /// `/log` lines at the end (the verdicts), with their levels.
    pub closing: Vec<(Level, String)>,
    /// Metadata records, by name.
    pub metadata: Vec<(&'static str, BTreeMap<String, String>)>,
    /// Attachments besides `robot.urdf`: (name, media type, bytes).
    pub attachments: Vec<(String, &'static str, &'a [u8])>,
}

/// Writes each job's log to `dir/<job>.mcap`, as [`crate::validate::validate`]
/// calls it after each job (`dir` is created first).
pub fn log_writer(
    dir: &Path,
) -> Result<impl Fn(&JobOutput) -> Result<(), Error> + Sync + '_, Error> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    Ok(move |out: &JobOutput| write_job(&dir.join(format!("{}.mcap", out.job.stem())), out))
}

/// Writes one job's log to `path` (replacing it atomically: a reader sees the old
/// log or the complete new one); nothing for a job that made no robot (its
/// report says why).
pub fn write_job(path: &Path, out: &JobOutput) -> Result<(), Error> {
    match job_recording(out) {
        Some(recording) => write_recording(path, &recording),
        None => Ok(()),
    }
}

/// A validation job's recording: its runs, what ran with what, the
/// verdicts, its scenario file attached; None for a job that made no robot.
fn job_recording(out: &JobOutput) -> Option<Recording<'_>> {
    let robot = out.robot.as_ref()?;
    let s = &out.job.scenario;
    let runs: Vec<String> = out.trajectories.iter().map(|t| t.run.name()).collect();
    let (closing, verdicts) = verdict_lines(out);
    let scenario = with_version([
        ("name", out.report.name.clone()),
        ("file", out.report.file.clone()),
        ("thesis", s.thesis.clone()),
        ("note", s.note.clone()),
        ("runs", runs.join(", ")),
    ]);
    let parameters: BTreeMap<String, String> = match &s.urdf {
        Some(_) => BTreeMap::from([
            ("urdf".to_string(), robot.file.clone()),
            ("g".to_string(), robot.g.to_string()),
        ]),
        None => toml::Table::try_from(&s.robot)
            .map(|t| t.into_iter().map(|(k, v)| (k, v.to_string())).collect())
            .unwrap_or_default(),
    };
    let scenario_file = Path::new(&out.job.file)
        .file_name()
        .and_then(|f| f.to_str())
        .unwrap_or("scenario.toml");
    Some(Recording {
        urdf: &robot.urdf,
        options: &robot.options,
        description: Some(&robot.description),
        trajectories: &out.trajectories,
        slope: s.dynamic.as_ref().map_or(0.0, |d| d.slope),
        preamble: vec![
            format!("{}: {} ({})", out.report.name, s.thesis, out.report.file),
            format!("parameters: {}", listed(&parameters)),
            format!("runs: {}", runs.join(", ")),
        ],
        closing,
        metadata: vec![
            ("scenario", scenario),
            ("parameters", parameters),
            ("verdicts", verdicts),
        ],
        attachments: vec![(
            scenario_file.to_string(),
            "application/toml",
            out.job.source.as_bytes(),
        )],
    })
}

/// Writes a `monodrive sim` run's log to `path`: the multibody's frames and
/// state, the request at the start, the summary at the end, and the request
/// as the `sim` metadata.
pub fn write_sim(
    path: &Path,
    robot: &Robot,
    request: &SimRequest,
    run: &SimRun,
) -> Result<(), Error> {
    let trajectory = [Trajectory {
        run: RunId::Multibody,
        samples: run.samples.clone(),
        links: run.links.clone(),
        outcome: Outcome::Finished,
        wall_seconds: 0.0,
    }];
    let summary = run.to_string();
    let recording = sim_recording(robot, request, &trajectory, Some(run.drive_start));
    write_recording(
        path,
        &Recording {
            closing: closing(&summary),
            ..recording
        },
    )
}

/// A `monodrive sim` run's recording, without its closing lines:
/// `trajectories` (the multibody's), the request at the start (the drive's
/// start when known) and as the `sim` metadata.
pub(super) fn sim_recording<'a>(
    robot: &'a Robot,
    request: &SimRequest,
    trajectories: &'a [Trajectory],
    drive_start: Option<f64>,
) -> Recording<'a> {
    let law = serde_json::to_string(&request.law).unwrap_or_default();
    let start = drive_start.map_or("t_drive".into(), |t| format!("{t:.3} s"));
    let drive = format!(
        "sim of {}: carriage held at d = {} m, α_d = {}·(t − {start}) rad, motor law {law}, dt = {} s",
        robot.file, request.d, request.alpha_rate, request.settings.dt
    );
    let metadata = with_version([
        ("urdf", robot.file.clone()),
        ("d", request.d.to_string()),
        ("alpha_rate", request.alpha_rate.to_string()),
        (
            "drive_start",
            drive_start.map_or(String::new(), |t| t.to_string()),
        ),
        ("duration", request.duration.to_string()),
        ("law", law),
        ("dt", request.settings.dt.to_string()),
        ("g", robot.g.to_string()),
    ]);
    Recording {
        urdf: &robot.urdf,
        options: &robot.options,
        description: Some(&robot.description),
        trajectories,
        slope: request.settings.slope,
        preamble: vec![drive],
        closing: Vec::new(),
        metadata: vec![("sim", metadata)],
        attachments: Vec::new(),
    }
}

/// Writes a passive run of any URDF (`urdf`, loaded from `file` with
/// `options`) to `path`: its link frames and geometry, what ran at the start
/// and its summary at the end.
pub fn write_passive(
    path: &Path,
    urdf: &str,
    file: &str,
    options: &LoadOptions,
    settings: &Settings,
    run: &PassiveRun,
) -> Result<(), Error> {
    let trajectory = Trajectory {
        run: RunId::Multibody,
        samples: Vec::new(),
        links: run.links.clone(),
        outcome: Outcome::Finished,
        wall_seconds: 0.0,
    };
    let summary = run.to_string();
    let metadata = with_version([
        ("urdf", file.to_string()),
        ("mode", "passive".to_string()),
        ("dt", settings.dt.to_string()),
        ("g", run.g.to_string()),
    ]);
    let recording = Recording {
        urdf,
        options,
        description: None,
        trajectories: std::slice::from_ref(&trajectory),
        slope: 0.0,
        preamble: vec![format!(
            "passive run of {file} ({:?}): joints free, gravity {} m/s², on the ground",
            run.name, run.g
        )],
        closing: closing(&summary),
        metadata: vec![("sim", metadata)],
        attachments: Vec::new(),
    };
    write_recording(path, &recording)
}

/// A run summary's lines, each an info line for the end of the log.
pub(super) fn closing(summary: &str) -> Vec<(Level, String)> {
    summary
        .lines()
        .map(|l| (Level::Info, l.to_string()))
        .collect()
}

/// A metadata record: `pairs`, and the crate's version.
fn with_version<const N: usize>(pairs: [(&str, String); N]) -> BTreeMap<String, String> {
    let version = ("monodrive", env!("CARGO_PKG_VERSION").to_string());
    pairs
        .into_iter()
        .chain(std::iter::once(version))
        .map(|(k, v)| (k.to_string(), v))
        .collect()
}

/// A record as one line: "key = value, …".
fn listed(record: &BTreeMap<String, String>) -> String {
    let pairs: Vec<String> = record.iter().map(|(k, v)| format!("{k} = {v}")).collect();
    pairs.join(", ")
}

/// A job's verdicts as `/log` lines (a warning when not as expected) and as
/// the `verdicts` metadata (each verdict, and each bounded metric with its bound).
fn verdict_lines(out: &JobOutput) -> (Vec<(Level, String)>, BTreeMap<String, String>) {
    let (mut lines, mut verdicts) = (Vec::new(), BTreeMap::new());
    for j in &out.report.judgements {
        let key = j.label();
        let expected = format!("{:?}", j.expected).to_lowercase();
        let level = if j.verdict.is_expected(j.expected) {
            Level::Info
        } else {
            Level::Warning
        };
        let verdict = format!("{} (expected {expected})", j.verdict.as_str());
        lines.push((level, format!("{key}: {verdict}")));
        verdicts.insert(key.clone(), verdict);
        for (m, v) in &j.metrics {
            if let Some(bound) = j.tolerances.get(m) {
                verdicts.insert(
                    format!("{key}: {}", m.name()),
                    format!("{v:e} (bound {bound:e})"),
                );
            }
        }
    }
    (lines, verdicts)
}

/// `e` and its sources, outermost first, joined by ": ".
fn error_chain(e: &dyn std::error::Error) -> String {
    let mut text = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        text.push_str(": ");
        text.push_str(&s.to_string());
        source = s.source();
    }
    text
}

/// Writes `recording` to `path` (replacing it atomically: a reader sees the
/// old file or the complete new one).
pub fn write_recording(path: &Path, recording: &Recording) -> Result<(), Error> {
    // The whole chain: "No space left on device" sits under the MCAP writer's own message.
    let fox = |e: foxglove::FoxgloveError| Error::Io {
        file: path.display().to_string(),
        message: format!("MCAP: {}", error_chain(&e)),
    };
    let ctx = Context::new();
    // Single-threaded zstd: the bytes do not depend on the machine's cores.
    let options = McapWriteOptions::default()
        .compression(Some(McapCompression::Zstd))
        .compression_threads(0);
    let file = crate::output::AtomicFile::create(path)?;
    let mcap = ctx
        .mcap_writer_with_options(options)
        .create(file)
        .map_err(fox)?;
    let channels = Channels::new(&ctx, recording.trajectories, None);
    log_recording(&channels, recording)?;
    for (name, record) in &recording.metadata {
        mcap.write_metadata(name, record.clone()).map_err(fox)?;
    }
    let urdf = (
        "robot.urdf".to_string(),
        "application/xml",
        recording.urdf.as_bytes(),
    );
    for (name, media_type, data) in std::iter::once(&urdf).chain(&recording.attachments) {
        mcap.attach(&McapAttachment {
            log_time: EPOCH_NS,
            create_time: EPOCH_NS,
            name: name.clone(),
            media_type: media_type.to_string(),
            data: Cow::Borrowed(data),
        })
        .map_err(fox)?;
    }
    mcap.close()
        .map_err(fox)?
        .commit_with(super::framing::sort_summary)
}
