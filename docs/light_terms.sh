#!/usr/bin/env bash
# The picture of docs/models.md's separate light terms: scenes/light_terms.gltf (4 spp)
# and, from its EXR's per-light layers (`--aov light`), what each of its three lights
# gives: the ambient-only light's ambient term, the diffuse-only light's diffuse term,
# the specular-only light's specular term. Left to right, top to bottom: the beauty,
# light0.ambient, light1.diffuse, light2.specular (linear, shown through the sRGB curve).
# Needs oiiotool (openimageio-tools). Usage: docs/light_terms.sh [OUT.png]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-$root/docs/images/light_terms.png}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cargo build --release -q --manifest-path "$root/Cargo.toml"
"$root/target/release/whitted" render "$root/scenes/light_terms.gltf" --spp 4 --width 480 --height 270 \
  --aov light -o "$work/all.exr" -o "$work/all.png" -q
layer() {
  oiiotool "$work/all.exr" --ch "R=$1.R,G=$1.G,B=$1.B" --colorconvert linear sRGB -d uint8 -o "$work/$1.png"
}
layer light0.ambient
layer light1.diffuse
layer light2.specular
oiiotool "$work/all.png" "$work/light0.ambient.png" "$work/light1.diffuse.png" "$work/light2.specular.png" \
  --mosaic:pad=4 2x2 -o "$out"
echo "$out"
