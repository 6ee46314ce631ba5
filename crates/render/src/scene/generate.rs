//! Generated scenes for benchmarks: a terrain of any number of triangles, written as a
//! binary glTF (.glb) so that a benchmark of it measures the whole path a user's file
//! takes, loading included.
//!
//! The terrain is a square heightfield of `k x k` quads (`2 k^2` triangles, `k` chosen
//! so that this is nearest the count asked for) over 200 m, its height a sum of three
//! sine waves (no randomness: the same count gives the same file on every machine), with
//! analytic normals, one Phong material, a camera looking down on it from the south and
//! two lights: a sun (directional) and a lamp (point) above the middle.

use serde_json::json;

/// Side of the square terrain, meters.
const SIZE: f32 = 200.0;

/// The terrain's height and its gradient at `(x, z)`.
fn height(x: f32, z: f32) -> (f32, f32, f32) {
    let (a, b, c) = (0.11 * x + 0.3, 0.07 * z, 0.31 * x + 0.23 * z);
    let (d, e) = (1.3 * x, 1.1 * z);
    let y = 6.0 * a.sin() * b.cos() + 2.5 * c.sin() + 0.8 * d.sin() * e.sin();
    let dx = 6.0 * 0.11 * a.cos() * b.cos() + 2.5 * 0.31 * c.cos() + 0.8 * 1.3 * d.cos() * e.sin();
    let dz = -6.0 * 0.07 * a.sin() * b.sin() + 2.5 * 0.23 * c.cos() + 0.8 * 1.1 * d.sin() * e.cos();
    (y, dx, dz)
}

/// Quads per side for about `n_triangles` triangles (at least one quad).
pub fn terrain_side(n_triangles: u64) -> u32 {
    ((n_triangles as f64 / 2.0).sqrt().round() as u32).clamp(1, 1 << 15)
}

/// The terrain of about `n_triangles` triangles (exactly `2 * terrain_side(n)^2`) as a
/// .glb file's bytes.
pub fn terrain_glb(n_triangles: u64) -> Vec<u8> {
    let k = terrain_side(n_triangles) as usize;
    let n_vertices = (k + 1) * (k + 1);
    let mut bin: Vec<u8> = Vec::with_capacity(n_vertices * 24 + k * k * 24);
    let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
    let coord = |i: usize| (i as f32 / k as f32 - 0.5) * SIZE;
    for j in 0..=k {
        for i in 0..=k {
            let (x, z) = (coord(i), coord(j));
            let p = [x, height(x, z).0, z];
            for a in 0..3 {
                lo[a] = lo[a].min(p[a]);
                hi[a] = hi[a].max(p[a]);
            }
            p.iter().for_each(|v| bin.extend_from_slice(&v.to_le_bytes()));
        }
    }
    let normals_at = bin.len();
    for j in 0..=k {
        for i in 0..=k {
            let (_, dx, dz) = height(coord(i), coord(j));
            let len = (dx * dx + 1.0 + dz * dz).sqrt();
            [-dx / len, 1.0 / len, -dz / len].iter().for_each(|v| bin.extend_from_slice(&v.to_le_bytes()));
        }
    }
    let indices_at = bin.len();
    let row = k + 1;
    for j in 0..k {
        for i in 0..k {
            let (a, b, c, d) = (j * row + i, j * row + i + 1, (j + 1) * row + i, (j + 1) * row + i + 1);
            // Counter-clockwise seen from above (+y): a, c, b and b, c, d.
            for v in [a, c, b, b, c, d] {
                bin.extend_from_slice(&(v as u32).to_le_bytes());
            }
        }
    }
    let total = bin.len();
    // The camera: 130 m south, 60 m up, looking at the middle (glTF cameras look down -z;
    // a rotation about x by `pitch` turns -z to (0, sin pitch, -cos pitch)).
    let pitch = -(60.0f32).atan2(130.0);
    let sun_pitch = -0.9f32;
    let json = json!({
        "asset": {"version": "2.0", "generator": format!("whitted {} terrain generator", env!("CARGO_PKG_VERSION"))},
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": [
            {"type": "directional", "name": "sun", "color": [1.0, 0.95, 0.9], "intensity": 1.0},
            {"type": "point", "name": "lamp", "color": [1.0, 0.9, 0.7], "intensity": 800.0}
        ]}},
        "scene": 0,
        "scenes": [{"nodes": [0, 1, 2, 3], "extras": {"whitted": {"width": 1920, "height": 1080}}}],
        "nodes": [
            {"name": "terrain", "mesh": 0},
            {"name": "camera", "camera": 0, "translation": [0.0, 60.0, 130.0],
             "rotation": [(pitch / 2.0).sin(), 0.0, 0.0, (pitch / 2.0).cos()]},
            {"name": "sun", "extensions": {"KHR_lights_punctual": {"light": 0}},
             "rotation": [(sun_pitch / 2.0).sin(), 0.0, 0.0, (sun_pitch / 2.0).cos()]},
            {"name": "lamp", "extensions": {"KHR_lights_punctual": {"light": 1}}, "translation": [10.0, 30.0, 20.0]}
        ],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.1, "aspectRatio": 16.0 / 9.0}}],
        "meshes": [{"name": "terrain", "primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2, "material": 0}]}],
        "materials": [{"name": "ground",
            "pbrMetallicRoughness": {"baseColorFactor": [0.55, 0.5, 0.42, 1.0], "metallicFactor": 0.0},
            "extras": {"whitted_phong": {"kd": [0.55, 0.5, 0.42], "ks": 0.15, "shininess": 20}}}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": n_vertices, "type": "VEC3", "min": lo, "max": hi},
            {"bufferView": 1, "componentType": 5126, "count": n_vertices, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5125, "count": k * k * 6, "type": "SCALAR"}
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": normals_at, "target": 34962},
            {"buffer": 0, "byteOffset": normals_at, "byteLength": indices_at - normals_at, "target": 34962},
            {"buffer": 0, "byteOffset": indices_at, "byteLength": total - indices_at, "target": 34963}
        ],
        "buffers": [{"byteLength": total}]
    });
    glb(json.to_string().into_bytes(), bin)
}

/// A .glb container: the 12-byte header, the JSON chunk padded with spaces and the
/// binary chunk padded with zeros, each to 4 bytes (glTF 2.0, section 4.4).
fn glb(mut json: Vec<u8>, mut bin: Vec<u8>) -> Vec<u8> {
    json.resize(json.len().next_multiple_of(4), b' ');
    bin.resize(bin.len().next_multiple_of(4), 0);
    let length = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(length);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(length as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The file loads as a scene of exactly `2 k^2` triangles with its camera and both
    /// lights, and its normals are the heightfield's: unit length and upward.
    #[test]
    fn terrain_loads_with_the_triangles_asked_for() {
        for n in [2u64, 1000, 20_000] {
            let k = terrain_side(n) as usize;
            let scene = crate::scene::gltf::load_slice(&terrain_glb(n), "terrain.glb", None).unwrap();
            assert_eq!(scene.n_triangles(), 2 * k * k, "{n}");
            assert_eq!((scene.cameras.len(), scene.lights.len()), (1, 2));
            let normals = scene.meshes[0].normals().unwrap();
            assert!(normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-5 && n.y > 0.0));
        }
        assert_eq!(terrain_side(1000), 22);
        assert_eq!(terrain_side(10_000_000), 2236);
    }
}
