//! What a render farm's jobs share: the names of frame files. The parts' EXR headers
//! (`whitted/region`, `whitted/tile`, `whitted/frame`, ...) are written by
//! [`crate::job`]; `whitted merge` and `whitted check` read them (docs/farm.md).

use std::path::{Path, PathBuf};

/// `path` for frame `number`: the last run of `#` in its file name replaced by the number,
/// zero-padded to the run's length (`out.####.exr`: `out.0007.exr`), the farm
/// convention; a name without `#` gets `.####` before its extension (`out.exr`:
/// `out.0007.exr`). The folder is left as it is.
pub fn frame_path(path: &Path, number: u32) -> PathBuf {
    let name = path.file_name().map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let name = match name.rfind('#') {
        Some(end) => {
            let start = name[..end].trim_end_matches('#').len();
            let width = end + 1 - start;
            format!("{}{number:0width$}{}", &name[..start], &name[end + 1..])
        }
        None => match name.rfind('.') {
            Some(dot) if dot > 0 => format!("{}.{number:04}{}", &name[..dot], &name[dot..]),
            _ => format!("{name}.{number:04}"),
        },
    };
    path.with_file_name(name)
}

/// Whether `path`'s file name holds a run of `#` for a frame number.
pub fn has_frame_pattern(path: &Path) -> bool {
    path.file_name().is_some_and(|n| n.to_string_lossy().contains('#'))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_names_follow_the_farm_convention() {
        let name = |p: &str, n| frame_path(Path::new(p), n).display().to_string();
        assert_eq!(name("out.####.exr", 7), "out.0007.exr");
        assert_eq!(name("out.#.exr", 12), "out.12.exr");
        assert_eq!(name("renders/a#b/shot_##.png", 3), "renders/a#b/shot_03.png");
        assert_eq!(name("t.##.##.exr", 5), "t.##.05.exr");
        assert_eq!(name("out.exr", 7), "out.0007.exr");
        assert_eq!(name("dir/out", 12345), "dir/out.12345");
        assert_eq!(name(".exr", 1), ".exr.0001");
        assert!(has_frame_pattern(Path::new("a/out.###.exr")) && !has_frame_pattern(Path::new("a#/out.exr")));
    }
}
