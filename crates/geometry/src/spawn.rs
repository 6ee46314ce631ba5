//! Spawning secondary rays: the one place that moves ray origins off a surface (with
//! [`offset_ray_origin`]) and says which surface a ray leaves, after pbrt-v4's
//! `SpawnRay` and `SpawnRayTo` (Pharr, Jakob, Humphreys, "Physically Based Rendering",
//! 4th ed., section 6.8.6).
//!
//! Mirror rays leave the hit point ([`Hit::spawn_point`]); shadow rays leave Hanika's
//! lifted point ([`crate::Accel::shadow_point`]) with its own error bound. Both are a
//! [`SpawnPoint`], so they are offset by the same code.

use glam::Vec3;

use crate::{Hit, Ray, offset_ray_origin};

/// Shadow rays toward a point ([`SpawnPoint::spawn_ray_to`]) end this fraction of their
/// length short of it, as pbrt-v4's `ShadowEpsilon`.
///
/// It is the one fixed epsilon in whitted, and it is relative: a light placed on a
/// surface (a lamp on a wall, an emitter modelled flush with a ceiling) would otherwise
/// be blocked by that surface at `t` within rounding of 1, and the error bound on `t`
/// rejects only hits near the ray's origin, not near its far end. Scaling with the
/// segment's length, it holds at every scene scale.
pub const SHADOW_EPSILON: f32 = 1e-4;

/// A point secondary rays leave from: a point on a surface, a per-axis bound on its
/// absolute floating-point error, and the unit geometric normal of the surface there
/// (either side: the offset goes to the side the ray's `side` vector points to).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpawnPoint {
    pub point: Vec3,
    pub error: Vec3,
    pub geometric_normal: Vec3,
}

impl Hit {
    /// The hit point and its error bound, as the start of rays leaving the surface.
    /// `geometric_normal` is [`Hit::geometric_normal`] turned to whichever side the
    /// caller shades (for the ray's record of the surface it leaves; the side a ray starts
    /// on is its own direction's).
    pub fn spawn_point(&self, geometric_normal: Vec3) -> SpawnPoint {
        debug_assert!(geometric_normal.abs() == self.geometric_normal.abs());
        SpawnPoint { point: self.point, error: self.point_error, geometric_normal }
    }
}

impl SpawnPoint {
    /// The ray leaving the point along `direction`, starting on the side of the surface
    /// that `direction` points to.
    pub fn spawn_ray(&self, direction: Vec3) -> Ray {
        self.spawn_ray_from_side(direction, direction)
    }

    /// The ray along `direction` starting on the side of the surface that `side` points
    /// to, which may be the other one: a shadow ray toward a light behind the facet starts
    /// on the viewer's side so that it meets the surface it has to pass.
    pub fn spawn_ray_from_side(&self, side: Vec3, direction: Vec3) -> Ray {
        let origin = offset_ray_origin(self.point, self.error, self.geometric_normal, side);
        Ray::leaving(origin, direction, self.geometric_normal)
    }

    /// The segment from the point toward `target`, starting on the side that `side`
    /// points to: direction `target - origin`, so `t = 1` is the target, and `t_max =
    /// 1 - SHADOW_EPSILON` (see [`SHADOW_EPSILON`]).
    pub fn spawn_ray_to(&self, side: Vec3, target: Vec3) -> Ray {
        let origin = offset_ray_origin(self.point, self.error, self.geometric_normal, side);
        Ray { t_max: 1.0 - SHADOW_EPSILON, ..Ray::leaving(origin, target - origin, self.geometric_normal) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FROM: SpawnPoint = SpawnPoint { point: Vec3::ZERO, error: Vec3::splat(1e-3), geometric_normal: Vec3::Y };

    #[test]
    fn rays_start_on_the_side_they_leave_to() {
        let up = FROM.spawn_ray(Vec3::new(1.0, 1.0, 0.0));
        let down = FROM.spawn_ray(Vec3::new(1.0, -1.0, 0.0));
        assert!(up.origin.y > 1e-3 && down.origin.y < -1e-3);
        assert_eq!((up.origin.x, up.surface_normal, up.t_max), (0.0, Vec3::Y, f32::INFINITY));
        let behind = FROM.spawn_ray_from_side(Vec3::Y, Vec3::new(1.0, -1.0, 0.0));
        assert_eq!(behind.origin, up.origin);
    }

    #[test]
    fn rays_to_a_point_end_short_of_it() {
        let target = Vec3::new(0.0, 2.0, 0.0);
        let ray = FROM.spawn_ray_to(Vec3::Y, target);
        assert!((ray.at(1.0) - target).length() < 1e-6);
        assert_eq!(ray.t_max, 1.0 - SHADOW_EPSILON);
    }
}
