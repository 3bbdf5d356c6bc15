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

/// Pronunciations for every word of a chart, in order: each chart word goes through the script
/// tokenizer (so "1999" or "Dr." in a chart are expanded) and the phonemizer, and the slots of
/// its parts are joined. A word the tokenizer finds nothing in ("!") gets no slots (the engine
/// reports it). `source` is the least reliable one used (rules < dictionary < lexicon).
/// Throws what Phonemizer::pronounce throws (Dict mode, unknown word), naming the word.
std::vector<Pronunciation> pronounceChart(const TimingChart& chart, const Phonemizer& phonemizer);

/// "classic". Throws InvalidArgument listing the known strategies for another name.
std::unique_ptr<KeyframeStrategy> makeKeyframeStrategy(std::string_view name);

/// Names accepted by makeKeyframeStrategy().
std::vector<std::string> keyframeStrategyNames();

/// Keys as JSON: {"format":"speaku2.keys","version":1,"fps":…,"blendshape":…,"schema":…,
/// "strategy":…,"frames":[first,last],"targets":{"name":[[frame,value],…]},
/// "groups":{"name":"group"}}; targets in schema group order, whole frames as integers.
std::string formatKeysJson(const Animation& animation);

/// A Maya MEL script that keys the blendShape node's targets with setKeyframe, as the 2002
/// plug-in executed it: it stops with a clear error when the node or a target is missing, sets
/// the scene's time unit for the fps (mayaTimeUnit) and keys with linear tangents.
/// Throws InvalidArgument for an fps Maya has no time unit for or an invalid node name.
std::string formatMel(const Animation& animation);

/// Whether `name` can be a Maya node (the --blendshape node the MEL script and .anim file key):
/// letters, digits and '_', not starting with a digit, in ':' namespaces and '|' DAG paths
/// whose every part is such a name ("face_GEO|visemes", "char1:visemes"; not "1node").
bool isValidMayaNodeName(std::string_view name);

/// The message for a --blendshape `name` that isValidMayaNodeName() refuses, what to do included
/// (`option` is what the user gives the name with: "--blendshape", a manifest's "blendshape=").
std::string invalidMayaNodeNameMessage(std::string_view name, std::string_view option = "--blendshape");

/// Maya's `currentUnit -time` name for `fps`: 24 film, 25 pal, 30 ntsc, 48 show, 50 palf,
/// 60 ntscf, 15 game, 29.97 "29.97fps" (also 23.976, 47.952, 59.94 and Maya's other whole
/// rates as "<N>fps"). Empty if Maya has none.
std::string mayaTimeUnit(double fps);

/// "Maya has no time unit for 27 fps; use 24, 25, ...": why a Maya format cannot be written at
/// `fps` (mayaTimeUnit() empty), what to do included.
std::string noMayaTimeUnitMessage(double fps);

}  // namespace speaku2::core
