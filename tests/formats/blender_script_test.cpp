// The Blender script's embedded data (the Blender client test runs the script itself): the JSON
// between r''' and ''' parses back to the animation, also when the recording's path contains a
// quote, and the audio path is absolute so the script works from any folder.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "export_fixture.hpp"
#include "speaku2/formats/rig_scripts.hpp"

using ::testing::HasSubstr;
using ::testing::Not;

namespace speaku2::formats {
namespace {

nlohmann::json embeddedData(const std::string& script) {
  const std::string open = "DATA = json.loads(r'''";
  const auto start = script.find(open);
  if (start == std::string::npos) throw std::runtime_error("no DATA line");
  const auto end = script.find("''')", start + open.size());
  if (end == std::string::npos) throw std::runtime_error("unterminated DATA string");
  return nlohmann::json::parse(script.substr(start + open.size(), end - start - open.size()));
}

TEST(BlenderScript, EmbeddedKeysAreTheAnimationsKeys) {
  const auto context = testing::ljContext();
  const auto data = embeddedData(formatBlenderScript(context));
  EXPECT_EQ(data["fps"], 24.0);
  EXPECT_EQ(data["last_frame"], context.animation.lastFrame);
  ASSERT_EQ(data["targets"].size(), context.animation.tracks.size());
  for (const auto& track : context.animation.tracks) {
    const auto& keys = data["targets"][track.target];
    ASSERT_EQ(keys.size(), track.keys.size()) << track.target;
    for (size_t k = 0; k < keys.size(); ++k) {
      EXPECT_EQ(keys[k][0].get<double>(), track.keys[k].frame);
      EXPECT_EQ(keys[k][1].get<double>(), track.keys[k].value);
    }
  }
  EXPECT_TRUE(std::filesystem::path(data["audio"].get<std::string>()).is_absolute());
}

TEST(BlenderScript, AQuoteInThePathCannotEndThePythonString) {
  auto context = testing::ljContext();
  context.audioPath = "/takes/it's ''' done.wav";
  const std::string script = formatBlenderScript(context);
  EXPECT_EQ(embeddedData(script)["audio"], "/takes/it's ''' done.wav");
  EXPECT_THAT(script, Not(HasSubstr("it's")));  // written as \u0027
}

}  // namespace
}  // namespace speaku2::formats
