#include "speaku2/formats/format.hpp"

#include <algorithm>

#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/keyframe.hpp"
#include "speaku2/core/keys_output.hpp"
#include "speaku2/core/text.hpp"
#include "speaku2/core/timing_io.hpp"
#include "speaku2/formats/arkit.hpp"
#include "speaku2/formats/gltf.hpp"
#include "speaku2/formats/mouth_cues.hpp"
#include "speaku2/formats/phones.hpp"
#include "speaku2/formats/rig_scripts.hpp"
#include "speaku2/formats/text_formats.hpp"

namespace speaku2::formats {
namespace {

std::string validList() { return core::joined(formatNames(), ", ") + ", all"; }

}  // namespace

const std::vector<Format>& allFormats() {
  using C = const ExportContext&;
  static const std::vector<Format> kFormats = {
      {"words", ".words.tsv", "word timings: start<TAB>end<TAB>word, seconds",
       [](C c) { return core::formatWordsTsv(c.chart); }},
      {"phones", ".phones.tsv", "phone timings: start<TAB>end<TAB>ARPAbet phone, seconds",
       [](C c) {
         // The phones the other formats show: the aligner's, and words it gave none spread.
         core::TimingChart phones;
         phones.phones = exportPhones(c);
         return core::formatPhonesTsv(phones);
       }},
      {"chart", ".chart.txt", "the thesis' timing chart: word\\start\\end\\emotion, frames",
       [](C c) { return core::formatThesisChart(c.chart, c.fps); }},
      {"chart-json", ".chart.json",
       "the timing chart as JSON: words and phones in seconds with confidence, source and flags "
       "(what --corrections reads back)",
       [](C c) { return core::formatJsonChart(c.chart); }},
      {"json", ".keys.json", "keys per blendshape target as JSON",
       [](C c) { return core::formatKeysJson(c.animation); }},
      {"mel", ".mel", "Maya MEL script keying the blendShape node (setKeyframe)",
       [](C c) { return core::formatMel(c.animation); }, true},
      {"anim", ".anim", "Maya ASCII .anim for the animImportExport plug-in",
       [](C c) { return formatMayaAnim(c.animation); }, true},
      {"blender", ".blender.py", "Blender Python script keying the mesh's shape keys",
       [](C c) { return formatBlenderScript(c); }},
      {"glb", ".glb", "glTF 2.0 binary: the demo head (or --rig .glb) with morph-weight animation",
       [](C c) { return formatGlb(c); }},
      {"textgrid", ".TextGrid", "Praat TextGrid (long text) with words and phones tiers",
       [](C c) { return formatTextGrid(c); }},
      {"audacity", ".labels.txt", "Audacity label track of the words",
       [](C c) { return formatAudacityLabels(c.chart); }},
      {"dat", ".dat", "Moho/Papagayo switch file (MohoSwitch1, Preston Blair names)",
       [](C c) { return formatMohoDat(c); }},
      {"rhubarb-json", ".rhubarb.json", "Rhubarb Lip Sync JSON mouth cues (shapes A-H, X)",
       [](C c) { return formatRhubarbJson(c); }},
      {"rhubarb-tsv", ".rhubarb.tsv", "Rhubarb Lip Sync TSV mouth cues: start<TAB>shape",
       [](C c) { return formatRhubarbTsv(c); }},
      {"arkit-csv", ".arkit.csv", "ARKit 52 blendshape weights per frame (CSV)",
       [](C c) { return formatArkitCsv(c); }},
      {"arkit-json", ".arkit.json", "ARKit 52 blendshape weights per frame (JSON)",
       [](C c) { return formatArkitJson(c); }},
  };
  return kFormats;
}

std::string formatProblemAtFps(const Format& format, double fps) {
  if (!format.mayaTime || !core::mayaTimeUnit(fps).empty()) return "";
  return core::noMayaTimeUnitMessage(fps);
}

std::vector<std::string> formatNames() {
  std::vector<std::string> names;
  for (const auto& f : allFormats()) names.push_back(f.name);
  return names;
}

std::vector<const Format*> selectFormats(const std::vector<std::string>& names) {
  std::vector<const Format*> out;
  auto add = [&out](const Format* f) {
    if (std::find(out.begin(), out.end(), f) == out.end()) out.push_back(f);
  };
  for (const auto& raw : names) {
    const std::string name = core::trimmed(raw);
    if (name.empty()) continue;
    if (name == "all") {
      for (const auto& f : allFormats()) add(&f);
      continue;
    }
    const auto& all = allFormats();
    const auto it = std::find_if(all.begin(), all.end(), [&](const Format& f) { return f.name == name; });
    if (it == all.end()) {
      throw InvalidArgument("formats: unknown format '" + name + "'; valid: " + validList());
    }
    add(&*it);
  }
  if (out.empty()) throw InvalidArgument("formats: no format given; valid: " + validList());
  return out;
}

std::vector<const Format*> selectFormats(std::string_view list) {
  std::vector<std::string> names;
  size_t pos = 0;
  while (pos <= list.size()) {
    const size_t comma = list.find(',', pos);
    names.emplace_back(list.substr(pos, comma == std::string_view::npos ? std::string_view::npos : comma - pos));
    if (comma == std::string_view::npos) break;
    pos = comma + 1;
  }
  return selectFormats(names);
}

std::vector<std::pair<std::filesystem::path, std::string>> renderFormats(
    const ExportContext& context, const std::vector<const Format*>& formats, const std::filesystem::path& outDir) {
  ExportContext here = context;
  here.outDir = outDir;
  std::vector<std::pair<std::filesystem::path, std::string>> files;
  for (const Format* f : formats) {
    files.emplace_back(outDir / (context.name + f->extension), f->writer(here));
  }
  return files;
}

std::vector<std::filesystem::path> writeFormats(const ExportContext& context,
                                                const std::vector<const Format*>& formats,
                                                const std::filesystem::path& outDir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(outDir, ec)) {
    throw InputError("formats: output folder " + outDir.string() +
                     " does not exist; create it or choose another with -o");
  }
  // Render everything first: a failing writer leaves no file of this export behind.
  const auto files = renderFormats(context, formats, outDir);
  core::writeFilesAtomically(files);
  std::vector<std::filesystem::path> written;
  for (const auto& f : files) written.push_back(f.first);
  return written;
}

}  // namespace speaku2::formats
