//! Dispatch: one module per subcommand, each with a `run`.

mod calibrate;
mod inspect;
mod kinetostatic;
mod plan;
mod sim;
mod speed_accuracy;
mod urdf;
mod validate;

use crate::cli::{Cli, Command, Engine, ReadArgs, RobotArgs};
use monodrive::params::Params;
use monodrive::{scenario, Error};

/// How a command that ran without error ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Outcome {
    /// All as expected.
    Ok,
    /// A validation's verdict was not the expected one.
    NotAsExpected,
    /// A metric moved beyond its baseline's tolerance.
    BaselineMoved,
    /// `inspect --check` found a problem in the log.
    CheckFailed,
    /// A validation was interrupted (SIGINT or SIGTERM) before every job ran.
    Interrupted,
}

/// Runs the command.
pub(crate) fn run(cli: Cli) -> Result<Outcome, Error> {
    let done = |()| Outcome::Ok;
    match cli.command {
        Command::Validate(a) => validate::run(
            scenario::select(a.scenarios.as_deref(), read_options(&a.read)?)?,
            &a.output,
            a.shard,
        ),
        Command::Run(a) => validate::run(
            scenario::load_files(&[a.scenario], read_options(&a.read)?)?,
            &a.output,
            None,
        ),
        Command::Merge(a) => validate::merge(&a),
        Command::Inspect(a) => inspect::run(&a),
        Command::SpeedAccuracy(a) => speed_accuracy::run(&a).map(done),
        Command::Urdf { check, robot } => urdf::run(check, &robot).map(done),
        Command::Sim(a) => sim::run(&a).map(done),
        Command::Kinetostatic(a) => kinetostatic::run(&a).map(done),
        Command::Calibrate(a) => calibrate::run(&a).map(done),
        Command::Plan(a) => plan::run(&a).map(done),
    }
}

/// How the scenario files are read. With `--engines rapier,mujoco`, MuJoCo is
/// looked for once: found, its version is printed; absent, the run goes on
/// with Rapier alone and says why.
fn read_options(args: &ReadArgs) -> Result<scenario::Options, Error> {
    if !args.engines.contains(&Engine::Rapier) {
        return Err(Error::Argument {
            flag: "--engines",
            value: "mujoco".into(),
            message: "rapier is the reference every claim is judged against: expected `rapier` or `rapier,mujoco`".into(),
        });
    }
    let mujoco = args.engines.contains(&Engine::Mujoco)
        && match monodrive::mujoco::MuJoCo::shared() {
            Ok(engine) => {
                eprintln!("second engine: MuJoCo {}", engine.version());
                true
            }
            Err(why) => {
                eprintln!("note: MuJoCo skipped, the run uses Rapier alone: {why}");
                false
            }
        };
    Ok(args.options(mujoco))
}

/// The robot's parameters: the defaults, then `--params FILE`, then each `--set`.
pub(crate) fn params(args: &RobotArgs) -> Result<Params, Error> {
    let mut p = match &args.params {
        Some(path) => Params::from_toml_file(path)?,
        None => Params::default(),
    };
    for s in &args.set {
        p.set(s)?;
    }
    p.validate()?;
    Ok(p)
}

/// Prints `value` as pretty JSON.
pub(crate) fn print_json(value: &impl serde::Serialize) {
    println!(
        "{}",
        serde_json::to_string_pretty(&versioned(value)).expect("serialisable")
    );
}

/// The version of every `--json` output's layout (docs/json-outputs.md),
/// raised whenever a field is renamed, removed or changes its meaning.
pub(crate) const JSON_SCHEMA_VERSION: u32 = 1;

/// `value` as an object with [`JSON_SCHEMA_VERSION`] in `schema_version`; a
/// value that is not an object (a list of solutions) goes under `items`.
fn versioned(value: &impl serde::Serialize) -> serde_json::Value {
    let value = serde_json::to_value(value).expect("serialisable");
    let mut object = match value {
        serde_json::Value::Object(map) => map,
        other => serde_json::Map::from_iter([("items".to_string(), other)]),
    };
    object.insert("schema_version".into(), JSON_SCHEMA_VERSION.into());
    serde_json::Value::Object(object)
}
