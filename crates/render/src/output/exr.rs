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
//! | `bounce1.*` ... `bounceK.*` | what the k-th mirror bounce brought (`bounce_rest.*`: bounces past 16) |
//! | `light0.ambient.*`, `light0.diffuse.*`, `light0.specular.*`, ... | each light's terms at the first hit (`--aov light`) |
//! | `background.*` | the background seen by samples that hit nothing |
//! | `local.*` | the depth-0 result: ambient + diffuse + specular + background |
//! | `material_id instance_id` | of the first sample that hit (glTF indices; -1: none) |
//! | `shadow` | share of the lights reaching the first hit unblocked |
//! | `dropped` | mirror throughput cut by the depth limit or cutoff (the recursion mask) |
//!
//! The additive layers sum to the beauty: `R = ambient.R + diffuse.R + specular.R +
//! reflection.R + background.R` within float rounding; the bounce layers sum to
//! `reflection`, and the light layers with the scene's ambient light to `ambient`,
//! `diffuse` and `specular`.
//!
//! Provenance goes into the header as string attributes named `whitted/...`.

use exr::prelude::*;

use super::{Provenance, exr_write};
use crate::film::{Film, PixelValue};
use whitted_shading::{LocalTerms, Rgb};

/// A selectable group of EXR channels (`--aov`). Beauty `R G B A` is always written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Aov {
    Depth,
    Normal,
    Position,
    Albedo,
    Ambient,
    Diffuse,
    Specular,
    Reflection,
    Bounces,
    Lights,
    Background,
    Local,
    MaterialId,
    InstanceId,
    Shadow,
    Dropped,
}

type Channel = (&'static str, fn(&PixelValue) -> f32);

impl Aov {
    /// `--aov all`.
    pub const ALL: &'static [Aov] = &[
        Aov::Depth,
        Aov::Normal,
        Aov::Position,
        Aov::Albedo,
        Aov::Ambient,
        Aov::Diffuse,
        Aov::Specular,
        Aov::Reflection,
        Aov::Bounces,
        Aov::Lights,
        Aov::Background,
        Aov::Local,
        Aov::MaterialId,
        Aov::InstanceId,
        Aov::Shadow,
        Aov::Dropped,
    ];

    /// What `--aov` writes by default: everything but positions, ids and the per-light
    /// layers (nine channels a light).
    pub fn default_set() -> Vec<Aov> {
        Aov::ALL
            .iter()
            .copied()
            .filter(|a| !matches!(a, Aov::Position | Aov::MaterialId | Aov::InstanceId | Aov::Lights))
            .collect()
    }

    /// The name `--aov` takes (also the EXR layer name).
    pub fn name(self) -> &'static str {
        match self {
            Aov::Depth => "Z",
            Aov::Normal => "N",
            Aov::Position => "P",
            Aov::Albedo => "albedo",
            Aov::Ambient => "ambient",
            Aov::Diffuse => "diffuse",
            Aov::Specular => "specular",
            Aov::Reflection => "reflection",
            Aov::Bounces => "bounce",
            Aov::Lights => "light",
            Aov::Background => "background",
            Aov::Local => "local",
            Aov::MaterialId => "material_id",
            Aov::InstanceId => "instance_id",
            Aov::Shadow => "shadow",
            Aov::Dropped => "dropped",
        }
    }

    /// The layer named `name`, or None.
    pub fn parse(name: &str) -> Option<Aov> {
        Aov::ALL.iter().copied().find(|a| a.name() == name)
    }

    /// Depth, positions and ids stay float32 under `--half` (half precision would snap
    /// depth to steps of 1/1024 of its value and ids above 2048).
    fn keeps_f32(self) -> bool {
        matches!(self, Aov::Depth | Aov::Position | Aov::MaterialId | Aov::InstanceId)
    }

    /// The layer's channels of `film`, by name.
    fn columns(self, film: &Film) -> Vec<(String, Vec<f32>)> {
        let n = film.pixels.len();
        let rgb = |layer: &str, colors: &mut dyn Iterator<Item = Rgb>| {
            let (mut r, mut g, mut b) = (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
            for c in colors {
                r.push(c.r);
                g.push(c.g);
                b.push(c.b);
            }
            [(format!("{layer}.R"), r), (format!("{layer}.G"), g), (format!("{layer}.B"), b)]
        };
        match self {
            Aov::Bounces => film
                .bounce_names
                .iter()
                .enumerate()
                .flat_map(|(i, name)| rgb(name, &mut film.bounce_plane(i)))
                .collect(),
            Aov::Lights => film
                .light_names
                .iter()
                .enumerate()
                .flat_map(|(i, name)| {
                    let terms: Vec<LocalTerms> = film.light_plane(i).collect();
                    let mut cols = Vec::with_capacity(9);
                    cols.extend(rgb(&format!("{name}.ambient"), &mut terms.iter().map(|t| t.ambient)));
                    cols.extend(rgb(&format!("{name}.diffuse"), &mut terms.iter().map(|t| t.diffuse)));
                    cols.extend(rgb(&format!("{name}.specular"), &mut terms.iter().map(|t| t.specular)));
                    cols
                })
                .collect(),
            fixed => fixed
                .channels()
                .into_iter()
                .map(|(name, f)| (name.to_string(), film.pixels.iter().map(f).collect()))
                .collect(),
        }
    }

    /// The channels of the layers stored in [`PixelValue`].
    fn channels(self) -> Vec<Channel> {
        // `rgb!(layer, expr)`: the three channels `layer.R/G/B` of a color expression.
        macro_rules! rgb {
            ($layer:literal, $p:ident => $color:expr) => {
                vec![
                    (concat!($layer, ".R"), |$p: &PixelValue| $color.r),
                    (concat!($layer, ".G"), |$p: &PixelValue| $color.g),
                    (concat!($layer, ".B"), |$p: &PixelValue| $color.b),
                ]
            };
        }
        match self {
            Aov::Depth => vec![("Z", |p| p.depth)],
            Aov::Normal => vec![("N.X", |p| p.normal.x), ("N.Y", |p| p.normal.y), ("N.Z", |p| p.normal.z)],
            Aov::Position => vec![("P.X", |p| p.position.x), ("P.Y", |p| p.position.y), ("P.Z", |p| p.position.z)],
            Aov::Albedo => rgb!("albedo", p => p.albedo),
            Aov::Ambient => rgb!("ambient", p => p.ambient),
            Aov::Diffuse => rgb!("diffuse", p => p.diffuse),
            Aov::Specular => rgb!("specular", p => p.specular),
            Aov::Reflection => rgb!("reflection", p => p.reflection),
            Aov::Background => rgb!("background", p => p.background),
            Aov::Local => rgb!("local", p => p.local()),
            Aov::MaterialId => vec![("material_id", |p| p.material_id)],
            Aov::InstanceId => vec![("instance_id", |p| p.instance_id)],
            Aov::Shadow => vec![("shadow", |p| p.shadow)],
            Aov::Dropped => vec![("dropped", |p| p.dropped)],
            Aov::Bounces | Aov::Lights => Vec::new(),
        }
    }
}

/// How an EXR's pixel blocks are compressed: the lossless methods of OpenEXR
/// (`--exr-compression`). Size and time of each, measured: docs/performance.md.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum ExrCompression {
    /// Uncompressed.
    None,
    /// Run-length encoding.
    Rle,
    /// Deflate over one scanline per block (OpenEXR's ZIPS).
    Zips,
    /// Deflate over 16 scanlines per block (OpenEXR's ZIP).
    #[default]
    Zip,
    /// Wavelet and Huffman over 32 scanlines per block.
    Piz,
}

impl ExrCompression {
    fn exr(self) -> Compression {
        match self {
            ExrCompression::None => Compression::Uncompressed,
            ExrCompression::Rle => Compression::RLE,
            ExrCompression::Zips => Compression::ZIP1,
            ExrCompression::Zip => Compression::ZIP16,
            ExrCompression::Piz => Compression::PIZ,
        }
    }
}

/// What goes into an EXR file.
#[derive(Clone, Debug, PartialEq)]
pub struct ExrOptions {
    pub aovs: Vec<Aov>,
    /// Write float16 instead of float32 (except depth, positions and ids).
    pub half: bool,
    pub compression: ExrCompression,
}

impl Default for ExrOptions {
    /// The default layers, float32, the default compression.
    fn default() -> Self {
        Self { aovs: Aov::default_set(), half: false, compression: ExrCompression::default() }
    }
}

/// Encodes the film as an EXR file in memory.
///
/// # Errors
/// The encoder's error, or [`exr::error::Error::Invalid`] for a film that recorded the
/// beauty only ([`crate::film::FilmSpec::analysis`] false): it has no layers to write.
pub fn encode(
    film: &Film,
    options: &ExrOptions,
    provenance: &Provenance,
) -> std::result::Result<Vec<u8>, exr::error::Error> {
    if !film.has_analysis() {
        return Err(exr::error::Error::Invalid("the film recorded the beauty only (FilmSpec::analysis false)".into()));
    }
    let method = match options.compression {
        ExrCompression::None => exr_write::Method::None,
        ExrCompression::Rle => exr_write::Method::Rle,
        ExrCompression::Zips => exr_write::Method::Zips,
        ExrCompression::Zip => exr_write::Method::Zip,
        ExrCompression::Piz => return encode_with_exr_crate(film, options, provenance),
    };
    let linear = |name: &str| !matches!(name.rsplit('.').next().unwrap_or_default(), "R" | "G" | "B");
    let beauty: [Channel; 4] = [("R", |p| p.color.r), ("G", |p| p.color.g), ("B", |p| p.color.b), ("A", |p| p.alpha)];
    let mut channels: Vec<exr_write::Channel> = beauty
        .into_iter()
        .map(|(name, f)| exr_write::Channel {
            name: name.to_string(),
            half: options.half,
            linear: linear(name),
            source: exr_write::Source::Pixels(&film.pixels, f),
        })
        .collect();
    for aov in &options.aovs {
        let half = options.half && !aov.keeps_f32();
        match aov {
            Aov::Bounces | Aov::Lights => channels.extend(aov.columns(film).into_iter().map(|(name, values)| {
                exr_write::Channel { linear: linear(&name), name, half, source: exr_write::Source::Values(values) }
            })),
            fixed => channels.extend(fixed.channels().into_iter().map(|(name, f)| exr_write::Channel {
                name: name.to_string(),
                half,
                linear: linear(name),
                source: exr_write::Source::Pixels(&film.pixels, f),
            })),
        }
    }
    let mut attributes = vec![("software".to_string(), latin1(&format!("whitted {}", env!("CARGO_PKG_VERSION"))))];
    attributes.extend(provenance.entries().iter().map(|(key, value)| (format!("whitted/{key}"), latin1(value))));
    Ok(exr_write::encode((film.width as usize, film.height as usize), channels, method, &attributes))
}

/// [`encode`] through the exr crate, for the method this crate's writer lacks (PIZ).
fn encode_with_exr_crate(
    film: &Film,
    options: &ExrOptions,
    provenance: &Provenance,
) -> std::result::Result<Vec<u8>, exr::error::Error> {
    let channel = |(name, values): (String, Vec<f32>), half: bool| {
        let samples = if half {
            FlatSamples::F16(values.into_iter().map(|v| f16::from_f32(finite(v))).collect())
        } else {
            FlatSamples::F32(values.into_iter().map(finite).collect())
        };
        AnyChannel::new(name.as_str(), samples)
    };
    let beauty: [Channel; 4] = [("R", |p| p.color.r), ("G", |p| p.color.g), ("B", |p| p.color.b), ("A", |p| p.alpha)];
    let mut list: Vec<AnyChannel<FlatSamples>> = beauty
        .into_iter()
        .map(|(name, f)| channel((name.to_string(), film.pixels.iter().map(f).collect()), options.half))
        .collect();
    for aov in &options.aovs {
        list.extend(aov.columns(film).into_iter().map(|c| channel(c, options.half && !aov.keeps_f32())));
    }
    encode_channels((film.width as usize, film.height as usize), list, options.compression, provenance)
}

/// Encodes float32 channels by name (each `width * height` values, row by row) as an
/// EXR file in memory, with the same compression and header as a render's.
///
/// # Errors
/// The encoder's error.
pub fn encode_columns(
    size: (usize, usize),
    columns: Vec<(String, Vec<f32>)>,
    provenance: &Provenance,
) -> std::result::Result<Vec<u8>, exr::error::Error> {
    let list = columns
        .into_iter()
        .map(|(name, values)| {
            AnyChannel::new(name.as_str(), FlatSamples::F32(values.into_iter().map(finite).collect()))
        })
        .collect();
    encode_channels(size, list, ExrCompression::default(), provenance)
}

fn encode_channels(
    size: (usize, usize),
    list: Vec<AnyChannel<FlatSamples>>,
    compression: ExrCompression,
    provenance: &Provenance,
) -> std::result::Result<Vec<u8>, exr::error::Error> {
    // pLinear (a hint for lossy compression): colors are not perceptually linear,
    // depth, normals, positions, ids and shares are. The exr crate guesses this from
    // the bare names R, G, B only, so layered colors (`diffuse.R`) would be marked linear.
    let list = list
        .into_iter()
        .map(|mut c| {
            let last = c.name.to_string().rsplit('.').next().unwrap_or_default().to_string();
            c.quantize_linearly = !matches!(last.as_str(), "R" | "G" | "B");
            c
        })
        .collect();
    let channels: SmallVec<[AnyChannel<FlatSamples>; 4]> = SmallVec::from_vec(list);
    let mut attributes = LayerAttributes {
        software_name: Some(text(&format!("whitted {}", env!("CARGO_PKG_VERSION")))),
        ..LayerAttributes::default()
    };
    for (key, value) in provenance.entries() {
        attributes.other.insert(text(&format!("whitted/{key}")), AttributeValue::Text(text(value)));
    }
    let encoding =
        Encoding { compression: compression.exr(), blocks: Blocks::ScanLines, line_order: LineOrder::Increasing };
    let layer = Layer::new(size, attributes, encoding, AnyChannels::sort(channels));
    let mut bytes = std::io::Cursor::new(Vec::new());
    Image::from_layer(layer).write().to_buffered(&mut bytes)?;
    Ok(bytes.into_inner())
}

/// The film never holds non-finite values (the integrator replaces them and counts
/// them); this is the last guard before the file.
fn finite(v: f32) -> f32 {
    if v.is_finite() { v } else { 0.0 }
}

/// EXR text is Latin-1: other characters (in a scene's path, say) become '?'.
fn text(s: &str) -> Text {
    Text::new_or_none(latin1(s)).expect("Latin-1 characters only")
}

/// `s` with every character outside Latin-1 replaced by '?', as Latin-1 bytes would
/// read back: what [`exr_write`] stores is each character's code as one byte.
fn latin1(s: &str) -> String {
    s.chars().map(|c| if (c as u32) < 256 { c } else { '?' }).collect()
}
