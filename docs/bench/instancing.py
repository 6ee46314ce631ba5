# A UV sphere of about 2*S*R triangles instanced N times on a grid with EXT_mesh_gpu_instancing,
# for the flattening costs in docs/materials.md. Usage: python3 docs/bench/instancing.py S R N OUT.gltf
# (docs/materials.md: 100 50 N for N = 1, 100, 400; then `whitted render OUT.gltf --width 640
# --height 360` under /usr/bin/time -v).
import json, math, struct, sys, base64
S, R, N = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
out = sys.argv[4]
pos = []; idx = []
for j in range(R + 1):
    th = math.pi * j / R
    for i in range(S + 1):
        ph = 2 * math.pi * i / S
        pos += [math.sin(th) * math.cos(ph) * 0.4, math.cos(th) * 0.4, math.sin(th) * math.sin(ph) * 0.4]
for j in range(R):
    for i in range(S):
        a = j * (S + 1) + i; b = a + S + 1
        idx += [a, b, a + 1, a + 1, b, b + 1]
side = math.ceil(math.sqrt(N))
tr = []
for k in range(N):
    tr += [float(k % side), 0.0, float(k // side)]
blob = struct.pack(f"<{len(pos)}f", *pos) + struct.pack(f"<{len(idx)}I", *idx) + struct.pack(f"<{len(tr)}f", *tr)
nv = len(pos) // 3
g = {"asset": {"version": "2.0"}, "extensionsUsed": ["EXT_mesh_gpu_instancing"], "scene": 0,
     "scenes": [{"nodes": [0, 1]}],
     "nodes": [{"mesh": 0, "extensions": {"EXT_mesh_gpu_instancing": {"attributes": {"TRANSLATION": 2}}}},
               {"camera": 0, "translation": [side / 2, side * 0.8, side * 1.6], "rotation": [-0.2588, 0, 0, 0.9659]}],
     "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}}],
     "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
     "accessors": [{"bufferView": 0, "componentType": 5126, "count": nv, "type": "VEC3", "min": [-0.4] * 3, "max": [0.4] * 3},
                   {"bufferView": 1, "componentType": 5125, "count": len(idx), "type": "SCALAR"},
                   {"bufferView": 2, "componentType": 5126, "count": N, "type": "VEC3"}],
     "bufferViews": [{"buffer": 0, "byteLength": len(pos) * 4}, {"buffer": 0, "byteOffset": len(pos) * 4, "byteLength": len(idx) * 4},
                     {"buffer": 0, "byteOffset": len(pos) * 4 + len(idx) * 4, "byteLength": len(tr) * 4}],
     "buffers": [{"byteLength": len(blob), "uri": out.split('/')[-1] + ".bin"}]}
open(out + ".bin", "wb").write(blob)
json.dump(g, open(out, "w"))
print(f"{len(idx)//3} triangles x {N} instances = {len(idx)//3*N}")
