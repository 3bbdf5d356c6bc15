// Constrained alignment: locked words keep their times exactly and the inner aligner is run on
// exactly the spans between them. The inner aligner here is a small deterministic one defined in
// the test (words evenly over the range it is given, one phone per word, and it records each call)
// so that the span arithmetic can be checked exactly; it is not a stand-in for a library.
#include "speaku2/align/constrained.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <mutex>
#include <string>
#include <vector>

#include "speaku2/core/error.hpp"

using ::testing::HasSubstr;

namespace speaku2::align {
namespace {

struct Call {
  double startSec, endSec;
  std::size_t words;
};

class EvenAligner : public Aligner {
 public:
  std::string name() const override { return "even"; }
  core::TimingChart align(const AlignInput& input) const override {
    const double lo = input.rangeStartSec;
    const double hi = input.rangeEndSec < 0 ? input.signal->durationSec() : input.rangeEndSec;
    calls.push_back({lo, hi, input.words.size()});
    if (failBelowSec > 0 && hi - lo < failBelowSec) throw InputError("energy: no speech found");
    core::TimingChart c;
    const double step = (hi - lo - 2 * edgeGapSec) / double(input.words.size());
    for (std::size_t i = 0; i < input.words.size(); ++i) {
      core::TimedWord w;
      w.text = input.words[i].text;
      w.startSec = lo + edgeGapSec + step * double(i);
      w.endSec = lo + edgeGapSec + step * double(i + 1);
      w.confidence = 0.8;
      w.source = core::TimingSource::Energy;
      c.words.push_back(w);
      c.phones.push_back({"AH", w.startSec, w.endSec, int(i), 0.8});
    }
    return c;
  }
  mutable std::vector<Call> calls;
  double failBelowSec = 0.0;
  double edgeGapSec = 0.0;  ///< words start this far into the range and end this far before its end
};

struct Fixture {
  audio::Signal signal;
  AlignInput input;
  explicit Fixture(std::vector<std::string> words, double seconds = 10.0) {
    signal.samples.assign(std::size_t(seconds * audio::kAnalysisRateHz), 0.0f);
    input.signal = &signal;
    input.sourceName = "take1.wav";
    for (auto& w : words) {
      core::ScriptWord s;
      s.text = w;
      s.typed = w;
      input.words.push_back(s);
      core::Pronunciation p;
      p.slots.resize(w.size());
      input.pronunciations.push_back(p);
    }
  }
};

void expectInvariants(const core::TimingChart& c, const AlignInput& in) {
  ASSERT_EQ(c.words.size(), in.words.size());
  for (std::size_t i = 0; i < c.words.size(); ++i) {
    EXPECT_EQ(c.words[i].text, in.words[i].text);
    EXPECT_LE(c.words[i].startSec, c.words[i].endSec);
    EXPECT_GE(c.words[i].startSec, 0.0);
    EXPECT_LE(c.words[i].endSec, in.signal->durationSec() + 1e-9);
    if (i > 0) {
      EXPECT_GE(c.words[i].startSec, c.words[i - 1].endSec - 1e-9) << "overlap at " << i;
    }
    EXPECT_GE(c.words[i].confidence, 0.0);
    EXPECT_LE(c.words[i].confidence, 1.0);
  }
}

TEST(Constrained, WithoutLocksIsTheInnerAligner) {
  Fixture f({"one", "two", "three"});
  EvenAligner inner;
  const auto r = alignWithLocks(inner, f.input);
  ASSERT_EQ(inner.calls.size(), 1u);
  EXPECT_DOUBLE_EQ(inner.calls[0].startSec, 0.0);
  EXPECT_DOUBLE_EQ(r.chart.words[2].endSec, 10.0);
  EXPECT_TRUE(r.diagnostics.empty());
}

TEST(Constrained, LockedWordExactAndSpansAlignedOnTheirOwnRanges) {
  Fixture f({"a", "bb", "ccc", "dd", "e"});
  f.input.locks = {{2, 4.25, 5.125}};
  EvenAligner inner;
  const auto r = alignWithLocks(inner, f.input);
  expectInvariants(r.chart, f.input);
  EXPECT_EQ(r.chart.words[2].source, core::TimingSource::Locked);
  EXPECT_DOUBLE_EQ(r.chart.words[2].startSec, 4.25);
  EXPECT_DOUBLE_EQ(r.chart.words[2].endSec, 5.125);
  EXPECT_DOUBLE_EQ(r.chart.words[2].confidence, 1.0);
  // Spans: words 0-1 in [0, 4.25], the locked word alone for its phones, words 3-4 in [5.125, 10].
  ASSERT_EQ(inner.calls.size(), 3u);
  EXPECT_DOUBLE_EQ(inner.calls[0].startSec, 0.0);
  EXPECT_DOUBLE_EQ(inner.calls[0].endSec, 4.25);
  EXPECT_EQ(inner.calls[0].words, 2u);
  EXPECT_DOUBLE_EQ(inner.calls[1].startSec, 4.25);
  EXPECT_EQ(inner.calls[1].words, 1u);
  EXPECT_DOUBLE_EQ(inner.calls[2].startSec, 5.125);
  EXPECT_DOUBLE_EQ(inner.calls[2].endSec, 10.0);
  // The neighbours follow the lock: word 1 ends where the locked word starts.
  EXPECT_DOUBLE_EQ(r.chart.words[1].endSec, 4.25);
  EXPECT_DOUBLE_EQ(r.chart.words[3].startSec, 5.125);
  // Phones are renumbered to the whole script and stay inside their word.
  ASSERT_EQ(r.chart.phones.size(), 5u);
  for (const auto& p : r.chart.phones) {
    const auto& w = r.chart.words[std::size_t(p.wordIndex)];
    EXPECT_GE(p.startSec, w.startSec - 1e-9);
    EXPECT_LE(p.endSec, w.endSec + 1e-9);
  }
}

TEST(Constrained, ReAlignedWordsTouchALockTheyStartOrEndWithinAFrameOf) {
  // The acoustic decoder puts a boundary on a span's first frame 7.8 ms in: a word already under
  // way where the lock ends started 7.8 ms after it, a sliver of silence between the two.
  Fixture f({"a", "bb", "ccc", "dd", "e"});
  f.input.locks = {{2, 4.25, 5.125}};
  EvenAligner inner;
  inner.edgeGapSec = 0.0078;
  const auto r = alignWithLocks(inner, f.input);
  expectInvariants(r.chart, f.input);
  EXPECT_DOUBLE_EQ(r.chart.words[1].endSec, 4.25);    // ends where the lock starts
  EXPECT_DOUBLE_EQ(r.chart.words[3].startSec, 5.125);  // starts where the lock ends
  EXPECT_DOUBLE_EQ(r.chart.words[0].startSec, 0.0078);  // no lock at the audio's start: as aligned
  EXPECT_DOUBLE_EQ(r.chart.words[4].endSec, 10.0 - 0.0078);
  for (const auto& p : r.chart.phones) {
    if (p.wordIndex == 3) {
      EXPECT_DOUBLE_EQ(p.startSec, 5.125);
    }
    if (p.wordIndex == 1) {
      EXPECT_DOUBLE_EQ(p.endSec, 4.25);
    }
  }
  // A real pause next to the lock stays.
  EvenAligner pausing;
  pausing.edgeGapSec = 0.03;
  const auto paused = alignWithLocks(pausing, f.input);
  EXPECT_DOUBLE_EQ(paused.chart.words[3].startSec, 5.125 + 0.03);
  EXPECT_DOUBLE_EQ(paused.chart.words[1].endSec, 4.25 - 0.03);
}

TEST(Constrained, AdjacentLocksAndEdgesLeaveNoEmptySpanCalls) {
  Fixture f({"a", "b", "c", "d"});
  f.input.locks = {{0, 0.5, 1.0}, {1, 1.0, 1.5}, {3, 8.0, 9.0}};
  EvenAligner inner;
  const auto r = alignWithLocks(inner, f.input);
  expectInvariants(r.chart, f.input);
  // Phone calls for the runs of locked words {0, 1} and {3}, plus one span (word 2 in [1.5, 8.0]).
  ASSERT_EQ(inner.calls.size(), 3u);
  EXPECT_DOUBLE_EQ(inner.calls[0].startSec, 0.5);
  EXPECT_DOUBLE_EQ(inner.calls[0].endSec, 1.5);
  EXPECT_EQ(inner.calls[0].words, 2u);
  EXPECT_DOUBLE_EQ(r.chart.words[2].startSec, 1.5);
  EXPECT_DOUBLE_EQ(r.chart.words[2].endSec, 8.0);
  EXPECT_EQ(r.chart.words[2].source, core::TimingSource::Energy);
}

TEST(Constrained, TooShortSpanIsSpreadAndReported) {
  Fixture f({"a", "bb", "ccc", "d"});
  f.input.locks = {{0, 1.0, 2.0}, {3, 2.04, 3.0}};  // 40 ms for two words
  EvenAligner inner;
  const auto r = alignWithLocks(inner, f.input);
  expectInvariants(r.chart, f.input);
  EXPECT_EQ(r.chart.words[1].source, core::TimingSource::Fallback);
  EXPECT_DOUBLE_EQ(r.chart.words[1].confidence, kSpreadConfidence);
  // Spread by phoneme count 2:3 over 40 ms.
  EXPECT_NEAR(r.chart.words[1].endSec, 2.0 + 0.04 * 2.0 / 5.0, 1e-9);
  ASSERT_EQ(r.diagnostics.size(), 1u);
  EXPECT_THAT(r.diagnostics[0], HasSubstr("2 words between 2.000 and 2.040 s ('bb'..'ccc'): too little time"))
      << r.diagnostics[0];
}

TEST(Constrained, InnerFailureIsSpreadWithTheReason) {
  Fixture f({"a", "b", "c"});
  f.input.locks = {{2, 9.0, 9.5}};
  EvenAligner inner;
  inner.failBelowSec = 100.0;  // every span fails
  const auto r = alignWithLocks(inner, f.input);
  expectInvariants(r.chart, f.input);
  EXPECT_DOUBLE_EQ(r.chart.words[2].startSec, 9.0);
  EXPECT_EQ(r.chart.words[0].source, core::TimingSource::Fallback);
  ASSERT_EQ(r.diagnostics.size(), 1u);
  EXPECT_THAT(r.diagnostics[0], HasSubstr("even aligner failed (energy: no speech found)"))
      << r.diagnostics[0];
  EXPECT_TRUE(r.chart.phones.empty());  // the locked word's phone pass failed too: no phones
}

struct BadLocks {
  const char* name;
  std::vector<WordLock> locks;
  const char* message;
};

class LockErrorTest : public ::testing::TestWithParam<BadLocks> {};

TEST_P(LockErrorTest, MessageNamesTheWordAndRule) {
  Fixture f({"hello", "there", "world"}, 3.0);
  f.input.locks = GetParam().locks;
  EvenAligner inner;
  try {
    alignWithLocks(inner, f.input);
    FAIL() << "accepted " << GetParam().name;
  } catch (const InputError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr(GetParam().message)) << e.what();
  }
  EXPECT_TRUE(inner.calls.empty());  // validated before any work
}

INSTANTIATE_TEST_SUITE_P(
    Invalid, LockErrorTest,
    ::testing::Values(
        BadLocks{"PastTheScript", {{3, 0.0, 1.0}}, "take1.wav: locked word index 4 is past the script's 3 words"},
        BadLocks{"Twice", {{1, 0.0, 1.0}, {1, 1.0, 2.0}}, "word 2 'there' is locked twice"},
        BadLocks{"EndBeforeStart", {{0, 1.0, 0.5}}, "word 1 'hello' ends at 0.500 s, before its start 1.000 s"},
        BadLocks{"OutsideAudio", {{2, 2.5, 3.5}}, "word 3 'world' (2.500-3.500 s) is outside the audio (0.000-3.000 s)"},
        BadLocks{"OutOfOrder", {{0, 2.0, 2.5}, {2, 1.0, 1.5}},
                 "word 3 'world' starts at 1.000 s, before word 1 'hello' ends (2.500 s)"}),
    [](const ::testing::TestParamInfo<BadLocks>& p) { return std::string(p.param.name); });

}  // namespace
}  // namespace speaku2::align
