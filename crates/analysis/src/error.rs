//! The errors of the analysis commands. Each message names the file or the setting and
//! the problem in one line; the binary prints it after `whitted: `.

use std::path::PathBuf;

use thiserror::Error;

/// Why a diff, comparison or study failed.
#[derive(Debug, Error)]
pub enum Error {
    /// A render failed (bad scene, size, camera, or a failed write).
    #[error(transparent)]
    Render(#[from] whitted::Error),
    /// An output could not be written.
    #[error(transparent)]
    Output(#[from] whitted::OutputError),
    /// A file could not be read or decoded as EXR. The reader's error is said once, in
    /// the message (as a source it printed the OS error twice: the EXR error's text is
    /// the OS error's, and it is its source too).
    #[error("{}: cannot read as EXR: {error}", path.display())]
    ReadExr { path: PathBuf, error: exr::error::Error },
    /// An EXR whose header asks for more pixels or values than whitted reads.
    #[error("{}: the EXR's data window is {width}x{height} pixels, more than whitted reads (at most {} pixels a part, {} values in all)", path.display(), whitted::job::MAX_PIXELS, crate::diff::MAX_EXR_VALUES)]
    ExrTooLarge { path: PathBuf, width: u64, height: u64 },
    /// An EXR file without any image part.
    #[error("{}: the EXR has no image part", path.display())]
    NoImagePart { path: PathBuf },
    /// Two images to compare differ in size.
    #[error("the images differ in size: {}x{} against {}x{}", a.0, a.1, b.0, b.1)]
    SizeMismatch { a: (usize, usize), b: (usize, usize) },
    /// A reference EXR of another size than the study renders.
    #[error("{}: the reference is {}x{}, the study renders {}x{}", path.display(), reference.0, reference.1, renders.0, renders.1)]
    ReferenceSize { path: PathBuf, reference: (usize, usize), renders: (u32, u32) },
    /// A layer selector that matches no channel.
    #[error("no channel matches --layer {layer:?}")]
    NoChannel { layer: String },
    /// A channel that one image has and the other lacks.
    #[error("channel {name} is missing")]
    MissingChannel { name: String },
    /// The options ask for something impossible (two equal depths, no sample counts);
    /// the message names the option.
    #[error("{0}")]
    Options(String),
    /// An output folder that cannot be made.
    #[error("{}: cannot make the output folder", path.display())]
    Folder { path: PathBuf, source: std::io::Error },
    /// A folder to read (`check`'s) that is missing, not a folder, or unreadable: bad
    /// input, as a missing scene file is.
    #[error("{}: cannot list the folder", path.display())]
    ListFolder { path: PathBuf, source: std::io::Error },
    /// The closed-form image does not apply to the scene.
    #[error("{scene}: {problem}")]
    NotAnalytic { scene: String, problem: String },
    /// Two renders of the same setting differed (a determinism bug).
    #[error("{scene}: a repeat of the same setting gave another image")]
    Unrepeatable { scene: String },
    /// A part of a farm's render that `merge` or `check` cannot use: another render's, a
    /// partial one, one that overlaps another, an EXR whitted did not write.
    #[error("{}: {problem}", path.display())]
    Part { path: PathBuf, problem: String },
    /// The parts of a merge leave tiles, pixels or frames out.
    #[error("{0}")]
    Merge(String),
    /// An image or table could not be encoded; `what` names it (usually its file).
    #[error("{what}: {message}")]
    Encode { what: String, message: String },
}
