//! The glTF 2.0 loader: `.gltf` (external or data-URI buffers) and `.glb`.
//!
//! The `gltf` crate parses and validates the JSON; everything that touches bytes is done
//! here, with checks, because `gltf::import` follows `../` and absolute URIs out of the
//! scene's folder, reads special files without bound and panics on some malformed files
//! (see shared NOTES-dependencies.md, section 3):
//! - URIs: `data:` or relative paths that stay inside the scene's folder, nothing else;
//! - accessors: every byte range, stride and count checked with checked arithmetic;
//! - the node graph: walked iteratively, each node at most once, depth capped;
//! - values: positions, transforms and light parameters must be finite.
//!
//! Materials map glTF's metallic-roughness to Phong (docs/materials.md), and the
//! explicit `extras` of BRIEF.md (`whitted_phong`, `whitted_light`, `whitted`) override
//! the mapping.
//!
//! This file holds the entry points and the order of the work; each part lives in its
//! own file: [`buffers`] (URIs, path confinement, byte ranges, accessors), [`nodes`] (the
//! node walk and primitives), [`animation`] (animations sampled at `--time`), [`pose`]
//! (morph targets and skins), [`materials`] (the Phong mapping and textures),
//! [`cameras`], [`lights`] and [`extras`] (the `extras` schema).

mod animation;
mod buffers;
mod cameras;
mod extras;
mod lights;
mod materials;
mod nodes;
mod pose;
#[cfg(test)]
mod test_files;

use std::borrow::Cow;
use std::path::{Path, PathBuf};

use glam::DMat4;
use whitted_shading::Material;

pub use materials::{material_from_pbr, material_from_pbr_f0, material_from_spec_gloss, transmissive};

use super::{Scene, SceneMaterial};
use crate::error::LoadError;

/// The extensions whitted reads: a file may require them (any other required one is
/// refused), and an optional one of them needs no note.
pub const SUPPORTED_REQUIRED: &[&str] = &[
    "EXT_mesh_gpu_instancing",
    "KHR_lights_punctual",
    "KHR_materials_emissive_strength",
    "KHR_materials_ior",
    "KHR_materials_pbrSpecularGlossiness",
    "KHR_materials_specular",
    "KHR_materials_transmission",
    "KHR_materials_unlit",
    "KHR_materials_volume",
    "KHR_mesh_quantization",
    "KHR_texture_transform",
];

/// How to load a file, beyond what the file says.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LoadOptions {
    /// The time in seconds at which the file's animations pose its nodes, skins and morph
    /// weights (`--time`), clamped to each animation's keys; `None` draws the rest pose
    /// (the nodes' own transforms and weights) and reads no animation.
    pub time: Option<f64>,
}

/// Loads a `.gltf` or `.glb` file in its rest pose.
///
/// # Errors
/// A [`LoadError`] naming the file and the problem; never panics on bad input.
pub fn load(path: &Path) -> Result<Scene, LoadError> {
    load_with(path, &LoadOptions::default())
}

/// Loads a `.gltf` or `.glb` file as `options` say.
///
/// # Errors
/// A [`LoadError`] naming the file and the problem; never panics on bad input.
pub fn load_with(path: &Path, options: &LoadOptions) -> Result<Scene, LoadError> {
    let bytes = read(path)?;
    load_read_with(path, &bytes, options)
}

/// The bytes of the file at `path`, for [`load_read`].
///
/// # Errors
/// [`LoadError::Io`] naming the file.
pub fn read(path: &Path) -> Result<Vec<u8>, LoadError> {
    std::fs::read(path).map_err(|error| LoadError::Io { path: path.display().to_string(), error })
}

/// Loads the `.gltf` or `.glb` file at `path` from its `bytes`, already read; external
/// URIs resolve against its folder.
///
/// # Errors
/// A [`LoadError`] naming the file and the problem; never panics on bad input.
pub fn load_read(path: &Path, bytes: &[u8]) -> Result<Scene, LoadError> {
    load_read_with(path, bytes, &LoadOptions::default())
}

/// [`load_read`] as `options` say.
///
/// # Errors
/// A [`LoadError`] naming the file and the problem; never panics on bad input.
pub fn load_read_with(path: &Path, bytes: &[u8], options: &LoadOptions) -> Result<Scene, LoadError> {
    let base = path.parent().map(|p| if p.as_os_str().is_empty() { Path::new(".") } else { p });
    let mut scene = load_slice_with(bytes, &path.display().to_string(), base, options)?;
    if let Ok(file) = path.canonicalize() {
        scene.sources.insert(0, file);
    }
    Ok(scene)
}

/// Loads glTF from memory. External URIs resolve against `base_dir`; without one, only
/// `data:` URIs and the GLB binary chunk are allowed.
///
/// # Errors
/// A [`LoadError`] naming `name` and the problem.
pub fn load_slice(bytes: &[u8], name: &str, base_dir: Option<&Path>) -> Result<Scene, LoadError> {
    load_slice_with(bytes, name, base_dir, &LoadOptions::default())
}

/// [`load_slice`] as `options` say.
///
/// # Errors
/// A [`LoadError`] naming `name` and the problem.
pub fn load_slice_with(
    bytes: &[u8],
    name: &str,
    base_dir: Option<&Path>,
    options: &LoadOptions,
) -> Result<Scene, LoadError> {
    // The gltf crate has panicked on crafted files before; never let that escape.
    let result = caught(|| Loader::run(bytes, name, base_dir, *options));
    result.unwrap_or_else(|_| {
        Err(LoadError::Invalid {
            path: name.into(),
            what: "file".into(),
            problem: "malformed glTF (the parser failed)".into(),
        })
    })
}

struct Loader<'a> {
    doc: &'a gltf::Document,
    name: &'a str,
    /// The buffers' bytes: the GLB binary chunk borrowed from the file's bytes, the
    /// others read or decoded.
    buffers: Vec<Cow<'a, [u8]>>,
    base_dir: Option<PathBuf>,
    options: LoadOptions,
    /// The external files read (canonical paths), for [`Scene::sources`].
    files_read: std::cell::RefCell<Vec<PathBuf>>,
    /// Notes on what was read leniently (a truncated JPEG), for [`Scene::notes`].
    notes: std::cell::RefCell<Vec<String>>,
}

impl<'a> Loader<'a> {
    fn run(bytes: &[u8], name: &str, base_dir: Option<&Path>, options: LoadOptions) -> Result<Scene, LoadError> {
        let parse_error = |e: gltf::Error| LoadError::Parse { path: name.into(), message: short_message(e) };
        // A GLB is split here, so that its binary chunk is borrowed from `bytes` rather
        // than copied (the gltf crate's own split copies it: 48 MB on big).
        let not_gltf = |message: &str| LoadError::Parse { path: name.into(), message: message.into() };
        // What serde would call "expected value at line 1 column 1", said plainly.
        if bytes.starts_with(b"\xEF\xBB\xBF") {
            return Err(not_gltf("it begins with a byte order mark, which glTF's JSON must not have"));
        }
        if !bytes.starts_with(b"glTF") && bytes.iter().find(|b| !b.is_ascii_whitespace()).is_none_or(|&b| b != b'{') {
            let glb = name.to_ascii_lowercase().ends_with(".glb");
            return Err(not_gltf(if glb {
                "it does not begin with GLB's magic 'glTF', nor is it JSON"
            } else {
                "it is neither JSON (it does not begin with '{') nor GLB (it does not begin with 'glTF')"
            }));
        }
        if let Some(version) = glb_version(bytes)
            && version != 2
        {
            return Err(not_gltf(&format!("it is GLB version {version}; whitted reads glTF 2.0")));
        }
        // The header's length is the whole file's (glTF 2.0, 4.4.2): another says the file
        // was cut short or has something appended, and the chunks cannot be trusted.
        if let Some(declared) = glb_length(bytes)
            && declared != bytes.len() as u64
        {
            return Err(not_gltf(&format!(
                "its GLB header says the file is {declared} bytes long, but it is {} (truncated or appended to?)",
                bytes.len()
            )));
        }
        let (unvalidated, blob) = if bytes.starts_with(b"glTF") {
            let mut glb = gltf::binary::Glb::from_slice(bytes).map_err(parse_error)?;
            // The JSON chunk must be JSON: given another GLB, the gltf crate would split
            // that one too (and, found by fuzzing, underflow on its header).
            if glb.json.iter().find(|b| !b.is_ascii_whitespace()).is_none_or(|&b| b != b'{') {
                return Err(not_gltf("its JSON chunk does not hold JSON (it does not begin with '{')"));
            }
            let bin = glb.bin.take();
            (gltf::Gltf::from_slice_without_validation(&glb.json).map_err(parse_error)?, bin)
        } else {
            let parsed = gltf::Gltf::from_slice_without_validation(bytes).map_err(|e| {
                // A glTF 1.0 file fails on its first 1.0-shaped member; say what it is.
                let version = serde_json::from_slice::<serde_json::Value>(bytes)
                    .ok()
                    .and_then(|v| v["asset"]["version"].as_str().map(str::to_string));
                match version {
                    Some(v) if !v.starts_with("2.") => not_gltf(&format!("it is glTF {v}; whitted reads glTF 2.0")),
                    _ => parse_error(e),
                }
            })?;
            (parsed, None)
        };
        let version = &unvalidated.document.as_json().asset.version;
        if version.split('.').next() != Some("2") {
            return Err(not_gltf(&format!("its asset.version is {version:?}; whitted reads glTF 2.0")));
        }
        // An unsupported required extension explains everything that follows (Draco files
        // fail validation in every accessor), so it is said first.
        let unsupported: Vec<&str> =
            unvalidated.document.extensions_required().filter(|ext| !SUPPORTED_REQUIRED.contains(ext)).collect();
        if !unsupported.is_empty() {
            return Err(LoadError::Unsupported {
                path: name.into(),
                what: format!("required extension {}", unsupported.join(", ")),
            });
        }
        let mut json = unvalidated.document.into_json();
        // The gltf crate refuses every required extension it does not know itself. Each
        // one left is one whitted reads (checked above: KHR_mesh_quantization's integer
        // attributes in buffers.rs, EXT_mesh_gpu_instancing in nodes.rs), so the ones the
        // crate does not know are taken off its list.
        json.extensions_required.retain(|ext| gltf::json::extensions::ENABLED_EXTENSIONS.contains(&ext.as_str()));
        dangling_reference(&json)
            .map_or(Ok(()), |(what, problem)| Err(LoadError::Invalid { path: name.into(), what, problem }))?;
        let document = gltf::Document::from_json(json).map_err(parse_error)?;
        let base_dir = match base_dir {
            Some(dir) => {
                Some(dir.canonicalize().map_err(|error| LoadError::Io { path: dir.display().to_string(), error })?)
            }
            None => None,
        };
        let mut loader = Loader {
            doc: &document,
            name,
            buffers: Vec::new(),
            base_dir,
            options,
            files_read: Default::default(),
            notes: Default::default(),
        };
        loader.buffers = loader.load_buffers(blob)?;
        let mut scene = loader.scene()?;
        scene.sources = loader.files_read.take();
        scene.notes.extend(loader.notes.take());
        Ok(scene)
    }

    fn invalid(&self, what: impl Into<String>, problem: impl Into<String>) -> LoadError {
        LoadError::Invalid { path: self.name.into(), what: what.into(), problem: problem.into() }
    }

    fn scene(&self) -> Result<Scene, LoadError> {
        let gscene = self
            .doc
            .default_scene()
            .or_else(|| self.doc.scenes().next())
            .ok_or_else(|| self.invalid("file", "has no scene"))?;
        let mut scene = Scene { name: self.name.to_string(), ..Scene::default() };
        self.scene_extras(&gscene, &mut scene)?;

        let (materials, uv_sets) = self.materials()?;
        scene.materials = materials;
        let default_material = scene.materials.len() as u32;
        // whitted's default material, not glTF's: grey plastic, seen from both sides.
        scene.materials.push(SceneMaterial::plain(Material::default()));
        scene.textures = self.textures(&mut scene.materials)?;

        let nodes::Placed { meshes, cameras, lights } =
            self.walk(&gscene, &uv_sets, default_material, &mut scene.notes)?;

        // Render space is world space moved so that the scene's center is the origin: f32
        // then keeps its full precision for a scene placed far away (at 1e5 m, f32 steps
        // by 8 mm; near the origin by less than a micrometer).
        scene.render_origin = nodes::world_center(&meshes);
        if let Some(sphere) = scene.analytic_sphere.as_mut() {
            // Given in world space, like the file's nodes.
            sphere.center -= scene.render_origin;
        }
        let render_from_world = DMat4::from_translation(-scene.render_origin);
        let to_render = |world: &DMat4| (render_from_world * *world).as_mat4();
        for (mesh, world) in meshes {
            scene.meshes.push(mesh.transformed(&to_render(&world)));
        }
        for (camera, world, what) in cameras {
            scene.cameras.push(self.camera(&camera, &to_render(&world), &what)?);
        }
        for (light, world, what) in lights {
            let (l, name) = self.light(&light, &to_render(&world), &what)?;
            scene.lights.push(l);
            scene.light_names.push(name);
        }
        scene.notes.extend(self.not_rendered());
        Ok(scene)
    }

    /// What the file has that whitted's model does not render, as notes.
    fn not_rendered(&self) -> Option<String> {
        let mut parts = Vec::new();
        // Skins and morph targets are posed (pose.rs); animations only at a time.
        let n_animations = self.doc.animations().count();
        if self.options.time.is_none() && n_animations > 0 {
            parts.push(format!("animations ({n_animations}), drawn at rest; --time T poses them"));
        }
        // Optional extensions whitted does not read, with what will look different.
        for ext in self.doc.extensions_used() {
            if let Some(effect) = ignored_extension(ext) {
                parts.push(format!("{ext} ({effect})"));
            }
        }
        (!parts.is_empty()).then(|| format!("not rendered: {}", parts.join(", ")))
    }
}

/// What a render will show differently for an optional extension whitted does not read,
/// or `None` for one it reads (or one with nothing to show).
pub fn ignored_extension(ext: &str) -> Option<&'static str> {
    if SUPPORTED_REQUIRED.contains(&ext) {
        return None;
    }
    Some(match ext {
        // The default variant is the one drawn, as viewers do.
        "KHR_materials_variants" => return None,
        "KHR_materials_clearcoat" => "no clear coat",
        "KHR_materials_sheen" => "no sheen",
        "KHR_materials_iridescence" => "no iridescence",
        "KHR_materials_anisotropy" => "highlights are not anisotropic",
        "KHR_texture_basisu" | "EXT_texture_webp" | "MSFT_texture_dds" => "those textures' fallbacks, or none",
        "KHR_draco_mesh_compression" | "EXT_meshopt_compression" => "the uncompressed fallback is used",
        _ => "not read",
    })
}

std::thread_local! {
    /// Whether this thread runs inside [`caught`].
    static CATCHING: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Runs `f`, catching a panic (of the gltf crate, on a crafted file) as an `Err`. While it
/// runs, [`catching_panics`] is true on this thread.
pub(crate) fn caught<T>(f: impl FnOnce() -> T) -> std::thread::Result<T> {
    let before = CATCHING.with(|c| c.replace(true));
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    CATCHING.with(|c| c.set(before));
    result
}

/// Whether a panic on this thread now would be caught by the loader and come back as an
/// error: a panic hook asks, so as to stay silent (the error says it in one line).
pub fn catching_panics() -> bool {
    CATCHING.with(std::cell::Cell::get)
}

/// The first reference of `json` that the gltf crate would follow without checking it
/// (its validation indexes primitives' accessors, its image and animation accessors
/// unwrap), as the element and the problem: found by fuzzing (fuzz/README.md), each a
/// panic inside the crate before.
fn dangling_reference(json: &gltf::json::Root) -> Option<(String, String)> {
    use gltf::json::validation::Checked;
    let n_accessors = json.accessors.len();
    let missing =
        |index: usize| (index >= n_accessors).then(|| format!("names accessor {index}, which does not exist"));
    for (m, mesh) in json.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            let what = |part: &str| format!("mesh {m} primitive {p} {part}");
            for (semantic, accessor) in &primitive.attributes {
                let name = match semantic {
                    Checked::Valid(s) => s.to_string(),
                    Checked::Invalid => "attribute".into(),
                };
                if let Some(problem) = missing(accessor.value()) {
                    return Some((what(&name), problem));
                }
            }
            if let Some(problem) = primitive.indices.and_then(|i| missing(i.value())) {
                return Some((what("indices"), problem));
            }
            for (t, target) in primitive.targets.iter().flatten().enumerate() {
                for accessor in [target.positions, target.normals, target.tangents].into_iter().flatten() {
                    if let Some(problem) = missing(accessor.value()) {
                        return Some((what(&format!("morph target {t}")), problem));
                    }
                }
            }
        }
    }
    for (i, image) in json.images.iter().enumerate() {
        let what = format!("image {i}");
        match (&image.uri, image.buffer_view, &image.mime_type) {
            (None, None, _) => return Some((what, "has neither a uri nor a bufferView".into())),
            (None, Some(_), None) => return Some((what, "has a bufferView but no mimeType".into())),
            _ => {}
        }
    }
    for (a, animation) in json.animations.iter().enumerate() {
        for (c, channel) in animation.channels.iter().enumerate() {
            let what = format!("animation {a} channel {c}");
            if channel.target.node.value() >= json.nodes.len() {
                return Some((what, format!("targets node {}, which does not exist", channel.target.node.value())));
            }
            if matches!(channel.target.path, Checked::Invalid) {
                return Some((what, "has a target path that is not translation, rotation, scale or weights".into()));
            }
            let Some(sampler) = animation.samplers.get(channel.sampler.value()) else {
                return Some((what, format!("uses sampler {}, which does not exist", channel.sampler.value())));
            };
            if let Some(problem) = missing(sampler.input.value()).or_else(|| missing(sampler.output.value())) {
                return Some((what, format!("has a sampler that {problem}")));
            }
        }
    }
    None
}

/// The length field of a GLB header, if `bytes` is long enough to hold one.
fn glb_length(bytes: &[u8]) -> Option<u64> {
    let v = bytes.strip_prefix(b"glTF")?.get(4..8)?;
    Some(u64::from(u32::from_le_bytes([v[0], v[1], v[2], v[3]])))
}

/// The version field of a GLB header, if `bytes` is long enough to hold one.
fn glb_version(bytes: &[u8]) -> Option<u32> {
    let v = bytes.strip_prefix(b"glTF")?.get(..4)?;
    Some(u32::from_le_bytes([v[0], v[1], v[2], v[3]]))
}

/// The parser's message, with a long list of validation errors cut to the first three.
fn short_message(e: gltf::Error) -> String {
    match e {
        gltf::Error::Validation(errors) => {
            let mut parts: Vec<String> = errors.iter().take(3).map(|(path, err)| format!("{path}: {err}")).collect();
            if errors.len() > 3 {
                parts.push(format!("and {} more", errors.len() - 3));
            }
            parts.join("; ")
        }
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::test_files::{TRIANGLE, gltf_with, triangle_file, world};
    use super::*;
    use glam::Vec3;

    #[test]
    fn malformed_files_give_errors_that_name_the_part() {
        let cases = [
            // A cycle in the node graph.
            (triangle_file(r#"[{"mesh": 0, "children": [1]}, {"children": [0]}]"#, ""), "reached twice"),
            // An index out of range.
            (
                gltf_with(
                    &TRIANGLE,
                    &[0, 1, 7],
                    r#""scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
                    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
                    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
                                  {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}],
                    "bufferViews": [{"buffer": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 6}]"#,
                ),
                "vertex index 7 is out of range",
            ),
            // An accessor that runs past its view.
            (
                gltf_with(
                    &TRIANGLE,
                    &[],
                    r#""scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
                    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
                    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}],
                    "bufferViews": [{"buffer": 0, "byteLength": 36}]"#,
                ),
                "accessor 0 (POSITION",
            ),
            // A node transform that is not finite (scale 1e39 overflows f32).
            (triangle_file(r#"[{"mesh": 0, "scale": [1e39, 1, 1]}]"#, ""), "not finite"),
            // An extension whitted cannot render.
            (
                triangle_file(
                    r#"[{"mesh": 0}]"#,
                    r#", "extensionsUsed": ["KHR_draco_mesh_compression"], "extensionsRequired": ["KHR_draco_mesh_compression"]"#,
                ),
                "KHR_draco_mesh_compression",
            ),
            // A negative light.
            (
                triangle_file(
                    r#"[{"mesh": 0, "extensions": {"KHR_lights_punctual": {"light": 0}}}]"#,
                    r#", "extensionsUsed": ["KHR_lights_punctual"], "extensions": {"KHR_lights_punctual": {"lights": [{"type": "point", "intensity": -5}]}}"#,
                ),
                "intensity -5",
            ),
        ];
        for (file, needle) in cases {
            let err = load_slice(&file, "bad.gltf", None).map(|_| ()).unwrap_err().to_string();
            assert!(err.starts_with("bad.gltf: ") && err.contains(needle), "expected {needle:?} in: {err}");
        }
    }

    /// Optional extensions that are not read are named in the notes with what will look
    /// different; the ones whitted reads are not.
    #[test]
    fn ignored_optional_extensions_are_named() {
        let file = triangle_file(
            r#"[{"mesh": 0}]"#,
            r#", "extensionsUsed": ["KHR_texture_transform", "KHR_materials_unlit", "KHR_materials_clearcoat", "VENDOR_thing"]"#,
        );
        let scene = load_slice(&file, "t.gltf", None).unwrap();
        let note = scene.notes.iter().find(|n| n.starts_with("not rendered")).expect("a note");
        assert_eq!(note, "not rendered: KHR_materials_clearcoat (no clear coat), VENDOR_thing (not read)");
    }

    /// KHR_mesh_quantization, required (gltfpack's default output): positions as
    /// non-normalized i16 (the node's scale dequantizes them, as the extension has it)
    /// and normals as normalized i8 load; they were refused.
    #[test]
    fn quantized_attributes_load_when_the_extension_is_required() {
        use base64::Engine as _;
        let positions: [i16; 12] = [0, 0, 0, 0, 100, 0, 0, 0, 0, 100, 0, 0];
        let normals: [i8; 12] = [0, 0, 127, 0, 0, 0, 127, 0, 0, 0, 127, 0];
        let mut bytes: Vec<u8> = positions.iter().flat_map(|v| v.to_le_bytes()).collect();
        bytes.extend(normals.iter().map(|&v| v as u8));
        let b64 = base64::engine::general_purpose::STANDARD.encode(&bytes);
        let file = format!(
            r#"{{"asset": {{"version": "2.0"}}, "extensionsUsed": ["KHR_mesh_quantization"],
            "extensionsRequired": ["KHR_mesh_quantization"],
            "scenes": [{{"nodes": [0]}}], "nodes": [{{"mesh": 0, "scale": [0.01, 0.01, 0.01]}}],
            "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0, "NORMAL": 1}}}}]}}],
            "accessors": [{{"bufferView": 0, "componentType": 5122, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [100, 100, 0]}},
                          {{"bufferView": 1, "componentType": 5120, "normalized": true, "count": 3, "type": "VEC3"}}],
            "bufferViews": [{{"buffer": 0, "byteLength": 24, "byteStride": 8}}, {{"buffer": 0, "byteOffset": 24, "byteLength": 12, "byteStride": 4}}],
            "buffers": [{{"byteLength": {}, "uri": "data:application/octet-stream;base64,{b64}"}}]}}"#,
            bytes.len()
        );
        let scene = load_slice(file.as_bytes(), "q.gltf", None).unwrap();
        let p: Vec<Vec3> = scene.meshes[0].positions().iter().map(|&p| world(&scene, p)).collect();
        assert!(
            (p[1] - Vec3::new(1.0, 0.0, 0.0)).length() < 1e-6 && (p[2] - Vec3::new(0.0, 1.0, 0.0)).length() < 1e-6,
            "{p:?}"
        );
        assert_eq!(scene.meshes[0].normals().unwrap()[0], Vec3::Z);
    }
}
