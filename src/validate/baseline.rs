//! Accuracy baselines (`baselines/*.json`): every metric of every judged
//! comparison of a run, so that a physics regression shows as a metric that
//! moved. `validate --baseline FILE` compares a run with one; `--bless`
//! rewrites it after an intended change.

use super::JobOutput;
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

/// A metric that moved (or a comparison that appeared or vanished).
#[derive(Debug, Clone, PartialEq)]
pub struct Drift {
    /// The job.
    pub scenario: String,
    /// `model vs against`.
    pub comparison: String,
    /// The metric, when one moved.
    pub metric: Option<Metric>,
    /// Its baseline value.
    pub old: Option<f64>,
    /// Its value now.
    pub new: Option<f64>,
}

impl fmt::Display for Drift {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = |x: Option<f64>| x.map_or("undefined".to_string(), |x| format!("{x:e}"));
        match self.metric {
            Some(m) => write!(
                f,
                "{} {}: {} moved from {} to {}",
                self.scenario,
                self.comparison,
                m.name(),
                v(self.old),
                v(self.new)
            ),
            None => write!(
                f,
                "{} {}: {}",
                self.scenario,
                self.comparison,
                if self.old.is_none() {
                    "not in the baseline"
                } else {
                    "missing from this run"
                }
            ),
        }
    }
}

/// The metric values of a run.
pub fn values(outputs: &[JobOutput]) -> Values {
    outputs
        .iter()
        .map(|o| {
            let comparisons = o
                .report
                .judgements
                .iter()
                .map(|j| {
                    let metrics = j
                        .metrics
                        .iter()
                        .map(|(m, v)| (*m, (!v.is_nan()).then_some(*v)))
                        .collect();
                    (format!("{} vs {}", j.model, j.against), metrics)
                })
                .collect();
            (o.report.name.clone(), comparisons)
        })
        .collect()
}

impl Baseline {
    /// A baseline of `outputs` with the given default tolerance, keeping `tolerances`.
    pub fn of(
        outputs: &[JobOutput],
        default: Tolerance,
        tolerances: BTreeMap<Metric, Tolerance>,
    ) -> Self {
        Self {
            default,
            tolerances,
            scenarios: values(outputs),
        }
    }

    /// Reads a baseline file.
    pub fn load(path: &Path) -> Result<Self, Error> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        serde_json::from_str(&text).map_err(|e| Error::Toml {
            file: path.display().to_string(),
            message: format!("not a baseline: {e}"),
        })
    }

    /// Writes it, pretty-printed with a final newline.
    pub fn save(&self, path: &Path) -> Result<(), Error> {
        let text = serde_json::to_string_pretty(self).expect("baselines serialise") + "\n";
        std::fs::write(path, text).map_err(|e| Error::io(path, e))
    }

    /// What moved between the baseline and `outputs`. Jobs the run does not
    /// include are not compared (a subset runs against the full baseline).
    pub fn compare(&self, outputs: &[JobOutput]) -> Vec<Drift> {
        let mut drifts = Vec::new();
        for (scenario, comparisons) in values(outputs) {
            let Some(old_comparisons) = self.scenarios.get(&scenario) else {
                drifts.push(Drift {
                    scenario,
                    comparison: "(all)".into(),
                    metric: None,
                    old: None,
                    new: None,
                });
                continue;
            };
            for (comparison, metrics) in &comparisons {
                let Some(old_metrics) = old_comparisons.get(comparison) else {
                    drifts.push(Drift {
                        scenario: scenario.clone(),
                        comparison: comparison.clone(),
                        metric: None,
                        old: None,
                        new: None,
                    });
                    continue;
                };
                for (metric, new) in metrics {
                    let old = old_metrics.get(metric).copied().flatten();
                    let tolerance = self.tolerances.get(metric).unwrap_or(&self.default);
                    let same = match (old, *new) {
                        (Some(a), Some(b)) => tolerance.allows(a, b),
                        (None, None) => true,
                        _ => false,
                    };
                    if !same {
                        drifts.push(Drift {
                            scenario: scenario.clone(),
                            comparison: comparison.clone(),
                            metric: Some(*metric),
                            old,
                            new: *new,
                        });
                    }
                }
            }
            for comparison in old_comparisons
                .keys()
                .filter(|c| !comparisons.contains_key(*c))
            {
                drifts.push(Drift {
                    scenario: scenario.clone(),
                    comparison: comparison.clone(),
                    metric: None,
                    old: Some(0.0),
                    new: None,
                });
            }
        }
        drifts
    }
}
