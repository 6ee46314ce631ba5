//! Small glTF files built in memory for the loader's unit tests.

use base64::Engine as _;
use glam::Vec3;

use crate::scene::Scene;

/// A glTF file with one buffer of `floats` (f32, little-endian) then `indices` (u16)
/// as a data URI, and the given JSON members spliced in.
pub fn gltf_with(floats: &[f32], indices: &[u16], members: &str) -> Vec<u8> {
    let mut bytes: Vec<u8> = floats.iter().flat_map(|f| f.to_le_bytes()).collect();
    bytes.extend(indices.iter().flat_map(|i| i.to_le_bytes()));
    let b64 = base64::engine::general_purpose::STANDARD.encode(&bytes);
    format!(
        r#"{{"asset": {{"version": "2.0"}}, {members},
        "buffers": [{{"byteLength": {}, "uri": "data:application/octet-stream;base64,{b64}"}}]}}"#,
        bytes.len()
    )
    .into_bytes()
}

/// A render-space point back in the file's world space.
pub fn world(scene: &Scene, p: Vec3) -> Vec3 {
    (p.as_dvec3() + scene.render_origin).as_vec3()
}

pub const TRIANGLE: [f32; 9] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];

pub fn triangle_file(nodes: &str, extra: &str) -> Vec<u8> {
    gltf_with(
        &TRIANGLE,
        &[],
        &format!(
            r#""scene": 0, "scenes": [{{"nodes": [0]}}], "nodes": {nodes},
            "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}}}]}}],
            "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                           "min": [0, 0, 0], "max": [1, 1, 0]}}],
            "bufferViews": [{{"buffer": 0, "byteLength": 36}}] {extra}"#
        ),
    )
}
