//! A 4-wide BVH for traversal, collapsed from obvhs's binary tree: each node holds the
//! boxes of up to four children in full f32 precision (no quantization: CWBVH's
//! quantized boxes lost a 1 µm cube, docs/bvh.md), laid out axis by axis so that one
//! ray is tested against the four boxes at once, in code the compiler vectorizes.
//!
//! The collapse keeps obvhs's leaves and their triangle order, so a leaf is a range of
//! [`crate::Accel`]'s leaf-ordered triangles. A node's children are found by opening,
//! from a binary node's two children, the one of largest surface area until there are
//! four or only leaves are left (Wald, Benthin and Boulos, "Getting Rid of Packets",
//! 2008, build their 4-wide trees the same way).
//!
//! The box test is obvhs's: the slab distances `(box - origin) * inverse direction`,
//! a hit when the far distance is at least the near one and at least 0, and the near
//! one is below the current closest hit. The inverse direction is the caller's (finite
//! and of the direction's sign), so a ray in a box's plane is handled as obvhs handles
//! it, and the padded triangle boxes keep such rays inside.

use glam::Vec3;
use obvhs::bvh2::Bvh2;

use crate::triangle::Tri4;

/// A child slot's meaning, in `count`: 0 an inner node, `n > 0` a leaf of `n`
/// triangle packets from index `child`, [`EMPTY`] no child.
const EMPTY: u32 = u32::MAX;

/// A binary subtree of at most this many triangles becomes one leaf: one or two
/// packets tested at once, where the binary tree would have walked down to them.
const LEAF_TRIANGLES: u32 = 4;

#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
struct Node {
    lo: [[f32; 4]; 3],
    hi: [[f32; 4]; 3],
    child: [u32; 4],
    count: [u32; 4],
}

const EMPTY_NODE: Node = Node { lo: [[0.0; 4]; 3], hi: [[0.0; 4]; 3], child: [0; 4], count: [EMPTY; 4] };

pub(crate) struct Bvh4 {
    nodes: Vec<Node>,
    /// The leaves' triangles, four to a packet, each leaf's packets in a row.
    packets: Vec<Tri4>,
}

/// A ray as the box test needs it.
#[derive(Clone, Copy)]
pub(crate) struct BoxRay {
    pub origin: [f32; 3],
    pub inv_direction: [f32; 3],
}

/// An entry of the walk's stack: a child slot and its near distance.
#[derive(Clone, Copy)]
struct Entry {
    child: u32,
    count: u32,
    t: f32,
}

impl Bvh4 {
    /// Collapses `bvh`, whose leaves index `bvh.primitive_indices`; `triangle(i)` gives
    /// the vertices of the triangle at position `i` of that order, and the packets name
    /// their triangles by that position.
    pub(crate) fn collapse(bvh: &Bvh2, triangle: impl Fn(usize) -> [Vec3; 3]) -> Self {
        let mut nodes = Vec::with_capacity(bvh.nodes.len() / 2 + 1);
        let mut packets = Vec::with_capacity(bvh.primitive_indices.len() / 3 + 1);
        if bvh.nodes.is_empty() {
            return Self { nodes, packets };
        }
        let sizes = subtree_sizes(bvh);
        let is_leaf = |n: usize| sizes[n] <= LEAF_TRIANGLES || bvh.nodes[n].is_leaf();
        nodes.push(EMPTY_NODE);
        if is_leaf(0) {
            set_leaf(&mut nodes[0], 0, bvh, 0, &triangle, &mut packets);
            return Self { nodes, packets };
        }
        // (binary node to collapse, wide node to fill), without recursion.
        let mut todo = vec![(0usize, 0usize)];
        while let Some((binary, wide)) = todo.pop() {
            let first = bvh.nodes[binary].first_index as usize;
            let mut kids = [first, first + 1, 0, 0];
            let mut n_kids = 2;
            while n_kids < 4 {
                let widest = kids[..n_kids]
                    .iter()
                    .enumerate()
                    .filter(|(_, k)| !is_leaf(**k))
                    .max_by(|a, b| area(bvh, *a.1).total_cmp(&area(bvh, *b.1)));
                let Some((at, &kid)) = widest else { break };
                let grandchild = bvh.nodes[kid].first_index as usize;
                kids[at] = grandchild;
                kids[n_kids] = grandchild + 1;
                n_kids += 1;
            }
            for (slot, &kid) in kids[..n_kids].iter().enumerate() {
                if is_leaf(kid) {
                    set_leaf(&mut nodes[wide], slot, bvh, kid, &triangle, &mut packets);
                } else {
                    nodes.push(EMPTY_NODE);
                    todo.push((kid, nodes.len() - 1));
                    let inner = nodes.len() - 1;
                    set_box(&mut nodes[wide], slot, bvh, kid);
                    nodes[wide].child[slot] = inner as u32;
                    nodes[wide].count[slot] = 0;
                }
            }
        }
        Self { nodes, packets }
    }

    pub(crate) fn memory(&self) -> usize {
        std::mem::size_of_val(&self.nodes[..]) + std::mem::size_of_val(&self.packets[..])
    }

    /// Every packet: all the tree's triangles.
    pub(crate) fn packets(&self) -> &[Tri4] {
        &self.packets
    }

    /// Walks the tree near to far, calling `leaf(packets, t_max)` for each leaf whose
    /// box the ray meets before `t_max`; `leaf` returns the new closest `t`, or `None` to
    /// stop the walk (an any-hit query has its answer).
    #[inline]
    pub(crate) fn traverse(&self, ray: &BoxRay, mut t_max: f32, mut leaf: impl FnMut(&[Tri4], f32) -> Option<f32>) {
        if self.nodes.is_empty() {
            return;
        }
        let mut stack = Stack::new();
        let mut current = Entry { child: 0, count: 0, t: 0.0 };
        loop {
            if current.count == 0 {
                let node = &self.nodes[current.child as usize];
                let near = slabs(node, ray);
                let mut hits = [Entry { child: 0, count: 0, t: 0.0 }; 4];
                let mut n = 0;
                for (i, &t) in near.iter().enumerate() {
                    if t < t_max && node.count[i] != EMPTY {
                        // Insertion by distance, nearest first.
                        let mut j = n;
                        while j > 0 && hits[j - 1].t > t {
                            hits[j] = hits[j - 1];
                            j -= 1;
                        }
                        hits[j] = Entry { child: node.child[i], count: node.count[i], t };
                        n += 1;
                    }
                }
                if n > 0 {
                    for h in hits[1..n].iter().rev() {
                        stack.push(*h);
                    }
                    current = hits[0];
                    continue;
                }
            } else {
                let first = current.child as usize;
                match leaf(&self.packets[first..first + current.count as usize], t_max) {
                    Some(t) => t_max = t,
                    None => return,
                }
            }
            loop {
                let Some(next) = stack.pop() else { return };
                if next.t < t_max {
                    current = next;
                    break;
                }
            }
        }
    }
}

/// The number of triangles under each binary node.
fn subtree_sizes(bvh: &Bvh2) -> Vec<u32> {
    let mut sizes = vec![0u32; bvh.nodes.len()];
    // A post-order walk: obvhs's layout does not promise children after parents.
    let mut stack = vec![(0usize, false)];
    while let Some((n, expanded)) = stack.pop() {
        let node = &bvh.nodes[n];
        if node.is_leaf() {
            sizes[n] = node.prim_count;
        } else if expanded {
            let first = node.first_index as usize;
            sizes[n] = sizes[first].saturating_add(sizes[first + 1]);
        } else {
            stack.push((n, true));
            stack.push((node.first_index as usize, false));
            stack.push((node.first_index as usize + 1, false));
        }
    }
    sizes
}

/// Fills slot `slot` with the leaf of binary subtree `binary`: its triangles, in the
/// binary tree's order, packed four at a time.
fn set_leaf(
    node: &mut Node,
    slot: usize,
    bvh: &Bvh2,
    binary: usize,
    triangle: impl Fn(usize) -> [Vec3; 3],
    packets: &mut Vec<Tri4>,
) {
    set_box(node, slot, bvh, binary);
    let b = &bvh.nodes[binary];
    if b.is_leaf() {
        // The common case, without the walk's vectors.
        node.child[slot] = packets.len() as u32;
        node.count[slot] = b.prim_count.div_ceil(4);
        let ids = b.first_index..b.first_index + b.prim_count;
        for first in ids.clone().step_by(4) {
            packets.push(pack((first..(first + 4).min(ids.end)).map(|i| (i, triangle(i as usize)))));
        }
        return;
    }
    let mut ids = Vec::new();
    let mut stack = vec![binary];
    while let Some(n) = stack.pop() {
        let b = &bvh.nodes[n];
        if b.is_leaf() {
            ids.extend(b.first_index..b.first_index + b.prim_count);
        } else {
            // The first child last, so that it is visited first.
            stack.push(b.first_index as usize + 1);
            stack.push(b.first_index as usize);
        }
    }
    node.child[slot] = packets.len() as u32;
    node.count[slot] = ids.len().div_ceil(4) as u32;
    for chunk in ids.chunks(4) {
        packets.push(pack(chunk.iter().map(|&i| (i, triangle(i as usize)))));
    }
}

/// Packs up to four `(id, vertices)` into a packet.
fn pack(lanes: impl Iterator<Item = (u32, [Vec3; 3])>) -> Tri4 {
    let mut buffer = [(0, [Vec3::ZERO; 3]); 4];
    let mut n = 0;
    for lane in lanes {
        buffer[n] = lane;
        n += 1;
    }
    Tri4::pack(&buffer[..n])
}

/// The near distance of the ray to each of the node's four boxes, or infinity where it
/// misses one.
#[inline(always)]
fn slabs(node: &Node, ray: &BoxRay) -> [f32; 4] {
    #[cfg(target_arch = "x86_64")]
    {
        // SSE2 is part of x86-64 itself: no feature detection needed.
        // SAFETY: the loads read the node's 16-byte-aligned [f32; 4] rows.
        unsafe { slabs_sse(node, ray) }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        slabs_scalar(node, ray)
    }
}

#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn slabs_sse(node: &Node, ray: &BoxRay) -> [f32; 4] {
    use std::arch::x86_64::*;
    // SAFETY (whole body): SSE2 is always present on x86-64; the rows are [f32; 4] at
    // 16-byte-aligned offsets of a 64-byte-aligned node.
    unsafe {
        let mut t_near = _mm_setzero_ps();
        let mut t_far = _mm_set1_ps(f32::INFINITY);
        for axis in 0..3 {
            let o = _mm_set1_ps(ray.origin[axis]);
            let inv = _mm_set1_ps(ray.inv_direction[axis]);
            let a = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(node.lo[axis].as_ptr()), o), inv);
            let b = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(node.hi[axis].as_ptr()), o), inv);
            t_near = _mm_max_ps(t_near, _mm_min_ps(a, b));
            t_far = _mm_min_ps(t_far, _mm_max_ps(a, b));
        }
        let hit = _mm_cmpge_ps(t_far, t_near);
        let near = _mm_or_ps(_mm_and_ps(hit, t_near), _mm_andnot_ps(hit, _mm_set1_ps(f32::INFINITY)));
        let mut out = [0.0f32; 4];
        _mm_storeu_ps(out.as_mut_ptr(), near);
        out
    }
}

#[cfg_attr(target_arch = "x86_64", allow(dead_code))]
#[inline(always)]
fn slabs_scalar(node: &Node, ray: &BoxRay) -> [f32; 4] {
    let mut t_near = [0.0f32; 4];
    let mut t_far = [f32::INFINITY; 4];
    for axis in 0..3 {
        let (o, inv) = (ray.origin[axis], ray.inv_direction[axis]);
        for i in 0..4 {
            let a = (node.lo[axis][i] - o) * inv;
            let b = (node.hi[axis][i] - o) * inv;
            t_near[i] = t_near[i].max(a.min(b));
            t_far[i] = t_far[i].min(a.max(b));
        }
    }
    let mut out = [f32::INFINITY; 4];
    for i in 0..4 {
        if t_far[i] >= t_near[i] {
            out[i] = t_near[i];
        }
    }
    out
}

fn area(bvh: &Bvh2, node: usize) -> f32 {
    let d = bvh.nodes[node].aabb().diagonal();
    d.x * d.y + d.y * d.z + d.z * d.x
}

fn set_box(node: &mut Node, slot: usize, bvh: &Bvh2, binary: usize) {
    let aabb = bvh.nodes[binary].aabb();
    for axis in 0..3 {
        node.lo[axis][slot] = aabb.min[axis];
        node.hi[axis][slot] = aabb.max[axis];
    }
}

/// The walk's stack: a fixed array, spilling to the heap only for trees deeper than
/// any seen in practice, so that no ray allocates. The array is not initialised (a
/// render walks millions of times; zeroing 1.5 kB each time would cost more than the
/// walk of a small scene).
struct Stack {
    fixed: [std::mem::MaybeUninit<Entry>; 128],
    len: usize,
    spill: Vec<Entry>,
}

impl Stack {
    #[inline(always)]
    fn new() -> Self {
        // SAFETY: an array of MaybeUninit needs no initialisation.
        let fixed = unsafe { std::mem::MaybeUninit::<[std::mem::MaybeUninit<Entry>; 128]>::uninit().assume_init() };
        Self { fixed, len: 0, spill: Vec::new() }
    }

    #[inline(always)]
    fn push(&mut self, v: Entry) {
        if self.len < self.fixed.len() {
            self.fixed[self.len].write(v);
            self.len += 1;
        } else {
            self.spill.push(v);
        }
    }

    #[inline(always)]
    fn pop(&mut self) -> Option<Entry> {
        if let Some(v) = self.spill.pop() {
            return Some(v);
        }
        if self.len == 0 {
            return None;
        }
        self.len -= 1;
        // SAFETY: entries below `len` were written by `push`.
        Some(unsafe { self.fixed[self.len].assume_init() })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;

    /// The SSE box test gives the scalar one's answers, misses and edge cases included
    /// (rays in a box's plane, origins inside, boxes behind).
    #[test]
    fn sse_and_scalar_box_tests_agree() {
        let mut node = EMPTY_NODE;
        let boxes = [
            ([0.0, 0.0, 0.0], [1.0, 1.0, 1.0]),
            ([2.0, -1.0, 0.5], [3.0, 0.0, 0.5]),
            ([-5.0; 3], [-4.0; 3]),
            ([0.5; 3], [0.5; 3]),
        ];
        for (i, (lo, hi)) in boxes.iter().enumerate() {
            for axis in 0..3 {
                node.lo[axis][i] = lo[axis];
                node.hi[axis][i] = hi[axis];
            }
        }
        let mut n = 0;
        for (ox, oz) in
            [(-2.0f32, -3.0f32), (-0.5, -3.0), (0.0, -3.0), (0.3, 0.5), (0.5, -3.0), (2.5, -3.0), (2.0, 0.5)]
        {
            for dy in [-1.0f32, -0.1, -1e-30, 0.0, 0.05, 0.3, 1.0] {
                let inv = |d: f32| {
                    let m = 1.0 / d.abs().max(1e-30);
                    if d < 0.0 { -m } else { m }
                };
                let ray = BoxRay { origin: [ox, 0.5, oz], inv_direction: [inv(0.2), inv(dy), inv(1.0)] };
                let scalar = slabs_scalar(&node, &ray);
                assert_eq!(slabs(&node, &ray), scalar, "origin x {ox}, direction y {dy}");
                n += scalar.iter().filter(|t| t.is_finite()).count();
            }
        }
        // 15 of the 196 (ray, box) pairs hit.
        assert!(n >= 10, "the cases should hit some boxes: {n}");
    }

    /// Every triangle is in the wide tree's packets once, with its own vertices, each
    /// leaf's packets lie inside its box, and the tree has at most half the binary
    /// tree's nodes.
    #[test]
    fn collapse_keeps_every_triangle_once_inside_its_leaf_box() {
        use crate::triangle::NO_TRIANGLE;
        use obvhs::{BvhBuildParams, bvh2::builder::build_bvh2_from_tris, triangle::Triangle};
        let mesh = shapes::uv_sphere(glam::Vec3::ZERO, 1.0, 64, 32, false);
        let tris: Vec<Triangle> = (0..mesh.n_triangles())
            .map(|t| mesh.triangle(t))
            .map(|[a, b, c]| Triangle { v0: a.into(), v1: b.into(), v2: c.into() })
            .collect();
        let mut build_time = std::time::Duration::ZERO;
        let bvh = build_bvh2_from_tris(&tris, BvhBuildParams::medium_build(), &mut build_time);
        let ordered: Vec<[Vec3; 3]> = bvh.primitive_indices.iter().map(|&i| mesh.triangle(i as usize)).collect();
        let wide = Bvh4::collapse(&bvh, |i| ordered[i]);
        let mut seen = vec![0u32; ordered.len()];
        for node in &wide.nodes {
            for slot in 0..4 {
                let count = node.count[slot];
                if count == EMPTY || count == 0 {
                    continue;
                }
                let first = node.child[slot] as usize;
                for packet in &wide.packets[first..first + count as usize] {
                    for lane in 0..4 {
                        let id = packet.ids[lane];
                        if id == NO_TRIANGLE {
                            continue;
                        }
                        seen[id as usize] += 1;
                        assert_eq!(packet.vertices(lane), ordered[id as usize]);
                        for v in packet.vertices(lane) {
                            for axis in 0..3 {
                                assert!(node.lo[axis][slot] <= v[axis] && v[axis] <= node.hi[axis][slot]);
                            }
                        }
                    }
                }
            }
        }
        assert!(seen.iter().all(|&n| n == 1), "every triangle once");
        assert!(
            wide.nodes.len() * 2 <= bvh.nodes.len(),
            "{} wide nodes for {} binary ones",
            wide.nodes.len(),
            bvh.nodes.len()
        );
    }
}
