// Boundary calibration (core/calibration.hpp): which boundaries are which kind, the medians
// calibrate() measures, the file format and its errors, and what applyCalibration() may and
// may not move.
#include "speaku2/core/calibration.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>
#include <tuple>

#include "speaku2/core/error.hpp"

using ::testing::HasSubstr;

namespace speaku2::core {
namespace {

TimedWord word(const char* text, double a, double b, TimingSource source = TimingSource::Acoustic) {
  TimedWord w;
  w.text = text;
  w.startSec = a;
  w.endSec = b;
  w.source = source;
  return w;
}

/// "most of | the time": "most" and "of" touch, a pause, then "the" and "time" touch.
/// Phones: most = M OW S T, of = AH V, the = DH AH, time = T AY M.
TimingChart sentence() {
  TimingChart c;
  c.words = {word("most", 0.20, 0.50), word("of", 0.50, 0.62), word("the", 0.90, 1.06), word("time", 1.06, 1.46)};
  const std::vector<std::tuple<const char*, double, double, int>> phones = {
      {"M", 0.20, 0.30, 0}, {"OW", 0.30, 0.40, 0}, {"S", 0.40, 0.46, 0}, {"T", 0.46, 0.50, 0},
      {"AH", 0.50, 0.56, 1}, {"V", 0.56, 0.62, 1}, {"DH", 0.90, 0.98, 2}, {"AH", 0.98, 1.06, 2},
      {"T", 1.06, 1.14, 3}, {"AY", 1.14, 1.36, 3}, {"M", 1.36, 1.46, 3}};
  for (const auto& [ph, a, b, w] : phones) c.phones.push_back({ph, a, b, w, 1.0});
  return c;
}

Calibration offsets(double innerMs, double startMs, double endMs) {
  Calibration c;
  c.aligner = "acoustic";
  c.offsetSec = {innerMs / 1000, startMs / 1000, endMs / 1000};
  c.boundaries = {100, 20, 20};
  return c;
}

TEST(BoundaryKind, TouchingWordsAreInnerAndPausesAndEdgesAreNot) {
  const auto c = sentence();
  EXPECT_EQ(boundaryKind(c, 0, true), BoundaryKind::StartAfterPause);  // the recording's first word
  EXPECT_EQ(boundaryKind(c, 0, false), BoundaryKind::Inner);
  EXPECT_EQ(boundaryKind(c, 1, true), BoundaryKind::Inner);
  EXPECT_EQ(boundaryKind(c, 1, false), BoundaryKind::EndBeforePause);
  EXPECT_EQ(boundaryKind(c, 2, true), BoundaryKind::StartAfterPause);
  EXPECT_EQ(boundaryKind(c, 3, false), BoundaryKind::EndBeforePause);  // the last word
}

TEST(BoundaryKind, AWordLeftOutIsNoNeighbour) {
  // An unfound word of zero length sits at the end of "most": "most" still ends before "of"
  // in connected speech.
  TimingChart c;
  c.words = {word("most", 0.20, 0.50), word("uh", 0.50, 0.50), word("of", 0.50, 0.62)};
  EXPECT_EQ(boundaryKind(c, 0, false), BoundaryKind::Inner);
  EXPECT_EQ(boundaryKind(c, 2, true), BoundaryKind::Inner);
}

TEST(Calibrate, MediansPerKindAndTooFewStayZero) {
  std::vector<BoundaryError> e;
  for (int i = 0; i < 11; ++i) e.push_back({BoundaryKind::Inner, 0.001 * i});  // median 5 ms
  for (int i = 0; i < 10; ++i) e.push_back({BoundaryKind::EndBeforePause, i < 7 ? 0.020 : 0.5});
  for (int i = 0; i < 9; ++i) e.push_back({BoundaryKind::StartAfterPause, -0.030});
  const auto c = calibrate(e, "acoustic");
  EXPECT_EQ(c.aligner, "acoustic");
  EXPECT_NEAR(c.offset(BoundaryKind::Inner), 0.005, 1e-12);
  EXPECT_NEAR(c.offset(BoundaryKind::EndBeforePause), 0.020, 1e-12);  // the median ignores outliers
  EXPECT_EQ(c.offset(BoundaryKind::StartAfterPause), 0.0);           // 9 < kMinCalibrationBoundaries
  EXPECT_EQ(c.boundaries, (std::array<std::size_t, kBoundaryKinds>{11, 9, 10}));
  EXPECT_THAT([&] { (void)calibrate({}, "acoustic"); },
              ::testing::ThrowsMessage<InvalidArgument>(::testing::HasSubstr("no aligned boundary matched a label")));
}

TEST(BoundaryClass, ThePhonesOnEachSide) {
  const auto c = sentence();  // most|of (T-AH), of|| (V), ||the (DH), the|time (AH-T)
  EXPECT_EQ(phoneClass("T"), "stop");
  EXPECT_EQ(phoneClass("DH"), "fricative");
  EXPECT_EQ(phoneClass("AY"), "vowel");
  EXPECT_EQ(phoneClass("SIL"), "");
  EXPECT_EQ(boundaryClass(c, 0, true), "nasal");   // "most" starts with M after the silence
  EXPECT_EQ(boundaryClass(c, 0, false), "stop-vowel");
  EXPECT_EQ(boundaryClass(c, 1, true), "stop-vowel");
  EXPECT_EQ(boundaryClass(c, 1, false), "fricative");
  EXPECT_EQ(boundaryClass(c, 2, true), "fricative");
  EXPECT_EQ(boundaryClass(c, 2, false), "vowel-stop");
  TimingChart bare;
  bare.words = {word("most", 0.2, 0.5), word("of", 0.5, 0.6)};
  EXPECT_EQ(boundaryClass(bare, 0, false), "");  // no phones, no class
}

TEST(Calibrate, ClassesAreShrunkTowardTheirKind) {
  std::vector<BoundaryError> e;
  for (int i = 0; i < 20; ++i) e.push_back({BoundaryKind::Inner, 0.010, "vowel-vowel"});
  for (int i = 0; i < 10; ++i) e.push_back({BoundaryKind::Inner, 0.030, "stop-vowel"});  // n = 10: half way
  for (int i = 0; i < 2; ++i) e.push_back({BoundaryKind::Inner, 0.090, "nasal-stop"});   // too few for a line
  for (int i = 0; i < 5; ++i) e.push_back({BoundaryKind::EndBeforePause, 0.050, "vowel"});  // kind too few
  const auto c = calibrate(e, "acoustic");
  EXPECT_NEAR(c.offset(BoundaryKind::Inner), 0.010, 1e-12);
  const auto& inner = c.classes[std::size_t(BoundaryKind::Inner)];
  ASSERT_EQ(inner.size(), 2u);
  EXPECT_NEAR(inner.at("stop-vowel").offsetSec, 0.010 + 0.020 * 10 / 20, 1e-12);
  EXPECT_EQ(inner.at("stop-vowel").boundaries, 10u);
  EXPECT_NEAR(inner.at("vowel-vowel").offsetSec, 0.010, 1e-12);
  EXPECT_NEAR(c.offset(BoundaryKind::Inner, "stop-vowel"), 0.020, 1e-12);
  EXPECT_NEAR(c.offset(BoundaryKind::Inner, "nasal-stop"), 0.010, 1e-12);  // no line: the kind's
  EXPECT_NEAR(c.offset(BoundaryKind::Inner, ""), 0.010, 1e-12);
  EXPECT_TRUE(c.classes[std::size_t(BoundaryKind::EndBeforePause)].empty());
  EXPECT_EQ(c.offset(BoundaryKind::EndBeforePause, "vowel"), 0.0);
  // And through the file.
  const auto back = parseCalibration(formatCalibration(c), "c.tsv");
  EXPECT_NEAR(back.offset(BoundaryKind::Inner, "stop-vowel"), 0.020, 5e-6);
  EXPECT_EQ(back.classes[std::size_t(BoundaryKind::Inner)].at("stop-vowel").boundaries, 10u);
}

TEST(ApplyCalibration, WordBoundariesTakeTheirClassAndPhoneTransitionsTheKind) {
  auto c = sentence();
  auto cal = offsets(10, 0, 0);
  cal.classes[std::size_t(BoundaryKind::Inner)]["stop-vowel"] = {0.004, 30};
  cal.classes[std::size_t(BoundaryKind::EndBeforePause)]["fricative"] = {0.012, 30};
  cal.classes[std::size_t(BoundaryKind::Inner)]["vowel-fricative"] = {0.030, 30};  // AH-V inside "of"
  applyCalibration(c, cal, 2.0);
  EXPECT_NEAR(c.words[0].endSec, 0.496, 1e-9);   // most|of, T-AH: its class
  EXPECT_NEAR(c.words[1].endSec, 0.608, 1e-9);   // "of" ends in V before a pause: its class
  EXPECT_NEAR(c.phones[4].endSec, 0.55, 1e-9);   // AH|V inside "of": the inner kind's 10 ms
  EXPECT_NEAR(c.words[2].endSec, 1.05, 1e-9);    // the|time, AH-T: no class line, the kind's
}

TEST(CalibrationFile, RoundTrips) {
  const auto c = offsets(6.4, -7.6, 24.9);
  const std::string text = formatCalibration(c, "measured on 140 files\nof the synthetic set");
  EXPECT_THAT(text, HasSubstr("# measured on 140 files\n# of the synthetic set\n")) << text;
  const auto back = parseCalibration(text, "c.tsv");
  EXPECT_EQ(back.aligner, "acoustic");
  for (std::size_t k = 0; k < kBoundaryKinds; ++k) {
    EXPECT_NEAR(back.offsetSec[k], c.offsetSec[k], 5e-6);
    EXPECT_EQ(back.boundaries[k], c.boundaries[k]);
  }
}

struct BadFile {
  const char* name;
  const char* text;
  const char* expected;  ///< part of the message
};

std::ostream& operator<<(std::ostream& os, const BadFile& b) { return os << b.name; }

class BadCalibrationFile : public ::testing::TestWithParam<BadFile> {};

TEST_P(BadCalibrationFile, IsAnInputErrorNamingFileAndLine) {
  try {
    (void)parseCalibration(GetParam().text, "studio.tsv");
    FAIL() << "no throw";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_THAT(m, HasSubstr("calibration: studio.tsv: ")) << m;
    EXPECT_THAT(m, HasSubstr(GetParam().expected)) << m;
  }
}

constexpr const char* kHead = "aligner\tacoustic\nkind\tclass\toffset_ms\tboundaries\n";

INSTANTIATE_TEST_SUITE_P(
    Cases, BadCalibrationFile,
    ::testing::Values(
        BadFile{"two_aligners", "aligner\tacoustic\naligner\tenergy\nkind\tclass\toffset_ms\tboundaries\n",
                "line 2: a second aligner line (energy after acoustic)"},
        BadFile{"no_aligner", "kind\tclass\toffset_ms\tboundaries\ninner\tall\t1\t10\nstart_after_pause\tall\t1\t10\nend_before_pause\tall\t1\t10\n",
                "no aligner line"},
        BadFile{"missing_kind", "aligner\tacoustic\nkind\tclass\toffset_ms\tboundaries\ninner\tall\t1\t10\nend_before_pause\tall\t1\t10\n",
                "no start_after_pause all line"},
        BadFile{"not_a_number", "aligner\tacoustic\nkind\tclass\toffset_ms\tboundaries\ninner\tall\tfast\t10\n",
                "line 3: offset 'fast'"},
        BadFile{"negative_count", "aligner\tacoustic\nkind\tclass\toffset_ms\tboundaries\ninner\tall\t1\t-3\n", "line 3"},
        // Found by fuzz_calibration: cast to size_t, undefined behaviour (UBSan).
        BadFile{"huge_count", "aligner\tacoustic\nkind\tclass\toffset_ms\tboundaries\ninner\tall\t1\t1e94\n",
                "line 3: boundary count 1e94 is more than the 1000000000"},
        BadFile{"too_large", "aligner\tacoustic\nkind\tclass\toffset_ms\tboundaries\ninner\tall\t350\t10\n",
                "line 3: inner all offset 350 ms is beyond"},
        BadFile{"unknown_line", "aligner\tacoustic\nkind\tclass\toffset_ms\tboundaries\nmiddle\t1\t10\n",
                "line 3: unknown line 'middle'"},
        BadFile{"twice", "aligner\tacoustic\nkind\tclass\toffset_ms\tboundaries\ninner\tall\t1\t10\ninner\tall\t2\t10\n",
                "line 4: inner all is given twice"},
        BadFile{"no_columns", "aligner\tacoustic\ninner\tall\t1\t10\n", "line 2: a kind before the column line"},
        BadFile{"wrong_cells", "aligner\tacoustic\nkind\tclass\toffset_ms\tboundaries\ninner\t1\n", "line 3: expected inner"},
        BadFile{"unknown_class", "aligner\tacoustic\nkind\tclass\toffset_ms\tboundaries\nend_before_pause\tplosive\t1\t10\n",
                "line 3: unknown class 'plosive' for end_before_pause; expected all or one of stop, fricative"},
        BadFile{"inner_needs_a_pair", "aligner\tacoustic\nkind\tclass\toffset_ms\tboundaries\ninner\tstop\t1\t10\n",
                "line 3: unknown class 'stop' for inner; expected all or LEFT-RIGHT of stop"},
        BadFile{"class_twice", "aligner\tacoustic\nkind\tclass\toffset_ms\tboundaries\ninner\tstop-vowel\t1\t10\ninner\tstop-vowel\t2\t10\n",
                "line 4: inner stop-vowel is given twice"}),
    [](const auto& tp) { return std::string(tp.param.name); });

TEST(ApplyCalibration, EachKindMovesByItsOffsetAndPhonesFollow) {
  auto c = sentence();
  // Aligned 10 ms late inside connected speech, starts after pauses 20 ms early, ends before
  // pauses 12 ms late.
  applyCalibration(c, offsets(10, -20, 12), 2.0);
  EXPECT_NEAR(c.words[0].startSec, 0.22, 1e-9);  // start after (the recording's) pause: +20 ms
  EXPECT_NEAR(c.words[0].endSec, 0.49, 1e-9);    // inner: -10 ms
  EXPECT_NEAR(c.words[1].startSec, 0.49, 1e-9);  // the same point
  EXPECT_NEAR(c.words[1].endSec, 0.608, 1e-9);   // end before a pause: -12 ms
  EXPECT_NEAR(c.words[2].startSec, 0.92, 1e-9);
  EXPECT_NEAR(c.words[2].endSec, 1.05, 1e-9);
  EXPECT_NEAR(c.words[3].startSec, 1.05, 1e-9);
  EXPECT_NEAR(c.words[3].endSec, 1.448, 1e-9);
  // Phones: the first and last follow their word, the ones inside move by the inner offset.
  EXPECT_NEAR(c.phones[0].startSec, 0.22, 1e-9);
  EXPECT_NEAR(c.phones[0].endSec, 0.29, 1e-9);
  EXPECT_NEAR(c.phones[1].startSec, 0.29, 1e-9);
  EXPECT_NEAR(c.phones[3].endSec, 0.49, 1e-9);
  EXPECT_NEAR(c.phones[4].startSec, 0.49, 1e-9);
  EXPECT_NEAR(c.phones[5].endSec, 0.608, 1e-9);
  EXPECT_NEAR(c.phones[10].endSec, 1.448, 1e-9);
}

TEST(ApplyCalibration, LockedManualAndFallbackWordsStayAndSoDoTheirBoundaries) {
  auto c = sentence();
  c.words[1].source = TimingSource::Locked;    // "of", a user's correction
  c.words[3].source = TimingSource::Fallback;  // "time", from the energy fallback
  const auto before = c;
  applyCalibration(c, offsets(10, -20, 12), 2.0);
  EXPECT_EQ(c.words[1], before.words[1]);
  EXPECT_EQ(c.words[3], before.words[3]);
  EXPECT_NEAR(c.words[0].endSec, 0.50, 1e-12);  // touches the locked "of": stays
  EXPECT_NEAR(c.words[0].startSec, 0.22, 1e-9);
  EXPECT_NEAR(c.words[2].startSec, 0.92, 1e-9);
  EXPECT_NEAR(c.words[2].endSec, 1.06, 1e-12);  // touches the fallback "time"
  EXPECT_NEAR(c.phones[1].startSec, 0.29, 1e-9);  // inside "most": moves
  EXPECT_EQ(c.phones[5], before.phones[5]);

  auto manual = sentence();
  for (auto& w : manual.words) w.source = TimingSource::Manual;
  const auto typed = manual;
  applyCalibration(manual, offsets(10, -20, 12), 2.0);
  EXPECT_EQ(manual, typed);
}

TEST(ApplyCalibration, ABoundaryMovesAtMostAQuarterOfTheWayToItsNeighbours) {
  auto c = sentence();
  // 100 ms early inside speech: "T" of "most" (0.46-0.50) may grow by a quarter of "AH"
  // (0.50-0.56), 15 ms, and "of"'s end moves 40 ms later at most: a quarter of the pause to "the".
  applyCalibration(c, offsets(-100, 0, -100), 1.6);
  EXPECT_NEAR(c.words[0].endSec, 0.515, 1e-9);
  EXPECT_NEAR(c.words[1].endSec, 0.62 + 0.28 / 4, 1e-9);
  EXPECT_NEAR(c.words[3].endSec, 1.46 + 0.14 / 4, 1e-9);  // and the recording's end bounds the last
  for (const auto& p : c.phones) EXPECT_GT(p.endSec, p.startSec) << p.phone;
}

TEST(ApplyCalibration, ZeroLengthWordsFollowTheirPoint) {
  TimingChart c;
  c.words = {word("most", 0.20, 0.50), word("uh", 0.50, 0.50), word("of", 0.50, 0.62)};
  c.words[1].flagged = true;
  applyCalibration(c, offsets(10, 0, 0), 1.0);
  EXPECT_NEAR(c.words[0].endSec, 0.49, 1e-9);
  EXPECT_NEAR(c.words[1].startSec, 0.49, 1e-9);
  EXPECT_NEAR(c.words[1].endSec, 0.49, 1e-9);
  EXPECT_NEAR(c.words[2].startSec, 0.49, 1e-9);
}

TEST(ApplyCalibration, AnyChartStaysOrderedAndInsideTheRecording) {
  // Random charts (fixed seed) of touching and pausing words with 1-5 phones, random offsets
  // up to the file format's ±200 ms: every word and phone keeps a positive length, in order,
  // inside [0, audio].
  std::mt19937 rng(20261217);
  std::uniform_real_distribution<double> len(0.01, 0.2), gap(0.0, 0.3), off(-200, 200);
  std::uniform_int_distribution<int> phones(1, 5), touch(0, 1);
  for (int round = 0; round < 200; ++round) {
    TimingChart c;
    double t = gap(rng) * touch(rng);
    for (int w = 0; w < 8; ++w) {
      if (w > 0 && touch(rng)) t += gap(rng);
      const double a = t;
      const int n = phones(rng);
      for (int k = 0; k < n; ++k) {
        const double b = t + len(rng);
        c.phones.push_back({"AH", t, b, w, 1.0});
        t = b;
      }
      c.words.push_back(word("w", a, t));
    }
    const double audioSec = t + gap(rng) * touch(rng);
    applyCalibration(c, offsets(off(rng), off(rng), off(rng)), audioSec);
    double last = 0.0;
    for (const auto& p : c.phones) {
      ASSERT_GE(p.startSec, last - 1e-12) << "round " << round;
      ASSERT_GT(p.endSec, p.startSec) << "round " << round;
      last = p.endSec;
    }
    ASSERT_LE(last, audioSec + 1e-12);
    for (std::size_t w = 0; w < c.words.size(); ++w) {
      ASSERT_GT(c.words[w].endSec, c.words[w].startSec);
      if (w > 0) {
        ASSERT_GE(c.words[w].startSec, c.words[w - 1].endSec - 1e-12) << "round " << round;
      }
    }
  }
}

}  // namespace
}  // namespace speaku2::core
