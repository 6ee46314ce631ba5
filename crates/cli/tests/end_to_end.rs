//! End-to-end tests of the `whitted` program: every scene renders and its files read
//! back, lights add in linear EXR,
//! images do not depend on threads, and bad input fails with one clear line.

mod common;

use std::path::Path;
use std::process::{Command, Output};

use common::{assert_clean_failure, assert_success, scene_path, scratch, tool_available, whitted};

use exr::prelude::FlatSamples;

const SCENES: &[&str] =
    &["cornell", "shininess", "colors", "lights", "mirrors", "mirror_box", "shading", "light_terms", "blinn", "glass"];

/// Every channel of a single-part EXR, by name (the reader `whitted diff` uses).
fn read_exr(path: &Path) -> (usize, usize, Vec<(String, Vec<f32>)>) {
    let image = whitted_analysis::diff::read_exr(path).expect("EXR reads back");
    (image.width, image.height, image.channels)
}

fn channel<'a>(channels: &'a [(String, Vec<f32>)], name: &str) -> &'a [f32] {
    &channels.iter().find(|(n, _)| n == name).unwrap_or_else(|| panic!("channel {name} missing")).1
}

#[test]
fn every_scene_renders_to_png_and_exr_that_read_back() {
    let dir = scratch("every_scene");
    for name in SCENES {
        let png = dir.join(format!("{name}.png"));
        let exr = dir.join(format!("{name}.exr"));
        let scene = scene_path(name);
        let out = whitted(
            &[
                "render",
                scene.to_str().unwrap(),
                "-o",
                png.to_str().unwrap(),
                "-o",
                exr.to_str().unwrap(),
                "--width",
                "160",
                "--height",
                "120",
                "-q",
            ],
            &dir,
        );
        assert_success(&out);
        let summary = String::from_utf8_lossy(&out.stdout);
        assert!(summary.contains("160x120") && summary.contains("primary"), "summary line: {summary}");

        let img = image::open(&png).expect("PNG reads back").to_rgb8();
        assert_eq!(img.dimensions(), (160, 120));
        assert!(img.pixels().any(|p| p.0 != [0, 0, 0]), "{name}.png is all black");

        let (w, h, channels) = read_exr(&exr);
        assert_eq!((w, h), (160, 120));
        let names: Vec<&str> = channels.iter().map(|(n, _)| n.as_str()).collect();
        for expected in ["A", "B", "G", "N.X", "N.Y", "N.Z", "R", "Z", "albedo.B", "albedo.G", "albedo.R"] {
            assert!(names.contains(&expected), "{name}.exr lacks {expected}: {names:?}");
        }
        for (n, values) in &channels {
            assert!(values.iter().all(|v| v.is_finite()), "{name}.exr channel {n} has a non-finite value");
        }
    }
}

#[test]
fn no_arguments_renders_the_builtin_scene_to_whitted_png() {
    let dir = scratch("no_arguments");
    let out = whitted(&[], &dir);
    assert_success(&out);
    let img = image::open(dir.join("whitted.png")).expect("whitted.png").to_rgb8();
    assert_eq!(img.dimensions(), (640, 480));
    // The box's red left wall and green right wall, at mid height.
    let left = img.get_pixel(130, 240).0;
    let right = img.get_pixel(510, 240).0;
    let dominant = |p: [u8; 3], c: usize| (0..3).all(|o| o == c || p[c] as i32 > p[o] as i32 + 60);
    assert!(dominant(left, 0), "left wall is not red: {left:?}");
    assert!(dominant(right, 1), "right wall is not green: {right:?}");
}

/// Superposition: each light alone, summed, equals all lights together (linear EXR).
/// lights.gltf has a point, a directional and a spot light and no ambient light.
#[test]
fn lights_add_in_linear_exr() {
    let dir = scratch("lights_add");
    let text = std::fs::read_to_string(scene_path("lights")).unwrap();
    let gltf: serde_json::Value = serde_json::from_str(&text).unwrap();
    let light_nodes: Vec<usize> = gltf["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
        .filter(|(_, n)| n.get("extensions").and_then(|e| e.get("KHR_lights_punctual")).is_some())
        .map(|(i, _)| i)
        .collect();
    assert_eq!(light_nodes.len(), 3);
    let render_with = |keep: Option<usize>, tag: &str| {
        let mut g = gltf.clone();
        g["scenes"][0]["extras"]["whitted"]["ambient"] = serde_json::json!(0.0);
        for &i in &light_nodes {
            if keep.is_some_and(|k| k != i) {
                g["nodes"][i].as_object_mut().unwrap().remove("extensions");
            }
        }
        let file = dir.join(format!("{tag}.gltf"));
        std::fs::write(&file, serde_json::to_string(&g).unwrap()).unwrap();
        let exr = dir.join(format!("{tag}.exr"));
        let out = whitted(
            &["render", file.to_str().unwrap(), "-o", exr.to_str().unwrap(), "--width", "120", "--height", "60", "-q"],
            &dir,
        );
        assert_success(&out);
        read_exr(&exr).2
    };
    let all = render_with(None, "all");
    let singles: Vec<_> = light_nodes.iter().map(|&i| render_with(Some(i), &format!("light{i}"))).collect();
    for c in ["R", "G", "B"] {
        let total = channel(&all, c);
        for (p, &t) in total.iter().enumerate() {
            let sum: f32 = singles.iter().map(|s| channel(s, c)[p]).sum();
            assert!(
                (t - sum).abs() <= 1e-5 * t.abs().max(1e-3),
                "channel {c} pixel {p}: all lights {t}, sum of single lights {sum}"
            );
        }
    }
    // The test can fail: at least one pixel sees more than one light.
    let lit_by_two =
        (0..all[0].1.len()).filter(|&p| singles.iter().filter(|s| channel(s, "G")[p] > 1e-3).count() >= 2).count();
    assert!(lit_by_two > 100, "only {lit_by_two} pixels see two lights");
}

/// Depth 0 against depth 5 on the Cornell box: pixels whose primary ray hits a
/// non-mirror surface are bit-identical; the mirror's pixels change.
#[test]
fn image_does_not_depend_on_thread_count() {
    let dir = scratch("threads");
    let scene = scene_path("mirrors");
    let mut images = Vec::new();
    for threads in ["1", "2"] {
        let exr = dir.join(format!("t{threads}.exr"));
        let out = whitted(
            &[
                "render",
                scene.to_str().unwrap(),
                "-o",
                exr.to_str().unwrap(),
                "--width",
                "96",
                "--height",
                "72",
                "--spp",
                "5",
                "--threads",
                threads,
                "-q",
            ],
            &dir,
        );
        assert_success(&out);
        images.push(read_exr(&exr).2);
    }
    assert_eq!(images[0], images[1]);
}

#[test]
fn bad_input_fails_with_one_clear_line() {
    let dir = scratch("bad_input");
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let tri = r#""accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}],
        "bufferViews":[{"buffer":0,"byteLength":36}],"#;
    let escape = write(
        "escape.gltf",
        &format!(
            r#"{{"asset":{{"version":"2.0"}},"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
            "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}],{tri}
            "buffers":[{{"byteLength":36,"uri":"../../../../etc/passwd"}}]}}"#
        ),
    );
    let bad_percent = write(
        "percent.gltf",
        &std::fs::read_to_string(&escape).unwrap().replace("../../../../etc/passwd", "%FF%FE.bin"),
    );
    let short = write(
        "short.gltf",
        &format!(
            r#"{{"asset":{{"version":"2.0"}},"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
            "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}],{tri}
            "buffers":[{{"byteLength":36,"uri":"data:application/octet-stream;base64,AAAA"}}]}}"#
        ),
    );
    let not_gltf = write("not.gltf", r#"{"hello": "world"}"#);
    let glb = std::fs::read(scene_path("cornell")).unwrap();
    let truncated = dir.join("truncated.glb");
    std::fs::write(&truncated, &glb[..100]).unwrap();

    assert_clean_failure(&["render", "missing.gltf"], &dir, "missing.gltf");
    assert_clean_failure(&["render", &escape], &dir, "outside the scene's folder");
    assert_clean_failure(&["render", &bad_percent], &dir, "buffer 0");
    assert_clean_failure(&["render", &short], &dir, "byteLength");
    assert_clean_failure(&["render", &not_gltf], &dir, "not.gltf");
    assert_clean_failure(&["render", truncated.to_str().unwrap()], &dir, "truncated.glb");
    let cornell = scene_path("cornell");
    let cornell = cornell.to_str().unwrap();
    assert_clean_failure(&["render", cornell, "-o", "out.jpg"], &dir, "out.jpg");
    assert_clean_failure(&["render", cornell, "--width", "0"], &dir, "image size");
    assert_clean_failure(&["render", cornell, "--camera", "9"], &dir, "--camera 9");
    assert_clean_failure(
        &["render", cornell, "-o", "/nonexistent/folder/x.png", "--width", "8", "--height", "8"],
        &dir,
        "/nonexistent",
    );
}

#[test]
fn failed_render_leaves_existing_output_untouched() {
    let dir = scratch("untouched");
    let out_png = dir.join("keep.png");
    std::fs::write(&out_png, b"precious").unwrap();
    let out = whitted(&["render", "missing.gltf", "-o", out_png.to_str().unwrap()], &dir);
    assert!(!out.status.success());
    assert_eq!(std::fs::read(&out_png).unwrap(), b"precious");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1, "a temporary file was left behind");
}

/// The built-in camera framing: a scene with no camera and no light still renders, and
/// says what it added.
#[test]
fn scene_without_camera_or_light_gets_defaults_and_says_so() {
    let dir = scratch("defaults");
    let text = std::fs::read_to_string(scene_path("shininess")).unwrap();
    let mut g: serde_json::Value = serde_json::from_str(&text).unwrap();
    for node in g["nodes"].as_array_mut().unwrap() {
        let node = node.as_object_mut().unwrap();
        node.remove("camera");
        node.remove("extensions");
    }
    let file = dir.join("bare.gltf");
    std::fs::write(&file, serde_json::to_string(&g).unwrap()).unwrap();
    let out = whitted(&["render", file.to_str().unwrap(), "--width", "64", "--height", "32"], &dir);
    assert_success(&out);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("no camera") && stderr.contains("no lights"), "{stderr}");
    let img = image::open(dir.join("bare.png")).unwrap().to_rgb8();
    let center = img.get_pixel(32, 16).0;
    assert!(center.iter().any(|&c| c > 20), "the framed scene is dark at the center: {center:?}");
}

/// OpenEXR's own tool opens whitted's EXR and lists its channels (see `tool_available`
/// for where `exrheader` is missing).
#[test]
fn exrheader_reads_whitted_exr() {
    if !tool_available("exrheader", "openexr") {
        return;
    }
    let dir = scratch("exrheader");
    let exr = dir.join("cornell.exr");
    let scene = scene_path("cornell");
    assert_success(&whitted(
        &["render", scene.to_str().unwrap(), "-o", exr.to_str().unwrap(), "--width", "64", "--height", "48", "-q"],
        &dir,
    ));
    let out = Command::new("exrheader").arg(&exr).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "exrheader failed: {}", String::from_utf8_lossy(&out.stderr));
    for needle in
        ["R, 32-bit floating-point", "N.X, 32-bit floating-point", "albedo.R", "Z, 32-bit", "whitted/commandLine"]
    {
        assert!(text.contains(needle), "exrheader output lacks {needle:?}:\n{text}");
    }
}

/// A 1e38 cd light (near f32's largest value) 0.25 m below the ceiling makes
/// light terms that must be clamped to stay finite; the audit says so on stderr, stores
/// it in the EXR header, and --strict refuses to write anything.
#[test]
fn audit_is_reported_and_strict_fails_without_writing() {
    let dir = scratch("audit");
    let text = std::fs::read_to_string(scene_path("cornell")).unwrap();
    let mut g: serde_json::Value = serde_json::from_str(&text).unwrap();
    let lights = g["extensions"]["KHR_lights_punctual"]["lights"].as_array_mut().unwrap();
    lights[0]["intensity"] = serde_json::json!(1e38);
    let file = dir.join("hot.gltf");
    std::fs::write(&file, serde_json::to_string(&g).unwrap()).unwrap();
    let exr = dir.join("hot.exr");
    let args = ["render", file.to_str().unwrap(), "-o", exr.to_str().unwrap(), "--width", "32", "--height", "24"];
    let out = whitted(&args, &dir);
    assert_success(&out);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("audit:") && stderr.contains("clamped"), "{stderr}");
    let (_, _, channels) = read_exr(&exr);
    assert!(channels.iter().all(|(_, v)| v.iter().all(|x| x.is_finite())));
    let header = std::fs::read(&exr).unwrap();
    let find = |needle: &str| header.windows(needle.len()).any(|w| w == needle.as_bytes());
    assert!(find("whitted/clampedLightTerms") && find("whitted/selfHitsAvoided") && find("whitted/droppedThroughput"));

    std::fs::remove_file(&exr).unwrap();
    let strict: Vec<&str> = args.iter().copied().chain(["--strict", "-q"]).collect();
    assert_clean_failure(&strict, &dir, "--strict");
    assert!(!exr.exists(), "--strict wrote an output");
}

/// `whitted diff` gives RMSE 0 on identical files, fails with
/// --fail-above, writes a heat map, and agrees with OpenImageIO's idiff on RMS error and
/// PSNR over all channels (see `tool_available` for where `idiff` is missing).
#[test]
fn diff_measures_like_idiff() {
    let dir = scratch("diff");
    let scene = scene_path("cornell");
    let (a, b) = (dir.join("a.exr"), dir.join("b.exr"));
    for (out, spp) in [(&a, "1"), (&b, "4")] {
        let args = ["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap(), "--width", "80", "--height", "60"];
        assert_success(&whitted(&[&args[..], &["--spp", spp, "-q"]].concat(), &dir));
    }
    let overall = |out: &Output| -> (f64, f64) {
        let text = String::from_utf8_lossy(&out.stdout);
        let row: Vec<&str> =
            text.lines().find(|l| l.starts_with("overall")).expect("an overall row").split_whitespace().collect();
        (row[1].parse().unwrap(), row[3].parse().unwrap())
    };
    let same = whitted(&["diff", a.to_str().unwrap(), a.to_str().unwrap()], &dir);
    assert_success(&same);
    assert_eq!(overall(&same).0, 0.0);

    let heat = dir.join("heat.png");
    let all = whitted(
        &["diff", a.to_str().unwrap(), b.to_str().unwrap(), "--layer", "all", "-o", heat.to_str().unwrap()],
        &dir,
    );
    assert_success(&all);
    let (rmse, psnr) = overall(&all);
    assert!(rmse > 0.0);
    assert_eq!(image::open(&heat).unwrap().to_rgb8().dimensions(), (80, 60));
    assert_clean_failure(
        &["diff", a.to_str().unwrap(), b.to_str().unwrap(), "--fail-above", "1e-9"],
        &dir,
        "--fail-above",
    );

    if !tool_available("idiff", "openimageio-tools") {
        return;
    }
    let idiff = Command::new("idiff").args([&a, &b]).output().expect("idiff runs");
    let text = String::from_utf8_lossy(&idiff.stdout);
    let value = |key: &str| -> f64 {
        let line = text
            .lines()
            .find(|l| l.trim_start().starts_with(key))
            .unwrap_or_else(|| panic!("idiff printed no {key}: {text}"));
        line.split('=').nth(1).unwrap().trim().parse().unwrap()
    };
    let (idiff_rms, idiff_psnr) = (value("RMS error"), value("Peak SNR"));
    eprintln!("whitted diff RMSE {rmse:e}, PSNR {psnr}; idiff RMS {idiff_rms:e}, PSNR {idiff_psnr}");
    assert!((rmse - idiff_rms).abs() <= 1e-5 * idiff_rms, "RMSE {rmse} against idiff {idiff_rms}");
    assert!((psnr - idiff_psnr).abs() <= 1e-3, "PSNR {psnr} against idiff {idiff_psnr}");
}

/// The additive layers sum to the beauty within float rounding, and the
/// local layer is the depth-0 render.
#[test]
fn additive_layers_sum_to_beauty() {
    let dir = scratch("layers");
    // The glass scene's transmitted light is its own layer.
    let (_, transmitting) = sums_of_layers(&dir, "glass");
    assert!(transmitting > 1000, "the glass must transmit: {transmitting}");
    let (reflecting, _) = sums_of_layers(&dir, "cornell");
    assert!(reflecting > 100, "the mirror sphere must add reflection: {reflecting}");
    let (_, _, d) = read_exr(&dir.join("cornell-deep.exr"));
    let (_, _, f) = read_exr(&dir.join("cornell-flat.exr"));
    shadow_and_dropped_layers(&dir, &d, &f);
}

/// Renders `scenes/NAME.gltf` at depth 5 and 0 into `dir` and checks that the additive
/// layers of the first sum to its beauty and that its local layer is the second's
/// beauty; returns how many channel values the reflection and transmission layers lift
/// above 1e-3.
fn sums_of_layers(dir: &Path, name: &str) -> (usize, usize) {
    let scene = scene_path(name);
    let (deep, flat) = (dir.join(format!("{name}-deep.exr")), dir.join(format!("{name}-flat.exr")));
    for (out, depth) in [(&deep, "5"), (&flat, "0")] {
        let args = ["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap(), "--width", "80", "--height", "60"];
        assert_success(&whitted(&[&args[..], &["--spp", "4", "--max-depth", depth, "-q"]].concat(), dir));
    }
    let (_, _, d) = read_exr(&deep);
    let (_, _, f) = read_exr(&flat);
    let (mut reflecting, mut transmitting) = (0, 0);
    for c in ["R", "G", "B"] {
        let beauty = channel(&d, c);
        let layer = |name: &str| channel(&d, &format!("{name}.{c}")).to_vec();
        let (a, di, s, r, t, b, e, l) = (
            layer("ambient"),
            layer("diffuse"),
            layer("specular"),
            layer("reflection"),
            layer("transmission"),
            layer("background"),
            layer("emission"),
            layer("local"),
        );
        for p in 0..beauty.len() {
            let sum = a[p] + di[p] + s[p] + r[p] + t[p] + b[p] + e[p];
            assert!(
                (beauty[p] - sum).abs() <= 1e-5 * beauty[p].abs().max(1e-3),
                "{c} pixel {p}: {} against {sum}",
                beauty[p]
            );
            // The local layer of the deep render is the beauty of the depth-0 render.
            assert!(
                (l[p] - channel(&f, c)[p]).abs() <= 1e-5 * l[p].abs().max(1e-3),
                "{name} {c} pixel {p}: local layer"
            );
            reflecting += usize::from(r[p] > 1e-3);
            transmitting += usize::from(t[p] > 1e-3);
        }
    }
    (reflecting, transmitting)
}

/// The shadow and dropped layers of the Cornell box at depth 5 (`d`) and 0 (`f`), and
/// the dropped layer of the facing mirrors cut at depth 2 (rendered into `dir`).
fn shadow_and_dropped_layers(dir: &Path, d: &[(String, Vec<f32>)], f: &[(String, Vec<f32>)]) {
    // One light: the shadow layer lies in [0, 1] and takes both end values; the
    // recursion mask is zero at depth 0 (nothing recursed, nothing cut).
    assert!(channel(d, "shadow").iter().all(|v| (0.0..=1.0).contains(v)));
    assert!(channel(d, "shadow").contains(&0.0) && channel(d, "shadow").contains(&1.0));
    assert!(channel(f, "dropped").iter().all(|&v| v == 0.0));
    // Between the facing mirrors of mirrors.gltf, depth 2 cuts paths: the mask shows them.
    let cut = dir.join("cut.exr");
    let mirrors = scene_path("mirrors");
    let args = ["render", mirrors.to_str().unwrap(), "-o", cut.to_str().unwrap(), "--width", "64", "--height", "48"];
    assert_success(&whitted(&[&args[..], &["--max-depth", "2", "-q"]].concat(), dir));
    let (_, _, m) = read_exr(&cut);
    let masked = channel(&m, "dropped").iter().filter(|&&v| v > 0.0).count();
    assert!(masked > 100, "only {masked} pixels are marked as cut at depth 2");
}

/// The bounce layers split `reflection` (and, through glass, `transmission`) by bounce
/// (bounce1..bounce16, then bounce_rest), and the light layers split the first hit's terms by light; recording
/// them changes no other value.
#[test]
fn bounce_and_light_layers_split_their_sums() {
    let dir = scratch("split_layers");
    let render = |scene: &str, out: &str, extra: &[&str]| {
        let (scene, out) = (scene_path(scene), dir.join(out));
        let args = ["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap(), "--width", "64", "--height", "48"];
        assert_success(&whitted(&[&args[..], &["-q"], extra].concat(), &dir));
        read_exr(&out).2
    };
    let close = |a: f32, b: f32| (a - b).abs() <= 1e-5 * a.abs().max(b.abs()).max(1e-3);

    // Facing mirrors at depth 20: sixteen single bounces and the rest.
    let m = render("mirrors", "bounces.exr", &["--max-depth", "20", "--aov", "reflection,bounce"]);
    let names: Vec<&str> = m.iter().map(|(n, _)| n.as_str()).filter(|n| n.starts_with("bounce")).collect();
    assert_eq!(names.len(), 17 * 3, "{names:?}");
    assert!(names.contains(&"bounce16.R") && names.contains(&"bounce_rest.B") && !names.contains(&"bounce17.R"));
    let mut deep_pixels = 0;
    for c in ["R", "G", "B"] {
        let reflection = channel(&m, &format!("reflection.{c}"));
        let layers: Vec<&[f32]> = (1..=16)
            .map(|k| format!("bounce{k}.{c}"))
            .chain([format!("bounce_rest.{c}")])
            .map(|n| channel(&m, &n))
            .collect();
        for p in 0..reflection.len() {
            let sum: f32 = layers.iter().map(|l| l[p]).sum();
            assert!(close(sum, reflection[p]), "{c} pixel {p}: bounces sum to {sum}, reflection {}", reflection[p]);
            assert!(layers.iter().all(|l| l[p] >= 0.0));
            deep_pixels += usize::from(layers[2][p] > 0.0);
        }
        assert!(layers[0].iter().any(|&v| v > 1e-2), "the first bounce brings light");
    }
    assert!(deep_pixels > 50, "only {deep_pixels} pixel values see a third bounce");

    // Through glass the bounces split the reflected and the transmitted light together.
    let g = render("glass", "glass.exr", &["--aov", "reflection,transmission,bounce"]);
    for c in ["R", "G", "B"] {
        let (reflection, transmission) =
            (channel(&g, &format!("reflection.{c}")), channel(&g, &format!("transmission.{c}")));
        let layers: Vec<&[f32]> = (1..=5).map(|k| channel(&g, &format!("bounce{k}.{c}"))).collect();
        for p in 0..reflection.len() {
            let sum: f32 = layers.iter().map(|l| l[p]).sum();
            let secondary = reflection[p] + transmission[p];
            assert!(close(sum, secondary), "glass {c} pixel {p}: bounces sum to {sum}, secondary light {secondary}");
        }
    }

    // Three lights: their terms sum to the diffuse and specular layers; the ambient
    // layer adds the scene's own ambient light (0.05 times ka) to theirs.
    let terms = "ambient,diffuse,specular,light";
    let l = render("lights", "lights.exr", &["--aov", terms]);
    for c in ["R", "G", "B"] {
        for term in ["diffuse", "specular", "ambient"] {
            let total = channel(&l, &format!("{term}.{c}"));
            let parts: Vec<&[f32]> = (0..3).map(|i| channel(&l, &format!("light{i}.{term}.{c}"))).collect();
            for p in 0..total.len() {
                let sum: f32 = parts.iter().map(|v| v[p]).sum();
                if term == "ambient" {
                    assert!(total[p] >= sum - 1e-6, "{term}.{c} pixel {p}: {sum} above {}", total[p]);
                } else {
                    assert!(close(sum, total[p]), "{term}.{c} pixel {p}: lights sum to {sum}, layer {}", total[p]);
                }
            }
            assert!(parts.iter().all(|v| v.iter().any(|&x| x > 0.0)) || term == "ambient", "{term}: a dark light");
        }
    }
    assert!(!l.iter().any(|(n, _)| n.starts_with("light3")));
    let plain = render("lights", "plain.exr", &[]);
    for c in ["R", "G", "B", "A"] {
        assert_eq!(channel(&l, c), channel(&plain, c), "recording light layers changed {c}");
    }
}

/// `whitted compare` writes each depth's EXR, the difference EXR and the
/// side-by-side PNG, and prints the table `whitted diff` prints on the same two files.
#[test]
fn compare_matches_diff_on_its_own_files() {
    let dir = scratch("compare");
    let out = dir.join("cmp");
    let scene = scene_path("cornell");
    let args = ["compare", scene.to_str().unwrap(), "-o", out.to_str().unwrap(), "--width", "80", "--height", "60"];
    let run = whitted(&[&args[..], &["-q"]].concat(), &dir);
    assert_success(&run);
    let printed = String::from_utf8_lossy(&run.stdout).into_owned();
    let (deep, flat) = (out.join("depth5.exr"), out.join("depth0.exr"));
    let diff = whitted(&["diff", deep.to_str().unwrap(), flat.to_str().unwrap()], &dir);
    assert_success(&diff);
    let table = String::from_utf8_lossy(&diff.stdout).into_owned();
    assert!(
        table.lines().count() == 5 && printed.contains(&table),
        "compare printed:\n{printed}\ndiff printed:\n{table}"
    );

    let (_, _, d) = read_exr(&deep);
    let (_, _, f) = read_exr(&flat);
    let (_, _, x) = read_exr(&out.join("difference.exr"));
    let (mut sum, mut changed) = (0.0f64, 0usize);
    for c in ["R", "G", "B"] {
        let (a, b, delta) = (channel(&d, c), channel(&f, c), channel(&x, c));
        for p in 0..a.len() {
            assert_eq!(delta[p], a[p] - b[p], "difference.{c} at {p}");
            sum += (a[p] - b[p]) as f64;
        }
    }
    for p in 0..80 * 60 {
        changed += usize::from(["R", "G", "B"].iter().any(|c| channel(&d, c)[p] != channel(&f, c)[p]));
    }
    let mean = sum / (3.0 * 80.0 * 60.0);
    assert!(printed.contains(&format!("mean difference {mean:.6e}")), "{printed}");
    assert!(printed.contains(&format!("({changed} of 4800)")), "{printed}");
    assert!(changed > 50, "the mirror sphere changes {changed} pixels");
    // Both EXRs carry the same channels, so position-matching tools (idiff) line up.
    let names = |c: &[(String, Vec<f32>)]| c.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
    assert_eq!(names(&d), names(&f));
    let png = image::open(out.join("compare.png")).expect("the side-by-side PNG reads back").to_rgb8();
    assert!(png.width() > 3 * 80 && png.height() > 60, "{}x{}", png.width(), png.height());

    let bad = whitted(&["compare", scene.to_str().unwrap(), "--depths", "5", "-o", out.to_str().unwrap()], &dir);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("at least two"));
}

/// `whitted study` writes its table, plot and summary; errors fall as spp grows,
/// the fitted slope is reported, a rerun gives the same errors, and on the analytic
/// sphere the reference is the closed form.
#[test]
fn study_writes_its_files_and_repeats_its_errors() {
    let dir = scratch("study");
    let run = |scene: &str, out: &str, extra: &[&str]| {
        let (scene, out) = (scene_path(scene), dir.join(out));
        let args = ["study", scene.to_str().unwrap(), "-o", out.to_str().unwrap(), "--width", "64", "--height", "48"];
        let result = whitted(&[&args[..], &["-q", "--repeats", "1"], extra].concat(), &dir);
        assert_success(&result);
        let json: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("study.json")).unwrap()).expect("study.json parses");
        (out, json, String::from_utf8_lossy(&result.stdout).into_owned())
    };
    let sweep = ["--spp", "1,4,16", "--sampler", "stratified,sobol", "--reference-spp", "64"];
    let (out, json, printed) = run("cornell", "cornell", &sweep);
    for file in ["study.csv", "study.json", "study.svg", "study.png", "study.md"] {
        assert!(out.join(file).is_file(), "{file} missing");
    }
    let csv = std::fs::read_to_string(out.join("study.csv")).unwrap();
    assert!(csv.starts_with("axis,sampler,spp,depth,bvh,load_s,build_s,render_s,time_s"));
    // 2 samplers x 3 spp, depths 0,1,2,3,4,6,8,12,16,24,32 (cornell has a mirror), 3 BVH
    // qualities.
    assert_eq!(csv.lines().count(), 1 + 6 + 11 + 3);
    let runs = json["runs"].as_array().unwrap();
    let rmse = |axis: &str, sampler: &str, spp: u64| {
        runs.iter()
            .find(|r| r["axis"] == axis && r["sampler"] == sampler && r["spp"] == spp)
            .map(|r| r["rmse"].as_f64().unwrap())
            .unwrap()
    };
    for s in ["stratified", "sobol"] {
        assert!(rmse("spp", s, 1) > rmse("spp", s, 4) && rmse("spp", s, 4) > rmse("spp", s, 16), "{s}");
        let slope = json["slopes"][s].as_f64().unwrap();
        assert!((-1.5..-0.3).contains(&slope), "{s}: slope {slope}");
    }
    assert!(json["references"][0].as_str().unwrap().contains("64 spp"));
    assert!(printed.contains("fitted slope"), "{printed}");
    // The converged depth has no error left; depth 0 misses the mirror's light.
    let depth_rmse = |d: u64| runs.iter().find(|r| r["axis"] == "depth" && r["depth"] == d).unwrap()["rmse"].as_f64();
    assert!(depth_rmse(0).unwrap() > depth_rmse(8).unwrap());
    // The BVH changes no pixel.
    let bvh: Vec<f64> = runs.iter().filter(|r| r["axis"] == "bvh").map(|r| r["rmse"].as_f64().unwrap()).collect();
    assert!(bvh.len() == 3 && bvh.iter().all(|&e| e == bvh[0]), "{bvh:?}");

    // A rerun: the same errors, to the last digit.
    let (_, again, _) = run("cornell", "cornell-again", &sweep);
    let errors =
        |j: &serde_json::Value| j["runs"].as_array().unwrap().iter().map(|r| r["rmse"].clone()).collect::<Vec<_>>();
    assert_eq!(errors(&json), errors(&again));

    // The analytic sphere: measured against the closed form, and the error falls.
    let (_, analytic, _) =
        run("analytic_sphere", "analytic", &["--spp", "1,4,16", "--sampler", "cmj", "--bvh", "medium"]);
    assert!(analytic["references"][0].as_str().unwrap().starts_with("closed form"), "{}", analytic["references"]);
    let a = analytic["runs"].as_array().unwrap();
    let e: Vec<f64> = a.iter().filter(|r| r["axis"] == "spp").map(|r| r["rmse"].as_f64().unwrap()).collect();
    assert!(e[0] > e[1] && e[1] > e[2], "{e:?}");
}

/// `--aov` selects the layers, `all` writes every one, `--half` writes
/// float16 except depth, positions and ids, and an unknown layer is a clear error.
#[test]
fn aov_selects_layers_and_half_halves_them() {
    let dir = scratch("aov");
    let scene = scene_path("cornell");
    let run = |name: &str, extra: &[&str]| {
        let out = dir.join(name);
        let args =
            ["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap(), "--width", "32", "--height", "24", "-q"];
        assert_success(&whitted(&[&args[..], extra].concat(), &dir));
        exr::prelude::read_all_flat_layers_from_file(&out).unwrap()
    };
    let names = |img: &exr::prelude::FlatImage| -> Vec<String> {
        img.layer_data[0].channel_data.list.iter().map(|c| c.name.to_string()).collect()
    };
    let only = run("only.exr", &["--aov", "Z,N"]);
    assert_eq!(names(&only), ["A", "B", "G", "N.X", "N.Y", "N.Z", "R", "Z"]);
    let all = run("all.exr", &["--aov", "all"]);
    // 43 fixed channels (emission, transmission and occlusion among them), bounce1..5
    // (the default depth) and one light's nine.
    assert_eq!(names(&all).len(), 43 + 5 * 3 + 9);
    assert!(names(&all).iter().any(|n| n == "P.X") && names(&all).iter().any(|n| n == "material_id"));
    let half = run("half.exr", &["--aov", "all", "--half"]);
    for c in &half.layer_data[0].channel_data.list {
        let is_f16 = matches!(c.sample_data, FlatSamples::F16(_));
        let keeps_f32 =
            matches!(c.name.to_string().as_str(), "Z" | "P.X" | "P.Y" | "P.Z" | "material_id" | "instance_id");
        assert_eq!(is_f16, !keeps_f32, "channel {}", c.name);
    }
    // A command-line error is clap's: its usage lines, exit status 2.
    let bad = whitted(&["render", scene.to_str().unwrap(), "--aov", "glow"], &dir);
    let stderr = String::from_utf8_lossy(&bad.stderr);
    assert_eq!(bad.status.code(), Some(2));
    assert!(stderr.contains("unknown layer \"glow\"") && !stderr.contains("panicked"), "{stderr}");
}

/// Deep recursion runs in constant stack: a closed box whose every surface is a perfect
/// mirror (scenes/mirror_box.gltf with kr = 1 everywhere), with no throughput cutoff,
/// renders, compares and studies at 100000 bounces. The recursive tracer this guards
/// against overflowed its stack near 3000.
#[test]
fn perfect_mirror_box_at_depth_100000_runs_in_every_command() {
    let dir = scratch("perfect_mirror_box_at_depth_100000_runs_in_every_command");
    let mut g: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(scene_path("mirror_box")).unwrap()).unwrap();
    for m in g["materials"].as_array_mut().unwrap() {
        m["extras"]["whitted_phong"]["kr"] = serde_json::json!(1.0);
    }
    let scene = dir.join("perfect_mirror_box.gltf");
    std::fs::write(&scene, serde_json::to_string(&g).unwrap()).unwrap();
    let scene = scene.to_str().unwrap();
    let view = ["--width", "4", "--height", "3", "-q"];
    let small = [&view[..], &["--min-throughput", "0"]].concat();
    let render = whitted(&[&["render", scene, "--max-depth", "100000", "-o", "deep.exr"][..], &small].concat(), &dir);
    assert_success(&render);
    // Every path bounces until the limit: 12 pixels x 100000 reflection rays.
    let line = String::from_utf8_lossy(&render.stdout);
    assert!(line.contains("12 primary") && line.contains("1200000 reflection"), "{line}");
    let (_, _, channels) = read_exr(&dir.join("deep.exr"));
    assert!(channel(&channels, "R").iter().all(|v| v.is_finite() && *v > 0.0));
    assert_success(&whitted(&[&["compare", scene, "--depths", "0,100000", "-o", "cmp"][..], &small].concat(), &dir));
    let study = [
        &["study", scene, "--spp", "1", "--sampler", "sobol", "--bvh", "fast", "--depth", "100000"][..],
        &["--repeats", "1", "--reference-spp", "1", "-o", "study"],
    ]
    .concat();
    // study has no --min-throughput: with kr = 1 no path falls below the cutoff anyway.
    assert_success(&whitted(&[&study[..], &view[..]].concat(), &dir));
}

/// scenes/mirror_box.gltf, a closed box of kr 0.9 mirrors, at depth 1000: the throughput
/// cutoff ends every path (none reaches the depth limit), and no path escapes the box: a
/// copy with a 1e6 red background renders the same image at depth 5 and at 1000.
#[test]
fn closed_mirror_box_at_depth_1000_ends_by_throughput_and_no_path_escapes() {
    let dir = scratch("closed_mirror_box");
    let text = std::fs::read_to_string(scene_path("mirror_box")).unwrap();
    let mut g: serde_json::Value = serde_json::from_str(&text).unwrap();
    g["scenes"][0]["extras"]["whitted"]["background"] = serde_json::json!([1e6, 0.0, 0.0]);
    let red = dir.join("red_background.gltf");
    std::fs::write(&red, serde_json::to_string(&g).unwrap()).unwrap();
    let render = |scene: &Path, depth: &str, out: &str| {
        let exr = dir.join(out);
        let args = ["render", scene.to_str().unwrap(), "-o", exr.to_str().unwrap(), "--width", "64", "--height", "48"];
        assert_success(&whitted(&[&args[..], &["--max-depth", depth, "-q"]].concat(), &dir));
        exr
    };
    for depth in ["5", "1000"] {
        let black = read_exr(&render(&scene_path("mirror_box"), depth, &format!("black{depth}.exr"))).2;
        let red = read_exr(&render(&red, depth, &format!("red{depth}.exr"))).2;
        for c in ["R", "G", "B"] {
            assert_eq!(channel(&black, c), channel(&red, c), "depth {depth}: a path escaped the box ({c})");
        }
    }
    let meta = exr::meta::MetaData::read_from_file(dir.join("black1000.exr"), false).unwrap();
    let counter = |key: &str| -> u64 {
        let header = &meta.headers[0].own_attributes.other;
        let value = header.iter().find(|(k, _)| k.to_string() == format!("whitted/{key}")).unwrap().1;
        let exr::meta::attribute::AttributeValue::Text(text) = value else { panic!("whitted/{key}: {value:?}") };
        text.to_string().parse().unwrap()
    };
    assert_eq!(counter("pathsCutAtDepth"), 0);
    assert!(counter("pathsCutByThroughput") > 0);
}

/// `whitted bench` on a generated terrain and a scene file: bench.json has one entry per
/// scene with the counts the settings imply (one primary ray a pixel, the terrain's
/// 2 k^2 triangles, a pass per thread count and a time per run), and bench.md its table.
#[test]
fn bench_measures_generated_and_file_scenes() {
    let dir = scratch("bench");
    let cornell = scene_path("cornell");
    let out = whitted(
        &["bench", cornell.to_str().unwrap(), "--generated", "1000", "--width", "48", "--height", "27", "--runs", "2"],
        &dir,
    );
    assert_success(&out);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("bench/bench.json")).unwrap()).unwrap();
    let scenes = json["scenes"].as_array().unwrap();
    assert_eq!(scenes.len(), 2);
    // 1000 triangles asked: 22 x 22 quads.
    assert_eq!(scenes[1]["triangles"], 968);
    assert!(dir.join("bench/generated/terrain-968.glb").exists());
    for s in scenes {
        assert_eq!(s["resolution"], serde_json::json!([48, 27]));
        assert_eq!(s["build_s"].as_array().unwrap().len(), 2);
        for pass in ["primary", "shadow", "frame"] {
            let passes = s[pass].as_array().unwrap();
            assert_eq!(passes.iter().map(|p| p["threads"].as_u64().unwrap()).collect::<Vec<_>>(), [1, 2], "{pass}");
            assert!(passes.iter().all(|p| p["seconds"].as_array().unwrap().len() == 2), "{pass}");
        }
        assert_eq!(s["primary"][0]["rays"], 48 * 27);
        assert_eq!(s["frame_rays"]["primary"], 48 * 27);
        assert!(s["bytes_per_triangle"].as_f64().unwrap() > 36.0, "at least the leaf triangles' 36 bytes");
        assert!(s["exr_bytes"].as_u64().unwrap() > 0);
    }
    let table = std::fs::read_to_string(dir.join("bench/bench.md")).unwrap();
    assert_eq!(table.lines().count(), 4, "{table}");
}

/// Every `--exr-compression` is lossless: float32 and float16 files hold, channel by
/// channel, exactly the values of the uncompressed file, as the exr crate reads them,
/// and OpenEXR's own reader (through `exrheader` and OpenImageIO's `idiff`) reads each
/// and finds it equal to the PIZ file, which the exr crate writes. 97 x 61 pixels: an
/// odd width, and a last ZIP block of 13 scanlines.
#[test]
fn exr_compressions_are_lossless_and_read_by_openexr() {
    let dir = scratch("exr-compression");
    let scene = scene_path("cornell");
    let openexr = tool_available("exrheader", "openexr") && tool_available("idiff", "openimageio-tools");
    for half in [false, true] {
        let path = |c: &str| dir.join(format!("{c}{}.exr", if half { "-half" } else { "" }));
        for c in ["none", "rle", "zips", "zip", "piz"] {
            let mut args = vec!["render", scene.to_str().unwrap(), "--width", "97", "--height", "61", "--spp", "2"];
            args.extend(["--aov", "all", "--exr-compression", c, "-q"]);
            if half {
                args.push("--half");
            }
            let out = path(c);
            args.extend(["-o", out.to_str().unwrap()]);
            assert_success(&whitted(&args, &dir));
        }
        let (w, h, reference) = read_exr(&path("none"));
        assert_eq!((w, h), (97, 61));
        for c in ["rle", "zips", "zip", "piz"] {
            let (_, _, channels) = read_exr(&path(c));
            assert_eq!(channels.len(), reference.len(), "{c}");
            for ((name, values), (ref_name, ref_values)) in channels.iter().zip(&reference) {
                assert_eq!(name, ref_name, "{c}");
                let same = values.iter().zip(ref_values).all(|(a, b)| a.to_bits() == b.to_bits());
                assert!(same, "{c}, half {half}: channel {name} differs from the uncompressed file");
            }
            if openexr && c != "piz" {
                let header = Command::new("exrheader").arg(path(c)).output().unwrap();
                assert!(header.status.success(), "exrheader on {c}: {}", String::from_utf8_lossy(&header.stderr));
                let idiff = Command::new("idiff").arg("-a").args([path("piz"), path(c)]).output().unwrap();
                let text = String::from_utf8_lossy(&idiff.stdout);
                assert!(idiff.status.success() && text.contains("PASS"), "idiff piz against {c}: {text}");
            }
        }
    }
}

/// `--falloff` and `--spot` reach every light and are recorded in the EXR header:
/// scenes/lights.gltf (a point, a spot and a directional light) changes under `--falloff
/// none` and under `--spot smoothstep`, and `--spot povray` is smoothstep's curve.
#[test]
fn light_model_switches_reach_the_lights() {
    let dir = scratch("light_model_switches_reach_the_lights");
    let scene = scene_path("lights");
    // The render's R channel and its header attribute `whitted/{key}`.
    let run = |name: &str, extra: &[&str], key: &str| -> (Vec<f32>, String) {
        let out = dir.join(name);
        let args =
            ["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap(), "--width", "32", "--height", "24", "-q"];
        assert_success(&whitted(&[&args[..], extra].concat(), &dir));
        let meta = exr::meta::MetaData::read_from_file(&out, false).unwrap();
        let header = &meta.headers[0].own_attributes.other;
        let value = header.iter().find(|(k, _)| k.to_string() == format!("whitted/{key}")).unwrap().1;
        let exr::meta::attribute::AttributeValue::Text(text) = value else { panic!("whitted/{key}: {value:?}") };
        (channel(&read_exr(&out).2, "R").to_vec(), text.to_string())
    };
    let (base, falloff) = run("khr.exr", &[], "falloff");
    assert_eq!(falloff, "khr");
    let (flat, falloff) = run("none.exr", &["--falloff", "none"], "falloff");
    assert_eq!(falloff, "none");
    assert_ne!(flat, base);
    let (smooth, _) = run("smooth.exr", &["--spot", "smoothstep"], "spot");
    let (pov, spot) = run("povray.exr", &["--spot", "povray"], "spot");
    assert_eq!(spot, "povray");
    assert_ne!(smooth, base);
    assert_eq!(smooth, pov);
}

/// scenes/light_terms.gltf's three lights each emit one term (whitted_light): in the
/// per-light layers light0 gives only ambient light, light1 only diffuse, light2 only
/// specular, each non-zero somewhere, and the three sum with the scene's (zero) ambient
/// light to the ambient, diffuse and specular layers.
#[test]
fn separate_light_terms_stay_separate() {
    let dir = scratch("separate_light_terms_stay_separate");
    let out = dir.join("terms.exr");
    let scene = scene_path("light_terms");
    let args = ["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap()];
    assert_success(&whitted(
        &[&args[..], &["--width", "64", "--height", "36", "--aov", "light,ambient,diffuse,specular", "-q"]].concat(),
        &dir,
    ));
    let (_, _, channels) = read_exr(&out);
    let sum = |name: &str| channel(&channels, name).iter().map(|v| *v as f64).sum::<f64>();
    for (light, term) in [(0, "ambient"), (1, "diffuse"), (2, "specular")] {
        for other in ["ambient", "diffuse", "specular"] {
            let total = sum(&format!("light{light}.{other}.R"));
            if other == term {
                assert!(total > 0.0, "light{light}.{other} is empty");
            } else {
                assert_eq!(total, 0.0, "light{light}.{other}");
            }
        }
        let layer = channel(&channels, &format!("{term}.G"));
        let own = channel(&channels, &format!("light{light}.{term}.G"));
        assert!(
            layer.iter().zip(own).all(|(a, b)| (a - b).abs() <= 1e-5 * a.abs().max(1e-3)),
            "{term} is light{light}'s"
        );
    }
}

/// Ambient occlusion's options are refused when they cannot mean anything: no rays, a
/// distance that is not a number > 0 (one line, exit 1, nothing written).
#[test]
fn occlusion_options_are_checked() {
    let dir = scratch("occlusion_options");
    let scene = scene_path("cornell");
    for (option, value, message) in [
        ("--ao-samples", "0", "--ao-samples must be at least 1"),
        ("--ao-distance", "0", "--ao-distance must be a finite number > 0"),
        ("--ao-distance", "NaN", "--ao-distance must be a finite number > 0"),
        ("--ao-distance", "inf", "--ao-distance must be a finite number > 0"),
    ] {
        let out = dir.join("never.png");
        let args = ["render", scene.to_str().unwrap(), "--ambient", "occlusion", option, value, "-o"];
        let bad = whitted(&[&args[..], &[out.to_str().unwrap(), "-q"]].concat(), &dir);
        assert_eq!(bad.status.code(), Some(2), "{option} {value}");
        assert_eq!(String::from_utf8_lossy(&bad.stderr).trim(), format!("whitted: {message}"), "{option} {value}");
        assert!(!out.exists());
    }
}

/// Issue 14, defect 1: a scene without a camera whose extent is 1e19 or more (finite f32
/// node scales) panicked in the framing camera. Now 1e19 and 1e30 render (exit 0, no
/// panic), and an extent beyond what any finite camera frames (3e38) is a one-line error.
#[test]
fn huge_scenes_without_a_camera_are_framed_or_refused() {
    let dir = scratch("huge");
    let scaled = |scale: &str| {
        let path = dir.join(format!("scale{scale}.gltf"));
        let json = format!(
            r#"{{"asset":{{"version":"2.0"}},"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0,"scale":[{scale},{scale},{scale}]}}],
            "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}],
            "accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}}],
            "bufferViews":[{{"buffer":0,"byteLength":36}}],
            "buffers":[{{"byteLength":36,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}}]}}"#
        );
        std::fs::write(&path, json).unwrap();
        path.to_str().unwrap().to_string()
    };
    for scale in ["1e19", "1e30"] {
        let out = dir.join(format!("{scale}.png"));
        let run = whitted(
            &["render", &scaled(scale), "--width", "32", "--height", "24", "-o", out.to_str().unwrap(), "-q"],
            &dir,
        );
        assert_success(&run);
        assert!(out.exists(), "{scale}");
    }
    assert_clean_failure(&["render", &scaled("3e38"), "-q"], &dir, "too large to frame one: add a camera");
}

/// Issue 14, defect 3: a closed stdout (`whitted render ... | true`) panicked with exit
/// 101 ("failed printing to stdout"). Now the message is dropped and the command ends as
/// it would have: render, diff and compare exit 0 with their files written.
#[test]
fn a_closed_stdout_is_not_a_panic() {
    use std::process::Stdio;
    let dir = scratch("closed_stdout");
    let scene = scene_path("cornell");
    let run = |args: &[&str]| {
        let mut child = Command::new(env!("CARGO_BIN_EXE_whitted"))
            .args(args)
            .current_dir(&dir)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success() && !stderr.contains("panicked"), "{args:?}: {:?} {stderr}", out.status);
    };
    let (a, b) = (dir.join("a.exr"), dir.join("b.exr"));
    let size = ["--width", "32", "--height", "24", "-q"];
    run(&[&["render", scene.to_str().unwrap(), "-o", a.to_str().unwrap()][..], &size].concat());
    run(&[&["render", scene.to_str().unwrap(), "--max-depth", "0", "-o", b.to_str().unwrap()][..], &size].concat());
    assert!(a.exists() && b.exists());
    run(&["diff", a.to_str().unwrap(), b.to_str().unwrap()]);
    let out = dir.join("cmp");
    run(&[&["compare", scene.to_str().unwrap(), "-o", out.to_str().unwrap()][..], &size].concat());
    assert!(out.join("compare.png").exists());
}

/// Issue 14, defects 4, 5 and 10. `diff -o b.exr` replaced the input b.exr with a PNG
/// and `-o heat.exr` wrote PNG bytes under an EXR name; a scene named s.png rendered
/// with `-o s.png` was overwritten by its image (so would a texture be); NaN limits and
/// a reference of 0 spp were accepted. Each is now refused before anything is written,
/// the inputs left byte for byte as they were.
#[test]
fn outputs_never_replace_inputs_and_nonsense_options_are_refused() {
    let dir = scratch("outputs_and_inputs");
    let scene = scene_path("cornell");
    let (a, b) = (dir.join("a.exr"), dir.join("b.exr"));
    for (out, depth) in [(&a, "5"), (&b, "0")] {
        let args = ["render", scene.to_str().unwrap(), "--width", "32", "--height", "24", "--max-depth", depth];
        assert_success(&whitted(&[&args[..], &["-o", out.to_str().unwrap(), "-q"]].concat(), &dir));
    }
    let before = std::fs::read(&b).unwrap();
    let (a, b) = (a.to_str().unwrap(), b.to_str().unwrap());
    assert_clean_failure(&["diff", a, b, "-o", b], &dir, "diff -o writes a PNG heat map; name it .png");
    assert_clean_failure(&["diff", a, b, "-o", "heat.exr"], &dir, "name it .png");
    assert!(!dir.join("heat.exr").exists());
    // An input named .png is an input all the same.
    std::fs::copy(b, dir.join("b.png")).unwrap();
    assert_clean_failure(&["diff", a, "b.png", "-o", "./b.png"], &dir, "which the command reads");
    assert_eq!(std::fs::read(dir.join("b.png")).unwrap(), before);
    assert_eq!(std::fs::read(b).unwrap(), before);

    // The scene file itself, reached by another path, and a texture it reads.
    let folder = dir.join("scene");
    std::fs::create_dir_all(&folder).unwrap();
    let text = std::fs::read(&scene).unwrap();
    std::fs::write(folder.join("s.png"), &text).unwrap();
    assert_clean_failure(
        &["render", "scene/s.png", "-o", "scene/../scene/s.png", "-q"],
        &dir,
        "which the command reads",
    );
    assert_eq!(std::fs::read(folder.join("s.png")).unwrap(), text);
    let texture = image::RgbImage::from_pixel(2, 2, image::Rgb([200, 100, 50]));
    texture.save(folder.join("tex.png")).unwrap();
    let textured = String::from_utf8(text.clone())
        .unwrap()
        .replacen(
            "\"materials\": [",
            "\"images\": [{\"uri\": \"tex.png\"}], \"textures\": [{\"source\": 0}], \"materials\": [",
            1,
        )
        .replacen(
            "\"pbrMetallicRoughness\": {",
            "\"pbrMetallicRoughness\": {\"baseColorTexture\": {\"index\": 0}, ",
            1,
        );
    std::fs::write(folder.join("t.gltf"), textured).unwrap();
    let tex_before = std::fs::read(folder.join("tex.png")).unwrap();
    assert_clean_failure(&["render", "scene/t.gltf", "-o", "scene/tex.png", "-q"], &dir, "which the command reads");
    assert_eq!(std::fs::read(folder.join("tex.png")).unwrap(), tex_before);

    for (args, message) in [
        (vec!["diff", a, b, "--fail-above", "NaN"], "expected a number >= 0"),
        (vec!["render", scene.to_str().unwrap(), "--min-throughput", "NaN"], "expected a finite number >= 0"),
        (vec!["study", scene.to_str().unwrap(), "--reference-spp", "0"], "0 is not in 1.."),
    ] {
        let out = whitted(&args, &dir);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(String::from_utf8_lossy(&out.stderr).contains(message), "{args:?}");
    }
}

/// Issue 14, defects 11 and 12: messages in words, not Rust's debug text or serde's
/// "expected value at line 1 column 1"; names from a file cannot drive the terminal;
/// negative sizes are named as such; asset.version 3.0 and glTF 1.0 are refused.
#[test]
fn messages_say_what_is_wrong_in_words() {
    let dir = scratch("messages");
    let write = |name: &str, bytes: &[u8]| {
        std::fs::write(dir.join(name), bytes).unwrap();
        name.to_string()
    };
    let bom = write("bom.gltf", b"\xEF\xBB\xBF{\"asset\":{\"version\":\"2.0\"}}");
    let random = write("random.glb", &(0..300u32).map(|i| (i * 7919 % 251) as u8).collect::<Vec<_>>());
    let v1 = write("v1.gltf", br#"{"asset":{"version":"1.0"},"meshes":{"a":{}}}"#);
    let v3 = write("v3.gltf", br#"{"asset":{"version":"3.0"},"scenes":[{"nodes":[]}]}"#);
    let light = |name: &str, range: &str| {
        format!(
            r#"{{"asset":{{"version":"2.0"}},"extensionsUsed":["KHR_lights_punctual"],"scenes":[{{"nodes":[0]}}],
            "nodes":[{{"extensions":{{"KHR_lights_punctual":{{"light":0}}}}}}],
            "extensions":{{"KHR_lights_punctual":{{"lights":[{{"type":"point","name":"{name}","range":{range}}}]}}}}}}"#
        )
    };
    let ranged = write("range.gltf", light("lamp", "-1").as_bytes());
    let escape = write("escape.gltf", light("red\\u001b[31mlamp", "-1").as_bytes());
    for (file, expected) in [
        (&bom, "bom.gltf: not a valid glTF 2.0 file: it begins with a byte order mark"),
        (&random, "random.glb: not a valid glTF 2.0 file: it does not begin with GLB's magic 'glTF', nor is it JSON"),
        (&v1, "v1.gltf: not a valid glTF 2.0 file: it is glTF 1.0; whitted reads glTF 2.0"),
        (&v3, "v3.gltf: not a valid glTF 2.0 file: its asset.version is \"3.0\""),
        (&ranged, "range -1 must be positive"),
        (&escape, "red\\u{1b}[31mlamp"),
    ] {
        assert_clean_failure(&["render", file, "-q"], &dir, expected);
    }
    // diff named the OS error twice ("No such file or directory (os error 2): No such
    // file or directory (os error 2)").
    let missing = whitted(&["diff", "missing.exr", &v3], &dir);
    let stderr = String::from_utf8_lossy(&missing.stderr).to_string();
    assert_eq!(stderr.matches("os error 2").count(), 1, "{stderr}");
    assert!(stderr.starts_with("whitted: missing.exr: cannot read as EXR: "), "{stderr}");
    // Issue 14, defect 9 (in part): thousands of threads took minutes to start.
    let cornell = scene_path("cornell");
    assert_clean_failure(&["render", cornell.to_str().unwrap(), "--threads", "5000", "-q"], &dir, "at most 1024");
    let out = whitted(&["render", &v3, "--width", "-64"], &dir);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("invalid value '-64' for '--width <W>'"));
}

/// Issue 14, defect 2: a closed kr = 1 mirror box at depth 3000 and more overflowed the
/// stack in `render`, `compare --depths 0,100000` and `study --depth 100000`. Bounces
/// are a loop now (a tree from an explicit stack with glass); each command runs to the
/// end at depth 100000 on a small image, where a few paths bounce thousands of times.
#[test]
fn a_perfect_mirror_box_at_depth_100000_does_not_overflow() {
    let dir = scratch("deep_box");
    let text = std::fs::read_to_string(scene_path("mirror_box")).unwrap().replace("\"kr\": 0.9", "\"kr\": 1.0");
    let scene = dir.join("perfect_box.gltf");
    std::fs::write(&scene, text).unwrap();
    let scene = scene.to_str().unwrap();
    let tiny = ["--width", "64", "--height", "48", "--min-throughput", "0", "-q"];
    assert_success(&whitted(
        &[&["render", scene, "--max-depth", "100000", "-o", "deep.exr"][..], &tiny].concat(),
        &dir,
    ));
    let (_, _, channels) = read_exr(&dir.join("deep.exr"));
    assert!(channel(&channels, "R").iter().all(|v| v.is_finite()));
    // Some paths bounce thousands of times (far past where the old recursion overflowed).
    let header = String::from_utf8_lossy(&std::fs::read(dir.join("deep.exr")).unwrap()[..8192]).to_string();
    let rays = header.split("whitted/reflectionRays").nth(1).unwrap();
    let rays: u64 = rays
        .chars()
        .skip_while(|c| !c.is_ascii_digit())
        .take_while(char::is_ascii_digit)
        .collect::<String>()
        .parse()
        .unwrap();
    assert!(rays > 10_000, "only {rays} reflection rays");
    assert_success(&whitted(&[&["compare", scene, "--depths", "0,100000", "-o", "cmp"][..], &tiny].concat(), &dir));
    assert!(dir.join("cmp/depth100000.exr").exists());
    let study = ["study", scene, "--spp", "1", "--depth", "100000", "--reference-spp", "1", "-o", "study"];
    assert_success(&whitted(&[&study[..], &tiny[..4], &["-q"]].concat(), &dir));
}
