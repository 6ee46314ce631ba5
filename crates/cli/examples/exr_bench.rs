//! EXR writing benchmark: one render of a scene, then its EXR encoded with every
//! compression `--exr-compression` offers, in float32 and float16, with the default
//! layers and with beauty alone; median encode time of `--runs` runs and the file size.
//! Encoding runs in a pool of `--threads` threads (the exr crate compresses blocks in
//! parallel). Each file is decoded again (by the exr crate) to count its channels.
//!
//! ```text
//! cargo run --release --example exr_bench -- FILE.glb [--width 1280 --height 720 --runs 5 --threads 2]
//! ```

use std::path::PathBuf;
use std::time::Instant;

use clap::Parser;
use whitted::job::{self, Job, SceneSource};
use whitted::output::{
    Provenance,
    exr::{self, Aov, ExrCompression, ExrOptions},
};

#[derive(Parser)]
struct Args {
    file: PathBuf,
    #[arg(long, default_value_t = 1280)]
    width: u32,
    #[arg(long, default_value_t = 720)]
    height: u32,
    #[arg(long, default_value_t = 5)]
    runs: usize,
    #[arg(long, default_value_t = 2)]
    threads: usize,
}

const METHODS: [ExrCompression; 5] =
    [ExrCompression::None, ExrCompression::Rle, ExrCompression::Zips, ExrCompression::Zip, ExrCompression::Piz];

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let mut render_job = Job::new(SceneSource::File(args.file.clone()), vec![PathBuf::from("x.exr")]);
    render_job.width = Some(args.width);
    render_job.height = Some(args.height);
    let mut prepared = job::prepare(&render_job)?;
    let pool = job::thread_pool(args.threads)?;
    let rendered = pool.install(|| {
        let accel = job::build_accel(&mut prepared.scene, render_job.bvh);
        job::render(&prepared, &accel, &())
    });
    let film = &rendered.film;
    let provenance = Provenance::new("exr_bench");
    println!(
        "{}: {}x{}, {} runs, {} threads; encode time median (min-max), size\n",
        prepared.scene.name, film.width, film.height, args.runs, args.threads
    );
    println!("| layers | precision | compression | channels | encode s | MB | MB/s of raw data |");
    println!("|---|---|---|---:|---:|---:|---:|");
    for (layers, aovs) in [("default", Aov::default_set()), ("beauty only", Vec::new())] {
        for half in [false, true] {
            for method in METHODS {
                let options = ExrOptions { aovs: aovs.clone(), half, compression: method };
                let mut times = Vec::new();
                let mut bytes = Vec::new();
                for _ in 0..args.runs {
                    let start = Instant::now();
                    bytes = pool.install(|| exr::encode(film, &options, &provenance))?;
                    times.push(start.elapsed().as_secs_f64());
                }
                let scratch = std::env::temp_dir().join(format!("exr_bench_{}.exr", std::process::id()));
                std::fs::write(&scratch, &bytes)?;
                let image = ::exr::prelude::read_first_flat_layer_from_file(&scratch)?;
                std::fs::remove_file(&scratch)?;
                let channels = image.layer_data.channel_data.list.len();
                let raw = (film.width * film.height) as f64 * channels as f64 * if half { 2.0 } else { 4.0 };
                times.sort_by(f64::total_cmp);
                let median = times[times.len() / 2];
                println!(
                    "| {layers} | {} | {method:?} | {channels} | {median:.3} ({:.3}-{:.3}) | {:.1} | {:.0} |",
                    if half { "f16" } else { "f32" },
                    times[0],
                    times[times.len() - 1],
                    bytes.len() as f64 / 1e6,
                    raw / median / 1e6
                );
            }
        }
    }
    Ok(())
}
