//! Phong materials: the reflectances of the notes (ka, kd, ks), the shininess exponent
//! n, mirror reflectivity kr, and which specular model to use.

use crate::Rgb;

/// The specular model.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Model {
    /// `max(R.V, 0)^n` with `R = reflect(-L, N)`.
    #[default]
    Phong,
    /// `max(N.H, 0)^n` with `H = normalize(L + V)`.
    Blinn,
}

/// What local illumination needs of a surface at one point (after texturing).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reflectance {
    /// Ambient reflectance, unitless.
    pub ka: Rgb,
    /// Diffuse reflectance, unitless.
    pub kd: Rgb,
    /// Specular reflectance, unitless.
    pub ks: Rgb,
    /// Phong exponent n >= 0.
    pub shininess: f32,
    pub model: Model,
}

impl Reflectance {
    /// A Lambertian surface with `ka = kd` and no highlight.
    pub fn diffuse(kd: Rgb) -> Self {
        Self { ka: kd, kd, ks: Rgb::BLACK, shininess: 1.0, model: Model::Phong }
    }

    /// True when no light at all can be reflected locally (no shadow ray is worth it).
    pub fn is_black(&self) -> bool {
        self.ka.is_black() && self.kd.is_black() && self.ks.is_black()
    }
}

/// A material: local reflectances plus mirror reflectivity.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub name: String,
    pub reflectance: Reflectance,
    /// Mirror reflectivity kr: the share of the reflected ray's radiance added.
    pub kr: Rgb,
}

impl Material {
    pub fn is_mirror(&self) -> bool {
        !self.kr.is_black()
    }
}

impl Default for Material {
    /// Grey plastic: kd 0.8, ks 0.2, n 32, no mirror.
    fn default() -> Self {
        Self {
            name: "default".into(),
            reflectance: Reflectance {
                ka: Rgb::grey(0.8),
                kd: Rgb::grey(0.8),
                ks: Rgb::grey(0.2),
                shininess: 32.0,
                model: Model::Phong,
            },
            kr: Rgb::BLACK,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn black_means_all_three_reflectances_black() {
        let black = Reflectance { ka: Rgb::BLACK, kd: Rgb::BLACK, ks: Rgb::BLACK, shininess: 1.0, model: Model::Phong };
        assert!(black.is_black());
        let some = Rgb::new(0.0, 0.0, 0.1);
        for r in
            [Reflectance { ka: some, ..black }, Reflectance { kd: some, ..black }, Reflectance { ks: some, ..black }]
        {
            assert!(!r.is_black(), "{r:?}");
        }
    }

    #[test]
    fn a_mirror_is_any_non_black_kr() {
        let m = Material::default();
        assert!(!m.is_mirror());
        assert!(Material { kr: Rgb::new(0.0, 0.1, 0.0), ..m }.is_mirror());
    }
}
