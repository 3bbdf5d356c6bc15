// Smooth keys in the core writers: the keys JSON carries each smooth key's slopes and the MEL
// script gives it fixed tangents. Each output is read back and evaluated with its format's own
// documented maths (smooth_curves.hpp), which must draw the engine's curve (Track::valueAt).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "core/smooth_curves.hpp"
#include "speaku2/core/keyframe.hpp"
#include "speaku2/core/keys_output.hpp"

namespace speaku2::core {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

TEST(KeySlopes, OwnSlopesOnHermiteSegmentsAndStraightOnesOnLinearSegments) {
  const Animation a = testing::handMadeSmoothAnimation();
  const Track& mixed = a.tracks[1];  // linear 8, smooth 11, smooth 13, linear 16, smooth 19
  EXPECT_DOUBLE_EQ(keySlopes(mixed, 0).in, 0.0);           // linear, no neighbour
  EXPECT_DOUBLE_EQ(keySlopes(mixed, 0).out, 0.5 / 3);      // straight to (11, 0.5)
  EXPECT_DOUBLE_EQ(keySlopes(mixed, 1).in, 0.5 / 3);       // linear segment 8-11
  EXPECT_DOUBLE_EQ(keySlopes(mixed, 1).out, 0.05);         // Hermite segment 11-13
  EXPECT_DOUBLE_EQ(keySlopes(mixed, 2).in, -0.05);
  EXPECT_DOUBLE_EQ(keySlopes(mixed, 2).out, -0.4 / 3);     // straight to (16, 0.2)
  EXPECT_DOUBLE_EQ(keySlopes(mixed, 4).in, -0.2 / 3);      // straight from (16, 0.2)
  EXPECT_DOUBLE_EQ(keySlopes(mixed, 4).out, 0.0);          // smooth, last: its own outSlope
}

TEST(KeySlopes, SlopeArrivingIsTheLeftDerivative) {
  const Animation a = testing::handMadeSmoothAnimation();
  const Track& t = a.tracks[0];
  EXPECT_DOUBLE_EQ(t.slopeArrivingAt(8), 0.0);     // first key: held before it
  EXPECT_DOUBLE_EQ(t.slopeArrivingAt(10.5), 0.2);  // the key's inSlope
  EXPECT_DOUBLE_EQ(t.slopeArrivingAt(14), -0.15);
  EXPECT_DOUBLE_EQ(t.slopeAt(14), -0.1);           // slopeAt: the slope leaving
  EXPECT_DOUBLE_EQ(t.slopeArrivingAt(20), 0.0);
  EXPECT_NEAR(t.slopeArrivingAt(12), t.slopeAt(12), 1e-12);  // inside a segment they agree
  const double h = 1e-6;
  EXPECT_NEAR(t.slopeArrivingAt(12), (t.valueAt(12 + h) - t.valueAt(12 - h)) / (2 * h), 1e-6);
}

// The keys JSON's curve as docs/keyframes.md defines it: [frame, value] keys are linear,
// [frame, value, inSlope, outSlope] keys smooth, Hermite between two smooth keys.
double keysJsonCurve(const nlohmann::json& keys, double frame) {
  if (keys.empty()) return 0.0;
  if (frame <= keys.front()[0].get<double>()) return keys.front()[1];
  if (frame >= keys.back()[0].get<double>()) return keys.back()[1];
  std::size_t i = 0;
  while (keys[i + 1][0].get<double>() <= frame) ++i;
  const auto& a = keys[i];
  const auto& b = keys[i + 1];
  const double f0 = a[0], v0 = a[1], f1 = b[0], v1 = b[1];
  if (a.size() == 4 && b.size() == 4) {
    return testing::hermite(frame, f0, v0, a[3].get<double>(), f1, v1, b[2].get<double>());
  }
  return v0 + (v1 - v0) * (frame - f0) / (f1 - f0);
}

TEST(KeysJsonSmooth, SmoothKeysCarryTheirSlopesAndTheCurveReadsBackExactly) {
  const Animation a = testing::handMadeSmoothAnimation();
  const std::string text = formatKeysJson(a);
  EXPECT_THAT(text, HasSubstr("\n    \"viseme1\": [[8, 0.0, 0.0, 0.0], [10.5, 0.7, 0.2, 0.2], "
                              "[14, 0.3, -0.15, -0.1], [18, 0.0, 0.0, 0.0]],\n"));
  EXPECT_THAT(text, HasSubstr("\n    \"viseme2\": [[8, 0.0], [11, 0.5, 0.1, 0.05], "
                              "[13, 0.6, -0.05, -0.05], [16, 0.2], [19, 0.0, -0.1, 0.0]],\n"));
  EXPECT_THAT(text, HasSubstr("\n    \"viseme3\": [[9, 0.0], [12, 0.4], [15, 0.0]],\n"));
  const auto doc = nlohmann::json::parse(text);
  double worst = 0.0;
  for (const auto& track : a.tracks) {
    const auto& keys = doc["targets"][track.target];
    for (double f : testing::framesToCompare(a)) {
      worst = std::max(worst, std::abs(keysJsonCurve(keys, f) - track.valueAt(f)));
    }
  }
  RecordProperty("worst_deviation", speaku2::testing::scientific(worst));
  EXPECT_LT(worst, 1e-12);
}

// The keys of a MEL script per target: setKeyframe gives time, value and tangent types;
// keyTangent -time T ... -inTangentType fixed -outTangentType fixed -inAngle A -outAngle B
// edits the key at T.
std::map<std::string, std::vector<testing::MayaKey>> melCurves(const std::string& mel) {
  static const std::regex kSet(
      R"re(^  setKeyframe -time (\S+) -value (\S+) -inTangentType (\w+) -outTangentType (\w+) -attribute "(\w+)" \$node;$)re");
  static const std::regex kUnweighted(R"re(^  keyTangent -attribute "(\w+)" -weightedTangents false \$node;$)re");
  static const std::regex kTangent(
      R"re(^  keyTangent -time (\S+) -attribute "(\w+)" -lock false -inTangentType fixed -outTangentType fixed -inAngle (\S+) -outAngle (\S+) \$node;$)re");
  std::map<std::string, std::vector<testing::MayaKey>> curves;
  std::map<std::string, bool> unweighted;
  std::istringstream in(mel);
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (std::regex_match(line, m, kSet)) {
      curves[m[5]].push_back({std::stod(m[1]), std::stod(m[2]), m[3], m[4]});
    } else if (std::regex_match(line, m, kUnweighted)) {
      unweighted[m[1]] = true;
    } else if (std::regex_match(line, m, kTangent)) {
      EXPECT_TRUE(unweighted[m[2]]) << "tangents set before the curve is made unweighted: " << line;
      bool found = false;
      for (auto& k : curves[m[2]]) {
        if (k.frame == std::stod(m[1])) {
          k.inType = k.outType = "fixed";
          k.inAngleDeg = std::stod(m[3]);
          k.outAngleDeg = std::stod(m[4]);
          found = true;
        }
      }
      EXPECT_TRUE(found) << "keyTangent for a key not set: " << line;
    } else {
      EXPECT_THAT(line, Not(HasSubstr("setKeyframe")));
      EXPECT_THAT(line, Not(HasSubstr("keyTangent")));
    }
  }
  return curves;
}

TEST(MelSmooth, FixedTangentsOnSmoothKeysDrawTheEnginesCurve) {
  double worstAll = 0.0;
  for (double fps : {24.0, 30.0, 60.0}) {
    const Animation a = testing::handMadeSmoothAnimation(fps);
    const std::string mel = formatMel(a);
    EXPECT_THAT(mel, HasSubstr("with linear tangents, fixed ones on smooth keys;"));
    // Angles in degrees whatever the scene's unit, which is given back afterwards.
    const auto degrees = mel.find("\n  string $angleUnit = `currentUnit -query -angle`;\n  currentUnit -angle degree;\n");
    ASSERT_NE(degrees, std::string::npos);
    EXPECT_LT(degrees, mel.find("keyTangent"));
    EXPECT_GT(mel.find("\n  currentUnit -angle $angleUnit;\n"), mel.rfind("keyTangent"));
    const auto curves = melCurves(mel);
    EXPECT_EQ(curves.count("viseme4"), 0u);
    double worst = 0.0;
    for (const auto& track : a.tracks) {
      if (track.keys.empty()) continue;
      const auto& keys = curves.at(track.target);
      ASSERT_EQ(keys.size(), track.keys.size()) << track.target;
      for (std::size_t i = 0; i < keys.size(); ++i) {
        EXPECT_EQ(keys[i].inType, track.keys[i].smooth ? "fixed" : "linear");
      }
      for (double f : testing::framesToCompare(a)) {
        worst = std::max(worst, std::abs(testing::evaluateMaya(keys, f) - track.valueAt(f)));
      }
    }
    worstAll = std::max(worstAll, worst);
    EXPECT_LT(worst, 1e-9) << fps << " fps";
  }
  RecordProperty("worst_deviation", speaku2::testing::scientific(worstAll));
}

TEST(MelSmooth, LinearKeysAloneWriteNoTangentStatements) {
  Animation a = testing::handMadeSmoothAnimation();
  a.tracks = {a.tracks[2]};
  const std::string mel = formatMel(a);
  EXPECT_THAT(mel, Not(HasSubstr("keyTangent")));
  EXPECT_THAT(mel, Not(HasSubstr("-angle")));
  EXPECT_THAT(mel, HasSubstr(" with linear tangents; sets the scene time unit to film.\n"));
}

}  // namespace
}  // namespace speaku2::core
