// Batch outputs are never silently lost: --resume checks each finished line's outputs against
// the sizes and hashes its record holds, and a batch into a folder of an earlier one keeps the
// earlier lines in the summary (TSV and JSON written as one set).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "batch_test_util.hpp"
#include "scratch_dir.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/pipeline/batch.hpp"

namespace speaku2::pipeline {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::addClip;
using testing::fastOptions;
using testing::notes;
using testing::rec;
using testing::writeText;

TEST(BatchResume, AnEmptiedOrEditedOutputIsRedoneAndSaidSo) {
  const test::ScratchDir scratch("batch_rel_resume");
  const fs::path dir = scratch.path();
  addClip(dir / "in", "LJ001-0002", "a");
  addClip(dir / "in", "LJ001-0002", "b");
  addClip(dir / "in", "LJ001-0002", "c");
  auto opts = fastOptions(dir / "out");
  ASSERT_EQ(runBatch(collectInputs(dir / "in"), opts, nullptr).ok(), 3);
  const std::string words = core::readTextFile(dir / "out" / "a.words.tsv");
  ASSERT_FALSE(words.empty());
  writeText(dir / "out" / "a.words.tsv", "");  // emptied, e.g. by a full disk elsewhere
  std::string chart = core::readTextFile(dir / "out" / "b.chart.txt");
  chart[0] = chart[0] == 'x' ? 'y' : 'x';  // same size, other content
  writeText(dir / "out" / "b.chart.txt", chart);
  opts.resume = true;
  const auto second = runBatch(collectInputs(dir / "in"), opts, nullptr);
  EXPECT_FALSE(rec(second, "a").resumed);
  EXPECT_THAT(notes(rec(second, "a")), HasSubstr("resume: done again: a.words.tsv has 0 bytes"));
  EXPECT_FALSE(rec(second, "b").resumed);
  EXPECT_THAT(notes(rec(second, "b")), HasSubstr("resume: done again: b.chart.txt has changed since it was written"));
  EXPECT_TRUE(rec(second, "c").resumed);
  EXPECT_EQ(core::readTextFile(dir / "out" / "a.words.tsv"), words);
  // Now intact again: all three resume.
  const auto third = runBatch(collectInputs(dir / "in"), opts, nullptr);
  for (const char* n : {"a", "b", "c"}) EXPECT_TRUE(rec(third, n).resumed) << n;
}

TEST(BatchSummaryFile, ASecondBatchIntoTheFolderKeepsTheFirstsLines) {
  const test::ScratchDir scratch("batch_rel_merge");
  const fs::path dir = scratch.path();
  addClip(dir / "one", "LJ001-0002", "a");
  addClip(dir / "two", "LJ001-0002", "b");
  auto opts = fastOptions(dir / "out");
  ASSERT_EQ(runBatch(collectInputs(dir / "one"), opts, nullptr).ok(), 1);
  const auto second = runBatch(collectInputs(dir / "two"), opts, nullptr);
  EXPECT_EQ(second.records.size(), 1u) << "the run's own totals are its own";
  for (const char* ext : {".tsv", ".json"}) {
    const auto merged = parseSummary(core::readTextFile(dir / "out" / (std::string("batch-summary") + ext)), ext);
    ASSERT_EQ(merged.records.size(), 2u) << ext;
    EXPECT_EQ(merged.records[0].name, "a");
    EXPECT_EQ(merged.records[1].name, "b");
  }
}

TEST(BatchSummaryFile, ADamagedEarlierSummaryIsRefusedBeforeAnyWork) {
  const test::ScratchDir scratch("batch_rel_damaged");
  const fs::path dir = scratch.path();
  addClip(dir / "in", "LJ001-0002", "a");
  writeText(dir / "out" / "batch-summary.json", "{\"version\": 1, \"items\": [");
  auto opts = fastOptions(dir / "out");
  try {
    runBatch(collectInputs(dir / "in"), opts, nullptr);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("batch-summary.json"));
    EXPECT_THAT(e.what(), HasSubstr("move "));
  }
  EXPECT_FALSE(fs::exists(dir / "out" / "a.words.tsv"));
}

}  // namespace
}  // namespace speaku2::pipeline
