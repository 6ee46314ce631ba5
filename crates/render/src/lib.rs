//! whitted: a CPU ray tracer for Phong local illumination and Whitted-style recursive
//! mirror reflection. This crate wires [`whitted_geometry`] (BVH, rays) and
//! [`whitted_shading`] (lights, materials, Phong) together and owns every file format:
//! glTF in ([`scene::gltf`]), EXR and PNG out ([`output`]), and the command line ([`cli`]).
//!
//! ```no_run
//! use std::path::Path;
//! let scene = whitted::scene::gltf::load(Path::new("scenes/cornell.gltf")).unwrap();
//! assert!(scene.n_triangles() > 0);
//! ```

pub mod analytic;
pub mod camera;
pub mod cli;
pub mod compare;
pub mod diff;
pub mod error;
pub mod figure;
pub mod film;
pub mod integrator;
pub mod output;
pub mod render;
pub mod sampler;
pub mod scene;
pub mod study;

/// The built-in default scene (`scenes/cornell.gltf`, compiled into the binary).
pub const DEFAULT_SCENE: &[u8] = include_bytes!("../../../scenes/cornell.gltf");
