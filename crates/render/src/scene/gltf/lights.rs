//! Lights: KHR_lights_punctual point, spot and directional lights, checked, placed by
//! their node's transform, with the `whitted_light` per-term multipliers.

use glam::{Mat4, Vec3};
use gltf::khr_lights_punctual::Kind;
use whitted_shading::{Emitter, Light, PHOTOMETRIC, Rgb};

use super::Loader;
use crate::error::LoadError;

impl Loader<'_> {
    /// The light of node `what` placed by `world` (render from light), and its name.
    pub(super) fn light(
        &self,
        light: &gltf::khr_lights_punctual::Light,
        world: &Mat4,
        what: &str,
    ) -> Result<(Light, String), LoadError> {
        let name = light.name().map_or_else(|| format!("light {}", light.index()), str::to_string);
        let what = format!("{what} light {} '{name}'", light.index());
        let intensity = light.intensity();
        let color = Rgb::from_array(light.color());
        let non_negative = intensity >= 0.0 && color.r >= 0.0 && color.g >= 0.0 && color.b >= 0.0;
        if !(non_negative && intensity.is_finite() && color.is_finite()) {
            return Err(self.invalid(
                what,
                format!(
                    "intensity {intensity} and color [{}, {}, {}] must be finite and not negative",
                    color.r, color.g, color.b
                ),
            ));
        }
        let range = light.range();
        if range.is_some_and(|r| r.is_nan() || r <= 0.0) {
            return Err(self.invalid(what, format!("range {} must be positive", range.unwrap_or_default())));
        }
        let position = world.transform_point3(Vec3::ZERO);
        let direction = world.transform_vector3(Vec3::NEG_Z).normalize_or_zero();
        let emitter = match light.kind() {
            Kind::Point => Emitter::Point { position, range },
            Kind::Directional => Emitter::Directional { direction },
            Kind::Spot { inner_cone_angle, outer_cone_angle } => {
                if !(0.0..=std::f32::consts::FRAC_PI_2).contains(&outer_cone_angle)
                    || !(0.0..=outer_cone_angle).contains(&inner_cone_angle)
                {
                    return Err(self.invalid(what, format!("spot cone angles inner {inner_cone_angle}, outer {outer_cone_angle} need 0 <= inner <= outer <= pi/2")));
                }
                Emitter::Spot {
                    position,
                    direction,
                    cos_inner: inner_cone_angle.cos(),
                    cos_outer: outer_cone_angle.cos(),
                    range,
                }
            }
        };
        if !position.is_finite() || direction == Vec3::ZERO {
            return Err(self.invalid(what, "the light's node transform is degenerate"));
        }
        let mut l = Light::from_emitter(emitter, color * intensity);
        // Candela and lux: Viewer-unit materials see the light in watts.
        l.watts_per_unit = PHOTOMETRIC;
        self.apply_light_extras(light.extras(), &what, &mut l, color * intensity)?;
        Ok((l, name))
    }
}

#[cfg(test)]
mod tests {
    use super::super::load_slice;
    use super::super::test_files::{triangle_file, world};
    use crate::camera::Projection;
    use glam::Vec3;
    use whitted_shading::{Emitter, Rgb};

    #[test]
    fn cameras_and_lights_take_their_node_transforms() {
        // Rotation of 90 degrees about +X maps -Z to +Y: the light shines up, the camera
        // looks up.
        let q = std::f32::consts::FRAC_1_SQRT_2;
        let nodes = format!(
            r#"[{{"mesh": 0, "children": [1, 2]}},
               {{"camera": 0, "translation": [0, 0, 5], "rotation": [{q}, 0, 0, {q}]}},
               {{"rotation": [{q}, 0, 0, {q}], "translation": [1, 2, 3],
                 "extensions": {{"KHR_lights_punctual": {{"light": 0}}}}}}]"#
        );
        let extra = r#", "cameras": [{"type": "perspective", "perspective": {"yfov": 0.5, "znear": 0.1, "aspectRatio": 2.0}}],
            "extensionsUsed": ["KHR_lights_punctual"],
            "extensions": {"KHR_lights_punctual": {"lights": [
                {"type": "spot", "color": [1, 0.5, 0.25], "intensity": 4, "range": 10,
                 "spot": {"innerConeAngle": 0.1, "outerConeAngle": 0.2},
                 "extras": {"whitted_light": {"ambient": 0.5, "specular": [0, 1, 0]}}}]}}"#;
        let scene = load_slice(&triangle_file(&nodes, extra), "t.gltf", None).unwrap();
        let cam = &scene.cameras[0];
        assert!((cam.forward - Vec3::Y).length() < 1e-6);
        assert_eq!((cam.projection, cam.aspect_ratio), (Projection::Perspective { yfov: 0.5 }, Some(2.0)));
        let light = &scene.lights[0];
        let Emitter::Spot { position, direction, range, .. } = light.emitter else { panic!("a spot light") };
        assert!((world(&scene, position) - Vec3::new(1.0, 2.0, 3.0)).length() < 1e-6);
        assert!((direction - Vec3::Y).length() < 1e-6);
        assert_eq!(range, Some(10.0));
        assert_eq!(light.diffuse, Rgb::new(4.0, 2.0, 1.0));
        assert_eq!(light.ambient, Rgb::new(2.0, 1.0, 0.5));
        assert_eq!(light.specular, Rgb::new(0.0, 2.0, 0.0));
    }
}
