//! The `whitted` binary: parse the command line, run the command, print one error line
//! on failure. The commands themselves live in the `whitted` and `whitted-analysis`
//! libraries; this crate only turns flags into jobs and results into terminal output.

mod cli;
mod progress;

use std::process::ExitCode;

fn main() -> ExitCode {
    return_large_blocks_to_the_system();
    match cli::run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("whitted: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// glibc's malloc raises its threshold for giving a block its own mapping to the size of
/// each mapped block freed (up to 32 MiB); blocks below it come from its heaps and stay
/// with the process when freed. A render frees hundreds of megabytes of such blocks
/// after the BVH build (the boxes, the triangles, the parts built in parallel), which
/// then stayed in the process beside the film: big's peak was 466 MiB with the moving
/// threshold and is 318 MiB with a fixed one of 1 MiB (docs/performance.md). Blocks of
/// 1 MiB and more are few in a render and large, so mapping each costs nothing measurable.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn return_large_blocks_to_the_system() {
    // SAFETY: mallopt sets one of the allocator's parameters; called first in main,
    // before any other thread or allocation of ours exists.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 1 << 20);
    }
}

#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
fn return_large_blocks_to_the_system() {}
