// planCorrections: which script words are locked at which times, for every kind of edit an
// animator makes (moved boundary, retyped/added/deleted word, overlaps), with and without
// recorded runs to compare with. Pure data in, data out: no audio.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include "scratch_dir.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/script.hpp"
#include "speaku2/pipeline/corrections.hpp"

namespace speaku2::pipeline {
namespace {
using ::testing::HasSubstr;

std::vector<core::ScriptWord> script(const std::string& text) { return core::tokenizeScript(text, "script"); }

// "a 0.0-0.5, b 0.5-1.0, ..." : words of `text` at 0.5 s each.
core::TimingChart evenChart(const std::vector<std::string>& words, double step = 0.5) {
  core::TimingChart c;
  for (std::size_t i = 0; i < words.size(); ++i) {
    core::TimedWord w;
    w.text = words[i];
    w.startSec = step * double(i);
    w.endSec = step * double(i + 1);
    c.words.push_back(w);
  }
  return c;
}

constexpr double kTol = 0.0005;

TEST(CorrectionsPlan, WithoutPreviousOutputEveryFileWordIsLockedExactly) {
  const auto s = script("one two three four");
  const auto file = evenChart({"one", "two", "three", "four"});
  const auto plan = planCorrections(s, file, TimingHistory{}, kTol, "fix.tsv");
  ASSERT_EQ(plan.locks.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(plan.edits[i], WordEdit::Corrected);
    EXPECT_EQ(plan.locks[i].wordIndex, i);
    EXPECT_DOUBLE_EQ(plan.locks[i].startSec, file.words[i].startSec);
    EXPECT_DOUBLE_EQ(plan.locks[i].endSec, file.words[i].endSec);
  }
}

TEST(CorrectionsPlan, OneMovedBoundaryLocksThatWordAndFreesItsNeighbours) {
  const auto s = script("one two three four five six");
  const auto previous = evenChart({"one", "two", "three", "four", "five", "six"});
  auto file = previous;
  file.words[3].endSec = 2.125;  // "four" now ends 0.125 s later, inside "five"
  const auto plan = planCorrections(s, file, alignedHistory(previous), kTol, "fix.tsv");
  const std::vector<WordEdit> want = {WordEdit::Kept,      WordEdit::Kept,      WordEdit::Realigned,
                                      WordEdit::Corrected, WordEdit::Realigned, WordEdit::Kept};
  EXPECT_EQ(plan.edits, want);
  ASSERT_EQ(plan.locks.size(), 4u);
  EXPECT_EQ(plan.locks[2].wordIndex, 3u);
  EXPECT_DOUBLE_EQ(plan.locks[2].startSec, 1.5);
  EXPECT_DOUBLE_EQ(plan.locks[2].endSec, 2.125);
  EXPECT_EQ(plan.locks[3].wordIndex, 5u);  // "six" kept at its previous times
  EXPECT_DOUBLE_EQ(plan.locks[3].startSec, 2.5);
}

TEST(CorrectionsPlan, AKeptWordACorrectionOverlapsGivesWay) {
  const auto s = script("one two three four five six");
  const auto previous = evenChart({"one", "two", "three", "four", "five", "six"});
  auto file = previous;
  file.words[1].endSec = 1.8;  // "two" now reaches into "four" (1.5-2.0)
  const auto plan = planCorrections(s, file, alignedHistory(previous), kTol, "fix.tsv");
  EXPECT_EQ(plan.edits[1], WordEdit::Corrected);
  EXPECT_EQ(plan.edits[2], WordEdit::Realigned);  // neighbour
  EXPECT_EQ(plan.edits[3], WordEdit::Realigned);  // overlapped
  // "three" and "four" would share 0.2 s (1.8-2.0) of their 1.0 s: "five" and "six" follow.
  EXPECT_EQ(plan.edits[4], WordEdit::Realigned);
  EXPECT_EQ(plan.edits[5], WordEdit::Realigned);
  for (std::size_t k = 1; k < plan.locks.size(); ++k) {
    EXPECT_GE(plan.locks[k].startSec, plan.locks[k - 1].endSec);
  }
}

TEST(CorrectionsPlan, ACrushedNeighbourFreesTheNextKeptWordSoTheCorrectionRipples) {
  const auto s = script("one two three four five six seven");
  const auto previous = evenChart({"one", "two", "three", "four", "five", "six", "seven"});
  auto file = previous;
  file.words[2].endSec = 1.9;  // "three" now ends 0.4 s later: "four" would get 0.1 s of 0.5
  const auto plan = planCorrections(s, file, alignedHistory(previous), kTol, "fix.tsv");
  EXPECT_EQ(plan.edits[2], WordEdit::Corrected);
  EXPECT_EQ(plan.edits[3], WordEdit::Realigned);
  EXPECT_EQ(plan.edits[4], WordEdit::Realigned);  // freed: "four" and "five" share 1.9-2.5 s
  EXPECT_EQ(plan.edits[5], WordEdit::Kept);       // 0.6 s >= 0.6 x 1.0 s: enough
  EXPECT_EQ(plan.edits[6], WordEdit::Kept);
}

// The run a correction writes, as Session::run records it: the plan's locks exactly, the
// re-aligned words wherever the aligner put them (here: given).
TimingRecord correctedRun(const TimingHistory& history, const CorrectionPlan& plan,
                          const std::vector<std::pair<double, double>>& realignedTimes) {
  TimingRecord r = history.back();
  r.run = history.back().run + 1;
  r.edits = plan.edits;
  for (const auto& l : plan.locks) {
    r.words[l.wordIndex].startSec = l.startSec;
    r.words[l.wordIndex].endSec = l.endSec;
  }
  std::size_t k = 0;
  for (std::size_t i = 0; i < r.words.size(); ++i) {
    if (plan.edits[i] != WordEdit::Realigned) continue;
    r.words[i].startSec = realignedTimes.at(k).first;
    r.words[i].endSec = realignedTimes.at(k).second;
    ++k;
  }
  return r;
}

TEST(CorrectionsPlan, TheSameFileMeansTheSameAfterItsOwnOutputIsRecorded) {
  // The bug this guards against: compared with the latest output, the words the first run
  // re-aligned looked "changed back" in the file, were locked at their stale times, and the
  // output flipped on every run.
  const auto s = script("one two three four five six");
  TimingHistory history = alignedHistory(evenChart({"one", "two", "three", "four", "five", "six"}));
  auto file = evenChart({"one", "two", "three", "four", "five", "six"});
  file.words[3].endSec = 2.125;  // "four" ends later
  const auto first = planCorrections(s, file, history, kTol, "fix.tsv");
  ASSERT_EQ(first.count(WordEdit::Corrected), 1);
  history.push_back(correctedRun(history, first, {{1.0, 1.46}, {2.2, 2.5}}));
  for (int rerun = 0; rerun < 2; ++rerun) {
    const auto again = planCorrections(s, file, history, kTol, "fix.tsv");
    EXPECT_EQ(again.edits, first.edits);
    EXPECT_EQ(again.baseRun, std::optional<int>(1));
    ASSERT_EQ(again.locks.size(), first.locks.size());
    for (std::size_t k = 0; k < first.locks.size(); ++k) {
      EXPECT_EQ(again.locks[k].wordIndex, first.locks[k].wordIndex);
      EXPECT_DOUBLE_EQ(again.locks[k].startSec, first.locks[k].startSec);
      EXPECT_DOUBLE_EQ(again.locks[k].endSec, first.locks[k].endSec);
    }
  }
}

TEST(CorrectionsPlan, AnEditOfACorrectedOutputKeepsTheEarlierCorrectionAndAddsTheNewOne) {
  const auto s = script("one two three four five six");
  TimingHistory history = alignedHistory(evenChart({"one", "two", "three", "four", "five", "six"}));
  auto file = evenChart({"one", "two", "three", "four", "five", "six"});
  file.words[3].endSec = 2.125;
  const auto first = planCorrections(s, file, history, kTol, "fix.tsv");
  history.push_back(correctedRun(history, first, {{1.0, 1.46}, {2.2, 2.5}}));
  // The animator opens the new output and moves the end of "one" too.
  core::TimingChart edited;
  edited.words = history.back().words;
  edited.words[0].endSec = 0.4;
  const auto plan = planCorrections(s, edited, history, kTol, "take.words.tsv");
  EXPECT_EQ(plan.baseRun, std::optional<int>(2));
  // "three" and "five", which followed "four" in the first round, stay where they went: a
  // correction from an earlier round frees no neighbour (locked means locked).
  const std::vector<WordEdit> want = {WordEdit::Corrected, WordEdit::Realigned, WordEdit::Kept,
                                      WordEdit::Corrected, WordEdit::Kept, WordEdit::Kept};
  EXPECT_EQ(plan.edits, want);
  EXPECT_EQ(plan.reasons[3], WordReason::EarlierRound);
  ASSERT_EQ(plan.locks.size(), 5u);
  EXPECT_DOUBLE_EQ(plan.locks[0].endSec, 0.4);
  EXPECT_DOUBLE_EQ(plan.locks[1].startSec, 1.0);   // "three" where the first round put it
  EXPECT_DOUBLE_EQ(plan.locks[1].endSec, 1.46);
  EXPECT_DOUBLE_EQ(plan.locks[2].startSec, 1.5);   // "four" where the first correction put it
  EXPECT_DOUBLE_EQ(plan.locks[2].endSec, 2.125);
}

TEST(CorrectionsPlan, AWordMovedBackToItsAlignedTimeIsNoLongerCorrected) {
  const auto s = script("one two three four five six");
  const auto aligned = evenChart({"one", "two", "three", "four", "five", "six"});
  TimingHistory history = alignedHistory(aligned);
  auto file = aligned;
  file.words[3].endSec = 2.125;
  const auto first = planCorrections(s, file, history, kTol, "fix.tsv");
  history.push_back(correctedRun(history, first, {{1.0, 1.46}, {2.2, 2.5}}));
  const auto plan = planCorrections(s, aligned, history, kTol, "take.words.tsv");
  EXPECT_EQ(plan.count(WordEdit::Corrected), 0);
  EXPECT_EQ(plan.count(WordEdit::Kept), 6);
  EXPECT_EQ(plan.baseRun, std::optional<int>(1));
}

TEST(CorrectionsPlan, ACorrectionPutBackWhereTheAlignerHadItIsKeptAgainAndTheWordsItPushedRealign) {
  // Round 1 moves the end of "four" 0.4 s later: "five" is overlapped and "six" freed by the
  // ripple. The animator then undoes it in round 1's output, "four" back at 1.5-2.0 s. Compared
  // with round 1 alone, "four" had moved away from its locked time, so it was a new correction
  // (at the aligner's time) and "six" stayed where round 1 had pushed it.
  const auto s = script("one two three four five six seven eight");
  const auto aligned = evenChart({"one", "two", "three", "four", "five", "six", "seven", "eight"});
  TimingHistory history = alignedHistory(aligned);
  auto file = aligned;
  file.words[3].endSec = 2.4;
  const auto first = planCorrections(s, file, history, kTol, "fix.tsv");
  const std::vector<WordEdit> round1 = {WordEdit::Kept,      WordEdit::Kept,      WordEdit::Realigned,
                                        WordEdit::Corrected, WordEdit::Realigned, WordEdit::Realigned,
                                        WordEdit::Kept,      WordEdit::Kept};
  ASSERT_EQ(first.edits, round1);
  history.push_back(correctedRun(history, first, {{1.0, 1.5}, {2.4, 2.9}, {2.9, 3.5}}));
  core::TimingChart undo;
  undo.words = history.back().words;
  undo.words[3].endSec = 2.0;
  const auto plan = planCorrections(s, undo, history, kTol, "take.words.tsv");
  EXPECT_EQ(plan.baseRun, std::optional<int>(2));
  const std::vector<WordEdit> want = {WordEdit::Kept, WordEdit::Kept,      WordEdit::Realigned, WordEdit::Kept,
                                      WordEdit::Realigned, WordEdit::Realigned, WordEdit::Kept, WordEdit::Kept};
  EXPECT_EQ(plan.edits, want);
  ASSERT_EQ(plan.locks.size(), 5u);
  EXPECT_EQ(plan.locks[2].wordIndex, 3u);
  EXPECT_DOUBLE_EQ(plan.locks[2].startSec, 1.5);
  EXPECT_DOUBLE_EQ(plan.locks[2].endSec, 2.0);
  EXPECT_EQ(plan.locks[3].wordIndex, 6u);  // "seven", where round 1 left it

  // A word moved to a time no run's aligner gave it is a correction, locked or not before.
  undo.words[3].endSec = 2.1;
  EXPECT_EQ(planCorrections(s, undo, history, kTol, "take.words.tsv").edits[3], WordEdit::Corrected);
}

TEST(CorrectionsPlan, ThesisChartFrameRoundingIsNotACorrection) {
  const auto s = script("one two three");
  core::TimingChart previous = evenChart({"one", "two", "three"}, 0.51);
  auto file = previous;
  // As read back from a 24 fps chart: every time moved to its nearest frame.
  for (auto& w : file.words) {
    w.startSec = std::round(w.startSec * 24) / 24;
    w.endSec = std::round(w.endSec * 24) / 24;
  }
  const auto plan = planCorrections(s, file, alignedHistory(previous), correctionToleranceSec("thesis", 24), "f.txt");
  for (const auto e : plan.edits) EXPECT_EQ(e, WordEdit::Kept);
  EXPECT_DOUBLE_EQ(plan.locks[1].startSec, 0.51);  // the previous exact time, not the frame's
}

// A thesis chart of `chart` at `fps`, as sync writes it.
std::string thesisChart(const core::TimingChart& chart, double fps) {
  std::string out;
  for (const auto& w : chart.words) {
    out += w.text + "\\" + std::to_string(core::secondsToFrame(w.startSec, fps)) + "\\" +
           std::to_string(core::secondsToFrame(w.endSec, fps)) + "\\None\n";
  }
  return out;
}

std::string frameRateError(const std::string& chart, double fps, const TimingHistory& history) {
  try {
    checkChartFrameRate(chart, fps, history, "fix.chart.txt", "corrections");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(CorrectionsPlan, AChartReadAtTheWrongFrameRateIsAnErrorNamingTheRightOne) {
  const auto aligned = evenChart({"one", "two", "three", "four", "five", "six", "seven", "eight"}, 0.37);
  for (const double written : {24.0, 25.0, 29.97, 30.0, 60.0}) {
    auto edited = aligned;
    edited.words[2].endSec += 0.2;  // one word corrected: the rest still fits the recorded run
    const std::string chart = thesisChart(edited, written);
    const TimingHistory history = alignedHistory(aligned, written);
    EXPECT_EQ(frameRateError(chart, written, history), "") << written;
    for (const double readAt : {24.0, 30.0, 48.0}) {
      // 29.97 read at 30 moves a 3 s chart by 3 ms, less than half a frame: nothing to report.
      if (std::abs(readAt / written - 1.0) < 0.01) continue;
      const std::string m = frameRateError(chart, readAt, history);
      char want[64];
      std::snprintf(want, sizeof want, "was written at %g fps, not at --fps %g", written, readAt);
      EXPECT_THAT(m, HasSubstr(want)) << written << " read at " << readAt << ": " << m;
      EXPECT_THAT(m, HasSubstr("fix.chart.txt")) << m;
    }
  }
}

TEST(CorrectionsPlan, AWrongFrameRateIsCaughtAfterARoundThatLockedMostWords) {
  // Round 1 corrected 5 of the 8 words; its output chart, written at 24 fps, is read at 30. The
  // 5 words round 1 had locked used to count as the user's changes whatever the rate, so no
  // rate left at most a quarter of the words changed and the check let the chart through.
  const auto aligned = evenChart({"one", "two", "three", "four", "five", "six", "seven", "eight"}, 0.37);
  TimingHistory history = alignedHistory(aligned, 24);
  TimingRecord round = history.back();
  round.run = 2;
  for (std::size_t i = 0; i < round.words.size(); ++i) {
    round.edits[i] = i < 5 ? WordEdit::Corrected : WordEdit::Kept;
    if (i < 5) round.words[i].endSec -= 0.05;
  }
  history.push_back(round);
  core::TimingChart written;
  written.words = round.words;
  const std::string chart = thesisChart(written, 24);
  EXPECT_EQ(frameRateError(chart, 24, history), "");
  const std::string m = frameRateError(chart, 30, history);
  EXPECT_THAT(m, HasSubstr("fix.chart.txt: this chart was written at 24 fps, not at --fps 30 (read at 24 fps, 8 of "
                   "its 8 words are where sync put them"))
      << m;
}

TEST(CorrectionsPlan, AHeavilyRetimedOrUnrelatedChartIsNotMistakenForAnotherFrameRate) {
  const auto aligned = evenChart({"one", "two", "three", "four", "five", "six", "seven", "eight"}, 0.37);
  const TimingHistory history = alignedHistory(aligned, 24);
  auto retimed = aligned;  // every word moved by hand, 0.1 s later
  for (auto& w : retimed.words) w.startSec += 0.1, w.endSec += 0.1;
  EXPECT_EQ(frameRateError(thesisChart(retimed, 24), 24, history), "");
  EXPECT_EQ(frameRateError(thesisChart(evenChart({"one", "two", "three"}, 0.9), 24), 24, history), "");
  EXPECT_EQ(frameRateError(thesisChart(aligned, 30), 24, TimingHistory{}), "");  // nothing to compare
}

TEST(CorrectionsPlan, ScriptWinsOnTextRetypedAddedAndDroppedWordsAreReported) {
  // The file says "one too three um four"; the script says "one two three four five".
  const auto s = script("One two three four, five.");
  auto file = evenChart({"one", "too", "three", "um", "four"});
  const auto plan = planCorrections(s, file, TimingHistory{}, kTol, "fix.TextGrid");
  ASSERT_EQ(plan.edits.size(), 5u);
  EXPECT_EQ(plan.edits[0], WordEdit::Corrected);
  EXPECT_EQ(plan.edits[1], WordEdit::Retyped);
  EXPECT_EQ(plan.fileText[1], "too");
  EXPECT_EQ(plan.edits[2], WordEdit::Corrected);
  EXPECT_EQ(plan.edits[3], WordEdit::Corrected);
  EXPECT_EQ(plan.edits[4], WordEdit::Added);
  ASSERT_EQ(plan.dropped.size(), 1u);
  EXPECT_EQ(plan.dropped[0].text, "um");
  EXPECT_DOUBLE_EQ(plan.dropped[0].startSec, 1.5);
  EXPECT_EQ(plan.locks.size(), 3u);
  EXPECT_DOUBLE_EQ(plan.locks[2].startSec, 2.0);  // "four" at the file's time
}

TEST(CorrectionsPlan, EveryScriptWordThatFacesAFileWordNamesIt) {
  // Where a word's dominance and emotion come from: the file word it faces, kept or not.
  const auto s = script("one two three four five");
  auto file = evenChart({"one", "too", "three", "um", "four"});
  const auto plan = planCorrections(s, file, TimingHistory{}, kTol, "fix.tsv");
  const std::vector<std::optional<std::size_t>> want = {0, 1, 2, 4, std::nullopt};
  EXPECT_EQ(plan.fileWord, want);
  // Compared with a recorded run, "one" is re-aligned (next to the retyped word): still named.
  const auto again = planCorrections(s, file, alignedHistory(file), kTol, "fix.tsv");
  EXPECT_EQ(again.edits[0], WordEdit::Realigned);
  EXPECT_EQ(again.fileWord, want);
}

TEST(CorrectionsPlan, CaseAndPunctuationDoNotMakeAMismatch) {
  const auto s = script("Hello, world!");
  const auto file = evenChart({"HELLO", "world."});
  const auto plan = planCorrections(s, file, TimingHistory{}, kTol, "f.tsv");
  EXPECT_EQ(plan.count(WordEdit::Corrected), 2);
  EXPECT_TRUE(plan.dropped.empty());
}

TEST(CorrectionsPlan, TwoCorrectedWordsThatOverlapAreAnErrorNamingBoth) {
  const auto s = script("one two three");
  auto file = evenChart({"one", "two", "three"});
  file.words[1].endSec = 1.3;  // into "three" (1.0-1.5); no previous output to tell who moved
  try {
    planCorrections(s, file, TimingHistory{}, kTol, "fix.tsv");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_THAT(m, HasSubstr("fix.tsv")) << m;
    EXPECT_THAT(m, HasSubstr("'two' (0.500-1.300 s)")) << m;
    EXPECT_THAT(m, HasSubstr("'three' (1.000-1.500 s)")) << m;
    EXPECT_THAT(m, HasSubstr("no earlier sync output")) << m;
  }
}

TEST(CorrectionsPlan, AFileForAnotherRecordingIsRejected) {
  const auto s = script("one two three");
  const auto file = evenChart({"alpha", "beta"});
  try {
    planCorrections(s, file, TimingHistory{}, kTol, "other.tsv");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("other.tsv: none of its 2 words matches"))
        << e.what();
  }
}

std::string planError(const std::vector<core::ScriptWord>& s, const core::TimingChart& file,
                      const TimingHistory& history = {}) {
  try {
    planCorrections(s, file, history, kTol, "other.tsv");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(CorrectionsPlan, AFileOfWhichMostWordsDoNotLineUpWithTheScriptIsAnotherRecordings) {
  // One word in four lines up: "In being comparatively modern." (LJ001-0002) given to a script
  // of other words. It used to be taken (1 corrected, 3 retyped) and overwrite good outputs.
  const auto s = script("Printing, in the only sense with which we are at present concerned");
  const auto other = evenChart({"In", "being", "comparatively", "modern."});
  EXPECT_EQ(planError(s, other),
            "corrections: other.tsv: only 1 of its 4 words line up with the script's (3 retyped, 0 not in the "
            "script), so it does not seem to be this recording's chart; give the file made from this "
            "recording's output (NAME.words.tsv, NAME.TextGrid, NAME.chart.txt), or, if the script changed "
            "since, run sync without --corrections first");
  EXPECT_THAT(planError(s, other, alignedHistory(evenChart({"Printing", "in", "the"}))), HasSubstr("only 1 of its 4"));
  // Half of them is not most: a 4-word file with 2 words retyped is the user's to make.
  EXPECT_EQ(planError(script("one two three four"), evenChart({"one", "two", "tree", "for"})), "");
  EXPECT_THAT(planError(script("one two three four"), evenChart({"one", "to", "tree", "for"})),
              HasSubstr("only 1 of its 4"));
}

TEST(CorrectionsPlan, TyposAndWordsTypedInAreStillThisRecordingsFile) {
  // LJ001-0001's 27 words with 3 labels retyped, 2 words typed in and one deleted.
  const auto s = script(
      "Printing, in the only sense with which we are at present concerned, differs from most if not "
      "from all the arts and crafts represented in the Exhibition");
  auto file = evenChart({"Printing", "in", "teh", "only", "sense", "um", "with", "which", "we", "are", "at",
                         "present", "concerned", "differs", "form", "most", "if", "not", "from", "all", "uh",
                         "the", "arts", "and", "craft", "represented", "in", "Exhibition"});
  const auto plan = planCorrections(s, file, TimingHistory{}, kTol, "fix.tsv");
  EXPECT_EQ(plan.count(WordEdit::Retyped), 3);
  EXPECT_EQ(plan.dropped.size(), 2u);
  EXPECT_EQ(plan.count(WordEdit::Added), 1);
}

// Each recording's script given another recording's words as corrections, over the bundled
// recordings whose texts are unrelated (demo.txt is LJ001-0001's text, mfa_cold_um's is part of
// mfa_cold_corpus's): refused, each of them.
class ForeignCorrections : public ::testing::TestWithParam<std::pair<const char*, const char*>> {};

std::string bundledText(const std::string& name) {
  std::ifstream in(std::string(SPEAKU2_SOURCE_DIR) + "/test_audio/" + name + ".txt");
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST_P(ForeignCorrections, AreRefusedAsAnotherRecordingsFile) {
  const auto [scriptName, fileName] = GetParam();
  std::vector<std::string> words;
  for (const auto& w : script(bundledText(fileName))) words.push_back(w.text);
  ASSERT_FALSE(words.empty());
  const std::string m = planError(script(bundledText(scriptName)), evenChart(words));
  EXPECT_TRUE(m.find("does not seem to be this recording's chart") != std::string::npos ||
              m.find("matches the script's words; is it the file for this recording?") != std::string::npos)
      << scriptName << " with " << fileName << "'s words: " << m;
}

std::vector<std::pair<const char*, const char*>> foreignPairs() {
  static const char* kUnrelated[] = {"LJ001-0001", "LJ001-0002", "LJ001-0003", "mfa_acoustic_um", "mfa_cold_um"};
  std::vector<std::pair<const char*, const char*>> pairs;
  for (const char* a : kUnrelated) {
    for (const char* b : kUnrelated) {
      if (std::string(a) != b) pairs.emplace_back(a, b);
    }
  }
  return pairs;
}

INSTANTIATE_TEST_SUITE_P(Bundled, ForeignCorrections, ::testing::ValuesIn(foreignPairs()),
                         [](const auto& p) {
                           std::string n = std::string(p.param.first) + "_with_" + p.param.second;
                           for (char& c : n) c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
                           return n;
                         });

TEST(CorrectionsPlan, MatchKeyIgnoresCaseAndPunctuationButKeepsApostrophes) {
  EXPECT_EQ(matchKey("Name's,"), "name's");
  EXPECT_EQ(matchKey("\"WORLD!\""), "world");
}

TEST(CorrectionsRead, EmptyAndMalformedFilesNameTheFile) {
  const test::ScratchDir scratch("corrections_read");
  const auto& dir = scratch.path();
  const auto empty = dir / "empty.tsv";
  std::ofstream(empty) << "";
  EXPECT_THROW(
      {
        try {
          readCorrections(empty, 24);
        } catch (const InputError& e) {
          EXPECT_THAT(std::string(e.what()), HasSubstr("empty.tsv")) << e.what();
          throw;
        }
      },
      InputError);
  const auto bad = dir / "bad.tsv";
  std::ofstream(bad) << "0.1\t0.4\thello\n0.9\t0.5\tworld\n";
  try {
    readCorrections(bad, 24);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_THAT(m, HasSubstr("bad.tsv")) << m;
    EXPECT_THAT(m, HasSubstr("2")) << m;  // the line
  }
}

TEST(CorrectionsRead, LinesOutOfTimeOrderAreAnErrorNamingTheLineAndBothWords) {
  const test::ScratchDir scratch("corrections_order");
  const auto& dir = scratch.path();
  const auto error = [&](const std::string& file, const std::string& text) -> std::string {
    std::ofstream(dir / file) << text;
    try {
      readCorrections(dir / file, 24);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  // Two lines swapped: read in file order, 'we' would be dropped and the script's 'we' added.
  EXPECT_EQ(error("swapped.tsv", "0.1\t0.4\twith\n0.6\t0.9\twe\n0.4\t0.6\twhich\n"),
            "corrections: " + (dir / "swapped.tsv").string() +
                ": line 3: 'we' (0.600-0.900 s) and 'which' (0.400-0.600 s) are out of order: 'which' starts "
                "before 'we' on the line before it; put the lines in the order the words are said");
  EXPECT_THAT(error("swapped.chart.txt", "with\\2\\10\\None\nwe\\14\\22\\None\nwhich\\10\\14\\None\n"),
              HasSubstr(": line 3: 'we' (frames 14-22) and 'which' (frames 10-14) are out of order"));
  EXPECT_THAT(error("swapped.json",
                  R"({"format":"speaku2.timing","version":1,"words":[{"word":"we","start":0.6,"end":0.9},)"
                  R"({"word":"which","start":0.4,"end":0.6}]})"),
              HasSubstr(": words[1]: 'we' (0.600-0.900 s) and 'which'"));
  // A boundary moved into the next word is a correction (the kept word gives way), not an error;
  // so is a start within the file's resolution of the one before it.
  EXPECT_EQ(error("moved.tsv", "0.1\t0.55\twith\n0.4\t0.6\twhich\n0.6\t0.9\twe\n"), "");
  EXPECT_EQ(error("touch.tsv", "0.1\t0.4\twith\n0.0996\t0.6\twhich\n"), "");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace speaku2::pipeline
