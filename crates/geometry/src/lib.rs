//! Geometry for the whitted ray tracer: world-space triangle meshes, a 4-wide BVH over
//! them (whitted's own, with SSE box and triangle tests; [obvhs]'s trees for
//! comparison), closest-hit and occlusion queries with a
//! watertight ray/triangle test, and secondary rays spawned from origins offset by a
//! floating-point error bound so that they never re-hit their own surface at any scene
//! scale.
//!
//! This crate knows nothing of light, materials or files.
//!
//! ```
//! use glam::{Mat4, Vec3};
//! use whitted_geometry::{Accel, BvhQuality, Mesh, Ray};
//!
//! // One triangle in the z = 0 plane, seen from z = 1 looking down -z.
//! let mesh = Mesh::new(
//!     vec![Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, -1.0, 0.0), Vec3::new(0.0, 1.0, 0.0)],
//!     vec![[0, 1, 2]],
//! )
//! .unwrap()
//! .transformed(&Mat4::IDENTITY);
//! let accel = Accel::build(vec![mesh], BvhQuality::Medium);
//! let ray = Ray::new(Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.0, 0.0, -1.0));
//! let hit = accel.closest_hit(&ray).expect("the ray hits the triangle");
//! assert!((hit.t - 1.0).abs() < 1e-6);
//! assert!(!accel.is_occluded(&Ray::segment(Vec3::new(0.0, 0.0, 1.0), Vec3::X, 1.0)));
//! ```

mod accel;
mod mesh;
mod offset;
mod ray;
pub mod shapes;
mod spawn;
mod triangle;
mod wide;

pub use accel::{Accel, BuildStats, BvhKind, BvhQuality, Hit, MemoryStats};
pub use mesh::{Mesh, MeshError};
pub use offset::{gamma, next_float_down, next_float_up, offset_ray_origin};
pub use ray::Ray;
pub use spawn::{SHADOW_EPSILON, SpawnPoint};
pub use triangle::{TriangleHit, WatertightRay};
