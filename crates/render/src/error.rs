//! The errors of the render library. Each message names the file and the problem in
//! one line; the binary prints it after `whitted: `.

use thiserror::Error;

/// Why a scene could not be loaded.
#[derive(Debug, Error)]
pub enum LoadError {
    /// A file could not be read (missing, unreadable, not a regular file).
    #[error("{path}: {error}")]
    Io { path: String, error: std::io::Error },
    /// The bytes are not glTF 2.0 JSON or GLB, or the JSON breaks the schema.
    #[error("{path}: not a valid glTF 2.0 file: {message}")]
    Parse { path: String, message: String },
    /// The file is glTF but a part of it is wrong (out of range, not finite, ...). The
    /// message ends with the JSON pointer of the element (see [`json_pointer`]).
    #[error("{path}: {what} {problem}{}", json_pointer(what, problem).map(|p| format!(" (at {p})")).unwrap_or_default())]
    Invalid { path: String, what: String, problem: String },
    /// The file uses something whitted does not render.
    #[error("{path}: unsupported: {what}")]
    Unsupported { path: String, what: String },
}

/// Why an image could not be written.
#[derive(Debug, Error)]
pub enum OutputError {
    /// The file name has no extension whitted writes.
    #[error("{path}: unknown output format (use .exr or .png)")]
    UnknownFormat { path: String },
    /// Writing or renaming failed, or the output's folder does not exist.
    #[error("{path}: {error}")]
    Io { path: String, error: std::io::Error },
    /// The output is a file the command reads.
    #[error("{path}: this is {input}, which the command reads; write the output elsewhere")]
    IsInput { path: String, input: String },
    /// The encoder refused the image.
    #[error("{path}: {message}")]
    Encode { path: String, message: String },
}

/// Why a job failed.
#[derive(Debug, Error)]
pub enum Error {
    /// The scene could not be loaded.
    #[error(transparent)]
    Load(#[from] LoadError),
    /// An output could not be written (or will not be writable).
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The image size is zero or above [`crate::job::MAX_PIXELS`].
    #[error(
        "impossible image size {width}x{height} (--width and --height: each at least 1, at most {max} pixels in all)",
        max = crate::job::MAX_PIXELS
    )]
    ImageSize { width: u32, height: u32 },
    /// The camera index names no camera; `cameras` says which there are.
    #[error("{scene}: --camera {index} is out of range ({cameras})")]
    CameraOutOfRange { scene: String, index: usize, cameras: String },
    /// A scene without a camera so large that no finite camera frames it.
    #[error("{scene}: the scene has no camera, and its extent ({extent:e}) is too large to frame one: add a camera")]
    Unframeable { scene: String, extent: f32 },
    /// More worker threads than [`crate::job::MAX_THREADS`].
    #[error("--threads {threads} is more than whitted starts (at most {max}; 0 uses every core)", max = crate::job::MAX_THREADS)]
    TooManyThreads { threads: usize },
    /// `--region` or `--tile` names no pixels of the image.
    #[error("{0}")]
    Region(String),
    /// A render needs at least one sample per pixel.
    #[error("--spp must be at least 1")]
    NoSamples,
    /// Ambient occlusion needs at least one ray and a distance that is a number > 0.
    #[error("{0}")]
    Occlusion(&'static str),
    /// `--strict` and the stability audit counted something; nothing was written.
    #[error("{scene}: --strict: the stability audit counted {audit}; no output was written")]
    Strict { scene: String, audit: String },
    /// Pixels times samples per pixel above [`crate::job::MAX_SAMPLES`].
    #[error(
        "{width}x{height} at --spp {spp} is {} samples, more than whitted takes on in one render ({}, more than a day at ten million a second): lower --spp or the size",
        u64::from(*width) * u64::from(*height) * u64::from(*spp),
        crate::job::MAX_SAMPLES
    )]
    TooManySamples { width: u32, height: u32, spp: u32 },
    /// The render stopped before its last row; `written` lists the partial outputs
    /// written (none without [`crate::job::Job::partial`]).
    #[error("{stop} after {rows} of {height} rows; {}", match written.len() {
        0 => "no output was written (--partial writes what was rendered)".to_string(),
        _ => format!("partial image written to {} (whitted/partial in the EXR header)",
            written.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ")),
    })]
    Stopped { stop: crate::job::Stop, rows: u32, height: u32, written: Vec<std::path::PathBuf> },
    /// The render's memory estimate is above the limit ([`crate::job::Job::max_memory`]).
    #[error("{scene}: the render needs about {} ({parts}), more than --max-memory {}: lower the size or the layers, or raise --max-memory",
        crate::job::mib(*estimate), crate::job::mib(*limit))]
    Memory { scene: String, estimate: u64, limit: u64, parts: String },
    /// The worker threads could not be started.
    #[error("cannot start the worker threads")]
    ThreadPool(#[source] rayon::ThreadPoolBuildError),
}

/// The JSON pointer (RFC 6901) of the glTF element that a loader message names, from its
/// words: `what` names the element as the loader does (`accessor 3 (POSITION of mesh 0
/// primitive 1)`, `node 2 'arm' light 0 'lamp'`), and a `problem` that begins with one
/// of the element's properties adds it (`has count 0`: `/accessors/3/count`). Names
/// in quotes are skipped; `None` when `what` names no element.
pub fn json_pointer(what: &str, problem: &str) -> Option<String> {
    // The words outside quoted names.
    let mut words = Vec::new();
    for (i, part) in what.split('\'').enumerate() {
        if i % 2 == 0 {
            words.extend(part.split(|c: char| c.is_whitespace() || "(),".contains(c)).filter(|w| !w.is_empty()));
        }
    }
    let index_after = |at: usize| words.get(at + 1).and_then(|w| w.parse::<usize>().ok());
    let find = |word: &str| words.iter().position(|w| *w == word).and_then(|at| Some((at, index_after(at)?)));
    const ELEMENTS: [(&str, &str); 12] = [
        ("accessor", "/accessors"),
        ("bufferView", "/bufferViews"),
        ("buffer", "/buffers"),
        ("image", "/images"),
        ("texture", "/textures"),
        ("material", "/materials"),
        ("mesh", "/meshes"),
        ("skin", "/skins"),
        ("animation", "/animations"),
        ("camera", "/cameras"),
        ("node", "/nodes"),
        ("scene", "/scenes"),
    ];
    let mut pointer = if let Some((_, light)) = find("light") {
        // A light is named after the node that holds it; the light is the element.
        format!("/extensions/KHR_lights_punctual/lights/{light}")
    } else {
        // The element named first is the one at fault ("accessor 3 (POSITION of mesh 0)").
        let (at, (prefix, index)) = words.iter().enumerate().find_map(|(at, w)| {
            let (_, prefix) = ELEMENTS.iter().find(|(name, _)| name == w)?;
            Some((at, (*prefix, index_after(at)?)))
        })?;
        let mut pointer = format!("{prefix}/{index}");
        let child = |word: &str, member: &str| {
            words[at + 2..]
                .windows(2)
                .next()
                .filter(|w| w[0] == word)
                .and_then(|w| w[1].parse::<usize>().ok())
                .map(|i| format!("/{member}/{i}"))
        };
        match prefix {
            "/meshes" => pointer += &child("primitive", "primitives").unwrap_or_default(),
            "/animations" => pointer += &child("channel", "channels").unwrap_or_default(),
            _ => {}
        }
        pointer
    };
    // An extension or the extras of the element, named after it.
    if problem.starts_with("extras ") && !words.iter().any(|w| w.starts_with("extras.")) {
        return Some(pointer + "/extras");
    }
    for w in words.iter().chain(problem.split_whitespace().next().as_ref()) {
        if let Some(extras) = w.strip_prefix("extras.") {
            pointer += &format!("/extras/{extras}");
            break;
        }
        if (w.starts_with("KHR_") || w.starts_with("EXT_")) && !pointer.contains(*w) {
            pointer += &format!("/extensions/{w}");
            break;
        }
    }
    const PROPERTIES: [(&str, &str); 9] = [
        ("has count", "/count"),
        ("has type", "/type"),
        ("sparse count", "/sparse/count"),
        ("sparse index", "/sparse/indices"),
        ("URI", "/uri"),
        ("data URI", "/uri"),
        ("byteStride", "/byteStride"),
        ("holds", "/byteLength"),
        ("range", "/range"),
    ];
    if let Some((_, member)) = PROPERTIES.iter().find(|(start, _)| problem.starts_with(start)) {
        pointer += member;
    }
    Some(pointer)
}

#[cfg(test)]
mod tests {
    use super::json_pointer;

    #[test]
    fn loader_messages_name_their_json_pointer() {
        for (what, problem, pointer) in [
            ("accessor 3 (POSITION of mesh 0 primitive 1)", "has count 0", Some("/accessors/3/count")),
            (
                "accessor 7 (indices of mesh 2 'a mesh 9' primitive 0)",
                "indices must be unsigned integers",
                Some("/accessors/7"),
            ),
            ("buffer 0", "URI \"../x.bin\" points outside the scene's folder", Some("/buffers/0/uri")),
            ("buffer 1", "holds 4 bytes but declares byteLength 36", Some("/buffers/1/byteLength")),
            (
                "node 4 'accessor 5' light 2 'lamp'",
                "range -1 must be positive",
                Some("/extensions/KHR_lights_punctual/lights/2/range"),
            ),
            ("mesh 3 'm' primitive 2", "has no POSITION", Some("/meshes/3/primitives/2")),
            ("input of animation 1 'walk' channel 4", "key time 2 is not finite", Some("/animations/1/channels/4")),
            ("inverseBindMatrices of skin 2 'rig'", "element 3 is not finite", Some("/skins/2")),
            ("material 5 'glass'", "extras.whitted_phong kt 2 is above 1", Some("/materials/5/extras/whitted_phong")),
            ("material 0 'm' extras.whitted_phong", "kd must be a number", Some("/materials/0/extras/whitted_phong")),
            (
                "material 1 KHR_materials_volume",
                "attenuationDistance 0 is not a number > 0",
                Some("/materials/1/extensions/KHR_materials_volume"),
            ),
            ("node 6 'cam'", "camera yfov 4 is not in (0, pi)", Some("/nodes/6")),
            ("file", "malformed glTF (the parser failed)", None),
            ("the animation time (--time)", "inf is not finite", None),
        ] {
            assert_eq!(json_pointer(what, problem).as_deref(), pointer, "{what} {problem}");
        }
    }
}
