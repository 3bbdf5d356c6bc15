#include "analysis.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "speaku2/align/segmenter.hpp"
#include "speaku2/audio/features.hpp"

namespace speaku2::editor {

std::string peakBins(const audio::Signal& signal, int binSamples) {
  const auto& x = signal.samples;
  const std::size_t bins = (x.size() + std::size_t(binSamples) - 1) / std::size_t(binSamples);
  std::string out(bins * 2, '\0');
  for (std::size_t b = 0; b < bins; ++b) {
    const auto first = x.begin() + std::ptrdiff_t(b * std::size_t(binSamples));
    const auto last = x.begin() + std::ptrdiff_t(std::min(x.size(), (b + 1) * std::size_t(binSamples)));
    const auto [lo, hi] = std::minmax_element(first, last);
    out[2 * b] = char(std::lround(std::clamp(*lo, -1.0f, 1.0f) * 127.0f));
    out[2 * b + 1] = char(std::lround(std::clamp(*hi, -1.0f, 1.0f) * 127.0f));
  }
  return out;
}

std::string spectrogramBytes(const audio::Signal& signal) {
  constexpr double kHopSec = 0.010;  // the features' hop: one column per aligner frame
  const std::size_t hop = std::size_t(std::lround(kHopSec * signal.sampleRateHz));
  const std::size_t n = kSpectrogramWindow;
  const std::size_t bins = n / 2 + 1;
  const auto& x = signal.samples;
  const std::size_t frames = x.size() / hop + 1;
  std::vector<float> window(n);
  for (std::size_t i = 0; i < n; ++i) window[i] = float(0.5 - 0.5 * std::cos(2 * std::numbers::pi * double(i) / double(n)));
  std::vector<float> db(frames * bins);
  std::vector<float> frame(n);
  float loudest = -300.0f;
  for (std::size_t f = 0; f < frames; ++f) {
    const std::ptrdiff_t centre = std::ptrdiff_t(f * hop);
    for (std::size_t i = 0; i < n; ++i) {
      const std::ptrdiff_t at = centre - std::ptrdiff_t(n / 2) + std::ptrdiff_t(i);
      frame[i] = at >= 0 && std::size_t(at) < x.size() ? x[std::size_t(at)] * window[i] : 0.0f;
    }
    const auto power = audio::powerSpectrum(frame);
    for (std::size_t k = 0; k < bins; ++k) {
      const float v = float(10.0 * std::log10(double(power[k]) + 1e-12));
      db[f * bins + k] = v;
      loudest = std::max(loudest, v);
    }
  }
  std::string out(db.size(), '\0');
  for (std::size_t i = 0; i < db.size(); ++i) {
    const double level = 1.0 + (double(db[i]) - double(loudest)) / kSpectrogramRangeDb;
    out[i] = char(std::uint8_t(std::lround(std::clamp(level, 0.0, 1.0) * 255.0)));
  }
  return out;
}

std::vector<double> energyOnsets(const audio::Signal& signal) {
  const auto features = audio::analyze(signal);
  const std::size_t n = features.size();
  std::vector<double> out;
  if (n < 3) return out;
  // A flux peak counts when it stands out from its neighbourhood: above the mean plus one
  // standard deviation of the whole recording's flux, the largest within ±kPeakFrames (30 ms,
  // about the shortest phone), and in a frame loud enough to be speech (within 40 dB of the
  // loudest), so room noise gives no hints.
  constexpr std::size_t kPeakFrames = 3;
  constexpr float kSpeechRangeDb = 40.0f;
  double mean = 0.0, sq = 0.0;
  for (float v : features.flux) { mean += v; sq += double(v) * v; }
  mean /= double(n);
  const double threshold = mean + std::sqrt(std::max(0.0, sq / double(n) - mean * mean));
  const float loudest = *std::max_element(features.energyDb.begin(), features.energyDb.end());
  for (std::size_t i = 0; i < n; ++i) {
    if (features.flux[i] < threshold || features.energyDb[i] < loudest - kSpeechRangeDb) continue;
    const std::size_t lo = i >= kPeakFrames ? i - kPeakFrames : 0, hi = std::min(n - 1, i + kPeakFrames);
    bool peak = true;
    for (std::size_t j = lo; j <= hi && peak; ++j) peak = j == i || features.flux[j] < features.flux[i] || (features.flux[j] == features.flux[i] && j > i);
    if (peak) out.push_back(features.timeSec(i));
  }
  for (const auto& island : align::findSpeechIslands(features)) {
    out.push_back(island.startSec);
    out.push_back(island.endSec);
  }
  std::sort(out.begin(), out.end());
  for (double& t : out) t = std::round(t * 1000.0) / 1000.0;
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace speaku2::editor
