// Emotions as data: the folder of emotion files, their parser, the layer's parameters, the
// expression maps and the chart tag "Happy:0.5".
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "speaku2/core/error.hpp"
#include "speaku2/core/expressions.hpp"
#include "speaku2/core/script.hpp"
#include "speaku2/core/timing.hpp"

namespace speaku2::core {
namespace {

using ::testing::HasSubstr;

std::size_t indexOf(std::string_view target) {
  const auto& t = expressionTargets();
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i].name == target) return i;
  }
  ADD_FAILURE() << "no expression target " << target;
  return 0;
}

// The contract with the demo head: the built-in emotions use only these 19 ARKit targets.
TEST(Expressions, TargetsAreTheNineteenArkitNamesTheHeadCarries) {
  const std::vector<std::string> expected = {
      "browInnerUp",     "browDownLeft",     "browDownRight",   "browOuterUpLeft", "browOuterUpRight",
      "eyeBlinkLeft",    "eyeBlinkRight",    "eyeWideLeft",     "eyeWideRight",    "eyeSquintLeft",
      "eyeSquintRight",  "cheekSquintLeft",  "cheekSquintRight", "mouthSmileLeft", "mouthSmileRight",
      "mouthFrownLeft",  "mouthFrownRight",  "noseSneerLeft",   "noseSneerRight"};
  std::vector<std::string> names;
  for (const auto& t : expressionTargets()) names.push_back(t.name);
  EXPECT_EQ(names, expected);
  EXPECT_EQ(expressionTargets()[indexOf("eyeBlinkLeft")].role, ExpressionRole::Blink);
  EXPECT_EQ(expressionTargets()[indexOf("mouthSmileRight")].role, ExpressionRole::Mouth);
}

TEST(Expressions, TheFolderGivesTheEmotionsAndEveryOneIsAValidTag) {
  std::set<std::string> names;
  for (const auto& e : builtinEmotions()) names.insert(e.name);
  for (const char* n : {"neutral", "happy", "sad", "angry", "surprised", "afraid", "disgusted", "interrogative"}) {
    EXPECT_TRUE(names.count(n)) << n;
    EXPECT_TRUE(canonicalEmotion(n).has_value()) << n;
  }
  // The tags charts already used keep working: the thesis' None and the old "questioning".
  EXPECT_EQ(canonicalEmotion("None"), std::string());
  EXPECT_EQ(canonicalEmotion("Questioning"), std::string("questioning"));
  ASSERT_NE(findEmotion("questioning"), nullptr);
  EXPECT_EQ(findEmotion("questioning")->name, "interrogative");
  EXPECT_EQ(findEmotion("HAPPINESS")->name, "happy");
  EXPECT_EQ(findEmotion("grumpy"), nullptr);
  EXPECT_FALSE(canonicalEmotion("grumpy").has_value());
}

TEST(Expressions, PosesAreOnTheirExpressionTargets) {
  const EmotionPose* happy = findEmotion("happy");
  ASSERT_NE(happy, nullptr);
  EXPECT_GT(happy->weights[indexOf("mouthSmileLeft")], 0.0);
  EXPECT_EQ(happy->weights[indexOf("browDownLeft")], 0.0);
  const EmotionPose* angry = findEmotion("angry");
  EXPECT_GT(angry->weights[indexOf("browDownLeft")], 0.5);
  const EmotionPose* neutral = findEmotion("neutral");
  for (const double w : neutral->weights) EXPECT_EQ(w, 0.0);
}

struct BadEmotionCase {
  const char* text;
  const char* message;
};

class BadEmotionFile : public ::testing::TestWithParam<BadEmotionCase> {};

TEST_P(BadEmotionFile, NamesTheLineAndTheRule) {
  try {
    parseEmotionPose(GetParam().text, "grumpy", "grumpy.tsv");
    FAIL() << "accepted " << GetParam().text;
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(GetParam().message));
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadEmotionFile,
    ::testing::Values(
        BadEmotionCase{"browUp\t0.5\n", "emotions: grumpy.tsv: line 1: unknown expression target 'browUp'"},
        BadEmotionCase{"# c\nbrowInnerUp\t1.5\n", "line 2: weight of browInnerUp must be a number in [0, 1], got '1.5'"},
        BadEmotionCase{"browInnerUp\t0.5\nbrowInnerUp\t0.2\n", "line 2: target browInnerUp given twice"},
        BadEmotionCase{"browInnerUp 0.5\n", "line 1: expected target<TAB>weight"}));

TEST(Expressions, AnEmotionFileIsParsedWithItsAliases) {
  const EmotionPose p = parseEmotionPose("@aliases\tGrouchy, cross\nbrowDownLeft\t0.5\n", "Grumpy", "g.tsv");
  EXPECT_EQ(p.name, "grumpy");
  EXPECT_EQ(p.aliases, (std::vector<std::string>{"grouchy", "cross"}));
  EXPECT_EQ(p.weights[indexOf("browDownLeft")], 0.5);
}

TEST(Expressions, LayerParametersAreTheDataFiles) {
  const ExpressionParams& p = expressionParams();
  EXPECT_NEAR(p.onsetSec, 0.25, 1e-12);
  EXPECT_NEAR(p.decaySec, 0.4, 1e-12);
  EXPECT_NEAR(p.blinkMinSec, 2.0, 1e-12);
  EXPECT_NEAR(p.blinkMaxSec, 6.0, 1e-12);
  EXPECT_NEAR(p.blinkMinDurSec, 0.10, 1e-12);
  EXPECT_NEAR(p.blinkMaxDurSec, 0.15, 1e-12);
  EXPECT_EQ(p.questionEmotion, "interrogative");
  EXPECT_THAT([] { (void)parseExpressionParams("@onset\t250\n", "x.tsv"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("x.tsv: line 1: unknown setting @onset")));
  try {
    parseExpressionParams("@blink_min_sec\t7\n", "x.tsv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("expressions: x.tsv: blink limits must satisfy 0 < min <= max"));
  }
}

TEST(Expressions, MapsRenameTargetsAndMayLeaveSomeOut) {
  const ExpressionMap m = parseExpressionMap("browInnerUp\tBrows_Up\neyeBlinkLeft\t-\n", "rig.tsv");
  EXPECT_EQ(m.targets[indexOf("browInnerUp")], "Brows_Up");
  EXPECT_EQ(m.targets[indexOf("eyeBlinkLeft")], "");
  EXPECT_EQ(m.targets[indexOf("eyeBlinkRight")], "eyeBlinkRight");  // left out: its ARKit name
  const ExpressionMap builtin = loadExpressionMap("suffix-l-r");
  EXPECT_EQ(builtin.targets[indexOf("mouthSmileLeft")], "mouthSmile_L");
  try {
    parseExpressionMap("browInnerUp\tx\neyeWideLeft\tx\n", "rig.tsv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("expression map: rig.tsv: target 'x' stands for two expression targets"));
  }
  try {
    loadExpressionMap("no-such-map");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no such file and no built-in map of that name (built-in: suffix-l-r)"));
  }
}

TEST(Expressions, TagsCarryAnIntensity) {
  const auto t = parseEmotionTag("Happy:0.5");
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(t->emotion, "happy");
  EXPECT_EQ(t->intensity, 0.5);
  EXPECT_FALSE(parseEmotionTag("happy").value().intensity.has_value());
  EXPECT_FALSE(parseEmotionTag("happy:1.5").has_value());
  EXPECT_FALSE(parseEmotionTag("happy:loud").has_value());
  EXPECT_FALSE(parseEmotionTag("grumpy:0.5").has_value());
  EXPECT_EQ(formatEmotionTag("happy", 0.5, true), "Happy:0.5");
  EXPECT_EQ(formatEmotionTag("sad", std::nullopt, false), "sad");
  EXPECT_EQ(formatEmotionTag("", std::nullopt, true), "None");
}

TEST(ScriptMarkup, BracesSetTheEmotionOfTheWordsAfterThemAndAreNotSpoken) {
  std::vector<std::string> directions;
  const auto words = tokenizeScript("Well {happy} what a day? [laughs] {Sad:0.5} I know.\n{neutral} Bye", "take1.txt",
                                    &directions);
  std::vector<std::string> texts, emotions;
  for (const auto& w : words) texts.push_back(w.text), emotions.push_back(w.emotion);
  EXPECT_EQ(texts, (std::vector<std::string>{"Well", "what", "a", "day", "I", "know", "Bye"}));
  EXPECT_EQ(emotions, (std::vector<std::string>{"", "happy", "happy", "happy", "sad", "sad", "neutral"}));
  EXPECT_FALSE(words[1].pauseBefore);  // markup is no pause
  EXPECT_TRUE(words[4].pauseBefore);   // the '?' and the stage direction are
  EXPECT_EQ(words[4].emotionIntensity, 0.5);
  EXPECT_FALSE(words[1].emotionIntensity.has_value());
  EXPECT_TRUE(words[3].questionEnd);
  EXPECT_FALSE(words[5].questionEnd);
  EXPECT_EQ(directions, (std::vector<std::string>{"[laughs]"}));
  try {
    tokenizeScript("one\ntwo {grumpy} three", "take1.txt");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("script: take1.txt: line 2: unknown emotion markup {grumpy}; use an emotion of "
                                    "core/data/emotions/ (afraid, angry"));
  }
}

}  // namespace
}  // namespace speaku2::core
