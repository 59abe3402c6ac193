//! Mechanism indicators: what in the multibody breaks one of the thesis'
//! simplifications, each a number with the limit at which it breaks. The
//! samples carry them ([`State::grip1`], [`State::lateral`],
//! [`State::landing`], β, γ, the loads and contact counts); a run is summarised by its worst
//! values over a window, and a validity boundary names the first to cross.

use crate::robot::Description;
use crate::state::State;
use serde::{Deserialize, Serialize};

/// A wheel's traction use at which it counts as at Coulomb's limit: the
/// cone caps the use at 1, and the solver reaches it to about 1 %.
pub const GRIP_LIMIT: f64 = 0.98;

/// A run's worst indicator values over a window.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Indicators {
    /// Smallest ground reaction on either wheel over its static share
    /// (M1 + M2)·g/2 \[-\]: 0 once a wheel has left the ground.
    pub min_load: f64,
    /// The largest share of the samples in which a wheel has no foot on the
    /// ground \[-\]: past a quarter, the robot pivots on its other wheel.
    pub airborne: f64,
    /// The largest share of the samples in which a wheel sits on its spring's
    /// stop (spring length within a foot diameter of [`Description::spring_stop`])
    /// \[-\]: there its radius no longer follows Hooke's law (ch. 3), and past
    /// full compression the statics have no equilibrium.
    #[serde(default)]
    pub bottomed: f64,
    /// Skid: the share of the wheels' roll the ground does not see,
    /// 1 − distance/(c2·Δφ) over whole foot cycles \[-\]; the rolling disk's
    /// is 0, and past 0.1 a tenth of the roll is lost to slip.
    pub skid: f64,
    /// The share of the samples in which a wheel's traction use
    /// ([`State::grip1`]) is at Coulomb's limit (≥ [`GRIP_LIMIT`]) \[-\].
    #[serde(default)]
    pub grip: f64,
    /// Largest lateral acceleration over the tip-over limit \[-\]: tips at 1.
    pub lateral: f64,
    /// Mean foot-landing frequency over the spring's bounce frequency \[-\]:
    /// above 1 the radii cannot follow the load quasi-statically.
    pub landing: f64,
    /// Largest shaft tilt |β| \[rad\].
    pub beta: f64,
    /// Largest pendulum swing |γ| \[rad\]: at π/2 the pendulum is level and
    /// the motor can drive the wheels no harder.
    pub gamma: f64,
    /// 1 when the wheels rolled no whole foot pitch 2π/N in the window, else
    /// 0: the pendulum could not tip the robot over its next foot.
    #[serde(default)]
    pub stall: f64,
}

/// A way the simplification breaks, read off one indicator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mechanism {
    /// A wheel is off the ground a quarter of the time: the rolling-contact assumption (§4.1).
    Hop,
    /// The wheels skid: no slip or skid (§5.2.2).
    Slip,
    /// The robot tips onto its outer wheel: centrifugal force has no effect (§5.2.2).
    Tip,
    /// The feet land faster than the springs bounce: quasi-static radii (§4.1).
    SpringLag,
    /// The pendulum swings level: the drive saturates (§4.1's pendulum).
    PendulumLevel,
    /// The robot cannot tip over its next foot and never rolls: the disk rolls on any drive (§4.1).
    Stall,
    /// A wheel's spring is compressed to its stop: the radii follow Hooke's law (ch. 3).
    Bottoming,
}

impl Mechanism {
    /// Every mechanism, in the order a boundary names them.
    pub const ALL: [Mechanism; 7] = [
        Mechanism::Stall,
        Mechanism::Bottoming,
        Mechanism::Hop,
        Mechanism::Slip,
        Mechanism::Tip,
        Mechanism::SpringLag,
        Mechanism::PendulumLevel,
    ];

    /// The report's name.
    pub fn as_str(self) -> &'static str {
        match self {
            Mechanism::Hop => "hop",
            Mechanism::Slip => "slip",
            Mechanism::Tip => "tip",
            Mechanism::SpringLag => "spring lag",
            Mechanism::PendulumLevel => "pendulum level",
            Mechanism::Stall => "stall",
            Mechanism::Bottoming => "bottoming",
        }
    }

    /// The indicator it reads, as the report names it, and its limit.
    pub fn indicator(self) -> (&'static str, f64) {
        match self {
            Mechanism::Hop => ("airborne", 0.25),
            Mechanism::Slip => ("skid", 0.1),
            Mechanism::Tip => ("lateral", 1.0),
            Mechanism::SpringLag => ("landing", 1.0),
            Mechanism::PendulumLevel => ("gamma", std::f64::consts::FRAC_PI_2),
            Mechanism::Stall => ("stall", 1.0),
            Mechanism::Bottoming => ("bottomed", 0.25),
        }
    }

    /// The indicator's value in `i`.
    pub fn value(self, i: &Indicators) -> f64 {
        match self {
            Mechanism::Hop => i.airborne,
            Mechanism::Slip => i.skid,
            Mechanism::Tip => i.lateral,
            Mechanism::SpringLag => i.landing,
            Mechanism::PendulumLevel => i.gamma,
            Mechanism::Stall => i.stall,
            Mechanism::Bottoming => i.bottomed,
        }
    }

    /// Whether `i` has reached the limit.
    pub fn crossed(self, i: &Indicators) -> bool {
        self.value(i) >= self.indicator().1
    }
}

impl Indicators {
    /// The worst values over the samples from `t_from` on (every sample when
    /// none is that late); None without samples.
    pub fn of(samples: &[State], t_from: f64, robot: &Description, g: f64) -> Option<Self> {
        let window: Vec<&State> = match samples.iter().position(|s| s.t >= t_from) {
            Some(i) => samples[i..].iter().collect(),
            None => samples.iter().collect(),
        };
        if window.is_empty() {
            return None;
        }
        let share = (robot.m1 + robot.m2) * g / 2.0;
        let on_stop = robot.spring_stop + 2.0 * robot.foot_radius;
        let max = |f: &dyn Fn(&State) -> f64| window.iter().map(|s| f(s)).fold(0.0, f64::max);
        let summary = super::summarise(samples, t_from, robot, g);
        let rolled = summary.speed_ratio;
        let stalled = summary.foot_cycles == 0;
        let share_of = |f: &dyn Fn(&State) -> bool| {
            window.iter().filter(|s| f(s)).count() as f64 / window.len() as f64
        };
        Some(Self {
            min_load: window
                .iter()
                .map(|s| s.load1.min(s.load2) / share)
                .fold(f64::INFINITY, f64::min),
            airborne: share_of(&|s| s.contacts1 == 0).max(share_of(&|s| s.contacts2 == 0)),
            bottomed: share_of(&|s| s.q1 < on_stop).max(share_of(&|s| s.q2 < on_stop)),
            skid: if rolled.is_finite() && !stalled {
                1.0 - rolled
            } else {
                0.0
            },
            grip: share_of(&|s| s.grip1.max(s.grip2) >= GRIP_LIMIT),
            lateral: max(&|s| s.lateral),
            landing: window.iter().map(|s| s.landing).sum::<f64>() / window.len() as f64,
            beta: max(&|s| s.beta.abs()),
            gamma: max(&|s| s.gamma.abs()),
            stall: if stalled { 1.0 } else { 0.0 },
        })
    }

    /// The worst of several runs' (an ensemble's phases).
    pub fn worst(all: &[Indicators]) -> Option<Self> {
        let first = *all.first()?;
        Some(all.iter().fold(first, |a, b| Self {
            min_load: a.min_load.min(b.min_load),
            airborne: a.airborne.max(b.airborne),
            bottomed: a.bottomed.max(b.bottomed),
            skid: a.skid.max(b.skid),
            grip: a.grip.max(b.grip),
            lateral: a.lateral.max(b.lateral),
            landing: a.landing.max(b.landing),
            beta: a.beta.max(b.beta),
            gamma: a.gamma.max(b.gamma),
            stall: a.stall.max(b.stall),
        }))
    }

    /// The mechanisms whose limits these values have crossed.
    pub fn crossed(&self) -> Vec<Mechanism> {
        Mechanism::ALL
            .into_iter()
            .filter(|m| m.crossed(self))
            .collect()
    }
}
