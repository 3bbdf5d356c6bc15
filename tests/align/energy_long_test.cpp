// The energy aligner on recordings too long for one programme (docs/energy-aligner.md, "Long
// recordings"): built at test time from the bundled LJ Speech clips (test_audio/, public domain)
// joined by pauses of varied length, with the clips' texts as the script and their word labels
// shifted to where each clip lands. Checked against the labels with stated tolerances, for
// locality (with a sentence missing from or added to the script early, the words far from it
// stay right), for a sub-range (times stay absolute) and for bounded memory (a 30-minute
// recording aligned in a child process).
#include "speaku2/align/energy_aligner.hpp"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "align_fixture.hpp"
#include "speaku2/audio/signal.hpp"
#include "speaku2/core/script.hpp"

namespace speaku2::align {
namespace {
using namespace testing;

/// Mean absolute error over word starts and ends of a long recording, ms (single bundled clips:
/// 60 ms, docs: the 8-60 min recordings built from the dev clips measure 37-42 ms).
constexpr double kLongMeanErrorMs = 80.0;
/// No word boundary further off than this, seconds: a word assigned to the wrong piece would be
/// tens of seconds off. Not 1 s: where LJ001-0001 ("... in the Exhibition") is followed by
/// LJ001-0002 ("in being ..."), the short "in" is put on the decay of "Exhibition" before the
/// pause, off by the pause (up to 1 s) plus 0.14 s; the one-programme alignment of the two clips
/// with a 0.9 s pause does the same.
constexpr double kLongMaxErrorSec = 1.5;
/// Length of the recordings, seconds: at about 9 phones per second of the LJ clips, 7 min is
/// 42000 frames x about 3900 phones = 1.6e8 cells, over the one-programme limit (1.2e8).
constexpr double kLongRecordingSec = 7.0 * 60.0;
/// Words this far (seconds) from the place where script and audio disagree must be as accurate
/// as in a matching recording: two pieces (up to 60 s each) and a margin.
constexpr double kLocalitySec = 130.0;
/// Peak resident memory allowed for aligning a 30-minute recording, MB. The recording itself is
/// 110 MB (16 kHz float); one programme over it (180000 frames x about 2900 phones) would need
/// about 520 MB of back pointers alone (1 byte per cell; 7.8 GB at the former 15 bytes).
constexpr long kMaxRssMb = 450;
/// Under AddressSanitizer (the sanitized test build, docs/reliability.md) the same run needs
/// about 2.4 times as much (464 MB against 195 MB: shadow memory, red zones around every block
/// and the quarantine of freed ones); ASan's documentation gives about 3x as typical. The
/// plain build holds the real limit; the sanitized run checks only that memory stays bounded.
#if defined(__SANITIZE_ADDRESS__)
constexpr long kRssAllowanceFactor = 3;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr long kRssAllowanceFactor = 3;
#else
constexpr long kRssAllowanceFactor = 1;
#endif
#else
constexpr long kRssAllowanceFactor = 1;
#endif

/// Pause filler: seeded Gaussian room noise at about -70 dBFS (LJ Speech's floor is near it).
constexpr float kNoiseRms = 3e-4f;

struct Clip {
  audio::Signal signal;
  std::string text;
  std::vector<Label> labels;
};

const std::vector<Clip>& clips() {
  static const std::vector<Clip> all = [] {
    std::vector<Clip> v;
    for (const char* stem : {"LJ001-0001", "LJ001-0002", "LJ001-0003"}) {
      Clip c;
      c.signal = audio::loadAudio(testAudio(std::string(stem) + ".wav"));
      c.text = readText(testAudio(std::string(stem) + ".txt"));
      c.labels = readLabels(testAudio(std::string(stem) + ".words.tsv"));
      v.push_back(std::move(c));
    }
    return v;
  }();
  return all;
}

/// One clip of the recording: which clip, whether its audio is in the recording and whether its
/// text is in the script (a mismatch when the two differ).
struct Part {
  int clip = 0;
  bool audio = true;
  bool script = true;
};

struct LongRecording {
  audio::Signal signal;
  AlignInput input;
  /// Per script word its label shifted to the recording, or none (a word that was not spoken).
  std::vector<std::optional<Label>> labels;
  std::vector<double> mismatchSec;  ///< where script and audio disagree
};

/// Clips in a seeded random order until about `minSec` (counting pauses at their mean length).
std::vector<Part> randomParts(double minSec, unsigned seed, double pauseMinSec = 0.3, double pauseMaxSec = 1.0) {
  std::mt19937 rng(seed);
  std::vector<Part> parts;
  double t = 0.0;
  while (t < minSec) {
    Part p;
    p.clip = int(rng() % clips().size());
    parts.push_back(p);
    t += clips()[std::size_t(p.clip)].signal.durationSec() + (pauseMinSec + pauseMaxSec) / 2;
  }
  return parts;
}

LongRecording build(const std::vector<Part>& parts, unsigned seed, double pauseMinSec = 0.3,
                    double pauseMaxSec = 1.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pauseSec(pauseMinSec, pauseMaxSec);
  std::normal_distribution<float> noise(0.0f, kNoiseRms);
  LongRecording r;
  std::string script;
  std::vector<std::optional<Label>> labels;
  for (const Part& p : parts) {
    const Clip& c = clips()[std::size_t(p.clip)];
    const double at = r.signal.durationSec();
    if (p.audio != p.script) r.mismatchSec.push_back(at);
    if (p.script) {
      script += c.text + "\n";
      for (const Label& l : c.labels) {
        if (p.audio) {
          labels.push_back(Label{l.startSec + at, l.endSec + at, l.word});
        } else {
          labels.push_back(std::nullopt);
        }
      }
    }
    if (p.audio) {
      r.signal.samples.insert(r.signal.samples.end(), c.signal.samples.begin(), c.signal.samples.end());
      const auto n = std::size_t(pauseSec(rng) * audio::kAnalysisRateHz);
      for (std::size_t i = 0; i < n; ++i) r.signal.samples.push_back(noise(rng));
    }
  }
  r.input.words = core::tokenizeScript(script, "long.txt");
  for (const auto& w : r.input.words) r.input.pronunciations.push_back(phonemizer().pronounce(w.text));
  r.input.sourceName = "long.wav";
  r.labels = std::move(labels);
  return r;
}

struct Errors {
  double meanMs = 0.0;
  double maxSec = 0.0;
  std::size_t words = 0;
};

/// Boundary errors of the words whose labels lie further than `awaySec` from every mismatch.
Errors score(const core::TimingChart& chart, const LongRecording& r, double awaySec) {
  Errors e;
  double sum = 0.0;
  for (std::size_t i = 0; i < chart.words.size(); ++i) {
    if (!r.labels[i]) continue;
    const Label& l = *r.labels[i];
    bool near = false;
    for (double m : r.mismatchSec) near = near || std::abs(l.startSec - m) < awaySec;
    if (near) continue;
    EXPECT_EQ(labelSpelling(chart.words[i].text), labelSpelling(l.word));
    const double es = std::abs(chart.words[i].startSec - l.startSec);
    const double ee = std::abs(chart.words[i].endSec - l.endSec);
    sum += es + ee;
    e.maxSec = std::max({e.maxSec, es, ee});
    ++e.words;
  }
  e.meanMs = e.words ? sum / double(2 * e.words) * 1000.0 : 0.0;
  return e;
}

TEST(EnergyAlignerLong, SevenMinutesOfClipsLandWhereTheLabelsSay) {
  LongRecording r = build(randomParts(kLongRecordingSec, 11), 12);
  r.input.signal = &r.signal;
  ASSERT_GT(r.signal.durationSec(), kLongRecordingSec);
  ASSERT_EQ(r.labels.size(), r.input.words.size()) << "the script and the labels must have the same words";
  const auto chart = EnergyAligner().align(r.input);
  expectInvariants(chart, r.input.words.size(), 0.0, r.signal.durationSec());
  const Errors e = score(chart, r, 0.0);
  EXPECT_EQ(e.words, r.input.words.size());
  EXPECT_LE(e.meanMs, kLongMeanErrorMs);
  EXPECT_LE(e.maxSec, kLongMaxErrorSec);
}

/// Where the script does not match the recording, 20 s in (the 3rd clip).
enum class Mismatch {
  MissingText,  ///< the clip is spoken but its text is not in the script (an ad-lib)
  ExtraText,    ///< the clip's text is in the script but not spoken (a cut line)
};

class EnergyAlignerLongMismatch : public ::testing::TestWithParam<Mismatch> {};

TEST_P(EnergyAlignerLongMismatch, OnlyMovesWordsNearIt) {
  // Near the mismatch the words around it are pulled over the unscripted speech or squeezed;
  // further than kLocalitySec from it every word must be where it belongs: a wrong assignment
  // of words to pieces early must not shift the rest.
  std::vector<Part> parts = randomParts(kLongRecordingSec, 21);
  ASSERT_GT(parts.size(), 40u);
  if (GetParam() == Mismatch::MissingText) {
    parts[2].script = false;
  } else {
    parts.insert(parts.begin() + 2, Part{0, false, true});
  }
  LongRecording r = build(parts, 22);
  r.input.signal = &r.signal;
  ASSERT_EQ(r.mismatchSec.size(), 1u);
  const auto chart = EnergyAligner().align(r.input);
  expectInvariants(chart, r.input.words.size(), 0.0, r.signal.durationSec());
  const Errors e = score(chart, r, kLocalitySec);
  EXPECT_GT(e.words, r.input.words.size() / 2) << "too few words far from the mismatch";
  EXPECT_LE(e.meanMs, kLongMeanErrorMs);
  EXPECT_LE(e.maxSec, kLongMaxErrorSec);
}

INSTANTIATE_TEST_SUITE_P(Script, EnergyAlignerLongMismatch,
                         ::testing::Values(Mismatch::MissingText, Mismatch::ExtraText),
                         [](const auto& tpi) {
                           return std::string(tpi.param == Mismatch::MissingText ? "MissingText" : "ExtraText");
                         });

TEST(EnergyAlignerLong, ASubRangeKeepsItsTimesAbsolute) {
  // The spans between corrected words (and the acoustic aligner's fallback) are sub-ranges: the
  // recording without its first three clips, over the one-programme limit on its own.
  std::vector<Part> parts = randomParts(kLongRecordingSec + 60.0, 41);
  LongRecording full = build(parts, 42);
  std::size_t skipWords = 0;
  for (int k = 0; k < 3; ++k) skipWords += clips()[std::size_t(parts[std::size_t(k)].clip)].labels.size();
  const double startSec = full.labels[skipWords]->startSec - 0.1;
  full.input.signal = &full.signal;
  full.input.words.erase(full.input.words.begin(), full.input.words.begin() + std::ptrdiff_t(skipWords));
  full.input.pronunciations.erase(full.input.pronunciations.begin(),
                                  full.input.pronunciations.begin() + std::ptrdiff_t(skipWords));
  full.labels.erase(full.labels.begin(), full.labels.begin() + std::ptrdiff_t(skipWords));
  full.input.rangeStartSec = startSec;
  const auto chart = EnergyAligner().align(full.input);
  expectInvariants(chart, full.input.words.size(), startSec, full.signal.durationSec());
  const Errors e = score(chart, full, 0.0);
  EXPECT_EQ(e.words, full.input.words.size());
  EXPECT_LE(e.meanMs, kLongMeanErrorMs);
  EXPECT_LE(e.maxSec, kLongMaxErrorSec);
}

TEST(EnergyAlignerLong, HalfAnHourStaysWithinBoundedMemory) {
  // A child process builds a 30-minute recording (clips separated by 30-60 s of room noise, so
  // that the run stays short) and aligns it; the parent reads the child's peak resident memory.
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    int code = 0;
    try {
      LongRecording r = build(randomParts(31.0 * 60.0, 31, 30.0, 60.0), 32, 30.0, 60.0);
      r.input.signal = &r.signal;
      const auto chart = EnergyAligner().align(r.input);
      code = chart.words.size() == r.input.words.size() && r.signal.durationSec() > 30.0 * 60.0 ? 0 : 3;
    } catch (...) {
      code = 4;
    }
    _exit(code);
  }
  int status = 0;
  rusage usage{};
  ASSERT_EQ(wait4(pid, &status, 0, &usage), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "3: not every word placed or recording too short, 4: threw";
  const long rssMb = usage.ru_maxrss / 1024;  // ru_maxrss is in KiB on Linux
  EXPECT_LT(rssMb, kMaxRssMb * kRssAllowanceFactor);
  RecordProperty("max_rss_mb", std::to_string(rssMb));
  std::printf("peak resident memory aligning 30 min: %ld MB\n", rssMb);
}

}  // namespace
}  // namespace speaku2::align

