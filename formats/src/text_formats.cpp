#include "speaku2/formats/text_formats.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "speaku2/core/expressions.hpp"
#include "speaku2/formats/phones.hpp"

namespace speaku2::formats {
namespace {

struct Interval {
  double start;
  double end;
  std::string text;
};

std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    out += c;
    if (c == '"') out += '"';  // Praat doubles quotes inside strings
  }
  return out + "\"";
}

// Tiles [0, xmax] with the labelled spans (sorted, overlaps clipped) and empty gaps.
constexpr double kTouchSec = 0.5e-6;

std::vector<Interval> tile(std::vector<Interval> spans, double xmax) {
  std::stable_sort(spans.begin(), spans.end(),
                   [](const Interval& a, const Interval& b) { return a.start < b.start; });
  std::vector<Interval> out;
  double cursor = 0.0;
  for (auto& s : spans) {
    s.start = std::max(s.start, cursor);
    s.end = std::min(s.end, xmax);
    if (s.end <= s.start) {
      if (!out.empty() && !out.back().text.empty()) out.back().text += " " + s.text;
      continue;
    }
    // Times are written to the microsecond: a gap smaller than that (two spans that touch up to
    // floating-point rounding) would be an interval of zero width in the file.
    if (s.start > cursor + kTouchSec) {
      out.push_back({cursor, s.start, ""});
    } else {
      s.start = cursor;
    }
    out.push_back(s);
    cursor = s.end;
  }
  if (cursor < xmax || out.empty()) out.push_back({cursor, std::max(xmax, cursor + 1e-3), ""});
  return out;
}

void writeTier(std::ostringstream& os, int index, const std::string& name,
               const std::vector<Interval>& intervals, double xmax) {
  os << "    item [" << index << "]:\n"
     << "        class = \"IntervalTier\" \n"
     << "        name = " << quoted(name) << " \n"
     << "        xmin = 0 \n"
     << "        xmax = " << formatSeconds(xmax) << " \n"
     << "        intervals: size = " << intervals.size() << " \n";
  for (size_t i = 0; i < intervals.size(); ++i) {
    os << "        intervals [" << i + 1 << "]:\n"
       << "            xmin = " << formatSeconds(intervals[i].start) << " \n"
       << "            xmax = " << formatSeconds(intervals[i].end) << " \n"
       << "            text = " << quoted(intervals[i].text) << " \n";
  }
}

}  // namespace

std::string formatSeconds(double seconds) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6f", seconds);
  std::string s = buf;
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

std::string formatTextGrid(const ExportContext& context) {
  std::vector<Interval> words;
  for (const auto& w : context.chart.words) words.push_back({w.startSec, w.endSec, w.text});
  std::vector<Interval> phones;
  for (const auto& p : exportPhones(context)) phones.push_back({p.startSec, p.endSec, p.phone});
  double xmax = exportDurationSec(context);
  if (xmax <= 0.0) xmax = 1e-3;  // Praat needs xmax > xmin even for an empty chart
  // The emotion tier (docs/emotions.md): one interval per word with an emotion ("happy",
  // "sad:0.5"), written only when a word has one, so charts without emotions are unchanged.
  std::vector<Interval> emotions;
  for (const auto& w : context.chart.words) {
    if (w.emotion.empty() && !w.emotionIntensity) continue;
    emotions.push_back({w.startSec, w.endSec, core::formatEmotionTag(w.emotion, w.emotionIntensity, false)});
  }
  const auto wordTier = tile(std::move(words), xmax);
  xmax = std::max(xmax, wordTier.back().end);
  std::ostringstream os;
  os << "File type = \"ooTextFile\"\n"
     << "Object class = \"TextGrid\"\n\n"
     << "xmin = 0 \n"
     << "xmax = " << formatSeconds(xmax) << " \n"
     << "tiers? <exists> \n"
     << "size = " << (1 + (phones.empty() ? 0 : 1) + (emotions.empty() ? 0 : 1)) << " \n"
     << "item []: \n";
  writeTier(os, 1, "words", wordTier, xmax);
  if (!phones.empty()) writeTier(os, 2, "phones", tile(std::move(phones), xmax), xmax);
  if (!emotions.empty()) writeTier(os, phones.empty() ? 2 : 3, "emotions", tile(std::move(emotions), xmax), xmax);
  return os.str();
}

std::string formatAudacityLabels(const core::TimingChart& chart) {
  std::string out;
  char buf[64];
  for (const auto& w : chart.words) {
    std::snprintf(buf, sizeof buf, "%.6f\t%.6f\t", w.startSec, w.endSec);
    out += buf + w.text + "\n";
  }
  return out;
}

}  // namespace speaku2::formats
