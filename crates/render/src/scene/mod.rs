//! The scene as the renderer sees it: world-space meshes, materials with their textures,
//! lights, cameras and the scene-wide ambient light and background. Loaded from glTF by
//! [`gltf`](self::gltf); every value in it has been checked (finite, in range).

pub mod generate;
pub mod gltf;
mod texture;

use glam::{Affine2, DVec3, Vec2, Vec3, Vec4};
use whitted_geometry::Mesh;
use whitted_shading::{Light, Material, Reflectance, Rgb, Transmission};

pub use texture::{Texture, Wrap};

use crate::camera::Camera;

/// A base-color texture bound to a material.
#[derive(Clone, Debug, PartialEq)]
pub struct TextureBinding {
    /// Index into [`Scene::textures`].
    pub texture: usize,
    /// Which TEXCOORD_n set the binding reads, in the file.
    pub tex_coord: u32,
    /// Which of the mesh's texture coordinates that is: 0 for the material's first set,
    /// 1 for its second ([`Uvs`]).
    pub slot: usize,
    /// KHR_texture_transform: the texture coordinate is `transform.transform_point2(uv)`
    /// for the mesh's `uv`.
    pub transform: Option<Affine2>,
}

/// A material and the textures that modulate it.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneMaterial {
    pub material: Material,
    pub base_color_texture: Option<TextureBinding>,
    /// glTF's metallic-roughness parameters, for a material mapped from them (not one
    /// with explicit `whitted_phong` parameters): with a texture, the mapping is made
    /// again at every texel ([`SceneMaterial::at`]).
    pub pbr: Option<Pbr>,
    /// glTF's `doubleSided`: false makes the surface invisible from behind to camera and
    /// mirror rays (it still casts shadows both ways).
    pub double_sided: bool,
    /// glTF's `alphaMode` with its cutoff.
    pub alpha_mode: AlphaMode,
    /// The alpha of the base color factor; the base-color texture's alpha and COLOR_0's
    /// multiply it.
    pub alpha: f32,
    /// The light the surface emits of itself, if any.
    pub emission: Option<Emission>,
    /// glTF's occlusion texture (red channel, linear) and its strength: the ambient
    /// term's ka is scaled by `1 + strength (occlusion - 1)`.
    pub occlusion: Option<(TextureBinding, f32)>,
    /// glTF's normal texture (tangent space, linear) and its scale.
    pub normal_texture: Option<(TextureBinding, f32)>,
    /// KHR_materials_pbrSpecularGlossiness parameters, for a material mapped from them
    /// (then `pbr` is `None`, and `base_color_texture` is the diffuse texture).
    pub spec_gloss: Option<SpecGloss>,
}

/// The factors of KHR_materials_pbrSpecularGlossiness, and the texture whose RGB (sRGB)
/// scales the specular color and whose alpha (linear) scales the glossiness.
#[derive(Clone, Debug, PartialEq)]
pub struct SpecGloss {
    pub diffuse: Rgb,
    pub specular: Rgb,
    pub glossiness: f32,
    pub texture: Option<TextureBinding>,
}

impl SceneMaterial {
    /// The shading normal at texture coordinates `uvs` bent by the normal texture (glTF:
    /// the texel `2 c - 1`, its x and y times the scale, in the frame of the unit tangent
    /// `t`, bitangent `sign (n × t)` and normal `n`), or `None` without a normal texture
    /// or where the frame or the result is degenerate. `tangent` is the tangent (xyz,
    /// not unit) with the bitangent's sign in w; `n` the unit shading normal.
    pub fn mapped_normal(&self, textures: &[Texture], uvs: &Uvs, n: Vec3, tangent: Vec4) -> Option<Vec3> {
        let (binding, scale) = self.normal_texture.as_ref()?;
        let c = textures[binding.texture].sample(binding.uv(uvs)?);
        let local = Vec3::new((2.0 * c.r - 1.0) * scale, (2.0 * c.g - 1.0) * scale, 2.0 * c.b - 1.0);
        // Gram-Schmidt: the tangent made perpendicular to the interpolated normal.
        let t = (tangent.truncate() - n * n.dot(tangent.truncate())).try_normalize()?;
        let b = n.cross(t) * if tangent.w < 0.0 { -1.0 } else { 1.0 };
        (t * local.x + b * local.y + n * local.z).try_normalize()
    }
}

/// Light a surface gives of itself, added to what it reflects (and seen in mirrors), but
/// lighting nothing else: glTF's emissive (factor × texture × KHR_materials_emissive_strength),
/// or the base color of a KHR_materials_unlit material, which reflects nothing.
#[derive(Clone, Debug, PartialEq)]
pub struct Emission {
    /// Radiance (linear RGB).
    pub factor: Rgb,
    /// An sRGB texture multiplying it.
    pub texture: Option<TextureBinding>,
    /// True when COLOR_0 multiplies it too (an unlit material's base color).
    pub vertex_colors: bool,
}

/// How a material's alpha covers what lies behind it (glTF's `alphaMode`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum AlphaMode {
    /// Alpha ignored: the surface covers everything behind it.
    #[default]
    Opaque,
    /// A cut-out: covered where alpha >= `cutoff`, absent elsewhere (to every ray,
    /// shadow rays too).
    Mask { cutoff: f32 },
    /// Covers by alpha: a camera or mirror ray sees `alpha` of the surface's light and
    /// `1 - alpha` of what lies behind it, and passes `1 - alpha` of a light to the
    /// points it shadows (docs/materials.md).
    Blend,
}

/// The metallic-roughness parameters of a glTF material: factors, and the texture whose
/// blue channel scales metallic and green channel roughness (linear values).
#[derive(Clone, Debug, PartialEq)]
pub struct Pbr {
    pub base: Rgb,
    pub metallic: f32,
    pub roughness: f32,
    /// A dielectric's reflectance at normal incidence (0.04 unless KHR_materials_ior or
    /// KHR_materials_specular say otherwise).
    pub dielectric_f0: Rgb,
    /// KHR_materials_transmission's factor (0 without it).
    pub transmission: f32,
    pub metallic_roughness_texture: Option<TextureBinding>,
}

impl SceneMaterial {
    /// The reflectance and mirror reflectivity at texture coordinates `uvs`, with the
    /// interpolated vertex color `color` (glTF's COLOR_0). A material mapped from
    /// metallic-roughness is mapped again from the point's base color (factor × texture
    /// × vertex color), metallic and roughness (factors × the metallic-roughness
    /// texture's blue and green), so that the base color tints every term the mapping
    /// derives from it (ks and kr of metals too); for one with explicit parameters, the
    /// base-color texture and the vertex color multiply ka and kd. The occlusion texture
    /// then scales ka (glTF: `1 + strength (occlusion - 1)`).
    pub fn at(&self, textures: &[Texture], uvs: &Uvs, color: Option<Vec4>) -> (Reflectance, Rgb) {
        let (mut r, kr) = self.unoccluded(textures, uvs, color);
        if let Some((binding, strength)) = &self.occlusion
            && let Some(uv) = binding.uv(uvs)
        {
            let occlusion = textures[binding.texture].sample(uv).r;
            r.ka = r.ka * (1.0 + strength * (occlusion - 1.0));
        }
        (r, kr)
    }

    /// [`SceneMaterial::at`] before the occlusion texture.
    fn unoccluded(&self, textures: &[Texture], uvs: &Uvs, color: Option<Vec4>) -> (Reflectance, Rgb) {
        // The texel a binding reads here, or None without a binding or coordinates.
        let lookup = |binding: &Option<TextureBinding>| {
            let b = binding.as_ref()?;
            Some(textures[b.texture].sample(b.uv(uvs)?))
        };
        let (mut r, kr) = (self.material.reflectance, self.material.kr);
        let vertex = color.map(|c| Rgb::new(c.x, c.y, c.z));
        if let Some(sg) = &self.spec_gloss {
            let textured =
                uvs.iter().any(Option::is_some) && (self.base_color_texture.is_some() || sg.texture.is_some());
            if !textured && vertex.is_none() {
                return (r, kr);
            }
            let mut diffuse = lookup(&self.base_color_texture).map_or(sg.diffuse, |t| sg.diffuse * t);
            if let Some(v) = vertex {
                diffuse *= v;
            }
            let (specular, glossiness) = match sg.texture.as_ref().and_then(|b| Some((b, b.uv(uvs)?))) {
                Some((b, uv)) => {
                    let texture = &textures[b.texture];
                    (sg.specular * texture.sample(uv), sg.glossiness * texture.sample_alpha(uv))
                }
                None => (sg.specular, sg.glossiness),
            };
            let mapped = gltf::material_from_spec_gloss(diffuse, specular, glossiness);
            return (Reflectance { model: r.model, ..mapped.reflectance }, mapped.kr);
        }
        if let Some(pbr) = &self.pbr {
            let textured = uvs.iter().any(Option::is_some)
                && (self.base_color_texture.is_some() || pbr.metallic_roughness_texture.is_some());
            if !textured && vertex.is_none() {
                return (r, kr);
            }
            let base_texel = lookup(&self.base_color_texture).map_or(pbr.base, |t| pbr.base * t);
            let base = vertex.map_or(base_texel, |v| base_texel * v);
            let (metallic, roughness) = match lookup(&pbr.metallic_roughness_texture) {
                Some(texel) => (pbr.metallic * texel.b, pbr.roughness * texel.g),
                None => (pbr.metallic, pbr.roughness),
            };
            let mapped = gltf::transmissive(
                gltf::material_from_pbr_f0(base, metallic, roughness, pbr.dielectric_f0),
                pbr.transmission,
            );
            return (Reflectance { model: r.model, ..mapped.reflectance }, mapped.kr);
        }
        if let Some(color) = lookup(&self.base_color_texture) {
            r.ka *= color;
            r.kd *= color;
        }
        if let Some(v) = vertex {
            r.ka *= v;
            r.kd *= v;
        }
        (r, kr)
    }
}

impl SceneMaterial {
    /// `material` alone: no textures, seen from both sides, opaque.
    pub fn plain(material: Material) -> Self {
        Self {
            material,
            base_color_texture: None,
            pbr: None,
            double_sided: true,
            alpha_mode: AlphaMode::Opaque,
            alpha: 1.0,
            emission: None,
            occlusion: None,
            normal_texture: None,
            spec_gloss: None,
        }
    }

    /// The material's transmission at texture coordinates `uvs` with vertex color
    /// `color`, or `None` where it transmits nothing. For a material mapped from
    /// metallic-roughness, KHR_materials_transmission's factor times `1 - metallic` at
    /// the point (metallicFactor × the texture's blue: the metal part transmits
    /// nothing), tinted by the point's base color (factor × texture × COLOR_0).
    pub fn transmission_at(&self, textures: &[Texture], uvs: &Uvs, color: Option<Vec4>) -> Option<Transmission> {
        let mut t = self.material.transmission?;
        if let Some(pbr) = &self.pbr {
            let sample = |binding: &Option<TextureBinding>| {
                let b = binding.as_ref()?;
                Some(textures[b.texture].sample(b.uv(uvs)?))
            };
            let metallic = sample(&pbr.metallic_roughness_texture).map_or(pbr.metallic, |texel| pbr.metallic * texel.b);
            t.factor *= 1.0 - metallic.clamp(0.0, 1.0);
            if t.factor <= 0.0 {
                return None;
            }
            if let Some(texel) = sample(&self.base_color_texture) {
                t.tint = pbr.base * texel;
            }
            if let Some(c) = color {
                t.tint *= Rgb::new(c.x, c.y, c.z);
            }
        }
        Some(t)
    }

    /// The radiance the surface emits at texture coordinates `uvs` with vertex color
    /// `color` (black for most materials).
    pub fn emission_at(&self, textures: &[Texture], uvs: &Uvs, color: Option<Vec4>) -> Rgb {
        let Some(e) = &self.emission else { return Rgb::BLACK };
        let mut light = e.factor;
        if let Some(binding) = &e.texture
            && let Some(uv) = binding.uv(uvs)
        {
            light *= textures[binding.texture].sample(uv);
        }
        if let (true, Some(c)) = (e.vertex_colors, color) {
            light *= Rgb::new(c.x, c.y, c.z);
        }
        light
    }

    /// How much of what lies behind the surface it covers at texture coordinates `uvs`
    /// with vertex color `color`: 1 for an opaque material; for MASK 1 where the alpha
    /// (factor × base-color texture × COLOR_0) reaches the cutoff and 0 below it; for
    /// BLEND the alpha, clamped to [0, 1].
    pub fn coverage(&self, textures: &[Texture], uvs: &Uvs, color: Option<Vec4>) -> f32 {
        if self.alpha_mode == AlphaMode::Opaque {
            return 1.0;
        }
        let mut alpha = self.alpha;
        if let Some(binding) = &self.base_color_texture
            && let Some(uv) = binding.uv(uvs)
        {
            alpha *= textures[binding.texture].sample_alpha(uv);
        }
        if let Some(c) = color {
            alpha *= c.w;
        }
        match self.alpha_mode {
            AlphaMode::Opaque => 1.0,
            AlphaMode::Mask { cutoff } => {
                if alpha >= cutoff {
                    1.0
                } else {
                    0.0
                }
            }
            AlphaMode::Blend => alpha.clamp(0.0, 1.0),
        }
    }
}

/// A hit's texture coordinates: the material's first TEXCOORD set and its second.
pub type Uvs = [Option<Vec2>; 2];

impl TextureBinding {
    /// The texture coordinate this binding reads at a point with coordinates `uvs`, or
    /// `None` where the mesh has none of its set.
    pub fn uv(&self, uvs: &Uvs) -> Option<Vec2> {
        let uv = uvs[self.slot]?;
        Some(self.transform.map_or(uv, |t| t.transform_point2(uv)))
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
    /// True when the file (`extras.whitted.background`) or the command line set the
    /// background; else [`crate::job::fill_in_defaults`] may choose one.
    pub background_given: bool,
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
    /// The files the scene was read from (canonical paths): the file itself and the
    /// buffers and images it names. Outputs may not be any of them.
    pub sources: Vec<std::path::PathBuf>,
}

impl Scene {
    pub fn n_triangles(&self) -> usize {
        self.meshes.iter().map(Mesh::n_triangles).sum()
    }

    /// True when some material is lit in viewer units (mapped from glTF's PBR
    /// parameters rather than written for whitted).
    pub fn has_viewer_units(&self) -> bool {
        self.materials.iter().any(|m| m.material.reflectance.units == whitted_shading::Units::Viewer)
    }

    /// True when some material may reflect: its kr, or, for a material mapped from
    /// metallic-roughness with a metallic-roughness texture, a texel's (metallic and
    /// roughness below 1 there can make a mirror of a material whose factors do not).
    pub fn has_mirrors(&self) -> bool {
        self.materials.iter().any(|m| {
            let textured_metal = m
                .pbr
                .as_ref()
                .is_some_and(|p| p.metallic_roughness_texture.is_some() && p.metallic > 0.0 && !p.base.is_black());
            let textured_specular = m.spec_gloss.as_ref().is_some_and(|sg| sg.texture.is_some() && sg.glossiness > 0.0);
            m.material.is_mirror() || textured_metal || textured_specular
        })
    }

    /// True when some material transmits light (refracts it, or passes it through a thin
    /// wall): only then do secondary rays branch.
    pub fn has_transmission(&self) -> bool {
        self.materials.iter().any(|m| m.material.transmission.is_some())
    }

    /// True when some material lets light through (alphaMode MASK or BLEND): only then
    /// do rays look at alpha.
    pub fn has_transparency(&self) -> bool {
        self.materials.iter().any(|m| m.alpha_mode != AlphaMode::Opaque)
    }

    /// Axis-aligned bounds of all vertices, or `None` for an empty scene.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        bounds_of(&self.meshes)
    }
}

/// Axis-aligned bounds of the finite vertices of `meshes`, or `None` without any.
pub fn bounds_of(meshes: &[Mesh]) -> Option<(Vec3, Vec3)> {
    let mut points = meshes.iter().flat_map(|m| m.positions().iter().copied()).filter(|p| p.is_finite());
    let first = points.next()?;
    Some(points.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p))))
}
