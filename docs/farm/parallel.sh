#!/usr/bin/env bash
# parallel.sh: the GNU parallel recipe of docs/farm.md, run as written. An animation of
# scenes/bouncing.gltf is split into frames x tiles, one whitted job each, JOBS at a
# time; the tiles are merged into frames, the folder is checked, and every merged frame
# is compared, channel by channel, with a whole render of it: the script ends with
# "merged = whole" or fails.
#
#   docs/farm/parallel.sh                  # 12 frames x 4 tiles, 640x480, 16 spp
#   FRAMES=0-47 TILES=7 JOBS=8 docs/farm/parallel.sh
#
# On several machines, give parallel --sshloginfile and a folder all of them share
# (docs/farm.md). Installs GNU parallel from Debian's packages when it is missing, and
# builds whitted when target/release/whitted is not there.
set -euo pipefail

root=$(cd "$(dirname "$0")/../.." && pwd)
scene=${SCENE:-$root/scenes/bouncing.gltf}
frames=${FRAMES:-0-11}       # A-B
tiles=${TILES:-4}            # tiles per frame
jobs=${JOBS:-$(nproc)}       # jobs at once, one thread each
spp=${SPP:-16}
size=(--width "${WIDTH:-640}" --height "${HEIGHT:-480}")
out=${OUT:-$root/target/farm/parallel}

export DEBIAN_FRONTEND=noninteractive
command -v parallel >/dev/null || {
  echo "parallel.sh: installing GNU parallel (Debian package parallel)"
  log=/tmp/parallel-apt.log
  apt-get install -y --no-install-recommends parallel >"$log" 2>&1 ||
    { apt-get update >>"$log" 2>&1 && apt-get install -y --no-install-recommends parallel >>"$log" 2>&1; } ||
    { tail -n 20 "$log" >&2; echo "parallel.sh: apt-get install parallel failed" >&2; exit 1; }
}
whitted=$root/target/release/whitted
[ -x "$whitted" ] || (cd "$root" && cargo build --release --quiet)

rm -rf "$out" && mkdir -p "$out/parts" "$out/whole"
cd "$out"
first=${frames%-*} last=${frames#*-}
# What every job renders: the same scene, size, samples and seed. The default layers go
# into every part; --aov all would carry the bounce and light layers too.
render=("$whitted" render "$scene" "${size[@]}" --spp "$spp" --fps 24 --threads 1 -q)

start=$EPOCHREALTIME
# One job per frame and tile: {1} the frame, {2} the tile. --halt now,fail=1 stops at
# the first failed job; --joblog records each job's time and exit code. --quote passes
# each word as it is (parallel runs the command through a shell): a checkout whose path
# has a space works.
parallel --quote --jobs "$jobs" --halt now,fail=1 --joblog "$out/jobs.log" \
  "${render[@]}" --frames {1}-{1} --tile {2}/"$tiles" -o "parts/t{2}.####.exr" \
  ::: $(seq "$first" "$last") ::: $(seq 1 "$tiles") >/dev/null
split=$(awk "BEGIN {print $EPOCHREALTIME - $start}")
n_jobs=$(($(wc -l <"$out/jobs.log") - 1))
printf 'parallel: %d jobs (%s frames x %d tiles), %d at a time: %.1f s\n' \
  "$n_jobs" "$frames" "$tiles" "$jobs" "$split"

"$whitted" check parts --frames "$frames" | tail -1
"$whitted" merge parts/*.exr --frames "$frames" -o "merged.####.exr" | tail -1

# The reference: every frame rendered whole, in one process on every core.
start=$EPOCHREALTIME
"$whitted" render "$scene" "${size[@]}" --spp "$spp" --fps 24 -q --frames "$frames" -o "whole/f.####.exr" >/dev/null
whole=$(awk "BEGIN {print $EPOCHREALTIME - $start}")
printf 'parallel: the whole frames in one process on %d cores: %.1f s\n' "$(nproc)" "$whole"

for f in $(seq "$first" "$last"); do
  n=$(printf %04d "$f")
  "$whitted" diff "merged.$n.exr" "whole/f.$n.exr" --layer all --fail-above 0 >/dev/null ||
    { echo "parallel: frame $f: the merged tiles differ from the whole render" >&2; exit 1; }
done
echo "parallel: merged = whole: every channel of all $((last - first + 1)) frames is identical -> $out"
