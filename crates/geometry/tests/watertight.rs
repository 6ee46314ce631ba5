//! Watertightness of the ray/triangle test and the BVH, against a reference that does not
//! use either: rays aimed exactly at the shared edges and vertices of closed meshes must
//! hit them.
//!
//! Closed meshes (UV spheres, boxes, a tetrahedron, an icosahedron) are rotated at random,
//! scaled by 1e-4 to 1e4 and moved near the origin or 1e3 to 1e4 of their own sizes away
//! from it (a deterministic xorshift, so every run sees the same meshes). Each target is a
//! point computed in f32 as a renderer would see it: a vertex, or `a + (b - a) * f` on a
//! shared edge for a few fractions `f`. A ray starts outside the mesh and is aimed at the
//! target (`direction = target - origin` in f32), and must hit, both through
//! [`Accel::closest_hit`] and through [`WatertightRay::intersect`] on the mesh's
//! triangles one by one.
//!
//! "Must hit" is decided exactly, without the intersector. The ray's f32 origin and
//! direction are exact real numbers; the origin lies outside the ball around the mesh's
//! center that holds every vertex, so outside the mesh; and the ray's point `x` nearest
//! the center lies strictly behind the plane of every triangle (outward normals from the
//! winding). Behind every face, `x` is inside the closed surface (a ray from `x` crosses
//! faces only from behind, so its winding number is at least 1), and the segment from
//! the origin to `x` crosses the surface: the exact ray hits. The two geometric
//! predicates are evaluated in f64 on the exact f32 inputs with a margin of 1e-6 of the
//! mesh's radius, some million times f64's rounding error here, so they decide exactly.
//! The meshes' closedness (every edge shared by two triangles in opposite directions,
//! with bitwise equal vertex positions) is checked too.
//!
//! This guards the inside test of `crates/geometry/src/triangle.rs`: replacing the
//! watertight edge functions by Möller–Trumbore's barycentric test (u >= 0, v >= 0,
//! u + v <= 1 in f32) makes this fail with 67 misses (13 of 2623 decided vertex rays and
//! 54 of 30332 edge rays, the same through the BVH and through the triangles one by one;
//! docs/testing.md). Most of them come from origins far from small triangles, where
//! Möller–Trumbore's rounding is large next to the triangles.

use std::collections::HashMap;

use glam::{DVec3, Mat4, Quat, Vec3};
use whitted_geometry::{Accel, BvhQuality, Mesh, Ray, WatertightRay, shapes};

/// Marsaglia's xorshift64, for meshes and rays that are the same on every run.
struct Xorshift(u64);

impl Xorshift {
    fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    /// Uniform in `[0, 1)`.
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform in the unit ball.
    fn in_ball(&mut self) -> DVec3 {
        loop {
            let p = DVec3::new(self.range(-1.0, 1.0), self.range(-1.0, 1.0), self.range(-1.0, 1.0));
            if p.length_squared() <= 1.0 {
                return p;
            }
        }
    }

    /// A uniformly distributed rotation (Shoemake, Graphics Gems III).
    fn rotation(&mut self) -> Quat {
        let (u1, u2, u3) = (self.unit(), self.unit(), self.unit());
        let tau = std::f64::consts::TAU;
        let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
        let q = [a * (tau * u2).sin(), a * (tau * u2).cos(), b * (tau * u3).sin(), b * (tau * u3).cos()];
        Quat::from_xyzw(q[0] as f32, q[1] as f32, q[2] as f32, q[3] as f32).normalize()
    }
}

/// The convex polyhedron whose edges are the pairs of `vertices` at distance `edge`,
/// its faces the triangles of such edges, wound to face away from the origin.
fn polyhedron(vertices: Vec<Vec3>, edge: f32) -> Mesh {
    let n = vertices.len();
    let is_edge = |i: usize, j: usize| ((vertices[i] - vertices[j]).length() - edge).abs() < 1e-4;
    let mut triangles = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            for k in j + 1..n {
                if is_edge(i, j) && is_edge(j, k) && is_edge(k, i) {
                    let (a, b, c) = (vertices[i], vertices[j], vertices[k]);
                    let out = (b - a).cross(c - a).dot(a + b + c) > 0.0;
                    let [i, j, k] = [i, j, k].map(|i| i as u32);
                    triangles.push(if out { [i, j, k] } else { [i, k, j] });
                }
            }
        }
    }
    Mesh::new(vertices, triangles).expect("the indices are in range")
}

fn tetrahedron() -> Mesh {
    let v = [[1.0, 1.0, 1.0], [1.0, -1.0, -1.0], [-1.0, 1.0, -1.0], [-1.0, -1.0, 1.0]];
    polyhedron(v.iter().map(|&p| Vec3::from_array(p)).collect(), 8f32.sqrt())
}

fn icosahedron() -> Mesh {
    let phi = (1.0 + 5f32.sqrt()) / 2.0;
    let mut v = Vec::new();
    for s1 in [-1.0, 1.0] {
        for s2 in [-phi, phi] {
            v.extend([Vec3::new(0.0, s1, s2), Vec3::new(s1, s2, 0.0), Vec3::new(s2, 0.0, s1)]);
        }
    }
    polyhedron(v, 2.0)
}

/// The closed meshes, each centered at the origin.
fn base_meshes() -> Vec<(&'static str, Mesh)> {
    let sphere = |segments, rings| shapes::uv_sphere(Vec3::ZERO, 1.0, segments, rings, false);
    vec![
        ("uv sphere 24x12", sphere(24, 12)),
        ("uv sphere 7x5", sphere(7, 5)),
        ("cube", shapes::cuboid(Vec3::splat(-1.0), Vec3::splat(1.0), false)),
        ("box", shapes::cuboid(Vec3::new(-1.0, -0.3, -2.0), Vec3::new(1.3, 0.7, 1.5), false)),
        ("tetrahedron", tetrahedron()),
        ("icosahedron", icosahedron()),
    ]
}

fn bits(p: Vec3) -> [u32; 3] {
    // +0.0 and -0.0 are the same point.
    (p + Vec3::ZERO).to_array().map(f32::to_bits)
}

fn has_area([a, b, c]: [Vec3; 3]) -> bool {
    a != b && b != c && c != a
}

/// Every directed edge of a triangle with area is matched by exactly one opposite edge,
/// comparing vertex positions bit for bit: the surface has no boundary.
fn assert_closed(name: &str, mesh: &Mesh) {
    let mut count: HashMap<([u32; 3], [u32; 3]), i32> = HashMap::new();
    for tri in (0..mesh.n_triangles()).map(|t| mesh.triangle(t)).filter(|&t| has_area(t)) {
        for k in 0..3 {
            let (p, q) = (bits(tri[k]), bits(tri[(k + 1) % 3]));
            let sign = if p < q { 1 } else { -1 };
            *count.entry((p.min(q), p.max(q))).or_default() += sign;
        }
    }
    let open = count.values().filter(|&&c| c != 0).count();
    assert_eq!(open, 0, "{name}: {open} edges are not shared by two triangles of opposite winding");
}

fn f64v(v: Vec3) -> DVec3 {
    v.as_dvec3()
}

/// The exact reference: true when the ray `origin + t * direction` (f32 values taken as
/// exact reals) provably crosses the closed surface of `mesh` for some `t > 0`, false when
/// this argument cannot decide (never because the ray misses).
fn must_hit(mesh: &Mesh, center: DVec3, radius: f64, origin: Vec3, direction: Vec3) -> bool {
    let (o, d) = (f64v(origin), f64v(direction));
    let margin = 1e-6 * radius;
    if (o - center).length() <= radius + margin {
        return false;
    }
    let t = (center - o).dot(d) / d.length_squared();
    if t <= 0.0 {
        return false;
    }
    let x = o + t * d;
    (0..mesh.n_triangles()).map(|i| mesh.triangle(i)).all(|[a, b, c]| {
        let (a, b, c) = (f64v(a), f64v(b), f64v(c));
        let n = (b - a).cross(c - a);
        // A triangle without area bounds nothing.
        n == DVec3::ZERO || n.dot(x - a) < -margin * n.length()
    })
}

#[derive(Default)]
struct Tally {
    targets: u32,
    undecided: u32,
    bvh_misses: u32,
    triangle_misses: u32,
}

/// Aims rays at `targets` on `mesh` from random origins outside it and counts the misses
/// of rays that must hit.
fn aim(mesh: &Mesh, center: Vec3, targets: &[Vec3], rng: &mut Xorshift, tally: &mut Tally) {
    let c64 = f64v(center);
    let radius = mesh.positions().iter().map(|&p| (f64v(p) - c64).length()).fold(0.0, f64::max);
    let accel = Accel::build(vec![mesh.clone()], BvhQuality::Medium);
    for &target in targets {
        // 2.5 to 1e4 times as far from the center as the target (a camera far from small
        // triangles is where rounding errors are largest relative to the triangles), up
        // to half the target's distance off the radial line.
        let radial = f64v(target) - c64;
        let o = c64 + radial * 10f64.powf(rng.range(0.4, 4.0)) + rng.in_ball() * (0.5 * radial.length());
        let origin = o.as_vec3();
        let direction = target - origin;
        tally.targets += 1;
        if !must_hit(mesh, c64, radius, origin, direction) {
            tally.undecided += 1;
            continue;
        }
        if accel.closest_hit(&Ray::new(origin, direction)).is_none() {
            tally.bvh_misses += 1;
        }
        let ray = WatertightRay::new(origin, direction);
        let hit = (0..mesh.n_triangles()).any(|i| {
            let [a, b, c] = mesh.triangle(i);
            ray.intersect(a, b, c, 0.0, f32::INFINITY).is_some()
        });
        if !hit {
            tally.triangle_misses += 1;
        }
    }
}

/// Rays aimed exactly at every vertex and at points of every shared edge (its midpoint,
/// its quarter points and a random fraction, computed in f32) of randomly placed closed
/// meshes all hit, through the BVH and through the triangle test alone.
#[test]
fn rays_at_shared_edges_and_vertices_of_placed_closed_meshes_hit() {
    let mut rng = Xorshift(0x9e37_79b9_7f4a_7c15);
    let (mut vertices, mut edges) = (Tally::default(), Tally::default());
    let n_placements = 8;
    for (name, base) in base_meshes() {
        for placement in 0..n_placements {
            let scale = 10f64.powf(rng.range(-4.0, 4.0));
            let offset = if placement % 2 == 0 {
                rng.in_ball() * 3.0
            } else {
                rng.in_ball().normalize() * 10f64.powf(rng.range(3.0, 4.0))
            };
            let world_from_object = Mat4::from_scale_rotation_translation(
                Vec3::splat(scale as f32),
                rng.rotation(),
                (offset * scale).as_vec3(),
            );
            let center = world_from_object.transform_point3(Vec3::ZERO);
            let mesh = base.clone().transformed(&world_from_object);
            assert_closed(name, &mesh);

            // Targets: the vertices, and points on each edge seen from its first triangle.
            let mut vertex_targets: Vec<Vec3> = mesh.positions().to_vec();
            vertex_targets.sort_by_key(|&p| bits(p));
            vertex_targets.dedup_by_key(|p| bits(*p));
            let mut edge_targets = Vec::new();
            let mut seen = std::collections::HashSet::new();
            for tri in (0..mesh.n_triangles()).map(|t| mesh.triangle(t)).filter(|&t| has_area(t)) {
                for k in 0..3 {
                    let (a, b) = (tri[k], tri[(k + 1) % 3]);
                    if seen.insert((bits(a).min(bits(b)), bits(a).max(bits(b)))) {
                        let random = rng.unit() as f32;
                        edge_targets.extend([0.5, 0.25, 0.75, random].map(|f| a + (b - a) * f));
                    }
                }
            }
            aim(&mesh, center, &vertex_targets, &mut rng, &mut vertices);
            aim(&mesh, center, &edge_targets, &mut rng, &mut edges);
        }
    }
    for (what, t) in [("vertices", &vertices), ("edges", &edges)] {
        eprintln!(
            "watertight, rays at {what}: {} targets, {} undecided, {} missed through the BVH, {} missed by every triangle",
            t.targets, t.undecided, t.bvh_misses, t.triangle_misses
        );
    }
    for (what, t) in [("vertices", &vertices), ("edges", &edges)] {
        assert!(t.undecided * 100 <= t.targets, "{what}: the reference decided too few targets");
        assert_eq!((t.bvh_misses, t.triangle_misses), (0, 0), "{what}: rays slipped through");
    }
}
