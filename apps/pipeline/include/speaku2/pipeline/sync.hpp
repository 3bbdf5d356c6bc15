#pragma once
// The main job as a library: one recording and its script in, timings and keys out. Used by
// `speaku2 sync` and `speaku2 batch`. A Session holds what is expensive to load (dictionary,
// acoustic model) and is reused for every file a worker processes.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "speaku2/core/animation.hpp"
#include "speaku2/core/phonemizer.hpp"
#include "speaku2/core/expression_layer.hpp"
#include "speaku2/core/timing.hpp"
#include "speaku2/core/viseme_schema.hpp"
#include "speaku2/formats/format.hpp"
#include "speaku2/pipeline/corrections.hpp"
#include "speaku2/pipeline/setting_error.hpp"

namespace speaku2::pipeline {

struct SyncOptions {
  double fps = 24.0;                     ///< animation frame rate
  std::string schema = "16";             ///< viseme schema name or file
  std::optional<std::filesystem::path> mapPath;  ///< group -> target map file
  /// Peak weight of a word's visemes; unset: the strategy's default (1.0 natural, 0.6 classic).
  std::optional<double> dominance;
  std::string blendshapeNode = "visemes";
  std::string aligner = "auto";          ///< auto | acoustic | energy
  /// Cores one recording's alignment may use (the acoustic aligners; AcousticOptions::threads).
  /// The result does not depend on it.
  int threads = 1;
  /// Boundary offsets to take out of every alignment (`speaku2 calibrate`'s file,
  /// core/calibration.hpp); it must have been measured for the same aligner.
  std::optional<std::filesystem::path> calibrationPath;
  std::string strategy = "natural";      ///< keyframe strategy (core::keyframeStrategies())
  std::optional<double> leadMs;          ///< natural: shapes ahead of the sound; unset: default
  double articulation = 1.0;             ///< natural: 0 mumbled, 1 normal, up to 2 exaggerated
  core::PhonemizerOptions g2p;
  /// The expression layer (docs/emotions.md). `emotion`: the line's emotion for every word the
  /// script markup and the chart leave untagged (--emotion, a manifest's emotion=; "" none),
  /// with its intensity in [0, 1].
  std::string emotion;
  std::optional<double> emotionIntensity;
  bool blinks = true;       ///< eye blinks every 2 to 6 s (--blinks off)
  bool questionCue = true;  ///< brows up over a question's last words (--question-cue off)
  bool browsProsody = false;  ///< brow raises on the recording's prominent words (--brows prosody)
  /// Expression target -> rig target map (core::loadExpressionMap); default: ARKit names.
  std::optional<std::filesystem::path> expressionMapPath;
  /// Maya blendShape node of the expression targets; "" = blendshapeNode.
  std::string expressionBlendshape;
  /// Output formats by name (formats::allFormats(), "all" = every one); default: words,
  /// phones, chart, json, mel.
  std::vector<std::string> formats = {"words", "phones", "chart", "json", "mel"};
  /// The user named `formats` one by one (not the default, not "all"): one that cannot be
  /// written at `fps` (the Maya formats at a rate Maya has no unit for) is then an error
  /// before any audio is read; otherwise it is left out with a note.
  bool formatsListed = false;
  /// A user's .glb with morph targets animated by the glb format instead of the demo head.
  std::optional<std::filesystem::path> rigGlb;
  bool progress = false;                 ///< progress on stderr
  /// Also write NAME.review.tsv/.txt (words to listen to first); always on with corrections.
  bool review = false;
};

struct SyncRequest {
  std::filesystem::path audioPath;
  std::string scriptText;
  std::string scriptName = "script";     ///< for messages (file name, or "--script")
  /// scriptName names the one line the script was typed on (a batch manifest line, "list.tsv:
  /// line 3"): messages name that line instead of adding the script's own "line 1".
  bool scriptNamesLine = false;
  std::filesystem::path outDir;
  std::string outputName;                ///< NAME in NAME.<ext>; default: audio file stem
  std::optional<std::filesystem::path> correctionsPath;  ///< locked words (manual correction)
};

/// What aligning one recording gives before keyframing (Session::align).
struct AlignOutcome {
  core::TimingChart chart;
  std::vector<core::Pronunciation> pronunciations;  ///< one per chart word
  std::string alignerUsed;
  double audioSec = 0.0;
  std::vector<std::string> diagnostics;
  std::optional<CorrectionPlan> corrections;  ///< set when corrections were applied
  /// Each chart phone's level in dB relative to the recording's median vowel level (the
  /// natural strategy opens louder vowels wider); empty when the chart has no phones.
  std::vector<double> phoneLevelDb;
  /// Per chart word: a '?' follows it in the script (the question cue); empty without a script.
  std::vector<bool> questionEnds;
  /// Per chart word: its pitch peak and level in the recording; only with --brows prosody.
  std::vector<core::WordProsody> wordProsody;
  /// Per chart word: the aligner marked it as possibly not said, or next to speech the script
  /// lacks (what TimedWord::flagged meant before the pipeline's timing flag replaced it).
  std::vector<bool> mayNotMatch;
  /// Per chart word: the evidence the timing flag was computed from (timingEvidence()).
  std::vector<std::vector<double>> flagEvidence;
};

struct SyncResult {
  core::TimingChart chart;
  std::string alignerUsed;
  std::vector<std::filesystem::path> written;
  double audioSec = 0.0;
  double meanConfidence = 0.0;
  int flaggedWords = 0;
  std::vector<std::string> diagnostics;  ///< e.g. "word 'Anne': letter rules (not in dictionary)"
  std::optional<CorrectionPlan> corrections;  ///< set when request.correctionsPath was given
  /// Index in diagnostics of the note on words that may not match the recording when it ends
  /// in reviewAdvice("sync") (no review report was written), so that a caller with a --review
  /// of its own words that advice (batch); unset otherwise.
  std::optional<std::size_t> reviewAdviceNote;
  /// What the keys were made from (the chart, pronunciations, levels, question ends, prosody),
  /// so a caller can key the same timing again (`speaku2 edit`'s preview with another
  /// strategy) without aligning again.
  AlignOutcome aligned;
};


/// The end of the note on words that may not match the recording when no review report was
/// written: "; COMMAND --review lists them all, sync --corrections fixes them".
std::string reviewAdvice(const std::string& command);

/// Why `name` cannot be an output name ("" when it can): NAME.<ext> must stay inside the
/// output folder, so no ".." folder and not absolute ("scene1/take2", in a sub-folder, and
/// "take..2" are fine), ending in a file name (not "." or "a/"). The one rule of `sync --name`
/// and a batch manifest's name column.
std::string outputNameProblem(const std::string& name);

/// Throws InvalidArgument "sync: --name: output name '../x' must stay inside OUTDIR ..." when
/// outputNameProblem() rejects `name`.
void checkOutputName(const std::string& name);

/// Checks, before any work is done, that `outDir` is a folder a file can be created in, or
/// that it can be created: its nearest existing parent is a writable folder. Creates nothing.
/// Throws InputError naming the folder and what to do (a path that is a file, no permission),
/// prefixed with `command` ("sync: output path x is not a folder; give a folder with -o").
void checkOutputDir(const std::filesystem::path& outDir, const std::string& command = "sync");

class Session {
 public:
  explicit Session(SyncOptions options);
  ~Session();
  /// Aligns, keyframes and writes every requested format atomically into request.outDir
  /// (created with its parents, and NAME's sub-folder, when the files are written), then
  /// records the word timing it wrote in OUTDIR/.speaku2/NAME.history.tsv (timing_history.hpp)
  /// for later corrections. Throws InvalidArgument for an output name outputNameProblem()
  /// rejects, and speaku2::Error subclasses with file/time/what-to-do messages.
  SyncResult run(const SyncRequest& request) const;
  const SyncOptions& options() const;
  /// Loads the audio, tokenizes and pronounces the script and aligns it; writes nothing. The
  /// note on flagged words (in diagnostics) lists every one of them and advises checking the
  /// script there; run()'s instead points to the review report.
  /// Throws InputError for bad audio, an empty script or a script that does not fit.
  /// With `correctionsPath`, the file's words are locked as planCorrections() decides
  /// (compared with the runs recorded in `historyPath`, OUTDIR/.speaku2/NAME.history.tsv, when
  /// that file exists) and only the spans between locks are aligned (align::alignWithLocks).
  AlignOutcome align(const std::filesystem::path& audioPath, const std::string& scriptText,
                     const std::string& scriptName,
                     const std::optional<std::filesystem::path>& correctionsPath = std::nullopt,
                     const std::filesystem::path& historyPath = {}) const;
  /// The keys run() writes for `aligned`: the session's strategy, schema, target map, fps,
  /// dominance and blendshape node, then the expression layer (emotions, question cue, blinks;
  /// core/expression_layer.hpp). Throws what KeyframeStrategy::animate throws.
  core::Animation animate(const AlignOutcome& aligned) const;
  /// What every output format of one take is rendered from (formats::renderFormats):
  /// `aligned`'s chart, pronunciations and length, `animation`, and this session's schema,
  /// target map, fps and --rig; `audioPath` and `name` as the files name them. run() writes
  /// its formats from it; the editor renders the head's glb from it.
  formats::ExportContext exportContext(const AlignOutcome& aligned, const core::Animation& animation,
                                       const std::filesystem::path& audioPath, const std::string& name) const;
  /// animate() without the expression layer.
  core::Animation animateVisemes(const AlignOutcome& aligned) const;
  /// The viseme schema the session keys with (SyncOptions::schema, loaded).
  const core::VisemeSchema& schema() const;
  /// Name of the aligner this session uses ("energy", "acoustic": "auto" resolved).
  std::string alignerName() const;

 private:
  /// align() without the note on flagged words, whose advice depends on the caller.
  AlignOutcome alignWords(const std::filesystem::path& audioPath, const std::string& scriptText,
                          const std::string& scriptName,
                          const std::optional<std::filesystem::path>& correctionsPath,
                          const std::filesystem::path& historyPath, bool scriptNamesLine = false) const;

  /// Notes on expression targets the map or the glb's rig lacks; throws InvalidArgument when
  /// the emotion the user named (SyncOptions::emotion) cannot show there at all.
  void noteExpressionTargets(const core::Animation& animation, std::vector<std::string>& diagnostics) const;

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace speaku2::pipeline
