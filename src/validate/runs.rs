//! Running the models a scenario names on identical inputs: trajectories for
//! dynamic scenarios, measured equilibria for kinetostatic ones.

use crate::control::{AlphaProfile, CarriagePlan, Inputs, Push};
use crate::error::Error;
use crate::motion::Pose;
use crate::multibody::LinkTrack;
use crate::multibody::{MultibodySim, Settings};
use crate::planning::{carriage_profile, dubins, Transitions};
use crate::reduced::kinetostatic::{self, Kinetostatic, Model as StaticModel};
use crate::reduced::run::{run, Drive, DEFAULT_STEPPING};
use crate::reduced::steering::Steering;
use crate::reduced::{dynamic::Dynamic, planar::Planar, Variant};
use crate::robot::Robot;
use crate::scenario::{CarriageSpec, DynamicSpec, ReducedKind, RunId, StaticSpec};
use crate::state::State;
use crate::tracking::{Path, Tracker, DEFAULT_LAMBDA};
use serde::Serialize;
use std::collections::BTreeMap;
use std::time::Instant;

/// How a run ended.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum Outcome {
    /// It reached its duration.
    Finished,
    /// Its state became non-finite, or it created energy, or (the second
    /// engine) it could not run at all: stopped at `time`.
    Diverged {
        /// Simulated time \[s\].
        time: f64,
        /// What happened.
        message: String,
    },
}

/// One model's samples.
#[derive(Debug, Clone)]
pub struct Trajectory {
    /// Which run.
    pub run: RunId,
    /// Samples at the scenario's log rate.
    pub samples: Vec<State>,
    /// The multibody's link poses at the same samples (empty for reduced models).
    pub links: LinkTrack,
    /// How it ended.
    pub outcome: Outcome,
    /// Wall time \[s\] (reported, never compared).
    pub wall_seconds: f64,
}

/// The carriage plan of a run: d(t) as the scenario gives it, or as the
/// planar model of `planner` turns its commands into set points (thesis 5.2),
/// with the time its commands finish: a run on a plan ends there, at the
/// plan's goal.
pub fn carriage_plan(
    robot: &Robot,
    spec: &DynamicSpec,
    perfect: bool,
    planner: Variant,
) -> Result<(CarriagePlan, Option<f64>), Error> {
    let d_dot = |t: Transitions| {
        if perfect {
            f64::INFINITY
        } else {
            t.d_dot(robot.description.d_dot)
        }
    };
    let from_commands = |commands: &[crate::motion::Command], t: Transitions| {
        let profile = carriage_profile(
            &robot.description,
            robot.g,
            spec.start,
            commands,
            if perfect { Transitions::Perfect } else { t },
            planner,
            (&spec.alpha, spec.law),
            spec.duration,
        )?;
        let plan = CarriagePlan {
            targets: profile.targets,
            d_dot: profile.d_dot,
        };
        Ok::<_, Error>((plan, profile.finished_at))
    };
    match &spec.carriage {
        CarriageSpec::Hold { d } => Ok((CarriagePlan::hold(*d, d_dot(Transitions::Real)), None)),
        CarriageSpec::Steps {
            points,
            transitions,
        } => {
            let plan = CarriagePlan {
                targets: points.clone(),
                d_dot: d_dot(*transitions),
            };
            Ok((plan, None))
        }
        CarriageSpec::Commands {
            commands,
            transitions,
        } => from_commands(commands, *transitions),
        CarriageSpec::Goal { to, transitions } => {
            let plan = goal_plan(robot, spec.start, *to)?;
            from_commands(&plan.commands, *transitions)
        }
    }
}

/// The shortest Dubins path to `to` for the `derived` minimum turning radius.
pub fn goal_plan(robot: &Robot, from: Pose, to: Pose) -> Result<dubins::DubinsPlan, Error> {
    let kin = Kinetostatic::from_description(&robot.description, robot.g);
    let radius = Steering::new(&kin, Variant::Derived)?
        .turning_radius(robot.description.carriage_travel)
        .abs();
    Ok(dubins::shortest(from, to, radius)?)
}

/// Runs one model of a dynamic scenario. `progress` receives the fraction done.
pub fn run_dynamic(
    robot: &Robot,
    spec: &DynamicSpec,
    id: RunId,
    progress: &(dyn Fn(f64) + Sync),
) -> Result<Trajectory, Error> {
    let clock = Instant::now();
    // Each reduced variant executes commands with its own planar model; the
    // multibody follows the `derived` plan, as the robot would be commanded.
    let (perfect, planner) = match id {
        RunId::Reduced { variant, perfect } => (perfect, variant),
        RunId::MultibodyOn(variant) => (false, variant),
        _ => (false, Variant::Derived),
    };
    let tracking = matches!(id, RunId::Tracking(_));
    let (carriage, finished_at) = if tracking {
        (CarriagePlan::hold(0.0, robot.description.d_dot), None)
    } else {
        carriage_plan(robot, spec, perfect, planner)?
    };
    let inputs = Inputs {
        alpha: spec.alpha.clone(),
        law: spec.law,
        carriage,
    };
    // A run on a plan ends with it (a tracking run when its tracker is done).
    let duration = finished_at.map_or(spec.duration, |end| end.min(spec.duration));
    // The multibody runs in its own frame (from the origin, heading 0) and is
    // placed at the start afterwards; the reduced models start there.
    let tracker = |start: Pose| tracking.then(|| tracker(robot, spec, start)).transpose();
    let every = 1.0 / spec.log_rate;
    let (samples, links, outcome) = match id {
        RunId::Multibody | RunId::MultibodyOn(_) | RunId::Tracking(None) => {
            let settings = spec.settings();
            let duration = spec
                .multibody_duration
                .map_or(duration, |d| d.min(duration));
            let run = MultibodyRun {
                inputs,
                duration,
                every,
                tracker: tracker(Pose::default())?,
                push: spec.push,
            };
            let (mut samples, mut links, outcome) = run_multibody(robot, settings, run, progress)?;
            for s in &mut samples {
                place(s, spec.start);
            }
            for poses in &mut links.poses {
                place_link(&mut poses[0], spec.start);
            }
            (samples, links, outcome)
        }
        RunId::Reduced { variant, .. } | RunId::Tracking(Some(variant)) => {
            let drive = Drive {
                inputs: &inputs,
                commands: &[],
                d_max: robot.description.carriage_travel,
                start: spec.start,
                duration,
                sample_every: every,
                stepping: DEFAULT_STEPPING,
                tracker: tracker(spec.start)?,
            };
            let d = &robot.description;
            let result = match spec.reduced {
                ReducedKind::Full => run(&Dynamic::new(d, robot.g, variant)?, &drive),
                ReducedKind::Planar => run(&Planar::new(d, robot.g, variant)?, &drive),
            };
            progress(1.0);
            match result {
                Ok(out) => (out.samples, LinkTrack::default(), Outcome::Finished),
                Err(e) => (
                    Vec::new(),
                    LinkTrack::default(),
                    Outcome::Diverged {
                        time: match e {
                            crate::reduced::ode::OdeError::StepTooSmall { t, .. }
                            | crate::reduced::ode::OdeError::NonFinite { t } => t,
                        },
                        message: e.to_string(),
                    },
                ),
            }
        }
        RunId::MuJoCo => {
            let (samples, outcome) = run_mujoco(robot, spec, &inputs, duration, every);
            progress(1.0);
            (samples, LinkTrack::default(), outcome)
        }
        RunId::Static(_) => unreachable!("static models do not run trajectories"),
    };
    Ok(Trajectory {
        run: id,
        samples,
        links,
        outcome,
        wall_seconds: clock.elapsed().as_secs_f64(),
    })
}

/// MuJoCo's run of the drive over the multibody's window, placed at the start
/// as the multibody's is. A MuJoCo that cannot run it (absent, a drive it does
/// not take, a model its URDF import refuses) ends the run at t = 0 with the
/// reason, and the job's other runs and claims go on.
fn run_mujoco(
    robot: &Robot,
    spec: &DynamicSpec,
    inputs: &Inputs,
    duration: f64,
    every: f64,
) -> (Vec<State>, Outcome) {
    let duration = spec
        .multibody_duration
        .map_or(duration, |d| d.min(duration));
    let run = match spec.mujoco_cannot_run() {
        Some(why) => Err(why.to_string()),
        None => crate::mujoco::MuJoCo::shared().and_then(|engine| {
            engine
                .run(robot, inputs, duration, every)
                .map_err(|e| e.to_string())
        }),
    };
    let mut run = match run {
        Ok(run) => run,
        Err(why) => {
            let message = format!("MuJoCo could not run it: {why}");
            return (Vec::new(), Outcome::Diverged { time: 0.0, message });
        }
    };
    for s in &mut run.samples {
        place(s, spec.start);
    }
    let outcome = match run.diverged_at {
        Some(time) => Outcome::Diverged {
            time,
            message: "MuJoCo's state became non-finite".into(),
        },
        None => Outcome::Finished,
    };
    (run.samples, outcome)
}

/// The closed loop of a `…/tracking` run ([`crate::tracking`]): the commands'
/// path from `start` on the radius `calibrated`'s steering turns at full
/// travel (the radius the robot can drive), tracked by inverting that steering.
fn tracker(robot: &Robot, spec: &DynamicSpec, start: Pose) -> Result<Tracker, Error> {
    let kin = Kinetostatic::from_description(&robot.description, robot.g);
    let steering = Steering::new(&kin, Variant::Calibrated)?;
    let travel = robot.description.carriage_travel;
    let radius = steering.turning_radius(travel).abs();
    let commands = match &spec.carriage {
        CarriageSpec::Commands { commands, .. } => commands.clone(),
        CarriageSpec::Goal { to, .. } => dubins::shortest(spec.start, *to, radius)?.commands,
        CarriageSpec::Hold { .. } | CarriageSpec::Steps { .. } => Vec::new(),
    };
    let path = Path::of_commands(start, &commands, radius);
    Ok(Tracker::new(path, steering, travel, DEFAULT_LAMBDA))
}

/// Moves a sample of a run started at the origin, heading 0, to `start`
/// (the ground is flat and isotropic, so this is the run started there).
fn place(s: &mut State, start: Pose) {
    (s.x, s.y) = placed(start, s.x, s.y);
    s.theta += start.theta;
}

/// Moves the root link's world pose as [`place`] moves a sample (the other
/// links' frames are logged relative to their parents).
fn place_link(pose: &mut [f64; 7], start: Pose) {
    use nalgebra::{Quaternion, UnitQuaternion};
    (pose[0], pose[1]) = placed(start, pose[0], pose[1]);
    let q = UnitQuaternion::from_euler_angles(0.0, 0.0, start.theta)
        * UnitQuaternion::from_quaternion(Quaternion::new(pose[6], pose[3], pose[4], pose[5]));
    [pose[3], pose[4], pose[5], pose[6]] = [q.i, q.j, q.k, q.w];
}

/// A point (x, y) of a run started at the origin, heading 0, as seen from `start`.
fn placed(start: Pose, x: f64, y: f64) -> (f64, f64) {
    let (sn, cs) = start.theta.sin_cos();
    (start.x + cs * x - sn * y, start.y + sn * x + cs * y)
}

/// What one multibody run does.
struct MultibodyRun {
    inputs: Inputs,
    /// Simulated time \[s\].
    duration: f64,
    /// Sample period \[s\].
    every: f64,
    /// Closes the loop on the carriage at every sample, if present.
    tracker: Option<Tracker>,
    /// A disturbance.
    push: Option<Push>,
}

/// Steps the multibody to `duration` (or until its tracker is done),
/// sampling every `every` seconds, and stops it as diverged when its state
/// turns non-finite or it fails the [`EnergyGuard`].
fn run_multibody(
    robot: &Robot,
    settings: Settings,
    run: MultibodyRun,
    progress: &(dyn Fn(f64) + Sync),
) -> Result<(Vec<State>, LinkTrack, Outcome), Error> {
    let MultibodyRun {
        inputs,
        duration,
        every,
        tracker,
        push,
    } = run;
    let loaded = robot.load()?;
    let stride = ((every / settings.dt).round() as usize).max(1);
    let description = robot.description.clone();
    let mut sim = MultibodySim::from_loaded(loaded, description, settings, robot.g, inputs)?;
    if let Some(tracker) = tracker {
        sim.track(tracker);
    }
    if let Some(push) = push {
        sim.push(push);
    }
    let mut samples = Vec::new();
    let mut links = LinkTrack::of(sim.robot());
    let run = sim.run(duration, stride, |sim, s| {
        samples.push(*s);
        links.record(s.t, sim.robot());
        if samples.len() % 100 == 0 {
            progress(s.t / duration);
        }
    });
    let outcome = match run {
        Ok(()) => {
            progress(1.0);
            Outcome::Finished
        }
        Err(Error::Diverged { time, message }) => Outcome::Diverged { time, message },
        Err(e) => return Err(e),
    };
    Ok((samples, links, outcome))
}

/// A static equilibrium as measured or solved.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct StaticPoint {
    /// Carriage position \[m\] (measured, for the multibody).
    pub d: f64,
    /// Pendulum angle \[rad\] (measured, for the multibody).
    pub gamma: f64,
    /// Wheel 1's radius \[m\].
    pub r1: f64,
    /// Wheel 2's radius \[m\].
    pub r2: f64,
    /// Shaft-centre height \[m\].
    pub height: f64,
    /// Shaft tilt \[rad\].
    pub beta: f64,
    /// Ground reaction on wheel 1 \[N\].
    pub load1: f64,
    /// Ground reaction on wheel 2 \[N\].
    pub load2: f64,
}

impl StaticPoint {
    fn of(d: f64, gamma: f64, s: &kinetostatic::Solution) -> Self {
        let e = &s.equilibrium;
        Self {
            d,
            gamma,
            r1: e.r1,
            r2: e.r2,
            height: s.height,
            beta: e.beta,
            load1: e.load1,
            load2: e.load2,
        }
    }

    /// The value of a quantity.
    pub fn get(&self, q: crate::scenario::Quantity) -> f64 {
        use crate::scenario::Quantity::*;
        match q {
            R1 => self.r1,
            R2 => self.r2,
            Height => self.height,
            Load1 => self.load1,
            Load2 => self.load2,
        }
    }
}

/// Rate at which the motor moves the pendulum between held angles \[rad/s\].
const GAMMA_RATE: f64 = 0.5;

/// The multibody's equilibria at each (d, γ) of `spec`, in order: the
/// carriage heads for d at d_dot and the motor for α = γ at [`GAMMA_RATE`],
/// then both hold for `spec.hold`; the last quarter of each hold is averaged.
/// Also returns the whole trajectory.
pub fn run_static_multibody(
    robot: &Robot,
    spec: &StaticSpec,
    progress: &(dyn Fn(f64) + Sync),
) -> Result<(Vec<StaticPoint>, Trajectory), Error> {
    let clock = Instant::now();
    let d_dot = robot.description.d_dot;
    let (mut t, mut d, mut gamma) = (0.0, 0.0, 0.0);
    let mut targets = Vec::new();
    let mut alpha = vec![(0.0, 0.0)];
    let mut windows = Vec::new();
    for &dn in &spec.d {
        for &gn in &spec.gamma {
            let swing = (gn - gamma).abs() / GAMMA_RATE;
            let slide = (dn - d).abs() / d_dot;
            targets.push((t, dn));
            alpha.push((t, gamma));
            alpha.push((t + swing.max(1e-3), gn));
            let end = t + swing.max(slide) + spec.hold;
            windows.push((end - spec.hold / 4.0, end));
            (t, d, gamma) = (end, dn, gn);
        }
    }
    let inputs = Inputs {
        alpha: AlphaProfile::Piecewise { points: alpha },
        law: crate::control::THESIS_DRIVE.1,
        carriage: CarriagePlan { targets, d_dot },
    };
    let settings = spec.settings();
    let run = MultibodyRun {
        inputs,
        duration: t,
        every: 0.01,
        tracker: None,
        push: None,
    };
    let (samples, links, outcome) = run_multibody(robot, settings, run, progress)?;
    let mut points = Vec::new();
    for &(a, b) in &windows {
        let window: Vec<&State> = samples
            .iter()
            .filter(|s| s.t >= a - 1e-9 && s.t <= b + 1e-9)
            .collect();
        if window.is_empty() {
            break;
        }
        let mean =
            |f: fn(&State) -> f64| window.iter().map(|s| f(s)).sum::<f64>() / window.len() as f64;
        points.push(StaticPoint {
            d: mean(|s| s.d),
            gamma: mean(|s| s.gamma),
            r1: mean(|s| s.r1),
            r2: mean(|s| s.r2),
            height: mean(|s| s.height),
            beta: mean(|s| s.beta),
            load1: mean(|s| s.load1),
            load2: mean(|s| s.load2),
        });
    }
    Ok((
        points,
        Trajectory {
            run: RunId::Multibody,
            samples,
            links,
            outcome,
            wall_seconds: clock.elapsed().as_secs_f64(),
        },
    ))
}

/// Every kinetostatic model's equilibria at the given (d, γ), solved once
/// per point ([`kinetostatic::solutions`] gives all four).
pub fn solve_static(
    robot: &Robot,
    at: &[(f64, f64)],
) -> Result<BTreeMap<StaticModel, Vec<StaticPoint>>, Error> {
    let mut out: BTreeMap<StaticModel, Vec<StaticPoint>> = BTreeMap::new();
    let travel = robot.description.carriage_travel;
    for &(d, gamma) in at {
        let d = d.clamp(-travel, travel);
        for s in kinetostatic::solutions(&robot.description, robot.g, d, gamma)? {
            out.entry(s.model)
                .or_default()
                .push(StaticPoint::of(d, gamma, &s));
        }
    }
    Ok(out)
}
