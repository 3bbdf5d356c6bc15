#pragma once
// Finding the script's place again in a long recording (acoustic aligner, lost-place recovery):
// a language model of the script's own word sequence for the decoder's n-gram search, and the
// places where what that search recognised agrees with the script for several words running.
//
// The chunk loop aligns a long span chunk by chunk, each chunk offered the words after the
// last one kept. When a chunk takes seconds of hard speech (hoarse, quiet) for silence, the
// words after it lag their audio from there on and a later chunk cannot match. Recognition
// with the script's language model has no such state: each piece of audio is recognised on
// its own, so runs of words it gets right pin the script to the recording again, and the span
// is aligned once more in pieces cut there.
//
// (Private to speaku2::align; owner: acoustic aligner work.)

#include <cstddef>
#include <string>
#include <vector>

namespace speaku2::align::detail {

/// A recognised word: its decoder name (a variant's "(2)" suffix removed) and times, seconds.
struct RecognisedWord {
  std::string name;
  double startSec = 0.0;
  double endSec = 0.0;
};

/// A place to cut a span: words from `word` on (an index into the script sequence given to
/// anchorCuts) lie after `sec`.
struct AnchorCut {
  std::size_t word = 0;
  double sec = 0.0;
};

/// ARPA text of a trigram model of `words` in order (with <s> and </s>): each word's
/// successors in the script get most of the probability, every script word keeps some through
/// back-off, so recognition follows the script where the speech does and leaves it where it
/// does not. Names must be words of the decoder's dictionary. Empty `words`: an empty string.
std::string scriptLanguageModel(const std::vector<std::string>& words);

/// The script's word sequence matched against the recognised one (edit distance, one for a
/// word left out, added or changed), and a cut before every run of at least `minRun`
/// consecutive matched words: at the start of the run's first recognised word, or at the
/// centre of the silence before it when the word before it matched too (then nothing of the
/// script lies in that silence). Cuts keep at least `minSpacingSec` from each other and from
/// the span's ends [spanStartSec, spanEndSec), their words strictly increase and the first is
/// above 0, so every piece between two cuts holds at least one word. Nothing when the
/// product of the two lengths is above kMaxAnchorCells (the table would be too large).
std::vector<AnchorCut> anchorCuts(const std::vector<RecognisedWord>& recognised,
                                  const std::vector<std::string>& script, std::size_t minRun,
                                  double minSpacingSec, double spanStartSec, double spanEndSec);

/// Largest script x recognised table anchorCuts fills (one byte per cell): 40 million, about
/// 6,000 words each way, an hour of speech.
inline constexpr std::size_t kMaxAnchorCells = 40'000'000;

}  // namespace speaku2::align::detail
