//! What serde cannot check in a scenario: one kind, finite positive times,
//! carriage positions within the travel, known runs, tolerances that fit the
//! kind, and the caps on its size.

use super::{CarriageSpec, Comparison, DynamicSpec, Metric, RunId, Scenario, StaticSpec, THESIS};
use crate::control::AlphaProfile;
use crate::motion::Command;
use crate::multibody::{Field, Settings};
use crate::planning::Transitions;
use std::fmt;

impl Scenario {
    /// The travel of the robot's carriage: its URDF's `carriage_slide` limit
    /// when it names one (whose `[robot]` may then set only `g`), else `[robot]`'s.
    fn carriage_travel(&self, file: &str) -> Result<f64, CheckError> {
        if self.urdf.is_none() && self.balance_inertia {
            return bad(
                "balance_inertia",
                "a `urdf` beside it: the generated robot's inertias are exact",
            );
        }
        if self.urdf.is_none() {
            return Ok(self.robot.carriage_travel);
        }
        let defaults = crate::params::Params {
            g: self.robot.g,
            ..Default::default()
        };
        if self.robot != defaults {
            return Err(CheckError {
                field: "robot".into(),
                expected: "no parameters but g beside `urdf`: the URDF is the robot".into(),
            });
        }
        let robot = self.robot(file).map_err(|e| CheckError {
            field: "urdf".into(),
            expected: format!("a monodrive URDF ({e})"),
        })?;
        Ok(robot.description.carriage_travel)
    }

    /// Checks what serde cannot: exactly one of `kinetostatic`/`dynamic`,
    /// finite positive times, carriage positions within the travel, known
    /// run names, tolerances that fit the kind, commands that end.
    pub(super) fn check(&self, file: &str) -> Result<(), CheckError> {
        if self.name.is_empty() || self.name.contains(char::is_whitespace) {
            return bad("name", "a non-empty name without spaces");
        }
        self.robot.validate().map_err(|e| CheckError {
            field: "robot".into(),
            expected: e.to_string(),
        })?;
        let kinetostatic = self.check_tables(file)?;
        self.check_runs_fit_the_carriage()?;
        for (i, c) in self.compare.iter().enumerate() {
            self.check_claim(i, c, kinetostatic)?;
        }
        Ok(())
    }

    /// Exactly one of `[kinetostatic]` and `[dynamic]`, checked; whether it
    /// is the kinetostatic one.
    fn check_tables(&self, file: &str) -> Result<bool, CheckError> {
        let travel = self.carriage_travel(file)?;
        Ok(match (&self.kinetostatic, &self.dynamic) {
            (Some(s), None) => {
                check_kinetostatic(s, travel, Caps::of(self.allow_large)).map_err(
                    |(field, expected)| CheckError {
                        field: format!("kinetostatic.{field}"),
                        expected,
                    },
                )?;
                true
            }
            (None, Some(s)) => {
                check_dynamic(s, travel, Caps::of(self.allow_large)).map_err(
                    |(field, expected)| CheckError {
                        field: format!("dynamic.{field}"),
                        expected,
                    },
                )?;
                false
            }
            _ => {
                return bad(
                    "kinetostatic/dynamic",
                    "exactly one of [kinetostatic] and [dynamic]",
                )
            }
        })
    }

    /// At least one claim; a multibody run on a carriage that can move as
    /// asked, a tracking run on a path.
    fn check_runs_fit_the_carriage(&self) -> Result<(), CheckError> {
        if self.compare.is_empty() {
            return bad("compare", "at least one [[compare]] table");
        }
        let perfect_steps = matches!(
            self.dynamic.as_ref().map(|d| &d.carriage),
            Some(CarriageSpec::Steps {
                transitions: Transitions::Perfect,
                ..
            })
        );
        if perfect_steps
            && self
                .compare
                .iter()
                .any(|c| RunId::names_multibody(&c.model) || RunId::names_multibody(&c.against))
        {
            return bad(
                "dynamic.carriage.transitions",
                "\"real\" when the multibody runs: the multibody's carriage cannot jump (compare `derived/perfect` against `derived` instead)",
            );
        }
        let tracks = self
            .compare
            .iter()
            .any(|c| c.model.ends_with("/tracking") || c.against.ends_with("/tracking"));
        let has_path = matches!(
            self.dynamic.as_ref().map(|d| &d.carriage),
            Some(CarriageSpec::Commands { .. } | CarriageSpec::Goal { .. })
        );
        if tracks && !has_path {
            return bad(
                "dynamic.carriage.kind",
                "\"commands\" or \"goal\" for a `…/tracking` run: it tracks their path",
            );
        }
        Ok(())
    }

    /// A claim against `tipping`: a multibody engine's run on a held
    /// carriage, judged on `tip_gamma_relative` alone (and that metric on no
    /// other claim).
    fn check_tipping_claim(
        &self,
        field: &dyn Fn(&str) -> String,
        c: &Comparison,
    ) -> Result<(), CheckError> {
        let tipping = c.against == super::run_id::TIPPING;
        let only = c.tolerances.keys().all(|m| *m == Metric::TipGammaRelative);
        let any = c.tolerances.contains_key(&Metric::TipGammaRelative);
        if tipping && !only {
            return bad(
                &field("tolerances"),
                "tip_gamma_relative only, against `tipping`",
            );
        }
        if !tipping && any {
            return bad(&field("against"), "tipping, for tip_gamma_relative");
        }
        if tipping && !(c.model == RunId::Multibody.name() || c.model == super::run_id::MUJOCO) {
            return bad(
                &field("model"),
                "multibody or mujoco against `tipping`: the law reads the run's measured stance",
            );
        }
        let held = self
            .dynamic
            .as_ref()
            .is_some_and(|d| matches!(d.carriage, CarriageSpec::Hold { .. }));
        if tipping && !held {
            return bad(
                "dynamic.carriage.kind",
                "\"hold\" for a claim against `tipping`: its law reads where the carriage stands",
            );
        }
        Ok(())
    }

    /// Claim `i` (`[[compare]]` number i + 1): run names that exist for the
    /// scenario's kind, tolerances of its kind's metrics.
    fn check_claim(&self, i: usize, c: &Comparison, kinetostatic: bool) -> Result<(), CheckError> {
        let field = |f: &str| format!("compare[{}].{f}", i + 1);
        let names = if kinetostatic {
            "multibody, exact, two_feet, as_printed, derived, or thesis"
        } else {
            "multibody, multibody/V, V, V/perfect, multibody/tracking, V/tracking, mujoco, rimless or tipping, with V one of as_printed, derived, calibrated"
        };
        let thesis = kinetostatic && c.model == THESIS;
        if !thesis && RunId::parse(&c.model, kinetostatic).is_none() {
            return bad(&field("model"), names);
        }
        if !thesis && RunId::parse(&c.against, kinetostatic).is_none() {
            return bad(&field("against"), names);
        }
        if !thesis && c.model == c.against {
            return bad(&field("against"), "a run other than `model`");
        }
        if c.tolerances.is_empty() {
            return bad(&field("tolerances"), "at least one metric bound");
        }
        self.check_tipping_claim(&field, c)?;
        let sloped = self.dynamic.as_ref().is_some_and(|d| d.slope != 0.0);
        let reduced = [&c.model, &c.against]
            .into_iter()
            .filter_map(|n| RunId::parse(n, kinetostatic))
            .find(|r| matches!(r, RunId::Reduced { .. } | RunId::Tracking(Some(_))));
        if let Some(r) = reduced.filter(|_| sloped) {
            return bad(
                "dynamic.slope",
                &format!("0 (level ground) with a claim on {r}: the reduced models know no slope"),
            );
        }
        let dense = self
            .dynamic
            .as_ref()
            .is_some_and(|d| d.log_rate >= MIN_LANDING_LOG_RATE);
        for (m, &v) in &c.tolerances {
            if m.is_static() != kinetostatic || (thesis != (*m == Metric::ThesisRangeMax)) {
                let expected = if thesis {
                    "thesis_range_max only (a `thesis` comparison)".to_string()
                } else if kinetostatic {
                    "a kinetostatic metric (r1_max, r2_max, height_max, beta_max, load_relative_max)".to_string()
                } else {
                    "a trajectory metric (position_*, heading_*, speed_relative, landing_ratio_relative, landing_rate_relative, tip_gamma_relative, goal_miss, goal_heading, phi_rms, gamma_rms, r1_rms, r2_rms, path_length_relative, turning_radius_relative)".to_string()
                };
                return bad(&field(&format!("tolerances.{}", m.name())), &expected);
            }
            if !(v.is_finite() && v >= 0.0) {
                return bad(
                    &field(&format!("tolerances.{}", m.name())),
                    "a finite bound ≥ 0",
                );
            }
            if m.reads_landings() && !dense {
                return bad(
                    "dynamic.log_rate",
                    &format!("at least {MIN_LANDING_LOG_RATE} samples/s for {} (each landing's rates are fitted over a few milliseconds)", m.name()),
                );
            }
        }
        if thesis
            && self
                .kinetostatic
                .as_ref()
                .is_some_and(|s| s.reference.is_empty())
        {
            return bad(
                "kinetostatic.reference",
                "thesis ranges for a `thesis` comparison",
            );
        }
        Ok(())
    }
}

/// A refusal of `field`, with what was `expected`.
fn bad<T>(field: &str, expected: &str) -> Result<T, CheckError> {
    Err(CheckError {
        field: field.to_string(),
        expected: expected.to_string(),
    })
}

/// The sparsest sampling the landing metrics read \[samples/s\].
pub(crate) const MIN_LANDING_LOG_RATE: f64 = 500.0;

/// The fastest α_d ramp a scenario may ask for \[rad/s\].
const MAX_ALPHA_RATE: f64 = 1000.0;

/// How large a scenario may be: its longest run or hold \[s\] (chapter 5's
/// longest plan is 150 s), its most kinetostatic points, and its most steps
/// ([`Settings::MAX_STEPS`]); 100 times that with `allow_large = true`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Caps {
    duration: f64,
    points: usize,
    steps: f64,
    pub(super) cells: usize,
}

impl Caps {
    pub(super) fn of(allow_large: bool) -> Self {
        let scale = if allow_large { 100 } else { 1 };
        Self {
            duration: 3600.0 * scale as f64,
            points: 10_000 * scale,
            steps: Settings::max_steps(allow_large),
            cells: 1000 * scale,
        }
    }
}

/// A `[kinetostatic]` table's checks; the field is relative to it.
fn check_kinetostatic(
    s: &StaticSpec,
    travel: f64,
    caps: Caps,
) -> Result<(), (&'static str, String)> {
    let within = |d: f64| within_travel(d, travel);
    if s.d.is_empty() || !s.d.iter().all(|&d| within(d)) {
        return Err(("d", travel_expected(travel)));
    }
    if s.gamma.is_empty() || !s.gamma.iter().all(|g| g.is_finite()) {
        return Err(("gamma", "a non-empty list of finite angles [rad]".into()));
    }
    if s.d.len() * s.gamma.len() > caps.points {
        return Err((
            "gamma",
            format!(
                "at most {} (d, gamma) points in all (allow_large = true or --allow-large lifts the cap)",
                caps.points
            ),
        ));
    }
    if !(positive(s.hold) && s.hold <= caps.duration) {
        return Err((
            "hold",
            format!(
                "a finite time > 0 and ≤ {} s (allow_large = true or --allow-large lifts the cap)",
                caps.duration
            ),
        ));
    }
    // Every point holds for `hold`: the steps in all are points × hold / dt.
    let held = (s.d.len() * s.gamma.len()) as f64 * s.hold;
    if let Err((field, expected)) = s.settings().check(held, caps.steps) {
        return Err(match field {
            Field::Duration => (
                "hold",
                format!("{expected} in all, points × hold (allow_large = true or --allow-large lifts the cap)"),
            ),
            _ => (field.scenario_name(), expected),
        });
    }
    let [lo, hi] = s.gamma_range;
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(("gamma_range", "[low, high] with low < high [rad]".into()));
    }
    for r in &s.reference {
        if r.d.is_empty() || !r.d.iter().all(|&d| within(d)) {
            return Err(("reference.d", travel_expected(travel)));
        }
        if !(r.min.is_finite() && r.max.is_finite() && r.min <= r.max) {
            return Err(("reference", "finite min ≤ max".into()));
        }
    }
    Ok(())
}

/// A `[dynamic]` table's checks; the field is relative to it.
fn check_dynamic(s: &DynamicSpec, travel: f64, caps: Caps) -> Result<(), (&'static str, String)> {
    check_timing(s, caps)?;
    check_drive(s)?;
    check_carriage(&s.carriage, travel)
}

/// The run's length, steps, phases, push and log rate.
fn check_timing(s: &DynamicSpec, caps: Caps) -> Result<(), (&'static str, String)> {
    if !(positive(s.duration) && s.duration <= caps.duration) {
        return Err((
            "duration",
            format!(
                "a finite time > 0 and ≤ {} s (allow_large = true or --allow-large lifts the cap)",
                caps.duration
            ),
        ));
    }
    if let Some(m) = s.multibody_duration {
        if !(positive(m) && m <= s.duration) {
            return Err((
                "multibody_duration",
                format!("a time in (0, duration = {}] s", s.duration),
            ));
        }
    }
    if let Err((field, expected)) = s.settings().check(s.duration, caps.steps) {
        let lifts = "(allow_large = true or --allow-large lifts the cap)";
        return Err(match field {
            Field::Duration => (field.scenario_name(), format!("{expected} {lifts}")),
            _ => (field.scenario_name(), expected),
        });
    }
    if !(1..=64).contains(&s.phases) {
        return Err(("phases", "a whole number in 1..=64".into()));
    }
    let ramps = matches!(s.alpha, AlphaProfile::Ramp { rate, .. } if rate != 0.0);
    if s.phases > 1 && !ramps {
        return Err((
            "phases",
            "1 unless alpha is a ramp of non-zero rate (a phase shifts the ramp's start by part of a foot pitch's time)".into(),
        ));
    }
    if let Some(p) = s.push {
        if !(p.at.is_finite() && p.at >= 0.0 && p.at < s.duration) {
            return Err((
                "push.at",
                format!("a time in [0, duration = {}) s", s.duration),
            ));
        }
        if !positive(p.duration) {
            return Err(("push.duration", "a finite time > 0 [s]".into()));
        }
        if !(p.torque.is_finite() && p.torque.abs() <= 100.0) {
            return Err(("push.torque", "a finite torque within ±100 N·m".into()));
        }
    }
    if !(positive(s.log_rate) && s.log_rate * s.dt <= 1.0 + 1e-12) {
        return Err((
            "log_rate",
            format!("a rate in (0, 1/dt = {}] Hz", 1.0 / s.dt),
        ));
    }
    let steps = 1.0 / (s.log_rate * s.dt);
    if (steps - steps.round()).abs() > 1e-9 {
        return Err((
            "log_rate",
            format!("1/(log_rate·dt) a whole number of steps (dt = {})", s.dt),
        ));
    }
    Ok(())
}

/// The start pose, the motor law and α_d(t).
fn check_drive(s: &DynamicSpec) -> Result<(), (&'static str, String)> {
    if !(s.start.x.is_finite() && s.start.y.is_finite() && s.start.theta.is_finite()) {
        return Err(("start", "a pose of finite numbers".into()));
    }
    if s.law.w().is_some_and(|w| !positive(w)) {
        return Err(("law.w", "a finite gain > 0 [rad/s]".into()));
    }
    match &s.alpha {
        AlphaProfile::Ramp { rate, start } => {
            if !(rate.abs() <= MAX_ALPHA_RATE && start.is_finite()) {
                return Err((
                    "alpha",
                    format!("a finite start and a rate within ±{MAX_ALPHA_RATE} rad/s"),
                ));
            }
        }
        AlphaProfile::Constant { value } => {
            if !value.is_finite() {
                return Err(("alpha.value", "a finite angle [rad]".into()));
            }
        }
        AlphaProfile::Piecewise { points } => {
            if points.is_empty() || !increasing(points) {
                return Err((
                    "alpha.points",
                    "[t, alpha] pairs, finite, with increasing t".into(),
                ));
            }
        }
    }
    Ok(())
}

/// The carriage's plan: held, stepped, commanded or a goal, within `travel`.
fn check_carriage(carriage: &CarriageSpec, travel: f64) -> Result<(), (&'static str, String)> {
    let within = |d: f64| within_travel(d, travel);
    let travel_text = || travel_expected(travel);
    match carriage {
        CarriageSpec::Hold { d } => {
            if !within(*d) {
                return Err(("carriage.d", travel_text()));
            }
        }
        CarriageSpec::Steps { points, .. } => {
            if points.is_empty() || !increasing(points) || points.iter().any(|p| p.0 < 0.0) {
                return Err((
                    "carriage.points",
                    "[t, d] pairs with increasing t ≥ 0".into(),
                ));
            }
            if !points.iter().all(|p| within(p.1)) {
                return Err(("carriage.points", travel_text()));
            }
        }
        CarriageSpec::Commands { commands, .. } => {
            if commands.is_empty() {
                return Err(("carriage.commands", "at least one command".into()));
            }
            for c in commands {
                let ok = match *c {
                    Command::Turn { angle } => angle.is_finite() && angle != 0.0,
                    Command::Straight { length } => length.is_finite() && length > 0.0,
                };
                if !ok {
                    return Err((
                        "carriage.commands",
                        "turns by a finite non-zero angle and straights of finite length > 0 (others never end)".into(),
                    ));
                }
            }
        }
        CarriageSpec::Goal { to, .. } => {
            if !(to.x.is_finite() && to.y.is_finite() && to.theta.is_finite()) {
                return Err(("carriage.to", "a pose of finite numbers".into()));
            }
        }
    }
    Ok(())
}

fn positive(x: f64) -> bool {
    x.is_finite() && x > 0.0
}

fn within_travel(d: f64, travel: f64) -> bool {
    d.is_finite() && d.abs() <= travel + 1e-12
}

fn travel_expected(travel: f64) -> String {
    format!("carriage positions within ±{travel} m (robot.carriage_travel)")
}

fn increasing(points: &[(f64, f64)]) -> bool {
    points.iter().all(|p| p.0.is_finite() && p.1.is_finite())
        && points.windows(2).all(|w| w[1].0 > w[0].0)
}

/// A value the schema allows but the harness cannot run.
#[derive(Debug)]
pub(super) struct CheckError {
    field: String,
    expected: String,
}

impl fmt::Display for CheckError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "field `{}`: expected {}", self.field, self.expected)
    }
}
