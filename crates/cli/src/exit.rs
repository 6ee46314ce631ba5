//! The exit codes of `whitted` (README, "Exit codes"): what kind of failure a script
//! can tell from the status alone. Each error keeps its one-line message; its code
//! comes from what it is, found by walking the error's chain.

use whitted::Error;
use whitted::job::Stop;
use whitted_analysis::Error as AnalysisError;

/// The command did what it was asked.
pub const SUCCESS: u8 = 0;
/// An input (scene, buffer, texture, EXR) is missing, unreadable or invalid.
pub const BAD_INPUT: u8 = 1;
/// The command line asks for something impossible (also clap's own code for its
/// errors).
pub const USAGE: u8 = 2;
/// An output could not be written (folder, permissions, disk, an output that is an
/// input), or the system refused a resource (threads).
pub const IO: u8 = 3;
/// A limit: the memory estimate is above `--max-memory`, the work is above what one
/// render takes on, `--time-limit` passed.
pub const LIMIT: u8 = 4;
/// `--strict`: the stability audit counted something.
pub const AUDIT: u8 = 5;
/// `diff --fail-above`: the images differ by more than the limit.
pub const DIFFERS: u8 = 6;
/// Interrupted: 128 plus the signal (130 for Ctrl-C's SIGINT, 143 for SIGTERM).
pub const INTERRUPTED_BASE: u8 = 128;

/// A usage error found after parsing (the message names the option).
#[derive(Debug)]
pub struct Usage(pub String);

impl std::fmt::Display for Usage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Usage {}

/// `diff --fail-above` exceeded.
#[derive(Debug)]
pub struct Differs(pub String);

impl std::fmt::Display for Differs {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Differs {}

/// The exit code of `error`: that of the first error in its chain whose kind is known,
/// else [`BAD_INPUT`]. `signal` is the signal that interrupted the run, if one did.
pub fn code(error: &anyhow::Error, signal: Option<i32>) -> u8 {
    error.chain().find_map(|e| kind(e, signal)).unwrap_or(BAD_INPUT)
}

fn kind(e: &(dyn std::error::Error + 'static), signal: Option<i32>) -> Option<u8> {
    if let Some(e) = e.downcast_ref::<Error>() {
        return Some(render_code(e, signal));
    }
    if let Some(e) = e.downcast_ref::<AnalysisError>() {
        return Some(match e {
            AnalysisError::Render(e) => render_code(e, signal),
            AnalysisError::Output(_) | AnalysisError::Folder { .. } | AnalysisError::Encode { .. } => IO,
            AnalysisError::Options(_) | AnalysisError::NoChannel { .. } => USAGE,
            AnalysisError::ExrTooLarge { .. } => LIMIT,
            _ => BAD_INPUT,
        });
    }
    if e.is::<whitted::LoadError>() {
        return Some(BAD_INPUT);
    }
    if e.is::<whitted::OutputError>() || e.is::<std::io::Error>() {
        return Some(IO);
    }
    if e.is::<Usage>() {
        return Some(USAGE);
    }
    if e.is::<Differs>() {
        return Some(DIFFERS);
    }
    None
}

fn render_code(e: &Error, signal: Option<i32>) -> u8 {
    match e {
        Error::Load(_) | Error::Unframeable { .. } => BAD_INPUT,
        Error::Output(_) | Error::ThreadPool(_) => IO,
        Error::ImageSize { width, height } if *width == 0 || *height == 0 => USAGE,
        Error::CameraOutOfRange { .. } | Error::NoSamples | Error::Occlusion(_) | Error::Region(_) => USAGE,
        Error::ImageSize { .. } | Error::TooManyThreads { .. } | Error::TooManySamples { .. } => LIMIT,
        Error::Memory { .. } => LIMIT,
        Error::Strict { .. } => AUDIT,
        Error::Stopped { stop: Stop::TimeLimit(_), .. } => LIMIT,
        Error::Stopped { stop: Stop::Interrupted, .. } => interrupted(signal.unwrap_or(libc_sigint())),
    }
}

/// The exit code of a run ended by `signal`.
pub fn interrupted(signal: i32) -> u8 {
    INTERRUPTED_BASE.saturating_add(u8::try_from(signal).unwrap_or(0))
}

const fn libc_sigint() -> i32 {
    2
}
