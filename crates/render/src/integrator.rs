//! The Whitted integrator: primary rays, local illumination with shadow rays, and mirror
//! reflection up to a bounce limit, over image tiles in parallel.
//!
//! The integrator looks at the scene before it starts and leaves out what the scene does
//! not need: without a mirror material the bounce limit is 0, whatever was asked.

use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use glam::Vec3;
use rayon::prelude::*;
use whitted_geometry::{Accel, Hit, Ray, SpawnPoint};
use whitted_shading::{
    LightSample, LocalTerms, Model, Reflectance, Rgb, SurfacePoint, Visibility, dielectric, light_contribution,
    local_illumination, phong,
};

use crate::camera::{Camera, PrimaryRays};
use crate::film::{Film, FilmSpec, PixelValue, Region};
use crate::sampler::{Sampler, path_random};
use crate::scene::{self, Scene};

/// The default of [`Settings::max_depth`].
pub const MAX_DEPTH: u32 = 5;
/// The default of [`Settings::min_throughput`].
pub const MIN_THROUGHPUT: f32 = 1e-3;
/// Bands of this many whole rows are the unit of parallel work (the "tiles" progress
/// counts). Whole rows, so that each band writes a contiguous part of the film in place.
const BAND_ROWS: u32 = 8;
/// The most bounce layers a film records one by one; deeper bounces share one more.
pub const MAX_BOUNCE_LAYERS: u32 = 16;

/// How to trace: the sampling, the recursion and its cutoffs. What the image is (its size
/// and the layers it records) is a [`FilmSpec`].
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// Samples per pixel, at least 1.
    pub spp: u32,
    /// Where each pixel's samples go.
    pub sampler: Sampler,
    /// Mirror bounces; 0 is local illumination only.
    pub max_depth: u32,
    pub seed: u64,
    /// Overrides every material's specular model.
    pub model: Option<Model>,
    /// Mirror paths stop when the product of their kr's falls below this: what they drop
    /// is at most this share of the light the next bounce would bring.
    pub min_throughput: f32,
    /// From this bounce on, Russian roulette: a path goes on with probability
    /// `q = clamp(throughput, 0.05, 0.8)` and its further light is divided by `q`. The
    /// image's expected value is unchanged (up to `max_depth`) but it becomes noisy
    /// where deep bounces matter; for mirrors that absorb nothing (kr = 1) it is what
    /// stops paths early. `None` (the default) keeps the exact sum.
    pub roulette_from: Option<u32>,
    /// How often the local lighting is evaluated (`--shading`).
    pub shading: Frequency,
    /// Reads classic materials (`whitted_phong`) as BRDFs: the Lambert `kd/π` and the
    /// energy-normalised lobe ([`whitted_shading::Units::Normalised`], `--brdf`).
    pub brdf: bool,
    /// What transmissive surfaces do to shadow rays (`--glass-shadows`).
    pub shadow_rule: ShadowRule,
    /// The ambient term as it stands, or times the ambient occlusion (`--ambient`).
    pub ambient: Ambient,
    /// Occlusion rays per shaded point ([`DEFAULT_AO_SAMPLES`] unless asked).
    pub ao_samples: u32,
    /// How far occlusion rays look; `None`: a tenth of the scene's bounding-box diagonal.
    pub ao_distance: Option<f32>,
}

/// The default of [`Settings::ao_samples`].
pub const DEFAULT_AO_SAMPLES: u32 = 16;

/// What the ambient term is (`--ambient`; docs/models.md).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Ambient {
    /// The notes' constant `Ia ka` (and each light's ambient term), the same everywhere.
    #[default]
    Constant,
    /// The ambient term times the ambient occlusion at the point: the share of
    /// cosine-weighted directions over the normal that reach [`Settings::ao_distance`]
    /// unblocked, from [`Settings::ao_samples`] rays.
    Occlusion,
}

/// What a transmissive surface does to a shadow ray that crosses it
/// (`--glass-shadows`; docs/refraction.md). Either way the ray is not bent: the light
/// it finds is the one a straight line reaches.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum ShadowRule {
    /// Whitted's rule: the light is multiplied by the surface's kt (its transmission
    /// times its tint) at each surface crossed, so glass casts a light, tinted shadow.
    #[default]
    Attenuate,
    /// Transmissive surfaces block light like opaque ones: glass casts a full shadow.
    Block,
}

/// How often the lighting model is evaluated (`--shading`): the notes' question of
/// shading frequency. Mirror rays and textures look as at every pixel in all three;
/// only the local terms (ambient, diffuse, specular, with their shadow rays) move.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Frequency {
    /// At every hit (Phong shading): the default.
    #[default]
    Pixel,
    /// At the hit triangle's three vertices, with their normals, seen from the ray's
    /// origin, and interpolated across the triangle by the hit's barycentric weights
    /// (Gouraud shading).
    Vertex,
    /// Once per triangle, at its centroid with its geometric normal (flat shading).
    Face,
}

impl Default for Settings {
    /// What `whitted render` does without options: one sample per pixel, [`MAX_DEPTH`]
    /// bounces, the default cutoff, no roulette.
    fn default() -> Self {
        Self {
            spp: 1,
            sampler: Sampler::default(),
            max_depth: MAX_DEPTH,
            seed: 0,
            model: None,
            min_throughput: MIN_THROUGHPUT,
            roulette_from: None,
            shading: Frequency::Pixel,
            brdf: false,
            shadow_rule: ShadowRule::Attenuate,
            ambient: Ambient::Constant,
            ao_samples: DEFAULT_AO_SAMPLES,
            ao_distance: None,
        }
    }
}

impl Settings {
    /// The defaults with a bounce limit of `max_depth`.
    pub fn with_depth(max_depth: u32) -> Self {
        Self { max_depth, ..Self::default() }
    }
}

/// Counts gathered during a render (summed over tiles; independent of thread count).
/// Besides the ray counts, these are the stability audit (docs/stability.md).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Counters {
    pub primary_rays: u64,
    pub shadow_rays: u64,
    pub reflection_rays: u64,
    /// Rays transmitted through a transmissive surface (refracted, or straight on
    /// through a thin one).
    pub refraction_rays: u64,
    /// Rays that measured ambient occlusion.
    pub occlusion_rays: u64,
    /// Hits on a transmissive solid from inside past the critical angle: everything
    /// reflected, no refracted ray.
    pub total_internal_reflections: u64,
    /// Camera and mirror rays continued past the back of a single-sided surface (glTF's
    /// `doubleSided: false`, invisible from behind as viewers draw it).
    pub pass_through_rays: u64,
    /// Samples whose radiance was NaN or infinite; they were replaced by black.
    pub non_finite_samples: u64,
    /// Mirror hits that wanted another bounce at the depth limit.
    pub depth_limited: u64,
    /// Mirror hits that stopped because their throughput fell below
    /// [`Settings::min_throughput`].
    pub throughput_cut: u64,
    /// Mirror hits where Russian roulette ended the path.
    pub roulette_stopped: u64,
    /// The throughput (product of kr's, max channel) of the bounces not followed, summed
    /// over the paths cut by depth or throughput: the light they drop is at most this
    /// times the brightest radiance a bounce could bring, divided by the sample count.
    pub dropped_throughput: f64,
    /// Hits rejected because their `t` was not conservatively above zero: a secondary
    /// ray finding its own surface again through rounding.
    pub self_hits_avoided: u64,
    /// Shadow rays blocked by the very triangle they left (should be 0: a failure of
    /// the origin offset).
    pub own_surface_shadows: u64,
    /// Light terms clamped to `whitted_shading::MAX_TERM` (intensities near 1e30 at
    /// distances near zero).
    pub clamped_terms: u64,
    /// Lights in front of the shading normal but behind the geometric surface. They give
    /// no light when the line from the shadow point to them crosses the facet itself
    /// (no leak through thin walls), and are traced as usual otherwise (smooth
    /// terminators on coarse smooth meshes).
    pub below_surface: u64,
}

impl std::ops::AddAssign for Counters {
    fn add_assign(&mut self, o: Counters) {
        self.primary_rays += o.primary_rays;
        self.shadow_rays += o.shadow_rays;
        self.reflection_rays += o.reflection_rays;
        self.refraction_rays += o.refraction_rays;
        self.occlusion_rays += o.occlusion_rays;
        self.total_internal_reflections += o.total_internal_reflections;
        self.pass_through_rays += o.pass_through_rays;
        self.non_finite_samples += o.non_finite_samples;
        self.depth_limited += o.depth_limited;
        self.throughput_cut += o.throughput_cut;
        self.roulette_stopped += o.roulette_stopped;
        self.dropped_throughput += o.dropped_throughput;
        self.self_hits_avoided += o.self_hits_avoided;
        self.own_surface_shadows += o.own_surface_shadows;
        self.clamped_terms += o.clamped_terms;
        self.below_surface += o.below_surface;
    }
}

impl Counters {
    pub fn total_rays(&self) -> u64 {
        self.primary_rays
            + self.shadow_rays
            + self.reflection_rays
            + self.refraction_rays
            + self.occlusion_rays
            + self.pass_through_rays
    }
}

/// The result of a render.
pub struct Rendered {
    pub film: Film,
    pub counters: Counters,
    pub render_time: Duration,
    /// The bounce limit actually used (0 when nothing reflects).
    pub max_depth: u32,
    /// How far occlusion rays look ([`Settings::ao_distance`] resolved), when occlusion is
    /// measured (by `--ambient occlusion` or the occlusion layer).
    pub ao_distance: Option<f32>,
    /// The rows rendered, as sorted ranges `[start, end)` of the whole image's rows: all
    /// of the film's, unless `stop` asked the render to end early. The other rows hold
    /// zeros (alpha 0).
    pub rows_rendered: Vec<(u32, u32)>,
}

impl Rendered {
    /// Whether every row was rendered.
    pub fn complete(&self) -> bool {
        self.n_rows_rendered() == self.film.height
    }

    /// How many rows were rendered.
    pub fn n_rows_rendered(&self) -> u32 {
        self.rows_rendered.iter().map(|(a, b)| b - a).sum()
    }
}

/// Renders `scene` through `camera`. `progress` is called after each finished band of rows
/// with the number of bands ("tiles") done and the total (from any thread).
pub fn render(
    scene: &Scene,
    accel: &Accel,
    camera: &Camera,
    spec: &FilmSpec,
    settings: &Settings,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Rendered {
    render_until(scene, accel, camera, spec, settings, progress, &|| false)
}

/// [`render`], asking `stop` before each row: once it says yes, the rows not yet started
/// are left black (see [`Rendered::rows_rendered`]).
pub fn render_until(
    scene: &Scene,
    accel: &Accel,
    camera: &Camera,
    spec: &FilmSpec,
    settings: &Settings,
    progress: &(dyn Fn(usize, usize) + Sync),
    stop: &(dyn Fn() -> bool + Sync),
) -> Rendered {
    let start = Instant::now();
    let refractive = scene.has_transmission();
    let measures_occlusion = spec.occlusion || settings.ambient == Ambient::Occlusion;
    let max_depth = if scene.has_mirrors() || refractive { settings.max_depth } else { 0 };
    let bounce_names = bounce_names(spec.bounce_layers, max_depth);
    let n_lights = if spec.light_layers { scene.lights.len() } else { 0 };
    let (width, height) = (spec.width, spec.height);
    let region = spec.region;
    assert!(region.inside(width, height), "region {region} outside the {width}x{height} image");
    let tracer = Tracer {
        scene,
        accel,
        camera,
        settings,
        width,
        height,
        region,
        max_depth,
        rays: camera.rays(width as f32 / height as f32),
        n_bounce_slots: bounce_names.len(),
        n_light_slots: n_lights,
        transparent: scene.has_transparency() || (refractive && settings.shadow_rule == ShadowRule::Attenuate),
        refractive,
        first_hit_occlusion: measures_occlusion,
        // Only what measures occlusion needs its distance (the default reads every vertex).
        ao_distance: match (measures_occlusion, settings.ao_distance) {
            (false, _) => 0.0,
            (true, Some(d)) => d,
            (true, None) => scene::bounds_of(accel.meshes()).map_or(1.0, |(lo, hi)| {
                // A tenth of the diagonal (1 where it is 0 or overflows).
                let d = (hi - lo).length() * 0.1;
                if d > 0.0 && d.is_finite() { d } else { 1.0 }
            }),
        },
    };
    let n_tiles = n_tiles(region.width(), region.height());
    let done = std::sync::atomic::AtomicUsize::new(0);
    let band_done = || progress(done.fetch_add(1, Ordering::Relaxed) + 1, n_tiles);
    let (mut bounces, mut lights) = (Vec::new(), Vec::new());
    let rendered_rows = std::sync::Mutex::new(Vec::new());
    let rows = Rows { stop, rendered: &rendered_rows };
    let (pixels, beauty, counters) = if spec.analysis {
        let (pixels, counters) = tracer.fill_bands(&mut bounces, &mut lights, |v| v, &band_done, &rows);
        (pixels, Vec::new(), counters)
    } else {
        let (beauty, counters) =
            tracer.fill_bands(&mut bounces, &mut lights, |v| (v.color, v.alpha), &band_done, &rows);
        (Vec::new(), beauty, counters)
    };
    let film = Film {
        width: region.width(),
        height: region.height(),
        origin: (region.x0, region.y0),
        full_size: (width, height),
        pixels,
        beauty,
        bounce_names,
        bounces,
        light_names: (0..n_lights).map(|i| format!("light{i}")).collect(),
        lights,
    };
    let counters = counters.into_iter().fold(Counters::default(), |mut sum, c| {
        sum += c;
        sum
    });
    // Whenever occlusion is measured, whether or not this region's rays found a surface
    // to measure it at: the parts of one render must say the same.
    let ao_distance = measures_occlusion.then_some(tracer.ao_distance);
    let mut ranges: Vec<(u32, u32)> = rendered_rows.into_inner().unwrap_or_else(|e| e.into_inner());
    ranges.sort_unstable();
    let mut rows_rendered: Vec<(u32, u32)> = Vec::new();
    for (a, b) in ranges {
        match rows_rendered.last_mut() {
            Some(last) if last.1 == a => last.1 = b,
            _ => rows_rendered.push((a, b)),
        }
    }
    Rendered { film, counters, render_time: start.elapsed(), max_depth, ao_distance, rows_rendered }
}

/// Whether to go on with the next row, and which rows each band rendered.
struct Rows<'a> {
    stop: &'a (dyn Fn() -> bool + Sync),
    rendered: &'a std::sync::Mutex<Vec<(u32, u32)>>,
}

/// Asks the kernel to map the pages under `slice` (memory about to be written) in one
/// call (Linux's `MADV_POPULATE_WRITE`, 5.14 and later; a hint, ignored where it fails),
/// instead of one page fault per 4 KiB page as the band writes it: on this machine's
/// virtual machine a fault costs microseconds, and a 1920x1080 render of mirrors.gltf
/// to EXR spent 0.59-0.69 s of system time in them, 0.51-0.55 s with the film's planes
/// populated (3 runs each, docs/performance.md). Each band does its own part, in
/// parallel.
fn prefault<T>(slice: &mut [std::mem::MaybeUninit<T>]) {
    #[cfg(target_os = "linux")]
    {
        const PAGE: usize = 4096;
        let start = slice.as_mut_ptr() as usize;
        let (first, end) = (start.next_multiple_of(PAGE), (start + std::mem::size_of_val(slice)) & !(PAGE - 1));
        if end > first {
            // SAFETY: [first, end) lies inside `slice`, memory this band owns and is about
            // to overwrite whole; populating its pages changes no value the program can
            // read (they hold nothing initialised).
            unsafe {
                libc::madvise(first as *mut libc::c_void, end - first, libc::MADV_POPULATE_WRITE);
            }
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = slice;
}

/// `terms` times `share` (the same bits for a share of 1).
fn scaled(terms: LocalTerms, share: f32) -> LocalTerms {
    LocalTerms {
        ambient: terms.ambient * share,
        diffuse: terms.diffuse * share,
        specular: terms.specular * share,
        ..terms
    }
}

/// `plane` cut into `n` parts of `size` (the last one shorter); `n` empty parts when
/// `size` is 0 (the plane is not recorded).
fn cut<T>(plane: &mut [T], size: usize, n: usize) -> Vec<&mut [T]> {
    if size == 0 {
        return (0..n).map(|_| &mut [][..]).collect();
    }
    plane.chunks_mut(size).collect()
}

/// How many tiles a `width x height` render is cut into (the `total` its progress
/// counts to).
/// (Bands of whole rows: the width does not change the count.)
pub fn n_tiles(_width: u32, height: u32) -> usize {
    height.div_ceil(BAND_ROWS) as usize
}

/// The names of the bounce layers recorded for `wanted` layers at bounce limit `max_depth`.
pub fn bounce_names(wanted: u32, max_depth: u32) -> Vec<String> {
    let k = wanted.min(max_depth).min(MAX_BOUNCE_LAYERS);
    let mut names: Vec<String> = (1..=k).map(|b| format!("bounce{b}")).collect();
    if k > 0 && max_depth > k {
        names.push("bounce_rest".into());
    }
    names
}

/// What a band of rows keeps while it renders: its bounce and light layers, pixel by
/// pixel (copied into the film when the band ends), its counters, and the scratch space
/// of its paths. Its pixels go into the film directly.
struct BandScratch {
    counters: Counters,
    bounces: Vec<Rgb>,
    lights: Vec<LocalTerms>,
    /// Scratch space for the samples' secondary rays, reused.
    paths: Paths,
}

/// Scratch space for secondary rays: the followed bounces of a mirror chain
/// ([`Tracer::mirror_chain`]) and the rays still to trace of a ray tree
/// ([`Tracer::ray_tree`]).
#[derive(Default)]
struct Paths {
    chain: Vec<Bounce>,
    tree: Vec<Node>,
}

/// The most surfaces a ray is continued through: single-sided back faces and cut-outs'
/// holes for camera and mirror rays, surfaces that pass light for shadow rays, BLEND
/// surfaces composited over each other.
pub const MAX_LAYERS: u32 = 64;

/// What one sample records for the analysis layers, beside its radiance.
struct SampleRecord<'a> {
    first: Option<FirstHit>,
    /// What each bounce brought (throughput times the local light or background found
    /// there), by [`Tracer::n_bounce_slots`] slot; the last slot may gather the rest.
    bounces: [Rgb; MAX_BOUNCE_LAYERS as usize + 1],
    /// Each light's terms at the first hit, when recorded.
    lights: &'a mut [LocalTerms],
    /// The background seen, times the share of the sample's light that reached it.
    background: Rgb,
    /// The share of the sample's light that surfaces gave (1 for an opaque hit, 0 for a
    /// miss): the pixel's alpha.
    coverage: f32,
}

struct Tracer<'a> {
    scene: &'a Scene,
    accel: &'a Accel,
    camera: &'a Camera,
    /// The camera's rays for this image.
    rays: PrimaryRays<'a>,
    settings: &'a Settings,
    /// The whole image's size, which places the camera's rays.
    width: u32,
    height: u32,
    /// The pixels rendered.
    region: Region,
    max_depth: u32,
    /// How many bounce and light layers the film records.
    n_bounce_slots: usize,
    n_light_slots: usize,
    /// True when shadow rays may pass surfaces: some material lets light through
    /// ([`Scene::has_transparency`]), or transmits it under [`ShadowRule::Attenuate`].
    transparent: bool,
    /// True when some material transmits ([`Scene::has_transmission`]): secondary rays
    /// then branch ([`Tracer::ray_tree`]) instead of following one mirror chain.
    refractive: bool,
    /// True when the occlusion at the first hit is measured: for the film's layer, or
    /// for `--ambient occlusion`.
    first_hit_occlusion: bool,
    /// How far occlusion rays look (resolved [`Settings::ao_distance`]).
    ao_distance: f32,
}

/// Shadow rays from one shaded point, over the BVH's occlusion query.
struct ShadowRays<'a> {
    accel: &'a Accel,
    /// Where shadow rays start (see [`Accel::shadow_point`]), its error bound and the
    /// geometric normal on the viewer's side.
    from: SpawnPoint,
    lights: &'a [whitted_shading::Light],
    hit: &'a Hit,
    /// The scene, when some material lets light through (alpha MASK or BLEND, or
    /// transmission under [`ShadowRule::Attenuate`]): shadow rays then walk from surface
    /// to surface ([`ShadowRays::through`]).
    transparent: Option<&'a Scene>,
    /// True when transmissive surfaces pass their kt ([`ShadowRule::Attenuate`]).
    glass_passes: bool,
    rays: u64,
    /// The shares of the lights found unblocked, summed (each 1 when unblocked).
    visible: f32,
    below_surface: u64,
    too_close: u32,
    own_surface: u64,
}

impl Visibility for ShadowRays<'_> {
    fn light_share(&mut self, light_idx: usize, sample: &LightSample) -> Rgb {
        let light = &self.lights[light_idx];
        let geometric_normal = self.from.geometric_normal;
        // The shading normal may see a light that the facet itself faces away from. The
        // shadow ray then starts on the viewer's side of the facet, so that the surface
        // it must pass blocks it (a light behind a thin wall: no leak), while near a
        // smooth sphere's terminator it passes beside the facets (no stepped bands). The
        // line through the facet itself is settled first, without a ray, since near a
        // vertex the lifted point sits within rounding of the facet.
        let behind = geometric_normal.dot(sample.to_light) <= 0.0;
        if behind {
            self.below_surface += 1;
            let toward = match light.position() {
                Some(position) => position - self.from.point,
                None => sample.to_light,
            };
            if self.accel.crosses_own_triangle(self.hit, self.from.point, toward) {
                return Rgb::BLACK;
            }
        }
        self.rays += 1;
        // Behind the facet, the ray starts on the viewer's side of it so that it meets
        // the rest of the surface it has to pass (a coplanar neighbour, the wall's other
        // triangle) instead of starting beyond it.
        let side = if behind { geometric_normal } else { sample.to_light };
        let ray = match light.position() {
            Some(position) => self.from.spawn_ray_to(side, position),
            None => self.from.spawn_ray_from_side(side, sample.to_light),
        };
        match self.transparent {
            Some(scene) => {
                let share = self.through(scene, ray, light.position());
                self.visible += share.mean();
                share
            }
            None => match self.accel.occluder(&ray, &mut self.too_close) {
                None => {
                    self.visible += 1.0;
                    Rgb::WHITE
                }
                Some(blocker) => {
                    self.own_surface += u64::from(!behind && blocker == (self.hit.mesh, self.hit.triangle));
                    Rgb::BLACK
                }
            },
        }
    }
}

impl ShadowRays<'_> {
    /// The share of the light that passes along the shadow ray `ray` (toward the point
    /// light at `position`, or, without one, a directional light) in a scene with
    /// materials that let light through: the ray goes from surface to surface, each
    /// passing `1 - coverage` of the light (a cut-out's hole all of it, a BLEND
    /// surface `1 - alpha`) and, where it covers, its kt (Whitted's rule for
    /// transmissive surfaces: attenuated, not bent; none with
    /// [`ShadowRule::Block`]), up to [`MAX_LAYERS`] of them. Leaving an absorbing solid
    /// (through the side its normals face), the light also loses what the segment
    /// since the previous surface (or the ray's start) absorbs.
    fn through(&mut self, scene: &Scene, mut ray: Ray, position: Option<Vec3>) -> Rgb {
        let mut share = Rgb::WHITE;
        let mut segment_start = ray.origin;
        for _ in 0..MAX_LAYERS {
            let Some(hit) = self.accel.closest_hit_counted(&ray, &mut self.too_close) else {
                return share;
            };
            let material = &scene.materials[hit.material as usize];
            let uvs = [hit.uv, hit.uv1];
            let coverage = material.coverage(&scene.textures, &uvs, hit.color);
            let passed = match (self.glass_passes, coverage > 0.0) {
                (true, true) => material.transmission_at(&scene.textures, &uvs, hit.color).map(|t| {
                    let leaving = !t.thin && outward_normal(&hit).dot(ray.direction) > 0.0;
                    if leaving { t.kt() * t.absorbed((hit.point - segment_start).length()) } else { t.kt() }
                }),
                _ => None,
            };
            segment_start = hit.point;
            share = match passed {
                Some(kt) => share * (Rgb::grey(1.0 - coverage) + kt * coverage),
                None => share * (1.0 - coverage),
            };
            if share.is_black() {
                return Rgb::BLACK;
            }
            self.rays += 1;
            // On from the far side of the surface, toward the same light.
            let from = hit.spawn_point(hit.geometric_normal);
            ray = match position {
                Some(position) => from.spawn_ray_to(ray.direction, position),
                None => from.spawn_ray(ray.direction),
            };
        }
        Rgb::BLACK
    }
}

/// What the first hit of a sample saw, for the analysis layers.
#[derive(Clone, Copy, Default)]
struct FirstHit {
    depth: f32,
    normal: Vec3,
    albedo: Rgb,
    /// World-space position (render space plus the scene's render origin).
    position: Vec3,
    material: u32,
    instance: u32,
    /// The local terms at the first hit (three colors, not a `LocalTerms`: with its
    /// clamp count the record outgrows the 128 bytes that are copied inline, and a
    /// `memcpy` call per sample cost 0.15% of a render's instructions).
    ambient: Rgb,
    diffuse: Rgb,
    specular: Rgb,
    /// Everything the mirror bounces from the first hit added.
    reflection: Rgb,
    /// Everything the rays transmitted at the first hit added.
    transmission: Rgb,
    /// The light the surfaces seen emit.
    emission: Rgb,
    /// Share of the scene's lights that reach the first hit unblocked.
    lit: f32,
    /// The first hit's ambient occlusion, when measured (0 when not).
    occlusion: f32,
}

/// A hit as the ray that found it sees it: normals on the viewer's side, and the
/// material's terms there.
struct Shaded {
    hit: Hit,
    to_viewer: Vec3,
    geometric_normal: Vec3,
    /// The shading normal, or the geometric one where the shading normal faces away.
    normal: Vec3,
    /// 1.0 when the file's normals face the viewer as stored, -1.0 when the surface is
    /// seen from behind (for [`Accel::shadow_point`]).
    sign: f32,
    reflectance: Reflectance,
    kr: Rgb,
    /// The light the surface emits itself.
    emission: Rgb,
    /// Where the ray that found the hit started (the viewer of vertex and face shading).
    origin: Vec3,
}

/// A mirror bounce a path follows: the local light at its hit and what the hit passes on
/// of the light the next ray brings (kr times the roulette weight).
#[derive(Clone, Copy)]
struct Bounce {
    local: Rgb,
    factor: Rgb,
}

/// A secondary ray of a ray tree still to trace ([`Tracer::ray_tree`]).
#[derive(Clone, Copy)]
struct Node {
    ray: Ray,
    /// What the light the ray brings is multiplied by on its way to the camera.
    throughput: Rgb,
    /// The bounce the ray's hit will be (1 for a ray leaving the first hit).
    depth: u32,
    /// The solids the ray travels inside.
    media: Media,
}

/// The most nested solids a ray keeps track of; entering one more forgets the
/// outermost.
const MAX_MEDIA: usize = 4;

/// The transmissive solids a ray is inside, innermost last, by material: the nested
/// media of docs/refraction.md in their simple form. Entering a solid pushes its
/// material; leaving one removes the innermost entry of its material (or nothing, for
/// a ray that never entered it: a camera inside glass). The index outside a solid is
/// that of the medium below it, or 1.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Media {
    n: u8,
    inside: [u32; MAX_MEDIA],
}

impl Media {
    fn innermost(&self) -> Option<u32> {
        self.n.checked_sub(1).map(|i| self.inside[i as usize])
    }

    fn entering(mut self, material: u32) -> Media {
        if self.n as usize == MAX_MEDIA {
            self.inside.copy_within(1.., 0);
            self.n -= 1;
        }
        self.inside[self.n as usize] = material;
        self.n += 1;
        self
    }

    fn leaving(mut self, material: u32) -> Media {
        if let Some(i) = self.inside[..self.n as usize].iter().rposition(|&m| m == material) {
            self.inside.copy_within(i + 1..self.n as usize, i);
            self.n -= 1;
        }
        self
    }
}

/// The geometric normal of `hit` on the side the file's normals face (turned to the
/// shading normal's side, whatever the winding says): a solid's outside.
fn outward_normal(hit: &Hit) -> Vec3 {
    if hit.geometric_normal.dot(hit.shading_normal) < 0.0 { -hit.geometric_normal } else { hit.geometric_normal }
}

/// The mirror direction at `s`: about the shading normal, or, where that sends the ray
/// into the surface, about the geometric normal.
fn mirror_direction(s: &Shaded) -> Vec3 {
    let direction = phong::reflect(s.to_viewer, s.normal);
    if direction.dot(s.geometric_normal) <= 0.0 { phong::reflect(s.to_viewer, s.geometric_normal) } else { direction }
}

/// Where a path goes after a mirror hit.
struct Next {
    ray: Ray,
    /// See [`Bounce::factor`].
    factor: Rgb,
    /// The path's throughput on `ray`.
    throughput: Rgb,
}

impl Tracer<'_> {
    /// Renders every band of `BAND_ROWS` whole rows, in parallel, each writing its part
    /// of a new plane of pixels (`convert` making each pixel's value) and of `bounces`
    /// and `lights` (empty on entry; `n_bounce_slots` and `n_light_slots` values a pixel)
    /// in place, then calling `band_done`. Returns the plane and each band's counters.
    fn fill_bands<T: Send>(
        &self,
        bounces: &mut Vec<Rgb>,
        lights: &mut Vec<LocalTerms>,
        convert: impl Fn(PixelValue) -> T + Sync,
        band_done: &(impl Fn() + Sync),
        rows_of: &Rows,
    ) -> (Vec<T>, Vec<Counters>) {
        let width = self.region.width() as usize;
        let (nb, nl) = (self.n_bounce_slots, self.n_light_slots);
        let n_pixels = width * self.region.height() as usize;
        let (x0, y0) = (self.region.x0, self.region.y0 as usize);
        // At least one pixel a band: an empty image has no rows to cut.
        let band = (BAND_ROWS as usize * width).max(1);
        let n_bands = n_pixels.div_ceil(band);
        let mut pixels: Vec<T> = Vec::with_capacity(n_pixels);
        bounces.reserve_exact(n_pixels * nb);
        lights.reserve_exact(n_pixels * nl);
        let b_bands = cut(&mut bounces.spare_capacity_mut()[..n_pixels * nb], band * nb, n_bands);
        let l_bands = cut(&mut lights.spare_capacity_mut()[..n_pixels * nl], band * nl, n_bands);
        let counters = pixels.spare_capacity_mut()[..n_pixels]
            .par_chunks_mut(band)
            .zip(b_bands)
            .zip(l_bands)
            .enumerate()
            .map(|(b, ((rows, bo), li))| {
                prefault(rows);
                prefault(bo);
                prefault(li);
                let mut scratch = BandScratch {
                    counters: Counters::default(),
                    bounces: Vec::with_capacity(bo.len()),
                    lights: Vec::with_capacity(li.len()),
                    paths: Paths::default(),
                };
                let y0 = y0 + b * BAND_ROWS as usize;
                let mut n_rendered = 0;
                for (r, row) in rows.chunks_mut(width.max(1)).enumerate() {
                    if (rows_of.stop)() {
                        // Left as nothing seen, with the planes' parts of its pixels.
                        for out in row.iter_mut() {
                            out.write(convert(PixelValue::default()));
                        }
                        scratch.bounces.resize(scratch.bounces.len() + row.len() * nb, Rgb::BLACK);
                        scratch.lights.resize(scratch.lights.len() + row.len() * nl, LocalTerms::default());
                        continue;
                    }
                    for (x, out) in row.iter_mut().enumerate() {
                        out.write(convert(self.pixel(x0 + x as u32, (y0 + r) as u32, &mut scratch)));
                    }
                    n_rendered += 1;
                }
                if n_rendered > 0 {
                    let (start, end) = (y0 as u32, (y0 + n_rendered) as u32);
                    rows_of.rendered.lock().unwrap_or_else(|e| e.into_inner()).push((start, end));
                }
                // What the planes' set_len below relies on: the band's pixels left as many
                // bounce and light values as its parts of the planes hold.
                assert!(scratch.bounces.len() == bo.len() && scratch.lights.len() == li.len(), "band {b}");
                for (out, v) in bo.iter_mut().zip(&scratch.bounces) {
                    out.write(*v);
                }
                for (out, v) in li.iter_mut().zip(&scratch.lights) {
                    out.write(*v);
                }
                band_done();
                scratch.counters
            })
            .collect();
        // SAFETY: the bands cut the three planes whole; each band wrote every pixel of its
        // rows (the loops visit each once) and all of its parts of the bounce and light
        // planes (the assert above).
        unsafe {
            pixels.set_len(n_pixels);
            bounces.set_len(n_pixels * nb);
            lights.set_len(n_pixels * nl);
        }
        (pixels, counters)
    }

    /// Renders pixel `(x, y)`, appending its bounce and light layers to `scratch`.
    fn pixel(&self, x: u32, y: u32, scratch: &mut BandScratch) -> PixelValue {
        let spp = self.settings.spp.max(1);
        let counters = &mut scratch.counters;
        let mut value = PixelValue::default();
        let mut n_hits = 0u32;
        let mut coverage = 0.0f32;
        let (nb, nl) = (self.n_bounce_slots, self.n_light_slots);
        let bounces_at = scratch.bounces.len();
        scratch.bounces.resize(bounces_at + nb, Rgb::BLACK);
        let lights_at = scratch.lights.len();
        scratch.lights.resize(lights_at + 2 * nl, LocalTerms::default());
        // The pixel's sums, then the sample's own light terms as scratch.
        let (light_sum, light_sample) = scratch.lights[lights_at..].split_at_mut(nl);
        for i in 0..spp {
            let (dx, dy) = self.settings.sampler.sample(x, y, i, spp, self.settings.seed);
            let fx = (x as f32 + dx) / self.width as f32;
            let fy = (y as f32 + dy) / self.height as f32;
            let ray = self.rays.ray(fx, fy);
            counters.primary_rays += 1;
            light_sample.fill(LocalTerms::default());
            let mut record = SampleRecord {
                first: None,
                bounces: [Rgb::BLACK; MAX_BOUNCE_LAYERS as usize + 1],
                lights: &mut *light_sample,
                background: Rgb::BLACK,
                coverage: 0.0,
            };
            let dropped_before = counters.dropped_throughput;
            let radiance = self.trace(&ray, (x, y, i), counters, &mut record, &mut scratch.paths);
            value.dropped += (counters.dropped_throughput - dropped_before) as f32;
            if !radiance.is_finite() {
                // The sample counts as black in every layer.
                counters.non_finite_samples += 1;
                continue;
            }
            value.color += radiance;
            for (sum, b) in scratch.bounces[bounces_at..].iter_mut().zip(&record.bounces) {
                *sum += *b;
            }
            for (sum, l) in light_sum.iter_mut().zip(record.lights.iter()) {
                *sum += *l;
            }
            if let Some(f) = record.first {
                if n_hits == 0 {
                    value.material_id = f.material as f32;
                    value.instance_id = f.instance as f32;
                }
                n_hits += 1;
                value.depth += f.depth;
                value.normal += f.normal;
                value.albedo += f.albedo;
                value.position += f.position;
                value.ambient += f.ambient;
                value.diffuse += f.diffuse;
                value.specular += f.specular;
                value.reflection += f.reflection;
                value.transmission += f.transmission;
                value.emission += f.emission;
                value.shadow += f.lit;
                value.occlusion += f.occlusion;
            }
            value.background += record.background;
            coverage += record.coverage;
        }
        let inv = 1.0 / spp as f32;
        value.color = value.color * inv;
        value.alpha = coverage * inv;
        // The additive layers are means over all samples, like the beauty, so that they
        // sum to it.
        value.ambient = value.ambient * inv;
        value.diffuse = value.diffuse * inv;
        value.specular = value.specular * inv;
        value.reflection = value.reflection * inv;
        value.transmission = value.transmission * inv;
        value.emission = value.emission * inv;
        value.background = value.background * inv;
        value.dropped *= inv;
        for b in &mut scratch.bounces[bounces_at..] {
            *b = *b * inv;
        }
        for l in light_sum.iter_mut() {
            *l = LocalTerms { ambient: l.ambient * inv, diffuse: l.diffuse * inv, specular: l.specular * inv, ..*l };
        }
        scratch.lights.truncate(lights_at + nl);
        if n_hits > 0 {
            let inv_hits = 1.0 / n_hits as f32;
            value.depth *= inv_hits;
            value.normal = value.normal.normalize_or_zero();
            value.albedo = value.albedo * inv_hits;
            value.position *= inv_hits;
            value.shadow *= inv_hits;
            value.occlusion *= inv_hits;
        } else {
            (value.material_id, value.instance_id) = (-1.0, -1.0);
        }
        value
    }

    /// What a camera or mirror ray along `ray` sees, given its closest `hit`: the hit
    /// with the share of what lies behind it that it covers (1 for an opaque surface; a
    /// BLEND surface's alpha). The ray passes what it does not see, up to
    /// [`MAX_LAYERS`] surfaces (past them it sees nothing): the back of a single-sided
    /// surface (its winding's front faces away from the ray) and a cut-out's hole.
    /// Shadow rays do not pass single-sided backs: such a wall still blocks light from
    /// both sides, so no light leaks. A transmissive solid's inside is always seen.
    #[inline(always)]
    fn seen_hit(&self, ray: &Ray, mut hit: Option<Hit>, counters: &mut Counters) -> Option<(Hit, f32)> {
        let scene = self.scene;
        for _ in 0..MAX_LAYERS {
            let h = hit?;
            let material = &scene.materials[h.material as usize];
            // The inside of a solid that transmits is seen from within, whatever its
            // winding says: it is where rays leave it.
            if material.double_sided
                || h.geometric_normal.dot(ray.direction) <= 0.0
                || material.material.transmission.is_some_and(|t| !t.thin)
            {
                let coverage = material.coverage(&scene.textures, &[h.uv, h.uv1], h.color);
                if coverage > 0.0 {
                    return Some((h, coverage));
                }
            }
            hit = self.beyond(&h, ray, counters);
        }
        None
    }

    /// The closest hit past `hit` along `ray`, counted as a ray passed through.
    fn beyond(&self, hit: &Hit, ray: &Ray, counters: &mut Counters) -> Option<Hit> {
        let beyond = hit.spawn_point(hit.geometric_normal).spawn_ray(ray.direction);
        counters.pass_through_rays += 1;
        let mut too_close = 0;
        let found = self.accel.closest_hit_counted(&beyond, &mut too_close);
        counters.self_hits_avoided += too_close as u64;
        found
    }

    /// Radiance along the camera ray `ray`: the first surface seen, which records the
    /// analysis layers, and its mirror chain ([`Self::mirror_chain`]); behind a BLEND
    /// surface of alpha `a`, `1 - a` of what lies behind it, traced the same way (its
    /// light added to the same additive layers, so that they still sum to the beauty).
    /// `sample` is `(x, y, sample index)`, the key of the path's roulette decisions;
    /// `paths` is scratch space for the secondary rays.
    fn trace(
        &self,
        ray: &Ray,
        sample: (u32, u32, u32),
        counters: &mut Counters,
        record: &mut SampleRecord,
        paths: &mut Paths,
    ) -> Rgb {
        let scene = self.scene;
        // A camera ray leaves no surface: its search has no self-hit to count.
        let Some((h, coverage)) = self.seen_hit(ray, self.accel.closest_hit(ray), counters) else {
            record.background = scene.background;
            return scene.background;
        };
        let s = self.shaded(h, ray);
        let mut first = FirstHit {
            depth: (s.hit.point - self.camera.position).dot(self.camera.forward),
            normal: s.normal,
            albedo: s.reflectance.kd,
            position: (s.hit.point.as_dvec3() + scene.render_origin).as_vec3(),
            material: s.hit.material,
            instance: s.hit.instance,
            ..FirstHit::default()
        };
        // The front surface's (as the shadow layer's), not the BLEND layers' behind it,
        // which measure their own under --ambient occlusion.
        let occlusion = self.first_hit_occlusion.then(|| self.occlusion(&s, counters));
        first.occlusion = occlusion.unwrap_or(0.0);
        let (mut radiance, visible) =
            self.surface_light(&s, coverage, &mut first, sample, counters, record, paths, occlusion);
        first.lit = if scene.lights.is_empty() { 0.0 } else { visible / scene.lights.len() as f32 };
        record.coverage = coverage;
        if coverage < 1.0 {
            radiance += self.behind_blend(ray, s.hit, 1.0 - coverage, &mut first, sample, counters, record, paths);
        }
        record.first = Some(first);
        radiance
    }

    /// The light a camera ray's surface `s` gives, times `share` (1 for an opaque
    /// surface), added to the first hit's additive layers in `first`: its local terms,
    /// emission and mirror chain. Returns it and the shares of the lights found
    /// unblocked.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn surface_light(
        &self,
        s: &Shaded,
        share: f32,
        first: &mut FirstHit,
        sample: (u32, u32, u32),
        counters: &mut Counters,
        record: &mut SampleRecord,
        paths: &mut Paths,
        occlusion: Option<f32>,
    ) -> (Rgb, f32) {
        let (terms, visible) = self.local_at(s, share, record.lights, counters, occlusion);
        first.ambient += terms.ambient;
        first.diffuse += terms.diffuse;
        first.specular += terms.specular;
        let emitted = s.emission * share;
        first.emission += emitted;
        let local = terms.total() + emitted;
        if self.refractive {
            return (local + self.first_branches(s, share, first, sample, counters, record, paths), visible);
        }
        let radiance = match self.next_bounce(s, 0, Rgb::grey(share), sample, counters) {
            None => local,
            Some(next) => {
                let reflection =
                    next.factor * self.mirror_chain(next.ray, next.throughput, sample, counters, record, paths) * share;
                first.reflection += reflection;
                local + reflection
            }
        };
        (radiance, visible)
    }

    /// What a camera ray sees behind the BLEND surface at `hit` with `weight` of its
    /// light left: the surfaces beyond, each giving its coverage's share of what is
    /// left ([`Self::surface_light`]), then the background, up to [`MAX_LAYERS`]
    /// surfaces or until less than the throughput cutoff is left.
    #[allow(clippy::too_many_arguments)]
    #[cold]
    fn behind_blend(
        &self,
        ray: &Ray,
        mut hit: Hit,
        mut weight: f32,
        first: &mut FirstHit,
        sample: (u32, u32, u32),
        counters: &mut Counters,
        record: &mut SampleRecord,
        paths: &mut Paths,
    ) -> Rgb {
        let mut radiance = Rgb::BLACK;
        for _ in 1..MAX_LAYERS {
            if weight < self.settings.min_throughput {
                counters.throughput_cut += 1;
                counters.dropped_throughput += weight as f64;
                return radiance;
            }
            let beyond = self.beyond(&hit, ray, counters);
            let Some((h, coverage)) = self.seen_hit(ray, beyond, counters) else {
                record.background = self.scene.background * weight;
                return radiance + record.background;
            };
            let s = self.shaded(h, ray);
            let share = weight * coverage;
            radiance += self.surface_light(&s, share, first, sample, counters, record, paths, None).0;
            record.coverage += share;
            weight -= share;
            if coverage >= 1.0 {
                break;
            }
            hit = s.hit;
        }
        radiance
    }

    /// Radiance along the mirror ray `ray` that leaves the first hit with `throughput`:
    /// a loop over bounces, so any depth runs in constant stack.
    ///
    /// The recursion this replaces summed a path from its far end, `radiance = local +
    /// (kr * weight) * radiance_of_next_ray`; a forward sum `L += throughput * local`
    /// would round differently and change pixels. So the walk records each followed
    /// bounce's `(local, kr * weight)` in `paths.chain` (a heap buffer the scratch reuses: 24
    /// bytes a bounce) and then folds it from the far end, in the same operations.
    ///
    /// A BLEND surface of alpha `a` met by a mirror ray gives `a` of its own light and
    /// `1 - a` of the local light behind it ([`Self::local_behind`]); the path's next
    /// bounce leaves from it with `a` of its kr. Surfaces seen through it in a mirror
    /// show no reflections of their own: the documented approximation that keeps a path
    /// a chain (docs/materials.md).
    fn mirror_chain(
        &self,
        mut ray: Ray,
        mut throughput: Rgb,
        sample: (u32, u32, u32),
        counters: &mut Counters,
        record: &mut SampleRecord,
        paths: &mut Paths,
    ) -> Rgb {
        let path = &mut paths.chain;
        path.clear();
        let mut depth = 1;
        let far_end = loop {
            let mut too_close = 0;
            let hit = self.accel.closest_hit_counted(&ray, &mut too_close);
            counters.self_hits_avoided += too_close as u64;
            let Some((hit, coverage)) = self.seen_hit(&ray, hit, counters) else {
                self.record_bounce(record, depth, throughput * self.scene.background);
                break self.scene.background;
            };
            let s = self.shaded(hit, &ray);
            let (terms, _) = self.local_at(&s, 1.0, &mut [], counters, None);
            let mut local = terms.total() + s.emission;
            if coverage < 1.0 {
                local = local * coverage + self.local_behind(&s.hit, &ray, counters) * (1.0 - coverage);
            }
            self.record_bounce(record, depth, throughput * local);
            let Some(mut next) = self.next_bounce(&s, depth, throughput, sample, counters) else {
                break local;
            };
            if coverage < 1.0 {
                next.factor = next.factor * coverage;
            }
            path.push(Bounce { local, factor: next.factor });
            (ray, throughput) = (next.ray, next.throughput);
            depth += 1;
        };
        path.iter().rev().fold(far_end, |radiance, b| b.local + b.factor * radiance)
    }

    /// The local light (and the background) seen along `ray` behind `hit`, BLEND
    /// surfaces composited over what lies behind them, without mirror bounces.
    fn local_behind(&self, hit: &Hit, ray: &Ray, counters: &mut Counters) -> Rgb {
        let (mut weight, mut light) = (1.0f32, Rgb::BLACK);
        let mut next = self.beyond(hit, ray, counters);
        for _ in 0..MAX_LAYERS {
            let Some((h, coverage)) = self.seen_hit(ray, next, counters) else {
                return light + self.scene.background * weight;
            };
            let s = self.shaded(h, ray);
            let share = weight * coverage;
            light += self.local_at(&s, share, &mut [], counters, None).0.total() + s.emission * share;
            weight -= share;
            if coverage >= 1.0 || weight < self.settings.min_throughput {
                break;
            }
            next = self.beyond(&s.hit, ray, counters);
        }
        light
    }

    /// `hit` as seen along `ray`, with its material.
    #[inline(always)]
    fn shaded(&self, hit: Hit, ray: &Ray) -> Shaded {
        let to_viewer = -ray.direction.normalize();
        // The file's normals say which side is out, even where the winding disagrees: the
        // geometric normal is turned to the shading normal's side. Surfaces are two-sided:
        // both then turn to the viewer's side. A shading normal that still faces away
        // (smooth normals on a coarse mesh, seen at its silhouette) gives way to the
        // geometric one.
        let geometric_normal = outward_normal(&hit);
        let sign = if geometric_normal.dot(to_viewer) < 0.0 { -1.0 } else { 1.0 };
        let geometric_normal = geometric_normal * sign;
        let material = &self.scene.materials[hit.material as usize];
        let bumped = if material.normal_texture.is_some() { self.bumped_normal(&hit, material) } else { None };
        let mut normal = bumped.unwrap_or(hit.shading_normal) * sign;
        if normal.dot(to_viewer) <= 0.0 {
            normal = geometric_normal;
        }
        let uvs = [hit.uv, hit.uv1];
        let (mut reflectance, kr) = material.at(&self.scene.textures, &uvs, hit.color);
        if let Some(model) = self.settings.model {
            reflectance.model = model;
        }
        if self.settings.brdf && reflectance.units == whitted_shading::Units::Classic {
            reflectance.units = whitted_shading::Units::Normalised;
        }
        let emission = match material.emission {
            Some(_) => material.emission_at(&self.scene.textures, &uvs, hit.color),
            None => Rgb::BLACK,
        };
        Shaded { hit, to_viewer, geometric_normal, normal, sign, reflectance, kr, emission, origin: ray.origin }
    }

    /// [`Self::local_terms`] at the frequency `--shading` asks: at `s` itself (pixel),
    /// at its triangle's three vertices weighted by its barycentrics (vertex: Gouraud),
    /// or at its triangle's centroid with the geometric normal (face: flat). Each point
    /// is seen from the ray's origin; the shares of the lights found unblocked are
    /// weighted the same way.
    #[inline(always)]
    fn local_at(
        &self,
        s: &Shaded,
        share: f32,
        lights: &mut [LocalTerms],
        counters: &mut Counters,
        occlusion: Option<f32>,
    ) -> (LocalTerms, f32) {
        match self.settings.shading {
            Frequency::Pixel => self.local_terms(s, share, lights, counters, occlusion),
            Frequency::Vertex => self.local_elsewhere(false, s, share, lights, counters),
            Frequency::Face => self.local_elsewhere(true, s, share, lights, counters),
        }
    }

    /// [`Self::local_at`] for vertex and face shading, out of the per-pixel path: the
    /// local terms at points of the hit's triangle, each seen from the ray's origin and
    /// weighted (with `share`): its three vertices by the hit's barycentrics, or its
    /// centroid, with the flat normal, by 1.
    #[cold]
    #[inline(never)]
    fn local_elsewhere(
        &self,
        flat: bool,
        s: &Shaded,
        share: f32,
        lights: &mut [LocalTerms],
        counters: &mut Counters,
    ) -> (LocalTerms, f32) {
        // The points and their weights: the centroid alone, or the three vertices.
        let point = |k: usize| -> ([f32; 3], f32) {
            if flat {
                ([1.0 / 3.0; 3], 1.0)
            } else {
                (std::array::from_fn(|i| if i == k { 1.0 } else { 0.0 }), s.hit.barycentrics[k])
            }
        };
        let (mut terms, mut visible) = (LocalTerms::default(), 0.0);
        for (barycentrics, w) in (0..if flat { 1 } else { 3 }).map(point).filter(|&(_, w)| w != 0.0) {
            let mut p = self.accel.hit_at(s.hit.mesh, s.hit.triangle, s.hit.t, barycentrics);
            if flat {
                p.shading_normal = p.geometric_normal;
            }
            let at = self.shaded(p, &Ray::new(s.origin, p.point - s.origin));
            let (t, seen) = self.local_terms(&at, share * w, lights, counters, None);
            terms += t;
            visible += seen * w;
        }
        (terms, visible)
    }

    /// The shading normal at `hit` bent by its material's normal texture, in the file's
    /// orientation, or `None` without one. The tangent frame is the file's TANGENT or,
    /// without it, the triangle's own: the tangent the direction in which its u grows,
    /// the bitangent the one in which its v falls (glTF's v runs down the image, and a
    /// normal texture's green points up it; docs/materials.md).
    fn bumped_normal(&self, hit: &Hit, material: &crate::scene::SceneMaterial) -> Option<Vec3> {
        let (binding, _) = material.normal_texture.as_ref()?;
        let n = hit.shading_normal;
        let uvs = [hit.uv, hit.uv1];
        // The frame follows the normal texture's own coordinates.
        binding.uv(&uvs)?;
        let tangent = hit.tangent.or_else(|| {
            let (du, dv) =
                self.accel.meshes()[hit.mesh as usize].uv_derivatives(hit.triangle as usize, binding.slot)?;
            // w such that w (n × du) points along -dv.
            let w = if n.cross(du).dot(dv) > 0.0 { -1.0 } else { 1.0 };
            Some(du.extend(w))
        })?;
        material.mapped_normal(&self.scene.textures, &uvs, n, tangent)
    }

    /// The local terms at `s` with their shadow rays, times `share` (the part of the
    /// ray's light the surface gives: 1, or less behind or on a BLEND surface), and the
    /// shares of the lights found unblocked, summed. When `lights` is not empty (the
    /// first hit's light layers), each light's terms times `share` are added to it.
    #[inline(always)]
    fn local_terms(
        &self,
        s: &Shaded,
        share: f32,
        lights: &mut [LocalTerms],
        counters: &mut Counters,
        occlusion: Option<f32>,
    ) -> (LocalTerms, f32) {
        let scene = self.scene;
        let reflectance = &s.reflectance;
        // `--ambient occlusion`: every ambient term times the occlusion here (measured
        // by the caller at the first hit, else now).
        let ao = match self.settings.ambient {
            Ambient::Constant => None,
            Ambient::Occlusion => Some(occlusion.unwrap_or_else(|| self.occlusion(s, counters))),
        };
        let surface = SurfacePoint { position: s.hit.point, normal: s.normal, to_viewer: s.to_viewer };
        let (point, error) = self.accel.shadow_point(&s.hit, s.sign);
        let mut shadows = ShadowRays {
            accel: self.accel,
            from: SpawnPoint { point, error, geometric_normal: s.geometric_normal },
            lights: &scene.lights,
            hit: &s.hit,
            transparent: self.transparent.then_some(scene),
            glass_passes: self.settings.shadow_rule == ShadowRule::Attenuate,
            rays: 0,
            visible: 0.0,
            below_surface: 0,
            too_close: 0,
            own_surface: 0,
        };
        let mut terms = if reflectance.is_black() {
            LocalTerms { ambient: scene.ambient * reflectance.ka, ..LocalTerms::default() }
        } else if !lights.is_empty() {
            // The sum of `local_illumination`, in its order, keeping each light's share
            // (its ambient term occluded as the total's).
            let mut terms = LocalTerms { ambient: scene.ambient * reflectance.ka, ..LocalTerms::default() };
            for (i, light) in scene.lights.iter().enumerate() {
                let mut t = light_contribution(&surface, reflectance, i, light, &mut shadows);
                terms += t;
                if let Some(ao) = ao {
                    t.ambient = t.ambient * ao;
                }
                lights[i] += if share == 1.0 { t } else { scaled(t, share) };
            }
            counters.clamped_terms += terms.n_clamped as u64;
            terms
        } else {
            let terms = local_illumination(&surface, reflectance, &scene.lights, scene.ambient, &mut shadows);
            counters.clamped_terms += terms.n_clamped as u64;
            terms
        };
        if let Some(ao) = ao {
            terms.ambient = terms.ambient * ao;
        }
        let terms = if share == 1.0 { terms } else { scaled(terms, share) };
        counters.shadow_rays += shadows.rays;
        counters.below_surface += shadows.below_surface;
        counters.self_hits_avoided += shadows.too_close as u64;
        counters.own_surface_shadows += shadows.own_surface;
        (terms, shadows.visible)
    }

    /// The ambient occlusion at `s`: of [`Settings::ao_samples`] cosine-weighted
    /// directions about the shading normal, those above the geometric surface (the
    /// others are left out, so that a smooth coarse mesh in the open is open), the share
    /// whose rays reach `ao_distance` unblocked (every surface blocks, glass and
    /// cut-outs included). The directions are a Fibonacci lattice (`u = (k + ½)/N`, `v =
    /// k/φ`) rotated by a hash of the point's bits and the seed: a function of the ray
    /// alone, so deterministic, and different from pixel to pixel.
    #[cold]
    #[inline(never)]
    fn occlusion(&self, s: &Shaded, counters: &mut Counters) -> f32 {
        let n = self.settings.ao_samples.max(1);
        let (point, error) = self.accel.shadow_point(&s.hit, s.sign);
        let from = SpawnPoint { point, error, geometric_normal: s.geometric_normal };
        let p = s.hit.point;
        // The point alone: a vertex shared by triangles gets one estimate (no seams under
        // --shading vertex).
        let key = (p.x.to_bits(), p.y.to_bits(), p.z.to_bits());
        let seed = self.settings.seed;
        let (r1, r2) = (path_random(key.0, key.1, key.2, 0, seed), path_random(key.0, key.1, key.2, 1, seed));
        let (tangent, bitangent) = s.normal.any_orthonormal_pair();
        let inv_golden = 0.618_034f32;
        let (mut open, mut above) = (0u32, 0u32);
        for k in 0..n {
            let u = ((k as f32 + 0.5) / n as f32 + r1).fract();
            let v = (k as f32 * inv_golden + r2).fract();
            let (sin_theta, cos_theta) = (u.sqrt(), (1.0 - u).max(0.0).sqrt());
            let (sin_phi, cos_phi) = (std::f32::consts::TAU * v).sin_cos();
            let direction = tangent * (sin_theta * cos_phi) + bitangent * (sin_theta * sin_phi) + s.normal * cos_theta;
            if direction.dot(s.geometric_normal) <= 0.0 {
                continue;
            }
            above += 1;
            counters.occlusion_rays += 1;
            let ray = from.spawn_ray_to(direction, point + direction * self.ao_distance);
            let mut too_close = 0;
            if self.accel.occluder(&ray, &mut too_close).is_none() {
                open += 1;
            }
            counters.self_hits_avoided += too_close as u64;
        }
        if above == 0 { 1.0 } else { open as f32 / above as f32 }
    }

    /// The mirror ray from `s`, hit at bounce `depth` by a path with `throughput`, or
    /// `None` where the path ends there: no mirror, the depth limit, the throughput
    /// cutoff or the roulette (each counted).
    fn next_bounce(
        &self,
        s: &Shaded,
        depth: u32,
        throughput: Rgb,
        sample: (u32, u32, u32),
        counters: &mut Counters,
    ) -> Option<Next> {
        if s.kr.is_black() {
            return None;
        }
        let next = throughput * s.kr;
        let weight = self.continues(next, depth, sample, counters)?;
        counters.reflection_rays += 1;
        Some(Next {
            ray: s.hit.spawn_point(s.geometric_normal).spawn_ray(mirror_direction(s)),
            factor: s.kr * weight,
            throughput: next * weight,
        })
    }

    /// The roulette weight of a secondary ray with throughput `next` leaving a hit at
    /// bounce `depth` (1, or `1/q` past [`Settings::roulette_from`]), or `None` where
    /// the path ends: the depth limit, the throughput cutoff or the roulette (each
    /// counted, with the throughput dropped).
    #[inline(always)]
    fn continues(&self, next: Rgb, depth: u32, (x, y, i): (u32, u32, u32), counters: &mut Counters) -> Option<f32> {
        if depth >= self.max_depth {
            if self.max_depth > 0 {
                counters.depth_limited += 1;
                counters.dropped_throughput += next.max_component() as f64;
            }
            return None;
        }
        if next.max_component() < self.settings.min_throughput {
            counters.throughput_cut += 1;
            counters.dropped_throughput += next.max_component() as f64;
            return None;
        }
        match self.settings.roulette_from {
            Some(from) if depth >= from => {
                let q = next.max_component().clamp(0.05, 0.8);
                if path_random(x, y, i, depth, self.settings.seed) >= q {
                    counters.roulette_stopped += 1;
                    return None;
                }
                Some(1.0 / q)
            }
            _ => Some(1.0),
        }
    }

    /// The secondary light of a camera ray's surface `s` in a scene with transmission,
    /// times `share`: its reflected and transmitted rays' trees ([`Self::ray_tree`]),
    /// added to the first hit's `reflection` and `transmission` layers.
    #[allow(clippy::too_many_arguments)]
    #[cold]
    #[inline(never)]
    fn first_branches(
        &self,
        s: &Shaded,
        share: f32,
        first: &mut FirstHit,
        sample: (u32, u32, u32),
        counters: &mut Counters,
        record: &mut SampleRecord,
        paths: &mut Paths,
    ) -> Rgb {
        let [reflected, transmitted] = self.branches(s, 0, Rgb::grey(share), Media::default(), sample, counters);
        let reflection = reflected.map_or(Rgb::BLACK, |node| self.ray_tree(node, sample, counters, record, paths));
        let transmission = transmitted.map_or(Rgb::BLACK, |node| self.ray_tree(node, sample, counters, record, paths));
        first.reflection += reflection;
        first.transmission += transmission;
        reflection + transmission
    }

    /// The rays that leave `s`, met at bounce `depth` by a ray with `throughput` inside
    /// `media`: the reflected one, of weight `kr + factor F`, and the transmitted one,
    /// `factor (1 - F) tint` (a material's [`whitted_shading::Transmission`]), each with its throughput
    /// (the roulette's weight included), or `None` where it is not followed
    /// ([`Self::continues`]; at total internal reflection there is no transmitted ray).
    ///
    /// A solid is entered where the ray meets the side its normals face (and its medium
    /// pushed on the ray's [`Media`]), left on the other side; a thin wall passes the
    /// ray straight on, in the same medium. The indices either side are the ray's
    /// innermost medium's (1 outside every solid) and the material's.
    fn branches(
        &self,
        s: &Shaded,
        depth: u32,
        throughput: Rgb,
        media: Media,
        sample: (u32, u32, u32),
        counters: &mut Counters,
    ) -> [Option<Node>; 2] {
        let scene = self.scene;
        let material = &scene.materials[s.hit.material as usize];
        let mut reflect = s.kr;
        let mut transmitted = None;
        if let Some(t) = material.transmission_at(&scene.textures, &[s.hit.uv, s.hit.uv1], s.hit.color) {
            let here = self.ior(media.innermost());
            let (n1, n2, inside) = if t.thin {
                (here, t.ior, media)
            } else if s.sign > 0.0 {
                (here, t.ior, media.entering(s.hit.material))
            } else {
                // Inside the solid by the stack, the ray is in its innermost medium (the
                // one entered last counts); not in it by the stack (a camera inside
                // glass), in the solid itself.
                let outside = media.leaving(s.hit.material);
                let n1 = if outside == media { t.ior } else { here };
                (n1, self.ior(outside.innermost()), outside)
            };
            // About the shading normal, unless that sends the ray back to the viewer's
            // side; then about the geometric one.
            let mut r = dielectric::refract(s.to_viewer, s.normal, n1, n2);
            if r.direction.is_some_and(|d| d.dot(s.geometric_normal) >= 0.0) {
                r = dielectric::refract(s.to_viewer, s.geometric_normal, n1, n2);
            }
            reflect += Rgb::grey(t.factor * r.reflectance);
            match r.direction {
                None => counters.total_internal_reflections += 1,
                Some(refracted) => {
                    let direction = if t.thin { -s.to_viewer } else { refracted };
                    transmitted = Some((direction, t.kt() * (1.0 - r.reflectance), inside));
                }
            }
        }
        let spawn = s.hit.spawn_point(s.geometric_normal);
        let follow = |weight: Rgb, counters: &mut Counters| -> Option<Rgb> {
            if weight.is_black() {
                return None;
            }
            let next = throughput * weight;
            Some(next * self.continues(next, depth, sample, counters)?)
        };
        let reflected = follow(reflect, counters).map(|throughput| {
            counters.reflection_rays += 1;
            Node { ray: spawn.spawn_ray(mirror_direction(s)), throughput, depth: depth + 1, media }
        });
        let transmitted = transmitted.and_then(|(direction, weight, inside)| {
            let throughput = follow(weight, counters)?;
            counters.refraction_rays += 1;
            Some(Node { ray: spawn.spawn_ray(direction), throughput, depth: depth + 1, media: inside })
        });
        [reflected, transmitted]
    }

    /// The index of refraction of the medium of material `inside` (1 outside every
    /// solid).
    fn ior(&self, inside: Option<u32>) -> f32 {
        inside.and_then(|m| self.scene.materials[m as usize].material.transmission).map_or(1.0, |t| t.ior)
    }

    /// The light the secondary ray of `root` brings, its throughput included, in a scene
    /// with transmission: Whitted's ray tree. Each hit adds its local light and
    /// branches into a reflected and a transmitted ray ([`Self::branches`]); light that
    /// travels inside an absorbing solid loses its Beer-Lambert share; a BLEND surface
    /// passes `1 - alpha` of the ray on, at the same bounce. The tree is walked depth
    /// first from an explicit stack (`paths.tree`), so any depth runs in constant call
    /// stack, and each hit's light is added forward (`L += throughput × local`).
    fn ray_tree(
        &self,
        root: Node,
        sample: (u32, u32, u32),
        counters: &mut Counters,
        record: &mut SampleRecord,
        paths: &mut Paths,
    ) -> Rgb {
        let stack = &mut paths.tree;
        stack.clear();
        stack.push(root);
        let mut radiance = Rgb::BLACK;
        while let Some(Node { ray, mut throughput, depth, media }) = stack.pop() {
            let mut too_close = 0;
            let hit = self.accel.closest_hit_counted(&ray, &mut too_close);
            counters.self_hits_avoided += too_close as u64;
            let seen = self.seen_hit(&ray, hit, counters);
            if let Some(t) = media.innermost().and_then(|m| self.scene.materials[m as usize].material.transmission) {
                let distance = seen.as_ref().map_or(f32::INFINITY, |(h, _)| (h.point - ray.origin).length());
                throughput *= t.absorbed(distance);
            }
            let Some((hit, coverage)) = seen else {
                let light = throughput * self.scene.background;
                self.record_bounce(record, depth, light);
                radiance += light;
                continue;
            };
            let s = self.shaded(hit, &ray);
            if coverage < 1.0 {
                let behind = throughput * (1.0 - coverage);
                if behind.max_component() < self.settings.min_throughput {
                    counters.throughput_cut += 1;
                    counters.dropped_throughput += behind.max_component() as f64;
                } else {
                    counters.pass_through_rays += 1;
                    let ray = s.hit.spawn_point(s.hit.geometric_normal).spawn_ray(ray.direction);
                    stack.push(Node { ray, throughput: behind, depth, media });
                }
                throughput = throughput * coverage;
            }
            let (terms, _) = self.local_at(&s, 1.0, &mut [], counters, None);
            let local = throughput * (terms.total() + s.emission);
            self.record_bounce(record, depth, local);
            radiance += local;
            stack.extend(self.branches(&s, depth, throughput, media, sample, counters).into_iter().flatten());
        }
        radiance
    }

    /// Adds what bounce `depth` brought to the sample's bounce layers (the first hit is
    /// not a bounce; the last slot gathers the bounces past the recorded ones).
    fn record_bounce(&self, record: &mut SampleRecord, depth: u32, light: Rgb) {
        if depth > 0 && self.n_bounce_slots > 0 {
            let slot = (depth as usize).min(self.n_bounce_slots) - 1;
            record.bounces[slot] += light;
        }
    }
}
