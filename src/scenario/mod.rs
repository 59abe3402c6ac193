//! Scenario files (`scenarios/*.toml`): one thesis simulation each — the
//! robot, the inputs, which models run, and what the harness claims about
//! them as tolerances with expected verdicts.
//!
//! A file is parsed strictly (unknown fields are errors that name the line and
//! the field), then checked for values serde cannot check (`checks.rs`:
//! positive durations, carriage positions within the travel, runs that compare
//! something). A file may hold `[[case]]` tables or a [`grid`]: each case is
//! merged over the file's own tables and becomes one job, so a parameter study
//! is one scenario (thesis Figs. 3.7–3.12). `catalog.rs` holds the embedded
//! scenarios and what `--scenarios` selects.

mod catalog;
mod checks;
mod envelope;
pub mod grid;
mod job;
mod parse;
mod run_id;
mod spec;

pub use catalog::{catalog, catalog_with, load_files, select, CATALOG};
pub(crate) use checks::MIN_LANDING_LOG_RATE;
pub use envelope::{EnvelopeSpec, Scale, Search};
pub use job::{file_stem, Claim, Job};
pub use parse::Options;
pub(crate) use parse::MAX_SCENARIO_BYTES;
pub use run_id::{run_colour, RunId, MUJOCO, RIMLESS, TIPPING};
pub use spec::{
    CarriageSpec, Comparison, DynamicSpec, Expected, Metric, Quantity, ReducedKind, Scenario,
    StaticSpec, ThesisRange, THESIS,
};
