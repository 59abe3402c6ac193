//! The robot's URDF and drive run by the PyPI `mujoco` package in a child
//! Python process (`engine.py` beside this file, embedded in the binary), so
//! that each multibody metric can be read against two engines.
//!
//! The Python is [`PYTHON_VARIABLE`] when set, else the virtual environment
//! that `benches/mujoco/setup.sh` makes ([`VENV_PYTHON`], relative to the
//! working directory). Rust evaluates the drive (α_d, the motor law's target,
//! the carriage plan) at every MuJoCo step and sends the two servos' controls,
//! so the drive is defined once; MuJoCo steps and senses the same [`State`]
//! fields as the Rapier multibody, in the same frames ([`crate::frames`]).

use crate::control::{Inputs, ServoGains};
use crate::error::Error;
use crate::multibody::{rest_pose, Settings};
use crate::robot::Robot;
use crate::state::State;
use serde::Deserialize;
use std::io::Write;
use std::os::unix::process::CommandExt;
use std::path::PathBuf;
use std::process::{Command, Stdio};

/// The environment variable naming a Python that can `import mujoco`.
pub const PYTHON_VARIABLE: &str = "MONODRIVE_MUJOCO_PYTHON";

/// The Python of `benches/mujoco/setup.sh`'s virtual environment, relative to
/// the working directory (the repository's root).
pub const VENV_PYTHON: &str = "target/mujoco-venv/bin/python";

/// MuJoCo's time step \[s\], with its contact and equality time constants at
/// 2·dt (`docs/convergence.md`): its mimic residual is 0.17 mm there and its
/// penetration 0.03 mm (1.2 and 0.38 mm at 1 ms); its turning radius moves
/// 0.4 % from 1 ms and 1.7 % more at 0.125 ms. A run takes about 2.5 times
/// Rapier's wall time at its 1 ms (an 8 s map cell: 2.0 s against 0.8 s,
/// Python's step loop included).
pub const DT: f64 = 2.5e-4;

/// MuJoCo's friction: `"hard"`, an elliptic cone at impratio 100 with its
/// no-slip pass (`engine.py`'s `HARD_FRICTION`). Its default soft friction
/// lets the feet creep where Coulomb's sticks, which alone puts its circle at
/// d = 0.3 7.5 % inside Rapier's; with hard friction the two agree to 0.3 %
/// (`docs/convergence.md`).
pub const FRICTION: &str = "hard";

/// The most MuJoCo steps one run may take: 500 simulated seconds, a request
/// of about 70 MB (the controls of every step are sent ahead, as JSON).
pub const MAX_STEPS: usize = 2_000_000;

/// The runner: the model, the sensors and the request loop.
const ENGINE: &str = include_str!("engine.py");

/// A Python with `mujoco`, found and probed.
#[derive(Debug, Clone)]
pub struct MuJoCo {
    python: PathBuf,
    version: String,
}

impl MuJoCo {
    /// Finds the Python ([`PYTHON_VARIABLE`], else [`VENV_PYTHON`]) and probes
    /// it ([`Self::at`]); the error says what was looked for and what to do.
    pub fn find() -> Result<Self, String> {
        let how = format!("set {PYTHON_VARIABLE} to a Python with the PyPI `mujoco`, or run benches/mujoco/setup.sh");
        let (python, source) = match std::env::var_os(PYTHON_VARIABLE) {
            Some(p) => (PathBuf::from(p), format!("${PYTHON_VARIABLE}")),
            None => (
                PathBuf::from(VENV_PYTHON),
                format!("{VENV_PYTHON} (${PYTHON_VARIABLE} unset)"),
            ),
        };
        Self::at(python).map_err(|why| format!("{why} (from {source}); {how}"))
    }

    /// [`Self::find`], once per process: every run of a validation uses the
    /// engine found (or the reason it was not) by the first.
    pub fn shared() -> Result<&'static Self, String> {
        static FOUND: std::sync::OnceLock<Result<MuJoCo, String>> = std::sync::OnceLock::new();
        FOUND.get_or_init(Self::find).as_ref().map_err(Clone::clone)
    }

    /// The Python at `python`, asked for MuJoCo's version.
    pub fn at(python: PathBuf) -> Result<Self, String> {
        let probe = Command::new(&python)
            .args(["-c", ENGINE, "--version"])
            .stdin(Stdio::null())
            .output()
            .map_err(|e| format!("no Python at {}: {e}", python.display()))?;
        if !probe.status.success() {
            let why = last_line(&probe.stderr);
            return Err(format!("{} cannot import mujoco: {why}", python.display()));
        }
        let version = String::from_utf8_lossy(&probe.stdout).trim().to_string();
        Ok(Self { python, version })
    }

    /// MuJoCo's version, as the package reports it.
    pub fn version(&self) -> &str {
        &self.version
    }

    /// Runs `robot` on `inputs` (the thesis' law, or none) for `duration`
    /// seconds from its two-feet rest pose on the ground and at the start rate
    /// of `world` ([`Settings::slope`], [`Settings::start_rate`]; MuJoCo keeps
    /// its own step), sampling every `every` seconds. A run that goes
    /// non-finite ends there, as [`Run::diverged_at`] says.
    pub fn run(
        &self,
        robot: &Robot,
        inputs: &Inputs,
        world: &Settings,
        duration: f64,
        every: f64,
    ) -> Result<Run, Error> {
        let request = self.request(robot, inputs, world, duration, every)?;
        let mut child = Command::new(&self.python)
            .args(["-c", ENGINE])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            // Its own process group: a Ctrl-C stops new jobs, and this one
            // finishes as the Rapier runs do.
            .process_group(0)
            .spawn()
            .map_err(|e| self.error(format!("cannot start: {e}")))?;
        let mut stdin = child.stdin.take().expect("piped stdin");
        let writer = std::thread::spawn(move || stdin.write_all(&request));
        let output = child
            .wait_with_output()
            .map_err(|e| self.error(format!("lost: {e}")))?;
        let written = writer.join().expect("the request writer does not panic");
        if !output.status.success() {
            return Err(self.error(format!(
                "failed ({}): {}",
                output.status,
                last_line(&output.stderr)
            )));
        }
        written.map_err(|e| self.error(format!("request not read: {e}")))?;
        serde_json::from_slice(&output.stdout)
            .map_err(|e| self.error(format!("unreadable reply: {e}")))
    }

    /// The request `engine.py` reads: the URDF, rest pose, the servos' gains
    /// and their controls at every step ([`ServoGains::position_control`]),
    /// and of `settings` what MuJoCo takes (gravity on the slope, the start
    /// rate, the carriage servo; it keeps its own step, [`DT`]).
    fn request(
        &self,
        robot: &Robot,
        inputs: &Inputs,
        settings: &Settings,
        duration: f64,
        every: f64,
    ) -> Result<Vec<u8>, Error> {
        let description = &robot.description;
        let rest = rest_pose(description, robot.g)?;
        let pendulum = description.pendulum(robot.g);
        let steps = (duration / DT).round() as usize;
        if steps > MAX_STEPS {
            return Err(self.error(format!(
                "{duration} s is {steps} steps at {DT} s, beyond the {MAX_STEPS} a run may take (500 s)"
            )));
        }
        let (mut motor, mut slide) = (Vec::with_capacity(steps), Vec::with_capacity(steps));
        for k in 0..steps {
            let t = k as f64 * DT;
            // The thesis' law does not read γ (`DynamicSpec::mujoco_cannot_run`).
            let gains = inputs.law.gains(inputs.alpha.eval(t), 0.0, &pendulum);
            motor.push(gains.position_control());
            let carriage = inputs.carriage.eval(t);
            slide.push(
                ServoGains::carriage(description.m2, settings.carriage_w, carriage)
                    .position_control(),
            );
        }
        let request = serde_json::json!({
            "urdf": robot.urdf,
            "dt": DT,
            "g": robot.g,
            "gravity": settings.gravity(robot.g).to_array(),
            "start_rate": settings.start_rate,
            "servos": crate::multibody::servo_gains(description, inputs.law, settings, robot.g),
            "friction": FRICTION,
            "rest": { "r1": rest.r1, "q1": rest.q1 },
            "names": crate::robot::names::as_json(description.feet),
            "every": ((every / DT).round() as usize).max(1),
            "motor_ctrl": motor,
            "slide_ctrl": slide,
        });
        Ok(serde_json::to_vec(&request).expect("a JSON value serialises"))
    }

    fn error(&self, message: String) -> Error {
        Error::Engine {
            engine: format!("MuJoCo ({})", self.python.display()),
            message,
        }
    }
}

/// A MuJoCo run's samples, as `engine.py` writes them.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Run {
    /// The samples, every `every` seconds from t = 0 (the fields MuJoCo does
    /// not measure, energies, slip and work, at 0).
    pub samples: Vec<State>,
    /// The time at which the state went non-finite or MuJoCo found it unstable, when it did (the samples
    /// end before it).
    pub diverged_at: Option<f64>,
}

/// The last non-empty line of a child's stderr (a Python traceback's error).
fn last_line(stderr: &[u8]) -> String {
    String::from_utf8_lossy(stderr)
        .lines()
        .rev()
        .find(|l| !l.trim().is_empty())
        .unwrap_or("no message")
        .trim()
        .to_string()
}
