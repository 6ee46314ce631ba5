//! BVH benchmark: obvhs's binary BVH2 against its compressed 8-wide CWBVH, through
//! whitted's own queries (watertight triangle test, padded leaf boxes, error-bound ray
//! offsets), on one glTF scene.
//!
//! For each tree kind and build preset (Fast, Medium, High) it measures
//!
//! - build time (`Accel::stats().build_time`, the whole build in a rayon pool of
//!   `--threads` threads, triangle gathering and leaf remapping included);
//! - primary rays/s: `Accel::closest_hit` for one ray through each pixel centre of the
//!   scene's first camera (a framing camera when it has none), on one thread and with
//!   rayon over image rows on `--threads` threads;
//! - shadow rays/s: `Accel::is_occluded` (the integrator's `Accel::occluder` without its
//!   counts: the same traversal) from each primary hit toward the first point or spot
//!   light (else along the first light, which is directional when the scene has no
//!   lights and whitted adds its default), the rays the integrator traces: normals turned
//!   as it turns them, from `Accel::shadow_point` through the same `SpawnPoint` code,
//!   only where the light is on the lit side of the shading normal, and for a light
//!   behind the facet from the viewer's side, unless the line crosses the facet itself;
//! - primary + shadow: the two passes together, the ray casting of a one-sample render
//!   of a scene without mirrors; with the build added, on `--threads` threads, that
//!   whole render (whitted renders one sample on every core by default).
//!
//! The two kinds are run interleaved, `--runs` times, and every figure is printed as the
//! median with the min–max spread in parentheses; a second table gives the per-run ratio
//! of each CwBvh time to the Bvh2 time just before it, which cancels much of the load
//! that other processes put on a shared machine.
//!
//! Every variant must find the same closest `t` (or miss) at every pixel as the first,
//! and the same shadow-ray answer wherever it hit the same triangle; a difference is
//! printed on stderr as MISMATCH with its pixels. A hit on another triangle at the same
//! `t` (a ray through a shared edge or coincident faces) is a tie and is only noted.
//!
//! ```text
//! CARGO_TARGET_DIR=/tmp/bench-target cargo run --release --example bvh_bench -- \
//!     FILE.gltf [--width 640 --height 480 --runs 5 --threads 2]
//! ```

use std::path::PathBuf;
use std::time::Instant;

use clap::Parser;
use rayon::prelude::*;
use whitted_analysis::bench::shadow_ray;
use whitted_geometry::{Accel, BvhKind, BvhQuality, Hit, Ray};
use whitted_shading::Emitter;

#[derive(Parser)]
struct Args {
    /// A glTF 2.0 file (.gltf or .glb).
    file: PathBuf,
    #[arg(long, default_value_t = 640)]
    width: u32,
    #[arg(long, default_value_t = 480)]
    height: u32,
    /// Measurements of each kind and preset; the table shows their median and spread.
    #[arg(long, default_value_t = 5)]
    runs: usize,
    /// Threads for the build and the parallel passes.
    #[arg(long, default_value_t = 2)]
    threads: usize,
}

const KINDS: [BvhKind; 4] = [BvhKind::Bvh2, BvhKind::CwBvh, BvhKind::Wide4, BvhKind::Wide8];
const QUALITIES: [BvhQuality; 3] = [BvhQuality::Fast, BvhQuality::Medium, BvhQuality::High];

/// One measurement of one kind and preset: wall times in seconds.
#[derive(Clone, Copy, Default)]
struct Sample {
    build: f64,
    primary_1t: f64,
    primary_nt: f64,
    shadow_1t: f64,
    shadow_nt: f64,
}

/// `(mesh, triangle, t, smallest barycentric)` of a pixel's closest hit.
type PixelHit = (u32, u32, f32, f32);

/// What a kind found, to check both kinds agree.
struct Found {
    hits: Vec<Option<PixelHit>>,
    /// Per pixel: whether its shadow ray was blocked, `None` without a shadow ray.
    occluded: Vec<Option<bool>>,
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    anyhow::ensure!(args.width > 0 && args.height > 0 && args.runs > 0 && args.threads > 0, "sizes must be positive");
    let mut scene = whitted::scene::gltf::load(&args.file)?;
    let aspect = args.width as f32 / args.height as f32;
    whitted::job::fill_in_defaults(&mut scene, aspect)?;
    let camera = scene.cameras[0].clone();
    let light = scene.lights.iter().find(|l| l.position().is_some()).unwrap_or(&scene.lights[0]).clone();
    let meshes = std::mem::take(&mut scene.meshes);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(args.threads).build()?;

    let (w, h) = (args.width as usize, args.height as usize);
    let rays: Vec<Ray> = (0..w * h)
        .map(|i| camera.ray(((i % w) as f32 + 0.5) / w as f32, ((i / w) as f32 + 0.5) / h as f32, aspect))
        .collect();
    let mut hits: Vec<Option<Hit>> = vec![None; rays.len()];

    let light_kind = match light.emitter {
        Emitter::Point { .. } => "point",
        Emitter::Spot { .. } => "spot",
        Emitter::Directional { .. } => "directional",
    };
    let mut samples = vec![Vec::new(); KINDS.len() * QUALITIES.len()];
    let mut counts = vec![(0, 0, 0); KINDS.len() * QUALITIES.len()];
    let mut reported = vec![false; KINDS.len() * QUALITIES.len()];
    let mut reference: Option<(BvhKind, BvhQuality, Found)> = None;
    let mut tree = None;
    for _ in 0..args.runs {
        for (qi, &quality) in QUALITIES.iter().enumerate() {
            for (ki, &kind) in KINDS.iter().enumerate() {
                let meshes = meshes.clone();
                let accel = pool.install(|| Accel::build_with(meshes, kind, quality));
                tree.get_or_insert(accel.stats());
                let mut s = Sample { build: accel.stats().build_time.as_secs_f64(), ..Sample::default() };

                let start = Instant::now();
                for (hit, ray) in hits.iter_mut().zip(&rays) {
                    *hit = accel.closest_hit(ray);
                }
                s.primary_1t = start.elapsed().as_secs_f64();
                let start = Instant::now();
                pool.install(|| {
                    hits.par_chunks_mut(w).zip(rays.par_chunks(w)).for_each(|(hit_row, ray_row)| {
                        for (hit, ray) in hit_row.iter_mut().zip(ray_row) {
                            *hit = accel.closest_hit(ray);
                        }
                    })
                });
                s.primary_nt = start.elapsed().as_secs_f64();

                let shadow_rays: Vec<Option<Ray>> =
                    hits.iter().zip(&rays).map(|(hit, ray)| shadow_ray(&accel, &light, ray, hit.as_ref()?)).collect();
                let traced: Vec<Ray> = shadow_rays.iter().flatten().copied().collect();
                let start = Instant::now();
                let occluded: Vec<bool> = traced.iter().map(|r| accel.is_occluded(r)).collect();
                s.shadow_1t = start.elapsed().as_secs_f64();
                let start = Instant::now();
                let occluded_nt: Vec<bool> = pool.install(|| traced.par_iter().map(|r| accel.is_occluded(r)).collect());
                s.shadow_nt = start.elapsed().as_secs_f64();
                assert!(occluded == occluded_nt, "one thread and {} threads disagree", args.threads);

                let mut blocked = occluded.into_iter();
                let found = Found {
                    hits: hits
                        .iter()
                        .map(|h| h.map(|h| (h.mesh, h.triangle, h.t, h.barycentrics.into_iter().fold(1.0, f32::min))))
                        .collect(),
                    occluded: shadow_rays.iter().map(|r| r.and_then(|_| blocked.next())).collect(),
                };
                let slot = qi * KINDS.len() + ki;
                counts[slot] = (
                    found.hits.iter().flatten().count(),
                    found.occluded.iter().flatten().count(),
                    found.occluded.iter().filter(|&&o| o == Some(true)).count(),
                );
                match &reference {
                    None => reference = Some((kind, quality, found)),
                    Some((rk, rq, r)) => compare(w, (*rk, *rq, r), (kind, quality, &found), &mut reported),
                }
                samples[slot].push(s);
            }
        }
    }

    let tree = tree.expect("at least one run");
    println!(
        "{}: {} of {} triangles in the tree ({} degenerate), {} meshes; {w}x{h} primary rays from camera \"{}\"; shadow rays toward the {light_kind} light; {} runs, {} threads\n",
        scene.name,
        tree.n_triangles,
        meshes.iter().map(|m| m.n_triangles()).sum::<usize>(),
        tree.n_degenerate,
        meshes.len(),
        camera.name,
        args.runs,
        args.threads
    );
    println!(
        "| kind | preset | build ms | primary Mrays/s, 1 thread | primary Mrays/s, {n} threads | shadow Mrays/s, 1 thread | shadow Mrays/s, {n} threads | primary + shadow ms, 1 thread | primary + shadow ms, {n} threads | primary hits | shadow rays | occluded |",
        n = args.threads
    );
    println!("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let n_primary = rays.len() as f64 / 1e6;
    for (qi, quality) in QUALITIES.iter().enumerate() {
        for (ki, kind) in KINDS.iter().enumerate() {
            let slot = qi * KINDS.len() + ki;
            let (n_hits, n_shadow, n_occluded) = counts[slot];
            let n_shadow_m = n_shadow as f64 / 1e6;
            let col = |f: &dyn Fn(&Sample) -> f64, digits| summary(samples[slot].iter().map(f).collect(), digits);
            println!(
                "| {kind:?} | {quality:?} | {} | {} | {} | {} | {} | {} | {} | {n_hits} | {n_shadow} | {n_occluded} |",
                col(&|s| s.build * 1e3, 1),
                col(&|s| n_primary / s.primary_1t, 2),
                col(&|s| n_primary / s.primary_nt, 2),
                col(&|s| n_shadow_m / s.shadow_1t, 2),
                col(&|s| n_shadow_m / s.shadow_nt, 2),
                col(&|s| (s.primary_1t + s.shadow_1t) * 1e3, 1),
                col(&|s| (s.primary_nt + s.shadow_nt) * 1e3, 1),
            );
        }
    }

    // Each Bvh2 measurement and the CwBvh one right after it ran under much the same
    // load, so their ratio is steadier than either figure.
    println!(
        "\nCwBvh speed-up over Bvh2: Bvh2 time / CwBvh time per run, median (min–max; runs in which CwBvh was faster):\n\n\
         | preset | build | primary, 1 thread | primary, {n} threads | shadow, 1 thread | shadow, {n} threads | primary + shadow, 1 thread | primary + shadow, {n} threads | build + primary + shadow, {n} threads |\n\
         |---|---:|---:|---:|---:|---:|---:|---:|---:|",
        n = args.threads
    );
    for (qi, quality) in QUALITIES.iter().enumerate() {
        let (bvh2, cwbvh) = (&samples[qi * KINDS.len()], &samples[qi * KINDS.len() + 1]);
        let ratio = |f: fn(&Sample) -> f64| {
            let r: Vec<f64> = bvh2.iter().zip(cwbvh).map(|(a, b)| f(a) / f(b)).collect();
            let faster = r.iter().filter(|&&r| r > 1.0).count();
            let s = summary(r, 2);
            format!("{}; {faster}/{})", &s[..s.len() - 1], bvh2.len())
        };
        println!(
            "| {quality:?} | {} | {} | {} | {} | {} | {} | {} | {} |",
            ratio(|s| s.build),
            ratio(|s| s.primary_1t),
            ratio(|s| s.primary_nt),
            ratio(|s| s.shadow_1t),
            ratio(|s| s.shadow_nt),
            ratio(|s| s.primary_1t + s.shadow_1t),
            ratio(|s| s.primary_nt + s.shadow_nt),
            ratio(|s| s.build + s.primary_nt + s.shadow_nt),
        );
    }
    Ok(())
}

/// `median (min–max)`.
fn summary(mut v: Vec<f64>, digits: usize) -> String {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let median = if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) };
    format!("{median:.digits$} ({:.digits$}–{:.digits$})", v[0], v[n - 1])
}

type Variant<'a> = (BvhKind, BvhQuality, &'a Found);

/// Prints how a variant's hits differ from the reference's: every time for a bug, once
/// per variant for ties. A hit on another triangle at the same `t` is a tie (a ray
/// through a shared edge, where the smallest barycentric is 0, or through coincident
/// faces), which the traversal order may break either way; anything else is a bug.
fn compare(width: usize, (ak, aq, a): Variant, (bk, bq, b): Variant, reported: &mut [bool]) {
    let slot =
        QUALITIES.iter().position(|&q| q == bq).unwrap() * KINDS.len() + KINDS.iter().position(|&k| k == bk).unwrap();
    let t_of = |h: Option<PixelHit>| h.map(|h| h.2.to_bits());
    let n = a.hits.len();
    let wrong: Vec<usize> = (0..n).filter(|&i| t_of(a.hits[i]) != t_of(b.hits[i])).collect();
    let ties: Vec<usize> = (0..n).filter(|&i| a.hits[i] != b.hits[i] && t_of(a.hits[i]) == t_of(b.hits[i])).collect();
    // Shadow rays can be compared only where the primary hit is the same.
    let shadow_wrong: Vec<usize> =
        (0..n).filter(|&i| a.hits[i] == b.hits[i] && a.occluded[i] != b.occluded[i]).collect();
    let bug = !(wrong.is_empty() && shadow_wrong.is_empty());
    if !bug && (ties.is_empty() || reported[slot]) {
        return;
    }
    reported[slot] = true;
    eprintln!(
        "{}: {bk:?}/{bq:?} against {ak:?}/{aq:?}: {} primary rays differ in t or hit/miss, {} shadow rays differ, {} ties (same t, other triangle)",
        if bug { "MISMATCH" } else { "note" },
        wrong.len(),
        shadow_wrong.len(),
        ties.len()
    );
    let examples = if bug { [wrong, shadow_wrong].concat() } else { ties };
    for &i in examples.iter().take(if bug { 5 } else { 2 }) {
        eprintln!(
            "  pixel ({}, {}): (mesh, triangle, t, min barycentric) {:?} occluded {:?} vs {:?} occluded {:?}",
            i % width,
            i / width,
            a.hits[i],
            a.occluded[i],
            b.hits[i],
            b.occluded[i]
        );
    }
}
