#pragma once
// Alignment with locked words (manual correction): the words a user corrected keep their times
// exactly, and only the spans between locked words are aligned, each by the inner aligner on
// its own time range (AlignInput::rangeStartSec/rangeEndSec) and its own sub-list of words. So
// one corrected word also moves its neighbours instead of leaving an overlap. Generic over any
// Aligner ("energy", "acoustic", ...).

#include <memory>
#include <string>
#include <vector>

#include "speaku2/align/aligner.hpp"

namespace speaku2::align {

/// Below this much audio per word a span between locks is too short to align acoustically;
/// its words are spread over it by phoneme count instead (a diagnostic says so). 30 ms is
/// about the shortest phone in read speech (TIMIT stop closures), so a word needs at least that.
inline constexpr double kMinSpanSecPerWord = 0.03;

/// Confidence given to words spread by phoneme count because their span could not be aligned:
/// low, so the review report lists them first.
inline constexpr double kSpreadConfidence = 0.1;

/// Words of a span its inner aligner did not place itself: spread by phoneme count, or placed
/// by the inner aligner's own fallback (TimingSource::Fallback: the acoustic aligner's energy
/// segmenter), with the reason in words.
struct SpanNote {
  std::size_t first = 0;  ///< first word index
  std::size_t last = 0;   ///< one past the last word index
  std::string reason;     ///< "the acoustic decoder could not match these words to the recording; ..."
};

struct ConstrainedResult {
  core::TimingChart chart;               ///< every input word, in order, locked ones exact
  std::vector<std::string> diagnostics;  ///< spans that fell back, with times and why
  std::vector<SpanNote> notes;           ///< the same spans by word index, for the review
};

/// Shortest phone a locked word's re-aligned phones are squeezed to (one 10 ms acoustic frame):
/// a kept phone time closer than this per phone to a moved word edge is aligned again.
inline constexpr double kMinPhoneSec = 0.01;

/// Checks `input.locks` against the words and the audio range: word index in range and unique,
/// startSec <= endSec, inside [rangeStartSec, rangeEnd], and locks in script order do not
/// overlap in time. Throws InputError naming the word, its times and the rule broken.
void validateLocks(const AlignInput& input);

/// Aligns `input` keeping every lock exactly (TimingSource::Locked, confidence 1): the inner
/// aligner runs once per unlocked span between locks. A re-aligned span stays inside the locks
/// around it; words listed in `input.joinedAfter` touch (a gap the aligner leaves between them,
/// or between a lock and the span, is closed: at its middle between two aligned words, at the
/// lock's time next to a lock).
/// Phones of locked words: a lock with WordLock::phones gets exactly those phones, its locked
/// phone times exact; its unlocked phone times come from one inner alignment of the run of
/// consecutive such words with only those pronunciations, mapped piecewise linearly between
/// the locked times around them (t -> a + (t - a') (b - a) / (b' - a'), a' and b' where the
/// aligner put the locked times a and b; spread evenly where it gives no such phones). A lock
/// whose phones are all locked needs no alignment at all. A lock without WordLock::phones gets
/// the inner aligner's phones for the run, mapped linearly onto its times. Failures there only
/// drop those phones. A span the inner aligner rejects
/// (InputError: no speech there, too short) is spread by phoneme count with confidence
/// kSpreadConfidence and source Fallback, and reported in diagnostics and notes, as are words
/// the inner aligner placed with its own fallback. Without locks and joins this is
/// inner.align(input). Throws what validateLocks throws.
ConstrainedResult alignWithLocks(const Aligner& inner, const AlignInput& input);

/// An Aligner that honours AlignInput::locks around any other aligner.
class ConstrainedAligner : public Aligner {
 public:
  explicit ConstrainedAligner(std::shared_ptr<const Aligner> inner);
  std::string name() const override;  ///< the inner aligner's name
  core::TimingChart align(const AlignInput& input) const override;

 private:
  std::shared_ptr<const Aligner> inner_;
};

}  // namespace speaku2::align
