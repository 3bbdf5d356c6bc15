// WAV/AIFF chunk walk for the declared size of the sample data; see data_chunk.hpp.
// RIFF: Microsoft/IBM "Multimedia Programming Interface and Data Specifications 1.0" (1991);
// AIFF: Apple "Audio Interchange File Format 1.3" (1989), AIFF-C draft (1991).
#include "data_chunk.hpp"

#include <algorithm>
#include <array>
#include <fstream>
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

}  // namespace speaku2::audio::detail
