#!/usr/bin/env bash
# The picture of docs/models.md: scenes/shading.gltf rendered at each `--shading`
# frequency (pixel, vertex, face, top to bottom), 4 spp, into docs/images/shading.png.
# Needs oiiotool (openimageio-tools). Usage: docs/shading.sh [OUT.png]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-$root/docs/images/shading.png}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cargo build --release -q --manifest-path "$root/Cargo.toml"
for f in pixel vertex face; do
  "$root/target/release/whitted" render "$root/scenes/shading.gltf" --shading "$f" --spp 4 \
    --width 480 --height 270 -o "$work/$f.png" -q
done
oiiotool "$work/pixel.png" "$work/vertex.png" "$work/face.png" --mosaic:pad=4 1x3 -o "$out"
echo "$out"
