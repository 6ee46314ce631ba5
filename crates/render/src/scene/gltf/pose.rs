//! Posing a primitive's vertices before they become a mesh: morph targets blended at the
//! node's weights, then the node's skin (glTF 2.0 sections 3.7.2.2 and 3.8.3).
//!
//! - Morph targets: `base + sum_i w_i * target_i` for POSITION, NORMAL and TANGENT
//!   ([`Loader::morphed`]); normals are normalized after the sum. The weights are the
//!   node's, else the mesh's, else zero; an animation sets them at `--time`.
//! - Skins: each vertex moves by `sum_i w_i * jointWorld_i * inverseBind_i` over its
//!   JOINTS_n/WEIGHTS_n sets ([`Skinning`]); normals by the inverse transpose of that
//!   matrix. The skinned mesh's node transform does not apply (its joints place it), so
//!   skinned vertices come out in world space. Weights that do not sum to 1 are divided
//!   by their sum, with a note.
//!
//! Invariant: everything here is checked (indices in range, values finite), so a mesh
//! made from posed vertices is as valid as one made from the file's.

use glam::{DMat3, DMat4, DVec3, Vec3};
use gltf::accessor::DataType;

use super::Loader;
use crate::error::LoadError;

/// How much a vertex's skin weights may miss a sum of 1 before a note says so: quantized
/// u8 weights of four joints can miss by 2/255 with every weight rounded well.
const WEIGHT_SUM_TOLERANCE: f64 = 1e-2;

/// How one node poses each primitive of its mesh.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Pose<'p> {
    /// The morph-target weights (empty: all zero).
    pub weights: &'p [f32],
    /// The node's skin as world_from_bind matrices, one per joint (`jointWorld *
    /// inverseBindMatrix`), or `None` for a node without a skin.
    pub joints: Option<&'p [DMat4]>,
}

/// The skin of one primitive: each vertex's joints and weights (the weights normalized),
/// `stride` influences a vertex, and the skin's joint matrices.
pub(super) struct Skinning<'p> {
    joints: &'p [DMat4],
    influences: Vec<(u32, f64)>,
    stride: usize,
}

impl Skinning<'_> {
    /// Vertex `i`'s blended world_from_bind matrix, `sum_j w_j * joint_j`.
    pub fn matrix(&self, i: usize) -> DMat4 {
        let mut m = DMat4::ZERO;
        for &(joint, weight) in &self.influences[i * self.stride..][..self.stride] {
            if weight != 0.0 {
                m += self.joints[joint as usize] * weight;
            }
        }
        m
    }

    /// Poses `positions` (relative to the returned origin, in world space) and `normals`
    /// (by each vertex's inverse transpose, normalized; zero where the matrix is
    /// singular, so that the face normal is used there). The origin is the center of the
    /// posed vertices' bounds, computed in f64, so that f32 keeps its precision for a
    /// skin placed far from the world's origin.
    pub fn apply(&self, positions: &mut [Vec3], normals: Option<&mut [Vec3]>) -> DVec3 {
        let mut world: Vec<DVec3> = Vec::with_capacity(positions.len());
        let mut normals = normals;
        for (i, p) in positions.iter().enumerate() {
            let m = self.matrix(i);
            world.push(m.transform_point3(p.as_dvec3()));
            if let Some(normals) = normals.as_deref_mut() {
                normals[i] = normal_from(&m, normals[i]);
            }
        }
        let (lo, hi) =
            world.iter().fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
        let origin = if lo.is_finite() && hi.is_finite() { (lo + hi) * 0.5 } else { DVec3::ZERO };
        for (p, w) in positions.iter_mut().zip(world) {
            *p = (w - origin).as_vec3();
        }
        origin
    }

    /// Poses direction vectors (tangents) by each vertex's blended matrix, normalized.
    pub fn directions(&self, vectors: &mut [Vec3]) {
        for (i, v) in vectors.iter_mut().enumerate() {
            *v = DMat3::from_mat4(self.matrix(i)).mul_vec3(v.as_dvec3()).normalize_or_zero().as_vec3();
        }
    }
}

/// `n` through the inverse transpose of `m`'s linear part, normalized; zero when that part
/// is singular or the normal is zero.
fn normal_from(m: &DMat4, n: Vec3) -> Vec3 {
    let linear = DMat3::from_mat4(*m);
    let det = linear.determinant();
    if det == 0.0 || !det.is_finite() {
        return Vec3::ZERO;
    }
    (linear.inverse().transpose() * n.as_dvec3()).normalize_or_zero().as_vec3()
}

impl<'a> Loader<'a> {
    /// `base` (one value per vertex of `primitive`'s `semantic`, which is POSITION,
    /// NORMAL or TANGENT; TANGENT's xyz) plus each morph target's displacement of that
    /// semantic times its weight. Targets with a zero weight, or without that semantic,
    /// are not read; any other semantic returns `base` unchanged. Normals are not
    /// normalized here.
    ///
    /// # Errors
    /// A [`LoadError`] naming the accessor when a displacement has the wrong count or is
    /// not finite, or when the weights do not match the targets in number.
    pub(super) fn morphed(
        &self,
        primitive: &gltf::Primitive,
        semantic: &gltf::Semantic,
        mut base: Vec<Vec3>,
        weights: &[f32],
        what: &str,
    ) -> Result<Vec<Vec3>, LoadError> {
        let n_targets = primitive.morph_targets().count();
        if n_targets == 0 {
            return Ok(base);
        }
        if !weights.is_empty() && weights.len() != n_targets {
            return Err(self.invalid(
                what,
                format!("has {n_targets} morph targets but its node or mesh gives {} weights", weights.len()),
            ));
        }
        let name = match semantic {
            gltf::Semantic::Positions => "POSITION",
            gltf::Semantic::Normals => "NORMAL",
            gltf::Semantic::Tangents => "TANGENT",
            _ => return Ok(base),
        };
        for ((t, target), &weight) in primitive.morph_targets().enumerate().zip(weights) {
            let accessor = match semantic {
                gltf::Semantic::Positions => target.positions(),
                gltf::Semantic::Normals => target.normals(),
                _ => target.tangents(),
            };
            let Some(accessor) = accessor.filter(|_| weight != 0.0) else { continue };
            let target_what = format!("{name} of {what} morph target {t}");
            let deltas = self.vec3s(&accessor, &target_what)?;
            if deltas.len() != base.len() {
                return Err(self.invalid(
                    format!("accessor {} ({target_what})", accessor.index()),
                    format!("has {} elements for {} vertices", deltas.len(), base.len()),
                ));
            }
            for (v, d) in base.iter_mut().zip(deltas) {
                *v += weight * d;
            }
        }
        if let Some(i) = base.iter().position(|v| !v.is_finite()) {
            return Err(
                self.invalid(what, format!("{name} of vertex {i} is not finite once its morph targets are added"))
            );
        }
        Ok(base)
    }

    /// The world_from_bind matrix of each of `skin`'s joints, `jointWorld *
    /// inverseBindMatrix` (identity without inverseBindMatrices); `worlds` holds every
    /// node's world transform (see `Loader::node_worlds`).
    ///
    /// # Errors
    /// A [`LoadError`] naming the skin or its accessor: too few or non-finite inverse
    /// bind matrices, a joint without a world transform.
    pub(super) fn joint_matrices(
        &self,
        skin: &gltf::Skin,
        worlds: &[Result<DMat4, &'static str>],
    ) -> Result<Vec<DMat4>, LoadError> {
        let what = format!("skin {}{}", skin.index(), skin.name().map(|n| format!(" '{n}'")).unwrap_or_default());
        let joints: Vec<gltf::Node> = skin.joints().collect();
        if joints.is_empty() {
            return Err(self.invalid(&what, "has no joints"));
        }
        let bind: Vec<DMat4> = match skin.inverse_bind_matrices() {
            Some(a) => {
                let ibm_what = format!("inverseBindMatrices of {what}");
                let values = self.components(&a, 16, &ibm_what, |v| v)?;
                let matrices: Vec<DMat4> = values.chunks_exact(16).map(DMat4::from_cols_slice).collect();
                let named = format!("accessor {} ({ibm_what})", a.index());
                if matrices.len() < joints.len() {
                    return Err(
                        self.invalid(named, format!("has {} matrices for {} joints", matrices.len(), joints.len()))
                    );
                }
                if let Some(i) = matrices.iter().position(|m| !m.is_finite()) {
                    return Err(self.invalid(named, format!("matrix {i} is not finite")));
                }
                matrices
            }
            None => vec![DMat4::IDENTITY; joints.len()],
        };
        joints
            .iter()
            .zip(bind)
            .map(|(joint, bind)| {
                let world = worlds
                    .get(joint.index())
                    .copied()
                    .unwrap_or(Err("does not exist"))
                    .map_err(|why| self.invalid(&what, format!("joint node {} {why}", joint.index())))?;
                let m = world * bind;
                if m.is_finite() && m.as_mat4().is_finite() {
                    Ok(m)
                } else {
                    Err(self.invalid(&what, format!("joint node {} has a matrix that is not finite", joint.index())))
                }
            })
            .collect()
    }

    /// The skin of `primitive` (`n_vertices` vertices) with `joints` as its joint
    /// matrices: every JOINTS_n/WEIGHTS_n pair the primitive has, checked; weights that do
    /// not sum to 1 are divided by their sum, with a note.
    ///
    /// # Errors
    /// A [`LoadError`] naming the accessor or primitive: no JOINTS_0/WEIGHTS_0, joints that
    /// are not unsigned bytes or shorts, a joint index out of range, weights that are
    /// negative, not finite or sum to zero, counts that do not match.
    pub(super) fn skinning<'p>(
        &self,
        primitive: &gltf::Primitive,
        joints: &'p [DMat4],
        n_vertices: usize,
        what: &str,
        notes: &mut Vec<String>,
    ) -> Result<Skinning<'p>, LoadError> {
        let mut sets = Vec::new();
        for set in 0.. {
            match (primitive.get(&gltf::Semantic::Joints(set)), primitive.get(&gltf::Semantic::Weights(set))) {
                (Some(j), Some(w)) => sets.push((set, j, w)),
                (None, None) => break,
                _ => {
                    return Err(self.invalid(what, format!("has only one of JOINTS_{set} and WEIGHTS_{set}")));
                }
            }
        }
        if sets.is_empty() {
            return Err(self.invalid(what, "has a skin but no JOINTS_0 and WEIGHTS_0"));
        }
        let stride = 4 * sets.len();
        let mut influences = vec![(0u32, 0.0f64); n_vertices * stride];
        for (s, (set, j, w)) in sets.iter().enumerate() {
            let j_what = format!("JOINTS_{set} of {what}");
            let w_what = format!("WEIGHTS_{set} of {what}");
            let j_named = format!("accessor {} ({j_what})", j.index());
            let w_named = format!("accessor {} ({w_what})", w.index());
            if !matches!(j.data_type(), DataType::U8 | DataType::U16) || j.normalized() {
                return Err(self.invalid(j_named, "must hold unsigned bytes or shorts"));
            }
            if w.data_type() != DataType::F32
                && !(w.normalized() && matches!(w.data_type(), DataType::U8 | DataType::U16))
            {
                return Err(self.invalid(w_named, "must hold floats or normalized unsigned bytes or shorts"));
            }
            let joint_indices = self.components(j, 4, &j_what, |v| v as u32)?;
            let weights = self.components(w, 4, &w_what, |v| v)?;
            for (named, len) in [(&j_named, joint_indices.len()), (&w_named, weights.len())] {
                if len != 4 * n_vertices {
                    return Err(self.invalid(named, format!("has {} elements for {n_vertices} vertices", len / 4)));
                }
            }
            if let Some(k) = joint_indices.iter().position(|&i| i as usize >= joints.len()) {
                return Err(self.invalid(
                    j_named,
                    format!(
                        "vertex {} names joint {}, but the skin has {} joints",
                        k / 4,
                        joint_indices[k],
                        joints.len()
                    ),
                ));
            }
            if let Some(k) = weights.iter().position(|&v| !v.is_finite() || v < 0.0) {
                return Err(
                    self.invalid(w_named, format!("vertex {} has weight {}, not finite and >= 0", k / 4, weights[k]))
                );
            }
            for v in 0..n_vertices {
                for c in 0..4 {
                    influences[v * stride + 4 * s + c] = (joint_indices[4 * v + c], weights[4 * v + c]);
                }
            }
        }
        // Each vertex's weights sum to 1, as the specification has them; others are
        // divided by their sum.
        let mut off = 0;
        for (v, vertex) in influences.chunks_exact_mut(stride).enumerate() {
            let sum: f64 = vertex.iter().map(|(_, w)| w).sum();
            if sum == 0.0 {
                let (_, _, w) = &sets[0];
                return Err(self.invalid(
                    format!("accessor {} (WEIGHTS_0 of {what})", w.index()),
                    format!("vertex {v} has weights that sum to 0"),
                ));
            }
            if sum != 1.0 {
                off += usize::from((sum - 1.0).abs() > WEIGHT_SUM_TOLERANCE);
                vertex.iter_mut().for_each(|(_, w)| *w /= sum);
            }
        }
        if off > 0 {
            let (_, _, w) = &sets[0];
            notes.push(format!(
                "accessor {} (WEIGHTS_0 of {what}): the skin weights of {off} of {n_vertices} vertices do not sum to 1; \
                 they are divided by their sum",
                w.index()
            ));
        }
        Ok(Skinning { joints, influences, stride })
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::super::test_files::world;
    use super::super::{LoadOptions, load_slice_with};
    use base64::Engine as _;
    use glam::Vec3;

    /// One buffer of little-endian data, a buffer view per piece, 4-byte aligned.
    #[derive(Default)]
    pub struct Bin {
        bytes: Vec<u8>,
        views: Vec<String>,
    }

    impl Bin {
        /// Adds a buffer view of `data`; returns its index.
        pub fn view(&mut self, data: &[u8]) -> usize {
            self.bytes.resize(self.bytes.len().div_ceil(4) * 4, 0);
            let offset = self.bytes.len();
            self.bytes.extend(data);
            self.views.push(format!(r#"{{"buffer": 0, "byteOffset": {offset}, "byteLength": {}}}"#, data.len()));
            self.views.len() - 1
        }

        pub fn f32s(&mut self, values: &[f32]) -> usize {
            self.view(&values.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<u8>>())
        }

        pub fn u16s(&mut self, values: &[u16]) -> usize {
            self.view(&values.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<u8>>())
        }

        /// A glTF file with `members` (JSON, without bufferViews and buffers) and this
        /// buffer as a data URI.
        pub fn file(&self, members: &str) -> Vec<u8> {
            let b64 = base64::engine::general_purpose::STANDARD.encode(&self.bytes);
            format!(
                r#"{{"asset": {{"version": "2.0"}}, {members}, "bufferViews": [{}],
                "buffers": [{{"byteLength": {}, "uri": "data:application/octet-stream;base64,{b64}"}}]}}"#,
                self.views.join(", "),
                self.bytes.len()
            )
            .into_bytes()
        }
    }

    /// A mesh's world-space vertices and its normals.
    pub type Vertices = (Vec<Vec3>, Vec<Vec3>);

    /// The loaded scene's meshes and its notes.
    pub fn loaded(file: &[u8], time: Option<f64>) -> (Vec<Vertices>, Vec<String>) {
        let scene = load_slice_with(file, "t.gltf", None, &LoadOptions { time }).unwrap();
        let meshes = scene
            .meshes
            .iter()
            .map(|m| {
                let p = m.positions().iter().map(|&p| world(&scene, p)).collect();
                (p, m.normals().map(<[Vec3]>::to_vec).unwrap_or_default())
            })
            .collect();
        (meshes, scene.notes)
    }

    /// The loader's error for `file`.
    pub fn error(file: &[u8], time: Option<f64>) -> String {
        load_slice_with(file, "t.gltf", None, &LoadOptions { time }).map(|_| ()).unwrap_err().to_string()
    }

    #[track_caller]
    pub fn assert_near(got: &[Vec3], want: &[Vec3], tolerance: f32) {
        assert!(
            got.len() == want.len() && got.iter().zip(want).all(|(a, b)| (*a - *b).abs().max_element() <= tolerance),
            "got {got:?}, want {want:?}"
        );
    }

    /// A triangle (0, 0, 0), (1, 0, 0), (0, 1, 0) facing +z with two morph targets:
    /// target 0 moves vertex 2 by (0, 0, 2) (a sparse accessor without a buffer view),
    /// target 1 moves vertex 1 by (1, 0, 0) and turns every normal by (1, 0, 0). Node 0
    /// has weights [0.25, 0.5], node 1 (at x = 10) none, so it takes the mesh's
    /// `mesh_weights`.
    fn morph_file(mesh_weights: &str) -> Vec<u8> {
        let mut bin = Bin::default();
        bin.f32s(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
        bin.f32s(&[0.0, 0.0, 1.0].repeat(3));
        bin.f32s(&[0.0, 0.0, 2.0]);
        bin.f32s(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        bin.f32s(&[1.0, 0.0, 0.0].repeat(3));
        bin.u16s(&[2]);
        bin.file(&format!(
            r#""scenes": [{{"nodes": [0, 1]}}], "nodes": [{{"mesh": 0, "weights": [0.25, 0.5]}}, {{"mesh": 0, "translation": [10, 0, 0]}}],
            "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0, "NORMAL": 1}},
                "targets": [{{"POSITION": 2}}, {{"POSITION": 3, "NORMAL": 4}}]}}] {mesh_weights}}}],
            "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}},
                {{"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3"}},
                {{"componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [0, 0, 2],
                  "sparse": {{"count": 1, "indices": {{"bufferView": 5, "componentType": 5123}}, "values": {{"bufferView": 2}}}}}},
                {{"bufferView": 3, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 0, 0]}},
                {{"bufferView": 4, "componentType": 5126, "count": 3, "type": "VEC3"}}]"#
        ))
    }

    /// Positions `base + sum w_i d_i` and normals normalize(n + sum w_i dn_i) at the
    /// node's weights, else the mesh's, else zero.
    #[test]
    fn morph_targets_are_blended_at_the_default_weights() {
        let (meshes, _) = loaded(&morph_file(r#", "weights": [0.5, 0.25]"#), None);
        // Node 0, weights [0.25, 0.5]: vertex 2 up by 0.5, vertex 1 out by 0.5, normals
        // (0.5, 0, 1) / |(0.5, 0, 1)|.
        let (p, n) = &meshes[0];
        assert_eq!(p, &[Vec3::ZERO, Vec3::new(1.5, 0.0, 0.0), Vec3::new(0.0, 1.0, 0.5)]);
        let tilted = Vec3::new(0.5, 0.0, 1.0) / 1.25f32.sqrt();
        assert_near(n, &[tilted; 3], 1e-6);
        // Node 1, the mesh's weights [0.5, 0.25], at x = 10.
        let (p, n) = &meshes[1];
        assert_eq!(p, &[Vec3::new(10.0, 0.0, 0.0), Vec3::new(11.25, 0.0, 0.0), Vec3::new(10.0, 1.0, 1.0)]);
        assert_near(n, &[Vec3::new(0.25, 0.0, 1.0) / 1.0625f32.sqrt(); 3], 1e-6);
        // Without mesh weights node 1 takes zero weights: the base triangle.
        let (meshes, _) = loaded(&morph_file(""), None);
        assert_eq!(meshes[1].0, [Vec3::new(10.0, 0.0, 0.0), Vec3::new(11.0, 0.0, 0.0), Vec3::new(10.0, 1.0, 0.0)]);
        assert_eq!(meshes[1].1, [Vec3::Z; 3]);
    }

    #[test]
    fn morph_weights_that_do_not_match_the_targets_are_refused() {
        let err = error(&morph_file(r#", "weights": [0.5]"#), None);
        assert!(
            err.starts_with("t.gltf: mesh 0 primitive 0 has 2 morph targets but its node or mesh gives 1 weights"),
            "{err}"
        );
    }

    /// How `skin_file` stores its joints and weights.
    #[derive(Clone, Copy, PartialEq)]
    enum Weights {
        /// JOINTS_0 as u16, WEIGHTS_0 as floats, vertex 2 at [0.5, 0.5].
        Float,
        /// JOINTS_0 as u8, WEIGHTS_0 as normalized u8, vertex 2 at [1, 1] (summing to 2).
        Bytes,
        /// Each vertex's two joints in JOINTS_0/WEIGHTS_0 and JOINTS_1/WEIGHTS_1.
        TwoSets,
    }

    /// A skinned triangle (0, 1, 0), (2, 1, 0), (2, 1, 1) with normals (1, 0, 0), on
    /// node 0 (translated by (100, 0, 0), which a skinned mesh ignores). Joint 0 is node
    /// 1 ("hip", at (0, 1, 0)), joint 1 its child node 2 ("arm", 1 along x, turned a
    /// quarter about z at rest), bound with the arm unturned: inverse bind matrices
    /// T(0, -1, 0) and T(-1, -1, 0). Vertex 0 follows the hip, vertex 1 the arm, vertex 2
    /// both by half. An animation turns the arm from unturned (0 s) to a half turn
    /// (1 s). `skin_members` is spliced into the skin.
    fn skin_file(weights: Weights, skin_members: &str) -> Vec<u8> {
        let mut bin = Bin::default();
        bin.f32s(&[0.0, 1.0, 0.0, 2.0, 1.0, 0.0, 2.0, 1.0, 1.0]);
        bin.f32s(&[1.0, 0.0, 0.0].repeat(3));
        let mut ibm = glam::Mat4::from_translation(Vec3::new(0.0, -1.0, 0.0)).to_cols_array().to_vec();
        ibm.extend(glam::Mat4::from_translation(Vec3::new(-1.0, -1.0, 0.0)).to_cols_array());
        bin.f32s(&ibm);
        bin.f32s(&[0.0, 1.0]);
        bin.f32s(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0]);
        // Accessors 5 and on: the joints and weights.
        let vec4 = |view: usize, component: u32, normalized: bool| {
            format!(
                r#"{{"bufferView": {view}, "componentType": {component}, "normalized": {normalized}, "count": 3, "type": "VEC4"}}"#
            )
        };
        let (attributes, accessors) = match weights {
            Weights::Float => {
                bin.u16s(&[0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0]);
                bin.f32s(&[1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.5, 0.5, 0.0, 0.0]);
                (r#""JOINTS_0": 5, "WEIGHTS_0": 6"#, [vec4(5, 5123, false), vec4(6, 5126, false)].join(", "))
            }
            Weights::Bytes => {
                bin.view(&[0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0]);
                bin.view(&[255, 0, 0, 0, 0, 255, 0, 0, 255, 255, 0, 0]);
                (r#""JOINTS_0": 5, "WEIGHTS_0": 6"#, [vec4(5, 5121, false), vec4(6, 5121, true)].join(", "))
            }
            Weights::TwoSets => {
                bin.u16s(&[0, 0, 0, 0].repeat(3));
                bin.f32s(&[1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0]);
                bin.u16s(&[0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0]);
                bin.f32s(&[0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0]);
                (
                    r#""JOINTS_0": 5, "WEIGHTS_0": 6, "JOINTS_1": 7, "WEIGHTS_1": 8"#,
                    [vec4(5, 5123, false), vec4(6, 5126, false), vec4(7, 5123, false), vec4(8, 5126, false)].join(", "),
                )
            }
        };
        let s = std::f32::consts::FRAC_1_SQRT_2;
        bin.file(&format!(
            r#""scenes": [{{"nodes": [0, 1]}}],
            "nodes": [{{"mesh": 0, "skin": 0, "translation": [100, 0, 0]}},
                      {{"name": "hip", "translation": [0, 1, 0], "children": [2]}},
                      {{"name": "arm", "translation": [1, 0, 0], "rotation": [0, 0, {s}, {s}]}}],
            "skins": [{{"joints": [1, 2] {skin_members}}}],
            "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0, "NORMAL": 1, {attributes}}}}}]}}],
            "animations": [{{"channels": [{{"sampler": 0, "target": {{"node": 2, "path": "rotation"}}}}],
                             "samplers": [{{"input": 3, "output": 4}}]}}],
            "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 1, 0], "max": [2, 1, 1]}},
                {{"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3"}},
                {{"bufferView": 2, "componentType": 5126, "count": 2, "type": "MAT4"}},
                {{"bufferView": 3, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0], "max": [1]}},
                {{"bufferView": 4, "componentType": 5126, "count": 2, "type": "VEC4"}}, {accessors}]"#
        ))
    }

    const IBM: &str = r#", "inverseBindMatrices": 2"#;

    /// At rest the arm is turned a quarter about z around its root (1, 1, 0): vertex 1,
    /// (1, 0, 0) from there, lands at (1, 2, 0); vertex 2 at the mean of (2, 1, 1) and
    /// (1, 2, 1). Normals go through the inverse transpose: vertex 1's turns with the arm
    /// to +y; vertex 2's blend is half the identity plus half the turn, a turn of 45°
    /// times 1/√2, whose inverse transpose turns (1, 0, 0) to (1, 1, 0)/√2. The mesh
    /// node's own translation does not apply. The three ways to store joints and
    /// weights pose alike.
    #[test]
    fn skins_pose_vertices_and_normals_at_rest() {
        let h = std::f32::consts::FRAC_1_SQRT_2;
        for weights in [Weights::Float, Weights::Bytes, Weights::TwoSets] {
            let (meshes, notes) = loaded(&skin_file(weights, IBM), None);
            let (p, n) = &meshes[0];
            assert_near(p, &[Vec3::new(0.0, 1.0, 0.0), Vec3::new(1.0, 2.0, 0.0), Vec3::new(1.5, 1.5, 1.0)], 1e-6);
            assert_near(n, &[Vec3::X, Vec3::Y, Vec3::new(h, h, 0.0)], 1e-6);
            // The normalized bytes give vertex 2 the weights [1, 1], which sum to 2.
            let note = notes.iter().find(|n| n.contains("do not sum to 1"));
            if weights == Weights::Bytes {
                assert_eq!(
                    note.map(String::as_str),
                    Some(
                        "accessor 6 (WEIGHTS_0 of mesh 0 primitive 0): the skin weights of 1 of 3 vertices do not sum to 1; \
                         they are divided by their sum"
                    )
                );
            } else {
                assert_eq!(note, None);
            }
        }
    }

    /// Without inverse bind matrices each joint's matrix is its world transform:
    /// vertex 0 moves up with the hip to (0, 2, 0), vertex 1 turns about the arm's origin
    /// and lands at T(1, 1, 0) Rz(90°) (2, 1, 0) = (0, 3, 0).
    #[test]
    fn missing_inverse_bind_matrices_are_the_identity() {
        let (meshes, _) = loaded(&skin_file(Weights::Float, ""), None);
        assert_near(
            &meshes[0].0,
            &[Vec3::new(0.0, 2.0, 0.0), Vec3::new(0.0, 3.0, 0.0), Vec3::new(1.0, 2.5, 1.0)],
            1e-6,
        );
    }

    /// At 0 s the animation holds the arm unturned, the pose it was bound in: the
    /// vertices are the file's. At 1 s it is turned a half turn: vertex 1 at (0, 1, 0),
    /// vertex 2 at the mean of (2, 1, 1) and (0, 1, 1); vertex 2's blended matrix is
    /// singular in x and y, so its normal is zero (the face normal is used); vertex 1's
    /// normal turns to (-1, 0, 0).
    #[test]
    fn animated_joints_move_their_skin() {
        let file = skin_file(Weights::Float, IBM);
        let (meshes, _) = loaded(&file, Some(0.0));
        assert_eq!(meshes[0].0, [Vec3::new(0.0, 1.0, 0.0), Vec3::new(2.0, 1.0, 0.0), Vec3::new(2.0, 1.0, 1.0)]);
        let (meshes, notes) = loaded(&file, Some(1.0));
        assert_near(
            &meshes[0].0,
            &[Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.0, 1.0, 0.0), Vec3::new(1.0, 1.0, 1.0)],
            1e-6,
        );
        assert_near(&meshes[0].1, &[Vec3::X, -Vec3::X, Vec3::ZERO], 1e-6);
        assert!(
            notes.iter().any(|n| n.starts_with("accessor 1 (NORMAL of mesh 0 primitive 0): 1 of 3 normals")),
            "{notes:?}"
        );
    }

    /// Skins that cannot be posed are refused, naming the accessor.
    #[test]
    fn malformed_skins_name_the_accessor() {
        let file = |weights: Weights, skin: &str, edit: &dyn Fn(String) -> String| {
            edit(String::from_utf8(skin_file(weights, skin)).unwrap()).into_bytes()
        };
        let cases: [(Vec<u8>, &str); 5] = [
            // Joint 1 of a skin with one joint.
            (
                file(Weights::Float, "", &|s| s.replace(r#""joints": [1, 2]"#, r#""joints": [1]"#)),
                "accessor 5 (JOINTS_0 of mesh 0 primitive 0) vertex 1 names joint 1, but the skin has 1 joints",
            ),
            // One inverse bind matrix for two joints.
            (
                file(Weights::Float, IBM, &|s| {
                    s.replace(r#""count": 2, "type": "MAT4""#, r#""count": 1, "type": "MAT4""#)
                }),
                "accessor 2 (inverseBindMatrices of skin 0) has 1 matrices for 2 joints",
            ),
            // Float joints.
            (
                file(Weights::Float, IBM, &|s| {
                    s.replace(r#""bufferView": 5, "componentType": 5123"#, r#""bufferView": 6, "componentType": 5126"#)
                }),
                "accessor 5 (JOINTS_0 of mesh 0 primitive 0) must hold unsigned bytes or shorts",
            ),
            // Weights of vertex 0 that sum to 0: the second set's only.
            (file(Weights::TwoSets, IBM, &|s| s.replace(r#""WEIGHTS_0": 6"#, r#""WEIGHTS_0": 8"#)), "sum to 0"),
            // No WEIGHTS_1 beside JOINTS_1.
            (
                file(Weights::TwoSets, IBM, &|s| s.replace(r#", "WEIGHTS_1": 8"#, "")),
                "mesh 0 primitive 0 has only one of JOINTS_1 and WEIGHTS_1",
            ),
        ];
        for (file, needle) in cases {
            let err = error(&file, None);
            assert!(err.starts_with("t.gltf: ") && err.contains(needle), "expected {needle:?} in: {err}");
        }
    }

    /// Normals follow the inverse transpose of the blended matrix: a shear x += y keeps
    /// the plane y = 0 in place, so its normal stays +y (the matrix itself would tilt it to
    /// (1, 1, 0)/√2); the vertex (1, 1, 0) moves to (2, 1, 0), placed relative to the
    /// bounds' center.
    #[test]
    fn skinned_normals_take_the_inverse_transpose() {
        let shear = glam::DMat4::from_cols_array(&[
            1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
        ]);
        let joints = [shear];
        let skinning = super::Skinning { joints: &joints, influences: vec![(0, 1.0)], stride: 1 };
        let mut positions = [Vec3::new(1.0, 1.0, 0.0)];
        let mut normals = [Vec3::Y];
        let origin = skinning.apply(&mut positions, Some(&mut normals));
        assert_eq!((origin, positions[0], normals[0]), (glam::DVec3::new(2.0, 1.0, 0.0), Vec3::ZERO, Vec3::Y));
    }

    /// Tangents (directions) follow the blended matrix itself, not its inverse
    /// transpose: under a stretch by 2 along x and a quarter turn about z, (1, 1, 0)
    /// becomes (-1, 2, 0)/√5.
    #[test]
    fn directions_follow_the_blended_matrix() {
        let turn = glam::DMat4::from_rotation_z(std::f64::consts::FRAC_PI_2);
        let joints = [turn * glam::DMat4::from_scale(glam::DVec3::new(2.0, 1.0, 1.0))];
        let skinning = super::Skinning { joints: &joints, influences: vec![(0, 1.0)], stride: 1 };
        let mut tangents = [Vec3::new(1.0, 1.0, 0.0)];
        skinning.directions(&mut tangents);
        assert_near(&tangents, &[Vec3::new(-1.0, 2.0, 0.0) / 5f32.sqrt()], 1e-7);
    }

    /// Joints take their world transforms from the file's whole hierarchy: a skeleton
    /// outside the scene's nodes poses the skin as it does inside. A joint in a cycle or
    /// with two parents has none, and the skin is refused naming it.
    #[test]
    fn joints_outside_the_scene_are_placed_by_the_hierarchy() {
        let skin = |edit: &dyn Fn(String) -> String| {
            edit(String::from_utf8(skin_file(Weights::Float, IBM)).unwrap()).into_bytes()
        };
        let outside = skin(&|s| s.replace(r#""scenes": [{"nodes": [0, 1]}]"#, r#""scenes": [{"nodes": [0]}]"#));
        let (meshes, _) = loaded(&outside, None);
        assert_near(
            &meshes[0].0,
            &[Vec3::new(0.0, 1.0, 0.0), Vec3::new(1.0, 2.0, 0.0), Vec3::new(1.5, 1.5, 1.0)],
            1e-6,
        );
        let cycle = skin(&|s| {
            s.replace(r#""scenes": [{"nodes": [0, 1]}]"#, r#""scenes": [{"nodes": [0]}]"#)
                .replace(r#""name": "arm","#, r#""name": "arm", "children": [1],"#)
        });
        assert_eq!(
            error(&cycle, None),
            "t.gltf: skin 0 joint node 1 is not below a root node (it is in a cycle, or below a node with two parents) (at /skins/0)"
        );
        let two_parents = skin(&|s| {
            s.replace(r#""scenes": [{"nodes": [0, 1]}]"#, r#""scenes": [{"nodes": [0]}]"#)
                .replace(r#""mesh": 0, "skin": 0,"#, r#""mesh": 0, "skin": 0, "children": [2],"#)
        });
        assert_eq!(error(&two_parents, None), "t.gltf: skin 0 joint node 2 has more than one parent (at /skins/0)");
    }
}
