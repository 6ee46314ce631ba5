#!/usr/bin/env bash
# Regenerates docs/figures.txt: the deterministic figures README.md and docs/*.md quote
# (ray counts and stability audit counts of the renders listed in
# crates/cli/tests/figures.rs), one `key value` line each, e.g. `cornell.shadowRays 202076`.
# Keys are the scene's name and the EXR header's `whitted/...` attribute, or
# `triangles` from the summary line. Timings are not figures: they change from run to run.
#
# The convention: the docs quote a figure as plain text, and the test's QUOTES table
# lists each quote as a file and a template (`{cornell.shadowRays}`, or
# `{shininess.selfHitsAvoided:,}` for 5,398). `cargo test --workspace --release` renders
# again and fails if docs/figures.txt or a quote differs from what the renderer gives
# now. After a change that moves a figure: run this script, then fix each quote the
# test names. To quote a new figure, add its template to QUOTES.
set -euo pipefail
cd "$(dirname "$0")/.."
status=0
WHITTED_UPDATE_FIGURES=1 cargo test --release -p whitted-cli --test figures -q || status=$?
cat docs/figures.txt
# Non-zero when the build failed or a quote in the docs still needs fixing.
exit "$status"
