//! What the binary's test files share: where the repository is, a scratch folder per
//! test, running `whitted`, the checks of a clean failure, and whether a tool the tests
//! check whitted against is installed.
#![allow(dead_code)] // each test file uses its own part

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn repo() -> PathBuf {
    PathBuf::from(env!("WHITTED_ROOT"))
}

pub fn scene_path(name: &str) -> PathBuf {
    repo().join("scenes").join(format!("{name}.gltf"))
}

/// A fresh folder under target/ for one test's files.
pub fn scratch(test: &str) -> PathBuf {
    let dir = repo().join("target/test-output").join(test);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

pub fn whitted(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_whitted")).args(args).current_dir(cwd).output().expect("whitted runs")
}

pub fn assert_success(out: &Output) {
    assert!(out.status.success(), "whitted failed: {}", String::from_utf8_lossy(&out.stderr));
}

/// Runs whitted expecting failure: non-zero exit, one line on stderr naming the
/// problem, no panic.
pub fn assert_clean_failure(args: &[&str], cwd: &Path, expected: &str) {
    let out = whitted(args, cwd);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "whitted {args:?} succeeded");
    assert!(!stderr.contains("panicked"), "whitted {args:?} panicked: {stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "whitted {args:?} printed more than one line: {stderr}");
    assert!(lines[0].starts_with("whitted: ") && lines[0].contains(expected), "whitted {args:?}: {stderr}");
}

/// Whether `tool` (from Debian package `package`), which a test checks whitted against,
/// can run. Under `CI=true` a missing tool fails the test, since .ci/run installs every
/// one; elsewhere the caller skips its check and this says so on stderr.
///
/// # Panics
/// If the tool cannot be started and the environment variable `CI` is `true`.
pub fn tool_available(tool: &str, package: &str) -> bool {
    if Command::new(tool).arg("--help").output().is_ok() {
        return true;
    }
    let missing = format!("{tool} (Debian package {package}) is not installed");
    assert!(std::env::var("CI").as_deref() != Ok("true"), "{missing}; under CI=true the tests need it");
    eprintln!("{missing}: check skipped");
    false
}
