//! The closed-form image of a scene that is one sphere (`extras.whitted_analytic`): what
//! the renderer converges to without tessellation or sampling error, for `whitted study`
//! to measure against.
//!
//! Each camera ray meets the true sphere by the quadratic formula in f64; at the hit,
//! N = (p - c) / r and the Phong terms of the notes are evaluated with every light
//! unoccluded (a lone convex sphere shadows itself exactly where N.L <= 0, which the terms
//! already give). A ray that misses sees the background. A pixel's value is the mean over
//! a regular grid of sub-pixel positions (the midpoint rule for the box filter the
//! renderer's samples estimate): [`INTERIOR_GRID`]² where the whole pixel lies inside or
//! outside the silhouette, [`EDGE_GRID`]² where the silhouette may cross it.

use glam::DVec3;
use rayon::prelude::*;
use whitted_shading::{Rgb, SurfacePoint, Unoccluded, local_illumination};

use whitted::camera::{Camera, Projection};
use whitted::scene::{AnalyticSphere, Scene};

use crate::Error;

/// Sub-pixel grid per side away from the silhouette.
pub const INTERIOR_GRID: u32 = 16;
/// Sub-pixel grid per side where the silhouette may cross the pixel.
pub const EDGE_GRID: u32 = 128;

/// What the closed form describes, for the study's outputs.
pub fn description() -> String {
    format!(
        "closed form: ray-sphere intersection and the Phong terms, each pixel averaged over a {INTERIOR_GRID}x{INTERIOR_GRID} \
         grid ({EDGE_GRID}x{EDGE_GRID} where the silhouette crosses it)"
    )
}

/// The exact image, `width * height` RGB values row by row from the top.
///
/// # Errors
/// When the scene declares no analytic sphere or does not have exactly one material.
pub fn image(scene: &Scene, camera: &Camera, width: u32, height: u32) -> Result<Vec<Rgb>, Error> {
    let not_analytic = |problem: String| Error::NotAnalytic { scene: scene.name.clone(), problem };
    let sphere = scene
        .analytic_sphere
        .ok_or_else(|| not_analytic("the scene declares no analytic sphere (extras.whitted_analytic)".into()))?;
    // The loader adds a default material after the file's own.
    let [material, _default] = scene.materials.as_slice() else {
        return Err(not_analytic(format!(
            "the analytic sphere needs exactly one material, the scene has {}",
            scene.materials.len() - 1
        )));
    };
    let reflectance = material.material.reflectance;
    let aspect = width as f32 / height as f32;
    let radiance = |fx: f64, fy: f64| -> Rgb {
        let ray = camera.ray(fx as f32, fy as f32, aspect);
        let (origin, dir) = (ray.origin.as_dvec3(), ray.direction.as_dvec3().normalize());
        let Some(t) = hit(&sphere, origin, dir) else { return scene.background };
        let p = origin + t * dir;
        let surface = SurfacePoint {
            position: p.as_vec3(),
            normal: ((p - sphere.center) / sphere.radius).normalize().as_vec3(),
            to_viewer: (-dir).as_vec3(),
        };
        local_illumination(&surface, &reflectance, &scene.lights, scene.ambient, &mut Unoccluded).total()
    };
    let pixels: Vec<Rgb> = (0..width * height)
        .into_par_iter()
        .map(|i| {
            let (x, y) = ((i % width) as f64, (i / width) as f64);
            let n =
                if near_silhouette(&sphere, camera, aspect, x, y, width, height) { EDGE_GRID } else { INTERIOR_GRID };
            let mut sum = [0.0f64; 3];
            for sy in 0..n {
                for sx in 0..n {
                    let c = radiance(
                        (x + (sx as f64 + 0.5) / n as f64) / width as f64,
                        (y + (sy as f64 + 0.5) / n as f64) / height as f64,
                    );
                    sum = [sum[0] + c.r as f64, sum[1] + c.g as f64, sum[2] + c.b as f64];
                }
            }
            let k = 1.0 / (n * n) as f64;
            Rgb::new((sum[0] * k) as f32, (sum[1] * k) as f32, (sum[2] * k) as f32)
        })
        .collect();
    Ok(pixels)
}

/// The nearest `t > 0` where the ray meets the sphere (unit `dir`).
fn hit(sphere: &AnalyticSphere, origin: DVec3, dir: DVec3) -> Option<f64> {
    let oc = origin - sphere.center;
    let b = oc.dot(dir);
    let c = oc.length_squared() - sphere.radius * sphere.radius;
    let disc = b * b - c;
    if disc < 0.0 {
        return None;
    }
    let root = disc.sqrt();
    // The numerically stable pair of roots.
    let q = -b - root.copysign(b);
    let (t0, t1) = if q != 0.0 { (q, c / q) } else { (-b, -b) };
    let (near, far) = (t0.min(t1), t0.max(t1));
    [near, far].into_iter().find(|&t| t > 0.0)
}

/// Whether the silhouette may cross pixel `(x, y)`: the pixel's corners and center do
/// not all agree on hit or miss, or (to be safe with a silhouette that clips a corner)
/// the pixel's center ray passes within two pixel widths of the sphere's edge.
fn near_silhouette(sphere: &AnalyticSphere, camera: &Camera, aspect: f32, x: f64, y: f64, w: u32, h: u32) -> bool {
    let probe = |fx: f64, fy: f64| {
        let ray = camera.ray((fx / w as f64) as f32, (fy / h as f64) as f32, aspect);
        let (o, d) = (ray.origin.as_dvec3(), ray.direction.as_dvec3().normalize());
        // Distance from the sphere's center to the ray's line.
        let oc = sphere.center - o;
        let along = oc.dot(d);
        ((oc - along * d).length(), hit(sphere, o, d).is_some())
    };
    let (distance, _) = probe(x + 0.5, y + 0.5);
    let pixel_width = match camera.projection {
        Projection::Orthographic { ymag } => 2.0 * ymag as f64 / h as f64,
        // At the sphere's distance, a pixel spans this much.
        Projection::Perspective { yfov } => {
            2.0 * (yfov as f64 / 2.0).tan() * (sphere.center - camera.position.as_dvec3()).length() / h as f64
        }
    };
    if (distance - sphere.radius).abs() <= 2.0 * pixel_width {
        return true;
    }
    let corners = [(x, y), (x + 1.0, y), (x, y + 1.0), (x + 1.0, y + 1.0)].map(|(a, b)| probe(a, b).1);
    corners.iter().any(|&c| c != corners[0])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ray_sphere_roots() {
        let s = AnalyticSphere { center: DVec3::new(0.0, 0.0, -5.0), radius: 1.0 };
        assert_eq!(hit(&s, DVec3::ZERO, DVec3::NEG_Z), Some(4.0));
        // From inside, the far root.
        assert_eq!(hit(&s, DVec3::new(0.0, 0.0, -5.0), DVec3::NEG_Z), Some(1.0));
        assert_eq!(hit(&s, DVec3::new(0.0, 1.5, 0.0), DVec3::NEG_Z), None);
        // Behind the ray: no hit.
        assert_eq!(hit(&s, DVec3::ZERO, DVec3::Z), None);
        // Grazing at distance 1 - 1e-9 from the center still hits, near t = 5.
        let t = hit(&s, DVec3::new(0.0, 1.0 - 1e-9, 0.0), DVec3::NEG_Z).unwrap();
        assert!((t - 5.0).abs() < 1e-3, "{t}");
    }
}
