#include "outputs.hpp"

#include <utility>

#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/keyframe.hpp"
#include "speaku2/core/timing_io.hpp"

namespace speaku2::pipeline::detail {

std::vector<std::filesystem::path> writeOutputs(const OutputSet& o,
                                                const std::vector<std::string>& formats,
                                                const std::filesystem::path& outDir,
                                                const std::string& name) {
  std::vector<std::pair<std::filesystem::path, std::string>> files;
  for (const auto& f : formats) {
    if (f == "words") {
      files.emplace_back(outDir / (name + ".words.tsv"), core::formatWordsTsv(*o.chart));
    } else if (f == "phones") {
      files.emplace_back(outDir / (name + ".phones.tsv"), core::formatPhonesTsv(*o.chart));
    } else if (f == "chart") {
      files.emplace_back(outDir / (name + ".chart.txt"), core::formatThesisChart(*o.chart, o.fps));
    } else if (f == "json") {
      files.emplace_back(outDir / (name + ".keys.json"), core::formatKeysJson(*o.animation));
    } else if (f == "mel") {
      files.emplace_back(outDir / (name + ".mel"), core::formatMel(*o.animation));
    } else {
      throw InvalidArgument("sync: unknown output format '" + f +
                            "'; known: words, phones, chart, json, mel");
    }
  }
  std::vector<std::filesystem::path> written;
  for (const auto& [path, content] : files) {
    core::writeFileAtomically(path, content);
    written.push_back(path);
  }
  return written;
}

}  // namespace speaku2::pipeline::detail
