// Reading audio with libsndfile, downmixing to mono and resampling with libsoxr, in blocks.
#include "speaku2/audio/signal.hpp"

#include "speaku2/audio/features.hpp"

#include <sndfile.h>
#include <soxr.h>
#include <sys/mman.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <array>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <system_error>
#include <utility>

#include "data_chunk.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/text.hpp"

namespace speaku2::audio {
namespace {

/// Frames read from the file per block: bounds memory to a few hundred kB whatever the length
/// (16384 frames of 8 channels of float = 512 kB), and about one progress report per second.
constexpr sf_count_t kBlockFrames = 16384;
/// libsoxr's "high quality" recipe (soxr.h): 20-bit precision (~120 dB stop band), flat to
/// 91.3 % of the output Nyquist frequency (7.3 kHz at 16 kHz), linear phase with the filter
/// delay removed, so times in the resampled signal equal times in the file.
constexpr unsigned long kSoxrRecipe = SOXR_HQ;

/// Samples missing from the end of a file up to this much are not an error: it is under the
/// shortest syllable (about 0.1 s), so nothing a mouth shows is lost, and it absorbs a writer
/// whose declared size is off by a header's worth of bytes and a lossy codec's padding (MP3's
/// encoder delay and padding together stay under 0.06 s).
constexpr double kCutShortToleranceSec = 0.1;
/// Sample rates a recording can have (a damaged header gives 1 Hz or 2 GHz).
constexpr int kMinSampleRateHz = 4000;
constexpr int kMaxSampleRateHz = 768000;

InputError cutShort(const std::filesystem::path& path, double declaredSec, double presentSec) {
  return InputError("audio: " + path.string() + ": the file is cut short: its header declares " +
                    core::fixedDecimals(declaredSec, 2) + " s but the data holds " +
                    core::fixedDecimals(presentSec, 2) + " s; re-export or copy the file again");
}

struct SndfileCloser {
  void operator()(SNDFILE* f) const { sf_close(f); }
};
using SndfilePtr = std::unique_ptr<SNDFILE, SndfileCloser>;

struct SoxrDeleter {
  void operator()(soxr_t s) const { soxr_delete(s); }
};
using SoxrPtr = std::unique_ptr<std::remove_pointer_t<soxr_t>, SoxrDeleter>;

/// The first bytes of common container formats: a file that starts like one but that
/// libsndfile cannot open is damaged (usually a truncated header), not "not audio".
bool looksLikeAudioContainer(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::array<char, 4> magic{};
  in.read(magic.data(), magic.size());
  if (in.gcount() < 4) return false;
  const std::string m(magic.data(), 4);
  return m == "RIFF" || m == "RIFX" || m == "RF64" || m == "FORM" || m == "fLaC" ||
         m == "OggS" || m == ".snd" || m == "caff";
}

std::string formatName(int format) {
  SF_FORMAT_INFO info{};
  std::string major = "unknown";
  std::string sub = "unknown";
  info.format = format & SF_FORMAT_TYPEMASK;
  if (sf_command(nullptr, SFC_GET_FORMAT_INFO, &info, sizeof(info)) == 0 && info.name) {
    major = info.name;
  }
  SF_FORMAT_INFO subInfo{};
  subInfo.format = format & SF_FORMAT_SUBMASK;
  if (sf_command(nullptr, SFC_GET_FORMAT_INFO, &subInfo, sizeof(subInfo)) == 0 && subInfo.name) {
    sub = subInfo.name;
  }
  return major + " " + sub;
}

/// Antiphase check: the channels' mean square must exceed -60 dBFS (not a silent file), and the
/// mono mix must lie 20 dB or more below it (a real stereo take loses at most a few dB).
constexpr double kAntiphaseMinLevel = 1e-6;
/// The most samples reserved up front from a header's length: 24 hours at the 16 kHz analysis rate.
constexpr double kMaxReservedSamples = 24.0 * 3600.0 * 16000.0;
constexpr double kAntiphaseCancelRatio = 0.01;

SndfilePtr openChecked(const std::filesystem::path& path, SF_INFO& info) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    // A symbolic link loop (ELOOP) or a folder that cannot be entered is not a missing file.
    if (ec && ec != std::errc::no_such_file_or_directory) {
      throw InputError("audio: " + path.string() + ": cannot be opened: " + ec.message() +
                       "; check the path (and any symbolic links on it)");
    }
    if (std::filesystem::is_symlink(std::filesystem::symlink_status(path, ec))) {
      throw InputError("audio: " + path.string() + ": is a symbolic link to " +
                       std::filesystem::read_symlink(path, ec).string() + ", which does not exist; fix the link");
    }
    throw InputError("audio: " + path.string() +
                     ": file not found; check the path of the recording");
  }
  if (std::filesystem::is_directory(path, ec)) {
    throw InputError("audio: " + path.string() + ": is a folder, not an audio file");
  }
  if (!std::filesystem::is_regular_file(path, ec)) {  // a pipe would block the read forever
    throw InputError("audio: " + path.string() +
                     ": is not a regular file (a pipe or a device); save the recording to a file first");
  }
  // /proc and /sys files report 0 bytes but are not empty: not recordings either.
  char firstByte = 0;
  if (std::filesystem::file_size(path, ec) == 0 && !ec && !std::ifstream(path, std::ios::binary).get(firstByte)) {
    throw InputError("audio: " + path.string() +
                     ": the file is empty (0 bytes); export or copy the recording again");
  }
  info = SF_INFO{};
  SndfilePtr file(sf_open(path.string().c_str(), SFM_READ, &info));
  if (!file) {
    const std::string why = sf_strerror(nullptr);
    if (looksLikeAudioContainer(path)) {
      throw InputError("audio: " + path.string() +
                       ": truncated or damaged header (libsndfile: " + why +
                       "); re-export the recording as WAV or FLAC");
    }
    throw InputError("audio: " + path.string() + ": not an audio file libsndfile can read (" +
                     why + "); give a WAV, FLAC or OGG recording");
  }
  if (info.channels <= 0 || info.samplerate <= 0) {
    throw InputError("audio: " + path.string() + ": header gives " +
                     std::to_string(info.channels) + " channels at " +
                     std::to_string(info.samplerate) + " Hz; re-export the recording");
  }
  // Below telephone rates a header is damaged rather than the speech (and resampling 1 Hz up to
  // 16 kHz would allocate 16,000 samples per stored one); above 768 kHz no recorder writes.
  if (info.samplerate < kMinSampleRateHz || info.samplerate > kMaxSampleRateHz) {
    throw InputError("audio: " + path.string() + ": header gives a sample rate of " +
                     std::to_string(info.samplerate) + " Hz, outside the " +
                     std::to_string(kMinSampleRateHz) + "-" + std::to_string(kMaxSampleRateHz) +
                     " Hz of any speech recording; the header may be damaged: re-export the recording");
  }
  // libsndfile reads a data chunk that runs past the end of the file as a shorter recording;
  // only the header tells that the rest is missing.
  if (const auto cut = detail::shortDataChunk(path, info.samplerate);
      cut && cut->declaredSec() - cut->presentSec() > kCutShortToleranceSec) {
    throw cutShort(path, cut->declaredSec(), cut->presentSec());
  }
  if ((info.format & SF_FORMAT_TYPEMASK) == SF_FORMAT_OGG) {
    if (const auto after = detail::oggCutShortAfterSec(path, info.samplerate)) {
      throw InputError("audio: " + path.string() + ": the file is cut short: its Ogg stream stops " +
                       "before its last page, after " + core::fixedDecimals(*after, 2) +
                       " s; re-export or copy the file again");
    }
  }
  if (info.frames <= 0) {
    throw InputError("audio: " + path.string() +
                     ": contains no samples (0 frames); record or export the dialogue again");
  }
  return file;
}

AudioInfo toInfo(const std::filesystem::path& path, const SF_INFO& info) {
  AudioInfo out;
  out.path = path;
  out.sampleRateHz = info.samplerate;
  out.channels = info.channels;
  out.frames = info.frames;
  out.format = formatName(info.format);
  return out;
}

}  // namespace

void prefault(void* data, std::size_t bytes) {
#if defined(MADV_POPULATE_WRITE)
  const std::uintptr_t page = 4096;
  const auto begin = (reinterpret_cast<std::uintptr_t>(data) + page - 1) & ~(page - 1);
  const auto end = (reinterpret_cast<std::uintptr_t>(data) + bytes) & ~(page - 1);
  if (end > begin) (void)::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_POPULATE_WRITE);
#else
  (void)data;
  (void)bytes;
#endif
}

AudioInfo probeAudio(const std::filesystem::path& path) {
  SF_INFO info{};
  SndfilePtr file = openChecked(path, info);
  return toInfo(path, info);
}

Signal loadAudio(const std::filesystem::path& path, int targetRateHz, const LoadProgress& onProgress) {
  if (targetRateHz <= 0) {
    throw InvalidArgument("audio: target sample rate must be positive, got " +
                          std::to_string(targetRateHz) + " Hz");
  }
  SF_INFO info{};
  SndfilePtr file = openChecked(path, info);
  Signal signal;
  signal.sampleRateHz = targetRateHz;
  signal.source = toInfo(path, info);
  // Float reads are normalised to [-1, 1] whatever the file's sample format.
  sf_command(file.get(), SFC_SET_NORM_FLOAT, nullptr, SF_TRUE);

  const bool resample = info.samplerate != targetRateHz;
  const double ratio = double(targetRateHz) / double(info.samplerate);
  SoxrPtr soxr;
  if (resample) {
    soxr_error_t err = nullptr;
    const soxr_io_spec_t io = soxr_io_spec(SOXR_FLOAT32_I, SOXR_FLOAT32_I);
    const soxr_quality_spec_t quality = soxr_quality_spec(kSoxrRecipe, 0);
    soxr.reset(soxr_create(info.samplerate, targetRateHz, 1, &err, &io, &quality, nullptr));
    if (!soxr || err) {
      throw Error("audio: " + path.string() + ": cannot set up resampling from " +
                  std::to_string(info.samplerate) + " Hz: " + (err ? err : "unknown"));
    }
  }
  // One allocation for the whole output (no doubling as it grows). A header promising an
  // absurd length only loses the reservation; the samples that exist are still read.
  // An unknown length (SF_COUNT_MAX, a streamed FLAC) or one beyond any recording is not
  // reserved: its size did not fit a size_t (undefined behaviour, found by fuzz_wav). Nor more
  // than the file's bytes can hold as 8-bit PCM (a 100-byte file declaring 10^9 frames
  // reserved 4 GB); a compressed file's rest grows as it is read.
  std::error_code sizeEc;
  const double fileBytes = double(std::filesystem::file_size(path, sizeEc));
  const double declared = std::min(double(info.frames), sizeEc ? 0.0 : fileBytes) * ratio;
  try {
    if (info.frames != SF_COUNT_MAX && declared < kMaxReservedSamples) {
      signal.samples.reserve(static_cast<std::size_t>(declared) + 64);
      prefault(signal.samples.data(), signal.samples.capacity() * sizeof(float));
    }
  } catch (const std::exception&) {
    signal.samples.shrink_to_fit();
  }

  const int channels = info.channels;
  std::vector<float> interleaved(static_cast<std::size_t>(kBlockFrames) * channels);
  std::vector<float> mono(static_cast<std::size_t>(kBlockFrames));
  std::vector<float> resampled(static_cast<std::size_t>(double(kBlockFrames) * ratio) + 256);

  auto pushResampled = [&](const float* in, std::size_t n, bool last) {
    for (;;) {
      std::size_t used = 0;
      std::size_t made = 0;
      soxr_error_t err = soxr_process(soxr.get(), in, last && n == 0 ? 0 : n, &used,
                                      resampled.data(), resampled.size(), &made);
      if (err) {
        throw Error("audio: " + path.string() + ": resampling failed: " + err);
      }
      signal.samples.insert(signal.samples.end(), resampled.begin(),
                            resampled.begin() + static_cast<std::ptrdiff_t>(made));
      in += used;
      n -= used;
      if (n > 0) continue;
      if (!last || made == 0) break;
    }
  };

  std::int64_t readTotal = 0;
  std::int64_t notNumbers = 0;   // NaN or infinite samples (float WAVs only)
  std::int64_t firstNotNumber = 0;
  double channelEnergy = 0.0;  // mean square over the channels, to tell antiphase from silence
  double monoEnergy = 0.0;
  for (;;) {
    const sf_count_t got = sf_readf_float(file.get(), interleaved.data(), kBlockFrames);
    if (got <= 0) break;
    if (channels == 1) {
      // The loop below for one channel, without the channel energies (only the antiphase check
      // of two or more channels reads them): 0.0f + v is the sum (it turns -0 into +0).
      for (sf_count_t i = 0; i < got; ++i) {
        float sum = 0.0f + interleaved[std::size_t(i)];
        if (!std::isfinite(sum)) {
          if (notNumbers++ == 0) firstNotNumber = readTotal + i;
          sum = 0.0f;
        }
        mono[std::size_t(i)] = std::clamp(sum, -1.0f, 1.0f);
      }
    }
    for (sf_count_t i = 0; channels > 1 && i < got; ++i) {
      float sum = 0.0f;
      for (int c = 0; c < channels; ++c) {
        const float v = interleaved[std::size_t(i * channels + c)];
        sum += v;
        if (std::isfinite(v)) channelEnergy += double(v) * v / channels;
      }
      if (std::isfinite(sum)) monoEnergy += double(sum) * sum / (double(channels) * channels);
      if (!std::isfinite(sum)) {
        if (notNumbers++ == 0) firstNotNumber = readTotal + i;
        sum = 0.0f;
      }
      mono[std::size_t(i)] = std::clamp(sum / float(channels), -1.0f, 1.0f);
    }
    readTotal += got;
    if (resample) {
      pushResampled(mono.data(), std::size_t(got), false);
    } else {
      signal.samples.insert(signal.samples.end(), mono.begin(), mono.begin() + got);
    }
    if (onProgress) onProgress(std::min(1.0, double(readTotal) / double(info.frames)));
  }
  // A FLAC or AIFF whose header states the length but whose samples stop early (SF_COUNT_MAX:
  // the length is unknown, as in a FLAC streamed to a pipe).
  if (info.frames != SF_COUNT_MAX &&
      double(info.frames - readTotal) / info.samplerate > kCutShortToleranceSec) {
    throw cutShort(path, double(info.frames) / info.samplerate, double(readTotal) / info.samplerate);
  }
  if (notNumbers > 0) {
    throw InputError("audio: " + path.string() + ": " + std::to_string(notNumbers) +
                     " samples are not numbers (NaN or infinite), the first at " +
                     core::fixedDecimals(double(firstNotNumber) / info.samplerate, 3) +
                     " s; the file is damaged: re-export the recording");
  }
  // Channels that cancel when mixed to mono (one the other inverted, a wiring or editing
  // mistake): the mix is silence although each channel holds sound. Said so, rather than left to
  // the aligner's "silent or only steady noise".
  if (channels >= 2 && readTotal > 0 && channelEnergy / double(readTotal) > kAntiphaseMinLevel &&
      monoEnergy < kAntiphaseCancelRatio * channelEnergy) {
    throw InputError("audio: " + path.string() + ": its " + std::to_string(channels) +
                     " channels cancel each other when mixed to mono (one is the other inverted, "
                     "antiphase; the mix is " +
                     core::fixedDecimals(monoEnergy > 0 ? -10.0 * std::log10(monoEnergy / channelEnergy) : 99.0, 0) +
                     " dB below the channels): invert one channel, or export one channel as a mono recording");
  }
  if (sf_error(file.get()) != SF_ERR_NO_ERROR) {
    throw InputError("audio: " + path.string() + ": read error after " +
                     std::to_string(readTotal) + " frames (" + sf_strerror(file.get()) +
                     "); the file may be damaged");
  }
  if (resample) pushResampled(nullptr, 0, true);  // flush the filter's tail
  if (readTotal == 0 || signal.samples.empty()) {
    throw InputError("audio: " + path.string() +
                     ": contains no samples (the header promises " +
                     std::to_string(info.frames) + " frames, none could be read); the file " +
                     "is truncated, export it again");
  }
  return signal;
}

double fullScaleShare(const Signal& signal, double startSec, double endSec) {
  const auto n = static_cast<std::int64_t>(signal.samples.size());
  const double rate = double(signal.sampleRateHz);
  const auto a = std::clamp<std::int64_t>(std::llround(std::max(0.0, startSec) * rate), 0, n);
  const auto b = endSec < 0 ? n : std::clamp<std::int64_t>(std::llround(endSec * rate), a, n);
  if (b <= a) return 0.0;
  std::int64_t full = 0;
  for (std::int64_t i = a; i < b; ++i) full += std::fabs(signal.samples[std::size_t(i)]) >= 0.99f;
  return double(full) / double(b - a);
}

std::vector<double> spanLevelsDb(const Signal& signal, const std::vector<TimeSpan>& spans) {
  constexpr double kSilentDb = -120.0;
  // The spans in order of their first sample, over one pass of the filter that keeps only the
  // filtered samples from the current span's start on (no filtered copy of the recording: on a
  // long take its zeroed pages cost more than the filter).
  const std::vector<float>& x = signal.samples;
  const auto n = static_cast<std::int64_t>(x.size());
  const double rate = double(signal.sampleRateHz);
  std::vector<std::pair<std::int64_t, std::int64_t>> range(spans.size());
  for (std::size_t k = 0; k < spans.size(); ++k) {
    const auto a = std::clamp<std::int64_t>(std::llround(std::max(0.0, spans[k].startSec) * rate), 0, n);
    const auto b = std::clamp<std::int64_t>(std::llround(std::max(0.0, spans[k].endSec) * rate), a, n);
    range[k] = {a, b};
  }
  std::vector<std::size_t> order(spans.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t i, std::size_t j) { return range[i].first < range[j].first; });
  HighPass filter(signal.sampleRateHz, kLevelHighPassHz);
  constexpr std::int64_t kDropBatch = 1 << 16;  // erase is O(buffer): drop in batches
  std::vector<float> buf;                        // filtered samples [base, done)
  std::int64_t base = 0, done = 0;
  std::vector<double> out(spans.size());
  for (const std::size_t k : order) {
    const auto [a, b] = range[k];
    if (a - base >= kDropBatch || a >= done) {
      const auto drop = std::min<std::int64_t>(a - base, std::int64_t(buf.size()));
      buf.erase(buf.begin(), buf.begin() + drop);
      base = buf.empty() ? std::max(done, a) : base + drop;
    }
    if (done < b) {
      if (done < base) {
        const std::int64_t to = std::min(b, base);
        filter.run(x.data() + done, nullptr, std::size_t(to - done));
        done = to;
      }
      const std::size_t kept = buf.size();
      buf.resize(kept + std::size_t(b - done));
      filter.run(x.data() + done, buf.data() + kept, std::size_t(b - done));
      done = b;
    }
    double sum = 0.0;
    for (std::int64_t i = a; i < b; ++i) {
      const float v = buf[std::size_t(i - base)];
      sum += double(v) * v;
    }
    const double meanSquare = b > a ? sum / double(b - a) : 0.0;
    out[k] = meanSquare > 0.0 ? std::max(kSilentDb, 10.0 * std::log10(meanSquare)) : kSilentDb;
  }
  return out;
}

}  // namespace speaku2::audio
