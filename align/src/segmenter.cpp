// Speech islands from frame energy: adaptive noise floor, hysteresis, minimum durations.
#include "speaku2/align/segmenter.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "speaku2/core/error.hpp"

namespace speaku2::align {
namespace {

/// Percentile of the frame energies taken as the noise floor: in dialogue recordings at least
/// a tenth of the frames are pauses, and a low percentile ignores the odd digital-zero frame.
constexpr double kFloorPercentile = 0.10;
/// Percentile taken as the speech level (the loud vowels), robust to a few clipped frames.
constexpr double kPeakPercentile = 0.98;
/// Window of the local (adaptive) floor estimate, seconds, and its step.
constexpr double kLocalFloorWindowSec = 4.0;
constexpr double kLocalFloorStepSec = 0.5;
/// The local floor may rise at most this far above the global one, dB: inside a long stretch of
/// speech the local low percentile is a speech valley, not noise.
constexpr double kMaxLocalFloorRiseDb = 10.0;
/// Thresholds scale with the dynamic range (peak - floor): on at this fraction, off at the
/// other, so a clean studio recording (60 dB range) does not count breaths and reverb tails.
constexpr double kOnRangeFraction = 0.30;
constexpr double kOffRangeFraction = 0.20;
/// Below this dynamic range (peak - floor), dB, nothing stands out of the noise: no speech.
/// Speech at 6 dB SNR is barely intelligible (ITU-T P.56 style SNRs for speech are 15-30 dB).
constexpr double kMinRangeDb = 6.0;
/// The configured on/off margins are capped at this fraction of the local dynamic range
/// (peak - floor): on a 15 dB range "on" becomes 7.5 dB above the floor instead of 12.
constexpr double kMaxMarginRangeFraction = 0.5;
/// Energy smoothing before thresholding: median over this many frames (3 = 30 ms at 10 ms).
constexpr std::size_t kMedianFrames = 3;

float percentile(std::vector<float> v, double q) {
  if (v.empty()) return audio::kEnergyFloorDb;
  const auto k = static_cast<std::size_t>(q * double(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

std::vector<float> median3(const std::vector<float>& x) {
  std::vector<float> y(x);
  const std::size_t h = kMedianFrames / 2;
  for (std::size_t i = h; i + h < x.size(); ++i) {
    float a = x[i - 1], b = x[i], c = x[i + 1];
    y[i] = std::max(std::min(a, b), std::min(std::max(a, b), c));
  }
  return y;
}

/// The energy track islands are found on. Speech band (80-1000 Hz plus 2500-8000 Hz, power
/// sum) or full band, whichever has the larger dynamic range (p98 - p10): the speech band leaves
/// out rumble that survives the high-pass and mid-band hum, the full band keeps a recording
/// whose noise sits in the speech band no worse than before.
std::vector<float> islandTrack(const audio::Features& f) {
  std::vector<float> band(f.size());
  for (std::size_t t = 0; t < f.size(); ++t) {
    const double p = std::pow(10.0, f.lowBandDb[t] / 10.0) + std::pow(10.0, f.highBandDb[t] / 10.0);
    band[t] = float(std::max(audio::kEnergyFloorDb, 10.0 * std::log10(p + 1e-30)));
  }
  const float rangeBand = percentile(band, kPeakPercentile) - percentile(band, kFloorPercentile);
  const float rangeFull = percentile(f.energyDb, kPeakPercentile) - percentile(f.energyDb, kFloorPercentile);
  return rangeBand >= rangeFull ? band : f.energyDb;
}

}  // namespace

float estimateNoiseFloorDb(const audio::Features& features) {
  return percentile(features.energyDb, kFloorPercentile);
}

std::string noSpeechReason(const audio::Signal& signal, double startSec, double endSec) {
  constexpr double kClippedShare = 0.01;
  const double clipped = audio::fullScaleShare(signal, startSec, endSec);
  if (clipped >= kClippedShare) {
    return " (" + std::to_string(int(std::lround(clipped * 100.0))) +
           "% of its samples are at full scale: the recording is clipped); export it again at a "
           "lower level";
  }
  return " (the recording is silent or only steady noise); check the file and its recording level";
}

std::vector<SpeechIsland> findSpeechIslands(const audio::Signal& signal,
                                            const SegmenterOptions& options) {
  return findSpeechIslands(audio::analyze(signal, options.features), options);
}

std::vector<SpeechIsland> findSpeechIslands(const audio::Features& f,
                                            const SegmenterOptions& options) {
  std::vector<SpeechIsland> islands;
  const std::size_t n = f.size();
  if (n == 0) return islands;
  const std::vector<float> e = median3(options.lowSnr ? islandTrack(f) : f.energyDb);
  const float globalFloor = percentile(e, kFloorPercentile);
  const float peak = percentile(e, kPeakPercentile);
  const float range = peak - globalFloor;
  // Nothing rises above the floor by the "on" margin: no speech (digital silence, hum only).
  if (range < (options.lowSnr ? kMinRangeDb : options.onDbAboveFloor)) return islands;

  // Adaptive floor: low percentile in a sliding window, interpolated between steps.
  const auto win = std::max<std::size_t>(1, std::size_t(kLocalFloorWindowSec / f.hopSec));
  const auto step = std::max<std::size_t>(1, std::size_t(kLocalFloorStepSec / f.hopSec));
  std::vector<float> floorAt(n, globalFloor);
  {
    std::vector<std::pair<std::size_t, float>> knots;
    for (std::size_t c = 0; c < n; c += step) {
      const std::size_t lo = c > win / 2 ? c - win / 2 : 0;
      const std::size_t hi = std::min(n, c + win / 2 + 1);
      std::vector<float> part(e.begin() + std::ptrdiff_t(lo), e.begin() + std::ptrdiff_t(hi));
      float local = percentile(std::move(part), kFloorPercentile);
      local = std::min(local, float(globalFloor + kMaxLocalFloorRiseDb));
      knots.emplace_back(c, local);
    }
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t k = std::min(knots.size() - 1, i / step);
      if (k + 1 < knots.size()) {
        const double a = double(i - knots[k].first) / double(knots[k + 1].first - knots[k].first);
        floorAt[i] = float((1 - a) * knots[k].second + a * knots[k + 1].second);
      } else {
        floorAt[i] = knots[k].second;
      }
    }
  }
  const float peakFloor = float(peak - options.maxDbBelowPeak);
  // Margins above the local floor: the configured dB margins, but never more than a fixed share
  // of the local dynamic range, so that a quiet, noisy recording (a 15 dB range: a cold speaker
  // over room noise) still has speech above "on"; and at least the range fraction, so that a
  // clean studio recording (60 dB range) does not count breaths and reverb tails.
  // Both margins shrink by the same factor, which keeps the hysteresis (on - off) in proportion.
  auto margin = [&](std::size_t i, double configuredDb, double fraction) {
    const double localRange = std::max(0.0, double(peak - floorAt[i]));
    const double shrink = !options.lowSnr ? 1.0
                                          : std::min(1.0, kMaxMarginRangeFraction * localRange /
                                                              std::max(1e-6, options.onDbAboveFloor));
    return floorAt[i] + float(std::max(configuredDb * shrink, fraction * localRange));
  };
  auto onThreshold = [&](std::size_t i) {
    return std::max(margin(i, options.onDbAboveFloor, kOnRangeFraction), peakFloor);
  };
  auto offThreshold = [&](std::size_t i) {
    return std::max(margin(i, options.offDbAboveFloor, kOffRangeFraction), peakFloor);
  };

  // Hysteresis: a run starts where energy exceeds "on" and extends both ways while above "off".
  std::vector<char> speech(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (e[i] < onThreshold(i) || speech[i]) continue;
    std::size_t a = i, b = i;
    while (a > 0 && !speech[a - 1] && e[a - 1] >= offThreshold(a - 1)) --a;
    while (b + 1 < n && e[b + 1] >= offThreshold(b + 1)) ++b;
    for (std::size_t k = a; k <= b; ++k) speech[k] = 1;
    i = b;
  }
  // Runs -> islands in seconds (frame i spans its centre ± hop/2).
  std::vector<SpeechIsland> raw;
  for (std::size_t i = 0; i < n;) {
    if (!speech[i]) {
      ++i;
      continue;
    }
    std::size_t j = i;
    float pk = e[i];
    while (j < n && speech[j]) pk = std::max(pk, e[j++]);
    SpeechIsland isl;
    isl.startSec = f.timeSec(i) - f.hopSec / 2;
    isl.endSec = f.timeSec(j - 1) + f.hopSec / 2;
    isl.peakDb = pk;
    raw.push_back(isl);
    i = j;
  }
  // Merge islands separated by less than the minimum pause, then drop too-short ones.
  const double minPause = options.minPauseMs / 1000.0;
  for (const auto& isl : raw) {
    if (!islands.empty() && isl.startSec - islands.back().endSec < minPause) {
      islands.back().endSec = isl.endSec;
      islands.back().peakDb = std::max(islands.back().peakDb, isl.peakDb);
    } else {
      islands.push_back(isl);
    }
  }
  const double minSpeech = options.minSpeechMs / 1000.0;
  std::erase_if(islands, [&](const SpeechIsland& s) { return s.durationSec() < minSpeech; });
  const double pad = options.padMs / 1000.0;
  const double lo = f.startSec;
  const double hi = f.startSec + double(n - 1) * f.hopSec + f.frameSec;
  for (std::size_t k = 0; k < islands.size(); ++k) {
    const double prevEnd = k > 0 ? islands[k - 1].endSec : lo;
    islands[k].startSec = std::max({lo, prevEnd, islands[k].startSec - pad});
    const double nextStart = k + 1 < islands.size() ? islands[k + 1].startSec : hi;
    islands[k].endSec = std::min({hi, nextStart - pad, islands[k].endSec + pad});
    islands[k].endSec = std::max(islands[k].endSec, islands[k].startSec);
  }
  return islands;
}

}  // namespace speaku2::align
