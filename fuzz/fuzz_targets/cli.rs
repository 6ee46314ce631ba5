//! `whitted_cli::cli::parse` (clap, parse only, nothing runs) on `whitted` followed by the
//! input split into arguments: on NUL bytes when it has any, else on whitespace (see
//! `whitted_fuzz::cli_args`). A usage error is fine; a panic is a finding.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    whitted_fuzz::install_panic_hook();
    let args = whitted_fuzz::cli_args(data);
    let _ = whitted_cli::cli::parse(&args);
});
