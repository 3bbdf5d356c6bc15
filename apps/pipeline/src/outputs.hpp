#pragma once
// Writing a sync's output files. ONE function, so the format registry can take over here.

#include <filesystem>
#include <string>
#include <vector>

#include "speaku2/core/animation.hpp"
#include "speaku2/core/phonemizer.hpp"
#include "speaku2/core/timing.hpp"
#include "speaku2/core/viseme_schema.hpp"

namespace speaku2::pipeline::detail {

struct OutputSet {
  const core::TimingChart* chart = nullptr;
  const core::Animation* animation = nullptr;
  const core::VisemeSchema* schema = nullptr;
  const core::TargetMap* targets = nullptr;
  const std::vector<core::Pronunciation>* pronunciations = nullptr;
  std::filesystem::path audioPath;
  double audioSec = 0.0;
  double fps = 24.0;
};

/// Renders every requested format first, then writes OUTDIR/NAME.<ext> atomically, so an error
/// in one format leaves no file behind. Formats: words (.words.tsv), phones (.phones.tsv),
/// chart (.chart.txt, the thesis' format), json (.keys.json), mel (.mel).
/// Throws InvalidArgument for an unknown format name, InputError for an unwritable folder.
std::vector<std::filesystem::path> writeOutputs(const OutputSet& outputs,
                                                const std::vector<std::string>& formats,
                                                const std::filesystem::path& outDir,
                                                const std::string& name);

}  // namespace speaku2::pipeline::detail
