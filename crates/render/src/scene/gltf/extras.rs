//! The `extras` whitted reads (docs/materials.md): `whitted_phong` on materials,
//! `whitted_light` on KHR lights, `whitted` and `whitted_analytic` on scenes.
//!
//! Every field is optional; a color is `[r, g, b]` or one number for grey, finite and
//! >= 0:
//!
//! ```json
//! "extras": {"whitted_phong": {"kd": [0.8, 0.1, 0.1], "ks": 0.5, "shininess": 40, "model": "blinn"}}
//! ```
//!
//! The schema is serde structs, but serde's messages never reach the user: each member is
//! read as a [`Field`], which keeps JSON that is not a valid value so that the message can
//! quote it, and fields are checked in a fixed order so that the first bad one is named.
//!
//! Invariant: unknown keys are ignored; `extras`, or a section, that is not an object
//! carries nothing (but a `whitted_analytic` that is there must name a sphere); a number
//! that f64 cannot hold is refused anywhere in `extras`.

use glam::DVec3;
use serde::Deserialize;
use serde::de::{DeserializeOwned, Deserializer, Error as _};
use serde_json::Value;
use whitted_shading::{Light, Material, Model, Rgb, Transmission, Units};

use super::Loader;
use crate::error::LoadError;
use crate::output::MAX_STOPS;
use crate::scene::{AnalyticSphere, Scene};

impl Loader<'_> {
    /// The `extras` of a glTF object as `T`; none, or not an object, read as `T::default()`.
    fn extras<T: DeserializeOwned + Default>(&self, extras: &gltf::json::Extras, what: &str) -> Result<T, LoadError> {
        let Some(raw) = extras else { return Ok(T::default()) };
        // Parsed whole first, so that a number out of f64's range is refused even where
        // whitted reads nothing.
        let json: Value = serde_json::from_str(raw.get())
            .map_err(|e| self.invalid(what, format!("extras are not valid JSON: {e}")))?;
        // Only a non-object fails here: every member of `T` is a `Field`, which always reads.
        Ok(Object::<T>::deserialize(json).map_or_else(|_| T::default(), |Object(extras)| extras))
    }

    /// Applies a material's `extras.whitted_phong` to `material` (named `what`).
    pub(super) fn apply_phong_extras(
        &self,
        extras: &gltf::json::Extras,
        what: &str,
        material: &mut Material,
    ) -> Result<(), LoadError> {
        let extras: MaterialExtras = self.extras(extras, what)?;
        if matches!(extras.whitted_phong, Field::Valid(_)) {
            // Explicit Phong parameters are the notes' classic units (../shared/BRIEF.md);
            // a `whitted_phong` that is not an object is ignored, as everywhere.
            material.reflectance.units = Units::Classic;
        }
        extras
            .whitted_phong
            .or_empty()
            .apply(material)
            .map_err(|e| self.invalid(format!("{what} extras.whitted_phong"), e))
    }

    /// Applies a light's `extras.whitted_light` multipliers of `base` (color times
    /// intensity) to `light` (named `what`).
    pub(super) fn apply_light_extras(
        &self,
        extras: &gltf::json::Extras,
        what: &str,
        light: &mut Light,
        base: Rgb,
    ) -> Result<(), LoadError> {
        let extras: LightExtras = self.extras(extras, what)?;
        extras
            .whitted_light
            .or_empty()
            .apply(light, base)
            .map_err(|e| self.invalid(format!("{what} extras.whitted_light"), e))
    }

    /// Reads the scene's `extras.whitted_analytic` (world space, like the nodes) and
    /// `extras.whitted` into `scene`.
    pub(super) fn scene_extras(&self, gscene: &gltf::Scene, scene: &mut Scene) -> Result<(), LoadError> {
        let extras: SceneExtras = self.extras(gscene.extras(), "scene")?;
        if !matches!(extras.whitted_analytic, Field::Absent) {
            let invalid = |problem| self.invalid("scene extras.whitted_analytic", problem);
            let SphereExtras { center, radius } = match extras.whitted_analytic.or_empty().sphere {
                Field::Absent => return Err(invalid("it names no sphere")),
                // A sphere that is not an object has no center.
                Field::Invalid(_) => SphereExtras::default(),
                Field::Valid(Object(sphere)) => sphere,
            };
            let Field::Valid(Center(center)) = center else {
                return Err(invalid("sphere.center must be three finite numbers"));
            };
            let Field::Valid(Radius(radius)) = radius else {
                return Err(invalid("sphere.radius must be a positive number"));
            };
            scene.analytic_sphere = Some(AnalyticSphere { center, radius });
        }
        let settings = extras.whitted.or_empty();
        let invalid = |problem| self.invalid("scene extras.whitted", problem);
        if let Some(ambient) = color(settings.ambient, "ambient").map_err(invalid)? {
            scene.ambient = ambient;
        }
        if let Some(background) = color(settings.background, "background").map_err(invalid)? {
            scene.background = background;
            scene.background_given = true;
        }
        let width = dimension(settings.width, "width").map_err(invalid)?;
        let height = dimension(settings.height, "height").map_err(invalid)?;
        scene.resolution = (width, height);
        scene.exposure = settings
            .exposure
            .check(|json| format!("exposure must be a number of stops from -{MAX_STOPS} to {MAX_STOPS}, not {json}"))
            .map_err(invalid)?
            .map(|Stops(ev)| ev);
        Ok(())
    }
}

/// A member of an extras object as read.
#[derive(Debug, Default)]
enum Field<T> {
    /// The key is not there.
    #[default]
    Absent,
    Valid(T),
    /// The key holds JSON that is not a valid `T`, kept for the message.
    Invalid(Value),
}

impl<'de, T: DeserializeOwned> Deserialize<'de> for Field<T> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let json = Value::deserialize(deserializer)?;
        Ok(match T::deserialize(&json) {
            Ok(value) => Field::Valid(value),
            Err(_) => Field::Invalid(json),
        })
    }
}

impl<T> Field<T> {
    /// The value, if there; for invalid JSON `message(json)`.
    fn check(self, message: impl FnOnce(&Value) -> String) -> Result<Option<T>, String> {
        match self {
            Field::Absent => Ok(None),
            Field::Valid(value) => Ok(Some(value)),
            Field::Invalid(json) => Err(message(&json)),
        }
    }
}

impl<T: Default> Field<Object<T>> {
    /// A section's fields; a section that is absent or not an object has none.
    fn or_empty(self) -> T {
        match self {
            Field::Valid(Object(section)) => section,
            Field::Absent | Field::Invalid(_) => T::default(),
        }
    }
}

/// A JSON object read as `T` (serde alone would also read a struct from an array).
#[derive(Debug)]
struct Object<T>(T);

impl<'de, T: DeserializeOwned> Deserialize<'de> for Object<T> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let json = Value::deserialize(deserializer)?;
        if !json.is_object() {
            return Err(D::Error::custom("not an object"));
        }
        T::deserialize(json).map(Object).map_err(D::Error::custom)
    }
}

/// A color: one number for grey or `[r, g, b]`, each finite as f32 and >= 0.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(try_from = "ColorJson")]
struct Color(Rgb);

#[derive(Deserialize)]
#[serde(untagged)]
enum ColorJson {
    Grey(f64),
    Rgb([f64; 3]),
}

impl TryFrom<ColorJson> for Color {
    type Error = &'static str;

    fn try_from(json: ColorJson) -> Result<Self, Self::Error> {
        let color = match json {
            ColorJson::Grey(v) => Rgb::grey(v as f32),
            ColorJson::Rgb([r, g, b]) => Rgb::new(r as f32, g as f32, b as f32),
        };
        let non_negative = color.r >= 0.0 && color.g >= 0.0 && color.b >= 0.0;
        if color.is_finite() && non_negative { Ok(Color(color)) } else { Err("not a finite color >= 0") }
    }
}

/// A color member named `key`, with the message docs/materials.md's schema implies.
fn color(field: Field<Color>, key: &str) -> Result<Option<Rgb>, String> {
    let color = field.check(|json| format!("{key} must be a number or [r, g, b] of numbers >= 0, not {json}"))?;
    Ok(color.map(|Color(rgb)| rgb))
}

/// The Phong exponent: finite and >= 0 as f64 (a larger one than f32 holds becomes
/// infinite).
#[derive(Debug, Deserialize)]
#[serde(try_from = "f64")]
struct Shininess(f32);

impl TryFrom<f64> for Shininess {
    type Error = &'static str;

    fn try_from(n: f64) -> Result<Self, Self::Error> {
        if n >= 0.0 && n.is_finite() { Ok(Shininess(n as f32)) } else { Err("not a number >= 0") }
    }
}

/// The notes' Blinn-Phong roughness `r`: the exponent is `1/r` (finite and > 0).
#[derive(Debug, Deserialize)]
#[serde(try_from = "f64")]
struct Roughness(f32);

impl TryFrom<f64> for Roughness {
    type Error = &'static str;

    fn try_from(r: f64) -> Result<Self, Self::Error> {
        if r > 0.0 && r.is_finite() && (1.0 / r).is_finite() {
            Ok(Roughness(r as f32))
        } else {
            Err("not a number > 0")
        }
    }
}

/// `"phong"`, or `"blinn"` (also spelled `"blinn-phong"`).
#[derive(Debug, Deserialize)]
#[serde(try_from = "String")]
struct ModelName(Model);

impl TryFrom<String> for ModelName {
    type Error = &'static str;

    fn try_from(name: String) -> Result<Self, Self::Error> {
        match name.as_str() {
            "phong" => Ok(ModelName(Model::Phong)),
            "blinn" | "blinn-phong" => Ok(ModelName(Model::Blinn)),
            _ => Err("not a shading model"),
        }
    }
}

/// An image side in pixels: a whole number from 1 to 65536.
#[derive(Debug, Deserialize)]
#[serde(try_from = "u64")]
struct Dimension(u32);

impl TryFrom<u64> for Dimension {
    type Error = &'static str;

    fn try_from(n: u64) -> Result<Self, Self::Error> {
        if (1..=65536).contains(&n) { Ok(Dimension(n as u32)) } else { Err("out of range") }
    }
}

/// A PNG exposure in stops: finite, at most [`MAX_STOPS`] either way.
#[derive(Debug, Deserialize)]
#[serde(try_from = "f64")]
struct Stops(f32);

impl TryFrom<f64> for Stops {
    type Error = &'static str;

    fn try_from(ev: f64) -> Result<Self, Self::Error> {
        if ev.is_finite() && ev.abs() <= MAX_STOPS as f64 { Ok(Stops(ev as f32)) } else { Err("out of range") }
    }
}

fn dimension(field: Field<Dimension>, key: &str) -> Result<Option<u32>, String> {
    let side = field.check(|json| format!("{key} must be a whole number from 1 to 65536, not {json}"))?;
    Ok(side.map(|Dimension(n)| n))
}

/// A sphere's center: three finite numbers.
#[derive(Debug, Deserialize)]
#[serde(try_from = "[f64; 3]")]
struct Center(DVec3);

impl TryFrom<[f64; 3]> for Center {
    type Error = &'static str;

    fn try_from(c: [f64; 3]) -> Result<Self, Self::Error> {
        let c = DVec3::from_array(c);
        if c.is_finite() { Ok(Center(c)) } else { Err("not finite") }
    }
}

/// A sphere's radius: finite and > 0.
#[derive(Debug, Deserialize)]
#[serde(try_from = "f64")]
struct Radius(f64);

impl TryFrom<f64> for Radius {
    type Error = &'static str;

    fn try_from(r: f64) -> Result<Self, Self::Error> {
        if r.is_finite() && r > 0.0 { Ok(Radius(r)) } else { Err("not positive") }
    }
}

#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct MaterialExtras {
    whitted_phong: Field<Object<PhongExtras>>,
}

/// `whitted_phong`: Phong parameters that replace the metallic-roughness mapping's.
#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct PhongExtras {
    ka: Field<Color>,
    kd: Field<Color>,
    ks: Field<Color>,
    kr: Field<Color>,
    shininess: Field<Shininess>,
    /// The notes' form `I_s = k_s (h·n)^(1/r)`: the exponent `1/r`, Blinn-Phong unless
    /// `model` says otherwise.
    roughness: Field<Roughness>,
    model: Field<ModelName>,
    /// Whitted's kt: what the material transmits of the light that crosses it, before
    /// Fresnel ([`Transmission`]); its largest channel is the dielectric's share, the
    /// rest its tint.
    kt: Field<Color>,
    /// The index of refraction of a transmissive material (>= 1; 1.5 unless given).
    ior: Field<Ior>,
    /// A thin wall: rays pass straight through, unbent.
    thin: Field<bool>,
}

/// An index of refraction: finite and >= 1.
#[derive(Debug, Deserialize)]
#[serde(try_from = "f64")]
struct Ior(f32);

impl TryFrom<f64> for Ior {
    type Error = &'static str;

    fn try_from(n: f64) -> Result<Self, Self::Error> {
        if n >= 1.0 && n.is_finite() { Ok(Ior(n as f32)) } else { Err("not a number >= 1") }
    }
}

impl PhongExtras {
    /// Overrides `material`'s fields; `ka` follows the final `kd` unless given.
    ///
    /// # Errors
    /// The first bad field in the order ka, kd, ks, kr, shininess, roughness, model,
    /// kt, ior, thin; shininess and roughness together.
    fn apply(self, material: &mut Material) -> Result<(), String> {
        let ka = color(self.ka, "ka")?;
        let kd = color(self.kd, "kd")?;
        let ks = color(self.ks, "ks")?;
        let kr = color(self.kr, "kr")?;
        let shininess = self.shininess.check(|json| format!("shininess must be a number >= 0, not {json}"))?;
        let roughness = self.roughness.check(|json| format!("roughness must be a number > 0, not {json}"))?;
        let model = self.model.check(|json| format!("model must be \"phong\" or \"blinn\", not {json}"))?;
        let kt = color(self.kt, "kt")?;
        let ior = self.ior.check(|json| format!("ior must be a number >= 1, not {json}"))?;
        let thin = self.thin.check(|json| format!("thin must be true or false, not {json}"))?;
        if shininess.is_some() && roughness.is_some() {
            return Err("give shininess or roughness (the exponent is 1/roughness), not both".into());
        }
        let r = &mut material.reflectance;
        if let Some(kd) = kd {
            r.kd = kd;
            r.ka = kd;
        }
        if let Some(ka) = ka {
            r.ka = ka;
        }
        if let Some(ks) = ks {
            r.ks = ks;
        }
        if let Some(kr) = kr {
            material.kr = kr;
        }
        if let Some(Shininess(n)) = shininess {
            r.shininess = n;
        }
        if let Some(Roughness(roughness)) = roughness {
            r.shininess = (1.0 / roughness as f64) as f32;
            r.model = Model::Blinn;
        }
        if let Some(ModelName(model)) = model {
            r.model = model;
        }
        // kt makes (or, black, unmakes) the dielectric; ior and thin change the one there
        // (a file's KHR_materials_transmission, or this kt).
        if let Some(kt) = kt {
            if kt.max_component() > 1.0 {
                return Err("kt must be at most 1 in every channel (it is what the surface passes)".into());
            }
            let factor = kt.max_component();
            material.transmission = (factor > 0.0).then(|| Transmission {
                factor,
                tint: kt * (1.0 / kt.max_component()),
                ..material.transmission.unwrap_or(Transmission::glass(1.5))
            });
        }
        match &mut material.transmission {
            Some(t) => {
                if let Some(Ior(ior)) = ior {
                    t.ior = ior;
                }
                if let Some(thin) = thin {
                    t.thin = thin;
                }
            }
            None if ior.is_some() || thin.is_some() => {
                return Err("ior and thin need a transmissive material: kt > 0, or KHR_materials_transmission".into());
            }
            None => {}
        }
        Ok(())
    }
}

#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct LightExtras {
    whitted_light: Field<Object<LightTerms>>,
}

/// `whitted_light`: per-term multipliers of the light's color times intensity.
#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct LightTerms {
    ambient: Field<Color>,
    diffuse: Field<Color>,
    specular: Field<Color>,
}

impl LightTerms {
    /// Sets `light`'s terms that are given to `base` times their multiplier.
    ///
    /// # Errors
    /// The first bad field in the order ambient, diffuse, specular.
    fn apply(self, light: &mut Light, base: Rgb) -> Result<(), String> {
        let ambient = color(self.ambient, "ambient")?;
        let diffuse = color(self.diffuse, "diffuse")?;
        let specular = color(self.specular, "specular")?;
        if let Some(a) = ambient {
            light.ambient = base * a;
        }
        if let Some(d) = diffuse {
            light.diffuse = base * d;
        }
        if let Some(s) = specular {
            light.specular = base * s;
        }
        Ok(())
    }
}

#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct SceneExtras {
    whitted: Field<Object<SceneSettings>>,
    whitted_analytic: Field<Object<AnalyticExtras>>,
}

/// `whitted` on a scene: the ambient light, the background, the preferred image size and
/// the PNG exposure.
#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct SceneSettings {
    ambient: Field<Color>,
    background: Field<Color>,
    width: Field<Dimension>,
    height: Field<Dimension>,
    exposure: Field<Stops>,
}

/// `whitted_analytic`: the sphere whose image has a closed form.
#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct AnalyticExtras {
    sphere: Field<Object<SphereExtras>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct SphereExtras {
    center: Field<Center>,
    radius: Field<Radius>,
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

    /// `expected`, then the JSON pointer the message ends with.
    fn check_material(extras: &str, expected: &str) {
        let member = if expected.contains(" extras are not") { "" } else { "/whitted_phong" };
        let expected = if expected == "ok" {
            expected.to_string()
        } else {
            format!("{expected} (at /materials/0/extras{member})")
        };
        assert_eq!(message(&extras_file(extras, "", "")), expected, "material extras {extras}");
    }

    fn check_light(extras: &str, expected: &str) {
        let member = if expected.contains(" extras are not") { "" } else { "/whitted_light" };
        let pointer = format!(" (at /extensions/KHR_lights_punctual/lights/0/extras{member})");
        let expected = if expected == "ok" { expected.to_string() } else { format!("{expected}{pointer}") };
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
        check_material(
            r#"{"whitted_phong": {"kt": [1, 1.5, 1]}}"#,
            &format!("{phong} kt must be at most 1 in every channel (it is what the surface passes)"),
        );
        for orphan in [r#"{"ior": 1.5}"#, r#"{"thin": true}"#, r#"{"kt": 0, "ior": 1.3}"#] {
            check_material(
                &format!(r#"{{"whitted_phong": {orphan}}}"#),
                &format!("{phong} ior and thin need a transmissive material: kt > 0, or KHR_materials_transmission"),
            );
        }
        // serde would read a one-key object as an enum and a struct from an array; neither is accepted.
        check_material(
            r#"{"whitted_phong": {"model": {"phong": null}}}"#,
            &format!("{phong} model must be \"phong\" or \"blinn\", not {{\"phong\":null}}"),
        );
        check_material(
            r#"{"whitted_phong": {"model": ["blinn"]}}"#,
            &format!("{phong} model must be \"phong\" or \"blinn\", not [\"blinn\"]"),
        );
        check_material(
            r#"{"whitted_phong": {"roughness": 0}}"#,
            &format!("{phong} roughness must be a number > 0, not 0"),
        );
        check_material(
            r#"{"whitted_phong": {"roughness": 0.25, "shininess": 4}}"#,
            &format!("{phong} give shininess or roughness (the exponent is 1/roughness), not both"),
        );
        check_material(
            r#"{"whitted_phong": {"kd": true}}"#,
            &format!("{phong} kd must be a number or [r, g, b] of numbers >= 0, not true"),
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

    /// The notes' Blinn-Phong form `k_s (h·n)^(1/r)`: roughness 0.25 is exponent 4 with
    /// the halfway vector; an explicit model still wins.
    #[test]
    fn roughness_is_the_notes_blinn_phong_form() {
        use super::super::load_slice;
        use super::super::test_files::triangle_file;
        let reflectance = |phong: &str| {
            let extra = format!(r#", "materials": [{{"extras": {{"whitted_phong": {phong}}}}}]"#);
            load_slice(&triangle_file(r#"[{"mesh": 0}]"#, &extra), "t.gltf", None).unwrap().materials[0]
                .material
                .reflectance
        };
        let r = reflectance(r#"{"roughness": 0.25}"#);
        assert_eq!((r.shininess, r.model), (4.0, Model::Blinn));
        let r = reflectance(r#"{"roughness": 0.1, "model": "phong"}"#);
        assert_eq!((r.shininess, r.model), (10.0, Model::Phong));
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
        let extras: PhongExtras =
            serde_json::from_str(r#"{"kd": [0.1, 0.2, 0.3], "ks": 0.5, "shininess": 50, "kr": 0.9, "model": "blinn"}"#)
                .unwrap();
        extras.apply(&mut m).unwrap();
        assert_eq!(m.reflectance.kd, Rgb::new(0.1, 0.2, 0.3));
        assert_eq!(m.reflectance.ka, Rgb::new(0.1, 0.2, 0.3));
        assert_eq!(m.reflectance.ks, Rgb::grey(0.5));
        assert_eq!(m.reflectance.shininess, 50.0);
        assert_eq!(m.kr, Rgb::grey(0.9));
        assert_eq!(m.reflectance.model, Model::Blinn);
        let bad: PhongExtras = serde_json::from_str(r#"{"kd": [0.1, -1, 0.3]}"#).unwrap();
        assert!(bad.apply(&mut m).unwrap_err().contains("kd"));
    }
}
