//! The `monodrive` command line: a thin layer over the library. `cli` holds the
//! clap types, `commands` dispatches to one `run` per subcommand.

mod cli;
mod commands;

use clap::Parser;
use std::process::ExitCode;

/// Exit status 0 when all is well, 2 when a verdict or a check is not as expected
/// (clap's usage errors also exit with 2), 1 on an error.
fn main() -> ExitCode {
    match commands::run(cli::Cli::parse()) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(2),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
