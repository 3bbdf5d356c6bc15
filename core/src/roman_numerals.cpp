#include "roman_numerals.hpp"

#include <algorithm>

#include "data_tables.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/numbers.hpp"
#include "speaku2/core/text.hpp"
#include "text_lines.hpp"

namespace speaku2::core::detail {

bool RomanTable::counts(std::string_view lowerWord) const {
  return std::find(countedAfter.begin(), countedAfter.end(), lowerWord) != countedAfter.end();
}

namespace {

std::vector<std::vector<std::string>> parseTemplates(std::string_view value, const std::string& where) {
  std::vector<std::vector<std::string>> out;
  for (const auto& reading : splitFields(value, '|')) {
    std::vector<std::string> words;
    for (const auto& w : splitFields(trim(reading), ' ')) {
      if (!w.empty()) words.emplace_back(w);
    }
    const bool hasNumber = std::any_of(words.begin(), words.end(), [](const std::string& w) {
      return w == "{cardinal}" || w == "{ordinal}" || w == "{letters}";
    });
    if (!hasNumber) {
      throw Error(where + "the reading '" + std::string(reading) + "' has none of {cardinal}, {ordinal}, {letters}");
    }
    out.push_back(std::move(words));
  }
  return out;
}

std::string romanOf(unsigned n) {
  static const std::pair<unsigned, const char*> kParts[] = {{50, "L"}, {40, "XL"}, {10, "X"}, {9, "IX"},
                                                           {5, "V"},  {4, "IV"},  {1, "I"}};
  std::string out;
  for (const auto& [value, letters] : kParts) {
    while (n >= value) {
      out += letters;
      n -= value;
    }
  }
  return out;
}

}  // namespace

const RomanTable& romanTable(const std::string& file) {
  return embeddedTable<RomanTable>(file, [&](std::string_view text) {
    RomanTable table;
    forEachRow(text, file, [&](const std::vector<std::string_view>& f, const std::string& where) {
      if (f.size() != 2 || f[1].empty()) throw Error(where + "expected KEY<TAB>VALUE");
      if (f[0] == "counted_after") {
        table.countedAfter.push_back(asciiLower(f[1]));
      } else if (f[0] == "after_counted") {
        table.afterCounted = parseTemplates(f[1], where);
      } else if (f[0] == "after_name") {
        table.afterName = parseTemplates(f[1], where);
      } else if (f[0] == "otherwise") {
        table.otherwise = parseTemplates(f[1], where);
      } else {
        throw Error(where + "unknown key '" + std::string(f[0]) +
                    "' (counted_after, after_counted, after_name, otherwise)");
      }
    });
    return table;
  });
}

std::optional<unsigned> romanValue(std::string_view token) {
  if (token.empty() || token.size() > 8 || token.find_first_not_of("IVXL") != std::string_view::npos) {
    return std::nullopt;
  }
  unsigned n = 0;
  for (std::size_t i = 0; i < token.size(); ++i) {
    auto value = [](char c) { return c == 'I' ? 1u : c == 'V' ? 5u : c == 'X' ? 10u : 50u; };
    const unsigned v = value(token[i]);
    if (i + 1 < token.size() && value(token[i + 1]) > v) {
      n -= v;
    } else {
      n += v;
    }
  }
  // Canonical only: "IIII", "VX" and "IL" are not numerals (and the sum above is then wrong).
  if (n < 1 || n > 89 || romanOf(n) != token) return std::nullopt;
  return n;
}

std::vector<std::vector<std::string>> romanReadings(const RomanTable& table, std::string_view token,
                                                    RomanContext context, bool countedCapitalised) {
  const auto n = romanValue(token);
  if (!n) return {};
  const bool ambiguous = token.size() == 1 || (token.size() == 2 && token.find('L') != std::string_view::npos);
  if (ambiguous && !(context == RomanContext::Counted && countedCapitalised)) return {};
  const auto& templates = context == RomanContext::Counted ? table.afterCounted
                          : context == RomanContext::Name  ? table.afterName
                                                           : table.otherwise;
  // Spelled out, a numeral of one or two letters may be an initialism (an IV drip, the pronoun
  // I); "II" or "VIII" spelled is nothing anybody says.
  const bool spellable = token.size() == 1 || (token.size() == 2 && token != "II");
  std::vector<std::vector<std::string>> out;
  for (const auto& t : templates) {
    if (!spellable && std::find(t.begin(), t.end(), "{letters}") != t.end()) continue;
    std::vector<std::string> words;
    for (const auto& w : t) {
      std::vector<std::string> part;
      if (w == "{cardinal}") {
        part = cardinalWords(*n);
      } else if (w == "{ordinal}") {
        part = ordinalWords(*n);
      } else if (w == "{letters}") {
        for (const char c : token) part.emplace_back(1, c);
      } else {
        part.push_back(w);
      }
      words.insert(words.end(), part.begin(), part.end());
    }
    if (std::find(out.begin(), out.end(), words) == out.end()) out.push_back(std::move(words));
  }
  return out;
}

}  // namespace speaku2::core::detail
