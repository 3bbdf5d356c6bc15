#pragma once
// The review report written next to a sync's outputs: NAME.review.tsv (one row per word, the
// words to listen to first) and NAME.review.txt (the same for a person), so an animator knows
// where to listen before correcting (docs/corrections.md).

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "speaku2/core/timing.hpp"
#include "speaku2/pipeline/corrections.hpp"

namespace speaku2::pipeline {

/// Words aligned with a confidence below this count toward "the script may not be this
/// recording's" (with the words the aligner marks as possibly not said). The review lists the
/// flagged words (TimedWord::flagged, the calibrated timing flag: timing_flags.hpp) instead.
inline constexpr double kReviewLowConfidence = 0.5;

/// A word re-aligned around a correction (WordEdit::Realigned) with a confidence below this is
/// listed as low-confidence: the acoustic aligner's own "may not match" threshold
/// (AcousticOptions::flagBelowConfidence).
inline constexpr double kReviewRealignedConfidence = 0.25;

/// Why a row is in the report, most urgent first.
enum class ReviewIssue {
  Mismatch,       ///< suspected script mismatch: retyped/added/dropped in a corrections file
  LowConfidence,  ///< flagged (its start or end may be more than 50 ms off), or not placed by the aligner
  None,           ///< nothing to check
};

struct ReviewRow {
  std::optional<std::size_t> wordIndex;  ///< chart word (0-based); nullopt for a dropped word
  std::string word;
  double startSec = 0.0;
  double endSec = 0.0;
  double confidence = 1.0;
  std::string source;  ///< TimingSource name ("acoustic", "locked", ...); "file" for dropped
  std::string edit;    ///< WordEdit name, or "dropped"
  ReviewIssue issue = ReviewIssue::None;
  std::string note;    ///< what to check, in words
  bool flagged = false;  ///< TimedWord::flagged: its start or end may be more than 50 ms off
  /// Why the word counts as its edit says (corrections runs): "you moved its times", "shares a
  /// boundary you moved with the word next to it", "next to a correction", ...; "" otherwise.
  std::string why;
};

/// One row per chart word (plus one per dropped corrections word), ordered: mismatches, then
/// low-confidence words by rising confidence, then the rest in time order. `plan` may be null
/// (a sync without corrections). A flagged word (TimedWord::flagged) is low-confidence, and so
/// is, in a corrections run, a word the aligner did not place itself (CorrectionPlan::alignNotes:
/// spread, or its energy fallback), with that reason as its note, and a re-aligned word below
/// kReviewRealignedConfidence.
std::vector<ReviewRow> buildReview(const core::TimingChart& chart, const CorrectionPlan* plan);

/// Header "rank	issue	word	start	end	confidence	source	edit	word_index	note	why",
/// then the rows in order; seconds with 3 decimals, word_index 1-based ("-" for dropped words).
std::string formatReviewTsv(const std::vector<ReviewRow>& rows);

/// A short text for people: counts (with corrections, why each word counts as it does:
/// "2 corrected (1 you moved, 1 from an earlier round), 22 kept, 3 re-aligned around them (2
/// next to a correction, 1 overlapped by one)"), then each word to check as
/// "  1.234-1.567 s  'word'  low confidence 0.31: NOTE (acoustic)" ("flagged, confidence 0.89:"
/// for a flagged word), mismatches first, then the words
/// a correction touched with why.
std::string formatReviewText(const std::vector<ReviewRow>& rows, std::string_view name,
                             const CorrectionPlan* plan);

}  // namespace speaku2::pipeline
