//! glTF's `alphaMode` end to end from a file: a 2 m square "leaf" 1 m above a ground
//! plane, both classic `whitted_phong` diffuse, under a point light 3 m above the
//! centre, seen straight down from 5 m (yfov 1, 33x33 pixels, row 16 through y = 0).
//!
//! Pixels used, by their column (the ray's x at the leaf's height and at the ground):
//! - 12: the leaf at x = -0.53 (left texel of its texture);
//! - 16: the leaf's centre;
//! - 20: the leaf at x = +0.53 (right texel), behind it the ground at x = 0.66, whose
//!   way to the light crosses the leaf at x = 0.44;
//! - 24: beside the leaf (it passes the leaf's height at x = 1.06), the ground at x =
//!   1.32, whose way to the light crosses the leaf at x = 0.88: in its shadow.
//!
//! The references are renders of the same scene without the leaf and with an opaque
//! leaf, combined by the formulas of docs/materials.md ("Alpha").

use base64::Engine as _;
use whitted::film::{Film, FilmSpec};
use whitted::integrator::{Counters, Settings, render};
use whitted::scene::gltf::load_slice;
use whitted_geometry::{Accel, BvhQuality};
use whitted_shading::Rgb;

/// An RGBA PNG of one row of `texels`, as a data URI.
fn png_uri(texels: &[[u8; 4]]) -> String {
    let img = image::RgbaImage::from_fn(texels.len() as u32, 1, |x, _| image::Rgba(texels[x as usize]));
    let mut bytes = std::io::Cursor::new(Vec::new());
    img.write_to(&mut bytes, image::ImageFormat::Png).unwrap();
    format!("data:image/png;base64,{}", base64::engine::general_purpose::STANDARD.encode(bytes.into_inner()))
}

/// The scene with `leaf` as the leaf's material (JSON), or no leaf for `None`. The
/// leaf's texture coordinates run from u = 0 at x = -1 to u = 1 at x = +1; `images` is
/// the file's image list (with its texture), or empty.
fn scene_file(leaf: Option<&str>, images: &str) -> Vec<u8> {
    let ground: [f32; 12] = [-10.0, -10.0, 0.0, 10.0, -10.0, 0.0, 10.0, 10.0, 0.0, -10.0, 10.0, 0.0];
    let square: [f32; 12] = [-1.0, -1.0, 1.0, 1.0, -1.0, 1.0, 1.0, 1.0, 1.0, -1.0, 1.0, 1.0];
    let uvs: [f32; 8] = [0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0];
    let indices: [u16; 6] = [0, 1, 2, 0, 2, 3];
    let mut bytes: Vec<u8> = ground.iter().chain(&square).chain(&uvs).flat_map(|f| f.to_le_bytes()).collect();
    bytes.extend(indices.iter().flat_map(|i| i.to_le_bytes()));
    let b64 = base64::engine::general_purpose::STANDARD.encode(&bytes);
    let images = if images.is_empty() {
        String::new()
    } else {
        format!(
            r#""textures": [{{"source": 0, "sampler": 0}}], "samplers": [{{"wrapS": 33071, "wrapT": 33071}}],
            "images": {images},"#
        )
    };
    let (nodes, leaf_material) = match leaf {
        Some(m) => ("[0, 1, 2, 3]", format!(", {m}")),
        // The leaf's mesh stays in the file, placed by no node.
        None => ("[0, 1, 2]", ", {}".to_string()),
    };
    format!(
        r#"{{"asset": {{"version": "2.0"}},
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {{"KHR_lights_punctual": {{"lights": [{{"type": "point", "intensity": 9}}]}}}},
        "scene": 0,
        "scenes": [{{"nodes": {nodes}, "extras": {{"whitted": {{"ambient": 0}}}}}}],
        "nodes": [{{"mesh": 0}},
                  {{"camera": 0, "translation": [0, 0, 5]}},
                  {{"translation": [0, 0, 3], "extensions": {{"KHR_lights_punctual": {{"light": 0}}}}}},
                  {{"mesh": 1}}],
        "cameras": [{{"type": "perspective", "perspective": {{"yfov": 1.0, "znear": 0.1}}}}],
        "materials": [{{"doubleSided": true, "extras": {{"whitted_phong": {{"kd": 0.5, "ks": 0}}}}}}{leaf_material}],
{images}
        "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 3, "material": 0}}]}},
                   {{"primitives": [{{"attributes": {{"POSITION": 1, "TEXCOORD_0": 2}}, "indices": 3, "material": 1}}]}}],
        "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
                        "min": [-10, -10, 0], "max": [10, 10, 0]}},
                      {{"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3",
                        "min": [-1, -1, 1], "max": [1, 1, 1]}},
                      {{"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"}},
                      {{"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"}}],
        "bufferViews": [{{"buffer": 0, "byteLength": 48}}, {{"buffer": 0, "byteOffset": 48, "byteLength": 48}},
                        {{"buffer": 0, "byteOffset": 96, "byteLength": 32}}, {{"buffer": 0, "byteOffset": 128, "byteLength": 12}}],
        "buffers": [{{"byteLength": {}, "uri": "data:application/octet-stream;base64,{b64}"}}]}}"#,
        bytes.len()
    )
    .into_bytes()
}

/// A leaf material: classic diffuse kd 1, double-sided, with `alpha` (the JSON after
/// `"doubleSided": true`) and the base-color factor's alpha `factor`, textured when
/// `textured`.
fn leaf(alpha: &str, factor: f32, textured: bool) -> String {
    let texture = if textured { r#", "baseColorTexture": {"index": 0}"# } else { "" };
    format!(
        r#"{{"doubleSided": true{alpha}, "pbrMetallicRoughness": {{"baseColorFactor": [1, 1, 1, {factor}]{texture}}},
            "extras": {{"whitted_phong": {{"kd": 1, "ks": 0}}}}}}"#
    )
}

/// The leaf's texture: alpha 255 on the left texel, 0 on the right (white).
fn half_cut() -> String {
    format!(r#"[{{"uri": "{}"}}]"#, png_uri(&[[255, 255, 255, 255], [255, 255, 255, 0]]))
}

fn rendered(file: Vec<u8>) -> (Film, Counters) {
    let mut scene = load_slice(&file, "alpha.gltf", None).unwrap();
    let camera = scene.cameras[0].clone();
    let accel = Accel::build(std::mem::take(&mut scene.meshes), BvhQuality::Medium);
    let r = render(&scene, &accel, &camera, &FilmSpec::new(33, 33), &Settings::with_depth(0), &|_, _| {});
    (r.film, r.counters)
}

fn close(got: Rgb, want: Rgb, what: &str) {
    let error = (got - want).max_component().abs().max((want - got).max_component().abs());
    assert!(error <= 1e-5 * want.max_component().max(1e-3), "{what}: {got:?} against {want:?}");
}

/// MASK: where the alpha (factor × texture) is below the cutoff, the leaf is absent to
/// every ray: the camera sees the lit ground through the hole (column 20) exactly as
/// without the leaf, and the ground behind it is lit through the hole; where the alpha
/// reaches the cutoff (column 12) the leaf is there as if opaque. A factor below the
/// cutoff removes the whole leaf, its shadow too (column 24).
#[test]
fn mask_cuts_out_the_leaf_and_its_shadow() {
    let (bare, _) = rendered(scene_file(None, ""));
    let (opaque, _) = rendered(scene_file(Some(&leaf("", 1.0, false)), ""));
    let shadowed = opaque.get(24, 16).color;
    assert!(shadowed.max_component() < 0.5 * bare.get(24, 16).color.max_component(), "the opaque leaf shadows 24");

    let (cut, counters) = rendered(scene_file(Some(&leaf(r#", "alphaMode": "MASK""#, 1.0, true)), &half_cut()));
    close(cut.get(12, 16).color, opaque.get(12, 16).color, "the covered half");
    close(cut.get(20, 16).color, bare.get(20, 16).color, "through the hole");
    assert!(counters.pass_through_rays > 0);
    assert_eq!(cut.get(20, 16).alpha, 1.0, "the ground covers the pixel");

    let faint = leaf(r#", "alphaMode": "MASK", "alphaCutoff": 0.6"#, 0.55, false);
    let (gone, _) = rendered(scene_file(Some(&faint), ""));
    for x in [12, 16, 20, 24] {
        close(gone.get(x, 16).color, bare.get(x, 16).color, &format!("faint leaf, column {x}"));
    }
}

/// BLEND with alpha a = 0.25 (no texture): the ground in the leaf's shadow gets 1 - a of
/// the light (column 24: `(1 - a) bare`); at the centre the camera sees `a` of the leaf
/// (lit as when opaque) and `1 - a` of the ground behind it, itself lit through the
/// leaf: `a opaque + (1 - a)² bare`. The additive layers still sum to the beauty and
/// the pixel's alpha is 1 (the ground covers what the leaf does not).
#[test]
fn blend_composites_the_leaf_and_passes_its_share_of_light() {
    let a = 0.25f32;
    let (bare, _) = rendered(scene_file(None, ""));
    let (opaque, _) = rendered(scene_file(Some(&leaf("", 1.0, false)), ""));
    let (blend, _) = rendered(scene_file(Some(&leaf(r#", "alphaMode": "BLEND""#, a, false)), ""));
    close(blend.get(24, 16).color, bare.get(24, 16).color * (1.0 - a), "the leaf's shadow");
    let want = opaque.get(16, 16).color * a + bare.get(16, 16).color * ((1.0 - a) * (1.0 - a));
    close(blend.get(16, 16).color, want, "the leaf over the ground");
    let p = blend.get(16, 16);
    close(p.ambient + p.diffuse + p.specular + p.reflection + p.background, p.color, "layers sum to the beauty");
    assert_eq!(p.alpha, 1.0);
}

/// OPAQUE (the default) ignores alpha: a texture alpha of 0 and a factor of 0.1 change
/// nothing.
#[test]
fn opaque_ignores_alpha() {
    let (opaque, _) = rendered(scene_file(Some(&leaf("", 1.0, false)), ""));
    let (ignored, counters) = rendered(scene_file(Some(&leaf("", 0.1, true)), &half_cut()));
    for x in [12, 16, 20, 24] {
        assert_eq!(ignored.get(x, 16).color, opaque.get(x, 16).color, "column {x}");
    }
    assert_eq!(counters.pass_through_rays, 0);
}
