#pragma once
// Keyframe engine: a timing chart plus each word's pronunciation becomes keys on a rig's viseme
// targets. Strategies plug in by name; "classic" is the thesis' algorithm (§4.3.2); a
// coarticulated "natural" mode is planned beside it.
//
// (Owner: core keyframe work. Shared; extend, do not break.)

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "speaku2/core/animation.hpp"
#include "speaku2/core/phonemizer.hpp"
#include "speaku2/core/timing.hpp"
#include "speaku2/core/viseme_schema.hpp"

namespace speaku2::core {

struct KeyframeOptions {
  double fps = 24.0;                       ///< frames per second of the animation
  double dominance = 0.6;                  ///< global weight of an active viseme, in [0, 1]
  std::string blendshapeNode = "visemes";  ///< Maya blendShape node name
};

class KeyframeStrategy {
 public:
  virtual ~KeyframeStrategy() = default;
  virtual std::string name() const = 0;
  /// `pronunciations[i]` belongs to `chart.words[i]`. Throws InvalidArgument for bad options
  /// (fps <= 0, dominance outside [0, 1], size mismatch).
  virtual Animation animate(const TimingChart& chart,
                            const std::vector<Pronunciation>& pronunciations,
                            const VisemeSchema& schema, const TargetMap& map,
                            const KeyframeOptions& options) const = 0;
};

/// "classic". Throws InvalidArgument listing the known strategies for another name.
std::unique_ptr<KeyframeStrategy> makeKeyframeStrategy(std::string_view name);

/// Keys as JSON: {"fps":…, "blendshape":…, "targets":{"name":[[frame,value],…]}}.
std::string formatKeysJson(const Animation& animation);

/// A Maya MEL script that keys the blendShape node's targets with setKeyframe, as the 2002
/// plug-in executed it.
std::string formatMel(const Animation& animation);

}  // namespace speaku2::core
