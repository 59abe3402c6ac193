//! Inputs shared by both models, so that a comparison sees identical inputs:
//! the desired motor angle α_d(t), the motor torque law, and the carriage
//! command d(t) rate-limited to d_dot (thesis 5.2.1).

use serde::{Deserialize, Serialize};

/// The foot pitch of a wheel of `feet` feet: the angle 2π/N between
/// neighbouring feet \[rad\].
pub fn foot_pitch(feet: u32) -> f64 {
    std::f64::consts::TAU / f64::from(feet)
}

/// The time a motor ramp of slope `rate` \[rad/s\] takes to turn the wheels
/// by one foot pitch, 2π/N of `feet` feet \[s\]: the period of the walk from
/// foot to foot, over which start phases are spread.
pub fn foot_pitch_time(feet: u32, rate: f64) -> f64 {
    foot_pitch(feet) / rate.abs()
}

/// What drives the robot, on either model.
#[derive(Debug, Clone)]
pub struct Inputs {
    /// α_d(t).
    pub alpha: AlphaProfile,
    /// The motor torque law.
    pub law: MotorLaw,
    /// d(t).
    pub carriage: CarriagePlan,
}

/// Desired motor angle α_d(t) with its first two derivatives.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum AlphaProfile {
    /// α_d = rate · (t − start) for t ≥ start, 0 before (thesis: α_d = 0.1 t).
    Ramp {
        /// Slope \[rad/s\].
        rate: f64,
        /// Start time \[s\] (default 0).
        #[serde(default)]
        start: f64,
    },
    /// α_d = value.
    Constant {
        /// \[rad\].
        value: f64,
    },
    /// Linear interpolation through (t, α) points, constant outside.
    Piecewise {
        /// (t \[s\], α \[rad\]) with increasing t.
        points: Vec<(f64, f64)>,
    },
}

impl AlphaProfile {
    /// (α_d, α̇_d, α̈_d) at time t. Piecewise-linear profiles have α̈_d = 0
    /// except at their corners, where it is an impulse the controllers omit.
    pub fn eval(&self, t: f64) -> (f64, f64, f64) {
        match self {
            AlphaProfile::Ramp { rate, start } => {
                if t < *start {
                    (0.0, 0.0, 0.0)
                } else {
                    (rate * (t - start), *rate, 0.0)
                }
            }
            AlphaProfile::Constant { value } => (*value, 0.0, 0.0),
            AlphaProfile::Piecewise { points } => piecewise(points, t),
        }
    }
}

fn piecewise(points: &[(f64, f64)], t: f64) -> (f64, f64, f64) {
    match points {
        [] => (0.0, 0.0, 0.0),
        [(t0, a0), ..] if t <= *t0 => (*a0, 0.0, 0.0),
        [.., (tn, an)] if t >= *tn => (*an, 0.0, 0.0),
        _ => {
            let i = points.iter().position(|p| p.0 > t).expect("t is inside") - 1;
            let ((ta, a), (tb, b)) = (points[i], points[i + 1]);
            let rate = (b - a) / (tb - ta);
            (a + rate * (t - ta), rate, 0.0)
        }
    }
}

/// The motor torque law acting on α.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum MotorLaw {
    /// Thesis 4.1 step 7, literally: τ = α̈_d + 2w(α̇_d − α̇) + w²(α_d − α).
    /// Called "inverse dynamics" there, it has no mass matrix: the gains are
    /// per unit inertia, so τ is in N·m only if J = 1 kg·m².
    Thesis {
        /// w \[rad/s\].
        w: f64,
    },
    /// Computed torque on the pendulum joint: τ = J(α̈_d + 2w(α̇_d − α̇) + w²(α_d − α)) + M2·g·lp·sin γ,
    /// with J the pendulum's inertia about the shaft and the last term the gravity
    /// torque it must hold (the coupling to the rolling base is not cancelled).
    ComputedTorque {
        /// w \[rad/s\].
        w: f64,
    },
    /// No torque: the pendulum turns freely on the shaft (a rimless wheel's
    /// runs, where its centre of mass is on the axis and no landing acts on it).
    Free,
}

/// What a torque law needs to know of the pendulum.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pendulum {
    /// J: inertia about the shaft axis \[kg·m²\].
    pub inertia: f64,
    /// M2·g·lp: the largest gravity torque \[N·m\].
    pub gravity_torque: f64,
}

/// The slope of the thesis' motor drive of ch. 4–5, α_d = 0.1·t \[rad/s\].
pub const THESIS_ALPHA_RATE: f64 = 0.1;

/// A motor drive: the desired angle α_d(t) and the law that follows it.
#[derive(Debug, Clone, PartialEq)]
pub struct MotorDrive {
    /// α_d(t).
    pub alpha: AlphaProfile,
    /// The torque law.
    pub law: MotorLaw,
}

/// The thesis' motor drive of ch. 4–5: α_d = 0.1·t and its motor law at w = 10 rad/s.
pub const THESIS_DRIVE: MotorDrive = MotorDrive {
    alpha: AlphaProfile::Ramp {
        rate: THESIS_ALPHA_RATE,
        start: 0.0,
    },
    law: MotorLaw::Thesis { w: 10.0 },
};

/// A torque law as a spring-damper: τ = K(α_target − α) + D(α̇_target − α̇).
/// This is exactly what Rapier's ForceBased joint motor applies, implicitly.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ServoGains {
    /// K \[N·m/rad\].
    pub stiffness: f64,
    /// D \[N·m·s/rad\].
    pub damping: f64,
    /// α_target = α_d + feed-forward / K.
    pub target: f64,
    /// α̇_target = α̇_d.
    pub target_rate: f64,
}

impl ServoGains {
    /// The carriage servo: critically damped at natural frequency `w` on the
    /// carriage's mass, K = m·w², D = 2·m·w, heading for (d, ḋ) of its plan.
    pub fn carriage(mass: f64, w: f64, (d, d_rate): (f64, f64)) -> Self {
        Self {
            stiffness: mass * w * w,
            damping: 2.0 * mass * w,
            target: d,
            target_rate: d_rate,
        }
    }

    /// The control of a PD position actuator (MuJoCo's: K·(u − q) − D·q̇) that
    /// applies these gains: u = target + (D/K)·target_rate.
    pub fn position_control(&self) -> f64 {
        if self.stiffness == 0.0 {
            return self.target;
        }
        self.target + self.damping / self.stiffness * self.target_rate
    }

    /// The torque these gains apply at (α, α̇).
    pub fn torque(&self, alpha: f64, alpha_rate: f64) -> f64 {
        self.stiffness * (self.target - alpha) + self.damping * (self.target_rate - alpha_rate)
    }
}

impl MotorLaw {
    /// The gain w \[rad/s\]; None for [`MotorLaw::Free`].
    pub fn w(&self) -> Option<f64> {
        match *self {
            MotorLaw::Thesis { w } | MotorLaw::ComputedTorque { w } => Some(w),
            MotorLaw::Free => None,
        }
    }

    /// The law at desired (α_d, α̇_d, α̈_d) and pendulum angle γ, written as
    /// servo gains; the feed-forward term is folded into the target.
    pub fn gains(&self, desired: (f64, f64, f64), gamma: f64, pendulum: &Pendulum) -> ServoGains {
        let (a, ad, add) = desired;
        let (j, w, feedforward) = match *self {
            MotorLaw::Thesis { w } => (1.0, w, add),
            MotorLaw::ComputedTorque { w } => {
                let j = pendulum.inertia;
                (j, w, j * add + pendulum.gravity_torque * gamma.sin())
            }
            MotorLaw::Free => {
                return ServoGains {
                    target: a,
                    target_rate: ad,
                    ..ServoGains::default()
                }
            }
        };
        let stiffness = j * w * w;
        ServoGains {
            stiffness,
            damping: 2.0 * j * w,
            target: a + feedforward / stiffness,
            target_rate: ad,
        }
    }
}

/// The carriage command: a sequence of (time, target d) set points, each
/// approached at the carriage's speed limit d_dot (thesis 5.2.1, "real" d(t)).
#[derive(Debug, Clone, PartialEq)]
pub struct CarriagePlan {
    /// (t \[s\], d \[m\]): from time t on, the carriage heads for d.
    pub targets: Vec<(f64, f64)>,
    /// Speed limit \[m/s\].
    pub d_dot: f64,
}

impl CarriagePlan {
    /// Hold d = value from t = 0, reached at d_dot from d = 0.
    pub fn hold(value: f64, d_dot: f64) -> Self {
        Self {
            targets: vec![(0.0, value)],
            d_dot,
        }
    }

    /// (d, ḋ) at time t: starting from d = 0, the carriage moves towards the
    /// current target at d_dot and stops on it. With d_dot = ∞ (the thesis'
    /// "perfect" steps) d jumps to each target at its time.
    pub fn eval(&self, t: f64) -> (f64, f64) {
        self.eval_from(t, |start| t < start)
    }

    /// The left limit (d, ḋ)(t⁻): targets that start exactly at t have not acted yet.
    pub fn eval_before(&self, t: f64) -> (f64, f64) {
        self.eval_from(t, |start| t <= start)
    }

    fn eval_from(&self, t: f64, not_yet: impl Fn(f64) -> bool) -> (f64, f64) {
        let mut d = 0.0;
        let mut rate = 0.0;
        for (i, &(start, target)) in self.targets.iter().enumerate() {
            if not_yet(start) {
                break;
            }
            let end = self.targets.get(i + 1).map_or(t, |n| n.0.min(t));
            let span = end - start;
            let gap = target - d;
            let needed = gap.abs() / self.d_dot;
            if needed > span {
                d += gap.signum() * self.d_dot * span;
                rate = gap.signum() * self.d_dot;
            } else {
                d = target;
                rate = 0.0;
            }
        }
        (d, rate)
    }

    /// From `t` on, head for `d` (a feedback set point). The history before `t`
    /// is compacted to the carriage's position at `t`, so that evaluating the
    /// plan stays O(1) over a run of many set points. This leaves d(t′) for
    /// t′ ≥ t unchanged once t ≥ |d(t)|/d_dot, the time the carriage needs to
    /// get there from 0 (before that the history is kept whole).
    pub fn retarget(&mut self, t: f64, d: f64) {
        let (now, _) = self.eval(t);
        if t >= now.abs() / self.d_dot {
            self.targets = vec![(0.0, now)];
        }
        self.targets.push((t, d));
    }

    /// The times at which d(t) has a corner or a jump: each target's start
    /// and the moment it is reached, in increasing order.
    pub fn breakpoints(&self) -> Vec<f64> {
        let mut out = Vec::new();
        for (i, &(start, target)) in self.targets.iter().enumerate() {
            out.push(start);
            let reached = start + (target - self.eval_before(start).0).abs() / self.d_dot;
            if self.targets.get(i + 1).is_none_or(|n| reached < n.0) && reached > start {
                out.push(reached);
            }
        }
        out
    }

    /// The time at which the last target is reached.
    pub fn settled_at(&self) -> f64 {
        let Some(&(start, target)) = self.targets.last() else {
            return 0.0;
        };
        start + (target - self.eval(start).0).abs() / self.d_dot
    }
}

/// A push: a torque about the vertical on the shaft, from `at` for
/// `duration`, that makes the feet slip and turns the robot off its path.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Push {
    /// Start \[s\].
    pub at: f64,
    /// How long it acts \[s\].
    pub duration: f64,
    /// Torque about +z (positive turns the robot left) \[N·m\].
    pub torque: f64,
}

impl Push {
    /// The torque at time `t`.
    pub fn torque_at(&self, t: f64) -> f64 {
        if (self.at..self.at + self.duration).contains(&t) {
            self.torque
        } else {
            0.0
        }
    }
}
