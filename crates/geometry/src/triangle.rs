//! The watertight ray/triangle test of Woop, Benthin and Wald, "Watertight Ray/Triangle
//! Intersection", JCGT 2(1), 2013.
//!
//! The ray is transformed so that it runs along +z from the origin; the triangle's
//! vertices are sheared into that frame and the 2D edge functions decide the hit. Edge
//! functions that come out exactly zero are recomputed in f64, so a ray through a shared
//! edge or vertex is claimed by at least one of the adjacent triangles: no ray slips
//! through a closed mesh.

use glam::Vec3;

use crate::offset::gamma;

/// Per-ray constants of the watertight test, computed once per ray.
///
/// The test runs on the unit direction, whatever the caller's length: the error bound
/// on t (pbrt-v4's) adds sheared x/y coordinates to scaled z coordinates and is only
/// right when the direction has unit length. `t` goes in and out in the caller's
/// parametrization.
#[derive(Clone, Copy, Debug)]
pub struct WatertightRay {
    origin: Vec3,
    /// Length of the caller's direction.
    length: f32,
    /// See [`crate::Ray::surface_normal`].
    surface_normal: Vec3,
    /// Axis permutation: `kz` is the dominant axis of the direction.
    kx: usize,
    ky: usize,
    kz: usize,
    /// Shear constants.
    sx: f32,
    sy: f32,
    sz: f32,
}

/// A ray/triangle intersection: the ray parameter and the barycentric weights of the
/// three vertices (`b[0]` for `v0`, and so on; they sum to 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleHit {
    pub t: f32,
    pub barycentrics: [f32; 3],
}

impl WatertightRay {
    /// # Panics
    /// In debug builds, when the direction is zero or not finite.
    pub fn new(origin: Vec3, direction: Vec3) -> Self {
        debug_assert!(direction.is_finite() && direction != Vec3::ZERO);
        let length = direction.length();
        let direction = direction / length;
        let abs = direction.abs();
        let kz = if abs.x > abs.y {
            if abs.x > abs.z { 0 } else { 2 }
        } else if abs.y > abs.z {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        // Keep the winding: swap when the dominant component is negative.
        if direction[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        Self {
            origin,
            length,
            surface_normal: Vec3::ZERO,
            kx,
            ky,
            kz,
            sx: direction[kx] / direction[kz],
            sy: direction[ky] / direction[kz],
            sz: 1.0 / direction[kz],
        }
    }

    /// The test for a ray leaving a surface with unit geometric normal `normal`.
    pub fn leaving(origin: Vec3, direction: Vec3, normal: Vec3) -> Self {
        Self { surface_normal: normal, ..Self::new(origin, direction) }
    }

    /// Intersects the triangle `(v0, v1, v2)`, both faces, for `t` in `(t_min, t_max)`.
    #[inline]
    pub fn intersect(&self, v0: Vec3, v1: Vec3, v2: Vec3, t_min: f32, t_max: f32) -> Option<TriangleHit> {
        self.intersect_counted(v0, v1, v2, t_min, t_max, &mut 0)
    }

    /// [`intersect`](Self::intersect), adding one to `too_close` for a hit rejected
    /// because its `t` was not conservatively above zero (a self-hit avoided).
    #[inline]
    pub fn intersect_counted(
        &self,
        v0: Vec3,
        v1: Vec3,
        v2: Vec3,
        t_min: f32,
        t_max: f32,
        too_close: &mut u32,
    ) -> Option<TriangleHit> {
        let (t_min, t_max) = (t_min * self.length, t_max * self.length);
        let (kx, ky, kz) = (self.kx, self.ky, self.kz);
        let a = v0 - self.origin;
        let b = v1 - self.origin;
        let c = v2 - self.origin;
        let ax = a[kx] - self.sx * a[kz];
        let ay = a[ky] - self.sy * a[kz];
        let bx = b[kx] - self.sx * b[kz];
        let by = b[ky] - self.sy * b[kz];
        let cx = c[kx] - self.sx * c[kz];
        let cy = c[ky] - self.sy * c[kz];

        let mut u = cx * by - cy * bx;
        let mut v = ax * cy - ay * cx;
        let mut w = bx * ay - by * ax;
        // Exactly zero: the ray passes through an edge; decide it in double precision.
        if u == 0.0 || v == 0.0 || w == 0.0 {
            let (ax, ay, bx, by, cx, cy) = (ax as f64, ay as f64, bx as f64, by as f64, cx as f64, cy as f64);
            u = (cx * by - cy * bx) as f32;
            v = (ax * cy - ay * cx) as f32;
            w = (bx * ay - by * ax) as f32;
        }
        if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
            return None;
        }
        let det = u + v + w;
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let az = self.sz * a[kz];
        let bz = self.sz * b[kz];
        let cz = self.sz * c[kz];
        let t_scaled = u * az + v * bz + w * cz;
        // Compare without dividing: flip signs so that det is positive.
        let (t_scaled, det_abs) = if det < 0.0 { (-t_scaled, -det) } else { (t_scaled, det) };
        if t_scaled <= t_min * det_abs || t_scaled >= t_max * det_abs {
            return None;
        }
        let inv_det = 1.0 / det;
        let t = t_scaled / det_abs;
        if !t.is_finite() {
            return None;
        }
        // Reject hits whose t is not conservatively above zero: a ray leaving a surface
        // must not find the surface (or a coplanar neighbour) again through rounding.
        // The bound is pbrt-v4's (section 6.8.7) on the sheared coordinates.
        let max_zt = az.abs().max(bz.abs()).max(cz.abs());
        let max_xt = ax.abs().max(bx.abs()).max(cx.abs());
        let max_yt = ay.abs().max(by.abs()).max(cy.abs());
        let delta_z = gamma(3) * max_zt;
        let delta_x = gamma(5) * (max_xt + max_zt);
        let delta_y = gamma(5) * (max_yt + max_zt);
        let delta_e = 2.0 * (gamma(2) * max_xt * max_yt + delta_y * max_xt + delta_x * max_yt);
        let max_e = u.abs().max(v.abs()).max(w.abs());
        let delta_t = 3.0 * (gamma(3) * max_e * max_zt + delta_e * max_zt + delta_z * max_e) * inv_det.abs();
        if t <= delta_t {
            // Too close to tell from rounding: a self-hit when the triangle lies along
            // the surface the ray leaves (or that surface is unknown); a real hit on a
            // triangle across it, such as the other wall at a corner.
            let normal = (v1 - v0).cross(v2 - v0);
            let across =
                self.surface_normal != Vec3::ZERO && normal.dot(self.surface_normal).abs() < 0.99 * normal.length();
            if !across {
                *too_close += 1;
                return None;
            }
        }
        Some(TriangleHit { t: t / self.length, barycentrics: [u * inv_det, v * inv_det, w * inv_det] })
    }
}

/// Four triangles laid out structure-of-arrays, `v[vertex][axis][lane]`, for
/// [`WatertightRay::intersect4`]; `ids` names each lane's triangle for the caller
/// ([`NO_TRIANGLE`] for an unused lane, whose vertices repeat lane 0's).
#[derive(Clone, Copy, Debug)]
#[repr(C, align(16))]
pub(crate) struct Tri4 {
    v: [[[f32; 4]; 3]; 3],
    pub ids: [u32; 4],
}

/// The id of an unused lane of a [`Tri4`].
pub(crate) const NO_TRIANGLE: u32 = u32::MAX;

impl Tri4 {
    /// Packs up to four `(id, vertices)`.
    pub(crate) fn pack(triangles: &[(u32, [Vec3; 3])]) -> Self {
        assert!(!triangles.is_empty() && triangles.len() <= 4);
        let mut packet = Tri4 { v: [[[0.0; 4]; 3]; 3], ids: [NO_TRIANGLE; 4] };
        for lane in 0..4 {
            let (id, vertices) = triangles.get(lane).copied().unwrap_or((NO_TRIANGLE, triangles[0].1));
            packet.ids[lane] = id;
            for (k, vertex) in vertices.iter().enumerate() {
                for axis in 0..3 {
                    packet.v[k][axis][lane] = vertex[axis];
                }
            }
        }
        packet
    }

    /// The vertices of lane `lane`.
    pub(crate) fn vertices(&self, lane: usize) -> [Vec3; 3] {
        std::array::from_fn(|k| Vec3::new(self.v[k][0][lane], self.v[k][1][lane], self.v[k][2][lane]))
    }
}

impl WatertightRay {
    /// The nearest hit among the packet's triangles for `t` in `(t_min, t_max)`, as
    /// `(lane, hit)`: what [`intersect_counted`](Self::intersect_counted) on each lane in
    /// turn finds, keeping a hit only when it is strictly nearer than the one kept (so a
    /// tie keeps the lower lane). The four tests run at once in SSE with the scalar
    /// test's operations in its order, so every value is the scalar one to the bit; a
    /// packet in which a lane needs the scalar test's rarer branches (an edge function
    /// exactly zero, or a hit too close to tell from rounding) is handed to it lane by
    /// lane.
    #[inline]
    pub(crate) fn intersect4(
        &self,
        packet: &Tri4,
        t_min: f32,
        t_max: f32,
        too_close: &mut u32,
    ) -> Option<(usize, TriangleHit)> {
        #[cfg(target_arch = "x86_64")]
        {
            // SAFETY: SSE2 is part of x86-64; the loads read 16-byte-aligned rows.
            match unsafe { self.intersect4_sse(packet, t_min, t_max) } {
                Sse::Done(found) => found,
                Sse::Scalar => self.intersect4_scalar(packet, t_min, t_max, too_close),
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            self.intersect4_scalar(packet, t_min, t_max, too_close)
        }
    }

    /// [`intersect4`](Self::intersect4) lane by lane through the scalar test.
    pub(crate) fn intersect4_scalar(
        &self,
        packet: &Tri4,
        t_min: f32,
        mut t_max: f32,
        too_close: &mut u32,
    ) -> Option<(usize, TriangleHit)> {
        let mut found = None;
        for lane in 0..4 {
            if packet.ids[lane] == NO_TRIANGLE {
                break;
            }
            let [a, b, c] = packet.vertices(lane);
            if let Some(h) = self.intersect_counted(a, b, c, t_min, t_max, too_close)
                && h.t < t_max
            {
                t_max = h.t;
                found = Some((lane, h));
            }
        }
        found
    }

    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn intersect4_sse(&self, packet: &Tri4, t_min: f32, t_max: f32) -> Sse {
        use std::arch::x86_64::*;
        // SAFETY (whole body): SSE2 is always present on x86-64; `packet` is 16-byte
        // aligned and its rows are [f32; 4].
        unsafe {
            let (kx, ky, kz) = (self.kx, self.ky, self.kz);
            let load = |k: usize, axis: usize| _mm_load_ps(packet.v[k][axis].as_ptr());
            let (ox, oy, oz) =
                (_mm_set1_ps(self.origin[kx]), _mm_set1_ps(self.origin[ky]), _mm_set1_ps(self.origin[kz]));
            let (sx, sy, sz) = (_mm_set1_ps(self.sx), _mm_set1_ps(self.sy), _mm_set1_ps(self.sz));
            // Vertex k relative to the origin, sheared: (x, y, z before scaling).
            let shear = |k: usize| {
                let x = _mm_sub_ps(load(k, kx), ox);
                let y = _mm_sub_ps(load(k, ky), oy);
                let z = _mm_sub_ps(load(k, kz), oz);
                (_mm_sub_ps(x, _mm_mul_ps(sx, z)), _mm_sub_ps(y, _mm_mul_ps(sy, z)), z)
            };
            let (ax, ay, az0) = shear(0);
            let (bx, by, bz0) = shear(1);
            let (cx, cy, cz0) = shear(2);
            let u = _mm_sub_ps(_mm_mul_ps(cx, by), _mm_mul_ps(cy, bx));
            let v = _mm_sub_ps(_mm_mul_ps(ax, cy), _mm_mul_ps(ay, cx));
            let w = _mm_sub_ps(_mm_mul_ps(bx, ay), _mm_mul_ps(by, ax));
            let zero = _mm_setzero_ps();
            let used = _mm_castsi128_ps(_mm_cmpeq_epi32(
                _mm_loadu_si128(packet.ids.as_ptr().cast()),
                _mm_set1_epi32(NO_TRIANGLE as i32),
            ));
            let used = _mm_andnot_ps(used, _mm_castsi128_ps(_mm_set1_epi32(-1)));
            let on_edge = _mm_or_ps(_mm_or_ps(_mm_cmpeq_ps(u, zero), _mm_cmpeq_ps(v, zero)), _mm_cmpeq_ps(w, zero));
            if _mm_movemask_ps(_mm_and_ps(on_edge, used)) != 0 {
                return Sse::Scalar;
            }
            let negative = _mm_or_ps(_mm_or_ps(_mm_cmplt_ps(u, zero), _mm_cmplt_ps(v, zero)), _mm_cmplt_ps(w, zero));
            let positive = _mm_or_ps(_mm_or_ps(_mm_cmpgt_ps(u, zero), _mm_cmpgt_ps(v, zero)), _mm_cmpgt_ps(w, zero));
            let mut ok = _mm_andnot_ps(_mm_and_ps(negative, positive), used);
            let det = _mm_add_ps(_mm_add_ps(u, v), w);
            let sign = _mm_and_ps(det, _mm_set1_ps(-0.0));
            let det_abs = _mm_xor_ps(det, sign);
            let infinity = _mm_set1_ps(f32::INFINITY);
            // det != 0 and finite (a NaN fails both comparisons).
            ok = _mm_and_ps(ok, _mm_and_ps(_mm_cmpgt_ps(det_abs, zero), _mm_cmplt_ps(det_abs, infinity)));
            if _mm_movemask_ps(ok) == 0 {
                return Sse::Done(None);
            }
            let az = _mm_mul_ps(sz, az0);
            let bz = _mm_mul_ps(sz, bz0);
            let cz = _mm_mul_ps(sz, cz0);
            let t_scaled = _mm_add_ps(_mm_add_ps(_mm_mul_ps(u, az), _mm_mul_ps(v, bz)), _mm_mul_ps(w, cz));
            let t_scaled = _mm_xor_ps(t_scaled, sign);
            let lo = _mm_mul_ps(_mm_set1_ps(t_min * self.length), det_abs);
            let hi = _mm_mul_ps(_mm_set1_ps(t_max * self.length), det_abs);
            ok = _mm_and_ps(ok, _mm_and_ps(_mm_cmpgt_ps(t_scaled, lo), _mm_cmplt_ps(t_scaled, hi)));
            if _mm_movemask_ps(ok) == 0 {
                return Sse::Done(None);
            }
            let inv_det = _mm_div_ps(_mm_set1_ps(1.0), det);
            let t = _mm_div_ps(t_scaled, det_abs);
            ok = _mm_and_ps(ok, _mm_cmplt_ps(_mm_andnot_ps(_mm_set1_ps(-0.0), t), infinity));
            // pbrt-v4's bound on t, as in the scalar test.
            let abs = |x: __m128| _mm_andnot_ps(_mm_set1_ps(-0.0), x);
            let max3 = |a: __m128, b: __m128, c: __m128| _mm_max_ps(_mm_max_ps(abs(a), abs(b)), abs(c));
            let max_zt = max3(az, bz, cz);
            let max_xt = max3(ax, bx, cx);
            let max_yt = max3(ay, by, cy);
            let g = |n: u32| _mm_set1_ps(gamma(n));
            let delta_z = _mm_mul_ps(g(3), max_zt);
            let delta_x = _mm_mul_ps(g(5), _mm_add_ps(max_xt, max_zt));
            let delta_y = _mm_mul_ps(g(5), _mm_add_ps(max_yt, max_zt));
            let delta_e = _mm_mul_ps(
                _mm_set1_ps(2.0),
                _mm_add_ps(
                    _mm_add_ps(_mm_mul_ps(_mm_mul_ps(g(2), max_xt), max_yt), _mm_mul_ps(delta_y, max_xt)),
                    _mm_mul_ps(delta_x, max_yt),
                ),
            );
            let max_e = max3(u, v, w);
            let sum = _mm_add_ps(
                _mm_add_ps(_mm_mul_ps(_mm_mul_ps(g(3), max_e), max_zt), _mm_mul_ps(delta_e, max_zt)),
                _mm_mul_ps(delta_z, max_e),
            );
            let delta_t = _mm_mul_ps(_mm_mul_ps(_mm_set1_ps(3.0), sum), abs(inv_det));
            if _mm_movemask_ps(_mm_and_ps(ok, _mm_cmple_ps(t, delta_t))) != 0 {
                return Sse::Scalar;
            }
            let hits = _mm_movemask_ps(ok);
            if hits == 0 {
                return Sse::Done(None);
            }
            let store = |x: __m128| {
                let mut out = [0.0f32; 4];
                _mm_storeu_ps(out.as_mut_ptr(), x);
                out
            };
            let (t, inv_det) = (store(t), store(inv_det));
            let mut best: Option<(usize, f32)> = None;
            for lane in 0..4 {
                if hits & (1 << lane) != 0 {
                    let t = t[lane] / self.length;
                    if best.is_none_or(|(_, b)| t < b) && t < t_max {
                        best = Some((lane, t));
                    }
                }
            }
            let Some((lane, t)) = best else { return Sse::Done(None) };
            let (u, v, w) = (store(u)[lane], store(v)[lane], store(w)[lane]);
            let i = inv_det[lane];
            Sse::Done(Some((lane, TriangleHit { t, barycentrics: [u * i, v * i, w * i] })))
        }
    }
}

/// What the SSE packet test decided.
#[cfg(target_arch = "x86_64")]
enum Sse {
    Done(Option<(usize, TriangleHit)>),
    /// A lane needs a branch only the scalar test has.
    Scalar,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A ray through a shared edge where the f32 edge function is exactly 0 but the
    /// exact one is not (b = (1 + 2^-11, 1 + 2^-12), c = -(1 + 2^-12, 1): c.x b.y and
    /// c.y b.x round to the same f32, their exact difference is -2^-24): the f64 redo
    /// decides which side the ray is on, so exactly one of the two triangles sharing the
    /// edge is hit, the one exact arithmetic says (without the redo both were). And a ray
    /// exactly through an edge (x = 0), where the edge function is 0 in exact arithmetic
    /// too, hits both triangles, wound either way: edges belong to both sides. Each
    /// triangle in its three rotations, so the zero edge function is in turn the first,
    /// second and third.
    #[test]
    fn an_edge_function_rounding_to_zero_is_decided_exactly() {
        let rotations = |[p, q, r]: [Vec3; 3]| [[p, q, r], [q, r, p], [r, p, q]];
        let ray = WatertightRay::new(Vec3::ZERO, Vec3::Z);
        let hits = |tri: [Vec3; 3]| -> Vec<Option<f32>> {
            rotations(tri).map(|[p, q, r]| ray.intersect(p, q, r, 0.0, f32::INFINITY).map(|h| h.t)).to_vec()
        };
        let (left, right) = (Vec3::new(-1.0, 1.0, 5.0), Vec3::new(1.0, -1.0, 5.0));

        let b = Vec3::new(1.0 + 2f32.powi(-11), 1.0 + 2f32.powi(-12), 5.0);
        let c = Vec3::new(-(1.0 + 2f32.powi(-12)), -1.0, 5.0);
        assert_eq!(c.x * b.y - c.y * b.x, 0.0, "the f32 edge function must round to 0");
        assert_eq!(c.x as f64 * b.y as f64 - c.y as f64 * b.x as f64, -(2f64.powi(-24)));
        // Wound the same way, sharing the edge b-c in opposite directions.
        assert_eq!(hits([left, b, c]), [None; 3], "the origin is 2^-24 outside the left triangle");
        assert_eq!(hits([right, c, b]), [Some(5.0); 3], "and inside the right one");

        let (b, c) = (Vec3::new(0.0, 1.0, 5.0), Vec3::new(0.0, -1.0, 5.0));
        assert_eq!(hits([left, b, c]), [Some(5.0); 3], "x = 0 is the left triangle's edge");
        assert_eq!(hits([right, c, b]), [Some(5.0); 3], "and the right one's");
        // Wound the other way (the edge functions other than the zero one negative).
        assert_eq!(hits([left, c, b]), [Some(5.0); 3], "the left triangle from behind");
        assert_eq!(hits([right, b, c]), [Some(5.0); 3], "the right one from behind");
    }

    /// The SSE packet test gives the scalar lane-by-lane answer to the bit (lane, t,
    /// barycentrics) and the same self-hit count, on packets of one to four triangles
    /// around rays from many directions: hits, misses, ties on shared edges and
    /// vertices, triangles behind, beyond `t_max`, and ones the ray leaves.
    #[test]
    fn packet_test_gives_the_scalar_answers() {
        let f = |i: u32, k: u32| ((i.wrapping_mul(k) % 2003) as f32 / 2003.0) * 2.0 - 1.0;
        let mut n_hits = 0;
        let mut n_shared = 0;
        let mut n_ties = 0;
        for i in 0..4000u32 {
            // A fan of triangles around a shared vertex at the origin, some skewed, and
            // one far away: rays aimed at the vertex and the shared edges tie.
            let p = |k: u32| Vec3::new(f(i, k), f(i, k + 1), f(i, k + 2));
            let first = [Vec3::ZERO, Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, 1.0, 0.0)];
            let fan = [
                first,
                [Vec3::ZERO, Vec3::new(0.0, 1.0, 0.0), Vec3::new(-1.0, 0.0, 0.0)],
                [p(7), p(101), p(211)],
                if i % 8 < 4 {
                    [Vec3::new(-1.0, -1.0, 0.5), Vec3::new(1.0, -1.0, 0.5), p(307) + Vec3::Z]
                } else {
                    // The first triangle again, its vertices rotated: the same t, a tie
                    // that the lower lane wins.
                    [first[1], first[2], first[0]]
                },
            ];
            let n = 1 + (i as usize % 4);
            let lanes: Vec<(u32, [Vec3; 3])> = fan[..n].iter().enumerate().map(|(k, t)| (k as u32, *t)).collect();
            let packet = Tri4::pack(&lanes);
            let target = match i % 5 {
                0 => Vec3::ZERO,
                1 => Vec3::new(0.0, f(i, 13).abs(), 0.0),
                _ => p(401) * 0.7,
            };
            let origin = p(503) * 3.0 + Vec3::new(0.0, 0.0, if i % 2 == 0 { 2.0 } else { -2.0 });
            let direction = (target - origin) * (1.0 + (i % 3) as f32);
            let ray = if i % 7 == 0 {
                // Leaving the first triangle's plane.
                WatertightRay::leaving(Vec3::new(0.2, 0.2, 0.0), direction, Vec3::Z)
            } else {
                WatertightRay::new(origin, direction)
            };
            let t_max = [f32::INFINITY, 0.4, 1.0][i as usize % 3];
            let (mut c4, mut c1) = (0, 0);
            let sse = ray.intersect4(&packet, 0.0, t_max, &mut c4);
            let scalar = ray.intersect4_scalar(&packet, 0.0, t_max, &mut c1);
            let bits =
                |h: Option<(usize, TriangleHit)>| h.map(|(l, h)| (l, h.t.to_bits(), h.barycentrics.map(f32::to_bits)));
            assert_eq!(bits(sse), bits(scalar), "ray {i}");
            assert_eq!(c4, c1, "ray {i}: self-hit counts");
            n_hits += usize::from(scalar.is_some());
            n_shared += usize::from(i % 5 < 2 && scalar.is_some());
            n_ties += usize::from(n == 4 && i % 8 >= 4 && scalar.is_some_and(|(lane, _)| lane == 0));
        }
        assert!(
            n_hits > 800 && n_shared > 200 && n_ties > 50,
            "{n_hits} hits, {n_shared} on shared edges, {n_ties} ties"
        );
    }

    fn tri() -> (Vec3, Vec3, Vec3) {
        (Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, 1.0, 0.0))
    }

    #[test]
    fn hit_inside_gives_t_and_barycentrics() {
        let (a, b, c) = tri();
        let ray = WatertightRay::new(Vec3::new(0.25, 0.5, 2.0), Vec3::new(0.0, 0.0, -1.0));
        let hit = ray.intersect(a, b, c, 0.0, f32::INFINITY).unwrap();
        assert!((hit.t - 2.0).abs() < 1e-6);
        // p = 0.25*b + 0.5*c, so the weights are (0.25, 0.25, 0.5).
        let [w0, w1, w2] = hit.barycentrics;
        assert!((w0 - 0.25).abs() < 1e-6 && (w1 - 0.25).abs() < 1e-6 && (w2 - 0.5).abs() < 1e-6);
    }

    /// The range is in units of the direction given, whatever its length, for a
    /// triangle whose edge-function determinant is far from 1 (here 200).
    #[test]
    fn range_is_in_units_of_the_direction_on_any_triangle() {
        let (a, b, c) = (Vec3::new(-10.0, -10.0, 0.0), Vec3::new(10.0, -10.0, 0.0), Vec3::new(-10.0, 10.0, 0.0));
        // From z = 8 along (0, 0, -4): the plane is at t = 2.
        let ray = WatertightRay::new(Vec3::new(-5.0, -5.0, 8.0), Vec3::new(0.0, 0.0, -4.0));
        assert!((ray.intersect(a, b, c, 0.0, 2.1).unwrap().t - 2.0).abs() < 1e-6);
        assert!(ray.intersect(a, b, c, 0.0, 1.9).is_none());
        assert!(ray.intersect(a, b, c, 1.9, 10.0).is_some());
        assert!(ray.intersect(a, b, c, 2.1, 10.0).is_none());
    }

    #[test]
    fn both_faces_hit_and_range_respected() {
        let (a, b, c) = tri();
        let from_below = WatertightRay::new(Vec3::new(0.2, 0.2, -3.0), Vec3::new(0.0, 0.0, 1.0));
        assert!((from_below.intersect(a, b, c, 0.0, f32::INFINITY).unwrap().t - 3.0).abs() < 1e-6);
        assert!(from_below.intersect(a, b, c, 0.0, 2.9).is_none());
        assert!(from_below.intersect(a, b, c, 3.1, 10.0).is_none());
    }

    #[test]
    fn miss_outside() {
        let (a, b, c) = tri();
        let ray = WatertightRay::new(Vec3::new(0.8, 0.8, 1.0), Vec3::new(0.0, 0.0, -1.0));
        assert!(ray.intersect(a, b, c, 0.0, f32::INFINITY).is_none());
    }

    /// A ray exactly through the shared diagonal of a quad hits at least one triangle.
    #[test]
    fn shared_edge_is_watertight() {
        let p =
            [Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0), Vec3::new(1.0, 1.0, 0.0), Vec3::new(0.0, 1.0, 0.0)];
        for i in 0..=100 {
            let s = i as f32 / 100.0;
            let ray = WatertightRay::new(Vec3::new(s, s, 1.0), Vec3::new(0.0, 0.0, -1.0));
            let h1 = ray.intersect(p[0], p[1], p[2], 0.0, f32::INFINITY);
            let h2 = ray.intersect(p[0], p[2], p[3], 0.0, f32::INFINITY);
            assert!(h1.is_some() || h2.is_some(), "ray at ({s}, {s}) fell through the diagonal");
        }
    }

    /// A ray starting exactly on a triangle's plane never hits that plane again,
    /// whatever rounding does to t.
    #[test]
    fn ray_leaving_the_plane_does_not_rehit_it() {
        let (a, b, c) = (Vec3::new(-10.0, 0.0, -10.0), Vec3::new(10.0, 0.0, -10.0), Vec3::new(0.0, 0.0, 10.0));
        let mut rehits = 0;
        for i in 0..1000 {
            let f = i as f32 / 1000.0;
            let origin = Vec3::new(-3.0 + 6.0 * f, 0.0, 2.0 - 4.0 * f * f);
            let dir = Vec3::new(0.3 - f, 1e-3 + f * 0.5, 0.7 * f - 0.2);
            if WatertightRay::new(origin, dir).intersect(a, b, c, 0.0, f32::INFINITY).is_some() {
                rehits += 1;
            }
        }
        assert_eq!(rehits, 0);
    }

    #[test]
    fn degenerate_triangle_never_hits() {
        let a = Vec3::ZERO;
        let b = Vec3::new(1.0, 1.0, 0.0);
        let c = Vec3::new(2.0, 2.0, 0.0);
        let ray = WatertightRay::new(Vec3::new(1.0, 1.0, 1.0), Vec3::new(0.0, 0.0, -1.0));
        assert!(ray.intersect(a, b, c, 0.0, f32::INFINITY).is_none());
    }
}
