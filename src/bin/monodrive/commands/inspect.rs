//! `monodrive inspect`: an MCAP log's summary, and with `--check` its check.

use super::{print_json, Outcome};
use crate::cli::InspectArgs;
use monodrive::recording::inspect;
use monodrive::Error;

/// Prints a log's summary, or with --check its check.
pub(crate) fn run(a: &InspectArgs) -> Result<Outcome, Error> {
    let log = inspect::Log::read(&a.file)?;
    let check = a.check.then(|| log.check());
    // A damaged file gets its check's diagnosis, not the summary reader's error.
    let summary = match (log.summary(), &check) {
        (Ok(summary), _) => Some(summary),
        (Err(_), Some(c)) if !c.problems.is_empty() => None,
        (Err(e), _) => return Err(e),
    };
    if a.json {
        let out = serde_json::json!({ "summary": summary, "check": check });
        print_json(&out);
    } else {
        if let Some(summary) = &summary {
            print!("{summary}");
        }
        if let Some(c) = &check {
            println!(
                "check: {} messages read, {} decoded with their schema, {} index entries; {}",
                c.messages,
                c.decoded,
                c.indexed,
                if c.problems.is_empty() {
                    "valid".to_string()
                } else {
                    format!("{} problem(s):", c.problems.len())
                }
            );
            for p in &c.problems {
                println!("  {p}");
            }
        }
    }
    Ok(if check.is_none_or(|c| c.problems.is_empty()) {
        Outcome::Ok
    } else {
        Outcome::CheckFailed
    })
}
