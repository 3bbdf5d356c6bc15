// Our own scoring of a PocketSphinx PTM model's senones (see senone_scorer.hpp).
#include "senone_scorer.hpp"

#include <sphinxbase/logmath.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>

#include "ps_model.hpp"
#include "speaku2/core/error.hpp"

#if defined(__GNUC__) && defined(__x86_64__)
#include <immintrin.h>
#endif

namespace speaku2::align::detail {
namespace {

constexpr std::uint32_t kS3Magic = 0x11223344;  // sphinxbase bio.h BYTE_ORDER_MAGIC
constexpr int kSenscrShift = 10;                // acmod.h SENSCR_SHIFT
constexpr int kMaxNegAscr = 96;                 // tied_mgau_common.h MAX_NEG_ASCR
constexpr int kWorstScore = int(0xE0000000);    // hmm.h WORST_SCORE
constexpr float kVarFloor = 1e-4f;              // PocketSphinx -varfloor default
constexpr std::int16_t kDummy = PsScores::kUnscored;  // acmod.h SENSCR_DUMMY
/// Densities per codebook this scorer supports (the en-us model has 128).
constexpr int kMaxDensities = 256;
constexpr int kMaxTopN = 16;


/// Bounds-checked native-order reader over a model file's bytes.
class Reader {
 public:
  Reader(const std::string& data, const std::filesystem::path& file) : d_(data), file_(file) {}
  template <class T>
  T get() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, d_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  const char* take(std::size_t n) {
    need(n);
    const char* p = d_.data() + at_;
    at_ += n;
    return p;
  }
  void seek(std::size_t to) {
    if (to > d_.size()) fail("ends early (truncated?)");
    at_ = to;
  }
  std::size_t at() const { return at_; }
  std::size_t size() const { return d_.size(); }
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError("acoustic: model file " + file_.string() + " " + what +
                     "; reinstall pocketsphinx-en-us or use --aligner energy");
  }

 private:
  void need(std::size_t n) const {
    if (n > d_.size() || at_ > d_.size() - n) fail("ends early (truncated?)");
  }
  const std::string& d_;
  std::filesystem::path file_;
  std::size_t at_ = 0;
};

/// A Gaussian parameter file (s3 format, ms_gauden.c gauden_param_read): codebooks x streams
/// x densities x stream length floats.
struct GaussParams {
  int nCb = 0, nFeat = 0, nDen = 0;
  std::vector<int> featLen;
  std::vector<float> value;  ///< in file order
};

GaussParams readGauss(const std::filesystem::path& file) {
  const std::string data = readModelFile(file);
  Reader r(data, file);
  const auto end = data.find("endhdr\n");
  if (data.rfind("s3\n", 0) != 0 || end == std::string::npos) r.fail("has no s3 header");
  const bool chksum = data.substr(0, end).find("\nchksum0 ") != std::string::npos;
  r.seek(end + 7);
  if (r.get<std::uint32_t>() != kS3Magic) r.fail("is in the other byte order (not supported)");
  GaussParams g;
  g.nCb = r.get<std::int32_t>();
  g.nFeat = r.get<std::int32_t>();
  g.nDen = r.get<std::int32_t>();
  if (g.nCb <= 0 || g.nCb > 256 || g.nFeat <= 0 || g.nFeat > 8 || g.nDen <= 0 || g.nDen > kMaxDensities) {
    r.fail("has codebook dimensions this aligner does not support");
  }
  std::size_t blk = 0;
  for (int f = 0; f < g.nFeat; ++f) {
    const int len = r.get<std::int32_t>();
    if (len <= 0 || len > 256) r.fail("has a bad stream length");
    g.featLen.push_back(len);
    blk += std::size_t(len);
  }
  const auto n = std::size_t(std::uint32_t(r.get<std::int32_t>()));
  if (n != std::size_t(g.nCb) * std::size_t(g.nDen) * blk) r.fail("holds a parameter count that does not match its dimensions");
  g.value.resize(n);
  std::memcpy(g.value.data(), r.take(n * sizeof(float)), n * sizeof(float));
  if (chksum) r.get<std::uint32_t>();
  if (r.at() != r.size()) r.fail("has more data than its header says");
  return g;
}

int fastAdd(const std::uint8_t* table, int x, int y) {
  // tied_mgau_common.h fast_logmath_add: both are negated logs (smaller is better).
  const int d = x > y ? x - y : y - x;
  const int r = x > y ? y : x;
  return r - (d < 256 ? int(table[d]) : 0);
}

/// Eight floats (GCC vector extension: one AVX register, or two SSE registers on baseline
/// x86-64; the arithmetic is element by element, IEEE single precision, as scalar code's).
typedef float V8 __attribute__((vector_size(32)));
typedef std::int32_t V8I __attribute__((vector_size(32)));
constexpr int kLanes = 8;

/// Groups of kLanes densities summed side by side (their accumulators stay in registers:
/// eight of the sixteen AVX registers; densities are padded to a multiple of kGroups x kLanes).
constexpr int kGroups = 8;

}  // namespace

/// A codebook-stream block's top N on consecutive frames (evalBlock, evalBlockAvx2).
using EvalKernel = void (*)(const float* feat, int frames, int stride, int off, int len, int nDenPad, const float* mean,
                            const float* var, const float* det, int topn, std::int32_t* topCw,
                            std::int32_t* topScore, std::size_t topStride);

namespace {

/// The n-th largest (1 <= n <= 8) of eight values, by a sorting network (Batcher's odd-even
/// merge sort of 8: 19 exchanges, no branches).
inline std::int32_t nthLargest8(std::int32_t* m, int n) {
  static constexpr std::uint8_t kNet[19][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3}, {4, 6},
                                               {5, 7}, {1, 2}, {5, 6}, {0, 4}, {1, 5}, {2, 6}, {3, 7},
                                               {2, 4}, {3, 5}, {1, 2}, {3, 4}, {5, 6}};
#pragma GCC unroll 19
  for (const auto& e : kNet) {
    const std::int32_t a = m[e[0]], b = m[e[1]];
    m[e[0]] = std::max(a, b);
    m[e[1]] = std::min(a, b);
  }
  return m[n - 1];
}

/// The top N of the candidate densities `cand[0..nc)` (ascending) by their scores `score[d]`,
/// best first, into `cw` and `sc`; inserted in density order, so that of equal scores the
/// first density comes first, as a scan of all densities would have it.
inline void insertTop(const int* cand, int nc, const std::int32_t* score, int topn, std::int32_t* cw,
                      std::int32_t* sc) {
  int n = 0;
  for (int c = 0; c < nc; ++c) {
    const int d = cand[c];
    const std::int32_t s = score[d];
    if (n == topn && s <= sc[n - 1]) continue;
    int i = n < topn ? n++ : n - 1;
    while (i > 0 && sc[i - 1] < s) {
      sc[i] = sc[i - 1];
      cw[i] = cw[i - 1];
      --i;
    }
    sc[i] = s;
    cw[i] = d;
  }
}

/// One codebook-stream block on every frame: each density's log-likelihood (ptm_mgau.c
/// eval_cb: det minus the variance-weighted squared distances, dimension by dimension, in
/// float, in that order), truncated to int, and the top N of them, best first. Densities
/// come in groups of kLanes (padding densities never win: their det is -1e30).
/// `top` receives frames x topn (density, score) pairs with stride `topStride` per frame.
void evalBlock(const float* feat, int frames, int stride, int off, int len, int nDenPad,
               const float* mean, const float* var, const float* det, int topn,
               std::int32_t* topCw, std::int32_t* topScore, std::size_t topStride) {
  const int nv = nDenPad / kLanes;
  V8I si[kMaxDensities / kLanes];
  for (int t = 0; t < frames; ++t) {
    const float* z = feat + std::size_t(t) * std::size_t(stride) + off;
    // Truncated to int (INT_MIN below its range, as eval_cb), eight at a time.
    V8I mx = V8I{} + INT_MIN;
    for (int v0 = 0; v0 < nv; v0 += kGroups) {
      V8 acc[kGroups];
      std::memcpy(acc, det + v0 * kLanes, sizeof acc);
      for (int j = 0; j < len; ++j) {
        const V8 o = V8{} + z[j];
        const float* m = mean + std::size_t(j) * std::size_t(nDenPad) + std::size_t(v0) * kLanes;
        const float* w = var + std::size_t(j) * std::size_t(nDenPad) + std::size_t(v0) * kLanes;
#pragma GCC unroll 8
        for (int g = 0; g < kGroups; ++g) {
          V8 mv, wv;
          std::memcpy(&mv, m + g * kLanes, sizeof(V8));
          std::memcpy(&wv, w + g * kLanes, sizeof(V8));
          const V8 diff = o - mv;
          const V8 sq = diff * diff;
          acc[g] = acc[g] - sq * wv;
        }
      }
#pragma GCC unroll 8
      for (int g = 0; g < kGroups; ++g) {
        const V8I low = acc[g] < (V8{} + float(INT_MIN));
        const V8I x = low ? (V8I{} + INT_MIN) : __builtin_convertvector(acc[g], V8I);
        si[v0 + g] = x;
        mx = mx > x ? mx : x;
      }
    }
    // The N-th largest of the eight lanes' maxima bounds the N-th largest of all from below
    // (N densities reach it): only densities at or above it can be among the top N, and they
    // are inserted in density order, as a scan of all of them would (ties: the first).
    std::int32_t bound = INT_MIN;
    if (topn <= kLanes) {
      std::int32_t m[kLanes];
      std::memcpy(m, &mx, sizeof m);
      bound = nthLargest8(m, topn);
    }
    std::int32_t* cw = topCw + std::size_t(t) * topStride;
    std::int32_t* sc = topScore + std::size_t(t) * topStride;
    const V8I boundV = V8I{} + bound;
    std::int32_t all[kMaxDensities];
    int cand[kMaxDensities];
    int nc = 0;
    for (int v = 0; v < nv; ++v) {
      const V8I candidate = si[v] >= boundV;
      std::uint64_t any[4];
      std::memcpy(any, &candidate, sizeof any);
      if ((any[0] | any[1] | any[2] | any[3]) == 0) continue;
      std::memcpy(all + v * kLanes, &si[v], sizeof(V8I));
      for (int l = 0; l < kLanes; ++l) {  // without branches: the candidates are few, anywhere
        cand[nc] = v * kLanes + l;
        nc += all[v * kLanes + l] >= bound ? 1 : 0;
      }
    }
    insertTop(cand, nc, all, topn, cw, sc);
  }
}

#if defined(__GNUC__) && defined(__x86_64__)
#define SPEAKU2_SENONE_AVX2 1
/// Per 8-bit mask, the positions of its set bits, ascending (then zeros).
struct LaneLists {
  std::uint8_t at[256][kLanes] = {};
  constexpr LaneLists() {
    for (int m = 0; m < 256; ++m) {
      int n = 0;
      for (int l = 0; l < kLanes; ++l)
        if (m & (1 << l)) at[m][n++] = std::uint8_t(l);
    }
  }
};
constexpr LaneLists kLaneLists;

/// evalBlock with AVX2 intrinsics (the same single-precision operations in the same order,
/// so the same sums; no FMA), chosen at run time when the processor has AVX2: the candidates
/// for the top N come from one compare and one movemask per group instead of lane by lane.
__attribute__((target("avx2"))) void evalBlockAvx2(const float* feat, int frames, int stride, int off, int len,
                                                   int nDenPad, const float* mean, const float* var,
                                                   const float* det, int topn, std::int32_t* topCw,
                                                   std::int32_t* topScore, std::size_t topStride) {
  const int nv = nDenPad / kLanes;
  alignas(32) std::int32_t si[kMaxDensities];
  for (int t = 0; t < frames; ++t) {
    const float* z = feat + std::size_t(t) * std::size_t(stride) + off;
    __m256i mx = _mm256_set1_epi32(INT_MIN);
    for (int v0 = 0; v0 < nv; v0 += kGroups) {
      __m256 acc[kGroups];
#pragma GCC unroll 8
      for (int g = 0; g < kGroups; ++g) acc[g] = _mm256_loadu_ps(det + (v0 + g) * kLanes);
      for (int j = 0; j < len; ++j) {
        const __m256 o = _mm256_set1_ps(z[j]);
        const float* m = mean + std::size_t(j) * std::size_t(nDenPad) + std::size_t(v0) * kLanes;
        const float* w = var + std::size_t(j) * std::size_t(nDenPad) + std::size_t(v0) * kLanes;
#pragma GCC unroll 8
        for (int g = 0; g < kGroups; ++g) {
          const __m256 diff = _mm256_sub_ps(o, _mm256_loadu_ps(m + g * kLanes));
          const __m256 sq = _mm256_mul_ps(diff, diff);
          acc[g] = _mm256_sub_ps(acc[g], _mm256_mul_ps(sq, _mm256_loadu_ps(w + g * kLanes)));
        }
      }
      // vcvttps2dq gives INT_MIN below int's range, as eval_cb's clipping (and the generic
      // kernel's) does.
#pragma GCC unroll 8
      for (int g = 0; g < kGroups; ++g) {
        const __m256i x = _mm256_cvttps_epi32(acc[g]);
        _mm256_store_si256(reinterpret_cast<__m256i*>(si + (v0 + g) * kLanes), x);
        mx = _mm256_max_epi32(mx, x);
      }
    }
    std::int32_t bound = INT_MIN;
    if (topn <= kLanes) {
      alignas(32) std::int32_t m[kLanes];
      _mm256_store_si256(reinterpret_cast<__m256i*>(m), mx);
      bound = nthLargest8(m, topn);
    }
    std::int32_t* cw = topCw + std::size_t(t) * topStride;
    std::int32_t* sc = topScore + std::size_t(t) * topStride;
    const __m256i boundV = _mm256_set1_epi32(bound);
    // The candidates listed without branches (they are few, and anywhere): per group the
    // lanes not below the bound, as a mask, their indices from a table, all eight stored,
    // the count advanced by the mask's bits.
    alignas(32) int cand[kMaxDensities + kLanes];
    int nc = 0;
    for (int v = 0; v < nv; ++v) {
      const __m256i x = _mm256_load_si256(reinterpret_cast<const __m256i*>(si + v * kLanes));
      const unsigned mask = ~unsigned(_mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpgt_epi32(boundV, x)))) & 0xffu;
      const __m256i lanes = _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(kLaneLists.at[mask])));
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(cand + nc), _mm256_add_epi32(lanes, _mm256_set1_epi32(v * kLanes)));
      nc += __builtin_popcount(mask);
    }
    insertTop(cand, nc, si, topn, cw, sc);
  }
}
#endif

EvalKernel kernelFor(SenoneScorer::Kernel how) {
#ifdef SPEAKU2_SENONE_AVX2
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx2 && how == SenoneScorer::Kernel::Fastest) return &evalBlockAvx2;
#endif
  (void)how;
  return &evalBlock;
}

}  // namespace

SenoneScorer::SenoneScorer(const std::filesystem::path& modelDir, const std::vector<int>& senoneCodebook,
                           double logBase, int topn)
    : topn_(topn), sen2cb_(senoneCodebook), logBase_(logBase) {
  if (topn < 1 || topn > kMaxTopN) throw InvalidArgument("acoustic: senone scorer top-N must be 1-16");
  const GaussParams means = readGauss(modelDir / "means");
  const GaussParams vars = readGauss(modelDir / "variances");
  if (means.nCb != vars.nCb || means.nFeat != vars.nFeat || means.nDen != vars.nDen || means.featLen != vars.featLen) {
    throw InputError("acoustic: model files " + (modelDir / "means").string() + " and variances differ in "
                     "size; reinstall pocketsphinx-en-us or use --aligner energy");
  }
  nCb_ = means.nCb;
  nFeat_ = means.nFeat;
  nDen_ = means.nDen;
  nDenPad_ = (nDen_ + kGroups * kLanes - 1) / (kGroups * kLanes) * (kGroups * kLanes);
  if (nDen_ < topn_) {
    throw InputError("acoustic: model file " + (modelDir / "means").string() + " has fewer densities per codebook (" +
                     std::to_string(nDen_) + ") than the top-N scored (" + std::to_string(topn_) + ")");
  }
  featLen_ = means.featLen;
  for (int f = 0; f < nFeat_; ++f) {
    featOff_.push_back(dims_);
    dims_ += featLen_[std::size_t(f)];
  }
  for (int cb : sen2cb_) {
    if (cb < 0 || cb >= nCb_) {
      throw InputError("acoustic: model file " + (modelDir / "means").string() + " has " + std::to_string(nCb_) +
                       " codebooks, fewer than the model definition's phones (not a PTM model?)");
    }
  }
  // ms_gauden.c gauden_dist_precompute, with the decoder's log base (shift 0).
  logmath_t* lmath = logmath_init(logBase, 0, FALSE);
  logmath_t* l8 = logmath_init(logBase, kSenscrShift, TRUE);
  if (lmath == nullptr || l8 == nullptr) {
    if (lmath) logmath_free(lmath);
    if (l8) logmath_free(l8);
    throw Error("acoustic: cannot set up log tables for base " + std::to_string(logBase));
  }
  mean_.assign(std::size_t(nCb_) * std::size_t(dims_) * std::size_t(nDenPad_), 0.0f);
  var_.assign(mean_.size(), 0.0f);
  det_.assign(std::size_t(nCb_) * std::size_t(nFeat_) * std::size_t(nDenPad_), -1e30f);
  std::size_t src = 0, dst = 0;
  for (int cb = 0; cb < nCb_; ++cb) {
    for (int f = 0; f < nFeat_; ++f) {
      const int len = featLen_[std::size_t(f)];
      blockOff_.push_back(dst);
      for (int d = 0; d < nDen_; ++d) {
        float& det = det_[(std::size_t(cb) * std::size_t(nFeat_) + std::size_t(f)) * std::size_t(nDenPad_) + std::size_t(d)];
        det = 0.0f;
        for (int i = 0; i < len; ++i, ++src) {
          float v = vars.value[src];
          if (v < kVarFloor) v = kVarFloor;
          det += float(logmath_log(lmath, 1.0 / std::sqrt(double(v) * 2.0 * M_PI)));
          const std::size_t at = dst + std::size_t(i) * std::size_t(nDenPad_) + std::size_t(d);
          mean_[at] = means.value[src];
          var_[at] = float(logmath_ln_to_log(lmath, 1.0 / (double(v) * 2.0)));
        }
      }
      dst += std::size_t(len) * std::size_t(nDenPad_);
    }
  }
  uint32 size = 0, width = 0, shift = 0;
  logmath_get_table_shape(l8, &size, &width, &shift);
  addTable_.assign(256, 0);
  for (int d = 0; d < 256; ++d) addTable_[std::size_t(d)] = std::uint8_t(logmath_add(l8, 0, -d));
  logmath_free(lmath);
  logmath_free(l8);
  if (width != 1) throw Error("acoustic: log base " + std::to_string(logBase) + " has no 8-bit add table");

  // sendump (ptm_mgau.c read_sendump): title, header and strings (int32 length, then bytes),
  // a zero length, the rows and columns when there is no cluster codebook, then per stream
  // and density one byte per senone: the negated quantised log mixture weight.
  const auto file = modelDir / "sendump";
  const std::string data = readModelFile(file);
  Reader r(data, file);
  int nClust = 0, nBits = 8, feat = nFeat_, den = nDen_, sen = senones();
  for (int k = 0;; ++k) {
    const int n = r.get<std::int32_t>();
    if (n == 0) break;
    if (n < 0 || n > 999 || k > 1000) r.fail("has a bad header (or the other byte order, not supported)");
    const std::string line(r.take(std::size_t(n)), std::size_t(n));
    if (k < 2 && line.back() != '\0') r.fail("has a bad header string");  // title and header only, as read_sendump
    auto value = [&](const char* key) { return std::atoi(line.c_str() + std::strlen(key)); };
    if (line.rfind("feature_count ", 0) == 0) feat = value("feature_count ");
    if (line.rfind("mixture_count ", 0) == 0) den = value("mixture_count ");
    if (line.rfind("model_count ", 0) == 0) sen = value("model_count ");
    if (line.rfind("cluster_count ", 0) == 0) nClust = value("cluster_count ");
    if (line.rfind("cluster_bits ", 0) == 0) nBits = value("cluster_bits ");
  }
  int rows = den, cols = sen;
  if (nClust == 0) {
    rows = r.get<std::int32_t>();
    cols = r.get<std::int32_t>();
  }
  if (nClust != 0 || nBits != 8) r.fail("holds clustered (4-bit) weights, which this aligner does not read");
  if (feat != nFeat_ || rows != nDen_ || cols != senones()) {
    r.fail("does not match the model's codebooks (" + std::to_string(nFeat_) + " streams, " +
           std::to_string(nDen_) + " densities, " + std::to_string(senones()) + " senones)");
  }
  mixw_.resize(std::size_t(cols) * std::size_t(nFeat_) * std::size_t(nDen_));
  for (int f = 0; f < nFeat_; ++f) {
    for (int d = 0; d < nDen_; ++d) {
      const auto* row = reinterpret_cast<const std::uint8_t*>(r.take(std::size_t(cols)));
      for (int s = 0; s < cols; ++s) {
        mixw_[(std::size_t(s) * std::size_t(nFeat_) + std::size_t(f)) * std::size_t(nDen_) + std::size_t(d)] = row[s];
      }
    }
  }
}

SenoneScorer::~SenoneScorer() = default;

/// Frames of one codebook scored together in a lazy table (its means and variances stay in
/// the cache over them). On the 2-minute take of 20 speakers 16 and 8 cost the same, 32 about
/// 2% more CPU (more frames scored that no decode asks for).
constexpr int kLazyFrames = 16;

struct SenoneTable::Lazy {
  PsFeatures features;
  EvalKernel kernel = nullptr;
  std::vector<std::uint8_t> topCw;   ///< as SenoneTable::topCw, filled block by block
  std::vector<std::int16_t> topRaw;  ///< as SenoneTable::topRaw
  std::unique_ptr<std::atomic<bool>[]> done;  ///< per codebook x block of frames
  std::mutex scoring;
};

SenoneTable SenoneScorer::score(const PsFeatures& features, const std::vector<int>& ids, Kernel how) const {
  if (features.frames > 0 && features.dims != dims_) {
    throw InvalidArgument("acoustic: features of " + std::to_string(features.dims) + " values a frame, the model wants " +
                          std::to_string(dims_));
  }
  SenoneTable out;
  out.senones = senones();
  out.frames = features.frames;
  out.logBase = logBase_;
  out.ids = ids;
  out.column.assign(std::size_t(out.senones), -1);
  for (std::size_t c = 0; c < ids.size(); ++c) out.column[std::size_t(ids[c])] = int(c);
  const int T = features.frames;
  const std::size_t nIds = ids.size();
  out.score.assign(std::size_t(T) * nIds, 0);
  if (T == 0) return out;
  // Top N of every codebook and stream on every frame, one codebook block at a time over all
  // frames (its 13 KB of means and variances stay in the cache); stored per block, frame by
  // frame, so that the mixing below reads a senone's codebook in order.
  const std::size_t nBlocks = std::size_t(nCb_) * std::size_t(nFeat_);
  const EvalKernel kernel = kernelFor(how);
  if (ids.empty()) {
    out.lazy = std::make_shared<SenoneTable::Lazy>();
    auto& lz = *out.lazy;
    lz.features = features;
    lz.kernel = kernel;
    lz.topCw.resize(nBlocks * std::size_t(T) * std::size_t(topn_));
    lz.topRaw.resize(lz.topCw.size());
    const std::size_t cells = std::size_t(nCb_) * std::size_t((T + kLazyFrames - 1) / kLazyFrames);
    lz.done = std::make_unique<std::atomic<bool>[]>(cells);
    for (std::size_t i = 0; i < cells; ++i) lz.done[i].store(false, std::memory_order_relaxed);
    out.bestRaw.assign(std::size_t(T), INT_MAX);
    return out;
  }
  const std::size_t perBlock = std::size_t(T) * std::size_t(topn_);
  std::vector<std::int32_t> topCw(nBlocks * perBlock), topScore(nBlocks * perBlock);
  for (std::size_t b = 0; b < nBlocks; ++b) {
    const std::size_t f = b % std::size_t(nFeat_);
    kernel(features.value.data(), T, features.dims, featOff_[f], featLen_[f], nDenPad_, mean_.data() + blockOff_[b],
              var_.data() + blockOff_[b], det_.data() + b * std::size_t(nDenPad_), topn_, topCw.data() + b * perBlock,
              topScore.data() + b * perBlock, std::size_t(topn_));
  }
  // The densities' scores as ptm_mgau_codebook_norm starts from them, for senones scored
  // later with other codebooks active (activeBest).
  out.topCw.resize(topCw.size());
  out.topRaw.resize(topScore.size());
  for (std::size_t i = 0; i < topCw.size(); ++i) {
    out.topCw[i] = std::uint8_t(topCw[i]);
    out.topRaw[i] = std::int16_t(std::clamp(topScore[i] >> kSenscrShift, -32768, 32767));
  }
  // ptm_mgau_codebook_norm, every codebook active: per frame and stream, relative to the
  // best codebook's best density, negated, clipped (in place).
  std::vector<int> norm(std::size_t(nFeat_) * std::size_t(T), kWorstScore);
  for (std::size_t b = 0; b < nBlocks; ++b) {
    int* nf = norm.data() + (b % std::size_t(nFeat_)) * std::size_t(T);
    const std::int32_t* sc = topScore.data() + b * perBlock;
    for (int t = 0; t < T; ++t) nf[t] = std::max(nf[t], sc[std::size_t(t) * std::size_t(topn_)] >> kSenscrShift);
  }
  for (std::size_t b = 0; b < nBlocks; ++b) {
    const int* nf = norm.data() + (b % std::size_t(nFeat_)) * std::size_t(T);
    std::int32_t* sc = topScore.data() + b * perBlock;
    for (int t = 0; t < T; ++t)
      for (int k = 0; k < topn_; ++k) {
        std::int32_t& v = sc[std::size_t(t) * std::size_t(topn_) + std::size_t(k)];
        v = std::min(kMaxNegAscr, nf[t] - (v >> kSenscrShift));
      }
  }
  // ptm_mgau_senone_eval: per stream the log-sum of weight + density over the top N, summed
  // over streams; senone by senone over all frames (its weights stay in the cache).
  std::vector<int> ascr(nIds * std::size_t(T), 0);
  for (std::size_t i = 0; i < nIds; ++i) {
    const int s = ids[i];
    const std::size_t cb = std::size_t(sen2cb_[std::size_t(s)]);
    int* a = ascr.data() + i * std::size_t(T);
    for (int f = 0; f < nFeat_; ++f) {
      const std::size_t b = cb * std::size_t(nFeat_) + std::size_t(f);
      const std::int32_t* cw = topCw.data() + b * perBlock;
      const std::int32_t* sc = topScore.data() + b * perBlock;
      const std::uint8_t* w = mixw_.data() + (std::size_t(s) * std::size_t(nFeat_) + std::size_t(f)) * std::size_t(nDen_);
      for (int t = 0; t < T; ++t) {
        const std::size_t at = std::size_t(t) * std::size_t(topn_);
        int fden = int(w[cw[at]]) + sc[at];
        for (int k = 1; k < topn_; ++k) {
          fden = fastAdd(addTable_.data(), fden, int(w[cw[at + std::size_t(k)]]) + sc[at + std::size_t(k)]);
        }
        a[t] += fden;
      }
    }
  }
  // Relative to each frame's best, into frames x senones (in blocks of frames, for the cache).
  std::vector<int>& best = out.bestRaw;
  best.assign(std::size_t(T), INT_MAX);
  for (std::size_t i = 0; i < nIds; ++i) {
    const int* a = ascr.data() + i * std::size_t(T);
    for (int t = 0; t < T; ++t) best[std::size_t(t)] = std::min(best[std::size_t(t)], a[t]);
  }

  constexpr int kFrameBlock = 32;
  for (int t0 = 0; t0 < T; t0 += kFrameBlock) {
    const int t1 = std::min(T, t0 + kFrameBlock);
    for (std::size_t i = 0; i < nIds; ++i) {
      const int* a = ascr.data() + i * std::size_t(T);
      for (int t = t0; t < t1; ++t) {
        out.score[std::size_t(t) * nIds + i] = std::int16_t(std::min(a[t] - best[std::size_t(t)], int(kDummy) - 1));
      }
    }
  }
  return out;
}

std::string SenoneTable::senoneLog() const {
  char logbase[64];
  std::snprintf(logbase, sizeof logbase, "%f", logBase);
  std::string out = "s3\nversion 0.1\nn_sen " + std::to_string(senones) + "\nlogbase " + logbase + "\nendhdr\n";
  out.append(reinterpret_cast<const char*>(&kS3Magic), 4);
  // Every frame with all senones (acmod_write_scores' dense form), those outside `ids`
  // unscored: the reader then takes each frame in one fread instead of one per senone.
  const std::int16_t n = std::int16_t(senones);
  const std::size_t head = out.size();
  const std::size_t perFrame = 2 + 2 * std::size_t(senones);
  out.resize(head + perFrame * std::size_t(frames));
  std::vector<std::int16_t> buf(std::size_t(senones), kDummy);
  for (int t = 0; t < frames; ++t) {
    const std::int16_t* row = score.data() + std::size_t(t) * ids.size();
    for (std::size_t i = 0; i < ids.size(); ++i) buf[std::size_t(ids[i])] = row[i];
    char* dst = out.data() + head + perFrame * std::size_t(t);
    std::memcpy(dst, &n, 2);
    std::memcpy(dst + 2, buf.data(), 2 * buf.size());
  }
  return out;
}

PsScores SenoneTable::dense(double silprob) const {
  PsScores s;
  s.unitLn = std::log(logBase) * double(1 << kSenscrShift);
  s.silprob = silprob;
  s.senones = senones;
  s.frames = frames;
  s.score.assign(std::size_t(frames) * std::size_t(senones), PsScores::kUnscored);
  for (int t = 0; t < frames; ++t) {
    const std::int16_t* row = score.data() + std::size_t(t) * ids.size();
    std::int16_t* dst = s.score.data() + std::size_t(t) * std::size_t(senones);
    for (std::size_t i = 0; i < ids.size(); ++i) dst[ids[i]] = row[i];
  }
  return s;
}

void SenoneScorer::frameScores(const SenoneTable& table, int t, const std::uint16_t* ids, std::size_t n,
                               std::int16_t* out, int topn) const {
  const int mix = topn <= 0 ? topn_ : std::min(topn, topn_);
  // ptm_mgau_frame_eval with `ids` active: their codebooks active (ptm_mgau_calc_cb_active),
  // per stream the norm over those codebooks' best densities (ptm_mgau_codebook_norm), each
  // senone mixed over its codebook's top N (ptm_mgau_senone_eval), relative to the best.
  const std::size_t T = std::size_t(table.frames);
  const std::size_t cells = std::size_t(nCb_) * std::size_t(nFeat_) * T * std::size_t(topn_);
  const std::uint8_t* topCw = table.lazy ? table.lazy->topCw.data() : table.topCw.data();
  const std::int16_t* topRaw = table.lazy ? table.lazy->topRaw.data() : table.topRaw.data();
  if (t < 0 || t >= table.frames || (table.lazy ? table.lazy->topCw.size() : table.topCw.size()) != cells) {
    throw InvalidArgument("acoustic: internal error: frame " + std::to_string(t) + " is not in the senone table");
  }
  std::array<char, 256> cbActive{};  // nCb_ <= 256 (readGauss)
  for (std::size_t i = 0; i < n; ++i)
    if (ids[i] < sen2cb_.size()) cbActive[std::size_t(sen2cb_[ids[i]])] = 1;
  if (table.lazy) {
    for (int cb = 0; cb < nCb_; ++cb)
      if (cbActive[std::size_t(cb)]) scoreLazily(table, cb, t);
  }
  auto at = [&](std::size_t cb, int f) {
    return ((cb * std::size_t(nFeat_) + std::size_t(f)) * T + std::size_t(t)) * std::size_t(topn_);
  };
  int norm[8];
  for (int f = 0; f < nFeat_; ++f) {
    int nf = INT_MIN;
    for (std::size_t cb = 0; cb < std::size_t(nCb_); ++cb)
      if (cbActive[cb]) nf = std::max(nf, int(topRaw[at(cb, f)]));
    norm[f] = nf;
  }
  int best = INT_MAX;
  std::vector<int> a(n, INT_MAX);
  for (std::size_t i = 0; i < n; ++i) {
    if (ids[i] >= sen2cb_.size()) continue;
    const std::size_t cb = std::size_t(sen2cb_[ids[i]]);
    int sum = 0;
    for (int f = 0; f < nFeat_; ++f) {
      const std::size_t j = at(cb, f);
      const std::uint8_t* w = mixw_.data() + (std::size_t(ids[i]) * std::size_t(nFeat_) + std::size_t(f)) * std::size_t(nDen_);
      auto dens = [&](int k) {
        return int(w[topCw[j + std::size_t(k)]]) + std::min(kMaxNegAscr, norm[f] - int(topRaw[j + std::size_t(k)]));
      };
      int fden = dens(0);
      for (int k = 1; k < mix; ++k) fden = fastAdd(addTable_.data(), fden, dens(k));
      sum += fden;
    }
    a[i] = sum;
    best = std::min(best, sum);
  }
  for (std::size_t i = 0; i < n; ++i) out[i] = a[i] == INT_MAX ? kDummy : std::int16_t(std::min(a[i] - best, int(kDummy) - 1));
}

void SenoneScorer::scoreLazily(const SenoneTable& table, int cb, int t) const {
  auto& lz = *table.lazy;
  const int block = t / kLazyFrames;
  std::atomic<bool>& done = lz.done[std::size_t(cb) * std::size_t((table.frames + kLazyFrames - 1) / kLazyFrames) +
                                    std::size_t(block)];
  if (done.load(std::memory_order_acquire)) return;
  const std::lock_guard<std::mutex> lock(lz.scoring);
  if (done.load(std::memory_order_relaxed)) return;
  // Scored as score() scores every frame (the same kernel on the same features: the same top
  // N), on this block's frames only.
  const int t0 = block * kLazyFrames, t1 = std::min(table.frames, t0 + kLazyFrames);
  const std::size_t T = std::size_t(table.frames), n = std::size_t(t1 - t0) * std::size_t(topn_);
  std::int32_t cw[kLazyFrames * kMaxTopN], sc[kLazyFrames * kMaxTopN];
  for (int f = 0; f < nFeat_; ++f) {
    const std::size_t b = std::size_t(cb) * std::size_t(nFeat_) + std::size_t(f);
    lz.kernel(lz.features.frame(t0), t1 - t0, lz.features.dims, featOff_[std::size_t(f)], featLen_[std::size_t(f)],
              nDenPad_, mean_.data() + blockOff_[b], var_.data() + blockOff_[b], det_.data() + b * std::size_t(nDenPad_),
              topn_, cw, sc, std::size_t(topn_));
    const std::size_t at = (b * T + std::size_t(t0)) * std::size_t(topn_);
    for (std::size_t i = 0; i < n; ++i) {
      lz.topCw[at + i] = std::uint8_t(cw[i]);
      lz.topRaw[at + i] = std::int16_t(std::clamp(sc[i] >> kSenscrShift, -32768, 32767));
    }
  }
  done.store(true, std::memory_order_release);
}

}  // namespace speaku2::align::detail
