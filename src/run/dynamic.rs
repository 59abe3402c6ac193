//! A dynamic scenario's run by [`RunId`]: the carriage's plan, the reduced
//! variants, the multibody (open loop or tracking) and the second engine, each
//! on the same inputs and placed at the scenario's start.

use super::mujoco::run_mujoco;
use super::multibody::{run_multibody, MultibodyRun};
use super::trajectory::{place, place_link, Outcome, Trajectory};
use super::Progress;
use crate::control::{CarriagePlan, Inputs};
use crate::error::Error;
use crate::motion::Pose;
use crate::multibody::LinkTrack;
use crate::planning::{carriage_profile, dubins, Transitions};
use crate::reduced::kinetostatic::Kinetostatic;
use crate::reduced::run::{run, Drive, DEFAULT_STEPPING};
use crate::reduced::steering::Steering;
use crate::reduced::{dynamic::Dynamic, planar::Planar, Variant};
use crate::rimless::RimlessWheel;
use crate::robot::Robot;
use crate::scenario::{CarriageSpec, DynamicSpec, ReducedKind, RunId};
use crate::tracking::{Path, Tracker, DEFAULT_LAMBDA};
use std::time::Instant;

/// The carriage plan of a run: d(t) as the scenario gives it, or as the
/// planar model of `planner` turns its commands into set points (thesis 5.2),
/// with the time its commands finish: a run on a plan ends there, at the
/// plan's goal.
fn carriage_plan(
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
fn goal_plan(robot: &Robot, from: Pose, to: Pose) -> Result<dubins::DubinsPlan, Error> {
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
    progress: &dyn Progress,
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
            progress.done(1.0);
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
            progress.done(1.0);
            (samples, LinkTrack::default(), outcome)
        }
        RunId::Rimless => {
            let wheel = RimlessWheel::of_robot(&robot.description, robot.g, spec.slope);
            let mut samples = wheel.states(spec.start_rate, duration, every);
            for s in &mut samples {
                place(s, spec.start);
            }
            progress.done(1.0);
            (samples, LinkTrack::default(), Outcome::Finished)
        }
        RunId::Static(_) | RunId::Tipping => {
            unreachable!("static models and the tipping law run no trajectories")
        }
    };
    Ok(Trajectory {
        run: id,
        samples,
        links,
        outcome,
        wall_seconds: clock.elapsed().as_secs_f64(),
    })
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
