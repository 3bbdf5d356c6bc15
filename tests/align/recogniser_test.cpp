// Recognition without a script (recogniser.hpp) on a bundled LJ Speech clip: the words PocketSphinx
// hears with the en-us language model, in time order inside the audio; a signal at another rate
// and a missing model are refused with their reasons. Needs Debian's pocketsphinx-en-us (skipped
// without it).
#include "speaku2/align/recogniser.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "align_fixture.hpp"

using ::testing::HasSubstr;

namespace speaku2::align {
namespace {
using namespace testing;

const SpeechRecogniser& recogniser() {
  static const SpeechRecogniser r;
  return r;
}

TEST(Recogniser, HearsTheWordsOfAReadSentenceInOrder) {
  if (!SpeechRecogniser::available()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // LJ001-0001: "Printing, in the only sense with which we are at present concerned, differs
  // from most if not from all the arts and crafts represented in the Exhibition" (9.7 s); the
  // model hears all but two of its words right (not "Printing", "concerned").
  const audio::Signal signal = audio::loadAudio(testAudio("LJ001-0001.wav"));
  const auto words = recogniser().recognise(signal);
  const std::string heard = transcriptOf(words);
  EXPECT_THAT(heard, HasSubstr("in the only sense with which we are at present"));
  EXPECT_THAT(heard, HasSubstr("differs from most if not from all the arts and crafts represented in the exhibition"));
  for (std::size_t i = 0; i < words.size(); ++i) {
    EXPECT_LT(words[i].startSec, words[i].endSec) << words[i].text;
    EXPECT_GE(words[i].startSec, 0.0);
    EXPECT_LE(words[i].endSec, signal.durationSec() + 1e-9);
    if (i > 0) {
      EXPECT_GE(words[i].startSec, words[i - 1].endSec - 1e-9) << words[i].text;
    }
  }
}

// The search reading a senone table of each piece (RecogniserOptions::scoreSenones, the
// default) hears the same words at the same times as PocketSphinx scoring the audio itself,
// on two clips joined, so that a second piece reuses the decoder.
TEST(Recogniser, TheSenoneTableGivesTheWordsAndTimesOfTheAudio) {
  if (!SpeechRecogniser::available()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  audio::Signal signal = audio::loadAudio(testAudio("LJ001-0002.wav"));
  const audio::Signal second = audio::loadAudio(testAudio("LJ001-0003.wav"));
  signal.samples.resize(signal.samples.size() + std::size_t(signal.sampleRateHz), 0.0f);  // 1 s pause
  signal.samples.insert(signal.samples.end(), second.samples.begin(), second.samples.end());
  RecogniserOptions fromAudio;
  fromAudio.scoreSenones = false;
  fromAudio.pieceMaxSec = 5.0;  // two pieces or more
  RecogniserOptions fromTable = fromAudio;
  fromTable.scoreSenones = true;
  const auto a = SpeechRecogniser(fromAudio).recognise(signal);
  const auto t = SpeechRecogniser(fromTable).recognise(signal);
  ASSERT_GT(a.size(), 10u);
  ASSERT_EQ(t.size(), a.size()) << transcriptOf(t) << " | " << transcriptOf(a);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(t[i].text, a[i].text) << i;
    EXPECT_EQ(t[i].startSec, a[i].startSec) << a[i].text;
    EXPECT_EQ(t[i].endSec, a[i].endSec) << a[i].text;
  }
}

TEST(Recogniser, SilenceHasNoWords) {
  if (!SpeechRecogniser::available()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  audio::Signal silence;
  silence.sampleRateHz = audio::kAnalysisRateHz;
  silence.samples.assign(std::size_t(audio::kAnalysisRateHz), 0.0f);
  EXPECT_TRUE(recogniser().recognise(silence).empty());
}

TEST(Recogniser, RefusesAnotherRateAndAMissingModel) {
  if (SpeechRecogniser::available()) {
    audio::Signal s;
    s.sampleRateHz = 8000;
    s.samples.assign(8000, 0.0f);
    try {
      recogniser().recognise(s);
      ADD_FAILURE() << "no InvalidArgument";
    } catch (const InvalidArgument& e) {
      EXPECT_STREQ(e.what(), "recognise: signal at 8000 Hz, the model needs 16000 Hz (use loadAudio)");
    }
  }
  RecogniserOptions o;
  o.modelDir = "/nonexistent/en-us";
  EXPECT_FALSE(SpeechRecogniser::available(o));
  try {
    SpeechRecogniser r(o);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "recognise: no PocketSphinx acoustic model at /nonexistent/en-us/mdef; install the "
                           "Debian package pocketsphinx-en-us (scripts/setup.sh), or give the script with --script");
  }
}

}  // namespace
}  // namespace speaku2::align
