#pragma once
// Speech recognition for a recording without a script (sync AUDIO -o OUT): PocketSphinx's
// n-gram search with the en-us model's own language model (en-us.lm.bin) and dictionary
// (cmudict-en-us.dict). The recognised words become the script, which is then force-aligned
// like a typed one; the transcript is written for the user to correct and give back as
// --script. Long recordings are recognised in pieces cut at pauses (speech islands) of at most
// RecogniserOptions::pieceMaxSec.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "speaku2/audio/signal.hpp"

namespace speaku2::align {

struct RecogniserOptions {
  /// PocketSphinx acoustic model folder (hmm); the language model and dictionary are looked
  /// for beside it (Debian's layout: en-us/, en-us.lm.bin, cmudict-en-us.dict) unless given.
  std::filesystem::path modelDir = SPEAKU2_DEFAULT_PS_MODEL;
  std::filesystem::path languageModel;  ///< empty: modelDir + ".lm.bin"
  std::filesystem::path dictionary;     ///< empty: modelDir's parent / "cmudict-<model name>.dict"
  /// Pieces are cut at the pause nearest this length, s (n-gram search on one long utterance
  /// grows slow and drifts).
  double pieceMaxSec = 15.0;
  /// Score each piece's frames once with the aligner's own senone scorer and let the search
  /// read them (the same words and times as PocketSphinx scoring the audio, for less CPU;
  /// docs/accuracy.md, Without a script). Only where PocketSphinx's layout allows it (Debian's
  /// 0.8+5prealpha); elsewhere, and off, the search scores the audio itself.
  bool scoreSenones = true;
  /// PocketSphinx's language weight (-lw; its later passes' -fwdflatlw and -bestpathlw scaled
  /// with it as PocketSphinx's defaults are); 0: its defaults (6.5, 8.5, 9.5). The language
  /// data's recogniser_weight (core/data/lang/en/language.tsv: 5).
  double languageWeight = 0.0;
};

/// A recognised word and its times, seconds.
struct RecognisedSpeechWord {
  std::string text;  ///< lower case, as the dictionary spells it ("don't")
  double startSec = 0.0;
  double endSec = 0.0;
};

class SpeechRecogniser {
 public:
  /// Loads the model, language model and dictionary. Throws InputError naming the missing file
  /// and the Debian package.
  explicit SpeechRecogniser(RecogniserOptions options = {});
  ~SpeechRecogniser();
  SpeechRecogniser(const SpeechRecogniser&) = delete;
  SpeechRecogniser& operator=(const SpeechRecogniser&) = delete;

  /// The words heard in `signal` (16 kHz, audio::kAnalysisRateHz) in time order; fillers and
  /// noise left out. Empty when nothing is recognised. Throws InvalidArgument for another rate.
  std::vector<RecognisedSpeechWord> recognise(const audio::Signal& signal) const;

  /// Whether the default model, language model and dictionary are installed.
  static bool available(const RecogniserOptions& options = {});

 private:
  struct Impl;
  RecogniserOptions options_;
  std::unique_ptr<Impl> impl_;
};

/// The words joined by single spaces: the transcript a user can correct and use as --script.
std::string transcriptOf(const std::vector<RecognisedSpeechWord>& words);

}  // namespace speaku2::align
