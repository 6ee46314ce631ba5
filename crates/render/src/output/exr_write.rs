//! A single-part scanline OpenEXR writer for whitted's own images: float32 and float16
//! channels, uncompressed or compressed with RLE, ZIPS or ZIP, the blocks compressed in
//! parallel. It reads channel values straight from the film, so writing costs no copy
//! of the layers, and it is several times faster than the general-purpose encoder it
//! replaced (measured in docs/performance.md).
//!
//! The layout follows OpenEXR's "Technical Introduction" and "OpenEXR File Layout":
//! magic number and version, the header's attributes (name, type, size, value; a null
//! byte ends the header), the table of chunk offsets, then each chunk: its first
//! scanline's y, its data size and its data. Inside a chunk the scanlines follow one
//! another, and in each scanline the channels, in alphabetical order, each as `width`
//! little-endian values. RLE and ZIP first split the bytes into the even- and
//! odd-indexed halves and replace each byte by its difference to the one before (plus
//! 128), then run-length code or deflate (zlib) the result. A chunk whose compressed
//! form would not be smaller is stored as it is, which readers recognise by its size.

use exr::prelude::f16;
use rayon::prelude::*;

use crate::film::{PixelValue, Region};

/// Which of a pixel's floats ([`PixelValue::floats`]) make a channel's value: an index
/// rather than an accessor function, so that gathering a row is a plain strided loop
/// (a call per value through a function pointer was twice deflate's time).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Field {
    /// The float at this index.
    At(usize),
    /// The sum of the floats at these indices, added left to right.
    Sum5([usize; 5]),
}

impl Field {
    pub(crate) fn of(self, p: &PixelValue) -> f32 {
        let v = p.floats();
        match self {
            Field::At(k) => v[k],
            Field::Sum5([a, b, c, d, e]) => v[a] + v[b] + v[c] + v[d] + v[e],
        }
    }
}

/// Where a channel's values come from.
pub(crate) enum Source<'a> {
    /// A field of every pixel.
    Pixels(&'a [PixelValue], Field),
    /// One value per pixel, row by row.
    Values(Vec<f32>),
}

pub(crate) struct Channel<'a> {
    pub name: String,
    pub half: bool,
    /// OpenEXR's pLinear hint: values perceptually linear (not colors).
    pub linear: bool,
    pub source: Source<'a>,
}

/// The compression methods this writer implements.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Method {
    None,
    Rle,
    Zips,
    Zip,
}

impl Method {
    /// The header's code and the scanlines per chunk.
    fn code_and_lines(self) -> (u8, usize) {
        match self {
            Method::None => (0, 1),
            Method::Rle => (1, 1),
            Method::Zips => (2, 1),
            Method::Zip => (3, 16),
        }
    }
}

/// The file's bytes, in pieces to be written one after the other: the header with the
/// table of chunk offsets, then each chunk (joined, they would be a second copy of the
/// file in memory). The channels hold the pixels of `data` (the data window), row by
/// row, inside an image of `display` (the display window, from (0, 0)). `attributes`
/// are extra string attributes (name, value). Non-finite values are written as 0 (the
/// film never holds any; this is the last guard).
pub(crate) fn encode(
    data: Region,
    display: (u32, u32),
    mut channels: Vec<Channel>,
    method: Method,
    attributes: &[(String, String)],
) -> Vec<Vec<u8>> {
    channels.sort_by(|a, b| a.name.as_bytes().cmp(b.name.as_bytes()));
    let (code, lines) = method.code_and_lines();
    let mut header = Vec::new();
    let long_names = channels.iter().any(|c| c.name.len() > 31) || attributes.iter().any(|(n, _)| n.len() > 31);
    header.extend_from_slice(&20000630i32.to_le_bytes());
    header.extend_from_slice(&(2u32 | if long_names { 0x400 } else { 0 }).to_le_bytes());
    let mut chlist = Vec::new();
    for c in &channels {
        chlist.extend_from_slice(c.name.as_bytes());
        chlist.push(0);
        chlist.extend_from_slice(&(if c.half { 1i32 } else { 2i32 }).to_le_bytes());
        chlist.extend_from_slice(&[u8::from(c.linear), 0, 0, 0]);
        chlist.extend_from_slice(&1i32.to_le_bytes());
        chlist.extend_from_slice(&1i32.to_le_bytes());
    }
    chlist.push(0);
    attribute(&mut header, "channels", "chlist", &chlist);
    attribute(&mut header, "compression", "compression", &[code]);
    let (width, height) = (data.width() as usize, data.height() as usize);
    let first_row = data.y0 as usize;
    // Boxes hold their first and last pixel, both included.
    let bounds = |x0: u32, y0: u32, x1: u32, y1: u32| -> Vec<u8> {
        [x0 as i32, y0 as i32, x1 as i32 - 1, y1 as i32 - 1].iter().flat_map(|v| v.to_le_bytes()).collect()
    };
    attribute(&mut header, "dataWindow", "box2i", &bounds(data.x0, data.y0, data.x1, data.y1));
    attribute(&mut header, "displayWindow", "box2i", &bounds(0, 0, display.0, display.1));
    attribute(&mut header, "lineOrder", "lineOrder", &[0]);
    attribute(&mut header, "pixelAspectRatio", "float", &1f32.to_le_bytes());
    attribute(&mut header, "screenWindowCenter", "v2f", &[0u8; 8]);
    attribute(&mut header, "screenWindowWidth", "float", &1f32.to_le_bytes());
    for (name, value) in attributes {
        // EXR text is Latin-1: one byte per character (the caller keeps them below 256).
        let bytes: Vec<u8> = value.chars().map(|c| u8::try_from(c as u32).unwrap_or(b'?')).collect();
        attribute(&mut header, name, "string", &bytes);
    }
    header.push(0);

    let n_chunks = height.div_ceil(lines);
    // Each worker reuses its buffers from chunk to chunk: a ZIP chunk of a wide image
    // is megabytes, and fresh allocations that size are fresh pages to fault in.
    let chunks: Vec<Vec<u8>> = (0..n_chunks)
        .into_par_iter()
        .map_init(
            || (Vec::new(), Vec::new(), Vec::new()),
            |(raw, split, prediction), chunk| {
                let (y0, y1) = (chunk * lines, ((chunk + 1) * lines).min(height));
                raw_block(&channels, width, y0..y1, raw);
                let data = match method {
                    Method::None => None,
                    Method::Rle => Some(rle(predicted(raw, split, prediction))),
                    Method::Zips | Method::Zip => Some(deflate(predicted(raw, split, prediction))),
                };
                // Each chunk: its first scanline, its size, its data (compressed data
                // already follows the 8 bytes deflate left for them).
                let mut out = match data {
                    Some(d) if d.len() < raw.len() + 8 => d,
                    _ => {
                        let mut out = Vec::with_capacity(8 + raw.len());
                        out.extend_from_slice(&[0; 8]);
                        out.extend_from_slice(raw);
                        out
                    }
                };
                let size = (out.len() - 8) as i32;
                // A chunk names its first scanline in the image's rows.
                out[..4].copy_from_slice(&((first_row + y0) as i32).to_le_bytes());
                out[4..8].copy_from_slice(&size.to_le_bytes());
                out
            },
        )
        .collect();
    let mut offset = (header.len() + 8 * n_chunks) as u64;
    for c in &chunks {
        header.extend_from_slice(&offset.to_le_bytes());
        offset += c.len() as u64;
    }
    let mut parts = Vec::with_capacity(1 + n_chunks);
    parts.push(header);
    parts.extend(chunks);
    parts
}

fn attribute(out: &mut Vec<u8>, name: &str, kind: &str, value: &[u8]) {
    out.extend_from_slice(name.as_bytes());
    out.push(0);
    out.extend_from_slice(kind.as_bytes());
    out.push(0);
    out.extend_from_slice(&(value.len() as i32).to_le_bytes());
    out.extend_from_slice(value);
}

/// Scanlines `rows` as stored uncompressed: per scanline, per channel, `width` values.
fn raw_block(channels: &[Channel], width: usize, rows: std::ops::Range<usize>, raw: &mut Vec<u8>) {
    // Pixels are gathered in runs of this many: a run of pixels (132 bytes each) stays in
    // the L1 cache while every channel takes its value from it. Channel by channel over
    // whole rows, each pixel came from memory again for every channel.
    const RUN: usize = 64;
    let size = |c: &Channel| if c.half { 2 } else { 4 };
    let line_bytes: usize = channels.iter().map(size).sum::<usize>() * width;
    raw.resize(line_bytes * rows.len(), 0);
    for (line, y) in raw.chunks_exact_mut(line_bytes.max(1)).zip(rows) {
        for x0 in (0..width).step_by(RUN) {
            let x1 = (x0 + RUN).min(width);
            let range = y * width + x0..y * width + x1;
            let mut start = 0;
            for c in channels {
                let size = size(c);
                let out = &mut line[start + size * x0..start + size * x1];
                start += size * width;
                match &c.source {
                    // Each variant its own loop, the indices fixed within it.
                    Source::Pixels(pixels, Field::At(k)) => {
                        put_row(out, c.half, pixels[range.clone()].iter().map(|p| p.floats()[*k]));
                    }
                    Source::Pixels(pixels, sum) => {
                        put_row(out, c.half, pixels[range.clone()].iter().map(|p| sum.of(p)))
                    }
                    Source::Values(v) => put_row(out, c.half, v[range.clone()].iter().copied()),
                }
            }
        }
    }
}

/// Writes `values` into `out` as little-endian float16 or float32, non-finite ones as 0.
fn put_row(out: &mut [u8], half: bool, values: impl Iterator<Item = f32>) {
    if half {
        for (o, v) in out.chunks_exact_mut(2).zip(values) {
            o.copy_from_slice(&f16::from_f32(finite(v)).to_le_bytes());
        }
    } else {
        for (o, v) in out.chunks_exact_mut(4).zip(values) {
            o.copy_from_slice(&finite(v).to_le_bytes());
        }
    }
}

fn finite(v: f32) -> f32 {
    if v.is_finite() { v } else { 0.0 }
}

/// RLE's and ZIP's preparation: the even-indexed bytes, then the odd-indexed ones, each
/// byte replaced by its difference to the previous one plus 128 (mod 256).
/// Returns `out` holding the prediction of `raw`; `split` is scratch space.
fn predicted<'a>(raw: &[u8], split: &mut Vec<u8>, out: &'a mut Vec<u8>) -> &'a [u8] {
    let n = raw.len();
    split.resize(n, 0);
    out.resize(n, 0);
    if n == 0 {
        return out;
    }
    let half = n.div_ceil(2);
    let (even, odd) = split.split_at_mut(half);
    let done = split_pairs_simd(raw, even, odd);
    for ((pair, e), o) in raw[2 * done..].chunks_exact(2).zip(&mut even[done..]).zip(&mut odd[done..]) {
        *e = pair[0];
        *o = pair[1];
    }
    if n % 2 == 1 {
        even[half - 1] = raw[n - 1];
    }
    // Differences of the split bytes, written apart from them so that the loop
    // vectorizes.
    out[0] = split[0];
    for ((o, &x), &before) in out[1..].iter_mut().zip(&split[1..]).zip(&split[..n - 1]) {
        *o = x.wrapping_sub(before).wrapping_add(128);
    }
    out
}

/// Splits the first pairs of `raw` into `even` and `odd` 16 at a time (SSE2: the low
/// bytes of the 16-bit lanes, then the high ones, packed); returns how many pairs.
#[cfg(target_arch = "x86_64")]
fn split_pairs_simd(raw: &[u8], even: &mut [u8], odd: &mut [u8]) -> usize {
    use std::arch::x86_64::*;
    let blocks = (raw.len() / 32).min(even.len() / 16).min(odd.len() / 16);
    for b in 0..blocks {
        // SAFETY: SSE2 is part of x86-64; every load and store is within its slice
        // (32 bytes from 32 b of `raw`, 16 from 16 b of `even` and `odd`), unaligned.
        unsafe {
            let lo = _mm_loadu_si128(raw.as_ptr().add(32 * b).cast());
            let hi = _mm_loadu_si128(raw.as_ptr().add(32 * b + 16).cast());
            let mask = _mm_set1_epi16(0x00ff);
            let e = _mm_packus_epi16(_mm_and_si128(lo, mask), _mm_and_si128(hi, mask));
            let o = _mm_packus_epi16(_mm_srli_epi16(lo, 8), _mm_srli_epi16(hi, 8));
            _mm_storeu_si128(even.as_mut_ptr().add(16 * b).cast(), e);
            _mm_storeu_si128(odd.as_mut_ptr().add(16 * b).cast(), o);
        }
    }
    16 * blocks
}

#[cfg(not(target_arch = "x86_64"))]
fn split_pairs_simd(_: &[u8], _: &mut [u8], _: &mut [u8]) -> usize {
    0
}

/// zlib (deflate with its header and checksum), at the fastest level, after 8 bytes left
/// for the chunk's own header: measured in docs/performance.md, the higher levels buy a
/// few percent of size for several times the time.
fn deflate(data: &[u8]) -> Vec<u8> {
    use std::io::Write;
    let mut out = Vec::with_capacity(8 + data.len() / 2);
    out.extend_from_slice(&[0; 8]);
    let mut encoder = flate2::write::ZlibEncoder::new(out, flate2::Compression::fast());
    encoder.write_all(data).expect("writing to memory");
    encoder.finish().expect("writing to memory")
}

/// OpenEXR's run-length code, after 8 bytes left for the chunk's own header: a run of 3
/// to 128 equal bytes as `(length - 1, byte)`, other bytes as `(-count, bytes...)` with at
/// most 127 of them.
fn rle(data: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(8 + data.len() / 2);
    out.extend_from_slice(&[0; 8]);
    let n = data.len();
    let mut start = 0;
    while start < n {
        let mut end = start + 1;
        while end < n && data[end] == data[start] && end - start < 128 {
            end += 1;
        }
        if end - start >= 3 {
            out.push((end - start - 1) as u8);
            out.push(data[start]);
        } else {
            // Literal bytes up to the next run of three equal ones.
            end = start;
            while end < n
                && end - start < 127
                && !(end + 2 < n && data[end] == data[end + 1] && data[end] == data[end + 2])
            {
                end += 1;
            }
            out.push((-((end - start) as i32)) as u8);
            out.extend_from_slice(&data[start..end]);
        }
        start = end;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// OpenEXR's RLE decoder, from its definition: a non-negative count byte c is
    /// followed by one byte repeated c + 1 times, a negative one by -c literal bytes.
    fn unrle(data: &[u8]) -> Vec<u8> {
        let mut out = Vec::new();
        let mut i = 0;
        while i < data.len() {
            let c = data[i] as i8;
            if c >= 0 {
                out.extend(std::iter::repeat_n(data[i + 1], c as usize + 1));
                i += 2;
            } else {
                out.extend_from_slice(&data[i + 1..i + 1 + (-c) as usize]);
                i += 1 + (-c) as usize;
            }
        }
        out
    }

    #[test]
    fn rle_decodes_to_its_input() {
        let mut cases: Vec<Vec<u8>> = vec![vec![], vec![7], vec![1, 1], vec![2, 2, 2], vec![0; 1000]];
        cases.push((0..1000u32).map(|i| (i * 7 % 13) as u8).collect());
        cases.push((0..1000u32).map(|i| if (i / 5) % 3 == 0 { 9 } else { (i % 251) as u8 }).collect());
        cases.push((0..300u32).flat_map(|i| [i as u8, i as u8, (i + 1) as u8]).collect());
        for data in cases {
            let coded = &rle(&data)[8..];
            assert_eq!(unrle(coded), data);
            let runs = data.windows(3).any(|w| w[0] == w[1] && w[1] == w[2]);
            assert!(coded.len() <= data.len() + data.len() / 127 + 1 || runs);
        }
        assert_eq!(rle(&[0; 1000]).len(), 8 + 2 * 1000usize.div_ceil(128));
    }

    #[test]
    fn predictor_splits_and_differences() {
        // Bytes 10 11 12 13 14: halves 10 12 14 | 11 13, differences 10, 130, 130, 125, 130.
        let (mut split, mut out) = (Vec::new(), Vec::new());
        assert_eq!(predicted(&[10, 11, 12, 13, 14], &mut split, &mut out), [10, 130, 130, 125, 130]);
        // Reused buffers, longer and then shorter, give the same answers.
        assert_eq!(predicted(&[1, 2, 3, 4, 5, 6], &mut split, &mut out), [1, 130, 130, 125, 130, 130]);
        assert_eq!(predicted(&[10, 11, 12, 13, 14], &mut split, &mut out), [10, 130, 130, 125, 130]);
        // Long enough for the SSE split (and a tail after it), against a plain split.
        for n in [31, 32, 33, 64, 100, 1001] {
            let raw: Vec<u8> = (0..n).map(|i: u32| (i.wrapping_mul(2_654_435_761) >> 13) as u8).collect();
            let mut plain: Vec<u8> = raw.iter().step_by(2).chain(raw.iter().skip(1).step_by(2)).copied().collect();
            for i in (1..plain.len()).rev() {
                plain[i] = plain[i].wrapping_sub(plain[i - 1]).wrapping_add(128);
            }
            assert_eq!(predicted(&raw, &mut split, &mut out), &plain[..], "{n} bytes");
        }
    }
}
