//! Figures drawn straight into RGB8 pixels and saved as PNG: the side-by-side image of
//! `whitted compare` and the error-against-time plot of `whitted study`.
//!
//! Everything a figure needs is here, so figures look the same on every machine and the
//! crate gains no font files or plotting dependency: a 5x9 bitmap font of printable ASCII
//! ([`Canvas::draw_text`]), anti-aliased lines and discs, [`heat_color`] with its
//! [`legend_bar`], and a [`LogLogPlot`]. PNG encoding goes through `image`. The plot can
//! also be written as SVG ([`LogLogPlot::to_svg`]) from the same layout as its pixels.
//!
//! Coordinates are pixels, x to the right and y down; pixel `(i, j)` is centered on the
//! point `(i, j)`, so a 1-px line between integer points covers whole pixels. Drawing
//! outside the canvas is clipped, never an error.
//!
//! ```
//! use whitted::figure::{LogLogPlot, Series, palette};
//! let plot = LogLogPlot {
//!     title: "error against time".into(),
//!     x_label: "time (s)".into(),
//!     y_label: "RMSE".into(),
//!     series: vec![Series {
//!         name: "depth 5".into(),
//!         color: palette(0),
//!         points: vec![(0.1, 0.05, "spp 1".into()), (0.4, 0.02, "spp 4".into())],
//!     }],
//! };
//! let png = plot.draw(640, 480).encode_png().unwrap();
//! assert!(png.starts_with(b"\x89PNG"));
//! assert!(plot.to_svg(640, 480).contains("<text"));
//! ```

use std::io::Cursor;

/// Columns of a glyph, in font pixels.
pub const GLYPH_WIDTH: u32 = 5;
/// Rows of a glyph, in font pixels: [`CAP_HEIGHT`] above the baseline, then 2 for descenders.
pub const GLYPH_HEIGHT: u32 = 9;
/// Rows from the top of a glyph to its baseline: the height of capitals and digits.
pub const CAP_HEIGHT: u32 = 7;
/// Horizontal distance from one character to the next, in font pixels: the glyph and one
/// blank column, so adjacent glyphs never touch.
pub const ADVANCE: u32 = 6;

/// The font, one entry per character from `' '` (32) to `'~'` (126). Each glyph is
/// [`GLYPH_HEIGHT`] rows from the top; in a row, bit 4 is the leftmost column, bit 0 the
/// rightmost. Lower case sits on rows 2..=6 with descenders on rows 7 and 8; zero is slashed
/// so it cannot be read as `O`.
const GLYPHS: [[u8; GLYPH_HEIGHT as usize]; 95] = [
    [0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b00000], // ' '
    [0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00000, 0b00100, 0b00000, 0b00000], // '!'
    [0b01010, 0b01010, 0b01010, 0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b00000], // '"'
    [0b01010, 0b01010, 0b11111, 0b01010, 0b11111, 0b01010, 0b01010, 0b00000, 0b00000], // '#'
    [0b00100, 0b01111, 0b10100, 0b01110, 0b00101, 0b11110, 0b00100, 0b00000, 0b00000], // '$'
    [0b11000, 0b11001, 0b00010, 0b00100, 0b01000, 0b10011, 0b00011, 0b00000, 0b00000], // '%'
    [0b01100, 0b10010, 0b10100, 0b01000, 0b10101, 0b10010, 0b01101, 0b00000, 0b00000], // '&'
    [0b00100, 0b00100, 0b01000, 0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b00000], // '\''
    [0b00010, 0b00100, 0b01000, 0b01000, 0b01000, 0b00100, 0b00010, 0b00000, 0b00000], // '('
    [0b01000, 0b00100, 0b00010, 0b00010, 0b00010, 0b00100, 0b01000, 0b00000, 0b00000], // ')'
    [0b00000, 0b00100, 0b10101, 0b01110, 0b10101, 0b00100, 0b00000, 0b00000, 0b00000], // '*'
    [0b00000, 0b00100, 0b00100, 0b11111, 0b00100, 0b00100, 0b00000, 0b00000, 0b00000], // '+'
    [0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b01100, 0b01100, 0b00100, 0b01000], // ','
    [0b00000, 0b00000, 0b00000, 0b01110, 0b00000, 0b00000, 0b00000, 0b00000, 0b00000], // '-'
    [0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b01100, 0b01100, 0b00000, 0b00000], // '.'
    [0b00001, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0b10000, 0b00000, 0b00000], // '/'
    [0b01110, 0b10001, 0b10011, 0b10101, 0b11001, 0b10001, 0b01110, 0b00000, 0b00000], // '0'
    [0b00100, 0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110, 0b00000, 0b00000], // '1'
    [0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0b01000, 0b11111, 0b00000, 0b00000], // '2'
    [0b11111, 0b00010, 0b00100, 0b00010, 0b00001, 0b10001, 0b01110, 0b00000, 0b00000], // '3'
    [0b00010, 0b00110, 0b01010, 0b10010, 0b11111, 0b00010, 0b00010, 0b00000, 0b00000], // '4'
    [0b11111, 0b10000, 0b11110, 0b00001, 0b00001, 0b10001, 0b01110, 0b00000, 0b00000], // '5'
    [0b00110, 0b01000, 0b10000, 0b11110, 0b10001, 0b10001, 0b01110, 0b00000, 0b00000], // '6'
    [0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b01000, 0b01000, 0b00000, 0b00000], // '7'
    [0b01110, 0b10001, 0b10001, 0b01110, 0b10001, 0b10001, 0b01110, 0b00000, 0b00000], // '8'
    [0b01110, 0b10001, 0b10001, 0b01111, 0b00001, 0b00010, 0b01100, 0b00000, 0b00000], // '9'
    [0b00000, 0b01100, 0b01100, 0b00000, 0b01100, 0b01100, 0b00000, 0b00000, 0b00000], // ':'
    [0b00000, 0b01100, 0b01100, 0b00000, 0b01100, 0b01100, 0b00100, 0b01000, 0b00000], // ';'
    [0b00010, 0b00100, 0b01000, 0b10000, 0b01000, 0b00100, 0b00010, 0b00000, 0b00000], // '<'
    [0b00000, 0b00000, 0b11111, 0b00000, 0b11111, 0b00000, 0b00000, 0b00000, 0b00000], // '='
    [0b01000, 0b00100, 0b00010, 0b00001, 0b00010, 0b00100, 0b01000, 0b00000, 0b00000], // '>'
    [0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0b00000, 0b00100, 0b00000, 0b00000], // '?'
    [0b01110, 0b10001, 0b10111, 0b10101, 0b10111, 0b10000, 0b01111, 0b00000, 0b00000], // '@'
    [0b01110, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001, 0b00000, 0b00000], // 'A'
    [0b11110, 0b10001, 0b10001, 0b11110, 0b10001, 0b10001, 0b11110, 0b00000, 0b00000], // 'B'
    [0b01110, 0b10001, 0b10000, 0b10000, 0b10000, 0b10001, 0b01110, 0b00000, 0b00000], // 'C'
    [0b11100, 0b10010, 0b10001, 0b10001, 0b10001, 0b10010, 0b11100, 0b00000, 0b00000], // 'D'
    [0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b11111, 0b00000, 0b00000], // 'E'
    [0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b10000, 0b00000, 0b00000], // 'F'
    [0b01110, 0b10001, 0b10000, 0b10111, 0b10001, 0b10001, 0b01111, 0b00000, 0b00000], // 'G'
    [0b10001, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001, 0b00000, 0b00000], // 'H'
    [0b01110, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110, 0b00000, 0b00000], // 'I'
    [0b00111, 0b00010, 0b00010, 0b00010, 0b00010, 0b10010, 0b01100, 0b00000, 0b00000], // 'J'
    [0b10001, 0b10010, 0b10100, 0b11000, 0b10100, 0b10010, 0b10001, 0b00000, 0b00000], // 'K'
    [0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b11111, 0b00000, 0b00000], // 'L'
    [0b10001, 0b11011, 0b10101, 0b10101, 0b10001, 0b10001, 0b10001, 0b00000, 0b00000], // 'M'
    [0b10001, 0b10001, 0b11001, 0b10101, 0b10011, 0b10001, 0b10001, 0b00000, 0b00000], // 'N'
    [0b01110, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110, 0b00000, 0b00000], // 'O'
    [0b11110, 0b10001, 0b10001, 0b11110, 0b10000, 0b10000, 0b10000, 0b00000, 0b00000], // 'P'
    [0b01110, 0b10001, 0b10001, 0b10001, 0b10101, 0b10010, 0b01101, 0b00000, 0b00000], // 'Q'
    [0b11110, 0b10001, 0b10001, 0b11110, 0b10100, 0b10010, 0b10001, 0b00000, 0b00000], // 'R'
    [0b01111, 0b10000, 0b10000, 0b01110, 0b00001, 0b00001, 0b11110, 0b00000, 0b00000], // 'S'
    [0b11111, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00000, 0b00000], // 'T'
    [0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110, 0b00000, 0b00000], // 'U'
    [0b10001, 0b10001, 0b10001, 0b01010, 0b01010, 0b00100, 0b00100, 0b00000, 0b00000], // 'V'
    [0b10001, 0b10001, 0b10001, 0b10101, 0b10101, 0b10101, 0b01010, 0b00000, 0b00000], // 'W'
    [0b10001, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001, 0b10001, 0b00000, 0b00000], // 'X'
    [0b10001, 0b10001, 0b01010, 0b00100, 0b00100, 0b00100, 0b00100, 0b00000, 0b00000], // 'Y'
    [0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0b11111, 0b00000, 0b00000], // 'Z'
    [0b01110, 0b01000, 0b01000, 0b01000, 0b01000, 0b01000, 0b01110, 0b00000, 0b00000], // '['
    [0b10000, 0b10000, 0b01000, 0b00100, 0b00010, 0b00001, 0b00001, 0b00000, 0b00000], // '\\'
    [0b01110, 0b00010, 0b00010, 0b00010, 0b00010, 0b00010, 0b01110, 0b00000, 0b00000], // ']'
    [0b00100, 0b01010, 0b10001, 0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b00000], // '^'
    [0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b11111, 0b00000], // '_'
    [0b01000, 0b00100, 0b00010, 0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b00000], // '`'
    [0b00000, 0b00000, 0b01110, 0b00001, 0b01111, 0b10001, 0b01111, 0b00000, 0b00000], // 'a'
    [0b10000, 0b10000, 0b11110, 0b10001, 0b10001, 0b10001, 0b11110, 0b00000, 0b00000], // 'b'
    [0b00000, 0b00000, 0b01110, 0b10000, 0b10000, 0b10001, 0b01110, 0b00000, 0b00000], // 'c'
    [0b00001, 0b00001, 0b01111, 0b10001, 0b10001, 0b10001, 0b01111, 0b00000, 0b00000], // 'd'
    [0b00000, 0b00000, 0b01110, 0b10001, 0b11111, 0b10000, 0b01110, 0b00000, 0b00000], // 'e'
    [0b00110, 0b01001, 0b01000, 0b11100, 0b01000, 0b01000, 0b01000, 0b00000, 0b00000], // 'f'
    [0b00000, 0b00000, 0b01111, 0b10001, 0b10001, 0b10001, 0b01111, 0b00001, 0b01110], // 'g'
    [0b10000, 0b10000, 0b10110, 0b11001, 0b10001, 0b10001, 0b10001, 0b00000, 0b00000], // 'h'
    [0b00100, 0b00000, 0b01100, 0b00100, 0b00100, 0b00100, 0b01110, 0b00000, 0b00000], // 'i'
    [0b00010, 0b00000, 0b00110, 0b00010, 0b00010, 0b00010, 0b00010, 0b10010, 0b01100], // 'j'
    [0b10000, 0b10000, 0b10010, 0b10100, 0b11000, 0b10100, 0b10010, 0b00000, 0b00000], // 'k'
    [0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110, 0b00000, 0b00000], // 'l'
    [0b00000, 0b00000, 0b11010, 0b10101, 0b10101, 0b10101, 0b10101, 0b00000, 0b00000], // 'm'
    [0b00000, 0b00000, 0b10110, 0b11001, 0b10001, 0b10001, 0b10001, 0b00000, 0b00000], // 'n'
    [0b00000, 0b00000, 0b01110, 0b10001, 0b10001, 0b10001, 0b01110, 0b00000, 0b00000], // 'o'
    [0b00000, 0b00000, 0b11110, 0b10001, 0b10001, 0b10001, 0b11110, 0b10000, 0b10000], // 'p'
    [0b00000, 0b00000, 0b01111, 0b10001, 0b10001, 0b10001, 0b01111, 0b00001, 0b00001], // 'q'
    [0b00000, 0b00000, 0b10110, 0b11001, 0b10000, 0b10000, 0b10000, 0b00000, 0b00000], // 'r'
    [0b00000, 0b00000, 0b01111, 0b10000, 0b01110, 0b00001, 0b11110, 0b00000, 0b00000], // 's'
    [0b01000, 0b01000, 0b11100, 0b01000, 0b01000, 0b01001, 0b00110, 0b00000, 0b00000], // 't'
    [0b00000, 0b00000, 0b10001, 0b10001, 0b10001, 0b10011, 0b01101, 0b00000, 0b00000], // 'u'
    [0b00000, 0b00000, 0b10001, 0b10001, 0b01010, 0b01010, 0b00100, 0b00000, 0b00000], // 'v'
    [0b00000, 0b00000, 0b10001, 0b10001, 0b10101, 0b10101, 0b01010, 0b00000, 0b00000], // 'w'
    [0b00000, 0b00000, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001, 0b00000, 0b00000], // 'x'
    [0b00000, 0b00000, 0b10001, 0b10001, 0b10001, 0b10001, 0b01111, 0b00001, 0b01110], // 'y'
    [0b00000, 0b00000, 0b11111, 0b00010, 0b00100, 0b01000, 0b11111, 0b00000, 0b00000], // 'z'
    [0b00011, 0b00100, 0b00100, 0b01000, 0b00100, 0b00100, 0b00011, 0b00000, 0b00000], // '{'
    [0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00000], // '|'
    [0b11000, 0b00100, 0b00100, 0b00010, 0b00100, 0b00100, 0b11000, 0b00000, 0b00000], // '}'
    [0b00000, 0b00000, 0b01000, 0b10101, 0b00010, 0b00000, 0b00000, 0b00000, 0b00000], // '~'
];

/// The glyph of `c`; characters outside printable ASCII are drawn as `?`.
fn glyph(c: char) -> &'static [u8; GLYPH_HEIGHT as usize] {
    let code = c as u32;
    let index = if (32..=126).contains(&code) { code - 32 } else { '?' as u32 - 32 };
    &GLYPHS[index as usize]
}

/// Width in pixels of `text` drawn at `scale`: [`ADVANCE`] per character, including the
/// blank column after the last one.
pub fn text_width(text: &str, scale: u32) -> u32 {
    text.chars().count() as u32 * ADVANCE * scale
}

/// Height in pixels of a line of text drawn at `scale`, descenders included.
pub fn text_height(scale: u32) -> u32 {
    GLYPH_HEIGHT * scale
}

/// Width of the inked part of `text`: [`text_width`] without the trailing blank column,
/// which is what centering and right-aligning should use.
fn ink_width(text: &str, scale: u32) -> u32 {
    text_width(text, scale).saturating_sub((ADVANCE - GLYPH_WIDTH) * scale)
}

/// An RGB8 image to draw on. Invariant: `pixels.len() == width * height`, row-major from
/// the top-left.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Canvas {
    width: u32,
    height: u32,
    pixels: Vec<[u8; 3]>,
}

impl Canvas {
    /// A `width` x `height` canvas filled with `background`.
    pub fn new(width: u32, height: u32, background: [u8; 3]) -> Self {
        Self { width, height, pixels: vec![background; width as usize * height as usize] }
    }

    /// A canvas holding interleaved 8-bit RGB `data`, row-major from the top-left.
    ///
    /// # Errors
    /// When `data` does not hold exactly `width * height * 3` bytes.
    pub fn from_rgb8(width: u32, height: u32, data: &[u8]) -> Result<Self, String> {
        let expected = width as usize * height as usize * 3;
        if data.len() != expected {
            return Err(format!("{width}x{height} RGB8 needs {expected} bytes, got {}", data.len()));
        }
        Ok(Self { width, height, pixels: data.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect() })
    }

    /// A canvas holding a copy of `image`.
    pub fn from_image(image: &image::RgbImage) -> Self {
        Self { width: image.width(), height: image.height(), pixels: image.pixels().map(|p| p.0).collect() }
    }

    /// A copy of the pixels as an `image` buffer.
    pub fn to_image(&self) -> image::RgbImage {
        image::RgbImage::from_fn(self.width, self.height, |x, y| {
            image::Rgb(self.pixels[y as usize * self.width as usize + x as usize])
        })
    }

    /// The canvas as PNG bytes.
    ///
    /// # Errors
    /// When the PNG encoder fails; the message is the `image` crate's.
    pub fn encode_png(&self) -> Result<Vec<u8>, String> {
        let mut bytes = Cursor::new(Vec::new());
        self.to_image().write_to(&mut bytes, image::ImageFormat::Png).map_err(|e| e.to_string())?;
        Ok(bytes.into_inner())
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    /// All pixels, row-major from the top-left.
    pub fn pixels(&self) -> &[[u8; 3]] {
        &self.pixels
    }

    /// Where pixel `(x, y)` is stored, or `None` outside the canvas. Takes `i64` so that
    /// offsets added to any `i32` position cannot overflow.
    fn index(&self, x: i64, y: i64) -> Option<usize> {
        let inside = (0..self.width as i64).contains(&x) && (0..self.height as i64).contains(&y);
        inside.then(|| y as usize * self.width as usize + x as usize)
    }

    /// The color of pixel `(x, y)`, or `None` outside the canvas.
    pub fn get(&self, x: i32, y: i32) -> Option<[u8; 3]> {
        self.index(x as i64, y as i64).map(|i| self.pixels[i])
    }

    /// Paints pixel `(x, y)`; nothing happens outside the canvas.
    pub fn set(&mut self, x: i32, y: i32, color: [u8; 3]) {
        if let Some(i) = self.index(x as i64, y as i64) {
            self.pixels[i] = color;
        }
    }

    /// Mixes `color` into pixel `(x, y)` by `coverage` in [0, 1], the fraction of the
    /// pixel a shape covers (in sRGB values, which is close enough for thin strokes).
    fn blend(&mut self, x: i64, y: i64, color: [u8; 3], coverage: f32) {
        if let Some(i) = self.index(x, y) {
            let old = self.pixels[i];
            self.pixels[i] =
                std::array::from_fn(|c| (old[c] as f32 + (color[c] as f32 - old[c] as f32) * coverage).round() as u8);
        }
    }

    /// Fills the `w` x `h` rectangle whose top-left pixel is `(x, y)`, clipped to the canvas.
    pub fn fill_rect(&mut self, x: i32, y: i32, w: u32, h: u32, color: [u8; 3]) {
        self.fill_rect_wide(x as i64, y as i64, w as i64, h as i64, color);
    }

    fn fill_rect_wide(&mut self, x: i64, y: i64, w: i64, h: i64, color: [u8; 3]) {
        let (x0, x1) = (x.max(0), (x + w).min(self.width as i64));
        let (y0, y1) = (y.max(0), (y + h).min(self.height as i64));
        if x0 >= x1 {
            return;
        }
        for row in y0..y1 {
            let start = row as usize * self.width as usize;
            self.pixels[start + x0 as usize..start + x1 as usize].fill(color);
        }
    }

    /// Draws a 1-px frame on the outermost pixels of the `w` x `h` rectangle at `(x, y)`.
    pub fn stroke_rect(&mut self, x: i32, y: i32, w: u32, h: u32, color: [u8; 3]) {
        if w == 0 || h == 0 {
            return;
        }
        let (x, y, w, h) = (x as i64, y as i64, w as i64, h as i64);
        self.fill_rect_wide(x, y, w, 1, color);
        self.fill_rect_wide(x, y + h - 1, w, 1, color);
        self.fill_rect_wide(x, y, 1, h, color);
        self.fill_rect_wide(x + w - 1, y, 1, h, color);
    }

    /// Draws an anti-aliased line 1 px wide from `(x0, y0)` to `(x1, y1)`.
    pub fn draw_line(&mut self, x0: f32, y0: f32, x1: f32, y1: f32, color: [u8; 3]) {
        self.draw_thick_line(x0, y0, x1, y1, 1.0, color);
    }

    /// Draws an anti-aliased line `width` px wide with round ends from `(x0, y0)` to
    /// `(x1, y1)`. Non-finite input or a width that is not positive draws nothing.
    pub fn draw_thick_line(&mut self, x0: f32, y0: f32, x1: f32, y1: f32, width: f32, color: [u8; 3]) {
        if ![x0, y0, x1, y1, width].iter().all(|v| v.is_finite()) || width <= 0.0 {
            return;
        }
        let (dx, dy) = (x1 - x0, y1 - y0);
        if dx == 0.0 && dy == 0.0 {
            return self.draw_disc(x0, y0, width * 0.5, color);
        }
        // A pixel is fully covered up to half the width from the segment, then fades out
        // over one more pixel.
        let reach = width * 0.5 + 0.5;
        // Walk the major axis; on the minor axis visit only the window the slanted band
        // (and the round end) can reach.
        let steep = dy.abs() > dx.abs();
        let (a0, b0, da, db, a_size, b_size) =
            if steep { (y0, x0, dy, dx, self.height, self.width) } else { (x0, y0, dx, dy, self.width, self.height) };
        let half_window = reach * dx.hypot(dy) / da.abs() + 1.0;
        let a_lo = (a0.min(a0 + da) - reach).floor().max(0.0);
        let a_hi = (a0.max(a0 + da) + reach).ceil().min(a_size as f32 - 1.0);
        if a_lo > a_hi {
            return;
        }
        for a in a_lo as i64..=a_hi as i64 {
            let b_center = b0 + ((a as f32 - a0) / da).clamp(0.0, 1.0) * db;
            let b_lo = (b_center - half_window).floor().max(0.0);
            let b_hi = (b_center + half_window).ceil().min(b_size as f32 - 1.0);
            if b_lo > b_hi {
                continue;
            }
            for b in b_lo as i64..=b_hi as i64 {
                let (px, py) = if steep { (b, a) } else { (a, b) };
                let coverage = (reach - distance_to_segment(px as f32, py as f32, x0, y0, x1, y1)).clamp(0.0, 1.0);
                if coverage > 0.0 {
                    self.blend(px, py, color, coverage);
                }
            }
        }
    }

    /// Draws an anti-aliased filled disc of `radius` px centered on `(cx, cy)`.
    /// Non-finite input or a negative radius draws nothing.
    pub fn draw_disc(&mut self, cx: f32, cy: f32, radius: f32, color: [u8; 3]) {
        if ![cx, cy, radius].iter().all(|v| v.is_finite()) || radius < 0.0 {
            return;
        }
        let reach = radius + 0.5;
        let x_lo = (cx - reach).floor().max(0.0);
        let x_hi = (cx + reach).ceil().min(self.width as f32 - 1.0);
        let y_lo = (cy - reach).floor().max(0.0);
        let y_hi = (cy + reach).ceil().min(self.height as f32 - 1.0);
        if x_lo > x_hi || y_lo > y_hi {
            return;
        }
        for y in y_lo as i64..=y_hi as i64 {
            for x in x_lo as i64..=x_hi as i64 {
                let coverage = (reach - (x as f32 - cx).hypot(y as f32 - cy)).clamp(0.0, 1.0);
                if coverage > 0.0 {
                    self.blend(x, y, color, coverage);
                }
            }
        }
    }

    /// Draws one line of `text` with its top-left corner at `(x, y)`, each font pixel a
    /// `scale` x `scale` square. Only pixels inside the box of [`text_width`] by
    /// [`text_height`] change. Characters outside printable ASCII show as `?`.
    pub fn draw_text(&mut self, x: i32, y: i32, text: &str, scale: u32, color: [u8; 3]) {
        let s = scale as i64;
        for (i, c) in text.chars().enumerate() {
            let left = x as i64 + i as i64 * ADVANCE as i64 * s;
            if left >= self.width as i64 {
                break;
            }
            for (row, bits) in glyph(c).iter().enumerate() {
                for col in 0..GLYPH_WIDTH {
                    if bits >> (GLYPH_WIDTH - 1 - col) & 1 == 1 {
                        self.fill_rect_wide(left + col as i64 * s, y as i64 + row as i64 * s, s, s, color);
                    }
                }
            }
        }
    }

    /// Draws `text` with its inked part centered on `center_x`, top at `y`.
    pub fn draw_text_centered(&mut self, center_x: i32, y: i32, text: &str, scale: u32, color: [u8; 3]) {
        self.draw_text(center_x - (ink_width(text, scale) / 2) as i32, y, text, scale, color);
    }

    /// Draws `text` over a 1-px outline of `halo`, so it stays readable across gridlines
    /// and curves.
    fn draw_text_halo(&mut self, x: i32, y: i32, text: &str, scale: u32, color: [u8; 3], halo: [u8; 3]) {
        for (dx, dy) in [(-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)] {
            self.draw_text(x + dx, y + dy, text, scale, halo);
        }
        self.draw_text(x, y, text, scale, color);
    }

    /// Copies `source` so that its top-left pixel lands on `(x, y)`; the parts that fall
    /// outside this canvas are dropped.
    pub fn blit(&mut self, x: i32, y: i32, source: &Canvas) {
        let (x, y) = (x as i64, y as i64);
        let x0 = x.max(0);
        let x1 = (x + source.width as i64).min(self.width as i64);
        if x0 >= x1 {
            return;
        }
        for src_row in 0..source.height as i64 {
            let Some(dst) = self.index(x0, y + src_row) else { continue };
            let src = src_row as usize * source.width as usize + (x0 - x) as usize;
            let n = (x1 - x0) as usize;
            self.pixels[dst..dst + n].copy_from_slice(&source.pixels[src..src + n]);
        }
    }
}

/// Distance from `(px, py)` to the segment from `(x0, y0)` to `(x1, y1)`.
fn distance_to_segment(px: f32, py: f32, x0: f32, y0: f32, x1: f32, y1: f32) -> f32 {
    let (dx, dy) = (x1 - x0, y1 - y0);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 { (((px - x0) * dx + (py - y0) * dy) / len2).clamp(0.0, 1.0) } else { 0.0 };
    (px - (x0 + t * dx)).hypot(py - (y0 + t * dy))
}

const WHITE: [u8; 3] = [255, 255, 255];
/// Text, frames and tick marks.
const INK: [u8; 3] = [40, 40, 40];
/// Decade gridlines.
const GRID: [u8; 3] = [215, 215, 215];
/// Gridlines between decades, at 2..9 times a power of ten.
const MINOR_GRID: [u8; 3] = [238, 238, 238];

/// The false-color ramp for a difference scaled to `t` in [0, 1]: black, red, yellow,
/// white, each channel rising linearly over its own third (`r = 3t`, `g = 3t - 1`,
/// `b = 3t - 2`, clamped to [0, 1], times 255 truncated). Brightness rises monotonically,
/// so the order survives printing in gray. Values outside [0, 1] clamp; NaN is black.
pub fn heat_color(t: f32) -> [u8; 3] {
    let channel = |offset: f32| ((3.0 * t - offset).clamp(0.0, 1.0) * 255.0) as u8;
    [channel(0.0), channel(1.0), channel(2.0)]
}

/// The false-color image of `values` (`width * height`, row by row): [`heat_color`] of
/// `value / scale`, so 0 is black and `scale` and above white.
pub fn heat_map(values: &[f32], width: u32, height: u32, scale: f64) -> Canvas {
    let mut data = Vec::with_capacity(values.len() * 3);
    for &v in values {
        let t = if scale > 0.0 { (v as f64 / scale) as f32 } else { 0.0 };
        data.extend(heat_color(t));
    }
    Canvas::from_rgb8(width, height, &data).expect("one value a pixel")
}

/// The text scale [`legend_bar`] uses for a bar `h` px tall: 1 below 24 px, 2 below 36 px,
/// then 3, so labels grow with the bar.
fn legend_text_scale(h: u32) -> u32 {
    (h / 12).clamp(1, 3)
}

/// Length of the legend bar's tick marks at text scale `s`.
fn legend_tick_length(s: u32) -> u32 {
    3 * s
}

/// The pixels [`legend_bar`] covers for a `w` x `h` bar with caption `label`: at least the
/// bar's width (more when the caption is wider), and the bar, ticks, tick labels and caption
/// stacked in height.
pub fn legend_bar_size(w: u32, h: u32, label: &str) -> (u32, u32) {
    let s = legend_text_scale(h);
    let caption = if label.is_empty() { 0 } else { 2 * s + text_height(s) };
    (w.max(ink_width(label, s)), h + legend_tick_length(s) + 2 * s + text_height(s) + caption)
}

/// Draws a false-color legend at `(x, y)`: a `w` x `h` bar running [`heat_color`] from 0 at
/// the left to 1 at the right inside a 1-px frame, 5 tick marks under it with the values
/// 0, 1/4, ..., 1 times `max_value` (see [`format_tick`]), and `label` as a caption under
/// the tick labels, left-aligned with the bar. The text scale follows `h` (1 for bars
/// under 24 px); [`legend_bar_size`] says how much room everything takes. Tick labels are
/// centered on their ticks but kept within the bar's width so the figure edge can't cut them.
pub fn legend_bar(canvas: &mut Canvas, x: i32, y: i32, w: u32, h: u32, max_value: f64, label: &str) {
    let s = legend_text_scale(h);
    // The ramp inside the frame.
    canvas.stroke_rect(x, y, w, h, INK);
    let inner_w = w.saturating_sub(2);
    for i in 0..inner_w {
        let t = if inner_w > 1 { i as f32 / (inner_w - 1) as f32 } else { 0.0 };
        canvas.fill_rect(x + 1 + i as i32, y + 1, 1, h.saturating_sub(2), heat_color(t));
    }
    // Ticks under the ramp's 0, 1/4, ..., 1 columns, each with its value.
    let tick_len = legend_tick_length(s);
    let label_y = y + (h + tick_len + 2 * s) as i32;
    for k in 0..=4 {
        let tick_x = x + 1 + (k as f32 / 4.0 * inner_w.saturating_sub(1) as f32).round() as i32;
        canvas.fill_rect(tick_x, y + h as i32, 1, tick_len, INK);
        let text = format_tick(max_value * k as f64 / 4.0);
        let ink = ink_width(&text, s) as i32;
        let left = (tick_x - ink / 2).min(x + w as i32 - ink).max(x);
        canvas.draw_text(left, label_y, &text, s, INK);
    }
    canvas.draw_text(x, label_y + (text_height(s) + 2 * s) as i32, label, s, INK);
}

/// A short label for an axis or legend value, at most about 6 characters: plain decimals
/// with 3 significant digits from 0.01 to below 1e5 (`0.25`, `1234`, `0.01`, `10`), and
/// exponent notation with at most 2 significant digits outside that (`1e-4`, `2.5e-3`,
/// `1e6`). Zero is `0`; negative values get a leading `-`.
pub fn format_tick(v: f64) -> String {
    if v.is_nan() {
        return "NaN".into();
    }
    if v.is_infinite() {
        return if v > 0.0 { "inf".into() } else { "-inf".into() };
    }
    if v == 0.0 {
        return "0".into();
    }
    if v < 0.0 {
        return format!("-{}", format_tick(-v));
    }
    // Decide on the value rounded to 3 significant digits, so 0.009999999 (a computed 1e-2)
    // lands on the decimal side like 0.01; whole numbers keep all their digits.
    let rounded: f64 = format!("{v:.2e}").parse().unwrap_or(v);
    if rounded >= 0.01 && v < 99999.5 {
        let decimals = (2 - rounded.log10().floor() as i32).max(0) as usize;
        let text = format!("{v:.decimals$}");
        if text.contains('.') { text.trim_end_matches('0').trim_end_matches('.').to_string() } else { text }
    } else {
        let text = format!("{v:.1e}");
        match text.split_once('e') {
            Some((mantissa, exponent)) => {
                format!("{}e{exponent}", mantissa.trim_end_matches('0').trim_end_matches('.'))
            }
            None => text,
        }
    }
}

/// Color `i` of a cycle of 8 that stay distinct from each other and readable as thin lines
/// and text on white (all dark enough for contrast; none is the gray of the grid).
pub fn palette(i: usize) -> [u8; 3] {
    const COLORS: [[u8; 3]; 8] = [
        [31, 90, 180],  // blue
        [214, 90, 10],  // orange
        [30, 140, 60],  // green
        [190, 30, 60],  // crimson
        [120, 60, 170], // purple
        [0, 135, 145],  // teal
        [140, 90, 40],  // brown
        [90, 90, 90],   // dark gray
    ];
    COLORS[i % COLORS.len()]
}

/// One curve of a [`LogLogPlot`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Series {
    /// Shown in the legend.
    pub name: String,
    pub color: [u8; 3],
    /// `(x, y, label)` in drawing order; the label is written beside the point (empty for
    /// none). Points with a non-positive or non-finite coordinate are skipped and break
    /// the line.
    pub points: Vec<(f64, f64, String)>,
}

/// A plot on log10 axes, for quantities like error against render time that span decades.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LogLogPlot {
    pub title: String,
    pub x_label: String,
    /// Written horizontally above the y axis.
    pub y_label: String,
    pub series: Vec<Series>,
}

/// Whole decades `10^lo ..= 10^hi` covering some values, `lo < hi`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Decades {
    lo: i32,
    hi: i32,
}

impl Decades {
    /// The smallest whole-decade span holding values with these finite `log10`s; values on
    /// a single decade get one decade either side, so they sit mid-axis; no values give 1..10.
    fn around(logs: impl Iterator<Item = f64>) -> Self {
        let (min, max) = logs.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
        if min > max {
            return Self { lo: 0, hi: 1 };
        }
        // log10 of a positive finite f64 lies within about -324..309, so this fits in i32.
        let (lo, hi) = (min.floor() as i32, max.ceil() as i32);
        if lo == hi { Self { lo: lo - 1, hi: hi + 1 } } else { Self { lo, hi } }
    }

    /// Where `v` falls along the span, 0 at `10^lo` and 1 at `10^hi`.
    fn fraction(self, log_v: f64) -> f64 {
        (log_v - self.lo as f64) / (self.hi - self.lo) as f64
    }
}

/// A pixel rectangle, for keeping labels off markers and each other.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Rect {
    x: i32,
    y: i32,
    w: i32,
    h: i32,
}

impl Rect {
    fn overlap(self, other: Rect) -> i64 {
        let w = (self.x + self.w).min(other.x + other.w) - self.x.max(other.x);
        let h = (self.y + self.h).min(other.y + other.h) - self.y.max(other.y);
        if w > 0 && h > 0 { w as i64 * h as i64 } else { 0 }
    }

    fn contains(self, inner: Rect) -> bool {
        inner.x >= self.x
            && inner.y >= self.y
            && inner.x + inner.w <= self.x + self.w
            && inner.y + inner.h <= self.y + self.h
    }
}

/// Where a [`LogLogPlot`] goes on its canvas: the framed data area and the mapping from
/// data to pixels. Kept apart from drawing so tests can check that no point lands on the frame.
#[derive(Clone, Copy, Debug)]
struct PlotArea {
    /// The frame, in pixels.
    frame: Rect,
    x_decades: Decades,
    y_decades: Decades,
    /// Gap between the frame and the outermost decades, so points there stay clear of it.
    pad_x: f64,
    pad_y: f64,
}

impl PlotArea {
    fn new(frame: Rect, x_decades: Decades, y_decades: Decades, marker_radius: f64) -> Self {
        let pad = |size: i32| (size as f64 / 25.0).max(marker_radius + 4.0).min(size as f64 / 4.0);
        Self { frame, x_decades, y_decades, pad_x: pad(frame.w), pad_y: pad(frame.h) }
    }

    /// The pixel of `log10 x` on the x axis.
    fn x_pixel(&self, log_x: f64) -> f64 {
        let span = self.frame.w as f64 - 1.0 - 2.0 * self.pad_x;
        self.frame.x as f64 + self.pad_x + self.x_decades.fraction(log_x) * span
    }

    /// The pixel of `log10 y` on the y axis (up is larger).
    fn y_pixel(&self, log_y: f64) -> f64 {
        let span = self.frame.h as f64 - 1.0 - 2.0 * self.pad_y;
        (self.frame.y + self.frame.h - 1) as f64 - self.pad_y - self.y_decades.fraction(log_y) * span
    }

    /// Labels every `step`-th decade (on multiples of `step`, so `1` stays labelled) with
    /// the smallest step whose labels keep `min_gap` px apart.
    fn label_step(decades: Decades, span_px: f64, min_gap: f64) -> i32 {
        let n = (decades.hi - decades.lo) as f64;
        let per_decade = span_px / n;
        if per_decade <= 0.0 { decades.hi - decades.lo } else { ((min_gap / per_decade).ceil() as i32).max(1) }
    }
}

/// A point's `(log10 x, log10 y)`, or `None` when it can't go on log axes (a coordinate that
/// is zero, negative or not finite).
fn log_point(x: f64, y: f64) -> Option<(f64, f64)> {
    (x.is_finite() && y.is_finite() && x > 0.0 && y > 0.0).then(|| (x.log10(), y.log10()))
}

/// A line of text placed in pixels: the top-left corner of its bitmap box (see
/// [`Canvas::draw_text`]), its scale and color.
#[derive(Clone, Debug, PartialEq)]
struct PlacedText {
    x: i32,
    y: i32,
    text: String,
    scale: u32,
    color: [u8; 3],
}

impl PlacedText {
    /// `text` with its inked part centered on `center_x`, as [`Canvas::draw_text_centered`] puts it.
    fn centered(center_x: i32, y: i32, text: &str, scale: u32, color: [u8; 3]) -> Self {
        Self { x: center_x - (ink_width(text, scale) / 2) as i32, y, text: text.into(), scale, color }
    }
}

/// A run of a series' line through consecutive plottable points, at least two of them, in
/// pixels (centers, as [`Canvas::draw_thick_line`] takes them).
#[derive(Clone, Debug, PartialEq)]
struct Curve {
    color: [u8; 3],
    points: Vec<(f32, f32)>,
}

/// A point's marker: a disc of the series color on a slightly larger white one.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Marker {
    x: f32,
    y: f32,
    color: [u8; 3],
}

/// One legend row: a sample of the series' line from `line_x.0` to `line_x.1` at `line_y`,
/// its marker on the sample's middle and its name.
#[derive(Clone, Debug, PartialEq)]
struct LegendEntry {
    color: [u8; 3],
    line_x: (f32, f32),
    line_y: f32,
    marker_x: f32,
    name: PlacedText,
}

/// The legend box (white, framed) and its rows.
#[derive(Clone, Debug, PartialEq)]
struct Legend {
    rect: Rect,
    entries: Vec<LegendEntry>,
}

/// Everything inside and around the frame of a [`LogLogPlot`], in drawing order within each
/// field; fields are drawn in declaration order.
#[derive(Clone, Debug, PartialEq)]
struct PlotBody {
    /// Gridlines (minor ones before the decade over them) and their tick marks, as filled
    /// pixel rectangles with their colors.
    grid: Vec<(Rect, [u8; 3])>,
    /// The frame, drawn as a 1-px outline on its outermost pixels.
    frame: Rect,
    /// Decade labels, axis titles and "no data".
    texts: Vec<PlacedText>,
    /// Width of series lines, in pixels.
    line_width: f32,
    curves: Vec<Curve>,
    /// Radius of the colored marker disc, in pixels; the white disc under it is 1 px larger.
    marker_radius: f32,
    markers: Vec<Marker>,
    /// Point labels, in the series color over a white halo.
    point_labels: Vec<PlacedText>,
    legend: Option<Legend>,
}

/// Where every part of a [`LogLogPlot`] goes on a canvas of a given size, computed once for
/// both [`LogLogPlot::draw`] and [`LogLogPlot::to_svg`] so the raster and the vector figure agree.
#[derive(Clone, Debug, PartialEq)]
struct PlotLayout {
    title: Option<PlacedText>,
    /// `None` when the canvas is too small for a frame; only the title is drawn then.
    body: Option<PlotBody>,
}

impl LogLogPlot {
    /// Draws the plot on a white `width` x `height` canvas: title, the y title above the
    /// axis, framed log10 axes over whole decades around the data with decade gridlines,
    /// ticks and labels (fainter lines at 2..9 when decades are wide enough), each series
    /// as markers joined in order with its point labels beside them, a legend at the right
    /// and the x title below. Text is drawn at scale 1 below 1280 x 960, larger on bigger canvases.
    /// Points that can't go on a log axis are skipped; with none at all the axes span
    /// 1..10 and say "no data". Never panics, whatever the size or the data.
    pub fn draw(&self, width: u32, height: u32) -> Canvas {
        let layout = self.layout(width, height);
        let mut canvas = Canvas::new(width, height, WHITE);
        let text = |canvas: &mut Canvas, t: &PlacedText| canvas.draw_text(t.x, t.y, &t.text, t.scale, t.color);
        if let Some(title) = &layout.title {
            text(&mut canvas, title);
        }
        let Some(body) = &layout.body else { return canvas };
        for &(r, color) in &body.grid {
            canvas.fill_rect(r.x, r.y, r.w as u32, r.h as u32, color);
        }
        let frame = body.frame;
        canvas.stroke_rect(frame.x, frame.y, frame.w as u32, frame.h as u32, INK);
        for t in &body.texts {
            text(&mut canvas, t);
        }
        for curve in &body.curves {
            for pair in curve.points.windows(2) {
                let ((x0, y0), (x1, y1)) = (pair[0], pair[1]);
                canvas.draw_thick_line(x0, y0, x1, y1, body.line_width, curve.color);
            }
        }
        for m in &body.markers {
            canvas.draw_disc(m.x, m.y, body.marker_radius + 1.0, WHITE);
            canvas.draw_disc(m.x, m.y, body.marker_radius, m.color);
        }
        for t in &body.point_labels {
            canvas.draw_text_halo(t.x, t.y, &t.text, t.scale, t.color, WHITE);
        }
        if let Some(legend) = &body.legend {
            let r = legend.rect;
            canvas.fill_rect(r.x, r.y, r.w as u32, r.h as u32, WHITE);
            canvas.stroke_rect(r.x, r.y, r.w as u32, r.h as u32, INK);
            for entry in &legend.entries {
                let ((x0, x1), y) = (entry.line_x, entry.line_y);
                canvas.draw_thick_line(x0, y, x1, y, body.line_width, entry.color);
                canvas.draw_disc(entry.marker_x, y, body.marker_radius, entry.color);
                text(&mut canvas, &entry.name);
            }
        }
        canvas
    }

    /// The plot of [`draw`](Self::draw) as a standalone SVG 1.1 document `width` x `height`
    /// px, with the same layout: every position comes from the same computation, so lines,
    /// markers, gridlines and frames land where `draw` puts them. Text is live
    /// `font-family="monospace"` text sized so that a character advances about as far as
    /// the bitmap font's 6-px cell (10 px per text scale, for the usual 0.6 em advance),
    /// with the bitmap's baseline; `&`, `<`, `>` and quotes are escaped, control characters
    /// become `?`. Numbers carry at most 2 decimals. Never panics, whatever the size or the data.
    pub fn to_svg(&self, width: u32, height: u32) -> String {
        let layout = self.layout(width, height);
        let mut svg = String::new();
        svg.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
        svg.push_str(&format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"{width}\" height=\"{height}\" \
             viewBox=\"0 0 {width} {height}\" font-family=\"monospace\" xml:space=\"preserve\">\n"
        ));
        svg.push_str(&svg_rect(Rect { x: 0, y: 0, w: width as i32, h: height as i32 }, WHITE));
        if let Some(title) = &layout.title {
            svg.push_str(&svg_text(title, None));
        }
        if let Some(body) = &layout.body {
            for &(r, color) in &body.grid {
                svg.push_str(&svg_rect(r, color));
            }
            svg.push_str(&svg_outline(body.frame, None));
            for t in &body.texts {
                svg.push_str(&svg_text(t, None));
            }
            for curve in &body.curves {
                let points: Vec<String> =
                    curve.points.iter().map(|&(x, y)| format!("{},{}", svg_center(x), svg_center(y))).collect();
                svg.push_str(&format!(
                    "<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" \
                     stroke-linecap=\"round\" stroke-linejoin=\"round\"/>\n",
                    points.join(" "),
                    svg_color(curve.color),
                    svg_number(body.line_width as f64),
                ));
            }
            for m in &body.markers {
                svg.push_str(&svg_disc(m.x, m.y, body.marker_radius + 1.0, WHITE));
                svg.push_str(&svg_disc(m.x, m.y, body.marker_radius, m.color));
            }
            for t in &body.point_labels {
                svg.push_str(&svg_text(t, Some(WHITE)));
            }
            if let Some(legend) = &body.legend {
                svg.push_str(&svg_outline(legend.rect, Some(WHITE)));
                for entry in &legend.entries {
                    let ((x0, x1), y) = (entry.line_x, entry.line_y);
                    svg.push_str(&format!(
                        "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{}\" stroke-width=\"{}\" \
                         stroke-linecap=\"round\"/>\n",
                        svg_center(x0),
                        svg_center(y),
                        svg_center(x1),
                        svg_center(y),
                        svg_color(entry.color),
                        svg_number(body.line_width as f64),
                    ));
                    svg.push_str(&svg_disc(entry.marker_x, y, body.marker_radius, entry.color));
                    svg.push_str(&svg_text(&entry.name, None));
                }
            }
        }
        svg.push_str("</svg>\n");
        svg
    }

    /// Places every part of the plot on a `width` x `height` canvas; see [`Self::draw`].
    fn layout(&self, width: u32, height: u32) -> PlotLayout {
        let s = (width / 640).min(height / 480).max(1);
        let (si, th, cap) = (s as i32, text_height(s) as i32, CAP_HEIGHT as i32 * s as i32);
        let (gap, tick) = (4 * si, 4 * si);
        let marker_radius = 3.5 * s as f32;

        // Step: decades around the valid points.
        let valid: Vec<(f64, f64)> =
            self.series.iter().flat_map(|series| series.points.iter().filter_map(|p| log_point(p.0, p.1))).collect();
        let x_decades = Decades::around(valid.iter().map(|p| p.0));
        let y_decades = Decades::around(valid.iter().map(|p| p.1));
        let decade_label = |e: i32| format_tick(10f64.powi(e));

        // Step: margins from the text they hold; the legend sits right of the frame.
        let mut top = gap;
        if !self.title.is_empty() {
            top += text_height(s + 1) as i32 + gap;
        }
        let y_title_y = top;
        if !self.y_label.is_empty() {
            top += th + gap;
        }
        top += cap / 2 + si;
        let y_label_w = (y_decades.lo..=y_decades.hi).map(|e| ink_width(&decade_label(e), s)).max().unwrap_or(0);
        let left = gap + y_label_w as i32 + gap + tick;
        let (sample_w, legend_pad, entry_h) = (22 * si, 2 * gap, th + gap);
        let legend_w = match self.series.iter().map(|series| ink_width(&series.name, s)).max() {
            Some(name_w) => (3 * legend_pad + sample_w + name_w as i32).min(width as i32 / 3),
            None => 0,
        };
        let right = if legend_w > 0 { 3 * gap + legend_w } else { 2 * gap + ink_width("10000", s) as i32 / 2 };
        let mut bottom = tick + gap + th + gap;
        if !self.x_label.is_empty() {
            bottom += th + gap;
        }
        let frame = Rect { x: left, y: top, w: width as i32 - left - right, h: height as i32 - top - bottom };
        let title = (!self.title.is_empty()).then(|| {
            let center = if frame.w > 0 { frame.x + frame.w / 2 } else { width as i32 / 2 };
            PlacedText::centered(center, gap, &self.title, s + 1, INK)
        });
        if frame.w < 16 || frame.h < 16 {
            return PlotLayout { title, body: None };
        }
        let area = PlotArea::new(frame, x_decades, y_decades, marker_radius as f64);
        let frame_bottom = frame.y + frame.h - 1;

        // Step: gridlines, minor ones first so decades draw over them.
        let mut grid = Vec::new();
        for (decades, vertical) in [(x_decades, true), (y_decades, false)] {
            let decade_px = if vertical {
                area.x_pixel(decades.lo as f64 + 1.0) - area.x_pixel(decades.lo as f64)
            } else {
                area.y_pixel(decades.lo as f64) - area.y_pixel(decades.lo as f64 + 1.0)
            };
            for e in decades.lo..=decades.hi {
                let minors: &[f64] =
                    if decade_px >= 40.0 && e < decades.hi { &[2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0] } else { &[] };
                for (m, color) in minors.iter().map(|&m| (m.log10(), MINOR_GRID)).chain([(0.0, GRID)]) {
                    let at = e as f64 + m;
                    let len = if m == 0.0 { tick } else { tick / 2 };
                    if vertical {
                        let px = area.x_pixel(at).round() as i32;
                        grid.push((Rect { x: px, y: frame.y, w: 1, h: frame.h }, color));
                        grid.push((Rect { x: px, y: frame_bottom + 1, w: 1, h: len }, INK));
                    } else {
                        let py = area.y_pixel(at).round() as i32;
                        grid.push((Rect { x: frame.x, y: py, w: frame.w, h: 1 }, color));
                        grid.push((Rect { x: frame.x - len, y: py, w: len, h: 1 }, INK));
                    }
                }
            }
        }

        // Step: decade labels, thinned out when they would crowd.
        let mut texts = Vec::new();
        let x_span = area.x_pixel(x_decades.hi as f64) - area.x_pixel(x_decades.lo as f64);
        let x_label_w = (x_decades.lo..=x_decades.hi).map(|e| ink_width(&decade_label(e), s)).max().unwrap_or(0);
        let x_step = PlotArea::label_step(x_decades, x_span, (x_label_w as i32 + 3 * gap) as f64);
        for e in (x_decades.lo..=x_decades.hi).filter(|e| e.rem_euclid(x_step) == 0) {
            let px = area.x_pixel(e as f64).round() as i32;
            texts.push(PlacedText::centered(px, frame_bottom + tick + gap, &decade_label(e), s, INK));
        }
        let y_span = area.y_pixel(y_decades.lo as f64) - area.y_pixel(y_decades.hi as f64);
        let y_step = PlotArea::label_step(y_decades, y_span, (th + gap) as f64);
        for e in (y_decades.lo..=y_decades.hi).filter(|e| e.rem_euclid(y_step) == 0) {
            let text = decade_label(e);
            let py = area.y_pixel(e as f64).round() as i32;
            let x = frame.x - tick - gap - ink_width(&text, s) as i32;
            texts.push(PlacedText { x, y: py - cap / 2, text, scale: s, color: INK });
        }

        // Step: axis titles.
        if !self.y_label.is_empty() {
            texts.push(PlacedText { x: frame.x, y: y_title_y, text: self.y_label.clone(), scale: s, color: INK });
        }
        if !self.x_label.is_empty() {
            let y = frame_bottom + tick + gap + th + gap;
            texts.push(PlacedText::centered(frame.x + frame.w / 2, y, &self.x_label, s, INK));
        }
        if valid.is_empty() {
            let y = frame.y + frame.h / 2 - cap / 2;
            texts.push(PlacedText::centered(frame.x + frame.w / 2, y, "no data", s, INK));
        }

        // Step: the series, lines under markers, markers under labels; each line breaks
        // at points that can't be plotted.
        let pixel = |x: f64, y: f64| log_point(x, y).map(|(lx, ly)| (area.x_pixel(lx) as f32, area.y_pixel(ly) as f32));
        let mut curves = Vec::new();
        for series in &self.series {
            let mut run = Vec::new();
            for at in series.points.iter().map(|p| pixel(p.0, p.1)).chain([None]) {
                match at {
                    Some(at) => run.push(at),
                    None if run.len() >= 2 => {
                        curves.push(Curve { color: series.color, points: std::mem::take(&mut run) })
                    }
                    None => run.clear(),
                }
            }
        }
        let markers: Vec<Marker> = self
            .series
            .iter()
            .flat_map(|series| {
                series.points.iter().filter_map(|p| pixel(p.0, p.1)).map(|(x, y)| Marker { x, y, color: series.color })
            })
            .collect();
        let r = marker_radius.ceil() as i32 + 1;
        let mut taken: Vec<Rect> =
            markers.iter().map(|m| Rect { x: m.x as i32 - r, y: m.y as i32 - r, w: 2 * r + 1, h: 2 * r + 1 }).collect();
        let inside = Rect { x: frame.x + 1, y: frame.y + 1, w: frame.w - 2, h: frame.h - 2 };
        let mut point_labels = Vec::new();
        for series in &self.series {
            for (x, y, text) in &series.points {
                let Some((px, py)) = pixel(*x, *y) else { continue };
                if text.is_empty() {
                    continue;
                }
                let offset = (marker_radius + 1.0).ceil() as i32 + 3 * si;
                let spot = label_spot((px as i32, py as i32), offset, text, s, inside, &taken);
                taken.push(Rect { x: spot.x - 1, y: spot.y - 1, w: spot.w + 2, h: spot.h + 2 });
                point_labels.push(PlacedText {
                    x: spot.x,
                    y: spot.y,
                    text: text.clone(),
                    scale: s,
                    color: series.color,
                });
            }
        }

        // Step: the legend, one row per series with a sample of its line and marker.
        let legend = (legend_w > 0).then(|| {
            let rect = Rect {
                x: frame.x + frame.w + 2 * gap,
                y: frame.y,
                w: legend_w,
                h: 2 * legend_pad - gap + self.series.len() as i32 * entry_h,
            };
            let entries = self
                .series
                .iter()
                .enumerate()
                .map(|(i, series)| {
                    let row_y = rect.y + legend_pad + i as i32 * entry_h;
                    let x0 = (rect.x + legend_pad) as f32;
                    let name_x = rect.x + 2 * legend_pad + sample_w;
                    LegendEntry {
                        color: series.color,
                        line_x: (x0, x0 + sample_w as f32),
                        line_y: (row_y + cap / 2) as f32,
                        marker_x: x0 + sample_w as f32 / 2.0,
                        name: PlacedText { x: name_x, y: row_y, text: series.name.clone(), scale: s, color: INK },
                    }
                })
                .collect();
            Legend { rect, entries }
        });

        let body = PlotBody {
            grid,
            frame,
            texts,
            line_width: 1.5 * s as f32,
            curves,
            marker_radius,
            markers,
            point_labels,
            legend,
        };
        PlotLayout { title, body: Some(body) }
    }
}

/// Font size of SVG text per unit of text scale, in px. Common monospace faces advance
/// 0.6 em per character, so 10 px gives the bitmap font's [`ADVANCE`] of 6 px, and their
/// capitals stand about 0.7 em, near its [`CAP_HEIGHT`] of 7 px.
const SVG_FONT_SIZE: u32 = 10;

/// `v` with at most 2 decimals and no trailing zeros; `-0` is `0` and a non-finite value,
/// which no layout should produce, is `0` too so the document stays valid.
fn svg_number(v: f64) -> String {
    if !v.is_finite() {
        return "0".into();
    }
    let text = format!("{v:.2}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text == "-0" { "0".into() } else { text.into() }
}

/// The SVG coordinate of the pixel center `v`: pixel `i` covers `i..i + 1` in SVG but is
/// centered on `i` on the canvas.
fn svg_center(v: f32) -> String {
    svg_number(v as f64 + 0.5)
}

fn svg_color(c: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// `text` safe inside an SVG element or attribute; control characters, which XML 1.0 can't
/// hold and the bitmap font draws as `?`, become `?`.
fn escape_xml(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c if c.is_control() => out.push('?'),
            c => out.push(c),
        }
    }
    out
}

/// The pixels `r` covers, filled with `color`, as [`Canvas::fill_rect`] fills them.
fn svg_rect(r: Rect, color: [u8; 3]) -> String {
    format!("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\"/>\n", r.x, r.y, r.w, r.h, svg_color(color))
}

/// A 1-px [`INK`] outline on the outermost pixels of `r`, as [`Canvas::stroke_rect`] draws
/// it, over `fill` if any.
fn svg_outline(r: Rect, fill: Option<[u8; 3]>) -> String {
    let fill = fill.map_or("none".into(), svg_color);
    format!(
        "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{fill}\" stroke=\"{}\" stroke-width=\"1\"/>\n",
        svg_number(r.x as f64 + 0.5),
        svg_number(r.y as f64 + 0.5),
        (r.w - 1).max(0),
        (r.h - 1).max(0),
        svg_color(INK),
    )
}

/// A disc of `radius` px centered on the pixel center `(x, y)`.
fn svg_disc(x: f32, y: f32, radius: f32, color: [u8; 3]) -> String {
    format!(
        "<circle cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"{}\"/>\n",
        svg_center(x),
        svg_center(y),
        svg_number(radius as f64),
        svg_color(color)
    )
}

/// `t` as SVG text over the same box as the bitmap's: baseline [`CAP_HEIGHT`] font pixels
/// below the top, and shifted left by half a font pixel because a monospace glyph sits in
/// the middle of its advance while a bitmap glyph leaves its blank column on the right.
/// With `halo`, a 2-px outline of that color is written first, as
/// [`Canvas::draw_text_halo`] does (SVG 1.1 has no `paint-order`).
fn svg_text(t: &PlacedText, halo: Option<[u8; 3]>) -> String {
    let s = t.scale as f64;
    let position = format!(
        "x=\"{}\" y=\"{}\" font-size=\"{}\"",
        svg_number(t.x as f64 - 0.5 * s),
        svg_number(t.y as f64 + CAP_HEIGHT as f64 * s),
        SVG_FONT_SIZE * t.scale,
    );
    let text = escape_xml(&t.text);
    let mut out = String::new();
    if let Some(halo) = halo {
        let halo = svg_color(halo);
        out.push_str(&format!(
            "<text {position} fill=\"{halo}\" stroke=\"{halo}\" stroke-width=\"2\" stroke-linejoin=\"round\">{text}</text>\n"
        ));
    }
    out.push_str(&format!("<text {position} fill=\"{}\">{text}</text>\n", svg_color(t.color)));
    out
}

/// Where to write `text` beside the marker at `center`, `offset` px from it: to the right
/// if that is free, else left, above or below, else wherever overlaps `taken` (markers and
/// earlier labels) least while staying inside `inside`.
fn label_spot(center: (i32, i32), offset: i32, text: &str, s: u32, inside: Rect, taken: &[Rect]) -> Rect {
    let (cx, cy) = center;
    let (w, h) = (ink_width(text, s) as i32, text_height(s) as i32);
    let mid = cy - (CAP_HEIGHT * s) as i32 / 2;
    let candidates = [
        (cx + offset, mid),
        (cx - offset - w, mid),
        (cx + offset / 2, cy - offset - h),
        (cx + offset / 2, cy + offset),
        (cx - offset / 2 - w, cy - offset - h),
        (cx - offset / 2 - w, cy + offset),
    ];
    let cost = |r: Rect| {
        let outside = if inside.contains(r) { 0 } else { 1 << 40 };
        outside + taken.iter().map(|t| t.overlap(r)).sum::<i64>()
    };
    candidates.iter().map(|&(x, y)| Rect { x, y, w, h }).min_by_key(|&r| cost(r)).unwrap_or(Rect {
        x: cx + offset,
        y: mid,
        w,
        h,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const BLACK: [u8; 3] = [0, 0, 0];
    const RED: [u8; 3] = [255, 0, 0];

    #[test]
    fn glyphs_cover_printable_ascii_and_differ() {
        let visible: Vec<char> = (33u8..=126).map(char::from).collect();
        assert_eq!(glyph(' '), &[0; GLYPH_HEIGHT as usize]);
        for &c in &visible {
            let g = glyph(c);
            assert!(g.iter().any(|&row| row != 0), "{c:?} is blank");
            assert!(g.iter().all(|&row| row < 1 << GLYPH_WIDTH), "{c:?} is wider than {GLYPH_WIDTH} columns");
        }
        for (i, &a) in visible.iter().enumerate() {
            for &b in &visible[i + 1..] {
                assert_ne!(glyph(a), glyph(b), "{a:?} and {b:?} look the same");
            }
        }
        assert_eq!(glyph('é'), glyph('?'));
        assert_eq!(glyph('\n'), glyph('?'));
    }

    #[test]
    fn text_size_is_advance_per_character() {
        assert_eq!(text_width("spp 4", 1), 30);
        assert_eq!(text_width("abc", 3), 3 * 6 * 3);
        assert_eq!(text_width("", 2), 0);
        assert_eq!(text_width("é", 2), 12);
        assert_eq!(text_height(2), 18);
        assert_eq!(ink_width("ab", 2), 22);
    }

    #[test]
    fn draw_text_changes_only_its_box() {
        let all: String = (32u8..=126).map(char::from).collect();
        for scale in 1..=3 {
            for chunk in all.as_bytes().chunks(16) {
                let text = std::str::from_utf8(chunk).unwrap();
                let mut canvas = Canvas::new(340, 40, BLACK);
                let (x, y) = (5, 7);
                canvas.draw_text(x, y, text, scale, RED);
                let (w, h) = (text_width(text, scale) as i32, text_height(scale) as i32);
                let mut n_set = 0;
                for py in 0..40 {
                    for px in 0..340 {
                        if canvas.get(px, py) != Some(BLACK) {
                            n_set += 1;
                            assert!((x..x + w).contains(&px) && (y..y + h).contains(&py), "{text:?} at ({px}, {py})");
                        }
                    }
                }
                assert!(n_set > 0);
            }
        }
    }

    #[test]
    fn text_is_clipped_at_every_edge() {
        let mut canvas = Canvas::new(8, 8, BLACK);
        for (x, y) in [(-20, 0), (5, 5), (0, -10), (i32::MAX - 3, i32::MAX - 3), (i32::MIN, i32::MIN)] {
            canvas.draw_text(x, y, "Wg|", 2, RED);
        }
        assert_eq!(canvas.get(6, 6), Some(RED), "the W at (5, 5) starts with a 2x2 block");
    }

    #[test]
    fn heat_color_is_the_three_thirds_ramp() {
        assert_eq!(heat_color(0.0), [0, 0, 0]);
        assert_eq!(heat_color(1.0), [255, 255, 255]);
        // r = 1.5 clamps to 1; g = 0.5 * 255 = 127.5, truncated; b = -0.5 clamps to 0.
        assert_eq!(heat_color(0.5), [255, 127, 0]);
        assert_eq!(heat_color(1.0 / 3.0), [255, 0, 0]);
        assert_eq!(heat_color(2.0 / 3.0), [255, 255, 0]);
        assert_eq!(heat_color(-1.0), [0, 0, 0]);
        assert_eq!(heat_color(7.0), [255, 255, 255]);
        assert_eq!(heat_color(f32::NAN), [0, 0, 0]);
    }

    fn check_tick(v: f64, expected: &str) {
        assert_eq!(format_tick(v), expected, "format_tick({v:e})");
    }

    #[test]
    fn tick_labels_are_short() {
        check_tick(0.0, "0");
        check_tick(-0.0, "0");
        check_tick(0.25, "0.25");
        check_tick(1234.0, "1234");
        check_tick(1e-4, "1e-4");
        check_tick(2.5e-3, "2.5e-3");
        check_tick(1e6, "1e6");
        check_tick(1e-3, "1e-3");
        check_tick(0.01, "0.01");
        check_tick(0.1, "0.1");
        check_tick(1.0, "1");
        check_tick(10.0, "10");
        check_tick(10f64.powi(-2), "0.01");
        check_tick(0.1 * 0.1 * 0.1, "1e-3");
        check_tick(0.8734 / 4.0, "0.218");
        check_tick(12.345, "12.3");
        check_tick(99999.0, "99999");
        check_tick(123456.0, "1.2e5");
        check_tick(0.013, "0.013");
        check_tick(9.96e-3, "1e-2");
        check_tick(-0.5, "-0.5");
        check_tick(f64::NAN, "NaN");
        check_tick(f64::INFINITY, "inf");
        for e in -300..300 {
            let text = format_tick(10f64.powi(e));
            assert!(text.len() <= 6, "{text}");
        }
    }

    #[test]
    fn diagonal_line_covers_the_diagonal() {
        let mut canvas = Canvas::new(10, 10, BLACK);
        canvas.draw_line(0.0, 0.0, 9.0, 9.0, RED);
        for i in 0..10 {
            assert_eq!(canvas.get(i, i), Some(RED), "pixel ({i}, {i})");
        }
        assert_eq!(canvas.get(9, 0), Some(BLACK));
    }

    #[test]
    fn axis_aligned_lines_on_integers_are_crisp() {
        let mut canvas = Canvas::new(12, 12, BLACK);
        canvas.draw_line(2.0, 5.0, 9.0, 5.0, RED);
        canvas.draw_line(3.0, 1.0, 3.0, 3.0, RED);
        for y in 0..12 {
            for x in 0..12 {
                let on = (y == 5 && (2..=9).contains(&x)) || (x == 3 && (1..=3).contains(&y));
                assert_eq!(canvas.get(x, y), Some(if on { RED } else { BLACK }), "pixel ({x}, {y})");
            }
        }
    }

    #[test]
    fn shapes_outside_or_degenerate_do_not_panic() {
        let mut canvas = Canvas::new(6, 4, BLACK);
        canvas.draw_thick_line(-1e30, -5.0, 1e30, 50.0, 3.0, RED);
        canvas.draw_line(f32::NAN, 0.0, 1.0, 1.0, RED);
        canvas.draw_line(100.0, 100.0, 200.0, 100.0, RED);
        canvas.draw_thick_line(2.0, 2.0, 2.0, 2.0, 2.0, RED);
        canvas.draw_disc(-3.0, -3.0, 2.0, RED);
        canvas.draw_disc(3.0, 2.0, f32::INFINITY, RED);
        canvas.fill_rect(i32::MAX, i32::MAX, u32::MAX, u32::MAX, RED);
        canvas.fill_rect(i32::MIN, i32::MIN, u32::MAX, u32::MAX, RED);
        canvas.stroke_rect(-2, -2, 100, 100, RED);
        let mut empty = Canvas::new(0, 0, BLACK);
        empty.draw_line(0.0, 0.0, 5.0, 5.0, RED);
        empty.draw_text(0, 0, "x", 1, RED);
        assert_eq!(canvas.get(2, 2), Some(RED), "a zero-length line is a dot");
    }

    /// A `w` x `h` canvas whose pixel `(x, y)` is `[x, y, 7]`, so copies can be traced.
    fn numbered(w: u32, h: u32) -> Canvas {
        let data: Vec<u8> = (0..h).flat_map(|y| (0..w).flat_map(move |x| [x as u8, y as u8, 7])).collect();
        Canvas::from_rgb8(w, h, &data).unwrap()
    }

    #[test]
    fn blit_copies_exactly_and_clips() {
        let source = numbered(3, 2);
        for (ox, oy) in [(1, 1), (-1, -1), (4, 4), (-3, 0), (0, 5), (2, -1)] {
            let mut canvas = Canvas::new(5, 5, BLACK);
            canvas.blit(ox, oy, &source);
            for y in 0..5 {
                for x in 0..5 {
                    let expected = source.get(x - ox, y - oy).unwrap_or(BLACK);
                    assert_eq!(canvas.get(x, y), Some(expected), "offset ({ox}, {oy}), pixel ({x}, {y})");
                }
            }
        }
    }

    #[test]
    fn rgb8_and_png_round_trip() {
        let canvas = numbered(4, 3);
        assert_eq!(canvas.get(3, 2), Some([3, 2, 7]));
        assert!(Canvas::from_rgb8(4, 3, &[0; 35]).is_err());
        let png = canvas.encode_png().unwrap();
        let decoded = image::load_from_memory(&png).unwrap().to_rgb8();
        assert_eq!(Canvas::from_image(&decoded), canvas);
    }

    #[test]
    fn legend_bar_runs_the_ramp_inside_its_size() {
        let mut canvas = Canvas::new(300, 80, [9, 9, 9]);
        let (x, y, w, h) = (10, 5, 200, 16);
        legend_bar(&mut canvas, x, y, w, h, 0.04, "|recursive - local|");
        assert_eq!(canvas.get(x + 1, y + 8), Some(heat_color(0.0)));
        assert_eq!(canvas.get(x + w as i32 - 2, y + 8), Some(heat_color(1.0)));
        assert_eq!(canvas.get(x, y), Some(INK), "frame");
        let (size_w, size_h) = legend_bar_size(w, h, "|recursive - local|");
        for py in 0..80 {
            for px in 0..300 {
                if canvas.get(px, py) != Some([9, 9, 9]) {
                    assert!(
                        (x..x + size_w as i32).contains(&px) && (y..y + size_h as i32).contains(&py),
                        "({px}, {py})"
                    );
                }
            }
        }
    }

    fn series(points: &[(f64, f64)]) -> Series {
        Series {
            name: "s".into(),
            color: palette(0),
            points: points.iter().map(|&(x, y)| (x, y, "p".into())).collect(),
        }
    }

    fn plot(series: Vec<Series>) -> LogLogPlot {
        LogLogPlot { title: "t".into(), x_label: "x".into(), y_label: "y".into(), series }
    }

    #[test]
    fn plot_survives_odd_data_and_sizes() {
        let cases = [
            vec![],
            vec![series(&[])],
            vec![series(&[(0.0, 1.0), (-1.0, 2.0), (f64::NAN, 1.0), (1.0, f64::INFINITY)])],
            vec![series(&[(3.0, 3.0)])],
            vec![series(&[(10.0, 0.1), (10.0, 0.1)])],
            vec![series(&[(f64::MIN_POSITIVE, 1e-320), (f64::MAX, 1e300)])],
            vec![series(&[(1.0, 1.0), (f64::NAN, 2.0), (2.0, 3.0)]), series(&[(5.0, 5.0)])],
        ];
        for case in cases {
            for (w, h) in [(640, 480), (1, 1), (0, 0), (40, 30), (2000, 100)] {
                let canvas = plot(case.clone()).draw(w, h);
                assert_eq!((canvas.width(), canvas.height()), (w, h));
            }
        }
    }

    #[test]
    fn plot_draws_its_points() {
        let canvas = plot(vec![series(&[(3.0, 3.0)])]).draw(640, 480);
        assert!(canvas.pixels().contains(&palette(0)));
    }

    #[test]
    fn points_keep_clear_of_the_frame() {
        // 0.01 and 10 lie exactly on the outer decades.
        let frame = Rect { x: 50, y: 40, w: 500, h: 400 };
        let (xd, yd) = (Decades::around([-2.0, 1.0].into_iter()), Decades::around([-3.0, -1.0].into_iter()));
        assert_eq!((xd, yd), (Decades { lo: -2, hi: 1 }, Decades { lo: -3, hi: -1 }));
        let area = PlotArea::new(frame, xd, yd, 3.5);
        let (left, right) = (area.x_pixel(-2.0), area.x_pixel(1.0));
        let (low, high) = (area.y_pixel(-3.0), area.y_pixel(-1.0));
        assert!(left - 50.0 > 4.5 && 549.0 - right > 4.5, "{left} {right}");
        assert!(439.0 - low > 4.5 && high - 40.0 > 4.5, "{low} {high}");
        assert_eq!(Decades::around([1.0].into_iter()), Decades { lo: 0, hi: 2 });
        assert_eq!(Decades::around(std::iter::empty()), Decades { lo: 0, hi: 1 });
    }

    /// Plots covering every branch of the layout: labels that crowd, one and two text
    /// scales, thinned decade labels, minor gridlines, no legend, no data, no titles.
    fn layout_cases() -> Vec<(LogLogPlot, u32, u32)> {
        let spp = [1, 4, 16, 64];
        let make = |name: &str, color, t0: f64, e0: f64| Series {
            name: name.into(),
            color,
            points: spp.iter().map(|&n| (t0 * n as f64, e0 / (n as f64).sqrt(), format!("spp {n}"))).collect(),
        };
        let study = LogLogPlot {
            title: "RMSE against render time".into(),
            x_label: "time (s)".into(),
            y_label: "RMSE".into(),
            series: vec![
                make("local (depth 0)", palette(0), 0.01, 0.1),
                make("recursive (depth 5)", palette(1), 0.15, 0.024),
            ],
        };
        let crowded = LogLogPlot {
            series: (0..3)
                .map(|k| Series {
                    name: format!("series {k} <&>"),
                    color: palette(k),
                    points: (0..12)
                        .map(|i| (1.0 + i as f64 * 0.1, 2.0 + k as f64 * 0.05 + i as f64 * 0.01, format!("p{i}")))
                        .collect(),
                })
                .collect(),
            ..study.clone()
        };
        let wide = vec![series(&[(1e-6, 2e5), (1e-2, 1.0), (3e5, 1e-7)]), series(&[(0.0, 1.0), (1e3, f64::NAN)])];
        let untitled = LogLogPlot { series: study.series.clone(), ..LogLogPlot::default() };
        vec![
            (study.clone(), 800, 600),
            (study.clone(), 1280, 960),
            (study, 300, 200),
            (crowded.clone(), 640, 480),
            (crowded, 1920, 1440),
            (plot(vec![series(&[(3.0, 3.0)])]), 440, 220),
            (plot(vec![]), 440, 160),
            (plot(wide), 440, 300),
            (untitled, 500, 400),
        ]
    }

    /// Checks that `svg` is one `<svg>` element, after an optional XML declaration, in
    /// which every element opened is closed in order and text holds no raw `<` or `&`.
    fn check_well_formed(svg: &str) {
        let body = match svg.strip_prefix("<?xml") {
            Some(rest) => rest.split_once("?>").map_or("", |(_, body)| body).trim_start(),
            None => svg,
        };
        assert!(body.starts_with("<svg "), "{}", &body[..body.len().min(40)]);
        let mut open: Vec<&str> = Vec::new();
        let mut rest = body;
        while let Some(start) = rest.find('<') {
            let text = &rest[..start];
            assert!(
                text.split('&')
                    .skip(1)
                    .all(|t| ["amp;", "lt;", "gt;", "quot;", "apos;"].iter().any(|e| t.starts_with(e)))
            );
            let end = rest[start..].find('>').expect("unterminated tag") + start;
            let tag = &rest[start + 1..end];
            assert!(!tag.contains('<'), "<{tag}>");
            if let Some(name) = tag.strip_prefix('/') {
                assert_eq!(open.pop(), Some(name), "</{name}> closes the wrong element");
            } else if !tag.ends_with('/') {
                let name = tag.split_whitespace().next().unwrap_or("");
                assert!(name.chars().all(|c| c.is_ascii_alphanumeric()) && !name.is_empty(), "<{tag}>");
                open.push(name);
            }
            rest = &rest[end + 1..];
            if open.is_empty() {
                break;
            }
        }
        assert!(open.is_empty(), "unclosed {open:?}");
        assert_eq!(rest.trim(), "", "content after </svg>");
        assert_eq!(svg.matches("<text").count(), svg.matches("</text>").count());
        assert_eq!(svg.matches("<svg").count(), 1);
    }

    #[test]
    fn svg_numbers_have_at_most_two_decimals() {
        for (v, expected) in
            [(1.23456, "1.23"), (2.0, "2"), (0.5, "0.5"), (100.1, "100.1"), (-0.001, "0"), (-7.25, "-7.25")]
        {
            assert_eq!(svg_number(v), expected, "svg_number({v})");
        }
        assert_eq!(svg_number(f64::NAN), "0");
        assert_eq!(svg_center(10.0), "10.5");
        assert_eq!(svg_color([31, 90, 180]), "#1f5ab4");
        assert_eq!(escape_xml("a<&>\"'\u{7}é"), "a&lt;&amp;&gt;&quot;&apos;?é");
    }

    #[test]
    fn svg_is_well_formed_and_holds_every_name_and_label() {
        for (plot, w, h) in layout_cases() {
            let svg = plot.to_svg(w, h);
            check_well_formed(&svg);
            assert!(svg.contains(&format!("width=\"{w}\" height=\"{h}\"")));
            assert!(svg.contains("font-family=\"monospace\""));
            for series in &plot.series {
                assert!(svg.contains(&format!(">{}</text>", escape_xml(&series.name))), "{:?}", series.name);
                for (_, _, label) in series.points.iter().filter(|p| log_point(p.0, p.1).is_some()) {
                    assert!(svg.contains(&format!(">{}</text>", escape_xml(label))), "{label:?}");
                }
            }
            for text in [&plot.title, &plot.x_label, &plot.y_label].into_iter().filter(|t| !t.is_empty()) {
                assert!(svg.contains(&format!(">{text}</text>")), "{text:?}");
            }
        }
    }

    #[test]
    fn svg_escapes_markup_in_text() {
        let mut plot = plot(vec![series(&[(1.0, 2.0), (3.0, 4.0)])]);
        plot.series[0].name = "a <&> \"b\"".into();
        plot.series[0].points[1].2 = "x<&>y".into();
        plot.title = "</svg>".into();
        let svg = plot.to_svg(640, 480);
        check_well_formed(&svg);
        assert!(svg.contains(">a &lt;&amp;&gt; &quot;b&quot;</text>"));
        assert!(svg.contains(">x&lt;&amp;&gt;y</text>"));
        assert!(svg.contains(">&lt;/svg&gt;</text>"));
        assert!(!svg.contains("<&>"));
    }

    #[test]
    fn svg_survives_odd_data_and_sizes() {
        let cases = [
            vec![],
            vec![series(&[])],
            vec![series(&[(0.0, 1.0), (-1.0, 2.0), (f64::NAN, 1.0), (1.0, f64::INFINITY)])],
            vec![series(&[(10.0, 0.1), (10.0, 0.1)])],
            vec![series(&[(f64::MIN_POSITIVE, 1e-320), (f64::MAX, 1e300)])],
            vec![series(&[(1.0, 1.0), (f64::NAN, 2.0), (2.0, 3.0)]), series(&[(5.0, 5.0)])],
        ];
        for case in cases {
            for (w, h) in [(640, 480), (1, 1), (0, 0), (40, 30), (2000, 100)] {
                let svg = plot(case.clone()).to_svg(w, h);
                check_well_formed(&svg);
                assert!(!svg.contains("NaN") && !svg.contains("inf"), "{svg}");
            }
        }
        let svg = plot(vec![]).to_svg(640, 480);
        assert!(svg.contains(">no data</text>"));
    }

    #[test]
    fn svg_marker_sits_on_the_drawn_marker() {
        let plot = plot(vec![series(&[(3.0, 3.0)])]);
        let svg = plot.to_svg(640, 480);
        let marker = svg.lines().find(|l| l.starts_with("<circle") && l.contains("#1f5ab4")).unwrap();
        let attribute = |name: &str| -> f32 {
            let value = marker.split(&format!(" {name}=\"")).nth(1).unwrap();
            value[..value.find('"').unwrap()].parse().unwrap()
        };
        // SVG coordinates put pixel centers at +0.5.
        let (x, y) = ((attribute("cx") - 0.5).round() as i32, (attribute("cy") - 0.5).round() as i32);
        assert_eq!(plot.draw(640, 480).get(x, y), Some(palette(0)));
    }

    #[test]
    fn palette_colors_differ() {
        for i in 0..8 {
            for j in i + 1..8 {
                assert_ne!(palette(i), palette(j));
            }
        }
        assert_eq!(palette(8), palette(0));
    }

    /// Not a check: draws every glyph, legend bars and plots into a PNG for looking at,
    /// `whitted-figure-sample.png` in the temporary folder:
    /// `cargo test -p whitted --lib figure::tests::sample_figure -- --ignored`.
    #[test]
    #[ignore = "writes a sample image to look at; checks nothing"]
    fn sample_figure() {
        let path = std::env::temp_dir().join("whitted-figure-sample.png");
        let mut canvas = Canvas::new(1300, 1000, WHITE);
        let all: String = (32u8..=126).map(char::from).collect();
        let mut y = 10;
        for scale in 1..=3u32 {
            for line in all.as_bytes().chunks(if scale == 3 { 48 } else { 95 }) {
                canvas.draw_text(10, y, std::str::from_utf8(line).unwrap(), scale, INK);
                y += (text_height(scale) + 2 * scale) as i32;
            }
        }
        canvas.draw_text(10, y, "RMSE 1.3e-2 at spp 64; |recursive - local|, max over R,G,B (depth 0)", 2, INK);
        y += 30;
        legend_bar(&mut canvas, 10, y, 300, 16, 0.0131, "|recursive - local|, max over R,G,B");
        legend_bar(&mut canvas, 400, y, 400, 24, 2.5, "scale 2 legend");
        y += 90;
        let (figure, _, _) = &layout_cases()[0];
        canvas.blit(10, y, &figure.draw(800, (1000 - y - 10) as u32));
        canvas.blit(830, y, &plot(vec![series(&[(3.0, 3.0)])]).draw(440, 220));
        canvas.blit(830, y + 230, &plot(vec![]).draw(440, 160));
        let wide = vec![series(&[(1e-6, 2e5), (1e-2, 1.0), (3e5, 1e-7)]), series(&[(0.0, 1.0), (1e3, f64::NAN)])];
        canvas.blit(830, y + 400, &plot(wide).draw(440, 300));
        std::fs::write(&path, canvas.encode_png().unwrap()).unwrap();
        eprintln!("wrote {}", path.display());
    }

    /// Not a check: writes the study plot of [`layout_cases`] as SVG and as PNG
    /// (`whitted-figure-sample.svg` and `.png` in the temporary folder) to compare them:
    /// `cargo test -p whitted --lib figure::tests::sample_svg -- --ignored`.
    #[test]
    #[ignore = "writes sample files to look at; checks nothing"]
    fn sample_svg() {
        let (plot, w, h) = &layout_cases()[0];
        let base = std::env::temp_dir().join("whitted-figure-sample");
        std::fs::write(base.with_extension("svg"), plot.to_svg(*w, *h)).unwrap();
        std::fs::write(base.with_extension("png"), plot.draw(*w, *h).encode_png().unwrap()).unwrap();
        eprintln!("wrote {}.svg and .png", base.display());
    }
}
