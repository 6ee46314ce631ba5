//! Bytes: buffers from the GLB chunk, `data:` URIs or files confined to the scene's
//! folder; buffer views and accessors read with every range checked.

use std::borrow::Cow;
use std::path::Path;

use base64::Engine as _;
use glam::{Vec2, Vec3};
use gltf::accessor::DataType;

use super::Loader;
use crate::error::LoadError;

/// The largest accessor whitted reads (elements).
const MAX_COUNT: usize = 1 << 28;
/// The largest external file whitted reads.
const MAX_FILE_BYTES: u64 = 4 << 30;

impl Loader<'_> {
    pub(super) fn load_buffers<'b>(&self, blob: Option<Cow<'b, [u8]>>) -> Result<Vec<Cow<'b, [u8]>>, LoadError> {
        self.doc
            .buffers()
            .map(|buffer| {
                let what = format!("buffer {}", buffer.index());
                let data = match buffer.source() {
                    // Cloning a borrowed chunk copies no bytes.
                    gltf::buffer::Source::Bin => blob
                        .clone()
                        .ok_or_else(|| self.invalid(&what, "refers to the GLB binary chunk, which is missing"))?,
                    gltf::buffer::Source::Uri(uri) => Cow::Owned(self.read_uri(uri, &what)?),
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
    pub(super) fn read_uri(&self, uri: &str, what: &str) -> Result<Vec<u8>, LoadError> {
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
        // `..` is allowed where the path, read word by word, ends inside the scene's folder
        // (`../scenes/a.bin` from scenes/); links are checked on the canonical path below.
        let mut depth = 0i64;
        let mut outside = false;
        let mut rooted = false;
        for c in relative.components() {
            match c {
                std::path::Component::Normal(_) => depth += 1,
                std::path::Component::CurDir => {}
                std::path::Component::ParentDir => depth -= 1,
                std::path::Component::RootDir | std::path::Component::Prefix(_) => rooted = true,
            }
            outside |= depth < 0;
        }
        let escapes = rooted || (outside && !self.returns_inside(relative));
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
        let bytes = std::fs::read(&canonical).map_err(io)?;
        self.files_read.borrow_mut().push(canonical);
        Ok(bytes)
    }

    /// Whether `relative`, which climbs above the scene's folder on the way, ends inside it
    /// (`../scenes/a.bin` from scenes/), read word by word from the folder's canonical
    /// path.
    fn returns_inside(&self, relative: &Path) -> bool {
        let Some(base) = &self.base_dir else { return false };
        let mut path = base.clone();
        for c in relative.components() {
            match c {
                std::path::Component::Normal(name) => path.push(name),
                std::path::Component::ParentDir => {
                    if !path.pop() {
                        return false;
                    }
                }
                std::path::Component::CurDir => {}
                _ => return false,
            }
        }
        path.starts_with(base) && path != *base
    }

    /// The bytes of a buffer view, checked against its buffer.
    pub(super) fn view_bytes(&self, view: &gltf::buffer::View, what: &str) -> Result<&[u8], LoadError> {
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

    /// All components of an accessor, `count * n` values, each decoded as f64 (exact for
    /// f32 and u32; normalized integers mapped to [0, 1] or [-1, 1]) and stored as
    /// `convert` makes it (no f64 copy of the accessor is kept). Sparse substitution
    /// applied.
    pub(super) fn components<T: Copy + Default>(
        &self,
        accessor: &gltf::Accessor,
        n: usize,
        what: &str,
        convert: impl Fn(f64) -> T + Copy,
    ) -> Result<Vec<T>, LoadError> {
        let what = format!("accessor {} ({what})", accessor.index());
        if accessor.dimensions().multiplicity() != n {
            return Err(self.invalid(
                &what,
                format!("has type {}, expected {n} components", dimensions_name(accessor.dimensions())),
            ));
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
        let mut values = vec![T::default(); count * n];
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
                    match needed {
                        Some(needed) => format!(
                            "needs bytes up to {needed} of buffer view {} but it has {}",
                            view.index(),
                            bytes.len()
                        ),
                        None => format!(
                            "needs more bytes than can be counted ({count} elements of stride {stride}) of buffer view {}",
                            view.index()
                        ),
                    },
                ));
            }
            // One loop per component type (the bounds were checked above): the common
            // float and index data is read without a test of its type per value.
            let elements = (0..count).map(|i| &bytes[accessor.offset() + i * stride..][..elem]);
            let fill = |values: &mut [T], read: &dyn Fn(&[u8]) -> f64| {
                for (chunk, element) in values.chunks_exact_mut(n).zip(elements.clone()) {
                    for (v, b) in chunk.iter_mut().zip(element.chunks_exact(comp)) {
                        *v = convert(read(b));
                    }
                }
            };
            match (data_type, normalized) {
                (DataType::F32, _) => {
                    for (chunk, element) in values.chunks_exact_mut(n).zip(elements) {
                        for (v, b) in chunk.iter_mut().zip(element.chunks_exact(4)) {
                            *v = convert(f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64);
                        }
                    }
                }
                (DataType::U32, false) => {
                    for (v, b) in values.iter_mut().zip(elements.flat_map(|e| e.chunks_exact(4))) {
                        *v = convert(u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64);
                    }
                }
                (DataType::U16, false) => {
                    for (v, b) in values.iter_mut().zip(elements.flat_map(|e| e.chunks_exact(2))) {
                        *v = convert(u16::from_le_bytes([b[0], b[1]]) as f64);
                    }
                }
                _ => fill(&mut values, &decode),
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
                    values[index * n + c] = convert(decode(&value_bytes[start + c * comp..]));
                }
            }
        }
        Ok(values)
    }

    pub(super) fn vec3s(&self, accessor: &gltf::Accessor, what: &str) -> Result<Vec<Vec3>, LoadError> {
        let values = self.components(accessor, 3, what, |v| v as f32)?;
        let out: Vec<Vec3> = values.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect();
        if let Some(i) = out.iter().position(|v| !v.is_finite()) {
            return Err(self.invalid(
                format!("accessor {} ({what})", accessor.index()),
                format!("element {i} is not finite: {}", out[i]),
            ));
        }
        Ok(out)
    }

    pub(super) fn vec2s(&self, accessor: &gltf::Accessor, what: &str) -> Result<Vec<Vec2>, LoadError> {
        let values = self.components(accessor, 2, what, |v| v as f32)?;
        Ok(values.chunks_exact(2).map(|c| Vec2::new(c[0], c[1])).collect())
    }

    pub(super) fn indices(&self, accessor: &gltf::Accessor, what: &str) -> Result<Vec<u32>, LoadError> {
        if !matches!(accessor.data_type(), DataType::U8 | DataType::U16 | DataType::U32) || accessor.normalized() {
            return Err(
                self.invalid(format!("accessor {} ({what})", accessor.index()), "indices must be unsigned integers")
            );
        }
        self.components(accessor, 1, what, |v| v as u32)
    }
}

/// glTF's name of an accessor type (`VEC3`), for messages.
pub(super) fn dimensions_name(d: gltf::accessor::Dimensions) -> &'static str {
    use gltf::accessor::Dimensions::*;
    match d {
        Scalar => "SCALAR",
        Vec2 => "VEC2",
        Vec3 => "VEC3",
        Vec4 => "VEC4",
        Mat2 => "MAT2",
        Mat3 => "MAT3",
        Mat4 => "MAT4",
    }
}

#[cfg(test)]
mod tests {
    use super::super::load_slice;
    use super::super::test_files::{TRIANGLE, world};
    use glam::Vec3;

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
        assert_eq!(world(&scene, scene.meshes[0].positions()[2]), Vec3::Y);
    }
}
