#pragma once
// What a WAV or AIFF header declares about its sample data (and whether an Ogg file holds the
// end of its streams), read from the file's own bytes:
// libsndfile clamps a data chunk that runs past the end of the file to the bytes that are
// there (a copy cut short reads as a shorter, valid recording), so only the header can say
// that samples are missing.

#include <cstdint>
#include <filesystem>
#include <optional>

namespace speaku2::audio::detail {

struct DataChunk {
  std::uint64_t declaredBytes = 0;  ///< the sample data's size as the header gives it
  std::uint64_t presentBytes = 0;   ///< the bytes of it the file holds, <= declaredBytes
  double bytesPerSec = 0.0;         ///< WAV: fmt's nAvgBytesPerSec; AIFF: rate x frame bytes; > 0
  double declaredSec() const { return double(declaredBytes) / bytesPerSec; }
  double presentSec() const { return double(presentBytes) / bytesPerSec; }
};

/// The sample data chunk ("data" of RIFF/RIFX WAVE, "SSND" of uncompressed AIFF/AIFC) of the
/// file at `path` when it is shorter than its header declares; nullopt when it is complete,
/// when the file is another format (FLAC, Ogg, RF64, compressed AIFC), when the header does not
/// parse (libsndfile reports that), when the declared size is 0 (libsndfile reads no samples,
/// which loadAudio reports), and when it is a placeholder meaning "unknown", >=
/// kPlaceholderBytes, written by programs that stream to a pipe and cannot seek back (sox
/// writes 0x7ffff000, others 0xffffffff; libsndfile reads such a file to its end).
/// `sampleRateHz` is the file's rate as libsndfile read it (used for AIFF, whose header stores
/// it as an 80-bit float). Reads only the chunk headers and the format chunk.
std::optional<DataChunk> shortDataChunk(const std::filesystem::path& path, int sampleRateHz);

/// When the Ogg file at `path` (Vorbis, Opus, FLAC in Ogg) ends inside a page (a header or a
/// page body cut in two: a copy interrupted at an arbitrary byte), the seconds of audio its
/// complete pages hold (the last granule positions of its logical streams, summed for chained
/// streams, at 48 kHz for Opus and at `sampleRateHz` otherwise); nullopt when its last page is
/// whole (also without an end-of-stream flag: some writers never set it), when it is another
/// format, or when its pages do not parse from the start (libsndfile reports that; bytes after
/// the last page that do not begin like one are left to it too). libsndfile reads a cut Ogg
/// file as a shorter recording or cannot tell its length: Ogg has no header that declares it.
/// Reads only the 27-byte page headers, their segment tables and the first packet's first
/// bytes (RFC 3533).
std::optional<double> oggCutShortAfterSec(const std::filesystem::path& path, int sampleRateHz);

/// Declared sizes from here up are a streaming writer's "length unknown", not a length: 2^31
/// minus 16 MiB, below sox's 0x7ffff000 and above any dialogue recording (3 h of 48 kHz
/// stereo 16-bit PCM is 2.07e9 bytes).
inline constexpr std::uint64_t kPlaceholderBytes = 0x7F000000;

}  // namespace speaku2::audio::detail
