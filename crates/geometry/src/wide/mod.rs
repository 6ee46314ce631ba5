//! whitted's wide BVHs: each node holds the boxes of up to `W` children (4 or 8) in full
//! f32 precision (no quantization: CWBVH's quantized boxes lost a 1 µm cube,
//! docs/bvh.md), laid out axis by axis so that one ray is tested against all of them at
//! once (SSE, four at a time; AVX, eight, where the processor has it); each leaf is one
//! packet of up to four triangles, tested at once ([`crate::triangle::Tri4`]). Built by
//! [`build`] (binned SAH, in parallel).
//!
//! The box test is obvhs's: the slab distances `(box - origin) * inverse direction`,
//! a hit when the far distance is at least the near one and at least 0, and the near
//! one is below the current closest hit. The inverse direction is the caller's (finite
//! and of the direction's sign), so a ray in a box's plane is handled as obvhs handles
//! it, and the padded triangle boxes keep such rays inside. The SSE and AVX tests are
//! the same operations on the same values, so both give the same distances, to the bit.

mod build;

pub(crate) use build::{Prim, build};

use crate::triangle::Tri4;

/// A child slot's meaning, in `count`: 0 an inner node, `n > 0` a leaf of `n`
/// triangle packets from index `child`, [`EMPTY`] no child.
const EMPTY: u32 = u32::MAX;

/// A range of at most this many triangles becomes a leaf: one packet.
const LEAF_TRIANGLES: u32 = 4;

#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
struct Node<const W: usize> {
    lo: [[f32; W]; 3],
    hi: [[f32; W]; 3],
    child: [u32; W],
    count: [u32; W],
}

impl<const W: usize> Node<W> {
    /// No children. An empty slot's box lies at +infinity on every axis, so that the box
    /// test gives it no distance below any `t_max` (it misses, or meets it at infinity)
    /// and the walk need not look at `count` to skip it.
    const EMPTY: Self =
        Self { lo: [[f32::INFINITY; W]; 3], hi: [[f32::INFINITY; W]; 3], child: [0; W], count: [EMPTY; W] };
}

/// A tree of `W`-wide nodes (4 or 8).
pub(crate) struct Bvh<const W: usize> {
    nodes: Vec<Node<W>>,
    /// The leaves' triangles, four to a packet, each leaf's packets in a row.
    packets: Vec<Tri4>,
    /// Walk with AVX box tests (8-wide trees on processors that have AVX).
    avx: bool,
}

pub(crate) type Bvh4 = Bvh<4>;
pub(crate) type Bvh8 = Bvh<8>;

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

impl<const W: usize> Bvh<W> {
    fn new(nodes: Vec<Node<W>>, packets: Vec<Tri4>) -> Self {
        Self { nodes, packets, avx: W == 8 && has_avx() }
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
    pub(crate) fn traverse(&self, ray: &BoxRay, t_max: f32, leaf: impl FnMut(&[Tri4], f32) -> Option<f32>) {
        #[cfg(target_arch = "x86_64")]
        if self.avx {
            // SAFETY: `avx` is set only where the processor has AVX.
            unsafe { self.walk_avx(ray, t_max, leaf) };
            return;
        }
        self.walk(ray, t_max, leaf, slabs);
    }

    /// [`Self::walk`] compiled with AVX, for the 8-wide box test.
    ///
    /// # Safety
    /// The processor must have AVX.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    unsafe fn walk_avx(&self, ray: &BoxRay, t_max: f32, leaf: impl FnMut(&[Tri4], f32) -> Option<f32>) {
        // SAFETY: this function runs only where AVX is present.
        self.walk(ray, t_max, leaf, |node, ray, t_max| unsafe { slabs_avx(node, ray, t_max) });
    }

    #[inline(always)]
    fn walk(
        &self,
        ray: &BoxRay,
        mut t_max: f32,
        mut leaf: impl FnMut(&[Tri4], f32) -> Option<f32>,
        slabs: impl Fn(&Node<W>, &BoxRay, f32) -> ([f32; W], u32),
    ) {
        if self.nodes.is_empty() {
            return;
        }
        let mut stack = Stack::new();
        let mut current = Entry { child: 0, count: 0, t: 0.0 };
        loop {
            if current.count == 0 {
                let node = &self.nodes[current.child as usize];
                // `mask`: the slots met before t_max (empty slots never are: Node::EMPTY).
                let (near, mut mask) = slabs(node, ray, t_max);
                if mask == 0 {
                    // Nothing here: the next entry of the stack.
                } else if mask & (mask - 1) == 0 {
                    // One child: no order to find.
                    let i = mask.trailing_zeros() as usize;
                    current = Entry { child: node.child[i], count: node.count[i], t: near[i] };
                    continue;
                } else {
                    let mut hits = [Entry { child: 0, count: 0, t: 0.0 }; W];
                    let mut n = 0;
                    while mask != 0 {
                        let i = mask.trailing_zeros() as usize;
                        mask &= mask - 1;
                        let t = near[i];
                        // Insertion by distance, nearest first (a tie keeps slot order).
                        let mut j = n;
                        while j > 0 && hits[j - 1].t > t {
                            hits[j] = hits[j - 1];
                            j -= 1;
                        }
                        hits[j] = Entry { child: node.child[i], count: node.count[i], t };
                        n += 1;
                    }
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

fn has_avx() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The near distance of the ray to each of the node's boxes, or infinity where it
/// misses one, and the bit mask of the boxes whose near distance is below `t_max`:
/// four boxes at a time in SSE.
#[inline(always)]
fn slabs<const W: usize>(node: &Node<W>, ray: &BoxRay, t_max: f32) -> ([f32; W], u32) {
    // What the loads below rely on: whole [f32; 4] pieces, and a mask that fits a u32.
    const { assert!(W.is_multiple_of(4) && W <= 32) };
    #[cfg(target_arch = "x86_64")]
    {
        let mut out = [f32::INFINITY; W];
        let mut mask = 0;
        for first in (0..W).step_by(4) {
            // SSE2 is part of x86-64 itself: no feature detection needed.
            // SAFETY: W is a multiple of 4 (4 or 8); the loads read 16-byte-aligned
            // [f32; 4] pieces of the node's rows.
            let (four, bits) = unsafe { slabs_sse(node, ray, t_max, first) };
            out[first..first + 4].copy_from_slice(&four);
            mask |= bits << first;
        }
        (out, mask)
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        slabs_scalar(node, ray, t_max)
    }
}

/// The near distances of boxes `first..first + 4`.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn slabs_sse<const W: usize>(node: &Node<W>, ray: &BoxRay, t_max: f32, first: usize) -> ([f32; 4], u32) {
    use std::arch::x86_64::*;
    // SAFETY (whole body): SSE2 is always present on x86-64; the rows' pieces are
    // [f32; 4] at 16-byte-aligned offsets of a 64-byte-aligned node (first is 0 or 4).
    unsafe {
        let mut t_near = _mm_setzero_ps();
        let mut t_far = _mm_set1_ps(f32::INFINITY);
        for axis in 0..3 {
            let o = _mm_set1_ps(ray.origin[axis]);
            let inv = _mm_set1_ps(ray.inv_direction[axis]);
            let a = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(node.lo[axis].as_ptr().add(first)), o), inv);
            let b = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(node.hi[axis].as_ptr().add(first)), o), inv);
            t_near = _mm_max_ps(t_near, _mm_min_ps(a, b));
            t_far = _mm_min_ps(t_far, _mm_max_ps(a, b));
        }
        let hit = _mm_cmpge_ps(t_far, t_near);
        let near = _mm_or_ps(_mm_and_ps(hit, t_near), _mm_andnot_ps(hit, _mm_set1_ps(f32::INFINITY)));
        let mask = _mm_movemask_ps(_mm_cmplt_ps(near, _mm_set1_ps(t_max))) as u32;
        let mut out = [0.0f32; 4];
        _mm_storeu_ps(out.as_mut_ptr(), near);
        (out, mask)
    }
}

/// [`slabs`] for eight boxes at once: the same operations in AVX.
///
/// # Safety
/// The processor must have AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
#[inline]
unsafe fn slabs_avx<const W: usize>(node: &Node<W>, ray: &BoxRay, t_max: f32) -> ([f32; W], u32) {
    use std::arch::x86_64::*;
    if W != 8 {
        return slabs(node, ray, t_max);
    }
    // SAFETY (whole body): AVX is present (the caller's promise); W is 8, so each row
    // is [f32; 8] at a 32-byte-aligned offset of a 64-byte-aligned node.
    unsafe {
        let mut t_near = _mm256_setzero_ps();
        let mut t_far = _mm256_set1_ps(f32::INFINITY);
        for axis in 0..3 {
            let o = _mm256_set1_ps(ray.origin[axis]);
            let inv = _mm256_set1_ps(ray.inv_direction[axis]);
            let a = _mm256_mul_ps(_mm256_sub_ps(_mm256_load_ps(node.lo[axis].as_ptr()), o), inv);
            let b = _mm256_mul_ps(_mm256_sub_ps(_mm256_load_ps(node.hi[axis].as_ptr()), o), inv);
            t_near = _mm256_max_ps(t_near, _mm256_min_ps(a, b));
            t_far = _mm256_min_ps(t_far, _mm256_max_ps(a, b));
        }
        // _CMP_GE_OS is SSE's cmpge: ordered, so a NaN compares false, as there.
        let hit = _mm256_cmp_ps::<_CMP_GE_OS>(t_far, t_near);
        let near = _mm256_blendv_ps(_mm256_set1_ps(f32::INFINITY), t_near, hit);
        let mask = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LT_OS>(near, _mm256_set1_ps(t_max))) as u32;
        let mut out = [0.0f32; W];
        _mm256_storeu_ps(out.as_mut_ptr(), near);
        (out, mask)
    }
}

#[cfg_attr(target_arch = "x86_64", allow(dead_code))]
#[inline(always)]
fn slabs_scalar<const W: usize>(node: &Node<W>, ray: &BoxRay, t_max: f32) -> ([f32; W], u32) {
    let mut t_near = [0.0f32; W];
    let mut t_far = [f32::INFINITY; W];
    for axis in 0..3 {
        let (o, inv) = (ray.origin[axis], ray.inv_direction[axis]);
        for i in 0..W {
            let a = (node.lo[axis][i] - o) * inv;
            let b = (node.hi[axis][i] - o) * inv;
            t_near[i] = t_near[i].max(a.min(b));
            t_far[i] = t_far[i].min(a.max(b));
        }
    }
    let mut out = [f32::INFINITY; W];
    let mut mask = 0;
    for i in 0..W {
        if t_far[i] >= t_near[i] {
            out[i] = t_near[i];
        }
        mask |= u32::from(out[i] < t_max) << i;
    }
    (out, mask)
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

    /// The SSE box test (four and eight boxes) and the AVX one give the scalar one's
    /// answers, misses and edge cases included (rays in a box's plane, origins inside,
    /// boxes behind).
    #[test]
    fn sse_avx_and_scalar_box_tests_agree() {
        let mut node = Node::<8>::EMPTY;
        let boxes = [
            ([0.0, 0.0, 0.0], [1.0, 1.0, 1.0]),
            ([2.0, -1.0, 0.5], [3.0, 0.0, 0.5]),
            ([-5.0; 3], [-4.0; 3]),
            ([0.5; 3], [0.5; 3]),
            ([0.0, 0.4, -1.0], [0.2, 0.6, 2.0]),
            ([-1.0, 0.5, -4.0], [3.0, 0.5, -2.5]),
            ([0.3, -1.0, 0.4], [0.3, 2.0, 0.6]),
            ([1.0, 0.0, 0.0], [2.0, 0.5, 0.5]),
        ];
        for (i, (lo, hi)) in boxes.iter().enumerate() {
            for axis in 0..3 {
                node.lo[axis][i] = lo[axis];
                node.hi[axis][i] = hi[axis];
            }
        }
        // The first four boxes as a 4-wide node.
        let mut four = Node::<4>::EMPTY;
        for axis in 0..3 {
            four.lo[axis].copy_from_slice(&node.lo[axis][..4]);
            four.hi[axis].copy_from_slice(&node.hi[axis][..4]);
        }
        let (mut n, mut masked) = (0, 0);
        for (ox, oz) in
            [(-2.0f32, -3.0f32), (-0.5, -3.0), (0.0, -3.0), (0.3, 0.5), (0.5, -3.0), (2.5, -3.0), (2.0, 0.5)]
        {
            for dy in [-1.0f32, -0.1, -1e-30, 0.0, 0.05, 0.3, 1.0] {
                let inv = |d: f32| {
                    let m = 1.0 / d.abs().max(1e-30);
                    if d < 0.0 { -m } else { m }
                };
                let ray = BoxRay { origin: [ox, 0.5, oz], inv_direction: [inv(0.2), inv(dy), inv(1.0)] };
                let t_max = 2.5;
                let scalar = slabs_scalar(&node, &ray, t_max);
                assert_eq!(slabs(&node, &ray, t_max), scalar, "origin x {ox}, direction y {dy}");
                let (near, mask) = slabs(&four, &ray, t_max);
                assert_eq!((&near[..], mask), (&scalar.0[..4], scalar.1 & 0xf), "4 wide: origin x {ox}, dir y {dy}");
                #[cfg(target_arch = "x86_64")]
                if has_avx() {
                    // SAFETY: the processor has AVX.
                    assert_eq!(
                        unsafe { slabs_avx(&node, &ray, t_max) },
                        scalar,
                        "AVX: origin x {ox}, direction y {dy}"
                    );
                }
                n += scalar.0.iter().filter(|t| t.is_finite()).count();
                masked += scalar.0.iter().filter(|&&t| t.is_finite() && t >= t_max).count();
            }
        }
        assert!(n >= 20 && masked > 0, "the cases should hit some boxes, some beyond t_max: {n}, {masked}");
    }

    /// Every triangle is in the tree's packets once, with its own vertices, every
    /// leaf's triangles lie inside the leaf's box and every node inside its parent's
    /// slot box; on a sphere and on a pile of triangles with one centroid (cut at the
    /// middle), on one thread and on two alike.
    #[test]
    fn build_keeps_every_triangle_once_inside_its_boxes() {
        build_checks::<4>();
        build_checks::<8>();
    }

    fn build_checks<const W: usize>() {
        use crate::triangle::NO_TRIANGLE;
        let sphere = shapes::uv_sphere(glam::Vec3::ZERO, 1.0, 64, 32, false);
        let mut sets: Vec<Vec<[glam::Vec3; 3]>> = vec![(0..sphere.n_triangles()).map(|t| sphere.triangle(t)).collect()];
        // Triangles turned about the z axis: every box centroid is the origin.
        sets.push(
            (0..300)
                .map(|i| {
                    let a = i as f32 * 0.01;
                    let d = glam::Vec3::new(a.cos(), a.sin(), 0.3);
                    [-d, d, glam::Vec3::new(0.0, 0.0, 0.1)]
                })
                .collect(),
        );
        for tris in &sets {
            let prims = || -> Vec<Prim> {
                tris.iter()
                    .enumerate()
                    .map(|(i, t)| Prim { lo: t[0].min(t[1]).min(t[2]), hi: t[0].max(t[1]).max(t[2]), id: i as u32 })
                    .collect()
            };
            let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
            let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
            let wide: Bvh<W> = one.install(|| build(prims(), 16, |id| tris[id as usize]));
            let again: Bvh<W> = two.install(|| build(prims(), 16, |id| tris[id as usize]));
            assert_eq!(format!("{:?}", wide.nodes), format!("{:?}", again.nodes), "the thread count changed the tree");
            let mut seen = vec![0u32; tris.len()];
            let inside = |node: &Node<W>, slot: usize, v: glam::Vec3| {
                (0..3).all(|axis| node.lo[axis][slot] <= v[axis] && v[axis] <= node.hi[axis][slot])
            };
            for node in &wide.nodes {
                for slot in 0..W {
                    let (child, count) = (node.child[slot] as usize, node.count[slot]);
                    if count == EMPTY {
                        continue;
                    }
                    if count == 0 {
                        let inner = &wide.nodes[child];
                        for s in (0..W).filter(|&s| inner.count[s] != EMPTY) {
                            let corners = [0, 1, 2].map(|a| inner.lo[a][s]);
                            assert!(inside(node, slot, glam::Vec3::from_array(corners)));
                            let corners = [0, 1, 2].map(|a| inner.hi[a][s]);
                            assert!(inside(node, slot, glam::Vec3::from_array(corners)));
                        }
                        continue;
                    }
                    for packet in &wide.packets[child..child + count as usize] {
                        for lane in (0..4).filter(|&l| packet.ids[l] != NO_TRIANGLE) {
                            let id = packet.ids[lane] as usize;
                            seen[id] += 1;
                            assert_eq!(packet.vertices(lane), tris[id]);
                            assert!(packet.vertices(lane).iter().all(|&v| inside(node, slot, v)));
                        }
                    }
                }
            }
            assert!(seen.iter().all(|&n| n == 1), "every triangle once");
            assert!(wide.nodes.len() * 3 <= tris.len(), "{} nodes for {} triangles", wide.nodes.len(), tris.len());
        }
    }
}
