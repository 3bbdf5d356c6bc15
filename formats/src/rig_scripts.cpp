#include "speaku2/formats/rig_scripts.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <utility>
#include <vector>

#include "speaku2/core/error.hpp"
#include "speaku2/core/keyframe.hpp"
#include "speaku2/core/keys_output.hpp"
#include "speaku2/formats/text_formats.hpp"

namespace speaku2::formats {
namespace {

/// Maya's tangent angle in degrees for a slope in weight per frame: measured against the file's
/// timeUnit, so tan(angle) = weight change per frame (as core::formatMel writes it; sources
/// there).
std::string animAngle(double slopePerFrame) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", std::atan(slopePerFrame) * 180.0 / 3.14159265358979323846);
  return buf;
}

/// Per smooth track, per key: [interpolation of the segment it starts, left handle x, y, right
/// handle x, y]. A cubic Bezier whose handles sit a third of the way (in frames) to each
/// neighbour key moves linearly in time, so its value is exactly the cubic Hermite segment
/// with the handles' slopes; a segment with a linear key at either end stays LINEAR.
nlohmann::ordered_json blenderHandles(const core::Animation& anim) {
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  for (const auto& track : anim.tracks) {
    if (!track.hasSmoothKeys()) continue;
    auto keys = nlohmann::ordered_json::array();
    const auto& k = track.keys;
    for (std::size_t i = 0; i < k.size(); ++i) {
      const core::KeySlopes s = core::keySlopes(track, i);
      // Without a neighbour the handle shapes nothing (the curve is held); a frame's third.
      const double left = (i > 0 ? k[i].frame - k[i - 1].frame : 1.0) / 3.0;
      const double right = (i + 1 < k.size() ? k[i + 1].frame - k[i].frame : 1.0) / 3.0;
      const bool bezier = i + 1 < k.size() && k[i].smooth && k[i + 1].smooth;
      keys.push_back({bezier ? "BEZIER" : "LINEAR", k[i].frame - left, k[i].value - s.in * left,
                      k[i].frame + right, k[i].value + s.out * right});
    }
    out[track.target] = keys;
  }
  return out;
}

}  // namespace

std::string formatMayaAnim(const core::Animation& animation) {
  if (!core::isValidMayaNodeName(animation.blendshapeNode)) {
    throw InvalidArgument("anim: " + core::invalidMayaNodeNameMessage(animation.blendshapeNode));
  }
  const std::string unit = core::mayaTimeUnit(animation.fps);
  if (unit.empty()) throw InvalidArgument("anim: " + core::noMayaTimeUnitMessage(animation.fps));
  std::ostringstream os;
  os << "animVersion 1.1;\n"
     << "mayaVersion 2024;\n"
     << "timeUnit " << unit << ";\n"
     << "linearUnit cm;\n"
     << "angularUnit deg;\n"
     << "startTime " << formatSeconds(animation.firstFrame) << ";\n"
     << "endTime " << formatSeconds(animation.lastFrame) << ";\n";
  if (!core::isValidMayaNodeName(animation.expressionNodeName())) {
    throw InvalidArgument("anim: " + core::invalidMayaNodeNameMessage(animation.expressionNodeName(),
                                                                      "--expression-blendshape"));
  }
  int index = 0;
  // The viseme targets on the blendShape node, then the expression layer's on its node (the
  // same one unless --expression-blendshape names another).
  std::vector<std::pair<const core::Track*, const std::string*>> tracks;
  for (const auto& track : animation.tracks) tracks.emplace_back(&track, &animation.blendshapeNode);
  for (const auto& track : animation.expressionTracks) tracks.emplace_back(&track, &animation.expressionNodeName());
  for (const auto& [trackPtr, node] : tracks) {
    const core::Track& track = *trackPtr;
    if (track.keys.empty()) continue;
    // A blendShape target's weight is the alias attribute weight[i]; .anim addresses it by alias.
    os << "anim weight." << track.target << " " << track.target << " " << *node
       << " 0 1 " << index++ << ";\n"
       << "animData {\n"
       << "  input time;\n"
       << "  output unitless;\n"
       << "  weighted 0;\n"
       << "  preInfinity constant;\n"
       << "  postInfinity constant;\n"
       << "  keys {\n";
    for (std::size_t i = 0; i < track.keys.size(); ++i) {
      const auto& k = track.keys[i];
      os << "    " << formatSeconds(k.frame) << " " << formatSeconds(k.value);
      if (!k.smooth) {
        os << " linear linear 1 1 0;\n";
        continue;
      }
      // A smooth key: fixed in and out tangents, unlocked (they differ where the key meets a
      // linear segment), each followed by its angle and weight ("ANIM file format"). The curve
      // is unweighted, so Maya interpolates a cubic Hermite on the angles' slopes and the
      // weight (1) plays no part.
      const core::KeySlopes slopes = core::keySlopes(track, i);
      os << " fixed fixed 0 1 0 " << animAngle(slopes.in) << " 1 " << animAngle(slopes.out) << " 1;\n";
    }
    os << "  }\n}\n";
  }
  return os.str();
}

std::string formatBlenderScript(const ExportContext& context) {
  const auto& anim = context.animation;
  nlohmann::ordered_json data;
  data["fps"] = anim.fps;
  data["first_frame"] = anim.firstFrame;
  data["last_frame"] = anim.lastFrame;
  // The scene's range: frame 0 is the start of the audio, and the range runs to its end (or to
  // the last key when that is later, or when the length is unknown).
  data["audio_frames"] = context.audioSec > 0.0 ? context.audioSec * anim.fps : 0.0;
  // Absolute, so the script finds the recording whatever folder Blender runs in.
  std::error_code ec;
  const auto audio = context.audioPath.empty() ? context.audioPath
                                               : std::filesystem::absolute(context.audioPath, ec);
  data["audio"] = (ec ? context.audioPath : audio).lexically_normal().string();
  data["targets"] = nlohmann::ordered_json::object();
  for (const auto& track : anim.tracks) {
    auto keys = nlohmann::ordered_json::array();
    for (const auto& k : track.keys) keys.push_back({k.frame, k.value});
    data["targets"][track.target] = keys;
  }
  const bool smooth = core::hasSmoothKeys(anim);
  if (smooth) data["handles"] = blenderHandles(anim);
  const bool expressions = !anim.expressionTracks.empty();
  if (expressions) {
    data["expressions"] = nlohmann::ordered_json::object();
    for (const auto& track : anim.expressionTracks) {
      auto keys = nlohmann::ordered_json::array();
      for (const auto& k : track.keys) keys.push_back({k.frame, k.value});
      data["expressions"][track.target] = keys;
    }
  }
  std::string json = data.dump();
  // The JSON sits in a Python raw string r'''...''': a ' can only occur inside a JSON string
  // (a name or path), where json.loads reads the escape \u0027 back as '.
  std::string escaped;
  for (char c : json) {
    if (c == '\'') escaped += "\\u0027";
    else escaped += c;
  }
  std::ostringstream py;
  py << R"PY(# Speak U2 lip-sync keys for Blender shape keys (written by `speaku2 sync --format blender`).
# Run: blender scene.blend --python )PY"
     << context.name << R"PY(.blender.py
#  or open it in Blender's Text Editor, select the face mesh, and press Run Script.
# Shape keys are matched by name (the viseme targets after the map file); see docs/rigs.md.
import json
import os

import bpy

# The mesh to key: its object name, or None for the active (selected) object.
# The environment variable SPEAKU2_MESH overrides it.
MESH_NAME = None
# True: add shape keys that the mesh lacks (empty, for you to sculpt); False: stop and list them.
CREATE_MISSING = False
# True: add the recording as a sound strip at frame 0 when the file exists.
ADD_AUDIO = True
# The sound strip's name; a strip of this name (or Blender's "NAME.001" copies) is replaced.
AUDIO_STRIP = "speaku2 speech"

DATA = json.loads(r''')PY"
     << escaped << R"PY(''')


def apply(mesh_name=None, create_missing=None, add_audio=None):
    """Keys DATA onto the mesh's shape keys; returns the number of keys set."""
    mesh_name = mesh_name or os.environ.get("SPEAKU2_MESH") or MESH_NAME
    create_missing = CREATE_MISSING if create_missing is None else create_missing
    add_audio = ADD_AUDIO if add_audio is None else add_audio
    if mesh_name:
        obj = bpy.data.objects.get(mesh_name)
        if obj is None:
            raise RuntimeError("speaku2: no object named %r in this scene" % mesh_name)
    else:
        obj = bpy.context.view_layer.objects.active
        if obj is None:
            raise RuntimeError("speaku2: select the face mesh (no active object), or set MESH_NAME")
    if obj.type != 'MESH':
        raise RuntimeError("speaku2: %r is a %s, not a mesh with shape keys" % (obj.name, obj.type))
    if obj.data.shape_keys is None:
        if not create_missing:
            raise RuntimeError("speaku2: mesh %r has no shape keys; it needs: %s"
                               % (obj.name, ", ".join(DATA["targets"])))
        obj.shape_key_add(name="Basis", from_mix=False)
    blocks = obj.data.shape_keys.key_blocks
    missing = [t for t in DATA["targets"] if t not in blocks]
    if missing and not create_missing:
        raise RuntimeError("speaku2: mesh %r lacks shape keys: %s (rename them, use a map file, "
                           "or set CREATE_MISSING = True)" % (obj.name, ", ".join(missing)))
    for name in missing:
        obj.shape_key_add(name=name, from_mix=False)

    scene = bpy.context.scene
    fps = DATA["fps"]
    scene.render.fps = max(1, round(fps))
    scene.render.fps_base = scene.render.fps / fps
    # Frame 0 is the start of the recording: the range covers all of it, as the sound strip does.
    scene.frame_start = 0
    scene.frame_end = int(-(-max(DATA["last_frame"], DATA["audio_frames"]) // 1))

    key = obj.data.shape_keys
    paths = {'key_blocks["%s"].value' % name for name in DATA["targets"]}
    if key.animation_data and key.animation_data.action:
        # Run again (a new take of the line): the targets' curves are replaced, the rest kept.
        action = key.animation_data.action
        for fc in [fc for fc in action.fcurves if fc.data_path in paths]:
            action.fcurves.remove(fc)
    count = 0
    for name, keys in DATA["targets"].items():
        block = blocks[name]
        block.slider_max = max(block.slider_max, 1.0)
        for frame, value in keys:
            block.value = value
            block.keyframe_insert("value", frame=frame)
            count += 1
    if key.animation_data and key.animation_data.action:
        # Only the targets' curves: the mesh's other shape-key animation (a blink) keeps its own.
        for fc in key.animation_data.action.fcurves:
            if fc.data_path in paths:
                for point in fc.keyframe_points:
                    point.interpolation = 'LINEAR'
)PY";
  if (smooth) {
    py << R"PY(        # Smooth keys: FREE handles a third of the way to each neighbour key, so Blender's
        # Bezier is the cubic Hermite curve Speak U2 computed; segments with a linear key stay
        # LINEAR.
        handles = {'key_blocks["%s"].value' % name: h for name, h in DATA["handles"].items()}
        for fc in key.animation_data.action.fcurves:
            for point, (interp, lx, ly, rx, ry) in zip(fc.keyframe_points, handles.get(fc.data_path, [])):
                point.handle_left_type = 'FREE'
                point.handle_right_type = 'FREE'
                point.handle_left = (lx, ly)
                point.handle_right = (rx, ry)
                point.interpolation = interp
)PY";
  }
  if (expressions) {
    py << R"PY(
    # The expression layer (emotions, the question cue, blinks; docs/emotions.md): keyed on the
    # shape keys the mesh has; the others are listed, not created, and the visemes stand.
    exp_missing = [t for t in DATA["expressions"] if t not in blocks]
    exp_paths = {'key_blocks["%s"].value' % t for t in DATA["expressions"] if t in blocks}
    if key.animation_data and key.animation_data.action:
        action = key.animation_data.action
        for fc in [fc for fc in action.fcurves if fc.data_path in exp_paths]:
            action.fcurves.remove(fc)
    for name, keys in DATA["expressions"].items():
        if name not in blocks:
            continue
        block = blocks[name]
        for frame, value in keys:
            block.value = value
            block.keyframe_insert("value", frame=frame)
            count += 1
    if key.animation_data and key.animation_data.action:
        for fc in key.animation_data.action.fcurves:
            if fc.data_path in exp_paths:
                for point in fc.keyframe_points:
                    point.interpolation = 'LINEAR'
    if exp_missing:
        print("speaku2: mesh %r has no expression shape keys %s; those are not keyed (add them, "
              "or give sync --expression-map FILE)" % (obj.name, ", ".join(exp_missing)))
)PY";
  }
  py << R"PY(
    if add_audio and DATA["audio"] and os.path.exists(DATA["audio"]):
        editor = scene.sequence_editor or scene.sequence_editor_create()
        # Run again: the strip of the earlier run is replaced, so the speech plays once.
        for strip in [s for s in editor.sequences if s.type == 'SOUND' and
                      (s.name == AUDIO_STRIP or s.name.startswith(AUDIO_STRIP + "."))]:
            editor.sequences.remove(strip)
        editor.sequences.new_sound(AUDIO_STRIP, DATA["audio"], channel=1, frame_start=0)
    print("speaku2: keyed %d keys on %d shape keys of %r" % (count, len(DATA["targets"]), obj.name))
    return count


if __name__ == "__main__":
    apply()
)PY";
  return py.str();
}

}  // namespace speaku2::formats
