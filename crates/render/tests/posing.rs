//! Posed glTF geometry end to end, from a file on disk through `Job::time` to a pixel: a
//! plane under a point light straight above it, seen straight down, lit in classic units
//! (`kd I / d²`, no ambient). Morph targets, an animation of their weights and a skin
//! move the plane toward the light, and the centre pixel follows the closed form.

use std::path::PathBuf;

use base64::Engine as _;
use whitted::job::{self, Job, SceneSource};
use whitted_geometry::BvhQuality;

/// The light's height above z = 0, its intensity and the plane's kd.
const HEIGHT: f64 = 2.0;
const CANDELA: f64 = 8.0;
const KD: f64 = 0.5;

/// A 20 m square at z = 0, lifted to z = 1 by its one morph target; `node` is more of
/// the plane's node's JSON, `nodes` more nodes (from index 3), `more` more accessors
/// (from index 3) and top-level members, `views` the floats of buffer views 3 and on.
/// The camera is 5 m up looking down, the light `HEIGHT` up.
fn plane_file(node: &str, nodes: &str, more: &str, views: &[&[f32]]) -> Vec<u8> {
    let positions: [f32; 12] = [-10.0, -10.0, 0.0, 10.0, -10.0, 0.0, 10.0, 10.0, 0.0, -10.0, 10.0, 0.0];
    let lift: [f32; 12] = [0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0];
    let mut bytes: Vec<u8> = positions.iter().chain(&lift).flat_map(|f| f.to_le_bytes()).collect();
    bytes.extend([0u16, 1, 2, 0, 2, 3].iter().flat_map(|i| i.to_le_bytes()));
    let mut view_list = vec![
        r#"{"buffer": 0, "byteLength": 48}"#.to_string(),
        r#"{"buffer": 0, "byteOffset": 48, "byteLength": 48}"#.to_string(),
        r#"{"buffer": 0, "byteOffset": 96, "byteLength": 12}"#.to_string(),
    ];
    for view in views {
        bytes.resize(bytes.len().div_ceil(4) * 4, 0);
        view_list.push(format!(r#"{{"buffer": 0, "byteOffset": {}, "byteLength": {}}}"#, bytes.len(), 4 * view.len()));
        bytes.extend(view.iter().flat_map(|f| f.to_le_bytes()));
    }
    let b64 = base64::engine::general_purpose::STANDARD.encode(&bytes);
    format!(
        r#"{{"asset": {{"version": "2.0"}},
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {{"KHR_lights_punctual": {{"lights": [{{"type": "point", "intensity": {CANDELA}}}]}}}},
        "scene": 0,
        "scenes": [{{"nodes": [0, 1, 2], "extras": {{"whitted": {{"ambient": 0}}}}}}],
        "nodes": [{{"mesh": 0 {node}}},
                  {{"camera": 0, "translation": [0, 0, 5]}},
                  {{"translation": [0, 0, {HEIGHT}], "extensions": {{"KHR_lights_punctual": {{"light": 0}}}}}} {nodes}],
        "cameras": [{{"type": "perspective", "perspective": {{"yfov": 0.5, "znear": 0.1}}}}],
        "materials": [{{"extras": {{"whitted_phong": {{"kd": {KD}, "ks": 0}}}}}}],
        "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0 }}, "indices": 2, "material": 0,
                                     "targets": [{{"POSITION": 1}}]}}]}}],
        "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
                        "min": [-10, -10, 0], "max": [10, 10, 0]}},
                      {{"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3",
                        "min": [0, 0, 1], "max": [0, 0, 1]}},
                      {{"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}} {more}],
        "bufferViews": [{}],
        "buffers": [{{"byteLength": {}, "uri": "data:application/octet-stream;base64,{b64}"}}]}}"#,
        view_list.join(", "),
        bytes.len()
    )
    .into_bytes()
}

/// The red of the centre pixel of a 33x33 render of `file` at `time`, through
/// `job::prepare` as `whitted render --time` runs it.
fn centre(name: &str, file: Vec<u8>, time: Option<f64>) -> f64 {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("posing");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.gltf"));
    std::fs::write(&path, file).unwrap();
    let mut job = Job::new(SceneSource::File(path), Vec::new());
    (job.width, job.height, job.time) = (Some(33), Some(33), time);
    let mut prepared = job::prepare(&job).unwrap();
    let accel = job::build_accel(&mut prepared.scene, BvhQuality::Medium);
    job::render(&prepared, &accel, &()).film.color(16, 16).r as f64
}

/// The closed form with the plane at height `z`: kd I / (HEIGHT - z)².
fn lit_at(z: f64) -> f64 {
    KD * CANDELA / ((HEIGHT - z) * (HEIGHT - z))
}

#[track_caller]
fn assert_close(got: f64, want: f64) {
    assert!((got - want).abs() <= 1e-5 * want, "{got}, the closed form {want}");
}

/// The node's default weight 0.5 lifts the plane to z = 0.5; an animation of the weight
/// from 0 at 0 s to 1 at 2 s leaves it there without `--time` and lifts it to 0.25 at
/// 0.5 s and to 1 from 2 s on.
#[test]
fn morph_weights_move_the_lit_plane_at_rest_and_in_time() {
    let animated = plane_file(
        r#", "weights": [0.5]"#,
        "",
        r#", {"bufferView": 3, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0], "max": [2]},
            {"bufferView": 4, "componentType": 5126, "count": 2, "type": "SCALAR"}],
        "animations": [{"channels": [{"sampler": 0, "target": {"node": 0, "path": "weights"}}],
                        "samplers": [{"input": 3, "output": 4}]}"#,
        &[&[0.0, 2.0], &[0.0, 1.0]],
    );
    assert_close(centre("morph-rest", animated.clone(), None), lit_at(0.5));
    assert_close(centre("morph-0.5", animated.clone(), Some(0.5)), lit_at(0.25));
    assert_close(centre("morph-9", animated, Some(9.0)), lit_at(1.0));
}

/// A skin of one joint whose node sits at z = 0.75 (identity inverse bind matrix)
/// carries the plane there; the plane's own node, at z = -5, does not move it.
#[test]
fn a_skin_places_the_lit_plane_by_its_joint() {
    // Accessor 3: the weights (1 for joint 0 at every vertex); 4: the joints, bytes 0.
    let skinned = plane_file(
        r#", "skin": 0, "translation": [0, 0, -5]"#,
        r#", {"translation": [0, 0, 0.75]}"#,
        r#", {"bufferView": 3, "componentType": 5126, "count": 4, "type": "VEC4"},
            {"bufferView": 4, "componentType": 5121, "count": 4, "type": "VEC4"}],
        "skins": [{"joints": [3]}"#,
        &[&[1.0, 0.0, 0.0, 0.0].repeat(4), &[0.0; 4]],
    );
    let skinned = String::from_utf8(skinned)
        .unwrap()
        .replace(r#""nodes": [0, 1, 2],"#, r#""nodes": [0, 1, 2, 3],"#)
        .replace(r#""POSITION": 0 }"#, r#""POSITION": 0, "JOINTS_0": 4, "WEIGHTS_0": 3 }"#);
    assert_close(centre("skin", skinned.into_bytes(), None), lit_at(0.75));
}
