//! Bisection for a validity boundary: along one axis, the value where a
//! claim's verdict turns from PASS to FAIL, found by probing the middle of
//! the bracket that holds the change instead of a finer grid. An ensemble's
//! INCONCLUSIVE verdicts between the two make the boundary a band, whose two
//! edges are bisected in turn. The search walks from whichever end passes
//! (the low end when both or neither do). Deterministic: the probes depend
//! only on the verdicts.

use super::compare::Verdict;
pub use crate::scenario::{Scale, Search};
use serde::{Deserialize, Serialize};

/// One probe: a value and the claim's verdict there.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Probe {
    /// The axis value.
    pub x: f64,
    /// The verdict.
    pub verdict: Verdict,
}

/// Where the verdict changes, from the probes walked from the passing end.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Boundary {
    /// Every probe, from the end the walk starts at.
    pub probes: Vec<Probe>,
    /// Whether the walk runs down the axis (the high end passes, the low does not).
    pub descending: bool,
    /// The pass edge: the last PASS of the run of PASSes from the start,
    /// and the probe after it (None when the start does not pass, or every
    /// probe does).
    pub pass_edge: Option<(f64, f64)>,
    /// The fail edge: the probe before the first FAIL, and that FAIL (None
    /// when no probe fails, or the start does).
    pub fail_edge: Option<(f64, f64)>,
    /// Whether the verdicts never turn back (no PASS above a FAIL or an
    /// INCONCLUSIVE): a boundary that is a single crossing.
    pub monotone: bool,
}

fn fails(v: Verdict) -> bool {
    matches!(v, Verdict::Fail | Verdict::Diverged)
}

impl Boundary {
    fn of(mut probes: Vec<Probe>, descending: bool) -> Self {
        probes.sort_by(|a, b| a.x.total_cmp(&b.x));
        if descending {
            probes.reverse();
        }
        let passes = probes
            .iter()
            .take_while(|p| p.verdict == Verdict::Pass)
            .count();
        let pass_edge =
            (passes > 0 && passes < probes.len()).then(|| (probes[passes - 1].x, probes[passes].x));
        let first_fail = probes.iter().position(|p| fails(p.verdict));
        let fail_edge = first_fail
            .filter(|&i| i > 0)
            .map(|i| (probes[i - 1].x, probes[i].x));
        let monotone = probes[passes..].iter().all(|p| p.verdict != Verdict::Pass)
            && first_fail.is_none_or(|i| probes[i..].iter().all(|p| fails(p.verdict)));
        Self {
            probes,
            descending,
            pass_edge,
            fail_edge,
            monotone,
        }
    }

    /// The band of probes that neither pass nor fail between the edges
    /// (from the pass edge's far probe to the fail edge's near one), when
    /// the edges differ; as (near, far) in the walk's direction.
    pub fn band(&self) -> Option<(f64, f64)> {
        match (self.pass_edge, self.fail_edge) {
            (Some((a, b)), Some(f)) if (a, b) != f => Some((b, f.0)),
            (Some((_, b)), None) => Some((b, self.probes.last()?.x)),
            _ => None,
        }
    }

    /// Where the walk starts: the end of its range that passes (or the seed).
    pub fn start(&self) -> f64 {
        self.probes[0].x
    }

    /// Where the walk ends: the far end of its range.
    pub fn end(&self) -> f64 {
        self.probes[self.probes.len() - 1].x
    }

    /// The boundary's value, the middle of the pass edge, and its half-width
    /// relative to the value; None without a pass edge.
    pub fn estimate(&self) -> Option<(f64, f64)> {
        let (a, b) = self.pass_edge?;
        let mid = (a + b) / 2.0;
        Some((mid, (b - a).abs() / 2.0 / mid.abs().max(f64::MIN_POSITIVE)))
    }
}

impl Search {
    fn middle(&self, a: f64, b: f64) -> f64 {
        let m = match self.scale {
            Scale::Linear => (a + b) / 2.0,
            Scale::Log => (a * b).sqrt(),
        };
        if self.integer {
            m.round()
        } else {
            m
        }
    }

    /// Whether the bracket (a, b), in either order, needs another probe.
    fn open(&self, (a, b): (f64, f64)) -> bool {
        let (a, b) = (a.min(b), a.max(b));
        if self.integer {
            b - a > 1.0
        } else {
            b - a > self.resolution * a.abs().max(b.abs())
        }
    }

    /// Probes the ends, then the middle of the widest open edge until both
    /// edges are found or the probes run out; `verdict` judges a value.
    pub fn run<E>(
        &self,
        mut verdict: impl FnMut(f64) -> Result<Verdict, E>,
    ) -> Result<Boundary, E> {
        let [lo, hi] = self.range;
        let mut probes = Vec::new();
        for x in [lo, hi] {
            probes.push(Probe {
                x,
                verdict: verdict(x)?,
            });
        }
        let descending = probes[0].verdict != Verdict::Pass && probes[1].verdict == Verdict::Pass;
        while probes.len() < self.max_probes {
            let b = Boundary::of(probes.clone(), descending);
            let width = |(a, b): (f64, f64)| match self.scale {
                Scale::Linear => (b - a).abs(),
                Scale::Log => (b / a).ln().abs(),
            };
            let next = [b.pass_edge, b.fail_edge]
                .into_iter()
                .flatten()
                .filter(|&e| self.open(e))
                .max_by(|&e, &f| width(e).total_cmp(&width(f)));
            let Some((a, c)) = next.map(|(a, c)| (a.min(c), a.max(c))) else {
                break;
            };
            let x = self.middle(a, c);
            if x <= a || x >= c {
                break;
            }
            probes.push(Probe {
                x,
                verdict: verdict(x)?,
            });
        }
        Ok(Boundary::of(probes, descending))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn search(range: [f64; 2], scale: Scale) -> Search {
        Search {
            range,
            scale,
            resolution: 0.01,
            max_probes: 30,
            integer: false,
        }
    }

    #[test]
    fn a_sharp_crossing_is_bracketed_to_the_resolution() {
        let cross = 7.3;
        let s = search([1.0, 100.0], Scale::Log);
        let b = s
            .run(|x| {
                Ok::<_, ()>(if x < cross {
                    Verdict::Pass
                } else {
                    Verdict::Fail
                })
            })
            .unwrap();
        let (a, c) = b.pass_edge.unwrap();
        assert!(a < cross && cross <= c && (c - a) <= 0.01 * c, "{a} {c}");
        assert_eq!(b.pass_edge, b.fail_edge);
        assert!(b.monotone && b.band().is_none());
    }

    #[test]
    fn a_spread_that_straddles_the_bound_is_a_band_with_two_edges() {
        // A constructed ensemble: error e(x) = x / 10 over phases spread by
        // ±20 %, bound 0.25: every phase passes below 2.08, every phase
        // fails above 3.125, and the verdict is INCONCLUSIVE between.
        let s = search([0.5, 8.0], Scale::Log);
        let verdict = |x: f64| {
            let (lo, hi) = (0.8 * x / 10.0, 1.2 * x / 10.0);
            Ok::<_, ()>(match (hi <= 0.25, lo > 0.25) {
                (true, _) => Verdict::Pass,
                (_, true) => Verdict::Fail,
                _ => Verdict::Inconclusive,
            })
        };
        let b = s.run(verdict).unwrap();
        let (a, c) = b.pass_edge.unwrap();
        let (e, f) = b.fail_edge.unwrap();
        assert!(
            a <= 2.5 / 1.2 && 2.5 / 1.2 < c && c - a <= 0.01 * c,
            "{a} {c}"
        );
        assert!(
            e <= 2.5 / 0.8 && 2.5 / 0.8 < f && f - e <= 0.01 * f,
            "{e} {f}"
        );
        let (near, far) = b.band().unwrap();
        assert!((near, far) == (c, e) && b.monotone);
        let (mid, half) = b.estimate().unwrap();
        assert!((mid - 2.5 / 1.2).abs() < 0.01 * mid && half < 0.005);
    }

    #[test]
    fn a_robot_that_holds_everywhere_has_no_edge() {
        let b = search([0.0, 1.0], Scale::Linear)
            .run(|_| Ok::<_, ()>(Verdict::Pass))
            .unwrap();
        assert_eq!((b.pass_edge, b.fail_edge, b.probes.len()), (None, None, 2));
    }

    #[test]
    fn whole_numbers_stop_at_neighbours() {
        let s = Search {
            integer: true,
            ..search([3.0, 64.0], Scale::Log)
        };
        let b = s
            .run(|x| {
                Ok::<_, ()>(if x >= 11.0 {
                    Verdict::Pass
                } else {
                    Verdict::Fail
                })
            })
            .unwrap();
        // PASS from 11 feet up: the walk runs down from 64 feet.
        assert!(b.descending && b.monotone);
        assert_eq!(b.pass_edge, Some((11.0, 10.0)));
        assert!(b.probes.iter().all(|p| p.x.fract() == 0.0));
    }

    #[test]
    fn a_claim_that_holds_only_in_a_band_is_bracketed_on_both_sides_from_a_seed() {
        // PASS on [2, 5] only: a walk from either end of [1, 10] starts on a
        // FAIL, so the band needs its seed.
        let spec: crate::scenario::EnvelopeSpec = toml::from_str(
            "axis = \"m2\"\nrange = [1.0, 10.0]\nseed = 3.0\nresolution = 0.01\nmax_probes = 30",
        )
        .unwrap();
        let verdict = |x: f64| {
            Ok::<_, ()>(if (2.0..=5.0).contains(&x) {
                Verdict::Pass
            } else {
                Verdict::Fail
            })
        };
        let sides: Vec<Boundary> = spec
            .searches()
            .iter()
            .map(|s| s.run(verdict).unwrap())
            .collect();
        assert_eq!(sides.len(), 2);
        let (low, high) = (&sides[0], &sides[1]);
        assert!(low.descending && !high.descending);
        assert_eq!(
            (low.start(), low.end(), high.start(), high.end()),
            (3.0, 1.0, 3.0, 10.0)
        );
        let (a, b) = low.pass_edge.unwrap();
        assert!(b < 2.0 && 2.0 <= a && a - b <= 0.01 * a, "{a} {b}");
        let (c, d) = high.pass_edge.unwrap();
        assert!(c <= 5.0 && 5.0 < d && d - c <= 0.01 * d, "{c} {d}");
    }
}
