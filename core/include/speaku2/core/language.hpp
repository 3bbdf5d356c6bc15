#pragma once
// The languages a script can be in, each a data folder core/data/lang/<code>/ whose
// language.tsv names the files that make it: letter-to-sound rules (and the phone inventory
// their symbols come from), exception lexicon, abbreviations, duration table, hesitations, and
// which pronunciation dictionary and acoustic model it uses (docs/languages.md).
// Adding a language needs its folder only; its number reading is the one piece of code
// (numberReaderNames()).

#include <cstddef>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "speaku2/core/dictionary.hpp"
#include "speaku2/core/nrl_rules.hpp"

namespace speaku2::core {

struct Language {
  std::string code;            ///< "en", "it" (the folder name, ISO 639-1)
  std::string name;            ///< "English", "Italian"
  std::string letterRules;     ///< embedded path of the NRL-format rule table
  std::string phonemes;        ///< embedded path of the inventory; "" = none, the NRL symbols
  std::string lexicon;         ///< embedded path of the exception lexicon; "" = none
  bool cmudict = false;        ///< the CMU pronunciation dictionary is this language's
  /// true: an apostrophe inside a word holds the previous viseme (the thesis' trick, English);
  /// false: it marks elision and is not pronounced (Italian l'amico = lamico).
  bool apostropheHolds = true;
  bool foldLatinLetters = true;  ///< accented letters read as plain ones before the rules
  std::string numbers;         ///< number reader (numberReaderNames())
  std::string abbreviations;   ///< embedded path; "" = none
  std::string currencies;      ///< embedded path; "" = none (a currency sign is not read)
  /// Embedded path of the date readings (a day next to a month name: lang/en/dates.tsv);
  /// "" = none, a day is read as any number.
  std::string dates;
  /// Embedded path of the Roman numeral readings ("Henry VIII", "Chapter IV": lang/en/roman.tsv);
  /// "" = none, a numeral is read as letters.
  std::string roman;
  /// Embedded path of the units read after a number ("3 kg": lang/en/units.tsv); "" = none.
  std::string units;
  std::string durations;       ///< embedded path of the per-phone duration table
  std::string hesitations;     ///< embedded path; "" = none
  /// Embedded path of the stress table (which vowel of a word is stressed, by its ending:
  /// stress.hpp); "" = none, stress is not marked (English).
  std::string stress;
  /// Acoustic model whose phones this language's phonemes are ("en": the English model, through
  /// the inventory's mapping for another language); "" = none, the energy aligner only.
  std::string acousticModel;
  /// Whether the acoustic aligner rejects a script whose words score too low against the
  /// recording (language.tsv script_check; "no" for a language aligned through another
  /// language's model, whose right words score low too).
  bool scriptCheck = true;
  /// PocketSphinx model that recognises this language's speech when there is no script
  /// (language.tsv recogniser: "en-us", Debian's /usr/share/pocketsphinx/model/en-us/, its
  /// en-us.lm.bin and cmudict-en-us.dict); "" = none, a script must be given.
  std::string recogniser;
  /// The recogniser's language weight (PocketSphinx -lw: how much its language model counts
  /// against the acoustic scores, its later passes' weights scaled with it; language.tsv
  /// recogniser_weight, above 0); 0 = PocketSphinx's defaults (6.5, 8.5, 9.5).
  double recogniserWeight = 0.0;
  /// --language auto: a word fits this language (one without a dictionary) when it ends in one
  /// of these letters or is one of `autoWords` (language.tsv auto_endings, auto_words).
  std::vector<std::string> autoEndings;
  std::vector<std::string> autoWords;
  /// The inventory: empty when `phonemes` is "" or writes every NRL phoneme as itself
  /// (English's lang/en/phonemes.tsv, checked to list them all).
  PhoneInventory inventory;
};

/// Codes of the embedded languages (folders of core/data/lang/ with a language.tsv), sorted.
std::vector<std::string> languageCodes();

/// Names of the languages whose speech can be recognised without a script (a `recogniser`
/// in their language.tsv), in code order, joined by " or ": "English".
std::string recognisedLanguageNames();

/// The language of `code` (case-insensitive; "it-IT" and "it_IT" read as "it"), loaded once.
/// Throws InvalidArgument "language 'xx' is not known (known: en, it)" for another code, and
/// Error naming the file and line for a malformed embedded language.tsv.
const Language& language(std::string_view code);

/// What --language auto chose for a script, and why.
struct LanguageChoice {
  std::string code;                          ///< the language chosen
  std::size_t words = 0;                     ///< words looked at (those without digits)
  std::map<std::string, std::size_t> fits;   ///< language code -> words that fit it
};

/// --language auto: the language of the script `text`. A word fits English when
/// `englishDictionary` (CMUdict) lists it, and fits a language without a dictionary when it
/// ends in one of its auto_endings or is one of its auto_words (a word with an elision
/// apostrophe, l'amico, by its part after the apostrophe). The language most words fit wins;
/// English on a tie, or when no word is looked at.
LanguageChoice chooseLanguage(std::string_view text, const PronunciationDictionary& englishDictionary);

/// Parses a language.tsv (KEY<TAB>VALUE lines, '#' comments); `code` is the folder name.
/// Throws InputError "language: SOURCE: line N: ..." for an unknown key or value.
Language parseLanguage(std::string_view text, std::string_view code, std::string_view sourceName);

}  // namespace speaku2::core
