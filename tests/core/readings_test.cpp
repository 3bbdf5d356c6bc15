// Spoken readings (docs/g2p.md, Spoken variants): every common reading of numbers, years,
// times, ordinals, currencies and abbreviations, the first as before; withReadings() putting a
// chosen one in place; useChartVariants() keying the dictionary variant the chart's phones show.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "../../core/src/roman_numerals.hpp"
#include "speaku2/core/chart_pronunciation.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/number_readers.hpp"
#include "speaku2/core/numbers.hpp"
#include "speaku2/core/phonemizer.hpp"
#include "speaku2/core/script.hpp"
#include "speaku2/core/text.hpp"

namespace speaku2::core {
namespace {

/// The readings, each space-joined, separated by " | ".
std::string readingsText(const std::vector<std::vector<std::string>>& readings) {
  std::vector<std::string> out;
  for (const auto& r : readings) out.push_back(joined(r, " "));
  return joined(out, " | ");
}

struct ReadingCase {
  const char* token;
  const char* expected;  // readingsText()
};

void PrintTo(const ReadingCase& c, std::ostream* os) { *os << c.token; }

class NumberReadings : public ::testing::TestWithParam<ReadingCase> {};

TEST_P(NumberReadings, FirstAsBeforeThenTheCommonOthers) {
  const auto& c = GetParam();
  const auto readings = numberTokenReadings(c.token);
  EXPECT_EQ(readingsText(readings), c.expected);
  ASSERT_FALSE(readings.empty());
  EXPECT_EQ(readings.front(), *numberTokenWords(c.token)) << "the first reading is numberTokenWords'";
}

INSTANTIATE_TEST_SUITE_P(
    Tokens, NumberReadings,
    ::testing::Values(
        ReadingCase{"2024", "twenty twenty four | two thousand twenty four | two thousand and twenty four"},
        ReadingCase{"2005", "two thousand five | two thousand and five | twenty oh five"},
        ReadingCase{"1999",
                    "nineteen ninety nine | one thousand nine hundred ninety nine | one thousand nine hundred and "
                    "ninety nine"},
        ReadingCase{"150", "one hundred fifty | one hundred and fifty | one five oh"},
        ReadingCase{"911", "nine hundred eleven | nine hundred and eleven | nine one one"},
        ReadingCase{"5551234", "five five five one two three four | five million five hundred fifty one thousand two "
                               "hundred thirty four | five million five hundred fifty one thousand two hundred and "
                               "thirty four"},
        ReadingCase{"90210", "ninety thousand two hundred ten | ninety thousand two hundred and ten | nine oh two one oh"},
        ReadingCase{"1,250", "one thousand two hundred fifty | one thousand two hundred and fifty"},
        ReadingCase{"42", "forty two"},
        ReadingCase{"300", "three hundred"},
        ReadingCase{"101st", "one hundred first | one hundred and first"},
        ReadingCase{"3rd", "third"},
        ReadingCase{"007", "zero zero seven | oh oh seven"},
        ReadingCase{"15:30", "fifteen thirty | three thirty | half past three"},
        ReadingCase{"3:45", "three forty five | quarter to four"},
        ReadingCase{"9:15", "nine fifteen | quarter past nine"},
        ReadingCase{"4:00", "four o'clock | four"},
        ReadingCase{"16:00", "sixteen o'clock | four o'clock | four | sixteen hundred"},
        ReadingCase{"1990s", "nineteen nineties"},
        ReadingCase{"3.5", "three point five"},
        // Fractions: proper ones up to sixteenths as fractions, others as two numbers.
        ReadingCase{"1/2", "one half | a half | half | one over two"},
        ReadingCase{"3/4", "three quarters | three fourths | three over four"},
        ReadingCase{"2/3", "two thirds | two over three"},
        ReadingCase{"9/11", "nine elevenths | nine eleven | nine over eleven"},
        ReadingCase{"24/7", "twenty four seven | twenty four over seven"}));

TEST(NumberReadings, NoNumberHasNone) { EXPECT_TRUE(numberTokenReadings("abc").empty()); }

TEST(NumberReadings, ItalianHasOneReading) {
  EXPECT_EQ(readingsText(readNumberReadings("it", "2024")), "duemilaventiquattro");
  EXPECT_EQ(readingsText(readNumberReadings("en", "2024")).substr(0, 18), "twenty twenty four");
  EXPECT_THROW(readNumberReadings("xx", "1"), InvalidArgument);
}

/// The script's words, and each word's other readings in brackets.
std::string withOthers(const std::vector<ScriptWord>& words) {
  std::string out;
  for (const auto& w : words) {
    if (!out.empty()) out += ' ';
    out += w.text;
    if (!w.otherReadings.empty()) {
      out += " [" + std::to_string(w.readingLength) + ": " + readingsText(w.otherReadings) + "]";
    }
  }
  return out;
}

class ScriptReadings : public ::testing::TestWithParam<ReadingCase> {};

TEST_P(ScriptReadings, TheFirstWordOfATokenHoldsItsOtherReadings) {
  EXPECT_EQ(withOthers(tokenizeScript(GetParam().token)), GetParam().expected);
}

INSTANTIATE_TEST_SUITE_P(
    Scripts, ScriptReadings,
    ::testing::Values(
        ReadingCase{"Dr. Smith", "doctor [1: drive] Smith"},
        ReadingCase{"Main St.", "Main saint [1: street]"},
        ReadingCase{"Mr. Smith", "mister Smith"},
        ReadingCase{"In 2024", "In twenty [3: two thousand twenty four | two thousand and twenty four] twenty four"},
        ReadingCase{"$2.50", "two [5: two dollars fifty | two fifty] dollars and fifty cents"},
        ReadingCase{"$150", "one [4: one hundred and fifty dollars] hundred fifty dollars"},
        ReadingCase{"$5", "five dollars"},
        ReadingCase{"Tom & Jerry", "Tom and [1: ampersand] Jerry"},
        // Roman numerals (lang/en/roman.tsv): by the word before.
        ReadingCase{"Henry VIII", "Henry the [2: eight | eighth] eighth"},
        ReadingCase{"World War II", "World War two"},
        ReadingCase{"Chapter IV", "Chapter four [1: I V]"},
        ReadingCase{"an IV drip", "an four [1: I V | the fourth] drip"},
        ReadingCase{"Part I", "Part one [1: I]"},
        ReadingCase{"Super Bowl LVII", "Super Bowl fifty seven"},
        // Not numerals: the pronoun, after a lower-case counted word, a size, other letters.
        ReadingCase{"I think, act I said", "I think act I said"},
        ReadingCase{"size XL", "size XL"},
        ReadingCase{"IIII CD", "IIII CD"},
        ReadingCase{"Henry, VIII", "Henry eight [1: the eighth]"},
        // Units right after a number (lang/en/units.tsv), the singular after 1 and in a compound.
        ReadingCase{"3.5 kg", "three point five kilograms [1: kilos | kilo | kay gee | kilogram]"},
        ReadingCase{"1 mph", "one mile [3: miles per hour | em pee aitch] per hour"},
        ReadingCase{"a 5-kg bag", "a five kilogram [1: kilograms | kilos | kilo | kay gee] bag"},
        ReadingCase{"The Wizard of Oz, 5, oz", "The Wizard of Oz five oz"},
        // A leading decimal point; www.
        ReadingCase{"It's .5, wait...5", "It's point five wait five"},
        ReadingCase{"www", "double [6: dub dub dub | triple double you] you double you double you"},
        // A date with slashes is no fraction.
        ReadingCase{"1/2/3 or 3/4", "one two three or three [2: three fourths | three over four] quarters"},
        // A day next to a month name (lang/en/dates.tsv): an ordinal first.
        ReadingCase{"On July 4, 1776", "On July fourth [1: the fourth | four] seventeen [3: one thousand seven hundred "
                                       "seventy six | one thousand seven hundred and seventy six] seventy six"},
        ReadingCase{"4 July", "the [3: fourth | four] fourth of July"},
        ReadingCase{"Dec. 25th", "december twenty [2: the twenty fifth] fifth"},
        ReadingCase{"May 1st", "May first [1: the first]"},
        // Not dates: a pause between, the verb may, a hyphenated token, no day of a month.
        ReadingCase{"July, 4 cats", "July four cats"},
        ReadingCase{"4 may be", "four may be"},
        ReadingCase{"4-July", "four July"},
        ReadingCase{"July 32", "July thirty two"},
        ReadingCase{"1990-2005", "nineteen [6: nineteen ninety two thousand five | one thousand nine hundred ninety "
                                 "to two thousand and five | one thousand nine hundred ninety two thousand and five] "
                                 "ninety to two thousand five"},
        // A range or score "to" first; a phone number digit by digit.
        ReadingCase{"3-2, 555-1234", "three [3: three two] to two five five five one two three four"}));

TEST(RomanValue, ReadsCanonicalNumeralsOfIVXLOnly) {
  EXPECT_EQ(detail::romanValue("IV"), 4u);
  EXPECT_EQ(detail::romanValue("XIV"), 14u);
  EXPECT_EQ(detail::romanValue("XL"), 40u);
  EXPECT_EQ(detail::romanValue("LXXXIX"), 89u);
  EXPECT_EQ(detail::romanValue("I"), 1u);
  for (const char* no : {"", "IIII", "VX", "IL", "IIV", "XXXX", "iv", "XC", "MCM", "VV", "IVI", "IVX"}) {
    EXPECT_EQ(detail::romanValue(no), std::nullopt) << no;
  }
}

TEST(ScriptReadings, ItalianAbbreviationsAndNumbersKeepOneReading) {
  const auto words = tokenizeScript("Nel 2024 il dott. Rossi, il 4 luglio", "script", nullptr, "it");
  for (const auto& w : words) EXPECT_TRUE(w.otherReadings.empty()) << w.text;
}

TEST(WithReadings, PutsTheChosenReadingInPlaceKeepingTheToken) {
  const auto words = tokenizeScript("Then, in 2024? Dr. Smith left.");
  // Then | in twenty twenty four | doctor Smith left
  ASSERT_EQ(words[2].typed, "2024");
  ASSERT_EQ(words[5].typed, "Dr.");
  const auto spoken = withReadings(words, {{2, 2}, {5, 1}});
  std::vector<std::string> texts;
  for (const auto& w : spoken) texts.push_back(w.text);
  EXPECT_EQ(joined(texts, " "), "Then in two thousand and twenty four drive Smith left");
  EXPECT_EQ(spoken[2].typed, "2024");
  EXPECT_EQ(spoken[2].tokenIndex, words[2].tokenIndex);
  EXPECT_TRUE(spoken[1].pauseBefore);
  EXPECT_FALSE(spoken[3].pauseBefore);
  EXPECT_FALSE(spoken[5].questionEnd);
  EXPECT_TRUE(spoken[6].questionEnd) << "the '?' goes to the reading's last word";
  EXPECT_TRUE(spoken[7].pauseBefore) << "the pause after the question mark stays";
  EXPECT_EQ(spoken[7].text, "drive");
  EXPECT_TRUE(spoken[2].otherReadings.empty());
  EXPECT_EQ(withReadings(words, {{2, 0}}).size(), words.size()) << "reading 0 keeps the first";
}

TEST(WithReadings, RefusesAReadingTheWordDoesNotHave) {
  const auto words = tokenizeScript("Dr. Smith");
  try {
    withReadings(words, {{0, 2}});
    ADD_FAILURE() << "no InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "script: word 1 has no reading 2");
  }
  EXPECT_THROW(withReadings(words, {{1, 1}}), InvalidArgument);
}

TEST(ReadingsIn, TheReadingACorrectedChartsWordsSay) {
  const auto words = tokenizeScript("In 2024, Dr. Smith left.");
  using Choices = std::vector<std::pair<std::size_t, std::size_t>>;
  EXPECT_EQ(readingsIn(words, {"In", "two", "thousand", "and", "twenty", "four", "doctor", "Smith", "left"}),
            (Choices{{1, 2}, {4, 0}}));
  EXPECT_EQ(readingsIn(words, {"in", "twenty", "twenty", "four", "DRIVE", "smith", "left"}), (Choices{{1, 0}, {4, 1}}));
  EXPECT_EQ(readingsIn(words, {"something", "else"}), (Choices{{1, 0}, {4, 0}})) << "none: the first";
}

TEST(UseChartVariants, KeysTheVariantTheChartPhonesSpell) {
  Phonemizer phonemizer;
  TimingChart chart;
  chart.words = {{"she", 0.0, 0.2}, {"knew", 0.2, 0.5}};
  chart.phones = {{"SH", 0.0, 0.1, 0}, {"IY", 0.1, 0.2, 0}, {"UW", 0.4, 0.5, 1}, {"N", 0.2, 0.3, 1},
                  {"Y", 0.3, 0.4, 1}};
  const auto prons = pronounceChart(chart, phonemizer);
  ASSERT_EQ(formatSlots(phonemizer.pronounce("knew").slots, SymbolSet::Arpabet), "N UW")
      << "CMUdict's first pronunciation of knew";
  EXPECT_EQ(formatSlots(prons[1].slots, SymbolSet::Arpabet), "N Y UW");
  auto spelled = prons;
  chart.phones = {{"N", 0.2, 0.3, 1}, {"UW", 0.3, 0.5, 1}};
  useChartVariants(chart, spelled);
  EXPECT_EQ(formatSlots(spelled[1].slots, SymbolSet::Arpabet), "N UW");
  chart.phones = {{"M", 0.2, 0.5, 1}};
  useChartVariants(chart, spelled);
  EXPECT_EQ(formatSlots(spelled[1].slots, SymbolSet::Arpabet), "N UW") << "phones of no variant: kept";
}

}  // namespace
}  // namespace speaku2::core
