//! Ctrl-C (SIGINT) and SIGTERM. Both signals are blocked in every thread (the mask is set
//! before any other thread starts, and threads inherit it) and taken by one thread of
//! their own with `sigwait`, so nothing runs in a signal handler.
//!
//! On a signal the watcher removes every temporary output file
//! ([`whitted::output::abandon_temporaries`], which also waits for a set of outputs
//! being renamed into place to finish) and ends the process with 128 + the signal:
//! every previous output is as it was. Under `render --partial` the first signal
//! instead asks the render to stop after the rows under way and write what it has
//! (marked partial); a second one ends the process at once as above. A signal that the
//! parent process ignores (a background job of a shell script) stays ignored.

use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};

/// The signal that arrived, 0 for none.
static CAUGHT: AtomicI32 = AtomicI32::new(0);

/// The signal that interrupted the run, if one did (under `--partial`, where the run
/// goes on to write what it has).
pub fn caught() -> Option<i32> {
    match CAUGHT.load(Ordering::Relaxed) {
        0 => None,
        s => Some(s),
    }
}

/// Whether [`watch`] was started for a run that keeps a partial image.
static KEEP_PARTIAL: AtomicBool = AtomicBool::new(false);

/// Whether the first signal asks the render to stop and write what it has (`render
/// --partial`) instead of ending the process at once.
pub fn keep_partial(keep: bool) {
    KEEP_PARTIAL.store(keep, Ordering::Relaxed);
}

/// Blocks SIGINT and SIGTERM in this thread (and so in every thread started after) and
/// starts the thread that takes them. Call first, before any other thread starts.
#[cfg(unix)]
pub fn watch() {
    // SAFETY: sigset_t is plain data that sigemptyset initialises; the calls only read
    // and write it and this thread's signal mask.
    let set = unsafe {
        let mut set: libc::sigset_t = std::mem::zeroed();
        libc::sigemptyset(&mut set);
        for signal in [libc::SIGINT, libc::SIGTERM] {
            // A signal the parent set to be ignored stays ignored: a shell script's
            // background job (`whitted ... &`) must outlive a Ctrl-C to the script.
            let mut inherited: libc::sigaction = std::mem::zeroed();
            let ignored = libc::sigaction(signal, std::ptr::null(), &mut inherited) == 0
                && inherited.sa_sigaction == libc::SIG_IGN;
            if !ignored {
                libc::sigaddset(&mut set, signal);
            }
        }
        if libc::pthread_sigmask(libc::SIG_BLOCK, &set, std::ptr::null_mut()) != 0 {
            return;
        }
        set
    };
    let started = std::thread::Builder::new().name("signals".into()).spawn(move || {
        loop {
            let mut signal = 0;
            // SAFETY: `set` is initialised above and `signal` is a valid place to write.
            if unsafe { libc::sigwait(&set, &mut signal) } != 0 {
                continue;
            }
            let first = CAUGHT.compare_exchange(0, signal, Ordering::Relaxed, Ordering::Relaxed).is_ok();
            if first && KEEP_PARTIAL.load(Ordering::Relaxed) {
                eprintln!(
                    "{}whitted: {}: stopping after the rows under way to write the partial image (again to stop at once)",
                    fresh_line(),
                    name(signal)
                );
                continue;
            }
            stop_now(signal);
        }
    });
    if started.is_err() {
        // Without the watcher the signals must not stay blocked: the default action
        // (ending the process) is better than none.
        // SAFETY: as above.
        unsafe {
            libc::pthread_sigmask(libc::SIG_UNBLOCK, &set, std::ptr::null_mut());
        }
    }
}

#[cfg(not(unix))]
pub fn watch() {}

/// Removes the temporary files and ends the process with 128 + `signal`.
fn stop_now(signal: i32) -> ! {
    // Held until the process ends: no temporary file is made after this, and a set of
    // outputs being renamed has finished.
    let _lock = whitted::output::abandon_temporaries();
    eprintln!("{}whitted: {}: stopped; previous outputs are unchanged", fresh_line(), name(signal));
    std::process::exit(i32::from(crate::exit::interrupted(signal)))
}

/// The signal's name as users know it.
fn name(signal: i32) -> String {
    match signal {
        2 => "interrupted (SIGINT)".into(),
        15 => "terminated (SIGTERM)".into(),
        s => format!("signal {s}"),
    }
}

/// On a terminal, what clears the line a progress bar may be drawn on.
fn fresh_line() -> &'static str {
    use std::io::IsTerminal;
    if std::io::stderr().is_terminal() { "\r\x1b[2K" } else { "" }
}
