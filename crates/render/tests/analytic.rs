//! Analytic images: scenes whose every pixel has a closed-form value.
//!
//! A unit sphere at the origin, seen along -Z by an orthographic camera, lit by one
//! directional light. At the pixel whose ray runs through (x, y), the sphere's point is
//! p = (x, y, sqrt(1 - x^2 - y^2)), its normal N = p, the view vector V = +Z, and
//!
//!     I = Ia*ka + E*kd*max(N.L, 0) + E*ks*spec
//!     spec = max(R.V, 0)^n, R = 2(N.L)N - L         (Phong)
//!     spec = max(N.H, 0)^n, H = normalize(L + V)      (Blinn-Phong)
//!     spec = 0 where N.L <= 0
//!
//! The closed form is [`closed_form`]: the notes' formulas in f64, written here and
//! sharing nothing with `whitted_shading` (no `phong`, no `local_illumination`), so a
//! mistake in the renderer's terms cannot hide in its own reference.
//!
//! The sphere is a fine triangle mesh (720 x 360 quads) with exact vertex normals, so
//! the renderer's value differs from the closed form by the tessellation error only: the
//! interpolated normal is off the true one by up to about 3e-5 rad (a facet's sagitta of
//! 1e-5 between exact vertex normals). The claim tested, from the previous version of
//! this file's doc (the only place the crate states it): the render is "analytic to
//! 1e-4", read as 1e-4 relative. Every bound below is the measured worst case times a
//! factor of 2 to 5, the measurement in a comment next to it. Per pixel and channel:
//!
//! - lit side (N.L >= sin 0.5 deg): `|got - want| <= REL * max(|want|, floor)`, where the
//!   floor is [`FLOOR`] times the term's scale (E*kd for diffuse, E*ks for specular, the
//!   total's largest part for the sum). A term that tends to zero has an absolute error
//!   set by the normal's error times the term's slope, not by its value: the specular
//!   lobe far from the highlight and the diffuse term near the terminator. The floor is
//!   where that absolute error starts to dominate.
//! - terminator band (|N.L| < sin 0.5 deg): the facets' normals can put the terminator
//!   on the other side of a pixel; the diffuse term, near zero, is bounded absolutely by
//!   [`TERMINATOR_BOUND`] times E*kd.
//! - shadow side (N.L <= -sin 0.5 deg) and the ambient term everywhere: products of the
//!   inputs, to f32 rounding ([`ROUNDING`]); diffuse and specular exactly 0 in shadow.
//! - background: exactly the background color.
//!
//! Only pixels within one pixel of the silhouette (where a ray can meet a facet but not
//! the sphere) are left out; they are counted and bounded.

use glam::{DVec3, Vec3};
use whitted::camera::{Camera, Projection};
use whitted::film::{Film, FilmSpec};
use whitted::integrator::{Settings, render};
use whitted::scene::{Scene, SceneMaterial};
use whitted_geometry::{Accel, BvhQuality, shapes};
use whitted_shading::{Light, Material, Model, Reflectance, Rgb, Units};

const RES: u32 = 96;
const YMAG: f64 = 1.1;
/// The light's illuminance E and the ambient light Ia (grey).
const E: f64 = 1.5;
const IA: f64 = 0.3;

/// The claim: relative error at most 1e-4 on the lit side, above the floor. Measured
/// worst: 8.3e-5 on the diffuse term and the total, 9.5e-5 (Phong n = 20) and 8.2e-5
/// (Blinn n = 60) on the specular term.
const REL: f64 = 1e-4;
/// The floor of the relative error, as a share of the term's scale: half of it. Below,
/// the relative error of the diffuse term grows as the normal's error over N.L (it is
/// 7e-4 at 0.05 of the scale, 1.4e-4 at 0.3); the floor turns it into an absolute bound
/// of `REL * FLOOR` = 5e-5 of the scale, the normal's error of 3.6e-5 rad with margin.
const FLOOR: f64 = 0.5;
/// Absolute bound on the terminator band, as a share of the term's scale (E*kd for the
/// diffuse term). Measured: 3.6e-5.
const TERMINATOR_BOUND: f64 = 1e-4;
/// Relative bound where the value is only products of the inputs (the ambient term, the
/// shadow side): f32 rounding, one unit in the last place (2^-23). Measured: 4.0e-8.
const ROUNDING: f64 = 1.2e-7;

/// The test's material, in f64 for the closed form.
#[derive(Clone, Copy)]
struct Coefficients {
    ka: [f64; 3],
    kd: [f64; 3],
    ks: [f64; 3],
    n: f64,
    model: Model,
}

impl Coefficients {
    fn reflectance(&self) -> Reflectance {
        let rgb = |c: [f64; 3]| Rgb::new(c[0] as f32, c[1] as f32, c[2] as f32);
        Reflectance {
            ka: rgb(self.ka),
            kd: rgb(self.kd),
            ks: rgb(self.ks),
            shininess: self.n as f32,
            model: self.model,
            units: Units::Classic,
        }
    }
}

/// The three terms of the closed form at one point, per channel.
#[derive(Clone, Copy, Debug)]
struct Terms {
    ambient: [f64; 3],
    diffuse: [f64; 3],
    specular: [f64; 3],
}

impl Terms {
    fn total(&self) -> [f64; 3] {
        std::array::from_fn(|i| self.ambient[i] + self.diffuse[i] + self.specular[i])
    }
}

/// The notes' terms for one directional light (no falloff) of illuminance `e` and the
/// ambient light `ia`; `n`, `l`, `v` unit vectors away from the surface.
fn closed_form(k: &Coefficients, n: DVec3, l: DVec3, v: DVec3, e: f64, ia: f64) -> Terms {
    let n_dot_l = n.dot(l);
    let spec = if n_dot_l <= 0.0 {
        0.0
    } else {
        let cos = match k.model {
            Model::Phong => (2.0 * n_dot_l * n - l).dot(v),
            Model::Blinn => n.dot((l + v).normalize()),
        };
        cos.max(0.0).powf(k.n)
    };
    Terms {
        ambient: k.ka.map(|c| ia * c),
        diffuse: k.kd.map(|c| e * c * n_dot_l.max(0.0)),
        specular: k.ks.map(|c| e * c * spec),
    }
}

/// Where a pixel's center falls.
enum Region {
    /// Within one pixel of the silhouette: not compared.
    Silhouette,
    Background,
    /// On the sphere, with the true normal and N.L.
    Sphere {
        normal: DVec3,
        n_dot_l: f64,
    },
}

fn region(px: u32, py: u32, to_light: DVec3) -> Region {
    let pixel_size = 2.0 * YMAG / RES as f64;
    let x = ((px as f64 + 0.5) / RES as f64 * 2.0 - 1.0) * YMAG;
    let y = (1.0 - (py as f64 + 0.5) / RES as f64 * 2.0) * YMAG;
    let rho2 = x * x + y * y;
    if (rho2.sqrt() - 1.0).abs() < pixel_size {
        return Region::Silhouette;
    }
    if rho2 > 1.0 {
        return Region::Background;
    }
    let normal = DVec3::new(x, y, (1.0 - rho2).sqrt());
    Region::Sphere { normal, n_dot_l: normal.dot(to_light) }
}

fn sphere_scene(reflectance: Reflectance, light_dir: Vec3, inverted: bool) -> Scene {
    let material = Material { name: "analytic".into(), reflectance, kr: Rgb::BLACK, transmission: None };
    let camera = Camera::look_at(
        "ortho".into(),
        Vec3::new(0.0, 0.0, 5.0),
        Vec3::ZERO,
        Vec3::Y,
        Projection::Orthographic { ymag: YMAG as f32 },
    )
    .unwrap();
    Scene {
        name: "analytic sphere".into(),
        meshes: vec![shapes::uv_sphere(Vec3::ZERO, 1.0, 720, 360, inverted)],
        materials: vec![SceneMaterial::plain(material)],
        lights: vec![Light::directional(light_dir, Rgb::grey(E as f32))],
        light_names: vec!["sun".into()],
        cameras: vec![camera],
        ambient: Rgb::grey(IA as f32),
        background: Rgb::new(0.1, 0.2, 0.3),
        ..Scene::default()
    }
}

/// The light comes from the upper left front: L = normalize(-1, 1, 1.5).
fn to_light() -> DVec3 {
    DVec3::new(-1.0, 1.0, 1.5).normalize()
}

fn coefficients(model: Model, n: f64) -> Coefficients {
    Coefficients { ka: [0.2, 0.1, 0.05], kd: [0.6, 0.5, 0.4], ks: [0.4; 3], n, model }
}

/// The film of the sphere rendered at depth 0, one sample per pixel (at its center).
fn render_sphere(k: &Coefficients, inverted: bool) -> Film {
    let mut scene = sphere_scene(k.reflectance(), -to_light().as_vec3(), inverted);
    let accel = Accel::build(std::mem::take(&mut scene.meshes), BvhQuality::Medium);
    let spec = FilmSpec::new(RES, RES);
    render(&scene, &accel, &scene.cameras[0], &spec, &Settings::with_depth(0), &|_, _| {}).film
}

/// The worst errors seen by one comparison, for the report and the bounds' comments.
#[derive(Default)]
struct Worst {
    /// `|got - want| / max(|want|, floor)` on the lit side.
    lit_rel: f64,
    /// `|got - want| / scale` in the terminator band.
    terminator_abs: f64,
    /// `|got - want| / |want|` of the ambient term and on the shadow side.
    rounding_rel: f64,
    compared: usize,
    left_out: usize,
}

/// The diffuse or specular layer (or the total) against its closed form: `got` and
/// `want` per channel, `scale` the term's size per channel for the floor and the
/// terminator bound.
fn check_value(
    what: &str,
    (px, py): (u32, u32),
    n_dot_l: f64,
    got: Rgb,
    want: [f64; 3],
    scale: [f64; 3],
    worst: &mut Worst,
) {
    let got = [got.r as f64, got.g as f64, got.b as f64];
    let terminator = (0.5f64).to_radians().sin();
    for c in 0..3 {
        let err = (got[c] - want[c]).abs();
        if n_dot_l >= terminator {
            let rel = err / want[c].abs().max(FLOOR * scale[c]);
            worst.lit_rel = worst.lit_rel.max(rel);
            assert!(rel <= REL, "{what} pixel ({px}, {py}) lit, N.L = {n_dot_l:.4}: got {got:?}, closed form {want:?}");
        } else if n_dot_l > -terminator {
            let e = if scale[c] > 0.0 { err / scale[c] } else { err };
            worst.terminator_abs = worst.terminator_abs.max(e);
            assert!(
                e <= TERMINATOR_BOUND,
                "{what} pixel ({px}, {py}) at the terminator, N.L = {n_dot_l:.2e}: got {got:?}, closed form {want:?}"
            );
        } else if want[c] == 0.0 {
            assert_eq!(got[c], 0.0, "{what} pixel ({px}, {py}) in shadow: got {got:?}");
        } else {
            check_rounding(what, px, py, got[c], want[c], worst);
        }
    }
}

/// A value that is a product of the inputs, to f32 rounding.
fn check_rounding(what: &str, px: u32, py: u32, got: f64, want: f64, worst: &mut Worst) {
    let rel = (got - want).abs() / want.abs();
    worst.rounding_rel = worst.rounding_rel.max(rel);
    assert!(rel <= ROUNDING, "{what} pixel ({px}, {py}): got {got}, closed form {want}");
}

/// Every pixel of the film's `color` (when `layers` is false) or of its `ambient`,
/// `diffuse` and `specular` layers against the closed form.
fn check(k: &Coefficients, film: &Film, layers: bool) -> Worst {
    let to_light = to_light();
    let mut worst = Worst::default();
    let scale_d = k.kd.map(|c| E * c);
    let scale_s = k.ks.map(|c| E * c);
    for py in 0..RES {
        for px in 0..RES {
            let pixel = film.get(px, py);
            let (normal, n_dot_l) = match region(px, py, to_light) {
                Region::Silhouette => {
                    worst.left_out += 1;
                    continue;
                }
                Region::Background => {
                    assert_eq!(pixel.color, Rgb::new(0.1, 0.2, 0.3), "pixel ({px}, {py}) background");
                    worst.compared += 1;
                    continue;
                }
                Region::Sphere { normal, n_dot_l } => (normal, n_dot_l),
            };
            worst.compared += 1;
            let want = closed_form(k, normal, to_light, DVec3::Z, E, IA);
            if layers {
                let ambient = [pixel.ambient.r, pixel.ambient.g, pixel.ambient.b];
                for (got, want) in ambient.into_iter().zip(want.ambient) {
                    check_rounding("ambient", px, py, got as f64, want, &mut worst);
                }
                check_value("diffuse", (px, py), n_dot_l, pixel.diffuse, want.diffuse, scale_d, &mut worst);
                check_value("specular", (px, py), n_dot_l, pixel.specular, want.specular, scale_s, &mut worst);
            } else {
                let scale = std::array::from_fn(|c| want.ambient[c].max(scale_d[c]).max(want.specular[c]));
                check_value("color", (px, py), n_dot_l, pixel.color, want.total(), scale, &mut worst);
            }
        }
    }
    // The left-out ring around the silhouette: a few percent of the image.
    assert!(worst.left_out < (RES * RES / 15) as usize, "left out {} of {} pixels", worst.left_out, RES * RES);
    eprintln!(
        "{:?} n={} {}: lit relative {:.2e}, terminator {:.2e} of E*k, ambient and shadow relative {:.2e} over {} pixels ({} left out)",
        k.model,
        k.n,
        if layers { "layers" } else { "color" },
        worst.lit_rel,
        worst.terminator_abs,
        worst.rounding_rel,
        worst.compared,
        worst.left_out
    );
    worst
}

#[test]
fn phong_sphere_matches_closed_form() {
    let k = coefficients(Model::Phong, 20.0);
    check(&k, &render_sphere(&k, false), false);
}

#[test]
fn blinn_sphere_matches_closed_form() {
    let k = coefficients(Model::Blinn, 60.0);
    check(&k, &render_sphere(&k, false), false);
}

/// Winding that disagrees with the file's normals changes nothing: the normals decide
/// which side is out.
#[test]
fn inverted_winding_shades_by_the_normals() {
    let k = coefficients(Model::Phong, 20.0);
    check(&k, &render_sphere(&k, true), false);
}

/// The film's ambient, diffuse and specular layers each match their own term of the
/// closed form, not only their sum.
#[test]
fn layers_match_the_closed_form_term_by_term() {
    for k in [coefficients(Model::Phong, 20.0), coefficients(Model::Blinn, 60.0)] {
        check(&k, &render_sphere(&k, false), true);
    }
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
        units: Units::Classic,
    };
    let (mirror, wall) = (0.2f32, 0.6f32);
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
