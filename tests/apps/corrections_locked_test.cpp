// Locked means locked (issue 28), one named test per case found by trying corrections as a new
// user would: kept words' phones shifted by a few ms, "knew" changed pronunciation, re-aligned
// neighbours left new gaps ("the" ending at 0.584, "blue" starting at 0.599), "to" after a
// corrected "power" moved, and "blue" counted as corrected without saying why. Pure data in,
// data out (planCorrections and the review), except where a test says it aligns real audio.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "speaku2/align/constrained.hpp"
#include "speaku2/align/factory.hpp"
#include "speaku2/audio/signal.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/phoneme.hpp"
#include "speaku2/core/phonemizer.hpp"
#include "speaku2/core/script.hpp"
#include "speaku2/core/timing_io.hpp"
#include "speaku2/formats/text_formats.hpp"
#include "speaku2/pipeline/corrections.hpp"
#include "speaku2/pipeline/review.hpp"
#include "speaku2/pipeline/sync.hpp"
#include "speaku2/pipeline/timing_history.hpp"
#include "run_cli.hpp"

namespace speaku2::pipeline {
namespace {

using ::testing::HasSubstr;

constexpr double kTol = 0.0005;

// The script's pronunciations from the bundled dictionary, as sync gives them.
std::vector<core::Pronunciation> pronounce(const std::vector<core::ScriptWord>& script) {
  static const core::Phonemizer phonemizer;
  std::vector<core::Pronunciation> out;
  for (const auto& w : script) out.push_back(phonemizer.pronounce(w.text));
  return out;
}

/// `script` aligned with the energy aligner on test_audio/CLIP under `plan`'s locks and joins.
align::ConstrainedResult alignPlanned(const std::vector<core::ScriptWord>& script, const CorrectionPlan& plan,
                                     const std::string& clip) {
  const auto aligner = align::makeAligner("energy");
  const audio::Signal signal =
      audio::loadAudio(std::string(SPEAKU2_SOURCE_DIR) + "/test_audio/" + clip, audio::kAnalysisRateHz);
  align::AlignInput in;
  in.signal = &signal;
  in.words = script;
  in.pronunciations = pronounce(script);
  in.locks = plan.locks;
  in.joinedAfter = plan.joinedAfter;
  return align::alignWithLocks(*aligner, in);
}

struct Take {
  std::vector<core::ScriptWord> script;
  TimingHistory history;
};

// Words with their phones, each word's phones splitting it evenly, every word touching the next.
// `words` as "text:start:end:PH PH PH".
Take take(const std::vector<std::string>& words) {
  Take t;
  TimingRecord r;
  r.run = 1;
  std::string text;
  for (const auto& spec : words) {
    const auto a = spec.find(':'), b = spec.find(':', a + 1), c = spec.find(':', b + 1);
    core::TimedWord w;
    w.text = spec.substr(0, a);
    w.startSec = std::stod(spec.substr(a + 1, b - a - 1));
    w.endSec = std::stod(spec.substr(b + 1, c - b - 1));
    std::vector<std::string> phones;
    for (std::size_t p = c + 1; p < spec.size();) {
      std::size_t q = spec.find(' ', p);
      if (q == std::string::npos) q = spec.size();
      phones.push_back(spec.substr(p, q - p));
      p = q + 1;
    }
    for (std::size_t k = 0; k < phones.size(); ++k) {
      const double d = (w.endSec - w.startSec) / double(phones.size());
      r.phones.push_back({phones[k], w.startSec + d * double(k), w.startSec + d * double(k + 1), int(r.words.size()), 1.0});
    }
    text += w.text + " ";
    r.words.push_back(w);
  }
  r.edits.assign(r.words.size(), WordEdit::Aligned);
  t.history = {r};
  t.script = core::tokenizeScript(text, "script");
  return t;
}

// The chart sync wrote for that run (what the user edits).
core::TimingChart output(const TimingRecord& r) {
  core::TimingChart c;
  c.words = r.words;
  c.phones = r.phones;
  return c;
}

const align::WordLock* lockOf(const CorrectionPlan& plan, std::size_t word) {
  for (const auto& l : plan.locks) {
    if (l.wordIndex == word) return &l;
  }
  return nullptr;
}

TEST(CorrectionsLocked, KeptWordsKeepTheirRecordedPhonesExactly) {
  const Take t = take({"a:0.0:0.4:AH", "quick:0.4:0.9:K W IH K", "brown:0.9:1.4:B R AW N", "fox:1.4:1.9:F AA K S",
                       "jumps:1.9:2.5:JH AH M P S"});
  auto file = output(t.history[0]);
  file.words[3].endSec = 2.0;  // "fox" ends later, into "jumps"
  const auto plan = planCorrections(t.script, file, t.history, kTol, "fix.json");
  ASSERT_EQ(plan.edits[1], WordEdit::Kept);
  const auto* quick = lockOf(plan, 1);
  ASSERT_NE(quick, nullptr);
  ASSERT_TRUE(quick->phones.has_value());
  ASSERT_EQ(quick->phones->size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    const auto& was = t.history[0].phones[1 + k];
    EXPECT_EQ((*quick->phones)[k].phone, was.phone);
    EXPECT_EQ((*quick->phones)[k].startSec, was.startSec) << k;
    EXPECT_EQ((*quick->phones)[k].endSec, was.endSec) << k;
  }
  // The corrected word keeps the phone times that still fit and stretches its last phone.
  const auto* fox = lockOf(plan, 3);
  ASSERT_NE(fox, nullptr);
  ASSERT_TRUE(fox->phones.has_value());
  EXPECT_EQ((*fox->phones)[2].endSec, t.history[0].phones[11].endSec);  // K's end, unmoved
  EXPECT_FALSE((*fox->phones)[3].endSec.has_value()) << "S ends with the word, aligned again";
}

TEST(CorrectionsLocked, KnewKeepsThePronunciationItWasAlignedWith) {
  const Take t = take({"he:0.0:0.3:HH IY", "knew:0.3:0.8:N Y UW", "it:0.8:1.1:IH T", "well:1.1:1.5:W EH L"});
  core::Pronunciation knew;
  knew.slots = {{core::Phoneme::n, false}, {core::Phoneme::UW, false}};
  knew.variants = {{{core::Phoneme::n, false}, {core::Phoneme::y, false}, {core::Phoneme::UW, false}}};
  std::vector<core::Pronunciation> prons(4);
  prons[1] = knew;
  // "well" corrected: "knew", two words away, is kept.
  auto file = output(t.history[0]);
  file.words[3].endSec = 1.7;
  auto plan = planCorrections(t.script, file, t.history, kTol, "fix.TextGrid", prons);
  ASSERT_EQ(plan.edits[1], WordEdit::Kept);
  const auto* l = lockOf(plan, 1);
  ASSERT_NE(l, nullptr);
  ASSERT_TRUE(l->phones.has_value());
  ASSERT_EQ(l->phones->size(), 3u);
  EXPECT_EQ((*l->phones)[1].phone, "Y") << "N Y UW, as recorded, not the first pronunciation N UW";

  // The same word corrected keeps its variant too (its phone times re-fit, its labels not).
  file = output(t.history[0]);
  file.words[1].startSec = 0.25;
  file.words[0].endSec = 0.25;
  plan = planCorrections(t.script, file, t.history, kTol, "fix.TextGrid", prons);
  ASSERT_EQ(plan.edits[1], WordEdit::Corrected);
  l = lockOf(plan, 1);
  ASSERT_TRUE(l && l->phones.has_value());
  ASSERT_EQ(l->phones->size(), 3u);
  EXPECT_EQ((*l->phones)[1].phone, "Y");

  // Edited in the lexicon (only N UW now): its phones are aligned again inside its times.
  core::Pronunciation edited;
  edited.slots = knew.slots;
  prons[1] = edited;
  file = output(t.history[0]);
  file.words[3].endSec = 1.7;
  plan = planCorrections(t.script, file, t.history, kTol, "fix.TextGrid", prons);
  ASSERT_EQ(plan.edits[1], WordEdit::Kept);
  l = lockOf(plan, 1);
  ASSERT_NE(l, nullptr);
  EXPECT_FALSE(l->phones.has_value());
  EXPECT_DOUBLE_EQ(l->startSec, 0.3) << "its times stay";
}

TEST(CorrectionsLocked, TheAndBlueStillTouchWhenTheirBoundaryWasNotMoved) {
  // "the" and "blue" touched at 0.590; the user moves the end of "blue" into "sky": "the" is
  // kept, "sky" re-aligned; blue|sky was moved, the|blue was not: the|blue must still touch,
  // and sky|is (touching, not moved) must too.
  const Take t = take({"the:0.3:0.59:DH AH", "blue:0.59:0.9:B L UW", "sky:0.9:1.4:S K AY", "is:1.4:1.6:IH Z",
                       "clear:1.6:2.1:K L IH R"});
  auto file = output(t.history[0]);
  file.words[1].endSec = 1.0;
  const auto plan = planCorrections(t.script, file, t.history, kTol, "fix.tsv");
  EXPECT_EQ(plan.edits[0], WordEdit::Realigned);
  EXPECT_EQ(plan.edits[2], WordEdit::Realigned);
  EXPECT_EQ(plan.joinedAfter, (std::vector<std::size_t>{0, 2, 3})) << "the|blue, sky|is, is|clear";

  // Through the constrained aligner with a real recording and the energy aligner: the joins hold.
  const auto r = alignPlanned(t.script, plan, "LJ001-0003.wav");
  const auto& w = r.chart.words;
  EXPECT_EQ(w[0].endSec, w[1].startSec) << "'the' ends where 'blue' starts";
  EXPECT_EQ(w[2].endSec, w[3].startSec) << "'sky' ends where 'is' starts";
  EXPECT_EQ(w[1].startSec, 0.59);
  EXPECT_EQ(w[1].endSec, 1.0);
}

TEST(CorrectionsLocked, ToAfterACorrectedPowerStartsWherePowerStillEnds) {
  // "power" (5.6-6.151) gets a new start; its end, which "to" started at, is not moved. "to" is
  // re-aligned as its neighbour, but starts exactly at 6.151 again.
  const Take t = take({"the:5.2:5.6:DH AH", "power:5.6:6.151:P AW ER", "to:6.151:6.3:T UW", "go:6.3:6.7:G OW"});
  auto file = output(t.history[0]);
  file.words[1].startSec = 5.65;
  file.words[0].endSec = 5.65;
  const auto plan = planCorrections(t.script, file, t.history, kTol, "fix.TextGrid");
  EXPECT_EQ(plan.edits[2], WordEdit::Realigned);
  EXPECT_THAT(plan.joinedAfter, ::testing::Contains(std::size_t(1))) << "power|to";
  const auto r = alignPlanned(t.script, plan, "LJ001-0001.wav");
  EXPECT_EQ(r.chart.words[2].startSec, 6.151);
  EXPECT_EQ(r.chart.words[1].endSec, 6.151);
}

TEST(CorrectionsLocked, BlueCountsAsCorrectedForSharingTheMovedBoundaryAndTheSummarySaysSo) {
  const Take t = take({"the:0.3:0.59:DH AH", "blue:0.59:0.9:B L UW", "sky:0.9:1.4:S K AY", "is:1.4:1.6:IH Z"});
  auto file = output(t.history[0]);
  file.words[0].endSec = 0.62;  // one drag in Praat: the end of "the" and the start of "blue"
  file.words[1].startSec = 0.62;
  auto plan = planCorrections(t.script, file, t.history, kTol, "fix.TextGrid");
  plan.correctionsPath = "fix.TextGrid";
  plan.formatName = "textgrid";
  ASSERT_EQ(plan.edits[0], WordEdit::Corrected);
  ASSERT_EQ(plan.edits[1], WordEdit::Corrected);
  EXPECT_EQ(plan.reasons[0], WordReason::SharedBoundary);
  EXPECT_EQ(plan.reasons[1], WordReason::SharedBoundary);
  EXPECT_EQ(plan.sharedBoundaries, 1);
  core::TimingChart chart = file;
  const auto rows = buildReview(chart, &plan);
  const std::string text = formatReviewText(rows, "take", &plan);
  EXPECT_THAT(text, HasSubstr(": 2 corrected (2 sharing the boundary you moved), 1 kept, 1 re-aligned around them "
                              "(1 next to a correction), 0 added"));
  EXPECT_THAT(text, HasSubstr("'blue'  corrected: shares a boundary you moved with the word next to it"));
  const std::string tsv = formatReviewTsv(rows);
  EXPECT_THAT(tsv, HasSubstr("\tnote\twhy\n"));
  EXPECT_THAT(tsv, HasSubstr("\tcorrected\t2\t\tshares a boundary you moved with the word next to it\n"));
  EXPECT_THAT(tsv, HasSubstr("\trealigned\t3\t\tnext to a correction\n"));

  // A word moved on its own (the end of "blue" into "sky") is "you moved", and a word locked in
  // an earlier round "from an earlier round".
  file = output(t.history[0]);
  file.words[1].endSec = 1.0;
  plan = planCorrections(t.script, file, t.history, kTol, "fix.TextGrid");
  EXPECT_EQ(plan.reasons[1], WordReason::Moved);
  TimingRecord second = t.history[0];
  second.run = 2;
  second.words[1].endSec = 1.0;
  second.words[2].startSec = 1.0;
  second.edits = plan.edits;
  TimingHistory both = {t.history[0], second};
  file = output(second);
  file.words[3].endSec = 1.7;
  plan = planCorrections(t.script, file, both, kTol, "fix.TextGrid");
  EXPECT_EQ(plan.reasons[1], WordReason::EarlierRound);
  EXPECT_EQ(plan.reasons[3], WordReason::Moved);
  plan.correctionsPath = "fix.TextGrid";
  EXPECT_THAT(formatReviewText(buildReview(file, &plan), "take", &plan),
              HasSubstr(": 2 corrected (1 you moved, 1 from an earlier round), "));
}

TEST(CorrectionsLocked, AMovedPhoneBoundaryLocksBothPhonesAndFreesTheRest) {
  const Take t = take({"a:0.0:0.4:AH", "quick:0.4:0.9:K W IH K", "brown:0.9:1.4:B R AW N"});
  auto file = output(t.history[0]);
  // The boundary between W and IH (0.65) moved to 0.68 in the phones tier.
  file.phones[2].endSec = 0.68;
  file.phones[3].startSec = 0.68;
  const auto plan = planCorrections(t.script, file, t.history, kTol, "fix.TextGrid");
  EXPECT_EQ(plan.edits[1], WordEdit::Kept) << "its times are unchanged";
  EXPECT_EQ(plan.movedPhoneEdges[1], 1);
  const auto* l = lockOf(plan, 1);
  ASSERT_TRUE(l && l->phones.has_value());
  const auto& p = *l->phones;
  EXPECT_EQ(*p[1].startSec, t.history[0].phones[2].startSec) << "W's other edge locked";
  EXPECT_EQ(*p[1].endSec, 0.68);
  EXPECT_EQ(*p[2].startSec, 0.68);
  EXPECT_EQ(*p[2].endSec, t.history[0].phones[3].endSec) << "IH's other edge locked";
  EXPECT_EQ(*p[0].startSec, 0.4) << "K starts with the word";
  EXPECT_FALSE(p[0].endSec.has_value()) << "K's end: aligned again";
  EXPECT_FALSE(p[3].startSec.has_value());
  EXPECT_EQ(plan.count(WordEdit::Corrected), 0);
  EXPECT_EQ(plan.count(WordEdit::Realigned), 0) << "a phone edit frees no neighbour";
  // Other words keep every phone.
  const auto* brown = lockOf(plan, 2);
  ASSERT_TRUE(brown && brown->phones.has_value());
  for (const auto& ph : *brown->phones) EXPECT_TRUE(ph.startSec && ph.endSec);
}

TEST(CorrectionsLocked, ASpanPlacedByTheEnergyFallbackIsListedInTheReviewWithTheReason) {
  const Take t = take({"the:0.3:0.59:DH AH", "blue:0.59:0.9:B L UW", "sky:0.9:1.4:S K AY"});
  auto file = output(t.history[0]);
  file.words[1].endSec = 1.0;
  auto plan = planCorrections(t.script, file, t.history, kTol, "fix.tsv");
  plan.correctionsPath = "fix.tsv";
  plan.alignNotes[2] = "the acoustic aligner could not match this word to the recording between 1.000 and "
                       "1.385 s; placed by the energy segmenter, check both boundaries";
  core::TimingChart chart = file;
  chart.words[2].source = core::TimingSource::Fallback;
  chart.words[2].confidence = 0.5;  // the fallback's cap: not below the low-confidence threshold
  const auto rows = buildReview(chart, &plan);
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows[0].word, "sky");
  EXPECT_EQ(rows[0].issue, ReviewIssue::LowConfidence);
  EXPECT_THAT(rows[0].note, HasSubstr("placed by the energy segmenter"));
  EXPECT_THAT(formatReviewText(rows, "take", &plan),
              HasSubstr("'sky'  low confidence 0.50: the acoustic aligner could not match this word"));
}

// End to end through sync --corrections (Session) on a real take with the default aligner: a
// boundary between two phones moved in the TextGrid's phones tier, as Praat writes it.
TEST(CorrectionsLocked, APhoneBoundaryMovedInTheTextGridPhonesTierComesBackExactly) {
  const test::ScratchDir dir("corrections-phone-tier");
  SyncOptions opts;
  opts.formats = {"words", "phones", "textgrid"};
  Session session(opts);
  SyncRequest req;
  req.audioPath = test::testAudio("LJ001-0001.wav");
  req.scriptText = core::readTextFile(test::testAudio("LJ001-0001.txt"));
  req.outDir = dir.path();
  req.outputName = "take";
  const SyncResult first = session.run(req);
  // "present" (word 11): the boundary between its first two phones, 15 ms later.
  const std::size_t k = 10;
  ASSERT_EQ(first.chart.words[k].text, "present");
  core::TimingChart edited = first.chart;
  std::vector<std::size_t> its;
  for (std::size_t p = 0; p < edited.phones.size(); ++p) {
    if (edited.phones[p].wordIndex == int(k)) its.push_back(p);
  }
  ASSERT_GE(its.size(), 3u);
  const double moved = std::round((edited.phones[its[0]].endSec + 0.015) * 1e6) / 1e6;
  ASSERT_LT(moved, edited.phones[its[1]].endSec);
  edited.phones[its[0]].endSec = moved;
  edited.phones[its[1]].startSec = moved;
  formats::ExportContext ctx;
  ctx.chart = edited;
  ctx.audioSec = first.audioSec;
  test::spit(dir.path() / "fixed.TextGrid", formats::formatTextGrid(ctx));

  req.correctionsPath = dir.path() / "fixed.TextGrid";
  const SyncResult second = session.run(req);
  ASSERT_TRUE(second.corrections.has_value());
  const CorrectionPlan& plan = *second.corrections;
  EXPECT_EQ(plan.count(WordEdit::Corrected), 0);
  EXPECT_EQ(plan.count(WordEdit::Realigned), 0);
  EXPECT_EQ(plan.movedPhoneEdges[k], 1);
  std::vector<core::TimedPhone> got;
  for (const auto& p : second.chart.phones) {
    if (p.wordIndex == int(k)) got.push_back(p);
  }
  ASSERT_EQ(got.size(), its.size());
  EXPECT_EQ(got[0].endSec, moved);
  EXPECT_EQ(got[1].startSec, moved);
  EXPECT_EQ(got[0].startSec, first.chart.phones[its[0]].startSec) << "the phone's other edge";
  EXPECT_EQ(got[1].endSec, first.chart.phones[its[1]].endSec) << "the phone's other edge";
  // Every word keeps its times, and every other word its phones.
  for (std::size_t i = 0; i < first.chart.words.size(); ++i) {
    EXPECT_EQ(second.chart.words[i].startSec, first.chart.words[i].startSec) << i;
    EXPECT_EQ(second.chart.words[i].endSec, first.chart.words[i].endSec) << i;
  }
  std::size_t others = 0;
  for (std::size_t p = 0, q = 0; p < first.chart.phones.size(); ++p) {
    if (first.chart.phones[p].wordIndex == int(k)) continue;
    while (q < second.chart.phones.size() && second.chart.phones[q].wordIndex == int(k)) ++q;
    ASSERT_LT(q, second.chart.phones.size());
    EXPECT_EQ(second.chart.phones[q].phone, first.chart.phones[p].phone);
    EXPECT_EQ(second.chart.phones[q].startSec, first.chart.phones[p].startSec) << p;
    EXPECT_EQ(second.chart.phones[q].endSec, first.chart.phones[p].endSec) << p;
    ++q;
    ++others;
  }
  EXPECT_GT(others, 50u);
  const std::string review = core::readTextFile(dir.path() / "take.review.txt");
  EXPECT_THAT(review, HasSubstr(": 0 corrected, 27 kept (1 with phone boundaries you moved), 0 re-aligned"));
  EXPECT_THAT(review, HasSubstr("'present'  kept: unchanged since the output the file was made from; 1 phone "
                                "boundary you moved, its other phones aligned again inside it"));
}

TEST(CorrectionsLocked, TheHistoryRecordsPhonesAndReadsOldFilesWithout) {
  TimingRecord r;
  r.run = 1;
  r.fps = 24;
  r.words = {{"knew", 0.3, 0.8}};
  r.edits = {WordEdit::Aligned};
  r.phones = {{"N", 0.3, 0.4, 0, 1.0}, {"Y", 0.4, 0.5, 0, 1.0}, {"UW", 0.5, 0.8, 0, 1.0}};
  const std::string text = formatTimingHistory({r});
  EXPECT_THAT(text, HasSubstr("run\tfps\tword\tstart\tend\tedit\tphones\n"));
  EXPECT_THAT(text, HasSubstr("\taligned\tN 0.300000 0.400000,Y 0.400000 0.500000,UW 0.500000 0.800000\n"));
  const auto back = parseTimingHistory(text, "h.tsv");
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].phones, r.phones);
  // Written before phones were recorded: no phones, still read.
  const auto old = parseTimingHistory("run\tfps\tword\tstart\tend\tedit\n1\t24\tknew\t0.3\t0.8\taligned\n", "h.tsv");
  ASSERT_EQ(old.size(), 1u);
  EXPECT_TRUE(old[0].phones.empty());
  EXPECT_THROW(
      {
        try {
          parseTimingHistory("1\t24\tknew\t0.3\t0.8\taligned\tN 0.3\n", "h.tsv");
        } catch (const InputError& e) {
          EXPECT_THAT(e.what(), HasSubstr("history: h.tsv: line 1: phones 'N 0.3' are not PHONE START END items"));
          throw;
        }
      },
      InputError);
}

}  // namespace
}  // namespace speaku2::pipeline
