// `speaku2 sync --corrections` as an animator runs it: sync, fix one word's times in a copy of
// NAME.words.tsv, sync again with the file; the word keeps the new times exactly, the review
// report lists what to check first, bad files fail with exit code 1 and a message.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "batch_test_util.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/timing_io.hpp"

namespace speaku2::pipeline {
namespace {
namespace fs = std::filesystem;
using testing::CliRun;
using testing::scratch;
using testing::writeText;

CliRun run(const std::string& args) { return testing::runSpeaku2(args); }

TEST(CorrectionsCli, FixedWordIsKeptExactlyAndTheReviewSaysWhatHappened) {
  const auto dir = scratch("corrections_cli");
  const std::string base = "sync " + testing::testAudio("LJ001-0001.wav").string() + " --script " +
                           testing::testAudio("LJ001-0001.txt").string() + " -o " + dir.string() +
                           " --name take --aligner energy --format words,phones";
  const auto first = run(base + " --review");
  ASSERT_EQ(first.exitCode, 0) << first.out;
  const auto chart = core::readChart(dir / "take.words.tsv", 24);
  ASSERT_GT(chart.words.size(), 20u);
  ASSERT_TRUE(fs::exists(dir / "take.review.tsv"));
  ASSERT_TRUE(fs::exists(dir / "take.review.txt"));

  // Word 5 moved by hand; and a word the script does not have ("um") typed in.
  auto fixed = chart;
  fixed.words[4].startSec = chart.words[4].startSec - 0.05;
  fixed.words[4].endSec = chart.words[4].endSec + 0.07;
  core::TimedWord um;
  um.text = "um";
  um.startSec = fixed.words.back().endSec;
  um.endSec = um.startSec;
  fixed.words.push_back(um);
  writeText(dir / "fixed.tsv", core::formatWordsTsv(fixed));
  const auto second = run(base + " --corrections " + (dir / "fixed.tsv").string());
  ASSERT_EQ(second.exitCode, 0) << second.out;
  EXPECT_NE(second.out.find("'um'"), std::string::npos) << second.out;
  const auto after = core::readChart(dir / "take.words.tsv", 24);
  ASSERT_EQ(after.words.size(), chart.words.size());
  EXPECT_NEAR(after.words[4].startSec, fixed.words[4].startSec, 1e-6);
  EXPECT_NEAR(after.words[4].endSec, fixed.words[4].endSec, 1e-6);
  EXPECT_GE(after.words[5].startSec, after.words[4].endSec);
  EXPECT_LE(after.words[3].endSec, after.words[4].startSec);

  const std::string review = core::readTextFile(dir / "take.review.txt");
  EXPECT_NE(review.find("1 corrected"), std::string::npos) << review;
  EXPECT_NE(review.find("1 dropped"), std::string::npos) << review;
  EXPECT_NE(review.find("compared with " + (dir / "take.words.tsv").string()), std::string::npos) << review;
  // Mismatches first: the dropped "um" is the first row of the TSV.
  const std::string tsv = core::readTextFile(dir / "take.review.tsv");
  std::istringstream rows(tsv);
  std::string header, row1;
  std::getline(rows, header);
  std::getline(rows, row1);
  EXPECT_EQ(header, "rank\tissue\tword\tstart\tend\tconfidence\tsource\tedit\tword_index\tnote");
  EXPECT_EQ(row1.rfind("1\tmismatch\tum\t", 0), 0u) << row1;
}

TEST(CorrectionsCli, UnreadableOrForeignCorrectionsFailWithAMessage) {
  const auto dir = scratch("corrections_cli_bad");
  const std::string base = "sync " + testing::testAudio("LJ001-0002.wav").string() + " --script " +
                           testing::testAudio("LJ001-0002.txt").string() + " -o " + dir.string() +
                           " --aligner energy --format words";
  const auto missing = run(base + " --corrections " + (dir / "nope.TextGrid").string());
  EXPECT_EQ(missing.exitCode, 1) << missing.out;
  EXPECT_NE(missing.out.find("nope.TextGrid"), std::string::npos) << missing.out;
  writeText(dir / "other.tsv", "0.1\t0.5\tzebra\n0.6\t0.9\tquartz\n");
  const auto foreign = run(base + " --corrections " + (dir / "other.tsv").string());
  EXPECT_EQ(foreign.exitCode, 1) << foreign.out;
  EXPECT_NE(foreign.out.find("none of its 2 words matches the script"), std::string::npos) << foreign.out;
  writeText(dir / "late.tsv", "0.1\t0.5\tin\n0.6\t99\tbeing\n");
  const auto late = run(base + " --corrections " + (dir / "late.tsv").string());
  EXPECT_EQ(late.exitCode, 1) << late.out;
  EXPECT_NE(late.out.find("outside the audio"), std::string::npos) << late.out;
}

}  // namespace
}  // namespace speaku2::pipeline
