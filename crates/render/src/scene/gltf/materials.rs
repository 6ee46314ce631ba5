//! Materials: glTF's metallic-roughness mapped to Phong (docs/materials.md) with the
//! `whitted_phong` overrides, base-color textures decoded to linear RGB with their
//! sampler's wrap modes, and KHR_texture_transform.

use glam::{Affine2, Mat2, Vec2};
use whitted_shading::{Material, Model, Reflectance, Rgb, Transmission, Units};

use super::Loader;
use crate::error::LoadError;
use crate::scene::{AlphaMode, Emission, Pbr, SceneMaterial, SpecGloss, Texture, TextureBinding, Wrap};
use crate::srgb::srgb_to_linear;

/// The TEXCOORD sets a material's textures read: the mesh's first and second texture
/// coordinates.
pub(super) type UvSets = [Option<u32>; 2];

/// The largest texture whitted decodes, per side.
const MAX_TEXTURE_SIDE: u32 = 16384;

impl Loader<'_> {
    /// The materials, and for each the TEXCOORD sets its textures read: the mesh's first
    /// and second texture coordinates (None: not needed).
    pub(super) fn materials(&self) -> Result<(Vec<SceneMaterial>, Vec<UvSets>), LoadError> {
        let mut out = Vec::new();
        let mut uv_sets = Vec::new();
        for m in self.doc.materials() {
            let what = format!(
                "material {}{}",
                m.index().unwrap_or(0),
                m.name().map(|n| format!(" '{n}'")).unwrap_or_default()
            );
            let pbr = m.pbr_metallic_roughness();
            let [r, g, b, mut alpha] = pbr.base_color_factor();
            let base = Rgb::new(r, g, b);
            // KHR_materials_ior and KHR_materials_specular set a dielectric's reflectance
            // at normal incidence (glTF's 4% is ior 1.5's).
            let ior = m.ior().unwrap_or(1.5);
            if !ior.is_finite() || !(ior == 0.0 || ior >= 1.0) {
                return Err(self.invalid(&what, format!("ior {ior} is not 0 or a finite number >= 1")));
            }
            // In f64, so that ior 1.5 gives 0.04 to the bit.
            let ior = ior as f64;
            let mut dielectric_f0 =
                Rgb::grey(if ior == 0.0 { 1.0 } else { ((ior - 1.0) / (ior + 1.0)).powi(2) as f32 });
            if let Some(specular) = m.specular() {
                let color = Rgb::from_array(specular.specular_color_factor());
                let factor = specular.specular_factor();
                if !color.is_finite()
                    || !factor.is_finite()
                    || factor < 0.0
                    || color.to_array().iter().any(|c| *c < 0.0)
                {
                    return Err(self.invalid(&what, "KHR_materials_specular factors must be finite and >= 0"));
                }
                let f0 = dielectric_f0 * color;
                dielectric_f0 = Rgb::new(f0.r.min(1.0), f0.g.min(1.0), f0.b.min(1.0)) * factor;
            }
            // KHR_materials_transmission: the light it transmits is not reflected diffusely,
            // but refracted (or, without KHR_materials_volume, passed through a thin wall).
            let transmission = m.transmission().map_or(0.0, |t| t.transmission_factor());
            if !(0.0..=1.0).contains(&transmission) {
                return Err(self.invalid(&what, format!("transmissionFactor {transmission} is not in [0, 1]")));
            }
            let dielectric = self.dielectric(&m, &what, base, transmission, ior as f32)?;
            let mut material = transmissive(
                material_from_pbr_f0(base, pbr.metallic_factor(), pbr.roughness_factor(), dielectric_f0),
                transmission,
            );
            let mut base_color_texture = pbr.base_color_texture().map(|info| binding(&info));
            // KHR_materials_pbrSpecularGlossiness, where the file gives it, in place of
            // its metallic-roughness fallback; its diffuse texture takes the base color's
            // place (sRGB, its alpha the material's).
            let spec_gloss = m.pbr_specular_glossiness().map(|sg| {
                let [r, g, b, a] = sg.diffuse_factor();
                alpha = a;
                base_color_texture = sg.diffuse_texture().map(|info| binding(&info));
                SpecGloss {
                    diffuse: Rgb::new(r, g, b),
                    specular: Rgb::from_array(sg.specular_factor()),
                    glossiness: sg.glossiness_factor(),
                    texture: sg.specular_glossiness_texture().map(|info| binding(&info)),
                }
            });
            if let Some(sg) = &spec_gloss {
                material = material_from_spec_gloss(sg.diffuse, sg.specular, sg.glossiness);
            }
            // The metal part transmits nothing: `SceneMaterial::transmission_at` takes
            // the metallic at each point away (a metallicFactor of 1 is often the texture's
            // scale, its blue channel 0 on the glass); only a metal without a texture to
            // say otherwise loses its dielectric here.
            let all_metal = pbr.metallic_factor() >= 1.0 && pbr.metallic_roughness_texture().is_none();
            material.transmission = dielectric.filter(|_| !all_metal);
            material.name = m.name().unwrap_or("unnamed").to_string();
            self.apply_phong_extras(m.extras(), &what, &mut material)?;
            // Mapped from metallic-roughness or specular-glossiness (not overridden by
            // whitted_phong): mapped again per texel where a texture says more.
            let mapped = material.reflectance.units == Units::Viewer;
            let mut spec_gloss = spec_gloss.filter(|_| mapped);
            let pbr = (mapped && spec_gloss.is_none()).then(|| Pbr {
                base,
                metallic: pbr.metallic_factor(),
                roughness: pbr.roughness_factor(),
                dielectric_f0,
                transmission,
                metallic_roughness_texture: pbr.metallic_roughness_texture().map(|info| binding(&info)),
            });
            let strength = m.emissive_strength().unwrap_or(1.0);
            if !strength.is_finite() || strength < 0.0 {
                return Err(self.invalid(&what, format!("emissiveStrength {strength} is not a finite number >= 0")));
            }
            let emissive = Rgb::from_array(m.emissive_factor()) * strength;
            if !emissive.is_finite() || emissive.to_array().iter().any(|c| *c < 0.0) {
                return Err(self.invalid(&what, "emissiveFactor is negative or not finite"));
            }
            let mut emission = (!emissive.is_black()).then(|| Emission {
                factor: emissive,
                texture: m.emissive_texture().map(|info| binding(&info)),
                vertex_colors: false,
            });
            let mut pbr = pbr;
            if m.unlit() {
                // KHR_materials_unlit: the base color is the surface's color as it stands,
                // lit by nothing, reflecting nothing.
                emission = Some(Emission { factor: base, texture: base_color_texture.clone(), vertex_colors: true });
                let black = Reflectance { ka: Rgb::BLACK, kd: Rgb::BLACK, ks: Rgb::BLACK, ..material.reflectance };
                (material.reflectance, material.kr, pbr) = (black, Rgb::BLACK, None);
                material.transmission = None;
                spec_gloss = None;
            }
            let occlusion = m.occlusion_texture().filter(|_| !m.unlit()).map(|o| {
                let binding =
                    raw_binding(o.texture().index(), o.tex_coord(), o.extension_value("KHR_texture_transform"));
                (binding, o.strength().clamp(0.0, 1.0))
            });
            let normal_texture = m.normal_texture().filter(|_| !m.unlit()).map(|t| {
                let binding =
                    raw_binding(t.texture().index(), t.tex_coord(), t.extension_value("KHR_texture_transform"));
                (binding, t.scale())
            });
            if let Some((_, scale)) = &normal_texture
                && !scale.is_finite()
            {
                return Err(self.invalid(&what, format!("normalTexture scale {scale} is not finite")));
            }
            // The material's TEXCOORD sets, the base color's first: each binding reads the
            // mesh's first or second coordinates. A third set is read from the first.
            let (mut occlusion, mut normal_texture) = (occlusion, normal_texture);
            let mut sets: Vec<u32> = Vec::new();
            let bindings = [
                base_color_texture.as_mut(),
                pbr.as_mut().and_then(|p| p.metallic_roughness_texture.as_mut()),
                spec_gloss.as_mut().and_then(|sg| sg.texture.as_mut()),
                emission.as_mut().and_then(|e| e.texture.as_mut()),
                occlusion.as_mut().map(|(b, _)| b),
                normal_texture.as_mut().map(|(b, _)| b),
            ];
            for b in bindings.into_iter().flatten() {
                let slot = sets.iter().position(|&s| s == b.tex_coord).unwrap_or_else(|| {
                    sets.push(b.tex_coord);
                    sets.len() - 1
                });
                b.slot = if slot < 2 { slot } else { 0 };
            }
            uv_sets.push([sets.first().copied(), sets.get(1).copied()]);
            let alpha_mode = match m.alpha_mode() {
                gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
                // glTF's default cutoff is 0.5.
                gltf::material::AlphaMode::Mask => AlphaMode::Mask { cutoff: m.alpha_cutoff().unwrap_or(0.5) },
                gltf::material::AlphaMode::Blend => AlphaMode::Blend,
            };
            if !alpha.is_finite() || !(0.0..=1.0).contains(&alpha) {
                return Err(self.invalid(&what, format!("baseColorFactor alpha {alpha} is not in [0, 1]")));
            }
            if let AlphaMode::Mask { cutoff } = alpha_mode
                && !(cutoff.is_finite() && cutoff >= 0.0)
            {
                return Err(self.invalid(&what, format!("alphaCutoff {cutoff} is not a finite number >= 0")));
            }
            out.push(SceneMaterial {
                material,
                base_color_texture,
                pbr,
                double_sided: m.double_sided(),
                alpha_mode,
                alpha,
                emission,
                occlusion,
                normal_texture,
                spec_gloss,
            });
        }
        uv_sets.push([None, None]); // the default material
        Ok((out, uv_sets))
    }

    /// The dielectric of a material with KHR_materials_transmission's `factor` (none
    /// at 0), tinted by `base`, of index `ior` (KHR_materials_ior; an ior of 0, which
    /// the extension allows for a surface that reflects everything, transmits
    /// nothing): a solid with KHR_materials_volume's absorption where the extension
    /// gives a thickness above 0, else a thin wall, as the extensions define them.
    fn dielectric(
        &self,
        m: &gltf::Material,
        what: &str,
        base: Rgb,
        factor: f32,
        ior: f32,
    ) -> Result<Option<Transmission>, LoadError> {
        if factor == 0.0 || ior == 0.0 {
            return Ok(None);
        }
        let mut t = Transmission { factor, tint: base, thin: true, ..Transmission::glass(ior) };
        if let Some(volume) = m.volume()
            && volume.thickness_factor() != 0.0
        {
            let (thickness, distance) = (volume.thickness_factor(), volume.attenuation_distance());
            let color = Rgb::from_array(volume.attenuation_color());
            if !(thickness.is_finite() && thickness > 0.0) {
                return Err(self.invalid(what, format!("thicknessFactor {thickness} is not a finite number >= 0")));
            }
            if distance.is_nan() || distance <= 0.0 {
                return Err(self.invalid(what, format!("attenuationDistance {distance} is not a number > 0")));
            }
            if !color.is_finite() || color.to_array().iter().any(|c| !(0.0..=1.0).contains(c)) {
                return Err(self.invalid(what, "attenuationColor must be three numbers in [0, 1]"));
            }
            (t.thin, t.attenuation_color, t.attenuation_distance) = (false, color, distance);
        }
        Ok(Some(t))
    }

    /// Decodes the textures that materials use: base colors and emission from sRGB at their glTF
    /// index (unused indices hold a 1x1 white placeholder), with their alpha where a
    /// material that is not opaque reads it, metallic-roughness textures, whose values
    /// are linear, after them, their bindings' indices rewritten to point there.
    pub(super) fn textures(&self, materials: &mut [SceneMaterial]) -> Result<Vec<Texture>, LoadError> {
        let used: std::collections::BTreeSet<usize> = materials
            .iter()
            .flat_map(|m| {
                [
                    m.base_color_texture.as_ref(),
                    m.emission.as_ref().and_then(|e| e.texture.as_ref()),
                    m.spec_gloss.as_ref().and_then(|sg| sg.texture.as_ref()),
                ]
            })
            .flatten()
            .map(|b| b.texture)
            .collect();
        // Alpha where a material that is not opaque reads it, and the glossiness that a
        // specular-glossiness texture keeps in its alpha.
        let with_alpha: std::collections::BTreeSet<usize> = materials
            .iter()
            .filter(|m| m.alpha_mode != AlphaMode::Opaque)
            .filter_map(|m| m.base_color_texture.as_ref())
            .chain(materials.iter().filter_map(|m| m.spec_gloss.as_ref().and_then(|sg| sg.texture.as_ref())))
            .map(|b| b.texture)
            .collect();
        let placeholder = || Texture {
            width: 1,
            height: 1,
            texels: vec![Rgb::WHITE],
            alpha: Vec::new(),
            wrap_s: Wrap::Repeat,
            wrap_t: Wrap::Repeat,
            nearest: false,
        };
        let mut decoded = Vec::new();
        for texture in self.doc.textures() {
            let i = texture.index();
            decoded.push(if used.contains(&i) {
                self.texture(&texture, true, with_alpha.contains(&i))?
            } else {
                placeholder()
            });
        }
        // Linear textures (metallic-roughness, occlusion and normals; the first two often
        // one image), once each.
        let mut linear = std::collections::BTreeMap::new();
        for m in materials.iter_mut() {
            let mr = m.pbr.as_mut().and_then(|p| p.metallic_roughness_texture.as_mut());
            let occlusion = m.occlusion.as_mut().map(|(b, _)| b);
            let normal = m.normal_texture.as_mut().map(|(b, _)| b);
            for binding in [mr, occlusion, normal].into_iter().flatten() {
                let index = match linear.get(&binding.texture) {
                    Some(&index) => index,
                    None => {
                        let texture = self.doc.textures().nth(binding.texture).expect("the parser checked the index");
                        decoded.push(self.texture(&texture, false, false)?);
                        linear.insert(binding.texture, decoded.len() - 1);
                        decoded.len() - 1
                    }
                };
                binding.texture = index;
            }
        }
        Ok(decoded)
    }

    /// Decodes one texture's image to linear RGB (from sRGB when `srgb`, else as the
    /// values stand), with its alpha plane when `alpha` and the image has one, and reads
    /// its sampler's wrap modes.
    fn texture(&self, texture: &gltf::Texture, srgb: bool, alpha: bool) -> Result<Texture, LoadError> {
        let image = texture.source();
        let what = format!("image {}{}", image.index(), image.name().map(|n| format!(" '{n}'")).unwrap_or_default());
        let bytes = match image.source() {
            gltf::image::Source::View { view, .. } => self.view_bytes(&view, &what)?.to_vec(),
            gltf::image::Source::Uri { uri, .. } => self.read_uri(uri, &what)?,
        };
        // The JPEG decoder draws what a truncated file holds without an error; say so.
        if image::guess_format(&bytes).ok() == Some(image::ImageFormat::Jpeg) && !ends_with_jpeg_eoi(&bytes) {
            self.notes.borrow_mut().push(format!(
                "{what}: the JPEG does not end with its end-of-image marker (truncated?); drawn as far as it decodes"
            ));
        }
        let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|e| self.invalid(&what, format!("cannot read: {e}")))?;
        let mut limits = image::Limits::default();
        limits.max_image_width = Some(MAX_TEXTURE_SIDE);
        limits.max_image_height = Some(MAX_TEXTURE_SIDE);
        reader.limits(limits);
        let image =
            reader.decode().map_err(|e| self.invalid(&what, format!("cannot decode: {}", e.to_string().trim())))?;
        // glTF's alpha is linear, whatever the color's encoding.
        let alpha = if alpha && image.color().has_alpha() {
            image.to_rgba8().pixels().map(|p| p[3] as f32 / 255.0).collect()
        } else {
            Vec::new()
        };
        let decoded = image.to_rgb8();
        let lut: Vec<f32> =
            (0..256).map(|v| if srgb { srgb_to_linear(v as f32 / 255.0) } else { v as f32 / 255.0 }).collect();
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
            alpha,
            wrap_s: wrap(sampler.wrap_s()),
            wrap_t: wrap(sampler.wrap_t()),
            nearest: sampler.mag_filter() == Some(gltf::texture::MagFilter::Nearest),
        })
    }
}

/// Whether a JPEG file ends with its end-of-image marker (FF D9), padding zeros aside.
fn ends_with_jpeg_eoi(bytes: &[u8]) -> bool {
    let end = bytes.iter().rposition(|&b| b != 0).map_or(0, |i| i + 1);
    bytes[..end].ends_with(&[0xFF, 0xD9])
}

/// A texture reference with its KHR_texture_transform (whose texCoord wins).
fn binding(info: &gltf::texture::Info) -> TextureBinding {
    let transform = info.texture_transform();
    let tex_coord = transform.as_ref().and_then(|t| t.tex_coord()).unwrap_or(info.tex_coord());
    TextureBinding {
        texture: info.texture().index(),
        tex_coord,
        slot: 0,
        transform: transform.map(|t| texture_transform(t.offset(), t.rotation(), t.scale())),
    }
}

/// A binding of the normal or occlusion texture, whose KHR_texture_transform the gltf
/// crate leaves untyped: read from its JSON (`offset`, `rotation`, `scale`, `texCoord`,
/// each optional, defaults as the extension gives them; values of the wrong type are
/// taken as absent).
fn raw_binding(texture: usize, tex_coord: u32, transform: Option<&gltf::json::Value>) -> TextureBinding {
    let Some(t) = transform else { return TextureBinding { texture, tex_coord, slot: 0, transform: None } };
    let pair = |key: &str, default: [f32; 2]| -> [f32; 2] {
        let v = t.get(key).and_then(|v| v.as_array());
        match v.map(|a| a.iter().map(|x| x.as_f64()).collect::<Vec<_>>()).as_deref() {
            Some([Some(a), Some(b)]) => [*a as f32, *b as f32],
            _ => default,
        }
    };
    let rotation = t.get("rotation").and_then(|v| v.as_f64()).unwrap_or(0.0) as f32;
    let tex_coord = t.get("texCoord").and_then(|v| v.as_u64()).map_or(tex_coord, |v| v as u32);
    TextureBinding {
        texture,
        tex_coord,
        slot: 0,
        transform: Some(texture_transform(pair("offset", [0.0, 0.0]), rotation, pair("scale", [1.0, 1.0]))),
    }
}

/// Phong parameters from glTF's metallic-roughness (docs/materials.md):
/// `kd = base (1 - metallic)`, `ks = mix(0.04, base, metallic)`,
/// `n = 2 / roughness^4 - 2` clamped to [1, 10000], `kr = base metallic (1 - roughness)^2`,
/// `ka = kd + (ks - kr)` ([`ambient_reflectance`]), lit in [`Units::Viewer`] (the Lambert `kd/π`, a normalised lobe, lights in
/// watts) as glTF viewers light these parameters.
pub fn material_from_pbr(base: Rgb, metallic: f32, roughness: f32) -> Material {
    material_from_pbr_f0(base, metallic, roughness, Rgb::grey(0.04))
}

/// [`material_from_pbr`] with a dielectric's reflectance at normal incidence `f0` in
/// place of glTF's 0.04 (`ks = mix(f0, base, metallic)`): `((ior - 1) / (ior + 1))²` from
/// KHR_materials_ior, times KHR_materials_specular's color (clamped to 1) and factor.
pub fn material_from_pbr_f0(base: Rgb, metallic: f32, roughness: f32, f0: Rgb) -> Material {
    let metallic = metallic.clamp(0.0, 1.0);
    let roughness = roughness.clamp(0.0, 1.0);
    let kd = base * (1.0 - metallic);
    let ks = f0 * (1.0 - metallic) + base * metallic;
    let kr = base * (metallic * (1.0 - roughness).powi(2));
    viewer_material(kd, ks, phong_exponent(roughness), kr)
}

/// The Phong exponent with the highlight width of glTF's roughness `r` (in [0, 1]):
/// `2 / alpha² - 2` with `alpha = r²` (Walter et al. 2007, eq. 33), clamped to [1, 10000].
fn phong_exponent(roughness: f32) -> f32 {
    let alpha2 = (roughness * roughness).powi(2).max(1e-12);
    (2.0 / alpha2 - 2.0).clamp(1.0, 10000.0)
}

/// A Phong material lit in [`Units::Viewer`], with the mapped `ka`
/// ([`ambient_reflectance`]).
fn viewer_material(kd: Rgb, ks: Rgb, shininess: f32, kr: Rgb) -> Material {
    let ka = ambient_reflectance(kd, ks, kr);
    let reflectance = Reflectance { ka, kd, ks, shininess, model: Model::Phong, units: Units::Viewer };
    Material { name: String::new(), reflectance, kr, transmission: None }
}

/// Phong parameters from KHR_materials_pbrSpecularGlossiness (docs/materials.md), in
/// [`Units::Viewer`]: `ks = specular`, `kd = diffuse (1 - max(specular))` (the extension's
/// `c_diff`), `n` from the roughness `1 - glossiness` as for metallic-roughness, and `kr =
/// (specular - 0.04) / 0.96 × glossiness²` clamped at 0 (the share of the specular color
/// above a dielectric's 4%, fading with roughness as for metallic-roughness, so that a
/// file's two versions give the same mirrors at their end points), `ka = kd + (ks - kr)`.
pub fn material_from_spec_gloss(diffuse: Rgb, specular: Rgb, glossiness: f32) -> Material {
    let roughness = 1.0 - glossiness.clamp(0.0, 1.0);
    let ks = Rgb::new(specular.r.clamp(0.0, 1.0), specular.g.clamp(0.0, 1.0), specular.b.clamp(0.0, 1.0));
    let kd = diffuse * (1.0 - ks.max_component());
    let above = |c: f32| ((c - 0.04) / 0.96).max(0.0);
    let kr = Rgb::new(above(ks.r), above(ks.g), above(ks.b)) * (1.0 - roughness).powi(2);
    viewer_material(kd, ks, phong_exponent(roughness), kr)
}

/// `ka` of a mapped material: what it reflects of light from all around, `kd + (ks -
/// kr)`: its diffuse reflectance and the specular reflectance that mirror rays do not
/// already trace (clamped at 0). A rough metal (kd 0, kr 0) then shows its color under
/// the ambient light, as it shows it under a viewer's uniform environment, where `ka = kd`
/// left it black; a smooth one (kr = ks) gets its color from the mirror term alone.
fn ambient_reflectance(kd: Rgb, ks: Rgb, kr: Rgb) -> Rgb {
    let rest = |s: f32, r: f32| (s - r).max(0.0);
    kd + Rgb::new(rest(ks.r, kr.r), rest(ks.g, kr.g), rest(ks.b, kr.b))
}

/// `material` with `transmission` (KHR_materials_transmission's factor, in [0, 1]) of
/// its dielectric part transmitted: the diffuse reflectance is scaled by `1 -
/// transmission` (the extension's mix of diffuse and transmission), the specular and
/// mirror terms kept, and the ambient reflectance takes only the opaque share's
/// specular part. What it transmits is traced as the material's [`Transmission`] says.
pub fn transmissive(mut material: Material, transmission: f32) -> Material {
    if transmission > 0.0 {
        let r = &mut material.reflectance;
        r.kd = r.kd * (1.0 - transmission);
        // The transmitted share's specular reflection is traced (the Fresnel ray of
        // docs/refraction.md): its ambient part would count it twice.
        r.ka = ambient_reflectance(r.kd, r.ks * (1.0 - transmission), material.kr);
    }
    material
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

    /// A PNG of `texels` (one row of RGB bytes) as a data URI.
    fn png_uri(texels: &[[u8; 3]]) -> String {
        use base64::Engine as _;
        let img = image::RgbImage::from_fn(texels.len() as u32, 1, |x, _| image::Rgb(texels[x as usize]));
        let mut bytes = std::io::Cursor::new(Vec::new());
        img.write_to(&mut bytes, image::ImageFormat::Png).unwrap();
        format!("data:image/png;base64,{}", base64::engine::general_purpose::STANDARD.encode(bytes.into_inner()))
    }

    /// The metallic-roughness texture (blue: metallic, green: roughness, linear) is read
    /// per texel, and the base-color texture (sRGB) tints every term the mapping derives
    /// from it: at a metal texel (B 255, G 0) kd is black and ks = kr = the texel's base
    /// color, n the smooth end 10000; at a rough dielectric texel (B 0, G 255) kd is the
    /// base color, ks 0.04, n 1, kr black. The base texel (255, 128, 0) is (1,
    /// srgb_to_linear(128/255), 0) in linear terms; the factors are 1. A third texel's
    /// roughness 128/255 is read as it stands, not as sRGB. Before, the metal texel's ks
    /// and kr stayed untinted white and the texture's metallic was ignored.
    #[test]
    fn metallic_roughness_and_base_color_textures_are_mapped_per_texel() {
        use super::super::load_slice;
        use super::super::test_files::triangle_file;
        let extra = format!(
            r#", "materials": [{{"pbrMetallicRoughness": {{"baseColorTexture": {{"index": 0}},
                   "metallicRoughnessTexture": {{"index": 1}}}}}}],
               "textures": [{{"source": 0}}, {{"source": 1}}],
               "images": [{{"uri": "{}"}}, {{"uri": "{}"}}]"#,
            png_uri(&[[255, 128, 0]; 3]),
            png_uri(&[[0, 0, 255], [0, 255, 0], [0, 128, 0]])
        );
        let scene = load_slice(&triangle_file(r#"[{"mesh": 0}]"#, &extra), "t.gltf", None).unwrap();
        let m = &scene.materials[0];
        let base = Rgb::new(1.0, srgb_to_linear(128.0 / 255.0), 0.0);
        let (metal, kr) = m.at(&scene.textures, &[Some(Vec2::new(0.5 / 3.0, 0.5)), None], None);
        assert_eq!((metal.kd, metal.ks, metal.shininess, kr), (Rgb::BLACK, base, 10000.0, base));
        let (rough, kr) = m.at(&scene.textures, &[Some(Vec2::new(1.5 / 3.0, 0.5)), None], None);
        assert_eq!((rough.kd, rough.ks, rough.shininess, kr), (base, Rgb::grey(0.04), 1.0, Rgb::BLACK));
        // ka = kd + (ks - kr): the rough dielectric's 4% specular joins its diffuse.
        assert_eq!(rough.ka, base + Rgb::grey(0.04));
        assert_eq!(metal.ka, Rgb::BLACK, "a mirror metal's color comes from the mirror term");
        assert_eq!(rough.units, Units::Viewer);
        // Roughness 128/255 as it stands (linear, not sRGB): n = 2 / r^4 - 2 = 29.50.
        let (half, _) = m.at(&scene.textures, &[Some(Vec2::new(2.5 / 3.0, 0.5)), None], None);
        let r = 128.0f64 / 255.0;
        let n = 2.0 / r.powi(4) - 2.0;
        assert!((half.shininess as f64 - n).abs() < 1e-3 * n, "{} against {n}", half.shininess);
        // Without texture coordinates the factors alone: a white metal, glTF's default.
        let (plain, kr) = m.at(&scene.textures, &[None, None], None);
        assert_eq!((plain.kd, plain.ks, kr), (Rgb::BLACK, Rgb::WHITE, Rgb::BLACK));
    }

    /// The occlusion texture (red, linear) scales the ambient reflectance ka alone, by
    /// `1 + strength (occlusion - 1)`: red 51/255 = 0.2 at strength 0.5 gives 0.6 of ka;
    /// kd and ks are untouched. It shares its image with the metallic-roughness texture,
    /// as ORM textures do, decoded once.
    #[test]
    fn occlusion_scales_the_ambient_term() {
        use super::super::load_slice;
        use super::super::test_files::triangle_file;
        let extra = format!(
            r#", "materials": [{{"pbrMetallicRoughness": {{"baseColorFactor": [0.5, 0.5, 0.5, 1], "metallicFactor": 0,
                   "metallicRoughnessTexture": {{"index": 0}}}}, "occlusionTexture": {{"index": 0, "strength": 0.5}}}}],
               "textures": [{{"source": 0}}], "images": [{{"uri": "{}"}}]"#,
            png_uri(&[[51, 255, 0]])
        );
        let scene = load_slice(&triangle_file(r#"[{"mesh": 0}]"#, &extra), "t.gltf", None).unwrap();
        let (r, _) = scene.materials[0].at(&scene.textures, &[Some(Vec2::new(0.5, 0.5)), None], None);
        // ka = kd + ks = 0.54 (a rough dielectric), times the occlusion.
        let want = 0.54 * (1.0 + 0.5 * (51.0 / 255.0 - 1.0));
        assert!((r.ka.r - want).abs() < 1e-6, "{:?} against {want}", r.ka);
        assert_eq!((r.kd, r.ks), (Rgb::grey(0.5), Rgb::grey(0.04)));
        assert_eq!(scene.textures.len(), 2, "the glTF texture and its one linear copy");
    }

    /// KHR_materials_pbrSpecularGlossiness: ks the specular color, kd the diffuse color
    /// times `1 - max(specular)`, n from roughness `1 - glossiness`, kr the specular above
    /// 4% times glossiness²; per texel, the texture's RGB (sRGB) scales the specular color
    /// and its alpha (linear) the glossiness. A dielectric's 4% gives no mirror, like
    /// metallic 0 in the metallic-roughness mapping, and a full specular color at
    /// glossiness 1 the mirror that metallic 1, roughness 0 gives.
    #[test]
    fn specular_glossiness_maps_to_phong() {
        let d = material_from_spec_gloss(Rgb::new(0.5, 0.4, 0.2), Rgb::grey(0.04), 0.5);
        assert_eq!(d.reflectance.ks, Rgb::grey(0.04));
        assert_eq!(d.reflectance.kd, Rgb::new(0.5, 0.4, 0.2) * 0.96);
        assert_eq!(d.reflectance.shininess, 30.0);
        assert_eq!(d.kr, Rgb::BLACK);
        let gold = Rgb::new(1.0, 0.77, 0.34);
        let mirror = material_from_spec_gloss(Rgb::BLACK, gold, 1.0);
        let pbr = material_from_pbr(gold, 1.0, 0.0);
        assert_eq!((mirror.reflectance.ks, mirror.reflectance.shininess), (gold, 10000.0));
        assert!((mirror.kr.g - (0.77 - 0.04) / 0.96).abs() < 1e-6 && mirror.kr.r == 1.0, "{:?}", mirror.kr);
        assert_eq!(pbr.kr.r, mirror.kr.r);

        use super::super::load_slice;
        use super::super::test_files::triangle_file;
        let extra = format!(
            r#", "extensionsUsed": ["KHR_materials_pbrSpecularGlossiness"],
               "materials": [{{"extensions": {{"KHR_materials_pbrSpecularGlossiness": {{"diffuseFactor": [0.5, 0.5, 0.5, 1],
                   "specularFactor": [1, 1, 1], "glossinessFactor": 1, "specularGlossinessTexture": {{"index": 0}}}}}}}}],
               "textures": [{{"source": 0}}], "images": [{{"uri": "{}"}}]"#,
            rgba_uri(&[[255, 128, 0, 51]])
        );
        let scene = load_slice(&triangle_file(r#"[{"mesh": 0}]"#, &extra), "t.gltf", None).unwrap();
        let (r, _) = scene.materials[0].at(&scene.textures, &[Some(Vec2::new(0.5, 0.5)), None], None);
        assert_eq!(r.ks, Rgb::new(1.0, srgb_to_linear(128.0 / 255.0), 0.0));
        assert_eq!(r.kd, Rgb::BLACK, "max(specular) = 1 leaves no diffuse");
        // Glossiness 51/255 = 0.2 (linear): roughness 0.8, n = 2 / 0.8^4 - 2.
        let n = 2.0 / 0.8f64.powi(4) - 2.0;
        assert!((r.shininess as f64 - n).abs() < 1e-3 * n, "{} against {n}", r.shininess);
    }

    /// KHR_materials_ior sets a dielectric's ks to `((ior - 1) / (ior + 1))²` (1/9 at ior
    /// 2; glTF's 0.04 is ior 1.5's), and KHR_materials_specular scales it by its color and
    /// factor; a metal's ks stays its base color.
    #[test]
    fn ior_and_specular_set_a_dielectrics_ks() {
        use super::super::load_slice;
        use super::super::test_files::triangle_file;
        let ks = |extensions: &str, metallic: f32| {
            let extra = format!(
                r#", "materials": [{{"pbrMetallicRoughness": {{"baseColorFactor": [0.5, 0.5, 0.5, 1], "metallicFactor": {metallic}}},
                   "extensions": {{{extensions}}}}}]"#
            );
            let scene = load_slice(&triangle_file(r#"[{"mesh": 0}]"#, &extra), "t.gltf", None).unwrap();
            scene.materials[0].material.reflectance.ks
        };
        let close = |got: Rgb, want: [f32; 3]| {
            assert!(got.to_array().iter().zip(want).all(|(g, w)| (g - w).abs() < 1e-6), "{got:?} against {want:?}")
        };
        close(ks("", 0.0), [0.04; 3]);
        close(ks(r#""KHR_materials_ior": {"ior": 2}"#, 0.0), [1.0 / 9.0; 3]);
        let both = r#""KHR_materials_ior": {"ior": 2}, "KHR_materials_specular": {"specularFactor": 0.5, "specularColorFactor": [1, 0.5, 0.5]}"#;
        close(ks(both, 0.0), [0.5 / 9.0, 0.25 / 9.0, 0.25 / 9.0]);
        close(ks(both, 1.0), [0.5; 3]);
    }

    /// Each binding reads the material's first or second TEXCOORD set, the base color's
    /// first: an emissive texture on TEXCOORD_1 (as Khronos' MultiUVTest has it) reads
    /// the mesh's second coordinates, and the walk reads both sets.
    #[test]
    fn textures_on_two_uv_sets_read_their_own() {
        use super::super::load_slice;
        use super::super::test_files::triangle_file;
        let extra = format!(
            r#", "materials": [{{"emissiveFactor": [1, 1, 1], "emissiveTexture": {{"index": 0, "texCoord": 1}},
                   "pbrMetallicRoughness": {{"baseColorTexture": {{"index": 0}}}},
                   "occlusionTexture": {{"index": 0, "texCoord": 1}}}}],
               "textures": [{{"source": 0}}], "images": [{{"uri": "{}"}}]"#,
            png_uri(&[[255, 255, 255]])
        );
        let scene = load_slice(&triangle_file(r#"[{"mesh": 0}]"#, &extra), "t.gltf", None).unwrap();
        let m = &scene.materials[0];
        assert_eq!(m.base_color_texture.as_ref().map(|b| b.slot), Some(0));
        assert_eq!(m.emission.as_ref().and_then(|e| e.texture.as_ref()).map(|b| b.slot), Some(1));
        assert_eq!(m.occlusion.as_ref().map(|(b, _)| (b.tex_coord, b.slot)), Some((1, 1)));
        // A lookup on slot 1 with only slot 0's coordinates finds none.
        let binding = m.emission.as_ref().unwrap().texture.as_ref().unwrap();
        assert_eq!(binding.uv(&[Some(Vec2::ZERO), None]), None);
        assert_eq!(binding.uv(&[None, Some(Vec2::ONE)]), Some(Vec2::ONE));
    }

    /// KHR_materials_transmission: the transmitted share of a dielectric is not
    /// reflected diffusely (Blender's exported glass was a white diffuse ball where
    /// Cycles has no diffuse light at all); its specular and mirror terms stay, and its
    /// ambient term keeps only the opaque share's specular part.
    #[test]
    fn transmission_removes_the_diffuse_it_replaces() {
        use super::super::load_slice;
        use super::super::test_files::triangle_file;
        let material = |factor: f32| {
            let extra = format!(
                r#", "materials": [{{"pbrMetallicRoughness": {{"baseColorFactor": [0.9, 0.9, 1, 1], "metallicFactor": 0, "roughnessFactor": 0}},
                   "extensions": {{"KHR_materials_transmission": {{"transmissionFactor": {factor}}}}}}}]"#
            );
            load_slice(&triangle_file(r#"[{"mesh": 0}]"#, &extra), "t.gltf", None).unwrap().materials[0]
                .material
                .clone()
        };
        let glass = material(1.0);
        assert_eq!(glass.reflectance.kd, Rgb::BLACK);
        // The highlight stays; the ambient term loses the specular part that the traced
        // Fresnel ray brings.
        assert_eq!((glass.reflectance.ks, glass.reflectance.ka), (Rgb::grey(0.04), Rgb::BLACK));
        let half = material(0.25);
        assert_eq!(half.reflectance.kd, Rgb::new(0.9, 0.9, 1.0) * 0.75);
        assert_eq!(half.reflectance.ka, Rgb::new(0.9, 0.9, 1.0) * 0.75 + Rgb::grey(0.04 * 0.75));
        let err = load_slice(
            &triangle_file(
                r#"[{"mesh": 0}]"#,
                r#", "materials": [{"extensions": {"KHR_materials_transmission": {"transmissionFactor": 2}}}]"#,
            ),
            "t.gltf",
            None,
        );
        let err = err.map(|_| ()).unwrap_err().to_string();
        assert!(err.contains("transmissionFactor 2 is not in [0, 1]"), "{err}");
    }

    /// The dielectric each way of writing glass makes: KHR_materials_transmission alone
    /// a thin wall tinted by the base color (its metal part transmitting nothing, the
    /// metallic texture's blue channel included: Khronos' glass samples give
    /// metallicFactor 1 and blue 0 on the glass, which was drawn black), with
    /// KHR_materials_ior its index, with KHR_materials_volume's thickness a solid with
    /// its absorption; whitted_phong's kt the share (its largest channel) and tint, ior
    /// and thin overriding; kt 0 opaque.
    #[test]
    fn glass_from_extensions_and_extras() {
        use super::super::load_slice;
        use super::super::test_files::triangle_file;
        let load_with = |pbr: &str, extensions: &str, extras: &str, top: &str| {
            let extra = format!(
                r#", "materials": [{{"pbrMetallicRoughness": {{"baseColorFactor": [0.5, 1, 1, 1], {pbr}}},
                   "extensions": {{{extensions}}}, "extras": {{{extras}}}}}]{top}"#
            );
            let file = triangle_file(r#"[{"mesh": 0}]"#, &extra);
            let uvs = [Some(Vec2::new(0.5, 0.5)), None];
            load_slice(&file, "g.gltf", None)
                .map(|s| s.materials[0].transmission_at(&s.textures, &uvs, None))
                .map_err(|e| e.to_string())
        };
        let load = |pbr: &str, extensions: &str, extras: &str| load_with(pbr, extensions, extras, "");
        let transmission = r#""KHR_materials_transmission": {"transmissionFactor": 0.8}"#;
        let thin = load(r#""metallicFactor": 0.25"#, transmission, "").unwrap().unwrap();
        assert_eq!((thin.factor, thin.tint, thin.ior, thin.thin), (0.8 * 0.75, Rgb::new(0.5, 1.0, 1.0), 1.5, true));
        // metallicFactor 1 scales the texture's blue: 0 (glass) transmits, 1 (metal) not.
        let textured = |blue: u8| {
            let images = format!(
                r#", "textures": [{{"source": 0}}], "images": [{{"uri": "{}"}}]"#,
                rgba_uri(&[[0, 0, blue, 255]])
            );
            let pbr = r#""metallicFactor": 1, "metallicRoughnessTexture": {"index": 0}"#;
            load_with(pbr, transmission, "", &images).unwrap()
        };
        assert_eq!(textured(0).map(|t| t.factor), Some(0.8));
        assert_eq!(textured(255), None);
        assert_eq!(load(r#""metallicFactor": 1"#, transmission, "").unwrap(), None);
        let volume = r#", "KHR_materials_ior": {"ior": 1.33}, "KHR_materials_volume": {"thicknessFactor": 0.1, "attenuationDistance": 2, "attenuationColor": [1, 0.5, 0.25]}"#;
        let solid = load(r#""metallicFactor": 0"#, &format!("{transmission}{volume}"), "").unwrap().unwrap();
        assert_eq!((solid.factor, solid.ior, solid.thin), (0.8, 1.33, false));
        assert_eq!((solid.attenuation_color, solid.attenuation_distance), (Rgb::new(1.0, 0.5, 0.25), 2.0));
        // Absorbed over 4 m = 2 attenuation distances: the color squared.
        assert_eq!(solid.absorbed(4.0), Rgb::new(1.0, 0.25, 0.0625));
        assert_eq!(load(r#""metallicFactor": 0"#, "", "").unwrap(), None);
        let phong = r#""whitted_phong": {"kt": [0.9, 0.45, 0.9], "ior": 2.4}"#;
        let kt = load(r#""metallicFactor": 0"#, "", phong).unwrap().unwrap();
        assert_eq!((kt.factor, kt.tint, kt.ior, kt.thin), (0.9, Rgb::new(1.0, 0.5, 1.0), 2.4, false));
        let thin_phong = r#""whitted_phong": {"thin": true}"#;
        assert!(load(r#""metallicFactor": 0"#, transmission, thin_phong).unwrap().unwrap().thin);
        assert_eq!(load(r#""metallicFactor": 0"#, transmission, r#""whitted_phong": {"kt": 0}"#).unwrap(), None);
        // The message without the JSON pointer it ends with.
        let bad = |extensions: &str, extras: &str| {
            let message = load(r#""metallicFactor": 0"#, extensions, extras).unwrap_err();
            message.split(" (at /").next().unwrap().to_string()
        };
        let volume = |v: &str| format!(r#"{transmission}, "KHR_materials_volume": {{"thicknessFactor": 1, {v}}}"#);
        assert!(bad(&volume(r#""attenuationDistance": 0"#), "").ends_with("attenuationDistance 0 is not a number > 0"));
        assert!(
            bad(&volume(r#""attenuationColor": [2, 1, 1]"#), "")
                .ends_with("attenuationColor must be three numbers in [0, 1]")
        );
        assert!(bad("", r#""whitted_phong": {"ior": 0.5}"#).ends_with("ior must be a number >= 1, not 0.5"));
        assert!(bad("", r#""whitted_phong": {"thin": 1}"#).ends_with("thin must be true or false, not 1"));
    }

    /// An RGBA PNG of `texels` (one row) as a data URI.
    fn rgba_uri(texels: &[[u8; 4]]) -> String {
        use base64::Engine as _;
        let img = image::RgbaImage::from_fn(texels.len() as u32, 1, |x, _| image::Rgba(texels[x as usize]));
        let mut bytes = std::io::Cursor::new(Vec::new());
        img.write_to(&mut bytes, image::ImageFormat::Png).unwrap();
        format!("data:image/png;base64,{}", base64::engine::general_purpose::STANDARD.encode(bytes.into_inner()))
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
