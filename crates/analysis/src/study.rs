//! `whitted study`: what each setting costs and what it buys. Renders a sweep of
//! settings, times each run in phases, measures each image against a reference with the
//! metrics of `whitted diff`, and writes the table (CSV, JSON), the plot of error
//! against time (SVG, PNG) and a summary (Markdown).
//!
//! Axes are swept one at a time around a base setting (the sampler axis crosses the spp
//! axis, so each sampler gets its own error-against-time curve), or all together with
//! `--grid`. The reference is stated in every output:
//! - for the spp, sampler and BVH axes: a given EXR, else the closed-form image when the
//!   scene declares one ([`crate::analytic`]), else a render at `--reference-spp`;
//! - for the depth axis: the same spp and sampler at [`CONVERGED_DEPTH`] bounces (the
//!   throughput cutoff ends paths long before), so that only the truncation is measured.
//!
//! The reference image is written to DIR/reference.exr.
//!
//! Time is BVH build plus render, the median over `--repeats` runs; loading is shared and
//! reported once. Errors do not depend on threads or repeats: every repeat's image is
//! checked to be bit-identical to the first.

use std::path::{Path, PathBuf};
use std::time::Duration;

use whitted::film::Film;
use whitted::integrator::{Counters, Settings};
use whitted::job::{self, Job, Observer};
use whitted::output::{self, Provenance};
use whitted::sampler::Sampler;
use whitted_geometry::{Accel, BvhQuality};

use crate::Error;
use crate::diff::{self, Channels, Metrics};
use crate::figure::{LogLogPlot, Series, palette};

/// The bounce limit the depth axis measures against.
pub const CONVERGED_DEPTH: u32 = 1000;
/// The depth axis when none is given, for scenes with mirrors (without, it is empty).
pub const DEFAULT_DEPTHS: [u32; 11] = [0, 1, 2, 3, 4, 6, 8, 12, 16, 24, 32];

/// What to sweep.
#[derive(Clone, Debug)]
pub struct Plan {
    pub spp: Vec<u32>,
    /// `None`: [`DEFAULT_DEPTHS`] when the scene has mirrors, else no depth axis.
    pub depths: Option<Vec<u32>>,
    pub bvh: Vec<BvhQuality>,
    pub samplers: Vec<Sampler>,
    /// Every combination instead of one axis at a time.
    pub grid: bool,
    pub reference: ReferenceChoice,
    /// Timed runs per setting (the median is reported).
    pub repeats: u32,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ReferenceChoice {
    File(PathBuf),
    /// The closed form if the scene has one, else a render at this many spp.
    Spp(u32),
}

/// What a run varies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    /// Samples per pixel, for one sampler.
    Spp,
    /// The bounce limit, against converged recursion.
    Depth,
    /// BVH build quality (time changes, the image does not).
    Bvh,
    /// One point of the `--grid` of every combination.
    Grid,
}

impl Axis {
    /// The name in the CSV, JSON and progress lines.
    pub fn name(self) -> &'static str {
        match self {
            Axis::Spp => "spp",
            Axis::Depth => "depth",
            Axis::Bvh => "bvh",
            Axis::Grid => "grid",
        }
    }
}

/// One run of the sweep.
#[derive(Clone, Debug)]
pub struct Run {
    /// Which axis this run belongs to.
    pub axis: Axis,
    pub sampler: Sampler,
    pub spp: u32,
    pub depth: u32,
    pub bvh: BvhQuality,
    pub build: Duration,
    pub render: Duration,
    pub counters: Counters,
    pub metrics: Metrics,
    /// Which reference the metrics are against (an index into [`Study::references`]).
    pub reference: usize,
}

impl Run {
    /// Build plus render: what the setting costs.
    pub fn seconds(&self) -> f64 {
        (self.build + self.render).as_secs_f64()
    }

    /// A short label of the swept value, for the plot.
    pub fn label(&self) -> String {
        match self.axis {
            Axis::Depth => format!("d {}", self.depth),
            Axis::Bvh => bvh_name(self.bvh).to_string(),
            Axis::Grid => format!("{} {} d{} {}", self.sampler.name(), self.spp, self.depth, bvh_name(self.bvh)),
            Axis::Spp => format!("spp {}", self.spp),
        }
    }
}

/// The result of a study.
#[derive(Clone, Debug)]
pub struct Study {
    pub scene: String,
    pub width: u32,
    pub height: u32,
    pub load: Duration,
    /// The base setting the one-axis sweeps vary around.
    pub base_spp: u32,
    pub base_depth: u32,
    pub threads: usize,
    pub repeats: u32,
    /// What each reference is, in words.
    pub references: Vec<String>,
    pub runs: Vec<Run>,
    /// The least-squares slope of log RMSE against log spp, per sampler.
    pub slopes: Vec<(Sampler, f64)>,
}

pub fn bvh_name(q: BvhQuality) -> &'static str {
    match q {
        BvhQuality::Fast => "fast",
        BvhQuality::Medium => "medium",
        BvhQuality::High => "high",
    }
}

/// Runs the study of `job`'s scene and writes its files into `dir` (made if missing).
///
/// # Errors
/// Bad input as for a render; a reference of another size; a failed write.
pub fn run(job: &Job, plan: &Plan, dir: &Path, observer: &dyn Observer) -> Result<Study, Error> {
    if plan.spp.is_empty() || plan.spp.contains(&0) {
        return Err(Error::Options("--spp needs one or more sample counts of at least 1".into()));
    }
    if plan.repeats == 0 {
        return Err(Error::Options("--repeats must be at least 1".into()));
    }
    std::fs::create_dir_all(dir).map_err(|source| Error::Folder { path: dir.to_path_buf(), source })?;
    let mut template = job.clone();
    template.outputs = Vec::new();
    let mut prepared = job::prepare(&template)?;
    observer.prepared(&prepared);
    let pool = job::thread_pool(job.threads)?;
    let meshes = prepared.scene.meshes.clone();
    let depths = match &plan.depths {
        Some(d) => d.clone(),
        None if prepared.scene.has_mirrors() => DEFAULT_DEPTHS.to_vec(),
        None => Vec::new(),
    };
    let base_bvh = job.bvh;
    let (base_spp, base_depth) = (plan.spp[0], job.settings.max_depth);
    let say = |line: String| observer.step(&line);

    // The reference of the spp, sampler and BVH axes.
    let (width, height) = (prepared.film.width, prepared.film.height);
    let mut references = Vec::new();
    let accel = pool.install(|| job::build_accel(&mut prepared.scene, base_bvh));
    let reference: Channels = match &plan.reference {
        ReferenceChoice::File(path) => {
            let r = diff::read_exr(path)?;
            if (r.width, r.height) != (width as usize, height as usize) {
                return Err(Error::ReferenceSize {
                    path: path.clone(),
                    reference: (r.width, r.height),
                    renders: (width, height),
                });
            }
            references.push(format!("the EXR file {}", path.display()));
            r
        }
        ReferenceChoice::Spp(_) if prepared.scene.analytic_sphere.is_some() => {
            say("computing the closed-form reference".into());
            let pixels = pool.install(|| crate::analytic::image(&prepared.scene, &prepared.camera, width, height))?;
            references.push(crate::analytic::description());
            rgb_channels(width, height, pixels.iter().map(|c| [c.r, c.g, c.b]))
        }
        ReferenceChoice::Spp(n) => {
            // Another seed than the runs': with the same one, a Sobol run's samples would be
            // the first of the reference's own and share its error.
            let settings = Settings {
                spp: *n,
                max_depth: base_depth,
                seed: reference_seed(job.settings.seed),
                ..prepared.settings.clone()
            };
            say(format!("rendering the reference at {n} spp"));
            let r = pool.install(|| job::render_with(&prepared, &settings, &accel, observer));
            references.push(format!(
                "a render at {n} spp ({} sampler, depth {}, seed {})",
                job.settings.sampler.name(),
                r.max_depth,
                reference_seed(job.settings.seed)
            ));
            film_channels(&r.film)
        }
    };

    let reference_exr = dir.join("reference.exr");
    let mut provenance = Provenance::new(&job.command_line);
    provenance.push("reference", references[0].clone());
    let columns = reference.channels.iter().filter(|(n, _)| matches!(n.as_str(), "R" | "G" | "B")).cloned().collect();
    let bytes = output::exr::encode_columns((width as usize, height as usize), columns, &provenance)
        .map_err(|e| Error::Encode { what: reference_exr.display().to_string(), message: e.to_string() })?;
    // The study's files are replaced together at the end, or not at all.
    let mut batch = output::Batch::new();
    batch.stage(&reference_exr, &[bytes])?;

    // The settings to run, with the reference each is measured against.
    struct Want {
        axis: Axis,
        sampler: Sampler,
        spp: u32,
        depth: u32,
        bvh: BvhQuality,
    }
    let mut wants = Vec::new();
    if plan.grid {
        for &sampler in &plan.samplers {
            for &spp in &plan.spp {
                for &depth in if depths.is_empty() { std::slice::from_ref(&base_depth) } else { &depths } {
                    for &bvh in if plan.bvh.is_empty() { std::slice::from_ref(&base_bvh) } else { &plan.bvh } {
                        wants.push(Want { axis: Axis::Grid, sampler, spp, depth, bvh });
                    }
                }
            }
        }
    } else {
        for &sampler in &plan.samplers {
            for &spp in &plan.spp {
                wants.push(Want { axis: Axis::Spp, sampler, spp, depth: base_depth, bvh: base_bvh });
            }
        }
        for &depth in &depths {
            wants.push(Want { axis: Axis::Depth, sampler: job.settings.sampler, spp: base_spp, depth, bvh: base_bvh });
        }
        for &bvh in &plan.bvh {
            wants.push(Want { axis: Axis::Bvh, sampler: job.settings.sampler, spp: base_spp, depth: base_depth, bvh });
        }
    }

    // The depth axis's references: converged recursion at each (spp, sampler) it uses,
    // with the index of its description in `references`.
    let mut converged: Vec<((u32, Sampler), usize, Channels)> = Vec::new();
    let mut runs = Vec::new();
    for (k, want) in wants.iter().enumerate() {
        let settings =
            Settings { spp: want.spp, sampler: want.sampler, max_depth: want.depth, ..prepared.settings.clone() };
        let converged_at = if want.axis == Axis::Depth {
            let key = (want.spp, want.sampler);
            Some(match converged.iter().position(|(k, _, _)| *k == key) {
                Some(at) => at,
                None => {
                    let deep = Settings { max_depth: CONVERGED_DEPTH, ..settings.clone() };
                    let r = pool.install(|| job::render_with(&prepared, &deep, &accel, &()));
                    references.push(format!(
                        "the same view at {} spp ({} sampler) with {CONVERGED_DEPTH} bounces (converged recursion: paths end at the throughput cutoff {})",
                        want.spp,
                        want.sampler.name(),
                        settings.min_throughput
                    ));
                    converged.push((key, references.len() - 1, film_channels(&r.film)));
                    converged.len() - 1
                }
            })
        } else {
            None
        };
        // A BVH setting (and a grid point) pays its own build in every repeat; the other
        // axes share the base BVH and report its build.
        let own_build = matches!(want.axis, Axis::Bvh | Axis::Grid);
        let mut times = Vec::new();
        let mut first: Option<(Film, Counters)> = None;
        for _ in 0..plan.repeats {
            let own = own_build.then(|| pool.install(|| Accel::build(meshes.clone(), want.bvh)));
            let used = own.as_ref().unwrap_or(&accel);
            let r = pool.install(|| job::render_with(&prepared, &settings, used, &()));
            times.push((used.stats().build_time, r.render_time));
            match &first {
                None => first = Some((r.film, r.counters)),
                Some((film, _)) => {
                    if film.colors().ne(r.film.colors()) {
                        return Err(Error::Unrepeatable { scene: prepared.scene.name.clone() });
                    }
                }
            }
        }
        let (film, counters) = first.expect("at least one repeat");
        times.sort_by_key(|(b, r)| *b + *r);
        let (build, render_time) = times[times.len() / 2];
        let (against, reference_index) = match converged_at {
            Some(at) => (&converged[at].2, converged[at].1),
            None => (&reference, 0),
        };
        let rows = diff::compare(&film_channels(&film), against, "")?;
        let metrics = rows.last().expect("an overall row").clone();
        say(format!(
            "[{}/{}] {} axis: {} spp {} depth {} bvh {}: {:.3} s, RMSE {:.4e}",
            k + 1,
            wants.len(),
            want.axis.name(),
            want.sampler.name(),
            want.spp,
            want.depth,
            bvh_name(want.bvh),
            (build + render_time).as_secs_f64(),
            metrics.rmse
        ));
        runs.push(Run {
            axis: want.axis,
            sampler: want.sampler,
            spp: want.spp,
            depth: want.depth,
            bvh: want.bvh,
            build,
            render: render_time,
            counters,
            metrics,
            reference: reference_index,
        });
    }

    let slopes = plan
        .samplers
        .iter()
        .filter_map(|&s| {
            let points: Vec<(f64, f64)> = runs
                .iter()
                .filter(|r| r.axis == Axis::Spp && r.sampler == s && r.metrics.rmse > 0.0)
                .map(|r| ((r.spp as f64).ln(), r.metrics.rmse.ln()))
                .collect();
            fit_slope(&points).map(|slope| (s, slope))
        })
        .collect();
    let study = Study {
        scene: prepared.scene.name.clone(),
        width,
        height,
        load: prepared.load_time,
        base_spp,
        base_depth,
        threads: pool.current_num_threads(),
        repeats: plan.repeats,
        references,
        runs,
        slopes,
    };
    study.stage(&mut batch, dir)?;
    batch.commit()?;
    Ok(study)
}

/// The seed of a rendered reference: not the runs' own, so that no run's samples are
/// part of the reference.
pub fn reference_seed(seed: u64) -> u64 {
    seed.wrapping_add(1)
}

/// The least-squares slope of `y` against `x`; `None` for fewer than two distinct x.
pub fn fit_slope(points: &[(f64, f64)]) -> Option<f64> {
    let n = points.len() as f64;
    if points.len() < 2 {
        return None;
    }
    let (mx, my) = (points.iter().map(|p| p.0).sum::<f64>() / n, points.iter().map(|p| p.1).sum::<f64>() / n);
    let sxx: f64 = points.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// The beauty R, G, B of a film, as `whitted diff` reads an EXR.
pub fn film_channels(film: &Film) -> Channels {
    rgb_channels(film.width, film.height, film.colors().map(|c| [c.r, c.g, c.b]))
}

fn rgb_channels(width: u32, height: u32, pixels: impl Iterator<Item = [f32; 3]>) -> Channels {
    let (mut r, mut g, mut b) = (Vec::new(), Vec::new(), Vec::new());
    for [x, y, z] in pixels {
        r.push(x);
        g.push(y);
        b.push(z);
    }
    Channels {
        width: width as usize,
        height: height as usize,
        channels: vec![("R".into(), r), ("G".into(), g), ("B".into(), b)],
    }
}

impl Study {
    /// Writes study.csv, study.json, study.svg, study.png and study.md into `dir`, all
    /// or none.
    ///
    /// # Errors
    /// A failed write.
    pub fn write(&self, dir: &Path) -> Result<(), Error> {
        let mut batch = output::Batch::new();
        self.stage(&mut batch, dir)?;
        Ok(batch.commit()?)
    }

    /// [`Study::write`] into `batch`.
    fn stage(&self, batch: &mut output::Batch, dir: &Path) -> Result<(), Error> {
        batch.stage(&dir.join("study.csv"), &[self.csv()])?;
        let json = serde_json::to_string_pretty(&self.json())
            .map_err(|e| Error::Encode { what: "study.json".into(), message: e.to_string() })?;
        batch.stage(&dir.join("study.json"), &[json])?;
        let plot = self.plot();
        batch.stage(&dir.join("study.svg"), &[plot.to_svg(1000, 700)])?;
        let png = plot
            .draw(1000, 700)
            .encode_png()
            .map_err(|e| Error::Encode { what: dir.join("study.png").display().to_string(), message: e.to_string() })?;
        batch.stage(&dir.join("study.png"), &[png])?;
        batch.stage(&dir.join("study.md"), &[self.summary()])?;
        Ok(())
    }

    /// One row per run.
    pub fn csv(&self) -> String {
        let mut out = String::from(
            "axis,sampler,spp,depth,bvh,load_s,build_s,render_s,time_s,primary_rays,shadow_rays,reflection_rays,rmse,rel_mse,psnr_db,max_abs,reference\n",
        );
        for r in &self.runs {
            out.push_str(&format!(
                "{},{},{},{},{},{:.6},{:.6},{:.6},{:.6},{},{},{},{:.6e},{:.6e},{:.4},{:.6e},\"{}\"\n",
                r.axis.name(),
                r.sampler.name(),
                r.spp,
                r.depth,
                bvh_name(r.bvh),
                self.load.as_secs_f64(),
                r.build.as_secs_f64(),
                r.render.as_secs_f64(),
                r.seconds(),
                r.counters.primary_rays,
                r.counters.shadow_rays,
                r.counters.reflection_rays,
                r.metrics.rmse,
                r.metrics.rel_mse,
                r.metrics.psnr,
                r.metrics.max_abs,
                self.references[r.reference].replace('"', "'"),
            ));
        }
        out
    }

    pub fn json(&self) -> serde_json::Value {
        let finite = |v: f64| if v.is_finite() { serde_json::json!(v) } else { serde_json::Value::Null };
        serde_json::json!({
            "scene": self.scene,
            "resolution": [self.width, self.height],
            "whitted": env!("CARGO_PKG_VERSION"),
            "threads": self.threads,
            "repeats": self.repeats,
            "load_s": self.load.as_secs_f64(),
            "base": {"spp": self.base_spp, "depth": self.base_depth},
            "references": self.references,
            "slopes": self.slopes.iter().map(|(s, v)| (s.name().to_string(), serde_json::json!(v))).collect::<serde_json::Map<_, _>>(),
            "runs": self.runs.iter().map(|r| serde_json::json!({
                "axis": r.axis.name(),
                "sampler": r.sampler.name(),
                "spp": r.spp,
                "depth": r.depth,
                "bvh": bvh_name(r.bvh),
                "build_s": r.build.as_secs_f64(),
                "render_s": r.render.as_secs_f64(),
                "time_s": r.seconds(),
                "rays": {"primary": r.counters.primary_rays, "shadow": r.counters.shadow_rays, "reflection": r.counters.reflection_rays},
                "rmse": r.metrics.rmse,
                "rel_mse": r.metrics.rel_mse,
                "psnr_db": finite(r.metrics.psnr),
                "max_abs": r.metrics.max_abs,
                "reference": r.reference,
            })).collect::<Vec<_>>(),
        })
    }

    /// A study read back from its [`Study::json`] (`study.json`), to redraw its plot or
    /// compare it with another; `None` when the JSON is not one. What the JSON leaves out
    /// comes back empty: each run's `max_at` is `(0, 0)` and its counters hold the rays
    /// only.
    pub fn from_json(v: &serde_json::Value) -> Option<Study> {
        let u32_of = |v: &serde_json::Value| v.as_u64().and_then(|n| u32::try_from(n).ok());
        let seconds = |v: &serde_json::Value| v.as_f64().filter(|s| *s >= 0.0).map(Duration::from_secs_f64);
        let sampler = |name: &str| Sampler::ALL.into_iter().find(|s| s.name() == name);
        let runs = v["runs"]
            .as_array()?
            .iter()
            .map(|r| {
                let axis =
                    [Axis::Spp, Axis::Depth, Axis::Bvh, Axis::Grid].into_iter().find(|a| r["axis"] == a.name())?;
                let bvh = [BvhQuality::Fast, BvhQuality::Medium, BvhQuality::High]
                    .into_iter()
                    .find(|b| r["bvh"] == bvh_name(*b))?;
                let rays = &r["rays"];
                Some(Run {
                    axis,
                    sampler: sampler(r["sampler"].as_str()?)?,
                    spp: u32_of(&r["spp"])?,
                    depth: u32_of(&r["depth"])?,
                    bvh,
                    build: seconds(&r["build_s"])?,
                    render: seconds(&r["render_s"])?,
                    counters: Counters {
                        primary_rays: rays["primary"].as_u64()?,
                        shadow_rays: rays["shadow"].as_u64()?,
                        reflection_rays: rays["reflection"].as_u64()?,
                        ..Counters::default()
                    },
                    metrics: Metrics {
                        name: "overall".into(),
                        rmse: r["rmse"].as_f64()?,
                        rel_mse: r["rel_mse"].as_f64()?,
                        psnr: r["psnr_db"].as_f64().unwrap_or(f64::INFINITY),
                        max_abs: r["max_abs"].as_f64()?,
                        max_at: (0, 0),
                    },
                    reference: r["reference"].as_u64()? as usize,
                })
            })
            .collect::<Option<Vec<Run>>>()?;
        let slopes = v["slopes"]
            .as_object()?
            .iter()
            .map(|(name, slope)| Some((sampler(name)?, slope.as_f64()?)))
            .collect::<Option<Vec<_>>>()?;
        Some(Study {
            scene: v["scene"].as_str()?.to_string(),
            width: u32_of(&v["resolution"][0])?,
            height: u32_of(&v["resolution"][1])?,
            load: seconds(&v["load_s"])?,
            base_spp: u32_of(&v["base"]["spp"])?,
            base_depth: u32_of(&v["base"]["depth"])?,
            threads: v["threads"].as_u64()? as usize,
            repeats: u32_of(&v["repeats"])?,
            references: v["references"]
                .as_array()?
                .iter()
                .map(|r| r.as_str().map(str::to_string))
                .collect::<Option<_>>()?,
            runs,
            slopes,
        })
    }

    /// Error against time, one series per sampler (over spp) and per other axis.
    pub fn plot(&self) -> LogLogPlot {
        let mut series: Vec<Series> = Vec::new();
        let mut add = |name: String, runs: Vec<&Run>| {
            if !runs.is_empty() {
                let color = palette(series.len());
                let points = runs.iter().map(|r| (r.seconds(), r.metrics.rmse, r.label())).collect();
                series.push(Series { name, color, points });
            }
        };
        let samplers: Vec<Sampler> =
            Sampler::ALL.into_iter().filter(|s| self.runs.iter().any(|r| r.sampler == *s)).collect();
        for s in &samplers {
            let slope =
                self.slopes.iter().find(|(x, _)| x == s).map(|(_, v)| format!(", slope {v:.2}")).unwrap_or_default();
            add(
                format!("{} over spp{slope}", s.name()),
                self.runs.iter().filter(|r| r.axis == Axis::Spp && r.sampler == *s).collect(),
            );
            add(
                format!("grid, {}", s.name()),
                self.runs.iter().filter(|r| r.axis == Axis::Grid && r.sampler == *s).collect(),
            );
        }
        let depth: Vec<&Run> = self.runs.iter().filter(|r| r.axis == Axis::Depth).collect();
        // A log axis cannot show an error of 0: say where the recursion is already exact.
        let exact = depth.iter().filter(|r| r.metrics.rmse == 0.0).map(|r| r.depth).min();
        let note = exact.map(|d| format!(", 0 from d {d}")).unwrap_or_default();
        add(format!("depth at {} spp{note}", self.base_spp), depth);
        add(format!("bvh at {} spp", self.base_spp), self.runs.iter().filter(|r| r.axis == Axis::Bvh).collect());
        LogLogPlot {
            title: format!("{}: error against time ({}x{})", short_name(&self.scene), self.width, self.height),
            x_label: "BVH build + render time (s), median".into(),
            y_label: "RMSE of beauty R, G, B".into(),
            series,
        }
    }

    /// The study's results as Markdown tables: error per sampler and spp with the fitted
    /// slope and the base sampler's times, the depth sweep, the BVH sweep. study.md ends
    /// with them and docs/error-vs-time.md quotes them (a test keeps the two equal).
    pub fn tables(&self) -> String {
        let mut out = format!("Reference: {}.\n", self.references[0]);
        let spp_runs: Vec<&Run> = self.runs.iter().filter(|r| r.axis == Axis::Spp).collect();
        let mut counts: Vec<u32> = spp_runs.iter().map(|r| r.spp).collect();
        counts.sort_unstable();
        counts.dedup();
        if !counts.is_empty() {
            let head: Vec<String> = counts.iter().map(|c| format!("{c} spp")).collect();
            out.push_str(&format!("\n| sampler | {} | slope |\n", head.join(" | ")));
            out.push_str(&format!("|---|{}---:|\n", "---:|".repeat(counts.len())));
            let cell = |r: Option<&&Run>, f: &dyn Fn(&Run) -> String| r.map_or("".to_string(), |r| f(r));
            // In the order of the samplers' list, not the order the JSON map keeps them in.
            let slopes = Sampler::ALL.iter().filter_map(|s| self.slopes.iter().find(|(t, _)| t == s));
            for (sampler, slope) in slopes {
                let row: Vec<String> = counts
                    .iter()
                    .map(|c| {
                        cell(spp_runs.iter().find(|r| r.sampler == *sampler && r.spp == *c), &|r| {
                            format!("{:.2e}", r.metrics.rmse)
                        })
                    })
                    .collect();
                out.push_str(&format!("| {} | {} | {slope:.2} |\n", sampler.name(), row.join(" | ")));
            }
            // The base sampler's times: at equal spp the samplers trace the same rays.
            let base = self.runs.iter().find(|r| r.axis != Axis::Spp).or(spp_runs.last().copied()).map(|r| r.sampler);
            if let Some(base) = base {
                let row: Vec<String> = counts
                    .iter()
                    .map(|c| {
                        cell(spp_runs.iter().find(|r| r.sampler == base && r.spp == *c), &|r| {
                            format!("{:.2} s", r.seconds())
                        })
                    })
                    .collect();
                out.push_str(&format!("| time ({}) | {} | |\n", base.name(), row.join(" | ")));
            }
        }
        let depth: Vec<&Run> = self.runs.iter().filter(|r| r.axis == Axis::Depth).collect();
        if !depth.is_empty() {
            let row = |f: &dyn Fn(&Run) -> String| depth.iter().map(|r| f(r)).collect::<Vec<_>>().join(" | ");
            out.push_str(&format!("\nDepth (against {}):\n\n", self.references[depth[0].reference]));
            out.push_str(&format!("| depth | {} |\n", row(&|r| r.depth.to_string())));
            out.push_str(&format!("|---|{}\n", "---:|".repeat(depth.len())));
            out.push_str(&format!("| RMSE | {} |\n", row(&|r| format!("{:.2e}", r.metrics.rmse))));
            out.push_str(&format!("| time | {} |\n", row(&|r| format!("{:.2} s", r.seconds()))));
            out.push_str(&format!("| reflection rays | {} |\n", row(&|r| r.counters.reflection_rays.to_string())));
        }
        let bvh: Vec<&Run> = self.runs.iter().filter(|r| r.axis == Axis::Bvh).collect();
        if !bvh.is_empty() {
            let parts = bvh_timings(&bvh);
            let mut errors: Vec<String> = bvh.iter().map(|r| format!("{:.3e}", r.metrics.rmse)).collect();
            errors.dedup();
            let error = if errors.len() == 1 {
                format!("RMSE {} for all {}", errors[0], bvh.len())
            } else {
                format!("RMSE {}", errors.join(", "))
            };
            out.push_str(&format!("\nBVH: {}; {error}.\n", parts.join(", ")));
        }
        out
    }

    /// The one-paragraph study.md.
    pub fn summary(&self) -> String {
        let mut out = format!("# Study of {}\n\n", self.scene);
        out.push_str(&format!(
            "{}x{}, {} threads, median of {} timed run{} per setting, loading {:.3} s (shared). ",
            self.width,
            self.height,
            self.threads,
            self.repeats,
            if self.repeats == 1 { "" } else { "s" },
            self.load.as_secs_f64()
        ));
        out.push_str(&format!("Errors are the RMSE of beauty R, G, B against {}", self.references[0]));
        if self.references.len() > 1 {
            out.push_str(&format!("; the depth axis against {}", self.references[1..].join("; ")));
        }
        out.push_str(". ");
        for (s, slope) in &self.slopes {
            let runs: Vec<&Run> = self.runs.iter().filter(|r| r.axis == Axis::Spp && r.sampler == *s).collect();
            if let (Some(a), Some(b)) = (runs.first(), runs.last()) {
                out.push_str(&format!(
                    "{}: RMSE {:.3e} at {} spp ({:.3} s) to {:.3e} at {} spp ({:.3} s), fitted slope {:.2} in log RMSE against log spp. ",
                    s.name(),
                    a.metrics.rmse,
                    a.spp,
                    a.seconds(),
                    b.metrics.rmse,
                    b.spp,
                    b.seconds(),
                    slope
                ));
            }
        }
        // The sampler with the lowest error at the largest sample count, at about the same time.
        let top = self.runs.iter().filter(|r| r.axis == Axis::Spp).map(|r| r.spp).max();
        if let Some(top) = top {
            let best = self
                .runs
                .iter()
                .filter(|r| r.axis == Axis::Spp && r.spp == top)
                .min_by(|a, b| a.metrics.rmse.total_cmp(&b.metrics.rmse));
            if let Some(b) = best {
                out.push_str(&format!(
                    "At {top} spp the lowest error is {}'s ({:.3e}). ",
                    b.sampler.name(),
                    b.metrics.rmse
                ));
            }
        }
        let depth: Vec<&Run> = self.runs.iter().filter(|r| r.axis == Axis::Depth).collect();
        if !depth.is_empty() {
            let parts: Vec<String> = depth
                .iter()
                .map(|r| format!("depth {}: {:.3e} in {:.3} s", r.depth, r.metrics.rmse, r.seconds()))
                .collect();
            out.push_str(&format!("Truncating the recursion: {}. ", parts.join(", ")));
        }
        let bvh: Vec<&Run> = self.runs.iter().filter(|r| r.axis == Axis::Bvh).collect();
        if !bvh.is_empty() {
            let parts = bvh_timings(&bvh);
            out.push_str(&format!("BVH quality changes the time, not the image: {}. ", parts.join(", ")));
        }
        out.push_str(
            "\n\nFiles: study.csv and study.json (one row per run), study.svg and study.png (the plot), reference.exr (the reference of the spp, sampler and BVH axes).\n\n",
        );
        out.push_str(&self.tables());
        out
    }
}

/// "fast 3.4 ms build + 0.124 s render" for each run of the BVH axis.
fn bvh_timings(runs: &[&Run]) -> Vec<String> {
    runs.iter()
        .map(|r| {
            format!(
                "{} {:.1} ms build + {:.3} s render",
                bvh_name(r.bvh),
                r.build.as_secs_f64() * 1e3,
                r.render.as_secs_f64()
            )
        })
        .collect()
}

/// The scene's file name without its folders.
fn short_name(scene: &str) -> &str {
    scene.rsplit('/').next().unwrap_or(scene)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Redraws docs/study/*/study.svg and .png, and rewrites study.md, from their
    /// study.json with today's code (the measured numbers stay as they are). A tool, not a check:
    /// `cargo test --release -p whitted-analysis -- --ignored redraw_docs_study_plots`.
    #[test]
    #[ignore]
    fn redraw_docs_study_plots() {
        let docs = std::path::PathBuf::from(env!("WHITTED_ROOT")).join("docs/study");
        for entry in std::fs::read_dir(&docs).unwrap() {
            let dir = entry.unwrap().path();
            let json: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(dir.join("study.json")).unwrap()).unwrap();
            let study = Study::from_json(&json).expect("a study.json");
            let plot = study.plot();
            std::fs::write(dir.join("study.svg"), plot.to_svg(1000, 700)).unwrap();
            std::fs::write(dir.join("study.png"), plot.draw(1000, 700).encode_png().unwrap()).unwrap();
            std::fs::write(dir.join("study.md"), study.summary()).unwrap();
            eprintln!("redrew {}", dir.display());
        }
    }

    /// A study's JSON reads back to the same study, but for what it leaves out.
    #[test]
    fn json_round_trip() {
        let run = |axis, sampler, spp, rmse: f64| Run {
            axis,
            sampler,
            spp,
            depth: 5,
            bvh: BvhQuality::Medium,
            build: Duration::from_millis(5),
            render: Duration::from_millis(250),
            counters: Counters { primary_rays: 10, shadow_rays: 7, reflection_rays: 3, ..Counters::default() },
            metrics: Metrics {
                name: "overall".into(),
                rmse,
                rel_mse: 0.5,
                psnr: f64::INFINITY,
                max_abs: 2.0,
                max_at: (0, 0),
            },
            reference: 0,
        };
        let study = Study {
            scene: "scenes/x.gltf".into(),
            width: 64,
            height: 48,
            load: Duration::from_millis(1),
            base_spp: 1,
            base_depth: 5,
            threads: 2,
            repeats: 3,
            references: vec!["a render".into()],
            runs: vec![run(Axis::Spp, Sampler::Sobol, 1, 0.25), run(Axis::Bvh, Sampler::Cmj, 4, 0.0)],
            slopes: vec![(Sampler::Sobol, -0.75)],
        };
        let back = Study::from_json(&study.json()).expect("reads back");
        assert_eq!(back.json(), study.json());
        assert_eq!(back.runs[1].axis, Axis::Bvh);
        assert_eq!(Study::from_json(&serde_json::json!({"runs": 3})).map(|s| s.runs.len()), None);
    }

    #[test]
    fn slope_of_a_power_law() {
        // RMSE = 0.3 * spp^-0.75 exactly: the fit recovers -0.75.
        let points: Vec<(f64, f64)> =
            [1.0f64, 2.0, 4.0, 8.0, 16.0].iter().map(|&n| (n.ln(), (0.3 * n.powf(-0.75)).ln())).collect();
        assert!((fit_slope(&points).unwrap() + 0.75).abs() < 1e-12);
        assert_eq!(fit_slope(&points[..1]), None);
        assert_eq!(fit_slope(&[(1.0, 2.0), (1.0, 3.0)]), None);
    }
}
