#include "speaku2/core/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <optional>
#include <sstream>

#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/text.hpp"
#include "text_lines.hpp"

namespace speaku2::core {
namespace {
/// The most boundaries a calibration line may count (a billion: some 300,000 hours of speech).
constexpr double kMaxCalibrationBoundaries = 1e9;
}  // namespace

namespace {

constexpr std::array<BoundaryKind, kBoundaryKinds> kKinds = {
    BoundaryKind::Inner, BoundaryKind::StartAfterPause, BoundaryKind::EndBeforePause};

/// No labelling convention differs from another by this much: a larger offset was measured
/// against labels of other recordings (or in other units).

/// A calibrated boundary moves at most this fraction of the way to either neighbouring
/// boundary (as aligned), so every phone, word and pause keeps at least half its length and
/// no two boundaries can cross, whatever the neighbours do.
constexpr double kMaxMoveFraction = 0.25;

/// The nearest word after (step +1) or before (step -1) `w` that has a length.
std::optional<std::size_t> spokenNeighbour(const TimingChart& chart, std::size_t w, int step) {
  for (std::ptrdiff_t k = std::ptrdiff_t(w) + step; k >= 0 && k < std::ptrdiff_t(chart.words.size()); k += step) {
    const auto& n = chart.words[std::size_t(k)];
    if (n.endSec > n.startSec) return std::size_t(k);
  }
  return std::nullopt;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : (v[m - 1] + v[m]) / 2;
}

/// phone_classes.tsv: ARPAbet phone -> class, and the class names in file order.
struct PhoneClasses {
  std::map<std::string, std::string, std::less<>> ofPhone;
  std::vector<std::string> names;
};

const PhoneClasses& phoneClasses() {
  static const PhoneClasses table = [] {
    constexpr std::string_view kFile = "calibration/phone_classes.tsv";
    const auto text = embeddedData(kFile);
    if (!text) throw Error("calibration: " + std::string(kFile) + " is not embedded in this build");
    PhoneClasses t;
    for (const auto& line : detail::splitLines(*text)) {
      if (line.text.empty() || line.text[0] == '#') continue;
      const auto f = detail::splitFields(line.text, '\t');
      if (f.size() < 2) continue;
      const std::string name(detail::trim(f[0]));
      t.names.push_back(name);
      std::istringstream phones{std::string(f[1])};
      for (std::string ph; phones >> ph;) t.ofPhone[ph] = name;
    }
    return t;
  }();
  return table;
}

/// A class name a calibration file may use for `kind`: a class, or for inner LEFT-RIGHT.
bool knownClass(BoundaryKind kind, const std::string& name) {
  const auto& names = phoneClasses().names;
  const auto isClass = [&](std::string_view n) { return std::find(names.begin(), names.end(), n) != names.end(); };
  if (kind != BoundaryKind::Inner) return isClass(name);
  const auto dash = name.find('-');
  return dash != std::string::npos && isClass(std::string_view(name).substr(0, dash)) &&
         isClass(std::string_view(name).substr(dash + 1));
}

/// "LEFT-RIGHT", or "" when either side has no class.
std::string pairClass(const std::string& left, const std::string& right) {
  return left.empty() || right.empty() ? std::string() : left + "-" + right;
}

/// Per word, the classes of its first and last phones ("" without phones).
std::vector<std::pair<std::string, std::string>> edgeClasses(const TimingChart& chart) {
  std::vector<std::pair<std::string, std::string>> out(chart.words.size());
  std::vector<std::pair<double, double>> at(chart.words.size(), {0.0, 0.0});
  std::vector<bool> seen(chart.words.size(), false);
  for (const auto& p : chart.phones) {
    if (p.wordIndex < 0 || std::size_t(p.wordIndex) >= chart.words.size()) continue;
    const auto w = std::size_t(p.wordIndex);
    if (!seen[w] || p.startSec < at[w].first) {
      out[w].first = phoneClass(p.phone);
      at[w].first = p.startSec;
    }
    if (!seen[w] || p.endSec >= at[w].second) {
      out[w].second = phoneClass(p.phone);
      at[w].second = p.endSec;
    }
    seen[w] = true;
  }
  return out;
}

/// One boundary of the chart as aligned: its time, how far calibration wants it moved, and
/// the chart times that sit on it (word starts/ends, phone starts/ends).
struct Point {
  double timeSec = 0.0;
  double shiftSec = 0.0;
  std::vector<double*> times;
};

}  // namespace

std::string_view toString(BoundaryKind kind) {
  switch (kind) {
    case BoundaryKind::Inner: return "inner";
    case BoundaryKind::StartAfterPause: return "start_after_pause";
    case BoundaryKind::EndBeforePause: return "end_before_pause";
  }
  return "inner";
}

BoundaryKind boundaryKind(const TimingChart& chart, std::size_t w, bool start) {
  const auto& word = chart.words.at(w);
  const auto n = spokenNeighbour(chart, w, start ? -1 : +1);
  if (!n) return start ? BoundaryKind::StartAfterPause : BoundaryKind::EndBeforePause;
  const auto& other = chart.words[*n];
  const double gap = start ? word.startSec - other.endSec : other.startSec - word.endSec;
  if (gap < kTouchingSec) return BoundaryKind::Inner;
  return start ? BoundaryKind::StartAfterPause : BoundaryKind::EndBeforePause;
}

double Calibration::offset(BoundaryKind k, const std::string& phoneClass) const {
  const auto& m = classes[std::size_t(k)];
  const auto it = phoneClass.empty() ? m.end() : m.find(phoneClass);
  return it != m.end() ? it->second.offsetSec : offset(k);
}

const std::string& phoneClass(std::string_view arpabet) {
  static const std::string kNone;
  const auto& t = phoneClasses().ofPhone;
  const auto it = t.find(arpabet);
  return it != t.end() ? it->second : kNone;
}

std::string boundaryClass(const TimingChart& chart, std::size_t w, bool start) {
  const auto kind = boundaryKind(chart, w, start);
  const auto edges = edgeClasses(chart);
  if (kind != BoundaryKind::Inner) return start ? edges[w].first : edges[w].second;
  const auto n = *spokenNeighbour(chart, w, start ? -1 : +1);
  return start ? pairClass(edges[n].second, edges[w].first) : pairClass(edges[w].second, edges[n].first);
}

Calibration calibrate(const std::vector<BoundaryError>& errors, std::string aligner) {
  if (errors.empty()) {
    throw InvalidArgument("calibration: no aligned boundary matched a label; nothing to calibrate");
  }
  Calibration c;
  c.aligner = std::move(aligner);
  for (const auto kind : kKinds) {
    std::vector<double> e;
    for (const auto& b : errors) {
      if (b.kind == kind) e.push_back(b.errorSec);
    }
    c.boundaries[std::size_t(kind)] = e.size();
    if (e.size() < kMinCalibrationBoundaries) continue;
    const double kindOffset = median(e);
    c.offsetSec[std::size_t(kind)] = kindOffset;
    std::map<std::string, std::vector<double>> byClass;
    for (const auto& b : errors) {
      if (b.kind == kind && !b.phoneClass.empty()) byClass[b.phoneClass].push_back(b.errorSec);
    }
    for (const auto& [name, v] : byClass) {
      if (v.size() < kMinClassBoundaries) continue;
      const double n = double(v.size());
      c.classes[std::size_t(kind)][name] = {kindOffset + (median(v) - kindOffset) * n / (n + kClassShrinkBoundaries),
                                            v.size()};
    }
  }
  return c;
}

std::string formatCalibration(const Calibration& c, std::string_view comment) {
  std::ostringstream os;
  os << "# speaku2 calibration: median offset of the aligner's word boundaries against labels\n"
        "# (aligned - label, ms); --calibration FILE takes them out of later alignments\n";
  std::istringstream lines{std::string(comment)};
  for (std::string line; std::getline(lines, line);) os << "# " << line << "\n";
  os << "aligner\t" << c.aligner << "\n";
  os << "kind\tclass\toffset_ms\tboundaries\n";
  for (const auto kind : kKinds) {
    os << toString(kind) << "\tall\t" << fixedDecimals(1000.0 * c.offset(kind), 2) << "\t"
       << c.boundaries[std::size_t(kind)] << "\n";
  }
  for (const auto kind : kKinds) {
    for (const auto& [name, co] : c.classes[std::size_t(kind)]) {
      os << toString(kind) << "\t" << name << "\t" << fixedDecimals(1000.0 * co.offsetSec, 2) << "\t"
         << co.boundaries << "\n";
    }
  }
  return os.str();
}

Calibration parseCalibration(std::string_view text, std::string_view sourceName) {
  const std::string where = "calibration: " + std::string(sourceName) + ": ";
  Calibration c;
  std::array<bool, kBoundaryKinds> seen{};
  bool columns = false;
  for (const auto& line : detail::splitLines(text)) {
    if (line.text.empty() || line.text[0] == '#') continue;
    std::vector<std::string> f;
    for (const auto cell : detail::splitFields(line.text, '\t')) f.emplace_back(cell);
    const std::string at = where + "line " + std::to_string(line.number) + ": ";
    if (f[0] == "aligner") {
      if (f.size() != 2 || f[1].empty()) throw InputError(at + "expected aligner<TAB>NAME");
      if (!c.aligner.empty()) {
        throw InputError(at + "a second aligner line (" + f[1] + " after " + c.aligner +
                         "): a calibration is measured for one aligner; make it with speaku2 calibrate");
      }
      c.aligner = f[1];
      continue;
    }
    if (f[0] == "kind") {
      columns = true;
      continue;
    }
    const auto kind = std::find_if(kKinds.begin(), kKinds.end(), [&](BoundaryKind k) { return toString(k) == f[0]; });
    if (kind == kKinds.end()) {
      throw InputError(at + "unknown line '" + f[0] +
                       "'; expected aligner, kind (the column line), inner, start_after_pause or "
                       "end_before_pause");
    }
    if (!columns) {
      throw InputError(at + "a kind before the column line kind<TAB>class<TAB>offset_ms<TAB>boundaries");
    }
    if (f.size() != 4) throw InputError(at + "expected " + f[0] + "<TAB>CLASS<TAB>OFFSET_MS<TAB>BOUNDARIES");
    const auto msValue = detail::parseNumber(f[2]);
    const auto countValue = detail::parseNumber(f[3]);
    if (!msValue || !countValue || *countValue < 0 || *countValue != std::floor(*countValue)) {
      throw InputError(at + "offset '" + f[2] + "' or boundary count '" + f[3] + "' is not a number");
    }
    // Found by fuzzing (fuzz_calibration): a count of 1e94 was cast to size_t, undefined.
    if (*countValue > kMaxCalibrationBoundaries) {
      throw InputError(at + "boundary count " + f[3] + " is more than the " +
                       fixedDecimals(kMaxCalibrationBoundaries, 0) +
                       " any calibration measures; the file is damaged: calibrate again (speaku2 calibrate)");
    }
    const double ms = *msValue;
    const auto count = static_cast<std::size_t>(*countValue);
    if (std::abs(ms) > 1000.0 * kMaxCalibrationOffsetSec) {
      throw InputError(at + f[0] + " " + f[1] + " offset " + f[2] + " ms is beyond ±" +
                       fixedDecimals(1000.0 * kMaxCalibrationOffsetSec, 0) +
                       " ms: no labelling convention differs by that much; calibrate again on "
                       "labels of the same recordings (speaku2 calibrate)");
    }
    const auto k = std::size_t(*kind);
    if (f[1] == "all") {
      if (seen[k]) throw InputError(at + f[0] + " all is given twice");
      seen[k] = true;
      c.offsetSec[k] = ms / 1000.0;
      c.boundaries[k] = count;
      continue;
    }
    if (!knownClass(*kind, f[1])) {
      throw InputError(at + "unknown class '" + f[1] + "' for " + f[0] + "; expected all or " +
                       (*kind == BoundaryKind::Inner ? "LEFT-RIGHT of " : "one of ") +
                       joined(phoneClasses().names, ", "));
    }
    if (!c.classes[k].emplace(f[1], ClassOffset{ms / 1000.0, count}).second) {
      throw InputError(at + f[0] + " " + f[1] + " is given twice");
    }
  }
  if (c.aligner.empty()) throw InputError(where + "no aligner line (aligner<TAB>NAME); make it with speaku2 calibrate");
  for (const auto kind : kKinds) {
    if (!seen[std::size_t(kind)]) {
      throw InputError(where + "no " + std::string(toString(kind)) +
                       " all line; make the file with speaku2 calibrate");
    }
  }
  return c;
}

Calibration loadCalibration(const std::string& path) {
  return parseCalibration(readTextFile(path), path);
}

bool calibrationMoves(const TimedWord& w) {
  return w.source == TimingSource::Acoustic || w.source == TimingSource::Energy;
}

void applyCalibration(TimingChart& chart, const Calibration& c, double audioSec) {
  const std::size_t n = chart.words.size();
  std::vector<std::vector<TimedPhone*>> phonesOf(n);
  for (auto& p : chart.phones) {
    if (p.wordIndex >= 0 && std::size_t(p.wordIndex) < n) phonesOf[std::size_t(p.wordIndex)].push_back(&p);
  }
  for (auto& ps : phonesOf) {
    std::sort(ps.begin(), ps.end(), [](const TimedPhone* a, const TimedPhone* b) { return a->startSec < b->startSec; });
  }
  // The boundaries in time order; a word's start shares the point of the previous word's end
  // when the two touch.
  std::vector<Point> points;
  std::vector<bool> pointMovable;
  auto addPoint = [&](double t, double shift, bool canMove) {
    points.push_back({t, canMove ? shift : 0.0, {}});
    pointMovable.push_back(canMove);
  };
  const auto edges = edgeClasses(chart);
  std::optional<std::size_t> previous;  // the last word with a length
  for (std::size_t w = 0; w < n; ++w) {
    auto& word = chart.words[w];
    if (!(word.endSec > word.startSec)) continue;
    const bool mine = calibrationMoves(word);
    const BoundaryKind startKind = boundaryKind(chart, w, true);
    if (startKind == BoundaryKind::Inner && previous) {
      // The previous word's end point is this start: both words must be the aligner's.
      const bool both = mine && calibrationMoves(chart.words[*previous]);
      const std::string cls = pairClass(edges[*previous].second, edges[w].first);
      points.back().shiftSec = both ? -c.offset(BoundaryKind::Inner, cls) : 0.0;
      pointMovable.back() = both;
    } else {
      addPoint(word.startSec, -c.offset(startKind, edges[w].first), mine);
    }
    // The word's own times and its phones', grouped where they coincide: the first group is
    // its start (the point above), the last its end, the others phone transitions inside it.
    // Those move by the inner offset without class refinements, which are measured on word
    // boundaries: with them, viseme agreement was 0.2-0.4 points lower on lj_ and synth
    // (2-fold, docs/dev/acoustic-aligner-experiments.md, Calibration to a set's convention).
    std::vector<std::pair<double, double*>> times{{word.startSec, &word.startSec}, {word.endSec, &word.endSec}};
    for (TimedPhone* p : phonesOf[w]) {
      times.emplace_back(p->startSec, &p->startSec);
      times.emplace_back(p->endSec, &p->endSec);
    }
    std::stable_sort(times.begin(), times.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    const double endSec = word.endSec;
    const BoundaryKind endKind = boundaryKind(chart, w, false);
    double groupSec = word.startSec;
    for (const auto& [t, where] : times) {
      if (t - groupSec >= kTouchingSec) {
        const bool isEnd = endSec - t < kTouchingSec;
        // An inner end's shift is set again with the next word's start, which shares the point.
        addPoint(t, isEnd ? -c.offset(endKind, edges[w].second) : -c.offset(BoundaryKind::Inner), mine);
        groupSec = t;
      }
      points.back().times.push_back(where);
    }
    previous = w;
  }
  // Each point moves at most a quarter of the way to its neighbours as aligned (the recording's
  // start and end bound the first and last).
  std::vector<double> moved(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double t = points[i].timeSec;
    const double before = i > 0 ? points[i - 1].timeSec : std::min(0.0, t);
    const double after = i + 1 < points.size() ? points[i + 1].timeSec : std::max(audioSec, t);
    const double shift = std::clamp(points[i].shiftSec, -kMaxMoveFraction * (t - before),
                                    kMaxMoveFraction * (after - t));
    moved[i] = pointMovable[i] ? t + shift : t;
  }
  // Zero-length words follow the point they sit on.
  for (auto& word : chart.words) {
    if (word.endSec > word.startSec) continue;
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (std::abs(points[i].timeSec - word.startSec) < kTouchingSec) {
        word.startSec = word.endSec = moved[i];
        break;
      }
    }
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (double* t : points[i].times) *t = moved[i];
  }
}

}  // namespace speaku2::core
