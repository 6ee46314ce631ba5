//! The acceleration structure: every world-space triangle of the scene in one BVH, with
//! closest-hit and occlusion queries that intersect through the watertight test of
//! [`crate::triangle`]. All queries run through one traversal, so a closest hit and an
//! occlusion test of the same ray reject the same self-hits.
//!
//! The default tree is whitted's own 4-wide one ([`crate::wide`]), whose packets name
//! the gathered triangles directly. obvhs's trees (kept for comparison) hand their
//! callback an index into their own leaf order; for them the triangles are copied into
//! that order once after the build so the callback indexes them directly.

use std::time::{Duration, Instant};

use glam::{Vec2, Vec3, Vec3A, Vec4};
use obvhs::{
    Boundable, BvhBuildParams,
    aabb::Aabb,
    bvh2::{Bvh2, builder::build_bvh2},
    cwbvh::{CwBvh, builder::build_cwbvh},
    ray::{Ray as BvhRay, RayHit},
};

use crate::wide::{self, BoxRay, Bvh, Bvh4, Bvh8, Prim};
use crate::{Mesh, Ray, offset::gamma, triangle::WatertightRay};

/// Which tree to build. See docs/bvh.md and docs/performance.md for the measurements
/// behind the default.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BvhKind {
    /// obvhs's binary tree as it builds it, walked by obvhs.
    Bvh2,
    /// Compressed 8-wide tree (Ylitie, Karras, Laine 2017). Its quantized child boxes
    /// lose hits in scenes scaled to micrometers (a 1e-6 m cube is missed).
    CwBvh,
    /// The default: whitted's own 4-wide tree ([`crate::wide`]), built by binned SAH,
    /// with full-precision boxes and leaves of four-triangle packets, walked with SSE box
    /// and triangle tests. 2.4x BVH2's rays per second on engine (docs/performance.md),
    /// the same answers.
    #[default]
    Wide4,
    /// whitted's 8-wide tree: [`BvhKind::Wide4`]'s builder opening each node into up to
    /// eight children, walked with AVX box tests where the processor has AVX (SSE, four
    /// boxes at a time, elsewhere: the same tree and answers on every machine).
    Wide8,
}

impl BvhKind {
    /// whitted's own trees, whose leaves are four-triangle packets.
    fn is_wide(self) -> bool {
        matches!(self, BvhKind::Wide4 | BvhKind::Wide8)
    }
}

/// Build effort: obvhs's `fast_build`, `medium_build` and `slow_build` presets.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum BvhQuality {
    Fast,
    #[default]
    Medium,
    High,
}

impl BvhQuality {
    /// SAH bins per axis of whitted's own builder ([`BvhKind::Wide4`]).
    fn bins(self) -> usize {
        match self {
            BvhQuality::Fast => 8,
            BvhQuality::Medium => 16,
            BvhQuality::High => 32,
        }
    }

    fn params(self) -> BvhBuildParams {
        match self {
            BvhQuality::Fast => BvhBuildParams::fast_build(),
            BvhQuality::Medium => BvhBuildParams::medium_build(),
            BvhQuality::High => BvhBuildParams::slow_build(),
        }
    }
}

/// What the build did, for the render summary.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BuildStats {
    /// Triangles in the tree.
    pub n_triangles: usize,
    /// Triangles left out because they have no area or a non-finite vertex: no ray can
    /// hit them, and they would only slow the build.
    pub n_degenerate: usize,
    /// Exact copies of an earlier triangle (the same three vertex positions in any
    /// order), left out: a ray hits the first copy at the same `t`, and obvhs's builder
    /// slows down superlinearly on piles of identical boxes (10k copies took 6 s).
    pub n_duplicates: usize,
    /// Wall time of the whole build, remapping included.
    pub build_time: Duration,
    pub kind: BvhKind,
    pub quality: BvhQuality,
}

/// What an [`Accel`] holds in memory, in bytes (the vectors' lengths, not their
/// capacities).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MemoryStats {
    /// The tree: obvhs's nodes, its primitive order and the vectors it keeps beside them.
    pub tree: usize,
    /// The triangles copied into leaf order, and which mesh triangle each one is.
    pub leaf_triangles: usize,
    /// The meshes: positions, normals, texture coordinates, indices.
    pub meshes: usize,
}

impl MemoryStats {
    pub fn total(&self) -> usize {
        self.tree + self.leaf_triangles + self.meshes
    }
}

/// A ray's closest intersection with the scene, in world space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Ray parameter of the hit (distance when the direction is unit length).
    pub t: f32,
    /// The hit point, interpolated from the barycentrics (not `origin + t * direction`,
    /// which carries the error of `t`).
    pub point: Vec3,
    /// Per-axis bound on the absolute floating-point error of `point`.
    pub point_error: Vec3,
    /// Weights of the triangle's three vertices.
    pub barycentrics: [f32; 3],
    /// Index of the mesh in the list given to [`Accel::build`].
    pub mesh: u32,
    /// Index of the triangle in its mesh.
    pub triangle: u32,
    /// The mesh's opaque material id.
    pub material: u32,
    /// The mesh's opaque instance id.
    pub instance: u32,
    /// Unit normal of the triangle's plane, on the side the winding gives (counter-
    /// clockwise seen from the front).
    pub geometric_normal: Vec3,
    /// Unit interpolated vertex normal, or the geometric normal for meshes without
    /// normals (and where the interpolated normal vanishes).
    pub shading_normal: Vec3,
    /// Interpolated texture coordinate, when the mesh has them.
    pub uv: Option<Vec2>,
    /// Interpolated second texture coordinate, when the mesh has a second set.
    pub uv1: Option<Vec2>,
    /// Interpolated vertex color (RGBA), when the mesh has them.
    pub color: Option<Vec4>,
    /// Interpolated tangent (xyz not normalised; w the bitangent's sign of the first
    /// vertex), when the mesh has them.
    pub tangent: Option<Vec4>,
}

/// What [`Accel::traverse`] looks for.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Query {
    /// The closest hit.
    Closest,
    /// Any hit: the walk stops at the first.
    Any,
}

/// A triangle found by [`Accel::traverse`], by its index in the leaf order.
struct LeafHit {
    leaf: usize,
    t: f32,
    barycentrics: [f32; 3],
}

enum Tree {
    Empty,
    Bvh2(Bvh2),
    CwBvh(CwBvh),
    Wide4(Bvh4),
    Wide8(Bvh8),
}

/// The scene's triangles and the BVH over them.
pub struct Accel {
    meshes: Vec<Mesh>,
    tree: Tree,
    /// Triangle vertices in the tree's leaf order; empty for [`BvhKind::Wide4`], whose
    /// packets hold them.
    leaf_triangles: Vec<[Vec3; 3]>,
    /// `(mesh, triangle)` of each entry of `leaf_triangles`.
    leaf_refs: Vec<(u32, u32)>,
    stats: BuildStats,
}

/// A triangle as the builder sees it: its box is padded so that a ray lying exactly in
/// one of the box's planes (a ray along a mesh's flat face or edge) is not culled by the
/// slab test before the watertight test can claim it.
struct PaddedTriangle([Vec3; 3]);

impl Boundable for PaddedTriangle {
    fn aabb(&self) -> Aabb {
        let [a, b, c] = self.0;
        let min = a.min(b).min(c);
        let max = a.max(b).max(c);
        // About 8 ulps of the largest coordinate, plus the smallest normal f32.
        let pad = Vec3::splat(min.abs().max(max.abs()).max_element() * (8.0 * f32::EPSILON) + f32::MIN_POSITIVE);
        Aabb::new((min - pad).into(), (max + pad).into())
    }
}

/// obvhs's ray, with reciprocal directions that stay finite and keep the direction's
/// sign: obvhs's own `safe_inverse` clamps components below f32::EPSILON to 1/EPSILON,
/// which narrows the slabs of rays nearly parallel to an axis and culls real hits.
fn bvh_ray(ray: &Ray, t_max: f32) -> BvhRay {
    let mut r = BvhRay::new(ray.origin.into(), ray.direction.into(), 0.0, t_max);
    let inv = |d: f32| {
        let m = 1.0 / d.abs().max(1e-30);
        if d < 0.0 { -m } else { m }
    };
    r.inv_direction = Vec3A::new(inv(ray.direction.x), inv(ray.direction.y), inv(ray.direction.z));
    r
}

/// The bit patterns of a triangle's vertices, sorted: equal for the same triangle in
/// any vertex order (and so for either winding).
fn triangle_key(vertices: [Vec3; 3]) -> [[u32; 3]; 3] {
    // +0.0 and -0.0 are the same point.
    let mut key = vertices.map(|v| (v + Vec3::ZERO).to_array().map(f32::to_bits));
    // Three compare-and-swaps sort three entries (a general sort call cost a third of
    // the duplicate search on big's 2M triangles).
    for (i, j) in [(0, 1), (1, 2), (0, 1)] {
        if key[i] > key[j] {
            key.swap(i, j);
        }
    }
    key
}

/// A 64-bit hash of a triangle key (a multiply-xorshift mix of its nine words).
fn key_hash(key: &[[u32; 3]; 3]) -> u64 {
    let mut h: u64 = 0x9e37_79b9_7f4a_7c15;
    for &word in key.as_flattened() {
        h = (h ^ u64::from(word)).wrapping_mul(0xff51_afd7_ed55_8ccd);
        h ^= h >> 32;
    }
    h
}

fn is_degenerate([a, b, c]: [Vec3; 3]) -> bool {
    let area2 = (b - a).cross(c - a).length_squared();
    !(a.is_finite() && b.is_finite() && c.is_finite()) || area2 == 0.0 || !area2.is_finite()
}

/// The triangles a tree is built over, in mesh order, and what was left out.
struct Gathered {
    /// `(mesh, triangle)` of each triangle kept.
    refs: Vec<(u32, u32)>,
    n_degenerate: usize,
    n_duplicates: usize,
}

/// Every triangle of `meshes` with area and finite vertices, the first copy of each
/// only (by [`triangle_key`]), in mesh order. In parallel: the keys' hashes are sorted
/// with their positions, so that among equal keys the first triangle is kept, as a
/// walk in order with a set of the keys seen would (the build took 1.06 s of big's 2M
/// triangles that way, one thread hashing).
fn gather(meshes: &[Mesh]) -> Gathered {
    use rayon::prelude::*;
    let mut starts = Vec::with_capacity(meshes.len() + 1);
    starts.push(0usize);
    for mesh in meshes {
        starts.push(starts.last().unwrap() + mesh.n_triangles());
    }
    let total = *starts.last().unwrap();
    let locate = |g: usize| {
        let m = starts.partition_point(|&s| s <= g) - 1;
        (m, g - starts[m])
    };
    // `(mesh, triangle)` only: the vertices are read from the meshes again where needed
    // (on big, 16 MB of candidates instead of 88).
    let candidates: Vec<(u32, u32)> = (0..total)
        .into_par_iter()
        .filter_map(|g| {
            let (m, t) = locate(g);
            (!is_degenerate(meshes[m].triangle(t))).then_some((m as u32, t as u32))
        })
        .collect();
    let vertices = |&(m, t): &(u32, u32)| meshes[m as usize].triangle(t as usize);
    let n_degenerate = total - candidates.len();
    // Sorted by a 64-bit hash of the key (12 bytes to move, not 40), then position;
    // equal keys have equal hashes, so each run of equal hashes is checked in full.
    let mut hashes: Vec<(u64, u32)> =
        candidates.par_iter().enumerate().map(|(i, c)| (key_hash(&triangle_key(vertices(c))), i as u32)).collect();
    hashes.par_sort_unstable();
    let mut duplicate = vec![false; candidates.len()];
    for run in hashes.chunk_by(|a, b| a.0 == b.0).filter(|run| run.len() > 1) {
        for (k, &(_, i)) in run.iter().enumerate() {
            let key = triangle_key(vertices(&candidates[i as usize]));
            duplicate[i as usize] =
                run[..k].iter().any(|&(_, j)| triangle_key(vertices(&candidates[j as usize])) == key);
        }
    }
    drop(hashes);
    let n_duplicates = duplicate.iter().filter(|&&d| d).count();
    let kept = || candidates.par_iter().zip(&duplicate).filter(|(_, d)| !**d).map(|(c, _)| c);
    Gathered { refs: kept().copied().collect(), n_degenerate, n_duplicates }
}

impl Accel {
    /// Builds the default tree kind ([`BvhKind::default`]) over world-space meshes.
    pub fn build(meshes: Vec<Mesh>, quality: BvhQuality) -> Self {
        Self::build_with(meshes, BvhKind::default(), quality)
    }

    /// Builds a tree of the given kind. Runs in the current rayon pool.
    ///
    /// obvhs's pre-splitting (part of its `slow_build` preset for triangle input) is not
    /// used: the generic builder takes the padded boxes.
    pub fn build_with(meshes: Vec<Mesh>, kind: BvhKind, quality: BvhQuality) -> Self {
        let start = Instant::now();
        use rayon::prelude::*;
        let Gathered { refs, n_degenerate, n_duplicates } = gather(&meshes);
        let n_triangles = refs.len();
        let vertices = |&(m, t): &(u32, u32)| meshes[m as usize].triangle(t as usize);
        // obvhs's builders take the triangles themselves; the 4-wide builder reads the
        // vertices from the meshes (on big, 72 MB it does not hold through the build).
        let triangles: Vec<PaddedTriangle> =
            if kind.is_wide() { Vec::new() } else { refs.par_iter().map(|r| PaddedTriangle(vertices(r))).collect() };
        let mut core_time = Duration::ZERO;
        let (tree, order): (Tree, Vec<u32>) = if refs.is_empty() {
            (Tree::Empty, Vec::new())
        } else {
            match kind {
                BvhKind::Bvh2 => {
                    let bvh = build_bvh2(&triangles, quality.params(), &mut core_time);
                    let order = bvh.primitive_indices.clone();
                    (Tree::Bvh2(bvh), order)
                }
                BvhKind::CwBvh => {
                    let bvh = build_cwbvh(&triangles, quality.params(), &mut core_time);
                    let order = bvh.primitive_indices.clone();
                    (Tree::CwBvh(bvh), order)
                }
                BvhKind::Wide4 | BvhKind::Wide8 => {
                    let prims: Vec<Prim> = refs
                        .par_iter()
                        .enumerate()
                        .map(|(i, r)| {
                            let b = PaddedTriangle(vertices(r)).aabb();
                            Prim { lo: b.min.into(), hi: b.max.into(), id: i as u32 }
                        })
                        .collect();
                    let triangle = |id: u32| vertices(&refs[id as usize]);
                    // The packets name the gathered triangles themselves.
                    let tree = if kind == BvhKind::Wide4 {
                        Tree::Wide4(wide::build(prims, quality.bins(), triangle))
                    } else {
                        Tree::Wide8(wide::build(prims, quality.bins(), triangle))
                    };
                    (tree, Vec::new())
                }
            }
        };
        // One entry per leaf reference: with pre-splitting a triangle can appear twice.
        let leaf_triangles =
            if kind.is_wide() { Vec::new() } else { order.iter().map(|&i| triangles[i as usize].0).collect() };
        let leaf_refs = if kind.is_wide() { refs } else { order.iter().map(|&i| refs[i as usize]).collect() };
        let stats = BuildStats { n_triangles, n_degenerate, n_duplicates, build_time: start.elapsed(), kind, quality };
        Self { meshes, tree, leaf_triangles, leaf_refs, stats }
    }

    pub fn stats(&self) -> BuildStats {
        self.stats
    }

    pub fn meshes(&self) -> &[Mesh] {
        &self.meshes
    }

    /// The bytes this structure holds, by part.
    pub fn memory(&self) -> MemoryStats {
        use std::mem::size_of_val;
        let tree = match &self.tree {
            Tree::Empty => 0,
            Tree::Bvh2(b) => {
                size_of_val(&b.nodes[..])
                    + size_of_val(&b.primitive_indices[..])
                    + size_of_val(&b.primitive_indices_freelist[..])
                    + size_of_val(&b.primitives_to_nodes[..])
                    + size_of_val(&b.parents[..])
            }
            Tree::CwBvh(b) => {
                size_of_val(&b.nodes[..])
                    + size_of_val(&b.primitive_indices[..])
                    + b.exact_node_aabbs.as_ref().map_or(0, |a| size_of_val(&a[..]))
            }
            Tree::Wide4(b) => b.memory(),
            Tree::Wide8(b) => b.memory(),
        };
        let meshes = self.meshes.iter().map(Mesh::bytes).sum();
        MemoryStats {
            tree,
            leaf_triangles: size_of_val(&self.leaf_triangles[..]) + size_of_val(&self.leaf_refs[..]),
            meshes,
        }
    }

    /// The closest hit along `ray` with `t` in `(0, ray.t_max)`, or `None`.
    pub fn closest_hit(&self, ray: &Ray) -> Option<Hit> {
        self.closest_hit_counted(ray, &mut 0)
    }

    /// [`closest_hit`](Self::closest_hit), adding to `too_close` the hits rejected as
    /// self-hits (for rays that leave a surface).
    pub fn closest_hit_counted(&self, ray: &Ray, too_close: &mut u32) -> Option<Hit> {
        let found = self.traverse(ray, Query::Closest, too_close)?;
        Some(self.make_hit(found.leaf, found.t, found.barycentrics))
    }

    /// The first blocker found along `ray` for `t` in `(0, ray.t_max)`, as `(mesh,
    /// triangle)`, or `None` when the way is clear. Stops at the first hit (not the
    /// closest). Adds to `too_close` the hits rejected as self-hits.
    pub fn occluder(&self, ray: &Ray, too_close: &mut u32) -> Option<(u32, u32)> {
        self.traverse(ray, Query::Any, too_close).map(|found| self.leaf_refs[found.leaf])
    }

    /// True when anything blocks `ray` for `t` in `(0, ray.t_max)`:
    /// [`occluder`](Self::occluder) without its counts.
    pub fn is_occluded(&self, ray: &Ray) -> bool {
        self.occluder(ray, &mut 0).is_some()
    }

    /// [`closest_hit`](Self::closest_hit) by testing every triangle, without the tree:
    /// the reference a traversal must agree with (same `t` to the bit, or the same miss;
    /// at a tie, a ray through a shared edge, either triangle). O(triangles) per ray.
    pub fn closest_hit_brute_force(&self, ray: &Ray) -> Option<Hit> {
        if !ray.is_valid() {
            return None;
        }
        let wray = WatertightRay::leaving(ray.origin, ray.direction, ray.surface_normal);
        let mut best: Option<LeafHit> = None;
        self.for_each_triangle(|leaf, [a, b, c]| {
            let t_max = best.as_ref().map_or(ray.t_max, |h| h.t);
            if let Some(h) = wray.intersect_counted(a, b, c, 0.0, t_max, &mut 0)
                && h.t < t_max
            {
                best = Some(LeafHit { leaf, t: h.t, barycentrics: h.barycentrics });
            }
            true
        });
        best.map(|h| self.make_hit(h.leaf, h.t, h.barycentrics))
    }

    /// [`is_occluded`](Self::is_occluded) by testing every triangle, without the tree.
    pub fn is_occluded_brute_force(&self, ray: &Ray) -> bool {
        if !ray.is_valid() {
            return false;
        }
        let wray = WatertightRay::leaving(ray.origin, ray.direction, ray.surface_normal);
        let mut occluded = false;
        self.for_each_triangle(|_, [a, b, c]| {
            occluded = wray.intersect_counted(a, b, c, 0.0, ray.t_max, &mut 0).is_some_and(|h| h.t < ray.t_max);
            !occluded
        });
        occluded
    }

    /// Calls `f(leaf id, vertices)` for every triangle in the tree until it returns false.
    fn for_each_triangle(&self, mut f: impl FnMut(usize, [Vec3; 3]) -> bool) {
        let packets = match &self.tree {
            Tree::Wide4(tree) => Some(tree.packets()),
            Tree::Wide8(tree) => Some(tree.packets()),
            _ => None,
        };
        if let Some(packets) = packets {
            for packet in packets {
                for (lane, &id) in packet.ids.iter().enumerate() {
                    if id != crate::triangle::NO_TRIANGLE && !f(id as usize, packet.vertices(lane)) {
                        return;
                    }
                }
            }
        } else {
            for (leaf, &vertices) in self.leaf_triangles.iter().enumerate() {
                if !f(leaf, vertices) {
                    return;
                }
            }
        }
    }

    /// The one traversal behind every query: obvhs's tree walk with the watertight test
    /// of a ray leaving `ray.surface_normal`'s surface (so self-hits are rejected only
    /// along it, in every query), for `t` in `(0, ray.t_max)`.
    ///
    /// `found.t` is the `t` obvhs kept (infinite for [`Query::Any`]); the leaf and
    /// barycentrics are those of the last triangle the test accepted, which for a closest
    /// hit is the kept one: the callback runs again only with a smaller `tmax`.
    fn traverse(&self, ray: &Ray, query: Query, too_close: &mut u32) -> Option<LeafHit> {
        if !ray.is_valid() {
            return None;
        }
        let wray = WatertightRay::leaving(ray.origin, ray.direction, ray.surface_normal);
        let bvh_ray = bvh_ray(ray, ray.t_max);
        let box_ray = BoxRay { origin: bvh_ray.origin.into(), inv_direction: bvh_ray.inv_direction.into() };
        match &self.tree {
            Tree::Wide4(tree) => return Self::traverse_wide(tree, &wray, &box_ray, ray.t_max, query, too_close),
            Tree::Wide8(tree) => return Self::traverse_wide(tree, &wray, &box_ray, ray.t_max, query, too_close),
            _ => {}
        }
        self.traverse_obvhs(&wray, &bvh_ray, query, too_close)
    }

    /// [`traverse`](Self::traverse) through one of whitted's wide trees.
    #[inline(always)]
    fn traverse_wide<const W: usize>(
        tree: &Bvh<W>,
        wray: &WatertightRay,
        box_ray: &BoxRay,
        t_max: f32,
        query: Query,
        too_close: &mut u32,
    ) -> Option<LeafHit> {
        let mut found: Option<LeafHit> = None;
        tree.traverse(box_ray, t_max, |packets, mut t_max| {
            for packet in packets {
                if let Some((lane, h)) = wray.intersect4(packet, 0.0, t_max, too_close) {
                    t_max = h.t;
                    found = Some(LeafHit { leaf: packet.ids[lane] as usize, t: h.t, barycentrics: h.barycentrics });
                    if query == Query::Any {
                        return None;
                    }
                }
            }
            Some(t_max)
        });
        found
    }

    /// [`traverse`](Self::traverse) through obvhs's own walks. Not inlined into it: the
    /// compiler would otherwise zero obvhs's traversal stacks (1.5 kB) on every call of
    /// the 4-wide walk as well (4% of a render).
    #[inline(never)]
    fn traverse_obvhs(
        &self,
        wray: &WatertightRay,
        bvh_ray: &BvhRay,
        query: Query,
        too_close: &mut u32,
    ) -> Option<LeafHit> {
        let bvh_ray = *bvh_ray;
        let mut last: Option<(usize, [f32; 3])> = None;
        let mut intersect = |r: &BvhRay, id: usize| {
            let [a, b, c] = self.leaf_triangles[id];
            match wray.intersect_counted(a, b, c, 0.0, r.tmax, too_close) {
                // obvhs keeps a hit only when it is strictly nearer than the one it has; a
                // tie (a ray through a shared edge or vertex) keeps the first.
                Some(h) if h.t < r.tmax => {
                    last = Some((id, h.barycentrics));
                    h.t
                }
                _ => f32::INFINITY,
            }
        };
        let mut rh = RayHit::none();
        let found = match (&self.tree, query) {
            (Tree::Empty, _) => false,
            (Tree::Bvh2(bvh), Query::Closest) => bvh.ray_traverse(bvh_ray, &mut rh, &mut intersect),
            (Tree::CwBvh(bvh), Query::Closest) => bvh.ray_traverse(bvh_ray, &mut rh, &mut intersect),
            (Tree::Bvh2(bvh), Query::Any) => !bvh.ray_traverse_miss(bvh_ray, &mut intersect),
            (Tree::CwBvh(bvh), Query::Any) => !bvh.ray_traverse_miss(bvh_ray, &mut intersect),
            (Tree::Wide4(_) | Tree::Wide8(_), _) => unreachable!("walked above"),
        };
        if !found {
            return None;
        }
        let (leaf, barycentrics) = last?;
        debug_assert!(query == Query::Any || leaf == rh.primitive_id as usize);
        Some(LeafHit { leaf, t: rh.t, barycentrics })
    }

    /// The point shadow rays should start from, and its error bound: the hit point lifted
    /// onto the smooth surface that the vertex normals describe, where the mesh has
    /// normals and the surface bulges above the facet there.
    ///
    /// Shadow rays from the flat facet of a coarse mesh with smooth normals find the
    /// neighbouring facets in the way near the shadow terminator, and the smoothly shaded
    /// surface shows dark steps. Following Hanika, "Hacking the Shadow Terminator" (Ray
    /// Tracing Gems II, ch. 4, 2021), the point is moved out of each vertex's tangent plane
    /// that it lies below, weighted by the barycentrics. `side` is 1.0 when the normals
    /// face the viewer as stored and -1.0 when the surface is seen from behind.
    pub fn shadow_point(&self, hit: &Hit, side: f32) -> (Vec3, Vec3) {
        let mesh = &self.meshes[hit.mesh as usize];
        let Some(normals) = &mesh.normals else {
            return (hit.point, hit.point_error);
        };
        let indices = mesh.indices[hit.triangle as usize].map(|i| i as usize);
        let mut lift = Vec3::ZERO;
        for (k, &i) in indices.iter().enumerate() {
            let n = normals[i] * side;
            let below = (hit.point - mesh.positions[i]).dot(n).min(0.0);
            lift -= hit.barycentrics[k] * below * n;
        }
        if lift == Vec3::ZERO || !lift.is_finite() {
            return (hit.point, hit.point_error);
        }
        let point = hit.point + lift;
        (point, hit.point_error + gamma(4) * (point.abs() + lift.abs()))
    }

    /// True when the line from `from` along `direction` (forward only) passes through the
    /// hit's own triangle. For a light behind a facet that a smooth shading normal still
    /// sees: the light is blocked by the facet itself exactly when this holds from the
    /// lifted shadow point (a thin wall lit from behind), and not blocked when the line
    /// passes beside the facet (a smooth sphere near its terminator).
    pub fn crosses_own_triangle(&self, hit: &Hit, from: Vec3, direction: Vec3) -> bool {
        let [a, b, c] = self.meshes[hit.mesh as usize].triangle(hit.triangle as usize);
        let n = (b - a).cross(c - a);
        let denom = direction.dot(n);
        if denom == 0.0 || !denom.is_finite() {
            return false;
        }
        let t = (a - from).dot(n) / denom;
        if t.is_nan() || t < 0.0 {
            return false;
        }
        let x = from + t * direction;
        // Inside when x is on the inner side of all three edges.
        let inside = |p: Vec3, q: Vec3| (q - p).cross(x - p).dot(n) >= 0.0;
        inside(a, b) && inside(b, c) && inside(c, a)
    }

    fn make_hit(&self, leaf_id: usize, t: f32, barycentrics: [f32; 3]) -> Hit {
        let (mesh_idx, tri) = self.leaf_refs[leaf_id];
        self.hit_at(mesh_idx, tri, t, barycentrics)
    }

    /// The hit on triangle `tri` of mesh `mesh_idx` at `barycentrics` (weights of its three
    /// vertices), as a ray meeting it at parameter `t` would find it: for shading a
    /// triangle at a point of its own choosing (its centroid, its vertices).
    ///
    /// # Panics
    /// When the mesh or the triangle does not exist.
    pub fn hit_at(&self, mesh_idx: u32, tri: u32, t: f32, barycentrics: [f32; 3]) -> Hit {
        let mesh = &self.meshes[mesh_idx as usize];
        let [i0, i1, i2] = mesh.indices[tri as usize].map(|i| i as usize);
        let [p0, p1, p2] = [mesh.positions[i0], mesh.positions[i1], mesh.positions[i2]];
        let [b0, b1, b2] = barycentrics;
        let point = b0 * p0 + b1 * p1 + b2 * p2;
        let point_error = gamma(7) * ((b0 * p0).abs() + (b1 * p1).abs() + (b2 * p2).abs());
        let geometric_normal = (p1 - p0).cross(p2 - p0).normalize();
        let shading_normal = mesh
            .normals
            .as_ref()
            .map(|n| (b0 * n[i0] + b1 * n[i1] + b2 * n[i2]).normalize_or_zero())
            .filter(|n| *n != Vec3::ZERO && n.is_finite())
            .unwrap_or(geometric_normal);
        let uv = mesh.uvs.as_ref().map(|uv| b0 * uv[i0] + b1 * uv[i1] + b2 * uv[i2]);
        let uv1 = mesh.uvs1.as_ref().map(|uv| b0 * uv[i0] + b1 * uv[i1] + b2 * uv[i2]);
        let color = mesh.colors.as_ref().map(|c| b0 * c[i0] + b1 * c[i1] + b2 * c[i2]);
        let tangent = mesh.tangents.as_ref().map(|t| (b0 * t[i0] + b1 * t[i1] + b2 * t[i2]).truncate().extend(t[i0].w));
        Hit {
            t,
            point,
            point_error,
            barycentrics,
            mesh: mesh_idx,
            triangle: tri,
            material: mesh.material,
            instance: mesh.instance,
            geometric_normal,
            shading_normal,
            uv,
            uv1,
            color,
            tangent,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Mat4;
    use proptest::prelude::*;

    /// A closed unit cube centred at the origin, 12 triangles, outward winding.
    fn cube() -> Mesh {
        crate::shapes::cuboid(Vec3::splat(-0.5), Vec3::splat(0.5), false)
    }

    fn brute_force(meshes: &[Mesh], ray: &Ray) -> Option<f32> {
        let w = WatertightRay::new(ray.origin, ray.direction);
        meshes
            .iter()
            .flat_map(|m| (0..m.n_triangles()).map(move |t| m.triangle(t)))
            .filter_map(|[a, b, c]| w.intersect(a, b, c, 0.0, ray.t_max).map(|h| h.t))
            .min_by(f32::total_cmp)
    }

    /// An f64 reference that shares nothing with the triangle test: the ray clipped by
    /// the face planes of a convex mesh wound to face out. `Some(Some(t))` for the first
    /// `t > 0` where the ray meets the surface (the entry, or the exit from inside),
    /// `Some(None)` for a miss, `None` when the ray passes within 1e-6 of the surface's
    /// edges or faces (at t scaled by the direction) and f32 rounding may go either way.
    fn convex_reference(mesh: &Mesh, ray: &Ray) -> Option<Option<f64>> {
        let (o, d) = (ray.origin.as_dvec3(), ray.direction.as_dvec3());
        let margin = 1e-6;
        let (mut enter, mut exit) = (f64::NEG_INFINITY, f64::INFINITY);
        let mut ambiguous = false;
        for [a, b, c] in (0..mesh.n_triangles()).map(|t| mesh.triangle(t)) {
            let (a, b, c) = (a.as_dvec3(), b.as_dvec3(), c.as_dvec3());
            let n = (b - a).cross(c - a).normalize();
            // Inside the half-space where n . (o + t d - a) <= 0.
            let (num, denom) = (n.dot(a - o), n.dot(d));
            if denom.abs() < margin {
                ambiguous |= num.abs() < margin;
                if num < 0.0 {
                    return Some(None);
                }
            } else if denom > 0.0 {
                exit = exit.min(num / denom);
            } else {
                enter = enter.max(num / denom);
            }
        }
        let scale = margin / ray.direction.length() as f64;
        if ambiguous || (exit - enter).abs() < scale || enter.abs() < scale || exit.abs() < scale {
            return None;
        }
        Some((enter < exit && exit > 0.0).then_some(if enter > 0.0 { enter } else { exit }))
    }

    #[test]
    fn convex_reference_enters_exits_and_misses() {
        let ray = |o: Vec3, d: Vec3| convex_reference(&cube(), &Ray::new(o, d));
        assert_eq!(ray(Vec3::new(0.1, 0.2, 5.0), Vec3::NEG_Z), Some(Some(4.5)));
        assert_eq!(ray(Vec3::new(0.1, 0.2, 0.0), Vec3::NEG_Z), Some(Some(0.5)));
        assert_eq!(ray(Vec3::new(0.7, 0.2, 5.0), Vec3::NEG_Z), Some(None));
        assert_eq!(ray(Vec3::new(0.5, 0.2, 5.0), Vec3::NEG_Z), None);
    }

    #[test]
    fn cube_hit_has_outward_normal_and_exact_point() {
        for kind in [BvhKind::Bvh2, BvhKind::CwBvh] {
            let accel = Accel::build_with(vec![cube()], kind, BvhQuality::Medium);
            let hit = accel.closest_hit(&Ray::new(Vec3::new(0.1, 0.2, 5.0), Vec3::NEG_Z)).unwrap();
            assert!((hit.t - 4.5).abs() < 1e-6);
            assert!((hit.point - Vec3::new(0.1, 0.2, 0.5)).length() < 1e-6);
            assert_eq!(hit.geometric_normal, Vec3::Z);
            assert!(hit.point_error.max_element() < 1e-6);
        }
    }

    /// On a facet of an octahedron with the vertex normals of the circumscribed sphere,
    /// the lifted point lies between the facet and the sphere, and at a vertex it stays.
    #[test]
    fn shadow_point_lifts_toward_the_smooth_surface() {
        let p = vec![Vec3::X, Vec3::Y, Vec3::Z];
        let mesh = Mesh::new(p.clone(), vec![[0, 1, 2]]).unwrap().with_normals(p).unwrap();
        let accel = Accel::build(vec![mesh], BvhQuality::Fast);
        let center = Vec3::splat(1.0 / 3.0);
        let hit = accel.closest_hit(&Ray::new(center * 2.0, -center)).unwrap();
        let (lifted, _) = accel.shadow_point(&hit, 1.0);
        let r = lifted.length();
        assert!(r > center.length() + 0.1 && r <= 1.0, "{r}");
        let corner = accel.closest_hit(&Ray::new(Vec3::new(2.0, 0.0, 0.0), Vec3::NEG_X)).unwrap();
        assert!((accel.shadow_point(&corner, 1.0).0 - Vec3::X).length() < 1e-5);
    }

    #[test]
    fn occlusion_respects_t_max() {
        let accel = Accel::build(vec![cube()], BvhQuality::Medium);
        let ray = |t_max| Ray::segment(Vec3::new(0.0, 0.0, 5.0), Vec3::NEG_Z, t_max);
        assert!(accel.is_occluded(&ray(4.6)));
        assert!(!accel.is_occluded(&ray(4.4)));
    }

    #[test]
    fn degenerate_triangles_are_left_out() {
        let mut mesh = cube();
        mesh.positions.push(Vec3::ZERO);
        mesh.indices.push([8, 8, 8]);
        let accel = Accel::build(vec![mesh], BvhQuality::Fast);
        assert_eq!(accel.stats().n_triangles, 12);
        assert_eq!(accel.stats().n_degenerate, 1);
    }

    /// Many exact copies of the same triangle (in any vertex order) build as
    /// one, so the build stays fast; the copy's hit is the original's.
    #[test]
    fn duplicated_triangles_build_fast_as_one() {
        let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y];
        let tris: Vec<[u32; 3]> = (0..200_000).map(|i| if i % 2 == 0 { [0, 1, 2] } else { [2, 1, 0] }).collect();
        let accel = Accel::build(vec![Mesh::new(p, tris).unwrap()], BvhQuality::Medium);
        eprintln!("200k duplicates: built in {:?}", accel.stats().build_time);
        assert_eq!((accel.stats().n_triangles, accel.stats().n_duplicates), (1, 199_999));
        let hit = accel.closest_hit(&Ray::new(Vec3::new(0.2, 0.2, 1.0), Vec3::NEG_Z)).unwrap();
        assert_eq!(hit.triangle, 0);
    }

    /// Copies are counted and left out at any number: the test above fails on a build
    /// without deduplication only after minutes (obvhs's build on 200k identical boxes),
    /// this one at once. The copies are the same vertices in another order or winding;
    /// a triangle sharing two of them is not a copy.
    #[test]
    fn copies_of_a_triangle_are_counted_as_duplicates() {
        let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(1.0, 1.0, 0.0)];
        let tris = vec![[0, 1, 2], [1, 2, 0], [2, 1, 0], [1, 3, 2]];
        let accel = Accel::build(vec![Mesh::new(p, tris).unwrap()], BvhQuality::Medium);
        assert_eq!((accel.stats().n_triangles, accel.stats().n_duplicates), (2, 2));
    }

    /// The same cube at every scale from 1e-6 to 1e6 is hit at the same scaled
    /// t by the default tree.
    #[test]
    fn hits_at_every_scale() {
        for s in [1e-6f32, 1e-3, 1.0, 1e3, 1e6] {
            let accel = Accel::build(vec![cube().transformed(&Mat4::from_scale(Vec3::splat(s)))], BvhQuality::Medium);
            let hit = accel.closest_hit(&Ray::new(Vec3::new(0.1, 0.2, 5.0) * s, Vec3::NEG_Z));
            let t = hit.map(|h| h.t / s);
            assert!(t.is_some_and(|t| (t - 4.5).abs() < 1e-5), "scale {s}: {t:?}");
        }
    }

    /// Shadow rays carry the unnormalized vector to the light, which is tiny
    /// in a tiny scene; their hits must not depend on its length.
    #[test]
    fn short_directions_hit_like_unit_ones() {
        for s in [1e-6f32, 1e-3, 1.0, 1e3] {
            let accel = Accel::build(vec![cube().transformed(&Mat4::from_scale(Vec3::splat(s)))], BvhQuality::Medium);
            let ray = Ray::new(Vec3::new(0.1, 0.2, 5.0) * s, Vec3::new(0.0, 0.0, -10.0) * s);
            assert!(accel.is_occluded(&Ray { t_max: 0.9999, ..ray }), "scale {s}");
            let t = accel.closest_hit(&ray).map(|h| h.t);
            assert!(t.is_some_and(|t| (t - 0.45).abs() < 1e-6), "scale {s}: {t:?}");
        }
    }

    #[test]
    fn occluder_names_the_blocking_triangle() {
        let accel = Accel::build(vec![cube()], BvhQuality::Medium);
        let ray = |t_max| Ray::segment(Vec3::new(0.1, 0.2, 5.0), Vec3::NEG_Z, t_max);
        let (mesh, tri) = accel.occluder(&ray(4.6), &mut 0).unwrap();
        assert_eq!(mesh, 0);
        assert!(accel.meshes()[0].triangle(tri as usize).iter().all(|v| v.z == 0.5));
        assert_eq!(accel.occluder(&ray(4.4), &mut 0), None);
    }

    /// A ray leaving a floor right next to its corner with a wall meets the wall within
    /// the error bound of its origin. The wall lies across the surface the ray leaves,
    /// so the hit is real, and every query says so (the occlusion test once ignored
    /// `surface_normal` and let such rays through corners).
    #[test]
    fn every_query_keeps_hits_across_the_surface_a_ray_leaves() {
        let floor = Mesh::new(vec![Vec3::ZERO, Vec3::Z, Vec3::new(1.0, 0.0, 1.0), Vec3::X], vec![[0, 1, 2], [0, 2, 3]]);
        let wall = Mesh::new(vec![Vec3::ZERO, Vec3::Y, Vec3::new(0.0, 1.0, 1.0), Vec3::Z], vec![[0, 1, 2], [0, 2, 3]]);
        let accel = Accel::build(vec![floor.unwrap(), wall.unwrap()], BvhQuality::Fast);
        let ray = Ray::leaving(Vec3::new(1e-8, 1e-8, 0.5), Vec3::new(-1.0, 1.0, 0.0), Vec3::Y);
        let unknown_surface = Ray { surface_normal: Vec3::ZERO, ..ray };
        assert!(!accel.is_occluded(&unknown_surface), "the hit is within the error bound");
        let hit = accel.closest_hit(&ray).expect("the wall is hit");
        assert_eq!(hit.mesh, 1);
        assert_eq!(accel.occluder(&ray, &mut 0).map(|(mesh, _)| mesh), Some(1));
        assert!(accel.is_occluded(&ray));
    }

    #[test]
    fn empty_scene_hits_nothing() {
        let accel = Accel::build(vec![], BvhQuality::Fast);
        assert!(accel.closest_hit(&Ray::new(Vec3::ZERO, Vec3::X)).is_none());
        assert!(!accel.is_occluded(&Ray::segment(Vec3::ZERO, Vec3::X, 1.0)));
    }

    /// Rays on a grid aligned with the cube's edges and diagonals never see through it.
    #[test]
    fn closed_cube_is_watertight() {
        let accel = Accel::build(vec![cube().transformed(&Mat4::from_rotation_y(0.3))], BvhQuality::Medium);
        let mut through = 0;
        for i in 0..=64 {
            for j in 0..=64 {
                let x = -0.4 + 0.8 * i as f32 / 64.0;
                let y = -0.5 + 1.0 * j as f32 / 64.0;
                let ray = Ray::new(Vec3::new(x, y, 5.0), Vec3::NEG_Z);
                if accel.closest_hit(&ray).is_none() {
                    through += 1;
                }
            }
        }
        assert_eq!(through, 0);
    }

    /// Watertightness: rays aimed exactly at every vertex and every edge
    /// midpoint of a closed UV sphere, from outside through its center, all hit it
    /// (none slips through where triangles meet).
    #[test]
    fn rays_through_vertices_and_edges_of_a_closed_mesh_hit() {
        let mesh = crate::shapes::uv_sphere(Vec3::ZERO, 1.0, 24, 12, false).transformed(&Mat4::from_rotation_z(0.1));
        let mut targets: Vec<Vec3> = mesh.positions.clone();
        for t in 0..mesh.n_triangles() {
            let [a, b, c] = mesh.triangle(t);
            targets.extend([(a + b) * 0.5, (b + c) * 0.5, (c + a) * 0.5]);
        }
        let accel = Accel::build(vec![mesh], BvhQuality::Medium);
        let mut missed = 0;
        for target in &targets {
            let origin = *target * 3.0 + Vec3::new(0.0, 0.0, 1e-3);
            if accel.closest_hit(&Ray::new(origin, *target - origin)).is_none() {
                missed += 1;
            }
        }
        eprintln!("watertight: {missed} of {} rays through vertices and edge midpoints missed", targets.len());
        assert_eq!(missed, 0, "{missed} of {} rays slipped through", targets.len());
    }

    proptest! {
        #[test]
        fn bvh_closest_hit_equals_brute_force(
            ox in -3.0f32..3.0, oy in -3.0f32..3.0, oz in -3.0f32..3.0,
            dx in -1.0f32..1.0, dy in -1.0f32..1.0, dz in -1.0f32..1.0,
        ) {
            let dir = Vec3::new(dx, dy, dz);
            prop_assume!(dir.length() > 1e-3);
            let meshes = vec![
                cube(),
                cube().transformed(&Mat4::from_translation(Vec3::new(1.5, 0.2, -0.7))),
                cube().transformed(&Mat4::from_scale_rotation_translation(Vec3::splat(0.5), glam::Quat::from_rotation_x(0.7), Vec3::new(-1.0, 1.0, 1.0))),
            ];
            let ray = Ray::new(Vec3::new(ox, oy, oz), dir);
            let expected = brute_force(&meshes, &ray);
            // Brute force runs the same triangle test as the BVH; the f64 clip does not.
            let reference: Option<Vec<Option<f64>>> = meshes.iter().map(|m| convex_reference(m, &ray)).collect();
            if let Some(reference) = reference {
                let closest = reference.into_iter().flatten().min_by(f64::total_cmp);
                prop_assert_eq!(expected.is_some(), closest.is_some(), "f32 {:?}, f64 {:?}", expected, closest);
                if let (Some(t), Some(t64)) = (expected, closest) {
                    prop_assert!((t as f64 - t64).abs() <= 1e-5 * (1.0 + t64), "f32 {}, f64 {}", t, t64);
                }
            }
            for kind in [BvhKind::Bvh2, BvhKind::CwBvh] {
                let accel = Accel::build_with(meshes.clone(), kind, BvhQuality::Medium);
                let got = accel.closest_hit(&ray).map(|h| h.t);
                prop_assert_eq!(got, expected);
                prop_assert_eq!(accel.is_occluded(&ray), expected.is_some());
            }
        }
    }

    /// The line from a point along a direction crosses the hit's own triangle only
    /// forward, only inside all three edges (edges included), whatever the direction's
    /// length; a line parallel to the plane never does.
    #[test]
    fn crosses_own_triangle_inside_all_three_edges_and_forward_only() {
        let mesh = Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![[0, 1, 2]]).unwrap();
        let accel = Accel::build(vec![mesh], BvhQuality::Medium);
        let hit = accel.closest_hit(&Ray::new(Vec3::new(0.25, 0.25, 1.0), Vec3::NEG_Z)).unwrap();
        let crosses = |x: f32, y: f32, z: f32, d: Vec3| accel.crosses_own_triangle(&hit, Vec3::new(x, y, z), d);
        assert!(crosses(0.25, 0.25, 1.0, Vec3::NEG_Z));
        assert!(crosses(0.25, 0.25, 1.0, Vec3::new(0.0, 0.0, -5.0)));
        assert!(crosses(0.25, 0.25, -1.0, Vec3::Z), "from below, upward");
        assert!(!crosses(0.25, 0.25, 1.0, Vec3::Z), "away from the plane");
        assert!(crosses(0.25, 0.25, 0.0, Vec3::NEG_Z), "from the plane itself (t = 0)");
        assert!(crosses(0.5, 0.0, 1.0, Vec3::NEG_Z), "on the edge ab");
        // Beside each edge in turn: y < 0 (ab), x + y > 1 (bc), x < 0 (ca).
        for (x, y) in [(0.5, -0.1), (0.6, 0.6), (-0.1, 0.5)] {
            assert!(!crosses(x, y, 1.0, Vec3::NEG_Z), "({x}, {y}) is outside");
        }
        assert!(!crosses(0.25, 0.25, 1.0, Vec3::X), "parallel to the plane");
        assert!(!crosses(0.25, 0.25, 1.0, Vec3::new(f32::NAN, 0.0, -1.0)));
    }

    /// Hanika's lifted point, from an independent f64 evaluation: each vertex's tangent
    /// plane that the hit point lies below pushes it out along that vertex normal,
    /// weighted by the barycentrics; seen from behind (`side` -1) the normals flip. The
    /// error bound grows by gamma(4) of the point and the lift. Flat normals and meshes
    /// without normals leave the point as it is.
    #[test]
    fn shadow_point_lifts_by_hanikas_formula() {
        let positions = vec![Vec3::ZERO, Vec3::new(2.0, 0.0, 0.0), Vec3::new(0.0, 2.0, 0.0)];
        let centroid = Vec3::new(2.0 / 3.0, 2.0 / 3.0, 0.0);
        let bulging: Vec<Vec3> =
            positions.iter().map(|p| (*p - centroid + Vec3::new(0.0, 0.0, 2.0)).normalize()).collect();
        // Seen from behind, the stored normals point away from the viewer: flipped by
        // `side`, they bulge toward it again.
        for (side, normals) in [(1.0f32, bulging.clone()), (-1.0, bulging.iter().map(|n| -*n).collect())] {
            let mesh = Mesh::new(positions.clone(), vec![[0, 1, 2]]).unwrap().with_normals(normals.clone()).unwrap();
            let accel = Accel::build(vec![mesh], BvhQuality::Medium);
            let hit = accel.closest_hit(&Ray::new(Vec3::new(0.5, 0.3, 1.0), Vec3::NEG_Z)).unwrap();
            let mut lift = glam::DVec3::ZERO;
            for k in 0..3 {
                let n = (normals[k] * side).as_dvec3();
                let below = (hit.point.as_dvec3() - positions[k].as_dvec3()).dot(n).min(0.0);
                lift -= hit.barycentrics[k] as f64 * below * n;
            }
            let (point, error) = accel.shadow_point(&hit, side);
            assert!(lift.length() > 0.05, "side {side}: the test's lift {lift} is too small to see");
            assert!((point.as_dvec3() - (hit.point.as_dvec3() + lift)).length() < 1e-6, "side {side}: {point}");
            let grown = error - hit.point_error;
            let expected = gamma(4) * (point.abs() + (point - hit.point).abs());
            assert!(
                (grown - expected).abs().max_element() <= 1e-6 * expected.max_element(),
                "{grown} against {expected}"
            );
            // The other side sees a concave surface there: nothing to lift.
            assert_eq!(accel.shadow_point(&hit, -side), (hit.point, hit.point_error));
        }
        let flat = Mesh::new(positions.clone(), vec![[0, 1, 2]]).unwrap().with_normals(vec![Vec3::Z; 3]).unwrap();
        let accel = Accel::build(vec![flat], BvhQuality::Medium);
        let hit = accel.closest_hit(&Ray::new(Vec3::new(0.5, 0.3, 1.0), Vec3::NEG_Z)).unwrap();
        assert_eq!(accel.shadow_point(&hit, 1.0), (hit.point, hit.point_error));
    }

    /// Leaf boxes are padded by 8 ulps of the largest coordinate plus the smallest
    /// normal f32: enough to hold the triangle through obvhs's rounding, and no more.
    #[test]
    fn leaf_boxes_pad_by_eight_ulps_and_the_smallest_normal() {
        let large =
            PaddedTriangle([Vec3::new(1000.0, 0.0, 0.0), Vec3::new(1001.0, 1.0, 0.0), Vec3::new(1000.0, 1.0, 1.0)]);
        let pad = 1001.0 * 8.0 * f32::EPSILON;
        let b = large.aabb();
        assert!(b.min.x <= 1000.0 - pad * 0.99 && b.min.x >= 1000.0 - pad * 1.01, "{}", b.min.x);
        assert!(b.max.z >= 1.0 + pad * 0.99 && b.max.z <= 1.0 + pad * 1.01, "{}", b.max.z);
        // Near zero the smallest normal f32 is the pad.
        let tiny = PaddedTriangle([Vec3::ZERO, Vec3::new(1e-37, 0.0, 0.0), Vec3::new(0.0, 1e-37, 0.0)]);
        let b = tiny.aabb();
        assert!(b.min.x <= -f32::MIN_POSITIVE * 0.99 && b.max.z >= f32::MIN_POSITIVE * 0.99, "{:?}", (b.min, b.max));
    }

    #[test]
    fn triangle_key_ignores_vertex_order_and_the_sign_of_zero() {
        let (a, b, c) = (Vec3::new(0.0, 1.0, 2.0), Vec3::new(3.0, 4.0, 5.0), Vec3::new(6.0, 7.0, 8.0));
        for order in [[a, b, c], [a, c, b], [b, a, c], [b, c, a], [c, a, b], [c, b, a]] {
            assert_eq!(triangle_key(order), triangle_key([a, b, c]), "{order:?}");
        }
        let negative_zero = Vec3::new(-0.0, 1.0, 2.0);
        assert_eq!(triangle_key([negative_zero, b, c]), triangle_key([a, b, c]));
        assert_ne!(triangle_key([a, b, c]), triangle_key([a, b, c + Vec3::X]));
    }

    #[test]
    fn degenerate_means_no_area_or_a_non_finite_vertex() {
        let (a, b, c) = (Vec3::ZERO, Vec3::X, Vec3::Y);
        assert!(!is_degenerate([a, b, c]));
        assert!(!is_degenerate([a, b * 1e-10, c * 1e-10]), "tiny but not zero");
        assert!(is_degenerate([a, b, b * 2.0]), "collinear");
        let o = Vec3::new(1.0, 2.0, 3.0);
        assert!(is_degenerate([o, o + Vec3::X, o + 2.0 * Vec3::X]), "collinear away from the origin");
        assert!(!is_degenerate([o, o + Vec3::X, o + Vec3::Y]));
        for k in 0..3 {
            let mut v = [a, b, c];
            v[k].y = f32::NAN;
            assert!(is_degenerate(v), "NaN in vertex {k}");
        }
        assert!(is_degenerate([a, b * 1e30, c * 1e30]), "area overflows");
    }

    /// A hit's interpolated attributes, against the barycentric combination computed
    /// here in f64: the point, its error bound (pbrt-v4's gamma(7) times the sum of the
    /// weighted vertices' magnitudes), the smooth shading normal and the texture
    /// coordinates; zero normals fall back to the geometric one.
    #[test]
    fn hits_interpolate_point_normal_and_uv_by_barycentrics() {
        let p = [Vec3::new(1.0, 2.0, 3.0), Vec3::new(4.0, 2.5, 3.5), Vec3::new(1.5, 5.0, 2.0)];
        let n = [Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.6, 0.0, 0.8), Vec3::new(0.0, 0.8, 0.6)];
        let uv = [Vec2::new(0.0, 0.0), Vec2::new(2.0, 0.5), Vec2::new(0.25, 3.0)];
        let w = [0.2f64, 0.3, 0.5];
        let mix3 = |v: [Vec3; 3]| w.iter().zip(v).map(|(w, v)| *w * v.as_dvec3()).sum::<glam::DVec3>();
        let target = mix3(p).as_vec3();
        let geometric = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
        let ray = Ray::new(
            target + 2.0 * geometric + Vec3::new(0.1, -0.2, 0.0),
            -2.0 * geometric - Vec3::new(0.1, -0.2, 0.0),
        );
        let mesh = Mesh::new(p.to_vec(), vec![[0, 1, 2]])
            .unwrap()
            .with_normals(n.to_vec())
            .unwrap()
            .with_uvs(uv.to_vec())
            .unwrap();
        let hit = Accel::build(vec![mesh], BvhQuality::Medium).closest_hit(&ray).unwrap();
        for (got, want) in hit.barycentrics.iter().zip(w) {
            assert!((*got as f64 - want).abs() < 1e-5, "{:?}", hit.barycentrics);
        }
        assert!((hit.point - target).length() < 1e-5, "{} against {target}", hit.point);
        let magnitude: glam::DVec3 = w.iter().zip(p).map(|(w, v)| (*w * v.as_dvec3()).abs()).sum();
        let error = gamma(7) as f64 * magnitude;
        assert!(
            (hit.point_error.as_dvec3() - error).abs().max_element() < 1e-3 * error.max_element(),
            "{}",
            hit.point_error
        );
        assert!(hit.geometric_normal.abs_diff_eq(geometric, 1e-6));
        let shading = mix3(n).normalize().as_vec3();
        assert!(hit.shading_normal.abs_diff_eq(shading, 1e-5), "{} against {shading}", hit.shading_normal);
        let uv_want: glam::DVec2 = w.iter().zip(uv).map(|(w, t)| *w * t.as_dvec2()).sum();
        assert!((hit.uv.unwrap().as_dvec2() - uv_want).length() < 1e-5, "{:?}", hit.uv);
        // Zero normals give way to the geometric one.
        let flat = Mesh::new(p.to_vec(), vec![[0, 1, 2]]).unwrap().with_normals(vec![Vec3::ZERO; 3]).unwrap();
        let hit = Accel::build(vec![flat], BvhQuality::Medium).closest_hit(&ray).unwrap();
        assert_eq!((hit.shading_normal, hit.uv), (hit.geometric_normal, None));
    }

    /// `crosses_own_triangle` on a tilted triangle away from the origin, with an oblique
    /// direction that is not unit: the crossing point along the line decides, not its
    /// projection on an axis.
    #[test]
    fn crosses_a_tilted_triangle_only_inside_it() {
        let (a, b, c) = (Vec3::new(1.0, 2.0, 3.0), Vec3::new(4.0, 2.0, 4.0), Vec3::new(1.0, 4.0, 4.0));
        let mesh = Mesh::new(vec![a, b, c], vec![[0, 1, 2]]).unwrap();
        let accel = Accel::build(vec![mesh], BvhQuality::Medium);
        let normal = (b - a).cross(c - a).normalize();
        let d = -3.0 * normal + Vec3::new(0.4, -0.3, 0.2);
        let at = |wb: f32, wc: f32| a + wb * (b - a) + wc * (c - a);
        let hit = accel.closest_hit(&Ray::new(at(0.3, 0.3) - 2.0 * d, d)).unwrap();
        let crosses = |wb: f32, wc: f32, k: f32| accel.crosses_own_triangle(&hit, at(wb, wc) - k * d, d);
        assert!(crosses(0.3, 0.3, 2.0));
        assert!(crosses(0.1, 0.8, 0.5));
        assert!(!crosses(0.3, 0.3, -2.0), "the triangle is behind");
        for (wb, wc) in [(0.5, -0.05), (0.6, 0.5), (-0.05, 0.5)] {
            assert!(!crosses(wb, wc, 2.0), "({wb}, {wc}) is outside");
        }
    }

    /// The same on a grid of lines through points inside and outside the triangle, near
    /// its edges too, with the triangle 1.1 km from the origin, mostly along its normal: the answer is whether the
    /// line's point on the plane has all three barycentrics positive (kept at least 0.01
    /// from an edge, far above rounding). A face normal made from the vertices' sums
    /// instead of their differences (cargo-mutants' `b - a` -> `b + a`) fails it.
    #[test]
    fn crosses_a_far_triangle_exactly_where_its_barycentrics_say() {
        // Along the normal (-2, -3, 6) and beside it, 1.1 km out.
        let shift = Vec3::new(-300.0, -450.0, 900.0) + Vec3::new(300.0, -200.0, 0.0);
        let (a, b, c) =
            (Vec3::new(1.0, 2.0, 3.0) + shift, Vec3::new(4.0, 2.0, 4.0) + shift, Vec3::new(1.0, 4.0, 4.0) + shift);
        let accel = Accel::build(vec![Mesh::new(vec![a, b, c], vec![[0, 1, 2]]).unwrap()], BvhQuality::Medium);
        let normal = (b - a).cross(c - a).normalize();
        let d = -2.0 * normal + Vec3::new(0.3, 0.2, -0.1);
        let at = |wb: f32, wc: f32| a + wb * (b - a) + wc * (c - a);
        let hit = accel.closest_hit(&Ray::new(at(0.3, 0.3) - 2.0 * d, d)).unwrap();
        let (mut inside, mut outside) = (0, 0);
        for i in 0..=28 {
            for j in 0..=28 {
                let (wb, wc) = (-0.2 + 0.05 * i as f32 + 0.013, -0.2 + 0.05 * j as f32 + 0.007);
                let wa = 1.0 - wb - wc;
                if wa.abs().min(wb.abs()).min(wc.abs()) < 0.01 {
                    continue;
                }
                let want = wa > 0.0 && wb > 0.0 && wc > 0.0;
                assert_eq!(accel.crosses_own_triangle(&hit, at(wb, wc) - 3.0 * d, d), want, "({wa}, {wb}, {wc})");
                if want { inside += 1 } else { outside += 1 }
            }
        }
        assert!(inside > 100 && outside > 300, "{inside} inside, {outside} outside");
    }

    /// The memory report counts each part's bytes: a quad without normals or texture
    /// coordinates holds 4 positions and 2 index triples (72 bytes) and 2 leaf triangles
    /// with their references (88 bytes; for the 4-wide tree only the references, 16,
    /// and one packet of 160 bytes beside one node of 128 in the tree); obvhs's trees are
    /// whatever obvhs keeps, but not nothing.
    #[test]
    fn memory_counts_each_part() {
        let quad = crate::shapes::quad(Vec3::ZERO, Vec3::X, Vec3::Y);
        for kind in [BvhKind::Bvh2, BvhKind::CwBvh, BvhKind::Wide4, BvhKind::Wide8] {
            let m = Accel::build_with(vec![quad.clone()], kind, BvhQuality::Medium).memory();
            let leaf = if kind.is_wide() { 16 } else { 88 };
            assert_eq!((m.meshes, m.leaf_triangles), (72, leaf), "{kind:?}");
            assert!(m.tree > 0, "{kind:?}");
            if kind == BvhKind::Wide4 {
                assert_eq!(m.tree, 128 + 160);
            }
            if kind == BvhKind::Wide8 {
                assert_eq!(m.tree, 256 + 160);
            }
            assert_eq!(m.total(), m.tree + 72 + leaf, "{kind:?}");
        }
        let with_normals = quad.with_normals(vec![Vec3::Z; 4]).unwrap();
        assert_eq!(Accel::build(vec![with_normals], BvhQuality::Medium).memory().meshes, 72 + 48);
    }

    /// Every tree, and the brute-force loop, give the same closest hit (t to the bit,
    /// or the same miss) and the same occlusion answer on rays from all around a sphere
    /// of 8k triangles, through it and past it, at distances that end some of them short.
    #[test]
    fn every_tree_answers_like_brute_force() {
        let sphere = crate::shapes::uv_sphere(Vec3::new(0.3, -0.2, 0.1), 1.0, 64, 64, false);
        let trees: Vec<Accel> = [BvhKind::Bvh2, BvhKind::CwBvh, BvhKind::Wide4, BvhKind::Wide8]
            .map(|kind| Accel::build_with(vec![sphere.clone()], kind, BvhQuality::Medium))
            .into_iter()
            .collect();
        let (mut hits, mut blocked) = (0, 0);
        for i in 0..2000u32 {
            let f = |k: u32| ((i.wrapping_mul(k) % 1000) as f32 / 1000.0) * 2.0 - 1.0;
            let origin = Vec3::new(f(7919), f(104729), f(1299709)).normalize_or(Vec3::X) * 3.0;
            let target = Vec3::new(f(31), f(37), f(41)) * 1.4;
            let mut ray = Ray::new(origin, target - origin);
            ray.t_max = [f32::INFINITY, 0.5, 2.0, 0.9][i as usize % 4];
            let reference = trees[0].closest_hit_brute_force(&ray).map(|h| h.t.to_bits());
            let occluded = trees[0].is_occluded_brute_force(&ray);
            hits += usize::from(reference.is_some());
            blocked += usize::from(occluded);
            for tree in &trees {
                assert_eq!(
                    tree.closest_hit(&ray).map(|h| h.t.to_bits()),
                    reference,
                    "ray {i}: {:?}",
                    tree.stats().kind
                );
                assert_eq!(tree.is_occluded(&ray), occluded, "ray {i}: {:?}", tree.stats().kind);
            }
        }
        assert!(hits > 500 && hits < 1900 && blocked == hits, "{hits} hits, {blocked} blocked of 2000");
    }
}
