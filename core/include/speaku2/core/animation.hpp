#pragma once
// Keyframes for a blendshape rig: one track per target, keys at (frame, value).
// Produced by a KeyframeStrategy (keyframe.hpp), consumed by every exporter.

#include <cstddef>
#include <string>
#include <vector>

namespace speaku2::core {

struct Key {
  double frame = 0.0;  ///< frame number at Animation::fps (whole frames in classic mode)
  double value = 0.0;  ///< blendshape weight in [0, 1]
  /// A smooth key carries the curve's slopes (weight per frame) arriving at it (`inSlope`) and
  /// leaving it (`outSlope`). Between two smooth keys the curve is the cubic Hermite segment
  /// with the first key's outSlope and the second key's inSlope (Maya's fixed tangents,
  /// Blender's Bezier handles at a third of the span, glTF CUBICSPLINE); a segment with a
  /// linear key (smooth = false, the classic strategy's keys) at either end is linear.
  bool smooth = false;
  double inSlope = 0.0;
  double outSlope = 0.0;
};

struct Track {
  std::string target;      ///< blendshape target / shape key / morph target name
  std::string group;       ///< the viseme group it stands for ("m,b,p" group's name)
  std::vector<Key> keys;   ///< ordered by frame, at most one key per frame

  /// Weight at `frame`: linear between keys, cubic Hermite between two smooth keys (see Key),
  /// held before the first and after the last key (0 if the track has no keys). This is what
  /// Maya's linear or fixed tangents and glTF LINEAR or CUBICSPLINE show.
  double valueAt(double frame) const;
  /// The curve's slope (weight per frame) at `frame`, as valueAt() interpolates; at a key, the
  /// slope leaving it (0 before the first and after the last key).
  double slopeAt(double frame) const;
  /// The curve's slope (weight per frame) arriving at `frame` from the left, as valueAt()
  /// interpolates: equal to slopeAt() inside a segment; at a key, the slope arriving at it
  /// (the key's inSlope after a Hermite segment, the straight slope after a linear one, 0 at
  /// the first key and beyond the last).
  double slopeArrivingAt(double frame) const;
  /// Whether any key is smooth (the track needs a format's tangents, or per-frame baking).
  bool hasSmoothKeys() const;
};

/// The slopes (weight per frame) a curve has on either side of one key, as valueAt() draws it;
/// what an exporter writes as the key's in and out tangents.
struct KeySlopes {
  double in = 0.0;   ///< arriving: the key's inSlope after a Hermite segment, else straight
  double out = 0.0;  ///< leaving: the key's outSlope before a Hermite segment, else straight
};

/// KeySlopes of `track.keys[index]`. Toward a neighbour the segment decides: a Hermite one
/// (both keys smooth) gives the key's own slope, a linear one the straight line's. Without a
/// neighbour on a side (the first key's in, the last key's out) a smooth key gives its own
/// slope and a linear key 0 (the curve is held there, so formats ignore it).
/// Precondition: index < track.keys.size().
KeySlopes keySlopes(const Track& track, std::size_t index);


/// Something the engine changed or left out that the caller should show (STYLE.md: deliberate
/// fallbacks are diagnostics, not silent): dropped phonemes, a word too short, a word with no
/// phonemes.
struct KeyframeDiagnostic {
  int wordIndex = -1;   ///< index into the chart's words
  std::string message;  ///< "word 3 'Anne' (frames 20-22): 3 slots in 2 frames, dropped n"
};

struct Animation {
  double fps = 24.0;
  std::string blendshapeNode = "visemes";  ///< Maya blendShape node the targets belong to
  std::vector<Track> tracks;               ///< one per target, in schema group order
  double firstFrame = 0.0;                 ///< earliest key over all tracks
  double lastFrame = 0.0;                  ///< latest key over all tracks
  std::string schema;                      ///< name of the viseme schema the tracks follow
  std::string strategy;                    ///< keyframe strategy that made it ("classic")
  std::vector<KeyframeDiagnostic> diagnostics;
  /// The expression layer's tracks (expression_layer.hpp), after the viseme tracks in every
  /// export: target = the rig's name, group = the ARKit name ("browInnerUp"). Empty when no word
  /// has an emotion, no question is cued and blinks are off.
  std::vector<Track> expressionTracks;
  /// Maya blendShape node of the expression targets ("" = blendshapeNode).
  std::string expressionNode;
  /// Expression targets that would have moved but the expression map gives the rig none for.
  std::vector<std::string> expressionMissing;

  /// Total number of keys over all viseme tracks.
  std::size_t keyCount() const;
  /// expressionNode, or blendshapeNode when that is empty.
  const std::string& expressionNodeName() const { return expressionNode.empty() ? blendshapeNode : expressionNode; }
};

/// Whether any track of `animation` has smooth keys.
bool hasSmoothKeys(const Animation& animation);

}  // namespace speaku2::core
