//! docs/error-vs-time.md quotes each study's tables between the markers
//! `<!-- study tables: docs/study/SCENE/study.json -->` and `<!-- end of study tables -->`.
//! This test fails when a quoted table differs from the one today's code makes from the
//! committed study.json, so a rerun of the studies (docs/study.sh) cannot leave the doc
//! behind. With `WHITTED_UPDATE_DOCS=1` it rewrites the quotes instead.

use std::path::PathBuf;
use whitted_analysis::study::Study;

const START: &str = "<!-- study tables: ";
const END: &str = "<!-- end of study tables -->";

#[test]
fn the_docs_study_tables_match_their_study_json() {
    let root = PathBuf::from(env!("WHITTED_ROOT"));
    let doc_path = root.join("docs/error-vs-time.md");
    let doc = std::fs::read_to_string(&doc_path).unwrap();
    let mut out = String::new();
    let mut rest = doc.as_str();
    let mut quoted = 0;
    let mut stale = Vec::new();
    while let Some(at) = rest.find(START) {
        let line_end = at + rest[at..].find('\n').expect("a marker line");
        let marker = &rest[at..line_end];
        let json_path = marker[START.len()..].trim_end_matches("-->").trim();
        let end = line_end + rest[line_end..].find(END).unwrap_or_else(|| panic!("{marker} has no end marker"));
        let json: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(root.join(json_path)).unwrap_or_else(|e| panic!("{json_path}: {e}")),
        )
        .unwrap_or_else(|e| panic!("{json_path}: {e}"));
        let tables = Study::from_json(&json).unwrap_or_else(|| panic!("{json_path}: not a study")).tables();
        if rest[line_end + 1..end].trim() != tables.trim() {
            stale.push(json_path.to_string());
        }
        out.push_str(&rest[..=line_end]);
        out.push_str(&tables);
        rest = &rest[end..];
        quoted += 1;
    }
    out.push_str(rest);
    assert!(quoted >= 4, "docs/error-vs-time.md quotes {quoted} studies' tables, expected the four of docs/study/");
    if std::env::var_os("WHITTED_UPDATE_DOCS").is_some() {
        std::fs::write(&doc_path, out).unwrap();
    } else {
        assert!(
            stale.is_empty(),
            "docs/error-vs-time.md quotes tables that differ from {stale:?}: run \
             `WHITTED_UPDATE_DOCS=1 cargo test --release -p whitted-analysis --test docs_study` and reread the prose"
        );
    }
}
