#!/usr/bin/env bash
# The picture of docs/models.md's ambient occlusion: scenes/cornell.gltf at 16 spp, left
# the ambient layer with the constant term, middle with --ambient occlusion, right the
# occlusion layer itself (the ambient layers scaled by 8 to show; the scene's ambient is
# 0.05), into docs/images/occlusion.png. Needs oiiotool (openimageio-tools).
# Usage: docs/occlusion.sh [OUT.png]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-$root/docs/images/occlusion.png}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cargo build --release -q --manifest-path "$root/Cargo.toml"
whitted="$root/target/release/whitted"
scene="$root/scenes/cornell.gltf"
"$whitted" render "$scene" --spp 16 --width 480 --height 360 --aov ambient -o "$tmp/constant.exr" -q
"$whitted" render "$scene" --spp 16 --width 480 --height 360 --ambient occlusion --aov ambient,occlusion \
  -o "$tmp/occluded.exr" -q
layer() { oiiotool "$1" --ch "$2.R,$2.G,$2.B" --chnames R,G,B --mulc 8 --colorconvert linear sRGB -o "$3"; }
layer "$tmp/constant.exr" ambient "$tmp/a.png"
layer "$tmp/occluded.exr" ambient "$tmp/b.png"
oiiotool "$tmp/occluded.exr" --ch occlusion,occlusion,occlusion --chnames R,G,B --colorconvert linear sRGB -o "$tmp/c.png"
oiiotool "$tmp/a.png" "$tmp/b.png" "$tmp/c.png" --mosaic:pad=8 3x1 -o "$out"
echo "$out"
