// `speaku2 align` output formats (words TSV, phones TSV, thesis chart) and the progress bar of
// align and sync: drawn on a terminal (stderr on a pseudo-terminal), absent otherwise.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <regex>

#include "run_cli.hpp"
#include "speaku2/core/phoneme.hpp"
#include "speaku2/core/timing_io.hpp"

using ::testing::HasSubstr;
using ::testing::Not;
using enum speaku2::apps::ExitCode;

namespace speaku2 {
namespace {

using test::runCli;
using test::ScratchDir;
using test::testAudio;

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string l;
  while (std::getline(in, l)) out.push_back(l);
  return out;
}

class AlignFormatsTest : public ::testing::TestWithParam<const char*> {};

TEST_P(AlignFormatsTest, WordsPhonesAndChart) {
  ScratchDir out("align");
  const auto r = runCli({"align", testAudio("LJ001-0002.wav"), "--script", testAudio("LJ001-0002.txt"), "--words",
                         out / "a.words.tsv", "--phones", out / "a.phones.tsv", "--chart", out / "a.chart.txt",
                         "--fps", "30", "--aligner", GetParam()});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;

  // Words: start<TAB>end<TAB>word, seconds with at least 3 decimals (an Audacity label track).
  const std::regex wordRow(R"(^\d+\.\d{3,6}\t\d+\.\d{3,6}\t\S+$)");
  const auto words = lines(test::slurp(out / "a.words.tsv"));
  ASSERT_EQ(words.size(), 4u);
  for (const auto& l : words) EXPECT_TRUE(std::regex_match(l, wordRow)) << l;
  EXPECT_THAT(words[0], HasSubstr("\tin"));
  EXPECT_THAT(words[3], HasSubstr("\tmodern")) << words[3];

  // Phones: start<TAB>end<TAB>PHONE in ARPAbet without stress digits. The naive baseline
  // places words only (its phones file is empty).
  const std::regex phoneRow(R"(^\d+\.\d{3,6}\t\d+\.\d{3,6}\t[A-Z]{1,2}$)");
  const auto phones = lines(test::slurp(out / "a.phones.tsv"));
  // "in being comparatively modern": IH N / B IY IH NG / K AH M P EH R AH T IH V L IY / M AA D ER N
  if (std::string(GetParam()) != "naive") {
    EXPECT_GE(phones.size(), 20u);
  }
  for (const auto& l : phones) {
    EXPECT_TRUE(std::regex_match(l, phoneRow)) << l;
    EXPECT_TRUE(core::phonemeFromArpabet(l.substr(l.rfind('\t') + 1)).has_value()) << l;
  }

  // Thesis chart: word\start\end\emotion in frames at --fps, same words as the TSV.
  const auto chartLines = lines(test::slurp(out / "a.chart.txt"));
  ASSERT_EQ(chartLines.size(), 4u);
  const std::regex chartRow(R"(^[^\\]+\\\d+\\\d+\\None$)");
  for (const auto& l : chartLines) EXPECT_TRUE(std::regex_match(l, chartRow)) << l;
  const auto tsv = core::parseTsvChart(test::slurp(out / "a.words.tsv"), "tsv");
  const auto thesis = core::parseThesisChart(test::slurp(out / "a.chart.txt"), 30.0, "chart");
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(thesis.words[i].text, tsv.words[i].text);
    EXPECT_EQ(core::secondsToFrame(thesis.words[i].startSec, 30.0), core::secondsToFrame(tsv.words[i].startSec, 30.0));
  }
}

INSTANTIATE_TEST_SUITE_P(Aligners, AlignFormatsTest, ::testing::Values("energy", "auto", "naive"));

TEST(AlignCli, ScriptTextInline) {
  ScratchDir out("align-inline");
  const auto r = runCli({"align", testAudio("LJ001-0002.wav"), "--script-text", "in being comparatively modern",
                         "--words", out / "w.tsv", "--aligner", "energy"});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  EXPECT_EQ(lines(test::slurp(out / "w.tsv")).size(), 4u);
}

TEST(AlignCli, AnOutputThatIsAnInputOrAnotherOutputIsRefusedBeforeAnyWork) {
  // `--words take.wav` replaced the recording with text; `--words x --phones x` kept the phones.
  ScratchDir out("align-self");
  std::filesystem::copy_file(testAudio("LJ001-0002.wav"), out / "take.wav");
  std::filesystem::copy_file(testAudio("LJ001-0002.txt"), out / "take.txt");
  const std::string audio = test::slurp(out / "take.wav");
  const std::string script = test::slurp(out / "take.txt");
  struct Case {
    std::vector<std::string> outputs;
    std::string message;
  };
  for (const Case& c : std::vector<Case>{Case{{"--words", out / "take.wav"}, "--words " + (out / "take.wav") + " is the audio file"},
                        Case{{"--words", out / "w.tsv", "--chart", out / "take.txt"}, "--chart " + (out / "take.txt") + " is the --script file"},
                        Case{{"--words", out / "x.tsv", "--phones", out / "./x.tsv"}, "--phones and --words both name"}}) {
    std::vector<std::string> args = {"align", out / "take.wav", "--script", out / "take.txt", "--aligner", "energy", "-q"};
    args.insert(args.end(), c.outputs.begin(), c.outputs.end());
    const auto r = runCli(args);
    EXPECT_EQ(r.exitCode, kExitInputError) << r.err;
    EXPECT_THAT(r.err, HasSubstr("align: " + c.message)) << r.err;
  }
  EXPECT_EQ(test::slurp(out / "take.wav"), audio);
  EXPECT_EQ(test::slurp(out / "take.txt"), script);
  EXPECT_FALSE(std::filesystem::exists(out / "x.tsv"));
}

TEST(AlignCli, ThreadsGiveTheSameFilesAndZeroIsAUsageError) {
  // --threads reaches the acoustic aligner (AcousticAligner tests compare the charts); the
  // written words and phones are the same bytes as with one thread.
  ScratchDir out("align-threads");
  for (const char* t : {"1", "2"}) {
    const auto r = runCli({"align", testAudio("LJ001-0001.wav"), "--script", testAudio("LJ001-0001.txt"), "--words",
                           out / (std::string("w") + t + ".tsv"), "--phones", out / (std::string("p") + t + ".tsv"),
                           "--threads", t, "-q"});
    ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  }
  EXPECT_EQ(test::slurp(out / "w1.tsv"), test::slurp(out / "w2.tsv"));
  EXPECT_EQ(test::slurp(out / "p1.tsv"), test::slurp(out / "p2.tsv"));
  const auto zero = runCli({"align", testAudio("LJ001-0002.wav"), "--script", testAudio("LJ001-0002.txt"),
                            "--words", out / "z.tsv", "--threads", "0"});
  EXPECT_EQ(zero.exitCode, kExitUsage) << zero.err;
  EXPECT_THAT(zero.err, HasSubstr("--threads")) << zero.err;
  EXPECT_FALSE(std::filesystem::exists(out / "z.tsv"));
}

TEST(AlignCli, WordsAreRequired) {
  const auto r = runCli({"align", testAudio("LJ001-0002.wav"), "--script", testAudio("LJ001-0002.txt")});
  EXPECT_EQ(r.exitCode, kExitUsage) << r.err;  // usage error (CLI11 RequiredError)
  EXPECT_THAT(r.err, HasSubstr("--words is required")) << r.err;
}

// ---------------------------------------------------------------------------------------------
// Progress: a bar redrawn with \r on a terminal, finished with a newline; nothing in a pipe.

TEST(Progress, AlignDrawsABarOnATerminal) {
  if (!test::ptyAvailable()) GTEST_SKIP() << "no pseudo-terminal on this machine";
  ScratchDir out("progress");
  const auto r = runCli({"align", testAudio("LJ001-0001.wav"), "--script", testAudio("LJ001-0001.txt"), "--words",
                         out / "w.tsv", "--aligner", "energy"},
                        /*stderrTerminal=*/true);
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  EXPECT_THAT(r.err, HasSubstr("\rLJ001-0001.wav [")) << r.err;
  EXPECT_THAT(r.err, HasSubstr("reading audio")) << r.err;
  EXPECT_THAT(r.err, HasSubstr("aligning")) << r.err;
  EXPECT_THAT(r.err, HasSubstr("[##############################] 100%  aligned")) << r.err;
  // The bar's line is ended, so whatever follows starts on a fresh line (a pty turns \n into \r\n).
  const auto last = r.err.rfind("100%  aligned");
  EXPECT_NE(r.err.find('\n', last), std::string::npos) << r.err;
}

TEST(Progress, SyncDrawsOneBarFromReadingToWriting) {
  if (!test::ptyAvailable()) GTEST_SKIP() << "no pseudo-terminal on this machine";
  ScratchDir out("progress-sync");
  const auto r = runCli({"sync", testAudio("LJ001-0002.wav"), "--script", testAudio("LJ001-0002.txt"), "-o",
                         out.path().string(), "--aligner", "energy"},
                        /*stderrTerminal=*/true);
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  for (const char* stage : {"reading audio", "aligning", "keyframing", "writing files", "100%  written"}) {
    EXPECT_THAT(r.err, HasSubstr(stage)) << stage << " not in " << r.err;
  }
  // align() inside sync does not finish a bar of its own.
  EXPECT_THAT(r.err, Not(HasSubstr("100%  aligned"))) << r.err;
  // The summary line comes after the bar, on its own line.
  const auto bar = r.err.rfind("100%  written");
  const auto summary = r.err.find("speaku2: 4 words aligned");
  ASSERT_NE(summary, std::string::npos) << r.err;
  EXPECT_LT(bar, summary);
  EXPECT_THAT(r.err.substr(bar, summary - bar), HasSubstr("\n"));
}

TEST(Progress, NoBarWhenStderrIsNotATerminal) {
  ScratchDir out("progress-pipe");
  const auto r = runCli({"sync", testAudio("LJ001-0002.wav"), "--script", testAudio("LJ001-0002.txt"), "-o",
                         out.path().string(), "--aligner", "energy"});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  EXPECT_THAT(r.err, Not(HasSubstr("\r"))) << r.err;
  EXPECT_THAT(r.err, Not(HasSubstr("[#"))) << r.err;
  EXPECT_THAT(r.err, Not(HasSubstr("%"))) << r.err;
  EXPECT_THAT(r.err, HasSubstr("speaku2: 4 words aligned")) << r.err;
}

TEST(Progress, QuietFlagSilencesTheTerminalBar) {
  if (!test::ptyAvailable()) GTEST_SKIP() << "no pseudo-terminal on this machine";
  ScratchDir out("progress-quiet");
  const auto r = runCli({"sync", testAudio("LJ001-0002.wav"), "--script", testAudio("LJ001-0002.txt"), "-o",
                         out.path().string(), "--aligner", "energy", "-q"},
                        /*stderrTerminal=*/true);
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
}

TEST(Progress, ErrorMessageStartsOnItsOwnLine) {
  if (!test::ptyAvailable()) GTEST_SKIP() << "no pseudo-terminal on this machine";
  ScratchDir in("progress-err");
  ScratchDir out("progress-err-out");
  test::spit(in / "short.txt", "Printing.\n");
  const auto r = runCli({"align", testAudio("LJ001-0001.wav"), "--script", in / "short.txt", "--words",
                         out / "w.tsv", "--aligner", "energy"},
                        /*stderrTerminal=*/true);
  EXPECT_EQ(r.exitCode, kExitInputError);
  const auto err = r.err.find("speaku2: error: ");
  ASSERT_NE(err, std::string::npos) << r.err;
  ASSERT_GT(err, 0u);
  EXPECT_EQ(r.err[err - 1], '\n') << "error glued to the progress bar: " << r.err;
}

}  // namespace
}  // namespace speaku2
