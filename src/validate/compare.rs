//! Metrics between two runs of a scenario, and the verdicts they give
//! against the scenario's tolerances.

use crate::metrics::{fit_circle, path_length, rms, whole_cycles, Spread};
use crate::run::{Outcome, StaticPoint, Trajectory};
use crate::scenario::{Claim, Expected, Metric, MIN_LANDING_LOG_RATE};
use crate::state::State;
use serde::Serialize;
use std::collections::BTreeMap;

/// A verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "SCREAMING_SNAKE_CASE")]
pub enum Verdict {
    /// Every toleranced metric within its bound.
    Pass,
    /// Some metric beyond its bound (or undefined).
    Fail,
    /// A run it depends on diverged.
    Diverged,
    /// Over a start-phase ensemble, some bound lies inside a metric's spread
    /// (its min–max over the phases): some phases pass and others fail.
    Inconclusive,
}

impl Verdict {
    /// Whether this is what was expected.
    pub fn is_expected(self, expected: Expected) -> bool {
        matches!(
            (self, expected),
            (_, Expected::Report)
                | (Verdict::Pass, Expected::Pass)
                | (Verdict::Fail, Expected::Fail)
                | (Verdict::Diverged, Expected::Diverged)
                | (Verdict::Inconclusive, Expected::Inconclusive)
        )
    }

    /// The report's spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Pass => "PASS",
            Verdict::Fail => "FAIL",
            Verdict::Diverged => "DIVERGED",
            Verdict::Inconclusive => "INCONCLUSIVE",
        }
    }
}

/// One comparison's outcome.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct Judgement {
    /// The run judged.
    pub model: String,
    /// The run it was judged against (`thesis` for the figures' ranges).
    pub against: String,
    /// Every metric computed (NaN where undefined, e.g. a straight path's radius).
    pub metrics: BTreeMap<Metric, f64>,
    /// The bounds.
    pub tolerances: BTreeMap<Metric, f64>,
    /// Metrics beyond their bound.
    pub exceeded: Vec<Metric>,
    /// The verdict.
    pub verdict: Verdict,
    /// The expected verdict.
    pub expected: Expected,
    /// Why it is expected.
    pub why: String,
    /// Over a start-phase ensemble, each metric's spread (`metrics` then
    /// holds the means); empty for a single run.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub spread: BTreeMap<Metric, Spread>,
    /// Where on an envelope's axis it was judged (`alpha_rate = 30`); None elsewhere.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at: Option<String>,
}

impl Judgement {
    /// The verdict as the terminal and the report word it: "as expected
    /// (FAIL)" when it is what the claim expects (a FAIL of the printed
    /// formulas is a finding), else "NOT AS EXPECTED (PASS, expected FAIL)".
    pub fn reading(&self) -> String {
        let verdict = self.verdict.as_str();
        if self.expected == Expected::Report {
            format!("reported ({verdict})")
        } else if self.verdict.is_expected(self.expected) {
            format!("as expected ({verdict})")
        } else {
            let expected = format!("{:?}", self.expected).to_uppercase();
            format!("NOT AS EXPECTED ({verdict}, expected {expected})")
        }
    }

    /// "model vs against", with " at axis = x" in an envelope job: the
    /// claim's key in tables, the log's metadata and the baseline.
    pub fn label(&self) -> String {
        let at = self
            .at
            .as_ref()
            .map_or(String::new(), |a| format!(" at {a}"));
        format!("{} vs {}{at}", self.model, self.against)
    }

    /// Each metric beyond its bound as "name value > bound", values as `show` writes them.
    pub fn beyond(&self, show: impl Fn(Metric, f64) -> String) -> Vec<String> {
        self.exceeded
            .iter()
            .map(|&m| {
                let v = self.metrics.get(&m).copied().unwrap_or(f64::NAN);
                format!(
                    "{} {} > {}",
                    m.name(),
                    show(m, v),
                    show(m, self.tolerances[&m])
                )
            })
            .collect()
    }

    /// Judges `metrics` against `claim`; `diverged` forces DIVERGED.
    pub fn new(claim: &Claim, metrics: BTreeMap<Metric, f64>, diverged: bool) -> Self {
        let exceeded: Vec<Metric> = claim
            .tolerances
            .iter()
            .filter(|(m, &bound)| metrics.get(m).is_none_or(|v| v.is_nan() || v.abs() > bound))
            .map(|(m, _)| *m)
            .collect();
        let verdict = if diverged {
            Verdict::Diverged
        } else if exceeded.is_empty() {
            Verdict::Pass
        } else {
            Verdict::Fail
        };
        Self {
            model: claim.model.name(),
            against: claim.against.map_or("thesis".into(), |a| a.name()),
            metrics,
            tolerances: claim.tolerances.clone(),
            exceeded,
            verdict,
            expected: claim.expect,
            why: claim.why.clone(),
            spread: BTreeMap::new(),
            at: None,
        }
    }

    /// Judges a start-phase ensemble: one metrics map per phase. `metrics`
    /// become the means; a bound passes when every phase is within it and
    /// fails when every phase is beyond it (or undefined). The claim is PASS
    /// when every bound passes, FAIL when one fails, and otherwise
    /// INCONCLUSIVE: the tolerance lies inside a metric's spread.
    pub fn ensemble(claim: &Claim, phases: &[BTreeMap<Metric, f64>], diverged: bool) -> Self {
        let mut spread = BTreeMap::new();
        for m in phases.first().map(|p| p.keys()).into_iter().flatten() {
            let values: Vec<f64> = phases
                .iter()
                .map(|p| p.get(m).copied().unwrap_or(f64::NAN))
                .collect();
            spread.insert(*m, Spread::of(&values));
        }
        let means = spread.iter().map(|(m, s)| (*m, s.mean)).collect();
        let mut judgement = Self::new(claim, means, diverged);
        let beyond = |v: f64, bound: f64| v.is_nan() || v.abs() > bound;
        let (mut all_within, mut one_beyond) = (true, false);
        for (m, &bound) in &claim.tolerances {
            let Some(s) = spread.get(m) else {
                one_beyond = true;
                continue;
            };
            let fails = phases
                .iter()
                .map(|p| beyond(p.get(m).copied().unwrap_or(f64::NAN), bound));
            let failing = fails.filter(|&f| f).count();
            one_beyond |= failing == phases.len();
            all_within &= failing == 0 && !s.mean.is_nan();
        }
        if !diverged {
            judgement.verdict = if one_beyond {
                Verdict::Fail
            } else if all_within {
                Verdict::Pass
            } else {
                Verdict::Inconclusive
            };
        }
        judgement.spread = spread;
        judgement
    }
}

/// The spacing of the points path lengths are measured between \[m\]: above
/// the multibody's rocking (±1.5 mm as it tips over a foot at α_d = 0.1·t), far
/// below a foot cycle (2.8 cm) and the turning radius.
pub const PATH_RESOLUTION: f64 = 0.01;

/// The samples of `a` and `b` at common times (both are sampled at the same
/// rate from t = 0; the shorter one sets the window).
fn aligned<'a>(a: &'a [State], b: &'a [State]) -> Vec<(&'a State, &'a State)> {
    a.iter()
        .zip(b)
        .take_while(|(x, y)| (x.t - y.t).abs() < 1e-6)
        .collect()
}

/// Per-run figures of a trajectory over `[0, until]`.
#[derive(Debug, Clone, Default, Serialize, serde::Deserialize)]
pub struct RunFigures {
    /// Path length of the shaft centre \[m\].
    pub path_length: f64,
    /// θ(end) − θ(0) \[rad\].
    pub heading_change: f64,
    /// Δs/Δθ over the window after `turn_from` \[m\] (None when |Δθ| < 1 mrad).
    pub turning_radius: Option<f64>,
    /// Radius of the circle fitted to the path after `turn_from` \[m\].
    pub fitted_radius: Option<f64>,
}

impl RunFigures {
    /// Figures of `samples` up to `until`, the turning radius from `turn_from` on.
    pub fn new(samples: &[State], until: f64, turn_from: f64) -> Self {
        let window: Vec<State> = samples
            .iter()
            .filter(|s| s.t <= until + 1e-9)
            .copied()
            .collect();
        let Some((first, last)) = window.first().zip(window.last()) else {
            return Self::default();
        };
        let turning: Vec<State> = window
            .iter()
            .filter(|s| s.t >= turn_from - 1e-9)
            .copied()
            .collect();
        let (turning_radius, fitted_radius) = match (turning.first(), turning.last()) {
            (Some(a), Some(b)) if (b.theta - a.theta).abs() > 1e-3 => {
                let points: Vec<(f64, f64)> = turning.iter().map(|s| (s.x, s.y)).collect();
                (
                    Some(path_length(&turning, PATH_RESOLUTION) / (b.theta - a.theta).abs()),
                    fit_circle(&points).map(|c| c.2),
                )
            }
            _ => (None, None),
        };
        Self {
            path_length: path_length(&window, PATH_RESOLUTION),
            heading_change: last.theta - first.theta,
            turning_radius,
            fitted_radius,
        }
    }
}

/// Heading rate and speed of `a` against `b` over `b`'s whole foot cycles
/// within their first `n` (common) samples, from the start: the robot stands
/// on two feet at rest, a definite phase (cycle-averaged, so a
/// walk's step phase at the window's end drops out). NaN without a whole
/// cycle, or for a reference that does not turn.
fn cycle_metrics(a: &[State], b: &[State], n: usize, feet: u32) -> (f64, f64) {
    let (i0, i1, cycles) = whole_cycles(&b[..n], 0.0, feet);
    if cycles == 0 {
        return (f64::NAN, f64::NAN);
    }
    let (turn_a, turn_b) = (a[i1].theta - a[i0].theta, b[i1].theta - b[i0].theta);
    let heading = if turn_b.abs() > 1e-3 {
        (turn_a - turn_b).abs() / turn_b.abs()
    } else {
        f64::NAN
    };
    let length = |s: &[State]| path_length(&s[i0..=i1], PATH_RESOLUTION);
    let (sa, sb) = (length(a), length(b));
    (heading, (sa - sb).abs() / sb)
}

/// The landings' mean ω⁺/ω⁻ and mean ω⁻ of `a` against `b`'s, relative, over
/// the second half of each run's landings ([`crate::rimless::landings`]);
/// NaN where either has no landing measured (steps too short for the windows).
fn landing_metrics(a: &[State], b: &[State], feet: u32) -> (f64, f64) {
    let steady = |s: &[State]| {
        let samples: Vec<(f64, f64)> = s.iter().map(|s| (s.t, s.phi.abs())).collect();
        let all = crate::rimless::landings(
            &samples,
            feet,
            crate::rimless::LANDING_GAP,
            crate::rimless::LANDING_WINDOW,
        );
        let late = &all[all.len() / 2..];
        let mean = |f: fn(&crate::rimless::Step) -> f64| {
            late.iter().map(f).sum::<f64>() / late.len() as f64
        };
        (mean(|s| s.after / s.before), mean(|s| s.before))
    };
    let ((ra, wa), (rb, wb)) = (steady(a), steady(b));
    ((ra - rb).abs() / rb, (wa - wb).abs() / wb)
}

/// Trajectory metrics of `a` against `b` over their common window; the
/// turning radius counts from `turn_from` on, and the cycle-averaged rates
/// over `b`'s whole foot cycles of a wheel of `feet` feet.
pub fn trajectory_metrics(
    a: &Trajectory,
    b: &Trajectory,
    turn_from: f64,
    feet: u32,
) -> BTreeMap<Metric, f64> {
    let pairs = aligned(&a.samples, &b.samples);
    let mut m = BTreeMap::new();
    let Some(&(last_a, _)) = pairs.last() else {
        return m;
    };
    let until = last_a.t;
    let errors =
        |f: fn(&State) -> f64| -> Vec<f64> { pairs.iter().map(|(x, y)| f(x) - f(y)).collect() };
    let distance: Vec<f64> = pairs
        .iter()
        .map(|(x, y)| (x.x - y.x).hypot(x.y - y.y))
        .collect();
    let heading = errors(|s| s.theta);
    let max_abs = |v: &[f64]| v.iter().fold(0.0f64, |acc, e| acc.max(e.abs()));
    let (fa, fb) = (
        RunFigures::new(&a.samples, until, turn_from),
        RunFigures::new(&b.samples, until, turn_from),
    );
    let last = |v: &[f64]| v.last().copied().unwrap_or(0.0).abs();
    m.insert(Metric::PositionRms, rms(&distance));
    m.insert(Metric::PositionMax, max_abs(&distance));
    m.insert(Metric::PositionFinal, last(&distance));
    m.insert(
        Metric::PositionFinalRelative,
        last(&distance) / fb.path_length,
    );
    m.insert(Metric::HeadingRms, rms(&heading));
    m.insert(Metric::HeadingMax, max_abs(&heading));
    m.insert(Metric::HeadingFinal, last(&heading));
    m.insert(
        Metric::HeadingChangeRelative,
        if fb.heading_change.abs() > 1e-3 {
            (fa.heading_change - fb.heading_change).abs() / fb.heading_change.abs()
        } else {
            f64::NAN
        },
    );
    if let (Some(ea), Some(eb)) = (a.samples.last(), b.samples.last()) {
        m.insert(Metric::GoalMiss, (ea.x - eb.x).hypot(ea.y - eb.y));
        m.insert(Metric::GoalHeading, (ea.theta - eb.theta).abs());
    }
    let (heading_rate, speed) = cycle_metrics(&a.samples, &b.samples, pairs.len(), feet);
    m.insert(Metric::HeadingRateRelative, heading_rate);
    m.insert(Metric::SpeedRelative, speed);
    let n = pairs.len();
    let dense = |s: &[State]| s.len() > 1 && s[1].t - s[0].t <= 1.0 / MIN_LANDING_LOG_RATE + 1e-9;
    if dense(&a.samples[..n]) && dense(&b.samples[..n]) {
        let (ratio, rate) = landing_metrics(&a.samples[..n], &b.samples[..n], feet);
        m.insert(Metric::LandingRatioRelative, ratio);
        m.insert(Metric::LandingRateRelative, rate);
    }
    m.insert(Metric::PhiRms, rms(&errors(|s| s.phi)));
    m.insert(Metric::GammaRms, rms(&errors(|s| s.gamma)));
    m.insert(Metric::R1Rms, rms(&errors(|s| s.r1)));
    m.insert(Metric::R2Rms, rms(&errors(|s| s.r2)));
    m.insert(
        Metric::PathLengthRelative,
        (fa.path_length - fb.path_length).abs() / fb.path_length,
    );
    m.insert(
        Metric::TurningRadiusRelative,
        match (fa.turning_radius, fb.turning_radius) {
            (Some(ra), Some(rb)) => (ra - rb).abs() / rb,
            _ => f64::NAN,
        },
    );
    m
}

/// `a`'s first tip onto its next feet after `from` against the quasi-static
/// tipping law on the stance it stood on then: its springs, its roll and
/// where its carriage was ([`Metric::TipGammaRelative`]; NaN when it never tips).
pub fn tipping_metrics(
    a: &Trajectory,
    d: &crate::robot::Description,
    from: f64,
) -> BTreeMap<Metric, f64> {
    let relative = crate::tipping::first_tip(&a.samples, d.feet, from).and_then(|tip| {
        let law = crate::tipping::tipping_gamma(d, tip.d, (tip.q1, tip.q2), tip.phi)?;
        Some((tip.gamma - law).abs() / law)
    });
    BTreeMap::from([(Metric::TipGammaRelative, relative.unwrap_or(f64::NAN))])
}

/// Static metrics of `a` against `b`, point by point.
pub fn static_metrics(a: &[StaticPoint], b: &[StaticPoint]) -> BTreeMap<Metric, f64> {
    let max = |f: &dyn Fn(&StaticPoint, &StaticPoint) -> f64| {
        a.iter()
            .zip(b)
            .fold(0.0f64, |acc, (x, y)| acc.max(f(x, y).abs()))
    };
    BTreeMap::from([
        (Metric::R1Max, max(&|x, y| x.r1 - y.r1)),
        (Metric::R2Max, max(&|x, y| x.r2 - y.r2)),
        (Metric::HeightMax, max(&|x, y| x.height - y.height)),
        (Metric::BetaMax, max(&|x, y| x.beta - y.beta)),
        (
            Metric::LoadRelativeMax,
            max(&|x, y| {
                ((x.load1 - y.load1) / y.load1)
                    .abs()
                    .max(((x.load2 - y.load2) / y.load2).abs())
            }),
        ),
    ])
}

/// Whether a trajectory diverged.
pub fn diverged(t: &Trajectory) -> bool {
    matches!(t.outcome, Outcome::Diverged { .. })
}
