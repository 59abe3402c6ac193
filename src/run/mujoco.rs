//! The second engine's run of a scenario's drive ([`crate::mujoco`]).

use super::trajectory::{place, Outcome};
use crate::control::Inputs;
use crate::robot::Robot;
use crate::scenario::DynamicSpec;
use crate::state::State;

/// MuJoCo's run of the drive over the multibody's window, placed at the start
/// as the multibody's is. A MuJoCo that cannot run it (absent, a drive it does
/// not take, a model its URDF import refuses) ends the run at t = 0 with the
/// reason, and the job's other runs and claims go on.
pub(super) fn run_mujoco(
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
                .run(robot, inputs, &spec.settings(), duration, every)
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
            message: "MuJoCo's state became non-finite or unstable (a bad acceleration, after which MuJoCo resets it)".into(),
        },
        None => Outcome::Finished,
    };
    (run.samples, outcome)
}
