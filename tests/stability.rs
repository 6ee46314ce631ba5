//! Numerical stability on stiff and extreme cases (issue 3). Each test asserts an
//! invariant that a fixed epsilon, a NaN or a lost light would break; docs/stability.md
//! lists them with the measured figures.

use std::path::Path;

use serde_json::{Value, json};
use whitted::film::Film;
use whitted::integrator::{Counters, Settings, render};
use whitted::render::fill_in_defaults;
use whitted::scene::gltf::load_slice;
use whitted_geometry::{Accel, BvhQuality};

fn scene_json(name: &str) -> Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes").join(format!("{name}.gltf"));
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Renders glTF JSON at `w x h`, one sample per pixel.
fn render_json(gltf: &Value, w: u32, h: u32, max_depth: u32) -> (Film, Counters) {
    let bytes = serde_json::to_vec(gltf).unwrap();
    let mut scene = load_slice(&bytes, "variant.gltf", None).unwrap();
    fill_in_defaults(&mut scene, w as f32 / h as f32);
    let camera = scene.cameras[0].clone();
    let accel = Accel::build(std::mem::take(&mut scene.meshes), BvhQuality::Medium);
    let settings = Settings { width: w, height: h, spp: 1, max_depth, seed: 0, model: None };
    let out = render(&scene, &accel, &camera, &settings, &|_, _| {});
    (out.film, out.counters)
}

/// The scene under one root node that scales it by `s` and then moves it by `offset`;
/// point and spot intensities times s^2 so that what arrives is unchanged.
fn transformed(gltf: &Value, s: f64, offset: [f64; 3]) -> Value {
    let mut g = gltf.clone();
    let roots = g["scenes"][0]["nodes"].clone();
    let nodes = g["nodes"].as_array_mut().unwrap();
    nodes.push(json!({"name": "root", "scale": [s, s, s], "translation": offset, "children": roots}));
    let root = nodes.len() - 1;
    g["scenes"][0]["nodes"] = json!([root]);
    for light in g["extensions"]["KHR_lights_punctual"]["lights"].as_array_mut().unwrap() {
        if light["type"] != "directional" {
            let i = light.get("intensity").and_then(Value::as_f64).unwrap_or(1.0);
            light["intensity"] = json!(i * s * s);
        }
        if let Some(range) = light.get("range").and_then(Value::as_f64) {
            light["range"] = json!(range * s);
        }
    }
    g
}

/// How two renders of the same view differ: the share of pixels whose color differs by
/// more than 1% of the reference's brightest pixel, and the mean absolute difference
/// relative to the reference's mean.
fn difference(reference: &Film, other: &Film) -> (f64, f64) {
    let peak = reference.pixels.iter().map(|p| p.color.max_component()).fold(0.0f32, f32::max).min(10.0) as f64;
    let mean_ref =
        reference.pixels.iter().map(|p| p.color.luminance() as f64).sum::<f64>() / reference.pixels.len() as f64;
    let mut differing = 0;
    let mut total_abs = 0.0;
    for (a, b) in reference.pixels.iter().zip(&other.pixels) {
        let d = (a.color - b.color).to_array().iter().map(|c| c.abs() as f64).fold(0.0, f64::max);
        if d > 0.01 * peak {
            differing += 1;
        }
        total_abs += (a.color.luminance() - b.color.luminance()).abs() as f64;
    }
    let n = reference.pixels.len() as f64;
    (differing as f64 / n, total_abs / n / mean_ref)
}

/// Issue 3, scale and position: the Cornell box scaled by 1e-6 .. 1e6 (intensities by
/// s^2) and moved 1e5 away renders the same image: no acne, no leaks, no lost shadows.
/// Tolerance: at most 0.5% of pixels differ by more than 1% of the peak (silhouette
/// pixels whose center falls on the other side of an edge after rounding), and the mean
/// absolute difference is below 0.2% of the mean. Measured 2026-12-13: at most 0.08% of
/// pixels and 0.04% mean. Before the fixes this test guards, scale 1e-6 lost every
/// shadow (4% of pixels, 3% mean: a t-error bound that assumed unit directions) and the
/// 1e5 offset changed 2.6% of pixels (f32 vertices snap to 8 mm there; render space is
/// now centered on the scene).
#[test]
fn scaling_and_moving_the_scene_changes_nothing() {
    let (w, h) = (160, 120);
    let cornell = scene_json("cornell");
    let (reference, _) = render_json(&cornell, w, h, 5);
    for (s, offset) in [
        (1e-6, [0.0; 3]),
        (1e-3, [0.0; 3]),
        (1e3, [0.0; 3]),
        (1e6, [0.0; 3]),
        (1.0, [1e5, -1e5, 1e5]),
        (1e-3, [10.0, 0.0, 0.0]),
    ] {
        let (film, counters) = render_json(&transformed(&cornell, s, offset), w, h, 5);
        let (share, mean) = difference(&reference, &film);
        eprintln!(
            "scale {s:e}, offset {offset:?}: {:.3}% of pixels differ, mean difference {:.4}%",
            share * 100.0,
            mean * 100.0
        );
        assert_eq!(counters.non_finite_samples, 0);
        assert!(share <= 0.005 && mean <= 0.002, "scale {s}, offset {offset:?}: {share} of pixels differ, mean {mean}");
    }
}
