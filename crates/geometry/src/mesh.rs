//! Triangle meshes: vertex positions, optional shading normals and texture coordinates,
//! and triangles as index triples. Meshes are flattened to world space before the BVH is
//! built, so every query answers in world space.

use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};

/// A triangle mesh.
///
/// Invariant (checked by [`Mesh::new`] and the `with_*` setters): every index is below
/// the vertex count and every per-vertex array has one entry per position. The fields
/// are private to this crate so that nothing else can break it; read them through the
/// accessors.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    pub(crate) positions: Vec<Vec3>,
    /// Per-vertex shading normals; `None` means flat shading with the geometric normal.
    pub(crate) normals: Option<Vec<Vec3>>,
    /// Per-vertex texture coordinates; `None` when no material reads them.
    pub(crate) uvs: Option<Vec<Vec2>>,
    /// A second set of texture coordinates, for textures bound to another TEXCOORD set.
    pub(crate) uvs1: Option<Vec<Vec2>>,
    /// Per-vertex tangents (glTF's TANGENT: xyz along +u, w the bitangent's sign, so
    /// that `bitangent = w (normal × tangent)`), when a normal map needs them.
    pub(crate) tangents: Option<Vec<Vec4>>,
    /// Per-vertex colors (glTF's COLOR_0, linear RGBA), opaque to this crate beyond
    /// their interpolation at a hit.
    pub(crate) colors: Option<Vec<Vec4>>,
    pub(crate) indices: Vec<[u32; 3]>,
    /// Index of the material, opaque to this crate.
    pub(crate) material: u32,
    /// Index of the scene instance (glTF node) the mesh came from, opaque to this crate.
    pub(crate) instance: u32,
}

/// Why a mesh could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshError {
    /// A triangle names a vertex that does not exist.
    #[error("vertex index {index} is out of range (the mesh has {n_vertices} vertices)")]
    IndexOutOfRange { index: u32, n_vertices: usize },
    /// A per-vertex attribute has a different length from the positions.
    #[error("{attribute} has {len} entries but the mesh has {n_vertices} vertices")]
    AttributeLength { attribute: &'static str, len: usize, n_vertices: usize },
}

impl Mesh {
    /// The bytes its vertex data and indices hold (the vectors' lengths).
    pub fn bytes(&self) -> usize {
        use std::mem::size_of_val;
        let m = self;
        size_of_val(m.positions())
            + m.normals().map_or(0, size_of_val)
            + m.uvs().map_or(0, size_of_val)
            + m.uvs1().map_or(0, size_of_val)
            + m.tangents().map_or(0, size_of_val)
            + m.colors().map_or(0, size_of_val)
            + size_of_val(m.indices())
    }

    /// A mesh of positions and triangles, with no normals or UVs.
    ///
    /// # Errors
    /// [`MeshError::IndexOutOfRange`] when an index is not below `positions.len()`.
    pub fn new(positions: Vec<Vec3>, indices: Vec<[u32; 3]>) -> Result<Self, MeshError> {
        let n_vertices = positions.len();
        if let Some(&index) = indices.iter().flatten().find(|&&i| i as usize >= n_vertices) {
            return Err(MeshError::IndexOutOfRange { index, n_vertices });
        }
        Ok(Self { positions, indices, ..Self::default() })
    }

    /// Adds per-vertex shading normals.
    ///
    /// # Errors
    /// [`MeshError::AttributeLength`] when there is not one normal per position.
    pub fn with_normals(mut self, normals: Vec<Vec3>) -> Result<Self, MeshError> {
        self.check_len("NORMAL", normals.len())?;
        self.normals = Some(normals);
        Ok(self)
    }

    /// Adds per-vertex texture coordinates.
    ///
    /// # Errors
    /// [`MeshError::AttributeLength`] when there is not one UV per position.
    pub fn with_uvs(mut self, uvs: Vec<Vec2>) -> Result<Self, MeshError> {
        self.check_len("TEXCOORD", uvs.len())?;
        self.uvs = Some(uvs);
        Ok(self)
    }

    /// Adds a second set of per-vertex texture coordinates.
    ///
    /// # Errors
    /// [`MeshError::AttributeLength`] when there is not one UV per position.
    pub fn with_uvs1(mut self, uvs: Vec<Vec2>) -> Result<Self, MeshError> {
        self.check_len("TEXCOORD", uvs.len())?;
        self.uvs1 = Some(uvs);
        Ok(self)
    }

    /// Adds per-vertex tangents (xyz, and the bitangent's sign in w).
    ///
    /// # Errors
    /// [`MeshError::AttributeLength`] when there is not one tangent per position.
    pub fn with_tangents(mut self, tangents: Vec<Vec4>) -> Result<Self, MeshError> {
        self.check_len("TANGENT", tangents.len())?;
        self.tangents = Some(tangents);
        Ok(self)
    }

    /// Adds per-vertex colors.
    ///
    /// # Errors
    /// [`MeshError::AttributeLength`] when there is not one color per position.
    pub fn with_colors(mut self, colors: Vec<Vec4>) -> Result<Self, MeshError> {
        self.check_len("COLOR", colors.len())?;
        self.colors = Some(colors);
        Ok(self)
    }

    /// Sets the opaque material and instance ids.
    pub fn with_ids(mut self, material: u32, instance: u32) -> Self {
        self.material = material;
        self.instance = instance;
        self
    }

    fn check_len(&self, attribute: &'static str, len: usize) -> Result<(), MeshError> {
        if len == self.positions.len() {
            Ok(())
        } else {
            Err(MeshError::AttributeLength { attribute, len, n_vertices: self.positions.len() })
        }
    }

    /// The mesh moved to world space by `world_from_object`.
    ///
    /// Normals go through the inverse transpose and are renormalized. A transform that
    /// mirrors (negative determinant) would turn the triangles inside out, so their
    /// winding is reversed to keep the geometric normal on the side of the shading normal.
    pub fn transformed(mut self, world_from_object: &Mat4) -> Self {
        for p in &mut self.positions {
            *p = world_from_object.transform_point3(*p);
        }
        let linear = Mat3::from_mat4(*world_from_object);
        if let Some(tangents) = &mut self.tangents {
            // Tangents are directions on the surface: they go through the matrix itself.
            // A mirroring transform turns the normal × tangent cross product around, so the
            // bitangent's sign turns too, to keep the bitangent the transformed one.
            let flip = if linear.determinant() < 0.0 { -1.0 } else { 1.0 };
            for t in tangents.iter_mut() {
                *t = (linear * t.truncate()).normalize_or_zero().extend(t.w * flip);
            }
        }
        if let Some(normals) = &mut self.normals {
            let normal_from_object = linear.inverse().transpose();
            for n in normals.iter_mut() {
                *n = (normal_from_object * *n).normalize_or_zero();
            }
        }
        if linear.determinant() < 0.0 {
            for tri in &mut self.indices {
                tri.swap(1, 2);
            }
        }
        self
    }

    /// The three vertex positions of triangle `tri`.
    pub fn triangle(&self, tri: usize) -> [Vec3; 3] {
        let [a, b, c] = self.indices[tri];
        [self.positions[a as usize], self.positions[b as usize], self.positions[c as usize]]
    }

    /// The vertex positions.
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// The per-vertex shading normals, if the mesh has them.
    pub fn normals(&self) -> Option<&[Vec3]> {
        self.normals.as_deref()
    }

    /// The per-vertex texture coordinates, if the mesh has them.
    pub fn uvs(&self) -> Option<&[Vec2]> {
        self.uvs.as_deref()
    }

    /// Generates per-vertex tangents with MikkTSpace (Mikkelsen 2008, the algorithm
    /// Blender and glTF tools bake normal maps with) from the positions, the normals (the
    /// face's where the mesh has none) and texture coordinate set `uv_set` (0 or 1), as
    /// they are: w is the sign for which `w (normal × tangent)` points along +v. Where
    /// the triangles sharing a vertex want different tangents the vertex is split.
    /// Returns false, leaving the mesh as it was, without that UV set or where
    /// MikkTSpace fails.
    pub fn generate_tangents(&mut self, uv_set: usize) -> bool {
        let Some(uvs) = (if uv_set == 0 { self.uvs.as_ref() } else { self.uvs1.as_ref() }) else { return false };
        struct Corners<'a> {
            mesh: &'a Mesh,
            uvs: &'a [Vec2],
            tangents: Vec<[f32; 4]>,
        }
        impl bevy_mikktspace::Geometry for Corners<'_> {
            fn num_faces(&self) -> usize {
                self.mesh.indices.len()
            }
            fn num_vertices_of_face(&self, _face: usize) -> usize {
                3
            }
            fn position(&self, face: usize, vert: usize) -> [f32; 3] {
                self.mesh.positions[self.mesh.indices[face][vert] as usize].to_array()
            }
            fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
                match &self.mesh.normals {
                    Some(n) => n[self.mesh.indices[face][vert] as usize].to_array(),
                    None => {
                        let [a, b, c] = self.mesh.triangle(face);
                        (b - a).cross(c - a).normalize_or_zero().to_array()
                    }
                }
            }
            fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
                self.uvs[self.mesh.indices[face][vert] as usize].to_array()
            }
            fn set_tangent_encoded(&mut self, tangent: [f32; 4], face: usize, vert: usize) {
                self.tangents[3 * face + vert] = tangent;
            }
        }
        let mut corners = Corners { mesh: self, uvs, tangents: vec![[0.0; 4]; 3 * self.indices.len()] };
        // The port has unsafe code and asserts; a failure leaves the mesh as it was.
        let ok =
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| bevy_mikktspace::generate_tangents(&mut corners)))
                .unwrap_or(false);
        if !ok || corners.tangents.iter().flatten().any(|v| !v.is_finite()) {
            return false;
        }
        let corner_tangents = corners.tangents;
        // One tangent a vertex: the first corner's; a corner that wants another gets a
        // copy of its vertex (positions, normals, both UV sets, colors).
        let n = self.positions.len();
        let mut tangents: Vec<Option<Vec4>> = vec![None; n];
        let mut copies: Vec<(u32, Vec4, u32)> = Vec::new();
        for (c, t) in corner_tangents.iter().enumerate() {
            let t = Vec4::from_array(*t);
            let (face, vert) = (c / 3, c % 3);
            let v = self.indices[face][vert];
            match tangents[v as usize] {
                None => tangents[v as usize] = Some(t),
                Some(first) if first.abs_diff_eq(t, 1e-4) => {}
                Some(_) => {
                    let copy = match copies.iter().find(|(orig, ct, _)| *orig == v && ct.abs_diff_eq(t, 1e-4)) {
                        Some(&(_, _, copy)) => copy,
                        None => {
                            let copy = (n + copies.len()) as u32;
                            copies.push((v, t, copy));
                            copy
                        }
                    };
                    self.indices[face][vert] = copy;
                }
            }
        }
        let mut all: Vec<Vec4> = tangents.into_iter().map(|t| t.unwrap_or(Vec4::ZERO)).collect();
        for &(orig, t, _) in &copies {
            let o = orig as usize;
            self.positions.push(self.positions[o]);
            if let Some(v) = &mut self.normals {
                v.push(v[o]);
            }
            if let Some(v) = &mut self.uvs {
                v.push(v[o]);
            }
            if let Some(v) = &mut self.uvs1 {
                v.push(v[o]);
            }
            if let Some(v) = &mut self.colors {
                v.push(v[o]);
            }
            all.push(t);
        }
        self.tangents = Some(all);
        true
    }

    /// Turns every tangent's bitangent sign (w), for a file whose texture v runs the
    /// other way from the one the tangents were made in (glTF's runs down the image).
    pub fn flip_bitangents(&mut self) {
        if let Some(tangents) = &mut self.tangents {
            for t in tangents.iter_mut() {
                t.w = -t.w;
            }
        }
    }

    /// The second set of texture coordinates, if the mesh has one.
    pub fn uvs1(&self) -> Option<&[Vec2]> {
        self.uvs1.as_deref()
    }

    /// The per-vertex tangents, if the mesh has them.
    pub fn tangents(&self) -> Option<&[Vec4]> {
        self.tangents.as_deref()
    }

    /// The directions in which triangle `tri`'s texture coordinates `u` and `v` (of its
    /// first set, `set` 0, or its second)
    /// grow (`dP/du`, `dP/dv`, not normalised), or `None` without texture coordinates or
    /// where they are degenerate (the triangle's UVs on one line). A normal map's
    /// tangent frame where the file gives no tangents.
    pub fn uv_derivatives(&self, tri: usize, set: usize) -> Option<(Vec3, Vec3)> {
        let uvs = if set == 0 { self.uvs.as_ref()? } else { self.uvs1.as_ref()? };
        let [a, b, c] = self.indices[tri].map(|i| i as usize);
        let (e1, e2) = (self.positions[b] - self.positions[a], self.positions[c] - self.positions[a]);
        let (d1, d2) = (uvs[b] - uvs[a], uvs[c] - uvs[a]);
        let det = d1.x * d2.y - d2.x * d1.y;
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let r = 1.0 / det;
        let (du, dv) = ((e1 * d2.y - e2 * d1.y) * r, (e2 * d1.x - e1 * d2.x) * r);
        (du.is_finite() && dv.is_finite()).then_some((du, dv))
    }

    /// The per-vertex colors, if the mesh has them.
    pub fn colors(&self) -> Option<&[Vec4]> {
        self.colors.as_deref()
    }

    /// The triangles, as indices into [`Mesh::positions`].
    pub fn indices(&self) -> &[[u32; 3]] {
        &self.indices
    }

    /// The material index given with [`Mesh::with_ids`].
    pub fn material(&self) -> u32 {
        self.material
    }

    /// The instance index given with [`Mesh::with_ids`].
    pub fn instance(&self) -> u32 {
        self.instance
    }

    pub fn n_triangles(&self) -> usize {
        self.indices.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// MikkTSpace on a flat quad (u along +x, v along +y, normal +z): every tangent is +x,
    /// and w = +1, the sign for which w (n × t) = +y runs along +v. A second pair of
    /// triangles beside it, its u mirrored (growing toward -x) and sharing the edge's two
    /// vertices, wants tangents along -x there: those vertices are split, each copy
    /// keeping its position, normal and UV.
    #[test]
    fn mikktspace_tangents_follow_u_and_split_mirrored_seams() {
        let positions = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ];
        let uvs = vec![Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0), Vec2::new(1.0, 1.0), Vec2::new(0.0, 1.0)];
        let mut quad = Mesh::new(positions.clone(), vec![[0, 1, 2], [0, 2, 3]])
            .unwrap()
            .with_normals(vec![Vec3::Z; 4])
            .unwrap()
            .with_uvs(uvs.clone())
            .unwrap();
        assert!(quad.generate_tangents(0));
        for t in quad.tangents().unwrap() {
            assert!(t.abs_diff_eq(Vec4::new(1.0, 0.0, 0.0, 1.0), 1e-5), "{t}");
        }
        assert!(!quad.clone().generate_tangents(1), "no second UV set");

        // Vertices 4 and 5 at x = -1; the left quad's u grows toward -x from the shared
        // edge (vertices 0 and 3, at u = 0).
        let mut positions = positions;
        positions.extend([Vec3::new(-1.0, 0.0, 0.0), Vec3::new(-1.0, 1.0, 0.0)]);
        let mut uvs = uvs;
        uvs.extend([Vec2::new(1.0, 0.0), Vec2::new(1.0, 1.0)]);
        let mut seam = Mesh::new(positions, vec![[0, 1, 2], [0, 2, 3], [0, 3, 5], [0, 5, 4]])
            .unwrap()
            .with_normals(vec![Vec3::Z; 6])
            .unwrap()
            .with_uvs(uvs)
            .unwrap();
        assert!(seam.generate_tangents(0));
        assert_eq!(seam.positions().len(), 8, "vertices 0 and 3 split");
        let tangents = seam.tangents().unwrap();
        for (tri, want_x) in [(0, 1.0), (1, 1.0), (2, -1.0), (3, -1.0)] {
            for v in seam.indices()[tri] {
                let t = tangents[v as usize];
                assert!((t.x - want_x).abs() < 1e-5 && t.y.abs() < 1e-5, "triangle {tri}: {t}");
            }
        }
        let copies = &seam.positions()[6..];
        assert!(copies.contains(&Vec3::ZERO) && copies.contains(&Vec3::new(0.0, 1.0, 0.0)));
    }

    #[test]
    fn index_out_of_range_is_an_error() {
        let err = Mesh::new(vec![Vec3::ZERO; 3], vec![[0, 1, 3]]).unwrap_err();
        assert_eq!(err, MeshError::IndexOutOfRange { index: 3, n_vertices: 3 });
    }

    #[test]
    fn normals_use_the_inverse_transpose() {
        // A plane x + y = 0 has normal (1,1,0)/sqrt2; scaling x by 2 maps it to the plane
        // x/2 + y = 0, whose normal is (1,2,0)/sqrt5, not the scaled (2,1,0).
        let n = Vec3::new(1.0, 1.0, 0.0).normalize();
        let mesh = Mesh::new(vec![Vec3::ZERO; 3], vec![[0, 1, 2]]).unwrap().with_normals(vec![n; 3]).unwrap();
        let world = mesh.transformed(&Mat4::from_scale(Vec3::new(2.0, 1.0, 1.0)));
        let got = world.normals.unwrap()[0];
        assert!((got - Vec3::new(1.0, 2.0, 0.0).normalize()).length() < 1e-6);
    }

    #[test]
    fn mirroring_reverses_winding() {
        let mesh = Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![[0, 1, 2]]).unwrap();
        let world = mesh.transformed(&Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0)));
        assert_eq!(world.indices[0], [0, 2, 1]);
        // The face normal stays +z, as before mirroring (mirroring x keeps z).
        let [a, b, c] = world.triangle(0);
        assert!((b - a).cross(c - a).z > 0.0);
    }

    /// The identity moves nothing: positions, UVs, winding and ids come back bit for bit,
    /// and normals within the rounding of renormalizing a unit vector (measured: at most
    /// 1 ulp of 1 per component; bound 2 ulps).
    #[test]
    fn identity_transform_leaves_the_mesh_unchanged() {
        let positions = vec![Vec3::new(-1.5, 0.1, 3e-7), Vec3::new(1e6, -2.0, 0.3), Vec3::new(0.0, 1.0 / 3.0, -7.0)];
        let normals = vec![Vec3::Z, Vec3::new(0.6, 0.8, 0.0), Vec3::new(1.0, 2.0, -3.0).normalize()];
        let uvs = vec![Vec2::ZERO, Vec2::X, Vec2::new(0.25, 0.75)];
        let mesh = Mesh::new(positions, vec![[0, 1, 2]])
            .unwrap()
            .with_normals(normals)
            .unwrap()
            .with_uvs(uvs)
            .unwrap()
            .with_ids(4, 2);
        let world = mesh.clone().transformed(&Mat4::IDENTITY);
        let bits = |m: &Mesh| -> Vec<u32> {
            let uvs = m.uvs.as_deref().unwrap().iter().flat_map(|uv| uv.to_array());
            m.positions.iter().flat_map(|v| v.to_array()).chain(uvs).map(f32::to_bits).collect()
        };
        assert_eq!(bits(&world), bits(&mesh));
        for (a, b) in world.normals().unwrap().iter().zip(mesh.normals().unwrap()) {
            assert!((*a - *b).abs().max_element() <= 2.0 * f32::EPSILON, "{a} against {b}");
        }
        assert_eq!((world.indices(), world.material(), world.instance()), (mesh.indices(), 4, 2));
    }

    #[test]
    fn accessors_return_what_was_given_and_lengths_are_checked() {
        let positions = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z];
        let normals = vec![Vec3::Z, Vec3::Z, Vec3::Z, Vec3::X];
        let uvs = vec![Vec2::ZERO, Vec2::X, Vec2::Y, Vec2::ONE];
        let indices = vec![[0, 1, 2], [1, 3, 2]];
        let mesh = Mesh::new(positions.clone(), indices.clone())
            .unwrap()
            .with_normals(normals.clone())
            .unwrap()
            .with_uvs(uvs.clone())
            .unwrap()
            .with_ids(7, 9);
        assert_eq!(mesh.positions(), &positions[..]);
        assert_eq!(mesh.normals(), Some(&normals[..]));
        assert_eq!(mesh.uvs(), Some(&uvs[..]));
        assert_eq!(mesh.indices(), &indices[..]);
        assert_eq!((mesh.material(), mesh.instance(), mesh.n_triangles()), (7, 9, 2));
        let bare = Mesh::new(positions.clone(), indices).unwrap();
        assert_eq!((bare.normals(), bare.uvs()), (None, None));
        assert_eq!(
            bare.clone().with_normals(vec![Vec3::Z; 3]),
            Err(MeshError::AttributeLength { attribute: "NORMAL", len: 3, n_vertices: 4 })
        );
        assert!(bare.with_uvs(vec![Vec2::ZERO; 5]).is_err());
    }
}
