//! whitted's own builder of the wide trees (4 or 8 children a node): top-down binned
//! SAH (Wald, "On fast Construction of SAH-based Bounding Volume Hierarchies", 2007)
//! over the triangles' padded boxes, opening each node into up to `W` children as it
//! goes, in parallel.
//!
//! Each split bins the range's box centroids into `bins` slots on each of the three
//! axes in one pass (each slot's count and the union of its boxes), and cuts between the
//! two slots of least surface area heuristic cost `area(left) n(left) + area(right)
//! n(right)`; the partition that follows gathers each side's centroid bounds. Ranges
//! whose centroids coincide are cut at their middle. A wide node opens
//! the child of largest box area until it has `W` or only leaves are left, as the
//! collapse of a binary tree would (Wald, Benthin and Boulos 2008). A leaf holds at most
//! four triangles: one packet, tested at once.
//!
//! The partition is in place, so every subtree is a contiguous range of the primitive
//! array. The top of the tree is built on the calling thread (its large ranges binned in
//! parallel) down to ranges of `n / 16` triangles; those subtrees are built in parallel
//! into vectors of their own and appended in order, so the tree does not depend on the
//! thread count.

use glam::{Vec3, Vec3A};
use rayon::prelude::*;

use super::{Bvh, EMPTY, LEAF_TRIANGLES, Node};
use crate::triangle::Tri4;

/// A triangle as the builder sees it: its padded box and its id.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Prim {
    pub lo: Vec3,
    pub hi: Vec3,
    pub id: u32,
}

#[derive(Clone, Copy, Debug)]
struct Aabb {
    lo: Vec3A,
    hi: Vec3A,
}

impl Aabb {
    const EMPTY: Aabb = Aabb { lo: Vec3A::INFINITY, hi: Vec3A::NEG_INFINITY };

    #[inline]
    fn grow(&mut self, other: &Aabb) {
        self.lo = self.lo.min(other.lo);
        self.hi = self.hi.max(other.hi);
    }

    #[inline]
    fn grow_point(&mut self, p: Vec3A) {
        self.lo = self.lo.min(p);
        self.hi = self.hi.max(p);
    }

    /// Half the surface area; 0 for an empty box.
    fn half_area(&self) -> f32 {
        let d = (self.hi - self.lo).max(Vec3A::ZERO);
        d.x * d.y + d.y * d.z + d.z * d.x
    }
}

/// A range of the primitive array, with the union of its boxes and its centroids'
/// bounds.
#[derive(Clone, Copy, Debug)]
struct Kid {
    start: usize,
    end: usize,
    bounds: Aabb,
    centroids: Aabb,
}

impl Kid {
    fn len(&self) -> usize {
        self.end - self.start
    }

    fn is_leaf(&self) -> bool {
        self.len() <= LEAF_TRIANGLES as usize
    }
}

const MAX_BINS: usize = 32;

/// A bin: the union of its primitives' boxes, and their count.
#[derive(Clone, Copy)]
struct Bin {
    bounds: Aabb,
    count: u32,
}

const EMPTY_BIN: Bin = Bin { bounds: Aabb::EMPTY, count: 0 };

/// `n` bins for each axis, axis by axis: `n` is at most the range's length, so that the
/// many small ranges near the leaves set up a few bins, not 96.
type Bins = Vec<Bin>;

#[inline]
fn centroid(p: &Prim) -> Vec3A {
    (Vec3A::from(p.lo) + Vec3A::from(p.hi)) * 0.5
}

/// The slot of centroid `c` on each axis: the same arithmetic for binning and for the
/// partition, so that both put a primitive on the same side.
struct Binner {
    origin: Vec3A,
    scale: Vec3A,
    /// The last slot, as a float (the clamp happens before the conversion).
    last: f32,
    bins: usize,
}

impl Binner {
    fn new(centroids: &Aabb, bins: usize) -> Self {
        let extent = centroids.hi - centroids.lo;
        let scale = Vec3A::select(extent.cmpgt(Vec3A::ZERO), (bins as f32 * 0.999_99) / extent, Vec3A::ZERO);
        Self { origin: centroids.lo, scale, last: (bins - 1) as f32, bins }
    }

    /// The slot on every axis at once. A NaN (an infinite scale times 0) goes to slot 0:
    /// SSE's max returns its second operand when the first is NaN.
    #[inline(always)]
    fn slots(&self, c: Vec3A) -> [usize; 3] {
        let f = ((c - self.origin) * self.scale).max(Vec3A::ZERO).min(Vec3A::splat(self.last));
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::x86_64::*;
            // SAFETY: SSE2 is part of x86-64.
            let k = unsafe {
                let mut out = [0i32; 4];
                _mm_storeu_si128(out.as_mut_ptr().cast(), _mm_cvttps_epi32(f.into()));
                out
            };
            [k[0] as usize, k[1] as usize, k[2] as usize]
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            [f.x as usize, f.y as usize, f.z as usize]
        }
    }

    #[inline(always)]
    fn slot(&self, c: Vec3A, axis: usize) -> usize {
        self.slots(c)[axis]
    }
}

fn bin_serial(prims: &[Prim], binner: &Binner) -> Bins {
    let n = binner.bins;
    let mut bins = vec![EMPTY_BIN; 3 * n];
    let (x, rest) = bins.split_at_mut(n);
    let (y, z) = rest.split_at_mut(n);
    for p in prims {
        let b = Aabb { lo: p.lo.into(), hi: p.hi.into() };
        let [i, j, k] = binner.slots((b.lo + b.hi) * 0.5);
        for bin in [&mut x[i], &mut y[j], &mut z[k]] {
            bin.bounds.grow(&b);
            bin.count += 1;
        }
    }
    bins
}

fn merge(mut a: Bins, b: Bins) -> Bins {
    for (x, y) in a.iter_mut().zip(&b) {
        x.bounds.grow(&y.bounds);
        x.count += y.count;
    }
    a
}

/// Ranges at least this long are binned in parallel.
const PARALLEL_BINNING: usize = 1 << 15;

fn bin(prims: &[Prim], binner: &Binner) -> Bins {
    if prims.len() < PARALLEL_BINNING {
        return bin_serial(prims, binner);
    }
    prims
        .par_chunks(PARALLEL_BINNING / 2)
        .map(|chunk| bin_serial(chunk, binner))
        .reduce(|| vec![EMPTY_BIN; 3 * binner.bins], merge)
}

/// Cuts `kid` (more than a leaf holds) in two, reordering `prims[kid.start..kid.end]`.
fn split(prims: &mut [Prim], kid: &Kid, bins: usize) -> (Kid, Kid) {
    let range = &mut prims[kid.start..kid.end];
    let bins = bins.min(range.len());
    let binner = Binner::new(&kid.centroids, bins);
    if binner.scale != Vec3A::ZERO {
        let binned = bin(range, &binner);
        // The cheapest cut over all axes: after slot `s` of axis `a`.
        let mut best: Option<(f32, usize, usize)> = None;
        for (axis, axis_bins) in binned.chunks_exact(bins).enumerate() {
            if binner.scale[axis] == 0.0 {
                continue;
            }
            let mut right_cost = [0.0f32; MAX_BINS];
            let (mut bounds, mut count) = (Aabb::EMPTY, 0u32);
            for s in (1..bins).rev() {
                bounds.grow(&axis_bins[s].bounds);
                count += axis_bins[s].count;
                right_cost[s] = bounds.half_area() * count as f32;
            }
            let (mut bounds, mut count) = (Aabb::EMPTY, 0u32);
            for s in 0..bins - 1 {
                bounds.grow(&axis_bins[s].bounds);
                count += axis_bins[s].count;
                let n_right = kid.len() as u32 - count;
                if count == 0 || n_right == 0 {
                    continue;
                }
                let cost = bounds.half_area() * count as f32 + right_cost[s + 1];
                if best.is_none_or(|(c, _, _)| cost < c) {
                    best = Some((cost, axis, s));
                }
            }
        }
        if let Some((_, axis, s)) = best {
            let (mut left, mut right) = (Aabb::EMPTY, Aabb::EMPTY);
            for (i, bin) in binned[axis * bins..(axis + 1) * bins].iter().enumerate() {
                if i <= s { &mut left } else { &mut right }.grow(&bin.bounds);
            }
            let (mid, left_centroids, right_centroids) = partition(range, |c| binner.slot(c, axis) <= s);
            let at = kid.start + mid;
            return (
                Kid { start: kid.start, end: at, bounds: left, centroids: left_centroids },
                Kid { start: at, end: kid.end, bounds: right, centroids: right_centroids },
            );
        }
    }
    // Coincident centroids: the middle, in the order they are in.
    let mid = range.len() / 2;
    let (a, b) = range.split_at(mid);
    let (left, right) = (bounds_of(a), bounds_of(b));
    let at = kid.start + mid;
    (
        Kid { start: kid.start, end: at, bounds: left.0, centroids: left.1 },
        Kid { start: at, end: kid.end, bounds: right.0, centroids: right.1 },
    )
}

/// Moves the primitives whose centroid `left` accepts to the front; returns how many,
/// and the bounds of the centroids on each side.
fn partition(prims: &mut [Prim], left: impl Fn(Vec3A) -> bool) -> (usize, Aabb, Aabb) {
    let (mut on_left, mut on_right) = (Aabb::EMPTY, Aabb::EMPTY);
    let (mut i, mut j) = (0, prims.len());
    loop {
        while i < j {
            let c = centroid(&prims[i]);
            if !left(c) {
                break;
            }
            on_left.grow_point(c);
            i += 1;
        }
        while i < j {
            let c = centroid(&prims[j - 1]);
            if left(c) {
                break;
            }
            on_right.grow_point(c);
            j -= 1;
        }
        if i >= j {
            return (i, on_left, on_right);
        }
        // prims[i] goes right and prims[j - 1] left.
        prims.swap(i, j - 1);
        on_left.grow_point(centroid(&prims[i]));
        on_right.grow_point(centroid(&prims[j - 1]));
        i += 1;
        j -= 1;
    }
}

fn bounds_of(prims: &[Prim]) -> (Aabb, Aabb) {
    let (mut bounds, mut centroids) = (Aabb::EMPTY, Aabb::EMPTY);
    for p in prims {
        bounds.grow(&Aabb { lo: p.lo.into(), hi: p.hi.into() });
        centroids.grow_point(centroid(p));
    }
    (bounds, centroids)
}

/// Up to `W` children of `kid`: the widest child that is not a leaf is split until
/// there are `W`, or only leaves. Sorted by their start in the array.
fn open<const W: usize>(prims: &mut [Prim], kid: &Kid, bins: usize) -> ([Kid; W], usize) {
    let (a, b) = split(prims, kid, bins);
    let mut kids = [a; W];
    kids[1] = b;
    let mut n = 2;
    while n < W {
        let widest = (0..n)
            .filter(|&i| !kids[i].is_leaf())
            .max_by(|&i, &j| kids[i].bounds.half_area().total_cmp(&kids[j].bounds.half_area()));
        let Some(i) = widest else { break };
        let (a, b) = split(prims, &kids[i], bins);
        kids[i] = a;
        kids[n] = b;
        n += 1;
    }
    kids[..n].sort_unstable_by_key(|k| k.start);
    (kids, n)
}

/// A tree under construction: nodes and packets with indices local to it.
struct Part<const W: usize> {
    nodes: Vec<Node<W>>,
    packets: Vec<Tri4>,
}

/// A slot to fill later: node `node`'s slot `slot` holds the subtree of `kid`.
struct Deferred {
    node: usize,
    slot: usize,
    kid: Kid,
}

impl<const W: usize> Default for Part<W> {
    fn default() -> Self {
        Self { nodes: Vec::new(), packets: Vec::new() }
    }
}

impl<const W: usize> Part<W> {
    fn set_box(&mut self, node: usize, slot: usize, bounds: &Aabb) {
        for axis in 0..3 {
            self.nodes[node].lo[axis][slot] = bounds.lo[axis];
            self.nodes[node].hi[axis][slot] = bounds.hi[axis];
        }
    }

    fn leaf(&mut self, node: usize, slot: usize, prims: &[Prim], kid: &Kid, triangle: &impl Fn(u32) -> [Vec3; 3]) {
        let mut lanes = [(0u32, [Vec3::ZERO; 3]); 4];
        let n = kid.len();
        for (lane, p) in lanes.iter_mut().zip(&prims[kid.start..kid.end]) {
            *lane = (p.id, triangle(p.id));
        }
        self.nodes[node].child[slot] = self.packets.len() as u32;
        self.nodes[node].count[slot] = 1;
        self.packets.push(Tri4::pack(&lanes[..n]));
    }

    /// Builds the subtree of `kid` (not a leaf) as node `root`; ranges of at most
    /// `defer` primitives that are not leaves are left in `deferred` when it is given.
    fn subtree(
        &mut self,
        prims: &mut [Prim],
        kid: Kid,
        bins: usize,
        triangle: &impl Fn(u32) -> [Vec3; 3],
        mut deferred: Option<(&mut Vec<Deferred>, usize)>,
    ) {
        let root = self.nodes.len();
        self.nodes.push(Node::EMPTY);
        let mut todo = vec![(root, kid)];
        while let Some((node, kid)) = todo.pop() {
            let (kids, n) = open::<W>(prims, &kid, bins);
            for (slot, k) in kids[..n].iter().enumerate() {
                self.set_box(node, slot, &k.bounds);
                if k.is_leaf() {
                    self.leaf(node, slot, prims, k, triangle);
                } else if let Some((list, defer)) = deferred.as_mut()
                    && k.len() <= *defer
                {
                    list.push(Deferred { node, slot, kid: *k });
                } else {
                    self.nodes.push(Node::EMPTY);
                    let child = self.nodes.len() - 1;
                    self.nodes[node].child[slot] = child as u32;
                    self.nodes[node].count[slot] = 0;
                    todo.push((child, *k));
                }
            }
        }
    }

    /// Appends `parts`, in order, each as the subtree of its deferred slot, copying them
    /// into this part's vectors in parallel (on big, 129 MB that one thread took 0.1 s to
    /// copy), their node and packet indices moved by where they land.
    fn join(&mut self, parts: Vec<Part<W>>, deferred: &[Deferred]) {
        let (mut node_base, mut packet_base) = (self.nodes.len(), self.packets.len());
        let mut bases = Vec::with_capacity(parts.len());
        for (part, d) in parts.iter().zip(deferred) {
            self.nodes[d.node].child[d.slot] = node_base as u32;
            self.nodes[d.node].count[d.slot] = 0;
            bases.push((node_base as u32, packet_base as u32));
            node_base += part.nodes.len();
            packet_base += part.packets.len();
        }
        let (n_nodes, n_packets) = (node_base - self.nodes.len(), packet_base - self.packets.len());
        self.nodes.reserve_exact(n_nodes);
        self.packets.reserve_exact(n_packets);
        let node_slices = cut_by(&mut self.nodes.spare_capacity_mut()[..n_nodes], parts.iter().map(|p| p.nodes.len()));
        let packet_slices =
            cut_by(&mut self.packets.spare_capacity_mut()[..n_packets], parts.iter().map(|p| p.packets.len()));
        parts.into_par_iter().zip(bases).zip(node_slices).zip(packet_slices).for_each(
            |(((part, (node_base, packet_base)), nodes), packets)| {
                for (out, mut n) in nodes.iter_mut().zip(part.nodes) {
                    for s in 0..W {
                        match n.count[s] {
                            EMPTY => {}
                            0 => n.child[s] += node_base,
                            _ => n.child[s] += packet_base,
                        }
                    }
                    out.write(n);
                }
                for (out, p) in packets.iter_mut().zip(&part.packets) {
                    out.write(*p);
                }
            },
        );
        // SAFETY: the slices cut the spare capacity into one piece per part of exactly
        // that part's length, and each piece was written whole above.
        unsafe {
            self.nodes.set_len(self.nodes.len() + n_nodes);
            self.packets.set_len(self.packets.len() + n_packets);
        }
    }
}

/// `slice` cut into consecutive pieces of `lengths` (which sum to its length).
fn cut_by<T>(mut slice: &mut [T], lengths: impl Iterator<Item = usize>) -> Vec<&mut [T]> {
    let mut pieces = Vec::new();
    for len in lengths {
        let (piece, rest) = slice.split_at_mut(len);
        pieces.push(piece);
        slice = rest;
    }
    pieces
}

/// Builds the tree over `prims`, whose ids name `triangle(id)`'s vertices. `bins` is the
/// number of SAH bins per axis (at most 32).
///
/// The boxes are taken, and dropped before the parts built in parallel are joined into
/// the tree: on 2M triangles they are 56 MB that would otherwise be held through the
/// join, near the highest point of a render's memory.
pub(crate) fn build<const W: usize>(
    mut prims: Vec<Prim>,
    bins: usize,
    triangle: impl Fn(u32) -> [Vec3; 3] + Sync,
) -> Bvh<W> {
    let bins = bins.clamp(2, MAX_BINS);
    let mut top = Part::<W>::default();
    if prims.is_empty() {
        return Bvh::new(Vec::new(), Vec::new());
    }
    let (bounds, centroids) = if prims.len() >= PARALLEL_BINNING {
        prims.par_chunks(PARALLEL_BINNING).map(bounds_of).reduce(
            || (Aabb::EMPTY, Aabb::EMPTY),
            |mut a, b| {
                a.0.grow(&b.0);
                a.1.grow(&b.1);
                a
            },
        )
    } else {
        bounds_of(&prims)
    };
    let root = Kid { start: 0, end: prims.len(), bounds, centroids };
    if root.is_leaf() {
        top.nodes.push(Node::EMPTY);
        top.set_box(0, 0, &bounds);
        top.leaf(0, 0, &prims, &root, &triangle);
        return Bvh::new(top.nodes, top.packets);
    }
    let mut deferred = Vec::new();
    let defer = (prims.len() / 16).max(1024);
    top.subtree(&mut prims, root, bins, &triangle, Some((&mut deferred, defer)));
    // The deferred ranges are disjoint: cut the array into their pieces.
    deferred.sort_unstable_by_key(|d| d.kid.start);
    let mut pieces = Vec::with_capacity(deferred.len());
    let mut rest = &mut prims[..];
    let mut offset = 0;
    for d in &deferred {
        let (_, tail) = rest.split_at_mut(d.kid.start - offset);
        let (piece, tail) = tail.split_at_mut(d.kid.len());
        pieces.push(piece);
        rest = tail;
        offset = d.kid.end;
    }
    let parts: Vec<Part<W>> = pieces
        .into_par_iter()
        .zip(&deferred)
        .map(|(piece, d)| {
            let mut part = Part::default();
            let kid = Kid { start: 0, end: d.kid.len(), ..d.kid };
            part.subtree(piece, kid, bins, &triangle, None);
            part
        })
        .collect();
    drop(prims);
    top.join(parts, &deferred);
    Bvh::new(top.nodes, top.packets)
}
