#!/usr/bin/env bash
# whitted side by side with the renderers of ../shared/peers/ (the workplace's harness,
# run from where it is): the harness's three scenes, its settings, its whole-process
# timer, interleaved round by round (whitted, Mitsuba 3 LLVM with the harness's Whitted
# integrator, POV-Ray 3.7, then Embree's viewer and buildbench), so that slow moments of
# the machine fall on every renderer alike. Prints the medians and the ratios that
# docs/performance.md quotes. Usage:
#
#   docs/peers.sh                 5 rounds after one warm-up round (about 10 min)
#   ROUNDS=3 docs/peers.sh
#   PEERS=/path/to/peers SC=/tmp/peers-scenes docs/peers.sh
#
# Needs what the harness's README lists (povray, embree-tools, mitsuba 3.9.1 from PyPI,
# libllvm19, numpy); what a fresh machine lacks is installed first, as that README's
# setup does (apt-get and pip: run as root, or set NO_INSTALL=1 and install them
# yourself). The scenes are generated into $SC when missing.
# whitted: `whitted render SCENE.glb -o X.exr` (the default layers), --max-depth 0 for
# the local settings and 5 for cornell recursive; its primary rays/s come from
# `whitted bench` on the same scene, camera and size, beside Embree viewer's.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
PEERS="${PEERS:-$(cd "$root/../shared/peers" 2>/dev/null && pwd || true)}"
[ -f "$PEERS/run_peers.sh" ] || { echo "peers.sh: no harness at '$PEERS' (set PEERS)" >&2; exit 1; }
SC="${SC:-/tmp/peers-scenes}"
ROUNDS="${ROUNDS:-5}"
LOG="${LOG:-/tmp/whitted-peers/$(date -u +%Y%m%dT%H%M%S)}"
mkdir -p "$LOG"
# A fresh machine lacks the peers: install what is missing (a missing peer would
# otherwise show as an empty column, its failures being kept out of the table's way).
missing=()
command -v povray >/dev/null || missing+=(povray)
{ command -v viewer && command -v buildbench; } >/dev/null || missing+=(embree-tools)
[ -e /usr/lib/x86_64-linux-gnu/libLLVM-19.so ] || missing+=(libllvm19)
if [ ${#missing[@]} -gt 0 ] && [ -z "${NO_INSTALL:-}" ]; then
  echo "peers.sh: installing ${missing[*]}" >&2
  apt-get update -qq >&2 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >&2
fi
if ! python3 -c 'import mitsuba, numpy' 2>/dev/null && [ -z "${NO_INSTALL:-}" ]; then
  echo "peers.sh: installing mitsuba 3.9.1 and numpy from PyPI" >&2
  pip install -q mitsuba==3.9.1 numpy >&2
fi
for tool in povray viewer buildbench; do
  command -v "$tool" >/dev/null || { echo "peers.sh: '$tool' is missing (see $PEERS/README.md)" >&2; exit 1; }
done
python3 -c 'import mitsuba' || { echo "peers.sh: python3 cannot import mitsuba (see $PEERS/README.md)" >&2; exit 1; }
cargo build --release -q --manifest-path "$root/Cargo.toml"
W="$root/target/release/whitted"
export SC
if [ ! -f "$SC/big/big.glb" ] || [ ! -f "$SC/engine/engine.glb" ] || [ ! -f "$SC/cornell/cornell.glb" ]; then
  python3 "$PEERS/make_scenes.py" --out "$SC" >&2
fi
export DRJIT_LIBLLVM_PATH="${DRJIT_LIBLLVM_PATH:-/usr/lib/x86_64-linux-gnu/libLLVM-19.so}"

# scene setting depth width height
configs=("engine local 0 1280 720" "big local 0 1280 720" "cornell recursive 5 640 480")

wall() { awk '/wall s/ { print $5 }' "$1"; }
peak() { awk '/peak MiB/ { print $5 }' "$1"; }

# One harness config by its label, one timed run: the harness's own command line.
peer() {
  local label=$1 round=$2 dir="$LOG/$1-$2"
  LOGS="$dir" OUT="$dir/out" N=1 WARMUP=0 QUIET_MAX=0 ONLY="^$label\$" bash "$PEERS/run_peers.sh" >/dev/null 2>&1 || true
  echo "$(wall "$dir/$label.bench") $(peak "$dir/$label.bench")" > "$LOG/$label.$round"
}

for round in $(seq 0 "$ROUNDS"); do   # round 0 is the warm-up (Mitsuba compiles its kernels)
  echo "round $round of $ROUNDS" >&2
  for c in "${configs[@]}"; do
    read -r scene setting depth w h <<< "$c"
    out="$LOG/whitted_${scene}_$round"
    python3 "$PEERS/bench.py" -n 1 --warmup 0 --timeout 300 -- sh -c \
      "cd '$SC/$scene' && exec '$W' render $scene.glb -o '$LOG/whitted_$scene.exr' --max-depth $depth -q > '$out.line' 2>&1" \
      > "$out.bench"
    echo "$(wall "$out.bench") $(peak "$out.bench")" > "$LOG/whitted_$scene.$round"
    w_mi=w$depth
    peer "mi_llvm_ad_rgb_${scene}_${setting}_${w_mi}_1spp" "$round"
    peer "pov_${scene}_${setting}" "$round"
    A=$(sed -n 1p "$SC/$scene/embree_args.txt")
    (cd "$SC/$scene" && timeout 300 viewer --threads 2 -i "$scene.obj" $A --benchmark 2 10 --legacy) \
      > "$LOG/embree_viewer_$scene.$round.out" 2>&1 || true
    (cd "$SC/$scene" && timeout 300 buildbench --threads 2 -i "$scene.obj" --benchmark_type create_static_static) \
      > "$LOG/embree_buildbench_$scene.$round.out" 2>&1 || true
    "$W" bench "$SC/$scene/$scene.glb" --width "$w" --height "$h" --runs 1 --threads 2 -o "$LOG/bench_${scene}_$round" \
      > "$LOG/bench_${scene}_$round.out" 2>&1 || true
  done
done

# The table: medians over rounds 1..ROUNDS.
python3 - "$LOG" "$ROUNDS" <<'PY'
import glob, json, re, statistics, sys
log, rounds = sys.argv[1], int(sys.argv[2])
def med(v):
    v = [x for x in v if x is not None]
    return statistics.median(v) if v else float("nan")
def pair(name, i):
    try:
        a, b = open(f"{log}/{name}.{i}").read().split()
        return float(a), float(b)
    except (OSError, ValueError):
        return None, None
def grep(path, pattern):
    try:
        m = re.findall(pattern, open(path).read())
        return float(m[-1]) if m else None
    except OSError:
        return None
print("| scene | whitted s | Mitsuba LLVM s | Mitsuba / whitted | POV-Ray s | POV-Ray / whitted | whitted render s | whitted BVH s | Embree build s | whitted BVH / Embree's | whitted primary Mrays/s | Embree viewer Mrays/s | whitted / Embree primary | whitted peak MiB | Mitsuba peak MiB |")
print("|---|" + "---:|" * 14)
for scene, setting, depth in [("engine", "local", 0), ("big", "local", 0), ("cornell", "recursive", 5)]:
    R = range(1, rounds + 1)
    w = [pair(f"whitted_{scene}", i) for i in R]
    mi = [pair(f"mi_llvm_ad_rgb_{scene}_{setting}_w{depth}_1spp", i) for i in R]
    pov = [pair(f"pov_{scene}_{setting}", i) for i in R]
    render = [grep(f"{log}/whitted_{scene}_{i}.line", r"render ([0-9.]+) s") for i in R]
    bvh = [grep(f"{log}/whitted_{scene}_{i}.line", r"BVH ([0-9.]+) ms") for i in R]
    bvh = [b / 1e3 if b is not None else grep(f"{log}/whitted_{scene}_{i}.line", r"BVH ([0-9.]+) s;") for b in bvh]
    ebuild = [grep(f"{log}/embree_buildbench_{scene}.{i}.out", r"primitives, [0-9]+ objects, ([0-9.e-]+) s") for i in R]
    eview = [grep(f"{log}/embree_viewer_{scene}.{i}.out", r"BENCHMARK_RENDER_MRAYPS_AVG ([0-9.]+)") for i in R]
    prim = []
    for i in R:
        try:
            b = json.load(open(f"{log}/bench_{scene}_{i}/bench.json"))["scenes"][0]
            prim.append([p for p in b["primary"] if p["threads"] == 2][0]["mrays_per_s"])
        except (OSError, KeyError, IndexError, ValueError):
            prim.append(None)
    ws, mis, povs = med([a for a, _ in w]), med([a for a, _ in mi]), med([a for a, _ in pov])
    row = [scene, f"{ws:.2f}", f"{mis:.2f}", f"{mis / ws:.2f}", f"{povs:.2f}", f"{povs / ws:.2f}",
           f"{med(render):.3f}", f"{med(bvh):.3f}", f"{med(ebuild):.3f}", f"{med(bvh) / med(ebuild):.2f}",
           f"{med(prim):.1f}", f"{med(eview):.1f}", f"{med(prim) / med(eview):.2f}",
           f"{med([b for _, b in w]):.0f}", f"{med([b for _, b in mi]):.0f}"]
    print("| " + " | ".join(row) + " |")
print(f"\n{rounds} rounds after a warm-up round, medians; logs in {log}")
PY
