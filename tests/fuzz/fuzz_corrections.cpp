// Corrections files (`sync --corrections FILE`): any timing format sync writes, told apart by
// content and extension, read as readCorrections reads them, then matched against a script
// and a recorded run of it (planCorrections, checkChartFrameRate), as sync does before it
// aligns. The script and the run are test_audio/LJ001-0001's (its text and words.tsv), which
// the seeds correct. readCorrections reads a path: the bytes go to this process's scratch
// folder under each extension that changes how they are read.
#include <fstream>

#include "fuzz_common.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/scratch.hpp"
#include "speaku2/core/script.hpp"
#include "speaku2/core/timing_io.hpp"
#include "speaku2/pipeline/corrections.hpp"

namespace {

namespace fs = std::filesystem;
namespace pipeline = speaku2::pipeline;

const fs::path kClip = fs::path(SPEAKU2_SOURCE_DIR) / "test_audio" / "LJ001-0001";
constexpr double kFps = 24.0;

}  // namespace

SPEAKU2_FUZZ_TARGET({
  static const auto script =
      speaku2::core::tokenizeScript(speaku2::core::readTextFile(kClip.string() + ".txt"), "script");
  static const auto history = pipeline::alignedHistory(
      speaku2::core::parseChart(speaku2::core::readTextFile(kClip.string() + ".words.tsv"),
                                speaku2::core::ChartFormat::Tsv, kFps, "words.tsv"),
      kFps);
  static const fs::path dir = speaku2::core::processScratchFolder();
  for (const char* name : {"take.words.tsv", "take.TextGrid", "take.chart.txt", "take.json"}) {
    const fs::path path = dir / name;
    std::ofstream(path, std::ios::binary | std::ios::trunc).write(input.data(), static_cast<std::streamsize>(input.size()));
    try {
      std::string format;
      const auto chart = pipeline::readCorrections(path, kFps, &format);
      pipeline::checkChartFrameRate(input, kFps, history, path.string(), "corrections");
      (void)pipeline::planCorrections(script, chart, history, pipeline::correctionToleranceSec(format, kFps),
                                      path.string());
    } catch (const speaku2::Error&) {
    }
  }
})
