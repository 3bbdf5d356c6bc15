#pragma once
// RAII wrapper around one PocketSphinx 5prealpha decoder used for forced alignment: a decoder
// with an empty dictionary, words added on demand, a JSGF grammar per decode. Status codes are
// converted to speaku2 errors here, at the call site.
//
// (Private to speaku2::align; owner: acoustic aligner work.)

#include <cstdint>
#include <array>
#include <filesystem>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "speaku2/core/interrupts.hpp"

struct ps_decoder_s;
struct cmd_ln_s;

namespace speaku2::align::detail {

/// PocketSphinx frames are 10 ms (-frate 100, the en-us model's rate).
inline constexpr double kPsFrameSec = 0.01;

/// PocketSphinx's default language weights of the n-gram search's second pass (-fwdflatlw
/// 8.5) and third (-bestpathlw 9.5) against its first (-lw 6.5).
inline constexpr double kPsFlatWeightRatio = 8.5 / 6.5;
inline constexpr double kPsBestPathWeightRatio = 9.5 / 6.5;

struct PsSettings {
  // Wider than PocketSphinx's defaults (1e-48, 7e-29, 1e-48): with a grammar of one word
  // sequence few hypotheses survive anyway, and the defaults prune the right path on hard
  // spontaneous speech (mfa_cold_corpus3 "probably gonna cough here" lands 0.5-1.5 s late);
  // about 10% more CPU on the LJ set
  // (docs/dev/acoustic-aligner-experiments.md, Method in detail, item 2).
  double beam = 1e-80;   ///< -beam (smaller = wider)
  double wbeam = 1e-60;  ///< -wbeam, word exits
  double pbeam = 1e-80;  ///< -pbeam, phone transitions
  double silprob = 0.005; ///< -silprob, silence between words (PocketSphinx default)
  int topn = 4;          ///< -topn Gaussians per codebook (PTM model)
  int ds = 1;            ///< -ds frame downsampling of the GMM computation
  /// -fsgusefiller: silence and noise loops at every grammar state. The phone pass turns it off
  /// and puts its own optional silence/noise words between words only.
  bool fillers = true;
  /// Keep the senone scores the decoder computed for each frame (PocketSphinx's senone log,
  /// -senlogdir, in a private scratch folder), for takeScores(). Costs no extra scoring: only
  /// the senones the search had active are logged.
  bool keepScores = false;
  /// With `fillers`: every filler word of the model's filler dictionary gets its loop,
  /// the last one too. PocketSphinx 0.8+5prealpha's grammar search skips the dictionary's last
  /// filler (fsg_search_add_silences loops `wid < dict_filler_end`, which is inclusive), and in
  /// the en-us model that is [SPEECH], the spoken-noise model (+SPN+). The decoder then
  /// reads a copy of the model's noisedict with one unused entry after it.
  bool allFillers = false;
  /// -compallsen: score every senone on every frame (tests compare the aligner's own senone
  /// scores with these).
  bool allSenones = false;
  /// -dict; empty: none, the words come from addWord (the aligner). Recognition of speech
  /// without a script (recogniser.hpp) loads the model's full dictionary.
  std::filesystem::path dictionary;
  /// -lw of the n-gram search (recognition), and its second and third passes' weights
  /// (-fwdflatlw, -bestpathlw) in PocketSphinx's default proportions; 0: PocketSphinx's
  /// defaults (6.5, 8.5, 9.5).
  double languageWeight = 0.0;
};

/// Senone scores of consecutive 10 ms frames as the decoder computed them: PocketSphinx's
/// units (its log base, shifted right by 10 bits), normalised so that each frame's best senone
/// scores 0 and larger is worse; senones the search did not score hold kUnscored.
/// Dense (`column` empty: a column per senone of the model), or over the senones the search
/// scored on some frame only (`column` maps the model's senones to them): the same scores,
/// read with at().
struct PsScores {
  static constexpr std::int16_t kUnscored = 0x7fff;  ///< SENSCR_DUMMY in acmod.h
  double unitLn = 0.0;   ///< natural log of one score unit (from the log's "logbase")
  double silprob = 0.0;  ///< -silprob of the decoder that computed them
  int senones = 0;
  int frames = 0;
  std::vector<std::int16_t> score;  ///< frames x width()
  /// Per senone of the model, its column in `score` (-1: never scored); empty: the identity.
  std::vector<int> column;
  int width() const { return column.empty() ? senones : widthCols; }
  int widthCols = 0;  ///< columns when `column` is given
  /// Frame f's row: width() scores, column by column (with an empty `column`, senone by senone).
  const std::int16_t* frame(int f) const { return score.data() + std::size_t(f) * std::size_t(width()); }
  /// The score of senone `sen` on frame `f`.
  std::int16_t at(int f, int sen) const {
    if (column.empty()) return frame(f)[sen];
    const int c = column[std::size_t(sen)];
    return c < 0 ? kUnscored : frame(f)[c];
  }
  bool empty() const { return frames == 0; }
};

/// The senones a decode from a senone table (PsDecoder::decodeFrames) had active, frame by
/// frame: those PocketSphinx would have scored had it scored the frames itself (the senones of
/// its search's active HMMs, and the senones it adds to bridge gaps of more than 255 in their
/// 8-bit list). Its own scoring normalises each frame by the best of these, and its senone log
/// (PsSettings::keepScores) holds only these.
struct PsActiveSenones {
  std::vector<std::uint32_t> first;  ///< frames + 1 offsets into `ids`
  std::vector<std::uint16_t> ids;    ///< ascending within a frame
  std::vector<std::int16_t> score;   ///< per id: its score, relative to the frame's best
  int frames() const { return first.empty() ? 0 : int(first.size()) - 1; }
  const std::uint16_t* begin(int f) const { return ids.data() + first[std::size_t(f)]; }
  const std::uint16_t* end(int f) const { return ids.data() + first[std::size_t(f) + 1]; }
};

/// One decoded segment: a grammar word or a filler ("<sil>", "[NOISE]", ...).
struct PsSegment {
  std::string word;      ///< dictionary name as decoded, including "(2)" for variants
  int startFrame = 0;    ///< first 10 ms frame
  int endFrame = 0;      ///< last frame, inclusive
  double acousticLn = 0; ///< acoustic score of the segment, natural log (<= 0)
  bool filler() const;   ///< "<...>", "[...]" or "(NULL)"
};

class PsDecoder {
 public:
  /// Loads the model in `modelDir`. Throws InputError naming the folder if it cannot.
  PsDecoder(const std::filesystem::path& modelDir, const PsSettings& settings);
  ~PsDecoder();
  PsDecoder(const PsDecoder&) = delete;
  PsDecoder& operator=(const PsDecoder&) = delete;

  /// Adds `name` with ARPAbet `phones` (no stress digits) unless already present. A name with
  /// "(N)" is a variant of the base name. Throws InvalidArgument for a phone the model lacks.
  void addWord(const std::string& name, const std::vector<std::string>& phones);
  bool hasWord(const std::string& name) const { return words_.count(name) != 0; }

  /// Decodes 16-bit mono samples at 16 kHz against a JSGF grammar. Returns the best path's
  /// segments in time order (empty if the decoder found no path). Throws Error if PocketSphinx
  /// rejects the grammar or the audio.
  /// `cmnPrior`: when given, the cepstral mean normalisation starts from this mean (from
  /// cepstralMean() of the audio around a short chunk) instead of the chunk's own mean.
  std::vector<PsSegment> decode(const std::string& jsgf, const std::vector<std::int16_t>& pcm,
                                const std::vector<float>* cmnPrior = nullptr);

  /// Recognises 16-bit mono samples at 16 kHz with the n-gram search and `arpaModel` (ARPA
  /// text of a language model over words added with addWord; detail::scriptLanguageModel),
  /// instead of a grammar. Returns the best hypothesis' segments in time order, fillers
  /// included. The next decode() sets its grammar again. Throws Error if PocketSphinx rejects
  /// the model or the audio, or the scratch file for the model cannot be written.
  std::vector<PsSegment> recognise(const std::string& arpaModel, const std::vector<std::int16_t>& pcm);

  /// Recognises like recognise() with a language model file (ARPA or PocketSphinx's binary
  /// .lm.bin, e.g. the model's own en-us.lm.bin) over the decoder's dictionary
  /// (PsSettings::dictionary). Throws Error when PocketSphinx rejects the file or the audio.
  std::vector<PsSegment> recogniseWithModelFile(const std::filesystem::path& lmFile,
                                                const std::vector<std::int16_t>& pcm);

  /// Mean cepstrum (the front end's 13 MFCCs) of 16-bit mono samples at 16 kHz, as batch CMN
  /// would compute it for an utterance of these samples.
  std::vector<float> cepstralMean(const std::vector<std::int16_t>& pcm);

  /// -fillprob (noise and spoken-noise fillers, not silence) of the next decode(): the grammar
  /// search reads it when a grammar is set. PocketSphinx's default is 1e-8.
  void setFillerProb(double p);

  /// With PsSettings::keepScores: the senone scores of every frame of the last decode()
  /// (empty when the decoder kept none, or when the decode was longer than maxFrames: the
  /// dense table costs 2 bytes per senone and frame, 10 MB per 10 s). Throws Error when the
  /// log cannot be read back.
  PsScores takeScores(int maxFrames = 4000);

  /// The features decode() computes for `pcm` with `cmnPrior` (same front end, noise estimate
  /// warmed the same way, same cepstral mean normalisation): frames x the model's streams'
  /// values, one stream after another. Throws Error when the front end fails.
  struct Features {
    int frames = 0;
    int dims = 0;
    std::vector<float> value;
  };
  Features features(const std::vector<std::int16_t>& pcm, const std::vector<float>* cmnPrior = nullptr);

  /// Scores senones `ids[0..n)` (ascending) on `frame` as PocketSphinx's own scoring would
  /// with exactly those active: into `out[0..n)`, its units, relative to the best of them.
  using FrameScorer = std::function<void(int frame, const std::uint16_t* ids, std::size_t n, std::int16_t* out)>;
  /// Decodes `frames` frames against a JSGF grammar with scores from `score` instead of from
  /// audio: ps_decode_senscr reads a senone file whose frames are scored as the search asks
  /// for them, with the senones it has active then, so the search, its path and its scores are
  /// those of a decode of the audio the scores come from (SenoneScorer: one scoring of a
  /// chunk's codebooks serves all its decodes). Returns the best path's segments like
  /// decode(); the senones scored are kept (activeSenones, activeScores). Throws Error when
  /// PocketSphinx rejects the grammar, when this PocketSphinx build does not have
  /// 0.8+5prealpha's layout (tracksActiveSenones), and when this decoder has decoded audio
  /// before: PocketSphinx 5prealpha's whole-utterance decode grows its feature buffer but not
  /// the table of frame positions beside it (acmod_process_full_cep), which ps_decode_senscr
  /// then writes past (a heap overrun). A decoder either decodes audio or reads scores.
  std::vector<PsSegment> decodeFrames(const std::string& jsgf, int frames, const FrameScorer& score);
  /// Recognises like recognise() with scores from `score` instead of from audio, as
  /// decodeFrames() decodes a grammar: the same words and frames as recognise() of the audio
  /// the scores come from (both passes of the n-gram search read them). The same
  /// preconditions and errors as decodeFrames().
  std::vector<PsSegment> recogniseFrames(const std::string& arpaModel, int frames, const FrameScorer& score);
  /// recogniseWithModelFile() with scores from `score` instead of from audio, as
  /// recogniseFrames() recognises with a script's model: the same words and frames as the
  /// audio's, the same preconditions and errors.
  std::vector<PsSegment> recogniseFramesWithModelFile(const std::filesystem::path& lmFile, int frames,
                                                      const FrameScorer& score);
  /// Whether this decoder has decoded audio (it can then no longer read scores).
  bool decodedAudio() const { return decodedAudio_; }
  /// Whether this PocketSphinx build keeps the search's state where decodeFrames() reads it
  /// (0.8+5prealpha's acmod_t).
  bool tracksActiveSenones() const;
  /// The model's senone count (0 when !tracksActiveSenones()).
  int senones() const;
  /// The senones the last decodeFrames() scored, frame by frame.
  const PsActiveSenones& activeSenones() const { return active_; }
  /// Those scores as the senone log keepScores would have kept them (the others unscored).
  PsScores activeScores() const;

  /// The decoder's log base (-logbase).
  double logBase() const;
  /// The n-gram search's language weights as the decoder was configured: -lw, -fwdflatlw and
  /// -bestpathlw (its first, second and third pass).
  std::array<double, 3> languageWeights() const;
  /// -silprob of this decoder.
  double silprob() const { return silprob_; }
  /// -topn of this decoder.
  int topn() const { return topn_; }

 private:
  struct Closer {
    void operator()(ps_decoder_s* ps) const;
    void operator()(cmd_ln_s* config) const;
  };
  std::unique_ptr<cmd_ln_s, Closer> config_;
  std::unique_ptr<ps_decoder_s, Closer> ps_;
  void setGrammar(const std::string& jsgf);
  /// Throws the internal error decodeFrames() and recogniseFrames() give when this decoder
  /// cannot read scores (it decoded audio, or PocketSphinx keeps its state elsewhere).
  void requireScoreInput() const;
  /// Sets the n-gram search of `arpaModel` (ARPA text) active.
  void useLanguageModel(const std::string& arpaModel);
  /// Sets the n-gram search of the language model file `lmFile` active (loaded on first use).
  void useLanguageModelFile(const std::filesystem::path& lmFile);
  /// ps_decode_senscr of `frames` frames scored by `score` through the active search
  /// (`rewindable`: an n-gram search, whose second pass reads the frames again).
  std::vector<PsSegment> decodeScored(int frames, const FrameScorer& score, bool rewindable);
  /// One utterance of `pcm` through the active search (a stream of its own, see decode()).
  std::vector<PsSegment> run(const std::vector<std::int16_t>& pcm, const std::vector<float>* cmnPrior);
  std::vector<PsSegment> segments();

  std::set<std::string> words_;
  std::filesystem::path modelDir_;
  std::filesystem::path lmFile_;  ///< the language model file loaded as search "model", if any
  double silprob_ = 0.0;
  int topn_ = 4;
  bool decodedAudio_ = false;  ///< run() was called (decodeFrames may not be)
  PsActiveSenones active_;     ///< of the last decodeFrames()
  std::filesystem::path scoreDir_;  ///< -senlogdir (keepScores), removed with the decoder
  std::unique_ptr<core::ScratchFolder> scoreDirOnInterrupt_;  ///< and on Ctrl-C
};

}  // namespace speaku2::align::detail
