//! Errors, each naming the file, the element or field, and what was expected.

use std::path::Path;

/// Everything that can go wrong with the harness' inputs or a run.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read or written.
    #[error("{file}: {message}")]
    Io {
        /// The file.
        file: String,
        /// What the operating system said.
        message: String,
    },
    /// A shard of a run cannot be merged with the others (`monodrive merge`).
    #[error("{dir}: {message}")]
    Shard {
        /// The shard's output directory.
        dir: String,
        /// What was wrong and what was expected.
        message: String,
    },
    /// A TOML file did not parse (the message carries line, column and field).
    #[error("{file}: {message}")]
    Toml {
        /// The file.
        file: String,
        /// The parser's message.
        message: String,
    },
    /// A parameter is out of its range.
    #[error("parameter {name} = {}: expected {expected}", compact(*value))]
    Param {
        /// The parameter's name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The valid range.
        expected: String,
    },
    /// A `--set NAME=VALUE` override is malformed.
    #[error("--set {assignment:?}: {message}")]
    Override {
        /// The assignment as given.
        assignment: String,
        /// What is wrong with it.
        message: String,
    },
    /// A command-line argument is malformed or matches nothing.
    #[error("{flag} {value:?}: {message}")]
    Argument {
        /// The flag, e.g. `--scenarios`.
        flag: &'static str,
        /// Its value as given.
        value: String,
        /// What is wrong and what was expected.
        message: String,
    },
    /// A URDF is malformed or describes something the loader cannot simulate.
    #[error("{file}{}: {element}: {message}", line.map(|l| format!(":{l}")).unwrap_or_default())]
    Urdf {
        /// The file (or `<string>`).
        file: String,
        /// Line of the offending element, when it can be located.
        line: Option<u32>,
        /// The element, e.g. `joint "motor"`.
        element: String,
        /// What was wrong and what was expected.
        message: String,
    },
    /// A URDF lacks a part the monodrive models need (e.g. no joint named `motor`).
    #[error("{file}: not a monodrive robot: {message}")]
    NotMonodrive {
        /// The file.
        file: String,
        /// What is missing.
        message: String,
    },
    /// The robot has no static equilibrium to start from (e.g. springs too soft for its weight).
    #[error("the robot cannot stand: {message}")]
    CannotStand {
        /// Why.
        message: String,
    },
    /// A simulation produced non-finite numbers.
    #[error("simulation diverged at t = {time:.4} s: {message}")]
    Diverged {
        /// Simulated time of the divergence.
        time: f64,
        /// What went non-finite.
        message: String,
    },
    /// The kinetostatic equations have no solution.
    #[error(transparent)]
    NoEquilibrium(#[from] NoEquilibrium),
    /// No Dubins path exists for the request.
    #[error(transparent)]
    NoPath(#[from] NoPath),
    /// An external engine (MuJoCo's Python) could not run or answer.
    #[error("{engine}: {message}")]
    Engine {
        /// Which engine, and the program run.
        engine: String,
        /// What went wrong.
        message: String,
    },
    /// A reduced model's integration failed.
    #[error("reduced model: {0}")]
    Integration(#[from] OdeError),
}

/// A number as a person reads it: plain, or in exponent form when very large or
/// small (1e300, not three hundred digits).
fn compact(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-4..1e9).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

impl Error {
    /// An I/O error on `path`.
    pub fn io(path: &Path, e: std::io::Error) -> Self {
        Error::Io {
            file: path.display().to_string(),
            message: e.to_string(),
        }
    }
}

/// Why no equilibrium exists.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NoEquilibrium {
    /// The calibrated variant was asked for radii nobody fitted.
    #[error("the calibrated variant needs the radii fitted to the multibody (monodrive calibrate); none were given")]
    NotCalibrated,
    /// A wheel would shrink to zero radius (or below).
    #[error("at d = {d} m, γ = {gamma} rad wheel {wheel} would reach radius {radius:.4} m ≤ 0: no equilibrium")]
    WheelCollapses {
        /// d.
        d: f64,
        /// γ.
        gamma: f64,
        /// 1 or 2.
        wheel: u32,
        /// The radius Newton reached.
        radius: f64,
    },
    /// Newton did not converge.
    #[error(
        "at d = {d} m, γ = {gamma} rad Newton's method did not converge (residual {residual:e})"
    )]
    NoConvergence {
        /// d.
        d: f64,
        /// γ.
        gamma: f64,
        /// Last residual norm.
        residual: f64,
    },
}

/// Why no path was found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "no Dubins path for turning radius {radius} m: expected a finite radius > 0 and finite poses"
)]
pub struct NoPath {
    /// The radius asked for.
    pub radius: f64,
}

/// Why an integration stopped early.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OdeError {
    /// The step size fell below what the time resolution allows.
    #[error(
        "the step size fell to {h:e} s at t = {t} s: the problem is too stiff or singular there"
    )]
    StepTooSmall {
        /// Time \[s\].
        t: f64,
        /// Step \[s\].
        h: f64,
    },
    /// The state became NaN or infinite.
    #[error("the state became non-finite at t = {t} s")]
    NonFinite {
        /// Time \[s\].
        t: f64,
    },
}
