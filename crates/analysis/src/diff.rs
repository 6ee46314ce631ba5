//! `whitted diff`: how far one EXR is from another, per channel and overall, in the
//! metrics of OpenImageIO's `idiff` (RMS error, peak SNR, max error) plus relative MSE.
//!
//! - RMSE: `sqrt(mean((a - b)^2))` over the pixels (and, overall, over the channels).
//! - relative MSE: `mean((a - b)^2 / (b^2 + 1e-2))`, with B the reference (pbrt's
//!   definition, which keeps dark pixels from dominating).
//! - PSNR: `20 log10(peak / RMSE)` with `peak` the largest absolute value in either image
//!   over the compared channels, as `idiff` computes it (measured against idiff 2.4.7 on
//!   whitted's own EXRs; crates/cli/tests/end_to_end.rs checks the agreement when idiff is installed).
//! - max abs: the largest `|a - b|`, with its pixel.

use std::path::Path;

use exr::prelude::{FlatSamples, read_all_flat_layers_from_file};

use crate::Error;

/// One image's channels by name, as f32.
pub struct Channels {
    pub width: usize,
    pub height: usize,
    pub channels: Vec<(String, Vec<f32>)>,
}

impl Channels {
    /// The values of channel `name`.
    pub fn get(&self, name: &str) -> Option<&[f32]> {
        self.channels.iter().find(|(n, _)| n == name).map(|(_, v)| v.as_slice())
    }
}

/// Reads every channel of the first part of an EXR file.
///
/// # Errors
/// When the file cannot be read or decoded.
pub fn read_exr(path: &Path) -> Result<Channels, Error> {
    let meta = exr::meta::MetaData::read_from_file(path, false)
        .map_err(|error| Error::ReadExr { path: path.to_path_buf(), error })?;
    check_size(&meta, path)?;
    let image =
        read_all_flat_layers_from_file(path).map_err(|error| Error::ReadExr { path: path.to_path_buf(), error })?;
    channels_of(image, path)
}

/// [`read_exr`] from the bytes of an EXR file; `name` is the path its errors give.
///
/// # Errors
/// When the bytes cannot be decoded.
pub fn decode_exr(bytes: &[u8], name: &Path) -> Result<Channels, Error> {
    use exr::prelude::{ReadChannels, ReadLayers};
    let meta = exr::meta::MetaData::read_from_buffered(bytes, false)
        .map_err(|error| Error::ReadExr { path: name.to_path_buf(), error })?;
    check_size(&meta, name)?;
    let image = exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .all_layers()
        .all_attributes()
        .from_buffered(std::io::Cursor::new(bytes))
        .map_err(|error| Error::ReadExr { path: name.to_path_buf(), error })?;
    channels_of(image, name)
}

/// The most values (pixels times channels, all parts) whitted reads from one EXR: 16 GiB
/// as f32. A header may claim any size; the reader would allocate it before finding the
/// file too short (a fuzzed 10000000x10000000 data window ran out of memory).
pub const MAX_EXR_VALUES: u64 = 1 << 32;

/// Refuses an EXR whose headers ask for more than whitted reads, before its pixels are
/// read.
fn check_size(meta: &exr::meta::MetaData, path: &Path) -> Result<(), Error> {
    let mut values = 0u64;
    for header in &meta.headers {
        let (w, h) = (header.layer_size.0 as u64, header.layer_size.1 as u64);
        let pixels = w.saturating_mul(h);
        values = values.saturating_add(pixels.saturating_mul(header.channels.list.len() as u64));
        if pixels > whitted::job::MAX_PIXELS || values > MAX_EXR_VALUES {
            return Err(Error::ExrTooLarge { path: path.to_path_buf(), width: w, height: h });
        }
    }
    Ok(())
}

/// The first part of a decoded EXR, as f32 channels by name.
fn channels_of(image: exr::image::FlatImage, path: &Path) -> Result<Channels, Error> {
    let Some(layer) = image.layer_data.first() else {
        return Err(Error::NoImagePart { path: path.to_path_buf() });
    };
    let channels = layer
        .channel_data
        .list
        .iter()
        .map(|c| {
            let values = match &c.sample_data {
                FlatSamples::F32(v) => v.clone(),
                FlatSamples::F16(v) => v.iter().map(|h| h.to_f32()).collect(),
                FlatSamples::U32(v) => v.iter().map(|&u| u as f32).collect(),
            };
            (c.name.to_string(), values)
        })
        .collect();
    Ok(Channels { width: layer.size.0, height: layer.size.1, channels })
}

/// The metrics of one channel, or of all compared channels together.
#[derive(Clone, Debug, PartialEq)]
pub struct Metrics {
    pub name: String,
    pub rmse: f64,
    pub rel_mse: f64,
    pub psnr: f64,
    pub max_abs: f64,
    /// `(x, y)` of the largest difference.
    pub max_at: (usize, usize),
}

/// The channels a layer selector names: `""` (beauty R, G, B), `all`, a layer prefix
/// (`albedo` gives `albedo.R`, ...), or one channel name (`Z`).
pub fn select<'a>(image: &'a Channels, layer: &str) -> Vec<&'a str> {
    let names = image.channels.iter().map(|(n, _)| n.as_str());
    match layer {
        "" => names.filter(|n| matches!(*n, "R" | "G" | "B")).collect(),
        "all" => names.collect(),
        l => names.filter(|n| *n == l || n.strip_prefix(l).is_some_and(|rest| rest.starts_with('.'))).collect(),
    }
}

/// Compares the `layer` channels of `a` against the reference `b`: one row per channel,
/// then the overall row.
///
/// # Errors
/// When the sizes differ or a selected channel is missing from either image.
pub fn compare(a: &Channels, b: &Channels, layer: &str) -> Result<Vec<Metrics>, Error> {
    if (a.width, a.height) != (b.width, b.height) {
        return Err(Error::SizeMismatch { a: (a.width, a.height), b: (b.width, b.height) });
    }
    let names = select(a, layer);
    if names.is_empty() {
        return Err(Error::NoChannel { layer: layer.to_string() });
    }
    let get = |img: &Channels, name: &str| -> Result<Vec<f32>, Error> {
        img.get(name).map(<[f32]>::to_vec).ok_or_else(|| Error::MissingChannel { name: name.to_string() })
    };
    let pairs: Vec<(String, Vec<f32>, Vec<f32>)> =
        names.iter().map(|n| Ok((n.to_string(), get(a, n)?, get(b, n)?))).collect::<Result<_, Error>>()?;
    let peak = pairs
        .iter()
        .flat_map(|(_, x, y)| x.iter().chain(y.iter()))
        .fold(0.0f64, |m, v| if v.is_finite() { m.max(v.abs() as f64) } else { m });
    let width = a.width;
    let metrics = |name: &str, sets: &[(&[f32], &[f32])]| {
        let (mut se, mut rel, mut n, mut max_abs, mut max_at) = (0.0f64, 0.0f64, 0usize, 0.0f64, (0, 0));
        for (x, y) in sets {
            for (i, (&p, &q)) in x.iter().zip(y.iter()).enumerate() {
                let d = p as f64 - q as f64;
                se += d * d;
                rel += d * d / ((q as f64) * (q as f64) + 1e-2);
                n += 1;
                if d.abs() > max_abs {
                    max_abs = d.abs();
                    max_at = (i % width, i / width);
                }
            }
        }
        let rmse = (se / n as f64).sqrt();
        let psnr = if rmse > 0.0 { 20.0 * (peak / rmse).log10() } else { f64::INFINITY };
        Metrics { name: name.to_string(), rmse, rel_mse: rel / n as f64, psnr, max_abs, max_at }
    };
    let mut rows: Vec<Metrics> = pairs.iter().map(|(n, x, y)| metrics(n, &[(x.as_slice(), y.as_slice())])).collect();
    let all: Vec<(&[f32], &[f32])> = pairs.iter().map(|(_, x, y)| (x.as_slice(), y.as_slice())).collect();
    rows.push(metrics("overall", &all));
    Ok(rows)
}

/// The per-pixel largest `|a - b|` over the `layer` channels (non-finite differences
/// count as 0).
///
/// # Errors
/// When a selected channel is missing from either image.
pub fn largest_difference(a: &Channels, b: &Channels, layer: &str) -> Result<Vec<f32>, Error> {
    let mut worst = vec![0.0f32; a.width * a.height];
    for name in select(a, layer) {
        let (Some(x), Some(y)) = (a.get(name), b.get(name)) else {
            return Err(Error::MissingChannel { name: name.to_string() });
        };
        for (w, (p, q)) in worst.iter_mut().zip(x.iter().zip(y)) {
            let d = (p - q).abs();
            if d.is_finite() {
                *w = w.max(d);
            }
        }
    }
    Ok(worst)
}

/// A false-color PNG of [`largest_difference`], from black (no difference) through red
/// and yellow to white (the largest difference).
///
/// # Errors
/// As [`largest_difference`]; encoding errors.
pub fn heat_map_png(a: &Channels, b: &Channels, layer: &str) -> Result<Vec<u8>, Error> {
    let worst = largest_difference(a, b, layer)?;
    let scale = worst.iter().copied().fold(0.0f32, f32::max);
    crate::figure::heat_map(&worst, a.width as u32, a.height as u32, scale as f64)
        .encode_png()
        .map_err(|e| Error::Encode { what: "the heat map".into(), message: e.to_string() })
}

/// The table `whitted diff` prints.
pub fn table(rows: &[Metrics]) -> String {
    let mut out =
        format!("{:<10} {:>12} {:>12} {:>10} {:>12}  at\n", "channel", "RMSE", "rel. MSE", "PSNR dB", "max abs");
    for m in rows {
        out.push_str(&format!(
            "{:<10} {:>12.6e} {:>12.6e} {:>10.4} {:>12.6e}  ({}, {})\n",
            m.name, m.rmse, m.rel_mse, m.psnr, m.max_abs, m.max_at.0, m.max_at.1
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(channels: &[(&str, Vec<f32>)]) -> Channels {
        Channels { width: 2, height: 1, channels: channels.iter().map(|(n, v)| (n.to_string(), v.clone())).collect() }
    }

    #[test]
    fn metrics_have_their_closed_form() {
        let a = image(&[("R", vec![1.0, 2.0]), ("G", vec![0.0, 0.0]), ("B", vec![0.5, 0.5]), ("Z", vec![9.0, 9.0])]);
        let b = image(&[("R", vec![1.0, 4.0]), ("G", vec![0.0, 0.0]), ("B", vec![0.5, 0.5]), ("Z", vec![9.0, 9.0])]);
        let rows = compare(&a, &b, "").unwrap();
        assert_eq!(rows.iter().map(|m| m.name.as_str()).collect::<Vec<_>>(), ["R", "G", "B", "overall"]);
        // R: differences 0 and 2: MSE 2, RMSE sqrt 2; relative MSE (0 + 4/16.01)/2.
        assert!((rows[0].rmse - 2f64.sqrt()).abs() < 1e-12);
        assert!((rows[0].rel_mse - 4.0 / 16.01 / 2.0).abs() < 1e-12);
        assert_eq!((rows[0].max_abs, rows[0].max_at), (2.0, (1, 0)));
        // Overall over 6 values: MSE 4/6; peak over R, G, B of both images is 4.
        assert!((rows[3].rmse - (4.0f64 / 6.0).sqrt()).abs() < 1e-12);
        assert!((rows[3].psnr - 20.0 * (4.0 / (4.0f64 / 6.0).sqrt()).log10()).abs() < 1e-9);
        assert_eq!(rows[1].psnr, f64::INFINITY);
        assert_eq!(select(&a, "Z"), ["Z"]);
        assert!(compare(&a, &b, "albedo").is_err());
    }
}
