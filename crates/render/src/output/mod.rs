//! Image files: the format follows the extension (`.exr` or `.png`), and every file is
//! written to a temporary name beside its target and renamed, so an existing output is
//! replaced whole or not at all.

pub mod exr;
mod exr_write;
pub mod png;

use std::io::Write;
use std::path::Path;

use crate::error::OutputError;
use crate::film::Film;

/// Output formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Exr,
    Png,
}

/// Checks before a render that `path` can be written: a known extension and an
/// existing folder.
///
/// # Errors
/// [`OutputError::UnknownFormat`] or [`OutputError::Io`].
pub fn check_writable(path: &Path) -> Result<Format, OutputError> {
    let format = Format::from_path(path)?;
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if !dir.is_dir() {
        let error = std::io::Error::new(std::io::ErrorKind::NotFound, "the output's folder does not exist");
        return Err(OutputError::Io { path: path.display().to_string(), error });
    }
    Ok(format)
}

impl Format {
    /// The format named by `path`'s extension.
    ///
    /// # Errors
    /// [`OutputError::UnknownFormat`] for any other extension.
    pub fn from_path(path: &Path) -> Result<Self, OutputError> {
        match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
            Some("exr") => Ok(Format::Exr),
            Some("png") => Ok(Format::Png),
            _ => Err(OutputError::UnknownFormat { path: path.display().to_string() }),
        }
    }
}

/// The largest PNG exposure, in stops either way, that `--exposure`,
/// `extras.whitted.exposure` and the meter give (2^64 spans any scene's units).
pub const MAX_STOPS: f32 = 64.0;

/// How a render's PNG exposure is chosen (`--exposure`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Exposure {
    /// The scene's own (`extras.whitted.exposure`); else [`Exposure::Auto`] for a scene
    /// with materials lit in viewer units (a file from another tool, whose light units
    /// whitted cannot know the look of), else 0 EV (scenes written for whitted's
    /// classic units).
    #[default]
    Scene,
    /// Fixed, in stops.
    Stops(f32),
    /// The log-average luminance keyed to middle grey ([`png::auto_exposure`]).
    Auto,
}

impl std::str::FromStr for Exposure {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "scene" => Ok(Exposure::Scene),
            "auto" => Ok(Exposure::Auto),
            _ => match s.parse::<f32>() {
                Ok(ev) if ev.is_finite() && ev.abs() <= MAX_STOPS => Ok(Exposure::Stops(ev)),
                _ => Err(format!("'{s}' is not 'auto', 'scene' or a number of stops from -{MAX_STOPS} to {MAX_STOPS}")),
            },
        }
    }
}

impl std::fmt::Display for Exposure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Exposure::Scene => f.write_str("scene"),
            Exposure::Auto => f.write_str("auto"),
            Exposure::Stops(ev) => write!(f, "{ev}"),
        }
    }
}

/// How PNG output maps linear values to display values (by default: unchanged, then
/// clamped).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Display {
    /// Exposure in stops: values are multiplied by `2^exposure` first.
    pub exposure: f32,
    pub tone_map: png::ToneMap,
}

/// Key-value provenance stored in EXR headers as `whitted/KEY` text attributes. Every
/// file whitted writes starts with the same two: the version and the command line.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Provenance(Vec<(String, String)>);

impl Provenance {
    /// `version` and `commandLine`.
    pub fn new(command_line: &str) -> Self {
        Self(vec![("version".into(), env!("CARGO_PKG_VERSION").into()), ("commandLine".into(), command_line.into())])
    }

    /// Adds `key = value` after the entries so far.
    pub fn push(&mut self, key: impl Into<String>, value: impl Into<String>) {
        self.0.push((key.into(), value.into()));
    }

    /// The entries in order.
    pub fn entries(&self) -> &[(String, String)] {
        &self.0
    }
}

/// Writes `film` to `path` in the format its extension names.
///
/// # Errors
/// An [`OutputError`] naming the file.
pub fn write(
    film: &Film,
    path: &Path,
    display: &Display,
    exr_options: &exr::ExrOptions,
    provenance: &Provenance,
) -> Result<(), OutputError> {
    let encode_error = |message: String| OutputError::Encode { path: path.display().to_string(), message };
    let parts = match Format::from_path(path)? {
        Format::Exr => exr::encode_parts(film, exr_options, provenance).map_err(|e| encode_error(e.to_string()))?,
        Format::Png => vec![png::encode(film, display).map_err(|e| encode_error(e.to_string()))?],
    };
    write_parts_atomically(path, &parts)
}

/// Writes `bytes` to a temporary file in `path`'s folder, then renames it over `path`.
///
/// # Errors
/// [`OutputError::Io`]; the temporary file is removed on failure.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    write_parts_atomically(path, &[bytes])
}

/// Where `path` leads once links and `..` are resolved: the file's canonical path, or,
/// for a file not there yet, its folder's joined with its name (`None` when the folder
/// does not resolve either).
pub fn resolved(path: &Path) -> Option<std::path::PathBuf> {
    if let Ok(p) = path.canonicalize() {
        return Some(p);
    }
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    Some(dir.canonicalize().ok()?.join(path.file_name()?))
}

/// Refuses `output` when it is one of `inputs` (after links and `..`): writing it would
/// destroy what the command reads.
///
/// # Errors
/// [`OutputError::IsInput`] naming both.
pub fn check_not_input(output: &Path, inputs: &[std::path::PathBuf]) -> Result<(), OutputError> {
    let Some(target) = resolved(output) else { return Ok(()) };
    match inputs.iter().find(|input| resolved(input).is_some_and(|i| i == target)) {
        Some(input) => {
            Err(OutputError::IsInput { path: output.display().to_string(), input: input.display().to_string() })
        }
        None => Ok(()),
    }
}

/// [`write_atomically`] for a file made of `parts`, one after the other.
///
/// # Errors
/// [`OutputError::Io`]; the temporary file is removed on failure.
pub fn write_parts_atomically(path: &Path, parts: &[impl AsRef<[u8]>]) -> Result<(), OutputError> {
    let io = |error| OutputError::Io { path: path.display().to_string(), error };
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let file_name = path.file_name().ok_or_else(|| io(std::io::Error::other("not a file name")))?;
    let tmp = dir.join(format!(".{}.{}.tmp", file_name.to_string_lossy(), std::process::id()));
    let result = (|| {
        // Small parts (a ZIPS file has a chunk a scanline) are gathered into larger writes.
        let mut f = std::io::BufWriter::with_capacity(1 << 20, std::fs::File::create(&tmp)?);
        for part in parts {
            f.write_all(part.as_ref())?;
        }
        f.into_inner().map_err(std::io::IntoInnerError::into_error)?.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(io)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn format_by_extension() {
        assert_eq!(Format::from_path(Path::new("a/b.EXR")).unwrap(), Format::Exr);
        assert_eq!(Format::from_path(Path::new("b.png")).unwrap(), Format::Png);
        assert!(Format::from_path(Path::new("b.jpg")).is_err());
    }

    #[test]
    fn atomic_write_replaces_whole_and_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("whitted-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("x.bin");
        std::fs::write(&path, b"old contents").unwrap();
        write_atomically(&path, b"new").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        // A target inside a missing folder fails and leaves nothing behind.
        assert!(write_atomically(&dir.join("missing/x.bin"), b"new").is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
