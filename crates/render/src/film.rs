//! The film: one value per pixel for every layer whitted writes: the fixed layers in
//! [`PixelValue`], and the layers whose number depends on the render (one per mirror
//! bounce, one per light) in planes beside it.

use glam::Vec3;
use whitted_shading::{LocalTerms, Rgb};

/// A pixel's layers, averaged over its samples. Every field is made of f32 (`repr(C)`,
/// no padding), so a pixel reads as [`PixelValue::FLOATS`] floats
/// ([`PixelValue::floats`]): the EXR writer gathers a channel by its index.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct PixelValue {
    /// Linear Phong radiance (not physical radiance; unbounded).
    pub color: Rgb,
    /// Share of the pixel's samples that hit a surface (a sample through BLEND surfaces
    /// counts the share of its ray that surfaces covered).
    pub alpha: f32,
    /// Distance of the first hit along the camera's viewing axis, averaged over the
    /// samples that hit; 0 where nothing was hit.
    pub depth: f32,
    /// World-space shading normal (facing the camera) of the first hit, renormalized.
    pub normal: Vec3,
    /// Diffuse reflectance kd of the first hit, textured.
    pub albedo: Rgb,
    /// World-space position of the first hit, averaged over the samples that hit.
    pub position: Vec3,
    /// The first hit's local terms (the ambient term includes the scene's ambient
    /// light), means over all samples like `color`.
    pub ambient: Rgb,
    pub diffuse: Rgb,
    pub specular: Rgb,
    /// Everything the mirror bounces from the first hit added (kr times the reflected
    /// radiance, all depths).
    pub reflection: Rgb,
    /// The background seen by samples that hit nothing.
    pub background: Rgb,
    /// Share of the lights that reach the first hit unblocked (0 where a light faces
    /// away, is outside its cone or range, or is shadowed), averaged over the hits.
    pub shadow: f32,
    /// Mirror throughput not followed (cut at the depth limit or by the throughput
    /// cutoff), mean per sample: non-zero marks the pixels where recursion was cut, and
    /// the light dropped is at most this times the brightest radiance a bounce brings.
    pub dropped: f32,
    /// Material and instance (glTF node) of the first sample that hit; -1 where none did.
    pub material_id: f32,
    pub instance_id: f32,
    /// The light the surfaces seen emit themselves (glTF's emissive), means over all
    /// samples like `color`.
    pub emission: Rgb,
    /// Everything the rays transmitted at the first hit added (refracted, or through
    /// a thin wall, all depths), means over all samples like `color`.
    pub transmission: Rgb,
    /// The first hit's ambient occlusion (the share of its cosine-weighted hemisphere
    /// open to the occlusion distance), averaged over the hits; 0 where not measured.
    pub occlusion: f32,
}

// The layout `PixelValue::floats` relies on: only f32, no padding.
const _: () = assert!(
    size_of::<PixelValue>() == PixelValue::FLOATS * size_of::<f32>() && align_of::<PixelValue>() == align_of::<f32>()
);

impl PixelValue {
    /// How many f32 a pixel holds.
    pub const FLOATS: usize = 40;

    /// The pixel's values in the order of its fields (`offset_of!(PixelValue, normal.y) /
    /// 4` is the index of the normal's y).
    pub fn floats(&self) -> &[f32; Self::FLOATS] {
        // SAFETY: PixelValue is repr(C) and made only of f32 and repr(C) structs of f32
        // (Rgb, glam's scalar Vec3), its size is FLOATS floats and its alignment a
        // float's (both asserted above), so it is exactly FLOATS initialised f32.
        unsafe { &*std::ptr::from_ref(self).cast::<[f32; Self::FLOATS]>() }
    }

    /// The local (depth 0) result: ambient + diffuse + specular, and the background where
    /// samples missed.
    pub fn local(&self) -> Rgb {
        self.ambient + self.diffuse + self.specular + self.background + self.emission
    }
}

/// A rectangle of an image's pixels: columns `x0..x1` and rows `y0..y1` (ends excluded),
/// counted from the top left. `--region` and `--tile` render one (docs/farm.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Region {
    pub x0: u32,
    pub y0: u32,
    pub x1: u32,
    pub y1: u32,
}

impl Region {
    /// The whole of a `width x height` image.
    pub fn full(width: u32, height: u32) -> Self {
        Self { x0: 0, y0: 0, x1: width, y1: height }
    }

    /// Tile `index` of `count` (1-based) of a `width x height` image: whole rows, from
    /// `floor((index - 1) height / count)` to `floor(index height / count)`, so that the
    /// tiles of a count follow one another without a gap and differ in height by at most
    /// one row. `None` when `index` is not in `1..=count` or the tile has no rows.
    pub fn tile(index: u32, count: u32, width: u32, height: u32) -> Option<Self> {
        if index == 0 || index > count {
            return None;
        }
        let row = |i: u32| (u64::from(i) * u64::from(height) / u64::from(count)) as u32;
        let (y0, y1) = (row(index - 1), row(index));
        (y1 > y0).then_some(Self { x0: 0, y0, x1: width, y1 })
    }

    pub fn width(&self) -> u32 {
        self.x1 - self.x0
    }

    pub fn height(&self) -> u32 {
        self.y1 - self.y0
    }

    /// How many pixels it holds.
    pub fn pixels(&self) -> u64 {
        u64::from(self.width()) * u64::from(self.height())
    }

    /// Whether it holds no pixel of `other` (rectangles that only touch are apart).
    pub fn disjoint(&self, other: &Region) -> bool {
        self.x1 <= other.x0 || other.x1 <= self.x0 || self.y1 <= other.y0 || other.y1 <= self.y0
    }

    /// Whether it lies inside a `width x height` image, with pixels or empty.
    pub fn inside(&self, width: u32, height: u32) -> bool {
        self.x0 <= self.x1 && self.y0 <= self.y1 && self.x1 <= width && self.y1 <= height
    }

    /// Whether it has pixels and lies inside a `width x height` image.
    pub fn fits(&self, width: u32, height: u32) -> bool {
        self.x0 < self.x1 && self.y0 < self.y1 && self.inside(width, height)
    }
}

impl std::fmt::Display for Region {
    /// `x0,y0,x1,y1`, as `--region` takes it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{},{},{},{}", self.x0, self.y0, self.x1, self.y1)
    }
}

impl std::str::FromStr for Region {
    type Err = String;

    /// `x0,y0,x1,y1`: four whole numbers, `x0 < x1` and `y0 < y1`.
    fn from_str(s: &str) -> Result<Self, String> {
        let numbers: Vec<u32> = s
            .split(',')
            .map(|v| v.trim().parse::<u32>())
            .collect::<Result<_, _>>()
            .map_err(|_| format!("'{s}' is not x0,y0,x1,y1 (four whole numbers of pixels)"))?;
        match numbers[..] {
            [x0, y0, x1, y1] if x0 < x1 && y0 < y1 => Ok(Self { x0, y0, x1, y1 }),
            [_, _, _, _] => Err(format!("'{s}': the region needs x0 < x1 and y0 < y1 (the ends are excluded)")),
            _ => Err(format!("'{s}' is not x0,y0,x1,y1 (four whole numbers of pixels)")),
        }
    }
}

/// What a render records: the image size, the part of it rendered, and the layers whose
/// memory depends on the scene (they are recorded only when an output asks for them).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FilmSpec {
    /// The whole image's size: the camera's frame (an EXR's display window).
    pub width: u32,
    pub height: u32,
    /// The pixels rendered, inside the image (an EXR's data window); the film holds
    /// these only, each the same value as in a render of the whole image.
    pub region: Region,
    /// Record what each mirror bounce brings: layers `bounce1` up to `bounceK`, with `K =
    /// min(this, max depth, MAX_BOUNCE_LAYERS)`, and `bounce_rest` for the deeper
    /// bounces when there are any. 0 records none.
    pub bounce_layers: u32,
    /// Record each light's local terms at the first hit (layers `light0`, `light1`, ...).
    pub light_layers: bool,
    /// Measure and record the first hit's ambient occlusion ([`PixelValue::occlusion`]:
    /// [`crate::integrator::Settings::ao_samples`] rays a hit).
    pub occlusion: bool,
    /// Record the fixed analysis layers of [`PixelValue`] (depth, normals, the local
    /// terms, ...). Without them the film holds the beauty only (color and alpha, 16
    /// bytes a pixel instead of 132): enough for PNG output and for studies.
    pub analysis: bool,
}

impl FilmSpec {
    /// `width x height` pixels, all of them, with the fixed layers only.
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            region: Region::full(width, height),
            bounce_layers: 0,
            light_layers: false,
            occlusion: false,
            analysis: true,
        }
    }
}

/// The image plane, or the part of it rendered: `width * height` pixels, row by row from
/// the top, the first at `origin` of an image of `full_size`.
#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    pub width: u32,
    pub height: u32,
    /// Where the film's first pixel lies in the whole image, `(0, 0)` unless a region was
    /// rendered ([`FilmSpec::region`]).
    pub origin: (u32, u32),
    /// The whole image's width and height.
    pub full_size: (u32, u32),
    /// Every fixed layer of every pixel, row by row; empty when the render recorded the
    /// beauty only ([`FilmSpec::analysis`] false), which is then in `beauty`. Read the
    /// beauty through [`Film::color`] and [`Film::colors`], which serve both.
    pub pixels: Vec<PixelValue>,
    /// Color and alpha of every pixel, row by row, when `pixels` is empty.
    pub beauty: Vec<(Rgb, f32)>,
    /// Names of the bounce layers (`bounce1`, `bounce2`, ...; see
    /// [`FilmSpec::bounce_layers`]); empty when not recorded.
    pub bounce_names: Vec<String>,
    /// What each bounce brought, `bounce_names.len()` values per pixel, pixel by pixel.
    /// They sum to [`PixelValue::reflection`].
    pub bounces: Vec<Rgb>,
    /// Names of the per-light layers (`light0`, `light1`, ...); empty when not recorded.
    pub light_names: Vec<String>,
    /// Each light's local terms at the first hit, `light_names.len()` per pixel. With the
    /// scene's ambient light they sum to the pixel's ambient, diffuse and specular.
    pub lights: Vec<LocalTerms>,
}

impl Film {
    /// A black film recording every fixed layer.
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            origin: (0, 0),
            full_size: (width, height),
            pixels: vec![PixelValue::default(); width as usize * height as usize],
            beauty: Vec::new(),
            bounce_names: Vec::new(),
            bounces: Vec::new(),
            light_names: Vec::new(),
            lights: Vec::new(),
        }
    }

    /// Gives the film the bounce layers `names`, of which its own are the first: the
    /// others hold no light. Renders at different bounce limits then have the same
    /// channels (tools such as `idiff` match channels by position, not name).
    pub fn pad_bounces(&mut self, names: &[String]) {
        let old = self.bounce_names.len();
        if names.len() <= old || names[..old] != self.bounce_names[..] {
            return;
        }
        let n_pixels = self.width as usize * self.height as usize;
        let mut bounces = vec![Rgb::BLACK; n_pixels * names.len()];
        for (p, chunk) in bounces.chunks_mut(names.len()).enumerate() {
            chunk[..old].copy_from_slice(&self.bounces[p * old..(p + 1) * old]);
        }
        self.bounces = bounces;
        self.bounce_names = names.to_vec();
    }

    /// Bounce layer `layer` of every pixel, row by row.
    pub fn bounce_plane(&self, layer: usize) -> impl Iterator<Item = Rgb> + '_ {
        let n = self.bounce_names.len();
        self.bounces.iter().skip(layer).step_by(n.max(1)).copied()
    }

    /// Light `light`'s terms at every pixel, row by row.
    pub fn light_plane(&self, light: usize) -> impl Iterator<Item = LocalTerms> + '_ {
        let n = self.light_names.len();
        self.lights.iter().skip(light).step_by(n.max(1)).copied()
    }

    pub fn set(&mut self, x: u32, y: u32, value: PixelValue) {
        self.pixels[y as usize * self.width as usize + x as usize] = value;
    }

    /// Every layer of pixel `(x, y)`.
    ///
    /// # Panics
    /// When the film holds the beauty only.
    pub fn get(&self, x: u32, y: u32) -> &PixelValue {
        &self.pixels[y as usize * self.width as usize + x as usize]
    }

    /// The part of the image the film holds.
    pub fn region(&self) -> Region {
        let (x0, y0) = self.origin;
        Region { x0, y0, x1: x0 + self.width, y1: y0 + self.height }
    }

    /// True when the film holds the fixed analysis layers, not only the beauty.
    pub fn has_analysis(&self) -> bool {
        self.beauty.is_empty()
    }

    /// The beauty of pixel `(x, y)`, whatever the film records.
    pub fn color(&self, x: u32, y: u32) -> Rgb {
        let i = y as usize * self.width as usize + x as usize;
        if self.has_analysis() { self.pixels[i].color } else { self.beauty[i].0 }
    }

    /// The beauty of every pixel, row by row, whatever the film records.
    pub fn colors(&self) -> impl Iterator<Item = Rgb> + '_ {
        let (a, b) = if self.has_analysis() { (&self.pixels[..], &[][..]) } else { (&[][..], &self.beauty[..]) };
        a.iter().map(|p| p.color).chain(b.iter().map(|p| p.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tiles_are_bands_of_whole_rows_that_follow_one_another() {
        for (height, count) in [(61, 7), (480, 4), (5, 5), (1000, 999), (7, 3)] {
            let mut next = 0;
            for i in 1..=count {
                let t = Region::tile(i, count, 97, height).unwrap();
                assert_eq!((t.x0, t.x1, t.y0), (0, 97, next), "{height} rows, tile {i}/{count}");
                // floor(h/n) or ceil(h/n) rows each.
                assert!(t.height() == height / count || t.height() == height.div_ceil(count));
                next = t.y1;
            }
            assert_eq!(next, height);
        }
        assert_eq!(Region::tile(2, 7, 97, 61), Some(Region { x0: 0, y0: 8, x1: 97, y1: 17 }));
        assert_eq!(Region::tile(0, 3, 10, 10), None);
        assert_eq!(Region::tile(4, 3, 10, 10), None);
        // More tiles than rows: some have none.
        assert_eq!(Region::tile(1, 6, 7, 5), None);
    }

    #[test]
    fn regions_parse_print_and_meet() {
        let r: Region = "13,21,71,50".parse().unwrap();
        assert_eq!((r.width(), r.height(), r.pixels()), (58, 29, 58 * 29));
        assert_eq!(r.to_string(), "13,21,71,50");
        assert!("5,5,5,9".parse::<Region>().is_err() && "1,2,3".parse::<Region>().is_err());
        assert!("-1,0,3,3".parse::<Region>().is_err());
        assert!(r.fits(71, 50) && !r.fits(70, 50) && !r.fits(71, 49));
        // An empty region (a band of a tile with no rows) is inside but does not fit.
        let empty = Region { x0: 3, y0: 7, x1: 3, y1: 9 };
        assert!(empty.inside(3, 9) && !empty.fits(3, 9) && !empty.inside(2, 9));
        let right = Region { x0: 71, y0: 0, x1: 80, y1: 60 };
        assert!(r.disjoint(&right) && right.disjoint(&r));
        assert!(!r.disjoint(&Region { x0: 70, y0: 49, x1: 72, y1: 51 }));
    }
}
