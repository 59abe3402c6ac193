//! Running a reduced dynamic model on the shared inputs: α_d(t) and the motor
//! law drive it, the carriage follows d(t) — a fixed plan, or one built as it
//! goes from a command list (turn by A, straight by L; thesis 5.1–5.2).
//!
//! d(t) is piecewise linear with corners (and, for "perfect" steps, jumps);
//! the integrator is restarted at each, so no step straddles one, and a jump
//! is applied to the state by [`ReducedModel::carriage_jump`].

use super::ode::{integrate, Dense, Flow, OdeError, Stats, Stepping};
use crate::control::{CarriagePlan, Inputs};
use crate::motion::{Command, Pose};
use crate::state::State;
use crate::tracking::Tracker;

pub use super::ReducedModel;

/// The default integration tolerance of the reduced models.
pub const DEFAULT_STEPPING: Stepping = Stepping::Adaptive {
    rtol: 1e-9,
    atol: 1e-12,
};

/// One run of a reduced model.
#[derive(Debug, Clone)]
pub struct Drive<'a> {
    /// α_d(t), the motor law and, without commands, d(t).
    pub inputs: &'a Inputs,
    /// Commands to execute in order; when present they replace
    /// `inputs.carriage`'s targets (its d_dot is kept: ∞ for perfect steps).
    pub commands: &'a [Command],
    /// |d| during a turn \[m\].
    pub d_max: f64,
    /// Starting pose.
    pub start: Pose,
    /// Simulated time limit \[s\].
    pub duration: f64,
    /// Sample period \[s\].
    pub sample_every: f64,
    /// Integrator settings.
    pub stepping: Stepping,
    /// A closed loop instead of the commands: at every sample the tracker
    /// sets the carriage target from the pose; the run ends when it is done.
    pub tracker: Option<Tracker>,
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct ReducedRun {
    /// States every `sample_every`, plus the final one.
    pub samples: Vec<State>,
    /// The carriage plan that was followed (built from the commands, if any).
    pub carriage: CarriagePlan,
    /// When the last command ended, if they all did.
    pub commands_done_at: Option<f64>,
    /// Integrator work.
    pub stats: Stats,
}

/// Runs `model` as `drive` says. Stops at `duration` or when the last
/// command ends (a turn ends when θ has changed by its angle, a straight
/// when the path has grown by its length).
pub fn run<const N: usize>(
    model: &impl ReducedModel<N>,
    drive: &Drive,
) -> Result<ReducedRun, OdeError> {
    let inputs = drive.inputs;
    let mut plan = inputs.carriage.clone();
    if let Some(first) = drive.commands.first() {
        plan.targets = vec![(0.0, first.carriage_target(drive.d_max))];
    }
    let mut y = model.initial(drive.start, inputs.alpha.eval(0.0).0);
    let mut t = 0.0;
    let mut samples = vec![model.record(t, &y, plan.eval(t), inputs)];
    let mut next_sample = 1u64;
    let mut command = 0;
    let mut origin = (model.heading(&y), model.path(&y));
    let mut stats = Stats::default();
    let mut commands_done_at = None;
    let mut tracker = drive.tracker.clone();
    let mut next_tick = 0.0;
    while t < drive.duration {
        if let Some(tracker) = tracker.as_mut().filter(|_| t >= next_tick) {
            let s = model.record(t, &y, plan.eval(t), inputs);
            let pose = Pose {
                x: s.x,
                y: s.y,
                theta: s.theta,
            };
            let Some(d) = tracker.set_point(pose) else {
                commands_done_at = Some(t);
                break;
            };
            plan.retarget(t, d);
            next_tick = (next_sample as f64 * drive.sample_every).max(t + 1e-9);
        }
        let (before, now) = (plan.eval_before(t).0, plan.eval(t).0);
        if before != now {
            y = model.carriage_jump(&y, now);
        }
        let segment_end = plan
            .breakpoints()
            .into_iter()
            .find(|&b| b > t)
            .unwrap_or(f64::INFINITY)
            .min(drive.duration)
            .min(if tracker.is_some() {
                next_tick
            } else {
                f64::INFINITY
            });
        let current = drive.commands.get(command).copied();
        let event = |_: f64, y: &[f64; N]| match current {
            Some(Command::Turn { angle }) => model.heading(y) - origin.0 - angle,
            Some(Command::Straight { length }) => model.path(y) - origin.1 - length,
            None => 1.0,
        };
        let plan_now = &plan;
        let outcome = integrate(
            |t, y| model.rhs(t, y, plan_now.eval(t), inputs),
            t,
            y,
            segment_end,
            drive.stepping,
            |dense: &Dense<N>| {
                let stop = dense.root(event);
                let until = stop.unwrap_or(dense.t_end());
                loop {
                    let ts = next_sample as f64 * drive.sample_every;
                    if ts > until || ts > drive.duration {
                        break;
                    }
                    samples.push(model.record(ts, &dense.eval(ts), plan_now.eval(ts), inputs));
                    next_sample += 1;
                }
                stop.map_or(Flow::Continue, Flow::StopAt)
            },
        )?;
        stats += outcome.stats;
        t = outcome.t;
        y = outcome.y;
        if outcome.stopped {
            command += 1;
            origin = (model.heading(&y), model.path(&y));
            if let Some(next) = drive.commands.get(command) {
                plan.targets.push((t, next.carriage_target(drive.d_max)));
            } else {
                commands_done_at = Some(t);
                break;
            }
        }
    }
    if samples.last().is_some_and(|s| s.t < t) {
        samples.push(model.record(t, &y, plan.eval(t), inputs));
    }
    Ok(ReducedRun {
        samples,
        carriage: plan,
        commands_done_at,
        stats,
    })
}
