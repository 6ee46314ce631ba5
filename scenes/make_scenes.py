#!/usr/bin/env python3
"""Write the whitted example scenes as self-contained text glTF 2.0 files.

    python3 scenes/make_scenes.py        # writes scenes/*.gltf next to this script
    python3 scenes/make_scenes.py -v     # also prints where key points land on screen

Standard library only.  The output is deterministic (same bytes every run).

Conventions (see scenes/README.md):
  * meters, +Y up, right-handed, as glTF; cameras look down their local -Z;
  * lights: KHR_lights_punctual, point/spot intensity in candela, directional in
    lux; whitted uses I = color * intensity / d^2 (no 1/pi);
  * every material has pbrMetallicRoughness plus the Phong parameters that
    whitted actually uses in extras.whitted_phong (ka, kd, ks, shininess, kr);
  * scenes[0].extras.whitted = {ambient, background, width, height}.

Every file is checked while it is built: triangle winding agrees with the vertex
normals (counter-clockwise seen from the front), normals are unit length, sphere
normals point outward, box walls face into the box, the mirror box is closed, and a
list of key points of each scene must project inside the camera's frame.
"""

import base64
import json
import math
import os
import re
import struct
import sys

GENERATOR = "whitted scenes/make_scenes.py"
OUT_DIR = os.path.dirname(os.path.abspath(__file__))
VERBOSE = "-v" in sys.argv[1:]

ARRAY_BUFFER = 34962
ELEMENT_ARRAY_BUFFER = 34963
FLOAT = 5126
UNSIGNED_SHORT = 5123
UNSIGNED_INT = 5125

SPHERE_SEGMENTS = 48
SPHERE_RINGS = 24

X = (1.0, 0.0, 0.0)
Y = (0.0, 1.0, 0.0)
Z = (0.0, 0.0, 1.0)
NEG_X = (-1.0, 0.0, 0.0)
NEG_Y = (0.0, -1.0, 0.0)
NEG_Z = (0.0, 0.0, -1.0)


# --------------------------------------------------------------------------
# small vector / quaternion helpers


def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def mul(a, s):
    return (a[0] * s, a[1] * s, a[2] * s)


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def length(a):
    return math.sqrt(dot(a, a))


def normalize(a):
    n = length(a)
    assert n > 0.0, a
    return (a[0] / n, a[1] / n, a[2] / n)


def clean(x, digits=9):
    """Round for readable JSON; never emit -0.0."""
    r = round(x, digits)
    if r == 0.0:
        return 0.0
    if r == int(r) and abs(r) < 1e6:
        return float(int(r))
    return r


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


def short_f32(x):
    """Shortest decimal that parses back to the same float32 as x."""
    target = f32(x)
    for digits in range(1, 10):
        v = float("%.*g" % (digits, target))
        if f32(v) == target:
            return clean(v, 12)
    return target


def quat_from_basis(bx, by, bz):
    """Unit quaternion (x, y, z, w) of the rotation whose matrix columns are bx, by, bz."""
    m00, m01, m02 = bx[0], by[0], bz[0]
    m10, m11, m12 = bx[1], by[1], bz[1]
    m20, m21, m22 = bx[2], by[2], bz[2]
    tr = m00 + m11 + m22
    if tr > 0.0:
        s = math.sqrt(tr + 1.0) * 2.0
        q = ((m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s, 0.25 * s)
    elif m00 > m11 and m00 > m22:
        s = math.sqrt(1.0 + m00 - m11 - m22) * 2.0
        q = (0.25 * s, (m01 + m10) / s, (m02 + m20) / s, (m21 - m12) / s)
    elif m11 > m22:
        s = math.sqrt(1.0 + m11 - m00 - m22) * 2.0
        q = ((m01 + m10) / s, 0.25 * s, (m12 + m21) / s, (m02 - m20) / s)
    else:
        s = math.sqrt(1.0 + m22 - m00 - m11) * 2.0
        q = ((m02 + m20) / s, (m12 + m21) / s, 0.25 * s, (m10 - m01) / s)
    n = math.sqrt(sum(c * c for c in q))
    q = tuple(c / n for c in q)
    if q[3] < 0.0:
        q = tuple(-c for c in q)
    return q


def quat_rotate(q, v):
    u = (q[0], q[1], q[2])
    w = q[3]
    t = mul(cross(u, v), 2.0)
    return add(add(v, mul(t, w)), cross(u, t))


def quat_axis_angle(axis, degrees):
    a = normalize(axis)
    h = math.radians(degrees) / 2.0
    s = math.sin(h)
    return (a[0] * s, a[1] * s, a[2] * s, math.cos(h))


def quat_mul(a, b):
    """The rotation `a` after `b` (Hamilton product, (x, y, z, w))."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def look_rotation(forward, up=Y):
    """Rotation that maps local -Z to `forward` and local +Y as close as possible to `up`."""
    f = normalize(forward)
    bz = mul(f, -1.0)
    bx = normalize(cross(up, bz))
    by = cross(bz, bx)
    q = quat_from_basis(bx, by, bz)
    assert length(sub(quat_rotate(q, NEG_Z), f)) < 1e-9
    return q


def stored_quat(q):
    """The quaternion exactly as it is written to the file."""
    return [clean(c) for c in q]


# --------------------------------------------------------------------------
# geometry (all meshes are indexed triangle lists with per-vertex normals)


class Geometry:
    def __init__(self, positions, normals, indices):
        self.positions = positions
        self.normals = normals
        self.indices = indices
        self.check()

    def check(self):
        assert len(self.positions) == len(self.normals)
        assert len(self.indices) % 3 == 0
        for n in self.normals:
            assert abs(length(n) - 1.0) < 1e-9, n
        for t in range(0, len(self.indices), 3):
            ia, ib, ic = self.indices[t : t + 3]
            a, b, c = self.positions[ia], self.positions[ib], self.positions[ic]
            face = cross(sub(b, a), sub(c, a))
            assert length(face) > 1e-12, "degenerate triangle"
            avg = add(add(self.normals[ia], self.normals[ib]), self.normals[ic])
            # counter-clockwise as seen from the side the normals point to
            assert dot(face, avg) > 0.0, "triangle winding disagrees with its normals"


def merge(*geoms):
    pos, nrm, idx = [], [], []
    for g in geoms:
        base = len(pos)
        pos += g.positions
        nrm += g.normals
        idx += [base + i for i in g.indices]
    return Geometry(pos, nrm, idx)


def quad(center, normal, tangent, half_u, half_v):
    """Rectangle centred at `center`, facing `normal`, `half_u` along `tangent`, `half_v`
    along normal x tangent.  Two triangles, counter-clockwise seen from the front."""
    n = normalize(normal)
    t = normalize(tangent)
    assert abs(dot(n, t)) < 1e-12
    u = mul(t, half_u)
    v = mul(cross(n, t), half_v)
    corners = [
        sub(sub(center, u), v),
        sub(add(center, u), v),
        add(add(center, u), v),
        add(sub(center, u), v),
    ]
    return Geometry(corners, [n] * 4, [0, 1, 2, 0, 2, 3])


def box(half, center=(0.0, 0.0, 0.0)):
    """Axis-aligned box (half extents `half`, a number for a cube), outward normals,
    24 vertices."""
    h = (half, half, half) if isinstance(half, (int, float)) else tuple(half)
    faces = [(0, 1), (1, 2), (2, 0)]  # (normal axis, tangent axis)
    geoms = []
    for ax, tx in faces:
        for sign in (1.0, -1.0):
            n = tuple(sign if k == ax else 0.0 for k in range(3))
            t = tuple(1.0 if k == tx else 0.0 for k in range(3))
            other = 3 - ax - tx
            g = quad(add(center, mul(n, h[ax])), n, t, h[tx], h[other])
            for p in g.positions:
                assert dot(sub(p, center), n) > 0.0  # faces outward
                assert all(abs(abs(p[k] - center[k]) - h[k]) < 1e-12 for k in range(3))
            geoms.append(g)
    return merge(*geoms)


def check_closed(geom):
    """Assert that `geom` is a closed, consistently wound surface and return its signed
    volume (positive when the normals face outward, negative when inward).  Vertices are
    compared by their float32 values, as stored: every directed edge must occur exactly
    once and its reverse exactly once, so neighbouring triangles share both corners of
    every edge exactly and run it in opposite directions."""
    key = [tuple(f32(c) for c in p) for p in geom.positions]
    edges = {}
    volume = 0.0
    for t in range(0, len(geom.indices), 3):
        tri = [key[i] for i in geom.indices[t : t + 3]]
        for k in range(3):
            e = (tri[k], tri[(k + 1) % 3])
            assert e[0] != e[1] and e not in edges, "edge used twice in one direction"
            edges[e] = True
        volume += dot(tri[0], cross(tri[1], tri[2])) / 6.0
    for a, b in edges:
        assert (b, a) in edges, "open edge %s - %s" % (a, b)
    return volume


def uv_sphere(radius, segments=SPHERE_SEGMENTS, rings=SPHERE_RINGS):
    """UV sphere centred at the origin: one vertex per pole, rings-1 rings of
    `segments` vertices, smooth outward normals."""
    pos, nrm = [], []

    def vertex(n):
        nrm.append(n)
        pos.append(mul(n, radius))

    vertex(Y)  # 0: north pole
    for i in range(1, rings):
        theta = math.pi * i / rings
        st, ct = math.sin(theta), math.cos(theta)
        for j in range(segments):
            phi = 2.0 * math.pi * j / segments
            vertex(normalize((st * math.cos(phi), ct, -st * math.sin(phi))))
    vertex(NEG_Y)  # last: south pole
    south = len(pos) - 1

    def ring(i, j):  # i in 1..rings-1
        return 1 + (i - 1) * segments + (j % segments)

    idx = []
    for j in range(segments):
        idx += [0, ring(1, j), ring(1, j + 1)]
    for i in range(1, rings - 1):
        for j in range(segments):
            a, b = ring(i, j), ring(i, j + 1)
            c, d = ring(i + 1, j), ring(i + 1, j + 1)
            idx += [a, c, d, a, d, b]
    for j in range(segments):
        idx += [south, ring(rings - 1, j + 1), ring(rings - 1, j)]
    g = Geometry(pos, nrm, idx)
    for p, n in zip(g.positions, g.normals):
        assert dot(p, n) > 0.0 and abs(length(p) - radius) < 1e-9  # outward
    return g


def checker_floor(x0, x1, z0, z1, tile):
    """Two geometries (light and dark tiles) covering [x0,x1] x [z0,z1] at y = 0."""
    nx = int(round((x1 - x0) / tile))
    nz = int(round((z1 - z0) / tile))
    light, dark = [], []
    for i in range(nx):
        for k in range(nz):
            c = (x0 + (i + 0.5) * tile, 0.0, z0 + (k + 0.5) * tile)
            q = quad(c, Y, X, tile / 2.0, tile / 2.0)
            (light if (i + k) % 2 == 0 else dark).append(q)
    return merge(*light), merge(*dark)


# --------------------------------------------------------------------------
# glTF document builder


def color3(c):
    if isinstance(c, (int, float)):
        return [float(c)] * 3
    return [float(v) for v in c]


def phong_value(c):
    """A number when all three channels are equal, else [r, g, b]."""
    c3 = color3(c)
    if c3[0] == c3[1] == c3[2]:
        return clean(c3[0])
    return [clean(v) for v in c3]


class Gltf:
    def __init__(self, name):
        self.name = name
        self.bin = bytearray()
        self.buffer_views = []
        self.accessors = []
        self.meshes = []
        self.materials = []
        self.extensions_used = ["KHR_lights_punctual"]
        self.nodes = []
        self.cameras = []
        self.lights = []
        self.camera_info = None
        self.frame_points = []
        self.animations = []

    # -- binary data

    def _view(self, data, target):
        while len(self.bin) % 4:
            self.bin.append(0)
        view = {"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data)}
        if target is not None:  # animation data has no target
            view["target"] = target
        self.bin += data
        self.buffer_views.append(view)
        return len(self.buffer_views) - 1

    def _vec3_accessor(self, vectors, with_bounds, target=ARRAY_BUFFER):
        data = b"".join(struct.pack("<3f", *v) for v in vectors)
        acc = {
            "bufferView": self._view(data, target),
            "componentType": FLOAT,
            "count": len(vectors),
            "type": "VEC3",
        }
        if with_bounds:
            acc["min"] = [short_f32(min(f32(v[k]) for v in vectors)) for k in range(3)]
            acc["max"] = [short_f32(max(f32(v[k]) for v in vectors)) for k in range(3)]
        self.accessors.append(acc)
        return len(self.accessors) - 1

    def geometry(self, geom):
        """Store a Geometry; returns the primitive dict (without material) to share."""
        n = len(geom.positions)
        if n < 65535:
            data, ctype = struct.pack("<%dH" % len(geom.indices), *geom.indices), UNSIGNED_SHORT
        else:
            data, ctype = struct.pack("<%dI" % len(geom.indices), *geom.indices), UNSIGNED_INT
        pos = self._vec3_accessor(geom.positions, True)
        nrm = self._vec3_accessor(geom.normals, False)
        self.accessors.append(
            {
                "bufferView": self._view(data, ELEMENT_ARRAY_BUFFER),
                "componentType": ctype,
                "count": len(geom.indices),
                "type": "SCALAR",
            }
        )
        return {"attributes": {"POSITION": pos, "NORMAL": nrm}, "indices": len(self.accessors) - 1, "mode": 4}

    # -- materials, meshes, nodes

    def material(self, name, kd, ks=0.0, shininess=1.0, kr=0.0, ka=None, double_sided=False, model="phong",
                 kt=0.0, ior=1.5, thickness=0.0):
        """Phong material.  ka defaults to kd.  The PBR block is an approximation of
        the same intent for other viewers: mirrors are metallic 1 roughness 0 with
        base = kr; otherwise base = kd, metallic 0 and roughness from the Phong
        exponent, (2 / (n + 2)) ** 0.25, or 1 without a highlight."""
        if ka is None:
            ka = kd
        kd3, ks3, kr3 = color3(kd), color3(ks), color3(kr)
        if max(kr3) > 0.0:
            base, metallic, roughness = kr3, 1.0, 0.0
        else:
            base = kd3
            metallic = 0.0
            roughness = 1.0 if max(ks3) == 0.0 else (2.0 / (shininess + 2.0)) ** 0.25
        mat = {
            "name": name,
            "pbrMetallicRoughness": {
                "baseColorFactor": [clean(min(1.0, c)) for c in base] + [1.0],
                "metallicFactor": metallic,
                "roughnessFactor": clean(roughness, 4),
            },
            "doubleSided": double_sided,
            "extras": {
                "whitted_phong": {
                    "model": model,
                    "ka": phong_value(ka),
                    "kd": phong_value(kd),
                    "ks": phong_value(ks),
                    "shininess": clean(shininess),
                    "kr": phong_value(kr),
                }
            },
        }
        if kt > 0.0:
            # glass: kt and ior for whitted, and the glTF extensions that say the same to
            # other viewers (a solid when it has a thickness, else a thin wall)
            mat["extras"]["whitted_phong"]["kt"] = phong_value(kt)
            mat["extras"]["whitted_phong"]["ior"] = clean(ior)
            mat["pbrMetallicRoughness"]["roughnessFactor"] = 0.0
            # glTF tints the transmitted light by the base color
            mat["pbrMetallicRoughness"]["baseColorFactor"] = [clean(c / max(color3(kt))) for c in color3(kt)] + [1.0]
            mat["extensions"] = {
                "KHR_materials_transmission": {"transmissionFactor": clean(max(color3(kt)))},
                "KHR_materials_ior": {"ior": clean(ior)},
            }
            if thickness > 0.0:
                mat["extensions"]["KHR_materials_volume"] = {"thicknessFactor": clean(thickness)}
            for ext in mat["extensions"]:
                if ext not in self.extensions_used:
                    self.extensions_used.append(ext)
        self.materials.append(mat)
        return len(self.materials) - 1

    def mesh(self, name, primitive, material):
        prim = dict(primitive)
        prim["material"] = material
        self.meshes.append({"name": name, "primitives": [prim]})
        return len(self.meshes) - 1

    def node(self, name, mesh=None, translation=None, rotation=None, camera=None, light=None):
        node = {"name": name}
        if mesh is not None:
            node["mesh"] = mesh
        if camera is not None:
            node["camera"] = camera
        if translation is not None:
            node["translation"] = [clean(c) for c in translation]
        if rotation is not None:
            node["rotation"] = stored_quat(rotation)
        if light is not None:
            node["extensions"] = {"KHR_lights_punctual": {"light": light}}
        self.nodes.append(node)
        return len(self.nodes) - 1

    def camera(self, name, eye, target, yfov_deg, width, height, up=Y):
        rot = look_rotation(sub(target, eye), up)
        yfov = clean(math.radians(yfov_deg), 7)
        aspect = clean(width / height, 7)
        self.cameras.append(
            {
                "name": name,
                "type": "perspective",
                "perspective": {"yfov": yfov, "aspectRatio": aspect, "znear": 0.01},
            }
        )
        self.node(name, camera=len(self.cameras) - 1, translation=eye, rotation=rot)
        self.camera_info = (
            [clean(c) for c in eye],
            stored_quat(rot),
            yfov,
            width,
            height,
        )

    def ortho_camera(self, name, eye, target, ymag, width, height, up=Y):
        """Orthographic camera; ymag is half the view's height (glTF's definition)."""
        rot = look_rotation(sub(target, eye), up)
        self.cameras.append(
            {
                "name": name,
                "type": "orthographic",
                "orthographic": {
                    "xmag": clean(ymag * width / height, 7),
                    "ymag": clean(ymag, 7),
                    "znear": 0.01,
                    "zfar": 100.0,
                },
            }
        )
        self.node(name, camera=len(self.cameras) - 1, translation=eye, rotation=rot)
        self.camera_info = ([clean(c) for c in eye], stored_quat(rot), None, width, height)
        self.ortho_ymag = ymag

    def _light(self, name, light, translation, rotation):
        light["name"] = name
        self.lights.append(light)
        self.node(name, translation=translation, rotation=rotation, light=len(self.lights) - 1)

    def point_light(self, name, position, color, intensity, terms=None):
        light = {"type": "point", "color": color3(color), "intensity": clean(intensity)}
        if terms is not None:
            # whitted_light: multipliers of color x intensity per term (ambient, diffuse,
            # specular; defaults 0, 1, 1).
            light["extras"] = {"whitted_light": terms}
        self._light(name, light, position, None)

    def spot_light(self, name, position, direction, color, intensity, inner_deg, outer_deg):
        assert 0.0 <= inner_deg < outer_deg <= 90.0
        light = {
            "type": "spot",
            "color": color3(color),
            "intensity": clean(intensity),
            "spot": {
                "innerConeAngle": clean(math.radians(inner_deg), 7),
                "outerConeAngle": clean(math.radians(outer_deg), 7),
            },
        }
        up = NEG_Z if abs(normalize(direction)[1]) > 0.99 else Y
        self._light(name, light, position, look_rotation(direction, up))

    def directional_light(self, name, position, direction, color, intensity):
        light = {"type": "directional", "color": color3(color), "intensity": clean(intensity)}
        up = NEG_Z if abs(normalize(direction)[1]) > 0.99 else Y
        self._light(name, light, position, look_rotation(direction, up))

    # -- animation

    def animate_translation(self, name, node, times, positions):
        """A LINEAR translation channel for node: positions[i] at times[i] seconds."""
        data = struct.pack("<%df" % len(times), *times)
        self.accessors.append(
            {
                "bufferView": self._view(data, None),
                "componentType": FLOAT,
                "count": len(times),
                "type": "SCALAR",
                "min": [short_f32(min(times))],
                "max": [short_f32(max(times))],
            }
        )
        times_acc = len(self.accessors) - 1
        values_acc = self._vec3_accessor(positions, False, target=None)
        self.animations.append(
            {
                "name": name,
                "samplers": [{"input": times_acc, "output": values_acc, "interpolation": "LINEAR"}],
                "channels": [{"sampler": 0, "target": {"node": node, "path": "translation"}}],
            }
        )

    # -- checks

    def must_see(self, label, point):
        self.frame_points.append((label, point))

    def project(self, p):
        """Pixel coordinates (x right, y down) of world point p, using the stored camera."""
        eye, q, yfov, w, h = self.camera_info
        inv = (-q[0], -q[1], -q[2], q[3])
        c = quat_rotate(inv, sub(p, eye))
        if c[2] >= -0.01:
            return None
        if yfov is None:  # orthographic
            ymag = self.ortho_ymag
            return ((c[0] / (ymag * w / h) + 1.0) * 0.5 * w, (1.0 - c[1] / ymag) * 0.5 * h)
        t = math.tan(yfov / 2.0)
        ndc_x = c[0] / (-c[2] * t * (w / h))
        ndc_y = c[1] / (-c[2] * t)
        return ((ndc_x + 1.0) * 0.5 * w, (1.0 - ndc_y) * 0.5 * h)

    def check_frame(self):
        _, _, _, w, h = self.camera_info
        for label, p in self.frame_points:
            px = self.project(p)
            ok = px is not None and 0.0 <= px[0] <= w and 0.0 <= px[1] <= h
            if VERBOSE:
                where = "behind camera" if px is None else "(%6.1f, %6.1f)" % px
                print("    %-34s %s%s" % (label, where, "" if ok else "  OUT OF FRAME"))
            assert ok, "%s: %s is not in the camera frame" % (self.name, label)

    # -- output

    def write(self, ambient, background, width, height, analytic=None):
        assert self.camera_info is not None and len(self.cameras) == 1
        self.check_frame()
        doc = {
            "asset": {"version": "2.0", "generator": GENERATOR},
            "extensionsUsed": self.extensions_used,
            "scene": 0,
            "scenes": [
                {
                    "name": self.name,
                    "nodes": list(range(len(self.nodes))),
                    "extras": {
                        "whitted": {
                            "ambient": color3(ambient),
                            "background": color3(background),
                            "width": width,
                            "height": height,
                        }
                    },
                }
            ],
            "nodes": self.nodes,
            "cameras": self.cameras,
            "extensions": {"KHR_lights_punctual": {"lights": self.lights}},
            "meshes": self.meshes,
            "materials": self.materials,
            "accessors": self.accessors,
            "bufferViews": self.buffer_views,
            "buffers": [
                {
                    "byteLength": len(self.bin),
                    "uri": "data:application/octet-stream;base64,"
                    + base64.b64encode(bytes(self.bin)).decode("ascii"),
                }
            ],
        }
        if analytic is not None:
            doc["scenes"][0]["extras"]["whitted_analytic"] = analytic
        if self.animations:
            doc["animations"] = self.animations
        text = json.dumps(doc, indent=1, ensure_ascii=True)
        # keep short lists of numbers on one line
        text = re.sub(
            r"\[\s*(-?[0-9.e+-]+(?:,\s*-?[0-9.e+-]+)*)\s*\]",
            lambda m: "[" + ", ".join(s.strip() for s in m.group(1).split(",")) + "]",
            text,
        )
        path = os.path.join(OUT_DIR, self.name + ".gltf")
        with open(path, "w", encoding="ascii", newline="\n") as f:
            f.write(text + "\n")
        print("wrote %s (%d bytes)" % (os.path.relpath(path), os.path.getsize(path)))


# --------------------------------------------------------------------------
# the scenes


def cornell():
    """Cornell box, 2 m cube x in [-1, 1], y in [0, 2], z in [-1, 1], open toward +Z."""
    g = Gltf("cornell")
    cornell_box(g)
    g.write(ambient=0.05, background=0.0, width=640, height=480)


def bouncing():
    """The Cornell box with its blue sphere bouncing, one bounce a second for 2 s (an
    animation for render --frames, docs/farm.md): height r + 0.6 |sin(pi t)|, and
    forward 0.3 m over the 2 s, linear between 41 keys."""
    g = Gltf("bouncing")
    blue_sphere = cornell_box(g)
    r_b, (x, _, z) = 0.35, (0.45, 0.35, 0.3)
    times = [i / 20.0 for i in range(41)]
    positions = [(x, r_b + 0.6 * abs(math.sin(math.pi * t)), clean(z + 0.15 * t)) for t in times]
    g.animate_translation("bounce", blue_sphere, times, positions)
    g.must_see("blue_sphere top at its highest", (x, 2 * r_b + 0.6, z + 0.3))
    g.write(ambient=0.05, background=0.0, width=640, height=480)


def cornell_box(g):
    """The Cornell box's walls, spheres, light and camera into g; returns the blue sphere's node."""
    white = g.material("white_wall", kd=0.75, double_sided=True)
    red = g.material("red_wall", kd=[0.75, 0.15, 0.12], double_sided=True)
    green = g.material("green_wall", kd=[0.15, 0.6, 0.15], double_sided=True)
    mirror = g.material("mirror", kd=0.03, ks=0.0, shininess=100.0, kr=0.9)
    blue = g.material("blue_phong", kd=[0.1, 0.2, 0.7], ks=0.5, shininess=50.0)

    box_center = (0.0, 1.0, 0.0)
    walls = [
        ("floor", (0.0, 0.0, 0.0), Y, X, white),
        ("ceiling", (0.0, 2.0, 0.0), NEG_Y, X, white),
        ("back_wall", (0.0, 1.0, -1.0), Z, X, white),
        ("left_wall", (-1.0, 1.0, 0.0), X, Z, red),
        ("right_wall", (1.0, 1.0, 0.0), NEG_X, Z, green),
    ]
    for name, c, n, t, mat in walls:
        assert dot(n, sub(box_center, c)) > 0.0, name  # faces into the box
        g.node(name, mesh=g.mesh(name, g.geometry(quad(c, n, t, 1.0, 1.0)), mat))

    r_m, c_m = 0.4, (-0.45, 0.4, -0.35)
    r_b, c_b = 0.35, (0.45, 0.35, 0.3)
    g.node("mirror_sphere", mesh=g.mesh("mirror_sphere", g.geometry(uv_sphere(r_m)), mirror), translation=c_m)
    blue_sphere = g.node("blue_sphere", mesh=g.mesh("blue_sphere", g.geometry(uv_sphere(r_b)), blue), translation=c_b)

    # 1.75 m above the floor: 0.75 * 3.2 / 1.75^2 = 0.78 (+ ambient 0.05 * 0.75)
    g.point_light("ceiling_light", (0.0, 1.75, 0.0), 1.0, 3.2)
    g.camera("camera", eye=(0.0, 1.0, 3.9), target=(0.0, 1.0, 0.0), yfov_deg=40.0, width=640, height=480)

    for name, c in [("floor front-left", (-1, 0, 1)), ("floor front-right", (1, 0, 1)),
                    ("ceiling front-left", (-1, 2, 1)), ("ceiling front-right", (1, 2, 1)),
                    ("mirror_sphere top", add(c_m, (0, r_m, 0))), ("blue_sphere bottom", add(c_b, (0, -r_b, 0)))]:
        g.must_see(name, c)
    return blue_sphere


def shininess():
    """Six identical grey Phong spheres, shininess 1 .. 1000 from left to right."""
    g = Gltf("shininess")
    floor_mat = g.material("dark_grey_floor", kd=0.2, double_sided=True)
    g.node("floor", mesh=g.mesh("floor", g.geometry(quad((0.0, 0.0, -1.0), Y, X, 8.0, 7.0)), floor_mat))
    radius = 0.4
    sphere = g.geometry(uv_sphere(radius))
    exps = [1, 10, 50, 200, 500, 1000]
    for i, n in enumerate(exps):
        mat = g.material("phong_n%d" % n, kd=0.5, ks=0.5, shininess=float(n))
        c = (-2.5 + 1.0 * i, radius, 0.0)
        name = "sphere_n%d" % n
        g.node(name, mesh=g.mesh(name, sphere, mat), translation=c)
        g.must_see(name + " left", add(c, (-radius, 0, 0)))
        g.must_see(name + " right", add(c, (radius, 0, 0)))
        g.must_see(name + " top", add(c, (0, radius, 0)))
    # up, in front and to the right: diffuse peak 0.5 * 115 / (85 .. 110 m^2) = 0.7 .. 0.5
    g.point_light("key_light", (2.5, 5.0, 8.0), 1.0, 115.0)
    g.camera("camera", eye=(0.0, 1.3, 6.5), target=(0.0, 0.42, 0.0), yfov_deg=20.0, width=960, height=320)
    g.write(ambient=0.05, background=[0.02, 0.02, 0.03], width=960, height=320)


def shading():
    """What `--shading pixel|vertex|face` changes: a coarse sphere (12 x 6) and a fine one
    (48 x 24), both shiny, over a floor of two triangles, under a point light close
    above the floor. Vertex (Gouraud) shading loses the light pool on the floor, whose
    four corners are far from the light, and the highlights inside the coarse sphere's
    large triangles; face (flat) shading shows its facets."""
    g = Gltf("shading")
    floor_mat = g.material("grey_floor", kd=0.6, double_sided=True)
    g.node("floor", mesh=g.mesh("floor", g.geometry(quad((0.0, 0.0, 0.0), Y, X, 4.0, 3.0)), floor_mat))
    radius = 0.8
    mat = g.material("shiny_blue", kd=[0.2, 0.35, 0.8], ks=0.6, shininess=60.0)
    for name, x, segments, rings in [("coarse_sphere", -1.1, 12, 6), ("fine_sphere", 1.1, 48, 24)]:
        c = (x, radius, 0.0)
        sphere = g.geometry(uv_sphere(radius, segments=segments, rings=rings))
        g.node(name, mesh=g.mesh(name, sphere, mat), translation=c)
        g.must_see(name + " top", add(c, (0, radius, 0)))
    g.point_light("lamp", (0.0, 1.9, 1.6), 1.0, 6.0)
    g.camera("camera", eye=(0.0, 2.6, 6.0), target=(0.0, 0.6, 0.0), yfov_deg=32.0, width=640, height=360)
    g.write(ambient=0.03, background=[0.02, 0.02, 0.03], width=640, height=360)


def blinn():
    """Phong against Blinn-Phong: three identical spheres under one light, seen at an
    angle so that the halfway and mirror directions differ: Phong n = 30, Blinn-Phong
    with the same n = 30 (a much broader highlight: the angle between N and H is about
    half that between R and V), and Blinn-Phong n = 120, four times the exponent, whose
    highlight is close to Phong's in size."""
    g = Gltf("blinn")
    floor_mat = g.material("dark_floor", kd=0.2, double_sided=True)
    g.node("floor", mesh=g.mesh("floor", g.geometry(quad((0.0, 0.0, 0.0), Y, X, 4.0, 3.0)), floor_mat))
    radius = 0.5
    sphere = g.geometry(uv_sphere(radius))
    for name, x, model, n in [("phong_n30", -1.3, "phong", 30.0), ("blinn_n30", 0.0, "blinn", 30.0),
                              ("blinn_n120", 1.3, "blinn", 120.0)]:
        mat = g.material(name, kd=[0.5, 0.15, 0.1], ks=0.6, shininess=n, model=model)
        c = (x, radius, 0.0)
        g.node(name, mesh=g.mesh(name, sphere, mat), translation=c)
        g.must_see(name + " top", add(c, (0, radius, 0)))
    g.point_light("lamp", (-3.0, 4.0, 1.0), 1.0, 30.0)
    g.camera("camera", eye=(0.0, 1.2, 5.0), target=(0.0, 0.5, 0.0), yfov_deg=26.0, width=640, height=300)
    g.write(ambient=0.03, background=[0.02, 0.02, 0.03], width=640, height=300)


def glass():
    """Whitted's refraction: a glass sphere (n 1.5, r 0.6) in front of a checkered
    wall whose upper half is red and white and lower half blue and white, so that the
    sphere, a ball lens with its focus 0.9 m behind its centre and the wall 5 m behind
    it, shows the wall upside down (blue above, red below); beside it a glass cube turned
    about two axes, whose faces seen from inside reflect totally past the critical angle
    (41.8°)."""
    g = Gltf("glass")
    white = g.material("white_tile", kd=0.8, double_sided=True)
    red = g.material("red_tile", kd=[0.8, 0.1, 0.08], double_sided=True)
    blue = g.material("blue_tile", kd=[0.08, 0.15, 0.8], double_sided=True)
    glass_mat = g.material("glass", kd=0.0, ka=0.0, ks=0.8, shininess=400.0, kt=1.0, ior=1.5, thickness=1.2)
    wall_z, tile, split = -5.0, 0.5, 1.0
    tiles = {white: [], red: [], blue: []}
    for i in range(-11, 11):
        for j in range(-7, 7):
            c = ((i + 0.5) * tile, split + (j + 0.5) * tile, wall_z)
            colored = red if c[1] > split else blue
            tiles[white if (i + j) % 2 == 0 else colored].append(quad(c, Z, X, tile / 2.0, tile / 2.0))
    for mat, name in ((white, "wall_white"), (red, "wall_red"), (blue, "wall_blue")):
        g.node(name, mesh=g.mesh(name, g.geometry(merge(*tiles[mat])), mat))
    r, sc = 0.6, (-0.45, 1.0, 0.0)
    sphere = uv_sphere(r, segments=128, rings=64)
    assert check_closed(sphere) > 0.0
    g.node("glass_sphere", mesh=g.mesh("glass_sphere", g.geometry(sphere), glass_mat), translation=sc)
    h, cc = 0.3, (0.95, 1.0, 0.2)
    cube = box(h)
    assert check_closed(cube) > 0.0
    tilt = quat_mul(quat_axis_angle(Y, 35.0), quat_axis_angle(X, 25.0))
    g.node("glass_cube", mesh=g.mesh("glass_cube", g.geometry(cube), glass_mat), translation=cc, rotation=tilt)
    g.point_light("lamp", (1.5, 3.0, 2.5), 1.0, 40.0)
    g.camera("camera", eye=(0.0, 1.0, 3.2), target=(0.2, 1.0, 0.0), yfov_deg=40.0, width=640, height=400)
    g.must_see("glass_sphere centre", sc)
    g.must_see("glass_cube centre", cc)
    g.write(ambient=0.05, background=[0.1, 0.12, 0.18], width=640, height=400)


def light_terms():
    """The notes' separate light terms (every light emits ambient, diffuse and specular
    light of its own): three lights over three grey Phong spheres and a floor, one
    emitting only ambient light (a flat tint, never shadowed), one only diffuse (warm:
    shading and shadows, no highlights), one only specular (cool: highlights alone)."""
    g = Gltf("light_terms")
    floor_mat = g.material("grey_floor", kd=0.5, ks=0.3, shininess=20.0, double_sided=True)
    g.node("floor", mesh=g.mesh("floor", g.geometry(quad((0.0, 0.0, 0.0), Y, X, 4.0, 3.0)), floor_mat))
    radius = 0.5
    sphere = g.geometry(uv_sphere(radius))
    mat = g.material("grey_phong", kd=0.6, ks=0.6, shininess=40.0)
    for i, x in enumerate([-1.3, 0.0, 1.3]):
        c = (x, radius, 0.0)
        name = "sphere_%d" % i
        g.node(name, mesh=g.mesh(name, sphere, mat), translation=c)
        g.must_see(name + " top", add(c, (0, radius, 0)))
    g.point_light("ambient_only", (0.0, 3.0, 3.0), [0.3, 0.5, 0.3], 1.0,
                  terms={"ambient": 1, "diffuse": 0, "specular": 0})
    g.point_light("diffuse_only", (-2.0, 3.0, 2.0), [1.0, 0.7, 0.4], 12.0,
                  terms={"ambient": 0, "diffuse": 1, "specular": 0})
    g.point_light("specular_only", (2.5, 2.5, 2.5), [0.5, 0.7, 1.0], 12.0,
                  terms={"ambient": 0, "diffuse": 0, "specular": 1})
    g.camera("camera", eye=(0.0, 2.2, 5.5), target=(0.0, 0.45, 0.0), yfov_deg=30.0, width=640, height=360)
    g.write(ambient=0.0, background=[0.02, 0.02, 0.03], width=640, height=360)


COLOR_LIGHTS = [
    ("white", [1.0, 1.0, 1.0]),
    ("blue", [0.0, 0.0, 1.0]),
    ("red", [1.0, 0.0, 0.0]),
    ("yellow", [1.0, 1.0, 0.0]),
    ("green", [0.0, 1.0, 0.0]),
    ("cyan", [0.0, 1.0, 1.0]),
]
COLOR_SURFACES = [
    ("yellow", [0.8, 0.8, 0.0]),
    ("red", [0.8, 0.0, 0.0]),
    ("cyan", [0.0, 0.8, 0.8]),
]
COLOR_SQUARE = 0.4  # side, m
COLOR_COLUMN_PITCH = 0.5  # x distance between square centres
COLOR_ROW_PITCH = 1.15  # z distance between rows
COLOR_LIGHT_HEIGHT = 2.0  # spot height above the squares
COLOR_INNER_DEG = 21.0
COLOR_OUTER_DEG = 23.0


def colors():
    """6 rows (one colored spot light each) x 3 columns (yellow, red, cyan squares)."""
    g = Gltf("colors")
    square = g.geometry(quad((0.0, 0.0, 0.0), Y, X, COLOR_SQUARE / 2, COLOR_SQUARE / 2))
    meshes = []
    for sname, kd in COLOR_SURFACES:
        mat = g.material(sname + "_surface", kd=kd, double_sided=True)
        meshes.append(g.mesh(sname + "_square", square, mat))
    half = COLOR_SQUARE / 2
    cos_outer = math.cos(math.radians(COLOR_OUTER_DEG))
    cos_inner = math.cos(math.radians(COLOR_INNER_DEG))
    centers = []
    for r, (lname, lcolor) in enumerate(COLOR_LIGHTS):
        z = (r - 2.5) * COLOR_ROW_PITCH  # row 0 (white) at the top of the image (-Z)
        for c, (sname, _) in enumerate(COLOR_SURFACES):
            x = (c - 1) * COLOR_COLUMN_PITCH
            g.node("%s_under_%s" % (sname, lname), mesh=meshes[c], translation=(x, 0.0, z))
            centers.append((r, (x, 0.0, z)))
    for r, (lname, lcolor) in enumerate(COLOR_LIGHTS):
        z = (r - 2.5) * COLOR_ROW_PITCH
        lp = (0.0, COLOR_LIGHT_HEIGHT, z)
        # 0.8 * 4 / 2^2 = 0.8 for the middle square
        g.spot_light(lname + "_spot", lp, NEG_Y, lcolor, 4.0, COLOR_INNER_DEG, COLOR_OUTER_DEG)
        # every corner of every square: inside its own light's inner cone, outside all others' outer cone
        for rr, sc in centers:
            for dx in (-half, half):
                for dz in (-half, half):
                    p = add(sc, (dx, 0.0, dz))
                    cosang = dot(normalize(sub(p, lp)), NEG_Y)
                    if rr == r:
                        assert cosang > cos_inner, (lname, p)
                    else:
                        assert cosang < cos_outer, (lname, p)
            # and the nearest edge point of the other rows too
            if rr != r:
                p = (sc[0], 0.0, sc[2] - math.copysign(half, sc[2] - z))
                assert dot(normalize(sub(p, lp)), NEG_Y) < cos_outer
    g.camera("camera", eye=(0.0, 12.5, 0.0), target=(0.0, 0.0, 0.0), yfov_deg=30.0,
             width=720, height=720, up=NEG_Z)
    zmax = 2.5 * COLOR_ROW_PITCH + half
    xmax = COLOR_COLUMN_PITCH + half
    for name, p in [("top-left square corner", (-xmax, 0, -zmax)), ("top-right square corner", (xmax, 0, -zmax)),
                    ("bottom-left square corner", (-xmax, 0, zmax)), ("bottom-right square corner", (xmax, 0, zmax))]:
        g.must_see(name, p)
    # image orientation: white row at the top, yellow column on the left
    top_left = g.project((-COLOR_COLUMN_PITCH, 0.0, -2.5 * COLOR_ROW_PITCH))
    assert top_left[0] < 360 and top_left[1] < 360
    g.write(ambient=0.0, background=0.0, width=720, height=720)


def lights():
    """Point (left), directional (middle, 45 deg, weak) and spot (right) light on a floor."""
    g = Gltf("lights")
    floor_mat = g.material("white_floor", kd=0.7, ks=0.2, shininess=20.0, double_sided=True)
    wall_mat = g.material("white_wall", kd=0.7, double_sided=True)
    sphere_mat = g.material("orange_plastic", kd=[0.8, 0.4, 0.1], ks=0.4, shininess=40.0)
    cube_mat = g.material("teal_plastic", kd=[0.1, 0.5, 0.55], ks=0.3, shininess=30.0)
    g.node("floor", mesh=g.mesh("floor", g.geometry(quad((0.0, 0.0, 0.25), Y, X, 8.0, 3.25)), floor_mat))
    g.node("back_wall", mesh=g.mesh("back_wall", g.geometry(quad((0.0, 1.5, -3.0), Z, X, 8.0, 1.5)), wall_mat))
    r = 0.3
    h = 0.2
    sphere = g.mesh("small_sphere", g.geometry(uv_sphere(r)), sphere_mat)
    cube = g.mesh("cube", g.geometry(box(h)), cube_mat)
    for area, x0 in (("point", -3.0), ("sun", 0.0), ("spot", 3.0)):
        sp = (x0 - 0.4, r, 0.25)
        cp = (x0 + 0.45, h, -0.3)
        g.node(area + "_sphere", mesh=sphere, translation=sp)
        g.node(area + "_cube", mesh=cube, translation=cp, rotation=quat_axis_angle(Y, 30.0))
        g.must_see(area + "_sphere top", add(sp, (0, r, 0)))
        g.must_see(area + "_cube bottom front", add(cp, (0, -h, h)))
    # point: 0.7 * 2.6 / 1.5^2 = 0.81 on the floor below it
    g.point_light("point_light", (-3.0, 1.5, 0.0), 1.0, 2.6)
    # directional: 45 deg from vertical, going right and back; 0.7 * 0.3 * cos45 = 0.15
    sun_dir = normalize((1.0, -math.sqrt(2.0), -1.0))
    assert abs(math.degrees(math.acos(-sun_dir[1])) - 45.0) < 1e-9
    g.directional_light("sun_light", (0.0, 3.0, 0.0), sun_dir, 1.0, 0.3)
    # spot: 0.7 * 7 / 2.5^2 = 0.78 at the pool centre; pool radius 0.67 m (inner) .. 1.17 m (outer)
    g.spot_light("spot_light", (3.0, 2.5, 0.0), NEG_Y, 1.0, 7.0, 15.0, 25.0)
    g.camera("camera", eye=(0.0, 3.2, 7.2), target=(0.0, 0.3, -0.4), yfov_deg=36.0, width=960, height=480)
    for name, p in [("spot pool left edge", (3.0 - 2.5 * math.tan(math.radians(25)), 0, 0)),
                    ("spot pool right edge", (3.0 + 2.5 * math.tan(math.radians(25)), 0, 0)),
                    ("floor under point light", (-3.0, 0, 0))]:
        g.must_see(name, p)
    g.write(ambient=0.05, background=0.0, width=960, height=480)


def mirrors():
    """Two framed mirrors facing each other across 2.5 m (x = -1.25 and x = +1.25),
    a checker floor, a red sphere and a yellow cube between them."""
    g = Gltf("mirrors")
    light_tiles_mat = g.material("light_tile", kd=0.7, double_sided=True)
    dark_tiles_mat = g.material("dark_tile", kd=0.15, double_sided=True)
    mirror_mat = g.material("mirror", kd=0.02, ks=0.0, shininess=100.0, kr=0.9, double_sided=True)
    frame_mat = g.material("wood_frame", kd=[0.4, 0.22, 0.1], ks=0.1, shininess=10.0)
    sphere_mat = g.material("red_phong", kd=[0.7, 0.08, 0.06], ks=0.5, shininess=60.0)
    cube_mat = g.material("yellow_phong", kd=[0.8, 0.7, 0.1], ks=0.3, shininess=30.0)
    light_tiles, dark_tiles = checker_floor(-1.5, 1.5, -2.5, 2.5, 0.5)
    g.node("floor_light_tiles", mesh=g.mesh("floor_light_tiles", g.geometry(light_tiles), light_tiles_mat))
    g.node("floor_dark_tiles", mesh=g.mesh("floor_dark_tiles", g.geometry(dark_tiles), dark_tiles_mat))
    mx = 1.25  # mirror planes at x = -mx and x = +mx
    y0, y1, hz = 0.1, 2.1, 1.6  # mirror glass spans y0..y1 and z = -hz..hz
    fw, fd = 0.08, 0.03  # frame width and half depth
    yc, hy = (y0 + y1) / 2.0, (y1 - y0) / 2.0
    for side, xm, n in (("left", -mx, X), ("right", mx, NEG_X)):
        name = "mirror_" + side
        c = (xm, yc, 0.0)
        assert dot(n, mul(c, -1.0)) > 0.0  # faces the space between the mirrors
        g.node(name, mesh=g.mesh(name, g.geometry(quad(c, n, Y, hy, hz)), mirror_mat))
        frame = merge(
            box((fd, fw / 2, hz + fw), (xm, y1 + fw / 2, 0.0)),
            box((fd, fw / 2, hz + fw), (xm, y0 - fw / 2, 0.0)),
            box((fd, hy, fw / 2), (xm, yc, hz + fw / 2)),
            box((fd, hy, fw / 2), (xm, yc, -hz - fw / 2)),
        )
        g.node(name + "_frame", mesh=g.mesh(name + "_frame", g.geometry(frame), frame_mat))
    r = 0.4
    sc = (0.45, r, 0.1)
    g.node("red_sphere", mesh=g.mesh("red_sphere", g.geometry(uv_sphere(r)), sphere_mat), translation=sc)
    h = 0.15
    cc = (0.5, h, 0.85)
    g.node("yellow_cube", mesh=g.mesh("yellow_cube", g.geometry(box(h)), cube_mat), translation=cc,
           rotation=quat_axis_angle(Y, 25.0))
    # 0.7 * 5 / 2.4^2 = 0.61 on the floor below it, ~1.0 (red) on the sphere top
    g.point_light("point_light", (0.0, 2.4, 0.8), 1.0, 5.0)
    eye = (-1.1, 0.95, 0.9)
    g.camera("camera", eye=eye, target=(mx, 0.6, 0.3), yfov_deg=50.0, width=640, height=480)
    g.must_see("red_sphere top", add(sc, (0, r, 0)))
    g.must_see("yellow_cube top", add(cc, (0, h, 0)))
    g.must_see("mirror_right centre", (mx, yc, 0.0))
    # the nested reflections of the mirror frames converge on the +X vanishing point,
    # which must lie inside the glass and inside the frame
    g.must_see("corridor vanishing point", add(eye, (1000.0, 0.0, 0.0)))
    assert y0 < eye[1] < y1 and -hz < eye[2] < hz
    g.write(ambient=0.05, background=[0.1, 0.12, 0.18], width=640, height=480)


def mirror_box():
    """A closed 2 m cube of mirrors (x, y, z in [-1, 1], normals facing in) with an orange
    sphere, a blue cube, a point light and the camera inside: no ray ever escapes."""
    g = Gltf("mirror_box")
    wall_mat = g.material("mirror_wall", kd=0.05, ks=0.3, shininess=200.0, kr=0.9)
    sphere_mat = g.material("orange_phong", kd=[0.8, 0.4, 0.1], ks=0.4, shininess=60.0)
    cube_mat = g.material("blue_phong", kd=[0.1, 0.2, 0.8], ks=0.3, shininess=30.0)

    half = 1.0  # the walls are the planes x, y, z = +-half

    def inside(p, margin):
        return all(abs(c) < half - margin for c in p)

    box_center = (0.0, 0.0, 0.0)
    walls = [
        ("wall_px", (half, 0.0, 0.0), NEG_X, Y),
        ("wall_nx", (-half, 0.0, 0.0), X, Y),
        ("wall_py", (0.0, half, 0.0), NEG_Y, Z),
        ("wall_ny", (0.0, -half, 0.0), Y, Z),
        ("wall_pz", (0.0, 0.0, half), NEG_Z, X),
        ("wall_nz", (0.0, 0.0, -half), Z, X),
    ]
    geoms = []
    for name, c, n, t in walls:
        assert dot(n, sub(box_center, c)) > 0.0, name  # faces into the box
        q = quad(c, n, t, half, half)
        # corners exactly on the cube's corners, so neighbouring walls share them
        assert all(abs(v) == half for p in q.positions for v in p), name
        geoms.append(q)
        g.node(name, mesh=g.mesh(name, g.geometry(q), wall_mat))
    # watertight and wound inward: signed volume -(2 half)^3
    assert abs(check_closed(merge(*geoms)) + (2.0 * half) ** 3) < 1e-9

    r = 0.3
    sc = (0.2, -0.5, -0.3)
    assert inside(sc, r)
    g.node("orange_sphere", mesh=g.mesh("orange_sphere", g.geometry(uv_sphere(r)), sphere_mat), translation=sc)
    h = 0.2
    cc = (-0.4, -0.8, 0.2)  # resting on the floor
    cube_rot = quat_axis_angle(Y, 30.0)
    cube = box(h)
    corners = [add(cc, quat_rotate(cube_rot, p)) for p in cube.positions]
    for p in corners:  # inside the box; the bottom face lies on the floor
        assert abs(p[0]) < half and abs(p[2]) < half and -half - 1e-12 < p[1] < half, p
    assert abs(min(p[1] for p in corners) + half) < 1e-12
    assert length(sub(sc, cc)) > r + h * math.sqrt(3.0)  # sphere and cube apart
    g.node("blue_cube", mesh=g.mesh("blue_cube", g.geometry(cube), cube_mat), translation=cc, rotation=cube_rot)

    # sphere top (0.2, -0.2, -0.3) is 0.97 m from the light at cos 0.93:
    # 0.8 * 1.0 * 0.93 / 0.94 + 0.02 * 0.8 = 0.81 (red), no highlight there
    lp = (0.0, 0.7, 0.0)
    assert inside(lp, 0.0) and length(sub(lp, sc)) > r
    g.point_light("box_light", lp, 1.0, 1.0)
    # from the front-right, 0.15 m before wall_pz, looking down 28 degrees past the
    # sphere's left side: the sphere right of centre, the whole cube on the left
    eye = (0.6, 0.0, 0.85)
    assert inside(eye, 0.1) and length(sub(eye, sc)) > r and length(sub(eye, cc)) > h * math.sqrt(3.0)
    g.camera("camera", eye=eye, target=(0.0, -0.6, -0.1), yfov_deg=60.0, width=480, height=360)
    for name, d in [("top", Y), ("bottom", NEG_Y), ("left", NEG_X), ("right", X)]:
        g.must_see("orange_sphere " + name, add(sc, mul(d, r)))
    for sx in (-h, h):
        for sy in (-h, h):
            for sz in (-h, h):
                label = "blue_cube corner x%s y%s z%s" % tuple("+" if v > 0 else "-" for v in (sx, sy, sz))
                g.must_see(label, add(cc, quat_rotate(cube_rot, (sx, sy, sz))))
    g.write(ambient=0.02, background=0.0, width=480, height=360)


def analytic_sphere():
    """A unit sphere alone under a directional light, seen by an orthographic camera: its
    image has a closed form (crates/render/src/analytic.rs), declared in the scene's
    extras.whitted_analytic, so `whitted study` measures against the exact image. The
    sphere is tessellated finely (256 x 128: a chord's sagitta is 7.5e-5 of the radius)
    so that the tessellation error stays below the sampling error studied; the highlight is broad (n = 20) for the same reason."""
    g = Gltf("analytic_sphere")
    mat = g.material("orange_phong", kd=[0.8, 0.45, 0.15], ks=0.3, shininess=20.0)
    g.node("sphere", mesh=g.mesh("sphere", g.geometry(uv_sphere(1.0, segments=256, rings=128)), mat))
    # light from the upper left front: N.L = 1 at N = L, the terminator crosses the view
    g.directional_light("sun", (3.0, 3.0, 3.0), (0.5, -0.6, -0.62), 1.0, 1.5)
    g.ortho_camera("camera", eye=(0.0, 0.0, 5.0), target=(0.0, 0.0, 0.0), ymag=1.25, width=256, height=256)
    for name, d in [("top", Y), ("bottom", NEG_Y), ("left", NEG_X), ("right", X)]:
        g.must_see("sphere " + name, d)
    g.write(ambient=0.05, background=0.0, width=256, height=256,
            analytic={"sphere": {"center": [0.0, 0.0, 0.0], "radius": 1.0}})


def main():
    for build in (cornell, bouncing, shininess, colors, lights, mirrors, mirror_box, analytic_sphere, shading, light_terms, blinn,
                  glass):
        if VERBOSE:
            print("%s:" % build.__name__)
        build()


if __name__ == "__main__":
    main()
