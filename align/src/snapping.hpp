#pragma once
// Moving word boundaries to acoustic evidence after the duration-model placement.

#include <cstddef>
#include <functional>
#include <vector>

#include "speaku2/audio/features.hpp"
#include "speaku2/core/timing.hpp"

namespace speaku2::align::detail {

/// Word edges next to a pause first move outwards over the energy that is still well above the
/// floor (decays, soft onsets; at most 150 ms after an end, 80 ms before a start, 20 ms kept
/// free between words). Then a word that begins with a stop (p b t d k g) and follows a pause begins at its silent
/// closure, not at the burst: its start moves back to burst - typical closure, never into the
/// previous word. Keeps words in order and non-overlapping; phones of the word follow.
/// The flux of `features` is read only near those starts: when features.flux is empty
/// (FeatureOptions::flux false), fluxOf gives it for the frames asked (audio::fluxOfFrames).
using FluxOfFrames = std::function<std::vector<float>(const std::vector<std::size_t>& frames)>;
void refineBoundaries(core::TimingChart& chart, const std::vector<bool>& startsWithStop,
                      const audio::Features& features, const FluxOfFrames& fluxOf = {});

}  // namespace speaku2::align::detail
