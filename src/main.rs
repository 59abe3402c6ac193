//! The `monodrive` command line: a thin layer over the library.

use clap::{Args, Parser, Subcommand, ValueEnum};
use monodrive::control::MotorLaw;
use monodrive::multibody::{simulate, Settings, SimRequest};
use monodrive::params::Params;
use monodrive::planning::{carriage_profile, dubins, Transitions, THESIS_DRIVE};
use monodrive::recording::inspect;
use monodrive::reduced::kinetostatic::{self, Kinetostatic, Model};
use monodrive::reduced::run::Pose;
use monodrive::reduced::steering::Steering;
use monodrive::reduced::Variant;
use monodrive::robot::{generate_urdf, load_urdf_file, CheckReport, Description, LoadOptions};
use monodrive::{scenario, validate, Error};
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
    /// Solve the kinetostatics (eq. 3.1–3.5) at (d, gamma): r1, r2, beta, R1, R2 and the shaft height, exact and linearised.
    Kinetostatic(KinetostaticArgs),
    /// Plan the shortest Dubins path between two poses for the robot's minimum turning radius, and the d(t) that drives it.
    Plan(PlanArgs),
    /// Run the scenario catalog on both models, compare, judge and write a report (the main job).
    Validate(ValidateArgs),
    /// Run one scenario file and write its report.
    Run(RunArgs),
    /// Summarise an MCAP log (topics, counts, time range, metadata, verdicts); --check validates it.
    Inspect(InspectArgs),
    /// Time the multibody of one scenario at a grid of solver settings, compare each with a fine reference run, and plot speed against accuracy.
    SpeedAccuracy(SpeedAccuracyArgs),
}

#[derive(Args)]
struct SpeedAccuracyArgs {
    /// The dynamic scenario job (an embedded name, or a file with one job).
    #[arg(long, default_value = "validity-speed[rate-1-d-0.3]")]
    scenario: String,
    /// Directory for speed-accuracy.{md,json,svg}.
    #[arg(long, value_name = "DIR", default_value = "out")]
    out: PathBuf,
}

#[derive(Args)]
struct ValidateArgs {
    /// Which scenarios: a glob of files (`scenarios/fig-4*.toml`) or of the
    /// embedded catalog's names (`fig-3.*`); default: the whole embedded catalog.
    #[arg(long, value_name = "GLOB")]
    scenarios: Option<String>,
    #[command(flatten)]
    output: OutputArgs,
}

#[derive(Args)]
struct RunArgs {
    /// The scenario file.
    scenario: PathBuf,
    #[command(flatten)]
    output: OutputArgs,
}

#[derive(Args)]
struct OutputArgs {
    /// Directory for report.md, report.json and the plots.
    #[arg(long, value_name = "DIR", default_value = "out")]
    out: PathBuf,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0)]
    jobs: usize,
    /// No progress bars.
    #[arg(long)]
    quiet: bool,
    /// Do not write the MCAP logs (DIR/logs/<scenario>.mcap).
    #[arg(long)]
    no_logs: bool,
    /// Compare every metric with this baseline (baselines/*.json); exit 2 when one moved.
    #[arg(long, value_name = "FILE")]
    baseline: Option<PathBuf>,
    /// Rewrite the baseline's entries for the scenarios run (after an intended change).
    #[arg(long, requires = "baseline")]
    bless: bool,
}

#[derive(Args)]
struct InspectArgs {
    /// The MCAP log.
    file: PathBuf,
    /// Validate the file's structure: magic, CRCs, statistics and indexes
    /// against the messages, every message decoded with its schema.
    #[arg(long)]
    check: bool,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
struct KinetostaticArgs {
    /// Carriage position [m] (positive towards wheel 2).
    #[arg(long, allow_hyphen_values = true)]
    d: f64,
    /// Pendulum angle from straight down [rad].
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    gamma: f64,
    /// Which solution to print (default: all).
    #[arg(long, value_enum)]
    variant: Option<Model>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    robot: RobotArgs,
}

#[derive(Args)]
struct PlanArgs {
    /// Start pose X,Y,THETA [m, m, rad].
    #[arg(long, value_parser = parse_pose, allow_hyphen_values = true, default_value = "0,0,0")]
    from: Pose,
    /// Goal pose X,Y,THETA [m, m, rad].
    #[arg(long, value_parser = parse_pose, allow_hyphen_values = true)]
    to: Pose,
    /// Whose minimum turning radius and steering to plan with.
    #[arg(long, value_enum, default_value_t = Variant::Derived)]
    variant: Variant,
    /// Carriage transitions: steps or ramps at d_dot.
    #[arg(long, value_enum, default_value_t = Transitions::Real)]
    transitions: Transitions,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    robot: RobotArgs,
}

fn parse_pose(s: &str) -> Result<Pose, String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| {
            format!(
                "{e}: expected X,Y,THETA (three numbers: metres, metres, radians), e.g. 1,0.5,1.57"
            )
        })?;
    match v[..] {
        [x, y, theta] if v.iter().all(|n| n.is_finite()) => Ok(Pose { x, y, theta }),
        _ => Err(format!(
            "got {} value(s): expected X,Y,THETA (three finite numbers: metres, metres, radians), e.g. 1,0.5,1.57",
            v.len()
        )),
    }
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
    #[arg(long, default_value_t = Settings::default().dt)]
    dt: f64,
    /// Solver substeps per time step (Rapier's `num_solver_iterations`).
    #[arg(long, default_value_t = Settings::default().solver_iterations)]
    substeps: usize,
    /// PGS iterations inside each substep (Rapier's `num_internal_pgs_iterations`;
    /// default: 4).
    #[arg(long)]
    pgs: Option<usize>,
    /// Simulate this URDF instead of the one generated from the parameters.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["params", "set"])]
    urdf: Option<PathBuf>,
    #[command(flatten)]
    robot: RobotArgs,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    /// Also write the run to this JSON file: its drive (d, alpha_rate, law,
    /// drive_start, dt, g, carriage_w) and every sample (`State`, every 10 steps).
    #[arg(long, value_name = "FILE")]
    samples: Option<PathBuf>,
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

/// Runs the command; false when a validation's verdicts were not as expected.
fn run(cli: Cli) -> Result<bool, Error> {
    match cli.command {
        Command::Validate(a) => {
            return validate(scenario::select(a.scenarios.as_deref())?, &a.output)
        }
        Command::Run(a) => return validate(scenario::load_files(&[a.scenario])?, &a.output),
        Command::Inspect(a) => return inspect(&a),
        Command::SpeedAccuracy(a) => speed_accuracy(&a)?,
        Command::Urdf { check: None, robot } => print!("{}", generate_urdf(&params(&robot)?)),
        Command::Urdf {
            check: Some(UrdfCommand::Check { file, json }),
            ..
        } => {
            let robot = load_urdf_file(&file, &LoadOptions::default())?;
            let report = CheckReport::new(&robot);
            if json {
                print_json(&report);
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
            request.settings.solver_iterations = a.substeps;
            request.settings.internal_pgs_iterations = a.pgs;
            request.settings.g = g;
            let run = simulate(&urdf, &file, &request)?;
            if let Some(path) = &a.samples {
                let settings = &request.settings;
                let json = serde_json::json!({
                    "d": request.d,
                    "alpha_rate": request.alpha_rate,
                    "law": request.law,
                    "drive_start": run.drive_start,
                    "dt": settings.dt,
                    "g": settings.g,
                    "carriage_w": settings.carriage_w,
                    "samples": run.samples,
                })
                .to_string();
                std::fs::write(path, json).map_err(|e| Error::io(path, e))?;
            }
            let s = &run.summary;
            if a.json {
                print_json(s);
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
        Command::Kinetostatic(a) => {
            let p = params(&a.robot)?;
            let desc = Description::from_urdf(&generate_urdf(&p), "<generated>")?;
            let rows: Vec<_> = kinetostatic::solutions(&desc, p.g, a.d, a.gamma)?
                .into_iter()
                .filter(|s| a.variant.is_none_or(|m| m == s.model))
                .collect();
            if a.json {
                print_json(&rows);
            } else {
                println!("d = {} m, gamma = {} rad", a.d, a.gamma);
                println!(
                    "{:<11} {:>9} {:>9} {:>10} {:>8} {:>8} {:>10}",
                    "model", "r1 [m]", "r2 [m]", "beta [rad]", "R1 [N]", "R2 [N]", "height [m]"
                );
                for s in rows {
                    let e = &s.equilibrium;
                    println!(
                        "{:<11} {:>9.6} {:>9.6} {:>10.6} {:>8.4} {:>8.4} {:>10.6}",
                        s.model.to_possible_value().expect("named").get_name(),
                        e.r1,
                        e.r2,
                        e.beta,
                        e.load1,
                        e.load2,
                        s.height
                    );
                }
            }
        }
        Command::Plan(a) => {
            let p = params(&a.robot)?;
            let desc = Description::from_urdf(&generate_urdf(&p), "<generated>")?;
            let (variant, transitions) = (a.variant, a.transitions);
            let kin = Kinetostatic::from_description(&desc, p.g);
            let radius = Steering::new(&kin, variant)?
                .turning_radius(desc.carriage_travel)
                .abs();
            let plan = dubins::shortest(a.from, a.to, radius)?;
            let profile = carriage_profile(
                &desc,
                p.g,
                a.from,
                &plan.commands,
                transitions,
                variant,
                (&THESIS_DRIVE.0, THESIS_DRIVE.1),
                1e5,
            )?;
            if a.json {
                let out = serde_json::json!({ "plan": plan, "profile": profile });
                print_json(&out);
            } else {
                println!(
                    "{} for minimum turning radius {:.4} m ({}): total length {:.4} m",
                    plan.word,
                    plan.radius,
                    variant.as_str(),
                    plan.length
                );
                for s in &plan.segments {
                    println!("  {}  {:.4} m", s.kind, s.length);
                }
                println!("d(t) at d_dot = {} m/s (alpha_d = 0.1 t, thesis motor law), from the planar model:", profile.d_dot);
                for (t, d) in &profile.targets {
                    println!("  from t = {t:9.3} s  head for d = {d:+.3} m");
                }
                match profile.finished_at {
                    Some(t) => println!(
                        "done at t = {t:.3} s at ({:.4}, {:.4}, {:.4})",
                        profile.end.x, profile.end.y, profile.end.theta
                    ),
                    None => println!(
                        "not done within the time limit; reached ({:.4}, {:.4}, {:.4})",
                        profile.end.x, profile.end.y, profile.end.theta
                    ),
                }
            }
        }
    }
    Ok(true)
}

/// Prints `value` as pretty JSON.
fn print_json(value: &impl serde::Serialize) {
    println!(
        "{}",
        serde_json::to_string_pretty(value).expect("serialisable")
    );
}

/// Prints a log's summary, or with --check its check; false when the check finds problems.
fn inspect(a: &InspectArgs) -> Result<bool, Error> {
    let summary = inspect::summarise(&a.file)?;
    let check = a.check.then(|| inspect::check(&a.file)).transpose()?;
    if a.json {
        let out = serde_json::json!({ "summary": summary, "check": check });
        print_json(&out);
    } else {
        print!("{summary}");
        if let Some(c) = &check {
            println!(
                "check: {} messages read, {} decoded with their schema, {} index entries; {}",
                c.messages,
                c.decoded,
                c.indexed,
                if c.problems.is_empty() {
                    "valid".to_string()
                } else {
                    format!("{} problem(s):", c.problems.len())
                }
            );
            for p in &c.problems {
                println!("  {p}");
            }
        }
    }
    Ok(check.is_none_or(|c| c.problems.is_empty()))
}

/// Runs `jobs`, prints the summary, writes the report; false when a verdict
/// is not the expected one.
fn validate(jobs: Vec<scenario::Job>, output: &OutputArgs) -> Result<bool, Error> {
    let clock = std::time::Instant::now();
    let logs = (!output.no_logs).then(|| output.out.join("logs"));
    let outputs = validate::validate(&jobs, output.jobs, !output.quiet, logs.as_deref())?;
    let wall = clock.elapsed().as_secs_f64();
    print!("{}", validate::report::summary_table(&outputs));
    validate::report::write(&output.out, &outputs, wall)?;
    let (pass, fail, diverged, unexpected) = validate::tally(&outputs);
    println!(
        "{} scenarios, {pass} PASS, {fail} FAIL, {diverged} DIVERGED; {unexpected} not as expected; {wall:.1} s; report in {}",
        outputs.len(),
        output.out.join("report.md").display()
    );
    let mut ok = validate::all_as_expected(&outputs);
    if let Some(path) = &output.baseline {
        ok &= check_baseline(path, &outputs, output.bless)?;
    }
    Ok(ok)
}

fn speed_accuracy(a: &SpeedAccuracyArgs) -> Result<(), Error> {
    use validate::speed_accuracy::{base_pgs, grid, reference, run_study, write_study};
    let jobs = scenario::select(Some(&a.scenario))?;
    let [job] = jobs.as_slice() else {
        return Err(Error::Argument {
            flag: "--scenario",
            value: a.scenario.clone(),
            message: format!("matches {} jobs; expected one", jobs.len()),
        });
    };
    let study = run_study(job, reference(base_pgs(job)), &grid(job), &|done, total| {
        eprint!("\rspeed-accuracy: {done}/{total} runs");
    })?;
    eprintln!();
    for file in write_study(&a.out, &study)? {
        println!("wrote {file}");
    }
    Ok(())
}

/// Compares a run with a baseline, or with `bless` rewrites the run's entries.
fn check_baseline(
    path: &std::path::Path,
    outputs: &[validate::JobOutput],
    bless: bool,
) -> Result<bool, Error> {
    use validate::baseline::{Baseline, Tolerance};
    if bless {
        let mut baseline = if path.exists() {
            Baseline::load(path)?
        } else {
            Baseline::of(
                &[],
                Tolerance {
                    relative: 1e-6,
                    absolute: 1e-9,
                },
                Default::default(),
            )
        };
        baseline
            .scenarios
            .extend(validate::baseline::values(outputs));
        baseline.save(path)?;
        println!(
            "baseline {} blessed for {} scenario runs",
            path.display(),
            outputs.len()
        );
        return Ok(true);
    }
    let drifts = Baseline::load(path)?.compare(outputs);
    if drifts.is_empty() {
        println!(
            "baseline {}: every metric within its tolerance",
            path.display()
        );
    } else {
        println!("baseline {}: {} change(s):", path.display(), drifts.len());
        for d in &drifts {
            println!("  {d}");
        }
    }
    Ok(drifts.is_empty())
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(2),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
