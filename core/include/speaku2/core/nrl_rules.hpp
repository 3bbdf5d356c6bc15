#pragma once
// The NRL letter-to-sound rules (Elovitz et al. 1976) as the thesis uses them (§4.3.1, tables
// 4.2-4.4), in the arrangement of Wasser's english.c: a rule is LEFT[MATCH]RIGHT = OUTPUT; for
// the letter at the cursor the rules of its group are tried in file order, the first whose MATCH
// and both contexts fit wins, its phonemes are output and the cursor moves past MATCH.
//
// The rules are data (core/data/lang/en/letter_rules.tsv, format in its header comment); a user may load
// their own table with NrlRules::fromFile.

#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "speaku2/core/phoneme.hpp"

namespace speaku2::core {

/// A phone symbol of a language's letter rules -> the phonemes it is written as (the inventory,
/// core/data/lang/<code>/phonemes.tsv): Italian "ts" -> t s, "J" (gn) -> n y.
using PhoneInventory = std::map<std::string, std::vector<Phoneme>, std::less<>>;

/// One rule as loaded. Contexts use ' ' for the word boundary ('_' in the file).
struct NrlRule {
  char group = 0;            ///< 'A'..'Z', or 0 for the punctuation group
  std::string left;          ///< left context pattern ("" = Anything)
  std::string match;         ///< literal text to match, upper case
  std::string right;         ///< right context pattern ("" = Anything)
  std::vector<Phoneme> output;  ///< phonemes ("(silent)" and "<pause>" give none)
  bool pause = false;        ///< output was "<pause>"
  std::size_t line = 0;      ///< 1-based line in the rule file
};

/// One application of a rule while translating a word: which letters it consumed.
struct NrlStep {
  std::size_t begin = 0;  ///< index of the first consumed character in the word (0-based)
  std::size_t end = 0;    ///< one past the last consumed character
  const NrlRule* rule = nullptr;
};

class NrlRules {
 public:
  /// Parses a rule table (format: core/data/lang/en/letter_rules.tsv). `sourceName` names it in errors.
  /// Throws InputError "g2p: <source>: line N: ..." for a wrong column count, an unknown group,
  /// a MATCH that does not start with its group's letter, an unknown context symbol ('%' is only
  /// allowed on the right, as in english.c), an unknown phoneme, or a table with no rules.
  static NrlRules parse(std::string_view text, std::string_view sourceName);

  /// parse() for a language whose rules write the symbols of `inventory` (another language's
  /// phones), each expanded to its phonemes; an OUTPUT symbol not in it throws InputError.
  static NrlRules parse(std::string_view text, std::string_view sourceName, const PhoneInventory& inventory);

  /// Loads a rule table from a file. Throws InputError (unreadable or malformed file).
  static NrlRules fromFile(const std::filesystem::path& path);

  /// The embedded table (core/data/lang/en/letter_rules.tsv), parsed once.
  static const NrlRules& builtin();

  /// Applies the rules to one word (letters, apostrophes, '-', any case; ASCII). The word is
  /// upper-cased and padded with a blank on each side as in english.c; the steps for the
  /// padding blanks are not returned. Throws InputError naming the word and the character when
  /// no rule of its group matches (e.g. a digit or a non-ASCII letter).
  /// `barriers` (sorted positions in `word`) are places no step may straddle: a rule whose
  /// MATCH would cover letters on both sides of one is passed over (its contexts may still
  /// look across), unless no other rule of the group matches there. The apostrophe trick
  /// uses them, so that "fa'ily" does not become the digraph of "faily".
  std::vector<NrlStep> apply(std::string_view word, const std::vector<std::size_t>& barriers = {}) const;

  /// The phonemes of apply(word) concatenated (pauses dropped).
  std::vector<Phoneme> translate(std::string_view word) const;

  const std::vector<NrlRule>& rules() const { return rules_; }

 private:
  static NrlRules parseWith(std::string_view text, std::string_view sourceName, const PhoneInventory* inventory);

  std::vector<NrlRule> rules_;
  /// rules_ indices per group: [0] punctuation, [1..26] 'A'..'Z', in file order.
  std::vector<std::vector<std::size_t>> groups_ = std::vector<std::vector<std::size_t>>(27);
};

}  // namespace speaku2::core
