// `speaku2 sync` on the bundled LJ Speech recordings, end to end through the CLI: the words land
// where the independent labels (Montreal Forced Aligner) say, within stated tolerances, and the
// outputs hold the invariants that are true for any input (script order, no overlaps, inside the
// audio, confidences in [0, 1], chart and TSV agree, phones are stress-free ARPAbet).
//
// Tolerances (mean absolute error over word starts and ends, all files of the bundle):
//   energy  <= 60 ms   (the energy aligner's target on read speech is 45 ms, docs/accuracy.md)
//   auto    <= 40 ms   (auto picks the PocketSphinx aligner when pocketsphinx-en-us is installed)
// and no single boundary further than 400 ms from its label (a word on the wrong island).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "../audio/fixtures.hpp"
#include "run_cli.hpp"
#include "speaku2/align/acoustic_aligner.hpp"
#include "speaku2/audio/signal.hpp"
#include "speaku2/core/phoneme.hpp"
#include "speaku2/core/script.hpp"
#include "speaku2/core/timing_io.hpp"
#include "speaku2/pipeline/eval.hpp"

using ::testing::HasSubstr;
using ::testing::Not;
using enum speaku2::apps::ExitCode;

namespace speaku2 {
namespace {

using test::runCli;
using test::ScratchDir;
using test::testAudio;

constexpr double kFps = 24.0;
/// Outputs are written with 3+ decimals: 1 ms is the rounding slack of a read-back time.
constexpr double kRoundingSec = 0.0011;
constexpr double kMaxBoundaryErrorMs = 400.0;

struct Clip {
  const char* name;
  double durationSec;  ///< soxi -D test_audio/NAME.wav
};
constexpr Clip kClips[] = {{"LJ001-0001", 9.655}, {"LJ001-0002", 1.899563}, {"LJ001-0003", 9.666625}};

struct AlignerCase {
  const char* aligner;
  double maxMeanErrorMs;
};

std::ostream& operator<<(std::ostream& os, const AlignerCase& c) { return os << c.aligner; }

core::TimingChart readWordsTsv(const std::filesystem::path& p) {
  return core::parseTsvChart(test::slurp(p), p.string());
}

/// Checks the invariants of a words chart against its script and the audio length.
void expectInvariants(const core::TimingChart& chart, const std::vector<core::ScriptWord>& script,
                      double durationSec) {
  ASSERT_EQ(chart.words.size(), script.size());
  for (std::size_t i = 0; i < chart.words.size(); ++i) {
    const auto& w = chart.words[i];
    EXPECT_EQ(w.text, script[i].text) << "word " << i << " out of script order";
    EXPECT_GE(w.startSec, 0.0) << w.text;
    EXPECT_LT(w.startSec, w.endSec) << w.text << " has no duration";
    EXPECT_LE(w.endSec, durationSec + kRoundingSec) << w.text << " ends after the audio";
    if (i > 0) {
      EXPECT_LE(chart.words[i - 1].endSec, w.startSec + 1e-9) << w.text << " overlaps its predecessor";
    }
  }
}

class SyncAccuracyTest : public ::testing::TestWithParam<AlignerCase> {};

TEST_P(SyncAccuracyTest, WordsLandWhereTheLabelsSay) {
  const AlignerCase& c = GetParam();
  std::vector<double> errorsMs;
  for (const Clip& clip : kClips) {
    SCOPED_TRACE(clip.name);
    ScratchDir out("sync");
    const auto r = runCli({"sync", testAudio(std::string(clip.name) + ".wav"), "--script",
                           testAudio(std::string(clip.name) + ".txt"), "-o", out.path().string(), "--aligner",
                           c.aligner, "--fps", "24"});
    ASSERT_EQ(r.exitCode, kExitOk) << r.err;
    const std::string name = clip.name;
    for (const std::string ext : {".words.tsv", ".phones.tsv", ".chart.txt", ".keys.json", ".mel"}) {
      EXPECT_TRUE(std::filesystem::is_regular_file(out.path() / (name + ext))) << name + ext;
      EXPECT_THAT(r.out, HasSubstr(name + ext)) << "stdout does not list " << name + ext;
    }
    // The summary line on stderr names the aligner auto resolved to.
    EXPECT_THAT(r.err, HasSubstr("words aligned with '")) << r.err;

    const auto script = core::tokenizeScript(test::slurp(testAudio(name + ".txt")), name + ".txt");
    const auto chart = readWordsTsv(out.path() / (name + ".words.tsv"));
    expectInvariants(chart, script, clip.durationSec);

    // Against the labels.
    const auto labels = readWordsTsv(testAudio(name + ".words.tsv"));
    std::vector<std::string> pred, lab;
    for (const auto& w : chart.words) pred.push_back(w.text);
    for (const auto& w : labels.words) lab.push_back(w.text);
    const auto pairs = pipeline::matchWords(pred, lab);
    EXPECT_EQ(pairs.size(), labels.words.size()) << "some labelled words were not matched";
    for (const auto& [p, l] : pairs) {
      const double s = std::abs(chart.words[p].startSec - labels.words[l].startSec) * 1000;
      const double e = std::abs(chart.words[p].endSec - labels.words[l].endSec) * 1000;
      EXPECT_LE(s, kMaxBoundaryErrorMs) << "start of '" << chart.words[p].text << "'";
      EXPECT_LE(e, kMaxBoundaryErrorMs) << "end of '" << chart.words[p].text << "'";
      errorsMs.push_back(s);
      errorsMs.push_back(e);
    }

    // The thesis chart says the same in frames: frame = round(seconds · fps).
    const auto thesis = core::parseThesisChart(test::slurp(out.path() / (name + ".chart.txt")), kFps, "chart");
    ASSERT_EQ(thesis.words.size(), chart.words.size());
    for (std::size_t i = 0; i < chart.words.size(); ++i) {
      EXPECT_EQ(thesis.words[i].text, chart.words[i].text);
      EXPECT_EQ(core::secondsToFrame(thesis.words[i].startSec, kFps),
                core::secondsToFrame(chart.words[i].startSec, kFps));
      EXPECT_EQ(core::secondsToFrame(thesis.words[i].endSec, kFps),
                core::secondsToFrame(chart.words[i].endSec, kFps));
    }

    // Keys ({"frames":[first,last],"targets":{NAME:[[frame,weight],...]}}): every key inside
    // the audio's frame range (one frame of slack for the closing rest key), weights in [0, 1].
    const auto keys = nlohmann::json::parse(test::slurp(out.path() / (name + ".keys.json")));
    EXPECT_EQ(keys.at("fps").get<double>(), kFps);
    const double lastFrame = keys.at("frames").at(1).get<double>();
    EXPECT_LE(lastFrame, std::ceil(clip.durationSec * kFps) + 1);
    std::size_t keyCount = 0;
    for (const auto& [target, track] : keys.at("targets").items()) {
      for (const auto& key : track) {
        ++keyCount;
        EXPECT_GE(key.at(0).get<double>(), 0.0) << target;
        EXPECT_LE(key.at(0).get<double>(), lastFrame) << target;
        EXPECT_GE(key.at(1).get<double>(), 0.0) << target;
        EXPECT_LE(key.at(1).get<double>(), 1.0) << target;
      }
    }
    EXPECT_GT(keyCount, chart.words.size()) << "fewer keys than words";
  }
  ASSERT_FALSE(errorsMs.empty());
  double sum = 0;
  for (double e : errorsMs) sum += e;
  const double mean = sum / double(errorsMs.size());
  std::printf("sync --aligner %s on test_audio/LJ001-000[1-3]: mean boundary error %.1f ms over %zu boundaries\n",
              c.aligner, mean, errorsMs.size());
  EXPECT_LE(mean, c.maxMeanErrorMs);
}

INSTANTIATE_TEST_SUITE_P(Aligners, SyncAccuracyTest,
                         ::testing::Values(AlignerCase{"energy", 60.0}, AlignerCase{"auto", 40.0}),
                         [](const auto& tp) { return std::string(tp.param.aligner); });

TEST(Sync, DemoRecordingWritesNamedOutputsAndPhones) {
  ScratchDir out("demo");
  const auto r = runCli({"sync", testAudio("demo.wav"), "--script", testAudio("demo.txt"), "-o",
                         out.path().string(), "--name", "take1", "-q"});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  EXPECT_TRUE(r.err.empty()) << "-q must keep stderr quiet: " << r.err;
  const auto chart = core::parseTsvChart(test::slurp(out.path() / "take1.words.tsv"), "words");
  ASSERT_EQ(chart.words.size(), 27u);
  // Phones: start<TAB>end<TAB>PHONE, ARPAbet without stress digits, in order, inside the words.
  const std::string phones = test::slurp(out.path() / "take1.phones.tsv");
  std::istringstream in(phones);
  std::string line;
  double previousEnd = 0.0;
  std::size_t count = 0;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string a, b, ph;
    ASSERT_TRUE(std::getline(row, a, '\t') && std::getline(row, b, '\t') && std::getline(row, ph)) << line;
    const double s = std::stod(a), e = std::stod(b);
    EXPECT_TRUE(core::phonemeFromArpabet(ph).has_value()) << "not ARPAbet: " << ph;
    EXPECT_EQ(ph.find_first_of("0123456789"), std::string::npos) << "stress digit in " << ph;
    EXPECT_LE(s, e);
    EXPECT_GE(s + 1e-9, previousEnd) << "phones overlap at " << line;
    previousEnd = e;
    const bool inAWord = std::any_of(chart.words.begin(), chart.words.end(), [&](const core::TimedWord& w) {
      return s >= w.startSec - kRoundingSec && e <= w.endSec + kRoundingSec;
    });
    EXPECT_TRUE(inAWord) << "phone outside every word: " << line;
    ++count;
  }
  EXPECT_GT(count, 80u) << "27 words have more phones than that";
}

TEST(Sync, AtARateMayaHasNoUnitForTheOtherFormatsAreWrittenWithANote) {
  // The default set and "all" leave the Maya formats out at 27 fps instead of failing the run.
  for (const auto& formatArgs : {std::vector<std::string>{}, std::vector<std::string>{"--format", "all"}}) {
    ScratchDir out("fps27");
    std::vector<std::string> args = {"sync", testAudio("demo.wav"), "--script", testAudio("demo.txt"),
                                     "-o", out.path().string(), "--fps", "27", "--name", "take1"};
    args.insert(args.end(), formatArgs.begin(), formatArgs.end());
    const auto r = runCli(args);
    ASSERT_EQ(r.exitCode, kExitOk) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out.path() / "take1.mel"));
    EXPECT_FALSE(std::filesystem::exists(out.path() / "take1.anim"));
    EXPECT_TRUE(std::filesystem::exists(out.path() / "take1.keys.json"));
    const std::string note = formatArgs.empty() ? "take1.mel not written" : "take1.mel, take1.anim not written";
    EXPECT_THAT(r.err, HasSubstr(note + ": Maya has no time unit for 27 fps")) << r.err;
    EXPECT_THAT(test::slurp(out.path() / "take1.keys.json"), HasSubstr("\"fps\": 27"));
  }
}

TEST(Sync, RigWithTheDefaultFormatsAlsoWritesTheAnimatedRig) {
  // The rig is what the user asked for: the default set gets the glb format (an explicit
  // --format without glb is an error, tests/apps/bad_input_test.cpp).
  ScratchDir out("rigdefault");
  const auto head = runCli({"sync", testAudio("demo.wav"), "--script", testAudio("demo.txt"), "-o",
                            (out.path() / "head").string(), "--format", "glb", "-q"});
  ASSERT_EQ(head.exitCode, kExitOk) << head.err;
  const auto r = runCli({"sync", testAudio("demo.wav"), "--script", testAudio("demo.txt"), "-o",
                         (out.path() / "take").string(), "--rig", (out.path() / "head" / "demo.glb").string(),
                         "-q"});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  for (const char* ext : {".glb", ".words.tsv", ".phones.tsv", ".chart.txt", ".keys.json", ".mel"}) {
    EXPECT_TRUE(std::filesystem::is_regular_file(out.path() / "take" / (std::string("demo") + ext))) << ext;
  }
}

TEST(Sync, AStageDirectionIsNotAnimatedAndSaysSo) {
  // "[laughs]" used to be aligned as a word over the start of "Printing" (0.01-0.23 s), which
  // then started 0.23 s late.
  ScratchDir out("direction");
  const std::string script = "[laughs] " + test::slurp(testAudio("demo.txt"));
  const auto r = runCli({"sync", testAudio("demo.wav"), "--script", script, "-o", out.path().string(),
                         "--name", "take1", "--format", "words"});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  EXPECT_THAT(r.err, HasSubstr("1 stage direction in [brackets] left out, not spoken ([laughs])")) << r.err;
  const auto chart = core::parseTsvChart(test::slurp(out.path() / "take1.words.tsv"), "words");
  ASSERT_EQ(chart.words.size(), 27u);
  EXPECT_EQ(chart.words[0].text, "Printing");
  EXPECT_LT(chart.words[0].startSec, 0.06);
}

TEST(Sync, AWordWithoutLettersIsLeftOutWithANoteAsKeysDoes) {
  // An emoji or "!!!" is not said: sync leaves it out of the alignment, keys keys nothing in a
  // chart word's time; both say so in a note and go on (exit 0), keys even with --g2p dict.
  ScratchDir out("no letters");
  const auto r = runCli({"sync", testAudio("LJ001-0002.wav"), "--script-text",
                         "in being \U0001F600 comparatively !!! modern", "-o", out.path().string(), "--aligner",
                         "energy", "--format", "words"});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  EXPECT_THAT(r.err, HasSubstr("'\U0001F600' has no letters or digits to say; left out of the alignment")) << r.err;
  EXPECT_THAT(r.err, HasSubstr("'!!!' has no letters or digits to say; left out of the alignment")) << r.err;
  const auto chart = core::parseTsvChart(test::slurp(out.path() / "LJ001-0002.words.tsv"), "words");
  ASSERT_EQ(chart.words.size(), 4u);
  EXPECT_EQ(chart.words[2].text, "comparatively");
  test::spit(out.path() / "take.chart.txt", "in\\0\\10\\None\n\U0001F600\\10\\20\\None\n!!!\\20\\30\\None\n"
                                          "modern\\30\\40\\None\n");
  const auto keys = runCli({"keys", (out.path() / "take.chart.txt").string(), "-o", out.path().string(), "--g2p", "dict"});
  ASSERT_EQ(keys.exitCode, kExitOk) << keys.err;
  EXPECT_THAT(keys.out, HasSubstr("word 2 '\U0001F600' (frames 10-20): no phonemes; word not keyed")) << keys.err;
  EXPECT_THAT(keys.out, HasSubstr("word 3 '!!!' (frames 20-30): no phonemes; word not keyed")) << keys.err;
}

TEST(Sync, SaysWhereTheRecordingMayNotMatchTheScript) {
  // demo.wav (LJ001-0001) says "... all the arts and crafts represented ..."; a script without
  // "and crafts" gets the words around the unscripted speech flagged, and sync says where.
  std::string script = test::slurp(testAudio("demo.txt"));
  const auto at = script.find(" and crafts");
  ASSERT_NE(at, std::string::npos);
  script.erase(at, std::string(" and crafts").size());
  ScratchDir out("adlib");
  test::spit(out / "adlib.txt", script);
  const auto r = runCli({"sync", testAudio("demo.wav"), "--script", out / "adlib.txt", "-o",
                         out.path().string(), "--aligner", "acoustic"});
  if (r.err.find("pocketsphinx-en-us") != std::string::npos) GTEST_SKIP() << "model not installed";
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  EXPECT_THAT(r.err, HasSubstr("speaku2: note: 2 of 25 words may not match the recording ('arts' at "))
      << r.err;
  EXPECT_THAT(r.err, HasSubstr("sync --review lists them all")) << r.err;
  EXPECT_THAT(r.err, Not(HasSubstr("the script may not be this recording's"))) << r.err;
  // The right script: no such note.
  const auto ok = runCli({"sync", testAudio("demo.wav"), "--script", testAudio("demo.txt"), "-o",
                          out.path().string(), "--aligner", "acoustic"});
  ASSERT_EQ(ok.exitCode, kExitOk) << ok.err;
  EXPECT_THAT(ok.err, Not(HasSubstr("may not match the recording"))) << ok.err;
}

TEST(Sync, TheTimingNoteAndTheReviewListTheSameFlaggedWords) {
  // The chart's flag (the calibrated timing flag, pipeline/timing_flags.hpp) is what the note
  // counts and what the review lists: with demo.wav's own script, no word may be unsaid, and
  // the flagged ones are named as words to check, no more (the review used to list every word
  // below 0.5 as well).
  if (!align::AcousticAligner::modelInstalled()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  ScratchDir out("timing_note");
  const auto r = runCli({"sync", testAudio("demo.wav"), "--script", testAudio("demo.txt"), "-o",
                         out.path().string(), "--aligner", "acoustic", "--review"});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  const std::string tsv = test::slurp(out.path() / "demo.review.tsv");
  std::size_t listed = 0;
  for (std::size_t at = tsv.find("\tlow-confidence\t"); at != std::string::npos; at = tsv.find("\tlow-confidence\t", at + 1)) ++listed;
  EXPECT_EQ(tsv.find("\tmismatch\t"), std::string::npos) << tsv;
  ASSERT_GT(listed, 0u) << "demo.wav has words more than 50 ms off its labels; some are flagged\n" << tsv;
  EXPECT_LT(listed, 27u / 4) << "a flag for a few words, not a quarter of the take\n" << tsv;
  EXPECT_THAT(r.err, HasSubstr("speaku2: note: " + std::to_string(listed) +
                               " of 27 words may be placed more than 50 ms off ('")) << r.err;
  EXPECT_THAT(r.err, HasSubstr("check their edges; demo.review.txt lists them all")) << r.err;
  EXPECT_THAT(test::slurp(out.path() / "demo.review.txt"), HasSubstr("'  flagged, confidence "));
}

// The note's advice fits the command run: the review report when it is written, the command's
// own --review when not, and under align (no report) every flagged word and the script to check.
struct AdviceCase {
  const char* name;
  std::vector<std::string> args;  ///< after the audio and script; OUT is the output folder
  const char* expected;           ///< in the note (stderr, or the batch summary's notes)
  const char* unexpected;
};

std::ostream& operator<<(std::ostream& os, const AdviceCase& c) { return os << c.name; }

class DoubtfulWordsAdvice : public ::testing::TestWithParam<AdviceCase> {};

TEST_P(DoubtfulWordsAdvice, FitsTheCommandRun) {
  const AdviceCase& c = GetParam();
  if (!align::AcousticAligner::modelInstalled()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  ScratchDir out("advice");
  // demo.wav without "and crafts" in its script: 'arts' and the word after it are flagged.
  std::string script = test::slurp(testAudio("demo.txt"));
  script.erase(script.find(" and crafts"), std::string(" and crafts").size());
  test::spit(out / "demo.txt", script);
  std::vector<std::string> args;
  if (c.args.front() == "batch") {
    test::spit(out / "list.tsv", testAudio("demo.wav") + "\t" + out / "demo.txt" + "\n");
    args = {"batch", out / "list.tsv"};
  } else {
    args = {c.args.front(), testAudio("demo.wav"), "--script", out / "demo.txt"};
  }
  for (std::size_t i = 1; i < c.args.size(); ++i) {
    const std::string& a = c.args[i];
    args.push_back(a.rfind("OUT", 0) == 0 ? out.path().string() + a.substr(3) : a);
  }
  args.insert(args.end(), {"--aligner", "acoustic"});
  const auto r = runCli(args);
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  const std::string notes = c.args.front() == "batch" ? test::slurp(out.path() / "out" / "batch-summary.tsv") : r.err;
  EXPECT_THAT(notes, HasSubstr("2 of 25 words may not match the recording ('arts' at ")) << notes;
  EXPECT_THAT(notes, HasSubstr(c.expected)) << notes;
  EXPECT_THAT(notes, Not(HasSubstr(c.unexpected))) << notes;
}

INSTANTIATE_TEST_SUITE_P(
    Commands, DoubtfulWordsAdvice,
    ::testing::Values(
        AdviceCase{"sync", {"sync", "-o", "OUT"}, "listen there; sync --review lists them all, sync --corrections fixes them", "review.txt"},
        AdviceCase{"sync_review", {"sync", "-o", "OUT", "--review"}, "listen there; demo.review.txt lists them all", "--review lists"},
        AdviceCase{"align", {"align", "--words", "OUT/demo.words.tsv"}, "s): listen there, and check the script against what is said", "review"},
        AdviceCase{"batch", {"batch", "-o", "OUT/out", "--progress", "none"}, "listen there; batch --review lists them all", "sync --review"}),
    [](const auto& tp) { return std::string(tp.param.name); });

TEST(Sync, ASimilarWrongScriptGetsANoteToCheckIt) {
  // Some wrong scripts of about the right length find a path with few flags (the decoder's
  // per-frame score is relative to what its grammar keeps active); most of their words then
  // still have low confidence, and sync says so while writing the files.
  ScratchDir out("similar");
  test::spit(out / "other.txt",
             "Nobody expected the committee to approve the budget so quickly after the long debate "
             "about schools, roads and the new hospital on the hill near the river.\n");
  const auto r = runCli({"sync", testAudio("demo.wav"), "--script", out / "other.txt", "-o",
                         out.path().string(), "--aligner", "acoustic"});
  if (r.err.find("pocketsphinx-en-us") != std::string::npos) GTEST_SKIP() << "model not installed";
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  EXPECT_THAT(r.err, HasSubstr("speaku2: note: the script may not be this recording's: ")) << r.err;
  EXPECT_THAT(r.err, HasSubstr("check that it is")) << r.err;
}

TEST(Sync, NarrowBandRecordingGetsANote) {
  // LJ001-0002 at 8 kHz, as a telephone or an old game's voice line would be.
  ScratchDir out("narrow");
  const auto signal = audio::loadAudio(testAudio("LJ001-0002.wav"), 8000);
  audio::test::writeMono(out.path() / "phone.wav", signal.samples, 8000);
  const auto r = runCli({"sync", out / "phone.wav", "--script", testAudio("LJ001-0002.txt"), "-o",
                         out.path().string()});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  EXPECT_THAT(r.err, HasSubstr("speaku2: note: phone.wav is sampled at 8000 Hz (narrow band)"))
      << r.err;
  const auto wide = runCli({"sync", testAudio("LJ001-0002.wav"), "--script", testAudio("LJ001-0002.txt"),
                            "-o", out.path().string()});
  ASSERT_EQ(wide.exitCode, kExitOk) << wide.err;
  EXPECT_THAT(wide.err, Not(HasSubstr("narrow band"))) << wide.err;
}


TEST(Sync, WithoutAScriptRecognisesTheSpeechAndWritesItsTranscript) {
  if (!align::AcousticAligner::modelInstalled()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  ScratchDir out("noscript");
  const auto r = runCli({"sync", testAudio("LJ001-0002.wav"), "-o", out.path().string()});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  const auto transcript = out.path() / "LJ001-0002.transcript.txt";
  // LJ001-0002 says "in being comparatively modern"; the model hears "him being comparatively
  // mater": the transcript is what the user corrects.
  const std::string heard = test::slurp(transcript);
  EXPECT_THAT(heard, HasSubstr("being comparatively"));
  EXPECT_EQ(heard.back(), '\n');
  EXPECT_THAT(r.out, HasSubstr(transcript.string() + "\n"));
  EXPECT_THAT(r.err, HasSubstr("speaku2: note: no script given: aligned the recognised words, written to " +
                               transcript.string() + "; correct it and sync again with --script"));
  const auto chart = core::parseTsvChart(test::slurp(out.path() / "LJ001-0002.words.tsv"), "words");
  ASSERT_EQ(chart.words.size(), 4u);
  EXPECT_EQ(chart.words[2].text, "comparatively");
  // Given back as the script, the transcript aligns the same words.
  const auto again = runCli({"sync", testAudio("LJ001-0002.wav"), "--script", transcript.string(), "-o",
                             out.path().string(), "--name", "again", "-q"});
  ASSERT_EQ(again.exitCode, kExitOk) << again.err;
  EXPECT_EQ(core::parseTsvChart(test::slurp(out.path() / "again.words.tsv"), "words").words.size(), 4u);
}

TEST(Sync, WithoutAScriptSilenceIsAnErrorThatAsksForTheScript) {
  if (!align::AcousticAligner::modelInstalled()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  ScratchDir out("noscript-silence");
  const auto wav = out.path() / "quiet.wav";
  audio::test::writeMono(wav, std::vector<float>(16000, 0.0f), 16000);
  const auto r = runCli({"sync", wav.string(), "-o", (out.path() / "o").string(), "-q"});
  EXPECT_EQ(r.exitCode, kExitInputError);
  EXPECT_THAT(r.err, HasSubstr("recognise: " + wav.string() + ": no words recognised"));
  EXPECT_THAT(r.err, HasSubstr("give the script with --script"));
  EXPECT_FALSE(std::filesystem::exists(out.path() / "o" / "quiet.transcript.txt"));
}

}  // namespace

TEST(Sync, WithoutAScriptAnotherLanguageIsRefusedBeforeAnythingIsWritten) {
  // The recogniser knows English only: Italian speech would come back as English words.
  ScratchDir out("noscript-italian");
  const auto r = runCli({"sync", testAudio("it_lp_r10_01.wav"), "--language", "it", "-o",
                         (out.path() / "o").string(), "-q"});
  EXPECT_EQ(r.exitCode, kExitUsage) << r.err;
  EXPECT_THAT(r.err, HasSubstr("without a script the speech is recognised in English only, and --language is it "
                               "(Italian); give the script with --script or --script-text"));
  EXPECT_FALSE(std::filesystem::exists(out.path() / "o" / "it_lp_r10_01.transcript.txt"));
}

TEST(Sync, WithoutAScriptABadSettingIsRefusedBeforeTheRecognition) {
  ScratchDir out("noscript-setting");
  const auto r = runCli({"sync", testAudio("LJ001-0002.wav"), "--blendshape", "1bad", "-o",
                         (out.path() / "o").string(), "-q"});
  EXPECT_EQ(r.exitCode, kExitUsage) << r.err;
  EXPECT_THAT(r.err, HasSubstr("--blendshape"));
  EXPECT_FALSE(std::filesystem::exists(out.path() / "o" / "LJ001-0002.transcript.txt"));
}

}  // namespace
