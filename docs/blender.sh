#!/usr/bin/env bash
# Does a Blender export render as Cycles renders it? docs/blender/plane.py builds a
# plane under a 400 W point light in Blender 3.4, exports it as glTF and renders it with
# Cycles; whitted renders the export; the script prints, at a few pixels, Cycles'
# direct diffuse light (its DiffDir pass times DiffCol) beside whitted's `diffuse`
# layer, and the glossy beside whitted's `specular` (Phong against GGX: not expected to
# agree). docs/materials.md quotes its output. Needs blender (Debian's, 3.4) and
# oiiotool (openimageio-tools); installs them when missing (as root). Usage:
#
#   docs/blender.sh [OUT_DIR]      (default /tmp/whitted-blender; about 30 s)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-/tmp/whitted-blender}"
mkdir -p "$out"
need=()
command -v blender >/dev/null || need+=(blender)
command -v oiiotool >/dev/null || need+=(openimageio-tools)
if [ ${#need[@]} -gt 0 ]; then
  echo "blender.sh: installing ${need[*]}" >&2
  apt-get update -qq >&2 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${need[@]}" >&2
fi
blender -b --factory-startup --python "$root/docs/blender/plane.py" -- "$out" > "$out/blender.log" 2>&1 ||
  { tail -5 "$out/blender.log" >&2; exit 1; }
cargo build --release -q --manifest-path "$root/Cargo.toml"
"$root/target/release/whitted" render "$out/plane.glb" --width 64 --height 64 --spp 16 -o "$out/whitted.exr" -q
# The values of channels $2 (comma-separated; printed in that order) of
# pixel ($3, $4) of file $1.
px() {
  oiiotool "$1" --ch "$2" --cut "1x1+$3+$4" -o "$out/px.exr" >/dev/null
  oiiotool --dumpdata "$out/px.exr" | sed -n 's/.*Pixel (0, 0): //p'
}
echo "| pixel | Cycles diffuse R G B | whitted diffuse R G B | whitted / Cycles | Cycles glossy R | whitted specular R |"
echo "|---|---|---|---|---|---|"
for p in "32 32" "10 50" "40 20" "5 5" "55 12"; do
  read -r x y <<< "$p"
  c=$(px "$out/cycles.exr" "ViewLayer.DiffCol.R,ViewLayer.DiffCol.G,ViewLayer.DiffCol.B,ViewLayer.DiffDir.R,ViewLayer.DiffDir.G,ViewLayer.DiffDir.B,ViewLayer.GlossCol.R,ViewLayer.GlossDir.R" "$x" "$y")
  w=$(px "$out/whitted.exr" "diffuse.R,diffuse.G,diffuse.B,specular.R" "$x" "$y")
  python3 - "$x" "$y" "$c" "$w" <<'PY'
import sys
x, y = sys.argv[1:3]
c = [float(v) for v in sys.argv[3].split()]
w = [float(v) for v in sys.argv[4].split()]
cycles = [c[i] * c[3 + i] for i in range(3)]
ours = w[:3]
ratio = sum(ours) / sum(cycles)
f = lambda v: " ".join(f"{x:.4f}" for x in v)
print(f"| ({x}, {y}) | {f(cycles)} | {f(ours)} | {ratio:.4f} | {c[6] * c[7]:.4f} | {w[3]:.4f} |")
PY
done
