#include "speaku2/core/numbers.hpp"

#include <algorithm>
#include <array>
#include <cctype>

#include "speaku2/core/number_readers.hpp"

namespace speaku2::core {
namespace {

constexpr std::array<std::string_view, 20> kOnes = {
    "zero",    "one",     "two",       "three",    "four",     "five",    "six",
    "seven",   "eight",   "nine",      "ten",      "eleven",   "twelve",  "thirteen",
    "fourteen", "fifteen", "sixteen",  "seventeen", "eighteen", "nineteen"};
constexpr std::array<std::string_view, 10> kTens = {"",      "",      "twenty",  "thirty", "forty",
                                                    "fifty", "sixty", "seventy", "eighty", "ninety"};
struct Scale {
  std::uint64_t value;
  std::string_view name;
};
constexpr std::array<Scale, 6> kScales = {{{1000000000000000000ULL, "quintillion"},
                                           {1000000000000000ULL, "quadrillion"},
                                           {1000000000000ULL, "trillion"},
                                           {1000000000ULL, "billion"},
                                           {1000000ULL, "million"},
                                           {1000ULL, "thousand"}}};

void below100(unsigned n, std::vector<std::string>& out) {
  if (n < 20) {
    out.emplace_back(kOnes[n]);
    return;
  }
  out.emplace_back(kTens[n / 10]);
  if (n % 10 != 0) out.emplace_back(kOnes[n % 10]);
}

void below1000(unsigned n, std::vector<std::string>& out) {
  if (n >= 100) {
    out.emplace_back(kOnes[n / 100]);
    out.emplace_back("hundred");
    n %= 100;
    if (n == 0) return;
  }
  below100(n, out);
}

bool allDigits(std::string_view s) {
  if (s.empty()) return false;
  for (const char c : s) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  }
  return true;
}

std::uint64_t toNumber(std::string_view digits) {
  std::uint64_t n = 0;
  for (const char c : digits) n = n * 10 + static_cast<std::uint64_t>(c - '0');
  return n;
}

/// Each digit as a word, `zero` for 0 ("zero" in 3.05 and 007; "oh" in 101 and phone numbers).
std::vector<std::string> digitByDigit(std::string_view digits, std::string_view zero = "zero") {
  std::vector<std::string> out;
  for (const char c : digits) out.emplace_back(c == '0' ? zero : kOnes[static_cast<std::size_t>(c - '0')]);
  return out;
}

// Up to 18 digits always fit in uint64_t.
constexpr std::size_t kMaxCardinalDigits = 18;

}  // namespace

std::vector<std::string> cardinalWords(std::uint64_t n) {
  std::vector<std::string> out;
  if (n == 0) {
    out.emplace_back("zero");
    return out;
  }
  for (const auto& scale : kScales) {
    if (n >= scale.value) {
      const std::uint64_t count = n / scale.value;
      for (auto& w : cardinalWords(count)) out.push_back(std::move(w));
      out.emplace_back(scale.name);
      n %= scale.value;
    }
  }
  if (n > 0) below1000(static_cast<unsigned>(n), out);
  return out;
}

namespace {

/// The last word of a cardinal made ordinal: twenty -> twentieth, one -> first.
std::vector<std::string> ordinalOf(std::vector<std::string> words) {
  std::string& last = words.back();
  static const std::array<std::pair<std::string_view, std::string_view>, 7> kIrregular = {{
      {"one", "first"}, {"two", "second"}, {"three", "third"}, {"five", "fifth"},
      {"eight", "eighth"}, {"nine", "ninth"}, {"twelve", "twelfth"}}};
  for (const auto& [card, ord] : kIrregular) {
    if (last == card) {
      last = std::string(ord);
      return words;
    }
  }
  if (last.back() == 'y') {
    last.pop_back();
    last += "ieth";  // twenty -> twentieth
  } else {
    last += "th";
  }
  return words;
}

}  // namespace

std::vector<std::string> ordinalWords(std::uint64_t n) { return ordinalOf(cardinalWords(n)); }

std::vector<std::string> cardinalWordsWithAnd(std::uint64_t n) {
  const std::uint64_t rest = n % 100;
  if (n < 100 || rest == 0) return cardinalWords(n);
  auto words = cardinalWords(n - rest);
  words.emplace_back("and");
  below100(static_cast<unsigned>(rest), words);
  return words;
}

std::vector<std::string> yearWords(unsigned year) {
  const unsigned century = year / 100;
  const unsigned rest = year % 100;
  if (year >= 2000 && year <= 2009) return cardinalWords(year);
  std::vector<std::string> out;
  below100(century, out);
  if (rest == 0) {
    out.emplace_back("hundred");
  } else if (rest < 10) {
    out.emplace_back("oh");
    out.emplace_back(kOnes[rest]);
  } else {
    below100(rest, out);
  }
  return out;
}

namespace {

/// "1/2", "3/4", "24/7": numerator and denominator of one to three digits each, or nullopt.
std::optional<std::pair<std::uint64_t, std::uint64_t>> fractionOf(std::string_view token) {
  const std::size_t slash = token.find('/');
  if (slash == std::string_view::npos || slash == 0 || slash > 3 || token.size() - slash - 1 == 0 ||
      token.size() - slash - 1 > 3) {
    return std::nullopt;
  }
  const std::string_view n = token.substr(0, slash), d = token.substr(slash + 1);
  if (!allDigits(n) || !allDigits(d)) return std::nullopt;
  return std::pair{toNumber(n), toNumber(d)};
}

/// A proper fraction with a denominator of 2 to 16 is said as one (three quarters); "24/7" and
/// "9/11" as two numbers.
bool saidAsFraction(std::uint64_t n, std::uint64_t d) { return n >= 1 && n < d && d >= 2 && d <= 16; }

/// "three quarters", "one half", "five eighths"; with `article` "a half", "a third".
std::vector<std::string> fractionWords(std::uint64_t n, std::uint64_t d, bool article, bool fourths = false) {
  std::vector<std::string> words = article ? std::vector<std::string>{"a"} : cardinalWords(n);
  if (d == 2) {
    words.emplace_back(n == 1 ? "half" : "halves");
  } else if (d == 4 && !fourths) {
    words.emplace_back(n == 1 ? "quarter" : "quarters");
  } else {
    auto ordinal = ordinalWords(d);
    if (n > 1) ordinal.back() += "s";  // thirds, fifths, twelfths
    words.insert(words.end(), ordinal.begin(), ordinal.end());
  }
  return words;
}

std::vector<std::string> twoNumbers(std::uint64_t n, std::uint64_t d, const char* between) {
  auto words = cardinalWords(n);
  if (between) words.emplace_back(between);
  for (auto& w : cardinalWords(d)) words.push_back(std::move(w));
  return words;
}

}  // namespace

std::optional<std::vector<std::string>> numberTokenWords(std::string_view token) {
  // Decades and plurals: "1990s", "80s", "'90s", "1900's" -> nineteen nineties, eighties,
  // nineties, nineteen hundreds (the number's last word in the plural, not "... s").
  std::string_view plural = token;
  if (!plural.empty() && plural.front() == '\'') plural.remove_prefix(1);
  if (plural.size() >= 2 && (plural.back() == 's' || plural.back() == 'S')) {
    plural.remove_suffix(plural.size() >= 3 && plural[plural.size() - 2] == '\'' ? 2 : 1);
    if (allDigits(plural)) {
      auto words = numberTokenWords(plural);
      if (!words) return std::nullopt;
      std::string& last = words->back();
      if (last.back() == 'y') {
        last.back() = 'i';
        last += "es";  // twenty -> twenties
      } else {
        last += last.back() == 'x' ? "es" : "s";  // six -> sixes, ten -> tens
      }
      return words;
    }
  }
  if (token.empty() || !std::isdigit(static_cast<unsigned char>(token.front()))) return std::nullopt;
  // A fraction: "1/2" -> one half, "3/4" -> three quarters; "24/7" -> twenty four seven.
  if (const auto f = fractionOf(token)) {
    return saidAsFraction(f->first, f->second) ? fractionWords(f->first, f->second, false)
                                               : twoNumbers(f->first, f->second, nullptr);
  }
  // A time of day: "2:30" -> two thirty, "12:05" -> twelve oh five, "4:00" -> four o'clock.
  if (const std::size_t colon = token.find(':');
      colon != std::string_view::npos && colon <= 2 && token.size() == colon + 3 &&
      allDigits(token.substr(0, colon)) && allDigits(token.substr(colon + 1))) {
    auto words = cardinalWords(toNumber(token.substr(0, colon)));
    const std::uint64_t minutes = toNumber(token.substr(colon + 1));
    if (minutes == 0) {
      words.emplace_back("o'clock");
    } else {
      if (minutes < 10) words.emplace_back("oh");
      for (auto& w : cardinalWords(minutes)) words.push_back(std::move(w));
    }
    return words;
  }
  // Ordinals: digits + st/nd/rd/th in any case.
  if (token.size() >= 3) {
    const std::string_view digits = token.substr(0, token.size() - 2);
    std::string suffix(token.substr(token.size() - 2));
    for (char& c : suffix) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (allDigits(digits) && (suffix == "st" || suffix == "nd" || suffix == "rd" || suffix == "th")) {
      if (digits.size() > kMaxCardinalDigits) return std::nullopt;
      return ordinalWords(toNumber(digits));
    }
  }
  if (allDigits(token)) {
    if (token.size() > 1 && token.front() == '0') return digitByDigit(token);
    if (token.size() > kMaxCardinalDigits) return digitByDigit(token);
    // Seven digits and more without separators are a phone, account or order number, said
    // digit by digit (5551234: five five five one two three four); the amount is another reading.
    if (token.size() >= 7) return digitByDigit(token, "oh");
    const std::uint64_t n = toNumber(token);
    if (token.size() == 4 && ((n >= 1100 && n <= 1999) || (n >= 2000 && n <= 2099))) {
      return yearWords(static_cast<unsigned>(n));
    }
    return cardinalWords(n);
  }
  // Decimal: digits '.' digits.
  const std::size_t dot = token.find('.');
  if (dot != std::string_view::npos) {
    const std::string_view whole = token.substr(0, dot);
    const std::string_view frac = token.substr(dot + 1);
    if (!allDigits(frac)) return std::nullopt;
    auto words = numberTokenWords(whole);  // "1,000.5" -> one thousand point five
    if (!words || whole.find_first_not_of("0123456789,") != std::string_view::npos) return std::nullopt;
    if (allDigits(whole) && whole.size() == 4) words = cardinalWords(toNumber(whole));  // not a year
    words->emplace_back("point");
    for (auto& w : digitByDigit(frac)) words->push_back(std::move(w));
    return words;
  }
  // Thousands separators: 1-3 digits, then groups of exactly three.
  const std::size_t comma = token.find(',');
  if (comma != std::string_view::npos && comma >= 1 && comma <= 3) {
    std::string digits(token.substr(0, comma));
    std::size_t p = comma;
    while (p < token.size()) {
      if (token[p] != ',' || p + 4 > token.size() || !allDigits(token.substr(p + 1, 3))) {
        return std::nullopt;
      }
      digits.append(token.substr(p + 1, 3));
      p += 4;
    }
    if (!allDigits(digits) || digits.size() > kMaxCardinalDigits) return std::nullopt;
    return cardinalWords(toNumber(digits));
  }
  return std::nullopt;
}

namespace {

bool isOrdinalSuffix(std::string_view suffix) {
  std::string s(suffix);
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s == "st" || s == "nd" || s == "rd" || s == "th";
}

/// The readings of a time of day other than numberTokenWords()' ("15:30" -> fifteen thirty).
void timeReadings(std::uint64_t hour, std::uint64_t minutes, std::vector<std::vector<std::string>>& out) {
  auto clock12 = [](std::uint64_t h) { return h % 12 == 0 ? std::uint64_t(12) : h % 12; };
  auto said = [](std::uint64_t h, std::uint64_t m) {
    auto words = cardinalWords(h);
    if (m > 0 && m < 10) words.emplace_back("oh");
    if (m > 0) {
      for (auto& w : cardinalWords(m)) words.push_back(std::move(w));
    }
    return words;
  };
  const std::uint64_t h12 = clock12(hour);
  if (hour > 12 || hour == 0) {
    auto words = said(h12, minutes);
    if (minutes == 0) words.emplace_back("o'clock");
    out.push_back(std::move(words));
  }
  if (minutes == 0) {
    out.push_back(cardinalWords(h12));  // "at 4:00" -> at four
    if (hour >= 10) {
      auto words = cardinalWords(hour);
      words.emplace_back("hundred");  // 15:00 -> fifteen hundred
      out.push_back(std::move(words));
    }
  }
  auto phrase = [&](std::initializer_list<std::string_view> lead, std::uint64_t h) {
    std::vector<std::string> words(lead.begin(), lead.end());
    for (auto& w : cardinalWords(clock12(h))) words.push_back(std::move(w));
    out.push_back(std::move(words));
  };
  if (minutes == 15) phrase({"quarter", "past"}, hour);
  if (minutes == 30) phrase({"half", "past"}, hour);
  if (minutes == 45) phrase({"quarter", "to"}, hour + 1);
}

}  // namespace

std::vector<std::vector<std::string>> numberTokenReadings(std::string_view token) {
  const auto first = numberTokenWords(token);
  if (!first) return {};
  std::vector<std::vector<std::string>> out{*first};
  std::vector<std::vector<std::string>> more;
  if (const auto f = fractionOf(token)) {
    if (saidAsFraction(f->first, f->second)) {
      if (f->first == 1) more.push_back(fractionWords(1, f->second, true));  // a half, a third
      if (f->second == 4) more.push_back(fractionWords(f->first, 4, false, true));  // three fourths
      if (f->first == 1 && f->second == 2) more.push_back({"half"});
      if (f->second >= 10) more.push_back(twoNumbers(f->first, f->second, nullptr));  // 9/11, 7/11
    }
    more.push_back(twoNumbers(f->first, f->second, "over"));
  } else if (const std::size_t colon = token.find(':'); colon != std::string_view::npos) {
    if (allDigits(token.substr(0, colon)) && allDigits(token.substr(colon + 1))) {
      timeReadings(toNumber(token.substr(0, colon)), toNumber(token.substr(colon + 1)), more);
    }
  } else if (allDigits(token) && token.size() > 1 && token.front() == '0') {
    more.push_back(digitByDigit(token, "oh"));
  } else if (allDigits(token) && token.size() <= kMaxCardinalDigits) {
    const std::uint64_t n = toNumber(token);
    more.push_back(cardinalWords(n));  // a year as a quantity: 2024 -> two thousand twenty four
    more.push_back(cardinalWordsWithAnd(n));
    if (token.size() == 4 && n >= 2001 && n <= 2009) more.push_back({"twenty", "oh", std::string(kOnes[n - 2000])});
    // Numbers said digit by digit: 911, room 101 (one oh one), flight numbers; not a round
    // hundred (300 is three hundred) or a year.
    if ((token.size() == 3 && token.substr(1) != "00") || token.size() >= 5) more.push_back(digitByDigit(token, "oh"));
  } else if (token.size() >= 3 && allDigits(token.substr(0, token.size() - 2)) &&
             token.size() - 2 <= kMaxCardinalDigits && isOrdinalSuffix(token.substr(token.size() - 2))) {
    more.push_back(ordinalOf(cardinalWordsWithAnd(toNumber(token.substr(0, token.size() - 2)))));
  } else if (token.find_first_not_of("0123456789,") == std::string_view::npos) {
    std::string digits;
    for (const char c : token) {
      if (c != ',') digits.push_back(c);
    }
    if (digits.size() <= kMaxCardinalDigits) more.push_back(cardinalWordsWithAnd(toNumber(digits)));
  }
  for (auto& r : more) {
    if (!r.empty() && std::find(out.begin(), out.end(), r) == out.end()) out.push_back(std::move(r));
  }
  return out;
}

std::vector<std::vector<std::string>> readNumberReadings(std::string_view reader, std::string_view token) {
  if (reader == "en") return numberTokenReadings(token);
  if (auto words = readNumberToken(reader, token)) return {std::move(*words)};
  return {};
}

}  // namespace speaku2::core
