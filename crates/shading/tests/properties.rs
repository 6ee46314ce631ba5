//! Property tests of the shading invariants over random finite inputs: the dielectric
//! interface against Fresnel's and Snell's laws written out independently, the Phong and
//! Blinn-Phong terms against spherical trigonometry, local illumination under a uniform
//! scaling of the scene, finite values from extreme lights, and color arithmetic.
//!
//! References are evaluated in f64 on the f32 values the functions receive (vectors
//! rounded to f32 are the inputs, not an error of the function), from other formulas than
//! the code's: Fresnel's reflectances in their angle form and the transmitted share from
//! the transmission amplitudes, angles between vectors by `atan2` of cross and dot,
//! mirror and half vectors by the cosine rule on polar angles. Tolerances are in units of
//! `f32::EPSILON` (`EPS`), times the conditioning of the quantity where it has one, each
//! with the worst value measured beside it (over 2e6 random cases unless said).
//! Superposition of lights is `lights_add` in src/local.rs.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use glam::{DVec3, Vec3};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use whitted_shading::dielectric::refract;
use whitted_shading::phong::{blinn_specular, diffuse, phong_specular};
use whitted_shading::{
    Emitter, Falloff, Light, LightSample, LocalTerms, MAX_TERM, Model, PHOTOMETRIC, Reflectance, Rgb, SurfacePoint,
    Units, Unoccluded, Visibility, light_contribution, local_illumination,
};

const EPS: f64 = f32::EPSILON as f64;

fn d(v: Vec3) -> DVec3 {
    v.as_dvec3()
}

fn unit_vector() -> impl Strategy<Value = DVec3> {
    (-1.0f64..1.0, 0.0f64..TAU).prop_map(|(z, phi)| {
        let r = (1.0 - z * z).sqrt();
        DVec3::new(r * phi.cos(), r * phi.sin(), z)
    })
}

/// 10^e for `e` uniform in `lo..hi`.
fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo..hi).prop_map(|e| 10f64.powf(e))
}

/// The direction at polar angle `theta` and azimuth `phi` about the unit `normal`.
fn polar(normal: DVec3, theta: f64, phi: f64) -> DVec3 {
    let (e1, e2) = normal.any_orthonormal_pair();
    theta.sin() * (phi.cos() * e1 + phi.sin() * e2) + theta.cos() * normal
}

// ---- The dielectric interface ----

/// Fresnel's equations in their angle form (Born and Wolf, Principles of Optics, 1.5
/// (21a), (21b)): the s and p reflectances sin²(θi − θt) / sin²(θi + θt) and
/// tan²(θi − θt) / tan²(θi + θt), averaged for unpolarised light.
fn fresnel_from_angles(theta_i: f64, theta_t: f64) -> f64 {
    let (minus, plus) = (theta_i - theta_t, theta_i + theta_t);
    0.5 * ((minus.sin() / plus.sin()).powi(2) + (minus.tan() / plus.tan()).powi(2))
}

/// The transmitted share from the transmission amplitudes (Born and Wolf 1.5 (20)):
/// `n2 cos_t / (n1 cos_i) (t_s² + t_p²) / 2`.
fn transmittance(cos_i: f64, cos_t: f64, n1: f64, n2: f64) -> f64 {
    let ts = 2.0 * n1 * cos_i / (n1 * cos_i + n2 * cos_t);
    let tp = 2.0 * n1 * cos_i / (n2 * cos_i + n1 * cos_t);
    n2 * cos_t / (n1 * cos_i) * 0.5 * (ts * ts + tp * tp)
}

/// An index of refraction (an f32 value): glass-like 1 to 2.5, or anything from 0.2 to 5.
fn index() -> impl Strategy<Value = f64> {
    prop_oneof![1.0f64..2.5, log_uniform(-0.7, 0.7)].prop_map(|n| f64::from(n as f32))
}

prop_compose! {
    /// Indices `n1` (the ray's side) and `n2` and an angle of incidence: uniform, within
    /// 1e-6 to 1 of normal or grazing incidence, or, past a critical angle, within 1e-7
    /// to 0.1 of it on either side.
    fn interface()(n1 in index(), n2 in index())(
        n1 in Just(n1),
        n2 in Just(n2),
        theta in prop_oneof![
            0.0f64..FRAC_PI_2,
            log_uniform(-6.0, 0.0),
            log_uniform(-6.0, 0.0).prop_map(|e| FRAC_PI_2 - e),
        ],
        off in log_uniform(-7.0, -1.0),
        below in any::<bool>(),
        near in any::<bool>(),
    ) -> (f64, f64, f64) {
        let theta = if near && n1 > n2 {
            let critical = (n2 / n1).asin();
            (if below { critical - off } else { critical + off }).clamp(0.0, FRAC_PI_2)
        } else {
            theta
        };
        (n1, n2, theta)
    }
}

/// One ray meeting an interface: the f32 inputs and the exact angles they make.
struct Meeting {
    normal: Vec3,
    to_viewer: Vec3,
    n1: f32,
    n2: f32,
    cos_i: f64,
    sin_i: f64,
    /// `(n1 / n2) sin_i`, above 1 past the critical angle.
    sin_t: f64,
}

impl Meeting {
    fn new(normal: DVec3, toward: DVec3, (n1, n2, theta): (f64, f64, f64)) -> Self {
        let tangent = (toward - toward.dot(normal) * normal).normalize_or(normal.any_orthonormal_vector());
        let (n, v) = (normal.as_vec3(), (theta.cos() * normal + theta.sin() * tangent).as_vec3());
        // The angle between the f32 vectors, which is what the function is given.
        let (nn, vn) = (d(n).normalize(), d(v).normalize());
        let (cos_i, sin_i) = (nn.dot(vn), nn.cross(vn).length());
        Self { normal: n, to_viewer: v, n1: n1 as f32, n2: n2 as f32, cos_i, sin_i, sin_t: n1 / n2 * sin_i }
    }

    fn eta(&self) -> f64 {
        f64::from(self.n1) / f64::from(self.n2)
    }

    fn cos_t(&self) -> f64 {
        ((1.0 - self.sin_t) * (1.0 + self.sin_t)).sqrt()
    }

    /// The conditioning of the refracted cosine: `sin²θt = η² (1 − cos²θi)` loses
    /// `η²` EPS (the code forms `1 − cos²` in f32), and `cos_t` that over `cos_t`.
    fn conditioning(&self) -> f64 {
        (1.0 + self.eta() * self.eta()) / self.cos_t()
    }
}

fn check_reflectance(m: Meeting) -> Result<(), TestCaseError> {
    let r = refract(m.to_viewer, m.normal, m.n1, m.n2);
    prop_assert!((0.0..=1.0).contains(&r.reflectance), "{:?}", r);
    if m.sin_t >= 1.0 || m.n1 == m.n2 || m.sin_i <= 1e-3 {
        return Ok(());
    }
    let (cos_i, cos_t) = (m.cos_i, m.cos_t());
    let f = f64::from(r.reflectance);
    let tolerance = 100.0 * EPS * m.conditioning() / cos_i;
    let angles = fresnel_from_angles(m.sin_i.atan2(cos_i), m.sin_t.atan2(cos_t));
    prop_assert!((f - angles).abs() <= tolerance, "F {} against {} from the angles", f, angles);
    let transmitted = transmittance(cos_i, cos_t, f64::from(m.n1), f64::from(m.n2));
    prop_assert!((f + transmitted - 1.0).abs() <= tolerance, "F {} + T {} != 1", f, transmitted);
    Ok(())
}

fn check_refracted_direction(m: Meeting) -> Result<(), TestCaseError> {
    let r = refract(m.to_viewer, m.normal, m.n1, m.n2);
    let margin = 8.0 * EPS * (1.0 + m.eta() * m.eta());
    let sin2_t = m.sin_t * m.sin_t;
    if sin2_t >= 1.0 + margin {
        prop_assert_eq!((r.reflectance, r.direction), (1.0, None), "past the critical angle");
        return Ok(());
    }
    prop_assume!(sin2_t <= 1.0 - margin);
    let Some(t) = r.direction else {
        return Err(TestCaseError::fail(format!("total internal reflection before the critical angle: {r:?}")));
    };
    let (t, n, v) = (d(t), d(m.normal), d(m.to_viewer));
    prop_assert!((t.length() - 1.0).abs() <= 4.0 * EPS, "|t| = {}", t.length());
    prop_assert!(t.dot(n) < 0.0, "{} does not pass the surface", t);
    if m.sin_i > 0.0 {
        let out_of_plane = t.dot(n.cross(v).normalize()).abs();
        prop_assert!(out_of_plane <= 4.0 * EPS / m.sin_i, "{} out of the plane of incidence", out_of_plane);
    }
    // Snell: n1 sin θi = n2 sin θt, the sines from the f32 vectors.
    let (n1, n2) = (f64::from(m.n1), f64::from(m.n2));
    let sin_out = t.cross(n).length() / (t.length() * n.length());
    let snell = (n2 * sin_out - n1 * m.sin_i).abs();
    prop_assert!(
        snell <= 4.0 * n2 * EPS * m.conditioning(),
        "n1 sin_i {} against n2 sin_t {}",
        n1 * m.sin_i,
        n2 * sin_out
    );
    Ok(())
}

fn check_reversal(m: Meeting) -> Result<(), TestCaseError> {
    prop_assume!(m.sin_t < 1.0 && m.cos_i > 0.01 && m.cos_t() > 0.01);
    let r = refract(m.to_viewer, m.normal, m.n1, m.n2);
    let Some(t) = r.direction else {
        return Err(TestCaseError::fail("total internal reflection before the critical angle"));
    };
    // The refracted ray sent back: its viewer is along t, the normal on its side -n.
    let back = refract(t, -m.normal, m.n2, m.n1);
    let k = 1.0 + m.eta() * m.eta() + 1.0 / (m.eta() * m.eta());
    let Some(b) = back.direction else {
        return Err(TestCaseError::fail(format!("the way back is reflected: {back:?}")));
    };
    let off = (d(b) - d(m.to_viewer)).length();
    prop_assert!(off <= 8.0 * EPS * k / m.cos_i, "back along {} instead of {}", b, m.to_viewer);
    let (f, f_back) = (f64::from(r.reflectance), f64::from(back.reflectance));
    prop_assert!((f - f_back).abs() <= 64.0 * EPS * k / m.cos_i.min(m.cos_t()), "F {} one way, {} back", f, f_back);
    Ok(())
}

proptest! {
    // Two in five cases of the way back are outside its cosines' range.
    #![proptest_config(ProptestConfig { max_global_rejects: 4096, ..ProptestConfig::with_cases(512) })]

    /// The reflectance lies in [0, 1] for every input, and below the critical angle it is
    /// Fresnel's from the angle form, and one minus the share the transmission amplitudes
    /// carry through (R + T = 1), within 100 EPS (1 + η²) / (cos θi cos θt), η = n1 / n2
    /// (measured 30.7 of the unit; the f32 `1 − cos²θi` loses η² EPS, the cosine of
    /// refraction that over cos θt, and F moves with it as 1 / cos θi). Angles above 1e-3.
    #[test]
    fn reflectance_is_fresnels_and_what_is_not_reflected_is_transmitted(
        normal in unit_vector(), toward in unit_vector(), interface in interface(),
    ) {
        check_reflectance(Meeting::new(normal, toward, interface))?;
    }

    /// Total internal reflection exactly past the critical angle (everything reflected, no
    /// direction), refraction before it, except within 8 EPS (1 + η²) of sin²θt = 1
    /// (measured: the decision differs from the exact one only within 2.0 of that unit).
    /// The refracted direction is unit within 4 EPS (measured 1.4), passes the surface,
    /// lies in the plane of incidence within 4 EPS / sin θi (measured 0.86) and obeys
    /// Snell, n1 sin θi = n2 sin θt, within 4 n2 EPS (1 + η²) / cos θt (measured 0.80).
    #[test]
    fn refraction_obeys_snell_and_reflects_totally_exactly_past_the_critical_angle(
        normal in unit_vector(), toward in unit_vector(), interface in interface(),
    ) {
        check_refracted_direction(Meeting::new(normal, toward, interface))?;
    }

    /// Reversibility and reciprocity: the refracted ray sent back through the interface
    /// (from n2 into n1, against the other side's normal) leaves along the incident
    /// direction within 8 EPS k / cos θi (measured 1.8), k = 1 + η² + 1/η², and meets
    /// the same reflectance within 64 EPS k / min(cos θi, cos θt) (measured 19.0). Both
    /// cosines above 0.01.
    #[test]
    fn a_refracted_ray_sent_back_returns_with_the_same_reflectance(
        normal in unit_vector(), toward in unit_vector(), interface in interface(),
    ) {
        check_reversal(Meeting::new(normal, toward, interface))?;
    }

    /// At normal incidence the reflectance is ((n1 − n2) / (n1 + n2))² and the ray goes
    /// straight on. Along an axis (a normal of exactly unit length) within 8 EPS of it
    /// (measured 2.9) and exactly along −n; along any f32 unit normal, whose length is 1
    /// only to rounding (so the code sees an angle of up to some 1e-4), within
    /// 8 EPS (1 + η²) absolute (measured 2.1) and within 4 EPS (1 + η) of −n (measured 1.4).
    #[test]
    fn normal_incidence_reflects_the_squared_index_contrast(
        normal in unit_vector(), axis in 0usize..6, n1 in index(), n2 in index(),
    ) {
        let want = ((n1 - n2) / (n1 + n2)).powi(2);
        let eta = n1 / n2;
        let n = [Vec3::X, Vec3::Y, Vec3::Z, -Vec3::X, -Vec3::Y, -Vec3::Z][axis];
        let r = refract(n, n, n1 as f32, n2 as f32);
        prop_assert!((f64::from(r.reflectance) - want).abs() <= 8.0 * EPS * want, "{} against {}", r.reflectance, want);
        prop_assert_eq!(r.direction, Some(-n));
        let n = normal.as_vec3();
        let r = refract(n, n, n1 as f32, n2 as f32);
        let error = (f64::from(r.reflectance) - want).abs();
        prop_assert!(error <= 8.0 * EPS * (1.0 + eta * eta), "{} against {}", r.reflectance, want);
        let off = r.direction.map(|t| (d(t) + d(n)).length());
        prop_assert!(off.is_some_and(|off| off <= 4.0 * EPS * (1.0 + eta)), "{:?}", r);
    }
}

// ---- Phong and Blinn-Phong ----

/// `max(c, 0)^n` as the lobe is defined: 0 at and below the horizon for every `n`, 1 at
/// and above `c = 1` (and everywhere above the horizon for `n = 0`). Non-decreasing in `c`.
fn lobe(c: f64, n: f64) -> f64 {
    if c <= 0.0 {
        0.0
    } else if c >= 1.0 || n == 0.0 {
        1.0
    } else {
        c.powf(n)
    }
}

/// True when `got` is the lobe of a cosine within `delta` of the exact `c`, to the f32
/// `powf`'s rounding (4 EPS relative, and the smallest normal f32 absolute).
fn lobe_within(got: f64, c: f64, n: f64, delta: f64) -> bool {
    let tiny = f64::from(f32::MIN_POSITIVE);
    let (lo, hi) = (lobe(c - delta, n) * (1.0 - 4.0 * EPS), lobe(c + delta, n) * (1.0 + 4.0 * EPS));
    lo - tiny <= got && got <= hi + tiny
}

/// A Phong exponent: 0, 1, below 1, or 1 to 1e4.
fn shininess() -> impl Strategy<Value = f64> {
    prop_oneof![Just(0.0), Just(1.0), 0.0f64..1.0, log_uniform(0.0, 4.0)].prop_map(|n| f64::from(n as f32))
}

/// A polar angle from a normal: uniform over the sphere's range, or within 1e-7 to 1 of
/// the horizon on either side.
fn polar_angle() -> impl Strategy<Value = f64> {
    prop_oneof![
        0.0f64..PI,
        log_uniform(-7.0, 0.0).prop_map(|e| FRAC_PI_2 + e),
        log_uniform(-7.0, 0.0).prop_map(|e| FRAC_PI_2 - e),
    ]
}

fn check_lobes(normal: DVec3, (tl, pl): (f64, f64), (tv, pv): (f64, f64), shininess: f64) -> Result<(), TestCaseError> {
    let (n, l, v) = (normal.as_vec3(), polar(normal, tl, pl).as_vec3(), polar(normal, tv, pv).as_vec3());
    let exponent = shininess as f32;
    let (got_d, got_p, got_b) =
        (diffuse(n, l) as f64, phong_specular(n, l, v, exponent) as f64, blinn_specular(n, l, v, exponent) as f64);
    prop_assert!((0.0..=1.0 + 4.0 * EPS).contains(&got_d), "diffuse {}", got_d);
    for got in [got_p, got_b] {
        prop_assert!(got.is_finite() && (0.0..=1.0).contains(&got), "specular {}", got);
    }
    // Spherical trigonometry about N: the mirror of L has azimuth φl + π.
    let (cos_l, cos_v, cos_az) = (tl.cos(), tv.cos(), (pl - pv).cos());
    let cos_lv = cos_l * cos_v + tl.sin() * tv.sin() * cos_az;
    let cos_rv = cos_l * cos_v - tl.sin() * tv.sin() * cos_az;
    let sum = (2.0 + 2.0 * cos_lv).max(0.0).sqrt();
    if cos_l < -1e-5 {
        prop_assert_eq!((got_d, got_p, got_b), (0.0, 0.0, 0.0), "the light is below the surface");
        return Ok(());
    }
    // Within rounding of the horizon either answer is right.
    prop_assume!(cos_l > 1e-5);
    prop_assert!((got_d - cos_l).abs() <= 4.0 * EPS, "diffuse {} against {}", got_d, cos_l);
    prop_assert!(lobe_within(got_p, cos_rv, shininess, 8.0 * EPS), "Phong {} against {}^{}", got_p, cos_rv, shininess);
    if sum > 0.0 {
        let cos_nh = (cos_l + cos_v) / sum;
        let delta = 4.0 * EPS * (1.0 + 2.0 / sum);
        prop_assert!(lobe_within(got_b, cos_nh, shininess, delta), "Blinn {} against {}^{}", got_b, cos_nh, shininess);
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// For any unit N, L, V and exponent n in [0, 1e4]: Lambert's term is max(N.L, 0)
    /// within 4 EPS (measured 1.3; it may pass 1 by that); both specular terms are finite
    /// and in [0, 1]; all three are exactly 0 when L is below the surface (beyond 1e-5 in
    /// cosine). Above it, Phong's term is max(R.V, 0)^n for a cosine within 8 EPS of the
    /// exact R.V (measured 2.9 at n = 1; the check fails at 2 EPS), Blinn's max(N.H, 0)^n
    /// for a cosine within 4 EPS (1 + 2 / |L + V|) of N.H (measured 0.88 of that unit;
    /// H is ill-conditioned where L nears -V), the exact cosines from the polar angles.
    #[test]
    fn phong_and_blinn_terms_are_their_lobes_and_zero_below_the_surface(
        normal in unit_vector(),
        light in (polar_angle(), 0.0f64..TAU),
        viewer in (polar_angle(), 0.0f64..TAU),
        shininess in shininess(),
    ) {
        check_lobes(normal, light, viewer, shininess)?;
    }
}

// ---- Local illumination ----

fn rgb(c: [f64; 3]) -> Rgb {
    Rgb::new(c[0] as f32, c[1] as f32, c[2] as f32)
}

/// A light as drawn: kind (0 point, 1 spot, 2 directional), direction from the surface,
/// distance, its ambient, diffuse and specular colors, intensity, KHR range in distances
/// (or inverse-square falloff without one), photometric or not, and for a spot light an
/// aim off the point and a cone width.
#[derive(Clone, Copy, Debug)]
struct LightSpec {
    kind: u8,
    dir: DVec3,
    distance: f64,
    colors: [[f64; 3]; 3],
    intensity: f64,
    range: Option<f64>,
    photometric: bool,
    aim: DVec3,
    cone: f64,
}

fn light_spec(kinds: &'static [u8], distance: (f64, f64), intensity: (f64, f64)) -> impl Strategy<Value = LightSpec> {
    (
        proptest::sample::select(kinds),
        unit_vector(),
        log_uniform(distance.0, distance.1),
        proptest::array::uniform3(proptest::array::uniform3(0.0f64..1.0)),
        log_uniform(intensity.0, intensity.1),
        proptest::option::of(log_uniform(0.3, 2.0)),
        any::<bool>(),
        unit_vector(),
        0.0f64..1.0,
    )
        .prop_map(|(kind, dir, distance, colors, intensity, range, photometric, aim, cone)| LightSpec {
            kind,
            dir,
            distance,
            colors,
            intensity,
            range,
            photometric,
            aim,
            cone,
        })
}

impl LightSpec {
    /// The light around `point`, with positions and ranges times `scale` and the colors
    /// of point and spot lights times `scale²`.
    fn light(&self, point: Vec3, scale: f32) -> Light {
        let distance = self.distance as f32;
        let position = (point + self.dir.as_vec3() * distance) * scale;
        let range = self.range.map(|r| distance * r as f32 * scale);
        let intensity = if self.kind == 2 { self.intensity as f32 } else { self.intensity as f32 * scale * scale };
        let emitter = match self.kind {
            0 => Emitter::Point { position, range },
            1 => {
                // Aimed near the point: the point inside the cone or near its edge.
                let (inner, outer) = (0.2 + self.cone as f32, 0.4 + 1.5 * self.cone as f32);
                let direction = (-self.dir + 0.5 * self.aim).as_vec3().normalize();
                Emitter::Spot { position, direction, cos_inner: inner.cos(), cos_outer: outer.cos(), range }
            }
            _ => Emitter::Directional { direction: -self.dir.as_vec3() },
        };
        Light {
            emitter,
            ambient: rgb(self.colors[0]) * intensity,
            diffuse: rgb(self.colors[1]) * intensity,
            specular: rgb(self.colors[2]) * intensity,
            watts_per_unit: if self.photometric { PHOTOMETRIC } else { 1.0 },
            falloff: if range.is_some() { Falloff::Khr } else { Falloff::InverseSquare },
            cone: Default::default(),
        }
    }
}

fn reflectance(k: [[f64; 3]; 3], shininess: f64, blinn: bool, units: u8) -> Reflectance {
    Reflectance {
        ka: rgb(k[0]),
        kd: rgb(k[1]),
        ks: rgb(k[2]),
        shininess: shininess as f32,
        model: if blinn { Model::Blinn } else { Model::Phong },
        units: [Units::Classic, Units::Viewer, Units::Normalised][units as usize % 3],
    }
}

prop_compose! {
    fn material()(
        k in proptest::array::uniform3(proptest::array::uniform3(0.0f64..1.0)),
        shininess in shininess(),
        blinn in any::<bool>(),
        units in 0u8..3,
    ) -> Reflectance {
        reflectance(k, shininess, blinn, units)
    }
}

/// The nine term values: ambient, diffuse, specular, each r, g, b.
fn values(t: &LocalTerms) -> [f32; 9] {
    let [a, b, c] = [t.ambient, t.diffuse, t.specular].map(Rgb::to_array);
    [a[0], a[1], a[2], b[0], b[1], b[2], c[0], c[1], c[2]]
}

/// The terms at `point` (facing `normal`, seen from `view`'s side) under `specs`, and
/// under the scene scaled by `scale`.
fn shaded_at_scales(
    point: Vec3,
    normal: DVec3,
    view: DVec3,
    material: &Reflectance,
    specs: &[LightSpec],
    scale: f32,
) -> ([f32; 9], [f32; 9]) {
    let to_viewer = (view + normal * (view.dot(normal).abs() + 0.01)).normalize().as_vec3();
    let surface = SurfacePoint { position: point, normal: normal.as_vec3(), to_viewer };
    let shade = |surface: &SurfacePoint, scale: f32| {
        let lights: Vec<Light> = specs.iter().map(|s| s.light(point, scale)).collect();
        values(&local_illumination(surface, material, &lights, Rgb::grey(0.1), &mut Unoccluded))
    };
    (shade(&surface, 1.0), shade(&SurfacePoint { position: point * scale, ..surface }, scale))
}

/// Counts the shadow rays asked for, by light.
struct Asked(Vec<usize>);

impl Visibility for Asked {
    fn light_share(&mut self, light_idx: usize, _: &LightSample) -> Rgb {
        self.0.push(light_idx);
        Rgb::WHITE
    }
}

fn check_finite(
    point: DVec3,
    normal: DVec3,
    view: DVec3,
    material: &Reflectance,
    specs: &[LightSpec],
) -> Result<(), TestCaseError> {
    let (p, n) = (point.as_vec3(), normal.as_vec3());
    let to_viewer = (view + normal * (view.dot(normal).abs() + 0.01)).normalize().as_vec3();
    let surface = SurfacePoint { position: p, normal: n, to_viewer };
    let lights: Vec<Light> = specs.iter().map(|s| s.light(p, 1.0)).collect();
    let mut asked = Asked(Vec::new());
    let total = local_illumination(&surface, material, &lights, Rgb::grey(0.1), &mut asked);
    for value in values(&total) {
        prop_assert!(value.is_finite() && (0.0..=lights.len() as f32 * MAX_TERM + 1.0).contains(&value), "{:?}", total);
    }
    prop_assert!(total.total().is_finite(), "{:?}", total);
    for (i, light) in lights.iter().enumerate() {
        let one = light_contribution(&surface, material, i, light, &mut Unoccluded);
        for value in values(&one) {
            prop_assert!(value.is_finite() && (0.0..=MAX_TERM).contains(&value), "light {}: {:?}", i, one);
        }
        // Clearly below the surface (the f32 vector to it, in f64): nothing but ambient,
        // and no shadow ray.
        let to_light = match light.position() {
            Some(position) => d(position) - d(p),
            None => -d(light_direction(light)),
        };
        if to_light.normalize_or_zero().dot(d(n)) < -1e-4 {
            prop_assert_eq!((one.diffuse, one.specular), (Rgb::BLACK, Rgb::BLACK), "light {} is below", i);
            prop_assert!(!asked.0.contains(&i), "a shadow ray was cast toward light {} below the surface", i);
        }
    }
    Ok(())
}

/// The direction a light's rays travel, for a directional light.
fn light_direction(light: &Light) -> Vec3 {
    match light.emitter {
        Emitter::Directional { direction } => direction,
        _ => Vec3::ZERO,
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// Scaling the scene by 2^k (the point, light positions and ranges) and the point and
    /// spot lights' colors by 4^k leaves every term the same to the bit, for point, spot
    /// and directional lights, KHR and inverse-square falloff, every unit system and
    /// exponent: every product scales exactly, and 1/d² undoes 4^k (measured: 2e5 of 2e5
    /// equal).
    #[test]
    fn scaling_the_scene_by_a_power_of_two_and_intensities_by_its_square_changes_nothing(
        point in proptest::array::uniform3(-10.0f64..10.0),
        normal in unit_vector(),
        view in unit_vector(),
        material in material(),
        specs in prop::collection::vec(light_spec(&[0, 1, 2], (-2.0, 2.0), (-2.0, 3.0)), 1..4),
        k in -30i32..30,
    ) {
        let point = DVec3::from_array(point).as_vec3();
        let (base, scaled) = shaded_at_scales(point, normal, view, &material, &specs, 2f32.powi(k));
        prop_assert_eq!(base, scaled);
    }

    /// Scaling by any s from 1e-3 to 1e3 (intensities by s²) changes each term by at most
    /// 16 EPS (1 + n) of the largest term (measured 4.2 over 2e5), with point and
    /// directional lights 0.1 to 100 from a point within 1.7 of the origin and exponents n
    /// from 1 to 100: only the f32 rounding of the scaled positions differs. (Near the
    /// edges of spot cones, of lobes with n below 1 and of the horizon, that rounding can
    /// make any difference.)
    #[test]
    fn scaling_the_scene_and_intensities_by_its_square_changes_only_rounding(
        point in proptest::array::uniform3(-1.0f64..1.0),
        normal in unit_vector(),
        view in unit_vector(),
        (k, shininess, blinn, units) in
            (proptest::array::uniform3(proptest::array::uniform3(0.0f64..1.0)), 1.0f64..100.0, any::<bool>(), 0u8..3),
        specs in prop::collection::vec(light_spec(&[0, 2], (-1.0, 2.0), (-2.0, 3.0)), 1..4),
        scale in log_uniform(-3.0, 3.0),
    ) {
        let material = reflectance(k, shininess, blinn, units);
        let point = DVec3::from_array(point).as_vec3();
        let (base, scaled) = shaded_at_scales(point, normal, view, &material, &specs, scale as f32);
        let largest = base.iter().fold(0.0f32, |m, x| m.max(x.abs())) as f64;
        let tolerance = 16.0 * EPS * (1.0 + f64::from(material.shininess)) * largest;
        for (a, b) in base.iter().zip(scaled) {
            prop_assert!((f64::from(*a) - f64::from(b)).abs() <= tolerance, "{:?} against {:?}", base, scaled);
        }
    }

    /// Finite in, finite out: intensities from 1e-30 to 1e30 at distances from 1e-20 to
    /// 1e20, points up to 1e6 from the origin, any normal, material, model and units give
    /// finite, non-negative terms, each light's at most `MAX_TERM`; a light below the
    /// surface (1e-4 in cosine) gives no diffuse or specular term and no shadow ray.
    #[test]
    fn extreme_lights_give_finite_terms_and_lights_below_give_nothing(
        point in (unit_vector(), log_uniform(-3.0, 6.0)).prop_map(|(dir, r)| dir * r),
        normal in unit_vector(),
        view in unit_vector(),
        material in material(),
        specs in prop::collection::vec(light_spec(&[0, 1, 2], (-20.0, 20.0), (-30.0, 30.0)), 1..4),
    ) {
        check_finite(point, normal, view, &material, &specs)?;
    }
}

// ---- Colors ----

fn color() -> impl Strategy<Value = Rgb> {
    proptest::array::uniform3(prop_oneof![-1e3f32..1e3, -1e30f32..1e30]).prop_map(Rgb::from_array)
}

proptest! {
    /// Color sums and products commute to the bit, a scalar multiplies from either side,
    /// black adds nothing, white multiplies by one, and the product is channel by channel.
    #[test]
    fn color_arithmetic_is_component_wise_and_commutes(a in color(), b in color(), s in -1e3f32..1e3) {
        prop_assert_eq!(a + b, b + a);
        prop_assert_eq!(a * b, b * a);
        prop_assert_eq!(a * s, s * a);
        prop_assert_eq!(a + Rgb::BLACK, a);
        prop_assert_eq!(a * Rgb::WHITE, a);
        prop_assert_eq!((a * b).to_array(), [a.r * b.r, a.g * b.g, a.b * b.b]);
    }
}
