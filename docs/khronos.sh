#!/usr/bin/env bash
# Khronos sample models beside their reference screenshots, for docs/materials.md: each
# model is rendered by whitted (its own camera if it has one, else a framing camera; no
# image-based light, so metals show the uniform background) left of the screenshot from
# the sample repository. Needs a copy of the glTF-Sample-Assets repository with its
# screenshots (a bare git directory, such as the snapshot of DRx3D/glTF-Sample-Assets-OLD)
# and oiiotool. Usage:
#
#   docs/khronos.sh GIT_DIR [OUT.png]   (default docs/images/khronos.png; about a minute)
#
# The pairs are laid out two to a row in the order of `models` below.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
git_dir="$1"
out="${2:-$root/docs/images/khronos.png}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
models=(AlphaBlendModeTest NormalTangentMirrorTest SpecGlossVsMetalRough TextureTransformMultiTest
  EmissiveStrengthTest UnlitTest MultiUVTest BoxVertexColors)
cargo build --release -q --manifest-path "$root/Cargo.toml"
tiles=()
for m in "${models[@]}"; do
  # File by file: the snapshot lacks some large blobs of other models, which `git
  # archive` of a whole tree refuses.
  git --git-dir="$git_dir" ls-tree -r --name-only HEAD "Models/$m/glTF" "Models/$m/screenshot" |
    while read -r f; do
      mkdir -p "$work/$(dirname "$f")"
      git --git-dir="$git_dir" show "HEAD:$f" > "$work/$f"
    done
  shot=""
  for ext in png jpg; do
    if [ -z "$shot" ] && [ -f "$work/Models/$m/screenshot/screenshot.$ext" ]; then
      shot="$work/Models/$m/screenshot/screenshot.$ext"
    fi
  done
  "$root/target/release/whitted" render "$work/Models/$m/glTF/$m.gltf" --width 320 --height 240 --spp 4 \
    -o "$work/$m.png" -q 2>/dev/null
  oiiotool "$work/$m.png" "$shot" --ch R,G,B --resize 320x240 --mosaic 2x1 -o "$work/$m-pair.png"
  tiles+=("$work/$m-pair.png")
done
oiiotool "${tiles[@]}" --mosaic:pad=4 2x4 -o "$out"
echo "$out"
