// The promises of docs/reliability.md end to end: every write checked (standard output
// included), usage errors exit 2 whatever the option, conflicting and empty options named,
// summaries never lost, --resume redoes damaged outputs, eval/calibrate isolate a bad file.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "run_cli.hpp"

using enum speaku2::apps::ExitCode;

namespace speaku2 {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using test::CliResult;
using test::runCli;
using test::ScratchDir;
using test::testAudio;


std::string repeated(const std::string& s, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) out += s;
  return out;
}

struct StdoutCase {
  const char* name;
  std::vector<std::string> args;  ///< run in a scratch folder
};

class StdoutWriteError : public ::testing::TestWithParam<StdoutCase> {};

// /dev/full fails every write with ENOSPC, as `> file` on a full disk does.
TEST_P(StdoutWriteError, IsExit3WithTheSystemsMessage) {
  ScratchDir dir("stdout");
  const CliResult r = runCli(GetParam().args, {.workingDir = dir.path(), .stdoutFile = "/dev/full"});
  EXPECT_EQ(r.exitCode, kExitFailure) << r.err;
  EXPECT_THAT(r.err, HasSubstr("writing to standard output failed: No space left on device"));
}

INSTANTIATE_TEST_SUITE_P(
    Commands, StdoutWriteError,
    ::testing::Values(StdoutCase{"phonemes", {"phonemes", "hello"}}, StdoutCase{"schemas", {"schemas"}},
                      StdoutCase{"schemaGroups", {"schemas", "16"}},
                      StdoutCase{"keysPaths", {"keys", testAudio("demo.chart.txt"), "-o", "keys"}},
                      StdoutCase{"longOutput", {"phonemes", repeated("hello ", 4000)}}),  // > the 16 KiB buffer
    [](const auto& paramInfo) { return std::string(paramInfo.param.name); });

TEST(ExitCodes, AnUnknownMapNameIsAUsageErrorLikeAnUnknownSchema) {
  ScratchDir dir("map");
  const CliResult map = runCli({"keys", testAudio("demo.chart.txt"), "-o", dir / "out", "--map", "nosuchmap"});
  EXPECT_EQ(map.exitCode, kExitUsage) << map.err;
  EXPECT_THAT(map.err, HasSubstr("nosuchmap"));
  const CliResult schema = runCli({"keys", testAudio("demo.chart.txt"), "-o", dir / "out", "--schema", "99"});
  EXPECT_EQ(schema.exitCode, kExitUsage) << schema.err;
  // A value that is a path is a missing file: bad input.
  const CliResult file = runCli({"keys", testAudio("demo.chart.txt"), "-o", dir / "out", "--map", dir / "no.tsv"});
  EXPECT_EQ(file.exitCode, kExitInputError) << file.err;
  EXPECT_THAT(file.err, HasSubstr("no.tsv"));
}

TEST(ExitCodes, AnUnknownCommandIsNamed) {
  const CliResult r = runCli({"frobnicate"});
  EXPECT_EQ(r.exitCode, kExitUsage);
  EXPECT_THAT(r.err, HasSubstr("unknown command 'frobnicate'"));
  EXPECT_THAT(r.err, HasSubstr("sync"));
  EXPECT_THAT(r.err, Not(HasSubstr("A subcommand is required")));
}

struct ConflictCase {
  const char* name;
  std::vector<std::string> args;
  std::vector<std::string> mentions;
};

class ConflictingOrEmptyOption : public ::testing::TestWithParam<ConflictCase> {};

TEST_P(ConflictingOrEmptyOption, IsAUsageErrorNamingTheOptions) {
  const CliResult r = runCli(GetParam().args);
  EXPECT_EQ(r.exitCode, kExitUsage) << r.err;
  for (const auto& m : GetParam().mentions) EXPECT_THAT(r.err, HasSubstr(m));
}

const std::string kDemo = testAudio("demo.wav");
const std::string kDemoTxt = testAudio("demo.txt");

INSTANTIATE_TEST_SUITE_P(
    Options, ConflictingOrEmptyOption,
    ::testing::Values(
        ConflictCase{"scriptThenText", {"sync", kDemo, "--script", kDemoTxt, "--script-text", "hi", "-o", "/tmp/x"},
                     {"--script", "--script-text", "excludes"}},
        ConflictCase{"textThenScript", {"sync", kDemo, "--script-text", "hi", "--script", kDemoTxt, "-o", "/tmp/x"},
                     {"--script", "--script-text", "excludes"}},
        ConflictCase{"alignBoth", {"align", kDemo, "--script", kDemoTxt, "--script-text", "hi", "--words", "/tmp/w.tsv"},
                     {"--script", "--script-text"}},
        ConflictCase{"emptyOut", {"sync", kDemo, "--script", kDemoTxt, "-o", ""}, {"--out", "an empty value"}},
        ConflictCase{"emptyFormat", {"sync", kDemo, "--script", kDemoTxt, "-o", "/tmp/x", "--format", ""},
                     {"--format", "an empty value"}},
        ConflictCase{"keysEmptyOut", {"keys", testAudio("demo.chart.txt"), "-o", ""}, {"an empty value"}},
        ConflictCase{"batchQuietAndProgress", {"batch", "in", "-o", "/tmp/x", "-q", "--progress", "bar"},
                     {"--quiet", "--progress"}}),
    [](const auto& paramInfo) { return std::string(paramInfo.param.name); });

TEST(BatchQuiet, TakesMinusQLikeSyncAlignAndEval) {
  ScratchDir dir("batchq");
  fs::create_directories(dir.path() / "in");
  fs::copy_file(testAudio("LJ001-0002.wav"), dir.path() / "in" / "a.wav");
  fs::copy_file(testAudio("LJ001-0002.txt"), dir.path() / "in" / "a.txt");
  const CliResult r = runCli({"batch", dir / "in", "-o", dir / "out", "-q", "--aligner", "energy", "--format", "words"});
  EXPECT_EQ(r.exitCode, kExitOk) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_THAT(r.out, HasSubstr("batch: 1 ok"));
}

TEST(EvalIsolation, AMalformedLabelFileFailsThatFileOnlyExit4) {
  ScratchDir dir("evalbad");
  for (const std::string ext : {".wav", ".txt", ".words.tsv"}) {
    fs::copy_file(testAudio("LJ001-0001" + ext), dir.path() / ("good" + ext));
    fs::copy_file(testAudio("LJ001-0003" + ext), dir.path() / ("good2" + ext));
    fs::copy_file(testAudio("LJ001-0002" + ext), dir.path() / ("bad" + ext));
  }
  test::spit(dir.path() / "bad.words.tsv", "0.1\t0.5\tin\nnot a label line\n");
  const CliResult eval = runCli({"eval", "--data", dir.path().string(), "--aligner", "energy", "--per-file", "-q"});
  EXPECT_EQ(eval.exitCode, kExitPartialFailure) << eval.err;
  EXPECT_THAT(eval.out, HasSubstr("| good |"));
  EXPECT_THAT(eval.out, HasSubstr("bad.words.tsv: line 2"));
  const CliResult cal = runCli({"calibrate", "--data", dir.path().string(), "--aligner", "energy", "-o", dir / "cal.tsv"});
  EXPECT_THAT(cal.err, HasSubstr("bad left out"));
  EXPECT_THAT(cal.err, HasSubstr("bad.words.tsv: line 2"));
  EXPECT_EQ(cal.exitCode, kExitPartialFailure) << cal.err;
  EXPECT_TRUE(fs::exists(dir.path() / "cal.tsv")) << "measured on the two good files";
}


// ---- messages that name the right place and the right cause ----------------------------------

void putLe(std::string& b, std::size_t at, std::uint32_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) b[at + std::size_t(i)] = char((v >> (8 * i)) & 0xff);
}

/// A 16-bit PCM stereo WAV of demo.wav's samples, the right channel the left one inverted.
std::string antiphaseStereo() {
  const std::string mono = test::slurp(testAudio("demo.wav"));
  const std::string pcm = mono.substr(44, 16000 * 2 * 2);  // two seconds
  std::string data;
  for (std::size_t i = 0; i + 1 < pcm.size(); i += 2) {
    const auto v = std::int16_t(std::uint8_t(pcm[i]) | (std::uint8_t(pcm[i + 1]) << 8));
    const auto inv = std::int16_t(v == INT16_MIN ? INT16_MAX : -v);
    data += pcm.substr(i, 2);
    data += char(std::uint16_t(inv) & 0xff);
    data += char(std::uint16_t(inv) >> 8);
  }
  std::string h = std::string("RIFF", 4) + std::string(4, '\0') + "WAVEfmt " + std::string("\x10\0\0\0\x01\0\x02\0", 8) +
      std::string(4, '\0') + std::string(4, '\0') + std::string("\x04\0\x10\0", 4) + "data" + std::string(4, '\0');
  putLe(h, 4, std::uint32_t(36 + data.size()), 4);
  putLe(h, 24, 16000, 4);
  putLe(h, 28, 16000 * 4, 4);
  putLe(h, 40, std::uint32_t(data.size()), 4);
  return h + data;
}

TEST(Messages, AnAntiphaseStereoFileIsSaidToCancelNotToBeSilent) {
  ScratchDir dir("antiphase");
  test::spit(dir.path() / "take.wav", antiphaseStereo());
  const CliResult r = runCli({"sync", dir / "take.wav", "--script-text", "printing in the", "-o", dir / "out"});
  EXPECT_EQ(r.exitCode, kExitInputError) << r.err;
  EXPECT_THAT(r.err, HasSubstr("channels cancel each other when mixed to mono"));
  EXPECT_THAT(r.err, Not(HasSubstr("silent")));
}

TEST(Messages, ASymlinkLoopAndAProcFileAreNotMissingOrEmpty) {
  ScratchDir dir("links");
  fs::create_symlink("loop.wav", dir.path() / "loop.wav");
  const CliResult loop = runCli({"sync", dir / "loop.wav", "--script-text", "hello", "-o", dir / "out"});
  EXPECT_EQ(loop.exitCode, kExitInputError);
  EXPECT_THAT(loop.err, HasSubstr("Too many levels of symbolic links"));
  EXPECT_THAT(loop.err, Not(HasSubstr("not found")));
  fs::create_symlink("gone.wav", dir.path() / "dangling.wav");
  const CliResult dangling = runCli({"sync", dir / "dangling.wav", "--script-text", "hello", "-o", dir / "out"});
  EXPECT_THAT(dangling.err, HasSubstr("is a symbolic link to gone.wav, which does not exist"));
  const CliResult proc = runCli({"sync", "/proc/self/status", "--script-text", "hello", "-o", dir / "out"});
  EXPECT_EQ(proc.exitCode, kExitInputError);
  EXPECT_THAT(proc.err, Not(HasSubstr("empty")));
  EXPECT_THAT(proc.err, HasSubstr("not an audio file"));
}

TEST(Messages, AHugeChartNumberIsReadable) {
  ScratchDir dir("huge");
  test::spit(dir.path() / "take.chart.txt", "hello\\0\\10\\None\nthere\\12\\1e308\\None\n");
  const CliResult r = runCli({"keys", dir / "take.chart.txt", "-o", dir / "out"});
  EXPECT_EQ(r.exitCode, kExitInputError) << r.err;
  EXPECT_THAT(r.err, HasSubstr("more than a million hours"));
  EXPECT_LT(r.err.size(), 400u) << r.err;
}

TEST(Messages, AnOversizedLexiconEntryNamesTheLexiconLine) {
  ScratchDir dir("lex");
  test::spit(dir.path() / "lex.txt", "hello HH AH L OW\n" + std::string(150, 'a') + " AA\n");
  const CliResult r = runCli({"phonemes", "--lexicon", dir / "lex.txt", "hello"});
  EXPECT_EQ(r.exitCode, kExitInputError) << r.err;
  EXPECT_THAT(r.err, HasSubstr("lex.txt: line 2: the word \"aaaaaaaaaaaaaaaaaaaa...\" has 150 characters"));
  EXPECT_THAT(r.err, Not(HasSubstr("put spaces between the words"))) << "not the script's advice";
}

TEST(Messages, ATooLongNameSaysSoNotPermissions) {
  ScratchDir dir("longname");
  const CliResult r = runCli({"sync", testAudio("LJ001-0002.wav"), "--script", testAudio("LJ001-0002.txt"), "-o",
                              dir / "out", "--name", std::string(260, 'n'), "--aligner", "energy", "--format", "words"});
  EXPECT_NE(r.exitCode, kExitOk);
  EXPECT_THAT(r.err, HasSubstr("File name too long"));
  EXPECT_THAT(r.err, Not(HasSubstr("permissions")));
}

TEST(Messages, BatchFolderAndManifestMistakesNameTheirCause) {
  ScratchDir dir("batchmsg");
  const fs::path in = dir.path() / "in";
  fs::create_directories(in / "adir.wav");
  fs::copy_file(testAudio("LJ001-0002.txt"), in / "adir.txt");
  fs::copy_file(testAudio("LJ001-0002.wav"), in / "a.chart.wav");
  fs::copy_file(testAudio("LJ001-0002.txt"), in / "a.chart.txt");
  const CliResult folder = runCli({"batch", in.string(), "-o", dir / "out", "-q", "--aligner", "energy", "--format", "words"});
  EXPECT_EQ(folder.exitCode, kExitPartialFailure) << folder.out << folder.err;
  const std::string summary = test::slurp(dir.path() / "out" / "batch-summary.tsv");
  EXPECT_THAT(summary, HasSubstr("adir.wav is a folder, not an audio file"));
  EXPECT_THAT(summary, HasSubstr("a.chart\tok"));
  // A recording given as INPUT.
  const CliResult wav = runCli({"batch", testAudio("demo.wav"), "-o", dir / "out2"});
  EXPECT_EQ(wav.exitCode, kExitInputError);
  EXPECT_THAT(wav.err, HasSubstr("is a recording, not a folder or a manifest"));
  EXPECT_THAT(wav.err, Not(HasSubstr("control character")));
  // A manifest line whose script column is empty.
  test::spit(dir.path() / "list.tsv", testAudio("LJ001-0002.wav") + "\t\tname1\n");
  const CliResult manifest = runCli({"batch", dir / "list.tsv", "-o", dir / "out3", "-q"});
  EXPECT_EQ(manifest.exitCode, kExitPartialFailure);
  const std::string rows = test::slurp(dir.path() / "out3" / "batch-summary.tsv");
  EXPECT_THAT(rows, HasSubstr("line 1: the script column (column 2) is empty"));
  EXPECT_THAT(rows, Not(HasSubstr("found 1")));
}


TEST(Messages, AWordListedTwiceInALexiconIsANoteNamingBothLines) {
  ScratchDir dir("lexdup");
  test::spit(dir.path() / "lex.txt", "tomato T AH M EY T OW\nhello HH AH L OW\nTomato T AH M AA T OW\n");
  const CliResult r = runCli({"phonemes", "--lexicon", dir / "lex.txt", "--arpabet", "tomato"});
  EXPECT_EQ(r.exitCode, kExitOk) << r.err;
  EXPECT_THAT(r.err, HasSubstr("lex.txt: line 3: 'Tomato' is also on line 1; line 1's pronunciation is used"));
  EXPECT_THAT(r.out, HasSubstr("EY"));
}


TEST(Messages, ARigWithAFieldOfTheWrongJsonTypeIsBadInputNotAnInternalError) {
  // Found by fuzz_glb: a node's "mesh" of another type escaped as nlohmann's type_error.
  const std::string rig = std::string(SPEAKU2_SOURCE_DIR) + "/tests/fuzz/corpus/glb/regression-mesh-type";
  ScratchDir dir("rigtype");
  fs::copy_file(rig, dir.path() / "rig.glb");
  const CliResult r = runCli({"sync", testAudio("LJ001-0002.wav"), "--script", testAudio("LJ001-0002.txt"), "-o",
                              dir / "out", "--aligner", "energy", "--rig", dir / "rig.glb", "-q"});
  EXPECT_EQ(r.exitCode, kExitInputError) << r.err;
  EXPECT_THAT(r.err, HasSubstr("rig.glb"));
  EXPECT_THAT(r.err, Not(HasSubstr("internal error")));
}

}  // namespace
}  // namespace speaku2
