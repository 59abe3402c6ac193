//! Kinetostatics of thesis 3.1: eq. 3.1–3.5 solved exactly for
//! (r1, r2, β, R1, R2) given the carriage position d and pendulum angle γ.
//!
//! Geometry (checked against the thesis' own moment arms): with wheel 1's
//! contact at the origin and the shaft tilted by β, hub 1 sits at
//! r1·(sin β, cos β) in the (lateral, vertical) plane, the shaft runs along
//! (cos β, −sin β), and each wheel's radius r is the in-plane distance from its
//! hub to the ground.
//!
//! [`Linear`] is the thesis' linearisation r1,2 = c2 ± c1·d in its two
//! variants, and [`Equilibrium::shaft_height`] the quantity Fig. 3.5 plots.
//!
//! [`Stance::TwoFeet`] is the stance-aware variant for a wheel of N feet
//! resting on two feet at ±π/N: each foot's axis leans by π/N, so the spring
//! (of length q) sees R·cos β·cos(π/N), and the hub stands at
//! r = (q − rf)·cos(π/N) + rf. [`Stance::OneFoot`] (a foot straight below the
//! hub, q = r) is the thesis' case.

use super::Variant;
use crate::robot::Description;
use crate::state::State;
use serde::Serialize;

/// Which feet carry a wheel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Stance {
    /// One foot straight below the hub: the thesis' eq. 3.2–3.3.
    OneFoot,
    /// Two feet at ±π/N around straight down.
    TwoFeet {
        /// N, feet per wheel.
        feet: u32,
        /// Ball-foot radius rf \[m\].
        foot_radius: f64,
    },
}

impl Stance {
    /// cos(π/N), or 1 for one foot.
    fn lean(self) -> f64 {
        match self {
            Stance::OneFoot => 1.0,
            Stance::TwoFeet { feet, .. } => (crate::control::foot_pitch(feet) / 2.0).cos(),
        }
    }
    fn foot_radius(self) -> f64 {
        match self {
            Stance::OneFoot => 0.0,
            Stance::TwoFeet { foot_radius, .. } => foot_radius,
        }
    }
    /// Spring length q of a wheel whose hub stands at radius r: r = (q − rf)·cos(π/N) + rf.
    fn spring_length(self, r: f64) -> f64 {
        let rf = self.foot_radius();
        (r - rf) / self.lean() + rf
    }
    /// Radius r of a wheel whose spring has length q.
    fn radius(self, q: f64) -> f64 {
        let rf = self.foot_radius();
        (q - rf) * self.lean() + rf
    }
}

/// The kinetostatic model's constants, from the robot description.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Kinetostatic {
    /// M1 \[kg\].
    pub m1: f64,
    /// M2 \[kg\].
    pub m2: f64,
    /// ls \[m\].
    pub ls: f64,
    /// lp \[m\].
    pub lp: f64,
    /// k \[N/m\].
    pub k: f64,
    /// r0 \[m\].
    pub r0: f64,
    /// g \[m/s²\].
    pub g: f64,
    /// Radii fitted to the multibody, for [`Variant::Calibrated`] (None: not calibrated).
    pub calibrated: Option<Linear>,
}

/// A solution of eq. 3.1–3.5.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Equilibrium {
    /// Wheel 1's radius \[m\].
    pub r1: f64,
    /// Wheel 2's radius \[m\].
    pub r2: f64,
    /// Shaft tilt \[rad\].
    pub beta: f64,
    /// Ground reaction on wheel 1 \[N\].
    pub load1: f64,
    /// Ground reaction on wheel 2 \[N\].
    pub load2: f64,
    /// Spring length of wheel 1 (= r1 for one foot) \[m\].
    pub q1: f64,
    /// Spring length of wheel 2 \[m\].
    pub q2: f64,
}

impl Equilibrium {
    /// The wheel fields of a [`State`] (tilt, shaft height, radii, spring
    /// lengths, loads); the rest stay zero.
    pub fn wheel_state(&self, ls: f64) -> State {
        State {
            beta: self.beta,
            height: self.shaft_height(ls),
            r1: self.r1,
            r2: self.r2,
            q1: self.q1,
            q2: self.q2,
            load1: self.load1,
            load2: self.load2,
            ..State::default()
        }
    }

    /// Height of the shaft centre above the ground, the curve of Fig. 3.5:
    /// hub 1 stands at r1·(sin β, cos β) from its contact and the centre is
    /// ls/2 further along the shaft, so h = r1·cos β − (ls/2)·sin β, which by
    /// eq. 3.1 is (r1 + r2)/2 · cos β. (The thesis' conclusion 2 reads this as
    /// "r = (r1 + r2)/2", dropping cos β.)
    pub fn shaft_height(&self, ls: f64) -> f64 {
        self.r1 * self.beta.cos() - ls / 2.0 * self.beta.sin()
    }
}

/// The four answers `monodrive kinetostatic` gives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum Model {
    /// Eq. 3.1–3.5 solved exactly, one foot under each hub.
    Exact,
    /// Eq. 3.1–3.5 for wheels resting on two feet at ±π/N.
    TwoFeet,
    /// r = c2 ± c1·d with the thesis' c1.
    AsPrinted,
    /// r = c2 ± c1·d with c1 derived from Hooke and the moment balance.
    Derived,
}

impl Model {
    /// Every model, in the order [`solutions`] gives them.
    pub const ALL: [Model; 4] = [
        Model::Exact,
        Model::TwoFeet,
        Model::AsPrinted,
        Model::Derived,
    ];

    /// The name used in scenario files and reports.
    pub fn as_str(self) -> &'static str {
        match self {
            Model::Exact => "exact",
            Model::TwoFeet => "two_feet",
            Model::AsPrinted => "as_printed",
            Model::Derived => "derived",
        }
    }
}

/// One model's answer at (d, γ).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Solution {
    /// Which model.
    pub model: Model,
    /// Its radii, tilt and loads.
    #[serde(flatten)]
    pub equilibrium: Equilibrium,
    /// Shaft-centre height (Fig. 3.5) \[m\].
    pub height: f64,
}

/// Every [`Model`]'s answer for a robot at carriage position d and pendulum
/// angle γ; d must lie within the carriage travel and γ be finite. The
/// two-feet stance is the description's (N feet, ball radius).
pub fn solutions(
    description: &Description,
    g: f64,
    d: f64,
    gamma: f64,
) -> Result<Vec<Solution>, crate::Error> {
    description.check_carriage_position(d)?;
    if !gamma.is_finite() {
        return Err(crate::Error::Param {
            name: "gamma",
            value: gamma,
            expected: "a finite angle [rad]".into(),
        });
    }
    let kin = Kinetostatic::from_description(description, g);
    let stance = Stance::TwoFeet {
        feet: description.feet,
        foot_radius: description.foot_radius,
    };
    let solution = |model, equilibrium: Equilibrium| Solution {
        model,
        height: equilibrium.shaft_height(kin.ls),
        equilibrium,
    };
    Ok(vec![
        solution(Model::Exact, kin.solve(d, gamma, Stance::OneFoot)?),
        solution(Model::TwoFeet, kin.solve(d, gamma, stance)?),
        solution(
            Model::AsPrinted,
            kin.linear_equilibrium(&kin.linear(Variant::AsPrinted)?, d),
        ),
        solution(
            Model::Derived,
            kin.linear_equilibrium(&kin.linear(Variant::Derived)?, d),
        ),
    ])
}

pub use crate::error::NoEquilibrium;
pub use crate::robot::Linear;

impl Kinetostatic {
    /// The model of the robot a URDF describes.
    pub fn from_description(d: &Description, g: f64) -> Self {
        Self {
            m1: d.m1,
            m2: d.m2,
            ls: d.ls,
            lp: d.lp,
            k: d.k,
            r0: d.r0,
            g,
            calibrated: d.calibrated,
        }
    }

    /// c2 = r0 − (M1 + M2)g/(2k): both radii at d = 0 (thesis 3.2, Hooke's law).
    pub fn c2(&self) -> f64 {
        self.r0 - (self.m1 + self.m2) * self.g / (2.0 * self.k)
    }

    /// The linearisation r1,2 = c2 ± c1·d of thesis 3.2 (conclusion 1).
    ///
    /// - `AsPrinted`: c1 = r0 − (M1·g/2 + M2·g)·cos β / k, literally, with β the
    ///   exact tilt at d = ls/2, γ = 0 (the case the thesis derives it from).
    ///   It is the small wheel's radius when one wheel carries M1/2 + M2 — a
    ///   length, where r = c1·d + c2 needs a number.
    /// - `Derived`: eq. 3.1–3.5 to first order in d about d = 0, γ = 0.
    ///   Hooke: r1 − r2 = (R2 − R1)/k; moment balance about wheel 1's contact
    ///   with the tilt kept to first order (β = (r1 − r2)/ls, r1 ≈ r2 ≈ c2):
    ///   R2·ls = W·ls/2 + W2·d + β·(W·c2 − W2·lp), W = (M1 + M2)·g, W2 = M2·g,
    ///   so r1,2 = c2 ± c1·d with the dimensionless
    ///   c1 = (W2/(k·ls)) / (1 − 2·(W·c2 − W2·lp)/(k·ls²))
    ///   (the denominator is the tilt's feedback, 3 % for Table 3.1; without it
    ///   c1 = W2/(k·ls) is the slope at β = 0).
    pub fn linear(&self, variant: Variant) -> Result<Linear, NoEquilibrium> {
        let c1 = match variant {
            Variant::AsPrinted => {
                let beta = self.solve(self.ls / 2.0, 0.0, Stance::OneFoot)?.beta;
                self.r0 - (self.m1 * self.g / 2.0 + self.m2 * self.g) * beta.cos() / self.k
            }
            Variant::Calibrated => return self.calibrated.ok_or(NoEquilibrium::NotCalibrated),
            Variant::Derived => {
                let (w, w2) = ((self.m1 + self.m2) * self.g, self.m2 * self.g);
                let tilt = 2.0 * (w * self.c2() - w2 * self.lp) / (self.k * self.ls * self.ls);
                w2 / (self.k * self.ls) / (1.0 - tilt)
            }
        };
        Ok(Linear { c1, c2: self.c2() })
    }

    /// The equilibrium the radii of `linear` stand for at carriage position d:
    /// β from eq. 3.1 and the loads R_i = k·(r0 − r_i)/cos β of eq. 3.2–3.3
    /// (one foot: q_i = r_i).
    pub fn linear_equilibrium(&self, linear: &Linear, d: f64) -> Equilibrium {
        let (r1, r2) = linear.radii(d);
        let beta = ((r1 - r2) / self.ls).atan();
        let load = |r: f64| self.k * (self.r0 - r) / beta.cos();
        Equilibrium {
            r1,
            r2,
            beta,
            load1: load(r1),
            load2: load(r2),
            q1: r1,
            q2: r2,
        }
    }

    /// Residuals of eq. 3.1–3.5 at u = (r1, r2, β, R1, R2).
    pub fn residuals(&self, d: f64, gamma: f64, stance: Stance, u: [f64; 5]) -> [f64; 5] {
        let [r1, r2, b, l1, l2] = u;
        let c = stance.lean();
        let q = |r: f64| stance.spring_length(r);
        let (sb, cb) = b.sin_cos();
        let (w1, w2) = (self.m1 * self.g, self.m2 * self.g);
        [
            b.tan() - (r1 - r2) / self.ls,
            self.r0 - q(r1) - c * l1 * cb / self.k,
            self.r0 - q(r2) - c * l2 * cb / self.k,
            l1 + l2 - w1 - w2,
            -w1 * (r1 * sb + self.ls / 2.0 * cb)
                - w2 * (r1 * sb + (self.ls / 2.0 + d) * cb - self.lp * gamma.cos() * sb)
                + l2 * (r1 * sb + self.ls * cb - r2 * sb),
        ]
    }

    /// ∂residuals/∂u, analytically.
    fn jacobian(&self, d: f64, gamma: f64, stance: Stance, u: [f64; 5]) -> [[f64; 5]; 5] {
        let [r1, r2, b, l1, l2] = u;
        let c = stance.lean();
        let (sb, cb) = b.sin_cos();
        let (w1, w2) = (self.m1 * self.g, self.m2 * self.g);
        let k = self.k;
        let ls = self.ls;
        let lpc = self.lp * gamma.cos();
        [
            [-1.0 / ls, 1.0 / ls, 1.0 / (cb * cb), 0.0, 0.0],
            [-1.0 / c, 0.0, c * l1 * sb / k, -c * cb / k, 0.0],
            [0.0, -1.0 / c, c * l2 * sb / k, 0.0, -c * cb / k],
            [0.0, 0.0, 0.0, 1.0, 1.0],
            [
                (-w1 - w2 + l2) * sb,
                -l2 * sb,
                -w1 * (r1 * cb - ls / 2.0 * sb) - w2 * (r1 * cb - (ls / 2.0 + d) * sb - lpc * cb)
                    + l2 * (r1 * cb - ls * sb - r2 * cb),
                0.0,
                r1 * sb + ls * cb - r2 * sb,
            ],
        ]
    }

    /// Solves eq. 3.1–3.5 by Newton's method from the linearised guess.
    pub fn solve(&self, d: f64, gamma: f64, stance: Stance) -> Result<Equilibrium, NoEquilibrium> {
        let c = stance.lean();
        let w = (self.m1 + self.m2) * self.g;
        let l2 = w / 2.0 + self.m2 * self.g * d / self.ls;
        let l1 = w - l2;
        let r_of = |load: f64| stance.radius(self.r0 - c * load / self.k);
        let (r1, r2) = (r_of(l1), r_of(l2));
        let mut u = [r1, r2, ((r1 - r2) / self.ls).atan(), l1, l2];
        let mut residual = f64::INFINITY;
        for _ in 0..50 {
            let f = self.residuals(d, gamma, stance, u);
            residual = f.iter().map(|x| x * x).sum::<f64>().sqrt();
            if !residual.is_finite() {
                break;
            }
            if residual < 1e-14 {
                break;
            }
            let j = self.jacobian(d, gamma, stance, u);
            let Some(step) = solve5(j, f) else { break };
            for i in 0..5 {
                u[i] -= step[i];
            }
        }
        let [r1, r2, beta, load1, load2] = u;
        for (wheel, radius) in [(1, r1), (2, r2)] {
            if radius.is_nan() || radius <= 0.0 {
                return Err(NoEquilibrium::WheelCollapses {
                    d,
                    gamma,
                    wheel,
                    radius,
                });
            }
        }
        if residual.is_nan() || residual >= 1e-10 {
            return Err(NoEquilibrium::NoConvergence { d, gamma, residual });
        }
        Ok(Equilibrium {
            r1,
            r2,
            beta,
            load1,
            load2,
            q1: stance.spring_length(r1),
            q2: stance.spring_length(r2),
        })
    }
}

/// Gaussian elimination with partial pivoting for the 5×5 Newton step.
fn solve5(mut a: [[f64; 5]; 5], mut b: [f64; 5]) -> Option<[f64; 5]> {
    for col in 0..5 {
        let pivot = (col..5).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[pivot][col].abs() < 1e-300 {
            return None;
        }
        a.swap(col, pivot);
        b.swap(col, pivot);
        for row in col + 1..5 {
            let f = a[row][col] / a[col][col];
            for k in col..5 {
                a[row][k] -= f * a[col][k];
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0; 5];
    for row in (0..5).rev() {
        let s: f64 = (row + 1..5).map(|k| a[row][k] * x[k]).sum();
        x[row] = (b[row] - s) / a[row][row];
    }
    Some(x)
}
