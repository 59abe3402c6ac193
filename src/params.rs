//! Robot parameters: thesis Table 3.1 plus the geometry the thesis leaves open.
//!
//! This is the single source of truth for the robot. Parameters become a URDF
//! ([`crate::robot::generate_urdf`]); both models read the robot back from that
//! URDF. Every parameter has one name, used alike in TOML files and in
//! `--set NAME=VALUE` on the command line.

use crate::error::Error;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The robot's parameters (SI units). See [`Params::SPECS`] for each one's
/// meaning, unit and valid range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Params {
    /// M1: all that does not move with d: shaft, both wheels (feet
    /// included) and the frame \[kg\] (Table 3.1: 2).
    pub m1: f64,
    /// M2: the pendulum mass that moves with d, carried by the carriage \[kg\] (Table 3.1: 2).
    pub m2: f64,
    /// ls: track, distance between the two wheel planes \[m\] (Table 3.1: 0.6).
    pub ls: f64,
    /// k: stiffness of one wheel's spring, acting on the wheel radius \[N/m\] (Table 3.1: 250).
    pub k: f64,
    /// r0: unloaded wheel radius \[m\] (Table 3.1: 0.15).
    pub r0: f64,
    /// lp: distance of the pendulum's centre of mass from the shaft axis \[m\] (Table 3.1: 0.07).
    pub lp: f64,
    /// g: gravitational acceleration \[m/s²\].
    pub g: f64,
    /// N: feet per wheel.
    pub feet: u32,
    /// Radius of each ball foot \[m\].
    pub foot_radius: f64,
    /// Mass of each foot \[kg\] (part of M1).
    pub foot_mass: f64,
    /// Mass of each hub (fixed ring) \[kg\] (part of M1).
    pub hub_mass: f64,
    /// Mass of the frame \[kg\] (part of M1's budget: it swings with the
    /// pendulum but does not slide with d).
    pub frame_mass: f64,
    /// Distance of the frame's centre of mass from the shaft axis, towards the
    /// carriage \[m\]. 0 (the default) is the thesis' robot: the frame adds no
    /// gravity moment, so all of the pendulum's moment moves with d.
    pub frame_offset: f64,
    /// Viscous damping on each wheel's leader foot \[N·s/m\].
    pub foot_damping: f64,
    /// Coulomb friction coefficient between the feet and the ground \[-\].
    pub friction: f64,
    /// Carriage travel: |d| ≤ this \[m\].
    pub carriage_travel: f64,
    /// d_dot: the carriage's speed limit (thesis 5.2.1) \[m/s\].
    pub d_dot: f64,
}

impl Default for Params {
    fn default() -> Self {
        Self {
            m1: 2.0,
            m2: 2.0,
            ls: 0.6,
            k: 250.0,
            r0: 0.15,
            lp: 0.07,
            g: 9.81,
            feet: 16,
            foot_radius: 0.0015,
            foot_mass: 0.01,
            hub_mass: 0.1,
            frame_mass: 0.1,
            frame_offset: 0.0,
            foot_damping: 10.0,
            friction: 1.0,
            carriage_travel: 0.3,
            d_dot: 0.15,
        }
    }
}

/// How a parameter's valid range is bounded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bound {
    /// Strictly greater than the value.
    Above(f64),
    /// Greater than or equal to the value.
    AtLeast(f64),
}

/// Name, unit, meaning and lower bound of one parameter.
#[derive(Debug, Clone, Copy)]
pub struct Spec {
    /// The name used in TOML and `--set`.
    pub name: &'static str,
    /// SI unit.
    pub unit: &'static str,
    /// What it is.
    pub doc: &'static str,
    /// Lower bound; upper bounds that depend on other parameters are checked in [`Params::validate`].
    pub lower: Bound,
    /// Upper bound (inclusive): beyond it the parameter describes no robot this
    /// harness can build or simulate (1e300 kg, a million feet).
    pub upper: f64,
}

impl Params {
    /// Every parameter, in the order of the struct.
    pub const SPECS: &'static [Spec] = &[
        spec(
            "m1",
            "kg",
            "shaft + both wheels, feet included (M1)",
            Bound::Above(0.0),
            1e3,
        ),
        spec(
            "m2",
            "kg",
            "pendulum: frame + carriage (M2)",
            Bound::Above(0.0),
            1e3,
        ),
        spec(
            "ls",
            "m",
            "track between the wheel planes (ls)",
            Bound::Above(0.0),
            100.0,
        ),
        spec(
            "k",
            "N/m",
            "wheel spring stiffness (k)",
            Bound::Above(0.0),
            1e7,
        ),
        spec(
            "r0",
            "m",
            "unloaded wheel radius (r0)",
            Bound::Above(0.0),
            10.0,
        ),
        spec(
            "lp",
            "m",
            "pendulum COM distance from the axis (lp)",
            Bound::Above(0.0),
            10.0,
        ),
        spec("g", "m/s^2", "gravity", Bound::Above(0.0), 100.0),
        spec(
            "feet",
            "-",
            "feet per wheel (N)",
            Bound::AtLeast(3.0),
            256.0,
        ),
        spec(
            "foot_radius",
            "m",
            "ball-foot radius",
            Bound::Above(0.0),
            1.0,
        ),
        spec(
            "foot_mass",
            "kg",
            "mass of one foot",
            Bound::Above(0.0),
            100.0,
        ),
        spec("hub_mass", "kg", "mass of one hub", Bound::Above(0.0), 1e3),
        spec(
            "frame_mass",
            "kg",
            "mass of the frame (part of M1)",
            Bound::Above(0.0),
            1e3,
        ),
        spec(
            "frame_offset",
            "m",
            "frame COM distance from the shaft axis",
            Bound::AtLeast(0.0),
            10.0,
        ),
        spec(
            "foot_damping",
            "N*s/m",
            "damping on the leader foot",
            Bound::AtLeast(0.0),
            1e6,
        ),
        spec(
            "friction",
            "-",
            "foot-ground friction coefficient",
            Bound::AtLeast(0.0),
            10.0,
        ),
        spec(
            "carriage_travel",
            "m",
            "carriage travel |d| max",
            Bound::Above(0.0),
            50.0,
        ),
        spec(
            "d_dot",
            "m/s",
            "carriage speed limit",
            Bound::Above(0.0),
            100.0,
        ),
    ];

    /// Reads parameters from a TOML file; absent fields keep their defaults.
    pub fn from_toml_file(path: &Path) -> Result<Self, Error> {
        let text = crate::input::read_text_capped(path, crate::input::MAX_TEXT_BYTES)
            .map_err(|e| Error::io(path, e))?;
        let params: Params = toml::from_str(&text).map_err(|e| Error::Toml {
            file: path.display().to_string(),
            message: e.to_string(),
        })?;
        params.validate().map_err(|e| Error::Toml {
            file: path.display().to_string(),
            message: e.to_string(),
        })?;
        Ok(params)
    }

    /// The parameters as a TOML table; its keys are the parameter names, so the
    /// struct's fields are the one list of names (serde keeps them in step).
    fn table(&self) -> toml::Table {
        toml::Table::try_from(self).expect("parameters serialise to TOML")
    }

    /// Applies one `NAME=VALUE` override (the same names as the TOML file).
    pub fn set(&mut self, assignment: &str) -> Result<(), Error> {
        let bad = |message: String| Error::Override {
            assignment: assignment.to_string(),
            message,
        };
        let (name, value) = assignment
            .split_once('=')
            .ok_or_else(|| bad("expected NAME=VALUE".into()))?;
        let (name, value) = (name.trim(), value.trim());
        let mut table = self.table();
        let kind = match table.get(name) {
            Some(toml::Value::Integer(_)) => "a whole number",
            Some(_) => "a number",
            None => {
                let names: Vec<_> = Self::SPECS.iter().map(|s| s.name).collect();
                return Err(bad(format!(
                    "unknown parameter {name:?}; known: {}",
                    names.join(", ")
                )));
            }
        };
        let parsed = match (value.parse::<i64>(), value.parse::<f64>()) {
            (Ok(i), _) => toml::Value::Integer(i),
            (_, Ok(x)) => toml::Value::Float(x),
            _ => return Err(bad(must_be(name, kind, value))),
        };
        table.insert(name.to_string(), parsed);
        *self = table
            .try_into()
            .map_err(|_| bad(must_be(name, kind, value)))?;
        Ok(())
    }

    /// The value of a parameter by name.
    pub fn get(&self, name: &str) -> Option<f64> {
        match self.table().get(name)? {
            toml::Value::Integer(i) => Some(*i as f64),
            toml::Value::Float(x) => Some(*x),
            _ => None,
        }
    }

    /// The shaft's own mass: what is left of M1 once the hubs, the feet and the
    /// frame are taken out \[kg\].
    pub fn shaft_mass(&self) -> f64 {
        self.m1
            - 2.0 * self.hub_mass
            - 2.0 * f64::from(self.feet) * self.foot_mass
            - self.frame_mass
    }

    /// Checks every parameter against its range, and the ranges that depend on
    /// other parameters (the shaft must keep a positive mass, the carriage must
    /// stay between the wheels, the feet must fit in the wheel).
    pub fn validate(&self) -> Result<(), Error> {
        for spec in Self::SPECS {
            let value = self.get(spec.name).expect("every spec names a field");
            let ok = value <= spec.upper
                && match spec.lower {
                    Bound::Above(b) => value > b,
                    Bound::AtLeast(b) => value >= b,
                };
            if !ok {
                return Err(Error::Param {
                    name: spec.name,
                    value,
                    expected: format!("a finite number {} ({})", spec.range(), spec.doc),
                });
            }
        }
        if self.shaft_mass() <= 0.0 {
            return Err(Error::Param {
                name: "m1",
                value: self.m1,
                expected: format!(
                    "more than the hubs, feet and frame it contains (2·hub_mass + 2·feet·foot_mass + frame_mass = {} kg)",
                    self.m1 - self.shaft_mass()
                ),
            });
        }
        if self.carriage_travel > self.ls / 2.0 {
            return Err(Error::Param {
                name: "carriage_travel",
                value: self.carriage_travel,
                expected: format!(
                    "at most ls/2 = {} m (the carriage stays between the wheels)",
                    self.ls / 2.0
                ),
            });
        }
        if 2.0 * self.foot_radius >= self.r0 {
            return Err(Error::Param {
                name: "foot_radius",
                value: self.foot_radius,
                expected: format!("less than r0/2 = {} m", self.r0 / 2.0),
            });
        }
        Ok(())
    }
}

/// "NAME must be KIND RANGE [UNIT], got VALUE".
fn must_be(name: &str, kind: &str, value: &str) -> String {
    let range = Params::SPECS
        .iter()
        .find(|s| s.name == name)
        .map(|s| format!(" {}", s.range()))
        .unwrap_or_default();
    format!("{name} must be {kind}{range}, got {value:?}")
}

impl Spec {
    /// Its range and unit, e.g. "> 0 and ≤ 1000 [kg]".
    pub fn range(&self) -> String {
        let lower = match self.lower {
            Bound::Above(b) => format!("> {b}"),
            Bound::AtLeast(b) => format!("≥ {b}"),
        };
        format!("{lower} and ≤ {} [{}]", self.upper, self.unit)
    }
}

const fn spec(
    name: &'static str,
    unit: &'static str,
    doc: &'static str,
    lower: Bound,
    upper: f64,
) -> Spec {
    Spec {
        name,
        unit,
        doc,
        lower,
        upper,
    }
}

#[cfg(test)]
mod tests {
    use super::Params;

    #[test]
    fn specs_name_every_field_once() {
        let table = Params::default().table();
        let mut fields: Vec<_> = table.keys().map(String::as_str).collect();
        let mut specs: Vec<_> = Params::SPECS.iter().map(|s| s.name).collect();
        fields.sort_unstable();
        specs.sort_unstable();
        assert_eq!(fields, specs);
    }
}
