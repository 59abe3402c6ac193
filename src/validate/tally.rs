//! The verdicts of a run, counted.

use super::compare::Verdict;
use super::JobRecord;

/// How many verdicts of each kind, and how many not as expected.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Tally {
    /// PASS verdicts.
    pub pass: usize,
    /// FAIL verdicts.
    pub fail: usize,
    /// DIVERGED verdicts.
    pub diverged: usize,
    /// INCONCLUSIVE verdicts (start-phase ensembles).
    pub inconclusive: usize,
    /// Verdicts not as expected.
    pub unexpected: usize,
    /// Verdicts reported and not held to one ([`crate::scenario::Expected::Report`]:
    /// the claims against the second engine), not in the counts above.
    pub reported: usize,
}

impl Tally {
    /// Every verdict counted.
    pub fn total(&self) -> usize {
        self.pass + self.fail + self.diverged + self.inconclusive
    }
}

impl std::fmt::Display for Tally {
    /// "44 PASS, 11 FAIL, 0 DIVERGED", with the INCONCLUSIVE and reported
    /// counts when there are any.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} PASS, {} FAIL, {} DIVERGED",
            self.pass, self.fail, self.diverged
        )?;
        if self.inconclusive > 0 {
            write!(f, ", {} INCONCLUSIVE", self.inconclusive)?;
        }
        if self.reported > 0 {
            write!(
                f,
                "; {} more reported, not held to a verdict",
                self.reported
            )?;
        }
        Ok(())
    }
}

/// The verdicts of `outputs`, counted.
pub fn tally(outputs: &[JobRecord]) -> Tally {
    let mut t = Tally::default();
    for j in outputs.iter().flat_map(|o| &o.report.judgements) {
        if j.expected == crate::scenario::Expected::Report {
            t.reported += 1;
            continue;
        }
        match j.verdict {
            Verdict::Pass => t.pass += 1,
            Verdict::Fail => t.fail += 1,
            Verdict::Diverged => t.diverged += 1,
            Verdict::Inconclusive => t.inconclusive += 1,
        }
        if !j.verdict.is_expected(j.expected) {
            t.unexpected += 1;
        }
    }
    t
}
