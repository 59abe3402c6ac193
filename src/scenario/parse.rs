//! A scenario file read: its size and text checked, its cases and grid
//! cells expanded into jobs, its claims and runs listed.

use super::checks::Caps;
use super::grid;
use super::{Claim, Comparison, Expected, Job, RunId, Scenario, MUJOCO, THESIS};
use crate::control::AlphaProfile;
use crate::error::Error;
use crate::reduced::kinetostatic::Model as StaticModel;
use crate::robot::{package_path_from_env, LoadOptions, Robot};
use std::path::Path;

/// How scenario files are read.
#[derive(Debug, Clone, Copy, Default)]
pub struct Options {
    /// Lift the caps 100-fold, as `allow_large = true` in each file would (`--allow-large`).
    pub allow_large: bool,
    /// Keep the claims marked `full = true` (`--full`); without, they are dropped.
    pub full: bool,
    /// Run every dynamic job whose motor ramps over this many start phases,
    /// in place of its file's `phases` (`--phases K`).
    pub phases: Option<usize>,
    /// Add MuJoCo as a second multibody ([`Scenario::add_second_engine`];
    /// `--engines rapier,mujoco`).
    pub mujoco: bool,
}

/// The largest scenario file \[bytes\] (the catalog's largest is 2.4 KiB), and
/// the longest `thesis` or `note`: each of a grid's cells holds both, so a
/// 4 MiB note over 1,000 cells took 7 GB.
pub(crate) const MAX_SCENARIO_BYTES: usize = 256 << 10;

pub(super) const MAX_NOTE_BYTES: usize = 16 << 10;

/// Refuses a scenario text over [`MAX_SCENARIO_BYTES`], and (once read) a
/// `thesis` or `note` over [`MAX_NOTE_BYTES`].
pub(super) fn check_text_sizes(text: &str, read: Option<&Scenario>) -> Result<(), String> {
    if text.len() > MAX_SCENARIO_BYTES {
        return Err(format!(
            "{} bytes: expected a scenario file of at most {MAX_SCENARIO_BYTES}",
            text.len()
        ));
    }
    for (field, value) in read
        .iter()
        .flat_map(|s| [("thesis", &s.thesis), ("note", &s.note)])
    {
        if value.len() > MAX_NOTE_BYTES {
            return Err(format!(
                "{field}: {} bytes, expected at most {MAX_NOTE_BYTES}",
                value.len()
            ));
        }
    }
    Ok(())
}

/// Refuses a name with control characters (an ANSI escape would be printed raw
/// to the terminal) or none at all.
pub(super) fn printable_name(field: &str, name: &str) -> Result<(), String> {
    if name.trim().is_empty() {
        return Err(format!("{field}: expected a non-empty name"));
    }
    match name.chars().find(|c| c.is_control()) {
        Some(c) => Err(format!(
            "{field} {name:?}: expected printable characters, found {:?}",
            c
        )),
        None => Ok(()),
    }
}

impl Scenario {
    /// The robot the scenario runs: its `urdf` file (found from the scenario's
    /// `file`), or the one its `[robot]` parameters generate.
    pub fn robot(&self, file: &str) -> Result<Robot, Error> {
        let Some(urdf) = &self.urdf else {
            return Robot::new(&self.robot);
        };
        let path = Path::new(file).parent().unwrap_or(Path::new("")).join(urdf);
        let options = LoadOptions {
            package_path: package_path_from_env(),
            allow_large: self.allow_large,
            balance_inertia: self.balance_inertia,
            ..LoadOptions::default()
        };
        Robot::from_file(&path, options, self.robot.g)
    }

    /// Parses a scenario file's text (`file` names it in errors) into its jobs:
    /// one, or one per `[[case]]` or `[grid]` cell.
    pub fn parse(text: &str, file: &str) -> Result<Vec<Job>, Error> {
        Self::parse_with(text, file, Options::default())
    }

    /// As [`Scenario::parse`], read with `options`.
    pub fn parse_with(text: &str, file: &str, options: Options) -> Result<Vec<Job>, Error> {
        let mut jobs = Self::parse_all(text, file, options.allow_large)?;
        for job in &mut jobs {
            job.scenario.compare.retain(|c| options.full || !c.full);
            if let (Some(k), Some(d)) = (options.phases, job.scenario.dynamic.as_mut()) {
                if matches!(d.alpha, AlphaProfile::Ramp { rate, .. } if rate != 0.0) {
                    d.phases = k;
                }
            }
            if options.mujoco {
                job.scenario.add_second_engine();
            }
        }
        Ok(jobs)
    }

    /// Every job of the file, `full` claims included; with `allow_large`, as
    /// if the file said `allow_large = true`.
    fn parse_all(text: &str, file: &str, allow_large: bool) -> Result<Vec<Job>, Error> {
        let toml_error = |message: String| Error::Toml {
            file: file.to_string(),
            message,
        };
        check_text_sizes(text, None).map_err(toml_error)?;
        let mut base: Scenario = toml::from_str(text).map_err(|e| toml_error(e.to_string()))?;
        check_text_sizes(text, Some(&base)).map_err(toml_error)?;
        base.allow_large |= allow_large;
        base.check(file).map_err(|m| toml_error(m.to_string()))?;
        printable_name("name", &base.name).map_err(toml_error)?;
        if let Some(envelope) = &base.envelope {
            let table: toml::Table = toml::from_str(text).map_err(|e| toml_error(e.to_string()))?;
            envelope.check(&table).map_err(toml_error)?;
            if base.dynamic.is_none() {
                return Err(toml_error(
                    "envelope: expected a [dynamic] scenario (its claims are bisected over trajectories)".into(),
                ));
            }
            for x in envelope.range {
                base.at_envelope(x, file).map_err(toml_error)?;
            }
        }
        if base.case.is_empty() && base.grid.is_none() {
            return Ok(vec![Job {
                name: base.name.clone(),
                file: file.to_string(),
                scenario: base,
                source: text.to_string(),
                case: None,
                grid: Vec::new(),
            }]);
        }
        let table: toml::Table = toml::from_str(text).map_err(|e| toml_error(e.to_string()))?;
        let mut jobs: Vec<Job> = Vec::new();
        let mut stems = std::collections::HashMap::new();
        for (case_name, overrides, coordinates) in base.variations(&table).map_err(toml_error)? {
            let mut merged = table.clone();
            merged.remove("case");
            merged.remove("grid");
            grid::merge(&mut merged, overrides);
            if base.allow_large {
                merged.insert("allow_large".into(), toml::Value::Boolean(true));
            }
            let in_case = |m: String| toml_error(format!("case {case_name:?}: {m}"));
            let scenario: Scenario = merged
                .try_into()
                .map_err(|e: toml::de::Error| in_case(e.message().to_string()))?;
            scenario.check(file).map_err(|m| in_case(m.to_string()))?;
            printable_name("case name", &case_name).map_err(toml_error)?;
            let job = Job {
                name: format!("{}[{case_name}]", base.name),
                file: file.to_string(),
                scenario,
                source: text.to_string(),
                case: Some(case_name),
                grid: coordinates,
            };
            if let Some(&other) = stems.get(&job.stem()) {
                let other: &Job = &jobs[other];
                return Err(toml_error(format!(
                    "cases {:?} and {:?} would write the same files (logs/{}.mcap): expected case names that differ in a letter, digit or '-'",
                    other.case.as_deref().unwrap_or_default(),
                    job.case.as_deref().unwrap_or_default(),
                    job.stem()
                )));
            }
            stems.insert(job.stem(), jobs.len());
            jobs.push(job);
        }
        Ok(jobs)
    }

    /// The file's variations as (case name, overrides, grid coordinates): its
    /// `[[case]]` tables or its `[grid]` cells.
    fn variations(&self, table: &toml::Table) -> Result<Vec<Variation>, String> {
        if let Some(g) = &self.grid {
            if !self.case.is_empty() {
                return Err("expected either [[case]] tables or a [grid], not both".into());
            }
            let cap = Caps::of(self.allow_large).cells;
            let cells = grid::cells(g, table, cap)?;
            return Ok(cells
                .into_iter()
                .map(|c| (c.name, c.overrides, c.coordinates))
                .collect());
        }
        self.case
            .iter()
            .enumerate()
            .map(|(i, case)| match case.get("name") {
                Some(toml::Value::String(name)) => {
                    let mut overrides = case.clone();
                    overrides.remove("name");
                    Ok((name.clone(), overrides, Vec::new()))
                }
                _ => Err(format!(
                    "case {}: expected a `name` (a string) in every [[case]]",
                    i + 1
                )),
            })
            .collect()
    }

    /// The comparisons, with run names resolved.
    pub fn claims(&self) -> Vec<Claim> {
        let kinetostatic = self.kinetostatic.is_some();
        self.compare
            .iter()
            .map(|c| {
                let thesis = kinetostatic && c.model == THESIS;
                Claim {
                    model: if thesis {
                        RunId::Static(StaticModel::Exact)
                    } else {
                        RunId::parse(&c.model, kinetostatic).expect("checked")
                    },
                    against: (!thesis)
                        .then(|| RunId::parse(&c.against, kinetostatic).expect("checked")),
                    expect: c.expect,
                    tolerances: c.tolerances.clone(),
                    why: c.why.clone(),
                }
            })
            .collect()
    }

    /// With MuJoCo as a second multibody: beside each dynamic claim against
    /// the multibody, the same claim against MuJoCo, and MuJoCo against the
    /// multibody by the same bounds (the cross-engine difference); beside
    /// each claim of the multibody against another run (a closed form), the
    /// same claim of MuJoCo; all
    /// reported and not held to a verdict ([`Expected::Report`]). Only where
    /// MuJoCo can run the drive ([`DynamicSpec::mujoco_cannot_run`]).
    pub fn add_second_engine(&mut self) {
        let Some(spec) = &self.dynamic else { return };
        if spec.mujoco_cannot_run().is_some() {
            return;
        }
        let report = |c: &Comparison, model: &str, against: &str, why: String| Comparison {
            model: model.into(),
            against: against.into(),
            expect: Expected::Report,
            why,
            ..c.clone()
        };
        let on_multibody: Vec<Comparison> = self
            .compare
            .iter()
            .filter(|c| c.against == RunId::Multibody.name() && c.model != MUJOCO)
            .cloned()
            .collect();
        for c in &on_multibody {
            let why = format!("against the second engine, MuJoCo: {}", c.why);
            self.compare.push(report(c, &c.model, MUJOCO, why));
        }
        let of_multibody: Vec<Comparison> = self
            .compare
            .iter()
            .filter(|c| c.model == RunId::Multibody.name() && c.against != MUJOCO)
            .cloned()
            .collect();
        for c in &of_multibody {
            let why = format!("the second engine, MuJoCo, judged the same way: {}", c.why);
            self.compare.push(report(c, MUJOCO, &c.against, why));
        }
        if let Some(c) = on_multibody.first() {
            let why = "the cross-engine difference: MuJoCo against Rapier on the same URDF and drive, by the bounds of the first claim".into();
            self.compare
                .push(report(c, MUJOCO, &RunId::Multibody.name(), why));
        }
    }

    /// Every run the comparisons need, in a fixed order.
    pub fn runs(&self) -> Vec<RunId> {
        let mut runs: Vec<RunId> = self
            .claims()
            .iter()
            .flat_map(|c| std::iter::once(c.model).chain(c.against))
            .filter(|r| *r != RunId::Tipping)
            .collect();
        runs.sort();
        runs.dedup();
        runs
    }
}

/// A case name, the table it merges over the scenario's, its grid coordinates.
pub(super) type Variation = (String, toml::Table, Vec<(String, f64)>);
