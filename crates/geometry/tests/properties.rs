//! Property tests of the geometry invariants over random finite inputs: the watertight
//! ray/triangle test against an exact reference, its exact invariance under scaling by
//! powers of two and shifts by representable steps, hit normals and point error bounds,
//! the origins of spawned rays, watertightness around a shared vertex, and every tree
//! against a loop over the triangles on random soups.
//!
//! The reference is the ray's f32 origin and direction and the triangle's f32 vertices
//! taken as exact real numbers, intersected in f64 (plane, then barycentrics by signed
//! areas): its rounding is some 1e-9 of the f32 test's, so where the properties keep a
//! margin (a point at least 0.01 inside or outside an edge, a direction at least 1e-5
//! off the plane) it decides exactly.
//!
//! Triangles are well shaped (vertices on a circle, 60 to 180 degrees apart), 1e-4 to
//! 1e4 in radius, 0.1 to 1000 radii from the origin (coordinates up to 1e6), facing any
//! way; rays come from 0.1 to 316 radii away. Farther, the test rejects real hits (see
//! `a_tiny_triangle_seen_from_afar_is_hit`). Tolerances are in units of `f32::EPSILON`
//! (`EPS`), each with the worst value measured beside it (over 1e6 random cases unless
//! said).
//!
//! The tests marked `#[ignore = "bug: ..."]` fail on the library as it is, each on the
//! smallest case found.

use std::f64::consts::TAU;

use glam::{DVec3, Vec3};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use whitted_geometry::{Accel, BvhKind, BvhQuality, Hit, Mesh, Ray, TriangleHit, WatertightRay};

const EPS: f64 = f32::EPSILON as f64;

fn d(v: Vec3) -> DVec3 {
    v.as_dvec3()
}

fn unit_vector() -> impl Strategy<Value = DVec3> {
    (-1.0f64..1.0, 0.0f64..TAU).prop_map(|(z, phi)| {
        let r = (1.0 - z * z).sqrt();
        DVec3::new(r * phi.cos(), r * phi.sin(), z)
    })
}

/// A cosine to a surface's normal: uniform on the sphere half the time, else grazing,
/// ±1e-7 to ±1 spread evenly in its logarithm.
fn cosine() -> impl Strategy<Value = f64> {
    prop_oneof![
        -1.0f64..1.0,
        (-7.0f64..0.0, any::<bool>()).prop_map(|(e, up)| if up { 10f64.powf(e) } else { -(10f64.powf(e)) }),
    ]
}

/// The unit direction at cosine `cos` to the unit `normal`, turned toward `toward`.
fn at_cosine(normal: DVec3, toward: DVec3, cos: f64) -> Vec3 {
    let tangent = (toward - toward.dot(normal) * normal).normalize_or(normal.any_orthonormal_vector());
    (cos * normal + (1.0 - cos * cos).sqrt() * tangent).as_vec3()
}

/// A triangle with f32 vertices and the radius of the circle they were placed on.
#[derive(Clone, Debug)]
struct Tri {
    v: [Vec3; 3],
    radius: f64,
}

impl Tri {
    /// The unit normal of the f32 vertices (in f64), on the side the winding gives.
    fn normal(&self) -> DVec3 {
        let [a, b, c] = self.v.map(d);
        (b - a).cross(c - a).normalize()
    }

    /// The point with barycentrics `w`, in f64.
    fn at(&self, w: [f64; 3]) -> DVec3 {
        w[0] * d(self.v[0]) + w[1] * d(self.v[1]) + w[2] * d(self.v[2])
    }

    fn max_coordinate(&self) -> f64 {
        self.v.iter().map(|v| v.abs().max_element() as f64).fold(0.0, f64::max)
    }

    fn accel(&self) -> Accel {
        Accel::build(vec![Mesh::new(self.v.to_vec(), vec![[0, 1, 2]]).expect("three vertices")], BvhQuality::Fast)
    }
}

prop_compose! {
    /// A well-shaped triangle: radius 1e-4 to 1e4, centred 0.1 to 1000 radii from the
    /// origin (at most 1e6), its vertices 120 ± 60 degrees apart on the circle.
    fn triangle()(size in -4.0f64..4.0)(
        size in Just(size),
        distance in (size - 1.0)..(size + 3.0).min(6.0),
        center_dir in unit_vector(),
        normal in unit_vector(),
        spin in 0.0f64..TAU,
        jitter in proptest::array::uniform3(-0.5f64..0.5),
    ) -> Tri {
        let (radius, center) = (10f64.powf(size), center_dir * 10f64.powf(distance));
        let (e1, e2) = normal.any_orthonormal_pair();
        let v = std::array::from_fn(|k| {
            let angle = spin + k as f64 * TAU / 3.0 + jitter[k];
            (center + radius * (angle.cos() * e1 + angle.sin() * e2)).as_vec3()
        });
        Tri { v, radius }
    }
}

/// Barycentrics inside the triangle, each at least 0.003.
fn inside_barycentrics() -> impl Strategy<Value = [f64; 3]> {
    (0.0f64..1.0, 0.0f64..1.0).prop_map(|(s, t)| {
        let (s, t) = if s + t > 1.0 { (1.0 - s, 1.0 - t) } else { (s, t) };
        [1.0 - s - t, s, t].map(|w| 0.003 + 0.991 * w)
    })
}

/// The exact intersection of the ray `origin + t direction` with the plane of `v`,
/// evaluated in f64: `t` and the crossing point's barycentrics, or `None` for a ray
/// parallel to the plane.
fn reference(v: [Vec3; 3], origin: Vec3, direction: Vec3) -> Option<(f64, [f64; 3])> {
    let [a, b, c] = v.map(d);
    let (b, c) = (b - a, c - a);
    let n = b.cross(c);
    let (o, dir) = (d(origin) - a, d(direction));
    let denom = dir.dot(n);
    if denom == 0.0 {
        return None;
    }
    let t = -o.dot(n) / denom;
    // The crossing x = w1 b + w2 c relative to a: x × c = w1 n and b × x = w2 n.
    let x = o + t * dir;
    let n2 = n.length_squared();
    let (w1, w2) = (x.cross(c).dot(n) / n2, b.cross(x).dot(n) / n2);
    Some((t, [1.0 - w1 - w2, w1, w2]))
}

/// The origin and direction of a ray aimed at `target` from 10^`reach` radii along
/// `side`, as a renderer makes them: both rounded to f32, `direction = target - origin`.
fn aimed(tri: &Tri, target: DVec3, side: DVec3, reach: f64) -> (Vec3, Vec3) {
    let origin = (target + side * tri.radius * 10f64.powf(reach)).as_vec3();
    (origin, target.as_vec3() - origin)
}

/// The hit at barycentrics `w` of a one-triangle scene, found by a ray from `view`'s side.
fn surface_hit(tri: &Tri, w: [f64; 3], view: DVec3, reach: f64) -> Result<(Accel, Hit), TestCaseError> {
    prop_assume!(view.dot(tri.normal()).abs() >= 0.05);
    let accel = tri.accel();
    let (origin, direction) = aimed(tri, tri.at(w), view, reach);
    let hit = accel.closest_hit(&Ray::new(origin, direction));
    prop_assert!(hit.is_some(), "the ray aimed inside missed");
    Ok((accel, hit.unwrap()))
}

fn bits(h: Option<TriangleHit>) -> Option<(u32, [u32; 3])> {
    h.map(|h| (h.t.to_bits(), h.barycentrics.map(f32::to_bits)))
}

/// A planar fan of 3 to 8 triangles around a shared vertex, each ring point 72 ± 29
/// degrees (for 5) from the next, so that the fan covers a neighbourhood of the vertex
/// and of every spoke.
#[derive(Clone, Debug)]
struct Fan {
    center: Vec3,
    ring: Vec<Vec3>,
    normal: DVec3,
    radius: f64,
}

prop_compose! {
    fn fan()(tri in triangle(), k in 3usize..9)(
        tri in Just(tri),
        ring in prop::collection::vec((-0.2f64..0.2, 0.5f64..1.5), k),
    ) -> Fan {
        let (normal, center) = (tri.normal(), tri.at([1.0 / 3.0; 3]));
        let (e1, e2) = normal.any_orthonormal_pair();
        let k = ring.len() as f64;
        let ring = ring.iter().enumerate().map(|(i, (jitter, r))| {
            let angle = (i as f64 + jitter) * TAU / k;
            (center + tri.radius * r * (angle.cos() * e1 + angle.sin() * e2)).as_vec3()
        }).collect();
        Fan { center: center.as_vec3(), ring, normal, radius: tri.radius }
    }
}

impl Fan {
    fn triangles(&self) -> Vec<[Vec3; 3]> {
        let n = self.ring.len();
        (0..n).map(|i| [self.center, self.ring[i], self.ring[(i + 1) % n]]).collect()
    }
}

fn mesh_of(triangles: &[[Vec3; 3]]) -> Mesh {
    let indices = (0..triangles.len() as u32).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
    Mesh::new(triangles.iter().flatten().copied().collect(), indices).expect("indices in range")
}

/// A random triangle soup in a ball around `center`: triangles of 1e-3 to 1 of the ball's
/// radius (1e-3 to 1e5), the ball up to 1e6 from the origin; a third of them share an
/// edge or a vertex with the triangle before, some are exact copies of it; in up to three
/// meshes.
#[derive(Clone, Debug)]
struct Soup {
    meshes: Vec<Mesh>,
    center: DVec3,
    radius: f64,
}

prop_compose! {
    fn soup()(scale in -3.0f64..5.0)(
        scale in Just(scale),
        away in (scale - 1.0)..(scale + 2.0).min(6.0),
        away_dir in unit_vector(),
        parts in prop::collection::vec(
            (unit_vector(), 0.0f64..1.0, unit_vector(), -3.0f64..0.0, 0.0f64..TAU, 0u8..8), 1..40),
    ) -> Soup {
        let (radius, center) = (10f64.powf(scale), away_dir * 10f64.powf(away));
        let mut triangles: Vec<[Vec3; 3]> = Vec::new();
        for (dir, r, normal, size, spin, kind) in parts {
            let (c, s) = (center + dir * radius * r.cbrt(), radius * 10f64.powf(size));
            let (e1, e2) = normal.any_orthonormal_pair();
            let p = |k: f64| {
                let angle = spin + k * TAU / 3.0;
                (c + s * (angle.cos() * e1 + angle.sin() * e2)).as_vec3()
            };
            let fresh = [p(0.0), p(1.0), p(2.0)];
            let triangle = match (kind, triangles.last()) {
                (0..=1, Some(&[a, b, _])) => [b, a, fresh[2]],
                (2, Some(&[a, _, _])) => [a, fresh[1], fresh[2]],
                (3, Some(&last)) => last,
                _ => fresh,
            };
            triangles.push(triangle);
        }
        let meshes = triangles.chunks(triangles.len().div_ceil(3)).map(mesh_of).collect();
        Soup { meshes, center, radius }
    }
}

/// A ray into a soup: from a point of the ball twice the soup's radius, aimed at a vertex,
/// an edge point or an inner point of a triangle, or along a random direction; a quarter
/// of them end short.
type SoupRay = (DVec3, u8, usize, f64, f64, DVec3);

fn soup_rays() -> impl Strategy<Value = Vec<SoupRay>> {
    let ray = (unit_vector(), 0u8..4, 0usize..1000, 0.0f64..1.0, 0.0f64..1.0, unit_vector());
    prop::collection::vec(ray, 8)
}

/// The nearest of the hits of every triangle of every mesh, each tested alone over the
/// ray's whole range: `(mesh, triangle, hit)`.
fn nearest_by_brute_force(meshes: &[Mesh], ray: &Ray) -> Option<(u32, u32, TriangleHit)> {
    let wray = WatertightRay::leaving(ray.origin, ray.direction, ray.surface_normal);
    let mut nearest: Option<(u32, u32, TriangleHit)> = None;
    for (m, mesh) in meshes.iter().enumerate() {
        for k in 0..mesh.n_triangles() {
            let [a, b, c] = mesh.triangle(k);
            if let Some(h) = wray.intersect(a, b, c, 0.0, ray.t_max)
                && nearest.is_none_or(|(_, _, near)| h.t < near.t)
            {
                nearest = Some((m as u32, k as u32, h));
            }
        }
    }
    nearest
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// A ray aimed at the point with barycentrics `w` (at least 0.01 from every edge,
    /// inside or out) hits exactly when the point is inside, at the `t` and barycentrics
    /// of the exact crossing. The error comes from the f32 vertices taken relative to the
    /// origin (half an ulp of `|v| + |o|`, `|o| <= |v| + |d|`) carried through a few
    /// products: the point the barycentrics give is within 32 EPS (|d| + max |v|) of the
    /// exact crossing (measured 10.0), and `t` (1 at the target) within
    /// 32 EPS (1 + max |v| / |d|) (measured 9.3).
    #[test]
    fn a_ray_aimed_at_chosen_barycentrics_hits_there_and_only_inside(
        tri in triangle(), w1 in -0.25f64..1.0, w2 in -0.25f64..1.0, side in unit_vector(), reach in -1.0f64..2.5,
    ) {
        let w = [1.0 - w1 - w2, w1, w2];
        prop_assume!(w.iter().all(|w| w.abs() >= 0.01));
        prop_assume!(side.dot(tri.normal()).abs() >= 0.05);
        let (origin, direction) = aimed(&tri, tri.at(w), side, reach);
        let (t_ref, w_ref) = reference(tri.v, origin, direction).expect("not parallel");
        // Rounding the target and the origin to f32 moves the crossing far less than 0.01.
        prop_assert!(w_ref.iter().zip(w).all(|(r, w)| (r - w).abs() < 1e-3), "{w_ref:?} against {w:?}");
        let [a, b, c] = tri.v;
        let hit = WatertightRay::new(origin, direction).intersect(a, b, c, 0.0, f32::INFINITY);
        prop_assert_eq!(hit.is_some(), w.iter().all(|&w| w > 0.0), "{:?} at {:?}", hit, w);
        if let Some(hit) = hit {
            let (length, max_v) = (d(direction).length(), tri.max_coordinate());
            let exact = d(origin) + t_ref * d(direction);
            let error = (tri.at(hit.barycentrics.map(f64::from)) - exact).length();
            prop_assert!(error <= 32.0 * EPS * (length + max_v), "point {} off", error);
            let t_error = (hit.t as f64 - t_ref).abs();
            prop_assert!(t_error <= 32.0 * EPS * (1.0 + max_v / length), "t {} against {}", hit.t, t_ref);
        }
    }

    /// Scaling the triangle and the origin by 2^k and the direction by 2^j is exact in
    /// f32, and so is shifting everything by whole steps of a grid the coordinates lie on:
    /// the test answers the same to the bit, `t` times 2^(k - j) (no tolerance: every
    /// step of the test scales exactly or cancels the shift). Points anywhere, near the
    /// edges too.
    #[test]
    fn scaling_by_powers_of_two_and_shifting_by_grid_steps_change_nothing(
        tri in triangle(), w1 in -0.25f64..1.0, w2 in -0.25f64..1.0, side in unit_vector(), reach in -1.0f64..2.5,
        k in -8i32..20, j in -20i32..20, shift in proptest::array::uniform3(-(1i32 << 22)..(1 << 22)),
    ) {
        // A grid of 2^e with every coordinate below 2^20 steps: a shift by up to 2^22
        // steps stays below 2^23 of them, exact in f32.
        let w = [1.0 - w1 - w2, w1, w2];
        let (origin, _) = aimed(&tri, tri.at(w), side, reach);
        let largest = tri.v.iter().chain([&origin]).map(|v| v.abs().max_element()).fold(0.0f32, f32::max);
        let step = 2f32.powi(largest.log2().ceil() as i32 - 20);
        let snap = |v: Vec3| (v / step).round() * step;
        let (v, origin) = (tri.v.map(snap), snap(origin));
        let direction = snap(tri.at(w).as_vec3()) - origin;
        prop_assume!(direction != Vec3::ZERO);
        let base = WatertightRay::new(origin, direction).intersect(v[0], v[1], v[2], 0.0, f32::INFINITY);

        let t = Vec3::from_array(shift.map(|s| s as f32 * step));
        let shifted =
            WatertightRay::new(origin + t, direction).intersect(v[0] + t, v[1] + t, v[2] + t, 0.0, f32::INFINITY);
        prop_assert_eq!(bits(shifted), bits(base), "shifted by {}", t);

        let (sk, sj) = (2f32.powi(k), 2f32.powi(j));
        let scaled = WatertightRay::new(origin * sk, direction * sj)
            .intersect(v[0] * sk, v[1] * sk, v[2] * sk, 0.0, f32::INFINITY);
        let want = base.map(|h| TriangleHit { t: h.t * 2f32.powi(k - j), ..h });
        prop_assert_eq!(bits(scaled), bits(want), "scaled by 2^{}, the direction by 2^{}", k, j);
    }

    /// A hit's geometric normal is unit length within 4 EPS (measured 1.5), perpendicular
    /// to the three edges within 4 EPS of the cosine (measured 1.4), on the winding's side;
    /// and the hit point lies within its error bound of the exact plane: its distance is at
    /// most `|n| · point_error` (measured 0.54 of it), the premise of the origin offset.
    #[test]
    fn hits_have_a_unit_normal_across_the_edges_and_a_point_within_its_bound_of_the_plane(
        tri in triangle(), w in inside_barycentrics(), view in unit_vector(), reach in -1.0f64..2.5,
    ) {
        let (_, hit) = surface_hit(&tri, w, view, reach)?;
        let (n, exact) = (d(hit.geometric_normal), tri.normal());
        prop_assert!((n.length() - 1.0).abs() <= 4.0 * EPS, "|n| = {}", n.length());
        for k in 0..3 {
            let edge = d(tri.v[(k + 1) % 3]) - d(tri.v[k]);
            prop_assert!(n.dot(edge).abs() <= 4.0 * EPS * edge.length(), "edge {}: {}", k, n.dot(edge.normalize()));
        }
        prop_assert!(n.dot(exact) > 0.0);
        let distance = (d(hit.point) - d(tri.v[0])).dot(exact).abs();
        let bound = exact.abs().dot(d(hit.point_error));
        prop_assert!(distance <= bound, "{} off the plane, error {}", distance, hit.point_error);
    }

    /// A ray spawned from a hit ([`Hit::spawn_point`], with the normal on either side)
    /// starts strictly on the side of the exact plane its direction points to, for
    /// directions at least 1e-5 off the plane in cosine (measured: the side is wrong only
    /// below 1.2e-6, where the f32 normal's own rounding decides); it never hits its own
    /// triangle, at any angle down to 1e-7 (neither through the tree nor as a ray of
    /// unknown origin); and a shadow ray to a target 1e-3 to 1e3 radii away whose f32
    /// value lies on that side too is not blocked by it, at least 1e-3 off the plane
    /// (measured: blocked only below 1.4e-4, where the test's error in `t` reaches the
    /// end of the segment).
    #[test]
    fn spawned_rays_start_on_their_side_and_never_find_their_own_triangle(
        tri in triangle(), w in inside_barycentrics(), view in unit_vector(), reach in -1.0f64..2.5,
        flip in any::<bool>(), toward in unit_vector(), cos in cosine(), far in -3.0f64..3.0,
    ) {
        let (accel, hit) = surface_hit(&tri, w, view, reach)?;
        let normal = if flip { -hit.geometric_normal } else { hit.geometric_normal };
        let direction = at_cosine(d(normal), toward, cos);
        let from = hit.spawn_point(normal);
        let ray = from.spawn_ray(direction);
        let exact = tri.normal();
        let side = (d(ray.origin) - d(tri.v[0])).dot(exact);
        if cos.abs() >= 1e-5 {
            prop_assert!(side * d(direction).dot(exact) > 0.0, "origin {} on the wrong side ({})", ray.origin, side);
        }
        prop_assert!(accel.closest_hit(&ray).is_none(), "{:?} re-hit its triangle", ray);
        prop_assert!(accel.closest_hit(&Ray::new(ray.origin, ray.direction)).is_none());
        // The target rounded to f32 may land across the plane: then the segment crosses it.
        let target = (d(hit.point) + d(direction) * tri.radius * 10f64.powf(far)).as_vec3();
        if cos.abs() >= 1e-3 && (d(target) - d(tri.v[0])).dot(exact) * side > 0.0 {
            let shadow = from.spawn_ray_to(direction, target);
            prop_assert!(!accel.is_occluded(&shadow), "{:?} blocked by its own triangle", shadow);
        }
    }

    /// Watertightness where several triangles meet: a ray aimed at the shared vertex of a
    /// planar fan, or at a point of one of its spokes (computed in f32 as a renderer would,
    /// `a + (b - a) f`), from 0.1 to 1000 radii away at least 0.05 off the plane in
    /// cosine, hits at least one of the triangles (measured: 5e5 of 5e5, 8% of them more
    /// than one).
    #[test]
    fn rays_at_a_fans_shared_vertex_and_spokes_hit_one_of_its_triangles(
        fan in fan(), spoke in 0usize..100, f in 0.05f64..0.95, side in unit_vector(), reach in -1.0f64..3.0,
    ) {
        prop_assume!(side.dot(fan.normal).abs() >= 0.05);
        let target = match spoke % (fan.ring.len() + 1) {
            0 => fan.center,
            i => fan.center + (fan.ring[i - 1] - fan.center) * f as f32,
        };
        let origin = (d(target) + side * fan.radius * 10f64.powf(reach)).as_vec3();
        let ray = WatertightRay::new(origin, target - origin);
        let hits =
            fan.triangles().iter().filter(|[a, b, c]| ray.intersect(*a, *b, *c, 0.0, f32::INFINITY).is_some()).count();
        prop_assert!(hits > 0, "the ray from {} at {} fell through", origin, target);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// whitted's two wide trees and obvhs's binary tree find a hit exactly when one of the
    /// soup's triangles, tested alone, is hit; the triangle they report is hit at the `t`
    /// and barycentrics they report; that `t` is the nearest or at most 4 ulps beyond it
    /// (measured 2: the test compares `t` with the range scaled by the determinant, so a
    /// triangle whose `t` is an ulp below the nearest kept may be rejected); and the
    /// occlusion query agrees. Primary rays and rays leaving their hit, at shared edges
    /// and vertices and exact copies too. (The compressed tree is left out: its quantized
    /// boxes lose hits, as `BvhKind::CwBvh` says; measured, of rays leaving a surface
    /// next to a vertex with `t` near 1e-7.)
    #[test]
    fn every_tree_finds_the_nearest_hit_of_a_random_soup(soup in soup(), rays in soup_rays()) {
        let trees: Vec<Accel> = [BvhKind::Bvh2, BvhKind::Wide4, BvhKind::Wide8]
            .into_iter()
            .map(|kind| Accel::build_with(soup.meshes.clone(), kind, BvhQuality::Medium))
            .collect();
        let triangles: Vec<[Vec3; 3]> =
            soup.meshes.iter().flat_map(|m| (0..m.n_triangles()).map(|k| m.triangle(k))).collect();
        for (from, aim, pick, f, short, dir) in rays {
            let origin = (soup.center + from * 2.0 * soup.radius).as_vec3();
            let [a, b, c] = triangles[pick % triangles.len()];
            let target = match aim {
                0 => a,
                1 => a + (b - a) * f as f32,
                2 => (0.5 * (1.0 - f) * (d(a) + d(b)) + f * d(c)).as_vec3(),
                _ => origin + dir.as_vec3(),
            };
            prop_assume!(target != origin);
            let mut ray = Ray::new(origin, target - origin);
            if short < 0.25 {
                ray.t_max = (4.0 * short) as f32;
            }
            let mut queries = vec![ray];
            // And a ray leaving the hit to either side.
            if let Some((mesh, triangle, h)) = nearest_by_brute_force(&soup.meshes, &ray) {
                let hit = trees[0].hit_at(mesh, triangle, h.t, h.barycentrics);
                let n = hit.geometric_normal * d(hit.geometric_normal).dot(dir).signum() as f32;
                queries.push(hit.spawn_point(n).spawn_ray(dir.as_vec3()));
            }
            for ray in queries {
                let nearest = nearest_by_brute_force(&soup.meshes, &ray);
                for tree in &trees {
                    let kind = tree.stats().kind;
                    let got = tree.closest_hit(&ray);
                    prop_assert_eq!(got.is_some(), nearest.is_some(), "{:?}: {:?} against {:?}", kind, got, nearest);
                    prop_assert_eq!(tree.is_occluded(&ray), nearest.is_some(), "{:?}", kind);
                    let (Some(got), Some((_, _, near))) = (got, nearest) else { continue };
                    let ulps = got.t.to_bits() as i64 - near.t.to_bits() as i64;
                    prop_assert!((0..=4).contains(&ulps), "{:?}: t {} against the nearest {}", kind, got.t, near.t);
                    let [a, b, c] = soup.meshes[got.mesh as usize].triangle(got.triangle as usize);
                    let again = WatertightRay::leaving(ray.origin, ray.direction, ray.surface_normal)
                        .intersect(a, b, c, 0.0, ray.t_max);
                    let reported = TriangleHit { t: got.t, barycentrics: got.barycentrics };
                    prop_assert_eq!(bits(again), bits(Some(reported)), "{:?}", kind);
                }
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// A light strictly behind the facet a point lies on, the line to it crossing the
    /// facet (exactly, at least 1e-4 inside every edge), is blocked by the rule the
    /// renderer's shadow rays follow (`ShadowRays::light_share` in
    /// crates/render/src/integrator.rs): either the line from the point crosses its own
    /// triangle ([`Accel::crosses_own_triangle`]), or the shadow ray started on the
    /// viewer's side (`SpawnPoint::spawn_ray_to` with the viewer's normal, as
    /// `spawn_ray_from_side` says: "so that it meets the surface it has to pass") is
    /// occluded. Here the point is the hit point itself, as the renderer uses it on meshes
    /// without vertex normals (a flat wall with a normal map lit from behind).
    #[test]
    #[ignore = "bug: a light behind a facet leaks through it in about one case in five (188537 of 884456): \
                crosses_own_triangle is false when the hit point rounds to the light's side of the plane (t < 0), \
                and the shadow ray from the viewer's side rejects its own triangle as a self-hit (t within delta_t)"]
    fn a_light_behind_a_facet_is_blocked_by_it(
        tri in triangle(), w in inside_barycentrics(), view in unit_vector(), reach in -1.0f64..2.5,
        toward in unit_vector(), cos in 1e-3f64..1.0, far in -2.0f64..3.0,
    ) {
        let (accel, hit) = surface_hit(&tri, w, view, reach)?;
        let normal = if d(hit.geometric_normal).dot(view) > 0.0 { hit.geometric_normal } else { -hit.geometric_normal };
        let light = (d(hit.point) + d(at_cosine(d(normal), toward, -cos)) * tri.radius * 10f64.powf(far)).as_vec3();
        let ray = hit.spawn_point(normal).spawn_ray_to(normal, light);
        let crossing = reference(tri.v, ray.origin, ray.direction);
        prop_assume!(crossing.is_some_and(|(t, w)| t > 0.0 && t < ray.t_max as f64 && w.iter().all(|&w| w > 1e-4)));
        let crosses = accel.crosses_own_triangle(&hit, hit.point, light - hit.point);
        let blocked = accel.is_occluded(&ray);
        prop_assert!(crosses || blocked, "light {} behind hit {:?} leaks", light, hit);
    }
}

/// The smallest case of `a_light_behind_a_facet_is_blocked_by_it`: the triangle through
/// the three unit points, seen from (2, 2, 2), lit from straight behind (one unit along
/// its normal on the far side). 284 of the 741 points of a 1/40 barycentric grid leak.
#[test]
#[ignore = "bug: a light straight behind a facet leaks through it (crosses_own_triangle false, shadow ray self-hit)"]
fn a_light_straight_behind_the_unit_triangle_is_blocked_by_it() {
    let accel =
        Accel::build(vec![Mesh::new(vec![Vec3::X, Vec3::Y, Vec3::Z], vec![[0, 1, 2]]).unwrap()], BvhQuality::Fast);
    let target = Vec3::new(0.95, 0.025, 0.025);
    let hit = accel.closest_hit(&Ray::new(Vec3::splat(2.0), target - 2.0)).expect("the triangle is hit");
    let light = hit.point - Vec3::ONE;
    // Rounding put the hit point on the light's side of the plane.
    assert!((d(hit.point) - DVec3::X).dot(DVec3::ONE) < 0.0);
    let crosses = accel.crosses_own_triangle(&hit, hit.point, light - hit.point);
    let blocked = accel.is_occluded(&hit.spawn_point(hit.geometric_normal).spawn_ray_to(hit.geometric_normal, light));
    assert!(crosses || blocked, "the light at {light} behind {} leaks through", hit.point);
}

/// A ray aimed exactly at the shared vertex of a planar fan of eight triangles, from 316
/// fan radii away: the triangle test alone gives a hit (the exact ray crosses triangle 3;
/// rounding credits triangle 2 instead), but whitted's two wide trees and obvhs's binary
/// tree lose it (the compressed one finds it). Triangle 2's box, padded by 8 ulps of its
/// coordinates (8.5e-8), holds the exact crossing, but the trees' slab tests, whose
/// rounding is of the order of EPS times the origin's distance (1.8e-6 here), cull it:
/// the tree over triangle 2 alone misses the ray its triangle test hits. Found by
/// `rays_at_a_fans_shared_vertex_and_spokes_hit_one_of_its_triangles` run through the
/// tree: 2 of 33828 rays at fan vertices (0 of 166172 at spokes), 11 of 50000 from 100
/// to 1000 radii, 32 of 50000 from 1000 to 10000.
#[test]
#[ignore = "bug: a ray through a fan's shared vertex from afar slips through the BVH (slab test not conservative)"]
fn a_ray_at_a_fans_vertex_from_afar_does_not_slip_through_the_tree() {
    let center = Vec3::new(-0.07053687, -0.089132585, -0.0049741813);
    let ring = [
        Vec3::new(-0.06092525, -0.07158553, 0.03556306),
        Vec3::new(-0.04702899, -0.04230288, 0.012816244),
        Vec3::new(-0.049433883, -0.04516926, -0.029007902),
        Vec3::new(-0.06315966, -0.07146145, -0.061237972),
        Vec3::new(-0.078900434, -0.10440118, -0.040247727),
        Vec3::new(-0.08049264, -0.10896533, -0.012508565),
        Vec3::new(-0.0796336, -0.10808358, 0.005385888),
        Vec3::new(-0.07344583, -0.096100606, 0.017211553),
    ];
    let triangles: Vec<[Vec3; 3]> = (0..8).map(|i| [center, ring[i], ring[(i + 1) % 8]]).collect();
    let origin = Vec3::new(-11.943874, 5.6011977, -7.100506);
    let ray = Ray::new(origin, center - origin);
    let wray = WatertightRay::new(ray.origin, ray.direction);
    assert!(triangles.iter().any(|[a, b, c]| wray.intersect(*a, *b, *c, 0.0, f32::INFINITY).is_some()));
    for kind in [BvhKind::Bvh2, BvhKind::Wide4, BvhKind::Wide8] {
        let accel = Accel::build_with(vec![mesh_of(&triangles)], kind, BvhQuality::Medium);
        assert!(accel.closest_hit(&ray).is_some(), "{kind:?} lost the hit");
    }
}

/// A triangle 2e-4 across at the origin, seen from 100 away at 60 degrees (a 0.2 mm facet
/// of a finely tessellated model from 100 m), is missed: the hit at t = 1 is rejected as
/// too close to tell from rounding: pbrt-v4's bound on the error of t, relative to t,
/// grows as about 6 gamma(5) D / (L cos) with the distance D, the size L and the cosine, 1.8
/// here; a camera ray, leaving no surface, drops the hit as a self-hit all the same. Head
/// on (0.9) it is hit, and so is a triangle 2e-3 across at any of these angles.
/// (pbrt-v4's test rejects such hits as well.)
#[test]
#[ignore = "bug: hits farther than about 1e5 to 1e6 triangle sizes are rejected as self-hits, also for camera rays"]
fn a_tiny_triangle_seen_from_afar_is_hit() {
    let size = 1e-4;
    let triangle = [Vec3::new(-size, -size, 0.0), Vec3::new(size, -size, 0.0), Vec3::new(0.0, size, 0.0)];
    let accel = Accel::build(vec![mesh_of(&[triangle])], BvhQuality::Medium);
    let (cos, sin) = (0.5f32, 0.75f32.sqrt());
    let target = Vec3::new(0.1 * size, 0.0, 0.0);
    let origin = target + Vec3::new(100.0 * sin, 0.0, 100.0 * cos);
    assert!(accel.closest_hit(&Ray::new(origin, target - origin)).is_some(), "the triangle was missed");
}
