// `speaku2 blender-addon -o DIR` end to end: the zip Blender installs, written whole with its
// path printed, holding every file of formats/blender/speaku2_addon; a folder that is not there
// is named (the add-on itself is tested in Blender: tests/clients/blender_addon_test.sh).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "run_cli.hpp"

namespace speaku2 {
namespace {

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
  ASSERT_EQ(r.exitCode, 0) << r.err;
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
    EXPECT_NE(bytes.find("speaku2_addon/" + rel), std::string::npos) << rel << " is not in the zip";
    ++files;
  }
  EXPECT_GE(files, 8);
  EXPECT_NE(bytes.find("speaku2_addon/data/schemas/sixteen.tsv"), std::string::npos);
  EXPECT_NE(bytes.find("speaku2_addon/data/maps/ten-viseme1.tsv"), std::string::npos);
}

TEST(BlenderAddonCli, AFolderThatIsNotThereIsNamedAndNothingIsWritten) {
  ScratchDir out("blender-addon-missing");
  const std::string missing = out / "nope";
  const auto r = test::runCli({"blender-addon", "-o", missing});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_EQ(r.err, "speaku2: error: blender-addon: " + missing +
                       " is not a folder; give an existing folder with -o\n");
  EXPECT_FALSE(std::filesystem::exists(missing));
  EXPECT_EQ(test::runCli({"blender-addon"}).exitCode, 2) << "-o is required";
}

}  // namespace
}  // namespace speaku2
