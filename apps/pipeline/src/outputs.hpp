#pragma once
// Writing a sync's output files through the export registry (speaku2/formats/format.hpp):
// every format `sync --format` names is a formats::Format, written as OUTDIR/NAME<extension>.

#include <filesystem>
#include <optional>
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
  const std::vector<core::Pronunciation>* pronunciations = nullptr;  ///< may be null
  std::filesystem::path audioPath;
  double audioSec = 0.0;                            ///< 0 = unknown
  double fps = 24.0;                                ///< frames per second of frame-based outputs
  std::optional<std::filesystem::path> rigGlb;      ///< user's .glb for the glb format
};

/// Checks a format list ("all" allowed) before any work is done.
/// Throws InvalidArgument naming the unknown format and listing the valid ones.
void checkFormats(const std::vector<std::string>& formats);

/// Renders every requested format (formats::renderFormats): OUTDIR/NAME<ext> and its bytes,
/// for the caller to write with the run's other files as one set. Format names and
/// extensions: formats::allFormats() (docs/formats.md). The output pointers must not be null
/// (pronunciations may be). Throws InvalidArgument for an unknown format name, InputError for a
/// missing folder or a bad --rig file, and whatever a writer throws.
std::vector<std::pair<std::filesystem::path, std::string>> renderOutputs(const OutputSet& outputs,
                                                                       const std::vector<std::string>& formats,
                                                                       const std::filesystem::path& outDir,
                                                                       const std::string& name);

}  // namespace speaku2::pipeline::detail
