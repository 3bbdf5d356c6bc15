#include "speaku2/formats/gltf.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstring>
#include <limits>
#include <set>

#include "speaku2/core/animation.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/text.hpp"

namespace speaku2::formats {
namespace {

using json = nlohmann::json;

constexpr std::uint32_t kGlbMagic = 0x46546C67;  // "glTF"
constexpr std::uint32_t kChunkJson = 0x4E4F534A;  // "JSON"
constexpr std::uint32_t kChunkBin = 0x004E4942;   // "BIN\0"
constexpr int kFloat = 5126;                      // GL_FLOAT
constexpr int kUnsignedInt = 5125;                // GL_UNSIGNED_INT
constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;

std::uint32_t readU32(std::string_view b, size_t at) {
  std::uint32_t v = 0;
  std::memcpy(&v, b.data() + at, 4);  // glTF is little-endian, as every platform we build on
  return v;
}

void appendU32(std::string& out, std::uint32_t v) {
  char bytes[4];
  std::memcpy(bytes, &v, 4);
  out.append(bytes, 4);
}

// Appends accessors and buffer views to a glTF JSON whose buffer 0 is `bin`.
class BufferWriter {
 public:
  BufferWriter(json& gltf, std::string& bin) : gltf_(gltf), bin_(bin) {
    if (!gltf_.contains("bufferViews")) gltf_["bufferViews"] = json::array();
    if (!gltf_.contains("accessors")) gltf_["accessors"] = json::array();
  }

  int view(const void* data, size_t bytes, int target) {
    while (bin_.size() % 4 != 0) bin_.push_back('\0');
    json v = {{"buffer", 0}, {"byteOffset", bin_.size()}, {"byteLength", bytes}};
    if (target != 0) v["target"] = target;
    bin_.append(static_cast<const char*>(data), bytes);
    gltf_["bufferViews"].push_back(v);
    return static_cast<int>(gltf_["bufferViews"].size() - 1);
  }

  int vec3(const std::vector<std::array<float, 3>>& values, bool withBounds) {
    const int v = view(values.data(), values.size() * sizeof(values[0]), kArrayBuffer);
    json acc = {{"bufferView", v}, {"componentType", kFloat}, {"count", values.size()}, {"type", "VEC3"}};
    if (withBounds) {
      std::array<float, 3> lo{}, hi{};
      lo.fill(std::numeric_limits<float>::max());
      hi.fill(std::numeric_limits<float>::lowest());
      for (const auto& p : values) {
        for (size_t k = 0; k < 3; ++k) {
          lo[k] = std::min(lo[k], p[k]);
          hi[k] = std::max(hi[k], p[k]);
        }
      }
      if (values.empty()) lo = hi = {0.f, 0.f, 0.f};
      acc["min"] = lo;
      acc["max"] = hi;
    }
    return push(acc);
  }

  // A VEC3 accessor stored sparsely when most values are zero (morph deltas of a part the pose
  // barely moves): no bufferView (the spec's all-zero start) plus the non-zero entries. Bounds
  // cover every element, zeros included, as the validator checks them.
  int vec3Sparse(const std::vector<std::array<float, 3>>& values) {
    std::vector<std::uint32_t> where;
    std::vector<std::array<float, 3>> nonZero;
    for (size_t i = 0; i < values.size(); ++i) {
      if (values[i][0] != 0.f || values[i][1] != 0.f || values[i][2] != 0.f) {
        where.push_back(static_cast<std::uint32_t>(i));
        nonZero.push_back(values[i]);
      }
    }
    // Sparse costs 16 bytes per non-zero element (index + value), dense 12 per element.
    if (values.empty() || 4 * where.size() > 3 * values.size()) return vec3(values, true);
    std::array<float, 3> lo{0.f, 0.f, 0.f}, hi{0.f, 0.f, 0.f};
    for (const auto& p : nonZero) {
      for (size_t k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], p[k]);
        hi[k] = std::max(hi[k], p[k]);
      }
    }
    json acc = {{"componentType", kFloat}, {"count", values.size()}, {"type", "VEC3"},
                {"min", lo}, {"max", hi}};
    if (!where.empty()) {
      const int iv = view(where.data(), where.size() * 4, 0);
      const int vv = view(nonZero.data(), nonZero.size() * sizeof(nonZero[0]), 0);
      acc["sparse"] = {{"count", where.size()},
                       {"indices", {{"bufferView", iv}, {"componentType", kUnsignedInt}}},
                       {"values", {{"bufferView", vv}}}};
    }
    return push(acc);
  }

  int indices(const std::vector<unsigned>& values) {
    std::vector<std::uint32_t> v32(values.begin(), values.end());
    const int v = view(v32.data(), v32.size() * 4, kElementArrayBuffer);
    return push({{"bufferView", v}, {"componentType", kUnsignedInt}, {"count", v32.size()}, {"type", "SCALAR"}});
  }

  int scalars(const std::vector<float>& values, bool withBounds) {
    const int v = view(values.data(), values.size() * 4, 0);
    json acc = {{"bufferView", v}, {"componentType", kFloat}, {"count", values.size()}, {"type", "SCALAR"}};
    if (withBounds && !values.empty()) {
      acc["min"] = {*std::min_element(values.begin(), values.end())};
      acc["max"] = {*std::max_element(values.begin(), values.end())};
    }
    return push(acc);
  }

 private:
  int push(json acc) {
    gltf_["accessors"].push_back(std::move(acc));
    return static_cast<int>(gltf_["accessors"].size() - 1);
  }
  json& gltf_;
  std::string& bin_;
};

// Weights for `names` at the union of all key frames: LINEAR samples for linear keys,
// CUBICSPLINE values and tangents when a track has smooth keys (exact either way).
void addWeightsAnimation(json& gltf, std::string& bin, int node,
                         const std::vector<std::string>& names, const core::Animation& animation) {
  std::set<double> frames;
  std::vector<const core::Track*> byTarget(names.size(), nullptr);
  // Visemes and expressions alike are found by the mesh's target names: a head or rig with an
  // expression target (browInnerUp) gets its track, one without it just the visemes.
  for (const auto* tracks : {&animation.tracks, &animation.expressionTracks}) {
    for (const auto& t : *tracks) {
      const auto at = std::find(names.begin(), names.end(), t.target);
      if (at == names.end()) continue;
      byTarget[static_cast<size_t>(at - names.begin())] = &t;
      for (const auto& k : t.keys) frames.insert(k.frame);
    }
  }
  if (frames.empty()) frames.insert(0.0);
  // Smooth keys need CUBICSPLINE: per key time the in-tangents of all weights, their values,
  // then their out-tangents (glTF 2.0, Appendix C "Cubic Spline Interpolation"). Tangents are
  // derivatives per second, which the spec scales by the segment's length in seconds, so the
  // segment is the engine's cubic Hermite exactly: slope per frame * fps. A track with no key
  // at a union time gets its curve's value and slopes there, which splits its segment exactly
  // (a cubic is fixed by its ends' values and slopes); linear segments stay straight.
  const bool cubic = core::hasSmoothKeys(animation);
  // Every whole frame between the first and the last key is a time too: importers that keep
  // only a CUBICSPLINE's values (Blender 3.4's puts AUTO Bezier handles through them) then
  // still show the curve's value at every frame; for the others splitting changes nothing.
  if (cubic) {
    for (double f = std::ceil(*frames.begin()); f <= *frames.rbegin(); f += 1.0) frames.insert(f);
  }
  std::vector<float> times, weights;
  for (double f : frames) {
    times.push_back(static_cast<float>(f / animation.fps));
    std::vector<float> in, values, out;
    for (const auto* t : byTarget) {
      // LINEAR samples are the keys' values, in [0, 1]; a cubic's values are its curve's,
      // unclamped, or the segments through them would not be the engine's.
      const double v = t ? t->valueAt(f) : 0.0;
      values.push_back(static_cast<float>(cubic ? v : std::clamp(v, 0.0, 1.0)));
      in.push_back(t ? static_cast<float>(t->slopeArrivingAt(f) * animation.fps) : 0.f);
      out.push_back(t ? static_cast<float>(t->slopeAt(f) * animation.fps) : 0.f);
    }
    if (cubic) weights.insert(weights.end(), in.begin(), in.end());
    weights.insert(weights.end(), values.begin(), values.end());
    if (cubic) weights.insert(weights.end(), out.begin(), out.end());
  }
  BufferWriter w(gltf, bin);
  const int input = w.scalars(times, true);
  const int output = w.scalars(weights, false);
  const json lipSync = {
      {"name", "speaku2 lip sync"},
      {"channels", {{{"sampler", 0}, {"target", {{"node", node}, {"path", "weights"}}}}}},
      {"samplers",
       {{{"input", input}, {"output", output}, {"interpolation", cubic ? "CUBICSPLINE" : "LINEAR"}}}}};
  if (!gltf.contains("animations")) gltf["animations"] = json::array();
  // A rig that is an earlier output (the last take's .glb given for the next take): its lip sync
  // is replaced, not kept beside this one, so importers that play the first animation play this.
  for (auto& existing : gltf["animations"]) {
    if (existing.value("name", "") == lipSync["name"]) {
      existing = lipSync;
      return;
    }
  }
  gltf["animations"].push_back(lipSync);
}

void setAudio(json& gltf, const std::string& audioUri) {
  if (audioUri.empty()) return;
  // Viewers and engines have no ratified glTF audio extension; the recording is referenced from
  // asset.extras, which every validator and importer keeps and ignores (docs/formats.md).
  gltf["asset"]["extras"]["audio"] = {{"uri", audioUri}, {"startTime", 0.0}};
}

// The recording as a URI reference for asset.extras.audio: relative to the folder the .glb is
// written to when it is known (OUTDIR, or a sub-folder of it when NAME has one: "scene1/take2"),
// so the .glb and the audio can move together, with RFC 3986 percent-escapes.
std::string audioUriOf(const ExportContext& context) {
  if (context.audioPath.empty()) return "";
  std::string path = context.audioPath.generic_string();
  if (!context.outDir.empty()) {
    std::error_code ec1, ec2;
    const auto audio = std::filesystem::absolute(context.audioPath, ec1).lexically_normal();
    const auto glbDir = (context.outDir / (context.name + ".glb")).parent_path();
    const auto dir = std::filesystem::absolute(glbDir, ec2).lexically_normal();
    const auto rel = audio.lexically_relative(dir);
    if (!ec1 && !ec2 && !rel.empty()) path = rel.generic_string();
  }
  std::string uri;
  for (unsigned char c : path) {
    if (std::isalnum(c) || std::strchr("-._~/!$&'()*+,;=:@", c) != nullptr) {
      uri += static_cast<char>(c);
    } else {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", c);
      uri += buf;
    }
  }
  return uri;
}

}  // namespace

Glb parseGlb(std::string_view bytes, std::string_view sourceName) {
  const std::string where = "formats: " + std::string(sourceName) + ": ";
  if (bytes.size() < 20) throw InputError(where + "too short for a .glb (" + std::to_string(bytes.size()) + " bytes)");
  if (readU32(bytes, 0) != kGlbMagic) throw InputError(where + "not a binary glTF (.glb): bad magic; export your rig as glTF Binary");
  if (readU32(bytes, 4) != 2) throw InputError(where + "glTF version " + std::to_string(readU32(bytes, 4)) + " is not 2");
  const std::uint32_t length = readU32(bytes, 8);
  if (length > bytes.size()) throw InputError(where + "header says " + std::to_string(length) + " bytes, file has " + std::to_string(bytes.size()) + " (truncated?)");
  Glb glb;
  size_t at = 12;
  bool sawJson = false;
  while (at + 8 <= length) {
    const std::uint32_t chunkLength = readU32(bytes, at);
    const std::uint32_t type = readU32(bytes, at + 4);
    if (at + 8 + chunkLength > length) throw InputError(where + "chunk at byte " + std::to_string(at) + " runs past the end");
    const std::string_view data = bytes.substr(at + 8, chunkLength);
    if (type == kChunkJson) {
      try {
        glb.json = json::parse(data);
      } catch (const json::exception& e) {
        throw InputError(where + "JSON chunk does not parse: " + e.what());
      }
      sawJson = true;
    } else if (type == kChunkBin && glb.bin.empty()) {
      glb.bin = std::string(data);
    }
    at += 8 + chunkLength;
  }
  if (!sawJson) throw InputError(where + "no JSON chunk");
  return glb;
}

std::string serializeGlb(const Glb& glb) {
  std::string jsonText = glb.json.dump();
  while (jsonText.size() % 4 != 0) jsonText.push_back(' ');
  std::string bin = glb.bin;
  while (bin.size() % 4 != 0) bin.push_back('\0');
  std::string out;
  const size_t total = 12 + 8 + jsonText.size() + (bin.empty() ? 0 : 8 + bin.size());
  appendU32(out, kGlbMagic);
  appendU32(out, 2);
  appendU32(out, static_cast<std::uint32_t>(total));
  appendU32(out, static_cast<std::uint32_t>(jsonText.size()));
  appendU32(out, kChunkJson);
  out += jsonText;
  if (!bin.empty()) {
    appendU32(out, static_cast<std::uint32_t>(bin.size()));
    appendU32(out, kChunkBin);
    out += bin;
  }
  return out;
}

Glb demoHeadGlb(const HeadMesh& head, const core::Animation& animation, const std::string& audioUri) {
  Glb glb;
  json& g = glb.json;
  g["asset"] = {{"version", "2.0"}, {"generator", "Speak U2 0.1.0 demo head"}};
  setAudio(g, audioUri);
  g["scene"] = 0;
  g["scenes"] = {{{"name", "Speak U2"}, {"nodes", {0}}}};
  g["nodes"] = {{{"name", "SpeakU2Head"}, {"mesh", 0}}};
  g["materials"] = {{{"name", "face"},
                     {"pbrMetallicRoughness",
                      {{"baseColorFactor", {1.0, 1.0, 1.0, 1.0}}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.55}}},
                     {"doubleSided", true}}};
  g["buffers"] = json::array({json::object()});
  BufferWriter w(g, glb.bin);
  json primitives = json::array();
  for (const auto& part : head.parts) {
    json prim;
    prim["attributes"] = {{"POSITION", w.vec3(part.positions, true)},
                          {"NORMAL", w.vec3(part.normals, false)},
                          {"COLOR_0", w.vec3(part.colors, false)}};
    prim["indices"] = w.indices(part.indices);
    prim["material"] = 0;
    prim["mode"] = 4;
    json targets = json::array();
    for (size_t t = 0; t < head.targetNames.size(); ++t) {
      targets.push_back({{"POSITION", w.vec3Sparse(part.targetPositions[t])},
                         {"NORMAL", w.vec3Sparse(part.targetNormals[t])}});
    }
    if (!targets.empty()) prim["targets"] = targets;
    prim["extras"] = {{"part", part.name}};
    primitives.push_back(prim);
  }
  json mesh = {{"name", "SpeakU2Head"}, {"primitives", primitives}};
  if (!head.targetNames.empty()) {
    mesh["weights"] = std::vector<double>(head.targetNames.size(), 0.0);
    mesh["extras"] = {{"targetNames", head.targetNames}};
  }
  g["meshes"] = {mesh};
  if (!head.targetNames.empty()) addWeightsAnimation(g, glb.bin, 0, head.targetNames, animation);
  g["buffers"][0]["byteLength"] = glb.bin.size();
  return glb;
}

namespace {

struct RigMesh {
  int mesh = -1;
  int node = -1;
  std::vector<std::string> names;  ///< its extras.targetNames
};

// The mesh a user's rig is animated through (the first with morph targets and targetNames), its
// node, and that the file holds its own buffer; `where` starts every message.
RigMesh findRigMesh(const json& g, const std::string& where) {
  RigMesh rig;
  if (g.contains("meshes")) {
    for (size_t m = 0; m < g["meshes"].size() && rig.mesh < 0; ++m) {
      const json& mesh = g["meshes"][m];
      const bool hasTargets = mesh.contains("primitives") && !mesh["primitives"].empty() &&
                              mesh["primitives"][0].contains("targets");
      if (hasTargets && mesh.contains("extras") && mesh["extras"].contains("targetNames")) {
        rig.mesh = static_cast<int>(m);
        rig.names = mesh["extras"]["targetNames"].get<std::vector<std::string>>();
      }
    }
  }
  if (rig.mesh < 0) {
    throw InputError(where + "no mesh with morph targets and extras.targetNames; export the rig "
                     "with shape keys (Blender: glTF export, Shape Keys on)");
  }
  for (size_t n = 0; g.contains("nodes") && n < g["nodes"].size(); ++n) {
    if (g["nodes"][n].value("mesh", -1) == rig.mesh) {
      rig.node = static_cast<int>(n);
      break;
    }
  }
  if (rig.node < 0) throw InputError(where + "mesh " + std::to_string(rig.mesh) + " is used by no node");
  if (g.contains("buffers") && !g["buffers"].empty() && g["buffers"][0].contains("uri")) {
    throw InputError(where + "buffer 0 is an external file; export the rig as one .glb");
  }
  return rig;
}

void checkRigHas(const RigMesh& rig, const std::string& target, const std::string& where) {
  if (std::find(rig.names.begin(), rig.names.end(), target) != rig.names.end()) return;
  throw InputError(where + "the rig has no morph target '" + target + "'; its targets: " + core::joined(rig.names, ", ") +
                   " (write a map file naming these, see docs/rigs.md)");
}

}  // namespace

constexpr const char* kNotGltfJson = "its glTF JSON does not have the types glTF 2.0 gives its fields (";

void checkRigGlb(const std::filesystem::path& rig, const std::vector<std::string>& targets,
                 std::string_view what) {
  const std::string where = std::string(what) + ": ";
  try {
    const RigMesh mesh = findRigMesh(parseGlb(core::readBinaryFile(rig), rig.string()).json, where);
    for (const auto& t : targets) checkRigHas(mesh, t, where);
  } catch (const json::exception& e) {
    throw InputError(where + kNotGltfJson + e.what() + "); export the rig from Blender or Maya again");
  }
}

Glb animateUserGlb(Glb glb, const core::Animation& animation, const std::string& audioUri,
                   std::string_view sourceName) {
  const std::string where = "formats: " + std::string(sourceName) + ": ";
  // A field of another JSON type than glTF gives it ("mesh": "0") made nlohmann's type_error
  // escape as an internal error (found by fuzz_glb): it is bad input naming the rig.
  try {
    json& g = glb.json;
    const RigMesh rig = findRigMesh(g, where);
    for (const auto& t : animation.tracks) checkRigHas(rig, t.target, where);
    if (!g.contains("buffers") || g["buffers"].empty()) g["buffers"] = json::array({json::object()});
    addWeightsAnimation(g, glb.bin, rig.node, rig.names, animation);
    g["buffers"][0]["byteLength"] = glb.bin.size();
    setAudio(g, audioUri);
  } catch (const json::exception& e) {
    throw InputError(where + kNotGltfJson + e.what() + "); export the rig from Blender or Maya again");
  }
  return glb;
}

namespace {

/// The demo head formatGlb animates for `context`: one morph target per viseme track (and
/// whatever expression targets the head itself has).
HeadMesh demoHeadFor(const ExportContext& context) {
  std::vector<std::string> names;
  std::vector<HeadPose> poses;
  if (context.animation.tracks.empty()) {
    const auto schema = core::loadSchema("sixteen");
    return buildDemoHead(schema, core::defaultTargetMap(schema));
  }
  const auto groupPoses = schemaPoses(context.schema);
  const auto& expressions = headExpressionTargets();
  for (const auto& track : context.animation.tracks) {
    // An expression track animates one of the targets every demo head has after its visemes.
    if (std::find(expressions.begin(), expressions.end(), track.target) != expressions.end()) continue;
    size_t g = 0;
    while (g < context.schema.groups.size() && context.schema.groups[g].name != track.group) ++g;
    if (g == context.schema.groups.size()) {
      const auto& t = context.targets.targets;
      g = static_cast<size_t>(std::find(t.begin(), t.end(), track.target) - t.begin());
    }
    if (g >= groupPoses.size()) {
      throw InvalidArgument("formats: glb: track '" + track.target + "' (group '" + track.group +
                            "') is not a group of schema " + context.schema.name);
    }
    names.push_back(track.target);
    poses.push_back(groupPoses[g]);
  }
  return buildDemoHead(names, poses);
}

}  // namespace

std::string formatGlb(const ExportContext& context) {
  const std::string audio = audioUriOf(context);
  if (context.rigGlb) {
    const std::string bytes = core::readBinaryFile(*context.rigGlb);
    const std::string source = context.rigGlb->string();
    return serializeGlb(animateUserGlb(parseGlb(bytes, source), context.animation, audio, source));
  }
  return serializeGlb(demoHeadGlb(demoHeadFor(context), context.animation, audio));
}

std::vector<std::string> glbTargetNames(const ExportContext& context) {
  if (!context.rigGlb) return demoHeadFor(context).targetNames;
  const std::string where = "formats: " + context.rigGlb->string() + ": ";
  try {
    return findRigMesh(parseGlb(core::readBinaryFile(*context.rigGlb), context.rigGlb->string()).json, where).names;
  } catch (const json::exception& e) {
    throw InputError(where + kNotGltfJson + e.what() + "); export the rig from Blender or Maya again");
  }
}

}  // namespace speaku2::formats
