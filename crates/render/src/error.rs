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
    /// The file is glTF but a part of it is wrong (out of range, not finite, ...).
    #[error("{path}: {what} {problem}")]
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
    /// A render needs at least one sample per pixel.
    #[error("--spp must be at least 1")]
    NoSamples,
    /// Ambient occlusion needs at least one ray and a distance that is a number > 0.
    #[error("{0}")]
    Occlusion(&'static str),
    /// `--strict` and the stability audit counted something; nothing was written.
    #[error("{scene}: --strict: the stability audit counted {audit}; no output was written")]
    Strict { scene: String, audit: String },
    /// The worker threads could not be started.
    #[error("cannot start the worker threads")]
    ThreadPool(#[source] rayon::ThreadPoolBuildError),
}
