#!/usr/bin/env bash
# Do the features of a Blender user's glTF export render in whitted with Cycles'
# colours and brightness? docs/blender/features.py builds one scene in Blender 3.4 (plain
# Principled dielectrics at roughness 1 and 0.5, a base-colour texture with a
# metallic-roughness map, vertex colours, an alpha-clip leaf, linked duplicates, a metal,
# two glasses, on a ground plane under a point light and a sun, black world), exports it
# as glTF and renders it with Cycles (256 samples, no denoising); whitted renders the
# export (16 spp, black background as Blender's world). At a probe pixel on each
# feature (chosen by features.py from the scene's geometry: probes.tsv) the script
# prints Cycles' direct diffuse light (DiffDir times DiffCol) beside whitted's
# `diffuse` layer, Cycles' direct glossy light (GlossDir times GlossCol) beside
# whitted's `specular` (Phong against GGX: not expected to agree), and Cycles' direct
# transmission, Combined and whitted's beauty. The ratios (w/C) are of the R+G+B sums.
# "sees" is what the camera meets at the probe through the leaf's cut-outs, "lit by" the
# lights that reach it (and, when different, those that would if the leaf were opaque).
# "Lambert/Burley" is what w/C of the diffuse light should be if whitted's Lambertian
# diffuse is right: Cycles 3.4's Principled diffuse is Burley's (Disney's, with its
# retro-reflection), which differs from Lambert's at grazing light or view (probes.tsv's
# `lambert`, computed by features.py from the geometry).
# It writes side-by-side PNGs (Cycles left, whitted right, both at 0 EV, sRGB, clamped,
# scaled 3x): side_combined.png (Combined | whitted's PNG), side_diffuse.png,
# side_glossy.png; probes.png (Cycles' Combined with a red box at each probe) and
# ratio_diffuse.png (whitted's diffuse over Cycles', mid grey where they agree); and
# features.gltf.json, the export's JSON chunk, indented, to read what Blender wrote.
# Needs blender (Debian's, 3.4) and oiiotool (openimageio-tools); installs them when
# missing (as root). Usage:
#
#   docs/blender_features.sh [OUT_DIR [W H]]   (default /tmp/whitted-blender-features,
#                                               200x150; about 45 s and the build)
#
# WHITTED=path/to/whitted uses that binary instead of building this tree's.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-/tmp/whitted-blender-features}"
w="${2:-200}"
h="${3:-150}"
mkdir -p "$out"
need=()
command -v blender >/dev/null || need+=(blender)
command -v oiiotool >/dev/null || need+=(openimageio-tools)
if [ ${#need[@]} -gt 0 ]; then
  echo "blender_features.sh: installing ${need[*]}" >&2
  apt-get update -qq >&2 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${need[@]}" >&2
fi
blender -b --factory-startup --python "$root/docs/blender/features.py" -- "$out" "$w" "$h" > "$out/blender.log" 2>&1 ||
  { tail -5 "$out/blender.log" >&2; exit 1; }
# What the exporter said (it warns, e.g., when one texture is read through two nodes).
grep -E '\| (WARNING|ERROR):' "$out/blender.log" | grep -v Draco | sed 's/^/blender: /' >&2 || true
python3 - "$out/features.glb" "$out/features.gltf.json" <<'PY'
import json, struct, sys
data = open(sys.argv[1], "rb").read()
length, kind = struct.unpack_from("<II", data, 12)  # the first chunk: JSON
assert kind == 0x4E4F534A
json.dump(json.loads(data[20:20 + length]), open(sys.argv[2], "w"), indent=1)
PY
if [ -z "${WHITTED:-}" ]; then
  cargo build --release -q --manifest-path "$root/Cargo.toml"
  WHITTED="$root/target/release/whitted"
fi

# An 8-bit sRGB-encoded PNG of the linear channels $2 (renamed R,G,B) of $1, times the same
# channels $3 of $1 when given, into $4.
png() {
  if [ -n "$3" ]; then
    oiiotool "$1" --ch "$2" --chnames R,G,B "$1" --ch "$3" --chnames R,G,B --mul \
      --colorconvert linear sRGB -d uint8 -o "$4"
  else
    oiiotool "$1" --ch "$2" --chnames R,G,B --colorconvert linear sRGB -d uint8 -o "$4"
  fi
}
rgb() { echo "ViewLayer.$1.R,ViewLayer.$1.G,ViewLayer.$1.B"; }
png "$out/cycles.exr" "$(rgb Combined)" "" "$out/cycles.png"

cmd=("$WHITTED" render "$out/features.glb" --width "$w" --height "$h" --spp 16
  --background 0 --exposure 0 -o "$out/whitted.exr" -o "$out/whitted.png" -q)
if ! "${cmd[@]}" > "$out/whitted.log" 2>&1; then
  echo "whitted failed: ${cmd[*]}" >&2
  cat "$out/whitted.log" >&2
  exit 1
fi
sed 's/^/whitted: /' "$out/whitted.log" >&2

big=$((3 * w))x$((3 * h))
side() {  # side PNG $1 from Cycles PNG $2 and whitted PNG $3
  oiiotool "$2" "$3" --mosaic:pad=4 2x1 --resize:filter=box "$((6 * w + 12))x$((3 * h))" -o "$out/$1"
}
png "$out/cycles.exr" "$(rgb DiffDir)" "$(rgb DiffCol)" "$out/cycles_diffuse.png"
png "$out/cycles.exr" "$(rgb GlossDir)" "$(rgb GlossCol)" "$out/cycles_glossy.png"
png "$out/whitted.exr" diffuse.R,diffuse.G,diffuse.B "" "$out/whitted_diffuse.png"
png "$out/whitted.exr" specular.R,specular.G,specular.B "" "$out/whitted_specular.png"
# whitted's diffuse over Cycles', per channel, as ratio/2 (so mid grey, 128, is 1; black
# where either is 0 or the ratio is below 1/255; white at 2 or more), no sRGB curve.
oiiotool "$out/cycles.exr" --ch "$(rgb DiffDir)" --chnames R,G,B "$out/cycles.exr" --ch "$(rgb DiffCol)" \
  --chnames R,G,B --mul -o "$out/cycles_diffuse.exr"
oiiotool "$out/whitted.exr" --ch diffuse.R,diffuse.G,diffuse.B --chnames R,G,B "$out/cycles_diffuse.exr" --div \
  --fixnan black --mulc 0.5 -d uint8 --resize:filter=box "$big" -o "$out/ratio_diffuse.png"
side side_combined.png "$out/cycles.png" "$out/whitted.png"
side side_diffuse.png "$out/cycles_diffuse.png" "$out/whitted_diffuse.png"
side side_glossy.png "$out/cycles_glossy.png" "$out/whitted_specular.png"
boxes=()
while IFS=$'\t' read -r _ x y _; do
  boxes+=(--box:color=1,0,0 "$((3 * x)),$((3 * y)),$((3 * x + 2)),$((3 * y + 2))")
done < "$out/probes.tsv"
oiiotool "$out/cycles.png" --resize:filter=box "$big" "${boxes[@]}" -o "$out/probes.png"

# Every pixel of the channels the table needs, in this order (a float TIFF keeps it; an
# EXR would sort them by name), one text dump a file.
oiiotool "$out/cycles.exr" --ch "$(rgb DiffDir),$(rgb DiffCol),$(rgb GlossDir),$(rgb GlossCol),$(rgb TransDir),$(rgb TransCol),$(rgb Combined)" \
  -d float -o "$out/cycles_probe.tif"
oiiotool "$out/whitted.exr" --ch diffuse.R,diffuse.G,diffuse.B,specular.R,specular.G,specular.B,R,G,B \
  -d float -o "$out/whitted_probe.tif"
oiiotool --dumpdata "$out/cycles_probe.tif" > "$out/cycles_probe.txt"
oiiotool --dumpdata "$out/whitted_probe.tif" > "$out/whitted_probe.txt"
python3 - "$out" <<'PY'
import re
import sys

out = sys.argv[1]


def pixels(path):
    px = {}
    for line in open(path):
        m = re.match(r"\s*Pixel \((\d+), (\d+)\): (.*)", line)
        if m:
            px[int(m[1]), int(m[2])] = [float(v) for v in m[3].split()]
    return px


cyc, wht = pixels(out + "/cycles_probe.txt"), pixels(out + "/whitted_probe.txt")
f = lambda v: " ".join(f"{x:.4f}" for x in v)


def ratio(ours, theirs):
    if sum(theirs) < 1e-4:
        return "Cycles 0" if sum(ours) >= 1e-4 else "both 0"
    return f"{sum(ours) / sum(theirs):.3f}"


print("| # | feature (probe) | pixel | sees | lit by | Cycles diffuse R G B | whitted diffuse R G B"
      " | w/C | Lambert/Burley | Cycles glossy R G B | whitted specular R G B | w/C"
      " | Cycles trans. R G B | Cycles Combined R G B | whitted beauty R G B | w/C |")
print("|---" * 16 + "|")
for i, line in enumerate(open(out + "/probes.tsv"), 1):
    label, x, y, obj, seen, clean, lit_opaque, through, lit, lambert = line.rstrip("\n").split("\t")
    c, o = cyc[int(x), int(y)], wht[int(x), int(y)]
    prod = lambda a, b: [c[a + k] * c[b + k] for k in range(3)]
    diff, gloss, trans, comb = prod(0, 3), prod(6, 9), prod(12, 15), c[18:21]
    if seen != obj:
        label += f" (opaque, the camera sees {seen})"
    if clean == "edge":
        label += " (EDGE: the pixel's neighbours see another surface)"
    elif clean != "yes":
        label += " (SHADOW EDGE: a neighbour is lit by other lights)"
    if lit != lit_opaque:
        lit += f" (opaque: {lit_opaque})"
    expect = "-" if lambert == "-" else f"{1 / float(lambert):.3f}"
    print(f"| {i} | {label} | ({x}, {y}) | {through} | {lit} | {f(diff)} | {f(o[0:3])} | {ratio(o[0:3], diff)}"
          f" | {expect} | {f(gloss)} | {f(o[3:6])} | {ratio(o[3:6], gloss)} | {f(trans)}"
          f" | {f(comb)} | {f(o[6:9])} | {ratio(o[6:9], comb)} |")
PY
