#pragma once
// Private pieces of the acoustic aligner that are testable on their own: chunk planning at
// energy pauses, confidence from decoder scores, and energy evidence (edge refinement: edge_refine.hpp).
//
// (Private to speaku2::align; owner: acoustic aligner work.)

#include <cstddef>
#include <optional>
#include <vector>

#include "speaku2/audio/features.hpp"
#include "speaku2/audio/signal.hpp"
#include "speaku2/align/segmenter.hpp"
#include "speaku2/core/timing.hpp"

namespace speaku2::align::detail {

struct TimeSpan {
  double startSec = 0.0;
  double endSec = 0.0;
};

/// Chunks shorter than this are not worth a cut (the decoder's edge errors would dominate), s.
inline constexpr double kMinChunkSec = 2.0;

/// Frame energy only, the same numbers as audio::analyze(signal, {frameMs, hopMs, highPassHz})
/// gives in energyDb (mean square of the high-passed samples of each frame, dB, floor -100;
/// highPassHz <= 0: no high-pass), with hopSec, frameSec, startSec = 0 set and the other tracks
/// empty. analyze also computes spectra, flux and a pitch autocorrelation per frame, which the
/// aligner's energy checks never read (they were about 15% of its CPU time).
audio::Features energyFeatures(const audio::Signal& signal, double frameMs, double hopMs,
                               double highPassHz);

/// The recording's speech islands as the segmenter finds them with its default options
/// (findSpeechIslands; with those options only the energy track is computed).
std::vector<SpeechIsland> speechIslands(const audio::Signal& signal);

/// Centres of the pauses between islands, seconds, in order.
std::vector<double> pauseCentres(const std::vector<SpeechIsland>& islands);

/// Where the chunk that starts at startSec ends: endSec when the rest is no longer than maxSec,
/// else the pause centre nearest startSec + targetSec (at least kMinChunkSec from both ends),
/// else endSec. A chunk never ends inside speech.
double nextChunkEnd(const std::vector<double>& cuts, double startSec, double endSec,
                    double targetSec, double maxSec);

/// Frame energy above the model's band (high-passed at 120 Hz, 10 ms frames, 2.5 ms hop) and
/// the level that counts as speech (noise floor + 9 dB, as the segmenter's hysteresis).
struct EdgeEnergy {
  std::vector<float> energyDb;
  double hopSec = 0.0025;
  double firstCentreSec = 0.005;
  double speechDb = 0.0;
  /// nullopt-like empty result for a signal shorter than a few frames.
  static std::optional<EdgeEnergy> of(const audio::Signal& signal);
  /// Share of frames with centre in [startSec, endSec) above speechDb; 0 for an empty range.
  double loudFraction(double startSec, double endSec) const;
};

/// Word confidence in [0, 1] from the decoder's acoustic score per frame (natural log,
/// PocketSphinx normalises each frame by its best senone, so 0 means "the best-matching
/// sound in every frame"): with x = acousticLn / frames,
/// confidence = 1 / (1 + exp((kConfidenceMidLn - x) / kConfidenceWidthLn)).
double confidenceFromScore(double acousticLn, int frames);

}  // namespace speaku2::align::detail
