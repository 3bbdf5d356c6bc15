// Speed of the audio front end: loadAudio (libsndfile read, downmix, libsoxr to 16 kHz) and
// analyze (KissFFT features at 100 frames/s) on a generated recording, median of N runs.
//
//   cmake --build build --target audio_load && build/bench/audio_load [--minutes 10]
//       [--rate 44100] [--channels 2] [--runs 5]
//
// Prints the medians in seconds, as a multiple of real time, and the peak resident set.
#include <sndfile.h>
#include <sys/resource.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numbers>
#include <random>
#include <vector>

#include "speaku2/audio/features.hpp"
#include "speaku2/audio/signal.hpp"

namespace {

struct SndfileCloser {
  void operator()(SNDFILE* f) const { sf_close(f); }
};

/// Speech-like test content: a 140 Hz pulse-ish tone with noise, gated on and off every
/// 0.4 s, so the analysis sees both speech-like and silent frames.
void writeRecording(const std::filesystem::path& path, double minutes, int rate, int channels) {
  SF_INFO info{};
  info.samplerate = rate;
  info.channels = channels;
  info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
  std::unique_ptr<SNDFILE, SndfileCloser> f(sf_open(path.string().c_str(), SFM_WRITE, &info));
  if (!f) throw std::runtime_error(std::string("cannot write ") + path.string() + ": " + sf_strerror(nullptr));
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.0f, 0.02f);
  const auto total = static_cast<std::int64_t>(minutes * 60.0 * rate);
  std::vector<float> block(std::size_t(rate) * std::size_t(channels));
  for (std::int64_t done = 0; done < total;) {
    const auto n = std::min<std::int64_t>(rate, total - done);
    for (std::int64_t i = 0; i < n; ++i) {
      const double t = double(done + i) / rate;
      const bool on = std::fmod(t, 0.8) < 0.4;
      const float v = on ? float(0.3 * std::sin(2 * std::numbers::pi * 140.0 * t) +
                                 0.1 * std::sin(2 * std::numbers::pi * 700.0 * t)) + noise(rng)
                         : 0.1f * noise(rng);
      for (int c = 0; c < channels; ++c) block[std::size_t(i * channels + c)] = v;
    }
    sf_writef_float(f.get(), block.data(), n);
    done += n;
  }
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : (v[v.size() / 2 - 1] + v[v.size() / 2]) / 2;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Median speed of loadAudio + analyze on a generated recording"};
  double minutes = 10.0;
  int rate = 44100, channels = 2, runs = 5;
  app.add_option("--minutes", minutes, "Length of the generated recording")->capture_default_str();
  app.add_option("--rate", rate, "Its sample rate, Hz")->capture_default_str();
  app.add_option("--channels", channels, "Its channels")->capture_default_str();
  app.add_option("--runs", runs, "Timed runs (the median is reported)")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  std::random_device rd;
  const auto dir = std::filesystem::temp_directory_path() / ("speaku2-bench-" + std::to_string(getpid()) + "-" + std::to_string(rd()));
  std::filesystem::create_directories(dir);
  const auto path = dir / "bench.wav";
  writeRecording(path, minutes, rate, channels);

  std::vector<double> loadSec, analyzeSec;
  for (int r = 0; r < runs; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto signal = speaku2::audio::loadAudio(path);
    const auto t1 = std::chrono::steady_clock::now();
    const auto features = speaku2::audio::analyze(signal);
    const auto t2 = std::chrono::steady_clock::now();
    if (features.size() == 0) return 1;
    loadSec.push_back(std::chrono::duration<double>(t1 - t0).count());
    analyzeSec.push_back(std::chrono::duration<double>(t2 - t1).count());
  }
  std::filesystem::remove_all(dir);
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  const double audioSec = minutes * 60.0;
  std::printf("recording: %.1f min, %d Hz, %d ch, 16-bit WAV; %d runs\n", minutes, rate, channels, runs);
  std::printf("loadAudio (read, downmix, soxr to 16 kHz): median %.3f s = %.0fx real time\n", median(loadSec),
              audioSec / median(loadSec));
  std::printf("analyze (KissFFT features, 100 frames/s):  median %.3f s = %.0fx real time\n", median(analyzeSec),
              audioSec / median(analyzeSec));
  std::printf("peak RSS: %.1f MiB (the 16 kHz float signal alone is %.1f MiB)\n", double(ru.ru_maxrss) / 1024.0,
              audioSec * speaku2::audio::kAnalysisRateHz * 4 / 1048576.0);
  return 0;
}
