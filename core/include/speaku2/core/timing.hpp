#pragma once
// The one model of a speech breakdown: words (and, when an aligner found them, phones) with
// start and end times in seconds. Frames are only a view of it at a given fps.
// Readers and writers for the thesis' chart, TSV and JSON live in timing_io.hpp.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace speaku2::core {

/// Where a word's times came from.
enum class TimingSource {
  Manual,    ///< typed by the user or read from a chart
  Energy,    ///< energy/onset segmenter
  Acoustic,  ///< acoustic forced alignment
  Fallback,  ///< acoustic alignment failed for its chunk; energy segmenter used there
  Locked,    ///< a user correction kept exactly
};

struct TimedWord {
  std::string text;                 ///< the word as spoken/typed ("ev'ry", "Anne")
  double startSec = 0.0;            ///< start of the word, seconds from the start of the audio
  double endSec = 0.0;              ///< end of the word, seconds; endSec >= startSec
  std::optional<double> dominance;  ///< per-word dominance in [0, 1] (thesis future work)
  std::string emotion;              ///< emotion tag ("" = none; see knownEmotions())
  /// How strongly the emotion shows, in [0, 1] ("Happy:0.5"); unset: fully (1).
  std::optional<double> emotionIntensity;
  double confidence = 1.0;          ///< in [0, 1]; 1 for manual timing
  TimingSource source = TimingSource::Manual;
  bool flagged = false;             ///< recording seems not to match the script here
  /// How sure the acoustic aligner is of the start and the end: their posterior standard
  /// deviations, s (0: not known, e.g. another aligner or a chart read from a file). Evidence
  /// for the timing flags (pipeline/timing_flags.hpp); not written to chart files.
  double startSdSec = 0.0;
  double endSdSec = 0.0;

  friend bool operator==(const TimedWord&, const TimedWord&) = default;
};

struct TimedPhone {
  std::string phone;       ///< CMU ARPAbet without stress digit ("AH", "JH")
  double startSec = 0.0;
  double endSec = 0.0;
  int wordIndex = -1;      ///< index into TimingChart::words, -1 if none
  double confidence = 1.0; ///< in [0, 1]

  friend bool operator==(const TimedPhone&, const TimedPhone&) = default;
};

struct TimingChart {
  std::vector<TimedWord> words;   ///< in script order
  std::vector<TimedPhone> phones; ///< empty unless an aligner produced phone boundaries
  /// The script's language (core::language()); "" = English, the default, which the chart
  /// files do not name.
  std::string language;

  friend bool operator==(const TimingChart&, const TimingChart&) = default;
};

/// "manual", "energy", "acoustic", "fallback", "locked".
std::string_view toString(TimingSource source);
/// Inverse of toString(TimingSource); nullopt for another name.
std::optional<TimingSource> timingSourceFromString(std::string_view name);

/// The emotion tags a chart may use: "", "none" (the thesis interface's default), and the name
/// and aliases of every emotion in core/data/emotions/ (expressions.hpp). A chart naming another
/// emotion is rejected with the list of valid ones.
const std::vector<std::string>& knownEmotions();

/// The emotion tag as stored in TimedWord::emotion: matched case-insensitively against
/// knownEmotions(), lower-cased, and "none" (the thesis interface's default "None") becomes "".
/// nullopt for an unknown emotion.
std::optional<std::string> canonicalEmotion(std::string_view tag);

/// Where a chart's words overlap: `later` starts more than the tolerance before `earlier`
/// (a word before it) ends.
struct WordOverlap {
  std::size_t earlier = 0;  ///< index into the words
  std::size_t later = 0;    ///< index into the words, > earlier
};

/// The first word that starts more than `toleranceSec` before an earlier word ends (words must
/// follow each other; touching is fine), or nullopt. The keyframe engine shares a word's frames
/// among its phonemes, so an overlap cuts the phonemes of the earlier word.
std::optional<WordOverlap> firstOverlap(const std::vector<TimedWord>& words, double toleranceSec);

/// "'Hello' (0.000-0.417 s) and 'world' (0.208-0.833 s) overlap": the two words with their
/// times in seconds, or in frames at `fps` when given ("'Hello' (frames 0-10) and ...").
std::string describeOverlap(const TimedWord& earlier, const TimedWord& later,
                            std::optional<double> fps = std::nullopt);

/// "'Hello' (0.000-0.417 s)", or "'Hello' (frames 0-10)" at `fps`: one word as describeOverlap()
/// names it.
std::string describeWord(const TimedWord& word, std::optional<double> fps = std::nullopt);

/// Rounds every word and phone time of `chart` to the microsecond, the precision every timing
/// file is written at, so a chart read back from its own files (sync --corrections) holds the
/// same numbers as the one that wrote them.
void roundTimesToMicrosecond(TimingChart& chart);

/// Frame rates an animation can have (a film's 24 to a 1000 fps high-speed camera); frame
/// numbers of times up to kMaxChartSec at any of them fit an int.
inline constexpr double kMinFps = 1.0;
inline constexpr double kMaxFps = 1000.0;
/// The latest time a timing chart can hold: one day of audio.
inline constexpr double kMaxChartSec = 24.0 * 3600.0;

/// Seconds -> frame number at `fps` (frame 0 starts at 0 s), rounded to the nearest frame
/// (halves away from zero): frame = round(seconds * fps). A time within half a microsecond
/// (the precision of every timing file) of a half frame is that half frame, so a thesis
/// chart's 14.5 at 25 fps is frame 15 however its seconds were rounded. Precondition: fps > 0.
int secondsToFrame(double seconds, double fps);
/// Frame number -> seconds at `fps`: seconds = frame / fps. Precondition: fps > 0.
double frameToSeconds(double frame, double fps);

}  // namespace speaku2::core
