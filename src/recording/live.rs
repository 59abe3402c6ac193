//! Live streaming: a run served over the Foxglove WebSocket protocol by the
//! `foxglove` SDK's server as it runs, on the same topics, schemas and frames
//! as its log ([`super::channels`]), stamped with simulated time and the
//! server's clock on it.
//!
//! A viewer that connects mid-run is sent the static topics (the robot, its
//! links, the ground and paths) when it subscribes. A slow or stalled viewer
//! never blocks the run: the SDK queues at most [`BACKLOG`] messages per
//! client and drops the oldest beyond that.

use super::channels::{at, log_recording, update, write_link_frames, Channels, Retained};
use super::{scene, Recording, EPOCH_NS};
use crate::error::Error;
use crate::multibody::LinkTrack;
use crate::run::{Outcome, Trajectory};
use crate::scenario::RunId;
use crate::state::State;
use foxglove::messages::log::Level;
use foxglove::websocket::{Capability, ChannelView, Client, ServerListener};
use foxglove::{Channel, Context, WebSocketServer, WebSocketServerHandle};
use std::net::SocketAddr;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// The most messages queued for one client before its oldest are dropped.
pub const BACKLOG: usize = 1024;

/// How long a connected client is given to receive what is still queued for it
/// when the server stops: the SDK's stop sends Close at once and drops the queue,
/// which held the run's closing `/log` lines (its verdicts) when a loaded machine
/// had not yet run the sender (seen in CI).
const DRAIN: Duration = Duration::from_millis(200);

/// Where and how fast a run is streamed.
#[derive(Debug, Clone, Copy)]
pub struct LiveOptions {
    /// The address the server listens on (`--live ADDR`; port 0: any free one).
    pub addr: SocketAddr,
    /// Simulated seconds per wall second (`--live-rate`); None: as fast as the run goes.
    pub rate: Option<f64>,
}

/// What `/live/status` says: the job being streamed and the sweep's progress.
#[derive(Debug, Clone, foxglove::Encode)]
pub struct LiveStatus {
    /// The job (a scenario run's name, or `sim`).
    pub job: String,
    /// Jobs finished when this one's stream began.
    pub done: u32,
    /// Jobs in the run.
    pub total: u32,
}

/// A live server and what it has streamed.
pub struct Live {
    ctx: Arc<Context>,
    server: WebSocketServerHandle,
    retained: Arc<Retained>,
    status: Arc<Channel<LiveStatus>>,
    rate: Option<f64>,
    samples: AtomicU64,
    /// The first and last simulated time streamed \[s\].
    span: Mutex<Option<(f64, f64)>>,
    listener: Arc<Subscriptions>,
}

/// Sends each new subscriber its channel's static message, and counts clients.
#[derive(Default)]
struct Subscriptions {
    retained: Arc<Retained>,
    clients: AtomicU64,
}

impl ServerListener for Subscriptions {
    fn on_subscribe(&self, client: Client, channel: ChannelView) {
        if let Some(sink) = client.sink_id() {
            self.retained.replay(channel.id(), sink);
        }
    }

    fn on_client_connect(&self) {
        self.clients.fetch_add(1, Ordering::Relaxed);
    }
}

/// Starts serving at `options.addr`, saying where on stderr.
pub fn start(options: &LiveOptions) -> Result<Live, Error> {
    let live = Live::start(options)?;
    eprintln!(
        "live: serving on ws://{}:{} (Foxglove: Open connection → Foxglove WebSocket)",
        options.addr.ip(),
        live.port()
    );
    Ok(live)
}

impl Live {
    /// Starts serving at `options.addr`; the error names `--live` and the address.
    pub fn start(options: &LiveOptions) -> Result<Self, Error> {
        let ctx = Context::new();
        let retained = Arc::new(Retained::default());
        let listener = Arc::new(Subscriptions {
            retained: retained.clone(),
            ..Subscriptions::default()
        });
        let server = WebSocketServer::new()
            .name("monodrive")
            .context(&ctx)
            .bind(options.addr.ip().to_string(), options.addr.port())
            .capabilities([Capability::Time])
            .message_backlog_size(BACKLOG)
            .listener(listener.clone())
            .start_blocking()
            .map_err(|e| Error::Argument {
                flag: "--live",
                value: options.addr.to_string(),
                message: format!(
                    "cannot serve there ({e}); expected a free local address and port"
                ),
            })?;
        Ok(Self {
            status: Arc::new(ctx.channel_builder("/live/status").build()),
            ctx,
            server,
            retained,
            rate: options.rate,
            samples: AtomicU64::new(0),
            span: Mutex::new(None),
            listener,
        })
    }

    /// The port it serves on.
    pub fn port(&self) -> u16 {
        self.server.port()
    }

    /// `status` on `/live/status`, kept for a client that joins later.
    fn say(&self, status: LiveStatus) {
        self.status.log_with_time(&status, at(0.0));
        self.retained.keep(&self.status, status, at(0.0));
    }

    /// Puts the server's clock at simulated time `t`, one more sample streamed.
    fn streamed(&self, t: f64) {
        self.server.broadcast_time(at(t));
        self.samples.fetch_add(1, Ordering::Relaxed);
        let mut span = self.span.lock().unwrap_or_else(|e| e.into_inner());
        let (first, last) = span.get_or_insert((t, t));
        (*first, *last) = (first.min(t), last.max(t));
    }

    /// Starts streaming a multibody run sample by sample ([`LiveRun::sample`]):
    /// `status` on `/live/status`, then the robot, its links and what runs
    /// (`recording`, with a multibody trajectory that has no samples yet) at once.
    pub fn run(&self, recording: &Recording, status: LiveStatus) -> Result<LiveRun<'_>, Error> {
        self.say(status);
        let channels = Channels::new(
            &self.ctx,
            recording.trajectories,
            Some(self.retained.clone()),
        );
        log_recording(&channels, recording)?;
        Ok(LiveRun {
            live: self,
            channels,
            pacer: Pacer::new(self.rate),
            slope: recording.slope,
            path: Vec::new(),
            next_path: 0.0,
        })
    }

    /// Stops serving; what was streamed, for the end of the run.
    pub fn stop(self) -> String {
        let clients = self.listener.clients.load(Ordering::Relaxed);
        let samples = self.samples.load(Ordering::Relaxed);
        let span = self
            .span
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .unwrap_or_default();
        let port = self.port();
        if self.server.client_count() > 0 {
            std::thread::sleep(DRAIN);
        }
        self.server.stop().wait_blocking();
        format!(
            "live: {samples} samples (t = {:.3} … {:.3} s) streamed on port {port}, {clients} client(s) connected; a client more than {BACKLOG} messages behind loses its oldest (the SDK's outbox does not count them)",
            span.0, span.1
        )
    }
}

/// A multibody run being streamed as it runs.
pub struct LiveRun<'a> {
    live: &'a Live,
    channels: Channels,
    pacer: Pacer,
    slope: f64,
    /// The samples so far, for the path drawn on `/paths`.
    path: Vec<State>,
    /// When `/paths` is next redrawn \[s of simulated time\].
    next_path: f64,
}

/// How often the path so far is redrawn \[s of simulated time\].
const PATH_EVERY: f64 = 1.0;

impl LiveRun<'_> {
    /// Streams sample `s`, the latest of `links`, once its time has come.
    pub fn sample(&mut self, s: &State, links: &LinkTrack) {
        self.pacer.wait(s.t);
        self.channels.states[0].log_with_time(s, at(s.t));
        let k = links.times.len().saturating_sub(1);
        write_link_frames(&self.channels.mb_tf, links, Some(s), k, self.slope);
        self.live.streamed(s.t);
        self.path.push(*s);
        if s.t >= self.next_path {
            self.draw_path();
            self.next_path = s.t + PATH_EVERY;
        }
    }

    /// Ends the stream of a finished run: the whole path, and `closing` on
    /// `/log` (a diverged run ends as an error, never reaching here).
    pub fn finish(mut self, closing: &[(Level, String)]) {
        self.draw_path();
        let end = self.path.last().map_or(0.0, |s| s.t);
        for (level, line) in closing {
            self.channels.log(end, *level, line.clone());
        }
    }

    /// The ground under the path so far, and the path, on `/paths`.
    fn draw_path(&mut self) {
        let so_far = [multibody(std::mem::take(&mut self.path))];
        let t = so_far[0].samples.last().map_or(0.0, |s| s.t);
        let mut entities = super::channels::world_statics(&so_far);
        for e in &mut entities {
            e.timestamp = Some(scene::stamp(EPOCH_NS, t));
        }
        self.channels.log_static_paths(update(entities), t);
        let [done] = so_far;
        self.path = done.samples;
    }
}

/// The multibody's trajectory of `samples` (none yet, as a stream starts),
/// for the statics and the path drawn from it.
fn multibody(samples: Vec<State>) -> Trajectory {
    Trajectory {
        run: RunId::Multibody,
        samples,
        links: LinkTrack::default(),
        outcome: Outcome::Finished,
        wall_seconds: 0.0,
    }
}

/// Holds a stream to `rate` simulated seconds per wall second.
struct Pacer {
    rate: Option<f64>,
    /// The wall clock and simulated time of the first sample.
    start: Option<(Instant, f64)>,
}

impl Pacer {
    fn new(rate: Option<f64>) -> Self {
        Self { rate, start: None }
    }

    /// Sleeps until simulated time `t` is due.
    fn wait(&mut self, t: f64) {
        let Some(rate) = self.rate else { return };
        let (wall, t0) = *self.start.get_or_insert((Instant::now(), t));
        let due = Duration::from_secs_f64(((t - t0) / rate).max(0.0));
        if let Some(left) = due.checked_sub(wall.elapsed()) {
            std::thread::sleep(left);
        }
    }
}

/// Runs `robot` as `request` asks ([`crate::run::simulate`]), streaming each
/// sample on `live` as it comes, and the summary at the end.
pub fn simulate_live(
    live: &Live,
    robot: &crate::robot::Robot,
    request: &crate::run::SimRequest,
) -> Result<crate::run::SimRun, Error> {
    let stub = [multibody(Vec::new())];
    let status = LiveStatus {
        job: "sim".into(),
        done: 0,
        total: 1,
    };
    let mut stream = live.run(
        &super::write::sim_recording(robot, request, &stub, None),
        status,
    )?;
    let run = crate::run::simulate_observed(robot, request, |s, links| stream.sample(s, links))?;
    stream.finish(&super::write::closing(&run.to_string()));
    Ok(run)
}

/// `validate --live`: the job now running, streamed as it runs. The first
/// job whose multibody sends a sample while none is streamed takes the
/// stream until it finishes; the others run unwatched, and `/live/status`
/// names the job streamed and the sweep's progress.
pub struct LiveJobs<'a> {
    live: &'a Live,
    /// The job streamed, and its stream.
    slot: Mutex<Option<(String, LiveRun<'a>)>>,
    /// Jobs finished so far, of `total`.
    done: AtomicU64,
    total: u32,
}

impl<'a> LiveJobs<'a> {
    /// Nothing streamed yet of a run of `total` jobs, on `live`.
    pub fn new(live: &'a Live, total: usize) -> Self {
        Self {
            live,
            slot: Mutex::new(None),
            done: AtomicU64::new(0),
            total: u32::try_from(total).unwrap_or(u32::MAX),
        }
    }

    /// The stream of `job` as it starts: its robot, its links, what it runs.
    fn begin(&self, job: &crate::scenario::Job) -> Option<LiveRun<'a>> {
        let robot = job.scenario.robot(&job.file).ok()?;
        let stub = [multibody(Vec::new())];
        let recording = Recording {
            urdf: &robot.urdf,
            options: &robot.options,
            description: Some(&robot.description),
            trajectories: &stub,
            slope: job.scenario.dynamic.as_ref().map_or(0.0, |d| d.slope),
            preamble: vec![format!("{}: {}", job.name, job.scenario.thesis)],
            closing: Vec::new(),
            metadata: Vec::new(),
            attachments: Vec::new(),
        };
        let status = LiveStatus {
            job: job.name.clone(),
            done: self.done.load(Ordering::Relaxed) as u32,
            total: self.total,
        };
        self.live.run(&recording, status).ok()
    }
}

impl crate::validate::Watch for LiveJobs<'_> {
    fn sample(&self, job: &crate::scenario::Job, s: &State, links: &LinkTrack) {
        // Never wait here: another job's worker may hold the slot while it paces.
        let Ok(mut slot) = self.slot.try_lock() else {
            return;
        };
        if slot.is_none() {
            *slot = self.begin(job).map(|run| (job.name.clone(), run));
        }
        if let Some((_, run)) = slot.as_mut().filter(|(name, _)| *name == job.name) {
            run.sample(s, links);
        }
    }

    fn finished(&self, job: &crate::scenario::Job, done: usize, total: usize) {
        self.done.store(done as u64, Ordering::Relaxed);
        let mut slot = self.slot.lock().unwrap_or_else(|e| e.into_inner());
        if slot.as_ref().is_some_and(|(name, _)| *name == job.name) {
            if let Some((_, run)) = slot.take() {
                let line = format!("{} finished ({done} of {total})", job.name);
                run.finish(&[(Level::Info, line)]);
            }
        }
    }
}
