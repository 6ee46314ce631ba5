//! Refraction against closed forms: a glass slab's reflected and transmitted layers and
//! its bounce layers from the Fresnel equations (written here in their angle form,
//! sin²(θi - θt) / sin²(θi + θt) and tan²(θi - θt) / tan²(θi + θt), not the
//! renderer's cosine form), total internal reflection in a right-angle prism, glass of
//! index 1 that changes nothing, and scenes/glass.gltf: Fresnel's share at sample
//! points of the sphere, the inverted image, no NaN anywhere.
//!
//! The slab and prism scenes have no lights, no ambient light and a constant
//! background B, so every value is B times a product of Fresnel factors.

use std::path::PathBuf;

use glam::Vec3;
use whitted::camera::{Camera, Projection};
use whitted::film::FilmSpec;
use whitted::integrator::{Rendered, Settings, ShadowRule, render};
use whitted::job::{SceneSource, fill_in_defaults, load};
use whitted::scene::{Scene, SceneMaterial};
use whitted_geometry::{Accel, BvhQuality, Mesh, shapes};
use whitted_shading::{Light, Material, Reflectance, Rgb, Transmission};

const B: Rgb = Rgb { r: 0.2, g: 0.5, b: 1.0 };

/// Fresnel's reflectance of unpolarised light entering glass of index `n` from air at
/// `theta_i` (radians), in the angle form.
fn fresnel(theta_i: f64, n: f64) -> f64 {
    if theta_i == 0.0 {
        return ((n - 1.0) / (n + 1.0)).powi(2);
    }
    let theta_t = (theta_i.sin() / n).asin();
    let s = ((theta_i - theta_t).sin() / (theta_i + theta_t).sin()).powi(2);
    let p = ((theta_i - theta_t).tan() / (theta_i + theta_t).tan()).powi(2);
    0.5 * (s + p)
}

/// [`fresnel`] from index `n1` to `n2` (with `n1 sin θi = n2 sin θt`).
fn fresnel_between(theta_i: f64, n1: f64, n2: f64) -> f64 {
    let theta_t = (n1 * theta_i.sin() / n2).asin();
    let s = ((theta_i - theta_t).sin() / (theta_i + theta_t).sin()).powi(2);
    let p = ((theta_i - theta_t).tan() / (theta_i + theta_t).tan()).powi(2);
    0.5 * (s + p)
}

/// An orthographic camera looking at the origin from `degrees` off the +z axis (toward
/// +x), 2 m away, 4 cm high: every pixel's ray meets the plane z = 0 at that angle.
fn oblique_camera(degrees: f64) -> Camera {
    let theta = degrees.to_radians();
    let toward = Vec3::new(theta.sin() as f32, 0.0, -theta.cos() as f32);
    Camera::look_at("c".into(), -toward * 2.0, Vec3::ZERO, Vec3::Y, Projection::Orthographic { ymag: 0.02 }).unwrap()
}

fn glass(ior: f32) -> SceneMaterial {
    let reflectance = Reflectance { ks: Rgb::BLACK, ..Reflectance::diffuse(Rgb::BLACK) };
    SceneMaterial::plain(Material {
        name: "glass".into(),
        reflectance,
        kr: Rgb::BLACK,
        transmission: Some(Transmission::glass(ior)),
    })
}

/// `meshes` of glass of index `ior` against the background B, seen by `camera`.
fn glass_scene(meshes: Vec<Mesh>, ior: f32, camera: Camera) -> Scene {
    Scene {
        name: "glass test".into(),
        meshes,
        materials: vec![glass(ior)],
        cameras: vec![camera],
        ambient: Rgb::BLACK,
        background: B,
        ..Scene::default()
    }
}

fn rendered(scene: &Scene, w: u32, h: u32, settings: &Settings) -> Rendered {
    let accel = Accel::build(scene.meshes.clone(), BvhQuality::Medium);
    let spec = FilmSpec { bounce_layers: 8, ..FilmSpec::new(w, h) };
    render(scene, &accel, &scene.cameras[0], &spec, settings, &|_, _| {})
}

fn close(got: Rgb, want: Rgb, tolerance: f32, what: &str) {
    let err = (got.r - want.r).abs().max((got.g - want.g).abs()).max((got.b - want.b).abs());
    assert!(err <= tolerance, "{what}: {got:?} against {want:?} (error {err})");
}

/// A slab of glass (n 1.5, 1 m thick, the plane z = 0 its front) seen by an
/// orthographic camera at `degrees` from its normal. The first hit reflects F of the
/// background (the `reflection` layer); the transmitted ray leaves through the back
/// with (1 - F)² and, after k more internal reflections (each F: the inside angle's
/// reflectance equals the outside one's), (1 - F)² F^k, through the back or the front.
/// At bounce limit D the last ray to leave starts at bounce D - 1, so the
/// `transmission` layer is B (1 - F)² (1 + F + ... + F^(D-2)) and bounce k >= 2 holds
/// B (1 - F)² F^(k-2); bounce 1 holds the reflection B F.
#[test]
fn a_slab_splits_light_by_fresnel_at_every_angle() {
    let n = 1.5f64;
    // The tolerances, within 10x of the errors measured (1.2e-7 up to 80°, 1.2e-5 at
    // 89°). At 89° a ray leaves the glass at 89° again: its cos_t = sqrt(1 - sin²)
    // with sin² = 0.9997 from a direction known to f32, a relative 3e-4 that the
    // transmitted terms inherit (the problem's conditioning, not the formula's).
    for (degrees, tolerance) in [(0.0f64, 1e-6), (30.0, 1e-6), (60.0, 1e-6), (80.0, 1e-6), (89.0, 1e-4)] {
        let theta = degrees.to_radians();
        let camera = oblique_camera(degrees);
        let slab = shapes::cuboid(Vec3::new(-500.0, -500.0, -1.0), Vec3::new(500.0, 500.0, 0.0), false);
        let scene = glass_scene(vec![slab], n as f32, camera);
        // No throughput cutoff: the sum is followed to the bounce limit.
        let depth = 6;
        let out = rendered(&scene, 4, 4, &Settings { min_throughput: 0.0, ..Settings::with_depth(depth) });
        let f = fresnel(theta, n) as f32;
        let p = out.film.get(1, 2);
        let at = format!("{degrees}°");
        let series: f32 = (0..=depth - 2).map(|k| f.powi(k as i32)).sum();
        close(p.reflection, B * f, 1e-6, &format!("{at}: reflection"));
        close(p.transmission, B * ((1.0 - f) * (1.0 - f) * series), tolerance, &format!("{at}: transmission"));
        close(p.color, p.reflection + p.transmission, 1e-6, &format!("{at}: the beauty is their sum"));
        let bounces: Vec<Rgb> =
            (0..out.film.bounce_names.len()).map(|i| out.film.bounce_plane(i).nth(9).unwrap()).collect();
        close(bounces[0], B * f, 1e-6, &format!("{at}: bounce 1"));
        for k in 2..=depth as usize {
            let want = B * ((1.0 - f) * (1.0 - f) * f.powi(k as i32 - 2));
            close(bounces[k - 1], want, tolerance, &format!("{at}: bounce {k}"));
        }
        assert_eq!(out.counters.total_internal_reflections, 0, "{at}");
        assert_eq!(out.counters.non_finite_samples, 0, "{at}");
    }
}

/// A right-angle prism (n 1.5): a ray entering a leg face head on meets the hypotenuse
/// at 45°, past the critical angle asin(1/1.5) = 41.8°, is reflected whole, turns 90°
/// and leaves through the other leg head on. At bounce limit 3: reflection F0 B with F0
/// = 0.04, transmission (1 - F0)² B, and two total internal reflections per pixel: that
/// one, and the ray the exit face reflects back meeting the hypotenuse again (at
/// bounce 3, where the limit stops it). At n 1.3
/// (critical angle 50.3°) the ray leaves through the hypotenuse instead: no total
/// reflection.
#[test]
fn a_prism_reflects_totally_past_the_critical_angle() {
    // Cross-section in x-z: the right angle at the origin, legs along +x (the face z =
    // 0, facing +z) and -z (the face x = 0, facing -x), the hypotenuse x - z = 1.
    let corners = [Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, 0.0, -1.0)];
    let (lo, hi) = (Vec3::new(0.0, -1.0, 0.0), Vec3::new(0.0, 1.0, 0.0));
    let mut positions = Vec::new();
    for c in corners {
        positions.push(c + lo);
        positions.push(c + hi);
    }
    // Vertex 2i is corner i at y = -1, 2i + 1 at y = 1. Outward windings.
    let indices = vec![
        [0, 2, 3],
        [0, 3, 1], // z = 0, facing +z
        [0, 1, 5],
        [0, 5, 4], // x = 0, facing -x
        [2, 4, 5],
        [2, 5, 3], // the hypotenuse, facing (1, 0, -1)
        [0, 4, 2],
        [1, 3, 5], // the ends
    ];
    let prism = Mesh::new(positions, indices).unwrap();
    for (i, tri) in prism.indices().iter().enumerate() {
        let [a, b, c] = tri.map(|k| prism.positions()[k as usize]);
        let outward = (a + b + c) / 3.0 - Vec3::new(1.0 / 3.0, 0.0, -1.0 / 3.0);
        assert!((b - a).cross(c - a).dot(outward) > 0.0, "triangle {i} winds inward");
    }
    let camera = Camera::look_at(
        "c".into(),
        Vec3::new(0.4, 0.0, 2.0),
        Vec3::new(0.4, 0.0, 0.0),
        Vec3::Y,
        Projection::Orthographic { ymag: 0.1 },
    )
    .unwrap();
    let f0 = 0.04f32;
    let scene = glass_scene(vec![prism.clone()], 1.5, camera.clone());
    let out = rendered(&scene, 4, 4, &Settings::with_depth(3));
    for (x, y) in [(0, 0), (3, 3), (1, 2)] {
        let p = out.film.get(x, y);
        close(p.reflection, B * f0, 1e-6, "reflection");
        close(p.transmission, B * ((1.0 - f0) * (1.0 - f0)), 1e-6, "transmission");
    }
    assert_eq!(out.counters.total_internal_reflections, 2 * 16);
    // Single-sided glass (glTF's default) is seen from inside all the same: its inside
    // is where rays leave it.
    let mut single = scene.clone();
    single.materials[0].double_sided = false;
    let one_sided = rendered(&single, 4, 4, &Settings::with_depth(3));
    assert!(out.film.colors().eq(one_sided.film.colors()), "single-sided glass renders differently");
    let low = glass_scene(vec![prism], 1.3, camera);
    assert_eq!(rendered(&low, 4, 4, &Settings::with_depth(3)).counters.total_internal_reflections, 0);
}

/// Glass of index 1 with kt 1 is no interface at all: nothing reflected, rays and
/// shadow rays pass unbent and undimmed, so a sphere of it in front of a lit wall
/// leaves the image as it is without it (up to the rounding of the rays restarted
/// behind its two surfaces).
#[test]
fn glass_of_index_one_is_invisible() {
    let camera = Camera::look_at(
        "c".into(),
        Vec3::new(0.0, 0.0, 4.0),
        Vec3::ZERO,
        Vec3::Y,
        Projection::Perspective { yfov: 0.8 },
    )
    .unwrap();
    let wall = shapes::quad(Vec3::new(-3.0, -3.0, -1.5), Vec3::new(6.0, 0.0, 0.0), Vec3::new(0.0, 6.0, 0.0));
    let wall_material =
        SceneMaterial::plain(Material { reflectance: Reflectance::diffuse(Rgb::grey(0.7)), ..Material::default() });
    let with = |meshes: Vec<Mesh>| Scene {
        name: "index one".into(),
        meshes,
        materials: vec![wall_material.clone(), glass(1.0)],
        lights: vec![Light::point(Vec3::new(0.5, 0.5, 3.0), Rgb::grey(8.0))],
        cameras: vec![camera.clone()],
        ambient: Rgb::grey(0.05),
        background: B,
        ..Scene::default()
    };
    let sphere = shapes::uv_sphere(Vec3::ZERO, 0.8, 32, 16, false).with_ids(1, 1);
    let (w, h) = (48, 36);
    let empty = rendered(&with(vec![wall.clone()]), w, h, &Settings::default());
    let glassy = rendered(&with(vec![wall, sphere]), w, h, &Settings::default());
    assert!(glassy.counters.refraction_rays > 100, "{:?}", glassy.counters);
    let mut worst = 0.0f32;
    for y in 0..h {
        for x in 0..w {
            let (a, b) = (empty.film.color(x, y), glassy.film.color(x, y));
            worst = worst.max((a.r - b.r).abs().max((a.g - b.g).abs()).max((a.b - b.b).abs()));
        }
    }
    // Measured: 8.9e-8.
    assert!(worst < 1e-6, "largest difference {worst}");
}

fn glass_gltf() -> (Scene, Camera, Accel) {
    let path = PathBuf::from(env!("WHITTED_ROOT")).join("scenes/glass.gltf");
    let mut scene = load(&SceneSource::File(path)).unwrap();
    fill_in_defaults(&mut scene, 1.6).unwrap();
    let camera = scene.cameras[0].clone();
    let accel = Accel::build(std::mem::take(&mut scene.meshes), BvhQuality::Medium);
    (scene, camera, accel)
}

/// scenes/glass.gltf at sample points of the sphere: the reflected layer is Fresnel's
/// share F(N·V) of the background, with N the shading normal the renderer records and V
/// toward the camera, wherever the reflected ray leaves the scene (toward the camera's
/// side, away from the cube); the transmitted image is upside down (the wall's lower,
/// blue half seen in the sphere's upper half, the red one below); no sample is NaN
/// and the cube reflects totally inside.
#[test]
fn the_glass_scene_reflects_by_fresnel_and_inverts_the_wall() {
    let (scene, camera, accel) = glass_gltf();
    let (w, h) = (160, 100);
    let out = render(&scene, &accel, &camera, &FilmSpec::new(w, h), &Settings::default(), &|_, _| {});
    let eye = Vec3::new(0.0, 1.0, 3.2);
    let center = Vec3::new(-0.45, 1.0, 0.0);
    let glass = scene.materials.iter().position(|m| m.material.name == "glass").unwrap() as f32;
    let (mut checked, mut upper, mut lower) = (0, Vec::new(), Vec::new());
    for y in 0..h {
        for x in 0..w {
            let p = out.film.get(x, y);
            let on_sphere = p.material_id == glass && (p.position - center).length() < 0.61;
            if !on_sphere {
                continue;
            }
            let v = (eye - p.position).normalize();
            let cos = p.normal.dot(v) as f64;
            let reflected = 2.0 * p.normal.dot(v) * p.normal - v;
            if p.normal.x < 0.0 && reflected.z > 0.0 && cos > 0.1 {
                let f = fresnel(cos.min(1.0).acos(), 1.5) as f32;
                let want = scene.background * f;
                // Measured: 7.6e-7 relative at worst.
                close(p.reflection, want, 5e-6 * want.max_component(), &format!("pixel ({x}, {y}), cos {cos:.3}"));
                checked += 1;
            }
            if cos > 0.8 {
                let tilt = p.transmission.b - p.transmission.r;
                if p.position.y > center.y + 0.15 {
                    upper.push(tilt)
                } else if p.position.y < center.y - 0.15 {
                    lower.push(tilt)
                }
            }
        }
    }
    assert!(checked > 300, "only {checked} sample points");
    let mean = |v: &[f32]| v.iter().sum::<f32>() / v.len() as f32;
    assert!(upper.len() > 50 && lower.len() > 50, "{} {}", upper.len(), lower.len());
    assert!(mean(&upper) > 0.1, "the sphere's top is not blue: {}", mean(&upper));
    assert!(mean(&lower) < -0.1, "the sphere's bottom is not red: {}", mean(&lower));
    assert_eq!(out.counters.non_finite_samples, 0);
    assert!(out.counters.total_internal_reflections > 1000, "{:?}", out.counters);
    // Whitted's shadow rule against blocking: glass (kt 1) casts no shadow by the first,
    // a full one by the second, so blocking only darkens.
    let blocked = Settings { shadow_rule: ShadowRule::Block, ..Settings::default() };
    let dark = render(&scene, &accel, &camera, &FilmSpec::new(w, h), &blocked, &|_, _| {});
    let (mut darker, mut lighter) = (0, 0);
    for y in 0..h {
        for x in 0..w {
            let (a, b) = (out.film.color(x, y).luminance(), dark.film.color(x, y).luminance());
            darker += usize::from(b < a - 1e-3);
            lighter += usize::from(b > a + 1e-6);
        }
    }
    assert!(darker > 200 && lighter == 0, "{darker} darker, {lighter} lighter");
}

/// Nested media: a glass slab (n 1.5, z in [-1.5, -0.5]) inside a water slab (n 1.33,
/// z in [-2, 0]), seen at 60°. The ray enters the water (F1, air to water), meets the
/// glass from the water (F2, 1.33 to 1.5 at the angle in water), leaves the glass back
/// into water (F2 again: the media stack says the outside is water, not air) and leaves
/// the water (F1). The only path out at bounce 4 is the one through all four: bounce 4
/// is `(1 - F1)² (1 - F2)² B` (0.8765 of B; with every solid taken to be in air, as
/// without the media stack, the renderer gives 0.8054).
#[test]
fn nested_media_take_the_index_of_the_medium_around() {
    let theta = 60f64.to_radians();
    let camera = oblique_camera(60.0);
    let water = shapes::cuboid(Vec3::new(-500.0, -500.0, -2.0), Vec3::new(500.0, 500.0, 0.0), false);
    let glass_slab =
        shapes::cuboid(Vec3::new(-500.0, -500.0, -1.5), Vec3::new(500.0, 500.0, -0.5), false).with_ids(1, 1);
    let mut scene = glass_scene(vec![water, glass_slab], 1.33, camera);
    scene.materials.push(glass(1.5));
    let out = rendered(&scene, 4, 4, &Settings { min_throughput: 0.0, ..Settings::with_depth(6) });
    let f1 = fresnel_between(theta, 1.0, 1.33);
    let theta_water = (theta.sin() / 1.33).asin();
    let f2 = fresnel_between(theta_water, 1.33, 1.5);
    let want = B * (((1.0 - f1) * (1.0 - f2)).powi(2) as f32);
    let bounce4 = out.film.bounce_plane(3).nth(9).unwrap();
    close(bounce4, want, 1e-6, "bounce 4");
    close(out.film.get(1, 2).reflection, B * f1 as f32, 1e-6, "reflection");
}

/// Beer-Lambert inside a solid: head on through the 1 m slab with attenuation color c
/// over 0.5 m, at bounce limit 2 (in and out, nothing else), the transmitted light is
/// `(1 - F0)² c^(1 / 0.5) B = 0.96² c² B`.
#[test]
fn absorption_follows_the_distance_travelled_inside() {
    let camera = Camera::look_at(
        "c".into(),
        Vec3::new(0.0, 0.0, 2.0),
        Vec3::ZERO,
        Vec3::Y,
        Projection::Orthographic { ymag: 0.02 },
    )
    .unwrap();
    let slab = shapes::cuboid(Vec3::new(-50.0, -50.0, -1.0), Vec3::new(50.0, 50.0, 0.0), false);
    let mut scene = glass_scene(vec![slab], 1.5, camera);
    let c = Rgb::new(1.0, 0.8, 0.5);
    scene.materials[0].material.transmission =
        Some(Transmission { attenuation_color: c, attenuation_distance: 0.5, ..Transmission::glass(1.5) });
    let out = rendered(&scene, 4, 4, &Settings::with_depth(2));
    let want = B * (c * c) * (0.96f32 * 0.96);
    close(out.film.get(2, 2).transmission, want, 1e-6, "absorbed");
}

/// A thin wall passes the ray on unbent: head on, a thin sheet (n 1.5) in front of the
/// background reflects F0 = 0.04 of it and transmits the rest times its tint, at 60° F
/// and 1 - F; and a second sheet behind the first takes its own share again.
#[test]
fn a_thin_wall_reflects_f_and_passes_the_rest_straight_on() {
    let tint = Rgb::new(1.0, 0.5, 0.25);
    let sheet =
        |z: f32| shapes::quad(Vec3::new(-50.0, -50.0, z), Vec3::new(100.0, 0.0, 0.0), Vec3::new(0.0, 100.0, 0.0));
    for degrees in [0.0f64, 60.0] {
        let theta = degrees.to_radians();
        let camera = oblique_camera(degrees);
        let mut scene = glass_scene(vec![sheet(0.0)], 1.5, camera);
        scene.materials[0].material.transmission = Some(Transmission { tint, thin: true, ..Transmission::glass(1.5) });
        let f = fresnel(theta, 1.5) as f32;
        let one = rendered(&scene, 4, 4, &Settings::with_depth(1));
        close(one.film.get(1, 1).reflection, B * f, 1e-6, &format!("{degrees}°: reflection"));
        close(one.film.get(1, 1).transmission, B * tint * (1.0 - f), 1e-6, &format!("{degrees}°: transmission"));
        if degrees > 0.0 {
            // Unbent: from near the origin the ray meets the plane z = -1 at x = tan 60° =
            // 1.73 (refracted into glass it would meet it at 0.71), so a black wall over
            // x > 1.2 there takes all of the transmitted light.
            let mut walled = scene.clone();
            let black = Material { reflectance: Reflectance::diffuse(Rgb::BLACK), ..Material::default() };
            walled.materials.push(SceneMaterial::plain(black));
            walled.meshes.push(
                shapes::quad(Vec3::new(1.2, -50.0, -1.0), Vec3::new(50.0, 0.0, 0.0), Vec3::new(0.0, 100.0, 0.0))
                    .with_ids(1, 1),
            );
            let blocked = rendered(&walled, 4, 4, &Settings::with_depth(1));
            assert_eq!(blocked.film.get(1, 1).transmission, Rgb::BLACK, "the thin wall bent the ray");
        }
        // Two sheets 1 m apart, at bounce limit 2: through both, (1 - F)² tint², and the
        // first bounce back from the second sheet, F (1 - F) tint, comes out through the
        // first only at bounce 3, so it is not there.
        scene.meshes.push(sheet(-1.0));
        let two = rendered(&scene, 4, 4, &Settings::with_depth(2));
        let want = B * tint * tint * ((1.0 - f) * (1.0 - f));
        close(two.film.get(1, 1).transmission, want, 1e-6, &format!("{degrees}°: two sheets"));
    }
}

/// Shadow rays through glass, unbent, under a point light over a diffuse plane whose
/// diffuse term is kd I / d² = 0.5 × 4 / 2² = 0.5 without glass: Whitted's rule passes
/// kt = factor × tint = (1, 0.5, 0.25) through a thin sheet (0.5 kt), kt² through two
/// (each crossing counts), and c through a solid slab 0.5 m thick absorbing to c over
/// 0.5 m (clear kt 1 at both faces, the segment inside absorbed); the blocking rule
/// gives a full shadow.
#[test]
fn shadow_rays_pass_kt_through_glass_or_are_blocked() {
    let camera = Camera::look_at(
        "c".into(),
        Vec3::new(2.0, 0.0, 2.0),
        Vec3::ZERO,
        Vec3::Y,
        Projection::Orthographic { ymag: 0.01 },
    )
    .unwrap();
    let plane = shapes::quad(Vec3::new(-1.0, -1.0, 0.0), Vec3::new(2.0, 0.0, 0.0), Vec3::new(0.0, 2.0, 0.0));
    let sheet = |z: f32| {
        shapes::quad(Vec3::new(-0.1, -0.1, z), Vec3::new(0.2, 0.0, 0.0), Vec3::new(0.0, 0.2, 0.0)).with_ids(1, 1)
    };
    let kt = Rgb::new(1.0, 0.5, 0.25);
    let diffuse = Reflectance { ka: Rgb::BLACK, ..Reflectance::diffuse(Rgb::grey(0.5)) };
    let scene = |meshes: Vec<Mesh>, t: Transmission| {
        let mut glassy = glass(1.5);
        glassy.material.transmission = Some(t);
        Scene {
            name: "shadows through glass".into(),
            meshes,
            materials: vec![SceneMaterial::plain(Material { reflectance: diffuse, ..Material::default() }), glassy],
            lights: vec![Light::point(Vec3::new(0.0, 0.0, 2.0), Rgb::grey(4.0))],
            cameras: vec![camera.clone()],
            ..Scene::default()
        }
    };
    let thin = Transmission { tint: kt, thin: true, ..Transmission::glass(1.5) };
    let diffuse_at_center = |scene: &Scene, rule: ShadowRule| {
        rendered(scene, 3, 3, &Settings { shadow_rule: rule, ..Settings::default() }).film.get(1, 1).diffuse
    };
    let none = scene(vec![plane.clone()], thin);
    close(diffuse_at_center(&none, ShadowRule::Attenuate), Rgb::grey(0.5), 1e-6, "no sheet");
    let one = scene(vec![plane.clone(), sheet(1.0)], thin);
    close(diffuse_at_center(&one, ShadowRule::Attenuate), kt * 0.5, 1e-6, "one sheet");
    assert_eq!(diffuse_at_center(&one, ShadowRule::Block), Rgb::BLACK);
    let two = scene(vec![plane.clone(), sheet(1.0), sheet(1.2)], thin);
    close(diffuse_at_center(&two, ShadowRule::Attenuate), kt * kt * 0.5, 1e-6, "two sheets");
    let c = Rgb::new(1.0, 0.5, 0.25);
    let absorbing = Transmission { attenuation_color: c, attenuation_distance: 0.5, ..Transmission::glass(1.5) };
    let slab = shapes::cuboid(Vec3::new(-0.1, -0.1, 0.5), Vec3::new(0.1, 0.1, 1.0), false).with_ids(1, 1);
    let solid = scene(vec![plane, slab], absorbing);
    close(diffuse_at_center(&solid, ShadowRule::Attenuate), c * 0.5, 1e-6, "absorbing slab");
}
