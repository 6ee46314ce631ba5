//! Rays: an origin, a direction (not necessarily unit length) and a parametric range.

use glam::Vec3;

/// A ray `origin + t * direction` for `t` in `(0, t_max)`.
///
/// The direction need not be normalized: shadow rays toward a point light use the
/// unnormalized vector to the light and `t_max` just below 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    pub origin: Vec3,
    pub direction: Vec3,
    pub t_max: f32,
    /// The unit geometric normal of the surface the ray leaves, or zero for a ray that
    /// starts in free space (camera rays). A hit closer than the origin's error bound is
    /// rejected as a self-hit only on triangles nearly parallel to this surface: a
    /// mirror ray leaving a wall next to a corner must still hit the other wall.
    pub surface_normal: Vec3,
}

impl Ray {
    /// A ray with unbounded extent.
    pub fn new(origin: Vec3, direction: Vec3) -> Self {
        Self { origin, direction, t_max: f32::INFINITY, surface_normal: Vec3::ZERO }
    }

    /// A ray that ends at parameter `t_max`.
    pub fn segment(origin: Vec3, direction: Vec3, t_max: f32) -> Self {
        Self { origin, direction, t_max, surface_normal: Vec3::ZERO }
    }

    /// A ray leaving a surface with unit geometric normal `surface_normal`.
    pub fn leaving(origin: Vec3, direction: Vec3, surface_normal: Vec3) -> Self {
        Self { origin, direction, t_max: f32::INFINITY, surface_normal }
    }

    /// The point at parameter `t`.
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + t * self.direction
    }

    /// True when origin and direction are finite and the direction is not zero.
    pub fn is_valid(&self) -> bool {
        self.origin.is_finite() && self.direction.is_finite() && self.direction != Vec3::ZERO
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ray_is_valid_only_with_a_finite_origin_and_a_finite_non_zero_direction() {
        assert!(Ray::new(Vec3::ZERO, Vec3::X).is_valid());
        assert!(!Ray::new(Vec3::new(f32::NAN, 0.0, 0.0), Vec3::X).is_valid());
        assert!(!Ray::new(Vec3::ZERO, Vec3::new(0.0, f32::INFINITY, 0.0)).is_valid());
        assert!(!Ray::new(Vec3::ZERO, Vec3::ZERO).is_valid());
    }
}
