// The pieces behind the phone alignment on the word pass's scores: the reader for
// PocketSphinx's binary model definition and transition matrices (checked against entries of
// the installed en-us model, as `pocketsphinx_mdef_convert -text` lists them), and the
// state-level Viterbi on hand-made senone scores. Needs Debian's pocketsphinx-en-us; without
// it the tests are skipped, not passed.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "phone_viterbi.hpp"
#include "ps_model.hpp"
#include "speaku2/align/acoustic_aligner.hpp"
#include "speaku2/core/error.hpp"
#include "scratch_dir.hpp"

using ::testing::HasSubstr;

namespace speaku2::align::detail {
namespace {

bool haveModel() { return AcousticAligner::modelInstalled(); }

const PsModel& model() {
  static const PsModel m(SPEAKU2_DEFAULT_PS_MODEL);
  return m;
}

int ci(const char* name) { return model().ciPhone(name); }

TEST(PsModel, ReadsTheInstalledModelsTriphones) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  const auto& m = model();
  // What this protects: the reader decodes the binary mdef as PocketSphinx does. The known
  // answers are lines of Debian 12's pocketsphinx-en-us model in its own text form
  // (pocketsphinx_mdef_convert -text): "AH AE P b ... 471 604 775", "AH AE T s ... 468 549 753",
  // "AE R T i ... 238 275 335", "SIL - - - filler ... 96 97 98". Another model numbers its
  // senones otherwise; its 5126 senones identify this one.
  if (m.senoneCount() != 5126) GTEST_SKIP() << "not Debian 12's en-us model: its senone ids are other";
  EXPECT_EQ(m.silence(), ci("SIL"));
  EXPECT_EQ(ci("XX"), -1);
  EXPECT_EQ(m.senones(m.phone(ci("AH"), ci("AE"), ci("P"), WordPos::Begin)), (std::array<int, 3>{471, 604, 775}));
  EXPECT_EQ(m.senones(m.phone(ci("AH"), ci("AE"), ci("T"), WordPos::Single)), (std::array<int, 3>{468, 549, 753}));
  EXPECT_EQ(m.senones(m.phone(ci("AE"), ci("R"), ci("T"), WordPos::Internal)), (std::array<int, 3>{238, 275, 335}));
  EXPECT_EQ(m.senones(m.silence()), (std::array<int, 3>{96, 97, 98}));
  // A filler context counts as silence; a filler base phone has no contexts.
  EXPECT_EQ(m.phone(ci("AH"), ci("+NSN+"), ci("T"), WordPos::Single), m.phone(ci("AH"), ci("SIL"), ci("T"), WordPos::Single));
  EXPECT_EQ(m.phone(ci("SIL"), ci("AH"), ci("T"), WordPos::Internal), m.silence());
  // Every combination resolves (backing off as PocketSphinx does) to a phone with real senones.
  for (int b = 0; b < 42; ++b)
    for (int l = 0; l < 42; l += 5)
      for (int r = 0; r < 42; r += 7) {
        const int p = m.phone(b, l, r, WordPos::Internal);
        ASSERT_GE(p, 0);
        for (int s : m.senones(p)) EXPECT_LT(s, m.senoneCount());
      }
}

TEST(PsModel, TransitionsAreLeftToRightProbabilities) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  const auto& tp = model().transitions(model().phone(ci("AE"), ci("R"), ci("T"), WordPos::Internal));
  for (int from = 0; from < 3; ++from) {
    double sum = 0.0;
    for (int to = 0; to < 4; ++to) {
      const double v = tp[std::size_t(from)][std::size_t(to)];
      if (to < from) {
        EXPECT_TRUE(std::isinf(v) && v < 0) << from << "->" << to;
      }
      sum += std::exp(v);
    }
    EXPECT_NEAR(sum, 1.0, 1e-4) << "row " << from;
  }
}

TEST(PsModel, CorruptModelFileIsAnInputErrorNamingIt) {
  const test::ScratchDir scratch("bad-model");
  const auto dir = scratch.path();
  std::ofstream(dir / "mdef") << "not a model definition";
  try {
    const PsModel m(dir);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_THAT(msg, HasSubstr((dir / "mdef").string())) << msg;
    EXPECT_THAT(msg, HasSubstr("pocketsphinx-en-us")) << msg;
  }
}

/// Scores where every senone is scored but poor (100 units, about 10 nats below the best),
/// except the given senones on the given frames, which are the best (0).
PsScores scoresWith(int frames, const std::vector<std::pair<std::pair<int, int>, std::array<int, 3>>>& best) {
  PsScores s;
  s.unitLn = 1024 * std::log(1.0001);  // the en-us model's log base, scores shifted by 10 bits
  s.senones = model().senoneCount();
  s.frames = frames;
  s.score.assign(std::size_t(frames) * std::size_t(s.senones), 100);
  for (const auto& [range, sen] : best)
    for (int f = range.first; f <= range.second; ++f)
      for (int x : sen) s.score[std::size_t(f) * std::size_t(s.senones) + std::size_t(x)] = 0;
  return s;
}

/// 40 frames of "at" (AE T) between silences: silence best on frames 0-9 and 30-39, the AE
/// that follows silence and precedes T on 10-19, the T after AE before silence on 20-29.
PsScores atBetweenSilences() {
  const auto& m = model();
  const auto sil = m.senones(m.silence());
  const auto ae = m.senones(m.phone(ci("AE"), m.silence(), ci("T"), WordPos::Begin));
  const auto t = m.senones(m.phone(ci("T"), ci("AE"), m.silence(), WordPos::End));
  return scoresWith(40, {{{0, 9}, sil}, {{10, 19}, ae}, {{20, 29}, t}, {{30, 39}, sil}});
}

TEST(PhoneViterbi, PhonesLandWhereTheirSenonesScoreBest) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  const auto& m = model();
  const auto s = atBetweenSilences();
  const auto got = alignPhones(m, s, 0, 40, {{ci("AE"), ci("T")}});
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].startFrame, 10);
  EXPECT_EQ(got[0].endFrame, 19);
  EXPECT_EQ(got[1].startFrame, 20);
  EXPECT_EQ(got[1].endFrame, 29);
  EXPECT_LE(got[0].acousticLn, 0.0);
  // A sub-range: frames from `first`, reported relative to it.
  const auto sub = alignPhones(m, s, 5, 30, {{ci("AE"), ci("T")}});
  ASSERT_EQ(sub.size(), 2u);
  EXPECT_EQ(sub[0].startFrame, 5);
  EXPECT_EQ(sub[1].endFrame, 24);
}

TEST(PhoneViterbi, WordFramesKeepPhonesInsideTheirBand) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  const auto& m = model();
  const auto s = atBetweenSilences();
  ViterbiOptions o;
  o.wordFrames = {{0, 24}};  // the word must end by frame 24
  const auto got = alignPhones(m, s, 0, 40, {{ci("AE"), ci("T")}}, o);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_LE(got[1].endFrame, 24);
  EXPECT_GE(got[1].endFrame - got[1].startFrame + 1, 3) << "three states, one frame each at least";
}

TEST(PhoneViterbi, PosteriorMeansFollowTheViterbiPathWhereTheEvidenceIsClear) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  const auto& m = model();
  const auto s = atBetweenSilences();
  const auto plain = alignPhones(m, s, 0, 40, {{ci("AE"), ci("T")}});
  ASSERT_EQ(plain.size(), 2u);
  EXPECT_EQ(plain[0].meanStart, 10.0) << "without posteriorScale, the Viterbi frames";
  EXPECT_EQ(plain[0].meanEnd, 20.0);
  EXPECT_FALSE(plain[0].posterior);
  ViterbiOptions o;
  o.posteriorScale = 1.0;
  const auto got = alignPhones(m, s, 0, 40, {{ci("AE"), ci("T")}}, o);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_TRUE(got[0].posterior);
  EXPECT_NEAR(got[0].meanStart, 10.0, 0.05);
  EXPECT_NEAR(got[0].meanEnd, 20.0, 0.05);
  EXPECT_NEAR(got[1].meanStart, 20.0, 0.05);
  EXPECT_NEAR(got[1].meanEnd, 30.0, 0.05);
  EXPECT_EQ(got[0].startFrame, plain[0].startFrame) << "the path itself does not change";
  EXPECT_EQ(got[1].endFrame, plain[1].endFrame);
}

TEST(PhoneViterbi, PosteriorMeanSplitsAFrameThatFitsBothPhones) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  const auto& m = model();
  // Frame 20 fits AE and T alike: the Viterbi path gives it to one of them, the posterior mean
  // of the AE-T boundary lies between 20 and 21.
  const auto sil = m.senones(m.silence());
  const auto ae = m.senones(m.phone(ci("AE"), m.silence(), ci("T"), WordPos::Begin));
  const auto t = m.senones(m.phone(ci("T"), ci("AE"), m.silence(), WordPos::End));
  auto s = scoresWith(40, {{{0, 9}, sil}, {{10, 20}, ae}, {{20, 29}, t}, {{30, 39}, sil}});
  ViterbiOptions o;
  o.posteriorScale = 1.0;
  const auto got = alignPhones(m, s, 0, 40, {{ci("AE"), ci("T")}}, o);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_TRUE(got[0].endFrame == 19 || got[0].endFrame == 20) << got[0].endFrame;
  EXPECT_GT(got[0].meanEnd, 20.1);
  EXPECT_LT(got[0].meanEnd, 20.9);
  EXPECT_DOUBLE_EQ(got[1].meanStart, got[0].meanEnd) << "phones of a word touch";
  // A smaller scale widens the posterior but keeps the boundary between the same frames.
  o.posteriorScale = 0.1;
  const auto wide = alignPhones(m, s, 0, 40, {{ci("AE"), ci("T")}}, o);
  ASSERT_EQ(wide.size(), 2u);
  EXPECT_GT(wide[0].meanEnd, 19.5);
  EXPECT_LT(wide[0].meanEnd, 21.5);
}

TEST(PhoneViterbi, PosteriorSpreadIsSmallWhereTheEvidenceIsClearAndWideWhereItIsNot) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  const auto& m = model();
  ViterbiOptions o;
  o.posteriorScale = 1.0;
  const auto clear = alignPhones(m, atBetweenSilences(), 0, 40, {{ci("AE"), ci("T")}}, o);
  ASSERT_EQ(clear.size(), 2u);
  EXPECT_LT(clear[0].sdStart, 0.3);
  EXPECT_LT(clear[0].sdEnd, 0.3);
  EXPECT_LT(clear[1].sdEnd, 0.3);
  // Frames 17-22 fit AE and T alike: the AE-T boundary may be anywhere among them.
  const auto sil = m.senones(m.silence());
  const auto ae = m.senones(m.phone(ci("AE"), m.silence(), ci("T"), WordPos::Begin));
  const auto t = m.senones(m.phone(ci("T"), ci("AE"), m.silence(), WordPos::End));
  const auto s = scoresWith(40, {{{0, 9}, sil}, {{10, 22}, ae}, {{17, 29}, t}, {{30, 39}, sil}});
  const auto vague = alignPhones(m, s, 0, 40, {{ci("AE"), ci("T")}}, o);
  ASSERT_EQ(vague.size(), 2u);
  EXPECT_GT(vague[0].sdEnd, 1.0) << "six frames of doubt";
  EXPECT_LT(vague[0].sdEnd, 2.5);
  EXPECT_DOUBLE_EQ(vague[1].sdStart, vague[0].sdEnd) << "one boundary, one spread";
  EXPECT_LT(vague[0].sdStart, 0.3) << "the silence-AE edge is still clear";
  const auto plain = alignPhones(m, s, 0, 40, {{ci("AE"), ci("T")}});
  ASSERT_EQ(plain.size(), 2u);
  EXPECT_EQ(plain[0].sdEnd, 0.0) << "without posteriorScale, no spread";
}

TEST(PhoneViterbi, NoPathGivesNothing) {
  if (!haveModel()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  const auto& m = model();
  const auto s = scoresWith(5, {});
  EXPECT_TRUE(alignPhones(m, s, 0, 5, {{ci("AE"), ci("T")}}).empty()) << "two phones need six frames";
  EXPECT_TRUE(alignPhones(m, s, 0, 5, {}).empty());
  EXPECT_TRUE(alignPhones(m, s, 3, 5, {{ci("AE")}}).empty()) << "range past the scores";
  EXPECT_TRUE(alignPhones(m, s, 0, 5, {{-1}}).empty()) << "a phone the model lacks";
  // Only unscored senones (a path the decoder never looked at): no alignment.
  PsScores none = s;
  none.score.assign(none.score.size(), PsScores::kUnscored);
  EXPECT_TRUE(alignPhones(m, none, 0, 5, {{ci("AE")}}).empty());
}

}  // namespace
}  // namespace speaku2::align::detail
