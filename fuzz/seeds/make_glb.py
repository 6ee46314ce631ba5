#!/usr/bin/env python3
"""Packs a .gltf (external or data: buffers and images) into a .glb: every buffer into the
one BIN chunk, every image into a buffer view. Images larger than --max-image bytes
become a 1x1 PNG, to keep fuzz seeds small. Usage: make_glb.py IN.gltf OUT.glb [--max-image N]
Run by fuzz/seeds/make_seeds.sh; standard library only."""
import base64, json, os, struct, sys, zlib


def tiny_png():
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    ihdr = struct.pack(">IIBBBBB", 1, 1, 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b"\x00\xff\x80\x40")) + chunk(b"IEND", b"")


def read_uri(uri, base):
    if uri.startswith("data:"):
        return base64.b64decode(uri.split(",", 1)[1])
    from urllib.parse import unquote
    with open(os.path.join(base, unquote(uri)), "rb") as f:
        return f.read()


def main():
    src, dst = sys.argv[1], sys.argv[2]
    max_image = int(sys.argv[sys.argv.index("--max-image") + 1]) if "--max-image" in sys.argv else 16384
    base = os.path.dirname(src)
    doc = json.load(open(src, encoding="utf-8"))
    blob = bytearray()
    offsets = []
    for buf in doc.get("buffers", []):
        data = read_uri(buf["uri"], base) if "uri" in buf else b""
        data = data[: buf["byteLength"]]
        while len(blob) % 8:
            blob.append(0)
        offsets.append(len(blob))
        blob += data
    views = doc.get("bufferViews", [])
    for v in views:
        v["byteOffset"] = v.get("byteOffset", 0) + offsets[v.get("buffer", 0)]
        v["buffer"] = 0
    for img in doc.get("images", []):
        if "uri" not in img:
            continue
        try:
            data = read_uri(img["uri"], base)
        except OSError:
            data = b""
        if len(data) > max_image or not data:
            data, mime = tiny_png(), "image/png"
        else:
            mime = img.get("mimeType") or ("image/png" if data[:4] == b"\x89PNG" else "image/jpeg")
        while len(blob) % 4:
            blob.append(0)
        views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data)})
        blob += data
        del img["uri"]
        img["bufferView"] = len(views) - 1
        img["mimeType"] = mime
    if views:
        doc["bufferViews"] = views
    while len(blob) % 4:
        blob.append(0)
    doc["buffers"] = [{"byteLength": len(blob)}] if blob else []
    if not doc["buffers"]:
        del doc["buffers"]
    js = json.dumps(doc, separators=(",", ":")).encode()
    js += b" " * (-len(js) % 4)
    out = bytearray(b"glTF" + struct.pack("<II", 2, 0))
    out += struct.pack("<I", len(js)) + b"JSON" + js
    if blob:
        out += struct.pack("<I", len(blob)) + b"BIN\x00" + blob
    out[8:12] = struct.pack("<I", len(out))
    open(dst, "wb").write(out)


main()
