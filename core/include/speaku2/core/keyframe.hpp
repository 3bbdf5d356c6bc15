#pragma once
// Keyframe engine: a timing chart plus each word's pronunciation becomes keys on a rig's viseme
// targets. Strategies plug in by name through one table (keyframeStrategies()): "classic" is
// the thesis' algorithm (§4.3.2, keyframe.cpp), "natural" the coarticulated one driven by the
// aligned phones (keyframe_natural.cpp, docs/keyframes.md).

#include <memory>
#include <optional>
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
  /// Global peak weight of a word's visemes, in [0, 1] (a chart word's own dominance overrides
  /// it); unset: the strategy's default (KeyframeStrategyInfo::defaultDominance).
  std::optional<double> dominance;
  std::string blendshapeNode = "visemes";  ///< Maya blendShape node name
  /// natural: shapes ahead of the sound by this many ms; unset: the strategy's default.
  std::optional<double> leadMs;
  /// natural: 0 mumbled, 1 normal, up to 2 exaggerated: how far vowels open and consonants
  /// reach their shapes (closures of p, b, m, f, v are kept at every value).
  double articulation = 1.0;
  /// natural: each chart phone's loudness in dB relative to the recording's typical vowel
  /// (one per TimingChart::phones entry; empty: all typical). Louder vowels open wider.
  std::vector<double> phoneLevelDb;
};

/// Limits of KeyframeOptions::articulation and ::leadMs.
inline constexpr double kMaxArticulation = 2.0;
inline constexpr double kMaxLeadMs = 200.0;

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

/// One keyframe strategy of the table: adding a strategy is a class and a row there.
struct KeyframeStrategyInfo {
  std::string name;         ///< "classic", "natural"
  std::string description;  ///< one line for --help and `speaku2 schemas`-style listings
  double defaultDominance;  ///< peak weight when neither the options nor the chart give one
  double defaultLeadMs;     ///< KeyframeOptions::leadMs when unset (0: the strategy has no lead)
  std::unique_ptr<KeyframeStrategy> (*make)();
};

/// Every strategy, in the order help texts list them.
const std::vector<KeyframeStrategyInfo>& keyframeStrategies();

/// The table's row for `name`. Throws InvalidArgument listing the known strategies for another.
const KeyframeStrategyInfo& keyframeStrategyInfo(std::string_view name);

/// "classic" or "natural". Throws InvalidArgument listing the known strategies for another name.
std::unique_ptr<KeyframeStrategy> makeKeyframeStrategy(std::string_view name);

/// Names accepted by makeKeyframeStrategy().
std::vector<std::string> keyframeStrategyNames();

/// "classic = the thesis' algorithm ...; natural = ...": every strategy with its description,
/// for help texts.
std::string keyframeStrategyHelp();

}  // namespace speaku2::core
