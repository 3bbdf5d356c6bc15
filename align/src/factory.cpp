// The aligner registry (factory.hpp).
#include "speaku2/align/factory.hpp"

#include <algorithm>
#include <mutex>

#include "speaku2/align/acoustic_aligner.hpp"
#include "speaku2/align/energy_aligner.hpp"
#include "speaku2/align/fast_speech.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/text.hpp"

namespace speaku2::align {
namespace {

struct Registry {
  std::mutex mutex;
  std::vector<AlignerEntry> entries;
  bool builtinsDone = false;
};

Registry& registry() {
  static Registry r;
  return r;
}

void addLocked(Registry& r, AlignerEntry entry) {
  auto it = std::find_if(r.entries.begin(), r.entries.end(),
                         [&](const AlignerEntry& e) { return e.name == entry.name; });
  if (it != r.entries.end()) {
    *it = std::move(entry);
  } else {
    r.entries.push_back(std::move(entry));
  }
}

// "auto" as the acoustic aligner: the same, with a second try for fast speech (fast_speech.hpp).
std::unique_ptr<Aligner> makeAutoAcoustic(const AlignerConfig& c) {
  AcousticOptions lenient;
  lenient.mismatchErrorShare = 0.0;
  lenient.squeezedErrorShare = 0.0;
  return std::make_unique<FastSpeechRetry>(makeAcousticAligner(c), makeAcousticAligner(c, lenient),
                                           std::make_unique<EnergyAligner>());
}

// The built-in aligners, one line each: name, maker, available(config), priority for "auto"
// (the available one with the highest priority wins).
void registerBuiltinAligners(Registry& r) {
  addLocked(r, {"energy",
                [](const AlignerConfig&) { return std::make_unique<EnergyAligner>(); },
                [](const AlignerConfig&) { return true; }, 0});
  addLocked(r, {"naive",
                [](const AlignerConfig&) {
                  EnergyAlignerOptions o;
                  o.naive = true;
                  return std::make_unique<EnergyAligner>(o);
                },
                [](const AlignerConfig&) { return true; }, -100});
  addLocked(r, {"acoustic", [](const AlignerConfig& c) { return makeAcousticAligner(c); },
                acousticAvailable, 10, makeAutoAcoustic});
  // The acoustic aligner without the refinement of edges next to silence: the decoder's own
  // (docs/acoustic-aligner.md, Options).
  addLocked(r, {"acoustic-plain",
                [](const AlignerConfig& c) {
                  AcousticOptions o;
                  o.name = "acoustic-plain";
                  o.refineEdges = false;
                  return makeAcousticAligner(c, o);
                },
                acousticAvailable, 5});
  // The word pass scores every other frame (and so the phone alignment on its scores; a phone
  // decode of its own, where one is needed, too): faster, less accurate (docs/acoustic-aligner.md,
  // Options). The aligner's own senone table scores every frame whatever -ds says, so where it
  // works this is the acoustic aligner under another name, kept for the scripts that use it.
  addLocked(r, {"acoustic-fast",
                [](const AlignerConfig& c) {
                  AcousticOptions o;
                  o.name = "acoustic-fast";
                  o.wordPassDownsample = 2;
                  o.phonePassDownsample = 2;
                  return makeAcousticAligner(c, o);
                },
                acousticAvailable, 4});
}

Registry& ready() {
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  if (!r.builtinsDone) {
    registerBuiltinAligners(r);
    r.builtinsDone = true;
  }
  return r;
}

std::string joined(const std::vector<std::string>& v) { return core::joined(v, ", "); }

}  // namespace

void registerAligner(AlignerEntry entry) {
  if (entry.name.empty() || !entry.make) {
    throw InvalidArgument("align: registerAligner needs a name and a maker");
  }
  if (!entry.available) entry.available = [](const AlignerConfig&) { return true; };
  Registry& r = ready();
  std::lock_guard lock(r.mutex);
  addLocked(r, std::move(entry));
}

std::vector<std::string> alignerNames() {
  Registry& r = ready();
  std::lock_guard lock(r.mutex);
  std::vector<std::string> names{"auto"};
  for (const auto& e : r.entries) names.push_back(e.name);
  std::sort(names.begin(), names.end());
  return names;
}

std::string resolveAlignerName(std::string_view name, const AlignerConfig& config) {
  Registry& r = ready();
  std::lock_guard lock(r.mutex);
  if (name != "auto") {
    for (const auto& e : r.entries) {
      if (e.name == name) return e.name;
    }
    std::vector<std::string> names{"auto"};
    for (const auto& e : r.entries) names.push_back(e.name);
    throw InvalidArgument("align: unknown aligner '" + std::string(name) + "'; known: " + joined(names));
  }
  const AlignerEntry* best = nullptr;
  for (const auto& e : r.entries) {
    if (e.available(config) && (!best || e.autoPriority > best->autoPriority)) best = &e;
  }
  return best ? best->name : "energy";
}

std::unique_ptr<Aligner> makeAligner(std::string_view name, const AlignerConfig& config) {
  const std::string resolved = resolveAlignerName(name, config);
  Registry& r = ready();
  AlignerEntry entry;
  {
    std::lock_guard lock(r.mutex);
    for (const auto& e : r.entries) {
      if (e.name == resolved) entry = e;
    }
  }
  if (!entry.available(config)) {
    throw InputError("align: the '" + resolved + "' aligner is not available for language '" +
                     config.language + "' (is its model installed? see scripts/setup.sh); use "
                     "--aligner energy or auto");
  }
  return name == "auto" && entry.makeAuto ? entry.makeAuto(config) : entry.make(config);
}

}  // namespace speaku2::align
