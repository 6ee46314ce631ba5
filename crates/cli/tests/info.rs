//! End-to-end tests of `whitted info`: the report on the Cornell box and on a small file
//! written here, and bad input failing with the line `whitted render` prints.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn repo() -> PathBuf {
    PathBuf::from(env!("WHITTED_ROOT"))
}

/// A fresh folder under target/ for one test's files.
fn scratch(test: &str) -> PathBuf {
    let dir = repo().join("target/test-output/info").join(test);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn whitted(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_whitted")).args(args).current_dir(cwd).output().expect("whitted runs")
}

/// The report of `whitted info scene`, which must succeed.
fn info(scene: &Path) -> String {
    let out = whitted(&["info", scene.to_str().unwrap()], &repo());
    assert!(out.status.success(), "whitted info failed: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).expect("UTF-8")
}

/// Asserts that `report` has the line `expected`, whole.
fn check(report: &str, expected: &str) {
    assert!(report.lines().any(|l| l == expected), "no line {expected:?} in:\n{report}");
}

/// Asserts that `report` has a line starting with `start`.
fn check_start(report: &str, start: &str) {
    assert!(report.lines().any(|l| l.starts_with(start)), "no line starting {start:?} in:\n{report}");
}

#[test]
fn the_cornell_box_is_described() {
    let report = info(&repo().join("scenes/cornell.gltf"));
    check(&report, "meshes: 7, 4426 triangles in the file, 4426 in the scene; 0 point or line primitives skipped");
    check(&report, "mesh 0 'floor': 1 primitive, 2 triangles; placed by 1 node, 2 triangles in the scene");
    check(
        &report,
        "materials: 5 (5 whitted_phong in classic units, 0 metallic-roughness and 0 specular-glossiness in viewer units)",
    );
    check(
        &report,
        "material 3 'mirror': whitted_phong (classic units): ka 0.03, kd 0.03, ks 0, n 100, kr 0.9; alpha OPAQUE; single-sided (invisible from behind); textures: none",
    );
    // 3.2 cd is 3.2 to classic materials and 3.2 / 683 = 0.004685 W/sr to viewer ones.
    check(
        &report,
        "light 0 'ceiling_light': point, color 1, intensity 3.2 cd, no range (node 7 'ceiling_light'); classic units: 3.2 as it stands; viewer units: 0.004685 W/sr (intensity / 683); at 0 1.75 0",
    );
    check_start(&report, "--camera 0: camera 0 'camera' (node 8 'camera'): perspective, yfov 0.6981 rad (40 deg)");
    check(&report, "extension KHR_lights_punctual (used): honoured");
    check(&report, "notes: none");
    check(&report, "render origin: 0 1 0 (world = render + origin)");
    check(&report, "bounds (world): -1 0 -1 to 1 2 1");
    check(&report, "image size: 640x480 (extras.whitted width and height)");
    check(&report, "lights: the file's 1");
    check(&report, "background: 0 (extras.whitted)");
}

/// A triangle with a metallic-roughness material, a KHR point light of 683 cd, one image
/// its base color reads and one no material reads, and a line primitive; and a
/// specular-glossiness material whose fallback's base-color texture is not read.
const SMALL: &str = r#"{
  "asset": {"version": "2.0", "generator": "whitted info test"},
  "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_clearcoat", "KHR_materials_pbrSpecularGlossiness"],
  "extensions": {"KHR_lights_punctual": {"lights": [{"name": "lamp", "type": "point", "intensity": 683}]}},
  "scene": 0,
  "scenes": [{"nodes": [0, 1]}],
  "nodes": [{"name": "leaf", "mesh": 0},
            {"name": "lamp", "translation": [0, 0, 2], "extensions": {"KHR_lights_punctual": {"light": 0}}}],
  "meshes": [{"name": "leaf", "primitives": [{"attributes": {"POSITION": 0}, "material": 0},
                                             {"attributes": {"POSITION": 0}, "mode": 1}]}],
  "materials": [{"name": "leaf", "alphaMode": "MASK", "doubleSided": true,
                 "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.6, 0.4, 1], "metallicFactor": 0,
                                          "roughnessFactor": 0.5, "baseColorTexture": {"index": 0}},
                 "extensions": {"KHR_materials_clearcoat": {"clearcoatFactor": 1}}},
                {"name": "glossy", "pbrMetallicRoughness": {"baseColorTexture": {"index": 1}},
                 "extensions": {"KHR_materials_pbrSpecularGlossiness": {
                     "diffuseFactor": [0.5, 0.5, 0.5, 1], "specularFactor": [0.2, 0.2, 0.2], "glossinessFactor": 0.5}}}],
  "textures": [{"source": 0}, {"source": 1}],
  "images": [{"name": "white", "uri": "data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAIAAACQd1PeAAAADElEQVR4nGP4//8/AAX+Av4N70a4AAAAAElFTkSuQmCC"},
             {"name": "unused", "uri": "unused.png"}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}],
  "bufferViews": [{"buffer": 0, "byteLength": 36}],
  "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}]
}"#;

#[test]
fn a_small_file_says_its_units_mapping_and_unused_image() {
    let dir = scratch("small");
    let path = dir.join("small.gltf");
    std::fs::write(&path, SMALL).unwrap();
    let report = info(&path);
    check_start(&report, "scene: ");
    assert!(
        report.starts_with("scene: ")
            && report.lines().next().unwrap().ends_with("small.gltf (written by whitted info test)")
    );
    check(&report, "meshes: 1, 1 triangle in the file, 1 in the scene; 1 point or line primitive skipped");
    check(&report, "mesh 0 'leaf' primitive 1: lines, skipped (whitted renders triangles)");
    // roughness 0.5: n = 2 / 0.5^4 - 2 = 30; a dielectric: kd = base, ks 0.04 (ka is the
    // mapping's business, checked in the loader's tests).
    let material = report.lines().find(|l| l.starts_with("material 0 ")).expect("a material line");
    assert!(
        material.starts_with(
            "material 0 'leaf': metallic-roughness (viewer units) from base 0.8 0.6 0.4, metallic 0, roughness 0.5: ka "
        ) && material.ends_with(
            ", kd 0.8 0.6 0.4, ks 0.04, n 30, kr 0 (factors; mapped again at each texel); alpha MASK cutoff 0.5, factor 1; double-sided; textures: base color (tex 0, TEXCOORD_0); extensions: KHR_materials_clearcoat (ignored: no clear coat)"
        ),
        "{material}"
    );
    // 683 cd is 683 / 683 = 1 W/sr to viewer materials.
    check(
        &report,
        "light 0 'lamp': point, color 1, intensity 683 cd, no range (node 1 'lamp'); classic units: 683 as it stands; viewer units: 1 W/sr (intensity / 683); at 0 0 2",
    );
    check(&report, "texture 0: image 0, 1x1, read by material 0 'leaf' (base color)");
    check(&report, "texture 1: image 1, not read by any material: not decoded");
    let glossy = report.lines().find(|l| l.starts_with("material 1 ")).expect("a second material line");
    assert!(
        glossy.starts_with(
            "material 1 'glossy': specular-glossiness (viewer units) from diffuse 0.5, specular 0.2, glossiness 0.5: ka "
        ) && glossy.contains(
            "; textures: base color (tex 1, TEXCOORD_0, not read: KHR_materials_pbrSpecularGlossiness replaces it)"
        ),
        "{glossy}"
    );
    check(&report, "extension KHR_materials_pbrSpecularGlossiness (used): honoured");
    check(&report, "image 0 'white': data URI, 1x1, decoded for texture 0");
    check(&report, "image 1 'unused': unused.png, not read by any material: not decoded");
    check(&report, "extension KHR_materials_clearcoat (used): ignored: no clear coat");
    check(&report, "note: not rendered: KHR_materials_clearcoat (no clear coat)");
    check_start(&report, "note: skipped 1 point or line primitive");
    check(&report, "render origin: 0.5 0.5 0 (world = render + origin)");
    check_start(&report, "camera: perspective, yfov 40 deg, at ");
    assert!(report.contains("(added: the scene has no camera)"), "{report}");
    check(&report, "lights: the file's 1");
    // The lamp is sqrt(0.5^2 + 0.5^2 + 2^2) = sqrt(4.5) m from the bounds' centre, where
    // it delivers 1 W/sr / 4.5 m^2 = 0.2222 W/m^2: a grey of 0.5 * 0.2222 / pi = 0.03537.
    check_start(&report, "background: 0.03537 (added: materials in viewer units");
}

/// A file that does not load fails as `whitted render` does: one line, non-zero exit.
#[test]
fn bad_input_fails_with_the_render_error() {
    let dir = scratch("bad");
    std::fs::write(dir.join("broken.gltf"), "{ not json").unwrap();
    for scene in ["missing.gltf", "broken.gltf"] {
        let info = whitted(&["info", scene], &dir);
        let render = whitted(&["render", scene, "-o", "out.png"], &dir);
        assert!(!info.status.success() && !render.status.success());
        let stderr = String::from_utf8_lossy(&info.stderr);
        assert!(stderr.starts_with("whitted: ") && stderr.lines().count() == 1, "{stderr}");
        assert_eq!(stderr, String::from_utf8_lossy(&render.stderr));
        assert!(info.stdout.is_empty());
    }
}
