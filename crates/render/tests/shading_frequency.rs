//! `--shading pixel|vertex|face` end to end: one triangle (-1, -1, 0), (2, -1, 0),
//! (-1, 2, 0), centroid at the origin, classic diffuse kd 1, under a point light of 1 at
//! (0.5, 0.3, 1), seen straight down from (0, 0, 5) (33x33 pixels, yfov 0.5: the centre
//! pixel sees the centroid). With N = +z and the light 1 above the plane, a point p
//! gets `kd I (N·L) / d² = 1 / d³`, d = |light - p|. The references are that formula at
//! the points each frequency evaluates.

use base64::Engine as _;
use whitted::film::FilmSpec;
use whitted::integrator::{Frequency, Settings, render};
use whitted::scene::gltf::load_slice;
use whitted_geometry::{Accel, BvhQuality};

const LIGHT: [f64; 3] = [0.5, 0.3, 1.0];
const VERTICES: [[f64; 3]; 3] = [[-1.0, -1.0, 0.0], [2.0, -1.0, 0.0], [-1.0, 2.0, 0.0]];

fn lit(p: [f64; 3]) -> f64 {
    let d = ((LIGHT[0] - p[0]).powi(2) + (LIGHT[1] - p[1]).powi(2) + (LIGHT[2] - p[2]).powi(2)).sqrt();
    1.0 / (d * d * d)
}

/// The diffuse layer at pixels `(x, 16)` for `xs`, rendered at `shading`.
fn diffuse(shading: Frequency, xs: &[u32]) -> Vec<f64> {
    let positions: Vec<f32> = VERTICES.iter().flatten().map(|&v| v as f32).collect();
    let bytes: Vec<u8> = positions.iter().flat_map(|f| f.to_le_bytes()).collect();
    let b64 = base64::engine::general_purpose::STANDARD.encode(&bytes);
    let file = format!(
        r#"{{"asset": {{"version": "2.0"}},
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {{"KHR_lights_punctual": {{"lights": [{{"type": "point", "intensity": 1}}]}}}},
        "scene": 0,
        "scenes": [{{"nodes": [0, 1, 2], "extras": {{"whitted": {{"ambient": 0}}}}}}],
        "nodes": [{{"mesh": 0}}, {{"camera": 0, "translation": [0, 0, 5]}},
                  {{"translation": [{}, {}, {}], "extensions": {{"KHR_lights_punctual": {{"light": 0}}}}}}],
        "cameras": [{{"type": "perspective", "perspective": {{"yfov": 0.5, "znear": 0.1}}}}],
        "materials": [{{"extras": {{"whitted_phong": {{"kd": 1, "ks": 0}}}}}}],
        "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}, "material": 0}}]}}],
        "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [-1, -1, 0], "max": [2, 2, 0]}}],
        "bufferViews": [{{"buffer": 0, "byteLength": 36}}],
        "buffers": [{{"byteLength": 36, "uri": "data:application/octet-stream;base64,{b64}"}}]}}"#,
        LIGHT[0], LIGHT[1], LIGHT[2]
    );
    let mut scene = load_slice(file.as_bytes(), "triangle.gltf", None).unwrap();
    let camera = scene.cameras[0].clone();
    let accel = Accel::build(std::mem::take(&mut scene.meshes), BvhQuality::Medium);
    let settings = Settings { shading, ..Settings::with_depth(0) };
    let r = render(&scene, &accel, &camera, &FilmSpec::new(33, 33), &settings, &|_, _| {});
    xs.iter().map(|&x| r.film.get(x, 16).diffuse.r as f64).collect()
}

fn close(got: f64, want: f64, what: &str) {
    assert!(((got - want) / want).abs() < 1e-4, "{what}: {got} against {want}");
}

/// Pixel shading evaluates at the hit: at the centroid, `lit(0, 0, 0)`. Vertex (Gouraud)
/// shading interpolates the three vertices' values by the hit's barycentrics, 1/3 each
/// there; face (flat) shading gives every pixel on the triangle the centroid's value.
#[test]
fn each_frequency_evaluates_where_it_says() {
    let centroid = lit([0.0; 3]);
    let corners: f64 = VERTICES.iter().map(|&v| lit(v)).sum::<f64>() / 3.0;
    assert!((centroid - corners).abs() > 0.1 * centroid, "the test must tell them apart");
    close(diffuse(Frequency::Pixel, &[16])[0], centroid, "pixel at the centroid");
    close(diffuse(Frequency::Vertex, &[16])[0], corners, "vertex at the centroid");
    let face = diffuse(Frequency::Face, &[16, 20, 22]);
    for v in face {
        close(v, centroid, "face");
    }
    let pixel = diffuse(Frequency::Pixel, &[22])[0];
    assert!((pixel - centroid).abs() > 0.01 * centroid, "pixel shading varies across the triangle");
}
