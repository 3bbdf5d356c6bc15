#pragma once
// Tokenizer for a typed script: the words a user typed, normalised for pronunciation.

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace speaku2::core {

struct ScriptWord {
  std::string text;          ///< the spoken word as it goes into the chart ("nineteen", "Dr." -> "doctor")
  std::string typed;         ///< the token as typed ("1999", "Dr.", "ev'ry")
  std::size_t tokenIndex = 0;///< index of the typed token; expansions of one token share it
  bool pauseBefore = false;  ///< punctuation (, . ; : ! ? …) or a line break precedes the word
  std::size_t line = 1;      ///< 1-based line of the script the token is on
  /// The emotion markup in force ({happy} ... {neutral}): the tag as a chart stores it
  /// (canonicalEmotion(): "" none, "neutral" after {neutral}) and its intensity ({happy:0.5}).
  std::string emotion;
  std::optional<double> emotionIntensity;
  bool questionEnd = false;  ///< a '?' follows the word (before the next one)
  /// Other ways of saying the words from this one on, when the typed text has more than one
  /// common reading ("2024": twenty twenty four in `text` and the words after it, then "two
  /// thousand twenty four", "two thousand and twenty four" here; "Dr." -> doctor, then drive).
  /// Each replaces this word and the readingLength - 1 words after it (withReadings()).
  /// Empty: the words have one reading.
  std::vector<std::vector<std::string>> otherReadings;
  std::size_t readingLength = 0;  ///< words of the first reading that otherReadings replace
};

/// Splits a script into words. Numbers and ordinals become English words ("1999" -> nineteen
/// ninety nine, "3rd" -> third), common abbreviations are expanded ("Dr." -> doctor), hyphenated
/// words split, apostrophes kept (contractions and the thesis' apostrophe trick).
/// `text` is UTF-8, or UTF-16 with a byte order mark (a Notepad "Unicode" file: converted with
/// utf8FromFileBytes). `sourceName` is used in error messages. Throws InputError for text that
/// is neither (naming line and byte) and for UTF-16 with an odd number of bytes.
/// Text in square brackets on one line ("[laughs]", "[door slams]") is a stage direction: not
/// spoken, so no words, and a pause where it stands; those left out go to `stageDirections`
/// when given, as typed. Parentheses are spoken (an aside the actor reads); only mark a pause.
/// Text in braces on one line ("{happy}", "{sad:0.5}", "{neutral}") is emotion markup: not
/// spoken and no pause; the words after it carry that emotion until the next markup. An
/// unknown emotion there throws InputError naming the line and the valid emotions.
/// Returns an empty vector for a script with no words (callers decide if that is an error).
/// `languageCode` (language.hpp) chooses the number reading and the abbreviations; throws
/// InvalidArgument for an unknown one.
std::vector<ScriptWord> tokenizeScript(std::string_view text, std::string_view sourceName = "script",
                                       std::vector<std::string>* stageDirections = nullptr,
                                       std::string_view languageCode = "en");

/// `words` with some of their readings exchanged: each (i, r) of `choices` puts reading r
/// (1-based into words[i].otherReadings; 0 keeps the first) in place of words[i] and the
/// words[i].readingLength - 1 after it. The new words keep the typed token, its line, emotion
/// and pause before; the question mark after it goes to the last one; they have no other
/// readings. Throws InvalidArgument for an index with no such reading.
std::vector<ScriptWord> withReadings(const std::vector<ScriptWord>& words,
                                     const std::vector<std::pair<std::size_t, std::size_t>>& choices);

/// The readings of `words` that a list of spoken words says (the words of a corrected chart,
/// written from a take whose readings were chosen): for each word with other readings, (i, r)
/// for the first reading r (0 the first, then otherReadings) whose words stand in `spoken` in a
/// row, with the word before and the word after them when there are such words
/// (case-insensitive); (i, 0) when none does. In the order of `words`.
std::vector<std::pair<std::size_t, std::size_t>> readingsIn(const std::vector<ScriptWord>& words,
                                                            const std::vector<std::string>& spoken);

/// A token of a script in which the tokenizer finds nothing to say.
struct UnsaidToken {
  std::string typed;     ///< as typed ("\U0001F600", "!!!", "#")
  std::size_t line = 1;  ///< 1-based line of the script
};

/// The white-space separated tokens of `text` with no letter or digit to say (an emoji, "!!!",
/// "#"): tokenizeScript gives no word for them. They are not said, so the alignment leaves them
/// out, as `keys` keys nothing for a chart word without letters; the caller notes them. Dashes,
/// dots, commas, quotes and brackets standing between words are pauses (or nothing) and not
/// listed, nor are [stage directions]. `text` as tokenizeScript takes it; throws as it does.
std::vector<UnsaidToken> unsaidTokens(std::string_view text, std::string_view sourceName = "script",
                                      std::string_view languageCode = "en");

/// A script file's text, as readTextFile() reads it, with its errors named as a script's
/// ("script: PATH: line 1, byte 6: invalid UTF-8 byte 0xE9; save the script as UTF-8 text").
std::string readScriptFile(const std::filesystem::path& path);

}  // namespace speaku2::core
