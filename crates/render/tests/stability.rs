//! Numerical stability on stiff and extreme cases. Each test asserts an
//! invariant that a fixed epsilon, a NaN or a lost light would break; docs/stability.md
//! lists them with the measured figures.

use std::path::Path;

use serde_json::{Value, json};
use whitted::film::{Film, FilmSpec};
use whitted::integrator::{Counters, Settings, render};
use whitted::job::fill_in_defaults;
use whitted::scene::gltf::load_slice;
use whitted_geometry::{Accel, BvhQuality};

fn scene_json(name: &str) -> Value {
    let path = Path::new(env!("WHITTED_ROOT")).join("scenes").join(format!("{name}.gltf"));
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Renders glTF JSON at `w x h`, one sample per pixel.
fn render_json(gltf: &Value, w: u32, h: u32, max_depth: u32) -> (Film, Counters) {
    let bytes = serde_json::to_vec(gltf).unwrap();
    let mut scene = load_slice(&bytes, "variant.gltf", None).unwrap();
    fill_in_defaults(&mut scene, w as f32 / h as f32).unwrap();
    let camera = scene.cameras[0].clone();
    let accel = Accel::build(std::mem::take(&mut scene.meshes), BvhQuality::Medium);
    let out = render(&scene, &accel, &camera, &FilmSpec::new(w, h), &Settings::with_depth(max_depth), &|_, _| {});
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

/// Per-pixel relative error of `other` against `reference`: the largest channel
/// difference over the reference pixel's largest channel, floored at `FLOOR` so that
/// near-black pixels are not judged on rounding alone.
fn relative_errors(reference: &Film, other: &Film) -> Vec<f64> {
    reference
        .pixels
        .iter()
        .zip(&other.pixels)
        .map(|(a, b)| {
            let d = (a.color - b.color).to_array().iter().map(|c| c.abs() as f64).fold(0.0, f64::max);
            d / (a.color.max_component() as f64).max(FLOOR)
        })
        .collect()
}

/// The radiance below which [`relative_errors`] measures absolute error.
const FLOOR: f64 = 1e-2;

/// The Cornell box with the blue sphere's highlight removed (ks = 0): what the
/// comparison of [`scaling_and_moving_the_scene_changes_nothing`] must see.
fn without_blue_highlight(gltf: &Value) -> Value {
    let mut g = gltf.clone();
    for m in g["materials"].as_array_mut().unwrap() {
        if m["name"] == "blue_phong" {
            m["extras"]["whitted_phong"]["ks"] = json!(0.0);
        }
    }
    g
}

/// Scale and position: the Cornell box scaled by 1e-6 .. 1e6 (intensities by
/// s^2) and moved 1e5 away renders the same image: no acne, no leaks, no lost shadows,
/// no lost highlights. Compared per pixel with the unit-scale render: relative error
/// (floored at radiance `FLOOR`) at most `TOLERANCE`, except on the few silhouette
/// pixels whose center falls on the other side of an edge after rounding; those are
/// counted, at most `FLIPPED` per variant. Measured: every other pixel within 1.4e-5,
/// and 7, 14, 18, 12, 0 and 14 flipped pixels for the variants below (each off by more
/// than 0.1). Removing the blue sphere's highlight (ks 0.5 -> 0) puts 58 pixels above
/// the tolerance at unit scale, which the test checks it sees. Before the fixes this
/// test guards, scale 1e-6 lost every shadow (a t-error bound that assumed unit
/// directions) and the 1e5 offset changed 2.6% of pixels (f32 vertices snap to 8 mm
/// there; render space is now centered on the scene).
#[test]
fn scaling_and_moving_the_scene_changes_nothing() {
    const TOLERANCE: f64 = 1e-4;
    const FLIPPED: usize = 24;
    let (w, h) = (160, 120);
    let cornell = scene_json("cornell");
    let (reference, _) = render_json(&cornell, w, h, 5);
    // Returns the flipped count and the largest error among the other pixels.
    let judge = |film: &Film| {
        let errors = relative_errors(&reference, film);
        let flipped = errors.iter().filter(|&&e| e > TOLERANCE).count();
        let worst = errors.iter().copied().filter(|&e| e <= TOLERANCE).fold(0.0, f64::max);
        (flipped, worst)
    };
    let (lost, _) = render_json(&without_blue_highlight(&cornell), w, h, 5);
    let (lost_flipped, _) = judge(&lost);
    eprintln!("without the blue highlight: {lost_flipped} pixels above {TOLERANCE:e}");
    assert!(lost_flipped > 2 * FLIPPED, "the comparison misses a lost highlight: {lost_flipped} pixels");
    for (s, offset) in [
        (1e-6, [0.0; 3]),
        (1e-3, [0.0; 3]),
        (1e3, [0.0; 3]),
        (1e6, [0.0; 3]),
        (1.0, [1e5, -1e5, 1e5]),
        (1e-3, [10.0, 0.0, 0.0]),
    ] {
        let (film, counters) = render_json(&transformed(&cornell, s, offset), w, h, 5);
        let (flipped, worst) = judge(&film);
        eprintln!("scale {s:e}, offset {offset:?}: {flipped} pixels flipped, the others within {worst:.1e}");
        assert_eq!(counters.non_finite_samples, 0);
        assert!(flipped <= FLIPPED, "scale {s}, offset {offset:?}: {flipped} pixels differ by more than {TOLERANCE}");
    }
}

// --- Scenes built in code -------------------------------------------------------------

use glam::{Mat4, Vec3};
use whitted::camera::{Camera, Projection};
use whitted::scene::{Scene, SceneMaterial};
use whitted_geometry::{Mesh, shapes};
use whitted_shading::{Light, Material, Model, Reflectance, Rgb, Units};

fn material(kd: f32, ks: f32, shininess: f32, kr: f32) -> SceneMaterial {
    let reflectance = Reflectance {
        ka: Rgb::grey(kd),
        kd: Rgb::grey(kd),
        ks: Rgb::grey(ks),
        shininess,
        model: Model::Phong,
        units: Units::Classic,
    };
    SceneMaterial::plain(Material { name: "m".into(), reflectance, kr: Rgb::grey(kr), transmission: None })
}

fn cuboid(lo: Vec3, hi: Vec3, inward: bool, material: u32) -> Mesh {
    shapes::cuboid(lo, hi, inward).with_ids(material, 0)
}

fn sphere(center: Vec3, radius: f32, segments: u32, rings: u32, material: u32) -> Mesh {
    shapes::uv_sphere(center, radius, segments, rings, false).with_ids(material, 0)
}

fn quad(corner: Vec3, u: Vec3, v: Vec3, material: u32) -> Mesh {
    shapes::quad(corner, u, v).with_ids(material, 0)
}

fn code_scene(
    meshes: Vec<Mesh>,
    materials: Vec<SceneMaterial>,
    lights: Vec<Light>,
    camera: Camera,
    ambient: f32,
) -> Scene {
    Scene {
        name: "stability case".into(),
        light_names: lights.iter().enumerate().map(|(i, _)| format!("light {i}")).collect(),
        meshes,
        materials,
        lights,
        cameras: vec![camera],
        ambient: Rgb::grey(ambient),
        ..Scene::default()
    }
}

fn render_scene(mut scene: Scene, (w, h): (u32, u32), settings: Settings) -> (Film, Counters) {
    let accel = Accel::build(std::mem::take(&mut scene.meshes), BvhQuality::Medium);
    let out = render(&scene, &accel, &scene.cameras[0], &FilmSpec::new(w, h), &settings, &|_, _| {});
    (out.film, out.counters)
}

fn assert_finite(film: &Film, what: &str) {
    for p in &film.pixels {
        assert!(p.color.is_finite() && p.depth.is_finite() && p.normal.is_finite(), "{what}: non-finite pixel {p:?}");
    }
}

fn looking(eye: Vec3, target: Vec3) -> Camera {
    Camera::look_at("c".into(), eye, target, Vec3::Y, Projection::Perspective { yfov: 1.0 }).unwrap()
}

/// Recursion: a closed box of mirrors at depth 1000 terminates; with kr = 0.5
/// the throughput cutoff (1e-3) stops every path after 9 bounces (the 10th would carry
/// 0.5^10 < 1e-3), so depth 1000 costs what depth 9 costs; with kr = 1 (nothing
/// absorbs) the depth limit stops it. The bounces not followed are counted with their
/// throughput.
#[test]
fn mirror_box_at_depth_1000_terminates() {
    for (kr, max_bounces_per_path) in [(0.5f32, 9u64), (1.0, 1000)] {
        let scene = code_scene(
            vec![cuboid(Vec3::splat(-1.0), Vec3::splat(1.0), true, 0)],
            vec![material(0.05, 0.2, 50.0, kr)],
            vec![Light::point(Vec3::new(0.3, 0.5, 0.2), Rgb::grey(1.0))],
            looking(Vec3::new(0.0, 0.0, 0.8), Vec3::new(0.2, -0.1, -1.0)),
            0.0,
        );
        let (w, h) = (32, 24);
        let (film, c) = render_scene(scene, (w, h), Settings::with_depth(1000));
        assert_finite(&film, "mirror box");
        let primary = (w * h) as u64;
        // A path that bounces into a corner meets the next wall within the error bound
        // of its origin; that hit must count (the wall is across the surface the ray
        // leaves), or the path escapes through the corner. Before that rule 5 of these
        // 768 paths escaped at kr = 1 (and 320x240 paths made only 763 of 1000 bounces);
        // measured with it: none here; 320x240 paths made 992.5 of 1000 bounces.
        let stopped = c.throughput_cut + c.depth_limited;
        assert_eq!(stopped, primary, "kr {kr}: {} of {primary} paths escaped: {c:?}", primary - stopped);
        assert_eq!(c.reflection_rays, primary * max_bounces_per_path, "kr {kr}: {c:?}");
        if kr < 1.0 {
            assert_eq!(c.depth_limited, 0);
            // Each cut path had throughput 0.5^10 left (below 1e-3) when it stopped.
            assert!((c.dropped_throughput - c.throughput_cut as f64 * 0.5f64.powi(10)).abs() < 1e-9);
        } else {
            assert_eq!(c.throughput_cut, 0);
            assert!((c.dropped_throughput - c.depth_limited as f64).abs() < 1e-9);
        }
        assert_eq!(c.non_finite_samples, 0);
    }
}

/// Mirror paths run in constant stack at any depth: a closed box of perfect mirrors
/// (kr = 1, no cutoff) at depth 100000 follows every path to the depth limit, where a
/// recursive integrator overflows the stack (it did at depth 3000). 16 paths of 100000
/// bounces: 1.6 million reflection rays, and as many shadow rays toward the light inside.
#[test]
fn perfect_mirror_box_at_depth_100000_does_not_overflow_the_stack() {
    let scene = code_scene(
        vec![cuboid(Vec3::splat(-1.0), Vec3::splat(1.0), true, 0)],
        vec![material(0.05, 0.2, 50.0, 1.0)],
        vec![Light::point(Vec3::new(0.3, 0.5, 0.2), Rgb::grey(1.0))],
        looking(Vec3::new(0.0, 0.0, 0.8), Vec3::new(0.2, -0.1, -1.0)),
        0.0,
    );
    let (w, h, depth) = (4, 4, 100_000u32);
    let mut settings = Settings::with_depth(depth);
    settings.min_throughput = 0.0;
    let (film, c) = render_scene(scene, (w, h), settings);
    assert_finite(&film, "perfect mirror box");
    let paths = (w * h) as u64;
    assert_eq!((c.depth_limited, c.throughput_cut, c.non_finite_samples), (paths, 0, 0), "{c:?}");
    assert_eq!(c.reflection_rays, paths * depth as u64, "{c:?}");
    // Nothing absorbs, so each path drops its whole throughput of 1 at the limit.
    assert_eq!(c.dropped_throughput, paths as f64);
    // Every bounce adds light and kr = 1 loses none: the pixels are bright.
    assert!(film.pixels.iter().all(|p| p.color.r > 1.0), "{:?}", film.pixels[0].color);
}

/// Recursion: two facing mirrors (scenes/mirrors.gltf) at depth 1000.
#[test]
fn facing_mirrors_at_depth_1000_stay_finite() {
    let (film, c) = render_json(&scene_json("mirrors"), 64, 48, 1000);
    assert_finite(&film, "mirrors.gltf");
    assert!(c.throughput_cut > 0 && c.non_finite_samples == 0, "{c:?}");
}

/// Grazing: a directional light 1e-4 rad above a large plane lights it evenly,
/// at exactly E kd sin(1e-4): no acne where shadow rays skim the plane's own triangles.
#[test]
fn grazing_light_lights_a_plane_evenly() {
    let elevation = 1e-4f32;
    let travel = Vec3::new(-elevation.cos(), -elevation.sin(), 0.0);
    let scene = code_scene(
        vec![quad(Vec3::new(-50.0, 0.0, -50.0), Vec3::new(0.0, 0.0, 100.0), Vec3::new(100.0, 0.0, 0.0), 0)],
        vec![material(0.5, 0.0, 1.0, 0.0)],
        vec![Light::directional(travel, Rgb::grey(1000.0))],
        Camera::look_at(
            "top".into(),
            Vec3::new(0.0, 10.0, 0.0),
            Vec3::ZERO,
            Vec3::Z,
            Projection::Orthographic { ymag: 20.0 },
        )
        .unwrap(),
        0.0,
    );
    let (film, c) = render_scene(scene, (64, 64), Settings::with_depth(0));
    let expected = 1000.0 * 0.5 * elevation.sin();
    let worst = film.pixels.iter().map(|p| (p.color.r - expected).abs() / expected).fold(0.0f32, f32::max);
    eprintln!("grazing light: max relative deviation {worst:.2e} over {} pixels", film.pixels.len());
    for p in &film.pixels {
        assert_eq!(p.color.r, expected, "a pixel of the plane is off");
    }
    assert_eq!(c.own_surface_shadows, 0);
}

/// Grazing: light never leaks through a surface to the viewer's side. A thin
/// wall whose smooth normals lean toward a light behind it stays dark in front; on a
/// coarse sphere, points whose shading normal faces away get no light.
#[test]
fn smooth_normals_do_not_leak_light_through_surfaces() {
    // The wall z = 0 faces the camera (+z); the light is behind it, 30 degrees below the
    // wall's plane as seen from its center; the vertex normals lean 70 degrees up, still
    // facing the camera, so N_s.L > 0 in front. (Within a band along the top edge the
    // smooth surface these normals describe does see over the wall: the line from the
    // lifted shadow point passes above it. That band is not asserted.)
    let leaning = Vec3::new(0.0, 70f32.to_radians().sin(), 70f32.to_radians().cos());
    let wall = quad(Vec3::new(-1.0, -1.0, 0.0), Vec3::new(2.0, 0.0, 0.0), Vec3::new(0.0, 2.0, 0.0), 0)
        .with_normals(vec![leaning; 4])
        .unwrap();
    let scene = code_scene(
        vec![wall],
        vec![material(0.8, 0.5, 10.0, 0.0)],
        vec![Light::point(
            Vec3::new(0.0, 30f32.to_radians().sin() * 3.0, -30f32.to_radians().cos() * 3.0),
            Rgb::grey(2.0),
        )],
        Camera::look_at(
            "front".into(),
            Vec3::new(0.0, 0.0, 3.0),
            Vec3::ZERO,
            Vec3::Y,
            Projection::Orthographic { ymag: 1.0 },
        )
        .unwrap(),
        0.1,
    );
    let (film, c) = render_scene(scene, (48, 48), Settings::with_depth(0));
    let ambient = 0.1 * 0.8;
    // Rows 8.. are y < 0.67: the line from there to the light passes through the wall.
    for y in 8..48 {
        for x in 0..48 {
            let got = film.get(x, y).color.r;
            assert!((got - ambient).abs() < 1e-6, "light leaked through the wall at ({x}, {y}): {got}");
        }
    }
    assert!(c.below_surface > 0, "the case must exercise the rule: {c:?}");

    let to_light = Vec3::new(1.0, 0.2, 0.35).normalize();
    let scene = code_scene(
        vec![sphere(Vec3::ZERO, 1.0, 8, 4, 0)],
        vec![material(0.8, 0.5, 10.0, 0.0)],
        vec![Light::directional(-to_light, Rgb::grey(1.0))],
        looking(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO),
        0.1,
    );
    let (w, h) = (96, 96);
    let camera = scene.cameras[0].clone();
    let accel = Accel::build(scene.meshes.clone(), BvhQuality::Medium);
    let (film, _) = render_scene(scene, (w, h), Settings::with_depth(0));
    let mut away = 0;
    for y in 0..h {
        for x in 0..w {
            let ray = camera.ray((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32, 1.0);
            let Some(hit) = accel.closest_hit(&ray) else { continue };
            // The normal the integrator shades with: the shading normal, or the facet's
            // where the shading normal faces away from the viewer (the sphere is convex
            // and seen from outside, so no flips are needed).
            let v = -ray.direction;
            let n = if hit.shading_normal.dot(v) > 0.0 { hit.shading_normal } else { hit.geometric_normal };
            if n.dot(to_light) <= 0.0 {
                away += 1;
                let got = film.get(x, y).color.r;
                assert!((got - ambient).abs() < 1e-6, "pixel ({x}, {y}) faces away from the light but got {got}");
            }
        }
    }
    eprintln!(
        "no leak: thin wall dark in front ({} rule uses); {away} sphere pixels facing away, all ambient",
        c.below_surface
    );
    assert!(away > 300, "only {away} pixels face away from the light");
}

/// Grazing: coarse spheres with smooth normals show no black terminator bands
/// beyond what the smooth model predicts: every pixel whose shading normal sees the
/// light (N_s.L > 0.02) gets light, also on facets that themselves face away from it.
#[test]
fn coarse_smooth_sphere_has_no_terminator_bands() {
    let to_light = Vec3::new(1.0, 0.3, 0.4).normalize();
    for (segments, rings) in [(8, 4), (16, 8), (48, 24)] {
        let scene = code_scene(
            vec![sphere(Vec3::ZERO, 1.0, segments, rings, 0)],
            vec![material(0.8, 0.0, 1.0, 0.0)],
            vec![Light::directional(-to_light, Rgb::grey(1.0))],
            looking(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO),
            0.0,
        );
        let (w, h) = (128, 128);
        let camera = scene.cameras[0].clone();
        let accel = Accel::build(scene.meshes.clone(), BvhQuality::Medium);
        let (film, _) = render_scene(scene, (w, h), Settings::with_depth(0));
        let (mut dark, mut lit, mut facet_away) = (0, 0, 0);
        for y in 0..h {
            for x in 0..w {
                let ray = camera.ray((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32, 1.0);
                let Some(hit) = accel.closest_hit(&ray) else { continue };
                if hit.shading_normal.dot(to_light) > 0.02 && hit.shading_normal.dot(-ray.direction) > 0.0 {
                    lit += 1;
                    facet_away += usize::from(hit.geometric_normal.dot(to_light) <= 0.0);
                    dark += usize::from(film.get(x, y).color.r == 0.0);
                }
            }
        }
        eprintln!(
            "terminator, {segments}x{rings} sphere: {dark} of {lit} lit pixels dark ({facet_away} on facets facing away)"
        );
        assert!(facet_away > 0 || segments > 16, "{segments}x{rings}: the case must reach facets facing away");
        assert_eq!(dark, 0, "{segments}x{rings}: {dark} of {lit} lit pixels are dark");
    }
}

/// Distance: a light inside a closed box lights nothing outside it; a light
/// exactly on a plane, and 1e-6 above it, give finite images.
#[test]
fn lights_inside_meshes_and_on_surfaces() {
    let floor = quad(Vec3::new(-5.0, 0.0, -5.0), Vec3::new(0.0, 0.0, 10.0), Vec3::new(10.0, 0.0, 0.0), 0);
    let closed = cuboid(Vec3::new(-0.5, 0.0, -0.5), Vec3::new(0.5, 1.0, 0.5), false, 0);
    let camera = looking(Vec3::new(2.0, 3.0, 4.0), Vec3::ZERO);
    let inside = code_scene(
        vec![floor.clone(), closed],
        vec![material(0.7, 0.3, 20.0, 0.0)],
        vec![Light::point(Vec3::new(0.0, 0.5, 0.0), Rgb::grey(10.0))],
        camera.clone(),
        0.0,
    );
    let (film, _) = render_scene(inside, (48, 32), Settings::with_depth(0));
    assert!(film.pixels.iter().all(|p| p.color == Rgb::BLACK), "light escaped the closed box");

    for height in [0.0f32, 1e-6] {
        let on_surface = code_scene(
            vec![floor.clone()],
            vec![material(0.7, 0.3, 20.0, 0.0)],
            vec![Light::point(Vec3::new(0.0, height, 0.0), Rgb::grey(1e30))],
            camera.clone(),
            0.0,
        );
        let (film, c) = render_scene(on_surface, (48, 32), Settings::with_depth(0));
        assert_finite(&film, "light on a surface");
        assert_eq!(c.non_finite_samples, 0);
    }
}

/// Geometry: zero-area, collinear, repeated-index and sliver (1e-7 wide)
/// triangles, with zero, non-unit and NaN normals, render finite; the degenerate ones
/// are counted and left out.
#[test]
fn degenerate_triangles_and_bad_normals_render_finite() {
    let positions = vec![
        Vec3::new(-1.0, 0.0, 0.0),
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(0.5, 0.0, 0.0),
        Vec3::new(0.0, 1e-7, 0.0),
        Vec3::new(0.0, -1.0, 0.0),
    ];
    let normals = vec![
        Vec3::ZERO,
        Vec3::new(0.0, 0.0, 7.0),
        Vec3::NAN,
        Vec3::Z,
        Vec3::new(0.0, 0.0, -1e-30),
        Vec3::new(1e30, 0.0, 1e30),
    ];
    let tris = vec![[0, 1, 2], [0, 0, 0], [0, 3, 1], [0, 1, 4], [2, 2, 5], [0, 5, 1]];
    let mesh = Mesh::new(positions, tris).unwrap().with_normals(normals).unwrap().transformed(&Mat4::IDENTITY);
    let scene = code_scene(
        vec![mesh],
        vec![material(0.7, 0.3, 20.0, 0.0)],
        vec![Light::point(Vec3::new(0.0, 0.0, 2.0), Rgb::grey(4.0))],
        looking(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO),
        0.05,
    );
    let accel = Accel::build(scene.meshes.clone(), BvhQuality::Medium);
    // [0,0,0], the collinear [0,3,1] and [2,2,5] have no area.
    assert_eq!(accel.stats().n_degenerate, 3);
    let (film, c) = render_scene(scene, (64, 64), Settings::with_depth(0));
    assert_finite(&film, "degenerate triangles");
    assert_eq!(c.non_finite_samples, 0);
    assert!(film.pixels.iter().any(|p| p.alpha > 0.0));
}

/// Precision: the f32 shading against the same formula evaluated in f64 at the
/// same points, per case; the maximum relative error is the figure in
/// docs/stability.md. Both evaluations start from the same f32 inputs. Bound asserted:
/// 5e-6 relative (f32 has 6e-8 unit roundoff; measured 1.4e-6 to 2.3e-6), except for
/// n = 1e6, where pow amplifies the cosine's rounding a million-fold (6e-8 x 1e6 = 6%;
/// measured 6.06e-2), hence 0.1 there.
#[test]
fn f32_shading_matches_an_f64_reference() {
    use whitted_shading::{SurfacePoint, Unoccluded, local_illumination};
    type D3 = glam::DVec3;
    let f64_reference = |p: D3, n: D3, v: D3, light: D3, intensity: f64, kd: f64, ks: f64, shininess: f64| {
        let d = light - p;
        let l = d.normalize();
        let att = 1.0 / d.length_squared();
        let cos = n.dot(l);
        if cos <= 0.0 {
            return 0.0;
        }
        let r = 2.0 * cos * n - l;
        let spec = r.dot(v).clamp(0.0, 1.0).powf(shininess);
        intensity * att * (kd * cos + ks * spec)
    };
    let cases: [(&str, f64, f64, f64, f64); 5] = [
        // name, light elevation above the plane (rad), distance, intensity, shininess
        ("typical", 0.8, 2.0, 4.0, 20.0),
        ("grazing light 1e-4 rad", 1e-4, 2.0, 4.0, 20.0),
        ("shininess 1e6", 0.8, 2.0, 4.0, 1e6),
        ("light 1e-6 from the surface", 0.8, 1e-6, 1.0, 20.0),
        ("intensity 1e30, distance 1e3", 0.8, 1e3, 1e30, 20.0),
    ];
    for (name, elevation, distance, intensity, shininess) in cases {
        let mut worst = 0.0f64;
        for i in 0..200 {
            let f = i as f64 / 200.0;
            let p = D3::new(f - 0.5, 0.0, 0.3 * f);
            let n = D3::Y;
            let light =
                p + distance * D3::new(elevation.cos() * (1.0 - f), elevation.sin(), elevation.cos() * f).normalize();
            // The viewer sits near the mirror direction so that the highlight matters.
            let mirror = 2.0 * n.dot((light - p).normalize()) * n - (light - p).normalize();
            let v = (mirror + D3::new(1e-3 * f, 0.0, -1e-3 * f)).normalize();
            // Both sides start from the same f32 inputs: the figure is the shading's own
            // error, not the rounding of the scene to f32.
            let (p, v, light) = (p.as_vec3().as_dvec3(), v.as_vec3().as_dvec3(), light.as_vec3().as_dvec3());
            let reference = f64_reference(p, n, v, light, intensity, 0.5, 0.5, shininess);
            let surface = SurfacePoint { position: p.as_vec3(), normal: n.as_vec3(), to_viewer: v.as_vec3() };
            let refl = Reflectance {
                ka: Rgb::BLACK,
                kd: Rgb::grey(0.5),
                ks: Rgb::grey(0.5),
                shininess: shininess as f32,
                model: Model::Phong,
                units: Units::Classic,
            };
            let lights = [Light::point(light.as_vec3(), Rgb::grey(intensity as f32))];
            let got = local_illumination(&surface, &refl, &lights, Rgb::BLACK, &mut Unoccluded).total().r as f64;
            if reference > 0.0 {
                worst = worst.max((got - reference).abs() / reference);
            }
        }
        eprintln!("precision, {name}: max relative error of f32 against f64 {worst:.2e}");
        let bound = if shininess > 1e5 { 0.1 } else { 5e-6 };
        assert!(worst <= bound, "{name}: {worst}");
    }
}

/// Recursion: between mirrors that absorb nothing (kr = 1) only the depth limit
/// ends a path, unless Russian roulette is asked for (`--roulette D`). Roulette keeps the
/// expected image: at depth 12, where every bounce is still well sampled, its image mean
/// matches the exact render within 0.5% (measured: 0.29%); at depth 1000 a path makes
/// about 9 bounces instead of 1000. (At depth 40 the same 64 samples per pixel came out
/// 5% low: the last bounces are carried by the few paths that survive 35 roulette
/// steps, a heavy tail that so few samples miss.)
#[test]
fn roulette_keeps_the_mean_and_ends_perfect_mirror_paths() {
    let scene = || {
        code_scene(
            vec![cuboid(Vec3::splat(-1.0), Vec3::splat(1.0), true, 0)],
            vec![material(0.05, 0.2, 50.0, 1.0)],
            vec![Light::point(Vec3::new(0.3, 0.5, 0.2), Rgb::grey(1.0))],
            looking(Vec3::new(0.0, 0.0, 0.8), Vec3::new(0.2, -0.1, -1.0)),
            0.0,
        )
    };
    let (w, h) = (24, 18);
    let mean = |film: &Film| film.pixels.iter().map(|p| p.color.r as f64).sum::<f64>() / film.pixels.len() as f64;
    // Both at the same 64 sample positions per pixel: only the roulette differs.
    let mut settings = Settings::with_depth(12);
    settings.spp = 64;
    let (exact, exact_c) = render_scene(scene(), (w, h), settings.clone());
    settings.roulette_from = Some(5);
    let (rr, rr_c) = render_scene(scene(), (w, h), settings.clone());
    let (m_exact, m_rr) = (mean(&exact), mean(&rr));
    eprintln!(
        "roulette: mean {m_rr:.5} against exact {m_exact:.5} (depth 12); rays per sample {:.1} against {:.1}",
        rr_c.reflection_rays as f64 / rr_c.primary_rays as f64,
        exact_c.reflection_rays as f64 / exact_c.primary_rays as f64
    );
    assert!((m_rr - m_exact).abs() <= 0.005 * m_exact, "roulette mean {m_rr} against exact {m_exact}");
    assert_finite(&rr, "roulette");
    // The same seed gives the same image.
    assert_eq!(render_scene(scene(), (w, h), settings.clone()).0, rr);

    // At depth 1000: exact paths make 1000 bounces, roulette paths about 5 + 1/(1 - 0.8).
    let mut deep = Settings::with_depth(1000);
    deep.roulette_from = Some(5);
    let (_, c) = render_scene(scene(), (w, h), deep);
    let per_path = c.reflection_rays as f64 / c.primary_rays as f64;
    eprintln!("roulette at depth 1000: {per_path:.1} reflection rays per path");
    assert!(per_path < 12.0 && c.roulette_stopped > 0, "{c:?}");
}

/// Grazing: a camera 1e-4 rad above a large lit plane, looking along it. The
/// plane's pixels all shade to the same diffuse value (the light is straight above, so
/// N.L = 1 everywhere), with no acne and no non-finite value, out to the horizon.
#[test]
fn camera_at_grazing_angle_sees_an_even_plane() {
    let scene = code_scene(
        vec![quad(Vec3::new(-1e4, 0.0, -1e4), Vec3::new(0.0, 0.0, 2e4), Vec3::new(2e4, 0.0, 0.0), 0)],
        vec![material(0.5, 0.0, 1.0, 0.0)],
        vec![Light::directional(Vec3::NEG_Y, Rgb::grey(1.0))],
        Camera::look_at(
            "grazing".into(),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0 - 1e4 * 1e-4f32.tan(), -1e4),
            Vec3::Y,
            Projection::Perspective { yfov: 0.01 },
        )
        .unwrap(),
        0.0,
    );
    let (film, c) = render_scene(scene, (64, 64), Settings::with_depth(0));
    assert_finite(&film, "grazing camera");
    let plane: Vec<f32> = film.pixels.iter().filter(|p| p.alpha > 0.0).map(|p| p.color.r).collect();
    eprintln!(
        "grazing camera: {} plane pixels, values {:?}..{:?}",
        plane.len(),
        plane.iter().copied().fold(f32::INFINITY, f32::min),
        plane.iter().copied().fold(0.0f32, f32::max)
    );
    assert!(plane.len() > 500, "the camera must see the plane");
    assert!(plane.iter().all(|&v| v == 0.5), "uneven plane under a grazing camera");
    assert_eq!(c.own_surface_shadows, 0);
}

/// A point light exactly on a wall lights the floor in front of it everywhere: shadow
/// rays end `SHADOW_EPSILON` short of the light, so the wall it sits on, met at `t`
/// within rounding of 1, does not block them. Without that margin 2110 pixels of the
/// floor here (about one in five) came out black.
#[test]
fn light_on_a_wall_lights_the_floor_in_front_of_it() {
    let floor = quad(Vec3::new(-5.0, 0.0, -5.0), Vec3::new(0.0, 0.0, 10.0), Vec3::new(10.0, 0.0, 0.0), 0);
    let wall = quad(Vec3::new(0.0, 0.0, -5.0), Vec3::new(0.0, 5.0, 0.0), Vec3::new(0.0, 0.0, 10.0), 0);
    let scene = code_scene(
        vec![floor, wall],
        vec![material(0.7, 0.3, 20.0, 0.0)],
        vec![Light::point(Vec3::new(0.0, 0.5, 0.0), Rgb::grey(10.0))],
        looking(Vec3::new(3.0, 2.0, 0.5), Vec3::new(1.0, 0.0, 0.0)),
        0.0,
    );
    let (film, _) = render_scene(scene, (128, 128), Settings::with_depth(0));
    let floor_pixels: Vec<_> = film.pixels.iter().filter(|p| p.alpha > 0.0 && p.normal.y > 0.9).collect();
    let dark = floor_pixels.iter().filter(|p| p.color == Rgb::BLACK).count();
    assert!(floor_pixels.len() > 10_000, "{} floor pixels", floor_pixels.len());
    assert_eq!(dark, 0, "{dark} of {} floor pixels unlit", floor_pixels.len());
}
