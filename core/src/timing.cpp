#include "speaku2/core/timing.hpp"

#include <cmath>
#include <iterator>
#include <sstream>

#include "speaku2/core/expressions.hpp"
#include "speaku2/core/text.hpp"
#include "text_lines.hpp"

namespace speaku2::core {

const std::vector<std::string>& knownEmotions() {
  // "None" is the thesis interface's default; the others come from the emotion files, so adding
  // an emotion is adding a file.
  static const std::vector<std::string> kEmotions = [] {
    std::vector<std::string> out = {"", "none"};
    for (const auto& e : builtinEmotions()) {
      out.push_back(e.name);
      out.insert(out.end(), e.aliases.begin(), e.aliases.end());
    }
    return out;
  }();
  return kEmotions;
}

int secondsToFrame(double seconds, double fps) {
  // A half frame stays a half frame however it came: a thesis chart's 14.5 read as 14.5 / 25 s
  // multiplies back to 14.4999..., and times are kept to the microsecond (half of one is
  // 0.5e-6 * fps frames off). Within that of a half, round it away from zero as the half it is.
  const double x = seconds * fps;
  const double below = std::floor(x);
  if (std::abs(x - below - 0.5) <= 0.5e-6 * fps + 1e-9) {
    return static_cast<int>(x >= 0 ? below + 1 : below);
  }
  return static_cast<int>(std::lround(x));
}

double frameToSeconds(double frame, double fps) { return frame / fps; }

std::optional<WordOverlap> firstOverlap(const std::vector<TimedWord>& words, double toleranceSec) {
  std::size_t latestEnd = 0;  // the word before i that ends last
  for (std::size_t i = 1; i < words.size(); ++i) {
    if (words[i - 1].endSec > words[latestEnd].endSec) latestEnd = i - 1;
    if (words[i].startSec < words[latestEnd].endSec - toleranceSec) return WordOverlap{latestEnd, i};
  }
  return std::nullopt;
}

std::string describeWord(const TimedWord& word, std::optional<double> fps) {
  if (!fps) return "'" + word.text + "' (" + fixedDecimals(word.startSec, 3) + "-" + fixedDecimals(word.endSec, 3) + " s)";
  // Frames as the chart gives them: whole, or fractional to a thousandth.
  auto frame = [&](double sec) {
    std::ostringstream ss;
    ss << std::round(sec * *fps * 1000.0) / 1000.0;
    return ss.str();
  };
  return "'" + word.text + "' (frames " + frame(word.startSec) + "-" + frame(word.endSec) + ")";
}

std::string describeOverlap(const TimedWord& earlier, const TimedWord& later, std::optional<double> fps) {
  return describeWord(earlier, fps) + " and " + describeWord(later, fps) + " overlap";
}

}  // namespace speaku2::core

namespace speaku2::core {

namespace {
constexpr std::string_view kSourceNames[] = {"manual", "energy", "acoustic", "fallback", "locked"};
}  // namespace

std::string_view toString(TimingSource source) {
  return kSourceNames[static_cast<std::size_t>(source)];
}

std::optional<TimingSource> timingSourceFromString(std::string_view name) {
  for (std::size_t i = 0; i < std::size(kSourceNames); ++i) {
    if (kSourceNames[i] == name) return static_cast<TimingSource>(i);
  }
  return std::nullopt;
}

std::optional<std::string> canonicalEmotion(std::string_view tag) {
  std::string lower;
  for (const char c : tag) {
    lower += (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
  }
  for (const auto& e : knownEmotions()) {
    if (e == lower) return lower == "none" ? std::string() : lower;
  }
  return std::nullopt;
}

void roundTimesToMicrosecond(TimingChart& chart) {
  for (auto& w : chart.words) {
    w.startSec = detail::roundToMicrosecond(w.startSec);
    w.endSec = detail::roundToMicrosecond(w.endSec);
  }
  for (auto& p : chart.phones) {
    p.startSec = detail::roundToMicrosecond(p.startSec);
    p.endSec = detail::roundToMicrosecond(p.endSec);
  }
}

}  // namespace speaku2::core
