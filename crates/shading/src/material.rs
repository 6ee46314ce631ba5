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

/// How a surface's reflectances meet light: the two interpretations of
/// ../shared/BRIEF.md ("Units"), chosen per material.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Units {
    /// The notes' Phong: a light's color × intensity used as is, `kd max(N.L, 0)` and
    /// `ks spec` with no 1/π (explicit `whitted_phong` materials, every scene of the
    /// notes, POV-Ray's convention).
    #[default]
    Classic,
    /// As glTF viewers and Cycles light a metallic-roughness material: the light's
    /// intensity converted to watts ([`crate::Light::watts_per_unit`]: 1/683 for
    /// KHR_lights_punctual's candela and lux), the Lambert BRDF `kd/π` per unit
    /// irradiance, and the specular lobe energy-normalised as a BRDF times `N.L`:
    /// `ks (n+2)/(2π) max(R.V,0)^n` (Phong) or `ks (n+8)/(8π) max(N.H,0)^n` (Blinn).
    Viewer,
    /// The notes' Phong read as a BRDF (`--brdf`): the Lambert `kd/π` and the
    /// energy-normalised lobe times `N.L` as in [`Units::Viewer`], with the light's
    /// color × intensity as it stands (no conversion to watts).
    Normalised,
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
    pub units: Units,
}

impl Reflectance {
    /// A Lambertian surface with `ka = kd` and no highlight.
    pub fn diffuse(kd: Rgb) -> Self {
        Self { ka: kd, kd, ks: Rgb::BLACK, shininess: 1.0, model: Model::Phong, units: Units::Classic }
    }

    /// True when no light at all can be reflected locally (no shadow ray is worth it).
    pub fn is_black(&self) -> bool {
        self.ka.is_black() && self.kd.is_black() && self.ks.is_black()
    }
}

/// A material: local reflectances plus mirror reflectivity, and what it transmits.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub name: String,
    pub reflectance: Reflectance,
    /// Mirror reflectivity kr: the share of the reflected ray's radiance added.
    pub kr: Rgb,
    /// The smooth dielectric the material is, in part or whole, or `None` for an opaque
    /// one.
    pub transmission: Option<Transmission>,
}

impl Material {
    pub fn is_mirror(&self) -> bool {
        !self.kr.is_black()
    }
}

/// The smooth dielectric part of a material (docs/refraction.md): `factor` of the light
/// that meets the surface meets a dielectric interface of index `ior`, which reflects
/// the Fresnel share `F` of it and transmits the rest, tinted: the reflected ray's
/// weight is `kr + factor F`, the transmitted ray's `factor (1 - F) tint` (Whitted's
/// kt, split by Fresnel).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transmission {
    /// The dielectric's share of the surface, in (0, 1]: glTF's transmissionFactor.
    pub factor: f32,
    /// The color the transmitted light takes on crossing the surface (glTF: the base
    /// color).
    pub tint: Rgb,
    /// The index of refraction inside (>= 1); the outside is what the ray is in.
    pub ior: f32,
    /// A thin wall (glTF without KHR_materials_volume): rays pass straight through it,
    /// unbent, and enter no medium.
    pub thin: bool,
    /// Beer-Lambert absorption inside a solid (KHR_materials_volume): light that travels
    /// `d` inside is multiplied by `attenuation_color^(d / attenuation_distance)`.
    pub attenuation_color: Rgb,
    /// Infinite for no absorption.
    pub attenuation_distance: f32,
}

impl Transmission {
    /// Clear glass of index `ior`, all of the surface, no absorption.
    pub fn glass(ior: f32) -> Self {
        Self {
            factor: 1.0,
            tint: Rgb::WHITE,
            ior,
            thin: false,
            attenuation_color: Rgb::WHITE,
            attenuation_distance: f32::INFINITY,
        }
    }

    /// Whitted's kt: what the surface passes of the light that crosses it, before
    /// Fresnel (`factor × tint`).
    pub fn kt(&self) -> Rgb {
        self.tint * self.factor
    }

    /// What travelling `distance` inside the medium leaves of light: `attenuation_color
    /// ^ (distance / attenuation_distance)` per channel (1 without absorption).
    pub fn absorbed(&self, distance: f32) -> Rgb {
        if self.attenuation_distance == f32::INFINITY || self.attenuation_color == Rgb::WHITE {
            return Rgb::WHITE;
        }
        let e = distance / self.attenuation_distance;
        self.attenuation_color.map(|c| c.powf(e))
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
                units: Units::Classic,
            },
            kr: Rgb::BLACK,
            transmission: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn black_means_all_three_reflectances_black() {
        let black = Reflectance::diffuse(Rgb::BLACK);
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
