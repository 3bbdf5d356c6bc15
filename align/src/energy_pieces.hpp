#pragma once
// Long recordings for the energy aligner: the frames are cut at long pauses into pieces, the
// script's words are assigned to the pieces by a coarse dynamic programme over (piece, word
// boundary) pairs with the duration model, and the fine programme then places all phones in a
// band around that assignment. Memory and time grow linearly with the recording. Private to
// align/.

#include <string>
#include <vector>

#include "frame_scores.hpp"
#include "speaku2/align/segmenter.hpp"
#include "speaku2/audio/features.hpp"

namespace speaku2::align::detail {

/// Boundary frames c_0 = 0 < c_1 < ... < c_M = frames of `features`: piece m is frames
/// [c_m, c_{m+1}). Cuts lie at the centre of the longest pause between islands found in the
/// second half of each stretch of at most maxPieceSec (when the stretch has no pause, at its
/// quietest frame there). One piece when the frames are not longer than maxPieceSec.
std::vector<int> cutAtPauses(const audio::Features& features,
                             const std::vector<SpeechIsland>& islands, double maxPieceSec);

/// Coarse assignment of words to pieces: b_0 = 0 <= b_1 <= ... <= b_M = words, piece m holding
/// words [b_m, b_{m+1}). Minimises, over all monotone assignments,
///   sum_m (rate * E_m - S_m)^2 / (2 var_m) + sum_{0<m<M} cut(b_m),
/// where E_m = the expected seconds of piece m's words (expectedWordSec), S_m = its speech
/// seconds (pieceSpeechSec), rate = total speech / total expected seconds,
/// var_m = (kRateSd * S_m)^2 + kBaseSd^2, and cut(k) costs nothing when word k follows
/// punctuation (pauseBefore) and a fixed amount otherwise. A beam keeps memory and time
/// linear in the number of words (a few hundred boundary candidates per piece).
std::vector<int> assignWordsToPieces(const std::vector<double>& pieceSpeechSec,
                                     const std::vector<double>& expectedWordSec,
                                     const std::vector<bool>& pauseBefore);

/// Everything the piecewise programme needs about the script.
struct PieceScript {
  std::vector<DpUnit> units;            ///< all phones in script order
  std::vector<int> firstUnit;           ///< per word its first unit; back() = units.size()
  std::vector<double> expectedWordSec;  ///< per word (duration table, filled pauses)
  std::vector<bool> pauseBefore;        ///< per word: punctuation before it
};

/// The fine programme over all of `scores`, banded (segmentalAlignBanded): the words assigned to
/// the pieces of cutAtPauses by assignWordsToPieces, each piece's phones spread over its island
/// frames by their expected durations; every phone ends within kBandSec (30 s) of that. Because
/// the programme sees the whole recording, a coarse error (a sentence missing from the script
/// spreads its time over all later pieces) is repaired where it arises instead of shifting the
/// later words. Returns one segment per unit, in frames of `scores`, in order and
/// non-overlapping. Throws InputError (naming `sourceName`, the words and the time range) when
/// no placement fits the band.
DpResult segmentalAlignInPieces(const FrameScores& scores, const audio::Features& features,
                                const std::vector<SpeechIsland>& islands, const PieceScript& script,
                                double maxPieceSec, const std::string& sourceName);

}  // namespace speaku2::align::detail
