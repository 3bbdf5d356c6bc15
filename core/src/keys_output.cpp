// Writers for an Animation: per-target key lists as JSON, and the Maya MEL script the 2002
// plug-in effectively executed (thesis §4.3.2: setAttr + setKeyframe on "blendshape.viseme").
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "speaku2/core/error.hpp"
#include "speaku2/core/keys_output.hpp"
#include "speaku2/core/viseme_schema.hpp"
#include "text_lines.hpp"

namespace speaku2::core {
namespace {

constexpr std::string_view kKeysFormatName = "speaku2.keys";
constexpr int kKeysVersion = 1;
/// Two frame rates closer than this are the same rate (29.97 vs 30000/1001).
constexpr double kFpsToleranceFps = 1e-3;

std::string melNumber(double x) { return detail::formatDecimal(x, 0); }

/// Maya's tangent angle in degrees for a slope in weight per frame (see formatMel).
double mayaTangentAngleDeg(double slopePerFrame) {
  return std::atan(slopePerFrame) * 180.0 / 3.14159265358979323846;
}

/// keyTangent statements giving a smooth key its fixed tangents; nothing for a linear key,
/// whose linear tangents already point at its neighbours.
std::string melTangents(const Track& track, std::size_t index) {
  const Key& k = track.keys[index];
  if (!k.smooth) return "";
  const KeySlopes s = keySlopes(track, index);
  // Unlocked: the in and out angles differ where a smooth key meets a linear segment.
  return "  keyTangent -time " + melNumber(k.frame) + " -attribute \"" + track.target +
         "\" -lock false -inTangentType fixed -outTangentType fixed -inAngle " +
         melNumber(mayaTangentAngleDeg(s.in)) + " -outAngle " + melNumber(mayaTangentAngleDeg(s.out)) +
         " $node;\n";
}

}  // namespace

bool isValidMayaNodeName(std::string_view name) {
  if (!name.empty() && name.front() == '|') name.remove_prefix(1);  // an absolute DAG path
  if (name.empty()) return false;
  std::size_t start = 0;
  while (start <= name.size()) {
    const std::size_t end = std::min(name.find_first_of(":|", start), name.size());
    const std::string_view part = name.substr(start, end - start);
    if (part.empty() || (part.front() >= '0' && part.front() <= '9')) return false;
    for (const char c : part) {
      const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
      if (!ok) return false;
    }
    start = end + 1;
  }
  return true;
}

std::string invalidMayaNodeNameMessage(std::string_view name, std::string_view option) {
  return "'" + std::string(name) + "' is not a Maya node name (letters, digits and '_', not starting " +
         "with a digit; ':' namespaces and '|' paths of such names); give " + std::string(option) +
         " the name of your blendShape node, e.g. visemes or face:visemes";
}

std::string mayaTimeUnit(double fps) {
  struct Unit {
    double fps;
    const char* name;
  };
  // Maya's named units (currentUnit -time) and its other supported rates ("<N>fps").
  static constexpr Unit kUnits[] = {
      {15, "game"},         {24, "film"},        {25, "pal"},         {30, "ntsc"},
      {48, "show"},         {50, "palf"},        {60, "ntscf"},       {23.976, "23.976fps"},
      {29.97, "29.97fps"},  {47.952, "47.952fps"}, {59.94, "59.94fps"}, {2, "2fps"},
      {3, "3fps"},          {4, "4fps"},         {5, "5fps"},         {6, "6fps"},
      {8, "8fps"},          {10, "10fps"},       {12, "12fps"},       {16, "16fps"},
      {20, "20fps"},        {40, "40fps"},       {75, "75fps"},       {80, "80fps"},
      {100, "100fps"},      {120, "120fps"},     {125, "125fps"},     {150, "150fps"},
      {200, "200fps"},      {240, "240fps"},     {250, "250fps"},     {300, "300fps"},
      {375, "375fps"},      {400, "400fps"},     {500, "500fps"},     {600, "600fps"},
      {750, "750fps"},      {1200, "1200fps"},   {1500, "1500fps"},   {2000, "2000fps"},
      {3000, "3000fps"},    {6000, "6000fps"}};
  for (const auto& u : kUnits) {
    if (std::abs(u.fps - fps) < kFpsToleranceFps) return u.name;
  }
  return "";
}

std::string noMayaTimeUnitMessage(double fps) {
  return "Maya has no time unit for " + melNumber(fps) +
         " fps; use 24, 25, 29.97, 30, 48, 50, 60 or another rate Maya offers (docs/formats.md)";
}

std::string formatKeysJson(const Animation& animation) {
  // Written by hand rather than with nlohmann's dump(2): one line per target instead of four per
  // key, and numbers as the shortest text that reads back exactly (nlohmann's Grisu2 is not
  // always shortest). Strings still go through nlohmann for escaping.
  const auto str = [](std::string_view v) { return nlohmann::json(v).dump(); };
  const auto frame = [](double f) { return detail::formatDecimal(f, 0); };  // 12, or 12.5
  const auto value = [](double v) { return detail::formatDecimal(v, 1); };  // 0.0, 0.6
  std::string out = "{\n";
  out += "  \"format\": " + str(kKeysFormatName) + ",\n";
  out += "  \"version\": " + std::to_string(kKeysVersion) + ",\n";
  out += "  \"fps\": " + value(animation.fps) + ",\n";
  out += "  \"blendshape\": " + str(animation.blendshapeNode) + ",\n";
  out += "  \"schema\": " + str(animation.schema) + ",\n";
  out += "  \"strategy\": " + str(animation.strategy) + ",\n";
  out += "  \"frames\": [" + frame(animation.firstFrame) + ", " + frame(animation.lastFrame) + "],\n";
  std::string targets;
  std::string groups;
  for (std::size_t t = 0; t < animation.tracks.size(); ++t) {
    const Track& track = animation.tracks[t];
    const char* sep = t + 1 < animation.tracks.size() ? ",\n" : "\n";
    std::string keys;
    for (const auto& k : track.keys) {
      // A smooth key carries its slopes (weight per frame): [frame, value, inSlope, outSlope].
      const std::string slopes = k.smooth ? ", " + value(k.inSlope) + ", " + value(k.outSlope) : "";
      keys += (keys.empty() ? "[" : ", [") + frame(k.frame) + ", " + value(k.value) + slopes + "]";
    }
    targets += "    " + str(track.target) + ": [" + keys + "]" + sep;
    groups += "    " + str(track.target) + ": " + str(track.group) + sep;
  }
  out += "  \"targets\": " + (targets.empty() ? std::string("{}") : "{\n" + targets + "  }") + ",\n";
  out += "  \"groups\": " + (groups.empty() ? std::string("{}") : "{\n" + groups + "  }");
  if (!animation.expressionTracks.empty()) {
    // The expression layer (docs/emotions.md): its own objects, so a reader of the visemes
    // alone sees the same "targets" and "groups" as before.
    std::string expressions;
    std::string kinds;
    for (std::size_t t = 0; t < animation.expressionTracks.size(); ++t) {
      const Track& track = animation.expressionTracks[t];
      const char* sep = t + 1 < animation.expressionTracks.size() ? ",\n" : "\n";
      std::string keys;
      for (const auto& k : track.keys) keys += (keys.empty() ? "[" : ", [") + frame(k.frame) + ", " + value(k.value) + "]";
      expressions += "    " + str(track.target) + ": [" + keys + "]" + sep;
      kinds += "    " + str(track.target) + ": " + str(track.group) + sep;
    }
    out += ",\n";
    if (!animation.expressionNode.empty()) out += "  \"expression_blendshape\": " + str(animation.expressionNode) + ",\n";
    out += "  \"expressions\": {\n" + expressions + "  },\n";
    out += "  \"expression_targets\": {\n" + kinds + "  }";
  }
  out += "\n}\n";
  return out;
}

namespace {

/// The MEL block keying the expression tracks: on the blendShape node, or the expression node;
/// a target (or node) the scene lacks is skipped with one warning naming them all, so the
/// visemes are keyed either way.
std::string melExpressions(const Animation& animation) {
  if (animation.expressionTracks.empty()) return "";
  const std::string& node = animation.expressionNodeName();
  std::string out;
  out += "  // Expressions: emotions, the question cue and blinks (docs/emotions.md)\n";
  out += "  string $expressionNode = \"" + node + "\";\n";
  out += "  string $missing[] = {};\n";
  out += "  if (!`objExists $expressionNode`) {\n";
  out += "    warning (\"speaku2: no node named '\" + $expressionNode + \"' for the expression targets; "
         "they are not keyed (regenerate with --expression-blendshape NAME)\");\n";
  out += "  } else {\n";
  for (const auto& track : animation.expressionTracks) {
    out += "    if (`attributeExists \"" + track.target + "\" $expressionNode`) {\n";
    for (const auto& k : track.keys) {
      out += "      setKeyframe -time " + melNumber(k.frame) + " -value " + melNumber(k.value) +
             " -inTangentType linear -outTangentType linear -attribute \"" + track.target + "\" $expressionNode;\n";
    }
    out += "    } else $missing[size($missing)] = \"" + track.target + "\";\n";
  }
  out += "    if (size($missing))\n";
  out += "      warning (\"speaku2: '\" + $expressionNode + \"' has no expression target \" + "
         "stringArrayToString($missing, \", \") + \"; those are not keyed (docs/emotions.md: add them or "
         "give --expression-map FILE)\");\n";
  out += "  }\n";
  return out;
}

}  // namespace

std::string formatMel(const Animation& animation) {
  const std::string unit = mayaTimeUnit(animation.fps);
  if (unit.empty()) throw InvalidArgument("mel: " + noMayaTimeUnitMessage(animation.fps));
  const std::string& node = animation.blendshapeNode;
  if (!isValidMayaNodeName(node)) throw InvalidArgument("mel: " + invalidMayaNodeNameMessage(node));
  if (!isValidMayaNodeName(animation.expressionNodeName())) {
    throw InvalidArgument("mel: " + invalidMayaNodeNameMessage(animation.expressionNodeName(), "--expression-blendshape"));
  }
  for (const auto* tracks : {&animation.tracks, &animation.expressionTracks}) {
    for (const auto& track : *tracks) {
      if (!isValidTargetName(track.target)) {
        throw InvalidArgument("mel: '" + track.target + "' is not a valid blendShape target name");
      }
    }
  }
  std::string out;
  out += "// Speak U2 keyframes (" + animation.strategy + " strategy, schema " + animation.schema +
         ", " + melNumber(animation.fps) + " fps, frames " + melNumber(animation.firstFrame) +
         "-" + melNumber(animation.lastFrame) + ").\n";
  out += "// In Maya: File > Source Script, or in the MEL Script Editor: source \"this_file.mel\";\n";
  const bool smooth = hasSmoothKeys(animation);
  out += "// Keys the targets of blendShape node " + node +
         (smooth ? " with linear tangents, fixed ones on smooth keys"
                 : " with linear tangents") +
         "; sets the scene time unit to " + unit + ".\n";
  out += "{\n";
  out += "  string $node = \"" + node + "\";\n";
  out += "  if (!`objExists $node`)\n";
  out += "    error (\"speaku2: no node named '\" + $node + \"' in the scene; select the face's "
         "blendShape node name and regenerate with --blendshape NAME\");\n";
  out += "  if (`nodeType $node` != \"blendShape\")\n";
  out += "    error (\"speaku2: '\" + $node + \"' is a \" + `nodeType $node` + \", not a blendShape "
         "node; regenerate with --blendshape NAME\");\n";
  out += "  string $targets[] = {";
  for (std::size_t i = 0; i < animation.tracks.size(); ++i) {
    out += (i ? ", " : "") + ("\"" + animation.tracks[i].target + "\"");
  }
  out += "};\n";
  out += "  string $t;\n";
  out += "  for ($t in $targets)\n";
  out += "    if (!`attributeExists $t $node`)\n";
  out += "      error (\"speaku2: blendShape node '\" + $node + \"' has no target '\" + $t + "
         "\"'; rename the target or regenerate with --map FILE\");\n";
  out += "  currentUnit -time " + unit + ";\n";
  // keyTangent reads angles in the scene's angular unit: degrees while keying, the user's after.
  if (smooth) out += "  string $angleUnit = `currentUnit -query -angle`;\n  currentUnit -angle degree;\n";
  for (const auto& track : animation.tracks) {
    if (track.keys.empty()) continue;
    out += "  // " + track.target + " (group " + track.group + ")\n";
    for (const auto& k : track.keys) {
      out += "  setKeyframe -time " + melNumber(k.frame) + " -value " + melNumber(k.value) +
             " -inTangentType linear -outTangentType linear -attribute \"" + track.target +
             "\" $node;\n";
    }
    if (!track.hasSmoothKeys()) continue;
    // Fixed tangents once every key exists. An unweighted curve is a cubic Hermite between two
    // keys' tangents (Autodesk's AnimX, CurveInterpolators::hermite), so the engine's segment is
    // reproduced exactly. Maya's tangent angle is measured against the scene's time unit,
    // frames: tan(angle) = weight change per frame (SideFX's "Converting keys between Maya and
    // Houdini": S = FPS * tan(angle); assimp's .anim importer reads 45 degrees as 1 per frame).
    out += "  keyTangent -attribute \"" + track.target + "\" -weightedTangents false $node;\n";
    for (std::size_t i = 0; i < track.keys.size(); ++i) out += melTangents(track, i);
  }
  if (smooth) out += "  currentUnit -angle $angleUnit;\n";
  out += melExpressions(animation);
  out += "  print (\"speaku2: keyed " + std::to_string(animation.keyCount()) + " keys on \" + $node + \"\\n\");\n";
  out += "}\n";
  return out;
}

}  // namespace speaku2::core
