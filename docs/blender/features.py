# A Blender 3.4 acceptance scene for docs/blender_features.sh: one ground plane with,
# side by side, the features a Blender user's glTF export carries, lit by a point light
# (soft size 0) and a sun (angle 0) over a black world:
#
#   red_rough     cube, Principled base (0.8, 0.1, 0.1), roughness 1, dielectric
#   green_half    sphere, Principled base (0.1, 0.6, 0.2), roughness 0.5, dielectric
#   textured      panel, base color from a packed 16x16 image (4x4 tiles of colour) and a
#                 metallic-roughness map (2x2 quadrants: m/r = 0/1, 0/0.5, 1/0.3, 0.5/0.7)
#                 read through a Separate Color node (blue -> Metallic, green -> Roughness)
#   vcol          cube, a colour attribute per vertex -> Base Color (COLOR_0)
#   vcol_corner   cube, a colour attribute per face corner (one colour per face)
#   leaf          quad with an RGBA image whose alpha cuts a leaf with a round hole,
#                 blend_method CLIP (alphaMode MASK); it floats over the ground and its
#                 sun shadow falls to its right
#   dup_a/b/c     three objects sharing one mesh datablock (linked duplicates, Alt-D)
#   metal         sphere, gold, metallic 1, roughness 0.3
#   glass         sphere, Principled transmission 1, roughness 0, IOR 1.45
#   glass_bsdf    sphere with a Glass BSDF (no Principled node: what does the exporter do?)
#   ground        plane, grey (0.5), roughness 1
#
# Exports features.glb (GLB, lights, cameras, vertex colours), renders Cycles (256
# samples, no denoising, 2 threads, 'Standard' view) into cycles.exr with the Combined,
# Emit, DiffDir/Col, GlossDir/Col and TransDir/Col passes, and writes probes.tsv, one
# line for each probe on a feature: a label, its pixel (x right, y down from the
# top-left), the object it is aimed at, what the ray through the pixel's centre meets
# when every surface is opaque (Blender's ray cast ignores alpha), whether the pixel and
# its 8 neighbours see one surface lit by the same lights ("yes", else "edge" or "shadow
# edge": a pixel filter would mix the two sides), the lights that reach the opaque hit,
# what the ray meets through the leaf's cut-outs (what Cycles shows), the lights that
# reach that, and `lambert` (see probe()).
#
#   blender -b --factory-startup --python docs/blender/features.py -- OUT_DIR [W H]
import math
import sys

import bpy
from bpy_extras.object_utils import world_to_camera_view
from mathutils import Vector

args = sys.argv[sys.argv.index("--") + 1:]
out = args[0]
W = int(args[1]) if len(args) > 1 else 200
H = int(args[2]) if len(args) > 2 else 150

bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene


def principled(name, base=(0.8, 0.8, 0.8), rough=1.0, metal=0.0):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    bsdf = mat.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (*base, 1)
    bsdf.inputs["Roughness"].default_value = rough
    bsdf.inputs["Metallic"].default_value = metal
    return mat, bsdf


def named(name, mat):
    """The object just added, named (its mesh name + "_mesh"), with material mat."""
    obj = bpy.context.object
    obj.name = name
    obj.data.name = name + "_mesh"
    obj.data.materials.append(mat)
    return obj


def add_cube(name, loc, size, mat, rot_z=0.0):
    bpy.ops.mesh.primitive_cube_add(size=size, location=loc, rotation=(0, 0, rot_z))
    return named(name, mat)


def add_sphere(name, loc, radius, mat):
    bpy.ops.mesh.primitive_uv_sphere_add(segments=48, ring_count=24, radius=radius, location=loc)
    bpy.ops.object.shade_smooth()
    return named(name, mat)


def add_quad(name, loc, size, rot, mat):
    bpy.ops.mesh.primitive_plane_add(size=size, location=loc, rotation=rot)
    return named(name, mat)


def image(name, w, h, texel, non_color=False):
    """A packed byte image whose texel (i, j) (i right, j up from the bottom) is
    texel(i, j) = (r, g, b, a), values as stored (sRGB-encoded for colour maps)."""
    img = bpy.data.images.new(name, w, h, alpha=True)
    # The colour space first: changing it regenerates a generated image, blank.
    if non_color:
        img.colorspace_settings.name = 'Non-Color'
    px = []
    for j in range(h):
        for i in range(w):
            px.extend(texel(i, j))
    img.pixels.foreach_set(px)
    img.pack()  # as PNG; the exporter copies the packed file
    return img


def tex_node(mat, img, x=-500):
    node = mat.node_tree.nodes.new("ShaderNodeTexImage")
    node.image = img
    node.interpolation = 'Closest'
    node.location = (x, 200)
    return node


# ---- ground
ground_mat, _ = principled("ground", (0.5, 0.5, 0.5), 1.0)
bpy.ops.mesh.primitive_plane_add(size=1, location=(0, 0, 0))
ground = named("ground", ground_mat)
ground.scale = (22, 16, 1)

# ---- plain dielectrics
red_mat, _ = principled("red_rough", (0.8, 0.1, 0.1), 1.0)
red = add_cube("red_rough", (-5.4, -1.2, 0.6), 1.2, red_mat, math.radians(20))
green_mat, _ = principled("green_half", (0.1, 0.6, 0.2), 0.5)
green = add_sphere("green_half", (-3.6, -1.4, 0.7), 0.7, green_mat)

# ---- base colour texture + metallic-roughness map
# 4x4 tiles of 4x4 texels each (so bilinear and nearest filtering agree inside a tile).
TILES = [[(0.9, 0.2, 0.2), (0.9, 0.9, 0.2), (0.2, 0.8, 0.3), (0.2, 0.4, 0.9)],
         [(0.9, 0.5, 0.1), (0.8, 0.8, 0.8), (0.6, 0.2, 0.8), (0.1, 0.7, 0.7)],
         [(0.5, 0.3, 0.1), (0.3, 0.3, 0.3), (0.9, 0.6, 0.7), (0.6, 0.9, 0.4)],
         [(0.2, 0.2, 0.6), (0.9, 0.9, 0.9), (0.7, 0.4, 0.3), (0.4, 0.6, 0.2)]]
base_img = image("checker", 16, 16, lambda i, j: (*TILES[j // 4][i // 4], 1.0))
# Quadrants (metallic, roughness), indexed [v half][u half]; stored in B and G.
QUADS = [[(0.0, 1.0), (0.0, 0.5)],
         [(1.0, 0.3), (0.5, 0.7)]]
mr_img = image("metal_rough", 16, 16,
               lambda i, j: (0.0, QUADS[j // 8][i // 8][1], QUADS[j // 8][i // 8][0], 1.0),
               non_color=True)
tex_mat, tex_bsdf = principled("textured")
nt = tex_mat.node_tree
base_node = tex_node(tex_mat, base_img)
nt.links.new(base_node.outputs["Color"], tex_bsdf.inputs["Base Color"])
mr_node = tex_node(tex_mat, mr_img, -700)
mr_node.location = (-700, -200)
# The 3.4 exporter follows a Separate Color node (ShaderNodeSeparateColor, outputs
# "Red", "Green", "Blue") back to the image to learn which channel feeds Metallic and
# Roughness; through the legacy Separate RGB node (ShaderNodeSeparateRGB) it would take
# red for both. The two images are one, so it copies the packed PNG as it is.
sep = nt.nodes.new("ShaderNodeSeparateColor")
sep.location = (-400, -200)
nt.links.new(mr_node.outputs["Color"], sep.inputs["Color"])
nt.links.new(sep.outputs["Blue"], tex_bsdf.inputs["Metallic"])
nt.links.new(sep.outputs["Green"], tex_bsdf.inputs["Roughness"])
PANEL = 2.6
textured = add_quad("textured", (-3.9, 2.0, 1.25), PANEL, (math.radians(65), 0, 0), tex_mat)

# ---- vertex colours. On the cube "vcol" per vertex (POINT domain), each a linear
# function of the vertex position (0.5 +- 0.4 per axis: R from x, G from y, B from z), so
# that any triangulation of a face interpolates the same colour. On "vcol_corner" one
# colour per face (CORNER domain, as painting faces gives): Blender 3.4.1's exporter
# reads corner colours by vertex index (gltf2_blender_gather_primitives_extract.py,
# __get_color_attribute: colors[dots['vertex_index']] for both domains) and writes them
# scrambled.
def vcol_material(name):
    mat, bsdf = principled(name, rough=1.0)
    node = mat.node_tree.nodes.new("ShaderNodeVertexColor")
    node.layer_name = "Col"
    mat.node_tree.links.new(node.outputs["Color"], bsdf.inputs["Base Color"])
    return mat


def color_attribute(obj, domain):
    # A mesh's first colour attribute is its render one, which the exporter writes as
    # COLOR_0 (export_colors), whether or not a material reads it.
    return obj.data.color_attributes.new("Col", 'FLOAT_COLOR', domain)


VHALF = 0.6
vcol = add_cube("vcol", (-1.8, -1.3, 0.6), 2 * VHALF, vcol_material("vcol"), math.radians(45))
attr = color_attribute(vcol, 'POINT')
vcolor = lambda co: tuple(0.5 + 0.4 * c / VHALF for c in co)  # co: the vertex, mesh space
for v in vcol.data.vertices:
    attr.data[v.index].color = (*vcolor(v.co), 1.0)
vcorner = add_cube("vcol_corner", (-0.1, -1.6, 0.45), 0.9, vcol_material("vcol_corner"), math.radians(15))
attr = color_attribute(vcorner, 'CORNER')
FACE_COLORS = {(0, 0, 1): (0.9, 0.7, 0.1), (0, -1, 0): (0.1, 0.5, 0.9), (1, 0, 0): (0.8, 0.2, 0.6),
               (-1, 0, 0): (0.3, 0.8, 0.3), (0, 1, 0): (0.6, 0.6, 0.6), (0, 0, -1): (0.2, 0.2, 0.2)}
for poly in vcorner.data.polygons:
    n = tuple(round(c) for c in poly.normal)
    for li in poly.loop_indices:
        attr.data[li].color = (*FACE_COLORS[n], 1.0)

# ---- alpha-clip leaf: green leaf (an ellipse) with a round hole, alpha 0 elsewhere
LEAF_N = 64


def leaf_texel(i, j):
    u, v = (i + 0.5) / LEAF_N - 0.5, (j + 0.5) / LEAF_N - 0.5
    inside = (u / 0.46) ** 2 + (v / 0.30) ** 2 <= 1.0
    hole = u * u + v * v <= 0.17 ** 2
    vein = abs(v) < 0.02
    if inside and not hole:
        return (0.35, 0.55, 0.1, 1.0) if vein else (0.15, 0.45, 0.05, 1.0)
    return (1.0, 0.0, 1.0, 0.0)  # magenta where cut out: what a renderer ignoring MASK shows


leaf_img = image("leaf", LEAF_N, LEAF_N, leaf_texel)
leaf_mat, leaf_bsdf = principled("leaf", rough=1.0)
leaf_node = tex_node(leaf_mat, leaf_img)
leaf_mat.node_tree.links.new(leaf_node.outputs["Color"], leaf_bsdf.inputs["Base Color"])
leaf_mat.node_tree.links.new(leaf_node.outputs["Alpha"], leaf_bsdf.inputs["Alpha"])
leaf_mat.blend_method = 'CLIP'
leaf_mat.shadow_method = 'CLIP'
leaf_mat.alpha_threshold = 0.5
LEAF = 2.4
leaf = add_quad("leaf", (-0.9, 2.2, 1.6), LEAF, (math.radians(70), 0, 0), leaf_mat)

# ---- linked duplicates: three objects, one mesh
dup_mat, _ = principled("dup", (0.2, 0.3, 0.8), 1.0)
dup_a = add_cube("dup_a", (1.3, -1.6, 0.4), 0.8, dup_mat, math.radians(10))
dup_a.data.name = "dup_mesh"
dups = [dup_a]
for name, loc, rz, k in [("dup_b", (2.5, -1.2, 0.5), 35, 1.25), ("dup_c", (3.7, -1.6, 0.3), -20, 0.75)]:
    o = bpy.data.objects.new(name, dup_a.data)  # shares dup_a's mesh, as Alt-D does
    o.location = loc
    o.rotation_euler = (0, 0, math.radians(rz))
    o.scale = (k, k, k)
    scene.collection.objects.link(o)
    dups.append(o)

# ---- metal and glasses
metal_mat, _ = principled("metal", (1.0, 0.77, 0.34), 0.3, 1.0)
metal = add_sphere("metal", (3.0, 2.2, 0.8), 0.8, metal_mat)
glass_mat, glass_bsdf = principled("glass", (0.95, 0.95, 1.0), 0.0)
glass_bsdf.inputs["Transmission"].default_value = 1.0
glass_bsdf.inputs["IOR"].default_value = 1.45
glass = add_sphere("glass", (5.3, -1.2, 0.7), 0.7, glass_mat)
gb_mat = bpy.data.materials.new("glass_bsdf")
gb_mat.use_nodes = True
gnt = gb_mat.node_tree
gnt.nodes.remove(gnt.nodes["Principled BSDF"])
gnode = gnt.nodes.new("ShaderNodeBsdfGlass")
gnode.inputs["Color"].default_value = (0.95, 0.95, 1.0, 1)
gnode.inputs["Roughness"].default_value = 0.0
gnode.inputs["IOR"].default_value = 1.45
gnt.links.new(gnode.outputs["BSDF"], gnt.nodes["Material Output"].inputs["Surface"])
glass_b = add_sphere("glass_bsdf", (5.5, 2.0, 0.7), 0.7, gb_mat)

# ---- lights, camera, world
lamp_data = bpy.data.lights.new("lamp", type='POINT')
lamp_data.energy = 1500.0
lamp_data.shadow_soft_size = 0.0
lamp = bpy.data.objects.new("lamp", lamp_data)
lamp.location = (0.5, -2.0, 6.5)
scene.collection.objects.link(lamp)
sun_data = bpy.data.lights.new("sun", type='SUN')
sun_data.energy = 1.5  # W/m^2
sun_data.angle = 0.0
sun = bpy.data.objects.new("sun", sun_data)
SUN_DIR = Vector((1.0, 0.35, -0.75)).normalized()  # the way the light travels
sun.rotation_euler = (-SUN_DIR).to_track_quat('Z', 'Y').to_euler()
scene.collection.objects.link(sun)

cam_data = bpy.data.cameras.new("cam")
cam_data.lens = 33
cam = bpy.data.objects.new("cam", cam_data)
cam.location = (0.0, -8.5, 11.0)
target = Vector((0.0, 0.5, 0.4))
cam.rotation_euler = (cam.location - target).to_track_quat('Z', 'Y').to_euler()
scene.collection.objects.link(cam)
scene.camera = cam
world = bpy.data.worlds.new("w")
world.use_nodes = True
world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0
scene.world = world

# ---- render settings
scene.render.engine = 'CYCLES'
scene.cycles.samples = 256
scene.cycles.use_denoising = False
scene.cycles.use_adaptive_sampling = False
scene.cycles.device = 'CPU'
scene.render.threads_mode = 'FIXED'
scene.render.threads = 2
scene.render.resolution_x = W
scene.render.resolution_y = H
scene.render.resolution_percentage = 100
scene.view_settings.view_transform = 'Standard'
scene.view_settings.look = 'None'
vl = scene.view_layers[0]
for p in ["combined", "emit", "diffuse_direct", "diffuse_color", "glossy_direct", "glossy_color",
          "transmission_direct", "transmission_color"]:
    setattr(vl, "use_pass_" + p, True)
scene.render.image_settings.file_format = 'OPEN_EXR_MULTILAYER'
scene.render.image_settings.color_depth = '32'
scene.render.filepath = out + "/cycles.exr"

# ---- probes
depsgraph = bpy.context.evaluated_depsgraph_get()
FRAME = cam_data.view_frame(scene=scene)  # top-right, bottom-right, bottom-left, top-left
# Roughness of the surfaces a probe may see (the textured panel's comes from its probe).
ROUGH = {"ground": 1.0, "red_rough": 1.0, "green_half": 0.5, "vcol": 1.0, "vcol_corner": 1.0,
         "leaf": 1.0, "dup_a": 1.0, "dup_b": 1.0, "dup_c": 1.0}


def to_pixel(p):
    co = world_to_camera_view(scene, cam, p)
    return int(co.x * W), int((1.0 - co.y) * H)


def leaf_alpha(loc):
    local = leaf.matrix_world.inverted() @ loc
    i = min(max(int((local.x / LEAF + 0.5) * LEAF_N), 0), LEAF_N - 1)
    j = min(max(int((local.y / LEAF + 0.5) * LEAF_N), 0), LEAF_N - 1)
    return leaf_texel(i, j)[3]


def trace(origin, d, dist=1e6, cut=True):
    """The first surface along the ray: (object name, point, normal) or None. With
    `cut`, the leaf is passed where its texture's alpha is below the cutoff, as Cycles
    does (texels read nearest, as its 'Closest' node); without, every surface is opaque."""
    d = d.normalized()
    for _ in range(16):
        hit, loc, nrm, _i, ob, _m = scene.ray_cast(depsgraph, origin, d, distance=dist)
        if not hit:
            return None
        if cut and ob.name == "leaf" and leaf_alpha(loc) < leaf_mat.alpha_threshold:
            dist -= (loc - origin).length + 1e-4
            origin = loc + d * 1e-4
            continue
        return ob.name, loc, nrm
    return None


def lights_at(q, n, cut):
    """The lights that reach point q (normal n): (name, direction to it, irradiance W/m^2)."""
    lit = []
    for name, to_light, power in [("point", lamp.location - q, None), ("sun", -SUN_DIR, sun_data.energy)]:
        d = to_light.normalized()
        cos = n.dot(d)
        if cos <= 0:
            continue
        dist = to_light.length if power is None else 1e6
        if trace(q + n * 1e-3, d, dist - 2e-3, cut) is None:
            e = lamp_data.energy / (4 * math.pi * dist * dist) if power is None else power
            lit.append((name, d, e * cos))
    return lit


def burley(n, v, l, rough):
    """Cycles 3.x's Principled diffuse over Lambert's: Burley's 2012 Disney diffuse,
    (1 + (F_D90 - 1) F_L)(1 + (F_D90 - 1) F_V), F_D90 = 0.5 + 2 r cos^2(theta_d)."""
    fl, fv = (1 - n.dot(l)) ** 5, (1 - max(n.dot(v), 0.0)) ** 5
    k = 0.5 + rough * (1 + l.dot(v)) - 1
    return (1 + k * fl) * (1 + k * fv)


def pixel_ray(x, y, cut=True):
    """What the camera ray through the centre of pixel (x, y) meets: (object name, point,
    normal facing the camera) or None."""
    tr, _br, bl, tl = FRAME
    local = tl + (tr - tl) * ((x + 0.5) / W) + (bl - tl) * ((y + 0.5) / H)
    hit = trace(cam.location, cam.matrix_world.to_3x3() @ local, cut=cut)
    if not hit:
        return None
    n = hit[2] if hit[2].dot(cam.location - hit[1]) > 0 else -hit[2]
    return hit[0], hit[1], n


def pixel_look(x, y, cut=True):
    """(object, normal, lights) the centre of pixel (x, y) sees, through the cut-outs or
    not."""
    hit = pixel_ray(x, y, cut)
    if not hit:
        return None, None, None
    return hit[0], hit[2], [l[0] for l in lights_at(hit[1], hit[2], cut)]


def uniformity(x, y):
    """Whether pixel (x, y) and its 8 neighbours see one surface (one object, normals
    within 25 degrees) lit by the same lights, both through the leaf's cut-outs (as
    Cycles) and with the leaf opaque (as a renderer without alpha MASK): "yes", "edge" or
    "shadow edge"."""
    worst = "yes"
    for cut in (True, False):
        o0, n0, l0 = pixel_look(x, y, cut)
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                o, hn, hl = pixel_look(x + dx, y + dy, cut)
                if o is None or o != o0 or hn.dot(n0) < math.cos(math.radians(25)):
                    return "edge"
                if hl != l0:
                    worst = "shadow edge"
    return worst


probes = []


def probe(label, obj, p, rough=None, normal_at=None, describe=None):
    """A probe aimed at world point p on obj. It is the pixel p falls in, or, when that
    pixel's neighbourhood is not uniform (above), the nearest pixel up to 3 away that sees
    the same objects under the same lights (with and without cut-outs) and is; everything
    else is measured along the ray through that pixel's centre. probes.tsv's columns (this
    file's header) follow. `lambert` is Cycles' Burley diffuse over a Lambertian one at
    the point seen, weighted by the irradiance of the lights that reach it (what whitted's
    diffuse over Cycles' should be, 1/lambert, when both are right); "-" where no light
    reaches it or it has no diffuse. normal_at(q) gives the shading normal at q (else the
    face's); describe(q) what to add to the label."""
    x, y = to_pixel(p)
    clean = uniformity(x, y)
    if clean != "yes":
        look = lambda c: (pixel_look(*c)[0::2], pixel_look(*c, cut=False)[0::2])
        want = look((x, y))
        for r in (1, 2, 3):
            ring = [(x + dx, y + dy) for dy in range(-r, r + 1) for dx in range(-r, r + 1)
                    if max(abs(dx), abs(dy)) == r]
            ok = [c for c in ring if look(c) == want and uniformity(*c) == "yes"]
            if ok:
                x, y = ok[0]
                clean = "yes"
                break
    hit = pixel_ray(x, y, cut=False)
    seen = hit[0] if hit else "nothing"
    lit_opaque = "+".join(l[0] for l in lights_at(hit[1], hit[2], False)) if hit else ""
    hit = pixel_ray(x, y)
    through, lit_cut, lambert = "nothing", "none", "-"
    if hit:
        through, q, qn = hit
        if through == obj.name and normal_at:
            qn = normal_at(q)
        r = rough if through == obj.name and rough is not None else ROUGH.get(through)
        lit = lights_at(q, qn, True)
        lit_cut = "+".join(l[0] for l in lit) or "none"
        if lit and r is not None:
            v = (cam.location - q).normalized()
            lambert = f"{sum(e * burley(qn, v, d, r) for _, d, e in lit) / sum(e for _, _, e in lit):.3f}"
        if describe:
            label += describe(q)
    probes.append((label, x, y, obj.name, seen, clean, lit_opaque or "none", through, lit_cut, lambert))


def top(obj, half):
    return obj.location + Vector((0, 0, half))


def on_sphere(obj, r, n):
    return obj.location + n.normalized() * r


def highlight(obj, r, light_pos):
    """The point on a sphere whose normal halves the directions to light and camera."""
    n = (cam.location - obj.location).normalized()
    for _ in range(20):
        p = obj.location + n * r
        n = ((light_pos - p).normalized() + (cam.location - p).normalized()).normalized()
    return obj.location + n * r


def on_quad(obj, size, u, v):
    """The point of a quad at texture coordinates (u, v)."""
    return obj.matrix_world @ Vector(((u - 0.5) * size, (v - 0.5) * size, 0))


def on_face(obj, half, n_local, a, b):
    """The point on the cube face with mesh-space normal n_local, at (a, b) half-sizes
    along the face's two other axes."""
    n_local = Vector(n_local)
    axes = [Vector(e) for e in ((1, 0, 0), (0, 1, 0), (0, 0, 1)) if abs(Vector(e).dot(n_local)) < 0.5]
    return obj.matrix_world @ (n_local * half + axes[0] * a * half + axes[1] * b * half)


toward_cam = lambda o: (cam.location - o.location).normalized()
smooth = lambda o: (lambda q: (q - o.location).normalized())  # a sphere's shading normal
probe("ground (grey, rough 1)", ground, Vector((-1.8, -3.6, 0)))
probe("red_rough: top (rough 1)", red, top(red, 0.6))
side = (red.matrix_world.to_3x3() @ Vector((0, -1, 0))).normalized()
probe("red_rough: front face", red, red.location + side * 0.6 + Vector((0, 0, 0.1)))
probe("green_half: diffuse side (rough 0.5)", green,
      on_sphere(green, 0.7, toward_cam(green) + Vector((-0.6, 0, 0.5))), normal_at=smooth(green))
probe("green_half: point-light highlight", green, highlight(green, 0.7, lamp.location), normal_at=smooth(green))
for (u, v) in [(0.375, 0.375), (0.625, 0.375), (0.375, 0.625), (0.625, 0.625)]:
    mm, rr = QUADS[int(v * 2)][int(u * 2)]
    tile = TILES[int(v * 4)][int(u * 4)]
    probe(f"textured: tile {tile} m {mm} r {rr}", textured, on_quad(textured, PANEL, u, v), rough=rr)
vcol_expect = lambda o: (lambda q: ", expect " + " ".join(f"{c:.2f}" for c in vcolor(o.matrix_world.inverted() @ q)))
for face, (a, b) in [((0, 0, 1), (0.3, -0.4)), ((0, -1, 0), (-0.3, 0.4)), ((-1, 0, 0), (0.3, 0.4))]:
    probe(f"vcol (POINT colours): face {face}", vcol, on_face(vcol, VHALF, face, a, b), describe=vcol_expect(vcol))
for face in [(0, 0, 1), (0, -1, 0)]:
    c = " ".join(f"{x:.1f}" for x in FACE_COLORS[face])
    probe(f"vcol_corner (CORNER colours): face {face}, Blender {c}", vcorner, on_face(vcorner, 0.45, face, 0.0, 0.0))
probe("leaf: opaque part", leaf, on_quad(leaf, LEAF, 0.5, 0.72))
probe("leaf: cut-out hole", leaf, on_quad(leaf, LEAF, 0.5, 0.5))
probe("leaf: cut-out corner", leaf, on_quad(leaf, LEAF, 0.1, 0.85))


def sun_shadow_of(u, v):
    """The ground point where the sun ray through the leaf's (u, v) lands."""
    p = on_quad(leaf, LEAF, u, v)
    return p + SUN_DIR * (p.z / -SUN_DIR.z)


probe("ground: sun through the leaf's hole", ground, sun_shadow_of(0.5, 0.5))
probe("ground: in the leaf's sun shadow", ground, sun_shadow_of(0.2, 0.55))  # hole to edge
probe("ground: sun past the leaf's cut-out top", ground, sun_shadow_of(0.5, 0.92))
for o, h in zip(dups, [0.4, 0.5, 0.3]):
    probe(f"{o.name} (linked duplicate): top", o, top(o, h))
probe("metal: point-light highlight", metal, highlight(metal, 0.8, lamp.location), normal_at=smooth(metal))
probe("metal: off highlight", metal, on_sphere(metal, 0.8, Vector((-0.7, -0.5, 0.5))), normal_at=smooth(metal))
probe("glass (transmission 1): facing camera", glass, on_sphere(glass, 0.7, toward_cam(glass)))
probe("glass: point-light highlight", glass, highlight(glass, 0.7, lamp.location))
probe("glass_bsdf: facing camera", glass_b, on_sphere(glass_b, 0.7, toward_cam(glass_b)))

with open(out + "/probes.tsv", "w") as f:
    for row in probes:
        f.write("\t".join(str(c) for c in row) + "\n")

# Vertex colours (export_colors, on by default in 3.4), modifiers applied (export_apply,
# off by default; there are none here), lights in photometric units (convert_lighting_mode
# 'SPEC', the default: a point light's W * 683 / (4 pi) cd, a sun's W/m^2 * 683 lx).
bpy.ops.export_scene.gltf(filepath=out + "/features.glb", export_format='GLB', export_lights=True,
                          export_cameras=True, export_colors=True, export_apply=True,
                          convert_lighting_mode='SPEC')
bpy.ops.render.render(write_still=True)
