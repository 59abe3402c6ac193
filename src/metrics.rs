//! Metrics over sampled trajectories: whole-foot-cycle windows, circle fits,
//! RMS and path length.

use crate::state::State;
use serde::{Deserialize, Serialize};

/// Indices `[start, end]` of the longest window after `t_from` that spans a
/// whole number of foot cycles (φ advancing by 2π/N each), and that number.
/// With less than one whole cycle, the window is everything after `t_from`
/// and the count is 0.
pub fn whole_cycles(samples: &[State], t_from: f64, feet: u32) -> (usize, usize, u32) {
    let start = samples
        .iter()
        .position(|s| s.t >= t_from)
        .unwrap_or(samples.len().saturating_sub(1));
    let end = samples.len().saturating_sub(1);
    if samples.is_empty() {
        return (0, 0, 0);
    }
    let cycle = crate::control::foot_pitch(feet);
    let phi0 = samples[start].phi;
    let travelled = samples[end].phi - phi0;
    let cycles = (travelled.abs() / cycle).floor() as u32;
    if cycles == 0 {
        return (start, end, 0);
    }
    let goal = phi0 + travelled.signum() * f64::from(cycles) * cycle;
    let stop = samples[start..]
        .iter()
        .position(|s| (s.phi - goal) * travelled.signum() >= 0.0)
        .map_or(end, |i| start + i);
    (start, stop, cycles)
}

/// Time-average of `f` over samples `[a, b]` (trapezoidal).
pub fn time_average(samples: &[State], a: usize, b: usize, f: impl Fn(&State) -> f64) -> f64 {
    if b <= a {
        return f(&samples[a]);
    }
    let mut sum = 0.0;
    for k in a..b {
        sum += 0.5 * (f(&samples[k]) + f(&samples[k + 1])) * (samples[k + 1].t - samples[k].t);
    }
    sum / (samples[b].t - samples[a].t)
}

/// Least-squares circle through points (Kåsa's algebraic fit:
/// minimises Σ (x² + y² + D x + E y + F)²). Returns (centre x, centre y, radius),
/// or None for fewer than 3 points or collinear points.
pub fn fit_circle(points: &[(f64, f64)]) -> Option<(f64, f64, f64)> {
    if points.len() < 3 {
        return None;
    }
    // Centre the data for conditioning.
    let n = points.len() as f64;
    let (mx, my) = points
        .iter()
        .fold((0.0, 0.0), |a, p| (a.0 + p.0 / n, a.1 + p.1 / n));
    let (mut sxx, mut sxy, mut syy, mut sxz, mut syz, mut sz) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    let (mut sx, mut sy) = (0.0, 0.0);
    for &(px, py) in points {
        let (x, y) = (px - mx, py - my);
        let z = x * x + y * y;
        sxx += x * x;
        sxy += x * y;
        syy += y * y;
        sxz += x * z;
        syz += y * z;
        sz += z;
        sx += x;
        sy += y;
    }
    // Normal equations for (D, E, F): [sxx sxy sx; sxy syy sy; sx sy n] · (D, E, F) = −(sxz, syz, sz).
    let m = [[sxx, sxy, sx], [sxy, syy, sy], [sx, sy, n]];
    let rhs = [-sxz, -syz, -sz];
    let det = |m: &[[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d0 = det(&m);
    let scale = sxx.max(syy).powi(2) * n;
    if d0.abs() <= 1e-12 * scale {
        return None;
    }
    let solve = |col: usize| {
        let mut mm = m;
        for r in 0..3 {
            mm[r][col] = rhs[r];
        }
        det(&mm) / d0
    };
    let (dd, ee, ff) = (solve(0), solve(1), solve(2));
    let (cx, cy) = (-dd / 2.0, -ee / 2.0);
    let r2 = cx * cx + cy * cy - ff;
    (r2 > 0.0).then(|| (cx + mx, cy + my, r2.sqrt()))
}

/// Root mean square of a series (0 for an empty one).
pub fn rms(values: &[f64]) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    (values.iter().map(|v| v * v).sum::<f64>() / values.len() as f64).sqrt()
}

/// Length of the path through the samples' (x, y), measured between points
/// at least `resolution` apart (and the last one), so that jitter below the
/// resolution — the multibody's contact vibration, ~0.1 mm per sample — does
/// not add up along the path.
pub fn path_length(samples: &[State], resolution: f64) -> f64 {
    let Some(first) = samples.first() else {
        return 0.0;
    };
    let (mut length, mut at) = (0.0, (first.x, first.y));
    for (k, s) in samples.iter().enumerate().skip(1) {
        let step = (s.x - at.0).hypot(s.y - at.1);
        if step >= resolution || k == samples.len() - 1 {
            length += step;
            at = (s.x, s.y);
        }
    }
    length
}

/// A quantity over repeated runs (an ensemble's start phases, a
/// calibration's): its mean, the mean's standard error and its range.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Spread {
    /// Mean over the runs.
    pub mean: f64,
    /// Standard error of the mean, s/√K.
    pub standard_error: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// K, the runs.
    pub phases: usize,
}

impl Spread {
    /// The spread of `values` (K ≥ 1); NaN where any value is.
    pub fn of(values: &[f64]) -> Self {
        let k = values.len() as f64;
        let mean = values.iter().sum::<f64>() / k;
        let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (k - 1.0).max(1.0);
        Self {
            mean,
            standard_error: (var / k).sqrt(),
            min: values.iter().copied().fold(f64::INFINITY, f64::min),
            max: values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            phases: values.len(),
        }
    }
}
