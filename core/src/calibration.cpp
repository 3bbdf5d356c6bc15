#include "speaku2/core/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/text.hpp"

namespace speaku2::core {
namespace {

constexpr std::array<BoundaryKind, kBoundaryKinds> kKinds = {
    BoundaryKind::Inner, BoundaryKind::StartAfterPause, BoundaryKind::EndBeforePause};

/// No labelling convention differs from another by this much: a larger offset was measured
/// against labels of other recordings (or in other units).
constexpr double kMaxOffsetSec = 0.2;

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
    if (e.size() >= kMinCalibrationBoundaries) c.offsetSec[std::size_t(kind)] = median(e);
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
  os << "kind\toffset_ms\tboundaries\n";
  for (const auto kind : kKinds) {
    os << toString(kind) << "\t" << fixedDecimals(1000.0 * c.offset(kind), 2) << "\t"
       << c.boundaries[std::size_t(kind)] << "\n";
  }
  return os.str();
}

Calibration parseCalibration(std::string_view text, std::string_view sourceName) {
  const std::string where = "calibration: " + std::string(sourceName) + ": ";
  Calibration c;
  std::array<bool, kBoundaryKinds> seen{};
  bool columns = false;
  std::istringstream in{std::string(text)};
  std::string line;
  int lineNo = 0;
  while (std::getline(in, line)) {
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f;
    std::istringstream row(line);
    for (std::string cell; std::getline(row, cell, '\t');) f.push_back(cell);
    const std::string at = where + "line " + std::to_string(lineNo) + ": ";
    if (f[0] == "aligner") {
      if (f.size() != 2 || f[1].empty()) throw InputError(at + "expected aligner<TAB>NAME");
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
    if (!columns) throw InputError(at + "a kind before the column line kind<TAB>offset_ms<TAB>boundaries");
    if (f.size() != 3) throw InputError(at + "expected " + f[0] + "<TAB>OFFSET_MS<TAB>BOUNDARIES");
    double ms = 0.0;
    long long count = 0;
    try {
      std::size_t used = 0;
      ms = std::stod(f[1], &used);
      if (used != f[1].size()) throw std::invalid_argument("trailing text");
      count = std::stoll(f[2], &used);
      if (used != f[2].size() || count < 0) throw std::invalid_argument("not a count");
    } catch (const std::exception&) {
      throw InputError(at + "offset '" + f[1] + "' or boundary count '" + f[2] + "' is not a number");
    }
    if (!std::isfinite(ms) || std::abs(ms) > 1000.0 * kMaxOffsetSec) {
      throw InputError(at + f[0] + " offset " + f[1] + " ms is beyond ±" +
                       fixedDecimals(1000.0 * kMaxOffsetSec, 0) +
                       " ms: no labelling convention differs by that much; calibrate again on "
                       "labels of the same recordings (speaku2 calibrate)");
    }
    const auto k = std::size_t(*kind);
    if (seen[k]) throw InputError(at + f[0] + " is given twice");
    seen[k] = true;
    c.offsetSec[k] = ms / 1000.0;
    c.boundaries[k] = std::size_t(count);
  }
  if (c.aligner.empty()) throw InputError(where + "no aligner line (aligner<TAB>NAME); make it with speaku2 calibrate");
  for (const auto kind : kKinds) {
    if (!seen[std::size_t(kind)]) {
      throw InputError(where + "no " + std::string(toString(kind)) + " line; make the file with speaku2 calibrate");
    }
  }
  return c;
}

Calibration loadCalibration(const std::string& path) {
  return parseCalibration(readTextFile(path), path);
}

void applyCalibration(TimingChart& chart, const Calibration& c, double audioSec) {
  auto aligned = [](const TimedWord& w) {
    return w.source == TimingSource::Acoustic || w.source == TimingSource::Energy;
  };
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
  std::optional<std::size_t> previous;  // the last word with a length
  for (std::size_t w = 0; w < n; ++w) {
    auto& word = chart.words[w];
    if (!(word.endSec > word.startSec)) continue;
    const bool mine = aligned(word);
    const BoundaryKind startKind = boundaryKind(chart, w, true);
    if (startKind == BoundaryKind::Inner && previous) {
      // The previous word's end point is this start: both words must be the aligner's.
      const bool both = mine && aligned(chart.words[*previous]);
      points.back().shiftSec = both ? -c.offset(BoundaryKind::Inner) : 0.0;
      pointMovable.back() = both;
    } else {
      addPoint(word.startSec, -c.offset(startKind), mine);
    }
    // The word's own times and its phones', grouped where they coincide: the first group is
    // its start (the point above), the last its end, the others phone boundaries inside it.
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
        addPoint(t, -c.offset(isEnd ? endKind : BoundaryKind::Inner), mine);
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
