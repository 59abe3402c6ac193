//! The `monodrive` command line: a thin layer over the library.

use clap::{Args, Parser, Subcommand, ValueEnum};
use monodrive::control::MotorLaw;
use monodrive::multibody::{simulate, SimRequest};
use monodrive::params::Params;
use monodrive::robot::{generate_urdf, load_urdf_file, CheckReport, LoadOptions};
use monodrive::Error;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "monodrive",
    version,
    about = "Validation harness for the single-actuator scissor-wheel robot"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print the robot's URDF, generated from its parameters; `urdf check FILE` loads any URDF.
    Urdf {
        #[command(subcommand)]
        check: Option<UrdfCommand>,
        #[command(flatten)]
        robot: RobotArgs,
    },
    /// Simulate the multibody robot and print a summary.
    Sim(SimArgs),
}

#[derive(Subcommand)]
enum UrdfCommand {
    /// Load a URDF into Rapier and print its link tree, bodies, DoFs, mass, couplings, springs and what was ignored.
    Check {
        /// The URDF file.
        file: PathBuf,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Args)]
struct RobotArgs {
    /// Robot parameters from a TOML file (the names of `--set`).
    #[arg(long, value_name = "FILE")]
    params: Option<PathBuf>,
    /// Override one parameter, e.g. `--set feet=12` (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
}

#[derive(Clone, Copy, ValueEnum)]
enum Law {
    /// Thesis 4.1 step 7, literally (no mass matrix).
    Thesis,
    /// Computed torque on the pendulum joint.
    ComputedTorque,
}

#[derive(Args)]
struct SimArgs {
    /// Simulated seconds of drive (after the carriage has settled).
    #[arg(long, default_value_t = 20.0)]
    duration: f64,
    /// Carriage position held during the drive [m].
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    d: f64,
    /// Slope of alpha_d(t) [rad/s] (the thesis: 0.1).
    #[arg(long, default_value_t = 0.1, allow_hyphen_values = true)]
    alpha_rate: f64,
    /// Motor torque law.
    #[arg(long, value_enum, default_value_t = Law::Thesis)]
    law: Law,
    /// Controller gain w [rad/s].
    #[arg(long, default_value_t = 10.0)]
    w: f64,
    /// Time step [s].
    #[arg(long, default_value_t = 1e-3)]
    dt: f64,
    /// Simulate this URDF instead of the one generated from the parameters.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["params", "set"])]
    urdf: Option<PathBuf>,
    #[command(flatten)]
    robot: RobotArgs,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

fn params(args: &RobotArgs) -> Result<Params, Error> {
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

fn run(cli: Cli) -> Result<(), Error> {
    match cli.command {
        Command::Urdf { check: None, robot } => print!("{}", generate_urdf(&params(&robot)?)),
        Command::Urdf {
            check: Some(UrdfCommand::Check { file, json }),
            ..
        } => {
            let robot = load_urdf_file(&file, &LoadOptions::default())?;
            let report = CheckReport::new(&robot);
            if json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&report).expect("serialisable")
                );
            } else {
                print!("{report}");
            }
        }
        Command::Sim(a) => {
            let (urdf, file, g) = match &a.urdf {
                Some(path) => (
                    std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?,
                    path.display().to_string(),
                    Params::default().g,
                ),
                None => {
                    let p = params(&a.robot)?;
                    (generate_urdf(&p), "<generated>".to_string(), p.g)
                }
            };
            let law = match a.law {
                Law::Thesis => MotorLaw::Thesis { w: a.w },
                Law::ComputedTorque => MotorLaw::ComputedTorque { w: a.w },
            };
            let mut request = SimRequest {
                duration: a.duration,
                d: a.d,
                alpha_rate: a.alpha_rate,
                law,
                ..SimRequest::default()
            };
            request.settings.dt = a.dt;
            request.settings.g = g;
            let run = simulate(&urdf, &file, &request)?;
            let s = &run.summary;
            if a.json {
                println!("{}", serde_json::to_string_pretty(s).expect("serialisable"));
            } else {
                println!("drive from t = {:.3} s to {:.3} s; averages over {} whole foot cycles from {:.3} s to {:.3} s", run.drive_start, s.duration, s.foot_cycles, s.window_start, s.window_end);
                println!("distance            {:.4} m", s.distance);
                println!(
                    "net speed           {:.5} m/s  ({:.4} × c2·phi_dot)",
                    s.net_speed, s.speed_ratio
                );
                println!(
                    "heading change      {:.3}°  ({:.3}°/m)",
                    s.heading_change_deg, s.heading_per_metre_deg
                );
                println!(
                    "r1, r2              {:.5} m, {:.5} m   (spring lengths {:.5}, {:.5} m)",
                    s.r1, s.r2, s.q1, s.q2
                );
                println!("loads R1, R2        {:.3} N, {:.3} N", s.load1, s.load2);
                match (s.turning_radius, s.cone_radius) {
                    (Some(t), Some(c)) => println!("turning radius      {t:.4} m  (cone formula from measured radii: {c:.4} m)"),
                    _ => println!("turning radius      straight"),
                }
                println!("max coupling error  {:.3e} m", s.max_coupling_error);
                println!("max contact slip    {:.3e} m/s", s.max_slip);
            }
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
