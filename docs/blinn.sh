#!/usr/bin/env bash
# The picture of docs/models.md's Phong against Blinn-Phong: scenes/blinn.gltf (Phong
# n = 30, Blinn-Phong n = 30, Blinn-Phong n = 120, left to right), 4 spp, into
# docs/images/blinn.png. Usage: docs/blinn.sh [OUT.png]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-$root/docs/images/blinn.png}"
cargo build --release -q --manifest-path "$root/Cargo.toml"
"$root/target/release/whitted" render "$root/scenes/blinn.gltf" --spp 4 -o "$out" -q
echo "$out"
