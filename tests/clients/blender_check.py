# Run by blender_test.sh inside Debian's Blender (blender -b --factory-startup --python THIS -- DIR NAME):
#  1. imports DIR/NAME.glb with Blender's glTF importer: the head must carry one shape key per
#     target (then the demo head's expression targets, which stay at 0 without keys) and an
#     action whose curves give the keys' values on the keys' frames;
#  2. runs DIR/NAME.blender.py on a fresh mesh that has those shape keys: every key of
#     DIR/NAME.keys.json must exist on its frame with its value, linear, scene fps set, audio
#     strip added once however often it runs, the mesh's own shape-key animation untouched,
#     scene range from 0 to the end of the audio; and on a mesh that lacks them the script must stop naming the missing keys.
# Prints "blender_check: OK" and exits 0, or raises (Blender then exits non-zero with
# --python-exit-code).
import json
import os
import math
import runpy
import sys
import wave

import bpy
import numpy

# Blender 3.4's glTF importer uses numpy.bool, which Debian 12's numpy 1.24 removed (same type).
if not hasattr(numpy, "bool"):
    numpy.bool = numpy.bool_

folder, name = sys.argv[sys.argv.index("--") + 1:][:2]
keys = json.load(open(os.path.join(folder, name + ".keys.json")))
fps = keys["fps"]
targets = keys["targets"]  # name -> [[frame, value], ...]
TOL = 1e-4
errors = []


def check(cond, message):
    if not cond:
        errors.append(message)


def clear_scene():
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    for action in list(bpy.data.actions):
        bpy.data.actions.remove(action)


def curves_of(mesh_obj):
    anim = mesh_obj.data.shape_keys.animation_data
    if anim is None or anim.action is None:
        return {}
    out = {}
    for fc in anim.action.fcurves:
        if fc.data_path.startswith('key_blocks["') and fc.data_path.endswith('"].value'):
            out[fc.data_path[len('key_blocks["'):-len('"].value')]] = fc
    return out


# --- 1. glTF import ----------------------------------------------------------------------
clear_scene()
bpy.context.scene.render.fps = round(fps)
bpy.ops.import_scene.gltf(filepath=os.path.join(folder, name + ".glb"))
heads = [o for o in bpy.context.scene.objects if o.type == 'MESH' and o.data.shape_keys]
check(len(heads) == 1, "glb: expected one mesh with shape keys, got %d" % len(heads))
head = heads[0]
blocks = [b.name for b in head.data.shape_keys.key_blocks][1:]  # [0] is the Basis
check(blocks[:len(targets)] == list(targets), "glb: shape keys %s do not start with targets %s" % (blocks, list(targets)))
curves = curves_of(head)
check(set(curves) == set(blocks), "glb: animated shape keys %s != shape keys %s" % (sorted(curves), sorted(blocks)))
for extra in blocks[len(targets):]:  # an expression target no key drives
    fc = curves.get(extra)
    check(fc is not None and all(abs(p.co[1]) < TOL for p in fc.keyframe_points),
          "glb: %s, which has no keys, is not held at 0" % extra)
checked = 0
for target, tkeys in targets.items():
    fc = curves.get(target)
    if fc is None:
        continue
    for frame, value in tkeys:
        got = fc.evaluate(frame)
        check(abs(got - value) < TOL, "glb: %s at frame %s is %.5f, keys say %.5f" % (target, frame, got, value))
        checked += 1
print("blender_check: glb import: %d shape keys, %d key values checked" % (len(blocks), checked))

# --- 2. the Blender script on a user's mesh ----------------------------------------------
clear_scene()
bpy.ops.mesh.primitive_uv_sphere_add()
face = bpy.context.view_layer.objects.active
face.name = "MyFace"
face.shape_key_add(name="Basis", from_mix=False)
for target in targets:
    face.shape_key_add(name=target, from_mix=False)
# The user's own shape-key animation on the same mesh (a blink, Bezier keys): the script must
# leave it as it is.
blink = face.shape_key_add(name="Blink", from_mix=False)
for frame, value in ((0, 0.0), (50, 1.0), (100, 0.0)):
    blink.value = value
    blink.keyframe_insert("value", frame=frame)
bpy.ops.mesh.primitive_cube_add()  # another object becomes active: the script is told the mesh
script = os.path.join(folder, name + ".blender.py")
os.environ["SPEAKU2_MESH"] = "MyFace"
runpy.run_path(script, run_name="__main__")
runpy.run_path(script, run_name="__main__")  # run twice (a user re-running it): same result
scene = bpy.context.scene
check(abs(scene.render.fps / scene.render.fps_base - fps) < 1e-6, "script: scene fps %s" % scene.render.fps)
audio = runpy.run_path(script, run_name="speaku2_check")["DATA"]["audio"]
with wave.open(audio) as w:
    audio_frames = w.getnframes() / w.getframerate() * fps
check(scene.frame_start == 0, "script: frame_start %d, not 0 (the start of the audio)" % scene.frame_start)
check(scene.frame_end == math.ceil(max(keys["frames"][1], audio_frames)),
      "script: frame_end %d, not the end of the audio (%.2f) or of the keys (%s)"
      % (scene.frame_end, audio_frames, keys["frames"][1]))
blink_curve = [fc for fc in face.data.shape_keys.animation_data.action.fcurves if fc.data_path == 'key_blocks["Blink"].value']
check(len(blink_curve) == 1 and [p.interpolation for p in blink_curve[0].keyframe_points] == ['BEZIER'] * 3,
      "script: the mesh's own Blink curve was changed")
curves = curves_of(face)
curves.pop("Blink", None)
check(set(curves) == set(targets), "script: keyed %s != targets %s" % (sorted(curves), sorted(targets)))
count = 0
for target, tkeys in targets.items():
    fc = curves.get(target)
    if fc is None:
        continue
    points = [(p.co[0], p.co[1], p.interpolation) for p in fc.keyframe_points]
    check(len(points) == len(tkeys), "script: %s has %d keys, keys.json %d" % (target, len(points), len(tkeys)))
    for (frame, value), (pf, pv, interp) in zip(tkeys, points):
        check(abs(pf - frame) < 1e-6 and abs(pv - value) < TOL and interp == 'LINEAR',
              "script: %s key (%s, %s) is (%s, %.5f, %s)" % (target, frame, value, pf, pv, interp))
        count += 1
sounds = [s for s in (scene.sequence_editor.sequences_all if scene.sequence_editor else []) if s.type == 'SOUND']
check(len(sounds) == 1 and sounds[0].frame_start == 0,
      "script: expected the recording as one sound strip at frame 0, got %d strips" % len(sounds))
print("blender_check: script: %d keys checked on %d shape keys" % (count, len(curves)))

# A mesh without the shape keys: the script must refuse and name them.
bpy.ops.mesh.primitive_plane_add()
plane = bpy.context.view_layer.objects.active
plane.shape_key_add(name="Basis", from_mix=False)
plane.shape_key_add(name=list(targets)[0], from_mix=False)
module = runpy.run_path(script, run_name="speaku2_check")
try:
    module["apply"](mesh_name=plane.name, add_audio=False)
    errors.append("script: keyed a mesh that lacks shape keys")
except RuntimeError as e:
    check(list(targets)[1] in str(e), "script: error does not name the missing key: %s" % e)

if errors:
    for e in errors[:30]:
        print("blender_check: FAIL:", e)
    raise SystemExit(1)
print("blender_check: OK")
