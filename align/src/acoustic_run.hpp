#pragma once
// The phases of AcousticAligner::align (acoustic_aligner.hpp), each a function over the state
// one call shares: the script as the decoder sees it, the chart being filled, and per-word
// flags. align() splits the script at locked words into spans; each span is aligned chunk by
// chunk (acoustic_span.cpp): plan the chunk, decode it (four attempts), or hand it to the
// energy fallback; trim the words near its tail, place the words, then their phones
// (acoustic_phones.cpp). A long span whose later chunks went wrong is aligned again in pieces
// cut at recognised words (lost-place recovery); final checks judge the whole chart.
//
// (Private to speaku2::align; owner: acoustic aligner work.)

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "acoustic_anchors.hpp"
#include "acoustic_detail.hpp"
#include "edge_refine.hpp"
#include "pocketsphinx_decoder.hpp"
#include "ps_model.hpp"
#include "senone_scorer.hpp"
#include "speaku2/align/acoustic_aligner.hpp"
#include "speaku2/align/segmenter.hpp"
#include "speaku2/audio/signal.hpp"
#include "speaku2/core/timing.hpp"

namespace speaku2::align::detail {

/// The en-us model's spoken-noise phone (+SPN+): a pronunciation variant of every hesitation
/// the script spells (AcousticOptions::hesitationAsSpokenNoise).
inline constexpr const char* kSpokenNoisePhone = "+SPN+";
/// True for the one-phone pronunciation {kSpokenNoisePhone}.
bool isSpokenNoise(const std::vector<std::string>& pron);

/// `v` with `decimals` digits after the point, for messages.
std::string fmt(double v, int decimals = 2);

/// The 16-bit PCM of signal[startSec, endSec) (clamped to the signal), as the decoder reads it.
std::vector<std::int16_t> toPcm(const audio::Signal& signal, double startSec, double endSec);

/// One word of the script as the decoder sees it.
struct WordPlan {
  std::size_t index = 0;                        ///< into AlignInput::words
  std::vector<std::vector<std::string>> prons;  ///< ARPAbet; [0] main, then variants
  std::string name;                             ///< dictionary name (base)
  bool hesitation = false;                      ///< spelled as one (core/data/lang/en/hesitations.tsv)
};

/// The dictionary name of a decoded word ("w3(2)" -> "w3") and its variant (0 = main) in
/// *variant.
std::string baseName(const std::string& decoded, int* variant);

/// Adds a word and its variants ("name(2)", ...) to a decoder's dictionary.
void addToDecoder(PsDecoder& dec, const WordPlan& w);

/// A decoded word: which plan word, which variant, and its frames (chunk-relative).
struct DecodedWord {
  int variant = 0;
  PsSegment seg;
  std::size_t offset = 0;  ///< position among the offered words (words[first + offset])
};

/// The decoders of an AcousticAligner, each but the word pass's loaded on first need, and
/// what they share between calls.
struct AcousticDecoders {
  explicit AcousticDecoders(const AcousticOptions& o);

  PsDecoder decoder;                           ///< the word pass's first decoder
  std::unique_ptr<PsDecoder> wide;             ///< loaded on the first chunk that needs a retry
  std::map<std::string, std::string> nameByPron;  ///< "HH AH L OW|HH EH L OW" -> "w3"
  AcousticStats stats;                         ///< of the last align() call
  std::unique_ptr<PsDecoder> strict;           ///< loaded on the first suspicious path
  std::unique_ptr<PsDecoder> phone;            ///< phone pass, loaded on first need
  std::unique_ptr<PsModel> psModel;            ///< triphones and transitions, read on first need
  std::unique_ptr<PsDecoder> recogniser;       ///< lost-place recovery's recognition
  std::unique_ptr<SenoneScorer> scorer;        ///< AcousticOptions::scoreSenones, on first need
  /// The decoders of the other workers of alignSpanInPieces (threads - 1), each loaded on
  /// first need and kept for later calls.
  std::vector<std::unique_ptr<AcousticDecoders>> helpers;
  /// A helper's: the aligner's own decoders, whose model tables and senone scorer it reads
  /// (both read-only once loaded, so one copy serves every worker). Null for the aligner's.
  AcousticDecoders* shared = nullptr;
  std::once_flag modelLoaded, scorerLoaded;  ///< psModel and scorer, loaded by the first worker to need them

  /// Wide beams (PocketSphinx's suggestion for hard alignments).
  PsDecoder& wideDecoder(const AcousticOptions& o);
  /// Rarer silence between words, for paths that hide speech in a pause.
  PsDecoder& strictDecoder(const AcousticOptions& o);
  /// The phone pass: no filler loops, AcousticOptions::phonePassDownsample.
  PsDecoder& phoneDecoder(const AcousticOptions& o);
  /// N-gram recognition for lost-place recovery.
  PsDecoder& recogniserDecoder(const AcousticOptions& o);
  /// The model tables (a helper's: the shared ones).
  const PsModel& model(const std::filesystem::path& dir);
  /// The senone scorer of AcousticOptions::scoreSenones (reads the model's codebooks once; a
  /// helper's: the shared one).
  const SenoneScorer& senoneScorer(const AcousticOptions& o);
};

/// Per-word state of one align() call besides the chart, indexed like AlignInput::words.
struct WordFlags {
  std::vector<int> chosenVariant;       ///< pronunciation the decoder took
  std::vector<bool> decoded;            ///< placed by the decoder (not locked, not a fallback's)
  std::vector<bool> nextToUnscripted;   ///< flagged for speech beside it the script lacks
  std::vector<bool> asSpokenNoise;      ///< a hesitation decoded as +SPN+
  WordFlags() = default;
  explicit WordFlags(std::size_t n)
      : chosenVariant(n, 0), decoded(n, false), nextToUnscripted(n, false), asSpokenNoise(n, false) {}
};

/// A run of words between locked words (or the script's ends), aligned on its own, and its
/// audio, seconds.
struct Span {
  std::size_t first, count;
  double startSec, endSec;
};

/// What the phases of one align() call share.
struct AlignRun {
  const AlignInput& input;
  const AcousticOptions& options;
  AcousticDecoders& impl;
  const audio::Signal& signal;
  std::string src;          ///< the input's name in messages
  double duration = 0.0;    ///< of the signal, s
  double rangeStart = 0.0;  ///< the range aligned, s
  double rangeEnd = 0.0;
  std::vector<WordPlan> plan;  ///< one per input word
  core::TimingChart chart;     ///< being filled
  WordFlags flags;
  std::vector<SpeechIsland> islands;  ///< detail::speechIslands of the signal
  std::vector<double> cuts;           ///< pause centres between them: where chunks may end
  std::optional<EdgeEnergy> edges;
  std::size_t chunkCounter = 0;       ///< chunks planned so far (AcousticOptions::forceFailChunks)
  /// Work on the signal alone that align() needs after the spans (edge refinement's tracks):
  /// a worker of alignSpanInPieces with nothing else to do takes it, else align() runs it after
  /// the spans. Empty once run.
  std::function<void()> spareWork;
};

/// One span being aligned chunk by chunk (alignSpan).
struct SpanState {
  Span span;           ///< with long edge silence trimmed off (trimEdgeSilence)
  bool piece = false;  ///< a piece of lost-place recovery: see alignSpan
  std::size_t next = 0;     ///< first word not yet placed
  double chunkStart = 0.0;  ///< where the next chunk starts, s
  /// Chunks of this span whose words were placed, so a failure after the first one can be
  /// told from a span that fails at once.
  std::size_t kept = 0;
  /// A chunk after a kept one left words out (optional-word retry), went to the energy
  /// fallback, or placed words that hardly fit (kLagMeanConfidence).
  bool lateTrouble = false;
  std::size_t end() const { return span.first + span.count; }
};

/// A chunk as planned: its audio, the words offered and how.
struct ChunkPlan {
  TimeSpan ch;                ///< the chunk's audio, s
  bool last = false;          ///< reaches the span's end: offered every remaining word
  std::size_t remaining = 0;  ///< words of the span not yet placed
  double expected = 0.0;      ///< words expected in the chunk at the span's mean rate
  std::size_t offer = 0;      ///< words offered: words[next, next + offer)
  bool prefix = false;        ///< any non-empty prefix of them may be decoded
  std::vector<std::int16_t> pcm;
  std::vector<float> cmnPrior;  ///< cepstral mean of the audio around a short chunk, or empty
  std::string grammar;          ///< the JSGF of the offered words
  double fillProb = 0.0;        ///< -fillprob for the decodes
  bool forced = false;          ///< AcousticOptions::forceFailChunks names it
  bool cannotFit = false;       ///< a last chunk offered far more words than it can hold
  const std::vector<float>* prior() const { return cmnPrior.empty() ? nullptr : &cmnPrior; }
};

/// Which decode of a chunk gave the words kept.
enum class ChunkAttempt {
  None,      ///< none matched: the chunk goes to the fallback
  Default,   ///< the word pass's decoder
  Wide,      ///< the wide-beam retry
  Optional,  ///< the wide-beam retry with every word optional
  Strict,    ///< decoded again with rarer silence (the accepted path hid speech in a pause)
};

/// What decodeChunk found.
struct ChunkDecode {
  bool ok = false;                ///< a path matched the offered words
  ChunkAttempt winner = ChunkAttempt::None;
  bool optionalUsed = false;      ///< the every-word-optional retry was accepted (words missing)
  std::vector<DecodedWord> got;   ///< the path's words, in order
  std::vector<PsSegment> pathSegs;  ///< the accepted path's segments, fillers included
  PsScores scores;                ///< the accepted path's decoder's scores, for the phones
};

// --- Before the spans (acoustic_aligner.cpp) -----------------------------------------------

/// The decoder's view of every input word (pronunciations, variants, dictionary name), added
/// to run.impl.decoder's dictionary.
std::vector<WordPlan> planWords(const AlignInput& input, const AcousticOptions& options,
                                AcousticDecoders& impl);

/// Puts the locked words into run.chart and returns the spans between them. Throws
/// InputError for a lock out of order or outside the range.
std::vector<Span> spansBetweenLocks(AlignRun& run);

/// Throws InputError when no speech island lies in the range (no alignment is possible there).
void checkSpeechInRange(const AlignRun& run);

// --- One span, chunk by chunk (acoustic_span.cpp) -------------------------------------------

/// Aligns the span of `st` chunk by chunk into run.chart (words, and phones when
/// AcousticOptions::phones), resetting st.kept and st.lateTrouble. A piece (st.piece: a piece
/// of a span aligned again by lost-place recovery) leaves the words its last chunk's
/// every-word-optional retry did not find at its end out (zero length, flagged) instead of an
/// error. Throws InputError when the span has no audio, a chunk matches nothing and the
/// fallback fails (or there is none), or words are left over at its end.
void alignSpan(AlignRun& run, SpanState& st);

/// Throws InputError when the span is too short for any word.
void checkSpanHasAudio(const AlignRun& run, const Span& span);

/// Cuts long silence before the first and after the last speech island off the span
/// (kEdgeSilenceKeepSec is kept).
void trimEdgeSilence(const std::vector<SpeechIsland>& islands, Span& span);

/// Plans the chunk that starts at st.chunkStart with words from st.next: its end (at a pause),
/// the words offered, the grammar, the cepstral mean prior. Counts the chunk in run.impl.stats.
ChunkPlan planChunk(AlignRun& run, const SpanState& st);

/// The senones a grammar of words[first, first + count) can reach (AcousticOptions::
/// scoreSenones). `anyOrder` (the every-word-optional grammar): any word may follow any, so a
/// word edge's context is any phone. Otherwise (the exact sequence and its prefixes) a word's
/// first phone follows the last phone of a pronunciation of the word before, or silence, and
/// its last phone precedes the first phone of one of the next word, or silence (fsg_lextree.c's
/// left and right context sets, fillers counting as silence; the first word follows silence).
/// Silence and the fillers are always reachable. Ascending senone ids.
std::vector<int> reachableSenones(const PsModel& model, const std::vector<WordPlan>& words, std::size_t first,
                                  std::size_t count, bool anyOrder);

/// Decodes a planned chunk offering words[next, next + cp.offer): the word pass's decoder,
/// then the wide-beam retry, then with every word optional, and when the accepted path hides
/// speech in a silence, again with rarer silence. Counts the retries in run.impl.stats.
ChunkDecode decodeChunk(AlignRun& run, const ChunkPlan& cp, std::size_t next);

/// Aligns the words a chunk that matched nothing is expected to hold with the fallback aligner
/// (TimingSource::Fallback, words and phones) and returns how many it placed. Throws
/// InputError without a fallback, or when it fails too.
std::size_t fallBackChunk(AlignRun& run, SpanState& st, const ChunkPlan& cp);

/// Of a non-final chunk's words, keeps those that end before its last kTailSec (at least one),
/// or up to a pause between two of them shortly before. Returns where the next chunk starts:
/// the middle of that pause, or -1 for the end of the last kept word.
double trimChunkTail(std::vector<DecodedWord>& got, const TimeSpan& ch);

/// Word times, confidences and variants of the decoded words of words[next...].
void placeWords(AlignRun& run, std::size_t next, const TimeSpan& ch, const std::vector<DecodedWord>& got);

/// True when at least kLagMinWords placed words of a chunk have a mean confidence below
/// kLagMeanConfidence: they may lag their audio.
bool hardlyFits(const core::TimingChart& chart, std::size_t next, const std::vector<DecodedWord>& got);

/// Words of words[next, next + consumed) the path left out (optional-word retry): zero length
/// at the end of the word before, flagged, confidence 0.
void placeLeftOut(AlignRun& run, const SpanState& st, const TimeSpan& ch,
                  const std::vector<DecodedWord>& got, std::size_t consumed);

/// Flags the words on both sides of a spoken-noise filler of at least kSpokenNoiseMinSec in
/// the accepted path; `got` are the path's kept words of chart.words[first...]. Returns how
/// many words it flagged.
std::size_t flagSpokenNoise(core::TimingChart& chart, const std::vector<PsSegment>& segs,
                            const std::vector<DecodedWord>& got, std::size_t first, bool lastChunk,
                            std::vector<bool>& nextToUnscripted);

// --- Phones of a chunk (acoustic_phones.cpp) --------------------------------------------------

/// A chunk's phones as aligned, before they are fitted into their words.
struct PhonePath {
  std::vector<std::pair<std::size_t, std::string>> seq;  ///< word index, phone
  std::vector<const std::vector<std::string>*> prons;     ///< chosen pronunciation per word
  double p0 = 0.0, p1 = 0.0;  ///< the audio aligned, s; frames of phs count from p0
  std::vector<PsSegment> phs;  ///< one per phone of seq when the phone path matches
  /// Per phone of phs: its posterior mean start and end, s (when the alignment on the word
  /// pass's scores gave them).
  std::vector<std::pair<double, double>> meanSec;
  /// Per phone of phs, beside meanSec: the posterior standard deviations of its start and end, s.
  std::vector<std::pair<double, double>> sdSec;
  bool ok() const { return phs.size() == seq.size(); }
};

/// The phones of a chunk's placed words: aligned on the scores of the accepted path's decoder
/// (phone_viterbi.hpp), else (no scores, or no path) a phone decode of their own; the words'
/// pause edges moved to the phone path (AcousticOptions::edgesFromPhonePass) and inner
/// boundaries toward their posterior mean; the phones, fitted into their words, appended to
/// run.chart.phones.
void alignChunkPhones(AlignRun& run, const TimeSpan& ch, const std::vector<float>* prior,
                      std::size_t next, const std::vector<DecodedWord>& got, const PsScores& scores);

/// The phone path of a chunk's placed words (first two steps of alignChunkPhones).
PhonePath phonePath(AlignRun& run, const TimeSpan& ch, const std::vector<float>* prior,
                    std::size_t next, const std::vector<DecodedWord>& got, const PsScores& scores);

/// Moves the words' edges to a matched phone path (pause edges, posterior means).
void moveWordEdges(AlignRun& run, const TimeSpan& ch, std::size_t next,
                   const std::vector<DecodedWord>& got, const PhonePath& path);

/// Appends the phones of the path to run.chart.phones, inside their words' times (spread
/// evenly when the path did not match).
void addPhones(AlignRun& run, std::size_t next, const std::vector<DecodedWord>& got, const PhonePath& path);

// --- Lost-place recovery and final checks (acoustic_aligner.cpp) -------------------------------

/// Aligns one span; one longer than 1.5 * AcousticOptions::pieceSec in independent pieces,
/// on up to AcousticOptions::threads cores (acoustic_pieces.cpp): cut near a pause about every
/// pieceSec where recognition with the script's language model agrees with the script for
/// several words, each piece aligned by alignSpanRecovering with its own decoders, merged in
/// piece order. The chart does not depend on the thread count. Shorter spans, and spans where
/// no cut is found, go to alignSpanRecovering as they are.
void alignSpanInPieces(AlignRun& run, const Span& span);

/// Aligns one span, and a long one again in pieces when it failed after its first chunk or
/// went wrong later on (lost-place recovery, AcousticOptions::anchorRun).
void alignSpanRecovering(AlignRun& run, const Span& span);

/// `pcm` recognised on run.impl's recogniser with the n-gram search of `model` (ARPA text,
/// scriptLanguageModel; the words added to the recogniser). From a senone table of its frames
/// when the aligner scores its own senones (AcousticOptions::scoreSenones): the same words and
/// frames as from the audio (PsDecoder::recogniseFrames) for about half the CPU, the table's
/// kernel scoring each codebook once for both passes of the search; else from the audio. A
/// recogniser that decoded audio once recognises from audio from then on (PsDecoder::
/// decodeFrames). Throws what PsDecoder::recognise throws.
std::vector<PsSegment> recogniseScript(AlignRun& run, const std::string& model, const std::vector<std::int16_t>& pcm);

/// The cuts of lost-place recovery: the span's audio recognised with its script's language
/// model, the cuts before runs of words recognised right. Empty: no recovery.
std::vector<AnchorCut> anchorCutsOf(AlignRun& run, const Span& span);

/// Forgets what a failed attempt at a span wrote, so it can be aligned again.
void clearSpan(AlignRun& run, const Span& span);

/// Word edges next to silence refined on the signal's tracks (edge_refine.hpp: EdgeTracks::of
/// the signal with defaultEdgeRules()), phones following them.
void refineWordEdges(AlignRun& run, const EdgeTracks& tracks);

/// Throws InputError when much of the speech lies outside every word (the script is much
/// shorter than the recording).
void checkScriptCoversSpeech(const AlignRun& run);

/// Flags words below AcousticOptions::flagBelowConfidence and throws InputError when the
/// script seems longer than the recording (squeezed phones) or not the recording's (misfits).
void flagAndCheckFit(AlignRun& run);

}  // namespace speaku2::align::detail
