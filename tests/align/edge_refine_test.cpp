// Edges next to silence (edge_refine.hpp) on signals made here with known edges: a vowel-like
// harmonic tone, a final stop's closure and release, a final fricative's tail, breath after
// the line, a lip smack before it, and added noise. The rules are the shipped ones
// (core/data/edges/en.tsv); tolerances are stated per case.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "edge_refine.hpp"
#include "speaku2/core/error.hpp"

namespace speaku2::align::detail {
namespace {

constexpr int kRate = 16000;
constexpr double kPi = 3.14159265358979323846;

/// `sec` of silence (zeros) at 16 kHz.
audio::Signal silence(double sec) {
  audio::Signal s;
  s.sampleRateHz = kRate;
  s.samples.assign(std::size_t(sec * kRate), 0.0f);
  return s;
}

/// Adds a vowel-like sound (harmonics of 120 Hz, falling 6 dB per harmonic, peak `amp`) over
/// [a, b), with 5 ms raised-cosine ramps.
void addVowel(audio::Signal& s, double a, double b, double amp) {
  for (std::size_t i = std::size_t(a * kRate); i < std::size_t(b * kRate) && i < s.samples.size(); ++i) {
    const double t = double(i) / kRate;
    const double ramp = std::min({1.0, (t - a) / 0.005, (b - t) / 0.005});
    double v = 0.0;
    for (int h = 1; h <= 20; ++h) v += std::pow(0.5, h - 1) * std::sin(2 * kPi * 120.0 * h * t);
    s.samples[i] += float(amp * 0.5 * (1 - std::cos(kPi * std::max(0.0, ramp))) * v);
  }
}

/// Adds white noise of RMS `rms` over [a, b); `highOnly`: first-differenced (a tilt towards
/// high frequencies, like frication or a burst).
void addNoise(audio::Signal& s, double a, double b, double rms, bool highOnly, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  double prev = 0.0;
  for (std::size_t i = std::size_t(a * kRate); i < std::size_t(b * kRate) && i < s.samples.size(); ++i) {
    const double x = n(rng);
    s.samples[i] += float(rms * (highOnly ? (x - prev) / std::sqrt(2.0) : x));
    prev = x;
  }
}

core::TimedWord word(double a, double b) {
  core::TimedWord w;
  w.text = "w";
  w.startSec = a;
  w.endSec = b;
  return w;
}

/// Refines one word whose first and last phones are given, decoder times [a, b).
core::TimedWord refineOne(const audio::Signal& s, double a, double b, const std::string& first,
                          const std::string& last) {
  std::vector<core::TimedWord> words = {word(a, b)};
  const double mid = 0.5 * (a + b);
  std::vector<core::TimedPhone> phones = {{first, a, mid, 0, 1.0}, {last, mid, b, 0, 1.0}};
  const auto& rules = defaultEdgeRules();
  refineSilenceEdges(EdgeTracks::of(s, rules), rules, words, phones, {true});
  return words[0];
}

TEST(EdgeRefine, VowelEdgesMoveOutOfTheSilenceTheDecoderGaveTheWord) {
  auto s = silence(1.0);
  addVowel(s, 0.30, 0.60, 0.3);
  // The decoder stretched the word 40 ms over the silence on each side.
  const auto w = refineOne(s, 0.26, 0.64, "AH", "AH");
  EXPECT_NEAR(w.startSec, 0.30, 0.010);
  EXPECT_NEAR(w.endSec, 0.60, 0.010);
}

TEST(EdgeRefine, AFinalStopsReleaseBelongsToTheWord) {
  // Vowel to 0.50 s, 60 ms closure, a 12 ms burst at 0.56 s: the word ends after the burst,
  // not at the vowel's end.
  auto s = silence(1.0);
  addVowel(s, 0.30, 0.50, 0.3);
  addNoise(s, 0.56, 0.572, 0.05, true, 1);
  const auto w = refineOne(s, 0.30, 0.52, "AH", "T");
  // Frames of 8 ms every 2 ms: an edge is found to within about half a frame.
  EXPECT_NEAR(w.endSec, 0.572, 0.010);
}

TEST(EdgeRefine, AFinalFricativesTailBelongsToTheWord) {
  // Vowel to 0.50 s, then 150 ms of frication 20 dB below the vowel: the decoder's end at
  // 0.60 s (in the tail: the full band has fallen below the word's level there) moves out to
  // the tail's end.
  auto s = silence(1.0);
  addVowel(s, 0.30, 0.50, 0.3);
  addNoise(s, 0.50, 0.65, 0.02, true, 2);
  const auto w = refineOne(s, 0.30, 0.60, "AH", "S");
  EXPECT_NEAR(w.endSec, 0.65, 0.010);
}

TEST(EdgeRefine, BreathAfterTheLineIsNotPartOfTheWord) {
  // A vowel to 0.60 s, 80 ms of silence, then 250 ms of breath 30 dB below the vowel; the
  // decoder stretched the word over half of the breath.
  auto s = silence(1.2);
  addVowel(s, 0.30, 0.60, 0.3);
  addNoise(s, 0.68, 0.93, 0.006, false, 3);
  const auto w = refineOne(s, 0.30, 0.66, "AH", "AH");
  EXPECT_NEAR(w.endSec, 0.60, 0.010);
}

TEST(EdgeRefine, ALipSmackBeforeTheLineIsNotItsStart) {
  // A 2 ms click 60 ms before the vowel, inside the decoder's word.
  auto s = silence(1.0);
  addNoise(s, 0.24, 0.242, 0.1, true, 4);
  addVowel(s, 0.30, 0.60, 0.3);
  const auto w = refineOne(s, 0.23, 0.60, "M", "AH");
  EXPECT_NEAR(w.startSec, 0.30, 0.010);
}

/// Adds a voice bar: a 120 Hz tone (no energy above 3 kHz) of peak `amp` over [a, b).
void addVoiceBar(audio::Signal& s, double a, double b, double amp) {
  for (std::size_t i = std::size_t(a * kRate); i < std::size_t(b * kRate) && i < s.samples.size(); ++i) {
    s.samples[i] += float(amp * std::sin(2 * kPi * 120.0 * double(i) / kRate));
  }
}

TEST(EdgeRefine, AnInitialStopStartsFromItsBurstNotItsVoiceBar) {
  // "Bob": 50 ms of voice bar (the closure of a voiced stop, 20 dB below the vowel, nothing in
  // the high band), the release at 0.30 s (a 10 ms burst), the vowel from 0.31 s. The start is
  // the burst's time plus the stop rule's offset (its silent closure), not the voice bar's
  // onset: the walk over the full band alone would start the word at 0.25 s.
  auto s = silence(1.0);
  addVoiceBar(s, 0.25, 0.30, 0.03);
  addNoise(s, 0.30, 0.31, 0.05, true, 6);
  addVowel(s, 0.31, 0.60, 0.3);
  const auto& rule = *defaultEdgeRules().rule("B", true);
  ASSERT_TRUE(rule.burst);
  const auto w = refineOne(s, 0.22, 0.60, "B", "AH");
  EXPECT_NEAR(w.startSec, 0.30 + rule.offsetMs / 1000.0, 0.006);
  // Without a voice bar (a voiceless stop after silence) the same.
  auto q = silence(1.0);
  addNoise(q, 0.30, 0.31, 0.05, true, 7);
  addNoise(q, 0.31, 0.35, 0.01, true, 8);  // aspiration
  addVowel(q, 0.35, 0.60, 0.3);
  EXPECT_NEAR(refineOne(q, 0.22, 0.60, "P", "AH").startSec, 0.30 + rule.offsetMs / 1000.0, 0.006);
}

TEST(EdgeRefine, EdgesHoldInNoiseAt20DbSnr) {
  // White noise 20 dB below the vowel's RMS over the whole take.
  auto s = silence(1.2);
  addVowel(s, 0.40, 0.80, 0.3);
  double sumSq = 0.0;
  for (std::size_t i = std::size_t(0.4 * kRate); i < std::size_t(0.8 * kRate); ++i) sumSq += s.samples[i] * s.samples[i];
  const double rms = std::sqrt(sumSq / (0.4 * kRate));
  addNoise(s, 0.0, 1.2, rms / 10.0, false, 5);
  const auto w = refineOne(s, 0.34, 0.86, "AH", "AH");
  EXPECT_NEAR(w.startSec, 0.40, 0.025);
  EXPECT_NEAR(w.endSec, 0.80, 0.025);
}

TEST(EdgeRefine, ADecayIntoNoiseEndsWhereItWouldInQuiet) {
  // A vowel whose level falls 40 dB in 30 ms after 0.80 s (a voice dying away), alone and
  // under white noise 20 dB below it. In noise the decay sinks under the floor early; the
  // edge goes on along the decay's slope (extrapolate_*, at most 10 ms) to end within 8 ms of
  // the quiet take's (without it: 16 ms before).
  auto clean = silence(1.2);
  addVowel(clean, 0.40, 0.84, 0.3);
  for (std::size_t i = std::size_t(0.80 * kRate); i < clean.samples.size(); ++i) {
    clean.samples[i] *= float(std::pow(10.0, -(double(i) / kRate - 0.80) * (40.0 / 0.030) / 20.0));
  }
  double sumSq = 0.0;
  for (std::size_t i = std::size_t(0.4 * kRate); i < std::size_t(0.8 * kRate); ++i) sumSq += clean.samples[i] * clean.samples[i];
  auto noisy = clean;
  addNoise(noisy, 0.0, 1.2, std::sqrt(sumSq / (0.4 * kRate)) / 10.0, false, 9);
  const double quietEnd = refineOne(clean, 0.40, 0.90, "AH", "AH").endSec;
  EXPECT_NEAR(refineOne(noisy, 0.40, 0.90, "AH", "AH").endSec, quietEnd, 0.008);
}

TEST(EdgeRefine, ConnectedBoundariesAndOtherWordsStay) {
  // Two words that touch at 0.45 s, a locked third after a pause: only the pause edges of
  // the movable words move; order and non-overlap hold.
  auto s = silence(1.4);
  addVowel(s, 0.30, 0.60, 0.3);
  addVowel(s, 0.90, 1.10, 0.3);
  std::vector<core::TimedWord> words = {word(0.26, 0.45), word(0.45, 0.66), word(0.85, 1.15)};
  std::vector<core::TimedPhone> phones = {{"AH", 0.26, 0.45, 0, 1.0}, {"AH", 0.45, 0.66, 1, 1.0},
                                          {"AH", 0.85, 1.15, 2, 1.0}};
  const auto& rules = defaultEdgeRules();
  refineSilenceEdges(EdgeTracks::of(s, rules), rules, words, phones, {true, true, false});
  EXPECT_NEAR(words[0].startSec, 0.30, 0.010);
  EXPECT_EQ(words[0].endSec, 0.45);
  EXPECT_EQ(words[1].startSec, 0.45);
  EXPECT_NEAR(words[1].endSec, 0.60, 0.010);
  EXPECT_EQ(words[2].startSec, 0.85);
  EXPECT_EQ(words[2].endSec, 1.15);
  fitPhonesToWords(words, phones, {true, true, false});
  EXPECT_EQ(phones[0].startSec, words[0].startSec);
  EXPECT_EQ(phones[1].endSec, words[1].endSec);
  EXPECT_EQ(phones[2].startSec, 0.85);
}

/// Two words the decoder put together at `boundary`: [0.26, boundary] and [boundary, 1.05].
std::vector<core::TimedWord> refinePair(const audio::Signal& s, double boundary, const std::string& secondFirst) {
  std::vector<core::TimedWord> words = {word(0.26, boundary), word(boundary, 1.05)};
  std::vector<core::TimedPhone> phones = {{"AH", 0.26, boundary, 0, 1.0}, {secondFirst, boundary, 1.05, 1, 1.0}};
  const auto& rules = defaultEdgeRules();
  refineSilenceEdges(EdgeTracks::of(s, rules), rules, words, phones, {true, true});
  return words;
}

TEST(EdgeRefine, APauseTheDecoderRanAcrossGetsItsTwoEdges) {
  // 150 ms of silence between two vowels; the decoder put both words together inside it.
  auto s = silence(1.3);
  addVowel(s, 0.30, 0.55, 0.3);
  addVowel(s, 0.70, 1.00, 0.3);
  const auto words = refinePair(s, 0.60, "AH");
  EXPECT_NEAR(words[0].endSec, 0.55, 0.010);
  EXPECT_NEAR(words[1].startSec, 0.70, 0.010);
}

TEST(EdgeRefine, AStopsSilentClosureIsNoHiddenPause) {
  // 80 ms of silence before a word that starts with a stop is its closure, not a pause: the
  // boundary stays where the decoder put it.
  auto s = silence(1.3);
  addVowel(s, 0.30, 0.55, 0.3);
  addNoise(s, 0.63, 0.645, 0.05, true, 6);
  addVowel(s, 0.645, 1.00, 0.3);
  const auto words = refinePair(s, 0.58, "T");
  EXPECT_EQ(words[0].endSec, 0.58);
  EXPECT_EQ(words[1].startSec, 0.58);
}

TEST(EdgeRefine, QuietSpeechInATakeWithoutSilenceIsNoHiddenPause) {
  // No silence at all: speech 30 dB down between two loud words is no pause, though it is at
  // the take's 10th percentile.
  auto s = silence(1.1);
  addVowel(s, 0.0, 0.50, 0.3);
  addVowel(s, 0.50, 0.62, 0.01);
  addVowel(s, 0.62, 1.1, 0.3);
  std::vector<core::TimedWord> words = {word(0.0, 0.56), word(0.56, 1.1)};
  std::vector<core::TimedPhone> phones = {{"AH", 0.0, 0.56, 0, 1.0}, {"AH", 0.56, 1.1, 1, 1.0}};
  const auto& rules = defaultEdgeRules();
  const auto tracks = EdgeTracks::of(s, rules);
  EXPECT_FALSE(hiddenGap(tracks, rules, words[0], words[1], "AH", "AH").has_value());
}

TEST(EdgeRefine, SilenceOnlyLeavesTheWordAsItWas) {
  const auto s = silence(1.0);
  const auto w = refineOne(s, 0.30, 0.60, "AH", "AH");
  EXPECT_EQ(w.startSec, 0.30);
  EXPECT_EQ(w.endSec, 0.60);
}

TEST(EdgeRefine, ShippedRulesCoverEveryPhoneBothWays) {
  const auto& rules = defaultEdgeRules();
  for (const char* ph : {"P", "B", "T", "D", "K", "G", "CH", "JH", "F", "V", "TH", "DH", "S", "Z", "SH", "ZH", "HH",
                         "M", "N", "NG", "L", "R", "W", "Y", "AA", "AE", "AH", "AO", "AW", "AY", "EH", "ER", "EY",
                         "IH", "IY", "OW", "OY", "UH", "UW"}) {
    EXPECT_NE(rules.rule(ph, true), nullptr) << ph;
    EXPECT_NE(rules.rule(ph, false), nullptr) << ph;
  }
}

struct BadRules {
  std::string text;
  std::string message;
};

class EdgeRulesErrors : public ::testing::TestWithParam<BadRules> {};

TEST_P(EdgeRulesErrors, NameTheLineAndTheRule) {
  try {
    parseEdgeRules(GetParam().text, "x.tsv");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), GetParam().message);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Table, EdgeRulesErrors,
    ::testing::Values(
        BadRules{"param\tbogus\t1\n", "edges: x.tsv: line 1: unknown parameter 'bogus'"},
        BadRules{"# c\nparam\thop_ms\tfast\n", "edges: x.tsv: line 2: 'fast' is not a number"},
        BadRules{"param\thop_ms\t50\n", "edges: x.tsv: line 1: value 50 outside [0.5, 10.0]"},
        BadRules{"param\thidden_gap_db\t-1\n", "edges: x.tsv: line 1: value -1 outside [0.0, 30.0]"},
        BadRules{"rule\tvowel\tmiddle\tAA\tfull\t6\t35\t-\t10\t0\t250\t60\t0\n",
                 "edges: x.tsv: line 1: edge 'middle' is neither start nor end"},
        BadRules{"rule\tvowel\tstart\tAA\tfull\t6\t35\t30\t10\t0\t250\t60\t0\n",
                 "edges: x.tsv: line 1: HIGH_PEAK_DB of a full-band rule is '-'"},
        BadRules{"rule\tstop\tstart\tP\thigh\t6\t35\t30\t10\t0\t250\t60\t0\n",
                 "edges: x.tsv: line 1: track 'high' is not full, full+high or burst"},
        BadRules{"rule\tstop\tend\tP\tburst\t6\t35\t30\t10\t0\t250\t60\t0\n",
                 "edges: x.tsv: line 1: track burst is for starts only"},
        BadRules{"rule\tvowel\tstart\tAA\tfull\t6\t35\t-\t10\t0\t250\t60\t0\n"
                 "rule\tother\tstart\tAA IY\tfull\t6\t35\t-\t10\t0\t250\t60\t0\n",
                 "edges: x.tsv: line 2: phone AA has a start rule already"}));

}  // namespace
}  // namespace speaku2::align::detail
