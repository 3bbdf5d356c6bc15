#pragma once
// Our own scoring of a PocketSphinx PTM model's senones (AcousticOptions::scoreSenones): the
// Gaussian codebooks (`means`, `variances`) and the 8-bit mixture weights (`sendump`) of the
// model folder, read as PocketSphinx 5prealpha reads them (ms_gauden.c, ptm_mgau.c), and
// evaluated as its ptm_mgau_frame_eval does with every codebook active (-compallsen): every
// density of every codebook, the top N per codebook and stream, the same integer log units,
// clipping and 8-bit log-add table. Only the senones a chunk's grammar can reach are mixed;
// the table is written as a PocketSphinx senone log that every decode of the chunk reads
// (ps_decode_senscr) instead of scoring the frames again.
//
// (Private to speaku2::align; owner: acoustic aligner work.)

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "pocketsphinx_decoder.hpp"

namespace speaku2::align::detail {

/// Features of consecutive frames as the decoder computes them (PsDecoder::features):
/// `dims` values per frame, the model's streams one after another.
struct PsFeatures {
  int frames = 0;
  int dims = 0;
  std::vector<float> value;  ///< frames x dims
  const float* frame(int f) const { return value.data() + std::size_t(f) * std::size_t(dims); }
};

/// Scores of the senones in `ids` for consecutive frames, normalised as PocketSphinx's are:
/// each frame's best (among `ids`) scores 0, larger is worse, in its units (log base shifted
/// right by 10 bits).
struct SenoneTable {
  int senones = 0;             ///< of the model
  int frames = 0;
  double logBase = 0.0;        ///< the decoder's log base (for the senone log's header)
  std::vector<int> ids;        ///< ascending
  std::vector<std::int16_t> score;  ///< frames x ids.size()
  std::vector<int> column;          ///< per senone of the model: its index in `ids`, or -1
  /// What SenoneScorer needs to score further senones on these frames (SenoneScorer::
  /// activeBest): per frame the best of `ids` before normalising, and per codebook and stream
  /// the top N densities of each frame and their clipped scores.
  std::vector<int> bestRaw;
  std::vector<std::uint8_t> topCw;   ///< codebook x stream x frames x topn: the density
  std::vector<std::int16_t> topRaw;  ///< and its log-likelihood, shifted as acmod.h's SENSCR_SHIFT
  /// A table scored for no senones scores its codebooks as frameScores() asks for them (one
  /// codebook on a block of frames at a time; on the dev data about half of them are ever
  /// asked for): its features and what has been scored so far, shared by the table's copies
  /// and safe for several threads' decodes. `topCw` and `topRaw` are then empty.
  struct Lazy;
  std::shared_ptr<Lazy> lazy;
  /// The table as PocketSphinx's senone log (acmod_write_scores' format, header included):
  /// the input of PsDecoder::decodeScores. Senones outside `ids` read as unscored.
  std::string senoneLog() const;
  /// The table as PsScores (dense, kUnscored outside `ids`).
  PsScores dense(double silprob) const;
};

/// -topn of the senone tables the aligner and the recogniser score (AcousticOptions::
/// scoreSenones, RecogniserOptions::scoreSenones): PocketSphinx's default, as the decoders use.
inline constexpr int kSenoneTableTopN = 4;

class SenoneScorer {
 public:
  /// Reads `means`, `variances` and `sendump` in `modelDir` for a model of `senoneCodebook.size()`
  /// senones whose senone s belongs to codebook (CI phone) senoneCodebook[s]; `logBase` is the
  /// decoder's (-logbase), `topn` its -topn. Throws InputError naming the file when one is
  /// missing or not in the expected format, or does not fit the model definition.
  SenoneScorer(const std::filesystem::path& modelDir, const std::vector<int>& senoneCodebook,
               double logBase, int topn);
  ~SenoneScorer();
  SenoneScorer(const SenoneScorer&) = delete;
  SenoneScorer& operator=(const SenoneScorer&) = delete;

  int dims() const { return dims_; }
  int senones() const { return int(sen2cb_.size()); }

  /// How the densities are scored: the fastest code this processor runs (AVX2 where it has
  /// it), or the portable code every processor runs. Both give the same table.
  enum class Kernel { Fastest, Portable };
  /// Scores senones `ids` (ascending, each < senones()) on every frame of `features`.
  /// With no `ids`, the codebooks are scored later, as frameScores() needs them (the same
  /// scores). Throws InvalidArgument when the features' width is not the model's.
  SenoneTable score(const PsFeatures& features, const std::vector<int>& ids, Kernel how = Kernel::Fastest) const;

  /// Senones `ids[0..n)` on frame `t` of `table` as ptm_mgau_frame_eval scores them with
  /// exactly those senones active (their codebooks active, each stream normalised over those
  /// codebooks, the senones relative to their best): a PsDecoder::FrameScorer. `table` may
  /// have been scored for no senones (its top N is what this needs). `topn` (1 to the
  /// scorer's, 0: the scorer's): a decoder's smaller -topn, mixed over the best `topn` only.
  void frameScores(const SenoneTable& table, int t, const std::uint16_t* ids, std::size_t n, std::int16_t* out,
                   int topn = 0) const;

 private:
  int nCb_ = 0, nFeat_ = 0, nDen_ = 0, nDenPad_ = 0, dims_ = 0, topn_ = 4;
  std::vector<int> featLen_, featOff_;
  /// Per codebook and stream: dims x densities (transposed so densities are contiguous;
  /// densities padded to a multiple of 8).
  std::vector<float> mean_, var_;
  std::vector<float> det_;             ///< codebook x stream x density
  std::vector<std::size_t> blockOff_;  ///< start of each codebook x stream block in mean_/var_
  std::vector<std::uint8_t> mixw_;     ///< senone x stream x density, negated 8-bit log weights
  std::vector<int> sen2cb_;
  std::vector<std::uint8_t> addTable_;  ///< 8-bit log-add table, 256 entries
  double logBase_ = 0.0;
  /// Scores codebook `cb` of a lazy table on the block of frames holding frame `t`, unless done.
  void scoreLazily(const SenoneTable& table, int cb, int t) const;
};

}  // namespace speaku2::align::detail
