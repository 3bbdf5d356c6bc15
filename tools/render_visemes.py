# Renders a row of demo-head visemes into one PNG with Blender's Cycles (CPU), for the README.
# Usage: blender -b --factory-startup --python tools/render_visemes.py -- HEAD.glb OUT.png \
#        [TARGET ...] [--size WxH] [--samples N]
# With no targets: rest, MPB, FV, TH, LTD, OW, AA, IY (the 16-group schema's names).
import math
import sys

import bpy
import numpy

# Debian 12 ships Blender 3.4 with numpy 1.24, which removed the alias np.bool that Blender 3.4's
# glTF importer still uses; restore it (same type) so the importer runs.
if not hasattr(numpy, "bool"):
    numpy.bool = numpy.bool_

argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
if len(argv) < 2:
    raise SystemExit("usage: blender -b --python render_visemes.py -- HEAD.glb OUT.png [TARGET...]")
glb, out = argv[0], argv[1]
rest_args = argv[2:]
width, height, samples = 1600, 330, 24
targets = []
i = 0
while i < len(rest_args):
    if rest_args[i] == "--size":
        width, height = map(int, rest_args[i + 1].split("x"))
        i += 2
    elif rest_args[i] == "--samples":
        samples = int(rest_args[i + 1])
        i += 2
    else:
        targets.append(rest_args[i])
        i += 1
if not targets:
    targets = ["rest", "MPB", "FV", "TH", "LTD", "OW", "AA", "IY"]

scene = bpy.context.scene
for obj in list(scene.objects):
    bpy.data.objects.remove(obj, do_unlink=True)
bpy.ops.import_scene.gltf(filepath=glb)
head = next(o for o in scene.objects if o.type == 'MESH' and o.data.shape_keys)
if head.data.shape_keys.animation_data:
    head.data.shape_keys.animation_data_clear()
blocks = head.data.shape_keys.key_blocks
missing = [t for t in targets if t != "rest" and t not in blocks]
if missing:
    raise SystemExit("render_visemes: the head has no shape keys %s; it has %s"
                     % (missing, [b.name for b in blocks]))

spacing = 0.20
copies = []
for n, target in enumerate(targets):
    obj = head if n == 0 else head.copy()
    if n:
        obj.data = head.data.copy()
        scene.collection.objects.link(obj)
    obj.location = ((n - (len(targets) - 1) / 2) * spacing, 0, 0)
    obj.rotation_euler = (math.radians(90), 0, math.radians(-12))
    for b in obj.data.shape_keys.key_blocks[1:]:
        b.value = 1.0 if b.name == target else 0.0
    copies.append((obj, target))
    # Label under each head.
    bpy.ops.object.text_add(location=(obj.location.x, -0.05, -0.155))
    label = bpy.context.object
    label.data.body = target
    label.data.align_x = 'CENTER'
    label.data.size = 0.035
    label.rotation_euler = (math.radians(90), 0, 0)
    mat = bpy.data.materials.new("label")
    mat.diffuse_color = (0.05, 0.05, 0.05, 1)
    mat.use_nodes = True
    mat.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (0.02, 0.02, 0.02, 1)
    label.data.materials.append(mat)

cam_data = bpy.data.cameras.new("cam")
cam_data.type = 'ORTHO'
cam_data.ortho_scale = spacing * len(targets) * 1.02
cam = bpy.data.objects.new("cam", cam_data)
scene.collection.objects.link(cam)
cam.location = (0, -1.0, -0.02)
cam.rotation_euler = (math.radians(90), 0, 0)
scene.camera = cam

for name, loc, energy, size in [("key", (-0.6, -0.8, 0.5), 25, 0.8), ("fill", (0.8, -0.6, 0.1), 8, 1.2),
                                ("rim", (0, 0.8, 0.6), 15, 1.0)]:
    light_data = bpy.data.lights.new(name, 'AREA')
    light_data.energy = energy
    light_data.size = size
    light = bpy.data.objects.new(name, light_data)
    light.location = loc
    direction = -light.location.normalized()
    light.rotation_euler = direction.to_track_quat('-Z', 'Y').to_euler()
    scene.collection.objects.link(light)

world = bpy.data.worlds.new("bg")
world.use_nodes = True
world.node_tree.nodes["Background"].inputs[0].default_value = (0.8, 0.82, 0.85, 1)
world.node_tree.nodes["Background"].inputs[1].default_value = 0.25
scene.world = world
scene.render.engine = 'CYCLES'
scene.cycles.device = 'CPU'
scene.cycles.samples = samples
try:
    scene.cycles.use_denoising = True
    scene.cycles.denoiser = 'OPENIMAGEDENOISE'
except Exception:  # a build without OIDN: render noisier
    scene.cycles.use_denoising = False
scene.render.resolution_x = width
scene.render.resolution_y = height
scene.render.resolution_percentage = 100
scene.render.filepath = out
scene.render.image_settings.file_format = 'PNG'
scene.view_settings.view_transform = 'Standard'
bpy.ops.render.render(write_still=True)
print("render_visemes: wrote", out)
