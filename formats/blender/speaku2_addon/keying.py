# Keys speaku2's output onto a mesh's shape keys: NAME.keys.json (viseme targets, smooth keys
# [frame, value, inSlope, outSlope]) or NAME.arkit.json (52 weights per frame), the sound strip
# and the scene's frame range. The curves are the ones `speaku2 sync --format blender` draws
# (formats/src/rig_scripts.cpp): linear keys LINEAR; between two smooth keys a BEZIER segment with
# FREE handles a third of the span toward each neighbour at the key's slope, which is exactly the
# cubic Hermite segment speaku2 computed (docs/formats.md, "blender").
import math

import bpy

# The F-curve group holding the add-on's curves in the shape keys' action: a second run replaces
# this group's curves and leaves every other curve (a blink, a sneer keyed by hand) alone.
CURVE_GROUP = "Speak U2"
# The sound strip the add-on adds; the .blender.py script uses the same name, so either replaces
# the other's strip.
AUDIO_STRIP = "speaku2 speech"


def _slopes(keys, i):
    """(in, out) slope of key i in weight per frame, as core::keySlopes: a side toward a linear
    key gets the straight segment's slope."""

    def segment(a, b, arriving):
        if len(a) == 4 and len(b) == 4:
            return (b if arriving else a)[2 if arriving else 3]
        span = b[0] - a[0]
        return (b[1] - a[1]) / span if span > 0 else 0.0

    k = keys[i]
    smooth = len(k) == 4
    s_in = segment(keys[i - 1], k, True) if i > 0 else (k[2] if smooth else 0.0)
    s_out = segment(k, keys[i + 1], False) if i + 1 < len(keys) else (k[3] if smooth else 0.0)
    return s_in, s_out


def curve_points(keys):
    """[(frame, value, interpolation, handles)] for one target's keys; handles is
    ((left x, y), (right x, y)) on a track with smooth keys, None on a linear one."""
    smooth_track = any(len(k) == 4 for k in keys)
    out = []
    for i, k in enumerate(keys):
        if not smooth_track:
            out.append((k[0], k[1], 'LINEAR', None))
            continue
        s_in, s_out = _slopes(keys, i)
        # Without a neighbour the handle shapes nothing (the curve is held); a frame's third.
        left = (k[0] - keys[i - 1][0] if i > 0 else 1.0) / 3.0
        right = (keys[i + 1][0] - k[0] if i + 1 < len(keys) else 1.0) / 3.0
        bezier = i + 1 < len(keys) and len(k) == 4 and len(keys[i + 1]) == 4
        out.append((k[0], k[1], 'BEZIER' if bezier else 'LINEAR',
                    ((k[0] - left, k[1] - s_in * left), (k[0] + right, k[1] + s_out * right))))
    return out


def _action_for(obj):
    """The shape keys' action: the mesh's own one if it has one (its other curves are kept),
    else a new "Speak U2 <mesh>" action."""
    key = obj.data.shape_keys
    anim = key.animation_data or key.animation_data_create()
    if anim.action is None:
        anim.action = bpy.data.actions.new("Speak U2 " + obj.name)
    anim.action["speaku2"] = True
    return anim.action


def _replace_curves(action, paths):
    """Removes the add-on's earlier curves and any curve on a path about to be keyed."""
    for fc in [fc for fc in action.fcurves
               if (fc.group is not None and fc.group.name == CURVE_GROUP) or fc.data_path in paths]:
        action.fcurves.remove(fc)


def _write_curve(action, block, points):
    fc = action.fcurves.new('key_blocks["%s"].value' % bpy.utils.escape_identifier(block.name),
                            action_group=CURVE_GROUP)
    fc.keyframe_points.add(len(points))
    fc.keyframe_points.foreach_set("co", [c for p in points for c in (p[0], p[1])])
    for kp, p in zip(fc.keyframe_points, points):
        kp.interpolation = p[2]
    fc.update()
    for kp, p in zip(fc.keyframe_points, points):
        if p[3] is not None:
            kp.handle_left_type = 'FREE'
            kp.handle_right_type = 'FREE'
            kp.handle_left, kp.handle_right = p[3]
    return len(points)


def key_curves(obj, curves):
    """curves: {shape key name: [(frame, value, interpolation, handles)]}. Replaces the add-on's
    earlier curves on obj's shape keys; returns the number of keys set."""
    blocks = obj.data.shape_keys.key_blocks
    action = _action_for(obj)
    _replace_curves(action, {'key_blocks["%s"].value' % bpy.utils.escape_identifier(n) for n in curves})
    count = 0
    for name, points in curves.items():
        block = blocks[name]
        block.slider_max = max(block.slider_max, 1.0)
        count += _write_curve(action, block, points)
    return count


def viseme_curves(keys_json, group_to_key, shape_keys):
    """From NAME.keys.json: {shape key: points} for the mapped groups, and targets that are no
    group (expression targets) keyed by name where the mesh has a shape key of that name.
    Returns (curves, targets left unkeyed)."""
    groups = keys_json.get("groups", {})
    curves, left = {}, []
    # The expression layer (emotions, blinks, the question cue) is keyed by ARKit target name.
    targets = list(keys_json["targets"].items()) + list(keys_json.get("expressions", {}).items())
    for target, keys in targets:
        if target in groups:  # a viseme group's target: the map list says which shape key
            name = group_to_key.get(groups[target])
        else:  # another target speaku2 keys (an expression): the shape key of its name
            name = target if target in shape_keys else None
        if name is None or not keys:
            left.append(target)
            continue
        curves[name] = curve_points(keys)
    return curves, left


def arkit_curves(arkit_json, name_to_key):
    """From NAME.arkit.json: {shape key: a LINEAR key on every frame} for the mapped names."""
    names = arkit_json["names"]
    curves = {}
    for arkit_name, key in name_to_key.items():
        if arkit_name not in names:
            continue
        col = names.index(arkit_name)
        curves[key] = [(row["frame"], row["weights"][col], 'LINEAR', None) for row in arkit_json["frames"]]
    return curves


def audio_frames(path, fps):
    """The recording's length in frames (0 when Blender cannot read it)."""
    try:
        import aud
        sound = aud.Sound(path)
        return sound.length / sound.specs[0] * fps
    except Exception:  # aud raises its own error types; an unreadable file has no length
        return 0.0


def set_scene(scene, audio_path, last_key_frame, fps):
    """Frame range from 0 (the start of the recording) to its end or the last key, and the
    recording as the sound strip at frame 0 (an earlier one of the add-on's is replaced)."""
    scene.frame_start = 0
    scene.frame_end = int(math.ceil(max(last_key_frame, audio_frames(audio_path, fps))))
    editor = scene.sequence_editor or scene.sequence_editor_create()
    for strip in [s for s in editor.sequences if s.type == 'SOUND' and
                  (s.name == AUDIO_STRIP or s.name.startswith(AUDIO_STRIP + "."))]:
        editor.sequences.remove(strip)
    editor.sequences.new_sound(AUDIO_STRIP, audio_path, channel=1, frame_start=0)
