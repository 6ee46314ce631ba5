//! Normal textures end to end from a glTF file: a plane facing +z with texture
//! coordinates u along +x and v along -y (v runs down the image, as glTF's does), under
//! a directional light, seen straight down; one constant texel of the normal texture
//! tilts every normal. The reference is the tangent-space formula of glTF 2.0
//! ("Materials", normalTexture) written out here: the texel `c` is the normal
//! `2c - 1` with x and y times the scale, in the frame tangent = +u = +x, bitangent =
//! up the image = -v = +y, normal = +z; classic units, `kd E max(N.L, 0)`.

use base64::Engine as _;
use whitted::film::FilmSpec;
use whitted::integrator::{Settings, render};
use whitted::scene::gltf::load_slice;
use whitted_geometry::{Accel, BvhQuality};

/// The diffuse layer at the centre of the plane whose normal texture is the one texel
/// `texel` with `scale`, under a light of 1 W/m² toward `to_light`. `tangents` gives the
/// file a TANGENT attribute (`[x, y, z, w]` at every vertex).
fn centre_diffuse(texel: [u8; 3], scale: f32, to_light: [f32; 3], tangents: Option<[f32; 4]>) -> f32 {
    let positions: [f32; 12] = [-10.0, -10.0, 0.0, 10.0, -10.0, 0.0, 10.0, 10.0, 0.0, -10.0, 10.0, 0.0];
    let uvs: [f32; 8] = [0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0];
    let normals: [f32; 12] = [0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0];
    let tangent = tangents.unwrap_or([0.0; 4]);
    let mut bytes: Vec<u8> = positions.iter().chain(&uvs).chain(&normals).flat_map(|f| f.to_le_bytes()).collect();
    bytes.extend(tangent.repeat(4).iter().flat_map(|f| f.to_le_bytes()));
    bytes.extend([0u16, 1, 2, 0, 2, 3].iter().flat_map(|i| i.to_le_bytes()));
    let b64 = base64::engine::general_purpose::STANDARD.encode(&bytes);
    let img = image::RgbImage::from_pixel(1, 1, image::Rgb(texel));
    let mut png = std::io::Cursor::new(Vec::new());
    img.write_to(&mut png, image::ImageFormat::Png).unwrap();
    let png = base64::engine::general_purpose::STANDARD.encode(png.into_inner());
    let tangent_attribute = if tangents.is_some() { r#", "TANGENT": 3"# } else { "" };
    // The light shines along -to_light; a directional light points down its node's -z.
    let l = glam::Vec3::from_array(to_light).normalize();
    let rotation = glam::Quat::from_rotation_arc(glam::Vec3::Z, l);
    let file = format!(
        r#"{{"asset": {{"version": "2.0"}},
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {{"KHR_lights_punctual": {{"lights": [{{"type": "directional", "intensity": 1}}]}}}},
        "scene": 0,
        "scenes": [{{"nodes": [0, 1, 2], "extras": {{"whitted": {{"ambient": 0}}}}}}],
        "nodes": [{{"mesh": 0}},
                  {{"camera": 0, "translation": [0, 0, 5]}},
                  {{"rotation": [{}, {}, {}, {}], "extensions": {{"KHR_lights_punctual": {{"light": 0}}}}}}],
        "cameras": [{{"type": "perspective", "perspective": {{"yfov": 0.5, "znear": 0.1}}}}],
        "materials": [{{"normalTexture": {{"index": 0, "scale": {scale}}}, "extras": {{"whitted_phong": {{"kd": 1, "ks": 0}}}}}}],
        "textures": [{{"source": 0}}],
        "images": [{{"uri": "data:image/png;base64,{png}"}}],
        "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0, "TEXCOORD_0": 1, "NORMAL": 2{tangent_attribute}}},
                     "indices": 4, "material": 0}}]}}],
        "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-10, -10, 0], "max": [10, 10, 0]}},
                      {{"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"}},
                      {{"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC3"}},
                      {{"bufferView": 3, "componentType": 5126, "count": 4, "type": "VEC4"}},
                      {{"bufferView": 4, "componentType": 5123, "count": 6, "type": "SCALAR"}}],
        "bufferViews": [{{"buffer": 0, "byteLength": 48}}, {{"buffer": 0, "byteOffset": 48, "byteLength": 32}},
                        {{"buffer": 0, "byteOffset": 80, "byteLength": 48}}, {{"buffer": 0, "byteOffset": 128, "byteLength": 64}},
                        {{"buffer": 0, "byteOffset": 192, "byteLength": 12}}],
        "buffers": [{{"byteLength": {}, "uri": "data:application/octet-stream;base64,{b64}"}}]}}"#,
        rotation.x,
        rotation.y,
        rotation.z,
        rotation.w,
        bytes.len()
    );
    let mut scene = load_slice(file.as_bytes(), "bumped.gltf", None).unwrap();
    let camera = scene.cameras[0].clone();
    let accel = Accel::build(std::mem::take(&mut scene.meshes), BvhQuality::Medium);
    let r = render(&scene, &accel, &camera, &FilmSpec::new(33, 33), &Settings::with_depth(0), &|_, _| {});
    r.film.get(16, 16).diffuse.r
}

/// `max(N.L, 0)` for the texel's normal in the frame (+x, `bitangent` · y, +z), from
/// the formula.
fn reference(texel: [u8; 3], scale: f64, to_light: [f64; 3], bitangent: f64) -> f64 {
    let c = texel.map(|v| 2.0 * v as f64 / 255.0 - 1.0);
    let n = [c[0] * scale, c[1] * scale * bitangent, c[2]];
    let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    let l_len = (to_light[0].powi(2) + to_light[1].powi(2) + to_light[2].powi(2)).sqrt();
    ((n[0] * to_light[0] + n[1] * to_light[1] + n[2] * to_light[2]) / (len * l_len)).max(0.0)
}

fn check(texel: [u8; 3], scale: f32, to_light: [f32; 3], tangents: Option<[f32; 4]>) {
    let got = centre_diffuse(texel, scale, to_light, tangents) as f64;
    let bitangent = tangents.map_or(1.0, |t| t[3] as f64);
    let want = reference(texel, scale as f64, to_light.map(f64::from), bitangent);
    assert!((got - want).abs() < 1e-5, "texel {texel:?} scale {scale} light {to_light:?}: {got} against {want}");
}

/// Without TANGENT the frame comes from the texture coordinates: red tilts the normal
/// toward +u (+x), green up the image (+y); the scale stretches both. A light along
/// one tilt brightens, along the other darkens, so a sign error in either fails.
#[test]
fn normal_textures_tilt_the_normal_in_the_uv_frame() {
    let flat = [128, 128, 255];
    check(flat, 1.0, [1.0, 0.0, 1.0], None);
    let toward_x = [224, 128, 224];
    check(toward_x, 1.0, [1.0, 0.0, 1.0], None);
    check(toward_x, 1.0, [-1.0, 0.0, 1.0], None);
    let toward_y = [128, 224, 224];
    check(toward_y, 1.0, [0.0, 1.0, 1.0], None);
    check(toward_y, 1.0, [0.0, -1.0, 1.0], None);
    check(toward_y, 0.5, [0.0, 1.0, 1.0], None);
    // Not the unmapped plane: the tilt changes the light by more than the tolerance.
    assert!((reference(toward_y, 1.0, [0.0, 1.0, 1.0], 1.0) - reference(flat, 1.0, [0.0, 1.0, 1.0], 1.0)).abs() > 0.1);
}

/// With TANGENT the file's frame is used: a tangent along +x with w = 1 is the frame
/// above; w = -1 turns the bitangent, so green then tilts toward -y; a tangent along
/// +y (w = 1) makes red tilt toward +y and green toward -x.
#[test]
fn the_files_tangents_set_the_frame() {
    let (toward_x, toward_y) = ([224, 128, 224], [128, 224, 224]);
    check(toward_y, 1.0, [0.0, 1.0, 1.0], Some([1.0, 0.0, 0.0, 1.0]));
    check(toward_y, 1.0, [0.0, 1.0, 1.0], Some([1.0, 0.0, 0.0, -1.0]));
    check(toward_y, 1.0, [0.0, -1.0, 1.0], Some([1.0, 0.0, 0.0, -1.0]));
    let turned = |texel: [u8; 3], to_light: [f32; 3]| {
        let got = centre_diffuse(texel, 1.0, to_light, Some([0.0, 1.0, 0.0, 1.0])) as f64;
        // The frame (+y, -x, +z): the light seen in it is (l.y, -l.x, l.z).
        let want = reference(texel, 1.0, [to_light[1] as f64, -to_light[0] as f64, to_light[2] as f64], 1.0);
        assert!((got - want).abs() < 1e-5, "turned {texel:?} {to_light:?}: {got} against {want}");
    };
    turned(toward_x, [0.0, 1.0, 1.0]);
    turned(toward_y, [-1.0, 0.0, 1.0]);
}
