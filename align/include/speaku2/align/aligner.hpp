#pragma once
// Aligners force a typed script onto a recording: every script word gets a start and end time
// (and, where the aligner can, phone boundaries). "energy" is the energy/onset segmenter with
// snapping; "acoustic" is PocketSphinx forced alignment on top of it.
//
// The acoustic aligner implements the same interface.

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "speaku2/audio/signal.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/phonemizer.hpp"
#include "speaku2/core/script.hpp"
#include "speaku2/core/timing.hpp"

namespace speaku2::align {

/// One phone of a locked word (WordLock::phones): its label, and those of its times that are
/// locked. An unlocked time is aligned between the locked times around it in the word.
struct PhoneLock {
  std::string phone;                ///< CMU ARPAbet without stress digit ("N", "UW")
  std::optional<double> startSec;   ///< seconds; nullopt: aligned
  std::optional<double> endSec;     ///< seconds; nullopt: aligned
};

/// A word whose times the user fixed (manual correction): kept exactly, only the spans
/// between locked words are aligned.
struct WordLock {
  std::size_t wordIndex = 0;
  double startSec = 0.0;
  double endSec = 0.0;
  /// The word's pronunciation and phone times, when they are locked too: the word gets exactly
  /// these phones, in this order (its pronunciation does not change), and each locked phone time
  /// exactly; unlocked times are aligned inside the word. An empty list: the word has no phones.
  /// nullopt: the aligner chooses its pronunciation and phones inside the locked times.
  std::optional<std::vector<PhoneLock>> phones;
};

struct AlignInput {
  const audio::Signal* signal = nullptr;          ///< the recording at kAnalysisRateHz
  std::vector<core::ScriptWord> words;            ///< the script, tokenized
  std::vector<core::Pronunciation> pronunciations;///< one per word
  std::vector<WordLock> locks;                    ///< optional user corrections
  std::string sourceName;                         ///< audio file name, for messages
  /// The script's language (core::language()): its duration table and hesitation spellings.
  std::string language = "en";
  /// Align only inside [rangeStartSec, rangeEndSec] of the signal (seconds from its start);
  /// rangeEndSec < 0 means to the end. Used for chunks (acoustic aligner) and the spans
  /// between locked words (manual correction). Returned times stay absolute.
  double rangeStartSec = 0.0;
  double rangeEndSec = -1.0;
  /// A span between words the user locked, or a run of locked words aligned for their phones
  /// (constrained.hpp): checks that judge the recording as a whole against its script (a
  /// script that is not the recording's, one longer than it) are for the whole recording.
  bool betweenLocks = false;
  /// Words that must touch (manual correction: they touched before and the user did not move
  /// the boundary between them): for each i listed, word i ends exactly where word i + 1
  /// starts. alignWithLocks closes a gap its inner aligner leaves there. Any order.
  std::vector<std::size_t> joinedAfter;
  /// false: place the words without judging whether the script fits the recording (no
  /// ScriptFitError, no "script much shorter than the speech"): a take said in another of the
  /// script's readings ("two fifty" for $2.50) fits that reading, not the first, and the
  /// spoken-readings pass needs the first reading's words placed to hear which one was said.
  bool judgeFit = true;
};

/// The aligner placed the script but judged that it does not fit the recording (most words do
/// not fit the speech, or most phones had to be squeezed to the model's minimum): the script
/// may not be this recording's, or the speech is faster than the model allows. "auto" catches
/// it to try again for fast speech (fast_speech.hpp); other callers treat it as an InputError.
class ScriptFitError : public InputError {
 public:
  using InputError::InputError;
};

class Aligner {
 public:
  virtual ~Aligner() = default;
  /// "energy", "acoustic".
  virtual std::string name() const = 0;
  /// Times for every word of `input.words`, in order, non-overlapping, inside the audio.
  /// Throws InputError when the audio has no speech or the script cannot be placed (the message
  /// says how many words could not be placed and what to do).
  virtual core::TimingChart align(const AlignInput& input) const = 0;
  /// What the user should know about how the last align() call went (e.g. that fast speech
  /// was aligned by another pass), one sentence; empty when there is nothing to say.
  virtual std::string lastNote() const { return {}; }
};

}  // namespace speaku2::align
