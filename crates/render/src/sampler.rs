//! Where in a pixel each sample goes. A sample's position depends only on the pixel,
//! the sample index, the sample count and the seed: never on threads or tile order, so
//! tiles rendered anywhere match a full render bit for bit.
//!
//! One sample per pixel goes through the pixel's center. More samples follow Kensler's
//! correlated multi-jittered pattern ("Correlated Multi-Jittered Sampling", Pixar
//! technical memo 13-01, 2013): stratified on an m x n grid and in both 1D projections,
//! for any sample count.

/// A bijective hash permutation of `0..l` selected by `p` (Kensler 2013, listing 2).
fn permute(mut i: u32, l: u32, p: u32) -> u32 {
    let mut w = l.wrapping_sub(1);
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    loop {
        i ^= p;
        i = i.wrapping_mul(0xe170893d);
        i ^= p >> 16;
        i ^= (i & w) >> 4;
        i ^= p >> 8;
        i = i.wrapping_mul(0x0929eb3f);
        i ^= p >> 23;
        i ^= (i & w) >> 1;
        i = i.wrapping_mul(1 | (p >> 27));
        i = i.wrapping_mul(0x6935fa69);
        i ^= (i & w) >> 11;
        i = i.wrapping_mul(0x74dcb303);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0x9e501cc3);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0xc860a3df);
        i &= w;
        i ^= i >> 5;
        if i < l {
            break;
        }
    }
    (i.wrapping_add(p)) % l
}

/// A hash of `(i, p)` to a float in [0, 1) (Kensler 2013, listing 3).
fn rand_float(mut i: u32, p: u32) -> f32 {
    i ^= p;
    i ^= i >> 17;
    i ^= i >> 10;
    i = i.wrapping_mul(0xb36534e5);
    i ^= i >> 12;
    i ^= i >> 21;
    i = i.wrapping_mul(0x93fc4795);
    i ^= 0xdf6e307f;
    i ^= i >> 17;
    i = i.wrapping_mul(1 | (p >> 18));
    (i as f32 * (1.0 / 4294967808.0)).min(1.0 - f32::EPSILON / 2.0)
}

/// A 32-bit mix of the pixel and the seed: the pattern's id.
fn pattern(x: u32, y: u32, seed: u64) -> u32 {
    let mut h = (x as u64) | ((y as u64) << 32);
    h ^= seed.wrapping_mul(0x9e3779b97f4a7c15);
    h ^= h >> 33;
    h = h.wrapping_mul(0xff51afd7ed558ccd);
    h ^= h >> 33;
    h = h.wrapping_mul(0xc4ceb9fe1a85ec53);
    h ^= h >> 33;
    h as u32
}

/// A uniform number in [0, 1) for the decision at `bounce` of sample `index` of pixel
/// `(x, y)` (Russian roulette): a hash, so it too depends on nothing but its arguments.
pub fn path_random(x: u32, y: u32, index: u32, bounce: u32, seed: u64) -> f32 {
    let mut h = pattern(x, y, seed) as u64 ^ ((index as u64) << 32 | bounce as u64).wrapping_mul(0xd6e8feb86659fd93);
    h ^= h >> 32;
    h = h.wrapping_mul(0xd6e8feb86659fd93);
    h ^= h >> 32;
    (h >> 40) as f32 / (1u64 << 24) as f32
}

/// The position in `[0, 1)^2` inside pixel `(x, y)` of sample `index` of `count`.
pub fn pixel_sample(x: u32, y: u32, index: u32, count: u32, seed: u64) -> (f32, f32) {
    if count <= 1 {
        return (0.5, 0.5);
    }
    let p = pattern(x, y, seed);
    let m = (count as f32).sqrt() as u32;
    let n = count.div_ceil(m);
    let s = permute(index, count, p.wrapping_mul(0x51633e2d));
    let sx = permute(s % m, m, p.wrapping_mul(0x68bc21eb));
    let sy = permute(s / m, n, p.wrapping_mul(0x02e5be93));
    let jx = rand_float(s, p.wrapping_mul(0x967a889b));
    let jy = rand_float(s, p.wrapping_mul(0x368cc8b7));
    let u = (sx as f32 + (sy as f32 + jx) / n as f32) / m as f32;
    let v = ((s / m) as f32 + (sx as f32 + jy) / m as f32) / n as f32;
    (u.min(1.0 - f32::EPSILON / 2.0), v.min(1.0 - f32::EPSILON / 2.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_sample_is_the_center() {
        assert_eq!(pixel_sample(3, 4, 0, 1, 7), (0.5, 0.5));
    }

    #[test]
    fn permute_is_a_permutation() {
        for l in [1, 2, 3, 7, 16, 100] {
            let mut seen: Vec<u32> = (0..l).map(|i| permute(i, l, 12345)).collect();
            seen.sort();
            assert_eq!(seen, (0..l).collect::<Vec<_>>());
        }
    }

    /// 16 samples: one in each cell of the 4x4 grid and one in each of the 16 columns
    /// and rows of the 1D projections.
    #[test]
    fn sixteen_samples_are_stratified() {
        let samples: Vec<(f32, f32)> = (0..16).map(|i| pixel_sample(10, 20, i, 16, 1)).collect();
        let mut cells: Vec<u32> = samples.iter().map(|(u, v)| (u * 4.0) as u32 + 4 * (v * 4.0) as u32).collect();
        cells.sort();
        assert_eq!(cells, (0..16).collect::<Vec<_>>());
        let mut cols: Vec<u32> = samples.iter().map(|(u, _)| (u * 16.0) as u32).collect();
        cols.sort();
        assert_eq!(cols, (0..16).collect::<Vec<_>>());
        assert!(samples.iter().all(|&(u, v)| (0.0..1.0).contains(&u) && (0.0..1.0).contains(&v)));
    }

    #[test]
    fn path_random_is_uniform_and_keyed() {
        let n = 100_000;
        let mean: f64 = (0..n).map(|i| path_random(i % 317, i / 317, 3, 7, 1) as f64).sum::<f64>() / n as f64;
        assert!((mean - 0.5).abs() < 0.005, "{mean}");
        assert!((0..n).all(|i| (0.0..1.0).contains(&path_random(i, 2, 0, 1, 9))));
        assert_ne!(path_random(1, 2, 3, 4, 5), path_random(1, 2, 3, 5, 5));
        assert_eq!(path_random(1, 2, 3, 4, 5), path_random(1, 2, 3, 4, 5));
    }

    #[test]
    fn samples_depend_on_seed_and_pixel_only() {
        assert_eq!(pixel_sample(5, 6, 2, 8, 9), pixel_sample(5, 6, 2, 8, 9));
        assert_ne!(pixel_sample(5, 6, 2, 8, 9), pixel_sample(5, 6, 2, 8, 10));
        assert_ne!(pixel_sample(5, 6, 2, 8, 9), pixel_sample(6, 6, 2, 8, 9));
    }
}
