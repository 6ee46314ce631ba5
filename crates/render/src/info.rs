//! What a glTF file holds and how whitted will read it, for `whitted info`: meshes and
//! triangles, materials with their Phong mapping, lights in the file's units and in
//! whitted's, cameras, textures and images (which are decoded), extensions (honoured or
//! ignored, and what looks different), animations and skins, the loader's notes, render
//! space, and what `whitted render` would add (camera, light, ambient, background).
//!
//! The file is loaded with the loader ([`crate::scene::gltf::load_read`]), which gives the
//! interpreted scene, and its JSON is read again with the `gltf` crate for the values as
//! the file states them (a light's candela, a texture's TEXCOORD set, the extension
//! lists). Nothing is printed here: [`describe`] returns an [`Info`], whose `Display` is
//! the plain-text report, one fact a line, in sections headed `[meshes]`, `[materials]`
//! and so on.
//!
//! ```no_run
//! let info = whitted::info::describe(std::path::Path::new("scenes/cornell.gltf")).unwrap();
//! assert!(info.n_triangles_scene > 0);
//! print!("{info}");
//! ```
//!
//! Invariant: [`Info`] describes the rest pose (no `--time`), the first camera and the
//! scene's own size, as `whitted render SCENE` without flags renders it.

use std::borrow::Cow;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt;
use std::path::Path;

use glam::{DVec3, Vec3};
use serde_json::Value;
use whitted_shading::{Emitter, Light, PHOTOMETRIC, Reflectance, Rgb, Units};

use crate::camera::{Camera, Projection};
use crate::error::LoadError;
use crate::job;
use crate::scene::gltf as loader;
use crate::scene::{AlphaMode, AnalyticSphere, Scene};

/// Everything `whitted info` reports about one file.
#[derive(Clone, Debug)]
pub struct Info {
    /// The file's name as given.
    pub name: String,
    /// `asset.generator`, the tool that wrote the file.
    pub generator: Option<String>,
    /// The file's meshes, each with its triangles in the file and in the scene.
    pub meshes: Vec<MeshInfo>,
    /// Triangles in the scene: every placed primitive, every instance (before the BVH
    /// drops degenerate triangles).
    pub n_triangles_scene: usize,
    /// The file's materials, in its order.
    pub materials: Vec<MaterialInfo>,
    /// Placed primitives without a material, which get whitted's default (grey plastic).
    pub n_default_material: usize,
    /// The lights the scene's nodes place, in the loader's order (document order, depth
    /// first).
    pub lights: Vec<LightInfo>,
    /// KHR lights no node of the scene places (not rendered).
    pub unplaced_lights: Vec<Label>,
    /// The cameras the scene's nodes place, in `--camera` order.
    pub cameras: Vec<CameraInfo>,
    /// Cameras no node of the scene places.
    pub unplaced_cameras: Vec<Label>,
    pub textures: Vec<TextureInfo>,
    pub images: Vec<ImageInfo>,
    /// `extensionsUsed` and `extensionsRequired`, each once.
    pub extensions: Vec<ExtensionInfo>,
    pub animations: Vec<AnimationInfo>,
    pub skins: Vec<SkinInfo>,
    /// What the loader filled in or left out (the lines `whitted render` prints as notes).
    pub notes: Vec<String>,
    /// Where render space's origin lies in world space (`world = render + origin`).
    pub render_origin: DVec3,
    /// The bounds of every vertex in render space, or `None` for an empty scene.
    pub bounds: Option<(Vec3, Vec3)>,
    /// `extras.whitted_analytic`'s sphere, in render space.
    pub analytic_sphere: Option<AnalyticSphere>,
    /// What `whitted render SCENE` would use and add.
    pub render: RenderDefaults,
}

/// An object of the file by index, with its name if it has one.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Label {
    pub index: usize,
    pub name: Option<String>,
}

/// One mesh of the file.
#[derive(Clone, Debug)]
pub struct MeshInfo {
    pub label: Label,
    pub n_primitives: usize,
    /// Triangles of its triangle primitives (lists, strips and fans), once.
    pub n_triangles: usize,
    /// Primitives skipped because they are not triangles: index and mode in words.
    pub skipped: Vec<(usize, &'static str)>,
    /// The most morph targets of any of its primitives.
    pub n_morph_targets: usize,
    /// Nodes of the scene that place it.
    pub n_nodes: usize,
    /// Times it is placed: one a node, or one an instance (EXT_mesh_gpu_instancing).
    pub n_placements: usize,
    /// Its triangles in the scene, over every node and instance that places it.
    pub n_triangles_scene: usize,
}

/// How a material's Phong parameters were made.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mapping {
    /// Explicit `extras.whitted_phong` parameters, lit in classic units.
    WhittedPhong,
    /// Mapped from glTF's metallic-roughness factors (docs/materials.md), lit in viewer
    /// units; with textures, mapped again at every texel. `dielectric_f0` is 0.04 unless
    /// KHR_materials_ior or KHR_materials_specular set it.
    MetallicRoughness { base: Rgb, metallic: f32, roughness: f32, dielectric_f0: Rgb },
    /// Mapped from KHR_materials_pbrSpecularGlossiness's factors, lit in viewer units.
    SpecularGlossiness { diffuse: Rgb, specular: Rgb, glossiness: f32 },
}

/// A material slot that can bind a texture.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Slot {
    BaseColor,
    MetallicRoughness,
    /// KHR_materials_pbrSpecularGlossiness's diffuse texture, read in the base color's place.
    Diffuse,
    /// KHR_materials_pbrSpecularGlossiness's specular-glossiness texture.
    SpecularGlossiness,
    Normal,
    Occlusion,
    Emissive,
}

impl Slot {
    /// The slot in words, as the report prints it.
    pub fn name(self) -> &'static str {
        match self {
            Slot::BaseColor => "base color",
            Slot::MetallicRoughness => "metallic-roughness",
            Slot::Diffuse => "diffuse",
            Slot::SpecularGlossiness => "specular-glossiness",
            Slot::Normal => "normal",
            Slot::Occlusion => "occlusion",
            Slot::Emissive => "emissive",
        }
    }
}

/// A texture a material binds, as the file binds it and as whitted reads it.
#[derive(Clone, Debug, PartialEq)]
pub struct TextureUse {
    pub slot: Slot,
    /// The glTF texture index.
    pub texture: usize,
    /// The TEXCOORD set the file binds (KHR_texture_transform's `texCoord` wins).
    pub tex_coord: u32,
    /// Why whitted does not read it, or `None` when it does.
    pub not_read: Option<&'static str>,
    /// The set whitted reads it with, when that is another than `tex_coord` (a material
    /// reads one set: docs/materials.md).
    pub read_with: Option<u32>,
    /// KHR_texture_transform on the binding: `Some(true)` applied, `Some(false)` ignored.
    pub transform: Option<bool>,
}

/// One material of the file, as the loader mapped it.
#[derive(Clone, Debug)]
pub struct MaterialInfo {
    pub label: Label,
    pub mapping: Mapping,
    /// The Phong parameters of its factors (before any texture).
    pub reflectance: Reflectance,
    pub kr: Rgb,
    /// What it transmits (refraction, docs/refraction.md), if anything.
    pub transmission: Option<whitted_shading::Transmission>,
    pub alpha_mode: AlphaMode,
    /// The base color factor's alpha.
    pub alpha: f32,
    pub double_sided: bool,
    pub textures: Vec<TextureUse>,
    /// Emitted radiance (emissiveFactor × KHR_materials_emissive_strength), if not black.
    pub emission: Option<Rgb>,
    /// KHR_materials_unlit: the base color factor, shown as it stands (nothing reflected).
    pub unlit: Option<Rgb>,
    /// The material's own extensions, with what a render shows differently for those
    /// whitted does not read.
    pub extensions: Vec<(String, Option<&'static str>)>,
}

/// The kind of a KHR light, with its cone for spot lights (radians).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    Point,
    Spot { inner: f32, outer: f32 },
    Directional,
}

/// A placed light: the file's values and the light whitted made of them.
#[derive(Clone, Debug)]
pub struct LightInfo {
    /// The KHR light.
    pub light: Label,
    /// The node that places it.
    pub node: Label,
    pub kind: LightKind,
    pub color: Rgb,
    /// Candela for point and spot lights, lux for directional ones.
    pub intensity: f32,
    pub range: Option<f32>,
    /// whitted's light, in render space (with `extras.whitted_light` applied).
    pub placed: Light,
    /// Where it stands in world space (the file's), for point and spot lights.
    pub position: Option<DVec3>,
}

/// How the file states a camera's projection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CameraKind {
    Perspective { yfov: f32, aspect: Option<f32>, znear: f32, zfar: Option<f32> },
    Orthographic { xmag: f32, ymag: f32, znear: f32, zfar: f32 },
}

/// A placed camera.
#[derive(Clone, Debug)]
pub struct CameraInfo {
    pub camera: Label,
    pub node: Label,
    pub kind: CameraKind,
    /// whitted's camera, in render space.
    pub placed: Camera,
    /// Where it stands in world space (the file's).
    pub position: DVec3,
}

/// One texture of the file and the materials that read it.
#[derive(Clone, Debug)]
pub struct TextureInfo {
    pub label: Label,
    pub image: usize,
    /// The materials and slots that read it; empty: not decoded.
    pub read_by: Vec<(Label, Slot)>,
    /// Width and height as decoded, if it is.
    pub size: Option<(usize, usize)>,
}

/// One image of the file.
#[derive(Clone, Debug)]
pub struct ImageInfo {
    pub label: Label,
    /// A relative URI, `data URI`, or `bufferView N`.
    pub source: String,
    pub mime_type: Option<String>,
    /// The textures that use it.
    pub textures: Vec<usize>,
    /// Width and height as decoded; `None` when no material reads it (not decoded).
    pub size: Option<(usize, usize)>,
}

/// What whitted makes of an extension.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Support {
    /// Read and rendered.
    Honoured,
    /// Not read, with what a render shows differently.
    Ignored(&'static str),
    /// Not read, and nothing looks different (KHR_materials_variants: the default is drawn).
    Unneeded,
}

/// One extension the file uses or requires.
#[derive(Clone, Debug)]
pub struct ExtensionInfo {
    pub name: String,
    pub used: bool,
    pub required: bool,
    pub support: Support,
}

/// One animation of the file.
#[derive(Clone, Debug)]
pub struct AnimationInfo {
    pub label: Label,
    pub n_channels: usize,
    /// The first and last key times in seconds over its samplers (the inputs' min and max).
    pub keys: Option<(f64, f64)>,
}

/// One skin of the file.
#[derive(Clone, Debug)]
pub struct SkinInfo {
    pub label: Label,
    pub n_joints: usize,
}

/// What `whitted render SCENE` (no flags) would use and add: the image size, camera 0,
/// a light and ambient light for a scene without lights, and the background.
#[derive(Clone, Debug)]
pub struct RenderDefaults {
    /// The image size, or the error the render would stop with.
    pub size: Result<(u32, u32), String>,
    /// Where the size comes from, in words.
    pub size_from: &'static str,
    /// Camera 0 as the render uses it (render space).
    pub camera: Camera,
    /// Where camera 0 stands in world space (the file's).
    pub camera_position: DVec3,
    /// True when the scene has no camera and whitted frames one.
    pub camera_added: bool,
    /// The light whitted adds to a scene without lights.
    pub light_added: Option<Light>,
    pub ambient: Rgb,
    pub ambient_from: &'static str,
    pub background: Rgb,
    pub background_from: &'static str,
    /// `extras.whitted.exposure` in stops.
    pub exposure: Option<f32>,
}

/// Reads the glTF file at `path` and says what it holds and how whitted will render it.
///
/// # Errors
/// The [`LoadError`] `whitted render` would stop with: a file that does not load has
/// nothing to describe.
pub fn describe(path: &Path) -> Result<Info, LoadError> {
    let bytes = loader::read(path)?;
    let scene = loader::load_read(path, &bytes)?;
    let name = path.display().to_string();
    // The loader has parsed and validated the same bytes; the gltf crate's accessors
    // index by the file's indices, which that validation has checked. Kept from
    // unwinding anyway, like the loader.
    let gathered = crate::scene::gltf::caught(|| gather(&bytes, &name, scene));
    gathered.unwrap_or_else(|_| {
        Err(LoadError::Invalid {
            path: name.clone(),
            what: "file".into(),
            problem: "malformed glTF (the parser failed)".into(),
        })
    })
}

/// [`describe`] after loading: reads the JSON of `bytes` again for the file's own values.
fn gather(bytes: &[u8], name: &str, mut scene: Scene) -> Result<Info, LoadError> {
    let parse_error = |message: String| LoadError::Parse { path: name.into(), message };
    // A GLB's JSON chunk, borrowed, like the loader's.
    let json: Cow<[u8]> = if bytes.starts_with(b"glTF") {
        gltf::binary::Glb::from_slice(bytes).map_err(|e| parse_error(e.to_string()))?.json
    } else {
        Cow::Borrowed(bytes)
    };
    let doc = gltf::Gltf::from_slice_without_validation(&json).map_err(|e| parse_error(e.to_string()))?.document;
    let raw: Value = serde_json::from_slice(&json).map_err(|e| parse_error(e.to_string()))?;

    let walk = walk(&doc);
    // The loader placed what this walk finds, in the same order; its materials are the
    // file's and whitted's default.
    debug_assert_eq!((walk.lights.len(), walk.cameras.len()), (scene.lights.len(), scene.cameras.len()));
    debug_assert_eq!(doc.materials().len() + 1, scene.materials.len());
    let node_label = |i: usize| {
        let node = doc.nodes().nth(i);
        Label { index: i, name: node.and_then(|n| n.name()).map(str::to_string) }
    };
    let materials = materials(&doc, &raw, &scene);
    let (textures, images) = textures_and_images(&doc, &scene, &materials);

    // Lights and cameras: the scene's, in the order the loader placed them.
    let lights: Vec<LightInfo> = walk
        .lights
        .iter()
        .zip(&scene.lights)
        .map(|(&(node, ref l), placed)| light_info(l, node_label(node), placed, scene.render_origin))
        .collect();
    let placed_lights: BTreeSet<usize> = walk.lights.iter().map(|(_, l)| l.index()).collect();
    let unplaced_lights = doc
        .lights()
        .into_iter()
        .flatten()
        .filter(|l| !placed_lights.contains(&l.index()))
        .map(|l| label(l.index(), l.name()))
        .collect();
    let cameras: Vec<CameraInfo> = walk
        .cameras
        .iter()
        .zip(&scene.cameras)
        .map(|(&(node, ref c), placed)| camera_info(c, node_label(node), placed, scene.render_origin))
        .collect();
    let placed_cameras: BTreeSet<usize> = walk.cameras.iter().map(|(_, c)| c.index()).collect();
    let unplaced_cameras =
        doc.cameras().filter(|c| !placed_cameras.contains(&c.index())).map(|c| label(c.index(), c.name())).collect();

    let extensions = extensions(&doc);
    let animations = doc
        .animations()
        .map(|a| {
            let times = a.samplers().flat_map(|s| {
                let input = s.input();
                [first_number(input.min()), first_number(input.max())]
            });
            let times: Vec<f64> = times.flatten().collect();
            let keys = (!times.is_empty()).then(|| {
                (
                    times.iter().copied().fold(f64::INFINITY, f64::min),
                    times.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                )
            });
            AnimationInfo { label: label(a.index(), a.name()), n_channels: a.channels().count(), keys }
        })
        .collect();
    let skins =
        doc.skins().map(|s| SkinInfo { label: label(s.index(), s.name()), n_joints: s.joints().count() }).collect();

    let meshes = meshes(&doc, &walk, &scene);
    let default_material = doc.materials().len() as u32;
    let n_default_material = scene.meshes.iter().filter(|m| m.material() == default_material).count();
    let notes = scene.notes.clone();
    let render = render_defaults(&mut scene);
    Ok(Info {
        name: name.to_string(),
        generator: doc.as_json().asset.generator.clone(),
        meshes,
        n_triangles_scene: scene.n_triangles(),
        materials,
        n_default_material,
        lights,
        unplaced_lights,
        cameras,
        unplaced_cameras,
        textures,
        images,
        extensions,
        animations,
        skins,
        notes,
        render_origin: scene.render_origin,
        bounds: scene.bounds(),
        analytic_sphere: scene.analytic_sphere,
        render,
    })
}

fn label(index: usize, name: Option<&str>) -> Label {
    Label { index, name: name.map(str::to_string) }
}

/// The first number of an accessor's `min` or `max` (an array of one for a time input).
fn first_number(value: Option<Value>) -> Option<f64> {
    value?.as_array()?.first()?.as_f64()
}

/// The lights and cameras of the scene's nodes with the node that places each.
struct Walk<'a> {
    lights: Vec<(usize, gltf::khr_lights_punctual::Light<'a>)>,
    cameras: Vec<(usize, gltf::Camera<'a>)>,
    /// How many nodes of the scene place each mesh.
    mesh_nodes: Vec<usize>,
    /// The mesh of each node.
    node_mesh: Vec<Option<usize>>,
}

/// The nodes of the loader's scene (the default one, else the first) in the loader's
/// order: document order, depth first. That order numbers `--camera` and the scene's
/// lights.
fn walk(doc: &gltf::Document) -> Walk<'_> {
    let mut out = Walk {
        lights: Vec::new(),
        cameras: Vec::new(),
        mesh_nodes: vec![0; doc.meshes().len()],
        node_mesh: doc.nodes().map(|n| n.mesh().map(|m| m.index())).collect(),
    };
    let Some(scene) = doc.default_scene().or_else(|| doc.scenes().next()) else { return out };
    let mut reached = vec![false; doc.nodes().len()];
    let mut stack: Vec<gltf::Node> = scene.nodes().collect();
    stack.reverse();
    while let Some(node) = stack.pop() {
        // The loader refuses a graph that reaches a node twice; this only stops a loop.
        if std::mem::replace(&mut reached[node.index()], true) {
            continue;
        }
        if let Some(mesh) = node.mesh() {
            out.mesh_nodes[mesh.index()] += 1;
        }
        if let Some(camera) = node.camera() {
            out.cameras.push((node.index(), camera));
        }
        if let Some(light) = node.light() {
            out.lights.push((node.index(), light));
        }
        let first_child = stack.len();
        stack.extend(node.children());
        stack[first_child..].reverse();
    }
    out
}

/// The file's meshes: triangles per mesh in the file and in the scene, skipped
/// primitives, morph targets.
fn meshes(doc: &gltf::Document, walk: &Walk, scene: &Scene) -> Vec<MeshInfo> {
    use gltf::mesh::Mode;
    // The scene's meshes are primitives placed once each, named by their node.
    let mut in_scene = vec![(0usize, 0usize); doc.meshes().len()];
    for mesh in &scene.meshes {
        if let Some(Some(m)) = walk.node_mesh.get(mesh.instance() as usize) {
            in_scene[*m].0 += 1;
            in_scene[*m].1 += mesh.n_triangles();
        }
    }
    doc.meshes()
        .map(|mesh| {
            let mut info = MeshInfo {
                label: label(mesh.index(), mesh.name()),
                n_primitives: 0,
                n_triangles: 0,
                skipped: Vec::new(),
                n_morph_targets: 0,
                n_nodes: walk.mesh_nodes[mesh.index()],
                n_placements: 0,
                n_triangles_scene: in_scene[mesh.index()].1,
            };
            for (p, primitive) in mesh.primitives().enumerate() {
                info.n_primitives += 1;
                info.n_morph_targets = info.n_morph_targets.max(primitive.morph_targets().count());
                let n =
                    primitive.indices().or_else(|| primitive.get(&gltf::Semantic::Positions)).map_or(0, |a| a.count());
                match primitive.mode() {
                    Mode::Triangles => info.n_triangles += n / 3,
                    Mode::TriangleStrip | Mode::TriangleFan => info.n_triangles += n.saturating_sub(2),
                    Mode::Points => info.skipped.push((p, "points")),
                    Mode::Lines => info.skipped.push((p, "lines")),
                    Mode::LineLoop => info.skipped.push((p, "a line loop")),
                    Mode::LineStrip => info.skipped.push((p, "a line strip")),
                }
            }
            let n_placed_primitives = info.n_primitives - info.skipped.len();
            info.n_placements = in_scene[mesh.index()].0.checked_div(n_placed_primitives).unwrap_or(0);
            info
        })
        .collect()
}

/// The file's materials beside the loader's `SceneMaterial`s (same order).
fn materials(doc: &gltf::Document, raw: &Value, scene: &Scene) -> Vec<MaterialInfo> {
    doc.materials()
        .zip(&scene.materials)
        .enumerate()
        .map(|(i, (m, sm))| {
            let pbr = m.pbr_metallic_roughness();
            let spec_gloss = m.pbr_specular_glossiness();
            let mapping = match (&sm.spec_gloss, &sm.pbr) {
                _ if sm.material.reflectance.units == Units::Classic => Mapping::WhittedPhong,
                (Some(sg), _) => Mapping::SpecularGlossiness {
                    diffuse: sg.diffuse,
                    specular: sg.specular,
                    glossiness: sg.glossiness,
                },
                (None, p) => {
                    let [r, g, b, _] = pbr.base_color_factor();
                    Mapping::MetallicRoughness {
                        base: Rgb::new(r, g, b),
                        metallic: pbr.metallic_factor(),
                        roughness: pbr.roughness_factor(),
                        dielectric_f0: p.as_ref().map_or(Rgb::grey(0.04), |p| p.dielectric_f0),
                    }
                }
            };
            let unlit = m.unlit();
            // Where the file gives KHR_materials_pbrSpecularGlossiness, its diffuse texture
            // takes the base color's place and its fallback's textures are not read.
            let replaced = spec_gloss.is_some().then_some("KHR_materials_pbrSpecularGlossiness replaces it");
            // The TEXCOORD sets the loader keeps for the material (two at most; a binding on
            // a third is read with the first).
            let kept: Vec<u32> = [
                sm.base_color_texture.as_ref(),
                sm.pbr.as_ref().and_then(|p| p.metallic_roughness_texture.as_ref()),
                sm.spec_gloss.as_ref().and_then(|sg| sg.texture.as_ref()),
                sm.emission.as_ref().and_then(|e| e.texture.as_ref()),
                sm.occlusion.as_ref().map(|(b, _)| b),
                sm.normal_texture.as_ref().map(|(b, _)| b),
            ]
            .into_iter()
            .flatten()
            .fold(Vec::new(), |mut sets, b| {
                if !sets.contains(&b.tex_coord) {
                    sets.push(b.tex_coord);
                }
                sets
            });
            let read_set =
                |tex_coord: u32| kept.iter().take(2).all(|&s| s != tex_coord).then(|| kept.first().copied()).flatten();
            let raw_material = &raw["materials"][i];
            // KHR_texture_transform on a binding the gltf crate does not type (the loader
            // reads it from the JSON).
            let raw_transform =
                |key: &str| raw_material[key]["extensions"].get("KHR_texture_transform").is_some().then_some(!unlit);
            let info_use = |slot, info: gltf::texture::Info, not_read: Option<&'static str>| {
                let transform = info.texture_transform();
                let tex_coord = transform.as_ref().and_then(|t| t.tex_coord()).unwrap_or(info.tex_coord());
                (slot, info.texture().index(), tex_coord, not_read, transform.map(|_| not_read.is_none()))
            };
            let mut uses = Vec::new();
            if let Some(info) = pbr.base_color_texture() {
                uses.push(info_use(Slot::BaseColor, info, replaced));
            }
            if let Some(info) = pbr.metallic_roughness_texture() {
                let not_read = match (unlit, mapping) {
                    (true, _) => Some("unlit"),
                    _ if replaced.is_some() => replaced,
                    (false, Mapping::WhittedPhong) => Some("whitted_phong sets the parameters"),
                    _ => None,
                };
                uses.push(info_use(Slot::MetallicRoughness, info, not_read));
            }
            if let Some(sg) = &spec_gloss {
                if let Some(info) = sg.diffuse_texture() {
                    uses.push(info_use(Slot::Diffuse, info, None));
                }
                if let Some(info) = sg.specular_glossiness_texture() {
                    let not_read = match (unlit, mapping) {
                        (true, _) => Some("unlit"),
                        (false, Mapping::WhittedPhong) => Some("whitted_phong sets the parameters"),
                        _ => None,
                    };
                    uses.push(info_use(Slot::SpecularGlossiness, info, not_read));
                }
            }
            if let Some(t) = m.normal_texture() {
                let not_read = unlit.then_some("unlit");
                uses.push((Slot::Normal, t.texture().index(), t.tex_coord(), not_read, raw_transform("normalTexture")));
            }
            if let Some(t) = m.occlusion_texture() {
                let not_read = unlit.then_some("unlit");
                let transform = raw_transform("occlusionTexture");
                uses.push((Slot::Occlusion, t.texture().index(), t.tex_coord(), not_read, transform));
            }
            if let Some(info) = m.emissive_texture() {
                let not_read = if unlit {
                    Some("unlit")
                } else if sm.emission.is_none() {
                    Some("emissiveFactor is black")
                } else {
                    None
                };
                uses.push(info_use(Slot::Emissive, info, not_read));
            }
            let textures = uses
                .into_iter()
                .map(|(slot, texture, tex_coord, not_read, transform)| TextureUse {
                    slot,
                    texture,
                    tex_coord,
                    not_read,
                    read_with: read_set(tex_coord).filter(|_| not_read.is_none()),
                    transform,
                })
                .collect();
            let extensions = raw_material["extensions"]
                .as_object()
                .map(|exts| exts.keys().map(|k| (k.clone(), loader::ignored_extension(k))).collect())
                .unwrap_or_default();
            MaterialInfo {
                label: label(i, m.name()),
                mapping,
                reflectance: sm.material.reflectance,
                kr: sm.material.kr,
                transmission: sm.material.transmission,
                alpha_mode: sm.alpha_mode,
                alpha: sm.alpha,
                double_sided: sm.double_sided,
                textures,
                emission: if unlit { None } else { sm.emission.as_ref().map(|e| e.factor) },
                unlit: unlit.then(|| {
                    let [r, g, b, _] = pbr.base_color_factor();
                    Rgb::new(r, g, b)
                }),
                extensions,
            }
        })
        .collect()
}

/// The file's textures and images: which materials read each, and the decoded sizes.
fn textures_and_images(
    doc: &gltf::Document,
    scene: &Scene,
    materials: &[MaterialInfo],
) -> (Vec<TextureInfo>, Vec<ImageInfo>) {
    // The loader decodes sRGB textures at their glTF index and linear ones after them,
    // rewriting those bindings: the decoded size of each glTF texture, found through the
    // loader's bindings.
    let mut size: BTreeMap<usize, (usize, usize)> = BTreeMap::new();
    let decoded = |i: usize| scene.textures.get(i).map(|t| (t.width, t.height));
    for (info, sm) in materials.iter().zip(&scene.materials) {
        for u in info.textures.iter().filter(|u| u.not_read.is_none()) {
            let binding = match u.slot {
                Slot::BaseColor | Slot::Diffuse => sm.base_color_texture.as_ref(),
                Slot::SpecularGlossiness => sm.spec_gloss.as_ref().and_then(|sg| sg.texture.as_ref()),
                Slot::Emissive => sm.emission.as_ref().and_then(|e| e.texture.as_ref()),
                Slot::MetallicRoughness => sm.pbr.as_ref().and_then(|p| p.metallic_roughness_texture.as_ref()),
                Slot::Normal => sm.normal_texture.as_ref().map(|(b, _)| b),
                Slot::Occlusion => sm.occlusion.as_ref().map(|(b, _)| b),
            };
            if let Some(s) = binding.and_then(|b| decoded(b.texture)) {
                size.insert(u.texture, s);
            }
        }
    }
    let textures: Vec<TextureInfo> = doc
        .textures()
        .map(|t| {
            let read_by = materials
                .iter()
                .flat_map(|m| {
                    m.textures
                        .iter()
                        .filter(|u| u.texture == t.index() && u.not_read.is_none())
                        .map(|u| (m.label.clone(), u.slot))
                })
                .collect();
            TextureInfo {
                label: label(t.index(), t.name()),
                image: t.source().index(),
                read_by,
                size: size.get(&t.index()).copied(),
            }
        })
        .collect();
    let images = doc
        .images()
        .map(|image| {
            let (source, mime_type) = match image.source() {
                gltf::image::Source::View { view, mime_type } => {
                    (format!("bufferView {}", view.index()), Some(mime_type.to_string()))
                }
                gltf::image::Source::Uri { uri, mime_type } => {
                    let source = if uri.starts_with("data:") { "data URI".to_string() } else { uri.to_string() };
                    (source, mime_type.map(str::to_string))
                }
            };
            let users: Vec<&TextureInfo> = textures.iter().filter(|t| t.image == image.index()).collect();
            ImageInfo {
                label: label(image.index(), image.name()),
                source,
                mime_type,
                textures: users.iter().map(|t| t.label.index).collect(),
                size: users.iter().find_map(|t| t.size),
            }
        })
        .collect();
    (textures, images)
}

/// A placed light beside the KHR light it was made from; `origin` is render space's.
fn light_info(light: &gltf::khr_lights_punctual::Light, node: Label, placed: &Light, origin: DVec3) -> LightInfo {
    use gltf::khr_lights_punctual::Kind;
    LightInfo {
        light: label(light.index(), light.name()),
        node,
        kind: match light.kind() {
            Kind::Point => LightKind::Point,
            Kind::Directional => LightKind::Directional,
            Kind::Spot { inner_cone_angle, outer_cone_angle } => {
                LightKind::Spot { inner: inner_cone_angle, outer: outer_cone_angle }
            }
        },
        color: Rgb::from_array(light.color()),
        intensity: light.intensity(),
        range: light.range(),
        placed: placed.clone(),
        position: placed.position().map(|p| p.as_dvec3() + origin),
    }
}

/// A placed camera beside the file's projection; `origin` is render space's.
fn camera_info(camera: &gltf::Camera, node: Label, placed: &Camera, origin: DVec3) -> CameraInfo {
    let kind = match camera.projection() {
        gltf::camera::Projection::Perspective(p) => {
            CameraKind::Perspective { yfov: p.yfov(), aspect: p.aspect_ratio(), znear: p.znear(), zfar: p.zfar() }
        }
        gltf::camera::Projection::Orthographic(o) => {
            CameraKind::Orthographic { xmag: o.xmag(), ymag: o.ymag(), znear: o.znear(), zfar: o.zfar() }
        }
    };
    CameraInfo {
        camera: label(camera.index(), camera.name()),
        node,
        kind,
        placed: placed.clone(),
        position: placed.position.as_dvec3() + origin,
    }
}

/// `extensionsUsed`, then any required extension the file does not list as used.
fn extensions(doc: &gltf::Document) -> Vec<ExtensionInfo> {
    let required: Vec<&str> = doc.extensions_required().collect();
    let used: Vec<&str> = doc.extensions_used().collect();
    let names = used.iter().chain(required.iter().filter(|r| !used.contains(r)));
    names
        .map(|&name| {
            let support = if loader::SUPPORTED_REQUIRED.contains(&name) {
                Support::Honoured
            } else {
                loader::ignored_extension(name).map_or(Support::Unneeded, Support::Ignored)
            };
            ExtensionInfo {
                name: name.to_string(),
                used: used.contains(&name),
                required: required.contains(&name),
                support,
            }
        })
        .collect()
}

/// Fills in the scene's defaults as `whitted render` does ([`job::fill_in_defaults`]) and
/// says what it used and added.
fn render_defaults(scene: &mut Scene) -> RenderDefaults {
    let file_aspect = scene.cameras.first().and_then(|c| c.aspect_ratio);
    let size = job::resolution(None, None, scene, file_aspect).map_err(|e| e.to_string());
    let size_from = match (scene.resolution, file_aspect) {
        ((Some(_), Some(_)), _) => "extras.whitted width and height",
        ((Some(_), None) | (None, Some(_)), Some(_)) => "extras.whitted and camera 0's aspect ratio",
        ((Some(_), None) | (None, Some(_)), None) => "extras.whitted and 4:3",
        ((None, None), Some(_)) => "camera 0's aspect ratio, 480 rows",
        ((None, None), None) => "whitted's default",
    };
    let (n_cameras, n_lights, ambient, background) =
        (scene.cameras.len(), scene.lights.len(), scene.ambient, scene.background);
    let aspect = size.as_ref().map_or(4.0 / 3.0, |&(w, h)| w as f32 / h as f32);
    if let Err(e) = job::fill_in_defaults(scene, aspect) {
        // What `whitted render` would say; the rest is described from a camera at the
        // origin (not derived from the file).
        scene.notes.push(format!("whitted render refuses this file: {e}"));
        let origin = crate::camera::Camera::look_at(
            "none".into(),
            glam::Vec3::ZERO,
            glam::Vec3::NEG_Z,
            glam::Vec3::Y,
            crate::camera::Projection::Perspective { yfov: 40f32.to_radians() },
        );
        scene.cameras.extend(origin);
        if scene.lights.is_empty() {
            let _ = job::fill_in_defaults(scene, aspect);
        }
    }
    let ambient_from = if scene.ambient != ambient {
        "added with the default light"
    } else if ambient.is_black() {
        "none"
    } else {
        "extras.whitted"
    };
    let background_from = if scene.background_given {
        "extras.whitted"
    } else if scene.background != background {
        "added: materials in viewer units and no background set; half a white surface's radiance under the lights"
    } else {
        "black, whitted's default"
    };
    RenderDefaults {
        size,
        size_from,
        camera: scene.cameras[0].clone(),
        camera_position: scene.cameras[0].position.as_dvec3() + scene.render_origin,
        camera_added: n_cameras == 0,
        light_added: (n_lights == 0).then(|| scene.lights[0].clone()),
        ambient: scene.ambient,
        ambient_from,
        background: scene.background,
        background_from,
        exposure: scene.exposure,
    }
}

/// A number with four significant digits at most, without trailing zeros.
fn num(x: f32) -> String {
    num64(x as f64)
}

/// [`num`] for f64.
fn num64(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    if !x.is_finite() {
        return x.to_string();
    }
    let decimals = (3 - x.abs().log10().floor() as i32).clamp(0, 9) as usize;
    let s = format!("{x:.decimals$}");
    if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s }
}

/// A color as one number when grey, else three.
fn rgb(c: Rgb) -> String {
    if c.r == c.g && c.g == c.b { num(c.r) } else { format!("{} {} {}", num(c.r), num(c.g), num(c.b)) }
}

/// A position or direction, its components to the decimals its largest one needs for
/// four significant digits (so that 3e-8 beside 3.4 reads 0).
fn vec3(v: Vec3) -> String {
    dvec3(v.as_dvec3())
}

/// [`vec3`] for f64.
fn dvec3(v: DVec3) -> String {
    let largest = v.abs().max_element();
    if largest == 0.0 || !largest.is_finite() {
        return format!("{} {} {}", num64(v.x), num64(v.y), num64(v.z));
    }
    let decimals = (3 - largest.log10().floor() as i32).clamp(0, 9) as usize;
    let component = |x: f64| {
        let s = format!("{x:.decimals$}");
        let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.') } else { &s };
        if s == "-0" { "0".to_string() } else { s.to_string() }
    };
    format!("{} {} {}", component(v.x), component(v.y), component(v.z))
}

fn plural(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

impl fmt::Display for Label {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match &self.name {
            Some(name) => write!(f, "{} '{name}'", self.index),
            None => write!(f, "{}", self.index),
        }
    }
}

impl fmt::Display for MeshInfo {
    /// `mesh 0 'floor': 1 primitive, 2 triangles; 1 node, 2 triangles in the scene`.
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(
            f,
            "mesh {}: {}, {}",
            self.label,
            plural(self.n_primitives, "primitive", "primitives"),
            plural(self.n_triangles, "triangle", "triangles")
        )?;
        if self.n_morph_targets > 0 {
            write!(f, ", {}", plural(self.n_morph_targets, "morph target", "morph targets"))?;
        }
        if self.n_nodes == 0 {
            write!(f, "; no node of the scene places it")?;
        } else {
            write!(f, "; placed by {}", plural(self.n_nodes, "node", "nodes"))?;
            if self.n_placements > self.n_nodes {
                write!(f, " ({} in all)", plural(self.n_placements, "instance", "instances"))?;
            }
            write!(f, ", {} in the scene", plural(self.n_triangles_scene, "triangle", "triangles"))?;
        }
        for (p, mode) in &self.skipped {
            write!(f, "\nmesh {} primitive {p}: {mode}, skipped (whitted renders triangles)", self.label)?;
        }
        Ok(())
    }
}

impl fmt::Display for TextureUse {
    /// `base color (tex 0, TEXCOORD_0)`, with what whitted does otherwise.
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "{} (tex {}, TEXCOORD_{}", self.slot.name(), self.texture, self.tex_coord)?;
        if let Some(set) = self.read_with {
            write!(f, ", read with TEXCOORD_{set}")?;
        }
        match self.transform {
            Some(true) => write!(f, ", KHR_texture_transform")?,
            Some(false) if self.not_read.is_none() => write!(f, ", KHR_texture_transform ignored")?,
            _ => {}
        }
        if let Some(why) = self.not_read {
            write!(f, ", not read: {why}")?;
        }
        write!(f, ")")
    }
}

/// `ka 0.8, kd 0.8, ks 0.04, n 1, kr 0` (with `blinn` for that model).
fn phong(r: &Reflectance, kr: Rgb) -> String {
    let model = if r.model == whitted_shading::Model::Blinn { ", blinn" } else { "" };
    format!("ka {}, kd {}, ks {}, n {}, kr {}{model}", rgb(r.ka), rgb(r.kd), rgb(r.ks), num(r.shininess), rgb(kr))
}

impl fmt::Display for MaterialInfo {
    /// One line: the mapping and its Phong parameters, alpha, sides, textures, emission.
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "material {}: ", self.label)?;
        match (self.unlit, self.mapping) {
            (Some(base), _) => write!(f, "unlit: base color {} as it stands, no lights, no mirror", rgb(base))?,
            (None, Mapping::WhittedPhong) => {
                write!(f, "whitted_phong (classic units): {}", phong(&self.reflectance, self.kr))?;
            }
            (None, Mapping::MetallicRoughness { base, metallic, roughness, dielectric_f0 }) => {
                write!(
                    f,
                    "metallic-roughness (viewer units) from base {}, metallic {}, roughness {}",
                    rgb(base),
                    num(metallic),
                    num(roughness)
                )?;
                if dielectric_f0 != Rgb::grey(0.04) {
                    write!(f, ", dielectric F0 {}", rgb(dielectric_f0))?;
                }
                write!(f, ": {}", phong(&self.reflectance, self.kr))?;
            }
            (None, Mapping::SpecularGlossiness { diffuse, specular, glossiness }) => write!(
                f,
                "specular-glossiness (viewer units) from diffuse {}, specular {}, glossiness {}: {}",
                rgb(diffuse),
                rgb(specular),
                num(glossiness),
                phong(&self.reflectance, self.kr)
            )?,
        }
        // A texture that the mapping reads changes it per texel.
        let per_texel = self.textures.iter().any(|u| {
            u.not_read.is_none()
                && matches!(
                    u.slot,
                    Slot::BaseColor | Slot::MetallicRoughness | Slot::Diffuse | Slot::SpecularGlossiness
                )
        });
        if self.unlit.is_none() && self.mapping != Mapping::WhittedPhong && per_texel {
            write!(f, " (factors; mapped again at each texel)")?;
        }
        if let Some(t) = &self.transmission {
            write!(f, "; transmits {} tinted {}, ior {}", num(t.factor), rgb(t.tint), num(t.ior))?;
            if t.thin {
                write!(f, ", a thin wall")?;
            } else {
                write!(f, ", a solid")?;
                if t.attenuation_distance.is_finite() {
                    let (c, d) = (rgb(t.attenuation_color), num(t.attenuation_distance));
                    write!(f, " absorbing to {c} over {d} m")?;
                }
            }
        }
        match self.alpha_mode {
            AlphaMode::Opaque => write!(f, "; alpha OPAQUE")?,
            AlphaMode::Mask { cutoff } => write!(f, "; alpha MASK cutoff {}, factor {}", num(cutoff), num(self.alpha))?,
            AlphaMode::Blend => write!(f, "; alpha BLEND, factor {}", num(self.alpha))?,
        }
        let sides = match (self.double_sided, self.transmission.is_some_and(|t| !t.thin)) {
            (true, _) => "double-sided",
            (false, true) => "single-sided (a solid: its inside is seen from within)",
            (false, false) => "single-sided (invisible from behind)",
        };
        write!(f, "; {sides}")?;
        if self.textures.is_empty() {
            write!(f, "; textures: none")?;
        } else {
            let uses: Vec<String> = self.textures.iter().map(ToString::to_string).collect();
            write!(f, "; textures: {}", uses.join(", "))?;
        }
        if let Some(e) = self.emission {
            write!(f, "; emission {}", rgb(e))?;
        }
        if !self.extensions.is_empty() {
            let exts: Vec<String> = self
                .extensions
                .iter()
                .map(|(name, effect)| match effect {
                    Some(effect) => format!("{name} (ignored: {effect})"),
                    None => name.clone(),
                })
                .collect();
            write!(f, "; extensions: {}", exts.join(", "))?;
        }
        Ok(())
    }
}

impl fmt::Display for LightInfo {
    /// The file's values, then what classic and viewer materials receive, then where.
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        let (kind, unit, watts) = match self.kind {
            LightKind::Point => ("point".to_string(), "cd", "W/sr"),
            LightKind::Spot { inner, outer } => (
                format!(
                    "spot, cone inner {} outer {} rad ({} and {} deg)",
                    num(inner),
                    num(outer),
                    num(inner.to_degrees()),
                    num(outer.to_degrees())
                ),
                "cd",
                "W/sr",
            ),
            LightKind::Directional => ("directional".to_string(), "lux", "W/m^2"),
        };
        write!(f, "light {}: {kind}, color {}, intensity {} {unit}", self.light, rgb(self.color), num(self.intensity))?;
        if !matches!(self.kind, LightKind::Directional) {
            match self.range {
                Some(range) => write!(f, ", range {}", num(range))?,
                None => write!(f, ", no range")?,
            }
        }
        write!(f, " (node {})", self.node)?;
        // What the terms receive: as it stands in classic units, in watts in viewer units.
        let l = &self.placed;
        let terms = |scale: f32| {
            let s = |c: Rgb| rgb(c * scale);
            if l.ambient.is_black() && l.diffuse == l.specular {
                s(l.diffuse)
            } else {
                format!("ambient {}, diffuse {}, specular {}", s(l.ambient), s(l.diffuse), s(l.specular))
            }
        };
        write!(f, "; classic units: {} as it stands", terms(1.0))?;
        let per = if l.watts_per_unit == PHOTOMETRIC {
            " (intensity / 683)".to_string()
        } else {
            format!(" (x {})", num(l.watts_per_unit))
        };
        write!(f, "; viewer units: {} {watts}{per}", terms(l.watts_per_unit))?;
        if let Some(p) = self.position {
            write!(f, "; at {}", dvec3(p))?;
        }
        match l.emitter {
            Emitter::Point { .. } => Ok(()),
            Emitter::Spot { direction, .. } => write!(f, ", pointing {}", vec3(direction)),
            Emitter::Directional { direction } => write!(f, "; travelling {}", vec3(direction)),
        }
    }
}

impl fmt::Display for CameraInfo {
    /// The file's projection, then where the camera stands (world space) and looks.
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "camera {} (node {}): ", self.camera, self.node)?;
        let far = |zfar: Option<f32>| zfar.map_or_else(|| "infinite".to_string(), num);
        match self.kind {
            CameraKind::Perspective { yfov, aspect, znear, zfar } => {
                write!(f, "perspective, yfov {} rad ({} deg)", num(yfov), num(yfov.to_degrees()))?;
                match aspect {
                    Some(a) => write!(f, ", aspect {}", num(a))?,
                    None => write!(f, ", no aspect ratio")?,
                }
                write!(f, ", znear {}, zfar {}", num(znear), far(zfar))?;
            }
            CameraKind::Orthographic { xmag, ymag, znear, zfar } => {
                write!(
                    f,
                    "orthographic, xmag {}, ymag {}, znear {}, zfar {}",
                    num(xmag),
                    num(ymag),
                    num(znear),
                    num(zfar)
                )?;
            }
        }
        write!(f, "; at {}, looking {}", dvec3(self.position), vec3(self.placed.forward))
    }
}

impl fmt::Display for TextureInfo {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "texture {}: image {}", self.label, self.image)?;
        if self.read_by.is_empty() {
            return write!(f, ", not read by any material: not decoded");
        }
        if let Some((w, h)) = self.size {
            write!(f, ", {w}x{h}")?;
        }
        let readers: Vec<String> =
            self.read_by.iter().map(|(m, slot)| format!("material {m} ({})", slot.name())).collect();
        write!(f, ", read by {}", readers.join(", "))
    }
}

impl fmt::Display for ImageInfo {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "image {}: {}", self.label, self.source)?;
        if let Some(mime) = &self.mime_type {
            write!(f, " ({mime})")?;
        }
        match self.size {
            Some((w, h)) => {
                let textures: Vec<String> = self.textures.iter().map(ToString::to_string).collect();
                write!(f, ", {w}x{h}, decoded for texture {}", textures.join(", "))
            }
            None => write!(f, ", not read by any material: not decoded"),
        }
    }
}

impl fmt::Display for ExtensionInfo {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        let how = match (self.used, self.required) {
            (_, true) if self.used => "used, required",
            (_, true) => "required",
            _ => "used",
        };
        write!(f, "extension {} ({how}): ", self.name)?;
        match self.support {
            Support::Honoured => write!(f, "honoured"),
            Support::Ignored(effect) => write!(f, "ignored: {effect}"),
            Support::Unneeded => write!(f, "not read; nothing looks different"),
        }
    }
}

impl fmt::Display for Info {
    /// The report: a header line, then one section a concern, one fact a line.
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "scene: {}", self.name)?;
        if let Some(generator) = &self.generator {
            write!(f, " (written by {generator})")?;
        }
        writeln!(f)?;

        writeln!(f, "\n[meshes]")?;
        let n_file: usize = self.meshes.iter().map(|m| m.n_triangles).sum();
        let n_skipped: usize = self.meshes.iter().map(|m| m.skipped.len()).sum();
        writeln!(
            f,
            "meshes: {}, {} in the file, {} in the scene; {} skipped",
            self.meshes.len(),
            plural(n_file, "triangle", "triangles"),
            self.n_triangles_scene,
            plural(n_skipped, "point or line primitive", "point or line primitives")
        )?;
        for mesh in &self.meshes {
            writeln!(f, "{mesh}")?;
        }

        writeln!(f, "\n[materials]")?;
        let count = |f: &dyn Fn(&Mapping) -> bool| self.materials.iter().filter(|m| f(&m.mapping)).count();
        writeln!(
            f,
            "materials: {} ({} whitted_phong in classic units, {} metallic-roughness and {} specular-glossiness in viewer units)",
            self.materials.len(),
            count(&|m| *m == Mapping::WhittedPhong),
            count(&|m| matches!(m, Mapping::MetallicRoughness { .. })),
            count(&|m| matches!(m, Mapping::SpecularGlossiness { .. })),
        )?;
        for material in &self.materials {
            writeln!(f, "{material}")?;
        }
        if self.n_default_material > 0 {
            let default = whitted_shading::Material::default();
            writeln!(
                f,
                "default material (whitted's, for {} without one): classic units: {}; double-sided",
                plural(self.n_default_material, "placed primitive", "placed primitives"),
                phong(&default.reflectance, default.kr)
            )?;
        }

        writeln!(f, "\n[lights]")?;
        writeln!(f, "lights: {} placed, {} not placed", self.lights.len(), self.unplaced_lights.len())?;
        for light in &self.lights {
            writeln!(f, "{light}")?;
        }
        for light in &self.unplaced_lights {
            writeln!(f, "KHR light {light}: no node of the scene places it, not rendered")?;
        }

        writeln!(f, "\n[cameras]")?;
        writeln!(f, "cameras: {} placed, numbered as --camera counts them", self.cameras.len())?;
        for (i, camera) in self.cameras.iter().enumerate() {
            writeln!(f, "--camera {i}: {camera}")?;
        }
        for camera in &self.unplaced_cameras {
            writeln!(f, "camera {camera}: no node of the scene places it")?;
        }

        writeln!(f, "\n[textures]")?;
        let n_read = self.textures.iter().filter(|t| !t.read_by.is_empty()).count();
        let n_decoded = self.images.iter().filter(|i| i.size.is_some()).count();
        writeln!(
            f,
            "textures: {} ({n_read} read by a material); images: {} ({n_decoded} decoded)",
            self.textures.len(),
            self.images.len()
        )?;
        for texture in &self.textures {
            writeln!(f, "{texture}")?;
        }
        for image in &self.images {
            writeln!(f, "{image}")?;
        }

        writeln!(f, "\n[extensions]")?;
        if self.extensions.is_empty() {
            writeln!(f, "extensions: none")?;
        }
        for extension in &self.extensions {
            writeln!(f, "{extension}")?;
        }

        writeln!(f, "\n[animation]")?;
        writeln!(
            f,
            "animations: {}; skins: {}; meshes with morph targets: {}",
            self.animations.len(),
            self.skins.len(),
            self.meshes.iter().filter(|m| m.n_morph_targets > 0).count()
        )?;
        for a in &self.animations {
            write!(f, "animation {}: {}", a.label, plural(a.n_channels, "channel", "channels"))?;
            if let Some((start, end)) = a.keys {
                write!(f, ", keys {} to {} s", num64(start), num64(end))?;
            }
            writeln!(f)?;
        }
        for s in &self.skins {
            writeln!(f, "skin {}: {}", s.label, plural(s.n_joints, "joint", "joints"))?;
        }

        writeln!(f, "\n[notes]")?;
        if self.notes.is_empty() {
            writeln!(f, "notes: none")?;
        }
        for note in &self.notes {
            writeln!(f, "note: {note}")?;
        }

        writeln!(f, "\n[render space]")?;
        writeln!(f, "render origin: {} (world = render + origin)", dvec3(self.render_origin))?;
        match self.bounds {
            Some((lo, hi)) => {
                let origin = self.render_origin;
                let world = |v: Vec3| dvec3(v.as_dvec3() + origin);
                writeln!(f, "bounds (render space): {} to {}, size {}", vec3(lo), vec3(hi), vec3(hi - lo))?;
                writeln!(f, "bounds (world): {} to {}", world(lo), world(hi))?;
            }
            None => writeln!(f, "bounds: none (no vertices)")?,
        }
        if let Some(s) = self.analytic_sphere {
            writeln!(
                f,
                "analytic sphere: center {}, radius {} (the scene is this sphere alone)",
                dvec3(s.center + self.render_origin),
                num64(s.radius)
            )?;
        }

        writeln!(f, "\n[render defaults]")?;
        let r = &self.render;
        match &r.size {
            Ok((w, h)) => writeln!(f, "image size: {w}x{h} ({})", r.size_from)?,
            Err(e) => writeln!(f, "image size: {e}")?,
        }
        let c = &r.camera;
        let projection = match c.projection {
            Projection::Perspective { yfov } => format!("perspective, yfov {} deg", num(yfov.to_degrees())),
            Projection::Orthographic { ymag } => format!("orthographic, ymag {}", num(ymag)),
        };
        let camera_from = if r.camera_added { "added: the scene has no camera" } else { "the file's camera 0" };
        writeln!(
            f,
            "camera: {projection}, at {}, looking {} ({camera_from})",
            dvec3(r.camera_position),
            vec3(c.forward)
        )?;
        match &r.light_added {
            Some(l) => {
                let direction = match l.emitter {
                    Emitter::Directional { direction } => vec3(direction),
                    _ => String::from("-"),
                };
                writeln!(
                    f,
                    "light: added: the scene has no lights: white directional, 1 lux (1 W/m^2 to viewer materials), travelling {direction}"
                )?;
            }
            None => writeln!(f, "lights: the file's {}", self.lights.len())?,
        }
        writeln!(f, "ambient: {} ({})", rgb(r.ambient), r.ambient_from)?;
        writeln!(f, "background: {} ({})", rgb(r.background), r.background_from)?;
        if let Some(ev) = r.exposure {
            writeln!(f, "PNG exposure: {ev:+} EV (extras.whitted)")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_keep_four_significant_digits_without_trailing_zeros() {
        let cases = [
            (0.0, "0"),
            (-0.0, "0"),
            (0.75, "0.75"),
            (0.48000002, "0.48"),
            (3.2, "3.2"),
            (1.0 / 683.0, "0.001464"),
            (683.0, "683"),
            (10000.0, "10000"),
            (-2.5, "-2.5"),
        ];
        for (x, expected) in cases {
            assert_eq!(num(x), expected, "{x}");
        }
        assert_eq!(rgb(Rgb::grey(0.04)), "0.04");
        assert_eq!(rgb(Rgb::new(0.8, 0.6, 0.4)), "0.8 0.6 0.4");
    }

    #[test]
    fn texture_uses_say_what_whitted_reads() {
        let mut u = TextureUse {
            slot: Slot::Normal,
            texture: 2,
            tex_coord: 1,
            not_read: None,
            read_with: Some(0),
            transform: Some(false),
        };
        assert_eq!(u.to_string(), "normal (tex 2, TEXCOORD_1, read with TEXCOORD_0, KHR_texture_transform ignored)");
        (u.not_read, u.read_with, u.transform) = (Some("unlit"), None, None);
        assert_eq!(u.to_string(), "normal (tex 2, TEXCOORD_1, not read: unlit)");
    }
}
