#pragma once
// Manual correction: an animator fixes a few word boundaries in Audacity (label track), Praat
// (TextGrid), the thesis' chart or the JSON chart and hands the file back
// (`speaku2 sync AUDIO --script TEXT --corrections FILE -o OUTDIR`). This file decides which
// script words are locked at which times; align::alignWithLocks then re-aligns only the spans
// between locked words. docs/corrections.md explains the rules to users.
//
// Rules (the decisions, in one place):
//  * The script wins on text: it says WHAT is spoken, the corrections file says WHEN. File
//    words are matched to script words by a word-level diff (case and punctuation ignored).
//    A script word with no file word ("added") or facing a different file word ("retyped") is
//    aligned afresh with the script's text; a file word the script lacks ("dropped") is
//    reported with its times and not animated. To change the words, edit the script.
//  * Which words did the user correct? If OUTDIR holds the previous output NAME.words.tsv, a
//    file word whose times differ from it by more than the file format's resolution is
//    "corrected" (locked at the file's times); unchanged words are "kept" (locked at the
//    previous output's exact times), except the neighbours of a corrected, added or retyped
//    word, any kept word a corrected word now overlaps, and the kept word beyond a re-aligned
//    run that would keep less than 60% of its previous length: those are re-aligned, so
//    neighbours follow a correction as far as it pushes them. Without a previous output every matched file word is
//    locked at the file's times (the file is taken as the animator's timing).
//
// (Owner: batch/corrections work.)

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "speaku2/align/aligner.hpp"
#include "speaku2/core/script.hpp"
#include "speaku2/core/timing.hpp"

namespace speaku2::pipeline {

/// What happened to one script word in a corrections run.
enum class WordEdit {
  Aligned,    ///< no corrections file: aligned as usual
  Corrected,  ///< the user's times, locked exactly
  Kept,       ///< unchanged since the previous output, locked at its previous times
  Realigned,  ///< neighbour of a correction (or overlapped by one): aligned again
  Added,      ///< in the script, not in the corrections file: aligned with the script's text
  Retyped,    ///< the file has another word here: aligned with the script's text
};

/// "aligned", "corrected", "kept", "realigned", "added", "retyped".
std::string_view toString(WordEdit edit);

/// A word of the corrections file the script does not have.
struct DroppedWord {
  std::string text;
  double startSec = 0.0;
  double endSec = 0.0;
};

struct CorrectionPlan {
  std::filesystem::path correctionsPath;
  std::string formatName;                 ///< "textgrid", "tsv", "thesis", "json"
  std::optional<std::filesystem::path> previousPath;  ///< the previous output compared with
  std::vector<WordEdit> edits;            ///< one per script word
  std::vector<std::string> fileText;      ///< per script word: the file's word (Retyped), else ""
  std::vector<align::WordLock> locks;     ///< sorted by word index, non-overlapping
  std::vector<DroppedWord> dropped;       ///< file words the script lacks, in file order
  /// Counts for messages: corrected, kept, realigned, added, retyped, dropped.
  int count(WordEdit edit) const;
};

/// Resolution of a corrections file's times: two times closer than this are the same time.
/// Thesis chart: half a frame at `fps` (its times are whole frames); the others store at
/// least milliseconds (words.tsv is exact, Audacity and TextGrid exports 6 decimals), so 0.5 ms.
double correctionToleranceSec(std::string_view formatName, double fps);

/// Reads a corrections file in any supported format, told apart by content and extension:
/// Praat TextGrid (long/short text, UTF-8/UTF-16), Audacity label track / words TSV, the
/// thesis chart (frames at `fps`), the JSON chart. `formatName` receives the format's name.
/// Throws InputError naming the file and line for unreadable or malformed files.
core::TimingChart readCorrections(const std::filesystem::path& path, double fps,
                                  std::string* formatName = nullptr);

/// Decides locks and per-word edits (rules above). `script` is the tokenized script,
/// `corrections` the file's chart, `previous` the previous output (nullopt: none),
/// `toleranceSec` from correctionToleranceSec(). Throws InputError when the file matches none
/// of the script's words, or (no previous output) when two corrected words overlap, naming
/// both words and their times.
CorrectionPlan planCorrections(const std::vector<core::ScriptWord>& script,
                               const core::TimingChart& corrections,
                               const std::optional<core::TimingChart>& previous,
                               double toleranceSec, std::string_view sourceName);

struct CorrectedAlignment {
  core::TimingChart chart;               ///< every script word; locked ones exact
  CorrectionPlan plan;
  std::vector<std::string> diagnostics;  ///< what was corrected, dropped, spread, and why
};

/// The whole correction step: reads `correctionsPath` (readCorrections), reads the previous
/// output `previousWords` when that file exists (a words TSV), plans the locks for
/// `input.words` (planCorrections) and aligns with align::alignWithLocks around `aligner`.
/// `input` is the usual aligner input without locks. Throws what those functions throw.
CorrectedAlignment alignWithCorrections(const align::Aligner& aligner, const align::AlignInput& input,
                                        const std::filesystem::path& correctionsPath,
                                        const std::filesystem::path& previousWords, double fps);

/// Lower-case, letters/digits/apostrophes only: the form words are matched in.
std::string matchKey(std::string_view word);

}  // namespace speaku2::pipeline
