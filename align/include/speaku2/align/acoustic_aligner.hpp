#pragma once
// The "acoustic" aligner: forced alignment of the script on PocketSphinx (Debian's 0.8+5prealpha
// with the en-us model). Each chunk of the recording is decoded with a JSGF grammar of the exact
// word sequence (optional silence between words comes from the decoder's filler loops), words
// named by the project's own pronunciations (Phonemizer), so a name not in any dictionary still
// aligns. The phones are then aligned state by state on the senone scores that decode already
// computed (phone_viterbi.hpp; no second scoring), which also gives the word edges next to
// pauses; chunks without usable scores get a phone decode of their own (a grammar of
// single-phone words, optional silence and noise only between words).
//
// Long recordings are cut at energy pauses (findSpeechIslands) into chunks of about
// AcousticOptions::chunkTargetSec; every chunk but the last is decoded with a prefix grammar
// (its words may stop after any word), so no word-to-chunk assignment is needed up front, and a
// chunk that does not match is retried with wider beams, then handed to the fallback aligner
// (energy) for that chunk only: its words carry core::TimingSource::Fallback.
//
// The decoders (the model, loaded once for the word pass, and for the retries and the phone
// decode when first needed) belong to the AcousticAligner object and are reused for every chunk
// and file; align() serialises on them, so batch workers should each own one aligner.

#include <cstddef>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "speaku2/align/aligner.hpp"
#include "speaku2/align/factory.hpp"

namespace speaku2::align {

struct AcousticOptions {
  /// What name() reports: the registry name of this configuration ("acoustic",
  /// "acoustic-fast", "acoustic-plain"), so tables and summaries say which one ran.
  std::string name = "acoustic";
  /// PocketSphinx acoustic model folder (hmm). Default: Debian's pocketsphinx-en-us.
  std::filesystem::path modelDir = SPEAKU2_DEFAULT_PS_MODEL;
  /// Chunks are cut at the pause nearest this length, seconds; recordings no longer than
  /// chunkMaxSec are decoded in one piece.
  double chunkTargetSec = 12.0;
  /// A recording (or a span between locked words) longer than this is cut into chunks, seconds.
  double chunkMaxSec = 20.0;
  /// Decode phone boundaries too (second pass). false: phones spread inside each word by the
  /// decoder's word times only (no phones in the chart).
  bool phones = true;
  /// GMM downsampling (PocketSphinx -ds) of the phone decode, where one runs (see
  /// phonesFromWordScores): 1 scores every 10 ms frame; 2 scores every other frame and reuses the
  /// scores in between. Measured when every chunk had a phone decode
  /// (docs/dev/acoustic-aligner-experiments.md, Silence probability and pause edges): 2 saved about
  /// a sixth of the CPU but spoiled the pause edges taken from it (lj_ 23.2 -> 24.5 ms, synth 14.2
  /// -> 16.3); "acoustic-fast" sets 2 here and in wordPassDownsample.
  int phonePassDownsample = 1;
  /// Word pass GMM downsampling (-ds of the word pass's first decoder; the retries keep 1).
  /// 2 is the "acoustic-fast" aligner (docs/acoustic-aligner.md has its accuracy and speed).
  int wordPassDownsample = 1;
  /// Phones are aligned on the senone scores the word pass's decoder already computed (a
  /// state-level Viterbi over the chosen pronunciations with PocketSphinx's triphones and
  /// transition matrices, phone_viterbi.hpp) instead of by a decode of their own: scoring is
  /// three quarters of the CPU, so this halves it (RTF 0.027 -> 0.016), and every phone gets
  /// its real left and right context. false, or a chunk where that alignment finds no path:
  /// the phone decode (phonePassDownsample applies to it).
  bool phonesFromWordScores = true;
  /// Every decode of a chunk (the first, the retries) reads one table of Gaussian scores that
  /// the aligner computes itself, once per chunk (senone_scorer.hpp: the model's codebooks
  /// evaluated in full, as PocketSphinx's own scoring), and mixes from it, frame by frame, the
  /// senones its search has active (PsDecoder::decodeFrames), instead of each decode scoring
  /// the frames again: the same path, scores, confidences and phone path as a decode of the
  /// audio. The word pass's -ds does not apply then.
  bool scoreSenones = true;
  /// Word starts after and ends before a pause of the phone path take the phone path's times (needs
  /// `phones`). Measured in docs/dev/acoustic-aligner-experiments.md, Phones on the word pass's
  /// scores: better or equal on every dev set.
  bool edgesFromPhonePass = true;
  /// Boundaries inside connected speech (between two words with no pause of the phone path,
  /// and between the phones of a word) are moved this share of the way from the Viterbi
  /// boundary to its posterior mean (a forward-backward pass over the phone alignment's graph
  /// with the emission log-likelihoods scaled by posteriorScale; needs phonesFromWordScores).
  /// The Viterbi path commits to one 10 ms frame; the posterior mean weighs every frame the
  /// boundary could fall on. Measured in docs/dev/acoustic-aligner-experiments.md (Posterior
  /// boundaries): better or equal on every dev set. 0: Viterbi boundaries only.
  double posteriorWeight = 0.5;
  /// Scale of the emission log-likelihoods in that pass (1: as scored).
  double posteriorScale = 0.1;
  /// Chunks shorter than this (seconds; typically the span between two corrected words) decode with
  /// the cepstral mean of the 5 s of audio around them instead of their own, which a few hundred
  /// milliseconds of speech cannot estimate. Measured (docs/dev/acoustic-aligner-experiments.md,
  /// Silence probability and pause edges): one word re-aligned between locked neighbours, lj_: 14.1
  /// -> 11.3 ms mean error. 0: off.
  double contextCmnBelowSec = 3.0;
  /// Allow CMUdict variants (Pronunciation::variants) as alternatives in the grammar.
  bool variants = true;
  /// Speech the script lacks (an unscripted "um", a laugh): the word pass's noise and
  /// spoken-noise fillers may stand between any two words at this -fillprob, so such speech is
  /// neither stretched onto the next word nor pulls it back over itself. Where the offered words
  /// include a hesitation the script spells (core/data/lang/en/hesitations.tsv), that chunk keeps
  /// PocketSphinx's 1e-8 (the filler would take the script's "um"). 0: the decoder as before
  /// (noise at 1e-8, no spoken-noise loop).
  double unscriptedFillProb = 1e-5;
  /// A hesitation the script spells (core/data/lang/en/hesitations.tsv) may also be the model's
  /// spoken-noise phone (+SPN+) instead of its written phones ("um" = AH M): a drawn-out,
  /// hummed or creaky "um" fits neither AH nor M, and the decoder squeezed it and gave its
  /// frames to the next word. Its phones are still the written ones, aligned inside the word.
  bool hesitationAsSpokenNoise = true;
  /// Word starts after a pause and ends before one are moved to where the signal says speech
  /// begins and ends (edge_refine.hpp: energy at a 2 ms hop against the take's noise floor and
  /// the word's own peak, full band and high band, by the class of the word's first or last
  /// phone, rules in core/data/edges/en.tsv). Measured in docs/accuracy.md (Where speech starts
  /// and stops): on the exact synthetic and the hand-labelled sets the pause edges' mean error
  /// falls from 23.9 to 16.1 ms and 32.2 to 22 ms; against lj_'s and mfa_'s forced labels it
  /// rises (their convention puts pause edges further into the silence). false (aligner
  /// "acoustic-plain"): the decoder's edges.
  bool refineEdges = true;
  /// Added to every decoder boundary, seconds. PocketSphinx frame i is the 25.6 ms window
  /// starting at i·10 ms, centred at i·10 + 12.8 ms; the boundary between frames i-1 and i
  /// therefore lies at about i·10 + 7.8 ms, not at i·10 ms.
  double boundaryOffsetSec = 0.0078;
  /// Words whose confidence is below this are flagged (recording may not match the script).
  double flagBelowConfidence = 0.25;
  /// When at least this share of the aligned (not locked) words is flagged, and there are at
  /// least 2 of them, the recording does not match the script: InputError naming the first
  /// flagged words. With the right scripts no dev or synthetic file flags more than 28%; the
  /// scripts of other LJ clips that decode at all flag 68–100% of their words, or at most one.
  /// 0 or above 1: never.
  double mismatchErrorShare = 0.6;
  /// When at least this share of the phones (and at least 20) had to be squeezed to within 10 ms of
  /// the shortest the model allows (30 ms: three states, a frame each), the script is longer than
  /// the recording holds: InputError. With the right scripts no dev or synthetic file has more than
  /// 50% of its phones that short (flite-kal16_s12, 22 phones/s); the demo cut to 4.45 s with its
  /// whole script 76%, an LJ clip with the next clip's script appended 83%
  /// (docs/dev/acoustic-aligner-experiments.md, Method in detail, item 8). Only without locked
  /// words (corrections choose their spans). 0 or above 1: never.
  double squeezedErrorShare = 0.65;
  /// Lost-place recovery: when a span long enough to be cut into chunks fails after its first
  /// chunk (a chunk that fits nowhere, words left over at the end), or a chunk after the first
  /// needed the energy fallback, left words out or placed at least 8 words at a mean
  /// confidence below 0.3, the span's audio is recognised with a
  /// language model of its own script (acoustic_anchors.hpp) and the span is aligned again in
  /// pieces cut before every run of at least `anchorRun` words the recognition got right
  /// (pieces at least `anchorSpacingSec` long). A failed span keeps its error when that fails
  /// too; an aligned one keeps its first result unless the new one leaves fewer words
  /// unplaced, or as many at a higher mean confidence. 0: off.
  std::size_t anchorRun = 3;
  double anchorSpacingSec = 2.0;
  /// The aligner for chunks the decoder cannot match (normally EnergyAligner). nullptr: such a
  /// chunk throws InputError instead.
  std::shared_ptr<const Aligner> fallback;
  /// Cores one align() call may use (at least 1): the pieces of a long span (pieceSec) are
  /// aligned that many at once, each worker with decoders of its own (loaded on first need and
  /// kept). In a span of one piece, with 2 or more, each chunk's retry with rarer silence
  /// between words (the strict retry) is decoded on a second core alongside the word pass's
  /// decode, before it is known whether the chunk needs it. Either way the chart is identical
  /// to one thread's (docs/accuracy.md, Speed).
  int threads = 1;
  /// A span (the whole take, or the words between two locked ones) longer than 1.5 times this
  /// is cut into independent pieces of about this length, seconds, each aligned on its own (on
  /// up to `threads` cores at once): cut at a pause of at least 0.3 s near every multiple of
  /// pieceSec where recognition with the script's language model agrees with the script for 4
  /// words running. The cuts depend on the audio and the script only, so the chart is the same
  /// for any thread count; shorter spans are aligned chunk by chunk as one piece. 0: never cut.
  double pieceSec = 60.0;
  /// Test hook: indices (0-based, in time order) of chunks whose decode is treated as failed,
  /// to exercise the retry and fallback path.
  std::vector<std::size_t> forceFailChunks;
};

/// What the last align() call did (for diagnostics and tests).
struct AcousticStats {
  std::size_t chunks = 0;          ///< chunks decoded
  std::size_t retriedChunks = 0;   ///< chunks that needed the wide-beam retry
  std::size_t fallbackChunks = 0;  ///< chunks handed to the fallback aligner
  std::size_t optionalChunks = 0;  ///< chunks matched only with every word optional (words missing)
  std::size_t strictChunks = 0;    ///< chunks decoded again with rarer silence (speech in a pause)
  std::size_t flaggedWords = 0;
  std::size_t phoneDecodes = 0;    ///< chunks whose phones needed a decode of their own
  std::size_t unscriptedFlags = 0; ///< words flagged next to speech the script lacks
  std::size_t overloadedChunks = 0; ///< last chunks not decoded: offered far more words than they hold
  std::size_t anchoredSpans = 0;   ///< spans aligned again from recognised words (lost place)
  std::size_t anchorCuts = 0;      ///< cuts those spans were aligned again with
  std::size_t pieces = 0;          ///< independent pieces long spans were cut into (pieceSec)
  std::size_t failedPieceSpans = 0;  ///< spans aligned as one after a piece of theirs failed
};

class AcousticAligner : public Aligner {
 public:
  /// Loads the acoustic model. Throws InputError naming the folder when the model is missing
  /// or PocketSphinx cannot load it.
  explicit AcousticAligner(AcousticOptions options = {});
  ~AcousticAligner() override;
  AcousticAligner(const AcousticAligner&) = delete;
  AcousticAligner& operator=(const AcousticAligner&) = delete;

  std::string name() const override;  ///< AcousticOptions::name, "acoustic" by default
  /// Words get TimingSource::Acoustic (Fallback for chunks the decoder could not match), a
  /// confidence in [0, 1] from the decoder's acoustic score per frame, and phones with their
  /// own boundaries and confidences. Locked words are kept exactly (TimingSource::Locked).
  /// Throws InputError for a missing signal, no words, words without phones, a signal
  /// shorter than the script could be spoken in, and (without a fallback) a chunk that does
  /// not match; messages name the source, the time range and what to do.
  core::TimingChart align(const AlignInput& input) const override;

  const AcousticOptions& options() const { return options_; }
  AcousticStats lastStats() const;

  /// Whether the model folder looks like a PocketSphinx model (mdef, means, variances).
  static bool modelInstalled(const std::filesystem::path& modelDir = SPEAKU2_DEFAULT_PS_MODEL);

 private:
  struct Impl;
  AcousticOptions options_;
  std::unique_ptr<Impl> impl_;
  mutable std::mutex mutex_;
};

/// Factory hooks (factory.hpp): makes an AcousticAligner with an EnergyAligner fallback for
/// `config.acousticModel` (empty: the default model).
std::unique_ptr<Aligner> makeAcousticAligner(const AlignerConfig& config);
/// Same with explicit options (modelDir and fallback are filled in from `config` and an
/// EnergyAligner when left at their defaults).
std::unique_ptr<Aligner> makeAcousticAligner(const AlignerConfig& config, AcousticOptions options);
/// True when the language's acoustic_model is en (English; Italian through its phone mapping,
/// core/data/lang/it/phonemes.tsv) and the model is installed; false for an unknown language.
bool acousticAvailable(const AlignerConfig& config);

}  // namespace speaku2::align
