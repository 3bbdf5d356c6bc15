#pragma once
// The expression layer: per-word emotions, a question cue and eye blinks keyed on the
// expression targets (expressions.hpp) beside a keyframe strategy's viseme tracks.
// docs/emotions.md explains the envelopes with an example.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "speaku2/core/animation.hpp"
#include "speaku2/core/expressions.hpp"
#include "speaku2/core/timing.hpp"
#include "speaku2/core/viseme_schema.hpp"

namespace speaku2::core {

/// How a word stands out in its recording (sync --brows prosody).
struct WordProsody {
  std::optional<double> pitchSt;  ///< pitch peak, semitones over the take's median; none: unvoiced
  double levelDb = 0.0;           ///< level, dB over the take's median word
};

struct ExpressionOptions {
  /// The emotion of every word the chart leaves untagged (sync --emotion, a manifest's
  /// emotion=); "" for none. A word tagged "neutral" stays neutral.
  std::string lineEmotion;
  std::optional<double> lineIntensity;  ///< in [0, 1]; unset: 1
  bool blinks = true;                   ///< eye blinks every 2 to 6 s (layer.tsv)
  bool questionCue = true;              ///< brows up over a question's last words
  /// Per chart word: a '?' follows it in the script. Empty: a word whose text ends in '?'.
  std::vector<bool> questionEnds;
  std::uint64_t seed = 0;               ///< blinks: mixed with the chart's words
  /// Per chart word, for brow raises on the prominent ones; empty: none (the default).
  std::vector<WordProsody> prosody;
  /// The layer's keys end here at the latest (the recording's length, seconds), unless the
  /// visemes go on longer; unset: when the last envelope has decayed.
  std::optional<double> maxEndSec;
};

/// The chart words `prosody` (one per word) marks as prominent, in time order: score
/// max(pitchSt, 0) / prosodySemitones + max(levelDb, 0) / prosodyDb of at least
/// prosodyThreshold, at least prosodyMinWordSec long; chosen strongest first, none starting
/// within prosodyMinGapSec of one already chosen. Throws InvalidArgument when `prosody` is
/// neither empty nor one per word.
std::vector<std::size_t> prominentWords(const TimingChart& chart, const std::vector<WordProsody>& prosody,
                                        const ExpressionParams& params);

/// One blink: closing from startSec, shut at startSec + closeShare × durationSec, open again at
/// startSec + durationSec.
struct Blink {
  double startSec = 0.0;
  double durationSec = 0.0;
};

/// The blinks for `chart` up to `endSec`: one every blinkMinSec to blinkMaxSec (uniform from a
/// generator seeded with `seed` and the chart's words, so the same input blinks the same), each
/// moved by up to blinkSnapSec into the nearest pause (a gap of at least blinkPauseSec between
/// words, or before the first word) when there is one. Blinks never overlap and end by endSec.
std::vector<Blink> scheduleBlinks(const TimingChart& chart, double endSec, std::uint64_t seed,
                                  const ExpressionParams& params);

/// The expression weights over time of `chart`'s emotions: for target `t` at time `sec`,
/// emotion(sec)[t] + question cue, without blinks or the closure rule. Envelopes: an emotion
/// rises over onsetSec before its first word, holds, decays over decaySec after its last; a
/// change of emotion cross-fades over crossfadeSec ending at the new emotion's first word; a
/// transition never starts before the previous one ends. Eased with smoothstep 3x² - 2x³.
class EmotionCurve {
 public:
  EmotionCurve(const TimingChart& chart, const ExpressionOptions& options, const ExpressionParams& params);
  /// Weight of every expression target (expressionTargets() order) at `sec`, each in [0, 1].
  std::vector<double> at(double sec) const;
  /// When the last envelope has decayed (0 when no word has an emotion).
  double endSec() const { return endSec_; }
  bool empty() const { return keys_.empty() && cues_.empty(); }

 private:
  struct PoseKey {  ///< from `from` at startSec to `to` at endSec, held until the next
    double startSec, endSec;
    std::vector<double> from, to;
  };
  struct Cue {  ///< an additive pose with a rise, a hold and a fall
    double riseSec, fullSec, fallSec, goneSec;
    std::vector<double> pose;
  };
  std::vector<PoseKey> keys_;
  std::vector<Cue> cues_;
  double endSec_ = 0.0;
};

/// Adds the expression tracks to `animation` (Animation::expressionTracks) for `chart`, whose
/// visemes `animation` holds: one track per expression target the map names and that moves,
/// linear keys at whole frames within kKeyToleranceWeight of the per-frame weights. The blink
/// targets close fully on a blink (eyeWide opens less as they do); the mouth-corner targets
/// are scaled by (1 - c) where c is the lip-closure viseme's weight as a share of its peak, so
/// a p, b or m still closes. Targets the map leaves out are listed in
/// `animation.expressionMissing` (in expressionTargets() order) when they would have moved.
/// Does nothing when no word has an emotion, the cue finds no question and blinks are off.
void addExpressionLayer(Animation& animation, const TimingChart& chart, const VisemeSchema& schema,
                        const ExpressionMap& map, const ExpressionOptions& options);

/// The expression targets of `emotion` (non-zero in its pose) that `available` lacks. An
/// explicit request for an emotion the rig cannot show at all is an error for the caller.
std::vector<std::string> missingExpressionTargets(const EmotionPose& emotion,
                                                  const std::vector<std::string>& available);

}  // namespace speaku2::core
