//! The explicit Runge–Kutta pair of Dormand & Prince, RK5(4)7FM (Hairer,
//! Nørsett & Wanner, *Solving ODEs I*, II.5), with its error-controlled step
//! size, its free 4th-order dense output and event location on that output.
//!
//! Written here rather than taken from `ode_solvers` (which the tests compare
//! it with) because the models need what that crate does not expose: the
//! dense output between steps for event location (a Dubins turn ends when θ
//! has changed by A), a fixed-step mode of the same method for the
//! convergence-order test, and plain `[f64; N]` states.
//!
//! Numerics: the propagated solution is the 5th-order one (local
//! extrapolation), the error estimate is the difference to the embedded 4th
//! order, and the step is accepted when the RMS of that error, scaled by
//! atol + rtol·|y|, is at most 1.

/// How the step size is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stepping {
    /// Error-controlled steps: the local error per step stays below
    /// atol + rtol·|y| (RMS over the components).
    Adaptive {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
    /// Steps of exactly h (the last one shortened to end on t_end).
    Fixed {
        /// Step \[s\].
        h: f64,
    },
}

/// Work done by an integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Right-hand-side evaluations.
    pub evaluations: usize,
}

impl std::ops::AddAssign for Stats {
    fn add_assign(&mut self, o: Self) {
        self.steps += o.steps;
        self.rejected += o.rejected;
        self.evaluations += o.evaluations;
    }
}

pub use crate::error::OdeError;

/// The solution over one accepted step, interpolated to 4th order.
#[derive(Debug, Clone, Copy)]
pub struct Dense<const N: usize> {
    t0: f64,
    h: f64,
    r: [[f64; N]; 5],
}

impl<const N: usize> Dense<N> {
    /// Start of the step.
    pub fn t_start(&self) -> f64 {
        self.t0
    }
    /// End of the step.
    pub fn t_end(&self) -> f64 {
        self.t0 + self.h
    }
    /// y(t) for t in the step (Hairer's `contd5`).
    pub fn eval(&self, t: f64) -> [f64; N] {
        let s = (t - self.t0) / self.h;
        let s1 = 1.0 - s;
        std::array::from_fn(|i| {
            let r = &self.r;
            r[0][i] + s * (r[1][i] + s1 * (r[2][i] + s * (r[3][i] + s1 * r[4][i])))
        })
    }

    /// The first t in the step where `g(t, y(t))` reaches zero from the
    /// sign it has at the step's start, by bisection to 1e-13·|t| on the dense
    /// output; None if g keeps its sign at both ends.
    pub fn root(&self, g: impl Fn(f64, &[f64; N]) -> f64) -> Option<f64> {
        let (mut a, mut b) = (self.t_start(), self.t_end());
        let ga = g(a, &self.eval(a));
        if ga == 0.0 || ga.signum() == g(b, &self.eval(b)).signum() {
            return None;
        }
        while b - a > 1e-13 * b.abs().max(1.0) {
            let m = 0.5 * (a + b);
            if g(m, &self.eval(m)).signum() == ga.signum() {
                a = m;
            } else {
                b = m;
            }
        }
        Some(b)
    }
}

/// What the observer of each accepted step wants next.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Flow {
    /// Go on.
    Continue,
    /// Stop at this time inside the step just taken.
    StopAt(f64),
}

/// The end of an integration.
#[derive(Debug, Clone, Copy)]
pub struct Outcome<const N: usize> {
    /// Time reached.
    pub t: f64,
    /// State there.
    pub y: [f64; N],
    /// True if the observer stopped it before t_end.
    pub stopped: bool,
    /// Work done.
    pub stats: Stats,
}

const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// b − b̂: 5th minus embedded 4th order weights.
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];
/// Dense-output weights.
const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// Integrates y' = rhs(t, y) from (t0, y0) to t_end, handing every accepted
/// step's dense output to `observer`, which may stop the run inside it.
pub fn integrate<const N: usize>(
    rhs: impl Fn(f64, &[f64; N]) -> [f64; N],
    t0: f64,
    y0: [f64; N],
    t_end: f64,
    stepping: Stepping,
    mut observer: impl FnMut(&Dense<N>) -> Flow,
) -> Result<Outcome<N>, OdeError> {
    let mut stats = Stats::default();
    let mut t = t0;
    let mut y = y0;
    if t_end <= t0 {
        return Ok(Outcome {
            t,
            y,
            stopped: false,
            stats,
        });
    }
    let mut k1 = rhs(t, &y);
    stats.evaluations += 1;
    let mut h = match stepping {
        Stepping::Fixed { h } => h,
        Stepping::Adaptive { rtol, atol } => {
            stats.evaluations += 1;
            initial_step(&rhs, t, &y, &k1, rtol, atol, t_end - t0)
        }
    };
    let mut last_rejected = false;
    while t < t_end {
        let final_step = t + h >= t_end;
        if final_step {
            h = t_end - t;
        }
        let mut k = [[0.0; N]; 7];
        k[0] = k1;
        for s in 1..7 {
            let ys: [f64; N] =
                std::array::from_fn(|i| y[i] + h * (0..s).map(|j| A[s][j] * k[j][i]).sum::<f64>());
            k[s] = rhs(t + C[s] * h, &ys);
        }
        stats.evaluations += 6;
        let y_new: [f64; N] =
            std::array::from_fn(|i| y[i] + h * (0..6).map(|j| A[6][j] * k[j][i]).sum::<f64>());
        if y_new.iter().any(|v| !v.is_finite()) {
            return Err(OdeError::NonFinite { t });
        }
        let h_taken = h;
        if let Stepping::Adaptive { rtol, atol } = stepping {
            let err = (y
                .iter()
                .zip(&y_new)
                .enumerate()
                .map(|(i, (a, b))| {
                    let e = h * (0..7).map(|j| E[j] * k[j][i]).sum::<f64>();
                    let sc = atol + rtol * a.abs().max(b.abs());
                    (e / sc).powi(2)
                })
                .sum::<f64>()
                / N as f64)
                .sqrt();
            let grow = if last_rejected { 1.0 } else { 10.0 };
            let factor = (0.9 * err.powf(-0.2)).clamp(0.2, grow);
            h *= factor;
            last_rejected = err > 1.0;
            if last_rejected {
                stats.rejected += 1;
                if h < 1e-14 * t.abs().max(1.0) {
                    return Err(OdeError::StepTooSmall { t, h });
                }
                continue;
            }
        }
        stats.steps += 1;
        if let Some((t_stop, y_stop)) = accept(&mut observer, t, h_taken, &y, &y_new, &k) {
            return Ok(Outcome {
                t: t_stop,
                y: y_stop,
                stopped: true,
                stats,
            });
        }
        t = if final_step { t_end } else { t + h_taken };
        y = y_new;
        k1 = k[6];
    }
    Ok(Outcome {
        t,
        y,
        stopped: false,
        stats,
    })
}

/// Builds the step's dense output and asks the observer about it.
fn accept<const N: usize>(
    observer: &mut impl FnMut(&Dense<N>) -> Flow,
    t: f64,
    h: f64,
    y: &[f64; N],
    y_new: &[f64; N],
    k: &[[f64; N]; 7],
) -> Option<(f64, [f64; N])> {
    let mut r = [[0.0; N]; 5];
    for i in 0..N {
        let dy = y_new[i] - y[i];
        let bspl = h * k[0][i] - dy;
        r[0][i] = y[i];
        r[1][i] = dy;
        r[2][i] = bspl;
        r[3][i] = dy - h * k[6][i] - bspl;
        r[4][i] = h * (0..7).map(|j| D[j] * k[j][i]).sum::<f64>();
    }
    let dense = Dense { t0: t, h, r };
    match observer(&dense) {
        Flow::Continue => None,
        Flow::StopAt(ts) => {
            let ts = ts.clamp(dense.t_start(), dense.t_end());
            Some((ts, dense.eval(ts)))
        }
    }
}

/// Hairer's starting step: an explicit Euler probe of the solution's scale.
fn initial_step<const N: usize>(
    rhs: &impl Fn(f64, &[f64; N]) -> [f64; N],
    t: f64,
    y: &[f64; N],
    f0: &[f64; N],
    rtol: f64,
    atol: f64,
    span: f64,
) -> f64 {
    let norm = |v: &[f64; N]| {
        (v.iter()
            .zip(y)
            .map(|(a, b)| (a / (atol + rtol * b.abs())).powi(2))
            .sum::<f64>()
            / N as f64)
            .sqrt()
    };
    let (d0, d1) = (norm(y), norm(f0));
    let h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    let y1: [f64; N] = std::array::from_fn(|i| y[i] + h0 * f0[i]);
    let f1 = rhs(t + h0, &y1);
    let diff: [f64; N] = std::array::from_fn(|i| f1[i] - f0[i]);
    let d2 = norm(&diff) / h0;
    let h1 = if d1.max(d2) <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(0.2)
    };
    (100.0 * h0).min(h1).min(span)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y'' = −y from (1, 0): y = cos t.
    fn oscillator(t_end: f64, stepping: Stepping) -> f64 {
        let out = integrate(
            |_, y: &[f64; 2]| [y[1], -y[0]],
            0.0,
            [1.0, 0.0],
            t_end,
            stepping,
            |_| Flow::Continue,
        )
        .unwrap();
        (out.y[0] - t_end.cos()).abs()
    }

    #[test]
    fn fixed_steps_converge_at_order_5_on_the_harmonic_oscillator() {
        let e: Vec<f64> = [0.2, 0.1, 0.05]
            .iter()
            .map(|&h| oscillator(10.0, Stepping::Fixed { h }))
            .collect();
        for pair in e.windows(2) {
            let order = (pair[0] / pair[1]).log2();
            assert!(
                (4.8..5.3).contains(&order),
                "order {order} from errors {e:?}"
            );
        }
    }

    #[test]
    fn dense_output_and_events_are_accurate() {
        let mut worst = 0.0f64;
        let mut crossing = None;
        let tol = Stepping::Adaptive {
            rtol: 1e-10,
            atol: 1e-12,
        };
        integrate(
            |_, y: &[f64; 2]| [y[1], -y[0]],
            0.0,
            [1.0, 0.0],
            3.0,
            tol,
            |step| {
                for i in 0..=10 {
                    let t = step.t_start() + (step.t_end() - step.t_start()) * f64::from(i) / 10.0;
                    worst = worst.max((step.eval(t)[0] - t.cos()).abs());
                }
                crossing = crossing.or(step.root(|_, y| y[0]));
                Flow::Continue
            },
        )
        .unwrap();
        assert!(worst < 1e-8, "dense output error {worst:e}");
        let t = crossing.expect("cos t crosses zero at π/2");
        assert!(
            (t - std::f64::consts::FRAC_PI_2).abs() < 1e-9,
            "event at {t}"
        );
    }
}
