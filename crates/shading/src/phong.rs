//! The pure terms of the Phong and Blinn-Phong models, on unit vectors pointing away
//! from the surface. The notes' letters: `n` the shading normal, `l` toward the light,
//! `v` toward the viewer, `r` the mirror direction of `l`, `h` the half vector.

use glam::Vec3;

use crate::Model;

/// Lambert's cosine `max(N.L, 0)`.
pub fn diffuse(n: Vec3, l: Vec3) -> f32 {
    n.dot(l).max(0.0)
}

/// `reflect(-l, n) = 2 (n.l) n - l`: the direction a mirror sends light arriving from `l`.
pub fn reflect(l: Vec3, n: Vec3) -> Vec3 {
    2.0 * n.dot(l) * n - l
}

/// `max(cos, 0)^shininess`, the lobe shared by both models, defined everywhere:
/// - `cos <= 0` (and NaN) gives 0 for every exponent, n = 0 included, so the lobe is
///   continuous where it meets the horizon and `pow` never sees a negative base or 0^0;
/// - `cos` above 1 (rounding in a dot product of unit vectors) counts as 1, so a large
///   exponent cannot turn a rounding error into extra energy;
/// - `shininess = inf` (a perfect mirror's highlight) is 1 at `cos = 1` and 0 elsewhere.
pub fn lobe(cos: f32, shininess: f32) -> f32 {
    if cos.is_nan() || cos <= 0.0 {
        return 0.0;
    }
    if cos >= 1.0 {
        return 1.0;
    }
    if shininess == 0.0 {
        return 1.0;
    }
    if shininess == f32::INFINITY {
        return 0.0;
    }
    cos.powf(shininess)
}

/// Phong's specular factor `max(R.V, 0)^n`, zero where `N.L <= 0`.
pub fn phong_specular(n: Vec3, l: Vec3, v: Vec3, shininess: f32) -> f32 {
    if n.dot(l) <= 0.0 {
        return 0.0;
    }
    lobe(reflect(l, n).dot(v), shininess)
}

/// Blinn-Phong's specular factor `max(N.H, 0)^n` with `H = normalize(L + V)`, zero
/// where `N.L <= 0` and where `L = -V` leaves `H` undefined.
pub fn blinn_specular(n: Vec3, l: Vec3, v: Vec3, shininess: f32) -> f32 {
    if n.dot(l) <= 0.0 {
        return 0.0;
    }
    let h = (l + v).normalize_or_zero();
    if h == Vec3::ZERO {
        return 0.0;
    }
    lobe(n.dot(h), shininess)
}

/// The specular factor of `model`.
pub fn specular(model: Model, n: Vec3, l: Vec3, v: Vec3, shininess: f32) -> f32 {
    match model {
        Model::Phong => phong_specular(n, l, v, shininess),
        Model::Blinn => blinn_specular(n, l, v, shininess),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f32, b: f32) -> bool {
        (a - b).abs() <= 1e-6 * b.abs().max(1.0)
    }

    #[test]
    fn diffuse_is_the_clamped_cosine() {
        let n = Vec3::Z;
        let l = Vec3::new(0.0, 0.6, 0.8);
        assert!(close(diffuse(n, l), 0.8));
        assert_eq!(diffuse(n, -l), 0.0);
    }

    #[test]
    fn reflect_mirrors_about_the_normal() {
        let r = reflect(Vec3::new(0.6, 0.0, 0.8), Vec3::Z);
        assert!((r - Vec3::new(-0.6, 0.0, 0.8)).length() < 1e-6);
    }

    /// Light at 60 deg from the normal on one side, viewer at 30 deg on the other:
    /// R is at 60 deg on the viewer's side, so R.V = cos 30 deg, and with n = 10 the
    /// factor is cos(30 deg)^10 = 0.2373046875 (exactly (3/4)^5).
    #[test]
    fn phong_specular_exact() {
        let d = |deg: f32| Vec3::new(deg.to_radians().sin(), 0.0, deg.to_radians().cos());
        let got = phong_specular(Vec3::Z, d(60.0), d(-30.0), 10.0);
        assert!(close(got, 0.75f32.powi(5)), "{got}");
    }

    /// Same geometry, Blinn: H is at 15 deg from N, so N.H = cos 15 deg.
    #[test]
    fn blinn_specular_exact() {
        let d = |deg: f32| Vec3::new(deg.to_radians().sin(), 0.0, deg.to_radians().cos());
        let got = blinn_specular(Vec3::Z, d(60.0), d(-30.0), 10.0);
        assert!(close(got, 15f32.to_radians().cos().powi(10)), "{got}");
    }

    #[test]
    fn no_highlight_from_behind() {
        let v = Vec3::Z;
        let behind = Vec3::new(0.0, 0.1, -1.0).normalize();
        assert_eq!(phong_specular(Vec3::Z, behind, v, 1.0), 0.0);
        assert_eq!(blinn_specular(Vec3::Z, behind, v, 1.0), 0.0);
    }

    /// Pow never yields NaN or more than 1, at any exponent.
    #[test]
    fn lobe_is_defined_for_every_cosine_and_exponent() {
        let exponents = [0.0, 1e-3, 1.0, 1e3, 1e6, f32::INFINITY];
        let cosines =
            [-1.0, -1e-30, -0.0, 0.0, 1e-30, 0.5, 1.0 - f32::EPSILON, 1.0, 1.0 + 2.0 * f32::EPSILON, f32::NAN];
        for &n in &exponents {
            for &c in &cosines {
                let v = lobe(c, n);
                assert!(v.is_finite() && (0.0..=1.0).contains(&v), "lobe({c}, {n}) = {v}");
                if c.is_nan() || c <= 0.0 {
                    assert_eq!(v, 0.0, "lobe({c}, {n}) must be 0 at and below the horizon");
                }
            }
            assert_eq!(lobe(1.0, n), 1.0);
            assert_eq!(lobe(1.0 + 2.0 * f32::EPSILON, n), 1.0);
        }
        assert_eq!(lobe(0.5, 0.0), 1.0);
        assert_eq!(lobe(0.999, f32::INFINITY), 0.0);
        assert_eq!(lobe(0.5, 1.0), 0.5);
    }

    /// The lobe's energy, the integral of cos^n over the hemisphere around R, is
    /// 2 pi / (n + 1): it falls continuously and monotonically as n grows. Checked by
    /// midpoint quadrature in the angle from R (the integrand is cos^n sin).
    #[test]
    fn lobe_energy_falls_continuously_with_n() {
        let energy = |n: f32| {
            let steps = 200_000;
            let dt = std::f64::consts::FRAC_PI_2 / steps as f64;
            (0..steps)
                .map(|i| {
                    let t = (i as f64 + 0.5) * dt;
                    lobe(t.cos() as f32, n) as f64 * t.sin() * dt
                })
                .sum::<f64>()
                * 2.0
                * std::f64::consts::PI
        };
        let mut last = f64::INFINITY;
        for n in [0.0f32, 1e-3, 0.5, 1.0, 10.0, 100.0, 1e3, 1e4] {
            let e = energy(n);
            let exact = 2.0 * std::f64::consts::PI / (n as f64 + 1.0);
            eprintln!("lobe energy n = {n}: relative error {:.2e}", (e - exact).abs() / exact);
            // The f32 cosine's rounding, raised to the n-th power, grows the error with n:
            // measured 2.6e-12 (n = 0), 2.7e-9 (n = 1e-3), 1.3e-8 (n = 100), 1.9e-7
            // (n = 1e3), 2.7e-6 (n = 1e4).
            let bound = 1e-8 * (1.0 + 0.1 * n as f64);
            assert!((e - exact).abs() <= bound * exact, "n = {n}: {e} against {exact}");
            assert!(e < last);
            last = e;
        }
    }

    #[test]
    fn mirror_direction_gives_full_highlight() {
        let l = Vec3::new(0.6, 0.0, 0.8);
        let v = Vec3::new(-0.6, 0.0, 0.8);
        assert!(close(phong_specular(Vec3::Z, l, v, 1000.0), 1.0));
        assert!(close(blinn_specular(Vec3::Z, l, v, 1000.0), 1.0));
    }

    /// `specular` is the chosen model's factor: R.V = cos 30 degrees with n = 2 gives
    /// 0.75 for Phong; N.H for the same directions gives Blinn's.
    #[test]
    fn specular_dispatches_to_the_model() {
        let n = Vec3::Y;
        let l = Vec3::Y;
        let v = Vec3::new(0.5, 3f32.sqrt() / 2.0, 0.0);
        assert!((specular(Model::Phong, n, l, v, 2.0) - 0.75).abs() < 1e-6);
        let h = (l + v).normalize();
        assert!((specular(Model::Blinn, n, l, v, 2.0) - h.y * h.y).abs() < 1e-6);
    }
}
