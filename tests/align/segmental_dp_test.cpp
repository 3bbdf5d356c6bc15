// The energy aligner's segmental programme (frame_scores.hpp): the pruned programme that
// segmentalAlign runs (bounds from a relaxation, docs/energy-aligner.md "Speed") must place
// every unit exactly where the programme without pruning does, with the same confidences, on
// real speech (the bundled LJ clips, whole and joined) and on seeded noise, where the
// relaxation is far from the exact best and the first floors fail; and the portable inner loop
// (DpKernel::Portable) and the AVX2 one must give the same placement as the fastest (AVX-512
// where the processor has it).
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "frame_scores.hpp"
#include "speaku2/align/segmenter.hpp"
#include "speaku2/audio/features.hpp"
#include "speaku2/audio/signal.hpp"

namespace speaku2::align::detail {
namespace {

/// About 11 phones per second of speech (the LJ clips' rate), in words of 1-6 phones, every
/// third word after punctuation; classes and mean durations drawn from `rng`.
std::vector<DpUnit> randomUnits(std::mt19937& rng, int count) {
  std::uniform_int_distribution<int> cls(1, kBroadClassCount - 1), wordLen(1, 6), punct(0, 2);
  std::uniform_real_distribution<double> mean(0.04, 0.14), sdShare(0.2, 0.9);
  std::vector<DpUnit> units;
  while (int(units.size()) < count) {
    const int n = std::min(wordLen(rng), count - int(units.size()));
    const bool pause = !units.empty() && punct(rng) == 0;
    for (int k = 0; k < n; ++k) {
      DpUnit u;
      u.cls = cls(rng);
      u.meanSec = mean(rng);
      u.sdSec = u.meanSec * sdShare(rng);
      u.wordFirst = k == 0;
      u.wordLast = k + 1 == n;
      u.pauseBefore = k == 0 && pause;
      units.push_back(u);
    }
  }
  return units;
}

void expectSamePlacement(const FrameScores& scores, const std::vector<DpUnit>& units, double hopSec) {
  const std::size_t n = units.size();
  const std::vector<int> lo(n, 0), hi(n, scores.frames());
  const DpResult pruned = segmentalAlignBanded(scores, units, hopSec, lo, hi, true);
  const DpResult full = segmentalAlignBanded(scores, units, hopSec, lo, hi, false);
  // The portable inner loop (SSE2) and the AVX2 one give the same bits as the fastest (AVX-512
  // or AVX2 where there is).
  const DpResult prunedPortable = segmentalAlignBanded(scores, units, hopSec, lo, hi, true, DpKernel::Portable);
  const DpResult fullPortable = segmentalAlignBanded(scores, units, hopSec, lo, hi, false, DpKernel::Portable);
  const DpResult prunedAvx2 = segmentalAlignBanded(scores, units, hopSec, lo, hi, true, DpKernel::Avx2);
  ASSERT_EQ(pruned.segments.size(), n);
  ASSERT_EQ(full.segments.size(), n);
  ASSERT_EQ(prunedPortable.segments.size(), n);
  ASSERT_EQ(fullPortable.segments.size(), n);
  ASSERT_EQ(prunedAvx2.segments.size(), n);
  for (std::size_t j = 0; j < n; ++j) {
    for (const DpResult* other : {&pruned, &prunedPortable, &fullPortable, &prunedAvx2}) {
      EXPECT_EQ(other->segments[j].startFrame, full.segments[j].startFrame) << "unit " << j;
      EXPECT_EQ(other->segments[j].endFrame, full.segments[j].endFrame) << "unit " << j;
      EXPECT_EQ(other->segments[j].confidence, full.segments[j].confidence) << "unit " << j;
    }
  }
  // The placement is one: in order, without overlaps, inside the frames.
  for (std::size_t j = 0; j < n; ++j) {
    EXPECT_LT(full.segments[j].startFrame, full.segments[j].endFrame);
    if (j > 0) {
      EXPECT_LE(full.segments[j - 1].endFrame, full.segments[j].startFrame);
    }
  }
  EXPECT_GE(full.segments.front().startFrame, 0);
  EXPECT_LE(full.segments.back().endFrame, scores.frames());
}

audio::Signal ljClips(const std::vector<std::string>& ids) {
  audio::Signal joined;
  for (const auto& id : ids) {
    const audio::Signal s = audio::loadAudio(std::string(SPEAKU2_SOURCE_DIR) + "/test_audio/" + id + ".wav");
    joined.sampleRateHz = s.sampleRateHz;
    joined.samples.insert(joined.samples.end(), s.samples.begin(), s.samples.end());
    joined.samples.insert(joined.samples.end(), std::size_t(s.sampleRateHz / 2), 0.0f);  // 0.5 s pause
  }
  return joined;
}

struct SpeechCase {
  std::vector<std::string> clips;
  unsigned seed;
};

class SegmentalProgrammeOnSpeech : public ::testing::TestWithParam<SpeechCase> {};

TEST_P(SegmentalProgrammeOnSpeech, PrunedPlacesEveryUnitAsTheFullProgramme) {
  const audio::Signal sig = ljClips(GetParam().clips);
  const audio::Features f = audio::analyze(sig);
  const FrameScores scores(f, findSpeechIslands(f));
  std::mt19937 rng(GetParam().seed);
  const double sec = double(f.size()) * f.hopSec;
  expectSamePlacement(scores, randomUnits(rng, int(sec * 11.0)), f.hopSec);
}

INSTANTIATE_TEST_SUITE_P(Lj, SegmentalProgrammeOnSpeech,
                         ::testing::Values(SpeechCase{{"LJ001-0001"}, 1u}, SpeechCase{{"LJ001-0002"}, 2u},
                                           SpeechCase{{"LJ001-0001", "LJ001-0002", "LJ001-0003"}, 3u}));

class SegmentalProgrammeOnNoise : public ::testing::TestWithParam<unsigned> {};

/// Seeded noise features: nothing fits any class well, so the relaxation's best is far above
/// the exact one and the first floors fail; the result must still be the full programme's.
TEST_P(SegmentalProgrammeOnNoise, PrunedPlacesEveryUnitAsTheFullProgramme) {
  std::mt19937 rng(GetParam());
  std::normal_distribution<float> energy(-30.0f, 15.0f), band(-15.0f, 10.0f);
  std::uniform_real_distribution<float> voicing(0.0f, 1.0f);
  audio::Features f;
  constexpr int kFrames = 1200;
  for (int t = 0; t < kFrames; ++t) {
    f.energyDb.push_back(energy(rng));
    f.voicing.push_back(voicing(rng));
    f.highBandDb.push_back(f.energyDb.back() + band(rng));
    f.lowBandDb.push_back(f.energyDb.back() + band(rng));
  }
  f.flux.assign(kFrames, 0.0f);
  f.zcr.assign(kFrames, 0.0f);
  f.pitchHz.assign(kFrames, 0.0f);
  const std::vector<SpeechIsland> islands{{1.0, 5.0}, {5.5, 11.5}};
  const FrameScores scores(f, islands);
  expectSamePlacement(scores, randomUnits(rng, 110), f.hopSec);
}

INSTANTIATE_TEST_SUITE_P(Seeds, SegmentalProgrammeOnNoise, ::testing::Values(11u, 12u, 13u));

}  // namespace
}  // namespace speaku2::align::detail
