//! The `whitted` binary: parse the command line, run the command, print one error line
//! on failure. The commands themselves live in the `whitted` and `whitted-analysis`
//! libraries; this crate only turns flags into jobs and results into terminal output.

mod cli;
mod progress;

use std::process::ExitCode;

fn main() -> ExitCode {
    match cli::run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("whitted: {e:#}");
            ExitCode::FAILURE
        }
    }
}
