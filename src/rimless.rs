//! The rigid rimless wheel on a slope (McGeer 1990, "Passive dynamic
//! walking"; Coleman, Chatterjee & Ruina 1997): N massless spokes of length
//! l, mass m at the hub, inertia I about it. Between landings it vaults over
//! its stance spoke as an inverted pendulum; at each landing on the next
//! spoke, with no slip and no bounce, its angular momentum about the new
//! contact is conserved. The robot at d = 0 with its pendulum's centre of mass
//! on the axis and stiff springs is such a wheel: the exact answer its
//! landings are held to.
//!
//! θ is the stance spoke's angle from the slope's normal, positive downhill;
//! a step runs from θ = −π/N (just landed) to θ = +π/N (the next spoke lands).

use crate::reduced::ode::{integrate, Flow, Stepping};
use crate::robot::Description;
use crate::state::State;

/// The integration step of the wheel's runs \[s\]: each landing is found
/// within one on the dense output.
const VAULT_DT: f64 = 1e-4;

/// A rigid rimless wheel on a slope.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RimlessWheel {
    /// N: spokes.
    pub spokes: u32,
    /// l: spoke length, hub to contact \[m\].
    pub length: f64,
    /// m: the mass, all at the hub \[kg\].
    pub mass: f64,
    /// I: inertia about the hub \[kg·m²\].
    pub inertia: f64,
    /// g \[m/s²\].
    pub g: f64,
    /// s: the slope, downhill along +x \[rad\].
    pub slope: f64,
}

/// One step of a run: the rates just before and after its landing \[rad/s\]
/// and the time from the previous landing \[s\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// ω⁻, just before the landing.
    pub before: f64,
    /// ω⁺, just after it.
    pub after: f64,
    /// The step's duration.
    pub duration: f64,
}

impl RimlessWheel {
    /// The robot as a rimless wheel: its whole mass at the hub, the rolling
    /// side's inertia with every foot out at the spoke length (the pendulum
    /// turns freely on the shaft, so no landing acts on its inertia), each
    /// spoke its spring under one foot's share of the weight, r0 − m·g·cos s/(2k).
    pub fn of_robot(d: &Description, g: f64, slope: f64) -> Self {
        let mass = d.m1 + d.m2;
        let length = d.r0 - mass * g * slope.cos() / (2.0 * d.k);
        Self {
            spokes: d.feet,
            length,
            mass,
            inertia: d.rolling_inertia + d.foot_mass * length * length,
            g,
            slope,
        }
    }

    /// Half the angle between spokes, π/N.
    fn half_pitch(&self) -> f64 {
        std::f64::consts::PI / f64::from(self.spokes)
    }

    /// J = I + m·l², the inertia about the contact.
    fn about_contact(&self) -> f64 {
        self.inertia + self.mass * self.length * self.length
    }

    /// η = ω⁺/ω⁻ = (I + m·l²·cos(2π/N)) / (I + m·l²).
    pub fn eta(&self) -> f64 {
        let ml2 = self.mass * self.length * self.length;
        (self.inertia + ml2 * (2.0 * self.half_pitch()).cos()) / self.about_contact()
    }

    /// The steady gait's ω⁻: ω⁻² = 4·m·g·l·sin(π/N)·sin s / (J·(1 − η²)).
    pub fn steady_before(&self) -> f64 {
        let (m, g, l) = (self.mass, self.g, self.length);
        let eta = self.eta();
        (4.0 * m * g * l * self.half_pitch().sin() * self.slope.sin()
            / (self.about_contact() * (1.0 - eta * eta)))
            .sqrt()
    }

    /// Whether the steady gait leaves the ground before its next landing:
    /// the stance spoke's push on the hub, m·(g·cos(θ + s) − θ̇²·l), is least
    /// at the end of the vault, θ = π/N, and turns to a pull, which a foot on
    /// the ground cannot give, when ω⁻²·l > g·cos(π/N + s). The closed forms
    /// assume it pushes throughout.
    pub fn steady_lifts_off(&self) -> bool {
        let before = self.steady_before();
        before * before * self.length > self.g * (self.half_pitch() + self.slope).cos()
    }

    /// θ̇² at θ of a vault that left θ = −π/N at rate `after`, from energy:
    /// J·θ̇²/2 = J·ω⁺²/2 + m·g·l·(cos(s − π/N) − cos(θ + s)).
    fn rate_squared(&self, after: f64, theta: f64) -> f64 {
        let k = 2.0 * self.mass * self.g * self.length / self.about_contact();
        let s = self.slope;
        after * after + k * ((s - self.half_pitch()).cos() - (theta + s).cos())
    }

    /// The steady gait's step time, ∫ dθ/θ̇ over [−π/N, π/N] (Gauss–Legendre,
    /// 64 points per eighth of the step); None when ω⁺ does not carry the
    /// wheel over the top of its vault.
    pub fn steady_step_time(&self) -> Option<f64> {
        let after = self.eta() * self.steady_before();
        let top = -self.slope;
        if self.rate_squared(after, top) <= 0.0 {
            return None;
        }
        let a = self.half_pitch();
        let pieces = 8;
        let width = 2.0 * a / f64::from(pieces);
        let time = (0..pieces)
            .map(|k| {
                let lo = -a + f64::from(k) * width;
                gauss_legendre(|t| 1.0 / self.rate_squared(after, t).sqrt(), lo, lo + width)
            })
            .sum();
        Some(time)
    }

    /// The steady gait's mean speed along the slope, 2·l·sin(π/N) per step time.
    pub fn steady_speed(&self) -> Option<f64> {
        Some(2.0 * self.length * self.half_pitch().sin() / self.steady_step_time()?)
    }

    /// The rigid wheel integrated directly (fixed steps of `dt` over each
    /// vault, the landing found on the dense output), from ω⁺ = `start` just after a landing,
    /// for `steps` steps; each landing conserves the angular momentum about
    /// the new contact, computed from the hub's velocity as vectors. Stops
    /// early if a vault falls back.
    pub fn integrate(&self, start: f64, steps: usize, dt: f64) -> Vec<Step> {
        self.run(start, steps, f64::INFINITY, dt, |_, _| {})
    }

    /// [`Self::integrate`]'s wheel angle φ(t) every `dt` of each vault, with
    /// φ = 0 at the first landing and 2π/N more at each, as a sampled run
    /// would give it.
    pub fn trajectory(&self, start: f64, steps: usize, dt: f64) -> Vec<(f64, f64)> {
        let mut samples = vec![(0.0, 0.0)];
        self.run(start, steps, f64::INFINITY, dt, |t, phi| {
            samples.push((t, phi))
        });
        samples
    }

    /// The wheel's run as a sampled trajectory every `every` over
    /// `duration`, from just after a landing at rate `start`, at the origin
    /// heading +x (downhill): φ, the hub's distance x along the slope and its
    /// height above it; both radii the spoke length. A run that falls back
    /// ends there.
    pub fn states(&self, start: f64, duration: f64, every: f64) -> Vec<State> {
        let mut fine = vec![(0.0, 0.0)];
        self.run(
            start,
            usize::MAX,
            duration,
            VAULT_DT.min(every),
            |t, phi| fine.push((t, phi)),
        );
        let count = (duration / every).floor() as usize;
        let mut states = Vec::with_capacity(count + 1);
        let mut i = 0;
        for k in 0..=count {
            let t = k as f64 * every;
            while i + 2 < fine.len() && fine[i + 1].0 < t {
                i += 1;
            }
            let (Some(a), Some(b)) = (fine.get(i), fine.get(i + 1)) else {
                break;
            };
            if t > b.0 {
                break;
            }
            let phi = a.1 + (b.1 - a.1) * (t - a.0) / (b.0 - a.0);
            states.push(self.state_at(t, phi));
        }
        states
    }

    /// The state at wheel angle φ (φ = 0 at the first landing).
    fn state_at(&self, t: f64, phi: f64) -> State {
        let (a, l) = (self.half_pitch(), self.length);
        let step = (phi / (2.0 * a)).floor();
        let theta = phi - 2.0 * a * step - a;
        State {
            t,
            x: 2.0 * l * a.sin() * step + l * (theta.sin() + a.sin()),
            phi,
            height: l * theta.cos(),
            r1: l,
            r2: l,
            q1: l,
            q2: l,
            ..State::default()
        }
    }

    /// [`Self::integrate`] for at most `steps` steps and until `until` has
    /// passed, passing `record` each integration step's (t, φ) since the first landing.
    fn run(
        &self,
        start: f64,
        steps: usize,
        until: f64,
        dt: f64,
        mut record: impl FnMut(f64, f64),
    ) -> Vec<Step> {
        let a = self.half_pitch();
        let mut out: Vec<Step> = Vec::new();
        let mut after = start;
        let (mut t0, mut phi0) = (0.0, 0.0);
        for _ in 0..steps {
            if t0 >= until {
                break;
            }
            let vault = self.vault(after, dt, |t, theta| record(t0 + t, phi0 + theta + a));
            let Some((before, duration)) = vault else {
                break;
            };
            let next = self.land(before);
            out.push(Step {
                before,
                after: next,
                duration,
            });
            after = next;
            t0 += duration;
            phi0 += 2.0 * a;
        }
        out
    }

    /// One vault from θ = −π/N at rate `after`: the rate on reaching +π/N
    /// and the time it took; None if it falls back. Integrated in fixed steps
    /// of `dt` by [`crate::reduced::ode`] (Dormand–Prince), the landing found
    /// on its dense output; `record` gets (t, θ) at the end of each step.
    fn vault(&self, after: f64, dt: f64, mut record: impl FnMut(f64, f64)) -> Option<(f64, f64)> {
        let a = self.half_pitch();
        let k = self.mass * self.g * self.length / self.about_contact();
        let s = self.slope;
        let rhs = |_: f64, y: &[f64; 2]| [y[1], k * (y[0] + s).sin()];
        let mut fell = false;
        let end = integrate(
            rhs,
            0.0,
            [-a, after],
            f64::INFINITY,
            Stepping::Fixed { h: dt },
            |step| {
                if let Some(t) = step.root(|_, y| y[0] - a) {
                    return Flow::StopAt(t);
                }
                let [theta, rate] = step.eval(step.t_end());
                if rate <= 0.0 {
                    fell = true;
                    return Flow::StopAt(step.t_end());
                }
                record(step.t_end(), theta);
                Flow::Continue
            },
        )
        .ok()?;
        (!fell && end.stopped).then_some((end.y[1], end.t))
    }

    /// ω⁺ from ω⁻ at a landing: H = I·ω + m·(r × v)_y about the new contact
    /// is conserved, with the hub at r from the contact and velocity v.
    fn land(&self, before: f64) -> f64 {
        let (a, l) = (self.half_pitch(), self.length);
        // In the slope's frame (x downhill, z up): the hub over the old
        // contact at θ = +π/N, and over the new one at θ = −π/N.
        let hub_old = [l * a.sin(), l * a.cos()];
        let hub_new = [-l * a.sin(), l * a.cos()];
        // Rolling downhill at ω about the contact: v = ω·(r_z, −r_x).
        let velocity = |r: [f64; 2], w: f64| [w * r[1], -w * r[0]];
        // Angular momentum about a point, positive in the sense of ω (about
        // +y): (r × m·v)_y = m·(r_z·v_x − r_x·v_z).
        let h = |r: [f64; 2], v: [f64; 2]| self.mass * (r[1] * v[0] - r[0] * v[1]);
        let before_about_new = self.inertia * before + h(hub_new, velocity(hub_old, before));
        // After: rotating about the new contact, H = J·ω⁺.
        before_about_new / (self.inertia + h(hub_new, velocity(hub_new, 1.0)))
    }
}

/// The time left out after a landing before its ω⁺ is read \[s\]: a
/// compliant landing (the robot's stiff springs, critically damped, on
/// Rapier's soft contacts) settles in about 20 ms; the η read settles to
/// 0.1 % of the rigid wheel's from 20 ms on (measured, k = 10⁶ N/m).
pub const LANDING_GAP: f64 = 0.03;

/// The span of samples each side of a landing is fitted over \[s\].
pub const LANDING_WINDOW: f64 = 0.012;

/// The landings of a sampled run (t, φ), φ = 0 at a landing: each where φ
/// crosses the next multiple of 2π/N, its ω⁻ and ω⁺ from cubic fits of
/// φ(t) over `window` before and after it, leaving out `gap` on each side
/// (a compliant landing takes a few milliseconds), extrapolated to the
/// crossing. Landings without full windows on both sides are left out.
pub fn landings(samples: &[(f64, f64)], spokes: u32, gap: f64, window: f64) -> Vec<Step> {
    let pitch = 2.0 * std::f64::consts::PI / f64::from(spokes);
    let mut crossings = Vec::new();
    for w in samples.windows(2) {
        let (k0, k1) = ((w[0].1 / pitch).floor(), (w[1].1 / pitch).floor());
        if k1 > k0 {
            let at = k1 * pitch;
            let f = (at - w[0].1) / (w[1].1 - w[0].1);
            crossings.push(w[0].0 + f * (w[1].0 - w[0].0));
        }
    }
    let end = samples.last().map_or(0.0, |s| s.0);
    crossings
        .windows(2)
        .filter(|c| c[1] + gap + window <= end && c[1] - gap - window >= c[0])
        .filter_map(|c| {
            let rate = |from: f64, to: f64| slope_at(samples, c[1], from, to);
            Some(Step {
                before: rate(c[1] - gap - window, c[1] - gap)?,
                after: rate(c[1] + gap, c[1] + gap + window)?,
                duration: c[1] - c[0],
            })
        })
        .collect()
}

/// dφ/dt at `at` of the least-squares cubic through the samples in [from, to].
fn slope_at(samples: &[(f64, f64)], at: f64, from: f64, to: f64) -> Option<f64> {
    let mut normal = nalgebra::Matrix4::<f64>::zeros();
    let mut rhs = nalgebra::Vector4::<f64>::zeros();
    for &(t, phi) in samples.iter().filter(|s| (from..=to).contains(&s.0)) {
        let tau = t - at;
        let basis = nalgebra::Vector4::new(1.0, tau, tau * tau, tau * tau * tau);
        normal += basis * basis.transpose();
        rhs += basis * phi;
    }
    normal.lu().solve(&rhs).map(|c| c[1])
}

/// ∫ f over [a, b] by 16-point Gauss–Legendre.
fn gauss_legendre(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    const NODES: [(f64, f64); 8] = [
        (0.095_012_509_837_637_44, 0.189_450_610_455_068_5),
        (0.281_603_550_779_258_9, 0.182_603_415_044_923_6),
        (0.458_016_777_657_227_4, 0.169_156_519_395_002_5),
        (0.617_876_244_402_643_7, 0.149_595_988_816_576_7),
        (0.755_404_408_355_003, 0.124_628_971_255_533_9),
        (0.865_631_202_387_831_7, 0.095_158_511_682_492_78),
        (0.944_575_023_073_232_6, 0.062_253_523_938_647_89),
        (0.989_400_934_991_649_9, 0.027_152_459_411_754_09),
    ];
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    half * NODES
        .iter()
        .map(|&(x, w)| w * (f(mid - half * x) + f(mid + half * x)))
        .sum::<f64>()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Table 3.1 robot's numbers, rounded: a wheel of 16 spokes.
    fn wheel(slope: f64) -> RimlessWheel {
        RimlessWheel {
            spokes: 16,
            length: 0.15,
            mass: 4.0,
            inertia: 0.02,
            g: 9.81,
            slope,
        }
    }

    #[test]
    fn gauss_legendre_is_exact_on_a_polynomial_of_degree_31() {
        let f = |x: f64| x.powi(31) + 3.0 * x.powi(2);
        let exact = (2f64.powi(32) - 1.0) / 32.0 + 7.0;
        assert!((gauss_legendre(f, 1.0, 2.0) / exact - 1.0).abs() < 1e-13);
    }

    #[test]
    fn a_landing_conserves_angular_momentum_by_the_closed_form_eta() {
        let w = wheel(0.05);
        assert!((w.land(1.3) / 1.3 - w.eta()).abs() < 1e-14);
    }

    #[test]
    fn the_direct_integration_settles_on_the_closed_forms_steady_gait() {
        for slope in [0.02, 0.05, 0.1] {
            let w = wheel(slope);
            let steps = w.integrate(1.5, 400, 1e-4);
            assert_eq!(steps.len(), 400, "slope {slope}: it fell back");
            let last = steps.last().unwrap();
            let before = w.steady_before();
            let time = w.steady_step_time().unwrap();
            assert!(
                (last.before / before - 1.0).abs() < 1e-9,
                "{slope}: {last:?} against ω⁻ {before}"
            );
            assert!((last.after / last.before - w.eta()).abs() < 1e-12);
            assert!(
                (last.duration / time - 1.0).abs() < 1e-7,
                "{slope}: {} against {time}",
                last.duration
            );
        }
    }

    #[test]
    fn too_gentle_a_slope_leaves_no_gait_over_the_top() {
        // ω⁺ = η·ω⁻ must carry the hub over the top: on a tiny slope it does not.
        assert!(wheel(1e-5).steady_step_time().is_none());
    }

    #[test]
    fn the_landings_of_a_sampled_rigid_run_give_back_its_rates() {
        // Sampled every millisecond, as the multibody's runs are.
        let w = wheel(0.05);
        let start = 0.8 * w.eta() * w.steady_before();
        let exact = w.integrate(start, 30, 1e-3);
        let samples = w.trajectory(start, 30, 1e-3);
        let measured = landings(&samples, 16, 0.003, 0.012);
        // The first crossing starts the first step: landing k is step k + 1.
        assert!(measured.len() >= 25, "{} landings", measured.len());
        for (m, e) in measured.iter().zip(&exact[1..]) {
            assert!(
                (m.before / e.before - 1.0).abs() < 1e-3,
                "{m:?} against {e:?}"
            );
            assert!((m.after / m.before - w.eta()).abs() < 1e-3, "{m:?}");
            assert!(
                (m.duration / e.duration - 1.0).abs() < 1e-3,
                "{m:?} against {e:?}"
            );
        }
    }
}
