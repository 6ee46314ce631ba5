//! Robust ray origins: offset a hit point along its geometric normal by a bound on the
//! floating-point error of the point itself, then round away from the surface.
//!
//! This follows the error analysis of pbrt-v4 (Pharr, Jakob, Humphreys, "Physically Based
//! Rendering", 4th ed., section 6.8): a point interpolated from barycentrics,
//! `p = b0 p0 + b1 p1 + b2 p2`, is within `gamma(7) (|b0 p0| + |b1 p1| + |b2 p2|)` of the
//! exact point on each axis. The offset therefore scales with the coordinates of the
//! triangle, never with a fixed epsilon, so it holds at every scene scale and position.

use glam::Vec3;

/// `n * u / (1 - n * u)` with `u` the unit roundoff of f32: the bound on the relative
/// error of `n` chained floating-point operations (Higham).
pub const fn gamma(n: u32) -> f32 {
    let nu = n as f32 * (f32::EPSILON * 0.5);
    nu / (1.0 - nu)
}

/// The smallest f32 greater than `v` (infinity and NaN are returned unchanged).
pub fn next_float_up(v: f32) -> f32 {
    if v.is_infinite() && v > 0.0 || v.is_nan() {
        return v;
    }
    let v = if v == -0.0 { 0.0 } else { v };
    let bits = v.to_bits();
    let bits = if v >= 0.0 { bits + 1 } else { bits - 1 };
    f32::from_bits(bits)
}

/// The largest f32 smaller than `v` (infinity and NaN are returned unchanged).
pub fn next_float_down(v: f32) -> f32 {
    if v.is_infinite() && v < 0.0 || v.is_nan() {
        return v;
    }
    let v = if v == 0.0 { -0.0 } else { v };
    let bits = v.to_bits();
    let bits = if v > 0.0 { bits - 1 } else { bits + 1 };
    f32::from_bits(bits)
}

/// The origin of a ray leaving `point` in direction `direction`: moved along the
/// geometric normal `normal` (unit length) to the side `direction` points to, far enough
/// that the box `point ± error` lies behind it, and rounded one ulp further away.
///
/// The ulp rounding applies on every axis the normal has a component on, also when the
/// error bound is zero (a point computed exactly, such as one on the plane y = 0): the
/// origin then leaves the plane by one ulp instead of sitting on it. A direction exactly
/// along the surface (`direction · normal == 0`) leaves on the normal's side.
pub fn offset_ray_origin(point: Vec3, error: Vec3, normal: Vec3, direction: Vec3) -> Vec3 {
    let side = if direction.dot(normal) < 0.0 { -normal } else { normal };
    let offset = normal.abs().dot(error) * side;
    let mut origin = point + offset;
    for axis in 0..3 {
        if side[axis] > 0.0 {
            origin[axis] = next_float_up(origin[axis]);
        } else if side[axis] < 0.0 {
            origin[axis] = next_float_down(origin[axis]);
        }
    }
    origin
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Along the surface the origin goes to the normal's side, by the error bound and
    /// one ulp; a direction a hair below the surface sends it to the other side.
    #[test]
    fn a_direction_along_the_surface_leaves_on_the_normals_side() {
        let (p, e, n) = (Vec3::new(0.5, 2.0, -1.0), Vec3::splat(1e-3), Vec3::Y);
        let along = offset_ray_origin(p, e, n, Vec3::X);
        assert_eq!(along, Vec3::new(0.5, next_float_up(2.0 + 1e-3), -1.0));
        let below = offset_ray_origin(p, e, n, Vec3::new(1.0, -1e-30, 0.0));
        assert_eq!(below, Vec3::new(0.5, next_float_down(2.0 - 1e-3), -1.0));
    }

    #[test]
    fn next_float_steps_one_ulp() {
        assert_eq!(next_float_up(1.0), 1.0 + f32::EPSILON);
        assert_eq!(next_float_down(1.0), 1.0 - f32::EPSILON / 2.0);
        assert_eq!(next_float_up(0.0), f32::from_bits(1));
        assert_eq!(next_float_down(0.0), -f32::from_bits(1));
        assert_eq!(next_float_up(-0.0), f32::from_bits(1));
        assert_eq!(next_float_up(-1.0), -1.0 + f32::EPSILON / 2.0);
        assert_eq!(next_float_up(f32::INFINITY), f32::INFINITY);
    }

    #[test]
    fn gamma_matches_definition() {
        // n u / (1 - n u) in f64, against gamma in f32: within f32's own rounding (half
        // an ulp, 6e-8 relative; a mutant that drops the division is 4e-7 off at n = 7).
        let u = f64::from(f32::EPSILON) * 0.5;
        for n in [1u32, 4, 7, 100] {
            let exact = n as f64 * u / (1.0 - n as f64 * u);
            assert!((f64::from(gamma(n)) / exact - 1.0).abs() < 1.2e-7, "gamma({n}) = {}", gamma(n));
        }
    }

    #[test]
    fn offset_goes_to_the_side_of_the_direction() {
        let p = Vec3::new(1e5, 2.0, -3.0);
        let err = Vec3::splat(0.01);
        let n = Vec3::Y;
        let up = offset_ray_origin(p, err, n, Vec3::new(0.3, 1.0, 0.0));
        let down = offset_ray_origin(p, err, n, Vec3::new(0.3, -1.0, 0.0));
        assert!(up.y > p.y + 0.01 && down.y < p.y - 0.01);
        assert_eq!(up.x, p.x);
    }

    #[test]
    fn exact_points_still_leave_the_plane() {
        let o = offset_ray_origin(Vec3::ZERO, Vec3::ZERO, Vec3::Y, Vec3::new(1.0, 1e-3, 0.0));
        assert!(o.y > 0.0 && o.x == 0.0 && o.z == 0.0);
    }

    /// One ulp up and down from both zeros, from negative numbers and across the largest
    /// finite value; infinities toward themselves and NaN stay as they are.
    #[test]
    fn next_float_at_zeros_signs_and_ends() {
        let tiny = f32::from_bits(1);
        assert_eq!(next_float_up(0.0), tiny);
        assert_eq!(next_float_up(-0.0), tiny);
        assert_eq!(next_float_down(0.0), -tiny);
        assert_eq!(next_float_down(-0.0), -tiny);
        assert_eq!(next_float_up(-1.0), -(1.0 - f32::EPSILON / 2.0));
        assert_eq!(next_float_down(-1.0), -(1.0 + f32::EPSILON));
        assert_eq!(next_float_up(f32::MAX), f32::INFINITY);
        assert_eq!(next_float_down(f32::INFINITY), f32::MAX);
        assert_eq!(next_float_up(f32::INFINITY), f32::INFINITY);
        assert_eq!(next_float_down(-f32::INFINITY), -f32::INFINITY);
        assert!(next_float_up(f32::NAN).is_nan() && next_float_down(f32::NAN).is_nan());
    }
}
