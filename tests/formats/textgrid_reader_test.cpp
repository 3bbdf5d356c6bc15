// TextGrid reader: files written by Debian's Praat 6 (tests/formats/data/praat_*.TextGrid, made
// by praat_textgrids.praat: `praat --run praat_textgrids.praat`) in the long and short text
// formats and in UTF-16, plus malformed files whose errors must name the line.
#include "speaku2/formats/textgrid_reader.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"

using ::testing::HasSubstr;

namespace speaku2::formats {
namespace {

const std::string kDataDir = std::string(SPEAKU2_SOURCE_DIR) + "/tests/formats/data/";

class PraatFileTest : public ::testing::TestWithParam<const char*> {};

TEST_P(PraatFileTest, ReadsBothTiersExactly) {
  const std::string path = kDataDir + GetParam();
  const std::string bytes = core::readTextFile(path);
  EXPECT_TRUE(looksLikeTextGrid(bytes));
  const TextGrid grid = parseTextGrid(bytes, path);
  EXPECT_DOUBLE_EQ(grid.xminSec, 0.0);
  EXPECT_DOUBLE_EQ(grid.xmaxSec, 2.5);
  ASSERT_EQ(grid.tiers.size(), 2u);
  EXPECT_EQ(grid.tiers[0].name, "words");
  EXPECT_EQ(grid.tiers[1].name, "phones");
  ASSERT_EQ(grid.tiers[0].items.size(), 5u);
  EXPECT_DOUBLE_EQ(grid.tiers[0].items[2].xminSec, 0.72);
  EXPECT_DOUBLE_EQ(grid.tiers[0].items[2].xmaxSec, 1.105);
  EXPECT_EQ(grid.tiers[0].items[3].text, "say \"hi\"");  // Praat's "" escape

  const core::TimingChart chart = textGridToChart(grid, path);
  ASSERT_EQ(chart.words.size(), 3u);  // the two empty intervals are silence
  EXPECT_EQ(chart.words[0].text, "hello");
  EXPECT_DOUBLE_EQ(chart.words[0].startSec, 0.31);
  EXPECT_DOUBLE_EQ(chart.words[0].endSec, 0.72);
  EXPECT_DOUBLE_EQ(chart.words[2].startSec, 1.105);
  EXPECT_DOUBLE_EQ(chart.words[2].endSec, 1.9);
  EXPECT_EQ(chart.words[0].source, core::TimingSource::Manual);
  ASSERT_EQ(chart.phones.size(), 3u);
  EXPECT_EQ(chart.phones[0].phone, "HH");
  EXPECT_EQ(chart.phones[0].wordIndex, 0);
  EXPECT_DOUBLE_EQ(chart.phones[2].startSec, 0.55);
  EXPECT_EQ(chart.phones[2].wordIndex, 2);  // "L" 0.55-2.5: midpoint 1.525 s is in "say hi"
}

INSTANTIATE_TEST_SUITE_P(LongAndShort, PraatFileTest,
                         ::testing::Values("praat_long.TextGrid", "praat_short.TextGrid"));

TEST(TextGridReader, Utf16FromPraatIsDecoded) {
  const TextGrid grid = readTextGrid(kDataDir + "praat_utf16.TextGrid");
  ASSERT_EQ(grid.tiers.size(), 2u);
  EXPECT_EQ(grid.tiers[0].items[2].text, "caf\xC3\xA9");
  EXPECT_DOUBLE_EQ(grid.tiers[0].items[2].xmaxSec, 1.105);
}

TEST(TextGridReader, PointTierAndWordTierChoice) {
  const std::string text =
      "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\n0\n1\n<exists>\n2\n"
      "\"TextTier\"\n\"marks\"\n0\n1\n1\n0.5\n\"beep\"\n"
      "\"IntervalTier\"\n\"Sentence\"\n0\n1\n1\n0\n1\n\"hi\"\n";
  const TextGrid grid = parseTextGrid(text, "points.TextGrid");
  ASSERT_EQ(grid.tiers.size(), 2u);
  EXPECT_FALSE(grid.tiers[0].isIntervalTier);
  EXPECT_DOUBLE_EQ(grid.tiers[0].items[0].xminSec, 0.5);
  EXPECT_EQ(findWordTier(grid, "points.TextGrid"), 1u);  // first interval tier
}

struct BadCase {
  const char* name;
  const char* text;
  const char* message;  // expected substring
};

class TextGridErrorTest : public ::testing::TestWithParam<BadCase> {};

TEST_P(TextGridErrorTest, NamesFileLineAndProblem) {
  try {
    parseTextGrid(GetParam().text, "bad.TextGrid");
    FAIL() << "no error for " << GetParam().name;
  } catch (const InputError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr(GetParam().message)) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Malformed, TextGridErrorTest,
    ::testing::Values(
        BadCase{"NotPraat", "hello world\n", "line 1: not a Praat text file"},
        BadCase{"WrongClass", "File type = \"ooTextFile\"\nObject class = \"Pitch 1\"\n",
                "line 2: object class is \"Pitch 1\", expected \"TextGrid\""},
        BadCase{"Truncated",
                "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n0\n2\n<exists>\n1\n"
                "\"IntervalTier\"\n\"words\"\n0\n2\n2\n0\n1\n\"a\"\n",
                "line 14: file ends where an interval's xmin was expected (truncated?)"},
        BadCase{"EndBeforeStart",
                "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n0\n2\n<exists>\n1\n"
                "\"IntervalTier\"\n\"words\"\n0\n2\n1\n1.5\n1.2\n\"a\"\n",
                "line 12: tier \"words\" interval 1 (\"a\") ends at 1.200000 s, before its start"},
        BadCase{"Overlap",
                "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n0\n2\n<exists>\n1\n"
                "\"IntervalTier\"\n\"words\"\n0\n2\n2\n0\n1\n\"a\"\n0.5\n2\n\"b\"\n",
                "line 15: tier \"words\" interval 2 (\"b\") starts at 0.500000 s, before the previous"},
        BadCase{"TextWhereNumberExpected",
                "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\"zero\"\n",
                "line 3: expected xmin (a number), found \"zero\""},
        BadCase{"UnclosedString",
                "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n0\n1\n<exists>\n1\n\"Inter",
                "line 7: string is never closed"}),
    [](const ::testing::TestParamInfo<BadCase>& p) { return std::string(p.param.name); });

/// praat_long.TextGrid with its line `lineNo` (1-based) replaced by `text`.
std::string praatLongWithLine(std::size_t lineNo, const std::string& text) {
  const std::string bytes = core::readTextFile(kDataDir + "praat_long.TextGrid");
  std::string out;
  std::size_t at = 0;
  for (std::size_t n = 1; at < bytes.size(); ++n) {
    const std::size_t end = std::min(bytes.find('\n', at), bytes.size());
    out += (n == lineNo ? text : bytes.substr(at, end - at)) + "\n";
    at = end + 1;
  }
  return out;
}

struct EditCase {
  const char* name;
  std::size_t line;
  std::string text;
  std::string message;
};

class TextGridEditTest : public ::testing::TestWithParam<EditCase> {};

// A value Praat cannot have, or a quote not doubled, is reported on its own line, not where
// the values or quotes that follow stop making sense (line 22 for a nan on 20; line 588 for a
// quote on 22 in a long file).
TEST_P(TextGridEditTest, NamesTheEditedLine) {
  try {
    parseTextGrid(praatLongWithLine(GetParam().line, GetParam().text), "bad.TextGrid");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr(GetParam().message)) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    PraatLong, TextGridEditTest,
    ::testing::Values(
        EditCase{"NanTime", 20, "            xmin = nan ", "bad.TextGrid: line 20: xmin = nan: expected a number"},
        EditCase{"UndefinedTime", 21, "            xmax = --undefined-- ", "line 21: xmax = undefined"},
        EditCase{"UndoubledQuote", 30, "            text = \"say \"hi\"\" ",
                 "line 30: text after the closing quote of \"say \": a '\"' inside a label must be written twice"}),
    [](const ::testing::TestParamInfo<EditCase>& p) { return std::string(p.param.name); });

TEST(TextGridReader, AHugeItemCountInASmallFileIsAnErrorNotAnAllocation) {
  // Found by fuzz_textgrid in its first hour: "49999999" intervals in a 126-byte file made the
  // reader reserve 2.4 GB before reading one (libFuzzer's malloc limit reported it; the input is
  // tests/fuzz/corpus/textgrid/regression-huge-interval-count, which the test command's fuzz
  // run replays). The file runs out of values long before, and says so.
  const std::string path = std::string(SPEAKU2_SOURCE_DIR) + "/tests/fuzz/corpus/textgrid/regression-huge-interval-count";
  const std::string bytes = core::readTextFile(path);
  try {
    parseTextGrid(bytes, "huge.TextGrid");
    FAIL() << "parsed";
  } catch (const InputError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("huge.TextGrid: line ")) << e.what();
  }
}

TEST(TextGridReader, NoIntervalTierIsAnError) {
  TextGrid grid;
  grid.tiers.push_back({"marks", false, 0, 1, {}});
  try {
    findWordTier(grid, "x.TextGrid");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("no interval tier with words (tiers: \"marks\")"))
        << e.what();
  }
}

}  // namespace
}  // namespace speaku2::formats
