//! A scenario's `[grid]`: axes of values whose cartesian product becomes the
//! scenario's cases, named after their values (`alpha_rate-3-d-0.15`), with
//! `[[grid.where]]` overrides for the cells that need other settings.
//!
//! ```toml
//! [grid]
//! alpha_rate = [0.3, 1, 3, 10]   # dynamic.alpha.rate (a ramp)
//! d = [0.15, 0.3]                # dynamic.carriage.d (a hold)
//!
//! [[grid.where]]                 # every cell with alpha_rate = 10
//! alpha_rate = 10
//! dynamic = { duration = 2.0, substeps = 8 }
//!
//! [[grid.where]]                 # the cells with d = 0.15 at 0.3 or 1 rad/s²
//! d = 0.15
//! alpha_rate = [0.3, 1]
//! dynamic = { pgs_iterations = 8 }
//! ```
//!
//! Two rules may apply to one cell, but not both set one field there: which
//! would win is refused rather than left to the order of the file.
//!
//! Axes run in the file's order, the last fastest. An axis is `d`,
//! `alpha_rate`, a `[dynamic]` solver or time field, or any robot parameter.

use crate::params::Params;
use std::fmt::Write as _;

/// One cell of a grid: its case name, its coordinates and what it overrides.
#[derive(Debug, Clone)]
pub struct Cell {
    /// The case name, `axis-value` per axis joined by `-`.
    pub name: String,
    /// (axis, value), in the grid's axis order.
    pub coordinates: Vec<(String, f64)>,
    /// The table merged over the scenario's, as a `[[case]]` would be.
    pub overrides: toml::Table,
}

/// The `[dynamic]` fields an axis may set directly.
const DYNAMIC_FIELDS: &[&str] = &[
    "duration",
    "multibody_duration",
    "dt",
    "substeps",
    "pgs_iterations",
    "slope",
    "start_rate",
];

/// Where an axis writes its value in the scenario, or why it cannot.
pub(super) fn target(axis: &str, scenario: &toml::Table) -> Result<Vec<&'static str>, String> {
    let kind_of = |table: &str| {
        scenario
            .get("dynamic")
            .and_then(|d| d.get(table))
            .and_then(|t| t.get("kind"))
            .and_then(toml::Value::as_str)
    };
    match axis {
        "d" if kind_of("carriage") == Some("hold") => Ok(vec!["dynamic", "carriage", "d"]),
        "d" => Err("axis `d`: expected a [dynamic] scenario whose carriage holds d (carriage = { kind = \"hold\", … })".into()),
        "alpha_rate" if kind_of("alpha") == Some("ramp") => Ok(vec!["dynamic", "alpha", "rate"]),
        "alpha_rate" => Err("axis `alpha_rate`: expected a [dynamic] scenario whose alpha is a ramp (alpha = { kind = \"ramp\", … })".into()),
        _ => {
            if let Some(field) = DYNAMIC_FIELDS.iter().find(|f| **f == axis) {
                if scenario.get("dynamic").is_none() {
                    return Err(format!("axis `{axis}`: expected a [dynamic] scenario"));
                }
                return Ok(vec!["dynamic", field]);
            }
            match Params::SPECS.iter().find(|s| s.name == axis) {
                Some(spec) => Ok(vec!["robot", spec.name]),
                None => Err(format!("unknown axis `{axis}`: {}", known_axes())),
            }
        }
    }
}

fn known_axes() -> String {
    let mut known = String::from("expected d, alpha_rate");
    for f in DYNAMIC_FIELDS {
        let _ = write!(known, ", {f}");
    }
    let params: Vec<&str> = Params::SPECS.iter().map(|s| s.name).collect();
    known + " or a robot parameter (" + &params.join(", ") + ")"
}

/// One axis: its name, where it writes, and its values as written.
struct Axis {
    name: String,
    path: Vec<&'static str>,
    values: Vec<toml::Value>,
}

/// A number as a grid value: a finite TOML integer or float.
fn number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Integer(i) => Some(*i as f64),
        toml::Value::Float(f) if f.is_finite() => Some(*f),
        _ => None,
    }
}

fn parse_axis(name: &str, value: &toml::Value, scenario: &toml::Table) -> Result<Axis, String> {
    let path = target(name, scenario)?;
    let list = value
        .as_array()
        .ok_or_else(|| format!("axis `{name}`: expected a list of numbers, found {value}"))?;
    if list.is_empty() {
        return Err(format!(
            "axis `{name}`: expected at least one value, found an empty list"
        ));
    }
    let mut seen: Vec<f64> = Vec::new();
    for v in list {
        let x = number(v)
            .ok_or_else(|| format!("axis `{name}`: expected finite numbers, found {v}"))?;
        if seen.contains(&x) {
            return Err(format!(
                "axis `{name}`: expected distinct values, {v} is listed twice"
            ));
        }
        seen.push(x);
    }
    Ok(Axis {
        name: name.to_string(),
        path,
        values: list.clone(),
    })
}

/// A `[[grid.where]]` table: conditions on axes (each a value of the axis,
/// or a list of them), and what to override there.
struct Rule {
    when: Vec<(usize, Vec<f64>)>,
    overrides: toml::Table,
    /// The dotted paths of the fields it sets (`dynamic.duration`).
    sets: Vec<String>,
}

/// The keys a `[[grid.where]]` may not set: they name or shape the grid itself.
const NOT_OVERRIDABLE: &[&str] = &["name", "grid", "case", "envelope"];

/// The dotted paths of the leaves of `table` (a table's fields, recursively).
fn leaves(table: &toml::Table, prefix: &str) -> Vec<String> {
    table
        .iter()
        .flat_map(|(k, v)| {
            let path = format!("{prefix}{k}");
            match v {
                toml::Value::Table(t) => leaves(t, &format!("{path}.")),
                _ => vec![path],
            }
        })
        .collect()
}

fn parse_rule(i: usize, table: &toml::Value, axes: &[Axis]) -> Result<Rule, String> {
    let at = |m: String| format!("grid.where {}: {m}", i + 1);
    let table = table
        .as_table()
        .ok_or_else(|| at("expected a table of axis values and overrides".into()))?;
    let mut rule = Rule {
        when: Vec::new(),
        overrides: toml::Table::new(),
        sets: Vec::new(),
    };
    for (key, value) in table {
        match axes.iter().position(|a| a.name == *key) {
            Some(a) => {
                let listed = match value {
                    toml::Value::Array(list) => list.iter().collect(),
                    one => vec![one],
                };
                let on_axis = |v: &toml::Value| {
                    number(v).filter(|x| axes[a].values.iter().any(|w| number(w) == Some(*x)))
                };
                let xs: Option<Vec<f64>> = listed.into_iter().map(on_axis).collect();
                let xs = xs.filter(|xs| !xs.is_empty()).ok_or_else(|| {
                    at(format!(
                        "`{key}` = {value}: expected one of the axis' values, or a list of them"
                    ))
                })?;
                rule.when.push((a, xs));
            }
            None if NOT_OVERRIDABLE.contains(&key.as_str()) => {
                return Err(at(format!(
                    "`{key}`: expected axis values and the scenario fields to override; a rule cannot set {}",
                    NOT_OVERRIDABLE.join(", ")
                )));
            }
            None => {
                rule.overrides.insert(key.clone(), value.clone());
            }
        }
    }
    if rule.when.is_empty() {
        return Err(at(
            "expected at least one axis value to say which cells it applies to".into(),
        ));
    }
    rule.sets = leaves(&rule.overrides, "");
    for axis in axes {
        let path = axis.path.join(".");
        if rule.sets.contains(&path) {
            return Err(at(format!(
                "sets {path}, which axis `{}` sets: expected the axis alone to set it (the cell's name gives its value)",
                axis.name
            )));
        }
    }
    Ok(rule)
}

/// Expands `grid` (the scenario's `[grid]` table) over `scenario` (the
/// file's whole table) into its cells, refusing more than `cap`.
pub fn cells(grid: &toml::Table, scenario: &toml::Table, cap: usize) -> Result<Vec<Cell>, String> {
    let mut axes = Vec::new();
    for (name, value) in grid.iter().filter(|(k, _)| *k != "where") {
        axes.push(parse_axis(name, value, scenario)?);
    }
    if axes.is_empty() {
        return Err("[grid]: expected at least one axis, e.g. d = [0.15, 0.3]".into());
    }
    let rules = match grid.get("where") {
        None => Vec::new(),
        Some(toml::Value::Array(list)) => list
            .iter()
            .enumerate()
            .map(|(i, t)| parse_rule(i, t, &axes))
            .collect::<Result<_, _>>()?,
        Some(_) => return Err("grid.where: expected [[grid.where]] tables".into()),
    };
    let count = axes
        .iter()
        .try_fold(1usize, |n, a| n.checked_mul(a.values.len()));
    if count.is_none_or(|n| n > cap) {
        let product: Vec<String> = axes.iter().map(|a| a.values.len().to_string()).collect();
        let count = count.map_or_else(
            || format!("{} (more than {}) cells", product.join(" × "), usize::MAX),
            |n| format!("{n} cells"),
        );
        return Err(format!(
            "[grid]: {count}, expected at most {cap} (allow_large = true or --allow-large lifts the cap 100-fold)"
        ));
    }
    let count = count.expect("checked");
    (0..count).map(|n| cell(&axes, &rules, n)).collect()
}

/// The `n`th cell in row-major order (the last axis fastest); an error if two
/// of the rules that apply to it set one field.
fn cell(axes: &[Axis], rules: &[Rule], mut n: usize) -> Result<Cell, String> {
    let mut index = vec![0; axes.len()];
    for (a, axis) in axes.iter().enumerate().rev() {
        index[a] = n % axis.values.len();
        n /= axis.values.len();
    }
    let mut overrides = toml::Table::new();
    let mut coordinates = Vec::new();
    let mut name = Vec::new();
    for (axis, &i) in axes.iter().zip(&index) {
        let value = &axis.values[i];
        set(&mut overrides, &axis.path, value.clone());
        coordinates.push((axis.name.clone(), number(value).expect("checked")));
        name.push(format!("{}-{value}", axis.name));
    }
    let name = name.join("-");
    let mut set_by: Vec<(&str, usize)> = Vec::new();
    for (i, rule) in rules.iter().enumerate() {
        if !rule
            .when
            .iter()
            .all(|(a, xs)| xs.contains(&coordinates[*a].1))
        {
            continue;
        }
        for field in &rule.sets {
            if let Some((_, j)) = set_by.iter().find(|(f, _)| f == field) {
                return Err(format!(
                    "grid.where {} and {}: both set {field} in cell {name}: expected at most one rule to set a field in a cell",
                    j + 1,
                    i + 1
                ));
            }
            set_by.push((field, i));
        }
        merge(&mut overrides, rule.overrides.clone());
    }
    Ok(Cell {
        name,
        coordinates,
        overrides,
    })
}

/// Sets `path` in `table` to `value`, creating the tables on the way.
pub(super) fn set(table: &mut toml::Table, path: &[&str], value: toml::Value) {
    let (last, parents) = path.split_last().expect("a path");
    let mut t = table;
    for p in parents {
        t = t
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .expect("grid paths run through tables");
    }
    t.insert(last.to_string(), value);
}

/// Merges `over` into `base`: tables recursively, anything else replaced.
pub(super) fn merge(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}
