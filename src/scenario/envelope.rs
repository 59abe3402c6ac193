//! A scenario's `[envelope]`: the axis along which `validate` bisects for the
//! value where the first claim's verdict changes ([`crate::validate::bisect`]),
//! at the values the rest of the scenario (or a `[grid]` cell) fixes.
//!
//! ```toml
//! [envelope]
//! axis = "alpha_rate"      # any grid axis: d, alpha_rate, a [dynamic] field, a robot parameter
//! range = [1, 100]         # both ends are probed first
//! scale = "log"            # or "linear" (the default)
//! resolution = 0.1         # an edge is found once its bracket is this narrow, relative
//! max_probes = 8           # the ends included (per side with a seed)
//! seed = 2.0               # optional: a value where the claim passes; the
//!                          # envelope is then bisected from it both ways
//! ```
//!
//! Without a seed the walk starts from whichever end of the range passes, so
//! a claim that holds only in a band (the carriage mass M2: stall below, too
//! much lean above) needs one: each side is then its own one-sided search.

use super::{grid, Scenario};
use serde::{Deserialize, Serialize};

/// The `[envelope]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvelopeSpec {
    /// The axis, named as a `[grid]` axis is.
    pub axis: String,
    /// Its lowest and highest value.
    pub range: [f64; 2],
    /// Probe spacing.
    #[serde(default)]
    pub scale: Scale,
    /// Relative width at which an edge counts as found.
    #[serde(default = "default_resolution")]
    pub resolution: f64,
    /// The most probes, both ends included (per side with a seed).
    #[serde(default = "default_max_probes")]
    pub max_probes: usize,
    /// A value inside the range where the claim passes: the envelope is
    /// bisected from it down to `range[0]` and up to `range[1]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<f64>,
}

fn default_resolution() -> f64 {
    0.05
}
fn default_max_probes() -> usize {
    8
}

/// The most probes an envelope may ask for: each is a whole ensemble.
const MAX_PROBES: usize = 64;

/// The axes that take whole numbers.
const INTEGER_AXES: &[&str] = &["feet", "substeps", "pgs_iterations"];

impl EnvelopeSpec {
    /// The bisections it asks for: one over the range, or with a seed one
    /// from the seed down and one from the seed up.
    pub fn searches(&self) -> Vec<Search> {
        let [lo, hi] = self.range;
        let ranges = match self.seed {
            None => vec![self.range],
            Some(seed) => vec![[lo, seed], [seed, hi]],
        };
        ranges
            .into_iter()
            .map(|range| Search {
                range,
                scale: self.scale,
                resolution: self.resolution,
                max_probes: self.max_probes,
                integer: self.integer(),
            })
            .collect()
    }

    /// Whether the axis takes whole numbers only.
    pub fn integer(&self) -> bool {
        INTEGER_AXES.contains(&self.axis.as_str())
    }

    /// The most probes the envelope runs, over all its sides.
    pub fn most_probes(&self) -> usize {
        self.searches().len() * self.max_probes
    }

    /// Checks the table's own numbers, and that `scenario` (the whole file)
    /// can take the axis and has no `[grid]` axis of the same name.
    pub(super) fn check(&self, scenario: &toml::Table) -> Result<(), String> {
        let at = |m: String| format!("envelope.{m}");
        grid::target(&self.axis, scenario).map_err(|m| at(format!("axis: {m}")))?;
        if scenario
            .get("grid")
            .and_then(toml::Value::as_table)
            .is_some_and(|g| g.contains_key(&self.axis))
        {
            return Err(at(format!(
                "axis: `{}` is also a [grid] axis; expected the grid to fix the other axes",
                self.axis
            )));
        }
        let [lo, hi] = self.range;
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(at(format!(
                "range: expected two finite numbers, low < high, found [{lo}, {hi}]"
            )));
        }
        if self.scale == Scale::Log && lo <= 0.0 {
            return Err(at(format!(
                "range: expected a low end > 0 on a log scale, found {lo}"
            )));
        }
        if !(self.resolution > 0.0 && self.resolution < 1.0) {
            return Err(at(format!(
                "resolution: expected a number in (0, 1), found {}",
                self.resolution
            )));
        }
        if let Some(seed) = self.seed {
            let whole = !self.integer() || seed.fract() == 0.0;
            if !(seed > lo && seed < hi && whole) {
                return Err(at(format!(
                    "seed: expected a {}value strictly inside the range [{lo}, {hi}], found {seed}",
                    if self.integer() { "whole " } else { "" }
                )));
            }
        }
        if !(2..=MAX_PROBES).contains(&self.max_probes) {
            return Err(at(format!(
                "max_probes: expected a whole number in 2..={MAX_PROBES}, found {}",
                self.max_probes
            )));
        }
        Ok(())
    }
}

impl Scenario {
    /// The scenario with its envelope's axis set to `x` (rounded on a whole-
    /// number axis), checked as a file would be (`file` names it in errors).
    pub fn at_envelope(&self, x: f64, file: &str) -> Result<Scenario, String> {
        let spec = self
            .envelope
            .as_ref()
            .ok_or("expected an [envelope] table")?;
        let mut table = toml::Table::try_from(self).map_err(|e| e.to_string())?;
        let path = grid::target(&spec.axis, &table)?;
        let value = if spec.integer() {
            toml::Value::Integer(x.round() as i64)
        } else {
            toml::Value::Float(x)
        };
        grid::set(&mut table, &path, value);
        let scenario: Scenario = table.try_into().map_err(|e: toml::de::Error| {
            format!("envelope at {} = {x}: {}", spec.axis, e.message())
        })?;
        scenario
            .check(file)
            .map_err(|e| format!("envelope at {} = {x}: {e}", spec.axis))?;
        Ok(scenario)
    }
}

/// How the probes are spaced along the axis.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Scale {
    /// The middle of a bracket is its arithmetic mean.
    #[default]
    Linear,
    /// The middle is the geometric mean (an axis over decades, > 0).
    Log,
}

/// What the search may do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Search {
    /// The axis' lowest and highest value probed.
    pub range: [f64; 2],
    /// Probe spacing.
    pub scale: Scale,
    /// An edge is found once its bracket is at most this wide relative to
    /// its upper end (integer axes: once its ends are neighbours).
    pub resolution: f64,
    /// The most probes, the two ends included.
    pub max_probes: usize,
    /// Whether the axis takes whole numbers only (feet per wheel).
    pub integer: bool,
}
