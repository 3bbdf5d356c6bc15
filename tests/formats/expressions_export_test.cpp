// The expression layer in every export: ARKit columns, the TextGrid emotion tier (and reading
// it back), the .anim curves on the expression node, the Blender script's DATA, and glTF
// matching morph targets by name on a rig that has some expression targets.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>

#include "export_fixture.hpp"
#include "scratch_dir.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/expression_layer.hpp"
#include "speaku2/formats/arkit.hpp"
#include "speaku2/formats/gltf.hpp"
#include "speaku2/formats/rig_scripts.hpp"
#include "speaku2/formats/text_formats.hpp"
#include "speaku2/formats/textgrid_reader.hpp"

namespace speaku2::formats {
namespace {

using ::testing::HasSubstr;
using nlohmann::json;

/// LJ001-0002 ("in being comparatively modern.") with "comparatively" happy at 0.5 and
/// "modern" sad: the classic keys plus the expression layer (no blinks, so the tracks are the
/// emotions' alone).
ExportContext withEmotions() {
  ExportContext c = testing::ljContext();
  c.chart.words[2].emotion = "happy";
  c.chart.words[2].emotionIntensity = 0.5;
  c.chart.words[3].emotion = "sad";
  core::ExpressionOptions o;
  o.blinks = false;
  o.questionCue = false;
  core::addExpressionLayer(c.animation, c.chart, c.schema, core::defaultExpressionMap(), o);
  return c;
}

const core::Track& expressionTrack(const ExportContext& c, std::string_view name) {
  for (const auto& t : c.animation.expressionTracks) {
    if (t.group == name) return t;
  }
  throw std::runtime_error("no expression track " + std::string(name));
}

TEST(ExpressionExport, ArkitColumnsCarryTheLayer) {
  const ExportContext plain = testing::ljContext();
  const ExportContext c = withEmotions();
  const auto& names = arkitNames();
  const auto col = [&](std::string_view n) {
    return static_cast<std::size_t>(std::find(names.begin(), names.end(), n) - names.begin());
  };
  const ArkitFrames before = arkitWeights(plain);
  const ArkitFrames after = arkitWeights(c);
  ASSERT_GE(after.rows.size(), before.rows.size());
  const core::Track& inner = expressionTrack(c, "browInnerUp");
  const core::Track& smile = expressionTrack(c, "mouthSmileLeft");
  for (std::size_t f = 0; f < before.rows.size(); ++f) {
    EXPECT_NEAR(after.rows[f][col("browInnerUp")], std::clamp(before.rows[f][col("browInnerUp")] + inner.valueAt(double(f)), 0.0, 1.0), 1e-12);
    EXPECT_NEAR(after.rows[f][col("mouthSmileLeft")],
                std::clamp(before.rows[f][col("mouthSmileLeft")] + smile.valueAt(double(f)), 0.0, 1.0), 1e-12);
    EXPECT_EQ(after.rows[f][col("jawOpen")], before.rows[f][col("jawOpen")]);  // visemes unchanged
  }
  double peak = 0.0;
  for (const auto& row : after.rows) peak = std::max(peak, row[col("browInnerUp")]);
  EXPECT_NEAR(peak, core::findEmotion("sad")->weights[0], 1e-9);
  EXPECT_THAT(formatArkitCsv(c), HasSubstr("browInnerUp"));
}

TEST(ExpressionExport, TextGridEmotionTierRoundTrips) {
  const ExportContext c = withEmotions();
  const std::string grid = formatTextGrid(c);
  EXPECT_THAT(grid, HasSubstr("size = 3 "));
  EXPECT_THAT(grid, HasSubstr("name = \"emotions\" "));
  EXPECT_THAT(grid, HasSubstr("text = \"happy:0.5\" "));
  const core::TimingChart back = textGridToChart(parseTextGrid(grid, "t.TextGrid"), "t.TextGrid");
  ASSERT_EQ(back.words.size(), c.chart.words.size());
  for (std::size_t i = 0; i < back.words.size(); ++i) {
    EXPECT_EQ(back.words[i].emotion, c.chart.words[i].emotion) << i;
    EXPECT_EQ(back.words[i].emotionIntensity, c.chart.words[i].emotionIntensity) << i;
  }
  // Without emotions there is no tier: the file is what it always was.
  EXPECT_THAT(formatTextGrid(testing::ljContext()), HasSubstr("size = 2 "));
  // A bad label in a tier typed in Praat names the time and the label.
  std::string bad = grid;
  bad.replace(bad.find("happy:0.5"), 9, "grumpy");
  try {
    textGridToChart(parseTextGrid(bad, "t.TextGrid"), "t.TextGrid");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("textgrid: t.TextGrid: tier \"emotions\" interval at"));
    EXPECT_THAT(e.what(), HasSubstr("'grumpy' is not an emotion"));
  }
}

TEST(ExpressionExport, AnimKeysTheExpressionNode) {
  ExportContext c = withEmotions();
  c.animation.expressionNode = "face_expr";
  const std::string anim = formatMayaAnim(c.animation);
  EXPECT_THAT(anim, HasSubstr("anim weight.MPB MPB visemes 0 1 0;"));
  EXPECT_THAT(anim, HasSubstr("anim weight.browInnerUp browInnerUp face_expr 0 1 "));
  c.animation.expressionNode.clear();
  EXPECT_THAT(formatMayaAnim(c.animation), HasSubstr("anim weight.browInnerUp browInnerUp visemes 0 1 "));
  c.animation.expressionNode = "9bad";
  EXPECT_THAT([&] { (void)formatMayaAnim(c.animation); },
              ::testing::ThrowsMessage<InvalidArgument>(HasSubstr("anim: '9bad' is not a Maya node name")));
}

TEST(ExpressionExport, BlenderScriptKeysTheShapeKeysTheMeshHas) {
  const ExportContext c = withEmotions();
  const std::string py = formatBlenderScript(c);
  EXPECT_THAT(py, HasSubstr("\"expressions\":{\"browInnerUp\":[["));
  EXPECT_THAT(py, HasSubstr("exp_missing = [t for t in DATA[\"expressions\"] if t not in blocks]"));
  // A line without expressions gets the script it always got.
  EXPECT_THAT(formatBlenderScript(testing::ljContext()), ::testing::Not(HasSubstr("expressions")));
}

std::vector<float> floats(const Glb& glb, int accessor) {
  const json& a = glb.json["accessors"][accessor];
  const json& v = glb.json["bufferViews"][a["bufferView"].get<int>()];
  const size_t count = a["count"].get<size_t>();
  std::vector<float> out(count);
  std::memcpy(out.data(), glb.bin.data() + v.value("byteOffset", 0) + a.value("byteOffset", 0), count * 4);
  return out;
}

TEST(ExpressionExport, GlbMatchesExpressionTargetsByName) {
  ExportContext c = withEmotions();
  // A rig: the demo head (16 viseme targets, then its expression targets), with cheekSquintLeft
  // renamed, as a rig without that target would be.
  Glb rig = demoHeadGlb(buildDemoHead(c.targets.targets, schemaPoses(c.schema)), {}, "");
  rig.json.erase("animations");
  auto& rigNames = rig.json["meshes"][0]["extras"]["targetNames"];
  for (auto& n : rigNames) {
    if (n == "cheekSquintLeft") n = "cheekPuff";
  }
  const test::ScratchDir scratch("expression_rig");
  const auto path = scratch.path() / "rig.glb";
  core::writeFileAtomically(path, serializeGlb(rig));
  c.rigGlb = path;
  const auto got = glbTargetNames(c);
  EXPECT_EQ(got, rigNames.get<std::vector<std::string>>());
  const std::size_t innerAt = static_cast<std::size_t>(std::find(got.begin(), got.end(), "browInnerUp") - got.begin());
  ASSERT_LT(innerAt, got.size());
  const Glb glb = parseGlb(formatGlb(c), "export");  // no cheekSquintLeft on it: no error
  std::filesystem::remove(path);
  const json& sampler = glb.json["animations"][0]["samplers"][0];
  const auto times = floats(glb, sampler["input"].get<int>());
  const auto weights = floats(glb, sampler["output"].get<int>());
  ASSERT_EQ(weights.size(), times.size() * got.size());
  const core::Track& inner = expressionTrack(c, "browInnerUp");
  double peak = 0.0;
  for (std::size_t i = 0; i < times.size(); ++i) {
    const double frame = double(times[i]) * 24.0;
    EXPECT_NEAR(weights[i * got.size() + innerAt], inner.valueAt(std::round(frame)), 1e-5);
    peak = std::max(peak, double(weights[i * got.size() + innerAt]));
  }
  EXPECT_GT(peak, 0.5);
  // The demo head: the same names drive it.
  ExportContext demo = withEmotions();
  const auto demoNames = glbTargetNames(demo);
  const Glb head = parseGlb(formatGlb(demo), "export");
  EXPECT_EQ(head.json["meshes"][0]["extras"]["targetNames"].get<std::vector<std::string>>(), demoNames);
}

}  // namespace
}  // namespace speaku2::formats
