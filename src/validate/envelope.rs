//! An envelope job: its scenario's first claim bisected along the
//! `[envelope]` axis ([`bisect`]), each probe a whole run of the scenario at
//! that value (an ensemble when it runs start phases), and the boundary
//! named by the first mechanism indicator to cross its limit there.

use super::bisect::Boundary;
use super::compare::{Judgement, Verdict};
use super::dynamic_job::{run_dynamic_job, JobRuns};
use super::JobReport;
use crate::error::Error;
use crate::multibody::{Indicators, Mechanism};
use crate::run::Progress;
use crate::scenario::{Expected, Job, RunId};
use serde::{Deserialize, Serialize};

/// One probe: the first claim's judgement there and the multibody's worst indicators.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ProbeReport {
    /// The axis value.
    pub x: f64,
    /// The first claim's judgement.
    pub judgement: Judgement,
    /// The multibody's indicators, worst over the phases.
    pub indicators: Option<Indicators>,
    /// The assumption ledger there.
    #[serde(default)]
    pub ledger: Option<super::ledger::Ledger>,
}

/// A mechanism's first crossing along the walk from the passing end.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Crossing {
    /// Which.
    pub mechanism: Mechanism,
    /// The first probe (in the walk's order) where its indicator is past its limit.
    pub at: f64,
    /// The indicator's value there.
    pub value: f64,
    /// Whether the claim still passes there: a limit crossed inside the
    /// envelope does not break the claim.
    pub inside: bool,
}

/// One side of an envelope: a walk from a passing value to one end of the range.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Side {
    /// Where the verdict changes.
    pub boundary: Boundary,
    /// Each mechanism's first crossing, in the walk's order.
    pub crossings: Vec<Crossing>,
}

/// How a boundary's mechanism was named.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Named {
    /// Newly past its limit at the edge's far probe.
    Past,
    /// Past its limit from the edge's near probe, the last that passes.
    JustBefore,
    /// Past no limit: the nearest to its limit at the far probe.
    Nearest,
}

/// What an envelope job found.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct EnvelopeReport {
    /// The axis.
    pub axis: String,
    /// One side walked from the passing end of the range, or two walked
    /// from a seed inside it (down first, then up).
    pub sides: Vec<Side>,
    /// Every probe, by increasing x.
    pub probes: Vec<ProbeReport>,
}

impl EnvelopeReport {
    /// What breaks the claim on `side`, read at the pass edge: the first
    /// mechanism past its limit at the far probe that was not at the near
    /// one ([`Named::Past`]); else the first that crossed at the near probe,
    /// the last that passes ([`Named::JustBefore`]); else the one nearest its
    /// limit at the far probe, if within half of it ([`Named::Nearest`]).
    pub fn cause(&self, side: &Side) -> Option<(Crossing, Named)> {
        let (near, far) = side.boundary.pass_edge?;
        let at = |x: f64| self.probe(x).and_then(|p| p.indicators);
        let (near_i, far_i) = (at(near)?, at(far)?);
        let open: Vec<Mechanism> = Mechanism::ALL
            .into_iter()
            .filter(|m| !m.crossed(&near_i))
            .collect();
        let crossing = |mechanism: Mechanism| Crossing {
            mechanism,
            at: far,
            value: mechanism.value(&far_i),
            inside: false,
        };
        if let Some(&m) = open.iter().find(|m| m.crossed(&far_i)) {
            return Some((crossing(m), Named::Past));
        }
        if let Some(c) = side.crossings.iter().find(|c| c.at == near) {
            return Some((*c, Named::JustBefore));
        }
        let nearness = |m: &Mechanism| m.value(&far_i) / m.indicator().1;
        open.into_iter()
            .filter(|m| nearness(m).is_finite() && nearness(m) >= 0.5)
            .max_by(|a, b| nearness(a).total_cmp(&nearness(b)))
            .map(|m| (crossing(m), Named::Nearest))
    }

    /// The probe at `x`.
    pub fn probe(&self, x: f64) -> Option<&ProbeReport> {
        self.probes.iter().find(|p| p.x == x)
    }
}

/// Each mechanism's first crossing along the boundary's walk.
fn crossings(boundary: &Boundary, probes: &[ProbeReport]) -> Vec<Crossing> {
    let mut found: Vec<Crossing> = Vec::new();
    for walked in &boundary.probes {
        let Some(p) = probes.iter().find(|p| p.x == walked.x) else {
            continue;
        };
        let Some(i) = p.indicators else { continue };
        for m in i.crossed() {
            if found.iter().all(|c| c.mechanism != m) {
                found.push(Crossing {
                    mechanism: m,
                    at: p.x,
                    value: m.value(&i),
                    inside: walked.verdict == Verdict::Pass,
                });
            }
        }
    }
    found
}

/// Runs the envelope of `job`: every probe of its bisections, the first
/// claim judged at each, and as the job's judgements the claim where each
/// walk starts (as the file expects) and at each far end of the range
/// (expected to FAIL). The runs returned are those of the first side's first
/// probe past the boundary, for the log and plots.
pub(super) fn run_envelope_job(
    job: &Job,
    report: &mut JobReport,
    progress: &dyn Progress,
) -> Result<JobRuns, Error> {
    let spec = job.scenario.envelope.clone().expect("an envelope job");
    let mut ran: Vec<(f64, JobRuns, JobReport)> = Vec::new();
    let mut probes: Vec<ProbeReport> = Vec::new();
    let most = spec.most_probes() as f64;
    let mut boundaries = Vec::new();
    for search in spec.searches() {
        let boundary = search.run(|x| {
            // The seed starts both sides: it runs once.
            if let Some(p) = probes.iter().find(|p| p.x == x) {
                return Ok(p.judgement.verdict);
            }
            let done = probes.len() as f64 / most;
            let part = |f: f64| progress.done(done + f / most);
            let (probe, runs, at) = run_probe(job, &spec.axis, x, report, &part)?;
            let verdict = probe.judgement.verdict;
            probes.push(probe);
            ran.push((x, runs, at));
            Ok::<_, Error>(verdict)
        })?;
        boundaries.push(boundary);
    }
    probes.sort_by(|a, b| a.x.total_cmp(&b.x));
    let first = &boundaries[0];
    let shown = first.pass_edge.map_or(first.end(), |(_, far)| far);
    let (_, runs, at) = ran
        .into_iter()
        .find(|(x, _, _)| *x == shown)
        .expect("the shown probe ran");
    report.runs = at.runs;
    report
        .judgements
        .extend(end_judgements(&spec.axis, &boundaries, &probes));
    let sides = boundaries
        .into_iter()
        .map(|boundary| Side {
            crossings: crossings(&boundary, &probes),
            boundary,
        })
        .collect();
    report.envelope = Some(EnvelopeReport {
        axis: spec.axis.clone(),
        sides,
        probes,
    });
    Ok(runs)
}

/// One probe: the scenario run with its envelope's axis at `x`, the first
/// claim judged and the multibody's indicators read.
fn run_probe(
    job: &Job,
    axis: &str,
    x: f64,
    report: &JobReport,
    progress: &dyn Progress,
) -> Result<(ProbeReport, JobRuns, JobReport), Error> {
    let bad = |message: String| Error::Toml {
        file: job.file.clone(),
        message,
    };
    let scenario = job.scenario.at_envelope(x, &job.file).map_err(bad)?;
    let at_probe = |e: Error| bad(format!("envelope at {axis} = {x}: {e}"));
    let robot = scenario.robot(&job.file).map_err(at_probe)?;
    let spec = scenario.dynamic.as_ref().expect("checked: dynamic");
    let mut at = report.clone();
    let (claims, ids) = (scenario.claims(), scenario.runs());
    let runs = run_dynamic_job(&robot, spec, &claims, &ids, &mut at, progress).map_err(at_probe)?;
    let indicators = at
        .runs
        .iter()
        .find(|r| r.run == RunId::Multibody.name())
        .and_then(|r| r.indicators);
    let probe = ProbeReport {
        x,
        judgement: at.judgements[0].clone(),
        indicators,
        ledger: at.ledger.clone(),
    };
    Ok((probe, runs, at))
}

/// The job's judgements: the claim where the walks start, as the file
/// expects it, then at each side's far end, expected to FAIL.
fn end_judgements(axis: &str, boundaries: &[Boundary], probes: &[ProbeReport]) -> Vec<Judgement> {
    let judged = |x: f64, expected: Option<Expected>| {
        let mut j = probes
            .iter()
            .find(|p| p.x == x)
            .expect("every end probed")
            .judgement
            .clone();
        if let Some(e) = expected {
            j.expected = e;
            j.why = format!("beyond the boundary: {}", j.why);
        }
        j.at = Some(format!("{axis} = {x}"));
        j
    };
    let start = boundaries[0].start();
    std::iter::once(judged(start, None))
        .chain(
            boundaries
                .iter()
                .map(|b| judged(b.end(), Some(Expected::Fail))),
        )
        .collect()
}

/// An envelope job's boundary as the findings state it.
#[derive(Debug, Clone, Serialize)]
pub struct BoundaryFinding {
    /// The job.
    pub scenario: String,
    /// The values the job fixes (its grid cell's coordinates).
    pub fixed: Vec<(String, f64)>,
    /// The claim bisected, `model vs against`, and its first bounded metric.
    pub claim: String,
    /// What was found.
    pub envelope: EnvelopeReport,
}

/// Every envelope job's boundary.
pub fn boundaries(records: &[super::JobRecord]) -> Vec<BoundaryFinding> {
    records
        .iter()
        .filter_map(|r| {
            let envelope = r.report.envelope.clone()?;
            let first = &envelope.probes.first()?.judgement;
            let metric = first.tolerances.keys().next()?;
            Some(BoundaryFinding {
                scenario: r.report.name.clone(),
                fixed: r.job.grid.clone(),
                claim: format!("{} vs {}, {}", first.model, first.against, metric.name()),
                envelope,
            })
        })
        .collect()
}

impl BoundaryFinding {
    /// The plot's file name.
    pub fn plot(&self) -> String {
        format!(
            "{}-envelope.svg",
            crate::scenario::file_stem(&self.scenario)
        )
    }

    /// The claim's first bounded metric at each probe: (x, mean, min, max), and its bound.
    pub(super) fn errors(&self) -> (Vec<(f64, f64, f64, f64)>, f64) {
        let mut bound = f64::NAN;
        let points = self
            .envelope
            .probes
            .iter()
            .filter_map(|p| {
                let (m, &b) = p.judgement.tolerances.iter().next()?;
                bound = b;
                let mean = *p.judgement.metrics.get(m)?;
                let (lo, hi) = p
                    .judgement
                    .spread
                    .get(m)
                    .map_or((mean, mean), |s| (s.min, s.max));
                Some((p.x, mean, lo, hi))
            })
            .collect();
        (points, bound)
    }
}

/// The findings' "Validity boundaries" table: per envelope, where the claim
/// holds, where it fails, the band between, and the mechanism at the edge.
pub fn markdown(md: &mut String, rows: &[BoundaryFinding]) {
    use std::fmt::Write as _;
    if rows.is_empty() {
        return;
    }
    let _ = writeln!(md, "### Validity boundaries (bisected)\n");
    let _ = writeln!(md, "Each claim bisected along one axis until the value where its verdict changes is bracketed to the envelope's resolution; the indicators at the two probes of the edge say what the multibody does there.\n");
    let header = [
        "scenario",
        "claim",
        "holds to",
        "fails from",
        "boundary",
        "indicators at the edge (near → far)",
        "mechanism",
    ];
    let table_rows = rows
        .iter()
        .flat_map(|r| r.envelope.sides.iter().map(move |side| row(r, side)));
    super::format::table(md, &header, table_rows);
    for r in rows {
        let _ = writeln!(md, "![{}](plots/{})\n", r.scenario, r.plot());
    }
}

/// Which way a side walks, when the envelope has two.
fn direction(e: &EnvelopeReport, b: &Boundary) -> &'static str {
    match (e.sides.len(), b.descending) {
        (1, _) => "",
        (_, true) => ", down from the seed",
        (_, false) => ", up from the seed",
    }
}

/// One row of the "Validity boundaries" table: one side of an envelope.
fn row(r: &BoundaryFinding, side: &Side) -> Vec<String> {
    let e = &r.envelope;
    let b = &side.boundary;
    let show = |v: Option<f64>| v.map_or("–".into(), super::format::number);
    let boundary = b.estimate().map_or_else(
        || {
            if b.probes.iter().all(|p| p.verdict == Verdict::Pass) {
                "holds over the whole range".to_string()
            } else {
                "fails at the start of the range".to_string()
            }
        },
        |(mid, half)| format!("{} ± {:.1} %", super::format::number(mid), 100.0 * half),
    );
    let edge = b.pass_edge.map_or("–".into(), |(near, far)| {
        let at = |x: f64| e.probe(x).and_then(|p| p.indicators);
        match (at(near), at(far)) {
            (Some(n), Some(f)) => Mechanism::ALL
                .iter()
                .map(|m| (m.indicator().0, m.value(&n), m.value(&f)))
                .chain([
                    ("grip", n.grip, f.grip),
                    ("min_load", n.min_load, f.min_load),
                ])
                .map(|(name, a, b)| format!("{name} {a:.2} → {b:.2}"))
                .collect::<Vec<_>>()
                .join(", "),
            _ => "–".into(),
        }
    });
    let cause = e.cause(side);
    let named = cause.map(|(c, _)| c.mechanism);
    let inside: Vec<String> = side
        .crossings
        .iter()
        .filter(|c| c.inside && Some(c.mechanism) != named)
        .map(|c| {
            format!(
                "{} (at {})",
                c.mechanism.as_str(),
                super::format::number(c.at)
            )
        })
        .collect();
    let mechanism = match cause {
        Some((c, named)) => format!(
            "**{}**: {} = {:.2} {} (limit {:.2})",
            c.mechanism.as_str(),
            c.mechanism.indicator().0,
            c.value,
            match named {
                Named::Past => "past its limit".to_string(),
                Named::JustBefore => format!(
                    "past its limit from {}, the last probe that passes",
                    super::format::number(c.at)
                ),
                Named::Nearest => "nearest its limit, not past it".to_string(),
            },
            c.mechanism.indicator().1
        ),
        None => "none within half its limit at the edge".into(),
    };
    let mechanism = if inside.is_empty() {
        mechanism
    } else {
        format!(
            "{mechanism}; past its limit inside the envelope: {}",
            inside.join(", ")
        )
    };
    let mut scenario = r.scenario.clone();
    for (axis, v) in &r.fixed {
        scenario += &format!(" ({axis} = {v})");
    }
    vec![
        scenario,
        format!("{} along {}{}", r.claim, e.axis, direction(e, b)),
        show(b.pass_edge.map(|p| p.0)),
        show(b.fail_edge.map(|p| p.1)),
        boundary,
        edge,
        mechanism,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{Claim, Metric};
    use crate::validate::bisect::Probe;

    fn probe(x: f64, verdict: Verdict, airborne: f64, landing: f64) -> ProbeReport {
        let claim = Claim {
            model: RunId::Multibody,
            against: Some(RunId::MuJoCo),
            expect: Expected::Pass,
            tolerances: [(Metric::HeadingRateRelative, 0.25)].into(),
            why: String::new(),
        };
        let mut judgement = Judgement::new(&claim, Default::default(), false);
        judgement.verdict = verdict;
        let indicators = Indicators {
            min_load: 0.5,
            airborne,
            bottomed: 0.0,
            skid: 0.0,
            grip: 0.0,
            lateral: 0.0,
            landing,
            beta: 0.1,
            gamma: 0.3,
            stall: 0.0,
        };
        ProbeReport {
            x,
            judgement,
            indicators: Some(indicators),
            ledger: None,
        }
    }

    fn report(probes: Vec<ProbeReport>, pass_edge: (f64, f64)) -> EnvelopeReport {
        let walked = probes
            .iter()
            .map(|p| Probe {
                x: p.x,
                verdict: p.judgement.verdict,
            })
            .collect();
        let boundary = Boundary {
            probes: walked,
            descending: false,
            pass_edge: Some(pass_edge),
            fail_edge: Some(pass_edge),
            monotone: true,
        };
        EnvelopeReport {
            axis: "alpha_rate".into(),
            sides: vec![Side {
                crossings: crossings(&boundary, &probes),
                boundary,
            }],
            probes,
        }
    }

    #[test]
    fn the_boundary_names_the_first_mechanism_newly_past_its_limit() {
        let e = report(
            vec![
                probe(1.0, Verdict::Pass, 0.0, 0.5),
                probe(2.0, Verdict::Pass, 0.1, 2.0),
                probe(3.0, Verdict::Fail, 0.3, 3.0),
            ],
            (2.0, 3.0),
        );
        // Spring lag is past its limit while the claim still passes: inside.
        let lag = e.sides[0].crossings[0];
        assert_eq!(
            (lag.mechanism, lag.at, lag.inside),
            (Mechanism::SpringLag, 2.0, true)
        );
        let (cause, named) = e.cause(&e.sides[0]).unwrap();
        assert_eq!(
            (cause.mechanism, cause.at, cause.value, named),
            (Mechanism::Hop, 3.0, 0.3, Named::Past)
        );
    }

    #[test]
    fn an_edge_before_every_limit_names_the_nearest() {
        let e = report(
            vec![
                probe(1.0, Verdict::Pass, 0.0, 0.5),
                probe(2.0, Verdict::Fail, 0.2, 0.6),
            ],
            (1.0, 2.0),
        );
        // airborne 0.2 of 0.25 is nearer its limit than landing 0.6 of 1.
        let (cause, named) = e.cause(&e.sides[0]).unwrap();
        assert_eq!((cause.mechanism, named), (Mechanism::Hop, Named::Nearest));
        assert!(e.sides[0].crossings.is_empty());
    }

    #[test]
    fn a_limit_crossed_at_the_last_passing_probe_names_the_edge() {
        let mut probes = vec![
            probe(1.0, Verdict::Pass, 0.0, 0.5),
            probe(2.0, Verdict::Pass, 0.0, 0.5),
            probe(3.0, Verdict::Fail, 0.0, 0.5),
        ];
        for p in &mut probes[1..] {
            p.indicators.as_mut().unwrap().bottomed = 1.0;
        }
        let e = report(probes, (2.0, 3.0));
        let (cause, named) = e.cause(&e.sides[0]).unwrap();
        assert_eq!(
            (cause.mechanism, cause.at, named),
            (Mechanism::Bottoming, 2.0, Named::JustBefore)
        );
    }
}
