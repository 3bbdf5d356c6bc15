// The energy aligner on real speech: LJ Speech clips bundled in test_audio/ (public domain,
// labels: MFA alignments as distributed with FastSpeech2, MIT), scored against their word labels
// with stated tolerances, plus the invariants every aligner output must keep.
#include "speaku2/align/energy_aligner.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "align_fixture.hpp"
#include "speaku2/audio/signal.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/phonemizer.hpp"
#include "speaku2/core/script.hpp"

using ::testing::HasSubstr;

namespace speaku2::align {
namespace {
using namespace testing;

/// Mean absolute error over word starts and ends a bundled clip must stay under, ms. The dev-set
/// mean is about 42 ms (docs/energy-aligner.md); single clips vary, so the bound is looser.
constexpr double kMaxMeanErrorMs = 60.0;
/// No single boundary further off than this, ms.
constexpr double kMaxBoundaryErrorMs = 300.0;
/// Edges of a sub-range alignment against the labels, seconds. The final "modern" of LJ001-0002
/// decays into the pause and is measured 100 ms short (the same without a range).
constexpr double kRangeEdgeToleranceSec = 0.12;
/// A word starting with a stop starts at its closure: the label's start within this, ms.
constexpr double kStopStartToleranceMs = 60.0;

class EnergyAlignerOnLj : public ::testing::TestWithParam<std::string> {};

TEST_P(EnergyAlignerOnLj, WordsLandWhereTheLabelsSay) {
  const std::string stem = GetParam();
  Prepared p = prepare(stem);
  const auto chart = EnergyAligner().align(p.input);
  expectInvariants(chart, p.input.words.size(), 0.0, p.signal.durationSec());
  const auto labels = readLabels(testAudio(stem + ".words.tsv"));
  ASSERT_EQ(labels.size(), chart.words.size()) << "the script and the labels must have the same words";
  double sum = 0.0;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    ASSERT_EQ(labelSpelling(chart.words[i].text), labelSpelling(labels[i].word));
    const double es = std::abs(chart.words[i].startSec - labels[i].startSec) * 1000.0;
    const double ee = std::abs(chart.words[i].endSec - labels[i].endSec) * 1000.0;
    EXPECT_LE(es, kMaxBoundaryErrorMs) << labels[i].word << " start";
    EXPECT_LE(ee, kMaxBoundaryErrorMs) << labels[i].word << " end";
    sum += es + ee;
  }
  EXPECT_LE(sum / double(2 * labels.size()), kMaxMeanErrorMs) << stem;
}

INSTANTIATE_TEST_SUITE_P(Bundled, EnergyAlignerOnLj,
                         ::testing::Values("LJ001-0001", "LJ001-0002", "LJ001-0003"),
                         [](const auto& tpi) {
                           std::string n = tpi.param;
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

TEST(EnergyAligner, StopInitialWordsStartAtTheirClosure) {
  // LJ001-0002 "in being comparatively modern": "being" (B) and "comparatively" (K) start with
  // a stop; the labels put the start at the closure, before the burst.
  Prepared p = prepare("LJ001-0002");
  const auto chart = EnergyAligner().align(p.input);
  const auto labels = readLabels(testAudio("LJ001-0002.words.tsv"));
  ASSERT_EQ(chart.words.size(), labels.size());
  int checked = 0;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const auto& slots = p.input.pronunciations[i].slots;
    if (slots.empty()) continue;
    const std::string first(core::toArpabet(slots.front().phoneme));
    if (first != "P" && first != "B" && first != "T" && first != "D" && first != "K" && first != "G") continue;
    ++checked;
    EXPECT_NEAR(chart.words[i].startSec, labels[i].startSec, kStopStartToleranceMs / 1000.0) << labels[i].word;
  }
  EXPECT_EQ(checked, 2);
}

TEST(EnergyAligner, RangeIsRespectedAndTimesStayAbsolute) {
  // The acoustic aligner's fallback: align the last three words of LJ001-0002 inside the range
  // the labels give them (plus margins); every time stays inside the range.
  Prepared p = prepare("LJ001-0002");
  const auto labels = readLabels(testAudio("LJ001-0002.words.tsv"));
  AlignInput in = p.input;
  in.words.erase(in.words.begin());
  in.pronunciations.erase(in.pronunciations.begin());
  in.rangeStartSec = labels[1].startSec - 0.05;
  in.rangeEndSec = std::min(p.signal.durationSec(), labels.back().endSec + 0.1);
  const auto chart = EnergyAligner().align(in);
  expectInvariants(chart, in.words.size(), in.rangeStartSec, in.rangeEndSec);
  EXPECT_NEAR(chart.words.front().startSec, labels[1].startSec, kRangeEdgeToleranceSec);
  EXPECT_NEAR(chart.words.back().endSec, labels.back().endSec, kRangeEdgeToleranceSec);
}

TEST(EnergyAligner, SilenceIsNoSpeechFound) {
  audio::Signal s;
  s.samples.assign(audio::kAnalysisRateHz * 2, 0.0f);
  AlignInput in;
  in.signal = &s;
  in.words = core::tokenizeScript("hello there", "script");
  for (const auto& w : in.words) in.pronunciations.push_back(phonemizer().pronounce(w.text));
  in.sourceName = "silent.wav";
  try {
    EnergyAligner().align(in);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("silent.wav: no speech found")) << e.what();
  }
}

TEST(EnergyAligner, ClippedRecordingWithoutSpeechSaysItIsClipped) {
  // A 440 Hz tone driven far past full scale: steady, so no speech, and the message says why
  // the level is flat and what to do.
  audio::Signal s;
  s.samples.resize(audio::kAnalysisRateHz * 2);
  for (std::size_t i = 0; i < s.samples.size(); ++i) {
    s.samples[i] = std::clamp(20.0f * float(std::sin(2.0 * M_PI * 440.0 * double(i) / audio::kAnalysisRateHz)),
                              -1.0f, 1.0f);
  }
  AlignInput in;
  in.signal = &s;
  in.words = core::tokenizeScript("hello there", "script");
  for (const auto& w : in.words) in.pronunciations.push_back(phonemizer().pronounce(w.text));
  in.sourceName = "hot.wav";
  try {
    EnergyAligner().align(in);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_THAT(m, HasSubstr("hot.wav: no speech found (")) << m;
    EXPECT_THAT(m, HasSubstr("% of its samples are at full scale: the recording is clipped); export it again at a lower level")) << m;
  }
  EXPECT_NEAR(audio::fullScaleShare(s), 0.96, 0.03);
  EXPECT_EQ(audio::fullScaleShare(s, 0.5, 0.5), 0.0) << "empty range";
}

TEST(EnergyAligner, ScriptFarTooLongSaysHowManyWordsDoNotFit) {
  Prepared p = prepare("LJ001-0002");
  std::string many;
  for (int i = 0; i < 60; ++i) many += "comparatively ";
  p.input.words = core::tokenizeScript(many, "long.txt");
  p.input.pronunciations.clear();
  for (const auto& w : p.input.words) p.input.pronunciations.push_back(phonemizer().pronounce(w.text));
  try {
    EnergyAligner().align(p.input);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_THAT(m, HasSubstr("much longer than the speech")) << m;
    EXPECT_THAT(m, HasSubstr("words could not be placed")) << m;
  }
}

TEST(EnergyAligner, RobustToDcRumbleAndClippingOnRealSpeech) {
  // The same clip with a DC offset, 25 Hz rumble louder than the speech and 3x gain hard-clipped:
  // the mean error stays within the tolerance.
  Prepared p = prepare("LJ001-0001");
  for (std::size_t i = 0; i < p.signal.samples.size(); ++i) {
    const double t = double(i) / p.signal.sampleRateHz;
    const double x = 3.0 * p.signal.samples[i] + 0.2 + 0.4 * std::sin(2.0 * 3.141592653589793 * 25.0 * t);
    p.signal.samples[i] = float(std::clamp(x, -1.0, 1.0));
  }
  const auto chart = EnergyAligner().align(p.input);
  expectInvariants(chart, p.input.words.size(), 0.0, p.signal.durationSec());
  const auto labels = readLabels(testAudio("LJ001-0001.words.tsv"));
  ASSERT_EQ(labels.size(), chart.words.size());
  double sum = 0.0;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    sum += std::abs(chart.words[i].startSec - labels[i].startSec) + std::abs(chart.words[i].endSec - labels[i].endSec);
  }
  EXPECT_LE(sum / double(2 * labels.size()) * 1000.0, kMaxMeanErrorMs);
}

}  // namespace
}  // namespace speaku2::align
