#pragma once
// Batch processing: many recordings with their scripts through pipeline::Session, in parallel
// worker threads (each with its own Sessions, so models load once per worker), with resume by
// content hash, deterministic sharding across machines, progress and a summary report.
//
// Inputs: a folder (each audio file paired with the same-named .txt script, recursively; outputs
// mirror the sub-folders) or a manifest TSV (see parseManifest).

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "speaku2/pipeline/sync.hpp"

namespace speaku2::pipeline {

/// One recording to process (or an input problem to report as a failed item).
struct BatchItem {
  std::string name;                       ///< output name relative to OUTDIR ("sub/take1"); unique
  std::filesystem::path audioPath;        ///< empty when the audio is missing
  std::optional<std::filesystem::path> scriptPath;  ///< script file, if not inline
  std::optional<std::string> inlineScript;          ///< manifest: the script text itself
  /// No script (a folder's audio without NAME.txt, a manifest line of one column or with
  /// script "-"): the speech is recognised and aligned as `sync` without --script does, and
  /// its words written to OUTDIR/NAME.transcript.txt.
  bool recognise = false;
  std::map<std::string, std::string> settings;      ///< per-line settings (fps=30, schema=10, ...)
  std::string origin;                     ///< "manifest.tsv: line 7" or the audio/script path
  std::string error;                      ///< non-empty: a problem found before processing
};

struct BatchInputs {
  std::vector<BatchItem> items;  ///< sorted by name; items with `error` fail without processing
};

/// Per-line setting names a manifest accepts, with what they set in SyncOptions.
const std::vector<std::string>& manifestSettingNames();

/// Parses a manifest: one item per line, TAB-separated columns
///   audio <TAB> script [<TAB> name] [<TAB> key=value ...]
/// `script` is a path to a text file if such a file exists; a value that looks like a path
/// (looksLikeScriptPath: a '/', an extension such as .txt, a folder) but is no file makes the
/// line an error; anything else is the script text itself. `name` defaults to the audio file's stem; "-" or empty = default.
/// Columns from the 3rd on that contain '=' are settings (see manifestSettingNames()).
/// Blank lines and lines starting with '#' are skipped; a first line starting with "audio"
/// TAB is a header. Paths are relative to the manifest's folder; so are the files the calibration,
/// lexicon, map and schema settings name, when such a file is there (else the value is kept as
/// given: a built-in name, or a path relative to the current folder).
/// A bad line (missing file, unknown setting, a setting value that is not a number...) becomes
/// an item with `error` ("manifest.tsv: line 7: ..."); the rest still run. Throws InputError
/// when no line names an item, or when two lines write the same output name (case-insensitive),
/// naming both lines: nothing can run until the manifest says which line writes where.
BatchInputs parseManifest(std::string_view text, const std::filesystem::path& manifestPath);

/// True for the recordings a folder input picks up: .wav .flac .ogg .aif .aiff, any case.
bool isAudioExtension(const std::filesystem::path& p);

/// Pairs audio files (.wav .flac .ogg .aif .aiff, any case) with same-named .txt scripts in
/// `folder` and its sub-folders (skipping `exclude`, e.g. OUTDIR inside the input folder, and
/// Speak U2's own outputs such as NAME.chart.txt). An audio file without script is recognised
/// (BatchItem::recognise); a script without audio becomes an error item. Throws InputError for a missing or empty folder.
BatchInputs collectFolder(const std::filesystem::path& folder,
                          const std::optional<std::filesystem::path>& exclude = std::nullopt);

/// Folder or manifest file, by what `input` is.
BatchInputs collectInputs(const std::filesystem::path& input,
                          const std::optional<std::filesystem::path>& exclude = std::nullopt);

/// Marks every item whose output name another item has too (case-insensitive, so outputs do
/// not clash on macOS/Windows shares either) as an error naming the others.
void markDuplicateNames(BatchInputs& inputs);

/// --shard K/N: 1 <= K <= N. Throws InvalidArgument for anything else ("3/2", "0/4", "x").
struct Shard {
  int index = 1;  ///< K, 1-based
  int count = 1;  ///< N
};
Shard parseShard(std::string_view text);

/// 64-bit FNV-1a: stable across machines, compilers and runs (std::hash is not).
std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t seed = 14695981039346656037ull);

/// Whether an item belongs to shard K/N: fnv1a64(name) % N == K - 1. Depends only on the
/// output name, so every machine given the same inputs picks the same items.
bool inShard(const BatchItem& item, const Shard& shard);

/// Content hash of everything that determines an item's outputs: the audio bytes, the script
/// text, the item's settings and `settingsKey` (the batch-wide options). 16 hex digits.
/// Throws InputError if the audio or script cannot be read.
std::string inputHash(const BatchItem& item, std::string_view settingsKey);

/// Result of one item, one row of the summary.
struct BatchRecord {
  std::string name;
  std::string status;         ///< "ok" | "failed"
  bool resumed = false;       ///< skipped by --resume (numbers are from the finished run)
  std::string audio;          ///< audio path as given
  double audioSec = 0.0;
  double processingSec = 0.0;
  std::string aligner;
  std::string language;  ///< the script's language when not English ("it"); "" = English
  double meanConfidence = 0.0;
  int flaggedWords = 0;
  int words = 0;
  std::string inputHash;
  std::string error;          ///< failed: the message
  std::vector<std::string> outputs;  ///< files written, relative to OUTDIR
  /// ok: what sync prints as notes (words flagged, a script that may not be the recording's,
  /// letter-rule words, narrow-band audio); TSV: one cell, " | " between notes.
  std::vector<std::string> notes;
  /// The per-item record only (OUTDIR/.speaku2-batch/NAME.json, written after the outputs):
  /// each output's size and FNV-1a 64 hash as written, which --resume checks before it skips
  /// the line. Empty in a record of an earlier version: --resume then redoes the line.
  struct OutputCheck {
    std::string file;  ///< relative to OUTDIR, as in outputs
    std::uint64_t bytes = 0;
    std::string hash;  ///< fnv1a64 of the content, decimal
  };
  std::vector<OutputCheck> outputChecks;
};

struct BatchSummary {
  std::string shard;  ///< "1/1", "2/4"
  std::vector<BatchRecord> records;  ///< sorted by name
  int failed() const;
  int ok() const;
  /// Seconds of audio of the recordings that were lip-synced (status ok); a failed line's
  /// audio_sec is its recording's length, not counted here.
  double audioSec() const;
};

/// batch-summary.tsv: a header line, then one record per line (columns in the header).
std::string formatSummaryTsv(const BatchSummary& summary);
/// batch-summary.json: {"version":1,"shard":"1/1","totals":{...},"items":[...]}.
std::string formatSummaryJson(const BatchSummary& summary);
/// Reads a summary written by formatSummaryTsv or formatSummaryJson (by content).
/// Throws InputError naming the file and line/field.
BatchSummary parseSummary(std::string_view text, std::string_view sourceName);
/// Merges shard summaries: per name, the rows of one summary (two rows of one name, a.wav and
/// a.flac both refused, stay two); when a name appears in more than one summary, the rows of
/// the later one win unless only the earlier one has an "ok" row. Sets shard to "merged".
BatchSummary mergeSummaries(const std::vector<BatchSummary>& parts);

/// A finished item's record, kept in OUTDIR/.speaku2-batch/NAME.json for --resume.
std::string formatRecordJson(const BatchRecord& record);
std::optional<BatchRecord> parseRecordJson(std::string_view text);

enum class ProgressMode { Auto, Bar, Json, None };
ProgressMode parseProgressMode(std::string_view text);  ///< bar|json|none|auto

struct BatchOptions {
  SyncOptions sync;        ///< batch-wide options (per-line settings override them)
  int jobs = 1;            ///< worker threads
  bool resume = false;
  Shard shard;
  ProgressMode progress = ProgressMode::Auto;
  std::filesystem::path outDir;
};

/// Progress state handed to the reporter after every item.
struct BatchProgress {
  int filesDone = 0;
  int filesTotal = 0;
  int filesFailed = 0;
  double audioSecDone = 0.0;
  double audioSecTotal = 0.0;  ///< from the audio headers, probed before the batch starts
  double audioSecResumed = 0.0;  ///< the part of audioSecDone skipped by --resume (no time spent)
  double audioSecFailed = 0.0;   ///< the part of audioSecDone that failed (mostly before any work)
  double elapsedSec = 0.0;
  /// The order the recordings are taken in ("interleaved": shortest, longest, next shortest,
  /// next longest, ...); in the "start" JSON event.
  std::string order;
  /// Seconds left, from the audio seconds lip-synced so far:
  /// elapsed * (total - done) / (done - resumed - failed); < 0 unknown.
  double etaSec() const;
};

/// One terminal line: "[#####.....]  12/40 files  0.52/1.73 h audio  ETA 3m12s  1 failed".
std::string formatProgressBar(const BatchProgress& p, int barWidth = 24);
/// One JSON line (no newline) for an event: "start", "file" (with the record) or "done".
std::string formatProgressJson(std::string_view event, const BatchProgress& p,
                               const BatchRecord* record = nullptr);

/// Runs the batch: selects the shard, skips finished items on resume, processes the rest on
/// `options.jobs` threads, writes per-item records and OUTDIR/batch-summary.{tsv,json}
/// (batch-summary.K-of-N.{tsv,json} for a shard). A failing item is recorded and the others go
/// on. `progressOut` receives progress lines (nullptr: none). Throws InputError only for
/// problems that stop everything (OUTDIR not writable, nothing to do).
BatchSummary runBatch(const BatchInputs& inputs, const BatchOptions& options,
                      std::ostream* progressOut);

/// The note batch prints when `jobs` workers of `threads` cores each ask for more than the
/// machine's `cores` (0: unknown): the threads then take turns, each worker's extra decoders
/// cost memory, and --jobs alone spreads many files better. Empty when they fit, when
/// threads is 1 (--jobs alone is not this note's business) or cores is unknown.
std::string oversubscriptionNote(int jobs, int threads, unsigned cores);

/// Summary file stem for a shard: "batch-summary" or "batch-summary.2-of-4".
std::string summaryStem(const Shard& shard);

/// The shard a summary's file name carries: "batch-summary.2-of-4.json" -> 2/4 (any stem, any
/// extension: NAME.K-of-N.EXT with 1 <= K <= N); nullopt for a name without one.
std::optional<Shard> shardOfSummaryName(const std::filesystem::path& summary);

/// Before batch-merge: the summaries whose names carry a shard (shardOfSummaryName) must cover
/// shards 1..N exactly once for each N among them; summaries without a shard in the name are
/// not checked. Throws InputError naming each missing shard (and the summary to pass or the
/// batch --shard to run) or each shard given twice (with both files).
void checkShardCoverage(const std::vector<std::filesystem::path>& summaries);

}  // namespace speaku2::pipeline
