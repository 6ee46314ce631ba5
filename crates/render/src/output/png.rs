//! PNG output: 8-bit sRGB, after exposure and a tone map.
//!
//! `display = encode_srgb(tone_map(linear * 2^exposure))`, where `tone_map` is
//! - `clamp` (default): `min(x, 1)` per channel, so values up to 1 are shown exactly;
//! - `reinhard`: `x / (1 + x)` per channel, which keeps detail in highlights.
//!
//! Alpha is not written: pixels that miss show the scene's background color.

use image::{ImageBuffer, Rgb as PngRgb};

use super::{Display, MAX_STOPS};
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

/// The key value of an average scene: middle grey (Reinhard, Stark, Shirley and
/// Ferwerda, "Photographic Tone Reproduction for Digital Images", SIGGRAPH 2002).
pub const MIDDLE_GREY: f64 = 0.18;

/// The share of the metered pixels that [`auto_exposure`] lets rise above 1 (and so clip
/// under the default tone map).
pub const CLIPPED_SHARE: f64 = 0.01;

/// The exposure in stops that brings the log-average luminance of the image to
/// [`MIDDLE_GREY`], as a camera's meter does (Reinhard et al. 2002, eq. 1): `log2(0.18 /
/// exp(mean(ln L)))` over the pixels whose luminance `L` (Rec. 709: `0.2126 R + 0.7152
/// G + 0.0722 B`) is finite and above zero; but no more than brings the brightest
/// [`CLIPPED_SHARE`] of them to 1, so that an image of mostly dark pixels with a few
/// bright ones (a smooth metal under one light: the lobe's faint tail everywhere, its
/// highlight in a few pixels) is not turned white. Black pixels (the background, full
/// shadow) are left out instead of offset by a small δ, so the result is the same for a
/// scene in any units: scaling every value by `s` shifts it by exactly `-log2(s)`. 0 for
/// an image with no such pixel; clamped to ±[`MAX_STOPS`].
pub fn auto_exposure(film: &Film) -> f32 {
    let mut lit: Vec<f64> = film.colors().map(|c| c.luminance() as f64).filter(|l| l.is_finite() && *l > 0.0).collect();
    if lit.is_empty() {
        return 0.0;
    }
    let log_average = (lit.iter().map(|l| l.ln()).sum::<f64>() / lit.len() as f64).exp();
    let keyed = (MIDDLE_GREY / log_average).log2();
    // The luminance below which all but the brightest CLIPPED_SHARE lie.
    let k = ((lit.len() as f64 * (1.0 - CLIPPED_SHARE)) as usize).min(lit.len() - 1);
    let (_, &mut bright, _) = lit.select_nth_unstable_by(k, f64::total_cmp);
    let unclipped = (1.0 / bright).log2();
    (keyed.min(unclipped) as f32).clamp(-MAX_STOPS, MAX_STOPS)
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
    use whitted_shading::Rgb;

    /// Middle grey everywhere needs no change; a quarter of it needs two stops up; a
    /// two-level image's log-average is the geometric mean of its levels; black and
    /// non-finite pixels are left out; scaling the image by 1000 shifts the exposure by
    /// log2(1000); the brightest 1% are not pushed past 1.
    #[test]
    fn auto_exposure_keys_the_log_average_to_middle_grey() {
        let film = |values: &[f32]| {
            let mut f = Film::new(values.len() as u32, 1);
            for (x, &v) in values.iter().enumerate() {
                f.set(x as u32, 0, crate::film::PixelValue { color: Rgb::grey(v), ..Default::default() });
            }
            f
        };
        assert!(auto_exposure(&film(&[0.18, 0.18])).abs() < 1e-6);
        assert!((auto_exposure(&film(&[0.045, 0.045, 0.0])) - 2.0).abs() < 1e-6);
        // Geometric mean of 0.02 and 0.08 is 0.04: log2(0.18 / 0.04) = 2.1699...
        let two = auto_exposure(&film(&[0.02, 0.08, f32::NAN, f32::INFINITY]));
        assert!((two as f64 - (0.18f64 / 0.04).log2()).abs() < 1e-6, "{two}");
        let bright = auto_exposure(&film(&[20.0, 80.0]));
        assert!((two - bright - 1000f32.log2()).abs() < 1e-4, "{two} {bright}");
        assert_eq!(auto_exposure(&film(&[0.0, 0.0])), 0.0);
        // 99 pixels at 1e-6 and one at 0.5: the log-average would ask +17.2 stops, which
        // would put the bright pixel at 8e4; the brightest 1% (that pixel) is kept at 1
        // instead: +1 stop.
        let mut metal = vec![1e-6f32; 99];
        metal.push(0.5);
        assert!((auto_exposure(&film(&metal)) - 1.0).abs() < 1e-6, "{}", auto_exposure(&film(&metal)));
    }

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
