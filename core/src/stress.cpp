// The stress table of stress.hpp.
#include "speaku2/core/stress.hpp"

#include <algorithm>

#include "speaku2/core/dictionary.hpp"
#include "speaku2/core/error.hpp"
#include "text_lines.hpp"

namespace speaku2::core {

namespace {

/// Lower case (ASCII and the Latin-1 capitals U+00C0..U+00DE: À -> à), apostrophes dropped.
std::string stressKey(std::string_view word) {
  std::string key = dictionaryKey(word);
  key.erase(std::remove(key.begin(), key.end(), '\''), key.end());
  for (std::size_t i = 0; i + 1 < key.size(); ++i) {
    const auto b = static_cast<unsigned char>(key[i]);
    const auto c = static_cast<unsigned char>(key[i + 1]);
    if (b == 0xC3 && c >= 0x80 && c <= 0x9E && c != 0x97) key[i + 1] = static_cast<char>(c + 0x20);
  }
  return key;
}

}  // namespace

StressTable StressTable::parse(std::string_view text, std::string_view sourceName) {
  StressTable table;
  bool haveDefault = false;
  for (const auto& line : detail::splitLines(text)) {
    if (line.text.empty() || line.text.front() == '#') continue;
    const std::string where = "stress: " + std::string(sourceName) + ": line " + std::to_string(line.number) + ": ";
    const auto fields = detail::splitFields(line.text, '\t');
    if (fields.size() != 2 || fields[0].empty() || fields[1].size() != 1 || fields[1][0] < '1' || fields[1][0] > '9') {
      throw InputError(where + "expected ENDING<TAB>VOWEL (the stressed vowel counted from the end, 1 to 9), got '" +
                       std::string(line.text) + "'");
    }
    const int vowel = fields[1][0] - '0';
    if (fields[0] == "*") {
      if (haveDefault) throw InputError(where + "a second * row");
      table.default_ = vowel;
      haveDefault = true;
      continue;
    }
    const std::string_view ending = fields[0].front() == '^' ? fields[0].substr(1) : fields[0];
    if (const auto q = ending.find_first_of("?^"); ending.empty() || (q != std::string_view::npos && (q + 1 != ending.size() ||
                                                                                       ending[q] == '^' || q == 0))) {
      throw InputError(where + "an ending is letters, ^ first for a whole word (^milano), ? last for any last letter "
                       "(^accolit?: accolito, accoliti), got '" + std::string(fields[0]) + "'");
    }
    if (!table.endings_.emplace(std::string(fields[0]), vowel).second) {
      throw InputError(where + "ending '" + std::string(fields[0]) + "' is listed twice");
    }
  }
  if (!haveDefault) {
    throw InputError("stress: " + std::string(sourceName) + ": no * row (the stressed vowel of every other word)");
  }
  return table;
}

int StressTable::vowelFromEnd(std::string_view word) const {
  const std::string key = stressKey(word);
  // An ending with an accented letter (à: the word ends in a stressed vowel) is read on the word
  // as typed and wins; plain endings are read on the word with its accents folded.
  for (std::size_t n = std::min<std::size_t>(key.size(), 32); n > 0; --n) {
    const std::string_view ending = std::string_view(key).substr(key.size() - n);
    if (std::all_of(ending.begin(), ending.end(), [](char c) { return static_cast<unsigned char>(c) < 0x80; })) continue;
    if (const auto it = endings_.find(ending); it != endings_.end()) return it->second;
  }
  // At each length the ending as typed, then with its last letter as ? (a row accolit? stands
  // for accolito, accoliti, accolita: the forms of one stem, stressed alike).
  const std::string folded = foldLatinLetters(key);
  // A row ^WORD is the whole word, and comes before the endings.
  std::string wild;
  for (std::size_t n = std::min<std::size_t>(folded.size(), 32); n > 0; --n) {
    const std::string_view ending = std::string_view(folded).substr(folded.size() - n);
    for (const bool whole : {true, false}) {
      if (whole && n != folded.size()) continue;
      wild.assign(whole ? "^" : "").append(ending);
      if (const auto it = endings_.find(wild); it != endings_.end()) return it->second;
      if (n < 2) continue;
      wild.back() = '?';
      if (const auto it = endings_.find(wild); it != endings_.end()) return it->second;
    }
  }
  return default_;
}

std::optional<std::size_t> StressTable::stressedSlot(std::string_view word, const std::vector<PhonemeSlot>& slots) const {
  std::vector<std::size_t> vowels;
  for (std::size_t i = 0; i < slots.size(); ++i) {
    if (!slots[i].hold && isVowel(slots[i].phoneme)) vowels.push_back(i);
  }
  if (vowels.empty()) return std::nullopt;
  const auto fromEnd = static_cast<std::size_t>(vowelFromEnd(word));
  return fromEnd > vowels.size() ? vowels.front() : vowels[vowels.size() - fromEnd];
}

}  // namespace speaku2::core
