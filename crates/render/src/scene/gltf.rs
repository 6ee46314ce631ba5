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

use std::path::{Path, PathBuf};

use base64::Engine as _;
use glam::{DMat4, DVec3, Mat4, Vec2, Vec3};
use gltf::accessor::DataType;
use gltf::khr_lights_punctual::Kind;
use serde_json::Value;
use whitted_geometry::Mesh;
use whitted_shading::{Emitter, Light, Material, Model, Reflectance, Rgb};

use super::texture::srgb_to_linear;
use super::{Scene, SceneMaterial, Texture, TextureBinding, Wrap};
use crate::camera::{Camera, Projection};
use crate::error::LoadError;

/// Extensions whose absence from whitted would change the picture, and which whitted reads.
const SUPPORTED_REQUIRED: &[&str] = &["KHR_lights_punctual", "KHR_texture_transform"];
/// The largest accessor whitted reads (elements).
const MAX_COUNT: usize = 1 << 28;
/// The deepest node hierarchy whitted walks.
const MAX_DEPTH: usize = 1024;
/// The largest external file whitted reads.
const MAX_FILE_BYTES: u64 = 4 << 30;
/// The largest texture whitted decodes, per side.
const MAX_TEXTURE_SIDE: u32 = 16384;

/// Loads a `.gltf` or `.glb` file.
///
/// # Errors
/// A [`LoadError`] naming the file and the problem; never panics on bad input.
pub fn load(path: &Path) -> Result<Scene, LoadError> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|error| LoadError::Io { path: name.clone(), error })?;
    let base = path.parent().map(|p| if p.as_os_str().is_empty() { Path::new(".") } else { p });
    load_slice(&bytes, &name, base)
}

/// Loads glTF from memory. External URIs resolve against `base_dir`; without one, only
/// `data:` URIs and the GLB binary chunk are allowed.
///
/// # Errors
/// A [`LoadError`] naming `name` and the problem.
pub fn load_slice(bytes: &[u8], name: &str, base_dir: Option<&Path>) -> Result<Scene, LoadError> {
    // The gltf crate has panicked on crafted files before; never let that escape.
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| Loader::run(bytes, name, base_dir)));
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
    buffers: Vec<Vec<u8>>,
    base_dir: Option<PathBuf>,
}

impl<'a> Loader<'a> {
    fn run(bytes: &[u8], name: &str, base_dir: Option<&Path>) -> Result<Scene, LoadError> {
        let parse_error = |e: gltf::Error| LoadError::Parse { path: name.into(), message: short_message(e) };
        let unvalidated = gltf::Gltf::from_slice_without_validation(bytes).map_err(parse_error)?;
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
        let gltf = gltf::Gltf {
            document: gltf::Document::from_json(unvalidated.document.into_json()).map_err(parse_error)?,
            blob: unvalidated.blob,
        };
        let base_dir = match base_dir {
            Some(dir) => {
                Some(dir.canonicalize().map_err(|error| LoadError::Io { path: dir.display().to_string(), error })?)
            }
            None => None,
        };
        let mut loader = Loader { doc: &gltf.document, name, buffers: Vec::new(), base_dir };
        loader.buffers = loader.load_buffers(gltf.blob.as_deref())?;
        loader.scene()
    }

    fn invalid(&self, what: impl Into<String>, problem: impl Into<String>) -> LoadError {
        LoadError::Invalid { path: self.name.into(), what: what.into(), problem: problem.into() }
    }

    // --- Bytes -------------------------------------------------------------------------

    fn load_buffers(&self, blob: Option<&[u8]>) -> Result<Vec<Vec<u8>>, LoadError> {
        self.doc
            .buffers()
            .map(|buffer| {
                let what = format!("buffer {}", buffer.index());
                let data = match buffer.source() {
                    gltf::buffer::Source::Bin => blob
                        .ok_or_else(|| self.invalid(&what, "refers to the GLB binary chunk, which is missing"))?
                        .to_vec(),
                    gltf::buffer::Source::Uri(uri) => self.read_uri(uri, &what)?,
                };
                if data.len() < buffer.length() {
                    return Err(self.invalid(
                        &what,
                        format!("holds {} bytes but declares byteLength {}", data.len(), buffer.length()),
                    ));
                }
                Ok(data)
            })
            .collect()
    }

    /// Reads a `data:` URI or a relative file inside the scene's folder.
    fn read_uri(&self, uri: &str, what: &str) -> Result<Vec<u8>, LoadError> {
        if let Some(rest) = uri.strip_prefix("data:") {
            let (header, payload) = rest.split_once(',').ok_or_else(|| self.invalid(what, "data URI has no ','"))?;
            return if header.ends_with(";base64") {
                base64::engine::general_purpose::STANDARD
                    .decode(payload.trim_end())
                    .map_err(|e| self.invalid(what, format!("data URI is not valid base64: {e}")))
            } else {
                Ok(percent_encoding::percent_decode_str(payload).collect())
            };
        }
        let decoded = percent_encoding::percent_decode_str(uri)
            .decode_utf8()
            .map_err(|_| self.invalid(what, format!("URI {uri:?} does not decode to UTF-8")))?;
        let relative = Path::new(decoded.as_ref());
        let has_scheme = decoded.split_once(':').is_some_and(|(s, _)| !s.contains('/'));
        let escapes =
            relative.components().any(|c| !matches!(c, std::path::Component::Normal(_) | std::path::Component::CurDir));
        if has_scheme {
            let scheme = decoded.split_once(':').map_or("", |(s, _)| s);
            return Err(self.invalid(
                what,
                format!("URI {uri:?} has scheme '{scheme}:'; only data: URIs and relative paths are read"),
            ));
        }
        if escapes || decoded.starts_with('/') || decoded.starts_with('\\') {
            return Err(self.invalid(
                what,
                format!("URI {uri:?} points outside the scene's folder; only relative paths inside it are read"),
            ));
        }
        let Some(base) = &self.base_dir else {
            return Err(
                self.invalid(what, format!("URI {uri:?} is an external file, which an in-memory scene cannot have"))
            );
        };
        let full = base.join(relative);
        let io = |error| LoadError::Io { path: full.display().to_string(), error };
        let canonical = full.canonicalize().map_err(io)?;
        if !canonical.starts_with(base) {
            return Err(self.invalid(what, format!("URI {uri:?} leads outside the scene's folder through a link")));
        }
        let meta = std::fs::metadata(&canonical).map_err(io)?;
        if !meta.is_file() {
            return Err(self.invalid(what, format!("URI {uri:?} is not a regular file")));
        }
        if meta.len() > MAX_FILE_BYTES {
            return Err(self.invalid(what, format!("URI {uri:?} is {} bytes, more than whitted reads", meta.len())));
        }
        std::fs::read(&canonical).map_err(io)
    }

    /// The bytes of a buffer view, checked against its buffer.
    fn view_bytes(&self, view: &gltf::buffer::View, what: &str) -> Result<&[u8], LoadError> {
        let buffer = &self.buffers[view.buffer().index()];
        let end = view.offset().checked_add(view.length());
        match end {
            Some(end) if end <= buffer.len() => Ok(&buffer[view.offset()..end]),
            _ => Err(self.invalid(
                what,
                format!(
                    "buffer view {} (bytes {}..+{}) runs past the end of buffer {} ({} bytes)",
                    view.index(),
                    view.offset(),
                    view.length(),
                    view.buffer().index(),
                    buffer.len()
                ),
            )),
        }
    }

    /// All components of an accessor as f64 (exact for f32 and u32), `count * n` values,
    /// normalized integers mapped to [0, 1] or [-1, 1]. Sparse substitution applied.
    fn components(&self, accessor: &gltf::Accessor, n: usize, what: &str) -> Result<Vec<f64>, LoadError> {
        let what = format!("accessor {} ({what})", accessor.index());
        if accessor.dimensions().multiplicity() != n {
            return Err(self.invalid(&what, format!("has type {:?}, expected {n} components", accessor.dimensions())));
        }
        let count = accessor.count();
        if count == 0 || count > MAX_COUNT {
            return Err(self.invalid(&what, format!("has count {count}")));
        }
        let data_type = accessor.data_type();
        let comp = data_type.size();
        let elem = comp * n;
        let normalized = accessor.normalized();
        let decode = |bytes: &[u8]| -> f64 {
            let raw = match data_type {
                DataType::I8 => bytes[0] as i8 as f64,
                DataType::U8 => bytes[0] as f64,
                DataType::I16 => i16::from_le_bytes([bytes[0], bytes[1]]) as f64,
                DataType::U16 => u16::from_le_bytes([bytes[0], bytes[1]]) as f64,
                DataType::U32 => u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]) as f64,
                DataType::F32 => f32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]) as f64,
            };
            if !normalized {
                return raw;
            }
            match data_type {
                DataType::I8 => (raw / 127.0).max(-1.0),
                DataType::U8 => raw / 255.0,
                DataType::I16 => (raw / 32767.0).max(-1.0),
                DataType::U16 => raw / 65535.0,
                _ => raw,
            }
        };
        let mut values = vec![0.0; count * n];
        if let Some(view) = accessor.view() {
            let bytes = self.view_bytes(&view, &what)?;
            let stride = view.stride().unwrap_or(elem);
            if stride < elem {
                return Err(self.invalid(&what, format!("byteStride {stride} is smaller than the element size {elem}")));
            }
            let needed = stride
                .checked_mul(count - 1)
                .and_then(|s| s.checked_add(elem))
                .and_then(|s| s.checked_add(accessor.offset()));
            if needed.is_none_or(|needed| needed > bytes.len()) {
                return Err(self.invalid(
                    &what,
                    format!("needs bytes up to {needed:?} of buffer view {} but it has {}", view.index(), bytes.len()),
                ));
            }
            for (i, chunk) in values.chunks_exact_mut(n).enumerate() {
                let start = accessor.offset() + i * stride;
                for (c, v) in chunk.iter_mut().enumerate() {
                    *v = decode(&bytes[start + c * comp..]);
                }
            }
        }
        if let Some(sparse) = accessor.sparse() {
            let s = sparse.count();
            if s > count {
                return Err(self.invalid(&what, format!("sparse count {s} exceeds count {count}")));
            }
            let indices = sparse.indices();
            let index_bytes = self.view_bytes(&indices.view(), &what)?;
            let index_size = match indices.index_type() {
                gltf::accessor::sparse::IndexType::U8 => 1,
                gltf::accessor::sparse::IndexType::U16 => 2,
                gltf::accessor::sparse::IndexType::U32 => 4,
            };
            let value_bytes = self.view_bytes(&sparse.values().view(), &what)?;
            let fits = |bytes: &[u8], offset: usize, size: usize| {
                s.checked_mul(size).and_then(|b| b.checked_add(offset)).is_some_and(|end| end <= bytes.len())
            };
            if !fits(index_bytes, indices.offset(), index_size) || !fits(value_bytes, sparse.values().offset(), elem) {
                return Err(self.invalid(&what, "sparse indices or values run past their buffer view"));
            }
            for k in 0..s {
                let at = indices.offset() + k * index_size;
                let index = match index_size {
                    1 => index_bytes[at] as usize,
                    2 => u16::from_le_bytes([index_bytes[at], index_bytes[at + 1]]) as usize,
                    _ => u32::from_le_bytes([
                        index_bytes[at],
                        index_bytes[at + 1],
                        index_bytes[at + 2],
                        index_bytes[at + 3],
                    ]) as usize,
                };
                if index >= count {
                    return Err(self.invalid(&what, format!("sparse index {index} is out of range (count {count})")));
                }
                let start = sparse.values().offset() + k * elem;
                for c in 0..n {
                    values[index * n + c] = decode(&value_bytes[start + c * comp..]);
                }
            }
        }
        Ok(values)
    }

    fn vec3s(&self, accessor: &gltf::Accessor, what: &str) -> Result<Vec<Vec3>, LoadError> {
        let values = self.components(accessor, 3, what)?;
        let out: Vec<Vec3> = values.chunks_exact(3).map(|c| Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32)).collect();
        if let Some(i) = out.iter().position(|v| !v.is_finite()) {
            return Err(self.invalid(
                format!("accessor {} ({what})", accessor.index()),
                format!("element {i} is not finite: {}", out[i]),
            ));
        }
        Ok(out)
    }

    fn vec2s(&self, accessor: &gltf::Accessor, what: &str) -> Result<Vec<Vec2>, LoadError> {
        let values = self.components(accessor, 2, what)?;
        Ok(values.chunks_exact(2).map(|c| Vec2::new(c[0] as f32, c[1] as f32)).collect())
    }

    fn indices(&self, accessor: &gltf::Accessor, what: &str) -> Result<Vec<u32>, LoadError> {
        if !matches!(accessor.data_type(), DataType::U8 | DataType::U16 | DataType::U32) || accessor.normalized() {
            return Err(
                self.invalid(format!("accessor {} ({what})", accessor.index()), "indices must be unsigned integers")
            );
        }
        Ok(self.components(accessor, 1, what)?.into_iter().map(|v| v as u32).collect())
    }

    // --- Scene -------------------------------------------------------------------------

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
        scene.materials.push(SceneMaterial { material: Material::default(), base_color_texture: None });
        scene.textures = self.textures(&scene.materials)?;

        // Walk the node graph iteratively; each node may be reached once. Transforms
        // compose in f64.
        let mut reached = vec![false; self.doc.nodes().len()];
        let mut meshes: Vec<(Mesh, DMat4)> = Vec::new();
        let mut cameras: Vec<(gltf::Camera, DMat4, String)> = Vec::new();
        let mut lights: Vec<(gltf::khr_lights_punctual::Light, DMat4, String)> = Vec::new();
        // Children are pushed in reverse so that nodes come off the stack in document
        // order (depth first): `--camera I` counts cameras in that order.
        let mut stack: Vec<(gltf::Node, DMat4, usize)> = gscene.nodes().map(|n| (n, DMat4::IDENTITY, 0)).collect();
        stack.reverse();
        while let Some((node, parent, depth)) = stack.pop() {
            let what = format!("node {}{}", node.index(), node.name().map(|n| format!(" '{n}'")).unwrap_or_default());
            if std::mem::replace(&mut reached[node.index()], true) {
                return Err(self.invalid(what, "is reached twice (a cycle, or a node with two parents)"));
            }
            if depth > MAX_DEPTH {
                return Err(self.invalid(what, format!("is nested deeper than {MAX_DEPTH} levels")));
            }
            let local = Mat4::from_cols_array_2d(&node.transform().matrix()).as_dmat4();
            let world = parent * local;
            if !world.is_finite() || !world.as_mat4().is_finite() {
                return Err(self.invalid(what, "has a transform that is not finite"));
            }
            if let Some(mesh) = node.mesh() {
                for (p, primitive) in mesh.primitives().enumerate() {
                    let what = format!(
                        "mesh {}{} primitive {p}",
                        mesh.index(),
                        mesh.name().map(|n| format!(" '{n}'")).unwrap_or_default()
                    );
                    let material = primitive.material().index().map_or(default_material, |i| i as u32);
                    let uv_set = uv_sets[material as usize];
                    let m = self
                        .primitive(&primitive, uv_set, &what, &mut scene.notes)?
                        .with_ids(material, node.index() as u32);
                    meshes.push((m, world));
                }
            }
            if let Some(camera) = node.camera() {
                cameras.push((camera, world, what.clone()));
            }
            if let Some(light) = node.light() {
                lights.push((light, world, what));
            }
            let first_child = stack.len();
            stack.extend(node.children().map(|c| (c, world, depth + 1)));
            stack[first_child..].reverse();
        }

        // Render space is world space moved so that the scene's center is the origin: f32
        // then keeps its full precision for a scene placed far away (at 1e5 m, f32 steps
        // by 8 mm; near the origin by less than a micrometer).
        scene.render_origin = world_center(&meshes);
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
        let count = |f: &dyn Fn(&gltf::Material) -> bool| self.doc.materials().filter(|m| f(m)).count();
        let mut parts = Vec::new();
        let mut say = |n: usize, what: &str| {
            if n > 0 {
                parts.push(format!("{what} ({n})"));
            }
        };
        say(count(&|m| m.emissive_factor() != [0.0; 3] || m.emissive_texture().is_some()), "emission");
        say(count(&|m| m.normal_texture().is_some()), "normal textures");
        say(count(&|m| m.occlusion_texture().is_some()), "occlusion textures");
        say(
            count(&|m| m.pbr_metallic_roughness().metallic_roughness_texture().is_some()),
            "metallic-roughness textures",
        );
        say(count(&|m| m.alpha_mode() != gltf::material::AlphaMode::Opaque), "transparency, drawn opaque");
        say(self.doc.skins().count(), "skins, drawn in bind pose");
        say(self.doc.animations().count(), "animations, drawn at rest");
        say(
            self.doc.meshes().flat_map(|m| m.primitives()).filter(|p| p.morph_targets().next().is_some()).count(),
            "morph targets",
        );
        (!parts.is_empty()).then(|| format!("not rendered: {}", parts.join(", ")))
    }

    fn scene_extras(&self, gscene: &gltf::Scene, scene: &mut Scene) -> Result<(), LoadError> {
        let Some(extras) = self.extras(gscene.extras(), "scene")? else { return Ok(()) };
        if let Some(a) = extras.get("whitted_analytic") {
            let what = "scene extras.whitted_analytic";
            let sphere = a.get("sphere").ok_or_else(|| self.invalid(what, "it names no sphere"))?;
            let center = sphere
                .get("center")
                .and_then(Value::as_array)
                .filter(|c| c.len() == 3)
                .and_then(|c| c.iter().map(Value::as_f64).collect::<Option<Vec<f64>>>())
                .filter(|c| c.iter().all(|v| v.is_finite()))
                .ok_or_else(|| self.invalid(what, "sphere.center must be three finite numbers"))?;
            let radius = sphere
                .get("radius")
                .and_then(Value::as_f64)
                .filter(|r| r.is_finite() && *r > 0.0)
                .ok_or_else(|| self.invalid(what, "sphere.radius must be a positive number"))?;
            scene.analytic_sphere = Some(crate::scene::AnalyticSphere {
                center: glam::DVec3::new(center[0], center[1], center[2]),
                radius,
            });
        }
        let Some(w) = extras.get("whitted") else { return Ok(()) };
        let what = "scene extras.whitted";
        if let Some(a) = color_field(w, "ambient").map_err(|e| self.invalid(what, e))? {
            scene.ambient = a;
        }
        if let Some(b) = color_field(w, "background").map_err(|e| self.invalid(what, e))? {
            scene.background = b;
        }
        let dim = |key: &str| -> Result<Option<u32>, LoadError> {
            match w.get(key) {
                None => Ok(None),
                Some(v) => match v.as_u64() {
                    Some(n) if (1..=65536).contains(&n) => Ok(Some(n as u32)),
                    _ => Err(self.invalid(what, format!("{key} must be a whole number from 1 to 65536, not {v}"))),
                },
            }
        };
        scene.resolution = (dim("width")?, dim("height")?);
        Ok(())
    }

    fn extras(&self, extras: &gltf::json::Extras, what: &str) -> Result<Option<Value>, LoadError> {
        match extras {
            None => Ok(None),
            Some(raw) => serde_json::from_str(raw.get())
                .map(Some)
                .map_err(|e| self.invalid(what, format!("extras are not valid JSON: {e}"))),
        }
    }

    /// One primitive as an object-space mesh; what had to be fixed goes to `notes`.
    fn primitive(
        &self,
        primitive: &gltf::Primitive,
        uv_set: Option<u32>,
        what: &str,
        notes: &mut Vec<String>,
    ) -> Result<Mesh, LoadError> {
        use gltf::mesh::Mode;
        let positions = primitive
            .get(&gltf::Semantic::Positions)
            .ok_or_else(|| self.invalid(what, "has no POSITION attribute"))
            .and_then(|a| self.vec3s(&a, &format!("POSITION of {what}")))?;
        let n = positions.len() as u32;
        let indices = match primitive.indices() {
            Some(a) => self.indices(&a, &format!("indices of {what}"))?,
            None => (0..n).collect(),
        };
        let triangles: Vec<[u32; 3]> = match primitive.mode() {
            Mode::Triangles => {
                if indices.len() % 3 != 0 {
                    return Err(self.invalid(what, format!("has {} indices, not a multiple of 3", indices.len())));
                }
                indices.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect()
            }
            // Strips alternate winding; fans share the first vertex.
            Mode::TriangleStrip => (2..indices.len())
                .map(|i| {
                    if i % 2 == 0 {
                        [indices[i - 2], indices[i - 1], indices[i]]
                    } else {
                        [indices[i - 1], indices[i - 2], indices[i]]
                    }
                })
                .collect(),
            Mode::TriangleFan => (2..indices.len()).map(|i| [indices[0], indices[i - 1], indices[i]]).collect(),
            other => {
                return Err(LoadError::Unsupported {
                    path: self.name.into(),
                    what: format!("{what}: primitive mode {other:?} (only triangles are rendered)"),
                });
            }
        };
        let mut mesh = Mesh::new(positions, triangles).map_err(|e| self.invalid(what, e.to_string()))?;
        if let Some(a) = primitive.get(&gltf::Semantic::Normals) {
            // Normals are normalized; zero and non-finite ones become zero here and the
            // face normal is used where they would be interpolated.
            let values = self.components(&a, 3, &format!("NORMAL of {what}"))?;
            let normals: Vec<Vec3> = values
                .chunks_exact(3)
                .map(|c| Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32).normalize_or_zero())
                .collect();
            let unusable = normals.iter().filter(|n| **n == Vec3::ZERO).count();
            if unusable > 0 {
                notes.push(format!(
                    "accessor {} (NORMAL of {what}): {unusable} of {} normals are zero or not finite; the face normal is used there",
                    a.index(),
                    normals.len()
                ));
            }
            mesh = mesh.with_normals(normals).map_err(|e| self.invalid(what, e.to_string()))?;
        }
        if let Some(set) = uv_set
            && let Some(a) = primitive.get(&gltf::Semantic::TexCoords(set))
        {
            let uvs = self.vec2s(&a, &format!("TEXCOORD_{set} of {what}"))?;
            mesh = mesh.with_uvs(uvs).map_err(|e| self.invalid(what, e.to_string()))?;
        }
        Ok(mesh)
    }

    /// The materials, and for each the UV set its texture reads (None: no UVs needed).
    fn materials(&self) -> Result<(Vec<SceneMaterial>, Vec<Option<u32>>), LoadError> {
        let mut out = Vec::new();
        let mut uv_sets = Vec::new();
        for m in self.doc.materials() {
            let what = format!(
                "material {}{}",
                m.index().unwrap_or(0),
                m.name().map(|n| format!(" '{n}'")).unwrap_or_default()
            );
            let pbr = m.pbr_metallic_roughness();
            let [r, g, b, _] = pbr.base_color_factor();
            let mut material = material_from_pbr(Rgb::new(r, g, b), pbr.metallic_factor(), pbr.roughness_factor());
            material.name = m.name().unwrap_or("unnamed").to_string();
            if let Some(extras) = self.extras(m.extras(), &what)?
                && let Some(phong) = extras.get("whitted_phong")
            {
                apply_phong_extras(&mut material, phong)
                    .map_err(|e| self.invalid(format!("{what} extras.whitted_phong"), e))?;
            }
            let binding = pbr.base_color_texture().map(|info| {
                let transform = info.texture_transform();
                let tex_coord = transform.as_ref().and_then(|t| t.tex_coord()).unwrap_or(info.tex_coord());
                TextureBinding {
                    texture: info.texture().index(),
                    tex_coord,
                    transform: transform.map(|t| texture_transform_matrix(t.offset(), t.rotation(), t.scale())),
                }
            });
            uv_sets.push(binding.as_ref().map(|b| b.tex_coord));
            out.push(SceneMaterial { material, base_color_texture: binding });
        }
        uv_sets.push(None); // the default material
        Ok((out, uv_sets))
    }

    /// Decodes the textures that materials use; the bindings' indices are rewritten to
    /// index the returned list.
    fn textures(&self, materials: &[SceneMaterial]) -> Result<Vec<Texture>, LoadError> {
        let used: std::collections::BTreeSet<usize> =
            materials.iter().filter_map(|m| m.base_color_texture.as_ref()).map(|b| b.texture).collect();
        let mut decoded = Vec::new();
        for texture in self.doc.textures() {
            if !used.contains(&texture.index()) {
                decoded.push(None);
                continue;
            }
            decoded.push(Some(self.texture(&texture)?));
        }
        // Keep the glTF indexing: unused textures become a 1x1 white placeholder.
        Ok(decoded
            .into_iter()
            .map(|t| {
                t.unwrap_or(Texture {
                    width: 1,
                    height: 1,
                    texels: vec![Rgb::WHITE],
                    wrap_s: Wrap::Repeat,
                    wrap_t: Wrap::Repeat,
                })
            })
            .collect())
    }

    fn texture(&self, texture: &gltf::Texture) -> Result<Texture, LoadError> {
        let image = texture.source();
        let what = format!("image {}{}", image.index(), image.name().map(|n| format!(" '{n}'")).unwrap_or_default());
        let bytes = match image.source() {
            gltf::image::Source::View { view, .. } => self.view_bytes(&view, &what)?.to_vec(),
            gltf::image::Source::Uri { uri, .. } => self.read_uri(uri, &what)?,
        };
        let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|e| self.invalid(&what, format!("cannot read: {e}")))?;
        let mut limits = image::Limits::default();
        limits.max_image_width = Some(MAX_TEXTURE_SIDE);
        limits.max_image_height = Some(MAX_TEXTURE_SIDE);
        reader.limits(limits);
        let decoded = reader.decode().map_err(|e| self.invalid(&what, format!("cannot decode: {e}")))?.to_rgb8();
        let lut: Vec<f32> = (0..256).map(|v| srgb_to_linear(v as f32 / 255.0)).collect();
        let texels =
            decoded.pixels().map(|p| Rgb::new(lut[p[0] as usize], lut[p[1] as usize], lut[p[2] as usize])).collect();
        let wrap = |mode| match mode {
            gltf::texture::WrappingMode::Repeat => Wrap::Repeat,
            gltf::texture::WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
            gltf::texture::WrappingMode::ClampToEdge => Wrap::ClampToEdge,
        };
        let sampler = texture.sampler();
        Ok(Texture {
            width: decoded.width() as usize,
            height: decoded.height() as usize,
            texels,
            wrap_s: wrap(sampler.wrap_s()),
            wrap_t: wrap(sampler.wrap_t()),
        })
    }

    fn camera(&self, camera: &gltf::Camera, world: &Mat4, what: &str) -> Result<Camera, LoadError> {
        let name = camera.name().unwrap_or("camera").to_string();
        let (projection, aspect) = match camera.projection() {
            gltf::camera::Projection::Perspective(p) => {
                let yfov = p.yfov();
                if !(yfov > 0.0 && yfov < std::f32::consts::PI) {
                    return Err(self.invalid(what, format!("camera yfov {yfov} is not in (0, pi)")));
                }
                (Projection::Perspective { yfov }, p.aspect_ratio().filter(|a| a.is_finite() && *a > 0.0))
            }
            gltf::camera::Projection::Orthographic(o) => {
                let (xmag, ymag) = (o.xmag().abs(), o.ymag().abs());
                if !(ymag > 0.0 && ymag.is_finite()) {
                    return Err(self.invalid(what, format!("orthographic ymag {} is not positive", o.ymag())));
                }
                (Projection::Orthographic { ymag }, Some(xmag / ymag).filter(|a| a.is_finite() && *a > 0.0))
            }
        };
        Camera::from_transform(name, world, projection, aspect)
            .ok_or_else(|| self.invalid(what, "camera transform is degenerate"))
    }

    fn light(
        &self,
        light: &gltf::khr_lights_punctual::Light,
        world: &Mat4,
        what: &str,
    ) -> Result<(Light, String), LoadError> {
        let name = light.name().map_or_else(|| format!("light {}", light.index()), str::to_string);
        let what = format!("{what} light {} '{name}'", light.index());
        let intensity = light.intensity();
        let color = Rgb::from_array(light.color());
        let non_negative = intensity >= 0.0 && color.r >= 0.0 && color.g >= 0.0 && color.b >= 0.0;
        if !(non_negative && intensity.is_finite() && color.is_finite()) {
            return Err(self.invalid(
                what,
                format!("intensity {intensity} and color {:?} must be finite and not negative", light.color()),
            ));
        }
        let range = light.range();
        if range.is_some_and(|r| r.is_nan() || r <= 0.0) {
            return Err(self.invalid(what, format!("range {range:?} must be positive")));
        }
        let position = world.transform_point3(Vec3::ZERO);
        let direction = world.transform_vector3(Vec3::NEG_Z).normalize_or_zero();
        let emitter = match light.kind() {
            Kind::Point => Emitter::Point { position, range },
            Kind::Directional => Emitter::Directional { direction },
            Kind::Spot { inner_cone_angle, outer_cone_angle } => {
                if !(0.0..=std::f32::consts::FRAC_PI_2).contains(&outer_cone_angle)
                    || !(0.0..=outer_cone_angle).contains(&inner_cone_angle)
                {
                    return Err(self.invalid(what, format!("spot cone angles inner {inner_cone_angle}, outer {outer_cone_angle} need 0 <= inner <= outer <= pi/2")));
                }
                Emitter::Spot {
                    position,
                    direction,
                    cos_inner: inner_cone_angle.cos(),
                    cos_outer: outer_cone_angle.cos(),
                    range,
                }
            }
        };
        if !position.is_finite() || direction == Vec3::ZERO {
            return Err(self.invalid(what, "the light's node transform is degenerate"));
        }
        let mut l = Light::from_emitter(emitter, color * intensity);
        if let Some(extras) = self.extras(light.extras(), &what)?
            && let Some(wl) = extras.get("whitted_light")
        {
            let scale = |key| color_field(wl, key).map_err(|e| self.invalid(format!("{what} extras.whitted_light"), e));
            let base = color * intensity;
            if let Some(a) = scale("ambient")? {
                l.ambient = base * a;
            }
            if let Some(d) = scale("diffuse")? {
                l.diffuse = base * d;
            }
            if let Some(s) = scale("specular")? {
                l.specular = base * s;
            }
        }
        Ok((l, name))
    }
}

/// The center of the bounds of every vertex in world space (f64), or the origin for a
/// scene without meshes.
fn world_center(meshes: &[(Mesh, DMat4)]) -> DVec3 {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for (mesh, world) in meshes {
        for p in &mesh.positions {
            let q = world.transform_point3(p.as_dvec3());
            lo = lo.min(q);
            hi = hi.max(q);
        }
    }
    if lo.is_finite() && hi.is_finite() { (lo + hi) * 0.5 } else { DVec3::ZERO }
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

/// Phong parameters from glTF's metallic-roughness (docs/materials.md):
/// `kd = base (1 - metallic)`, `ks = mix(0.04, base, metallic)`,
/// `n = 2 / roughness^4 - 2` clamped to [1, 10000], `kr = base metallic (1 - roughness)^2`,
/// `ka = kd`.
pub fn material_from_pbr(base: Rgb, metallic: f32, roughness: f32) -> Material {
    let metallic = metallic.clamp(0.0, 1.0);
    let roughness = roughness.clamp(0.0, 1.0);
    let kd = base * (1.0 - metallic);
    let ks = Rgb::grey(0.04) * (1.0 - metallic) + base * metallic;
    let alpha2 = (roughness * roughness).powi(2).max(1e-12);
    let shininess = (2.0 / alpha2 - 2.0).clamp(1.0, 10000.0);
    let kr = base * (metallic * (1.0 - roughness).powi(2));
    Material { name: String::new(), reflectance: Reflectance { ka: kd, kd, ks, shininess, model: Model::Phong }, kr }
}

/// `extras.whitted_phong` overrides; `ka` follows the final `kd` unless given.
fn apply_phong_extras(material: &mut Material, phong: &Value) -> Result<(), String> {
    let r = &mut material.reflectance;
    let ka = color_field(phong, "ka")?;
    if let Some(kd) = color_field(phong, "kd")? {
        r.kd = kd;
        r.ka = kd;
    }
    if let Some(ka) = ka {
        r.ka = ka;
    }
    if let Some(ks) = color_field(phong, "ks")? {
        r.ks = ks;
    }
    if let Some(kr) = color_field(phong, "kr")? {
        material.kr = kr;
    }
    if let Some(n) = phong.get("shininess") {
        match n.as_f64() {
            Some(n) if n >= 0.0 && n.is_finite() => r.shininess = n as f32,
            _ => return Err(format!("shininess must be a number >= 0, not {n}")),
        }
    }
    if let Some(model) = phong.get("model") {
        r.model = match model.as_str() {
            Some("phong") => Model::Phong,
            Some("blinn") | Some("blinn-phong") => Model::Blinn,
            _ => return Err(format!("model must be \"phong\" or \"blinn\", not {model}")),
        };
    }
    Ok(())
}

/// A color field: `[r, g, b]` or one number for grey; finite and not negative.
fn color_field(object: &Value, key: &str) -> Result<Option<Rgb>, String> {
    let Some(v) = object.get(key) else { return Ok(None) };
    let bad = || format!("{key} must be a number or [r, g, b] of numbers >= 0, not {v}");
    let color = match v {
        Value::Number(n) => Rgb::grey(n.as_f64().ok_or_else(bad)? as f32),
        Value::Array(a) if a.len() == 3 => {
            let c: Option<Vec<f32>> = a.iter().map(|x| x.as_f64().map(|x| x as f32)).collect();
            let c = c.ok_or_else(bad)?;
            Rgb::new(c[0], c[1], c[2])
        }
        _ => return Err(bad()),
    };
    if !color.is_finite() || color.r < 0.0 || color.g < 0.0 || color.b < 0.0 {
        return Err(bad());
    }
    Ok(Some(color))
}

/// KHR_texture_transform: `T(offset) R(rotation) S(scale)` as a 2x3 matrix.
fn texture_transform_matrix(offset: [f32; 2], rotation: f32, scale: [f32; 2]) -> [[f32; 3]; 2] {
    let (s, c) = rotation.sin_cos();
    [[c * scale[0], s * scale[1], offset[0]], [-s * scale[0], c * scale[1], offset[1]]]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A glTF file with one buffer of `floats` (f32, little-endian) then `indices` (u16)
    /// as a data URI, and the given JSON members spliced in.
    fn gltf_with(floats: &[f32], indices: &[u16], members: &str) -> Vec<u8> {
        let mut bytes: Vec<u8> = floats.iter().flat_map(|f| f.to_le_bytes()).collect();
        bytes.extend(indices.iter().flat_map(|i| i.to_le_bytes()));
        let b64 = base64::engine::general_purpose::STANDARD.encode(&bytes);
        format!(
            r#"{{"asset": {{"version": "2.0"}}, {members},
            "buffers": [{{"byteLength": {}, "uri": "data:application/octet-stream;base64,{b64}"}}]}}"#,
            bytes.len()
        )
        .into_bytes()
    }

    /// A render-space point back in the file's world space.
    fn world(scene: &Scene, p: Vec3) -> Vec3 {
        (p.as_dvec3() + scene.render_origin).as_vec3()
    }

    const TRIANGLE: [f32; 9] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];

    fn triangle_file(nodes: &str, extra: &str) -> Vec<u8> {
        gltf_with(
            &TRIANGLE,
            &[],
            &format!(
                r#""scene": 0, "scenes": [{{"nodes": [0]}}], "nodes": {nodes},
                "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}}}]}}],
                "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                               "min": [0, 0, 0], "max": [1, 1, 0]}}],
                "bufferViews": [{{"buffer": 0, "byteLength": 36}}] {extra}"#
            ),
        )
    }

    #[test]
    fn node_transforms_compose_parent_first() {
        // The parent translates by (10, 0, 0) and scales by 2; the child translates by
        // (0, 1, 0) in the parent's frame: a vertex (1, 0, 0) lands at (12, 2, 0).
        let file = triangle_file(
            r#"[{"translation": [10, 0, 0], "scale": [2, 2, 2], "children": [1]}, {"translation": [0, 1, 0], "mesh": 0}]"#,
            "",
        );
        let scene = load_slice(&file, "t.gltf", None).unwrap();
        assert_eq!(scene.meshes.len(), 1);
        assert_eq!(world(&scene, scene.meshes[0].positions[1]), Vec3::new(12.0, 2.0, 0.0));
        // Render space is centered on the scene's bounds, (10..12, 2..4, 0).
        assert_eq!(scene.render_origin, DVec3::new(11.0, 3.0, 0.0));
        assert_eq!(scene.meshes[0].instance, 1);
    }

    #[test]
    fn cameras_and_lights_take_their_node_transforms() {
        // Rotation of 90 degrees about +X maps -Z to +Y: the light shines up, the camera
        // looks up.
        let q = std::f32::consts::FRAC_1_SQRT_2;
        let nodes = format!(
            r#"[{{"mesh": 0, "children": [1, 2]}},
               {{"camera": 0, "translation": [0, 0, 5], "rotation": [{q}, 0, 0, {q}]}},
               {{"rotation": [{q}, 0, 0, {q}], "translation": [1, 2, 3],
                 "extensions": {{"KHR_lights_punctual": {{"light": 0}}}}}}]"#
        );
        let extra = r#", "cameras": [{"type": "perspective", "perspective": {"yfov": 0.5, "znear": 0.1, "aspectRatio": 2.0}}],
            "extensionsUsed": ["KHR_lights_punctual"],
            "extensions": {"KHR_lights_punctual": {"lights": [
                {"type": "spot", "color": [1, 0.5, 0.25], "intensity": 4, "range": 10,
                 "spot": {"innerConeAngle": 0.1, "outerConeAngle": 0.2},
                 "extras": {"whitted_light": {"ambient": 0.5, "specular": [0, 1, 0]}}}]}}"#;
        let scene = load_slice(&triangle_file(&nodes, extra), "t.gltf", None).unwrap();
        let cam = &scene.cameras[0];
        assert!((cam.forward - Vec3::Y).length() < 1e-6);
        assert_eq!((cam.projection, cam.aspect_ratio), (Projection::Perspective { yfov: 0.5 }, Some(2.0)));
        let light = &scene.lights[0];
        let Emitter::Spot { position, direction, range, .. } = light.emitter else { panic!("a spot light") };
        assert!((world(&scene, position) - Vec3::new(1.0, 2.0, 3.0)).length() < 1e-6);
        assert!((direction - Vec3::Y).length() < 1e-6);
        assert_eq!(range, Some(10.0));
        assert_eq!(light.diffuse, Rgb::new(4.0, 2.0, 1.0));
        assert_eq!(light.ambient, Rgb::new(2.0, 1.0, 0.5));
        assert_eq!(light.specular, Rgb::new(0.0, 2.0, 0.0));
    }

    /// `--camera I` counts camera nodes in document order, depth first.
    #[test]
    fn cameras_come_in_document_order() {
        let nodes =
            r#"[{"mesh": 0, "children": [1, 3]}, {"camera": 0, "children": [2]}, {"camera": 1}, {"camera": 2}]"#;
        let extra = r#", "cameras": [
            {"name": "first", "type": "perspective", "perspective": {"yfov": 0.5, "znear": 0.1}},
            {"name": "second", "type": "orthographic", "orthographic": {"xmag": 1, "ymag": 1, "znear": 0.1, "zfar": 10}},
            {"name": "third", "type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.1}}]"#;
        let scene = load_slice(&triangle_file(nodes, extra), "t.gltf", None).unwrap();
        let names: Vec<&str> = scene.cameras.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["first", "second", "third"]);
    }

    #[test]
    fn glb_binary_chunk_is_read() {
        let bin: Vec<u8> = TRIANGLE.iter().flat_map(|f| f.to_le_bytes()).collect();
        let json = r#"{"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
            "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
            "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}],
            "bufferViews": [{"buffer": 0, "byteLength": 36}], "buffers": [{"byteLength": 36}]}"#;
        let mut json = json.as_bytes().to_vec();
        json.resize(json.len().div_ceil(4) * 4, b' ');
        let mut glb = Vec::new();
        glb.extend(b"glTF");
        glb.extend(2u32.to_le_bytes());
        glb.extend(((12 + 8 + json.len() + 8 + bin.len()) as u32).to_le_bytes());
        glb.extend((json.len() as u32).to_le_bytes());
        glb.extend(b"JSON");
        glb.extend(&json);
        glb.extend((bin.len() as u32).to_le_bytes());
        glb.extend(b"BIN\0");
        glb.extend(&bin);
        let scene = load_slice(&glb, "t.glb", None).unwrap();
        assert_eq!(world(&scene, scene.meshes[0].positions[2]), Vec3::Y);
    }

    #[test]
    fn strips_and_fans_become_triangles() {
        let quad = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0];
        for (mode, expected) in [(5, vec![[0, 1, 2], [2, 1, 3]]), (6, vec![[0, 1, 2], [0, 2, 3]])] {
            let file = gltf_with(
                &quad,
                &[],
                &format!(
                    r#""scenes": [{{"nodes": [0]}}], "nodes": [{{"mesh": 0}}],
                    "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}, "mode": {mode}}}]}}],
                    "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}}],
                    "bufferViews": [{{"buffer": 0, "byteLength": 48}}]"#
                ),
            );
            assert_eq!(load_slice(&file, "t.gltf", None).unwrap().meshes[0].indices, expected, "mode {mode}");
        }
    }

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

    /// A triangle whose material, light and scene carry the given `extras` (JSON, or ""
    /// for none).
    fn extras_file(material: &str, light: &str, scene: &str) -> Vec<u8> {
        let extras = |e: &str| if e.is_empty() { String::new() } else { format!(r#", "extras": {e}"#) };
        let (material, light, scene) = (extras(material), extras(light), extras(scene));
        gltf_with(
            &TRIANGLE,
            &[],
            &format!(
                r#""scene": 0, "scenes": [{{"nodes": [0] {scene}}}],
                "nodes": [{{"mesh": 0, "extensions": {{"KHR_lights_punctual": {{"light": 0}}}}}}],
                "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}, "material": 0}}]}}],
                "materials": [{{"name": "m" {material}}}],
                "extensionsUsed": ["KHR_lights_punctual"],
                "extensions": {{"KHR_lights_punctual": {{"lights": [{{"name": "l", "type": "point" {light}}}]}}}},
                "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                               "min": [0, 0, 0], "max": [1, 1, 0]}}],
                "bufferViews": [{{"buffer": 0, "byteLength": 36}}]"#
            ),
        )
    }

    /// The whole message for a file, or "ok".
    fn message(file: &[u8]) -> String {
        load_slice(file, "bad.gltf", None).map_or_else(|e| e.to_string(), |_| "ok".into())
    }

    fn check_material(extras: &str, expected: &str) {
        assert_eq!(message(&extras_file(extras, "", "")), expected, "material extras {extras}");
    }

    fn check_light(extras: &str, expected: &str) {
        assert_eq!(message(&extras_file("", extras, "")), expected, "light extras {extras}");
    }

    fn check_scene(extras: &str, expected: &str) {
        assert_eq!(message(&extras_file("", "", extras)), expected, "scene extras {extras}");
    }

    #[test]
    fn material_extras_messages() {
        let phong = "bad.gltf: material 0 'm' extras.whitted_phong";
        check_material(
            r#"{"whitted_phong": {"kd": [0.1, -1, 0.3]}}"#,
            &format!("{phong} kd must be a number or [r, g, b] of numbers >= 0, not [0.1,-1,0.3]"),
        );
        check_material(
            r#"{"whitted_phong": {"ka": "red"}}"#,
            &format!("{phong} ka must be a number or [r, g, b] of numbers >= 0, not \"red\""),
        );
        check_material(
            r#"{"whitted_phong": {"ks": [1, 2]}}"#,
            &format!("{phong} ks must be a number or [r, g, b] of numbers >= 0, not [1,2]"),
        );
        check_material(
            r#"{"whitted_phong": {"ks": [1, 2, 3, 4]}}"#,
            &format!("{phong} ks must be a number or [r, g, b] of numbers >= 0, not [1,2,3,4]"),
        );
        check_material(
            r#"{"whitted_phong": {"kr": null}}"#,
            &format!("{phong} kr must be a number or [r, g, b] of numbers >= 0, not null"),
        );
        check_material(
            r#"{"whitted_phong": {"kr": -0.5}}"#,
            &format!("{phong} kr must be a number or [r, g, b] of numbers >= 0, not -0.5"),
        );
        check_material(
            r#"{"whitted_phong": {"kd": [0.1, "x", 0.3]}}"#,
            &format!("{phong} kd must be a number or [r, g, b] of numbers >= 0, not [0.1,\"x\",0.3]"),
        );
        check_material(
            r#"{"whitted_phong": {"kd": {"r": 1}}}"#,
            &format!("{phong} kd must be a number or [r, g, b] of numbers >= 0, not {{\"r\":1}}"),
        );
        // 1e39 is finite in JSON but not as f32.
        check_material(
            r#"{"whitted_phong": {"kd": 1e39}}"#,
            &format!("{phong} kd must be a number or [r, g, b] of numbers >= 0, not 1e+39"),
        );
        // Fields are checked in the order ka, kd, ks, kr, shininess, model.
        check_material(
            r#"{"whitted_phong": {"kd": -1, "ka": -2}}"#,
            &format!("{phong} ka must be a number or [r, g, b] of numbers >= 0, not -2"),
        );
        check_material(
            r#"{"whitted_phong": {"model": 1, "shininess": -1}}"#,
            &format!("{phong} shininess must be a number >= 0, not -1"),
        );
        check_material(
            r#"{"whitted_phong": {"shininess": "high"}}"#,
            &format!("{phong} shininess must be a number >= 0, not \"high\""),
        );
        check_material(
            r#"{"whitted_phong": {"shininess": null}}"#,
            &format!("{phong} shininess must be a number >= 0, not null"),
        );
        check_material(
            r#"{"whitted_phong": {"model": "cook-torrance"}}"#,
            &format!("{phong} model must be \"phong\" or \"blinn\", not \"cook-torrance\""),
        );
        check_material(
            r#"{"whitted_phong": {"model": 3}}"#,
            &format!("{phong} model must be \"phong\" or \"blinn\", not 3"),
        );
        check_material(
            r#"{"whitted_phong": {"model": "Phong"}}"#,
            &format!("{phong} model must be \"phong\" or \"blinn\", not \"Phong\""),
        );
        // A number JSON cannot hold as f64, anywhere in the extras.
        check_material(
            r#"{"other": 1e400}"#,
            "bad.gltf: material 0 'm' extras are not valid JSON: number out of range at line 1 column 15",
        );
        // Unknown keys, and sections or extras that are not objects, are accepted.
        for ok in [
            r#"{"whitted_phong": {"kd": 0.5, "ka": [0, 0.1, 0.2], "ks": 1, "kr": 0, "shininess": 1e39, "model": "blinn-phong", "other": "x"}}"#,
            r#"{"whitted_phong": {"model": "blinn", "shininess": 0}}"#,
            r#"{"whitted_phong": 5}"#,
            r#"{"whitted_phong": [0.5, -1]}"#,
            r#"{"whitted_phong": null}"#,
            r#"{"whitted_phong": {}}"#,
            r#"{"whitted_light": {"ambient": -1}, "whitted": {"width": 0}}"#,
            "[1, 2]",
            "\"phong\"",
            "null",
        ] {
            check_material(ok, "ok");
        }
    }

    #[test]
    fn light_extras_messages() {
        let light = "bad.gltf: node 0 light 0 'l' extras.whitted_light";
        check_light(
            r#"{"whitted_light": {"ambient": -1}}"#,
            &format!("{light} ambient must be a number or [r, g, b] of numbers >= 0, not -1"),
        );
        check_light(
            r#"{"whitted_light": {"diffuse": "x"}}"#,
            &format!("{light} diffuse must be a number or [r, g, b] of numbers >= 0, not \"x\""),
        );
        check_light(
            r#"{"whitted_light": {"specular": [1, 1]}}"#,
            &format!("{light} specular must be a number or [r, g, b] of numbers >= 0, not [1,1]"),
        );
        check_light(
            r#"{"whitted_light": {"specular": -1, "diffuse": -2, "ambient": null}}"#,
            &format!("{light} ambient must be a number or [r, g, b] of numbers >= 0, not null"),
        );
        check_light(
            r#"{"whitted_light": {"specular": -1, "diffuse": -2}}"#,
            &format!("{light} diffuse must be a number or [r, g, b] of numbers >= 0, not -2"),
        );
        check_light(
            r#"{"x": [1e400]}"#,
            "bad.gltf: node 0 light 0 'l' extras are not valid JSON: number out of range at line 1 column 12",
        );
        for ok in [
            r#"{"whitted_light": {"ambient": 0.5, "diffuse": [1, 0, 1], "specular": 0, "other": -1}}"#,
            r#"{"whitted_light": [1, 2, 3]}"#,
            r#"{"whitted_light": 1}"#,
            r#"{"whitted_phong": {"kd": -1}}"#,
            "3",
        ] {
            check_light(ok, "ok");
        }
    }

    #[test]
    fn scene_extras_messages() {
        let whitted = "bad.gltf: scene extras.whitted";
        check_scene(
            r#"{"whitted": {"ambient": -1}}"#,
            &format!("{whitted} ambient must be a number or [r, g, b] of numbers >= 0, not -1"),
        );
        check_scene(
            r#"{"whitted": {"background": [1, 2, 3, 4]}}"#,
            &format!("{whitted} background must be a number or [r, g, b] of numbers >= 0, not [1,2,3,4]"),
        );
        check_scene(
            r#"{"whitted": {"background": -1, "ambient": "x"}}"#,
            &format!("{whitted} ambient must be a number or [r, g, b] of numbers >= 0, not \"x\""),
        );
        check_scene(
            r#"{"whitted": {"width": 0}}"#,
            &format!("{whitted} width must be a whole number from 1 to 65536, not 0"),
        );
        check_scene(
            r#"{"whitted": {"width": 65537}}"#,
            &format!("{whitted} width must be a whole number from 1 to 65536, not 65537"),
        );
        check_scene(
            r#"{"whitted": {"width": 64.0}}"#,
            &format!("{whitted} width must be a whole number from 1 to 65536, not 64.0"),
        );
        check_scene(
            r#"{"whitted": {"width": -3}}"#,
            &format!("{whitted} width must be a whole number from 1 to 65536, not -3"),
        );
        check_scene(
            r#"{"whitted": {"height": "x"}}"#,
            &format!("{whitted} height must be a whole number from 1 to 65536, not \"x\""),
        );
        check_scene(
            r#"{"whitted": {"height": null}}"#,
            &format!("{whitted} height must be a whole number from 1 to 65536, not null"),
        );
        check_scene(
            r#"{"whitted": {"height": 0, "width": 0, "background": -1}}"#,
            &format!("{whitted} background must be a number or [r, g, b] of numbers >= 0, not -1"),
        );
        check_scene(
            r#"{"whitted": {"height": 0, "width": 0}}"#,
            &format!("{whitted} width must be a whole number from 1 to 65536, not 0"),
        );
        let analytic = "bad.gltf: scene extras.whitted_analytic";
        check_scene(r#"{"whitted_analytic": null}"#, &format!("{analytic} it names no sphere"));
        check_scene(r#"{"whitted_analytic": {}}"#, &format!("{analytic} it names no sphere"));
        check_scene(
            r#"{"whitted_analytic": [{"center": [0, 0, 0], "radius": 1}]}"#,
            &format!("{analytic} it names no sphere"),
        );
        check_scene(
            r#"{"whitted_analytic": {"sphere": null}}"#,
            &format!("{analytic} sphere.center must be three finite numbers"),
        );
        check_scene(
            r#"{"whitted_analytic": {"sphere": [[0, 0, 0], 1]}}"#,
            &format!("{analytic} sphere.center must be three finite numbers"),
        );
        check_scene(
            r#"{"whitted_analytic": {"sphere": {"center": [0, 0], "radius": 1}}}"#,
            &format!("{analytic} sphere.center must be three finite numbers"),
        );
        check_scene(
            r#"{"whitted_analytic": {"sphere": {"center": [0, 0, "1"], "radius": 1}}}"#,
            &format!("{analytic} sphere.center must be three finite numbers"),
        );
        check_scene(
            r#"{"whitted_analytic": {"sphere": {"center": [0, 0, 0]}}}"#,
            &format!("{analytic} sphere.radius must be a positive number"),
        );
        check_scene(
            r#"{"whitted_analytic": {"sphere": {"center": [0, 0, 0], "radius": 0}}}"#,
            &format!("{analytic} sphere.radius must be a positive number"),
        );
        check_scene(
            r#"{"whitted_analytic": {"sphere": {"center": [0, 0, 0], "radius": -1}}}"#,
            &format!("{analytic} sphere.radius must be a positive number"),
        );
        check_scene(
            r#"{"whitted_analytic": {"sphere": {"center": [0, 0, 0], "radius": "1"}}}"#,
            &format!("{analytic} sphere.radius must be a positive number"),
        );
        // The analytic sphere is read before `whitted`.
        check_scene(r#"{"whitted": {"width": 0}, "whitted_analytic": {}}"#, &format!("{analytic} it names no sphere"));
        check_scene(
            r#"{"whitted": {"width": 1e400}}"#,
            "bad.gltf: scene extras are not valid JSON: number out of range at line 1 column 27",
        );
        for ok in [
            r#"{"whitted": {"ambient": 0.1, "background": [0, 0.5, 1], "width": 1, "height": 65536, "other": -1}}"#,
            r#"{"whitted": [1, 2]}"#,
            r#"{"whitted": null}"#,
            r#"{"whitted_analytic": {"sphere": {"center": [0, 0, 0], "radius": 1e300, "other": 1}, "other": 2}}"#,
            "[]",
        ] {
            check_scene(ok, "ok");
        }
    }

    /// Extras that are accepted but not objects change nothing; fields are applied.
    #[test]
    fn extras_values_land_in_the_scene() {
        let load = |m: &str, l: &str, s: &str| load_slice(&extras_file(m, l, s), "t.gltf", None).unwrap();
        let pbr = load("", "", "");
        for ignored in [r#"{"whitted_phong": [0.5, 0.5]}"#, r#"{"whitted_phong": 5}"#, "[1]"] {
            assert_eq!(load(ignored, "", "").materials, pbr.materials, "{ignored}");
        }
        let scene = load(
            r#"{"whitted_phong": {"ka": [0, 0.1, 0.2], "kd": 0.5, "shininess": 7, "model": "blinn-phong"}}"#,
            r#"{"whitted_light": {"ambient": [1, 2, 3], "specular": 0}}"#,
            r#"{"whitted": {"ambient": 0.25, "background": [0, 0.5, 1], "height": 300},
                "whitted_analytic": {"sphere": {"center": [1, 2, 3], "radius": 0.5}}}"#,
        );
        let r = &scene.materials[0].material.reflectance;
        assert_eq!((r.ka, r.kd, r.shininess, r.model), (Rgb::new(0.0, 0.1, 0.2), Rgb::grey(0.5), 7.0, Model::Blinn));
        let light = &scene.lights[0];
        assert_eq!((light.ambient, light.diffuse, light.specular), (Rgb::new(1.0, 2.0, 3.0), Rgb::WHITE, Rgb::BLACK));
        assert_eq!((scene.ambient, scene.background), (Rgb::grey(0.25), Rgb::new(0.0, 0.5, 1.0)));
        assert_eq!(scene.resolution, (None, Some(300)));
        let sphere = scene.analytic_sphere.unwrap();
        assert_eq!((sphere.center + scene.render_origin, sphere.radius), (DVec3::new(1.0, 2.0, 3.0), 0.5));
    }

    #[test]
    fn pbr_mapping_end_points() {
        let base = Rgb::new(0.8, 0.4, 0.2);
        let dielectric = material_from_pbr(base, 0.0, 1.0);
        assert_eq!(dielectric.reflectance.kd, base);
        assert_eq!(dielectric.reflectance.ks, Rgb::grey(0.04));
        assert_eq!(dielectric.reflectance.shininess, 1.0);
        assert_eq!(dielectric.kr, Rgb::BLACK);
        let mirror = material_from_pbr(base, 1.0, 0.0);
        assert_eq!(mirror.reflectance.kd, Rgb::BLACK);
        assert_eq!(mirror.reflectance.ks, base);
        assert_eq!(mirror.reflectance.shininess, 10000.0);
        assert_eq!(mirror.kr, base);
        // roughness 0.5: alpha = 0.25, n = 2/0.0625 - 2 = 30.
        assert_eq!(material_from_pbr(base, 0.0, 0.5).reflectance.shininess, 30.0);
    }

    #[test]
    fn extras_override_and_ka_follows_kd() {
        let mut m = material_from_pbr(Rgb::WHITE, 0.0, 1.0);
        let extras: Value =
            serde_json::from_str(r#"{"kd": [0.1, 0.2, 0.3], "ks": 0.5, "shininess": 50, "kr": 0.9, "model": "blinn"}"#)
                .unwrap();
        apply_phong_extras(&mut m, &extras).unwrap();
        assert_eq!(m.reflectance.kd, Rgb::new(0.1, 0.2, 0.3));
        assert_eq!(m.reflectance.ka, Rgb::new(0.1, 0.2, 0.3));
        assert_eq!(m.reflectance.ks, Rgb::grey(0.5));
        assert_eq!(m.reflectance.shininess, 50.0);
        assert_eq!(m.kr, Rgb::grey(0.9));
        assert_eq!(m.reflectance.model, Model::Blinn);
        let bad: Value = serde_json::from_str(r#"{"kd": [0.1, -1, 0.3]}"#).unwrap();
        assert!(apply_phong_extras(&mut m, &bad).unwrap_err().contains("kd"));
    }

    #[test]
    fn texture_transform_identity_and_offset() {
        let m = texture_transform_matrix([0.5, 0.25], 0.0, [2.0, 1.0]);
        assert_eq!(m, [[2.0, 0.0, 0.5], [0.0, 1.0, 0.25]]);
    }
}
