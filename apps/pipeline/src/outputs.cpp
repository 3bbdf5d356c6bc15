#include "outputs.hpp"

#include "speaku2/core/error.hpp"
#include "speaku2/formats/format.hpp"

namespace speaku2::pipeline::detail {

void checkFormats(const std::vector<std::string>& formats) { (void)formats::selectFormats(formats); }

std::vector<std::pair<std::filesystem::path, std::string>> renderOutputs(const OutputSet& o,
                                                                       const std::vector<std::string>& formatNames,
                                                                       const std::filesystem::path& outDir,
                                                                       const std::string& name) {
  if (o.chart == nullptr || o.animation == nullptr || o.schema == nullptr || o.targets == nullptr) {
    throw InvalidArgument("sync: internal: output set without chart, animation, schema or map");
  }
  const auto selected = formats::selectFormats(formatNames);
  formats::ExportContext context;
  context.chart = *o.chart;
  context.animation = *o.animation;
  context.schema = *o.schema;
  context.targets = *o.targets;
  context.audioPath = o.audioPath;
  context.name = name;
  context.fps = o.fps;
  if (o.pronunciations != nullptr) context.pronunciations = *o.pronunciations;
  context.audioSec = o.audioSec;
  context.rigGlb = o.rigGlb;
  return formats::renderFormats(context, selected, outDir);
}

}  // namespace speaku2::pipeline::detail
