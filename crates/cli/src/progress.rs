//! What the binary shows while a job runs: the scene's notes, what the render leaves
//! out, the stability audit, a study's steps, and a progress bar once a render has run
//! for a second. `--quiet` keeps all of it off stderr.

use std::sync::Mutex;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use whitted::job::{Observer, Prepared, Summary};

/// A render shows its bar only after running this long.
const BAR_AFTER: Duration = Duration::from_secs(1);

/// The terminal's [`Observer`].
pub struct Terminal {
    quiet: bool,
    /// The render under way, if any.
    bar: Mutex<Option<Bar>>,
}

/// A render's bar: hidden until the render has run for [`BAR_AFTER`].
struct Bar {
    bar: ProgressBar,
    start: Instant,
    shown: bool,
}

impl Terminal {
    pub fn new(quiet: bool) -> Self {
        Self { quiet, bar: Mutex::new(None) }
    }

    fn note(&self, line: &str) {
        if !self.quiet {
            eprintln!("whitted: {}", printable(line));
        }
    }
}

/// `text` with its control characters (from names in a file: escape sequences, line
/// breaks) written as `\u{1b}`, so that a message stays one line and cannot drive the
/// terminal.
pub fn printable(text: &str) -> String {
    text.chars().map(|c| if c.is_control() { c.escape_unicode().to_string() } else { c.to_string() }).collect()
}

impl Observer for Terminal {
    fn prepared(&self, prepared: &Prepared) {
        for note in &prepared.scene.notes {
            self.note(&format!("note: {note}"));
        }
        let left_out = prepared.left_out();
        if !left_out.is_empty() {
            self.note(&format!("left out: {}", left_out.join("; ")));
        }
    }

    fn render_started(&self, n_tiles: usize) {
        // The build is done: what it freed goes back before the film is filled.
        crate::return_freed_memory();
        if self.quiet {
            return;
        }
        let bar = ProgressBar::with_draw_target(Some(n_tiles as u64), ProgressDrawTarget::hidden());
        bar.set_style(
            ProgressStyle::with_template("{spinner} rendering [{bar:40}] {percent:>3}% {elapsed_precise} (eta {eta})")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        *self.bar.lock().unwrap_or_else(|e| e.into_inner()) = Some(Bar { bar, start: Instant::now(), shown: false });
    }

    fn tiles_done(&self, done: usize, _n_tiles: usize) {
        let mut guard = self.bar.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(b) = guard.as_mut() {
            if !b.shown && b.start.elapsed() >= BAR_AFTER {
                b.bar.set_draw_target(ProgressDrawTarget::stderr());
                b.shown = true;
            }
            b.bar.set_position(done as u64);
        }
    }

    fn render_finished(&self) {
        if let Some(b) = self.bar.lock().unwrap_or_else(|e| e.into_inner()).take() {
            b.bar.finish_and_clear();
        }
    }

    fn finished(&self, summary: &Summary) {
        for note in &summary.notes {
            self.note(&format!("note: {note}"));
        }
        if !summary.audit.is_empty() {
            // The audit is printed even with --quiet: it says the image is not what the
            // model asks for.
            eprintln!("whitted: audit: {}", summary.audit_line());
        }
    }

    fn step(&self, what: &str) {
        self.note(&format!("study: {what}"));
    }

    fn interrupted(&self) -> bool {
        crate::signals::caught().is_some()
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn control_characters_are_escaped() {
        assert_eq!(super::printable("a\u{1b}[31mb\nc"), "a\\u{1b}[31mb\\u{a}c");
        assert_eq!(super::printable("plain 'name' é"), "plain 'name' é");
    }
}
