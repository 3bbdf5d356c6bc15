# Shared by the README render tools (render_visemes.py, render_frames.py, render_expressions.py),
# run inside Blender: import a head .glb, lay out posed copies of it in a row (or rows) with a
# label under each, and render them with Blender's Cycles (CPU) into one PNG under a fixed
# camera and three area lights.
import math
import os
import sys

import bpy
import numpy

# Debian 12 ships Blender 3.4 with numpy 1.24, which removed the alias np.bool that Blender 3.4's
# glTF importer still uses; restore it (same type) so the importer runs.
if not hasattr(numpy, "bool"):
    numpy.bool = numpy.bool_

SPACING = 0.20      # metres between heads in a row
ROW_SPACING = 0.30  # metres between rows: a head (0.22) and its label


def script_args(usage, minimum):
    """The arguments after Blender's `--`, and --size WxH / --samples N taken out of them."""
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    options = {"size": None, "samples": 24}
    rest = []
    i = 0
    while i < len(argv):
        if argv[i] == "--size":
            options["size"] = tuple(map(int, argv[i + 1].split("x")))
            i += 2
        elif argv[i] == "--samples":
            options["samples"] = int(argv[i + 1])
            i += 2
        else:
            rest.append(argv[i])
            i += 1
    if len(rest) < minimum:
        raise SystemExit("usage: " + usage)
    return rest, options


def import_head(glb):
    """Empties the scene, imports `glb` and returns its mesh object with shape keys."""
    scene = bpy.context.scene
    for obj in list(scene.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    bpy.ops.import_scene.gltf(filepath=glb)
    return next(o for o in scene.objects if o.type == 'MESH' and o.data.shape_keys)


def missing_keys(head, names):
    """The names in `names` that are not shape keys of `head`."""
    blocks = head.data.shape_keys.key_blocks
    return [n for n in names if n not in blocks]


def lay_out(head, shots, label_size=0.035, columns=None):
    """Copies `head` once per shot, from left to right in rows of `columns` (default: one row):
    shots are (label, weights) with weights a dict shape-key name -> value (unlisted keys 0).
    Returns the copies."""
    scene = bpy.context.scene
    if head.data.shape_keys.animation_data:
        head.data.shape_keys.animation_data_clear()
    columns = columns or len(shots)
    rows = (len(shots) + columns - 1) // columns
    copies = []
    for n, (label, weights) in enumerate(shots):
        obj = head if n == 0 else head.copy()
        if n:
            obj.data = head.data.copy()
            scene.collection.objects.link(obj)
        row, col = divmod(n, columns)
        in_row = min(columns, len(shots) - row * columns)  # a short last row is centred
        obj.location = ((col - (in_row - 1) / 2) * SPACING, 0, ((rows - 1) / 2 - row) * ROW_SPACING)
        obj.rotation_euler = (math.radians(90), 0, math.radians(-12))
        for b in obj.data.shape_keys.key_blocks[1:]:
            b.value = weights.get(b.name, 0.0)
        copies.append(obj)
        bpy.ops.object.text_add(location=(obj.location.x, -0.05, obj.location.z - 0.155))
        text = bpy.context.object
        text.data.body = label
        text.data.align_x = 'CENTER'
        text.data.size = label_size
        text.rotation_euler = (math.radians(90), 0, 0)
        mat = bpy.data.materials.new("label")
        mat.diffuse_color = (0.05, 0.05, 0.05, 1)
        mat.use_nodes = True
        mat.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (0.02, 0.02, 0.02, 1)
        text.data.materials.append(mat)
    return copies


def render_row(columns, out, width, height, samples):
    """Camera framing `columns` heads across (as lay_out() placed them), lights, background;
    renders to `out` (PNG). The picture is `columns` heads wide: give a height that holds the
    rows (about width * rows * ROW_SPACING / (columns * SPACING))."""
    scene = bpy.context.scene
    cam_data = bpy.data.cameras.new("cam")
    cam_data.type = 'ORTHO'
    cam_data.ortho_scale = SPACING * columns * 1.02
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
        light.rotation_euler = (-light.location.normalized()).to_track_quat('-Z', 'Y').to_euler()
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
    scene.render.filepath = os.path.abspath(out)
    scene.render.image_settings.file_format = 'PNG'
    scene.view_settings.view_transform = 'Standard'
    bpy.ops.render.render(write_still=True)
