#pragma once
// Aligners by name: "energy", "acoustic", "auto" (acoustic when it is available for the
// language, else energy). New aligners register a maker once; the built-in ones are
// registered in align/src/factory.cpp, registerBuiltinAligners().
//
// A new built-in aligner is one more line in registerBuiltinAligners() (align/src/factory.cpp):
// its name, its maker, whether it is available for a config, and its priority for "auto".
// (A static registrar object in another .cpp of this static library would be dropped by the
// linker when nothing else references that object file, so registration is explicit.)

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "speaku2/align/aligner.hpp"

namespace speaku2::align {

struct AlignerConfig {
  std::string language = "en";          ///< language of the script (ISO 639-1)
  std::filesystem::path acousticModel;  ///< empty: the aligner's default model
  int threads = 1;                      ///< cores one alignment may use (AcousticOptions::threads)
};

struct AlignerEntry {
  std::string name;
  std::function<std::unique_ptr<Aligner>(const AlignerConfig&)> make;
  /// Whether make() can work for this config (model installed, language supported).
  std::function<bool(const AlignerConfig&)> available;
  /// Preference for "auto": the available entry with the highest priority wins.
  int autoPriority = 0;
  /// What "auto" makes when it resolves to this entry; empty: `make`. The acoustic aligner's
  /// adds the second try for fast speech (fast_speech.hpp).
  std::function<std::unique_ptr<Aligner>(const AlignerConfig&)> makeAuto;
};

/// Adds or replaces an aligner by name. Throws InvalidArgument for an empty name or maker.
void registerAligner(AlignerEntry entry);

/// Names of the registered aligners plus "auto", sorted.
std::vector<std::string> alignerNames();

/// "auto" resolves to the available aligner with the highest autoPriority ("energy" is always
/// available) and makes it with its entry's makeAuto when it has one. Throws InvalidArgument for an unknown name (listing the known ones) and
/// InputError when a named aligner is not available (saying what to install).
std::unique_ptr<Aligner> makeAligner(std::string_view name, const AlignerConfig& config = {});

/// What "auto" resolves to for `config`.
std::string resolveAlignerName(std::string_view name, const AlignerConfig& config = {});

}  // namespace speaku2::align
