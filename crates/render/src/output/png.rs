//! PNG output: 8-bit sRGB, after exposure and a tone map.
//!
//! `display = encode_srgb(tone_map(linear * 2^exposure))`, where `tone_map` is
//! - `clamp` (default): `min(x, 1)` per channel, so values up to 1 are shown exactly;
//! - `reinhard`: `x / (1 + x)` per channel, which keeps detail in highlights.
//!
//! Alpha is not written: pixels that miss show the scene's background color.

use image::{ImageBuffer, Rgb as PngRgb};

use super::Display;
use crate::film::Film;
use crate::srgb::linear_to_srgb;

/// The tone map applied before sRGB encoding.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum ToneMap {
    #[default]
    Clamp,
    Reinhard,
}

impl ToneMap {
    pub fn apply(self, x: f32) -> f32 {
        let x = x.max(0.0);
        match self {
            ToneMap::Clamp => x.min(1.0),
            ToneMap::Reinhard => x / (1.0 + x),
        }
    }
}

/// The 8-bit display value of a linear value.
pub fn display_byte(linear: f32, display: &Display) -> u8 {
    let v = display.tone_map.apply(linear * display.exposure.exp2());
    let v = if v.is_finite() { v } else { 0.0 };
    (linear_to_srgb(v) * 255.0 + 0.5).clamp(0.0, 255.0) as u8
}

/// Encodes the beauty layer as an 8-bit sRGB PNG in memory.
///
/// # Errors
/// The encoder's error.
pub fn encode(film: &Film, display: &Display) -> Result<Vec<u8>, image::ImageError> {
    let img: ImageBuffer<PngRgb<u8>, Vec<u8>> = ImageBuffer::from_fn(film.width, film.height, |x, y| {
        let c = film.color(x, y);
        PngRgb([display_byte(c.r, display), display_byte(c.g, display), display_byte(c.b, display)])
    });
    let mut bytes = std::io::Cursor::new(Vec::new());
    img.write_to(&mut bytes, image::ImageFormat::Png)?;
    Ok(bytes.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_bytes() {
        let d = Display { exposure: 0.0, tone_map: ToneMap::Clamp };
        assert_eq!(display_byte(0.0, &d), 0);
        assert_eq!(display_byte(1.0, &d), 255);
        assert_eq!(display_byte(7.0, &d), 255);
        // sRGB(0.214) = 0.49995, and 255 * 0.49995 = 127.49 rounds to 127.
        assert_eq!(display_byte(0.2140, &d), 127);
        // sRGB(0.2159) = 0.5017: 255 * 0.5017 = 127.9 rounds to 128.
        assert_eq!(display_byte(0.2159, &d), 128);
        // One stop down halves the value before the curve.
        let down = Display { exposure: -1.0, tone_map: ToneMap::Clamp };
        assert_eq!(display_byte(0.4318, &down), 128);
        assert_eq!(display_byte(f32::NAN, &d), 0);
        let r = Display { exposure: 0.0, tone_map: ToneMap::Reinhard };
        assert_eq!(display_byte(1.0, &r), display_byte(0.5, &d));
    }
}
