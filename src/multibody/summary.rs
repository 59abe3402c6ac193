//! A run's summary, averaged over whole foot cycles (DESIGN.md: at the thesis'
//! motor speed the robot walks from foot to foot, so compare averages and
//! invariants over whole cycles, not raw trajectories).

use crate::metrics::{fit_circle, time_average, whole_cycles};
use crate::reduced::kinetostatic::Kinetostatic;
use crate::robot::Description;
use crate::state::State;
use serde::Serialize;

/// What `monodrive sim` reports.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Simulated time \[s\].
    pub duration: f64,
    /// Start of the averaging window (carriage settled) \[s\].
    pub window_start: f64,
    /// End of the window \[s\].
    pub window_end: f64,
    /// Whole foot cycles in the window (0: less than one; averages then cover the whole window).
    pub foot_cycles: u32,
    /// Net displacement of the shaft midpoint over the window \[m\].
    pub distance: f64,
    /// distance / window length \[m/s\].
    pub net_speed: f64,
    /// Mean wheel rate Δφ / Δt over the window \[rad/s\].
    pub phi_rate: f64,
    /// net_speed / (c2 · φ̇) with c2 = r0 − (M1 + M2)g/(2k): 1 for the thesis' rolling disk.
    pub speed_ratio: f64,
    /// Heading change over the window \[deg\].
    pub heading_change_deg: f64,
    /// |heading change| per metre of displacement \[deg/m\].
    pub heading_per_metre_deg: f64,
    /// Mean effective radius of wheel 1 (hub height) \[m\].
    pub r1: f64,
    /// Mean effective radius of wheel 2 \[m\].
    pub r2: f64,
    /// Mean spring length of wheel 1 (leader foot extension) \[m\].
    pub q1: f64,
    /// Mean spring length of wheel 2 \[m\].
    pub q2: f64,
    /// Mean ground reaction on wheel 1 \[N\].
    pub load1: f64,
    /// Mean ground reaction on wheel 2 \[N\].
    pub load2: f64,
    /// Radius of the circle fitted to the path in the window \[m\] (None when straight or too short).
    pub turning_radius: Option<f64>,
    /// (ls/2)(r1 + r2)/(r1 − r2) from the measured mean radii \[m\] (thesis 3.2).
    pub cone_radius: Option<f64>,
    /// Largest foot-to-leader distance over the window \[m\].
    pub max_coupling_error: f64,
    /// Largest contact slip speed over the window \[m/s\].
    pub max_slip: f64,
}

/// Summarises samples from `t_from` on.
pub fn summarise(samples: &[State], t_from: f64, robot: &Description, g: f64) -> Summary {
    let (a, b, cycles) = whole_cycles(samples, t_from, robot.feet);
    let (s0, s1) = (&samples[a], &samples[b]);
    let span = (s1.t - s0.t).max(f64::MIN_POSITIVE);
    let distance = ((s1.x - s0.x).powi(2) + (s1.y - s0.y).powi(2)).sqrt();
    let phi_rate = (s1.phi - s0.phi) / span;
    let c2 = Kinetostatic::from_description(robot, g).c2();
    let avg = |f: fn(&State) -> f64| time_average(samples, a, b, f);
    let (r1, r2) = (avg(|s| s.r1), avg(|s| s.r2));
    let heading = (s1.theta - s0.theta).to_degrees();
    let path: Vec<(f64, f64)> = samples[a..=b].iter().map(|s| (s.x, s.y)).collect();
    let turning_radius = if heading.abs() > 1.0 {
        fit_circle(&path).map(|c| c.2)
    } else {
        None
    };
    let window = &samples[a..=b];
    Summary {
        duration: samples.last().map_or(0.0, |s| s.t),
        window_start: s0.t,
        window_end: s1.t,
        foot_cycles: cycles,
        distance,
        net_speed: distance / span,
        phi_rate,
        speed_ratio: distance / (c2 * (s1.phi - s0.phi)).abs(),
        heading_change_deg: heading,
        heading_per_metre_deg: if distance > 0.0 {
            heading.abs() / distance
        } else {
            0.0
        },
        r1,
        r2,
        q1: avg(|s| s.q1),
        q2: avg(|s| s.q2),
        load1: avg(|s| s.load1),
        load2: avg(|s| s.load2),
        turning_radius,
        cone_radius: ((r1 - r2).abs() > 1e-6).then(|| robot.ls / 2.0 * (r1 + r2) / (r1 - r2).abs()),
        max_coupling_error: window.iter().map(|s| s.coupling_error).fold(0.0, f64::max),
        max_slip: window
            .iter()
            .map(|s| s.slip1.max(s.slip2))
            .fold(0.0, f64::max),
    }
}
