// Short-time analysis with KissFFT's real FFT.
#include "speaku2/audio/features.hpp"

#include <kiss_fftr.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <memory>
#include <numbers>
#include <optional>
#include <string>

#include "speaku2/core/error.hpp"

namespace speaku2::audio {
namespace {

/// Added to mean-square energies before the log so silence maps to kEnergyFloorDb.
constexpr double kEnergyEpsilon = 1e-10;
/// Compression γ of the log-magnitude spectrum used for flux (Böck & Widmer 2013 use 1..100).
constexpr double kFluxCompression = 100.0;
/// Voiced-speech band, Hz: first formant region of vowels and nasals.
constexpr double kLowBandLoHz = 80.0;
constexpr double kLowBandHiHz = 1000.0;
/// Fricative/burst band, Hz (s, SH, f, TH and stop releases have most energy above 2.5 kHz).
constexpr double kHighBandLoHz = 2500.0;
constexpr double kHighBandHiHz = 8000.0;
/// Pitch lag range for the voicing measure, ms: 2.5 ms (400 Hz) to 15 ms (67 Hz) covers adult
/// and most child voices.
constexpr double kMinPitchLagMs = 2.5;
constexpr double kMaxPitchLagMs = 15.0;
/// Quality factor of a 2nd-order Butterworth section, 1/sqrt(2) (maximally flat passband).
constexpr double kButterworthQ = 0.70710678118654752;

struct KissCfgDeleter {
  void operator()(kiss_fftr_cfg cfg) const { kiss_fftr_free(cfg); }
};
using KissCfg = std::unique_ptr<std::remove_pointer_t<kiss_fftr_cfg>, KissCfgDeleter>;

KissCfg makeCfg(int n) {
  KissCfg cfg(kiss_fftr_alloc(n, 0, nullptr, nullptr));
  if (!cfg) throw Error("audio: KissFFT could not allocate a real FFT of size " + std::to_string(n));
  return cfg;
}

/// The smallest even n' >= n whose prime factors are 2, 3 and 5 (KissFFT's fast radices).
std::size_t fastEvenFftSize(std::size_t n) {
  for (std::size_t m = std::max<std::size_t>(2, n + (n % 2));; m += 2) {
    std::size_t r = m;
    for (const std::size_t p : {2u, 3u, 5u}) {
      while (r % p == 0) r /= p;
    }
    if (r == 1) return m;
  }
}

double toDb(double meanSquare) {
  return std::max(kEnergyFloorDb, 10.0 * std::log10(meanSquare + kEnergyEpsilon));
}

}  // namespace

std::size_t Features::frameAt(double sec) const {
  if (energyDb.empty()) return 0;
  const double idx = std::round((sec - startSec - frameSec / 2) / hopSec);
  if (idx <= 0) return 0;
  return std::min(energyDb.size() - 1, static_cast<std::size_t>(idx));
}

std::vector<float> powerSpectrum(const std::vector<float>& frame) {
  const int n = static_cast<int>(frame.size());
  if (n < 2 || n % 2 != 0) {
    throw InvalidArgument("audio: powerSpectrum needs an even frame length >= 2, got " +
                          std::to_string(n));
  }
  KissCfg cfg = makeCfg(n);
  std::vector<kiss_fft_cpx> out(std::size_t(n / 2 + 1));
  kiss_fftr(cfg.get(), frame.data(), out.data());
  std::vector<float> power(out.size());
  for (std::size_t k = 0; k < out.size(); ++k) {
    power[k] = (out[k].r * out[k].r + out[k].i * out[k].i) / float(n);
  }
  return power;
}

namespace {

/// Filtered samples of [first, last) of the signal, produced on demand and forgotten once no
/// frame needs them, so analysing an hour of audio holds a few kB of samples, not a copy.
class SampleWindow {
 public:
  SampleWindow(const std::vector<float>& samples, std::size_t first, std::size_t last,
               std::optional<HighPass> filter)
      : samples_(samples), first_(first), count_(last > first ? last - first : 0),
        filter_(std::move(filter)) {}
  std::size_t size() const { return count_; }
  /// Sample i of the range (0 beyond its end). Requests must not go back before the start of
  /// the last dropFrontTo() call.
  float at(std::size_t i) {
    if (i >= count_) return 0.0f;
    while (bufStart_ + buf_.size() <= i) {
      float v = samples_[first_ + bufStart_ + buf_.size()];
      if (filter_) v = (*filter_)(v);
      buf_.push_back(v);
    }
    return buf_[i - bufStart_];
  }
  /// Samples [i, i + n) in one piece (filtered in one loop), or nullptr when they reach past
  /// the end. The pointer lasts until the next call.
  const float* span(std::size_t i, std::size_t n) {
    if (i + n > count_) return nullptr;
    const std::size_t end = i + n - bufStart_;
    if (buf_.size() < end) {
      const std::size_t from = buf_.size();
      buf_.resize(end);
      const float* src = samples_.data() + first_ + bufStart_;
      float* dst = buf_.data();
      if (filter_) {
        filter_->run(src + from, dst + from, end - from);
      } else {
        for (std::size_t k = from; k < end; ++k) dst[k] = src[k];
      }
    }
    return buf_.data() + (i - bufStart_);
  }
  /// Drops every sample before i, filtering the ones not yet filtered without keeping them
  /// (the filter's state is the same as after span() had produced them).
  void skipTo(std::size_t i) {
    const std::size_t have = bufStart_ + buf_.size();
    if (i <= have) {
      dropFrontTo(i);
      return;
    }
    i = std::min(i, count_);
    if (filter_) {
      filter_->run(samples_.data() + first_ + have, nullptr, i - have);
    }
    buf_.clear();
    bufStart_ = i;
  }
  void dropFrontTo(std::size_t i) {
    constexpr std::size_t kKeepSamples = 1 << 14;  // drop in batches: erase is O(buffer)
    if (i <= bufStart_ + kKeepSamples) return;
    const std::size_t n = std::min(i - bufStart_, buf_.size());
    buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(n));
    bufStart_ += n;
  }

 private:
  const std::vector<float>& samples_;
  std::size_t first_;
  std::size_t count_;
  std::optional<HighPass> filter_;
  std::vector<float> buf_;
  std::size_t bufStart_ = 0;
};

}  // namespace

/// RBJ Audio EQ Cookbook high-pass biquad (Q = 1/sqrt(2): 2nd-order Butterworth).
HighPass::HighPass(int sampleRateHz, double cutoffHz) {
  if (!(cutoffHz > 0.0) || cutoffHz >= sampleRateHz / 2.0) {
    throw InvalidArgument("audio: high-pass cutoff must be in (0, " +
                          std::to_string(sampleRateHz / 2) + ") Hz, got " +
                          std::to_string(cutoffHz));
  }
  const double w0 = 2.0 * std::numbers::pi * cutoffHz / sampleRateHz;
  const double alpha = std::sin(w0) / (2.0 * kButterworthQ);
  const double cosw = std::cos(w0);
  const double a0 = 1.0 + alpha;
  b0_ = (1.0 + cosw) / 2.0 / a0;
  b1_ = -(1.0 + cosw) / a0;
  b2_ = b0_;
  a1_ = -2.0 * cosw / a0;
  a2_ = (1.0 - alpha) / a0;
}

void highPassInPlace(std::vector<float>& samples, int sampleRateHz, double cutoffHz) {
  HighPass filter(sampleRateHz, cutoffHz);
  filter.run(samples.data(), samples.data(), samples.size());
}

namespace {

/// What analyze() and fluxOfFrames() share: the range, the frame geometry, the window and the
/// band FFT.
struct Framing {
  std::size_t first = 0, last = 0;  ///< sample range of the analysis
  std::size_t frameLen = 0, hop = 1, frames = 0, nfft = 2;
  std::optional<HighPass> filter;
  std::vector<float> window;
  KissCfg cfg;

  Framing(const Signal& signal, const FeatureOptions& options, double startSec, double& endSec) {
    if (!(options.frameMs > 0.0) || !(options.hopMs > 0.0)) {
      throw InvalidArgument("audio: frameMs and hopMs must be positive, got " +
                            std::to_string(options.frameMs) + " and " +
                            std::to_string(options.hopMs));
    }
    const double total = signal.durationSec();
    if (endSec < 0.0) endSec = total;
    if (startSec < 0.0 || startSec > total + 1e-9 || endSec < startSec) {
      throw InvalidArgument("audio: analysis range " + std::to_string(startSec) + "-" +
                            std::to_string(endSec) + " s is outside the signal (0-" +
                            std::to_string(total) + " s)");
    }
    const int rate = signal.sampleRateHz;
    first = static_cast<std::size_t>(std::llround(startSec * rate));
    last = std::min(signal.samples.size(), static_cast<std::size_t>(std::llround(endSec * rate)));
    if (options.highPass) filter.emplace(rate, options.highPassHz);
    frameLen = static_cast<std::size_t>(std::llround(options.frameMs * rate / 1000.0));
    hop = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(options.hopMs * rate / 1000.0)));
    const std::size_t count = last > first ? last - first : 0;
    if (count == 0) return;
    frames = count <= frameLen ? 1 : 1 + (count - frameLen) / hop;
    // FFT size: next even power of two >= frame length (KissFFT real FFTs need even sizes).
    while (nfft < frameLen) nfft *= 2;
    cfg = makeCfg(static_cast<int>(nfft));
    window.resize(frameLen);
    for (std::size_t i = 0; i < frameLen; ++i) {
      window[i] = float(0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * double(i) / double(frameLen)));
    }
  }
};

/// The flux's compressed magnitudes log(1 + γ|X_k|) of a frame's power spectrum, per bin.
void logMagnitudes(const std::vector<double>& power, std::vector<float>& logMag) {
  for (std::size_t k = 0; k < power.size(); ++k) {
    logMag[k] = float(std::log1p(kFluxCompression * std::sqrt(power[k])));
  }
}

/// The spectral flux from the previous frame's compressed magnitudes to this frame's.
float fluxBetween(const std::vector<float>& logMag, const std::vector<float>& prevLogMag) {
  double fluxSum = 0.0;
  for (std::size_t k = 0; k < logMag.size(); ++k) fluxSum += std::max(0.0f, logMag[k] - prevLogMag[k]);
  return float(fluxSum / double(logMag.size()));
}

void powerOf(const std::vector<kiss_fft_cpx>& spec, std::size_t from, std::size_t to,
             std::vector<double>& power) {
  for (std::size_t k = from; k < to; ++k) {
    power[k] = double(spec[k].r) * spec[k].r + double(spec[k].i) * spec[k].i;
  }
}

/// A frame's sum of squares (in sample order) and zero crossings, its samples copied to raw
/// and, windowed, to buf. A function of its own, not inlined: inside analyze() GCC kept the sum
/// on the stack, a store and reload in the chain of every sample.
struct FrameSums {
  double sumSq = 0.0;
  std::size_t crossings = 0;
};
[[gnu::noinline]] FrameSums frameSums(const float* src, const float* window, std::size_t n, float* raw, float* buf) {
  FrameSums s;
  for (std::size_t i = 0; i < n; ++i) {
    const float v = src[i];
    raw[i] = v;
    buf[i] = v * window[i];
    s.sumSq += double(v) * v;
    if (i > 0 && ((src[i - 1] >= 0.0f) != (v >= 0.0f))) ++s.crossings;
  }
  return s;
}

/// The pitch lag of a frame's autocorrelation ac (ac[0] > 0): the lag in [minLag, maxLag]
/// with the largest r(lag) = ac[lag] / r0 · N / (N - lag), then the shortest lag before it that
/// is a local peak at least 0.9 of it. Each r is computed as written (two divisions), but only
/// for the lags a cheap product ac[lag] · (1 / r0) · overlap[lag] (overlap = N / (N - lag))
/// does not rule out: it is within a few units in the last place of r, so a lag whose product
/// lies 1e-9 below the bar cannot pass it, and the result is the same bit for bit.
struct PitchPeak {
  double best = 0.0;
  std::size_t lag = 0;
};
PitchPeak pitchPeak(const float* ac, std::size_t frameLen, std::size_t minLag, std::size_t maxLag,
                    const std::vector<double>& overlap) {
  constexpr double kBelow = 1.0 - 1e-9;
  const double r0 = ac[0];
  const double inv = 1.0 / r0;
  auto rAt = [&](std::size_t lag) { return ac[lag] / r0 * double(frameLen) / double(frameLen - lag); };
  auto cannotReach = [&](std::size_t lag, double bar) {
    return !(double(ac[lag]) > 0.0) || double(ac[lag]) * inv * overlap[lag] < bar * kBelow;
  };
  PitchPeak p;
  for (std::size_t lag = minLag; lag <= maxLag; ++lag) {
    if (cannotReach(lag, p.best)) continue;  // r <= 0 or r < best: not a new best
    const double r = rAt(lag);
    if (r > p.best) {
      p.best = r;
      p.lag = lag;
    }
  }
  // The pitch is the shortest lag that is nearly as periodic as the best: a multiple of the
  // period (an octave below) correlates as well, and the overlap correction favours it.
  const double bar = 0.9 * p.best;
  for (std::size_t lag = minLag + 1; lag < p.lag; ++lag) {
    if (cannotReach(lag, bar)) continue;  // r < 0.9 · best (best > 0 here)
    const double r = rAt(lag);
    if (r >= bar && r >= rAt(lag - 1) && r >= rAt(lag + 1)) {
      p.lag = lag;
      break;
    }
  }
  return p;
}

}  // namespace

Features analyze(const Signal& signal, const FeatureOptions& options, double startSec,
                 double endSec) {
  const Framing fr(signal, options, startSec, endSec);
  const int rate = signal.sampleRateHz;
  // Samples are high-passed as the frames advance: no copy of the range is made.
  SampleWindow x(signal.samples, fr.first, fr.last, fr.filter);

  Features f;
  const std::size_t frameLen = fr.frameLen, hop = fr.hop, nfft = fr.nfft, frames = fr.frames;
  f.hopSec = double(hop) / rate;
  f.frameSec = double(frameLen) / rate;
  f.startSec = double(fr.first) / rate;
  f.sampleRateHz = rate;
  if (x.size() == 0) return f;
  const std::vector<float>& window = fr.window;
  f.energyDb.resize(frames);
  if (options.flux) f.flux.resize(frames);
  f.zcr.resize(frames);
  f.lowBandDb.resize(frames);
  f.highBandDb.resize(frames);
  f.voicing.resize(frames);
  f.pitchHz.resize(frames);

  const double binHz = double(rate) / double(nfft);
  auto bin = [&](double hz) {
    return std::min(nfft / 2, static_cast<std::size_t>(std::llround(hz / binHz)));
  };
  const std::size_t bins = nfft / 2 + 1;
  const std::size_t lowLo = bin(kLowBandLoHz), lowHi = std::min(bin(kLowBandHiHz), bins);
  const std::size_t highLo = bin(kHighBandLoHz);
  const std::size_t highEnd = std::min(bin(std::min(kHighBandHiHz, rate / 2.0)) + 1, bins);
  const auto minLag = static_cast<std::size_t>(kMinPitchLagMs * rate / 1000.0);
  const auto maxLag = std::min(frameLen - 1, static_cast<std::size_t>(kMaxPitchLagMs * rate / 1000.0));

  std::vector<float> buf(nfft), raw(frameLen);
  std::vector<double> overlap(maxLag + 1);
  for (std::size_t lag = 0; lag <= maxLag; ++lag) overlap[lag] = double(frameLen) / double(frameLen - lag);
  // Zero-padded to frame + longest lag or more, no lag read wraps around (r(N - lag) = 0).
  const std::size_t acSize = options.compactVoicingFft ? fastEvenFftSize(frameLen + maxLag) : 2 * nfft;
  KissCfg acFwd = makeCfg(static_cast<int>(acSize));
  KissCfg acInv(kiss_fftr_alloc(static_cast<int>(acSize), 1, nullptr, nullptr));
  if (!acInv) throw Error("audio: KissFFT could not allocate an inverse FFT");
  std::vector<float> acIn(acSize);
  std::vector<kiss_fft_cpx> acSpec(acSize / 2 + 1);
  std::vector<kiss_fft_cpx> spec(bins);
  std::vector<float> logMag(bins, 0.0f), prevLogMag(bins, 0.0f);
  std::vector<double> power(bins);
  // Window energy normalisation so that energyDb is the plain mean square of the frame.
  double windowPower = 0.0;
  for (float w : window) windowPower += double(w) * w;

  for (std::size_t t = 0; t < frames; ++t) {
    const std::size_t off = t * hop;
    x.dropFrontTo(off);
    // buf[frameLen, nfft) stays zero: kiss_fftr does not write its input.
    const std::size_t n = frameLen;
    const float* src = x.span(off, frameLen);
    if (!src) {  // the last frames reach past the range: zeros there
      for (std::size_t i = 0; i < frameLen; ++i) raw[i] = x.at(off + i);
      src = raw.data();
    }
    const auto [sumSq, crossings] = frameSums(src, window.data(), frameLen, raw.data(), buf.data());
    f.energyDb[t] = float(toDb(sumSq / double(n)));
    f.zcr[t] = float(double(crossings) / double(n));

    kiss_fftr(fr.cfg.get(), buf.data(), spec.data());
    // Each sum in bin order as one loop did; split, the logs have no chain between bins and
    // the sums stay in registers. Without the flux only the bands' bins are needed.
    double low = 0.0, high = 0.0;
    if (options.flux) {
      powerOf(spec, 0, bins, power);
    } else {
      powerOf(spec, lowLo, lowHi, power);
      powerOf(spec, highLo, highEnd, power);
    }
    for (std::size_t k = lowLo; k < lowHi; ++k) low += power[k];
    for (std::size_t k = highLo; k < highEnd; ++k) high += power[k];
    if (options.flux) {
      logMagnitudes(power, logMag);
      f.flux[t] = t > 0 ? fluxBetween(logMag, prevLogMag) : 0.0f;
      std::swap(logMag, prevLogMag);
    }
    // Parseval: sum over the one-sided spectrum ≈ (n/2)·mean square·windowPower/n; normalise so
    // a band holding all the energy reads like energyDb.
    const double norm = windowPower * double(nfft) / 2.0;
    f.lowBandDb[t] = float(toDb(low / norm));
    f.highBandDb[t] = float(toDb(high / norm));

    // Voicing: autocorrelation of the raw frame via |FFT|² (Wiener–Khinchin, zero-padded to
    // 2·nfft so it is linear, not circular), r(τ)/r(0) corrected for the shrinking overlap
    // (·N/(N-τ)), maximised over the pitch lags.
    double best = 0.0;
    std::size_t bestLag = 0;
    if (sumSq > kEnergyEpsilon * double(n)) {
      std::copy(raw.begin(), raw.end(), acIn.begin());
      std::fill(acIn.begin() + std::ptrdiff_t(raw.size()), acIn.end(), 0.0f);
      kiss_fftr(acFwd.get(), acIn.data(), acSpec.data());
      for (auto& c : acSpec) {
        c.r = c.r * c.r + c.i * c.i;
        c.i = 0.0f;
      }
      kiss_fftri(acInv.get(), acSpec.data(), acIn.data());
      if (double(acIn[0]) > 0.0) {
        const PitchPeak p = pitchPeak(acIn.data(), frameLen, minLag, maxLag, overlap);
        best = p.best;
        bestLag = p.lag;
      }
    }
    f.voicing[t] = float(std::clamp(best, 0.0, 1.0));
    f.pitchHz[t] = best >= kVoicedThreshold && bestLag > 0 ? float(double(rate) / double(bestLag)) : 0.0f;
  }
  return f;
}

std::vector<float> fluxOfFrames(const Signal& signal, const FeatureOptions& options,
                                const std::vector<std::size_t>& frames, double startSec,
                                double endSec) {
  const Framing fr(signal, options, startSec, endSec);
  for (const std::size_t t : frames) {
    if (t >= fr.frames) {
      throw InvalidArgument("audio: fluxOfFrames: frame " + std::to_string(t) + " of " +
                            std::to_string(fr.frames));
    }
  }
  // The spectra needed: each frame's and the one before it, in order, each computed once.
  std::vector<std::size_t> needed;
  for (const std::size_t t : frames) {
    needed.push_back(t);
    if (t > 0) needed.push_back(t - 1);
  }
  std::sort(needed.begin(), needed.end());
  needed.erase(std::unique(needed.begin(), needed.end()), needed.end());
  SampleWindow x(signal.samples, fr.first, fr.last, fr.filter);
  const std::size_t bins = fr.nfft / 2 + 1;
  std::vector<float> buf(fr.nfft);
  std::vector<kiss_fft_cpx> spec(bins);
  std::vector<double> power(bins);
  std::vector<std::vector<float>> logMags(needed.size(), std::vector<float>(bins));
  for (std::size_t j = 0; j < needed.size(); ++j) {
    const std::size_t off = needed[j] * fr.hop;
    x.skipTo(off);
    if (const float* src = x.span(off, fr.frameLen)) {
      for (std::size_t i = 0; i < fr.frameLen; ++i) buf[i] = src[i] * fr.window[i];
    } else {
      for (std::size_t i = 0; i < fr.frameLen; ++i) buf[i] = x.at(off + i) * fr.window[i];
    }
    kiss_fftr(fr.cfg.get(), buf.data(), spec.data());
    powerOf(spec, 0, bins, power);
    logMagnitudes(power, logMags[j]);
  }
  auto logMagOf = [&](std::size_t t) -> const std::vector<float>& {
    return logMags[std::size_t(std::lower_bound(needed.begin(), needed.end(), t) - needed.begin())];
  };
  std::vector<float> out(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    out[i] = frames[i] > 0 ? fluxBetween(logMagOf(frames[i]), logMagOf(frames[i] - 1)) : 0.0f;
  }
  return out;
}

}  // namespace speaku2::audio
