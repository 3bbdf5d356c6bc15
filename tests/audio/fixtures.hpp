#pragma once
// Test fixtures for the audio suite: signals synthesised with fixed seeds and audio files written
// with libsndfile itself (no committed binaries), in a per-test temporary folder.
#include <sndfile.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "scratch_dir.hpp"

namespace speaku2::audio::test {

/// A fresh, empty folder under the system temp dir, removed when the object goes: the shared
/// ScratchDir, with `dir / "name"` a path (the audio calls take paths).
class TempDir : public speaku2::test::ScratchDir {
 public:
  using ScratchDir::ScratchDir;
  std::filesystem::path operator/(const std::string& name) const { return path() / name; }
};

/// A·sin(2π·f·n/rate + phase), n = 0..count-1.
inline std::vector<float> sine(double freqHz, int rateHz, std::size_t count, double amplitude = 0.5,
                               double phase = 0.0) {
  std::vector<float> out(count);
  for (std::size_t n = 0; n < count; ++n) {
    out[n] = float(amplitude * std::sin(2.0 * std::numbers::pi * freqHz * double(n) / rateHz + phase));
  }
  return out;
}

/// Gaussian white noise with standard deviation sigma, from a fixed seed.
inline std::vector<float> noise(std::size_t count, double sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> dist(0.0f, float(sigma));
  std::vector<float> out(count);
  for (auto& v : out) v = dist(rng);
  return out;
}

struct SndfileCloser {
  void operator()(SNDFILE* f) const { sf_close(f); }
};

/// Writes interleaved float samples (channels per frame) with libsndfile in `format`
/// (e.g. SF_FORMAT_WAV | SF_FORMAT_PCM_24). Throws std::runtime_error when libsndfile refuses.
inline void writeAudio(const std::filesystem::path& path, const std::vector<float>& interleaved,
                       int rateHz, int channels, int format) {
  SF_INFO info{};
  info.samplerate = rateHz;
  info.channels = channels;
  info.format = format;
  if (!sf_format_check(&info)) throw std::runtime_error("sf_format_check failed for " + path.string());
  std::unique_ptr<SNDFILE, SndfileCloser> f(sf_open(path.string().c_str(), SFM_WRITE, &info));
  if (!f) throw std::runtime_error("sf_open(write) " + path.string() + ": " + sf_strerror(nullptr));
  const auto frames = sf_count_t(interleaved.size() / std::size_t(channels));
  if (frames > 0 && sf_writef_float(f.get(), interleaved.data(), frames) != frames) {
    throw std::runtime_error("sf_writef_float " + path.string() + ": " + sf_strerror(f.get()));
  }
}

/// Mono convenience: 16-bit PCM WAV unless told otherwise.
inline void writeMono(const std::filesystem::path& path, const std::vector<float>& samples, int rateHz,
                      int format = SF_FORMAT_WAV | SF_FORMAT_PCM_16) {
  writeAudio(path, samples, rateHz, 1, format);
}

/// Root mean square of samples [first, last).
inline double rms(const std::vector<float>& x, std::size_t first = 0, std::size_t last = SIZE_MAX) {
  last = std::min(last, x.size());
  double s = 0.0;
  for (std::size_t i = first; i < last; ++i) s += double(x[i]) * x[i];
  return last > first ? std::sqrt(s / double(last - first)) : 0.0;
}

}  // namespace speaku2::audio::test
