#!/usr/bin/env bash
# Fuzzes one whitted target (or all of them) for a number of minutes, then appends a dated
# line to fuzz/log.md.
#
#   fuzz/run.sh TARGET MINUTES     TARGET: gltf, gltf_posed, exr or cli
#   fuzz/run.sh all MINUTES        all four, the time split 25/15/35/25 %
#
# Installs cargo-fuzz if missing, builds with `cargo +nightly fuzz build` (release with
# debug assertions and AddressSanitizer, cargo-fuzz's defaults) and runs ONE libFuzzer
# process on fuzz/corpus/TARGET (new inputs are added there) with fuzz/dict/TARGET.dict,
# -rss_limit_mb=4096 and -timeout=10. A crash, timeout or OOM is saved by libFuzzer to
# fuzz/artifacts/TARGET/ and the run restarts for the rest of its time (up to 20 runs,
# FUZZ_MAX_RESTARTS); to go on past crashes within one run instead, use
# FUZZ_ARGS="-fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1";
# fuzz/regressions/ holds the minimised ones (fuzz/README.md).
#
# Environment: CARGO_TARGET_DIR (default /tmp/target-fuzz), FUZZ_ARGS (more libFuzzer
# flags), FUZZ_LOGS (where the full libFuzzer output goes, default /tmp/whitted-fuzz-logs).
set -euo pipefail
fuzz="$(cd "$(dirname "$0")" && pwd)"
cd "$fuzz/.."
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-/tmp/target-fuzz}"
logs="${FUZZ_LOGS:-/tmp/whitted-fuzz-logs}"
targets=(gltf gltf_posed exr cli)

usage() { echo "usage: $0 {gltf|gltf_posed|exr|cli|all} MINUTES" >&2; exit 2; }
[ $# -eq 2 ] || usage
what="$1"; minutes="$2"
[[ "$minutes" =~ ^[0-9]+([.][0-9]+)?$ ]] || usage

if ! command -v cargo-fuzz > /dev/null; then
  cargo install cargo-fuzz
fi
if ! rustup toolchain list | grep -q '^nightly'; then
  echo "needs a nightly toolchain: rustup toolchain install nightly" >&2; exit 1
fi

if [ "$what" = all ]; then
  cargo +nightly fuzz build
  for t in "${targets[@]}"; do
    case "$t" in gltf) share=25 ;; gltf_posed) share=15 ;; exr) share=35 ;; cli) share=25 ;; esac
    "$0" "$t" "$(awk -v m="$minutes" -v s="$share" 'BEGIN { printf "%.2f", m * s / 100 }')"
  done
  exit 0
fi
case " ${targets[*]} " in *" $what "*) ;; *) usage ;; esac
t="$what"

# The library sources may change under a long run (someone editing crates/): build once
# here, then run the built binary itself, so that no rebuild eats into the fuzzing time.
if ! cargo +nightly fuzz build "$t"; then
  echo "== build failed; fuzzing the binary from the last build, if any" >&2
fi
bin="$CARGO_TARGET_DIR/$(rustc +nightly -vV | sed -n 's/^host: //p')/release/$t"
[ -x "$bin" ] || { echo "no fuzz binary at $bin" >&2; exit 1; }
mkdir -p "$fuzz/corpus/$t" "$fuzz/artifacts/$t" "$logs"
dict=()
[ -f "$fuzz/dict/$t.dict" ] && dict=("-dict=$fuzz/dict/$t.dict")
[ "$t" = gltf_posed ] && [ -f "$fuzz/dict/gltf.dict" ] && dict=("-dict=$fuzz/dict/gltf.dict")

total=$(awk -v m="$minutes" 'BEGIN { printf "%d", m * 60 }')
start=$(date +%s)
fuzzed=0
stamp="$(date -u +%Y%m%dT%H%M%SZ)"
before="$(ls "$fuzz/artifacts/$t" | sort)"
execs=0; segments=0; cov=?; ft=?
while :; do
  left=$((total - fuzzed))
  [ "$left" -ge 5 ] && [ "$segments" -lt "${FUZZ_MAX_RESTARTS:-20}" ] || break
  segments=$((segments + 1))
  log="$logs/$t-$stamp-$segments.log"
  echo "== $t: fuzzing ${left}s (segment $segments), output in $log"
  seg_start=$(date +%s)
  # shellcheck disable=SC2086
  "$bin" "$fuzz/corpus/$t" -artifact_prefix="$fuzz/artifacts/$t/" \
    -max_total_time="$left" -rss_limit_mb=4096 -timeout=10 -print_final_stats=1 \
    "${dict[@]}" ${FUZZ_ARGS:-} > "$log" 2>&1 && rc=0 || rc=$?
  fuzzed=$((fuzzed + $(date +%s) - seg_start))
  n=$(grep -a '^stat::number_of_executed_units:' "$log" | tail -1 | awk '{print $2}')
  # -fork=N (in FUZZ_ARGS) prints no final stats: its last "#N:" line counts the runs.
  [ -n "$n" ] || n=$(grep -aoE '^#[0-9]+' "$log" | tail -1 | tr -d '#')
  execs=$((execs + ${n:-0}))
  last=$(grep -aE '^#[0-9]+.*cov: [0-9]+ ft: [0-9]+' "$log" | tail -1 || true)
  if [ -n "$last" ]; then
    cov=$(sed -E 's/.*cov: ([0-9]+).*/\1/' <<< "$last"); ft=$(sed -E 's/.*ft: ([0-9]+).*/\1/' <<< "$last")
  fi
  tail -n 3 "$log"
  if [ "$rc" -eq 0 ]; then break; fi
  grep -aE 'ERROR: libFuzzer|panicked at|SUMMARY' "$log" | head -5 || true
  echo "== $t: exited $rc; restarting for the rest of the time"
done
elapsed=$fuzzed
after="$(ls "$fuzz/artifacts/$t" | sort)"
new="$(comm -13 <(echo "$before") <(echo "$after") | grep -v '^$' || true)"
crashes=$(grep -c '^crash-' <<< "$new" || true)
timeouts=$(grep -c '^timeout-' <<< "$new" || true)
ooms=$(grep -c '^oom-' <<< "$new" || true)
files=$(find "$fuzz/corpus/$t" -type f | wc -l)
bytes=$(du -sb "$fuzz/corpus/$t" | cut -f1)
rate=$(awk -v e="$execs" -v s="$elapsed" 'BEGIN { printf "%.0f", (s > 0 ? e / s : 0) }')
line="- $(date -u '+%Y-%m-%d %H:%M') UTC | \`$t\` | $(awk -v s="$elapsed" 'BEGIN { printf "%.1f", s / 60 }') min | $execs execs ($rate/s) | cov $cov ft $ft | corpus $files files, $bytes bytes | crashes $crashes, timeouts $timeouts, OOMs $ooms | segments $segments"
[ -f "$fuzz/log.md" ] || printf '# Fuzzing log\n\nOne line per `fuzz/run.sh` run (appended by the script).\n\n' > "$fuzz/log.md"
echo "$line" >> "$fuzz/log.md"
echo "$line"
[ -z "$new" ] || { echo "new artifacts in fuzz/artifacts/$t/:"; echo "$new"; }
