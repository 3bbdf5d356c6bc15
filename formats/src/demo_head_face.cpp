#include "demo_head_face.hpp"

#include <algorithm>
#include <cmath>

namespace speaku2::formats::detail {
namespace {

using V3 = Eigen::Vector3d;
constexpr double kPi = 3.14159265358979323846;

double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// (1 - r^2)^2 inside the ellipse with radii (rx, ry) around the origin, 0 outside: smooth, and
// exactly zero away from its region. Its slope is at most 1.54 / radius, so a displacement of
// amplitude A folds no skin while A < radius / 1.54.
double bump(double dx, double dy, double rx, double ry) {
  const double r2 = (dx * dx) / (rx * rx) + (dy * dy) / (ry * ry);
  return r2 >= 1.0 ? 0.0 : (1.0 - r2) * (1.0 - r2);
}

// As bump(), but the region reaches `up` above its centre and `down` below it.
double bumpUpDown(double dx, double dy, double rx, double up, double down) {
  return bump(dx, dy, rx, dy > 0.0 ? up : down);
}

double bump3(const V3& d, const V3& r) {
  const double r2 = d.cwiseQuotient(r).squaredNorm();
  return r2 >= 1.0 ? 0.0 : (1.0 - r2) * (1.0 - r2);
}

// --- Skin regions, relative to the left eye's centre or the left mouth corner (metres) -------
// Brows sit 23 mm above the eye centre, from 15 mm (inner end) to 46 mm (outer end) from the
// midline, as the brow colour and ridge in demo_head.cpp.
constexpr double kBrowAboveEyeM = 0.023;
constexpr double kBrowInnerM = 0.017, kBrowOuterM = 0.044;  // |x| of the inner and outer motion
// Amplitudes at parameter 1, about a real face's range (brows rise ~10 mm in surprise).
constexpr double kBrowRaiseM = 0.0090;
constexpr double kBrowLowerM = 0.0080;
constexpr double kBrowKnitM = 0.0028;    // inner brows drawn toward the midline when lowered
constexpr double kCheekRaiseM = 0.0040;
constexpr double kUnderEyeRaiseM = 0.0018;
constexpr double kCornerUpM = 0.0080, kCornerOutM = 0.0040, kCornerBackM = 0.0025;
constexpr double kCornerDownM = 0.0070;
constexpr double kNoseWingRaiseM = 0.0035;
// Left and right motions blend over this distance either side of the midline, so a one-sided
// target (browDownLeft) leaves no step in the skin there.
constexpr double kMidlineM = 0.003;

// --- Lids (radians on spheres around the eye) ----------------------------------------------
constexpr double kLidHalfWidthRad = 1.5;      // lids meet at the corners, under the skin
constexpr double kUpperOpenRad = 0.36;        // upper edge above the corners: covers the iris top
constexpr double kLowerOpenRad = 0.52;        // lower edge below them: just under the iris
constexpr double kOverlapRad = 0.02;          // a closed upper lid reaches this far over the lower
constexpr double kUpperRaiseRad = 0.45;       // eyeWide: the white shows above the iris
constexpr double kLowerRaiseRad = 0.42;       // eyeSquint: the lower lid rises over the iris
constexpr double kUpperRootRad = 1.30, kLowerRootRad = -1.25;  // roots, deep under the skin
constexpr double kUpperGapM = 0.0011, kLowerGapM = 0.0007;     // lids' clearance over the eyeball
constexpr double kMarginGapM = 0.0002;                         // the curled edge's clearance
constexpr int kLidColumns = 24, kLidRows = 7;

// Elevation where the lids meet at azimuth a: the outer corner a little higher than the inner.
double cornerRad(double a) { return 0.015 + 0.065 * (a / kLidHalfWidthRad); }
// 1 in the middle of the eye, 0 at its corners: how far an edge moves at azimuth a.
double edgeShape(double a) { return std::cos(0.5 * kPi * a / kLidHalfWidthRad); }

double edgeRad(bool upper, double a, const FacePose& f, double sideWeight) {
  const double k = edgeShape(a);
  if (upper) {
    const double close = f.upperLidClose * (kUpperOpenRad + kLowerOpenRad + kOverlapRad);
    return cornerRad(a) + k * (kUpperOpenRad + sideWeight * (f.upperLidRaise * kUpperRaiseRad - close));
  }
  return cornerRad(a) - k * (kLowerOpenRad - sideWeight * f.lowerLidRaise * kLowerRaiseRad);
}

}  // namespace

V3 skinExpression(const V3& p, const FacePose& f, const Landmarks& l) {
  V3 d = V3::Zero();
  if (p.z() <= 0.02 || (f.left == 0.0 && f.right == 0.0)) return d;  // the face only
  const double front = smoothstep(0.02, 0.05, p.z());
  const double side = f.right + (f.left - f.right) * smoothstep(-kMidlineM, kMidlineM, p.x());
  const double ax = std::abs(p.x());
  const double toMid = -std::clamp(p.x() / 0.006, -1.0, 1.0);  // unit pull toward the midline
  const double outward = -toMid;
  // Brows: the forehead above follows them, the skin between brow and eye compresses.
  const double browY = p.y() - (l.eye.y() + kBrowAboveEyeM);
  const double inner = bumpUpDown(ax - kBrowInnerM, browY, 0.024, 0.032, 0.012);
  const double outer = bumpUpDown(ax - kBrowOuterM, browY, 0.022, 0.032, 0.012);
  const double whole = bumpUpDown(ax - 0.028, browY, 0.031, 0.030, 0.013);
  // Lowered brows slant down to the nose (the corrugator pulls their inner ends down and in).
  const double lowerInner = bumpUpDown(ax - 0.013, browY, 0.027, 0.030, 0.013);
  const double innerShare = 1.0 - 0.7 * smoothstep(0.015, 0.045, ax);
  d.y() += kBrowRaiseM * (f.browInnerRaise * inner + f.browOuterRaise * outer);
  d.x() += 0.0010 * f.browInnerRaise * inner * toMid;
  d.y() -= kBrowLowerM * f.browLower * (0.7 * lowerInner + 0.3 * whole);
  d.x() += kBrowKnitM * f.browLower * whole * (1.0 - smoothstep(0.02, 0.042, ax)) * toMid;
  d.z() += 0.0012 * f.browLower * whole * innerShare;
  // Cheeks up and out toward the eye; the skin under the eye with the lower lid.
  const double cheek = bump(ax - 0.040, p.y() - (l.eye.y() - 0.032), 0.022, 0.021);
  d += f.cheekRaise * cheek * V3(0.0005 * outward, kCheekRaiseM, 0.0018);
  const double underEye = bump(ax - l.eye.x(), p.y() - (l.eye.y() - 0.014), 0.016, 0.009);
  d.y() += kUnderEyeRaiseM * f.lowerLidRaise * underEye;
  // Mouth corners: a 3-D region, so the lips' lining just inside the mouth follows them.
  const double corner = bump3(V3(ax - l.corner.x(), p.y() - l.corner.y(), p.z() - l.corner.z()),
                              V3(0.021, 0.018, 0.014));
  d += f.cornerUp * corner * V3(kCornerOutM * outward, kCornerUpM, -kCornerBackM);
  d += f.cornerDown * corner * V3(0.0008 * outward, -kCornerDownM, -0.0005);
  // Nose wings (the nostrils of featureOffset, 11 mm from the midline, 42 mm below the eyes).
  const double wing = bump(ax - 0.012, p.y() - (l.eye.y() - 0.040), 0.010, 0.012);
  d += f.noseWingRaise * wing * V3(0.0004 * outward, kNoseWingRaiseM, 0.0008);
  return d * (front * side);
}

V3 lidPosition(const LidCoord& c, const FacePose& f, const Landmarks& l) {
  const double sideWeight = c.side > 0 ? f.left : f.right;
  const double edge = edgeRad(c.upper, c.azimuthRad, f, sideWeight);
  const double root = c.upper ? kUpperRootRad : kLowerRootRad;
  const double e = edge + (root - edge) * c.t;
  const double r = l.eyeRadiusM + (c.margin ? kMarginGapM : (c.upper ? kUpperGapM : kLowerGapM));
  const V3 centre(c.side * l.eye.x(), l.eye.y(), l.eye.z());
  return centre + r * V3(c.side * std::cos(e) * std::sin(c.azimuthRad), std::sin(e),
                         std::cos(e) * std::cos(c.azimuthRad));
}

LidMesh lidMesh(const Landmarks& l) {
  LidMesh mesh;
  for (double side : {-1.0, 1.0}) {
    for (bool upper : {true, false}) {
      // Rows: the curled margin, then the edge .. the root (denser near the edge).
      const unsigned first = static_cast<unsigned>(mesh.coords.size());
      for (int row = 0; row <= kLidRows; ++row) {
        for (int col = 0; col <= kLidColumns; ++col) {
          LidCoord c;
          c.side = side;
          c.upper = upper;
          c.azimuthRad = kLidHalfWidthRad * (2.0 * col / kLidColumns - 1.0);
          c.margin = row == 0;
          c.t = row == 0 ? 0.0 : std::pow((row - 1.0) / (kLidRows - 1.0), 1.5);
          mesh.coords.push_back(c);
          mesh.lash.push_back(upper ? (row <= 1 ? 1.0 : row == 2 ? 0.35 : 0.0) : (row <= 1 ? 0.18 : 0.0));
        }
      }
      // One orientation for the whole sheet, chosen so its shell faces away from the eyeball.
      auto at = [&](int row, int col) { return first + static_cast<unsigned>(row * (kLidColumns + 1) + col); };
      const FacePose rest;
      const V3 centre(side * l.eye.x(), l.eye.y(), l.eye.z());
      const V3 a = lidPosition(mesh.coords[at(3, 12)], rest, l), b = lidPosition(mesh.coords[at(4, 12)], rest, l),
               c = lidPosition(mesh.coords[at(4, 13)], rest, l);
      const bool flip = (b - a).cross(c - a).dot(a - centre) < 0.0;
      for (int row = 0; row < kLidRows; ++row) {
        for (int col = 0; col < kLidColumns; ++col) {
          unsigned q[4] = {at(row, col), at(row + 1, col), at(row + 1, col + 1), at(row, col + 1)};
          if (flip) std::swap(q[1], q[3]);
          mesh.indices.insert(mesh.indices.end(), {q[0], q[1], q[2], q[0], q[2], q[3]});
        }
      }
    }
  }
  return mesh;
}

BrowMesh browMesh(const Landmarks& l, const SkinAt& skinAt) {
  constexpr int kAlong = 20;
  // Across the brow: lower edge, ridge, upper edge; the ridge stands off the skin more, so the
  // brow catches the light like hair does.
  constexpr double kAcross[3] = {-1.0, 0.0, 1.0};
  constexpr double kLiftM[3] = {0.0003, 0.0011, 0.0003};
  BrowMesh mesh;
  for (double side : {-1.0, 1.0}) {
    const unsigned first = static_cast<unsigned>(mesh.rest.size());
    for (int i = 0; i <= kAlong; ++i) {
      const double s = static_cast<double>(i) / kAlong;  // 0 at the inner end .. 1 at the outer
      const double x = 0.0155 + 0.0320 * s;
      const double y = l.eye.y() + kBrowAboveEyeM + 0.0028 * std::sin(kPi * std::pow(s, 0.8)) - 0.0020 * s;
      const double halfHeightM = 0.0036 * (1.0 - s) + 0.0012 * s;
      for (int k = 0; k < 3; ++k) {
        const auto [point, normal] = skinAt(side * x, y + kAcross[k] * halfHeightM);
        mesh.anchors.push_back(point);
        mesh.rest.push_back(point + kLiftM[k] * normal);
      }
    }
    for (unsigned i = 0; i < kAlong; ++i) {
      for (unsigned k = 0; k < 2; ++k) {
        const unsigned a = first + 3 * i + k;
        mesh.quads.insert(mesh.quads.end(), {a, a + 3, a + 4, a + 1});
      }
    }
  }
  return mesh;
}

}  // namespace speaku2::formats::detail
