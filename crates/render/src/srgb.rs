//! The sRGB transfer curves (IEC 61966-2-1): decoding 8-bit base-color textures to
//! linear values, and encoding linear values for PNG output.

/// The sRGB decoding curve on [0, 1]: an encoded value to linear.
pub fn srgb_to_linear(v: f32) -> f32 {
    if v <= 0.04045 { v / 12.92 } else { ((v + 0.055) / 1.055).powf(2.4) }
}

/// The sRGB encoding curve on [0, 1]: a linear value to encoded.
pub fn linear_to_srgb(v: f32) -> f32 {
    if v <= 0.0031308 { 12.92 * v } else { 1.055 * v.powf(1.0 / 2.4) - 0.055 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decoding_end_points_and_mid_grey() {
        assert_eq!(srgb_to_linear(0.0), 0.0);
        assert!((srgb_to_linear(1.0) - 1.0).abs() < 1e-6);
        // ((0.5 + 0.055) / 1.055)^2.4 = 0.214041
        assert!((srgb_to_linear(0.5) - 0.214041).abs() < 1e-6);
    }

    #[test]
    fn the_curves_invert_each_other() {
        // Both pieces: below the linear segment's end (0.04045 encoded) and above it.
        for i in 0..=100 {
            let v = i as f32 / 100.0;
            assert!((linear_to_srgb(srgb_to_linear(v)) - v).abs() < 2e-6, "at {v}");
        }
        // 1.055 * 0.5^(1/2.4) - 0.055 = 0.735357
        assert!((linear_to_srgb(0.5) - 0.735357).abs() < 1e-6);
        assert!((linear_to_srgb(0.001) - 0.01292).abs() < 1e-9);
    }
}
