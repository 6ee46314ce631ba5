//! The `whitted` binary: parse the command line, run, print one error line on failure.

use std::process::ExitCode;

fn main() -> ExitCode {
    match whitted::cli::run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("whitted: {e:#}");
            ExitCode::FAILURE
        }
    }
}
