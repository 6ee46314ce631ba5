//! Where in a pixel each sample goes. A sample's position depends only on the pixel,
//! the sample index, the sample count and the seed: never on threads or tile order, so
//! tiles rendered anywhere match a full render bit for bit.
//!
//! Four patterns ([`Sampler`]); docs/error-vs-time.md measures them against each other.
//! With every pattern but `random`, one sample per pixel goes through the pixel's center.
//!
//! - `random`: independent uniform positions (hashed).
//! - `stratified`: jittered, one sample in each of `count` distinct cells of an m x n grid
//!   (m = ceil(sqrt(count)), n = ceil(count / m)), the cells chosen by a hashed permutation.
//! - `cmj`: Kensler's correlated multi-jittered pattern ("Correlated Multi-Jittered
//!   Sampling", Pixar technical memo 13-01, 2013): stratified on an m x n grid and in both
//!   1D projections, for any sample count.
//! - `sobol`: the first two dimensions of the Sobol sequence (the van der Corput sequence
//!   and the dimension whose direction numbers are `v_j = v_{j-1} xor (v_{j-1} >> 1)`),
//!   each Owen-scrambled per pixel with the hash-based nested uniform scramble of Burley,
//!   "Practical Hash-based Owen Scrambling", JCGT 9(4), 2020.

/// Where the samples of a pixel go.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Sampler {
    Random,
    Stratified,
    Cmj,
    /// The default: as good as cmj on average, better at few samples (docs/error-vs-time.md:
    /// 3-9% lower error at 2 to 8 spp on the Cornell box and shininess, up to 5% higher at
    /// 16 to 32; over three scenes and three more seeds 0.4% lower), at no extra cost.
    #[default]
    Sobol,
}

impl Sampler {
    pub const ALL: [Sampler; 4] = [Sampler::Random, Sampler::Stratified, Sampler::Cmj, Sampler::Sobol];

    pub fn name(self) -> &'static str {
        match self {
            Sampler::Random => "random",
            Sampler::Stratified => "stratified",
            Sampler::Cmj => "cmj",
            Sampler::Sobol => "sobol",
        }
    }

    /// The position in `[0, 1)^2` inside pixel `(x, y)` of sample `index` of `count`.
    pub fn sample(self, x: u32, y: u32, index: u32, count: u32, seed: u64) -> (f32, f32) {
        let p = pattern(x, y, seed);
        if self == Sampler::Random {
            return (rand_float(index, key(p, 0x2c1b3c6d)), rand_float(index, key(p, 0x297a2d39)));
        }
        if count <= 1 {
            return (0.5, 0.5);
        }
        let (u, v) = match self {
            Sampler::Random => unreachable!("handled above"),
            Sampler::Cmj => return correlated_multi_jitter(x, y, index, count, seed),
            Sampler::Stratified => {
                let m = (count as f32).sqrt().ceil() as u32;
                let n = count.div_ceil(m);
                let cell = permute(index, m * n, key(p, 0x1b873593));
                let jx = rand_float(index, key(p, 0x85ebca6b));
                let jy = rand_float(index, key(p, 0xc2b2ae35));
                (((cell % m) as f32 + jx) / m as f32, ((cell / m) as f32 + jy) / n as f32)
            }
            Sampler::Sobol => {
                let sx = owen_scramble(index.reverse_bits(), key(p, 0x27d4eb2f));
                let sy = owen_scramble(sobol_second(index), key(p, 0x165667b1));
                (sx as f32 * (1.0 / 4294967296.0), sy as f32 * (1.0 / 4294967296.0))
            }
        };
        (u.min(1.0 - f32::EPSILON / 2.0), v.min(1.0 - f32::EPSILON / 2.0))
    }
}

/// The second dimension of the Sobol sequence at `index`, as 32 fractional bits: the xor
/// of the direction numbers `v_0 = 2^31`, `v_j = v_{j-1} xor (v_{j-1} >> 1)` of the
/// index's set bits.
fn sobol_second(mut index: u32) -> u32 {
    let (mut v, mut out) = (1u32 << 31, 0u32);
    while index != 0 {
        if index & 1 == 1 {
            out ^= v;
        }
        index >>= 1;
        v ^= v >> 1;
    }
    out
}

/// Burley's nested uniform (Owen) scramble of 32 fractional bits: each bit is flipped
/// depending on the bits above it only, through his Laine-Karras-style hash applied to
/// the bit-reversed value.
fn owen_scramble(bits: u32, seed: u32) -> u32 {
    let mut x = bits.reverse_bits();
    x = x.wrapping_add(seed);
    x ^= x.wrapping_mul(0x6c50b47c);
    x ^= x.wrapping_mul(0xb82f1e52);
    x ^= x.wrapping_mul(0xc7afe638);
    x ^= x.wrapping_mul(0x8d22f6e6);
    x.reverse_bits()
}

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

/// The seed of one use of pattern `p` (one axis's scramble, one axis's jitter): a hash of
/// `p` and the use's constant. Seeds made as `p * constant` are tied to each other (the
/// low bits of one fix the low bits of the other), and the two Owen scrambles, which read
/// mostly their seeds' low bits, then moved together: 16 Sobol samples reached 144 of a
/// pixel's 256 fine cells over 20,000 pixels.
fn key(p: u32, purpose: u32) -> u32 {
    // A 32-bit finalizer (Wellons's lowbias32 constants).
    let mut h = p ^ purpose;
    h ^= h >> 16;
    h = h.wrapping_mul(0x7feb352d);
    h ^= h >> 15;
    h = h.wrapping_mul(0x846ca68b);
    h ^ (h >> 16)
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
pub(crate) fn path_random(x: u32, y: u32, index: u32, bounce: u32, seed: u64) -> f32 {
    let mut h = pattern(x, y, seed) as u64 ^ ((index as u64) << 32 | bounce as u64).wrapping_mul(0xd6e8feb86659fd93);
    h ^= h >> 32;
    h = h.wrapping_mul(0xd6e8feb86659fd93);
    h ^= h >> 32;
    (h >> 40) as f32 / (1u64 << 24) as f32
}

/// Kensler's correlated multi-jittered sample (2013), on an exact `m x n`
/// grid: the position in `[0, 1)^2` inside pixel `(x, y)` of sample `index` of `count`.
fn correlated_multi_jitter(x: u32, y: u32, index: u32, count: u32, seed: u64) -> (f32, f32) {
    if count <= 1 {
        return (0.5, 0.5);
    }
    let p = pattern(x, y, seed);
    // An m x n grid with m * n = count exactly (m the largest divisor up to the square
    // root): with more cells than samples, the cells left empty would always be the
    // last row's, a bias measured at 32 spp (5 x 7 cells) in docs/error-vs-time.md.
    let m = (1..=(count as f32).sqrt() as u32).rev().find(|m| count.is_multiple_of(*m)).unwrap_or(1);
    let n = count / m;
    let s = permute(index, count, key(p, 0x51633e2d));
    let sx = permute(s % m, m, key(p, 0x68bc21eb));
    let sy = permute(s / m, n, key(p, 0x02e5be93));
    let jx = rand_float(s, key(p, 0x967a889b));
    let jy = rand_float(s, key(p, 0x368cc8b7));
    // Column s % m and row s / m of the coarse grid; inside its cell the sample sits in
    // fine column sy of its row and fine row sx of its column (Kensler's listing 4). The
    // coarse column must be s % m itself: taking sx there too made the fine row equal to
    // the coarse column, and 16 samples then reached 64 of a pixel's 256 fine cells.
    let u = ((s % m) as f32 + (sy as f32 + jx) / n as f32) / m as f32;
    let v = ((s / m) as f32 + (sx as f32 + jy) / m as f32) / n as f32;
    (u.min(1.0 - f32::EPSILON / 2.0), v.min(1.0 - f32::EPSILON / 2.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_sample_is_the_center() {
        assert_eq!(correlated_multi_jitter(3, 4, 0, 1, 7), (0.5, 0.5));
        for s in [Sampler::Stratified, Sampler::Cmj, Sampler::Sobol] {
            assert_eq!(s.sample(3, 4, 0, 1, 7), (0.5, 0.5));
        }
        assert_ne!(Sampler::Random.sample(3, 4, 0, 1, 7), (0.5, 0.5));
    }

    /// The cells of an `m x m` grid the samples fall in, sorted.
    fn cells(s: Sampler, count: u32, m: u32) -> Vec<u32> {
        let mut c: Vec<u32> = (0..count)
            .map(|i| s.sample(7, 9, i, count, 3))
            .map(|(u, v)| (u * m as f32) as u32 + m * (v * m as f32) as u32)
            .collect();
        c.sort();
        c
    }

    #[test]
    fn stratified_and_sobol_fill_every_cell() {
        // Jittered: 9 samples, one in each cell of the 3x3 grid; 5 samples in 5 distinct
        // cells of the 3x2 grid.
        assert_eq!(cells(Sampler::Stratified, 9, 3), (0..9).collect::<Vec<_>>());
        let mut five: Vec<(u32, u32)> = (0..5)
            .map(|i| Sampler::Stratified.sample(1, 1, i, 5, 0))
            .map(|(u, v)| ((u * 3.0) as u32, (v * 2.0) as u32))
            .collect();
        five.sort();
        five.dedup();
        assert_eq!(five.len(), 5);
        // Owen-scrambled Sobol is a (0, 2)-net: 16 points fill the 4x4 cells and each of
        // the 16 columns, and 64 points the 8x8 cells.
        assert_eq!(cells(Sampler::Sobol, 16, 4), (0..16).collect::<Vec<_>>());
        assert_eq!(cells(Sampler::Sobol, 64, 8), (0..64).collect::<Vec<_>>());
        let mut cols: Vec<u32> = (0..16).map(|i| (Sampler::Sobol.sample(7, 9, i, 16, 3).0 * 16.0) as u32).collect();
        cols.sort();
        assert_eq!(cols, (0..16).collect::<Vec<_>>());
        // The unscrambled second dimension starts 0, 1/2, 3/4, 1/4 (direction numbers).
        let first: Vec<f64> = (0..4).map(|i| sobol_second(i) as f64 / 4294967296.0).collect();
        assert_eq!(first, [0.0, 0.5, 0.75, 0.25]);
    }

    /// Over many pixels every sampler's positions are uniform: mean 1/2 and variance
    /// 1/12 on each axis, and every cell of a 16 x 16 grid over the pixel is reached, 16
    /// times finer than the 16 samples' own 4 x 4 strata (a sampler stuck at one point has
    /// the mean but neither of the others; cmj with its fine rows tied to its coarse
    /// columns reached 64 of the 256 cells).
    #[test]
    fn every_sampler_is_uniform_over_the_pixel() {
        for s in Sampler::ALL {
            let n = 20_000 / 16 * 16;
            let mut samples = Vec::with_capacity(n as usize);
            for p in 0..n / 16 {
                for i in 0..16 {
                    let (u, v) = s.sample(p, p / 7, i, 16, 5);
                    assert!((0.0..1.0).contains(&u) && (0.0..1.0).contains(&v), "{s:?}");
                    samples.push((u as f64, v as f64));
                }
            }
            let count = n as f64;
            let mean = |f: &dyn Fn(&(f64, f64)) -> f64| samples.iter().map(f).sum::<f64>() / count;
            let (mu, mv) = (mean(&|s| s.0), mean(&|s| s.1));
            let (vu, vv) = (mean(&|s| (s.0 - mu).powi(2)), mean(&|s| (s.1 - mv).powi(2)));
            assert!((mu - 0.5).abs() < 0.01 && (mv - 0.5).abs() < 0.01, "{s:?}: mean ({mu}, {mv})");
            // The variance's standard error here is 5e-4.
            let third = 1.0 / 12.0;
            assert!((vu - third).abs() < 3e-3 && (vv - third).abs() < 3e-3, "{s:?}: variance ({vu}, {vv})");
            let mut cells: Vec<u32> = samples.iter().map(|(u, v)| (u * 16.0) as u32 + 16 * (v * 16.0) as u32).collect();
            cells.sort();
            cells.dedup();
            assert_eq!(cells.len(), 256, "{s:?}: only {} of 256 cells reached", cells.len());
        }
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
        let samples: Vec<(f32, f32)> = (0..16).map(|i| correlated_multi_jitter(10, 20, i, 16, 1)).collect();
        let mut cells: Vec<u32> = samples.iter().map(|(u, v)| (u * 4.0) as u32 + 4 * (v * 4.0) as u32).collect();
        cells.sort();
        assert_eq!(cells, (0..16).collect::<Vec<_>>());
        let mut cols: Vec<u32> = samples.iter().map(|(u, _)| (u * 16.0) as u32).collect();
        cols.sort();
        assert_eq!(cols, (0..16).collect::<Vec<_>>());
        assert!(samples.iter().all(|&(u, v)| (0.0..1.0).contains(&u) && (0.0..1.0).contains(&v)));
    }

    /// Any count, 32 or a prime among them, puts exactly count/m samples in each of the
    /// m columns and count/n in each of the n rows of its grid: no part of the pixel is
    /// sampled less than another.
    #[test]
    fn cmj_covers_the_pixel_evenly_for_any_count() {
        for count in [2u32, 3, 5, 7, 10, 12, 32, 50] {
            let m = (1..=(count as f32).sqrt() as u32).rev().find(|m| count.is_multiple_of(*m)).unwrap();
            let n = count / m;
            let mut rows = vec![0u32; n as usize];
            let mut cols = vec![0u32; count as usize];
            for i in 0..count {
                let (u, v) = correlated_multi_jitter(4, 2, i, count, 11);
                rows[(v * n as f32) as usize] += 1;
                cols[(u * count as f32) as usize] += 1;
            }
            assert!(rows.iter().all(|&r| r == m), "{count}: rows {rows:?}");
            assert!(cols.iter().all(|&c| c == 1), "{count}: columns {cols:?}");
        }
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

    /// The same pixel, index, count and seed give the same position; changing any one
    /// of the pixel, the index or the seed moves it.
    #[test]
    fn samples_depend_on_seed_and_pixel_only() {
        for s in Sampler::ALL {
            let at = |x, index, seed| s.sample(x, 6, index, 8, seed);
            assert_eq!(at(5, 2, 9), at(5, 2, 9), "{s:?}");
            assert_ne!(at(5, 2, 9), at(5, 2, 10), "{s:?}: the seed does not move the sample");
            assert_ne!(at(5, 2, 9), at(6, 2, 9), "{s:?}: the pixel does not move the sample");
            assert_ne!(at(5, 2, 9), at(5, 3, 9), "{s:?}: the index does not move the sample");
        }
    }
}
