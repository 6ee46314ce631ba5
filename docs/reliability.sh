#!/usr/bin/env bash
# The measured figures of docs/reliability.md:
#  1. the memory estimate (--max-memory) against the peak each render held (its own
#     VmHWM, printed by `whitted render` beside the estimate), for PNG and EXR outputs,
#     every layer, half precision, and generated terrains of 1 and 4 million triangles;
#  2. how long Ctrl-C and SIGTERM take to end a render (from the signal to the exit,
#     median of 5), and with --partial (the rows under way finish, then the writes).
# Prints markdown tables. Usage: docs/reliability.sh
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cargo build --release -q --manifest-path "$root/Cargo.toml"
whitted="$root/target/release/whitted"
cornell="$root/scenes/cornell.gltf"
"$whitted" bench --generated 1e6,4e6 --runs 1 --width 8 --height 8 --threads 1 -o "$tmp/bench" > /dev/null 2>&1
terrains=("$tmp"/bench/generated/terrain-*.glb)

echo "| render | estimate | peak resident | peak / estimate |"
echo "|---|---|---|---|"
memory() { # label, then the render's arguments
  local label="$1"; shift
  local line
  line="$("$whitted" render "$@" 2>&1 >/dev/null | grep 'memory: peak')"
  # "whitted: memory: peak 342 MiB resident, estimated 460 MiB (--max-memory)"
  python3 - "$label" "$line" <<'EOF'
import re, sys
label, line = sys.argv[1], sys.argv[2]
def mib(text):
    n, unit = text.split()
    return float(n) * (1024 if unit == "GiB" else 1)
m = re.search(r"peak ([\d.]+ \w+) resident, estimated ([\d.]+ \w+)", line)
peak, est = mib(m.group(1)), mib(m.group(2))
print(f"| {label} | {m.group(2)} | {m.group(1)} | {peak / est:.2f} |")
EOF
}
memory "cornell 1024x1024 PNG" "$cornell" --width 1024 --height 1024 -o "$tmp/a.png"
memory "cornell 4096x4096 PNG" "$cornell" --width 4096 --height 4096 -o "$tmp/a.png"
memory "cornell 1024x1024 EXR (default layers)" "$cornell" --width 1024 --height 1024 -o "$tmp/a.exr"
memory "cornell 1024x1024 EXR --aov all" "$cornell" --width 1024 --height 1024 --aov all -o "$tmp/a.exr"
memory "cornell 2048x2048 EXR --aov all --half" "$cornell" --width 2048 --height 2048 --aov all --half -o "$tmp/a.exr"
memory "cornell 2048x2048 EXR and PNG" "$cornell" --width 2048 --height 2048 -o "$tmp/a.exr" -o "$tmp/a.png"
for t in "${terrains[@]}"; do
  memory "$(basename "$t" .glb) 64x64 PNG" "$t" --width 64 --height 64 -o "$tmp/t.png"
done

echo
echo "| signal | render | from the signal to the exit (median of 5) | exit code |"
echo "|---|---|---|---|"
latency() { # signal, label, then the render's arguments
  local signal="$1" label="$2"; shift 2
  python3 - "$signal" "$label" "$whitted" "$@" <<'EOF'
import signal, statistics, subprocess, sys, time
sig, label, cmd = getattr(signal, sys.argv[1]), sys.argv[2], sys.argv[3:]
times, codes = [], set()
for _ in range(5):
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(1.0)
    start = time.perf_counter()
    p.send_signal(sig)
    codes.add(p.wait())
    times.append(time.perf_counter() - start)
print(f"| {sys.argv[1]} | {label} | {1000 * statistics.median(times):.1f} ms | {', '.join(map(str, sorted(codes)))} |")
EOF
}
long=(render "$cornell" --width 640 --height 480 --spp 256 -q)
latency SIGINT "cornell 640x480 at 256 spp, to EXR" "${long[@]}" -o "$tmp/l.exr"
latency SIGTERM "cornell 640x480 at 256 spp, to EXR" "${long[@]}" -o "$tmp/l.exr"
latency SIGINT "the same with --partial (EXR and PNG written)" "${long[@]}" --partial -o "$tmp/p.exr" -o "$tmp/p.png"
