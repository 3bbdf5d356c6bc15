#include "speaku2/formats/mouth_cues.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>

#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/timing.hpp"
#include "speaku2/formats/group_table.hpp"
#include "speaku2/formats/phones.hpp"

namespace speaku2::formats {
namespace {

constexpr double kCueStepSec = 0.01;  // Rhubarb writes times in centiseconds

double roundToStep(double sec) { return std::round(sec / kCueStepSec) * kCueStepSec; }

std::string centi(double sec) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", sec);
  return buf;
}

const std::map<std::string, std::string>& mohoNames() {
  static const std::map<std::string, std::string> names = [] {
    std::map<std::string, std::string> out;
    const auto text = core::embeddedData("rhubarb/moho.tsv");
    if (!text) throw InputError("formats: embedded data rhubarb/moho.tsv is missing (broken build?)");
    std::string_view rest = *text;
    while (!rest.empty()) {
      const size_t nl = rest.find('\n');
      std::string_view line = rest.substr(0, nl);
      rest = (nl == std::string_view::npos) ? std::string_view{} : rest.substr(nl + 1);
      if (line.empty() || line.front() == '#') continue;
      const size_t tab = line.find('\t');
      if (tab == std::string_view::npos) {
        throw InputError("formats: rhubarb/moho.tsv: line '" + std::string(line) + "' has no tab");
      }
      out[std::string(line.substr(0, tab))] = std::string(line.substr(tab + 1));
    }
    return out;
  }();
  return names;
}

}  // namespace

std::vector<MouthCue> mouthCues(const ExportContext& context) {
  static const core::VisemeSchema schema = core::loadSchema("preston-blair");
  const std::string rest = schema.restGroup >= 0 ? schema.groups[static_cast<size_t>(schema.restGroup)].name : "X";
  const auto phones = exportPhones(context);
  if (phones.empty() && !context.chart.words.empty()) {
    throw InvalidArgument("formats: mouth cues need phones: the chart has none and no "
                          "pronunciations were given (run sync, or keys with a phonemizer)");
  }
  const double duration = roundToStep(exportDurationSec(context));
  std::vector<MouthCue> raw;
  double cursor = 0.0;
  for (const auto& p : phones) {
    const int g = groupOfPhone(schema, p.phone);
    const std::string shape = g >= 0 ? schema.groups[static_cast<size_t>(g)].name : rest;
    const double start = std::max(p.startSec, cursor);
    const double end = p.endSec;
    if (end <= start) continue;
    if (start - cursor >= kMinRestSec || raw.empty()) {
      if (start > cursor) raw.push_back({cursor, start, rest});
    } else if (!raw.empty()) {
      raw.back().endSec = start;  // a short gap keeps the previous shape
    }
    raw.push_back({start, end, shape});
    cursor = end;
  }
  if (cursor < duration || raw.empty()) raw.push_back({cursor, std::max(duration, cursor), rest});

  std::vector<MouthCue> cues;
  for (auto cue : raw) {
    cue.startSec = roundToStep(cue.startSec);
    cue.endSec = roundToStep(cue.endSec);
    if (!cues.empty()) cue.startSec = cues.back().endSec;
    if (cue.endSec <= cue.startSec + 1e-9) continue;
    if (!cues.empty() && cues.back().shape == cue.shape) {
      cues.back().endSec = cue.endSec;
    } else {
      cues.push_back(cue);
    }
  }
  if (cues.empty()) cues.push_back({0.0, 0.0, rest});
  return cues;
}

std::string formatRhubarbJson(const ExportContext& context) {
  const auto cues = mouthCues(context);
  // Written by hand (not nlohmann::dump) to keep Rhubarb's two-decimal times and layout.
  std::string out = "{\n  \"metadata\": {\n    \"soundFile\": ";
  out += nlohmann::json(context.audioPath.string()).dump();
  out += ",\n    \"duration\": " + centi(cues.back().endSec) + "\n  },\n  \"mouthCues\": [\n";
  for (size_t i = 0; i < cues.size(); ++i) {
    out += "    { \"start\": " + centi(cues[i].startSec) + ", \"end\": " + centi(cues[i].endSec) +
           ", \"value\": \"" + cues[i].shape + "\" }" + (i + 1 < cues.size() ? "," : "") + "\n";
  }
  return out + "  ]\n}\n";
}

std::string formatRhubarbTsv(const ExportContext& context) {
  const auto cues = mouthCues(context);
  std::string out;
  for (const auto& c : cues) out += centi(c.startSec) + "\t" + c.shape + "\n";
  out += centi(cues.back().endSec) + "\tX\n";
  return out;
}

std::string formatMohoDat(const ExportContext& context) {
  if (context.fps <= 0.0) throw InvalidArgument("formats: fps must be > 0, got " + std::to_string(context.fps));
  const auto& names = mohoNames();
  std::string out = "MohoSwitch1\n";
  std::string lastName;
  std::vector<std::pair<int, std::string>> lines;
  const auto cues = mouthCues(context);
  const MouthCue* shown = nullptr;  // the cue on the last line
  // How much of Moho frame m's span (half a frame either side of its time, (m - 1) / fps) a cue covers.
  const auto covers = [&](const MouthCue& cue, int m) {
    const double lo = (double(m - 1) - 0.5) / context.fps, hi = lo + 1.0 / context.fps;
    return std::max(0.0, std::min(cue.endSec, hi) - std::max(cue.startSec, lo));
  };
  for (const auto& c : cues) {
    const auto it = names.find(c.shape);
    if (it == names.end()) throw InputError("formats: rhubarb/moho.tsv has no name for shape " + c.shape);
    int frame = core::secondsToFrame(c.startSec, context.fps) + 1;  // Moho frames are 1-based
    // Two cues that start on one frame: the one covering more of the frame shows there. When
    // that is the earlier one (a short closure before a long vowel), this cue starts on the
    // next frame if it reaches it; a cue that covers most of no frame is not drawn.
    if (shown != nullptr && lines.back().first >= frame) {
      const int f = lines.back().first;
      if (covers(*shown, f) >= covers(c, f)) {
        frame = f + 1;
        if (covers(c, frame) <= 0.0) continue;
      } else {
        lines.pop_back();
      }
    }
    lines.emplace_back(frame, it->second);
    shown = &c;
  }
  // Speech that runs to the end of the recording: the mouth still closes after the last cue, as
  // Papagayo's export and our keys (every target back to 0) do; Moho holds the last drawing.
  const auto rest = names.find("X");
  if (rest != names.end() && !lines.empty() && lines.back().second != rest->second) {
    const int end = core::secondsToFrame(cues.back().endSec, context.fps) + 1;
    lines.emplace_back(std::max(end, lines.back().first + 1), rest->second);
  }
  for (const auto& [frame, name] : lines) {
    if (name == lastName) continue;
    out += std::to_string(frame) + " " + name + "\n";
    lastName = name;
  }
  return out;
}

}  // namespace speaku2::formats
