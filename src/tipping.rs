//! Quasi-static tipping on two feet: where a slowly swung pendulum rolls the
//! robot onto its next pair of feet, as the statics of the stance it stands
//! on say, and where a sampled run did.

use crate::robot::Description;
use crate::state::State;

/// Quasi-static tipping on two feet: the pendulum angle γ at which the
/// robot's centre of mass reaches the line through the two wheels' front
/// contacts, so that it rolls onto its next pair. The front feet stand at
/// π/N − φ ahead of the downward vertical, their contacts under the ball
/// centres at spring lengths `q` = (q1, q2) from the hubs, the wheels ls
/// apart; the centre of mass is M2·lp·sin γ/(M1 + M2) ahead of the shaft and
/// M2·d/(M1 + M2) towards wheel 2. None when no γ reaches the line.
pub fn tipping_gamma(
    d: &Description,
    carriage: f64,
    (q1, q2): (f64, f64),
    phi: f64,
) -> Option<f64> {
    let ahead = (std::f64::consts::PI / f64::from(d.feet) - phi).sin();
    let (x1, x2) = (q1 * ahead, q2 * ahead);
    let total = d.m1 + d.m2;
    let across = (d.m2 * carriage / total + d.ls / 2.0) / d.ls;
    let line = x1 + (x2 - x1) * across;
    let sin = total * line / (d.m2 * d.lp);
    (sin.abs() <= 1.0).then(|| sin.asin())
}

/// The sample at which a slowly driven robot tips onto its next pair: the
/// largest γ before the wheels first roll a quarter of a foot pitch from
/// where they stood at `from`. None if they never do.
pub fn first_tip(samples: &[State], feet: u32, from: f64) -> Option<State> {
    let pitch = 2.0 * std::f64::consts::PI / f64::from(feet);
    let start = samples.iter().find(|s| s.t >= from)?;
    let mut top: Option<&State> = None;
    for s in samples.iter().filter(|s| s.t >= from) {
        if (s.phi - start.phi).abs() > pitch / 4.0 {
            return top.map(|t| State {
                phi: t.phi - start.phi,
                ..*t
            });
        }
        if top.is_none_or(|t| s.gamma > t.gamma) {
            top = Some(s);
        }
    }
    None
}
