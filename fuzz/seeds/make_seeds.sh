#!/usr/bin/env bash
# Makes the seed corpora in fuzz/corpus/{gltf,gltf_posed,exr,cli} (run once; the
# minimised corpora are committed, so this is only needed to start afresh).
#   KHRONOS_GIT=/path/to/glTF-Sample-Assets/.git  a git dir of Khronos' sample assets
#     (optional: without it only scenes/*.gltf and their GLBs are seeded)
#   WHITTED=/path/to/whitted  a release binary for the EXR seeds (default: builds one
#     into /tmp/target-fuzz-bin)
set -euo pipefail
fuzz="$(cd "$(dirname "$0")/.." && pwd)"
root="$(cd "$fuzz/.." && pwd)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$fuzz"/corpus/{gltf,gltf_posed,exr,cli}

# --- glTF: the example scenes (the small ones), as .gltf and as .glb ---
g="$fuzz/corpus/gltf"
for f in "$root"/scenes/*.gltf; do
  [ "$(stat -c %s "$f")" -le 131072 ] || continue
  n="$(basename "$f" .gltf)"
  cp "$f" "$g/scene-$n.gltf"
  python3 "$fuzz/seeds/make_glb.py" "$f" "$g/scene-$n.glb"
done

# --- glTF: small Khronos samples, GLB as shipped, embedded .gltf, and packed to .glb ---
if [ -n "${KHRONOS_GIT:-}" ]; then
  k=(git --git-dir="$KHRONOS_GIT")
  for p in Box/glTF-Binary/Box.glb BoxInterleaved/glTF-Binary/BoxInterleaved.glb \
    BoxVertexColors/glTF-Binary/BoxVertexColors.glb BoxAnimated/glTF-Binary/BoxAnimated.glb \
    AnimatedMorphCube/glTF-Binary/AnimatedMorphCube.glb RiggedSimple/glTF-Binary/RiggedSimple.glb \
    SimpleInstancing/glTF-Binary/SimpleInstancing.glb UnlitTest/glTF-Binary/UnlitTest.glb \
    TextureCoordinateTest/glTF-Binary/TextureCoordinateTest.glb BoxTextured/glTF-Binary/BoxTextured.glb \
    Triangle/glTF-Embedded/Triangle.gltf TriangleWithoutIndices/glTF-Embedded/TriangleWithoutIndices.gltf \
    AnimatedTriangle/glTF-Embedded/AnimatedTriangle.gltf SimpleMeshes/glTF-Embedded/SimpleMeshes.gltf \
    SimpleMorph/glTF-Embedded/SimpleMorph.gltf SimpleSkin/glTF-Embedded/SimpleSkin.gltf \
    SimpleSparseAccessor/glTF-Embedded/SimpleSparseAccessor.gltf MultipleScenes/glTF-Embedded/MultipleScenes.gltf \
    Cameras/glTF-Embedded/Cameras.gltf MeshPrimitiveModes/glTF-Embedded/MeshPrimitiveModes.gltf; do
    b="$(basename "$p")"
    "${k[@]}" show "HEAD:Models/$p" > "$g/khr-$b"
    case "$b" in *.gltf) python3 "$fuzz/seeds/make_glb.py" "$g/khr-$b" "$g/khr-${b%.gltf}-packed.glb" ;; esac
  done
  # Separate-file samples packed into one .glb (big textures become a 1x1 PNG).
  for d in AnimatedCube/glTF AnimatedMorphCube/glTF-Quantized InterpolationTest/glTF \
    MorphPrimitivesTest/glTF TextureTransformTest/glTF; do
    mkdir -p "$tmp/$d"
    for f in $("${k[@]}" ls-tree --name-only "HEAD:Models/$d/"); do
      "${k[@]}" show "HEAD:Models/$d/$f" > "$tmp/$d/$f"
    done
    gl="$(ls "$tmp/$d"/*.gltf)"
    python3 "$fuzz/seeds/make_glb.py" "$gl" "$g/khr-$(basename "${gl%.gltf}")-$(basename "$d").glb"
  done
fi

# --- glTF posed: the animated / skinned / morphed ones with a time byte in front ---
for f in "$g"/khr-*Animated* "$g"/khr-*Morph* "$g"/khr-*Skin* "$g"/khr-Rigged* "$g"/khr-Interpolation* "$g"/scene-cornell.glb; do
  [ -f "$f" ] || continue
  b="$(basename "$f")"
  { printf '\x08'; cat "$f"; } > "$fuzz/corpus/gltf_posed/t0.5-$b"    # 8/16 = 0.5 s
  { printf '\x20'; cat "$f"; } > "$fuzz/corpus/gltf_posed/t2.0-$b"    # 32/16 = 2 s
done

# --- EXR: tiny renders in every pixel type, compression and AOV set ---
if [ -z "${WHITTED:-}" ]; then
  (cd "$root" && CARGO_TARGET_DIR=/tmp/target-fuzz-bin cargo build --release -q -p whitted-cli)
  WHITTED=/tmp/target-fuzz-bin/release/whitted
fi
e="$fuzz/corpus/exr"
for c in none rle zip zips piz; do
  "$WHITTED" render "$root/scenes/cornell.gltf" --width 8 --height 6 --exr-compression "$c" -o "$e/f32-$c.exr" -q
  "$WHITTED" render "$root/scenes/cornell.gltf" --width 8 --height 6 --exr-compression "$c" --half -o "$e/f16-$c.exr" -q
done
"$WHITTED" render "$root/scenes/cornell.gltf" --width 8 --height 6 --aov all -o "$e/aov-all-zip.exr" -q
"$WHITTED" render "$root/scenes/cornell.gltf" --width 8 --height 6 --aov all --half --exr-compression piz -o "$e/aov-all-f16-piz.exr" -q
"$WHITTED" render "$root/scenes/cornell.gltf" --width 3 --height 40 --exr-compression rle -o "$e/tall-rle.exr" -q

# --- CLI: realistic command lines, one per file (split on whitespace by the target) ---
c="$fuzz/corpus/cli"
i=0
while IFS= read -r line; do
  [ -n "$line" ] || continue
  i=$((i + 1)); printf '%s' "$line" > "$c/line-$(printf %02d $i)"
done <<'LINES'
render a.gltf --spp 4 --width 64 --exposure -1.5 --background 0.1,0.2,0.3 --time 0.5 --min-throughput 1e-3
render a.glb -o out.exr -o out.png --half --exr-compression piz --aov all
diff a.exr b.exr --fail-above 0.1
study s.gltf --spp 1,2,4 --depth 0,1
compare s.gltf --depths 0,5
bench --generated 1e3
info s.gltf
render --help
--version
LINES
# And one NUL-separated line (arguments with spaces in them).
printf 'render\0my scene.gltf\0--background\0 0.1, 0.2 ,0.3\0-o\0out dir/x.png' > "$c/nul-sep"
echo "seeds: $(ls "$g" | wc -l) gltf, $(ls "$fuzz/corpus/gltf_posed" | wc -l) gltf_posed, $(ls "$e" | wc -l) exr, $(ls "$c" | wc -l) cli"
