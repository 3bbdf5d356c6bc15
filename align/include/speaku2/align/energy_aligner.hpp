#pragma once
// The "energy" aligner: speech islands (segmenter.hpp), script words assigned to islands by
// dynamic programming with a per-phoneme duration model, boundaries placed inside islands and
// moved to acoustic evidence (onsets, energy valleys, voicing changes). No acoustic model needed:
// works for any language the phonemizer handles. Also the acoustic aligner's per-chunk fallback:
// AlignInput::rangeStartSec/rangeEndSec restrict it to a sub-range of the signal.

#include <string>

#include "speaku2/align/aligner.hpp"
#include "speaku2/align/segmenter.hpp"

namespace speaku2::align {

struct EnergyAlignerOptions {
  /// Islands with SegmenterOptions::lowSnr on.
  SegmenterOptions segmenter{.lowSnr = true};
  /// Move boundaries to acoustic evidence (false: plain duration-model placement, the baseline).
  bool refine = true;
  /// Then move word edges next to silence to where the signal says the speech begins and ends
  /// (the acoustic aligner's edge refinement, rules in core/data/edges/en.tsv).
  bool refineEdges = true;
  /// Naive baseline: spread words over islands in proportion to their letter-free duration
  /// model only (no DP over islands, no refinement). For the accuracy table.
  bool naive = false;
};

class EnergyAligner : public Aligner {
 public:
  explicit EnergyAligner(EnergyAlignerOptions options = {});
  std::string name() const override;  ///< "energy" (or "naive" for the baseline)
  /// Words get TimingSource::Energy, a confidence in [0, 1], and phones spread by the duration
  /// model. Any length: beyond about 5 min of read speech the words are first assigned to
  /// pieces between long pauses and the programme runs in a band around that (memory and time
  /// linear in length; docs/energy-aligner.md, "Long recordings"). Throws InputError: no speech
  /// in the range ("no speech found"), no words, or a script far too long/short for the speech
  /// (the message says how many words do not fit).
  core::TimingChart align(const AlignInput& input) const override;
  const EnergyAlignerOptions& options() const { return options_; }

 private:
  EnergyAlignerOptions options_;
};

}  // namespace speaku2::align
