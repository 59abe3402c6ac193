//! Accuracy baselines (`baselines/*.json`): every metric of every judged
//! comparison of a run, so that a physics regression shows as a metric that
//! moved. `validate --baseline FILE` compares a run with one; `--bless`
//! rewrites it after an intended change.

use super::JobRecord;
use crate::error::Error;
use crate::scenario::Metric;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;

/// How far a metric may move: |new − old| ≤ absolute + relative·|old|.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tolerance {
    /// Relative part.
    pub relative: f64,
    /// Absolute part (in the metric's unit).
    pub absolute: f64,
}

impl Tolerance {
    /// A new baseline's default: the same run reproduces every number to the bit,
    /// so this only absorbs printing and parsing.
    pub const DEFAULT: Tolerance = Tolerance {
        relative: 1e-6,
        absolute: 1e-9,
    };

    /// Whether `new` is within this tolerance of `old`.
    pub fn allows(&self, old: f64, new: f64) -> bool {
        (new - old).abs() <= self.absolute + self.relative * old.abs()
    }
}

/// Metric values by job, then comparison (`model vs against`), then metric;
/// `null` where a metric is undefined (NaN).
pub type Values = BTreeMap<String, BTreeMap<String, BTreeMap<Metric, Option<f64>>>>;

/// A committed baseline.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Baseline {
    /// The tolerance of every metric without its own.
    pub default: Tolerance,
    /// Per-metric tolerances.
    #[serde(default)]
    pub tolerances: BTreeMap<Metric, Tolerance>,
    /// The values.
    pub scenarios: Values,
}

/// What changed in one comparison of one job.
#[derive(Debug, Clone, PartialEq)]
pub enum Change {
    /// A metric moved beyond its tolerance (None: undefined).
    Moved {
        /// The metric.
        metric: Metric,
        /// Its baseline value.
        old: Option<f64>,
        /// Its value now.
        new: Option<f64>,
    },
    /// The run makes a comparison the baseline lacks.
    NotInBaseline,
    /// The baseline has a comparison the run no longer makes.
    MissingFromRun,
}

/// A change, where it happened.
#[derive(Debug, Clone, PartialEq)]
pub struct Drift {
    /// The job.
    pub scenario: String,
    /// `model vs against`, or `(all)` for a whole job.
    pub comparison: String,
    /// What changed.
    pub change: Change,
}

impl fmt::Display for Drift {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = |x: Option<f64>| x.map_or("undefined".to_string(), |x| format!("{x:e}"));
        write!(f, "{} {}: ", self.scenario, self.comparison)?;
        match &self.change {
            Change::Moved { metric, old, new } => {
                write!(f, "{} moved from {} to {}", metric.name(), v(*old), v(*new))
            }
            Change::NotInBaseline => f.write_str("not in the baseline"),
            Change::MissingFromRun => f.write_str("missing from this run"),
        }
    }
}

/// The metric values of a run. The reported claims (the second engine's,
/// whose numbers are those of whichever MuJoCo is installed) are left out.
pub fn values(outputs: &[JobRecord]) -> Values {
    outputs
        .iter()
        .map(|o| {
            let comparisons = o
                .report
                .judgements
                .iter()
                .filter(|j| j.expected != crate::scenario::Expected::Report)
                .map(|j| {
                    let metrics = j
                        .metrics
                        .iter()
                        .map(|(m, v)| (*m, (!v.is_nan()).then_some(*v)))
                        .collect();
                    (j.label(), metrics)
                })
                .collect();
            (o.report.name.clone(), comparisons)
        })
        .collect()
}

impl Baseline {
    /// A baseline of `outputs` with the given default tolerance, keeping `tolerances`.
    pub fn of(
        outputs: &[JobRecord],
        default: Tolerance,
        tolerances: BTreeMap<Metric, Tolerance>,
    ) -> Self {
        Self {
            default,
            tolerances,
            scenarios: values(outputs),
        }
    }

    /// Blesses `outputs` into the baseline at `path`: their entries replace the
    /// old ones, other jobs' entries and the tolerances are kept; a new file starts
    /// at [`Tolerance::DEFAULT`].
    pub fn bless(path: &Path, outputs: &[JobRecord]) -> Result<(), Error> {
        let mut baseline = if path.exists() {
            Self::load(path)?
        } else {
            Self::of(&[], Tolerance::DEFAULT, BTreeMap::new())
        };
        baseline.scenarios.extend(values(outputs));
        baseline.save(path)
    }

    /// Reads a baseline file.
    pub fn load(path: &Path) -> Result<Self, Error> {
        let text = crate::input::read_text_capped(path, crate::input::MAX_TEXT_BYTES)
            .map_err(|e| Error::io(path, e))?;
        serde_json::from_str(&text).map_err(|e| Error::Toml {
            file: path.display().to_string(),
            message: format!("not a baseline: {e}"),
        })
    }

    /// Writes it, pretty-printed with a final newline.
    pub fn save(&self, path: &Path) -> Result<(), Error> {
        let text = serde_json::to_string_pretty(self).expect("baselines serialise") + "\n";
        crate::output::write_atomically(path, text.as_bytes())
    }

    /// What moved between the baseline and `outputs`. Jobs the run does not
    /// include are not compared (a subset runs against the full baseline).
    pub fn compare(&self, outputs: &[JobRecord]) -> Vec<Drift> {
        let mut drifts = Vec::new();
        for (scenario, comparisons) in values(outputs) {
            let mut drift = |comparison: &str, change| {
                drifts.push(Drift {
                    scenario: scenario.clone(),
                    comparison: comparison.to_string(),
                    change,
                })
            };
            let Some(old_comparisons) = self.scenarios.get(&scenario) else {
                drift("(all)", Change::NotInBaseline);
                continue;
            };
            for (comparison, metrics) in &comparisons {
                let Some(old_metrics) = old_comparisons.get(comparison) else {
                    drift(comparison, Change::NotInBaseline);
                    continue;
                };
                for (&metric, &new) in metrics {
                    let old = old_metrics.get(&metric).copied().flatten();
                    let tolerance = self.tolerances.get(&metric).unwrap_or(&self.default);
                    let same = match (old, new) {
                        (Some(a), Some(b)) => tolerance.allows(a, b),
                        (a, b) => a.is_none() && b.is_none(),
                    };
                    if !same {
                        drift(comparison, Change::Moved { metric, old, new });
                    }
                }
            }
            for comparison in old_comparisons
                .keys()
                .filter(|c| !comparisons.contains_key(*c))
            {
                drift(comparison, Change::MissingFromRun);
            }
        }
        drifts
    }
}
