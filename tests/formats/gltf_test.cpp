// glTF 2.0 binary export: container layout, morph targets named in extras.targetNames, the
// weights animation sampled exactly at the keys, and animating a user's own .glb. (The Khronos
// validator and Blender's importer check the same files in tests/clients/.)
#include "speaku2/formats/gltf.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <set>

#include "export_fixture.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"

namespace speaku2::formats {
namespace {

using nlohmann::json;

std::vector<float> floats(const Glb& glb, int accessor) {
  const json& a = glb.json["accessors"][accessor];
  const json& v = glb.json["bufferViews"][a["bufferView"].get<int>()];
  const size_t count = a["count"].get<size_t>() * (a["type"] == "VEC3" ? 3 : 1);
  std::vector<float> out(count);
  std::memcpy(out.data(), glb.bin.data() + v.value("byteOffset", 0) + a.value("byteOffset", 0), count * 4);
  return out;
}

TEST(Glb, ContainerIsWellFormedAndRoundTrips) {
  const std::string bytes = formatGlb(testing::ljContext());
  ASSERT_GT(bytes.size(), 20u);
  EXPECT_EQ(bytes.substr(0, 4), "glTF");
  std::uint32_t version = 0, length = 0;
  std::memcpy(&version, bytes.data() + 4, 4);
  std::memcpy(&length, bytes.data() + 8, 4);
  EXPECT_EQ(version, 2u);
  EXPECT_EQ(length, bytes.size());
  EXPECT_EQ(bytes.size() % 4, 0u);
  const Glb glb = parseGlb(bytes, "export");
  EXPECT_EQ(serializeGlb(glb), bytes);
  EXPECT_EQ(glb.json["asset"]["version"], "2.0");
  EXPECT_EQ(glb.json["buffers"][0]["byteLength"].get<size_t>(), glb.bin.size());
  for (const auto& v : glb.json["bufferViews"]) {
    EXPECT_LE(v["byteOffset"].get<size_t>() + v["byteLength"].get<size_t>(), glb.bin.size());
    EXPECT_EQ(v["byteOffset"].get<size_t>() % 4, 0u);
  }
}

TEST(Glb, DemoHeadHasOneNamedTargetPerTrackAndTheAudio) {
  const auto context = testing::ljContext();
  const Glb glb = parseGlb(formatGlb(context), "export");
  const json& mesh = glb.json["meshes"][0];
  std::vector<std::string> expected;
  for (const auto& t : context.animation.tracks) expected.push_back(t.target);
  EXPECT_EQ(expected.size(), 16u);
  // Then the expression targets every demo head has.
  expected.insert(expected.end(), headExpressionTargets().begin(), headExpressionTargets().end());
  EXPECT_EQ(mesh["extras"]["targetNames"].get<std::vector<std::string>>(), expected);
  std::set<std::string> parts;
  for (const auto& prim : mesh["primitives"]) {
    EXPECT_EQ(prim["targets"].size(), expected.size());
    parts.insert(prim["extras"]["part"].get<std::string>());
    const json& pos = glb.json["accessors"][prim["attributes"]["POSITION"].get<int>()];
    EXPECT_TRUE(pos.contains("min") && pos.contains("max"));  // required by the spec
  }
  EXPECT_EQ(parts, (std::set<std::string>{"skin", "teeth", "tongue", "eyes"}));
  EXPECT_EQ(glb.json["asset"]["extras"]["audio"]["uri"], context.audioPath.generic_string());
}

TEST(Glb, WeightsAnimationIsSampledAtEveryKeyWithTheKeysValues) {
  const auto context = testing::ljContext();
  const Glb glb = parseGlb(formatGlb(context), "export");
  ASSERT_EQ(glb.json["animations"].size(), 1u);
  const json& anim = glb.json["animations"][0];
  EXPECT_EQ(anim["channels"][0]["target"]["path"], "weights");
  EXPECT_EQ(anim["samplers"][0]["interpolation"], "LINEAR");
  const auto times = floats(glb, anim["samplers"][0]["input"].get<int>());
  const auto weights = floats(glb, anim["samplers"][0]["output"].get<int>());
  std::set<double> frames;
  for (const auto& t : context.animation.tracks) {
    for (const auto& k : t.keys) frames.insert(k.frame);
  }
  ASSERT_EQ(times.size(), frames.size());
  // One weight per morph target: the tracks', then the head's expression targets (no keys: 0).
  const size_t tracks = context.animation.tracks.size();
  const size_t n = tracks + headExpressionTargets().size();
  ASSERT_EQ(weights.size(), times.size() * n);
  size_t i = 0;
  for (double f : frames) {
    EXPECT_NEAR(times[i], f / 24.0, 1e-6);
    if (i > 0) {
      EXPECT_GT(times[i], times[i - 1]);
    }
    for (size_t t = 0; t < n; ++t) {
      EXPECT_NEAR(weights[i * n + t], t < tracks ? context.animation.tracks[t].valueAt(f) : 0.0, 1e-6);
    }
    ++i;
  }
}

// Elements of a VEC3 accessor: dense, or zeros plus its sparse entries.
std::vector<std::array<float, 3>> vec3s(const Glb& glb, int accessor) {
  const json& a = glb.json["accessors"][accessor];
  std::vector<std::array<float, 3>> out(a["count"].get<size_t>(), {0.f, 0.f, 0.f});
  auto at = [&](const json& viewRef) {
    const json& v = glb.json["bufferViews"][viewRef["bufferView"].get<int>()];
    return glb.bin.data() + v.value("byteOffset", 0) + viewRef.value("byteOffset", 0);
  };
  if (a.contains("bufferView")) std::memcpy(out.data(), at(a), out.size() * 12);
  if (a.contains("sparse")) {
    const size_t n = a["sparse"]["count"].get<size_t>();
    std::vector<std::uint32_t> idx(n);
    std::memcpy(idx.data(), at(a["sparse"]["indices"]), n * 4);
    std::vector<std::array<float, 3>> val(n);
    std::memcpy(val.data(), at(a["sparse"]["values"]), n * 12);
    for (size_t i = 0; i < n; ++i) out.at(idx[i]) = val[i];
  }
  return out;
}

TEST(Glb, MorphTargetsDecodeToTheHeadsDeltasAndMostAreSparse) {
  const auto context = testing::ljContext();
  const Glb glb = parseGlb(formatGlb(context), "export");
  std::vector<std::string> names;
  for (const auto& t : context.animation.tracks) names.push_back(t.target);
  const HeadMesh head = buildDemoHead(context.schema, core::defaultTargetMap(context.schema));
  const json& prims = glb.json["meshes"][0]["primitives"];
  ASSERT_EQ(prims.size(), head.parts.size());
  int sparse = 0, total = 0;
  for (size_t p = 0; p < head.parts.size(); ++p) {
    for (size_t t = 0; t < names.size(); ++t) {
      const int acc = prims[p]["targets"][t]["POSITION"].get<int>();
      EXPECT_EQ(vec3s(glb, acc), head.parts[p].targetPositions[t]) << head.parts[p].name << " " << names[t];
      const json& a = glb.json["accessors"][acc];
      ASSERT_TRUE(a.contains("min") && a.contains("max"));
      sparse += a.contains("bufferView") ? 0 : 1;
      ++total;
    }
  }
  EXPECT_GE(sparse, total / 2);  // eyes and upper teeth never move, most of the skull neither
}

TEST(Glb, AudioIsReferencedRelativeToTheOutputFolderAndEscaped) {
  auto context = testing::ljContext();
  context.outDir = std::string(SPEAKU2_SOURCE_DIR) + "/out/my takes";
  auto uri = [&] { return parseGlb(formatGlb(context), "export").json["asset"]["extras"]["audio"]["uri"]; };
  EXPECT_EQ(uri(), "../../test_audio/LJ001-0002.wav");
  context.audioPath = std::string(SPEAKU2_SOURCE_DIR) + "/out/my takes/take 1.wav";
  EXPECT_EQ(uri(), "take%201.wav");
  // NAME with a sub-folder (sync --name scene1/take2): the .glb lies one folder deeper, and the
  // reference is relative to where it lies.
  context.name = "scene1/take2";
  EXPECT_EQ(uri(), "../take%201.wav");
  context.audioPath = std::string(SPEAKU2_SOURCE_DIR) + "/test_audio/LJ001-0002.wav";
  EXPECT_EQ(uri(), "../../../test_audio/LJ001-0002.wav");
}

TEST(Glb, TenGroupSchemaGivesTenTargets) {
  const auto context = testing::ljContext("ten");
  const Glb glb = parseGlb(formatGlb(context), "export");
  EXPECT_EQ(glb.json["meshes"][0]["extras"]["targetNames"].size(), 10u + headExpressionTargets().size());
}

class UserRigTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = std::filesystem::temp_directory_path() /
            ("speaku2_rig_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + ".glb");
    // A "user" rig: the demo head exported without animation, as Blender would write one.
    const auto schema = core::loadSchema("sixteen");
    Glb rig = demoHeadGlb(buildDemoHead(schema, core::defaultTargetMap(schema)), {}, "");
    rig.json.erase("animations");
    core::writeFileAtomically(path_, serializeGlb(rig));
  }
  void TearDown() override { std::filesystem::remove(path_); }
  std::filesystem::path path_;
};

TEST_F(UserRigTest, AnimationIsAddedToTheRigsMesh) {
  auto context = testing::ljContext();
  context.rigGlb = path_;
  const Glb before = parseGlb(core::readBinaryFile(path_), "rig");
  const Glb glb = parseGlb(formatGlb(context), "export");
  EXPECT_EQ(glb.json["meshes"], before.json["meshes"]);  // geometry untouched
  ASSERT_EQ(glb.json["animations"].size(), before.json.value("animations", json::array()).size() + 1);
  EXPECT_EQ(glb.json["animations"].back()["channels"][0]["target"]["node"], 0);
  EXPECT_EQ(glb.bin.substr(0, before.bin.size()), before.bin);
}

TEST_F(UserRigTest, AnEarlierOutputGivenAsTheRigHasItsLipSyncReplaced) {
  // The next take re-animates the last take's .glb: one lip sync, this take's, not the old one
  // first (Blender's importer and most viewers play the first animation).
  auto context = testing::ljContext();
  context.rigGlb = path_;
  core::writeFileAtomically(path_, formatGlb(context));
  const Glb firstTake = parseGlb(core::readBinaryFile(path_), "take1");
  ASSERT_EQ(firstTake.json["animations"].size(), 1u);
  const Glb glb = parseGlb(formatGlb(context), "take2");
  ASSERT_EQ(glb.json["animations"].size(), 1u);
  const auto& sampler = glb.json["animations"][0]["samplers"][0];
  EXPECT_EQ(sampler["input"], glb.json["accessors"].size() - 2);  // the two it appended
  EXPECT_EQ(sampler["output"], glb.json["accessors"].size() - 1);
  EXPECT_EQ(glb.json["meshes"], firstTake.json["meshes"]);
}

TEST_F(UserRigTest, AMissingTargetListsTheRigsTargets) {
  auto context = testing::ljContext();
  context.rigGlb = path_;
  context.animation.tracks.front().target = "jaw_open_L";
  try {
    formatGlb(context);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("'jaw_open_L'"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("MPB, N, LTD"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr(path_.string()));
  }
}

TEST(Glb, BadFilesAreNamedInTheError) {
  EXPECT_THROW(parseGlb("glTF", "short.glb"), InputError);
  try {
    parseGlb(std::string(24, 'x'), "notglb.glb");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("notglb.glb"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("magic"));
  }
}

}  // namespace
}  // namespace speaku2::formats
