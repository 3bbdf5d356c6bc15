#pragma once
// "auto"'s second try for fast speech. The acoustic model's phones last at least three 10 ms
// frames, and a voice faster than the model's training speech (a synthetic tongue-twister at
// 260 words per minute) fits its words so poorly that the acoustic aligner judges the script
// not to be the recording's (ScriptFitError), although every word is where it should be.
//
// FastSpeechRetry runs the primary aligner; when it throws ScriptFitError on a take whose
// speech is fast for its script (speech time below fastBelowRatio of what the duration model
// expects for the script, core/durations.hpp) and that has no locked words, it aligns the take
// again twice, independently: the acoustic aligner without its whole-take fit checks, and the
// energy aligner (islands and the duration model, no acoustic model). When the acoustic pass
// placed every word itself (none left to its energy fallback, which would be no second
// opinion) and the two agree (mean word boundary difference at most agreeWithinSec), the script
// fits the speech's length and energy: the acoustic result is kept (on the fast takes of
// bench/fast_speech.sh it is the closer of the two) and lastNote() says so. Words are flagged where the two passes disagree by more
// than flagApartSec at either edge; the others get a confidence of at least
// 1 - 0.5 · (their larger edge difference) / flagApartSec (the acoustic score of a voice faster
// than the model is low on every word). When they do not agree, or the speech is not fast, the
// primary's error stands (with what was tried), so a wrong script is still rejected.

#include <memory>
#include <mutex>
#include <string>

#include "speaku2/align/aligner.hpp"

namespace speaku2::align {

struct FastSpeechOptions {
  /// The take is fast when its speech (the energy aligner's islands) lasts less than this share
  /// of the script's expected length (the duration model's means). The rejected fast takes of
  /// bench/fast_speech.sh (200-300 words per minute) measure 0.57-0.85.
  double fastBelowRatio = 0.9;
  /// The two passes agree when their word starts and ends differ by at most this on average, s.
  /// Measured (docs/accuracy.md, Fast speech): the fast takes the acoustic checks reject differ
  /// by 6-20 ms, lj_ clips with the next clip's script by 418 ms or more.
  double agreeWithinSec = 0.05;
  /// A word is flagged when the passes put one of its edges further apart than this, s.
  double flagApartSec = 0.06;
};

class FastSpeechRetry : public Aligner {
 public:
  /// `primary` runs first; `lenient` is the same aligner without its fit checks, `energy` the
  /// independent second opinion. Throws InvalidArgument when one is null.
  FastSpeechRetry(std::unique_ptr<Aligner> primary, std::unique_ptr<Aligner> lenient,
                  std::unique_ptr<Aligner> energy, FastSpeechOptions options = {});
  std::string name() const override;  ///< the primary's name
  /// The primary's chart, or the fast-speech result described above. Throws what the primary
  /// throws when the retry does not apply or does not agree (InputError; ScriptFitError when
  /// the primary judged the script not to fit, its message ending with what was tried).
  core::TimingChart align(const AlignInput& input) const override;
  /// "fast speech: ..." after a retry that was kept, else empty.
  std::string lastNote() const override;

 private:
  std::unique_ptr<Aligner> primary_, lenient_, energy_;
  FastSpeechOptions options_;
  mutable std::mutex mutex_;
  mutable std::string note_;
};

/// Speech time of the input's range over the time the duration model expects for its script
/// (1: as fast as the model's means; 0.5: twice as fast). Throws InputError without speech.
double speechRateRatio(const AlignInput& input);

}  // namespace speaku2::align
