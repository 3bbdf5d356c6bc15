#pragma once
// A real export context for the format tests: LJ Speech LJ001-0002 ("in being comparatively
// modern.", test_audio/) with its forced-alignment words and phones, keyed by the classic
// engine on the 16-group schema at 24 fps, exactly as `speaku2 sync` would key it.
#include <sstream>
#include <string>

#include "speaku2/core/data.hpp"
#include "speaku2/core/chart_pronunciation.hpp"
#include "speaku2/core/keyframe.hpp"
#include "speaku2/core/timing_io.hpp"
#include "speaku2/formats/format.hpp"

namespace speaku2::formats::testing {

inline const std::string kTestAudio = std::string(SPEAKU2_SOURCE_DIR) + "/test_audio/";

/// Phones from a `start<TAB>end<TAB>phone` file ("sil" rows kept: exporters treat them as rest).
inline std::vector<core::TimedPhone> readPhonesTsv(const std::string& path) {
  std::istringstream in(core::readTextFile(path));
  std::vector<core::TimedPhone> phones;
  core::TimedPhone p;
  while (in >> p.startSec >> p.endSec >> p.phone) phones.push_back(p);
  return phones;
}

/// `withPhones` false leaves chart.phones empty so exporters derive phones from pronunciations.
inline ExportContext ljContext(const std::string& schemaName = "sixteen", bool withPhones = true,
                               double fps = 24.0) {
  const std::string stem = kTestAudio + "LJ001-0002";
  ExportContext c;
  c.chart = core::parseTsvChart(core::readTextFile(stem + ".words.tsv"), stem + ".words.tsv");
  if (withPhones) c.chart.phones = readPhonesTsv(stem + ".phones.tsv");
  static const core::Phonemizer phonemizer;
  c.pronunciations = core::pronounceChart(c.chart, phonemizer);
  c.schema = core::loadSchema(schemaName);
  c.targets = core::defaultTargetMap(c.schema);
  core::KeyframeOptions options;
  options.fps = fps;
  c.animation = core::makeKeyframeStrategy("classic")->animate(c.chart, c.pronunciations, c.schema,
                                                                c.targets, options);
  c.audioPath = stem + ".wav";
  c.name = "LJ001-0002";
  c.fps = fps;
  c.audioSec = 1.89955;  // the recording's length (last sil row's end)
  return c;
}

/// Splits text into lines (no trailing empty line).
inline std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

}  // namespace speaku2::formats::testing
