#pragma once
// Reading speech recordings: any format libsndfile reads, downmixed to mono and resampled
// (libsoxr) to the analysis rate.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace speaku2::audio {

/// The analysis rate every aligner works at, Hz (PocketSphinx's en-us model is 16 kHz).
inline constexpr int kAnalysisRateHz = 16000;

struct AudioInfo {
  std::filesystem::path path;
  int sampleRateHz = 0;      ///< the file's own rate
  int channels = 0;
  std::int64_t frames = 0;   ///< samples per channel in the file
  std::string format;        ///< e.g. "WAV PCM 16"
  double durationSec() const { return sampleRateHz > 0 ? double(frames) / sampleRateHz : 0.0; }
};

/// Mono samples in [-1, 1] at sampleRateHz.
struct Signal {
  std::vector<float> samples;
  int sampleRateHz = kAnalysisRateHz;
  AudioInfo source;  ///< what the file was before downmix and resampling
  double durationSec() const {
    return sampleRateHz > 0 ? double(samples.size()) / sampleRateHz : 0.0;
  }
};

/// Maps the whole pages of [data, data + bytes) in one call (MADV_POPULATE_WRITE, Linux 5.14
/// on), for a large buffer about to be written: its pages would otherwise fault in one at a
/// time, several microseconds each on a virtual machine (loadAudio's buffer of a recording, a
/// megabyte per half minute at 16 kHz; the energy aligner's bound rows). Nothing happens where
/// it is not supported; the contents are unchanged.
void prefault(void* data, std::size_t bytes);

/// Reads the header only. Throws InputError naming the file: not an audio file, truncated
/// header, zero samples, a WAV or AIFF whose data is more than 0.1 s shorter than its header
/// declares ("the file is cut short: its header declares 8.11 s but the data holds 0.62 s").
AudioInfo probeAudio(const std::filesystem::path& path);

/// Called during loadAudio after every block read (about one second of audio) with the
/// fraction of the file's frames read so far, in [0, 1].
using LoadProgress = std::function<void(double fractionRead)>;

/// Reads, downmixes (mean of the channels, clipped to [-1, 1]) and resamples to `targetRateHz`
/// with libsoxr (HQ), streaming in blocks so memory stays bounded by the output (one hour at
/// 16 kHz is 230 MB of floats). Output length is round(frames · targetRate / fileRate).
/// Throws InputError naming the file for anything probeAudio rejects, a read error or a file
/// whose samples end more than 0.1 s before its header's length (a FLAC cut short), and
/// InvalidArgument for targetRateHz <= 0.
Signal loadAudio(const std::filesystem::path& path, int targetRateHz = kAnalysisRateHz,
                 const LoadProgress& onProgress = {});

/// Share of the samples in [startSec, endSec) (endSec < 0: to the end) at full scale
/// (|x| >= 0.99): a clipped recording has plateaus there, speech recorded well has almost none.
double fullScaleShare(const Signal& signal, double startSec = 0.0, double endSec = -1.0);

/// A stretch of a recording, seconds.
struct TimeSpan {
  double startSec = 0.0;
  double endSec = 0.0;
};

/// The level of each span in dB relative to full scale: 10 log10 of the mean square of the
/// samples above kLevelHighPassHz (room rumble and handling noise do not count), clamped to
/// the signal; -120 for an empty or silent span.
std::vector<double> spanLevelsDb(const Signal& signal, const std::vector<TimeSpan>& spans);

/// The high-pass corner of spanLevelsDb(), Hz: below the lowest voice fundamentals' energy that
/// matters for loudness, above mains hum and rumble.
inline constexpr double kLevelHighPassHz = 80.0;

}  // namespace speaku2::audio
