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
//! max_probes = 8           # the ends included
//! ```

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
    /// The most probes, both ends included.
    #[serde(default = "default_max_probes")]
    pub max_probes: usize,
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
    /// The bisection it asks for.
    pub fn search(&self) -> Search {
        Search {
            range: self.range,
            scale: self.scale,
            resolution: self.resolution,
            max_probes: self.max_probes,
            integer: INTEGER_AXES.contains(&self.axis.as_str()),
        }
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
        let value = if spec.search().integer {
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
