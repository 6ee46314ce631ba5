//! `whitted_analysis::diff::decode_exr` on arbitrary bytes and, when it decodes, the
//! `whitted diff` metrics of the image against itself: beauty (`""`) and every channel
//! (`"all"`). An `Err` is fine; a panic, an abort, a hang or an OOM is a finding.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use whitted_analysis::diff;

fuzz_target!(|data: &[u8]| {
    whitted_fuzz::install_panic_hook();
    if let Ok(image) = diff::decode_exr(data, Path::new("fuzz.exr")) {
        let _ = diff::compare(&image, &image, "");
        let _ = diff::compare(&image, &image, "all");
    }
});
