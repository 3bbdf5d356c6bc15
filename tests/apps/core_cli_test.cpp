// End-to-end tests of the core commands (phonemes, keys, schemas): the built speaku2 binary
// (SPEAKU2_BINARY) run on small inputs written here or bundled in tests/core/data. The
// dictionary is tests/core/data/g2p/mini.dict so the results do not depend on the CMUdict
// installed on the machine.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include <string>
#include <tuple>
#include <vector>

#include "run_cli.hpp"
#include "speaku2/core/keyframe.hpp"
#include "speaku2/core/viseme_schema.hpp"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using enum speaku2::apps::ExitCode;

const fs::path kSource = SPEAKU2_SOURCE_DIR;

/// True when a keys.json track ([[frame, value], ...]) has a key at `frame` with `value`.
bool hasKey(const nlohmann::json& track, int frame, double value) {
  for (const auto& k : track) {
    if (k[0] == frame && std::abs(k[1].get<double>() - value) < 1e-9) return true;
  }
  return false;
}
const std::string kMiniDict = (kSource / "tests/core/data/g2p/mini.dict").string();

using CliRun = speaku2::test::CliResult;

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// A scratch folder per test, removed at the end (also when the test fails).
class CoreCli : public ::testing::Test {
 protected:
  /// Runs `speaku2 ARGS` (no shell) and collects exit code, stdout, stderr.
  static CliRun run(const std::vector<std::string>& args) { return speaku2::test::runCli(args); }

  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }

  const speaku2::test::ScratchDir scratch_{"core-cli"};
  const fs::path dir_ = scratch_.path();
};

// ---- phonemes ------------------------------------------------------------------------------

TEST_F(CoreCli, PhonemesPrintsWordPhonemesAndSource) {
  const CliRun r = run({"phonemes", "--dict", kMiniDict, "Hello, ev'ry cat isn't 4"});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  EXPECT_EQ(r.out,
            "Hello\th AX l OW\tdict\n"          // mini.dict: HH AH0 L OW1 (AH0 is the schwa AX)
            "ev'ry\tEH v ' r IY\trules\n"       // the apostrophe trick: a hold
            "cat\tk AE t\tdict\n"
            "isn't\tIH z AH n t\tdict\n"        // a contraction in the dictionary: no hold
            "four\tf AO r\trules\n");           // numbers are expanded, then pronounced (CMUdict: F AO R)
  EXPECT_EQ(r.err, "");
}

TEST_F(CoreCli, PhonemesArpabetAndRulesOnly) {
  const CliRun arpabet = run({"phonemes", "--arpabet", "--dict", kMiniDict, "hello", "jab"});
  ASSERT_EQ(arpabet.exitCode, kExitOk) << arpabet.err;
  // AH0 (NRL AX) is written AH, h is HH, j is JH.
  EXPECT_EQ(arpabet.out, "hello\tHH AH L OW\tdict\njab\tJH AE B\trules\n");
  const CliRun rules = run({"phonemes", "--g2p", "rules", "--dict", kMiniDict, "IN", "HELLO"});
  ASSERT_EQ(rules.exitCode, kExitOk) << rules.err;
  EXPECT_EQ(rules.out, "IN\tIH n\trules\nHELLO\th EH l OW\trules\n");  // thesis §4.3.1
}

TEST_F(CoreCli, PhonemesPrintsTheFirstReadingAndNotesTheOthers) {
  const CliRun r = run({"phonemes", "--dict", kMiniDict, "Dr. Smith, 2024"});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  EXPECT_THAT(r.out, HasSubstr("doctor\t"));
  EXPECT_THAT(r.out, Not(HasSubstr("drive")));
  EXPECT_THAT(r.err, HasSubstr("note: \"Dr.\" may also be said \"drive\""));
  EXPECT_THAT(r.err, HasSubstr("note: \"2024\" may also be said \"two thousand twenty four\" or "
                               "\"two thousand and twenty four\""));
  EXPECT_THAT(r.err, Not(HasSubstr("Smith")));  // one reading: no note
}

TEST_F(CoreCli, PhonemesErrorsHaveExitCodesAndMessages) {
  const CliRun unknown = run({"phonemes", "--g2p", "dict", "--dict", kMiniDict, "cat", "zorblax"});
  EXPECT_EQ(unknown.exitCode, kExitInputError);
  EXPECT_THAT(unknown.err, HasSubstr("zorblax"));
  EXPECT_EQ(unknown.out, "") << "no partial output on error";
  const CliRun badMode = run({"phonemes", "--g2p", "guess", "cat"});
  EXPECT_EQ(badMode.exitCode, kExitUsage);
  EXPECT_THAT(badMode.err, HasSubstr("--g2p"));
  const CliRun missingDict = run({"phonemes", "--dict", "/nonexistent/cmu.dict", "cat"});
  EXPECT_EQ(missingDict.exitCode, kExitInputError);
  EXPECT_THAT(missingDict.err, HasSubstr("/nonexistent/cmu.dict"));
  const CliRun noWords = run({"phonemes", "--dict", kMiniDict, ", ."});
  EXPECT_EQ(noWords.exitCode, kExitInputError);
  EXPECT_THAT(noWords.err, HasSubstr("no words to pronounce"));
}

// ---- keys ----------------------------------------------------------------------------------

TEST_F(CoreCli, KeysWritesJsonAndMelIntoTheOutputFolder) {
  // cat 20-27 at 24 fps: k@20 (KG), AE@23 (EH), t@25 (NLTD), rest at 18 and 27
  // (tests/golden/keys/uneven_division.tsv).
  const fs::path chart = write("scene1.chart.txt", "cat\\20\\27\\None\n");
  fs::create_directories(dir_ / "out");
  const CliRun r = run({"keys", chart.string(), "--dict", kMiniDict, "--blendshape", "faceShapes", "-o", (dir_ / "out").string()});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  EXPECT_THAT(r.out, HasSubstr("keys: 1 words (0 lexicon, 1 dict, 0 rules), schema ten (10 targets)"));
  EXPECT_THAT(r.out, HasSubstr("wrote " + (dir_ / "out" / "scene1.keys.json").string()));
  const auto json = nlohmann::json::parse(readFile(dir_ / "out" / "scene1.keys.json"));
  EXPECT_EQ(json["format"], "speaku2.keys");
  EXPECT_EQ(json["fps"], 24.0);
  EXPECT_EQ(json["blendshape"], "faceShapes");
  EXPECT_EQ(json["frames"], nlohmann::json::parse("[18, 27]"));
  EXPECT_EQ(json["targets"]["KG"], nlohmann::json::parse("[[18, 0.0], [20, 0.6], [23, 0.0], [25, 0.0], [27, 0.0]]"));
  EXPECT_EQ(json["targets"]["EH"], nlohmann::json::parse("[[18, 0.0], [20, 0.0], [23, 0.6], [25, 0.0], [27, 0.0]]"));
  EXPECT_EQ(json["targets"].size(), 10u);
  const std::string mel = readFile(dir_ / "out" / "scene1.mel");
  EXPECT_THAT(mel, HasSubstr("string $node = \"faceShapes\";"));
  EXPECT_THAT(mel, HasSubstr("currentUnit -time film;"));
  EXPECT_THAT(mel, HasSubstr("setKeyframe -time 20 -value 0.6 -inTangentType linear -outTangentType linear "
                             "-attribute \"KG\" $node;"));
}

TEST_F(CoreCli, KeysUsesMapFpsDominanceAndPerWordDominance) {
  // TSV chart in seconds at 30 fps: cat 0.5-0.8 s = frames 15-24, D 9, n 3 -> parity 3:
  // k@15, AE@18, t@21 at the chart's dominance 0.9; dog 1.5-1.8 s (45-54) at --dominance 0.4.
  const fs::path chart = write("take.tsv", "0.5\t0.8\tcat\t0.9\n1.5\t1.8\tdog\n");
  const CliRun r = run({"keys", chart.string(), "--fps", "30", "--dominance", "0.4", "--map", "ten-mouth", "--dict", kMiniDict, "-o", dir_.string()});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  const auto json = nlohmann::json::parse(readFile(dir_ / "take.keys.json"));
  EXPECT_EQ(json["fps"], 30.0);
  ASSERT_TRUE(json["targets"].contains("mouth_KG"));
  const auto& t = json["targets"];
  EXPECT_TRUE(hasKey(t["mouth_KG"], 15, 0.9)) << t["mouth_KG"].dump();
  EXPECT_TRUE(hasKey(t["mouth_EH"], 18, 0.9)) << t["mouth_EH"].dump();
  EXPECT_TRUE(hasKey(t["mouth_NLTD"], 21, 0.9)) << t["mouth_NLTD"].dump();
  // dog: d@45 (NLTD 0.4), AO@48 (AO 0.4), g@51 (KG 0.4); a pause before it: all 0 at 24 and 42.
  EXPECT_TRUE(hasKey(t["mouth_NLTD"], 45, 0.4)) << t["mouth_NLTD"].dump();
  EXPECT_TRUE(hasKey(t["mouth_AO"], 48, 0.4)) << t["mouth_AO"].dump();
  EXPECT_TRUE(hasKey(t["mouth_KG"], 51, 0.4)) << t["mouth_KG"].dump();
  EXPECT_TRUE(hasKey(t["mouth_KG"], 24, 0.0) && hasKey(t["mouth_KG"], 42, 0.0)) << t["mouth_KG"].dump();
  EXPECT_THAT(readFile(dir_ / "take.mel"), HasSubstr("currentUnit -time ntsc;"));
}

TEST_F(CoreCli, KeysAtARateMayaHasNoUnitForWriteTheJsonAndSaySo) {
  const fs::path chart = write("take27.txt", "cat\\20\\27\\None\n");
  const CliRun r = run({"keys", chart.string(), "--fps", "27", "--dict", kMiniDict, "-o", dir_.string()});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "take27.keys.json"));
  EXPECT_FALSE(fs::exists(dir_ / "take27.mel"));
  EXPECT_THAT(r.out, HasSubstr("note: take27.mel not written: Maya has no time unit for 27 fps"));
  EXPECT_THAT(r.out, Not(HasSubstr("wrote " + (dir_ / "take27.mel").string())));
}

TEST_F(CoreCli, KeysBadInputExitCodesAndMessages) {
  const fs::path bad = write("bad.txt", "hi\\1\\2\\None\nyo\\30\\20\\None\n");
  const CliRun order = run({"keys", bad.string(), "--dict", kMiniDict, "-o", dir_.string()});
  EXPECT_EQ(order.exitCode, kExitInputError);
  EXPECT_THAT(order.err, HasSubstr("bad.txt: line 2: end frame 20 is before start frame 30 for 'yo'"));
  EXPECT_FALSE(fs::exists(dir_ / "bad.keys.json")) << "no output on error";

  const fs::path good = write("good.txt", "cat\\20\\27\\None\n");
  // A missing output folder is created, as sync does; not for a chart it refuses.
  const CliRun badNoDir = run({"keys", bad.string(), "--dict", kMiniDict, "-o", (dir_ / "new" / "keys").string()});
  EXPECT_EQ(badNoDir.exitCode, kExitInputError);
  EXPECT_FALSE(fs::exists(dir_ / "new"));
  const CliRun noDir = run({"keys", good.string(), "--dict", kMiniDict, "-o", (dir_ / "new" / "keys").string()});
  EXPECT_EQ(noDir.exitCode, kExitOk) << noDir.err;
  EXPECT_TRUE(fs::exists(dir_ / "new" / "keys" / "good.keys.json"));
  EXPECT_TRUE(fs::exists(dir_ / "new" / "keys" / "good.mel"));
  const CliRun underFile = run({"keys", good.string(), "--dict", kMiniDict, "-o", (good / "keys").string()});
  EXPECT_EQ(underFile.exitCode, kExitInputError);
  EXPECT_THAT(underFile.err, HasSubstr("is a file, not a folder"));

  const CliRun dominance = run({"keys", good.string(), "--dominance", "1.5", "-o", dir_.string()});
  EXPECT_EQ(dominance.exitCode, kExitUsage);
  EXPECT_THAT(dominance.err, HasSubstr("--dominance"));

  const CliRun schema = run({"keys", good.string(), "--schema", "twelve", "--dict", kMiniDict, "-o", dir_.string()});
  EXPECT_NE(schema.exitCode, kExitOk);
  EXPECT_THAT(schema.err, HasSubstr("twelve"));

  const fs::path map = write("rig.map", "MBP\tlips\nNLTD\tlips\n");
  const CliRun badMap = run({"keys", good.string(), "--map", map.string(), "--dict", kMiniDict, "-o", dir_.string()});
  EXPECT_EQ(badMap.exitCode, kExitInputError);
  EXPECT_THAT(badMap.err, HasSubstr("rig.map: line 2: target 'lips' is named twice"));

  // Overlapping words: rejected as sync --corrections rejects them, naming the file and line,
  // instead of keyframed with the earlier word's phonemes cut.
  for (const auto& [name, text, message] :
       {std::tuple{"overlap.chart.txt", "hello\\0\\10\\None\ncat\\5\\20\\Happy\n",
                   ": line 2: 'hello' (frames 0-10) and 'cat' (frames 5-20) overlap; move one boundary so that "
                   "'hello' ends before 'cat' starts"},
        std::tuple{"overlap.words.tsv", "0\t0.42\thello\n# a comment\n0.2\t0.8\tcat\n",
                   ": line 3: 'hello' (0.000-0.420 s) and 'cat' (0.200-0.800 s) overlap; move one boundary"}}) {
    const fs::path chart = write(name, text);
    const CliRun overlap = run({"keys", chart.string(), "--dict", kMiniDict, "-o", dir_.string()});
    EXPECT_EQ(overlap.exitCode, kExitInputError) << overlap.err;
    EXPECT_THAT(overlap.err, HasSubstr("speaku2: error: keys: " + chart.string() + message));
    EXPECT_FALSE(fs::exists(dir_ / "overlap.keys.json")) << "no output on error";
    EXPECT_FALSE(fs::exists(dir_ / "overlap.mel")) << "no output on error";
  }

  // A missing input file is bad input (1), as a missing recording or script is for sync.
  const CliRun missing = run({"keys", (dir_ / "nope.txt").string(), "-o", dir_.string()});
  EXPECT_EQ(missing.exitCode, kExitInputError);
  EXPECT_THAT(missing.err, HasSubstr("speaku2: error: keys: chart " + (dir_ / "nope.txt").string() +
                                     " not found; check the path"));
}

// ---- schemas and --help ----------------------------------------------------------------------

TEST_F(CoreCli, SchemasListsAndPrintsGroups) {
  const CliRun list = run({"schemas"});
  ASSERT_EQ(list.exitCode, kExitOk) << list.err;
  EXPECT_THAT(list.out, HasSubstr("ten\t10 groups\tMBP NLTD FV TH KG SHCH WR EH AO IY\n"));
  EXPECT_THAT(list.out, HasSubstr("sixteen\t16 groups\t"));
  const CliRun ten = run({"schemas", "10"});
  ASSERT_EQ(ten.exitCode, kExitOk) << ten.err;
  EXPECT_THAT(ten.out, HasSubstr("MBP\tm b p\t"));
  const CliRun bad = run({"schemas", "nosuch"});
  EXPECT_NE(bad.exitCode, kExitOk);
  EXPECT_THAT(bad.err, HasSubstr("nosuch"));
}

struct HelpCase {
  const char* command;
  std::vector<std::string> mustMention;  // option names and their defaults/units
};

class CoreCliHelp : public CoreCli, public ::testing::WithParamInterface<HelpCase> {};

// The built-in schemas, maps and strategies a help text names come from their lists: a schema
// or map file added to core/data/ shows up in --help without a code change.
TEST_F(CoreCli, HelpNamesEveryBuiltInSchemaMapAndStrategy) {
  for (const char* command : {"sync", "batch", "keys"}) {
    const CliRun r = run({std::string(command), "--help"});
    ASSERT_EQ(r.exitCode, kExitOk) << r.err;
    for (const auto& n : speaku2::core::builtinSchemaNames()) EXPECT_THAT(r.out, HasSubstr(n)) << command;
    for (const auto& n : speaku2::core::builtinMapNames()) EXPECT_THAT(r.out, HasSubstr(n)) << command;
    for (const auto& n : speaku2::core::keyframeStrategyNames()) EXPECT_THAT(r.out, HasSubstr(n + " = ")) << command;
  }
}

TEST_P(CoreCliHelp, ExplainsEveryOptionWithDefault) {
  const CliRun r = run({std::string(GetParam().command), "--help"});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  for (const auto& s : GetParam().mustMention) EXPECT_THAT(r.out, HasSubstr(s)) << GetParam().command;
}

INSTANTIATE_TEST_SUITE_P(
    Commands, CoreCliHelp,
    ::testing::Values(
        HelpCase{"phonemes", {"--g2p", "=auto", "--arpabet", "default: NRL", "--dict", "cmudict-en-us.dict",
                              "--lexicon", "default: none", "--rules", "default: built-in"}},
        HelpCase{"keys", {"--fps", "=24", "Frames per second", "--schema", "=10", "--map", "default: targets named",
                          "--dominance", "0.6 classic", "[0, 1]", "--blendshape", "=visemes", "--strategy", "=classic",
                          "--g2p", "--chart-format", "=auto", "-o", "docs/charts.md"}},
        HelpCase{"schemas", {"schema", "default: list all"}}),
    [](const auto& paramInfo) { return std::string(paramInfo.param.command); });

}  // namespace

// ---- start-up ------------------------------------------------------------------------------

// The web server's libraries (cpp-httplib and the OpenSSL, zlib and brotli it brings) are in
// the module `speaku2 edit` loads, not in the executable every other command starts (4.7 ms
// and ~250 page faults per process): the executable's dynamic dependencies, as ldd lists them.
TEST(StartUp, TheExecutableDoesNotLoadTheWebServersLibraries) {
  std::FILE* pipe = ::popen((std::string("ldd '") + SPEAKU2_BINARY + "'").c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string libs;
  char buf[512];
  while (std::fgets(buf, sizeof buf, pipe)) libs += buf;
  ASSERT_EQ(::pclose(pipe), 0) << libs;
  EXPECT_THAT(libs, ::testing::HasSubstr("libsndfile"));  // ldd listed the libraries at all
  EXPECT_THAT(libs, ::testing::Not(::testing::HasSubstr("libcpp-httplib")));
  EXPECT_THAT(libs, ::testing::Not(::testing::HasSubstr("libssl")));
  EXPECT_THAT(libs, ::testing::Not(::testing::HasSubstr("libcrypto")));
}
