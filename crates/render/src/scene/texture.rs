//! Textures: linear RGB texels, glTF sampler wrap modes, bilinear filtering.

use glam::Vec2;
use whitted_shading::Rgb;

/// A glTF sampler wrap mode.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Wrap {
    #[default]
    Repeat,
    MirroredRepeat,
    ClampToEdge,
}

impl Wrap {
    /// Maps texel index `i` (any integer) into `0..n`.
    fn apply(self, i: i64, n: usize) -> usize {
        let n = n as i64;
        let i = match self {
            Wrap::Repeat => i.rem_euclid(n),
            Wrap::ClampToEdge => i.clamp(0, n - 1),
            Wrap::MirroredRepeat => {
                let period = i.rem_euclid(2 * n);
                if period < n { period } else { 2 * n - 1 - period }
            }
        };
        i as usize
    }
}

/// A decoded texture in linear RGB.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    pub width: usize,
    pub height: usize,
    /// Row-major, top row first (glTF's UV origin is the top-left corner).
    pub texels: Vec<Rgb>,
    /// The alpha of each texel (linear), or empty for an image without alpha or one no
    /// material reads alpha from (alpha 1).
    pub alpha: Vec<f32>,
    pub wrap_s: Wrap,
    pub wrap_t: Wrap,
    /// The sampler's magnification filter is NEAREST: each lookup takes the texel the
    /// coordinate falls in (Blender's "Closest"), not a bilinear blend.
    pub nearest: bool,
}

impl Texture {
    /// Bilinear lookup at `uv` (texel centers at half-integers).
    ///
    /// # Panics
    /// When the texture has no texels (the loader never builds such a texture).
    pub fn sample(&self, uv: Vec2) -> Rgb {
        self.bilinear(uv, &self.texels)
    }

    /// Bilinear lookup of the alpha at `uv`: 1 for a texture without alpha.
    pub fn sample_alpha(&self, uv: Vec2) -> f32 {
        if self.alpha.is_empty() {
            return 1.0;
        }
        self.bilinear(uv, &self.alpha)
    }

    /// Bilinear interpolation of `plane` (one value a texel) at `uv`: the first texel
    /// for a coordinate that is not finite.
    fn bilinear<T: Copy + std::ops::Add<Output = T> + std::ops::Mul<f32, Output = T>>(
        &self,
        uv: Vec2,
        plane: &[T],
    ) -> T {
        if !uv.is_finite() {
            return plane[0];
        }
        let texel =
            |i: i64, j: i64| plane[self.wrap_t.apply(j, self.height) * self.width + self.wrap_s.apply(i, self.width)];
        if self.nearest {
            return texel((uv.x * self.width as f32).floor() as i64, (uv.y * self.height as f32).floor() as i64);
        }
        let x = uv.x * self.width as f32 - 0.5;
        let y = uv.y * self.height as f32 - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let top = texel(x0, y0) * (1.0 - fx) + texel(x0 + 1, y0) * fx;
        let bottom = texel(x0, y0 + 1) * (1.0 - fx) + texel(x0 + 1, y0 + 1) * fx;
        top * (1.0 - fy) + bottom * fy
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn checker(wrap: Wrap) -> Texture {
        Texture {
            width: 2,
            height: 1,
            texels: vec![Rgb::BLACK, Rgb::WHITE],
            alpha: Vec::new(),
            wrap_s: wrap,
            wrap_t: Wrap::ClampToEdge,
            nearest: false,
        }
    }

    #[test]
    fn texel_centers_are_exact_and_midpoints_blend() {
        let t = checker(Wrap::ClampToEdge);
        assert_eq!(t.sample(Vec2::new(0.25, 0.5)), Rgb::BLACK);
        assert_eq!(t.sample(Vec2::new(0.75, 0.5)), Rgb::WHITE);
        assert_eq!(t.sample(Vec2::new(0.5, 0.5)), Rgb::grey(0.5));
    }

    #[test]
    fn wrap_modes() {
        assert_eq!(Wrap::Repeat.apply(-1, 4), 3);
        assert_eq!(Wrap::Repeat.apply(5, 4), 1);
        assert_eq!(Wrap::ClampToEdge.apply(-3, 4), 0);
        assert_eq!(Wrap::ClampToEdge.apply(9, 4), 3);
        assert_eq!(Wrap::MirroredRepeat.apply(4, 4), 3);
        assert_eq!(Wrap::MirroredRepeat.apply(-1, 4), 0);
        // Repeat blends the last texel with the first across the seam.
        assert_eq!(checker(Wrap::Repeat).sample(Vec2::new(1.0, 0.5)), Rgb::grey(0.5));
    }

    /// NEAREST takes the texel the coordinate falls in: black up to u = 0.5, white from
    /// there, no blend; wrap modes still apply.
    #[test]
    fn nearest_filtering_takes_one_texel() {
        let t = Texture { nearest: true, ..checker(Wrap::Repeat) };
        assert_eq!(t.sample(Vec2::new(0.49, 0.5)), Rgb::BLACK);
        assert_eq!(t.sample(Vec2::new(0.5, 0.5)), Rgb::WHITE);
        assert_eq!(t.sample(Vec2::new(1.2, 0.5)), Rgb::BLACK);
        assert_eq!(t.sample(Vec2::new(-0.2, 0.5)), Rgb::WHITE);
    }
}
