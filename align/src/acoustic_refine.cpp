// Confidence and edge refinement for the acoustic aligner (see acoustic_detail.hpp).
#include <algorithm>
#include <cmath>

#include "acoustic_detail.hpp"
#include "speaku2/align/segmenter.hpp"
#include "speaku2/audio/features.hpp"

namespace speaku2::align::detail {

namespace {
/// Confidence is a logistic of the mean acoustic log score per frame (PocketSphinx normalises
/// scores by the best senone of each frame, so 0 is a perfect match). Measured on the dev sets
/// (docs/acoustic.md): correctly aligned read speech averages about -1 per frame, a word
/// forced onto other speech about -6; 0.5 sits at kConfidenceMidLn.
constexpr double kConfidenceMidLn = -3.0;
constexpr double kConfidenceWidthLn = 0.75;

/// Edge refinement analyses with a finer hop than the decoder's 10 ms frames.
constexpr double kEdgeFrameMs = 10.0;
constexpr double kEdgeHopMs = 2.5;
/// Speech edge: energy this far above the noise floor, dB (between the segmenter's on/off
/// levels, segmenter.hpp).
constexpr double kEdgeDbAboveFloor = 9.0;
/// How far an edge may move from the decoder's boundary, s (one and a half decoder frames each
/// side: the decoder's boundary is within a frame or two of the energy edge when it is right).
constexpr double kEdgeSearchSec = 0.03;
/// The rise must hold this long to count (ignores clicks), s.
constexpr double kEdgeHoldSec = 0.02;
/// A gap between decoded words of at least this much is a pause, s.
constexpr double kPauseSec = 0.03;
}  // namespace

double confidenceFromScore(double acousticLn, int frames) {
  if (frames <= 0) return 0.0;
  const double perFrame = std::min(0.0, acousticLn / frames);
  return 1.0 / (1.0 + std::exp((kConfidenceMidLn - perFrame) / kConfidenceWidthLn));
}

void refineEdges(const audio::Signal& signal, std::vector<core::TimedWord>& words,
                 const std::vector<bool>& movable) {
  if (words.empty()) return;
  audio::FeatureOptions fo;
  fo.frameMs = kEdgeFrameMs;
  fo.hopMs = kEdgeHopMs;
  const auto f = audio::analyze(signal, fo);
  if (f.size() < 4) return;
  const double thr = estimateNoiseFloorDb(f) + kEdgeDbAboveFloor;
  const auto hold = static_cast<std::size_t>(std::lround(kEdgeHoldSec / f.hopSec));
  auto loud = [&](std::size_t i) { return f.energyDb[i] > thr; };
  auto held = [&](std::size_t i, int dir) {  // loud for `hold` frames from i in direction dir
    for (std::size_t k = 0; k < hold; ++k) {
      const long j = long(i) + dir * long(k);
      if (j < 0 || std::size_t(j) >= f.size() || !loud(std::size_t(j))) return false;
    }
    return true;
  };
  for (std::size_t w = 0; w < words.size(); ++w) {
    if (!movable[w]) continue;
    auto& cur = words[w];
    const double prevEnd = w == 0 ? 0.0 : words[w - 1].endSec;
    const double nextStart = w + 1 == words.size() ? signal.durationSec() : words[w + 1].startSec;
    if (w == 0 || cur.startSec - prevEnd >= kPauseSec) {
      // Start after a pause: the first sustained rise above the edge level near the boundary.
      const double lo = std::max(prevEnd, cur.startSec - kEdgeSearchSec);
      const double hi = std::min(cur.endSec, cur.startSec + kEdgeSearchSec);
      for (std::size_t i = f.frameAt(lo); i < f.size() && f.timeSec(i) <= hi; ++i) {
        if (held(i, +1)) {
          cur.startSec = std::clamp(f.timeSec(i) - f.hopSec / 2, lo, hi);
          break;
        }
      }
    }
    if (w + 1 == words.size() || nextStart - cur.endSec >= kPauseSec) {
      // End before a pause: the last sustained frame above the edge level near the boundary.
      const double lo = std::max(cur.startSec, cur.endSec - kEdgeSearchSec);
      const double hi = std::min(nextStart, cur.endSec + kEdgeSearchSec);
      for (std::size_t i = f.frameAt(hi) + 1; i-- > f.frameAt(lo);) {
        if (f.timeSec(i) < lo) break;
        if (held(i, -1)) {
          cur.endSec = std::clamp(f.timeSec(i) + f.hopSec / 2, lo, hi);
          break;
        }
      }
    }
    if (cur.endSec < cur.startSec) cur.endSec = cur.startSec;
  }
}

}  // namespace speaku2::align::detail
