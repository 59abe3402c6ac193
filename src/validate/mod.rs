//! `monodrive validate`: every scenario's models run on identical inputs
//! (in parallel, [`rayon`]), compared by the scenario's metrics, judged against
//! its tolerances, and reported ([`report`], [`plots`], [`findings`]).

pub mod baseline;
pub mod bisect;
pub mod closed_forms;
pub mod compare;
pub mod contour;
mod dynamic_job;
pub mod envelope;
pub mod findings;
pub mod format;
mod html;
mod job;
pub mod ledger;
pub mod plots;
mod record;
pub mod report;
pub mod shard;
pub mod speed_accuracy;
mod suite;
mod tally;

pub use job::{run_job, run_job_watched};
pub use record::{records, Curves, JobOutput, JobRecord, JobReport, Kind, RangeCheck, RunReport};
pub use suite::{all_as_expected, estimated_cost, validate, validate_until, AfterJob, Watch};
pub use tally::{tally, Tally};
