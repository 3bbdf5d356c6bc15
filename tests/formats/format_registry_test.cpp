// The export registry: names and extensions, --format list parsing, and writeFormats' files
// (named after the recording, nothing written when one writer fails).
#include "speaku2/formats/format.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "export_fixture.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "scratch_dir.hpp"

namespace speaku2::formats {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

TEST(FormatRegistry, NamesAndExtensionsAreUniqueAndAsDocumented) {
  std::set<std::string> names, extensions;
  for (const auto& f : allFormats()) {
    EXPECT_TRUE(names.insert(f.name).second) << f.name;
    EXPECT_TRUE(extensions.insert(f.extension).second) << f.extension;
    EXPECT_EQ(f.extension.front(), '.') << f.name;
    EXPECT_FALSE(f.description.empty()) << f.name;
  }
  // The names docs/formats.md and README promise.
  for (const char* n : {"json", "mel", "anim", "blender", "glb", "textgrid", "audacity", "dat",
                        "rhubarb-json", "rhubarb-tsv", "arkit-csv", "arkit-json", "words",
                        "phones", "chart"}) {
    EXPECT_TRUE(names.count(n)) << n;
  }
  EXPECT_EQ(formatNames().size(), allFormats().size());
}

TEST(FormatRegistry, SelectsListsInOrderWithoutDuplicates) {
  const auto picked = selectFormats(" glb, json ,glb,textgrid");
  ASSERT_EQ(picked.size(), 3u);
  EXPECT_EQ(picked[0]->name, "glb");
  EXPECT_EQ(picked[1]->name, "json");
  EXPECT_EQ(picked[2]->name, "textgrid");
  EXPECT_EQ(selectFormats("all").size(), allFormats().size());
  EXPECT_EQ(selectFormats("mel,all").front()->name, "mel");
  EXPECT_EQ(selectFormats(std::vector<std::string>{"all"}).size(), allFormats().size());
}

TEST(FormatRegistry, UnknownOrEmptyListNamesTheProblemAndTheValidNames) {
  try {
    selectFormats("json,fbx");
    FAIL() << "fbx accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("'fbx'"));
    EXPECT_THAT(e.what(), HasSubstr("rhubarb-json"));
    EXPECT_THAT(e.what(), HasSubstr("all"));
  }
  EXPECT_THAT([&] { (void)selectFormats(" , "); },
              ::testing::ThrowsMessage<InvalidArgument>(::testing::HasSubstr("no format given; valid: ")));
  EXPECT_THAT([&] { (void)selectFormats(std::vector<std::string>{}); },
              ::testing::ThrowsMessage<InvalidArgument>(::testing::HasSubstr("no format given; valid: ")));
}

class WriteFormatsTest : public ::testing::Test {
 protected:
  const test::ScratchDir scratch_{"formats"};
  const fs::path dir_ = scratch_.path();
};

TEST_F(WriteFormatsTest, AllFormatsWriteNameDotExtensionWithTheWritersBytes) {
  auto context = testing::ljContext();
  const auto written = writeFormats(context, selectFormats("all"), dir_);
  context.outDir = dir_;  // what writeFormats hands the writers (the glb's audio is relative to it)
  ASSERT_EQ(written.size(), allFormats().size());
  for (size_t i = 0; i < written.size(); ++i) {
    const auto& f = allFormats()[i];
    EXPECT_EQ(written[i], dir_ / ("LJ001-0002" + f.extension));
    ASSERT_TRUE(fs::is_regular_file(written[i])) << written[i];
    EXPECT_TRUE(core::readBinaryFile(written[i]) == f.writer(context)) << f.name;
  }
}

TEST_F(WriteFormatsTest, AFailingWriterLeavesNoFileOfTheCall) {
  auto context = testing::ljContext();
  context.rigGlb = dir_ / "missing_rig.glb";
  EXPECT_THAT([&] { (void)writeFormats(context, selectFormats("words,glb"), dir_); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("missing_rig.glb")));
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(WriteFormatsTest, MissingFolderIsAnInputErrorNamingIt) {
  try {
    writeFormats(testing::ljContext(), selectFormats("words"), dir_ / "nope");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("nope"));
  }
}

}  // namespace
}  // namespace speaku2::formats
