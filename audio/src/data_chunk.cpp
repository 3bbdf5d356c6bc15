// WAV/AIFF chunk walk for the declared size of the sample data; see data_chunk.hpp.
// RIFF: Microsoft/IBM "Multimedia Programming Interface and Data Specifications 1.0" (1991);
// AIFF: Apple "Audio Interchange File Format 1.3" (1989), AIFF-C draft (1991).
// Ogg: RFC 3533, "The Ogg Encapsulation Format Version 0" (2003), section 6.
#include "data_chunk.hpp"

#include <algorithm>
#include <array>
#include <fstream>
#include <map>
#include <optional>
#include <string>

namespace speaku2::audio::detail {
namespace {

std::uint32_t u32(const unsigned char* p, bool bigEndian) {
  return bigEndian ? (std::uint32_t(p[0]) << 24 | std::uint32_t(p[1]) << 16 | std::uint32_t(p[2]) << 8 | p[3])
                   : (std::uint32_t(p[3]) << 24 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[1]) << 8 | p[0]);
}

std::uint16_t u16(const unsigned char* p, bool bigEndian) {
  return bigEndian ? std::uint16_t(p[0] << 8 | p[1]) : std::uint16_t(p[1] << 8 | p[0]);
}

/// Chunks larger than this are not read into memory (fmt and COMM are 16-40 bytes).
constexpr std::uint32_t kMaxFormatChunkBytes = 4096;
/// A file with more chunks than this before its data is not one worth walking further.
constexpr int kMaxChunks = 1000;

}  // namespace

std::optional<DataChunk> shortDataChunk(const std::filesystem::path& path, int sampleRateHz) {
  std::error_code ec;
  const std::uint64_t fileBytes = std::filesystem::file_size(path, ec);
  if (ec) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  std::array<unsigned char, 12> head{};
  if (!in.read(reinterpret_cast<char*>(head.data()), head.size())) return std::nullopt;
  const std::string riff(reinterpret_cast<const char*>(head.data()), 4);
  const std::string form(reinterpret_cast<const char*>(head.data()) + 8, 4);
  const bool wav = (riff == "RIFF" || riff == "RIFX") && form == "WAVE";
  const bool aiff = riff == "FORM" && (form == "AIFF" || form == "AIFC");
  if (!wav && !aiff) return std::nullopt;
  const bool bigEndian = riff != "RIFF";

  double bytesPerSec = 0.0;
  std::uint64_t pos = 12;
  for (int n = 0; n < kMaxChunks && pos + 8 <= fileBytes; ++n) {
    std::array<unsigned char, 8> chunk{};
    in.seekg(std::streamoff(pos));
    if (!in.read(reinterpret_cast<char*>(chunk.data()), chunk.size())) return std::nullopt;
    const std::string id(reinterpret_cast<const char*>(chunk.data()), 4);
    const std::uint32_t size = u32(chunk.data() + 4, bigEndian);
    const std::uint64_t body = pos + 8;
    if ((wav && id == "fmt ") || (aiff && id == "COMM")) {
      if (size > kMaxFormatChunkBytes) return std::nullopt;
      std::string bytes(size, '\0');
      if (!in.read(bytes.data(), std::streamsize(size))) return std::nullopt;
      const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
      if (wav && size >= 16) {
        bytesPerSec = u32(b + 8, bigEndian);  // nAvgBytesPerSec
      } else if (aiff && size >= 18) {
        // COMM: numChannels(2) numSampleFrames(4) sampleSize(2) sampleRate(10); the rate is
        // libsndfile's (it parses the 80-bit float).
        const int channels = u16(b, true);
        const int sampleBits = u16(b + 6, true);
        if (channels <= 0 || sampleBits <= 0) return std::nullopt;
        if (form == "AIFC") {
          // Only uncompressed AIFF-C has a fixed number of bytes per frame.
          const std::string compression = size >= 22 ? bytes.substr(18, 4) : "";
          if (compression != "NONE" && compression != "sowt" && compression != "twos") return std::nullopt;
        }
        bytesPerSec = double(sampleRateHz) * channels * ((sampleBits + 7) / 8);
      }
    } else if ((wav && id == "data") || (aiff && id == "SSND")) {
      // SSND's body starts with offset(4) and blockSize(4) before the samples.
      const std::uint64_t headerBytes = aiff ? 8 : 0;
      if (size == 0 || size >= kPlaceholderBytes || size < headerBytes || bytesPerSec <= 0) {
        return std::nullopt;
      }
      const std::uint64_t declared = size - headerBytes;
      const std::uint64_t start = body + headerBytes;
      const std::uint64_t present = fileBytes > start ? std::min(fileBytes - start, declared) : 0;
      if (present >= declared) return std::nullopt;
      return DataChunk{declared, present, bytesPerSec};
    }
    // Chunks are padded to an even size (both specifications).
    pos = body + size + (size & 1u);
  }
  return std::nullopt;
}

std::optional<double> oggCutShortAfterSec(const std::filesystem::path& path, int sampleRateHz) {
  std::error_code ec;
  const std::uint64_t fileBytes = std::filesystem::file_size(path, ec);
  if (ec || sampleRateHz <= 0) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  // Page header: "OggS", version 0, header type flags,
  // granule position (8, little-endian; all ones: no packet ends on this page), serial
  // number (4), page sequence (4), CRC (4), page segments (1), then that many lacing values,
  // whose sum is the body's size.
  constexpr std::uint64_t kHeaderBytes = 27;
  constexpr std::uint64_t kNoGranule = ~std::uint64_t(0);
  static const std::string kCapture = "OggS";
  std::map<std::uint32_t, std::uint64_t> lastGranule;  // per logical stream
  std::uint64_t pos = 0;
  double rate = sampleRateHz;
  bool cut = false;
  while (pos < fileBytes) {
    std::array<unsigned char, kHeaderBytes> h{};
    const auto avail = std::size_t(std::min<std::uint64_t>(kHeaderBytes, fileBytes - pos));
    in.seekg(std::streamoff(pos));
    if (!in.read(reinterpret_cast<char*>(h.data()), std::streamsize(avail))) return std::nullopt;
    const std::string capture(reinterpret_cast<const char*>(h.data()), std::min<std::size_t>(avail, 4));
    if (capture != kCapture.substr(0, capture.size())) return std::nullopt;  // not a page: not ours
    if (avail < kHeaderBytes) {  // a header cut in two
      cut = true;
      break;
    }
    if (h[4] != 0) return std::nullopt;
    std::array<unsigned char, 255> lacing{};
    const std::size_t segments = h[26];
    if (pos + kHeaderBytes + segments > fileBytes) {
      cut = true;
      break;
    }
    if (!in.read(reinterpret_cast<char*>(lacing.data()), std::streamsize(segments))) return std::nullopt;
    std::uint64_t body = 0;
    for (std::size_t i = 0; i < segments; ++i) body += lacing[i];
    const std::uint64_t end = pos + kHeaderBytes + segments + body;
    if (end > fileBytes) {  // the page's body is cut
      cut = true;
      break;
    }
    if (pos == 0) {  // the first packet says the codec: Opus counts granules at 48 kHz
      std::array<char, 8> id{};
      if (in.read(id.data(), id.size()) && std::string(id.data(), id.size()) == "OpusHead") rate = 48000.0;
    }
    const std::uint32_t serial = u32(h.data() + 14, false);
    std::uint64_t g = 0;
    for (int i = 7; i >= 0; --i) g = g << 8 | h[6 + std::size_t(i)];
    if (g != kNoGranule) lastGranule[serial] = std::max(lastGranule[serial], g);
    pos = end;
  }
  // Only a page cut in two says the copy stopped early: a stream that merely lacks its
  // end-of-stream flag may come from a writer that never sets it (a live recording's dump) and
  // plays to its end, and a page cut exactly at its boundary is too rare to tell from that.
  if (!cut) return std::nullopt;
  // Chained streams (one after another) add up; each starts at granule 0.
  std::uint64_t total = 0;
  for (const auto& [serial, g] : lastGranule) total += g;
  return double(total) / rate;
}

}  // namespace speaku2::audio::detail
