// ARKit 52 blendshape weights per frame (CSV, JSON) from the viseme keys through the data file's
// blends: weight[s] = clamp(sum_t valueAt_t(frame) * blend[group(t)][s], 0, 1).
#include "speaku2/formats/arkit.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <vector>

#include "export_fixture.hpp"
#include "speaku2/core/error.hpp"

using ::testing::HasSubstr;

namespace speaku2::formats {
namespace {

size_t indexOf(const std::string& name) {
  const auto& n = arkitNames();
  return static_cast<size_t>(std::find(n.begin(), n.end(), name) - n.begin());
}

TEST(Arkit, FiftyTwoUniqueAppleNames) {
  const auto& names = arkitNames();
  EXPECT_EQ(names.size(), 52u);
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), 52u);
  EXPECT_EQ(names.front(), "eyeBlinkLeft");
  EXPECT_EQ(names.back(), "tongueOut");
}

TEST(Arkit, OneRowPerFrameWeightsInRangeMouthMoves) {
  const auto context = testing::ljContext();
  const auto frames = arkitWeights(context);
  ASSERT_EQ(frames.rows.size(), static_cast<size_t>(std::ceil(context.animation.lastFrame)) + 1);
  double maxJaw = 0.0, maxClose = 0.0;
  for (const auto& row : frames.rows) {
    ASSERT_EQ(row.size(), 52u);
    for (double w : row) {
      EXPECT_GE(w, 0.0);
      EXPECT_LE(w, 1.0);
    }
    maxJaw = std::max(maxJaw, row[indexOf("jawOpen")]);
    maxClose = std::max(maxClose, row[indexOf("mouthClose")] + row[indexOf("mouthPressLeft")]);
    EXPECT_EQ(row[indexOf("eyeBlinkLeft")], 0.0);  // visemes never move the eyes
  }
  EXPECT_GT(maxJaw, 0.2);    // "modern": AA opens the jaw
  EXPECT_GT(maxClose, 0.1);  // "being", "comparatively", "modern": closed lips
}

TEST(Arkit, WeightIsTheKeyTimesTheGroupsBlend) {
  auto context = testing::ljContext();
  // One track only: group AA at 0.5 on frame 2.
  core::Track aa;
  for (const auto& t : context.animation.tracks) {
    if (t.group == "AA") aa = t;
  }
  ASSERT_FALSE(aa.target.empty());
  aa.keys = {{0, 0.0}, {2, 0.5}, {4, 0.0}};
  context.animation.tracks = {aa};
  context.animation.firstFrame = 0;
  context.animation.lastFrame = 4;
  const auto frames = arkitWeights(context);
  ASSERT_EQ(frames.rows.size(), 5u);
  const double jaw = frames.rows[2][indexOf("jawOpen")];
  EXPECT_GT(jaw, 0.0);
  EXPECT_NEAR(frames.rows[1][indexOf("jawOpen")], jaw / 2, 1e-12);  // linear between keys
  EXPECT_EQ(frames.rows[0][indexOf("jawOpen")], 0.0);

  const auto csv = testing::lines(formatArkitCsv(context));
  ASSERT_EQ(csv.size(), 6u);
  EXPECT_EQ(csv[0].substr(0, 26), "eyeBlinkLeft,eyeLookDownLe");
  char expect[16];
  std::snprintf(expect, sizeof expect, "%.4f", jaw);
  size_t comma = 0;
  for (size_t i = 0; i < indexOf("jawOpen"); ++i) comma = csv[3].find(',', comma) + 1;
  EXPECT_EQ(csv[3].substr(comma, csv[3].find(',', comma) - comma), expect);

  const auto j = nlohmann::json::parse(formatArkitJson(context));
  EXPECT_EQ(j["fps"], 24);
  EXPECT_EQ(j["names"].size(), 52u);
  ASSERT_EQ(j["frames"].size(), 5u);
  EXPECT_EQ(j["frames"][2]["frame"], 2);
  EXPECT_NEAR(j["frames"][2]["time"].get<double>(), 2.0 / 24.0, 1e-6);
  EXPECT_NEAR(j["frames"][2]["weights"][indexOf("jawOpen")].get<double>(), jaw, 1e-4);
}

TEST(Arkit, CsvAndJsonCarryTheSameFourDecimals) {
  // At 60 fps some weights fall on a half of the 4th decimal (0.05625), where printf's rounding
  // of the CSV and the JSON's differed.
  auto context = testing::ljContext();
  context.fps = 60.0;
  context.animation = core::Animation{};
  core::Track aa;
  for (const auto& t : testing::ljContext().animation.tracks) {
    if (t.group == "AA") aa = t;
  }
  ASSERT_FALSE(aa.target.empty());
  context.animation.fps = 60.0;
  context.animation.tracks = {aa};
  context.animation.tracks[0].keys.clear();
  for (int f = 0; f <= 40; ++f) context.animation.tracks[0].keys.push_back({double(f), f * 0.0225 / 8});
  context.animation.lastFrame = 40;
  const auto csv = testing::lines(formatArkitCsv(context));
  const auto j = nlohmann::json::parse(formatArkitJson(context));
  ASSERT_EQ(csv.size(), j["frames"].size() + 1);
  for (size_t f = 0; f < j["frames"].size(); ++f) {
    std::vector<double> cells;
    std::stringstream row(csv[f + 1]);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(std::stod(cell));
    const auto& weights = j["frames"][f]["weights"];
    ASSERT_EQ(cells.size(), weights.size());
    for (size_t s = 0; s < cells.size(); ++s) {
      EXPECT_EQ(cells[s], weights[s].get<double>()) << "frame " << f << " " << arkitNames()[s];
    }
  }
}

TEST(Arkit, TenGroupSchemaWorksThroughThePhonemeTable) {
  const auto frames = arkitWeights(testing::ljContext("ten"));
  double maxJaw = 0.0;
  for (const auto& row : frames.rows) maxJaw = std::max(maxJaw, row[indexOf("jawOpen")]);
  EXPECT_GT(maxJaw, 0.2);
}

TEST(Arkit, ATrackOutsideTheSchemaIsNamed) {
  auto context = testing::ljContext();
  context.animation.tracks.front().group = "nope";
  context.animation.tracks.front().target = "nope_target";
  try {
    arkitWeights(context);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("nope_target"));
  }
}

}  // namespace
}  // namespace speaku2::formats
