//! `whitted compare`: the same view rendered at several bounce limits, one BVH for all,
//! and what the mirror bounces add. It writes each render's EXR, a difference EXR, and a
//! side-by-side PNG (each render, then the false-color difference of the last against
//! the first with its legend), and prints the numbers.
//!
//! The numbers are computed from the EXR files as written, with [`crate::diff`], so that
//! `whitted diff DIR/depth5.exr DIR/depth0.exr` prints the same RMSE, PSNR and max.
//!
//! Each depth is a render of its own rather than the deep render's `local` and `bounceK`
//! layers summed: each EXR is then exactly what `whitted render --max-depth D` writes,
//! and the first render (usually depth 0) costs little beside the deep one.

use std::path::{Path, PathBuf};

use whitted::integrator;
use whitted::job::{self, Job, Observer, Summary};
use whitted::output::{self, Display, Provenance, png::display_byte};

use crate::Error;
use crate::diff::{self, Channels, Metrics};
use crate::figure::{self, Canvas};

/// What a comparison measured: the difference of the last render against the first.
#[derive(Clone, Debug)]
pub struct Comparison {
    pub depths: Vec<u32>,
    /// One summary per depth, in the order asked.
    pub summaries: Vec<Summary>,
    /// The metrics of `whitted diff` (beauty R, G, B; the last row is overall) of each
    /// later depth against the first.
    pub metrics: Vec<Vec<Metrics>>,
    /// Mean of `last - first` over the pixels and R, G, B.
    pub mean_difference: f64,
    /// Share of the pixels where any of R, G, B differs at all.
    pub changed: f64,
    pub n_changed: usize,
    pub n_pixels: usize,
    /// `sum(last - first) / sum(last)` over the pixels and R, G, B: the share of the
    /// deeper image's light that the extra bounces brought.
    pub reflection_share: f64,
    /// The files written.
    pub outputs: Vec<PathBuf>,
}

/// The EXR of depth `d` in `dir`.
pub fn depth_path(dir: &Path, d: u32) -> PathBuf {
    dir.join(format!("depth{d}.exr"))
}

/// Renders `job`'s scene at each of `depths` (at least two, all different), writes the
/// files into `dir` (made if missing) and measures the last depth against the first.
/// `job.outputs` and `job.settings.max_depth` are ignored.
///
/// # Errors
/// Bad input as for a render, fewer than two depths, a folder that cannot be made, a
/// failed write.
pub fn run(job: &Job, depths: &[u32], dir: &Path, observer: &dyn Observer) -> Result<Comparison, Error> {
    if depths.len() < 2 {
        return Err(Error::Options("--depths needs at least two bounce limits, such as 0,5".into()));
    }
    for (i, d) in depths.iter().enumerate() {
        if depths[..i].contains(d) {
            return Err(Error::Options(format!("--depths lists {d} twice")));
        }
    }
    std::fs::create_dir_all(dir).map_err(|source| Error::Folder { path: dir.to_path_buf(), source })?;
    let exrs: Vec<PathBuf> = depths.iter().map(|&d| depth_path(dir, d)).collect();
    let difference_path = dir.join("difference.exr");
    let png_path = dir.join("compare.png");

    let mut template = job.clone();
    template.outputs = exrs.clone();
    template.settings.max_depth = depths.iter().copied().max().unwrap_or(0);
    let mut prepared = job::prepare(&template)?;
    observer.prepared(&prepared);
    let pool = job::thread_pool(job.threads)?;
    let accel = pool.install(|| job::build_accel(&mut prepared.scene, job.bvh));
    let mut summaries = Vec::new();
    // The folder's files are replaced together at the end, or not at all: a failure or an
    // interruption midway leaves the previous comparison whole.
    let mut batch = output::Batch::new();
    // The panels' exposure, chosen as a render's PNG is (metered on the deepest render).
    let mut exposure = 0.0;
    for (&depth, exr) in depths.iter().zip(&exrs) {
        let mut one = template.clone();
        one.settings.max_depth = depth;
        one.outputs = vec![exr.clone()];
        prepared.settings.max_depth = depth;
        let mut rendered = pool.install(|| job::render(&prepared, &accel, observer));
        // A render cut short (--time-limit) writes nothing: the folder stays as it was.
        if let Some(stop) = job::stop_reason(&one, &rendered, observer) {
            let (rows, height) = (rendered.n_rows_rendered(), rendered.film.height);
            return Err(whitted::Error::Stopped { stop, rows, height, written: Vec::new() }.into());
        }
        if prepared.film.bounce_layers > 0 && prepared.scene.has_mirrors() {
            let names = integrator::bounce_names(prepared.film.bounce_layers, template.settings.max_depth);
            rendered.film.pad_bounces(&names);
        }
        summaries.push(job::finish_into(&mut batch, &one, &prepared, accel.stats(), &rendered, observer)?);
        exposure = job::png_exposure(job.exposure, &prepared.scene, &rendered.film).0;
    }
    let display = Display { exposure, ..job.display };

    let staged = |p: &Path| batch.staged(p).expect("each depth's EXR is staged").to_path_buf();
    let images: Vec<Channels> = exrs.iter().map(|p| diff::read_exr(&staged(p))).collect::<Result<_, _>>()?;
    let first = &images[0];
    let last = images.last().expect("at least two images");
    let metrics: Vec<Vec<Metrics>> =
        images[1..].iter().map(|img| diff::compare(img, first, "")).collect::<Result<_, _>>()?;

    let (a, b) = (beauty(last)?, beauty(first)?);
    let worst = diff::largest_difference(last, first, "")?;
    let n_pixels = first.width * first.height;
    let (mut sum_diff, mut sum_last, mut n_changed) = (0.0f64, 0.0f64, 0usize);
    let mut signed: [Vec<f32>; 3] = Default::default();
    for c in 0..3 {
        signed[c] = a[c].iter().zip(b[c]).map(|(x, y)| x - y).collect();
    }
    for p in 0..n_pixels {
        let mut changed = false;
        for c in 0..3 {
            let d = a[c][p] as f64 - b[c][p] as f64;
            sum_diff += d;
            sum_last += a[c][p] as f64;
            changed |= a[c][p] != b[c][p];
        }
        n_changed += usize::from(changed);
    }
    let mean_difference = sum_diff / (3 * n_pixels) as f64;
    let reflection_share = if sum_last > 0.0 { sum_diff / sum_last } else { 0.0 };

    let (d0, dn) = (depths[0], *depths.last().expect("at least two depths"));
    let mut provenance = Provenance::new(&job.command_line);
    provenance.push("difference", format!("depth {dn} minus depth {d0}; maxabs: largest |difference| over R, G, B"));
    let [dr, dg, db] = signed;
    let columns = vec![("R".into(), dr), ("G".into(), dg), ("B".into(), db), ("maxabs".into(), worst.clone())];
    let bytes = output::exr::encode_columns((first.width, first.height), columns, &provenance)
        .map_err(|e| Error::Encode { what: difference_path.display().to_string(), message: e.to_string() })?;
    batch.stage(&difference_path, &[bytes])?;

    let max_abs = metrics.last().and_then(|m| m.last()).map_or(0.0, |m| m.max_abs);
    let scale = color_scale(&worst);
    let panels: Vec<(String, Canvas)> = depths
        .iter()
        .zip(&images)
        .map(|(&d, img)| {
            let title = if d == 0 { "depth 0 (local)".to_string() } else { format!("depth {d} (recursive)") };
            (title, display_panel(img, &display))
        })
        .chain([(
            format!("|depth {dn} - depth {d0}|"),
            figure::heat_map(&worst, first.width as u32, first.height as u32, scale),
        )])
        .collect();
    let footer = format!(
        "depth {dn} against depth {d0}: mean difference {}, max {}, {:.1}% of pixels changed, {:.1}% of the light from the extra bounces",
        figure::format_tick(mean_difference),
        figure::format_tick(max_abs),
        100.0 * n_changed as f64 / n_pixels as f64,
        100.0 * reflection_share
    );
    let mut footer = vec![footer];
    if scale < max_abs {
        footer.push(format!(
            "false color: white from {} (the 99th percentile of the changed pixels) up to the max, {}",
            figure::format_tick(scale),
            figure::format_tick(max_abs)
        ));
    }
    let sheet = contact_sheet(&panels, scale, "largest |difference| over R, G, B (linear)", &footer);
    let bytes = sheet
        .encode_png()
        .map_err(|e| Error::Encode { what: png_path.display().to_string(), message: e.to_string() })?;
    batch.stage(&png_path, &[bytes])?;
    batch.commit()?;

    let mut outputs = exrs;
    outputs.extend([difference_path, png_path]);
    Ok(Comparison {
        depths: depths.to_vec(),
        summaries,
        metrics,
        mean_difference,
        changed: n_changed as f64 / n_pixels as f64,
        n_changed,
        n_pixels,
        reflection_share,
        outputs,
    })
}

impl Comparison {
    /// What `whitted compare` prints after the renders' summary lines.
    pub fn report(&self) -> String {
        let (d0, dn) = (self.depths[0], *self.depths.last().expect("at least two depths"));
        let overall = self.metrics.last().and_then(|m| m.last()).expect("an overall row");
        let mut out = format!("depth {dn} against depth {d0} (beauty R, G, B):\n");
        out.push_str(&format!(
            "  mean difference {:.6e}, max {:.6e} at ({}, {})\n",
            self.mean_difference, overall.max_abs, overall.max_at.0, overall.max_at.1
        ));
        out.push_str(&format!(
            "  pixels changed: {:.2}% ({} of {})\n",
            100.0 * self.changed,
            self.n_changed,
            self.n_pixels
        ));
        out.push_str(&format!("  share of the light from the extra bounces: {:.2}%\n", 100.0 * self.reflection_share));
        // The outputs start with the depths' EXRs, in the order of the depths.
        for ((d, rows), exr) in self.depths[1..].iter().zip(&self.metrics).zip(&self.outputs[1..]) {
            out.push_str(&format!(
                "depth {d} against depth {d0}, as `whitted diff {} {}`:\n",
                exr.display(),
                self.outputs[0].display()
            ));
            out.push_str(&diff::table(rows));
        }
        let files: Vec<String> = self.outputs.iter().map(|p| p.display().to_string()).collect();
        out.push_str(&format!("-> {}\n", files.join(", ")));
        out
    }
}

/// An image's beauty channels R, G, B.
fn beauty(img: &Channels) -> Result<[&[f32]; 3], Error> {
    let get = |name: &str| img.get(name).ok_or_else(|| Error::MissingChannel { name: name.to_string() });
    Ok([get("R")?, get("G")?, get("B")?])
}

/// An EXR's beauty as the PNG output shows it (exposure, tone map, sRGB).
fn display_panel(img: &Channels, display: &Display) -> Canvas {
    let (r, g, b) = (img.get("R").unwrap_or(&[]), img.get("G").unwrap_or(&[]), img.get("B").unwrap_or(&[]));
    let mut data = Vec::with_capacity(img.width * img.height * 3);
    for p in 0..img.width * img.height {
        for channel in [r, g, b] {
            data.push(display_byte(channel.get(p).copied().unwrap_or(0.0), display));
        }
    }
    Canvas::from_rgb8(img.width as u32, img.height as u32, &data).expect("one RGB triple a pixel")
}

/// The difference that shows white: the 99th percentile of the pixels that changed, so
/// that one bright highlight seen in a mirror does not leave the rest of the map black.
pub fn color_scale(worst: &[f32]) -> f64 {
    let mut changed: Vec<f32> = worst.iter().copied().filter(|&v| v > 0.0 && v.is_finite()).collect();
    if changed.is_empty() {
        return 0.0;
    }
    changed.sort_by(f32::total_cmp);
    changed[((changed.len() - 1) as f64 * 0.99).round() as usize] as f64
}

/// Panels side by side with their titles above, the legend under the last (the
/// difference), and a footer line.
fn contact_sheet(panels: &[(String, Canvas)], scale: f64, legend_label: &str, footer: &[String]) -> Canvas {
    const MARGIN: u32 = 16;
    const TEXT: u32 = 20;
    const LEGEND_H: u32 = 24;
    let white = [255, 255, 255];
    let ink = [20, 20, 20];
    let title_h = figure::text_height(TEXT) + 8;
    let panel_h = panels.iter().map(|(_, c)| c.height()).max().unwrap_or(0);
    let last_w = panels.last().map_or(0, |(_, c)| c.width());
    let bar_w = last_w.clamp(120, 400);
    let (legend_w, legend_h) = figure::legend_bar_size(bar_w, LEGEND_H, legend_label);
    let width = MARGIN
        + panels
            .iter()
            .map(|(_, c)| c.width() + MARGIN)
            .sum::<u32>()
            .max(footer.iter().map(|line| figure::text_width(line, TEXT) + MARGIN).max().unwrap_or(0))
            .max(legend_w + MARGIN);
    let line_h = figure::text_height(TEXT) + 6;
    let height = MARGIN + title_h + panel_h + MARGIN + legend_h + MARGIN + footer.len() as u32 * line_h + MARGIN;
    let mut sheet = Canvas::new(width, height, white);
    let mut x = MARGIN;
    for (title, panel) in panels {
        sheet.draw_text_centered((x + panel.width() / 2) as i32, MARGIN as i32, title, TEXT, ink);
        sheet.blit(x as i32, (MARGIN + title_h) as i32, panel);
        x += panel.width() + MARGIN;
    }
    let legend_x = (x - MARGIN - last_w + last_w.saturating_sub(legend_w) / 2).min(width - MARGIN - legend_w) as i32;
    let legend_y = (MARGIN + title_h + panel_h + MARGIN) as i32;
    figure::legend_bar(&mut sheet, legend_x.max(MARGIN as i32), legend_y, bar_w, LEGEND_H, scale, legend_label);
    let footer_y = height - MARGIN - footer.len() as u32 * line_h;
    for (i, line) in footer.iter().enumerate() {
        sheet.draw_text(MARGIN as i32, (footer_y + i as u32 * line_h) as i32, line, TEXT, ink);
    }
    sheet
}
