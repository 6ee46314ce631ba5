#!/usr/bin/env bash
# The pictures of the model switches that have no scene of their own (docs/materials.md,
# docs/models.md, docs/refraction.md), each the same view side by side, 4 spp, 400 pixels
# wide at the scene's aspect:
#   falloff.png        scenes/lights.gltf with its point light given range 3 m:
#                      --falloff none | inverse-square | khr (the window to 0 at 3 m)
#   spot.png           scenes/cornell.gltf with its ceiling light made a spot shining down
#                      (cone 20° to 35°): --spot khr | smoothstep, and |khr - smoothstep|
#                      x 8 (the penumbra, where they differ)
#   brdf.png           scenes/blinn.gltf: classic | --brdf (both at exposure 0: the BRDF
#                      view divides the diffuse by π) | --brdf at --exposure auto
#   glass-shadows.png  scenes/glass.gltf: --glass-shadows attenuate | block
# into docs/images. Needs oiiotool (openimageio-tools). Usage: docs/switches.sh [DIR]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-$root/docs/images}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cargo build --release -q --manifest-path "$root/Cargo.toml"
whitted() { "$root/target/release/whitted" render "$@" --spp 4 -q > /dev/null; }
python3 - "$root/scenes" "$tmp" <<'PY'
import json, math, sys
scenes, tmp = sys.argv[1], sys.argv[2]
doc = json.load(open(scenes + "/lights.gltf"))
doc["extensions"]["KHR_lights_punctual"]["lights"][0]["range"] = 3.0
json.dump(doc, open(tmp + "/ranged.gltf", "w"))
doc = json.load(open(scenes + "/cornell.gltf"))
light = doc["extensions"]["KHR_lights_punctual"]["lights"][0]
light.update(type="spot", spot={"innerConeAngle": math.radians(20), "outerConeAngle": math.radians(35)})
node = [n for n in doc["nodes"] if n.get("name") == "ceiling_light"][0]
node["rotation"] = [-math.sqrt(0.5), 0.0, 0.0, math.sqrt(0.5)]  # -Z turned to -Y: down
json.dump(doc, open(tmp + "/spot.gltf", "w"))
PY
for f in none inverse-square khr; do
  whitted "$tmp/ranged.gltf" --width 400 --height 200 --falloff "$f" -o "$tmp/falloff-$f.png"
done
oiiotool "$tmp/falloff-none.png" "$tmp/falloff-inverse-square.png" "$tmp/falloff-khr.png" --mosaic:pad=6 3x1 \
  -o "$out/falloff.png"
for c in khr smoothstep; do whitted "$tmp/spot.gltf" --width 400 --height 300 --spot "$c" -o "$tmp/spot-$c.exr"; done
for c in khr smoothstep; do oiiotool "$tmp/spot-$c.exr" --ch R,G,B --colorconvert linear sRGB -o "$tmp/spot-$c.png"; done
oiiotool "$tmp/spot-khr.exr" "$tmp/spot-smoothstep.exr" --absdiff --ch R,G,B --mulc 8 --colorconvert linear sRGB \
  -o "$tmp/spot-diff.png"
oiiotool "$tmp/spot-khr.png" "$tmp/spot-smoothstep.png" "$tmp/spot-diff.png" --mosaic:pad=6 3x1 -o "$out/spot.png"
blinn() { whitted "$root/scenes/blinn.gltf" --width 400 --height 188 "$@"; }
blinn -o "$tmp/classic.png"
blinn --brdf --exposure 0 -o "$tmp/brdf.png"
blinn --brdf --exposure auto -o "$tmp/brdf-auto.png"
oiiotool "$tmp/classic.png" "$tmp/brdf.png" "$tmp/brdf-auto.png" --mosaic:pad=6 3x1 -o "$out/brdf.png"
for r in attenuate block; do
  whitted "$root/scenes/glass.gltf" --width 400 --height 250 --glass-shadows "$r" -o "$tmp/glass-$r.png"
done
oiiotool "$tmp/glass-attenuate.png" "$tmp/glass-block.png" --mosaic:pad=6 2x1 -o "$out/glass-shadows.png"
echo "$out/falloff.png $out/spot.png $out/brdf.png $out/glass-shadows.png"
