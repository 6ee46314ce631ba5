//! Meshes made in code: an axis-aligned box, a UV sphere and a parallelogram, for tests,
//! benchmarks and scenes built without a file. Each is closed where its shape is, wound
//! counter-clockwise seen from outside (or from inside when asked), and valid by
//! construction.

use glam::Vec3;

use crate::Mesh;

/// The axis-aligned box from `lo` to `hi`: 8 vertices, 12 triangles, wound to face out,
/// or in when `inward` (a room seen from inside).
pub fn cuboid(lo: Vec3, hi: Vec3, inward: bool) -> Mesh {
    let corners: Vec<Vec3> = (0..8)
        .map(|i| Vec3::new([lo.x, hi.x][i & 1], [lo.y, hi.y][(i >> 1) & 1], [lo.z, hi.z][(i >> 2) & 1]))
        .collect();
    let faces = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
    let triangles = faces
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .map(|[a, b, c]| if inward { [a, c, b] } else { [a, b, c] })
        .collect();
    Mesh::new(corners, triangles).expect("the box's indices are in range")
}

/// A UV sphere with `segments` quads around and `rings` from pole to pole, its shading
/// normals exact (the unit directions from the center, computed in f64), wound to face
/// out, or in when `inward`. Vertex `(r, s)` sits at polar angle `pi r / rings` from +y
/// and azimuth `2 pi s / segments` from +x toward +z.
///
/// # Panics
/// When `segments` or `rings` is 0.
pub fn uv_sphere(center: Vec3, radius: f32, segments: u32, rings: u32, inward: bool) -> Mesh {
    assert!(segments > 0 && rings > 0, "a sphere needs at least one segment and one ring");
    let mut normals = Vec::new();
    for r in 0..=rings {
        let theta = std::f64::consts::PI * r as f64 / rings as f64;
        for s in 0..=segments {
            let phi = 2.0 * std::f64::consts::PI * s as f64 / segments as f64;
            let n = [theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin()];
            normals.push(Vec3::new(n[0] as f32, n[1] as f32, n[2] as f32));
        }
    }
    let row = segments + 1;
    let mut triangles = Vec::new();
    for r in 0..rings {
        for s in 0..segments {
            let (a, b, c, d) = (r * row + s, r * row + s + 1, (r + 1) * row + s, (r + 1) * row + s + 1);
            if inward {
                triangles.extend([[a, c, b], [b, c, d]]);
            } else {
                triangles.extend([[a, b, c], [b, d, c]]);
            }
        }
    }
    let positions = normals.iter().map(|n| center + *n * radius).collect();
    Mesh::new(positions, triangles)
        .and_then(|m| m.with_normals(normals))
        .expect("the sphere's indices and normals match its vertices")
}

/// The parallelogram with corners `corner`, `corner + u`, `corner + u + v` and
/// `corner + v`: two triangles facing `u x v`.
pub fn quad(corner: Vec3, u: Vec3, v: Vec3) -> Mesh {
    Mesh::new(vec![corner, corner + u, corner + u + v, corner + v], vec![[0, 1, 2], [0, 2, 3]])
        .expect("the quad's indices are in range")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The signed volume of a closed mesh (positive when wound to face out).
    fn volume(m: &Mesh) -> f32 {
        (0..m.n_triangles()).map(|t| m.triangle(t)).map(|[a, b, c]| a.dot(b.cross(c)) / 6.0).sum()
    }

    #[test]
    fn box_faces_out_or_in() {
        // A 2 x 3 x 4 box has volume 24.
        let lo = Vec3::new(-1.0, 0.0, 1.0);
        let hi = lo + Vec3::new(2.0, 3.0, 4.0);
        assert!((volume(&cuboid(lo, hi, false)) - 24.0).abs() < 1e-4);
        assert!((volume(&cuboid(lo, hi, true)) + 24.0).abs() < 1e-4);
    }

    #[test]
    fn sphere_faces_out_and_its_normals_are_its_radii() {
        let center = Vec3::new(1.0, 2.0, 3.0);
        let m = uv_sphere(center, 2.0, 64, 32, false);
        // The inscribed polyhedron's volume approaches 4/3 pi r^3 = 33.51 from below.
        let v = volume(&m);
        assert!(v > 33.0 && v < 33.51, "volume {v}");
        assert!(volume(&uv_sphere(center, 2.0, 64, 32, true)) < -33.0);
        for (p, n) in m.positions().iter().zip(m.normals().unwrap()) {
            assert!(((*p - center) / 2.0 - *n).length() < 1e-6);
        }
    }

    #[test]
    fn quad_faces_u_cross_v() {
        let m = quad(Vec3::ZERO, Vec3::X, Vec3::Y);
        for t in 0..2 {
            let [a, b, c] = m.triangle(t);
            assert!((b - a).cross(c - a).normalize().abs_diff_eq(Vec3::Z, 1e-6));
        }
    }
}
