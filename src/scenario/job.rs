//! A scenario ready to run: one file, or one case or cell of a file, with
//! the claims it makes.

use super::{Expected, Metric, RunId, Scenario};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A scenario ready to run: one file, or one case of a file.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Job {
    /// `name` or `name[case]`.
    pub name: String,
    /// The file it came from.
    pub file: String,
    /// The scenario with the case merged in.
    pub scenario: Scenario,
    /// The file's text (logged with the run).
    pub source: String,
    /// The case's name, if any.
    pub case: Option<String>,
    /// The case's grid coordinates (axis, value), when a `[grid]` made it.
    pub grid: Vec<(String, f64)>,
}

/// A checked comparison.
#[derive(Debug, Clone)]
pub struct Claim {
    /// The run judged.
    pub model: RunId,
    /// The run it is judged against; None for the thesis' ranges.
    pub against: Option<RunId>,
    /// The expected verdict.
    pub expect: Expected,
    /// Upper bounds per metric.
    pub tolerances: BTreeMap<Metric, f64>,
    /// Why.
    pub why: String,
}

impl Job {
    /// A file name stem for the job's outputs (its name, `[case]` and dots made safe).
    pub fn stem(&self) -> String {
        file_stem(&self.name)
    }
}

/// `name` as a file name stem: letters, digits and `-` kept, all else `_`.
pub fn file_stem(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}
