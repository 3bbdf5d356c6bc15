// Reading NAME.keys.json back: the inverse of formatKeysJson, smooth keys, and bad files.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "speaku2/core/error.hpp"
#include "speaku2/core/keyframe.hpp"
#include "speaku2/core/keys_json.hpp"
#include "speaku2/core/keys_output.hpp"

namespace speaku2::core {
namespace {

using ::testing::HasSubstr;

TEST(KeysInput, ReadsBackWhatFormatKeysJsonWrote) {
  Animation a;
  a.fps = 29.97;
  a.blendshapeNode = "face:visemes";
  a.schema = "ten";
  a.strategy = "classic";
  // Targets out of alphabetical order: the file's (the schema's) order must survive.
  a.tracks = {{"viseme9", "MBP", {{8, 0}, {10, 0.6}, {12, 0}}},
              {"viseme2", "NLTD", {{8, 0}, {10.5, 1.0 / 3.0}, {12, 0}}},
              {"viseme3", "FV", {}}};
  a.firstFrame = 8;
  a.lastFrame = 12;
  const Animation b = parseKeysJson(formatKeysJson(a), "a.keys.json");
  EXPECT_EQ(b.fps, a.fps);
  EXPECT_EQ(b.blendshapeNode, a.blendshapeNode);
  EXPECT_EQ(b.schema, a.schema);
  EXPECT_EQ(b.strategy, a.strategy);
  EXPECT_EQ(b.firstFrame, 8);
  EXPECT_EQ(b.lastFrame, 12);
  ASSERT_EQ(b.tracks.size(), 3u);
  for (std::size_t t = 0; t < 3; ++t) {
    EXPECT_EQ(b.tracks[t].target, a.tracks[t].target);
    EXPECT_EQ(b.tracks[t].group, a.tracks[t].group);
    ASSERT_EQ(b.tracks[t].keys.size(), a.tracks[t].keys.size()) << a.tracks[t].target;
    for (std::size_t k = 0; k < a.tracks[t].keys.size(); ++k) {
      EXPECT_EQ(b.tracks[t].keys[k].frame, a.tracks[t].keys[k].frame);
      EXPECT_EQ(b.tracks[t].keys[k].value, a.tracks[t].keys[k].value) << "numbers read back exactly";
      EXPECT_FALSE(b.tracks[t].keys[k].smooth);
    }
  }
  EXPECT_EQ(formatKeysJson(b), formatKeysJson(a));
}

TEST(KeysInput, FourNumbersAreASmoothKeyWithItsSlopes) {
  const std::string text = R"({"format": "speaku2.keys", "version": 1, "fps": 24.0, "blendshape": "visemes",
    "schema": "16", "strategy": "natural", "frames": [0, 10],
    "targets": {"MPB": [[0, 0.0, 0.0, 0.25], [4, 1.0, 0.0, -0.5], [10, 0.0]]},
    "groups": {"MPB": "MPB"}})";
  const Animation a = parseKeysJson(text, "n.keys.json");
  ASSERT_EQ(a.tracks.size(), 1u);
  const auto& keys = a.tracks[0].keys;
  ASSERT_EQ(keys.size(), 3u);
  EXPECT_TRUE(keys[0].smooth);
  EXPECT_EQ(keys[0].outSlope, 0.25);
  EXPECT_TRUE(keys[1].smooth);
  EXPECT_EQ(keys[1].inSlope, 0.0);
  EXPECT_EQ(keys[1].outSlope, -0.5);
  EXPECT_FALSE(keys[2].smooth);
  // Between the two smooth keys the Hermite curve: h(s) = (2s^3-3s^2+1)p0 + (s^3-2s^2+s)m0 +
  // (-2s^3+3s^2)p1 + (s^3-s^2)m1 with m = slope * span (4 frames); at s = 1/2:
  // 0 + (1/8)(0.25*4) + (1/2)(1) + (-1/8)(0) = 0.625.
  EXPECT_NEAR(a.tracks[0].valueAt(2.0), 0.625, 1e-12);
  EXPECT_NEAR(a.tracks[0].valueAt(7.0), 0.5, 1e-12) << "linear next to a linear key";
}

struct BadKeys {
  std::string text;
  std::string message;
};

class KeysInputErrors : public ::testing::TestWithParam<BadKeys> {};

TEST_P(KeysInputErrors, NameTheFileAndWhatIsWrong) {
  try {
    parseKeysJson(GetParam().text, "bad.keys.json");
    FAIL() << "accepted " << GetParam().text;
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(GetParam().message));
  }
}

std::string keysFile(const std::string& targets, const std::string& format = "speaku2.keys",
                     const std::string& groups = R"({"MPB": "MPB"})") {
  return R"({"format": ")" + format + R"(", "version": 1, "fps": 24.0, "blendshape": "visemes", )"
         R"("schema": "16", "strategy": "classic", "frames": [0, 20], "targets": )" +
         targets + R"(, "groups": )" + groups + "}";
}

INSTANTIATE_TEST_SUITE_P(
    Files, KeysInputErrors,
    ::testing::Values(
        BadKeys{"{\"format\": ", "keys: bad.keys.json: line 1: not valid JSON"},
        BadKeys{keysFile(R"({"MPB": []})", "speaku2.timing"),
                "keys: bad.keys.json: format: expected \"speaku2.keys\", found \"speaku2.timing\""},
        BadKeys{R"({"version": 1})", "keys: bad.keys.json: (top level): no \"format\""},
        BadKeys{keysFile(R"({"MPB": [[0, 0.0], [8, 0.6], [8, 0.0]]})"),
                "keys: bad.keys.json: targets.MPB[2]: frame 8 is not after the previous key's frame 8"},
        BadKeys{keysFile(R"({"MPB": [[5, 0.0], [3, 0.6]]})"),
                "targets.MPB[1]: frame 3 is not after the previous key's frame 5; a target's keys must be in frame order"},
        BadKeys{keysFile(R"({"MPB": [[0, 0.0], [8, 1.5]]})"),
                "keys: bad.keys.json: targets.MPB[1]: value 1.5 at frame 8 is outside [0, 1]"},
        BadKeys{keysFile(R"({"MPB": [[0, -0.1]]})"), "targets.MPB[0]: value -0.1 at frame 0 is outside [0, 1]"},
        BadKeys{keysFile(R"({"MPB": [[0, 0.0, 1.0]]})"),
                "targets.MPB[0]: expected [frame, value] or [frame, value, inSlope, outSlope], found [0,0.0,1.0]"},
        BadKeys{keysFile(R"({"MPB": [[0, "a"]]})"), "targets.MPB[0][1]: expected a number, found \"a\""},
        BadKeys{keysFile(R"({"MPB": [[30, 0.5]]})"), "targets.MPB[0]: frame 30 is outside \"frames\" [0, 20]"},
        BadKeys{keysFile(R"({"MPB": [], "FV": []})"), "groups: no group for target 'FV'"},
        BadKeys{keysFile(R"({})"), "groups.MPB: names target 'MPB', which \"targets\" has not"},
        BadKeys{R"({"format": "speaku2.keys", "version": 2})", "version: unsupported version 2; this program reads version 1"}));

}  // namespace
}  // namespace speaku2::core
