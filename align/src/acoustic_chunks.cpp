// Chunk planning for the acoustic aligner (see acoustic_detail.hpp).
#include <algorithm>
#include <cmath>

#include "acoustic_detail.hpp"
#include "speaku2/align/segmenter.hpp"

namespace speaku2::align::detail {

namespace {
/// Chunks shorter than this are not worth a cut (the decoder's edge errors would dominate), s.
constexpr double kMinChunkSec = 2.0;
}  // namespace

std::vector<TimeSpan> planChunks(const audio::Signal& signal, double startSec, double endSec,
                                 double targetSec, double maxSec) {
  if (endSec - startSec <= maxSec) return {{startSec, endSec}};
  std::vector<double> cuts;  // pause centres inside the span
  const auto islands = findSpeechIslands(signal);
  for (std::size_t i = 1; i < islands.size(); ++i) {
    const double c = 0.5 * (islands[i - 1].endSec + islands[i].startSec);
    if (c > startSec + kMinChunkSec && c < endSec - kMinChunkSec) cuts.push_back(c);
  }
  std::vector<TimeSpan> chunks;
  double s = startSec;
  while (endSec - s > maxSec) {
    const double want = s + targetSec;
    double best = -1.0;
    for (double c : cuts) {
      if (c <= s + kMinChunkSec) continue;
      if (c > s + maxSec && best > 0) break;
      if (best < 0 || std::fabs(c - want) < std::fabs(best - want)) best = c;
      if (c > want) break;  // the first pause after the target is the last candidate
    }
    if (best < 0) break;  // no pause left: the rest is one chunk
    chunks.push_back({s, best});
    s = best;
  }
  chunks.push_back({s, endSec});
  return chunks;
}

}  // namespace speaku2::align::detail
