#pragma once
// Which words to check: a flag calibrated against timing errors (docs/accuracy.md, Flags).
// The aligner marks words the recording may not say (low acoustic confidence, unscripted
// speech beside them); that is rarely where a boundary is wrong. The flag a user sees
// (TimedWord::flagged in the pipeline's chart, the review report, the batch summary) is this
// rule instead: a logistic score over cheap per-word evidence (the aligner's own mark, word
// and phone confidences, durations against the take's pace, pauses beside the word, the level
// just inside and outside its edges), with weights and a threshold fitted on the labelled dev
// sets against "start or end more than 50 ms off" (bench/fit_flags.py, data in
// core/data/flags/timing.tsv).

#include <string>
#include <string_view>
#include <vector>

#include "speaku2/audio/signal.hpp"
#include "speaku2/core/timing.hpp"

namespace speaku2::pipeline {

/// The evidence's names, in the order timingEvidence() fills a row (the columns of
/// core/data/flags/timing.tsv's `weight` lines and of `eval --flag-features`).
const std::vector<std::string>& timingEvidenceNames();

/// One row of evidence per chart word (timingEvidenceNames() order). `aligned` is the
/// aligner's mark per word (TimedWord::flagged as the aligner returned it: "may not match").
/// Reads the signal only for levels around each word's edges (spanLevelsDb). phoneLevelsDb,
/// when given, gets spanLevelsDb() of the chart's phones from the same pass over the signal.
std::vector<std::vector<double>> timingEvidence(const core::TimingChart& chart, const std::vector<bool>& aligned,
                                                const audio::Signal& signal,
                                                std::vector<double>* phoneLevelsDb = nullptr);

/// The weights and threshold of the flag (core/data/flags/timing.tsv).
struct TimingFlagRule {
  double bias = 0.0;
  std::vector<double> weights;  ///< per timingEvidenceNames() entry
  /// A word is flagged when its score, 1 / (1 + exp(-(bias + sum weights[k] * evidence[k]))),
  /// is at least this.
  double threshold = 0.5;
  /// The score of one evidence row, in [0, 1].
  double score(const std::vector<double>& evidence) const;
};

/// Parses a rule file: `bias VALUE`, `threshold VALUE` and one `weight NAME VALUE` line per
/// evidence name (tab-separated; '#' starts a comment line). Throws InputError naming `source`
/// and the line for an unknown name, a missing name, a bad number or a threshold outside (0, 1).
TimingFlagRule parseTimingFlagRule(std::string_view text, const std::string& source);

/// The built-in rule (core/data/flags/timing.tsv), parsed once.
const TimingFlagRule& defaultTimingFlagRule();

/// Sets every aligned word's `flagged` from `rule` and its evidence row; a word the user timed
/// (Locked) or typed by hand (Manual) is never flagged. `evidence` has one row per chart word.
void applyTimingFlags(core::TimingChart& chart, const std::vector<std::vector<double>>& evidence,
                      const TimingFlagRule& rule);

}  // namespace speaku2::pipeline
