#pragma once
// Per-phoneme duration model (mean and SD in ms) from core/data/durations/<lang>.tsv, and the
// broad acoustic classes the energy aligner scores frames against.

#include <string_view>
#include <vector>

#include "speaku2/core/phoneme.hpp"
#include "speaku2/core/phonemizer.hpp"

namespace speaku2::align::detail {

struct PhoneDuration {
  double meanSec = 0.08;
  double sdSec = 0.04;
};

/// Table for `language` ("en"); phones the table lacks get its overall mean.
/// Throws InputError naming the embedded file and line for a malformed table.
class DurationModel {
 public:
  explicit DurationModel(std::string_view language = "en");
  PhoneDuration of(core::Phoneme ph) const;
  /// Sum of the means of the word's phonemes (holds count as nothing); at least one default phone.
  double expectedWordSec(const core::Pronunciation& pron) const;

 private:
  std::vector<PhoneDuration> table_;  // by Phoneme enum value
};

/// Broad acoustic classes the frames are scored against.
enum class BroadClass { Silence, Vowel, Approximant, Nasal, VoicedFricative, StrongFricative,
                        WeakFricative, Stop, kCount };
inline constexpr int kBroadClassCount = static_cast<int>(BroadClass::kCount);

BroadClass broadClassOf(core::Phoneme ph);
bool isStop(core::Phoneme ph);

}  // namespace speaku2::align::detail
