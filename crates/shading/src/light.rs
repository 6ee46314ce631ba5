//! Lights: point, directional and spot, each emitting separate ambient, diffuse and
//! specular colors (OpenGL-style; glTF lights give one color for diffuse and specular).
//!
//! Colors are `color x intensity`: for point and spot lights the intensity that arrives
//! at 1 m (candela in KHR_lights_punctual), falling off with 1/d^2 and windowed smoothly
//! to zero at `range`; for directional lights the illuminance (lux), without falloff.

use glam::Vec3;

use crate::Rgb;

/// Where light comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Emitter {
    /// Emits equally in all directions from `position`.
    Point { position: Vec3, range: Option<f32> },
    /// Parallel light travelling along the unit vector `direction`.
    Directional { direction: Vec3 },
    /// A point light limited to a cone around the unit vector `direction`, full inside
    /// `cos_inner` and fading to zero at `cos_outer` (KHR_lights_punctual's falloff).
    Spot { position: Vec3, direction: Vec3, cos_inner: f32, cos_outer: f32, range: Option<f32> },
}

/// How a point or spot light falls off with distance (`--falloff`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Falloff {
    /// KHR_lights_punctual: `1/d²`, windowed to zero at the light's `range` by
    /// `clamp(1 - (d/range)⁴, 0, 1)`.
    #[default]
    Khr,
    /// The physical `1/d²`, the light's `range` ignored (Mitsuba, Cycles).
    InverseSquare,
    /// No falloff at all, `range` ignored: the notes' simplest model and POV-Ray's
    /// default (a `light_source` without `fade_power`).
    None,
}

impl Falloff {
    /// The name `--falloff` takes.
    pub fn name(self) -> &'static str {
        match self {
            Falloff::Khr => "khr",
            Falloff::InverseSquare => "inverse-square",
            Falloff::None => "none",
        }
    }
}

impl Cone {
    /// The name `--spot` takes.
    pub fn name(self) -> &'static str {
        match self {
            Cone::Khr => "khr",
            Cone::Smoothstep => "smoothstep",
            Cone::Povray => "povray",
        }
    }
}

/// How a spot light's cone fades from its inner to its outer angle (`--spot`), with
/// `t` linear in the cosine of the angle from the axis, 0 at the outer angle and 1 at
/// the inner.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Cone {
    /// KHR_lights_punctual: `t²`.
    #[default]
    Khr,
    /// `t² (3 - 2t)` (three.js; RenderMan's `spotlight` shader).
    Smoothstep,
    /// POV-Ray's `spotlight` at its default `tightness 0`: the same `t² (3 - 2t)`
    /// (`cubic_spline` in its `lightsource.cpp`), between `falloff` (outer) and
    /// `radius` (inner).
    Povray,
}

/// A light with its three emitted colors.
#[derive(Clone, Debug, PartialEq)]
pub struct Light {
    pub emitter: Emitter,
    /// Emitted ambient light (multiplies ka; attenuated but never shadowed).
    pub ambient: Rgb,
    /// I_d of the notes (multiplies kd).
    pub diffuse: Rgb,
    /// I_s of the notes (multiplies ks).
    pub specular: Rgb,
    /// Watts per unit of the colors above, for [`crate::Units::Viewer`] surfaces:
    /// [`PHOTOMETRIC`] for a KHR_lights_punctual light (candela, lux), 1 for a light
    /// given in watts already (whitted's default light). Classic surfaces ignore it.
    pub watts_per_unit: f32,
    /// Its falloff with distance.
    pub falloff: Falloff,
    /// Its cone's edge, for a spot light.
    pub cone: Cone,
}

/// Watts per lumen: 1/683, the luminous efficacy that defines the candela (555 nm), and
/// the factor Blender's glTF exporter and importer convert with.
pub const PHOTOMETRIC: f32 = 1.0 / 683.0;

/// One light as seen from one point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightSample {
    /// Unit vector from the point toward the light.
    pub to_light: Vec3,
    /// Distance to the light; infinite for directional lights.
    pub distance: f32,
    /// Falloff times cone factor, in (0, inf).
    pub attenuation: f32,
}

impl Light {
    /// A point light with the same diffuse and specular intensity and no ambient.
    pub fn point(position: Vec3, intensity: Rgb) -> Self {
        Self::from_emitter(Emitter::Point { position, range: None }, intensity)
    }

    /// A directional light travelling along `direction` (normalized here).
    pub fn directional(direction: Vec3, illuminance: Rgb) -> Self {
        Self::from_emitter(Emitter::Directional { direction: direction.normalize() }, illuminance)
    }

    /// A spot light with cone half-angles in radians (`inner <= outer`).
    pub fn spot(position: Vec3, direction: Vec3, inner: f32, outer: f32, intensity: Rgb) -> Self {
        let emitter = Emitter::Spot {
            position,
            direction: direction.normalize(),
            cos_inner: inner.cos(),
            cos_outer: outer.cos(),
            range: None,
        };
        Self::from_emitter(emitter, intensity)
    }

    /// A light emitting `color` for diffuse and specular and no ambient.
    pub fn from_emitter(emitter: Emitter, color: Rgb) -> Self {
        Self {
            emitter,
            ambient: Rgb::BLACK,
            diffuse: color,
            specular: color,
            watts_per_unit: 1.0,
            falloff: Falloff::Khr,
            cone: Cone::Khr,
        }
    }

    /// The light as seen from `point`, or `None` where it contributes nothing: outside
    /// the cone, at or beyond `range`, or exactly at the point (where 1/d^2 has no value).
    pub fn sample(&self, point: Vec3) -> Option<LightSample> {
        match self.emitter {
            Emitter::Directional { direction } => {
                Some(LightSample { to_light: -direction, distance: f32::INFINITY, attenuation: 1.0 })
            }
            Emitter::Point { position, range } => {
                let (to_light, distance) = toward(point, position)?;
                let attenuation = self.distance_falloff(distance, range)?;
                Some(LightSample { to_light, distance, attenuation })
            }
            Emitter::Spot { position, direction, cos_inner, cos_outer, range } => {
                let (to_light, distance) = toward(point, position)?;
                let cos_angle = direction.dot(-to_light);
                let cone = match self.cone {
                    Cone::Khr => spot_falloff(cos_angle, cos_inner, cos_outer),
                    Cone::Smoothstep | Cone::Povray => spot_smoothstep(cos_angle, cos_inner, cos_outer),
                };
                if cone <= 0.0 {
                    return None;
                }
                let attenuation = self.distance_falloff(distance, range)? * cone;
                Some(LightSample { to_light, distance, attenuation })
            }
        }
    }

    /// The falloff at `distance` by [`Light::falloff`], or `None` where the light
    /// gives nothing (at or beyond `range` under [`Falloff::Khr`]).
    fn distance_falloff(&self, distance: f32, range: Option<f32>) -> Option<f32> {
        match self.falloff {
            Falloff::Khr => distance_falloff(distance, range),
            Falloff::InverseSquare => distance_falloff(distance, None),
            Falloff::None => Some(1.0),
        }
    }

    /// The light's position, for point and spot lights.
    pub fn position(&self) -> Option<Vec3> {
        match self.emitter {
            Emitter::Point { position, .. } | Emitter::Spot { position, .. } => Some(position),
            Emitter::Directional { .. } => None,
        }
    }
}

fn toward(point: Vec3, position: Vec3) -> Option<(Vec3, f32)> {
    let d = position - point;
    let distance = d.length();
    (distance > 0.0 && distance.is_finite()).then(|| (d / distance, distance))
}

/// The smallest light distance whitted uses in `1/d^2`: closer lights count as this far.
/// 1e-15 m keeps `1/d^2` at most 1e30, finite in f32, and is far below any scene scale a
/// renderer meets (a surface 1e-6 m from a light in a scene scaled by 1e-6 is still
/// 1e-12 m away).
pub const MIN_LIGHT_DISTANCE: f32 = 1e-15;

/// `1/d^2` with `d` at least [`MIN_LIGHT_DISTANCE`], windowed by KHR_lights_punctual's
/// `clamp(1 - (d/range)^4, 0, 1)`. `None` at and beyond `range`.
pub fn distance_falloff(distance: f32, range: Option<f32>) -> Option<f32> {
    let window = match range {
        Some(range) => (1.0 - (distance / range).powi(4)).clamp(0.0, 1.0),
        None => 1.0,
    };
    let d = distance.max(MIN_LIGHT_DISTANCE);
    (window > 0.0).then(|| window / (d * d))
}

/// KHR_lights_punctual's smooth cone: linear in the cosine between `cos_outer` and
/// `cos_inner` (their difference clamped to at least 0.001), then squared.
pub fn spot_falloff(cos_angle: f32, cos_inner: f32, cos_outer: f32) -> f32 {
    let scale = 1.0 / (cos_inner - cos_outer).max(0.001);
    let offset = -cos_outer * scale;
    let t = (cos_angle * scale + offset).clamp(0.0, 1.0);
    t * t
}

/// The smoothstep cone: `t² (3 - 2t)` with `t` linear in the cosine from `cos_outer`
/// (0) to `cos_inner` (1), their difference clamped to at least 0.001 as for the KHR
/// form.
pub fn spot_smoothstep(cos_angle: f32, cos_inner: f32, cos_outer: f32) -> f32 {
    let t = ((cos_angle - cos_outer) / (cos_inner - cos_outer).max(0.001)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `--falloff`: at 4 m from a light of range 5, KHR's window (1 - (4/5)⁴)/16, the
    /// plain 1/16, or 1; beyond the range KHR gives nothing and the others go on.
    #[test]
    fn falloff_models() {
        let mut light = Light::from_emitter(Emitter::Point { position: Vec3::ZERO, range: Some(5.0) }, Rgb::WHITE);
        let at = |light: &Light, d: f32| light.sample(Vec3::new(d, 0.0, 0.0)).map(|s| s.attenuation);
        let window = 1.0 - (4.0f32 / 5.0).powi(4);
        assert_eq!(at(&light, 4.0), Some(window / 16.0));
        assert_eq!(at(&light, 6.0), None);
        light.falloff = Falloff::InverseSquare;
        assert_eq!((at(&light, 4.0), at(&light, 6.0)), (Some(1.0 / 16.0), Some(1.0 / 36.0)));
        light.falloff = Falloff::None;
        assert_eq!((at(&light, 4.0), at(&light, 60.0)), (Some(1.0), Some(1.0)));
    }

    /// `--spot`: halfway in cosine between the outer and inner angles (t = 1/2), KHR's
    /// t² = 1/4, smoothstep's t² (3 - 2t) = 1/2 (POV-Ray's the same); full inside the
    /// inner angle and nothing outside the outer for all.
    #[test]
    fn spot_cone_models() {
        let (inner, outer) = (0.2f32, 0.6f32);
        let mut light = Light::spot(Vec3::ZERO, Vec3::NEG_Z, inner, outer, Rgb::WHITE);
        let cos_mid = 0.5 * (inner.cos() + outer.cos());
        let mid = Vec3::new((1.0 - cos_mid * cos_mid).sqrt(), 0.0, -cos_mid);
        let at = |light: &Light, p: Vec3| light.sample(p).map(|s| s.attenuation);
        let close = |got: Option<f32>, want: f32| assert!((got.unwrap() - want).abs() < 1e-4, "{got:?} against {want}");
        close(at(&light, mid), 0.25);
        for cone in [Cone::Smoothstep, Cone::Povray] {
            light.cone = cone;
            close(at(&light, mid), 0.5);
            close(at(&light, Vec3::NEG_Z), 1.0);
            assert_eq!(at(&light, Vec3::new(1.0, 0.0, -1.0)), None, "outside 0.6 rad");
        }
    }

    #[test]
    fn point_light_falls_off_with_inverse_square() {
        let light = Light::point(Vec3::new(0.0, 3.0, 4.0), Rgb::WHITE);
        let s = light.sample(Vec3::ZERO).unwrap();
        assert_eq!(s.distance, 5.0);
        assert_eq!(s.attenuation, 1.0 / 25.0);
        assert!((s.to_light - Vec3::new(0.0, 0.6, 0.8)).length() < 1e-7);
    }

    #[test]
    fn range_window_matches_khr_formula() {
        // d = 1, range = 2: (1 - (1/2)^4) / 1 = 0.9375.
        assert_eq!(distance_falloff(1.0, Some(2.0)), Some(0.9375));
        assert_eq!(distance_falloff(2.0, Some(2.0)), None);
        assert_eq!(distance_falloff(3.0, Some(2.0)), None);
    }

    /// A surface exactly at `range` gets nothing, just inside a little; a light
    /// 1e-20 m away counts as 1e-15 m away, so 1/d^2 stays finite.
    #[test]
    fn falloff_at_range_and_singular_distance() {
        assert_eq!(distance_falloff(5.0, Some(5.0)), None);
        let inside = distance_falloff(5.0 * (1.0 - 1e-6), Some(5.0)).unwrap();
        assert!(inside > 0.0 && inside < 1e-6, "{inside}");
        assert_eq!(distance_falloff(1e-20, None), Some(1e30));
        assert_eq!(distance_falloff(1e-6, None), Some(1.0 / (1e-6f32 * 1e-6)));
    }

    /// Inner == outer (KHR clamps the difference to 0.001) is a hard but finite
    /// edge, reaching full strength 0.001 in cosine inside the cone; a cone of angle 0
    /// therefore lights nothing, as KHR's reference formula gives.
    #[test]
    fn spot_with_equal_cone_angles() {
        let c = 20f32.to_radians().cos();
        assert_eq!(spot_falloff(1.0, c, c), 1.0);
        assert_eq!(spot_falloff(c - 1e-3, c, c), 0.0);
        for i in 0..=1000 {
            let cos = c - 0.002 + 0.004 * i as f32 / 1000.0;
            let v = spot_falloff(cos, c, c);
            assert!((0.0..=1.0).contains(&v), "spot_falloff({cos}) = {v}");
        }
        assert_eq!(spot_falloff(1.0, 1.0, 1.0), 0.0);
    }

    #[test]
    fn spot_cone_is_full_inside_zero_outside_smooth_between() {
        let (ci, co) = (20f32.to_radians().cos(), 30f32.to_radians().cos());
        assert_eq!(spot_falloff(1.0, ci, co), 1.0);
        assert_eq!(spot_falloff(35f32.to_radians().cos(), ci, co), 0.0);
        let mid = spot_falloff(((ci + co) / 2.0).clamp(-1.0, 1.0), ci, co);
        assert!((mid - 0.25).abs() < 1e-5, "{mid}");
    }

    #[test]
    fn directional_light_has_no_falloff() {
        let light = Light::directional(Vec3::new(0.0, -2.0, 0.0), Rgb::WHITE);
        let s = light.sample(Vec3::new(1e6, 0.0, 0.0)).unwrap();
        assert_eq!((s.to_light, s.distance, s.attenuation), (Vec3::Y, f32::INFINITY, 1.0));
    }

    #[test]
    fn light_at_the_point_contributes_nothing() {
        assert!(Light::point(Vec3::ONE, Rgb::WHITE).sample(Vec3::ONE).is_none());
    }

    /// A spot light 2 m above the floor pointing down, cone 20 to 30 degrees: straight
    /// below, 1/4 in full; at 25 degrees off its axis, the cone's smooth edge
    /// (`spot_falloff`) times 1/d^2; outside the cone, nothing.
    #[test]
    fn spot_light_sample_is_falloff_times_cone() {
        let light =
            Light::spot(Vec3::new(0.0, 2.0, 0.0), Vec3::NEG_Y, 20f32.to_radians(), 30f32.to_radians(), Rgb::WHITE);
        let below = light.sample(Vec3::ZERO).unwrap();
        assert_eq!((below.to_light, below.distance, below.attenuation), (Vec3::Y, 2.0, 0.25));
        let p = Vec3::new(2.0 * 25f32.to_radians().tan(), 0.0, 0.0);
        let s = light.sample(p).unwrap();
        let d = (Vec3::new(0.0, 2.0, 0.0) - p).length();
        let cone = spot_falloff(25f32.to_radians().cos(), 20f32.to_radians().cos(), 30f32.to_radians().cos());
        assert!(cone > 0.1 && cone < 0.9, "{cone}");
        assert!((s.attenuation - cone / (d * d)).abs() < 1e-6, "{} against {}", s.attenuation, cone / (d * d));
        assert!(light.sample(Vec3::new(2.0 * 35f32.to_radians().tan(), 0.0, 0.0)).is_none());
        // Above the light, behind its cone.
        assert!(light.sample(Vec3::new(0.0, 3.0, 0.0)).is_none());
    }

    #[test]
    fn positions_of_point_and_spot_lights() {
        let p = Vec3::new(1.0, 2.0, 3.0);
        assert_eq!(Light::point(p, Rgb::WHITE).position(), Some(p));
        assert_eq!(Light::spot(p, Vec3::Y, 0.1, 0.2, Rgb::WHITE).position(), Some(p));
        assert_eq!(Light::directional(Vec3::Y, Rgb::WHITE).position(), None);
    }
}
