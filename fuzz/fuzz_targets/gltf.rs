//! `whitted::scene::gltf::load_slice` on arbitrary bytes (.gltf JSON or .glb), rest pose,
//! no base folder (only `data:` URIs and the GLB binary chunk). An `Err` is fine; a panic,
//! an abort, a hang or running out of memory is a finding.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    whitted_fuzz::install_panic_hook();
    let _ = whitted::scene::gltf::load_slice(data, "fuzz.gltf", None);
});
