// Spoken variants end to end (docs/g2p.md, Spoken variants): sync of test_audio/flite_2024_doctor
// (flite saying "In two thousand twenty four, Doctor Smith left." for the script "In 2024, Dr.
// Smith left.") writes the words as said, notes the reading heard, keys the phones of what was
// said, and gives the same files on every run; the energy aligner keeps the first reading; a
// take said in a reading that the first does not fit (test_audio/festival_two_fifty) is aligned.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "run_cli.hpp"
#include "speaku2/align/acoustic_aligner.hpp"

using ::testing::HasSubstr;
using ::testing::Not;
using enum speaku2::apps::ExitCode;

namespace speaku2 {
namespace {
namespace fs = std::filesystem;
using test::runCli;
using test::ScratchDir;
using test::slurp;
using test::testAudio;

/// The third column (the words) of a words.tsv, space-joined.
std::string wordsOf(const std::string& tsv) {
  std::string out;
  std::size_t p = 0;
  while (p < tsv.size()) {
    std::size_t e = tsv.find('\n', p);
    if (e == std::string::npos) e = tsv.size();
    const std::string line = tsv.substr(p, e - p);
    const std::size_t tab = line.rfind('\t');
    if (tab != std::string::npos) out += (out.empty() ? "" : " ") + line.substr(tab + 1);
    p = e + 1;
  }
  return out;
}

TEST(SpokenReadings, SyncWritesTheWordsAsSaidTheSameEveryRun) {
  if (!align::AcousticAligner::modelInstalled()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  ScratchDir scratch("readings");
  const fs::path dir = scratch.path();
  std::vector<std::string> runs;
  for (const char* out : {"a", "b"}) {
    const auto r = runCli({"sync", testAudio("flite_2024_doctor.wav"), "--script", testAudio("flite_2024_doctor.txt"),
                           "-o", (dir / out).string(), "--format", "words,phones,chart-json,json"});
    ASSERT_EQ(r.exitCode, kExitOk) << r.err;
    EXPECT_THAT(r.err, HasSubstr("flite_2024_doctor.txt line 1) heard as \"two thousand twenty four\", "
                                 "not \"twenty twenty four\""));
    EXPECT_THAT(r.err, Not(HasSubstr("'Dr.'"))) << "doctor was said: no note";
    runs.push_back(slurp(dir / out / "flite_2024_doctor.words.tsv") + slurp(dir / out / "flite_2024_doctor.phones.tsv") +
                   slurp(dir / out / "flite_2024_doctor.keys.json"));
  }
  EXPECT_EQ(runs[0], runs[1]) << "the same input gives the same output";
  EXPECT_EQ(wordsOf(slurp(dir / "a" / "flite_2024_doctor.words.tsv")), "In two thousand twenty four doctor Smith left");
  // The chart's phones are those of the words said: "thousand" has TH AW Z.
  EXPECT_THAT(slurp(dir / "a" / "flite_2024_doctor.phones.tsv"), HasSubstr("\tTH\n"));
  EXPECT_THAT(slurp(dir / "a" / "flite_2024_doctor.chart.json"), HasSubstr("\"word\": \"thousand\""));
}

TEST(SpokenReadings, ACorrectedChartOfTheWordsAsSaidLinesUpWithTheScript) {
  if (!align::AcousticAligner::modelInstalled()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  ScratchDir scratch("readings-corrections");
  const fs::path dir = scratch.path();
  const std::vector<std::string> base = {"sync", testAudio("flite_2024_doctor.wav"), "--script",
                                         testAudio("flite_2024_doctor.txt"), "--format", "words,chart-json"};
  auto first = base;
  first.insert(first.end(), {"-o", (dir / "a").string()});
  ASSERT_EQ(runCli(first).exitCode, kExitOk);
  auto corrected = base;
  corrected.insert(corrected.end(), {"-o", (dir / "b").string(), "--corrections",
                                     (dir / "a" / "flite_2024_doctor.chart.json").string()});
  const auto r = runCli(corrected);
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  EXPECT_THAT(r.err, HasSubstr("read as \"two thousand twenty four\", as the corrections file has it"));
  EXPECT_THAT(r.err, Not(HasSubstr("not in the script")));
  EXPECT_EQ(slurp(dir / "b" / "flite_2024_doctor.words.tsv"), slurp(dir / "a" / "flite_2024_doctor.words.tsv"))
      << "every word of the file locked at its times";
}

// festival saying "It costs two fifty today." for "It costs $2.50 today.": the first reading
// (two dollars and fifty cents) does not fit the take, and sync used to reject it as "does not
// seem to match the script" before hearing which reading was said.
TEST(SpokenReadings, ATakeSaidInAShorterReadingThanTheFirstIsAligned) {
  if (!align::AcousticAligner::modelInstalled()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  ScratchDir scratch("readings-shorter");
  const fs::path dir = scratch.path();
  const auto r = runCli({"sync", testAudio("festival_two_fifty.wav"), "--script", testAudio("festival_two_fifty.txt"),
                         "-o", dir.string(), "--format", "words"});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  EXPECT_THAT(r.err, HasSubstr("heard as \"two fifty\", not \"two dollars and fifty cents\""));
  EXPECT_EQ(wordsOf(slurp(dir / "festival_two_fifty.words.tsv")), "It costs two fifty today");

  // A script that is not the take's is still refused, readings or not, and nothing is written.
  const auto wrong = runCli({"sync", testAudio("festival_two_fifty.wav"), "--script", testAudio("festival_digits.txt"),
                             "-o", (dir / "wrong").string(), "--format", "words"});
  EXPECT_EQ(wrong.exitCode, kExitInputError) << wrong.err;
  EXPECT_THAT(wrong.err, HasSubstr("festival_two_fifty.wav"));
  EXPECT_FALSE(fs::exists(dir / "wrong" / "festival_two_fifty.words.tsv"));
}

TEST(SpokenReadings, TheEnergyAlignerKeepsTheFirstReading) {
  ScratchDir scratch("readings-energy");
  const fs::path dir = scratch.path();
  const auto r = runCli({"sync", testAudio("flite_2024_doctor.wav"), "--script", testAudio("flite_2024_doctor.txt"),
                         "-o", dir.string(), "--aligner", "energy", "--format", "words"});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  EXPECT_EQ(wordsOf(slurp(dir / "flite_2024_doctor.words.tsv")), "In twenty twenty four doctor Smith left");
  EXPECT_THAT(r.err, Not(HasSubstr("heard as")));
}

}  // namespace
}  // namespace speaku2
