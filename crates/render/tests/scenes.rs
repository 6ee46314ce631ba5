//! The integrator on the example scenes: what mirror bounces change, and what a scene
//! without mirrors leaves out.

use std::path::PathBuf;

use whitted::camera::Camera;
use whitted::film::FilmSpec;
use whitted::integrator::{Settings, render};
use whitted::job::{SceneSource, fill_in_defaults, load};
use whitted::scene::Scene;
use whitted_geometry::{Accel, BvhQuality};

/// `scenes/NAME.gltf` loaded, its defaults filled in for `aspect`, its first camera and
/// its BVH.
fn prepared(name: &str, aspect: f32, quality: BvhQuality) -> (Scene, Camera, Accel) {
    let mut scene = load(&SceneSource::File(scene_path(name))).unwrap();
    fill_in_defaults(&mut scene, aspect).unwrap();
    let camera = scene.cameras[0].clone();
    let accel = Accel::build(std::mem::take(&mut scene.meshes), quality);
    (scene, camera, accel)
}

fn scene_path(name: &str) -> PathBuf {
    PathBuf::from(env!("WHITTED_ROOT")).join("scenes").join(format!("{name}.gltf"))
}

#[test]
fn mirror_bounces_change_only_the_mirror_pixels() {
    let (w, h) = (160, 120);
    let (scene, camera, accel) = prepared("cornell", w as f32 / h as f32, BvhQuality::Medium);
    let film = FilmSpec::new(w, h);
    let local = render(&scene, &accel, &camera, &film, &Settings::with_depth(0), &|_, _| {});
    let recursive = render(&scene, &accel, &camera, &film, &Settings::with_depth(5), &|_, _| {});
    let (mut mirror_pixels, mut changed_mirror_pixels) = (0, 0);
    for y in 0..h {
        for x in 0..w {
            let ray = camera.ray((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32, w as f32 / h as f32);
            let sees_mirror =
                accel.closest_hit(&ray).is_some_and(|hit| scene.materials[hit.material as usize].material.is_mirror());
            let (a, b) = (local.film.get(x, y).color, recursive.film.get(x, y).color);
            if sees_mirror {
                mirror_pixels += 1;
                changed_mirror_pixels += usize::from(a != b);
            } else {
                assert_eq!(a, b, "pixel ({x}, {y}) does not see the mirror but changed with depth");
            }
        }
    }
    assert!(mirror_pixels > 500, "the mirror sphere covers only {mirror_pixels} pixels");
    // The rest of the mirror reflects the box's open front, where the background is black.
    assert!(
        changed_mirror_pixels * 10 > mirror_pixels * 8,
        "{changed_mirror_pixels} of {mirror_pixels} mirror pixels changed"
    );
    assert!(recursive.counters.reflection_rays > 0 && local.counters.reflection_rays == 0);
}

/// Leaving out: a scene without mirrors traces no reflection rays at any depth.
#[test]
fn no_reflection_rays_without_mirrors() {
    let (scene, camera, accel) = prepared("shininess", 2.0, BvhQuality::Fast);
    let r = render(&scene, &accel, &camera, &FilmSpec::new(64, 32), &Settings::with_depth(8), &|_, _| {});
    assert_eq!((r.max_depth, r.counters.reflection_rays), (0, 0));
}

/// A film without the analysis layers holds the beauty (color and alpha) of the full
/// film, pixel for pixel, with the same counters, and nothing else: 16 bytes a pixel.
#[test]
fn a_beauty_only_film_holds_the_same_beauty() {
    let (w, h) = (96, 72);
    let (scene, camera, accel) = prepared("cornell", w as f32 / h as f32, BvhQuality::Medium);
    let full = FilmSpec::new(w, h);
    let beauty = FilmSpec { analysis: false, ..full };
    let settings = Settings { spp: 2, ..Settings::with_depth(5) };
    let a = render(&scene, &accel, &camera, &full, &settings, &|_, _| {});
    let b = render(&scene, &accel, &camera, &beauty, &settings, &|_, _| {});
    assert!(a.film.has_analysis() && !b.film.has_analysis());
    assert!(b.film.pixels.is_empty() && b.film.beauty.len() == (w * h) as usize);
    assert_eq!(std::mem::size_of_val(&b.film.beauty[..]), 16 * (w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            assert_eq!(b.film.beauty[i], (a.film.get(x, y).color, a.film.get(x, y).alpha), "pixel ({x}, {y})");
            assert_eq!(b.film.color(x, y), a.film.color(x, y));
        }
    }
    assert!(a.film.colors().eq(b.film.colors()));
    assert!(a.film.colors().any(|c| c.r > 0.0), "the image is not black");
    assert_eq!(a.counters, b.counters);
}

/// An image without pixels renders to an empty film, with and without the analysis
/// layers, instead of failing to cut rows into bands.
#[test]
fn an_empty_image_renders_to_an_empty_film() {
    let (scene, camera, accel) = prepared("cornell", 1.0, BvhQuality::Fast);
    for (w, h) in [(0, 4), (4, 0), (0, 0)] {
        for analysis in [true, false] {
            let spec = FilmSpec { analysis, ..FilmSpec::new(w, h) };
            let r = render(&scene, &accel, &camera, &spec, &Settings::default(), &|_, _| {});
            assert!(r.film.pixels.is_empty() && r.film.beauty.is_empty() && r.film.colors().count() == 0);
            assert_eq!(r.counters.primary_rays, 0);
        }
    }
}
