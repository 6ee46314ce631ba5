//! The node graph: walked iteratively from the scene's roots, each node at most once and
//! no deeper than [`MAX_DEPTH`], transforms composed in f64; each mesh primitive becomes
//! one object-space mesh instance, cameras and lights keep their node's transform.
//! Nodes are posed first (their own transforms, or the animations' at `--time`,
//! `animation.rs`); primitives are morphed and skinned as they are read (`pose.rs`), with
//! every node's world transform, inside the scene or not, for the skins' joints.

use glam::{DMat4, DVec3, Vec3};
use whitted_geometry::Mesh;

use super::Loader;
use super::pose::Pose;
use crate::error::LoadError;

/// The deepest node hierarchy whitted walks.
const MAX_DEPTH: usize = 1024;

/// What the node walk found, each with its world-from-object transform; cameras and lights
/// also carry their node's name for messages.
pub(super) struct Placed<'a> {
    pub meshes: Vec<(Mesh, DMat4)>,
    pub cameras: Vec<(gltf::Camera<'a>, DMat4, String)>,
    pub lights: Vec<(gltf::khr_lights_punctual::Light<'a>, DMat4, String)>,
}

/// What a primitive of mode `mode` is when it holds no triangles.
fn not_triangles(mode: gltf::mesh::Mode) -> Option<&'static str> {
    use gltf::mesh::Mode;
    match mode {
        Mode::Points => Some("points"),
        Mode::Lines => Some("lines"),
        Mode::LineLoop => Some("a line loop"),
        Mode::LineStrip => Some("a line strip"),
        Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan => None,
    }
}

impl<'a> Loader<'a> {
    /// Walks the node graph of `gscene`; `uv_sets[material]` are the TEXCOORD sets each
    /// material reads (first and second), `default_material` the index primitives without one get.
    pub(super) fn walk(
        &self,
        gscene: &gltf::Scene<'a>,
        uv_sets: &[super::materials::UvSets],
        default_material: u32,
        notes: &mut Vec<String>,
    ) -> Result<Placed<'a>, LoadError> {
        let mut reached = vec![false; self.doc.nodes().len()];
        let poses = self.node_poses(notes)?;
        // Skins need every node's world transform (their joints may lie outside the
        // scene); each skin's joint matrices are made once.
        let worlds = if self.doc.skins().len() > 0 { self.node_worlds(&poses.locals) } else { Vec::new() };
        let mut skins: Vec<Option<Vec<DMat4>>> = vec![None; self.doc.skins().len()];
        let mut meshes: Vec<(Mesh, DMat4)> = Vec::new();
        let mut cameras: Vec<(gltf::Camera, DMat4, String)> = Vec::new();
        let mut lights: Vec<(gltf::khr_lights_punctual::Light, DMat4, String)> = Vec::new();
        // Children are pushed in reverse so that nodes come off the stack in document
        // order (depth first): `--camera I` counts cameras in that order.
        // Point and line primitives, skipped (with a note) so that the rest renders.
        let mut skipped: Vec<String> = Vec::new();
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
            let world = parent * poses.locals[node.index()];
            if !world.is_finite() || !world.as_mat4().is_finite() {
                return Err(self.invalid(what, "has a transform that is not finite"));
            }
            if let Some(mesh) = node.mesh() {
                // The morph weights: an animation's, else the node's, else the mesh's.
                let weights = poses.weights[node.index()]
                    .as_deref()
                    .or_else(|| node.weights())
                    .or_else(|| mesh.weights())
                    .unwrap_or(&[]);
                if let Some(skin) = node.skin()
                    && skins[skin.index()].is_none()
                {
                    skins[skin.index()] = Some(self.joint_matrices(&skin, &worlds)?);
                }
                let joints = node.skin().and_then(|skin| skins[skin.index()].as_deref());
                // EXT_mesh_gpu_instancing: the mesh once at each instance's transform
                // (applied in the node's frame), flattened into copies. A skinned mesh is
                // placed by its joints alone.
                let instances: Vec<DMat4> = match self.instances(&node, &what)? {
                    Some(_) if joints.is_some() => {
                        notes.push(format!(
                            "{what}: EXT_mesh_gpu_instancing is not applied to a skinned mesh; it is drawn once"
                        ));
                        vec![world]
                    }
                    Some(locals) => locals.into_iter().map(|l| world * l).collect(),
                    None => vec![world],
                };
                if let Some(k) = instances.iter().position(|m| !m.is_finite() || !m.as_mat4().is_finite()) {
                    return Err(self.invalid(&what, format!("instance {k} has a transform that is not finite")));
                }
                for (p, primitive) in mesh.primitives().enumerate() {
                    let what = format!(
                        "mesh {}{} primitive {p}",
                        mesh.index(),
                        mesh.name().map(|n| format!(" '{n}'")).unwrap_or_default()
                    );
                    if let Some(kind) = not_triangles(primitive.mode()) {
                        skipped.push(format!("{what} ({kind})"));
                        continue;
                    }
                    let material = primitive.material().index().map_or(default_material, |i| i as u32);
                    let uv_set = uv_sets[material as usize];
                    let pose = Pose { weights, joints };
                    let (m, skinned) = self.primitive(&primitive, uv_set, &pose, &what, notes)?;
                    let m = m.with_ids(material, node.index() as u32);
                    if let Some(origin) = skinned {
                        // Skinned vertices are in world space, relative to `origin`.
                        meshes.push((m, DMat4::from_translation(origin)));
                    } else if let Some((last, rest)) = instances.split_last() {
                        for placed in rest {
                            meshes.push((m.clone(), *placed));
                        }
                        meshes.push((m, *last));
                    }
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

        if !skipped.is_empty() {
            let n = skipped.len();
            let shown = skipped.iter().take(3).cloned().collect::<Vec<_>>().join(", ");
            let more = if n > 3 { format!(" and {} more", n - 3) } else { String::new() };
            let s = if n == 1 { "" } else { "s" };
            notes.push(format!("skipped {n} point or line primitive{s} (whitted renders triangles): {shown}{more}"));
        }
        Ok(Placed { meshes, cameras, lights })
    }

    /// Every node's world transform from the file's hierarchy, whether the scene holds the
    /// node or not (skin joints may lie outside it), composed from `locals` in f64. The
    /// walk is iterative, from every node without a parent, each node at most once and no
    /// deeper than [`MAX_DEPTH`]; where a node has no transform, `Err` says why in words
    /// that follow "joint node N".
    pub(super) fn node_worlds(&self, locals: &[DMat4]) -> Vec<Result<DMat4, &'static str>> {
        let n = locals.len();
        let mut parents = vec![0u32; n];
        for node in self.doc.nodes() {
            for child in node.children() {
                parents[child.index()] = parents[child.index()].saturating_add(1);
            }
        }
        let mut worlds: Vec<Result<DMat4, &'static str>> =
            vec![Err("is not below a root node (it is in a cycle, or below a node with two parents)"); n];
        let mut stack: Vec<(usize, DMat4, usize)> =
            (0..n).filter(|&i| parents[i] == 0).map(|i| (i, DMat4::IDENTITY, 0)).collect();
        let nodes: Vec<gltf::Node> = self.doc.nodes().collect();
        while let Some((i, parent, depth)) = stack.pop() {
            // A node with two parents is reached from each (at most twice each, as its
            // parents are reached once): it has no single world transform.
            if parents[i] > 1 {
                worlds[i] = Err("has more than one parent");
                continue;
            }
            // Below a node too deep or not finite, the children are too (and say so).
            let world = parent * locals[i];
            worlds[i] = if depth > MAX_DEPTH {
                Err("is nested deeper than the walk goes")
            } else if !world.is_finite() || !world.as_mat4().is_finite() {
                Err("has a world transform that is not finite")
            } else {
                Ok(world)
            };
            stack.extend(nodes[i].children().map(|c| (c.index(), world, depth + 1)));
        }
        worlds
    }

    /// The instance transforms of `node`'s EXT_mesh_gpu_instancing (`T * R * S` each, from
    /// its TRANSLATION, ROTATION and SCALE accessors, any of which may be absent), or
    /// `None` without the extension.
    fn instances(&self, node: &gltf::Node, what: &str) -> Result<Option<Vec<DMat4>>, LoadError> {
        let Some(ext) = node.extension_value("EXT_mesh_gpu_instancing") else { return Ok(None) };
        let what = format!("{what} EXT_mesh_gpu_instancing");
        let attributes = ext.get("attributes").and_then(|a| a.as_object());
        let accessor = |name: &str| -> Result<Option<gltf::Accessor>, LoadError> {
            let Some(index) = attributes.and_then(|a| a.get(name)) else { return Ok(None) };
            let index =
                index.as_u64().ok_or_else(|| self.invalid(&what, format!("{name} is not an accessor index")))?;
            self.doc
                .accessors()
                .nth(index as usize)
                .map(Some)
                .ok_or_else(|| self.invalid(&what, format!("{name} names accessor {index}, which does not exist")))
        };
        let read = |name: &str, n: usize| -> Result<Option<Vec<f32>>, LoadError> {
            accessor(name)?.map(|a| self.components(&a, n, &format!("{name} of {what}"), |v| v as f32)).transpose()
        };
        let (t, r, s) = (read("TRANSLATION", 3)?, read("ROTATION", 4)?, read("SCALE", 3)?);
        let counts: Vec<usize> =
            [(&t, 3), (&r, 4), (&s, 3)].iter().filter_map(|(v, n)| v.as_ref().map(|v| v.len() / n)).collect();
        let Some(&count) = counts.first() else {
            return Err(self.invalid(&what, "has no TRANSLATION, ROTATION or SCALE"));
        };
        if counts.iter().any(|&c| c != count) {
            return Err(self.invalid(&what, format!("has attributes of different counts {counts:?}")));
        }
        Ok(Some(
            (0..count)
                .map(|i| {
                    let translation =
                        t.as_ref().map_or(glam::DVec3::ZERO, |t| glam::Vec3::from_slice(&t[3 * i..]).as_dvec3());
                    let rotation = r
                        .as_ref()
                        .map_or(glam::DQuat::IDENTITY, |r| glam::Quat::from_slice(&r[4 * i..]).as_dquat().normalize());
                    let scale = s.as_ref().map_or(glam::DVec3::ONE, |s| glam::Vec3::from_slice(&s[3 * i..]).as_dvec3());
                    DMat4::from_scale_rotation_translation(scale, rotation, translation)
                })
                .collect(),
        ))
    }

    /// One primitive as a mesh, posed as `pose` says; what had to be fixed goes to
    /// `notes`. The mesh is in object space, or for a skinned primitive in world space
    /// relative to the returned origin.
    fn primitive(
        &self,
        primitive: &gltf::Primitive,
        uv_sets: super::materials::UvSets,
        pose: &Pose,
        what: &str,
        notes: &mut Vec<String>,
    ) -> Result<(Mesh, Option<DVec3>), LoadError> {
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
            Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip => {
                unreachable!("the walk skips point and line primitives")
            }
        };
        // The pose: morph targets at the node's weights, then its skin.
        let mut positions = self.morphed(primitive, &gltf::Semantic::Positions, positions, pose.weights, what)?;
        let mut normals = match primitive.get(&gltf::Semantic::Normals) {
            Some(a) => {
                // Zero and non-finite normals become zero (after the morph targets' sum
                // and the skin, too) and the face normal is used where they would be
                // interpolated.
                let values = self.components(&a, 3, &format!("NORMAL of {what}"), |v| v as f32)?;
                let raw = values.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2]));
                let normals = if primitive.morph_targets().len() == 0 {
                    raw.map(Vec3::normalize_or_zero).collect()
                } else {
                    let usable: Vec<bool> = raw.clone().map(|n| n.normalize_or_zero() != Vec3::ZERO).collect();
                    let raw = raw.zip(&usable).map(|(n, &ok)| if ok { n } else { Vec3::ZERO }).collect();
                    let mut normals = self.morphed(primitive, &gltf::Semantic::Normals, raw, pose.weights, what)?;
                    for (n, ok) in normals.iter_mut().zip(usable) {
                        *n = if ok { n.normalize_or_zero() } else { Vec3::ZERO };
                    }
                    normals
                };
                Some((a, normals))
            }
            None => None,
        };
        // Kept for the directions a skin also poses (`Skinning::directions`).
        let skinning = pose.joints.map(|j| self.skinning(primitive, j, positions.len(), what, notes)).transpose()?;
        let skinned = skinning.as_ref().map(|s| s.apply(&mut positions, normals.as_mut().map(|(_, n)| &mut n[..])));
        let mut mesh = Mesh::new(positions, triangles).map_err(|e| self.invalid(what, e.to_string()))?;
        if let Some((a, normals)) = normals {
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
        if let Some(set) = uv_sets[1]
            && let Some(a) = primitive.get(&gltf::Semantic::TexCoords(set))
        {
            let uvs = self.vec2s(&a, &format!("TEXCOORD_{set} of {what}"))?;
            mesh = mesh.with_uvs1(uvs).map_err(|e| self.invalid(what, e.to_string()))?;
        }
        if let Some(set) = uv_sets[0]
            && let Some(a) = primitive.get(&gltf::Semantic::TexCoords(set))
        {
            let uvs = self.vec2s(&a, &format!("TEXCOORD_{set} of {what}"))?;
            mesh = mesh.with_uvs(uvs).map_err(|e| self.invalid(what, e.to_string()))?;
        }
        if let Some(a) = primitive.get(&gltf::Semantic::Colors(0)) {
            // RGB or RGBA (an RGB color's alpha is 1), linear; float or normalized
            // integers. The alpha multiplies the material's (alphaMode MASK and BLEND).
            let n = a.dimensions().multiplicity();
            let what = format!("COLOR_0 of {what}");
            if n != 3 && n != 4 {
                return Err(self.invalid(
                    format!("accessor {} ({what})", a.index()),
                    format!("has type {}, expected VEC3 or VEC4", super::buffers::dimensions_name(a.dimensions())),
                ));
            }
            let values = self.components(&a, n, &what, |v| v as f32)?;
            let colors: Vec<glam::Vec4> = values
                .chunks_exact(n)
                .map(|c| glam::Vec4::new(c[0], c[1], c[2], if n == 4 { c[3] } else { 1.0 }))
                .collect();
            if colors.iter().any(|c| !c.is_finite() || c.min_element() < 0.0) {
                return Err(self.invalid(
                    format!("accessor {} ({what})", a.index()),
                    "has a color that is negative or not finite",
                ));
            }
            mesh = mesh.with_colors(colors).map_err(|e| self.invalid(&what, e.to_string()))?;
        }
        // Tangents only for a normal texture: the file's, posed by morph targets and skins
        // like the surface (w, the bitangent's sign, stays), else MikkTSpace's, as glTF
        // asks (without either, the hit's triangle gives the frame).
        if let Some(normal) = primitive.material().normal_texture() {
            if let Some(a) = primitive.get(&gltf::Semantic::Tangents) {
                let tangents = self.tangents(&a, &format!("TANGENT of {what}"))?;
                let xyz = tangents.iter().map(|t| t.truncate()).collect();
                let mut xyz = self.morphed(primitive, &gltf::Semantic::Tangents, xyz, pose.weights, what)?;
                if let Some(skinning) = &skinning {
                    skinning.directions(&mut xyz);
                }
                let tangents = xyz.iter().zip(&tangents).map(|(v, t)| v.extend(t.w)).collect();
                mesh = mesh.with_tangents(tangents).map_err(|e| self.invalid(what, e.to_string()))?;
            } else {
                let set = usize::from(uv_sets[0] != Some(normal.tex_coord()));
                // MikkTSpace's w makes the bitangent run along +v; glTF's runs the other
                // way (its v runs down the image, a normal texture's green up it).
                if mesh.generate_tangents(set) {
                    mesh.flip_bitangents();
                } else {
                    notes
                        .push(format!("{what}: MikkTSpace could not make tangents; each triangle's own frame is used"));
                }
            }
        }
        Ok((mesh, skinned))
    }
}

impl Loader<'_> {
    /// A TANGENT accessor's tangents (VEC4: xyz, and w the bitangent's sign, +1 or -1).
    fn tangents(&self, a: &gltf::Accessor, what: &str) -> Result<Vec<glam::Vec4>, LoadError> {
        if a.dimensions() != gltf::accessor::Dimensions::Vec4 {
            return Err(self.invalid(
                format!("accessor {} ({what})", a.index()),
                format!("has type {}, expected VEC4", super::buffers::dimensions_name(a.dimensions())),
            ));
        }
        let values = self.components(a, 4, what, |v| v as f32)?;
        let tangents: Vec<glam::Vec4> = values.chunks_exact(4).map(glam::Vec4::from_slice).collect();
        if tangents.iter().any(|t| !t.is_finite()) {
            return Err(self.invalid(format!("accessor {} ({what})", a.index()), "has a tangent that is not finite"));
        }
        Ok(tangents)
    }
}

/// The center of the bounds of every vertex in world space (f64), or the origin for a
/// scene without meshes.
pub(super) fn world_center(meshes: &[(Mesh, DMat4)]) -> DVec3 {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for (mesh, world) in meshes {
        for p in mesh.positions() {
            let q = world.transform_point3(p.as_dvec3());
            lo = lo.min(q);
            hi = hi.max(q);
        }
    }
    if lo.is_finite() && hi.is_finite() { (lo + hi) * 0.5 } else { DVec3::ZERO }
}

#[cfg(test)]
mod tests {
    use super::super::load_slice;
    use super::super::test_files::{gltf_with, triangle_file, world};
    use glam::{DVec3, Vec3};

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
        assert_eq!(world(&scene, scene.meshes[0].positions()[1]), Vec3::new(12.0, 2.0, 0.0));
        // Render space is centered on the scene's bounds, (10..12, 2..4, 0).
        assert_eq!(scene.render_origin, DVec3::new(11.0, 3.0, 0.0));
        assert_eq!(scene.meshes[0].instance(), 1);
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
            assert_eq!(load_slice(&file, "t.gltf", None).unwrap().meshes[0].indices(), expected, "mode {mode}");
        }
    }

    /// EXT_mesh_gpu_instancing: the mesh once per instance, each instance's T * R * S
    /// applied in the node's frame (here the node moves everything up by 1): a triangle
    /// at (0, 0, 0) with instances at the origin and at (5, 0, 0) turned a quarter about
    /// z and scaled by 2 puts vertex (1, 0, 0) at (1, 0, 0) + (0, 1, 0) and at (5, 2, 0) +
    /// (0, 1, 0).
    #[test]
    fn instanced_meshes_are_placed_once_per_instance() {
        let h = std::f32::consts::FRAC_1_SQRT_2;
        // TRIANGLE (9 floats), then the translations (6) and rotations (8) and scales (6).
        let mut floats = super::super::test_files::TRIANGLE.to_vec();
        floats.extend([0.0, 0.0, 0.0, 5.0, 0.0, 0.0]);
        floats.extend([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, h, h]);
        floats.extend([1.0, 1.0, 1.0, 2.0, 2.0, 2.0]);
        let file = gltf_with(
            &floats,
            &[],
            r#""scenes": [{"nodes": [0]}], "extensionsUsed": ["EXT_mesh_gpu_instancing"],
            "nodes": [{"mesh": 0, "translation": [0, 1, 0], "extensions": {"EXT_mesh_gpu_instancing":
                {"attributes": {"TRANSLATION": 1, "ROTATION": 2, "SCALE": 3}}}}],
            "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
            "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
                          {"bufferView": 1, "componentType": 5126, "count": 2, "type": "VEC3"},
                          {"bufferView": 2, "componentType": 5126, "count": 2, "type": "VEC4"},
                          {"bufferView": 3, "componentType": 5126, "count": 2, "type": "VEC3"}],
            "bufferViews": [{"buffer": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 24},
                            {"buffer": 0, "byteOffset": 60, "byteLength": 32}, {"buffer": 0, "byteOffset": 92, "byteLength": 24}]"#,
        );
        let scene = load_slice(&file, "t.gltf", None).unwrap();
        assert_eq!(scene.meshes.len(), 2);
        let moved = |m: usize| world(&scene, scene.meshes[m].positions()[1]);
        assert!((moved(0) - Vec3::new(1.0, 1.0, 0.0)).length() < 1e-5, "{}", moved(0));
        assert!((moved(1) - Vec3::new(5.0, 3.0, 0.0)).length() < 1e-5, "{}", moved(1));
    }

    /// Point and line primitives (modes 0 to 3) are skipped with a note naming them; the
    /// triangles beside them render (a file of them was refused whole, as
    /// MeshPrimitiveModes was).
    #[test]
    fn points_and_lines_are_skipped_with_a_note() {
        let quad = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0];
        let primitives: Vec<String> =
            [4, 0, 1, 2, 3].iter().map(|m| format!(r#"{{"attributes": {{"POSITION": 0}}, "mode": {m}}}"#)).collect();
        let file = gltf_with(
            &quad,
            &[],
            &format!(
                r#""scenes": [{{"nodes": [0]}}], "nodes": [{{"mesh": 0}}],
                "meshes": [{{"name": "modes", "primitives": [{}]}}],
                "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}}],
                "bufferViews": [{{"buffer": 0, "byteLength": 36}}]"#,
                primitives.join(", ")
            ),
        );
        let scene = load_slice(&file, "t.gltf", None).unwrap();
        assert_eq!(scene.meshes.len(), 1);
        let note = scene.notes.iter().find(|n| n.starts_with("skipped")).expect("a note on the skipped primitives");
        assert_eq!(
            note,
            "skipped 4 point or line primitives (whitted renders triangles): mesh 0 'modes' primitive 1 (points), \
             mesh 0 'modes' primitive 2 (lines), mesh 0 'modes' primitive 3 (a line loop) and 1 more"
        );
    }
}
