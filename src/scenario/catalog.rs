//! The embedded scenario catalog, and which scenarios `--scenarios GLOB`
//! selects: files on disk, or embedded names.

use super::{Job, Options, Scenario};
use crate::error::Error;

/// The scenarios embedded in the binary (the repository's `scenarios/`).
pub const CATALOG: &[(&str, &str)] = &[
    (
        "scenarios/fig-3.2.toml",
        include_str!("../../scenarios/fig-3.2.toml"),
    ),
    (
        "scenarios/fig-3.3.toml",
        include_str!("../../scenarios/fig-3.3.toml"),
    ),
    (
        "scenarios/fig-3.4.toml",
        include_str!("../../scenarios/fig-3.4.toml"),
    ),
    (
        "scenarios/fig-3.5.toml",
        include_str!("../../scenarios/fig-3.5.toml"),
    ),
    (
        "scenarios/fig-3.7.toml",
        include_str!("../../scenarios/fig-3.7.toml"),
    ),
    (
        "scenarios/fig-3.9.toml",
        include_str!("../../scenarios/fig-3.9.toml"),
    ),
    (
        "scenarios/fig-3.11.toml",
        include_str!("../../scenarios/fig-3.11.toml"),
    ),
    (
        "scenarios/fig-4.2a.toml",
        include_str!("../../scenarios/fig-4.2a.toml"),
    ),
    (
        "scenarios/fig-4.2b.toml",
        include_str!("../../scenarios/fig-4.2b.toml"),
    ),
    (
        "scenarios/fig-5.2.toml",
        include_str!("../../scenarios/fig-5.2.toml"),
    ),
    (
        "scenarios/fig-5.5.toml",
        include_str!("../../scenarios/fig-5.5.toml"),
    ),
    (
        "scenarios/fig-5.7.toml",
        include_str!("../../scenarios/fig-5.7.toml"),
    ),
    (
        "scenarios/fig-5.9.toml",
        include_str!("../../scenarios/fig-5.9.toml"),
    ),
    (
        "scenarios/fig-5.11.toml",
        include_str!("../../scenarios/fig-5.11.toml"),
    ),
    (
        "scenarios/fig-5.13.toml",
        include_str!("../../scenarios/fig-5.13.toml"),
    ),
    (
        "scenarios/tracking.toml",
        include_str!("../../scenarios/tracking.toml"),
    ),
    (
        "scenarios/validity-speed.toml",
        include_str!("../../scenarios/validity-speed.toml"),
    ),
    (
        "scenarios/validity-feet.toml",
        include_str!("../../scenarios/validity-feet.toml"),
    ),
    (
        "scenarios/validity-frame.toml",
        include_str!("../../scenarios/validity-frame.toml"),
    ),
    (
        "scenarios/envelope-speed.toml",
        include_str!("../../scenarios/envelope-speed.toml"),
    ),
    (
        "scenarios/rimless.toml",
        include_str!("../../scenarios/rimless.toml"),
    ),
    (
        "scenarios/tipping.toml",
        include_str!("../../scenarios/tipping.toml"),
    ),
];

/// The jobs of every embedded scenario whose name (or `name[case]`, or
/// file) matches the glob `pattern`, in catalog order; all without one.
pub fn catalog(pattern: Option<&str>) -> Result<Vec<Job>, Error> {
    catalog_with(pattern, Options::default())
}

/// As [`catalog`], read with `options` (`--full` keeps the long claims).
pub fn catalog_with(pattern: Option<&str>, options: Options) -> Result<Vec<Job>, Error> {
    let glob = pattern.map(glob_pattern).transpose()?;
    let mut jobs = Vec::new();
    for (file, text) in CATALOG {
        for job in Scenario::parse_with(text, file, options)? {
            // A job's own name matches literally too: `[case]` is a glob class.
            if glob.as_ref().is_none_or(|p| {
                p.matches(&job.scenario.name) || p.matches(&job.name) || p.matches(file)
            }) || pattern == Some(job.name.as_str())
            {
                jobs.push(job);
            }
        }
    }
    Ok(jobs)
}

fn glob_pattern(p: &str) -> Result<glob::Pattern, Error> {
    glob::Pattern::new(p).map_err(|e| Error::Argument {
        flag: "--scenarios",
        value: p.to_string(),
        message: format!("not a glob pattern: {e}"),
    })
}

/// What `--scenarios GLOB` selects: the scenario files the glob matches on
/// disk, or else the embedded scenarios whose names it matches; the whole
/// embedded catalog without a glob. Matching nothing is an error.
pub fn select(pattern: Option<&str>, options: Options) -> Result<Vec<Job>, Error> {
    let Some(p) = pattern else {
        return catalog_with(None, options);
    };
    glob_pattern(p)?;
    let files: Vec<std::path::PathBuf> = glob::glob(p)
        .map_err(|e| Error::Argument {
            flag: "--scenarios",
            value: p.to_string(),
            message: format!("not a glob pattern: {e}"),
        })?
        .filter_map(Result::ok)
        .filter(|f| f.is_file())
        .collect();
    if !files.is_empty() {
        return load_files(&files, options);
    }
    let jobs = catalog_with(Some(p), options)?;
    if jobs.is_empty() {
        let names: Vec<String> = catalog(None)?
            .into_iter()
            .map(|j| j.scenario.name)
            .collect::<std::collections::BTreeSet<_>>()
            .into_iter()
            .collect();
        return Err(Error::Argument {
            flag: "--scenarios",
            value: p.to_string(),
            message: format!(
                "matches no scenario file and no embedded scenario; embedded: {}",
                names.join(", ")
            ),
        });
    }
    Ok(jobs)
}

/// The jobs of scenario files on disk, read with `options`.
pub fn load_files(paths: &[std::path::PathBuf], options: Options) -> Result<Vec<Job>, Error> {
    let mut jobs = Vec::new();
    for path in paths {
        let text = crate::input::read_text_capped(path, super::MAX_SCENARIO_BYTES as u64)
            .map_err(|e| Error::io(path, e))?;
        jobs.extend(Scenario::parse_with(
            &text,
            &path.display().to_string(),
            options,
        )?);
    }
    Ok(jobs)
}
