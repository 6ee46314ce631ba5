//! Figures: the side-by-side image of `whitted compare` and the error-against-time plot of
//! `whitted study`, drawn with `plotters` and saved as PNG through `image`.
//!
//! Text is set in DejaVu Sans from the `dejavu` crate, registered with plotters on first
//! use, so figures look the same on every machine with no system font. A [`Canvas`] is an
//! RGB8 image that plotters draws on in memory; pixel panels (renders, [`heat_map`]) are
//! copied onto it unchanged with [`Canvas::blit`]. A [`LogLogPlot`] is drawn by one function
//! generic over the plotters backend, so its PNG ([`LogLogPlot::draw`]) and its SVG
//! ([`LogLogPlot::to_svg`]) share one layout.
//!
//! Coordinates are pixels, x to the right and y down from the top-left corner. Drawing
//! outside the canvas is clipped, never an error.
//!
//! ```
//! use whitted_analysis::figure::{LogLogPlot, Series, palette};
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
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// The font family of every figure. It is the key the font is registered under and, as
/// written, the SVG's `font-family` list: DejaVu Sans where the viewer has it, else its sans.
const FONT: &str = "DejaVu Sans, sans-serif";

/// Where the baseline of a line of text goes, as a fraction of the font size below the top
/// of its box. DejaVu's ASCII glyphs reach 0.653 of the size above the baseline (`|`, `[`)
/// and 0.203 below (`_`, `g`), so this centers them in a box of one font size.
const BASELINE: f64 = 0.725;

/// Registers DejaVu Sans under [`FONT`] once per process.
fn register_font() {
    static REGISTER: Once = Once::new();
    REGISTER.call_once(|| {
        let registered = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
        assert!(registered.is_ok(), "the dejavu crate's DejaVu Sans is a valid font");
    });
}

/// The figure font at `size` px (the height from its ascender to its descender).
fn font(size: f64) -> FontDesc<'static> {
    register_font();
    FontDesc::new(FontFamily::Name(FONT), size, FontStyle::Normal)
}

fn rgb(c: [u8; 3]) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

/// `text` with control characters, which XML can't hold, written as `?`.
fn printable(text: &str) -> String {
    text.chars().map(|c| if c.is_control() { '?' } else { c }).collect()
}

/// Width in pixels of `text` set at `size` px: the glyphs' advances.
pub fn text_width(text: &str, size: u32) -> u32 {
    font(size as f64).box_size(&printable(text)).map_or(0, |(w, _)| w)
}

/// Height in pixels of a line of text set at `size` px, ascenders and descenders included.
pub fn text_height(size: u32) -> u32 {
    size
}

/// Panics with what went wrong when drawing in memory failed. Drawing into a buffer or a
/// string cannot fail but on a font error, and the font is built in.
fn drawn<E: std::fmt::Debug>(result: Result<(), E>) {
    if let Err(e) = result {
        panic!("drawing a figure in memory failed: {e:?}");
    }
}

/// An RGB8 image to draw on. Invariant: `data.len() == width * height * 3`, interleaved
/// R, G, B, row-major from the top-left.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Canvas {
    width: u32,
    height: u32,
    data: Vec<u8>,
}

impl Canvas {
    /// A `width` x `height` canvas filled with `background`.
    pub fn new(width: u32, height: u32, background: [u8; 3]) -> Self {
        Self { width, height, data: background.repeat(width as usize * height as usize) }
    }

    /// A canvas holding interleaved 8-bit RGB `data`, row-major from the top-left;
    /// `None` when `data` does not hold exactly `width * height * 3` bytes.
    pub fn from_rgb8(width: u32, height: u32, data: &[u8]) -> Option<Self> {
        let expected = width as usize * height as usize * 3;
        (data.len() == expected).then(|| Self { width, height, data: data.to_vec() })
    }

    /// The canvas as PNG bytes.
    ///
    /// # Errors
    /// When the PNG encoder fails.
    pub fn encode_png(&self) -> Result<Vec<u8>, image::ImageError> {
        let image = image::RgbImage::from_raw(self.width, self.height, self.data.clone())
            .expect("a canvas holds width * height pixels");
        let mut bytes = Cursor::new(Vec::new());
        image.write_to(&mut bytes, image::ImageFormat::Png)?;
        Ok(bytes.into_inner())
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    /// The pixels, interleaved R, G, B, row-major from the top-left.
    pub fn as_rgb8(&self) -> &[u8] {
        &self.data
    }

    /// The color of pixel `(x, y)`, or `None` outside the canvas.
    pub fn get(&self, x: i32, y: i32) -> Option<[u8; 3]> {
        let (x, y) = (usize::try_from(x).ok()?, usize::try_from(y).ok()?);
        let (w, h) = (self.width as usize, self.height as usize);
        if x >= w || y >= h {
            return None;
        }
        let i = 3 * (y * w + x);
        Some([self.data[i], self.data[i + 1], self.data[i + 2]])
    }

    /// Runs `paint` on a plotters drawing area over the whole canvas.
    fn paint<E: std::fmt::Debug>(
        &mut self,
        paint: impl FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), E>,
    ) {
        let size = (self.width, self.height);
        let root = BitMapBackend::with_buffer(&mut self.data, size).into_drawing_area();
        drawn(paint(&root));
        drawn(root.present());
    }

    /// Draws one line of `text` at `size` px with the top-left corner of its box at `(x, y)`:
    /// the box is [`text_width`] by [`text_height`], and the text stays inside it but for
    /// glyphs that reach past their advance (`j`, `_`), by at most 2 px left or right.
    /// Control characters show as `?`.
    pub fn draw_text(&mut self, x: i32, y: i32, text: &str, size: u32, color: [u8; 3]) {
        // Plotters' bitmap text puts the baseline half a font size below the point given.
        let top = y + ((BASELINE - 0.5) * size as f64).round() as i32;
        let style = font(size as f64).color(&rgb(color)).pos(Pos::new(HPos::Left, VPos::Top));
        let text = printable(text);
        self.paint(|root| root.draw(&Text::new(text.as_str(), (x, top), style)));
    }

    /// Draws `text` centered on `center_x`, with the top of its box at `y`.
    pub fn draw_text_centered(&mut self, center_x: i32, y: i32, text: &str, size: u32, color: [u8; 3]) {
        self.draw_text(center_x - (text_width(text, size) / 2) as i32, y, text, size, color);
    }

    /// Copies `source` so that its top-left pixel lands on `(x, y)`, byte for byte; the
    /// parts that fall outside this canvas are dropped.
    pub fn blit(&mut self, x: i32, y: i32, source: &Canvas) {
        let (x, y) = (x as i64, y as i64);
        let x0 = x.max(0);
        let x1 = (x + source.width as i64).min(self.width as i64);
        if x0 >= x1 {
            return;
        }
        let n = 3 * (x1 - x0) as usize;
        for src_row in 0..source.height as i64 {
            let row = y + src_row;
            if !(0..self.height as i64).contains(&row) {
                continue;
            }
            let dst = 3 * (row as usize * self.width as usize + x0 as usize);
            let src = 3 * (src_row as usize * source.width as usize + (x0 - x) as usize);
            self.data[dst..dst + n].copy_from_slice(&source.data[src..src + n]);
        }
    }
}

const WHITE_RGB: [u8; 3] = [255, 255, 255];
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
///
/// # Panics
/// When `values` does not hold `width * height` values.
pub fn heat_map(values: &[f32], width: u32, height: u32, scale: f64) -> Canvas {
    let mut data = Vec::with_capacity(values.len() * 3);
    for &v in values {
        let t = if scale > 0.0 { (v as f64 / scale) as f32 } else { 0.0 };
        data.extend(heat_color(t));
    }
    Canvas::from_rgb8(width, height, &data).expect("one value a pixel")
}

/// The text size [`legend_bar`] uses for a bar `h` px tall, so labels grow with the bar.
fn legend_text_size(h: u32) -> u32 {
    (h * 3 / 4).clamp(10, 36)
}

/// Length of the legend bar's tick marks for text of `size` px.
fn legend_tick_length(size: u32) -> u32 {
    size / 3
}

/// The pixels [`legend_bar`] covers for a `w` x `h` bar with caption `label`: at least the
/// bar's width (more when the caption is wider), and the bar, ticks, tick labels and caption
/// stacked in height.
pub fn legend_bar_size(w: u32, h: u32, label: &str) -> (u32, u32) {
    let size = legend_text_size(h);
    let gap = size / 4;
    let caption = if label.is_empty() { 0 } else { gap + text_height(size) };
    (w.max(text_width(label, size)), h + legend_tick_length(size) + gap + text_height(size) + caption)
}

/// Draws a false-color legend at `(x, y)`: a `w` x `h` bar running [`heat_color`] from 0 at
/// the left to 1 at the right inside a 1-px frame, 5 tick marks under it with the values
/// 0, 1/4, ..., 1 times `max_value` (see [`format_tick`]), and `label` as a caption under
/// the tick labels, left-aligned with the bar. The text size follows `h`;
/// [`legend_bar_size`] says how much room everything takes. Tick labels are centered on
/// their ticks but kept within the bar's width so the figure edge can't cut them.
pub fn legend_bar(canvas: &mut Canvas, x: i32, y: i32, w: u32, h: u32, max_value: f64, label: &str) {
    if w < 2 || h < 2 {
        return;
    }
    let size = legend_text_size(h);
    let (gap, tick_len) = (size as i32 / 4, legend_tick_length(size) as i32);
    let (w, h) = (w as i32, h as i32);
    let inner_w = w - 2;
    let tick_x = |k: i32| x + 1 + (k as f32 / 4.0 * (inner_w - 1).max(0) as f32).round() as i32;
    canvas.paint(|root| {
        // The ramp inside the frame, one column per shade; a filled rectangle covers the
        // pixels from its first corner up to, not including, its second.
        for i in 0..inner_w {
            let t = if inner_w > 1 { i as f32 / (inner_w - 1) as f32 } else { 0.0 };
            let column = x + 1 + i;
            root.draw(&Rectangle::new([(column, y + 1), (column + 1, y + h - 1)], rgb(heat_color(t)).filled()))?;
        }
        root.draw(&Rectangle::new([(x, y), (x + w - 1, y + h - 1)], rgb(INK)))?;
        for k in 0..=4 {
            root.draw(&PathElement::new(vec![(tick_x(k), y + h), (tick_x(k), y + h + tick_len - 1)], rgb(INK)))?;
        }
        Ok::<(), DrawingAreaErrorKind<_>>(())
    });
    // Tick values under the ticks, then the caption.
    let label_y = y + h + tick_len + gap;
    for k in 0..=4 {
        let text = format_tick(max_value * k as f64 / 4.0);
        let text_w = text_width(&text, size) as i32;
        let left = (tick_x(k) - text_w / 2).min(x + w - text_w).max(x);
        canvas.draw_text(left, label_y, &text, size, INK);
    }
    canvas.draw_text(x, label_y + text_height(size) as i32 + gap, label, size, INK);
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
    pub y_label: String,
    pub series: Vec<Series>,
}

/// One log10 axis: the span `10^lo ..= 10^hi` it shows, `lo < hi`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct LogAxis {
    lo: f64,
    hi: f64,
}

impl LogAxis {
    /// At least this many decades are shown, so a single value or a tight cluster still
    /// gets a labelled axis around it.
    const MIN_SPAN: f64 = 0.5;

    /// The span around values with these finite `log10`s: theirs, widened to
    /// [`Self::MIN_SPAN`] about its middle if narrower, then by 6% each side so that no
    /// point sits on the frame. No values give 1..10.
    fn around(logs: impl Iterator<Item = f64>) -> Self {
        let (min, max) = logs.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
        if min > max {
            return Self { lo: 0.0, hi: 1.0 };
        }
        let (mid, half) = ((min + max) / 2.0, ((max - min) / 2.0).max(Self::MIN_SPAN / 2.0));
        let pad = 0.06 * 2.0 * half;
        Self { lo: mid - half - pad, hi: mid + half + pad }
    }

    fn range(self) -> std::ops::Range<f64> {
        10f64.powf(self.lo)..10f64.powf(self.hi)
    }

    /// The labelled values and the fainter gridlines between them, for an axis `span_px`
    /// long whose labels need `min_gap` px each. Labels go on the densest of 1..9, 1-2-5,
    /// 1-3 and 1 times each decade whose labels keep `min_gap` apart; with decades alone
    /// too close, on every `step`-th decade (multiples of `step`, so 1 stays labelled).
    /// Gridlines go on the other multiples 1..9 of each decade when decades are at least
    /// 40 px wide, else on the other decades.
    fn ticks(self, span_px: f64, min_gap: f64) -> (Vec<f64>, Vec<f64>) {
        let per_decade = span_px / (self.hi - self.lo);
        // Each set with the smallest gap between its labels, in decades.
        let sets: [(&[u32], f64); 4] = [
            (&[1, 2, 3, 4, 5, 6, 7, 8, 9], (10f64 / 9.0).log10()),
            (&[1, 2, 5], 2f64.log10()),
            (&[1, 3], 3f64.log10()),
            (&[1], 1.0),
        ];
        let labelled: &[u32] = sets.iter().find(|(_, gap)| per_decade * gap >= min_gap).map_or(&[1], |s| s.0);
        let step = if per_decade > 0.0 { ((min_gap / per_decade).ceil() as i32).max(1) } else { 1 };
        let inside = |v: f64| (self.lo..=self.hi).contains(&v.log10());
        let (mut bold, mut light) = (Vec::new(), Vec::new());
        for e in self.lo.floor() as i32..=self.hi.ceil() as i32 {
            let decade = 10f64.powi(e);
            for m in 1..=9u32 {
                let v = m as f64 * decade;
                if !inside(v) {
                    continue;
                }
                if labelled.contains(&m) && (m != 1 || e.rem_euclid(step) == 0) {
                    bold.push(v);
                } else if m == 1 || per_decade >= 40.0 {
                    light.push(v);
                }
            }
        }
        (bold, light)
    }
}

/// A point's `(x, y)` when it can go on log axes (both coordinates positive and finite).
fn plottable(x: f64, y: f64) -> Option<(f64, f64)> {
    (x.is_finite() && y.is_finite() && x > 0.0 && y > 0.0).then_some((x, y))
}

/// A pixel rectangle, for keeping point labels off markers and each other.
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

/// Where to write a `w` x `h` label beside the marker at `center`, `offset` px from it: to
/// the right if that is free, else left, above or below, then the same a little farther
/// out, else wherever overlaps `taken` (markers and earlier labels) least while staying
/// inside `inside`.
fn label_spot(center: (i32, i32), offset: i32, (w, h): (i32, i32), inside: Rect, taken: &[Rect]) -> Rect {
    let (cx, cy) = center;
    let ring = |d: i32| {
        [
            (cx + d, cy - h / 2),
            (cx - d - w, cy - h / 2),
            (cx + d / 2, cy - d - h),
            (cx + d / 2, cy + d),
            (cx - d / 2 - w, cy - d - h),
            (cx - d / 2 - w, cy + d),
        ]
    };
    let candidates: Vec<(i32, i32)> = ring(offset).into_iter().chain(ring(2 * offset + h / 2)).collect();
    let cost = |r: Rect| {
        let outside = if inside.contains(r) { 0 } else { 1 << 40 };
        outside + taken.iter().map(|t| t.overlap(r)).sum::<i64>()
    };
    let first = Rect { x: candidates[0].0, y: candidates[0].1, w, h };
    candidates.iter().map(|&(x, y)| Rect { x, y, w, h }).min_by_key(|&r| cost(r)).unwrap_or(first)
}

/// Sizes of a [`LogLogPlot`] on a canvas, all in pixels and all following the text size.
struct Metrics {
    text: f64,
    title: f64,
    gap: i32,
    marker_radius: i32,
    line_width: u32,
    /// Length of a legend row's sample line.
    sample_w: i32,
}

impl Metrics {
    fn new(width: u32, height: u32) -> Self {
        let text = (width.min(height * 4 / 3) as f64 / 60.0).clamp(10.0, 40.0);
        Self {
            text,
            title: (text * 1.3).round(),
            gap: (text / 2.0).round() as i32,
            marker_radius: (text / 4.0).round().max(2.0) as i32,
            line_width: (text / 8.0).round().max(1.0) as u32,
            sample_w: (text * 2.2).round() as i32,
        }
    }
}

impl LogLogPlot {
    /// Draws the plot on a white `width` x `height` canvas: the title, framed log10 axes over
    /// whole decades around the data with decade gridlines and labels (fainter lines at 2..9
    /// when decades are wide enough), the axis titles, each series as markers joined in
    /// order with its point labels beside them, and a legend at the right. Text grows with
    /// the canvas. Points that can't go on a log axis are skipped; with none at all the axes
    /// span 1..10 and say "no data". Never panics, whatever the size or the data.
    pub fn draw(&self, width: u32, height: u32) -> Canvas {
        let mut canvas = Canvas::new(width, height, WHITE_RGB);
        canvas.paint(|root| self.draw_on(root));
        canvas
    }

    /// The plot of [`draw`](Self::draw) as a standalone SVG document `width` x `height` px,
    /// drawn by the same code on plotters' SVG backend, so everything lands where `draw`
    /// puts it. Text is live text in DejaVu Sans (or the viewer's sans-serif); markup in
    /// it is escaped and control characters become `?`. Never panics, whatever the size or
    /// the data.
    pub fn to_svg(&self, width: u32, height: u32) -> String {
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
            drawn(self.draw_on(&root));
            drawn(root.present());
        }
        svg
    }

    /// The one layout of [`Self::draw`] and [`Self::to_svg`], on any plotters backend.
    fn draw_on<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        root.fill(&WHITE)?;
        let (width, height) = root.dim_in_pixel();
        let m = Metrics::new(width, height);
        let (text, ink) = (font(m.text).color(&rgb(INK)), rgb(INK));
        let title = printable(&self.title);
        // `root` is the whole canvas, where pixel coordinates are the backend's; `body` is
        // what the title leaves.
        let body = root.margin(m.gap / 2, 0, 0, 0);
        let body = if self.title.is_empty() || height < 4 * m.title as u32 {
            body
        } else {
            body.titled(&title, font(m.title).color(&ink))?
        };

        // Step: the legend's width, taken from the right of the canvas.
        let names: Vec<String> = self.series.iter().map(|s| printable(&s.name)).collect();
        let name_w = names.iter().map(|n| text_width(n, m.text as u32) as i32).max();
        let legend_w = name_w.map_or(0, |w| (5 * m.gap + m.sample_w + w).min(width as i32 / 3));
        let (body_w, body_h) = body.dim_in_pixel();
        if body_w < 120 || body_h < 100 {
            return Ok(());
        }
        let (chart_area, legend_area) = body.split_horizontally(body_w as i32 - legend_w);

        // Step: the axes, over whole decades around the data.
        let valid: Vec<(f64, f64)> =
            self.series.iter().flat_map(|s| s.points.iter().filter_map(|p| plottable(p.0, p.1))).collect();
        let x_axis = LogAxis::around(valid.iter().map(|p| p.0.log10()));
        let y_axis = LogAxis::around(valid.iter().map(|p| p.1.log10()));
        // Room for the widest label either axis might get.
        let label_w = |a: LogAxis| {
            let (labels, minors) = a.ticks(f64::INFINITY, 0.0);
            labels.into_iter().chain(minors).map(|v| text_width(&format_tick(v), m.text as u32) as i32).max()
        };
        let y_label_w = label_w(y_axis).unwrap_or(0);
        let x_label_w = label_w(x_axis).unwrap_or(0);
        let x_area = 3 * m.text as i32 + m.gap;
        let y_area = y_label_w + 2 * m.text as i32 + m.gap;
        let (area_w, area_h) = chart_area.dim_in_pixel();
        let span_w = area_w as f64 - y_area as f64 - 2.0 * m.gap as f64;
        let span_h = area_h as f64 - x_area as f64 - 2.0 * m.gap as f64;
        let (x_bold, x_light) = x_axis.ticks(span_w, (x_label_w + 2 * m.gap) as f64);
        let (y_bold, y_light) = y_axis.ticks(span_h, m.text + m.gap as f64);
        let mut chart = ChartBuilder::on(&chart_area)
            .margin(m.gap)
            .x_label_area_size(x_area)
            .y_label_area_size(y_area)
            .build_cartesian_2d(
                x_axis.range().log_scale().with_key_points(x_bold).with_light_points(x_light),
                y_axis.range().log_scale().with_key_points(y_bold).with_light_points(y_light),
            )?;
        chart
            .configure_mesh()
            .bold_line_style(rgb(GRID))
            .light_line_style(rgb(MINOR_GRID))
            .axis_style(ink)
            .label_style(text.clone())
            .axis_desc_style(text.clone())
            .x_desc(printable(&self.x_label))
            .y_desc(printable(&self.y_label))
            .x_label_formatter(&|v| format_tick(*v))
            .y_label_formatter(&|v| format_tick(*v))
            .draw()?;
        let plotting = chart.plotting_area();
        let (frame_x, frame_y) = plotting.get_base_pixel();
        let (frame_w, frame_h) = plotting.dim_in_pixel();
        // The mesh draws no line on the top and right edges: close the frame.
        root.draw(&Rectangle::new([(frame_x, frame_y), (frame_x + frame_w as i32, frame_y + frame_h as i32)], ink))?;
        if valid.is_empty() {
            let center = (frame_x + frame_w as i32 / 2, frame_y + frame_h as i32 / 2);
            root.draw(&Text::new("no data", center, text.pos(Pos::new(HPos::Center, VPos::Center))))?;
        }

        // Step: the series' lines; each line breaks at points that can't be plotted.
        let line = |c: [u8; 3]| rgb(c).stroke_width(m.line_width);
        for series in &self.series {
            let runs = series.points.split(|p| plottable(p.0, p.1).is_none());
            for run in runs.filter(|run| run.len() >= 2) {
                chart.draw_series(LineSeries::new(run.iter().map(|p| (p.0, p.1)), line(series.color)))?;
            }
        }
        // Step: point labels beside their markers, off the markers and each other, over a
        // translucent white box so gridlines and curves don't cut through them.
        let r = m.marker_radius;
        let pixel = |x: f64, y: f64| plottable(x, y).map(|p| chart.backend_coord(&p));
        let reach = r + 2;
        let mut taken: Vec<Rect> = valid
            .iter()
            .map(|&(x, y)| chart.backend_coord(&(x, y)))
            .map(|(x, y)| Rect { x: x - reach, y: y - reach, w: 2 * reach + 1, h: 2 * reach + 1 })
            .collect();
        let inside = Rect { x: frame_x + 1, y: frame_y + 1, w: frame_w as i32 - 2, h: frame_h as i32 - 2 };
        for series in &self.series {
            let style = font(m.text).color(&rgb(series.color)).pos(Pos::new(HPos::Left, VPos::Center));
            for (x, y, label) in &series.points {
                let Some(center) = pixel(*x, *y) else { continue };
                if label.is_empty() {
                    continue;
                }
                let label = printable(label);
                let w = text_width(&label, m.text as u32) as i32;
                let spot = label_spot(center, reach + m.gap / 2, (w, m.text as i32), inside, &taken);
                taken.push(Rect { x: spot.x - 1, y: spot.y - 1, w: spot.w + 2, h: spot.h + 2 });
                let corners = [(spot.x - 1, spot.y), (spot.x + spot.w, spot.y + spot.h)];
                root.draw(&Rectangle::new(corners, WHITE.mix(0.75).filled()))?;
                root.draw(&Text::new(label, (spot.x, spot.y + spot.h / 2), style.clone()))?;
            }
        }

        // Step: the markers, over everything in the frame.
        for series in &self.series {
            let color = rgb(series.color);
            let points = series.points.iter().filter_map(|p| plottable(p.0, p.1));
            chart.draw_series(points.map(|at| {
                EmptyElement::at(at)
                    + Circle::new((0, 0), r + 1, WHITE.filled())
                    + Circle::new((0, 0), r, color.filled())
            }))?;
        }

        // Step: the legend, one row per series with a sample of its line and marker, top-aligned
        // with the frame.
        if legend_w > 0 {
            let (x0, _) = legend_area.get_base_pixel();
            let row_h = m.text as i32 + m.gap;
            let (left, right) = (x0 + m.gap, x0 + legend_w - m.gap);
            let bottom = frame_y + m.gap + row_h * self.series.len() as i32;
            root.draw(&Rectangle::new([(left, frame_y), (right, bottom)], WHITE.filled()))?;
            root.draw(&Rectangle::new([(left, frame_y), (right, bottom)], ink))?;
            for (i, (series, name)) in self.series.iter().zip(&names).enumerate() {
                let y = frame_y + m.gap + row_h * i as i32 + m.text as i32 / 2;
                let (s0, s1) = (left + m.gap, left + m.gap + m.sample_w);
                root.draw(&PathElement::new(vec![(s0, y), (s1, y)], line(series.color)))?;
                root.draw(&Circle::new(((s0 + s1) / 2, y), r, rgb(series.color).filled()))?;
                let style = text.clone().pos(Pos::new(HPos::Left, VPos::Center));
                root.draw(&Text::new(name.as_str(), (s1 + m.gap, y), style))?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BLACK: [u8; 3] = [0, 0, 0];
    const RED: [u8; 3] = [255, 0, 0];

    #[test]
    fn text_width_grows_with_text_and_size() {
        assert_eq!(text_width("", 20), 0);
        let (one, two) = (text_width("spp 4", 20), text_width("spp 4spp 4", 20));
        assert!(one > 20 && two > 2 * one - 3 && two < 2 * one + 3, "{one} {two}");
        assert!(text_width("spp 4", 40) > one * 2 - 4);
        assert!(text_width("WWW", 20) > text_width("iii", 20));
        assert_eq!(text_height(18), 18);
    }

    #[test]
    fn draw_text_inks_only_its_box() {
        let all: String = (32u8..=126).map(char::from).collect();
        for size in [10, 20, 36] {
            for chunk in all.as_bytes().chunks(16) {
                let text = std::str::from_utf8(chunk).unwrap();
                let mut canvas = Canvas::new(700, 60, BLACK);
                let (x, y) = (5, 7);
                canvas.draw_text(x, y, text, size, RED);
                let (w, h) = (text_width(text, size) as i32, text_height(size) as i32);
                let mut n_set = 0;
                for py in 0..60 {
                    for px in 0..700 {
                        if canvas.get(px, py) != Some(BLACK) {
                            n_set += 1;
                            assert!(
                                (x - 2..x + w + 2).contains(&px) && (y..y + h).contains(&py),
                                "{text:?} at ({px}, {py})"
                            );
                        }
                    }
                }
                assert!(n_set > 0, "{text:?} drew nothing");
            }
        }
    }

    #[test]
    fn text_is_clipped_at_every_edge() {
        let mut canvas = Canvas::new(8, 8, BLACK);
        for (x, y) in [(-20, 0), (2, 0), (0, -10), (i32::MAX - 3, i32::MAX - 3), (i32::MIN / 2, i32::MIN / 2)] {
            canvas.draw_text(x, y, "Wg|\u{7}", 12, RED);
        }
        assert!(canvas.as_rgb8().chunks(3).any(|p| p != BLACK), "the W at (2, 0) shows");
        let mut empty = Canvas::new(0, 0, BLACK);
        empty.draw_text(0, 0, "x", 10, RED);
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

    #[test]
    fn heat_map_is_heat_color_of_each_value() {
        let map = heat_map(&[0.0, 0.5, 1.0, 4.0, f32::NAN, -1.0], 3, 2, 2.0);
        let expected: Vec<u8> = [0.0, 0.25, 0.5, 2.0, 0.0, -0.5].iter().flat_map(|&t| heat_color(t)).collect();
        assert_eq!(map.as_rgb8(), &expected[..]);
        assert_eq!(heat_map(&[1.0], 1, 1, 0.0).get(0, 0), Some(BLACK));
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
        assert_eq!(canvas.get(4, 0), None);
        assert!(Canvas::from_rgb8(4, 3, &[0; 35]).is_none());
        let png = canvas.encode_png().unwrap();
        let decoded = image::load_from_memory(&png).unwrap().to_rgb8();
        assert_eq!(decoded.as_raw(), canvas.as_rgb8());
    }

    #[test]
    fn legend_bar_runs_the_ramp_inside_its_size() {
        let background = [9, 9, 9];
        for (w, h) in [(200, 16), (400, 24), (120, 40)] {
            let label = "|recursive - local|";
            let mut canvas = Canvas::new(500, 140, background);
            let (x, y) = (10, 5);
            legend_bar(&mut canvas, x, y, w, h, 0.04, label);
            let mid = y + h as i32 / 2;
            assert_eq!(canvas.get(x + 1, mid), Some(heat_color(0.0)));
            let brightness = |px| canvas.get(px, mid).map_or(0, |c| c.iter().map(|&v| v as u32).sum::<u32>());
            assert!((x + 1..x + w as i32 - 2).all(|px| brightness(px) <= brightness(px + 1)), "the ramp rises");
            assert_eq!(canvas.get(x + w as i32 - 2, mid), Some(heat_color(1.0)));
            assert_eq!(canvas.get(x, mid), Some(INK), "frame");
            assert_eq!(canvas.get(x + w as i32 - 1, y), Some(INK), "frame");
            assert_eq!(canvas.get(x + w as i32, mid), Some(background), "nothing right of the frame");
            let (size_w, size_h) = legend_bar_size(w, h, label);
            let mut lowest = 0;
            for py in 0..140 {
                for px in 0..500 {
                    if canvas.get(px, py) != Some(background) {
                        lowest = lowest.max(py);
                        assert!(
                            (x..x + size_w as i32).contains(&px) && (y..y + size_h as i32).contains(&py),
                            "{w}x{h}: ({px}, {py})"
                        );
                    }
                }
            }
            assert!(lowest > y + h as i32 + text_height(legend_text_size(h)) as i32, "the caption is drawn");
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

    fn odd_cases() -> Vec<Vec<Series>> {
        vec![
            vec![],
            vec![series(&[])],
            vec![series(&[(0.0, 1.0), (-1.0, 2.0), (f64::NAN, 1.0), (1.0, f64::INFINITY)])],
            vec![series(&[(3.0, 3.0)])],
            vec![series(&[(10.0, 0.1), (10.0, 0.1)])],
            vec![series(&[(f64::MIN_POSITIVE, 1e-320), (f64::MAX, 1e300)])],
            vec![series(&[(1.0, 1.0), (f64::NAN, 2.0), (2.0, 3.0)]), series(&[(5.0, 5.0)])],
        ]
    }

    const ODD_SIZES: [(u32, u32); 6] = [(640, 480), (1, 1), (0, 0), (40, 30), (2000, 100), (130, 2000)];

    #[test]
    fn plot_survives_odd_data_and_sizes() {
        for case in odd_cases() {
            for (w, h) in ODD_SIZES {
                let canvas = plot(case.clone()).draw(w, h);
                assert_eq!((canvas.width(), canvas.height()), (w, h));
            }
        }
    }

    #[test]
    fn plot_draws_its_points() {
        let canvas = plot(vec![series(&[(3.0, 3.0)])]).draw(640, 480);
        assert!(canvas.as_rgb8().chunks(3).any(|p| p == palette(0)));
    }

    #[test]
    fn points_keep_clear_of_the_frame() {
        // Data from 0.01 to 10: 3 decades, widened by 6% of that each side.
        let axis = LogAxis::around([-2.0, 1.0].into_iter());
        assert!((axis.lo + 2.18).abs() < 1e-12 && (axis.hi - 1.18).abs() < 1e-12, "{axis:?}");
        // One value: half a decade around it, then the 6%.
        let one = LogAxis::around([1.0].into_iter());
        assert!((one.lo - 0.72).abs() < 1e-12 && (one.hi - 1.28).abs() < 1e-12, "{one:?}");
        assert_eq!(LogAxis::around(std::iter::empty()), LogAxis { lo: 0.0, hi: 1.0 });
    }

    #[test]
    fn tick_labels_fit_their_axis() {
        let wide = LogAxis { lo: -6.0, hi: 6.0 };
        // 100 px a decade, labels 60 px: decades only, 2..9 as gridlines.
        let (bold, light) = wide.ticks(1200.0, 60.0);
        assert_eq!(bold.len(), 13);
        assert_eq!(light.len(), 12 * 8);
        // 10 px a decade and labels 30 px apart: every third decade, on multiples of 3.
        let (bold, light) = wide.ticks(120.0, 30.0);
        assert_eq!(bold, [1e-6, 1e-3, 1.0, 1e3, 1e6]);
        assert_eq!(light.len(), 8, "the other decades, no minor lines");
        // Less than a decade over 600 px: 1-2-5 labels in 0.071..0.35, 1..9 too close.
        let narrow = LogAxis { lo: 0.071f64.log10(), hi: 0.35f64.log10() };
        let (bold, light) = narrow.ticks(600.0, 60.0);
        assert_eq!(bold, [0.1, 0.2]);
        assert_eq!(light.len(), 3, "0.08, 0.09 and 0.3: {light:?}");
    }

    /// Plots covering every branch of the layout: labels that crowd, several sizes, thinned
    /// decade labels, minor gridlines, no legend, no data, no titles.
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
            (study.clone(), 1000, 700),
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
            assert!(!text.chars().any(|c| c.is_control() && c != '\n'), "{text:?}");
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

    /// The text elements of `svg`, as written (escaped).
    fn svg_texts(svg: &str) -> Vec<&str> {
        svg.split("<text")
            .skip(1)
            .filter_map(|t| t.split_once('>')?.1.split_once("</text>"))
            .map(|t| t.0.trim())
            .collect()
    }

    fn escape(text: &str) -> String {
        text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
    }

    #[test]
    fn svg_is_well_formed_and_holds_every_name_and_label() {
        for (plot, w, h) in layout_cases() {
            let svg = plot.to_svg(w, h);
            check_well_formed(&svg);
            assert!(svg.contains(&format!("width=\"{w}\" height=\"{h}\"")));
            assert!(svg.contains(&format!("font-family=\"{FONT}\"")));
            let texts = svg_texts(&svg);
            let has = |t: &str| texts.contains(&escape(t).as_str());
            for series in &plot.series {
                assert!(has(&series.name), "{:?} in {texts:?}", series.name);
                for (_, _, label) in series.points.iter().filter(|p| plottable(p.0, p.1).is_some()) {
                    assert!(has(label), "{label:?}");
                }
            }
            for text in [&plot.title, &plot.x_label, &plot.y_label].into_iter().filter(|t| !t.is_empty()) {
                assert!(has(text), "{text:?}");
            }
        }
    }

    #[test]
    fn svg_escapes_markup_in_text() {
        let mut plot = plot(vec![series(&[(1.0, 2.0), (3.0, 4.0)])]);
        plot.series[0].name = "a <&> \"b\"\u{7}".into();
        plot.series[0].points[1].2 = "x<&>y".into();
        plot.title = "</svg>".into();
        let svg = plot.to_svg(640, 480);
        check_well_formed(&svg);
        let texts = svg_texts(&svg);
        for expected in ["a &lt;&amp;&gt; &quot;b&quot;?", "x&lt;&amp;&gt;y", "&lt;/svg&gt;"] {
            assert!(texts.contains(&expected), "{expected} in {texts:?}");
        }
        assert!(!svg.contains("<&>"));
    }

    #[test]
    fn svg_survives_odd_data_and_sizes() {
        for case in odd_cases() {
            for (w, h) in ODD_SIZES {
                let svg = plot(case.clone()).to_svg(w, h);
                check_well_formed(&svg);
                assert!(!svg.contains("NaN") && !svg.contains("inf"), "{svg}");
            }
        }
        let svg = plot(vec![]).to_svg(640, 480);
        assert!(svg_texts(&svg).contains(&"no data"));
    }

    /// The SVG and the PNG come from one layout: every marker of the SVG (a circle in a
    /// series color) is a disc of that color in the PNG (markers are drawn over lines and
    /// labels).
    #[test]
    fn svg_markers_sit_on_the_drawn_markers() {
        for i in 0..layout_cases().len() {
            let (plot, w, h) = &layout_cases()[i];
            let (svg, canvas) = (plot.to_svg(*w, *h), plot.draw(*w, *h));
            let hex = |c: [u8; 3]| format!("#{:02X}{:02X}{:02X}", c[0], c[1], c[2]);
            let markers: Vec<(i32, i32, i32, [u8; 3])> = svg
                .lines()
                .filter(|l| l.starts_with("<circle"))
                .filter_map(|circle| {
                    let attribute = |name: &str| -> &str {
                        let value = circle.split(&format!(" {name}=\"")).nth(1).unwrap();
                        &value[..value.find('"').unwrap()]
                    };
                    let color = plot.series.iter().map(|s| s.color).find(|&c| hex(c) == attribute("fill"))?;
                    let at = |name| attribute(name).parse().unwrap();
                    Some((at("cx"), at("cy"), at("r"), color))
                })
                .collect();
            // Where markers of different series overlap, which is on top is not the point.
            for &(x, y, r, color) in &markers {
                let near = |m: &&(i32, i32, i32, [u8; 3])| (m.0 - x).pow(2) + (m.1 - y).pow(2) <= (2 * r + 2).pow(2);
                if markers.iter().filter(near).all(|m| m.3 == color) {
                    assert_eq!(canvas.get(x, y), Some(color), "case {i}, marker at ({x}, {y})");
                }
            }
            let n_points: usize =
                plot.series.iter().map(|s| s.points.iter().filter(|p| plottable(p.0, p.1).is_some()).count()).sum();
            assert!(markers.len() >= n_points, "case {i}: {} markers for {n_points} points", markers.len());
        }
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

    /// Not a check: draws text at several sizes, legend bars and plots into a PNG for
    /// looking at, `whitted-figure-sample.png` in the temporary folder:
    /// `cargo test -p whitted --lib figure::tests::sample_figure -- --ignored`.
    #[test]
    #[ignore = "writes a sample image to look at; checks nothing"]
    fn sample_figure() {
        let path = std::env::temp_dir().join("whitted-figure-sample.png");
        let mut canvas = Canvas::new(1300, 1100, WHITE_RGB);
        let all: String = (32u8..=126).map(char::from).collect();
        let mut y = 10;
        for size in [10, 14, 20, 28] {
            for line in all.as_bytes().chunks(if size > 20 { 48 } else { 95 }) {
                canvas.draw_text(10, y, std::str::from_utf8(line).unwrap(), size, INK);
                y += (text_height(size) + size / 5) as i32;
            }
        }
        canvas.draw_text(10, y, "RMSE 1.3e-2 at spp 64; |recursive - local|, max over R,G,B (depth 0)", 20, INK);
        y += 30;
        legend_bar(&mut canvas, 10, y, 300, 16, 0.0131, "|recursive - local|, max over R,G,B");
        legend_bar(&mut canvas, 400, y, 400, 24, 2.5, "a 24 px legend");
        y += 100;
        let (figure, _, _) = &layout_cases()[0];
        canvas.blit(10, y, &figure.draw(800, (1100 - y - 10) as u32));
        canvas.blit(830, y, &plot(vec![series(&[(3.0, 3.0)])]).draw(440, 220));
        canvas.blit(830, y + 230, &plot(vec![]).draw(440, 160));
        let wide = vec![series(&[(1e-6, 2e5), (1e-2, 1.0), (3e5, 1e-7)]), series(&[(0.0, 1.0), (1e3, f64::NAN)])];
        canvas.blit(830, y + 400, &plot(wide).draw(440, 300));
        std::fs::write(&path, canvas.encode_png().unwrap()).unwrap();
        eprintln!("wrote {}", path.display());
    }

    /// Not a check: writes each plot of [`layout_cases`] as SVG and as PNG
    /// (`whitted-figure-sample-N.svg` and `.png` in the temporary folder) to compare them:
    /// `cargo test -p whitted --lib figure::tests::sample_svg -- --ignored`.
    #[test]
    #[ignore = "writes sample files to look at; checks nothing"]
    fn sample_svg() {
        for (i, (plot, w, h)) in layout_cases().iter().enumerate() {
            let base = std::env::temp_dir().join(format!("whitted-figure-sample-{i}"));
            std::fs::write(base.with_extension("svg"), plot.to_svg(*w, *h)).unwrap();
            std::fs::write(base.with_extension("png"), plot.draw(*w, *h).encode_png().unwrap()).unwrap();
            eprintln!("wrote {}.svg and .png", base.display());
        }
    }
}
