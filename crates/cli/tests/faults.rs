//! Issue 14, faults and limits: the documented exit codes, interruptions and time
//! limits that keep every previous output, sets of outputs written all or nothing, the
//! memory estimate that refuses a render before it allocates, links written through.

mod common;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

use common::{assert_success, repo, scene_path, scratch, whitted};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_whitted"))
}

/// The files in `dir` (names), sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    names
}

/// The codes of the README's exit-code table, with the meaning of each.
fn documented_codes() -> Vec<(Vec<i32>, String)> {
    let readme = std::fs::read_to_string(repo().join("README.md")).unwrap();
    let table = readme.split("## Exit codes").nth(1).expect("README has an exit-code section");
    table
        .lines()
        .take_while(|l| !l.starts_with("## "))
        .filter_map(|l| {
            let cells: Vec<&str> = l.split('|').map(str::trim).collect();
            let codes: Vec<i32> = cells.get(1)?.split(',').map(|c| c.trim().parse().ok()).collect::<Option<_>>()?;
            Some((codes, cells.get(2)?.to_string()))
        })
        .collect()
}

/// Every code in the README's table is what whitted exits with for a case of its kind,
/// and every failure is one line. (130 and 143: `interrupted_runs_keep_every_previous_output`.)
#[test]
fn exit_codes_are_the_documented_ones() {
    let dir = scratch("exit_codes");
    let cornell = scene_path("cornell");
    let cornell = cornell.to_str().unwrap();
    std::fs::write(dir.join("broken.gltf"), b"{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [{\"mesh\": 7}]}")
        .unwrap();
    std::fs::write(dir.join("not.exr"), b"not an EXR").unwrap();
    std::fs::create_dir_all(dir.join("folder.png")).unwrap();
    let small = ["--width", "16", "--height", "12", "-q"];
    let render = |args: &[&'static str]| -> Vec<&str> { [&["render", cornell][..], args, &small].concat() };
    for out in ["a.exr", "b.exr"] {
        let depth = if out == "a.exr" { "0" } else { "5" };
        assert_success(&whitted(&render(&["-o", out, "--max-depth", depth]), &dir));
    }
    // An EXR named .png: an input all the same.
    std::fs::copy(dir.join("b.exr"), dir.join("b.png")).unwrap();
    let cases: Vec<(i32, Vec<&str>)> = vec![
        (0, render(&["-o", "ok.png"])),
        (0, vec!["diff", "a.exr", "a.exr", "--fail-above", "0"]),
        (1, vec!["render", "missing.gltf"]),
        (1, vec!["render", "broken.gltf"]),
        (1, vec!["diff", "not.exr", "a.exr"]),
        (1, vec!["merge", "a.exr", "b.exr", "-o", "m.exr"]),
        (1, vec!["check", "."]),
        (1, vec!["check", "no-such-folder"]),
        (2, render(&["--no-such-flag"])),
        (2, vec!["render", cornell, "--width", "0", "-q"]),
        (2, render(&["--camera", "9"])),
        (2, render(&["--region", "0,0,17,12"])),
        (2, render(&["--tile", "1/13"])),
        (2, vec!["compare", cornell, "--depths", "3,3"]),
        (3, render(&["-o", "missing-folder/x.png"])),
        (3, render(&["-o", "folder.png"])),
        (3, vec!["diff", "a.exr", "b.png", "-o", "b.png"]),
        (4, render(&["--max-memory", "1M", "-o", "x.exr"])),
        (4, vec!["render", cornell, "--spp", "4294967295", "-q"]),
        (4, render(&["--threads", "5000"])),
        (4, vec!["render", cornell, "--time-limit", "0.001", "--spp", "4096", "-q"]),
        (4, vec!["compare", cornell, "--time-limit", "0.001", "--spp", "4096", "-q", "-o", "cmp"]),
        (6, vec!["diff", "a.exr", "b.exr", "--fail-above", "0"]),
    ];
    let mut hot: serde_json::Value = serde_json::from_slice(&std::fs::read(cornell).unwrap()).unwrap();
    hot["extensions"]["KHR_lights_punctual"]["lights"][0]["intensity"] = serde_json::json!(1e38);
    std::fs::write(dir.join("hot.gltf"), serde_json::to_string(&hot).unwrap()).unwrap();
    let strict = vec!["render", "hot.gltf", "--strict", "--width", "16", "--height", "12", "-q"];
    let cases = [cases, vec![(5, strict)]].concat();
    for (code, args) in &cases {
        let out = whitted(args, &dir);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(*code), "whitted {args:?}: {stderr}");
        if *code != 0 && !args.contains(&"--no-such-flag") {
            assert_eq!(stderr.lines().count(), 1, "whitted {args:?}: {stderr}");
            assert!(stderr.starts_with("whitted: ") && !stderr.contains("panicked"), "{stderr}");
        }
    }
    assert!(!dir.join("x.exr").exists() && !dir.join("missing-folder").exists());
    assert_eq!(listing(&dir.join("cmp")), Vec::<String>::new(), "a compare stopped by its time limit wrote files");
    for (codes, meaning) in documented_codes() {
        for code in codes {
            let tested = cases.iter().any(|(c, _)| *c == code) || [130, 143].contains(&code);
            assert!(tested, "README documents exit {code} ({meaning}) and no case here exits with it");
        }
    }
    let all: Vec<i32> = documented_codes().into_iter().flat_map(|(c, _)| c).collect();
    for (code, args) in &cases {
        assert!(all.contains(code), "whitted {args:?} exits {code}, which the README does not document");
    }
}

/// Sends `signal` to `child` after `delay`; returns its exit code (None: killed by a
/// signal, which must never happen).
fn interrupt(mut command: Command, delay: Duration, signal: i32) -> Option<i32> {
    use std::os::unix::process::CommandExt;
    // As a terminal starts it: a harness that runs the tests in the background may have
    // set SIGINT to be ignored, and whitted keeps what it inherits.
    // SAFETY: signal() is async-signal-safe; it changes only the child's dispositions.
    unsafe {
        command.pre_exec(|| {
            libc::signal(libc::SIGINT, libc::SIG_DFL);
            libc::signal(libc::SIGTERM, libc::SIG_DFL);
            Ok(())
        });
    }
    let child = command.stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap();
    std::thread::sleep(delay);
    // SAFETY: kill only sends a signal to the child we started (still ours: not waited for).
    unsafe {
        libc::kill(child.id() as i32, signal);
    }
    let mut child = child;
    child.wait().unwrap().code()
}

/// Defects 6 and 7: Ctrl-C and SIGTERM, landing anywhere in a render and its writes (the
/// delays spread over loading, rendering and writing two files), exit 130 and 143 and
/// leave both previous outputs byte for byte and no temporary file; a run that finished
/// first wrote both new files. `compare`'s folder is kept whole the same way.
#[test]
fn interrupted_runs_keep_every_previous_output_and_leave_no_temporary() {
    let dir = scratch("interrupted");
    let cornell = scene_path("cornell");
    let (exr, png) = (dir.join("a.exr"), dir.join("a.png"));
    let args = |out: &[&Path]| {
        let mut c = bin();
        c.args([
            "render",
            cornell.to_str().unwrap(),
            "--width",
            "320",
            "--height",
            "240",
            "--spp",
            "2",
            "--aov",
            "all",
        ]);
        for o in out {
            c.arg("-o").arg(o);
        }
        c.current_dir(&dir);
        c
    };
    let (mut interrupted, mut finished) = (0, 0);
    for (i, ms) in [30u64, 80, 150, 250, 400, 600, 900, 1300, 1800, 2500].into_iter().enumerate() {
        std::fs::write(&exr, b"old exr").unwrap();
        std::fs::write(&png, b"old png").unwrap();
        let signal = if i % 2 == 0 { libc::SIGINT } else { libc::SIGTERM };
        let code = interrupt(args(&[&exr, &png]), Duration::from_millis(ms), signal);
        assert_eq!(listing(&dir), ["a.exr", "a.png"], "after a signal at {ms} ms");
        match code {
            Some(0) => {
                finished += 1;
                assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
                assert!(std::fs::read(&exr).unwrap().starts_with(&[0x76, 0x2f, 0x31, 0x01]));
            }
            Some(c) => {
                assert_eq!(c, 128 + signal, "signal {signal} at {ms} ms");
                interrupted += 1;
                // Both old, or both new when the signal came as the set was renamed (the
                // watcher waits for the renames to end: docs/reliability.md, defect 7).
                let (e, p) = (std::fs::read(&exr).unwrap(), std::fs::read(&png).unwrap());
                let both_new = e.starts_with(&[0x76, 0x2f, 0x31, 0x01]) && p.starts_with(b"\x89PNG");
                assert!((e == b"old exr" && p == b"old png") || both_new, "a mixed set at {ms} ms");
            }
            None => panic!("whitted was killed by signal {signal} at {ms} ms instead of exiting"),
        }
    }
    assert!(interrupted > 0, "no run was interrupted ({finished} finished first)");

    // compare: a folder of four files, replaced together or not at all.
    let folder = dir.join("cmp");
    let mut c = bin();
    c.args(["compare", cornell.to_str().unwrap(), "--width", "64", "--height", "48", "-q", "-o"]).arg(&folder);
    assert_success(&c.output().unwrap());
    let before: Vec<(String, Vec<u8>)> =
        listing(&folder).into_iter().map(|n| (n.clone(), std::fs::read(folder.join(&n)).unwrap())).collect();
    assert_eq!(before.len(), 4);
    for ms in [40u64, 200, 500, 1000] {
        let mut c = bin();
        c.args(["compare", cornell.to_str().unwrap(), "--width", "400", "--height", "300", "--seed", "1", "-o"]);
        c.arg(&folder);
        let code = interrupt(c, Duration::from_millis(ms), libc::SIGINT);
        let after: Vec<(String, Vec<u8>)> =
            listing(&folder).into_iter().map(|n| (n.clone(), std::fs::read(folder.join(&n)).unwrap())).collect();
        match code {
            // All old, or all new when the signal came as the folder was renamed.
            Some(130) if after.len() == 4 && after.iter().zip(&before).all(|(a, b)| a.1 != b.1) => {}
            Some(130) => assert_eq!(after, before, "compare interrupted at {ms} ms"),
            Some(0) => {
                assert_eq!(after.len(), 4);
                assert!(
                    after.iter().zip(&before).all(|(a, b)| a.1 != b.1),
                    "a finished compare replaced only some files"
                );
                return;
            }
            other => panic!("compare interrupted at {ms} ms exited {other:?}"),
        }
    }
}

/// A SIGINT that the parent ignores (a shell script's background job) stays ignored:
/// the render runs to the end and writes its output.
#[test]
fn an_ignored_sigint_stays_ignored() {
    use std::os::unix::process::CommandExt;
    let dir = scratch("ignored_sigint");
    let mut c = bin();
    c.args(["render", scene_path("cornell").to_str().unwrap(), "--width", "160", "--height", "120", "--spp", "16"]);
    c.args(["-o", "a.png", "-q"]).current_dir(&dir).stdout(Stdio::null()).stderr(Stdio::null());
    // SAFETY: as in `interrupt`.
    unsafe {
        c.pre_exec(|| {
            libc::signal(libc::SIGINT, libc::SIG_IGN);
            Ok(())
        });
    }
    let mut child = c.spawn().unwrap();
    std::thread::sleep(Duration::from_millis(100));
    // SAFETY: as in `interrupt`.
    unsafe {
        libc::kill(child.id() as i32, libc::SIGINT);
    }
    assert_eq!(child.wait().unwrap().code(), Some(0));
    assert!(std::fs::read(dir.join("a.png")).unwrap().starts_with(b"\x89PNG"));
}

/// The EXR header's text attribute `whitted/NAME`, if present.
fn header_text(path: &Path, name: &str) -> Option<String> {
    let bytes = std::fs::read(path).unwrap();
    let key = format!("whitted/{name}\0string\0");
    let at = bytes.windows(key.len()).position(|w| w == key.as_bytes())? + key.len();
    let len = u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
    Some(String::from_utf8_lossy(&bytes[at + 4..at + 4 + len]).into_owned())
}

/// Defects 7 and 9: `--time-limit` stops a render that would run far longer, writes
/// nothing (exit 4) or, with `--partial`, the rows rendered so far, marked in the header;
/// Ctrl-C under `--partial` writes what was rendered and exits 130. The rows rendered
/// are whole (alpha 1 in the closed Cornell box), the others alpha 0, and the header
/// counts them.
#[test]
fn time_limits_and_partial_images() {
    let dir = scratch("time_limit");
    let cornell = scene_path("cornell");
    let long = ["render", cornell.to_str().unwrap(), "--width", "256", "--height", "192", "--spp", "4096"];
    let out = whitted(&[&long[..], &["--time-limit", "0.5", "-o", "t.exr", "-q"]].concat(), &dir);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(4), "{stderr}");
    assert!(stderr.contains("stopped by --time-limit 0.5s after") && stderr.contains("no output was written"));
    assert_eq!(listing(&dir), Vec::<String>::new());

    let check_partial = |exr: &Path, why: &str| {
        let partial = header_text(exr, "partial").expect("the header marks the image partial");
        assert!(partial.starts_with(why), "{partial}");
        // "…: N of H rows rendered (a-b, c-d); the others are 0 with alpha 0"
        let rows: usize = partial.split(": ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
        let list = partial.split('(').nth(1).unwrap().split(')').next().unwrap();
        let ranges: Vec<(usize, usize)> = list
            .split(", ")
            .map(|r| r.split_once('-').map(|(a, b)| (a.parse().unwrap(), b.parse::<usize>().unwrap() + 1)).unwrap())
            .collect();
        assert_eq!(ranges.iter().map(|(a, b)| b - a).sum::<usize>(), rows, "{partial}");
        let image = whitted_analysis::diff::read_exr(exr).unwrap();
        assert!(rows > 0 && rows < image.height, "{partial}");
        let (alpha, red, z) = (image.get("A").unwrap(), image.get("R").unwrap(), image.get("Z").unwrap());
        let rendered = |y: usize| ranges.iter().any(|&(a, b)| (a..b).contains(&y));
        let row_zero = |y: usize| {
            (y * image.width..(y + 1) * image.width).all(|i| alpha[i] == 0.0 && red[i] == 0.0 && z[i] == 0.0)
        };
        for y in (0..image.height).filter(|&y| !rendered(y)) {
            assert!(row_zero(y), "row {y} was not rendered and holds something: {partial}");
        }
        // The rendered rows hold the box (its top row may see past it).
        assert!((0..image.height).any(|y| rendered(y) && !row_zero(y)), "{partial}");
    };
    let out =
        whitted(&[&long[..], &["--time-limit", "1", "--partial", "-o", "t.exr", "-o", "t.png", "-q"]].concat(), &dir);
    assert_eq!(out.status.code(), Some(4), "{}", String::from_utf8_lossy(&out.stderr));
    check_partial(&dir.join("t.exr"), "stopped by --time-limit 1s");
    assert!(std::fs::read(dir.join("t.png")).unwrap().starts_with(b"\x89PNG"));

    let mut c = bin();
    c.args(&long[..]).args(["--partial", "-o", "i.exr"]).current_dir(&dir);
    assert_eq!(interrupt(c, Duration::from_millis(1500), libc::SIGINT), Some(130));
    check_partial(&dir.join("i.exr"), "interrupted");
    assert_eq!(listing(&dir), ["i.exr", "t.exr", "t.png"]);
}

/// Defect 6: several outputs are replaced together. When the second cannot be written
/// (a folder of that name), the first keeps its old bytes; when compare's last file
/// cannot be written, its EXRs keep theirs. Nothing temporary is left.
#[test]
fn a_set_of_outputs_is_all_new_or_all_old() {
    let dir = scratch("output_sets");
    let cornell = scene_path("cornell");
    std::fs::write(dir.join("a.png"), b"old").unwrap();
    std::fs::create_dir_all(dir.join("b.png")).unwrap();
    let args = ["render", cornell.to_str().unwrap(), "--width", "16", "--height", "12", "-q"];
    let out = whitted(&[&args[..], &["-o", "a.png", "-o", "b.png"]].concat(), &dir);
    assert_eq!(out.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&out.stderr).contains("b.png: is a folder"));
    assert_eq!(std::fs::read(dir.join("a.png")).unwrap(), b"old");
    assert_eq!(listing(&dir), ["a.png", "b.png"]);

    let folder = dir.join("cmp");
    std::fs::create_dir_all(folder.join("compare.png")).unwrap();
    std::fs::write(folder.join("depth0.exr"), b"old depth0").unwrap();
    let out =
        whitted(&["compare", cornell.to_str().unwrap(), "--width", "16", "--height", "12", "-q", "-o", "cmp"], &dir);
    assert_eq!(out.status.code(), Some(3), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(std::fs::read(folder.join("depth0.exr")).unwrap(), b"old depth0");
    assert_eq!(listing(&folder), ["compare.png", "depth0.exr"]);
}

/// Defect 12: an output that is a symbolic link is written to the file it points to
/// (which need not exist yet), and the link stays a link.
#[cfg(unix)]
#[test]
fn outputs_are_written_through_links() {
    let dir = scratch("links");
    std::fs::create_dir_all(dir.join("real")).unwrap();
    std::fs::write(dir.join("real/old.png"), b"old").unwrap();
    std::os::unix::fs::symlink("real/old.png", dir.join("old.png")).unwrap();
    std::os::unix::fs::symlink("real/new.png", dir.join("new.png")).unwrap();
    let cornell = scene_path("cornell");
    let args = ["render", cornell.to_str().unwrap(), "--width", "16", "--height", "12", "-q", "-o", "old.png"];
    assert_success(&whitted(&[&args[..], &["-o", "new.png"]].concat(), &dir));
    for name in ["old.png", "new.png"] {
        assert!(std::fs::symlink_metadata(dir.join(name)).unwrap().file_type().is_symlink(), "{name}");
        assert!(std::fs::read(dir.join("real").join(name)).unwrap().starts_with(b"\x89PNG"), "{name}");
    }
    assert_eq!(listing(&dir.join("real")), ["new.png", "old.png"]);
}

/// The estimate `--max-memory` refuses by, parsed from the refusal at `--max-memory 1K`.
fn estimate_mib(args: &[&str], dir: &Path) -> f64 {
    let out = whitted(&[args, &["--max-memory", "1K"]].concat(), dir);
    assert_eq!(out.status.code(), Some(4));
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let about = stderr.split("needs about ").nth(1).unwrap_or_else(|| panic!("{stderr}"));
    let (number, unit) = about.split_once(' ').unwrap();
    number.parse::<f64>().unwrap() * if unit.starts_with("GiB") { 1024.0 } else { 1.0 }
}

/// Runs whitted (without -q) and returns its exit code, stderr, and its peak resident
/// memory in MiB from its `memory:` note (Linux's VmHWM of the process itself: a
/// child's rusage would count the test's own memory, shared until exec).
fn peak_mib(args: &[&str], dir: &Path, address_space: Option<u64>) -> (Option<i32>, String, Option<f64>) {
    use std::os::unix::process::CommandExt;
    let mut c = bin();
    c.args(args).current_dir(dir);
    if let Some(limit) = address_space {
        // SAFETY: setrlimit is async-signal-safe and only changes the child's own limit.
        unsafe {
            c.pre_exec(move || {
                let rl = libc::rlimit { rlim_cur: limit, rlim_max: limit };
                if libc::setrlimit(libc::RLIMIT_AS, &rl) == 0 { Ok(()) } else { Err(std::io::Error::last_os_error()) }
            });
        }
    }
    let out = c.output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let peak = stderr.split("memory: peak ").nth(1).map(|rest| {
        let (number, unit) = rest.split_once(' ').unwrap();
        number.parse::<f64>().unwrap() * if unit.starts_with("GiB") { 1024.0 } else { 1.0 }
    });
    (out.status.code(), stderr, peak)
}

/// Defect 8: the memory a render needs is estimated before anything large is allocated.
/// The estimate is at least the measured peak and not far above it; a render above
/// `--max-memory` is refused with it (exit 4) before it allocates: under an
/// address-space limit of 3 GiB, a 65536x4096 PNG (6 GiB estimated) is refused cleanly,
/// and with `--max-memory none` the same run dies for want of memory. By default
/// (three quarters of this machine's memory), a 16384x16384 EXR of every layer is
/// refused.
#[cfg(unix)]
#[test]
fn memory_is_estimated_and_refused_before_allocating() {
    let dir = scratch("memory");
    let cornell = scene_path("cornell");
    let cornell = cornell.to_str().unwrap();
    for (size, out) in [("640", "m.exr"), ("1600", "m.png")] {
        let args = ["render", cornell, "--width", size, "--height", size, "-o", out];
        let estimate = estimate_mib(&args, &dir);
        let (code, stderr, peak) = peak_mib(&args, &dir, None);
        assert_eq!(code, Some(0), "{stderr}");
        let peak = peak.unwrap_or_else(|| panic!("no memory note: {stderr}"));
        // Measured 2026-12-22: 640² EXR 150 MiB estimated against 126 peak; 1600² PNG 132 against 104.
        assert!(
            estimate >= peak && estimate <= 2.0 * peak + 64.0,
            "{size} {out}: estimate {estimate} MiB, peak {peak} MiB"
        );
    }
    let huge = ["render", cornell, "--width", "65536", "--height", "4096", "-o", "huge.png", "-q"];
    let (code, stderr, _) = peak_mib(&[&huge[..], &["--max-memory", "2G"]].concat(), &dir, Some(3 << 30));
    assert_eq!(code, Some(4), "{stderr}");
    assert!(stderr.contains("needs about 6.0 GiB") && stderr.lines().count() == 1, "{stderr}");
    let (code, stderr, _) = peak_mib(&[&huge[..], &["--max-memory", "none"]].concat(), &dir, Some(3 << 30));
    assert_ne!(code, Some(0), "the unchecked render fitted in 3 GiB after all, so the case shows nothing: {stderr}");
    assert!(!dir.join("huge.png").exists());

    let total_kib: u64 = std::fs::read_to_string("/proc/meminfo")
        .unwrap()
        .lines()
        .find(|l| l.starts_with("MemTotal:"))
        .and_then(|l| l.split_whitespace().nth(1)?.parse().ok())
        .unwrap();
    let all = ["render", cornell, "--width", "16384", "--height", "16384", "--aov", "all", "-o", "all.exr", "-q"];
    let estimate = estimate_mib(&all, &dir);
    if (total_kib as f64 / 1024.0) * 0.75 < estimate {
        let out = whitted(&all, &dir);
        assert_eq!(out.status.code(), Some(4), "{}", String::from_utf8_lossy(&out.stderr));
        assert!(String::from_utf8_lossy(&out.stderr).contains("more than --max-memory"));
    }
}

/// A scene of one triangle whose vertices are in the buffer at `uri` (36 bytes).
fn triangle_gltf(uri: &str, count: u32) -> String {
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
        "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}],
        "accessors":[{{"bufferView":0,"componentType":5126,"count":{count},"type":"VEC3","min":[0,0,0],"max":[1,1,0]}}],
        "bufferViews":[{{"buffer":0,"byteLength":36}}],"buffers":[{{"byteLength":36{uri}}}]}}"#
    )
}

/// The triangle's vertices.
fn triangle_bytes() -> Vec<u8> {
    [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0].iter().flat_map(|v| v.to_le_bytes()).collect()
}

/// A GLB of `json` and `bin`, its header's length field set to `length` (None: the true one).
fn glb(json: &str, bin: &[u8], length: Option<u32>) -> Vec<u8> {
    let mut j = json.as_bytes().to_vec();
    j.resize(j.len().next_multiple_of(4), b' ');
    let mut b = bin.to_vec();
    b.resize(b.len().next_multiple_of(4), 0);
    let total = 12 + 8 + j.len() + 8 + b.len();
    let mut out = Vec::new();
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend(length.unwrap_or(total as u32).to_le_bytes());
    out.extend((j.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(&j);
    out.extend((b.len() as u32).to_le_bytes());
    out.extend(b"BIN\0");
    out.extend(&b);
    out
}

/// Defects 11 and 12, decided: a GLB whose header length is not the file's is refused
/// (it rendered); a truncated JPEG texture renders with a note (it rendered silently);
/// `../real/data.bin` that ends inside the scene's folder is read (it was refused),
/// one that ends outside is still refused; a glTF error names the JSON pointer of the
/// element.
#[test]
fn lenient_and_strict_cases_are_decided() {
    let dir = scratch("lenient_strict");
    let render = |scene: &str| whitted(&["render", scene, "--width", "8", "--height", "6", "-q", "-o", "x.png"], &dir);
    let json = triangle_gltf("", 3);
    std::fs::write(dir.join("ok.glb"), glb(&json, &triangle_bytes(), None)).unwrap();
    assert_success(&render("ok.glb"));
    std::fs::write(dir.join("short.glb"), glb(&json, &triangle_bytes(), Some(12))).unwrap();
    common::assert_clean_failure(
        &["render", "short.glb", "-q"],
        &dir,
        "short.glb: not a valid glTF 2.0 file: its GLB header says the file is 12 bytes long, but it is 404",
    );

    // Paths that climb out of the folder and back in.
    for sub in ["real", "other"] {
        std::fs::create_dir_all(dir.join(sub)).unwrap();
    }
    std::fs::write(dir.join("real/data.bin"), triangle_bytes()).unwrap();
    std::fs::write(dir.join("other/data.bin"), triangle_bytes()).unwrap();
    std::fs::write(dir.join("real/in.gltf"), triangle_gltf(r#","uri":"../real/data.bin""#, 3)).unwrap();
    std::fs::write(dir.join("real/out.gltf"), triangle_gltf(r#","uri":"../other/data.bin""#, 3)).unwrap();
    assert_success(&render("real/in.gltf"));
    common::assert_clean_failure(&["render", "real/out.gltf", "-q"], &dir, "points outside the scene's folder");

    // A JSON pointer in the message.
    std::fs::write(dir.join("real/count.gltf"), triangle_gltf(r#","uri":"data.bin""#, 0)).unwrap();
    common::assert_clean_failure(&["render", "real/count.gltf", "-q"], &dir, "has count 0 (at /accessors/0/count)");

    // A JPEG cut in half: drawn, with a note naming the image.
    let cornell = std::fs::read_to_string(scene_path("cornell")).unwrap();
    let textured = cornell
        .replacen(
            "\"materials\": [",
            "\"images\": [{\"uri\": \"tex.jpg\"}], \"textures\": [{\"source\": 0}], \"materials\": [",
            1,
        )
        .replacen(
            "\"pbrMetallicRoughness\": {",
            "\"pbrMetallicRoughness\": {\"baseColorTexture\": {\"index\": 0}, ",
            1,
        );
    std::fs::write(dir.join("textured.gltf"), textured).unwrap();
    let mut jpeg = Vec::new();
    image::RgbImage::from_fn(64, 64, |x, y| image::Rgb([(x * 4) as u8, (y * 4) as u8, 128]))
        .write_to(&mut std::io::Cursor::new(&mut jpeg), image::ImageFormat::Jpeg)
        .unwrap();
    std::fs::write(dir.join("tex.jpg"), &jpeg).unwrap();
    let whole = whitted(&["render", "textured.gltf", "--width", "8", "--height", "6", "-o", "x.png"], &dir);
    assert_success(&whole);
    assert!(!String::from_utf8_lossy(&whole.stderr).contains("end-of-image"));
    // Without its end-of-image marker it decodes whole: a note says the file is cut.
    std::fs::write(dir.join("tex.jpg"), &jpeg[..jpeg.len() - 2]).unwrap();
    let cut = whitted(&["render", "textured.gltf", "--width", "8", "--height", "6", "-o", "x.png"], &dir);
    assert_success(&cut);
    let stderr = String::from_utf8_lossy(&cut.stderr);
    assert!(
        stderr.contains("note: image 0: the JPEG does not end with its end-of-image marker (truncated?)"),
        "{stderr}"
    );
    // Cut in half, it does not decode: one line, exit 1.
    std::fs::write(dir.join("tex.jpg"), &jpeg[..jpeg.len() / 2]).unwrap();
    let out = whitted(&["render", "textured.gltf", "-q", "-o", "x.png"], &dir);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("image 0 cannot decode: ") && stderr.trim_end().ends_with("(at /images/0)"), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
}

/// How a fuzz finding is replayed: the command and the file it reads, from the finding's
/// bytes (a `gltf_posed` input starts with the byte that picks the time: b/16 seconds).
fn replay(target: &str, bytes: &[u8]) -> (Vec<String>, Vec<u8>) {
    let render = |time: Option<f32>| {
        let mut args: Vec<String> =
            ["render", "--width", "8", "--height", "6", "-q", "-o", "x.png"].map(String::from).into();
        if let Some(t) = time {
            args.extend(["--time".to_string(), t.to_string()]);
        }
        args
    };
    match target {
        "exr" => (vec!["diff".into()], bytes.to_vec()),
        "gltf_posed" if bytes.first().is_some_and(|&b| b <= 0xEF) => {
            (render(Some(f32::from(bytes[0]) / 16.0)), bytes[1..].to_vec())
        }
        _ => (render(None), bytes.to_vec()),
    }
}

/// Every input with which fuzzing found a crash (fuzz/regressions/TARGET/NAME; each was a
/// panic, an abort or an out-of-memory) ends with the exit code and the one line in
/// NAME.expected, and no panic.
#[test]
fn fuzz_findings_end_in_their_expected_errors() {
    let dir = scratch("fuzz_findings");
    let root = repo().join("fuzz/regressions");
    let mut n = 0;
    for target in listing(&root) {
        for name in listing(&root.join(&target)).into_iter().filter(|n| !n.ends_with(".expected")) {
            let bytes = std::fs::read(root.join(&target).join(&name)).unwrap();
            let (args, file) = replay(&target, &bytes);
            std::fs::write(dir.join(&name), file).unwrap();
            let mut c = bin();
            c.args(&args[..1]).arg(&name);
            if target == "exr" {
                c.arg(&name);
            }
            let out = c.args(&args[1..]).current_dir(&dir).output().unwrap();
            let got = format!(
                "exit {}\n{}",
                out.status.code().map_or("by a signal".into(), |c| c.to_string()),
                String::from_utf8_lossy(&out.stderr)
            );
            let expected_path = root.join(&target).join(format!("{name}.expected"));
            let expected = std::fs::read_to_string(&expected_path)
                .unwrap_or_else(|_| panic!("{}: no expected error; whitted says:\n{got}", expected_path.display()));
            assert_eq!(got, expected, "{target}/{name}");
            assert_eq!(got.lines().count(), 2, "{target}/{name}: {got}");
            n += 1;
        }
    }
    assert!(n > 0, "no findings under {}", root.display());
}
