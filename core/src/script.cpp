#include "speaku2/core/script.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <map>
#include <mutex>
#include <optional>
#include <unordered_map>
#include <utility>

#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/expressions.hpp"
#include "speaku2/core/language.hpp"
#include "speaku2/core/number_readers.hpp"
#include "speaku2/core/numbers.hpp"
#include "speaku2/core/text.hpp"
#include "data_tables.hpp"
#include "roman_numerals.hpp"
#include "text_lines.hpp"

namespace speaku2::core {
namespace {

std::vector<std::string> splitSpaces(std::string_view s) {
  std::vector<std::string> out;
  std::size_t p = 0;
  while (p < s.size()) {
    while (p < s.size() && s[p] == ' ') ++p;
    std::size_t e = p;
    while (e < s.size() && s[e] != ' ') ++e;
    if (e > p) out.emplace_back(s.substr(p, e - p));
    p = e;
  }
  return out;
}

/// The readings of a table's value, separated by '|', each a list of words ("doctor|drive" ->
/// {doctor}, {drive}).
std::vector<std::vector<std::string>> readingsOf(std::string_view value, const std::string& where,
                                                 const char* format) {
  std::vector<std::vector<std::string>> readings;
  for (const auto& reading : detail::splitFields(value, '|')) {
    auto words = splitSpaces(reading);
    if (words.empty()) throw Error(where + "an empty reading between '|'; expected " + format);
    readings.push_back(std::move(words));
  }
  return readings;
}

/// A language's abbreviation table (core/data/lang/en/abbreviations.tsv for English, named by its
/// language.tsv): lower-case typed form -> its readings, the first the default ("doctor|drive"
/// -> {doctor}, {drive}). Loaded once per file.
using AbbreviationTable = std::unordered_map<std::string, std::vector<std::vector<std::string>>>;
const AbbreviationTable& abbreviations(const std::string& file) {
  return detail::embeddedTable<AbbreviationTable>(file, [&](std::string_view text) {
    AbbreviationTable table;
    detail::forEachRow(text, file, [&](const std::vector<std::string_view>& f, const std::string& where) {
      if (f.size() != 2 || f[0].empty() || f[1].empty()) throw Error(where + "expected TYPED<TAB>SPOKEN");
      table[asciiLower(f[0])] = readingsOf(f[1], where, "TYPED<TAB>SPOKEN[|OTHER READING...]");
    });
    return table;
  });
}

/// A language's units read after a number (lang/en/units.tsv, named by its language.tsv
/// `units`): lower-case typed form -> its readings after 1 and after any other number.
struct UnitReadings {
  std::vector<std::vector<std::string>> afterOne, afterOther;
};
using UnitTable = std::unordered_map<std::string, UnitReadings>;
const UnitTable& unitTable(const std::string& file) {
  return detail::embeddedTable<UnitTable>(file, [&](std::string_view text) {
    UnitTable table;
    detail::forEachRow(text, file, [&](const std::vector<std::string_view>& f, const std::string& where) {
      if (f.size() != 3 || f[0].empty() || f[1].empty() || f[2].empty()) {
        throw Error(where + "expected TYPED<TAB>AFTER ONE<TAB>READINGS");
      }
      UnitReadings unit;
      unit.afterOther = readingsOf(f[2], where, "TYPED<TAB>AFTER ONE<TAB>READING[|OTHER READING...]");
      unit.afterOne = unit.afterOther;
      if (f[1] != "-") {
        auto one = splitSpaces(f[1]);
        unit.afterOne.erase(std::remove(unit.afterOne.begin(), unit.afterOne.end(), one), unit.afterOne.end());
        unit.afterOne.insert(unit.afterOne.begin(), one);
        if (std::find(unit.afterOther.begin(), unit.afterOther.end(), one) == unit.afterOther.end()) {
          unit.afterOther.push_back(std::move(one));
        }
      }
      table[asciiLower(f[0])] = std::move(unit);
    });
    return table;
  });
}

struct Currency {
  std::string symbol;
  std::string unit, units, minor, minors;
};

/// core/data/lang/en/currencies.tsv, in file order.
const std::vector<Currency>& currencies() {
  static const auto kTable = [] {
    std::vector<Currency> table;
    const auto text = embeddedData("lang/en/currencies.tsv");
    if (!text) throw Error("script: the embedded lang/en/currencies.tsv is missing from the build");
    for (const auto& line : detail::splitLines(*text)) {
      if (line.text.empty() || line.text.front() == '#') continue;
      const auto f = detail::splitFields(line.text, '\t');
      if (f.size() != 5 || f[0].empty()) {
        throw Error("script: lang/en/currencies.tsv: line " + std::to_string(line.number) +
                    ": expected SYMBOL<TAB>UNIT<TAB>UNITS<TAB>MINOR UNIT<TAB>MINOR UNITS");
      }
      table.push_back({std::string(f[0]), std::string(f[1]), std::string(f[2]), std::string(f[3]),
                       std::string(f[4])});
    }
    return table;
  }();
  return kTable;
}

/// The currency whose symbol starts `s` at `i` and is followed by a digit, or nullptr.
const Currency* currencyAt(const Language& lang, const std::string& s, std::size_t i) {
  if (lang.currencies.empty()) return nullptr;
  for (const auto& c : currencies()) {
    const std::size_t e = i + c.symbol.size();
    if (s.compare(i, c.symbol.size(), c.symbol) == 0 && e < s.size() && s[e] >= '0' && s[e] <= '9') {
      return &c;
    }
  }
  return nullptr;
}

const std::vector<std::vector<std::string>>* findAbbreviation(const Language& lang, std::string_view typed) {
  const auto& table = abbreviations(lang.abbreviations);
  const auto it = table.find(asciiLower(typed));
  return it == table.end() ? nullptr : &it->second;
}

/// A language's date readings (lang/en/dates.tsv, named by its language.tsv `dates`): the
/// month names and the readings of a day written after or before one. Loaded once per file.
struct DateTable {
  std::vector<std::string> months;  ///< lower case
  std::vector<std::string> afterMonth, beforeMonth;  ///< reading templates ({ordinal}, {cardinal})
  /// `w` is a month's name, typed with a capital ("May", "Dec."; "may" is the verb).
  bool isMonth(const ScriptWord& w) const {
    return !w.typed.empty() && w.typed[0] >= 'A' && w.typed[0] <= 'Z' &&
           std::find(months.begin(), months.end(), asciiLower(w.text)) != months.end();
  }
};

const DateTable& dateTable(const std::string& file) {
  return detail::embeddedTable<DateTable>(file, [&](std::string_view text) {
    DateTable table;
    detail::forEachRow(text, file, [&](const std::vector<std::string_view>& f, const std::string& where) {
      if (f.size() != 2 || f[1].empty()) throw Error(where + "expected KEY<TAB>VALUE");
      if (f[0] == "month") {
        table.months.push_back(asciiLower(f[1]));
      } else if (f[0] == "after_month" || f[0] == "before_month") {
        auto& list = f[0] == "after_month" ? table.afterMonth : table.beforeMonth;
        for (const auto& reading : detail::splitFields(f[1], '|')) {
          if (reading.find("{ordinal}") == std::string_view::npos &&
              reading.find("{cardinal}") == std::string_view::npos) {
            throw Error(where + "the reading '" + std::string(reading) + "' has neither {ordinal} nor {cardinal}");
          }
          list.emplace_back(reading);
        }
      } else {
        throw Error(where + "unknown key '" + std::string(f[0]) + "' (month, after_month, before_month)");
      }
    });
    return table;
  });
}

/// A token that can be a day of the month: 1 to 31 in digits, or as an ordinal ("4th").
struct Day {
  unsigned number = 0;
  bool ordinal = false;
};

std::optional<Day> dayOf(std::string_view token) {
  std::size_t digits = 0;
  while (digits < token.size() && token[digits] >= '0' && token[digits] <= '9') ++digits;
  if (digits == 0 || digits > 2 || token[0] == '0') return std::nullopt;
  const std::string suffix = asciiLower(token.substr(digits));
  if (!suffix.empty() && suffix != "st" && suffix != "nd" && suffix != "rd" && suffix != "th") return std::nullopt;
  const unsigned n = unsigned(std::stoul(std::string(token.substr(0, digits))));
  if (n < 1 || n > 31) return std::nullopt;
  return Day{n, !suffix.empty()};
}

/// The readings of `day` by `templates` (a day written as an ordinal keeps those with {ordinal}).
std::vector<std::vector<std::string>> dayReadings(const Day& day, const std::vector<std::string>& templates) {
  std::vector<std::vector<std::string>> out;
  for (const auto& t : templates) {
    if (day.ordinal && t.find("{cardinal}") != std::string::npos) continue;
    std::vector<std::string> words;
    for (const auto& w : splitSpaces(t)) {
      const auto part = w == "{ordinal}" ? ordinalWords(day.number)
                        : w == "{cardinal}" ? cardinalWords(day.number) : std::vector<std::string>{w};
      words.insert(words.end(), part.begin(), part.end());
    }
    if (std::find(out.begin(), out.end(), words) == out.end()) out.push_back(std::move(words));
  }
  return out;
}

/// Maps typographic characters of valid UTF-8 (utf8FromFileBytes has checked it) to the ASCII
/// the tokenizer reads: curly apostrophes and primes -> ', curly and angle quotes -> ", dashes
/// -> " -- " (a pause), the ellipsis -> "...", non-breaking and thin spaces -> ' ', a byte
/// order mark, emoji and pictographs (with their variation selector and joiner) -> nothing.
std::string normalise(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  std::size_t i = 0;
  while (i < text.size()) {
    const auto b0 = static_cast<unsigned char>(text[i]);
    if (b0 < 0x80) {
      out.push_back(static_cast<char>(b0));
      ++i;
      continue;
    }
    const std::size_t len = b0 >= 0xF0 ? 4 : b0 >= 0xE0 ? 3 : 2;
    char32_t cp = b0 & (len == 2 ? 0x1F : len == 3 ? 0x0F : 0x07);
    for (std::size_t k = 1; k < len; ++k) cp = (cp << 6) | (static_cast<unsigned char>(text[i + k]) & 0x3F);
    switch (cp) {
      case 0x2018: case 0x2019: case 0x02BC: case 0x2032: out.push_back('\''); break;
      case 0x201C: case 0x201D: case 0x201E: case 0x00AB: case 0x00BB: out.push_back('"'); break;
      case 0x2013: case 0x2014: case 0x2015: out += " -- "; break;
      case 0x2026: out += "..."; break;
      // Spanish opening marks, CJK, Arabic and Devanagari sentence punctuation: pauses, as , . ? !
      case 0x00BF: case 0x00A1: case 0x3001: case 0xFF0C: case 0x060C: out.push_back(','); break;
      case 0x3002: case 0xFF0E: case 0x0964: case 0x0965: out.push_back('.'); break;
      case 0xFF1F: case 0x061F: out.push_back('?'); break;
      case 0xFF01: out.push_back('!'); break;
      case 0x00A0: case 0x2009: case 0x202F: out.push_back(' '); break;
      case 0xFEFF: case 0xFE0F: case 0x200D: break;
      default:
        // Emoji and pictographs are not spoken (before, "hi \U0001F600" failed in the rules).
        if (!((cp >= 0x1F300 && cp <= 0x1FAFF) || (cp >= 0x2600 && cp <= 0x27BF))) {
          out.append(text.substr(i, len));
        }
    }
    i += len;
  }
  return out;
}

bool isDigit(char c) { return c >= '0' && c <= '9'; }
bool isAsciiLetter(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }
/// Letters, digits and any non-ASCII character (UTF-8 bytes of accented letters).
bool isWordChar(char c) {
  return isAsciiLetter(c) || isDigit(c) || static_cast<unsigned char>(c) >= 0x80;
}
bool isPausePunct(char c) {
  switch (c) {
    case ',': case '.': case ';': case ':': case '!': case '?': case '(': case ')': case '[':
    case ']': case '{': case '}': case '-':
      return true;
    default:
      return false;
  }
}

/// s[j] is the slash of a fraction: s[i, j) and the digits after the slash are one to three
/// digits each, and no other slash comes before or after (12/25/2024 is a date).
bool isFractionSlash(const std::string& s, std::size_t i, std::size_t j) {
  if (s[j] != '/' || j - i > 3 || (i > 0 && s[i - 1] == '/') ||
      !std::all_of(s.begin() + std::ptrdiff_t(i), s.begin() + std::ptrdiff_t(j), isDigit)) {
    return false;
  }
  std::size_t k = j + 1;
  while (k < s.size() && isDigit(s[k])) ++k;
  return k > j + 1 && k - j - 1 <= 3 && (k == s.size() || s[k] != '/');
}

class Tokenizer {
 public:
  Tokenizer(std::string sourceName, const Language& lang)
      : sourceName_(std::move(sourceName)),
        lang_(lang),
        dates_(dateTable(lang.dates)),
        roman_(detail::romanTable(lang.roman)),
        units_(unitTable(lang.units)) {}
  std::vector<ScriptWord> run(const std::string& s) {
    std::size_t i = 0;
    const std::size_t n = s.size();
    auto at = [&](std::size_t k) { return k < n ? s[k] : '\0'; };
    while (i < n) {
      const char c = s[i];
      if (c == '\n') {
        ++line_;
        if (!words_.empty()) pending_ = true;
        ++i;
      } else if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
        ++i;
      } else if (const Currency* cur = currencyAt(lang_, s, i)) {
        i = emitAmount(s, i, *cur);
      } else if (isWordChar(c) || (c == '\'' && isWordChar(at(i + 1)))) {
        std::size_t j = i;
        for (;;) {
          const char d = at(j);
          if (isWordChar(d) || d == '\'') {
            ++j;
          } else if (d == '-' && j > i && isWordChar(at(j + 1))) {
            ++j;  // hyphenated word
          } else if (d == '.' && j > i && isDigit(at(j - 1)) && isDigit(at(j + 1))) {
            ++j;  // decimal point
          } else if (d == ',' && j > i && isDigit(at(j - 1)) && isDigit(at(j + 1)) &&
                     isDigit(at(j + 2)) && isDigit(at(j + 3)) && !isDigit(at(j + 4))) {
            ++j;  // thousands separator
          } else if (d == ':' && j > i && j - i <= 2 && isDigit(at(i)) && isDigit(at(j - 1)) &&
                     isDigit(at(j + 1)) && isDigit(at(j + 2)) && !isDigit(at(j + 3))) {
            ++j;  // a time of day: 2:30, 12:05
          } else if (d == '/' && j > i && j - i <= 3 && isFractionSlash(s, i, j)) {
            ++j;  // a fraction: 1/2, 3/4, 24/7 (not a date: 12/25/2024 is read as numbers)
          } else if (d == '.' && j > i && isAsciiLetter(at(j - 1)) && isAsciiLetter(at(j + 1))) {
            ++j;  // an initialism such as e.g. or U.S.
          } else {
            break;
          }
        }
        std::string token = s.substr(i, j - i);
        if (at(j) == '.' && findAbbreviation(lang_, token + ".")) {
          token.push_back('.');  // "Dr." : its period is part of the word, not a pause
          ++j;
        }
        emitToken(token);
        i = j;
      } else if (c == '-' && isDigit(at(i + 1)) &&
                 (i == 0 || at(i - 1) == ' ' || at(i - 1) == '\t' || at(i - 1) == '\n' ||
                  at(i - 1) == '(' || at(i - 1) == '"')) {
        emitWord("minus", "-");  // -4, -3.5: a minus sign, not a pause
        ++tokenIndex_;
        ++i;
      } else if (c == '.' && isDigit(at(i + 1)) && (i == 0 || (!isWordChar(at(i - 1)) && at(i - 1) != '.'))) {
        emitWord("point", ".");  // .5: point five, a decimal point, not a pause
        ++tokenIndex_;
        ++i;
      } else if (c == '[' && s.find(']', i) != std::string::npos &&
                 s.find(']', i) < std::min(s.find('\n', i), n)) {
        // A stage direction ([laughs], [door slams]): not spoken, so not animated; a pause.
        const std::size_t close = s.find(']', i);
        directions_.push_back(s.substr(i, close + 1 - i));
        if (!words_.empty()) pending_ = true;
        i = close + 1;
      } else if (c == '{' && s.find('}', i) != std::string::npos &&
                 s.find('}', i) < std::min(s.find('\n', i), n)) {
        // Emotion markup ({happy} ... {neutral}): not spoken and, unlike a stage direction, no
        // pause: it only says how the words after it are said.
        const std::size_t close = s.find('}', i);
        setEmotion(s.substr(i + 1, close - i - 1));
        i = close + 1;
      } else if (c != '-' && findAbbreviation(lang_, std::string(1, c))) {
        emitToken(std::string(1, c));  // & % + = @
        ++i;
      } else {
        // A pause lies between words: punctuation before the first word is not one.
        if (isPausePunct(c) && !words_.empty()) pending_ = true;
        if (c == '?' && !words_.empty()) words_.back().questionEnd = true;
        ++i;  // quotes and other symbols: not spoken, no pause
      }
    }
    return std::move(words_);
  }

  /// The [stage directions] run() left out, as typed.
  std::vector<std::string> directions() const { return directions_; }

 private:
  void emitWord(std::string text, const std::string& typed) {
    ScriptWord w;
    w.text = std::move(text);
    w.typed = typed;
    w.tokenIndex = tokenIndex_;
    w.pauseBefore = pending_;
    w.line = line_;
    w.emotion = emotion_;
    w.emotionIntensity = intensity_;
    pending_ = false;
    words_.push_back(std::move(w));
  }

  void emitWords(const std::vector<std::string>& spoken, const std::string& typed) {
    for (const auto& w : spoken) emitWord(w, typed);
  }

  /// The first reading's words, the others kept on the first of them (ScriptWord::otherReadings).
  void emitReadings(const std::vector<std::vector<std::string>>& readings, const std::string& typed) {
    const std::size_t first = words_.size();
    emitWords(readings.front(), typed);
    if (readings.size() > 1 && words_.size() > first) {
      words_[first].otherReadings.assign(readings.begin() + 1, readings.end());
      words_[first].readingLength = words_.size() - first;
    }
  }

  /// "$5,000.50" at s[i]: the amount in words, then its unit (currencies.tsv). Returns the
  /// position after the amount.
  std::size_t emitAmount(const std::string& s, std::size_t i, const Currency& cur) {
    std::size_t j = i + cur.symbol.size();
    std::string whole;
    while (j < s.size() && (isDigit(s[j]) || (s[j] == ',' && j + 3 < s.size() && isDigit(s[j + 1]) &&
                                              isDigit(s[j + 2]) && isDigit(s[j + 3]) &&
                                              (j + 4 >= s.size() || !isDigit(s[j + 4]))))) {
      if (s[j] != ',') whole.push_back(s[j]);
      ++j;
    }
    std::string frac;
    if (j + 1 < s.size() && s[j] == '.' && isDigit(s[j + 1])) {
      std::size_t k = j + 1;
      while (k < s.size() && isDigit(s[k])) frac.push_back(s[k++]);
      j = k;
    }
    const std::string typed = s.substr(i, j - i);
    const bool longNumber = whole.size() > 18;
    auto number = [](const std::string& digits) {
      return digits.size() > 18 ? *numberTokenWords(digits)  // digit by digit
                                : cardinalWords(std::stoull(digits));
    };
    auto join = [](std::initializer_list<std::vector<std::string>> parts) {
      std::vector<std::string> out;
      for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
      return out;
    };
    const bool one = whole.size() == 1 && whole[0] == '1';
    std::vector<std::vector<std::string>> readings(1);
    auto& said = readings.front();
    if (frac.size() == 2) {
      const bool noWhole = whole.find_first_not_of('0') == std::string::npos;
      const std::vector<std::string> unit{one ? cur.unit : cur.units};
      if (!noWhole) said = join({number(whole), unit});
      if (frac != "00" || noWhole) {
        if (!noWhole) said.emplace_back("and");
        said = join({said, number(frac), {frac == "01" ? cur.minor : cur.minors}});
      }
      // "$2.50" is as often "two fifty" or "two dollars fifty" as two dollars and fifty cents.
      if (!noWhole && frac >= "10" && !longNumber) {
        readings.push_back(join({number(whole), unit, number(frac)}));
        readings.push_back(join({number(whole), number(frac)}));
      }
    } else {
      said = number(whole);
      if (!frac.empty()) {
        said.emplace_back("point");
        for (const char d : frac) said = join({said, cardinalWords(std::uint64_t(d - '0'))});
      }
      // "$2.5 million": the scale word comes before the unit (two point five million dollars).
      std::size_t k = j;
      while (k < s.size() && s[k] == ' ') ++k;
      std::size_t e = k;
      while (e < s.size() && isAsciiLetter(s[e])) ++e;
      std::string scale = s.substr(k, e - k);
      for (char& ch : scale) ch = char(std::tolower(static_cast<unsigned char>(ch)));
      const bool scaled = scale == "thousand" || scale == "million" || scale == "billion" || scale == "trillion";
      if (scaled) {
        said.push_back(s.substr(k, e - k));
        j = e;
      }
      said.push_back(one && frac.empty() && !scaled ? cur.unit : cur.units);
      if (frac.empty() && !scaled && !longNumber) {
        auto withAnd = join({cardinalWordsWithAnd(std::stoull(whole)), {one ? cur.unit : cur.units}});
        if (withAnd != said) readings.push_back(std::move(withAnd));
      }
    }
    emitReadings(readings, typed);
    ++tokenIndex_;
    return j;
  }

  /// One hyphen-free part: an abbreviation, a number, letters with digits, or a word.
  void emitPart(const std::string& part, const std::string& typed) {
    bool onlyApostrophes = true;
    for (const char c : part) {
      if (c != '\'') onlyApostrophes = false;
    }
    if (onlyApostrophes) return;
    if (const auto* unit = unitAfterNumber(part)) {
      // "3.5 kg", "1 kg", "a 5-kg bag" (lang/en/units.tsv).
      const bool one = words_.back().typed == "1" || part != typed;
      emitReadings(one ? unit->afterOne : unit->afterOther, typed);
      return;
    }
    if (const auto* abbr = findAbbreviation(lang_, part)) {
      emitReadings(*abbr, typed);
      return;
    }
    if (part == typed && !roman_.empty()) {
      // "Henry VIII", "Chapter IV" (lang/en/roman.tsv).
      if (auto readings = romanReadings(part); !readings.empty()) {
        emitReadings(readings, typed);
        return;
      }
    }
    if (const auto day = part == typed ? dayOf(part) : std::nullopt; day && afterMonth()) {
      // "July 4": July fourth, July the fourth, July four (lang/en/dates.tsv).
      emitReadings(dayReadings(*day, dates_.afterMonth), typed);
      return;
    }
    if (const auto num = readNumberReadings(lang_.numbers, part); !num.empty()) {
      emitReadings(num, typed);
      return;
    }
    // Runs of letters and of digits ("mp3" -> mp three, "B52" -> B fifty two).
    std::size_t p = 0;
    while (p < part.size()) {
      const bool digits = isDigit(part[p]);
      std::size_t e = p;
      while (e < part.size() && isDigit(part[e]) == digits && part[e] != '.' && part[e] != ',' && part[e] != '/') ++e;
      if (e == p) {
        ++p;  // a stray '.', ',' or '/'
        continue;
      }
      const std::string run = part.substr(p, e - p);
      if (digits) {
        emitWords(*readNumberToken(lang_.numbers, run), typed);
      } else {
        emitWord(run, typed);
      }
      p = e;
    }
  }

  /// `part` is a unit of the language's table and the token just before it (same line, no
  /// punctuation between) or the part before its hyphen (5-kg) a number typed in digits; else
  /// nullptr.
  const UnitReadings* unitAfterNumber(const std::string& part) const {
    if (units_.empty() || words_.empty() || pending_) return nullptr;
    const ScriptWord& w = words_.back();
    const bool adjacent = w.tokenIndex + 1 == tokenIndex_ || w.tokenIndex == tokenIndex_;
    if (!adjacent || w.line != line_ || w.typed.empty() || !isDigit(w.typed[0])) return nullptr;
    const auto it = units_.find(asciiLower(part));
    return it == units_.end() ? nullptr : &it->second;
  }

  /// The readings of a Roman numeral by the word just before it (the token before, same line,
  /// no punctuation between): a counted word (chapter), another capitalised word, or neither.
  std::vector<std::vector<std::string>> romanReadings(const std::string& part) const {
    auto context = detail::RomanContext::Other;
    bool capitalised = false;
    if (!words_.empty() && !pending_) {
      const ScriptWord& w = words_.back();
      if (w.tokenIndex + 1 == tokenIndex_ && w.line == line_ && !w.typed.empty()) {
        capitalised = w.typed[0] >= 'A' && w.typed[0] <= 'Z';
        context = roman_.counts(asciiLower(w.text)) ? detail::RomanContext::Counted
                  : capitalised                      ? detail::RomanContext::Name
                                                     : detail::RomanContext::Other;
      }
    }
    return detail::romanReadings(roman_, part, context, capitalised);
  }

  /// The word before is a month name of this line, the token before this one, with no pause
  /// (punctuation) after it.
  bool afterMonth() const {
    if (dates_.months.empty() || words_.empty() || pending_) return false;
    const ScriptWord& w = words_.back();
    return w.tokenIndex + 1 == tokenIndex_ && w.line == line_ && w.readingLength == 0 &&
           dates_.isMonth(w);
  }

  /// "4 July": the day just before a month name (the last token, same line, no pause between,
  /// one reading so far) read again as the day of that month: the fourth of July, fourth July,
  /// four July (lang/en/dates.tsv).
  void rereadDayBeforeMonth(std::size_t monthWord) {
    if (dates_.months.empty() || monthWord + 1 != words_.size() || words_[monthWord].pauseBefore ||
        !dates_.isMonth(words_[monthWord])) {
      return;
    }
    const ScriptWord month = words_.back();
    std::size_t first = monthWord;
    while (first > 0 && words_[first - 1].tokenIndex + 1 == month.tokenIndex) --first;
    if (first == monthWord) return;
    const ScriptWord& head = words_[first];
    const auto day = dayOf(head.typed);
    if (!day || head.line != month.line || head.emotion != month.emotion || !head.otherReadings.empty()) return;
    for (std::size_t k = first; k < monthWord; ++k) {
      if (words_[k].typed != head.typed) return;  // not one token of its own
    }
    const ScriptWord saved = head;
    words_.erase(words_.begin() + std::ptrdiff_t(first), words_.end());
    const std::size_t index = std::exchange(tokenIndex_, saved.tokenIndex);
    const bool pending = std::exchange(pending_, saved.pauseBefore);
    emitReadings(dayReadings(*day, dates_.beforeMonth), saved.typed);
    tokenIndex_ = index;
    pending_ = pending;
    words_.push_back(month);
  }

  void emitToken(const std::string& token) {
    const std::size_t before = words_.size();
    if (const auto* abbr = findAbbreviation(lang_, token)) {
      emitReadings(*abbr, token);
    } else if (auto range = numberRangeReadings(token); !range.empty()) {
      emitReadings(range, token);
    } else {
      // Hyphenated words and initialisms not in the table split into their parts.
      std::size_t p = 0;
      while (p <= token.size()) {
        std::size_t e = p;
        while (e < token.size() && token[e] != '-' &&
               !(token[e] == '.' && e > 0 && isAsciiLetter(token[e - 1]))) {
          ++e;
        }
        if (e > p) emitPart(token.substr(p, e - p), token);
        p = e + 1;
      }
    }
    if (words_.size() == before + 1) rereadDayBeforeMonth(before);
    if (words_.size() > before) ++tokenIndex_;
  }

  /// Two numbers joined by a hyphen (English): a range or a score, "1939-1945" nineteen thirty
  /// nine to nineteen forty five, "3-2" three to two, or three two; "555-1234" is a phone
  /// number, said digit by digit. Empty for any other token.
  std::vector<std::vector<std::string>> numberRangeReadings(const std::string& token) const {
    const std::size_t dash = token.find('-');
    if (lang_.numbers != "en" || dash == std::string::npos || dash == 0 || dash > 4 ||
        token.size() - dash - 1 == 0 || token.size() - dash - 1 > 4) {
      return {};
    }
    const std::string a = token.substr(0, dash), b = token.substr(dash + 1);
    const auto digits = [](const std::string& t) { return std::all_of(t.begin(), t.end(), isDigit); };
    if (!digits(a) || !digits(b)) return {};
    // 555-1234: a phone number, read as its seven digits are (digit by digit).
    if (a.size() == 3 && b.size() == 4) return {*numberTokenWords(a + b)};
    const auto first = readNumberReadings(lang_.numbers, a), second = readNumberReadings(lang_.numbers, b);
    if (first.empty() || second.empty()) return {};
    std::vector<std::vector<std::string>> out;
    auto add = [&out](std::vector<std::string> words) {
      if (std::find(out.begin(), out.end(), words) == out.end()) out.push_back(std::move(words));
    };
    // Both sides in their first reading, then both in their second (1939-1945 as quantities:
    // one thousand nine hundred ...), each with "to" between first.
    for (std::size_t i = 0; i < 2 && i < std::max(first.size(), second.size()); ++i) {
      const auto& x = first[std::min(i, first.size() - 1)];
      const auto& y = second[std::min(i, second.size() - 1)];
      for (const bool to : {true, false}) {
        std::vector<std::string> words = x;
        if (to) words.emplace_back("to");
        words.insert(words.end(), y.begin(), y.end());
        add(std::move(words));
      }
    }
    return out;
  }

  void setEmotion(const std::string& markup) {
    const std::string_view tag = detail::trim(markup);
    if (tag.empty()) {  // {} ends the markup like {neutral}
      emotion_ = "neutral";
      intensity_.reset();
      return;
    }
    const auto parsed = parseEmotionTag(tag);
    if (!parsed) {
      throw InputError("script: " + sourceName_ + ": line " + std::to_string(line_) + ": unknown emotion markup {" +
                       std::string(tag) + "}; use an emotion of core/data/emotions/ (" +
                       joined(emotionNames(), ", ") + "), optionally with an intensity: {happy:0.5}");
    }
    emotion_ = parsed->emotion.empty() ? "neutral" : parsed->emotion;
    intensity_ = parsed->intensity;
  }

  static std::vector<std::string> emotionNames() {
    std::vector<std::string> names;
    for (const auto& e : builtinEmotions()) names.push_back(e.name);
    return names;
  }

  std::string sourceName_;
  const Language& lang_;
  const DateTable& dates_;  ///< the language's date readings, looked up once (empty: none)
  const detail::RomanTable& roman_;  ///< the language's Roman numeral readings (empty: none)
  const UnitTable& units_;  ///< the language's units read after a number (empty: none)
  std::string emotion_;
  std::optional<double> intensity_;
  std::vector<ScriptWord> words_;
  std::vector<std::string> directions_;
  std::size_t tokenIndex_ = 0;
  std::size_t line_ = 1;
  bool pending_ = false;
};

}  // namespace

std::vector<ScriptWord> tokenizeScript(std::string_view text, std::string_view sourceName,
                                       std::vector<std::string>* stageDirections, std::string_view languageCode) {
  // A script saved by Windows Notepad as "Unicode" is UTF-16 with a byte order mark.
  const std::string utf8 = utf8FromFileBytes(text, "script: " + std::string(sourceName),
                                             "save the script as UTF-8 text");
  Tokenizer tokenizer{std::string(sourceName), language(languageCode)};
  auto words = tokenizer.run(normalise(utf8));
  if (stageDirections) *stageDirections = tokenizer.directions();
  return words;
}

std::vector<ScriptWord> withReadings(const std::vector<ScriptWord>& words,
                                     const std::vector<std::pair<std::size_t, std::size_t>>& choices) {
  std::map<std::size_t, std::size_t> chosen;
  for (const auto& [i, r] : choices) {
    if (i >= words.size() || r > words[i].otherReadings.size() ||
        i + words[i].readingLength > words.size()) {
      throw InvalidArgument("script: word " + std::to_string(i + 1) + " has no reading " + std::to_string(r));
    }
    if (r > 0) chosen[i] = r;
  }
  std::vector<ScriptWord> out;
  out.reserve(words.size());
  for (std::size_t i = 0; i < words.size();) {
    const auto it = chosen.find(i);
    if (it == chosen.end()) {
      out.push_back(words[i++]);
      continue;
    }
    const ScriptWord& head = words[i];
    const ScriptWord& tail = words[i + head.readingLength - 1];
    const auto& reading = head.otherReadings[it->second - 1];
    for (std::size_t k = 0; k < reading.size(); ++k) {
      ScriptWord w = head;
      w.text = reading[k];
      w.otherReadings.clear();
      w.readingLength = 0;
      w.pauseBefore = k == 0 && head.pauseBefore;
      w.questionEnd = k + 1 == reading.size() && tail.questionEnd;
      out.push_back(std::move(w));
    }
    i += head.readingLength;
  }
  return out;
}

std::vector<std::pair<std::size_t, std::size_t>> readingsIn(const std::vector<ScriptWord>& words,
                                                            const std::vector<std::string>& spoken) {
  std::vector<std::string> said;
  said.reserve(spoken.size());
  for (const auto& w : spoken) said.push_back(asciiLower(w));
  auto standsInARow = [&](const std::vector<std::string>& run) {
    for (std::size_t p = 0; p + run.size() <= said.size(); ++p) {
      if (std::equal(run.begin(), run.end(), said.begin() + std::ptrdiff_t(p))) return true;
    }
    return false;
  };
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (std::size_t i = 0; i < words.size(); ++i) {
    const auto& head = words[i];
    if (head.otherReadings.empty() || i + head.readingLength > words.size()) continue;
    const std::size_t end = i + head.readingLength;
    std::size_t chosen = 0;
    for (std::size_t r = 0; r <= head.otherReadings.size(); ++r) {
      std::vector<std::string> run;
      if (i > 0) run.push_back(asciiLower(words[i - 1].text));
      if (r == 0) {
        for (std::size_t k = i; k < end; ++k) run.push_back(asciiLower(words[k].text));
      } else {
        for (const auto& w : head.otherReadings[r - 1]) run.push_back(asciiLower(w));
      }
      if (end < words.size()) run.push_back(asciiLower(words[end].text));
      if (standsInARow(run)) {
        chosen = r;
        break;
      }
    }
    out.emplace_back(i, chosen);
    i = end - 1;
  }
  return out;
}

std::vector<UnsaidToken> unsaidTokens(std::string_view text, std::string_view sourceName,
                                      std::string_view languageCode) {
  const Language& lang = language(languageCode);
  const std::string utf8 = utf8FromFileBytes(text, "script: " + std::string(sourceName),
                                             "save the script as UTF-8 text");
  std::vector<UnsaidToken> out;
  std::size_t line = 1;
  std::size_t i = 0;
  while (i < utf8.size()) {
    const char c = utf8[i];
    if (c == '\n' || c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
      if (c == '\n') ++line;
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < utf8.size() && std::string_view(" \t\r\n\f\v").find(utf8[j]) == std::string_view::npos) ++j;
    const std::string token = utf8.substr(i, j - i);
    i = j;
    const std::string plain = normalise(token);
    // A pause mark; an emoji normalises to nothing, so it is not one.
    if (!plain.empty() && plain.find_first_not_of(".,-\"'()[] ") == std::string::npos) continue;
    // Emotion markup ({happy}, {sad:0.5}, or its halves when typed with spaces) says how the
    // words are said; it is not a token left unsaid.
    if (!plain.empty() && (plain.front() == '{' || plain.back() == '}')) continue;
    Tokenizer tokenizer{std::string(sourceName), lang};
    if (tokenizer.run(plain).empty() && tokenizer.directions().empty()) out.push_back({token, line});
  }
  return out;
}

std::string readScriptFile(const std::filesystem::path& path) {
  return readTextFile(path, "script", "save the script as UTF-8 text");
}

}  // namespace speaku2::core
