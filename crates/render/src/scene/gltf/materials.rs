//! Materials: glTF's metallic-roughness mapped to Phong (docs/materials.md) with the
//! `whitted_phong` overrides, base-color textures decoded to linear RGB with their
//! sampler's wrap modes, and KHR_texture_transform.

use glam::{Affine2, Mat2, Vec2};
use whitted_shading::{Material, Model, Reflectance, Rgb, Units};

use super::Loader;
use crate::error::LoadError;
use crate::scene::{SceneMaterial, Texture, TextureBinding, Wrap};
use crate::srgb::srgb_to_linear;

/// The largest texture whitted decodes, per side.
const MAX_TEXTURE_SIDE: u32 = 16384;

impl Loader<'_> {
    /// The materials, and for each the UV set its texture reads (None: no UVs needed).
    pub(super) fn materials(&self) -> Result<(Vec<SceneMaterial>, Vec<Option<u32>>), LoadError> {
        let mut out = Vec::new();
        let mut uv_sets = Vec::new();
        for m in self.doc.materials() {
            let what = format!(
                "material {}{}",
                m.index().unwrap_or(0),
                m.name().map(|n| format!(" '{n}'")).unwrap_or_default()
            );
            let pbr = m.pbr_metallic_roughness();
            let [r, g, b, _] = pbr.base_color_factor();
            let mut material = material_from_pbr(Rgb::new(r, g, b), pbr.metallic_factor(), pbr.roughness_factor());
            material.name = m.name().unwrap_or("unnamed").to_string();
            self.apply_phong_extras(m.extras(), &what, &mut material)?;
            let binding = pbr.base_color_texture().map(|info| {
                let transform = info.texture_transform();
                let tex_coord = transform.as_ref().and_then(|t| t.tex_coord()).unwrap_or(info.tex_coord());
                TextureBinding {
                    texture: info.texture().index(),
                    tex_coord,
                    transform: transform.map(|t| texture_transform(t.offset(), t.rotation(), t.scale())),
                }
            });
            uv_sets.push(binding.as_ref().map(|b| b.tex_coord));
            out.push(SceneMaterial { material, base_color_texture: binding });
        }
        uv_sets.push(None); // the default material
        Ok((out, uv_sets))
    }

    /// Decodes the textures that materials use; the bindings' indices are rewritten to
    /// index the returned list.
    pub(super) fn textures(&self, materials: &[SceneMaterial]) -> Result<Vec<Texture>, LoadError> {
        let used: std::collections::BTreeSet<usize> =
            materials.iter().filter_map(|m| m.base_color_texture.as_ref()).map(|b| b.texture).collect();
        let mut decoded = Vec::new();
        for texture in self.doc.textures() {
            if !used.contains(&texture.index()) {
                decoded.push(None);
                continue;
            }
            decoded.push(Some(self.texture(&texture)?));
        }
        // Keep the glTF indexing: unused textures become a 1x1 white placeholder.
        Ok(decoded
            .into_iter()
            .map(|t| {
                t.unwrap_or(Texture {
                    width: 1,
                    height: 1,
                    texels: vec![Rgb::WHITE],
                    wrap_s: Wrap::Repeat,
                    wrap_t: Wrap::Repeat,
                })
            })
            .collect())
    }

    /// Decodes one texture's image to linear RGB and reads its sampler's wrap modes.
    fn texture(&self, texture: &gltf::Texture) -> Result<Texture, LoadError> {
        let image = texture.source();
        let what = format!("image {}{}", image.index(), image.name().map(|n| format!(" '{n}'")).unwrap_or_default());
        let bytes = match image.source() {
            gltf::image::Source::View { view, .. } => self.view_bytes(&view, &what)?.to_vec(),
            gltf::image::Source::Uri { uri, .. } => self.read_uri(uri, &what)?,
        };
        let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|e| self.invalid(&what, format!("cannot read: {e}")))?;
        let mut limits = image::Limits::default();
        limits.max_image_width = Some(MAX_TEXTURE_SIDE);
        limits.max_image_height = Some(MAX_TEXTURE_SIDE);
        reader.limits(limits);
        let decoded = reader.decode().map_err(|e| self.invalid(&what, format!("cannot decode: {e}")))?.to_rgb8();
        let lut: Vec<f32> = (0..256).map(|v| srgb_to_linear(v as f32 / 255.0)).collect();
        let texels =
            decoded.pixels().map(|p| Rgb::new(lut[p[0] as usize], lut[p[1] as usize], lut[p[2] as usize])).collect();
        let wrap = |mode| match mode {
            gltf::texture::WrappingMode::Repeat => Wrap::Repeat,
            gltf::texture::WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
            gltf::texture::WrappingMode::ClampToEdge => Wrap::ClampToEdge,
        };
        let sampler = texture.sampler();
        Ok(Texture {
            width: decoded.width() as usize,
            height: decoded.height() as usize,
            texels,
            wrap_s: wrap(sampler.wrap_s()),
            wrap_t: wrap(sampler.wrap_t()),
        })
    }
}

/// Phong parameters from glTF's metallic-roughness (docs/materials.md):
/// `kd = base (1 - metallic)`, `ks = mix(0.04, base, metallic)`,
/// `n = 2 / roughness^4 - 2` clamped to [1, 10000], `kr = base metallic (1 - roughness)^2`,
/// `ka = kd`, lit in [`Units::Viewer`] (the Lambert `kd/π`, a normalised lobe, lights in
/// watts) as glTF viewers light these parameters.
pub fn material_from_pbr(base: Rgb, metallic: f32, roughness: f32) -> Material {
    let metallic = metallic.clamp(0.0, 1.0);
    let roughness = roughness.clamp(0.0, 1.0);
    let kd = base * (1.0 - metallic);
    let ks = Rgb::grey(0.04) * (1.0 - metallic) + base * metallic;
    let alpha2 = (roughness * roughness).powi(2).max(1e-12);
    let shininess = (2.0 / alpha2 - 2.0).clamp(1.0, 10000.0);
    let kr = base * (metallic * (1.0 - roughness).powi(2));
    let reflectance = Reflectance { ka: kd, kd, ks, shininess, model: Model::Phong, units: Units::Viewer };
    Material { name: String::new(), reflectance, kr }
}

/// KHR_texture_transform: `T(offset) R(rotation) S(scale)`, `rotation` in radians.
///
/// The extension's rotation turns the other way than glam's angle: its matrix is
/// `Mat2::from_angle(-rotation)`, written out here so that every entry is one product
/// (and so the same bits for the same input).
fn texture_transform(offset: [f32; 2], rotation: f32, scale: [f32; 2]) -> Affine2 {
    let (sin, cos) = rotation.sin_cos();
    let [sx, sy] = scale;
    let matrix = Mat2::from_cols(Vec2::new(cos * sx, -sin * sx), Vec2::new(sin * sy, cos * sy));
    Affine2::from_mat2_translation(matrix, Vec2::from_array(offset))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pbr_mapping_end_points() {
        let base = Rgb::new(0.8, 0.4, 0.2);
        let dielectric = material_from_pbr(base, 0.0, 1.0);
        assert_eq!(dielectric.reflectance.kd, base);
        assert_eq!(dielectric.reflectance.ks, Rgb::grey(0.04));
        assert_eq!(dielectric.reflectance.shininess, 1.0);
        assert_eq!(dielectric.kr, Rgb::BLACK);
        let mirror = material_from_pbr(base, 1.0, 0.0);
        assert_eq!(mirror.reflectance.kd, Rgb::BLACK);
        assert_eq!(mirror.reflectance.ks, base);
        assert_eq!(mirror.reflectance.shininess, 10000.0);
        assert_eq!(mirror.kr, base);
        // roughness 0.5: alpha = 0.25, n = 2/0.0625 - 2 = 30.
        assert_eq!(material_from_pbr(base, 0.0, 0.5).reflectance.shininess, 30.0);
    }

    #[test]
    fn texture_transform_scales_then_offsets() {
        let t = texture_transform([0.5, 0.25], 0.0, [2.0, 1.0]);
        assert_eq!(t, Affine2::from_cols_array(&[2.0, 0.0, 0.0, 1.0, 0.5, 0.25]));
        assert_eq!(t.transform_point2(Vec2::new(1.0, 1.0)), Vec2::new(2.5, 1.25));
    }

    /// A quarter turn takes the u axis to -v (glam's angle would take it to +v).
    #[test]
    fn texture_transform_turns_against_glams_angle() {
        for rotation in [std::f32::consts::FRAC_PI_2, 0.3, -2.0, 100.0] {
            let t = texture_transform([0.1, -3.0], rotation, [2.0, 0.5]);
            let glam = Affine2::from_scale_angle_translation(Vec2::new(2.0, 0.5), -rotation, Vec2::new(0.1, -3.0));
            assert!(t.abs_diff_eq(glam, 1e-6), "rotation {rotation}");
        }
        let quarter = texture_transform([0.0; 2], std::f32::consts::FRAC_PI_2, [1.0; 2]);
        assert!(quarter.transform_point2(Vec2::X).abs_diff_eq(Vec2::NEG_Y, 1e-7));
    }

    /// The texture coordinates are those of the 2x3 row form `uv' = (a . (u, v, 1),
    /// b . (u, v, 1))` bit for bit: glam's Mat2 * Vec2 is the same products and sums.
    #[test]
    fn texture_transform_matches_the_row_form_bit_for_bit() {
        let values = [0.0, -0.0, 1.0, -1.0, 0.3, 2.5, -7.25, 1e-3, 123.456, 1e20, f32::MIN_POSITIVE];
        for (i, &rotation) in values.iter().enumerate() {
            let offset = [values[(i + 1) % values.len()], values[(i + 5) % values.len()]];
            let scale = [values[(i + 2) % values.len()], values[(i + 7) % values.len()]];
            let t = texture_transform(offset, rotation, scale);
            let (s, c) = rotation.sin_cos();
            let (a, b) = ([c * scale[0], s * scale[1], offset[0]], [-s * scale[0], c * scale[1], offset[1]]);
            for &u in &values {
                for &v in &values {
                    let row_form = Vec2::new(a[0] * u + a[1] * v + a[2], b[0] * u + b[1] * v + b[2]);
                    let uv = t.transform_point2(Vec2::new(u, v));
                    assert_eq!(uv.to_array().map(f32::to_bits), row_form.to_array().map(f32::to_bits), "{u} {v}");
                }
            }
        }
    }
}
