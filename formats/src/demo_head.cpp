#include "speaku2/formats/demo_head.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>

#include "demo_head_face.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/formats/group_table.hpp"

namespace speaku2::formats {
namespace {

using V3 = Eigen::Vector3d;
constexpr double kPi = 3.14159265358979323846;

// --- Shape of the head (metres). Proportions of an adult head, simplified. -------------------
const V3 kHeadRadii(0.078, 0.108, 0.098);  // half width, half height, half depth of the skull
// The skin is parametrised around a pole at the mouth (so the rings around the mouth are
// concentric and the lips' rim is one ring); the pole points forward and down to the mouth.
const V3 kMouthPole = V3(0.0, -0.42, 1.0).normalized();
constexpr double kRimTheta = 0.30;       // rad from the pole: mouth half-width = Rx sin(0.30) ~ 23 mm
constexpr double kSlitSquash = 0.06;     // vertical squash at the rim: closed lips, ~2 mm slit
constexpr double kSquashSpanRad = 0.70;  // over this angle the squash relaxes to the round skull
constexpr double kLipBandRad = 0.22;     // angular width of the lips (red part)
constexpr double kLipBulgeM = 0.0055;    // lips stand out this much from the skull
constexpr double kRestCornerM = 0.023;   // mouth corner's distance from the middle at rest
constexpr int kSkinRings = 44;
constexpr int kRingSegments = 96;
constexpr int kCavityRings = 12;
constexpr double kCavityDepthM = 0.055;   // mouth cavity depth behind the lips
constexpr double kCavityHeightM = 0.026;  // cavity half height
// --- Motion ranges at parameter 1 ---------------------------------------------------------
constexpr double kMaxJawRad = 0.30;  // ~17 degrees: a wide-open "aa"
const V3 kJawHinge(0.0, -0.005, -0.02);  // temporomandibular joint, in front of the ears
// --- Eyes ----------------------------------------------------------------------------------
const V3 kLeftEye(0.032, 0.026, 0.0715);  // centre of the left eyeball (+x: the face's left)
constexpr double kEyeRadiusM = 0.0125;
constexpr size_t kMouthParams = 10;  // headPoseParams(): the mouth's, then the face's

enum class Kind { Skin, UpperTeeth, LowerTeeth, Tongue, Eye, Lid, Brow };

// Per-vertex rig data: how much each pose parameter moves the vertex.
struct RigVertex {
  V3 rest;
  Kind kind = Kind::Skin;
  double jaw = 0.0;   // 0..1 share of the jaw rotation
  double lip = 0.0;   // 0..1 lip deformation weight (1 on the lips, fading over the cheeks)
  double rim = 0.0;   // 0..1 weight for opening/closing the lip slit
  double side = 0.0;  // +1 upper lip .. -1 lower lip
  double tip = 0.0;   // tongue: 0 at the root .. 1 at the tip
  detail::LidCoord lid;  // Kind::Lid: where on its eye's lids
  V3 anchor = V3::Zero();  // Kind::Brow: the skin point it lies on
};

struct BuildPart {
  std::string name;
  std::vector<RigVertex> verts;
  std::vector<std::array<float, 3>> colors;
  std::vector<unsigned> indices;
};

double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

double gauss2(double dx, double dy, double sx, double sy) {
  return std::exp(-0.5 * ((dx * dx) / (sx * sx) + (dy * dy) / (sy * sy)));
}

std::array<float, 3> rgb(double r, double g, double b) {
  return {static_cast<float>(r), static_cast<float>(g), static_cast<float>(b)};
}

std::array<float, 3> mix(const std::array<float, 3>& a, const std::array<float, 3>& b, double t) {
  return rgb(a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t, a[2] + (b[2] - a[2]) * t);
}

// Linear-light colours (glTF COLOR_0 multiplies the material's base colour).
const auto kSkin = rgb(0.62, 0.36, 0.26);
const auto kLips = rgb(0.45, 0.11, 0.11);
const auto kCavity = rgb(0.10, 0.015, 0.02);
const auto kBrow = rgb(0.05, 0.03, 0.02);
const auto kTeeth = rgb(0.86, 0.84, 0.76);
const auto kTongue = rgb(0.55, 0.15, 0.17);
const auto kEyeWhite = rgb(0.85, 0.85, 0.83);
const auto kIris = rgb(0.05, 0.12, 0.26);
const auto kPupil = rgb(0.01, 0.01, 0.01);

// The mouth frame: x to the face's left-right, y up along the face, z out of the mouth.
struct MouthFrame {
  V3 origin, ex, ey, ez;
  V3 local(const V3& p) const {
    const V3 q = p - origin;
    return {q.dot(ex), q.dot(ey), q.dot(ez)};
  }
  V3 world(const V3& q) const { return origin + q.x() * ex + q.y() * ey + q.z() * ez; }
};

MouthFrame baseFrame() {
  MouthFrame f;
  f.ez = kMouthPole;
  f.ex = V3(1, 0, 0);
  f.ey = f.ez.cross(f.ex).normalized();
  f.origin = kHeadRadii.cwiseProduct(kMouthPole);
  return f;
}

// Surface features as radial offsets of the skull ellipsoid at rest point p (metres).
double featureOffset(const V3& p) {
  double off = 0.0;
  if (p.z() > 0.0) {
    const double fz = smoothstep(0.0, 0.05, p.z());
    off += fz * 0.015 * gauss2(p.x(), p.y() - 0.012, 0.0075, 0.022);   // nose bridge
    off += fz * 0.026 * gauss2(p.x(), p.y() + 0.010, 0.010, 0.009);    // nose tip
    off += fz * 0.004 * gauss2(std::abs(p.x()) - 0.011, p.y() + 0.016, 0.004, 0.004);  // nostrils
    off += fz * 0.009 * gauss2(p.x(), p.y() + 0.090, 0.020, 0.012);    // chin
    off += fz * 0.005 * gauss2(std::abs(p.x()) - 0.030, p.y() - 0.047, 0.016, 0.007);  // brows
    // Sockets deep enough that the eyelids, not the skin, frame the eye (~11 mm open).
    off -= fz * 0.0085 * gauss2(std::abs(p.x()) - 0.032, p.y() - 0.026, 0.013, 0.011);
    off += fz * 0.004 * gauss2(std::abs(p.x()) - 0.046, p.y() + 0.018, 0.016, 0.016);  // cheeks
  }
  off += 0.008 * gauss2(std::abs(p.x()) - kHeadRadii.x(), p.y() - 0.005, 0.008, 0.016) *
         gauss2(p.z() + 0.012, 0.0, 0.009, 1.0);  // ears
  return off;
}

// Adds triangle (a, b, c) turned so that its normal points away from `inside`.
void addTriOutward(BuildPart& part, unsigned a, unsigned b, unsigned c, const V3& inside) {
  const V3& pa = part.verts[a].rest;
  const V3 n = (part.verts[b].rest - pa).cross(part.verts[c].rest - pa);
  const V3 centroid = (pa + part.verts[b].rest + part.verts[c].rest) / 3.0;
  if (n.dot(centroid - inside) < 0.0) std::swap(b, c);
  part.indices.insert(part.indices.end(), {a, b, c});
}

// Triangulates rings of `segments` vertices (closed around), ring r starting at index
// first + r * segments, oriented by construction (see buildSkin).
void gridIndices(BuildPart& part, unsigned first, int rings, int segments) {
  for (int r = 0; r + 1 < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      const unsigned a = first + static_cast<unsigned>(r * segments + s);
      const unsigned b = first + static_cast<unsigned>((r + 1) * segments + s);
      const unsigned c = first + static_cast<unsigned>((r + 1) * segments + (s + 1) % segments);
      const unsigned d = first + static_cast<unsigned>(r * segments + (s + 1) % segments);
      part.indices.insert(part.indices.end(), {a, b, c, a, c, d});
    }
  }
}

// Skin, lips and the mouth cavity: one continuous surface from the back of the throat through
// the lips' rim to the back of the skull. Ring index grows outward from the mouth; with phi
// counter-clockwise seen from the front, (d/dring x d/dphi) points out of the surface.
BuildPart buildSkin(const MouthFrame& frame) {
  BuildPart part;
  part.name = "skin";
  auto ringDir = [&](double theta, double phi) {
    const double k = kSlitSquash + (1.0 - kSlitSquash) *
                                       smoothstep(kRimTheta, kRimTheta + kSquashSpanRad, theta);
    return (std::cos(theta) * frame.ez +
            std::sin(theta) * (std::cos(phi) * frame.ex + k * std::sin(phi) * frame.ey))
        .normalized();
  };
  auto jawShare = [](double phi) { return smoothstep(0.3, -0.3, std::sin(phi)); };
  auto sideOf = [](double phi) { return std::clamp(4.0 * std::sin(phi), -1.0, 1.0); };

  // Skin rings (theta from the rim to just before the back pole).
  std::vector<V3> rim(kRingSegments);
  std::vector<RigVertex> skin;
  std::vector<std::array<float, 3>> skinColors;
  for (int r = 0; r < kSkinRings; ++r) {
    const double t = static_cast<double>(r) / kSkinRings;
    const double theta = kRimTheta + (kPi - kRimTheta) * std::pow(t, 1.6);
    for (int s = 0; s < kRingSegments; ++s) {
      const double phi = 2.0 * kPi * s / kRingSegments;
      const V3 dir = ringDir(theta, phi);
      V3 p = kHeadRadii.cwiseProduct(dir);
      const double lipT = (theta - kRimTheta) / kLipBandRad;
      double off = featureOffset(p);
      if (lipT < 1.0) {
        // Fuller in the middle than at the corners.
        off += kLipBulgeM * std::sin(kPi * std::clamp(lipT, 0.0, 1.0)) *
               (0.45 + 0.55 * std::sqrt(std::abs(std::sin(phi))));
      }
      p += off * p.normalized();
      if (r == 0) rim[static_cast<size_t>(s)] = p;
      RigVertex v;
      v.rest = p;
      v.lip = 1.0 - smoothstep(kRimTheta, kRimTheta + 0.5, theta);
      v.rim = 1.0 - smoothstep(kRimTheta, kRimTheta + 0.12, theta);
      v.side = sideOf(phi);
      v.jaw = jawShare(phi) * (1.0 - smoothstep(0.95, 1.6, theta));
      skin.push_back(v);
      // (The brows are geometry of their own, addBrows: the skin's rings are too far apart
      // there for a painted brow to keep its shape.)
      skinColors.push_back(mix(kLips, kSkin, smoothstep(0.7, 1.05, lipT)));
    }
  }
  // Mouth origin: the middle of the rim.
  V3 origin = V3::Zero();
  for (const auto& p : rim) origin += p;
  origin /= static_cast<double>(rim.size());

  // Cavity rings, deepest first, closing in one vertex at the back of the mouth.
  RigVertex deep;
  deep.rest = origin - kCavityDepthM * frame.ez;
  deep.jaw = 0.3;
  part.verts.push_back(deep);
  part.colors.push_back(kCavity);
  for (int c = kCavityRings - 1; c >= 1; --c) {
    const double t = static_cast<double>(c) / kCavityRings;  // 0 at the rim .. 1 at the back
    const double widthScale = std::sqrt(std::max(0.0, 1.0 - t * t));
    for (int s = 0; s < kRingSegments; ++s) {
      const double phi = 2.0 * kPi * s / kRingSegments;
      const V3 q = rim[static_cast<size_t>(s)] - origin;
      const double a = q.dot(frame.ex), b = q.dot(frame.ey), z0 = q.dot(frame.ez);
      RigVertex v;
      v.rest = origin + frame.ex * (a * widthScale) +
               frame.ey * (b * (1.0 - t) + kCavityHeightM * std::sin(phi) * std::sin(kPi * t)) +
               frame.ez * (z0 * (1.0 - t) - kCavityDepthM * t);
      v.lip = 1.0 - smoothstep(0.0, 0.45, t);
      v.rim = 1.0 - smoothstep(0.0, 0.3, t);
      v.side = sideOf(phi);
      v.jaw = jawShare(phi) * (1.0 - 0.5 * t);
      part.verts.push_back(v);
      part.colors.push_back(mix(kLips, kCavity, smoothstep(0.0, 0.2, t)));
    }
  }
  const unsigned firstRing = 1;
  part.verts.insert(part.verts.end(), skin.begin(), skin.end());
  part.colors.insert(part.colors.end(), skinColors.begin(), skinColors.end());
  RigVertex back;
  back.rest = V3(0, 0, 0) - kHeadRadii.cwiseProduct(kMouthPole);
  part.verts.push_back(back);
  part.colors.push_back(kSkin);
  const unsigned backIndex = static_cast<unsigned>(part.verts.size() - 1);
  const int rings = (kCavityRings - 1) + kSkinRings;

  for (int s = 0; s < kRingSegments; ++s) {  // fan at the back of the mouth
    const unsigned a = firstRing + static_cast<unsigned>(s);
    const unsigned b = firstRing + static_cast<unsigned>((s + 1) % kRingSegments);
    part.indices.insert(part.indices.end(), {0u, a, b});
  }
  gridIndices(part, firstRing, rings, kRingSegments);
  const unsigned lastRing = firstRing + static_cast<unsigned>((rings - 1) * kRingSegments);
  for (int s = 0; s < kRingSegments; ++s) {  // fan at the back of the skull
    const unsigned a = lastRing + static_cast<unsigned>(s);
    const unsigned d = lastRing + static_cast<unsigned>((s + 1) % kRingSegments);
    part.indices.insert(part.indices.end(), {a, backIndex, d});
  }
  return part;
}

// A row of teeth: a curved slab along an arch behind the lips (mouth-frame coordinates).
void addTeethRow(BuildPart& part, const MouthFrame& frame, bool upper) {
  constexpr int kSegments = 28;
  constexpr double kHalfArchRad = 1.1;
  const double archRadius = upper ? 0.019 : 0.0175;
  const double front = upper ? -0.006 : -0.0085;  // lower teeth sit behind the upper (overbite)
  const double yNear = upper ? 0.0008 : -0.0008;
  const double yFar = upper ? 0.009 : -0.0085;
  constexpr double kThickness = 0.0045;
  const unsigned first = static_cast<unsigned>(part.verts.size());
  std::vector<V3> centres;
  for (int i = 0; i <= kSegments; ++i) {
    const double psi = -kHalfArchRad + 2.0 * kHalfArchRad * i / kSegments;
    const double x = archRadius * std::sin(psi);
    const double z = front - 0.018 * (1.0 - std::cos(psi));
    const Eigen::Vector2d outward = Eigen::Vector2d(0.018 * std::sin(psi), archRadius * std::cos(psi)).normalized();
    // Scallops: each tooth a little shorter at its edges.
    const double scallop = 0.0009 * (1.0 - std::abs(std::cos(psi * 7.0)));
    const double yEdge = yNear + (upper ? scallop : -scallop);
    const V3 corners[4] = {
        V3(x, yEdge, z), V3(x, yFar, z),
        V3(x - kThickness * outward.x(), yFar, z - kThickness * outward.y()),
        V3(x - kThickness * outward.x(), yEdge, z - kThickness * outward.y())};
    for (const auto& c : corners) {
      RigVertex v;
      v.rest = frame.world(c);
      v.kind = upper ? Kind::UpperTeeth : Kind::LowerTeeth;
      v.jaw = upper ? 0.0 : 1.0;
      part.verts.push_back(v);
      part.colors.push_back(kTeeth);
    }
    centres.push_back(frame.world(V3(x - 0.5 * kThickness * outward.x(), 0.5 * (yNear + yFar),
                                     z - 0.5 * kThickness * outward.y())));
  }
  for (int i = 0; i < kSegments; ++i) {
    const V3 inside = 0.5 * (centres[static_cast<size_t>(i)] + centres[static_cast<size_t>(i + 1)]);
    for (unsigned k = 0; k < 4; ++k) {
      const unsigned a = first + static_cast<unsigned>(i) * 4 + k;
      const unsigned b = first + static_cast<unsigned>(i) * 4 + (k + 1) % 4;
      const unsigned c = b + 4, d = a + 4;
      addTriOutward(part, a, b, c, inside);
      addTriOutward(part, a, c, d, inside);
    }
  }
  for (int end : {0, kSegments}) {  // caps
    const unsigned base = first + static_cast<unsigned>(end) * 4;
    const V3 outside = centres[static_cast<size_t>(end)] +
                       (end == 0 ? -1.0 : 1.0) * 0.01 * frame.ex;
    const V3 inside = 2.0 * centres[static_cast<size_t>(end)] - outside;
    addTriOutward(part, base, base + 1, base + 2, inside);
    addTriOutward(part, base, base + 2, base + 3, inside);
  }
}

// Ellipsoid `radii` (in frame axes) at frame-local `centre`, as rings around its z axis.
void addEllipsoid(BuildPart& part, const MouthFrame& frame, const V3& centre, const V3& radii,
                  Kind kind, int rings, int segments,
                  const std::function<std::array<float, 3>(const V3& unitDir)>& colorOf) {
  const unsigned first = static_cast<unsigned>(part.verts.size());
  const V3 worldCentre = frame.world(centre);
  for (int r = 0; r <= rings; ++r) {
    const double v = kPi * r / rings;  // 0 at the front (+z) pole
    for (int s = 0; s < segments; ++s) {
      const double u = 2.0 * kPi * s / segments;
      const V3 unit(std::sin(v) * std::cos(u), std::sin(v) * std::sin(u), std::cos(v));
      RigVertex vert;
      vert.rest = frame.world(centre + radii.cwiseProduct(unit));
      vert.kind = kind;
      vert.jaw = (kind == Kind::Tongue) ? 1.0 : 0.0;
      vert.tip = smoothstep(-0.2, 1.0, unit.z());
      part.verts.push_back(vert);
      part.colors.push_back(colorOf(unit));
    }
  }
  for (int r = 0; r < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      const unsigned a = first + static_cast<unsigned>(r * segments + s);
      const unsigned b = first + static_cast<unsigned>((r + 1) * segments + s);
      const unsigned c = first + static_cast<unsigned>((r + 1) * segments + (s + 1) % segments);
      const unsigned d = first + static_cast<unsigned>(r * segments + (s + 1) % segments);
      // At the poles one of the quad's two triangles has two corners on the pole: leave it out.
      if (r + 1 < rings) addTriOutward(part, a, b, c, worldCentre);
      if (r > 0) addTriOutward(part, a, c, d, worldCentre);
    }
  }
}

struct Rig {
  MouthFrame frame;
  detail::Landmarks landmarks;
  std::vector<BuildPart> parts;
};

detail::Landmarks landmarks(const MouthFrame& frame) {
  detail::Landmarks l;
  l.eye = kLeftEye;
  l.eyeRadiusM = kEyeRadiusM;
  l.corner = kHeadRadii.cwiseProduct(std::cos(kRimTheta) * frame.ez + std::sin(kRimTheta) * frame.ex);
  return l;
}

// The eyelids join the skin part (they are skin, and share its material and colour).
void addLids(BuildPart& skin, const detail::Landmarks& l) {
  const detail::LidMesh lids = detail::lidMesh(l);
  const unsigned first = static_cast<unsigned>(skin.verts.size());
  for (size_t i = 0; i < lids.coords.size(); ++i) {
    RigVertex v;
    v.kind = Kind::Lid;
    v.lid = lids.coords[i];
    v.rest = detail::lidPosition(v.lid, detail::FacePose{}, l);
    skin.verts.push_back(v);
    skin.colors.push_back(mix(kSkin, kBrow, lids.lash[i]));
  }
  for (unsigned i : lids.indices) skin.indices.push_back(first + i);
}

// The skin's rest surface in front at (x, y): on the skull ellipsoid (where the brows are, the
// skin's rings are round, buildSkin's squash is 1) plus the features.
std::pair<V3, V3> skinAt(double x, double y) {
  const double u = x / kHeadRadii.x(), v = y / kHeadRadii.y();
  const V3 e(x, y, kHeadRadii.z() * std::sqrt(std::max(0.0, 1.0 - u * u - v * v)));
  const V3 normal = e.cwiseQuotient(kHeadRadii.cwiseProduct(kHeadRadii)).normalized();
  return {e + featureOffset(e) * e.normalized(), normal};
}

// The brows join the skin part too: hair lying on it, moving with it.
void addBrows(BuildPart& skin, const detail::Landmarks& l) {
  const detail::BrowMesh brows = detail::browMesh(l, skinAt);
  const unsigned first = static_cast<unsigned>(skin.verts.size());
  for (size_t i = 0; i < brows.rest.size(); ++i) {
    RigVertex v;
    v.kind = Kind::Brow;
    v.rest = brows.rest[i];
    v.anchor = brows.anchors[i];
    skin.verts.push_back(v);
    skin.colors.push_back(kBrow);
  }
  for (size_t q = 0; q + 3 < brows.quads.size(); q += 4) {
    const unsigned a = first + brows.quads[q], b = first + brows.quads[q + 1],
                   c = first + brows.quads[q + 2], d = first + brows.quads[q + 3];
    addTriOutward(skin, a, b, c, V3::Zero());
    addTriOutward(skin, a, c, d, V3::Zero());
  }
}

Rig buildRig() {
  Rig rig;
  rig.frame = baseFrame();
  BuildPart skin = buildSkin(rig.frame);
  // Re-centre the mouth frame on the rim middle found by buildSkin (deepest cavity vertex + depth).
  rig.frame.origin = skin.verts[0].rest + kCavityDepthM * rig.frame.ez;
  rig.landmarks = landmarks(baseFrame());
  addLids(skin, rig.landmarks);
  addBrows(skin, rig.landmarks);
  rig.parts.push_back(std::move(skin));

  BuildPart teeth;
  teeth.name = "teeth";
  addTeethRow(teeth, rig.frame, true);
  addTeethRow(teeth, rig.frame, false);
  rig.parts.push_back(std::move(teeth));

  BuildPart tongue;
  tongue.name = "tongue";
  addEllipsoid(tongue, rig.frame, V3(0.0, -0.0085, -0.038), V3(0.016, 0.0048, 0.024),
               Kind::Tongue, 14, 24, [](const V3&) { return kTongue; });
  rig.parts.push_back(std::move(tongue));

  BuildPart eyes;
  eyes.name = "eyes";
  MouthFrame world;  // eyes are placed in head coordinates
  world.origin = V3::Zero();
  world.ex = V3(1, 0, 0);
  world.ey = V3(0, 1, 0);
  world.ez = V3(0, 0, 1);
  for (double sideX : {-1.0, 1.0}) {
    const V3 gaze = V3(0.08 * sideX, 0.0, 1.0).normalized();
    addEllipsoid(eyes, world, V3(kLeftEye.x() * sideX, kLeftEye.y(), kLeftEye.z()),
                 V3(kEyeRadiusM, kEyeRadiusM, kEyeRadiusM),
                 Kind::Eye, 16, 24, [gaze](const V3& u) {
                   const double c = u.dot(gaze);
                   if (c > std::cos(0.17)) return kPupil;
                   if (c > std::cos(0.42)) return kIris;
                   return kEyeWhite;
                 });
  }
  rig.parts.push_back(std::move(eyes));
  return rig;
}

// The mouth's deformation: lips in the mouth frame, then the jaw.
V3 deformMouth(const RigVertex& v, const MouthFrame& frame, const HeadPose& pose) {
  const auto& P = pose.values;
  const double jawOpen = P[0], round = P[1], spread = P[2], upperRaise = P[3], lowerDrop = P[4],
               tuck = P[5], press = P[6], tongueUp = P[7], tongueOut = P[8], tongueBack = P[9];
  // Vertices no parameter moves keep their rest position exactly (zero morph deltas, so the
  // glb can store targets sparsely): eyes, upper teeth, skin away from the mouth and jaw, and
  // everything when no mouth parameter is set (an expression target).
  const bool noMouth = std::all_of(P.begin(), P.begin() + kMouthParams, [](double x) { return x == 0.0; });
  const bool still = noMouth || v.kind == Kind::Eye || v.kind == Kind::UpperTeeth || v.kind == Kind::Lid ||
                     v.kind == Kind::Brow ||
                     (v.kind == Kind::Skin && v.lip == 0.0 && v.rim == 0.0 && v.jaw == 0.0);
  if (still) return v.rest;
  V3 q = frame.local(v.rest);
  if (v.kind == Kind::Skin) {
    const double up = std::max(v.side, 0.0), lo = std::max(-v.side, 0.0);
    q.y() *= 1.0 - 0.9 * press * v.rim;  // pressed lips close the slit
    q.x() *= 1.0 + v.lip * (0.20 * spread - 0.45 * round);
    q.z() += v.lip * (0.010 * round - 0.003 * spread - 0.0015 * press);
    // Rounding opens an oval hole (deepest in the middle, closed at the corners).
    const double across = std::clamp(q.x() / kRestCornerM, -1.0, 1.0);
    q.y() += v.rim * v.side * round * 0.0065 * std::sqrt(1.0 - across * across);
    q.y() += up * v.lip * 0.0065 * upperRaise;
    q.y() -= lo * v.lip * 0.0045 * lowerDrop;
    // F/V: the lower lip comes up and in under the upper teeth's edge (and against the jaw's
    // drop), leaving the raised upper lip's teeth showing above it.
    q.y() += lo * v.lip * tuck * (0.0020 + 0.025 * jawOpen);
    q.z() -= lo * v.lip * tuck * 0.0095;
  } else if (v.kind == Kind::Tongue) {
    const double t = v.tip;
    // Tip up to the ridge behind the upper teeth, against the jaw's drop (l, t, d, n).
    q.y() += tongueUp * t * t * (0.0150 + 0.03 * jawOpen);
    q.z() += tongueUp * t * 0.004;
    // Tip forward between the teeth (th).
    q.z() += tongueOut * t * t * 0.019;
    q.y() += tongueOut * t * (0.0045 + 0.025 * jawOpen);
    // Back of the tongue up to the soft palate (k, g, ng).
    q.z() -= tongueBack * 0.005;
    q.y() += tongueBack * (1.0 - t) * 0.006;
  }
  V3 p = frame.world(q);
  const double angle = kMaxJawRad * jawOpen * v.jaw;
  if (angle != 0.0) {
    const V3 r = p - kJawHinge;
    const double c = std::cos(angle), s = std::sin(angle);
    p = kJawHinge + V3(r.x(), r.y() * c - r.z() * s, r.y() * s + r.z() * c);
  }
  return p;
}

detail::FacePose facePose(const HeadPose& pose) {
  const double* P = pose.values.data() + kMouthParams;
  detail::FacePose f;
  f.browInnerRaise = P[0], f.browOuterRaise = P[1], f.browLower = P[2];
  f.upperLidClose = P[3], f.upperLidRaise = P[4], f.lowerLidRaise = P[5];
  f.cheekRaise = P[6], f.cornerUp = P[7], f.cornerDown = P[8], f.noseWingRaise = P[9];
  f.left = P[10], f.right = P[11];
  return f;
}

// The one deformation every morph target is made with: the mouth's, then the expression's on
// the skin and the lids (nothing for a pose whose `left` and `right` are 0).
V3 deform(const RigVertex& v, const Rig& rig, const HeadPose& pose) {
  const detail::FacePose face = facePose(pose);
  if (v.kind == Kind::Lid) return detail::lidPosition(v.lid, face, rig.landmarks);
  if (v.kind == Kind::Brow) return v.rest + detail::skinExpression(v.anchor, face, rig.landmarks);
  V3 p = deformMouth(v, rig.frame, pose);
  if (v.kind == Kind::Skin) p += detail::skinExpression(v.rest, face, rig.landmarks);
  return p;
}

std::vector<V3> vertexNormals(const std::vector<V3>& positions, const std::vector<unsigned>& indices) {
  std::vector<V3> normals(positions.size(), V3::Zero());
  for (size_t i = 0; i + 2 < indices.size(); i += 3) {
    const V3& a = positions[indices[i]];
    const V3 n = (positions[indices[i + 1]] - a).cross(positions[indices[i + 2]] - a);  // area-weighted
    for (size_t k = 0; k < 3; ++k) normals[indices[i + k]] += n;
  }
  for (auto& n : normals) {
    const double len = n.norm();
    n = len > 0.0 ? V3(n / len) : V3(0, 0, 1);
  }
  return normals;
}

std::array<float, 3> f3(const V3& v) {
  return {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
}

}  // namespace

const std::vector<std::string>& headPoseParams() {
  static const std::vector<std::string> kParams = {
      "jawOpen",      "lipRound", "lipSpread", "upperLipRaise", "lowerLipDrop",
      "lowerLipTuck", "lipPress", "tongueUp",  "tongueOut",     "tongueBack",
      // The face's (head/expressions.tsv), in detail::FacePose order.
      "browInnerRaise", "browOuterRaise", "browLower", "upperLidClose", "upperLidRaise",
      "lowerLidRaise", "cheekRaise", "cornerUp", "cornerDown", "noseWingRaise", "left", "right"};
  return kParams;
}

double HeadPose::get(const std::string& param) const {
  const auto& names = headPoseParams();
  const auto it = std::find(names.begin(), names.end(), param);
  if (it == names.end()) throw InvalidArgument("formats: unknown head pose parameter '" + param + "'");
  return values[static_cast<size_t>(it - names.begin())];
}

std::vector<HeadPose> schemaPoses(const core::VisemeSchema& schema) {
  const auto& names = headPoseParams();
  std::vector<HeadPose> poses;
  for (const auto& row : groupParams("head", schema, names, 0.0, 1.0)) {
    HeadPose pose;
    for (const auto& [name, value] : row) {
      pose.values[static_cast<size_t>(std::find(names.begin(), names.end(), name) - names.begin())] = value;
    }
    poses.push_back(pose);
  }
  return poses;
}

namespace {

struct ExpressionTable {
  std::vector<std::string> names;
  std::vector<HeadPose> poses;
};

const ExpressionTable& expressionTable() {
  static const ExpressionTable table = [] {
    constexpr const char* kPath = "head/expressions.tsv";
    const auto text = core::embeddedData(kPath);
    if (!text) throw InputError(std::string("formats: ") + kPath + " is not embedded in this build");
    const auto& names = headPoseParams();
    const ParamTable parsed = parseParamTable(*text, kPath, names, 0.0, 1.0);
    ExpressionTable t;
    t.names = parsed.keys;
    for (const auto& row : parsed.rows) {
      HeadPose pose;
      for (const auto& [name, value] : row) {
        pose.values[static_cast<size_t>(std::find(names.begin(), names.end(), name) - names.begin())] = value;
      }
      t.poses.push_back(pose);
    }
    return t;
  }();
  return table;
}

}  // namespace

const std::vector<std::string>& headExpressionTargets() { return expressionTable().names; }

HeadMesh buildDemoHead(const std::vector<std::string>& visemeTargets,
                       const std::vector<HeadPose>& visemePoses) {
  if (visemeTargets.size() != visemePoses.size()) {
    throw InvalidArgument("formats: demo head: " + std::to_string(visemeTargets.size()) +
                          " target names for " + std::to_string(visemePoses.size()) + " poses");
  }
  const ExpressionTable& expressions = expressionTable();
  for (const auto& name : visemeTargets) {
    if (std::find(expressions.names.begin(), expressions.names.end(), name) != expressions.names.end()) {
      throw InvalidArgument("formats: demo head: viseme target '" + name +
                            "' has the name of one of the head's expression targets; map the "
                            "viseme to another name");
    }
  }
  std::vector<HeadPose> poses = visemePoses;
  poses.insert(poses.end(), expressions.poses.begin(), expressions.poses.end());
  static const Rig rig = buildRig();
  HeadMesh head;
  head.targetNames = visemeTargets;
  head.targetNames.insert(head.targetNames.end(), expressions.names.begin(), expressions.names.end());
  for (const auto& bp : rig.parts) {
    HeadPart part;
    part.name = bp.name;
    part.colors = bp.colors;
    part.indices = bp.indices;
    std::vector<V3> rest;
    for (const auto& v : bp.verts) rest.push_back(v.rest);
    const auto restNormals = vertexNormals(rest, bp.indices);
    for (size_t i = 0; i < rest.size(); ++i) {
      part.positions.push_back(f3(rest[i]));
      part.normals.push_back(f3(restNormals[i]));
    }
    for (const auto& pose : poses) {
      std::vector<V3> posed;
      for (const auto& v : bp.verts) posed.push_back(deform(v, rig, pose));
      const auto posedNormals = vertexNormals(posed, bp.indices);
      std::vector<std::array<float, 3>> dp, dn;
      for (size_t i = 0; i < rest.size(); ++i) {
        dp.push_back(f3(posed[i] - rest[i]));
        dn.push_back(f3(posedNormals[i] - restNormals[i]));
      }
      part.targetPositions.push_back(std::move(dp));
      part.targetNormals.push_back(std::move(dn));
    }
    head.parts.push_back(std::move(part));
  }
  return head;
}

HeadMesh buildDemoHead(const core::VisemeSchema& schema, const core::TargetMap& map) {
  if (map.targets.size() != schema.groups.size()) {
    throw InvalidArgument("formats: demo head: map has " + std::to_string(map.targets.size()) +
                          " targets for the " + std::to_string(schema.groups.size()) +
                          " groups of schema " + schema.name);
  }
  return buildDemoHead(map.targets, schemaPoses(schema));
}

}  // namespace speaku2::formats
