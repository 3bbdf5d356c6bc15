// Speech islands on synthesized signals with analytic answers: tone bursts (a voiced-speech
// stand-in: 200 Hz fundamental with harmonics) at known times over seeded noise, then the same
// with a DC offset, 30 Hz rumble far louder than the bursts, a noisy floor, and hard clipping.
// The islands must start and end at the bursts' edges within kEdgeToleranceSec. Without
// SegmenterOptions::lowSnr the rumble and low-SNR cases fail (3 of these cases, checked).
#include "speaku2/align/segmenter.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

namespace speaku2::align {
namespace {

constexpr int kRate = audio::kAnalysisRateHz;
/// One analysis frame (25 ms) plus the islands' padding (10 ms) and a frame of slack for the
/// median smoothing, seconds.
constexpr double kEdgeToleranceSec = 0.045;

struct Burst {
  double startSec, endSec;
};

/// The bursts every case uses: words of 0.3-0.6 s separated by pauses of 0.25-0.6 s (longer
/// than the default minimum pause of 120 ms).
const std::vector<Burst> kBursts = {{0.50, 0.90}, {1.30, 1.60}, {2.00, 2.60}, {3.00, 3.35}};
constexpr double kTotalSec = 4.0;

struct Case {
  std::string name;
  double burstAmplitude = 0.2;  ///< peak of the harmonic complex before clipping
  double noiseRms = 0.001;      ///< white noise floor (-60 dBFS)
  double dcOffset = 0.0;
  double rumbleAmplitude = 0.0; ///< 30 Hz sine
  double clipAt = 1.0;          ///< hard clipping level (1: none)
  /// SegmenterOptions::lowSnr (the energy aligner's setting). The default (off, the acoustic
  /// aligner's chunking) is checked on the cases it is meant for.
  bool lowSnr = true;
};

audio::Signal synthesize(const Case& c) {
  audio::Signal s;
  s.sampleRateHz = kRate;
  s.samples.resize(std::size_t(kTotalSec * kRate));
  std::mt19937 rng(1234);
  std::normal_distribution<double> noise(0.0, c.noiseRms);
  const double twoPi = 2.0 * std::numbers::pi;
  for (std::size_t i = 0; i < s.samples.size(); ++i) {
    const double t = double(i) / kRate;
    double x = noise(rng) + c.dcOffset + c.rumbleAmplitude * std::sin(twoPi * 30.0 * t);
    for (const auto& b : kBursts) {
      if (t >= b.startSec && t < b.endSec) {
        // 200 Hz fundamental and four harmonics with falling amplitudes (like a vowel).
        for (int h = 1; h <= 5; ++h) x += c.burstAmplitude / (2.0 * h) * std::sin(twoPi * 200.0 * h * t);
      }
    }
    s.samples[i] = float(std::clamp(x, -c.clipAt, c.clipAt));
  }
  return s;
}

class SegmenterBursts : public ::testing::TestWithParam<Case> {};

TEST_P(SegmenterBursts, IslandsMatchTheBursts) {
  SegmenterOptions options;
  options.lowSnr = GetParam().lowSnr;
  const auto islands = findSpeechIslands(synthesize(GetParam()), options);
  ASSERT_EQ(islands.size(), kBursts.size()) << GetParam().name;
  for (std::size_t k = 0; k < kBursts.size(); ++k) {
    EXPECT_NEAR(islands[k].startSec, kBursts[k].startSec, kEdgeToleranceSec) << "island " << k;
    EXPECT_NEAR(islands[k].endSec, kBursts[k].endSec, kEdgeToleranceSec) << "island " << k;
    if (k > 0) {
      EXPECT_GE(islands[k].startSec, islands[k - 1].endSec);
    }
    EXPECT_GE(islands[k].startSec, 0.0);
    EXPECT_LE(islands[k].endSec, kTotalSec);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Conditions, SegmenterBursts,
    ::testing::Values(Case{"clean"},
                      Case{"dc_offset", 0.2, 0.001, 0.3},
                      // Rumble 15 dB louder than the bursts (sub-50 Hz, as in the mfa_ dev files).
                      Case{"rumble_30hz", 0.1, 0.001, 0.0, 0.55},
                      // Floor 26 dB below the bursts (-34 dBFS noise): a noisy room.
                      Case{"noisy_floor", 0.2, 0.02},
                      // Quiet speech in noise, only ~14 dB above the floor (the cold mfa_ file).
                      Case{"low_snr", 0.05, 0.01},
                      // Bursts at 4x full scale, hard-clipped to 0.5: square-ish waves.
                      Case{"clipped", 4.0, 0.001, 0.0, 0.0, 0.5},
                      Case{"all_at_once", 0.3, 0.01, 0.2, 0.5, 0.9},
                      Case{"default_clean", 0.2, 0.001, 0.0, 0.0, 1.0, false},
                      Case{"default_dc_offset", 0.2, 0.001, 0.3, 0.0, 1.0, false},
                      Case{"default_noisy_floor", 0.2, 0.02, 0.0, 0.0, 1.0, false},
                      Case{"default_clipped", 4.0, 0.001, 0.0, 0.0, 0.5, false}),
    [](const auto& tpi) { return tpi.param.name; });

SegmenterOptions lowSnrOptions() {
  SegmenterOptions o;
  o.lowSnr = true;
  return o;
}

TEST(Segmenter, DigitalSilenceHasNoIslands) {
  audio::Signal s;
  s.samples.assign(kRate * 2, 0.0f);
  EXPECT_TRUE(findSpeechIslands(s).empty());
  EXPECT_TRUE(findSpeechIslands(s, lowSnrOptions()).empty());
}

TEST(Segmenter, SteadyNoiseAndHumHaveNoIslands) {
  audio::Signal s;
  s.samples.resize(kRate * 3);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.05);
  for (std::size_t i = 0; i < s.samples.size(); ++i) {
    const double t = double(i) / kRate;
    s.samples[i] = float(noise(rng) + 0.3 * std::sin(2.0 * std::numbers::pi * 30.0 * t));
  }
  EXPECT_TRUE(findSpeechIslands(s).empty());
  EXPECT_TRUE(findSpeechIslands(s, lowSnrOptions()).empty());
}

TEST(Segmenter, ShortGapsMergeAndShortBlipsDrop) {
  // A 60 ms gap (below minPauseMs = 120) inside one word and a 20 ms click (below minSpeechMs).
  Case c{"gap"};
  audio::Signal s = synthesize(c);
  for (std::size_t i = std::size_t(0.70 * kRate); i < std::size_t(0.76 * kRate); ++i) s.samples[i] = 0.0f;
  for (std::size_t i = std::size_t(3.70 * kRate); i < std::size_t(3.72 * kRate); ++i) s.samples[i] = 0.5f;
  const auto islands = findSpeechIslands(s, lowSnrOptions());
  ASSERT_EQ(islands.size(), kBursts.size());
  EXPECT_NEAR(islands[0].startSec, 0.50, kEdgeToleranceSec);
  EXPECT_NEAR(islands[0].endSec, 0.90, kEdgeToleranceSec);
  EXPECT_LT(islands.back().endSec, 3.5);
}

TEST(Segmenter, FloorEstimateIsTheNoiseLevel) {
  // -40 dBFS noise (rms 0.01) except for bursts: the floor is about -40 dB (within 3 dB; the
  // high-pass and the window change the level slightly).
  const Case c{"floor", 0.2, 0.01};
  const auto f = audio::analyze(synthesize(c));
  EXPECT_NEAR(estimateNoiseFloorDb(f), -40.0, 3.0);
}

}  // namespace
}  // namespace speaku2::align
