//! One render job from scene file to image files: load, fill in what the scene lacks
//! (camera, light), build the BVH, render in a thread pool, write every output, and
//! summarize. Nothing is printed: notes, the stability audit and what was left out come
//! back in [`Prepared`] and [`Summary`], and progress goes to an [`Observer`].

use std::path::PathBuf;
use std::time::{Duration, Instant};

use glam::Vec3;
use whitted_geometry::{Accel, BuildStats, BvhQuality, Mesh};
use whitted_shading::{Cone, Falloff, Light, Model, Rgb};

use crate::camera::{Camera, Projection};
use crate::error::Error;
use crate::film::{FilmSpec, Region};
use crate::integrator::{self, Counters, Rendered, Settings};
use crate::output::{self, Display, Exposure, Provenance, exr::Aov, exr::ExrOptions};
use crate::scene::{Scene, gltf};

/// The most pixels whitted renders in one image (16384 x 16384).
pub const MAX_PIXELS: u64 = 1 << 28;

/// Where the scene comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum SceneSource {
    File(PathBuf),
    /// The Cornell box compiled into the binary.
    Builtin,
}

/// Everything a render was asked.
#[derive(Clone, Debug)]
pub struct Job {
    pub scene: SceneSource,
    /// Files to write; the format follows each extension.
    pub outputs: Vec<PathBuf>,
    /// The image size asked for; `None` takes the scene's (see [`resolution`]).
    pub width: Option<u32>,
    pub height: Option<u32>,
    /// Index of the camera among the scene's camera nodes.
    pub camera: usize,
    /// The time in seconds at which the scene's animations pose it (`--time`); `None` is
    /// the rest pose (see [`gltf::LoadOptions`]).
    pub time: Option<f64>,
    /// How to trace.
    pub settings: Settings,
    /// The PNG tone map. Its `exposure` is not read: the one written is chosen by
    /// [`png_exposure`] from [`Job::exposure`].
    pub display: Display,
    /// How the PNG exposure is chosen.
    pub exposure: Exposure,
    /// The color of rays that hit nothing, instead of the scene's.
    pub background: Option<Rgb>,
    /// Every light's falloff with distance (`--falloff`; default KHR_lights_punctual's).
    pub falloff: Falloff,
    /// Every spot light's cone edge (`--spot`; default KHR_lights_punctual's).
    pub cone: Cone,
    /// Which layers EXR outputs carry, and in what precision.
    pub exr: ExrOptions,
    /// Worker threads; 0 uses every core.
    pub threads: usize,
    pub bvh: BvhQuality,
    /// Fail when the stability audit counts anything (see [`audit`]).
    pub strict: bool,
    /// The command line, for the EXR header.
    pub command_line: String,
    /// Stop rendering this long after the job started (`--time-limit`); the rows not yet
    /// started stay black.
    pub time_limit: Option<Duration>,
    /// When the render stops early (the time limit, an interruption): write the outputs
    /// anyway, marked partial in the EXR header (`whitted/partial`), instead of none.
    pub partial: bool,
    /// Refuse the render, before its BVH and film are allocated, when
    /// [`estimate_memory`] says its peak is above this many bytes (`--max-memory`);
    /// `None` does not check.
    pub max_memory: Option<u64>,
    /// Render only this part of the image (`--region`, `--tile`); `None` is all of it.
    pub part: Option<Part>,
    /// The animation frame this job renders (`--frames`), for the EXR header; the pose
    /// itself is [`Job::time`].
    pub frame: Option<Frame>,
}

/// A part of the image to render (docs/farm.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    /// These pixels (`--region x0,y0,x1,y1`).
    Region(Region),
    /// Tile `index` of `count`, 1-based (`--tile I/N`): bands of whole rows
    /// ([`Region::tile`]).
    Tile { index: u32, count: u32 },
}

impl Part {
    /// The pixels of a `width x height` image this part names.
    ///
    /// # Errors
    /// [`Error::Region`] when they are not inside the image, or the tile has no rows.
    pub fn region(self, width: u32, height: u32) -> Result<Region, Error> {
        match self {
            Part::Region(r) if r.fits(width, height) => Ok(r),
            Part::Region(r) => Err(Error::Region(format!("--region {r} is not inside the {width}x{height} image"))),
            Part::Tile { index, count } => Region::tile(index, count, width, height).ok_or_else(|| {
                Error::Region(if index == 0 || index > count {
                    format!("--tile {index}/{count}: tiles are numbered from 1 to {count}")
                } else {
                    format!(
                        "--tile {index}/{count}: an image {height} rows tall has at most {height} tiles of whole rows"
                    )
                })
            }),
        }
    }
}

/// One frame of an animation render (`--frames A-B --fps F`): frame `number` of
/// `first..=last` is the scene posed at `number / fps` seconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    pub number: u32,
    pub first: u32,
    pub last: u32,
    pub fps: f64,
}

impl Frame {
    /// The time in seconds the frame poses the scene at.
    pub fn time(&self) -> f64 {
        f64::from(self.number) / self.fps
    }
}

impl Job {
    /// A job with the defaults of `whitted render`: the scene's size and first camera,
    /// [`Settings::default`], no exposure change, the default EXR layers, every core.
    pub fn new(scene: SceneSource, outputs: Vec<PathBuf>) -> Self {
        Self {
            scene,
            outputs,
            width: None,
            height: None,
            camera: 0,
            time: None,
            settings: Settings::default(),
            display: Display::default(),
            exposure: Exposure::default(),
            background: None,
            falloff: Falloff::default(),
            cone: Cone::default(),
            exr: ExrOptions::default(),
            threads: 0,
            bvh: BvhQuality::default(),
            strict: false,
            command_line: String::new(),
            time_limit: None,
            partial: false,
            max_memory: None,
            part: None,
            frame: None,
        }
    }
}

/// What a running job tells its caller as it goes. The library prints nothing; the
/// binary shows these (notes, a progress bar), and `()` ignores them all.
pub trait Observer: Sync {
    /// The scene is loaded and ready: the scene's notes and [`Prepared::left_out`] say
    /// what was filled in and what the render will skip.
    fn prepared(&self, _prepared: &Prepared) {}
    /// A render of `n_tiles` tiles starts.
    fn render_started(&self, _n_tiles: usize) {}
    /// `done` of `n_tiles` tiles are finished (called from any worker thread).
    fn tiles_done(&self, _done: usize, _n_tiles: usize) {}
    /// The render has finished (its outputs are not written yet).
    fn render_finished(&self) {}
    /// A render is summarized, before its outputs are written: [`Summary::notes`] and
    /// [`Summary::audit`] are for the user.
    fn finished(&self, _summary: &Summary) {}
    /// A step of a longer job (a study's runs), in words.
    fn step(&self, _what: &str) {}
    /// Whether the caller asks the job to stop (an interruption it caught): asked before
    /// each row is rendered, and between the steps of a job.
    fn interrupted(&self) -> bool {
        false
    }
}

impl Observer for () {}

/// What a finished render reports.
#[derive(Clone, Debug)]
pub struct Summary {
    pub scene: String,
    /// The whole image's size.
    pub width: u32,
    pub height: u32,
    /// The part of it rendered.
    pub region: Region,
    pub spp: u32,
    pub max_depth: u32,
    /// How far occlusion rays looked, when any did.
    pub ao_distance: Option<f32>,
    pub n_triangles: usize,
    pub n_lights: usize,
    pub load_time: Duration,
    pub bvh: BuildStats,
    pub render_time: Duration,
    pub counters: Counters,
    pub outputs: Vec<PathBuf>,
    /// What the BVH build left out, in words (empty when nothing).
    pub notes: Vec<String>,
    /// The stability audit (see [`audit`]); empty for a clean render.
    pub audit: Vec<(&'static str, u64)>,
    /// The PNG exposure used in stops and where it came from (`"auto"`, `"scene"` or
    /// `"--exposure"`), when a PNG is written.
    pub exposure: Option<(f32, &'static str)>,
    /// What the render was expected to hold at its peak ([`estimate_memory`]).
    pub memory_estimate: MemoryEstimate,
}

impl Summary {
    /// The one-line summary printed after every render.
    pub fn line(&self) -> String {
        let c = &self.counters;
        let secs = self.render_time.as_secs_f64();
        let rate = if secs > 0.0 { c.total_rays() as f64 / secs / 1e6 } else { 0.0 };
        let outputs: Vec<String> = self.outputs.iter().map(|p| p.display().to_string()).collect();
        format!(
            "{}: {}x{}{}, {} spp, max depth {}; {} triangles, {} light{}; BVH {:.1} ms; render {:.3} s; rays: {} primary, {} shadow, {} reflection{} ({:.2} Mrays/s) -> {}",
            self.scene,
            self.width,
            self.height,
            if self.region == Region::full(self.width, self.height) {
                String::new()
            } else {
                format!(" (region {})", self.region)
            },
            self.spp,
            self.max_depth,
            self.n_triangles,
            self.n_lights,
            if self.n_lights == 1 { "" } else { "s" },
            self.bvh.build_time.as_secs_f64() * 1e3,
            secs,
            c.primary_rays,
            c.shadow_rays,
            c.reflection_rays,
            [(c.refraction_rays, "refraction"), (c.occlusion_rays, "occlusion")]
                .iter()
                .filter(|(n, _)| *n > 0)
                .map(|(n, what)| format!(", {n} {what}"))
                .collect::<String>(),
            rate,
            outputs.join(", ")
        ) + &self.exposure.map(|(ev, from)| format!(" (PNG exposure {ev:+.2} EV, {from})")).unwrap_or_default()
    }

    /// The audit as one line: `3 non-finite samples (written as black), ...`.
    pub fn audit_line(&self) -> String {
        audit_line(&self.audit)
    }
}

fn audit_line(audit: &[(&'static str, u64)]) -> String {
    audit.iter().map(|(what, n)| format!("{n} {what}")).collect::<Vec<_>>().join(", ")
}

/// Loads the job's scene.
///
/// # Errors
/// The loader's one-line error.
pub fn load(source: &SceneSource) -> Result<Scene, Error> {
    Ok(match source {
        SceneSource::File(path) => gltf::load(path)?,
        SceneSource::Builtin => gltf::load_slice(crate::DEFAULT_SCENE, "built-in cornell box", None)?,
    })
}

/// Adds a framing camera to a scene without one, and a light (with a little ambient
/// light, unless the scene sets its own) to a scene without lights. Says so in `notes`.
///
/// # Errors
/// [`Error::Unframeable`] for a scene without a camera too large to frame one.
pub fn fill_in_defaults(scene: &mut Scene, aspect: f32) -> Result<(), Error> {
    if scene.cameras.is_empty() {
        let (lo, hi) = scene.bounds().unwrap_or((Vec3::splat(-1.0), Vec3::splat(1.0)));
        let camera = Camera::framing(lo, hi, aspect)
            .ok_or_else(|| Error::Unframeable { scene: scene.name.clone(), extent: (hi - lo).abs().max_element() })?;
        scene.cameras.push(camera);
        scene.notes.push("the scene has no camera: added one that frames its bounds from the front".into());
    }
    if scene.lights.is_empty() {
        // Over the first camera's right shoulder, pointing where it looks.
        let cam = &scene.cameras[0];
        let direction = (cam.forward - 0.5 * cam.up + 0.3 * cam.right).normalize();
        scene.lights.push(Light::directional(direction, Rgb::WHITE));
        scene.light_names.push("default light".into());
        let mut note =
            "the scene has no lights: added a white directional light of 1 lux over the camera's shoulder".to_string();
        if scene.ambient.is_black() {
            scene.ambient = Rgb::grey(0.1);
            note.push_str(", and ambient light 0.1");
        }
        scene.notes.push(note);
    }
    if !scene.background_given && scene.has_viewer_units() {
        let background = default_background(scene);
        if background > 0.0 {
            scene.background = Rgb::grey(background);
            scene.notes.push(format!(
                "the scene sets no background: added a grey of {background:.3}, half what a white diffuse surface facing its lights reflects at its centre, so that smooth metals show their color (--background sets another)"
            ));
        }
    }
    Ok(())
}

/// The grey a scene in viewer units gets for a background when it sets none: half the
/// radiance of a white Lambertian surface at the centre of the scene's bounds facing
/// every light, `0.5 sum_L E_L / π`, with `E_L` the luminance (Rec. 709) of what light
/// `L` delivers there in watts. It follows the scene's own lights (a 20,000 cd lamp or
/// 1 cd), so that a mirror shows it as bright as the lit surfaces around it. 0 when no
/// light reaches the centre.
fn default_background(scene: &Scene) -> f32 {
    let centre = scene.bounds().map_or(Vec3::ZERO, |(lo, hi)| 0.5 * (lo + hi));
    let irradiance: f64 = scene
        .lights
        .iter()
        .filter_map(|light| {
            let sample = light.sample(centre)?;
            Some(light.diffuse.luminance() as f64 * sample.attenuation as f64 * light.watts_per_unit as f64)
        })
        .sum();
    let grey = 0.5 * irradiance / std::f64::consts::PI;
    if grey.is_finite() { grey as f32 } else { 0.0 }
}

/// The image size: the command line's, else the scene's, else from the camera's
/// aspect ratio with height 480, else 640x480.
///
/// # Errors
/// [`Error::ImageSize`] when the size is zero or above [`MAX_PIXELS`].
pub fn resolution(
    job_w: Option<u32>,
    job_h: Option<u32>,
    scene: &Scene,
    aspect: Option<f32>,
) -> Result<(u32, u32), Error> {
    let w = job_w.or(scene.resolution.0);
    let h = job_h.or(scene.resolution.1);
    let a = aspect.unwrap_or(4.0 / 3.0);
    let (w, h) = match (w, h) {
        (Some(w), Some(h)) => (w, h),
        (Some(w), None) => (w, ((w as f32 / a).round() as u32).max(1)),
        (None, Some(h)) => (((h as f32 * a).round() as u32).max(1), h),
        (None, None) => match aspect {
            Some(a) => (((480.0 * a).round() as u32).max(1), 480),
            None => (640, 480),
        },
    };
    if w == 0 || h == 0 || w as u64 * h as u64 > MAX_PIXELS {
        return Err(Error::ImageSize { width: w, height: h });
    }
    Ok((w, h))
}

/// A job's scene, loaded and ready to render: defaults filled in, the camera chosen, the
/// film and the settings made.
pub struct Prepared {
    pub scene: Scene,
    pub camera: Camera,
    pub film: FilmSpec,
    pub settings: Settings,
    pub load_time: Duration,
    /// FNV-1a 64 of the scene file's bytes, for the EXR header's provenance.
    pub scene_hash: u64,
    /// FNV-1a 64 of the external files the scene read (buffers, images), one after the
    /// other in the loader's order, and how many; `None` for a scene in one file.
    pub external_hash: Option<(u64, usize)>,
    /// When renders stop ([`Job::time_limit`] after the job started).
    pub deadline: Option<Instant>,
    /// What the render is expected to hold at its peak, estimated before the BVH build
    /// takes the meshes ([`estimate_memory`]).
    pub memory_estimate: MemoryEstimate,
}

impl Prepared {
    /// What the scene lets a render with the current settings skip (see [`left_out`]).
    pub fn left_out(&self) -> Vec<String> {
        left_out(&self.scene, &self.settings)
    }
}

/// The most camera samples (pixels times spp) one render takes on: at ten million
/// samples a second, more than a day (`--spp 4294967295` at 640x480 would be 40,000
/// years).
pub const MAX_SAMPLES: u64 = 1 << 40;

/// Why a render ended before its last row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stop {
    /// The caller's [`Observer::interrupted`] said so (a signal).
    Interrupted,
    /// [`Job::time_limit`] passed.
    TimeLimit(Duration),
}

impl std::fmt::Display for Stop {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Stop::Interrupted => f.write_str("interrupted"),
            Stop::TimeLimit(limit) => write!(f, "stopped by --time-limit {}s", limit.as_secs_f64()),
        }
    }
}

/// Why `rendered` is incomplete, when it is.
pub fn stop_reason(job: &Job, rendered: &Rendered, observer: &dyn Observer) -> Option<Stop> {
    match (rendered.complete(), job.time_limit) {
        (true, _) => None,
        (false, Some(limit)) if !observer.interrupted() => Some(Stop::TimeLimit(limit)),
        (false, _) => Some(Stop::Interrupted),
    }
}

/// Runs a whole job.
///
/// # Errors
/// Bad input (scene, size, camera index, output name) or a failed write; no output is
/// touched before the render has succeeded. A render stopped early is
/// [`Error::Stopped`], with its outputs written only under [`Job::partial`].
pub fn run(job: &Job, observer: &dyn Observer) -> Result<Summary, Error> {
    for path in &job.outputs {
        output::check_writable(path)?;
    }
    let mut prepared = prepare(job)?;
    observer.prepared(&prepared);
    let pool = thread_pool(job.threads)?;
    let (bvh, rendered) = pool.install(|| {
        let accel = build_accel(&mut prepared.scene, job.bvh);
        let rendered = render(&prepared, &accel, observer);
        // The structure is not needed to write the outputs: freed first, it is not held
        // beside the film and the file being encoded (on big, 193 MB of the peak).
        (accel.stats(), rendered)
    });
    if let Some(stop) = stop_reason(job, &rendered, observer) {
        let written = if job.partial {
            finish(job, &prepared, bvh, &rendered, observer)?;
            job.outputs.clone()
        } else {
            Vec::new()
        };
        let (rows, height) = (rendered.n_rows_rendered(), rendered.film.height);
        return Err(Error::Stopped { stop, rows, height, written });
    }
    finish(job, &prepared, bvh, &rendered, observer)
}

/// Loads the job's scene, fills in what it lacks, picks the camera and makes the film
/// and settings.
///
/// # Errors
/// Bad input: the scene, the size, the camera index, the sample count.
pub fn prepare(job: &Job) -> Result<Prepared, Error> {
    let load_start = Instant::now();
    // The file is read once; its fingerprint is taken on a thread of its own while the
    // (mostly single-threaded) loader parses the same bytes. On big's 48 MB, reading and
    // hashing again at the end took 0.1 s, and a second read beside the loader 48 MB.
    let (mut scene, scene_hash) = match &job.scene {
        SceneSource::File(path) => {
            let bytes = gltf::read(path)?;
            let (loaded, hash) = std::thread::scope(|s| {
                let hash = s.spawn(|| fnv1a64(&bytes));
                let loaded = gltf::load_read_with(path, &bytes, &gltf::LoadOptions { time: job.time });
                (loaded, hash.join().unwrap_or(0))
            });
            (loaded?, hash)
        }
        SceneSource::Builtin => (load(&job.scene)?, fnv1a64(crate::DEFAULT_SCENE)),
    };
    // A farm's parts must come from the same files: the buffers and images too.
    let external_hash = external_files_hash(scene.sources.get(1..).unwrap_or_default())?;
    let load_time = load_start.elapsed();
    if let Some(background) = job.background {
        (scene.background, scene.background_given) = (background, true);
    }
    for light in &mut scene.lights {
        (light.falloff, light.cone) = (job.falloff, job.cone);
    }
    let file_aspect = scene.cameras.get(job.camera).and_then(|c| c.aspect_ratio);
    let n_file_cameras = scene.cameras.len();
    let (width, height) = resolution(job.width, job.height, &scene, file_aspect)?;
    fill_in_defaults(&mut scene, width as f32 / height as f32)?;
    let Some(camera) = scene.cameras.get(job.camera).cloned() else {
        let cameras = match n_file_cameras {
            0 => "the scene has no camera; whitted frames one as --camera 0".to_string(),
            1 => "the scene has 1 camera, --camera 0".to_string(),
            n => format!("the scene has {n} cameras, --camera 0 to {}", n - 1),
        };
        return Err(Error::CameraOutOfRange { scene: scene.name.clone(), index: job.camera, cameras });
    };
    if job.settings.spp == 0 {
        return Err(Error::NoSamples);
    }
    let region = match job.part {
        Some(part) => part.region(width, height)?,
        None => Region::full(width, height),
    };
    if region.pixels() * u64::from(job.settings.spp) > MAX_SAMPLES {
        let (width, height) = (region.width(), region.height());
        return Err(Error::TooManySamples { width, height, spp: job.settings.spp });
    }
    for output in &job.outputs {
        output::check_not_input(output, &scene.sources)?;
    }
    if job.settings.ao_samples == 0 {
        return Err(Error::Occlusion("--ao-samples must be at least 1"));
    }
    if job.settings.ao_distance.is_some_and(|d| !(d.is_finite() && d > 0.0)) {
        return Err(Error::Occlusion("--ao-distance must be a finite number > 0"));
    }
    let writes_exr = job.outputs.iter().any(|p| output::Format::from_path(p).is_ok_and(|f| f == output::Format::Exr));
    let film = FilmSpec {
        width,
        height,
        region,
        // The bounce and light layers take memory (three and nine floats a pixel each):
        // they are recorded only for an EXR that asks for them.
        bounce_layers: if writes_exr && job.exr.aovs.contains(&Aov::Bounces) {
            integrator::MAX_BOUNCE_LAYERS
        } else {
            0
        },
        light_layers: writes_exr && job.exr.aovs.contains(&Aov::Lights),
        // Occlusion rays are measured for the layer only when an EXR asks for it.
        occlusion: writes_exr && job.exr.aovs.contains(&Aov::Occlusion),
        // PNG needs the beauty only; the EXR's beauty layer is written with its others.
        analysis: writes_exr,
    };
    let deadline = job.time_limit.map(|limit| load_start + limit);
    let mut prepared = Prepared {
        scene,
        camera,
        film,
        settings: job.settings.clone(),
        load_time,
        scene_hash,
        external_hash,
        deadline,
        memory_estimate: MemoryEstimate::default(),
    };
    let estimate = estimate_memory(&prepared, &job.exr, &job.outputs);
    prepared.memory_estimate = estimate;
    if let Some(limit) = job.max_memory
        && estimate.peak() > limit
    {
        let scene = prepared.scene.name.clone();
        return Err(Error::Memory { scene, estimate: estimate.peak(), limit, parts: estimate.to_string() });
    }
    Ok(prepared)
}

/// What a render is expected to hold, by part, in bytes: the estimate behind
/// `--max-memory` (docs/reliability.md compares it with measured peaks).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MemoryEstimate {
    /// The loaded scene: its meshes and decoded textures (already held).
    pub scene: u64,
    /// The BVH build's own peak, beyond the meshes.
    pub build: u64,
    /// The finished acceleration structure, held during the render.
    pub accel: u64,
    /// The film and its layers.
    pub film: u64,
    /// Encoding the outputs, beside the film (the structure is freed by then).
    pub encode: u64,
}

/// Bytes the BVH build holds at its peak per triangle, beyond the meshes: 150-170 in the
/// measured peaks of generated terrains of 1 and 4 million triangles on 2 threads
/// (docs/reliability.md), with a margin for more threads.
const BUILD_BYTES_PER_TRIANGLE: u64 = 220;
/// Bytes the finished structure holds per triangle beyond the meshes (73 measured on
/// big: 65 tree, 8 references; docs/performance.md), plus the leaf-ordered triangles.
const ACCEL_BYTES_PER_TRIANGLE: u64 = 120;
/// What the process holds whatever the scene (code, thread stacks, allocator).
const BASE_BYTES: u64 = 32 << 20;

impl MemoryEstimate {
    /// The expected peak: the scene, the base, and the largest of the build, the render
    /// (structure and film) and the write (film and encoder).
    pub fn peak(&self) -> u64 {
        BASE_BYTES + self.scene + self.build.max(self.accel + self.film).max(self.film + self.encode)
    }
}

impl std::fmt::Display for MemoryEstimate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "scene {}, BVH build {}, BVH {}, film {}, encoding {}",
            mib(self.scene),
            mib(self.build),
            mib(self.accel),
            mib(self.film),
            mib(self.encode)
        )
    }
}

/// `bytes` in MiB for messages.
pub fn mib(bytes: u64) -> String {
    match bytes {
        b if b >= 10 << 30 => format!("{:.0} GiB", b as f64 / (1u64 << 30) as f64),
        b if b >= 1 << 30 => format!("{:.1} GiB", b as f64 / (1u64 << 30) as f64),
        b if b >= 1 << 20 => format!("{:.0} MiB", b as f64 / (1u64 << 20) as f64),
        b => format!("{} KiB", b.div_ceil(1024)),
    }
}

/// What rendering `prepared` to `outputs` will hold at its peak (see [`MemoryEstimate`]).
pub fn estimate_memory(prepared: &Prepared, exr: &ExrOptions, outputs: &[PathBuf]) -> MemoryEstimate {
    use std::mem::size_of_val;
    let scene = &prepared.scene;
    let meshes: usize = scene.meshes.iter().map(Mesh::bytes).sum();
    let textures: usize = scene.textures.iter().map(|t| size_of_val(&t.texels[..]) + size_of_val(&t.alpha[..])).sum();
    let triangles: u64 = scene.meshes.iter().map(|m| m.indices().len() as u64).sum();
    let spec = &prepared.film;
    let pixels = spec.region.pixels();
    let max_depth = if scene.has_mirrors() || scene.has_transmission() { prepared.settings.max_depth } else { 0 };
    let bounces = integrator::bounce_names(spec.bounce_layers, max_depth).len() as u64;
    let lights = if spec.light_layers { scene.lights.len() as u64 } else { 0 };
    let per_pixel = if spec.analysis {
        std::mem::size_of::<crate::film::PixelValue>() as u64
    } else {
        std::mem::size_of::<(Rgb, f32)>() as u64
    } + bounces * std::mem::size_of::<Rgb>() as u64
        + lights * std::mem::size_of::<whitted_shading::LocalTerms>() as u64;
    // Each EXR is encoded whole before it is written, block by block: its compressed
    // blocks, at most about as large as the raw channels (noise does not compress), and
    // under --half the half planes beside them (measured: 2048x2048 --aov all --half
    // peaked at 1591 MiB, film 1.0 GiB); a PNG, its 8-bit pixels and the file.
    let encode = outputs
        .iter()
        .map(|p| match output::Format::from_path(p) {
            Ok(output::Format::Exr) => {
                let channels = 4 + exr.aovs.iter().map(|a| a.channel_count(bounces, lights)).sum::<u64>();
                channels * 4 * pixels
            }
            _ => 2 * 4 * pixels,
        })
        .max()
        .unwrap_or(0);
    MemoryEstimate {
        scene: (meshes + textures) as u64,
        build: BUILD_BYTES_PER_TRIANGLE * triangles,
        accel: ACCEL_BYTES_PER_TRIANGLE * triangles,
        film: per_pixel * pixels,
        encode,
    }
}

/// A pool of `threads` workers (0: one per core) for the BVH build and the render.
///
/// # Errors
/// [`Error::ThreadPool`] when the threads cannot be started.
pub fn thread_pool(threads: usize) -> Result<rayon::ThreadPool, Error> {
    if threads > MAX_THREADS {
        return Err(Error::TooManyThreads { threads });
    }
    rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(Error::ThreadPool)
}

/// The most worker threads a render starts: more only cost their start-up (5000 took
/// minutes on a 64x48 image) on any machine whitted runs on.
pub const MAX_THREADS: usize = 1024;

/// Builds the BVH over the scene's meshes (which move into it).
pub fn build_accel(scene: &mut Scene, quality: BvhQuality) -> Accel {
    Accel::build(std::mem::take(&mut scene.meshes), quality)
}

/// Renders a prepared scene (in the current rayon pool), telling `observer` how far it
/// has got.
pub fn render(prepared: &Prepared, accel: &Accel, observer: &dyn Observer) -> Rendered {
    render_with(prepared, &prepared.settings, accel, observer)
}

/// [`render`] with other settings than the prepared ones (a study's sweep).
pub fn render_with(prepared: &Prepared, settings: &Settings, accel: &Accel, observer: &dyn Observer) -> Rendered {
    let region = prepared.film.region;
    let tiles = integrator::n_tiles(region.width(), region.height());
    observer.render_started(tiles);
    let deadline = prepared.deadline;
    let stop = || observer.interrupted() || deadline.is_some_and(|d| Instant::now() >= d);
    let progress = |done, total| observer.tiles_done(done, total);
    let rendered =
        integrator::render_until(&prepared.scene, accel, &prepared.camera, &prepared.film, settings, &progress, &stop);
    observer.render_finished();
    rendered
}

/// After a render: the summary (with the notes on left-out triangles and the stability
/// audit, an error under `--strict` before anything is written), then every output, all
/// or none of them.
///
/// # Errors
/// [`Error::Strict`] with a non-empty audit; a failed write.
pub fn finish(
    job: &Job,
    prepared: &Prepared,
    bvh: BuildStats,
    rendered: &Rendered,
    observer: &dyn Observer,
) -> Result<Summary, Error> {
    let mut batch = output::Batch::new();
    let summary = finish_into(&mut batch, job, prepared, bvh, rendered, observer)?;
    batch.commit()?;
    Ok(summary)
}

/// [`finish`], with the outputs staged in `batch` (committed by the caller, with the
/// rest of a set of outputs).
///
/// # Errors
/// As [`finish`].
pub fn finish_into(
    batch: &mut output::Batch,
    job: &Job,
    prepared: &Prepared,
    bvh: BuildStats,
    rendered: &Rendered,
    observer: &dyn Observer,
) -> Result<Summary, Error> {
    let scene = &prepared.scene;
    let mut notes = Vec::new();
    if bvh.n_degenerate + bvh.n_duplicates > 0 {
        notes.push(format!(
            "left out {} triangles without area (or with a non-finite vertex) and {} exact duplicates",
            bvh.n_degenerate, bvh.n_duplicates
        ));
    }
    let audit = audit(&rendered.counters);
    if job.strict && !audit.is_empty() {
        return Err(Error::Strict { scene: scene.name.clone(), audit: audit_line(&audit) });
    }
    let writes_png = job.outputs.iter().any(|p| matches!(output::Format::from_path(p), Ok(output::Format::Png)));
    let exposure = writes_png.then(|| png_exposure(job.exposure, scene, &rendered.film));
    let display = Display { exposure: exposure.map_or(0.0, |(ev, _)| ev), ..job.display };
    let summary = Summary {
        exposure,
        scene: scene.name.clone(),
        width: prepared.film.width,
        height: prepared.film.height,
        region: prepared.film.region,
        spp: prepared.settings.spp,
        max_depth: rendered.max_depth,
        ao_distance: rendered.ao_distance,
        n_triangles: bvh.n_triangles,
        n_lights: scene.lights.len(),
        load_time: prepared.load_time,
        bvh,
        render_time: rendered.render_time,
        counters: rendered.counters,
        outputs: job.outputs.clone(),
        notes,
        audit,
        memory_estimate: prepared.memory_estimate,
    };
    observer.finished(&summary);
    let mut provenance = provenance(job, prepared, &summary);
    if !rendered.complete() {
        let why = stop_reason(job, rendered, observer).unwrap_or(Stop::Interrupted);
        let ranges: Vec<String> = rendered.rows_rendered.iter().map(|(a, b)| format!("{a}-{}", b - 1)).collect();
        let (n, height) = (rendered.n_rows_rendered(), rendered.film.height);
        let rows = format!("{n} of {height} rows rendered ({})", ranges.join(", "));
        provenance.push("partial", format!("{why}: {rows}; the others are 0 with alpha 0"));
    }
    for (layer, name) in rendered.film.light_names.iter().zip(&scene.light_names) {
        provenance.push(layer.clone(), name.clone());
    }
    for path in &job.outputs {
        batch.stage_film(&rendered.film, path, &display, &job.exr, &provenance)?;
    }
    Ok(summary)
}

/// The PNG exposure of `film` in stops, and where it came from: the flag's stops; the
/// metered exposure for `auto`, and for `scene` when the scene sets none and has
/// materials in viewer units; the scene's own; else 0. [`finish`] and `whitted
/// compare`'s panels take it from here.
pub fn png_exposure(choice: Exposure, scene: &Scene, film: &crate::film::Film) -> (f32, &'static str) {
    match (choice, scene.exposure) {
        (Exposure::Stops(ev), _) => (ev, "--exposure"),
        (Exposure::Auto, _) => (output::png::auto_exposure(film), "auto"),
        (Exposure::Scene, Some(ev)) => (ev, "scene"),
        (Exposure::Scene, None) if scene.has_viewer_units() => (output::png::auto_exposure(film), "auto"),
        (Exposure::Scene, None) => (0.0, "scene"),
    }
}

/// The stability audit: the counts that say a value was not what the model asks for,
/// each with what it counts. Empty for a clean render; `--strict` makes a non-empty
/// audit an error. Self-hits avoided are not in it: they are the guard working (hits
/// within the error bound of a ray's origin, non-zero in ordinary scenes), counted in
/// the EXR header and in docs/stability.md.
pub fn audit(c: &Counters) -> Vec<(&'static str, u64)> {
    [
        ("non-finite samples (written as black)", c.non_finite_samples),
        ("light terms clamped to the largest finite value", c.clamped_terms),
        ("shadow rays blocked by their own triangle", c.own_surface_shadows),
    ]
    .into_iter()
    .filter(|&(_, n)| n > 0)
    .collect()
}

/// What the scene lets the renderer skip, for the notes.
pub fn left_out(scene: &Scene, settings: &Settings) -> Vec<String> {
    let mut out = Vec::new();
    if !scene.has_mirrors() && !scene.has_transmission() && settings.max_depth > 0 {
        out.push(format!(
            "reflection rays (no material reflects or transmits; --max-depth {} has nothing to do)",
            settings.max_depth
        ));
    }
    if scene.materials.iter().all(|m| m.base_color_texture.is_none()) {
        out.push("texture coordinates and textures (no material is textured)".into());
    }
    out
}

/// The EXR header's record of a render: what was asked, what the scene was, what it
/// cost and what the stability audit counted.
fn provenance(job: &Job, prepared: &Prepared, s: &Summary) -> Provenance {
    let (scene_hash, camera) = (prepared.scene_hash, &prepared.camera);
    let model = match job.settings.model {
        Some(Model::Phong) => "phong (all materials)",
        Some(Model::Blinn) => "blinn (all materials)",
        None => "per material",
    };
    let projection = match camera.projection {
        Projection::Perspective { yfov } => format!("perspective yfov {yfov}"),
        Projection::Orthographic { ymag } => format!("orthographic ymag {ymag}"),
    };
    let settings = &job.settings;
    let mut p = Provenance::new(&job.command_line);
    p.push("scene", s.scene.clone());
    p.push("sceneHashFnv1a64", format!("{scene_hash:016x}"));
    p.push(
        "externalFilesHashFnv1a64",
        prepared.external_hash.map_or("none (the scene is one file)".into(), |(h, n)| {
            format!("{h:016x} ({n} file{})", if n == 1 { "" } else { "s" })
        }),
    );
    p.push("resolution", format!("{}x{}", s.width, s.height));
    // The part rendered (the data window holds the same), and how it was asked for:
    // what `whitted merge` and `whitted check` read (docs/farm.md).
    p.push("region", s.region.to_string());
    if let Some(Part::Tile { index, count }) = job.part {
        p.push("tile", format!("{index}/{count}"));
    }
    if let Some(f) = job.frame {
        p.push("frame", f.number.to_string());
        p.push("frames", format!("{}-{}", f.first, f.last));
        p.push("fps", f.fps.to_string());
    }
    p.push("time", job.time.map_or("rest pose".into(), |t| t.to_string()));
    p.push("spp", s.spp.to_string());
    p.push("sampler", settings.sampler.name());
    p.push("layers", job.exr.aovs.iter().map(|a| a.name()).collect::<Vec<_>>().join(","));
    p.push("precision", if job.exr.half { "half (Z, P and ids float)" } else { "float" });
    p.push("maxDepth", s.max_depth.to_string());
    p.push("seed", settings.seed.to_string());
    p.push("model", model);
    p.push("shading", format!("{:?}", settings.shading).to_lowercase());
    p.push("brdf", if settings.brdf { "classic materials normalised" } else { "as each material says" });
    p.push("glassShadows", format!("{:?}", settings.shadow_rule).to_lowercase());
    p.push("ambient", format!("{:?}", settings.ambient).to_lowercase());
    p.push("aoSamples", settings.ao_samples.to_string());
    p.push("aoDistance", s.ao_distance.map_or("none (no occlusion measured)".into(), |d| d.to_string()));
    // What was asked, beside what it came to: a frame's default distance follows its pose.
    p.push(
        "aoDistanceGiven",
        settings.ao_distance.map_or("no (a tenth of the posed scene's size)".into(), |d| d.to_string()),
    );
    p.push("falloff", job.falloff.name());
    p.push("spot", job.cone.name());
    p.push("camera", format!("{} ({projection})", camera.name));
    p.push("cameraIndex", job.camera.to_string());
    let v = |v: Vec3| format!("{} {} {}", v.x, v.y, v.z);
    p.push(
        "cameraPose",
        format!("position {}, forward {}, up {}", v(camera.position), v(camera.forward), v(camera.up)),
    );
    let b = prepared.scene.background;
    p.push("background", format!("{} {} {}", b.r, b.g, b.b));
    // Where it came from: a default grey follows the posed scene, so it may change from
    // frame to frame where a given one does not.
    let from = match (job.background, prepared.scene.background_given) {
        (Some(c), _) => format!("--background {} {} {}", c.r, c.g, c.b),
        (None, true) => "by the scene".into(),
        (None, false) => "no (whitted's default for the scene)".into(),
    };
    p.push("backgroundGiven", from);
    p.push("minThroughput", settings.min_throughput.to_string());
    p.push("rouletteFrom", settings.roulette_from.map_or("off".into(), |d| d.to_string()));
    p.push(TIME_KEYS[0], format!("{:.6}", s.bvh.build_time.as_secs_f64()));
    p.push(TIME_KEYS[1], format!("{:.6}", s.render_time.as_secs_f64()));
    for (key, value) in counter_entries(&s.counters) {
        p.push(key, value);
    }
    p
}

/// The header's names of the times a render records: the BVH build's and the render's,
/// in seconds. `whitted merge` sums them over the parts.
pub const TIME_KEYS: [&str; 2] = ["bvhBuildSeconds", "renderSeconds"];

/// The counters a render records, by their header names, as the header writes them.
/// The one list of them: `whitted merge` sums exactly these over the parts (and does
/// not take them for settings the parts must share).
pub fn counter_entries(c: &Counters) -> [(&'static str, String); 16] {
    [
        ("primaryRays", c.primary_rays.to_string()),
        ("shadowRays", c.shadow_rays.to_string()),
        ("reflectionRays", c.reflection_rays.to_string()),
        ("refractionRays", c.refraction_rays.to_string()),
        ("totalInternalReflections", c.total_internal_reflections.to_string()),
        ("occlusionRays", c.occlusion_rays.to_string()),
        ("passThroughRays", c.pass_through_rays.to_string()),
        ("nonFiniteSamples", c.non_finite_samples.to_string()),
        ("clampedLightTerms", c.clamped_terms.to_string()),
        ("selfHitsAvoided", c.self_hits_avoided.to_string()),
        ("ownSurfaceShadowRays", c.own_surface_shadows.to_string()),
        ("lightsBehindSurface", c.below_surface.to_string()),
        ("pathsCutAtDepth", c.depth_limited.to_string()),
        ("pathsCutByThroughput", c.throughput_cut.to_string()),
        ("pathsEndedByRoulette", c.roulette_stopped.to_string()),
        ("droppedThroughput", format!("{:e}", c.dropped_throughput)),
    ]
}

/// FNV-1a, 64 bit: a short fingerprint of the scene file for the EXR header.
fn fnv1a64(bytes: &[u8]) -> u64 {
    fnv1a64_from(0xcbf29ce484222325, bytes)
}

/// FNV-1a 64 of `bytes` after those that gave `hash`.
fn fnv1a64_from(hash: u64, bytes: &[u8]) -> u64 {
    bytes.iter().fold(hash, |h, &b| (h ^ b as u64).wrapping_mul(0x100000001b3))
}

/// FNV-1a 64 of the contents of `files` one after the other, read in pieces (a buffer
/// may be gigabytes), and how many; `None` for none.
///
/// # Errors
/// [`LoadError::Io`] for a file that cannot be read again.
fn external_files_hash(files: &[PathBuf]) -> Result<Option<(u64, usize)>, Error> {
    use std::io::Read;
    if files.is_empty() {
        return Ok(None);
    }
    let mut hash = 0xcbf29ce484222325;
    let mut piece = vec![0u8; 1 << 20];
    for path in files {
        let io = |error| crate::LoadError::Io { path: path.display().to_string(), error };
        let mut file = std::fs::File::open(path).map_err(io)?;
        loop {
            let n = file.read(&mut piece).map_err(io)?;
            if n == 0 {
                break;
            }
            hash = fnv1a64_from(hash, &piece[..n]);
        }
    }
    Ok(Some((hash, files.len())))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resolution_precedence() {
        let mut scene = Scene::default();
        assert_eq!(resolution(None, None, &scene, None).unwrap(), (640, 480));
        assert_eq!(resolution(None, None, &scene, Some(2.0)).unwrap(), (960, 480));
        scene.resolution = (Some(100), Some(50));
        assert_eq!(resolution(None, None, &scene, Some(2.0)).unwrap(), (100, 50));
        assert_eq!(resolution(Some(300), None, &scene, None).unwrap(), (300, 50));
        scene.resolution = (None, None);
        assert_eq!(resolution(Some(300), None, &scene, Some(1.5)).unwrap(), (300, 200));
        assert!(resolution(Some(0), Some(10), &scene, None).is_err());
        assert!(resolution(Some(100_000), Some(100_000), &scene, None).is_err());
    }

    /// Every counter reaches the header under its own name: the literal names every field
    /// (a new counter does not compile here until it is listed), each with its own value.
    #[test]
    fn every_counter_has_one_header_entry() {
        let c = Counters {
            primary_rays: 1,
            shadow_rays: 2,
            reflection_rays: 3,
            refraction_rays: 4,
            occlusion_rays: 5,
            total_internal_reflections: 6,
            pass_through_rays: 7,
            non_finite_samples: 8,
            depth_limited: 9,
            throughput_cut: 10,
            roulette_stopped: 11,
            dropped_throughput: 12.0,
            self_hits_avoided: 13,
            own_surface_shadows: 14,
            clamped_terms: 15,
            below_surface: 16,
        };
        let entries = counter_entries(&c);
        let mut values: Vec<f64> = entries.iter().map(|(_, v)| v.parse().unwrap()).collect();
        values.sort_by(f64::total_cmp);
        assert_eq!(values, (1..=16).map(f64::from).collect::<Vec<_>>());
        let mut keys: Vec<&str> = entries.iter().map(|(k, _)| *k).collect();
        keys.sort_unstable();
        keys.dedup();
        assert_eq!(keys.len(), 16);
    }

    #[test]
    fn fnv_reference_values() {
        assert_eq!(fnv1a64(b""), 0xcbf29ce484222325);
        assert_eq!(fnv1a64(b"a"), 0xaf63dc4c8601ec8c);
        // In pieces as in one: "ab" is "b" after "a".
        assert_eq!(fnv1a64_from(fnv1a64(b"a"), b"b"), fnv1a64(b"ab"));
        let dir = std::env::temp_dir().join(format!("whitted-fnv-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (a, b) = (dir.join("a.bin"), dir.join("b.bin"));
        std::fs::write(&a, vec![7u8; 3 << 20]).unwrap();
        std::fs::write(&b, b"xyz").unwrap();
        let mut both = vec![7u8; 3 << 20];
        both.extend_from_slice(b"xyz");
        assert_eq!(external_files_hash(&[a, b]).unwrap(), Some((fnv1a64(&both), 2)));
        assert_eq!(external_files_hash(&[]).unwrap(), None);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
