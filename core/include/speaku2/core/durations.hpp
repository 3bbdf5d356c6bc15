#pragma once
// Per-phoneme duration model (mean and SD in seconds) from core/data/lang/<lang>/durations.tsv: the
// energy aligner's prior, and how the keyframe engine places phones in a word when a chart
// gives word times only.

#include <optional>
#include <string_view>
#include <vector>

#include "speaku2/core/phoneme.hpp"
#include "speaku2/core/phonemizer.hpp"

namespace speaku2::core {

struct PhoneDuration {
  double meanSec = 0.08;
  double sdSec = 0.04;
};

/// Table for `language` ("en"); phones the table lacks take their ARPAbet twin's row (AX is
/// AH), else the table's overall mean. A row with the stress digit 1 ("AA1", Italian's table)
/// is the vowel when stressed (Pronunciation::stress); without one a stressed vowel takes the
/// plain row.
/// Throws InvalidArgument for a language with no table and InputError naming the embedded file
/// and line for a malformed one.
class DurationModel {
 public:
  explicit DurationModel(std::string_view language = "en");
  PhoneDuration of(Phoneme ph, bool stressed = false) const;
  /// Sum of the means of the word's phonemes (holds count as nothing, its stressed vowel as
  /// stressed); at least one default phone.
  double expectedWordSec(const Pronunciation& pron) const;

 private:
  std::vector<PhoneDuration> table_;  // by Phoneme enum value
  std::vector<std::optional<PhoneDuration>> stressed_;  // the stressed rows, by Phoneme
};

}  // namespace speaku2::core
