#include "speaku2/formats/textgrid_reader.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <optional>

#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/expressions.hpp"
#include "speaku2/core/text.hpp"

namespace speaku2::formats {
namespace {

// Praat stores times with up to 17 significant digits; two intervals "touch" when their shared
// boundary agrees to well below a sample at 96 kHz.
constexpr double kBoundaryToleranceSec = 1e-6;

std::string fail(std::string_view source, std::size_t line, const std::string& what) {
  return "textgrid: " + std::string(source) + ": line " + std::to_string(line) + ": " + what;
}

// Praat writes UTF-16 (with BOM) when a label is not ASCII; convert to UTF-8 up front.
std::string toUtf8(std::string_view bytes, std::string_view source) {
  return core::utf8FromFileBytes(bytes, "textgrid: " + std::string(source), "save it again in Praat");
}

struct Token {
  enum Kind { String, Number, Flag } kind;
  std::string text;    // String: unescaped content; Flag: "exists"/"absent"
  double value = 0.0;  // Number
  std::size_t line = 1;
};

// Praat's text format is a sequence of numbers, quoted strings and <flags>; everything else
// (the "xmin =", "item [1]:" labels of the long format, '!' comments) is decoration. Reading
// only the values handles the long and the short format with one parser, as Praat does.
std::vector<Token> tokenize(const std::string& s, std::string_view source) {
  std::vector<Token> out;
  std::size_t line = 1;
  std::size_t i = 0;
  while (i < s.size()) {
    const char c = s[i];
    if (c == '\n') {
      ++line;
      ++i;
    } else if (c == '"') {
      const std::size_t startLine = line;
      std::string text;
      ++i;
      bool closed = false;
      while (i < s.size()) {
        if (s[i] == '"') {
          if (i + 1 < s.size() && s[i + 1] == '"') {  // "" is an escaped quote
            text += '"';
            i += 2;
            continue;
          }
          ++i;
          closed = true;
          break;
        }
        if (s[i] == '\n') ++line;
        text += s[i++];
      }
      if (!closed) throw InputError(fail(source, startLine, "string is never closed (missing '\"')"));
      // Praat ends the line after a string (both formats): more text after it is a quote
      // inside a label that should have been doubled ("say ""hi"""), which would otherwise
      // pair the wrong quotes and be reported hundreds of lines later.
      std::size_t after = i;
      while (after < s.size() && (s[after] == ' ' || s[after] == '\t' || s[after] == '\r')) ++after;
      if (after < s.size() && s[after] != '\n' && s[after] != '!' && line == startLine) {
        throw InputError(fail(source, line, "text after the closing quote of \"" + text +
                                                "\": a '\"' inside a label must be written twice (\"\"); "
                                                "save the file from Praat, or double the quote"));
      }
      out.push_back({Token::String, std::move(text), 0.0, startLine});
    } else if (c == '!') {
      while (i < s.size() && s[i] != '\n') ++i;
    } else if (c == '[') {
      while (i < s.size() && s[i] != ']' && s[i] != '\n') ++i;
      if (i < s.size() && s[i] == ']') ++i;
    } else if (c == '<') {
      const std::size_t close = s.find('>', i);
      if (close == std::string::npos) throw InputError(fail(source, line, "'<' without '>'"));
      out.push_back({Token::Flag, s.substr(i + 1, close - i - 1), 0.0, line});
      i = close + 1;
    } else if (std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.') {
      const char* begin = s.c_str() + i;
      char* end = nullptr;
      const double v = std::strtod(begin, &end);
      if (end == begin) {
        ++i;
        continue;
      }
      if (!std::isfinite(v)) throw InputError(fail(source, line, "number is not finite"));
      out.push_back({Token::Number, std::string(begin, static_cast<std::size_t>(end - begin)), v, line});
      i += static_cast<std::size_t>(end - begin);
    } else if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      const std::size_t begin = i;
      while (i < s.size() && (std::isalnum(static_cast<unsigned char>(s[i])) || s[i] == '_')) ++i;
      // A word after '=' stands where a value belongs ("xmin = nan"): skipping it as decoration
      // would shift every later value by one and blame the next line.
      std::size_t before = begin;
      while (before > 0 && (s[before - 1] == ' ' || s[before - 1] == '\t' || s[before - 1] == '-')) --before;  // --undefined--
      if (before > 0 && s[before - 1] == '=') {
        const std::size_t lineStart = s.rfind('\n', before - 1) == std::string::npos ? 0 : s.rfind('\n', before - 1) + 1;
        const std::string key = core::trimmed(std::string_view(s).substr(lineStart, before - 1 - lineStart));
        throw InputError(fail(source, line, key + " = " + s.substr(begin, i - begin) +
                                                ": expected a number or a quoted string; give the value as "
                                                "Praat writes it (e.g. " + key + " = 0.5)"));
      }
    } else {
      ++i;
    }
  }
  return out;
}

class Reader {
 public:
  Reader(std::vector<Token> tokens, std::string_view source)
      : tokens_(std::move(tokens)), source_(source) {}

  std::string string(const char* what) {
    const Token& t = next(what);
    if (t.kind != Token::String) {
      throw InputError(fail(source_, t.line, std::string("expected ") + what + " (a quoted string), found '" + t.text + "'"));
    }
    return t.text;
  }
  double number(const char* what) {
    const Token& t = next(what);
    if (t.kind != Token::Number) {
      throw InputError(fail(source_, t.line, std::string("expected ") + what + " (a number), found \"" + t.text + "\""));
    }
    return t.value;
  }
  std::size_t count(const char* what) {
    const std::size_t l = line();
    const double v = number(what);
    if (v < 0 || v != std::floor(v) || v > 1e8) {
      throw InputError(fail(source_, l, std::string(what) + " must be a whole number >= 0, got " + std::to_string(v)));
    }
    return static_cast<std::size_t>(v);
  }
  std::optional<std::string> flag() {
    if (pos_ < tokens_.size() && tokens_[pos_].kind == Token::Flag) return tokens_[pos_++].text;
    return std::nullopt;
  }
  /// Values not yet read.
  std::size_t remaining() const { return tokens_.size() - pos_; }
  std::size_t line() const {
    if (pos_ < tokens_.size()) return tokens_[pos_].line;
    return tokens_.empty() ? 1 : tokens_.back().line;
  }

 private:
  const Token& next(const char* what) {
    if (pos_ >= tokens_.size()) {
      throw InputError(fail(source_, line(), std::string("file ends where ") + what +
                                                 " was expected (truncated?)"));
    }
    return tokens_[pos_++];
  }
  std::vector<Token> tokens_;
  std::size_t pos_ = 0;
  std::string_view source_;
};



bool isSilenceLabel(std::string_view text) {
  const std::string t = core::asciiLower(core::trimmed(text));
  return t.empty() || t == "sil" || t == "sp" || t == "<sil>" || t == "#";
}

std::optional<std::size_t> tierNamed(const TextGrid& grid, std::initializer_list<const char*> names) {
  for (std::size_t i = 0; i < grid.tiers.size(); ++i) {
    if (!grid.tiers[i].isIntervalTier) continue;
    const std::string n = core::asciiLower(core::trimmed(grid.tiers[i].name));
    for (const char* want : names) {
      if (n == want) return i;
    }
  }
  return std::nullopt;
}

}  // namespace

bool looksLikeTextGrid(std::string_view content) {
  std::string head;
  try {
    head = toUtf8(content.substr(0, std::min<std::size_t>(content.size(), 400)), "");
  } catch (const Error&) {
    return false;
  }
  return head.find("ooTextFile") != std::string::npos && head.find("TextGrid") != std::string::npos;
}

TextGrid parseTextGrid(std::string_view content, std::string_view sourceName) {
  const std::string text = toUtf8(content, sourceName);
  if (text.find("ooTextFile") == std::string::npos) {
    throw InputError(fail(sourceName, 1, "not a Praat text file (no File type = \"ooTextFile\" "
                                         "header); in Praat use Save as text file"));
  }
  Reader r(tokenize(text, sourceName), sourceName);
  const std::size_t headLine = r.line();
  const std::string fileType = r.string("the file type");
  if (fileType.rfind("ooTextFile", 0) != 0) {
    throw InputError(fail(sourceName, headLine, "not a Praat text file (file type \"" + fileType +
                                                    "\", expected \"ooTextFile\"); in Praat use "
                                                    "Save as text file"));
  }
  const std::size_t classLine = r.line();
  const std::string objectClass = r.string("the object class");
  if (objectClass.rfind("TextGrid", 0) != 0) {
    throw InputError(fail(sourceName, classLine, "object class is \"" + objectClass +
                                                     "\", expected \"TextGrid\""));
  }
  TextGrid grid;
  grid.xminSec = r.number("xmin");
  grid.xmaxSec = r.number("xmax");
  if (grid.xmaxSec < grid.xminSec) {
    throw InputError(fail(sourceName, r.line(), "xmax is before xmin"));
  }
  const auto exists = r.flag();
  if (exists && *exists == "absent") return grid;
  const std::size_t nTiers = r.count("the number of tiers");
  for (std::size_t t = 0; t < nTiers; ++t) {
    TextGridTier tier;
    const std::size_t tierLine = r.line();
    const std::string cls = r.string("the tier class");
    if (cls == "IntervalTier") {
      tier.isIntervalTier = true;
    } else if (cls == "TextTier") {
      tier.isIntervalTier = false;
    } else {
      throw InputError(fail(sourceName, tierLine, "tier " + std::to_string(t + 1) + " has class \"" +
                                                      cls + "\", expected IntervalTier or TextTier"));
    }
    tier.name = r.string("the tier name");
    tier.xminSec = r.number("the tier's xmin");
    tier.xmaxSec = r.number("the tier's xmax");
    const std::size_t n = r.count(tier.isIntervalTier ? "the number of intervals" : "the number of points");
    // The count is the file's word: reserve no more than its values can hold (an item is at
    // least two), so "size = 49999999" in a small file does not allocate gigabytes.
    tier.items.reserve(std::min(n, r.remaining() / 2));
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t itemLine = r.line();
      TextGridInterval item;
      if (tier.isIntervalTier) {
        item.xminSec = r.number("an interval's xmin");
        item.xmaxSec = r.number("an interval's xmax");
        item.text = r.string("an interval's text");
        if (item.xmaxSec < item.xminSec) {
          throw InputError(fail(sourceName, itemLine,
                                "tier \"" + tier.name + "\" interval " + std::to_string(k + 1) +
                                    " (\"" + item.text + "\") ends at " + std::to_string(item.xmaxSec) +
                                    " s, before its start " + std::to_string(item.xminSec) + " s"));
        }
        if (!tier.items.empty() && item.xminSec < tier.items.back().xmaxSec - kBoundaryToleranceSec) {
          throw InputError(fail(sourceName, itemLine,
                                "tier \"" + tier.name + "\" interval " + std::to_string(k + 1) +
                                    " (\"" + item.text + "\") starts at " + std::to_string(item.xminSec) +
                                    " s, before the previous interval ends (" +
                                    std::to_string(tier.items.back().xmaxSec) + " s)"));
        }
      } else {
        item.xminSec = item.xmaxSec = r.number("a point's time");
        item.text = r.string("a point's mark");
      }
      tier.items.push_back(std::move(item));
    }
    grid.tiers.push_back(std::move(tier));
  }
  return grid;
}

TextGrid readTextGrid(const std::filesystem::path& path) {
  return parseTextGrid(core::readTextFile(path), path.string());
}

std::size_t findWordTier(const TextGrid& grid, std::string_view sourceName) {
  if (auto i = tierNamed(grid, {"words", "word", "ort", "orthography"})) return *i;
  for (std::size_t i = 0; i < grid.tiers.size(); ++i) {
    if (grid.tiers[i].isIntervalTier) return i;
  }
  std::string names;
  for (const auto& t : grid.tiers) names += (names.empty() ? "" : ", ") + ("\"" + t.name + "\"");
  throw InputError("textgrid: " + std::string(sourceName) + ": no interval tier with words (tiers: " +
                   (names.empty() ? "none" : names) + "); add an IntervalTier named \"words\"");
}

core::TimingChart textGridToChart(const TextGrid& grid, std::string_view sourceName) {
  core::TimingChart chart;
  const std::size_t wordTier = findWordTier(grid, sourceName);
  for (const auto& item : grid.tiers[wordTier].items) {
    if (isSilenceLabel(item.text)) continue;
    core::TimedWord w;
    w.text = core::trimmed(item.text);
    w.startSec = item.xminSec;
    w.endSec = item.xmaxSec;
    w.source = core::TimingSource::Manual;
    w.confidence = 1.0;
    chart.words.push_back(std::move(w));
  }
  // An emotion tier (what formatTextGrid writes, or one typed in Praat): each labelled interval
  // gives its emotion to the words whose middle it covers.
  const auto emotionTier = tierNamed(grid, {"emotions", "emotion"});
  if (emotionTier && *emotionTier != wordTier) {
    for (const auto& item : grid.tiers[*emotionTier].items) {
      if (isSilenceLabel(item.text)) continue;
      const auto tag = core::parseEmotionTag(item.text);
      if (!tag) {
        throw InputError("textgrid: " + std::string(sourceName) + ": tier \"" + grid.tiers[*emotionTier].name +
                         "\" interval at " + core::fixedDecimals(item.xminSec, 3) + " s: '" + core::trimmed(item.text) +
                         "' is not an emotion (None, neutral, happy, sad, ... of core/data/emotions/, "
                         "optionally with an intensity: happy:0.5)");
      }
      for (auto& w : chart.words) {
        const double mid = 0.5 * (w.startSec + w.endSec);
        if (mid >= item.xminSec && mid <= item.xmaxSec) {
          w.emotion = tag->emotion;
          w.emotionIntensity = tag->intensity;
        }
      }
    }
  }
  const auto phoneTier = tierNamed(grid, {"phones", "phone", "phonemes", "segments"});
  if (phoneTier && *phoneTier != wordTier) {
    for (const auto& item : grid.tiers[*phoneTier].items) {
      if (isSilenceLabel(item.text)) continue;
      core::TimedPhone p;
      p.phone = core::trimmed(item.text);
      p.startSec = item.xminSec;
      p.endSec = item.xmaxSec;
      const double mid = 0.5 * (p.startSec + p.endSec);
      for (std::size_t w = 0; w < chart.words.size(); ++w) {
        if (mid >= chart.words[w].startSec && mid <= chart.words[w].endSec) {
          p.wordIndex = static_cast<int>(w);
          break;
        }
      }
      chart.phones.push_back(std::move(p));
    }
  }
  return chart;
}

}  // namespace speaku2::formats
