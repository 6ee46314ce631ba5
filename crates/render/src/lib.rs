//! whitted: a CPU ray tracer for Phong local illumination and Whitted-style recursive
//! mirror reflection. This crate wires [`whitted_geometry`] (BVH, rays) and
//! [`whitted_shading`] (lights, materials, Phong) together and owns every file format:
//! glTF in ([`scene::gltf`]), EXR and PNG out ([`output`]). It prints nothing: what a
//! job filled in, left out or counted comes back as data ([`job::Prepared`],
//! [`job::Summary`]) and as calls to a [`job::Observer`], for the caller to show.
//!
//! ```no_run
//! use std::path::{Path, PathBuf};
//! use whitted::job::{self, Job, SceneSource};
//!
//! let scene = whitted::scene::gltf::load(Path::new("scenes/cornell.gltf")).unwrap();
//! assert!(scene.n_triangles() > 0);
//!
//! let job = Job::new(SceneSource::File("scenes/cornell.gltf".into()), vec![PathBuf::from("cornell.exr")]);
//! let summary = job::run(&job, &()).unwrap();
//! println!("{}", summary.line());
//! ```

pub mod camera;
pub mod error;
pub mod farm;
pub mod film;
pub mod info;
pub mod integrator;
pub mod job;
pub mod output;
pub mod sampler;
pub mod scene;
pub mod srgb;

pub use error::{Error, LoadError, OutputError};

/// The built-in default scene (`scenes/cornell.gltf`, compiled into the binary).
pub const DEFAULT_SCENE: &[u8] = include_bytes!("../../../scenes/cornell.gltf");
