//! The `monodrive` command line: a thin layer over the library. `cli` holds the
//! clap types, `commands` dispatches to one `run` per subcommand.

mod cli;
mod commands;

use commands::Outcome;
use std::process::ExitCode;

/// The exit status of each outcome (listed in `--help` and the README); 1 is an
/// error, 2 clap's usage errors.
fn exit_code(outcome: Outcome) -> ExitCode {
    ExitCode::from(match outcome {
        Outcome::Ok => 0,
        Outcome::NotAsExpected => 3,
        Outcome::BaselineMoved => 4,
        Outcome::CheckFailed => 5,
        Outcome::Interrupted => 130,
    })
}

fn main() -> ExitCode {
    // A closed stdout (`monodrive plan --json | head -1`) ends the process
    // quietly, as for other command-line tools, instead of a panic in println!.
    #[cfg(unix)]
    // SAFETY: restores the default disposition of SIGPIPE before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    match commands::run(cli::Cli::parse_args()) {
        Ok(outcome) => exit_code(outcome),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
