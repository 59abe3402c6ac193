//! Steering kinematics of thesis 3.2: how fast the heading θ and the shaft
//! centre move per radian of wheel rotation φ, at carriage position d.
//!
//! - `AsPrinted`: θ̇ = c1·d·φ̇ and ẋ = r·φ̇ with r = c2 (eq. C2 of 4.1), and the
//!   turning radius R = (ls/2)·c2/(c1·d). The two are inconsistent: with
//!   r1 − r2 = 2·c1·d the thesis' own θ = φ·(r1 − r2)/ls is 2·c1·d·φ/ls, so a
//!   model run on θ̇ = c1·d·φ̇ circles at c2/(c1·d), not at R.
//! - `Derived`: a rigid shaft on wheels r1 ≠ r2 is a cone rolling about its
//!   apex on the ground. Both contact points are at rest, so the body's angular
//!   velocity φ̇·â + θ̇·ẑ (â: the shaft axis, tilted by β, tan β = (r1 − r2)/ls)
//!   lies along the ground line through them: it is horizontal, which gives
//!   θ̇ = φ̇·sin β, and its size is φ̇·cos β. The shaft centre, at height
//!   (r1 + r2)/2·cos β above that line, moves at v = φ̇·cos²β·(r1 + r2)/2,
//!   and circles at R = v/θ̇ = (ls/2)·(r1 + r2)/(r1 − r2)·cos β.
//!   The small-angle forms (θ̇ = φ̇·(r1 − r2)/ls, v = φ̇·(r1 + r2)/2, the
//!   thesis' R) are [`Steering::small_angle`]; they differ from the cone by
//!   1 − cos β in R and ≈ β²/2 in θ̇ (0.85 % at d = 0.3 for Table 3.1).
//!
//! Both take r1, r2 from the variant's own linearisation ([`Linear`]).

use super::kinetostatic::{Kinetostatic, Linear, NoEquilibrium};
use super::Variant;
use serde::Serialize;

/// The steering kinematics of one variant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Steering {
    /// Which formulas.
    pub variant: Variant,
    /// The variant's radii r1,2 = c2 ± c1·d.
    pub linear: Linear,
    /// ls \[m\].
    pub ls: f64,
}

/// A rate per φ̇ and its derivative with respect to d.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gain {
    /// The value at d.
    pub value: f64,
    /// ∂value/∂d.
    pub slope: f64,
}

impl Steering {
    /// The steering of `variant` for a kinetostatic model.
    pub fn new(kinetostatic: &Kinetostatic, variant: Variant) -> Result<Self, NoEquilibrium> {
        Ok(Self {
            variant,
            linear: kinetostatic.linear(variant)?,
            ls: kinetostatic.ls,
        })
    }

    /// tan β = (r1 − r2)/ls = 2·c1·d/ls (eq. 3.1 with the linear radii).
    fn tan_beta(&self, d: f64) -> f64 {
        2.0 * self.linear.c1 * d / self.ls
    }

    /// κ = θ̇/φ̇ at d.
    pub fn heading_rate(&self, d: f64) -> Gain {
        match self.variant {
            Variant::AsPrinted => Gain {
                value: self.linear.c1 * d,
                slope: self.linear.c1,
            },
            Variant::Derived | Variant::Calibrated => {
                // sin β = u/√(1 + u²), u = tan β.
                let u = self.tan_beta(d);
                let s = 1.0 + u * u;
                Gain {
                    value: u / s.sqrt(),
                    slope: 2.0 * self.linear.c1 / self.ls / (s * s.sqrt()),
                }
            }
        }
    }

    /// ρ = v/φ̇: the shaft centre's forward speed per unit wheel rate at d.
    pub fn speed(&self, d: f64) -> Gain {
        let c2 = self.linear.c2;
        match self.variant {
            Variant::AsPrinted => Gain {
                value: c2,
                slope: 0.0,
            },
            Variant::Derived | Variant::Calibrated => {
                // (r1 + r2)/2 · cos²β = c2/(1 + u²).
                let u = self.tan_beta(d);
                let s = 1.0 + u * u;
                Gain {
                    value: c2 / s,
                    slope: -c2 * 2.0 * u * (2.0 * self.linear.c1 / self.ls) / (s * s),
                }
            }
        }
    }

    /// The turning radius the variant states at d (signed: positive turning
    /// left, towards +θ; infinite at d = 0). As printed this is the thesis'
    /// R = (ls/2)·c2/(c1·d), which is not ρ/κ; derived it is ρ/κ.
    pub fn turning_radius(&self, d: f64) -> f64 {
        match self.variant {
            Variant::AsPrinted => self.ls / 2.0 * self.linear.c2 / (self.linear.c1 * d),
            Variant::Derived | Variant::Calibrated => {
                self.speed(d).value / self.heading_rate(d).value
            }
        }
    }

    /// The carriage position at which the variant's path curvature
    /// θ̇/v = heading_rate/speed is `curvature` (the inverse of
    /// 1/[`Self::turning_radius`] for the cone). As printed κ = c1·d/c2; on
    /// the cone κ·c2 = u·√(1 + u²) with u = tan β = 2·c1·d/ls, so
    /// u² = (√(1 + 4·(κ·c2)²) − 1)/2.
    pub fn carriage_for_curvature(&self, curvature: f64) -> f64 {
        let k = curvature * self.linear.c2;
        match self.variant {
            Variant::AsPrinted => k / self.linear.c1,
            Variant::Derived | Variant::Calibrated => {
                let u = (((1.0 + 4.0 * k * k).sqrt() - 1.0) / 2.0).sqrt();
                k.signum() * u * self.ls / (2.0 * self.linear.c1)
            }
        }
    }

    /// The small-angle forms of the cone, (θ̇/φ̇, v/φ̇, R), at d, from the
    /// variant's radii: (r1 − r2)/ls, (r1 + r2)/2 and their ratio.
    pub fn small_angle(&self, d: f64) -> (f64, f64, f64) {
        let (r1, r2) = self.linear.radii(d);
        let kappa = (r1 - r2) / self.ls;
        let rho = (r1 + r2) / 2.0;
        (kappa, rho, rho / kappa)
    }
}
