# A Blender 3.4 scene for docs/blender.sh: a 20 m plane (Principled BSDF, base color
# (0.8, 0.6, 0.4), roughness 1, metallic 0) under a 400 W point light 2 m above it, no
# soft shadows, a black world, a camera 5 m up looking down. Exports it as glTF (the
# exporter writes the lamp as 400 * 683 / 4 pi = 21,741 cd) and renders it with Cycles
# (256 samples, no denoising) with the diffuse and glossy direct-light passes, into the
# folder given after "--".
#
#   blender -b --factory-startup --python docs/blender/plane.py -- OUT_DIR
import sys

import bpy

out = sys.argv[sys.argv.index("--") + 1]
bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
bpy.ops.mesh.primitive_plane_add(size=20, location=(0, 0, 0))
plane = bpy.context.object
mat = bpy.data.materials.new("base")
mat.use_nodes = True
bsdf = mat.node_tree.nodes["Principled BSDF"]
bsdf.inputs["Base Color"].default_value = (0.8, 0.6, 0.4, 1)
bsdf.inputs["Roughness"].default_value = 1.0
bsdf.inputs["Metallic"].default_value = 0.0
plane.data.materials.append(mat)
light_data = bpy.data.lights.new("lamp", type='POINT')
light_data.energy = 400.0
light_data.shadow_soft_size = 0.0
light = bpy.data.objects.new("lamp", light_data)
light.location = (0, 0, 2)
scene.collection.objects.link(light)
cam_data = bpy.data.cameras.new("cam")
cam = bpy.data.objects.new("cam", cam_data)
cam.location = (1.0, 0.5, 5)
scene.collection.objects.link(cam)
scene.camera = cam
world = bpy.data.worlds.new("w"); world.use_nodes = True
world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0
scene.world = world
scene.render.engine = 'CYCLES'
scene.cycles.samples = 256
scene.cycles.use_denoising = False
scene.cycles.device = 'CPU'
scene.render.threads_mode = 'FIXED'; scene.render.threads = 2
scene.render.resolution_x = 64; scene.render.resolution_y = 64; scene.render.resolution_percentage = 100
scene.view_settings.view_transform = 'Standard'
vl = scene.view_layers[0]
vl.use_pass_diffuse_direct = True
vl.use_pass_diffuse_color = True
vl.use_pass_glossy_direct = True
vl.use_pass_glossy_color = True
scene.render.image_settings.file_format = 'OPEN_EXR_MULTILAYER'
scene.render.image_settings.color_depth = '32'
scene.render.filepath = out + "/cycles.exr"
bpy.ops.export_scene.gltf(filepath=out + "/plane.glb", export_format='GLB', export_lights=True, export_cameras=True)
bpy.ops.render.render(write_still=True)
