// loadAudio/probeAudio: every sample format libsndfile writes, downmix, resampling with libsoxr
// and the bad-input messages. Fixtures are written at test time with libsndfile (fixtures.hpp).
#include "speaku2/audio/signal.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <limits>
#include <numbers>

#include <sys/stat.h>

#include "fixtures.hpp"
#include "speaku2/audio/features.hpp"
#include "speaku2/core/error.hpp"

using ::testing::HasSubstr;
using ::testing::Not;

namespace speaku2::audio {
namespace {

using test::TempDir;

// ---------------------------------------------------------------------------------------------
// Sample formats: a 16 kHz 440 Hz sine at amplitude 0.5 must come back sample for sample, within
// the format's quantisation step (lossless) or with its level and frequency (Vorbis).

struct FormatCase {
  const char* name;
  int format;
  const char* extension;
  /// Largest |read - written| allowed: half a quantisation step plus float rounding; < 0: lossy.
  double maxAbsError;
  const char* formatNameContains;  ///< expected in AudioInfo::format
};

std::ostream& operator<<(std::ostream& os, const FormatCase& c) { return os << c.name; }

class FormatTest : public ::testing::TestWithParam<FormatCase> {};

TEST_P(FormatTest, ReadsSamplesBack) {
  const FormatCase& c = GetParam();
  TempDir dir("fmt");
  const auto path = dir / (std::string("tone.") + c.extension);
  constexpr int kRateHz = 16000;
  constexpr double kToneHz = 440.0;
  const auto written = test::sine(kToneHz, kRateHz, kRateHz, 0.5);
  test::writeMono(path, written, kRateHz, c.format);

  const AudioInfo info = probeAudio(path);
  EXPECT_EQ(info.sampleRateHz, kRateHz);
  EXPECT_EQ(info.channels, 1);
  EXPECT_THAT(info.format, HasSubstr(c.formatNameContains)) << info.format;

  const Signal s = loadAudio(path);
  EXPECT_EQ(s.sampleRateHz, kAnalysisRateHz);
  EXPECT_EQ(s.source.sampleRateHz, kRateHz);
  if (c.maxAbsError >= 0) {
    EXPECT_EQ(info.frames, kRateHz);
    ASSERT_EQ(s.samples.size(), written.size());
    double worst = 0.0;
    for (std::size_t i = 0; i < written.size(); ++i) {
      worst = std::max(worst, std::abs(double(s.samples[i]) - written[i]));
    }
    EXPECT_LE(worst, c.maxAbsError) << c.name;
  } else {
    // Lossy: same length within one codec block, same level within 0.5 dB, same pitch.
    EXPECT_NEAR(double(s.samples.size()), double(written.size()), 2048.0);
    const double levelDb = 20 * std::log10(test::rms(s.samples, 2000, 14000) / test::rms(written, 2000, 14000));
    EXPECT_NEAR(levelDb, 0.0, 0.5);
    std::vector<float> frame(s.samples.begin() + 4000, s.samples.begin() + 4000 + 2048);
    const auto power = powerSpectrum(frame);
    const auto peak = std::size_t(std::max_element(power.begin(), power.end()) - power.begin());
    const double binHz = double(kRateHz) / 2048.0;
    EXPECT_NEAR(double(peak) * binHz, kToneHz, binHz);
  }
}

// Quantisation steps: 8-bit 1/128, 16-bit 1/32768, 24-bit 1/2^23; half a step plus slack.
INSTANTIATE_TEST_SUITE_P(
    Formats, FormatTest,
    ::testing::Values(FormatCase{"wav_u8", SF_FORMAT_WAV | SF_FORMAT_PCM_U8, "wav", 1.0 / 128, "WAV (Microsoft) Unsigned 8 bit PCM"},
                      FormatCase{"wav_16", SF_FORMAT_WAV | SF_FORMAT_PCM_16, "wav", 1.0 / 32768, "WAV (Microsoft) Signed 16 bit PCM"},
                      FormatCase{"wav_24", SF_FORMAT_WAV | SF_FORMAT_PCM_24, "wav", 2.0 / 8388608, "Signed 24 bit PCM"},
                      FormatCase{"wav_32", SF_FORMAT_WAV | SF_FORMAT_PCM_32, "wav", 1e-6, "Signed 32 bit PCM"},
                      FormatCase{"wav_float", SF_FORMAT_WAV | SF_FORMAT_FLOAT, "wav", 1e-7, "32 bit float"},
                      FormatCase{"wav_double", SF_FORMAT_WAV | SF_FORMAT_DOUBLE, "wav", 1e-7, "64 bit float"},
                      FormatCase{"aiff_16", SF_FORMAT_AIFF | SF_FORMAT_PCM_16, "aiff", 1.0 / 32768, "AIFF"},
                      FormatCase{"flac_16", SF_FORMAT_FLAC | SF_FORMAT_PCM_16, "flac", 1.0 / 32768, "FLAC"},
                      FormatCase{"flac_24", SF_FORMAT_FLAC | SF_FORMAT_PCM_24, "flac", 2.0 / 8388608, "FLAC"},
                      FormatCase{"ogg_vorbis", SF_FORMAT_OGG | SF_FORMAT_VORBIS, "ogg", -1, "Vorbis"}),
    [](const auto& tp) { return std::string(tp.param.name); });

// ---------------------------------------------------------------------------------------------
// Downmix: the mean of the channels.

TEST(Downmix, StereoIsTheMeanOfTheChannels) {
  TempDir dir("stereo");
  constexpr int kRateHz = 16000;
  const auto tone = test::sine(300.0, kRateHz, 8000, 1.0);
  std::vector<float> lr;
  for (float v : tone) {
    lr.push_back(0.6f * v);
    lr.push_back(0.2f * v);
  }
  test::writeAudio(dir / "lr.wav", lr, kRateHz, 2, SF_FORMAT_WAV | SF_FORMAT_FLOAT);
  const Signal s = loadAudio(dir / "lr.wav");
  EXPECT_EQ(s.source.channels, 2);
  ASSERT_EQ(s.samples.size(), tone.size());
  for (std::size_t i = 0; i < tone.size(); ++i) ASSERT_NEAR(s.samples[i], 0.4f * tone[i], 1e-6f) << i;
}

// Channels that cancel when mixed (one the other inverted) are said so, not handed on as silence
// (which the aligner then called "silent or only steady noise").
TEST(Downmix, OppositeChannelsAreSaidToCancel) {
  TempDir dir("cancel");
  const auto tone = test::sine(300.0, 16000, 4000, 0.8);
  std::vector<float> lr;
  for (float v : tone) {
    lr.push_back(v);
    lr.push_back(-v);
  }
  test::writeAudio(dir / "lr.wav", lr, 16000, 2, SF_FORMAT_WAV | SF_FORMAT_FLOAT);
  try {
    (void)loadAudio(dir / "lr.wav");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("its 2 channels cancel each other when mixed to mono"))
        << e.what();
  }
}

TEST(Downmix, FourChannels) {
  TempDir dir("quad");
  std::vector<float> frames;
  for (int i = 0; i < 1000; ++i) {
    for (float v : {0.1f, 0.2f, 0.3f, -0.2f}) frames.push_back(v);
  }
  test::writeAudio(dir / "quad.wav", frames, 16000, 4, SF_FORMAT_WAV | SF_FORMAT_FLOAT);
  const Signal s = loadAudio(dir / "quad.wav");
  ASSERT_EQ(s.samples.size(), 1000u);
  for (float v : s.samples) ASSERT_NEAR(v, 0.1f, 1e-6f);
}

TEST(Downmix, OverRangeFloatIsClippedToFullScale) {
  TempDir dir("clip");
  test::writeMono(dir / "hot.wav", std::vector<float>(100, 1.5f), 16000, SF_FORMAT_WAV | SF_FORMAT_FLOAT);
  const Signal s = loadAudio(dir / "hot.wav");
  for (float v : s.samples) ASSERT_EQ(v, 1.0f);
}

// ---------------------------------------------------------------------------------------------
// Resampling to 16 kHz with libsoxr: length = round(duration·16000), a 1 kHz sine stays a 1 kHz
// sine of the same amplitude and phase (soxr compensates its group delay), and content above
// the new Nyquist frequency (8 kHz) is filtered out rather than aliased.

class ResampleTest : public ::testing::TestWithParam<int> {};

TEST_P(ResampleTest, SineKeepsFrequencyAmplitudeAndPhase) {
  const int rate = GetParam();
  TempDir dir("resample");
  constexpr double kToneHz = 1000.0;
  constexpr double kAmplitude = 0.5;
  constexpr double kSeconds = 2.0;
  const auto n = std::size_t(kSeconds * rate);
  test::writeMono(dir / "tone.wav", test::sine(kToneHz, rate, n, kAmplitude), rate,
                  SF_FORMAT_WAV | SF_FORMAT_FLOAT);
  const Signal s = loadAudio(dir / "tone.wav");
  EXPECT_EQ(s.source.sampleRateHz, rate);
  EXPECT_NEAR(double(s.samples.size()), kSeconds * kAnalysisRateHz, 1.0);
  EXPECT_NEAR(s.durationSec(), kSeconds, 1e-3);

  // Compare with the analytic 16 kHz sine away from the edges (filter transients): delay-free.
  const auto ideal = test::sine(kToneHz, kAnalysisRateHz, s.samples.size(), kAmplitude);
  double worst = 0.0;
  for (std::size_t i = 1600; i + 1600 < s.samples.size(); ++i) {
    worst = std::max(worst, std::abs(double(s.samples[i]) - ideal[i]));
  }
  EXPECT_LT(worst, 0.005) << "resampled sine differs from the ideal one (delay or gain)";

  // Zero-crossing count over the middle second: 2·f crossings per second.
  int crossings = 0;
  for (std::size_t i = 8001; i < 24000; ++i) crossings += (s.samples[i - 1] >= 0) != (s.samples[i] >= 0);
  EXPECT_NEAR(crossings, 2 * kToneHz, 2);

  // Spectral peak: 1000 Hz is exactly bin 64 of a 1024-point FFT at 16 kHz.
  std::vector<float> frame(s.samples.begin() + 8000, s.samples.begin() + 8000 + 1024);
  for (std::size_t i = 0; i < frame.size(); ++i) {
    frame[i] *= float(0.5 - 0.5 * std::cos(2 * std::numbers::pi * double(i) / 1024.0));
  }
  const auto power = powerSpectrum(frame);
  EXPECT_EQ(std::max_element(power.begin(), power.end()) - power.begin(), 64);
}

class AntiAliasTest : public ::testing::TestWithParam<int> {};

TEST_P(AntiAliasTest, ContentAboveEightKilohertzIsRemoved) {
  const int rate = GetParam();
  constexpr double kToneHz = 10000.0;  // above the 8 kHz Nyquist frequency of 16 kHz
  ASSERT_GT(rate, 2 * kToneHz) << "a 10 kHz tone cannot be written at " << rate << " Hz";
  TempDir dir("alias");
  test::writeMono(dir / "high.wav", test::sine(kToneHz, rate, std::size_t(rate), 0.5), rate,
                  SF_FORMAT_WAV | SF_FORMAT_FLOAT);
  const Signal s = loadAudio(dir / "high.wav");
  // Aliased, the tone would come back at 6 kHz with its full RMS of 0.35; soxr's HQ stop band
  // is far below -60 dB.
  EXPECT_LT(test::rms(s.samples, 1600, s.samples.size() - 1600), 0.35 * 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Rates, ResampleTest, ::testing::Values(8000, 11025, 22050, 44100, 48000, 96000),
                         [](const auto& tp) { return std::to_string(tp.param) + "Hz"; });
INSTANTIATE_TEST_SUITE_P(Rates, AntiAliasTest, ::testing::Values(22050, 44100, 48000, 96000),
                         [](const auto& tp) { return std::to_string(tp.param) + "Hz"; });

TEST(Resample, StereoFortyEightKilohertzFileIsMonoSixteenKilohertz) {
  TempDir dir("stereo48");
  const auto tone = test::sine(500.0, 48000, 48000, 0.5);
  std::vector<float> lr;
  for (float v : tone) {
    lr.push_back(v);
    lr.push_back(v);
  }
  test::writeAudio(dir / "st.wav", lr, 48000, 2, SF_FORMAT_WAV | SF_FORMAT_PCM_24);
  const Signal s = loadAudio(dir / "st.wav");
  EXPECT_EQ(s.source.channels, 2);
  EXPECT_EQ(s.source.sampleRateHz, 48000);
  EXPECT_EQ(s.source.frames, 48000);
  EXPECT_NEAR(double(s.samples.size()), 16000.0, 1.0);
  EXPECT_NEAR(test::rms(s.samples, 1600, 14400), 0.5 / std::sqrt(2.0), 0.005);
}

TEST(Resample, OtherTargetRate) {
  TempDir dir("target");
  test::writeMono(dir / "t.wav", test::sine(200.0, 16000, 16000), 16000);
  const Signal s = loadAudio(dir / "t.wav", 8000);
  EXPECT_EQ(s.sampleRateHz, 8000);
  EXPECT_NEAR(double(s.samples.size()), 8000.0, 1.0);
  EXPECT_THAT([&] { (void)loadAudio(dir / "t.wav", 0); },
              ::testing::ThrowsMessage<InvalidArgument>(::testing::HasSubstr("target sample rate must be positive, got 0")));
}

// ---------------------------------------------------------------------------------------------
// Bad input: InputError whose message names the file, what is wrong and what to do.

std::string messageOf(const std::filesystem::path& path) {
  try {
    (void)loadAudio(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

TEST(BadAudio, NotAnAudioFile) {
  TempDir dir("bad");
  std::ofstream(dir / "notes.wav") << "These are my notes, not a recording.\n";
  const std::string m = messageOf(dir / "notes.wav");
  EXPECT_THAT(m, HasSubstr((dir / "notes.wav").string())) << m;
  EXPECT_THAT(m, HasSubstr("not an audio file")) << m;
  EXPECT_THAT(m, HasSubstr("give a WAV, FLAC or OGG")) << m;
  EXPECT_THAT([&] { (void)probeAudio(dir / "notes.wav"); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("not an audio file")));
}

TEST(BadAudio, TruncatedHeader) {
  TempDir dir("trunc");
  test::writeMono(dir / "cut.wav", test::sine(200, 16000, 16000), 16000);
  std::filesystem::resize_file(dir / "cut.wav", 30);  // inside the 44-byte RIFF/fmt header
  const std::string m = messageOf(dir / "cut.wav");
  EXPECT_THAT(m, HasSubstr("cut.wav")) << m;
  EXPECT_THAT(m, HasSubstr("truncated or damaged header")) << m;
  EXPECT_THAT(m, HasSubstr("re-export")) << m;
}

// A copy cut short: libsndfile reads what is there as if it were the whole recording (WAV,
// AIFF) or stops early (FLAC); either way the error says the file is cut short and by how much.
struct CutCase {
  const char* name;
  int format;
  const char* extension;
  /// PCM: the last 1.5 s of data bytes are cut, and the header alone tells (probeAudio fails
  /// too). 0 (FLAC): half the file is cut, which only decoding shows.
  int bytesPerSample;
};

std::ostream& operator<<(std::ostream& os, const CutCase& c) { return os << c.name; }

class CutShortTest : public ::testing::TestWithParam<CutCase> {};

TEST_P(CutShortTest, SaysTheFileIsCutShortAndByHowMuch) {
  const CutCase& c = GetParam();
  TempDir dir("cutdata");
  const auto path = dir / (std::string("take.") + c.extension);
  constexpr int kRateHz = 16000;
  test::writeMono(path, test::noise(2 * kRateHz, 0.2, 7), kRateHz, c.format);  // 2 s
  const auto bytes = std::filesystem::file_size(path);
  std::filesystem::resize_file(path, c.bytesPerSample > 0 ? bytes - std::uintmax_t(1.5 * kRateHz * c.bytesPerSample)
                                                          : bytes / 2);
  const std::string m = messageOf(path);
  EXPECT_THAT(m, HasSubstr(path.string() + ": the file is cut short: its header declares 2.00 s but the data holds ")) << m;
  EXPECT_THAT(m, HasSubstr(" s; re-export or copy the file again")) << m;
  if (c.bytesPerSample > 0) {
    EXPECT_THAT(m, HasSubstr("the data holds 0.50 s")) << m;
    EXPECT_THAT([&] { (void)probeAudio(path); },
                ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("the file is cut short")));
  }
}

INSTANTIATE_TEST_SUITE_P(
    Formats, CutShortTest,
    ::testing::Values(CutCase{"wav_16", SF_FORMAT_WAV | SF_FORMAT_PCM_16, "wav", 2},
                      CutCase{"wav_float", SF_FORMAT_WAV | SF_FORMAT_FLOAT, "wav", 4},
                      CutCase{"rifx_24", SF_FORMAT_WAV | SF_FORMAT_PCM_24 | SF_ENDIAN_BIG, "wav", 3},
                      CutCase{"aiff_16", SF_FORMAT_AIFF | SF_FORMAT_PCM_16, "aiff", 2},
                      CutCase{"flac_16", SF_FORMAT_FLAC | SF_FORMAT_PCM_16, "flac", 0}),
    [](const auto& tp) { return std::string(tp.param.name); });

/// The byte offsets where the Ogg file's pages start (each "OggS" capture pattern, RFC 3533).
std::vector<std::uintmax_t> oggPageStarts(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::uintmax_t> starts;
  for (auto p = bytes.find("OggS"); p != std::string::npos; p = bytes.find("OggS", p + 1)) starts.push_back(p);
  return starts;
}

class OggCutShortTest : public ::testing::TestWithParam<int> {};

// Ogg has no header that declares the length: a copy cut short reads as a shorter recording
// unless its last page is cut in two, which is what an interrupted copy leaves.
TEST_P(OggCutShortTest, ACopyCutShortSaysSoAndTheWholeFileReads) {
  TempDir dir("cutogg");
  const auto path = dir / "take.ogg";
  constexpr int kRateHz = 16000;
  test::writeMono(path, test::noise(4 * kRateHz, 0.2, 7), kRateHz, GetParam());  // 4 s
  const Signal whole = loadAudio(path, kRateHz);
  EXPECT_NEAR(whole.durationSec(), 4.0, 0.05);
  const auto pages = oggPageStarts(path);
  ASSERT_GE(pages.size(), 4u);
  const auto bytes = std::filesystem::file_size(path);
  const auto cut = dir / "cut.ogg";
  // Cut inside a page body, and inside a page header (10 bytes past a page start).
  for (const std::uintmax_t size : {bytes / 2, pages[pages.size() / 2] + 10}) {
    std::filesystem::copy_file(path, cut, std::filesystem::copy_options::overwrite_existing);
    std::filesystem::resize_file(cut, size);
    const std::string m = messageOf(cut);
    EXPECT_THAT(m, HasSubstr(cut.string() + ": the file is cut short: its Ogg stream stops before its last page, after ")) << size << ": " << m;
    EXPECT_THAT(m, HasSubstr(" s; re-export or copy the file again")) << m;
    EXPECT_THAT(m, Not(HasSubstr("after 0.00 s"))) << "the complete pages hold audio: " << m;
    EXPECT_THAT([&] { (void)probeAudio(cut); },
                ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("the file is cut short")));
  }
  // Cut exactly where a page starts, every page before it whole: indistinguishable from a
  // stream whose writer never set the end-of-stream flag, so it reads, shorter.
  std::filesystem::copy_file(path, cut, std::filesystem::copy_options::overwrite_existing);
  std::filesystem::resize_file(cut, pages[pages.size() / 2]);
  EXPECT_LT(loadAudio(cut, kRateHz).durationSec(), 3.9);
  // A complete file with a few bytes of junk after its last page reads whole.
  std::filesystem::copy_file(path, cut, std::filesystem::copy_options::overwrite_existing);
  std::ofstream(cut, std::ios::binary | std::ios::app) << std::string(10, '\0');
  EXPECT_NEAR(loadAudio(cut, kRateHz).durationSec(), 4.0, 0.05);
}

INSTANTIATE_TEST_SUITE_P(Codecs, OggCutShortTest,
                         ::testing::Values(SF_FORMAT_OGG | SF_FORMAT_VORBIS, SF_FORMAT_OGG | SF_FORMAT_OPUS),
                         [](const auto& tp) { return std::string((tp.param & SF_FORMAT_SUBMASK) == SF_FORMAT_OPUS ? "opus" : "vorbis"); });

/// Overwrites 4 little-endian bytes at `offset`.
void patchLe32(const std::filesystem::path& path, std::streamoff offset, std::uint32_t value) {
  std::fstream f(path, std::ios::binary | std::ios::in | std::ios::out);
  f.seekp(offset);
  for (int i = 0; i < 4; ++i) f.put(char((value >> (8 * i)) & 0xff));
}

TEST(BadAudio, SizesMeaningUnknownAndTinyShortfallsAreNotCutShort) {
  // Programs that write WAV to a pipe cannot seek back to fill in the sizes: sox leaves
  // 0x7ffff000, others 0xffffffff; libsndfile reads such a file to its end. A data chunk 20 ms
  // short of its declared size (under the tolerance) reads too.
  TempDir dir("sizes");
  constexpr std::streamoff kDataSizeOffset = 40;  // canonical 44-byte header: "data" at 36
  for (const std::uint32_t declared : {0x7ffff000u, 0xffffffffu, 32000u + 2 * 320u}) {
    const auto path = dir / "piped.wav";
    test::writeMono(path, test::noise(16000, 0.2, 3), 16000);  // 1 s, 32000 bytes of data
    ASSERT_EQ(std::filesystem::file_size(path), 44u + 32000u) << "no longer a canonical 44-byte header";
    patchLe32(path, kDataSizeOffset, declared);
    const Signal s = loadAudio(path);
    EXPECT_EQ(s.samples.size(), 16000u) << std::hex << declared;
  }
}

TEST(BadAudio, ZeroSamples) {
  TempDir dir("empty");
  test::writeMono(dir / "empty.wav", {}, 16000);
  const std::string m = messageOf(dir / "empty.wav");
  EXPECT_THAT(m, HasSubstr("empty.wav")) << m;
  EXPECT_THAT(m, HasSubstr("contains no samples")) << m;
  EXPECT_THAT([&] { (void)probeAudio(dir / "empty.wav"); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("contains no samples")));
}

TEST(BadAudio, MissingFileAndFolder) {
  TempDir dir("missing");
  std::string m = messageOf(dir / "nope.wav");
  EXPECT_THAT(m, HasSubstr("nope.wav: file not found")) << m;
  m = messageOf(dir.path());
  EXPECT_THAT(m, HasSubstr("is a folder")) << m;
}

TEST(BadAudio, APipeIsRefusedInsteadOfBlockingTheRead) {
  TempDir dir("fifo");
  const auto fifo = dir / "take.wav";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string m = messageOf(fifo);
  EXPECT_THAT(m, HasSubstr("take.wav: is not a regular file")) << m;
}

TEST(BadAudio, SampleRateNoRecordingHasIsADamagedHeader) {
  // A header saying 1 Hz made the resampler allocate 16,000 samples per stored one (19 GB).
  TempDir dir("rate");
  for (const int rate : {1, 100, 3999, 1000000}) {
    const auto path = dir / ("r" + std::to_string(rate) + ".wav");
    test::writeMono(path, std::vector<float>(1000, 0.1f), rate);
    const std::string m = messageOf(path);
    EXPECT_THAT(m, HasSubstr("sample rate of " + std::to_string(rate) + " Hz, outside the 4000-768000 Hz")) << m;
    EXPECT_THAT([&] { (void)probeAudio(path); },
                ::testing::ThrowsMessage<InputError>(::testing::HasSubstr(" Hz, outside the 4000-768000 Hz")));
  }
  test::writeMono(dir / "ok.wav", std::vector<float>(4000, 0.1f), 4000);
  EXPECT_EQ(loadAudio(dir / "ok.wav").samples.size(), 16000u);
}

TEST(BadAudio, NanOrInfiniteSamplesAreADamagedFile) {
  TempDir dir("nan");
  std::vector<float> samples(16000, 0.1f);
  samples[8000] = std::numeric_limits<float>::quiet_NaN();
  samples[9000] = std::numeric_limits<float>::infinity();
  test::writeMono(dir / "nan.wav", samples, 16000, SF_FORMAT_WAV | SF_FORMAT_FLOAT);
  const std::string m = messageOf(dir / "nan.wav");
  EXPECT_THAT(m, HasSubstr("nan.wav: 2 samples are not numbers (NaN or infinite), the first at 0.500 s")) << m;
}

TEST(Probe, ReportsTheFilesOwnParameters) {
  TempDir dir("probe");
  std::vector<float> st(2 * 22050, 0.0f);
  test::writeAudio(dir / "p.flac", st, 22050, 2, SF_FORMAT_FLAC | SF_FORMAT_PCM_16);
  const AudioInfo info = probeAudio(dir / "p.flac");
  EXPECT_EQ(info.sampleRateHz, 22050);
  EXPECT_EQ(info.channels, 2);
  EXPECT_EQ(info.frames, 22050);
  EXPECT_DOUBLE_EQ(info.durationSec(), 1.0);
  EXPECT_EQ(info.path, dir / "p.flac");
}

}  // namespace
}  // namespace speaku2::audio
