// Italian number reading (number_readers.hpp) and the reader registry.
#include <array>

#include "speaku2/core/error.hpp"
#include "speaku2/core/number_readers.hpp"
#include "speaku2/core/numbers.hpp"
#include "speaku2/core/text.hpp"

namespace speaku2::core {
namespace {

constexpr std::array<std::string_view, 20> kUnits = {
    "zero",    "uno",      "due",     "tre",         "quattro",  "cinque",  "sei",
    "sette",   "otto",     "nove",    "dieci",       "undici",   "dodici",  "tredici",
    "quattordici", "quindici", "sedici", "diciassette", "diciotto", "diciannove"};
constexpr std::array<std::string_view, 10> kTens = {"",          "",         "venti",    "trenta",
                                                    "quaranta",  "cinquanta", "sessanta", "settanta",
                                                    "ottanta",   "novanta"};

bool startsWithVowel(std::string_view w) { return !w.empty() && std::string_view("aeiou").find(w[0]) != std::string_view::npos; }

/// 0..999 without the accent of a final "tre" (the caller adds it once, at the end).
std::string below1000(unsigned n) {
  std::string out;
  if (n >= 100) {
    const unsigned h = n / 100;
    out = h == 1 ? "cento" : std::string(kUnits[h]) + "cento";
    n %= 100;
    // "centottanta": cento drops its o before otto and ottanta; 108 stays centootto.
    if (n >= 80 && n < 90) out.pop_back();
  }
  if (n >= 20) {
    std::string tens(kTens[n / 10]);
    const unsigned u = n % 10;
    if (u == 1 || u == 8) tens.pop_back();  // ventuno, ventotto: the vowel meets a vowel
    out += tens;
    if (u != 0) out += kUnits[u];
  } else if (n > 0) {
    out += kUnits[n];
  }
  return out;
}

/// A compound ending in "tre" writes it "tré" (ventitré, centotré, milletré); "tre" alone not.
std::string accentFinalTre(std::string w) {
  if (w.size() > 3 && w.compare(w.size() - 3, 3, "tre") == 0) {
    w.replace(w.size() - 1, 1, "\xC3\xA9");
  }
  return w;
}

/// Below a million, as one word (without the final accent).
std::string below1000000(unsigned n) {
  if (n < 1000) return below1000(n);
  const unsigned th = n / 1000;
  const std::string head = th == 1 ? "mille" : below1000(th) + "mila";
  return head + below1000(n % 1000);
}

std::string digitByDigit(std::string_view digits) {
  std::string out;
  for (const char d : digits) {
    if (!out.empty()) out.push_back(' ');
    out += kUnits[std::size_t(d - '0')];
  }
  return out;
}

bool allDigits(std::string_view s) {
  if (s.empty()) return false;
  for (const char c : s) {
    if (c < '0' || c > '9') return false;
  }
  return true;
}

std::vector<std::string> words(const std::string& text) {
  std::vector<std::string> out;
  std::size_t p = 0;
  while (p < text.size()) {
    std::size_t e = text.find(' ', p);
    if (e == std::string::npos) e = text.size();
    if (e > p) out.push_back(text.substr(p, e - p));
    p = e + 1;
  }
  return out;
}

/// Digits with optional period thousand groups ("1.000.000"): the value, or nullopt.
std::optional<std::uint64_t> parseGrouped(std::string_view s) {
  std::string digits;
  std::size_t group = 0;
  bool grouped = false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '.') {
      if ((grouped && group != 3) || group == 0 || group > 3) return std::nullopt;
      grouped = true;
      group = 0;
    } else if (s[i] >= '0' && s[i] <= '9') {
      digits.push_back(s[i]);
      ++group;
    } else {
      return std::nullopt;
    }
  }
  if (digits.empty() || (grouped && group != 3) || digits.size() > 18) return std::nullopt;
  return std::stoull(digits);
}

}  // namespace

std::string italianCardinal(std::uint64_t n) {
  if (n == 0) return "zero";
  struct Scale {
    std::uint64_t value;
    std::string_view one, many;
  };
  constexpr std::array<Scale, 3> kScales = {{{1000000000000ULL, "un bilione", "bilioni"},
                                             {1000000000ULL, "un miliardo", "miliardi"},
                                             {1000000ULL, "un milione", "milioni"}}};
  std::string out;
  for (const auto& s : kScales) {
    if (n < s.value) continue;
    const std::uint64_t k = n / s.value;
    n %= s.value;
    if (!out.empty()) out.push_back(' ');
    out += k == 1 ? std::string(s.one) : italianCardinal(k) + " " + std::string(s.many);
  }
  if (n > 0) {
    if (!out.empty()) out += " e ";  // "un milione e duecentomila"
    out += accentFinalTre(below1000000(unsigned(n)));
  }
  return out;
}

std::string italianOrdinal(std::uint64_t n, bool feminine) {
  constexpr std::array<std::string_view, 11> kFirst = {"",      "prim",    "second", "terz",  "quart", "quint",
                                                       "sest",  "settim",  "ottav",  "non",   "decim"};
  std::string stem;
  if (n >= 1 && n <= 10) {
    stem = kFirst[n];
  } else {
    std::string c = italianCardinal(n);
    if (c.size() > 3 && c.compare(c.size() - 4, 4, "tr\xC3\xA9") == 0) {
      c.replace(c.size() - 2, 2, "e");  // ventitré -> ventitreesimo
      stem = c + "esim";
    } else if (c.size() >= 3 && c.compare(c.size() - 3, 3, "sei") == 0) {
      stem = c + "esim";  // ventiseiesimo
    } else {
      if (!c.empty() && startsWithVowel(c.substr(c.size() - 1))) c.pop_back();
      if (c.size() > 3 && c.compare(c.size() - 3, 3, "mil") == 0) c += "l";  // duemila -> duemillesimo
      stem = c + "esim";
    }
  }
  return stem + (feminine ? "a" : "o");
}

std::optional<std::vector<std::string>> italianNumberTokenWords(std::string_view token) {
  if (token.empty()) return std::nullopt;
  // "'80" (gli anni '80): the decade.
  if (token.size() == 3 && token[0] == '\'' && allDigits(token.substr(1))) {
    return words(italianCardinal(std::stoull(std::string(token.substr(1)))));
  }
  // Ordinals: 1° 1º 2ª (degree sign, masculine and feminine ordinal indicators) or 1o 2a.
  for (const auto& [suffix, feminine] :
       std::array<std::pair<std::string_view, bool>, 5>{{{"\xC2\xB0", false}, {"\xC2\xBA", false},
                                                         {"\xC2\xAA", true}, {"o", false}, {"a", true}}}) {
    if (token.size() > suffix.size() && token.substr(token.size() - suffix.size()) == suffix) {
      const auto digits = token.substr(0, token.size() - suffix.size());
      if (allDigits(digits) && digits.size() <= 9) return words(italianOrdinal(std::stoull(std::string(digits)), feminine));
    }
  }
  // A time: 15:30 -> quindici e trenta; 15:00 -> quindici.
  if (const auto colon = token.find(':'); colon != std::string_view::npos) {
    const auto h = token.substr(0, colon), m = token.substr(colon + 1);
    if (!allDigits(h) || !allDigits(m) || h.size() > 2 || m.size() != 2) return std::nullopt;
    auto out = words(italianCardinal(std::stoull(std::string(h))));
    if (const unsigned mm = unsigned(std::stoul(std::string(m))); mm != 0) {
      out.push_back("e");
      for (auto& w : words(italianCardinal(mm))) out.push_back(w);
    }
    return out;
  }
  // A decimal comma: 3,5 -> tre virgola cinque.
  if (const auto comma = token.find(','); comma != std::string_view::npos) {
    const auto whole = parseGrouped(token.substr(0, comma));
    const auto frac = token.substr(comma + 1);
    if (!whole || !allDigits(frac)) return std::nullopt;
    auto out = words(italianCardinal(*whole));
    out.push_back("virgola");
    for (auto& w : words(frac.size() <= 2 && frac[0] != '0' ? italianCardinal(std::stoull(std::string(frac)))
                                                              : digitByDigit(frac))) {
      out.push_back(w);
    }
    return out;
  }
  if (allDigits(token) && (token.size() > 18 || (token.size() > 1 && token[0] == '0'))) {
    return words(digitByDigit(token));
  }
  if (const auto n = parseGrouped(token)) return words(italianCardinal(*n));
  return std::nullopt;
}

std::vector<std::string> numberReaderNames() { return {"en", "it"}; }

std::optional<std::vector<std::string>> readNumberToken(std::string_view reader, std::string_view token) {
  if (reader == "en") return numberTokenWords(token);
  if (reader == "it") return italianNumberTokenWords(token);
  throw InvalidArgument("numbers: no number reader '" + std::string(reader) + "' (known: " +
                        joined(numberReaderNames(), ", ") + ")");
}

std::vector<std::string> readCardinal(std::string_view reader, std::uint64_t n) {
  if (reader == "en") return cardinalWords(n);
  if (reader == "it") return words(italianCardinal(n));
  throw InvalidArgument("numbers: no number reader '" + std::string(reader) + "' (known: " +
                        joined(numberReaderNames(), ", ") + ")");
}

}  // namespace speaku2::core
