//! Image files: the format follows the extension (`.exr` or `.png`), and every file is
//! written to a temporary name beside its target and renamed, so an existing output is
//! replaced whole or not at all.

pub mod exr;
mod exr_write;
pub mod png;

use std::io::Write;
use std::path::{Path, PathBuf};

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

    /// The provenance made of `entries` as they are (another file's, say).
    pub fn from_entries(entries: Vec<(String, String)>) -> Self {
        Self(entries)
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
    let mut batch = Batch::new();
    batch.stage_film(film, path, display, exr_options, provenance)?;
    batch.commit()
}

/// The bytes of `film` in the format `path`'s extension names.
fn encode_film(
    film: &Film,
    path: &Path,
    display: &Display,
    exr_options: &exr::ExrOptions,
    provenance: &Provenance,
) -> Result<Vec<Vec<u8>>, OutputError> {
    let encode_error = |message: String| OutputError::Encode { path: path.display().to_string(), message };
    Ok(match Format::from_path(path)? {
        Format::Exr => exr::encode_parts(film, exr_options, provenance).map_err(|e| encode_error(e.to_string()))?,
        Format::Png => vec![png::encode(film, display).map_err(|e| encode_error(e.to_string()))?],
    })
}

/// Writes `bytes` to a temporary file in `path`'s folder, then renames it over `path`.
///
/// # Errors
/// [`OutputError::Io`]; the temporary file is removed on failure.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    write_parts_atomically(path, &[bytes])
}

/// [`write_atomically`] for a file made of `parts`, one after the other.
///
/// # Errors
/// [`OutputError::Io`]; the temporary file is removed on failure.
pub fn write_parts_atomically(path: &Path, parts: &[impl AsRef<[u8]>]) -> Result<(), OutputError> {
    let mut batch = Batch::new();
    batch.stage(path, parts)?;
    batch.commit()
}

/// The temporary files of every [`Batch`] of the process, so that an interruption can
/// remove them ([`abandon_temporaries`]). Held while a temporary file is created and
/// while a batch renames its files, so that neither is ever cut in half.
static TEMPORARIES: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

/// Numbers the temporary files of the process (two batches may stage the same name).
static NEXT_TEMPORARY: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

fn temporaries() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    // A thread that panicked while holding the list left it whole: each change is one push
    // or retain.
    TEMPORARIES.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Removes every temporary file that a [`Batch`] of this process has staged and not yet
/// committed, and returns the lock on them: while the caller holds it, no batch creates a
/// temporary file or renames one. For an interruption (Ctrl-C): take this, then exit the
/// process while holding it. Every output is then as it was before the command, or, when
/// a batch was renaming its files at the signal, all of that batch's files are new: the
/// lock waits for the renames to end.
pub fn abandon_temporaries() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    let mut list = temporaries();
    for path in list.drain(..) {
        let _ = std::fs::remove_file(path);
    }
    list
}

/// A set of outputs written all or nothing. Each file is written whole to a temporary
/// name beside its target ([`Batch::stage`]); [`Batch::commit`] renames them all over
/// their targets, and undoes the renames it made if a later one fails. A batch dropped
/// without commit removes its temporary files: the targets are untouched.
///
/// An output that is a symbolic link is written to the file the link points to, and the
/// link stays (as `cp` and shell redirection do).
#[derive(Debug, Default)]
pub struct Batch {
    staged: Vec<Staged>,
}

#[derive(Debug)]
struct Staged {
    /// The path as named, for messages.
    named: PathBuf,
    /// Where the bytes go: `named`, or the file a link at `named` points to.
    target: PathBuf,
    temporary: PathBuf,
}

impl Batch {
    /// An empty batch.
    pub fn new() -> Self {
        Self::default()
    }

    /// [`Batch::stage`] for `film` in the format `path`'s extension names.
    ///
    /// # Errors
    /// An [`OutputError`] naming the file.
    pub fn stage_film(
        &mut self,
        film: &Film,
        path: &Path,
        display: &Display,
        exr_options: &exr::ExrOptions,
        provenance: &Provenance,
    ) -> Result<(), OutputError> {
        let parts = encode_film(film, path, display, exr_options, provenance)?;
        self.stage(path, &parts)
    }

    /// Writes `parts`, one after the other, to a temporary file beside `path`'s target
    /// and synchronises it to disk; `path` itself is replaced only by [`Batch::commit`].
    ///
    /// # Errors
    /// [`OutputError::Io`]: the folder is missing or not writable, the disk is full,
    /// `path` is a folder or is already in the batch. The temporary file is removed.
    pub fn stage(&mut self, path: &Path, parts: &[impl AsRef<[u8]>]) -> Result<(), OutputError> {
        let io = |error| OutputError::Io { path: path.display().to_string(), error };
        let target = link_target(path).map_err(io)?;
        if target.is_dir() {
            return Err(io(std::io::Error::other("is a folder")));
        }
        if self.staged.iter().any(|s| s.target == target) {
            return Err(io(std::io::Error::other("named twice among the outputs")));
        }
        let dir = target.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let file_name = target.file_name().ok_or_else(|| io(std::io::Error::other("not a file name")))?;
        let n = NEXT_TEMPORARY.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let temporary = dir.join(format!(".{}.{}.{n}.tmp", file_name.to_string_lossy(), std::process::id()));
        let file = {
            let mut list = temporaries();
            let file = std::fs::File::create_new(&temporary).map_err(io)?;
            list.push(temporary.clone());
            file
        };
        let written = (|| {
            // Small parts (a ZIPS file has a chunk a scanline) are gathered into larger writes.
            let mut f = std::io::BufWriter::with_capacity(1 << 20, file);
            for part in parts {
                f.write_all(part.as_ref())?;
            }
            f.into_inner().map_err(std::io::IntoInnerError::into_error)?.sync_all()
        })();
        self.staged.push(Staged { named: path.to_path_buf(), target, temporary });
        written.map_err(io)
    }

    /// Where the bytes staged for `path` are until [`Batch::commit`] (to read them back).
    pub fn staged(&self, path: &Path) -> Option<&Path> {
        self.staged.iter().find(|s| s.named == path).map(|s| s.temporary.as_path())
    }

    /// Renames every staged file over its target. When one rename fails, the files already
    /// renamed are put back as they were (an old file from a hard link kept beside it
    /// until the end, a new one removed) and the rest are not renamed.
    ///
    /// # Errors
    /// [`OutputError::Io`] naming the output that could not be replaced.
    pub fn commit(mut self) -> Result<(), OutputError> {
        let mut list = temporaries();
        // Each rename done: the staged file, the old file's second name, whether there was one.
        let mut done: Vec<(usize, Option<PathBuf>, bool)> = Vec::new();
        let mut failure = None;
        for (i, s) in self.staged.iter().enumerate() {
            // The old file stays reachable under a second name until every rename is done.
            let backup = s.temporary.with_extension("old");
            let existed = s.target.exists();
            let kept = existed && std::fs::hard_link(&s.target, &backup).is_ok();
            match std::fs::rename(&s.temporary, &s.target) {
                Ok(()) => done.push((i, kept.then_some(backup), existed)),
                Err(error) => {
                    if kept {
                        let _ = std::fs::remove_file(&backup);
                    }
                    failure = Some(OutputError::Io { path: s.named.display().to_string(), error });
                    break;
                }
            }
        }
        for (i, backup, existed) in &done {
            let s = &self.staged[*i];
            match (backup, &failure) {
                (Some(old), Some(_)) => {
                    let _ = std::fs::rename(old, &s.target);
                }
                // A new file is taken back; an old one that could not be linked (a file
                // system without hard links) stays replaced, the one case not undone.
                (None, Some(_)) if !existed => {
                    let _ = std::fs::remove_file(&s.target);
                }
                (Some(old), None) => {
                    let _ = std::fs::remove_file(old);
                }
                _ => {}
            }
        }
        let staged = std::mem::take(&mut self.staged);
        for s in &staged {
            let _ = std::fs::remove_file(&s.temporary);
        }
        list.retain(|t| !staged.iter().any(|s| &s.temporary == t));
        failure.map_or(Ok(()), Err)
    }
}

impl Drop for Batch {
    fn drop(&mut self) {
        if self.staged.is_empty() {
            return;
        }
        let mut list = temporaries();
        for s in &self.staged {
            let _ = std::fs::remove_file(&s.temporary);
        }
        list.retain(|t| !self.staged.iter().any(|s| &s.temporary == t));
    }
}

/// Where writing `path` puts the bytes: `path` itself, or, when it is a symbolic link,
/// the file the link (and any link it leads to) points to, which need not exist yet.
fn link_target(path: &Path) -> std::io::Result<PathBuf> {
    let mut target = path.to_path_buf();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&target) {
            Ok(m) if m.file_type().is_symlink() => {
                let to = std::fs::read_link(&target)?;
                let dir = target.parent().unwrap_or(Path::new(""));
                target = if to.is_absolute() { to } else { dir.join(to) };
            }
            _ => return Ok(target),
        }
    }
    Err(std::io::Error::other("too many levels of symbolic links"))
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn format_by_extension() {
        assert_eq!(Format::from_path(Path::new("a/b.EXR")).unwrap(), Format::Exr);
        assert_eq!(Format::from_path(Path::new("b.png")).unwrap(), Format::Png);
        assert!(Format::from_path(Path::new("b.jpg")).is_err());
    }

    /// When a rename fails midway, the files already renamed are put back: an old one
    /// from its second name, a new one removed; nothing temporary is left.
    #[test]
    fn a_batch_whose_last_rename_fails_undoes_the_others() {
        let dir = std::env::temp_dir().join(format!("whitted-batch-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("old.bin"), b"old").unwrap();
        let mut batch = Batch::new();
        batch.stage(&dir.join("old.bin"), &[b"new".as_slice()]).unwrap();
        batch.stage(&dir.join("fresh.bin"), &[b"new".as_slice()]).unwrap();
        batch.stage(&dir.join("last.bin"), &[b"new".as_slice()]).unwrap();
        // The last target becomes a folder that is not empty: its rename fails.
        std::fs::create_dir_all(dir.join("last.bin/inside")).unwrap();
        assert!(batch.commit().is_err());
        assert_eq!(std::fs::read(dir.join("old.bin")).unwrap(), b"old");
        assert!(!dir.join("fresh.bin").exists());
        let mut names: Vec<String> =
            std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        names.sort();
        assert_eq!(names, ["last.bin", "old.bin"]);
        std::fs::remove_dir_all(&dir).unwrap();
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
