// The language registry of language.hpp: one folder of core/data/lang/ per language.
#include "speaku2/core/language.hpp"

#include <algorithm>
#include <cstdlib>
#include <cctype>
#include <memory>
#include <mutex>

#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/number_readers.hpp"
#include "speaku2/core/phoneme.hpp"
#include "speaku2/core/text.hpp"
#include "text_lines.hpp"

namespace speaku2::core {
namespace {

constexpr std::string_view kLangDir = "lang/";
constexpr std::string_view kLanguageFile = "/language.tsv";

/// Parses an inventory: SYMBOL<TAB>IPA<TAB>PHONEMES (NRL symbols, space-separated)<TAB>example.
PhoneInventory parseInventory(std::string_view text, const std::string& source) {
  PhoneInventory out;
  for (const auto& line : detail::splitLines(text)) {
    if (line.text.empty() || line.text.front() == '#') continue;
    const auto fields = detail::splitFields(line.text, '\t');
    const std::string where = "language: " + source + ": line " + std::to_string(line.number) + ": ";
    if (fields.size() < 3 || fields[0].empty()) {
      throw InputError(where + "expected SYMBOL<TAB>IPA<TAB>PHONEMES<TAB>example");
    }
    std::vector<Phoneme> phones;
    std::size_t p = 0;
    const std::string_view list = fields[2];
    while (p < list.size()) {
      while (p < list.size() && list[p] == ' ') ++p;
      std::size_t e = p;
      while (e < list.size() && list[e] != ' ') ++e;
      if (e > p) {
        const auto ph = phonemeFromSymbol(list.substr(p, e - p));
        if (!ph) throw InputError(where + "unknown phoneme '" + std::string(list.substr(p, e - p)) + "'");
        phones.push_back(*ph);
      }
      p = e;
    }
    if (phones.empty()) throw InputError(where + "symbol '" + std::string(fields[0]) + "' maps to no phoneme");
    if (!out.emplace(std::string(fields[0]), std::move(phones)).second) {
      throw InputError(where + "symbol '" + std::string(fields[0]) + "' is listed twice");
    }
  }
  return out;
}

/// Whether every symbol of `inventory` is the NRL symbol of the one phoneme it is written as
/// (English's inventory). Such an inventory must list every phoneme; it is then read as none:
/// the rules and lexicons write NRL symbols directly, as they did before inventories existed.
bool writesEachPhonemeAsItself(const PhoneInventory& inventory, const std::string& source) {
  const bool identity = std::all_of(inventory.begin(), inventory.end(), [](const auto& entry) {
    const auto ph = phonemeFromSymbol(entry.first);
    return ph && entry.second.size() == 1 && entry.second[0] == *ph;
  });
  if (!identity) return false;
  std::vector<std::string> missing;
  for (const Phoneme ph : allPhonemes()) {
    const bool listed = std::any_of(inventory.begin(), inventory.end(),
                                    [ph](const auto& entry) { return entry.second[0] == ph; });
    if (!listed) missing.emplace_back(symbol(ph));
  }
  if (!missing.empty()) {
    throw InputError("language: " + source + ": an inventory of the NRL phonemes must list all " +
                     std::to_string(allPhonemes().size()) + "; missing " + joined(missing, ", "));
  }
  return true;
}

std::string embeddedPathOrEmpty(std::string_view value, const std::string& where) {
  if (value == "none") return "";
  if (!embeddedData(value)) throw InputError(where + "no embedded file core/data/" + std::string(value));
  return std::string(value);
}

/// "it-IT", "IT", "it_it" -> "it".
std::string canonicalCode(std::string_view code) {
  std::string c = asciiLower(code);
  if (const auto cut = c.find_first_of("-_"); cut != std::string::npos) c.resize(cut);
  return c;
}

}  // namespace

Language parseLanguage(std::string_view text, std::string_view code, std::string_view sourceName) {
  Language lang;
  lang.code = std::string(code);
  const std::string source(sourceName);
  for (const auto& line : detail::splitLines(text)) {
    if (line.text.empty() || line.text.front() == '#') continue;
    const auto fields = detail::splitFields(line.text, '\t');
    const std::string where = "language: " + source + ": line " + std::to_string(line.number) + ": ";
    if (fields.size() != 2) throw InputError(where + "expected KEY<TAB>VALUE");
    const std::string_view key = fields[0];
    const std::string_view value = fields[1];
    auto flag = [&](std::string_view yes, std::string_view no) {
      if (value == yes) return true;
      if (value == no) return false;
      throw InputError(where + std::string(key) + " must be " + std::string(yes) + " or " + std::string(no) +
                       ", not '" + std::string(value) + "'");
    };
    if (key == "name") {
      lang.name = std::string(value);
    } else if (key == "letter_rules") {
      lang.letterRules = embeddedPathOrEmpty(value, where);
    } else if (key == "phonemes") {
      lang.phonemes = embeddedPathOrEmpty(value, where);
    } else if (key == "lexicon") {
      lang.lexicon = embeddedPathOrEmpty(value, where);
    } else if (key == "dictionary") {
      lang.cmudict = flag("cmudict", "none");
    } else if (key == "apostrophe") {
      lang.apostropheHolds = flag("hold", "elision");
    } else if (key == "fold_letters") {
      lang.foldLatinLetters = flag("yes", "no");
    } else if (key == "numbers") {
      const auto names = numberReaderNames();
      if (std::find(names.begin(), names.end(), value) == names.end()) {
        throw InputError(where + "no number reader '" + std::string(value) + "' (known: " + joined(names, ", ") + ")");
      }
      lang.numbers = std::string(value);
    } else if (key == "abbreviations") {
      lang.abbreviations = embeddedPathOrEmpty(value, where);
    } else if (key == "currencies") {
      lang.currencies = embeddedPathOrEmpty(value, where);
    } else if (key == "dates") {
      lang.dates = embeddedPathOrEmpty(value, where);
    } else if (key == "roman") {
      lang.roman = embeddedPathOrEmpty(value, where);
    } else if (key == "units") {
      lang.units = embeddedPathOrEmpty(value, where);
    } else if (key == "durations") {
      lang.durations = embeddedPathOrEmpty(value, where);
    } else if (key == "hesitations") {
      lang.hesitations = embeddedPathOrEmpty(value, where);
    } else if (key == "stress") {
      lang.stress = embeddedPathOrEmpty(value, where);
    } else if (key == "auto_endings" || key == "auto_words") {
      auto& list = key == "auto_endings" ? lang.autoEndings : lang.autoWords;
      list.clear();
      for (const auto& item : detail::splitFields(value, ' ')) {
        if (!item.empty()) list.emplace_back(item);
      }
    } else if (key == "script_check") {
      lang.scriptCheck = flag("yes", "no");
    } else if (key == "recogniser") {
      if (value.empty() || value.find_first_of("/\\.") != std::string_view::npos) {
        throw InputError(where + "recogniser must name a PocketSphinx model folder (en-us) or be none, not '" +
                         std::string(value) + "'");
      }
      lang.recogniser = value == "none" ? "" : std::string(value);
    } else if (key == "recogniser_weight") {
      char* end = nullptr;
      const std::string number(value);
      const double w = std::strtod(number.c_str(), &end);
      if (number.empty() || end != number.c_str() + number.size() || !(w > 0.0) || !(w <= 100.0)) {
        throw InputError(where + "recogniser_weight must be a number above 0 and at most 100 (PocketSphinx's "
                         "language weight, e.g. 3), not '" + number + "'");
      }
      lang.recogniserWeight = w;
    } else if (key == "acoustic_model") {
      if (value != "en" && value != "none") {
        throw InputError(where + "acoustic_model must be en or none, not '" + std::string(value) + "'");
      }
      lang.acousticModel = value == "none" ? "" : std::string(value);
    } else {
      throw InputError(where + "unknown key '" + std::string(key) + "'");
    }
  }
  const std::string where = "language: " + source + ": ";
  if (lang.name.empty()) throw InputError(where + "no name");
  if (lang.letterRules.empty()) throw InputError(where + "no letter_rules");
  if (lang.durations.empty()) throw InputError(where + "no durations");
  if (lang.numbers.empty()) throw InputError(where + "no numbers");
  if (!lang.phonemes.empty()) {
    lang.inventory = parseInventory(*embeddedData(lang.phonemes), lang.phonemes);
    if (writesEachPhonemeAsItself(lang.inventory, lang.phonemes)) lang.inventory.clear();
  }
  return lang;
}

namespace {

/// The script's words for --language auto: runs of letters and apostrophes (’ read as '),
/// lower case; a run with a digit is no word to judge by. Bytes of UTF-8 letters count as
/// letters, except the Latin-1 punctuation of U+0080..U+00BF (« », ¿ ¡).
std::vector<std::string> autoWordsOf(std::string_view text) {
  std::vector<std::string> words;
  std::string word;
  bool digit = false;
  const auto flush = [&] {
    while (!word.empty() && word.back() == '\'') word.pop_back();
    while (!word.empty() && word.front() == '\'') word.erase(word.begin());
    if (!word.empty() && !digit) words.push_back(asciiLower(word));
    word.clear();
    digit = false;
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == 0xE2 && text.substr(i, 3) == "\xE2\x80\x99") {  // ’
      word += '\'';
      i += 2;
    } else if (c == 0xC2) {  // U+0080..U+00BF: punctuation and signs
      flush();
      ++i;
    } else if (c >= 0x80 || std::isalpha(c) || c == '\'') {
      word += static_cast<char>(c);
    } else if (std::isdigit(c)) {
      digit = true;
      word += static_cast<char>(c);
    } else {
      flush();
    }
  }
  flush();
  return words;
}

bool endsWith(std::string_view s, std::string_view end) {
  return s.size() >= end.size() && s.substr(s.size() - end.size()) == end;
}

bool fitsByLetters(const Language& lang, std::string_view word) {
  if (const auto apostrophe = word.rfind('\''); apostrophe != std::string_view::npos && apostrophe + 1 < word.size()) {
    word = word.substr(apostrophe + 1);  // l'amico, dell'anno: the word after the elision
  }
  if (std::find(lang.autoWords.begin(), lang.autoWords.end(), word) != lang.autoWords.end()) return true;
  return std::any_of(lang.autoEndings.begin(), lang.autoEndings.end(),
                     [&](const std::string& e) { return endsWith(word, e); });
}

}  // namespace

LanguageChoice chooseLanguage(std::string_view text, const PronunciationDictionary& englishDictionary) {
  LanguageChoice choice;
  const auto words = autoWordsOf(text);
  choice.words = words.size();
  for (const auto& code : languageCodes()) {
    const Language& lang = language(code);
    std::size_t fits = 0;
    for (const auto& w : words) {
      fits += lang.cmudict ? englishDictionary.contains(w) : (!lang.autoEndings.empty() && fitsByLetters(lang, w));
    }
    choice.fits[code] = fits;
  }
  choice.code = "en";
  std::size_t best = choice.fits.count("en") ? choice.fits.at("en") : 0;
  for (const auto& [code, fits] : choice.fits) {
    if (fits > best) {
      choice.code = code;
      best = fits;
    }
  }
  return choice;
}

std::vector<std::string> languageCodes() {
  std::vector<std::string> codes;
  for (const auto& path : embeddedDataList(kLangDir)) {
    const std::string_view p = path;
    const auto slash = p.find('/', kLangDir.size());
    if (slash != std::string_view::npos && p.substr(slash) == kLanguageFile) {
      codes.emplace_back(p.substr(kLangDir.size(), slash - kLangDir.size()));
    }
  }
  return codes;
}

const Language& language(std::string_view code) {
  static std::mutex mutex;
  static std::map<std::string, std::unique_ptr<Language>, std::less<>> cache;
  const std::string c = canonicalCode(code);
  std::lock_guard<std::mutex> lock(mutex);
  if (const auto it = cache.find(c); it != cache.end()) return *it->second;
  const std::string file = std::string(kLangDir) + c + std::string(kLanguageFile);
  const auto text = embeddedData(file);
  if (c.empty() || !text) {
    throw InvalidArgument("language '" + std::string(code) + "' is not known (known: " +
                          joined(languageCodes(), ", ") + ")");
  }
  try {
    auto lang = std::make_unique<Language>(parseLanguage(*text, c, file));
    return *cache.emplace(c, std::move(lang)).first->second;
  } catch (const InputError& e) {
    throw Error(std::string(e.what()) + " (embedded at build time; a bug in this build)");
  }
}

std::string recognisedLanguageNames() {
  std::vector<std::string> names;
  for (const auto& code : languageCodes()) {
    if (const auto& lang = language(code); !lang.recogniser.empty()) names.push_back(lang.name);
  }
  return names.empty() ? "no language" : joined(names, " or ");
}

}  // namespace speaku2::core
