//! The `whitted` binary's code, as a library so that its fuzz targets and tests reach the
//! command line's parser: parse the flags, run the command, print one error line on
//! failure with the exit code of its kind (README, "Exit codes"). The commands themselves
//! live in the `whitted` and `whitted-analysis` libraries; this crate only turns flags
//! into jobs and results into terminal output.

pub mod cli;
pub mod exit;
mod progress;
mod signals;

use std::process::ExitCode;

/// Runs the command line of this process and says how it ended.
pub fn main() -> ExitCode {
    // First, before any other thread starts: every thread inherits the signal mask.
    signals::watch();
    // A panic is a bug: said in one line. The loader's, which it catches and reports as
    // an error of the file, is not said twice.
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if whitted::scene::gltf::catching_panics() {
            return;
        }
        if std::env::var_os("RUST_BACKTRACE").is_some() {
            return default_hook(info);
        }
        let message = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_default();
        let at = info.location().map(|l| format!(" at {}:{}", l.file(), l.line())).unwrap_or_default();
        eprintln!("whitted: internal error (a bug; please report it): {}{at}", progress::printable(&message));
    }));
    match cli::run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("whitted: {}", progress::printable(&format!("{e:#}")));
            ExitCode::from(exit::code(&e, signals::caught()))
        }
    }
}

/// Hands the memory the allocator holds free back to the system (glibc's
/// `malloc_trim`), called when a render starts, after the BVH build.
///
/// glibc raises its threshold for giving a block its own mapping to the size of each
/// mapped block freed (up to 32 MiB); blocks below it then come from its heaps (one per
/// thread that allocates) and stay with the process when freed. The build frees
/// hundreds of megabytes of such blocks (the parts built in parallel, the gather's
/// scratch), which stayed in the process beside the film: big at 1280x720 to EXR peaked
/// at 463-474 MiB, 359-372 MiB with the trim (docs/performance.md). Fixing the threshold
/// instead (`mallopt`) made every large block fresh pages: 5-7% slower.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
pub(crate) fn return_freed_memory() {
    // SAFETY: malloc_trim only releases free memory of the allocator's own heaps.
    unsafe {
        libc::malloc_trim(0);
    }
}

#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
pub(crate) fn return_freed_memory() {}
