//! The Rapier multibody's loop: a run of the shared inputs, sampled, with
//! its links' poses and how it ended.

use super::trajectory::Outcome;
use super::Progress;
use crate::control::{Inputs, Push};
use crate::error::Error;
use crate::multibody::LinkTrack;
use crate::multibody::{MultibodySim, Settings};
use crate::robot::Robot;
use crate::state::State;
use crate::tracking::Tracker;

/// What one multibody run does.
pub(super) struct MultibodyRun {
    pub(super) inputs: Inputs,
    /// Simulated time \[s\].
    pub(super) duration: f64,
    /// Sample period \[s\].
    pub(super) every: f64,
    /// Closes the loop on the carriage at every sample, if present.
    pub(super) tracker: Option<Tracker>,
    /// A disturbance.
    pub(super) push: Option<Push>,
}

/// Steps the multibody to `duration` (or until its tracker is done),
/// sampling every `every` seconds, and stops it as diverged when its state
/// turns non-finite or it fails the [`EnergyGuard`].
pub(super) fn run_multibody(
    robot: &Robot,
    settings: Settings,
    run: MultibodyRun,
    progress: &dyn Progress,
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
        progress.sample(s, &links);
        if samples.len() % 100 == 0 {
            progress.done(s.t / duration);
        }
    });
    let outcome = match run {
        Ok(()) => {
            progress.done(1.0);
            Outcome::Finished
        }
        Err(Error::Diverged { time, message }) => Outcome::Diverged { time, message },
        Err(e) => return Err(e),
    };
    Ok((samples, links, outcome))
}
