// Choosing the spoken reading (readings.hpp) on real synthetic speech whose words are not the
// script's first readings: flite saying "In two thousand twenty four, Doctor Smith left." for
// the script "In 2024, Dr. Smith left.", and "Smith lives on Elm Drive, at half past three."
// for "Smith lives on Elm Dr., at 3:30.", and "We met on July the fourth, and left on the ninth of
// May." for "We met on July 4, and left on 9 May.", and festival saying "Call Smith ampersand
// Jones at noon." for "Call Smith & Jones at noon.", and "In Rocky two, he got an I V." for "In
// Rocky II, he got an IV.", and "Call nine one one from room one oh one." for "Call 911 from room
// 101.", and "It weighs three point five kilos." for "It weighs 3.5 kg." (test_audio/README.md). Needs Debian's
// pocketsphinx-en-us (skipped without it).
#include "speaku2/align/readings.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "align_fixture.hpp"
#include "speaku2/align/acoustic_aligner.hpp"
#include "speaku2/core/text.hpp"

namespace speaku2::align {
namespace {
using namespace testing;

struct ReadingsCase {
  const char* stem;
  std::vector<std::pair<std::size_t, std::size_t>> expected;  // word index, reading
  const char* spoken;  // the words of the chosen readings
};

void PrintTo(const ReadingsCase& c, std::ostream* os) { *os << c.stem; }

class ChooseReadings : public ::testing::TestWithParam<ReadingsCase> {};

double meanConfidence(const core::TimingChart& chart) {
  double sum = 0.0;
  for (const auto& w : chart.words) sum += w.confidence;
  return sum / double(chart.words.size());
}

TEST_P(ChooseReadings, HearsTheReadingSaidAndTheSameEveryTime) {
  if (!AcousticAligner::modelInstalled()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  const auto& c = GetParam();
  Prepared p = prepare(c.stem);
  const AcousticAligner aligner;
  const auto first = aligner.align(p.input);
  const auto pronounce = [](const std::string& w) { return phonemizer().pronounce(w); };
  const auto choices = chooseReadings(p.signal, p.input.words, first, pronounce);
  std::vector<std::pair<std::size_t, std::size_t>> got;
  for (const auto& ch : choices) got.emplace_back(ch.wordIndex, ch.reading);
  EXPECT_EQ(got, c.expected);
  const auto again = chooseReadings(p.signal, p.input.words, first, pronounce);
  ASSERT_EQ(again.size(), choices.size());
  for (std::size_t i = 0; i < again.size(); ++i) EXPECT_EQ(again[i].reading, choices[i].reading);

  // Aligned with what was said, the words fit the speech better than the first readings did.
  AlignInput spoken = p.input;
  spoken.words = core::withReadings(p.input.words, got);
  spoken.pronunciations.clear();
  std::vector<std::string> texts;
  for (const auto& w : spoken.words) {
    spoken.pronunciations.push_back(pronounce(w.text));
    texts.push_back(w.text);
  }
  EXPECT_EQ(core::joined(texts, " "), c.spoken);
  const auto chart = aligner.align(spoken);
  expectInvariants(chart, spoken.words.size(), 0.0, p.signal.durationSec());
  EXPECT_GT(meanConfidence(chart), meanConfidence(first));
}

INSTANTIATE_TEST_SUITE_P(
    Takes, ChooseReadings,
    ::testing::Values(ReadingsCase{"flite_2024_doctor", {{1, 1}, {4, 0}}, "In two thousand twenty four doctor Smith left"},
                      ReadingsCase{"flite_elm_drive", {{4, 1}, {6, 1}}, "Smith lives on Elm drive at half past three"},
                      // "July 4" said "July the fourth" (its second reading), "9 May" "the ninth of
                      // May" (its first: lang/en/dates.tsv).
                      ReadingsCase{"flite_july_fourth", {{4, 1}, {8, 0}},
                                   "We met on July the fourth and left on the ninth of May"},
                      // festival saying "ampersand" for the script's "&" (its second reading).
                      ReadingsCase{"festival_ampersand", {{2, 1}}, "Call Smith ampersand Jones at noon"},
                      // "Rocky II" said "Rocky two" (not "the second", the reading after a name),
                      // "an IV" said "an I V" (lang/en/roman.tsv).
                      ReadingsCase{"festival_roman", {{2, 1}, {7, 1}}, "In Rocky two he got an I V"},
                      // "911" and "101" said digit by digit.
                      ReadingsCase{"festival_digits", {{1, 2}, {6, 2}}, "Call nine one one from room one oh one"},
                      // "kg" after a number said "kilos" (lang/en/units.tsv).
                      ReadingsCase{"festival_kilos", {{5, 1}}, "It weighs three point five kilos"}));

TEST(ChooseReadings, RefusesAChartOfOtherWords) {
  Prepared p = prepare("flite_2024_doctor");
  core::TimingChart chart;
  chart.words.resize(2);
  try {
    chooseReadings(p.signal, p.input.words, chart, [](const std::string& w) { return phonemizer().pronounce(w); });
    ADD_FAILURE() << "no InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "readings: a chart of 2 words for 7 script words");
  }
}

}  // namespace
}  // namespace speaku2::align
