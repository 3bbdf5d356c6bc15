// The aligner's own senone scoring (senone_scorer.hpp) against PocketSphinx's, on a real clip:
// the decoder scoring every senone (-compallsen) logs its scores, and the scorer, from the
// features the decoder computes, must give the same numbers; a decode read from the scorer's
// table must find the path the decoder finds from the audio. Needs Debian's
// pocketsphinx-en-us; without it the tests are skipped, not passed.
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numeric>
#include <string>
#include <utility>
#include <random>
#include <vector>

#include "acoustic_anchors.hpp"
#include "align_fixture.hpp"
#include "pocketsphinx_decoder.hpp"
#include "acoustic_run.hpp"
#include "ps_model.hpp"
#include "senone_scorer.hpp"
#include "speaku2/align/acoustic_aligner.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/phoneme.hpp"
#include "scratch_dir.hpp"

namespace speaku2::align::detail {
namespace {

bool haveModel() { return AcousticAligner::modelInstalled(); }

const PsModel& model() {
  static const PsModel m(SPEAKU2_DEFAULT_PS_MODEL);
  return m;
}

std::vector<std::int16_t> clipPcm(const std::string& stem) {
  const auto sig = audio::loadAudio(testing::testAudio(stem + ".wav"));
  std::vector<std::int16_t> pcm;
  for (float v : sig.samples) pcm.push_back(std::int16_t(std::lround(std::clamp(v, -1.0f, 1.0f) * 32767.0f)));
  return pcm;
}

PsFeatures featuresOf(PsDecoder& dec, const std::vector<std::int16_t>& pcm, const std::vector<float>* prior = nullptr) {
  auto f = dec.features(pcm, prior);
  return {f.frames, f.dims, std::move(f.value)};
}

std::vector<int> allSenones() {
  std::vector<int> ids(std::size_t(model().senoneCount()));
  std::iota(ids.begin(), ids.end(), 0);
  return ids;
}

/// How our table and PocketSphinx's all-senone log differ on one clip.
/// The clip's script as one JSGF word sequence (w0 w1 ...), its words added to every decoder,
/// and the plan reachableSenones reads.
std::pair<std::string, std::vector<WordPlan>> scriptGrammar(const std::string& clip,
                                                           const std::vector<PsDecoder*>& decoders) {
  auto prepared = testing::prepare(clip);
  std::string grammar = "#JSGF V1.0;\ngrammar align;\npublic <utt> =";
  std::vector<WordPlan> plan;
  for (std::size_t i = 0; i < prepared.input.words.size(); ++i) {
    std::vector<std::string> pron;
    for (const auto& slot : prepared.input.pronunciations[i].slots)
      if (!slot.hold) pron.emplace_back(core::toArpabet(slot.phoneme));
    const std::string name = "w" + std::to_string(i);
    for (auto* d : decoders) d->addWord(name, pron);
    grammar += " " + name;
    plan.push_back({i, {pron}, name, false});
  }
  grammar += ";\n";
  return {grammar, plan};
}

struct Comparison {
  std::size_t cells = 0, exact = 0, withinOne = 0;
  int maxDiff = 0;
};

Comparison compareWithDecoder(const std::string& stem, bool withPrior) {
  PsSettings s;
  s.allSenones = true;
  s.keepScores = true;
  PsDecoder dec(SPEAKU2_DEFAULT_PS_MODEL, s);
  dec.addWord("w", {"AH"});
  const auto pcm = clipPcm(stem);
  std::vector<float> prior;
  if (withPrior) prior = dec.cepstralMean(std::vector<std::int16_t>(pcm.begin(), pcm.begin() + long(pcm.size() / 3)));
  dec.decode("#JSGF V1.0;\ngrammar align;\npublic <utt> = w;\n", pcm, withPrior ? &prior : nullptr);
  const PsScores theirs = dec.takeScores();
  const SenoneScorer scorer(SPEAKU2_DEFAULT_PS_MODEL, model().senoneCodebooks(), dec.logBase(), 4);
  const SenoneTable ours = scorer.score(featuresOf(dec, pcm, withPrior ? &prior : nullptr), allSenones());
  EXPECT_EQ(ours.frames, theirs.frames);
  EXPECT_EQ(ours.senones, theirs.senones);
  Comparison c;
  for (int t = 0; t < std::min(ours.frames, theirs.frames); ++t) {
    for (int k = 0; k < ours.senones; ++k) {
      const int a = ours.score[std::size_t(t) * std::size_t(ours.senones) + std::size_t(k)];
      const int b = theirs.frame(t)[k];
      const int d = std::abs(a - b);
      ++c.cells;
      c.exact += d == 0;
      c.withinOne += d <= 1;
      c.maxDiff = std::max(c.maxDiff, d);
    }
  }
  return c;
}

TEST(SenoneScorer, MatchesPocketSphinxsOwnScoresOnARealClip) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // What this protects: the reading of means, variances and sendump, the precomputation, the
  // top-N and the integer arithmetic are PocketSphinx 5prealpha's, and the features are the
  // decoder's (front end, noise estimate, cepstral mean). Both sides score every senone, so
  // both normalise by the same best senone: the scores must agree exactly, but where a
  // density's log-likelihood lies a hair from an integer or two densities tie for the top N
  // (the float sums then round or order otherwise). Measured on LJ001-0001: 4,941,209 of
  // 4,941,464 cells exact, all but 42 within one unit (0.1 nat), the largest difference 25
  // units (another density in the top N). Allowed: 1 in 1000 not exact, 1 in 10,000 more
  // than a unit off.
  const Comparison c = compareWithDecoder("LJ001-0001", false);
  ASSERT_GT(c.cells, 900u * 5000u);
  EXPECT_GE(double(c.withinOne), 0.9999 * double(c.cells)) << "max difference " << c.maxDiff;
  EXPECT_GE(double(c.exact), 0.999 * double(c.cells)) << "max difference " << c.maxDiff;
  // With a cepstral mean prior (live CMN), as short chunks decode.
  const Comparison p = compareWithDecoder("LJ001-0002", true);
  EXPECT_GE(double(p.exact), 0.999 * double(p.cells)) << "max difference " << p.maxDiff;
}

TEST(SenoneScorer, ThePortableAndTheFastestKernelGiveTheSameTable) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // The AVX2 kernel (where the processor has it) must give the portable kernel's table to the
  // bit: the same densities in each top N, in the same order, with the same scores, on every
  // frame. Otherwise a machine's processor would change the alignment.
  PsDecoder dec(SPEAKU2_DEFAULT_PS_MODEL, PsSettings{});
  const auto pcm = clipPcm("LJ001-0001");
  const SenoneScorer scorer(SPEAKU2_DEFAULT_PS_MODEL, model().senoneCodebooks(), dec.logBase(), 4);
  const PsFeatures f = featuresOf(dec, pcm);
  const std::vector<int> some = {0, 7, 96, 97, 98, 471, 604, 775, 5000};
  const SenoneTable fast = scorer.score(f, some, SenoneScorer::Kernel::Fastest);
  const SenoneTable portable = scorer.score(f, some, SenoneScorer::Kernel::Portable);
  ASSERT_GT(fast.frames, 500);
  ASSERT_EQ(fast.topCw.size(), portable.topCw.size());
  std::size_t sameCw = 0, sameRaw = 0;
  for (std::size_t i = 0; i < fast.topCw.size(); ++i) {
    sameCw += fast.topCw[i] == portable.topCw[i];
    sameRaw += fast.topRaw[i] == portable.topRaw[i];
  }
  EXPECT_EQ(sameCw, fast.topCw.size());
  EXPECT_EQ(sameRaw, fast.topRaw.size());
  EXPECT_EQ(fast.score, portable.score);
  EXPECT_EQ(fast.bestRaw, portable.bestRaw);
}

TEST(SenoneScorer, ATableScoredOnDemandGivesTheScoresOfOneScoredInFull) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // A table scored for no senones scores each codebook on a block of frames when a decode
  // first asks for it; asked for any senones on any frame, in any order, it must give what the
  // table scored in full gives.
  PsDecoder dec(SPEAKU2_DEFAULT_PS_MODEL, PsSettings{});
  const auto pcm = clipPcm("LJ001-0001");
  const SenoneScorer scorer(SPEAKU2_DEFAULT_PS_MODEL, model().senoneCodebooks(), dec.logBase(), 4);
  const PsFeatures f = featuresOf(dec, pcm);
  const SenoneTable full = scorer.score(f, {0, 1});
  const SenoneTable lazy = scorer.score(f, {});
  ASSERT_TRUE(lazy.lazy != nullptr);
  ASSERT_TRUE(full.lazy == nullptr);
  std::mt19937 rng(7);
  std::size_t cells = 0, same = 0;
  for (int k = 0; k < 400; ++k) {
    const int t = int(rng() % unsigned(full.frames));
    std::vector<std::uint16_t> ids;
    for (int s = int(rng() % 40); s < scorer.senones(); s += 1 + int(rng() % 60)) ids.push_back(std::uint16_t(s));
    std::vector<std::int16_t> a(ids.size()), b(ids.size());
    scorer.frameScores(lazy, t, ids.data(), ids.size(), a.data(), k % 2 ? 3 : 0);
    scorer.frameScores(full, t, ids.data(), ids.size(), b.data(), k % 2 ? 3 : 0);
    cells += ids.size();
    for (std::size_t i = 0; i < ids.size(); ++i) same += a[i] == b[i];
  }
  ASSERT_GT(cells, 10000u);
  EXPECT_EQ(same, cells);
}

TEST(SenoneScorer, ADecodeFromTheTableFindsTheDecodersPath) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // The decoder reads the table through ps_decode_senscr: with the grammar's reachable
  // senones only (the rest unscored) it must find the path PocketSphinx finds scoring every
  // senone itself (the same scores, shifted per frame by the best among fewer senones, which
  // a Viterbi search does not see).
  PsSettings s;
  s.allSenones = true;
  PsDecoder dec(SPEAKU2_DEFAULT_PS_MODEL, s);
  PsDecoder reader(SPEAKU2_DEFAULT_PS_MODEL, PsSettings{});  // decodes tables only
  const auto [grammar, plan] = scriptGrammar("LJ001-0001", {&dec, &reader});
  const std::vector<int> ids = reachableSenones(model(), plan, 0, plan.size(), false);
  EXPECT_LT(ids.size(), std::size_t(model().senoneCount()) / 4);
  EXPECT_GT(reachableSenones(model(), plan, 0, plan.size(), true).size(), ids.size());
  const auto pcm = clipPcm("LJ001-0001");
  const auto fromAudio = dec.decode(grammar, pcm);
  const SenoneScorer scorer(SPEAKU2_DEFAULT_PS_MODEL, model().senoneCodebooks(), dec.logBase(), 4);
  const SenoneTable table = scorer.score(featuresOf(dec, pcm), {});
  const PsDecoder::FrameScorer fromTableScores = [&](int t, const std::uint16_t* id, std::size_t n, std::int16_t* out) {
    scorer.frameScores(table, t, id, n, out);
  };
  // A decoder that has decoded audio cannot read a table (see PsDecoder::decodeFrames).
  EXPECT_THROW(dec.decodeFrames(grammar, table.frames, fromTableScores), Error);
  const auto fromTable = reader.decodeFrames(grammar, table.frames, fromTableScores);
  ASSERT_FALSE(fromAudio.empty());
  ASSERT_EQ(fromTable.size(), fromAudio.size());
  for (std::size_t i = 0; i < fromAudio.size(); ++i) {
    EXPECT_EQ(fromTable[i].word, fromAudio[i].word);
    EXPECT_EQ(fromTable[i].startFrame, fromAudio[i].startFrame) << fromAudio[i].word;
    EXPECT_EQ(fromTable[i].endFrame, fromAudio[i].endFrame) << fromAudio[i].word;
  }
  // The dense form: the table's senones, the rest unscored.
  const SenoneTable some = scorer.score(featuresOf(dec, pcm), ids);
  const PsScores dense = some.dense(0.3);
  EXPECT_EQ(dense.frames, some.frames);
  EXPECT_EQ(dense.frame(10)[ids[5]], some.score[10 * ids.size() + 5]);
}

TEST(SenoneScorer, ARecognitionFromTheTableFindsTheRecognisersWords) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // The cut recognitions of long takes (acoustic_pieces.cpp) read the table through the
  // n-gram search, whose main search runs behind its phone loop and whose second pass
  // (fwdflat) rewinds and reads every frame again: the words and frames must be those of the
  // recognition of the audio. Two clips, to show the decoder reads a second table.
  PsDecoder dec(SPEAKU2_DEFAULT_PS_MODEL, PsSettings{});
  PsDecoder reader(SPEAKU2_DEFAULT_PS_MODEL, PsSettings{});  // reads tables only
  const SenoneScorer scorer(SPEAKU2_DEFAULT_PS_MODEL, model().senoneCodebooks(), dec.logBase(), 4);
  for (const std::string clip : {"LJ001-0001", "LJ001-0002"}) {
    const auto [grammar, plan] = scriptGrammar(clip, {&dec, &reader});
    std::vector<std::string> names;
    for (const auto& w : plan) names.push_back(w.name);
    const std::string lm = scriptLanguageModel(names);
    const auto pcm = clipPcm(clip);
    const SenoneTable table = scorer.score(featuresOf(dec, pcm), {});
    const auto fromTable = reader.recogniseFrames(lm, table.frames, [&](int t, const std::uint16_t* id, std::size_t n,
                                                                        std::int16_t* out) {
      scorer.frameScores(table, t, id, n, out);
    });
    const auto fromAudio = dec.recognise(lm, pcm);
    EXPECT_FALSE(reader.decodedAudio());
    ASSERT_GT(fromAudio.size(), plan.size() / 2) << clip;
    ASSERT_EQ(fromTable.size(), fromAudio.size()) << clip;
    for (std::size_t i = 0; i < fromAudio.size(); ++i) {
      EXPECT_EQ(fromTable[i].word, fromAudio[i].word) << clip;
      EXPECT_EQ(fromTable[i].startFrame, fromAudio[i].startFrame) << clip << " " << fromAudio[i].word;
      EXPECT_EQ(fromTable[i].endFrame, fromAudio[i].endFrame) << clip << " " << fromAudio[i].word;
    }
  }
  EXPECT_TRUE(dec.decodedAudio());
}

TEST(SenoneScorer, ADecodeFromTheTableSeesTheScoresTheDecoderWouldHaveComputed) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // PocketSphinx scoring the frames itself scores only the senones its search has active and
  // normalises each frame by the best of them; the table normalises by the best reachable
  // senone. A decode from the table records the search's active senones (PsDecoder::
  // activeSenones), and the table taken relative to their best (SenoneTable::activeBest,
  // activeScores) must be what the decoder itself logs (its senone log, keepScores) and its
  // words' acoustic scores what the decoder reports: the quantities the confidences, the flags
  // and the phone path were measured on.
  PsSettings s;
  PsSettings rs;
  s.keepScores = true;
  PsDecoder own(SPEAKU2_DEFAULT_PS_MODEL, s);
  PsDecoder reader(SPEAKU2_DEFAULT_PS_MODEL, rs);
  const auto [grammar, plan] = scriptGrammar("LJ001-0002", {&own, &reader});
  ASSERT_TRUE(reader.tracksActiveSenones());
  const auto pcm = clipPcm("LJ001-0002");
  const auto fromAudio = own.decode(grammar, pcm);
  const PsScores theirs = own.takeScores();
  const SenoneScorer scorer(SPEAKU2_DEFAULT_PS_MODEL, model().senoneCodebooks(), own.logBase(), 4);
  const SenoneTable table = scorer.score(featuresOf(own, pcm), {});
  const auto fromTable = reader.decodeFrames(grammar, table.frames, [&](int t, const std::uint16_t* id, std::size_t n, std::int16_t* out) {
    scorer.frameScores(table, t, id, n, out);
  });
  const PsActiveSenones& active = reader.activeSenones();
  ASSERT_EQ(active.frames(), table.frames);
  ASSERT_EQ(theirs.frames, table.frames);
  // The same senones scored, frame by frame, to the same scores.
  const PsScores mine = reader.activeScores();
  std::size_t sameSet = 0, cells = 0, exact = 0;
  for (int t = 0; t < table.frames; ++t) {
    bool same = true;
    for (int k = 0; k < theirs.senones; ++k) {
      const int a = mine.at(t, k), b = theirs.at(t, k);
      same = same && ((a == PsScores::kUnscored) == (b == PsScores::kUnscored));
      if (a == PsScores::kUnscored || b == PsScores::kUnscored) continue;
      ++cells;
      exact += a == b;
    }
    sameSet += same;
  }
  std::cout << "the same senones on " << sameSet << " of " << table.frames << " frames; " << exact << " of " << cells
            << " scores exact\n";
  EXPECT_EQ(sameSet, std::size_t(table.frames));
  EXPECT_GE(double(exact), 0.999 * double(cells));
  // The path and the words' acoustic scores.
  ASSERT_EQ(fromTable.size(), fromAudio.size());
  for (std::size_t i = 0; i < fromAudio.size(); ++i) {
    EXPECT_EQ(fromTable[i].word, fromAudio[i].word);
    EXPECT_EQ(fromTable[i].startFrame, fromAudio[i].startFrame) << fromAudio[i].word;
    EXPECT_EQ(fromTable[i].endFrame, fromAudio[i].endFrame) << fromAudio[i].word;
    EXPECT_NEAR(fromTable[i].acousticLn, fromAudio[i].acousticLn, 0.001 * std::abs(fromAudio[i].acousticLn) + 0.2)
        << fromAudio[i].word;
  }
}

// The recogniser's one language weight (recogniser_weight) reaches all three passes of the
// n-gram search, in PocketSphinx's own proportions (6.5 : 8.5 : 9.5); -lw alone would leave
// the passes that choose the words at their defaults.
TEST(PsDecoder, OneLanguageWeightSetsEveryPassOfTheSearch) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  PsSettings s;
  s.languageWeight = 5.0;
  const auto w = PsDecoder(SPEAKU2_DEFAULT_PS_MODEL, s).languageWeights();
  EXPECT_NEAR(w[0], 5.0, 1e-4);
  EXPECT_NEAR(w[1], 5.0 * 8.5 / 6.5, 1e-4);
  EXPECT_NEAR(w[2], 5.0 * 9.5 / 6.5, 1e-4);
  const auto defaults = PsDecoder(SPEAKU2_DEFAULT_PS_MODEL, PsSettings{}).languageWeights();
  EXPECT_NEAR(defaults[0], 6.5, 1e-4);
  EXPECT_NEAR(defaults[1], 8.5, 1e-4);
  EXPECT_NEAR(defaults[2], 9.5, 1e-4);
}

TEST(SenoneScorer, NamesABrokenModelFile) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  test::ScratchDir dir("senone-scorer");
  for (const char* f : {"means", "variances", "sendump"}) {
    std::filesystem::copy_file(std::filesystem::path(SPEAKU2_DEFAULT_PS_MODEL) / f, dir.path() / f);
  }
  std::filesystem::resize_file(dir.path() / "sendump", 5000);
  try {
    SenoneScorer scorer(dir.path(), model().senoneCodebooks(), 1.0001, 4);
    FAIL() << "a truncated sendump was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sendump"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace speaku2::align::detail
