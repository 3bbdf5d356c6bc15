// `speaku2 qc` end to end: keys made by `speaku2 keys` from the demo's labelled words, measured
// against its labelled phones; and bad input named with its exit code.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "run_cli.hpp"

using ::testing::HasSubstr;
using ::testing::Not;
using enum speaku2::apps::ExitCode;

namespace speaku2 {
namespace {

using test::ScratchDir;
using test::testAudio;

/// Keys of the demo's word labels at `dominance`: OUT/demo.keys.json.
std::string demoKeys(const ScratchDir& out, const std::string& dominance) {
  const auto r = test::runCli({"keys", testAudio("demo.words.tsv"), "--schema", "16", "--dominance", dominance,
                               "-o", out.path().string()});
  EXPECT_EQ(r.exitCode, kExitOk) << r.err;
  return out / "demo.keys.json";
}

TEST(QcCli, PrintsTheFiguresOfClassicKeys) {
  ScratchDir out("qc-cli");
  const auto r = test::runCli({"qc", demoKeys(out, "0.6"), "--phones", testAudio("demo.phones.tsv"), "--audio",
                               testAudio("demo.wav")});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  for (const char* row : {"| bilabial closure (>= 0.9) | 0.0% | 0 of 7 P/B/M |", "| labiodental closure",
                          "| short activations (< 2 frames) |", "| viseme agreement |", "| rest in pauses",
                          "| weight change per frame, mean |", "| lead of P/B/M, median ms |",
                          "classic keys, schema sixteen, 24 fps"}) {
    EXPECT_THAT(r.out, HasSubstr(row)) << row << " not in:\n" << r.out;
  }
  EXPECT_THAT(r.out, Not(HasSubstr("audio length unknown"))) << "--audio gives it";
}

TEST(QcCli, JsonCountsAndFullDominanceCloses) {
  ScratchDir out("qc-json");
  const auto soft = test::runCli({"qc", demoKeys(out, "0.6"), "--phones", testAudio("demo.phones.tsv"), "--json"});
  ASSERT_EQ(soft.exitCode, kExitOk) << soft.err;
  const auto a = nlohmann::json::parse(soft.out);
  EXPECT_EQ(a["bilabial_phones"], 7);
  EXPECT_EQ(a["bilabial_closure"], 0.0) << "classic keys peak at the dominance, 0.6 < 0.9";
  EXPECT_GT(a["speech_frames"].get<int>(), 100);
  EXPECT_EQ(a["weight_change_max"].get<double>() > 0.0, true);
  const auto full = test::runCli({"qc", demoKeys(out, "1.0"), "--phones", testAudio("demo.phones.tsv"), "--json"});
  ASSERT_EQ(full.exitCode, kExitOk) << full.err;
  const auto b = nlohmann::json::parse(full.out);
  EXPECT_GT(b["bilabial_closure"].get<double>(), 0.0) << full.out;
  EXPECT_EQ(b["viseme_agreement"], a["viseme_agreement"]) << "dominance does not change which viseme is strongest";
}

TEST(QcCli, BadInputIsNamed) {
  ScratchDir dir("qc-bad");
  test::spit(dir / "bad.keys.json", R"({"format": "speaku2.timing", "version": 1})");
  const auto bad = test::runCli({"qc", dir / "bad.keys.json", "--phones", testAudio("demo.phones.tsv")});
  EXPECT_EQ(bad.exitCode, kExitInputError);
  EXPECT_THAT(bad.err, HasSubstr("keys: " + (dir / "bad.keys.json") + ": format: expected \"speaku2.keys\""))
      << bad.err;
  const std::string keys = demoKeys(dir, "0.6");
  const auto missing = test::runCli({"qc", keys, "--phones", dir / "none.phones.tsv"});
  EXPECT_EQ(missing.exitCode, kExitInputError);
  EXPECT_THAT(missing.err, HasSubstr("qc: phone labels " + (dir / "none.phones.tsv") + " not found"))
      << missing.err;
  test::spit(dir / "x.phones.tsv", "0.1\t0.05\tP\n");
  const auto backwards = test::runCli({"qc", keys, "--phones", dir / "x.phones.tsv"});
  EXPECT_EQ(backwards.exitCode, kExitInputError);
  EXPECT_THAT(backwards.err, HasSubstr("x.phones.tsv: line 1")) << backwards.err;
  const auto both = test::runCli({"qc", keys, "--phones", testAudio("demo.phones.tsv"), "--audio-sec", "3",
                                  "--audio", testAudio("demo.wav")});
  EXPECT_EQ(both.exitCode, kExitUsage) << "--audio and --audio-sec exclude each other";
  const auto otherSchema = test::runCli({"qc", keys, "--phones", testAudio("demo.phones.tsv"), "--schema", "10"});
  EXPECT_EQ(otherSchema.exitCode, kExitInputError);
  EXPECT_THAT(otherSchema.err, HasSubstr("which schema ten has not")) << otherSchema.err;
}

TEST(QcCli, ReadsTheLabelsOfATextGridsPhonesTier) {
  // The demo's labelled phones as a Praat TextGrid (short text format): the same figures as
  // from the TSV; a TextGrid without a phones tier is refused.
  ScratchDir dir("qc-textgrid");
  const std::string keys = demoKeys(dir, "1.0");
  std::vector<std::array<std::string, 3>> rows;
  {
    std::istringstream in(test::slurp(testAudio("demo.phones.tsv")));
    std::string a, b, c;
    while (std::getline(in, a, '\t') && std::getline(in, b, '\t') && std::getline(in, c)) rows.push_back({a, b, c});
  }
  const auto grid = [&](const std::string& tier) {
    std::string g = "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\n0\n" + rows.back()[1] +
                    "\n<exists>\n1\n\"IntervalTier\"\n\"" + tier + "\"\n0\n" + rows.back()[1] + "\n" +
                    std::to_string(rows.size()) + "\n";
    for (const auto& r : rows) g += r[0] + "\n" + r[1] + "\n\"" + r[2] + "\"\n";
    return g;
  };
  test::spit(dir / "demo.TextGrid", grid("phones"));
  const auto tsv = test::runCli({"qc", keys, "--phones", testAudio("demo.phones.tsv"), "--json"});
  const auto tg = test::runCli({"qc", keys, "--phones", dir / "demo.TextGrid", "--json"});
  ASSERT_EQ(tg.exitCode, kExitOk) << tg.err;
  const auto a = nlohmann::json::parse(tsv.out), b = nlohmann::json::parse(tg.out);
  for (const char* key : {"bilabial_closed", "bilabial_phones", "speech_frames", "agreeing_frames", "pause_frames", "leads_ms"}) {
    EXPECT_EQ(a[key], b[key]) << key;
  }
  test::spit(dir / "words.TextGrid", grid("words"));
  const auto words = test::runCli({"qc", keys, "--phones", dir / "words.TextGrid"});
  EXPECT_EQ(words.exitCode, kExitInputError);
  EXPECT_THAT(words.err, HasSubstr("has no interval tier named \"phones\"")) << words.err;
}

}  // namespace
}  // namespace speaku2
