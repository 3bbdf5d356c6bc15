// `speaku2 batch` and `speaku2 batch-merge` as a user runs them: exit codes (0 all ok, 4 some
// failed, 1 nothing to do), what is printed, the files written.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "batch_test_util.hpp"
#include "run_cli.hpp"
#include "speaku2/core/data.hpp"

using ::testing::HasSubstr;
using enum speaku2::apps::ExitCode;

namespace speaku2::pipeline {
namespace {
namespace fs = std::filesystem;
using testing::addClip;
using testing::writeText;

struct CliRun {
  int exitCode;
  std::string out;  ///< stdout, then stderr
};

/// speaku2 ARGS, run without a shell (the scratch folders' names hold a space, as a user's
/// "Voice Lines" folder does).
CliRun run(const std::vector<std::string>& args, const test::CliSetup& setup = {}) {
  const auto r = test::runCli(args, setup);
  return {r.exitCode, r.out + r.err};
}

/// batch IN -o OUT EXTRA...
CliRun runBatch(const fs::path& in, const fs::path& out, std::vector<std::string> extra) {
  std::vector<std::string> args{"batch", in.string(), "-o", out.string()};
  args.insert(args.end(), extra.begin(), extra.end());
  return run(args);
}

TEST(BatchCli, FailedItemsGiveExitCode4AndTheOthersAreWritten) {
  const test::ScratchDir scratch("batch cli partial");
  const fs::path dir = scratch.path();
  addClip(dir / "in", "LJ001-0002", "good");
  writeText(dir / "in" / "orphan.txt", "no recording for this one");
  const auto r = runBatch(dir / "in", dir / "out", {"--aligner", "energy", "--format", "words"});  // stderr is a pipe: JSON lines
  EXPECT_EQ(r.exitCode, kExitPartialFailure) << r.out;
  EXPECT_THAT(r.out, HasSubstr("batch: 1 ok (0 resumed), 1 failed")) << r.out;
  EXPECT_THAT(r.out, HasSubstr("\"event\":\"done\"")) << r.out;
  EXPECT_THAT(r.out, HasSubstr("orphan.txt: script without a recording")) << r.out;
  EXPECT_TRUE(fs::exists(dir / "out" / "good.words.tsv"));
  const auto summary = core::readTextFile(dir / "out" / "batch-summary.tsv");
  EXPECT_THAT(summary, HasSubstr("good\tok\t")) << summary;
  EXPECT_THAT(summary, HasSubstr("orphan\tfailed\t")) << summary;
}

TEST(BatchCli, ShardedRunsMergeIntoOneSummary) {
  const test::ScratchDir scratch("batch cli shards");
  const fs::path dir = scratch.path();
  for (int i = 0; i < 4; ++i) addClip(dir / "in", "LJ001-0002", "t" + std::to_string(i));
  std::vector<std::string> parts;
  for (int k = 1; k <= 2; ++k) {
    const auto r = runBatch(dir / "in", dir / "out",
                            {"--aligner", "energy", "--format", "words", "--progress", "none", "--shard",
                             std::to_string(k) + "/2"});
    EXPECT_EQ(r.exitCode, kExitOk) << r.out;
    parts.push_back((dir / "out" / ("batch-summary." + std::to_string(k) + "-of-2.json")).string());
  }
  const auto merge = [&](const fs::path& outDir) {
    std::vector<std::string> args{"batch-merge"};
    args.insert(args.end(), parts.begin(), parts.end());
    args.insert(args.end(), {"-o", outDir.string()});
    return run(args);
  };
  const auto m = merge(dir);
  EXPECT_EQ(m.exitCode, kExitOk) << m.out;
  EXPECT_THAT(m.out, HasSubstr("batch-merge: 2 summaries, 4 recordings: 4 ok, 0 failed")) << m.out;
  EXPECT_TRUE(fs::exists(dir / "batch-summary.tsv"));
  // A folder that does not exist yet is created, as batch creates its OUTDIR.
  const auto created = merge(dir / "merged" / "all");
  EXPECT_EQ(created.exitCode, kExitOk) << created.out;
  EXPECT_TRUE(fs::exists(dir / "merged" / "all" / "batch-summary.tsv"));
  EXPECT_TRUE(fs::exists(dir / "merged" / "all" / "batch-summary.json"));
}

TEST(BatchCli, AManifestPipedInTakesItsPathsFromTheCurrentFolder) {
  // cat l.tsv | speaku2 batch /dev/stdin: the manifest has no folder; /dev is not it.
  const test::ScratchDir scratch("batch cli stdin");
  const fs::path dir = scratch.path();
  addClip(dir / "takes", "LJ001-0002", "a");
  writeText(dir / "l.tsv", "takes/a.wav\ttakes/a.txt\n");
  const auto r = run({"batch", "/dev/stdin", "-o", "out", "--aligner", "energy", "--format", "words", "--progress", "none"},
                     {.workingDir = dir, .stdinText = core::readTextFile(dir / "l.tsv")});
  EXPECT_EQ(r.exitCode, kExitOk) << r.out;
  EXPECT_THAT(r.out, HasSubstr("batch: 1 ok (0 resumed), 0 failed")) << r.out;
  EXPECT_TRUE(fs::exists(dir / "out" / "a.words.tsv"));
}

TEST(BatchCli, AManifestWithTwoLinesWritingTheSameNameRunsNothing) {
  const test::ScratchDir scratch("batch cli dupes");
  const fs::path dir = scratch.path();
  addClip(dir, "LJ001-0002", "a");
  addClip(dir, "LJ001-0003", "b");
  const fs::path manifest = dir / "list.tsv";
  writeText(manifest, "a.wav\ta.txt\tscene1/a\nb.wav\tb.txt\tscene1/b\tfps=abc\nb.wav\tb.txt\tscene1/a\n");
  const auto r = runBatch(manifest, dir / "out", {"--aligner", "energy", "--format", "words", "--progress", "none"});
  EXPECT_EQ(r.exitCode, kExitInputError) << r.out;
  EXPECT_THAT(r.out, HasSubstr(manifest.string() + ": line 3: duplicate output name 'scene1/a' (also used by " +
                       manifest.string() + ": line 1)"))
      << r.out;
  EXPECT_FALSE(fs::exists(dir / "out")) << "nothing may run before the manifest is fixed";
  // Fixed names: the fps=abc line fails alone, with the manifest and its line.
  writeText(manifest, "a.wav\ta.txt\tscene1/a\nb.wav\tb.txt\tscene1/b\tfps=abc\n");
  const auto fixed = runBatch(manifest, dir / "out", {"--aligner", "energy", "--format", "words", "--progress", "none"});
  EXPECT_EQ(fixed.exitCode, kExitPartialFailure) << fixed.out;
  const auto summary = core::readTextFile(dir / "out" / "batch-summary.tsv");
  EXPECT_THAT(summary, HasSubstr(manifest.string() + ": line 2: setting fps=abc is not a number"))
      << summary;
  EXPECT_TRUE(fs::exists(dir / "out" / "scene1" / "a.words.tsv"));
}

TEST(BatchCli, MergeRefusesAMissingOrRepeatedShard) {
  const test::ScratchDir scratch("batch cli shard cover");
  const fs::path dir = scratch.path();
  for (int i = 0; i < 4; ++i) addClip(dir / "in", "LJ001-0002", "t" + std::to_string(i));
  for (int k = 1; k <= 2; ++k) {
    const auto r = runBatch(dir / "in", dir / "out",
                            {"--aligner", "energy", "--format", "words", "--progress", "none", "--shard",
                             std::to_string(k) + "/2"});
    ASSERT_EQ(r.exitCode, kExitOk) << r.out;
  }
  const std::string one = (dir / "out" / "batch-summary.1-of-2.tsv").string();
  const auto missing = run({"batch-merge", one, "-o", dir.string()});
  EXPECT_EQ(missing.exitCode, kExitInputError) << missing.out;
  EXPECT_THAT(missing.out, HasSubstr("speaku2: error: batch-merge: shard 2 of 2 is missing (summaries given for shard "
                             "1); pass the summary of every shard K of 2 (batch-summary.K-of-2.json or .tsv), or "
                             "run batch --shard 2/2 first"))
      << missing.out;
  const auto twice = run({"batch-merge", one, one, (dir / "out" / "batch-summary.2-of-2.json").string(), "-o", dir.string()});
  EXPECT_EQ(twice.exitCode, kExitInputError) << twice.out;
  EXPECT_THAT(twice.out, HasSubstr("batch-merge: shard 1 of 2 is given twice (" + one + ", " + one +
                           "); give each shard's summary once"))
      << twice.out;
  EXPECT_FALSE(fs::exists(dir / "batch-summary.tsv")) << "nothing merged";
  EXPECT_FALSE(fs::exists(dir / "batch-summary.json")) << "nothing merged";
  // Summaries without a shard in their names are merged as before.
  fs::copy_file(one, dir / "monday.tsv");
  const auto plain = run({"batch-merge", (dir / "monday.tsv").string(), "-o", dir.string()});
  EXPECT_EQ(plain.exitCode, kExitOk) << plain.out;
}

TEST(BatchCli, NothingToDoAndBadOptionsHaveTheirOwnExitCodes) {
  const test::ScratchDir scratch("batch cli empty");
  const fs::path dir = scratch.path();
  fs::create_directories(dir / "in");
  const auto empty = runBatch(dir / "in", dir / "out", {});
  EXPECT_EQ(empty.exitCode, kExitInputError) << empty.out;
  EXPECT_THAT(empty.out, HasSubstr("no recordings found")) << empty.out;
  addClip(dir / "in", "LJ001-0002", "x");
  const auto shard = runBatch(dir / "in", dir / "out", {"--shard", "3/2"});
  EXPECT_EQ(shard.exitCode, kExitUsage) << shard.out;
  EXPECT_THAT(shard.out, HasSubstr("--shard '3/2' must be K/N")) << shard.out;
  const auto format = runBatch(dir / "in", dir / "out", {"--format", "words,bogus"});
  EXPECT_EQ(format.exitCode, kExitUsage) << format.out;
  EXPECT_THAT(format.out, HasSubstr("unknown format 'bogus'")) << format.out;
  EXPECT_FALSE(fs::exists(dir / "out" / "x.words.tsv"));
}

TEST(BatchCli, ALineThatFailsLeavesNoEmptyFolder) {
  const test::ScratchDir scratch("batch cli failed subfolder");
  const fs::path dir = scratch.path();
  addClip(dir / "in", "LJ001-0002", "good");
  addClip(dir / "in" / "bad", "LJ001-0002", "x");
  writeText(dir / "in" / "bad" / "x.wav", "RIFF, but not a recording");
  const auto r = runBatch(dir / "in", dir / "out", {"--aligner", "energy", "--format", "words", "--progress", "none"});
  EXPECT_EQ(r.exitCode, kExitPartialFailure) << r.out;
  EXPECT_TRUE(fs::exists(dir / "out" / "good.words.tsv"));
  EXPECT_FALSE(fs::exists(dir / "out" / "bad")) << "an empty folder for the failed line";
}

TEST(BatchCli, ABatchLineInASubFolderIsCorrectedWithItsName) {
  // batch keeps scene1/take1's history next to its files (OUTDIR/scene1/.speaku2); sync --name
  // scene1/take1 -o OUTDIR looked in OUTDIR/.speaku2/scene1 instead, found none and locked every
  // word of the corrections file.
  const test::ScratchDir scratch("batch cli subfolder corrections");
  const fs::path dir = scratch.path();
  addClip(dir / "in" / "scene1", "LJ001-0002", "take1");
  const auto b = runBatch(dir / "in", dir / "out", {"--aligner", "energy", "--format", "words", "--progress", "none"});
  ASSERT_EQ(b.exitCode, kExitOk) << b.out;
  ASSERT_TRUE(fs::exists(dir / "out" / "scene1" / ".speaku2" / "take1.history.tsv"));
  const std::string words = core::readTextFile(dir / "out" / "scene1" / "take1.words.tsv");
  writeText(dir / "fixed.tsv", words);  // nothing changed: every word kept
  const auto c = run({"sync", (dir / "in" / "scene1" / "take1.wav").string(), "--script",
                      (dir / "in" / "scene1" / "take1.txt").string(), "-o", (dir / "out").string(), "--name",
                      "scene1/take1", "--aligner", "energy", "--format", "words", "--corrections",
                      (dir / "fixed.tsv").string()});
  EXPECT_EQ(c.exitCode, kExitOk) << c.out;
  const std::string review = core::readTextFile(dir / "out" / "scene1" / "take1.review.txt");
  EXPECT_THAT(review, HasSubstr("0 corrected, 4 kept")) << review;
  EXPECT_THAT(review, HasSubstr("out/scene1/.speaku2/take1.history.tsv")) << review;
  EXPECT_FALSE(fs::exists(dir / "out" / ".speaku2" / "scene1"));
}

}  // namespace
}  // namespace speaku2::pipeline
