//! EXR output: one part, float32, lossless ZIP compression in scanlines, with the
//! channel names OpenEXR, Nuke and Blender read as layers:
//!
//! | channels | meaning |
//! |---|---|
//! | `R G B A` | beauty: linear Phong radiance, and coverage |
//! | `Z` | depth of the first hit along the camera axis (meters; 0 where nothing was hit) |
//! | `N.X N.Y N.Z` | world-space shading normal of the first hit |
//! | `albedo.R albedo.G albedo.B` | diffuse reflectance kd of the first hit |
//! | `P.X P.Y P.Z` | world-space position of the first hit (meters) |
//! | `ambient.* diffuse.* specular.*` | the first hit's local terms (Phong radiance) |
//! | `reflection.*` | what all mirror bounces added |
//! | `background.*` | the background seen by samples that hit nothing |
//! | `local.*` | the depth-0 result: ambient + diffuse + specular + background |
//! | `material_id instance_id` | of the first sample that hit (glTF indices; -1: none) |
//!
//! The additive layers sum to the beauty: `R = ambient.R + diffuse.R + specular.R +
//! reflection.R + background.R` within float rounding.
//!
//! Provenance goes into the header as string attributes named `whitted/...`.

use exr::prelude::*;

use super::Provenance;
use crate::film::Film;

/// Encodes the film as an EXR file in memory.
///
/// # Errors
/// The encoder's message.
pub fn encode(film: &Film, provenance: &Provenance) -> std::result::Result<Vec<u8>, String> {
    let px = &film.pixels;
    let channel = |name: &str, f: &dyn Fn(&crate::film::PixelValue) -> f32| {
        AnyChannel::new(name, FlatSamples::F32(px.iter().map(|p| finite(f(p))).collect()))
    };
    let channels: SmallVec<[AnyChannel<FlatSamples>; 4]> = SmallVec::from_vec(vec![
        channel("R", &|p| p.color.r),
        channel("G", &|p| p.color.g),
        channel("B", &|p| p.color.b),
        channel("A", &|p| p.alpha),
        channel("Z", &|p| p.depth),
        channel("N.X", &|p| p.normal.x),
        channel("N.Y", &|p| p.normal.y),
        channel("N.Z", &|p| p.normal.z),
        channel("albedo.R", &|p| p.albedo.r),
        channel("albedo.G", &|p| p.albedo.g),
        channel("albedo.B", &|p| p.albedo.b),
        channel("P.X", &|p| p.position.x),
        channel("P.Y", &|p| p.position.y),
        channel("P.Z", &|p| p.position.z),
        channel("ambient.R", &|p| p.ambient.r),
        channel("ambient.G", &|p| p.ambient.g),
        channel("ambient.B", &|p| p.ambient.b),
        channel("diffuse.R", &|p| p.diffuse.r),
        channel("diffuse.G", &|p| p.diffuse.g),
        channel("diffuse.B", &|p| p.diffuse.b),
        channel("specular.R", &|p| p.specular.r),
        channel("specular.G", &|p| p.specular.g),
        channel("specular.B", &|p| p.specular.b),
        channel("reflection.R", &|p| p.reflection.r),
        channel("reflection.G", &|p| p.reflection.g),
        channel("reflection.B", &|p| p.reflection.b),
        channel("background.R", &|p| p.background.r),
        channel("background.G", &|p| p.background.g),
        channel("background.B", &|p| p.background.b),
        channel("local.R", &|p| p.local().r),
        channel("local.G", &|p| p.local().g),
        channel("local.B", &|p| p.local().b),
        channel("material_id", &|p| p.material_id),
        channel("instance_id", &|p| p.instance_id),
    ]);
    let mut attributes = LayerAttributes {
        software_name: Some(text(&format!("whitted {}", env!("CARGO_PKG_VERSION")))),
        ..LayerAttributes::default()
    };
    for (key, value) in provenance {
        attributes.other.insert(text(&format!("whitted/{key}")), AttributeValue::Text(text(value)));
    }
    let encoding =
        Encoding { compression: Compression::ZIP16, blocks: Blocks::ScanLines, line_order: LineOrder::Increasing };
    let layer =
        Layer::new((film.width as usize, film.height as usize), attributes, encoding, AnyChannels::sort(channels));
    let mut bytes = std::io::Cursor::new(Vec::new());
    Image::from_layer(layer).write().to_buffered(&mut bytes).map_err(|e| e.to_string())?;
    Ok(bytes.into_inner())
}

/// The film never holds non-finite values (the integrator replaces them and counts
/// them); this is the last guard before the file.
fn finite(v: f32) -> f32 {
    if v.is_finite() { v } else { 0.0 }
}

/// EXR text is Latin-1: other characters (in a scene's path, say) become '?'.
fn text(s: &str) -> Text {
    let latin1: String = s.chars().map(|c| if (c as u32) < 256 { c } else { '?' }).collect();
    Text::new_or_none(latin1).expect("Latin-1 characters only")
}
