// TextGrid (read back with the project's Praat-tested reader; the Praat client test opens it in
// Praat itself) and the Audacity label track.
#include "speaku2/formats/text_formats.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "export_fixture.hpp"
#include "speaku2/formats/phones.hpp"
#include "speaku2/formats/textgrid_reader.hpp"

using ::testing::HasSubstr;

namespace speaku2::formats {
namespace {

TEST(TextGridWriter, WordAndPhoneTiersTileTheRecording) {
  const auto context = testing::ljContext();
  const std::string text = formatTextGrid(context);
  EXPECT_EQ(text.rfind("File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n", 0), 0u);
  const TextGrid grid = parseTextGrid(text, "written");
  EXPECT_DOUBLE_EQ(grid.xmaxSec, 1.89955);
  ASSERT_EQ(grid.tiers.size(), 2u);
  EXPECT_EQ(grid.tiers[0].name, "words");
  EXPECT_EQ(grid.tiers[1].name, "phones");
  for (const auto& tier : grid.tiers) {
    EXPECT_DOUBLE_EQ(tier.items.front().xminSec, 0.0);
    EXPECT_DOUBLE_EQ(tier.items.back().xmaxSec, grid.xmaxSec);
    for (size_t i = 1; i < tier.items.size(); ++i) {
      EXPECT_DOUBLE_EQ(tier.items[i].xminSec, tier.items[i - 1].xmaxSec);
    }
  }
  // Words: in 0-0.14, being, comparatively, modern 1.27-1.84, then an empty interval.
  const auto& w = grid.tiers[0].items;
  ASSERT_EQ(w.size(), 5u);
  EXPECT_EQ(w[0].text, "in");
  EXPECT_EQ(w[3].text, "modern");
  EXPECT_DOUBLE_EQ(w[3].xminSec, 1.27);
  EXPECT_DOUBLE_EQ(w[3].xmaxSec, 1.84);
  EXPECT_EQ(w[4].text, "");
  // The chart read back from the TextGrid is the chart written.
  const auto chart = textGridToChart(grid, "written");
  ASSERT_EQ(chart.words.size(), context.chart.words.size());
  for (size_t i = 0; i < chart.words.size(); ++i) {
    EXPECT_EQ(chart.words[i].text, context.chart.words[i].text);
    EXPECT_DOUBLE_EQ(chart.words[i].startSec, context.chart.words[i].startSec);
    EXPECT_DOUBLE_EQ(chart.words[i].endSec, context.chart.words[i].endSec);
  }
  EXPECT_EQ(chart.phones.size(), 23u);  // the labels' 24 rows minus the final sil
}

TEST(TextGridWriter, OverlapsAreClippedAndQuotesDoubled) {
  ExportContext c;
  c.chart.words = {{.text = "say", .startSec = 0.1, .endSec = 0.5},
                   {.text = "\"hi\"", .startSec = 0.4, .endSec = 0.9}};
  c.audioSec = 1.0;
  const std::string text = formatTextGrid(c);
  EXPECT_THAT(text, HasSubstr("text = \"\"\"hi\"\"\""));
  const auto grid = parseTextGrid(text, "written");
  ASSERT_EQ(grid.tiers.size(), 1u);  // no phones, no pronunciations: words only
  const auto& items = grid.tiers[0].items;
  ASSERT_EQ(items.size(), 4u);
  EXPECT_DOUBLE_EQ(items[2].xminSec, 0.5);
  EXPECT_EQ(items[2].text, "\"hi\"");
}

TEST(AudacityLabels, StartEndWordWithSixDecimals) {
  const auto rows = testing::lines(formatAudacityLabels(testing::ljContext().chart));
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0], "0.000000\t0.140000\tin");
  EXPECT_EQ(rows[3], "1.270000\t1.840000\tmodern");
}

TEST(FormatSeconds, ShortestDecimal) {
  EXPECT_EQ(formatSeconds(0.5), "0.5");
  EXPECT_EQ(formatSeconds(12.0), "12");
  EXPECT_EQ(formatSeconds(1.0 / 24.0), "0.041667");
  EXPECT_EQ(formatSeconds(-0.0), "0");
}

TEST(PhonesExport, WordsTheAlignerGaveNoPhonesGetTheirPronunciationSpread) {
  // A corrections run spreads words the aligner could not place between locks by phoneme
  // count, with no phones: phones.tsv, the TextGrid and the mouth cues showed rest where the
  // keys animate them.
  auto context = testing::ljContext();
  std::vector<core::TimedPhone> kept;
  for (const auto& p : context.chart.phones) {
    if (p.startSec < 0.14 || p.startSec >= 0.40) kept.push_back(p);  // "being" has none
  }
  context.chart.phones = kept;
  const auto phones = exportPhones(context);
  std::vector<std::string> being;
  for (const auto& p : phones) {
    if (p.startSec >= 0.14 && p.endSec <= 0.40) being.push_back(p.phone);
  }
  EXPECT_EQ(being, (std::vector<std::string>{"B", "IY", "IH", "NG"}));
  EXPECT_EQ(phones.size(), kept.size() + 4);
  for (std::size_t i = 1; i < phones.size(); ++i) EXPECT_LE(phones[i - 1].startSec, phones[i].startSec);
  // The phones file is the same list.
  const std::string tsv = selectFormats("phones").front()->writer(context);
  EXPECT_THAT(tsv, HasSubstr("0.140\t0.205\tB\n")) << tsv;
  // In the TextGrid the spread phones tile their word: no interval of zero width between two
  // that touch up to floating-point rounding (4.114286 to 4.114286 in a corrections run).
  context.chart.words[1].startSec = 0.1400000001;
  const TextGrid grid = parseTextGrid(formatTextGrid(context), "written");
  for (const auto& tier : grid.tiers) {
    for (const auto& item : tier.items) EXPECT_GT(item.xmaxSec, item.xminSec) << tier.name << " at " << item.xminSec;
  }
  // Words that have phones keep exactly the aligner's.
  context.chart.phones = testing::readPhonesTsv(testing::kTestAudio + "LJ001-0002.phones.tsv");
  EXPECT_EQ(exportPhones(context).size(), context.chart.phones.size());
}

}  // namespace
}  // namespace speaku2::formats
