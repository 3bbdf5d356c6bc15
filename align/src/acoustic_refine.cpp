// Confidence and energy evidence for the acoustic aligner (see acoustic_detail.hpp).
#include <algorithm>
#include <cmath>

#include "acoustic_detail.hpp"
#include "speaku2/align/segmenter.hpp"
#include "speaku2/audio/features.hpp"

namespace speaku2::align::detail {

namespace {
/// Confidence is a logistic of the mean acoustic log score per frame (PocketSphinx normalises
/// scores by the best senone of each frame, so 0 is a perfect match). Measured on the dev sets
/// (docs/dev/acoustic-aligner-experiments.md, Method in detail, item 7): correctly aligned read
/// speech averages about -1 per frame, a word forced onto other speech about -6; 0.5 sits at
/// kConfidenceMidLn.
constexpr double kConfidenceMidLn = -3.0;
constexpr double kConfidenceWidthLn = 0.75;

/// The energy evidence (speech checks) analyses with a finer hop than the decoder's 10 ms frames.
constexpr double kEdgeFrameMs = 10.0;
constexpr double kEdgeHopMs = 2.5;
/// The model's filterbank starts at 130 Hz (feat.params -lowerf): energy below it is rumble the
/// decoder never sees, so the edge evidence ignores it too.
constexpr double kEdgeHighPassHz = 120.0;
/// Speech level for the silence check, dB above the noise floor (the segmenter's level).
constexpr double kSpeechDbAboveFloor = 9.0;
}  // namespace

namespace {
/// audio::analyze's energy floor terms (features.cpp): 10·log10(ms + 1e-10), at least -100 dB.
constexpr double kEnergyEpsilon = 1e-10;
}  // namespace

audio::Features energyFeatures(const audio::Signal& signal, double frameMs, double hopMs,
                               double highPassHz) {
  const int rate = signal.sampleRateHz;
  const auto frameLen = static_cast<std::size_t>(std::llround(frameMs * rate / 1000.0));
  const auto hop = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(hopMs * rate / 1000.0)));
  audio::Features f;
  f.hopSec = double(hop) / rate;
  f.frameSec = double(frameLen) / rate;
  f.startSec = 0.0;
  f.sampleRateHz = rate;
  std::vector<float> x = signal.samples;
  if (x.empty() || frameLen == 0) return f;
  if (highPassHz > 0.0) audio::highPassInPlace(x, rate, highPassHz);
  const std::size_t frames = x.size() <= frameLen ? 1 : 1 + (x.size() - frameLen) / hop;
  f.energyDb.resize(frames);
  // Each frame's sum of squares in sample order, in double; kTogether frames are summed side
  // by side, so that their sums do not wait on each other (the same sums, a third of the time).
  auto db = [&](double sumSq) {
    return float(std::max(audio::kEnergyFloorDb, 10.0 * std::log10(sumSq / double(frameLen) + kEnergyEpsilon)));
  };
  constexpr std::size_t kTogether = 4;
  std::size_t t = 0;
  for (; t + kTogether <= frames && (t + kTogether - 1) * hop + frameLen <= x.size(); t += kTogether) {
    double sum[kTogether] = {};
    const float* p = x.data() + t * hop;
    for (std::size_t i = 0; i < frameLen; ++i)
      for (std::size_t k = 0; k < kTogether; ++k) sum[k] += double(p[k * hop + i]) * p[k * hop + i];
    for (std::size_t k = 0; k < kTogether; ++k) f.energyDb[t + k] = db(sum[k]);
  }
  for (; t < frames; ++t) {
    const std::size_t off = t * hop;
    double sumSq = 0.0;
    for (std::size_t i = 0; i < frameLen && off + i < x.size(); ++i) sumSq += double(x[off + i]) * x[off + i];  // analyze pads with zeros
    f.energyDb[t] = db(sumSq);
  }
  return f;
}

namespace {
/// The edge evidence (energyFeatures at the edge resolution).
audio::Features edgeFeatures(const audio::Signal& signal) {
  return energyFeatures(signal, kEdgeFrameMs, kEdgeHopMs, kEdgeHighPassHz);
}
}  // namespace

std::optional<EdgeEnergy> EdgeEnergy::of(const audio::Signal& signal) {
  if (signal.durationSec() * 1000.0 < 4 * kEdgeFrameMs) return std::nullopt;
  const auto f = edgeFeatures(signal);
  if (f.size() < 4) return std::nullopt;
  EdgeEnergy e;
  e.energyDb = f.energyDb;
  e.hopSec = f.hopSec;
  e.firstCentreSec = f.timeSec(0);
  e.speechDb = estimateNoiseFloorDb(f) + kSpeechDbAboveFloor;
  return e;
}

double EdgeEnergy::loudFraction(double startSec, double endSec) const {
  std::size_t loud = 0, total = 0;
  for (std::size_t i = 0; i < energyDb.size(); ++i) {
    const double t = firstCentreSec + double(i) * hopSec;
    if (t < startSec) continue;
    if (t >= endSec) break;
    ++total;
    if (energyDb[i] > speechDb) ++loud;
  }
  return total ? double(loud) / double(total) : 0.0;
}

double confidenceFromScore(double acousticLn, int frames) {
  if (frames <= 0) return 0.0;
  const double perFrame = std::min(0.0, acousticLn / frames);
  return 1.0 / (1.0 + std::exp((kConfidenceMidLn - perFrame) / kConfidenceWidthLn));
}

}  // namespace speaku2::align::detail
