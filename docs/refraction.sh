#!/usr/bin/env bash
# The pictures of docs/refraction.md: scenes/glass.gltf at 4 spp (docs/images/glass.png)
# and `whitted compare` of it at depths 0 and 5 (docs/images/glass-compare.png), with the
# counters the page quotes (refraction rays and total internal reflections, from the EXR
# header, for the whole scene and for the sphere alone).
# Usage: docs/refraction.sh [IMAGES_DIR]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-$root/docs/images}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cargo build --release -q --manifest-path "$root/Cargo.toml"
whitted="$root/target/release/whitted"
"$whitted" render "$root/scenes/glass.gltf" --spp 4 -o "$out/glass.png" -o "$tmp/glass.exr" -q
"$whitted" compare "$root/scenes/glass.gltf" -o "$tmp/compare" -q | grep -i "of the light"
cp "$tmp/compare/compare.png" "$out/glass-compare.png"
# The sphere alone: the scene without its cube node.
python3 - "$root/scenes/glass.gltf" "$tmp/sphere.gltf" <<'PY'
import json, sys
doc = json.load(open(sys.argv[1]))
cube = [n.get("name") for n in doc["nodes"]].index("glass_cube")
doc["scenes"][0]["nodes"] = [i for i in doc["scenes"][0]["nodes"] if i != cube]
json.dump(doc, open(sys.argv[2], "w"))
PY
"$whitted" render "$tmp/sphere.gltf" -o "$tmp/sphere.exr" -q > /dev/null
"$whitted" render "$root/scenes/glass.gltf" -o "$tmp/glass1.exr" -q > /dev/null
for f in glass1 sphere; do
  python3 - "$tmp/$f.exr" "$f" <<'PY'
import re, sys
head = open(sys.argv[1], "rb").read(1 << 16)
def count(name):
    m = re.search(name.encode() + rb"\x00string\x00....([0-9]+)", head, re.S)
    return m.group(1).decode()
print(f"{sys.argv[2]}: {count('whitted/refractionRays')} refraction rays, "
      f"{count('whitted/totalInternalReflections')} total internal reflections (1 spp)")
PY
done
echo "$out/glass.png $out/glass-compare.png"
