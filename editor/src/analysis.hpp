#pragma once
// What the editor page draws besides the timing: the waveform pyramid's base, the spectrogram
// and the snapping hints, computed once per take from the recording at the analysis rate.

#include <string>
#include <vector>

#include "speaku2/audio/signal.hpp"

namespace speaku2::editor {

/// For every `binSamples` samples: min and max as int8 (sample · 127), interleaved.
std::string peakBins(const audio::Signal& signal, int binSamples);

/// Spectrogram frames of 10 ms (kSpectrogramWindow-sample Hann window), bins 0..window/2 as
/// uint8: 255 at the loudest bin of the recording, 0 at kSpectrogramRangeDb below it or less.
std::string spectrogramBytes(const audio::Signal& signal);
inline constexpr int kSpectrogramWindow = 256;
inline constexpr double kSpectrogramRangeDb = 80.0;

/// Snapping hints, seconds, in time order: peaks of the spectral flux (onsets: a consonant's
/// burst, a vowel's start) and the edges of the speech islands (align/segmenter.hpp).
std::vector<double> energyOnsets(const audio::Signal& signal);

}  // namespace speaku2::editor
