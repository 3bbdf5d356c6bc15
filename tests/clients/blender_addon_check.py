# Run by blender_addon_test.sh inside Debian's Blender:
#   blender -b --factory-startup --python THIS -- SPEAKU2 ZIP HEAD.glb CLIP TMPDIR
# Installs the add-on zip as a user would (Preferences > Add-ons > Install, then enable), sets
# the panel's properties from Python and presses its buttons (the operators), then checks:
#  1. the demo head: the map guessed from its shape keys; after "Lip-sync selected" every
#     target's curve has the keys of NAME.keys.json on their frames with their values; the sound
#     strip and frame range are set; a second run replaces the first's curves without a second
#     action and leaves the user's own Blink curve alone; the weights at a frame (and the
#     evaluated mesh) are those the CLI's NAME.blender.py gives;
#  2. Import corrections: a corrected labels file re-syncs with that word's times kept;
#  3. an ARKit rig, a rig with the thesis' viseme1..viseme10 and a rig with nothing matching;
#  4. errors in the report: a missing binary, one too old, and a script that does not match.
# Prints "blender_addon_check: OK", or raises (Blender exits non-zero with --python-exit-code).
import json
import math
import os
import runpy
import subprocess
import sys
import wave

import bpy
import numpy

# Blender 3.4's glTF importer uses numpy.bool, which Debian 12's numpy 1.24 removed (same type).
if not hasattr(numpy, "bool"):
    numpy.bool = numpy.bool_

speaku2, zip_path, head_glb, clip, tmp = sys.argv[sys.argv.index("--") + 1:][:5]
errors = []
TOL = 1e-6


def check(cond, message):
    if not cond:
        errors.append(message)
    return cond


def say(text):
    print("blender_addon_check: " + text)


def run_op(op, **kw):
    """Presses a button: (True, '') or (False, the report's message)."""
    try:
        result = op(**kw)
        return 'FINISHED' in result, ""
    except RuntimeError as e:  # an operator's ERROR report reaches Python as RuntimeError
        return False, str(e)


def select(obj):
    for o in bpy.context.scene.objects:
        o.select_set(False)
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj


def curves_of(obj):
    anim = obj.data.shape_keys.animation_data
    if anim is None or anim.action is None:
        return {}
    return {fc.data_path[len('key_blocks["'):-len('"].value')]: fc for fc in anim.action.fcurves}


def mesh_with_keys(name, keys):
    bpy.ops.mesh.primitive_uv_sphere_add(segments=8, ring_count=4)
    obj = bpy.context.view_layer.objects.active
    obj.name = name
    obj.shape_key_add(name="Basis", from_mix=False)
    for k in keys:
        obj.shape_key_add(name=k, from_mix=False)
    return obj


def take_file(obj, suffix):
    return os.path.join(obj.speaku2.take_dir, obj.speaku2.take_name + suffix)


# --- install and enable, as Preferences > Add-ons > Install does ---------------------------
bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
bpy.ops.preferences.addon_enable(module="speaku2_addon")
check(hasattr(bpy.types, "SPEAKU2_PT_panel"), "the panel is not registered after enabling the add-on")
prefs = bpy.context.preferences.addons["speaku2_addon"].preferences
prefs.binary_path = speaku2
scene = bpy.context.scene
settings = scene.speaku2
settings.audio = clip + ".wav"
settings.script_mode = 'FILE'
settings.script_file = clip + ".txt"
settings.aligner = 'energy'  # fast and independent of the acoustic model; sync's own tests cover it
settings.out_dir = os.path.join(tmp, "takes")
scene.render.fps = 24

# --- 1. the demo head ---------------------------------------------------------------------
for obj in list(bpy.data.objects):
    bpy.data.objects.remove(obj, do_unlink=True)
bpy.ops.import_scene.gltf(filepath=head_glb)
head = [o for o in scene.objects if o.type == 'MESH' and o.data.shape_keys][0]
select(head)
blink = head.shape_key_add(name="Blink", from_mix=False)
for frame, value in ((0, 0.0), (50, 1.0), (100, 0.0)):
    blink.value = value
    blink.keyframe_insert("value", frame=frame)
ok, msg = run_op(bpy.ops.speaku2.guess_map)
s = head.speaku2
check(ok and s.mode == 'VISEME' and s.schema == "sixteen", "head: guess gave %s %s (%s)" % (s.mode, s.schema, s.note))
check(all(r.channel == r.shape_key for r in s.rows) and len(s.rows) == 16,
      "head: map rows %s" % [(r.channel, r.shape_key) for r in s.rows])
actions_before = len(bpy.data.actions)
ok, msg = run_op(bpy.ops.speaku2.lip_sync)
check(ok, "head: lip-sync failed: " + msg)
keys = json.load(open(take_file(head, ".keys.json")))
curves = curves_of(head)
checked = 0
# The visemes, and the expression layer (if the line has any) on the head's ARKit-named keys.
for target, tkeys in list(keys["targets"].items()) + list(keys.get("expressions", {}).items()):
    fc = curves.get(target)
    if not check(fc is not None, "head: no curve on shape key %s" % target):
        continue
    points = [(p.co[0], p.co[1]) for p in fc.keyframe_points]
    check(len(points) == len(tkeys), "head: %s has %d keys, keys.json %d" % (target, len(points), len(tkeys)))
    for k, (pf, pv) in zip(tkeys, points):
        check(abs(pf - k[0]) < TOL and abs(pv - k[1]) < TOL, "head: %s key %s is (%s, %s)" % (target, k[:2], pf, pv))
        checked += 1
    check(fc.group is not None and fc.group.name == "Speak U2", "head: %s is not in the Speak U2 group" % target)
check(checked > 100, "head: only %d keys checked" % checked)
with wave.open(clip + ".wav") as w:
    audio_frames = w.getnframes() / w.getframerate() * 24
check(scene.frame_start == 0 and scene.frame_end == math.ceil(max(keys["frames"][1], audio_frames)),
      "head: frame range %d-%d, not 0-%d" % (scene.frame_start, scene.frame_end, math.ceil(audio_frames)))
sounds = [q for q in scene.sequence_editor.sequences_all if q.type == 'SOUND']
check(len(sounds) == 1 and sounds[0].frame_start == 0 and os.path.samefile(bpy.path.abspath(sounds[0].sound.filepath), clip + ".wav"),
      "head: expected one sound strip of the recording at frame 0, got %d" % len(sounds))
say("head: %d keys on %d shape keys checked, frames 0-%d, %d sound strip"
    % (checked, len(keys["targets"]), scene.frame_end, len(sounds)))

# A second run (the dominance changed): the curves are replaced, no action is added, the user's
# Blink curve is as it was.
action = head.data.shape_keys.animation_data.action
paths_before = sorted(fc.data_path for fc in action.fcurves)
settings.use_dominance, settings.dominance = True, 0.5
ok, msg = run_op(bpy.ops.speaku2.lip_sync)
check(ok, "head: second lip-sync failed: " + msg)
check(len(bpy.data.actions) == actions_before, "head: %d actions after the second run, %d before"
      % (len(bpy.data.actions), actions_before))
check(head.data.shape_keys.animation_data.action == action, "head: the second run made another action")
paths = [fc.data_path for fc in action.fcurves]
check(len(paths) == len(set(paths)) and sorted(paths) == paths_before,
      "head: curves after the second run: %s; after the first: %s" % (paths, paths_before))
check('key_blocks["Blink"].value' in paths, "head: the user's Blink curve is gone")
blink_fc = curves_of(head)["Blink"]
check([(p.co[0], p.co[1], p.interpolation) for p in blink_fc.keyframe_points] ==
      [(0.0, 0.0, 'BEZIER'), (50.0, 1.0, 'BEZIER'), (100.0, 0.0, 'BEZIER')], "head: the Blink curve was changed")
keys2 = json.load(open(take_file(head, ".keys.json")))
peak = max(k[1] for t in keys2["targets"].values() for k in t)
check(abs(peak - 0.5) < 1e-9, "head: second run's peak weight %s, not the dominance 0.5" % peak)
check(len([q for q in scene.sequence_editor.sequences_all if q.type == 'SOUND']) == 1, "head: a second sound strip")
say("head: second run replaced %d curves in action %r, Blink kept" % (len(paths) - 1, action.name))

# The same take through the CLI's .blender.py on a copy of the head without animation: the same
# weights at a frame, and the same evaluated mesh.
command = json.loads(head.speaku2.last_command)
cli_out = os.path.join(tmp, "cli")
fmt = command.index("--format")
cli = command[:fmt + 1] + ["blender,json"] + command[fmt + 2:]
cli[cli.index("-o") + 1] = cli_out
subprocess.run(cli + ["-q"], check=True)
twin = head.copy()
twin.data = head.data.copy()
twin.data.shape_keys.animation_data_clear()
twin.name = "CliTwin"
scene.collection.objects.link(twin)
os.environ["SPEAKU2_MESH"] = twin.name
runpy.run_path(os.path.join(cli_out, head.speaku2.take_name + ".blender.py"), run_name="__main__")
ours, theirs = curves_of(head), curves_of(twin)
worst = 0.0
for target in keys2["targets"]:
    for f in range(-2, scene.frame_end + 3):
        for x in (f, f + 0.5):
            worst = max(worst, abs(ours[target].evaluate(x) - theirs[target].evaluate(x)))
check(worst < 1e-9, "cli: the add-on's curves differ from the .blender.py's by %g" % worst)
busy = max(range(scene.frame_end), key=lambda f: sum(fc.evaluate(f) for n, fc in ours.items() if n != "Blink"))
scene.frame_set(busy)
depsgraph = bpy.context.evaluated_depsgraph_get()
w_ours = [b.value for b in head.data.shape_keys.key_blocks if b.name in keys2["targets"]]
w_theirs = [b.value for b in twin.data.shape_keys.key_blocks if b.name in keys2["targets"]]
check(max(w_ours) > 0.1 and max(abs(a - b) for a, b in zip(w_ours, w_theirs)) < 1e-6,
      "cli: frame %d weights %s vs %s" % (busy, w_ours, w_theirs))
head.data.shape_keys.key_blocks["Blink"].mute = twin.data.shape_keys.key_blocks["Blink"].mute = True
depsgraph.update()
v_ours = [v.co.copy() for v in head.evaluated_get(depsgraph).to_mesh().vertices]
v_theirs = [v.co.copy() for v in twin.evaluated_get(depsgraph).to_mesh().vertices]
moved = max((a - b).length for a, b in zip(v_ours, v_theirs))
check(moved < 1e-5, "cli: evaluated meshes at frame %d differ by %g" % (busy, moved))
say("cli: curves equal to the .blender.py's within %.1g at whole and half frames; frame %d: "
    "weights and %d evaluated vertices equal" % (worst, busy, len(v_ours)))
bpy.data.objects.remove(twin, do_unlink=True)
bpy.context.view_layer.update()
select(head)

# --- 2. Import corrections: move the first word's start, re-sync ---------------------------
labels = open(take_file(head, ".labels.txt")).read().splitlines()
start, end, word = labels[0].split("\t")
moved_start = round(float(start) + 0.05, 6)
labels[0] = "%.6f\t%s\t%s" % (moved_start, end, word)
fixed = os.path.join(tmp, "fixed.labels.txt")
open(fixed, "w").write("\n".join(labels) + "\n")
actions_before = len(bpy.data.actions)  # the .blender.py made one on the twin
ok, msg = run_op(bpy.ops.speaku2.import_corrections, filepath=fixed)
check(ok, "corrections: failed: " + msg)
after = open(take_file(head, ".labels.txt")).read().splitlines()[0].split("\t")
check(abs(float(after[0]) - moved_start) < 1e-6, "corrections: %s starts at %s, the correction said %s"
      % (word, after[0], moved_start))
check(len(bpy.data.actions) == actions_before, "corrections: an action was added")
say("corrections: %r kept its corrected start %.3f s" % (word, moved_start))

# The editor button: enabled only when this speaku2 has `edit`.
has_edit = "\n  edit " in subprocess.run([speaku2, "--help"], capture_output=True, text=True).stdout
check(bpy.ops.speaku2.open_editor.poll() == has_edit, "editor: button enabled %s, binary has edit %s"
      % (bpy.ops.speaku2.open_editor.poll(), has_edit))

# --- 3. other rigs --------------------------------------------------------------------------
arkit_names = [l.strip() for l in open(os.path.join(os.path.dirname(os.path.dirname(__file__)), "..",
               "formats", "blender", "speaku2_addon", "data", "arkit_names.txt")) if l.strip() and l[0] != "#"]
rig = mesh_with_keys("ArkitFace", arkit_names)
select(rig)
bpy.ops.speaku2.guess_map()
check(rig.speaku2.mode == 'ARKIT' and len(rig.speaku2.rows) == 52, "arkit: guessed %s, %d rows" % (rig.speaku2.mode, len(rig.speaku2.rows)))
ok, msg = run_op(bpy.ops.speaku2.lip_sync)
check(ok, "arkit: lip-sync failed: " + msg)
arkit = json.load(open(take_file(rig, ".arkit.json")))
check(arkit["names"] == arkit_names, "arkit: the add-on's 52 names are not speaku2's")
jaw = curves_of(rig).get("jawOpen")
col = arkit["names"].index("jawOpen")
if check(jaw is not None, "arkit: no jawOpen curve"):
    want = [(r["frame"], r["weights"][col]) for r in arkit["frames"]]
    got = [(p.co[0], p.co[1]) for p in jaw.keyframe_points]
    check(len(got) == len(want) and all(abs(a[0] - b[0]) < TOL and abs(a[1] - b[1]) < TOL for a, b in zip(got, want)),
          "arkit: jawOpen keys differ from arkit.json")
    say("arkit: jawOpen keyed on %d frames; %d ARKit curves" % (len(got), len(curves_of(rig))))

rig = mesh_with_keys("ThesisFace", ["viseme%d" % i for i in range(1, 11)])
select(rig)
ok, msg = run_op(bpy.ops.speaku2.lip_sync)  # the map is guessed on the first run
check(ok and rig.speaku2.schema == "ten", "thesis: %s %s %s" % (msg, rig.speaku2.schema, rig.speaku2.note))
if ok:
    tkeys = json.load(open(take_file(rig, ".keys.json")))
    fc = curves_of(rig).get("viseme1")
    check(fc is not None and [p.co[0] for p in fc.keyframe_points] == [k[0] for k in tkeys["targets"]["MBP"]],
          "thesis: viseme1 does not carry the MBP group's keys")
    say("thesis: viseme1..viseme10 keyed from schema ten (%d curves)" % len(curves_of(rig)))

rig = mesh_with_keys("OtherFace", ["Smile", "Frown", "BrowUp"])
select(rig)
ok, msg = run_op(bpy.ops.speaku2.lip_sync)
check(not ok and "Smile, Frown, BrowUp" in msg, "nothing matching: %s" % msg)
say("nothing matching: " + msg.strip())

# --- 4. cancel, and errors shown in the report area -----------------------------------------
# Cancel (the panel's button and Esc call Job.cancel): speaku2 stops and writes nothing.
from speaku2_addon import job as addon_job, run as addon_run
select(head)
settings.out_dir = os.path.join(tmp, "cancelled")
plan = addon_run.prepare(bpy.context)
j = addon_job.Job(plan.command)
code = j.cancel()
check(j.cancelled and code != 0, "cancel: speaku2 ended with %s" % code)
left = os.listdir(settings.out_dir) if os.path.isdir(settings.out_dir) else []
check(not [f for f in left if not f.startswith(".")], "cancel: speaku2 left files: %s" % left)
say("cancel: speaku2 stopped (exit %s), nothing written" % code)
settings.out_dir = os.path.join(tmp, "takes")

before = [(p.co[0], p.co[1]) for p in curves_of(head)["MPB"].keyframe_points]
prefs.binary_path = os.path.join(tmp, "no", "speaku2")
ok, msg = run_op(bpy.ops.speaku2.lip_sync)
check(not ok and "does not exist" in msg and "Preferences" in msg, "missing binary: %s" % msg)
say("missing binary: " + msg.strip())
prefs.binary_path = ""
path_was = os.environ["PATH"]
os.environ["PATH"] = os.path.join(tmp, "empty")
ok, msg = run_op(bpy.ops.speaku2.lip_sync)
os.environ["PATH"] = path_was
check(not ok and "not found on PATH" in msg, "speaku2 not on PATH: %s" % msg)
old = os.path.join(tmp, "old-speaku2")
open(old, "w").write("#!/bin/sh\necho 'speaku2 0.0.9'\n")
os.chmod(old, 0o755)
prefs.binary_path = old
ok, msg = run_op(bpy.ops.speaku2.lip_sync)
check(not ok and "older than this add-on" in msg, "old binary: %s" % msg)
say("old binary: " + msg.strip())
prefs.binary_path = speaku2
settings.aligner = 'auto'
settings.script_mode = 'TEXT'
settings.script_text = ("The old lighthouse keeper watched the storm roll in across the bay while his "
                        "dog slept by the fire and the kettle began to sing")
ok, msg = run_op(bpy.ops.speaku2.lip_sync)
check(not ok and "bad input" in msg and "LJ001-0002.wav" in msg and "check that the script" in msg,
      "wrong script: %s" % msg)
check([(p.co[0], p.co[1]) for p in curves_of(head)["MPB"].keyframe_points] == before,
      "wrong script: the mesh's keys changed")
say("wrong script: " + msg.strip())

if errors:
    for e in errors[:30]:
        print("blender_addon_check: FAIL:", e)
    raise SystemExit(1)
say("OK")
