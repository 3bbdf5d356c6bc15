#pragma once
// Which of a script's spoken readings the recording says ("2024" as twenty twenty four or two
// thousand twenty four, "Dr." as doctor or drive; core::ScriptWord::otherReadings): each
// group of words with other readings is decoded again, with the words around it, against a
// grammar that offers every reading, and the reading on the best path is kept.

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "speaku2/audio/signal.hpp"
#include "speaku2/core/phonemizer.hpp"
#include "speaku2/core/script.hpp"
#include "speaku2/core/timing.hpp"

namespace speaku2::align {

struct ReadingOptions {
  /// PocketSphinx acoustic model folder (the acoustic aligner's).
  std::filesystem::path modelDir = SPEAKU2_DEFAULT_PS_MODEL;
  /// Audio decoded beyond the word before and the word after the group, s: room for words the
  /// first alignment squeezed or stretched with the wrong reading.
  double marginSec = 0.3;
};

/// The reading chosen for one group of words (core::withReadings() takes these).
struct ReadingChoice {
  std::size_t wordIndex = 0;  ///< first word of the group in the script words
  std::size_t reading = 0;    ///< 0: the first reading; r: otherReadings[r - 1]
};

/// For each word of `words` with other readings (in order), the reading `signal` says there.
/// `chart` is an alignment of `words` (first readings, same count): it says where to listen,
/// from the start of the word before the group to the end of the word after it, plus
/// ReadingOptions::marginSec. `pronounce` gives each reading's words their pronunciations
/// (their dictionary variants are offered too). A group whose audio matches no reading keeps
/// the first. Deterministic: the same input gives the same choices.
/// Throws InputError when the model cannot be loaded, InvalidArgument when `chart` has another
/// number of words or `signal` another rate than audio::kAnalysisRateHz.
std::vector<ReadingChoice> chooseReadings(const audio::Signal& signal, const std::vector<core::ScriptWord>& words,
                                          const core::TimingChart& chart,
                                          const std::function<core::Pronunciation(const std::string&)>& pronounce,
                                          const ReadingOptions& options = {});

}  // namespace speaku2::align
