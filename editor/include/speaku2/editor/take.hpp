#pragma once
// One take in the browser editor (`speaku2 edit`): its recording, script and output folder,
// the timing the editor shows, and saving a correction through the pipeline's corrections API
// (pipeline::Session::run with a corrections file), so the editor changes nothing the command
// line would not. docs/editor.md explains it to users.

#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "speaku2/audio/signal.hpp"
#include "speaku2/pipeline/sync.hpp"

namespace speaku2::editor {

/// Where a take comes from and where its outputs go.
struct TakeSource {
  std::filesystem::path audioPath;
  std::string scriptText;
  std::string scriptName = "script";  ///< for messages
  std::filesystem::path outDir;
  std::string name;                   ///< NAME of OUTDIR/NAME.<ext>; may name a sub-folder
};

/// A take's files the editor writes besides the outputs, all inside OUTDIR (NAME's folder).
struct TakeFiles {
  std::filesystem::path corrections;  ///< NAME.edit.json: the JSON chart Save hands to sync --corrections
  std::filesystem::path recovery;     ///< .speaku2/NAME.edit-recovery.json: unsaved edits
  std::filesystem::path record;       ///< .speaku2/NAME.edit-source.json: audio and script
};

/// The files above for `name` in `outDir`.
TakeFiles takeFiles(const std::filesystem::path& outDir, const std::string& name);

/// Writes .speaku2/NAME.edit-source.json ({"audio": ..., "script": ...}), so `speaku2 edit
/// OUTDIR` finds the recording and the script again. Throws what writeFileAtomically throws.
void writeTakeRecord(const TakeSource& source);

/// Reads that record for `name` in `outDir`; nullopt when there is none. Throws InputError for
/// a damaged one, naming the file.
std::optional<TakeSource> readTakeRecord(const std::filesystem::path& outDir, const std::string& name);

/// A word as the page sends it on Save.
struct EditedWord {
  double startSec = 0.0;
  double endSec = 0.0;
  std::optional<double> dominance;  ///< in [0, 1]
  std::string emotion;              ///< "" = none, else one of core::knownEmotions()
};

/// A phone as the page sends it on Save (one per chart phone, in order; label and word from
/// the chart).
struct EditedPhone {
  double startSec = 0.0;
  double endSec = 0.0;
};

/// What Save did.
struct SaveResult {
  std::vector<std::filesystem::path> written;  ///< outputs, as sync prints them
  double seconds = 0.0;                         ///< wall time of the re-alignment and writing
  std::vector<std::string> diagnostics;
};

class Take {
 public:
  /// `session` keys and writes with the run's options and must outlive the take. Loads nothing.
  Take(const pipeline::Session& session, TakeSource source);
  ~Take();

  const TakeSource& source() const { return source_; }

  /// Aligns the take and writes its outputs as `sync` does when OUTDIR holds no run of NAME
  /// (no .speaku2/NAME.history.tsv), else loads the timing of its latest outputs (the words of
  /// NAME.words.tsv, NAME.chart.json or the history, in that order) without writing. Writes
  /// the take record. Idempotent. Throws what Session::run/align throw.
  void open();
  bool isOpen() const;

  /// The page's view of the take as JSON text: words with times, confidence, flag, review
  /// issue and note, lock (corrected), dominance and emotion, the aligner's own times of each
  /// word (where the latest run that did not lock it had it); phones; snapping hints (energy
  /// onsets, seconds); the recovery file's content when there is one. Opens the take first.
  std::string stateJson();

  /// Keys of the current timing with strategy `strategy` ("natural", "classic"), as
  /// NAME.keys.json holds them. Throws InvalidArgument for an unknown strategy.
  std::string keysJson(const std::string& strategy);

  /// The 3D preview: the glb format of the current timing (the demo head, or --rig's file).
  std::string headGlb();

  /// The recording as 16-bit mono WAV at its own rate (at most 48 kHz), for the page to play.
  std::string playbackWav();

  /// Waveform pyramid base: for every kPeakBinSamples samples at the analysis rate, the min
  /// and max as int8 (sample · 127), interleaved min, max.
  std::string peaks();

  /// Spectrogram: per 10 ms frame (256-sample Hann window at 16 kHz), 129 bins from 0 to 8 kHz,
  /// level as uint8 (0 = 80 dB below the loudest bin, 255 = the loudest), frames one after another.
  std::string spectrogram();

  /// Save: checks `words` (one per chart word, in order, times inside the audio, end >= start)
  /// and `phones` (one per chart phone, or none), writes NAME.edit.json (a JSON chart of the
  /// page's words and phones: a chart with phones carries their edges) and runs
  /// sync with it as the corrections file: locked and kept words stay, the spans between them
  /// are re-aligned, every chosen format is written as one set; then deletes the recovery file.
  /// Throws InputError naming the word for bad times, and what Session::run throws.
  SaveResult save(const std::vector<EditedWord>& words, const std::vector<EditedPhone>& phones = {});

  /// Writes `text` (the page's unsaved edits) to the recovery file, atomically.
  void writeRecovery(const std::string& text);
  void removeRecovery();

  /// Audio samples per waveform peak bin at the analysis rate (4 ms).
  static constexpr int kPeakBinSamples = 64;

 private:
  void loadSignal();
  void rebuildPreview(pipeline::AlignOutcome aligned);

  const pipeline::Session& session_;
  TakeSource source_;
  TakeFiles files_;
  std::mutex mutex_;  // one request at a time per take: Save and the views share the state
  bool open_ = false;
  std::optional<audio::Signal> signal_;  // analysis rate
  pipeline::AlignOutcome current_;
  std::optional<pipeline::CorrectionPlan> plan_;
  struct Caches;
  std::unique_ptr<Caches> caches_;
};

}  // namespace speaku2::editor
