#include "speaku2/formats/arkit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "speaku2/core/error.hpp"
#include "speaku2/formats/group_table.hpp"
#include "speaku2/formats/text_formats.hpp"

namespace speaku2::formats {
namespace {

// Index of the schema group a track stands for: by group name, else by its target in the map.
size_t groupIndexOf(const ExportContext& context, const core::Track& track) {
  const auto& groups = context.schema.groups;
  for (size_t g = 0; g < groups.size(); ++g) {
    if (groups[g].name == track.group) return g;
  }
  const auto& targets = context.targets.targets;
  const auto it = std::find(targets.begin(), targets.end(), track.target);
  if (it != targets.end()) return static_cast<size_t>(it - targets.begin());
  throw InvalidArgument("formats: arkit: track '" + track.target + "' (group '" + track.group +
                        "') is not a group of schema " + context.schema.name +
                        "; export with the schema the keys were made with");
}

/// Weights carry 4 decimals in both files, rounded once the same way (printf's own rounding of
/// the CSV differed from the JSON's in the 4th decimal for values like 0.05625).
double round4(double w) { return std::round(w * 1e4) / 1e4; }

std::string weight4(double w) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%.4f", round4(w));
  return buf;
}

}  // namespace

const std::vector<std::string>& arkitNames() {
  static const std::vector<std::string> kNames = {
      "eyeBlinkLeft",     "eyeLookDownLeft",  "eyeLookInLeft",       "eyeLookOutLeft",
      "eyeLookUpLeft",    "eyeSquintLeft",    "eyeWideLeft",         "eyeBlinkRight",
      "eyeLookDownRight", "eyeLookInRight",   "eyeLookOutRight",     "eyeLookUpRight",
      "eyeSquintRight",   "eyeWideRight",     "jawForward",          "jawLeft",
      "jawRight",         "jawOpen",          "mouthClose",          "mouthFunnel",
      "mouthPucker",      "mouthLeft",        "mouthRight",          "mouthSmileLeft",
      "mouthSmileRight",  "mouthFrownLeft",   "mouthFrownRight",     "mouthDimpleLeft",
      "mouthDimpleRight", "mouthStretchLeft", "mouthStretchRight",   "mouthRollLower",
      "mouthRollUpper",   "mouthShrugLower",  "mouthShrugUpper",     "mouthPressLeft",
      "mouthPressRight",  "mouthLowerDownLeft", "mouthLowerDownRight", "mouthUpperUpLeft",
      "mouthUpperUpRight", "browDownLeft",    "browDownRight",       "browInnerUp",
      "browOuterUpLeft",  "browOuterUpRight", "cheekPuff",           "cheekSquintLeft",
      "cheekSquintRight", "noseSneerLeft",    "noseSneerRight",      "tongueOut"};
  return kNames;
}

ArkitFrames arkitWeights(const ExportContext& context) {
  const auto& names = arkitNames();
  const auto blends = groupParams("arkit", context.schema, names, 0.0, 1.0);
  const auto& anim = context.animation;
  ArkitFrames out;
  out.fps = anim.fps;
  const int lastFrame = std::max(0, static_cast<int>(std::ceil(anim.lastFrame)));
  out.rows.assign(static_cast<size_t>(lastFrame) + 1, std::vector<double>(names.size(), 0.0));
  for (const auto& track : anim.tracks) {
    const auto& blend = blends[groupIndexOf(context, track)];
    std::vector<std::pair<size_t, double>> sparse;
    for (const auto& [name, value] : blend) {
      sparse.emplace_back(static_cast<size_t>(std::find(names.begin(), names.end(), name) - names.begin()), value);
    }
    for (int f = 0; f <= lastFrame; ++f) {
      const double w = track.valueAt(f);
      if (w == 0.0) continue;
      for (const auto& [s, value] : sparse) out.rows[static_cast<size_t>(f)][s] += w * value;
    }
  }
  // The expression layer's tracks are ARKit shapes already (their group is the ARKit name): they
  // add to the visemes' shapes (a smile on a spread vowel), the mouth corners already giving way
  // to a lip closure (core/expression_layer.hpp).
  for (const auto& track : anim.expressionTracks) {
    const auto at = std::find(names.begin(), names.end(), track.group);
    if (at == names.end()) continue;
    const auto s = static_cast<size_t>(at - names.begin());
    for (int f = 0; f <= lastFrame; ++f) out.rows[static_cast<size_t>(f)][s] += track.valueAt(f);
  }
  for (auto& row : out.rows) {
    for (double& w : row) w = std::clamp(w, 0.0, 1.0);
  }
  return out;
}

std::string formatArkitCsv(const ExportContext& context) {
  const auto frames = arkitWeights(context);
  std::string out;
  const auto& names = arkitNames();
  for (size_t s = 0; s < names.size(); ++s) out += (s ? "," : "") + names[s];
  out += "\n";
  for (const auto& row : frames.rows) {
    for (size_t s = 0; s < row.size(); ++s) out += (s ? "," : "") + weight4(row[s]);
    out += "\n";
  }
  return out;
}

std::string formatArkitJson(const ExportContext& context) {
  const auto frames = arkitWeights(context);
  std::ostringstream os;
  os << "{\n  \"fps\": " << formatSeconds(frames.fps) << ",\n  \"names\": [";
  const auto& names = arkitNames();
  for (size_t s = 0; s < names.size(); ++s) os << (s ? ", " : "") << '"' << names[s] << '"';
  os << "],\n  \"frames\": [\n";
  for (size_t f = 0; f < frames.rows.size(); ++f) {
    os << "    {\"frame\": " << f << ", \"time\": " << formatSeconds(static_cast<double>(f) / frames.fps)
       << ", \"weights\": [";
    for (size_t s = 0; s < names.size(); ++s) os << (s ? ", " : "") << formatSeconds(round4(frames.rows[f][s]));
    os << "]}" << (f + 1 < frames.rows.size() ? "," : "") << "\n";
  }
  os << "  ]\n}\n";
  return os.str();
}

}  // namespace speaku2::formats
