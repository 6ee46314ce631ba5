//! A smooth dielectric interface: Snell's law, total internal reflection and the exact
//! Fresnel reflectance of unpolarised light (Born and Wolf, Principles of Optics, §1.5;
//! pbrt-v4's `FrDielectric` writes the same two amplitudes).
//!
//! With `cos_i` the cosine of the angle of incidence, `n1` the index of the medium the
//! ray is in and `n2` the other one's, Snell gives `sin_t = (n1 / n2) sin_i`; past the
//! critical angle (`sin_t >= 1`) all light is reflected. Otherwise
//!
//! ```text
//! r_s = (n1 cos_i - n2 cos_t) / (n1 cos_i + n2 cos_t)
//! r_p = (n2 cos_i - n1 cos_t) / (n2 cos_i + n1 cos_t)
//! F   = (r_s² + r_p²) / 2
//! ```
//!
//! is the reflected share, `1 - F` the transmitted one. Why the exact form and not
//! Schlick's `F0 + (1 - F0)(1 - cos)^5`: the transmitted direction needs `cos_t`
//! anyway, so the exact form costs a handful of multiplications more, and Schlick's is
//! off by up to 0.036 for glass (n 1.5): at 85° entering it and at 41.6°, just inside
//! the critical angle, leaving it: where the rims of a glass sphere are drawn, and 0.036
//! is most of the 0.04 a window reflects head on (the test `schlick_error_for_glass`
//! measures it). [`schlick`] is kept for that comparison.

use glam::Vec3;

/// What a ray meets at a dielectric interface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Refraction {
    /// The share of the light reflected: the Fresnel reflectance, 1 at total internal
    /// reflection.
    pub reflectance: f32,
    /// The refracted direction (unit), or `None` at total internal reflection.
    pub direction: Option<Vec3>,
}

/// The interface between the medium of index `n1` that the ray travels in and the one of
/// index `n2` beyond it, met by a ray whose unit direction back toward its origin is
/// `to_viewer`, at a point with unit normal `normal` on the viewer's side.
///
/// Defined for every finite input: grazing incidence (`cos_i = 0`) reflects everything,
/// `n1 = n2` passes the ray straight on with nothing reflected, and a normal that faces
/// away from the viewer through rounding counts as grazing.
pub fn refract(to_viewer: Vec3, normal: Vec3, n1: f32, n2: f32) -> Refraction {
    if n1 == n2 {
        return Refraction { reflectance: 0.0, direction: Some(-to_viewer) };
    }
    let cos_i = normal.dot(to_viewer).clamp(0.0, 1.0);
    let eta = n1 / n2;
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i);
    if sin2_t >= 1.0 {
        return Refraction { reflectance: 1.0, direction: None };
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let reflectance = fresnel(cos_i, cos_t, n1, n2);
    // Snell in vector form: the tangential part scaled by eta, the normal part cos_t.
    let direction = (-eta * to_viewer + (eta * cos_i - cos_t) * normal).normalize();
    Refraction { reflectance, direction: Some(direction) }
}

/// The exact Fresnel reflectance of unpolarised light for cosines `cos_i` and `cos_t`
/// (not both zero) of the angles of incidence and transmission, from index `n1` to `n2`.
pub fn fresnel(cos_i: f32, cos_t: f32, n1: f32, n2: f32) -> f32 {
    let r_s = (n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t);
    let r_p = (n2 * cos_i - n1 * cos_t) / (n2 * cos_i + n1 * cos_t);
    (0.5 * (r_s * r_s + r_p * r_p)).min(1.0)
}

/// Schlick's approximation of [`refract`]'s reflectance (Schlick 1994): `F0 + (1 -
/// F0)(1 - cos)^5` with `F0 = ((n1 - n2) / (n1 + n2))²` and `cos` the cosine on the
/// optically thinner side (the transmitted one when leaving a denser medium), 1 past
/// the critical angle. Not used to render (see the module doc).
pub fn schlick(cos_i: f32, n1: f32, n2: f32) -> f32 {
    let f0 = ((n1 - n2) / (n1 + n2)).powi(2);
    let cos = if n1 <= n2 {
        cos_i
    } else {
        let sin2_t = (n1 / n2).powi(2) * (1.0 - cos_i * cos_i);
        if sin2_t >= 1.0 {
            return 1.0;
        }
        (1.0 - sin2_t).sqrt()
    };
    f0 + (1.0 - f0) * (1.0 - cos).powi(5)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at_angle(degrees: f32) -> Vec3 {
        let a = degrees.to_radians();
        Vec3::new(a.sin(), a.cos(), 0.0)
    }

    fn close(got: f32, want: f32, tolerance: f32, what: &str) {
        assert!((got - want).abs() <= tolerance, "{what}: {got} against {want}");
    }

    /// At normal incidence both amplitudes are `(n1 - n2) / (n1 + n2)`: 0.04 for glass.
    #[test]
    fn normal_incidence_gives_the_textbook_four_percent() {
        let r = refract(Vec3::Y, Vec3::Y, 1.0, 1.5);
        close(r.reflectance, 0.04, 1e-7, "air to glass");
        assert_eq!(r.direction, Some(-Vec3::Y));
        close(refract(Vec3::Y, Vec3::Y, 1.5, 1.0).reflectance, 0.04, 1e-7, "glass to air");
    }

    /// Air to glass (n 1.5) at 45°, from the amplitudes written out in f64: sin_t =
    /// sin 45° / 1.5, F = (r_s² + r_p²) / 2 = 0.050240.
    #[test]
    fn forty_five_degrees_into_glass() {
        let (sin_i, n) = (std::f64::consts::FRAC_1_SQRT_2, 1.5f64);
        let cos_i = sin_i;
        let cos_t = (1.0 - (sin_i / n).powi(2)).sqrt();
        let rs = (cos_i - n * cos_t) / (cos_i + n * cos_t);
        let rp = (n * cos_i - cos_t) / (n * cos_i + cos_t);
        let want = 0.5 * (rs * rs + rp * rp);
        close(want as f32, 0.050240, 1e-6, "the f64 reference");
        let r = refract(at_angle(45.0), Vec3::Y, 1.0, 1.5);
        close(r.reflectance, want as f32, 2e-7, "F");
        // Snell: the refracted ray's sine is sin_i / n, on the far side, going down.
        let d = r.direction.unwrap();
        close(d.x, -(sin_i / n) as f32, 1e-7, "sin_t");
        close(d.y, -cos_t as f32, 1e-7, "cos_t");
        close(d.length(), 1.0, 1e-6, "unit");
    }

    /// At Brewster's angle (tan θ = n2/n1) the p amplitude vanishes: F = r_s² / 2, and
    /// the reflected and refracted rays are perpendicular.
    #[test]
    fn brewster_angle_reflects_only_s() {
        let theta = 1.5f32.atan().to_degrees();
        let r = refract(at_angle(theta), Vec3::Y, 1.0, 1.5);
        let reflected = crate::phong::reflect(at_angle(theta), Vec3::Y);
        close(reflected.dot(r.direction.unwrap()), 0.0, 1e-6, "perpendicular");
        // r_s = cos(θi + θt) / ... reduces to (1 - n²) / (1 + n²) at Brewster for n1 = 1.
        let rs = (1.0 - 2.25f32) / (1.0 + 2.25);
        close(r.reflectance, 0.5 * rs * rs, 1e-6, "F");
    }

    /// Inside glass past asin(1/1.5) = 41.81° everything is reflected; just below it the
    /// ray leaves grazing the surface.
    #[test]
    fn total_internal_reflection_past_the_critical_angle() {
        let critical = (1.0f32 / 1.5).asin().to_degrees();
        close(critical, 41.810_31, 1e-4, "critical angle");
        let past = refract(at_angle(critical + 0.01), Vec3::Y, 1.5, 1.0);
        assert_eq!(past, Refraction { reflectance: 1.0, direction: None });
        let below = refract(at_angle(critical - 0.5), Vec3::Y, 1.5, 1.0);
        let d = below.direction.unwrap();
        assert!(d.y < 0.0 && d.y > -0.2, "nearly grazing on the far side: {d}");
        assert!(below.reflectance > 0.3 && below.reflectance < 1.0, "{}", below.reflectance);
        // The reflectance rises to 1 continuously toward the critical angle.
        let near = refract(at_angle(critical - 0.001), Vec3::Y, 1.5, 1.0).reflectance;
        assert!(near > 0.9, "{near}");
    }

    /// The stability cases: grazing incidence, equal indices, a normal facing away, every
    /// angle both ways: finite, reflectance in [0, 1], unit directions on the far side.
    #[test]
    fn defined_at_grazing_at_equal_indices_and_everywhere() {
        assert_eq!(refract(Vec3::X, Vec3::Y, 1.0, 1.5).reflectance, 1.0);
        assert_eq!(refract(Vec3::X, Vec3::Y, 1.5, 1.0).reflectance, 1.0);
        let same = refract(Vec3::X, Vec3::Y, 1.33, 1.33);
        assert_eq!(same, Refraction { reflectance: 0.0, direction: Some(-Vec3::X) });
        let away = refract(Vec3::new(0.6, -0.8, 0.0), Vec3::Y, 1.0, 1.5);
        assert!(away.reflectance == 1.0 && away.reflectance.is_finite());
        for (n1, n2) in [(1.0, 1.5), (1.5, 1.0), (1.0, 1.0 + 1e-6), (1.0, 4.0), (2.4, 1.0)] {
            for tenth in 0..=900 {
                let r = refract(at_angle(tenth as f32 / 10.0), Vec3::Y, n1, n2);
                assert!((0.0..=1.0).contains(&r.reflectance), "{n1}->{n2} at {tenth}: {r:?}");
                if let Some(d) = r.direction {
                    assert!(d.is_finite() && (d.length() - 1.0).abs() < 1e-5 && d.y < 0.0, "{r:?}");
                }
            }
        }
    }

    /// Schlick's form against the exact one for glass, every tenth of a degree: off by
    /// 0.0357 at most both ways (f64 by hand: 0.035692 at 85.0° entering, 0.035667 at
    /// 41.6° leaving), the reason whitted uses the exact formula.
    #[test]
    fn schlick_error_for_glass() {
        let worst = |n1: f32, n2: f32| {
            (0..900)
                .map(|tenth| {
                    let v = at_angle(tenth as f32 / 10.0);
                    (refract(v, Vec3::Y, n1, n2).reflectance - schlick(v.y, n1, n2)).abs()
                })
                .fold(0.0f32, f32::max)
        };
        let (entering, leaving) = (worst(1.0, 1.5), worst(1.5, 1.0));
        close(entering, 0.035692, 2e-6, "entering");
        close(leaving, 0.035667, 2e-6, "leaving");
    }
}
