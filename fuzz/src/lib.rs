//! Helpers shared by the fuzz targets.
//!
//! libfuzzer-sys installs a panic hook that aborts on *every* panic, also on one that
//! the library under test catches itself (the glTF loader runs inside `catch_unwind`, so a
//! panic there comes back as `LoadError::Invalid { problem: "malformed glTF (the parser
//! failed)" }` and never reaches the caller). Such a caught panic is still a bug worth
//! seeing, so by default it aborts and is a finding like any other.
//!
//! Once a caught panic has been recorded under `fuzz/regressions/`, its location can be
//! listed in `fuzz/known_panics.txt` (one `path-suffix:line` a line, `#` comments) so
//! that fuzzing goes on past it: a panic at a listed location is left to the library's
//! `catch_unwind`. A listed panic that escapes the library still aborts (libfuzzer-sys
//! wraps each run in `catch_unwind` and aborts on an unwind), so nothing escaping is hidden.
//! `WHITTED_FUZZ_KNOWN_PANICS=/path/to/file` names another list; `=none` lists nothing.

use std::sync::Once;
use std::sync::atomic::{AtomicU64, Ordering};

/// How many panics at listed locations were left to the library's `catch_unwind`.
pub static KNOWN_PANICS: AtomicU64 = AtomicU64::new(0);

/// The listed locations: `path-suffix:line` each.
fn known_locations() -> Vec<String> {
    let path = std::env::var("WHITTED_FUZZ_KNOWN_PANICS")
        .unwrap_or_else(|_| concat!(env!("CARGO_MANIFEST_DIR"), "/known_panics.txt").to_string());
    if path == "none" {
        return Vec::new();
    }
    std::fs::read_to_string(&path)
        .unwrap_or_default()
        .lines()
        .map(|l| l.split('#').next().unwrap_or("").trim().to_string())
        .filter(|l| !l.is_empty())
        .collect()
}

/// Wraps libfuzzer-sys's aborting panic hook so that panics at the locations in
/// `known_panics.txt` do not abort. Call at the top of every target (runs once).
pub fn install_panic_hook() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let known = known_locations();
        if known.is_empty() {
            return;
        }
        let aborting = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if let Some(location) = info.location() {
                let here = format!("{}:{}", location.file(), location.line());
                if known.iter().any(|k| here.ends_with(k.as_str())) {
                    KNOWN_PANICS.fetch_add(1, Ordering::Relaxed);
                    return;
                }
            }
            aborting(info);
        }));
    });
}

/// The command line that the `cli` target parses: `whitted` and then the input split
/// on NUL bytes when it has any, else on ASCII whitespace; each piece lossy UTF-8.
pub fn cli_args(data: &[u8]) -> Vec<String> {
    let mut args = vec!["whitted".to_string()];
    if data.contains(&0) {
        args.extend(data.split(|&b| b == 0).map(|s| String::from_utf8_lossy(s).into_owned()));
    } else {
        args.extend(
            data.split(|b| b.is_ascii_whitespace())
                .filter(|s| !s.is_empty())
                .map(|s| String::from_utf8_lossy(s).into_owned()),
        );
    }
    args
}

/// The animation time that the `gltf_posed` target poses at, from the input's first
/// byte (and, for bytes from 0xF0 up, the next 8), and the rest of the input: the glTF file.
///
/// - `0x00..=0xEF`: `b / 16` seconds, 0 to 14.9375 in sixteenths (most sample
///   animations run a few seconds; the loader clamps to each animation's keys).
/// - `0xF0`: the next 8 bytes as a little-endian `f64` (NaN, infinities, negatives, huge).
/// - `0xF1..=0xFF`: one of a few edge values.
pub fn posed_input(data: &[u8]) -> Option<(f64, &[u8])> {
    let (&first, rest) = data.split_first()?;
    Some(match first {
        0x00..=0xEF => (f64::from(first) / 16.0, rest),
        0xF0 => {
            let (bits, rest) = rest.split_first_chunk::<8>()?;
            (f64::from_le_bytes(*bits), rest)
        }
        _ => {
            const EDGES: [f64; 15] = [
                -1.0,
                -0.0,
                f64::MIN_POSITIVE,
                1e-300,
                1e300,
                f64::MAX,
                f64::MIN,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::NAN,
                1.0 / 3.0,
                0.999_999_999,
                1.000_000_001,
                1e9,
                -1e9,
            ];
            (EDGES[usize::from(first - 0xF1)], rest)
        }
    })
}
