#pragma once
// Manual correction, private pieces shared by corrections.cpp (which words are locked) and
// corrections_locks.cpp (what else the plan says: shared boundaries, joins, phones).

#include <optional>
#include <vector>

#include "speaku2/core/phonemizer.hpp"
#include "speaku2/core/timing.hpp"
#include "speaku2/pipeline/corrections.hpp"

namespace speaku2::pipeline::detail {

/// A script word's word in the run the file was made from.
struct BaseWord {
  std::optional<std::pair<double, double>> at;  ///< its times there
  std::optional<std::size_t> word;              ///< its index there
};

/// Corrected words (WordReason::Moved) whose only moved edges are boundaries they share with a
/// corrected neighbour that moved the same boundary become WordReason::SharedBoundary;
/// CorrectionPlan::sharedBoundaries counts those boundaries. `bases` one per script word.
void markSharedBoundaries(CorrectionPlan& plan, const std::vector<BaseWord>& bases,
                          const std::vector<core::TimedWord>& file, double toleranceSec);

/// CorrectionPlan::joinedAfter: words that touched in the base run, next to each other there,
/// whose shared boundary the file did not move.
void findJoins(CorrectionPlan& plan, const std::vector<BaseWord>& bases,
               const std::vector<core::TimedWord>& file, double toleranceSec);

/// Per word of `words` (0 .. words.size()), its phones of `phones` in time order: a phone's
/// wordIndex when it has one, else the word around its middle (as the keyframe engine links
/// them).
std::vector<std::vector<core::TimedPhone>> phonesByWord(const std::vector<core::TimedPhone>& phones,
                                                        const std::vector<core::TimedWord>& words);

/// How the file's phones differ from a run's, over the file words matched to a word of the run
/// whose phones have the same labels. What tells two runs with the same word times apart.
struct PhoneChanges {
  std::size_t count = 0;  ///< phone times more than the tolerance from the run's
  double offSec = 0.0;    ///< the other phone times' distance from the run's, summed
};

/// PhoneChanges of the file against `run` (`runWord`: per file word, its word in the run).
PhoneChanges phoneChanges(const core::TimingChart& file, const TimingRecord& run,
                          const std::vector<std::optional<std::size_t>>& runWord, double toleranceSec);

/// Sets WordLock::phones and CorrectionPlan::movedPhoneEdges for every lock of `plan`
/// (planCorrections' rules on phones). `base` is the run the file was made from (null: none),
/// `bases` per script word its word in that run, `pronunciations` one per script word (empty:
/// not checked).
void lockPhones(CorrectionPlan& plan, const core::TimingChart& file, const TimingRecord* base,
                const std::vector<BaseWord>& bases, const std::vector<core::Pronunciation>& pronunciations,
                double toleranceSec);

}  // namespace speaku2::pipeline::detail
