#include "speaku2/core/nrl_rules.hpp"

#include <algorithm>
#include <cctype>

#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"

namespace speaku2::core {
namespace {

// Character classes exactly as english.c defines them: vowels are A E I O U only, a consonant
// is any other upper-case letter (so Y is a consonant), blanks and apostrophes are neither.
bool isVowelLetter(char c) { return c == 'A' || c == 'E' || c == 'I' || c == 'O' || c == 'U'; }
bool isConsonantLetter(char c) { return c >= 'A' && c <= 'Z' && !isVowelLetter(c); }
bool isVoicedConsonant(char c) {
  switch (c) {
    case 'B': case 'D': case 'V': case 'G': case 'J': case 'L': case 'M': case 'N': case 'R':
    case 'W': case 'Z':
      return true;
    default:
      return false;
  }
}
bool isFrontVowel(char c) { return c == 'E' || c == 'I' || c == 'Y'; }
bool isLiteral(char c) { return (c >= 'A' && c <= 'Z') || c == '\'' || c == ' '; }

/// The padded word " WORD " with '\0' outside it, like the C string english.c scans.
class Text {
 public:
  explicit Text(std::string s) : s_(std::move(s)) {}
  char at(long i) const {
    return (i < 0 || i >= static_cast<long>(s_.size())) ? '\0' : s_[static_cast<std::size_t>(i)];
  }
  long size() const { return static_cast<long>(s_.size()); }

 private:
  std::string s_;
};

// leftmatch(): the pattern is read from its last character backwards, the text from the
// character before MATCH backwards. No backtracking: '#' and ':' are greedy, as in english.c.
bool leftMatch(const std::string& pattern, const Text& text, long pos) {
  for (auto it = pattern.rbegin(); it != pattern.rend(); ++it) {
    const char p = *it;
    if (isLiteral(p)) {
      if (text.at(pos) != p) return false;
      --pos;
      continue;
    }
    switch (p) {
      case '#':  // one or more vowels
        if (!isVowelLetter(text.at(pos))) return false;
        --pos;
        while (isVowelLetter(text.at(pos))) --pos;
        break;
      case ':':  // zero or more consonants
        while (isConsonantLetter(text.at(pos))) --pos;
        break;
      case '^':  // exactly one consonant
        if (!isConsonantLetter(text.at(pos))) return false;
        --pos;
        break;
      case '.':  // one voiced consonant
        if (!isVoicedConsonant(text.at(pos))) return false;
        --pos;
        break;
      case '+':  // one front vowel
        if (!isFrontVowel(text.at(pos))) return false;
        --pos;
        break;
      default:  // rejected when the table was parsed
        return false;
    }
  }
  return true;
}

// rightmatch(): the pattern forwards from its first character, the text from after MATCH.
bool rightMatch(const std::string& pattern, const Text& text, long pos) {
  for (const char p : pattern) {
    if (isLiteral(p)) {
      if (text.at(pos) != p) return false;
      ++pos;
      continue;
    }
    switch (p) {
      case '#':
        if (!isVowelLetter(text.at(pos))) return false;
        ++pos;
        while (isVowelLetter(text.at(pos))) ++pos;
        break;
      case ':':
        while (isConsonantLetter(text.at(pos))) ++pos;
        break;
      case '^':
        if (!isConsonantLetter(text.at(pos))) return false;
        ++pos;
        break;
      case '.':
        if (!isVoicedConsonant(text.at(pos))) return false;
        ++pos;
        break;
      case '+':
        if (!isFrontVowel(text.at(pos))) return false;
        ++pos;
        break;
      case '%':  // a suffix: ER, E, ES, ED, ING, ELY (english.c's exact scan)
        if (text.at(pos) == 'E') {
          ++pos;
          if (text.at(pos) == 'L') {
            if (text.at(pos + 1) == 'Y') pos += 2;  // ELY; otherwise just E, L not gobbled
          } else if (text.at(pos) == 'R' || text.at(pos) == 'S' || text.at(pos) == 'D') {
            ++pos;
          }
        } else if (text.at(pos) == 'I' && text.at(pos + 1) == 'N' && text.at(pos + 2) == 'G') {
          pos += 3;
        } else {
          return false;
        }
        break;
      default:
        return false;
    }
  }
  return true;
}

std::vector<std::string_view> splitTabs(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t tab = line.find('\t', start);
    if (tab == std::string_view::npos) {
      out.push_back(line.substr(start));
      return out;
    }
    out.push_back(line.substr(start, tab - start));
    start = tab + 1;
  }
}

std::string fileBlanks(std::string_view field) {
  std::string s(field);
  for (char& c : s) {
    if (c == '_') c = ' ';
  }
  return s;
}

std::string quoted(std::string_view s) { return "\"" + std::string(s) + "\""; }

}  // namespace

NrlRules NrlRules::parse(std::string_view text, std::string_view sourceName) {
  return parseWith(text, sourceName, nullptr);
}

NrlRules NrlRules::parse(std::string_view text, std::string_view sourceName, const PhoneInventory& inventory) {
  return parseWith(text, sourceName, &inventory);
}

NrlRules NrlRules::parseWith(std::string_view text, std::string_view sourceName, const PhoneInventory* inventory) {
  NrlRules table;
  std::size_t lineNo = 0;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t nl = text.find('\n', start);
    if (nl == std::string_view::npos) nl = text.size();
    std::string_view line = text.substr(start, nl - start);
    start = nl + 1;
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.empty() || line.front() == '#') {
      if (nl == text.size()) break;
      continue;
    }
    const std::string where =
        "g2p: " + std::string(sourceName) + ": line " + std::to_string(lineNo) + ": ";
    const auto fields = splitTabs(line);
    if (fields.size() != 5) {
      throw InputError(where + "expected 5 tab-separated columns (GROUP LEFT MATCH RIGHT "
                       "OUTPUT), found " + std::to_string(fields.size()));
    }
    NrlRule rule;
    rule.line = lineNo;
    const std::string_view group = fields[0];
    if (group == "punct") {
      rule.group = 0;
    } else if (group.size() == 1 && group[0] >= 'A' && group[0] <= 'Z') {
      rule.group = group[0];
    } else {
      throw InputError(where + "group " + quoted(group) +
                       " is neither an upper-case letter A-Z nor 'punct'");
    }
    rule.left = fileBlanks(fields[1]);
    rule.match = fileBlanks(fields[2]);
    rule.right = fileBlanks(fields[3]);
    if (rule.match.empty()) throw InputError(where + "MATCH column is empty");
    for (const char c : rule.match) {
      if (std::islower(static_cast<unsigned char>(c))) {
        throw InputError(where + "MATCH " + quoted(fields[2]) + " must be upper case");
      }
    }
    if (rule.group != 0 && rule.match[0] != rule.group) {
      throw InputError(where + "MATCH " + quoted(fields[2]) + " does not start with its group's letter " +
                       std::string(1, rule.group));
    }
    if (rule.group == 0 && rule.match[0] >= 'A' && rule.match[0] <= 'Z') {
      throw InputError(where + "MATCH " + quoted(fields[2]) +
                       " starts with a letter but is in the punct group");
    }
    auto checkContext = [&](const std::string& pattern, std::string_view raw, bool isRight) {
      for (const char c : pattern) {
        if (isLiteral(c) || c == '#' || c == ':' || c == '^' || c == '.' || c == '+') continue;
        if (c == '%' && isRight) continue;
        throw InputError(where + (isRight ? "right" : "left") + " context " + quoted(raw) +
                         ": symbol '" + std::string(1, c) + "' is not allowed" +
                         (c == '%' ? " (the suffix symbol % is for the right context only)"
                                   : " (use letters, _ # : ^ . + and, on the right, %)"));
      }
    };
    checkContext(rule.left, fields[1], false);
    checkContext(rule.right, fields[3], true);
    const std::string_view out = fields[4];
    if (out == "(silent)") {
    } else if (out == "<pause>") {
      rule.pause = true;
    } else {
      std::size_t p = 0;
      while (p < out.size()) {
        while (p < out.size() && out[p] == ' ') ++p;
        std::size_t e = p;
        while (e < out.size() && out[e] != ' ') ++e;
        if (e > p) {
          const std::string_view sym = out.substr(p, e - p);
          if (inventory) {
            const auto it = inventory->find(sym);
            if (it == inventory->end()) {
              throw InputError(where + "unknown phone " + quoted(sym) +
                               " in OUTPUT (use the symbols of the language's phonemes.tsv, "
                               "'(silent)' or '<pause>')");
            }
            rule.output.insert(rule.output.end(), it->second.begin(), it->second.end());
            p = e;
            continue;
          }
          const auto ph = phonemeFromSymbol(sym);
          if (!ph) {
            throw InputError(where + "unknown phoneme " + quoted(sym) +
                             " in OUTPUT (use the NRL symbols of docs/phonemes.md, "
                             "'(silent)' or '<pause>')");
          }
          rule.output.push_back(*ph);
        }
        p = e;
      }
      if (rule.output.empty()) {
        throw InputError(where + "OUTPUT is empty (write '(silent)' for no phonemes)");
      }
    }
    const std::size_t groupIndex = rule.group == 0 ? 0 : static_cast<std::size_t>(rule.group - 'A' + 1);
    table.groups_[groupIndex].push_back(table.rules_.size());
    table.rules_.push_back(std::move(rule));
    if (nl == text.size()) break;
  }
  if (table.rules_.empty()) {
    throw InputError("g2p: " + std::string(sourceName) + ": no rules found");
  }
  return table;
}

NrlRules NrlRules::fromFile(const std::filesystem::path& path) {
  return parse(readTextFile(path), path.string());
}

const NrlRules& NrlRules::builtin() {
  static const NrlRules kRules = [] {
    const auto text = embeddedData("lang/en/letter_rules.tsv");
    if (!text) throw Error("g2p: the embedded rule table lang/en/letter_rules.tsv is missing from the build");
    return parse(*text, "lang/en/letter_rules.tsv (embedded)");
  }();
  return kRules;
}

std::vector<NrlStep> NrlRules::apply(std::string_view word, const std::vector<std::size_t>& barriers) const {
  std::string padded = " ";
  for (const char c : word) {
    padded.push_back(static_cast<char>(std::toupper(static_cast<unsigned char>(c))));
  }
  padded.push_back(' ');
  const Text text(padded);
  std::vector<NrlStep> steps;
  long index = 1;  // skip the initial blank, as xlate_word does
  while (index < text.size() - 1) {
    const char c = text.at(index);
    const std::size_t groupIndex = (c >= 'A' && c <= 'Z') ? static_cast<std::size_t>(c - 'A' + 1) : 0;
    const NrlRule* found = nullptr;
    long remainder = index;
    // Whether a step over the word's letters [index - 1, r - 1) covers both sides of a barrier.
    const auto straddles = [&](long r) {
      const auto b = std::upper_bound(barriers.begin(), barriers.end(), static_cast<std::size_t>(index - 1));
      return b != barriers.end() && static_cast<long>(*b) < std::min(r, text.size() - 1) - 1;
    };
    for (const bool keepBarriers : {true, false}) {
      for (const std::size_t ri : groups_[groupIndex]) {
        const NrlRule& rule = rules_[ri];
        long r = index;
        bool ok = true;
        for (const char m : rule.match) {
          if (text.at(r) != m) {
            ok = false;
            break;
          }
          ++r;
        }
        if (!ok) continue;
        if (keepBarriers && straddles(r)) continue;
        if (!leftMatch(rule.left, text, index - 1)) continue;
        if (!rightMatch(rule.right, text, r)) continue;
        found = &rule;
        remainder = r;
        break;
      }
      if (found || barriers.empty()) break;
    }
    if (!found) {
      // Name the whole character (a UTF-8 letter is several bytes) and count characters.
      std::size_t at = static_cast<std::size_t>(index - 1);
      while (at > 0 && (static_cast<unsigned char>(word[at]) & 0xC0) == 0x80) --at;
      std::size_t end = at + 1;
      while (end < word.size() && (static_cast<unsigned char>(word[end]) & 0xC0) == 0x80) ++end;
      const auto position = 1 + std::count_if(word.begin(), word.begin() + long(at), [](char ch) {
                              return (static_cast<unsigned char>(ch) & 0xC0) != 0x80;
                            });
      throw InputError("g2p: no letter-to-sound rule matches '" + std::string(word.substr(at, end - at)) +
                       "' at position " + std::to_string(position) + " of \"" + std::string(word) +
                       "\"; spell the word out or give its pronunciation in a lexicon (--lexicon)");
    }
    // A MATCH may run into the closing blank (" " rules); clamp the step to the word.
    const long wordEnd = text.size() - 1;
    steps.push_back(NrlStep{static_cast<std::size_t>(index - 1),
                            static_cast<std::size_t>(std::min(remainder, wordEnd) - 1), found});
    index = remainder;
  }
  return steps;
}

std::vector<Phoneme> NrlRules::translate(std::string_view word) const {
  std::vector<Phoneme> out;
  for (const auto& step : apply(word)) {
    out.insert(out.end(), step.rule->output.begin(), step.rule->output.end());
  }
  return out;
}

}  // namespace speaku2::core
