//! The analysis layers against values known without the renderer: depth, position,
//! albedo, ids and the share of lights, the bounce and reflection layers from the
//! closed form of a half mirror, the shadow-ray count, and the per-light layers summing
//! to the diffuse and specular layers at several samples per pixel.
//!
//! The scene: an orthographic camera at z = 3 looking down -z at a kr = 0.5 mirror
//! square in the plane z = 0 (material 1, instance 7), a diffuse wall at z = 6 behind
//! the camera covering x < 0 only (so reflection rays at x > 0 see the background), a
//! point light at the camera's position and a directional light shining from behind
//! the mirror (+z), which the mirror's front never sees and which the mirror shadows
//! on the wall. The scene sits at `render_origin` (100, -50, 25) of world space.

use glam::{DVec3, Vec3};
use whitted::camera::{Camera, Projection};
use whitted::film::FilmSpec;
use whitted::integrator::{Settings, render};
use whitted::scene::{Scene, SceneMaterial};
use whitted_geometry::{Accel, BvhQuality, shapes};
use whitted_shading::{Light, Material, Model, Reflectance, Rgb, Units};

const INTENSITY: f32 = 9.0;
const IA: f32 = 0.1;
const KR: f32 = 0.5;
const MIRROR_K: f32 = 0.2;
const WALL_K: f32 = 0.6;
const BACKGROUND: Rgb = Rgb { r: 0.1, g: 0.2, b: 0.3 };
const ORIGIN: DVec3 = DVec3::new(100.0, -50.0, 25.0);
const W: u32 = 32;

fn scene() -> Scene {
    let diffuse = |k: f32| Reflectance {
        ka: Rgb::grey(k),
        kd: Rgb::grey(k),
        ks: Rgb::BLACK,
        shininess: 1.0,
        model: Model::Phong,
        units: Units::Classic,
    };
    let material = |name: &str, k: f32, kr: f32| {
        SceneMaterial::plain(Material {
            name: name.into(),
            reflectance: diffuse(k),
            kr: Rgb::grey(kr),
            transmission: None,
        })
    };
    let camera = Camera::look_at(
        "ortho".into(),
        Vec3::new(0.0, 0.0, 3.0),
        Vec3::ZERO,
        Vec3::Y,
        Projection::Orthographic { ymag: 1.0 },
    )
    .unwrap();
    let mirror =
        shapes::quad(Vec3::new(-2.0, -2.0, 0.0), Vec3::new(4.0, 0.0, 0.0), Vec3::new(0.0, 4.0, 0.0)).with_ids(1, 7);
    let wall =
        shapes::quad(Vec3::new(-2.0, -2.0, 6.0), Vec3::new(2.0, 0.0, 0.0), Vec3::new(0.0, 4.0, 0.0)).with_ids(0, 9);
    Scene {
        name: "layers".into(),
        meshes: vec![mirror, wall],
        materials: vec![material("wall", WALL_K, 0.0), material("mirror", MIRROR_K, KR)],
        lights: vec![
            Light::point(Vec3::new(0.0, 0.0, 3.0), Rgb::grey(INTENSITY)),
            Light::directional(Vec3::Z, Rgb::grey(2.0)),
        ],
        light_names: vec!["bulb".into(), "back".into()],
        cameras: vec![camera],
        ambient: Rgb::grey(IA),
        background: BACKGROUND,
        render_origin: ORIGIN,
        ..Scene::default()
    }
}

/// Ia k + I k (3 / d) / d^2 at distance d = sqrt(x^2 + y^2 + 9) from the bulb: both
/// squares are 3 from the bulb along z, and N.L = 3 / d.
fn local(k: f32, x: f64, y: f64) -> f64 {
    let d2 = x * x + y * y + 9.0;
    IA as f64 * k as f64 + INTENSITY as f64 * k as f64 * 3.0 / (d2 * d2.sqrt())
}

#[test]
fn layers_hold_the_values_the_scene_implies() {
    let scene = scene();
    let accel = Accel::build(scene.meshes.clone(), BvhQuality::Medium);
    let spec = FilmSpec { bounce_layers: 4, light_layers: true, ..FilmSpec::new(W, W) };
    let out = render(&scene, &accel, &scene.cameras[0], &spec, &Settings::default(), &|_, _| {});
    let film = &out.film;
    let mut wall_hits = 0;
    for py in 0..W {
        for px in 0..W {
            let ray = scene.cameras[0].ray((px as f32 + 0.5) / W as f32, (py as f32 + 0.5) / W as f32, 1.0);
            let (x, y) = (ray.origin.x as f64, ray.origin.y as f64);
            let p = film.get(px, py);
            let at = format!("pixel ({px}, {py})");
            // Depth along the camera's axis: the mirror is 3 m in front of it.
            assert!((p.depth - 3.0).abs() < 1e-6, "{at}: depth {}", p.depth);
            // World-space position: render space plus the render origin.
            let want = DVec3::new(x, y, 0.0) + ORIGIN;
            assert!((p.position.as_dvec3() - want).abs().max_element() < 1e-4, "{at}: position {:?}", p.position);
            assert_eq!(p.albedo, Rgb::grey(MIRROR_K), "{at}");
            assert_eq!((p.material_id, p.instance_id), (1.0, 7.0), "{at}");
            // The bulb reaches the mirror; the back light never does: half the lights.
            assert_eq!(p.shadow, 0.5, "{at}");
            // What the one bounce brings: kr times the wall's local terms, or the background.
            let seen = if x < 0.0 { Rgb::grey(local(WALL_K, x, y) as f32) } else { BACKGROUND };
            wall_hits += usize::from(x < 0.0);
            let bounce1 = film.bounce_plane(0).nth((py * W + px) as usize).unwrap();
            for (got, want) in [(bounce1, seen * KR), (p.reflection, seen * KR)] {
                let err = (got - want).to_array().iter().map(|c| c.abs()).fold(0.0, f32::max);
                assert!(err <= 1e-6 * want.max_component(), "{at}: got {got:?}, closed form {want:?}");
            }
            let want = local(MIRROR_K, x, y) + KR as f64 * if x < 0.0 { local(WALL_K, x, y) } else { 0.1 };
            assert!((p.color.r as f64 - want).abs() <= 1e-5 * want, "{at}: {:?} against {want}", p.color);
        }
    }
    // One shadow ray from each mirror hit (to the bulb) and two from each wall hit (the
    // bulb, and the back light, which the mirror blocks); none hits its own surface.
    let c = &out.counters;
    assert_eq!(c.shadow_rays, (W * W) as u64 + 2 * wall_hits as u64);
    assert_eq!(c.own_surface_shadows, 0);
    assert_eq!(c.reflection_rays, (W * W) as u64);
}

/// At 4 samples per pixel the per-light layers, each a mean over the samples like the
/// others, sum to the diffuse and specular layers (the scene's ambient light is no
/// light's, and these lights carry none).
#[test]
fn light_layers_sum_to_the_diffuse_and_specular_layers() {
    let mut scene = scene();
    for m in &mut scene.materials {
        m.material.reflectance.ks = Rgb::grey(0.3);
        m.material.reflectance.shininess = 8.0;
    }
    let accel = Accel::build(scene.meshes.clone(), BvhQuality::Medium);
    let spec = FilmSpec { light_layers: true, ..FilmSpec::new(W, W) };
    let settings = Settings { spp: 4, ..Settings::default() };
    let film = render(&scene, &accel, &scene.cameras[0], &spec, &settings, &|_, _| {}).film;
    let lights: Vec<Vec<_>> = (0..2).map(|l| film.light_plane(l).collect()).collect();
    for (i, p) in film.pixels.iter().enumerate() {
        let (d, s) = (lights[0][i].diffuse + lights[1][i].diffuse, lights[0][i].specular + lights[1][i].specular);
        for (what, got, want) in [("diffuse", d, p.diffuse), ("specular", s, p.specular)] {
            let err = (got - want).to_array().iter().map(|c| c.abs()).fold(0.0, f32::max);
            assert!(err <= 1e-6 * want.max_component().max(1e-3), "pixel {i}: {what} lights {got:?}, layer {want:?}");
        }
        assert!(p.specular.max_component() > 0.0, "pixel {i}: no highlight to check");
    }
}

/// The depth limit binds exactly: with the wall a mirror too, `--max-depth 1` traces one
/// reflection ray per pixel and stops every path that reaches the wall (counted as cut
/// at the depth limit); depth 2 traces the wall's bounces too. A black surface (ka = kd
/// = ks = 0) under ambient light is black: the ambient term is the scene's ambient light
/// times ka, which is 0.
#[test]
fn the_depth_limit_binds_and_black_surfaces_stay_black() {
    let mut scene = scene();
    scene.materials[0].material.kr = Rgb::grey(0.5);
    let accel = Accel::build(scene.meshes.clone(), BvhQuality::Medium);
    let spec = FilmSpec::new(W, W);
    let wall_hits = (0..W).filter(|px| (*px as f32 + 0.5) / (W as f32) < 0.5).count() as u64 * W as u64;
    let run = |depth| render(&scene, &accel, &scene.cameras[0], &spec, &Settings::with_depth(depth), &|_, _| {});
    let one = run(1);
    assert_eq!((one.counters.reflection_rays, one.counters.depth_limited), ((W * W) as u64, wall_hits));
    let two = run(2);
    assert_eq!(two.counters.reflection_rays, (W * W) as u64 + wall_hits);

    let mut black = self::scene();
    black.materials[1].material.reflectance = Reflectance {
        ka: Rgb::BLACK,
        kd: Rgb::BLACK,
        ks: Rgb::BLACK,
        shininess: 1.0,
        model: Model::Phong,
        units: Units::Classic,
    };
    black.materials[1].material.kr = Rgb::BLACK;
    let film = render(&black, &accel, &black.cameras[0], &spec, &Settings::with_depth(0), &|_, _| {}).film;
    assert!(film.pixels.iter().all(|p| p.color == Rgb::BLACK && p.ambient == Rgb::BLACK), "{:?}", film.pixels[0]);
}
