# Run by blender_expressions_test.sh inside Debian's Blender
# (blender -b --factory-startup --python THIS -- HEAD.glb): imports the demo head with Blender's
# glTF importer, sets its expression shape keys to a few poses, and measures the evaluated mesh:
#  1. the brow vertices (the skin of the brow band above each eye) of a happy-like, a sad-like
#     and an interrogative-like pose sit measurably apart from neutral, in the direction the
#     emotion moves them, and apart from each other;
#  2. the eyelids close on a blink: rays cast from in front of each eye reach the eyeball (the
#     iris and the white) over a ~1 cm high opening at neutral, and not at all with eyeBlinkLeft
#     and eyeBlinkRight at 1; each blink closes its own eye only.
# Prints the figures and "blender_expressions: OK", or raises (Blender then exits non-zero with
# --python-exit-code).
import sys

import bpy
import numpy
from mathutils import Vector

# Blender 3.4's glTF importer uses numpy.bool, which Debian 12's numpy 1.24 removed (same type).
if not hasattr(numpy, "bool"):
    numpy.bool = numpy.bool_

# Poses as ARKit shape-key weights (unlisted keys 0). With `--frames FILE.json` (written by
# blender_expressions_test.sh from a sync of a marked-up script), each pose is the head's own
# animation at a frame inside the words tagged with that emotion, and "blink" a frame where the
# expression layer keyed a blink: the whole path from script markup to the rig's shape keys.
# Without it, a small table of weights checks the head alone.
POSES = {
    "neutral": {},
    "happy": {"mouthSmileLeft": 1, "mouthSmileRight": 1, "cheekSquintLeft": 0.8, "cheekSquintRight": 0.8,
              "browOuterUpLeft": 0.3, "browOuterUpRight": 0.3, "browInnerUp": 0.2},
    "sad": {"browInnerUp": 1, "mouthFrownLeft": 0.8, "mouthFrownRight": 0.8, "eyeBlinkLeft": 0.3,
            "eyeBlinkRight": 0.3},
    "interrogative": {"browInnerUp": 0.5, "browOuterUpLeft": 1, "browOuterUpRight": 0.6},
}
BLINK = None  # the animated weights at a keyed blink (--frames only)
MEASURABLE_MM = 1.0  # brow vertices this far apart on average (the head is 216 mm tall)
# Head coordinates of the glTF file (metres, +Y up, +Z out of the face); the importer turns
# glTF (x, y, z) into Blender's (x, -z, y).
EYE_X, EYE_Y, EYE_Z, EYE_R = 0.032, 0.026, 0.0715, 0.0125
errors = []


def check(cond, message):
    if not cond:
        errors.append(message)


def gltf(v):
    return Vector((v.x, v.z, -v.y))


argv = sys.argv[sys.argv.index("--") + 1:]
glb = argv[0]
frames = None
if "--frames" in argv:
    import json
    frames = json.load(open(argv[argv.index("--frames") + 1], encoding="utf-8"))
scene = bpy.context.scene
for obj in list(scene.objects):
    bpy.data.objects.remove(obj, do_unlink=True)
bpy.ops.import_scene.gltf(filepath=glb)
head = next(o for o in scene.objects if o.type == 'MESH' and o.data.shape_keys)
keys = head.data.shape_keys
blocks = keys.key_blocks
if frames:
    # The imported animation, as Blender plays it, read at each pose's frame.
    action = keys.animation_data.action if keys.animation_data else None
    if action is None:
        raise SystemExit("blender_expressions: FAIL: the imported head has no shape-key animation")
    keys.animation_data.action = action
    def animated(frame):
        scene.frame_set(int(frame), subframe=frame - int(frame))
        return {b.name: b.value for b in blocks[1:]}
    POSES = {name: animated(frame) for name, frame in frames["poses"].items()}
    BLINK = animated(frames["blink"])
    for name, weights in list(POSES.items()) + [("blink", BLINK)]:
        shown = ", ".join("%s %.2f" % kv for kv in sorted(weights.items()) if kv[1] > 0.05 and kv[0][0].islower())
        print("blender_expressions: %s at frame %.1f: %s" % (name, frames["poses"].get(name, frames["blink"]), shown))
if keys.animation_data:
    keys.animation_data_clear()
missing = sorted(({k for pose in POSES.values() for k in pose} | {"eyeBlinkLeft", "eyeBlinkRight"}) - set(blocks.keys()))
if missing:
    raise SystemExit("blender_expressions: FAIL: the head has no shape keys %s" % missing)

rest = [gltf(v.co) for v in head.data.vertices]
# The brow band's skin, by rest position: 45..53 mm up, 14..48 mm from the midline, on the face.
brows = {side: [i for i, p in enumerate(rest)
                if 0.045 < p.y < 0.053 and 0.014 < side * p.x < 0.048 and p.z > 0.03] for side in (1, -1)}
check(min(len(b) for b in brows.values()) >= 10, "found %s brow vertices per side" % [len(b) for b in brows.values()])


def set_pose(weights):
    for b in blocks[1:]:
        b.value = weights.get(b.name, 0.0)
    bpy.context.view_layer.update()


def evaluated():
    """The posed mesh's vertices, in glTF coordinates, as Blender evaluates the shape keys."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    obj = head.evaluated_get(depsgraph)
    mesh = obj.to_mesh()
    out = [gltf(v.co) for v in mesh.vertices]
    obj.to_mesh_clear()
    return out


def brow_means(weights):
    set_pose(weights)
    posed = evaluated()
    return {side: sum((posed[i] for i in idx), Vector()) / len(idx) for side, idx in brows.items()}


def eye_opening(side, weights):
    """Height (m) of the eye's vertical midline over which a ray from the front reaches the
    eyeball: through the lids' opening and in front of the skin."""
    set_pose(weights)
    depsgraph = bpy.context.evaluated_depsgraph_get()
    centre = Vector((side * EYE_X, EYE_Y, EYE_Z))
    step, seen = 0.0005, 0
    for k in range(-30, 31):
        y = EYE_Y + k * step
        origin = Vector((side * EYE_X, -(EYE_Z + 0.1), y))  # Blender: in front is -Y
        hit, loc, _, _, _, _ = scene.ray_cast(depsgraph, origin, Vector((0, 1, 0)))
        # On the eyeball: its faces lie up to 0.25 mm inside the sphere, the lids 0.2 mm outside.
        if hit and EYE_R - 0.0006 < (gltf(loc) - centre).length < EYE_R + 0.0001:
            seen += 1
    return seen * step


# --- 1. brows ------------------------------------------------------------------------------
neutral = brow_means(POSES["neutral"])
moved = {}
for name in ("happy", "sad", "interrogative"):
    means = brow_means(POSES[name])
    moved[name] = means
    shift = {side: (means[side] - neutral[side]) * 1000 for side in means}
    print("blender_expressions: %s: brows moved left %s mm, right %s mm" % (
        name, tuple(round(c, 2) for c in shift[1]), tuple(round(c, 2) for c in shift[-1])))
    for side in shift:
        check(shift[side].length > MEASURABLE_MM, "%s: brow side %d moved only %.2f mm" % (name, side, shift[side].length))
        if name != "happy":  # a smile need not raise the brows; sad and a question do
            check(shift[side].y > 0.5, "%s: brows side %d did not rise (%.2f mm)" % (name, side, shift[side].y))
for a, b in (("happy", "sad"), ("sad", "interrogative"), ("happy", "interrogative")):
    apart = max((moved[a][s] - moved[b][s]).length for s in (1, -1)) * 1000
    print("blender_expressions: %s vs %s: brows %.2f mm apart" % (a, b, apart))
    check(apart > MEASURABLE_MM, "%s and %s brows only %.2f mm apart" % (a, b, apart))
# Sad raises the inner ends, interrogative the outer: the brow's slope (outer minus inner) tells.
def slope(weights):
    set_pose(weights)
    posed = evaluated()
    inner = [posed[i].y for i in brows[1] if rest[i].x < 0.024]
    outer = [posed[i].y for i in brows[1] if rest[i].x > 0.038]
    return (sum(outer) / len(outer) - sum(inner) / len(inner)) * 1000
s_neutral, s_sad, s_question = slope(POSES["neutral"]), slope(POSES["sad"]), slope(POSES["interrogative"])
print("blender_expressions: left brow outer-minus-inner height: neutral %.2f, sad %.2f, interrogative %.2f mm"
      % (s_neutral, s_sad, s_question))
check(s_sad < s_neutral - 2.0, "sad: the inner brow is not raised over the outer")
check(s_question > s_neutral + 2.0, "interrogative: the outer brow is not raised over the inner")

# --- 2. blinks -----------------------------------------------------------------------------
for side, name in ((1, "Left"), (-1, "Right")):
    open_mm = eye_opening(side, {}) * 1000
    shut_mm = eye_opening(side, {"eyeBlink" + name: 1.0}) * 1000
    other = "Right" if name == "Left" else "Left"
    others_mm = eye_opening(side, {"eyeBlink" + other: 1.0}) * 1000
    print("blender_expressions: eye %s: open %.1f mm, eyeBlink%s %.1f mm, eyeBlink%s %.1f mm"
          % (name, open_mm, name, shut_mm, other, others_mm))
    check(open_mm >= 8.0, "eye %s: only %.1f mm of eyeball seen at neutral" % (name, open_mm))
    check(shut_mm == 0.0, "eye %s: %.1f mm of eyeball still seen with eyeBlink%s 1" % (name, shut_mm, name))
    check(others_mm == open_mm, "eye %s: eyeBlink%s changed it (%.1f mm)" % (name, other, others_mm))

if BLINK is not None:
    for side, name in ((1, "Left"), (-1, "Right")):
        keyed_mm = eye_opening(side, BLINK) * 1000
        print("blender_expressions: eye %s at the keyed blink: %.1f mm of eyeball seen" % (name, keyed_mm))
        check(keyed_mm == 0.0, "eye %s: %.1f mm of eyeball seen at the blink the layer keyed" % (name, keyed_mm))

if errors:
    for e in errors:
        print("blender_expressions: FAIL:", e)
    raise SystemExit(1)
print("blender_expressions: OK")
