// Smooth keys in the format exporters: the Maya .anim file (fixed tangents), the Blender
// script (Bezier handles), the glb (CUBICSPLINE), ARKit (sampled per frame) and the mouth cues
// (which do not read keys). Each output is parsed back and evaluated with its format's own
// documented maths, which must draw the engine's curve (Track::valueAt) at every frame.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <set>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/smooth_curves.hpp"
#include "export_fixture.hpp"
#include "speaku2/core/keyframe.hpp"
#include "speaku2/formats/arkit.hpp"
#include "speaku2/formats/gltf.hpp"
#include "speaku2/formats/mouth_cues.hpp"
#include "speaku2/formats/rig_scripts.hpp"

namespace speaku2::formats {
namespace {

using json = nlohmann::json;
using ::testing::HasSubstr;

/// LJ001-0002's classic keys made smooth: Catmull-Rom slopes (0 at the ends), broken tangents on
/// every third key, and every fourth key (shifted per track) left linear, so Hermite, linear and
/// mixed segments all occur on the 16-group rig.
ExportContext smoothLjContext() {
  ExportContext c = testing::ljContext();
  for (std::size_t t = 0; t < c.animation.tracks.size(); ++t) {
    auto& keys = c.animation.tracks[t].keys;
    for (std::size_t i = 0; i < keys.size(); ++i) {
      if ((t + i) % 4 == 3) continue;
      const bool inner = i > 0 && i + 1 < keys.size();
      const double slope =
          inner ? (keys[i + 1].value - keys[i - 1].value) / (keys[i + 1].frame - keys[i - 1].frame) : 0.0;
      keys[i].smooth = true;
      keys[i].inSlope = slope;
      keys[i].outSlope = i % 3 == 0 ? 0.5 * slope : slope;
    }
  }
  c.animation.strategy = "natural";
  return c;
}

/// LJ001-0002 keyed by the natural strategy (smooth keys), as `speaku2 sync` keys it.
ExportContext naturalLjContext() {
  ExportContext c = testing::ljContext();
  core::KeyframeOptions options;
  options.fps = c.fps;
  c.animation = core::makeKeyframeStrategy("natural")->animate(c.chart, c.pronunciations, c.schema,
                                                                c.targets, options);
  return c;
}

/// Worst |curve(f) - valueAt(f)| over the compared frames of every track.
template <typename Curve>
double worstDeviation(const core::Animation& a, Curve curve) {
  double worst = 0.0;
  for (std::size_t t = 0; t < a.tracks.size(); ++t) {
    for (double f : speaku2::testing::framesToCompare(a)) {
      worst = std::max(worst, std::abs(curve(t, f) - a.tracks[t].valueAt(f)));
    }
  }
  return worst;
}

// --- Maya .anim --------------------------------------------------------------------------

/// Keys of each curve of a .anim file ("ANIM file format": time value inType outType
/// tanLocked weightLocked breakdown, then angle and weight for each fixed tangent), by leaf.
std::map<std::string, std::vector<speaku2::testing::MayaKey>> animCurves(const std::string& text) {
  std::map<std::string, std::vector<speaku2::testing::MayaKey>> out;
  std::string leaf;
  bool inKeys = false;
  for (const auto& line : testing::lines(text)) {
    std::istringstream in(line);
    std::vector<std::string> tok;
    for (std::string s; in >> s;) tok.push_back(s);
    if (tok.empty()) continue;
    if (tok[0] == "anim") leaf = tok[2];
    if (tok[0] == "keys") inKeys = true;
    if (tok[0] == "}") inKeys = false;
    if (!inKeys || tok[0] == "keys") continue;
    EXPECT_EQ(tok.back().back(), ';') << line;
    tok.back().pop_back();
    speaku2::testing::MayaKey k{std::stod(tok[0]), std::stod(tok[1]), tok[2], tok[3]};
    std::size_t next = 7;
    if (k.inType == "fixed") {
      k.inAngleDeg = std::stod(tok.at(next));
      next += 2;
    }
    if (k.outType == "fixed") {
      k.outAngleDeg = std::stod(tok.at(next));
      next += 2;
    }
    EXPECT_EQ(tok.size(), next) << line;
    out[leaf].push_back(k);
  }
  return out;
}

TEST(AnimSmooth, FixedTangentAnglesDrawTheEnginesCurve) {
  double worstAll = 0.0;
  for (const auto& a : {speaku2::testing::handMadeSmoothAnimation(), speaku2::testing::handMadeSmoothAnimation(60),
                        smoothLjContext().animation, naturalLjContext().animation}) {
    const std::string text = formatMayaAnim(a);
    EXPECT_THAT(text, HasSubstr("  weighted 0;\n"));
    const auto curves = animCurves(text);
    const double worst = worstDeviation(a, [&](std::size_t t, double f) {
      const auto it = curves.find(a.tracks[t].target);
      return it == curves.end() ? 0.0 : speaku2::testing::evaluateMaya(it->second, f);
    });
    worstAll = std::max(worstAll, worst);
    // Times and values carry 6 decimals in the file.
    EXPECT_LT(worst, 2e-6);
  }
  RecordProperty("worst_deviation", speaku2::testing::scientific(worstAll));
}

TEST(AnimSmooth, SmoothKeyLineHasUnlockedFixedTangentsWithAnglesAndWeights) {
  const std::string text = formatMayaAnim(speaku2::testing::handMadeSmoothAnimation());
  // viseme1's key at 10.5 has slopes 0.2 per frame: atan(0.2) = 11.30993247 degrees.
  EXPECT_THAT(text, HasSubstr("    10.5 0.7 fixed fixed 0 1 0 11.30993247 1 11.30993247 1;\n"));
  EXPECT_THAT(text, HasSubstr("    12 0.4 linear linear 1 1 0;\n"));  // viseme3 stays linear
}

// --- Blender script ----------------------------------------------------------------------

/// The DATA JSON embedded in the Blender script.
json blenderData(const std::string& script) {
  const std::string open = "DATA = json.loads(r'''";
  const auto from = script.find(open) + open.size();
  return json::parse(script.substr(from, script.find("''')", from) - from));
}

/// A 2D cubic Bezier segment from p0 to p3 with handles p1, p2 at x = frame (x monotonic).
double bezierAt(double frame, const double p0[2], const double p1[2], const double p2[2], const double p3[2]) {
  auto at = [&](int c, double s) {
    const double r = 1 - s;
    return r * r * r * p0[c] + 3 * r * r * s * p1[c] + 3 * r * s * s * p2[c] + s * s * s * p3[c];
  };
  double lo = 0, hi = 1;
  for (int i = 0; i < 80; ++i) (at(0, (lo + hi) / 2) < frame ? lo : hi) = (lo + hi) / 2;
  return at(1, (lo + hi) / 2);
}

/// The F-curve the script makes for a target, as Blender evaluates it: a key's interpolation
/// shapes the segment after it, BEZIER through its right handle and the next key's left one.
double blenderCurve(const json& data, const std::string& target, double frame) {
  const json& keys = data["targets"][target];
  if (keys.empty()) return 0.0;
  if (frame <= keys.front()[0].get<double>()) return keys.front()[1];
  if (frame >= keys.back()[0].get<double>()) return keys.back()[1];
  std::size_t i = 0;
  while (keys[i + 1][0].get<double>() <= frame) ++i;
  const double p0[2] = {keys[i][0], keys[i][1]}, p3[2] = {keys[i + 1][0], keys[i + 1][1]};
  const bool smooth = data.contains("handles") && data["handles"].contains(target);
  if (!smooth || data["handles"][target][i][0] == "LINEAR") {
    return p0[1] + (p3[1] - p0[1]) * (frame - p0[0]) / (p3[0] - p0[0]);
  }
  const json& h0 = data["handles"][target][i];
  const json& h1 = data["handles"][target][i + 1];
  const double p1[2] = {h0[3], h0[4]}, p2[2] = {h1[1], h1[2]};
  return bezierAt(frame, p0, p1, p2, p3);
}

TEST(BlenderSmooth, BezierHandlesAtAThirdOfTheSpanDrawTheEnginesCurve) {
  ExportContext c = smoothLjContext();
  double worstAll = 0.0;
  for (const auto& a : {speaku2::testing::handMadeSmoothAnimation(), c.animation, naturalLjContext().animation}) {
    c.animation = a;
    const std::string script = formatBlenderScript(c);
    EXPECT_THAT(script, HasSubstr("point.handle_left_type = 'FREE'"));
    const json data = blenderData(script);
    EXPECT_FALSE(data["handles"].contains("viseme3")) << "a linear-only track needs no handles";
    const double worst = worstDeviation(a, [&](std::size_t t, double f) {
      return blenderCurve(data, a.tracks[t].target, f);
    });
    worstAll = std::max(worstAll, worst);
    EXPECT_LT(worst, 1e-9);
  }
  RecordProperty("worst_deviation", speaku2::testing::scientific(worstAll));
}

TEST(BlenderSmooth, LinearKeysWriteTheScriptAsBefore) {
  const std::string script = formatBlenderScript(testing::ljContext());
  EXPECT_THAT(script, ::testing::Not(HasSubstr("handles")));
  EXPECT_THAT(script, HasSubstr("point.interpolation = 'LINEAR'\n\n    if add_audio"));
}

// --- glTF CUBICSPLINE ----------------------------------------------------------------------

std::vector<float> floats(const Glb& glb, int accessor) {
  const json& a = glb.json["accessors"][accessor];
  const json& v = glb.json["bufferViews"][a["bufferView"].get<int>()];
  std::vector<float> out(a["count"].get<std::size_t>());
  std::memcpy(out.data(), glb.bin.data() + v.value("byteOffset", 0) + a.value("byteOffset", 0), out.size() * 4);
  return out;
}

/// Morph weight `w` of `n` at time `sec` of a CUBICSPLINE sampler, per glTF 2.0 Appendix C:
/// output element k holds in-tangents a_k, values v_k and out-tangents b_k (n each), and
/// p(s) = (2s³-3s²+1)v_k + td(s³-2s²+s)b_k + (-2s³+3s²)v_k+1 + td(s³-s²)a_k+1, td in seconds.
double cubicSpline(const std::vector<float>& times, const std::vector<float>& out, std::size_t n,
                   std::size_t w, double sec) {
  auto a = [&](std::size_t k) { return double(out[(3 * k) * n + w]); };
  auto v = [&](std::size_t k) { return double(out[(3 * k + 1) * n + w]); };
  auto b = [&](std::size_t k) { return double(out[(3 * k + 2) * n + w]); };
  if (sec <= times.front()) return v(0);
  if (sec >= times.back()) return v(times.size() - 1);
  std::size_t k = 0;
  while (times[k + 1] <= sec) ++k;
  const double td = double(times[k + 1]) - times[k], s = (sec - times[k]) / td, s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * v(k) + td * (s3 - 2 * s2 + s) * b(k) + (-2 * s3 + 3 * s2) * v(k + 1) +
         td * (s3 - s2) * a(k + 1);
}

class GlbSmooth : public ::testing::TestWithParam<bool> {};

TEST_P(GlbSmooth, CubicSplineSamplerDrawsTheEnginesCurve) {
  const ExportContext c = GetParam() ? naturalLjContext() : smoothLjContext();
  ASSERT_TRUE(core::hasSmoothKeys(c.animation));
  const Glb glb = parseGlb(formatGlb(c), "export");
  const json& sampler = glb.json["animations"][0]["samplers"][0];
  EXPECT_EQ(sampler["interpolation"], "CUBICSPLINE");
  const auto times = floats(glb, sampler["input"].get<int>());
  const auto out = floats(glb, sampler["output"].get<int>());
  // One weight per morph target: the tracks', then the demo head's expression targets.
  const std::size_t n = c.animation.tracks.size() + headExpressionTargets().size();
  ASSERT_EQ(out.size(), times.size() * 3 * n);
  // Every key time and every whole frame between the first and the last key is a sample time.
  std::set<double> expected;
  for (const auto& t : c.animation.tracks) {
    for (const auto& k : t.keys) expected.insert(k.frame);
  }
  for (double f = std::ceil(*expected.begin()); f <= *expected.rbegin(); f += 1.0) expected.insert(f);
  ASSERT_EQ(times.size(), expected.size());
  std::size_t i = 0;
  for (double f : expected) EXPECT_NEAR(times[i++], f / c.animation.fps, 1e-6);
  const double worst = worstDeviation(c.animation, [&](std::size_t t, double f) {
    return cubicSpline(times, out, n, t, f / c.animation.fps);
  });
  // float32 times, values and tangents.
  RecordProperty("worst_deviation", speaku2::testing::scientific(worst));
  EXPECT_LT(worst, 1e-5);
}

// false: LJ001-0002's classic keys made smooth; true: keyed by the natural strategy.
INSTANTIATE_TEST_SUITE_P(Animations, GlbSmooth, ::testing::Bool());

TEST(GlbLinear, LinearKeysStayALinearSampler) {
  const Glb glb = parseGlb(formatGlb(testing::ljContext()), "export");
  EXPECT_EQ(glb.json["animations"][0]["samplers"][0]["interpolation"], "LINEAR");
}

// --- ARKit and mouth cues ------------------------------------------------------------------

TEST(ArkitSmooth, WeightsAreTheCurveAtEveryFrame) {
  // The same curve baked to a linear key per frame gives the same file: ARKit samples the
  // curve at whole frames, smooth or not.
  const ExportContext smooth = smoothLjContext();
  ExportContext baked = smooth;
  for (auto& track : baked.animation.tracks) {
    const core::Track source = track;
    track.keys.clear();
    if (source.keys.empty()) continue;
    for (int f = 0; f <= static_cast<int>(std::ceil(baked.animation.lastFrame)); ++f) {
      track.keys.push_back({static_cast<double>(f), source.valueAt(f)});
    }
  }
  EXPECT_EQ(formatArkitCsv(smooth), formatArkitCsv(baked));
  EXPECT_EQ(formatArkitJson(smooth), formatArkitJson(baked));
  EXPECT_NE(formatArkitCsv(smooth), formatArkitCsv(testing::ljContext())) << "the smooth curve differs";
}

TEST(MouthCuesSmooth, CuesComeFromThePronunciationsNotTheKeys) {
  const ExportContext classic = testing::ljContext();
  const ExportContext smooth = smoothLjContext();
  EXPECT_EQ(formatRhubarbJson(smooth), formatRhubarbJson(classic));
  EXPECT_EQ(formatRhubarbTsv(smooth), formatRhubarbTsv(classic));
  EXPECT_EQ(formatMohoDat(smooth), formatMohoDat(classic));
}

}  // namespace
}  // namespace speaku2::formats
