//! `whitted merge` and `whitted check`: the parts of a render split over a farm's jobs
//! (`render --region`, `--tile`, `--frames`), read back from their EXR headers.
//!
//! A part's header says what render it belongs to: the scene file's hash, the settings,
//! the seed, the size (the display window) and the frame; and which part it is (its
//! data window, `whitted/region`, `whitted/tile`) and what it cost (the counters). Parts
//! belong together when every entry but those of [`PER_PART`] (and, for frames of
//! `--frames`, of [`PER_FRAME`]) is the same and their channels are. docs/farm.md shows
//! the recipes.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use exr::meta::attribute::{AttributeValue, SampleType};
use whitted::film::Region;
use whitted::integrator::Counters;
use whitted::job::{TIME_KEYS, counter_entries};
use whitted::output::exr::{ExrCompression, Plane};
use whitted::output::{Batch, Provenance};

use crate::Error;

/// The header entries that differ from part to part of one render: how the part was
/// asked for (the scene's path too: jobs on other machines may reach the same file by
/// another path; its contents' hashes are what must agree), which pixels it holds, what
/// it cost, whether it was stopped, and the frames its job rendered (a farm's job renders
/// a chunk of them).
pub const PER_PART: [&str; 8] =
    ["commandLine", "scene", "region", "tile", "partial", "mergedFrom", "partCommandLine", "frames"];

/// The entries that differ from frame to frame of one animation render: the frame, and
/// what follows from its time (the pose: the camera's; the occlusion distance, a tenth
/// of the posed scene's bounds unless `--ao-distance` gives it; the background, a grey
/// from the posed scene's bounds and lights for a scene in viewer units that sets none).
/// For frames of `--frames` they are functions of the frame and of the entries that must
/// agree (the scene's hash, `fps`, the camera, `aoDistanceGiven`, `backgroundGiven`);
/// for images without a `frame`, they must agree too: a part at `--time 0.1` and one at
/// `--time 0.9` are two renders.
pub const PER_FRAME: [&str; 5] = ["frame", "time", "cameraPose", "aoDistance", "background"];

/// Whether a header entry is one of the counters or times a render records (the list
/// is [`whitted::job::counter_entries`], where the header is written): a merged image's
/// are the sums of its parts'.
pub fn is_summed(key: &str) -> bool {
    TIME_KEYS.contains(&key) || counter_entries(&Counters::default()).iter().any(|(k, _)| *k == key)
}

/// What a part's EXR header says about it.
#[derive(Clone, Debug)]
pub struct Part {
    pub path: PathBuf,
    /// The whole image's size (the display window).
    pub display: (u32, u32),
    /// The pixels the file holds (the data window).
    pub region: Region,
    /// The `whitted/...` entries, by key without the prefix.
    pub entries: BTreeMap<String, String>,
    /// The channels, by name, and whether each is float16.
    pub channels: Vec<(String, bool)>,
    pub compression: Option<ExrCompression>,
}

impl Part {
    pub fn get(&self, key: &str) -> Option<&str> {
        self.entries.get(key).map(String::as_str)
    }

    /// The frame number, for a frame of `render --frames`.
    pub fn frame(&self) -> Option<u32> {
        self.get("frame")?.parse().ok()
    }

    /// The frames its job rendered, `(first, last)`.
    pub fn frames(&self) -> Option<(u32, u32)> {
        let (a, b) = self.get("frames")?.split_once('-')?;
        let (a, b) = (a.parse().ok()?, b.parse().ok()?);
        (a <= b).then_some((a, b))
    }

    /// `(index, count)` for a tile of `render --tile`.
    pub fn tile(&self) -> Option<(u32, u32)> {
        let (i, n) = self.get("tile")?.split_once('/')?;
        Some((i.parse().ok()?, n.parse().ok()?))
    }

    /// Whether it holds the whole image.
    pub fn is_whole(&self) -> bool {
        self.region == Region::full(self.display.0, self.display.1)
    }

    /// What identifies the render it belongs to: every entry but those of [`PER_PART`],
    /// the counters and times (and [`PER_FRAME`]'s for a frame), with the size and the
    /// channels.
    fn identity(&self) -> BTreeMap<String, String> {
        let frame = self.entries.contains_key("frame");
        let varies = |k: &str| is_per_part(k) || (frame && PER_FRAME.contains(&k));
        let mut id: BTreeMap<String, String> =
            self.entries.iter().filter(|(k, _)| !varies(k)).map(|(k, v)| (k.clone(), v.clone())).collect();
        id.insert("displayWindow".into(), format!("{}x{}", self.display.0, self.display.1));
        let channels: Vec<String> =
            self.channels.iter().map(|(n, half)| format!("{n}:{}", if *half { "half" } else { "float" })).collect();
        id.insert("channels".into(), channels.join(","));
        id
    }

    /// The file's name, for lists.
    fn name(&self) -> String {
        self.path.file_name().map_or_else(|| self.path.display().to_string(), |n| n.to_string_lossy().into_owned())
    }
}

fn is_per_part(key: &str) -> bool {
    PER_PART.contains(&key) || is_summed(key)
}

/// Reads the header of a part (or of any image whitted rendered).
///
/// # Errors
/// [`Error::ReadExr`] for a file that is not EXR; [`Error::Part`] for an EXR whitted did
/// not write, with several parts, or whose windows disagree with its header.
pub fn read_part(path: &Path) -> Result<Part, Error> {
    let meta = exr::meta::MetaData::read_from_file(path, false)
        .map_err(|error| Error::ReadExr { path: path.into(), error })?;
    let problem = |problem: String| Error::Part { path: path.into(), problem };
    let [header] = &meta.headers[..] else {
        return Err(problem(format!("an EXR of {} parts; whitted writes one", meta.headers.len())));
    };
    let mut entries = BTreeMap::new();
    for (name, value) in &header.own_attributes.other {
        if let (Some(key), AttributeValue::Text(text)) = (name.to_string().strip_prefix("whitted/"), value) {
            entries.insert(key.to_string(), text.to_string());
        }
    }
    if !entries.contains_key("version") {
        return Err(problem("not an image whitted rendered (its header has no whitted/version)".into()));
    }
    let display = &header.shared_attributes.display_window;
    let position = header.own_attributes.layer_position;
    // The whole image is what merge allocates, whatever the part holds.
    let (dw, dh) = (display.size.0 as u64, display.size.1 as u64);
    if dw.saturating_mul(dh) > whitted::job::MAX_PIXELS || dw > u32::MAX as u64 || dh > u32::MAX as u64 {
        let max = whitted::job::MAX_PIXELS;
        return Err(problem(format!("its display window is {dw}x{dh} pixels, more than whitted renders ({max})")));
    }
    let (w, h) = (dw as u32, dh as u32);
    let region = Region {
        x0: position.0.max(0) as u32,
        y0: position.1.max(0) as u32,
        x1: (position.0.max(0) as u64 + header.layer_size.0 as u64).min(u32::MAX as u64) as u32,
        y1: (position.1.max(0) as u64 + header.layer_size.1 as u64).min(u32::MAX as u64) as u32,
    };
    if display.position.0 != 0 || display.position.1 != 0 || position.0 < 0 || position.1 < 0 || !region.fits(w, h) {
        return Err(problem(format!(
            "its data window ({},{} size {}x{}) is not inside a display window from 0,0 ({},{} size {w}x{h})",
            position.0, position.1, header.layer_size.0, header.layer_size.1, display.position.0, display.position.1
        )));
    }
    if let Some(said) = entries.get("region")
        && *said != region.to_string()
    {
        return Err(problem(format!("its header says region {said}, but its data window is {region}")));
    }
    let channels = header
        .channels
        .list
        .iter()
        .map(|c| match c.sample_type {
            SampleType::F16 => Ok((c.name.to_string(), true)),
            SampleType::F32 => Ok((c.name.to_string(), false)),
            SampleType::U32 => Err(problem(format!("channel {} holds integers; whitted writes floats", c.name))),
        })
        .collect::<Result<_, _>>()?;
    let compression = ExrCompression::from_exr(header.compression);
    Ok(Part { path: path.into(), display: (w, h), region, entries, channels, compression })
}

/// How `part` differs from `first` in what identifies a render, in words: `None` when
/// it belongs to the same render.
fn mismatch(first: &Part, part: &Part) -> Option<String> {
    let (a, b) = (first.identity(), part.identity());
    let keys: std::collections::BTreeSet<&String> = a.keys().chain(b.keys()).collect();
    // The questions users ask first come first.
    let mut keys: Vec<&String> = keys.into_iter().collect();
    const FIRST: [&str; 9] = [
        "sceneHashFnv1a64",
        "externalFilesHashFnv1a64",
        "seed",
        "spp",
        "displayWindow",
        "version",
        "layers",
        "precision",
        "channels",
    ];
    let rank = |k: &str| FIRST.iter().position(|p| *p == k).unwrap_or(FIRST.len());
    keys.sort_by_key(|k| rank(k));
    let key = keys.into_iter().find(|k| a.get(*k) != b.get(*k))?;
    let none = "nothing".to_string();
    let (was, is) = (a.get(key).unwrap_or(&none), b.get(key).unwrap_or(&none));
    Some(match key.as_str() {
        "sceneHashFnv1a64" => format!("another scene file (content hash {is}, not {was})"),
        "externalFilesHashFnv1a64" => format!("other buffers or images beside the scene file ({is}, not {was})"),
        "seed" => format!("another seed ({is}, not {was})"),
        "spp" => format!("another spp ({is}, not {was})"),
        "displayWindow" => format!("another image size ({is}, not {was})"),
        "channels" => "other channels (layers or precision)".to_string(),
        _ => format!("{key} {is:?}, not {was:?}"),
    })
}

/// How `part` differs from `first`, a part of the same frame, in what follows from the
/// frame's time ([`PER_FRAME`]): `None` when they agree. Parts of different frames
/// differ there; parts of one frame, rendered with the same settings, differ only when
/// their machines computed the pose apart.
fn frame_mismatch(first: &Part, part: &Part) -> Option<String> {
    let key = PER_FRAME.iter().find(|k| first.get(k) != part.get(k))?;
    let (was, is) = (first.get(key).unwrap_or("nothing"), part.get(key).unwrap_or("nothing"));
    Some(format!("{key} {is:?}, not {was:?}"))
}

/// What [`merge`] wrote.
pub struct Merged {
    /// Each merged image: its file, size, parts and primary rays.
    pub images: Vec<(PathBuf, (u32, u32), usize, u64)>,
    pub n_channels: usize,
}

impl Merged {
    /// One line per merged image.
    pub fn lines(&self) -> Vec<String> {
        self.images
            .iter()
            .map(|(path, (w, h), parts, primary)| {
                format!(
                    "{}: {w}x{h} merged from {parts} parts, {} channels; {primary} primary rays (the parts' sum)",
                    path.display(),
                    self.n_channels
                )
            })
            .collect()
    }
}

/// Joins `parts`, regions of one render, into the whole image at `output` (a name with a
/// run of `#` for parts of several frames: one image per frame). With a `#` run, every
/// frame of `frames` must have parts (default: from the first to the last frame the
/// parts' jobs rendered), and parts of frames outside `frames` are left out. Nothing is
/// written unless every frame is whole.
///
/// # Errors
/// [`Error::Part`] naming a part of another render, a partial one, or two that overlap;
/// [`Error::Merge`] for missing tiles, pixels or frames; a file that cannot be read or
/// written.
pub fn merge(
    parts: &[PathBuf],
    output: &Path,
    frames: Option<(u32, u32)>,
    command_line: &str,
) -> Result<Merged, Error> {
    if parts.is_empty() {
        return Err(Error::Options("merge needs at least one part".into()));
    }
    whitted::output::check_writable(output)?;
    if whitted::output::Format::from_path(output)? != whitted::output::Format::Exr {
        return Err(Error::Options(format!("{}: merge writes EXR; name it .exr", output.display())));
    }
    for (i, path) in parts.iter().enumerate() {
        let same = |other: &PathBuf| whitted::output::resolved(other) == whitted::output::resolved(path);
        if parts[..i].iter().any(same) {
            return Err(Error::Part { path: path.clone(), problem: "named twice among the parts".into() });
        }
    }
    for path in parts {
        whitted::output::check_not_input(output, std::slice::from_ref(path))?;
    }
    let parts: Vec<Part> = parts.iter().map(|p| read_part(p)).collect::<Result<_, _>>()?;
    let first = &parts[0];
    for part in &parts {
        if let Some(why) = part.get("partial") {
            let problem = format!("a partial image ({why}); render the part again");
            return Err(Error::Part { path: part.path.clone(), problem });
        }
        if let Some(different) = mismatch(first, part) {
            let problem = format!("not part of the same render as {}: {different}", first.path.display());
            return Err(Error::Part { path: part.path.clone(), problem });
        }
    }
    let pattern = whitted::farm::has_frame_pattern(output);
    // With --frames, the frames asked for: parts of others (a folder's `*.exr`) are left.
    let asked = |part: &&Part| match (pattern, frames, part.frame()) {
        (true, Some((a, b)), Some(f)) => (a..=b).contains(&f),
        _ => true,
    };
    let mut by_frame: BTreeMap<Option<u32>, Vec<&Part>> = BTreeMap::new();
    for part in parts.iter().filter(asked) {
        by_frame.entry(part.frame()).or_default().push(part);
    }
    if pattern {
        let Some((a, b)) = frames.or_else(|| frame_span(&parts)) else {
            return Err(Error::Options(format!(
                "{}: the output names a frame number ('#'), but the parts are not frames of render --frames",
                output.display()
            )));
        };
        let (n, missing) = missing_frames((a, b), by_frame.keys().flatten().copied());
        if n > 0 {
            return Err(Error::Merge(format!("no parts for {} of {a}-{b}: {}", count(n, "frame"), ranges(&missing))));
        }
    } else if by_frame.len() > 1 {
        let frames: Vec<u32> = by_frame.keys().flatten().copied().collect();
        return Err(Error::Options(format!(
            "the parts are of {} frames ({}): name the output with a '#' run for the frame number (full.####.exr)",
            by_frame.len(),
            ranges(&spans(&frames))
        )));
    }
    for group in by_frame.values() {
        for part in group {
            if let Some(different) = frame_mismatch(group[0], part) {
                let problem = format!("not part of the same frame as {}: {different}", group[0].path.display());
                return Err(Error::Part { path: part.path.clone(), problem });
            }
        }
        coverage(group)?;
    }
    // Decoded and written one frame at a time: at most one frame's parts and image are held.
    let mut batch = Batch::new();
    let mut merged = Merged { images: Vec::new(), n_channels: first.channels.len() };
    for (frame, group) in &by_frame {
        let path = match frame {
            Some(f) if pattern => whitted::farm::frame_path(output, *f),
            _ => output.to_path_buf(),
        };
        for part in group {
            whitted::output::check_not_input(&path, std::slice::from_ref(&part.path))?;
        }
        let (planes, provenance, primary) = join(group, command_line)?;
        let (w, h) = first.display;
        let compression = first.compression.unwrap_or_default();
        let bytes = whitted::output::exr::encode_planes(Region::full(w, h), (w, h), planes, compression, &provenance)
            .map_err(|e| Error::Encode { what: path.display().to_string(), message: e.to_string() })?;
        batch.stage(&path, &bytes)?;
        merged.images.push((path, (w, h), group.len(), primary));
    }
    batch.commit()?;
    Ok(merged)
}

/// From the first to the last frame the jobs of `parts` rendered (`whitted/frames`).
fn frame_span(parts: &[Part]) -> Option<(u32, u32)> {
    let spans: Vec<(u32, u32)> = parts.iter().filter_map(Part::frames).collect();
    Some((spans.iter().map(|s| s.0).min()?, spans.iter().map(|s| s.1).max()?))
}

/// How a frame's parts cover the image.
enum Tiling<'a> {
    /// Each pixel once.
    Complete,
    /// The first two parts that share pixels.
    Overlap(&'a Part, &'a Part),
    /// No two overlap, but some pixels are in none ([`gaps`] says which).
    Gaps,
}

/// How `group`'s regions cover the image.
fn tiling<'a>(group: &[&'a Part]) -> Tiling<'a> {
    for (i, a) in group.iter().enumerate() {
        if let Some(b) = group[i + 1..].iter().find(|b| !a.region.disjoint(&b.region)) {
            return Tiling::Overlap(a, b);
        }
    }
    let (w, h) = group[0].display;
    let covered: u64 = group.iter().map(|p| p.region.pixels()).sum();
    if covered == u64::from(w) * u64::from(h) { Tiling::Complete } else { Tiling::Gaps }
}

/// Checks that `group`'s regions cover the image once: no two overlap and no pixel is
/// left out (missing tiles are named).
fn coverage(group: &[&Part]) -> Result<(), Error> {
    match tiling(group) {
        Tiling::Complete => Ok(()),
        Tiling::Overlap(a, b) => {
            let (regions, other) = (format!("{} and {}", a.region, b.region), b.path.display());
            let problem = format!("overlaps {other} (regions {regions}): each pixel must come from one part");
            Err(Error::Part { path: a.path.clone(), problem })
        }
        Tiling::Gaps => {
            let frame = group[0].frame().map(|f| format!("frame {f}: ")).unwrap_or_default();
            Err(Error::Merge(format!("{frame}{}", gaps(group))))
        }
    }
}

/// What is missing from `group`'s regions, in words: the tiles missing when the parts are
/// tiles of one count, else the first row with pixels missing.
fn gaps(group: &[&Part]) -> String {
    let (w, h) = group[0].display;
    let tiles: Vec<(u32, u32)> = group.iter().filter_map(|p| p.tile()).collect();
    if let Some(&(_, n)) = tiles.first()
        && tiles.len() == group.len()
        && tiles.iter().all(|t| t.1 == n)
    {
        let missing: Vec<String> = (1..=n)
            .filter(|i| !tiles.iter().any(|t| t.0 == *i))
            .map(|i| match Region::tile(i, n, w, h) {
                Some(r) => format!("{i}/{n} (rows {}-{})", r.y0, r.y1 - 1),
                None => format!("{i}/{n}"),
            })
            .collect();
        return format!("{} of {n} missing: tile {}", count(missing.len(), "tile"), missing.join(", tile "));
    }
    let covered: u64 = group.iter().map(|p| p.region.pixels()).sum();
    let missing = u64::from(w) * u64::from(h) - covered;
    // The first row some pixels are missing from, and where in it.
    for y in 0..h {
        let mut spans: Vec<(u32, u32)> = group
            .iter()
            .filter(|p| (p.region.y0..p.region.y1).contains(&y))
            .map(|p| (p.region.x0, p.region.x1))
            .collect();
        spans.sort_unstable();
        let mut x = 0;
        for (a, b) in spans.into_iter().chain([(w, w)]) {
            if a > x {
                return format!("{missing} pixels are in no part (the first: row {y}, columns {x}-{})", a - 1);
            }
            x = x.max(b);
        }
    }
    format!("{missing} pixels are in no part")
}

/// The image of one frame's parts, each channel over the whole image, with the merged
/// provenance and its primary rays.
fn join(group: &[&Part], command_line: &str) -> Result<(Vec<Plane>, Provenance, u64), Error> {
    let first = group[0];
    let (w, h) = (first.display.0 as usize, first.display.1 as usize);
    let mut planes: Vec<Plane> = first
        .channels
        .iter()
        .map(|(name, half)| Plane { name: name.clone(), half: *half, values: vec![0.0; w * h] })
        .collect();
    for part in group {
        let image = crate::diff::read_exr(&part.path)?;
        let r = part.region;
        let rw = r.width() as usize;
        for plane in &mut planes {
            let values = image.get(&plane.name).ok_or_else(|| Error::MissingChannel { name: plane.name.clone() })?;
            for (row, y) in values.chunks_exact(rw).zip(r.y0 as usize..) {
                plane.values[y * w + r.x0 as usize..][..rw].copy_from_slice(row);
            }
        }
    }
    // The first part's entries, the per-part ones made the whole's: the counters and
    // times summed, the region the whole image, the parts named.
    let mut entries = first.entries.clone();
    let summed = counter_entries(&Counters::default()).map(|(k, _)| k);
    for key in summed.iter().chain(&TIME_KEYS) {
        let values: Vec<&str> = group.iter().filter_map(|p| p.get(key)).collect();
        if values.len() < group.len() {
            entries.remove(*key);
            continue;
        }
        let sum = if values.iter().all(|v| v.parse::<u64>().is_ok()) {
            values.iter().map(|v| v.parse::<u64>().unwrap_or(0)).sum::<u64>().to_string()
        } else {
            let total: f64 = values.iter().map(|v| v.parse::<f64>().unwrap_or(f64::NAN)).sum();
            if TIME_KEYS.contains(key) { format!("{total:.6}") } else { format!("{total:e}") }
        };
        entries.insert(key.to_string(), sum);
    }
    entries.remove("tile");
    entries.insert("region".into(), Region::full(w as u32, h as u32).to_string());
    if let Some(c) = entries.remove("commandLine") {
        entries.insert("partCommandLine".into(), c);
    }
    let names: Vec<String> = group.iter().map(|p| p.name()).collect();
    entries.insert("mergedFrom".into(), format!("{} parts: {}", group.len(), names.join(", ")));
    let primary = entries.get("primaryRays").and_then(|v| v.parse().ok()).unwrap_or(0);
    let mut provenance = Provenance::new(command_line);
    for (key, value) in entries {
        if key != "version" {
            provenance.push(key, value);
        }
    }
    Ok((planes, provenance, primary))
}

/// `n thing` or `n things`.
fn count(n: usize, thing: &str) -> String {
    format!("{n} {thing}{}", if n == 1 { "" } else { "s" })
}

/// Sorted numbers as runs of consecutive ones, `(first, last)`.
fn spans(numbers: &[u32]) -> Vec<(u32, u32)> {
    let mut out: Vec<(u32, u32)> = Vec::new();
    for &n in numbers {
        match out.last_mut() {
            Some((_, last)) if last.checked_add(1) == Some(n) => *last = n,
            _ => out.push((n, n)),
        }
    }
    out
}

/// Runs as text: `1-3, 5, 7-8`.
fn ranges(spans: &[(u32, u32)]) -> String {
    let text = |&(a, b): &(u32, u32)| if a == b { a.to_string() } else { format!("{a}-{b}") };
    spans.iter().map(text).collect::<Vec<_>>().join(", ")
}

/// How many frames of `first..=last` are not in `present` (sorted), and their runs. It
/// walks the frames present, not the range: `--frames 0-4294967295` costs what the
/// folder holds.
fn missing_frames((first, last): (u32, u32), present: impl Iterator<Item = u32>) -> (usize, Vec<(u32, u32)>) {
    let mut runs = Vec::new();
    let mut next = Some(first);
    for f in present.filter(|f| (first..=last).contains(f)) {
        if let Some(n) = next
            && n < f
        {
            runs.push((n, f - 1));
        }
        next = f.checked_add(1);
    }
    if let Some(n) = next
        && n <= last
    {
        runs.push((n, last));
    }
    let n = runs.iter().map(|&(a, b)| (b - a) as usize + 1).sum();
    (n, runs)
}

/// What [`check`] found in a folder.
pub struct Check {
    /// What the folder holds, a line each.
    pub lines: Vec<String>,
    /// What is missing or inconsistent, a line each.
    pub problems: Vec<String>,
}

impl Check {
    pub fn is_clean(&self) -> bool {
        self.problems.is_empty()
    }

    /// The problems in one line: how many, and the first.
    pub fn headline(&self) -> String {
        match &self.problems[..] {
            [] => "nothing missing or inconsistent".into(),
            [one] => one.clone(),
            [first, ..] => format!("{} problems; the first: {first}", self.problems.len()),
        }
    }

    /// The report: what the folder holds, then the problems.
    pub fn text(&self) -> String {
        let mut out: String = self.lines.iter().map(|l| format!("{l}\n")).collect();
        if self.problems.is_empty() {
            out.push_str("nothing missing or inconsistent\n");
        } else {
            out.push_str(&format!("{}:\n", count(self.problems.len(), "problem")));
            out.extend(self.problems.iter().map(|p| format!("  {p}\n")));
        }
        out
    }
}

/// Lists what the EXR files in `dir` (whitted's parts, frames and merged images) lack or
/// hold inconsistently: files that are not whitted's or cannot be read, files of
/// another render than the folder's main one, partial images, overlapping parts, missing
/// tiles or pixels, and the frames of `frames` missing (default: those missing from the
/// first to the last frame the files' jobs rendered).
///
/// # Errors
/// When the folder cannot be listed.
pub fn check(dir: &Path, frames: Option<(u32, u32)>) -> Result<Check, Error> {
    let entries = std::fs::read_dir(dir).map_err(|source| Error::ListFolder { path: dir.into(), source })?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("exr")))
        .collect();
    files.sort();
    let mut problems = Vec::new();
    let mut parts = Vec::new();
    for file in &files {
        match read_part(file) {
            Ok(part) => parts.push(part),
            Err(e) => problems.push(e.to_string()),
        }
    }
    let mut lines = vec![format!("{}: {} EXR files", dir.display(), files.len())];
    // The folder's main render is the one most files belong to.
    let mut renders: Vec<Vec<Part>> = Vec::new();
    for part in parts {
        match renders.iter_mut().find(|r| mismatch(&r[0], &part).is_none()) {
            Some(render) => render.push(part),
            None => renders.push(vec![part]),
        }
    }
    renders.sort_by_key(|r| std::cmp::Reverse(r.len()));
    // The others are named, not checked: their gaps would only repeat that they are
    // not the folder's render.
    if let Some(main) = renders.first() {
        check_render(main, frames, &mut lines, &mut problems);
    } else if let Some((a, b)) = frames {
        // A farm whose jobs all failed leaves an empty folder: every frame is missing.
        problems.push(format!("{} of {a}-{b} missing: {a}-{b}", count(b as usize - a as usize + 1, "frame")));
    } else if problems.is_empty() {
        problems.push("no image whitted rendered".into());
    }
    for render in renders.iter().skip(1) {
        let names: Vec<String> = render.iter().map(Part::name).collect();
        let different = mismatch(&renders[0][0], &render[0]).unwrap_or_default();
        let main = renders[0][0].path.display();
        problems.push(format!("{} of another render than {main}: {different}", names.join(", ")));
    }
    Ok(Check { lines, problems })
}

/// [`check`] of the files of one render.
fn check_render(render: &[Part], frames: Option<(u32, u32)>, lines: &mut Vec<String>, problems: &mut Vec<String>) {
    let first = &render[0];
    let (w, h) = first.display;
    let describe = |key: &str| first.get(key).unwrap_or("?").to_string();
    let frames = frames.or_else(|| frame_span(render));
    lines.push(format!(
        "render of {} (scene hash {}): {w}x{h}, {} spp, seed {}{}: {}",
        describe("scene"),
        describe("sceneHashFnv1a64"),
        describe("spp"),
        describe("seed"),
        frames.map(|(a, b)| format!(", frames {a}-{b}")).unwrap_or_default(),
        count(render.len(), "file"),
    ));
    let mut by_frame: BTreeMap<Option<u32>, Vec<&Part>> = BTreeMap::new();
    for part in render {
        by_frame.entry(part.frame()).or_default().push(part);
    }
    if let Some((a, b)) = frames {
        let (n, missing) = missing_frames((a, b), by_frame.keys().flatten().copied());
        if n > 0 {
            problems.push(format!("{} of {a}-{b} missing: {}", count(n, "frame"), ranges(&missing)));
        }
    }
    for (frame, group) in by_frame {
        let label = frame.map_or_else(|| "image".to_string(), |f| format!("frame {f}"));
        for p in &group {
            if let Some(different) = frame_mismatch(group[0], p) {
                problems.push(format!(
                    "{label}: {} is not of the same frame as {}: {different}",
                    p.name(),
                    group[0].name()
                ));
            }
        }
        for p in group.iter().filter(|p| p.get("partial").is_some()) {
            problems.push(format!("{label}: {} is a partial image ({})", p.name(), p.get("partial").unwrap_or("")));
        }
        let (whole, pieces): (Vec<&Part>, Vec<&Part>) = group.iter().partition(|p| p.is_whole());
        let mut state = Vec::new();
        if !whole.is_empty() {
            let names: Vec<String> = whole.iter().map(|p| p.name()).collect();
            state.push(format!("whole in {}", names.join(", ")));
        }
        if !pieces.is_empty() {
            let parts = count(pieces.len(), "part");
            // With a whole image of the frame beside them, the parts' gaps are said but
            // are no problem: the frame is there.
            match tiling(&pieces) {
                Tiling::Complete => state.push(format!("{parts} tiling it")),
                Tiling::Overlap(a, b) => {
                    state.push(parts);
                    let (x, y) = (a.name(), b.name());
                    problems.push(format!("{label}: {x} and {y} overlap (regions {} and {})", a.region, b.region));
                }
                Tiling::Gaps if whole.is_empty() => {
                    state.push(parts);
                    problems.push(format!("{label}: {}", gaps(&pieces)));
                }
                Tiling::Gaps => {
                    state.push(parts);
                    state.push(format!("the parts lack {}", gaps(&pieces)));
                }
            }
        }
        lines.push(format!("  {label}: {}", state.join("; ")));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_as_ranges() {
        assert_eq!(ranges(&spans(&[1, 2, 3, 5, 7, 8])), "1-3, 5, 7-8");
        assert_eq!(ranges(&spans(&[4])), "4");
        assert_eq!(ranges(&spans(&[u32::MAX - 1, u32::MAX])), "4294967294-4294967295");
        assert_eq!(ranges(&[]), "");
    }

    #[test]
    fn missing_frames_are_the_range_less_those_present() {
        assert_eq!(missing_frames((0, 11), [0, 1, 2, 5, 11].into_iter()), (7, vec![(3, 4), (6, 10)]));
        assert_eq!(missing_frames((3, 5), [0, 9].into_iter()), (3, vec![(3, 5)]));
        assert_eq!(missing_frames((3, 5), [3, 4, 5].into_iter()), (0, vec![]));
        // The whole of u32: the frames present cost, not the range.
        let (n, runs) = missing_frames((0, u32::MAX), [0, 7, u32::MAX].into_iter());
        assert_eq!((n, runs), (u32::MAX as usize - 2, vec![(1, 6), (8, u32::MAX - 1)]));
    }
}
