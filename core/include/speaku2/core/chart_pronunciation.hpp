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
std::vector<Pronunciation> pronounceChart(const TimingChart& chart, const Phonemizer& phonemizer);

}  // namespace speaku2::core
