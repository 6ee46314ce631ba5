#!/usr/bin/env bash
# slurm.sh: the Slurm recipe of docs/farm.md, run as written. An animation of
# scenes/bouncing.gltf is split into frames x tiles, one task each of a Slurm array job
# (render.sbatch); the script waits for the array, merges the tiles into frames, checks
# the folder, and compares every merged frame, channel by channel, with a whole render
# of it: it ends with "merged = whole" or fails.
#
#   docs/farm/slurm.sh                  # 12 frames x 4 tiles, 640x480, 16 spp
#   FRAMES=0-47 TILES=7 docs/farm/slurm.sh
#
# Without a cluster (no sinfo that answers), it first brings up a single-node one on
# this machine from Debian's packages (slurm-node.sh). On a real cluster, run it from
# a folder every node shares (OUT=...), with whitted built where the nodes see it.
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
scene=${SCENE:-$root/scenes/bouncing.gltf}
frames=${FRAMES:-0-11}
tiles=${TILES:-4}
spp=${SPP:-16}
size="--width ${WIDTH:-640} --height ${HEIGHT:-480}"
out=${OUT:-$root/target/farm/slurm}

timeout 10 sinfo >/dev/null 2>&1 || "$here/slurm-node.sh"
whitted=$root/target/release/whitted
[ -x "$whitted" ] || (cd "$root" && cargo build --release --quiet)

rm -rf "$out" && mkdir -p "$out/parts" "$out/logs" "$out/whole"
cd "$out"
first=${frames%-*} last=${frames#*-}
n_tasks=$(((last - first + 1) * tiles))

# The tasks get this environment (sbatch exports it: --export=ALL is the default).
export WHITTED=$whitted SCENE=$scene FIRST=$first TILES=$tiles
export WHITTED_ARGS="$size --spp $spp --fps 24"
start=$EPOCHREALTIME
# --wait: return when every task has ended, with the highest exit code of any task.
sbatch --array=1-"$n_tasks" --cpus-per-task=1 --wait --quiet "$here/render.sbatch" ||
  { echo "slurm: a task failed; its log is in $out/logs" >&2; exit 1; }
split=$(awk "BEGIN {print $EPOCHREALTIME - $start}")
printf 'slurm: array of %d tasks (%s frames x %d tiles) on %d CPUs: %.1f s\n' \
  "$n_tasks" "$frames" "$tiles" "$(sinfo -h -o %C | head -n1 | awk -F/ '{print $4}')" "$split"

"$whitted" check parts --frames "$frames" | tail -1
"$whitted" merge parts/*.exr --frames "$frames" -o "merged.####.exr" | tail -1

start=$EPOCHREALTIME
# shellcheck disable=SC2086 # WHITTED_ARGS is a list of options
"$whitted" render "$scene" $WHITTED_ARGS -q --frames "$frames" -o "whole/f.####.exr" >/dev/null
whole=$(awk "BEGIN {print $EPOCHREALTIME - $start}")
printf 'slurm: the whole frames in one process on %d cores: %.1f s\n' "$(nproc)" "$whole"

for f in $(seq "$first" "$last"); do
  n=$(printf %04d "$f")
  "$whitted" diff "merged.$n.exr" "whole/f.$n.exr" --layer all --fail-above 0 >/dev/null ||
    { echo "slurm: frame $f: the merged tiles differ from the whole render" >&2; exit 1; }
done
echo "slurm: merged = whole: every channel of all $((last - first + 1)) frames is identical -> $out"
