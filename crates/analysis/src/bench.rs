//! `whitted bench`: what a scene costs, phase by phase, as medians of several runs.
//!
//! Per scene and run: loading the file, building the BVH (on the most threads asked
//! for), and at each thread count three passes over the image:
//!
//! - **primary**: one closest-hit query through each pixel center of the first camera;
//! - **shadow**: from each primary hit, the shadow ray toward every light that the
//!   integrator would trace (built by [`shadow_ray`], the integrator's rules), as
//!   occlusion queries;
//! - **frame**: the renderer's own render of the whole image at the default settings
//!   (1 spp, `--max-depth` 5), shading and film included.
//!
//! Then once per run the EXR with the default layers is written to a scratch file, timed.
//! Rays per second are rays over the pass's wall time. The memory figures are what the
//! BVH structure holds ([`whitted_geometry::MemoryStats`]), per triangle in the tree.

use std::path::Path;
use std::time::Instant;

use rayon::prelude::*;
use whitted::job::{self, Job, SceneSource};
use whitted::{Error, integrator::Counters};
use whitted_geometry::{Accel, BvhQuality, Hit, MemoryStats, Ray, SpawnPoint};
use whitted_shading::Light;

/// What to measure.
#[derive(Clone, Debug)]
pub struct Plan {
    pub width: u32,
    pub height: u32,
    /// Runs per scene; every figure is their median.
    pub runs: usize,
    /// Thread counts to measure the passes at, e.g. `[1, 2]`.
    pub threads: Vec<usize>,
    pub bvh: BvhQuality,
}

/// One pass at one thread count: its median time and the rays it traced.
#[derive(Clone, Debug, PartialEq)]
pub struct Pass {
    pub threads: usize,
    /// Wall time of each run, seconds.
    pub seconds: Vec<f64>,
    pub rays: u64,
}

impl Pass {
    pub fn median(&self) -> f64 {
        median(&self.seconds)
    }

    /// Millions of rays per second at the median time.
    pub fn mrays_per_s(&self) -> f64 {
        self.rays as f64 / self.median() / 1e6
    }
}

/// A scene's measurements.
#[derive(Clone, Debug)]
pub struct SceneBench {
    pub name: String,
    pub width: u32,
    pub height: u32,
    /// Triangles in the tree (after degenerate ones and copies are left out).
    pub triangles: usize,
    pub lights: usize,
    pub load: Vec<f64>,
    pub build: Vec<f64>,
    pub build_threads: usize,
    pub memory: MemoryStats,
    pub primary: Vec<Pass>,
    pub shadow: Vec<Pass>,
    pub frame: Vec<Pass>,
    /// The frame's counters (the same every run).
    pub frame_counters: Counters,
    pub exr_write: Vec<f64>,
    pub exr_bytes: u64,
}

/// The median of `v` (0 for none).
pub fn median(v: &[f64]) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    match v.len() {
        0 => 0.0,
        n if n % 2 == 1 => v[n / 2],
        n => 0.5 * (v[n / 2 - 1] + v[n / 2]),
    }
}

/// Measures one scene. `scratch` is a folder for the EXR written each run.
///
/// # Errors
/// The scene's load error; a failed thread pool or EXR write.
pub fn bench_scene(source: &SceneSource, plan: &Plan, scratch: &Path) -> Result<SceneBench, Error> {
    let exr_path = scratch.join("whitted-bench.exr");
    let mut bench_job = Job::new(source.clone(), vec![exr_path.clone()]);
    bench_job.width = Some(plan.width);
    bench_job.height = Some(plan.height);
    bench_job.bvh = plan.bvh;
    let most = plan.threads.iter().copied().max().unwrap_or(1);
    let pools: Vec<(usize, rayon::ThreadPool)> =
        plan.threads.iter().map(|&t| job::thread_pool(t).map(|p| (t, p))).collect::<Result<_, _>>()?;
    let build_pool = job::thread_pool(most)?;
    let mut out: Option<SceneBench> = None;
    for _ in 0..plan.runs.max(1) {
        let mut prepared = job::prepare(&bench_job)?;
        let load = prepared.load_time.as_secs_f64();
        let start = Instant::now();
        let accel = build_pool.install(|| job::build_accel(&mut prepared.scene, plan.bvh));
        let build = start.elapsed().as_secs_f64();
        let (w, h) = (prepared.film.width as usize, prepared.film.height as usize);
        let aspect = w as f32 / h as f32;
        let rays: Vec<Ray> = (0..w * h)
            .map(|i| prepared.camera.ray(((i % w) as f32 + 0.5) / w as f32, ((i / w) as f32 + 0.5) / h as f32, aspect))
            .collect();
        let b = out.get_or_insert_with(|| SceneBench {
            name: prepared.scene.name.clone(),
            width: w as u32,
            height: h as u32,
            triangles: accel.stats().n_triangles,
            lights: prepared.scene.lights.len(),
            load: Vec::new(),
            build: Vec::new(),
            build_threads: most,
            memory: accel.memory(),
            primary: plan.threads.iter().map(|&t| Pass { threads: t, seconds: Vec::new(), rays: 0 }).collect(),
            shadow: plan.threads.iter().map(|&t| Pass { threads: t, seconds: Vec::new(), rays: 0 }).collect(),
            frame: plan.threads.iter().map(|&t| Pass { threads: t, seconds: Vec::new(), rays: 0 }).collect(),
            frame_counters: Counters::default(),
            exr_write: Vec::new(),
            exr_bytes: 0,
        });
        b.load.push(load);
        b.build.push(build);
        let mut rendered = None;
        for (i, (threads, pool)) in pools.iter().enumerate() {
            let start = Instant::now();
            let hits: Vec<Option<Hit>> = pool.install(|| rays.par_iter().map(|r| accel.closest_hit(r)).collect());
            b.primary[i].seconds.push(start.elapsed().as_secs_f64());
            b.primary[i].rays = rays.len() as u64;

            let shadow_rays: Vec<Ray> = hits
                .iter()
                .zip(&rays)
                .filter_map(|(hit, ray)| Some((hit.as_ref()?, ray)))
                .flat_map(|(hit, ray)| prepared.scene.lights.iter().filter_map(|l| shadow_ray(&accel, l, ray, hit)))
                .collect();
            let start = Instant::now();
            let blocked = pool.install(|| shadow_rays.par_iter().filter(|r| accel.is_occluded(r)).count());
            b.shadow[i].seconds.push(start.elapsed().as_secs_f64());
            b.shadow[i].rays = shadow_rays.len() as u64;
            std::hint::black_box(blocked);

            let r = pool.install(|| job::render(&prepared, &accel, &()));
            b.frame[i].seconds.push(r.render_time.as_secs_f64());
            b.frame[i].rays = r.counters.total_rays();
            b.frame_counters = r.counters;
            debug_assert_eq!(*threads, b.frame[i].threads);
            rendered = Some(r);
        }
        if let Some(r) = rendered {
            let start = Instant::now();
            job::finish(&bench_job, &prepared, accel.stats(), &r, &())?;
            b.exr_write.push(start.elapsed().as_secs_f64());
            b.exr_bytes = std::fs::metadata(&exr_path).map(|m| m.len()).unwrap_or(0);
        }
    }
    let _ = std::fs::remove_file(&exr_path);
    Ok(out.expect("at least one run"))
}

/// The shadow ray the integrator would trace from `hit` toward `light` (its `t_max` is
/// the query's), or `None` where it traces none: the light is behind the shaded
/// surface, or behind the facet across the facet itself (settled without a ray).
/// The normals are turned as the integrator turns them; the ray is spawned by the same
/// code, [`SpawnPoint`].
pub fn shadow_ray(accel: &Accel, light: &Light, ray: &Ray, hit: &Hit) -> Option<Ray> {
    let to_viewer = -ray.direction.normalize();
    let geometric_normal =
        if hit.geometric_normal.dot(hit.shading_normal) < 0.0 { -hit.geometric_normal } else { hit.geometric_normal };
    let sign = if geometric_normal.dot(to_viewer) < 0.0 { -1.0 } else { 1.0 };
    let geometric_normal = geometric_normal * sign;
    let mut normal = hit.shading_normal * sign;
    if normal.dot(to_viewer) <= 0.0 {
        normal = geometric_normal;
    }
    let sample = light.sample(hit.point)?;
    if normal.dot(sample.to_light) <= 0.0 {
        return None;
    }
    let (point, error) = accel.shadow_point(hit, sign);
    let from = SpawnPoint { point, error, geometric_normal };
    let behind = geometric_normal.dot(sample.to_light) <= 0.0;
    if behind {
        let toward = light.position().map_or(sample.to_light, |position| position - point);
        if accel.crosses_own_triangle(hit, point, toward) {
            return None;
        }
    }
    let side = if behind { geometric_normal } else { sample.to_light };
    Some(match light.position() {
        Some(position) => from.spawn_ray_to(side, position),
        None => from.spawn_ray_from_side(side, sample.to_light),
    })
}

impl SceneBench {
    pub fn json(&self) -> serde_json::Value {
        let pass = |p: &Pass| {
            serde_json::json!({"threads": p.threads, "seconds": p.seconds, "median_s": p.median(),
                               "rays": p.rays, "mrays_per_s": p.mrays_per_s()})
        };
        let build = median(&self.build);
        serde_json::json!({
            "scene": self.name,
            "resolution": [self.width, self.height],
            "triangles": self.triangles,
            "lights": self.lights,
            "load_s": self.load,
            "build_s": self.build,
            "build_threads": self.build_threads,
            "build_mtris_per_s": self.triangles as f64 / build / 1e6,
            "memory_bytes": {"tree": self.memory.tree, "leaf_triangles": self.memory.leaf_triangles,
                             "meshes": self.memory.meshes, "total": self.memory.total()},
            "bytes_per_triangle": self.memory.total() as f64 / self.triangles.max(1) as f64,
            "primary": self.primary.iter().map(pass).collect::<Vec<_>>(),
            "shadow": self.shadow.iter().map(pass).collect::<Vec<_>>(),
            "frame": self.frame.iter().map(pass).collect::<Vec<_>>(),
            "frame_rays": {"primary": self.frame_counters.primary_rays, "shadow": self.frame_counters.shadow_rays,
                           "reflection": self.frame_counters.reflection_rays},
            "exr_write_s": self.exr_write,
            "exr_bytes": self.exr_bytes,
        })
    }
}

/// The Markdown table of `benches`: one row per scene, medians.
pub fn table(benches: &[SceneBench]) -> String {
    let Some(first) = benches.first() else { return String::new() };
    let threads: Vec<usize> = first.frame.iter().map(|p| p.threads).collect();
    let per = |what: &str| threads.iter().map(|t| format!("{what} {t}T")).collect::<Vec<_>>().join(" | ");
    let mut out = format!(
        "| scene | triangles | load s | build s ({}T) | build Mtris/s | bytes/tri | {} | {} | {} | EXR write s | scaling {} |\n",
        first.build_threads,
        per("primary Mrays/s"),
        per("shadow Mrays/s"),
        per("frame s"),
        threads.iter().map(|t| format!("{t}T")).collect::<Vec<_>>().join("/"),
    );
    out.push_str(&format!("|---|{}\n", "---:|".repeat(7 + 3 * threads.len())));
    for b in benches {
        let build = median(&b.build);
        let col = |passes: &[Pass], f: &dyn Fn(&Pass) -> String| passes.iter().map(f).collect::<Vec<_>>().join(" | ");
        let scaling = match (b.frame.first(), b.frame.last()) {
            (Some(a), Some(z)) if b.frame.len() > 1 => format!("{:.2}x", a.median() / z.median()),
            _ => "-".into(),
        };
        out.push_str(&format!(
            "| {} | {} | {:.3} | {:.3} | {:.2} | {:.0} | {} | {} | {} | {:.3} | {} |\n",
            b.name.rsplit('/').next().unwrap_or(&b.name),
            b.triangles,
            median(&b.load),
            build,
            b.triangles as f64 / build / 1e6,
            b.memory.total() as f64 / b.triangles.max(1) as f64,
            col(&b.primary, &|p| format!("{:.2}", p.mrays_per_s())),
            col(&b.shadow, &|p| format!("{:.2}", p.mrays_per_s())),
            col(&b.frame, &|p| format!("{:.3}", p.median())),
            median(&b.exr_write),
            scaling,
        ));
    }
    out
}

/// How a tree's answers compare with testing every triangle ([`check_traversal`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Agreement {
    pub primary_rays: u64,
    /// Primary rays whose closest `t` (or hit against miss) differs from brute force's.
    pub primary_mismatches: u64,
    /// Primary rays with the same `t` on another triangle (a ray through a shared edge).
    pub primary_ties: u64,
    pub shadow_rays: u64,
    /// Shadow rays the tree calls blocked and brute force clear, or the other way.
    pub shadow_mismatches: u64,
}

/// Every primary ray of a `width x height` image of the scene's first camera, and every
/// shadow ray the integrator's rules make from their hits toward every light, asked of
/// the tree of `kind` and of [`Accel::closest_hit_brute_force`] /
/// [`Accel::is_occluded_brute_force`]. Costs rays times triangles.
///
/// # Errors
/// The scene's load error.
pub fn check_traversal(
    source: &SceneSource,
    (width, height): (u32, u32),
    kind: whitted_geometry::BvhKind,
) -> Result<Agreement, Error> {
    let mut check_job = Job::new(source.clone(), Vec::new());
    check_job.width = Some(width);
    check_job.height = Some(height);
    let mut prepared = job::prepare(&check_job)?;
    let accel = Accel::build_with(std::mem::take(&mut prepared.scene.meshes), kind, BvhQuality::Medium);
    let (w, h) = (width as usize, height as usize);
    let aspect = w as f32 / h as f32;
    let camera = &prepared.camera;
    let lights = &prepared.scene.lights;
    let per_pixel: Vec<Agreement> = (0..w * h)
        .into_par_iter()
        .map(|i| {
            let ray = camera.ray(((i % w) as f32 + 0.5) / w as f32, ((i / w) as f32 + 0.5) / h as f32, aspect);
            let (tree, brute) = (accel.closest_hit(&ray), accel.closest_hit_brute_force(&ray));
            let mut a = Agreement { primary_rays: 1, ..Agreement::default() };
            match (&tree, &brute) {
                (Some(x), Some(y)) if x.t.to_bits() == y.t.to_bits() => {
                    a.primary_ties += u64::from((x.mesh, x.triangle) != (y.mesh, y.triangle));
                }
                (None, None) => {}
                _ => a.primary_mismatches += 1,
            }
            // Shadow rays from the tree's hit, where both found the same triangle.
            if let (Some(x), Some(y)) = (&tree, &brute)
                && (x.mesh, x.triangle) == (y.mesh, y.triangle)
            {
                for light in lights {
                    if let Some(shadow) = shadow_ray(&accel, light, &ray, x) {
                        a.shadow_rays += 1;
                        a.shadow_mismatches +=
                            u64::from(accel.is_occluded(&shadow) != accel.is_occluded_brute_force(&shadow));
                    }
                }
            }
            a
        })
        .collect();
    Ok(per_pixel.iter().fold(Agreement::default(), |s, a| Agreement {
        primary_rays: s.primary_rays + a.primary_rays,
        primary_mismatches: s.primary_mismatches + a.primary_mismatches,
        primary_ties: s.primary_ties + a.primary_ties,
        shadow_rays: s.shadow_rays + a.shadow_rays,
        shadow_mismatches: s.shadow_mismatches + a.shadow_mismatches,
    }))
}
