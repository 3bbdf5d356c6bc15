#pragma once
// Word edges next to silence, refined on the signal at a fine hop (edge_refine.cpp): where a
// word after a pause starts and a word before one ends, judged by short-time energy against
// the take's noise floor and the word's own peak, in the full band and (for stops, affricates
// and fricatives) a high band, by rules per class of the word's first or last phone read from
// core/data/edges/en.tsv. Used by the acoustic and the energy aligner.
//
// (Private to speaku2::align.)

#include <array>
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "speaku2/audio/signal.hpp"
#include "speaku2/core/timing.hpp"

namespace speaku2::align::detail {

/// One rule of the data file: how the start (or end) of a word whose first (last) phone is of
/// `phoneClass` is found. Units as the names say.
struct EdgeRule {
  std::string phoneClass;
  bool start = true;       ///< the rule of a start (else of an end)
  bool highBand = false;   ///< the high-band track counts too (TRACK full+high or burst)
  /// TRACK burst (starts): the edge is the word's first burst, a sharp high-band rise (the
  /// release of an initial stop), when one is found; else as full+high.
  bool burst = false;
  double floorDb = 6.0;    ///< speech is above the noise floor + this, dB
  double peakDb = 35.0;    ///< ... and above the word's full-band peak - this, dB
  double highPeakDb = 30.0;  ///< high band: above the word's high-band peak - this, dB
  double holdMs = 10.0;    ///< speech after a bridged gap must last this long to count
  double bridgeMs = 0.0;   ///< gaps up to this long are bridged (a final stop's closure)
  double inwardMs = 250.0;   ///< how far into the word the edge may move
  double outwardMs = 60.0;   ///< how far out of it (never past the neighbouring word)
  double offsetMs = 0.0;     ///< added to the edge found (negative: earlier)
};

/// The whole file: the analysis parameters and a rule per (phone, edge).
struct EdgeRules {
  double hopMs = 2.0;
  double frameMs = 8.0;
  double fullHighPassHz = 120.0;
  double highBandHz = 3000.0;
  double pauseMs = 30.0;
  double minWordMs = 40.0;
  double coreDb = 20.0;  ///< a word's core: frames within this of its peak
  /// Full-band rules only: the edge found moves inward, at most slopeMs, to the steepest rise
  /// (start) or fall (end) of the full band over slopeSpanMs, when it is at least slopeDb.
  double slopeMs = 0.0;
  double slopeSpanMs = 4.0;
  double slopeDb = 6.0;
  bool slopeStarts = false;  ///< starts too (else ends only)
  /// A burst (rules with TRACK burst): the high band rises at least burstRiseDb over
  /// burstSpanMs to at least burstFloorDb above its floor, within burstSearchMs after the
  /// outer edge of the speech the rule's walk found.
  double burstRiseDb = 12.0;
  double burstSpanMs = 6.0;
  double burstFloorDb = 15.0;
  double burstSearchMs = 120.0;
  /// Where the take's noise sets the threshold (its floor + FLOOR_DB above the word's peak -
  /// PEAK_DB), the edge moves outward by the time the energy's slope just inside it (a rise of
  /// extrapolateDb within extrapolateSpanMs) takes to cover the difference, at most
  /// extrapolateMs. 0 ms: off.
  double extrapolateMs = 0.0;
  double extrapolateDb = 6.0;
  double extrapolateSpanMs = 20.0;
  /// A pause the decoder ran across: at least hiddenGapMs of frames below both tracks' floors
  /// + hiddenGapDb and hiddenPeakDb below the two words' peaks, holding the decoder's boundary
  /// between them (within hiddenNearMs). 0 ms: not looked for.
  double hiddenGapMs = 0.0;
  double hiddenGapDb = 3.0;
  double hiddenNearMs = 20.0;
  double hiddenPeakDb = 45.0;
  /// After a word whose last phone, or before one whose first phone, is one of these (a stop's
  /// closure is silent), the quiet stretch must last hiddenClosureGapMs instead.
  std::vector<std::string> hiddenClosurePhones;
  double hiddenClosureGapMs = 0.0;
  std::vector<EdgeRule> rules;
  /// Index into rules per ARPAbet phone: [0] starts, [1] ends.
  std::array<std::map<std::string, std::size_t, std::less<>>, 2> byPhone;
  /// The rule of a word whose first (start) or last phone is `phone`; nullptr when none.
  const EdgeRule* rule(std::string_view phone, bool start) const;
};

/// Parses an edge-rules file (the format of core/data/edges/en.tsv). Throws InputError
/// "edges: NAME: line L: ..." for a line that does not parse, an unknown parameter, a value out
/// of range or a phone with two rules for the same edge.
EdgeRules parseEdgeRules(std::string_view text, const std::string& name);

/// core/data/edges/en.tsv, parsed once. Throws Error when the embedded file is missing.
const EdgeRules& defaultEdgeRules();

/// The two energy tracks at the rules' hop: frame k covers samples [k·hop, k·hop + frame),
/// mean square in dB (floor -100 dB), its time the frame's centre.
struct EdgeTracks {
  std::vector<float> fullDb;   ///< high-passed at fullHighPassHz
  std::vector<float> highDb;   ///< 4th-order high-pass at highBandHz
  double hopSec = 0.002;
  double firstCentreSec = 0.004;
  float fullFloorDb = -100.0f;  ///< the take's noise floor in each track (a low percentile)
  float highFloorDb = -100.0f;
  double timeSec(std::size_t i) const { return firstCentreSec + double(i) * hopSec; }
  static EdgeTracks of(const audio::Signal& signal, const EdgeRules& rules);
};

/// Where the decoder put no pause between word w-1 and w (their times touch or lie closer than
/// pauseMs) but the signal has one: the silent stretch [startSec, endSec] holding their
/// boundary, at least hiddenGapMs long. nullopt when there is none (or hiddenGapMs is 0).
struct HiddenGap {
  double startSec = 0.0, endSec = 0.0;
};
std::optional<HiddenGap> hiddenGap(const EdgeTracks& tracks, const EdgeRules& rules, const core::TimedWord& before,
                                   const core::TimedWord& after, std::string_view beforeLastPhone,
                                   std::string_view afterFirstPhone);

/// Moves every start of a word after a pause (a gap of at least pauseMs, or the first word, or
/// a hiddenGap) and every end of a word before one to where the rules of its first / last phone's class
/// find speech begin / end. `phones` give each word's first and last phone (by wordIndex);
/// a word without phones, or whose phone has no rule, keeps its edges. Only words with
/// movable[w] (same size as words) move; words stay in order, do not overlap and keep at least
/// minWordMs. Times absolute, s.
void refineSilenceEdges(const EdgeTracks& tracks, const EdgeRules& rules, std::vector<core::TimedWord>& words,
                        const std::vector<core::TimedPhone>& phones, const std::vector<bool>& movable);

/// Phones follow their word's edges: clamped inside it, the first starting at the word's
/// start and the last ending at its end (words of movable only).
void fitPhonesToWords(const std::vector<core::TimedWord>& words, std::vector<core::TimedPhone>& phones,
                      const std::vector<bool>& movable);

}  // namespace speaku2::align::detail
