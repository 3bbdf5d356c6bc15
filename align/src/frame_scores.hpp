#pragma once
// Frame scoring against broad phone classes and the segmental dynamic programme that places a
// phone sequence (with optional pauses between words) on the frames. Private to align/.

#include <vector>

#include "duration_model.hpp"
#include "speaku2/align/segmenter.hpp"
#include "speaku2/audio/features.hpp"

namespace speaku2::align::detail {

/// Log-likelihood of every frame under every broad class (diagonal Gaussians over energy
/// relative to the speech level, voicing, high- and low-band share), with prefix sums so any
/// segment's score is O(1).
class FrameScores {
 public:
  FrameScores(const audio::Features& features, const std::vector<SpeechIsland>& islands);
  int frames() const { return frames_; }
  /// log p(frame t | class c)
  float at(int cls, int t) const { return ll_[std::size_t(cls) * std::size_t(frames_) + std::size_t(t)]; }
  /// Sum of at(cls, t) for t in [a, b).
  double sum(int cls, int a, int b) const {
    const std::size_t base = std::size_t(cls) * std::size_t(frames_ + 1);
    return cum_[base + std::size_t(b)] - cum_[base + std::size_t(a)];
  }
  /// The prefix sums behind sum(): sum(cls, a, b) = prefixSums(cls)[b] - prefixSums(cls)[a].
  const double* prefixSums(int cls) const { return cum_.data() + std::size_t(cls) * std::size_t(frames_ + 1); }
  /// Score of frame t inside a pause: silence, or an unscripted sound at a fixed cost.
  float pause(int t) const { return pause_[std::size_t(t)]; }
  /// Posterior of class c at frame t with equal priors, in [0, 1].
  double posterior(int cls, int t) const;

 private:
  int frames_ = 0;
  std::vector<float> ll_;
  std::vector<float> pause_;
  std::vector<double> cum_;
};

struct DpUnit {
  int cls = 0;
  double meanSec = 0.08;   ///< expected duration at this speaker's rate
  double sdSec = 0.04;
  bool wordFirst = false;
  bool wordLast = false;
  bool pauseBefore = false;  ///< punctuation before this word: a pause here is likely
};

struct DpSegment {
  int startFrame = 0;  ///< boundary index: frames [startFrame, endFrame)
  int endFrame = 0;
  double confidence = 0.0;
};

struct DpResult {
  std::vector<DpSegment> segments;  ///< one per unit
};

/// The programme's inner loop: Fastest picks AVX-512 or else AVX2 where the processor has them
/// (run-time checks), Avx2 the AVX2 one (where there is), Portable the SSE2 code every x86-64
/// has (or plain C++); all give the same bits, so the same placement
/// (tests/align/segmental_dp_test.cpp).
enum class DpKernel { Fastest, Avx2, Portable };

/// Best placement of `units` (in order, each at least one frame) on all frames of `scores`, with
/// silence allowed before the first, between words and after the last. Memory: one byte per
/// unit x frame (plus two rows of scores); time grows with units x frames.
/// Throws InputError when there are more units than frames.
DpResult segmentalAlign(const FrameScores& scores, const std::vector<DpUnit>& units, double hopSec,
                        DpKernel how = DpKernel::Fastest);

/// segmentalAlign over all frames of `scores`, restricted to a band: unit j may end only at
/// boundaries [lo[j], hi[j]] (non-decreasing in j; hi.back() = frames). Memory: one byte per
/// unit and boundary inside the band (plus two rows of scores), time likewise: linear in the
/// recording's length for a band of fixed width. Throws InputError when no placement fits the
/// band, InvalidArgument for a malformed band.
DpResult segmentalAlignBanded(const FrameScores& scores, const std::vector<DpUnit>& units, double hopSec,
                              const std::vector<int>& lo, const std::vector<int>& hi, bool prune = false,
                              DpKernel how = DpKernel::Fastest);

}  // namespace speaku2::align::detail
