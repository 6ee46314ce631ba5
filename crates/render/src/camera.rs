//! Cameras: glTF perspective and orthographic projections, looking down their local -Z
//! with +Y up, and the camera that frames a scene which has none.

use glam::{Mat4, Vec3};
use whitted_geometry::Ray;

/// How film positions map to rays.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Pinhole with vertical field of view `yfov` (radians). The horizontal extent
    /// follows from the image's aspect ratio.
    Perspective { yfov: f32 },
    /// Parallel rays; `ymag` is half the view's height in meters; the width follows
    /// from the image's aspect ratio (glTF's `xmag` sets only the preferred aspect).
    Orthographic { ymag: f32 },
}

/// A camera placed in the world.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    pub name: String,
    pub position: Vec3,
    /// Unit axes of the camera frame in world space.
    pub right: Vec3,
    pub up: Vec3,
    /// Unit viewing direction (the camera's -Z).
    pub forward: Vec3,
    pub projection: Projection,
    /// The aspect ratio (width / height) the file asks for, if any.
    pub aspect_ratio: Option<f32>,
}

impl Camera {
    /// The camera of a glTF node with transform `world_from_camera` (scale is dropped;
    /// the axes are re-orthonormalized).
    pub(crate) fn from_transform(
        name: String,
        world_from_camera: &Mat4,
        projection: Projection,
        aspect_ratio: Option<f32>,
    ) -> Option<Self> {
        let position = world_from_camera.transform_point3(Vec3::ZERO);
        let forward = world_from_camera.transform_vector3(Vec3::NEG_Z).normalize_or_zero();
        let up_hint = world_from_camera.transform_vector3(Vec3::Y);
        let right = forward.cross(up_hint).normalize_or_zero();
        let up = right.cross(forward);
        (position.is_finite() && forward != Vec3::ZERO && right != Vec3::ZERO).then_some(Self {
            name,
            position,
            right,
            up,
            forward,
            projection,
            aspect_ratio,
        })
    }

    /// A camera at `eye` looking at `target` (any finite distance apart: the direction
    /// is scaled before it is normalized, so that its squared length cannot overflow).
    pub fn look_at(name: String, eye: Vec3, target: Vec3, up: Vec3, projection: Projection) -> Option<Self> {
        let toward = target - eye;
        let scale = toward.abs().max_element();
        let forward = if scale > 0.0 && scale.is_finite() { (toward / scale).normalize_or_zero() } else { Vec3::ZERO };
        let right = forward.cross(up).normalize_or_zero();
        let up = right.cross(forward);
        (eye.is_finite() && forward != Vec3::ZERO && right != Vec3::ZERO).then_some(Self {
            name,
            position: eye,
            right,
            up,
            forward,
            projection,
            aspect_ratio: None,
        })
    }

    /// A perspective camera that frames the box `lo..hi` from the front (+Z side),
    /// slightly above, with a 40 degree vertical field of view, or `None` where the box
    /// is too large for its eye to be a finite point (extents near f32's largest).
    pub fn framing(lo: Vec3, hi: Vec3, aspect: f32) -> Option<Self> {
        // Halves first, so that the center and the extent of a box near f32's largest
        // stay finite; the diagonal's length scaled so that its square cannot overflow.
        let center = lo * 0.5 + hi * 0.5;
        let half = hi * 0.5 - lo * 0.5;
        let scale = half.abs().max_element();
        let radius = if scale > 0.0 { (scale * (half / scale).length()).max(1e-6) } else { 1e-6 };
        let yfov = 40f32.to_radians();
        // Fit the bounding sphere in the narrower of the two fields of view.
        let half_fov = (yfov * 0.5).tan().min((yfov * 0.5).tan() * aspect).atan();
        let distance = radius / half_fov.sin() * 1.05;
        let dir = Vec3::new(0.0, 0.25, 1.0).normalize();
        Self::look_at(
            "framing camera".into(),
            center + dir * distance,
            center,
            Vec3::Y,
            Projection::Perspective { yfov },
        )
    }

    /// The primary ray through film position `(x, y)`, both in `[0, 1]` with `(0, 0)` the
    /// image's top-left corner, for an image of aspect ratio `aspect` (width / height).
    /// Perspective rays have unit directions; orthographic rays all share `forward`.
    pub fn ray(&self, x: f32, y: f32, aspect: f32) -> Ray {
        self.rays(aspect).ray(x, y)
    }

    /// The primary rays of an image of aspect ratio `aspect`: [`Camera::ray`] with the
    /// projection's constant (the tangent of half the field of view) computed once.
    pub fn rays(&self, aspect: f32) -> PrimaryRays<'_> {
        let scale = match self.projection {
            Projection::Perspective { yfov } => (yfov * 0.5).tan(),
            Projection::Orthographic { ymag } => ymag,
        };
        PrimaryRays { camera: self, aspect, scale }
    }
}

/// A camera's rays for one image ([`Camera::rays`]).
#[derive(Clone, Copy, Debug)]
pub struct PrimaryRays<'a> {
    camera: &'a Camera,
    aspect: f32,
    /// `tan(yfov / 2)` for a perspective camera, `ymag` for an orthographic one.
    scale: f32,
}

impl PrimaryRays<'_> {
    /// See [`Camera::ray`].
    #[inline]
    pub fn ray(&self, x: f32, y: f32) -> Ray {
        let c = self.camera;
        let (sx, sy, t, aspect) = (2.0 * x - 1.0, 1.0 - 2.0 * y, self.scale, self.aspect);
        match c.projection {
            Projection::Perspective { .. } => {
                let dir = c.forward + c.right * (sx * t * aspect) + c.up * (sy * t);
                Ray::new(c.position, dir.normalize())
            }
            Projection::Orthographic { .. } => {
                let origin = c.position + c.right * (sx * t * aspect) + c.up * (sy * t);
                Ray::new(origin, c.forward)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identity_camera_looks_down_negative_z() {
        let cam =
            Camera::from_transform("c".into(), &Mat4::IDENTITY, Projection::Perspective { yfov: 1.0 }, None).unwrap();
        let center = cam.ray(0.5, 0.5, 1.0);
        assert_eq!(center.direction, Vec3::NEG_Z);
        // The top edge of the film is yfov/2 above the axis.
        let top = cam.ray(0.5, 0.0, 1.0);
        assert!((top.direction.angle_between(Vec3::NEG_Z) - 0.5).abs() < 1e-6);
        assert!(top.direction.y > 0.0);
        // The left edge is on -X.
        assert!(cam.ray(0.0, 0.5, 2.0).direction.x < 0.0);
    }

    #[test]
    fn orthographic_rays_are_parallel_and_span_ymag() {
        let cam =
            Camera::from_transform("o".into(), &Mat4::IDENTITY, Projection::Orthographic { ymag: 2.0 }, None).unwrap();
        let top_right = cam.ray(1.0, 0.0, 1.5);
        assert_eq!(top_right.direction, Vec3::NEG_Z);
        assert!((top_right.origin - Vec3::new(3.0, 2.0, 0.0)).length() < 1e-6);
    }

    #[test]
    fn framing_camera_sees_the_box_center() {
        let cam = Camera::framing(Vec3::splat(-1.0), Vec3::splat(1.0), 1.0).unwrap();
        let ray = cam.ray(0.5, 0.5, 1.0);
        let to_center = (Vec3::ZERO - ray.origin).normalize();
        assert!(ray.direction.dot(to_center) > 0.9999);
    }

    /// Issue 14: a box of 1e19 and more (finite f32) panicked ("a finite framing
    /// camera"); now it is framed up to extents where the eye itself would overflow,
    /// and refused beyond.
    #[test]
    fn framing_huge_boxes_is_finite_or_refused() {
        for extent in [1e18f32, 1e19, 1e30, 1e36] {
            let cam = Camera::framing(Vec3::splat(-extent), Vec3::splat(extent), 1.0).expect("framed");
            let ray = cam.ray(0.5, 0.5, 1.0);
            assert!(ray.origin.is_finite() && ray.direction.is_finite(), "{extent:e}");
            let to_center = (-ray.origin / extent).normalize();
            assert!(ray.direction.dot(to_center) > 0.999, "{extent:e}");
        }
        assert!(Camera::framing(Vec3::splat(-f32::MAX), Vec3::splat(f32::MAX), 1.0).is_none());
    }
}
