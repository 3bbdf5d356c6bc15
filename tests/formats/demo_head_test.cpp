// The generated demo head: parts, one morph target per viseme group, and poses that make each
// group's mouth shape (closed lips for m/b/p, lower lip to upper teeth for f/v, rounded for w/oo,
// open jaw for aa, tongue tip up for l/t/d/n, tongue between the teeth for th), measured on the
// geometry in millimetres.
#include "speaku2/formats/demo_head.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <tuple>
#include <vector>

#include "speaku2/core/error.hpp"
#include "speaku2/core/keyframe.hpp"
#include "speaku2/core/phoneme.hpp"

namespace speaku2::formats {
namespace {

using P3 = std::array<float, 3>;
constexpr double kMm = 1e-3;

class DemoHeadTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    schema_ = core::loadSchema("sixteen");
    head_ = buildDemoHead(schema_, core::defaultTargetMap(schema_));
  }
  static const HeadPart& part(const std::string& name) {
    for (const auto& p : head_.parts) {
      if (p.name == name) return p;
    }
    throw std::runtime_error("no part " + name);
  }
  static size_t target(const std::string& name) {
    for (size_t i = 0; i < head_.targetNames.size(); ++i) {
      if (head_.targetNames[i] == name) return i;
    }
    throw std::runtime_error("no target " + name);
  }
  // Vertex i of `p` posed fully with target t (t = npos: rest).
  static P3 posed(const HeadPart& p, size_t i, size_t t) {
    P3 v = p.positions[i];
    if (t != std::string::npos) {
      for (int k = 0; k < 3; ++k) v[k] += p.targetPositions[t][i][k];
    }
    return v;
  }
  // Extreme coordinate `axis` over part vertices (max if `wantMax`), optionally filtered.
  template <class F>
  static double extreme(const HeadPart& p, size_t t, int axis, bool wantMax, F keep) {
    double best = wantMax ? -1e9 : 1e9;
    for (size_t i = 0; i < p.positions.size(); ++i) {
      if (!keep(p.positions[i])) continue;
      const double c = posed(p, i, t)[axis];
      best = wantMax ? std::max(best, c) : std::min(best, c);
    }
    return best;
  }
  static double chinY(size_t t) {
    return extreme(part("skin"), t, 1, false, [](const P3& r) { return std::abs(r[0]) < 0.005 && r[2] > 0.03; });
  }
  // Upper teeth: the first half of the teeth part (the upper row is built first).
  static bool isUpperTooth(size_t i) { return i < part("teeth").positions.size() / 2; }
  // Smallest distance from a lower-lip vertex (rest: below the mouth, in front of the teeth,
  // near the midline) to an upper-tooth vertex, with target t.
  static double lowerLipToUpperTeeth(size_t t) {
    const auto& skin = part("skin");
    const auto& teeth = part("teeth");
    double front = -1e9, edgeY = 1e9;
    for (size_t i = 0; i < teeth.positions.size(); ++i) {
      if (!isUpperTooth(i)) continue;
      front = std::max(front, double(teeth.positions[i][2]));
      edgeY = std::min(edgeY, double(teeth.positions[i][1]));
    }
    double best = 1e9;
    for (size_t i = 0; i < skin.positions.size(); ++i) {
      const P3& r = skin.positions[i];
      if (std::abs(r[0]) > 0.008 || r[1] > edgeY || r[1] < edgeY - 0.015 || r[2] < front - 0.002) continue;
      const P3 s = posed(skin, i, t);
      for (size_t j = 0; j < teeth.positions.size(); ++j) {
        if (!isUpperTooth(j)) continue;
        const P3& u = teeth.positions[j];
        best = std::min(best, double(std::hypot(s[0] - u[0], s[1] - u[1], s[2] - u[2])));
      }
    }
    return best;
  }
  // Vertical opening of the lips on the midline (|x| < 2 mm, in front of the teeth) with the
  // targets blended at `weights` (one per target), as a frame of an animation poses the head:
  // the lowest point of the upper lip minus the highest point of the lower lip. Lower-lip
  // vertices are the ones the jaw carries (they drop more than 2 mm in the AA pose).
  static double lipGapBlended(const std::vector<double>& weights) {
    const auto& skin = part("skin");
    const auto& teeth = part("teeth");
    double front = -1e9;
    for (const auto& p : teeth.positions) front = std::max(front, double(p[2]));
    const size_t aa = target("AA");
    double upperLow = 1e9, lowerHigh = -1e9;
    for (size_t i = 0; i < skin.positions.size(); ++i) {
      const P3& r = skin.positions[i];
      if (std::abs(r[0]) > 0.002 || r[2] < front) continue;
      const bool lower = skin.targetPositions[aa][i][1] < -0.002;
      double y = r[1];
      for (size_t t = 0; t < weights.size(); ++t) y += weights[t] * skin.targetPositions[t][i][1];
      if (lower) lowerHigh = std::max(lowerHigh, y);
      else upperLow = std::min(upperLow, y);
    }
    return upperLow - lowerHigh;
  }
  // Vertical opening of the lips on the midline (|x| < 2 mm, in front of the teeth): the lowest
  // point of the upper lip minus the highest point of the lower lip, with target t fully on
  // (npos: rest).
  static double lipGap(size_t t) {
    std::vector<double> weights(head_.targetNames.size(), 0.0);
    if (t != std::string::npos) weights[t] = 1.0;
    return lipGapBlended(weights);
  }
  // Highest point of the tongue's front (rest: within 8 mm of its tip) with target t.
  static double tongueTipY(size_t t) {
    const auto& tongue = part("tongue");
    double tipZ = -1e9;
    for (const auto& p : tongue.positions) tipZ = std::max(tipZ, double(p[2]));
    return extreme(tongue, t, 1, true, [tipZ](const P3& r) { return r[2] > tipZ - 0.008; });
  }
  // Mean x movement of the mouth corners toward the midline (positive = narrower).
  static double cornerInward(size_t t) {
    const auto& skin = part("skin");
    double sum = 0.0;
    int n = 0;
    for (size_t i = 0; i < skin.positions.size(); ++i) {
      const P3& r = skin.positions[i];
      if (std::abs(std::abs(r[0]) - 0.023) > 0.003 || r[2] < 0.07 || r[1] > -0.03 || r[1] < -0.05) continue;
      sum += (r[0] > 0 ? -1.0 : 1.0) * skin.targetPositions[t][i][0];
      ++n;
    }
    return n ? sum / n : 0.0;
  }
  static core::VisemeSchema schema_;
  static HeadMesh head_;
};
core::VisemeSchema DemoHeadTest::schema_;
HeadMesh DemoHeadTest::head_;

// The expression targets every demo head has after its visemes (shared with the exporters,
// which find them by name).
const std::vector<std::string> kExpressionTargets = {
    "browInnerUp",     "browDownLeft",    "browDownRight",    "browOuterUpLeft", "browOuterUpRight",
    "eyeBlinkLeft",    "eyeBlinkRight",   "eyeWideLeft",      "eyeWideRight",    "eyeSquintLeft",
    "eyeSquintRight",  "cheekSquintLeft", "cheekSquintRight", "mouthSmileLeft",  "mouthSmileRight",
    "mouthFrownLeft",  "mouthFrownRight", "noseSneerLeft",    "noseSneerRight"};
constexpr size_t kVisemes = 16;

TEST_F(DemoHeadTest, PartsAndOneTargetPerGroupThenTheExpressions) {
  ASSERT_EQ(head_.targetNames.size(), kVisemes + kExpressionTargets.size());
  EXPECT_EQ(head_.targetNames.front(), "MPB");
  EXPECT_EQ(std::vector<std::string>(head_.targetNames.begin() + kVisemes, head_.targetNames.end()),
            kExpressionTargets);
  EXPECT_EQ(headExpressionTargets(), kExpressionTargets);
  ASSERT_EQ(head_.parts.size(), 4u);
  for (const auto& p : head_.parts) {
    EXPECT_EQ(p.normals.size(), p.positions.size()) << p.name;
    EXPECT_EQ(p.colors.size(), p.positions.size()) << p.name;
    EXPECT_EQ(p.indices.size() % 3, 0u);
    for (unsigned i : p.indices) ASSERT_LT(i, p.positions.size()) << p.name;
    ASSERT_EQ(p.targetPositions.size(), head_.targetNames.size());
  }
  EXPECT_GT(part("skin").positions.size(), 3000u);  // smooth, not a box
}

TEST_F(DemoHeadTest, EveryVisemeMovesTheMouthAndNeverTheEyes) {
  for (size_t t = 0; t < kVisemes; ++t) {
    double skinMax = 0.0, eyeMax = 0.0;
    for (const auto& d : part("skin").targetPositions[t]) skinMax = std::max(skinMax, double(std::hypot(d[0], d[1], d[2])));
    for (const auto& d : part("eyes").targetPositions[t]) eyeMax = std::max(eyeMax, double(std::hypot(d[0], d[1], d[2])));
    EXPECT_GT(skinMax, 1.0 * kMm) << head_.targetNames[t];
    EXPECT_EQ(eyeMax, 0.0) << head_.targetNames[t];  // exactly: the eyes have no deltas
  }
}

TEST_F(DemoHeadTest, RestLipsAreLightlyClosedAndMpbPressesThem) {
  EXPECT_LT(lipGap(std::string::npos), 3.0 * kMm);
  EXPECT_LT(lipGap(target("MPB")), 1.5 * kMm);
  EXPECT_LT(std::abs(chinY(target("MPB")) - chinY(std::string::npos)), 1.0 * kMm);  // jaw shut
}

// The natural strategy's closures seal the demo head's lips: "a map, pop" with the aligner's
// kind of phone times; at each bilabial's closure frame the lip gap is as closed as the MPB pose
// itself, and between them the vowels open the mouth.
TEST_F(DemoHeadTest, NaturalClosuresSealTheLips) {
  core::TimingChart chart;
  std::vector<core::Pronunciation> prons;
  const std::vector<std::vector<std::tuple<const char*, double, double>>> words = {
      {{"AH", 0.30, 0.38}},
      {{"M", 0.38, 0.45}, {"AE", 0.45, 0.60}, {"P", 0.60, 0.68}},
      {{"P", 0.68, 0.74}, {"AA", 0.74, 0.90}, {"P", 0.90, 0.98}}};
  for (const auto& w : words) {
    core::Pronunciation p;
    for (const auto& [ph, a, b] : w) {
      chart.phones.push_back({ph, a, b, int(chart.words.size()), 1.0});
      p.slots.push_back({*core::phonemeFromArpabet(ph), false});
    }
    chart.words.push_back({"w", std::get<1>(w.front()), std::get<2>(w.back())});
    prons.push_back(p);
  }
  const auto anim = core::makeKeyframeStrategy("natural")->animate(chart, prons, schema_,
                                                                    core::defaultTargetMap(schema_), {});
  const auto weightsAt = [&](double frame) {
    std::vector<double> w;
    for (const auto& name : head_.targetNames) {
      for (const auto& t : anim.tracks) {
        if (t.target == name) w.push_back(t.valueAt(frame));
      }
    }
    return w;
  };
  const size_t mpb = target("MPB");
  for (const auto& p : chart.phones) {
    if (p.phone != "M" && p.phone != "P") continue;
    double bestGap = 1e9;
    for (int f = int(std::floor(p.startSec * 24)) - 1; f <= int(std::ceil(p.endSec * 24)) + 1; ++f) {
      bestGap = std::min(bestGap, lipGapBlended(weightsAt(f)));
    }
    EXPECT_LT(bestGap, lipGap(mpb) + 0.75 * kMm) << p.phone << " at " << p.startSec;
    EXPECT_LT(bestGap, 1.0 * kMm) << p.phone << " at " << p.startSec;
  }
  EXPECT_GT(lipGapBlended(weightsAt(0.82 * 24)), 6.0 * kMm);  // the AA of "pop" opens
}

TEST_F(DemoHeadTest, AaOpensTheJawAndTheLips) {
  EXPECT_LT(chinY(target("AA")), chinY(std::string::npos) - 10.0 * kMm);
  EXPECT_GT(lipGap(target("AA")), 12.0 * kMm);
  EXPECT_GT(lipGap(target("AA")), lipGap(target("EH")));
  EXPECT_GT(lipGap(target("EH")), lipGap(target("IY")));
}

TEST_F(DemoHeadTest, FvBringsTheLowerLipToTheUpperTeeth) {
  EXPECT_LT(lowerLipToUpperTeeth(target("FV")), 2.5 * kMm);
  EXPECT_LT(lowerLipToUpperTeeth(target("FV")), lowerLipToUpperTeeth(std::string::npos) - 1.0 * kMm);
}

TEST_F(DemoHeadTest, OwRoundsTheLipsAndIyWidensThem) {
  EXPECT_GT(cornerInward(target("OW")), 3.0 * kMm);
  EXPECT_GT(cornerInward(target("UHER")), 2.0 * kMm);
  EXPECT_LT(cornerInward(target("IY")), -1.5 * kMm);
  EXPECT_GT(lipGap(target("OW")), 3.0 * kMm);  // an opening, not closed lips
}

TEST_F(DemoHeadTest, TongueTipUpForLtdAndBetweenTheTeethForTh) {
  const auto& tongue = part("tongue");
  const auto& teeth = part("teeth");
  auto all = [](const P3&) { return true; };
  double upperFront = -1e9, lowerFront = -1e9, upperEdge = 1e9;
  for (size_t i = 0; i < teeth.positions.size(); ++i) {
    const double z = teeth.positions[i][2];
    if (isUpperTooth(i)) {
      upperFront = std::max(upperFront, z);
      upperEdge = std::min(upperEdge, double(teeth.positions[i][1]));
    } else {
      lowerFront = std::max(lowerFront, z);
    }
  }
  const double restTip = tongueTipY(std::string::npos);
  EXPECT_GT(tongueTipY(target("LTD")), restTip + 6.0 * kMm);
  EXPECT_GT(tongueTipY(target("N")), restTip + 5.0 * kMm);
  EXPECT_GT(tongueTipY(target("LTD")), upperEdge);  // up behind the upper teeth
  EXPECT_GT(extreme(tongue, target("TH"), 2, true, all), upperFront);  // out past the incisors
  EXPECT_LT(extreme(tongue, target("AA"), 2, true, all), lowerFront);  // inside otherwise
}

TEST(DemoHead, TenGroupSchemaAndSizeMismatch) {
  const auto ten = core::loadSchema("ten");
  const auto head = buildDemoHead(ten, core::defaultTargetMap(ten));
  EXPECT_EQ(head.targetNames.size(), 10u + kExpressionTargets.size());
  EXPECT_EQ(head.targetNames[10], "browInnerUp");
  EXPECT_THROW(buildDemoHead({"a", "b"}, {HeadPose{}}), InvalidArgument);
  EXPECT_THROW(HeadPose{}.get("smile"), InvalidArgument);
  try {
    buildDemoHead({"eyeBlinkLeft"}, {HeadPose{}});
    FAIL() << "a viseme target named as an expression target";
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "formats: demo head: viseme target 'eyeBlinkLeft' has the name of one of "
                           "the head's expression targets; map the viseme to another name");
  }
}

}  // namespace
}  // namespace speaku2::formats
