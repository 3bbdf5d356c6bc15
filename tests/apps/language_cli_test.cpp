// --language end to end: a folder of Italian takes (test_audio/it_lp_*, festival's Italian voice
// with its own segment times, bench/italian_synth.py) synced by batch in every format, scored
// against their labels; the manifest's language= setting; an unknown code; a Spanish line.
//
// Tolerance: mean absolute word-boundary error <= 30 ms over the three takes with the default
// aligner (measured 14 ms on the 60-take set, docs/accuracy.md, Italian).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <regex>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "run_cli.hpp"
#include "speaku2/core/timing_io.hpp"
#include "speaku2/formats/format.hpp"

using ::testing::HasSubstr;
using enum speaku2::apps::ExitCode;

namespace speaku2 {
namespace {
namespace fs = std::filesystem;
using test::runCli;
using test::ScratchDir;
using test::testAudio;

const std::vector<std::string> kTakes = {"it_lp_r10_01", "it_lp_r10_08", "it_lp_r125_18"};

/// Copies the Italian takes (audio and script) into `dir`.
void copyTakes(const fs::path& dir) {
  fs::create_directories(dir);
  for (const auto& t : kTakes) {
    fs::copy_file(testAudio(t + ".wav"), dir / (t + ".wav"));
    fs::copy_file(testAudio(t + ".txt"), dir / (t + ".txt"));
  }
}

TEST(ItalianBatch, EveryFormatForEveryTakeAndWordsWhereTheLabelsSay) {
  ScratchDir scratch("italian batch");
  const fs::path dir = scratch.path();
  copyTakes(dir / "in");
  const auto r = runCli({"batch", (dir / "in").string(), "-o", (dir / "out").string(), "--language", "it",
                         "--format", "all"});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  double errSum = 0.0;
  int boundaries = 0;
  for (const auto& t : kTakes) {
    for (const auto& f : formats::allFormats()) {
      EXPECT_TRUE(fs::exists(dir / "out" / (t + f.extension))) << t << f.extension;
    }
    const auto json = nlohmann::json::parse(test::slurp(dir / "out" / (t + ".chart.json")));
    EXPECT_EQ(json.value("language", ""), "it") << t;
    const auto chart = core::parseTsvChart(test::slurp(dir / "out" / (t + ".words.tsv")), t);
    const auto labels = core::parseTsvChart(test::slurp(testAudio(t + ".words.tsv")), t);
    ASSERT_EQ(chart.words.size(), labels.words.size()) << t;
    for (std::size_t i = 0; i < labels.words.size(); ++i) {
      errSum += std::abs(chart.words[i].startSec - labels.words[i].startSec) +
                std::abs(chart.words[i].endSec - labels.words[i].endSec);
      boundaries += 2;
    }
  }
  EXPECT_LE(errSum / boundaries * 1000.0, 30.0);
}

TEST(ItalianBatch, AManifestLineSetsItsLanguage) {
  ScratchDir scratch("italian manifest");
  const fs::path dir = scratch.path();
  copyTakes(dir / "in");
  test::spit(dir / "list.tsv", "audio\tscript\tname\tsettings\n" + (dir / "in" / "it_lp_r10_08.wav").string() + "\t" +
                                   (dir / "in" / "it_lp_r10_08.txt").string() + "\tbabbo\tlanguage=it\n");
  const auto r = runCli({"batch", (dir / "list.tsv").string(), "-o", (dir / "out").string(), "--format",
                         "chart-json,phones", "--aligner", "energy"});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  const auto json = nlohmann::json::parse(test::slurp(dir / "out" / "babbo.chart.json"));
  EXPECT_EQ(json.value("language", ""), "it");
  // The geminate of "babbo" is two b phones: a closure twice as long.
  EXPECT_THAT(test::slurp(dir / "out" / "babbo.phones.tsv"), HasSubstr("\tB\n")) << r.err;
  test::spit(dir / "bad.tsv", "audio\tscript\tname\tsettings\n" + (dir / "in" / "it_lp_r10_08.wav").string() + "\t" +
                                  (dir / "in" / "it_lp_r10_08.txt").string() + "\tbabbo\tlanguage=klingon\n");
  const auto bad = runCli({"batch", (dir / "bad.tsv").string(), "-o", (dir / "out2").string()});
  EXPECT_NE(bad.exitCode, kExitOk);
  EXPECT_THAT(bad.out + bad.err, HasSubstr("setting language=klingon is not a known language (known: en, it)"));
}

TEST(LanguageOption, AnUnknownCodeIsAUsageErrorListingTheLanguages) {
  ScratchDir out("lang");
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"sync", testAudio("it_lp_r10_01.wav"), "--script", testAudio("it_lp_r10_01.txt"),
                                 "-o", out.path().string(), "--language", "xx", "-q"},
        std::vector<std::string>{"phonemes", "--language", "xx", "ciao"}}) {
    const auto r = runCli(args);
    EXPECT_EQ(r.exitCode, kExitUsage) << r.err;
    EXPECT_THAT(r.err, HasSubstr("language 'xx' is not known (known: en, it)")) << r.err;
  }
}

TEST(LanguageOption, ASpanishLineWithInvertedMarksRuns) {
  // Before, "¿" aborted the run in the letter rules.
  ScratchDir scratch("spanish");
  const fs::path dir = scratch.path();
  test::spit(dir / "line.txt", "\xC2\xBF" "D\xC3\xB3nde est\xC3\xA1 el gato? \xC2\xA1" "Aqu\xC3\xAD!\n");
  const auto r = runCli({"sync", testAudio("it_lp_r10_01.wav"), "--script", (dir / "line.txt").string(), "-o",
                         (dir / "out").string(), "--aligner", "energy", "--format", "words"});
  EXPECT_EQ(r.exitCode, kExitOk) << r.err;
  EXPECT_THAT(test::slurp(dir / "out" / "it_lp_r10_01.words.tsv"), HasSubstr("\tD\xC3\xB3nde\n"));
}

TEST(LanguageOption, ItalianPhonemesThroughTheCli) {
  // The stressed vowel is marked 1, as CMUdict marks it: the last but one (mamma), that of the
  // word after the elision (l'amico, as amico), a final accented one (ventitré, città), an
  // earlier one by its ending (tavolo) or in ARPAbet (--arpabet).
  const auto r = runCli({"phonemes", "--language", "it", "mamma", "l'amico", "23", "citt\xC3\xA0", "tavolo"});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  EXPECT_EQ(r.out, "mamma\tm AA1 m m AA\trules\nl'amico\tl AA m IY1 k OW\trules\n"
                   "ventitr\xC3\xA9\tv EH n t IY t r EH1\trules\ncitt\xC3\xA0\tCH IY t t AA1\trules\n"
                   "tavolo\tt AA1 v OW l OW\trules\n");
  const auto a = runCli({"phonemes", "--language", "it", "--arpabet", "perch\xC3\xA9"});
  ASSERT_EQ(a.exitCode, kExitOk) << a.err;
  EXPECT_EQ(a.out, "perch\xC3\xA9\tP EH R K EH1\trules\n");
  // English marks none (CMUdict's digits are dropped, as before).
  const auto en = runCli({"phonemes", "hello"});
  EXPECT_EQ(en.out, "hello\th AH l OW\tdict\n");
}

TEST(LanguageOption, EnglishRulesLiveInTheirLanguageFolder) {
  // core/data/lang/en/letter_rules.tsv is the built-in English table: given as --rules it reads
  // words exactly as the built-in one does.
  const fs::path rules = fs::path(SPEAKU2_SOURCE_DIR) / "core" / "data" / "lang" / "en" / "letter_rules.tsv";
  const auto builtin = runCli({"phonemes", "--g2p", "rules", "hello", "nation"});
  const auto file = runCli({"phonemes", "--g2p", "rules", "--rules", rules.string(), "hello", "nation"});
  ASSERT_EQ(builtin.exitCode, kExitOk) << builtin.err;
  ASSERT_EQ(file.exitCode, kExitOk) << file.err;
  EXPECT_EQ(file.out, builtin.out);
  // The table's old place names its new one instead of a bare "cannot open".
  const fs::path old = fs::path(SPEAKU2_SOURCE_DIR) / "core" / "data" / "nrl_rules.tsv";
  const auto r = runCli({"phonemes", "--rules", old.string(), "hello"});
  EXPECT_EQ(r.exitCode, kExitInputError);
  EXPECT_THAT(r.err, HasSubstr("core/data/lang/en/letter_rules.tsv"));
  EXPECT_TRUE(r.out.empty());
}

TEST(LanguageOption, AutoChoosesFromTheWordsAndSaysWhich) {
  // phonemes: the words given decide; the note names the language and the counts.
  const auto it = runCli({"phonemes", "--language", "auto", "l'amico", "\xC3\xA8", "arrivato"});
  ASSERT_EQ(it.exitCode, kExitOk) << it.err;
  EXPECT_THAT(it.err, HasSubstr("--language auto chose Italian: of the script's 3 words,"));
  EXPECT_THAT(it.out, HasSubstr("l'amico\tl AA m IY1 k OW\trules\n"));
  const auto en = runCli({"phonemes", "--language", "auto", "hello", "there"});
  ASSERT_EQ(en.exitCode, kExitOk) << en.err;
  EXPECT_THAT(en.err, HasSubstr("--language auto chose English: of the script's 2 words, 2 English"));
  EXPECT_THAT(en.out, HasSubstr("hello\th AH l OW\tdict\n"));
  // sync: an Italian take's script; the summary names Italian as --language it would.
  ScratchDir dir("language_auto_sync");
  const auto a = runCli({"sync", testAudio("it_lp_r10_01.wav"), "--script", testAudio("it_lp_r10_01.txt"), "-o",
                         (dir.path() / "auto").string(), "--aligner", "energy", "--format", "words", "--language",
                         "auto"});
  ASSERT_EQ(a.exitCode, kExitOk) << a.err;
  EXPECT_THAT(a.err, HasSubstr("--language auto chose Italian"));
  EXPECT_THAT(a.err, HasSubstr("words of Italian aligned with 'energy'"));
  const auto i = runCli({"sync", testAudio("it_lp_r10_01.wav"), "--script", testAudio("it_lp_r10_01.txt"), "-o",
                         (dir.path() / "it").string(), "--aligner", "energy", "--format", "words", "--language", "it"});
  ASSERT_EQ(i.exitCode, kExitOk) << i.err;
  EXPECT_EQ(test::slurp(dir.path() / "auto" / "it_lp_r10_01.words.tsv"),
            test::slurp(dir.path() / "it" / "it_lp_r10_01.words.tsv"));
}

TEST(LanguageOption, KeysReadsAChartInTheLanguageItNames) {
  // A chart sync wrote for Italian says so ("language": "it"); keys reads its words as Italian
  // unless --language says otherwise. "chiesa" is k j EH z AA in Italian, CH... in English.
  ScratchDir scratch("keys-language");
  const fs::path dir = scratch.path();
  const std::string words = R"("words": [{"word": "chiesa", "start": 0.2, "end": 0.8}])";
  test::spit(dir / "it.chart.json", R"({"format": "speaku2.timing", "version": 1, "language": "it", )" + words + "}\n");
  const auto keysOf = [&](const std::string& chart, std::vector<std::string> extra, const std::string& out) {
    std::vector<std::string> args = {"keys", (dir / chart).string(), "-o", (dir / out).string()};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto r = runCli(args);
    EXPECT_EQ(r.exitCode, kExitOk) << r.err;
    return test::slurp(dir / out / (fs::path(chart).stem().stem().string() + ".keys.json"));
  };
  const std::string asNamed = keysOf("it.chart.json", {}, "named");
  EXPECT_EQ(asNamed, keysOf("it.chart.json", {"--language", "it"}, "it"));
  EXPECT_NE(asNamed, keysOf("it.chart.json", {"--language", "en"}, "en")) << "--language wins over the chart";

  test::spit(dir / "xx.chart.json", R"({"format": "speaku2.timing", "version": 1, "language": "xx", )" + words + "}\n");
  const auto bad = runCli({"keys", (dir / "xx.chart.json").string(), "-o", (dir / "xx").string()});
  EXPECT_EQ(bad.exitCode, kExitInputError) << bad.err;
  EXPECT_THAT(bad.err, HasSubstr((dir / "xx.chart.json").string() + ": the chart's \"language\": language 'xx' is not known"));
  EXPECT_THAT(bad.err, HasSubstr("choose with --language"));
}

TEST(LanguageAuto, BatchAndAManifestLineChooseFromEachScript) {
  // Before, batch and the manifest's language= took en or it only.
  ScratchDir scratch("batch-auto");
  const fs::path dir = scratch.path();
  copyTakes(dir / "in");
  const auto a = runCli({"batch", (dir / "in").string(), "-o", (dir / "auto").string(), "--language", "auto",
                         "--aligner", "energy", "--format", "chart-json,words"});
  ASSERT_EQ(a.exitCode, kExitOk) << a.err;
  const auto i = runCli({"batch", (dir / "in").string(), "-o", (dir / "it").string(), "--language", "it",
                         "--aligner", "energy", "--format", "chart-json,words"});
  ASSERT_EQ(i.exitCode, kExitOk) << i.err;
  for (const auto& t : kTakes) {
    EXPECT_EQ(test::slurp(dir / "auto" / (t + ".words.tsv")), test::slurp(dir / "it" / (t + ".words.tsv"))) << t;
    EXPECT_EQ(nlohmann::json::parse(test::slurp(dir / "auto" / (t + ".chart.json"))).value("language", ""), "it") << t;
  }
  EXPECT_THAT(test::slurp(dir / "auto" / "batch-summary.json"), HasSubstr("--language auto chose Italian"));
  // A manifest line of English and one of Italian, both language=auto.
  test::spit(dir / "list.tsv", "audio\tscript\tname\tsettings\n" + (dir / "in" / "it_lp_r10_08.wav").string() + "\t" +
                                   (dir / "in" / "it_lp_r10_08.txt").string() + "\tit\tlanguage=auto\n" +
                                   testAudio("LJ001-0002.wav") + "\t" + testAudio("LJ001-0002.txt") +
                                   "\ten\tlanguage=auto\n");
  const auto m = runCli({"batch", (dir / "list.tsv").string(), "-o", (dir / "m").string(), "--aligner", "energy",
                         "--format", "chart-json"});
  ASSERT_EQ(m.exitCode, kExitOk) << m.err;
  EXPECT_EQ(nlohmann::json::parse(test::slurp(dir / "m" / "it.chart.json")).value("language", ""), "it");
  EXPECT_EQ(nlohmann::json::parse(test::slurp(dir / "m" / "en.chart.json")).value("language", ""), "");
}

TEST(LanguageAuto, EvalAndCalibrateJudgeTheFoldersScripts) {
  // Before, eval and calibrate took en or it only.
  ScratchDir scratch("eval-auto");
  const fs::path dir = scratch.path();
  copyTakes(dir);
  for (const auto& t : kTakes) fs::copy_file(testAudio(t + ".words.tsv"), dir / (t + ".words.tsv"));
  const auto a = runCli({"eval", "--data", dir.string(), "--aligner", "energy", "--language", "auto"});
  ASSERT_EQ(a.exitCode, kExitOk) << a.err;
  EXPECT_THAT(a.err, HasSubstr("--language auto chose Italian: of the 3 scripts' "));
  const auto i = runCli({"eval", "--data", dir.string(), "--aligner", "energy", "--language", "it", "-q"});
  ASSERT_EQ(i.exitCode, kExitOk) << i.err;
  // The same scores as --language it (the real-time factor aside).
  const auto scores = [](const std::string& table) { return std::regex_replace(table, std::regex("\\| [0-9.]+ \\|\n"), "\n"); };
  EXPECT_EQ(scores(a.out), scores(i.out));
  const auto c = runCli({"calibrate", "--data", dir.string(), "--aligner", "energy", "--language", "auto", "-o",
                         (dir / "c.tsv").string()});
  ASSERT_EQ(c.exitCode, kExitOk) << c.err;
  EXPECT_THAT(c.err, HasSubstr("--language auto chose Italian"));
  EXPECT_TRUE(fs::exists(dir / "c.tsv"));
}

TEST(LanguageAuto, KeysJudgesAChartThatNamesNoLanguageByItsWords) {
  // Before, keys --language auto was an unknown language.
  ScratchDir scratch("keys-auto");
  const fs::path dir = scratch.path();
  // "chiesa" is in CMUdict too; "è", "arrivata" and "città" are not.
  const std::string words = R"("words": [{"word": "chiesa", "start": 0.1, "end": 0.6}, {"word": "\u00e8", "start": 0.6, "end": 0.8}, )"
                            R"({"word": "arrivata", "start": 0.8, "end": 1.3}, {"word": "citt\u00e0", "start": 1.3, "end": 1.8}])";
  test::spit(dir / "c.chart.json", R"({"format": "speaku2.timing", "version": 1, )" + words + "}\n");
  const auto keysOf = [&](const std::string& language, const std::string& out) {
    const auto r = runCli({"keys", (dir / "c.chart.json").string(), "-o", (dir / out).string(), "--language", language});
    EXPECT_EQ(r.exitCode, kExitOk) << r.err;
    return std::make_pair(test::slurp(dir / out / "c.keys.json"), r.err);
  };
  const auto [autoKeys, autoErr] = keysOf("auto", "auto");
  EXPECT_THAT(autoErr, HasSubstr("--language auto chose Italian"));
  EXPECT_EQ(autoKeys, keysOf("it", "it").first);
}

TEST(LanguageAuto, EditChoosesBeforeItOpens) {
  // Before, edit --language auto stopped as an unknown language; now it chooses, says so, and
  // goes on to open the editor (here it stops there: the port is taken).
  const int sock = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(sock, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(sock, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  ASSERT_EQ(::listen(sock, 1), 0);
  socklen_t len = sizeof addr;
  ASSERT_EQ(::getsockname(sock, reinterpret_cast<sockaddr*>(&addr), &len), 0);
  ScratchDir scratch("edit-auto");
  const auto r = runCli({"edit", testAudio("it_lp_r10_01.wav"), "--script", testAudio("it_lp_r10_01.txt"), "-o",
                         (scratch.path() / "out").string(), "--aligner", "energy", "--language", "auto", "--port",
                         std::to_string(ntohs(addr.sin_port))});
  ::close(sock);
  EXPECT_NE(r.exitCode, kExitOk);
  EXPECT_THAT(r.err, HasSubstr("--language auto chose Italian"));
  EXPECT_THAT(r.err, HasSubstr("the port is in use"));
}

TEST(LanguageOption, ItalianRuleWordsGetOneNoteNotOnePerWord) {
  // Italian has no pronunciation dictionary: its letter rules read every word, so a note per
  // word ("letter rules (not in dictionary)", English's fallback note) would only be noise.
  ScratchDir scratch("italian-notes");
  const auto r = runCli({"sync", testAudio("it_lp_r10_08.wav"), "--script", testAudio("it_lp_r10_08.txt"),
                         "--language", "it", "--aligner", "energy", "--format", "words", "-o",
                         (scratch.path() / "out").string()});
  ASSERT_EQ(r.exitCode, kExitOk) << r.err;
  EXPECT_THAT(r.err, ::testing::Not(HasSubstr("not in dictionary")));
  EXPECT_THAT(r.err, ::testing::ContainsRegex("note: [0-9]+ words read by the Italian letter rules \\(docs/languages.md\\); "
                                              "add any that sound wrong to a --lexicon file"));
}

}  // namespace
}  // namespace speaku2
