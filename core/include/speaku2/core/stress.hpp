#pragma once
// Which vowel of a word is stressed, for a language with a stress table (language.tsv `stress`,
// core/data/lang/it/stress.tsv): rows ENDING<TAB>VOWEL, the stressed vowel counted from the end
// of the word (1 the last), the longest ending of the word in the table winning, `*` for every
// word. Vowels are those of the word's phonemes (isVowel(): the glides y and w are not).

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "speaku2/core/phoneme.hpp"

namespace speaku2::core {

class StressTable {
 public:
  /// Parses a table. Throws InputError "stress: SOURCE: line N: ..." for a row that is not
  /// ENDING<TAB>NUMBER (1 to 9), an ending listed twice, or a table without a `*` row.
  static StressTable parse(std::string_view text, std::string_view sourceName);

  /// The stressed vowel of `word` counted from its end (1 the last): the row of its longest
  /// ending in the table. `word` is as typed; it is read in lower case with its apostrophes
  /// dropped, and endings of plain letters also against its accents folded (città: citta).
  int vowelFromEnd(std::string_view word) const;

  /// The index in `slots` of the stressed vowel of `word` said as `slots`: the vowelFromEnd()th
  /// vowel from the end, or the first vowel of a word with fewer. nullopt without a vowel.
  std::optional<std::size_t> stressedSlot(std::string_view word, const std::vector<PhonemeSlot>& slots) const;

  std::size_t size() const { return endings_.size(); }

 private:
  std::map<std::string, int, std::less<>> endings_;
  int default_ = 2;
};

}  // namespace speaku2::core
