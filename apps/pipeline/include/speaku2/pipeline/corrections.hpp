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
//  * Which words did the user correct? Every sync records the word timing it wrote for an
//    output name in OUTDIR/.speaku2/NAME.history.tsv (timing_history.hpp), each word with what
//    the run did to it. The corrections file is compared with each recorded run; a file word is
//    the user's ("corrected") when no matching word of the run has its times (within the file
//    format's resolution) or when that run had locked it as corrected (an earlier correction,
//    still at the user's time). The run the file was made from is the one that leaves the
//    fewest such words (the oldest on a tie), so re-running the same command compares with the
//    same run and gives the same output (ties: fewer words off the run's times, fewer phone
//    changes, closer times, then the oldest). Every other file word is "kept" (locked at that
//    run's exact times, with its phones), except the neighbours of a word corrected in this
//    round (not an earlier one's: those neighbours already followed it), an added or retyped
//    word, any kept word a corrected word now overlaps, and the kept word beyond a re-aligned
//    run that would keep less than 60% of its previous length: those are re-aligned, so
//    neighbours follow a correction as far as it pushes them. Two words that touched in that
//    run and whose boundary the file did not move touch again (CorrectionPlan::joinedAfter).
//    Without a recorded run every matched file word is locked at the file's times (the file is
//    taken as the animator's timing).
//  * Phones: see planCorrections(); a boundary moved between two phones in the file is a
//    correction of those two phones, not of the word.
//  * Undo: a word that run had locked as corrected, which the file puts back at its times in
//    another recorded run that did not lock it (where the aligner had it), is kept at those
//    times; its neighbours and the words that run had re-aligned next to it are re-aligned.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "speaku2/align/aligner.hpp"
#include "speaku2/core/phonemizer.hpp"
#include "speaku2/core/script.hpp"
#include "speaku2/core/timing.hpp"

namespace speaku2::pipeline {

/// What happened to one script word in a corrections run.
enum class WordEdit {
  Aligned,    ///< no corrections file: aligned as usual
  Corrected,  ///< the user's times, locked exactly
  Kept,       ///< unchanged since the output it was made from, locked at that output's times
  Realigned,  ///< neighbour of a correction (or overlapped by one): aligned again
  Added,      ///< in the script, not in the corrections file: aligned with the script's text
  Retyped,    ///< the file has another word here: aligned with the script's text
};

/// Why a word counts as its WordEdit says: the summary line and the review report give it.
enum class WordReason {
  None,              ///< aligned without a corrections file
  Moved,             ///< corrected: you changed its times
  SharedBoundary,    ///< corrected: its only moved edges are boundaries you moved, shared with
                     ///< the word next to it (one drag in Praat moves both words)
  EarlierRound,      ///< corrected in an earlier round and still at your times (from history)
  Unchanged,         ///< kept: where the run the file was made from had it
  Undone,            ///< kept: a correction undone, back where the aligner had it
  NextToCorrection,  ///< re-aligned: next to a corrected, added or retyped word or an undo
  Overlapped,        ///< re-aligned: a corrected word now overlaps it
  Squeezed,          ///< re-aligned: the re-aligned words next to it had too little time
  Added,             ///< added: in the script, not in the file
  Retyped,           ///< retyped: the file has another word here
};

/// Why, in words, as the review report's `why` column says it: "you moved its times",
/// "shares a boundary you moved", "corrected in an earlier round", ...
std::string_view describe(WordReason reason);

/// "aligned", "corrected", "kept", "realigned", "added", "retyped".
std::string_view toString(WordEdit edit);

/// Inverse of toString(WordEdit); nullopt for another name.
std::optional<WordEdit> wordEditFromString(std::string_view name);

/// The word timing one sync run wrote for an output name, as OUTDIR/.speaku2/NAME.history.tsv
/// records it (timing_history.hpp): what a corrections file made from that run's output is
/// compared with.
struct TimingRecord {
  int run = 0;                         ///< 1, 2, ... in the order the runs were recorded
  double fps = 24.0;                   ///< the run's --fps (frames of its charts)
  std::vector<core::TimedWord> words;  ///< text, startSec, endSec of every script word
  std::vector<WordEdit> edits;         ///< one per word: Aligned without corrections
  /// The phones the run wrote (phone, startSec, endSec, wordIndex into `words`), in time order:
  /// what a kept word's phones and pronunciation come back as. Empty in a history written
  /// before phones were recorded (those runs' words then get their phones aligned again).
  std::vector<core::TimedPhone> phones;
};

/// Recorded runs, oldest first.
using TimingHistory = std::vector<TimingRecord>;

/// A word of the corrections file the script does not have.
struct DroppedWord {
  std::string text;
  double startSec = 0.0;
  double endSec = 0.0;
};

struct CorrectionPlan {
  std::filesystem::path correctionsPath;
  std::string formatName;                 ///< "textgrid", "tsv", "thesis", "json"
  std::optional<std::filesystem::path> historyPath;  ///< NAME.history.tsv, when a run was compared with
  std::optional<int> baseRun;             ///< the recorded run the file was made from
  std::vector<WordEdit> edits;            ///< one per script word
  std::vector<std::string> fileText;      ///< per script word: the file's word (Retyped), else ""
  /// Per script word: the index of the file word it faces in the diff (the same word, or the
  /// file's other word for Retyped); nullopt for Added. Where the word's dominance and emotion
  /// come from (the file's, whatever happens to its times).
  std::vector<std::optional<std::size_t>> fileWord;
  std::vector<align::WordLock> locks;     ///< sorted by word index, non-overlapping
  std::vector<DroppedWord> dropped;       ///< file words the script lacks, in file order
  std::vector<WordReason> reasons;        ///< one per script word: why its edit is what it is
  /// Per script word: how many boundaries between its phones the file moved (a phones tier,
  /// a JSON chart's phones); those phones are locked at the file's times.
  std::vector<int> movedPhoneEdges;
  /// Boundaries that the file moved and two corrected words share (WordReason::SharedBoundary).
  int sharedBoundaries = 0;
  /// Words i that end where word i + 1 starts, and must still (align::AlignInput::joinedAfter):
  /// they touched in the run the file was made from and the file did not move that boundary.
  std::vector<std::size_t> joinedAfter;
  /// Per script word: why the aligner did not place it itself (spread by phoneme count, or its
  /// energy fallback), "" otherwise. Set by alignWithCorrections.
  std::vector<std::string> alignNotes;
  /// Counts for messages: corrected, kept, realigned, added, retyped, dropped.
  int count(WordEdit edit) const;
  int count(WordReason reason) const;
};

/// Frame rates a thesis chart is checked against when its --fps looks wrong: film, PAL, NTSC
/// and their doubles, with the NTSC drop rates.
inline constexpr double kCommonFps[] = {23.976, 24, 25, 29.97, 30, 48, 50, 59.94, 60};

/// Resolution of a corrections file's times: two times closer than this are the same time.
/// Thesis chart: half a frame at `fps` (its times are whole frames); the others store at
/// least milliseconds (words.tsv is exact, Audacity and TextGrid exports 6 decimals), so 0.5 ms.
double correctionToleranceSec(std::string_view formatName, double fps);

/// Checks that a chart's words follow each other in time, as `keys` and `sync --corrections`
/// read a chart (docs/charts.md). A word that starts more than `toleranceSec` before the word
/// on the line before it starts is out of order, in any chart (two lines swapped, a mistyped
/// start): the words are matched to the script in the file's order, so the run would report
/// the wrong words as dropped and added. A word that starts more than `toleranceSec` before an
/// earlier word ends overlaps it: an error unless `overlapsAllowed` (a corrections file, where
/// a boundary moved into a kept neighbour is a correction and the neighbour gives way).
/// `places` says where each word is ("line 7", one per word); with `fps` times are written as
/// frames. Throws InputError "WHO: FILE: line 8: ..." naming both words and what to do.
void checkWordOrder(const core::TimingChart& chart, const std::vector<std::string>& places,
                    double toleranceSec, std::optional<double> fps, bool overlapsAllowed,
                    std::string_view who, std::string_view sourceName);

/// Reads a corrections file in any supported format, told apart by content and extension:
/// Praat TextGrid (long/short text, UTF-8/UTF-16), Audacity label track / words TSV, the
/// thesis chart (frames at `fps`), the JSON chart. `formatName` receives the format's name.
/// Throws InputError naming the file and line for unreadable or malformed files, and for
/// lines out of time order (checkWordOrder, overlaps allowed).
core::TimingChart readCorrections(const std::filesystem::path& path, double fps,
                                  std::string* formatName = nullptr);

/// Decides locks and per-word edits (rules above). `script` is the tokenized script,
/// `corrections` the file's chart, `history` the recorded runs of this output name (empty:
/// none), `toleranceSec` from correctionToleranceSec(). Throws InputError when the file matches
/// none of the script's words, when fewer than half of its words line up with the script's
/// (another recording's file: retyped and dropped words are most of it), or when two
/// corrected words overlap, naming both words and their times.
///
/// Phones (WordLock::phones): a locked word keeps the phones the run the file was made from
/// wrote for it (TimingRecord::phones): its pronunciation and, for a kept word or one corrected
/// in an earlier round, every phone time. A newly corrected word keeps the phone times that
/// still fit inside its new times (kMinPhoneSec per phone from a moved edge); the phones at a
/// moved edge are aligned again inside the word. Where the file's phones (a TextGrid phones
/// tier, a JSON chart's phones) have the same labels as those and move a boundary between two
/// of them, those two phones are locked at the file's times and the word's other phones are
/// aligned again between them. A word whose recorded phones are none of its pronunciations in
/// `pronunciations` (one per script word; empty: not checked) had its pronunciation edited in
/// the lexicon: its phones are aligned again inside its locked times. Without a recorded run
/// every locked word takes the file's phones, when it has them.
CorrectionPlan planCorrections(const std::vector<core::ScriptWord>& script,
                               const core::TimingChart& corrections, const TimingHistory& history,
                               double toleranceSec, std::string_view sourceName,
                               const std::vector<core::Pronunciation>& pronunciations = {});

/// A history of one run that aligned `chart` (every word WordEdit::Aligned) at `fps`: what a
/// sync without corrections records.
TimingHistory alignedHistory(const core::TimingChart& chart, double fps = 24.0);

/// Checks the frame rate a thesis chart (`chartText`, frames) is read at against the runs
/// recorded for its output name. Charts do not store their frame rate; read at the wrong one,
/// every time is scaled by the same factor and no word is where sync put it. When, read at
/// `fps`, more than half of the chart's words are not where any one recorded run wrote them
/// (words that run had locked as corrected count as where it wrote them), while at another rate
/// (a recorded run's, or one of kCommonFps) at most a quarter are not, the chart was written at
/// that rate: throws InputError "<who>: FILE: this chart was written at 30 fps, not at --fps 24
/// (...); pass --fps 30". Returns quietly otherwise (also for an empty history or a chart that
/// does not parse: its reader reports that).
void checkChartFrameRate(std::string_view chartText, double fps, const TimingHistory& history,
                         std::string_view sourceName, std::string_view who);

struct CorrectedAlignment {
  core::TimingChart chart;               ///< every script word; locked ones exact
  CorrectionPlan plan;
  std::vector<std::string> diagnostics;  ///< what was corrected, dropped, spread, and why
};

/// The whole correction step: reads `correctionsPath` (readCorrections), reads the recorded
/// runs `historyPath` when that file exists (OUTDIR/.speaku2/NAME.history.tsv), checks a thesis
/// chart's frame rate (checkChartFrameRate; and when the chart ends after the audio but would
/// not at a higher common rate, throws InputError naming that rate), plans the locks for
/// `input.words` (planCorrections) and aligns with align::alignWithLocks around `aligner`.
/// Every script word that faces a file word (CorrectionPlan::fileWord) takes that word's
/// dominance and emotion: the file says how a word is keyed as well as when. `input` is the
/// usual aligner input without locks. Throws what those functions throw.
CorrectedAlignment alignWithCorrections(const align::Aligner& aligner, const align::AlignInput& input,
                                        const std::filesystem::path& correctionsPath,
                                        const std::filesystem::path& historyPath, double fps);

/// Lower-case, letters/digits/apostrophes only: the form words are matched in.
std::string matchKey(std::string_view word);

namespace detail {
/// A frame rate as messages give it: "24", "29.97".
std::string fpsText(double fps);
}  // namespace detail

}  // namespace speaku2::pipeline
