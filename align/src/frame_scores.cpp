#include "frame_scores.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <new>
#include <string>

#include "speaku2/core/error.hpp"

#include "speaku2/audio/signal.hpp"

#if defined(__linux__)
#include <sys/mman.h>
#endif

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__GNUC__) && defined(__x86_64__)
#include <immintrin.h>
#endif

namespace speaku2::align::detail {
namespace {

/// Per-class feature model: mean and SD of
///   [energy - speech level (dB), voicing (0..1), high band share (dB), low band share (dB)].
/// Starting values from phonetics (vowels loud and voiced, fricatives high-band, stops and
/// pauses quiet); see docs/accuracy.md for how they were checked against the dev labels.
struct ClassModel {
  std::array<float, 4> mean;
  std::array<float, 4> sd;
};
constexpr std::array<ClassModel, kBroadClassCount> kClassModels{{
    /* Silence         */ {{-40.f, 0.30f, -12.f, -8.f}, {8.f, 0.30f, 14.f, 14.f}},
    /* Vowel           */ {{-4.f, 0.85f, -25.f, -2.f}, {6.f, 0.15f, 9.f, 3.f}},
    /* Approximant     */ {{-9.f, 0.80f, -28.f, -2.f}, {6.f, 0.15f, 9.f, 3.f}},
    /* Nasal           */ {{-13.f, 0.80f, -30.f, -1.5f}, {6.f, 0.15f, 9.f, 3.f}},
    /* VoicedFricative */ {{-16.f, 0.55f, -10.f, -6.f}, {7.f, 0.25f, 9.f, 6.f}},
    /* StrongFricative */ {{-18.f, 0.25f, -2.f, -20.f}, {7.f, 0.20f, 4.f, 8.f}},
    /* WeakFricative   */ {{-26.f, 0.30f, -8.f, -10.f}, {8.f, 0.25f, 9.f, 9.f}},
    /* Stop            */ {{-24.f, 0.35f, -8.f, -10.f}, {10.f, 0.30f, 10.f, 10.f}},
}};
/// Dynamic range (speech level - noise floor) the class means assume, dB: a clean read-speech
/// recording (LJ Speech: about 50-60 dB).
constexpr float kNominalRangeDb = 50.0f;
/// At most this stretch: on a 15 dB range a full stretch (x3.3) turns noise flicker into
/// phone-sized contrasts; x2 measured best on the mfa_ set (x1: long-file collapse, x3-4: worse).
constexpr float kMaxStretch = 2.0f;
/// Log-likelihood cost per frame of a speech class outside a speech island or of silence inside
/// one (natural log units; tuned on the dev set, see docs/energy-aligner.md).
constexpr double kIslandPenalty = 1.0;
/// The same for a speech class outside the islands (dev sweep: 0.25/0.5/1 -> mfa_ 202/200/207).
constexpr double kOutsideIslandPenalty = 0.5;
/// Per-frame cost (negative log-likelihood) of an unscripted sound in a pause. A frame that
/// fits its phone class scores about -3 to -6; a loud cough frame under the silence model
/// about -10 to -30.
constexpr double kGarbageFrameCost = 12.0;
/// Weight of the frame scores against the duration prior (per frame, unitless).
constexpr double kEmissionWeight = 1.0;
/// Weight of the log-normal duration prior of each phone.
constexpr double kDurationWeight = 6.0;
/// Bounds of the log-domain SD of a phone's duration (sd/mean), keeping priors neither rigid
/// nor flat.
constexpr double kMinLogSd = 0.3;
constexpr double kMaxLogSd = 0.8;
/// Cost of inserting a pause between words (log domain) and the lower cost after punctuation.
constexpr double kPausePenalty = 8.0;
constexpr double kPunctuationPausePenalty = 2.0;
/// Longest phone considered, frames (0.6 s at 10 ms; drawn-out vowels in slow speech).
constexpr int kMaxPhoneFrames = 60;
constexpr float kNegInf = -std::numeric_limits<float>::infinity();

}  // namespace

FrameScores::FrameScores(const audio::Features& f, const std::vector<SpeechIsland>& islands) {
  frames_ = int(f.size());
  // Speech level: a high percentile of the energies inside islands.
  // Which frames' centres fall inside an island: one sweep (islands are in time order and do
  // not overlap), linear in frames + islands on an hour-long recording.
  std::vector<char> inIsland(f.size(), 0);
  {
    std::size_t k = 0;
    for (std::size_t t = 0; t < f.size(); ++t) {
      const double c = f.timeSec(t);
      while (k < islands.size() && islands[k].endSec <= c) ++k;
      if (k < islands.size() && c >= islands[k].startSec) inIsland[t] = 1;
    }
  }
  std::vector<float> inside;
  for (std::size_t t = 0; t < f.size(); ++t) {
    if (inIsland[t]) inside.push_back(f.energyDb[t]);
  }
  float level = -20.0f;
  if (!inside.empty()) {
    const auto k = std::size_t(0.95 * double(inside.size() - 1));
    std::nth_element(inside.begin(), inside.begin() + std::ptrdiff_t(k), inside.end());
    level = inside[k];
  }
  // Energies are relative to the speech level and, on a recording with less dynamic range than
  // kNominalRangeDb (a noisy floor), stretched so that its floor sits where a clean recording's
  // would: the class means above then hold for both.
  const float floorDb = estimateNoiseFloorDb(f);
  const float rangeDb = std::max(1.0f, level - floorDb);
  const float stretch = std::min(kMaxStretch, rangeDb < kNominalRangeDb ? kNominalRangeDb / rangeDb : 1.0f);
  ll_.assign(std::size_t(kBroadClassCount) * f.size(), 0.0f);
  pause_.assign(f.size(), 0.0f);
  cum_.assign(std::size_t(kBroadClassCount) * (f.size() + 1), 0.0);
  for (int c = 0; c < kBroadClassCount; ++c) {
    const ClassModel& m = kClassModels[std::size_t(c)];
    double acc = 0.0;
    const std::size_t base = std::size_t(c) * (f.size() + 1);
    for (std::size_t t = 0; t < f.size(); ++t) {
      const float x[4] = {std::max((f.energyDb[t] - level) * stretch, -60.0f), f.voicing[t],
                          f.highBandDb[t] - f.energyDb[t], f.lowBandDb[t] - f.energyDb[t]};
      double s = 0.0;
      for (int i = 0; i < 4; ++i) {
        const double z = (x[i] - m.mean[std::size_t(i)]) / m.sd[std::size_t(i)];
        s += -0.5 * z * z - std::log(double(m.sd[std::size_t(i)]));
      }
      // The segmenter's decision as a prior: silence inside islands and speech classes outside
      // them cost per frame, so pauses fall into the islands' gaps. Outside costs less: quiet
      // speech the segmenter missed is more common than an island that is not speech.
      const bool silenceClass = c == int(BroadClass::Silence);
      if (silenceClass && inIsland[t]) s -= kIslandPenalty;
      if (!silenceClass && !inIsland[t]) s -= kOutsideIslandPenalty;
      ll_[std::size_t(c) * f.size() + t] = float(s);
      if (silenceClass) {
        // A pause between words may also hold sounds that are not in the script (a cough, a
        // breath, a laugh): the garbage score bounds how badly a loud frame can fit it.
        pause_[t] = std::max(float(s), float(-kGarbageFrameCost - (inIsland[t] ? kIslandPenalty : 0.0)));
      }
      acc += s;
      cum_[base + t + 1] = acc;
    }
  }
}

double FrameScores::posterior(int cls, int t) const {
  double mx = -1e30;
  for (int c = 0; c < kBroadClassCount; ++c) mx = std::max(mx, double(at(c, t)));
  double z = 0.0;
  for (int c = 0; c < kBroadClassCount; ++c) z += std::exp(double(at(c, t)) - mx);
  return std::exp(double(at(cls, t)) - mx) / z;
}

namespace {
/// Confidence of unit `u` on frames [from, to): mean class posterior (weight 0.6) and duration
/// plausibility, 1 at the expected duration and exp(-z²/2) away from it (weight 0.4).
double segmentConfidence(const FrameScores& sc, const DpUnit& u, int from, int to, double hopSec) {
  const int d = to - from;
  double post = 0.0;
  for (int k = from; k < to; ++k) post += sc.posterior(u.cls, k);
  const double logSd = std::clamp(u.sdSec / u.meanSec, kMinLogSd, kMaxLogSd);
  const double z = (std::log(d * hopSec) - std::log(u.meanSec)) / logSd;
  return std::clamp(0.6 * post / std::max(1, d) + 0.4 * std::exp(-0.5 * z * z), 0.0, 1.0);
}
}  // namespace

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Per unit, what every pass of the programme needs: its longest duration in frames, the
/// weighted log duration prior per duration (as float, as the programme adds it), the prior's
/// largest value, and the cost of a pause after it (used when it is word-final).
struct UnitTable {
  int maxFrames = 0;
  std::array<float, kMaxPhoneFrames + 1> durLp{};
  double durUb = 0.0;
  double pausePen = 0.0;
};

std::vector<UnitTable> unitTables(const std::vector<DpUnit>& units, double hopSec) {
  std::vector<UnitTable> tab(units.size());
  for (std::size_t j = 0; j < units.size(); ++j) {
    const DpUnit& u = units[j];
    UnitTable& r = tab[j];
    const double logSd = std::clamp(u.sdSec / u.meanSec, kMinLogSd, kMaxLogSd);
    r.maxFrames = std::clamp(int(std::ceil(u.meanSec * std::exp(2.5 * logSd) / hopSec)), 3, kMaxPhoneFrames);
    r.durUb = -kInf;
    for (int d = 1; d <= r.maxFrames; ++d) {
      const double z = (std::log(d * hopSec) - std::log(u.meanSec)) / logSd;
      r.durLp[std::size_t(d)] = float(-0.5 * kDurationWeight * z * z);
      r.durUb = std::max(r.durUb, double(r.durLp[std::size_t(d)]));
    }
    const bool last = j + 1 == units.size();
    r.pausePen = last ? 0.0 : (units[j + 1].pauseBefore ? kPunctuationPausePenalty : kPausePenalty);
  }
  return tab;
}

/// out[s] = max of x[s + 1 .. min(s + w, n)] for s in [0, n], -inf for s = n (x has n + 1
/// entries). Maxima by doubling: m[i] = max x[i + 1 .. i + 2^k] for the largest 2^k <= w, then
/// each full window is two overlapping ones, out[s] = max(m[s], m[s + w - 2^k]). Every pass is
/// elementwise over contiguous arrays, so it runs in vector registers; a max has no rounding,
/// so the values are those of any other order. `a` and `b` are scratch of n + 1 entries.
#if defined(__GNUC__) && defined(__x86_64__)
__attribute__((target_clones("avx2", "default")))
#endif
void windowMaxAhead(const double* x, int n, int w, double* out, double* a, double* b) {
  out[std::size_t(n)] = -kInf;
  if (n <= 0) return;
  w = std::max(1, std::min(w, n));
  // The last windows run to the end of x: out[s] for s >= split is the suffix maximum.
  const int split = n - w + 1;
  {
    double m = -kInf;
    for (int s = n; s-- > split;) out[std::size_t(s)] = m = std::max(m, x[std::size_t(s) + 1]);
  }
  // m over spans of 1, 2, 4, ... up to the largest span <= w: a[i] covers x[i + 1 .. i + span].
  const double* src = x + 1;
  int span = 1;
  double* cur = a;
  double* other = b;
  for (int i = 0; i < n; ++i) cur[i] = src[i];
  while (span * 2 <= w) {
    const int m = n - span;  // a[i + span] exists for i < m; beyond, a window runs to the end
    for (int i = 0; i < m; ++i) other[i] = std::max(cur[i], cur[i + span]);
    for (int i = m; i < n; ++i) other[i] = cur[i];
    std::swap(cur, other);
    span *= 2;
  }
  const int shift = w - span;
  for (int s = 0; s < split; ++s) out[std::size_t(s)] = std::max(cur[s], cur[s + shift]);
}

struct FreeFloats {
  void operator()(float* p) const { std::free(p); }
};
struct FreeRoom {
  void operator()(void* p) const { std::free(p); }
};
using HugePageFloats = std::unique_ptr<float, FreeFloats>;

constexpr std::size_t kHugePage = std::size_t(2) << 20;

/// Uninitialised room for `bytes` (rounded up to whole 2 MB blocks) on transparent huge pages
/// where the system offers them (MADV_HUGEPAGE on a 2 MB-aligned block). Not mapped: each block
/// is mapped when first written.
void* hugePageRoom(std::size_t& bytes) {
  bytes = std::max<std::size_t>(1, (bytes + kHugePage - 1) / kHugePage) * kHugePage;
  void* p = std::aligned_alloc(kHugePage, bytes);
  if (!p) throw std::bad_alloc();
#if defined(MADV_HUGEPAGE)
  (void)::madvise(p, bytes, MADV_HUGEPAGE);
#endif
  return p;
}

/// The programme's back pointers, one byte per cell appended row by row: a byte vector whose
/// room is reserved once on huge pages (hugePageRoom), so that the passes neither copy it nor
/// take a 4 KB page fault per 4096 cells (on a virtual machine each costs about 20 us: a third
/// of the passes' time on bench/speed.sh's 20-speaker take).
class BackPointers {
 public:
  explicit BackPointers(std::size_t capacity) { grow(std::max<std::size_t>(capacity, 1)); }
  void clear() { size_ = 0; }
  std::size_t size() const { return size_; }
  void push_back(std::uint8_t v) {
    if (size_ == capacity_) grow(2 * capacity_);
    data_.get()[size_++] = v;
  }
  std::uint8_t& operator[](std::size_t i) { return data_.get()[i]; }
  std::uint8_t operator[](std::size_t i) const { return data_.get()[i]; }

 private:
  struct Free {
    void operator()(std::uint8_t* p) const { std::free(p); }
  };
  void grow(std::size_t want) {
    std::unique_ptr<std::uint8_t, Free> bigger(static_cast<std::uint8_t*>(hugePageRoom(want)));
    if (size_ > 0) std::memcpy(bigger.get(), data_.get(), size_);
    data_ = std::move(bigger);
    capacity_ = want;
  }
  std::unique_ptr<std::uint8_t, Free> data_;
  std::size_t size_ = 0, capacity_ = 0;
};

/// An uninitialised array of n floats on transparent huge pages where the system offers them
/// (MADV_HUGEPAGE on a 2 MB-aligned block; at most 2 MB more than asked), its pages mapped in
/// one call (audio::prefault). For the bound rows (13.5 MB on bench/speed.sh's 20-speaker
/// take): 4 KB pages cost several microseconds each on a virtual machine, even when mapped in
/// one call.
HugePageFloats hugePageFloats(std::size_t n) {
  std::size_t bytes = n * sizeof(float);
  HugePageFloats p(static_cast<float*>(hugePageRoom(bytes)));
  audio::prefault(p.get(), n * sizeof(float));
  return p;
}

/// Upper bounds on what the rest of the programme can add, from a relaxation of it: each
/// unit's duration prior replaced by its largest value, everything else (class scores, the
/// longest durations, the band, pauses and their costs) kept, so that a unit's best duration
/// is a window maximum and a pass costs O(units x frames) without the factor of durations.
/// For each word-initial unit j, row(j)[s] bounds the score the exact programme adds after
/// its predecessor row (G of unit j - 1, pause included) holds boundary s; row(N) does the same
/// after the last unit (the final pause). Rows are stored only while they fit kMaxBoundFloats.
class RestBounds {
 public:
  RestBounds(const FrameScores& sc, const std::vector<DpUnit>& units, const std::vector<UnitTable>& tab,
             const std::vector<int>& lo, const std::vector<int>& hi, const std::vector<double>& lead);
  /// Row of unit j (0 < j <= N), indexed by boundary s in [0, frames], or nullptr.
  const float* row(int j) const {
    const int k = index_[std::size_t(j)];
    return k < 0 ? nullptr : data_.get() + std::size_t(k) * std::size_t(frames_ + 1);
  }
  /// The relaxation's best total: at least the exact programme's.
  double best() const { return best_; }

 private:
  int frames_ = 0;
  std::vector<int> index_;
  HugePageFloats data_;  ///< every kept row is written whole: not zeroed first
  double best_ = -kInf;
};

/// Bound rows kept at most (4 bytes each): 32 M, the size of the back pointers of a full
/// programme of kMaxDpCells / 4 cells.
constexpr std::size_t kMaxBoundFloats = 32'000'000;

/// R(s) of one unit for RestBounds: its duration prior replaced by the largest value ub, the
/// best over durations up to maxFrames of cum(t) - cum(s) + the continuation after it ends at t,
/// for every start s in [0, T]; the continuation is nextR(t) (word-final units: or a pause,
/// nextQ(t) - pen) for ends t in [a, b], -inf elsewhere. cum is finite, so cum + -inf is the
/// -inf an unreachable end must be, and every loop is elementwise without branches, in vector
/// registers (AVX2 where the processor has it: the same IEEE operations, so the same bits).
/// x, w, pre, suf: scratch of T + 1 entries.
#if defined(__GNUC__) && defined(__x86_64__)
__attribute__((target_clones("avx2", "default")))
#endif
void unitRestBound(const double* cum, const double* nextR, const double* nextQ, int T, int a, int b, bool wordLast,
                   double pen, int maxFrames, double ub, double* R, double* x, double* w, double* pre, double* suf) {
  const auto W = std::size_t(T) + 1;
  std::fill(x, x + a, -kInf);
  if (wordLast) {
    for (int t = a; t <= b; ++t) x[std::size_t(t)] = cum[t] + std::max(nextR[std::size_t(t)], nextQ[std::size_t(t)] - pen);
  } else {
    for (int t = a; t <= b; ++t) x[std::size_t(t)] = cum[t] + nextR[std::size_t(t)];
  }
  if (b + 1 <= T) std::fill(x + std::max(b + 1, a), x + W, -kInf);
  windowMaxAhead(x, T, maxFrames, w, pre, suf);
  for (int s = 0; s <= T; ++s) R[std::size_t(s)] = ub - cum[s] + w[std::size_t(s)];
}

RestBounds::RestBounds(const FrameScores& sc, const std::vector<DpUnit>& units, const std::vector<UnitTable>& tab,
                       const std::vector<int>& lo, const std::vector<int>& hi, const std::vector<double>& lead) {
  const int T = sc.frames(), N = int(units.size());
  const auto W = std::size_t(T) + 1;
  frames_ = T;
  index_.assign(std::size_t(N) + 1, -1);
  // Which rows to keep: the last one and word-initial units, from the end, while they fit.
  {
    std::size_t rows = 0;
    const std::size_t cap = kMaxBoundFloats / W;
    for (int j = N; j > 0 && rows < cap; --j) {
      if (j == N || units[std::size_t(j)].wordFirst) index_[std::size_t(j)] = int(rows++);
    }
    data_ = hugePageFloats(rows * W);
  }
  // R(s): unit j starts at boundary s; Q(s): a pause before unit j runs at boundary s.
  // The passes' eight rows of W doubles in one block on huge pages (hugePageRoom): as vectors,
  // each zeroed page of them was a page fault of its own (190 on the 20-speaker take).
  std::size_t roomBytes = 8 * W * sizeof(double);
  const std::unique_ptr<void, FreeRoom> room(hugePageRoom(roomBytes));
  double* const base = static_cast<double*>(room.get());
  double *R = base, *Q = base + W, *nextR = base + 2 * W, *nextQ = base + 3 * W;
  double *const x = base + 4 * W, *const w = base + 5 * W, *const pre = base + 6 * W, *const suf = base + 7 * W;
  std::fill(nextR, nextR + W, -kInf);
  nextR[std::size_t(T)] = 0.0;
  for (int t = 0; t <= T; ++t) nextQ[std::size_t(t)] = lead[std::size_t(T)] - lead[std::size_t(t)];
  auto keep = [&](int j, const double* v) {
    if (index_[std::size_t(j)] < 0) return;
    float* dst = data_.get() + std::size_t(index_[std::size_t(j)]) * W;
    for (std::size_t s = 0; s < W; ++s) dst[s] = float(v[s]);
  };
  keep(N, nextQ);
  for (int j = N - 1; j >= 0; --j) {
    const DpUnit& u = units[std::size_t(j)];
    const UnitTable& tb = tab[std::size_t(j)];
    const double* cum = sc.prefixSums(u.cls);
    const int l = lo[std::size_t(j)], h = hi[std::size_t(j)];
    unitRestBound(cum, nextR, nextQ, T, std::clamp(l, 0, T + 1), std::min(T, h), u.wordLast, tb.pausePen,
                  tb.maxFrames, tb.durUb, R, x, w, pre, suf);
    if (u.wordFirst) {
      // Only a word-final unit's continuation reads Q (nextQ).
      Q[std::size_t(T)] = R[std::size_t(T)];
      for (int s = T; s-- > 0;) {
        Q[std::size_t(s)] = std::max(R[std::size_t(s)], kEmissionWeight * sc.pause(s) + Q[std::size_t(s) + 1]);
      }
      if (j > 0) keep(j, Q);
      std::swap(nextQ, Q);
    }
    std::swap(nextR, R);
  }
  for (int s = 0; s <= T; ++s) best_ = std::max(best_, lead[std::size_t(s)] + nextR[std::size_t(s)]);
}

/// One duration d of bestDurations over m contiguous end boundaries: v = pred(t - d) +
/// duration prior + class score of frames [t - d, t), kept as a float in bv and d in bd where it
/// beats what bv holds. Every kernel does the same IEEE double operations in the same order
/// (no multiply-add), so they give the same bits.
using DurationKernel = void (*)(const double* __restrict p, const double* __restrict cs, const double* __restrict ct,
                                double dl, double dd, double* __restrict bv, double* __restrict bd, int m);

void durationsPortable(const double* __restrict p, const double* __restrict cs, const double* __restrict ct,
                       double dl, double dd, double* __restrict bv, double* __restrict bd, int m) {
  int i = 0;
#if defined(__SSE2__)
  // Two boundaries at a time; the same IEEE double operations as the loop below.
  const __m128d vdl = _mm_set1_pd(dl), vdd = _mm_set1_pd(dd), vw = _mm_set1_pd(kEmissionWeight);
  for (; i + 2 <= m; i += 2) {
    const __m128d emit = _mm_mul_pd(vw, _mm_sub_pd(_mm_loadu_pd(ct + i), _mm_loadu_pd(cs + i)));
    const __m128d v = _mm_add_pd(_mm_add_pd(_mm_loadu_pd(p + i), vdl), emit);
    const __m128d vf = _mm_cvtps_pd(_mm_cvtpd_ps(v));
    const __m128d old = _mm_loadu_pd(bv + i);
    const __m128d take = _mm_cmpgt_pd(v, old);
    _mm_storeu_pd(bv + i, _mm_or_pd(_mm_and_pd(take, vf), _mm_andnot_pd(take, old)));
    const __m128d od = _mm_loadu_pd(bd + i);
    _mm_storeu_pd(bd + i, _mm_or_pd(_mm_and_pd(take, vdd), _mm_andnot_pd(take, od)));
  }
#endif
  for (; i < m; ++i) {
    const double v = p[i] + dl + kEmissionWeight * (ct[i] - cs[i]);
    const double vf = double(float(v));
    const bool take = v > bv[i];
    bv[i] = take ? vf : bv[i];
    bd[i] = take ? dd : bd[i];
  }
}

#if defined(__GNUC__) && defined(__x86_64__)
#define SPEAKU2_DP_AVX2 1
/// durationsPortable four boundaries at a time (AVX2; no FMA), chosen at run time.
__attribute__((target("avx2"))) void durationsAvx2(const double* __restrict p, const double* __restrict cs,
                                                   const double* __restrict ct, double dl, double dd,
                                                   double* __restrict bv, double* __restrict bd, int m) {
  int i = 0;
  const __m256d vdl = _mm256_set1_pd(dl), vdd = _mm256_set1_pd(dd), vw = _mm256_set1_pd(kEmissionWeight);
  for (; i + 4 <= m; i += 4) {
    const __m256d emit = _mm256_mul_pd(vw, _mm256_sub_pd(_mm256_loadu_pd(ct + i), _mm256_loadu_pd(cs + i)));
    const __m256d v = _mm256_add_pd(_mm256_add_pd(_mm256_loadu_pd(p + i), vdl), emit);
    const __m256d vf = _mm256_cvtps_pd(_mm256_cvtpd_ps(v));
    const __m256d old = _mm256_loadu_pd(bv + i);
    const __m256d take = _mm256_cmp_pd(v, old, _CMP_GT_OQ);
    _mm256_storeu_pd(bv + i, _mm256_blendv_pd(old, vf, take));
    _mm256_storeu_pd(bd + i, _mm256_blendv_pd(_mm256_loadu_pd(bd + i), vdd, take));
  }
  // The last 0-3 boundaries: the portable kernel (the same bits), not a copy of its loop.
  if (i < m) durationsPortable(p + i, cs + i, ct + i, dl, dd, bv + i, bd + i, m - i);
}

/// durationsPortable eight boundaries at a time (AVX-512F), the stores masked by the comparison.
__attribute__((target("avx512f"))) void durationsAvx512(const double* __restrict p, const double* __restrict cs,
                                                       const double* __restrict ct, double dl, double dd,
                                                       double* __restrict bv, double* __restrict bd, int m) {
  int i = 0;
  const __m512d vdl = _mm512_set1_pd(dl), vdd = _mm512_set1_pd(dd), vw = _mm512_set1_pd(kEmissionWeight);
  for (; i + 8 <= m; i += 8) {
    const __m512d emit = _mm512_mul_pd(vw, _mm512_sub_pd(_mm512_loadu_pd(ct + i), _mm512_loadu_pd(cs + i)));
    const __m512d v = _mm512_add_pd(_mm512_add_pd(_mm512_loadu_pd(p + i), vdl), emit);
    // The zero-masked conversions of all eight lanes: the plain ones read an undefined register
    // that GCC 12 warns about.
    const __m512d vf = _mm512_maskz_cvtps_pd(0xff, _mm512_maskz_cvtpd_ps(0xff, v));
    const __mmask8 take = _mm512_cmp_pd_mask(v, _mm512_loadu_pd(bv + i), _CMP_GT_OQ);
    _mm512_mask_storeu_pd(bv + i, take, vf);
    _mm512_mask_storeu_pd(bd + i, take, vdd);
  }
  if (i < m) durationsPortable(p + i, cs + i, ct + i, dl, dd, bv + i, bd + i, m - i);
}
#endif

DurationKernel durationKernel(DpKernel how) {
#ifdef SPEAKU2_DP_AVX2
  static const bool avx512 = __builtin_cpu_supports("avx512f");
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx512 && how == DpKernel::Fastest) return &durationsAvx512;
  if (avx2 && how != DpKernel::Portable) return &durationsAvx2;
#endif
  (void)how;
  return &durationsPortable;
}

/// One row of the programme: for every end boundary t in [tLo, tHi] of unit `tb`, the best
/// pred(s) + duration prior(t - s) + class score of frames [s, t) over starts s in
/// [predLo, predHi] (pred indexed by s - predLo) and durations up to tb.maxFrames, stored as
/// the float the programme keeps (best, indexed by t - tLo), and the shortest duration that
/// attains it (bestD; 0: none). Durations are the outer loop so that the inner one (`kernel`)
/// runs over contiguous boundaries without a branch; for each t the durations are still tried
/// shortest first with the same comparisons, so the result is the same as trying them per
/// boundary.
void bestDurations(const std::vector<double>& pred, int predLo, int predHi, const double* cum,
                   const UnitTable& tb, int tLo, int tHi, DurationKernel kernel, std::vector<double>& best,
                   std::vector<double>& bestD) {
  const auto n = std::size_t(tHi - tLo + 1);
  best.assign(n, -kInf);
  bestD.assign(n, 0.0);
  for (int d = 1; d <= tb.maxFrames; ++d) {
    const int a = std::max(tLo, predLo + d), b = std::min(tHi, predHi + d);
    if (a > b) continue;
    kernel(pred.data() + (a - d - predLo), cum + (a - d), cum + a, double(tb.durLp[std::size_t(d)]), double(d),
           best.data() + (a - tLo), bestD.data() + (a - tLo), b - a + 1);
  }
}

/// Back pointers of unit j's boundaries [lo, end], at back[off ...].
struct RowRange {
  int lo = 0;
  int end = -1;
  std::size_t off = 0;
};

constexpr std::uint8_t kDurMask = 0x3f, kFromPause = 0x40, kPauseStart = 0x80;
static_assert(kMaxPhoneFrames <= kDurMask, "durations must fit the back pointer's 6 bits");

/// The forward pass. With `bounds`, a cell whose score plus its bound is below `floor` is
/// dropped (it cannot be on a placement scoring `floor` or more), and with a finite `beam` also
/// one more than `beam` below the best score plus bound of its row (a heuristic: the result is
/// then only some placement). Returns the best score at the last boundary (-inf: none) and
/// fills the back pointers.
float forwardPass(const FrameScores& sc, const std::vector<DpUnit>& units, const std::vector<UnitTable>& tab,
                  const std::vector<int>& lo, const std::vector<int>& hi, const std::vector<int>& top,
                  const std::vector<double>& lead, const RestBounds* bounds, double floor, double beam,
                  DurationKernel kernel, BackPointers& back, std::vector<RowRange>& rows) {
  const int T = sc.frames(), N = int(units.size());
  back.clear();
  rows.assign(std::size_t(N), {});
  std::vector<double> pred(lead.begin(), lead.end()), best, bestD;
  std::vector<float> vals;
  int predLo = 0, predHi = T;
  for (int j = 0; j < N; ++j) {
    const DpUnit& u = units[std::size_t(j)];
    const UnitTable& tb = tab[std::size_t(j)];
    const int tLo = std::max({lo[std::size_t(j)], j + 1, predLo + 1});
    const int tHi = std::min(hi[std::size_t(j)], predHi + tb.maxFrames);
    if (tLo > tHi) return kNegInf;
    bestDurations(pred, predLo, predHi, sc.prefixSums(u.cls), tb, tLo, tHi, kernel, best, bestD);
    const std::size_t off = back.size();
    for (const double d : bestD) back.push_back(std::uint8_t(d));
    vals.resize(best.size());
    for (std::size_t i = 0; i < best.size(); ++i) vals[i] = float(best[i]);
    const float* nextBound = bounds && j + 1 <= N ? bounds->row(j + 1) : nullptr;
    // A word-initial unit follows G (pause included) of a word-final one, any other unit A;
    // DpUnits from one script always pair them, but a word-initial unit after one that is not
    // word-final has no predecessor, and a unit after a word-final one that is not
    // word-initial gets A, as the programme always had it.
    const bool nextFirst = j + 1 < N && units[std::size_t(j) + 1].wordFirst;
    if (j + 1 < N && nextFirst && !u.wordLast) return kNegInf;
    std::vector<float> aOnly;
    if (j + 1 < N && u.wordLast && !nextFirst) aOnly = vals;
    int end = tHi;
    if (u.wordLast) {
      // The pause after the word (free at the end of the script) runs on to top[j]; with
      // bounds only while it can still lead to a placement scoring `floor`.
      const double pen = tb.pausePen;
      double pauseFloor = floor;
      if (nextBound && beam < kInf) {
        double top1 = -kInf;
        for (int t = tLo; t <= tHi; ++t) top1 = std::max(top1, double(vals[std::size_t(t - tLo)]) + nextBound[t]);
        pauseFloor = std::max(floor, top1 - beam);
      }
      float prevA = kNegInf, prevP = kNegInf;
      for (int t = tLo; t <= top[std::size_t(j)]; ++t) {
        const std::size_t i = std::size_t(t - tLo);
        const float a = t <= tHi ? vals[i] : kNegInf;
        float p = kNegInf;
        std::uint8_t bits = 0;
        if (t > lo[std::size_t(j)]) {
          const float startNew = prevA == kNegInf ? kNegInf : float(prevA - pen);
          p = std::max(startNew, prevP);
          if (p != kNegInf) p += float(kEmissionWeight * sc.pause(t - 1));
          if (startNew >= prevP) bits |= kPauseStart;
        }
        if (t > tHi) {
          if (nextBound && !(double(p) + double(nextBound[t]) >= pauseFloor)) break;
          back.push_back(0);
          vals.push_back(kNegInf);
        }
        back[off + i] |= bits;
        if (p > a) {
          vals[i] = p;
          back[off + i] |= kFromPause;
        }
        end = t;
        prevA = a;
        prevP = p;
      }
    }
    rows[std::size_t(j)] = {tLo, end, off};
    if (j + 1 == N) {
      return T >= tLo && T <= end ? vals[std::size_t(T - tLo)] : kNegInf;
    }
    // The next unit's predecessor row: this one's live cells (a bound only for word-initial units).
    if (!aOnly.empty()) {
      vals = std::move(aOnly);
      end = tHi;
    }
    const float* rowBound = u.wordLast && nextFirst ? nextBound : nullptr;
    int first = -1, last = -1;
    double rowFloor = floor;
    if (rowBound && beam < kInf) {
      double top1 = -kInf;
      for (int t = tLo; t <= end; ++t) top1 = std::max(top1, double(vals[std::size_t(t - tLo)]) + rowBound[t]);
      rowFloor = std::max(floor, top1 - beam);
    }
    for (int t = tLo; t <= end; ++t) {
      float& v = vals[std::size_t(t - tLo)];
      if (rowBound && !(double(v) + double(rowBound[t]) >= rowFloor)) v = kNegInf;
      if (v != kNegInf) {
        if (first < 0) first = t;
        last = t;
      }
    }
    if (first < 0) return kNegInf;
    pred.resize(std::size_t(last - first + 1));
    for (int t = first; t <= last; ++t) pred[std::size_t(t - first)] = double(vals[std::size_t(t - tLo)]);
    predLo = first;
    predHi = last;
  }
  return kNegInf;
}

/// When the beam pass finds no placement: the first allowance for the gap between the
/// relaxation's best and the exact best, per unit (nats). On bench/speed.sh's takes the gap is
/// 2.9 (the LJ minute) and 5.6 (20 speakers) per unit; a script that does not match the
/// recording has more. Each failed attempt widens it fourfold; after the last the programme
/// runs without pruning.
constexpr double kGapPerUnit = 8.0;
constexpr int kBoundedAttempts = 3;
/// The beam of the pass that finds a first placement (nats below the row's most promising
/// cell, score plus bound): its score is a lower bound of the best, the floor of the exact
/// pass. At 100 its placement was the best one on both takes, with 3-4% of the cells; the exact
/// pass then computes 13% (LJ minute) and 23% (20 speakers) of them.
constexpr double kBeam = 100.0;
/// Back pointers reserved at most (bytes; every cell of the band, one byte each, up to this).
constexpr std::size_t kMaxBackReserve = 64'000'000;

}  // namespace

DpResult segmentalAlign(const FrameScores& sc, const std::vector<DpUnit>& units, double hopSec, DpKernel how) {
  // The band of the whole recording: every unit may end at any boundary.
  const std::size_t n = units.size();
  return segmentalAlignBanded(sc, units, hopSec, std::vector<int>(n, 0), std::vector<int>(n, sc.frames()), true, how);
}

DpResult segmentalAlignBanded(const FrameScores& sc, const std::vector<DpUnit>& units, double hopSec,
                              const std::vector<int>& lo, const std::vector<int>& hi, bool prune, DpKernel how) {
  const int T = sc.frames();
  const int N = int(units.size());
  if (N == 0) return {};
  if (N > T) {
    throw InputError("align: " + std::to_string(N) + " phones cannot fit in " +
                     std::to_string(T) + " frames of audio");
  }
  if (lo.size() != units.size() || hi.size() != units.size() || hi.back() != T) {
    throw InvalidArgument("align: the band must give every unit a frame range and end at the last frame");
  }
  // A[j][t]: best score with unit j ending at boundary t. G[j][t]: same or followed by a pause
  // up to t (only for word-final units). P[j][t]: in a pause after unit j at boundary t. Row j
  // needs only row j - 1, so the scores are kept for two rows; the back pointers, one byte per
  // cell, for all: the duration of unit j ending at t (0: unreachable), whether G came from a
  // pause, and whether the pause in P began at t - 1. Unit j may end only at boundaries
  // [lo[j], hi[j]]; its pause and score row reach to top[j] (where unit j + 1 may still start).
  // Rows are stored only over their live cells.
  const std::vector<UnitTable> tab = unitTables(units, hopSec);
  const DurationKernel kernel = durationKernel(how);
  std::vector<int> top(static_cast<std::size_t>(N));
  for (int j = 0; j < N; ++j) {
    const std::size_t k = std::size_t(j);
    top[k] = std::max(hi[k], j + 1 < N ? hi[k + 1] - 1 : T);
  }
  std::vector<double> lead(std::size_t(T) + 1, 0.0);
  // Leading silence: boundary t reached by pausing over frames [0, t).
  for (int t = 1; t <= T; ++t) lead[std::size_t(t)] = lead[std::size_t(t - 1)] + kEmissionWeight * sc.pause(t - 1);

  // The back pointers' room reserved once (address space only: a page is mapped when first
  // written), so that the passes never copy them to a larger buffer.
  BackPointers back(std::min(std::size_t(N) * (std::size_t(T) + 1), kMaxBackReserve));
  std::vector<RowRange> rows;
  bool done = false;
  if (prune) {
    // Exact pruning: a placement scoring at least `floor` never passes a dropped cell, so when
    // the pruned pass's best reaches floor (with a margin for the float rounding of scores
    // along a path: at most half a unit in the last place per unit, pause frame and bound), it
    // is the exact programme's best with the same back pointers (docs/energy-aligner.md,
    // Speed). The floor: the score of a placement found with a beam, which cannot be above
    // the best; without one, the relaxation's best less a widening gap; at last no pruning.
    const RestBounds bounds(sc, units, tab, lo, hi, lead);
    auto marginAt = [&](double floor) { return 1.0 + std::ldexp(double(N + T + 2), -24) * std::abs(floor); };
    auto attempt = [&](double floor) {
      const float score = forwardPass(sc, units, tab, lo, hi, top, lead, &bounds, floor, kInf, kernel, back, rows);
      done = score != kNegInf && double(score) >= floor + marginAt(floor);
    };
    // A lower bound of the best: the score of a placement found with a beam.
    const float guess = forwardPass(sc, units, tab, lo, hi, top, lead, &bounds, -kInf, kBeam, kernel, back, rows);
    if (guess != kNegInf) attempt(double(guess) - 2.0 * marginAt(double(guess)));
    double gap = kGapPerUnit * double(N);
    for (int k = 0; k < kBoundedAttempts && !done && bounds.best() > -kInf; ++k, gap *= 4.0) attempt(bounds.best() - gap);
  }
  if (!done) forwardPass(sc, units, tab, lo, hi, top, lead, nullptr, -kInf, kInf, kernel, back, rows);

  // Backtrack from the end boundary T through G of the last unit.
  DpResult res;
  res.segments.resize(std::size_t(N));
  int t = T;
  for (int j = N - 1; j >= 0; --j) {
    const auto& u = units[std::size_t(j)];
    const RowRange& row = rows[std::size_t(j)];
    auto at = [&](int tt) { return back[row.off + std::size_t(tt - row.lo)]; };
    if (t < row.lo || t > row.end) {
      throw InputError("align: no consistent placement of the script on the audio");
    }
    if (u.wordLast && (at(t) & kFromPause)) {
      // Walk back through the pause to where it started.
      while (t > row.lo && !(at(t) & kPauseStart)) --t;
      --t;  // the pause began at frame t (boundary t after unit j)
    }
    if (t < row.lo || (at(t) & kDurMask) == 0) {
      throw InputError("align: no consistent placement of the script on the audio");
    }
    const int d = at(t) & kDurMask;
    res.segments[std::size_t(j)] = {t - d, t, segmentConfidence(sc, u, t - d, t, hopSec)};
    t -= d;
  }
  return res;
}

}  // namespace speaku2::align::detail
