//! Local illumination for the whitted ray tracer: linear RGB colors, Phong materials,
//! point/directional/spot lights with OpenGL-style separate ambient, diffuse and
//! specular emission, and the Phong and Blinn-Phong models of the lighting notes:
//!
//! ```text
//! I = Ia*ka + sum over lights L of vis_L * att_L * (IdL*kd*max(N.L,0) + IsL*ks*spec)
//! ```
//!
//! This crate knows nothing of BVHs, files or glTF: shadows come through the
//! [`Visibility`] trait, which the renderer implements over its scene.
//!
//! ```
//! use glam::Vec3;
//! use whitted_shading::{local_illumination, Light, Reflectance, Rgb, SurfacePoint, Unoccluded};
//!
//! // A white light 2 m above a yellow diffuse surface: 4 / 2^2 = 1 arrives, times kd.
//! let light = Light::point(Vec3::new(0.0, 2.0, 0.0), Rgb::WHITE * 4.0);
//! let surface = SurfacePoint { position: Vec3::ZERO, normal: Vec3::Y, to_viewer: Vec3::Y };
//! let yellow = Reflectance::diffuse(Rgb::new(0.8, 0.8, 0.0));
//! let terms = local_illumination(&surface, &yellow, &[light], Rgb::BLACK, &mut Unoccluded);
//! assert_eq!(terms.total(), Rgb::new(0.8, 0.8, 0.0));
//! ```

mod color;
pub mod dielectric;
mod light;
mod local;
mod material;
pub mod phong;
mod visibility;

pub use color::Rgb;
pub use light::{Cone, Emitter, Falloff, Light, LightSample, PHOTOMETRIC};
pub use local::{LocalTerms, MAX_TERM, SurfacePoint, light_contribution, local_illumination};
pub use material::{Material, Model, Reflectance, Transmission, Units};
pub use visibility::{Unoccluded, Visibility};
