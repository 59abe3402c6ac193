//! The assumption ledger: derived's heading change over the multibody's,
//! split exactly into one factor per simplification of the thesis.
//!
//! Over the multibody's whole foot cycles (the `heading_rate_relative`
//! window), Θ_X = Σ κ_X(t)·Δφ_mb(t) is the heading the multibody's roll
//! would give under steering law κ_X, and the chain
//!
//! Θ_der/Θ_mb = (Θ_der/Θ_lin)·(Θ_lin/Θ_1,0)·(Θ_1,0/Θ_1,γ)·(Θ_1,γ/Θ_2,γ)·(Θ_2,γ/Θ_meas)·(Θ_meas/Θ_mb)
//!
//! telescopes, each factor replacing one model-side assumption by the
//! multibody's truth: κ_lin derived's linear radii at d(t) (ch. 3), κ_1,0
//! eq. 3.1–3.5 on one foot at γ = 0, κ_1,γ at the multibody's γ(t)
//! (Figs. 3.3–3.5), κ_2,γ on the two feet the multibody stands on (§4.1's
//! disk has one contact), κ_meas the cone on the multibody's measured radii
//! (quasi-static radii), and Θ_mb the heading it actually turned (§5.2.2's
//! kinematic steering, no slip). Θ_der over Θ_lin compares derived's own
//! roll with the multibody's through derived's κ: the disk-pendulum's pace
//! against the walk. Its share of the error is ln f / ln(Θ_der/Θ_mb).

use crate::metrics::{whole_cycles, Spread};
use crate::reduced::kinetostatic::{Kinetostatic, Linear, Stance};
use crate::state::State;
use serde::{Deserialize, Serialize};

/// A thesis simplification the ledger measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Assumption {
    /// The disk-pendulum's roll: one vertical disk with lumped masses, no
    /// feet, paced by the pendulum (§4.1).
    DiskRoll,
    /// Radii linear in d, r1,2 = c2 ± c1·d (ch. 3).
    LinearRadii,
    /// γ's effect on the radii negligible (ch. 3, Figs. 3.3–3.5).
    GammaNegligible,
    /// One contact per wheel, a disk, not a stance on two feet (§4.1).
    OneContact,
    /// The radii follow the load quasi-statically: no spring dynamics, no
    /// friction in the scissors (§4.1).
    QuasiStaticRadii,
    /// The steering follows kinematically, θ̇ = κ·φ̇, with no slip or skid (§5.2.2).
    KinematicSteering,
}

impl Assumption {
    /// In the chain's order, from derived's side to the multibody's.
    pub const ALL: [Assumption; 6] = [
        Assumption::DiskRoll,
        Assumption::LinearRadii,
        Assumption::GammaNegligible,
        Assumption::OneContact,
        Assumption::QuasiStaticRadii,
        Assumption::KinematicSteering,
    ];

    /// The ledger's wording and the thesis section.
    pub fn describe(self) -> (&'static str, &'static str) {
        match self {
            Assumption::DiskRoll => (
                "one rolling disk with a pendulum paces the roll (no feet, masses lumped)",
                "§4.1",
            ),
            Assumption::LinearRadii => ("radii linear in d, r1,2 = c2 ± c1·d", "ch. 3"),
            Assumption::GammaNegligible => (
                "γ's effect on the radii negligible",
                "ch. 3, Figs. 3.3–3.5",
            ),
            Assumption::OneContact => (
                "one contact per wheel (a disk, not two feet at ±π/N)",
                "§4.1",
            ),
            Assumption::QuasiStaticRadii => (
                "radii follow the load quasi-statically (no spring dynamics, frictionless scissors)",
                "§4.1",
            ),
            Assumption::KinematicSteering => (
                "kinematic steering θ̇ = κ·φ̇ on the radii, no slip or skid",
                "§5.2.2",
            ),
        }
    }
}

/// Each factor of one run (model side over multibody side), or over an
/// ensemble's phases.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ledger {
    /// Θ_der/Θ_mb: derived's heading over the multibody's in the window.
    pub total: Spread,
    /// One factor per assumption, in [`Assumption::ALL`]'s order.
    pub factors: Vec<(Assumption, Spread)>,
}

impl Ledger {
    /// Assumption `a`'s share of derived's error, ln f / ln F at the means.
    pub fn share(&self, a: Assumption) -> f64 {
        let f = self.factor(a).map_or(f64::NAN, |s| s.mean);
        f.ln() / self.total.mean.ln()
    }

    /// Assumption `a`'s factor.
    pub fn factor(&self, a: Assumption) -> Option<Spread> {
        self.factors.iter().find(|(b, _)| *b == a).map(|(_, s)| *s)
    }

    /// The ledger of an ensemble: each factor's spread over the phases'.
    pub fn over(phases: &[[f64; 7]]) -> Option<Self> {
        if phases.is_empty() {
            return None;
        }
        let column = |i: usize| Spread::of(&phases.iter().map(|p| p[i]).collect::<Vec<_>>());
        Some(Self {
            total: column(0),
            factors: Assumption::ALL
                .iter()
                .enumerate()
                .map(|(i, a)| (*a, column(i + 1)))
                .collect(),
        })
    }
}

/// The cone's heading per wheel radian on radii r1, r2: sin β, tan β = (r1 − r2)/ls.
fn cone(r1: f64, r2: f64, ls: f64) -> f64 {
    ((r1 - r2) / ls).atan().sin()
}

/// One run's chain: [F, f_DiskRoll, f_LinearRadii, f_GammaNegligible,
/// f_OneContact, f_QuasiStaticRadii, f_KinematicSteering] of `derived`
/// against `multibody` (aligned samples), over the multibody's whole foot
/// cycles of a wheel of `feet` feet of `foot_radius`; None without a whole
/// cycle, a turn, or an equilibrium.
pub fn chain(
    derived: &[State],
    multibody: &[State],
    kinetostatic: &Kinetostatic,
    linear: &Linear,
    (feet, foot_radius): (u32, f64),
) -> Option<[f64; 7]> {
    let n = derived.len().min(multibody.len());
    let (i0, i1, cycles) = whole_cycles(&multibody[..n], 0.0, feet);
    if cycles == 0 {
        return None;
    }
    let ls = kinetostatic.ls;
    let two_feet = Stance::TwoFeet { feet, foot_radius };
    // Σ κ(t)·Δφ over the window, κ at each interval's start.
    let mut theta = [0.0f64; 5]; // lin, one foot γ = 0, one foot γ, two feet γ, measured
    for w in multibody[i0..=i1].windows(2) {
        let (s, dphi) = (&w[0], w[1].phi - w[0].phi);
        let (r1, r2) = linear.radii(s.d);
        let one_0 = kinetostatic.solve(s.d, 0.0, Stance::OneFoot).ok()?;
        let one_g = kinetostatic.solve(s.d, s.gamma, Stance::OneFoot).ok()?;
        let two_g = kinetostatic.solve(s.d, s.gamma, two_feet).ok()?;
        let kappa = [
            cone(r1, r2, ls),
            cone(one_0.r1, one_0.r2, ls),
            cone(one_g.r1, one_g.r2, ls),
            cone(two_g.r1, two_g.r2, ls),
            cone(s.r1, s.r2, ls),
        ];
        for (t, k) in theta.iter_mut().zip(kappa) {
            *t += k * dphi;
        }
    }
    let turned = |s: &[State]| s[i1].theta - s[i0].theta;
    let (der, mb) = (turned(derived), turned(multibody));
    if mb.abs() < 1e-3 || theta.iter().any(|t| t.abs() < 1e-9) {
        return None;
    }
    let [lin, one_0, one_g, two_g, meas] = theta;
    Some([
        der / mb,
        der / lin,
        lin / one_0,
        one_0 / one_g,
        one_g / two_g,
        two_g / meas,
        meas / mb,
    ])
}

/// The assumption ledger of a job whose carriage holds d ≠ 0 and that runs
/// `derived` beside the multibody, over its phases.
pub(super) fn of_job(
    robot: &crate::robot::Robot,
    spec: &crate::scenario::DynamicSpec,
    members: &[Vec<crate::run::Trajectory>],
) -> Option<Ledger> {
    spec.held_d().filter(|d| *d != 0.0)?;
    let d = &robot.description;
    let kinetostatic = Kinetostatic::from_description(d, robot.g);
    let linear = kinetostatic.linear(crate::reduced::Variant::Derived).ok()?;
    let derived = crate::scenario::RunId::Reduced {
        variant: crate::reduced::Variant::Derived,
        perfect: false,
    };
    let chains: Vec<[f64; 7]> = members
        .iter()
        .filter_map(|m| {
            let run = |id: crate::scenario::RunId| m.iter().find(|t| t.run == id);
            let (mb, der) = (run(crate::scenario::RunId::Multibody)?, run(derived)?);
            let wheel = (d.feet, d.foot_radius);
            chain(&der.samples, &mb.samples, &kinetostatic, &linear, wheel)
        })
        .collect();
    Ledger::over(&chains)
}

/// The ledger as the findings open with it: at the thesis' operating point,
/// over the constant-d runs, and at a validity boundary's far probe.
#[derive(Debug, Clone, Serialize)]
pub struct LedgerFinding {
    /// The operating point's job and its ledger (fig-4.2a's).
    pub operating_point: Option<(String, Ledger)>,
    /// Every job with a ledger, for where each assumption holds.
    pub runs: Vec<(String, Ledger)>,
    /// A boundary's far probe: (scenario, axis value text, ledger).
    pub edge: Option<(String, String, Ledger)>,
}

/// The job the ledger's first column reads: the thesis' own drive.
pub const OPERATING_POINT: &str = "fig-4.2a";

/// How close to 1 a factor must be for its assumption to count as holding.
pub const HOLDS: f64 = 0.05;

/// The ledger finding of a run's records, with `edge` the ledger at a
/// boundary's far probe ([`LedgerFinding::edge`]).
pub fn finding(
    records: &[super::JobRecord],
    edge: Option<(String, String, Ledger)>,
) -> LedgerFinding {
    let runs: Vec<(String, Ledger)> = records
        .iter()
        .filter_map(|r| Some((r.report.name.clone(), r.report.ledger.clone()?)))
        .collect();
    let operating_point = runs.iter().find(|(n, _)| n == OPERATING_POINT).cloned();
    LedgerFinding {
        operating_point,
        runs,
        edge,
    }
}

/// What breaks an assumption, and the indicator that shows it.
fn breaks(a: Assumption) -> &'static str {
    match a {
        Assumption::DiskRoll => "the walk from foot to foot (the shaft stands while the pendulum rises, then falls a foot); on too few feet the robot cannot tip over the next (`stall`); at speed the large wheel leaves the ground (`airborne`)",
        Assumption::LinearRadii => "the radii's curvature in d at full travel (eq. 3.1–3.5 against their tangent at d = 0); no indicator: kinetostatic",
        Assumption::GammaNegligible => "the pendulum's swing: `gamma`",
        Assumption::OneContact => "the stance on two feet at ±π/N, which few feet widen",
        Assumption::QuasiStaticRadii => "feet landing faster than the springs bounce (`landing`) and scissors jammed by friction at rest (DESIGN.md)",
        Assumption::KinematicSteering => "skid and the shaft's rocking as it tips over a foot: `skid`",
    }
}

fn factor_text(l: &Ledger, a: Assumption) -> String {
    let Some(f) = l.factor(a) else {
        return "–".into();
    };
    let share = l.share(a);
    let pct = |x: f64| format!("{:+.2} %", 100.0 * (x - 1.0));
    format!(
        "{} ± {:.1} ({} … {}); {:.0} % of the error",
        pct(f.mean),
        100.0 * f.standard_error,
        pct(f.min),
        pct(f.max),
        100.0 * share
    )
}

/// Where an assumption holds: in how many runs its factor is within
/// [`HOLDS`] of 1, and the run where it is farthest.
fn holds_text(runs: &[(String, Ledger)], a: Assumption) -> String {
    let off = |l: &Ledger| l.factor(a).map_or(f64::NAN, |f| (f.mean - 1.0).abs());
    let within = runs.iter().filter(|(_, l)| off(l) <= HOLDS).count();
    let worst = runs
        .iter()
        .filter(|(_, l)| off(l).is_finite())
        .max_by(|x, y| off(&x.1).total_cmp(&off(&y.1)));
    match worst {
        Some((name, l)) => format!(
            "within {:.0} % in {within} of {} runs; farthest {name}: {:+.1} %",
            100.0 * HOLDS,
            runs.len(),
            100.0 * (l.factor(a).map_or(f64::NAN, |f| f.mean) - 1.0)
        ),
        None => "–".into(),
    }
}

/// The findings' opening table.
pub fn markdown(md: &mut String, f: &LedgerFinding) {
    use std::fmt::Write as _;
    let Some((op, at_op)) = &f.operating_point else {
        return;
    };
    let _ = writeln!(md, "### The assumption ledger\n");
    let _ = writeln!(
        md,
        "derived's heading change over the multibody's, split exactly into one factor per simplification (`src/validate/ledger.rs`: each factor swaps one model-side assumption for the multibody's truth over the same roll; their product is the whole ratio, and a share is ln f / ln F). At {op} (`monodrive validate --scenarios {op}`) derived turns {:+.1} % ± {:.1} against the multibody over {} start phases. A factor above 0 % is the assumption making derived turn more.\n",
        100.0 * (at_op.total.mean - 1.0),
        100.0 * at_op.total.standard_error,
        at_op.total.phases,
    );
    let edge_header =
        f.edge
            .as_ref()
            .map_or("at the validity boundary".to_string(), |(s, at, l)| {
                format!(
                    "at the boundary ({s}, {at}: derived {:+.1} %)",
                    100.0 * (l.total.mean - 1.0)
                )
            });
    let header = [
        "assumption",
        "thesis",
        &format!("at the operating point ({op})"),
        "where it holds (constant-d runs of this report)",
        &edge_header,
        "what breaks it",
    ];
    let rows = Assumption::ALL.iter().map(|&a| {
        let (text, section) = a.describe();
        vec![
            text.to_string(),
            section.to_string(),
            factor_text(at_op, a),
            holds_text(&f.runs, a),
            f.edge
                .as_ref()
                .map_or("–".into(), |(_, _, l)| factor_text(l, a)),
            breaks(a).to_string(),
        ]
    });
    super::format::table(md, &header, rows);
    let _ = writeln!(md, "![the assumption ledger](plots/{LEDGER_CHART})\n");
}

/// The ledger's bar chart's file name.
pub const LEDGER_CHART: &str = "ledger.svg";

impl LedgerFinding {
    /// Each assumption's factor − 1 at the operating point and at the edge, for the chart.
    pub fn bars(&self) -> Vec<(String, f64, Option<f64>)> {
        let Some((_, op)) = &self.operating_point else {
            return Vec::new();
        };
        Assumption::ALL
            .iter()
            .map(|&a| {
                let off = |l: &Ledger| l.factor(a).map_or(f64::NAN, |f| f.mean - 1.0);
                (
                    a.describe().0.to_string(),
                    off(op),
                    self.edge.as_ref().map(|e| off(&e.2)),
                )
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;
    use crate::reduced::Variant;
    use crate::robot::Robot;

    /// A multibody that stands on two feet with the statics' radii and
    /// steers exactly as the cone on them, and a derived that rolls the same
    /// φ(t) on its linear radii: the chain must put derived's whole error in
    /// the radii's two factors (linear, one contact) and multiply to it.
    #[test]
    fn the_factors_multiply_to_the_whole_and_each_isolates_its_assumption() {
        let p = Params::default();
        let robot = Robot::new(&p).unwrap();
        let k = Kinetostatic::from_description(&robot.description, p.g);
        let linear = k.linear(Variant::Derived).unwrap();
        let d = 0.3;
        let two = Stance::TwoFeet {
            feet: p.feet,
            foot_radius: p.foot_radius,
        };
        let statics = k.solve(d, 0.0, two).unwrap();
        let (r1, r2) = linear.radii(d);
        let (kappa_mb, kappa_der) = (cone(statics.r1, statics.r2, p.ls), cone(r1, r2, p.ls));
        let sample = |i: usize, kappa: f64| {
            let phi = 0.01 * i as f64;
            State {
                t: 0.01 * i as f64,
                phi,
                theta: kappa * phi,
                d,
                r1: statics.r1,
                r2: statics.r2,
                ..State::default()
            }
        };
        let mb: Vec<State> = (0..1000).map(|i| sample(i, kappa_mb)).collect();
        let der: Vec<State> = (0..1000).map(|i| sample(i, kappa_der)).collect();
        let f = chain(&der, &mb, &k, &linear, (p.feet, p.foot_radius)).unwrap();
        let product: f64 = f[1..].iter().product();
        assert!((product / f[0] - 1.0).abs() < 1e-12, "{f:?}");
        for (i, name) in [
            (1, "disk roll"),
            (3, "gamma"),
            (5, "radii"),
            (6, "steering"),
        ] {
            assert!((f[i] - 1.0).abs() < 1e-12, "{name}: {}", f[i]);
        }
        assert!(
            (f[2] * f[4] / (kappa_der / kappa_mb) - 1.0).abs() < 1e-12,
            "{f:?}"
        );
        assert!((f[0] - kappa_der / kappa_mb).abs() < 1e-9 && f[0] > 1.0);
    }
}
