#pragma once
// State-level forced alignment of a known phone sequence on senone scores the word pass's
// decoder already computed (PsDecoder::takeScores), with PocketSphinx's own triphones and
// transition matrices (PsModel). It replaces a second decoder run for phone boundaries:
// no acoustic scoring happens here, and every phone gets its real left and right context
// (PocketSphinx's grammar search scores a one-phone word as if silence followed it, which made
// the old phone pass's boundaries inside words worse than the word pass's).
//
// The graph: optional, repeatable silence and noise between words and at both ends; a word's
// last phone comes in two models, with the next word's first phone or silence as right
// context, its first phone with the previous word's last phone or silence as left context,
// and any of them may meet any of the neighbour's, with or without silence between: the word
// pass does not always score the cross-word context, and the path can only use what it scored.
//
// (Private to speaku2::align; owner: acoustic aligner work.)

#include <utility>
#include <vector>

#include "pocketsphinx_decoder.hpp"
#include "ps_model.hpp"

namespace speaku2::align::detail {

struct ViterbiOptions {
  /// Natural-log cost of entering a silence or noise segment (between words or at the ends):
  /// the log of the -silprob of the decoder whose scores are used.
  double gapEnterLn = -1.2;  // log(0.3)
  /// Per word, the frames (relative to the aligned range, inclusive) its phones may occupy;
  /// empty: anywhere. Keeps the alignment next to the word pass's path, whose scores are the
  /// only ones there are.
  std::vector<std::pair<int, int>> wordFrames;
  /// When > 0, each phone also gets the posterior means of its boundaries (AlignedPhone::
  /// meanStart, meanEnd) from a forward-backward pass over the same graph with the emission
  /// log-likelihoods scaled by this factor (< 1 widens the posteriors: GMM likelihoods are
  /// overconfident frame by frame). Measured in
  /// docs/dev/acoustic-aligner-experiments.md, Posterior boundaries.
  double posteriorScale = 0.0;
};

struct AlignedPhone {
  int startFrame = 0;    ///< first frame, relative to the aligned range
  int endFrame = 0;      ///< last frame, inclusive
  double acousticLn = 0; ///< summed emission log-likelihood (natural log, frame-normalised)
  /// Posterior means of the start frame and of the exclusive end frame (fractional, relative
  /// to the aligned range); startFrame and endFrame + 1 without ViterbiOptions::posteriorScale
  /// or where the scaled probabilities underflow.
  double meanStart = 0;
  double meanEnd = 0;
  /// Posterior standard deviations of the start and end (frames): how sure the pass is of
  /// them; 0 without the posterior pass.
  double sdStart = 0;
  double sdEnd = 0;
  bool posterior = false;  ///< meanStart, meanEnd, sdStart and sdEnd come from the posterior pass
};

/// Aligns `words` (CI phone ids per word, in order) on frames [first, first + count) of
/// `scores`. Returns one AlignedPhone per phone, in order, or an empty vector when no path
/// fits (a phone the model lacks, fewer frames than 3 per phone, or only unscored senones) or
/// the range is too long for its backpointer table (frames x states above 30 million).
std::vector<AlignedPhone> alignPhones(const PsModel& model, const PsScores& scores, int first,
                                      int count, const std::vector<std::vector<int>>& words,
                                      const ViterbiOptions& options = {});

}  // namespace speaku2::align::detail
