#include "snapping.hpp"

#include <algorithm>
#include <vector>

#include "speaku2/core/error.hpp"

namespace speaku2::align::detail {
namespace {
/// Typical stop closure before the burst, seconds (voiceless stops ~50-70 ms in read speech;
/// Crystal & House 1988).
constexpr double kStopClosureSec = 0.05;
/// Where the burst is looked for: from the placed start to this far after it, seconds.
constexpr double kBurstSearchSec = 0.06;
/// Word edges next to a pause move outwards while the energy stays above
/// floor + kTailRangeFraction x (level - floor): decays and soft onsets below the segmenter's
/// thresholds still belong to the word. At most kMaxTailSec after an end, kMaxLeadSec before a
/// start; kMinGapSec is kept free between words. Dev/synth sweep of the fraction (mean ms
/// lj_ / synth / praatio_): none 37.7/25.8/18.1, 0.1 32.6/28.9/25.5, 0.2 34.3/26.7/25.3,
/// 0.3 35.7/25.6/19.9, 0.45 36.7/-/18.1. 0.3 is the one that helps both lj_ and synth.
constexpr double kTailRangeFraction = 0.3;
constexpr double kMaxTailSec = 0.15;
constexpr double kMaxLeadSec = 0.08;
constexpr double kMinGapSec = 0.02;
}  // namespace

namespace {
/// Indices of each word's phones in chart.phones: lets a boundary move touch only that word's
/// phones (linear in words + phones on an hour of dialogue, not words x phones).
std::vector<std::vector<std::size_t>> phonesByWord(const core::TimingChart& chart) {
  std::vector<std::vector<std::size_t>> by(chart.words.size());
  for (std::size_t i = 0; i < chart.phones.size(); ++i) {
    const int w = chart.phones[i].wordIndex;
    if (w >= 0 && std::size_t(w) < by.size()) by[std::size_t(w)].push_back(i);
  }
  return by;
}

void extendIntoTails(core::TimingChart& chart, const audio::Features& f,
                     const std::vector<std::vector<std::size_t>>& phonesOf) {
  // Floor and speech level of this stretch: the 10th and 95th percentiles of frame energy.
  std::vector<float> e(f.energyDb);
  auto pct = [&](double q) {
    const auto k = std::size_t(q * double(e.size() - 1));
    std::nth_element(e.begin(), e.begin() + std::ptrdiff_t(k), e.end());
    return double(e[k]);
  };
  const double floorDb = pct(0.10);
  const double levelDb = pct(0.95);
  const double thr = floorDb + kTailRangeFraction * (levelDb - floorDb);
  const double rangeStart = f.startSec;
  const double rangeEnd = f.timeSec(f.size() - 1) + f.hopSec / 2;
  for (std::size_t w = 0; w < chart.words.size(); ++w) {
    auto& word = chart.words[w];
    const double nextStart = w + 1 < chart.words.size() ? chart.words[w + 1].startSec : rangeEnd;
    if (nextStart - word.endSec > kMinGapSec) {
      // Decay after a word before a pause: extend the end while the energy stays above thr.
      double end = word.endSec;
      const double limit = std::min(nextStart - kMinGapSec, word.endSec + kMaxTailSec);
      for (std::size_t t = f.frameAt(word.endSec); t < f.size() && f.timeSec(t) < limit; ++t) {
        if (f.energyDb[t] < thr) break;
        end = std::min(limit, f.timeSec(t) + f.hopSec / 2);
      }
      for (const std::size_t i : phonesOf[w]) {
        if (chart.phones[i].endSec == word.endSec) chart.phones[i].endSec = end;
      }
      word.endSec = end;
    }
    const double prevEnd = w > 0 ? chart.words[w - 1].endSec : rangeStart;
    if (word.startSec - prevEnd > kMinGapSec) {
      double start = word.startSec;
      const double limit = std::max(prevEnd + kMinGapSec, word.startSec - kMaxLeadSec);
      for (std::size_t t = f.frameAt(word.startSec); t > 0 && f.timeSec(t) > limit; --t) {
        if (f.energyDb[t] < thr) break;
        start = std::max(limit, f.timeSec(t) - f.hopSec / 2);
      }
      for (const std::size_t i : phonesOf[w]) {
        if (chart.phones[i].startSec == word.startSec) chart.phones[i].startSec = start;
      }
      word.startSec = start;
    }
  }
}

}  // namespace

void refineBoundaries(core::TimingChart& chart, const std::vector<bool>& startsWithStop,
                      const audio::Features& f, const FluxOfFrames& fluxOf) {
  if (f.size() == 0) return;
  const auto phonesOf = phonesByWord(chart);
  extendIntoTails(chart, f, phonesOf);
  // The words whose start looks for a burst, and the frames searched: a word's move changes
  // only its own start, so they are all known before the first move.
  struct Search {
    std::size_t word, a, b;
  };
  std::vector<Search> searches;
  for (std::size_t w = 0; w < chart.words.size(); ++w) {
    if (!startsWithStop[w]) continue;
    const auto& word = chart.words[w];
    const double prevEnd = w > 0 ? chart.words[w - 1].endSec : f.startSec;
    if (word.startSec - prevEnd < 0.02) continue;  // no pause before: closure already inside
    searches.push_back({w, f.frameAt(word.startSec),
                        f.frameAt(std::min(word.endSec, word.startSec + kBurstSearchSec))});
  }
  // The flux of the searched frames, in the order of `searches`.
  std::vector<float> flux;
  if (f.flux.empty()) {
    std::vector<std::size_t> frames;
    for (const auto& s : searches) {
      for (std::size_t t = s.a; t <= s.b; ++t) frames.push_back(t);
    }
    if (!fluxOf) throw InvalidArgument("align: refineBoundaries needs the flux (features without it, no fluxOf)");
    flux = fluxOf(frames);
  } else {
    for (const auto& s : searches) {
      for (std::size_t t = s.a; t <= s.b; ++t) flux.push_back(f.flux[t]);
    }
  }
  std::size_t base = 0;  // flux[base] is the flux of frame s.a
  for (const auto& s : searches) {
    auto& word = chart.words[s.word];
    const double prevEnd = s.word > 0 ? chart.words[s.word - 1].endSec : f.startSec;
    // Burst: the strongest onset (flux) near the placed start.
    std::size_t burst = s.a;
    for (std::size_t t = s.a; t <= s.b; ++t) {
      if (flux[base + t - s.a] > flux[base + burst - s.a]) burst = t;
    }
    base += s.b - s.a + 1;
    const double target = f.timeSec(burst) - kStopClosureSec;
    const double newStart = std::max(prevEnd, std::min(word.startSec, target));
    if (newStart < word.startSec) {
      for (const std::size_t i : phonesOf[s.word]) {
        if (chart.phones[i].startSec == word.startSec) chart.phones[i].startSec = newStart;
      }
      word.startSec = newStart;
    }
  }
}

}  // namespace speaku2::align::detail
