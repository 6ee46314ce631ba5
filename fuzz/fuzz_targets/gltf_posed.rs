//! `whitted::scene::gltf::load_slice_with` with `LoadOptions { time: Some(t) }`: the
//! animation sampling (node TRS channels, skins, morph weights). The first byte (or 9)
//! picks `t` (see `whitted_fuzz::posed_input`); the rest is the .gltf or .glb file.
#![no_main]

use libfuzzer_sys::fuzz_target;
use whitted::scene::gltf::{LoadOptions, load_slice_with};

fuzz_target!(|data: &[u8]| {
    whitted_fuzz::install_panic_hook();
    let Some((time, file)) = whitted_fuzz::posed_input(data) else { return };
    let _ = load_slice_with(file, "fuzz.gltf", None, &LoadOptions { time: Some(time) });
});
