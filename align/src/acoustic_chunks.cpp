// Chunk planning for the acoustic aligner (see acoustic_detail.hpp).
#include <algorithm>
#include <cmath>

#include "acoustic_detail.hpp"
#include "speaku2/align/segmenter.hpp"

namespace speaku2::align::detail {

std::vector<SpeechIsland> speechIslands(const audio::Signal& signal) {
  // With the segmenter's default options the islands read only the energy track, so it is
  // computed alone (energyFeatures); anything else gets the full analysis.
  const SegmenterOptions options;
  const auto& fo = options.features;
  return options.lowSnr ? findSpeechIslands(signal, options)
                        : findSpeechIslands(energyFeatures(signal, fo.frameMs, fo.hopMs,
                                                           fo.highPass ? fo.highPassHz : 0.0),
                                            options);
}

std::vector<double> pauseCentres(const std::vector<SpeechIsland>& islands) {
  std::vector<double> cuts;
  for (std::size_t i = 1; i < islands.size(); ++i) {
    cuts.push_back(0.5 * (islands[i - 1].endSec + islands[i].startSec));
  }
  return cuts;
}

double nextChunkEnd(const std::vector<double>& cuts, double startSec, double endSec,
                    double targetSec, double maxSec) {
  if (endSec - startSec <= maxSec) return endSec;
  const double want = startSec + targetSec;
  double best = -1.0;
  for (double c : cuts) {
    if (c <= startSec + kMinChunkSec || c >= endSec - kMinChunkSec) continue;
    if (best < 0 || std::fabs(c - want) < std::fabs(best - want)) best = c;
    if (c > want) break;  // the first pause after the target is the last candidate
  }
  return best < 0 ? endSec : best;
}

}  // namespace speaku2::align::detail
