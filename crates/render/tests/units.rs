//! The two interpretations of a light's intensity (../shared/BRIEF.md, "Units"), end to
//! end from a glTF file: a plane under a KHR_lights_punctual point light straight
//! above it, seen straight down. The references are the closed forms, written out here.
//!
//! - A metallic-roughness material (viewer units): the light's candela in watts
//!   (÷683), the Lambert `base (1 - metallic) / π` per unit irradiance, and the Phong
//!   lobe normalised, `ks (n + 2) / (2π) cos^n · N.L`, with glTF's `ks = 0.04` for a
//!   dielectric and `n = 1` at roughness 1 (docs/materials.md).
//! - The same plane with explicit `whitted_phong` parameters (classic units): `kd I / h²`
//!   with the intensity as it stands, as the notes and POV-Ray have it.

use std::path::PathBuf;

use base64::Engine as _;
use whitted::film::FilmSpec;
use whitted::integrator::{Settings, render};
use whitted::job::fill_in_defaults;
use whitted::scene::gltf::load_slice;
use whitted_geometry::{Accel, BvhQuality};
use whitted_shading::Rgb;

/// Light height and intensity: I / 683 / h² = 1 W/m² at the plane's centre.
const HEIGHT: f32 = 2.0;
const CANDELA: f32 = 4.0 * 683.0;
const BASE: [f32; 3] = [0.8, 0.6, 0.4];

/// A 20 m square at z = 0 facing +z, a camera 5 m above looking down, the point light
/// `HEIGHT` above the centre, no ambient light; `material` is the one material.
fn plane_file(material: &str) -> Vec<u8> {
    plane_file_with(material, "")
}

/// [`plane_file`] with more scene settings (`, "key": value` pairs for
/// `extras.whitted`).
fn plane_file_with(material: &str, settings: &str) -> Vec<u8> {
    plane(material, settings, false)
}

/// [`plane_file`] with the vertex color `VERTEX_COLOR` at every corner (COLOR_0 as
/// normalized RGBA bytes, alpha 255).
fn colored_plane_file(material: &str) -> Vec<u8> {
    plane(material, "", true)
}

const VERTEX_COLOR: [u8; 3] = [255, 102, 51];

fn plane(material: &str, settings: &str, colored: bool) -> Vec<u8> {
    let positions: [f32; 12] = [-10.0, -10.0, 0.0, 10.0, -10.0, 0.0, 10.0, 10.0, 0.0, -10.0, 10.0, 0.0];
    let indices: [u16; 6] = [0, 1, 2, 0, 2, 3];
    let mut bytes: Vec<u8> = positions.iter().flat_map(|f| f.to_le_bytes()).collect();
    bytes.extend(indices.iter().flat_map(|i| i.to_le_bytes()));
    let [r, g, b] = VERTEX_COLOR;
    bytes.extend([r, g, b, 255].repeat(4));
    let color0 = if colored { r#", "COLOR_0": 2"# } else { "" };
    let b64 = base64::engine::general_purpose::STANDARD.encode(&bytes);
    format!(
        r#"{{"asset": {{"version": "2.0"}},
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {{"KHR_lights_punctual": {{"lights": [{{"type": "point", "intensity": {CANDELA}}}]}}}},
        "scene": 0,
        "scenes": [{{"nodes": [0, 1, 2], "extras": {{"whitted": {{"ambient": 0{settings}}}}}}}],
        "nodes": [{{"mesh": 0}},
                  {{"camera": 0, "translation": [0, 0, 5]}},
                  {{"translation": [0, 0, {HEIGHT}], "extensions": {{"KHR_lights_punctual": {{"light": 0}}}}}}],
        "cameras": [{{"type": "perspective", "perspective": {{"yfov": 0.5, "znear": 0.1}}}}],
        "materials": [{material}],
        "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0{color0}}}, "indices": 1, "material": 0}}]}}],
        "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
                        "min": [-10, -10, 0], "max": [10, 10, 0]}},
                      {{"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"}},
                      {{"bufferView": 2, "componentType": 5121, "normalized": true, "count": 4, "type": "VEC4"}}],
        "bufferViews": [{{"buffer": 0, "byteLength": 48}}, {{"buffer": 0, "byteOffset": 48, "byteLength": 12}},
                        {{"buffer": 0, "byteOffset": 60, "byteLength": 16}}],
        "buffers": [{{"byteLength": {}, "uri": "data:application/octet-stream;base64,{b64}"}}]}}"#,
        bytes.len()
    )
    .into_bytes()
}

/// The centre pixel of a 33x33 render (its centre is the image's, so its ray runs
/// straight down to the plane's centre).
fn centre(material: &str) -> Rgb {
    centre_of(plane_file(material))
}

fn centre_of(file: Vec<u8>) -> Rgb {
    let mut scene = load_slice(&file, "plane.gltf", None).unwrap();
    fill_in_defaults(&mut scene, 1.0).unwrap();
    let camera = scene.cameras[0].clone();
    let accel = Accel::build(std::mem::take(&mut scene.meshes), BvhQuality::Medium);
    let r = render(&scene, &accel, &camera, &FilmSpec::new(33, 33), &Settings::with_depth(0), &|_, _| {});
    r.film.color(16, 16)
}

fn assert_close(got: Rgb, want: [f64; 3], what: &str) {
    let got = [got.r, got.g, got.b];
    for c in 0..3 {
        let error = (got[c] as f64 - want[c]).abs() / want[c];
        assert!(
            error < 1e-5,
            "{what}: channel {c} is {}, the closed form {} (relative error {error:e})",
            got[c],
            want[c]
        );
    }
}

#[test]
fn a_metallic_roughness_plane_is_lit_in_watts_with_lambert_and_a_normalised_lobe() {
    let base = BASE.map(f64::from);
    let got = centre(&format!(
        r#"{{"pbrMetallicRoughness": {{"baseColorFactor": [{}, {}, {}, 1], "metallicFactor": 0, "roughnessFactor": 1}}}}"#,
        BASE[0], BASE[1], BASE[2]
    ));
    let irradiance = CANDELA as f64 / 683.0 / (HEIGHT as f64 * HEIGHT as f64);
    let lobe = 0.04 * (1.0 + 2.0) / (2.0 * std::f64::consts::PI);
    let want = base.map(|b| (b / std::f64::consts::PI + lobe) * irradiance);
    assert_close(got, want, "viewer units");
}

#[test]
fn a_whitted_phong_plane_keeps_the_notes_classic_units() {
    let got = centre(&format!(
        r#"{{"extras": {{"whitted_phong": {{"kd": [{}, {}, {}], "ks": 0}}}}}}"#,
        BASE[0], BASE[1], BASE[2]
    ));
    let irradiance = CANDELA as f64 / (HEIGHT as f64 * HEIGHT as f64);
    assert_close(got, BASE.map(|b| b as f64 * irradiance), "classic units");
}

/// The PNG exposure a render chooses by default (`--exposure scene`), end to end through
/// `job::run`: metered for a file in viewer units that sets none, so that its middle
/// tones land on middle grey whatever its lights' units; the scene's own when it sets
/// one; 0 for a file written for whitted's classic units; and `--exposure auto` meters
/// the classic file too. Scaling every light by 1000 shifts the metered exposure by
/// exactly log2(1000) stops.
#[test]
fn the_png_exposure_is_metered_for_viewer_files_and_fixed_for_whitted_ones() {
    let dir = PathBuf::from(env!("WHITTED_ROOT")).join("target/test-output/units");
    std::fs::create_dir_all(&dir).unwrap();
    let pbr = r#"{"pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.6, 0.4, 1], "metallicFactor": 0}}"#;
    let classic = r#"{"extras": {"whitted_phong": {"kd": 0.5, "ks": 0}}}"#;
    let run = |name: &str, file: Vec<u8>, exposure: whitted::output::Exposure| {
        let scene = dir.join(format!("{name}.gltf"));
        std::fs::write(&scene, file).unwrap();
        let mut job =
            whitted::job::Job::new(whitted::job::SceneSource::File(scene), vec![dir.join(format!("{name}.png"))]);
        (job.width, job.height, job.exposure) = (Some(48), Some(48), exposure);
        whitted::job::run(&job, &()).unwrap().exposure.unwrap()
    };
    use whitted::output::Exposure::{Auto, Scene};
    let (metered, from) = run("viewer", plane_file(pbr), Scene);
    assert_eq!(from, "auto");
    let brighter = String::from_utf8(plane_file(pbr))
        .unwrap()
        .replace(&format!(r#""intensity": {CANDELA}"#), &format!(r#""intensity": {}"#, CANDELA * 1000.0));
    let (metered_1000, _) = run("viewer1000", brighter.into_bytes(), Scene);
    assert!((metered - metered_1000 - 1000f32.log2()).abs() < 1e-3, "{metered} {metered_1000}");
    assert_eq!(run("fixed", plane_file_with(pbr, r#", "exposure": -1.5"#), Scene), (-1.5, "scene"));
    assert_eq!(run("classic", plane_file(classic), Scene), (0.0, "scene"));
    assert_eq!(run("classic-auto", plane_file(classic), Auto).1, "auto");
}

/// A file in viewer units that sets no background gets a grey of half what a white
/// Lambertian surface at its centre reflects under its lights, `0.5 E / π` with E = 1
/// W/m² here (4·683 cd at 2 m); one that sets its background keeps it; a file written
/// for whitted keeps black.
#[test]
fn files_in_viewer_units_get_a_background_that_follows_their_lights() {
    let pbr = r#"{"pbrMetallicRoughness": {"metallicFactor": 1, "roughnessFactor": 0}}"#;
    let loaded = |file: Vec<u8>| {
        let mut scene = load_slice(&file, "plane.gltf", None).unwrap();
        fill_in_defaults(&mut scene, 1.0).unwrap();
        scene
    };
    let viewer = loaded(plane_file(pbr));
    let want = 0.5 / std::f64::consts::PI;
    assert!((viewer.background.r as f64 - want).abs() < 1e-6 * want, "{:?}", viewer.background);
    assert_eq!((viewer.background.r, viewer.background.g), (viewer.background.b, viewer.background.b));
    assert!(viewer.notes.iter().any(|n| n.contains("sets no background")), "{:?}", viewer.notes);
    let set = loaded(plane_file_with(pbr, r#", "background": [0, 0.5, 1]"#));
    assert_eq!(set.background, Rgb::new(0.0, 0.5, 1.0));
    let classic = loaded(plane_file(r#"{"extras": {"whitted_phong": {"kd": 0.5}}}"#));
    assert_eq!(classic.background, Rgb::BLACK);
}

/// COLOR_0 multiplies the base color (glTF 2.0, "Meshes"): the metallic-roughness plane
/// with vertex color (1, 0.4, 0.2) (normalized bytes 255, 102, 51; linear, no sRGB)
/// has base × color in its Lambert term; on a whitted_phong plane it multiplies kd.
#[test]
fn vertex_colors_multiply_the_base_color() {
    let color = VERTEX_COLOR.map(|c| c as f64 / 255.0);
    let pbr = format!(
        r#"{{"pbrMetallicRoughness": {{"baseColorFactor": [{}, {}, {}, 1], "metallicFactor": 0, "roughnessFactor": 1}}}}"#,
        BASE[0], BASE[1], BASE[2]
    );
    let got = centre_of(colored_plane_file(&pbr));
    let irradiance = CANDELA as f64 / 683.0 / (HEIGHT as f64 * HEIGHT as f64);
    let lobe = 0.04 * 3.0 / (2.0 * std::f64::consts::PI);
    let want: [f64; 3] =
        std::array::from_fn(|c| (BASE[c] as f64 * color[c] / std::f64::consts::PI + lobe) * irradiance);
    assert_close(got, want, "viewer units with COLOR_0");
    let classic =
        format!(r#"{{"extras": {{"whitted_phong": {{"kd": [{}, {}, {}], "ks": 0}}}}}}"#, BASE[0], BASE[1], BASE[2]);
    let got = centre_of(colored_plane_file(&classic));
    let irradiance = CANDELA as f64 / (HEIGHT as f64 * HEIGHT as f64);
    assert_close(got, std::array::from_fn(|c| BASE[c] as f64 * color[c] * irradiance), "classic units with COLOR_0");
}

/// A single-sided surface (glTF's default, `doubleSided: false`) is invisible from
/// behind: the camera under the plane, looking up at its back, sees what lies beyond
/// (the background), and the ray that passed is counted; `doubleSided: true` shows the
/// back (unlit from there: black, with no ambient light).
#[test]
fn single_sided_surfaces_are_invisible_from_behind() {
    let from_below = |material: &str| {
        let file = String::from_utf8(plane_file(material)).unwrap().replace(
            r#"{"camera": 0, "translation": [0, 0, 5]}"#,
            r#"{"camera": 0, "translation": [0, 0, -5], "rotation": [1, 0, 0, 0]}"#,
        );
        let mut scene = load_slice(file.as_bytes(), "plane.gltf", None).unwrap();
        fill_in_defaults(&mut scene, 1.0).unwrap();
        let camera = scene.cameras[0].clone();
        let accel = Accel::build(std::mem::take(&mut scene.meshes), BvhQuality::Medium);
        let r = render(&scene, &accel, &camera, &FilmSpec::new(33, 33), &Settings::with_depth(0), &|_, _| {});
        (r.film.color(16, 16), scene.background, r.counters.pass_through_rays)
    };
    let (seen, background, passed) = from_below(r#"{"pbrMetallicRoughness": {"metallicFactor": 0}}"#);
    assert!(!background.is_black());
    assert_eq!((seen, passed), (background, 33 * 33));
    let (seen, _, passed) = from_below(r#"{"pbrMetallicRoughness": {"metallicFactor": 0}, "doubleSided": true}"#);
    assert_eq!((seen, passed), (Rgb::BLACK, 0));
}

/// The centre pixel of the plane made of `material`, with its `emission` layer.
fn centre_with_emission(material: &str) -> (Rgb, Rgb) {
    let mut scene = load_slice(&plane_file(material), "plane.gltf", None).unwrap();
    fill_in_defaults(&mut scene, 1.0).unwrap();
    let camera = scene.cameras[0].clone();
    let accel = Accel::build(std::mem::take(&mut scene.meshes), BvhQuality::Medium);
    let r = render(&scene, &accel, &camera, &FilmSpec::new(33, 33), &Settings::with_depth(0), &|_, _| {});
    let p = r.film.get(16, 16);
    (p.color, p.emission)
}

/// glTF's emissive is radiance added to what the surface reflects, in both units (it is
/// no light's intensity: no 683, no 1/π), times KHR_materials_emissive_strength; it has
/// its own layer. A surface that reflects nothing shows exactly factor × strength.
#[test]
fn emission_is_radiance_times_its_strength() {
    let material = r#"{"emissiveFactor": [0.5, 0.25, 1], "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 4}},
        "extras": {"whitted_phong": {"kd": 0, "ks": 0}}}"#;
    let (color, emission) = centre_with_emission(material);
    assert_eq!((color, emission), (Rgb::new(2.0, 1.0, 4.0), Rgb::new(2.0, 1.0, 4.0)));
    // Added to the reflected light of a metallic-roughness plane: the closed form of
    // `viewer_units_are_lambert_and_a_normalised_lobe` plus the emission.
    let pbr = format!(
        r#"{{"emissiveFactor": [0.5, 0.25, 1], "pbrMetallicRoughness": {{"baseColorFactor": [{}, {}, {}, 1], "metallicFactor": 0, "roughnessFactor": 1}}}}"#,
        BASE[0], BASE[1], BASE[2]
    );
    let (color, emission) = centre_with_emission(&pbr);
    assert_eq!(emission, Rgb::new(0.5, 0.25, 1.0));
    let irradiance = CANDELA as f64 / 683.0 / (HEIGHT as f64 * HEIGHT as f64);
    let lobe = 0.04 * 3.0 / (2.0 * std::f64::consts::PI);
    let emitted = [0.5, 0.25, 1.0];
    let want: [f64; 3] =
        std::array::from_fn(|c| (BASE[c] as f64 / std::f64::consts::PI + lobe) * irradiance + emitted[c]);
    assert_close(color, want, "emission over a lit plane");
}

/// KHR_materials_unlit: the base color as it stands, whatever the lights (here a
/// light that would make the lit plane 1/π as bright), in the emission layer.
#[test]
fn unlit_materials_show_their_base_color() {
    let material = format!(
        r#"{{"pbrMetallicRoughness": {{"baseColorFactor": [{}, {}, {}, 1]}}, "extensions": {{"KHR_materials_unlit": {{}}}}}}"#,
        BASE[0], BASE[1], BASE[2]
    );
    let (color, emission) = centre_with_emission(&material);
    let base = Rgb::from_array(BASE);
    assert_eq!((color, emission), (base, base));
}

/// `--brdf` reads a classic material as a BRDF: the Lambert `kd/π` and the
/// energy-normalised Phong lobe `ks (n+2)/(2π)` (R = V = N = L here), times the light as
/// it stands (`I/h²`, no 683): the notes' Phong seen as viewers see a BRDF. Without it,
/// the classic `kd + ks` times `I/h²`.
#[test]
fn brdf_switch_normalises_classic_materials() {
    let material = format!(
        r#"{{"extras": {{"whitted_phong": {{"kd": [{}, {}, {}], "ks": 0.5, "shininess": 10}}}}}}"#,
        BASE[0], BASE[1], BASE[2]
    );
    let render_with = |brdf: bool| {
        let mut scene = load_slice(&plane_file(&material), "plane.gltf", None).unwrap();
        fill_in_defaults(&mut scene, 1.0).unwrap();
        let camera = scene.cameras[0].clone();
        let accel = Accel::build(std::mem::take(&mut scene.meshes), BvhQuality::Medium);
        let settings = Settings { brdf, ..Settings::with_depth(0) };
        render(&scene, &accel, &camera, &FilmSpec::new(33, 33), &settings, &|_, _| {}).film.color(16, 16)
    };
    let irradiance = CANDELA as f64 / (HEIGHT as f64 * HEIGHT as f64);
    let pi = std::f64::consts::PI;
    let lobe = 0.5 * 12.0 / (2.0 * pi);
    assert_close(render_with(true), std::array::from_fn(|c| (BASE[c] as f64 / pi + lobe) * irradiance), "--brdf");
    assert_close(render_with(false), std::array::from_fn(|c| (BASE[c] as f64 + 0.5) * irradiance), "classic");
}
