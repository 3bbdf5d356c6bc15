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

// Why word i counts as its edit says, for the review's why column.
std::string whyOf(const CorrectionPlan& plan, std::size_t i) {
  std::string why(describe(plan.reasons[i]));
  if (i < plan.movedPhoneEdges.size() && plan.movedPhoneEdges[i] > 0) {
    const int n = plan.movedPhoneEdges[i];
    why += "; " + std::to_string(n) + (n == 1 ? " phone boundary" : " phone boundaries") +
           " you moved, its other phones aligned again inside it";
  }
  return why;
}

// " (1 you moved, 2 sharing the 1 boundary you moved, 1 from an earlier round)": the kinds
// that occur, or "" when there are none to tell apart.
std::string parts(const std::vector<std::pair<int, std::string>>& kinds) {
  std::string out;
  for (const auto& [n, what] : kinds) {
    if (n == 0) continue;
    out += (out.empty() ? " (" : ", ") + std::to_string(n) + " " + what;
  }
  return out.empty() ? out : out + ")";
}

std::string correctedWhy(const CorrectionPlan& plan) {
  const int b = plan.sharedBoundaries;
  return parts({{plan.count(WordReason::Moved), "you moved"},
                {plan.count(WordReason::SharedBoundary),
                 "sharing " + std::string(b == 1 ? "the boundary" : "the " + std::to_string(b) + " boundaries") +
                     " you moved"},
                {plan.count(WordReason::EarlierRound), "from an earlier round"}});
}

std::string keptWhy(const CorrectionPlan& plan) {
  int phones = 0;
  for (std::size_t i = 0; i < plan.edits.size() && i < plan.movedPhoneEdges.size(); ++i) {
    phones += plan.edits[i] == WordEdit::Kept && plan.movedPhoneEdges[i] > 0;
  }
  return parts({{phones, "with phone boundaries you moved"}, {plan.count(WordReason::Undone), "corrections undone"}});
}

std::string realignedWhy(const CorrectionPlan& plan) {
  return parts({{plan.count(WordReason::NextToCorrection), "next to a correction"},
                {plan.count(WordReason::Overlapped), "overlapped by one"},
                {plan.count(WordReason::Squeezed), "pushed along"}});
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
    } else if (!userTimed && plan && i < plan->alignNotes.size() && !plan->alignNotes[i].empty()) {
      r.issue = ReviewIssue::LowConfidence;
      r.note = plan->alignNotes[i];
    } else if (edit == WordEdit::Realigned && w.confidence < kReviewRealignedConfidence) {
      // Aligned again in what the correction left it: a poor fit there is worth a look even
      // when the flag's evidence (fitted on first passes) does not reach its threshold.
      r.issue = ReviewIssue::LowConfidence;
      r.note = "re-aligned around a correction and fits the speech poorly there; check both boundaries";
    } else if (w.flagged && !userTimed) {
      // The calibrated flag (timing_flags.hpp): on the real-speech dev sets about 4 in 10
      // flagged words are more than 50 ms off (docs/accuracy.md, Flags).
      r.issue = ReviewIssue::LowConfidence;
      r.flagged = true;
      r.note = w.source == core::TimingSource::Fallback
                   ? "placed by a fallback (no acoustic match); check both boundaries"
                   : "its start or end may be more than 50 ms off; check both boundaries";
    }
    if (plan && i < plan->reasons.size()) r.why = whyOf(*plan, i);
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
      r.why = "not in the script";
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
  out << "rank\tissue\tword\tstart\tend\tconfidence\tsource\tedit\tword_index\tnote\twhy\n";
  int rank = 0;
  for (const auto& r : rows) {
    out << ++rank << '\t' << issueName(r.issue) << '\t' << core::tsvCell(r.word) << '\t'
        << core::fixedDecimals(r.startSec, 3) << '\t' << core::fixedDecimals(r.endSec, 3) << '\t' << core::fixedDecimals(r.confidence, 3)
        << '\t' << r.source << '\t' << r.edit << '\t'
        << (r.wordIndex ? std::to_string(*r.wordIndex + 1) : std::string("-")) << '\t'
        << core::tsvCell(r.note) << '\t' << core::tsvCell(r.why) << '\n';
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
      << " suspected script mismatches, " << low << " words to check (flagged: start or end may be more "
      << "than 50 ms off, or not placed by the aligner).\n";
  if (plan) {
    out << "Corrections from " << plan->correctionsPath.string() << " (" << plan->formatName << "): "
        << plan->count(WordEdit::Corrected) << " corrected" << correctedWhy(*plan) << ", "
        << plan->count(WordEdit::Kept) << " kept" << keptWhy(*plan) << ", "
        << plan->count(WordEdit::Realigned) << " re-aligned around them" << realignedWhy(*plan) << ", "
        << plan->count(WordEdit::Added) << " added, " << plan->count(WordEdit::Retyped)
        << " retyped, " << plan->dropped.size() << " dropped; "
        << (plan->baseRun ? "compared with the earlier output it was made from (recorded in " +
                                (plan->historyPath ? plan->historyPath->string() : std::string("the history")) + ")"
                          : std::string("no earlier output recorded, so every word in the file is locked"))
        << ".\n";
  }
  if (mismatches + low == 0) {
    out << "Nothing to check.\n";
  } else {
    out << "Listen to these first (times in seconds):\n";
    for (const auto& r : rows) {
      if (r.issue == ReviewIssue::None) break;
      out << "  " << core::fixedDecimals(r.startSec, 3) << "-" << core::fixedDecimals(r.endSec, 3) << " s  '" << r.word << "'  "
          << (r.issue == ReviewIssue::Mismatch ? std::string("MISMATCH: ")
              : (r.flagged ? "flagged, confidence " : "low confidence ") + core::fixedDecimals(r.confidence, 2) + ": ")
          << r.note << " (" << r.source << ")\n";
    }
  }
  if (plan) {
    // The words a correction touched, in time order, with why (kept words unchanged are not).
    std::vector<const ReviewRow*> touched;
    for (const auto& r : rows) {
      if (!r.wordIndex) continue;
      const std::size_t i = *r.wordIndex;
      const bool phones = i < plan->movedPhoneEdges.size() && plan->movedPhoneEdges[i] > 0;
      const bool undone = i < plan->reasons.size() && plan->reasons[i] == WordReason::Undone;
      if (r.edit != "kept" || phones || undone) {
        touched.push_back(&r);
      }
    }
    std::stable_sort(touched.begin(), touched.end(),
                     [](const ReviewRow* a, const ReviewRow* b) { return *a->wordIndex < *b->wordIndex; });
    if (!touched.empty()) out << "What the corrections did (times in seconds):\n";
    for (const ReviewRow* r : touched) {
      out << "  " << core::fixedDecimals(r->startSec, 3) << "-" << core::fixedDecimals(r->endSec, 3) << " s  '"
          << r->word << "'  " << r->edit << ": " << r->why << "\n";
    }
  }
  return out.str();
}

}  // namespace speaku2::pipeline
