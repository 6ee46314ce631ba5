//! The `extras` whitted reads (docs/materials.md): `whitted_phong` on materials,
//! `whitted_light` on KHR lights, `whitted` and `whitted_analytic` on scenes.

use serde_json::Value;
use whitted_shading::{Material, Model, Rgb};

use super::Loader;
use crate::error::LoadError;
use crate::scene::Scene;

impl Loader<'_> {
    pub(super) fn scene_extras(&self, gscene: &gltf::Scene, scene: &mut Scene) -> Result<(), LoadError> {
        let Some(extras) = self.extras(gscene.extras(), "scene")? else { return Ok(()) };
        if let Some(a) = extras.get("whitted_analytic") {
            let what = "scene extras.whitted_analytic";
            let sphere = a.get("sphere").ok_or_else(|| self.invalid(what, "it names no sphere"))?;
            let center = sphere
                .get("center")
                .and_then(Value::as_array)
                .filter(|c| c.len() == 3)
                .and_then(|c| c.iter().map(Value::as_f64).collect::<Option<Vec<f64>>>())
                .filter(|c| c.iter().all(|v| v.is_finite()))
                .ok_or_else(|| self.invalid(what, "sphere.center must be three finite numbers"))?;
            let radius = sphere
                .get("radius")
                .and_then(Value::as_f64)
                .filter(|r| r.is_finite() && *r > 0.0)
                .ok_or_else(|| self.invalid(what, "sphere.radius must be a positive number"))?;
            scene.analytic_sphere = Some(crate::scene::AnalyticSphere {
                center: glam::DVec3::new(center[0], center[1], center[2]),
                radius,
            });
        }
        let Some(w) = extras.get("whitted") else { return Ok(()) };
        let what = "scene extras.whitted";
        if let Some(a) = color_field(w, "ambient").map_err(|e| self.invalid(what, e))? {
            scene.ambient = a;
        }
        if let Some(b) = color_field(w, "background").map_err(|e| self.invalid(what, e))? {
            scene.background = b;
        }
        let dim = |key: &str| -> Result<Option<u32>, LoadError> {
            match w.get(key) {
                None => Ok(None),
                Some(v) => match v.as_u64() {
                    Some(n) if (1..=65536).contains(&n) => Ok(Some(n as u32)),
                    _ => Err(self.invalid(what, format!("{key} must be a whole number from 1 to 65536, not {v}"))),
                },
            }
        };
        scene.resolution = (dim("width")?, dim("height")?);
        Ok(())
    }

    pub(super) fn extras(&self, extras: &gltf::json::Extras, what: &str) -> Result<Option<Value>, LoadError> {
        match extras {
            None => Ok(None),
            Some(raw) => serde_json::from_str(raw.get())
                .map(Some)
                .map_err(|e| self.invalid(what, format!("extras are not valid JSON: {e}"))),
        }
    }
}

/// `extras.whitted_phong` overrides; `ka` follows the final `kd` unless given.
pub(super) fn apply_phong_extras(material: &mut Material, phong: &Value) -> Result<(), String> {
    let r = &mut material.reflectance;
    let ka = color_field(phong, "ka")?;
    if let Some(kd) = color_field(phong, "kd")? {
        r.kd = kd;
        r.ka = kd;
    }
    if let Some(ka) = ka {
        r.ka = ka;
    }
    if let Some(ks) = color_field(phong, "ks")? {
        r.ks = ks;
    }
    if let Some(kr) = color_field(phong, "kr")? {
        material.kr = kr;
    }
    if let Some(n) = phong.get("shininess") {
        match n.as_f64() {
            Some(n) if n >= 0.0 && n.is_finite() => r.shininess = n as f32,
            _ => return Err(format!("shininess must be a number >= 0, not {n}")),
        }
    }
    if let Some(model) = phong.get("model") {
        r.model = match model.as_str() {
            Some("phong") => Model::Phong,
            Some("blinn") | Some("blinn-phong") => Model::Blinn,
            _ => return Err(format!("model must be \"phong\" or \"blinn\", not {model}")),
        };
    }
    Ok(())
}

/// A color field: `[r, g, b]` or one number for grey; finite and not negative.
pub(super) fn color_field(object: &Value, key: &str) -> Result<Option<Rgb>, String> {
    let Some(v) = object.get(key) else { return Ok(None) };
    let bad = || format!("{key} must be a number or [r, g, b] of numbers >= 0, not {v}");
    let color = match v {
        Value::Number(n) => Rgb::grey(n.as_f64().ok_or_else(bad)? as f32),
        Value::Array(a) if a.len() == 3 => {
            let c: Option<Vec<f32>> = a.iter().map(|x| x.as_f64().map(|x| x as f32)).collect();
            let c = c.ok_or_else(bad)?;
            Rgb::new(c[0], c[1], c[2])
        }
        _ => return Err(bad()),
    };
    if !color.is_finite() || color.r < 0.0 || color.g < 0.0 || color.b < 0.0 {
        return Err(bad());
    }
    Ok(Some(color))
}

#[cfg(test)]
mod tests {
    use super::super::load_slice;
    use super::super::materials::material_from_pbr;
    use super::super::test_files::{TRIANGLE, gltf_with};
    use super::*;
    use glam::DVec3;

    /// A triangle whose material, light and scene carry the given `extras` (JSON, or ""
    /// for none).
    fn extras_file(material: &str, light: &str, scene: &str) -> Vec<u8> {
        let extras = |e: &str| if e.is_empty() { String::new() } else { format!(r#", "extras": {e}"#) };
        let (material, light, scene) = (extras(material), extras(light), extras(scene));
        gltf_with(
            &TRIANGLE,
            &[],
            &format!(
                r#""scene": 0, "scenes": [{{"nodes": [0] {scene}}}],
                "nodes": [{{"mesh": 0, "extensions": {{"KHR_lights_punctual": {{"light": 0}}}}}}],
                "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}, "material": 0}}]}}],
                "materials": [{{"name": "m" {material}}}],
                "extensionsUsed": ["KHR_lights_punctual"],
                "extensions": {{"KHR_lights_punctual": {{"lights": [{{"name": "l", "type": "point" {light}}}]}}}},
                "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                               "min": [0, 0, 0], "max": [1, 1, 0]}}],
                "bufferViews": [{{"buffer": 0, "byteLength": 36}}]"#
            ),
        )
    }

    /// The whole message for a file, or "ok".
    fn message(file: &[u8]) -> String {
        load_slice(file, "bad.gltf", None).map_or_else(|e| e.to_string(), |_| "ok".into())
    }

    fn check_material(extras: &str, expected: &str) {
        assert_eq!(message(&extras_file(extras, "", "")), expected, "material extras {extras}");
    }

    fn check_light(extras: &str, expected: &str) {
        assert_eq!(message(&extras_file("", extras, "")), expected, "light extras {extras}");
    }

    fn check_scene(extras: &str, expected: &str) {
        assert_eq!(message(&extras_file("", "", extras)), expected, "scene extras {extras}");
    }

    #[test]
    fn material_extras_messages() {
        let phong = "bad.gltf: material 0 'm' extras.whitted_phong";
        check_material(
            r#"{"whitted_phong": {"kd": [0.1, -1, 0.3]}}"#,
            &format!("{phong} kd must be a number or [r, g, b] of numbers >= 0, not [0.1,-1,0.3]"),
        );
        check_material(
            r#"{"whitted_phong": {"ka": "red"}}"#,
            &format!("{phong} ka must be a number or [r, g, b] of numbers >= 0, not \"red\""),
        );
        check_material(
            r#"{"whitted_phong": {"ks": [1, 2]}}"#,
            &format!("{phong} ks must be a number or [r, g, b] of numbers >= 0, not [1,2]"),
        );
        check_material(
            r#"{"whitted_phong": {"ks": [1, 2, 3, 4]}}"#,
            &format!("{phong} ks must be a number or [r, g, b] of numbers >= 0, not [1,2,3,4]"),
        );
        check_material(
            r#"{"whitted_phong": {"kr": null}}"#,
            &format!("{phong} kr must be a number or [r, g, b] of numbers >= 0, not null"),
        );
        check_material(
            r#"{"whitted_phong": {"kr": -0.5}}"#,
            &format!("{phong} kr must be a number or [r, g, b] of numbers >= 0, not -0.5"),
        );
        check_material(
            r#"{"whitted_phong": {"kd": [0.1, "x", 0.3]}}"#,
            &format!("{phong} kd must be a number or [r, g, b] of numbers >= 0, not [0.1,\"x\",0.3]"),
        );
        check_material(
            r#"{"whitted_phong": {"kd": {"r": 1}}}"#,
            &format!("{phong} kd must be a number or [r, g, b] of numbers >= 0, not {{\"r\":1}}"),
        );
        // 1e39 is finite in JSON but not as f32.
        check_material(
            r#"{"whitted_phong": {"kd": 1e39}}"#,
            &format!("{phong} kd must be a number or [r, g, b] of numbers >= 0, not 1e+39"),
        );
        // Fields are checked in the order ka, kd, ks, kr, shininess, model.
        check_material(
            r#"{"whitted_phong": {"kd": -1, "ka": -2}}"#,
            &format!("{phong} ka must be a number or [r, g, b] of numbers >= 0, not -2"),
        );
        check_material(
            r#"{"whitted_phong": {"model": 1, "shininess": -1}}"#,
            &format!("{phong} shininess must be a number >= 0, not -1"),
        );
        check_material(
            r#"{"whitted_phong": {"shininess": "high"}}"#,
            &format!("{phong} shininess must be a number >= 0, not \"high\""),
        );
        check_material(
            r#"{"whitted_phong": {"shininess": null}}"#,
            &format!("{phong} shininess must be a number >= 0, not null"),
        );
        check_material(
            r#"{"whitted_phong": {"model": "cook-torrance"}}"#,
            &format!("{phong} model must be \"phong\" or \"blinn\", not \"cook-torrance\""),
        );
        check_material(
            r#"{"whitted_phong": {"model": 3}}"#,
            &format!("{phong} model must be \"phong\" or \"blinn\", not 3"),
        );
        check_material(
            r#"{"whitted_phong": {"model": "Phong"}}"#,
            &format!("{phong} model must be \"phong\" or \"blinn\", not \"Phong\""),
        );
        // A number JSON cannot hold as f64, anywhere in the extras.
        check_material(
            r#"{"other": 1e400}"#,
            "bad.gltf: material 0 'm' extras are not valid JSON: number out of range at line 1 column 15",
        );
        // Unknown keys, and sections or extras that are not objects, are accepted.
        for ok in [
            r#"{"whitted_phong": {"kd": 0.5, "ka": [0, 0.1, 0.2], "ks": 1, "kr": 0, "shininess": 1e39, "model": "blinn-phong", "other": "x"}}"#,
            r#"{"whitted_phong": {"model": "blinn", "shininess": 0}}"#,
            r#"{"whitted_phong": 5}"#,
            r#"{"whitted_phong": [0.5, -1]}"#,
            r#"{"whitted_phong": null}"#,
            r#"{"whitted_phong": {}}"#,
            r#"{"whitted_light": {"ambient": -1}, "whitted": {"width": 0}}"#,
            "[1, 2]",
            "\"phong\"",
            "null",
        ] {
            check_material(ok, "ok");
        }
    }

    #[test]
    fn light_extras_messages() {
        let light = "bad.gltf: node 0 light 0 'l' extras.whitted_light";
        check_light(
            r#"{"whitted_light": {"ambient": -1}}"#,
            &format!("{light} ambient must be a number or [r, g, b] of numbers >= 0, not -1"),
        );
        check_light(
            r#"{"whitted_light": {"diffuse": "x"}}"#,
            &format!("{light} diffuse must be a number or [r, g, b] of numbers >= 0, not \"x\""),
        );
        check_light(
            r#"{"whitted_light": {"specular": [1, 1]}}"#,
            &format!("{light} specular must be a number or [r, g, b] of numbers >= 0, not [1,1]"),
        );
        check_light(
            r#"{"whitted_light": {"specular": -1, "diffuse": -2, "ambient": null}}"#,
            &format!("{light} ambient must be a number or [r, g, b] of numbers >= 0, not null"),
        );
        check_light(
            r#"{"whitted_light": {"specular": -1, "diffuse": -2}}"#,
            &format!("{light} diffuse must be a number or [r, g, b] of numbers >= 0, not -2"),
        );
        check_light(
            r#"{"x": [1e400]}"#,
            "bad.gltf: node 0 light 0 'l' extras are not valid JSON: number out of range at line 1 column 12",
        );
        for ok in [
            r#"{"whitted_light": {"ambient": 0.5, "diffuse": [1, 0, 1], "specular": 0, "other": -1}}"#,
            r#"{"whitted_light": [1, 2, 3]}"#,
            r#"{"whitted_light": 1}"#,
            r#"{"whitted_phong": {"kd": -1}}"#,
            "3",
        ] {
            check_light(ok, "ok");
        }
    }

    #[test]
    fn scene_extras_messages() {
        let whitted = "bad.gltf: scene extras.whitted";
        check_scene(
            r#"{"whitted": {"ambient": -1}}"#,
            &format!("{whitted} ambient must be a number or [r, g, b] of numbers >= 0, not -1"),
        );
        check_scene(
            r#"{"whitted": {"background": [1, 2, 3, 4]}}"#,
            &format!("{whitted} background must be a number or [r, g, b] of numbers >= 0, not [1,2,3,4]"),
        );
        check_scene(
            r#"{"whitted": {"background": -1, "ambient": "x"}}"#,
            &format!("{whitted} ambient must be a number or [r, g, b] of numbers >= 0, not \"x\""),
        );
        check_scene(
            r#"{"whitted": {"width": 0}}"#,
            &format!("{whitted} width must be a whole number from 1 to 65536, not 0"),
        );
        check_scene(
            r#"{"whitted": {"width": 65537}}"#,
            &format!("{whitted} width must be a whole number from 1 to 65536, not 65537"),
        );
        check_scene(
            r#"{"whitted": {"width": 64.0}}"#,
            &format!("{whitted} width must be a whole number from 1 to 65536, not 64.0"),
        );
        check_scene(
            r#"{"whitted": {"width": -3}}"#,
            &format!("{whitted} width must be a whole number from 1 to 65536, not -3"),
        );
        check_scene(
            r#"{"whitted": {"height": "x"}}"#,
            &format!("{whitted} height must be a whole number from 1 to 65536, not \"x\""),
        );
        check_scene(
            r#"{"whitted": {"height": null}}"#,
            &format!("{whitted} height must be a whole number from 1 to 65536, not null"),
        );
        check_scene(
            r#"{"whitted": {"height": 0, "width": 0, "background": -1}}"#,
            &format!("{whitted} background must be a number or [r, g, b] of numbers >= 0, not -1"),
        );
        check_scene(
            r#"{"whitted": {"height": 0, "width": 0}}"#,
            &format!("{whitted} width must be a whole number from 1 to 65536, not 0"),
        );
        let analytic = "bad.gltf: scene extras.whitted_analytic";
        check_scene(r#"{"whitted_analytic": null}"#, &format!("{analytic} it names no sphere"));
        check_scene(r#"{"whitted_analytic": {}}"#, &format!("{analytic} it names no sphere"));
        check_scene(
            r#"{"whitted_analytic": [{"center": [0, 0, 0], "radius": 1}]}"#,
            &format!("{analytic} it names no sphere"),
        );
        check_scene(
            r#"{"whitted_analytic": {"sphere": null}}"#,
            &format!("{analytic} sphere.center must be three finite numbers"),
        );
        check_scene(
            r#"{"whitted_analytic": {"sphere": [[0, 0, 0], 1]}}"#,
            &format!("{analytic} sphere.center must be three finite numbers"),
        );
        check_scene(
            r#"{"whitted_analytic": {"sphere": {"center": [0, 0], "radius": 1}}}"#,
            &format!("{analytic} sphere.center must be three finite numbers"),
        );
        check_scene(
            r#"{"whitted_analytic": {"sphere": {"center": [0, 0, "1"], "radius": 1}}}"#,
            &format!("{analytic} sphere.center must be three finite numbers"),
        );
        check_scene(
            r#"{"whitted_analytic": {"sphere": {"center": [0, 0, 0]}}}"#,
            &format!("{analytic} sphere.radius must be a positive number"),
        );
        check_scene(
            r#"{"whitted_analytic": {"sphere": {"center": [0, 0, 0], "radius": 0}}}"#,
            &format!("{analytic} sphere.radius must be a positive number"),
        );
        check_scene(
            r#"{"whitted_analytic": {"sphere": {"center": [0, 0, 0], "radius": -1}}}"#,
            &format!("{analytic} sphere.radius must be a positive number"),
        );
        check_scene(
            r#"{"whitted_analytic": {"sphere": {"center": [0, 0, 0], "radius": "1"}}}"#,
            &format!("{analytic} sphere.radius must be a positive number"),
        );
        // The analytic sphere is read before `whitted`.
        check_scene(r#"{"whitted": {"width": 0}, "whitted_analytic": {}}"#, &format!("{analytic} it names no sphere"));
        check_scene(
            r#"{"whitted": {"width": 1e400}}"#,
            "bad.gltf: scene extras are not valid JSON: number out of range at line 1 column 27",
        );
        for ok in [
            r#"{"whitted": {"ambient": 0.1, "background": [0, 0.5, 1], "width": 1, "height": 65536, "other": -1}}"#,
            r#"{"whitted": [1, 2]}"#,
            r#"{"whitted": null}"#,
            r#"{"whitted_analytic": {"sphere": {"center": [0, 0, 0], "radius": 1e300, "other": 1}, "other": 2}}"#,
            "[]",
        ] {
            check_scene(ok, "ok");
        }
    }

    /// Extras that are accepted but not objects change nothing; fields are applied.
    #[test]
    fn extras_values_land_in_the_scene() {
        let load = |m: &str, l: &str, s: &str| load_slice(&extras_file(m, l, s), "t.gltf", None).unwrap();
        let pbr = load("", "", "");
        for ignored in [r#"{"whitted_phong": [0.5, 0.5]}"#, r#"{"whitted_phong": 5}"#, "[1]"] {
            assert_eq!(load(ignored, "", "").materials, pbr.materials, "{ignored}");
        }
        let scene = load(
            r#"{"whitted_phong": {"ka": [0, 0.1, 0.2], "kd": 0.5, "shininess": 7, "model": "blinn-phong"}}"#,
            r#"{"whitted_light": {"ambient": [1, 2, 3], "specular": 0}}"#,
            r#"{"whitted": {"ambient": 0.25, "background": [0, 0.5, 1], "height": 300},
                "whitted_analytic": {"sphere": {"center": [1, 2, 3], "radius": 0.5}}}"#,
        );
        let r = &scene.materials[0].material.reflectance;
        assert_eq!((r.ka, r.kd, r.shininess, r.model), (Rgb::new(0.0, 0.1, 0.2), Rgb::grey(0.5), 7.0, Model::Blinn));
        let light = &scene.lights[0];
        assert_eq!((light.ambient, light.diffuse, light.specular), (Rgb::new(1.0, 2.0, 3.0), Rgb::WHITE, Rgb::BLACK));
        assert_eq!((scene.ambient, scene.background), (Rgb::grey(0.25), Rgb::new(0.0, 0.5, 1.0)));
        assert_eq!(scene.resolution, (None, Some(300)));
        let sphere = scene.analytic_sphere.unwrap();
        assert_eq!((sphere.center + scene.render_origin, sphere.radius), (DVec3::new(1.0, 2.0, 3.0), 0.5));
    }

    #[test]
    fn extras_override_and_ka_follows_kd() {
        let mut m = material_from_pbr(Rgb::WHITE, 0.0, 1.0);
        let extras: Value =
            serde_json::from_str(r#"{"kd": [0.1, 0.2, 0.3], "ks": 0.5, "shininess": 50, "kr": 0.9, "model": "blinn"}"#)
                .unwrap();
        apply_phong_extras(&mut m, &extras).unwrap();
        assert_eq!(m.reflectance.kd, Rgb::new(0.1, 0.2, 0.3));
        assert_eq!(m.reflectance.ka, Rgb::new(0.1, 0.2, 0.3));
        assert_eq!(m.reflectance.ks, Rgb::grey(0.5));
        assert_eq!(m.reflectance.shininess, 50.0);
        assert_eq!(m.kr, Rgb::grey(0.9));
        assert_eq!(m.reflectance.model, Model::Blinn);
        let bad: Value = serde_json::from_str(r#"{"kd": [0.1, -1, 0.3]}"#).unwrap();
        assert!(apply_phong_extras(&mut m, &bad).unwrap_err().contains("kd"));
    }
}
