// End to end: emotions from a chart's fourth field (keys), from script markup and --emotion
// (sync), written back in the chart and round-tripping through --corrections; blinks on and
// off; an emotion the demo head cannot show yet is an error only when asked for by name.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "run_cli.hpp"
#include "speaku2/core/data.hpp"

namespace speaku2::test {
namespace {
using enum speaku2::apps::ExitCode;

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

const fs::path kSource = SPEAKU2_SOURCE_DIR;
const std::string kMiniDict = (kSource / "tests/core/data/g2p/mini.dict").string();
std::string testAudio(const std::string& name) { return (kSource / "test_audio" / name).string(); }

class EmotionsCli : public ::testing::Test {
 protected:
  void SetUp() override {
    scratch_.emplace(std::string("emotions_cli_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    dir_ = scratch_->path();
  }
  fs::path write(const std::string& name, const std::string& text) {
    core::writeFileAtomically(dir_ / name, text);
    return dir_ / name;
  }
  nlohmann::json keys(const std::string& name) { return nlohmann::json::parse(core::readTextFile(dir_ / name)); }
  std::optional<test::ScratchDir> scratch_;
  fs::path dir_;
};

TEST_F(EmotionsCli, KeysKeysTheChartsFourthField) {
  const fs::path chart = write("take.chart.txt", "so\\10\\20\\Happy:0.5\ncat\\20\\27\\None\ncat\\40\\50\\Sad\n");
  const auto r = runCli({"keys", chart.string(), "--dict", kMiniDict, "-o", dir_.string()});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  EXPECT_THAT(r.out, HasSubstr("expressions: "));
  const auto json = keys("take.keys.json");
  ASSERT_TRUE(json.contains("expressions"));
  EXPECT_TRUE(json["expressions"].contains("mouthSmileLeft"));
  EXPECT_TRUE(json["expressions"].contains("browInnerUp"));
  EXPECT_TRUE(json["expressions"].contains("mouthFrownLeft"));
  EXPECT_FALSE(json["expressions"].contains("noseSneerLeft"));  // neither happy nor sad
  EXPECT_EQ(json["expression_targets"]["browInnerUp"], "browInnerUp");
  EXPECT_THAT(core::readTextFile(dir_ / "take.mel"), HasSubstr("$expressionNode"));
  // The thesis workflow without emotions: the same keys as before the layer existed.
  const fs::path plain = write("plain.chart.txt", "cat\\20\\27\\None\n");
  ASSERT_EQ(runCli({"keys", plain.string(), "--dict", kMiniDict, "-o", dir_.string()}).exitCode, kExitOk);
  EXPECT_FALSE(keys("plain.keys.json").contains("expressions"));
  EXPECT_THAT(core::readTextFile(dir_ / "plain.mel"), Not(HasSubstr("expression")));
}

TEST_F(EmotionsCli, AnUnknownEmotionNamesTheLineAndTheValidOnes) {
  const fs::path chart = write("take.chart.txt", "cat\\20\\27\\Grumpy\n");
  const auto r = runCli({"keys", chart.string(), "--dict", kMiniDict, "-o", dir_.string()});
  EXPECT_EQ(r.exitCode, kExitInputError);
  EXPECT_THAT(r.err, HasSubstr("line 1: unknown emotion 'Grumpy'; valid ones are None, neutral, afraid, angry"));
  const auto bad = runCli({"keys", write("ok.chart.txt", "cat\\20\\27\n").string(), "--emotion", "grumpy", "-o", dir_.string()});
  EXPECT_NE(bad.exitCode, kExitOk);
  EXPECT_THAT(bad.err, HasSubstr("--emotion grumpy: not an emotion"));
}

TEST_F(EmotionsCli, SyncTakesScriptMarkupAndWritesItBack) {
  const fs::path script = write("take.txt", "{happy} in being {sad:0.5} comparatively modern?");
  const auto r = runCli({"sync", testAudio("LJ001-0002.wav"), "--script", script.string(), "-o", (dir_ / "out").string(),
                         "--name", "take", "--aligner", "energy", "--format", "chart,json,textgrid", "-q"});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  const std::string chart = core::readTextFile(dir_ / "out" / "take.chart.txt");
  EXPECT_THAT(chart, HasSubstr("in\\"));
  EXPECT_THAT(chart, HasSubstr("\\Happy\n"));
  EXPECT_THAT(chart, HasSubstr("\\Sad:0.5\n"));
  EXPECT_THAT(chart, Not(HasSubstr("{")));  // markup is not spoken
  EXPECT_THAT(core::readTextFile(dir_ / "out" / "take.TextGrid"), HasSubstr("name = \"emotions\""));
  const auto json = keys("out/take.keys.json");
  ASSERT_TRUE(json.contains("expressions"));
  EXPECT_TRUE(json["expressions"].contains("mouthSmileLeft"));
  EXPECT_TRUE(json["expressions"].contains("browOuterUpLeft"));  // the question cue over "modern?"

  // The chart back through --corrections with one emotion changed: the file's emotion wins.
  std::string edited = chart;
  edited.replace(edited.find("\\Happy\n"), 7, "\\Angry\n");
  const fs::path fixed = write("fixed.chart.txt", edited);
  const auto again = runCli({"sync", testAudio("LJ001-0002.wav"), "--script", script.string(), "-o",
                             (dir_ / "out").string(), "--name", "take", "--aligner", "energy", "--format",
                             "chart,json", "-q", "--corrections", fixed.string()});
  ASSERT_EQ(again.exitCode, kExitOk) << again.err;
  const std::string after = core::readTextFile(dir_ / "out" / "take.chart.txt");
  EXPECT_THAT(after, HasSubstr("\\Angry\n"));
  EXPECT_THAT(after, HasSubstr("\\Sad:0.5\n"));
  EXPECT_TRUE(keys("out/take.keys.json")["expressions"].contains("browDownLeft"));
}

TEST_F(EmotionsCli, BlinksAreOnForSyncAndOffWithTheSwitch) {
  const std::string script = testAudio("LJ001-0001.txt");
  const auto on = runCli({"sync", testAudio("LJ001-0001.wav"), "--script", script, "-o", (dir_ / "on").string(),
                          "--aligner", "energy", "--format", "json", "-q"});
  ASSERT_EQ(on.exitCode, kExitOk) << on.err;
  const auto withBlinks = keys("on/LJ001-0001.keys.json");
  ASSERT_TRUE(withBlinks.contains("expressions"));
  EXPECT_TRUE(withBlinks["expressions"].contains("eyeBlinkLeft"));
  const auto off = runCli({"sync", testAudio("LJ001-0001.wav"), "--script", script, "-o", (dir_ / "off").string(),
                           "--aligner", "energy", "--format", "json", "-q", "--blinks", "off"});
  ASSERT_EQ(off.exitCode, kExitOk) << off.err;
  EXPECT_FALSE(keys("off/LJ001-0001.keys.json").contains("expressions"));
  // The visemes are the same either way.
  EXPECT_EQ(keys("off/LJ001-0001.keys.json")["targets"], withBlinks["targets"]);
}

// --brows prosody raises the brows on words the recording stresses (pitch and loudness); off by
// default, so a plain sync keys no brows; a value other than prosody or off is a usage error.
TEST_F(EmotionsCli, BrowsProsodyRaisesTheBrowsOnStressedWordsOnlyWhenAsked) {
  const std::string script = testAudio("LJ001-0001.txt");
  const auto common = [&](const std::string& out) {
    return std::vector<std::string>{"sync", testAudio("LJ001-0001.wav"), "--script", script, "-o", (dir_ / out).string(),
                                    "--aligner", "energy", "--format", "json", "-q", "--blinks", "off",
                                    "--question-cue", "off"};
  };
  auto args = common("prosody");
  args.insert(args.end(), {"--brows", "prosody"});
  const auto prosody = runCli(args);
  ASSERT_EQ(prosody.exitCode, kExitOk) << prosody.err;
  const auto raised = keys("prosody/LJ001-0001.keys.json");
  ASSERT_TRUE(raised.contains("expressions"));
  ASSERT_TRUE(raised["expressions"].contains("browInnerUp"));
  // A 9.7 s line: a few raises, at most one every 1.5 s (each rises from 0 and falls back).
  int raises = 0;
  double previous = 0.0;
  for (const auto& k : raised["expressions"]["browInnerUp"]) {
    const double v = k[1].get<double>();
    if (previous == 0.0 && v > 0.0) ++raises;
    previous = v;
  }
  EXPECT_GE(raises, 1);
  EXPECT_LE(raises, 7);
  EXPECT_FALSE(raised["expressions"].contains("mouthSmileLeft"));
  const auto plain = runCli(common("plain"));
  ASSERT_EQ(plain.exitCode, kExitOk) << plain.err;
  EXPECT_FALSE(keys("plain/LJ001-0001.keys.json").contains("expressions"));
  EXPECT_EQ(keys("plain/LJ001-0001.keys.json")["targets"], raised["targets"]);  // visemes unchanged
  auto bad = common("bad");
  bad.insert(bad.end(), {"--brows", "sometimes"});
  const auto refused = runCli(bad);
  EXPECT_EQ(refused.exitCode, kExitUsage);
  EXPECT_THAT(refused.err, HasSubstr("--brows"));
}

TEST_F(EmotionsCli, AnEmotionTheRigCannotShowIsAnErrorOnlyWhenAskedForByName) {
  const fs::path script = write("take.txt", "{happy} in being comparatively modern.");
  // A map that gives the rig none of happy's targets.
  const fs::path map = write("none.tsv",
                             "mouthSmileLeft\t-\nmouthSmileRight\t-\ncheekSquintLeft\t-\ncheekSquintRight\t-\n"
                             "eyeSquintLeft\t-\neyeSquintRight\t-\nbrowOuterUpLeft\t-\nbrowOuterUpRight\t-\n");
  const auto markup = runCli({"sync", testAudio("LJ001-0002.wav"), "--script", script.string(), "-o",
                              (dir_ / "a").string(), "--aligner", "energy", "--format", "json", "--expression-map",
                              map.string(), "--blinks", "off"});
  ASSERT_EQ(markup.exitCode, kExitOk) << markup.err;
  EXPECT_THAT(markup.err, HasSubstr("expression map: no rig target for "));
  EXPECT_THAT(markup.err, HasSubstr("mouthSmileLeft"));
  const auto asked = runCli({"sync", testAudio("LJ001-0002.wav"), "--script", testAudio("LJ001-0002.txt"), "-o",
                             (dir_ / "b").string(), "--aligner", "energy", "--format", "json", "--expression-map",
                             map.string(), "--emotion", "happy"});
  EXPECT_EQ(asked.exitCode, kExitUsage) << asked.err;
  EXPECT_THAT(asked.err, HasSubstr("--emotion happy: the expression map has none of the expression targets happy uses"));
  EXPECT_FALSE(fs::exists(dir_ / "b" / "LJ001-0002.keys.json"));
}

}  // namespace
}  // namespace speaku2::test
