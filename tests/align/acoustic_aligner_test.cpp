// The acoustic (PocketSphinx) aligner on real speech: LJ Speech clips bundled in test_audio/
// (public domain; labels: MFA alignments as distributed with FastSpeech2, MIT), scored against
// their word labels with stated tolerances; the per-chunk fallback path (a chunk forced to fail);
// a word the recording does not contain; and the model-missing error. Needs Debian's
// pocketsphinx-en-us (scripts/setup.sh installs it); without it these tests are skipped, not
// passed.
#include "speaku2/align/acoustic_aligner.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "speaku2/align/energy_aligner.hpp"
#include "align_fixture.hpp"
#include "speaku2/audio/signal.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/phonemizer.hpp"
#include "speaku2/core/script.hpp"

using ::testing::HasSubstr;
using ::testing::Not;

namespace speaku2::align {
namespace {
using namespace testing;

/// Mean absolute error over word starts and ends per bundled clip, ms. The LJ dev-set mean is
/// about 22 ms (docs/acoustic-aligner.md); single clips vary, so the bound is looser.
constexpr double kMaxMeanErrorMs = 35.0;
/// Share of word boundaries within 50 ms of the label (dev set: about 92%).
constexpr double kMinWithin50 = 0.85;
/// Chunking small enough that LJ001-0001 (9.7 s, pauses at its commas) becomes several chunks.
constexpr double kSmallChunkTargetSec = 3.0;
constexpr double kSmallChunkMaxSec = 4.0;

bool haveModel() { return AcousticAligner::modelInstalled(); }

/// One aligner (one model load) for the whole test program, as a process would use it.
const AcousticAligner& sharedAligner() {
  static const AcousticAligner a = [] {
    AcousticOptions o;
    o.fallback = std::make_shared<EnergyAligner>();
    return AcousticAligner(o);
  }();
  return a;
}

/// The chart's words against test_audio/<stem>.words.tsv: same words, mean error and share
/// within 50 ms inside the bundled-clip tolerances.
void expectNearLabels(const core::TimingChart& chart, const std::string& stem) {
  const auto labels = readLabels(testAudio(stem + ".words.tsv"));
  ASSERT_EQ(labels.size(), chart.words.size()) << "the script and the labels must have the same words";
  double sum = 0.0;
  std::size_t within = 0;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    ASSERT_EQ(labelSpelling(chart.words[i].text), labelSpelling(labels[i].word));
    for (double e : {std::abs(chart.words[i].startSec - labels[i].startSec) * 1000.0,
                     std::abs(chart.words[i].endSec - labels[i].endSec) * 1000.0}) {
      sum += e;
      within += e <= 50.0;
    }
  }
  EXPECT_LE(sum / double(2 * labels.size()), kMaxMeanErrorMs) << stem;
  EXPECT_GE(double(within) / double(2 * labels.size()), kMinWithin50) << stem;
}

/// The message of the InputError `aligner` throws for `input`; a test failure (and "") when it
/// throws none.
std::string inputErrorOf(const AcousticAligner& aligner, const AlignInput& input) {
  try {
    aligner.align(input);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected InputError";
  return "";
}

class AcousticAlignerOnLj : public ::testing::TestWithParam<std::string> {};

TEST_P(AcousticAlignerOnLj, WordsAndPhonesLandWhereTheLabelsSay) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  const std::string stem = GetParam();
  Prepared p = prepare(stem);
  const auto chart = sharedAligner().align(p.input);
  expectInvariants(chart, p.input.words.size(), 0.0, p.signal.durationSec());
  expectNearLabels(chart, stem);
  for (const auto& w : chart.words) EXPECT_EQ(w.source, core::TimingSource::Acoustic) << w.text;
  // The phone pass gives every word its own phones (more phones than words).
  EXPECT_GT(chart.phones.size(), chart.words.size());
  for (const auto& w : chart.words) EXPECT_FALSE(w.flagged) << w.text << " matches the recording";
}

INSTANTIATE_TEST_SUITE_P(Bundled, AcousticAlignerOnLj,
                         ::testing::Values("LJ001-0001", "LJ001-0002", "LJ001-0003"),
                         [](const auto& tpi) {
                           std::string n = tpi.param;
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

/// LJ001-0001 in several chunks (kSmallChunk...), the second forced to fail, the energy
/// aligner as fallback.
AcousticOptions smallChunksWithChunk1Failed() {
  AcousticOptions o;
  o.chunkTargetSec = kSmallChunkTargetSec;
  o.chunkMaxSec = kSmallChunkMaxSec;
  o.fallback = std::make_shared<EnergyAligner>();
  o.forceFailChunks = {1};
  return o;
}

TEST(AcousticAligner, FailedChunkFallsBackForThatChunkOnly) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  Prepared p = prepare("LJ001-0001");
  AcousticOptions o = smallChunksWithChunk1Failed();
  o.anchorRun = 0;  // no lost-place recovery: that would align the span again without the fallback
  const AcousticAligner a(o);
  const auto chart = a.align(p.input);
  expectInvariants(chart, p.input.words.size(), 0.0, p.signal.durationSec());
  const auto stats = a.lastStats();
  ASSERT_GE(stats.chunks, 3u) << "the clip must be cut into several chunks for this test";
  EXPECT_EQ(stats.fallbackChunks, 1u);
  EXPECT_EQ(stats.anchoredSpans, 0u);
  EXPECT_GE(stats.retriedChunks, 1u) << "a failed chunk is retried with wide beams first";
  std::size_t fallback = 0, acoustic = 0;
  for (const auto& w : chart.words) {
    if (w.source == core::TimingSource::Fallback) ++fallback;
    if (w.source == core::TimingSource::Acoustic) ++acoustic;
    EXPECT_TRUE(w.source == core::TimingSource::Fallback || w.source == core::TimingSource::Acoustic);
  }
  EXPECT_GE(fallback, 1u);
  EXPECT_GE(acoustic, 1u);
  EXPECT_EQ(fallback + acoustic, chart.words.size());
  // The fallback words are one run: the failed chunk's words, nothing else.
  const auto first = std::find_if(chart.words.begin(), chart.words.end(), [](const auto& w) {
    return w.source == core::TimingSource::Fallback;
  });
  const auto past = std::find_if(first, chart.words.end(), [](const auto& w) {
    return w.source != core::TimingSource::Fallback;
  });
  EXPECT_EQ(std::size_t(past - first), fallback);
  EXPECT_NE(first, chart.words.begin()) << "chunk 0 decoded acoustically";
}

TEST(AcousticAligner, LateFallbackChunkFindsItsPlaceAgainFromRecognisedWords) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // As above, with lost-place recovery on (the default): a chunk after the first that needs
  // the energy fallback makes the aligner recognise the span with its script's language model
  // and align it again in pieces cut before runs of words recognised right. The pieces are new
  // chunks (the forced failure was chunk 1 only), so no word needs the fallback any more and
  // the words are as near their labels as a plain alignment's.
  Prepared p = prepare("LJ001-0001");
  AcousticOptions o = smallChunksWithChunk1Failed();
  const AcousticAligner a(o);
  const auto chart = a.align(p.input);
  expectInvariants(chart, p.input.words.size(), 0.0, p.signal.durationSec());
  const auto stats = a.lastStats();
  EXPECT_EQ(stats.fallbackChunks, 1u) << "the first attempt's fallback chunk";
  EXPECT_EQ(stats.anchoredSpans, 1u);
  EXPECT_GE(stats.anchorCuts, 1u);
  for (const auto& w : chart.words) {
    EXPECT_EQ(w.source, core::TimingSource::Acoustic) << w.text;
    EXPECT_GT(w.endSec, w.startSec) << w.text;
  }
  expectNearLabels(chart, "LJ001-0001");
  // Phones: every word's, inside it, once (the first attempt's are gone).
  std::vector<int> phonesOf(chart.words.size(), 0);
  for (const auto& ph : chart.phones) {
    if (ph.wordIndex < 0) continue;
    const auto& w = chart.words[std::size_t(ph.wordIndex)];
    EXPECT_GE(ph.startSec, w.startSec - 1e-9);
    EXPECT_LE(ph.endSec, w.endSec + 1e-9);
    ++phonesOf[std::size_t(ph.wordIndex)];
  }
  for (std::size_t i = 0; i < chart.words.size(); ++i) {
    const auto& slots = p.input.pronunciations[i].slots;
    const auto sounded = std::count_if(slots.begin(), slots.end(), [](const auto& s) { return !s.hold; });
    EXPECT_EQ(phonesOf[i], std::max<long>(1, long(sounded))) << chart.words[i].text;
  }
}

TEST(AcousticAligner, HoarseSpeechInSmallChunksFindsItsPlaceAgain) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // The hoarse MFA speaker (test_audio/mfa_cold_corpus, 25.7 s) in chunks of about 4 s: a
  // chunk takes part of the quiet, hoarse speech for silence, the words after it lag their
  // audio, and without lost-place recovery the last chunk cannot place them (measured: it
  // fails so with every chunk size from 3 to 8 s). With it (the default) the span is aligned
  // again in pieces cut where recognised words agree with the script. Tolerance: the file's
  // mean error aligned in its normal 2 chunks is 49 ms; recovered here 52 ms.
  Prepared p = prepare("mfa_cold_corpus", "", ".flac");
  AcousticOptions o;
  o.chunkTargetSec = 4.0;
  o.chunkMaxSec = 6.0;
  o.fallback = std::make_shared<EnergyAligner>();
  {
    AcousticOptions off = o;
    off.anchorRun = 0;
    const std::string m = inputErrorOf(AcousticAligner(off), p.input);
    EXPECT_THAT(m, HasSubstr("may have lost its place")) << m;
  }
  const AcousticAligner a(o);
  const auto chart = a.align(p.input);
  expectInvariants(chart, p.input.words.size(), 0.0, p.signal.durationSec());
  EXPECT_EQ(a.lastStats().anchoredSpans, 1u);
  const auto labels = readLabels(testAudio("mfa_cold_corpus.words.tsv"));
  ASSERT_EQ(labels.size(), chart.words.size());
  double sum = 0.0;
  std::size_t far = 0;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    for (double e : {std::abs(chart.words[i].startSec - labels[i].startSec),
                     std::abs(chart.words[i].endSec - labels[i].endSec)}) {
      sum += e;
      far += e > 0.5;
    }
  }
  EXPECT_LE(sum / double(2 * labels.size()), 0.08) << "mean error, s";
  EXPECT_LE(far, 2u) << "boundaries more than 0.5 s off";
}

TEST(AcousticAligner, FailedChunkWithoutFallbackSaysWhere) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  Prepared p = prepare("LJ001-0002");
  AcousticOptions o;
  o.forceFailChunks = {0};
  const AcousticAligner a(o);
  const std::string m = inputErrorOf(a, p.input);
  EXPECT_THAT(m, HasSubstr("LJ001-0002.wav")) << m;
  EXPECT_THAT(m, HasSubstr("does not match the script")) << m;
  EXPECT_THAT(m, HasSubstr("--aligner energy")) << m;
}

TEST(AcousticAligner, ChunkThatFitsNowhereAfterEarlierChunksSaysThePlaceMayBeLost) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // LJ001-0001 in small chunks with a script a sentence longer than the recording, its last
  // chunk forced to fail: the earlier (prefix) chunks take the words they find, the last
  // chunk's fallback gets more words than its audio holds. After earlier chunks that can also
  // mean the aligner lost its place before, which the message says.
  const std::string extra =
      " and then a whole second sentence that nobody ever said in this recording at all, "
      "with a good many more words in it than the last few seconds could ever hold";
  Prepared longer = prepare("LJ001-0001", readText(testAudio("LJ001-0001.txt")) + extra);
  AcousticOptions o;
  o.chunkTargetSec = kSmallChunkTargetSec;
  o.chunkMaxSec = kSmallChunkMaxSec;
  o.fallback = std::make_shared<EnergyAligner>();
  std::size_t chunks = 0;
  {
    const AcousticAligner probe(o);
    try {
      probe.align(longer.input);
    } catch (const InputError&) {
    }
    chunks = probe.lastStats().chunks;
  }
  ASSERT_GE(chunks, 2u) << "the clip must be cut into several chunks for this test";
  o.forceFailChunks = {chunks - 1};
  const AcousticAligner a(o);
  const std::string m = inputErrorOf(a, longer.input);
  EXPECT_THAT(m, HasSubstr("LJ001-0001.wav")) << m;
  EXPECT_THAT(m, HasSubstr("energy fallback failed too")) << m;
  EXPECT_THAT(m, HasSubstr("may have lost its place before")) << m;
  // Not the energy aligner (seconds off on such takes): split the take or lock words.
  EXPECT_THAT(m, Not(HasSubstr("--aligner energy"))) << m;
  EXPECT_THAT(m, HasSubstr("cut the recording there into two takes")) << m;
  // Lost-place recovery was tried and could not mend it: the message says so.
  EXPECT_THAT(m, HasSubstr("recognised words match the script did not help")) << m;
}

TEST(AcousticAligner, LastChunkOfferedFarMoreWordsThanItHoldsIsNotDecoded) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // LJ001-0001 in small chunks with its script three times: the last chunk is left with about
  // two thirds of the words. Decoding them (every word optional, wide beams) would only fill
  // the search's tables (1.4 GB for 190 words in a 12 s chunk); the chunk is not decoded and
  // the recording fails as a script longer than the recording, naming the file.
  const std::string once = readText(testAudio("LJ001-0001.txt"));
  Prepared thrice = prepare("LJ001-0001", once + " " + once + " " + once);
  AcousticOptions o;
  o.chunkTargetSec = kSmallChunkTargetSec;
  o.chunkMaxSec = kSmallChunkMaxSec;
  o.fallback = std::make_shared<EnergyAligner>();
  const AcousticAligner a(o);
  const std::string m = inputErrorOf(a, thrice.input);
  EXPECT_THAT(m, HasSubstr("LJ001-0001.wav")) << m;
  EXPECT_THAT(m, HasSubstr("longer than")) << m;
  EXPECT_GE(a.lastStats().overloadedChunks, 1u);
}

TEST(AcousticAligner, SpeechAfterTheLastWordFlagsIt) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // LJ001-0002 said twice, its script once: the second take has no script word (1.9 s, below
  // the "script much shorter" error's 2 s), so the last word is flagged for the speech after it.
  Prepared p = prepare("LJ001-0002");
  const std::vector<float> once = p.signal.samples;
  p.signal.samples.insert(p.signal.samples.end(), once.begin(), once.end());
  const auto chart = sharedAligner().align(p.input);
  ASSERT_EQ(chart.words.size(), 4u);
  EXPECT_TRUE(chart.words.back().flagged) << "speech after '" << chart.words.back().text << "'";
  for (std::size_t i = 0; i + 1 < chart.words.size(); ++i) EXPECT_FALSE(chart.words[i].flagged) << chart.words[i].text;
  // Said once, nothing is flagged (AcousticAlignerOnLj).
}

TEST(AcousticAligner, SpeechBeforeTheFirstWordFlagsIt) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // The last 1.05 s of LJ001-0001 ("the exhibition") ahead of LJ001-0002, scripted without it:
  // the first word is placed on its own speech and flagged for the speech before it.
  Prepared p = prepare("LJ001-0002");
  const audio::Signal before = audio::loadAudio(testAudio("LJ001-0001.wav"));
  ASSERT_EQ(before.sampleRateHz, p.signal.sampleRateHz);
  const auto from = std::size_t(8.6 * before.sampleRateHz);
  std::vector<float> joined(before.samples.begin() + std::ptrdiff_t(from), before.samples.end());
  const double leadSec = double(joined.size()) / before.sampleRateHz;
  joined.insert(joined.end(), p.signal.samples.begin(), p.signal.samples.end());
  p.signal.samples = joined;
  const auto chart = sharedAligner().align(p.input);
  ASSERT_EQ(chart.words.size(), 4u);
  EXPECT_NEAR(chart.words[0].startSec, leadSec, 0.1) << "'in' on its own speech";
  EXPECT_TRUE(chart.words[0].flagged) << "speech before '" << chart.words[0].text << "'";
  for (std::size_t i = 1; i < chart.words.size(); ++i) EXPECT_FALSE(chart.words[i].flagged) << chart.words[i].text;
}

TEST(AcousticAligner, WordNotInTheRecordingIsFlagged) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // LJ001-0002 says "in being comparatively modern."; the script adds a word nobody said.
  Prepared p = prepare("LJ001-0002", "in being extraordinarily comparatively modern.");
  const auto chart = sharedAligner().align(p.input);
  expectInvariants(chart, p.input.words.size(), 0.0, p.signal.durationSec());
  ASSERT_EQ(chart.words.size(), 5u);
  EXPECT_TRUE(chart.words[2].flagged) << "'extraordinarily' is not in the recording, confidence "
                                      << chart.words[2].confidence;
  EXPECT_FALSE(chart.words[4].flagged) << "'modern' is, confidence " << chart.words[4].confidence;
}

TEST(AcousticAligner, SpeechTheScriptLacksFlagsTheWordsAroundIt) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // LJ001-0001 says "... all the arts and crafts represented in the Exhibition"; the script
  // leaves out "and crafts" (as if the actor had added them). The decoder puts them in a
  // silence between "arts" and "represented", both confidently placed (about 0.9): the words
  // on either side are flagged, the others not.
  Prepared p = prepare("LJ001-0001",
                       "Printing, in the only sense with which we are at present concerned, differs "
                       "from most if not from all the arts represented in the Exhibition");
  const auto chart = sharedAligner().align(p.input);
  expectInvariants(chart, p.input.words.size(), 0.0, p.signal.durationSec());
  const auto& w = chart.words;
  ASSERT_EQ(w.size(), 25u);
  ASSERT_EQ(w[20].text, "arts");
  ASSERT_EQ(w[21].text, "represented");
  EXPECT_TRUE(w[20].flagged);
  EXPECT_TRUE(w[21].flagged);
  EXPECT_GE(sharedAligner().lastStats().unscriptedFlags, 2u);
  EXPECT_GT(w[21].startSec - w[20].endSec, 0.25) << "the unscripted words lie between them";
  for (std::size_t i : {0u, 5u, 10u, 24u}) EXPECT_FALSE(w[i].flagged) << w[i].text;
}

/// An aligner like the shared one, with `edit` applied to its options.
template <class Edit>
AcousticAligner alignerWith(Edit edit) {
  AcousticOptions o;
  o.fallback = std::make_shared<EnergyAligner>();
  edit(o);
  return AcousticAligner(o);
}

/// test_audio/mfa_acoustic_um (MFA test data, MIT): "... word, words. Um, and that should be
/// all. Thanks!", the "um" at 3.50-4.13 s and "and" at 4.75 s by its label.
constexpr std::size_t kUmAnd = 7;  // "And" in the script without the "um"
constexpr double kUmAndStartSec = 4.75;

TEST(AcousticAligner, ScriptLongerThanTheRecordingIsAnError) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // The demo cut to its first 4.45 s (an interrupted copy) with the whole 27-word script: the
  // words fit in only with most phones at the model's 30 ms minimum, and few are flagged.
  Prepared p = prepare("demo");
  p.signal.samples.resize(std::size_t(4.45 * p.signal.sampleRateHz));
  const std::string m = inputErrorOf(sharedAligner(), p.input);
  EXPECT_THAT(m, HasSubstr("demo.wav: the script seems longer than the recording: ")) << m;
  EXPECT_THAT(m, HasSubstr("phones had to be squeezed to the shortest the model allows")) << m;
  EXPECT_THAT(m, HasSubstr("check that the recording is complete")) << m;
  // Without the rule the same input aligns, with every word crammed in.
  const auto lax = alignerWith([](AcousticOptions& o) { o.squeezedErrorShare = 0.0; });
  EXPECT_EQ(lax.align(p.input).words.size(), p.input.words.size());
  // The whole demo with its script aligns (its phones are not squeezed).
  Prepared whole = prepare("demo");
  EXPECT_EQ(sharedAligner().align(whole.input).words.size(), whole.input.words.size());
}

TEST(AcousticAligner, UnscriptedHesitationIsNotPulledIntoTheNextWord) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // The script leaves the "um" out, as a clean script does. Before the word pass had the
  // model's spoken-noise filler, "And" started 1.04 s early, on the "um" (measured; with
  // unscriptedFillProb = 0 below it still does).
  Prepared p = prepare("mfa_acoustic_um");
  const auto chart = sharedAligner().align(p.input);
  expectInvariants(chart, p.input.words.size(), 0.0, p.signal.durationSec());
  expectNearLabels(chart, "mfa_acoustic_um");
  const auto& w = chart.words;
  ASSERT_EQ(w[kUmAnd].text, "And");
  EXPECT_NEAR(w[kUmAnd].startSec, kUmAndStartSec, 0.05);
  // The words on both sides of the unscripted speech are flagged (listen there), and that does
  // not count as the script not matching.
  EXPECT_TRUE(w[kUmAnd - 1].flagged) << w[kUmAnd - 1].text;
  EXPECT_TRUE(w[kUmAnd].flagged);
  EXPECT_GE(sharedAligner().lastStats().unscriptedFlags, 2u);
  for (std::size_t i : {0u, 2u, 12u}) EXPECT_FALSE(w[i].flagged) << w[i].text;

  const auto without = alignerWith([](AcousticOptions& o) { o.unscriptedFillProb = 0.0; }).align(p.input);
  EXPECT_LT(without.words[kUmAnd].startSec, kUmAndStartSec - 0.5)
      << "without the filler the recording's \"um\" is the start of \"And\" (if this changed, the "
         "test no longer shows what the filler does)";
}

TEST(AcousticAligner, HesitationTheScriptSpellsIsPlacedAsAWord) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // With "Um" in the script (core/data/lang/en/hesitations.tsv spells it), that chunk is decoded
  // without the filler, which would otherwise take the "um"'s frames.
  Prepared p = prepare("mfa_acoustic_um",
                       "Here's some more words, words, word, words. Um, and that should be all. Thanks!");
  const auto chart = sharedAligner().align(p.input);
  expectInvariants(chart, p.input.words.size(), 0.0, p.signal.durationSec());
  const auto& w = chart.words;
  ASSERT_EQ(w[kUmAnd].text, "Um");
  EXPECT_NEAR(w[kUmAnd].startSec, 3.50, 0.05);
  EXPECT_NEAR(w[kUmAnd].endSec, 4.13, 0.05);
  EXPECT_NEAR(w[kUmAnd + 1].startSec, kUmAndStartSec, 0.05);
  EXPECT_FALSE(w[kUmAnd].flagged);
}

TEST(AcousticAligner, DrawnOutHesitationMayBeSpokenNoiseAndKeepsTheNextWordOffIt) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // test_audio/mfa_cold_um (MFA test data, MIT; a hoarse speaker): "Okay, um, I have a cold.",
  // the "um" 0.97-1.56 s, drawn out and hummed, "I" at 1.66 s. As AH M the decoder squeezed
  // the "um" into 60 ms and gave its vowel to "I" (0.66 s early); as the spoken-noise variant
  // it covers the "um" and "I" lands on its label.
  Prepared p = prepare("mfa_cold_um");
  const auto chart = sharedAligner().align(p.input);
  expectInvariants(chart, p.input.words.size(), 0.0, p.signal.durationSec());
  const auto labels = readLabels(testAudio("mfa_cold_um.words.tsv"));
  ASSERT_EQ(chart.words.size(), labels.size());
  ASSERT_EQ(chart.words[1].text, "um");
  ASSERT_EQ(chart.words[2].text, "I");
  EXPECT_NEAR(chart.words[2].startSec, labels[2].startSec, 0.05);
  EXPECT_NEAR(chart.words[1].startSec, labels[1].startSec, 0.05);
  EXPECT_GT(chart.words[1].endSec - chart.words[1].startSec, 0.25) << "the um is not squeezed";
  // Its phones are the written ones (the visemes of AH M), inside the word.
  std::vector<std::string> umPhones;
  for (const auto& ph : chart.phones) {
    if (ph.wordIndex != 1) continue;
    umPhones.push_back(ph.phone);
    EXPECT_GE(ph.startSec, chart.words[1].startSec - 1e-9);
    EXPECT_LE(ph.endSec, chart.words[1].endSec + 1e-9);
  }
  EXPECT_EQ(umPhones, (std::vector<std::string>{"AH", "M"}));

  const auto written = alignerWith([](AcousticOptions& o) { o.hesitationAsSpokenNoise = false; }).align(p.input);
  EXPECT_LT(written.words[2].startSec, labels[2].startSec - 0.25)
      << "with only its written phones the um's vowel is the start of \"I\" (if this changed, the "
         "test no longer shows what the variant does)";
}

TEST(AcousticAligner, ScriptMuchShorterThanTheSpeechIsAnError) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // LJ001-0001 has 27 words; a one-word script leaves about 8 s of speech uncovered.
  Prepared p = prepare("LJ001-0001", "Printing.");
  const std::string m = inputErrorOf(sharedAligner(), p.input);
  EXPECT_THAT(m, HasSubstr("LJ001-0001.wav")) << m;
  EXPECT_THAT(m, HasSubstr("much shorter than the speech")) << m;
  EXPECT_THAT(m, HasSubstr("check that the script is complete")) << m;
}

TEST(AcousticAligner, SilenceOrSteadyNoiseIsNoSpeechFound) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // Without this check the decoder forces the words onto the silence (confidence 0) and the
  // run "succeeds". Digital silence, and white noise at -10 dBFS (steady: no speech island).
  audio::Signal silent;
  silent.samples.assign(audio::kAnalysisRateHz * 3, 0.0f);
  audio::Signal noise = silent;
  std::uint32_t state = 12345u;
  for (auto& x : noise.samples) {
    state = state * 1664525u + 1013904223u;  // a fixed LCG: the same noise every run
    x = 0.3f * (float(state >> 8) / float(1u << 24) * 2.0f - 1.0f);
  }
  for (auto* sig : {&silent, &noise}) {
    AlignInput in;
    in.signal = sig;
    in.words = core::tokenizeScript("hello there", "script");
    for (const auto& w : in.words) in.pronunciations.push_back(phonemizer().pronounce(w.text));
    in.sourceName = sig == &silent ? "silent.wav" : "noise.wav";
    try {
      sharedAligner().align(in);
      ADD_FAILURE() << in.sourceName << ": expected InputError";
    } catch (const InputError& e) {
      EXPECT_THAT(std::string(e.what()), HasSubstr(in.sourceName + ": no speech found"))
          << e.what();
    }
  }
}

TEST(AcousticAligner, SpeechClippedUntilItsLevelHardlyChangesStillAligns) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // LJ001-0002 with 30 dB of gain, hard-clipped (48% of its samples at full scale): the energy
  // track finds no speech island in it, the low-SNR islands do, and the decoder hears the words.
  Prepared p = prepare("LJ001-0002");
  for (auto& x : p.signal.samples) x = std::clamp(x * 31.6f, -1.0f, 1.0f);
  const auto chart = sharedAligner().align(p.input);
  const auto labels = readLabels(testAudio("LJ001-0002.words.tsv"));
  ASSERT_EQ(chart.words.size(), labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i) {
    EXPECT_NEAR(chart.words[i].endSec, labels[i].endSec, 0.1) << chart.words[i].text;
  }
}

TEST(AcousticAligner, LongSilenceAroundTheSpeechIsNotDecoded) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // LJ001-0002 between 20 s of digital silence on each side (a padded export). Decoded whole it
  // was one 41.9 s chunk (no pause to cut at), too long for phones on the word pass's scores,
  // and its cepstral mean was the silence's. Trimmed to the speech and 1 s around it: one short
  // chunk, phones from its scores, every boundary within 80 ms of the label.
  constexpr double kPadSec = 20.0;
  Prepared p = prepare("LJ001-0002");
  const std::size_t pad = std::size_t(kPadSec * audio::kAnalysisRateHz);
  p.signal.samples.insert(p.signal.samples.begin(), pad, 0.0f);
  p.signal.samples.insert(p.signal.samples.end(), pad, 0.0f);
  const auto chart = sharedAligner().align(p.input);
  const auto labels = readLabels(testAudio("LJ001-0002.words.tsv"));
  ASSERT_EQ(chart.words.size(), labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i) {
    EXPECT_NEAR(chart.words[i].startSec, labels[i].startSec + kPadSec, 0.08) << chart.words[i].text;
    EXPECT_NEAR(chart.words[i].endSec, labels[i].endSec + kPadSec, 0.08) << chart.words[i].text;
  }
  EXPECT_EQ(sharedAligner().lastStats().chunks, 1u);
  EXPECT_EQ(sharedAligner().lastStats().phoneDecodes, 0u) << "the 41.9 s chunk needed a phone decode";
}

TEST(AcousticAligner, AFileAlignsTheSameWhateverWasAlignedBefore) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // PocketSphinx's noise subtraction keeps its estimate across utterances; LJ001-0002 aligned
  // after LJ001-0003 came out up to 20 ms different from LJ001-0002 aligned first, so batch
  // and eval results depended on the other files and their order.
  Prepared before = prepare("LJ001-0003");
  Prepared p = prepare("LJ001-0002");
  const auto alone = alignerWith([](AcousticOptions&) {}).align(p.input);
  const auto used = alignerWith([](AcousticOptions&) {});
  used.align(before.input);
  const auto after = used.align(p.input);
  ASSERT_EQ(alone.words.size(), after.words.size());
  for (std::size_t i = 0; i < alone.words.size(); ++i) {
    EXPECT_EQ(alone.words[i].startSec, after.words[i].startSec) << alone.words[i].text;
    EXPECT_EQ(alone.words[i].endSec, after.words[i].endSec) << alone.words[i].text;
    EXPECT_EQ(alone.words[i].confidence, after.words[i].confidence) << alone.words[i].text;
  }
  ASSERT_EQ(alone.phones.size(), after.phones.size());
  for (std::size_t i = 0; i < alone.phones.size(); ++i) {
    EXPECT_EQ(alone.phones[i].startSec, after.phones[i].startSec) << i;
  }
}

/// A recording aligned twice by one aligner (batch and the editor keep theirs): the second
/// result must be the first, to the bit, words and phones. Cases: one chunk; several small
/// chunks with the strict retry (hoarse speech); the demo; two words between locked words
/// (the editor's re-alignment: a short span, decoded with the cepstral mean around it).
struct SameTwiceCase {
  const char* stem;
  const char* audioExt;
  bool smallChunks;
  int unlocked = -1;  ///< >= 0: every word locked at its label but this one and the next
};
class AcousticAlignerTwice : public ::testing::TestWithParam<SameTwiceCase> {};

TEST_P(AcousticAlignerTwice, SameRecordingTwiceOnOneAlignerGivesTheSameChart) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  const auto& c = GetParam();
  Prepared p = prepare(c.stem, "", c.audioExt);
  if (c.unlocked >= 0) {
    const auto labels = readLabels(testAudio(std::string(c.stem) + ".words.tsv"));
    const double end = p.signal.durationSec();  // labels may run a few us past the audio
    for (std::size_t i = 0; i < labels.size(); ++i) {
      if (i != std::size_t(c.unlocked) && i != std::size_t(c.unlocked) + 1)
        p.input.locks.push_back({i, std::min(labels[i].startSec, end), std::min(labels[i].endSec, end)});
    }
  }
  const auto aligner = alignerWith([&](AcousticOptions& o) {
    if (c.smallChunks) {
      o.chunkTargetSec = kSmallChunkTargetSec;
      o.chunkMaxSec = kSmallChunkMaxSec;
    }
  });
  const auto first = aligner.align(p.input);
  const auto second = aligner.align(p.input);
  ASSERT_EQ(first.words.size(), second.words.size());
  for (std::size_t i = 0; i < first.words.size(); ++i) {
    EXPECT_EQ(first.words[i].startSec, second.words[i].startSec) << first.words[i].text;
    EXPECT_EQ(first.words[i].endSec, second.words[i].endSec) << first.words[i].text;
    EXPECT_EQ(first.words[i].confidence, second.words[i].confidence) << first.words[i].text;
  }
  ASSERT_EQ(first.phones.size(), second.phones.size());
  for (std::size_t i = 0; i < first.phones.size(); ++i) {
    EXPECT_EQ(first.phones[i].phone, second.phones[i].phone) << i;
    EXPECT_EQ(first.phones[i].startSec, second.phones[i].startSec) << i;
    EXPECT_EQ(first.phones[i].endSec, second.phones[i].endSec) << i;
    EXPECT_EQ(first.phones[i].confidence, second.phones[i].confidence) << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Clips, AcousticAlignerTwice,
                         ::testing::Values(SameTwiceCase{"LJ001-0001", ".wav", false},
                                           SameTwiceCase{"LJ001-0001", ".wav", true},
                                           SameTwiceCase{"mfa_cold_corpus", ".flac", true},
                                           SameTwiceCase{"demo", ".wav", false},
                                           SameTwiceCase{"LJ001-0001", ".wav", false, 10}));

TEST(AcousticAligner, TwoThreadsGiveTheOneThreadChart) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // Chunks that need the strict retry, which two threads decode alongside every chunk's first
  // decode: the chart must be the one-thread chart, to the bit.
  Prepared p = speakersTake();
  const auto one = alignerWith([](AcousticOptions& o) { o.threads = 1; });
  const auto two = alignerWith([](AcousticOptions& o) { o.threads = 2; });
  const auto a = one.align(p.input);
  const auto b = two.align(p.input);
  EXPECT_GT(one.lastStats().strictChunks, 0u) << "no chunk needed the strict retry: the test shows nothing";
  EXPECT_EQ(one.lastStats().strictChunks, two.lastStats().strictChunks);
  expectSameChart(a, b);
}

TEST(AcousticAligner, PiecesGiveTheSameChartOnAnyThreadCount) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // The 40 s take cut into pieces of about 10 s (AcousticOptions::pieceSec; 60 s by default),
  // aligned on one and two threads: the same chart to the bit.
  Prepared p = speakersTake();
  const auto with = [](int threads, double pieceSec) {
    return [=](AcousticOptions& o) {
      o.threads = threads;
      o.pieceSec = pieceSec;
    };
  };
  const auto one = alignerWith(with(1, 10.0));
  const auto a = one.align(p.input);
  EXPECT_GE(one.lastStats().pieces, 3u) << "the take was not cut: the test shows nothing";
  for (int threads : {2}) {
    const auto more = alignerWith(with(threads, 10.0));
    const auto b = more.align(p.input);
    EXPECT_EQ(one.lastStats().pieces, more.lastStats().pieces) << threads;
    EXPECT_EQ(one.lastStats().chunks, more.lastStats().chunks) << threads;
    expectSameChart(a, b, std::to_string(threads) + " threads");
  }
  // And close to the take aligned as one piece: every word placed, boundaries within 20 ms on
  // average.
  // (The shared aligner's pieces are 60 s: the 40 s take is one span.)
  const auto c = sharedAligner().align(p.input);
  EXPECT_EQ(sharedAligner().lastStats().pieces, 0u);
  double sum = 0.0;
  for (std::size_t i = 0; i < c.words.size(); ++i) {
    EXPECT_GT(a.words[i].endSec, a.words[i].startSec) << a.words[i].text;
    sum += std::fabs(a.words[i].startSec - c.words[i].startSec) + std::fabs(a.words[i].endSec - c.words[i].endSec);
  }
  EXPECT_LT(sum / double(2 * c.words.size()), 0.020);
}

TEST(AcousticAligner, ThreadsBelowOneAreRejected) {
  AcousticOptions o;
  o.threads = 0;
  try {
    AcousticAligner a(o);
    FAIL() << "threads = 0 was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "acoustic: threads must be at least 1, got 0");
  }
}

TEST(AcousticAligner, ScriptOfAnotherRecordingIsAnError) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // LJ001-0001's 27 words replaced by another sentence of 25: the decoder still finds a path
  // (about the same length), but most of its words do not fit the speech (19 flagged).
  const std::string other =
      "The old lighthouse keeper watched the storm roll in across the bay while his dog slept "
      "by the fire and the kettle began to sing";
  Prepared p = prepare("LJ001-0001", other);
  const std::string m = inputErrorOf(sharedAligner(), p.input);
  EXPECT_THAT(m, HasSubstr("LJ001-0001.wav: the recording does not seem to match the script")) << m;
  EXPECT_THAT(m, HasSubstr("of 25 words do not fit the speech ('")) << m;
  // Turned off, the same alignment comes back with those words flagged.
  const auto lenient = alignerWith([](AcousticOptions& o) { o.mismatchErrorShare = 0.0; });
  const auto chart = lenient.align(p.input);
  const auto flagged = std::count_if(chart.words.begin(), chart.words.end(),
                                     [](const core::TimedWord& w) { return w.flagged; });
  EXPECT_GE(double(flagged), 0.6 * 25) << "the error threshold is 60% of the words";
}

TEST(AcousticAligner, ShortLineWithAnotherLinesScriptIsAnError) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // A bark-length line: LJ001-0002 ("in being comparatively modern") with a two- and a
  // four-word script of another line. The error needs two aligned words, not five
  // (bench/short_lines.sh); with its own four words nothing is flagged (AcousticAlignerOnLj).
  for (const std::string other : {"printing press", "watch out behind you"}) {
    Prepared p = prepare("LJ001-0002", other);
    const std::string m = inputErrorOf(sharedAligner(), p.input);
    EXPECT_THAT(m, HasSubstr("LJ001-0002.wav: the recording does not seem to match the script"))
        << other << ": " << m;
    // The same words as a span between words the user locked (sync --corrections aligns each
    // span on its own) are not judged as a recording: the span's words get times, flagged.
    p.input.betweenLocks = true;
    const auto span = sharedAligner().align(p.input);
    EXPECT_EQ(span.words.size(), p.input.words.size()) << other;
  }
}

TEST(AcousticAligner, HesitationsDoNotMakeAWrongScriptFit) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // A hesitation may be decoded as spoken noise, which fits any speech (such words are left
  // out of the mismatch share): a wrong script with hesitations in it must still fail, as it
  // did before hesitations could be spoken noise (13 of 16 words did not fit then, 13 of 15
  // now).
  Prepared p = prepare("mfa_acoustic_um",
                       "Um, well, uh, nobody ever told me, um, that the lazy dog would jump over it.");
  const std::string m = inputErrorOf(sharedAligner(), p.input);
  EXPECT_THAT(m, HasSubstr("mfa_acoustic_um.wav: the recording does not seem to match the script")) << m;
}

TEST(AcousticAligner, DownsampledPhonePassKeepsWordsAndStaysNearTheFullPhonePass) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  Prepared p = prepare("LJ001-0001");
  // The word pass runs on its own decoder: without pause edges from the phone path, word
  // times do not depend on the phone pass's -ds at all.
  // (phonesFromWordScores = false: the phone decode of its own, which -ds applies to.)
  const auto wordsOnly = alignerWith([](AcousticOptions& o) {
    o.edgesFromPhonePass = false;
    o.phonesFromWordScores = false;
  });
  const auto fastWordsOnly = alignerWith([](AcousticOptions& o) {
    o.edgesFromPhonePass = false;
    o.phonesFromWordScores = false;
    o.phonePassDownsample = 2;
  });
  const auto a = wordsOnly.align(p.input);
  const auto b = fastWordsOnly.align(p.input);
  ASSERT_EQ(a.words.size(), b.words.size());
  for (std::size_t i = 0; i < a.words.size(); ++i) {
    EXPECT_DOUBLE_EQ(b.words[i].startSec, a.words[i].startSec) << a.words[i].text;
    EXPECT_DOUBLE_EQ(b.words[i].endSec, a.words[i].endSec) << a.words[i].text;
  }
  // Same phones as the default (full phone pass, pause edges from it); boundaries within
  // 15 ms of it on average (scores reused for one 10 ms frame in two).
  const auto fast = alignerWith([](AcousticOptions& o) {
    o.phonesFromWordScores = false;
    o.phonePassDownsample = 2;
  });
  const auto decoded = alignerWith([](AcousticOptions& o) { o.phonesFromWordScores = false; });
  const auto full = decoded.align(p.input);
  const auto chart = fast.align(p.input);
  expectInvariants(chart, p.input.words.size(), 0.0, p.signal.durationSec());
  ASSERT_EQ(chart.phones.size(), full.phones.size());
  double sum = 0.0;
  std::size_t spread = 0;
  for (std::size_t i = 0; i < chart.phones.size(); ++i) {
    EXPECT_EQ(chart.phones[i].phone, full.phones[i].phone);
    sum += std::abs(chart.phones[i].endSec - full.phones[i].endSec) * 1000.0;
    spread += chart.phones[i].confidence == 0.2;
  }
  EXPECT_LE(sum / double(chart.phones.size()), 15.0);
  EXPECT_LT(spread, chart.phones.size() / 10) << "the phone path matched (phones not spread)";
}

/// Share of 10 ms frames inside the labelled words whose phone is the label's phone.
double phoneFrameAgreement(const core::TimingChart& chart, const std::string& stem) {
  const auto labels = readLabels(testAudio(stem + ".phones.tsv"));
  auto at = [](const auto& spans, double t) -> std::string {
    for (const auto& s : spans)
      if (t >= s.startSec && t < s.endSec) return s.phone;
    return "";
  };
  std::vector<core::TimedPhone> ref;
  for (const auto& l : labels) ref.push_back({l.word, l.startSec, l.endSec, -1, 1.0});
  std::size_t n = 0, same = 0;
  for (double t = 0.005; t < labels.back().endSec; t += 0.01) {
    const auto want = at(ref, t);
    if (want.empty() || want == "sil") continue;
    ++n;
    same += at(chart.phones, t) == want;
  }
  return n ? double(same) / double(n) : 0.0;
}

TEST(AcousticAligner, PhonesComeFromTheWordPassScores) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // The default aligns phones on the senone scores the word pass computed (no phone decode)
  // and places them at least as well as the phone decode of its own did on each bundled clip
  // (frames whose phone is the label's: measured 0.82 / 0.86 / 0.82 against 0.79 / 0.79 / 0.79).
  const auto decoded = alignerWith([](AcousticOptions& o) { o.phonesFromWordScores = false; });
  for (const std::string stem : {"LJ001-0001", "LJ001-0002", "LJ001-0003"}) {
    Prepared p = prepare(stem);
    const auto chart = sharedAligner().align(p.input);
    EXPECT_EQ(sharedAligner().lastStats().phoneDecodes, 0u) << stem;
    const auto old = decoded.align(p.input);
    EXPECT_GE(decoded.lastStats().phoneDecodes, 1u) << stem;
    const double a = phoneFrameAgreement(chart, stem), b = phoneFrameAgreement(old, stem);
    std::cout << stem << ": phone frames as labelled " << a << " (phone decode " << b << ")\n";
    EXPECT_GE(a, 0.6) << stem;
    EXPECT_GE(a, b) << stem;
  }
}

TEST(AcousticAligner, PauseEdgesFromThePhonePathLeaveInnerBoundariesAlone) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // Word edges next to a pause of the phone path take its times (LJ001-0003 has such edges;
  // on LJ001-0001 and -0002 the phone path puts them where the word pass did); the boundaries
  // between touching words stay the word pass's exactly.
  const auto wordsOnly = alignerWith([](AcousticOptions& o) { o.edgesFromPhonePass = false; });
  std::size_t moved = 0, inner = 0, words = 0;
  for (const std::string stem : {"LJ001-0001", "LJ001-0002", "LJ001-0003"}) {
    Prepared p = prepare(stem);
    const auto a = wordsOnly.align(p.input);
    const auto b = sharedAligner().align(p.input);
    expectInvariants(b, p.input.words.size(), 0.0, p.signal.durationSec());
    ASSERT_EQ(a.words.size(), b.words.size());
    words += a.words.size();
    for (std::size_t i = 0; i < a.words.size(); ++i) {
      moved += a.words[i].startSec != b.words[i].startSec || a.words[i].endSec != b.words[i].endSec;
      // A boundary where both charts have the words touching, away from any pause in either.
      if (i + 1 < a.words.size() && a.words[i].endSec == a.words[i + 1].startSec &&
          b.words[i].endSec == b.words[i + 1].startSec &&
          (i == 0 || (a.words[i - 1].endSec == a.words[i].startSec &&
                      b.words[i - 1].endSec == b.words[i].startSec))) {
        ++inner;
        EXPECT_DOUBLE_EQ(b.words[i].endSec, a.words[i].endSec) << stem << " " << a.words[i].text;
      }
      // Edges move by at most a few frames.
      EXPECT_NEAR(b.words[i].startSec, a.words[i].startSec, 0.25) << stem << " " << a.words[i].text;
      EXPECT_NEAR(b.words[i].endSec, a.words[i].endSec, 0.25) << stem << " " << a.words[i].text;
    }
  }
  EXPECT_GT(moved, 0u) << "some pause edges come from the phone path";
  EXPECT_GT(inner, words / 2);
}

/// Mean absolute error (ms) of the chart's word starts and ends against the bundled labels.
double meanWordErrorMs(const core::TimingChart& chart, const std::string& stem) {
  const auto labels = readLabels(testAudio(stem + ".words.tsv"));
  EXPECT_EQ(labels.size(), chart.words.size());
  double sum = 0.0;
  for (std::size_t i = 0; i < labels.size() && i < chart.words.size(); ++i)
    sum += std::abs(chart.words[i].startSec - labels[i].startSec) + std::abs(chart.words[i].endSec - labels[i].endSec);
  return sum * 1000.0 / double(2 * labels.size());
}

TEST(AcousticAligner, InnerBoundariesMoveTowardTheirPosteriorMean) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // Boundaries between touching words and between the phones of a word go half way to their
  // posterior mean: off the decoder's 10 ms grid, by less than a frame or two, and on these
  // clips no further from the labels (docs/dev/acoustic-aligner-experiments.md, Posterior
  // boundaries: lj_ 23.2 -> 22.5 ms).
  const auto viterbi = alignerWith([](AcousticOptions& o) { o.posteriorWeight = 0.0; });
  std::size_t moved = 0, inner = 0, phonesMoved = 0;
  double errViterbi = 0.0, errPosterior = 0.0;
  for (const std::string stem : {"LJ001-0001", "LJ001-0002", "LJ001-0003"}) {
    Prepared p = prepare(stem);
    const auto a = viterbi.align(p.input);
    const auto b = sharedAligner().align(p.input);
    expectInvariants(b, p.input.words.size(), 0.0, p.signal.durationSec());
    ASSERT_EQ(a.words.size(), b.words.size());
    ASSERT_EQ(a.phones.size(), b.phones.size());
    for (std::size_t i = 0; i + 1 < a.words.size(); ++i) {
      if (a.words[i].endSec != a.words[i + 1].startSec) continue;  // a pause
      ++inner;
      moved += b.words[i].endSec != a.words[i].endSec;
      EXPECT_NEAR(b.words[i].endSec, a.words[i].endSec, 0.02) << stem << " " << a.words[i].text;
      EXPECT_DOUBLE_EQ(b.words[i].endSec, b.words[i + 1].startSec) << "touching words still touch";
    }
    for (std::size_t q = 0; q < a.phones.size(); ++q) {
      phonesMoved += b.phones[q].endSec != a.phones[q].endSec;
      EXPECT_NEAR(b.phones[q].endSec, a.phones[q].endSec, 0.06) << stem << " phone " << q;
    }
    // Every time is a whole number of microseconds, the precision the files are written at.
    for (const auto& w : b.words)
      for (double t : {w.startSec, w.endSec}) EXPECT_DOUBLE_EQ(t, std::round(t * 1e6) / 1e6) << w.text;
    errViterbi += meanWordErrorMs(a, stem);
    errPosterior += meanWordErrorMs(b, stem);
  }
  std::cout << "inner boundaries moved: " << moved << " of " << inner << ", phones " << phonesMoved
            << "; mean error " << errViterbi / 3 << " ms (Viterbi) -> " << errPosterior / 3 << " ms\n";
  EXPECT_GT(moved, inner / 2) << "most inner boundaries are not where the Viterbi path put them";
  EXPECT_GT(phonesMoved, 0u);
  EXPECT_LE(errPosterior, errViterbi + 1.5);
}

/// Mean error (ms) of single words re-aligned between neighbours locked at their label times
/// (every other word of the bundled clips, one at a time), and how many were flagged.
struct SingleWordSpans {
  double meanMs = 0.0;
  std::size_t flagged = 0, words = 0;
};
SingleWordSpans alignSingleWordSpans(const AcousticAligner& aligner) {
  SingleWordSpans r;
  double sum = 0.0;
  for (const std::string stem : {"LJ001-0001", "LJ001-0002", "LJ001-0003"}) {
    Prepared p = prepare(stem);
    const auto labels = readLabels(testAudio(stem + ".words.tsv"));
    EXPECT_EQ(labels.size(), p.input.words.size());
    for (std::size_t k = 0; k < labels.size(); k += 2) {
      AlignInput in = p.input;
      for (std::size_t i = 0; i < labels.size(); ++i) {
        const double end = p.signal.durationSec();  // labels may run a few us past the audio
        if (i != k) in.locks.push_back({i, std::min(labels[i].startSec, end), std::min(labels[i].endSec, end)});
      }
      const auto chart = aligner.align(in);
      expectInvariants(chart, in.words.size(), 0.0, p.signal.durationSec());
      const auto& w = chart.words[k];
      sum += (std::abs(w.startSec - labels[k].startSec) + std::abs(w.endSec - labels[k].endSec)) * 500.0;
      r.flagged += w.flagged;
      ++r.words;
    }
  }
  r.meanMs = sum / double(r.words);
  return r;
}

TEST(AcousticAligner, OneWordBetweenCorrectedNeighboursUsesTheCepstralMeanAroundIt) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // A span of one word between locked words is a few hundred ms: too little speech for its own
  // cepstral mean. With the mean of the audio around it the word lands closer to its label (dev
  // lj_: 14.1 -> 11.3 ms mean; docs/dev/acoustic-aligner-experiments.md, Silence probability and
  // pause edges).
  const auto own = alignerWith([](AcousticOptions& o) { o.contextCmnBelowSec = 0.0; });
  const SingleWordSpans withContext = alignSingleWordSpans(sharedAligner());
  const SingleWordSpans withOwn = alignSingleWordSpans(own);
  std::cout << "single-word spans: " << withContext.words << " words, mean error "
            << withContext.meanMs << " ms (own mean: " << withOwn.meanMs << " ms), flagged "
            << withContext.flagged << " (own mean: " << withOwn.flagged << ")\n";
  EXPECT_LE(withContext.meanMs, 15.0);
  EXPECT_LE(withContext.meanMs, withOwn.meanMs);
  EXPECT_LE(withContext.flagged, withOwn.flagged);
}

TEST(AcousticAligner, FastVariantScoresEveryOtherFrameAndStaysWithinTheBundledTolerances) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // "acoustic-fast": the word pass (whose scores the phones are aligned on) with -ds 2 (RTF
  // 0.012 instead of 0.016 on the one-minute benchmark, docs/acoustic-aligner.md); the same
  // tolerances as the default on the bundled clips.
  const auto fast = alignerWith([](AcousticOptions& o) {
    o.wordPassDownsample = 2;
    o.phonePassDownsample = 2;
  });
  for (const std::string stem : {"LJ001-0001", "LJ001-0002", "LJ001-0003"}) {
    Prepared p = prepare(stem);
    const auto chart = fast.align(p.input);
    expectInvariants(chart, p.input.words.size(), 0.0, p.signal.durationSec());
    expectNearLabels(chart, stem);
    EXPECT_GT(chart.phones.size(), chart.words.size());
  }
}

TEST(AcousticAligner, WordPassDownsampleBelowOneIsRejected) {
  AcousticOptions o;
  o.wordPassDownsample = 0;
  EXPECT_THAT([&] { (void)AcousticAligner{o}; },
              ::testing::ThrowsMessage<InvalidArgument>(::testing::HasSubstr("wordPassDownsample must be at least 1, got 0")));
}

TEST(AcousticAligner, PhonePassDownsampleBelowOneIsRejected) {
  AcousticOptions o;
  o.phonePassDownsample = 0;
  try {
    const AcousticAligner a(o);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    const std::string m = e.what();
    EXPECT_THAT(m, HasSubstr("phonePassDownsample")) << m;
    EXPECT_THAT(m, HasSubstr("got 0")) << m;
  }
}

TEST(AcousticAligner, MissingModelNamesTheFolderAndTheFix) {
  AcousticOptions o;
  o.modelDir = "/nonexistent/speaku2-model";
  EXPECT_FALSE(AcousticAligner::modelInstalled(o.modelDir));
  try {
    const AcousticAligner a(o);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_THAT(m, HasSubstr("/nonexistent/speaku2-model")) << m;
    EXPECT_THAT(m, HasSubstr("pocketsphinx-en-us")) << m;
    EXPECT_THAT(m, HasSubstr("--aligner energy")) << m;
  }
  AlignerConfig c;
  c.acousticModel = o.modelDir;
  EXPECT_FALSE(acousticAvailable(c));
  AlignerConfig french;
  french.language = "fr";
  EXPECT_FALSE(acousticAvailable(french)) << "the en-us model is for English only";
}

}  // namespace
}  // namespace speaku2::align
