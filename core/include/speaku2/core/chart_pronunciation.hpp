#pragma once
// The pronunciation of a timing chart's words, for the keyframe engine (keyframe.hpp).

#include <vector>

#include "speaku2/core/phonemizer.hpp"
#include "speaku2/core/timing.hpp"

namespace speaku2::core {

/// Pronunciations for every word of a chart, in order: each chart word goes through the script
/// tokenizer (so "1999" or "Dr." in a chart are expanded) and the phonemizer, and the slots of
/// its parts are joined. A word the tokenizer finds nothing in ("!") gets no slots (the engine
/// reports it). `source` is the least reliable one used (rules < dictionary < lexicon).
/// Throws what Phonemizer::pronounce throws (Dict mode, unknown word), naming the word.
/// A word whose chart phones are one of its dictionary variants gets that variant
/// (useChartVariants()).
std::vector<Pronunciation> pronounceChart(const TimingChart& chart, const Phonemizer& phonemizer);

/// Makes the pronunciation of each word the variant its chart phones show: when the phones of
/// word i (TimedPhone::wordIndex, in time order) spell prons[i].variants[v] in ARPAbet and not
/// prons[i].slots, the two change places ("knew" aligned as N Y UW keys N Y UW, not the
/// dictionary's first N UW). Words without phones, or whose phones match neither, keep theirs.
/// Precondition: prons.size() == chart.words.size().
void useChartVariants(const TimingChart& chart, std::vector<Pronunciation>& prons);

}  // namespace speaku2::core
