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
//! | `emission.*` | the light the surfaces seen emit (glTF's emissive) |
//! | `local.*` | the depth-0 result: ambient + diffuse + specular + background + emission |
//! | `material_id instance_id` | of the first sample that hit (glTF indices; -1: none) |
//! | `shadow` | share of the lights reaching the first hit unblocked |
//! | `dropped` | mirror throughput cut by the depth limit or cutoff (the recursion mask) |
//!
//! The additive layers sum to the beauty: `R = ambient.R + diffuse.R + specular.R +
//! reflection.R + background.R + emission.R` within float rounding; the bounce layers sum to
//! `reflection`, and the light layers with the scene's ambient light to `ambient`,
//! `diffuse` and `specular`.
//!
//! Provenance goes into the header as string attributes named `whitted/...`.

use exr::prelude::*;

use super::Provenance;
use super::exr_write::{self, Field};
use crate::film::{Film, PixelValue, Region};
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
    Transmission,
    Bounces,
    Lights,
    Background,
    Emission,
    Local,
    MaterialId,
    InstanceId,
    Shadow,
    Occlusion,
    Dropped,
}

/// A channel of the layers stored in [`PixelValue`]: its name and where its value is.
type Channel = (&'static str, Field);

/// The index in [`PixelValue::floats`] of a (nested) field of [`PixelValue`].
macro_rules! at {
    ($($field:tt)+) => {
        std::mem::offset_of!(PixelValue, $($field)+) / size_of::<f32>()
    };
}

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
        Aov::Transmission,
        Aov::Bounces,
        Aov::Lights,
        Aov::Background,
        Aov::Emission,
        Aov::Local,
        Aov::MaterialId,
        Aov::InstanceId,
        Aov::Shadow,
        Aov::Occlusion,
        Aov::Dropped,
    ];

    /// What `--aov` writes by default: everything but positions, ids, the per-light
    /// layers (nine channels a light) and the ambient occlusion (rays to trace).
    pub fn default_set() -> Vec<Aov> {
        Aov::ALL
            .iter()
            .copied()
            .filter(|a| !matches!(a, Aov::Position | Aov::MaterialId | Aov::InstanceId | Aov::Lights | Aov::Occlusion))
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
            Aov::Transmission => "transmission",
            Aov::Bounces => "bounce",
            Aov::Lights => "light",
            Aov::Background => "background",
            Aov::Emission => "emission",
            Aov::Local => "local",
            Aov::MaterialId => "material_id",
            Aov::InstanceId => "instance_id",
            Aov::Shadow => "shadow",
            Aov::Occlusion => "occlusion",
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

    /// How many channels the layer writes for a film with `bounces` bounce layers and
    /// `lights` light layers.
    pub fn channel_count(self, bounces: u64, lights: u64) -> u64 {
        match self {
            Aov::Bounces => 3 * bounces,
            Aov::Lights => 9 * lights,
            fixed => fixed.channels().len() as u64,
        }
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
                .map(|(name, field)| (name.to_string(), film.pixels.iter().map(|p| field.of(p)).collect()))
                .collect(),
        }
    }

    /// The channels of the layers stored in [`PixelValue`].
    fn channels(self) -> Vec<Channel> {
        // `rgb!(layer, field)`: the three channels `layer.R/G/B` of a color field.
        macro_rules! rgb {
            ($layer:literal, $field:ident) => {
                vec![
                    (concat!($layer, ".R"), Field::At(at!($field.r))),
                    (concat!($layer, ".G"), Field::At(at!($field.g))),
                    (concat!($layer, ".B"), Field::At(at!($field.b))),
                ]
            };
        }
        // The local result's component `c`: ambient + diffuse + specular + background +
        // emission, added in the order of `PixelValue::local`.
        macro_rules! local {
            ($c:ident) => {
                Field::Sum5([at!(ambient.$c), at!(diffuse.$c), at!(specular.$c), at!(background.$c), at!(emission.$c)])
            };
        }
        match self {
            Aov::Depth => vec![("Z", Field::At(at!(depth)))],
            Aov::Normal => {
                vec![
                    ("N.X", Field::At(at!(normal.x))),
                    ("N.Y", Field::At(at!(normal.y))),
                    ("N.Z", Field::At(at!(normal.z))),
                ]
            }
            Aov::Position => vec![
                ("P.X", Field::At(at!(position.x))),
                ("P.Y", Field::At(at!(position.y))),
                ("P.Z", Field::At(at!(position.z))),
            ],
            Aov::Albedo => rgb!("albedo", albedo),
            Aov::Ambient => rgb!("ambient", ambient),
            Aov::Diffuse => rgb!("diffuse", diffuse),
            Aov::Specular => rgb!("specular", specular),
            Aov::Reflection => rgb!("reflection", reflection),
            Aov::Transmission => rgb!("transmission", transmission),
            Aov::Background => rgb!("background", background),
            Aov::Emission => rgb!("emission", emission),
            Aov::Local => vec![("local.R", local!(r)), ("local.G", local!(g)), ("local.B", local!(b))],
            Aov::MaterialId => vec![("material_id", Field::At(at!(material_id)))],
            Aov::InstanceId => vec![("instance_id", Field::At(at!(instance_id)))],
            Aov::Shadow => vec![("shadow", Field::At(at!(shadow)))],
            Aov::Occlusion => vec![("occlusion", Field::At(at!(occlusion)))],
            Aov::Dropped => vec![("dropped", Field::At(at!(dropped)))],
            Aov::Bounces | Aov::Lights => Vec::new(),
        }
    }
}

/// The beauty channels, always written.
const BEAUTY: [Channel; 4] = [
    ("R", Field::At(at!(color.r))),
    ("G", Field::At(at!(color.g))),
    ("B", Field::At(at!(color.b))),
    ("A", Field::At(at!(alpha))),
];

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
    Ok(encode_parts(film, options, provenance)?.concat())
}

/// [`encode`]'s bytes in pieces, to be written one after the other.
pub(crate) fn encode_parts(
    film: &Film,
    options: &ExrOptions,
    provenance: &Provenance,
) -> std::result::Result<Vec<Vec<u8>>, exr::error::Error> {
    if !film.has_analysis() {
        return Err(exr::error::Error::Invalid("the film recorded the beauty only (FilmSpec::analysis false)".into()));
    }
    let Some(method) = options.compression.own_method() else {
        return encode_with_exr_crate(film, options, provenance).map(|bytes| vec![bytes]);
    };
    let mut channels: Vec<exr_write::Channel> = BEAUTY
        .into_iter()
        .map(|(name, field)| exr_write::Channel {
            name: name.to_string(),
            half: options.half,
            linear: linear(name),
            source: exr_write::Source::Pixels(&film.pixels, field),
        })
        .collect();
    for aov in &options.aovs {
        let half = options.half && !aov.keeps_f32();
        match aov {
            Aov::Bounces | Aov::Lights => channels.extend(aov.columns(film).into_iter().map(|(name, values)| {
                exr_write::Channel { linear: linear(&name), name, half, source: exr_write::Source::Values(values) }
            })),
            fixed => channels.extend(fixed.channels().into_iter().map(|(name, field)| exr_write::Channel {
                name: name.to_string(),
                half,
                linear: linear(name),
                source: exr_write::Source::Pixels(&film.pixels, field),
            })),
        }
    }
    Ok(exr_write::encode(film.region(), film.full_size, channels, method, &attributes(provenance)))
}

/// One channel of an image to write: its name, whether it is stored as float16, and its
/// values, row by row over the data window.
pub struct Plane {
    pub name: String,
    pub half: bool,
    pub values: Vec<f32>,
}

/// Encodes `planes`, the pixels of `data` in an image of `display`, as an EXR file in
/// pieces (to be written one after the other), with `provenance` as its `whitted/...`
/// attributes: what `whitted merge` writes, in the same layout as a render's file.
///
/// # Errors
/// The encoder's error.
pub fn encode_planes(
    data: Region,
    display: (u32, u32),
    planes: Vec<Plane>,
    compression: ExrCompression,
    provenance: &Provenance,
) -> std::result::Result<Vec<Vec<u8>>, exr::error::Error> {
    let Some(method) = compression.own_method() else {
        let list = planes.into_iter().map(|p| crate_channel(&p.name, p.values, p.half)).collect();
        return encode_channels(data, display, list, compression, provenance).map(|bytes| vec![bytes]);
    };
    let channels = planes
        .into_iter()
        .map(|p| exr_write::Channel {
            linear: linear(&p.name),
            name: p.name,
            half: p.half,
            source: exr_write::Source::Values(p.values),
        })
        .collect();
    Ok(exr_write::encode(data, display, channels, method, &attributes(provenance)))
}

/// Whether a channel's values are perceptually linear (OpenEXR's pLinear hint): all but
/// colors.
fn linear(name: &str) -> bool {
    !matches!(name.rsplit('.').next().unwrap_or_default(), "R" | "G" | "B")
}

/// The string attributes of a file whitted writes: the software and the provenance.
fn attributes(provenance: &Provenance) -> Vec<(String, String)> {
    let mut attributes = vec![("software".to_string(), latin1(&format!("whitted {}", env!("CARGO_PKG_VERSION"))))];
    attributes.extend(provenance.entries().iter().map(|(key, value)| (format!("whitted/{key}"), latin1(value))));
    attributes
}

impl ExrCompression {
    /// The method of whitted's own writer ([`exr_write`]); `None` for PIZ, which it lacks
    /// and the exr crate writes.
    fn own_method(self) -> Option<exr_write::Method> {
        Some(match self {
            ExrCompression::None => exr_write::Method::None,
            ExrCompression::Rle => exr_write::Method::Rle,
            ExrCompression::Zips => exr_write::Method::Zips,
            ExrCompression::Zip => exr_write::Method::Zip,
            ExrCompression::Piz => return None,
        })
    }

    /// The method of an EXR file's `compression` attribute, when it is one whitted writes.
    pub fn from_exr(compression: Compression) -> Option<Self> {
        Some(match compression {
            Compression::Uncompressed => ExrCompression::None,
            Compression::RLE => ExrCompression::Rle,
            Compression::ZIP1 => ExrCompression::Zips,
            Compression::ZIP16 => ExrCompression::Zip,
            Compression::PIZ => ExrCompression::Piz,
            _ => return None,
        })
    }
}

/// [`encode`] through the exr crate, for the method this crate's writer lacks (PIZ).
fn encode_with_exr_crate(
    film: &Film,
    options: &ExrOptions,
    provenance: &Provenance,
) -> std::result::Result<Vec<u8>, exr::error::Error> {
    let mut list: Vec<AnyChannel<FlatSamples>> = BEAUTY
        .into_iter()
        .map(|(name, field)| crate_channel(name, film.pixels.iter().map(|p| field.of(p)).collect(), options.half))
        .collect();
    for aov in &options.aovs {
        let half = options.half && !aov.keeps_f32();
        list.extend(aov.columns(film).into_iter().map(|(name, values)| crate_channel(&name, values, half)));
    }
    encode_channels(film.region(), film.full_size, list, options.compression, provenance)
}

/// A channel for the exr crate, in float16 or float32; non-finite values are written as
/// 0 (the last guard, as in [`exr_write::encode`]).
fn crate_channel(name: &str, values: Vec<f32>, half: bool) -> AnyChannel<FlatSamples> {
    let samples = if half {
        FlatSamples::F16(values.into_iter().map(|v| f16::from_f32(finite(v))).collect())
    } else {
        FlatSamples::F32(values.into_iter().map(finite).collect())
    };
    AnyChannel::new(name, samples)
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
    let list = columns.into_iter().map(|(name, values)| crate_channel(&name, values, false)).collect();
    let (width, height) = (size.0 as u32, size.1 as u32);
    encode_channels(Region::full(width, height), (width, height), list, ExrCompression::default(), provenance)
}

/// The channels of the pixels of `data` in an image of `display`, through the exr crate.
fn encode_channels(
    data: Region,
    display: (u32, u32),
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
        layer_position: Vec2(data.x0 as i32, data.y0 as i32),
        ..LayerAttributes::default()
    };
    for (key, value) in provenance.entries() {
        attributes.other.insert(text(&format!("whitted/{key}")), AttributeValue::Text(text(value)));
    }
    let encoding =
        Encoding { compression: compression.exr(), blocks: Blocks::ScanLines, line_order: LineOrder::Increasing };
    let size = (data.width() as usize, data.height() as usize);
    let layer = Layer::new(size, attributes, encoding, AnyChannels::sort(channels));
    let display = IntegerBounds::new((0, 0), (display.0 as usize, display.1 as usize));
    let mut bytes = std::io::Cursor::new(Vec::new());
    Image::new(ImageAttributes::new(display), layer).write().to_buffered(&mut bytes)?;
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

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    /// Every channel of every compression holds its own field of every pixel, found by
    /// name with the fields written out here (not with the writer's index table); the
    /// image is wider than the writer's pixel runs and taller than a ZIP block.
    #[test]
    fn every_channel_reads_back_as_its_field() {
        let (width, height) = (70, 19);
        let mut film = Film::new(width, height);
        for (i, p) in film.pixels.iter_mut().enumerate() {
            // A distinct value in every float of every pixel.
            let v = |k: usize| (i * 100 + k) as f32;
            let rgb = |k: usize| Rgb::new(v(k), v(k + 1), v(k + 2));
            *p = PixelValue {
                color: rgb(0),
                alpha: v(3),
                depth: v(4),
                normal: Vec3::new(v(5), v(6), v(7)),
                albedo: rgb(8),
                position: Vec3::new(v(11), v(12), v(13)),
                ambient: rgb(14),
                diffuse: rgb(17),
                specular: rgb(20),
                reflection: rgb(23),
                background: rgb(26),
                shadow: v(29),
                dropped: v(30),
                material_id: v(31),
                instance_id: v(32),
                emission: rgb(33),
                transmission: rgb(36),
                occlusion: v(39),
            };
        }
        type Getter = fn(&PixelValue) -> f32;
        let fields: Vec<(&str, Getter)> = vec![
            ("R", |p| p.color.r),
            ("G", |p| p.color.g),
            ("B", |p| p.color.b),
            ("A", |p| p.alpha),
            ("Z", |p| p.depth),
            ("N.X", |p| p.normal.x),
            ("N.Y", |p| p.normal.y),
            ("N.Z", |p| p.normal.z),
            ("P.X", |p| p.position.x),
            ("P.Y", |p| p.position.y),
            ("P.Z", |p| p.position.z),
            ("albedo.R", |p| p.albedo.r),
            ("albedo.G", |p| p.albedo.g),
            ("albedo.B", |p| p.albedo.b),
            ("ambient.R", |p| p.ambient.r),
            ("ambient.G", |p| p.ambient.g),
            ("ambient.B", |p| p.ambient.b),
            ("diffuse.R", |p| p.diffuse.r),
            ("diffuse.G", |p| p.diffuse.g),
            ("diffuse.B", |p| p.diffuse.b),
            ("specular.R", |p| p.specular.r),
            ("specular.G", |p| p.specular.g),
            ("specular.B", |p| p.specular.b),
            ("reflection.R", |p| p.reflection.r),
            ("reflection.G", |p| p.reflection.g),
            ("reflection.B", |p| p.reflection.b),
            ("transmission.R", |p| p.transmission.r),
            ("transmission.G", |p| p.transmission.g),
            ("transmission.B", |p| p.transmission.b),
            ("background.R", |p| p.background.r),
            ("background.G", |p| p.background.g),
            ("background.B", |p| p.background.b),
            ("emission.R", |p| p.emission.r),
            ("emission.G", |p| p.emission.g),
            ("emission.B", |p| p.emission.b),
            ("local.R", |p| p.ambient.r + p.diffuse.r + p.specular.r + p.background.r + p.emission.r),
            ("local.G", |p| p.ambient.g + p.diffuse.g + p.specular.g + p.background.g + p.emission.g),
            ("local.B", |p| p.ambient.b + p.diffuse.b + p.specular.b + p.background.b + p.emission.b),
            ("shadow", |p| p.shadow),
            ("occlusion", |p| p.occlusion),
            ("dropped", |p| p.dropped),
            ("material_id", |p| p.material_id),
            ("instance_id", |p| p.instance_id),
        ];
        for compression in [ExrCompression::None, ExrCompression::Rle, ExrCompression::Zip, ExrCompression::Piz] {
            let options = ExrOptions { aovs: Aov::ALL.to_vec(), half: false, compression };
            let bytes = encode(&film, &options, &Provenance::new("test")).unwrap();
            let image = read()
                .no_deep_data()
                .largest_resolution_level()
                .all_channels()
                .first_valid_layer()
                .all_attributes()
                .from_buffered(std::io::Cursor::new(bytes))
                .unwrap();
            let channels = &image.layer_data.channel_data.list;
            assert_eq!(channels.len(), fields.len(), "{compression:?}");
            for (name, field) in &fields {
                let channel = channels
                    .iter()
                    .find(|c| c.name.to_string() == *name)
                    .unwrap_or_else(|| panic!("{compression:?}: no channel {name}"));
                let FlatSamples::F32(values) = &channel.sample_data else { panic!("{name} is not float32") };
                let expected: Vec<f32> = film.pixels.iter().map(field).collect();
                assert!(values == &expected, "{compression:?}: channel {name}");
            }
        }
    }
}
