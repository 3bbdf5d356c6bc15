#pragma once
// Roman numerals in a script (lang/en/roman.tsv, named by language.tsv `roman`): "Henry VIII"
// is Henry the eighth, "Chapter IV" chapter four, "an IV drip" I V. The readings go to the
// tokenizer's spoken variants, so the acoustic aligner keeps the one it hears.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace speaku2::core::detail {

/// The readings of a numeral after a counted word (chapter), after another capitalised word
/// (a name) and elsewhere; templates of {cardinal}, {ordinal} and {letters}.
struct RomanTable {
  std::vector<std::string> countedAfter;  ///< lower case
  std::vector<std::vector<std::string>> afterCounted, afterName, otherwise;
  bool empty() const { return afterCounted.empty() && afterName.empty() && otherwise.empty(); }
  bool counts(std::string_view lowerWord) const;
};

/// The table of an embedded file, loaded once per file; "" gives the empty table (no numerals
/// read). Throws Error naming the file and line of a malformed entry.
const RomanTable& romanTable(const std::string& file);

/// The value of an upper-case numeral of I, V, X and L in its canonical form (IV, not IIII),
/// 1 to 89; nullopt for anything else.
std::optional<unsigned> romanValue(std::string_view token);

/// What the word before the numeral is.
enum class RomanContext { Counted, Name, Other };

/// The readings of `token` in `context`, first the one used without a choice; empty when the
/// token is no numeral there: one letter (I, V, X) and the two-letter forms with L (XL, LI, LV,
/// LX) are numerals only after a counted word typed with a capital ("World War I", "Part V"),
/// so the pronoun I and a size XL stay what they are.
std::vector<std::vector<std::string>> romanReadings(const RomanTable& table, std::string_view token,
                                                    RomanContext context, bool countedCapitalised);

}  // namespace speaku2::core::detail
