//! Issue 15, a render split over a farm's jobs: `render --region` and `--tile` give the
//! pixels of a whole render exactly, in an EXR whose data window sits in the whole
//! image's display window; `whitted merge` joins them into the whole render, channel for
//! channel and counter for counter, and refuses parts of another render; `--frames`
//! renders an animation to numbered files; `whitted check` lists what a folder lacks.

mod common;

use std::collections::BTreeMap;
use std::path::Path;

use common::{assert_clean_failure, assert_success, scene_path, scratch, tool_available, whitted};

/// Every channel of an EXR by name, as bits (a half reads back as the float it holds).
fn channels(path: &Path) -> BTreeMap<String, Vec<u32>> {
    let image = whitted_analysis::diff::read_exr(path).expect("EXR reads back");
    image.channels.into_iter().map(|(name, values)| (name, values.iter().map(|v| v.to_bits()).collect())).collect()
}

/// An EXR's data window `(x0, y0, width, height)`, its display window's size and its
/// `whitted/...` entries.
type Header = ((i32, i32, usize, usize), (usize, usize), BTreeMap<String, String>);

/// The [`Header`] of `path`, read with the exr crate's own header parser.
fn header(path: &Path) -> Header {
    let meta = exr::meta::MetaData::read_from_file(path, false).unwrap();
    let h = &meta.headers[0];
    let display = &h.shared_attributes.display_window;
    assert_eq!((display.position.0, display.position.1), (0, 0), "{}", path.display());
    let entries = h
        .own_attributes
        .other
        .iter()
        .filter_map(|(k, v)| match v {
            exr::meta::attribute::AttributeValue::Text(t) => {
                Some((k.to_string().strip_prefix("whitted/")?.to_string(), t.to_string()))
            }
            _ => None,
        })
        .collect();
    let p = h.own_attributes.layer_position;
    ((p.0, p.1, h.layer_size.0, h.layer_size.1), (display.size.0, display.size.1), entries)
}

/// The entries that may differ between two runs of the same render: what it cost in
/// time and how it was asked for.
const RUN_ENTRIES: [&str; 4] = ["commandLine", "renderSeconds", "bvhBuildSeconds", "partCommandLine"];

fn without_run_entries(mut entries: BTreeMap<String, String>) -> BTreeMap<String, String> {
    for key in RUN_ENTRIES.iter().chain(&["mergedFrom"]) {
        entries.remove(*key);
    }
    entries
}

/// A copy of the EXR at `path` at `out`, its header's `whitted/{key}` set to `value`.
fn with_entry(path: &Path, key: &str, value: &str, out: &Path) {
    use exr::prelude::{ReadChannels, ReadLayers, WritableImage};
    let mut image = exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .all_layers()
        .all_attributes()
        .from_file(path)
        .unwrap();
    let name = exr::meta::attribute::Text::from(format!("whitted/{key}").as_str());
    let text = exr::meta::attribute::AttributeValue::Text(exr::meta::attribute::Text::from(value));
    image.layer_data[0].attributes.other.insert(name, text);
    image.write().to_file(out).unwrap();
}

/// The crop `(x0, y0, w, h)` of an image `width` wide, row by row.
fn crop(values: &[u32], width: usize, (x0, y0, w, h): (usize, usize, usize, usize)) -> Vec<u32> {
    (y0..y0 + h).flat_map(|y| values[y * width + x0..y * width + x0 + w].iter().copied()).collect()
}

fn render(scene: &Path, extra: &[&str], out: &Path, dir: &Path) {
    let mut args = vec!["render", scene.to_str().unwrap(), "--width", "97", "--height", "61", "--spp", "3"];
    args.extend(["--aov", "all", "-q", "-o", out.to_str().unwrap()]);
    args.extend(extra);
    assert_success(&whitted(&args, dir));
}

/// Seven tiles of the mirrors (bounce layers), lights (three lights' layers) and glass
/// (refraction) scenes: each tile holds the whole render's rows in every channel and says where
/// in its data window; merged, they are the whole render in every channel, with its
/// counters; and 1 and 2 threads give the same files but for the times.
#[test]
fn seven_tiles_merge_into_the_whole_render_exactly() {
    let dir = scratch("farm_tiles");
    for name in ["mirrors", "lights", "glass"] {
        let scene = scene_path(name);
        let whole = dir.join(format!("{name}.exr"));
        render(&scene, &["--threads", "2"], &whole, &dir);
        let full = channels(&whole);
        assert!(full.len() > 40 && full.contains_key("light0.diffuse.R"), "{name}: {:?}", full.keys());
        let mut tiles = Vec::new();
        let mut next_row = 0;
        for i in 1..=7 {
            let tile = dir.join(format!("{name}.t{i}.exr"));
            // Odd tiles on one thread, even ones on two.
            let threads = if i % 2 == 1 { "1" } else { "2" };
            render(&scene, &["--tile", &format!("{i}/7"), "--threads", threads], &tile, &dir);
            let ((x0, y0, w, h), display, entries) = header(&tile);
            // floor(61 (i-1) / 7) to floor(61 i / 7): 8 or 9 rows, one after the other.
            assert_eq!((x0, y0 as usize, w, display), (0, next_row, 97, (97, 61)), "{name} tile {i}");
            assert_eq!(y0 as usize + h, 61 * i / 7, "{name} tile {i}");
            assert_eq!(entries["tile"], format!("{i}/7"));
            next_row += h;
            let part = channels(&tile);
            assert_eq!(part.keys().collect::<Vec<_>>(), full.keys().collect::<Vec<_>>(), "{name} tile {i}");
            for (channel, values) in &part {
                let expected = crop(&full[channel], 97, (0, y0 as usize, w, h));
                assert!(*values == expected, "{name} tile {i}: channel {channel} differs from the whole render");
            }
            tiles.push(tile.to_str().unwrap().to_string());
        }
        assert_eq!(next_row, 61);
        let merged = dir.join(format!("{name}.merged.exr"));
        let mut args = vec!["merge"];
        args.extend(tiles.iter().rev().map(String::as_str));
        args.extend(["-o", merged.to_str().unwrap()]);
        assert_success(&whitted(&args, &dir));
        let joined = channels(&merged);
        for (channel, values) in &full {
            assert!(joined[channel] == *values, "{name}: merged channel {channel} differs from the whole render");
        }
        assert_eq!(joined.len(), full.len());
        let (window, display, entries) = header(&merged);
        assert_eq!((window, display), ((0, 0, 97, 61), (97, 61)));
        // The counters are the parts' sums: those of the whole render.
        let (_, _, whole_entries) = header(&whole);
        let expected = without_run_entries(whole_entries);
        assert_eq!(without_run_entries(entries.clone()), expected, "{name}: merged header");
        assert!(entries["mergedFrom"].starts_with("7 parts: "), "{}", entries["mergedFrom"]);
        let seconds: f64 = (1..=7)
            .map(|i| header(&dir.join(format!("{name}.t{i}.exr"))).2["renderSeconds"].parse::<f64>().unwrap())
            .sum();
        let merged_seconds: f64 = entries["renderSeconds"].parse().unwrap();
        assert!((merged_seconds - seconds).abs() < 1e-5, "{merged_seconds} against the parts' {seconds}");

        // The whole render on 1 thread: the same channels and the same header but times.
        let one = dir.join(format!("{name}.1thread.exr"));
        render(&scene, &["--threads", "1"], &one, &dir);
        assert!(channels(&one) == full, "{name}: 1 and 2 threads differ");
        assert_eq!(without_run_entries(header(&one).2), without_run_entries(header(&whole).2));
    }
}

/// Under ambient occlusion, a tile that sees only the background traces no occlusion
/// ray, yet says the distance the others used: the tiles merge into the whole render,
/// header and all.
#[test]
fn tiles_without_occlusion_rays_belong_to_an_occlusion_render() {
    let dir = scratch("farm_occlusion");
    let scene = scene_path("analytic_sphere");
    let extra = ["--ambient", "occlusion", "--ao-samples", "2"];
    let whole = dir.join("whole.exr");
    render(&scene, &extra, &whole, &dir);
    let mut tiles = Vec::new();
    for i in 1..=10 {
        let tile = dir.join(format!("t{i}.exr"));
        render(&scene, &[&extra[..], &["--tile", &format!("{i}/10")]].concat(), &tile, &dir);
        tiles.push(tile.to_str().unwrap().to_string());
    }
    // The top band misses the sphere.
    let top = header(&dir.join("t1.exr")).2;
    assert_eq!(top["occlusionRays"], "0");
    assert_eq!(top["aoDistance"], header(&whole).2["aoDistance"]);
    let merged = dir.join("merged.exr");
    let mut args = vec!["merge"];
    args.extend(tiles.iter().map(String::as_str));
    args.extend(["-o", merged.to_str().unwrap()]);
    assert_success(&whitted(&args, &dir));
    assert!(channels(&merged) == channels(&whole), "merged channels differ from the whole render");
    assert_eq!(without_run_entries(header(&merged).2), without_run_entries(header(&whole).2));
    let out = whitted(&["check", dir.to_str().unwrap()], &dir);
    assert_success(&out);
}

/// A region that is not whole rows, in float16 and PIZ (the other encoder) and in
/// ZIP with its first row inside a 16-row block: the crop of the whole render, in every
/// channel; OpenEXR's own tools see both windows; a PNG of it is the crop of the PNG.
#[test]
fn a_region_is_the_crop_of_the_whole_render_in_every_encoding() {
    let dir = scratch("farm_region");
    let scene = scene_path("mirrors");
    for (tag, extra) in [("zip", &[][..]), ("piz-half", &["--half", "--exr-compression", "piz"][..])] {
        let whole = dir.join(format!("whole-{tag}.exr"));
        render(&scene, extra, &whole, &dir);
        let part = dir.join(format!("region-{tag}.exr"));
        render(&scene, &[extra, &["--region", "13,21,71,50"]].concat(), &part, &dir);
        let ((x0, y0, w, h), display, entries) = header(&part);
        assert_eq!(((x0, y0, w, h), display), ((13, 21, 58, 29), (97, 61)), "{tag}");
        assert_eq!(entries["region"], "13,21,71,50");
        let (full, cut) = (channels(&whole), channels(&part));
        for (channel, values) in &cut {
            assert!(*values == crop(&full[channel], 97, (13, 21, 58, 29)), "{tag}: channel {channel} differs");
        }
        if tag == "zip" && tool_available("exrheader", "openexr") {
            let text = std::process::Command::new("exrheader").arg(&part).output().unwrap();
            let text = String::from_utf8_lossy(&text.stdout);
            assert!(text.contains("dataWindow (type box2i): (13 21) - (70 49)"), "{text}");
            assert!(text.contains("displayWindow (type box2i): (0 0) - (96 60)"), "{text}");
        }
    }
    let args = |out: &str, region: Option<&str>| {
        let mut a = vec!["render", scene.to_str().unwrap(), "--width", "97", "--height", "61", "--exposure", "0"];
        a.extend(["-q", "-o", out]);
        if let Some(r) = region {
            a.extend(["--region", r]);
        }
        a.into_iter().map(String::from).collect::<Vec<_>>()
    };
    for (out, region) in [("whole.png", None), ("region.png", Some("13,21,71,50"))] {
        let a = args(out, region);
        assert_success(&whitted(&a.iter().map(String::as_str).collect::<Vec<_>>(), &dir));
    }
    let whole = image::open(dir.join("whole.png")).unwrap().to_rgb8();
    let region = image::open(dir.join("region.png")).unwrap().to_rgb8();
    assert_eq!(region.dimensions(), (58, 29));
    for (x, y, p) in region.enumerate_pixels() {
        assert_eq!(p, whole.get_pixel(13 + x, 21 + y), "PNG pixel ({x}, {y}) of the region");
    }

    let r = |region: &str| {
        let mut a = vec!["render", "SCENE", "--width", "97", "--height", "61", "-o", "x.exr"];
        a[1] = scene.to_str().unwrap();
        a.extend(["--region", region]);
        a.into_iter().map(String::from).collect::<Vec<_>>()
    };
    let a = r("0,0,98,61");
    let args: Vec<&str> = a.iter().map(String::as_str).collect();
    assert_clean_failure(&args, &dir, "--region 0,0,98,61 is not inside the 97x61 image");
    let s = scene.to_str().unwrap();
    assert_clean_failure(&["render", s, "--height", "5", "--tile", "1/6", "-o", "x.exr"], &dir, "at most 5 tiles");
    // clap's usage errors: exit 2, the flag and the problem named, no panic.
    for (flag, value, expected) in [
        ("--region", "5,5,5,9", "the region needs x0 < x1 and y0 < y1"),
        ("--region", "1,2,3", "is not x0,y0,x1,y1"),
        ("--tile", "0/6", "tiles are numbered from 1 to N"),
        ("--tile", "3", "is not I/N"),
        ("--frames", "5-2", "the first frame comes after the last"),
    ] {
        let out = whitted(&["render", s, flag, value, "-o", "x.exr"], &dir);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{flag} {value}: {stderr}");
        assert!(stderr.contains(flag) && stderr.contains(expected) && !stderr.contains("panicked"), "{stderr}");
    }
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 6, "a refused render wrote something");
}

/// `merge` refuses a tile of another scene, seed, spp or set of layers, a partial tile,
/// one named twice, overlapping ones, and a set with a tile missing, each with one line
/// naming the part (or the tile) and writing nothing.
#[test]
fn merge_refuses_what_is_not_one_render() {
    let dir = scratch("farm_refusals");
    let cornell = scene_path("cornell");
    let tile = |i: u32, out: &str, extra: &[&str]| {
        let spp = if extra.contains(&"--spp") { &[][..] } else { &["--spp", "2"][..] };
        let mut a = vec!["render", cornell.to_str().unwrap(), "--width", "64", "--height", "48"];
        a.extend(spp);
        let t = format!("{i}/3");
        a.extend(["--tile", &t, "-q", "-o", out]);
        a.extend(extra);
        assert_success(&whitted(&a, &dir));
    };
    for i in 1..=3 {
        tile(i, &format!("t{i}.exr"), &[]);
    }
    tile(2, "seed.exr", &["--seed", "1"]);
    tile(2, "spp.exr", &["--spp", "4"]);
    tile(2, "layers.exr", &["--aov", "Z"]);
    tile(2, "time.exr", &["--time", "0.5"]);
    tile(2, "background.exr", &["--background", "1,0,0"]);
    let mut a = vec!["render", "SCENE", "--width", "64", "--height", "48", "--spp", "2", "--tile", "2/3"];
    let mirrors = scene_path("mirrors");
    a[1] = mirrors.to_str().unwrap();
    a.extend(["-q", "-o", "scene.exr"]);
    assert_success(&whitted(&a, &dir));
    // Stopped at once by its time limit, written anyway: marked partial.
    let s = cornell.to_str().unwrap();
    let stopped = ["render", s, "--width", "64", "--height", "48", "--spp", "4096", "--tile", "2/3", "-q"];
    let out = whitted(&[&stopped[..], &["--time-limit", "0.001", "--partial", "-o", "partial.exr"]].concat(), &dir);
    assert_eq!(out.status.code(), Some(4), "{}", String::from_utf8_lossy(&out.stderr));
    let before: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    for (second, expected) in [
        ("seed.exr", "seed.exr: not part of the same render as t1.exr: another seed (1, not 0)"),
        ("spp.exr", "spp.exr: not part of the same render as t1.exr: another spp (4, not 2)"),
        ("scene.exr", "scene.exr: not part of the same render as t1.exr: another scene file (content hash"),
        ("layers.exr", "layers.exr: not part of the same render as t1.exr: layers \"Z\", not"),
        ("time.exr", "time.exr: not part of the same render as t1.exr: time \"0.5\", not \"rest pose\""),
        (
            "background.exr",
            "background.exr: not part of the same render as t1.exr: background \"1 0 0\", not \"0 0 0\"",
        ),
        ("t1.exr", "t1.exr: named twice among the parts"),
        ("partial.exr", "partial.exr: a partial image (stopped by --time-limit 0.001s"),
    ] {
        assert_clean_failure(&["merge", "t1.exr", second, "t3.exr", "-o", "m.exr"], &dir, expected);
    }
    assert_clean_failure(
        &["merge", "t1.exr", "t3.exr", "-o", "m.exr"],
        &dir,
        "1 tile of 3 missing: tile 2/3 (rows 16-31)",
    );
    let region = ["render", s, "--width", "64", "--height", "48", "--spp", "2", "--region", "0,10,64,20", "-q"];
    assert_success(&whitted(&[&region[..], &["-o", "r.exr"]].concat(), &dir));
    assert_clean_failure(
        &["merge", "t1.exr", "t2.exr", "t3.exr", "r.exr", "-o", "m.exr"],
        &dir,
        "t1.exr: overlaps r.exr",
    );
    assert_clean_failure(&["merge", "t1.exr", "t2.exr", "-o", "t2.exr"], &dir, "which the command reads");
    assert_clean_failure(&["merge", "t1.exr", "missing.exr", "-o", "m.exr"], &dir, "missing.exr");
    let after: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(after.len(), before.len() + 1, "only r.exr is new: {after:?}");

    // The same .gltf, its buffer an external file changed between two tiles: the scene
    // file's hash is the same, the external files' is not.
    use base64::Engine;
    let mut gltf: serde_json::Value = serde_json::from_slice(&std::fs::read(&cornell).unwrap()).unwrap();
    let uri = gltf["buffers"][0]["uri"].as_str().unwrap().to_string();
    let mut bin = base64::engine::general_purpose::STANDARD.decode(uri.split_once(',').unwrap().1).unwrap();
    gltf["buffers"][0]["uri"] = serde_json::json!("external.bin");
    std::fs::write(dir.join("external.gltf"), serde_json::to_vec(&gltf).unwrap()).unwrap();
    std::fs::write(dir.join("external.bin"), &bin).unwrap();
    let external = ["render", "external.gltf", "--width", "64", "--height", "48", "--spp", "2", "-q"];
    assert_success(&whitted(&[&external[..], &["--tile", "1/2", "-o", "e1.exr"]].concat(), &dir));
    // The lowest bit of the first vertex's x: the floor a hair wider, the same size.
    bin[0] ^= 1;
    std::fs::write(dir.join("external.bin"), &bin).unwrap();
    assert_success(&whitted(&[&external[..], &["--tile", "2/2", "-o", "e2.exr"]].concat(), &dir));
    let expected = "e2.exr: not part of the same render as e1.exr: other buffers or images beside the scene file";
    assert_clean_failure(&["merge", "e1.exr", "e2.exr", "-o", "e.exr"], &dir, expected);

    // Two nodes of one glTF camera, the second 0.3 to the right: `--camera 0` and
    // `--camera 1` give the same camera entry but not the same index or pose.
    let mut nodes = gltf["nodes"].as_array().unwrap().clone();
    let mut moved = nodes.iter().find(|n| n.get("camera").is_some()).unwrap().clone();
    moved["translation"][0] = serde_json::json!(0.3);
    nodes.push(moved);
    let n = nodes.len() - 1;
    gltf["nodes"] = serde_json::Value::Array(nodes);
    gltf["scenes"][0]["nodes"].as_array_mut().unwrap().push(serde_json::json!(n));
    std::fs::write(dir.join("cameras.gltf"), serde_json::to_vec(&gltf).unwrap()).unwrap();
    let cameras = ["render", "cameras.gltf", "--width", "64", "--height", "48", "--spp", "2", "-q"];
    assert_success(&whitted(&[&cameras[..], &["--tile", "1/2", "-o", "c1.exr"]].concat(), &dir));
    assert_success(&whitted(&[&cameras[..], &["--tile", "2/2", "--camera", "1", "-o", "c2.exr"]].concat(), &dir));
    let expected = "c2.exr: not part of the same render as c1.exr: cameraIndex \"1\", not \"0\"";
    assert_clean_failure(&["merge", "c1.exr", "c2.exr", "-o", "c.exr"], &dir, expected);
    // The same as tiles of one frame of `--frames`, where the pose may change from
    // frame to frame: the parts of one frame must still agree.
    let frame = ["--frames", "3-3", "--fps", "24"];
    assert_success(&whitted(&[&cameras[..], &frame, &["--tile", "1/2", "-o", "f1.####.exr"]].concat(), &dir));
    let second = ["--tile", "2/2", "--camera", "1", "-o", "f2.####.exr"];
    assert_success(&whitted(&[&cameras[..], &frame, &second].concat(), &dir));
    let expected = "f2.0003.exr: not part of the same render as f1.0003.exr: cameraIndex \"1\", not \"0\"";
    assert_clean_failure(&["merge", "f1.0003.exr", "f2.0003.exr", "-o", "f.exr"], &dir, expected);
    // Tiles of one frame whose occlusion distances differ (one given, one a tenth of the
    // posed scene's size, which may change from frame to frame): two renders.
    let occlusion = ["--frames", "3-3", "--fps", "24", "--ambient", "occlusion", "--ao-samples", "1"];
    let given = ["--ao-distance", "0.5", "--tile", "1/2", "-o", "a1.####.exr"];
    assert_success(&whitted(&[&cameras[..], &occlusion, &given].concat(), &dir));
    assert_success(&whitted(&[&cameras[..], &occlusion, &["--tile", "2/2", "-o", "a2.####.exr"]].concat(), &dir));
    let expected = "a2.0003.exr: not part of the same render as a1.0003.exr: aoDistanceGiven";
    assert_clean_failure(&["merge", "a1.0003.exr", "a2.0003.exr", "-o", "a.exr"], &dir, expected);
    // Tiles of one frame that agree in every setting but not in the pose they came to (a
    // farm of two kinds of machine rounding apart; here a header edited by hand): merge
    // compares the parts of one frame in the per-frame entries too.
    assert_success(&whitted(&[&cameras[..], &occlusion, &["--tile", "1/2", "-o", "a1.####.exr"]].concat(), &dir));
    assert_success(&whitted(&["merge", "a1.0003.exr", "a2.0003.exr", "-o", "a.exr"], &dir));
    let edited = dir.join("a3.0003.exr");
    with_entry(&dir.join("a2.0003.exr"), "cameraPose", "position 0 1 3.9000001, forward 0 0 -1, up 0 1 0", &edited);
    let expected = "a3.0003.exr: not part of the same frame as a1.0003.exr: cameraPose \"position 0 1 3.9000001";
    assert_clean_failure(&["merge", "a1.0003.exr", "a3.0003.exr", "-o", "b.exr"], &dir, expected);

    let out = whitted(&["merge", "t3.exr", "t1.exr", "t2.exr", "-o", "m.exr"], &dir);
    assert_success(&out);
    assert!(String::from_utf8_lossy(&out.stdout).contains("m.exr: 64x48 merged from 3 parts"));
}

/// `--frames` renders each frame posed at F / fps to numbered files, frame for frame the
/// render at `--time F / fps`; tiles of frames merge frame by frame; `check` and `merge`
/// name a missing tile and a missing frame, and a part of another render.
#[test]
fn frames_render_to_numbered_files_and_check_lists_what_is_missing() {
    let dir = scratch("farm_frames");
    let scene = scene_path("bouncing");
    let s = scene.to_str().unwrap();
    let base = ["render", s, "--width", "48", "--height", "36", "--spp", "2", "--frames", "0-3", "--fps", "4", "-q"];
    std::fs::create_dir_all(dir.join("whole")).unwrap();
    std::fs::create_dir_all(dir.join("parts")).unwrap();
    assert_success(&whitted(&[&base[..], &["-o", "whole/f.####.exr"]].concat(), &dir));
    for i in 1..=2 {
        let t = format!("{i}/2");
        let out = format!("parts/t{i}.##.exr");
        assert_success(&whitted(&[&base[..], &["--tile", &t, "-o", &out]].concat(), &dir));
    }
    let names: Vec<String> = {
        let mut n: Vec<String> = std::fs::read_dir(dir.join("parts"))
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        n.sort();
        n
    };
    assert_eq!(
        names,
        ["t1.00.exr", "t1.01.exr", "t1.02.exr", "t1.03.exr", "t2.00.exr", "t2.01.exr", "t2.02.exr", "t2.03.exr"]
    );
    // Frame 2 is the pose at 0.5 s, and differs from frame 1's.
    let at = ["render", s, "--width", "48", "--height", "36", "--spp", "2", "--time", "0.5", "-q", "-o", "t05.exr"];
    assert_success(&whitted(&at, &dir));
    let frame2 = channels(&dir.join("whole/f.0002.exr"));
    assert!(channels(&dir.join("t05.exr")) == frame2, "frame 2 is not the render at --time 0.5");
    assert!(channels(&dir.join("whole/f.0001.exr"))["R"] != frame2["R"], "the sphere did not move");
    assert_eq!(header(&dir.join("whole/f.0002.exr")).2["frame"], "2");

    let mut parts: Vec<String> = names.iter().map(|n| format!("parts/{n}")).collect();
    let merge = |parts: &[String], out: &str| {
        let mut a = vec!["merge"];
        a.extend(parts.iter().map(String::as_str));
        a.extend(["-o", out]);
        a.into_iter().map(String::from).collect::<Vec<_>>()
    };
    let a = merge(&parts, "full.####.exr");
    assert_success(&whitted(&a.iter().map(String::as_str).collect::<Vec<_>>(), &dir));
    for f in 0..4 {
        let (merged, whole) = (dir.join(format!("full.{f:04}.exr")), dir.join(format!("whole/f.{f:04}.exr")));
        assert!(channels(&merged) == channels(&whole), "frame {f}: merged tiles differ from the whole frame");
    }
    let a = merge(&parts, "full.exr");
    assert_clean_failure(&a.iter().map(String::as_str).collect::<Vec<_>>(), &dir, "name the output with a '#' run");
    // --frames merges the frames asked for, and leaves the other parts out.
    std::fs::create_dir_all(dir.join("some")).unwrap();
    let a = [merge(&parts, "some/m.####.exr"), vec!["--frames".into(), "1-2".into()]].concat();
    assert_success(&whitted(&a.iter().map(String::as_str).collect::<Vec<_>>(), &dir));
    let mut written: Vec<String> =
        std::fs::read_dir(dir.join("some")).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    written.sort();
    assert_eq!(written, ["m.0001.exr", "m.0002.exr"]);
    // An empty folder (every job failed) is not a complete render.
    std::fs::create_dir_all(dir.join("empty")).unwrap();
    let out = whitted(&["check", "empty", "--frames", "0-3"], &dir);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stdout).contains("4 frames of 0-3 missing: 0-3"));
    let out = whitted(&["check", "empty"], &dir);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stdout).contains("no image whitted rendered"));

    let check = |expected: &[&str]| {
        let out = whitted(&["check", "parts"], &dir);
        let text = String::from_utf8_lossy(&out.stdout);
        for e in expected {
            assert!(text.contains(e), "check does not say {e:?}:\n{text}");
        }
        out.status.code()
    };
    assert_eq!(check(&["8 EXR files", "frames 0-3", "frame 3: 2 parts tiling it", "nothing missing"]), Some(0));
    std::fs::remove_file(dir.join("parts/t2.01.exr")).unwrap();
    std::fs::remove_file(dir.join("parts/t1.03.exr")).unwrap();
    std::fs::remove_file(dir.join("parts/t2.03.exr")).unwrap();
    let seed = ["render", s, "--width", "48", "--height", "36", "--spp", "2", "--frames", "2-2", "--seed", "5"];
    assert_success(&whitted(&[&seed[..], &["-q", "--tile", "1/2", "-o", "parts/odd.####.exr"]].concat(), &dir));
    let problems = [
        "frame 1: 1 tile of 2 missing: tile 2/2 (rows 18-35)",
        "1 frame of 0-3 missing: 3",
        "odd.0002.exr of another render",
    ];
    assert_eq!(check(&[&["3 problems:"][..], &problems[..]].concat()), Some(1));
    parts.retain(|p| !["parts/t2.01.exr", "parts/t1.03.exr", "parts/t2.03.exr"].contains(&p.as_str()));
    let a = merge(&parts, "again.####.exr");
    assert_clean_failure(&a.iter().map(String::as_str).collect::<Vec<_>>(), &dir, "no parts for 1 frame of 0-3: 3");
    assert!(!dir.join("again.0000.exr").exists());

    // The scene in viewer units (no whitted_phong, no background of its own), its light
    // the node that moves: whitted's default grey follows the posed light and bounds, so
    // the background differs from frame to frame, and the frames are one render still.
    let mut gltf: serde_json::Value = serde_json::from_slice(&std::fs::read(&scene).unwrap()).unwrap();
    for material in gltf["materials"].as_array_mut().unwrap() {
        material.as_object_mut().unwrap().remove("extras");
    }
    gltf["scenes"][0]["extras"]["whitted"].as_object_mut().unwrap().remove("background");
    let light = gltf["nodes"].as_array().unwrap().iter().position(|n| n["name"] == "ceiling_light").unwrap();
    gltf["animations"][0]["channels"][0]["target"]["node"] = serde_json::json!(light);
    std::fs::create_dir_all(dir.join("pbr")).unwrap();
    std::fs::write(dir.join("pbr.gltf"), serde_json::to_vec(&gltf).unwrap()).unwrap();
    let pbr = ["render", "pbr.gltf", "--width", "32", "--height", "24", "--frames", "0-2", "--fps", "4", "-q"];
    assert_success(&whitted(&[&pbr[..], &["-o", "pbr/f.####.exr"]].concat(), &dir));
    let backgrounds: Vec<String> =
        (0..3).map(|f| header(&dir.join(format!("pbr/f.{f:04}.exr"))).2["background"].clone()).collect();
    assert!(backgrounds[0] != backgrounds[1] && backgrounds[1] != backgrounds[2], "{backgrounds:?}");
    let out = whitted(&["check", "pbr"], &dir);
    assert_success(&out);
    assert!(String::from_utf8_lossy(&out.stdout).contains("nothing missing"));
}
