// The demo head's expression targets (ARKit names, after the visemes), measured on the geometry
// in millimetres: each moves only its region of the face and only its side, moves it the way
// ARKit's blendshape of that name does, the blinks close the lids, and each Left target is the
// mirror image of its Right twin.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numeric>
#include <string>
#include <vector>

#include "speaku2/core/viseme_schema.hpp"
#include "speaku2/formats/demo_head.hpp"

namespace speaku2::formats {
namespace {

using P3 = std::array<float, 3>;
constexpr double kMm = 1e-3;
constexpr double kMidlineM = 0.003;  // one-sided targets blend into the other side this far

class DemoHeadExpressionTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const auto schema = core::loadSchema("sixteen");
    head_ = buildDemoHead(schema, core::defaultTargetMap(schema));
    findLids();
    const auto& eyes = part("eyes");
    P3 sum{0, 0, 0};
    int n = 0;
    for (const auto& p : eyes.positions) {
      if (p[0] <= 0) continue;
      for (int k = 0; k < 3; ++k) sum[k] += p[k];
      ++n;
    }
    for (int k = 0; k < 3; ++k) leftEye_[k] = sum[k] / static_cast<float>(n);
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
  static double length(const P3& d) { return std::hypot(d[0], d[1], d[2]); }

  // The lids are the skin part's small connected pieces (the face is one big sheet) near the
  // eyes (the others, higher up, are the brows): upper or lower by their centroid against the
  // eye's centre, left (+x) or right.
  static void findLids() {
    const auto& skin = part("skin");
    std::vector<size_t> parent(skin.positions.size());
    std::iota(parent.begin(), parent.end(), 0);
    auto root = [&](size_t i) {
      while (parent[i] != i) i = parent[i] = parent[parent[i]];
      return i;
    };
    for (size_t i = 0; i + 2 < skin.indices.size(); i += 3) {
      for (int k = 1; k < 3; ++k) parent[root(skin.indices[i + k])] = root(skin.indices[i]);
    }
    std::map<size_t, std::vector<size_t>> pieces;
    for (size_t i = 0; i < skin.positions.size(); ++i) pieces[root(i)].push_back(i);
    lidOf_.assign(skin.positions.size(), -1);
    for (const auto& [r, verts] : pieces) {
      if (verts.size() > skin.positions.size() / 4) continue;  // the face
      double x = 0, y = 0;
      for (size_t i : verts) x += skin.positions[i][0], y += skin.positions[i][1];
      x /= static_cast<double>(verts.size()), y /= static_cast<double>(verts.size());
      if (y > 0.040) {  // a brow
        ++brows_;
        continue;
      }
      const int id = (x > 0 ? 0 : 2) + (y > 0.026 ? 0 : 1);  // left upper, left lower, right ...
      for (size_t i : verts) lidOf_[i] = id;
    }
  }
  static bool isLid(size_t i) { return lidOf_[i] >= 0; }
  static bool isUpperLid(size_t i) { return lidOf_[i] == 0 || lidOf_[i] == 2; }
  static bool isLowerLid(size_t i) { return lidOf_[i] == 1 || lidOf_[i] == 3; }

  // The lids' opening on the vertical through the eye's centre (side +1 left, -1 right) with
  // target t at weight w: the upper lid's lowest point minus the lower lid's highest, in front.
  static double lidGap(double side, size_t t, double w) {
    const auto& skin = part("skin");
    double upperLow = 1e9, lowerHigh = -1e9;
    for (size_t i = 0; i < skin.positions.size(); ++i) {
      const P3& r = skin.positions[i];
      if (!isLid(i) || std::abs(r[0] - side * leftEye_[0]) > 1.0 * kMm || r[2] < leftEye_[2]) continue;
      const double y = r[1] + (t == std::string::npos ? 0.0 : w * skin.targetPositions[t][i][1]);
      if (isUpperLid(i)) upperLow = std::min(upperLow, y);
      else lowerHigh = std::max(lowerHigh, y);
    }
    return upperLow - lowerHigh;
  }
  static double restGap(double side) { return lidGap(side, std::string::npos, 0.0); }

  // Mean displacement of the left-side face vertices whose rest position passes `keep`.
  template <class F>
  static P3 meanDelta(size_t t, F keep) {
    const auto& skin = part("skin");
    P3 sum{0, 0, 0};
    int n = 0;
    for (size_t i = 0; i < skin.positions.size(); ++i) {
      if (isLid(i) || !keep(skin.positions[i])) continue;
      for (int k = 0; k < 3; ++k) sum[k] += skin.targetPositions[t][i][k];
      ++n;
    }
    EXPECT_GT(n, 0) << head_.targetNames[t];
    for (auto& c : sum) c /= static_cast<float>(std::max(n, 1));
    return sum;
  }
  // Rest-position filters on the face's left side (head coordinates, metres).
  static bool innerBrow(const P3& r) { return r[0] > 0.014 && r[0] < 0.022 && r[1] > 0.045 && r[1] < 0.053 && r[2] > 0.05; }
  static bool outerBrow(const P3& r) { return r[0] > 0.040 && r[0] < 0.048 && r[1] > 0.045 && r[1] < 0.053 && r[2] > 0.03; }
  static bool mouthCorner(const P3& r) {
    return std::hypot(r[0] - 0.023, r[1] + 0.040) < 0.003 && r[2] > 0.075;
  }
  static bool noseWing(const P3& r) { return r[0] > 0.008 && r[0] < 0.016 && r[1] > -0.018 && r[1] < -0.010 && r[2] > 0.08; }
  static bool cheek(const P3& r) { return r[0] > 0.034 && r[0] < 0.046 && r[1] > -0.012 && r[1] < 0.0 && r[2] > 0.05; }

  static HeadMesh head_;
  static int brows_;
  static std::vector<int> lidOf_;
  static P3 leftEye_;
};
HeadMesh DemoHeadExpressionTest::head_;
int DemoHeadExpressionTest::brows_ = 0;
std::vector<int> DemoHeadExpressionTest::lidOf_;
P3 DemoHeadExpressionTest::leftEye_;

TEST_F(DemoHeadExpressionTest, TwoBrowsAndFourLidsCoverTheEyesOpenAtRest) {
  EXPECT_EQ(brows_, 2);
  int lids[4] = {0, 0, 0, 0};
  for (int id : lidOf_) {
    if (id >= 0) ++lids[id];
  }
  for (int n : lids) EXPECT_GT(n, 50);
  EXPECT_GT(restGap(1), 9.0 * kMm);  // the iris (10 mm across) shows
  EXPECT_LT(restGap(1), 12.5 * kMm);
  EXPECT_NEAR(restGap(-1), restGap(1), 1e-6);
}

TEST_F(DemoHeadExpressionTest, BlinksCloseTheLidsOneEyeAtATime) {
  for (const auto& [name, side] : {std::pair<const char*, double>{"eyeBlinkLeft", 1}, {"eyeBlinkRight", -1}}) {
    const size_t t = target(name);
    EXPECT_LT(lidGap(side, t, 1.0), 0.3 * kMm) << name;   // closed: the upper lid meets the lower
    EXPECT_GT(lidGap(side, t, 1.0), -1.0 * kMm) << name;  // and does not pass it by more than 1 mm
    EXPECT_NEAR(lidGap(side, t, 0.5), 0.5 * restGap(side), 1.0 * kMm) << name;  // half way
    EXPECT_EQ(lidGap(-side, t, 1.0), restGap(-side)) << name;  // the other eye stays open
  }
}

TEST_F(DemoHeadExpressionTest, WideOpensTheLidsAndSquintNarrowsThemFromBelow) {
  EXPECT_GT(lidGap(1, target("eyeWideLeft"), 1.0), restGap(1) + 3.0 * kMm);
  EXPECT_LT(lidGap(1, target("eyeSquintLeft"), 1.0), restGap(1) - 3.0 * kMm);
  // From below: the upper lid does not move.
  const auto& skin = part("skin");
  const size_t squint = target("eyeSquintLeft");
  for (size_t i = 0; i < skin.positions.size(); ++i) {
    if (isUpperLid(i)) {
      ASSERT_EQ(length(skin.targetPositions[squint][i]), 0.0);
    }
  }
}

TEST_F(DemoHeadExpressionTest, BrowsRiseAtTheirInnerOrOuterEndsAndLowerTowardTheMiddle) {
  const P3 innerUp = meanDelta(target("browInnerUp"), innerBrow);
  EXPECT_GT(innerUp[1], 6.0 * kMm);
  EXPECT_LT(meanDelta(target("browInnerUp"), outerBrow)[1], 1.0 * kMm);
  EXPECT_GT(meanDelta(target("browOuterUpLeft"), outerBrow)[1], 6.0 * kMm);
  EXPECT_LT(meanDelta(target("browOuterUpLeft"), innerBrow)[1], 1.0 * kMm);
  const P3 down = meanDelta(target("browDownLeft"), innerBrow);
  EXPECT_LT(down[1], -4.0 * kMm);
  EXPECT_LT(down[0], -1.0 * kMm);  // knit: toward the midline
  EXPECT_LT(meanDelta(target("browDownLeft"), outerBrow)[1], -1.0 * kMm);
}

TEST_F(DemoHeadExpressionTest, MouthCornersCheeksAndNoseMoveAsTheirNamesSay) {
  const P3 smile = meanDelta(target("mouthSmileLeft"), mouthCorner);
  EXPECT_GT(smile[1], 4.0 * kMm);  // up
  EXPECT_GT(smile[0], 2.5 * kMm);  // and out
  EXPECT_LT(meanDelta(target("mouthFrownLeft"), mouthCorner)[1], -4.0 * kMm);
  EXPECT_GT(meanDelta(target("cheekSquintLeft"), cheek)[1], 2.5 * kMm);
  EXPECT_GT(meanDelta(target("noseSneerLeft"), noseWing)[1], 2.5 * kMm);
}

// Where each target may move vertices (rest positions, the face's left side or both); nothing
// outside, and at least minMoveMm somewhere inside. The teeth, tongue and eyeballs never move.
enum class Region { Brows, UpperLid, LowerLid, Cheek, Corner, Nose };
struct RegionCase {
  const char* target;
  Region region;
  double minMoveMm;
};

class ExpressionRegionTest : public DemoHeadExpressionTest,
                             public ::testing::WithParamInterface<RegionCase> {
 protected:
  static bool inRegion(Region region, size_t i, const P3& r) {
    const double ax = std::abs(r[0]), y = r[1], eyeY = leftEye_[1];
    const bool face = !isLid(i);
    switch (region) {
      case Region::Brows: return face && y > eyeY + 0.004 && ax < 0.080;
      case Region::UpperLid: return isUpperLid(i);
      case Region::LowerLid:
        return isLowerLid(i) || (face && y > eyeY - 0.026 && y < eyeY - 0.003 &&
                                 std::abs(ax - leftEye_[0]) < 0.018);
      case Region::Cheek: return isLowerLid(i) || (face && y > -0.030 && y < 0.022 && ax > 0.014 && ax < 0.066);
      case Region::Corner: return face && y > -0.060 && y < -0.020 && ax > 0.004 && ax < 0.042;
      case Region::Nose: return face && y > -0.028 && y < 0.0 && ax < 0.024;
    }
    return false;
  }
};

TEST_P(ExpressionRegionTest, MovesOnlyItsRegionAndSide) {
  const RegionCase& c = GetParam();
  const std::string name = c.target;
  const size_t t = target(name);
  const bool left = name.size() > 4 && name.substr(name.size() - 4) == "Left";
  const bool right = name.size() > 5 && name.substr(name.size() - 5) == "Right";
  for (const char* still : {"teeth", "tongue", "eyes"}) {
    for (const auto& d : part(still).targetPositions[t]) ASSERT_EQ(length(d), 0.0) << name << " " << still;
  }
  const auto& skin = part("skin");
  double most = 0.0;
  int outside = 0, wrongSide = 0;
  for (size_t i = 0; i < skin.positions.size(); ++i) {
    const double moved = length(skin.targetPositions[t][i]);
    if (moved == 0.0) continue;
    const P3& r = skin.positions[i];
    most = std::max(most, moved);
    if (!inRegion(c.region, i, r)) ++outside;
    if ((left && r[0] < -kMidlineM) || (right && r[0] > kMidlineM)) ++wrongSide;
  }
  EXPECT_GT(most, c.minMoveMm * kMm) << name;
  EXPECT_EQ(outside, 0) << name << " moves vertices outside its region";
  EXPECT_EQ(wrongSide, 0) << name << " moves the other side of the face";
}

INSTANTIATE_TEST_SUITE_P(
    Targets, ExpressionRegionTest,
    ::testing::Values(RegionCase{"browInnerUp", Region::Brows, 7}, RegionCase{"browDownLeft", Region::Brows, 5},
                      RegionCase{"browDownRight", Region::Brows, 5}, RegionCase{"browOuterUpLeft", Region::Brows, 7},
                      RegionCase{"browOuterUpRight", Region::Brows, 7}, RegionCase{"eyeBlinkLeft", Region::UpperLid, 8},
                      RegionCase{"eyeBlinkRight", Region::UpperLid, 8}, RegionCase{"eyeWideLeft", Region::UpperLid, 3},
                      RegionCase{"eyeWideRight", Region::UpperLid, 3}, RegionCase{"eyeSquintLeft", Region::LowerLid, 4},
                      RegionCase{"eyeSquintRight", Region::LowerLid, 4}, RegionCase{"cheekSquintLeft", Region::Cheek, 3},
                      RegionCase{"cheekSquintRight", Region::Cheek, 3}, RegionCase{"mouthSmileLeft", Region::Corner, 5},
                      RegionCase{"mouthSmileRight", Region::Corner, 5}, RegionCase{"mouthFrownLeft", Region::Corner, 4},
                      RegionCase{"mouthFrownRight", Region::Corner, 4}, RegionCase{"noseSneerLeft", Region::Nose, 2.5},
                      RegionCase{"noseSneerRight", Region::Nose, 2.5}),
    [](const ::testing::TestParamInfo<RegionCase>& param) { return std::string(param.param.target); });

// Every Left target is its Right twin seen in a mirror (x -> -x), and browInnerUp its own: the
// vertex at the mirrored rest position moves by the mirrored delta.
TEST_F(DemoHeadExpressionTest, LeftAndRightAreMirrorImages) {
  for (const auto& p : head_.parts) {
    // Rest positions on a 1 um grid; the mirror of a vertex is looked up in the cells around it.
    auto cell = [](double v) { return static_cast<long>(std::lround(v * 1e6)); };
    std::map<std::array<long, 3>, size_t> at;
    for (size_t i = 0; i < p.positions.size(); ++i) {
      at[{cell(p.positions[i][0]), cell(p.positions[i][1]), cell(p.positions[i][2])}] = i;
    }
    std::vector<size_t> mirror(p.positions.size(), SIZE_MAX);
    for (size_t i = 0; i < p.positions.size(); ++i) {
      const std::array<long, 3> c = {cell(-p.positions[i][0]), cell(p.positions[i][1]), cell(p.positions[i][2])};
      for (long dx = -1; dx <= 1 && mirror[i] == SIZE_MAX; ++dx) {
        for (long dy = -1; dy <= 1 && mirror[i] == SIZE_MAX; ++dy) {
          for (long dz = -1; dz <= 1 && mirror[i] == SIZE_MAX; ++dz) {
            const auto it = at.find({c[0] + dx, c[1] + dy, c[2] + dz});
            if (it != at.end()) mirror[i] = it->second;
          }
        }
      }
      ASSERT_NE(mirror[i], SIZE_MAX) << p.name << " vertex " << i << " has no mirror image";
    }
    for (size_t t = 16; t < head_.targetNames.size(); ++t) {
      std::string twin = head_.targetNames[t];
      if (twin.size() > 4 && twin.substr(twin.size() - 4) == "Left") twin = twin.substr(0, twin.size() - 4) + "Right";
      else if (twin.size() > 5 && twin.substr(twin.size() - 5) == "Right") twin = twin.substr(0, twin.size() - 5) + "Left";
      const size_t u = target(twin);
      double worst = 0.0;
      for (size_t i = 0; i < p.positions.size(); ++i) {
        const P3& a = p.targetPositions[t][i];
        const P3& b = p.targetPositions[u][mirror[i]];
        worst = std::max({worst, std::abs(double(a[0]) + b[0]), std::abs(double(a[1]) - b[1]),
                          std::abs(double(a[2]) - b[2])});
      }
      EXPECT_LT(worst, 1e-6) << p.name << " " << head_.targetNames[t] << " vs " << twin;
    }
  }
}

}  // namespace
}  // namespace speaku2::formats
