#!/usr/bin/env bash
# Reruns the studies behind docs/error-vs-time.md into docs/study/<scene>/, then the
# seed check of its "Sobol is the default" paragraph (cmj against sobol over seeds 2, 3
# and 4, to 32 spp, one timed run each) into target/study-seeds/, then the analytic
# sphere's tessellation floor (a 256-spp render against the closed form). Usage:
#
#   docs/study.sh            all of it (about 8 min on a 2-core machine)
#   docs/study.sh --seeds    the seed check only
#
# Errors depend only on the scene, the settings and the seed, so a rerun gives the same
# errors; times move with the machine. After a rerun, refresh the doc's tables from the
# new study.json files with
#
#   WHITTED_UPDATE_DOCS=1 cargo test --release -p whitted-analysis --test docs_study
#
# (without the variable that test fails when a table and its study.json disagree), then
# reread the prose: it quotes the tables. Nothing else needs running while it times.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q
w=target/release/whitted
if [ "${1:-}" != "--seeds" ]; then
  "$w" study scenes/cornell.gltf -o docs/study/cornell --reference-spp 512 -q
  "$w" study scenes/shininess.gltf -o docs/study/shininess --reference-spp 512 -q
  "$w" study scenes/mirrors.gltf -o docs/study/mirrors --reference-spp 512 -q
  "$w" study scenes/analytic_sphere.gltf -o docs/study/analytic_sphere --spp 1,2,4,8,16,32,64 -q
fi
for scene in cornell shininess mirrors; do
  for seed in 2 3 4; do
    "$w" study "scenes/$scene.gltf" -o "target/study-seeds/$scene-$seed" --seed "$seed" \
      --reference "docs/study/$scene/reference.exr" --sampler cmj,sobol --spp 1,2,4,8,16,32 \
      --depth 5 --bvh medium --repeats 1 -q
  done
done
# sobol's RMSE over cmj's at each spp above 1, per scene and seed.
python3 - <<'PY'
import json
ratios = []
for scene in ["cornell", "shininess", "mirrors"]:
    for seed in [2, 3, 4]:
        runs = json.load(open(f"target/study-seeds/{scene}-{seed}/study.json"))["runs"]
        rmse = {(r["sampler"], r["spp"]): r["rmse"] for r in runs if r["axis"] == "spp"}
        row = [rmse[("sobol", s)] / rmse[("cmj", s)] for s in [2, 4, 8, 16, 32]]
        ratios += row
        print(f"{scene} seed {seed}: sobol/cmj " + " ".join(f"{r:.3f}" for r in row))
print(f"{len(ratios)} pairs: mean {sum(ratios) / len(ratios):.3f}, min {min(ratios):.3f}, max {max(ratios):.3f}")
PY
# The tessellation floor quoted in scenes/README.md and docs/error-vs-time.md: a 256-spp
# render of the analytic sphere against its closed form (the study's reference.exr).
"$w" render scenes/analytic_sphere.gltf --spp 256 -o target/study-seeds/analytic_sphere_256.exr -q
"$w" diff target/study-seeds/analytic_sphere_256.exr docs/study/analytic_sphere/reference.exr | grep overall
