//! Material features end to end from a glTF file, asserting rendered pixels: a 20 m
//! plane facing +z with two UV sets, a KHR point light of `CANDELA` cd `HEIGHT` m above
//! its centre (1 W/m² there in viewer units), seen straight down; the centre pixel of a
//! 33x33 render. Textures are one texel, so the value read does not depend on where the
//! coordinate falls; whether a texture is read at all does. The references are the
//! closed forms of docs/materials.md, written out here.

use base64::Engine as _;
use whitted::film::{FilmSpec, PixelValue};
use whitted::integrator::{Settings, render};
use whitted::scene::gltf::load_slice;
use whitted::srgb::srgb_to_linear;
use whitted_geometry::{Accel, BvhQuality};

const HEIGHT: f64 = 2.0;
const CANDELA: f64 = 4.0 * 683.0;
const PI: f64 = std::f64::consts::PI;

/// A one-texel PNG as a data URI.
fn texel(rgba: [u8; 4]) -> String {
    let img = image::RgbaImage::from_pixel(1, 1, image::Rgba(rgba));
    let mut png = std::io::Cursor::new(Vec::new());
    img.write_to(&mut png, image::ImageFormat::Png).unwrap();
    format!("data:image/png;base64,{}", base64::engine::general_purpose::STANDARD.encode(png.into_inner()))
}

/// The centre pixel of the plane made of `material` (JSON), with `images` (data URIs, one
/// texture each, texture i on image i), TEXCOORD_1 on the mesh when `uv1`, and scene-wide
/// `ambient`.
fn centre(material: &str, images: &[String], uv1: bool, ambient: f64) -> PixelValue {
    let positions: [f32; 12] = [-10.0, -10.0, 0.0, 10.0, -10.0, 0.0, 10.0, 10.0, 0.0, -10.0, 10.0, 0.0];
    let uvs: [f32; 8] = [0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0];
    let mut bytes: Vec<u8> = positions.iter().chain(&uvs).chain(&uvs).flat_map(|f| f.to_le_bytes()).collect();
    bytes.extend([0u16, 1, 2, 0, 2, 3].iter().flat_map(|i| i.to_le_bytes()));
    let b64 = base64::engine::general_purpose::STANDARD.encode(&bytes);
    let textures: Vec<String> = (0..images.len()).map(|i| format!(r#"{{"source": {i}}}"#)).collect();
    let images: Vec<String> = images.iter().map(|uri| format!(r#"{{"uri": "{uri}"}}"#)).collect();
    let texture_lists = if images.is_empty() {
        String::new()
    } else {
        format!(r#""textures": [{}], "images": [{}],"#, textures.join(", "), images.join(", "))
    };
    let uv1 = if uv1 { r#", "TEXCOORD_1": 2"# } else { "" };
    let file = format!(
        r#"{{"asset": {{"version": "2.0"}},
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {{"KHR_lights_punctual": {{"lights": [{{"type": "point", "intensity": {CANDELA}}}]}}}},
        "scene": 0,
        "scenes": [{{"nodes": [0, 1, 2], "extras": {{"whitted": {{"ambient": {ambient}}}}}}}],
        "nodes": [{{"mesh": 0}},
                  {{"camera": 0, "translation": [0, 0, 5]}},
                  {{"translation": [0, 0, {HEIGHT}], "extensions": {{"KHR_lights_punctual": {{"light": 0}}}}}}],
        "cameras": [{{"type": "perspective", "perspective": {{"yfov": 0.5, "znear": 0.1}}}}],
        "materials": [{material}],
        {texture_lists}
        "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0, "TEXCOORD_0": 1{uv1}}}, "indices": 3, "material": 0}}]}}],
        "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-10, -10, 0], "max": [10, 10, 0]}},
                      {{"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"}},
                      {{"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"}},
                      {{"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"}}],
        "bufferViews": [{{"buffer": 0, "byteLength": 48}}, {{"buffer": 0, "byteOffset": 48, "byteLength": 32}},
                        {{"buffer": 0, "byteOffset": 80, "byteLength": 32}}, {{"buffer": 0, "byteOffset": 112, "byteLength": 12}}],
        "buffers": [{{"byteLength": {}, "uri": "data:application/octet-stream;base64,{b64}"}}]}}"#,
        bytes.len()
    );
    let mut scene = load_slice(file.as_bytes(), "plane.gltf", None).unwrap();
    let camera = scene.cameras[0].clone();
    let accel = Accel::build(std::mem::take(&mut scene.meshes), BvhQuality::Medium);
    let r = render(&scene, &accel, &camera, &FilmSpec::new(33, 33), &Settings::with_depth(0), &|_, _| {});
    *r.film.get(16, 16)
}

fn close(got: f32, want: f64, what: &str) {
    assert!(((got as f64 - want) / want).abs() < 1e-5, "{what}: {got} against {want}");
}

/// The irradiance at the plane's centre, in W/m² (viewer units).
fn irradiance() -> f64 {
    CANDELA / 683.0 / (HEIGHT * HEIGHT)
}

/// The occlusion texture scales the ambient term only: with ambient light 0.5 and the
/// light's own terms in their layers, `ambient = 0.5 ka (1 + s (o - 1))` where ka =
/// base + 0.04 (a rough dielectric: kd + ks - kr), o = 51/255 and s = 0.5; the diffuse
/// layer is the unoccluded Lambert term.
#[test]
fn occlusion_darkens_the_ambient_term_alone() {
    let material = r#"{"pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.5, 0.5, 1], "metallicFactor": 0},
        "occlusionTexture": {"index": 0, "strength": 0.5}}"#;
    let p = centre(material, &[texel([51, 0, 0, 255])], false, 0.5);
    let occlusion = 1.0 + 0.5 * (51.0 / 255.0 - 1.0);
    close(p.ambient.r, 0.5 * 0.54 * occlusion, "ambient");
    close(p.diffuse.r, 0.5 / PI * irradiance(), "diffuse, unoccluded");
}

/// KHR_materials_pbrSpecularGlossiness at the centre (N = L = R = V): diffuse `d (1 -
/// max s) E / π`, specular `s (n + 2) / (2π) E` with n = 2 / r⁴ - 2 = 30 at glossiness
/// 0.5 (r = 0.5), the specular color from the texture's RGB (sRGB) times the factor.
#[test]
fn specular_glossiness_is_lit_as_its_mapping_says() {
    let material = r#"{"extensions": {"KHR_materials_pbrSpecularGlossiness": {"diffuseFactor": [0.8, 0.6, 0.4, 1],
        "specularFactor": [0.5, 0.5, 0.5], "glossinessFactor": 0.5, "specularGlossinessTexture": {"index": 0}}}}"#;
    let p = centre(material, &[texel([255, 128, 64, 255])], false, 0.0);
    let s = [0.5, 0.5 * srgb_to_linear(128.0 / 255.0) as f64, 0.5 * srgb_to_linear(64.0 / 255.0) as f64];
    let e = irradiance();
    close(p.diffuse.r, 0.8 * (1.0 - 0.5) / PI * e, "diffuse R");
    close(p.diffuse.b, 0.4 * (1.0 - 0.5) / PI * e, "diffuse B");
    let lobe = 32.0 / (2.0 * PI) * e;
    close(p.specular.r, s[0] * lobe, "specular R");
    close(p.specular.g, s[1] * lobe, "specular G");
    close(p.specular.b, s[2] * lobe, "specular B");
}

/// An emissive texture bound to TEXCOORD_1 beside a base-color texture on TEXCOORD_0
/// is read with the mesh's second UV set: with it, the emission is factor × texel
/// (sRGB); on a mesh without TEXCOORD_1 the emissive texture has no coordinates and the
/// factor alone is seen (read with TEXCOORD_0 it would be the texel). The emission layer
/// holds it.
#[test]
fn a_texture_on_the_second_uv_set_reads_it() {
    let material = r#"{"emissiveFactor": [2, 2, 2], "emissiveTexture": {"index": 0, "texCoord": 1},
        "pbrMetallicRoughness": {"baseColorTexture": {"index": 1}},
        "extras": {"whitted_phong": {"kd": 0, "ks": 0}}}"#;
    let image = [texel([128, 128, 128, 255]), texel([255, 255, 255, 255])];
    let with = centre(material, &image, true, 0.0);
    close(with.emission.r, 2.0 * srgb_to_linear(128.0 / 255.0) as f64, "TEXCOORD_1 read");
    close(with.color.r, 2.0 * srgb_to_linear(128.0 / 255.0) as f64, "beauty");
    let without = centre(material, &image, false, 0.0);
    close(without.emission.r, 2.0, "no TEXCOORD_1");
}

/// KHR_materials_transmission 1 on a dielectric: no diffuse light (the transmitted
/// share is not reflected diffusely), the 4% specular lobe as without it.
#[test]
fn transmission_leaves_the_specular_alone() {
    let glass = r#"{"pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.9, 1, 1], "metallicFactor": 0, "roughnessFactor": 0.5},
        "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1}}}"#;
    let p = centre(glass, &[], false, 0.0);
    assert_eq!(p.diffuse.r, 0.0);
    close(p.specular.r, 0.04 * 32.0 / (2.0 * PI) * irradiance(), "specular");
}
