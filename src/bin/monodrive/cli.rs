//! The command line's types: every subcommand and its arguments (clap).

use clap::{Args, Parser, Subcommand, ValueEnum};
use monodrive::motion::Pose;
use monodrive::multibody::Settings;
use monodrive::planning::Transitions;
use monodrive::reduced::kinetostatic::Model;
use monodrive::reduced::Variant;
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    name = "monodrive",
    version,
    about = "Validation harness for the single-actuator scissor-wheel robot",
    after_help = EXIT_CODES
)]
pub(crate) struct Cli {
    #[command(subcommand)]
    pub(crate) command: Command,
}

impl Cli {
    /// Parses the process's arguments. Negative numbers are values in every
    /// subcommand (`--dt -1` then fails on its range, naming it, not in clap).
    pub(crate) fn parse_args() -> Self {
        use clap::{CommandFactory, FromArgMatches};
        fn negative_numbers(command: clap::Command) -> clap::Command {
            let mut command = command.allow_negative_numbers(true);
            for sub in command.get_subcommands_mut() {
                *sub = negative_numbers(std::mem::take(sub));
            }
            command
        }
        let matches = negative_numbers(Self::command()).get_matches();
        Self::from_arg_matches(&matches).unwrap_or_else(|e| e.exit())
    }
}

/// The exit statuses, as `main` gives them.
const EXIT_CODES: &str = "Exit status: 0 all as expected; 1 error (bad input, I/O); 2 usage \
(bad arguments); 3 a verdict not as expected; 4 a metric moved beyond the baseline; \
5 `inspect --check` found a problem; 130 interrupted (SIGINT/SIGTERM).";

#[derive(Subcommand)]
#[command(subcommand_required = true)]
pub(crate) enum Command {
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
    /// Fit the reduced model's radii r1,2 = c2 ± c1·d to multibody runs over d, motor speed and start phase, and so R_min, each with its standard error.
    Calibrate(CalibrateArgs),
    /// Plan the shortest Dubins path between two poses for the robot's minimum turning radius, and the d(t) that drives it.
    Plan(PlanArgs),
    /// Run the scenario catalog on both models, compare, judge and write a report (the main job).
    Validate(ValidateArgs),
    /// Run one scenario file and write its report.
    Run(RunArgs),
    /// Merge the output directories of `validate --shard K/N` runs into the report, plots and logs one run would give.
    Merge(MergeArgs),
    /// Summarise an MCAP log (topics, counts, time range, metadata, verdicts); --check validates it.
    Inspect(InspectArgs),
    /// Time the multibody of one scenario at a grid of solver settings, compare each with a fine reference run, and plot speed against accuracy.
    SpeedAccuracy(SpeedAccuracyArgs),
}

#[derive(Args)]
pub(crate) struct SpeedAccuracyArgs {
    /// The dynamic scenario job (an embedded name, or a file with one job).
    #[arg(long, default_value = "validity-speed[alpha_rate-1-d-0.3]")]
    pub(crate) scenario: String,
    /// Directory for speed-accuracy.{md,json,svg}.
    #[arg(short, long, value_name = "DIR", default_value = "out")]
    pub(crate) out: PathBuf,
}

#[derive(Args)]
pub(crate) struct ValidateArgs {
    /// Which scenarios: a glob of files (`scenarios/fig-4*.toml`) or of the
    /// embedded catalog's names (`fig-3.*`); default: the whole embedded catalog.
    #[arg(long, value_name = "GLOB")]
    pub(crate) scenarios: Option<String>,
    /// Run only shard K of N (0 ≤ K < N; Slurm's SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT):
    /// a deterministic share of the jobs balanced by estimated cost. DIR also
    /// gets shard.cbor for `monodrive merge`.
    #[arg(long, value_name = "K/N")]
    pub(crate) shard: Option<monodrive::validate::shard::Shard>,
    #[command(flatten)]
    pub(crate) read: ReadArgs,
    #[command(flatten)]
    pub(crate) output: OutputArgs,
}

#[derive(Args)]
pub(crate) struct ReadArgs {
    /// Lift the scenario files' caps (durations, points, steps, grid cells) 100-fold,
    /// as `allow_large = true` in each file would.
    #[arg(long)]
    pub(crate) allow_large: bool,
    /// Also make the claims marked `full = true`: chapter 5's plans driven on the
    /// multibody (several wall minutes; the main job leaves them out).
    #[arg(long)]
    pub(crate) full: bool,
    /// Run every dynamic scenario whose motor ramps over K start phases (its
    /// ramp started k/K of a foot pitch later in run k), each claim judged
    /// over them: INCONCLUSIVE when a bound lies inside the spread. Costs K×.
    #[arg(long, value_name = "K", value_parser = clap::value_parser!(u8).range(1..=64))]
    pub(crate) phases: Option<u8>,
    /// The multibody engines: `rapier` (the reference every claim is judged
    /// against), or `rapier,mujoco` to run MuJoCo on the same URDF and drive
    /// beside it, each claim against the multibody also reported against MuJoCo
    /// (a Python with the PyPI `mujoco`: $MONODRIVE_MUJOCO_PYTHON, else
    /// target/mujoco-venv from benches/mujoco/setup.sh; skipped with a note
    /// when absent).
    #[arg(long, value_name = "LIST", value_delimiter = ',', default_value = "rapier", value_parser = engine)]
    pub(crate) engines: Vec<Engine>,
}

/// A multibody engine.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum Engine {
    /// Rapier, patched (`vendor/PATCHES.md`): the reference.
    Rapier,
    /// MuJoCo, through its Python package.
    Mujoco,
}

/// An engine's name, as `--engines` takes it.
fn engine(s: &str) -> Result<Engine, String> {
    Engine::from_str(s, true).map_err(|_| format!("`{s}`: expected rapier or mujoco"))
}

impl ReadArgs {
    /// As the library reads scenario files; `mujoco` says whether MuJoCo was
    /// asked for and found.
    pub(crate) fn options(&self, mujoco: bool) -> monodrive::scenario::Options {
        monodrive::scenario::Options {
            allow_large: self.allow_large,
            full: self.full,
            phases: self.phases.map(usize::from),
            mujoco,
        }
    }
}

#[derive(Args)]
pub(crate) struct MergeArgs {
    /// The shards' output directories (each the --out of one `validate --shard K/N`).
    #[arg(required = true, value_name = "SHARD_DIR")]
    pub(crate) shards: Vec<PathBuf>,
    /// Directory for the merged report.md, report.json, plots and logs.
    #[arg(short, long, value_name = "DIR", default_value = "out")]
    pub(crate) out: PathBuf,
    #[command(flatten)]
    pub(crate) baseline: BaselineArgs,
}

#[derive(Args)]
pub(crate) struct BaselineArgs {
    /// Compare every metric with this baseline (baselines/*.json); exit 4 when one moved.
    #[arg(long, value_name = "FILE")]
    pub(crate) baseline: Option<PathBuf>,
    /// Rewrite the baseline's entries for the scenarios run (after an intended change).
    #[arg(long, requires = "baseline")]
    pub(crate) bless: bool,
}

#[derive(Args)]
pub(crate) struct RunArgs {
    /// The scenario file.
    pub(crate) scenario: PathBuf,
    #[command(flatten)]
    pub(crate) read: ReadArgs,
    #[command(flatten)]
    pub(crate) output: OutputArgs,
}

#[derive(Args)]
pub(crate) struct OutputArgs {
    /// Directory for report.md, report.json and the plots.
    #[arg(short, long, value_name = "DIR", default_value = "out")]
    pub(crate) out: PathBuf,
    /// Worker threads (0: one per core).
    #[arg(short, long, default_value_t = 0)]
    pub(crate) jobs: usize,
    /// No progress bars.
    #[arg(short, long)]
    pub(crate) quiet: bool,
    /// Do not write the MCAP logs (DIR/logs/<scenario>.mcap).
    #[arg(long)]
    pub(crate) no_logs: bool,
    #[command(flatten)]
    pub(crate) baseline: BaselineArgs,
    #[command(flatten)]
    pub(crate) live: LiveArgs,
}

/// Serving a run live to Foxglove.
#[derive(Args)]
pub(crate) struct LiveArgs {
    /// Serve the run live over the Foxglove WebSocket protocol at ADDR
    /// (HOST:PORT; 127.0.0.1:8765 when only --live is given): the same topics
    /// as the logs, on simulated time. In Foxglove: Open connection → Foxglove
    /// WebSocket → ws://ADDR.
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = "127.0.0.1:8765", value_parser = live_addr)]
    pub(crate) live: Option<std::net::SocketAddr>,
    /// Simulated seconds per wall second while live, or `max` (as fast as it
    /// runs). Default: 1 for `sim`, max for `validate` (the job now running is streamed).
    #[arg(long, value_name = "R", requires = "live", value_parser = live_rate)]
    pub(crate) live_rate: Option<f64>,
}

impl LiveArgs {
    /// The live server's options, `default_rate` when `--live-rate` is not
    /// given (None: as fast as it runs); None without `--live`.
    pub(crate) fn options(
        &self,
        default_rate: Option<f64>,
    ) -> Option<monodrive::recording::live::LiveOptions> {
        let rate = self
            .live_rate
            .map_or(default_rate, |r| r.is_finite().then_some(r));
        self.live
            .map(|addr| monodrive::recording::live::LiveOptions { addr, rate })
    }
}

/// `--live ADDR`: HOST:PORT, the host a name or an address.
fn live_addr(s: &str) -> Result<std::net::SocketAddr, String> {
    use std::net::ToSocketAddrs;
    let expected = "expected HOST:PORT, e.g. 127.0.0.1:8765 or localhost:0 (any free port)";
    let mut addrs = s
        .to_socket_addrs()
        .map_err(|e| format!("`{s}`: {e}; {expected}"))?;
    addrs
        .next()
        .ok_or_else(|| format!("`{s}` names no address; {expected}"))
}

/// `--live-rate R`: a finite R > 0, or `max` (infinite).
fn live_rate(s: &str) -> Result<f64, String> {
    if s == "max" {
        return Ok(f64::INFINITY);
    }
    match s.parse::<f64>() {
        Ok(r) if r.is_finite() && r > 0.0 => Ok(r),
        _ => Err(format!("`{s}`: expected a finite rate > 0, or max")),
    }
}

#[derive(Args)]
pub(crate) struct InspectArgs {
    /// The MCAP log.
    pub(crate) file: PathBuf,
    /// Validate the file's structure: magic, CRCs, statistics and indexes
    /// against the messages, every message decoded with its schema.
    #[arg(long)]
    pub(crate) check: bool,
    /// Print JSON.
    #[arg(long)]
    pub(crate) json: bool,
}

#[derive(Args)]
pub(crate) struct KinetostaticArgs {
    /// Carriage position [m] (positive towards wheel 2).
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) d: f64,
    /// Pendulum angle from straight down [rad].
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub(crate) gamma: f64,
    /// Which solution to print (default: all).
    #[arg(long, value_enum)]
    pub(crate) variant: Option<Model>,
    /// Print JSON.
    #[arg(long)]
    pub(crate) json: bool,
    #[command(flatten)]
    pub(crate) robot: RobotArgs,
}

#[derive(Args)]
pub(crate) struct PlanArgs {
    /// Start pose X,Y,THETA [m, m, rad].
    #[arg(long, value_parser = parse_pose, allow_hyphen_values = true, default_value = "0,0,0")]
    pub(crate) from: Pose,
    /// Goal pose X,Y,THETA [m, m, rad].
    #[arg(long, value_parser = parse_pose, allow_hyphen_values = true)]
    pub(crate) to: Pose,
    /// Whose minimum turning radius and steering to plan with. The default,
    /// calibrated, is the radius the robot drives: derived's equations on radii
    /// fitted to the multibody at the thesis' motor speed (`monodrive calibrate`,
    /// ~20 s, unless --calibration gives them); derived and as-printed take the
    /// kinetostatics' radii, which turn tighter than the robot can.
    #[arg(long, value_enum, default_value_t = Variant::Calibrated)]
    pub(crate) variant: Variant,
    /// The fitted radii to plan the calibrated variant with: a file of
    /// `monodrive calibrate --out` (its [calibrated] c1, c2).
    #[arg(long, value_name = "FILE.toml")]
    pub(crate) calibration: Option<PathBuf>,
    /// Carriage transitions: steps or ramps at d_dot.
    #[arg(long, value_enum, default_value_t = Transitions::Real)]
    pub(crate) transitions: Transitions,
    /// Print JSON.
    #[arg(long)]
    pub(crate) json: bool,
    #[command(flatten)]
    pub(crate) robot: RobotArgs,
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
pub(crate) enum UrdfCommand {
    /// Load a URDF into Rapier and print its link tree, bodies, DoFs, mass, couplings, springs and what was ignored.
    Check {
        /// The URDF file.
        file: PathBuf,
        /// Print JSON.
        #[arg(long)]
        json: bool,
        /// How the URDF is loaded.
        #[command(flatten)]
        load: LoadArgs,
    },
}

/// How a URDF file is loaded: its base, its meshes and its size caps.
#[derive(Args)]
pub(crate) struct LoadArgs {
    /// Load a URDF beyond the size caps (64 MiB of URDF, 64 MiB per mesh, 1000 links).
    #[arg(long)]
    pub(crate) allow_large: bool,
    #[command(flatten)]
    pub(crate) base: BaseArgs,
    #[command(flatten)]
    pub(crate) meshes: MeshArgs,
}

/// Whether a URDF's root link floats, and whether its inertias are repaired.
#[derive(Args)]
pub(crate) struct BaseArgs {
    /// Repair an inertia whose principal moments a ≤ b ≤ c break the triangle
    /// inequality a + b ≥ c (CAD exports often miss by under 1 %): the two
    /// smaller are scaled up to a + b = c, about the same axes, and a note
    /// says what changed. MuJoCo's `balanceinertia`, opt-in as there.
    #[arg(long)]
    pub(crate) balance_inertia: bool,
    /// Attach the root link to the world. By default it is fixed when it is
    /// named `world` or has no mass (the ROS and PyBullet convention), and
    /// floats otherwise.
    #[arg(long, conflicts_with = "floating_base")]
    pub(crate) fixed_base: bool,
    /// Let the root link float, even when it is named `world` or has no mass
    /// (which is then an error).
    #[arg(long)]
    pub(crate) floating_base: bool,
}

/// Where a URDF's meshes are found and how they collide.
#[derive(Args)]
pub(crate) struct MeshArgs {
    /// A directory holding ROS packages, for `package://NAME/…` mesh filenames
    /// (DIR/NAME/…); repeat it for more. Searched before ROS_PACKAGE_PATH and
    /// AMENT_PREFIX_PATH's share/.
    #[arg(long, value_name = "DIR")]
    pub(crate) package_path: Vec<PathBuf>,
    /// How `<collision><mesh>` is simulated: its convex hull (as MuJoCo and
    /// PyBullet do), or its triangles.
    #[arg(long, value_enum, default_value_t = MeshMode::Hull)]
    pub(crate) mesh_collision: MeshMode,
}

/// `--mesh-collision`.
#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum MeshMode {
    /// The mesh's convex hull.
    Hull,
    /// The mesh's triangles.
    Trimesh,
}

#[derive(Args)]
pub(crate) struct CalibrateArgs {
    /// Also write the fit to this TOML file (c1, c2, r_min under [calibrated], derived's under [derived]).
    #[arg(short, long, value_name = "FILE.toml")]
    pub(crate) out: Option<PathBuf>,
    /// Start phases per (d, motor speed), spread over one foot pitch.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=32))]
    pub(crate) phases: u32,
    /// Print JSON (every run's κ and ρ too; its turning radius is ρ/κ).
    #[arg(long)]
    pub(crate) json: bool,
    #[command(flatten)]
    pub(crate) robot: RobotArgs,
}

#[derive(Args)]
pub(crate) struct RobotArgs {
    /// Robot parameters from a TOML file (the names of `--set`).
    #[arg(long, value_name = "FILE")]
    pub(crate) params: Option<PathBuf>,
    /// Override one parameter, e.g. `--set feet=12` (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub(crate) set: Vec<String>,
}

#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum Law {
    /// Thesis 4.1 step 7, literally (no mass matrix).
    Thesis,
    /// Computed torque on the pendulum joint.
    ComputedTorque,
    /// No motor torque: the pendulum turns freely on the shaft.
    Free,
}

#[derive(Args)]
pub(crate) struct SimArgs {
    /// Simulated seconds of drive (after the carriage has settled).
    #[arg(long, default_value_t = 20.0)]
    pub(crate) duration: f64,
    /// Carriage position held during the drive [m].
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub(crate) d: f64,
    /// Slope of alpha_d(t) [rad/s] (the thesis' drive).
    #[arg(long, default_value_t = monodrive::control::THESIS_ALPHA_RATE, allow_hyphen_values = true)]
    pub(crate) alpha_rate: f64,
    /// Motor torque law.
    #[arg(long, value_enum, default_value_t = Law::Thesis)]
    pub(crate) law: Law,
    /// Controller gain w [rad/s] (the thesis' drive).
    #[arg(long, default_value_t = monodrive::control::THESIS_DRIVE.law.w().expect("the thesis' law has a gain"))]
    pub(crate) w: f64,
    /// Ground slope about the y axis [rad], downhill ahead (+x).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub(crate) slope: f64,
    /// The wheels' rolling rate at t = 0 [rad/s] (a rimless wheel on a gentle slope needs the push).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub(crate) start_rate: f64,
    /// Time step [s].
    #[arg(long, default_value_t = Settings::default().dt)]
    pub(crate) dt: f64,
    /// Solver substeps per time step (Rapier's `num_solver_iterations`).
    #[arg(long, default_value_t = Settings::default().solver_iterations)]
    pub(crate) substeps: usize,
    /// PGS iterations inside each substep (Rapier's `num_internal_pgs_iterations`;
    /// default: 4).
    #[arg(long)]
    pub(crate) pgs: Option<usize>,
    /// Simulate this URDF instead of the one generated from the parameters. A
    /// URDF that is not a monodrive robot runs passively: joints free, under
    /// gravity, on the ground.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["params", "set"])]
    pub(crate) urdf: Option<PathBuf>,
    #[command(flatten)]
    pub(crate) meshes: MeshArgs,
    #[command(flatten)]
    pub(crate) base: BaseArgs,
    #[command(flatten)]
    pub(crate) robot: RobotArgs,
    /// Print JSON.
    #[arg(long)]
    pub(crate) json: bool,
    /// Run beyond the caps: 1e8 steps, a URDF of 64 MiB or 1000 links.
    #[arg(long)]
    pub(crate) allow_large: bool,
    /// Also write the run to this JSON file: its drive (d, alpha_rate, law,
    /// drive_start, dt, g, carriage_w) and every sample (`State`, every 10 steps).
    #[arg(long, value_name = "FILE")]
    pub(crate) samples: Option<PathBuf>,
    /// Also log the run to this MCAP file (the robot's link frames and
    /// geometry, its state, the summary), for Foxglove.
    #[arg(long, value_name = "FILE.mcap")]
    pub(crate) log: Option<PathBuf>,
    #[command(flatten)]
    pub(crate) live: LiveArgs,
}
