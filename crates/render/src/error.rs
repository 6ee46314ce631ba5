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
    /// The encoder refused the image.
    #[error("{path}: {message}")]
    Encode { path: String, message: String },
}
