#pragma once
// The accuracy harness: align every labelled recording of a folder and score the predicted
// word boundaries (and visemes) against the labels. docs/accuracy.md is produced with it.
//
// Every aligner is scored with the same code.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "speaku2/core/calibration.hpp"
#include "speaku2/core/motion_qc.hpp"
#include "speaku2/core/script.hpp"
#include "speaku2/pipeline/sync.hpp"

namespace speaku2::pipeline {

struct LabelWord {
  double startSec = 0.0;
  double endSec = 0.0;
  std::string word;
};

/// Lower-case letters, digits and apostrophes only ("Printing," -> "printing"), for matching
/// script words to label tokens.
std::string normalizeToken(std::string_view word);

/// Pairs (predicted index, label index) of words that match in order: an edit-distance
/// alignment over normalised tokens, so numbers written differently or a missing word only
/// leave those words unmatched.
std::vector<std::pair<std::size_t, std::size_t>> matchWords(const std::vector<std::string>& predicted,
                                                            const std::vector<std::string>& labels);

/// A label word matched by the predicted words predictedFirst..predictedLast (one word, or
/// the words one typed token became: "etc." -> et cetera, "1999" -> nineteen ninety nine).
struct WordMatch {
  std::size_t predictedFirst = 0;
  std::size_t predictedLast = 0;
  std::size_t label = 0;
};

/// matchWords() for a tokenized script: additionally, the run of words one typed token became
/// matches a single label word equal to the typed token ("etc") or to the run joined.
std::vector<WordMatch> matchScriptWords(const std::vector<core::ScriptWord>& script,
                                        const std::vector<std::string>& labels);

/// Where a labelled word boundary lies, judged on the labels (the truth), not on the
/// alignment: the first labelled word's start, the last one's end, a start after or an end
/// before a pause of the labels (a gap of at least kLabelPauseSec between two labelled words),
/// or a boundary inside connected speech. The first four are next to silence.
enum class LabelBoundary {
  FirstStart,   ///< start of the line's first labelled word
  LastEnd,      ///< end of its last labelled word
  PauseStart,   ///< a start after a pause inside the line
  PauseEnd,     ///< an end before a pause inside the line
  Connected,    ///< between two labelled words that touch (or nearly)
};
inline constexpr std::size_t kLabelBoundaryKinds = 5;
/// A gap between two labelled words of at least this much is a pause, s (MFA's shortest
/// silence, 3 frames of 10 ms; the aligners' own pause threshold, acoustic_refine.cpp).
inline constexpr double kLabelPauseSec = 0.03;

/// One matched word boundary by its kind in the labels: signed error aligned - label, s.
struct KindError {
  LabelBoundary kind = LabelBoundary::Connected;
  double errorSec = 0.0;
  /// Broad class (core::phoneClass) of the aligned word's first phone for a start, its last
  /// for an end; "" when unknown.
  std::string phoneClass;
};

struct FileScore {
  std::string name;
  std::size_t labelWords = 0;
  std::size_t matched = 0;
  std::vector<double> errorsMs;  ///< |predicted - label| for the starts and ends of matched words
  /// The same boundaries signed (predicted - label) with their kind and phone class, of the
  /// words a calibration may move (the aligner's own, not fallback ones): what `calibrate`
  /// measures.
  std::vector<core::BoundaryError> boundaries;
  /// Every matched start and end (errorsMs signed) with its kind in the labels.
  std::vector<KindError> kindErrors;
  /// Fraction of 10 ms frames (100 fps) whose viseme group equals the one of the label phones:
  /// predicted from the chart's phones, or from each word's phonemes spread evenly over it when
  /// the aligner gives no phones (naive). Silence and the rest group count as one value;
  /// frames labelled spn or with an unknown phone are not scored.
  double visemeAgreement = 0.0;
  std::size_t visemeFrames = 0;
  double audioSec = 0.0;
  double alignSec = 0.0;         ///< wall time of Session::align (read audio, pronounce, align)
  std::string error;             ///< non-empty: the file could not be aligned
  /// With EvalOptions::motion, for a file with phone labels: the motion figures
  /// (core::measureMotion) of the keys the session makes of the alignment, against the labels.
  std::optional<core::MotionQc> motion;
  /// Matched words by whether the aligner flagged them (TimedWord::flagged) and whether they
  /// are off: their start or their end more than kFlagOffMs from the label (formatFlagScores).
  std::size_t flaggedWords = 0, offWords = 0, flaggedOffWords = 0;
  /// Per matched word: the timing flag's evidence (AlignOutcome::flagEvidence of its first chart
  /// word), whether it is off, and whether it is flagged (`eval --flag-evidence`).
  struct FlagSample {
    std::vector<double> evidence;
    bool off = false;
    bool flagged = false;
  };
  std::vector<FlagSample> flagSamples;
  /// The alignment's notes say "the script may not be this recording's" (noteDoubtfulWords).
  bool scriptDoubted = false;
  double meanMs() const;
};

/// A word is "off" for the flag table when its start or end is further than this from the label, ms.
inline constexpr double kFlagOffMs = 50.0;

struct SetScore {
  std::string name;
  std::vector<FileScore> files;
  /// Over all boundaries of all files: mean, median, fractions within 20/50/100 ms.
  double meanMs = 0.0, medianMs = 0.0, within20 = 0.0, within50 = 0.0, within100 = 0.0;
  double worstFileMeanMs = 0.0;
  std::string worstFile;
  std::size_t labelWords = 0, missed = 0, failedFiles = 0;
  double visemeAgreement = 0.0;  ///< frame-weighted
  std::size_t visemeFrames = 0;  ///< frames scored for it (0: no phone labels; shown as "–")
  double realTimeFactor = 0.0;   ///< sum of alignSec / sum of audio seconds
  /// The files' motion figures pooled (MotionQc::operator+=: shares over all their phones and
  /// frames, the median over all leads); motionFiles = how many files have them.
  core::MotionQc motion;
  std::size_t motionFiles = 0;
};

struct EvalOptions {
  std::filesystem::path dataDir;
  std::vector<std::string> prefixes;  ///< file name prefixes; empty: every labelled file
  std::string schema = "16";          ///< viseme schema for frame agreement
  bool progress = false;              ///< a bar on stderr when it is a terminal
  /// File names (stems, e.g. "lj_LJ001-0026") left out of every set: recordings whose
  /// reference labels are known to be wrong (bench/reference_errors.tsv says why).
  std::vector<std::string> exclude;
  /// 0: off. N >= 2: every set is also scored with a calibration (core/calibration.hpp)
  /// estimated for each file on the set's other files, in N folds by file order (file k in
  /// fold k mod N): an extra set "NAME calibrated (N-fold)" after each. Throws InvalidArgument
  /// for 1, and with a session that applies a calibration of its own.
  std::size_t calibrationFolds = 0;
  /// Also keyframe every aligned file with the session (Session::animate: its strategy, fps,
  /// dominance and schema, as sync keys it) and measure the keys against the file's phone
  /// labels (FileScore::motion). Off: nothing is keyframed.
  bool motion = false;
  /// Align each file to its recognised speech (recogniseScript(), as `sync` without a script)
  /// instead of NAME.txt: what a user without scripts gets. Words the recognition got wrong
  /// count as missed; the viseme agreement compares the mouth.
  bool recognise = false;
  /// The command messages name ("eval", "calibrate").
  std::string command = "eval";
};

/// Scores every NAME.wav in dataDir that has NAME.txt and NAME.words.tsv (and, for visemes,
/// NAME.phones.tsv), or instead of those a Praat/MFA NAME.TextGrid (its word tier, and its
/// phones tier for visemes; formats::textGridToChart()), one set per prefix, named after it
/// (no prefixes: one set named after the folder, e.g. "synth"). A file that fails to align is counted in failedFiles
/// with all its words missed. Throws InputError when the folder has no labelled recordings.
/// A session with SyncOptions::calibrationPath scores its calibrated alignments.
std::vector<SetScore> evaluate(const Session& session, const EvalOptions& options);

/// A note naming the recordings of options.dataDir (those whose names start with one of
/// options.prefixes, or all) that evaluate() leaves out because NAME.txt or the labels are
/// missing, e.g. "eval: 2 recordings in data left out, without a script or labels: a.wav (no
/// a.txt), b.wav (no b.words.tsv or b.TextGrid)"; "" when there is none.
std::string unlabelledNote(const EvalOptions& options);

/// The recordings of `sets` whose labels hardly match their scripts (fewer than half of at
/// least 2 labelled words found in the script: another recording's labels, or the script of
/// another line), e.g. "eval: the labels of 1 recording do not match its script (b: 2 of 31
/// labelled words found in b.txt); its missed words and errors measure the labels, not the
/// aligner: check that b.words.tsv or b.TextGrid labels b's recording"; "" when there is none.
std::string mismatchedLabelsNote(const std::vector<SetScore>& sets, const std::string& command = "eval");

/// Whether a file of this name is one evaluate() and calibrate read in a data folder: a
/// recording (isAudioExtension), NAME.txt, NAME.words.tsv, NAME.phones.tsv or NAME.TextGrid.
bool isLabelSetFile(const std::filesystem::path& p);

/// The calibration (core/calibration.hpp) of `aligner` measured on every matched boundary of
/// every file of `sets` (pooled). Throws InputError when no kind has kMinCalibrationBoundaries
/// boundaries (too few labelled words to measure anything).
core::Calibration measureCalibration(const std::vector<SetScore>& sets, const std::string& aligner);

/// One line per kind: the offset, how many boundaries it was measured on, its phone-class
/// refinements, and the mean absolute error of those boundaries before and after taking them out (in sample, without the
/// clamping applyCalibration() does: an estimate; `eval --calibrate-folds` measures it).
std::string formatCalibrationSummary(const std::vector<SetScore>& sets, const core::Calibration& c);

/// One row per matched word of every set: set, file, word, off (0/1), flagged (0/1), then the
/// evidence (timingEvidenceNames() as the header's last columns), for bench/fit_flags.py.
std::string formatFlagEvidence(const std::vector<SetScore>& sets);

/// How well the flags predict errors, one row per set: matched words, words off (start or end
/// more than kFlagOffMs from the label), flagged words, both, precision = flagged and off /
/// flagged, recall = flagged and off / off ("–" for 0 / 0), and the files whose notes doubt
/// the script (FileScore::scriptDoubted). docs/accuracy.md, Flags.
std::string formatFlagScores(const std::vector<SetScore>& sets, const std::string& aligner);

/// The sets' motion figures (SetScore::motion) as a Markdown table (formatMotionTable(), one
/// row per set with files that have them), and one row per such file when perFile.
std::string formatMotionScores(const std::vector<SetScore>& sets, bool perFile);

/// The sets' errors by boundary kind in the labels (LabelBoundary) as a Markdown table, one
/// row per set and kind, and for each set the four kinds next to silence pooled: count,
/// share of the set's boundaries, mean absolute error, signed median (aligned - label;
/// negative = early), share within 50 ms. A kind with no boundary shows "–". A second table
/// splits the starts and ends next to silence by the class of the word's first / last phone.
std::string formatBoundaryKinds(const std::vector<SetScore>& sets, const std::string& aligner);

/// The sets as a Markdown table (one row per set), and per-file rows when perFile.
std::string formatScores(const std::vector<SetScore>& sets, const std::string& aligner, bool perFile);

}  // namespace speaku2::pipeline
