#include "frame_scores.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "speaku2/core/error.hpp"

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

DpResult segmentalAlign(const FrameScores& sc, const std::vector<DpUnit>& units, double hopSec) {
  // The band of the whole recording: every unit may end at any boundary.
  const std::size_t n = units.size();
  return segmentalAlignBanded(sc, units, hopSec, std::vector<int>(n, 0), std::vector<int>(n, sc.frames()));
}

DpResult segmentalAlignBanded(const FrameScores& sc, const std::vector<DpUnit>& units, double hopSec,
                              const std::vector<int>& lo, const std::vector<int>& hi) {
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
  // Rows are stored only over their band.
  constexpr std::uint8_t kDurMask = 0x3f, kFromPause = 0x40, kPauseStart = 0x80;
  static_assert(kMaxPhoneFrames <= kDurMask, "durations must fit the back pointer's 6 bits");
  std::vector<int> top(static_cast<std::size_t>(N));
  std::vector<std::size_t> off(std::size_t(N) + 1, 0);
  for (int j = 0; j < N; ++j) {
    const std::size_t k = std::size_t(j);
    top[k] = std::max(hi[k], j + 1 < N ? hi[k + 1] - 1 : T);
    off[k + 1] = off[k] + std::size_t(top[k] - lo[k] + 1);
  }
  std::vector<std::uint8_t> back(off.back(), 0);
  std::vector<double> lead(std::size_t(T) + 1, 0.0);
  // Leading silence: boundary t reached by pausing over frames [0, t).
  for (int t = 1; t <= T; ++t) lead[std::size_t(t)] = lead[std::size_t(t - 1)] + kEmissionWeight * sc.pause(t - 1);

  std::vector<float> prevA, prevG, A, G, P;
  int prevLo = 0, prevTop = -1;
  for (int j = 0; j < N; ++j) {
    const auto& u = units[std::size_t(j)];
    const double logSd = std::clamp(u.sdSec / u.meanSec, kMinLogSd, kMaxLogSd);
    const int dm = std::clamp(int(std::ceil(u.meanSec * std::exp(2.5 * logSd) / hopSec)), 3, kMaxPhoneFrames);
    float durLp[kMaxPhoneFrames + 1];
    for (int d = 1; d <= dm; ++d) {
      const double z = (std::log(d * hopSec) - std::log(u.meanSec)) / logSd;
      durLp[d] = float(-0.5 * kDurationWeight * z * z);
    }
    const int l = lo[std::size_t(j)], h = hi[std::size_t(j)], tp = top[std::size_t(j)];
    const std::size_t row = off[std::size_t(j)];
    A.assign(std::size_t(tp - l + 1), kNegInf);
    G.assign(A.size(), kNegInf);
    P.assign(A.size(), kNegInf);
    // The predecessor row (leading silence for the first unit) and this class's prefix sums,
    // looked up once per row: the inner loop below is the aligner's hot spot (two thirds of
    // the energy aligner's CPU). Same sums in the same order as sc.sum(), so the same result.
    const double* cum = sc.prefixSums(u.cls);
    const float* pr = j == 0 ? nullptr : (u.wordFirst ? prevG.data() : prevA.data());
    for (int t = std::max(l, j + 1); t <= h; ++t) {
      float best = kNegInf;
      int bestD = 0;
      // Durations whose start s = t - d has a predecessor: s in [prevLo, prevTop] (any s >= 0
      // for the first unit).
      const int dLo = j == 0 ? 1 : std::max(1, t - prevTop);
      const int dHi = std::min({dm, t, j == 0 ? t : t - prevLo});
      const double cumT = cum[t];
      for (int d = dLo; d <= dHi; ++d) {
        const int s = t - d;
        const double pred = j == 0 ? lead[std::size_t(s)] : double(pr[s - prevLo]);
        if (pred == double(kNegInf)) continue;
        const double v = pred + durLp[d] + kEmissionWeight * (cumT - cum[s]);
        if (v > best) {
          best = float(v);
          bestD = d;
        }
      }
      A[std::size_t(t - l)] = best;
      back[row + std::size_t(t - l)] = std::uint8_t(bestD);
    }
    if (u.wordLast) {
      // Pause after this word (free at the end of the script).
      const bool last = j + 1 == N;
      const double pen = last ? 0.0 : (units[std::size_t(j + 1)].pauseBefore ? kPunctuationPausePenalty : kPausePenalty);
      for (int t = l; t <= tp; ++t) {
        const std::size_t i = std::size_t(t - l);
        float p = kNegInf;
        if (t > l) {
          const float a = A[i - 1];
          const float c = P[i - 1];
          const float startNew = a == kNegInf ? kNegInf : float(a - pen);
          p = std::max(startNew, c);
          if (p != kNegInf) p += float(kEmissionWeight * sc.pause(t - 1));
          if (startNew >= c) back[row + i] |= kPauseStart;
        }
        P[i] = p;
        if (p > A[i]) {
          G[i] = p;
          back[row + i] |= kFromPause;
        } else {
          G[i] = A[i];
        }
      }
    }
    std::swap(prevA, A);
    std::swap(prevG, G);
    prevLo = l;
    prevTop = tp;
  }
  // Backtrack from the end boundary T through G of the last unit.
  DpResult res;
  res.segments.resize(std::size_t(N));
  int t = T;
  for (int j = N - 1; j >= 0; --j) {
    const auto& u = units[std::size_t(j)];
    const int l = lo[std::size_t(j)];
    const std::size_t row = off[std::size_t(j)];
    auto at = [&](int tt) { return back[row + std::size_t(tt - l)]; };
    if (t < l || t > top[std::size_t(j)]) {
      throw InputError("align: no consistent placement of the script on the audio");
    }
    if (u.wordLast && (at(t) & kFromPause)) {
      // Walk back through the pause to where it started.
      while (t > l && !(at(t) & kPauseStart)) --t;
      --t;  // the pause began at frame t (boundary t after unit j)
    }
    if (t < l || (at(t) & kDurMask) == 0) {
      throw InputError("align: no consistent placement of the script on the audio");
    }
    const int d = at(t) & kDurMask;
    res.segments[std::size_t(j)] = {t - d, t, segmentConfidence(sc, u, t - d, t, hopSec)};
    t -= d;
  }
  return res;
}

}  // namespace speaku2::align::detail
