// The timing history sync keeps per output name (next to its files, .speaku2/NAME.history.tsv): written
// and read back unchanged, a repeated run adds nothing, old runs are dropped beyond the cap, and
// a damaged file is an error naming its line (and, when writing, is replaced).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "batch_test_util.hpp"
#include "scratch_dir.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/pipeline/timing_history.hpp"

using ::testing::HasSubstr;

namespace speaku2::pipeline {
namespace {
namespace fs = std::filesystem;

TimingRecord record(double shiftSec, WordEdit edit = WordEdit::Aligned) {
  TimingRecord r;
  r.fps = 30;
  for (const char* w : {"Hello", "there"}) {
    core::TimedWord t;
    t.text = w;
    t.startSec = shiftSec + 0.5 * double(r.words.size());
    t.endSec = t.startSec + 0.4;
    r.words.push_back(t);
    r.edits.push_back(edit);
  }
  return r;
}

TEST(TimingHistory, WrittenAndReadBackUnchanged) {
  const test::ScratchDir scratch("timing_history_rw");
  const fs::path dir = scratch.path();
  const fs::path path = timingHistoryPath(dir, "scene1/take");
  // Next to the files, where batch (OUTDIR/scene1) and keys (the chart's folder) look too.
  EXPECT_EQ(path, dir / "scene1" / ".speaku2" / "take.history.tsv");
  EXPECT_EQ(timingHistoryPath(dir / "scene1", "take"), path);
  EXPECT_EQ(timingHistoryPath(dir, "take"), dir / ".speaku2" / "take.history.tsv");
  EXPECT_TRUE(readTimingHistory(path).empty());
  recordTiming(path, record(0.0));
  recordTiming(path, record(0.1234567, WordEdit::Corrected));
  const auto h = readTimingHistory(path);
  ASSERT_EQ(h.size(), 2u);
  EXPECT_EQ(h[0].run, 1);
  EXPECT_EQ(h[1].run, 2);
  EXPECT_DOUBLE_EQ(h[1].fps, 30.0);
  ASSERT_EQ(h[1].words.size(), 2u);
  EXPECT_EQ(h[1].words[1].text, "there");
  EXPECT_DOUBLE_EQ(h[1].words[0].startSec, 0.123457);  // microseconds, as the words TSV
  EXPECT_EQ(h[1].edits[0], WordEdit::Corrected);
  EXPECT_EQ(formatTimingHistory(h), core::readTextFile(path));
}

TEST(TimingHistory, ARepeatedRunAddsNothingAndOldRunsAreDropped) {
  const test::ScratchDir scratch("timing_history_cap");
  const fs::path dir = scratch.path();
  const fs::path path = timingHistoryPath(dir, "take");
  recordTiming(path, record(0.0));
  recordTiming(path, record(0.0));
  EXPECT_EQ(readTimingHistory(path).size(), 1u);
  for (std::size_t i = 1; i <= kMaxTimingRecords + 4; ++i) recordTiming(path, record(0.01 * double(i)));
  const auto h = readTimingHistory(path);
  ASSERT_EQ(h.size(), kMaxTimingRecords);
  EXPECT_EQ(h.back().run, int(kMaxTimingRecords) + 5);
  EXPECT_EQ(h.front().run, 6);
}

TEST(TimingHistory, ADamagedFileNamesItsLineAndIsReplacedOnTheNextRun) {
  const test::ScratchDir scratch("timing_history_bad");
  const fs::path dir = scratch.path();
  const fs::path path = timingHistoryPath(dir, "take");
  testing::writeText(path, "run\tfps\tword\tstart\tend\tedit\n1\t24\thi\t0.1\t0.5\tmoved\n");
  try {
    readTimingHistory(path);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_THAT(m, HasSubstr(path.string() + ": line 2: edit 'moved'")) << m;
    EXPECT_THAT(m, HasSubstr("delete")) << m;
  }
  recordTiming(path, record(0.0));
  EXPECT_EQ(readTimingHistory(path).size(), 1u);
}

TEST(TimingHistory, ARunNumberAnIntCannotHoldIsDamage) {
  // It was read as INT_MIN and written back as runs -2147483648, -2147483647.
  const test::ScratchDir scratch("timing_history_overflow");
  const fs::path dir = scratch.path();
  const fs::path path = timingHistoryPath(dir, "take");
  testing::writeText(path, "run\tfps\tword\tstart\tend\tedit\n99999999999999999999\t24\thi\t0.1\t0.5\taligned\n");
  EXPECT_THAT([&] { (void)readTimingHistory(path); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("run '99999999999999999999' is not a run number")));
  recordTiming(path, record(0.0));  // replaced, as any damaged history
  const auto history = readTimingHistory(path);
  ASSERT_EQ(history.size(), 1u);
  EXPECT_EQ(history[0].run, 1);
}

}  // namespace
}  // namespace speaku2::pipeline
