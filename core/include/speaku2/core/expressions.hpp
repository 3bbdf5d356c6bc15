#pragma once
// Emotions and expressions as data: the expression targets (core/data/expressions/targets.tsv,
// named as ARKit's blendshapes), one pose per emotion (core/data/emotions/NAME.tsv), the layer's
// envelope and blink parameters (core/data/expressions/layer.tsv) and maps from the targets to
// a rig's names (core/data/expressions/maps/). docs/emotions.md describes the files.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace speaku2::core {

/// What a target does; the layer treats some roles specially.
enum class ExpressionRole {
  Brow,   ///< browInnerUp: raised for sad, surprised, a question
  Eye,    ///< eyeWideLeft: lids opened or narrowed
  Blink,  ///< eyeBlinkLeft: eye blinks key these
  Cheek,  ///< cheekSquintLeft: a smile reaching the eyes
  Mouth,  ///< mouthSmileLeft: mouth corners, added to the visemes, giving way to a lip closure
  Nose,   ///< noseSneerLeft: disgust
};

struct ExpressionTarget {
  std::string name;  ///< ARKit name ("browInnerUp")
  ExpressionRole role = ExpressionRole::Brow;
};

/// The expression targets in export order (targets.tsv, parsed once).
const std::vector<ExpressionTarget>& expressionTargets();

/// One emotion: a weight per expression target (0 for those the file leaves out).
struct EmotionPose {
  std::string name;                  ///< file stem, lower case ("happy")
  std::vector<std::string> aliases;  ///< other tags meaning it ("happiness"), lower case
  std::vector<double> weights;       ///< one per expressionTargets() entry, in [0, 1]
};

/// Parses an emotion file: `target<TAB>weight` lines (targets of expressionTargets(), weights in
/// [0, 1], each target at most once), `@aliases<TAB>a, b`, '#' comments and blank lines.
/// Throws InputError naming `sourceName` and the line.
EmotionPose parseEmotionPose(std::string_view text, std::string_view name, std::string_view sourceName);

/// Every built-in emotion (core/data/emotions/*.tsv), sorted by name, parsed once. Adding an
/// emotion is adding a file there.
const std::vector<EmotionPose>& builtinEmotions();

/// The emotion a chart tag names, by name or alias, in any case ("Happy", "questioning");
/// nullptr for "", "none" and an unknown tag.
const EmotionPose* findEmotion(std::string_view tag);

/// The expression layer's parameters (layer.tsv).
struct ExpressionParams {
  double onsetSec = 0.25;      ///< rise before an emotion's first word
  double decaySec = 0.4;       ///< fall after its last word (into neutral)
  double crossfadeSec = 0.35;  ///< change from one emotion to the next, ending at its first word
  double blinkMinSec = 2.0;    ///< shortest time from one blink to the next
  double blinkMaxSec = 6.0;    ///< longest
  double blinkMinDurSec = 0.10;
  double blinkMaxDurSec = 0.15;
  double blinkCloseShare = 0.4;  ///< share of a blink spent closing
  double blinkSnapSec = 1.0;     ///< how far a blink moves to reach a pause or phrase start
  double blinkPauseSec = 0.15;   ///< a gap between words at least this long is a pause
  std::string questionEmotion = "interrogative";
  double questionIntensity = 0.7;
  int questionWords = 2;
  // Brow raises on prominent words (sync --brows prosody): a word's score is its pitch peak
  // over the take's median in units of prosodySemitones plus its level over the median word
  // in units of prosodyDb; words scoring prosodyThreshold or more, at least
  // prosodyMinWordSec long, get a raise, the strongest first, none within prosodyMinGapSec of
  // another (start to start).
  double prosodySemitones = 3.0;
  double prosodyDb = 4.0;
  double prosodyThreshold = 1.5;
  double prosodyMinWordSec = 0.12;
  double prosodyMinGapSec = 1.5;
  double prosodyBrow = 0.35;      ///< browInnerUp and browOuterUpLeft/Right at the raise's peak
  double prosodyOnsetSec = 0.12;  ///< rise, ending at the word's start
  double prosodyDecaySec = 0.3;   ///< fall after the word's end
};

/// Parses layer.tsv's text. Throws InputError naming `sourceName` and the line for an unknown
/// setting, a bad number, or inconsistent limits (min above max).
ExpressionParams parseExpressionParams(std::string_view text, std::string_view sourceName);

/// The embedded layer.tsv, parsed once.
const ExpressionParams& expressionParams();

/// A rig's target name for each expression target, in expressionTargets() order; "" where the
/// rig has none.
struct ExpressionMap {
  std::vector<std::string> targets;
};

/// The identity map: the rig's targets carry the ARKit names.
ExpressionMap defaultExpressionMap();

/// Parses an expression map: `expression<TAB>target` lines, every expression target at most
/// once, "-" for one the rig lacks; a target the file leaves out keeps its ARKit name.
/// Throws InputError naming `sourceName` and the line for an unknown expression target, one
/// named twice, an invalid target name or a target used twice.
ExpressionMap parseExpressionMap(std::string_view text, std::string_view sourceName);

/// A map file, or a built-in map's name (core/data/expressions/maps/: "suffix-l-r").
/// Throws InputError for a missing file that is no built-in map (listing those) and what
/// parseExpressionMap throws.
ExpressionMap loadExpressionMap(const std::filesystem::path& pathOrName);

/// Names of the built-in expression maps.
std::vector<std::string> builtinExpressionMapNames();

/// "happy:0.5" -> {"happy", 0.5}; "Happy" -> {"happy", nullopt}. The tag as a chart stores it
/// (canonicalEmotion()) and the intensity in [0, 1] after the colon. nullopt for an unknown
/// emotion, a bad number or one outside [0, 1].
struct EmotionTag {
  std::string emotion;
  std::optional<double> intensity;
};
std::optional<EmotionTag> parseEmotionTag(std::string_view text);

/// "Happy:0.5" as charts write a word's emotion and intensity: the thesis' capitalised name
/// (`capitalise`) or the stored lower-case one, and ":<intensity>" when it is set.
std::string formatEmotionTag(const std::string& emotion, std::optional<double> intensity, bool capitalise);

}  // namespace speaku2::core
