//! Analytic images: scenes whose every pixel has a closed-form value.
//!
//! A unit sphere at the origin, seen along -Z by an orthographic camera, lit by one
//! directional light. At the pixel whose ray runs through (x, y), the sphere's point is
//! p = (x, y, sqrt(1 - x^2 - y^2)), its normal N = p, the view vector V = +Z, and
//!
//!     I = Ia*ka + E*kd*max(N.L, 0) + E*ks*max(R.V, 0)^n      (Phong)
//!
//! The sphere is a fine triangle mesh (720 x 360 quads) with exact vertex normals, so
//! the renderer's value differs from the closed form by the tessellation error only.
//! Tolerance: `|got - closed form| <= 1e-4 * max(closed form, 1)` per channel, that is
//! 1e-4 relative for HDR values above 1 and 1e-4 absolute below (a quarter of one 8-bit
//! display step at mid grey). Measured: max absolute error 4.5e-5; the
//! relative error is below 1e-4 except on dim pixels (values 0.02-0.05) seen at grazing
//! angles near the terminator, where it reaches 8.3e-4: there a facet's sagitta of 1e-5
//! shifts the interpolated normal by about 3e-5 rad, which no finer test mesh of
//! reasonable size removes. Pixels within one pixel of the silhouette (where a ray can
//! meet a facet but not the sphere) and within 0.5 degrees of the shadow terminator are
//! left out; both sets are counted and bounded.

use glam::{Vec2, Vec3};
use whitted::camera::{Camera, Projection};
use whitted::film::FilmSpec;
use whitted::integrator::{Settings, render};
use whitted::scene::{Scene, SceneMaterial};
use whitted_geometry::{Accel, BvhQuality, shapes};
use whitted_shading::{Light, Material, Model, Reflectance, Rgb, phong};

const RES: u32 = 96;
const YMAG: f32 = 1.1;

fn sphere_scene(reflectance: Reflectance, light_dir: Vec3, illuminance: f32, ambient: f32, inverted: bool) -> Scene {
    let material = Material { name: "analytic".into(), reflectance, kr: Rgb::BLACK };
    let camera = Camera::look_at(
        "ortho".into(),
        Vec3::new(0.0, 0.0, 5.0),
        Vec3::ZERO,
        Vec3::Y,
        Projection::Orthographic { ymag: YMAG },
    )
    .unwrap();
    Scene {
        name: "analytic sphere".into(),
        meshes: vec![shapes::uv_sphere(Vec3::ZERO, 1.0, 720, 360, inverted)],
        materials: vec![SceneMaterial { material, base_color_texture: None }],
        lights: vec![Light::directional(light_dir, Rgb::grey(illuminance))],
        light_names: vec!["sun".into()],
        cameras: vec![camera],
        ambient: Rgb::grey(ambient),
        background: Rgb::new(0.1, 0.2, 0.3),
        ..Scene::default()
    }
}

/// The closed-form value at the pixel, or None for pixels left out (see the file doc).
fn expected(px: u32, py: u32, r: &Reflectance, l: Vec3, e: f32, ia: f32, background: Rgb) -> Option<Rgb> {
    let pixel_size = 2.0 * YMAG / RES as f32;
    let x = ((px as f32 + 0.5) / RES as f32 * 2.0 - 1.0) * YMAG;
    let y = (1.0 - (py as f32 + 0.5) / RES as f32 * 2.0) * YMAG;
    let rho = Vec2::new(x, y).length();
    if (rho - 1.0).abs() < pixel_size {
        return None;
    }
    if rho > 1.0 {
        return Some(background);
    }
    let n = Vec3::new(x, y, (1.0 - rho * rho).sqrt());
    let v = Vec3::Z;
    let cos = n.dot(l);
    if cos.abs() < 0.5f32.to_radians().sin() {
        return None;
    }
    let spec = match r.model {
        Model::Phong => phong::phong_specular(n, l, v, r.shininess),
        Model::Blinn => phong::blinn_specular(n, l, v, r.shininess),
    };
    Some(r.ka * ia + r.kd * (e * cos.max(0.0)) + r.ks * (e * spec))
}

fn check(model: Model, shininess: f32, inverted: bool) {
    let reflectance =
        Reflectance { ka: Rgb::new(0.2, 0.1, 0.05), kd: Rgb::new(0.6, 0.5, 0.4), ks: Rgb::grey(0.4), shininess, model };
    // The light comes from the upper left front: L = normalize(-1, 1, 1.5).
    let to_light = Vec3::new(-1.0, 1.0, 1.5).normalize();
    let (e, ia) = (1.5, 0.3);
    let mut scene = sphere_scene(reflectance, -to_light, e, ia, inverted);
    let accel = Accel::build(std::mem::take(&mut scene.meshes), BvhQuality::Medium);
    let out = render(&scene, &accel, &scene.cameras[0], &FilmSpec::new(RES, RES), &Settings::with_depth(0), &|_, _| {});

    let (mut worst_abs, mut worst_rel, mut compared, mut left_out) = (0.0f32, 0.0f32, 0, 0);
    for py in 0..RES {
        for px in 0..RES {
            let got = out.film.get(px, py).color;
            let Some(want) = expected(px, py, &reflectance, to_light, e, ia, scene.background) else {
                left_out += 1;
                continue;
            };
            compared += 1;
            for (g, w) in got.to_array().into_iter().zip(want.to_array()) {
                let err = (g - w).abs();
                worst_abs = worst_abs.max(err);
                worst_rel = worst_rel.max(err / w.abs().max(1e-6));
                assert!(
                    err <= 1e-4 * w.max(1.0),
                    "{model:?} n={shininess} pixel ({px}, {py}): got {got:?}, closed form {want:?}"
                );
            }
        }
    }
    // The left-out band is the silhouette ring and the terminator arc: a few percent.
    assert!(left_out < (RES * RES / 10) as usize, "left out {left_out} of {} pixels", RES * RES);
    assert!(compared > (RES * RES * 8 / 10) as usize);
    eprintln!(
        "{model:?} n={shininess}: max abs error {worst_abs:.2e}, max relative {worst_rel:.2e} over {compared} pixels ({left_out} left out)"
    );
}

#[test]
fn phong_sphere_matches_closed_form() {
    check(Model::Phong, 20.0, false);
}

#[test]
fn blinn_sphere_matches_closed_form() {
    check(Model::Blinn, 60.0, false);
}

/// Winding that disagrees with the file's normals changes nothing: the normals decide
/// which side is out.
#[test]
fn inverted_winding_shades_by_the_normals() {
    check(Model::Phong, 20.0, true);
}

/// A kr = 0.5 mirror facing a diffuse wall: each pixel is the mirror's own local term
/// plus half the wall's radiance where the reflected ray meets it. The orthographic
/// camera looks down -Z at the mirror z = 0; the reflected rays run along +Z to the wall
/// z = 6. A point light of intensity I at (0, 0, 3), halfway, sees the mirror point
/// (x, y, 0) and the wall point (x, y, 6) at the same distance d = sqrt(x^2 + y^2 + 9)
/// and the same N.L = 3/d, so each local term is Ia*ka + I*kd*3/d^3.
#[test]
fn half_mirror_shows_half_the_wall() {
    let (intensity, ia, kr) = (9.0f32, 0.1f32, 0.5f32);
    let diffuse = |k: f32| Reflectance {
        ka: Rgb::grey(k),
        kd: Rgb::grey(k),
        ks: Rgb::BLACK,
        shininess: 1.0,
        model: Model::Phong,
    };
    let (mirror, wall) = (0.2f32, 0.6f32);
    let material = |name: &str, k: f32, kr: f32| SceneMaterial {
        material: Material { name: name.into(), reflectance: diffuse(k), kr: Rgb::grey(kr) },
        base_color_texture: None,
    };
    let camera = Camera::look_at(
        "ortho".into(),
        Vec3::new(0.0, 0.0, 3.0),
        Vec3::ZERO,
        Vec3::Y,
        Projection::Orthographic { ymag: 1.0 },
    )
    .unwrap();
    let square = |z: f32, material: u32| {
        shapes::quad(Vec3::new(-2.0, -2.0, z), Vec3::new(4.0, 0.0, 0.0), Vec3::new(0.0, 4.0, 0.0)).with_ids(material, 0)
    };
    let scene = Scene {
        name: "half mirror".into(),
        meshes: vec![square(0.0, 0), square(6.0, 1)],
        materials: vec![material("mirror", mirror, kr), material("wall", wall, 0.0)],
        lights: vec![Light::point(Vec3::new(0.0, 0.0, 3.0), Rgb::grey(intensity))],
        light_names: vec!["bulb".into()],
        cameras: vec![camera],
        ambient: Rgb::grey(ia),
        ..Scene::default()
    };
    let accel = Accel::build(scene.meshes.clone(), BvhQuality::Medium);
    let (w, h) = (32, 32);
    let out = render(&scene, &accel, &scene.cameras[0], &FilmSpec::new(w, h), &Settings::default(), &|_, _| {});
    let mut worst = 0.0f64;
    for py in 0..h {
        for px in 0..w {
            let ray = scene.cameras[0].ray((px as f32 + 0.5) / w as f32, (py as f32 + 0.5) / h as f32, 1.0);
            let (x, y) = (ray.origin.x as f64, ray.origin.y as f64);
            let d2 = x * x + y * y + 9.0;
            let local = |k: f32| ia as f64 * k as f64 + intensity as f64 * k as f64 * 3.0 / (d2 * d2.sqrt());
            let want = local(mirror) + kr as f64 * local(wall);
            let got = out.film.get(px, py).color;
            let err = (got.r as f64 - want).abs() / want;
            worst = worst.max(err);
            assert!(err <= 1e-5, "pixel ({px}, {py}): got {got:?}, closed form {want}");
        }
    }
    eprintln!("half mirror: max relative error {worst:.2e} over {} pixels", w * h);
    assert_eq!(out.counters.reflection_rays, (w * h) as u64);
}
