// The accuracy harness (pipeline::evaluate, `speaku2 eval`): word matching that survives tools'
// different tokens, the statistics checked on an aligner with a known error (the labels
// themselves, shifted by a fixed offset), and a real run on the bundled recordings.
#include "speaku2/pipeline/eval.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <sstream>
#include <tuple>

#include "run_cli.hpp"
#include "speaku2/align/factory.hpp"
#include "speaku2/core/calibration.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/script.hpp"
#include "speaku2/core/timing_io.hpp"

using ::testing::HasSubstr;
using ::testing::Not;
using enum speaku2::apps::ExitCode;

namespace speaku2 {
namespace {

using pipeline::matchWords;
using pipeline::normalizeToken;
using test::ScratchDir;
using test::testAudio;

TEST(NormalizeToken, KeepsLettersDigitsApostrophes) {
  EXPECT_EQ(normalizeToken("Printing,"), "printing");
  EXPECT_EQ(normalizeToken("\"Exhibition.\""), "exhibition");
  EXPECT_EQ(normalizeToken("I'm"), "i'm");
  EXPECT_EQ(normalizeToken("'tis"), "tis");
  EXPECT_EQ(normalizeToken("1984"), "1984");
}

struct MatchCase {
  const char* name;
  std::vector<std::string> predicted;
  std::vector<std::string> labels;
  std::vector<std::pair<std::size_t, std::size_t>> expected;
};

std::ostream& operator<<(std::ostream& os, const MatchCase& c) { return os << c.name; }

class MatchWordsTest : public ::testing::TestWithParam<MatchCase> {};

TEST_P(MatchWordsTest, Pairs) {
  const auto& c = GetParam();
  EXPECT_EQ(matchWords(c.predicted, c.labels), c.expected);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, MatchWordsTest,
    ::testing::Values(
        MatchCase{"identical_up_to_case_and_punctuation", {"Printing,", "in", "the"}, {"printing", "in", "the"},
                  {{0, 0}, {1, 1}, {2, 2}}},
        // flite writes "im" for "I'm", "dont" for "don't".
        MatchCase{"flite_contractions", {"I'm", "sure", "I", "don't"}, {"im", "sure", "i", "dont"},
                  {{0, 0}, {1, 1}, {2, 2}, {3, 3}}},
        // Numbers spelled differently leave only those words unmatched; later words still pair.
        MatchCase{"number_spelled_out", {"in", "1984", "we", "left"}, {"in", "nineteen", "eighty", "four", "we", "left"},
                  {{0, 0}, {2, 4}, {3, 5}}},
        MatchCase{"label_missing_a_word", {"a", "big", "blue", "balloon"}, {"a", "blue", "balloon"},
                  {{0, 0}, {2, 1}, {3, 2}}},
        MatchCase{"extra_label_word", {"bob", "bought"}, {"uh", "bob", "bought"}, {{0, 1}, {1, 2}}},
        MatchCase{"nothing_in_common", {"hello"}, {"world"}, {}},
        MatchCase{"empty", {}, {"world"}, {}}),
    [](const auto& tp) { return std::string(tp.param.name); });

TEST(MatchScriptWords, OneTypedTokenMatchesOneLabelWord) {
  // "etc." becomes "et cetera" in the chart; MFA's label keeps "etc".
  const auto script = core::tokenizeScript("missals, psalters, etc., produced in 1999", "s");
  std::vector<std::string> words;
  for (const auto& w : script) words.push_back(w.text);
  ASSERT_EQ(words, (std::vector<std::string>{"missals", "psalters", "et", "cetera", "produced", "in", "nineteen",
                                             "ninety", "nine"}));
  const auto whole = pipeline::matchScriptWords(script, {"missals", "psalters", "etc", "produced", "in", "1999"});
  ASSERT_EQ(whole.size(), 6u);
  EXPECT_EQ(whole[2].predictedFirst, 2u);
  EXPECT_EQ(whole[2].predictedLast, 3u);
  EXPECT_EQ(whole[2].label, 2u);
  EXPECT_EQ(whole[5].predictedFirst, 6u);
  EXPECT_EQ(whole[5].predictedLast, 8u);
  // Labels that spell the expansion out still match word by word.
  const auto split = pipeline::matchScriptWords(
      script, {"missals", "psalters", "et", "cetera", "produced", "in", "nineteen", "ninety", "nine"});
  ASSERT_EQ(split.size(), 9u);
  for (std::size_t i = 0; i < split.size(); ++i) {
    EXPECT_EQ(split[i].predictedFirst, i);
    EXPECT_EQ(split[i].predictedLast, i);
    EXPECT_EQ(split[i].label, i);
  }
}

// ---------------------------------------------------------------------------------------------
// An aligner with a known error: it reads NAME.words.tsv/NAME.phones.tsv next to the audio and
// returns the labels (script words carried over by position), every time plus kShiftSec. The
// harness must then report exactly that error.

constexpr double kShiftSec = 0.030;

class ShiftedLabelsAligner : public align::Aligner {
 public:
  explicit ShiftedLabelsAligner(double shiftSec) : shift_(shiftSec) {}
  std::string name() const override { return "shifted-labels"; }
  core::TimingChart align(const align::AlignInput& input) const override {
    const std::filesystem::path audio(input.sourceName);
    const std::string base = (audio.parent_path() / audio.stem()).string();
    auto labels = core::parseTsvChart(test::slurp(base + ".words.tsv"), base);
    core::TimingChart out;
    for (std::size_t i = 0; i < input.words.size() && i < labels.words.size(); ++i) {
      core::TimedWord w = labels.words[i];
      w.text = input.words[i].text;  // the script's spelling ("I'm"), as a real aligner returns
      w.startSec += shift_;
      w.endSec += shift_;
      out.words.push_back(w);
    }
    std::istringstream phones(test::slurp(base + ".phones.tsv"));
    std::string line;
    while (std::getline(phones, line)) {
      std::istringstream row(line);
      std::string a, b, ph;
      std::getline(row, a, '\t');
      std::getline(row, b, '\t');
      std::getline(row, ph);
      if (ph == "sil") continue;
      out.phones.push_back({ph, std::stod(a) + shift_, std::stod(b) + shift_, -1, 1.0});
    }
    return out;
  }

 private:
  double shift_;
};

/// An aligner with a known labelling convention of its own: the labels, with boundaries
/// between touching words kConventionInnerSec later, starts after a pause kConventionStartSec
/// later and ends before one kConventionEndSec earlier (pauses only grow, so every boundary
/// keeps its kind), timed as the acoustic aligner's words are.
constexpr double kConventionInnerSec = 0.008, kConventionStartSec = 0.012, kConventionEndSec = -0.008;

class ConventionAligner : public align::Aligner {
 public:
  /// withFallback: every seventh word as if from the acoustic aligner's energy fallback.
  explicit ConventionAligner(bool withFallback = false) : withFallback_(withFallback) {}
  std::string name() const override { return withFallback_ ? "labels-convention-fallback" : "labels-convention"; }
  core::TimingChart align(const align::AlignInput& input) const override {
    const std::filesystem::path audio(input.sourceName);
    const std::string base = (audio.parent_path() / audio.stem()).string();
    const auto labels = core::parseTsvChart(test::slurp(base + ".words.tsv"), base);
    core::TimingChart out;
    const std::size_t n = std::min(input.words.size(), labels.words.size());
    for (std::size_t i = 0; i < n; ++i) {
      core::TimedWord w = labels.words[i];
      w.text = input.words[i].text;
      w.source = withFallback_ && i % 7 == 6 ? core::TimingSource::Fallback : core::TimingSource::Acoustic;
      const bool touchesBefore = i > 0 && labels.words[i - 1].endSec == w.startSec;
      const bool touchesAfter = i + 1 < n && labels.words[i + 1].startSec == w.endSec;
      w.startSec += touchesBefore ? kConventionInnerSec : kConventionStartSec;
      w.endSec += touchesAfter ? kConventionInnerSec : kConventionEndSec;
      out.words.push_back(w);
    }
    return out;
  }

 private:
  bool withFallback_;
};

void registerTestAligners() {
  align::registerAligner({"labels", [](const align::AlignerConfig&) { return std::make_unique<ShiftedLabelsAligner>(0.0); },
                          nullptr, -1000});
  align::registerAligner({"labels+30ms",
                          [](const align::AlignerConfig&) { return std::make_unique<ShiftedLabelsAligner>(kShiftSec); },
                          nullptr, -1000});
  align::registerAligner({"labels-convention",
                          [](const align::AlignerConfig&) { return std::make_unique<ConventionAligner>(); }, nullptr,
                          -1000});
  align::registerAligner({"labels-convention-fallback",
                          [](const align::AlignerConfig&) { return std::make_unique<ConventionAligner>(true); },
                          nullptr, -1000});
}

pipeline::SetScore evalOne(const std::string& aligner, const std::filesystem::path& dir,
                           const std::vector<std::string>& prefixes = {"LJ"}) {
  registerTestAligners();
  pipeline::SyncOptions so;
  so.aligner = aligner;
  pipeline::Session session(so);
  pipeline::EvalOptions eo;
  eo.dataDir = dir;
  eo.prefixes = prefixes;
  const auto sets = pipeline::evaluate(session, eo);
  EXPECT_EQ(sets.size(), 1u);
  return sets.at(0);
}

std::filesystem::path bundle() { return std::filesystem::path(SPEAKU2_SOURCE_DIR) / "test_audio"; }

TEST(Evaluate, PerfectAlignerScoresZero) {
  const auto s = evalOne("labels", bundle());
  EXPECT_EQ(s.files.size(), 3u);
  EXPECT_EQ(s.labelWords, 27u + 4u + 24u);
  EXPECT_EQ(s.missed, 0u);
  EXPECT_EQ(s.failedFiles, 0u);
  EXPECT_NEAR(s.meanMs, 0.0, 1e-6);
  EXPECT_NEAR(s.medianMs, 0.0, 1e-6);
  EXPECT_DOUBLE_EQ(s.within20, 1.0);
  EXPECT_DOUBLE_EQ(s.within50, 1.0);
  EXPECT_DOUBLE_EQ(s.within100, 1.0);
  EXPECT_DOUBLE_EQ(s.visemeAgreement, 1.0);
}

TEST(Evaluate, ShiftedAlignerScoresItsShift) {
  const auto s = evalOne("labels+30ms", bundle());
  EXPECT_EQ(s.missed, 0u);
  EXPECT_NEAR(s.meanMs, 30.0, 1e-3);
  EXPECT_NEAR(s.medianMs, 30.0, 1e-3);
  EXPECT_DOUBLE_EQ(s.within20, 0.0);
  EXPECT_DOUBLE_EQ(s.within50, 1.0);
  EXPECT_DOUBLE_EQ(s.within100, 1.0);
  // At 100 fps a 30 ms shift disagrees on about 3 frames per viseme change: well below 100%,
  // well above chance.
  EXPECT_LT(s.visemeAgreement, 0.95);
  EXPECT_GT(s.visemeAgreement, 0.5);
  for (const auto& f : s.files) EXPECT_NEAR(f.meanMs(), 30.0, 1e-3) << f.name;
}

TEST(Evaluate, BoundaryKindsComeFromTheLabels) {
  // Three bundled LJ clips, every boundary 30 ms late: each kind's signed median is +30 ms, and
  // the kinds are counted on the labels (one first start and one last end per file; a label gap
  // of at least 30 ms is a pause).
  const auto s = evalOne("labels+30ms", bundle());
  std::size_t firsts = 0, lasts = 0, pauseStarts = 0, pauseEnds = 0, total = 0;
  for (const auto& f : s.files) {
    for (const auto& e : f.kindErrors) {
      EXPECT_NEAR(e.errorSec, kShiftSec, 1e-6);
      ++total;
      firsts += e.kind == pipeline::LabelBoundary::FirstStart;
      lasts += e.kind == pipeline::LabelBoundary::LastEnd;
      pauseStarts += e.kind == pipeline::LabelBoundary::PauseStart;
      pauseEnds += e.kind == pipeline::LabelBoundary::PauseEnd;
    }
  }
  EXPECT_EQ(total, 2 * s.labelWords);
  EXPECT_EQ(firsts, 3u);
  EXPECT_EQ(lasts, 3u);
  EXPECT_EQ(pauseStarts, pauseEnds);  // every inner pause has a word on each side
  const std::string table = pipeline::formatBoundaryKinds({s}, "labels+30ms");
  EXPECT_THAT(table, HasSubstr("| LJ | labels+30ms | first word's start | 3 | ")) << table;
  EXPECT_THAT(table, HasSubstr("| 30.0 | 30.0 | 100.0% |")) << table;
  EXPECT_THAT(table, HasSubstr("| LJ | labels+30ms | end | ")) << table;  // by phone class
}

TEST(Evaluate, SyntheticTokensAndMissedWords) {
  // A synth-style set: flite's "im" label for the script's "I'm", and one labelled word that the
  // script does not have (it must count as missed, the rest still scored).
  ScratchDir dir("eval-synth");
  const std::filesystem::path d = dir.path();
  std::filesystem::copy_file(testAudio("LJ001-0002.wav"), d / "flite-slt_s01.wav");
  std::filesystem::copy_file(testAudio("LJ001-0002.phones.tsv"), d / "flite-slt_s01.phones.tsv");
  test::spit(d / "flite-slt_s01.txt", "I'm being comparatively\n");
  test::spit(d / "flite-slt_s01.words.tsv",
             "0.00000\t0.14000\tim\n0.14000\t0.40000\tbeing\n0.40000\t1.27000\tcomparatively\n1.27000\t1.80000\tmodern\n");
  const auto s = evalOne("labels", d, {"flite-"});
  EXPECT_EQ(s.name, "flite-");
  EXPECT_EQ(s.labelWords, 4u);
  EXPECT_EQ(s.missed, 1u);
  EXPECT_NEAR(s.meanMs, 0.0, 1e-6);
}

TEST(Evaluate, RealAlignerOnTheBundle) {
  const auto s = evalOne("energy", bundle());
  EXPECT_EQ(s.failedFiles, 0u);
  EXPECT_EQ(s.missed, 0u);
  EXPECT_GT(s.meanMs, 0.0);
  EXPECT_LE(s.meanMs, 60.0);
  EXPECT_LE(s.within20, s.within50);
  EXPECT_LE(s.within50, s.within100);
  EXPECT_GT(s.visemeAgreement, 0.4);
  EXPECT_LE(s.visemeAgreement, 1.0);
  EXPECT_GT(s.realTimeFactor, 0.0);
}

/// evaluate() must throw an InputError whose message contains `expected`.
void expectEvalError(const pipeline::Session& session, const pipeline::EvalOptions& eo,
                     const std::string& expected) {
  try {
    (void)pipeline::evaluate(session, eo);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr(expected)) << e.what();
  }
}

TEST(Evaluate, EmptyFolderIsAnInputError) {
  ScratchDir dir("eval-empty");
  pipeline::SyncOptions so;
  so.aligner = "energy";
  pipeline::Session session(so);
  pipeline::EvalOptions eo;
  eo.dataDir = dir.path();
  expectEvalError(session, eo, "no labelled recordings");
}

TEST(Evaluate, ExcludedFilesAreLeftOutAndAnUnknownNameIsAnInputError) {
  registerTestAligners();
  pipeline::SyncOptions so;
  so.aligner = "labels+30ms";
  pipeline::Session session(so);
  pipeline::EvalOptions eo;
  eo.dataDir = bundle();
  eo.prefixes = {"LJ"};
  eo.exclude = {"LJ001-0002"};
  const auto sets = pipeline::evaluate(session, eo);
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_EQ(sets[0].files.size(), 2u);
  EXPECT_EQ(sets[0].labelWords, 27u + 24u);
  for (const auto& f : sets[0].files) EXPECT_NE(f.name, "LJ001-0002");
  eo.exclude = {"LJ001-0002", "LJ001-9999"};
  expectEvalError(session, eo, "--exclude LJ001-9999");
}

TEST(EvalCli, LabelsOfAnotherRecordingGetANote) {
  // Two recordings with each other's labels: the table showed 29 of 31 words missed and a mean
  // error in the hundreds of milliseconds, as if the aligner were that bad, and said nothing.
  ScratchDir data("eval_swapped");
  for (const char* n : {"LJ001-0001", "LJ001-0002"}) {
    std::filesystem::copy_file(testAudio(std::string(n) + ".wav"), data.path() / (std::string(n) + ".wav"));
    std::filesystem::copy_file(testAudio(std::string(n) + ".txt"), data.path() / (std::string(n) + ".txt"));
  }
  std::filesystem::copy_file(testAudio("LJ001-0001.words.tsv"), data.path() / "LJ001-0002.words.tsv");
  std::filesystem::copy_file(testAudio("LJ001-0002.words.tsv"), data.path() / "LJ001-0001.words.tsv");
  const auto swapped = test::runCli({"eval", "--data", data.path().string(), "--aligner", "energy"});
  EXPECT_EQ(swapped.exitCode, kExitOk) << swapped.err;
  EXPECT_THAT(swapped.err, HasSubstr("eval: the labels of 2 recordings do not match their scripts (LJ001-0001: ")) << swapped.err;
  EXPECT_THAT(swapped.err, HasSubstr("measure the labels, not the aligner")) << swapped.err;
  // The bundle's own labels get no such note.
  const auto own = test::runCli({"eval", "--data", bundle().string(), "--prefix", "LJ", "--aligner", "energy"});
  EXPECT_EQ(own.exitCode, kExitOk) << own.err;
  EXPECT_THAT(own.err, Not(HasSubstr("do not match"))) << own.err;
}

TEST(Calibration, MeasuresAConventionAndTakesItOut) {
  registerTestAligners();
  pipeline::SyncOptions so;
  so.aligner = "labels-convention";
  pipeline::EvalOptions eo;
  eo.dataDir = bundle();
  eo.prefixes = {"LJ"};
  const auto plain = pipeline::evaluate(pipeline::Session(so), eo);
  const auto c = pipeline::measureCalibration(plain, "labels-convention");
  EXPECT_EQ(c.aligner, "labels-convention");
  std::size_t boundaries = 0;
  for (std::size_t k = 0; k < core::kBoundaryKinds; ++k) boundaries += c.boundaries[k];
  EXPECT_EQ(boundaries, 2 * (27u + 4u + 24u));
  const std::array<double, core::kBoundaryKinds> shift{kConventionInnerSec, kConventionStartSec, kConventionEndSec};
  for (std::size_t k = 0; k < core::kBoundaryKinds; ++k) {
    // A kind with too few boundaries in three lines stays uncalibrated.
    const double expected = c.boundaries[k] >= core::kMinCalibrationBoundaries ? shift[k] : 0.0;
    EXPECT_NEAR(c.offsetSec[k], expected, 1e-9) << core::toString(core::BoundaryKind(k));
  }
  ASSERT_GE(c.boundaries[0], core::kMinCalibrationBoundaries);

  ScratchDir dir("calibration");
  core::writeFileAtomically(dir / "c.tsv", core::formatCalibration(c));
  so.calibrationPath = dir / "c.tsv";
  const auto calibrated = pipeline::evaluate(pipeline::Session(so), eo);
  // Every calibrated kind is taken out, but for the few boundaries next to a pause shorter
  // than four times the shift (a boundary moves at most a quarter of the way to its
  // neighbour); what is left is that and the uncalibrated kinds' error.
  double left = 0.0;
  for (const auto& f : plain[0].files) {
    for (const auto& b : f.boundaries) {
      if (c.boundaries[std::size_t(b.kind)] < core::kMinCalibrationBoundaries) left += std::abs(b.errorSec);
    }
  }
  const double n = 2.0 * double(27u + 4u + 24u);
  EXPECT_GE(calibrated[0].meanMs, 1000.0 * left / n - 1e-9);
  EXPECT_LT(calibrated[0].meanMs, 1000.0 * left / n + 0.5);
  EXPECT_LT(calibrated[0].meanMs, 0.1 * plain[0].meanMs);

  // Out of sample: each file calibrated on the other fold's.
  so.calibrationPath.reset();
  eo.calibrationFolds = 2;
  const auto folds = pipeline::evaluate(pipeline::Session(so), eo);
  ASSERT_EQ(folds.size(), 2u);
  EXPECT_EQ(folds[1].name, "LJ calibrated (2-fold)");
  EXPECT_NEAR(folds[0].meanMs, plain[0].meanMs, 1e-9);
  EXPECT_LT(folds[1].meanMs, folds[0].meanMs);
  // More folds than the set's three files: one file per fold, and named so.
  eo.calibrationFolds = 5;
  const auto leaveOneOut = pipeline::evaluate(pipeline::Session(so), eo);
  ASSERT_EQ(leaveOneOut.size(), 2u);
  EXPECT_EQ(leaveOneOut[1].name, "LJ calibrated (3-fold)");
  eo.calibrationFolds = 1;
  EXPECT_THAT([&] { (void)pipeline::evaluate(pipeline::Session(so), eo); },
              ::testing::ThrowsMessage<InvalidArgument>(::testing::HasSubstr("--calibrate-folds 1 would measure the calibration on the lines it scores")));
}

TEST(Calibration, FallbackWordsAreNotMeasured) {
  // The acoustic aligner's energy-fallback words are not moved by a calibration, so they are
  // not part of what it measures either.
  const auto c = pipeline::measureCalibration({evalOne("labels-convention-fallback", bundle())},
                                              "labels-convention-fallback");
  std::size_t boundaries = 0;
  for (std::size_t k = 0; k < core::kBoundaryKinds; ++k) boundaries += c.boundaries[k];
  EXPECT_EQ(boundaries, 2 * (27u + 4u + 24u - 6u));  // words 7, 14 and 21 of two files
  EXPECT_NEAR(c.offset(core::BoundaryKind::Inner), kConventionInnerSec, 1e-9);
}

TEST(Calibration, IsForTheAlignerItWasMeasuredFor) {
  ScratchDir dir("calibration-aligner");
  core::Calibration c;
  c.aligner = "acoustic";
  core::writeFileAtomically(dir / "acoustic.tsv", core::formatCalibration(c));
  pipeline::SyncOptions so;
  so.aligner = "energy";
  so.calibrationPath = dir / "acoustic.tsv";
  try {
    pipeline::Session session(so);
    FAIL() << "no throw";
  } catch (const InvalidArgument& e) {
    const std::string m = e.what();
    EXPECT_THAT(m, HasSubstr("was measured for the acoustic aligner, and this run uses energy")) << m;
  }
}

TEST(CalibrateCli, WritesAFileThatAlignReadsAndABrokenOneIsNamed) {
  ScratchDir out("calibrate-cli");
  const auto r = test::runCli({"calibrate", "--data", bundle().string(), "--prefix", "LJ", "--aligner", "energy",
                               "-o", (out / "energy.tsv")});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  EXPECT_THAT(r.err, HasSubstr("inner: offset ")) << r.err;
  const auto c = core::loadCalibration((out / "energy.tsv"));
  EXPECT_EQ(c.aligner, "energy");
  EXPECT_NE(c.offset(core::BoundaryKind::Inner), 0.0);

  const auto plain = test::runCli({"align", testAudio("LJ001-0002.wav"), "--script",
                                   testAudio("LJ001-0002.txt"), "--aligner", "energy", "--words",
                                   (out / "plain.tsv"), "-q"});
  ASSERT_EQ(plain.exitCode, kExitOk) << plain.err;
  const auto calibrated = test::runCli({"align", testAudio("LJ001-0002.wav"), "--script",
                                        testAudio("LJ001-0002.txt"), "--aligner", "energy", "--words",
                                        (out / "calibrated.tsv"), "--calibration",
                                        (out / "energy.tsv"), "-q"});
  ASSERT_EQ(calibrated.exitCode, kExitOk) << calibrated.err;
  EXPECT_NE(test::slurp(out / "plain.tsv"), test::slurp(out / "calibrated.tsv"));
  // eval with it: the aligner column says the rows are calibrated.
  const auto scored = test::runCli({"eval", "--data", bundle().string(), "--prefix", "LJ", "--aligner", "energy",
                                    "--calibration", out / "energy.tsv"});
  ASSERT_EQ(scored.exitCode, kExitOk) << scored.err;
  EXPECT_THAT(scored.out, HasSubstr("| LJ | energy + " + (out / "energy.tsv") + " | 3 |")) << scored.out;

  test::spit(out / "broken.tsv", "aligner\tenergy\nkind\tclass\toffset_ms\tboundaries\ninner\tall\t5 ms\t10\n");
  const auto broken = test::runCli({"align", testAudio("LJ001-0002.wav"), "--script",
                                    testAudio("LJ001-0002.txt"), "--aligner", "energy", "--words",
                                    (out / "broken-out.tsv"), "--calibration",
                                    (out / "broken.tsv"), "-q"});
  EXPECT_EQ(broken.exitCode, kExitInputError) << broken.err;
  EXPECT_THAT(broken.err, HasSubstr("broken.tsv: line 3: offset '5 ms'")) << broken.err;
  EXPECT_FALSE(std::filesystem::exists(out / "broken-out.tsv"));
}

TEST(CalibrateCli, LabelsFarFromAnyConventionAreRefusedBeforeAFileIsWritten) {
  // Every label 0.5 s late (the labels of another cut of the takes): no convention differs by
  // that much, and a file holding it would be refused by every command that reads it.
  ScratchDir data("calibrate-shifted");
  for (const std::string name : {"LJ001-0001", "LJ001-0002", "LJ001-0003"}) {
    std::filesystem::copy_file(bundle() / (name + ".wav"), data / (name + ".wav"));
    std::filesystem::copy_file(bundle() / (name + ".txt"), data / (name + ".txt"));
    std::istringstream in(test::slurp(bundle() / (name + ".words.tsv")));
    std::ostringstream shifted;
    double a = 0, b = 0;
    std::string word;
    while (in >> a >> b >> word) shifted << a + 0.5 << '\t' << b + 0.5 << '\t' << word << '\n';
    test::spit(data / (name + ".words.tsv"), shifted.str());
  }
  ScratchDir out("calibrate-shifted-out");
  const auto r = test::runCli({"calibrate", "--data", data.path().string(), "--aligner", "energy", "-o",
                               out / "c.tsv", "-q"});
  EXPECT_EQ(r.exitCode, kExitInputError) << r.err;
  EXPECT_THAT(r.err, HasSubstr("calibrate: the labels' ")) << r.err;
  EXPECT_THAT(r.err, HasSubstr("ms later than the aligned ones")) << r.err;
  EXPECT_THAT(r.err, HasSubstr("are shifted in time or are not of these recordings")) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out / "c.tsv"));
}

TEST(CalibrateCli, OutputThatIsOneOfTheLabelledFilesIsRefused) {
  ScratchDir data("calibrate-self");
  for (const std::string ext : {".wav", ".txt", ".words.tsv"}) {
    std::filesystem::copy_file(bundle() / ("LJ001-0002" + ext), data / ("LJ001-0002" + ext));
  }
  const std::string labels = test::slurp(data / "LJ001-0002.words.tsv");
  const auto r = test::runCli({"calibrate", "--data", data.path().string(), "--aligner", "energy", "-o",
                               data / "LJ001-0002.words.tsv", "-q"});
  EXPECT_EQ(r.exitCode, kExitInputError) << r.err;
  EXPECT_THAT(r.err, HasSubstr("is one of the labelled recordings' files")) << r.err;
  EXPECT_EQ(test::slurp(data / "LJ001-0002.words.tsv"), labels);
}

/// A Praat long-format TextGrid with a "words" and a "phones" tier from TSV labels (gaps become
/// empty intervals, as Praat and MFA write them).
std::string textGridOf(const std::string& wordsTsv, const std::string& phonesTsv, double endSec) {
  const auto tier = [&](const std::string& name, const std::string& tsv, int index) {
    std::vector<std::tuple<double, double, std::string>> iv;
    std::istringstream in(tsv);
    double t = 0.0;
    for (std::string line; std::getline(in, line);) {
      std::istringstream row(line);
      std::string a, b, label;
      std::getline(row, a, '\t');
      std::getline(row, b, '\t');
      std::getline(row, label);
      if (label == "sil") label.clear();
      if (std::stod(a) > t) iv.emplace_back(t, std::stod(a), "");
      iv.emplace_back(std::stod(a), std::stod(b), label);
      t = std::stod(b);
    }
    if (t < endSec) iv.emplace_back(t, endSec, "");
    std::ostringstream os;
    os << "    item [" << index << "]:\n        class = \"IntervalTier\"\n        name = \"" << name
       << "\"\n        xmin = 0\n        xmax = " << endSec << "\n        intervals: size = " << iv.size() << "\n";
    for (std::size_t k = 0; k < iv.size(); ++k) {
      os << "        intervals [" << k + 1 << "]:\n            xmin = " << std::get<0>(iv[k])
         << "\n            xmax = " << std::get<1>(iv[k]) << "\n            text = \"" << std::get<2>(iv[k]) << "\"\n";
    }
    return os.str();
  };
  std::ostringstream os;
  os.precision(9);
  os << "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\nxmin = 0\nxmax = " << endSec
     << "\ntiers? <exists>\nsize = 2\nitem []:\n"
     << tier("words", wordsTsv, 1) << tier("phones", phonesTsv, 2);
  return os.str();
}

TEST(Evaluate, RecordingsMayBeFlacAsInABatchFolder) {
  // test_audio/mfa_cold_corpus.flac with its script and labels.
  const auto s = evalOne("energy", bundle(), {"mfa_cold_corpus"});
  ASSERT_EQ(s.files.size(), 1u);
  EXPECT_EQ(s.files[0].name, "mfa_cold_corpus");
  EXPECT_EQ(s.failedFiles, 0u);
  EXPECT_GT(s.labelWords, 50u);
}

TEST(Evaluate, PraatOrMfaTextGridLabelsScoreLikeTheirTsv) {
  ScratchDir tsv("eval-tsv-labels"), grid("eval-textgrid-labels");
  for (const char* ext : {".wav", ".txt", ".words.tsv", ".phones.tsv"}) {
    std::filesystem::copy_file(testAudio(std::string("LJ001-0002") + ext), tsv / (std::string("LJ001-0002") + ext));
  }
  for (const char* ext : {".wav", ".txt"}) {
    std::filesystem::copy_file(testAudio(std::string("LJ001-0002") + ext), grid / (std::string("LJ001-0002") + ext));
  }
  test::spit(grid / "LJ001-0002.TextGrid",
             textGridOf(test::slurp(testAudio("LJ001-0002.words.tsv")), test::slurp(testAudio("LJ001-0002.phones.tsv")),
                        1.899563));
  const auto a = evalOne("energy", tsv.path(), {});
  const auto b = evalOne("energy", grid.path(), {});
  EXPECT_EQ(b.labelWords, 4u);
  EXPECT_EQ(b.missed, 0u);
  EXPECT_NEAR(b.meanMs, a.meanMs, 1e-6);
  EXPECT_GT(b.visemeFrames, 100u);
  EXPECT_EQ(b.visemeFrames, a.visemeFrames);
  EXPECT_NEAR(b.visemeAgreement, a.visemeAgreement, 1e-9);
}

TEST(EvalCli, PrintsTheMarkdownTable) {
  ScratchDir out("eval-cli");
  const auto r = test::runCli({"eval", "--data", bundle().string(), "--prefix", "LJ", "--aligner", "energy",
                               "--per-file", "--out", out / "table.md"});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  for (const char* col : {"| set |", "mean ms", "median ms", "<=20 ms", "<=50 ms", "<=100 ms", "missed",
                          "viseme agreement", "| LJ | energy | 3 | 55 | 0 |", "| LJ001-0002 |"}) {
    EXPECT_THAT(r.out, HasSubstr(col)) << col << " not in:\n" << r.out;
  }
  EXPECT_EQ(test::slurp(out / "table.md"), r.out);
  EXPECT_TRUE(r.err.empty()) << "no progress bar when stderr is not a terminal: " << r.err;
}

TEST(EvalCli, WithoutPhoneLabelsTheVisemeAgreementIsADash) {
  // A set with word labels only scores no viseme frames: the column says so rather than 0.0%.
  ScratchDir dir("eval-nophones");
  for (const char* ext : {".wav", ".txt", ".words.tsv"}) {
    std::filesystem::copy_file(bundle() / (std::string("LJ001-0002") + ext),
                               dir / (std::string("LJ001-0002") + ext));
  }
  const auto r = test::runCli({"eval", "--data", dir.path().string(), "--aligner", "energy", "--per-file"});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  EXPECT_THAT(r.out, HasSubstr(") | – | ")) << r.out;
  EXPECT_THAT(r.out, Not(HasSubstr("| 0.0% |"))) << r.out;
  EXPECT_THAT(r.out, HasSubstr("| LJ001-0002 | 4 | 4 |")) << r.out;
}

TEST(EvalCli, AnEmptyLabelFileIsAnErrorNotAFileOfNoWords) {
  ScratchDir dir("eval-empty");
  for (const char* ext : {".wav", ".txt"}) {
    std::filesystem::copy_file(bundle() / (std::string("LJ001-0002") + ext), dir / (std::string("LJ001-0002") + ext));
  }
  test::spit(dir / "LJ001-0002.words.tsv", "");
  // Isolated as batch isolates a bad line: counted failed (exit 4), named in a note.
  const auto r = test::runCli({"eval", "--data", dir.path().string(), "--aligner", "energy"});
  EXPECT_EQ(r.exitCode, kExitPartialFailure) << r.err;
  EXPECT_THAT(r.err, HasSubstr("LJ001-0002.words.tsv: no labelled words")) << r.err;
}

TEST(EvalCli, AFileThatCannotBeAlignedIsNamedAndGivesExitCode4) {
  // Its script is much longer than its speech: counted in the failed column, and a script
  // running eval sees it in the exit code (4, as batch's partial failure).
  ScratchDir dir("eval-failed");
  for (const char* ext : {".wav", ".txt", ".words.tsv"}) {
    std::filesystem::copy_file(bundle() / (std::string("LJ001-0002") + ext), dir / (std::string("LJ001-0002") + ext));
    std::filesystem::copy_file(bundle() / (std::string("LJ001-0001") + ext), dir / (std::string("LJ001-0001") + ext));
  }
  test::spit(dir / "LJ001-0002.txt", test::slurp(bundle() / "LJ001-0001.txt"));
  const auto r = test::runCli({"eval", "--data", dir.path().string(), "--aligner", "energy", "-q"});
  EXPECT_EQ(r.exitCode, kExitPartialFailure) << r.err;
  EXPECT_THAT(r.out, HasSubstr("| 2 | ")) << r.out;  // both files in the table
  EXPECT_TRUE(r.err.empty()) << r.err;  // -q: no notes
  const auto loud = test::runCli({"eval", "--data", dir.path().string(), "--aligner", "energy"});
  EXPECT_THAT(loud.err, HasSubstr("speaku2: note: LJ001-0002 could not be aligned: ")) << loud.err;
}

TEST(EvalCli, RecordingsWithoutAScriptOrLabelsAreNamedInANote) {
  // A folder of a user's own recordings, some not labelled yet: eval and calibrate score the
  // labelled ones and say which they left out, and why, instead of leaving them out silently.
  ScratchDir dir("eval-unlabelled");
  for (const char* ext : {".wav", ".txt", ".words.tsv"}) {
    std::filesystem::copy_file(bundle() / (std::string("LJ001-0002") + ext), dir / (std::string("LJ001-0002") + ext));
  }
  std::filesystem::copy_file(bundle() / "LJ001-0001.wav", dir / "LJ001-0001.wav");  // no script
  std::filesystem::copy_file(bundle() / "LJ001-0003.wav", dir / "LJ001-0003.wav");  // no labels
  std::filesystem::copy_file(bundle() / "LJ001-0003.txt", dir / "LJ001-0003.txt");
  const auto r = test::runCli({"eval", "--data", dir.path().string(), "--aligner", "energy"});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  EXPECT_THAT(r.out, HasSubstr("| 1 | 4 | ")) << r.out;  // only the labelled file
  EXPECT_THAT(r.err, HasSubstr("speaku2: note: eval: 2 recordings in " + dir.path().string() +
                       " left out, without a script or labels: LJ001-0001.wav (no LJ001-0001.txt), "
                       "LJ001-0003.wav (no LJ001-0003.words.tsv or LJ001-0003.TextGrid)"))
      << r.err;
  // A prefix narrows the note to the files it would have scored.
  const auto one = test::runCli({"eval", "--data", dir.path().string(), "--prefix", "LJ001-0002", "--aligner", "energy"});
  ASSERT_EQ(one.exitCode, kExitOk) << one.err;
  EXPECT_THAT(one.err, Not(HasSubstr("left out"))) << one.err;
  const auto quiet = test::runCli({"eval", "--data", dir.path().string(), "--aligner", "energy", "-q"});
  EXPECT_TRUE(quiet.err.empty()) << quiet.err;
  // Nothing labelled at all: the error, with the note before it saying what is missing.
  std::filesystem::remove(dir / "LJ001-0002.words.tsv");
  const auto none = test::runCli({"calibrate", "--data", dir.path().string(), "--aligner", "energy", "-o",
                                  dir / "c.tsv"});
  EXPECT_EQ(none.exitCode, kExitInputError) << none.err;
  EXPECT_THAT(none.err, HasSubstr("calibrate: 3 recordings in ")) << none.err;
  EXPECT_THAT(none.err, HasSubstr("LJ001-0002.wav (no LJ001-0002.words.tsv or LJ001-0002.TextGrid)")) << none.err;
  EXPECT_THAT(none.err, HasSubstr("no labelled recordings")) << none.err;
}

TEST(EvalCli, WithoutScriptsALanguageWithoutARecogniserFailsItsFiles) {
  // eval --no-script recognises each file with its language's recogniser (language.tsv
  // recogniser); Italian has none, so its speech is not heard as English words.
  ScratchDir dir("eval-noscript-italian");
  for (const char* ext : {".wav", ".txt", ".words.tsv"}) {
    std::filesystem::copy_file(bundle() / (std::string("it_lp_r10_01") + ext), dir / (std::string("it_lp_r10_01") + ext));
  }
  const auto r = test::runCli({"eval", "--data", dir.path().string(), "--no-script", "--language", "it",
                               "--aligner", "energy"});
  EXPECT_NE(r.exitCode, kExitOk) << r.err;
  EXPECT_THAT(r.err, HasSubstr("without a script the speech is recognised in English only, and the language is "
                               "it (Italian); give the script with --script"))
      << r.err;
}

/// The bundle scored with the labels as the alignment, keyed by the classic strategy at
/// `dominance` (motion on) or not keyed at all.
pipeline::SetScore evalMotion(std::optional<double> dominance) {
  registerTestAligners();
  pipeline::SyncOptions so;
  so.aligner = "labels";
  so.strategy = "classic";
  if (dominance) so.dominance = *dominance;
  pipeline::Session session(so);
  pipeline::EvalOptions eo;
  eo.dataDir = bundle();
  eo.prefixes = {"LJ"};
  eo.motion = dominance.has_value();
  return pipeline::evaluate(session, eo).at(0);
}

TEST(Evaluate, MotionFiguresOnlyWhenAsked) {
  const auto plain = evalMotion(std::nullopt);
  EXPECT_EQ(plain.motionFiles, 0u);
  for (const auto& f : plain.files) EXPECT_FALSE(f.motion) << f.name;
  // Perfect timing, classic keys at 0.6: a lip closure never reaches 0.9; at 1.0 it does.
  const auto soft = evalMotion(0.6);
  EXPECT_EQ(soft.motionFiles, 3u);
  EXPECT_EQ(soft.motion.bilabialPhones, 7u + 4u + 8u);
  EXPECT_DOUBLE_EQ(*soft.motion.bilabialClosure(), 0.0);
  const auto full = evalMotion(1.0);
  EXPECT_GT(*full.motion.bilabialClosure(), 0.5);
  EXPECT_EQ(full.motion.agreeingFrames, soft.motion.agreeingFrames) << "dominance does not change the strongest viseme";
  EXPECT_GT(*full.motion.visemeAgreement(), 0.3);
  // The set pools its files: counts add up.
  std::size_t speech = 0;
  for (const auto& f : full.files) speech += f.motion->speechFrames;
  EXPECT_EQ(full.motion.speechFrames, speech);
  EXPECT_GT(*full.motion.restInPauses(), 0.0);
}

TEST(EvalCli, MotionPrintsASecondTableAndItsOptionsNeedIt) {
  const auto r = test::runCli({"eval", "--data", bundle().string(), "--prefix", "LJ", "--aligner", "energy",
                               "--motion", "--strategy", "classic", "--dominance", "1", "-q"});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  EXPECT_THAT(r.out, HasSubstr("\nMotion: classic keys at dominance 1.00, 24 fps, schema sixteen")) << r.out;
  EXPECT_THAT(r.out, HasSubstr("| set | bilabial closure | labiodental closure |")) << r.out;
  EXPECT_THAT(r.out, HasSubstr("\n| LJ | ")) << r.out;
  const auto plain = test::runCli({"eval", "--data", bundle().string(), "--prefix", "LJ", "--aligner", "energy", "-q"});
  EXPECT_THAT(plain.out, Not(HasSubstr("Motion"))) << plain.out;
  // The default is sync's: natural at its own peak, 1.0.
  const auto natural = test::runCli({"eval", "--data", bundle().string(), "--prefix", "LJ", "--aligner", "energy",
                                     "--motion", "-q"});
  ASSERT_EQ(natural.exitCode, kExitOk) << natural.err;
  EXPECT_THAT(natural.out, HasSubstr("\nMotion: natural keys at dominance 1.00")) << natural.out;
  const auto orphan = test::runCli({"eval", "--data", bundle().string(), "--strategy", "classic"});
  EXPECT_EQ(orphan.exitCode, kExitUsage) << "--strategy without --motion";
  EXPECT_THAT(orphan.err, HasSubstr("--motion")) << orphan.err;
}

}  // namespace
}  // namespace speaku2
