# One lip-sync of the active mesh: check the settings, build the speaku2 command (prepare), and
# key its result (finish). The operator runs the command in between, in the background (modal)
# or waiting for it (execute, as scripts and tests call it).
import json
import os
import tempfile

import bpy

from . import binary, keying, mapping

# What the add-on asks speaku2 to write: the keys it applies (keys JSON, smooth keys with their
# slopes; ARKit weights for an ARKit rig), and the timing in the two files a user corrects in
# Praat or Audacity before "Import corrections".
FORMATS = ["json", "textgrid", "audacity"]
ARKIT_FORMATS = ["arkit-json"]


class RunError(Exception):
    """Something the user must fix before or after a run; the message says what."""


def preferences(context):
    addon = context.preferences.addons.get(__package__)
    return addon.preferences if addon else None


def binary_caps(context):
    prefs = preferences(context)
    path = binary.find(prefs.binary_path if prefs else "")
    return binary.probe(path)


def shape_key_names(obj):
    key = obj.data.shape_keys
    if key is None:
        return []
    return [b.name for b in key.key_blocks if b != key.reference_key]


def apply_guess(obj):
    """Fills obj.speaku2's map list from the shape key names; returns the guess."""
    g = mapping.guess(shape_key_names(obj))
    s = obj.speaku2
    s.rows.clear()
    s.mode = g.mode
    s.schema = g.schema
    s.note = g.note
    for channel, key in g.rows:
        row = s.rows.add()
        row.channel, row.shape_key = channel, key
    return g


def selected_mesh(context):
    """The mesh to key: the active object when it is a mesh, else the one selected mesh with
    shape keys (None when there is none or several)."""
    obj = context.active_object
    if obj is not None and obj.type == 'MESH':
        return obj
    meshes = [o for o in context.selected_objects if o.type == 'MESH' and o.data.shape_keys is not None]
    return meshes[0] if len(meshes) == 1 else None


def face_mesh(context):
    obj = selected_mesh(context)
    if obj is None:
        active = context.active_object
        raise RunError("select the face mesh (the object whose Object Data > Shape Keys holds the "
                       "mouth shapes); the active object is %s"
                       % ("none" if active is None else "%r, a %s" % (active.name, active.type.lower())))
    if not shape_key_names(obj):
        raise RunError("mesh %r has no shape keys; Speak U2 keys a mesh's mouth shape keys "
                       "(docs/blender.md)" % obj.name)
    return obj


def output_dir(settings):
    """The take folder: the panel's (// is the .blend's folder), or a temporary one for an unsaved
    file."""
    folder = settings.out_dir
    if folder.startswith("//") and not bpy.data.filepath:
        folder = os.path.join(tempfile.gettempdir(), "speaku2-blender", folder[2:])
    return os.path.normpath(bpy.path.abspath(folder))


class Plan:
    """What one run does: the command, and what finish() needs to key its result."""

    def __init__(self, obj_name, mode, command, audio, fps):
        self.obj_name, self.mode, self.command, self.audio, self.fps = obj_name, mode, command, audio, fps


def prepare(context, corrections=""):
    settings = context.scene.speaku2
    obj = face_mesh(context)
    s = obj.speaku2
    if len(s.rows) == 0:
        apply_guess(obj)
    if not any(r.shape_key for r in s.rows):
        raise RunError("mesh %r: %s" % (obj.name, mapping.no_match_note(shape_key_names(obj))))
    if s.mode == 'VISEME':
        mapping.targets_to_keys([(r.channel, r.shape_key) for r in s.rows])  # ValueError on a clash
    audio = bpy.path.abspath(settings.audio)
    if not settings.audio:
        raise RunError("choose the recording (WAV, FLAC or OGG) in the panel's Recording field")
    if not os.path.isfile(audio):
        raise RunError("the recording %s does not exist" % audio)
    script_file, script_text = "", ""
    if settings.script_mode == 'FILE':
        script_file = bpy.path.abspath(settings.script_file)
        if not settings.script_file or not os.path.isfile(script_file):
            raise RunError("the script file %s does not exist; choose the recording's script (a "
                           "text file) or type the words (Script: Text)" % (script_file or "(none)"))
    else:
        script_text = settings.script_text.strip()
        if not script_text:
            raise RunError("type the words of the recording in the Script field, or choose a file")
    if corrections and not os.path.isfile(bpy.path.abspath(corrections)):
        raise RunError("the corrections file %s does not exist" % corrections)
    caps = binary_caps(context)
    fps = context.scene.render.fps / context.scene.render.fps_base
    formats = FORMATS + (ARKIT_FORMATS if s.mode == 'ARKIT' else [])
    command = binary.sync_command(caps, settings, audio, script_file, script_text, output_dir(settings),
                                  fps, formats, s.schema if s.mode == 'VISEME' else "",
                                  bpy.path.abspath(corrections) if corrections else "")
    return Plan(obj.name, s.mode, command, audio, fps)


def failure_message(job):
    """speaku2's own message (its `error:` lines, else its last lines) and what the exit code means."""
    lines = job.messages()
    errors = [l for l in lines if "error:" in l]
    text = " ".join(errors or lines[-3:]) or "no message"
    meaning = {1: "bad input", 2: "bad command line", 3: "failure"}.get(job.returncode, "exit code %s" % job.returncode)
    return "speaku2 failed (%s): %s" % (meaning, text)


def _written(job, suffix):
    for line in job.stdout_lines():
        if line.endswith(suffix):
            return line
    raise RunError("speaku2 ended without writing a %s file (it wrote: %s)"
                   % (suffix, ", ".join(job.stdout_lines()) or "nothing"))


def finish(context, plan, job):
    """Keys the run's result on the mesh; returns the message for the report area."""
    obj = bpy.data.objects.get(plan.obj_name)
    if obj is None:
        raise RunError("the mesh %r was deleted while speaku2 ran" % plan.obj_name)
    s = obj.speaku2
    names = shape_key_names(obj)
    keys_path = _written(job, ".keys.json")
    with open(keys_path, encoding="utf-8") as f:
        keys = json.load(f)
    if plan.mode == 'ARKIT':
        with open(_written(job, ".arkit.json"), encoding="utf-8") as f:
            arkit = json.load(f)
        curves = keying.arkit_curves(arkit, {r.channel: r.shape_key for r in s.rows if r.shape_key})
        last = arkit["frames"][-1]["frame"] if arkit["frames"] else 0
    else:
        group_to_key = mapping.targets_to_keys([(r.channel, r.shape_key) for r in s.rows])
        curves, _ = keying.viseme_curves(keys, group_to_key, names)
        last = keys["frames"][1]
    missing = [k for k in curves if k not in names]
    if missing:
        raise RunError("mesh %r has no shape key %s (renamed since the map was made?); press "
                       "Guess or fix the map list" % (obj.name, ", ".join(missing)))
    count = keying.key_curves(obj, curves)
    keying.set_scene(context.scene, plan.audio, last, plan.fps)
    s.take_dir = os.path.dirname(keys_path)
    s.take_name = os.path.basename(keys_path)[:-len(".keys.json")]
    s.last_command = json.dumps(plan.command)
    notes = [l for l in job.messages() if "note:" in l]
    message = "Speak U2: keyed %d keys on %d shape keys of %r (frames 0-%d)" % (
        count, len(curves), obj.name, context.scene.frame_end)
    unmapped = [r.channel for r in s.rows if not r.shape_key] if plan.mode == 'VISEME' else []
    if unmapped:
        message += "; groups without a shape key: " + ", ".join(unmapped)
    if notes:
        message += "; " + " ".join(notes)
    return message
