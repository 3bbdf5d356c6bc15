#pragma once
// Text to phonemes: a user lexicon first, then the pronunciation dictionary (CMUdict), then the
// NRL letter-to-sound rules (thesis §4.3.1) as the fallback. Which source produced each word is
// reported so the caller can show it.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "speaku2/core/phoneme.hpp"

namespace speaku2::core {

enum class G2pMode {
  Rules,  ///< NRL letter-to-sound rules only (the 2002 plug-in's behaviour)
  Dict,   ///< lexicon + dictionary only; a word in neither throws InputError
  Auto,   ///< lexicon, then dictionary, then rules
};

enum class PronunciationSource { Lexicon, Dictionary, Rules };

/// "lexicon", "dict", "rules".
std::string_view toString(PronunciationSource source);

/// "rules", "dict", "auto" (the CLI's --g2p values).
std::string_view toString(G2pMode mode);
/// Parses "rules", "dict" or "auto"; throws InvalidArgument naming the value otherwise.
G2pMode g2pModeFromString(std::string_view name);

/// Kind of symbols formatSlots() writes.
enum class SymbolSet { Nrl, Arpabet };

/// Space-separated symbols, a hold written as "'" (the apostrophe that made it):
/// {EH, v, hold, r, IY} -> "EH v ' r IY" (NRL) or "EH V ' R IY" (ARPAbet, no stress digits).
/// `stressed`, when given, is the index of the stressed vowel: it is written with the ARPAbet
/// stress digit 1 ("CH IY t t AA1"), the way CMUdict marks primary stress.
std::string formatSlots(const std::vector<PhonemeSlot>& slots, SymbolSet symbols = SymbolSet::Nrl,
                        std::optional<std::size_t> stressed = std::nullopt);

struct Pronunciation {
  std::vector<PhonemeSlot> slots;  ///< phonemes in order; holds for the apostrophe trick
  PronunciationSource source = PronunciationSource::Rules;
  /// Further dictionary variants (CMUdict "word(2)"), for aligners that allow alternatives.
  std::vector<std::vector<PhonemeSlot>> variants;
  /// Letters of the word no letter rule covers (a Cyrillic letter in an English word), in
  /// order, space-separated: left out of the pronunciation, named so the caller can note them.
  /// A word of nothing else is said as one neutral vowel (AX), so the run goes on.
  std::string skippedLetters;
  /// The index in `slots` of the stressed vowel, in a language with a stress table
  /// (language.tsv `stress`: Italian); nullopt in English and for a word without a vowel.
  /// Variants carry none.
  std::optional<std::size_t> stress;
};

struct PhonemizerOptions {
  G2pMode mode = G2pMode::Auto;
  /// The script's language (core::language()): its letter rules, exception lexicon and whether
  /// the dictionary below is used (English only).
  std::string language = "en";
  /// CMUdict-format dictionary (word PH PH…, ARPAbet with stress digits). Default: the one
  /// Debian's pocketsphinx-en-us installs. Empty path: no dictionary.
  std::filesystem::path dictionaryPath = SPEAKU2_DEFAULT_CMUDICT;
  /// Optional user lexicon (same format, or NRL symbols; overrides the dictionary and rules). In
  /// a language with a stress table, also lines in the language's own symbols (lexicon.tsv's
  /// format), and the stress marks are read (PronunciationDictionary::LanguageSymbols).
  std::optional<std::filesystem::path> lexiconPath;
  /// Optional NRL rule table replacing the embedded one (format: core/data/lang/en/letter_rules.tsv).
  std::optional<std::filesystem::path> rulesPath;
  /// What the G2pMode::Dict error for a word in neither lexicon nor dictionary advises (after
  /// "; "). Default: the command-line options; a batch manifest line names its own settings.
  std::string unknownWordAdvice = "add it to a lexicon (--lexicon) or use --g2p auto for the letter rules";
};

class Phonemizer {
 public:
  /// Loads the rules (embedded) and the dictionary and lexicon files.
  /// Throws InputError naming the file and line for an unreadable or malformed file, and
  /// InvalidArgument for an unknown language.
  explicit Phonemizer(PhonemizerOptions options = {});
  ~Phonemizer();
  Phonemizer(Phonemizer&&) noexcept;
  Phonemizer& operator=(Phonemizer&&) noexcept;

  /// Pronunciation of one word as typed (any case; apostrophes as in the thesis' trick).
  /// Throws InputError in Dict mode when the word is in neither lexicon nor dictionary.
  /// In a language with a stress table (Italian) the stressed vowel is marked
  /// (Pronunciation::stress): a user lexicon's or the exception lexicon's mark, else the
  /// table's reading.
  Pronunciation pronounce(std::string_view word) const;

  /// The code of the language it reads ("en", "it").
  const std::string& languageCode() const;

  /// Number of words in the loaded dictionary (0 without one) and in the lexicon.
  std::size_t dictionarySize() const;
  std::size_t lexiconSize() const;
  /// Notes on the lexicon (a word listed twice: PronunciationDictionary::notes()).
  const std::vector<std::string>& lexiconNotes() const;

 private:
  Pronunciation pronounceUnstressed(std::string_view word) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace speaku2::core
