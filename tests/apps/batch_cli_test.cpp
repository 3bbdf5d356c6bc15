// `speaku2 batch` and `speaku2 batch-merge` as a user runs them: exit codes (0 all ok, 4 some
// failed, 1 nothing to do), what is printed, the files written.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "batch_test_util.hpp"
#include "speaku2/core/data.hpp"

namespace speaku2::pipeline {
namespace {
namespace fs = std::filesystem;
using testing::addClip;
using testing::CliRun;
using testing::scratch;
using testing::writeText;

CliRun run(const std::string& args) { return testing::runSpeaku2(args); }

TEST(BatchCli, FailedItemsGiveExitCode4AndTheOthersAreWritten) {
  const auto dir = scratch("batch_cli_partial");
  addClip(dir / "in", "LJ001-0002", "good");
  writeText(dir / "in" / "orphan.txt", "no recording for this one");
  const auto r = run("batch " + (dir / "in").string() + " -o " + (dir / "out").string() +
                     " --aligner energy --format words");  // stderr is a pipe: JSON lines
  EXPECT_EQ(r.exitCode, 4) << r.out;
  EXPECT_NE(r.out.find("batch: 1 ok (0 resumed), 1 failed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"event\":\"done\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("orphan.txt: script without a recording"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir / "out" / "good.words.tsv"));
  const auto summary = core::readTextFile(dir / "out" / "batch-summary.tsv");
  EXPECT_NE(summary.find("good\tok\t"), std::string::npos) << summary;
  EXPECT_NE(summary.find("orphan\tfailed\t"), std::string::npos) << summary;
}

TEST(BatchCli, ShardedRunsMergeIntoOneSummary) {
  const auto dir = scratch("batch_cli_shards");
  for (int i = 0; i < 4; ++i) addClip(dir / "in", "LJ001-0002", "t" + std::to_string(i));
  std::string parts;
  for (int k = 1; k <= 2; ++k) {
    const auto r = run("batch " + (dir / "in").string() + " -o " + (dir / "out").string() +
                       " --aligner energy --format words --progress none --shard " +
                       std::to_string(k) + "/2");
    EXPECT_EQ(r.exitCode, 0) << r.out;
    parts += " " + (dir / "out" / ("batch-summary." + std::to_string(k) + "-of-2.json")).string();
  }
  const auto m = run("batch-merge" + parts + " -o " + dir.string());
  EXPECT_EQ(m.exitCode, 0) << m.out;
  EXPECT_NE(m.out.find("batch-merge: 2 summaries, 4 recordings: 4 ok, 0 failed"), std::string::npos) << m.out;
  EXPECT_TRUE(fs::exists(dir / "batch-summary.tsv"));
  // A folder that does not exist yet is created, as batch creates its OUTDIR.
  const auto created = run("batch-merge" + parts + " -o " + (dir / "merged" / "all").string());
  EXPECT_EQ(created.exitCode, 0) << created.out;
  EXPECT_TRUE(fs::exists(dir / "merged" / "all" / "batch-summary.tsv"));
  EXPECT_TRUE(fs::exists(dir / "merged" / "all" / "batch-summary.json"));
}

TEST(BatchCli, AManifestPipedInTakesItsPathsFromTheCurrentFolder) {
  // cat l.tsv | speaku2 batch /dev/stdin: the manifest has no folder; /dev is not it.
  const auto dir = scratch("batch_cli_stdin");
  addClip(dir / "takes", "LJ001-0002", "a");
  writeText(dir / "l.tsv", "takes/a.wav\ttakes/a.txt\n");
  const auto r = testing::runShell("cd " + dir.string() + " && cat l.tsv | " + SPEAKU2_BINARY +
                                   " batch /dev/stdin -o out --aligner energy --format words --progress none");
  EXPECT_EQ(r.exitCode, 0) << r.out;
  EXPECT_NE(r.out.find("batch: 1 ok (0 resumed), 0 failed"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir / "out" / "a.words.tsv"));
}

TEST(BatchCli, AManifestWithTwoLinesWritingTheSameNameRunsNothing) {
  const auto dir = scratch("batch_cli_dupes");
  addClip(dir, "LJ001-0002", "a");
  addClip(dir, "LJ001-0003", "b");
  const fs::path manifest = dir / "list.tsv";
  writeText(manifest, "a.wav\ta.txt\tscene1/a\nb.wav\tb.txt\tscene1/b\tfps=abc\nb.wav\tb.txt\tscene1/a\n");
  const auto r = run("batch " + manifest.string() + " -o " + (dir / "out").string() +
                     " --aligner energy --format words --progress none");
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.out.find(manifest.string() + ": line 3: duplicate output name 'scene1/a' (also used by " +
                       manifest.string() + ": line 1)"),
            std::string::npos)
      << r.out;
  EXPECT_FALSE(fs::exists(dir / "out")) << "nothing may run before the manifest is fixed";
  // Fixed names: the fps=abc line fails alone, with the manifest and its line.
  writeText(manifest, "a.wav\ta.txt\tscene1/a\nb.wav\tb.txt\tscene1/b\tfps=abc\n");
  const auto fixed = run("batch " + manifest.string() + " -o " + (dir / "out").string() +
                         " --aligner energy --format words --progress none");
  EXPECT_EQ(fixed.exitCode, 4) << fixed.out;
  const auto summary = core::readTextFile(dir / "out" / "batch-summary.tsv");
  EXPECT_NE(summary.find(manifest.string() + ": line 2: setting fps=abc is not a number"), std::string::npos)
      << summary;
  EXPECT_TRUE(fs::exists(dir / "out" / "scene1" / "a.words.tsv"));
}

TEST(BatchCli, MergeRefusesAMissingOrRepeatedShard) {
  const auto dir = scratch("batch_cli_shard_cover");
  for (int i = 0; i < 4; ++i) addClip(dir / "in", "LJ001-0002", "t" + std::to_string(i));
  for (int k = 1; k <= 2; ++k) {
    const auto r = run("batch " + (dir / "in").string() + " -o " + (dir / "out").string() +
                       " --aligner energy --format words --progress none --shard " + std::to_string(k) + "/2");
    ASSERT_EQ(r.exitCode, 0) << r.out;
  }
  const std::string one = (dir / "out" / "batch-summary.1-of-2.tsv").string();
  const auto missing = run("batch-merge " + one + " -o " + dir.string());
  EXPECT_EQ(missing.exitCode, 1) << missing.out;
  EXPECT_NE(missing.out.find("speaku2: error: batch-merge: shard 2 of 2 is missing (summaries given for shard "
                             "1); pass the summary of every shard K of 2 (batch-summary.K-of-2.json or .tsv), or "
                             "run batch --shard 2/2 first"),
            std::string::npos)
      << missing.out;
  const auto twice = run("batch-merge " + one + " " + one + " " +
                         (dir / "out" / "batch-summary.2-of-2.json").string() + " -o " + dir.string());
  EXPECT_EQ(twice.exitCode, 1) << twice.out;
  EXPECT_NE(twice.out.find("batch-merge: shard 1 of 2 is given twice (" + one + ", " + one +
                           "); give each shard's summary once"),
            std::string::npos)
      << twice.out;
  EXPECT_FALSE(fs::exists(dir / "batch-summary.tsv")) << "nothing merged";
  EXPECT_FALSE(fs::exists(dir / "batch-summary.json")) << "nothing merged";
  // Summaries without a shard in their names are merged as before.
  fs::copy_file(one, dir / "monday.tsv");
  const auto plain = run("batch-merge " + (dir / "monday.tsv").string() + " -o " + dir.string());
  EXPECT_EQ(plain.exitCode, 0) << plain.out;
}

TEST(BatchCli, NothingToDoAndBadOptionsHaveTheirOwnExitCodes) {
  const auto dir = scratch("batch_cli_empty");
  fs::create_directories(dir / "in");
  const auto empty = run("batch " + (dir / "in").string() + " -o " + (dir / "out").string());
  EXPECT_EQ(empty.exitCode, 1) << empty.out;
  EXPECT_NE(empty.out.find("no recordings found"), std::string::npos) << empty.out;
  addClip(dir / "in", "LJ001-0002", "x");
  const auto shard = run("batch " + (dir / "in").string() + " -o " + (dir / "out").string() + " --shard 3/2");
  EXPECT_EQ(shard.exitCode, 2) << shard.out;
  EXPECT_NE(shard.out.find("--shard '3/2' must be K/N"), std::string::npos) << shard.out;
  const auto format = run("batch " + (dir / "in").string() + " -o " + (dir / "out").string() + " --format words,bogus");
  EXPECT_EQ(format.exitCode, 2) << format.out;
  EXPECT_NE(format.out.find("unknown format 'bogus'"), std::string::npos) << format.out;
  EXPECT_FALSE(fs::exists(dir / "out" / "x.words.tsv"));
}

TEST(BatchCli, ALineThatFailsLeavesNoEmptyFolder) {
  const auto dir = scratch("batch_cli_failed_subfolder");
  addClip(dir / "in", "LJ001-0002", "good");
  addClip(dir / "in" / "bad", "LJ001-0002", "x");
  writeText(dir / "in" / "bad" / "x.wav", "RIFF, but not a recording");
  const auto r = run("batch " + (dir / "in").string() + " -o " + (dir / "out").string() +
                     " --aligner energy --format words --progress none");
  EXPECT_EQ(r.exitCode, 4) << r.out;
  EXPECT_TRUE(fs::exists(dir / "out" / "good.words.tsv"));
  EXPECT_FALSE(fs::exists(dir / "out" / "bad")) << "an empty folder for the failed line";
}

TEST(BatchCli, ABatchLineInASubFolderIsCorrectedWithItsName) {
  // batch keeps scene1/take1's history next to its files (OUTDIR/scene1/.speaku2); sync --name
  // scene1/take1 -o OUTDIR looked in OUTDIR/.speaku2/scene1 instead, found none and locked every
  // word of the corrections file.
  const auto dir = scratch("batch_cli_subfolder_corrections");
  addClip(dir / "in" / "scene1", "LJ001-0002", "take1");
  const auto b = run("batch " + (dir / "in").string() + " -o " + (dir / "out").string() +
                     " --aligner energy --format words --progress none");
  ASSERT_EQ(b.exitCode, 0) << b.out;
  ASSERT_TRUE(fs::exists(dir / "out" / "scene1" / ".speaku2" / "take1.history.tsv"));
  const std::string words = core::readTextFile(dir / "out" / "scene1" / "take1.words.tsv");
  writeText(dir / "fixed.tsv", words);  // nothing changed: every word kept
  const auto c = run("sync " + (dir / "in" / "scene1" / "take1.wav").string() + " --script " +
                     (dir / "in" / "scene1" / "take1.txt").string() + " -o " + (dir / "out").string() +
                     " --name scene1/take1 --aligner energy --format words --corrections " + (dir / "fixed.tsv").string());
  EXPECT_EQ(c.exitCode, 0) << c.out;
  const std::string review = core::readTextFile(dir / "out" / "scene1" / "take1.review.txt");
  EXPECT_NE(review.find("0 corrected, 4 kept"), std::string::npos) << review;
  EXPECT_NE(review.find("out/scene1/.speaku2/take1.history.tsv"), std::string::npos) << review;
  EXPECT_FALSE(fs::exists(dir / "out" / ".speaku2" / "scene1"));
}

}  // namespace
}  // namespace speaku2::pipeline
