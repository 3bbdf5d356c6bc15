#pragma once
// Pronunciation dictionaries: CMUdict as Debian's pocketsphinx-en-us ships it, and user
// lexicons (the same format, with ARPAbet or NRL symbols) that override it.

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "speaku2/core/phoneme.hpp"

namespace speaku2::core {

/// Lower-cases ASCII letters and turns curly apostrophes (U+2018, U+2019, U+02BC) into "'":
/// the key a word is looked up by.
std::string dictionaryKey(std::string_view word);

class PronunciationDictionary {
 public:
  enum class Symbols {
    Arpabet,  ///< CMUdict: upper-case ARPAbet, stress digits optional (AH0 -> AX)
    Lexicon,  ///< user lexicon: each symbol ARPAbet or NRL ("p", "AX", "j"), "'" = a hold
  };

  PronunciationDictionary() = default;

  /// Parses dictionary text: one `word PH PH ...` per line (whitespace-separated), variants as
  /// `word(2)`, '#' starts a comment (whole line, or after the phones as in newer CMUdicts).
  /// Words are stored by dictionaryKey(). Throws InputError "g2p: <source>: line N: ..." for a
  /// line with a word but no phones, or an unknown phone (naming it).
  static PronunciationDictionary parse(std::string_view text, std::string_view sourceName,
                                       Symbols symbols);

  /// Reads and parses a file. Throws InputError naming the file (unreadable, malformed).
  static PronunciationDictionary load(const std::filesystem::path& path, Symbols symbols);

  /// All pronunciations of `word` (first = the main entry, then word(2), word(3)...), or
  /// nullptr. Any case; curly apostrophes accepted.
  const std::vector<std::vector<PhonemeSlot>>* find(std::string_view word) const;

  /// Number of distinct words.
  std::size_t size() const { return entries_.size(); }
  bool empty() const { return entries_.empty(); }

  /// Every entry, keyed by dictionaryKey() (unordered; sort the keys for reproducible output).
  const std::unordered_map<std::string, std::vector<std::vector<PhonemeSlot>>>& entries() const {
    return entries_;
  }

 private:
  std::unordered_map<std::string, std::vector<std::vector<PhonemeSlot>>> entries_;
};

}  // namespace speaku2::core
