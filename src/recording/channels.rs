//! A recording's messages, logged into a [`Context`] whatever its sinks: an
//! MCAP file ([`super::write`]) or a live server ([`super::live`]), so both
//! carry the same topics, schemas and frames.

use super::{error_topic, scene, state_topic, Errors, Recording, RobotDescription, EPOCH_NS};
use crate::error::Error;
use crate::multibody::LinkTrack;
use crate::robot::Description;
use crate::run::{Outcome, Trajectory};
use crate::scenario::RunId;
use crate::state::State;
use foxglove::messages::{log::Level, FrameTransforms, Log, SceneEntity, SceneUpdate};
use foxglove::{Channel, ChannelId, Context, PartialMetadata, SinkId};
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// Log time of simulated time `t` \[ns\].
pub(super) fn at(t: f64) -> u64 {
    EPOCH_NS + (t * 1e9).round() as u64
}

/// A replay of one static message to one sink (or all).
type Replay = Box<dyn Fn(Option<SinkId>) + Send + Sync>;

/// The static messages of the recordings logged so far, each channel's
/// latest, so that a sink that subscribes later (a viewer connecting to a
/// live run) is sent them at once.
#[derive(Default)]
pub struct Retained {
    by_channel: Mutex<HashMap<ChannelId, Replay>>,
}

impl Retained {
    /// Keeps `message`, logged at `log_time` on `channel`, as its latest.
    pub(super) fn keep<T>(&self, channel: &Arc<Channel<T>>, message: T, log_time: u64)
    where
        T: foxglove::Encode + Send + Sync + 'static,
    {
        let channel_id = channel.id();
        let channel = channel.clone();
        let replay = move |sink: Option<SinkId>| {
            channel.log_with_meta_to_sink(&message, PartialMetadata::with_log_time(log_time), sink)
        };
        let mut kept = self.by_channel.lock().unwrap_or_else(|e| e.into_inner());
        kept.insert(channel_id, Box::new(replay));
    }

    /// Sends `channel`'s kept message, if it has one, to `sink` alone.
    pub fn replay(&self, channel: ChannelId, sink: SinkId) {
        let kept = self.by_channel.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(replay) = kept.get(&channel) {
            replay(Some(sink));
        }
    }
}

/// Logs `recording` on `channels`: the robot, what ran, the static entities
/// at t = 0, every sample, divergences and the closing lines at the end.
pub(super) fn log_recording(channels: &Channels, recording: &Recording) -> Result<(), Error> {
    let description = RobotDescription {
        data: recording.urdf.to_string(),
    };
    channels.log_static(&channels.description, description, 0.0);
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
    let statics = update(world_statics(recording.trajectories));
    channels.log_static(&channels.paths, statics, 0.0);
    if recording
        .trajectories
        .iter()
        .any(|t| t.run == RunId::Multibody)
    {
        channels.log_static(&channels.mb_scene, update(links), 0.0);
    }
    write_samples(channels, recording);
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
    Ok(())
}

/// A scene update adding `entities`.
pub(super) fn update(entities: Vec<SceneEntity>) -> SceneUpdate {
    SceneUpdate {
        deletions: Vec::new(),
        entities,
    }
}

/// The ground under every path (centred on them, at least 0.5 m beyond
/// them, at most 50 m half-width) and each run's path.
pub(super) fn world_statics(trajectories: &[Trajectory]) -> Vec<SceneEntity> {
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

/// A recording's channels, in one [`Context`] (an MCAP file's, or a live
/// server's), and the static messages kept for a late subscriber.
pub(super) struct Channels {
    description: Arc<Channel<RobotDescription>>,
    logs: Channel<Log>,
    world_scene: Channel<SceneUpdate>,
    /// The ground and the paths, on their own topic: a viewer that seeks
    /// shows each topic's last message, which on `/scene` is a ghost.
    paths: Arc<Channel<SceneUpdate>>,
    pub(super) mb_tf: Channel<FrameTransforms>,
    mb_scene: Arc<Channel<SceneUpdate>>,
    reduced_tf: Channel<FrameTransforms>,
    /// Per trajectory.
    pub(super) states: Vec<Channel<State>>,
    /// Per trajectory: a reduced run's errors, when there is a multibody to compare with.
    errors: Vec<Option<Channel<Errors>>>,
    /// Where the static messages are kept, when a sink may join later.
    retained: Option<Arc<Retained>>,
}

impl Channels {
    /// The channels of `trajectories` in `ctx`; with `retained`, each static
    /// message is also kept there.
    pub(super) fn new(
        ctx: &Arc<Context>,
        trajectories: &[Trajectory],
        retained: Option<Arc<Retained>>,
    ) -> Self {
        let has_multibody = trajectories.iter().any(|t| t.run == RunId::Multibody);
        Self {
            retained,
            description: Arc::new(ctx.channel_builder("/robot_description").build()),
            logs: ctx.channel_builder("/log").build(),
            world_scene: ctx.channel_builder("/scene").build(),
            paths: Arc::new(ctx.channel_builder("/paths").build()),
            mb_tf: ctx.channel_builder("/multibody/tf").build(),
            mb_scene: Arc::new(ctx.channel_builder("/multibody/scene").build()),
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

    /// Logs a static message (the robot, its links, the ground and paths) at
    /// simulated time `t`, and keeps it for a late subscriber.
    fn log_static<T>(&self, channel: &Arc<Channel<T>>, message: T, t: f64)
    where
        T: foxglove::Encode + Send + Sync + 'static,
    {
        channel.log_with_time(&message, at(t));
        if let Some(retained) = &self.retained {
            retained.keep(channel, message, at(t));
        }
    }

    /// The ground and paths at simulated time `t`, kept for a late subscriber.
    pub(super) fn log_static_paths(&self, paths: SceneUpdate, t: f64) {
        self.log_static(&self.paths, paths, t);
    }

    /// A `/log` line at simulated time `t`.
    pub(super) fn log(&self, t: f64, level: Level, message: String) {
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
            write_link_frames(
                &channels.mb_tf,
                &m.links,
                m.samples.get(k),
                k,
                recording.slope,
            );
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
pub(super) fn write_link_frames(
    channel: &Channel<FrameTransforms>,
    links: &LinkTrack,
    state: Option<&State>,
    k: usize,
    slope: f64,
) {
    let (Some(&t), Some(poses)) = (links.times.get(k), links.poses.get(k)) else {
        return;
    };
    let stamp = scene::stamp(EPOCH_NS, t);
    let footprint = scene::footprint(state, &poses[0]);
    let footprint = if slope == 0.0 {
        scene::transform(stamp, scene::WORLD, scene::FOOTPRINT, &footprint)
    } else {
        let level = scene::on_level(&footprint, slope);
        scene::transform(stamp, scene::LEVEL, scene::FOOTPRINT, &level)
    };
    let transforms = links
        .links
        .iter()
        .zip(poses)
        .map(|((name, parent), pose)| match parent {
            None => scene::transform(stamp, scene::WORLD, name, pose),
            Some(p) => scene::transform(
                stamp,
                &links.links[*p].0,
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
