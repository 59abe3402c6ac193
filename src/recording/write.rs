//! Writing a log: a [`Recording`] (what any run logs: the robot, its
//! trajectories, what to say at the start and the end, metadata and
//! attachments) to one MCAP file, atomically. A validation job's log and a
//! `monodrive sim` run's are both recordings.

use super::{error_topic, scene, state_topic, Errors, RobotDescription, EPOCH_NS};
use crate::error::Error;
use crate::multibody::Settings;
use crate::robot::{Description, LoadOptions, Robot};
use crate::run::{Outcome, Trajectory};
use crate::run::{PassiveRun, SimRequest, SimRun};
use crate::scenario::RunId;
use crate::state::State;
use crate::validate::JobOutput;
use foxglove::messages::{log::Level, FrameTransforms, Log, SceneEntity, SceneUpdate};
use foxglove::{Channel, Context, McapAttachment, McapCompression, McapWriteOptions};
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
    let Some(robot) = &out.robot else {
        return Ok(());
    };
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
    let recording = Recording {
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
    };
    write_recording(path, &recording)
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
    let trajectory = Trajectory {
        run: RunId::Multibody,
        samples: run.samples.clone(),
        links: run.links.clone(),
        outcome: Outcome::Finished,
        wall_seconds: 0.0,
    };
    let law = serde_json::to_string(&request.law).unwrap_or_default();
    let drive = format!(
        "sim of {}: carriage held at d = {} m, α_d = {}·(t − {:.3} s) rad, motor law {law}, dt = {} s",
        robot.file, request.d, request.alpha_rate, run.drive_start, request.settings.dt
    );
    let summary = run.to_string();
    let metadata = with_version([
        ("urdf", robot.file.clone()),
        ("d", request.d.to_string()),
        ("alpha_rate", request.alpha_rate.to_string()),
        ("drive_start", run.drive_start.to_string()),
        ("duration", request.duration.to_string()),
        ("law", law),
        ("dt", request.settings.dt.to_string()),
        ("g", robot.g.to_string()),
    ]);
    let recording = Recording {
        urdf: &robot.urdf,
        options: &robot.options,
        description: Some(&robot.description),
        trajectories: std::slice::from_ref(&trajectory),
        slope: request.settings.slope,
        preamble: vec![drive],
        closing: closing(&summary),
        metadata: vec![("sim", metadata)],
        attachments: Vec::new(),
    };
    write_recording(path, &recording)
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
fn closing(summary: &str) -> Vec<(Level, String)> {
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

/// Log time of simulated time `t` \[ns\].
fn at(t: f64) -> u64 {
    EPOCH_NS + (t * 1e9).round() as u64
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
    let channels = Channels::new(&ctx, recording.trajectories);
    channels.description.log_with_time(
        &RobotDescription {
            data: recording.urdf.to_string(),
        },
        at(0.0),
    );
    for line in &recording.preamble {
        channels.log(0.0, Level::Info, line.clone());
    }
    let (links, notes) = super::links::link_entities(
        recording.urdf,
        recording.options,
        scene::stamp(EPOCH_NS, 0.0),
    )?;
    for note in notes {
        channels.log(0.0, Level::Warning, note);
    }
    // The static entities once, at the start, each kind on its own topic: a
    // viewer that seeks shows every topic's last message before the playhead.
    let update = |entities: Vec<SceneEntity>| SceneUpdate {
        deletions: Vec::new(),
        entities,
    };
    let statics = update(world_statics(recording.trajectories));
    channels.paths.log_with_time(&statics, at(0.0));
    if recording
        .trajectories
        .iter()
        .any(|t| t.run == RunId::Multibody)
    {
        channels.mb_scene.log_with_time(&update(links), at(0.0));
    }
    write_samples(&channels, recording);
    let end = recording
        .trajectories
        .iter()
        .filter_map(|t| {
            t.samples
                .last()
                .map(|s| s.t)
                .or(t.links.times.last().copied())
        })
        .fold(0.0, f64::max);
    for t in recording.trajectories {
        if let Outcome::Diverged {
            time: when,
            message,
        } = &t.outcome
        {
            let line = format!("{} DIVERGED at t = {when:.3} s: {message}", t.run.name());
            channels.log(*when, Level::Error, line);
        }
    }
    for (level, line) in &recording.closing {
        channels.log(end, *level, line.clone());
    }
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

/// The ground under every path (centred on them, at least 0.5 m beyond
/// them, at most 50 m half-width) and each run's path.
fn world_statics(trajectories: &[Trajectory]) -> Vec<SceneEntity> {
    let time = scene::stamp(EPOCH_NS, 0.0);
    let (mut lo, mut hi) = (
        (f64::INFINITY, f64::INFINITY),
        (f64::NEG_INFINITY, f64::NEG_INFINITY),
    );
    for s in trajectories.iter().flat_map(|t| &t.samples) {
        lo = (lo.0.min(s.x), lo.1.min(s.y));
        hi = (hi.0.max(s.x), hi.1.max(s.y));
    }
    let (centre, half) = if lo.0.is_finite() {
        (
            ((lo.0 + hi.0) / 2.0, (lo.1 + hi.1) / 2.0),
            ((hi.0 - lo.0).max(hi.1 - lo.1) / 2.0 + 0.5).min(50.0),
        )
    } else {
        ((0.0, 0.0), 1.0)
    };
    let mut statics = vec![scene::ground(centre, half, time)];
    for tr in trajectories {
        statics.push(scene::path(&tr.run.name(), &tr.samples, time));
    }
    statics
}

/// A log's channels.
struct Channels {
    description: Channel<RobotDescription>,
    logs: Channel<Log>,
    world_scene: Channel<SceneUpdate>,
    /// The ground and the paths, on their own topic: a viewer that seeks
    /// shows each topic's last message, which on `/scene` is a ghost.
    paths: Channel<SceneUpdate>,
    mb_tf: Channel<FrameTransforms>,
    mb_scene: Channel<SceneUpdate>,
    reduced_tf: Channel<FrameTransforms>,
    /// Per trajectory.
    states: Vec<Channel<State>>,
    /// Per trajectory: a reduced run's errors, when there is a multibody to compare with.
    errors: Vec<Option<Channel<Errors>>>,
}

impl Channels {
    fn new(ctx: &std::sync::Arc<Context>, trajectories: &[Trajectory]) -> Self {
        let has_multibody = trajectories.iter().any(|t| t.run == RunId::Multibody);
        Self {
            description: ctx.channel_builder("/robot_description").build(),
            logs: ctx.channel_builder("/log").build(),
            world_scene: ctx.channel_builder("/scene").build(),
            paths: ctx.channel_builder("/paths").build(),
            mb_tf: ctx.channel_builder("/multibody/tf").build(),
            mb_scene: ctx.channel_builder("/multibody/scene").build(),
            reduced_tf: ctx.channel_builder("/reduced/tf").build(),
            states: trajectories
                .iter()
                .map(|t| ctx.channel_builder(state_topic(t.run)).build())
                .collect(),
            errors: trajectories
                .iter()
                .map(|t| {
                    (t.run != RunId::Multibody && has_multibody)
                        .then(|| ctx.channel_builder(error_topic(t.run)).build())
                })
                .collect(),
        }
    }

    /// A `/log` line at simulated time `t`.
    fn log(&self, t: f64, level: Level, message: String) {
        self.logs.log_with_time(
            &Log {
                timestamp: Some(scene::stamp(EPOCH_NS, t)),
                level: level as i32,
                message,
                name: "monodrive".into(),
                ..Log::default()
            },
            at(t),
        )
    }
}

/// Every sample of every run, in time order: states, errors against the
/// multibody, the multibody's link frames and the reduced runs' ghosts.
fn write_samples(channels: &Channels, recording: &Recording) {
    let trajectories = recording.trajectories;
    let multibody = trajectories.iter().find(|t| t.run == RunId::Multibody);
    let reduced: Vec<&Trajectory> = trajectories
        .iter()
        .filter(|t| t.run != RunId::Multibody)
        .collect();
    let samples = trajectories
        .iter()
        .map(|t| t.samples.len().max(t.links.poses.len()))
        .max()
        .unwrap_or(0);
    for k in 0..samples {
        for (i, tr) in trajectories.iter().enumerate() {
            let Some(s) = tr.samples.get(k) else { continue };
            channels.states[i].log_with_time(s, at(s.t));
            if let (Some(channel), Some(reference)) = (
                &channels.errors[i],
                multibody.and_then(|m| m.samples.get(k)),
            ) {
                if (reference.t - s.t).abs() < 1e-6 {
                    channel.log_with_time(&Errors::new(s, reference), at(s.t));
                }
            }
        }
        if let Some(m) = multibody {
            write_link_frames(&channels.mb_tf, m, k, recording.slope);
        }
        if let Some(description) = recording.description {
            write_ghosts(channels, description, &reduced, k);
        }
    }
}

/// The multibody's link frames at its sample `k`: world → root, parent → child,
/// world → [`scene::FOOTPRINT`] (on a slope [`scene::LEVEL`] → world and
/// level → footprint, so a view that follows the footprint stays level with
/// gravity and shows the ground inclined).
fn write_link_frames(channel: &Channel<FrameTransforms>, m: &Trajectory, k: usize, slope: f64) {
    let (Some(&t), Some(poses)) = (m.links.times.get(k), m.links.poses.get(k)) else {
        return;
    };
    let stamp = scene::stamp(EPOCH_NS, t);
    let footprint = scene::footprint(m.samples.get(k), &poses[0]);
    let footprint = if slope == 0.0 {
        scene::transform(stamp, scene::WORLD, scene::FOOTPRINT, &footprint)
    } else {
        let level = scene::on_level(&footprint, slope);
        scene::transform(stamp, scene::LEVEL, scene::FOOTPRINT, &level)
    };
    let transforms = m
        .links
        .links
        .iter()
        .zip(poses)
        .map(|((name, parent), pose)| match parent {
            None => scene::transform(stamp, scene::WORLD, name, pose),
            Some(p) => scene::transform(
                stamp,
                &m.links.links[*p].0,
                name,
                &scene::relative(&poses[*p], pose),
            ),
        })
        .chain(std::iter::once(footprint))
        .chain((slope != 0.0).then(|| scene::level(stamp, slope)))
        .collect();
    channel.log_with_time(&FrameTransforms { transforms }, at(t));
}

/// The reduced runs' frames and ghosts at their sample `k`.
fn write_ghosts(channels: &Channels, d: &Description, reduced: &[&Trajectory], k: usize) {
    let present: Vec<(&Trajectory, &State)> = reduced
        .iter()
        .filter_map(|t| t.samples.get(k).map(|s| (*t, s)))
        .collect();
    let Some(&(_, first)) = present.first() else {
        return;
    };
    let stamp = scene::stamp(EPOCH_NS, first.t);
    let frame = |t: &Trajectory| super::ghost_frame(t.run);
    let transforms = present
        .iter()
        .map(|(t, s)| scene::transform(stamp, scene::WORLD, &frame(t), &scene::ghost_pose(s)))
        .collect();
    channels
        .reduced_tf
        .log_with_time(&FrameTransforms { transforms }, at(first.t));
    let entities = present
        .iter()
        .map(|(t, s)| scene::ghost(&t.run.name(), &frame(t), s, d.ls, d.lp, stamp))
        .collect();
    let update = SceneUpdate {
        deletions: Vec::new(),
        entities,
    };
    channels.world_scene.log_with_time(&update, at(first.t));
}
