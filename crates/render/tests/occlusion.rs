//! Ambient occlusion against its closed form and its wiring: the open share of a floor
//! beside a wall, the occluded ambient term as the constant one times the layer, and
//! determinism.
//!
//! Beside an infinite wall at distance x, a cosine-weighted direction from the floor
//! projects uniformly onto the unit disk, and it meets the wall within the occlusion
//! distance D when its component toward the wall exceeds a = x / D: the disk's
//! segment beyond a, so the open share is `1 - (acos a - a sqrt(1 - a²)) / π` (1 past
//! a = 1).

use glam::Vec3;
use whitted::camera::{Camera, Projection};
use whitted::film::FilmSpec;
use whitted::integrator::{Ambient, Rendered, Settings, render};
use whitted::scene::{Scene, SceneMaterial};
use whitted_geometry::{Accel, BvhQuality, shapes};
use whitted_shading::{Light, Material, Reflectance, Rgb};

fn rendered(scene: &Scene, spec: FilmSpec, settings: &Settings) -> Rendered {
    let accel = Accel::build(scene.meshes.clone(), BvhQuality::Medium);
    render(scene, &accel, &scene.cameras[0], &spec, settings, &|_, _| {})
}

/// A floor (z = 0, x in [-50, 50]) and a wall (the plane x = 1, from the floor up to
/// z = 100) seen from above by an orthographic camera over x in [-1, 1], under an
/// ambient light of 1 on kd = ka = 0.5.
fn floor_and_wall() -> Scene {
    let camera = Camera::look_at(
        "top".into(),
        Vec3::new(0.0, 0.0, 5.0),
        Vec3::ZERO,
        Vec3::Y,
        Projection::Orthographic { ymag: 1.0 },
    )
    .unwrap();
    let floor = shapes::quad(Vec3::new(-50.0, -50.0, 0.0), Vec3::new(100.0, 0.0, 0.0), Vec3::new(0.0, 100.0, 0.0));
    let wall = shapes::quad(Vec3::new(1.0, -50.0, 0.0), Vec3::new(0.0, 100.0, 0.0), Vec3::new(0.0, 0.0, 100.0));
    let grey =
        SceneMaterial::plain(Material { reflectance: Reflectance::diffuse(Rgb::grey(0.5)), ..Material::default() });
    Scene {
        name: "floor and wall".into(),
        meshes: vec![floor, wall],
        materials: vec![grey],
        cameras: vec![camera],
        ambient: Rgb::WHITE,
        ..Scene::default()
    }
}

/// The open share of the floor at distance `x` from the wall, occlusion distance `d`.
fn open_share(x: f64, d: f64) -> f64 {
    let a = x / d;
    if a >= 1.0 { 1.0 } else { 1.0 - (a.acos() - a * (1.0 - a * a).sqrt()) / std::f64::consts::PI }
}

/// The occlusion layer, column by column (x from -1 to the wall at 1), averaged over
/// the column's 64 pixels of 64 rays each, against the closed form with D = 1.
#[test]
fn occlusion_beside_a_wall_matches_the_segment_of_the_disk() {
    let scene = floor_and_wall();
    let (w, h) = (64, 64);
    let settings = Settings { ao_samples: 64, ao_distance: Some(1.0), ..Settings::default() };
    let out = rendered(&scene, FilmSpec { occlusion: true, ..FilmSpec::new(w, h) }, &settings);
    let mut worst = 0.0f64;
    for px in 0..w {
        let x = -1.0 + (px as f64 + 0.5) * 2.0 / w as f64;
        let mean = (0..h).map(|py| out.film.get(px, py).occlusion as f64).sum::<f64>() / h as f64;
        let want = open_share(1.0 - x, 1.0);
        worst = worst.max((mean - want).abs());
    }
    // Measured: 0.0038 at worst over the 64 columns.
    assert!(worst < 0.02, "largest column error {worst}");
    // Far from the wall nothing is in reach: exactly 1.
    assert_eq!(out.film.get(0, 0).occlusion, 1.0);
    // Each point's lattice is rotated by its own hash: along a column beside the wall
    // (where the geometry is the same from pixel to pixel) the estimates differ.
    let column: Vec<f32> = (0..h).map(|py| out.film.get(w - 8, py).occlusion).collect();
    assert!(column.iter().any(|&v| v != column[0]), "every pixel of the column has the same lattice");
    assert!(out.counters.occlusion_rays > 0);
}

/// `--ambient occlusion` multiplies the ambient term, and only it, by the occlusion the
/// layer records; the renders are the same on 1 and 2 threads, and again.
#[test]
fn occluded_ambient_is_the_constant_one_times_the_layer() {
    let mut scene = floor_and_wall();
    scene.lights.push(Light::point(Vec3::new(-0.5, 0.3, 2.0), Rgb::grey(3.0)));
    let spec = FilmSpec { occlusion: true, ..FilmSpec::new(32, 32) };
    let constant = rendered(&scene, spec, &Settings { ao_distance: Some(1.0), ..Settings::default() });
    let occluded = Settings { ambient: Ambient::Occlusion, ao_distance: Some(1.0), ..Settings::default() };
    let out = rendered(&scene, spec, &occluded);
    let mut darkened = 0;
    for y in 0..32 {
        for x in 0..32 {
            let (c, o) = (constant.film.get(x, y), out.film.get(x, y));
            assert_eq!(c.occlusion, o.occlusion, "({x}, {y}): the same occlusion either way");
            assert_eq!(o.ambient, c.ambient * o.occlusion, "({x}, {y})");
            assert_eq!((o.diffuse, o.specular), (c.diffuse, c.specular), "({x}, {y})");
            darkened += usize::from(o.occlusion < 0.9);
        }
    }
    assert!(darkened > 100, "only {darkened} pixels near the wall are occluded");
    let pool = |n| rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap();
    let one = pool(1).install(|| rendered(&scene, spec, &occluded));
    let two = pool(2).install(|| rendered(&scene, spec, &occluded));
    assert!(one.film == two.film && one.film == out.film, "occlusion depends on the threads or the run");
}

/// A coarse smooth sphere alone in the open is open everywhere: the directions that the
/// smooth normal finds but that go below a facet are left out, not counted as blocked.
#[test]
fn a_smooth_coarse_sphere_in_the_open_is_unoccluded() {
    let camera = Camera::look_at(
        "c".into(),
        Vec3::new(0.0, 0.0, 4.0),
        Vec3::ZERO,
        Vec3::Y,
        Projection::Perspective { yfov: 0.7 },
    )
    .unwrap();
    let sphere = shapes::uv_sphere(Vec3::ZERO, 1.0, 8, 4, false);
    let grey =
        SceneMaterial::plain(Material { reflectance: Reflectance::diffuse(Rgb::grey(0.5)), ..Material::default() });
    let scene = Scene {
        name: "coarse sphere".into(),
        meshes: vec![sphere],
        materials: vec![grey],
        cameras: vec![camera],
        ambient: Rgb::WHITE,
        ..Scene::default()
    };
    let settings = Settings { ao_distance: Some(10.0), ..Settings::default() };
    let out = rendered(&scene, FilmSpec { occlusion: true, ..FilmSpec::new(32, 32) }, &settings);
    let hits: Vec<f32> = out.film.pixels.iter().filter(|p| p.material_id == 0.0).map(|p| p.occlusion).collect();
    assert!(hits.len() > 200, "{}", hits.len());
    assert!(hits.iter().all(|&v| v == 1.0), "occluded: {:?}", hits.iter().filter(|&&v| v < 1.0).count());
}
