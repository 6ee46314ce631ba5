//! The scene as the renderer sees it: world-space meshes, materials with their textures,
//! lights, cameras and the scene-wide ambient light and background. Loaded from glTF by
//! [`gltf`](self::gltf); every value in it has been checked (finite, in range).

pub mod generate;
pub mod gltf;
mod texture;

use glam::{Affine2, DVec3, Vec2, Vec3};
use whitted_geometry::Mesh;
use whitted_shading::{Light, Material, Reflectance, Rgb};

pub use texture::{Texture, Wrap};

use crate::camera::Camera;

/// A base-color texture bound to a material.
#[derive(Clone, Debug, PartialEq)]
pub struct TextureBinding {
    /// Index into [`Scene::textures`].
    pub texture: usize,
    /// Which TEXCOORD_n set the material reads.
    pub tex_coord: u32,
    /// KHR_texture_transform: the texture coordinate is `transform.transform_point2(uv)`
    /// for the mesh's `uv`.
    pub transform: Option<Affine2>,
}

/// A material and the texture that modulates its ka and kd.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneMaterial {
    pub material: Material,
    pub base_color_texture: Option<TextureBinding>,
}

impl SceneMaterial {
    /// The reflectance at texture coordinate `uv` (ka and kd times the texture's color).
    pub fn reflectance_at(&self, textures: &[Texture], uv: Option<Vec2>) -> Reflectance {
        let mut r = self.material.reflectance;
        if let (Some(binding), Some(uv)) = (&self.base_color_texture, uv) {
            let uv = binding.transform.map_or(uv, |t| t.transform_point2(uv));
            let color = textures[binding.texture].sample(uv);
            r.ka *= color;
            r.kd *= color;
        }
        r
    }
}

/// A sphere by center (render space) and radius.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AnalyticSphere {
    pub center: DVec3,
    pub radius: f64,
}

/// Everything a render needs, in world space.
#[derive(Clone, Debug, Default)]
pub struct Scene {
    /// For messages: the file name, or "built-in cornell box".
    pub name: String,
    pub meshes: Vec<Mesh>,
    pub materials: Vec<SceneMaterial>,
    pub textures: Vec<Texture>,
    pub lights: Vec<Light>,
    pub light_names: Vec<String>,
    pub cameras: Vec<Camera>,
    /// I_a of the notes.
    pub ambient: Rgb,
    /// The color of rays that hit nothing.
    pub background: Rgb,
    /// Where render space's origin lies in the file's world space: everything in this
    /// scene is in render space, `world = render + render_origin`.
    pub render_origin: DVec3,
    /// Resolution the scene asks for (`extras.whitted.width/height`).
    pub resolution: (Option<u32>, Option<u32>),
    /// The PNG exposure in stops the scene asks for (`extras.whitted.exposure`).
    pub exposure: Option<f32>,
    /// A sphere whose image has a closed form (`extras.whitted_analytic.sphere`, in
    /// render space): the scene is that sphere alone, tessellated, and
    /// [`crate::analytic`] computes its exact image.
    pub analytic_sphere: Option<AnalyticSphere>,
    /// What the loader filled in or left out, said once on stderr.
    pub notes: Vec<String>,
}

impl Scene {
    pub fn n_triangles(&self) -> usize {
        self.meshes.iter().map(Mesh::n_triangles).sum()
    }

    /// True when some material reflects (kr non-black): only then are reflection rays
    /// worth tracing.
    /// True when some material is lit in viewer units (mapped from glTF's PBR
    /// parameters rather than written for whitted).
    pub fn has_viewer_units(&self) -> bool {
        self.materials.iter().any(|m| m.material.reflectance.units == whitted_shading::Units::Viewer)
    }

    pub fn has_mirrors(&self) -> bool {
        self.materials.iter().any(|m| m.material.is_mirror())
    }

    /// Axis-aligned bounds of all vertices, or `None` for an empty scene.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let mut points = self.meshes.iter().flat_map(|m| m.positions().iter().copied()).filter(|p| p.is_finite());
        let first = points.next()?;
        Some(points.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p))))
    }
}
