// `speaku2 sync --corrections` as an animator runs it: sync, fix one word's times in a copy of
// NAME.words.tsv, sync again with the file; the word keeps the new times exactly, the review
// report lists what to check first, bad files fail with exit code 1 and a message.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "run_cli.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/timing_io.hpp"

namespace speaku2::pipeline {
namespace {
using ::testing::HasSubstr;
using ::testing::Not;
using enum speaku2::apps::ExitCode;
namespace fs = std::filesystem;
using Args = std::vector<std::string>;

Args operator+(Args a, const Args& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

struct CliRun {
  int exitCode;
  std::string out;  ///< stdout, then stderr
};

CliRun run(const Args& args) {
  const auto r = test::runCli(args);
  return {r.exitCode, r.out + r.err};
}

void writeText(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  test::spit(p, text);
}

/// A run refused for reading CHART (written at `written` fps) at --fps `given`, outputs unchanged.
void expectRateRefused(const CliRun& r, const std::string& chart, const std::string& written, const std::string& given,
                       const fs::path& dir, const std::string& wordsBefore) {
  EXPECT_EQ(r.exitCode, kExitInputError) << r.out;
  EXPECT_THAT(r.out, HasSubstr(chart + ": this chart was written at " + written + " fps, not at --fps " + given))
      << r.out;
  EXPECT_EQ(core::readTextFile(dir / "take.words.tsv"), wordsBefore) << "outputs changed by a failed run";
}

/// "sync test_audio/CLIP.wav --script test_audio/CLIP.txt -o OUTDIR", options to follow.
Args syncClip(const std::string& clip, const fs::path& outDir) {
  return {"sync", test::testAudio(clip + ".wav"), "--script", test::testAudio(clip + ".txt"), "-o", outDir.string()};
}

TEST(CorrectionsCli, FixedWordIsKeptExactlyAndTheReviewSaysWhatHappened) {
  const test::ScratchDir dirScratch("corrections_cli");
  const fs::path dir = dirScratch.path();
  const Args base = syncClip("LJ001-0001", dir) +
      Args{"--name", "take", "--aligner", "energy", "--format", "words,phones"};
  const auto first = run(base + Args{"--review"});
  ASSERT_EQ(first.exitCode, kExitOk) << first.out;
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
  const auto second = run(base + Args{"--corrections", (dir / "fixed.tsv").string()});
  ASSERT_EQ(second.exitCode, kExitOk) << second.out;
  EXPECT_THAT(second.out, HasSubstr("'um'")) << second.out;
  const auto after = core::readChart(dir / "take.words.tsv", 24);
  ASSERT_EQ(after.words.size(), chart.words.size());
  EXPECT_NEAR(after.words[4].startSec, fixed.words[4].startSec, 1e-6);
  EXPECT_NEAR(after.words[4].endSec, fixed.words[4].endSec, 1e-6);
  EXPECT_GE(after.words[5].startSec, after.words[4].endSec);
  EXPECT_LE(after.words[3].endSec, after.words[4].startSec);

  const std::string review = core::readTextFile(dir / "take.review.txt");
  EXPECT_THAT(review, HasSubstr("1 corrected")) << review;
  EXPECT_THAT(review, HasSubstr("1 dropped")) << review;
  EXPECT_THAT(review, HasSubstr("compared with the earlier output it was made from (recorded in " +
                        (dir / ".speaku2" / "take.history.tsv").string() + ")"))
      << review;
  // Mismatches first: the dropped "um" is the first row of the TSV.
  const std::string tsv = core::readTextFile(dir / "take.review.tsv");
  std::istringstream rows(tsv);
  std::string header, row1;
  std::getline(rows, header);
  std::getline(rows, row1);
  EXPECT_EQ(header, "rank\tissue\tword\tstart\tend\tconfidence\tsource\tedit\tword_index\tnote\twhy");
  EXPECT_EQ(row1.rfind("1\tmismatch\tum\t", 0), 0u) << row1;
}

// `wordsTsv` with word `k`'s end set to the text `end`.
std::string withEnd(const std::string& wordsTsv, std::size_t k, const std::string& end) {
  std::istringstream in(wordsTsv);
  std::string out;
  std::size_t i = 0;
  for (std::string line; std::getline(in, line); ++i) {
    if (i == k) {
      const auto t1 = line.find('\t'), t2 = line.find('\t', t1 + 1);
      line = line.substr(0, t1 + 1) + end + line.substr(t2);
    }
    out += line + "\n";
  }
  return out;
}

// The lines of a words TSV with word `k`'s end moved by `deltaSec` (awk's $2+0.1).
std::string withEndMoved(const std::string& wordsTsv, std::size_t k, double deltaSec) {
  std::istringstream in(wordsTsv);
  std::string line;
  for (std::size_t i = 0; i <= k && std::getline(in, line); ++i) {
  }
  const auto t1 = line.find('\t'), t2 = line.find('\t', t1 + 1);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", std::stod(line.substr(t1 + 1, t2 - t1 - 1)) + deltaSec);
  return withEnd(wordsTsv, k, buf);
}

// Every output file of a run, by name (the review names the corrections file, which is the same).
std::vector<std::pair<std::string, std::string>> outputsOf(const fs::path& dir) {
  std::vector<std::pair<std::string, std::string>> files;
  for (const char* ext : {".words.tsv", ".phones.tsv", ".chart.txt", ".keys.json", ".mel", ".review.tsv",
                          ".review.txt"}) {
    files.emplace_back(ext, core::readTextFile(dir / (std::string("take") + ext)));
  }
  return files;
}

TEST(CorrectionsCli, RerunningTheSameCorrectionsCommandGivesTheSameOutputs) {
  // The user-level repro: one end moved in a copy of the words TSV, then the same --corrections
  // command run again and again. It used to undo the fix every second run and lock more and
  // more untouched words ("1, 2, 2, 3 corrected"), because it compared the file with the latest
  // output instead of the output the file was made from.
  const test::ScratchDir dirScratch("corrections_cli_rerun");
  const fs::path dir = dirScratch.path();
  const Args base = syncClip("LJ001-0001", dir) + Args{"--name", "take", "--aligner", "energy", "-q"};
  ASSERT_EQ(run(base).exitCode, kExitOk);
  const auto aligned = core::readChart(dir / "take.words.tsv", 24);
  writeText(dir / "fix.tsv", withEndMoved(core::readTextFile(dir / "take.words.tsv"), 2, 0.1));
  const double fixedEnd = core::readChart(dir / "fix.tsv", 24).words[2].endSec;
  const Args correct = base + Args{"--corrections", (dir / "fix.tsv").string()};

  const auto first = run(correct);
  ASSERT_EQ(first.exitCode, kExitOk) << first.out;
  const auto after = core::readChart(dir / "take.words.tsv", 24);
  EXPECT_NEAR(after.words[2].endSec, fixedEnd, 1e-6);
  const auto outputs = outputsOf(dir);
  EXPECT_THAT(outputs.back().second, HasSubstr(": 1 corrected (")) << outputs.back().second;
  for (int rerun = 1; rerun <= 3; ++rerun) {
    const auto again = run(correct);
    ASSERT_EQ(again.exitCode, kExitOk) << again.out;
    const auto now = outputsOf(dir);
    for (std::size_t f = 0; f < now.size(); ++f) {
      EXPECT_EQ(now[f].second, outputs[f].second) << "take" << now[f].first << " changed on re-run " << rerun;
    }
  }

  // More editing between runs: the animator now moves a word far from the first fix in the
  // output itself (in place) and runs again: both corrections hold, nothing else is locked.
  const std::size_t k = aligned.words.size() - 3;
  writeText(dir / "take.words.tsv", withEndMoved(core::readTextFile(dir / "take.words.tsv"), k, -0.04));
  const double secondEnd = core::readChart(dir / "take.words.tsv", 24).words[k].endSec;
  const Args inPlace = base + Args{"--corrections", (dir / "take.words.tsv").string()};
  const auto second = run(inPlace);
  ASSERT_EQ(second.exitCode, kExitOk) << second.out;
  const auto both = core::readChart(dir / "take.words.tsv", 24);
  EXPECT_NEAR(both.words[2].endSec, fixedEnd, 1e-6);
  EXPECT_NEAR(both.words[k].endSec, secondEnd, 1e-6);
  const auto twice = outputsOf(dir);
  EXPECT_THAT(twice.back().second, HasSubstr(": 2 corrected (")) << twice.back().second;
  // Run again on its own output: the same timing, phones and keys. The words the second
  // correction re-aligned are now kept (the file is that output), and the review says so;
  // from then on every byte stays.
  ASSERT_EQ(run(inPlace).exitCode, kExitOk);
  const auto thrice = outputsOf(dir);
  ASSERT_EQ(thrice.size(), twice.size());
  for (std::size_t f = 0; f < thrice.size(); ++f) {
    if (thrice[f].first.find("review") != std::string::npos) continue;
    EXPECT_EQ(thrice[f].second, twice[f].second) << "take" << thrice[f].first;
  }
  EXPECT_THAT(thrice.back().second, HasSubstr(": 2 corrected (2 from an earlier round), 25 kept, 0 re-aligned"))
      << thrice.back().second;
  ASSERT_EQ(run(inPlace).exitCode, kExitOk);
  EXPECT_EQ(outputsOf(dir), thrice);
}

TEST(CorrectionsCli, ACalibratedRunIsCorrectedWithoutCalibratingKeptWordsTwice) {
  // sync --calibration, one word fixed, the same command with --corrections: the words kept
  // are locked at the calibrated times they were written with (not moved by the offsets a
  // second time), only the corrected word and its neighbours change, and re-running changes
  // nothing.
  const test::ScratchDir dirScratch("corrections_cli_calibrated");
  const fs::path dir = dirScratch.path();
  writeText(dir / "energy.tsv",
            "aligner\tenergy\nkind\tclass\toffset_ms\tboundaries\ninner\tall\t10\t200\nstart_after_pause\tall\t-20\t40\n"
            "end_before_pause\tall\t15\t40\n");
  const Args base = syncClip("LJ001-0001", dir) +
      Args{"--name", "take", "--aligner", "energy", "-q", "--calibration", (dir / "energy.tsv").string()};
  ASSERT_EQ(run(base).exitCode, kExitOk);
  const auto calibrated = core::readChart(dir / "take.words.tsv", 24);
  const std::size_t k = calibrated.words.size() / 2;
  writeText(dir / "fix.tsv", withEndMoved(core::readTextFile(dir / "take.words.tsv"), k, 0.06));
  const Args correct = base + Args{"--corrections", (dir / "fix.tsv").string()};
  const auto first = run(correct);
  ASSERT_EQ(first.exitCode, kExitOk) << first.out;
  const auto after = core::readChart(dir / "take.words.tsv", 24);
  ASSERT_EQ(after.words.size(), calibrated.words.size());
  EXPECT_NEAR(after.words[k].endSec, calibrated.words[k].endSec + 0.06, 1e-6);
  for (std::size_t w = 0; w < after.words.size(); ++w) {
    if (w + 1 >= k && w <= k + 1) continue;  // the corrected word and its neighbours
    EXPECT_NEAR(after.words[w].startSec, calibrated.words[w].startSec, 1e-6) << w;
    EXPECT_NEAR(after.words[w].endSec, calibrated.words[w].endSec, 1e-6) << w;
  }
  const auto outputs = outputsOf(dir);
  ASSERT_EQ(run(correct).exitCode, kExitOk);
  EXPECT_EQ(outputsOf(dir), outputs);
}

TEST(CorrectionsCli, AChartReadAtAnotherFrameRateThanItWasWrittenAtFailsNamingTheRate) {
  // First pass at 30 fps, one frame edited in the chart, corrections without --fps 30: read at
  // 24 fps every word would move 25% later. It used to succeed ("3 corrected", exit 0).
  const test::ScratchDir dirScratch("corrections_cli_fps");
  const fs::path dir = dirScratch.path();
  const Args clip = Args{test::testAudio("LJ001-0001.wav"), "--script", test::testAudio("LJ001-0001.txt")};
  const Args base = Args{"sync"} + clip +
      Args{"-o", dir.string(), "--name", "take", "--aligner", "energy", "--format", "chart,words", "-q"};
  ASSERT_EQ(run(base + Args{"--fps", "30"}).exitCode, kExitOk);
  std::istringstream chart(core::readTextFile(dir / "take.chart.txt"));
  std::string edited, line;
  for (int i = 0; std::getline(chart, line); ++i) {
    if (i == 2) {  // the end frame of the third word, two frames later
      const auto b1 = line.find('\\'), b2 = line.find('\\', b1 + 1), b3 = line.find('\\', b2 + 1);
      line = line.substr(0, b2 + 1) + std::to_string(std::stoi(line.substr(b2 + 1, b3 - b2 - 1)) + 2) +
             line.substr(b3);
    }
    edited += line + "\n";
  }
  writeText(dir / "fix.chart.txt", edited);
  const std::string wordsBefore = core::readTextFile(dir / "take.words.tsv");

  const auto wrong = run(base + Args{"--corrections", (dir / "fix.chart.txt").string()});
  expectRateRefused(wrong, "fix.chart.txt", "30", "24", dir, wordsBefore);
  EXPECT_THAT(wrong.out, HasSubstr("pass --fps 30")) << wrong.out;
  EXPECT_FALSE(fs::exists(dir / "take.review.txt"));

  const auto keys = run(Args{"keys", (dir / "take.chart.txt").string(), "-o", dir.string()});
  EXPECT_EQ(keys.exitCode, kExitInputError) << keys.out;
  EXPECT_THAT(keys.out, HasSubstr("keys: " + (dir / "take.chart.txt").string() +
                          ": this chart was written at 30 fps"))
      << keys.out;
  EXPECT_EQ(run(Args{"keys", (dir / "take.chart.txt").string(), "-o", dir.string(), "--fps", "30"}).exitCode, kExitOk);

  const auto right = run(base + Args{"--fps", "30", "--corrections", (dir / "fix.chart.txt").string()});
  ASSERT_EQ(right.exitCode, kExitOk) << right.out;
  const std::string review = core::readTextFile(dir / "take.review.txt");
  EXPECT_THAT(review, HasSubstr(": 1 corrected (")) << review;

  // In a folder with no recorded run the chart cannot be compared; one that ends after the
  // recording at --fps 24 but not at 30 still says which rate to try.
  const test::ScratchDir otherScratch("corrections_cli_fps_other");
  const fs::path other = otherScratch.path();
  const auto lone = run(Args{"sync"} + clip +
      Args{"-o", other.string(), "--aligner", "energy", "-q", "--corrections", (dir / "fix.chart.txt").string()});
  EXPECT_EQ(lone.exitCode, kExitInputError) << lone.out;
  EXPECT_THAT(lone.out, HasSubstr("after the end of the recording")) << lone.out;
  EXPECT_THAT(lone.out, HasSubstr("does not store its frame rate")) << lone.out;
  EXPECT_TRUE(fs::is_empty(other)) << "nothing written by a failed run";
}

TEST(CorrectionsCli, AWrongFrameRateIsCaughtAfterACorrectionRoundThatLockedManyWords) {
  // Round 1 corrects 8 of the 24 words of LJ001-0003 in the words TSV; its chart (24 fps) is
  // then given back with --fps 30. The 8 words round 1 locked counted as changed at every rate,
  // which switched the frame-rate check off: exit 0, every word 25% early, "23 corrected".
  const test::ScratchDir dirScratch("corrections_cli_fps_locked");
  const fs::path dir = dirScratch.path();
  const Args base = syncClip("LJ001-0003", dir) +
      Args{"--name", "take", "--aligner", "energy", "--format", "words,chart", "-q"};
  ASSERT_EQ(run(base).exitCode, kExitOk);
  std::string fix = core::readTextFile(dir / "take.words.tsv");
  for (std::size_t k = 1; k <= 8; ++k) fix = withEndMoved(fix, k, -0.1);  // more than a frame
  writeText(dir / "round1.tsv", fix);
  const auto round1 = run(base + Args{"--corrections", (dir / "round1.tsv").string()});
  ASSERT_EQ(round1.exitCode, kExitOk) << round1.out;
  ASSERT_THAT(core::readTextFile(dir / "take.review.txt"), HasSubstr(": 8 corrected ("));
  fs::copy_file(dir / "take.chart.txt", dir / "round2.chart.txt");
  const std::string wordsBefore = core::readTextFile(dir / "take.words.tsv");

  const auto wrong = run(base + Args{"--fps", "30", "--corrections", (dir / "round2.chart.txt").string()});
  expectRateRefused(wrong, "round2.chart.txt", "24", "30", dir, wordsBefore);
  const auto keys = run(Args{"keys", (dir / "take.chart.txt").string(), "-o", dir.string(), "--fps", "30"});
  EXPECT_EQ(keys.exitCode, kExitInputError) << keys.out;
  EXPECT_THAT(keys.out, HasSubstr("this chart was written at 24 fps, not at --fps 30")) << keys.out;

  // At the right rate the chart means what it says: round 1's 8 corrections, nothing new.
  const auto right = run(base + Args{"--corrections", (dir / "round2.chart.txt").string()});
  ASSERT_EQ(right.exitCode, kExitOk) << right.out;
  EXPECT_THAT(core::readTextFile(dir / "take.review.txt"), HasSubstr(": 8 corrected ("));
}

// `text` with its last line replaced by `last`.
std::string withLastLine(const std::string& text, const std::string& last) {
  const auto cut = text.rfind('\n', text.size() - 2);
  return text.substr(0, cut == std::string::npos ? 0 : cut + 1) + last + "\n";
}

TEST(CorrectionsCli, ATimeWithinTheFilesResolutionOfTheAudioEndIsTheAudioEnd) {
  // LJ001-0001.wav lasts 9.655 s: its last frame at 24 fps is 232 (9.667 s, 11.7 ms later). An
  // animator drags the end of the last word to the end of the recording in the thesis chart; the
  // run used to fail "outside the audio (0.000-9.655 s)", and so did any chart sync wrote whose
  // last word it had ended within half a frame of the end, once that word was touched.
  const test::ScratchDir dirScratch("corrections_cli_last_frame");
  const fs::path dir = dirScratch.path();
  const Args base = syncClip("LJ001-0001", dir) +
      Args{"--name", "take", "--aligner", "energy", "--format", "words,chart", "-q"};
  ASSERT_EQ(run(base).exitCode, kExitOk);
  const std::string chart = core::readTextFile(dir / "take.chart.txt");
  const std::string last = chart.substr(chart.rfind('\n', chart.size() - 2) + 1);
  ASSERT_EQ(last.rfind("Exhibition\\", 0), 0u) << last;
  const std::string start = last.substr(11, last.find('\\', 11) - 11);
  writeText(dir / "end.chart.txt", withLastLine(chart, "Exhibition\\" + start + "\\232\\None"));
  const auto toEnd = run(base + Args{"--corrections", (dir / "end.chart.txt").string()});
  ASSERT_EQ(toEnd.exitCode, kExitOk) << toEnd.out;
  const auto after = core::readChart(dir / "take.words.tsv", 24);
  EXPECT_DOUBLE_EQ(after.words.back().endSec, 9.655);
  EXPECT_THAT(core::readTextFile(dir / "take.review.txt"), HasSubstr(": 1 corrected ("));
  // The chart this run wrote ends at frame 232 again, and goes back in unchanged.
  const std::string written = core::readTextFile(dir / "take.chart.txt");
  EXPECT_EQ(written.substr(written.rfind('\n', written.size() - 2) + 1), "Exhibition\\" + start + "\\232\\None\n");
  ASSERT_EQ(run(base + Args{"--corrections", (dir / "take.chart.txt").string()}).exitCode, kExitOk);
  // With no recorded run every word is locked at the file's times: the same.
  const test::ScratchDir otherScratch("corrections_cli_last_frame_other");
  const fs::path other = otherScratch.path();
  const auto lone = run(syncClip("LJ001-0001", other) +
      Args{"--name", "take", "--aligner", "energy", "--format", "words", "-q", "--corrections",
           (dir / "end.chart.txt").string()});
  ASSERT_EQ(lone.exitCode, kExitOk) << lone.out;
  EXPECT_DOUBLE_EQ(core::readChart(other / "take.words.tsv", 24).words.back().endSec, 9.655);

  // Other formats: within their 0.5 ms the same; later is outside the audio, and nothing is written.
  const std::string words = core::readTextFile(dir / "take.words.tsv");
  writeText(dir / "near.tsv", withLastLine(words, "9.0\t9.6553\tExhibition"));
  ASSERT_EQ(run(base + Args{"--corrections", (dir / "near.tsv").string()}).exitCode, kExitOk);
  EXPECT_DOUBLE_EQ(core::readChart(dir / "take.words.tsv", 24).words.back().endSec, 9.655);
  const std::string before = core::readTextFile(dir / "take.words.tsv");
  writeText(dir / "past.tsv", withLastLine(words, "9.0\t9.657\tExhibition"));
  const auto past = run(base + Args{"--corrections", (dir / "past.tsv").string()});
  EXPECT_EQ(past.exitCode, kExitInputError) << past.out;
  EXPECT_THAT(past.out, HasSubstr("'Exhibition' (9.000-9.657 s) is outside the audio (0.000-9.655 s)"))
      << past.out;
  EXPECT_EQ(core::readTextFile(dir / "take.words.tsv"), before);
  writeText(dir / "past.chart.txt", withLastLine(chart, "Exhibition\\" + start + "\\233\\None"));
  const auto pastFrame = run(base + Args{"--corrections", (dir / "past.chart.txt").string()});
  EXPECT_EQ(pastFrame.exitCode, kExitInputError) << pastFrame.out;
  EXPECT_THAT(pastFrame.out, HasSubstr("past.chart.txt: its last word 'Exhibition' ends at frame 233"))
      << pastFrame.out;
  EXPECT_EQ(core::readTextFile(dir / "take.words.tsv"), before);
}

TEST(CorrectionsCli, LinesOutOfOrderAreRefusedAsKeysRefusesThemWritingNothing) {
  // Lines 7 and 8 of the words TSV ("which", "we") swapped. keys refused the file; sync
  // --corrections took it, dropped the file's "we" as "not in the script" and aligned the
  // script's "we" afresh (exit 0, outputs rewritten).
  const test::ScratchDir dirScratch("corrections_cli_order");
  const fs::path dir = dirScratch.path();
  const Args base = syncClip("LJ001-0001", dir) +
      Args{"--name", "take", "--aligner", "energy", "--format", "words,chart", "-q"};
  ASSERT_EQ(run(base).exitCode, kExitOk);
  std::istringstream in(core::readTextFile(dir / "take.words.tsv"));
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  ASSERT_GT(lines.size(), 8u);
  ASSERT_THAT(lines[6], HasSubstr("\twhich")) << lines[6];
  std::swap(lines[6], lines[7]);
  std::string swapped;
  for (const auto& l : lines) swapped += l + "\n";
  writeText(dir / "swapped.tsv", swapped);
  const std::string wordsBefore = core::readTextFile(dir / "take.words.tsv");
  const std::string historyBefore = core::readTextFile(dir / ".speaku2" / "take.history.tsv");

  const auto sync = run(base + Args{"--corrections", (dir / "swapped.tsv").string()});
  EXPECT_EQ(sync.exitCode, kExitInputError) << sync.out;
  const std::string want = (dir / "swapped.tsv").string() + ": line 8: 'we' (";
  EXPECT_THAT(sync.out, HasSubstr("corrections: " + want)) << sync.out;
  EXPECT_THAT(sync.out, HasSubstr("are out of order: 'which' starts before 'we' on the line before it; put the lines "
                          "in the order the words are said"))
      << sync.out;
  EXPECT_THAT(sync.out, Not(HasSubstr("not in the script"))) << sync.out;
  EXPECT_EQ(core::readTextFile(dir / "take.words.tsv"), wordsBefore) << "nothing written by a failed run";
  EXPECT_EQ(core::readTextFile(dir / ".speaku2" / "take.history.tsv"), historyBefore);
  EXPECT_FALSE(fs::exists(dir / "take.review.txt"));
  const auto keys = run(Args{"keys", (dir / "swapped.tsv").string(), "-o", dir.string()});
  EXPECT_EQ(keys.exitCode, kExitInputError) << keys.out;
  // The same check, the same message, but for who says it.
  const auto tail = [](const std::string& out, const std::string& from) { return out.substr(out.find(from)); };
  EXPECT_EQ(tail(keys.out, want), tail(sync.out, want));
}

TEST(CorrectionsCli, UndoingACorrectionInItsOutputKeepsTheWordAgainAndItsNeighboursRealign) {
  // docs/corrections.md's example (the end of "with" 0.2 s later), then undone in the output:
  // "with" back at the end the aligner gave it. It used to count as a new correction ("1
  // corrected", "with" locked as corrected), the words the first correction pushed staying put.
  const test::ScratchDir dirScratch("corrections_cli_undo");
  const fs::path dir = dirScratch.path();
  const Args base = syncClip("LJ001-0001", dir) +
      Args{"--name", "take", "--aligner", "energy", "--format", "words", "-q"};
  ASSERT_EQ(run(base).exitCode, kExitOk);
  const std::string alignedText = core::readTextFile(dir / "take.words.tsv");
  const auto aligned = core::readChart(dir / "take.words.tsv", 24);
  ASSERT_EQ(aligned.words[5].text, "with");
  writeText(dir / "fixed.tsv", withEndMoved(alignedText, 5, 0.2));
  ASSERT_EQ(run(base + Args{"--corrections", (dir / "fixed.tsv").string()}).exitCode, kExitOk);
  const auto corrected = core::readChart(dir / "take.words.tsv", 24);
  ASSERT_GT(corrected.words[5].endSec, aligned.words[5].endSec + 0.19);

  std::istringstream lines(alignedText);
  std::string line;
  for (int i = 0; i <= 5; ++i) std::getline(lines, line);
  const std::string alignedEnd = line.substr(line.find('\t') + 1, line.rfind('\t') - line.find('\t') - 1);
  writeText(dir / "undo.tsv", withEnd(core::readTextFile(dir / "take.words.tsv"), 5, alignedEnd));
  const Args undo = base + Args{"--corrections", (dir / "undo.tsv").string()};
  const auto undone = run(undo);
  ASSERT_EQ(undone.exitCode, kExitOk) << undone.out;
  const std::string review = core::readTextFile(dir / "take.review.txt");
  EXPECT_THAT(review, HasSubstr("Corrections from " + (dir / "undo.tsv").string() + " (tsv): 0 corrected,"))
      << review;
  // The review's edit per word (word_index is 1-based).
  std::vector<std::string> edit(aligned.words.size() + 1);
  std::istringstream rows(core::readTextFile(dir / "take.review.tsv"));
  for (std::string row; std::getline(rows, row);) {
    std::vector<std::string> cols;
    for (std::size_t from = 0, tab = 0; tab != std::string::npos; from = tab + 1) {
      tab = row.find('\t', from);
      cols.push_back(row.substr(from, tab == std::string::npos ? std::string::npos : tab - from));
    }
    if (cols.size() > 8 && cols[8] != "word_index" && cols[8] != "-") edit.at(std::stoul(cols[8])) = cols[7];
  }
  EXPECT_EQ(edit[6], "kept");
  const auto after = core::readChart(dir / "take.words.tsv", 24);
  ASSERT_EQ(after.words.size(), aligned.words.size());
  EXPECT_DOUBLE_EQ(after.words[5].startSec, aligned.words[5].startSec);
  EXPECT_DOUBLE_EQ(after.words[5].endSec, aligned.words[5].endSec);
  // The words the correction had pushed (and "sense" before it) are aligned again, in the gap
  // it left; the rest stay where they were.
  EXPECT_EQ(edit[5], "realigned");
  std::size_t pushed = 6;
  for (; pushed < aligned.words.size() && corrected.words[pushed].startSec != aligned.words[pushed].startSec; ++pushed) {
    EXPECT_EQ(edit[pushed + 1], "realigned") << aligned.words[pushed].text;
  }
  EXPECT_GT(pushed, 7u) << "the correction pushed 'which' and 'we'";
  EXPECT_LT(after.words[6].startSec, corrected.words[6].startSec) << "'which' follows 'with' back";
  for (std::size_t k = pushed; k < after.words.size(); ++k) EXPECT_EQ(edit[k + 1], "kept") << k;
  // And the same command again gives the same output.
  const std::string wordsAfter = core::readTextFile(dir / "take.words.tsv");
  ASSERT_EQ(run(undo).exitCode, kExitOk);
  EXPECT_EQ(core::readTextFile(dir / "take.words.tsv"), wordsAfter);
}

TEST(CorrectionsCli, AnotherRecordingsFileIsRefusedAndTheOutputsStayAsTheyWere) {
  // LJ001-0002's words ("In being comparatively modern.") given as LJ001-0001's corrections:
  // "in" lines up, the other three do not. It used to be taken: 1 corrected, 23 added, 3
  // retyped, and LJ001-0001's outputs overwritten with a timing aligned almost from scratch.
  const test::ScratchDir dirScratch("corrections_cli_foreign");
  const fs::path dir = dirScratch.path();
  const Args one = syncClip("LJ001-0001", dir) + Args{"--aligner", "energy", "--format", "words", "-q"};
  ASSERT_EQ(run(one).exitCode, kExitOk);
  ASSERT_EQ(run(syncClip("LJ001-0002", (dir / "other")) + Args{"--aligner", "energy", "--format", "words", "-q"})
                .exitCode, kExitOk);
  const std::string good = core::readTextFile(dir / "LJ001-0001.words.tsv");
  const std::string history = core::readTextFile(dir / ".speaku2" / "LJ001-0001.history.tsv");
  const fs::path foreign = dir / "other" / "LJ001-0002.words.tsv";
  const auto r = run(one + Args{"--corrections", foreign.string()});
  EXPECT_EQ(r.exitCode, kExitInputError) << r.out;
  EXPECT_THAT(r.out, HasSubstr("corrections: " + foreign.string() + ": only 1 of its 4 words line up with the script's "
                       "(3 retyped, 0 not in the script), so it does not seem to be this recording's chart"))
      << r.out;
  EXPECT_EQ(core::readTextFile(dir / "LJ001-0001.words.tsv"), good);
  EXPECT_EQ(core::readTextFile(dir / ".speaku2" / "LJ001-0001.history.tsv"), history);
  EXPECT_FALSE(fs::exists(dir / "LJ001-0001.review.txt"));
}

TEST(CorrectionsCli, PerWordDominanceAndEmotionOfTheFileReachTheKeysAndTheChartsWrittenBack) {
  // "Printing\0\14\Happy\0.9" in the thesis chart, a dominance and emotion on a word of the JSON
  // chart: the times are untouched (every word kept), so only how the words are keyed changes.
  // They used to be dropped: keys at the global 0.6, "None" and no dominance written back.
  const test::ScratchDir dirScratch("corrections_cli_dominance");
  const fs::path dir = dirScratch.path();
  // Classic keys, whose first MPB key shows the word's dominance as it is.
  const Args base = syncClip("LJ001-0001", dir) +
      Args{"--name", "take", "--aligner", "energy", "--strategy", "classic", "--format",
           "words,chart,chart-json,json", "-q"};
  ASSERT_EQ(run(base).exitCode, kExitOk);
  const std::string chart = core::readTextFile(dir / "take.chart.txt");
  ASSERT_EQ(chart.rfind("Printing\\0\\", 0), 0u) << chart;
  const auto nl = chart.find('\n');
  ASSERT_EQ(chart.substr(nl - 5, 5), "\\None");
  writeText(dir / "dom.chart.txt", chart.substr(0, nl - 5) + "\\Happy\\0.9" + chart.substr(nl));
  const auto thesis = run(base + Args{"--corrections", (dir / "dom.chart.txt").string()});
  ASSERT_EQ(thesis.exitCode, kExitOk) << thesis.out;
  const std::string written = core::readTextFile(dir / "take.chart.txt");
  EXPECT_EQ(written.substr(0, written.find('\n')), chart.substr(0, nl - 5) + "\\Happy\\0.9");
  EXPECT_EQ(written.substr(written.find('\n')), chart.substr(nl)) << "only the first word changed";
  auto words = core::readChart(dir / "take.chart.json", 24);
  EXPECT_EQ(words.words[0].dominance, std::optional<double>(0.9));
  EXPECT_EQ(words.words[0].emotion, "happy");
  // "Printing" starts with P: its MPB key at frame 0 is at the word's dominance.
  const std::string keys = core::readTextFile(dir / "take.keys.json");
  EXPECT_THAT(keys, HasSubstr("\"MPB\": [[0, 0.9]")) << keys.substr(0, 400);
  EXPECT_THAT(core::readTextFile(dir / "take.review.txt"), HasSubstr(": 0 corrected,"));

  // The JSON chart written back, with another word annotated (and the first one still).
  words.words[2].dominance = 0.25;
  words.words[2].emotion = "sad";
  writeText(dir / "dom.json", core::formatJsonChart(words));
  const auto json = run(base + Args{"--corrections", (dir / "dom.json").string()});
  ASSERT_EQ(json.exitCode, kExitOk) << json.out;
  const auto after = core::readChart(dir / "take.words.tsv", 24);
  ASSERT_EQ(after.words.size(), words.words.size());
  EXPECT_EQ(after.words[0].dominance, std::optional<double>(0.9));
  EXPECT_EQ(after.words[2].dominance, std::optional<double>(0.25));
  EXPECT_EQ(after.words[2].emotion, "sad");
  EXPECT_EQ(after.words[1].dominance, std::nullopt);
  EXPECT_EQ(after.words[1].emotion, "");
}

TEST(CorrectionsCli, UnreadableOrForeignCorrectionsFailWithAMessage) {
  const test::ScratchDir dirScratch("corrections_cli_bad");
  const fs::path dir = dirScratch.path();
  const Args base = syncClip("LJ001-0002", dir) + Args{"--aligner", "energy", "--format", "words"};
  const auto missing = run(base + Args{"--corrections", (dir / "nope.TextGrid").string()});
  EXPECT_EQ(missing.exitCode, kExitInputError) << missing.out;
  EXPECT_THAT(missing.out, HasSubstr("nope.TextGrid")) << missing.out;
  writeText(dir / "other.tsv", "0.1\t0.5\tzebra\n0.6\t0.9\tquartz\n");
  const auto foreign = run(base + Args{"--corrections", (dir / "other.tsv").string()});
  EXPECT_EQ(foreign.exitCode, kExitInputError) << foreign.out;
  EXPECT_THAT(foreign.out, HasSubstr("none of its 2 words matches the script")) << foreign.out;
  writeText(dir / "late.tsv", "0.1\t0.5\tin\n0.6\t99\tbeing\n");
  const auto late = run(base + Args{"--corrections", (dir / "late.tsv").string()});
  EXPECT_EQ(late.exitCode, kExitInputError) << late.out;
  EXPECT_THAT(late.out, HasSubstr("outside the audio")) << late.out;
}

}  // namespace
}  // namespace speaku2::pipeline
