//! The command line: flags, and what each command prints. `whitted` alone renders the
//! built-in Cornell box to `whitted.png`; `whitted render SCENE` renders a glTF file.
//! The option enums are the libraries' own (their `clap` feature derives `ValueEnum`),
//! and the options that several commands share are flattened from one struct each.

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::{Args, Parser, Subcommand};
use whitted::film::Region;
use whitted::integrator::{Ambient, DEFAULT_AO_SAMPLES, Frequency, MAX_DEPTH, MIN_THROUGHPUT, Settings, ShadowRule};
use whitted::job::{self, Job, Part, SceneSource};
use whitted::output::{
    Display, Exposure,
    exr::{Aov, ExrCompression, ExrOptions},
    png::ToneMap,
};
use whitted::sampler::Sampler;
use whitted_analysis::{compare, diff, study};
use whitted_geometry::BvhQuality;
use whitted_shading::{Cone, Falloff, Model, Rgb};

use crate::exit::{Differs, Usage};
use crate::progress::Terminal;

/// whitted: a CPU ray tracer for Phong local lighting and Whitted mirror reflections.
///
/// Without a command, renders the built-in Cornell box (a mirror sphere and a Phong
/// sphere under a point light) to whitted.png.
#[derive(Parser, Debug)]
#[command(name = "whitted", version, about, long_about)]
pub struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Render a glTF 2.0 scene (.gltf or .glb) to EXR and/or PNG.
    Render(RenderArgs),
    /// Render a scene at two (or more) bounce limits with one BVH: the EXRs, their
    /// difference, a side-by-side PNG, and what the mirror bounces add.
    Compare(CompareArgs),
    /// Measure error against run time: render a sweep of settings (spp per sampler,
    /// depth, BVH quality), compare each image with a reference, and write study.csv,
    /// study.json, study.svg/png and study.md.
    Study(StudyArgs),
    /// Compare two EXR files: RMSE, relative MSE, PSNR and max error, per channel and
    /// overall (the metrics of OpenImageIO's idiff; B is the reference).
    Diff(DiffArgs),
    /// Measure what scenes cost: load, BVH build (triangles per second, bytes per
    /// triangle), primary and shadow rays per second, the frame's render time at each
    /// thread count and the EXR write, medians of several runs (docs/performance.md).
    Bench(BenchArgs),
    /// Print what a glTF file holds and how whitted will read it: meshes, materials and
    /// their Phong mapping, lights in the file's units and in watts, cameras, textures,
    /// extensions honoured or ignored, the notes, and what a render adds (docs/info.md).
    Info(InfoArgs),
    /// Join the regions or tiles of a render (`render --region`, `--tile`) into the whole
    /// image, every layer; refuse parts of other scenes, settings or seeds, and report
    /// missing or overlapping tiles and frames (docs/farm.md).
    Merge(MergeArgs),
    /// List what a folder of parts and frames lacks or holds inconsistently: missing
    /// tiles, gaps and overlaps, missing frames, parts of other renders, partial images
    /// (docs/farm.md). Exit 1 when anything is.
    Check(CheckArgs),
}

#[derive(Args, Debug, Clone)]
struct InfoArgs {
    /// The scene: a .gltf or .glb file.
    scene: PathBuf,
}

#[derive(Args, Debug, Clone)]
struct BenchArgs {
    /// Scenes: .gltf or .glb files.
    scenes: Vec<PathBuf>,
    /// Also generated terrains of about these many triangles each (e.g. 1e3,1e5,1e7),
    /// written as .glb files into DIR/generated/ and measured like the files.
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    generated: Vec<f64>,
    #[arg(long, default_value_t = 1920)]
    width: u32,
    #[arg(long, default_value_t = 1080)]
    height: u32,
    /// Runs per scene; each figure is their median.
    #[arg(long, default_value_t = 5)]
    runs: usize,
    /// Thread counts to measure the passes at.
    #[arg(long, value_name = "LIST", value_delimiter = ',', default_values_t = [1, 2])]
    threads: Vec<usize>,
    #[arg(long, value_enum, default_value_t = BvhQuality::Medium)]
    bvh: BvhQuality,
    /// Folder for bench.json, bench.md and the generated scenes.
    #[arg(short = 'o', long = "output", value_name = "DIR", default_value = "bench")]
    dir: PathBuf,
    /// Instead of timing: ask every primary and shadow ray of a --width x --height image
    /// of each tree kind and of a loop over all triangles, and report where they differ
    /// (costs rays times triangles: keep the image small for large scenes).
    #[arg(long)]
    check: bool,
}

#[derive(Args, Debug, Clone)]
struct DiffArgs {
    /// The image to measure.
    a: PathBuf,
    /// The reference.
    b: PathBuf,
    /// Which channels: empty for beauty R, G, B; `all`; a layer prefix such as `albedo`
    /// or `N`; or one channel such as `Z`.
    #[arg(long, default_value = "", value_name = "L")]
    layer: String,
    /// Write a false-color PNG of the per-pixel largest difference (black = none,
    /// white = the largest).
    #[arg(short, long, value_name = "HEAT.png")]
    output: Option<PathBuf>,
    /// Exit with status 6 when the overall RMSE is above X (for scripts).
    #[arg(long, value_name = "X", value_parser = parse_limit)]
    fail_above: Option<f64>,
}

#[derive(Args, Debug, Clone)]
struct RenderArgs {
    /// The scene: a .gltf (with external or embedded buffers) or .glb file.
    scene: PathBuf,

    /// Output file; .exr writes linear float32 with depth, normal and albedo layers,
    /// .png writes 8-bit sRGB after --exposure and --tonemap. Repeat to write several
    /// from one render. Default: the scene's name with .png, in the current folder.
    #[arg(short, long = "output", value_name = "OUT")]
    outputs: Vec<PathBuf>,

    /// Mirror and refraction bounces. 0 is local illumination only (Phong with shadows);
    /// each bounce adds kr times the light seen in the mirror direction and, through
    /// glass, the light refracted (docs/refraction.md).
    #[arg(long, default_value_t = MAX_DEPTH, value_name = "D")]
    max_depth: u32,

    /// EXR layers besides beauty R G B A, comma-separated: Z, N, P, albedo, ambient,
    /// diffuse, specular, reflection, bounce (bounce1..bounceK, one per mirror bounce),
    /// light (light0.ambient/diffuse/specular, ... one set per light), background,
    /// emission (glTF's emissive and unlit colors), local, material_id, instance_id,
    /// shadow (share of lights visible), dropped
    /// (recursion cut); or `all`. Default: all but P, the ids and light.
    #[arg(long, value_name = "LIST", value_delimiter = ',', value_parser = parse_aov)]
    aov: Vec<Vec<Aov>>,

    /// Write EXR channels as float16 instead of float32 (Z, P and the ids stay float32).
    #[arg(long)]
    half: bool,

    /// How EXR blocks are compressed (all lossless; size and time of each in
    /// docs/performance.md).
    #[arg(long, value_enum, value_name = "C", default_value_t = ExrCompression::default())]
    exr_compression: ExrCompression,

    /// Pose the scene at this time in seconds: every animation in the file (node
    /// translation, rotation, scale and morph weights, which move skins too) is sampled
    /// at T, clamped to its first and last keys. Default: the rest pose, nothing
    /// animated (docs/gltf-geometry.md).
    #[arg(long, value_name = "T", value_parser = parse_time, allow_negative_numbers = true)]
    time: Option<f64>,

    /// When the render stops early (--time-limit, or Ctrl-C / SIGTERM): write the rows
    /// rendered so far to every output, the others black with alpha 0, marked in the EXR
    /// header (whitted/partial). The exit code still says why it stopped (4, 130, 143). A
    /// second Ctrl-C stops at once, writing nothing.
    #[arg(long)]
    partial: bool,

    /// Render only these pixels, columns x0 to x1 and rows y0 to y1 (the ends excluded,
    /// from the top left). Each pixel and layer is what a whole render gives it; an EXR
    /// stores the region as its data window inside the whole image's display window, a
    /// PNG is the region alone. `whitted merge` joins regions (docs/farm.md).
    #[arg(long, value_name = "X0,Y0,X1,Y1", conflicts_with = "tile")]
    region: Option<Region>,

    /// Render tile I of N (1 to N): the image cut into N bands of whole rows, for N jobs
    /// of a farm (docs/farm.md). As --region otherwise.
    #[arg(long, value_name = "I/N", value_parser = parse_tile)]
    tile: Option<(u32, u32)>,

    /// Render frames A to B of the scene's animations, frame F posed at F / --fps
    /// seconds, each to the outputs with their run of '#' replaced by the frame number
    /// (out.####.exr: out.0001.exr; a name without '#' gets .#### before its extension).
    #[arg(long, value_name = "A-B", value_parser = parse_frames, conflicts_with = "time")]
    frames: Option<(u32, u32)>,

    /// Frames per second of --frames.
    #[arg(long, value_name = "F", default_value_t = 24.0, value_parser = parse_fps, requires = "frames")]
    fps: f64,

    #[command(flatten)]
    options: RenderOptions,
}

#[derive(Args, Debug, Clone)]
struct MergeArgs {
    /// The parts: EXR files of one render's regions or tiles (all layers), of one
    /// frame or, with a '#' run in -o, of several.
    #[arg(required = true)]
    parts: Vec<PathBuf>,
    /// The merged EXR; for parts of several frames, a name with a run of '#' for the
    /// frame number (full.####.exr).
    #[arg(short = 'o', long = "output", value_name = "FULL.exr")]
    output: PathBuf,
    /// With a '#' run in -o: the frames to merge, which must all have parts (parts of
    /// other frames are left out). Default: from the first to the last frame the parts'
    /// jobs rendered.
    #[arg(long, value_name = "A-B", value_parser = parse_frames)]
    frames: Option<(u32, u32)>,
}

#[derive(Args, Debug, Clone)]
struct CheckArgs {
    /// A folder of whitted's EXR parts and frames.
    dir: PathBuf,
    /// The frames the folder must hold. Default: from the first to the last frame its
    /// files' jobs rendered.
    #[arg(long, value_name = "A-B", value_parser = parse_frames)]
    frames: Option<(u32, u32)>,
}

#[derive(Args, Debug, Clone)]
struct CompareArgs {
    /// The scene: a .gltf or .glb file.
    scene: PathBuf,

    /// The bounce limits to render, comma-separated; the last is measured against the
    /// first.
    #[arg(long, value_name = "LIST", value_delimiter = ',', default_values_t = [0, 5])]
    depths: Vec<u32>,

    /// Folder for depthD.exr (one per depth), difference.exr (last minus first) and
    /// compare.png (side by side, with the false-color difference). Made if missing.
    /// Default: SCENE-compare in the current folder.
    #[arg(short = 'o', long = "output", value_name = "DIR")]
    dir: Option<PathBuf>,

    #[command(flatten)]
    options: RenderOptions,
}

#[derive(Args, Debug, Clone)]
struct StudyArgs {
    /// The scene: a .gltf or .glb file.
    scene: PathBuf,

    /// Sample counts to sweep (for each sampler); the first is also the spp of the depth
    /// and BVH sweeps.
    #[arg(long, value_name = "LIST", value_delimiter = ',', default_values_t = [1, 2, 4, 8, 16])]
    spp: Vec<u32>,

    /// Bounce limits to sweep, each measured against the converged recursion (1000
    /// bounces) at the same spp. Default: 0,1,2,3,4,6,8,12,16,24,32 when the scene has
    /// mirrors.
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    depth: Option<Vec<u32>>,

    /// BVH qualities to sweep (time changes, the image does not).
    #[arg(long, value_enum, value_name = "LIST", value_delimiter = ',', default_values_t = [BvhQuality::Fast, BvhQuality::Medium, BvhQuality::High])]
    bvh: Vec<BvhQuality>,

    /// Samplers to sweep over the spp list.
    #[arg(long, value_enum, value_name = "LIST", value_delimiter = ',', default_values_t = Sampler::ALL)]
    sampler: Vec<Sampler>,

    /// Run every combination of the lists instead of one axis at a time.
    #[arg(long)]
    grid: bool,

    /// Measure against this EXR (same size) instead of the closed form or a render.
    #[arg(long, value_name = "FILE.exr", conflicts_with = "reference_spp")]
    reference: Option<PathBuf>,

    /// Without --reference and without a closed form for the scene: the reference is a
    /// render at this many spp.
    #[arg(long, default_value_t = 256, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    reference_spp: u32,

    /// Timed runs per setting; the median time is reported.
    #[arg(long, default_value_t = 3, value_name = "N")]
    repeats: u32,

    /// Folder for the study's files (made if missing). Default: SCENE-study.
    #[arg(short = 'o', long = "output", value_name = "DIR")]
    dir: Option<PathBuf>,

    /// The bounce limit of the spp and BVH sweeps.
    #[arg(long, default_value_t = MAX_DEPTH, value_name = "D")]
    max_depth: u32,

    /// The sampler of the depth and BVH sweeps and of a rendered reference.
    #[arg(long = "base-sampler", value_enum, default_value_t = Sampler::Sobol, value_name = "S")]
    base_sampler: Sampler,

    #[command(flatten)]
    view: ViewOptions,
}

/// The options of every command that renders.
#[derive(Args, Debug, Clone)]
struct ViewOptions {
    /// Image width in pixels. Default: the scene's extras.whitted.width, else from the
    /// height and the camera's aspect ratio, else 640.
    #[arg(long, value_name = "W", allow_negative_numbers = true)]
    width: Option<u32>,

    /// Image height in pixels. Default: the scene's extras.whitted.height, else from the
    /// width and the camera's aspect ratio, else 480.
    #[arg(long, value_name = "H", allow_negative_numbers = true)]
    height: Option<u32>,

    /// Which camera to look through: the index among the scene's camera nodes, in the
    /// order of the node graph. A scene without cameras gets one that frames it.
    #[arg(long, default_value_t = 0, value_name = "I", allow_negative_numbers = true)]
    camera: usize,

    /// Worker threads; 0 uses every core. The image does not depend on it.
    #[arg(long, default_value_t = 0, value_name = "N", allow_negative_numbers = true)]
    threads: usize,

    /// Seed of the sample pattern (images with the same seed are identical).
    #[arg(long, default_value_t = 0, value_name = "S")]
    seed: u64,

    /// Print only the summary line: no notes, no progress bar.
    #[arg(short, long)]
    quiet: bool,

    /// Refuse a render whose memory estimate (scene, BVH, film and layers, encoding) is
    /// above this, before it allocates: a size such as 8G, 512M or 1.5G (binary units),
    /// or `none`. Default: three quarters of this machine's memory (or of the cgroup's
    /// limit, when lower). docs/reliability.md.
    #[arg(long, value_name = "SIZE|none", value_parser = parse_memory)]
    max_memory: Option<MemoryLimit>,
}

/// `--max-memory`: bytes, or no limit.
#[derive(Clone, Copy, Debug, PartialEq)]
enum MemoryLimit {
    Bytes(u64),
    None,
}

/// `--max-memory`: a number with an optional K, M, G or T (powers of 1024), or `none`.
fn parse_memory(text: &str) -> Result<MemoryLimit, String> {
    if text == "none" {
        return Ok(MemoryLimit::None);
    }
    let t = text.trim().trim_end_matches(['B', 'b']).trim_end_matches(['i', 'I']);
    let (number, shift) = match t.char_indices().last() {
        Some((i, 'k' | 'K')) => (&t[..i], 10),
        Some((i, 'm' | 'M')) => (&t[..i], 20),
        Some((i, 'g' | 'G')) => (&t[..i], 30),
        Some((i, 't' | 'T')) => (&t[..i], 40),
        _ => (t, 0),
    };
    match number.trim().parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 && x * ((1u64 << shift) as f64) < 1.8e19 => {
            Ok(MemoryLimit::Bytes((x * (1u64 << shift) as f64) as u64))
        }
        _ => Err(format!("'{text}' is not a size such as 8G, 512M or 1.5G, or none")),
    }
}

/// The default `--max-memory`: three quarters of the machine's memory, or of the cgroup's
/// limit when that is lower (None where neither can be read).
fn default_memory_limit() -> Option<u64> {
    let total = std::fs::read_to_string("/proc/meminfo").ok().and_then(|s| {
        let line = s.lines().find(|l| l.starts_with("MemTotal:"))?;
        Some(line.split_whitespace().nth(1)?.parse::<u64>().ok()? * 1024)
    });
    let cgroup = std::fs::read_to_string("/sys/fs/cgroup/memory.max").ok().and_then(|s| s.trim().parse::<u64>().ok());
    let limit = match (total, cgroup) {
        (Some(t), Some(c)) => t.min(c),
        (t, c) => t.or(c)?,
    };
    Some(limit / 4 * 3)
}

/// The options shared by `render` and `compare`.
#[derive(Args, Debug, Clone)]
struct RenderOptions {
    #[command(flatten)]
    view: ViewOptions,

    /// Samples per pixel. 1 traces each pixel's center; more are placed by --sampler
    /// (deterministic per pixel and --seed).
    #[arg(long, default_value_t = 1, value_name = "N", allow_negative_numbers = true)]
    spp: u32,

    /// Where a pixel's samples go: random (independent), stratified (jittered grid),
    /// cmj (correlated multi-jitter) or sobol (Owen-scrambled; the lowest error for the
    /// time). All but random put a single sample at the pixel's center.
    /// docs/error-vs-time.md compares them.
    #[arg(long, value_enum, default_value_t = Sampler::Sobol, value_name = "S")]
    sampler: Sampler,

    /// Use this specular model for every material instead of each material's own
    /// (extras.whitted_phong.model, default phong).
    #[arg(long, value_enum, value_name = "MODEL")]
    model: Option<Model>,

    /// PNG exposure: EV stops (linear values are multiplied by 2^EV before the tone
    /// map); auto, the image's log-average luminance brought to middle grey; scene, the
    /// scene's extras.whitted.exposure, else auto for files whose materials are mapped
    /// from glTF's PBR parameters and 0 for those written for whitted (whitted_phong).
    /// The summary line says what was used. EXR output is never changed by it.
    #[arg(long, default_value_t = Exposure::Scene, value_name = "EV|auto|scene", allow_negative_numbers = true)]
    exposure: Exposure,

    /// The color of rays that hit nothing, linear: R,G,B or one grey value, each finite
    /// and >= 0. Default: the scene's (extras.whitted.background); else black for files
    /// written for whitted and, for files mapped from glTF's PBR parameters, a grey that
    /// follows their lights, so that smooth metals show their color (docs/materials.md).
    #[arg(long, value_name = "R,G,B", value_parser = parse_color)]
    background: Option<Rgb>,

    /// How point and spot lights fall off with distance: khr (KHR_lights_punctual's
    /// 1/d² windowed to zero at the light's range), inverse-square (1/d², range
    /// ignored: Mitsuba, Cycles) or none (no falloff: the notes' simplest model,
    /// POV-Ray's default). docs/materials.md.
    #[arg(long, value_enum, default_value_t = Falloff::Khr, value_name = "F")]
    falloff: Falloff,

    /// How a spot light's cone fades between its inner and outer angles: khr (t²,
    /// KHR_lights_punctual), smoothstep (t²(3-2t), three.js) or povray (POV-Ray's
    /// spotlight at tightness 0, the same curve), t linear in the angle's cosine.
    #[arg(long = "spot", value_enum, default_value_t = Cone::Khr, value_name = "S")]
    cone: Cone,

    /// PNG tone map: clamp shows values up to 1 exactly and clips the rest; reinhard
    /// maps x to x/(1+x) and keeps highlight detail.
    #[arg(long, value_enum, default_value_t = ToneMap::Clamp, value_name = "MAP")]
    tonemap: ToneMap,

    /// BVH build effort: the SAH bins per axis, 8, 16 or 32 (fast builds quicker, high
    /// may trace a little faster).
    #[arg(long, value_enum, default_value_t = BvhQuality::Medium, value_name = "Q")]
    bvh: BvhQuality,

    /// Mirror paths stop when the product of their reflectivities kr falls below this
    /// (as well as at --max-depth); the light they drop is counted in the EXR header.
    #[arg(long, default_value_t = MIN_THROUGHPUT, value_name = "T", value_parser = parse_throughput)]
    min_throughput: f32,

    /// Russian roulette from bounce D on: a mirror path goes on with probability
    /// q = clamp(throughput, 0.05, 0.8) and its further light counts 1/q times. Same
    /// expected image, but noisy where deep bounces matter; it ends paths between
    /// mirrors that absorb nothing (kr = 1), which only --max-depth stops otherwise.
    /// Off by default: the exact sum.
    #[arg(long, value_name = "D")]
    roulette: Option<u32>,

    /// How often the lighting is evaluated: pixel (at every hit, Phong shading), vertex
    /// (at the triangle's vertices, interpolated: Gouraud) or face (once per triangle,
    /// at its centroid with its flat normal). Mirrors and textures stay per pixel.
    #[arg(long, value_enum, default_value_t = Frequency::Pixel, value_name = "F")]
    shading: Frequency,

    /// Read the notes' classic materials (whitted_phong) as BRDFs: the Lambert kd/π and
    /// the energy-normalised lobe, ks (n+2)/(2π) cos^n (Phong) or (n+8)/(8π) (Blinn),
    /// times N.L, with the lights as they stand. Materials mapped from glTF's PBR
    /// parameters are lit that way already (docs/materials.md).
    #[arg(long)]
    brdf: bool,

    /// What transmissive surfaces (glass) do to shadow rays, which are never bent:
    /// attenuate (Whitted's rule: the light is multiplied by each surface's kt, so
    /// glass casts a light, tinted shadow) or block (a full shadow). docs/refraction.md.
    #[arg(long, value_enum, default_value_t = ShadowRule::Attenuate, value_name = "RULE")]
    glass_shadows: ShadowRule,

    /// The ambient term: constant (the notes' Ia ka, the same everywhere) or occlusion
    /// (times the ambient occlusion at each shaded point: the share of cosine-weighted
    /// directions that reach --ao-distance unblocked; adds the EXR layer occlusion).
    /// docs/models.md.
    #[arg(long, value_enum, default_value_t = Ambient::Constant, value_name = "A")]
    ambient: Ambient,

    /// Occlusion rays per shaded point, for --ambient occlusion and the occlusion layer.
    #[arg(long, default_value_t = DEFAULT_AO_SAMPLES, value_name = "N")]
    ao_samples: u32,

    /// How far occlusion rays look, in scene units. Default: a tenth of the diagonal of
    /// the scene's bounding box.
    #[arg(long, value_name = "D")]
    ao_distance: Option<f32>,

    /// Stop rendering this many seconds after the command started (loading and the BVH
    /// build count): no output is written (render --partial writes what was rendered),
    /// and the exit code is 4. The rows under way are finished first.
    #[arg(long, value_name = "SECONDS", value_parser = parse_seconds)]
    time_limit: Option<std::time::Duration>,

    /// Fail (exit 5, no output written) when the stability audit counts anything:
    /// non-finite samples, light terms clamped to stay finite, shadow rays blocked by
    /// their own triangle.
    #[arg(long)]
    strict: bool,
}

impl RenderOptions {
    /// The defaults, as `whitted` with no arguments uses them.
    fn defaults() -> Self {
        #[derive(Parser)]
        struct Only {
            #[command(flatten)]
            options: RenderOptions,
        }
        Only::parse_from(["whitted"]).options
    }

    /// The job these options ask for, at bounce limit `max_depth`.
    fn job(&self, scene: SceneSource, outputs: Vec<PathBuf>, max_depth: u32, command_line: &str) -> Job {
        let view = &self.view;
        Job {
            scene,
            outputs,
            width: view.width,
            height: view.height,
            camera: view.camera,
            time: None,
            settings: Settings {
                spp: self.spp,
                sampler: self.sampler,
                max_depth,
                seed: view.seed,
                model: self.model,
                min_throughput: self.min_throughput,
                roulette_from: self.roulette,
                shading: self.shading,
                brdf: self.brdf,
                shadow_rule: self.glass_shadows,
                ambient: self.ambient,
                ao_samples: self.ao_samples,
                ao_distance: self.ao_distance,
            },
            display: Display { tone_map: self.tonemap, ..Display::default() },
            exposure: self.exposure,
            background: self.background,
            falloff: self.falloff,
            cone: self.cone,
            exr: ExrOptions::default(),
            threads: view.threads,
            bvh: self.bvh,
            strict: self.strict,
            command_line: command_line.to_string(),
            time_limit: self.time_limit,
            partial: false,
            max_memory: match view.max_memory {
                Some(MemoryLimit::Bytes(b)) => Some(b),
                Some(MemoryLimit::None) => None,
                None => default_memory_limit(),
            },
            part: None,
            frame: None,
        }
    }
}

/// `--fail-above`: a number >= 0 (NaN would never fail, and a negative limit always).
fn parse_limit(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(x) if x >= 0.0 => Ok(x),
        _ => Err(format!("expected a number >= 0, not {s:?}")),
    }
}

/// `--time-limit`: a finite number of seconds > 0.
fn parse_seconds(s: &str) -> Result<std::time::Duration, String> {
    match s.parse::<f64>() {
        Ok(x) if x > 0.0 && x.is_finite() => {
            std::time::Duration::try_from_secs_f64(x).map_err(|_| format!("{s} seconds is too long"))
        }
        _ => Err(format!("expected a number of seconds > 0, not {s:?}")),
    }
}

/// `--min-throughput`: a finite number >= 0.
fn parse_throughput(s: &str) -> Result<f32, String> {
    match s.parse::<f32>() {
        Ok(x) if x.is_finite() && x >= 0.0 => Ok(x),
        _ => Err(format!("expected a finite number >= 0, not {s:?}")),
    }
}

/// One `--aov` entry: a layer name, or `all`.
/// `R,G,B` or one grey value, each finite and >= 0.
fn parse_color(text: &str) -> Result<Rgb, String> {
    let values: Vec<f32> = text
        .split(',')
        .map(|v| v.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("'{text}' is not R,G,B or one number"))?;
    let ok = |v: &f32| v.is_finite() && *v >= 0.0;
    match values[..] {
        [g] if ok(&g) => Ok(Rgb::grey(g)),
        [r, g, b] if [r, g, b].iter().all(ok) => Ok(Rgb::new(r, g, b)),
        _ => Err(format!("'{text}' needs one or three finite numbers >= 0")),
    }
}

/// `--tile I/N`: whole numbers, `1 <= I <= N`.
fn parse_tile(text: &str) -> Result<(u32, u32), String> {
    let parsed =
        text.split_once('/').and_then(|(i, n)| Some((i.trim().parse::<u32>().ok()?, n.trim().parse::<u32>().ok()?)));
    match parsed {
        Some((i, n)) if (1..=n).contains(&i) => Ok((i, n)),
        Some((_, n)) => Err(format!("'{text}': tiles are numbered from 1 to N ({n})")),
        None => Err(format!("'{text}' is not I/N (tile I of N, e.g. 3/7)")),
    }
}

/// `--frames A-B` (or one frame `A`): whole numbers, `A <= B`.
fn parse_frames(text: &str) -> Result<(u32, u32), String> {
    let number = |t: &str| t.trim().parse::<u32>().ok();
    let parsed = match text.split_once('-') {
        Some((a, b)) => number(a).zip(number(b)),
        None => number(text).map(|a| (a, a)),
    };
    match parsed {
        Some((a, b)) if a <= b => Ok((a, b)),
        Some(_) => Err(format!("'{text}': the first frame comes after the last")),
        None => Err(format!("'{text}' is not A-B (frames A to B, whole numbers >= 0)")),
    }
}

/// `--fps`: a finite number > 0.
fn parse_fps(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(f) if f.is_finite() && f > 0.0 => Ok(f),
        _ => Err(format!("'{text}' is not a number of frames per second > 0")),
    }
}

/// A finite number of seconds.
fn parse_time(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(t) if t.is_finite() => Ok(t),
        _ => Err(format!("'{text}' is not a finite number of seconds")),
    }
}

fn parse_aov(name: &str) -> Result<Vec<Aov>, String> {
    if name == "all" {
        return Ok(Aov::ALL.to_vec());
    }
    Aov::parse(name).map(|a| vec![a]).ok_or_else(|| {
        let names: Vec<&str> = Aov::ALL.iter().map(|a| a.name()).collect();
        format!("unknown layer {name:?} (layers: {}, or all)", names.join(", "))
    })
}

/// The file name of `scene` without its extension, for default output names.
fn stem(scene: &Path) -> String {
    scene.file_stem().map_or_else(|| "whitted".to_string(), |s| s.to_string_lossy().into_owned())
}

/// Writes to standard output as `print!`, but a closed stdout (`whitted ... | head`)
/// ends the printing quietly instead of panicking: the outputs are written, only the
/// message has no reader. Other write errors (a full disk behind a redirection) are
/// errors.
macro_rules! say {
    ($($arg:tt)*) => {
        write_stdout(&format!($($arg)*))?
    };
}

/// [`say!`] with a newline.
macro_rules! sayln {
    ($($arg:tt)*) => {
        write_stdout(&(format!($($arg)*) + "\n"))?
    };
}

/// Writes `text` to standard output; a reader that has gone (broken pipe) is not an
/// error.
fn write_stdout(text: &str) -> std::io::Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => other,
    }
}

/// Parses `args` (the program name first) as the command line, without running
/// anything: what the fuzz target of the parser calls.
///
/// # Errors
/// clap's usage error, as `whitted` would print it.
pub fn parse(args: &[String]) -> Result<(), clap::Error> {
    Cli::try_parse_from(args).map(|_| ())
}

/// Parses the process's arguments and runs the command.
///
/// # Errors
/// Whatever the command fails with; `main` prints it as one line.
pub fn run() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args_os().map(|a| a.to_string_lossy().into_owned()).collect();
    let command_line = args.join(" ");
    let command = Cli::parse_from(&args).command;
    crate::signals::keep_partial(matches!(&command, Some(Command::Render(r)) if r.partial));
    match command {
        None => {
            let job = RenderOptions::defaults().job(
                SceneSource::Builtin,
                vec![PathBuf::from("whitted.png")],
                MAX_DEPTH,
                &command_line,
            );
            render(&job, false)
        }
        Some(Command::Render(r)) => {
            let outputs =
                if r.outputs.is_empty() { vec![PathBuf::from(format!("{}.png", stem(&r.scene)))] } else { r.outputs };
            let mut job = r.options.job(SceneSource::File(r.scene), outputs, r.max_depth, &command_line);
            job.time = r.time;
            job.partial = r.partial;
            let mut aovs = if r.aov.is_empty() { Aov::default_set() } else { r.aov.concat() };
            // A layer named twice is written once (twice made a file OpenEXR cannot read).
            let mut seen = Vec::new();
            aovs.retain(|a| {
                let first = !seen.contains(a);
                if first {
                    seen.push(*a);
                }
                first
            });
            // The occlusion that --ambient occlusion measures anyway is in the default set.
            if r.aov.is_empty() && r.options.ambient == Ambient::Occlusion {
                aovs.push(Aov::Occlusion);
            }
            job.exr = ExrOptions { aovs, half: r.half, compression: r.exr_compression };
            job.part = match (r.region, r.tile) {
                (Some(region), _) => Some(Part::Region(region)),
                (None, Some((index, count))) => Some(Part::Tile { index, count }),
                (None, None) => None,
            };
            match r.frames {
                Some((first, last)) => render_frames(job, first, last, r.fps, r.options.view.quiet),
                None => render(&job, r.options.view.quiet),
            }
        }
        Some(Command::Compare(c)) => {
            let dir = c.dir.unwrap_or_else(|| PathBuf::from(format!("{}-compare", stem(&c.scene))));
            let job = c.options.job(SceneSource::File(c.scene), Vec::new(), MAX_DEPTH, &command_line);
            let comparison = compare::run(&job, &c.depths, &dir, &Terminal::new(c.options.view.quiet))?;
            for summary in &comparison.summaries {
                sayln!("{}", summary.line());
            }
            say!("{}", comparison.report());
            Ok(())
        }
        Some(Command::Study(a)) => study(a, &command_line),
        Some(Command::Diff(d)) => diff(&d),
        Some(Command::Bench(b)) => bench(&b),
        Some(Command::Info(i)) => info(&i.scene),
        Some(Command::Merge(m)) => merge(&m, &command_line),
        Some(Command::Check(c)) => check(&c.dir, c.frames),
    }
}

/// `render --frames`: each frame in turn, to its own outputs. A frame that fails stops
/// the run (the frames before it are written, each whole).
fn render_frames(mut job: Job, first: u32, last: u32, fps: f64, quiet: bool) -> anyhow::Result<()> {
    let names = job.outputs.clone();
    for number in first..=last {
        let frame = job::Frame { number, first, last, fps };
        job.frame = Some(frame);
        job.time = Some(frame.time());
        job.outputs = names.iter().map(|p| whitted::farm::frame_path(p, number)).collect();
        if !quiet {
            eprintln!(
                "whitted: frame {number} ({} of {}), t = {:.4} s",
                u64::from(number - first) + 1,
                u64::from(last - first) + 1,
                frame.time()
            );
        }
        render(&job, quiet).with_context(|| format!("frame {number}"))?;
    }
    Ok(())
}

fn merge(m: &MergeArgs, command_line: &str) -> anyhow::Result<()> {
    let merged = whitted_analysis::farm::merge(&m.parts, &m.output, m.frames, command_line)?;
    for line in merged.lines() {
        sayln!("{line}");
    }
    Ok(())
}

fn check(dir: &Path, frames: Option<(u32, u32)>) -> anyhow::Result<()> {
    let report = whitted_analysis::farm::check(dir, frames)?;
    say!("{}", report.text());
    if !report.is_clean() {
        anyhow::bail!("{}: {}", dir.display(), report.headline());
    }
    Ok(())
}

/// `whitted info`: the report on stdout; a reader that stops early (`| head`) is no error.
fn info(scene: &Path) -> anyhow::Result<()> {
    use std::io::Write;
    let report = whitted::info::describe(scene)?.to_string();
    let mut out = std::io::stdout().lock();
    match out.write_all(report.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        written => written.context("cannot write to stdout"),
    }
}

fn bench(a: &BenchArgs) -> anyhow::Result<()> {
    use whitted_analysis::bench;
    if a.runs == 0 || a.threads.contains(&0) {
        return Err(Usage("--runs and --threads must be at least 1".into()).into());
    }
    if a.scenes.is_empty() && a.generated.is_empty() {
        return Err(Usage("name a scene or --generated counts".into()).into());
    }
    std::fs::create_dir_all(&a.dir).with_context(|| format!("{}: cannot make the folder", a.dir.display()))?;
    let mut files = a.scenes.clone();
    for &n in &a.generated {
        if !(2.0..=2e9).contains(&n) {
            return Err(Usage(format!("--generated {n}: a count from 2 to 2e9 triangles")).into());
        }
        let side = whitted::scene::generate::terrain_side(n as u64) as u64;
        let path = a.dir.join("generated").join(format!("terrain-{}.glb", 2 * side * side));
        if !path.exists() {
            std::fs::create_dir_all(path.parent().expect("a folder"))?;
            whitted::output::write_atomically(&path, &whitted::scene::generate::terrain_glb(n as u64))?;
        }
        files.push(path);
    }
    if a.check {
        let mut mismatches = 0;
        for file in &files {
            for kind in [
                whitted_geometry::BvhKind::Bvh2,
                whitted_geometry::BvhKind::CwBvh,
                whitted_geometry::BvhKind::Wide4,
                whitted_geometry::BvhKind::Wide8,
            ] {
                let g = bench::check_traversal(&SceneSource::File(file.clone()), (a.width, a.height), kind)?;
                sayln!(
                    "{}: {kind:?} against all triangles: {} of {} primary rays differ ({} ties), {} of {} shadow rays differ",
                    file.display(),
                    g.primary_mismatches,
                    g.primary_rays,
                    g.primary_ties,
                    g.shadow_mismatches,
                    g.shadow_rays
                );
                if kind == whitted_geometry::BvhKind::default() {
                    mismatches += g.primary_mismatches + g.shadow_mismatches;
                }
            }
        }
        anyhow::ensure!(mismatches == 0, "the default tree disagrees with the brute-force loop on {mismatches} rays");
        return Ok(());
    }
    let plan = bench::Plan { width: a.width, height: a.height, runs: a.runs, threads: a.threads.clone(), bvh: a.bvh };
    let mut results = Vec::new();
    for file in &files {
        eprintln!("bench: {} ({} runs)", file.display(), a.runs);
        let b = bench::bench_scene(&SceneSource::File(file.clone()), &plan, &a.dir)?;
        results.push(b);
        // Written after each scene, so that a long suite stopped midway keeps what it has.
        let json = serde_json::json!({
            "whitted": env!("CARGO_PKG_VERSION"),
            "machine": machine(),
            "runs": a.runs,
            "scenes": results.iter().map(|b| b.json()).collect::<Vec<_>>(),
        });
        let mut files = whitted::output::Batch::new();
        files.stage(&a.dir.join("bench.json"), &[serde_json::to_string_pretty(&json)?])?;
        files.stage(&a.dir.join("bench.md"), &[bench::table(&results)])?;
        files.commit()?;
    }
    say!("{}", bench::table(&results));
    sayln!("-> {}", a.dir.display());
    Ok(())
}

/// The CPU model and core count, for the record.
fn machine() -> String {
    let model = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    format!("{model}, {} logical cores", std::thread::available_parallelism().map_or(0, |n| n.get()))
}

fn render(job: &Job, quiet: bool) -> anyhow::Result<()> {
    let summary = job::run(job, &Terminal::new(quiet))?;
    if !quiet && let Some(peak) = peak_resident_memory() {
        let estimate = job::mib(summary.memory_estimate.peak());
        eprintln!("whitted: memory: peak {} resident, estimated {estimate} (--max-memory)", job::mib(peak));
    }
    sayln!("{}", summary.line());
    Ok(())
}

/// The most memory this process has held resident so far (Linux's VmHWM), in bytes.
fn peak_resident_memory() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    Some(line.split_whitespace().nth(1)?.parse::<u64>().ok()? * 1024)
}

fn study(a: StudyArgs, command_line: &str) -> anyhow::Result<()> {
    let dir = a.dir.clone().unwrap_or_else(|| PathBuf::from(format!("{}-study", stem(&a.scene))));
    let mut options = RenderOptions::defaults();
    options.view = a.view.clone();
    options.sampler = a.base_sampler;
    let job = options.job(SceneSource::File(a.scene.clone()), Vec::new(), a.max_depth, command_line);
    let plan = study::Plan {
        spp: a.spp,
        depths: a.depth,
        bvh: a.bvh,
        samplers: a.sampler,
        grid: a.grid,
        reference: match a.reference {
            Some(path) => study::ReferenceChoice::File(path),
            None => study::ReferenceChoice::Spp(a.reference_spp),
        },
        repeats: a.repeats,
    };
    let study = study::run(&job, &plan, &dir, &Terminal::new(a.view.quiet))?;
    say!("{}", study.summary());
    sayln!("-> {}", dir.display());
    Ok(())
}

fn diff(args: &DiffArgs) -> anyhow::Result<()> {
    // The heat map is a PNG: under another name it would be a PNG in disguise, and
    // written over an input it would destroy it.
    if let Some(path) = &args.output {
        let png = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("png"));
        if !png {
            return Err(Usage(format!("{}: diff -o writes a PNG heat map; name it .png", path.display())).into());
        }
        whitted::output::check_not_input(path, &[args.a.clone(), args.b.clone()])?;
    }
    let a = diff::read_exr(&args.a)?;
    let b = diff::read_exr(&args.b)?;
    let rows = diff::compare(&a, &b, &args.layer)
        .with_context(|| format!("{} against {}", args.a.display(), args.b.display()))?;
    say!("{}", diff::table(&rows));
    if let Some(path) = &args.output {
        let bytes = diff::heat_map_png(&a, &b, &args.layer)?;
        whitted::output::write_atomically(path, &bytes)?;
    }
    let overall = rows.last().expect("compare returns the overall row").rmse;
    if let Some(limit) = args.fail_above
        && overall > limit
    {
        return Err(Differs(format!("overall RMSE {overall:.6e} is above --fail-above {limit:e}")).into());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn cli_is_well_formed() {
        Cli::command().debug_assert();
    }

    /// The default `render --help` shows for `flag`: the `[default: ...]` of the
    /// option's entry in the long help.
    fn shown_default(help: &str, flag: &str) -> String {
        let is_entry = |line: &str| line.trim_start().starts_with('-') && line.len() - line.trim_start().len() <= 6;
        let entry: Vec<&str> = help
            .lines()
            .skip_while(|line| !(is_entry(line) && line.contains(&format!("{flag} "))))
            .enumerate()
            .take_while(|(i, line)| *i == 0 || !is_entry(line))
            .map(|(_, line)| line)
            .collect();
        assert!(!entry.is_empty(), "{flag} is not in the help:\n{help}");
        let text = entry.join("\n");
        let start = text.find("[default: ").unwrap_or_else(|| panic!("{flag} shows no default:\n{text}")) + 10;
        text[start..].split(']').next().unwrap().to_string()
    }

    #[test]
    fn defaults_match_the_help() {
        use clap::ValueEnum;
        let mut cli = Cli::command();
        let help = cli.find_subcommand_mut("render").unwrap().render_long_help().to_string();
        let name = |v: Option<clap::builder::PossibleValue>| v.unwrap().get_name().to_string();
        let library = Job::new(SceneSource::Builtin, Vec::new());
        let (settings, display) = (&library.settings, &library.display);
        assert_eq!(*settings, Settings::default());
        assert_eq!((settings.max_depth, settings.min_throughput), (MAX_DEPTH, MIN_THROUGHPUT));
        for (flag, expected) in [
            ("--spp", settings.spp.to_string()),
            ("--sampler", settings.sampler.name().to_string()),
            ("--max-depth", MAX_DEPTH.to_string()),
            ("--min-throughput", MIN_THROUGHPUT.to_string()),
            ("--seed", settings.seed.to_string()),
            ("--exposure", library.exposure.to_string()),
            ("--tonemap", name(display.tone_map.to_possible_value())),
            ("--bvh", name(library.bvh.to_possible_value())),
            ("--camera", library.camera.to_string()),
            ("--threads", library.threads.to_string()),
        ] {
            assert_eq!(shown_default(&help, flag), expected, "{flag}");
        }
        // What the flags parse to without arguments is the library's too.
        let job = RenderOptions::defaults().job(SceneSource::Builtin, Vec::new(), MAX_DEPTH, "");
        assert_eq!(job.settings, library.settings);
        assert_eq!(job.display, library.display);
        assert_eq!((job.bvh, job.camera, job.threads), (library.bvh, library.camera, library.threads));
    }

    #[test]
    fn render_flags_parse() {
        let cli = Cli::parse_from([
            "whitted",
            "render",
            "a.gltf",
            "-o",
            "x.exr",
            "-o",
            "x.png",
            "--spp",
            "4",
            "--max-depth",
            "0",
            "--model",
            "blinn",
            "--exposure",
            "-1.5",
        ]);
        let Some(Command::Render(r)) = cli.command else { panic!("render expected") };
        assert_eq!(r.outputs, vec![PathBuf::from("x.exr"), PathBuf::from("x.png")]);
        assert_eq!(
            (r.options.spp, r.max_depth, r.options.model, r.options.exposure),
            (4, 0, Some(Model::Blinn), Exposure::Stops(-1.5))
        );
    }
}
