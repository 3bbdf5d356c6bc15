#include "snapping.hpp"

#include <algorithm>

namespace speaku2::align::detail {
namespace {
/// Typical stop closure before the burst, seconds (voiceless stops ~50-70 ms in read speech;
/// Crystal & House 1988).
constexpr double kStopClosureSec = 0.05;
/// Where the burst is looked for: from the placed start to this far after it, seconds.
constexpr double kBurstSearchSec = 0.06;
}  // namespace

void refineBoundaries(core::TimingChart& chart, const std::vector<bool>& startsWithStop,
                      const audio::Features& f) {
  if (f.size() == 0) return;
  for (std::size_t w = 0; w < chart.words.size(); ++w) {
    if (!startsWithStop[w]) continue;
    auto& word = chart.words[w];
    const double prevEnd = w > 0 ? chart.words[w - 1].endSec : f.startSec;
    if (word.startSec - prevEnd < 0.02) continue;  // no pause before: closure already inside
    // Burst: the strongest onset (flux) near the placed start.
    std::size_t a = f.frameAt(word.startSec);
    std::size_t b = f.frameAt(std::min(word.endSec, word.startSec + kBurstSearchSec));
    std::size_t burst = a;
    for (std::size_t t = a; t <= b; ++t) {
      if (f.flux[t] > f.flux[burst]) burst = t;
    }
    const double target = f.timeSec(burst) - kStopClosureSec;
    const double newStart = std::max(prevEnd, std::min(word.startSec, target));
    if (newStart < word.startSec) {
      for (auto& ph : chart.phones) {
        if (ph.wordIndex == int(w) && ph.startSec == word.startSec) ph.startSec = newStart;
      }
      word.startSec = newStart;
    }
  }
}

}  // namespace speaku2::align::detail
