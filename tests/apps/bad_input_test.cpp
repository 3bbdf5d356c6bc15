// Bad input end to end through the CLI: every case gets a message naming the file, saying what
// is wrong and what to do, a non-zero exit (1 for bad input), and leaves the output folder as
// it was. The broken recordings are made from the bundled demo.wav (a 44-byte PCM header).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>

#include "run_cli.hpp"
#include "speaku2/align/acoustic_aligner.hpp"

using ::testing::HasSubstr;
using ::testing::Not;
using enum speaku2::apps::ExitCode;

namespace speaku2 {
namespace {

using test::CliResult;
using test::runCli;
using test::ScratchDir;
using test::testAudio;

constexpr std::size_t kWavHeaderBytes = 44;

void putLe32(std::string& bytes, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) bytes[at + std::size_t(i)] = char((v >> (8 * i)) & 0xff);
}

/// demo.wav's header (16 kHz mono 16-bit) followed by `data`, with consistent chunk sizes.
std::string wavWith(const std::string& data) {
  std::string bytes = test::slurp(testAudio("demo.wav")).substr(0, kWavHeaderBytes);
  EXPECT_EQ(bytes.substr(36, 4), "data") << "demo.wav no longer has a canonical 44-byte header";
  putLe32(bytes, 4, std::uint32_t(36 + data.size()));
  putLe32(bytes, 40, std::uint32_t(data.size()));
  return bytes + data;
}

/// Everything in a folder, name -> content: to check that a failed run changed nothing.
std::map<std::string, std::string> snapshot(const std::filesystem::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    files[e.path().filename().string()] = e.is_regular_file() ? test::slurp(e.path()) : "<dir>";
  }
  return files;
}

struct BadCase {
  const char* name;
  /// Builds the inputs in `dir`; returns {audio path, script path}.
  std::function<std::pair<std::string, std::string>(const ScratchDir& dir)> make;
  const char* aligner;
  /// Every one of these must appear in stderr.
  std::vector<std::string> expected;
};

std::ostream& operator<<(std::ostream& os, const BadCase& c) { return os << c.name; }

std::pair<std::string, std::string> withDemoScript(const ScratchDir& dir, const std::string& audio) {
  (void)dir;
  return {audio, testAudio("demo.txt")};
}

std::vector<BadCase> badCases() {
  const auto notAudio = [](const ScratchDir& d) {
    test::spit(d / "notes.wav", "Scene 3, take 2: Anne says hello.\n");
    return withDemoScript(d, d / "notes.wav");
  };
  const auto truncatedHeader = [](const ScratchDir& d) {
    test::spit(d / "cut.wav", test::slurp(testAudio("demo.wav")).substr(0, 30));
    return withDemoScript(d, d / "cut.wav");
  };
  const auto truncatedData = [](const ScratchDir& d) {
    // A copy cut short: 20000 bytes of demo.wav's 9.7 s (`head -c 20000 demo.wav`).
    test::spit(d / "copy.wav", test::slurp(testAudio("demo.wav")).substr(0, 20000));
    return withDemoScript(d, d / "copy.wav");
  };
  const auto zeroSamples = [](const ScratchDir& d) {
    test::spit(d / "empty.wav", wavWith(""));
    return withDemoScript(d, d / "empty.wav");
  };
  const auto silence = [](const ScratchDir& d) {
    test::spit(d / "silence.wav", wavWith(std::string(2 * 16000 * 3, '\0')));  // 3 s of zeros
    return withDemoScript(d, d / "silence.wav");
  };
  const auto noWords = [](const ScratchDir& d) {
    test::spit(d / "blank.txt", "  ... -- !?\n\n");
    return std::pair{testAudio("demo.wav"), d / "blank.txt"};
  };
  const auto tooLong = [](const ScratchDir& d) {
    const std::string line = test::slurp(testAudio("demo.txt"));
    test::spit(d / "long.txt", line + " " + line + " " + line + " " + line);
    return std::pair{testAudio("demo.wav"), d / "long.txt"};
  };
  const auto tooShort = [](const ScratchDir& d) {
    test::spit(d / "short.txt", "Printing.\n");
    return std::pair{testAudio("demo.wav"), d / "short.txt"};
  };
  const auto otherScript = [](const ScratchDir& d) {
    // demo.wav is LJ001-0001 (27 words); this is another sentence of 25.
    test::spit(d / "other.txt",
               "The old lighthouse keeper watched the storm roll in across the bay while his dog "
               "slept by the fire and the kettle began to sing.\n");
    return std::pair{testAudio("demo.wav"), d / "other.txt"};
  };
  std::vector<BadCase> cases;
  // Only the acoustic aligner hears what is said; the energy aligner cannot tell.
  cases.push_back({"script_of_another_recording", otherScript, "acoustic",
                   {"demo.wav", "does not seem to match the script", "of 25 words",
                    "check that this is the script of this recording"}});
  for (const char* aligner : {"energy", "auto"}) {
    const std::string a = aligner;
    cases.push_back({"not_audio", notAudio, aligner,
                     {"notes.wav", "not an audio file", "give a WAV, FLAC or OGG recording"}});
    cases.push_back({"truncated_header", truncatedHeader, aligner,
                     {"cut.wav", "truncated or damaged header", "re-export the recording"}});
    cases.push_back({"truncated_data", truncatedData, aligner,
                     {"copy.wav: the file is cut short: its header declares ", " s but the data holds 0.62 s",
                      "re-export or copy the file again"}});
    cases.push_back({"zero_samples", zeroSamples, aligner, {"empty.wav", "contains no samples", "export"}});
    cases.push_back({"silence_only", silence, aligner, {"silence.wav", "no speech found", "recording level"}});
    cases.push_back({"script_without_words", noWords, aligner,
                     {"blank.txt", "the script has no words", "type the dialogue's words"}});
    cases.push_back({"script_too_long", tooLong, aligner,
                     {"demo.wav", "much longer than the speech", "words could not be placed",
                      "check that the script matches the recording"}});
    cases.push_back({"script_too_short", tooShort, aligner,
                     {"demo.wav", "much shorter than the speech", "spoken words have no script word",
                      "check that the script is complete"}});
  }
  return cases;
}

class BadInputTest : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadInputTest, SyncFailsWithAClearMessageAndWritesNothing) {
  const BadCase& c = GetParam();
  if (std::string(c.aligner) == "acoustic" && !align::AcousticAligner::modelInstalled()) {
    GTEST_SKIP() << "pocketsphinx-en-us not installed";
  }
  ScratchDir in("bad-in");
  ScratchDir out("bad-out");
  const auto [audio, script] = c.make(in);
  const CliResult r = runCli({"sync", audio, "--script", script, "-o", out.path().string(), "--aligner", c.aligner});
  EXPECT_EQ(r.exitCode, kExitInputError) << r.err;
  EXPECT_EQ(r.err.rfind("speaku2: error: ", 0), 0u) << r.err;
  for (const auto& e : c.expected) EXPECT_THAT(r.err, HasSubstr(e)) << "missing '" << e << "' in: " << r.err;
  EXPECT_THAT(r.err, Not(HasSubstr("internal error"))) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_TRUE(test::listDir(out.path()).empty()) << "output folder not left empty";
}

TEST_P(BadInputTest, AlignFailsTheSameWay) {
  const BadCase& c = GetParam();
  if (std::string(c.aligner) == "acoustic" && !align::AcousticAligner::modelInstalled()) {
    GTEST_SKIP() << "pocketsphinx-en-us not installed";
  }
  ScratchDir in("bad-in");
  ScratchDir out("bad-out");
  const auto [audio, script] = c.make(in);
  const CliResult r = runCli({"align", audio, "--script", script, "--words", out / "x.words.tsv", "--phones",
                              out / "x.phones.tsv", "--chart", out / "x.chart.txt", "--aligner", c.aligner});
  EXPECT_EQ(r.exitCode, kExitInputError) << r.err;
  for (const auto& e : c.expected) EXPECT_THAT(r.err, HasSubstr(e)) << "missing '" << e << "' in: " << r.err;
  EXPECT_TRUE(test::listDir(out.path()).empty());
}

INSTANTIATE_TEST_SUITE_P(Cases, BadInputTest, ::testing::ValuesIn(badCases()), [](const auto& tp) {
  return std::string(tp.param.name) + "_" + tp.param.aligner;
});

// ---------------------------------------------------------------------------------------------
// Output folders.

TEST(BadOutput, MissingFolderIsCreatedWithItsParentsLikeBatchDoes) {
  ScratchDir tmp("bad-out");
  const CliResult r = runCli({"sync", testAudio("LJ001-0002.wav"), "--script", testAudio("LJ001-0002.txt"), "-o",
                              tmp / "no/such/folder", "--name", "scene1/take", "--aligner", "energy", "-q"});
  EXPECT_EQ(r.exitCode, kExitOk) << r.err;
  EXPECT_TRUE(std::filesystem::exists(tmp.path() / "no/such/folder/scene1/take.words.tsv"));
  EXPECT_THAT(r.out, HasSubstr(tmp / "no/such/folder/scene1/take.words.tsv")) << r.out;
}

TEST(BadOutput, MissingFolderIsNotCreatedWhenTheRunFails) {
  ScratchDir tmp("bad-out");
  const CliResult r = runCli({"sync", "/nonexistent/take1.wav", "--script", testAudio("demo.txt"), "-o",
                              tmp / "new/folder", "--aligner", "energy"});
  EXPECT_EQ(r.exitCode, kExitInputError) << r.err;
  EXPECT_TRUE(test::listDir(tmp.path()).empty()) << "an empty output folder left behind";
}

TEST(BadOutput, MissingFolderUnderAFileOrAnUnwritableFolderCannotBeCreated) {
  ScratchDir tmp("bad-out");
  test::spit(tmp / "file", "x");
  CliResult r = runCli({"sync", testAudio("demo.wav"), "--script", testAudio("demo.txt"), "-o", tmp / "file/sub"});
  EXPECT_EQ(r.exitCode, kExitInputError);
  EXPECT_THAT(r.err, HasSubstr("sync: cannot create output folder " + tmp / "file/sub" + ": " + tmp / "file" +
                       " is a file, not a folder"))
      << r.err;
  r = runCli({"sync", testAudio("demo.wav"), "--script", testAudio("demo.txt"), "-o", "/proc/speaku2/out"});
  EXPECT_EQ(r.exitCode, kExitInputError);
  EXPECT_THAT(r.err, HasSubstr("sync: cannot create output folder /proc/speaku2/out: cannot write in /proc"))
      << r.err;
}

TEST(BadOutput, OutputIsAFile) {
  ScratchDir tmp("bad-out");
  test::spit(tmp / "file", "x");
  const CliResult r = runCli({"sync", testAudio("demo.wav"), "--script", testAudio("demo.txt"), "-o", tmp / "file"});
  EXPECT_EQ(r.exitCode, kExitInputError);
  EXPECT_THAT(r.err, HasSubstr("is not a folder")) << r.err;
  EXPECT_EQ(test::slurp(tmp / "file"), "x");
}

TEST(BadOutput, UnwritableFolder) {
  // /proc refuses new files even to root (the tests may run as root, where chmod is no bar).
  const CliResult r = runCli({"sync", testAudio("demo.wav"), "--script", testAudio("demo.txt"), "-o", "/proc"});
  EXPECT_EQ(r.exitCode, kExitInputError);
  EXPECT_THAT(r.err, HasSubstr("cannot write in output folder /proc")) << r.err;
  EXPECT_THAT(r.err, HasSubstr("permissions")) << r.err;
}

TEST(BadOutput, AlignChecksEveryOutputFolderBeforeWorking) {
  ScratchDir tmp("bad-out");
  const CliResult r = runCli({"align", testAudio("demo.wav"), "--script", testAudio("demo.txt"), "--words",
                              tmp / "ok.words.tsv", "--phones", tmp / "missing/x.phones.tsv"});
  EXPECT_EQ(r.exitCode, kExitInputError);
  EXPECT_THAT(r.err, HasSubstr("align: --phones " + tmp / "missing/x.phones.tsv" + ": folder " + tmp / "missing" +
                       " does not exist; create it (mkdir -p)"))
      << r.err;
  EXPECT_TRUE(test::listDir(tmp.path()).empty()) << "words written although phones could not be";
}

TEST(BadOutput, AlignOutputIsAFolderOrUnwritable) {
  ScratchDir tmp("bad-out");
  std::filesystem::create_directory(tmp.path() / "w.tsv");
  auto r = runCli({"align", testAudio("demo.wav"), "--script", testAudio("demo.txt"), "--words", tmp / "w.tsv"});
  EXPECT_EQ(r.exitCode, kExitInputError);
  EXPECT_THAT(r.err, HasSubstr("align: --words " + tmp / "w.tsv" + ": is a folder")) << r.err;
  r = runCli({"align", testAudio("demo.wav"), "--script", testAudio("demo.txt"), "--words", "w.tsv", "--chart",
              "/proc/x.chart.txt"});
  EXPECT_EQ(r.exitCode, kExitInputError);
  EXPECT_THAT(r.err, HasSubstr("align: --chart /proc/x.chart.txt: cannot write in /proc")) << r.err;
}

TEST(BadOutput, NameThatEscapesTheOutputFolderIsRejectedLikeInABatch) {
  // `--name ../../escape` used to write tmp/escape.* two folders above -o.
    ScratchDir tmp("escape");
  std::filesystem::create_directories(tmp.path() / "a" / "b");
  for (const std::string name : {"../../escape", "sub/../../escape", "/tmp/speaku2-escape"}) {
    const CliResult r = runCli({"sync", testAudio("demo.wav"), "--script", testAudio("demo.txt"), "-o",
                                tmp / "a/b", "--name", name, "--aligner", "energy"});
    EXPECT_EQ(r.exitCode, kExitUsage) << name << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr("sync: --name: output name '" + name +
                         "' must stay inside OUTDIR (no '..', not absolute)"))
        << r.err;
  }
  EXPECT_EQ(test::listDir(tmp.path()), std::vector<std::string>{"a"});
  EXPECT_TRUE(test::listDir(tmp.path() / "a" / "b").empty());
  EXPECT_FALSE(std::filesystem::exists("/tmp/speaku2-escape.words.tsv"));
  for (const std::string name : {".", "a/", "scene1/."}) {
    const CliResult r = runCli({"sync", testAudio("demo.wav"), "--script", testAudio("demo.txt"), "-o",
                                tmp / "a/b", "--name", name, "--aligner", "energy"});
    EXPECT_EQ(r.exitCode, kExitUsage) << name << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr("must end in a file name")) << r.err;
  }
  EXPECT_TRUE(test::listDir(tmp.path() / "a" / "b").empty());
  // Two dots inside a name are not a folder: "take..2" stays in -o.
  const CliResult ok = runCli({"sync", testAudio("LJ001-0002.wav"), "--script", testAudio("LJ001-0002.txt"), "-o",
                               tmp / "a/b", "--name", "take..2", "--aligner", "energy", "-q"});
  EXPECT_EQ(ok.exitCode, kExitOk) << ok.err;
  EXPECT_TRUE(std::filesystem::exists(tmp.path() / "a" / "b" / "take..2.words.tsv"));
}

TEST(BadOptions, BlendshapeNodeMayaCannotHaveFailsBeforeAnyWork) {
  // Maya renames a node "1node" to "_1node", so the MEL script and .anim could never connect.
    ScratchDir out("node");
  const CliResult r = runCli({"sync", testAudio("demo.wav"), "--script", testAudio("demo.txt"), "-o",
                              out.path(), "--blendshape", "1node", "--format", "mel,anim", "-q"});
  EXPECT_EQ(r.exitCode, kExitUsage) << r.err;
  EXPECT_THAT(r.err, HasSubstr("sync: --blendshape '1node' is not a Maya node name")) << r.err;
  EXPECT_TRUE(test::listDir(out.path()).empty());
}

TEST(BadOptions, MayaFormatAtARateMayaHasNoUnitForFailsBeforeAnyWork) {
  // Maya keys in its scene time unit, and it has none for 27 fps: listed by name, the format is
  // an error before the audio is read (a missing recording would otherwise be the message).
    ScratchDir out("fps27");
  for (const char* list : {"mel", "words,anim"}) {
    const CliResult r = runCli({"sync", (out.path() / "missing.wav").string(), "--script", "hello", "-o",
                                out.path(), "--fps", "27", "--format", list, "-q"});
    EXPECT_EQ(r.exitCode, kExitUsage) << r.err;
    EXPECT_THAT(r.err, HasSubstr("no time unit for 27 fps")) << r.err;
    EXPECT_THAT(r.err, HasSubstr("out of --format")) << r.err;
  }
  EXPECT_TRUE(test::listDir(out.path()).empty());
}

TEST(BadOptions, RigWithoutTheGlbFormatFailsBeforeAnyWork) {
  // --rig only changes the glb file: a --format list without glb would ignore the rig (the run
  // used to succeed, and the animator never got the animated rig). The default set gets the glb.
    ScratchDir out("rig");
  const std::string rig = (out.path() / "face.glb").string();
  test::spit(rig, "glTF");
  const CliResult r = runCli({"sync", (out.path() / "missing.wav").string(), "--script", "hello", "-o",
                              (out.path() / "out").string(), "--rig", rig, "--format", "json,mel", "-q"});
  EXPECT_EQ(r.exitCode, kExitUsage) << r.err;
  EXPECT_THAT(r.err, HasSubstr("sync: --rig " + rig + " is animated in the glb format")) << r.err;
  EXPECT_THAT(r.err, HasSubstr("add glb to --format")) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out.path() / "out"));
}

TEST(BadOptions, RigWithoutTheMapsTargetsFailsBeforeAnyWork) {
  // The demo head's targets are the 16 groups' names; sixteen-mouth maps them to mouth_*. The
  // run used to align the whole recording (every line of a batch) before saying so.
  ScratchDir out("rigtargets");
  const CliResult head = runCli({"sync", testAudio("demo.wav"), "--script", testAudio("demo.txt"), "-o",
                                 out.path(), "--format", "glb", "-q"});
  ASSERT_EQ(head.exitCode, kExitOk) << head.err;
  const std::string rig = (out.path() / "demo.glb").string();
  const CliResult r = runCli({"sync", (out.path() / "missing.wav").string(), "--script", "hello", "-o",
                              (out.path() / "take").string(), "--rig", rig, "--map", "sixteen-mouth", "-q"});
  EXPECT_EQ(r.exitCode, kExitInputError) << r.err;
  EXPECT_THAT(r.err, HasSubstr("sync: --rig " + rig + ": the rig has no morph target 'mouth_")) << r.err;
  EXPECT_THAT(r.err, HasSubstr("its targets: ")) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out.path() / "take"));
}

TEST(BadOutput, FailedRunLeavesEarlierOutputsUntouched) {
  ScratchDir out("rerun");
  const CliResult ok = runCli({"sync", testAudio("demo.wav"), "--script", testAudio("demo.txt"), "-o",
                               out.path().string(), "--aligner", "energy", "-q"});
  ASSERT_EQ(ok.exitCode, kExitOk) << ok.err;
  const auto before = snapshot(out.path());
  ASSERT_TRUE(before.count("demo.words.tsv")) << "sync did not write demo.words.tsv";
  // Same NAME, a script that cannot fit: the old outputs must survive byte for byte.
  ScratchDir in("rerun-in");
  test::spit(in / "short.txt", "Printing.\n");
  const CliResult bad = runCli({"sync", testAudio("demo.wav"), "--script", in / "short.txt", "-o",
                                out.path().string(), "--aligner", "energy"});
  EXPECT_EQ(bad.exitCode, kExitInputError) << bad.err;
  EXPECT_EQ(snapshot(out.path()), before);
}

TEST(BadOutput, NoTemporaryFileLeftWhenAWriteFails) {
  ScratchDir out("blocked");
  // A folder where the keys file should go: renaming the finished temporary file over it fails.
  std::filesystem::create_directory(out.path() / "demo.keys.json");
  const CliResult r = runCli({"sync", testAudio("demo.wav"), "--script", testAudio("demo.txt"), "-o",
                              out.path().string(), "--aligner", "energy", "-q"});
  EXPECT_NE(r.exitCode, kExitOk);
  EXPECT_THAT(r.err, HasSubstr("demo.keys.json")) << r.err;
  for (const auto& name : test::listDir(out.path())) {
    EXPECT_THAT(name, Not(HasSubstr(".tmp"))) << "temporary file left: " << name;
    EXPECT_EQ(name.rfind(".speaku2-probe", 0), std::string::npos) << "probe file left: " << name;
  }
  // The outputs are one set: none of them is written when one cannot be (before, the words,
  // phones and chart were, and the keys were not).
  EXPECT_EQ(test::listDir(out.path()), std::vector<std::string>{"demo.keys.json"});
}

TEST(BadOutput, HistoryThatCannotBeWrittenLeavesNoOutputEither) {
  // OUTDIR/.speaku2 is a plain file: the timing history cannot be kept, so nothing is written
  // (the outputs used to be written, then the run failed).
  ScratchDir out("nohistory");
  test::spit(out / ".speaku2", "not a folder\n");
  const CliResult r = runCli({"sync", testAudio("demo.wav"), "--script", testAudio("demo.txt"), "-o",
                              out.path().string(), "--aligner", "energy", "-q"});
  EXPECT_EQ(r.exitCode, kExitInputError) << r.err;
  EXPECT_THAT(r.err, HasSubstr(".speaku2")) << r.err;
  EXPECT_EQ(test::listDir(out.path()), std::vector<std::string>{".speaku2"});
}

TEST(BadScript, AWordNoRuleCanSayIsNotedWithTheScriptAndLine) {
  // No character fails a run: letters no rule of the language reads are named in a note.
  ScratchDir in("cyrillic");
  test::spit(in / "line.txt", "Printing in\nПривет mir\n");
  const CliResult r = runCli({"sync", testAudio("LJ001-0002.wav"), "--script", in / "line.txt", "-o",
                              in / "out", "--aligner", "energy"});
  EXPECT_EQ(r.exitCode, kExitOk) << r.err;
  EXPECT_THAT(r.err, HasSubstr("word 'Привет' (" + (in / "line.txt") + " line 2): no letter rule of English reads "
                               "П р и в е т; left out of its pronunciation")) << r.err;
}

TEST(BadOptions, UnknownMapListsTheBuiltInOnesAndAForeignCalibrationIsNamed) {
  ScratchDir out("map");
  const CliResult map = runCli({"sync", testAudio("LJ001-0002.wav"), "--script", testAudio("LJ001-0002.txt"), "-o",
                                out.path().string(), "--map", "bogus", "-q"});
  EXPECT_EQ(map.exitCode, kExitUsage) << map.err;  // an unknown name is a usage error, as for --schema
  EXPECT_THAT(map.err, HasSubstr("map bogus: no such file and no built-in map of that name (built-in: ")) << map.err;
  EXPECT_THAT(map.err, HasSubstr("ten-viseme1")) << map.err;
  test::spit(out / "c.tsv", "aligner\tpsychic\nkind\tclass\toffset_ms\tboundaries\ninner\tall\t1\t10\n"
                            "start_after_pause\tall\t1\t10\nend_before_pause\tall\t1\t10\n");
  const CliResult cal = runCli({"sync", testAudio("LJ001-0002.wav"), "--script", testAudio("LJ001-0002.txt"), "-o",
                                out.path().string(), "--calibration", out / "c.tsv", "-q"});
  EXPECT_EQ(cal.exitCode, kExitInputError) << cal.err;
  EXPECT_THAT(cal.err, HasSubstr("names the aligner 'psychic', which is none of this program's")) << cal.err;
  EXPECT_EQ(test::listDir(out.path()), std::vector<std::string>{"c.tsv"});
}

TEST(BadScript, MissingScriptFile) {
  ScratchDir out("noscript");
  const CliResult r = runCli({"sync", testAudio("demo.wav"), "--script", "/nonexistent/lines.txt", "-o",
                              out.path().string()});
  EXPECT_EQ(r.exitCode, kExitInputError);
  EXPECT_THAT(r.err, HasSubstr("/nonexistent/lines.txt not found")) << r.err;
  EXPECT_TRUE(test::listDir(out.path()).empty());
}

// A --script value that looks like a path (a '/', an extension, a folder) but is no file is an
// error naming it, never aligned as the words "nonexist take one".
struct ScriptPathCase {
  const char* name;
  const char* command;  ///< sync or align
  std::function<std::string(const ScratchDir& dir)> value;
  std::vector<std::string> expected;
};

std::ostream& operator<<(std::ostream& os, const ScriptPathCase& c) { return os << c.name; }

class ScriptPathTest : public ::testing::TestWithParam<ScriptPathCase> {};

TEST_P(ScriptPathTest, IsAnErrorNotTheWords) {
  const ScriptPathCase& c = GetParam();
  ScratchDir in("script-path");
  ScratchDir out("script-path-out");
  const std::string value = c.value(in);
  const std::vector<std::string> args =
      std::string(c.command) == "sync"
          ? std::vector<std::string>{"sync", testAudio("demo.wav"), "--script", value, "-o", out.path().string(),
                                     "--aligner", "energy"}
          : std::vector<std::string>{"align", testAudio("demo.wav"), "--script", value, "--words",
                                     out / "x.words.tsv", "--aligner", "energy"};
  const CliResult r = runCli(args);
  EXPECT_EQ(r.exitCode, kExitInputError) << r.err;
  EXPECT_THAT(r.err, HasSubstr(value)) << r.err;
  for (const auto& e : c.expected) EXPECT_THAT(r.err, HasSubstr(e)) << "missing '" << e << "' in: " << r.err;
  EXPECT_TRUE(test::listDir(out.path()).empty());
}

INSTANTIATE_TEST_SUITE_P(
    Values, ScriptPathTest,
    ::testing::Values(
        ScriptPathCase{"no_extension_in_missing_folder", "sync", [](const ScratchDir&) { return std::string("/nonexist/take1"); },
                       {"script file /nonexist/take1 not found", "use --script-text for the words themselves"}},
        ScriptPathCase{"upper_case_txt", "sync", [](const ScratchDir& d) { return d / "take1.TXT"; }, {"not found"}},
        ScriptPathCase{"lab", "sync", [](const ScratchDir&) { return std::string("take1.lab"); },
                       {"script file take1.lab not found", "--script-text"}},
        ScriptPathCase{"folder", "sync", [](const ScratchDir& d) { return d.path().string(); },
                       {"is a folder, not a text file", "give the script's .txt file"}},
        ScriptPathCase{"align_other_extension", "align", [](const ScratchDir&) { return std::string("takes/x.txtx"); },
                       {"script file takes/x.txtx not found"}}),
    [](const auto& tp) { return std::string(tp.param.name); });

TEST(BadScript, WordsThatDoNotLookLikeAPathAreTheScript) {
  ScratchDir out("inline-script");
  const CliResult r = runCli({"align", testAudio("LJ001-0002.wav"), "--script", "in being comparatively modern.",
                              "--words", out / "w.tsv", "--aligner", "energy"});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  const std::string words = test::slurp(out / "w.tsv");
  EXPECT_EQ(std::count(words.begin(), words.end(), '\n'), 4) << words;
}

TEST(BadScript, NotUtf8) {
  ScratchDir in("latin1");
  ScratchDir out("latin1-out");
  test::spit(in / "latin1.txt", "Printing in the \xe9xhibition\n");  // Latin-1, not UTF-8
  const CliResult r = runCli({"sync", testAudio("demo.wav"), "--script", in / "latin1.txt", "-o", out.path().string()});
  EXPECT_EQ(r.exitCode, kExitInputError);
  EXPECT_THAT(r.err, HasSubstr("latin1.txt: line 1")) << r.err;
  EXPECT_THAT(r.err, HasSubstr("invalid UTF-8 byte 0xE9")) << r.err;
  EXPECT_THAT(r.err, HasSubstr("save the script as UTF-8")) << r.err;
  EXPECT_TRUE(test::listDir(out.path()).empty());
}

TEST(BadChart, FileThatIsNotUtf8IsNamedAsAChart) {
  // keys and sync --corrections read chart files; a Latin-1 one is named with its line and byte.
  ScratchDir in("latin1-chart");
  ScratchDir out("latin1-chart-out");
  test::spit(in / "take1.chart", "hi\\1\\4\ncaf\xe9\\5\\9\n");
  const CliResult r = runCli({"keys", in / "take1.chart", "-o", out.path().string()});
  EXPECT_EQ(r.exitCode, kExitInputError);
  EXPECT_THAT(r.err, HasSubstr("timing: " + (in / "take1.chart") + ": line 2, byte 4: invalid UTF-8 byte 0xE9; save the chart as UTF-8"))
      << r.err;
  EXPECT_TRUE(test::listDir(out.path()).empty());
}

TEST(BadScript, Utf16WithByteOrderMarkIsRead) {
  // Windows Notepad's "Unicode" encoding: UTF-16 LE after the byte order mark FF FE.
  ScratchDir in("utf16");
  ScratchDir out("utf16-out");
  const std::string utf8 = test::slurp(testAudio("LJ001-0002.txt"));
  std::string utf16 = "\xFF\xFE";
  for (const char c : utf8) utf16 += std::string{c, '\0'};  // the script is ASCII
  test::spit(in / "take.txt", utf16);
  const CliResult r = runCli({"align", testAudio("LJ001-0002.wav"), "--script", in / "take.txt", "--words",
                              out / "utf16.tsv", "--aligner", "energy"});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  const CliResult ref = runCli({"align", testAudio("LJ001-0002.wav"), "--script", testAudio("LJ001-0002.txt"),
                                "--words", out / "utf8.tsv", "--aligner", "energy"});
  ASSERT_EQ(ref.exitCode, kExitOk) << ref.err;
  const std::string words = test::slurp(out / "utf16.tsv");
  EXPECT_EQ(std::count(words.begin(), words.end(), '\n'), 4) << words;  // in being comparatively modern
  EXPECT_EQ(words, test::slurp(out / "utf8.tsv"));
}

TEST(BadOptions, UnknownAlignerIsAUsageError) {
    ScratchDir out("opts");
  const CliResult r = runCli({"sync", testAudio("demo.wav"), "--script", testAudio("demo.txt"), "-o", out.path().string(),
                        "--aligner", "bogus"});
  EXPECT_EQ(r.exitCode, kExitUsage);
  EXPECT_THAT(r.err, HasSubstr("unknown aligner 'bogus'; known: ")) << r.err;
  EXPECT_THAT(r.err, HasSubstr("energy")) << r.err;
  EXPECT_TRUE(test::listDir(out.path()).empty());
}

// Every numeric option with a range says what is wrong in words, not CLI11's "Value abc not in
// range 0.000000 to 17976931348623157..." with DBL_MAX in 309 digits.
struct NumberCase {
  const char* name;
  std::vector<std::string> args;  ///< the command line before the option
  const char* option;
  const char* value;
  const char* message;  ///< the whole first line of stderr
};

std::ostream& operator<<(std::ostream& os, const NumberCase& c) { return os << c.name; }

class BadNumberTest : public ::testing::TestWithParam<NumberCase> {};

TEST_P(BadNumberTest, SaysWhatIsWrongInWords) {
    const NumberCase& c = GetParam();
  ScratchDir out("numbers");
  std::vector<std::string> args = c.args;
  for (auto& a : args) {
    if (a.rfind("OUT", 0) == 0) a = out.path().string() + a.substr(3);
  }
  args.push_back(c.option);
  args.push_back(c.value);
  const CliResult r = runCli(args);
  EXPECT_EQ(r.exitCode, kExitUsage) << r.err;
  EXPECT_EQ(r.err.substr(0, r.err.find('\n')), c.message) << r.err;
  EXPECT_TRUE(test::listDir(out.path()).empty());
}

std::vector<NumberCase> numberCases() {
  const std::vector<std::string> sync = {"sync", testAudio("demo.wav"), "--script", testAudio("demo.txt"), "-o", "OUT"};
  const std::vector<std::string> align = {"align", testAudio("demo.wav"), "--script", testAudio("demo.txt"),
                                          "--words", "OUT/w.tsv"};
  const std::vector<std::string> keys = {"keys", testAudio("demo.chart.txt"), "-o", "OUT"};
  const std::vector<std::string> batch = {"batch", testAudio(""), "-o", "OUT"};
  return {
      {"sync_fps_zero", sync, "--fps", "0", "--fps: must be in [1, 1000] (got 0)"},
      {"sync_fps_negative", sync, "--fps", "-3", "--fps: must be in [1, 1000] (got -3)"},
      {"sync_fps_huge", sync, "--fps", "1e9", "--fps: must be in [1, 1000] (got 1e9)"},
      {"sync_fps_word", sync, "--fps", "abc", "--fps: 'abc' is not a number"},
      {"sync_fps_overflow", sync, "--fps", "1e999", "--fps: '1e999' is not a number"},
      {"sync_dominance", sync, "--dominance", "1.5", "--dominance: must be in [0, 1] (got 1.5)"},
      {"align_fps_zero", align, "--fps", "0", "--fps: must be in [1, 1000] (got 0)"},
      {"align_fps_word", align, "--fps", "abc", "--fps: 'abc' is not a number"},
      {"keys_fps_negative", keys, "--fps", "-3", "--fps: must be in [1, 1000] (got -3)"},
      {"keys_fps_below_one", keys, "--fps", "0.5", "--fps: must be in [1, 1000] (got 0.5)"},
      {"keys_dominance_word", keys, "--dominance", "x", "--dominance: 'x' is not a number"},
      {"batch_fps_word", batch, "--fps", "abc", "--fps: 'abc' is not a number"},
      {"batch_dominance", batch, "--dominance", "-0.1", "--dominance: must be in [0, 1] (got -0.1)"},
      {"batch_jobs_zero", batch, "--jobs", "0", "--jobs: must be at least 1 (got 0)"},
      {"batch_jobs_fraction", batch, "--jobs", "1.5", "--jobs: must be a whole number (got 1.5)"},
      {"batch_jobs_word", batch, "--jobs", "two", "--jobs: 'two' is not a number"},
  };
}

INSTANTIATE_TEST_SUITE_P(Options, BadNumberTest, ::testing::ValuesIn(numberCases()),
                         [](const auto& tp) { return std::string(tp.param.name); });

TEST(BadAudio, MissingAudioFile) {
  ScratchDir out("noaudio");
  const CliResult r = runCli({"sync", "/nonexistent/take1.wav", "--script", testAudio("demo.txt"), "-o",
                              out.path().string()});
  EXPECT_EQ(r.exitCode, kExitInputError);
  EXPECT_THAT(r.err, HasSubstr("/nonexistent/take1.wav: file not found")) << r.err;
}

}  // namespace
}  // namespace speaku2
