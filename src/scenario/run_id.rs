//! A run's name in scenarios, reports and logs ([`RunId`]), and its colour.

use crate::reduced::kinetostatic::Model as StaticModel;
use crate::reduced::Variant;
use std::fmt;

/// The second engine's run name.
pub const MUJOCO: &str = "mujoco";

/// The rigid rimless wheel's run name ([`crate::rimless`]).
pub const RIMLESS: &str = "rimless";

/// The quasi-static tipping law's name ([`crate::tipping`]).
pub const TIPPING: &str = "tipping";

/// A run in a scenario: the multibody, a reduced variant (with `/perfect`,
/// the same variant on perfect carriage steps), or a kinetostatic solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum RunId {
    /// The Rapier multibody (on a planned d(t), `derived`'s plan).
    Multibody,
    /// The multibody driven by another variant's plan (`multibody/calibrated`).
    MultibodyOn(Variant),
    /// Closed-loop tracking of the commands' path ([`crate::tracking`]) on
    /// the multibody (`None`: `multibody/tracking`) or on a reduced variant
    /// (`derived/tracking`).
    Tracking(Option<Variant>),
    /// A reduced dynamic model; `perfect` replaces the carriage's ramps by steps.
    Reduced {
        /// Which variant.
        variant: Variant,
        /// On perfect steps.
        perfect: bool,
    },
    /// A kinetostatic solution (eq. 3.1–3.5 or a linearisation).
    Static(StaticModel),
    /// The second multibody engine: MuJoCo on the same URDF and drive
    /// ([`crate::mujoco`], `validate --engines rapier,mujoco`).
    MuJoCo,
    /// The rigid rimless wheel of the robot on the scenario's slope, from its
    /// start rate ([`crate::rimless`]): the closed forms' own trajectory.
    Rimless,
    /// The quasi-static tipping law on the statics of the judged run's own
    /// stance as it tips ([`crate::tipping`]): no trajectory of its own, so
    /// a claim against it is judged on `tip_gamma_relative` only.
    Tipping,
}

impl RunId {
    /// The multibody's name, and the prefix of the runs on it.
    const MULTIBODY: &'static str = "multibody";

    /// The name used in files and reports.
    pub fn name(&self) -> String {
        match self {
            RunId::Multibody => Self::MULTIBODY.into(),
            RunId::MultibodyOn(v) => format!("multibody/{}", v.as_str()),
            RunId::Tracking(plant) => {
                format!(
                    "{}/tracking",
                    plant.map_or(Self::MULTIBODY, Variant::as_str)
                )
            }
            RunId::Reduced { variant, perfect } => {
                format!(
                    "{}{}",
                    variant.as_str(),
                    if *perfect { "/perfect" } else { "" }
                )
            }
            RunId::Static(m) => m.as_str().into(),
            RunId::MuJoCo => MUJOCO.into(),
            RunId::Rimless => RIMLESS.into(),
            RunId::Tipping => TIPPING.into(),
        }
    }

    /// Parses a name for a scenario of the given kind.
    pub(super) fn parse(s: &str, kinetostatic: bool) -> Option<Self> {
        let variant = |v: &str| Variant::ALL.into_iter().find(|x| x.as_str() == v);
        if s == Self::MULTIBODY {
            return Some(RunId::Multibody);
        }
        if s == MUJOCO && !kinetostatic {
            return Some(RunId::MuJoCo);
        }
        if s == RIMLESS && !kinetostatic {
            return Some(RunId::Rimless);
        }
        if s == TIPPING && !kinetostatic {
            return Some(RunId::Tipping);
        }
        if kinetostatic {
            return StaticModel::ALL
                .into_iter()
                .find(|m| m.as_str() == s)
                .map(RunId::Static);
        }
        match s.split_once('/') {
            Some((Self::MULTIBODY, "tracking")) => Some(RunId::Tracking(None)),
            Some((v, "tracking")) => variant(v).map(|v| RunId::Tracking(Some(v))),
            Some((Self::MULTIBODY, v)) => variant(v)
                .filter(|v| *v != Variant::Derived)
                .map(RunId::MultibodyOn),
            Some((v, "perfect")) => variant(v).map(|variant| RunId::Reduced {
                variant,
                perfect: true,
            }),
            Some(_) => None,
            None => variant(s).map(|variant| RunId::Reduced {
                variant,
                perfect: false,
            }),
        }
    }
}

impl RunId {
    /// Whether it is a multibody run.
    pub fn is_multibody(self) -> bool {
        matches!(
            self,
            RunId::Multibody | RunId::MultibodyOn(_) | RunId::Tracking(None)
        )
    }
}

impl RunId {
    /// `derived`, the reduced model re-derived from the thesis' assumptions.
    pub const DERIVED: RunId = RunId::Reduced {
        variant: Variant::Derived,
        perfect: false,
    };
    /// `as_printed`, the thesis' formulas literally.
    pub const AS_PRINTED: RunId = RunId::Reduced {
        variant: Variant::AsPrinted,
        perfect: false,
    };
    /// `calibrated`, derived's equations on the multibody's fitted radii.
    pub const CALIBRATED: RunId = RunId::Reduced {
        variant: Variant::Calibrated,
        perfect: false,
    };
    /// `exact`, eq. 3.1–3.5 solved exactly (a kinetostatic model).
    pub const EXACT: RunId = RunId::Static(StaticModel::Exact);
    /// `two_feet`, eq. 3.1–3.5 on two feet at ±π/N (a kinetostatic model).
    pub const TWO_FEET: RunId = RunId::Static(StaticModel::TwoFeet);
    /// `calibrated/perfect`, calibrated on perfect carriage steps.
    pub const CALIBRATED_PERFECT: RunId = RunId::Reduced {
        variant: Variant::Calibrated,
        perfect: true,
    };
    /// `derived/perfect`, derived on perfect carriage steps.
    pub const DERIVED_PERFECT: RunId = RunId::Reduced {
        variant: Variant::Derived,
        perfect: true,
    };

    /// The run a name (dynamic or kinetostatic) names.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::parse(name, false).or_else(|| Self::parse(name, true))
    }

    /// Whether `name` names a multibody run ([`Self::is_multibody`]).
    pub fn names_multibody(name: &str) -> bool {
        Self::from_name(name).is_some_and(Self::is_multibody)
    }

    /// The colour (RGB) the run is drawn in, the same in the report's plots
    /// and in the logs' 3D scenes; chosen apart from the URDF's own materials.
    /// A kinetostatic model and the reduced variant of its name share one.
    pub fn colour(self) -> [u8; 3] {
        use Variant::{AsPrinted, Calibrated, Derived};
        match self {
            RunId::Multibody => [0xe6, 0x80, 0x1a],
            RunId::MultibodyOn(Calibrated) => [0x99, 0x33, 0x00],
            RunId::Tracking(None) => [0xc0, 0x00, 0x30],
            RunId::Tracking(Some(Calibrated)) => [0x00, 0x90, 0x60],
            RunId::Reduced { variant, perfect } => match (variant, perfect) {
                (Calibrated, false) => [0x00, 0x60, 0xa0],
                (Derived, false) => [0x00, 0xc8, 0xff],
                (AsPrinted, false) => [0xff, 0x00, 0xc8],
                (Derived, true) => [0x2c, 0xa0, 0x2c],
                (AsPrinted, true) => [0xd4, 0xb0, 0x00],
                (Calibrated, true) => GREY,
            },
            RunId::MultibodyOn(_) | RunId::Tracking(Some(_)) => GREY,
            RunId::Static(StaticModel::Exact) => [0x94, 0x67, 0xbd],
            RunId::Static(StaticModel::TwoFeet) => [0x8c, 0x56, 0x4b],
            RunId::Static(StaticModel::AsPrinted) => Self::AS_PRINTED.colour(),
            RunId::Static(StaticModel::Derived) => Self::DERIVED.colour(),
            RunId::MuJoCo => [0x6a, 0x3d, 0x9a],
            RunId::Rimless => [0x17, 0xbe, 0xcf],
            RunId::Tipping => GREY,
        }
    }
}

/// The colour of what is no run, or of a run given none of its own.
pub(super) const GREY: [u8; 3] = [0x7f, 0x7f, 0x7f];

/// The colour (RGB) of the run named `name` ([`RunId::colour`]), grey for
/// a name that is no run.
pub fn run_colour(name: &str) -> [u8; 3] {
    RunId::from_name(name).map_or(GREY, RunId::colour)
}

impl fmt::Display for RunId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}
