#pragma once
// The demo head's upper face and expressions (private to formats/): eyelids over each eye, and
// the displacements of brows, cheeks, mouth corners and nose wings that its ARKit expression
// targets are made of (core/data/head/expressions.tsv names the parameters). Head coordinates:
// metres, +X the face's own left (ARKit's "Left"), +Y up, +Z out of the face.

#include <Eigen/Dense>
#include <functional>
#include <utility>
#include <vector>

namespace speaku2::formats::detail {

/// The expression parameters of a pose, each in [0, 1] (meanings in head/expressions.tsv).
/// `left` and `right` say how much of the motion each side of the face gets: a pose with both
/// 0 (every viseme pose) moves nothing here.
struct FacePose {
  double browInnerRaise = 0, browOuterRaise = 0, browLower = 0;
  double upperLidClose = 0, upperLidRaise = 0, lowerLidRaise = 0;
  double cheekRaise = 0, cornerUp = 0, cornerDown = 0, noseWingRaise = 0;
  double left = 0, right = 0;
};

/// Where the features sit on the face's left side (the right side is their mirror image, -X).
struct Landmarks {
  Eigen::Vector3d eye;     ///< centre of the left eyeball
  double eyeRadiusM = 0;   ///< eyeball radius
  Eigen::Vector3d corner;  ///< left mouth corner at rest
};

/// Displacement of a skin vertex at rest position `rest` for pose `f` (metres). Exactly zero
/// outside the moving regions, so the glb stores expression targets sparsely.
Eigen::Vector3d skinExpression(const Eigen::Vector3d& rest, const FacePose& f, const Landmarks& l);

/// A vertex of an eyelid, as coordinates on a sphere around its eye.
struct LidCoord {
  double side = 1;       ///< +1 the left eye, -1 the right
  bool upper = true;     ///< upper or lower lid
  double azimuthRad = 0; ///< around the eye's vertical axis, 0 ahead, > 0 toward the ear
  double t = 0;          ///< 0 at the lid's edge .. 1 at its root, hidden under the skin
  bool margin = false;   ///< the edge's inner row, curled back toward the eyeball
};

/// Position of lid vertex `c` for pose `f` (the rest pose when `f` is all zero).
Eigen::Vector3d lidPosition(const LidCoord& c, const FacePose& f, const Landmarks& l);

struct LidMesh {
  std::vector<LidCoord> coords;
  std::vector<double> lash;        ///< 0..1: how dark the vertex is (the upper lid's lash line)
  std::vector<unsigned> indices;   ///< triangles over `coords`, facing away from the eyeball
};

/// Both eyes' upper and lower lids.
LidMesh lidMesh(const Landmarks& l);

/// The skin's rest surface in front of the face at (x, y) (metres): the point, and its outward
/// normal.
using SkinAt = std::function<std::pair<Eigen::Vector3d, Eigen::Vector3d>(double x, double y)>;

struct BrowMesh {
  std::vector<Eigen::Vector3d> rest;     ///< on the skin, a little in front of it
  std::vector<Eigen::Vector3d> anchors;  ///< the skin point each vertex sits on (it moves with it)
  std::vector<unsigned> quads;           ///< four vertices a face, in order around it
};

/// Both brows: ribbons of hair lying on the skin over the eyes, fuller at the inner end. A brow
/// vertex moves as skinExpression() moves its anchor.
BrowMesh browMesh(const Landmarks& l, const SkinAt& skinAt);

}  // namespace speaku2::formats::detail
