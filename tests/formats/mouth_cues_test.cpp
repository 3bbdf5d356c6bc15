// Rhubarb-compatible cues (JSON, TSV) and the Moho/Papagayo switch file, from the forced-aligned
// phones of LJ001-0002 ("in being comparatively modern."). Expected shapes follow Rhubarb's
// documented mouth chart: A closed (M B P), B slightly open (most consonants, EE), C open (EH,
// AH), D wide (AA), E rounded (ER, AO), F puckered (UW, OW, W), G F/V, H L, X idle.
#include "speaku2/formats/mouth_cues.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>

#include "export_fixture.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/timing.hpp"

namespace speaku2::formats {
namespace {

// Shape of the cue that covers `sec`.
std::string shapeAt(const std::vector<MouthCue>& cues, double sec) {
  for (const auto& c : cues) {
    if (sec >= c.startSec && sec < c.endSec) return c.shape;
  }
  return "?";
}

TEST(MouthCues, TileTheRecordingInOrderWithChartShapes) {
  const auto cues = mouthCues(testing::ljContext());
  ASSERT_FALSE(cues.empty());
  EXPECT_DOUBLE_EQ(cues.front().startSec, 0.0);
  EXPECT_NEAR(cues.back().endSec, 1.90, 1e-9);  // 1.89955 s rounded to Rhubarb's 10 ms
  for (size_t i = 1; i < cues.size(); ++i) {
    EXPECT_DOUBLE_EQ(cues[i].startSec, cues[i - 1].endSec) << i;
    EXPECT_NE(cues[i].shape, cues[i - 1].shape) << "neighbours with one shape are merged";
  }
  for (const auto& c : cues) EXPECT_THAT(c.shape, ::testing::MatchesRegex("[A-HX]"));
  // Phones of the labels (seconds): B 0.14-0.19, M 0.51-0.59, P 0.59-0.69, V 1.05-1.11,
  // L 1.11-1.22, M 1.27-1.40, AA 1.40-1.56, sil 1.84-1.90.
  EXPECT_EQ(shapeAt(cues, 0.165), "A");
  EXPECT_EQ(shapeAt(cues, 0.55), "A");
  EXPECT_EQ(shapeAt(cues, 0.64), "A");
  EXPECT_EQ(shapeAt(cues, 1.08), "G");
  EXPECT_EQ(shapeAt(cues, 1.16), "H");
  EXPECT_EQ(shapeAt(cues, 1.33), "A");
  EXPECT_EQ(shapeAt(cues, 1.48), "D");
  EXPECT_EQ(shapeAt(cues, 1.87), "X");
}

TEST(MouthCues, WithoutAlignedPhonesTheyComeFromPronunciations) {
  const auto cues = mouthCues(testing::ljContext("sixteen", /*withPhones=*/false));
  ASSERT_GT(cues.size(), 5u);
  EXPECT_EQ(cues.back().shape, "X");  // the tail after "modern" is silence
  auto context = testing::ljContext("sixteen", false);
  context.pronunciations.clear();
  EXPECT_THAT([&] { (void)mouthCues(context); },
              ::testing::ThrowsMessage<InvalidArgument>(::testing::HasSubstr("mouth cues need phones")));
}

TEST(RhubarbJson, HasRhubarbsLayoutAndTheCues) {
  const auto context = testing::ljContext();
  const auto cues = mouthCues(context);
  const auto j = nlohmann::json::parse(formatRhubarbJson(context));
  EXPECT_EQ(j["metadata"]["soundFile"], context.audioPath.string());
  EXPECT_DOUBLE_EQ(j["metadata"]["duration"].get<double>(), 1.90);
  ASSERT_EQ(j["mouthCues"].size(), cues.size());
  for (size_t i = 0; i < cues.size(); ++i) {
    EXPECT_NEAR(j["mouthCues"][i]["start"].get<double>(), cues[i].startSec, 1e-9);
    EXPECT_NEAR(j["mouthCues"][i]["end"].get<double>(), cues[i].endSec, 1e-9);
    EXPECT_EQ(j["mouthCues"][i]["value"], cues[i].shape);
  }
  // Rhubarb writes centiseconds with two decimals: "start": 0.00
  EXPECT_THAT(formatRhubarbJson(context), ::testing::HasSubstr("{ \"start\": 0.00, \"end\": "));
}

TEST(RhubarbTsv, OneLinePerCueThenTheEndAsX) {
  const auto context = testing::ljContext();
  const auto cues = mouthCues(context);
  const auto rows = testing::lines(formatRhubarbTsv(context));
  ASSERT_EQ(rows.size(), cues.size() + 1);
  EXPECT_EQ(rows.front(), "0.00\t" + cues.front().shape);
  EXPECT_EQ(rows.back(), "1.90\tX");
  for (const auto& r : rows) EXPECT_THAT(r, ::testing::MatchesRegex("[0-9]+\\.[0-9][0-9]\t[A-HX]"));
}

TEST(MohoDat, PapagayoSwitchFileWithOneBasedFrames) {
  const auto context = testing::ljContext();
  const auto rows = testing::lines(formatMohoDat(context));
  ASSERT_GT(rows.size(), 3u);
  EXPECT_EQ(rows[0], "MohoSwitch1");
  const std::set<std::string> names = {"MBP", "etc", "E", "AI", "O", "U", "FV", "L", "rest"};
  int lastFrame = 0;
  std::string lastName;
  for (size_t i = 1; i < rows.size(); ++i) {
    std::istringstream in(rows[i]);
    int frame = 0;
    std::string name;
    ASSERT_TRUE(in >> frame >> name) << rows[i];
    EXPECT_TRUE(names.count(name)) << name;
    EXPECT_GT(frame, lastFrame) << rows[i];
    EXPECT_NE(name, lastName) << rows[i];
    lastFrame = frame;
    lastName = name;
  }
  EXPECT_EQ(rows[1].substr(0, 2), "1 ");  // the first cue at 0 s is Moho's frame 1
  // B of "being" at 0.14 s: frame round(0.14 * 24) + 1 = 4 switches to MBP.
  EXPECT_THAT(rows, ::testing::Contains("4 MBP"));
  EXPECT_EQ(rows.back().substr(rows.back().find(' ') + 1), "rest");
}

TEST(MohoDat, AShortClosureKeepsTheFrameItSoundsOn) {
  // A P from 0.05 to 0.08 s at 30 fps, then a vowel: both start on Moho frame 3 (0.0667 s),
  // which the P covers. The later cue used to win the frame, so the lips never closed; now MBP
  // shows on frame 3 and the vowel from frame 4.
  auto context = testing::ljContext();
  context.fps = 30.0;
  context.chart.words = {{"pa", 0.05, 0.40}};
  context.chart.phones = {{"P", 0.05, 0.08, 0}, {"AA", 0.08, 0.40, 0}};
  context.pronunciations.clear();
  context.audioSec = 0.6;
  const auto rows = testing::lines(formatMohoDat(context));
  EXPECT_THAT(rows, ::testing::Contains("3 MBP")) << ::testing::PrintToString(rows);
  EXPECT_THAT(rows, ::testing::Contains("4 AI")) << ::testing::PrintToString(rows);
}

TEST(MohoDat, SpeechToTheEndOfTheRecordingStillEndsInRest) {
  auto context = testing::ljContext();
  // The recording cut right after the last word: no silence after it.
  while (!context.chart.phones.empty() && context.chart.phones.back().phone == "sil") context.chart.phones.pop_back();
  context.audioSec = context.chart.phones.back().endSec;
  const auto cues = mouthCues(context);
  ASSERT_NE(cues.back().shape, "X");
  const auto rows = testing::lines(formatMohoDat(context));
  const int end = core::secondsToFrame(cues.back().endSec, context.fps) + 1;
  EXPECT_EQ(rows.back(), std::to_string(end) + " rest");
}

}  // namespace
}  // namespace speaku2::formats
