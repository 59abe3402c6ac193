//! What every reduced model shares: the variant it reads the thesis by, the
//! disk-pendulum's parameters, the robot as the models see it, and the
//! trait the runner drives.

use super::{kinetostatic, steering};
use crate::control::Inputs;
use crate::motion::Pose;
use crate::state::State;
use serde::{Deserialize, Serialize};

/// Which reading of the thesis' formulas a reduced model uses.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Hash,
    PartialOrd,
    Ord,
    Serialize,
    Deserialize,
    clap::ValueEnum,
)]
#[serde(rename_all = "snake_case")]
pub enum Variant {
    /// The thesis' formulas, literally.
    AsPrinted,
    /// Re-derived from the thesis' own assumptions.
    Derived,
    /// `Derived`'s equations on the radii r1,2 = c2 ± c1·d fitted to the
    /// multibody ([`crate::calibrate`]) instead of the kinetostatics' own.
    Calibrated,
}

impl Variant {
    /// Every variant, printed first.
    pub const ALL: [Variant; 3] = [Variant::AsPrinted, Variant::Derived, Variant::Calibrated];

    /// The two that need no multibody: the thesis' formulas and their re-derivation.
    pub const THESIS: [Variant; 2] = [Variant::AsPrinted, Variant::Derived];

    /// The name used in files and on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            Variant::AsPrinted => "as_printed",
            Variant::Derived => "derived",
            Variant::Calibrated => "calibrated",
        }
    }
}

/// The rolling disk with a pendulum that both dynamic models share (thesis
/// 4.1, Fig. 4.1), with every constant read from the robot description.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DiskPendulum {
    /// M1: shaft, wheels and feet \[kg\].
    pub m1: f64,
    /// M2: frame and carriage \[kg\].
    pub m2: f64,
    /// lp: pendulum COM from the shaft axis \[m\].
    pub lp: f64,
    /// r = c2 = (r1 + r2)/2: the disk's constant radius (thesis 3.2, conclusion 2) \[m\].
    pub r: f64,
    /// J1: the rolling side's inertia about the vertical, feet at radius r \[kg·m²\].
    pub j1: f64,
    /// J2: the rolling side's inertia about the shaft, feet at radius r \[kg·m²\].
    pub j2: f64,
    /// J3: the pendulum's inertia about its own COM (parallel to the shaft) \[kg·m²\].
    pub j3: f64,
    /// What the shared torque laws need of the pendulum: its inertia about
    /// the shaft axis, J3 + M2·lp², and its gravity torque M2·g·lp
    /// ([`crate::robot::Description::pendulum`]).
    pub pendulum: crate::control::Pendulum,
    /// g \[m/s²\].
    pub g: f64,
}

impl DiskPendulum {
    /// The disk-pendulum of a robot description, of radius c2 from its
    /// kinetostatics. The feet (all of the description's foot mass) are placed
    /// on the disk's rim: at radius r for J2, and spread round a vertical
    /// circle (mean x² = r²/2) for J1.
    pub fn new(d: &crate::robot::Description, kinetostatic: &kinetostatic::Kinetostatic) -> Self {
        let r = kinetostatic.c2();
        Self {
            m1: d.m1,
            m2: d.m2,
            lp: d.lp,
            r,
            j1: d.yaw_inertia + d.foot_mass * r * r / 2.0,
            j2: d.rolling_inertia + d.foot_mass * r * r,
            j3: d.pendulum_inertia - d.m2 * d.lp * d.lp,
            pendulum: d.pendulum(kinetostatic.g),
            g: kinetostatic.g,
        }
    }
}

/// What each reduced dynamic model is built from: the disk-pendulum's
/// constants, the kinetostatics its radii come from, and the variant's
/// steering formulas.
#[derive(Debug, Clone, Copy)]
pub struct ReducedRobot {
    /// Masses, lengths and inertias.
    pub body: DiskPendulum,
    /// The kinetostatic model the radii come from.
    pub kinetostatic: kinetostatic::Kinetostatic,
    /// θ̇/φ̇ and ρ.
    pub steering: steering::Steering,
    /// Which formulas.
    pub variant: Variant,
}

impl ReducedRobot {
    /// The reduced robot of a description, in `variant`.
    pub fn new(
        description: &crate::robot::Description,
        g: f64,
        variant: Variant,
    ) -> Result<Self, kinetostatic::NoEquilibrium> {
        let kinetostatic = kinetostatic::Kinetostatic::from_description(description, g);
        Ok(Self {
            body: DiskPendulum::new(description, &kinetostatic),
            steering: steering::Steering::new(&kinetostatic, variant)?,
            kinetostatic,
            variant,
        })
    }

    /// The wheel fields of the shared record at carriage position d, from
    /// the variant's linearised radii.
    pub fn wheel_state(&self, d: f64) -> crate::state::State {
        self.kinetostatic
            .linear_equilibrium(&self.steering.linear, d)
            .wheel_state(self.kinetostatic.ls)
    }
}

/// What the runner needs of a model whose state is `[f64; N]`.
pub trait ReducedModel<const N: usize> {
    /// The state at rest at `start` with the motor at angle α.
    fn initial(&self, start: Pose, alpha: f64) -> [f64; N];
    /// dy/dt at time t with the carriage at (d, ḋ).
    fn rhs(&self, t: f64, y: &[f64; N], carriage: (f64, f64), inputs: &Inputs) -> [f64; N];
    /// The state just after d jumps to `d` (perfect steps). Identity by default.
    fn carriage_jump(&self, y: &[f64; N], d: f64) -> [f64; N] {
        let _ = d;
        *y
    }
    /// θ at y.
    fn heading(&self, y: &[f64; N]) -> f64;
    /// Path length of the shaft centre at y.
    fn path(&self, y: &[f64; N]) -> f64;
    /// The shared record at y.
    fn record(&self, t: f64, y: &[f64; N], carriage: (f64, f64), inputs: &Inputs) -> State;
}
