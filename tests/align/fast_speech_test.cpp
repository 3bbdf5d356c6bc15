// "auto"'s second try for fast speech (fast_speech.hpp) on test_audio/espeak_fast.wav: eSpeak NG
// at 260 words per minute ("Peter Piper picked ..." twice over), word times from the
// synthesizer's own events. The acoustic aligner alone rejects it as not the recording's
// script; auto aligns it near the labels and says why; a script of the same length that is not
// the recording's is still rejected. Needs Debian's pocketsphinx-en-us (skipped without it).
#include "speaku2/align/fast_speech.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "align_fixture.hpp"
#include "speaku2/align/acoustic_aligner.hpp"
#include "speaku2/align/factory.hpp"
#include "speaku2/core/durations.hpp"

using ::testing::HasSubstr;

namespace speaku2::align {
namespace {
using namespace testing;

/// The target for synthetic speech at 200-300 words per minute: mean word boundary
/// error under 30 ms (this take: 16 ms).
constexpr double kMaxMeanErrorMs = 30.0;

std::string scriptFitErrorOf(const Aligner& aligner, const AlignInput& input) {
  try {
    aligner.align(input);
  } catch (const ScriptFitError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no ScriptFitError";
  return "";
}

TEST(FastSpeech, AutoAlignsTheTakeTheAcousticChecksReject) {
  if (!AcousticAligner::modelInstalled()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  const Prepared p = prepare("espeak_fast");
  EXPECT_LT(speechRateRatio(p.input), 0.9) << "the take must be fast for its script";
  EXPECT_THAT(scriptFitErrorOf(*makeAligner("acoustic"), p.input),
              HasSubstr("the recording does not seem to match the script"));

  const auto aligner = makeAligner("auto");
  const core::TimingChart chart = aligner->align(p.input);
  expectInvariants(chart, p.input.words.size(), 0.0, p.signal.durationSec());
  const auto labels = readLabels(testAudio("espeak_fast.words.tsv"));
  ASSERT_EQ(labels.size(), chart.words.size());
  double sum = 0.0;
  std::size_t flagged = 0;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    EXPECT_EQ(labelSpelling(chart.words[i].text), labelSpelling(labels[i].word));
    sum += std::abs(chart.words[i].startSec - labels[i].startSec) + std::abs(chart.words[i].endSec - labels[i].endSec);
    flagged += chart.words[i].flagged;
  }
  EXPECT_LT(sum / double(2 * labels.size()) * 1000.0, kMaxMeanErrorMs);
  EXPECT_LE(flagged, 2u) << "flags mark where the two passes disagree, not the whole take";
  EXPECT_THAT(aligner->lastNote(), HasSubstr("fast speech: the speech is 1.6 times as fast as usual"));
  EXPECT_THAT(aligner->lastNote(), HasSubstr("kept the acoustic result"));
  EXPECT_EQ(aligner->name(), "acoustic");

  // The same aligner on a take it aligns at the first try says nothing.
  const Prepared lj = prepare("LJ001-0002");
  aligner->align(lj.input);
  EXPECT_EQ(aligner->lastNote(), "");
}

TEST(FastSpeech, AnotherScriptOfTheSameLengthIsStillRejected) {
  if (!AcousticAligner::modelInstalled()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // LJ001-0003 (24 words, 9.7 s) with LJ001-0001's script (27 words, 9.7 s).
  const Prepared p = prepare("LJ001-0003", readText(testAudio("LJ001-0001.txt")));
  const std::string m = scriptFitErrorOf(*makeAligner("auto"), p.input);
  EXPECT_THAT(m, HasSubstr("LJ001-0003.wav: the recording does not seem to match the script")) << m;
  // Taken as fast speech whatever its rate, the two passes disagree.
  FastSpeechOptions always;
  always.fastBelowRatio = 100.0;
  AcousticOptions lenient;
  lenient.mismatchErrorShare = 0.0;
  lenient.squeezedErrorShare = 0.0;
  const FastSpeechRetry retry(makeAligner("acoustic"), makeAcousticAligner({}, lenient), makeAligner("energy"),
                              always);
  const std::string again = scriptFitErrorOf(retry, p.input);
  EXPECT_THAT(again, HasSubstr("LJ001-0003.wav: the recording does not seem to match the script")) << again;
  EXPECT_THAT(again, HasSubstr("; aligned again as fast speech (")) << again;
  EXPECT_THAT(again, HasSubstr("the acoustic and energy passes disagree by")) << again;
}

TEST(FastSpeech, NeedsAllThreeAligners) {
  try {
    FastSpeechRetry retry(makeAligner("energy"), nullptr, makeAligner("energy"));
    FAIL() << "no InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "align: FastSpeechRetry needs a primary, a lenient and an energy aligner");
  }
}

TEST(FastSpeech, TheRateIsMeasuredWithTheScriptLanguagesDurations) {
  // An Italian take (festival's Italian voice), read by the Italian rules: its expected length
  // is the Italian duration table's, not the English one's.
  Prepared p = prepare("it_lp_r10_01");
  core::PhonemizerOptions o;
  o.language = "it";
  const core::Phonemizer italian(o);
  p.input.pronunciations.clear();
  for (const auto& w : p.input.words) p.input.pronunciations.push_back(italian.pronounce(w.text));
  double expectedIt = 0.0, expectedEn = 0.0;
  const core::DurationModel it("it"), en("en");
  for (const auto& pron : p.input.pronunciations) {
    expectedIt += it.expectedWordSec(pron);
    expectedEn += en.expectedWordSec(pron);
  }
  ASSERT_GT(std::abs(expectedIt - expectedEn), 0.05 * expectedEn) << "the two tables must differ here";

  p.input.language = "it";
  const double ratioIt = speechRateRatio(p.input);
  p.input.language = "en";
  const double ratioEn = speechRateRatio(p.input);
  // Same speech measured, so ratio * expected length is the speech time either way.
  EXPECT_NEAR(ratioIt * expectedIt, ratioEn * expectedEn, 1e-9);
  EXPECT_NE(ratioIt, ratioEn);
}

}  // namespace
}  // namespace speaku2::align
