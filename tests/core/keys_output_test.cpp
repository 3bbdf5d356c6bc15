// Keyframe writers: per-target key lists as JSON, and the Maya MEL script.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "speaku2/core/error.hpp"
#include "speaku2/core/keyframe.hpp"
#include "speaku2/core/keys_output.hpp"

namespace speaku2::core {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

Animation smallAnimation(double fps = 24.0) {
  Animation a;
  a.fps = fps;
  a.blendshapeNode = "faceShapes";
  a.schema = "ten";
  a.strategy = "classic";
  a.tracks = {{"viseme1", "MBP", {{8, 0}, {10, 0.6}, {12, 0}}},
              {"viseme2", "NLTD", {{8, 0}, {10, 0}, {11, 0.3}, {12, 0}}},
              {"viseme3", "FV", {}}};
  a.firstFrame = 8;
  a.lastFrame = 12;
  return a;
}

TEST(KeysJson, ListsEveryTargetsKeysInSchemaOrder) {
  const auto doc = nlohmann::ordered_json::parse(formatKeysJson(smallAnimation()));
  EXPECT_EQ(doc["format"], "speaku2.keys");
  EXPECT_EQ(doc["version"], 1);
  EXPECT_EQ(doc["fps"], 24.0);
  EXPECT_EQ(doc["blendshape"], "faceShapes");
  EXPECT_EQ(doc["schema"], "ten");
  EXPECT_EQ(doc["frames"], nlohmann::json::parse("[8, 12]"));
  ASSERT_EQ(doc["targets"].size(), 3u);
  EXPECT_EQ(doc["targets"].begin().key(), "viseme1");  // schema order, not alphabetical
  EXPECT_EQ(doc["targets"]["viseme1"], nlohmann::json::parse("[[8, 0.0], [10, 0.6], [12, 0.0]]"));
  EXPECT_TRUE(doc["targets"]["viseme1"][1][0].is_number_integer()) << "whole frames as integers";
  EXPECT_EQ(doc["targets"]["viseme2"][2], nlohmann::json::parse("[11, 0.3]"));
  EXPECT_EQ(doc["targets"]["viseme3"], nlohmann::json::array());
  EXPECT_EQ(doc["groups"]["viseme2"], "NLTD");
}

TEST(KeysJson, OneLinePerTargetAndShortestNumbers) {
  Animation a = smallAnimation(29.97);
  a.tracks[2].keys = {{12.5, 1.0 / 3.0}};  // a fractional frame (a future strategy) stays one
  const std::string text = formatKeysJson(a);
  EXPECT_THAT(text, HasSubstr("\n  \"fps\": 29.97,\n"));
  EXPECT_THAT(text, HasSubstr("\n  \"frames\": [8, 12],\n"));
  EXPECT_THAT(text, HasSubstr("\n    \"viseme1\": [[8, 0.0], [10, 0.6], [12, 0.0]],\n"));
  EXPECT_THAT(text, HasSubstr("\n    \"viseme3\": [[12.5, 0.3333333333333333]]\n  },\n"));
  EXPECT_THAT(text, HasSubstr("\n    \"viseme2\": \"NLTD\",\n"));
  const auto doc = nlohmann::json::parse(text);
  EXPECT_EQ(doc["targets"]["viseme3"][0][1].get<double>(), 1.0 / 3.0) << "reads back exactly";
  Animation empty;
  empty.fps = 24.0;
  const auto emptyDoc = nlohmann::json::parse(formatKeysJson(empty));
  EXPECT_TRUE(emptyDoc["targets"].is_object());
  EXPECT_TRUE(emptyDoc["targets"].empty());
}

struct TimeUnitCase {
  double fps;
  std::string unit;
};

class MayaTimeUnit : public ::testing::TestWithParam<TimeUnitCase> {};

TEST_P(MayaTimeUnit, NamesTheSceneUnit) {
  EXPECT_EQ(mayaTimeUnit(GetParam().fps), GetParam().unit);
  EXPECT_THAT(formatMel(smallAnimation(GetParam().fps)),
              HasSubstr("currentUnit -time " + GetParam().unit + ";\n"));
}

INSTANTIATE_TEST_SUITE_P(Rates, MayaTimeUnit,
                         ::testing::Values(TimeUnitCase{24, "film"}, TimeUnitCase{25, "pal"},
                                           TimeUnitCase{29.97, "29.97fps"}, TimeUnitCase{30, "ntsc"},
                                           TimeUnitCase{48, "show"}, TimeUnitCase{50, "palf"},
                                           TimeUnitCase{60, "ntscf"}, TimeUnitCase{15, "game"},
                                           TimeUnitCase{120, "120fps"}));

TEST(Mel, KeysEachTargetOnTheNodeAfterCheckingIt) {
  const std::string mel = formatMel(smallAnimation());
  EXPECT_THAT(mel, HasSubstr("string $node = \"faceShapes\";"));
  EXPECT_THAT(mel, HasSubstr("if (!`objExists $node`)"));
  EXPECT_THAT(mel, HasSubstr("error (\"speaku2: no node named '\" + $node"));
  EXPECT_THAT(mel, HasSubstr("if (`nodeType $node` != \"blendShape\")"));
  EXPECT_THAT(mel, HasSubstr("string $targets[] = {\"viseme1\", \"viseme2\", \"viseme3\"};"));
  EXPECT_THAT(mel, HasSubstr("if (!`attributeExists $t $node`)"));
  EXPECT_THAT(mel, HasSubstr("setKeyframe -time 10 -value 0.6 -inTangentType linear "
                             "-outTangentType linear -attribute \"viseme1\" $node;\n"));
  EXPECT_THAT(mel, HasSubstr("setKeyframe -time 11 -value 0.3 -inTangentType linear "
                             "-outTangentType linear -attribute \"viseme2\" $node;\n"));
  // 3 + 4 keys: one setKeyframe each; the checks come before the first key.
  std::size_t count = 0;
  for (std::size_t pos = mel.find("setKeyframe"); pos != std::string::npos;
       pos = mel.find("setKeyframe", pos + 1)) {
    ++count;
  }
  EXPECT_EQ(count, 7u);
  EXPECT_LT(mel.find("attributeExists"), mel.find("setKeyframe"));
  EXPECT_LT(mel.find("currentUnit"), mel.find("setKeyframe"));
  EXPECT_THAT(mel, Not(HasSubstr("\"viseme3\" $node;")));
}

TEST(Mel, RejectsRatesMayaLacksAndBadNames) {
  try {
    formatMel(smallAnimation(27.0));
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("Maya has no time unit for 27 fps"));
  }
  Animation a = smallAnimation();
  a.blendshapeNode = "face\"; deleteAll; \"";
  try {
    formatMel(a);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("is not a Maya node name"));
  }
  a = smallAnimation();
  a.tracks[0].target = "bad name";
  EXPECT_THAT([&] { (void)formatMel(a); },
              ::testing::ThrowsMessage<InvalidArgument>(::testing::HasSubstr("mel: 'bad name' is not a valid blendShape target name")));
  a.blendshapeNode = "char:face_blendShape";  // namespaces are fine
  a.tracks[0].target = "ok";
  EXPECT_NO_THROW(formatMel(a));
}

TEST(MayaNodeName, LettersDigitsUnderscoreNotStartingWithADigitInEachPart) {
  for (const char* ok : {"visemes", "_v1", "char1:visemes", "face_GEO|visemes", "|face|visemes", "a:b:c9"}) {
    EXPECT_TRUE(isValidMayaNodeName(ok)) << ok;
  }
  for (const char* bad : {"", "1node", "char:1node", "face|2", "a::b", "a|", "|", "face blend", "visemes.001", "ü"}) {
    EXPECT_FALSE(isValidMayaNodeName(bad)) << bad;
  }
  EXPECT_THAT(invalidMayaNodeNameMessage("1node"), HasSubstr("--blendshape"));
}

}  // namespace
}  // namespace speaku2::core
