#pragma once
// Short-time analysis of a mono signal with KissFFT (kiss_fftr): per-frame energy, spectral
// flux (onset strength), zero-crossing rate, band energies and a voicing measure. These are the
// acoustic evidence the energy segmenter and the snapping step use.

#include <cstddef>
#include <vector>

#include "speaku2/audio/signal.hpp"

namespace speaku2::audio {

/// Energy floor in dB: the value a frame of digital silence gets (10·log10 of
/// kEnergyEpsilon). Keeps log energies finite.
inline constexpr double kEnergyFloorDb = -100.0;

/// Voicing at or above which a frame's pitch is reported (Features::pitchHz).
inline constexpr double kVoicedThreshold = 0.5;

struct FeatureOptions {
  double frameMs = 25.0;       ///< analysis window (Hann), ms; 25 ms is the ASR convention
  double hopMs = 10.0;         ///< frame step, ms (PocketSphinx also uses 10 ms)
  /// 2nd-order Butterworth high-pass applied first, Hz (-3 dB point): removes DC offset and the
  /// sub-50 Hz rumble of some dev recordings (-19 dB at 20 Hz) while adult voices' fundamental
  /// (about 85 Hz and up, Titze 1994) is passed.
  double highPassHz = 60.0;
  bool highPass = true;        ///< false: analyse the signal as it is
  /// The voicing autocorrelation on the shortest FFT that keeps it linear up to the longest
  /// pitch lag (frame + lag, sizes of 2, 3 and 5: 640 at 16 kHz) rather than twice the band
  /// FFT (1024): the same values but for rounding, and a third of the analysis' FFT work less.
  /// The energy aligner's own analysis uses it; the segmenter keeps the zero-padded pair.
  bool compactVoicingFft = false;
  /// false: Features::flux is left empty and its logs are not computed (a tenth of the
  /// analysis); fluxOfFrames() gives the same values for the frames that need them. The energy
  /// aligner's own analysis uses it: only the frames near a stop's burst are read.
  bool flux = true;
};

/// One row per frame; frame i covers samples [i·hop, i·hop + frame) of the (range of the)
/// signal, its centre time is timeSec(i).
struct Features {
  double hopSec = 0.01;
  double frameSec = 0.025;
  double startSec = 0.0;         ///< time of the first frame's start in the signal
  int sampleRateHz = kAnalysisRateHz;
  /// 10·log10(mean of x² over the window), dB re full scale squared; kEnergyFloorDb for silence.
  std::vector<float> energyDb;
  /// Spectral flux: sum over bins of max(0, log(1+γ|X_t|) - log(1+γ|X_{t-1}|)) / bins
  /// (log-compressed, half-wave rectified; Böck & Widmer 2013's onset function without filters).
  /// Empty when FeatureOptions::flux is false.
  std::vector<float> flux;
  /// Zero crossings per sample in the window, in [0, 1].
  std::vector<float> zcr;
  /// Energy (dB) of 80–1000 Hz (voiced speech, vowels, nasals).
  std::vector<float> lowBandDb;
  /// Energy (dB) of 2500–8000 Hz (fricatives, bursts).
  std::vector<float> highBandDb;
  /// Peak of the normalised autocorrelation for lags of 2.5–15 ms (pitch 67–400 Hz), in [0, 1]:
  /// near 1 for a periodic (voiced) frame, near 0 for noise.
  std::vector<float> voicing;
  /// Fundamental frequency, Hz, of a frame whose voicing is at least kVoicedThreshold (the lag
  /// of that autocorrelation peak); 0 for an unvoiced or silent frame.
  std::vector<float> pitchHz;

  std::size_t size() const { return energyDb.size(); }
  double timeSec(std::size_t frame) const { return startSec + double(frame) * hopSec + frameSec / 2; }
  /// The frame whose centre is nearest `sec` (clamped to the valid range; 0 when empty).
  std::size_t frameAt(double sec) const;
};

/// Analyses `signal` between startSec and endSec (endSec < 0: to the end).
/// Throws InvalidArgument for frameMs/hopMs <= 0 or a range outside the signal.
Features analyze(const Signal& signal, const FeatureOptions& options = {}, double startSec = 0.0,
                 double endSec = -1.0);

/// Features::flux of the given frames of analyze(signal, options, startSec, endSec), bit for
/// bit, in the order given (without the rest of the analysis: the filter runs up to the last
/// frame, and only those frames and the ones before them are transformed). Throws
/// InvalidArgument as analyze() does, and for a frame beyond the analysis' last.
std::vector<float> fluxOfFrames(const Signal& signal, const FeatureOptions& options,
                                const std::vector<std::size_t>& frames, double startSec = 0.0,
                                double endSec = -1.0);

/// Power spectrum |X_k|² / n of one real frame (n even, no window applied), k = 0..n/2.
/// For tests and tools: a unit-amplitude sine at bin k gives n/4 at k.
std::vector<float> powerSpectrum(const std::vector<float>& frame);

/// The high-pass of highPassInPlace() as a stateful filter, sample by sample (direct form I in
/// double precision): a pass over a long signal that needs no filtered copy of it gives the
/// same values bit for bit. Throws InvalidArgument for cutoffHz outside (0, rate/2).
class HighPass {
 public:
  HighPass(int sampleRateHz, double cutoffHz);
  float operator()(float s) {
    const double x0 = s;
    const double y0 = b0_ * x0 + b1_ * x1_ + b2_ * x2_ - a1_ * y1_ - a2_ * y2_;
    x2_ = x1_;
    x1_ = x0;
    y2_ = y1_;
    y1_ = y0;
    return static_cast<float>(y0);
  }
  /// out[k] = (*this)(in[k]) for k = 0..n-1, the same values bit for bit, with the state held
  /// in registers through the loop (a biquad is a chain of dependent operations per sample: a
  /// store and reload of its state lengthens it). out == nullptr: only the state advances.
  void run(const float* in, float* out, std::size_t n) {
    const double b0 = b0_, b1 = b1_, b2 = b2_, a1 = a1_, a2 = a2_;
    double x1 = x1_, x2 = x2_, y1 = y1_, y2 = y2_;
    for (std::size_t k = 0; k < n; ++k) {
      const double x0 = in[k];
      const double y0 = b0 * x0 + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
      x2 = x1;
      x1 = x0;
      y2 = y1;
      y1 = y0;
      if (out) out[k] = static_cast<float>(y0);
    }
    x1_ = x1;
    x2_ = x2;
    y1_ = y1;
    y2_ = y2;
  }

 private:
  double b0_ = 1, b1_ = 0, b2_ = 0, a1_ = 0, a2_ = 0;
  double x1_ = 0, x2_ = 0, y1_ = 0, y2_ = 0;
};

/// In-place 2nd-order Butterworth high-pass (RBJ Audio EQ Cookbook biquad, Q = 1/√2).
/// Removes DC and rumble below `cutoffHz`. Throws InvalidArgument for cutoffHz outside
/// (0, rate/2).
void highPassInPlace(std::vector<float>& samples, int sampleRateHz, double cutoffHz);

}  // namespace speaku2::audio
