// Batch inputs that are wrong, one kind per case: each becomes a failed item with a message
// that names the file (and the manifest line) and says what to do; the good items still run.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>

#include "batch_test_util.hpp"
#include "scratch_dir.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/pipeline/batch.hpp"

using ::testing::HasSubstr;

namespace speaku2::pipeline {
namespace {
namespace fs = std::filesystem;
using testing::addClip;
using testing::writeText;

const BatchItem* find(const BatchInputs& in, const std::string& name) {
  for (const auto& i : in.items) {
    if (i.name == name) return &i;
  }
  return nullptr;
}

#define EXPECT_CONTAINS(hay, needle) \
  EXPECT_THAT(std::string(hay), HasSubstr(needle)) << "in: " << (hay)

TEST(BatchInputs, FolderPairsAudioWithScriptsAndReportsEveryProblem) {
  const test::ScratchDir scratch("batch_inputs_folder");
  const fs::path dir = scratch.path();
  addClip(dir, "LJ001-0002", "good");
  addClip(dir, "LJ001-0002", "sub/nested");
  fs::copy_file(testing::testAudio("LJ001-0002.wav"), dir / "noscript.wav");
  writeText(dir / "noaudio.txt", "a script without a recording");
  const auto in = collectFolder(dir);
  ASSERT_EQ(in.items.size(), 4u);
  EXPECT_TRUE(find(in, "good")->error.empty());
  EXPECT_TRUE(find(in, "sub/nested")->error.empty());
  EXPECT_TRUE(find(in, "noscript")->error.empty()) << "recognised: sync without --script";
  EXPECT_TRUE(find(in, "noscript")->recognise);
  EXPECT_FALSE(find(in, "good")->recognise);
  EXPECT_CONTAINS(find(in, "noaudio")->error, "noaudio.txt: script without a recording");
}

TEST(BatchInputs, OutputsInsideTheInputFolderAreNotTakenForScripts) {
  const test::ScratchDir scratch("batch_inputs_own_outputs");
  const fs::path dir = scratch.path();
  addClip(dir, "LJ001-0002", "take");
  writeText(dir / "take.chart.txt", "in\\0\\5\\None\n");
  writeText(dir / "take.review.txt", "Review of take\n");
  writeText(dir / "out" / "take.txt", "an output folder inside the input folder");
  const auto in = collectFolder(dir, dir / "out");
  ASSERT_EQ(in.items.size(), 1u) << in.items.back().name;
  EXPECT_TRUE(in.items[0].error.empty());
}

TEST(BatchInputs, DuplicateOutputNamesInAManifestStopItNamingBothLines) {
  // Two lines writing scene1/a used to run both: one failed, the other won, and the failure
  // deleted the winner's resume record. Now the manifest is rejected before anything runs.
  const test::ScratchDir scratch("batch_inputs_dupes");
  const fs::path dir = scratch.path();
  const fs::path manifest = dir / "list.tsv";
  addClip(dir, "LJ001-0002", "a");
  addClip(dir, "LJ001-0002", "b");
  writeText(manifest, "audio\tscript\tname\na.wav\ta.txt\tscene1/a\nb.wav\tb.txt\tscene1/b\n"
                      "b.wav\tb.txt\tSCENE1/A\n");
  try {
    parseManifest(core::readTextFile(manifest), manifest);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_CONTAINS(e.what(), manifest.string() + ": line 4: duplicate output name 'SCENE1/A' (also used by " +
                                  manifest.string() + ": line 2)");
    EXPECT_CONTAINS(e.what(), "give each line its own name");
  }
  // Names spelled differently that write the same files clash too ("./scene1/a" is scene1/a).
  writeText(manifest, "a.wav\ta.txt\tscene1/a\nb.wav\tb.txt\t./scene1/a\nb.wav\tb.txt\tscene1//b\n"
                      "a.wav\ta.txt\tscene1/./b\n");
  try {
    parseManifest(core::readTextFile(manifest), manifest);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_CONTAINS(e.what(), manifest.string() + ": line 2: duplicate output name 'scene1/a' (also used by " +
                                  manifest.string() + ": line 1)");
    EXPECT_CONTAINS(e.what(), manifest.string() + ": line 4: duplicate output name 'scene1/b' (also used by " +
                                  manifest.string() + ": line 3)");
  }
  // Default names (the audio file's stem) clash the same way.
  writeText(manifest, "a.wav\ta.txt\nsub/a.wav\ta.txt\n");
  addClip(dir / "sub", "LJ001-0002", "a");
  EXPECT_THAT([&] { (void)parseManifest(core::readTextFile(manifest), manifest); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("line 2: duplicate output name 'a' (also used by ")));
}

TEST(BatchInputs, EmptyFolderAndMissingInputStopWithAMessage) {
  const test::ScratchDir scratch("batch_inputs_empty");
  const fs::path dir = scratch.path();
  try {
    collectInputs(dir);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_CONTAINS(e.what(), "no recordings found");
  }
  try {
    collectInputs(dir / "nope");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_CONTAINS(e.what(), "nope: no such file or folder");
  }
  const fs::path manifest = dir / "empty.tsv";
  writeText(manifest, "# only a comment\n\n");
  try {
    collectInputs(manifest);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_CONTAINS(e.what(), "empty.tsv: the manifest lists no recordings");
  }
}

struct BadLine {
  const char* name;
  const char* line;     ///< the manifest's 3rd line (after a header and a good line)
  const char* message;  ///< expected in the item's error
};

class ManifestBadLine : public ::testing::TestWithParam<BadLine> {};

TEST_P(ManifestBadLine, NamesTheLineAndTheProblemAndKeepsTheGoodLine) {
  const test::ScratchDir scratch(std::string("batch_manifest_") + GetParam().name);
  const fs::path dir = scratch.path();
  addClip(dir, "LJ001-0002", "good");
  const fs::path manifest = dir / "list.tsv";
  writeText(manifest, std::string("audio\tscript\tname\n") + "good.wav\tgood.txt\n" + GetParam().line + "\n");
  const auto in = parseManifest(core::readTextFile(manifest), manifest);
  ASSERT_EQ(in.items.size(), 2u);
  const BatchItem* good = find(in, "good");
  ASSERT_NE(good, nullptr);
  EXPECT_TRUE(good->error.empty()) << good->error;
  const BatchItem& bad = in.items[0].name == "good" ? in.items[1] : in.items[0];
  EXPECT_CONTAINS(bad.error, manifest.string() + ": line 3: ");
  EXPECT_CONTAINS(bad.error, GetParam().message);
}

INSTANTIATE_TEST_SUITE_P(
    Lines, ManifestBadLine,
    ::testing::Values(BadLine{"empty_script", "good.wav\t\tother", "the script column (column 2) is empty"},
                      BadLine{"missing_audio", "gone.wav\tsome words", "audio file"},
                      BadLine{"missing_script", "good.wav\tgone.txt\tother", "script file"},
                      BadLine{"audio_is_a_folder", ".\tgood.txt\tother", "is a folder, not an audio file"},
                      BadLine{"missing_script_upper_case", "good.wav\tgone.TXT\tother", "gone.TXT not found"},
                      BadLine{"missing_script_no_extension", "good.wav\ttakes/gone\tother", "takes/gone not found"},
                      BadLine{"script_is_a_folder", "good.wav\t.\tother", "is a folder, not a text file"},
                      BadLine{"unknown_setting", "good.wav\thello\tx\tspeed=2", "unknown setting 'speed'"},
                      BadLine{"not_key_value", "good.wav\thello\tx\tfps=30\toops", "is not key=value"},
                      BadLine{"escaping_name", "good.wav\thello\t../up", "must stay inside OUTDIR"},
                      BadLine{"fps_not_a_number", "good.wav\thello\tx\tfps=abc", "setting fps=abc is not a number"},
                      BadLine{"fps_negative", "good.wav\thello\tx\tfps=-30", "setting fps=-30 must be in [1, 1000]"},
                      // The range of --fps, checked here so the line is named (not "sync: --fps").
                      BadLine{"fps_below_range", "good.wav\thello\tx\tfps=0.5", "setting fps=0.5 must be in [1, 1000]"},
                      BadLine{"fps_above_range", "good.wav\thello\tx\tfps=5000", "setting fps=5000 must be in [1, 1000]"},
                      BadLine{"blendshape_not_a_node_name", "good.wav\thello\tx\tblendshape=1node",
                              "setting blendshape=1node: '1node' is not a Maya node name"},
                      BadLine{"dominance_range", "good.wav\thello\tx\tdominance=2", "setting dominance=2 must be in [0, 1]"},
                      BadLine{"g2p_unknown", "good.wav\thello\tx\tg2p=magic", "setting g2p=magic must be rules, dict or auto"},
                      BadLine{"setting_twice", "good.wav\thello\tx\tfps=30\tFPS=25",
                              "setting 'fps' is given twice (fps=30, fps=25); keep one"}),
    [](const auto& param) { return std::string(param.param.name); });

TEST(BatchInputs, ManifestTakesInlineScriptsNamesAndSettings) {
  const test::ScratchDir scratch("batch_manifest_ok");
  const fs::path dir = scratch.path();
  addClip(dir, "LJ001-0002", "clip");
  const fs::path manifest = dir / "list.tsv";
  writeText(manifest, "# takes\nclip.wav\tin being comparatively modern.\tscene1/take2\tfps=30\tschema=10\n"
                      "clip.wav\tclip.txt\t-\n");
  const auto in = parseManifest(core::readTextFile(manifest), manifest);
  ASSERT_EQ(in.items.size(), 2u);
  EXPECT_EQ(in.items[0].name, "clip");
  EXPECT_TRUE(in.items[0].scriptPath.has_value());
  EXPECT_EQ(in.items[1].name, "scene1/take2");
  EXPECT_EQ(in.items[1].inlineScript.value_or(""), "in being comparatively modern.");
  EXPECT_EQ(in.items[1].settings.at("fps"), "30");
  EXPECT_EQ(in.items[1].settings.at("schema"), "10");
  EXPECT_EQ(in.items[1].origin, manifest.string() + ": line 2");
}

}  // namespace
}  // namespace speaku2::pipeline
