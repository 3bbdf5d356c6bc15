// The calibrated timing flag (pipeline/timing_flags.hpp): the rule file's parser and its
// messages, the score formula, which words may be flagged, and the evidence on a chart over a
// synthesized signal whose levels are known.
#include "speaku2/pipeline/timing_flags.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "speaku2/core/error.hpp"
#include "speaku2/pipeline/review.hpp"

using ::testing::HasSubstr;

namespace speaku2::pipeline {
namespace {

/// A rule text with every evidence weight 0 but `name`'s.
std::string ruleText(const std::string& extra, double bias = -1.0, const std::string& threshold = "0.5") {
  std::string t = "# test rule\nbias\t" + std::to_string(bias) + "\nthreshold\t" + threshold + "\n";
  for (const auto& n : timingEvidenceNames()) t += "weight\t" + n + "\t" + (n == extra ? "2" : "0") + "\n";
  return t;
}

std::size_t indexOf(const std::string& name) {
  const auto& n = timingEvidenceNames();
  return std::size_t(std::find(n.begin(), n.end(), name) - n.begin());
}

TEST(TimingFlagRule, ScoreIsTheLogisticOfTheWeightedSum) {
  const auto rule = parseTimingFlagRule(ruleText("low_confidence", -1.0), "t.tsv");
  std::vector<double> e(timingEvidenceNames().size(), 0.0);
  EXPECT_NEAR(rule.score(e), 1.0 / (1.0 + std::exp(1.0)), 1e-12);
  e[indexOf("low_confidence")] = 0.75;  // -1 + 2 * 0.75 = 0.5
  EXPECT_NEAR(rule.score(e), 1.0 / (1.0 + std::exp(-0.5)), 1e-12);
  EXPECT_EQ(rule.threshold, 0.5);
}

TEST(TimingFlagRule, TheBuiltInRuleParsesAndWeighsEveryName) {
  const auto& rule = defaultTimingFlagRule();
  EXPECT_EQ(rule.weights.size(), timingEvidenceNames().size());
  EXPECT_GT(rule.threshold, 0.0);
  EXPECT_LT(rule.threshold, 1.0);
}

struct BadRule {
  std::string text;
  std::string message;
};

class TimingFlagRuleErrors : public ::testing::TestWithParam<BadRule> {};

TEST_P(TimingFlagRuleErrors, NameTheFileLineAndProblem) {
  try {
    parseTimingFlagRule(GetParam().text, "t.tsv");
    FAIL() << "no error for:\n" << GetParam().text;
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(GetParam().message));
  }
}

INSTANTIATE_TEST_SUITE_P(
    Table, TimingFlagRuleErrors,
    ::testing::Values(BadRule{ruleText("") + "weight\tloudness\t1\n",
                              "flags: t.tsv line " + std::to_string(timingEvidenceNames().size() + 4) +
                                  ": unknown evidence 'loudness'"},
                      BadRule{ruleText("", -1.0, "1.5"), "flags: t.tsv line 3: threshold 1.5 is not in (0, 1)"},
                      BadRule{ruleText("", -1.0, "half"), "flags: t.tsv line 3: 'half' is not a number"},
                      BadRule{"bias\t0\nthreshold\t0.5\n", "flags: t.tsv: no weight for 'aligner_mark'"},
                      BadRule{"threshold\t0.5\nbias 0\n", "flags: t.tsv line 2: expected bias<TAB>VALUE"}));

TEST(ApplyTimingFlags, FlagsAtTheThresholdAndNeverAUserTimedWord) {
  const auto rule = parseTimingFlagRule(ruleText("aligner_mark", -1.0), "t.tsv");  // mark: -1 + 2 > 0
  core::TimingChart chart;
  chart.words = {{"a", 0.0, 0.2}, {"b", 0.2, 0.4}, {"c", 0.4, 0.6}, {"d", 0.6, 0.8}};
  for (auto& w : chart.words) w.source = core::TimingSource::Acoustic;
  chart.words[2].source = core::TimingSource::Locked;
  chart.words[3].source = core::TimingSource::Manual;
  std::vector<std::vector<double>> ev(4, std::vector<double>(timingEvidenceNames().size(), 0.0));
  for (auto& row : ev) row[indexOf("aligner_mark")] = 1.0;
  ev[1][indexOf("aligner_mark")] = 0.0;
  chart.words[1].flagged = true;  // overwritten: the rule decides
  applyTimingFlags(chart, ev, rule);
  EXPECT_TRUE(chart.words[0].flagged);
  EXPECT_FALSE(chart.words[1].flagged);
  EXPECT_FALSE(chart.words[2].flagged) << "locked";
  EXPECT_FALSE(chart.words[3].flagged) << "manual";
}

/// 2 s at 16 kHz: noise at -60 dB, a -20 dB tone burst over [0.5, 1.0) and [1.3, 1.6).
audio::Signal twoBursts() {
  audio::Signal s;
  s.sampleRateHz = 16000;
  s.samples.resize(32000);
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.0f, 0.001f);
  for (std::size_t i = 0; i < s.samples.size(); ++i) {
    const double t = double(i) / 16000.0;
    const bool on = (t >= 0.5 && t < 1.0) || (t >= 1.3 && t < 1.6);
    s.samples[i] = noise(rng) + (on ? float(0.14 * std::sin(2.0 * M_PI * 440.0 * t)) : 0.0f);
  }
  return s;
}

TEST(TimingEvidence, PausesLevelsAndNeighboursOnAKnownSignal) {
  const audio::Signal signal = twoBursts();
  core::TimingChart chart;
  // "one" and "two" share the first burst; "three" starts 50 ms early, before its burst.
  chart.words = {{"one", 0.5, 0.75}, {"two", 0.75, 1.0}, {"three", 1.25, 1.6}};
  chart.words[1].confidence = 0.4;
  chart.words[2].startSdSec = 0.03;  // the aligner's posterior spread: 3 frames at the start
  chart.words[2].endSdSec = 0.005;
  chart.phones = {{"W", 0.5, 0.6, 0, 0.9}, {"AH", 0.6, 0.7, 0, 0.8}, {"N", 0.7, 0.75, 0, 0.3},
                  {"T", 0.75, 0.85, 1, 0.9}, {"UW", 0.85, 1.0, 1, 0.9},
                  {"TH", 1.25, 1.4, 2, 0.9}, {"R", 1.4, 1.5, 2, 0.9}, {"IY", 1.5, 1.6, 2, 0.9}};
  const auto rows = timingEvidence(chart, {false, true, false}, signal);
  ASSERT_EQ(rows.size(), 3u);
  for (const auto& r : rows) ASSERT_EQ(r.size(), timingEvidenceNames().size());
  const auto at = [&](std::size_t w, const char* name) { return rows[w][indexOf(name)]; };
  EXPECT_EQ(at(1, "aligner_mark"), 1.0);
  EXPECT_NEAR(at(1, "low_confidence"), 0.6, 1e-12);
  EXPECT_NEAR(at(0, "low_phone"), 0.7, 1e-12) << "N at 0.3";
  EXPECT_NEAR(at(1, "prev_low_phone"), 0.7, 1e-12);
  EXPECT_EQ(at(0, "pause_before"), 1.0) << "the take's first word";
  EXPECT_EQ(at(0, "pause_after"), 0.0) << "connected to 'two'";
  EXPECT_EQ(at(1, "pause_after"), 1.0) << "0.25 s gap";
  EXPECT_NEAR(at(2, "gap_before"), std::log1p(0.25 / 0.1), 1e-12);
  EXPECT_EQ(at(1, "stop_after_pause"), 0.0) << "T, but no pause before";
  EXPECT_EQ(at(1, "weak_end_at_pause"), 0.0) << "ends in a vowel";
  // Outside "one"'s start is the noise, about 40 dB below the burst (-4 units of 10 dB; the
  // high-pass takes a little of the noise); inside "three"'s start is the noise too (its burst
  // starts 50 ms later), at the take's floor.
  EXPECT_NEAR(at(0, "outside_start"), -4.0, 0.1);
  EXPECT_LT(at(2, "inside_start"), -2.0);
  EXPECT_NEAR(at(2, "inside_start_floor"), 0.0, 0.3) << "at the floor";
  EXPECT_GT(at(0, "inside_start_floor"), 3.5) << "the burst, 40 dB over the floor";
  EXPECT_EQ(at(1, "inside_start_floor"), 0.0) << "no pause before: not measured";
  EXPECT_NEAR(at(2, "start_spread"), std::log1p(3.0), 1e-12);
  EXPECT_NEAR(at(2, "end_spread"), std::log1p(0.5), 1e-12);
  EXPECT_NEAR(at(2, "spread"), std::log1p(3.0), 1e-12) << "the larger of the two";
  EXPECT_EQ(at(0, "spread"), 0.0) << "not known: nothing";
}

TEST(ReviewOfFlags, ListsTheFlaggedWordsNotEveryDoubtfulOne) {
  // The review's words to check are the flagged ones (what the flag's precision and recall
  // count), not every word below confidence 0.5 as before; in a corrections run a word
  // re-aligned around the correction with a poor fit is listed too.
  core::TimingChart chart;
  chart.words = {{"a", 0.0, 0.2}, {"b", 0.2, 0.4}, {"c", 0.4, 0.6}, {"d", 0.6, 0.8}};
  for (auto& w : chart.words) w.source = core::TimingSource::Acoustic;
  chart.words[0].flagged = true;
  chart.words[0].confidence = 0.9;
  chart.words[1].confidence = 0.3;  // doubtful, not flagged
  chart.words[2].confidence = 0.1;
  auto rows = buildReview(chart, nullptr);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].word, "a");
  EXPECT_EQ(rows[0].issue, ReviewIssue::LowConfidence);
  EXPECT_TRUE(rows[0].flagged);
  for (std::size_t i = 1; i < 4; ++i) EXPECT_EQ(rows[i].issue, ReviewIssue::None) << rows[i].word;
  EXPECT_THAT(formatReviewText(rows, "t", nullptr), HasSubstr("'a'  flagged, confidence 0.90: its start or end may be more than 50 ms off"));

  CorrectionPlan plan;
  plan.edits = {WordEdit::Aligned, WordEdit::Aligned, WordEdit::Realigned, WordEdit::Realigned};
  chart.words[3].confidence = 0.3;  // re-aligned, fits well enough
  rows = buildReview(chart, &plan);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].word, "c") << "lowest confidence first";
  EXPECT_THAT(rows[0].note, HasSubstr("re-aligned around a correction"));
  EXPECT_EQ(rows[1].word, "a");
  EXPECT_EQ(rows[2].issue, ReviewIssue::None);
  EXPECT_EQ(rows[3].issue, ReviewIssue::None);
}

}  // namespace
}  // namespace speaku2::pipeline
