#include "speaku2/core/dictionary.hpp"

#include <cctype>

#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"

namespace speaku2::core {
namespace {

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r'; }

/// NRL-only upper-case symbols: never ARPAbet, so a lexicon symbol spelled like this is NRL.
bool isNrlOnly(std::string_view sym) {
  return sym == "AX" || sym == "WH" || sym == "YU" || sym == "WW" || sym == "AN";
}

bool hasLower(std::string_view s) {
  for (const char c : s) {
    if (c >= 'a' && c <= 'z') return true;
  }
  return false;
}

/// "word(2)" -> "word"; anything else unchanged.
std::string_view stripVariant(std::string_view word) {
  if (word.size() < 4 || word.back() != ')') return word;
  const std::size_t open = word.rfind('(');
  if (open == std::string_view::npos || open == 0 || open + 2 >= word.size()) return word;
  for (std::size_t i = open + 1; i + 1 < word.size(); ++i) {
    if (!std::isdigit(static_cast<unsigned char>(word[i]))) return word;
  }
  return word.substr(0, open);
}

}  // namespace

std::string dictionaryKey(std::string_view word) {
  std::string key;
  key.reserve(word.size());
  for (std::size_t i = 0; i < word.size(); ++i) {
    const auto c = static_cast<unsigned char>(word[i]);
    if (c == 0xE2 && i + 2 < word.size() && static_cast<unsigned char>(word[i + 1]) == 0x80 &&
        (static_cast<unsigned char>(word[i + 2]) == 0x98 ||
         static_cast<unsigned char>(word[i + 2]) == 0x99)) {
      key.push_back('\'');  // U+2018 / U+2019
      i += 2;
    } else if (c == 0xCA && i + 1 < word.size() && static_cast<unsigned char>(word[i + 1]) == 0xBC) {
      key.push_back('\'');  // U+02BC modifier letter apostrophe
      i += 1;
    } else if (c >= 'A' && c <= 'Z') {
      key.push_back(static_cast<char>(c - 'A' + 'a'));
    } else {
      key.push_back(static_cast<char>(c));
    }
  }
  return key;
}

PronunciationDictionary PronunciationDictionary::parse(std::string_view text,
                                                       std::string_view sourceName,
                                                       Symbols symbols) {
  PronunciationDictionary dict;
  // CMUdict has one line per ~24 bytes; reserving avoids rehashing while loading 134k words.
  dict.entries_.reserve(text.size() / 24 + 16);
  std::size_t lineNo = 0;
  std::size_t start = 0;
  std::vector<PhonemeSlot> slots;
  while (start < text.size()) {
    std::size_t nl = text.find('\n', start);
    if (nl == std::string_view::npos) nl = text.size();
    std::string_view line = text.substr(start, nl - start);
    start = nl + 1;
    ++lineNo;
    // Strip a comment: a whole-line '#', or " #" after the phones.
    std::size_t p = 0;
    while (p < line.size() && isSpace(line[p])) ++p;
    if (p == line.size() || line[p] == '#') continue;
    std::size_t e = p;
    while (e < line.size() && !isSpace(line[e])) ++e;
    const std::string_view word = line.substr(p, e - p);
    slots.clear();
    p = e;
    for (;;) {
      while (p < line.size() && isSpace(line[p])) ++p;
      if (p == line.size() || line[p] == '#') break;
      e = p;
      while (e < line.size() && !isSpace(line[e])) ++e;
      const std::string_view sym = line.substr(p, e - p);
      p = e;
      std::optional<Phoneme> ph;
      if (symbols == Symbols::Lexicon) {
        if (sym == "'") {
          slots.push_back(PhonemeSlot{Phoneme::AX, true});
          continue;
        }
        ph = (hasLower(sym) || isNrlOnly(sym)) ? phonemeFromSymbol(sym) : phonemeFromArpabet(sym);
      } else {
        ph = phonemeFromArpabet(sym);
      }
      if (!ph) {
        throw InputError("g2p: " + std::string(sourceName) + ": line " + std::to_string(lineNo) +
                         ": unknown phoneme \"" + std::string(sym) + "\" for \"" +
                         std::string(word) + "\"" +
                         (symbols == Symbols::Lexicon
                              ? " (use ARPAbet like AH0 JH or NRL symbols like AX j; ' = hold)"
                              : " (expected ARPAbet, e.g. AH0 or JH)"));
      }
      slots.push_back(PhonemeSlot{*ph, false});
    }
    if (slots.empty()) {
      throw InputError("g2p: " + std::string(sourceName) + ": line " + std::to_string(lineNo) +
                       ": word \"" + std::string(word) +
                       "\" has no phonemes (expected: word PH PH ...)");
    }
    dict.entries_[dictionaryKey(stripVariant(word))].push_back(slots);
  }
  return dict;
}

PronunciationDictionary PronunciationDictionary::load(const std::filesystem::path& path,
                                                      Symbols symbols) {
  return parse(readTextFile(path), path.string(), symbols);
}

const std::vector<std::vector<PhonemeSlot>>* PronunciationDictionary::find(
    std::string_view word) const {
  const auto it = entries_.find(dictionaryKey(word));
  return it == entries_.end() ? nullptr : &it->second;
}

}  // namespace speaku2::core
