//! `monodrive inspect`: an MCAP log's summary, and with `--check` its check.

use super::print_json;
use crate::cli::InspectArgs;
use monodrive::recording::inspect;
use monodrive::Error;

/// Prints a log's summary, or with --check its check; false when the check finds problems.
pub(crate) fn run(a: &InspectArgs) -> Result<bool, Error> {
    let summary = inspect::summarise(&a.file)?;
    let check = a.check.then(|| inspect::check(&a.file)).transpose()?;
    if a.json {
        let out = serde_json::json!({ "summary": summary, "check": check });
        print_json(&out);
    } else {
        print!("{summary}");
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
    Ok(check.is_none_or(|c| c.problems.is_empty()))
}
