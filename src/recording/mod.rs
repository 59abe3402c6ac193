//! MCAP logs of a job, written with the `foxglove` SDK (one [`Context`] per
//! file, so parallel jobs never cross-talk; chunked, zstd-compressed, with
//! summary, statistics and message indexes) and read back by [`inspect`].
//!
//! Topics (timestamps: simulated time from [`EPOCH_NS`], so a run logs the same
//! messages every time):
//!
//! | topic | schema | what |
//! |---|---|---|
//! | `/robot_description` | `RobotDescription` | the URDF text, once |
//! | `/multibody/tf` | `foxglove.FrameTransforms` | world → root link, parent → child for every URDF link |
//! | `/multibody/scene` | `foxglove.SceneUpdate` | the links' URDF visuals, locked to their frames (1 Hz) |
//! | `/reduced/tf` | `foxglove.FrameTransforms` | world → `reduced/<run>` per reduced run |
//! | `/scene` | `foxglove.SceneUpdate` | ghosts of the reduced runs, every path, the ground |
//! | `/multibody/state`, `/reduced/<run>/state` | `State` | every field of [`State`] |
//! | `/compare/<run>/error` | `Errors` | the run's errors against the multibody per sample |
//! | `/log` | `foxglove.Log` | start, parameters, divergences, verdicts |
//!
//! Metadata records `scenario`, `parameters`, `verdicts`; attachments: the URDF and the scenario file.

pub mod framing;
pub mod inspect;
pub mod scene;

use crate::error::Error;
use crate::scenario::RunId;
use crate::state::State;
use crate::validate::runs::{Outcome, Trajectory};
use crate::validate::JobOutput;
use foxglove::messages::{log::Level, FrameTransforms, Log, SceneEntity, SceneUpdate};
use foxglove::{Channel, Context, McapAttachment, McapCompression, McapWriteOptions};
use std::borrow::Cow;
use std::collections::BTreeMap;
use std::path::Path;

/// The epoch simulated time counts from: 2026-01-01T00:00:00Z \[ns\].
pub const EPOCH_NS: u64 = 1_767_225_600_000_000_000;

/// The URDF text, as `std_msgs/String`-shaped viewers expect (`data`).
#[derive(foxglove::Encode)]
pub struct RobotDescription {
    /// The URDF.
    pub data: String,
}

/// A reduced run's errors against the multibody at one sample.
#[derive(Debug, Clone, Copy, PartialEq, foxglove::Encode)]
pub struct Errors {
    /// Simulated time \[s\].
    pub t: f64,
    /// Distance between the shaft centres \[m\].
    pub position: f64,
    /// θ − θ_multibody \[rad\].
    pub heading: f64,
    /// φ − φ_multibody \[rad\].
    pub phi: f64,
    /// γ − γ_multibody \[rad\].
    pub gamma: f64,
    /// r1 − r1_multibody \[m\].
    pub r1: f64,
    /// r2 − r2_multibody \[m\].
    pub r2: f64,
}

impl Errors {
    /// `a`'s errors against `reference`.
    pub fn new(a: &State, reference: &State) -> Self {
        Self {
            t: a.t,
            position: (a.x - reference.x).hypot(a.y - reference.y),
            heading: a.theta - reference.theta,
            phi: a.phi - reference.phi,
            gamma: a.gamma - reference.gamma,
            r1: a.r1 - reference.r1,
            r2: a.r2 - reference.r2,
        }
    }
}

/// The state topic of a run.
pub fn state_topic(run: RunId) -> String {
    match run {
        RunId::Multibody => "/multibody/state".into(),
        RunId::MultibodyOn(v) => format!("/multibody/{}/state", v.as_str()),
        RunId::Tracking(None) => "/multibody/tracking/state".into(),
        other => format!("/reduced/{}/state", other.name()),
    }
}

/// The error topic of a reduced run.
pub fn error_topic(run: RunId) -> String {
    format!("/compare/{}/error", run.name())
}

/// How often the static entities (links, paths, ground) are re-sent, so a
/// viewer that seeks finds them \[s\].
const REFRESH: f64 = 5.0;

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

/// Writes each job's log to `dir/<job>.mcap`, as [`crate::validate::validate`]
/// calls it after each job (`dir` is created first).
pub fn log_writer(
    dir: &Path,
) -> Result<impl Fn(&JobOutput) -> Result<(), Error> + Sync + '_, Error> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    Ok(move |out: &JobOutput| write_job(&dir.join(format!("{}.mcap", out.job.stem())), out))
}

/// Writes one job's log to `path` (replacing it atomically: a reader sees the old
/// log or the complete new one).
pub fn write_job(path: &Path, out: &JobOutput) -> Result<(), Error> {
    // The whole chain: "No space left on device" sits under the MCAP writer's own message.
    let fox = |e: foxglove::FoxgloveError| Error::Io {
        file: path.display().to_string(),
        message: format!("MCAP: {}", error_chain(&e)),
    };
    let Some(robot) = &out.robot else {
        return Err(Error::Io {
            file: path.display().to_string(),
            message: format!(
                "nothing to log: {}",
                out.report
                    .error
                    .as_deref()
                    .unwrap_or("the job made no robot")
            ),
        });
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
    let at = |t: f64| EPOCH_NS + (t * 1e9).round() as u64;
    let time = |t: f64| scene::stamp(EPOCH_NS, t);

    let description: Channel<RobotDescription> = ctx.channel_builder("/robot_description").build();
    let logs: Channel<Log> = ctx.channel_builder("/log").build();
    let world_scene: Channel<SceneUpdate> = ctx.channel_builder("/scene").build();
    let log = |t: f64, level: Level, message: String| {
        logs.log_with_time(
            &Log {
                timestamp: Some(time(t)),
                level: level as i32,
                message,
                name: "monodrive".into(),
                ..Log::default()
            },
            at(t),
        )
    };

    let trajectories = &out.trajectories;
    let multibody = trajectories.iter().find(|t| t.run == RunId::Multibody);
    let reduced: Vec<&Trajectory> = trajectories
        .iter()
        .filter(|t| t.run != RunId::Multibody)
        .collect();
    let end = trajectories
        .iter()
        .filter_map(|t| t.samples.last().map(|s| s.t))
        .fold(0.0, f64::max);

    description.log_with_time(
        &RobotDescription {
            data: robot.urdf.clone(),
        },
        at(0.0),
    );
    let s = &out.job.scenario;
    log(
        0.0,
        Level::Info,
        format!("{}: {} ({})", out.report.name, s.thesis, out.report.file),
    );
    log(
        0.0,
        Level::Info,
        format!(
            "parameters: {}",
            toml::to_string(&s.robot)
                .unwrap_or_default()
                .replace('\n', ", ")
        ),
    );
    let runs: Vec<String> = trajectories.iter().map(|t| t.run.name()).collect();
    log(0.0, Level::Info, format!("runs: {}", runs.join(", ")));

    // Static entities, re-sent every REFRESH seconds.
    let links = scene::robot_entities(&robot.urdf, time(0.0))?;
    let (mut lo, mut hi) = (
        (f64::INFINITY, f64::INFINITY),
        (f64::NEG_INFINITY, f64::NEG_INFINITY),
    );
    for s in trajectories.iter().flat_map(|t| &t.samples) {
        lo = (lo.0.min(s.x), lo.1.min(s.y));
        hi = (hi.0.max(s.x), hi.1.max(s.y));
    }
    let centre = if lo.0.is_finite() {
        ((lo.0 + hi.0) / 2.0, (lo.1 + hi.1) / 2.0)
    } else {
        (0.0, 0.0)
    };
    let half = if lo.0.is_finite() {
        ((hi.0 - lo.0).max(hi.1 - lo.1) / 2.0 + 0.5).min(50.0)
    } else {
        1.0
    };
    let mut world_statics = vec![scene::ground(centre, half, time(0.0))];
    for tr in trajectories {
        world_statics.push(scene::path(&tr.run.name(), &tr.samples, time(0.0)));
    }
    // The same entities, stamped with the time they are re-sent at.
    let restamped = |entities: &[SceneEntity], t: f64| SceneUpdate {
        deletions: Vec::new(),
        entities: entities
            .iter()
            .cloned()
            .map(|mut e| {
                e.timestamp = Some(time(t));
                e
            })
            .collect(),
    };

    let mb_tf: Channel<FrameTransforms> = ctx.channel_builder("/multibody/tf").build();
    let mb_scene: Channel<SceneUpdate> = ctx.channel_builder("/multibody/scene").build();
    let reduced_tf: Channel<FrameTransforms> = ctx.channel_builder("/reduced/tf").build();
    let state_channels: Vec<Channel<State>> = trajectories
        .iter()
        .map(|t| ctx.channel_builder(state_topic(t.run)).build())
        .collect();
    let error_channels: Vec<Option<Channel<Errors>>> = trajectories
        .iter()
        .map(|t| {
            (t.run != RunId::Multibody && multibody.is_some())
                .then(|| ctx.channel_builder(error_topic(t.run)).build())
        })
        .collect();

    let samples = trajectories
        .iter()
        .map(|t| t.samples.len())
        .max()
        .unwrap_or(0);
    let mut next_refresh = 0.0;
    let d = &robot.description;
    for k in 0..samples {
        let t_k = trajectories
            .iter()
            .filter_map(|t| t.samples.get(k).map(|s| s.t))
            .fold(f64::INFINITY, f64::min);
        if t_k >= next_refresh - 1e-9 {
            world_scene.log_with_time(&restamped(&world_statics, t_k), at(t_k));
            if multibody.is_some_and(|m| m.samples.get(k).is_some()) {
                mb_scene.log_with_time(&restamped(&links, t_k), at(t_k));
            }
            next_refresh += REFRESH;
        }
        for (i, tr) in trajectories.iter().enumerate() {
            let Some(s) = tr.samples.get(k) else { continue };
            state_channels[i].log_with_time(s, at(s.t));
            if let (Some(channel), Some(reference)) =
                (&error_channels[i], multibody.and_then(|m| m.samples.get(k)))
            {
                if (reference.t - s.t).abs() < 1e-6 {
                    channel.log_with_time(&Errors::new(s, reference), at(s.t));
                }
            }
        }
        if let Some(m) = multibody {
            if let (Some(s), Some(poses)) = (m.samples.get(k), m.links.poses.get(k)) {
                let stamp = time(s.t);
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
                    .collect();
                mb_tf.log_with_time(&FrameTransforms { transforms }, at(s.t));
            }
        }
        let present: Vec<(&Trajectory, &State)> = reduced
            .iter()
            .filter_map(|t| t.samples.get(k).map(|s| (*t, s)))
            .collect();
        if let Some(&(_, first)) = present.first() {
            let stamp = time(first.t);
            let frame = |t: &Trajectory| format!("reduced/{}", t.run.name());
            reduced_tf.log_with_time(
                &FrameTransforms {
                    transforms: present
                        .iter()
                        .map(|(t, s)| {
                            scene::transform(stamp, scene::WORLD, &frame(t), &scene::ghost_pose(s))
                        })
                        .collect(),
                },
                at(first.t),
            );
            world_scene.log_with_time(
                &SceneUpdate {
                    deletions: Vec::new(),
                    entities: present
                        .iter()
                        .map(|(t, s)| scene::ghost(&t.run.name(), &frame(t), s, d.ls, d.lp, stamp))
                        .collect(),
                },
                at(first.t),
            );
        }
    }
    for t in trajectories {
        if let Outcome::Diverged {
            time: when,
            message,
        } = &t.outcome
        {
            log(
                *when,
                Level::Error,
                format!("{} DIVERGED at t = {when:.3} s: {message}", t.run.name()),
            );
        }
    }
    let mut verdicts = BTreeMap::new();
    for j in &out.report.judgements {
        let key = format!("{} vs {}", j.model, j.against);
        let expected = format!("{:?}", j.expected).to_lowercase();
        let level = if j.verdict.is_expected(j.expected) {
            Level::Info
        } else {
            Level::Warning
        };
        log(
            end,
            level,
            format!("{key}: {} (expected {expected})", j.verdict.as_str()),
        );
        verdicts.insert(
            key.clone(),
            format!("{} (expected {expected})", j.verdict.as_str()),
        );
        for (m, v) in &j.metrics {
            if j.tolerances.contains_key(m) {
                verdicts.insert(
                    format!("{key}: {}", m.name()),
                    format!("{v:e} (bound {:e})", j.tolerances[m]),
                );
            }
        }
    }
    mcap.write_metadata(
        "scenario",
        BTreeMap::from([
            ("name".to_string(), out.report.name.clone()),
            ("file".to_string(), out.report.file.clone()),
            ("thesis".to_string(), s.thesis.clone()),
            ("note".to_string(), s.note.clone()),
            (
                "monodrive".to_string(),
                env!("CARGO_PKG_VERSION").to_string(),
            ),
            ("runs".to_string(), runs.join(", ")),
        ]),
    )
    .map_err(fox)?;
    let parameters: BTreeMap<String, String> = toml::Table::try_from(&s.robot)
        .map(|t| t.into_iter().map(|(k, v)| (k, v.to_string())).collect())
        .unwrap_or_default();
    mcap.write_metadata("parameters", parameters).map_err(fox)?;
    mcap.write_metadata("verdicts", verdicts).map_err(fox)?;
    for (name, media_type, data) in [
        ("robot.urdf", "application/xml", robot.urdf.as_bytes()),
        (
            Path::new(&out.job.file)
                .file_name()
                .and_then(|f| f.to_str())
                .unwrap_or("scenario.toml"),
            "application/toml",
            out.job.source.as_bytes(),
        ),
    ] {
        mcap.attach(&McapAttachment {
            log_time: EPOCH_NS,
            create_time: EPOCH_NS,
            name: name.to_string(),
            media_type: media_type.to_string(),
            data: Cow::Borrowed(data),
        })
        .map_err(fox)?;
    }
    mcap.close().map_err(fox)?.commit()
}
