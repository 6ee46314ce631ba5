//! The deterministic figures the docs quote (ray counts and stability audit counts of a
//! few renders) recomputed with the `whitted` binary and checked against
//! docs/figures.txt and against every place README.md and docs/*.md quote them.
//! docs/figures.sh regenerates docs/figures.txt and says how the docs quote a figure.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use exr::meta::attribute::AttributeValue;

/// The renders whose figures the docs quote: a name (the scene's file in scenes/ and the
/// figures' key prefix) and the flags beyond the scene's own settings.
const RENDERS: &[(&str, &[&str])] = &[
    // README's example summary line: the scene's own 640x480, 1 spp, depth 5.
    ("cornell", &[]),
    // docs/stability.md's self-hits avoided: the scene's own 960x320.
    ("shininess", &[]),
    // docs/stability.md's closed mirror box at depth 1000: the scene's own 480x360.
    ("mirror_box", &["--max-depth", "1000"]),
];

/// The EXR header's `whitted/...` counters that are the same on every machine and thread
/// count (timings and the floating-point sum `droppedThroughput` are not).
const COUNTERS: &[&str] = &[
    "resolution",
    "primaryRays",
    "shadowRays",
    "reflectionRays",
    "nonFiniteSamples",
    "clampedLightTerms",
    "selfHitsAvoided",
    "ownSurfaceShadowRays",
    "lightsBehindSurface",
    "pathsCutAtDepth",
    "pathsCutByThroughput",
];

/// Every place the docs quote a figure: the file, and a text that must appear in it
/// (runs of whitespace, line breaks included, match any run of whitespace). `{key}` is
/// the figure as docs/figures.txt has it, `{key:,}` the same with thousands separators.
const QUOTES: &[(&str, &str)] = &[
    ("README.md", "; {cornell.triangles} triangles, 1 light;"),
    (
        "README.md",
        "rays: {cornell.primaryRays} primary, {cornell.shadowRays} shadow, {cornell.reflectionRays} reflection",
    ),
    ("docs/stability.md", "({shininess.selfHitsAvoided:,} in `scenes/shininess.gltf` at {shininess.resolution},"),
    (
        "docs/stability.md",
        "{mirror_box.pathsCutByThroughput:,} paths cut by throughput and {mirror_box.pathsCutAtDepth} by depth \
         ({mirror_box.reflectionRays:,} reflection rays from {mirror_box.primaryRays:,} primary rays)",
    ),
];

fn repo() -> PathBuf {
    PathBuf::from(env!("WHITTED_ROOT"))
}

/// Renders each of [`RENDERS`] to EXR and reads its figures back: the header's
/// [`COUNTERS`] and the triangle count from the summary line.
fn compute() -> BTreeMap<String, String> {
    let dir = repo().join("target/test-output/figures");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mut figures = BTreeMap::new();
    for (name, flags) in RENDERS {
        let scene = repo().join("scenes").join(format!("{name}.gltf"));
        let exr = dir.join(format!("{name}.exr"));
        let out = Command::new(env!("CARGO_BIN_EXE_whitted"))
            .args(["render", scene.to_str().unwrap(), "-o", exr.to_str().unwrap(), "-q"])
            .args(*flags)
            .output()
            .expect("whitted runs");
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));

        let triangles = stdout
            .split(';')
            .find_map(|part| part.trim().split_once(" triangles"))
            .unwrap_or_else(|| panic!("{name}: no triangle count in {stdout}"))
            .0;
        figures.insert(format!("{name}.triangles"), triangles.to_string());

        let meta = exr::meta::MetaData::read_from_file(&exr, false).expect("EXR header reads back");
        let header = &meta.headers[0].own_attributes.other;
        for counter in COUNTERS {
            let value = header
                .iter()
                .find(|(key, _)| key.to_string() == format!("whitted/{counter}"))
                .map(|(_, value)| value)
                .unwrap_or_else(|| panic!("{name}.exr has no whitted/{counter}"));
            let AttributeValue::Text(text) = value else { panic!("whitted/{counter} is not text: {value:?}") };
            figures.insert(format!("{name}.{counter}"), text.to_string());
        }
    }
    figures
}

/// docs/figures.txt: one `key value` line per figure, sorted by key.
fn format_figures(figures: &BTreeMap<String, String>) -> String {
    figures.iter().map(|(k, v)| format!("{k} {v}\n")).collect()
}

/// 1234567 as "1,234,567"; text that is not a whole number unchanged.
fn with_separators(value: &str) -> String {
    if value.is_empty() || !value.bytes().all(|b| b.is_ascii_digit()) {
        return value.to_string();
    }
    let digits = value.as_bytes();
    let mut out = String::new();
    for (i, d) in digits.iter().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(*d as char);
    }
    out
}

/// `template` with each `{key}` and `{key:,}` replaced by its figure.
///
/// # Panics
/// If a key is not a figure or a brace is not closed.
fn fill(template: &str, figures: &BTreeMap<String, String>) -> String {
    let mut out = String::new();
    let mut rest = template;
    while let Some(open) = rest.find('{') {
        out.push_str(&rest[..open]);
        let close = rest[open..].find('}').unwrap_or_else(|| panic!("unclosed brace in {template:?}")) + open;
        let field = &rest[open + 1..close];
        let (key, separators) = field.strip_suffix(":,").map_or((field, false), |k| (k, true));
        let value = figures.get(key).unwrap_or_else(|| panic!("{template:?} names {key}, which is not a figure"));
        out.push_str(&if separators { with_separators(value) } else { value.clone() });
        rest = &rest[close + 1..];
    }
    out.push_str(rest);
    out
}

fn collapse_whitespace(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn figures_quoted_in_the_docs_match_the_renderer() {
    let figures = compute();
    let listed = repo().join("docs/figures.txt");
    if std::env::var_os("WHITTED_UPDATE_FIGURES").is_some() {
        std::fs::write(&listed, format_figures(&figures)).unwrap();
    }
    let expected = format_figures(&figures);
    let recorded = read(&listed);
    assert!(
        recorded == expected,
        "docs/figures.txt is stale; docs/figures.sh regenerates it. Recorded:\n{recorded}\nNow:\n{expected}"
    );

    let mut stale = Vec::new();
    for (file, template) in QUOTES {
        let quote = collapse_whitespace(&fill(template, &figures));
        if !collapse_whitespace(&read(&repo().join(file))).contains(&quote) {
            stale.push(format!("{file} lacks {quote:?}"));
        }
    }
    assert!(stale.is_empty(), "the docs quote stale figures (docs/figures.txt has them now):\n{}", stale.join("\n"));
}

#[test]
fn fill_replaces_keys_and_adds_separators() {
    let figures = BTreeMap::from([("a.rays".to_string(), "1234567".to_string()), ("b".into(), "960x320".into())]);
    assert_eq!(fill("{a.rays} and {a.rays:,} at {b:,}", &figures), "1234567 and 1,234,567 at 960x320");
    assert_eq!(with_separators("123"), "123");
    assert_eq!(with_separators("1234"), "1,234");
    assert_eq!(with_separators("123456"), "123,456");
}
