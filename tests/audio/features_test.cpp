// Short-time features against analytic answers: silence, sines, an impulse, seeded noise, an
// onset, and the high-pass filter's Butterworth magnitude response.
#include "speaku2/audio/features.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "fixtures.hpp"
#include "speaku2/core/error.hpp"

using ::testing::HasSubstr;

namespace speaku2::audio {
namespace {

constexpr int kRate = kAnalysisRateHz;

Signal makeSignal(std::vector<float> samples) {
  Signal s;
  s.samples = std::move(samples);
  s.sampleRateHz = kRate;
  return s;
}

FeatureOptions raw() {
  FeatureOptions o;
  o.highPass = false;
  return o;
}

/// Mean of v over frames [first, last).
double meanOf(const std::vector<float>& v, std::size_t first, std::size_t last) {
  last = std::min(last, v.size());
  return std::accumulate(v.begin() + std::ptrdiff_t(first), v.begin() + std::ptrdiff_t(last), 0.0) /
         double(last - first);
}

TEST(Features, SilenceIsTheFloor) {
  const Features f = analyze(makeSignal(std::vector<float>(kRate, 0.0f)));
  ASSERT_EQ(f.size(), std::size_t(1 + (kRate - 400) / 160));  // 25 ms frames, 10 ms hop
  for (std::size_t t = 0; t < f.size(); ++t) {
    ASSERT_EQ(f.energyDb[t], float(kEnergyFloorDb));
    ASSERT_EQ(f.lowBandDb[t], float(kEnergyFloorDb));
    ASSERT_EQ(f.highBandDb[t], float(kEnergyFloorDb));
    ASSERT_EQ(f.zcr[t], 0.0f);
    ASSERT_EQ(f.flux[t], 0.0f);
    ASSERT_EQ(f.voicing[t], 0.0f);
  }
}

TEST(Features, FrameGeometry) {
  const Features f = analyze(makeSignal(std::vector<float>(kRate, 0.0f)));
  EXPECT_DOUBLE_EQ(f.hopSec, 0.010);
  EXPECT_DOUBLE_EQ(f.frameSec, 0.025);
  EXPECT_DOUBLE_EQ(f.timeSec(0), 0.0125);
  EXPECT_DOUBLE_EQ(f.timeSec(10), 0.1125);
  EXPECT_EQ(f.frameAt(f.timeSec(42)), 42u);
  EXPECT_EQ(f.frameAt(-1.0), 0u);
  EXPECT_EQ(f.frameAt(99.0), f.size() - 1);
}

// A sine of amplitude A and frequency f: energy 10·log10(A²/2) dB, zero-crossing rate 2f/fs,
// power-spectrum peak in the bin of f, all energy in the band holding f, strongly voiced when
// its period is a pitch lag (67–400 Hz).
struct SineCase {
  double freqHz;
  double amplitude;
  bool inLowBand;    ///< 80–1000 Hz
  bool inHighBand;   ///< 2500–8000 Hz
  bool pitchRange;   ///< period between 2.5 and 15 ms
};

std::ostream& operator<<(std::ostream& os, const SineCase& c) { return os << c.freqHz << " Hz"; }

class SineTest : public ::testing::TestWithParam<SineCase> {};

TEST_P(SineTest, AnalyticFeatures) {
  const SineCase c = GetParam();
  const Features f = analyze(makeSignal(test::sine(c.freqHz, kRate, kRate, c.amplitude)), raw());
  const double energyDb = 10 * std::log10(c.amplitude * c.amplitude / 2);
  // 25 ms holds a whole number of periods only for some f; a partial period moves the mean
  // square by at most A²/(2·ω·N) — well under 0.2 dB for f >= 100 Hz.
  EXPECT_NEAR(meanOf(f.energyDb, 1, f.size() - 1), energyDb, 0.2);
  // Crossings in a 400-sample frame: 2f·0.025 ± 1, per sample.
  const double zcr = 2 * c.freqHz / kRate;
  for (std::size_t t = 0; t < f.size(); ++t) ASSERT_NEAR(f.zcr[t], zcr, 1.5 / 400) << t;
  if (c.inLowBand) {
    EXPECT_NEAR(meanOf(f.lowBandDb, 1, f.size()), energyDb, 1.0);
  } else {
    EXPECT_LT(meanOf(f.lowBandDb, 1, f.size()), energyDb - 20);
  }
  if (c.inHighBand) {
    EXPECT_NEAR(meanOf(f.highBandDb, 1, f.size()), energyDb, 1.0);
  } else {
    EXPECT_LT(meanOf(f.highBandDb, 1, f.size()), energyDb - 20);
  }
  if (c.pitchRange) {
    EXPECT_GT(meanOf(f.voicing, 0, f.size()), 0.95);
  }
  // A steady tone has no onsets after the first frame: flux stays near zero.
  EXPECT_LT(*std::max_element(f.flux.begin() + 2, f.flux.end()), 0.05);

  // Power spectrum of 1024 samples: the peak is in the bin nearest f.
  auto frame = test::sine(c.freqHz, kRate, 1024, c.amplitude);
  for (std::size_t i = 0; i < frame.size(); ++i) {
    frame[i] *= float(0.5 - 0.5 * std::cos(2 * std::numbers::pi * double(i) / 1024.0));
  }
  const auto power = powerSpectrum(frame);
  const auto peak = std::max_element(power.begin(), power.end()) - power.begin();
  EXPECT_NEAR(double(peak), c.freqHz * 1024 / kRate, 0.5);
}

INSTANTIATE_TEST_SUITE_P(Tones, SineTest,
                         ::testing::Values(SineCase{100, 0.5, true, false, true},
                                           SineCase{220, 0.25, true, false, true},
                                           SineCase{500, 0.1, true, false, false},
                                           SineCase{1500, 0.5, false, false, false},
                                           SineCase{4000, 0.3, false, true, false},
                                           SineCase{6000, 0.05, false, true, false}));

TEST(PowerSpectrum, UnitSineAtBinKGivesNOverFour) {
  constexpr std::size_t kN = 512;
  constexpr std::size_t kBin = 37;
  const auto frame = test::sine(double(kBin) * kRate / kN, kRate, kN, 1.0);
  const auto power = powerSpectrum(frame);
  ASSERT_EQ(power.size(), kN / 2 + 1);
  EXPECT_NEAR(power[kBin], kN / 4.0, 1e-3);
  for (std::size_t k = 0; k < power.size(); ++k) {
    if (k != kBin) {
      ASSERT_LT(power[k], 1e-6) << k;
    }
  }
}

TEST(PowerSpectrum, ImpulseIsFlat) {
  constexpr std::size_t kN = 256;
  std::vector<float> frame(kN, 0.0f);
  frame[0] = 1.0f;  // |X_k| = 1 for every k, so |X_k|²/n = 1/n
  for (float p : powerSpectrum(frame)) ASSERT_NEAR(p, 1.0 / kN, 1e-7);
}

TEST(PowerSpectrum, DelayedImpulseIsStillFlat) {
  constexpr std::size_t kN = 256;
  std::vector<float> frame(kN, 0.0f);
  frame[17] = 0.5f;
  for (float p : powerSpectrum(frame)) ASSERT_NEAR(p, 0.25 / kN, 1e-7);
}

TEST(PowerSpectrum, RejectsOddLengths) {
  try {
    (void)powerSpectrum(std::vector<float>(5));
    FAIL() << "no throw";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("even frame length")) << e.what();
  }
}

TEST(Features, ImpulseGivesOneLoudFrameGroup) {
  std::vector<float> x(kRate, 0.0f);
  x[8000] = 1.0f;  // t = 0.5 s
  const Features f = analyze(makeSignal(x), raw());
  // Frames whose window contains sample 8000: energy = 10·log10(1/400).
  for (std::size_t t = 0; t < f.size(); ++t) {
    const bool holds = t * 160 <= 8000 && 8000 < t * 160 + 400;
    if (holds) {
      ASSERT_NEAR(f.energyDb[t], 10 * std::log10(1.0 / 400), 1e-3) << t;
    } else {
      ASSERT_EQ(f.energyDb[t], float(kEnergyFloorDb)) << t;
    }
  }
  // The onset function fires at the first frame that sees the impulse.
  const auto peak = std::size_t(std::max_element(f.flux.begin(), f.flux.end()) - f.flux.begin());
  EXPECT_EQ(peak, std::size_t((8000 - 400) / 160 + 1));
}

TEST(Features, SeededNoise) {
  constexpr double kSigma = 0.1;
  const Features f = analyze(makeSignal(test::noise(2 * kRate, kSigma, 1234)), raw());
  // White Gaussian noise: mean square σ², ZCR 1/2, no periodicity.
  EXPECT_NEAR(meanOf(f.energyDb, 0, f.size()), 20 * std::log10(kSigma), 0.3);
  EXPECT_NEAR(meanOf(f.zcr, 0, f.size()), 0.5, 0.03);
  EXPECT_LT(meanOf(f.voicing, 0, f.size()), 0.35);
  // Flat spectrum: the 2.5–8 kHz band holds 11/16 of the power, 80–1000 Hz about 0.92/16.
  EXPECT_NEAR(meanOf(f.highBandDb, 0, f.size()), 20 * std::log10(kSigma) + 10 * std::log10(5.5 / 8), 1.0);
  EXPECT_NEAR(meanOf(f.lowBandDb, 0, f.size()), 20 * std::log10(kSigma) + 10 * std::log10(0.92 / 8), 1.0);

  // Parseval on the power spectrum: mean of |X_k|²/n over bins ≈ σ².
  const auto x = test::noise(4096, kSigma, 99);
  const auto p = powerSpectrum(x);
  EXPECT_NEAR(std::accumulate(p.begin() + 1, p.end() - 1, 0.0) / double(p.size() - 2), kSigma * kSigma,
              0.1 * kSigma * kSigma);
}

// Pitch (Features::pitchHz) of a voice-like tone: a 150 Hz fundamental with harmonics at 1/k
// amplitude is found at 150 Hz, not at an octave below, in every frame; noise has none.
TEST(Features, PitchOfAHarmonicToneAndNoneInNoise) {
  for (const double f0 : {110.0, 150.0, 220.0}) {
    std::vector<float> x(kRate, 0.0f);
    for (int k = 1; k <= 6; ++k) {
      const auto h = test::sine(f0 * k, kRate, kRate, 0.3 / k);
      for (std::size_t i = 0; i < x.size(); ++i) x[i] += h[i];
    }
    const Features f = analyze(makeSignal(x), raw());
    for (std::size_t t = 1; t + 1 < f.size(); ++t) {
      ASSERT_NEAR(f.pitchHz[t], f0, f0 * 0.03) << "f0 " << f0 << " frame " << t;
    }
  }
  const Features noise = analyze(makeSignal(test::noise(kRate, 0.1, 77)), raw());
  std::size_t voiced = 0;
  for (const float p : noise.pitchHz) voiced += p > 0.0f;
  EXPECT_LT(double(voiced), 0.05 * double(noise.size()));
  const Features silence = analyze(makeSignal(std::vector<float>(kRate, 0.0f)));
  for (const float p : silence.pitchHz) ASSERT_EQ(p, 0.0f);
}

TEST(Features, OnsetFluxPeaksAtTheOnset) {
  constexpr std::size_t kOnset = 8000;  // 0.5 s
  std::vector<float> x(kRate, 0.0f);
  const auto tone = test::sine(440, kRate, kRate - kOnset, 0.3);
  std::copy(tone.begin(), tone.end(), x.begin() + kOnset);
  const Features f = analyze(makeSignal(x));
  const auto peak = std::size_t(std::max_element(f.flux.begin(), f.flux.end()) - f.flux.begin());
  EXPECT_NEAR(f.timeSec(peak), 0.5, 0.025);
  EXPECT_EQ(f.flux[f.frameAt(0.25)], 0.0f);
}

// fluxOfFrames gives analyze()'s flux bit for bit, for any frames in any order (the first and
// last included, with the high-pass on and a range that starts mid-signal), and analyze without
// the flux leaves every other feature as it was.
TEST(Features, FluxOfFramesIsTheAnalysisFlux) {
  std::vector<float> x = test::noise(3 * kRate, 0.05, 4321);
  const auto tone = test::sine(220, kRate, kRate, 0.4);
  for (std::size_t i = 0; i < tone.size(); ++i) x[kRate + i] += tone[i];
  const Signal sig = makeSignal(x);
  for (const double start : {0.0, 0.73}) {
    FeatureOptions options;
    options.compactVoicingFft = true;
    const Features full = analyze(sig, options, start, 2.9);
    options.flux = false;
    const Features without = analyze(sig, options, start, 2.9);
    EXPECT_TRUE(without.flux.empty());
    EXPECT_EQ(without.energyDb, full.energyDb);
    EXPECT_EQ(without.lowBandDb, full.lowBandDb);
    EXPECT_EQ(without.highBandDb, full.highBandDb);
    EXPECT_EQ(without.voicing, full.voicing);
    EXPECT_EQ(without.pitchHz, full.pitchHz);
    EXPECT_EQ(without.zcr, full.zcr);
    const std::vector<std::size_t> frames = {full.size() - 1, 0, 1, 2, 97, 98, 98, 150, 40};
    const std::vector<float> flux = fluxOfFrames(sig, options, frames, start, 2.9);
    ASSERT_EQ(flux.size(), frames.size());
    for (std::size_t i = 0; i < frames.size(); ++i) {
      EXPECT_EQ(flux[i], full.flux[frames[i]]) << "frame " << frames[i] << " from " << start << " s";
    }
    EXPECT_THROW(fluxOfFrames(sig, options, {full.size()}, start, 2.9), InvalidArgument);
  }
}

TEST(Features, RangeIsAnalysedWithAbsoluteTimes) {
  std::vector<float> x(2 * kRate, 0.0f);
  const auto tone = test::sine(300, kRate, kRate, 0.5);
  std::copy(tone.begin(), tone.end(), x.begin() + kRate);  // tone in the second second
  const Features f = analyze(makeSignal(x), {}, 0.5, 1.5);
  EXPECT_DOUBLE_EQ(f.startSec, 0.5);
  EXPECT_LT(f.energyDb[f.frameAt(0.7)], -90);
  EXPECT_GT(f.energyDb[f.frameAt(1.3)], -10);
  EXPECT_NEAR(f.timeSec(f.size() - 1), 1.5 - 0.0125, 0.011);
}

TEST(Features, BadOptions) {
  const Signal s = makeSignal(std::vector<float>(1000, 0.0f));
  FeatureOptions o;
  o.hopMs = 0;
  EXPECT_THAT([&] { (void)analyze(s, o); },
              ::testing::ThrowsMessage<InvalidArgument>(::testing::HasSubstr("frameMs and hopMs must be positive")));
  EXPECT_THAT([&] { (void)analyze(s, {}, 0.5, 0.2); },
              ::testing::ThrowsMessage<InvalidArgument>(::testing::HasSubstr("analysis range 0.500000-0.200000 s is outside the signal")));
  EXPECT_THAT([&] { (void)analyze(s, {}, 2.0); },
              ::testing::ThrowsMessage<InvalidArgument>(::testing::HasSubstr("analysis range 2.000000-")));
}

// The rumble filter is a 2nd-order Butterworth high-pass: |H(f)|² = f⁴ / (f⁴ + fc⁴), so
// -3.01 dB at fc, -19.1 dB one and a half octaves below (fc/3), ~0 dB far above.
class HighPassTest : public ::testing::TestWithParam<double> {};

TEST_P(HighPassTest, ButterworthMagnitude) {
  constexpr double kCutoffHz = 60.0;
  const double f = GetParam();
  auto x = test::sine(f, kRate, 4 * kRate, 0.5);
  highPassInPlace(x, kRate, kCutoffHz);
  const double gainDb = 20 * std::log10(test::rms(x, 2 * kRate, 4 * kRate) / (0.5 / std::sqrt(2.0)));
  const double expected = 10 * std::log10(std::pow(f, 4) / (std::pow(f, 4) + std::pow(kCutoffHz, 4)));
  EXPECT_NEAR(gainDb, expected, 0.1) << f << " Hz";
}

INSTANTIATE_TEST_SUITE_P(Frequencies, HighPassTest, ::testing::Values(20.0, 30.0, 60.0, 120.0, 1000.0));

TEST(HighPass, RemovesDcOffset) {
  auto x = test::sine(300, kRate, kRate, 0.2);
  for (auto& v : x) v += 0.4f;
  highPassInPlace(x, kRate, 60.0);
  const double mean = std::accumulate(x.begin() + kRate / 2, x.end(), 0.0) / (kRate / 2);
  EXPECT_NEAR(mean, 0.0, 1e-3);
  // analyze() applies it by default: energy of a DC-offset tone is that of the tone alone.
  auto y = test::sine(300, kRate, kRate, 0.2);
  for (auto& v : y) v += 0.4f;
  const Features f = analyze(makeSignal(y));
  EXPECT_NEAR(meanOf(f.energyDb, 50, f.size()), 10 * std::log10(0.02), 0.2);
}

// HighPass::run gives the sample-by-sample filter's values bit for bit, in blocks, in place,
// and with a stretch whose output is dropped (nullptr) in between.
TEST(HighPass, RunIsTheSampleBySampleFilter) {
  const std::vector<float> x = test::noise(5000, 0.3, 555);
  HighPass one(kRate, 60.0);
  std::vector<float> want(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) want[i] = one(x[i]);
  HighPass blocks(kRate, 60.0);
  std::vector<float> got(x.size(), -7.0f);
  blocks.run(x.data(), got.data(), 1000);
  blocks.run(x.data() + 1000, nullptr, 1234);
  std::vector<float> rest(x.begin() + 2234, x.end());
  blocks.run(rest.data(), rest.data(), rest.size());
  for (std::size_t i = 0; i < 1000; ++i) ASSERT_EQ(got[i], want[i]) << i;
  for (std::size_t i = 1000; i < 2234; ++i) ASSERT_EQ(got[i], -7.0f) << i;
  for (std::size_t i = 0; i < rest.size(); ++i) ASSERT_EQ(rest[i], want[2234 + i]) << i;
}

TEST(HighPass, RejectsCutoffOutsideTheBand) {
  std::vector<float> x(10);
  EXPECT_THAT([&] { (void)highPassInPlace(x, kRate, 0.0); },
              ::testing::ThrowsMessage<InvalidArgument>(::testing::HasSubstr("high-pass cutoff must be in (0, ")));
  EXPECT_THAT([&] { (void)highPassInPlace(x, kRate, 9000.0); },
              ::testing::ThrowsMessage<InvalidArgument>(::testing::HasSubstr(") Hz, got 9000")));
}

}  // namespace
}  // namespace speaku2::audio
