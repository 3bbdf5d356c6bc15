#pragma once
// Pronunciation dictionaries: CMUdict as Debian's pocketsphinx-en-us ships it, and user
// lexicons (the same format, with ARPAbet or NRL symbols) that override it.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "speaku2/core/nrl_rules.hpp"
#include "speaku2/core/phoneme.hpp"

namespace speaku2::core {

/// Lower-cases ASCII letters and turns curly apostrophes (U+2018, U+2019, U+02BC) into "'":
/// the key a word is looked up by.
std::string dictionaryKey(std::string_view word);

/// English reads accented Latin letters as plain ones: each letter of
/// core/data/g2p/latin_letters.tsv becomes its plain lower-case letters ("café" -> "cafe",
/// "Straße" -> "strasse", "Æsop" -> "aesop"); every other byte is kept.
std::string foldLatinLetters(std::string_view key);

class PronunciationDictionary {
 public:
  enum class Symbols {
    Arpabet,  ///< CMUdict: upper-case ARPAbet, stress digits optional (AH0 -> AX)
    Lexicon,  ///< user lexicon: each symbol ARPAbet or NRL ("p", "AX", "j"), "'" = a hold
  };

  /// What a user lexicon of a language other than English may also contain.
  struct LanguageSymbols {
    /// The language's phone inventory (lang/<code>/phonemes.tsv): a line whose symbols are all
    /// its symbols (each with an optional 1 after the stressed vowel: `milano m i l a1 n o`) is
    /// read in them; any other line as ARPAbet or NRL symbols.
    const PhoneInventory* inventory = nullptr;
    std::string inventoryName;  ///< for messages: "lang/it/phonemes.tsv"
    /// Read the stress marks (the language marks stress): 1 after an inventory vowel, or the
    /// ARPAbet digit of a vowel (AA1 primary; 0 and 2 no mark). A digit elsewhere, another
    /// digit or two stressed vowels is an InputError naming the line.
    bool stress = false;
  };

  PronunciationDictionary() = default;

  /// Parses dictionary text: one `word PH PH ...` per line (whitespace-separated), variants as
  /// `word(2)`, '#' starts a comment (whole line, or after the phones as in newer CMUdicts).
  /// Words are stored by dictionaryKey(). Throws InputError "g2p: <source>: line N: ..." for a
  /// line with a word but no phones, or an unknown phone (naming it).
  /// `language` (Lexicon only): the symbols and stress marks of a language's lexicon.
  static PronunciationDictionary parse(std::string_view text, std::string_view sourceName,
                                       Symbols symbols, const LanguageSymbols* language = nullptr);

  /// Reads and parses a file. Throws InputError naming the file (unreadable, malformed).
  static PronunciationDictionary load(const std::filesystem::path& path, Symbols symbols,
                                      const LanguageSymbols* language = nullptr);

  /// A CMUdict file (Arpabet) indexed, not parsed: only its lines' words are read at load
  /// (checked to be in CMUdict's sorted order, or else hashed: a few ms for CMUdict against
  /// ~60 ms for load()), and a word's lines are parsed when it is looked up. For the bundled dictionary, whose every line tests/core validates with load():
  /// a malformed line would be reported (with load()'s message) only when a word of it is
  /// looked up. A file that is not plain ASCII text is given to load() instead, so its
  /// messages are load()'s. Same find(), contains(), size() and words() as load().
  static PronunciationDictionary loadIndexed(const std::filesystem::path& path);

  /// All pronunciations of `word` (first = the main entry, then word(2), word(3)... in file
  /// order); empty if the word is not in the dictionary. Any case; curly apostrophes accepted.
  std::vector<std::vector<PhonemeSlot>> find(std::string_view word) const;

  bool contains(std::string_view word) const;

  /// The index in find(word).front() of its stressed vowel, when the line gave one (a lexicon
  /// parsed with LanguageSymbols::stress); nullopt otherwise.
  std::optional<std::size_t> stressOf(std::string_view word) const;

  /// Number of distinct words.
  std::size_t size() const { return text_ ? indexedWords_ : entries_.size(); }
  bool empty() const { return size() == 0; }

  /// Every word (its dictionaryKey()), sorted.
  std::vector<std::string> words() const;

  /// Lexicon only: notes on lines that list a word already listed (without a (2) variant
  /// marker), naming both lines; the first line's pronunciation is the one used, the later one
  /// is kept as a variant. "g2p: lex.txt: line 7: 'tomato' is also on line 3; ...".
  const std::vector<std::string>& notes() const { return notes_; }

 private:
  struct Variant {
    std::uint32_t offset;  ///< into pool_
    std::uint32_t length;
    std::uint32_t next;    ///< next variant of the same word, or kNone
  };
  struct Entry {
    std::uint32_t keyOffset;  ///< into keys_
    std::uint32_t keyLength;
    std::uint32_t first;      ///< its variants, first to last
    std::uint32_t last;
  };
  static constexpr std::uint32_t kNone = 0xFFFFFFFFu;
  static constexpr std::uint8_t kHoldCode = 0xFF;

  /// The entry of `key` (a dictionaryKey()), or kNone.
  std::uint32_t findEntry(std::string_view key) const;
  /// The entry of `key`, added (without variants) if new.
  std::uint32_t addEntry(std::string_view key);
  /// Room for `count` entries without rehashing.
  void reserveEntries(std::size_t count);

  // Flat storage: loading CMUdict (134k lines) allocates nothing per line or word. The words'
  // keys lie end to end in keys_; table_ is an open-addressing hash table (linear probing,
  // power-of-two size, at most half full) of the key's hash (high half) and entry index + 1
  // (low half; 0: empty slot).
  std::string keys_;
  std::vector<Entry> entries_;
  std::vector<std::uint64_t> table_;
  std::vector<Variant> variants_;
  std::vector<std::uint8_t> pool_;  ///< Phoneme values; kHoldCode = a hold
  std::vector<std::string> notes_;
  std::unordered_map<std::uint32_t, std::uint32_t> stress_;  ///< variant id -> stressed slot

  // loadIndexed(): the file's text, and table_ holds one slot per line that has a word (its
  // key's hash in the high half, the line's offset + 1 in the low half), lines of one key in
  // file order along the probe sequence; entries_, variants_ and pool_ stay empty.
  struct Text;
  std::shared_ptr<const Text> text_;
  std::string sourceName_;
  std::size_t indexedWords_ = 0;
  // A file whose words are in strictly increasing byte order, each its own key or a variant
  // word(n) after its main line (CMUdict's own order), but for a few lines out of that order
  // (CMUdict has "one(2)" before "one's"), is not hashed: sampled_ holds the offset of every
  // kSampleEvery-th line with a word in order, outOfOrder_ those of the lines out of it, and a
  // key's lines are found by a binary search over the samples (sorted_; table_ stays empty).
  // Any other file gets the table.
  bool sorted_ = false;
  std::vector<std::uint32_t> sampled_;
  std::vector<std::uint32_t> outOfOrder_;
  /// The offsets of the in-order lines of `key` (findSorted's search), in file order.
  std::vector<std::uint32_t> sortedLines(std::string_view key) const;
  /// The sorted form of `text` built in sampled_ and indexedWords_, or false (nothing kept).
  bool indexSorted(std::string_view text);
  std::vector<std::vector<PhonemeSlot>> findSorted(std::string_view key) const;
  std::vector<std::vector<PhonemeSlot>> findIndexed(std::string_view key) const;
  /// The key of the line at `offset` of `text` (in `scratch` when it is not the word itself).
  static std::string_view indexedLineKey(const Text& text, std::size_t offset, std::string& scratch);
};

}  // namespace speaku2::core
