#!/usr/bin/env bash
# The benchmark suite behind docs/performance.md: `whitted bench` at 1920x1080 on the
# repository's scenes, the harness's three (../shared/peers/, generated into $SC when
# missing) and generated terrains of 1e3 to 1e7 triangles; then the EXR compressions on
# engine. Results: docs/bench/bench.json and bench.md, docs/bench/exr.md. Usage:
#
#   docs/bench.sh          (about 10 min on a 2-core machine; nothing else should run)
#   RUNS=5 docs/bench.sh
#
# The generated .glb files (240 MB for 1e7 triangles) stay in target/bench/generated/.
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS="${RUNS:-3}"
SC="${SC:-/tmp/peers-scenes}"
PEERS="${PEERS:-$(cd ../shared/peers 2>/dev/null && pwd || true)}"
cargo build --release -q --examples
w=target/release/whitted
harness=()
if [ -f "$PEERS/make_scenes.py" ]; then
  [ -f "$SC/big/big.glb" ] || python3 "$PEERS/make_scenes.py" --out "$SC" >&2
  harness=("$SC/cornell/cornell.glb" "$SC/engine/engine.glb" "$SC/big/big.glb")
else
  echo "bench.sh: no harness at '$PEERS': its scenes are left out" >&2
fi
"$w" bench scenes/cornell.gltf scenes/shininess.gltf scenes/mirrors.gltf "${harness[@]}" \
  --generated 1e3,1e4,1e5,1e6,1e7 --runs "$RUNS" -o target/bench
mkdir -p docs/bench
cp target/bench/bench.json target/bench/bench.md docs/bench/
if [ ${#harness[@]} -gt 0 ]; then
  target/release/examples/exr_bench "$SC/engine/engine.glb" --runs "$RUNS" | tee docs/bench/exr.md
fi
