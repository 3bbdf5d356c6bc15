// `speaku2 blender-addon -o DIR` end to end: the zip Blender installs, written whole with its
// path printed, holding every file of formats/blender/speaku2_addon; a folder that is not there
// is named (the add-on itself is tested in Blender: tests/clients/blender_addon_test.sh).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "run_cli.hpp"

namespace speaku2 {
namespace {
using enum speaku2::apps::ExitCode;
using ::testing::HasSubstr;

using test::ScratchDir;

std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(BlenderAddonCli, WritesTheZipWithEveryAddonFileAndPrintsItsPath) {
  ScratchDir out("blender-addon");
  const auto r = test::runCli({"blender-addon", "-o", out.path().string()});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  const std::string zip = out / "speaku2_addon.zip";
  EXPECT_EQ(r.out, zip + "\n");
  const std::string bytes = readBytes(zip);
  ASSERT_GT(bytes.size(), 1000u);
  EXPECT_EQ(bytes.substr(0, 4), std::string("PK\x03\x04", 4)) << "not a zip";
  // A zip names its entries in clear text: every source file and the schema data must be in it.
  const std::filesystem::path source = std::string(SPEAKU2_SOURCE_DIR) + "/formats/blender/speaku2_addon";
  int files = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(source)) {
    const auto rel = std::filesystem::relative(e.path(), source).generic_string();
    if (!e.is_regular_file() || rel.find("__pycache__") != std::string::npos) continue;
    EXPECT_THAT(bytes, HasSubstr("speaku2_addon/" + rel)) << rel << " is not in the zip";
    ++files;
  }
  EXPECT_GE(files, 8);
  EXPECT_THAT(bytes, HasSubstr("speaku2_addon/data/schemas/sixteen.tsv"));
  EXPECT_THAT(bytes, HasSubstr("speaku2_addon/data/maps/ten-viseme1.tsv"));
}

TEST(BlenderAddonCli, AFolderThatIsNotThereIsNamedAndNothingIsWritten) {
  ScratchDir out("blender-addon-missing");
  const std::string missing = out / "nope";
  const auto r = test::runCli({"blender-addon", "-o", missing});
  EXPECT_EQ(r.exitCode, kExitInputError);
  EXPECT_EQ(r.err, "speaku2: error: blender-addon: " + missing +
                       " is not a folder; give an existing folder with -o\n");
  EXPECT_FALSE(std::filesystem::exists(missing));
  EXPECT_EQ(test::runCli({"blender-addon"}).exitCode, kExitUsage) << "-o is required";
}

}  // namespace
}  // namespace speaku2
