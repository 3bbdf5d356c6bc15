// Review report: which words to listen to first, as TSV and as text.
#include "speaku2/pipeline/review.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "speaku2/core/text.hpp"

namespace speaku2::pipeline {
namespace {

std::string_view issueName(ReviewIssue i) {
  switch (i) {
    case ReviewIssue::Mismatch: return "mismatch";
    case ReviewIssue::LowConfidence: return "low-confidence";
    case ReviewIssue::None: return "ok";
  }
  return "ok";
}

}  // namespace

std::vector<ReviewRow> buildReview(const core::TimingChart& chart, const CorrectionPlan* plan) {
  std::vector<ReviewRow> rows;
  for (std::size_t i = 0; i < chart.words.size(); ++i) {
    const auto& w = chart.words[i];
    ReviewRow r;
    r.wordIndex = i;
    r.word = w.text;
    r.startSec = w.startSec;
    r.endSec = w.endSec;
    r.confidence = w.confidence;
    r.source = std::string(core::toString(w.source));
    const WordEdit edit = plan && i < plan->edits.size() ? plan->edits[i] : WordEdit::Aligned;
    r.edit = std::string(toString(edit));
    const bool userTimed = w.source == core::TimingSource::Locked;
    if (edit == WordEdit::Retyped) {
      r.issue = ReviewIssue::Mismatch;
      r.note = "the corrections file says '" + plan->fileText[i] + "' here; aligned as the script's '" +
               w.text + "'";
    } else if (edit == WordEdit::Added) {
      r.issue = ReviewIssue::Mismatch;
      r.note = "not in the corrections file; aligned from the script";
    } else if (w.flagged && !userTimed) {
      r.issue = ReviewIssue::Mismatch;
      r.note = "the recording may not match the script here: this word not said, or speech the script lacks next to it (flagged by the aligner)";
    } else if (!userTimed && w.confidence < kReviewLowConfidence) {
      r.issue = ReviewIssue::LowConfidence;
      r.note = w.source == core::TimingSource::Fallback
                   ? "placed by a fallback (no acoustic match); check both boundaries"
                   : "low confidence; check both boundaries";
    }
    rows.push_back(std::move(r));
  }
  if (plan) {
    for (const auto& d : plan->dropped) {
      ReviewRow r;
      r.word = d.text;
      r.startSec = d.startSec;
      r.endSec = d.endSec;
      r.confidence = 0.0;
      r.source = "file";
      r.edit = "dropped";
      r.issue = ReviewIssue::Mismatch;
      r.note = "in the corrections file but not in the script; not animated (add it to the "
               "script to animate it)";
      rows.push_back(std::move(r));
    }
  }
  std::stable_sort(rows.begin(), rows.end(), [](const ReviewRow& a, const ReviewRow& b) {
    if (a.issue != b.issue) return a.issue < b.issue;
    if (a.issue == ReviewIssue::LowConfidence && a.confidence != b.confidence) {
      return a.confidence < b.confidence;
    }
    return a.startSec < b.startSec;
  });
  return rows;
}

std::string formatReviewTsv(const std::vector<ReviewRow>& rows) {
  std::ostringstream out;
  out << "rank\tissue\tword\tstart\tend\tconfidence\tsource\tedit\tword_index\tnote\n";
  int rank = 0;
  for (const auto& r : rows) {
    out << ++rank << '\t' << issueName(r.issue) << '\t' << core::tsvCell(r.word) << '\t'
        << core::fixedDecimals(r.startSec, 3) << '\t' << core::fixedDecimals(r.endSec, 3) << '\t' << core::fixedDecimals(r.confidence, 3)
        << '\t' << r.source << '\t' << r.edit << '\t'
        << (r.wordIndex ? std::to_string(*r.wordIndex + 1) : std::string("-")) << '\t'
        << core::tsvCell(r.note) << '\n';
  }
  return out.str();
}

std::string formatReviewText(const std::vector<ReviewRow>& rows, std::string_view name,
                             const CorrectionPlan* plan) {
  std::ostringstream out;
  int mismatches = 0, low = 0, words = 0;
  for (const auto& r : rows) {
    mismatches += r.issue == ReviewIssue::Mismatch;
    low += r.issue == ReviewIssue::LowConfidence;
    words += r.wordIndex.has_value();
  }
  out << "Review of " << name << ": " << words << " words, " << mismatches
      << " suspected script mismatches, " << low << " low-confidence words (below "
      << core::fixedDecimals(kReviewLowConfidence, 2) << ").\n";
  if (plan) {
    out << "Corrections from " << plan->correctionsPath.string() << " (" << plan->formatName << "): "
        << plan->count(WordEdit::Corrected) << " corrected, " << plan->count(WordEdit::Kept)
        << " kept, " << plan->count(WordEdit::Realigned) << " re-aligned around them, "
        << plan->count(WordEdit::Added) << " added, " << plan->count(WordEdit::Retyped)
        << " retyped, " << plan->dropped.size() << " dropped; "
        << (plan->baseRun ? "compared with the earlier output it was made from (recorded in " +
                                plan->historyPath->string() + ")"
                          : std::string("no earlier output recorded, so every word in the file is locked"))
        << ".\n";
  }
  if (mismatches + low == 0) {
    out << "Nothing to check.\n";
    return out.str();
  }
  out << "Listen to these first (times in seconds):\n";
  for (const auto& r : rows) {
    if (r.issue == ReviewIssue::None) break;
    out << "  " << core::fixedDecimals(r.startSec, 3) << "-" << core::fixedDecimals(r.endSec, 3) << " s  '" << r.word << "'  "
        << (r.issue == ReviewIssue::Mismatch ? "MISMATCH: " : "low confidence " + core::fixedDecimals(r.confidence, 2) + ": ")
        << r.note << " (" << r.source << ")\n";
  }
  return out.str();
}

}  // namespace speaku2::pipeline
