// runBatch on real clips (test_audio/): bad files fail alone, outputs and summaries are
// written, --resume skips only what is finished with the same inputs, shards split the inputs
// deterministically and their summaries merge into the whole.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include "batch_test_util.hpp"
#include "scratch_dir.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/align/recogniser.hpp"
#include "speaku2/core/text.hpp"
#include "speaku2/pipeline/batch.hpp"

using ::testing::HasSubstr;
using ::testing::Not;

namespace speaku2::pipeline {
namespace {
namespace fs = std::filesystem;
using testing::addClip;
using testing::fastOptions;
using testing::rec;
using testing::writeText;

// Recordings without a script (a folder's audio without NAME.txt, a manifest line of the audio
// alone or with script "-") are recognised and aligned as sync without --script: the words
// heard (LJ001-0002, "in being comparatively modern"; the model hears most of it) in
// NAME.transcript.txt, listed with the outputs, a note saying so, resumable; an Italian line
// without a script fails naming why.
TEST(BatchRun, RecordingsWithoutAScriptAreRecognisedAndTheirTranscriptsWritten) {
  if (!align::SpeechRecogniser::available()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  const test::ScratchDir scratch("batch_run_no_script");
  const fs::path dir = scratch.path();
  fs::create_directories(dir / "in" / "sub");
  fs::copy_file(testing::testAudio("LJ001-0002.wav"), dir / "in" / "sub" / "lonely.wav");
  addClip(dir / "in", "LJ001-0002", "typed");
  auto opts = fastOptions(dir / "out");
  opts.sync.aligner = "auto";
  const auto folder = runBatch(collectInputs(dir / "in"), opts, nullptr);
  ASSERT_EQ(rec(folder, "sub/lonely").status, "ok") << rec(folder, "sub/lonely").error;
  const std::string heard = core::readTextFile(dir / "out" / "sub" / "lonely.transcript.txt");
  EXPECT_THAT(heard, HasSubstr("being comparatively"));
  const auto& lonely = rec(folder, "sub/lonely");
  EXPECT_EQ(lonely.words, int(std::count(heard.begin(), heard.end(), ' ') + 1)) << "the recognised words are aligned";
  EXPECT_EQ(lonely.outputs.front(), "sub/lonely.transcript.txt");
  ASSERT_FALSE(lonely.notes.empty());
  EXPECT_EQ(lonely.notes.front(), "no script: aligned the recognised words, written to sub/lonely.transcript.txt; "
                                  "correct it and give it as the script");
  EXPECT_FALSE(fs::exists(dir / "out" / "typed.transcript.txt")) << "a take with a script is not recognised";

  const fs::path manifest = dir / "in" / "list.tsv";
  writeText(manifest, "typed.wav\nsub/lonely.wav\t-\tdash\ntyped.wav\t-\titalian\tlanguage=it\n");
  const auto lines = runBatch(collectInputs(manifest), fastOptions(dir / "out2"), nullptr);
  EXPECT_EQ(rec(lines, "typed").status, "ok") << rec(lines, "typed").error;
  EXPECT_EQ(rec(lines, "dash").status, "ok") << rec(lines, "dash").error;
  EXPECT_EQ(core::readTextFile(dir / "out2" / "dash.transcript.txt"), heard);
  EXPECT_TRUE(fs::exists(dir / "out2" / "typed.transcript.txt"));
  EXPECT_EQ(rec(lines, "italian").status, "failed");
  EXPECT_THAT(rec(lines, "italian").error, HasSubstr("line 3: no script, and without one the speech is recognised in "
                                                     "English only, but the language is it (Italian)"));
  auto again = fastOptions(dir / "out2");
  again.resume = true;
  const auto resumed = runBatch(collectInputs(manifest), again, nullptr);
  EXPECT_TRUE(rec(resumed, "dash").resumed);
}

TEST(BatchRun, ALinesOwnSettingThatCannotBeUsedFailsThatLineNamingIt) {
  const test::ScratchDir scratch("batch_run_bad_setting");
  const fs::path dir = scratch.path();
  addClip(dir, "LJ001-0002", "clip");
  const fs::path manifest = dir / "list.tsv";
  writeText(manifest, "clip.wav\tclip.txt\tgood\nclip.wav\tclip.txt\tbad\taligner=psychic\n");
  const auto summary = runBatch(collectInputs(manifest), fastOptions(dir / "out"), nullptr);
  EXPECT_EQ(rec(summary, "good").status, "ok");
  EXPECT_EQ(rec(summary, "bad").status, "failed");
  EXPECT_EQ(rec(summary, "bad").error.rfind(manifest.string() + ": line 2: ", 0), 0u) << rec(summary, "bad").error;
  EXPECT_THAT(rec(summary, "bad").error, HasSubstr("unknown aligner 'psychic'"))
      << rec(summary, "bad").error;
}

TEST(BatchRun, AnInlineScriptsWordsAreNamedByTheManifestLineOnceWithAdviceForTheLine) {
  const test::ScratchDir scratch("batch_run_inline_g2p");
  const fs::path dir = scratch.path();
  addClip(dir, "LJ001-0002", "clip");
  const fs::path manifest = dir / "l9.tsv";
  writeText(manifest, "clip.wav\tin being comparatively zorblax.\tg1\tg2p=dict\n"
                      "clip.wav\tin being comparatively zorblax.\tg2\n");
  const auto summary = runBatch(collectInputs(manifest), fastOptions(dir / "out"), nullptr);
  const std::string& error = rec(summary, "g1").error;
  EXPECT_EQ(rec(summary, "g1").status, "failed");
  EXPECT_THAT(error, HasSubstr(manifest.string() + ": line 1: g2p: word \"zorblax\"")) << error;
  EXPECT_THAT(error, Not(HasSubstr("line 1 line 1"))) << error;
  EXPECT_THAT(error, HasSubstr("set g2p=auto")) << error;
  EXPECT_THAT(error, Not(HasSubstr("--g2p"))) << error;  // batch has no such option
  const auto& notes = rec(summary, "g2").notes;
  ASSERT_EQ(rec(summary, "g2").status, "ok") << rec(summary, "g2").error;
  EXPECT_NE(std::find(notes.begin(), notes.end(),
                      "word 'zorblax' (" + manifest.string() +
                          ": line 2): letter rules (not in dictionary); add it to a --lexicon file if it sounds wrong"),
            notes.end())
      << core::joined(notes, " | ");
}

TEST(BatchRun, OneBadFileNeverStopsTheBatch) {
  const test::ScratchDir scratch("batch_run_bad");
  const fs::path dir = scratch.path();
  addClip(dir / "in", "LJ001-0002", "good");
  addClip(dir / "in", "LJ001-0001", "sub/long");
  writeText(dir / "in" / "corrupt.wav", "RIFF....this is not a wave file");
  writeText(dir / "in" / "corrupt.txt", "hello");
  writeText(dir / "in" / "badtext.txt", "\xff\xfe\xfa not utf-8");
  fs::copy_file(testing::testAudio("LJ001-0002.wav"), dir / "in" / "badtext.wav");
  writeText(dir / "in" / "lonely.txt", "a script without a recording");
  auto opts = fastOptions(dir / "out");
  opts.jobs = 2;
  std::ostringstream progress;
  opts.progress = ProgressMode::Json;
  const auto summary = runBatch(collectInputs(dir / "in"), opts, &progress);
  ASSERT_EQ(summary.records.size(), 5u);
  EXPECT_EQ(summary.ok(), 2);
  EXPECT_EQ(summary.failed(), 3);
  EXPECT_EQ(rec(summary, "good").status, "ok");
  EXPECT_EQ(rec(summary, "sub/long").status, "ok");
  EXPECT_GT(rec(summary, "sub/long").words, 20);
  EXPECT_EQ(rec(summary, "sub/long").aligner, "energy");
  EXPECT_NEAR(rec(summary, "sub/long").audioSec, 9.66, 0.05);
  EXPECT_TRUE(fs::exists(dir / "out" / "sub" / "long.words.tsv"));
  EXPECT_TRUE(fs::exists(dir / "out" / "good.chart.txt"));
  EXPECT_THAT(rec(summary, "corrupt").error, HasSubstr("corrupt.wav")) << rec(summary, "corrupt").error;
  EXPECT_THAT(rec(summary, "badtext").error, HasSubstr("badtext.txt")) << rec(summary, "badtext").error;
  EXPECT_THAT(rec(summary, "lonely").error, HasSubstr("script without a recording"));
  EXPECT_FALSE(fs::exists(dir / "out" / "corrupt.words.tsv"));
  EXPECT_FALSE(fs::exists(dir / "out" / "good.review.txt"));  // only with --review
  // Summary files and JSON-lines progress: start, one line per file, done.
  const auto tsv = core::readTextFile(dir / "out" / "batch-summary.tsv");
  EXPECT_EQ(std::count(tsv.begin(), tsv.end(), '\n'), 6);
  const auto json = nlohmann::json::parse(core::readTextFile(dir / "out" / "batch-summary.json"));
  EXPECT_EQ(json["totals"]["failed"], 3);
  std::istringstream lines(progress.str());
  std::vector<nlohmann::json> events;
  for (std::string l; std::getline(lines, l);) events.push_back(nlohmann::json::parse(l));
  ASSERT_EQ(events.size(), 7u);
  EXPECT_EQ(events.front()["event"], "start");
  EXPECT_EQ(events.front()["files_total"], 5);
  EXPECT_EQ(events.back()["event"], "done");
  EXPECT_EQ(events.back()["files_failed"], 3);
  // Audio done counts every file whose header read, failed or not (badtext.wav failed on its
  // script): the ETA is about work left, not about success.
  EXPECT_NEAR(events.back()["audio_sec_done"].get<double>(), 9.66 + 1.9 + 1.9, 0.1);
}

TEST(BatchRun, AnEmptyFileARecordingInAnotherFormatAndAFileForOutDirAreSaidSo) {
  const test::ScratchDir scratch("batch_run_bad_inputs_said");
  const fs::path dir = scratch.path();
  addClip(dir / "in", "LJ001-0002", "good");
  writeText(dir / "in" / "empty.wav", "");
  writeText(dir / "in" / "empty.txt", "in being comparatively modern.");
  fs::copy_file(dir / "in" / "good.wav", dir / "in" / "take.mp3");  // the bytes do not matter
  writeText(dir / "in" / "take.txt", "in being comparatively modern.");
  writeText(dir / "in" / "old.mel", "// an earlier run's output\n");  // not taken for a recording
  writeText(dir / "in" / "old.txt", "in being comparatively modern.");
  const auto summary = runBatch(collectInputs(dir / "in"), fastOptions(dir / "out"), nullptr);
  EXPECT_EQ(rec(summary, "good").status, "ok");
  EXPECT_EQ(rec(summary, "empty").error,
            "audio: " + (dir / "in" / "empty.wav").string() + ": the file is empty (0 bytes); export or copy the recording again");
  EXPECT_EQ(rec(summary, "take").error,
            "batch: " + (dir / "in" / "take.txt").string() + ": script without a recording: " +
                (dir / "in" / "take.mp3").string() +
                " is not in an audio format a folder batch takes (.aif .aiff .flac .ogg .wav); convert it to "
                "WAV or FLAC, or list it in a manifest");
  EXPECT_THAT(rec(summary, "old").error, HasSubstr("script without a recording: expected"))
      << rec(summary, "old").error;
  // -o naming a file: what sync -o says, not "cannot create output folder".
  writeText(dir / "afile", "x");
  try {
    runBatch(collectInputs(dir / "in"), fastOptions(dir / "afile"), nullptr);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "batch: output path " + (dir / "afile").string() + " is not a folder; give a folder with -o");
  }
  EXPECT_EQ(core::readTextFile(dir / "afile"), "x");
}

TEST(BatchRun, ResumeSkipsFinishedItemsUnlessTheirInputsChanged) {
  const test::ScratchDir scratch("batch_run_resume");
  const fs::path dir = scratch.path();
  addClip(dir / "in", "LJ001-0002", "a");
  addClip(dir / "in", "LJ001-0002", "b");
  auto opts = fastOptions(dir / "out");
  const auto first = runBatch(collectInputs(dir / "in"), opts, nullptr);
  ASSERT_EQ(first.ok(), 2);
  opts.resume = true;
  const auto second = runBatch(collectInputs(dir / "in"), opts, nullptr);
  EXPECT_TRUE(rec(second, "a").resumed);
  EXPECT_TRUE(rec(second, "b").resumed);
  EXPECT_EQ(rec(second, "a").inputHash, rec(first, "a").inputHash);
  // Same timestamps do not matter, content does: change b's script, delete one of a's outputs.
  writeText(dir / "in" / "b.txt", "in being modern.");
  fs::remove(dir / "out" / "a.chart.txt");
  const auto third = runBatch(collectInputs(dir / "in"), opts, nullptr);
  EXPECT_FALSE(rec(third, "a").resumed);
  EXPECT_FALSE(rec(third, "b").resumed);
  EXPECT_NE(rec(third, "b").inputHash, rec(first, "b").inputHash);
  EXPECT_EQ(rec(third, "b").words, 3);
  EXPECT_TRUE(fs::exists(dir / "out" / "a.chart.txt"));
  // Other settings, other hash: --fps 30 redoes everything.
  opts.sync.fps = 30;
  const auto fourth = runBatch(collectInputs(dir / "in"), opts, nullptr);
  EXPECT_FALSE(rec(fourth, "a").resumed);
  // --review adds outputs: redone, and the review files are listed for the next resume.
  opts.sync.review = true;
  const auto fifth = runBatch(collectInputs(dir / "in"), opts, nullptr);
  EXPECT_FALSE(rec(fifth, "a").resumed);
  EXPECT_TRUE(fs::exists(dir / "out" / "a.review.tsv"));
  const auto& outs = rec(fifth, "a").outputs;
  EXPECT_NE(std::find(outs.begin(), outs.end(), "a.review.txt"), outs.end());
}

TEST(BatchRun, AResumedRecordingNamesTheAudioOfThisRun) {
  // The input folder copied elsewhere (same bytes) resumes, and its summary row named the old
  // folder's file, which may no longer exist.
  const test::ScratchDir scratch("batch_run_resume_moved");
  const fs::path dir = scratch.path();
  addClip(dir / "old", "LJ001-0002", "a");
  addClip(dir / "new", "LJ001-0002", "a");
  auto opts = fastOptions(dir / "out");
  ASSERT_EQ(runBatch(collectInputs(dir / "old"), opts, nullptr).ok(), 1);
  opts.resume = true;
  const auto again = runBatch(collectInputs(dir / "new"), opts, nullptr);
  EXPECT_TRUE(rec(again, "a").resumed);
  EXPECT_EQ(rec(again, "a").audio, (dir / "new" / "a.wav").string());
}

TEST(BatchRun, EachLinesCalibrationIsItsOwnAndAChangedCalibrationIsRedone) {
  // Two manifest lines of the same clip with different calibration files must not share a
  // session; measuring a calibration again under the same name redoes the files on --resume.
  const test::ScratchDir scratch("batch_run_calibration");
  const fs::path dir = scratch.path();
  addClip(dir, "LJ001-0002", "clip");
  const auto calibration = [](double innerMs) {
    return "aligner\tenergy\nkind\tclass\toffset_ms\tboundaries\ninner\tall\t" + std::to_string(innerMs) +
           "\t100\nstart_after_pause\tall\t0\t20\nend_before_pause\tall\t0\t20\n";
  };
  writeText(dir / "early.tsv", calibration(-20));
  writeText(dir / "late.tsv", calibration(20));
  const fs::path manifest = dir / "list.tsv";
  writeText(manifest, "clip.wav\tclip.txt\tplain\n"
                      "clip.wav\tclip.txt\tearly\tcalibration=" + (dir / "early.tsv").string() + "\n"
                      "clip.wav\tclip.txt\tlate\tcalibration=" + (dir / "late.tsv").string() + "\n");
  auto opts = fastOptions(dir / "out");
  opts.jobs = 1;
  const auto first = runBatch(collectInputs(manifest), opts, nullptr);
  ASSERT_EQ(first.ok(), 3);
  const auto words = [&](const char* name) { return core::readTextFile(dir / "out" / (std::string(name) + ".words.tsv")); };
  EXPECT_NE(words("plain"), words("early"));
  EXPECT_NE(words("early"), words("late"));
  EXPECT_NE(words("plain"), words("late"));

  opts.resume = true;
  writeText(dir / "late.tsv", calibration(10));
  const auto second = runBatch(collectInputs(manifest), opts, nullptr);
  EXPECT_TRUE(rec(second, "plain").resumed);
  EXPECT_TRUE(rec(second, "early").resumed);
  EXPECT_FALSE(rec(second, "late").resumed);
}

TEST(BatchRun, ACalibrationForAnotherAlignerNamesTheLinesSettingsNotFlags) {
  const test::ScratchDir scratch("batch_run_calibration_aligner");
  const fs::path dir = scratch.path();
  addClip(dir, "LJ001-0002", "clip");
  const fs::path cal = dir / "acoustic.tsv";
  writeText(cal, "aligner\tacoustic\nkind\tclass\toffset_ms\tboundaries\ninner\tall\t-10\t100\n"
                 "start_after_pause\tall\t0\t20\nend_before_pause\tall\t0\t20\n");
  const fs::path manifest = dir / "list.tsv";
  writeText(manifest, "clip.wav\tclip.txt\tboth\taligner=energy\tcalibration=" + cal.string() + "\n" +
                      "clip.wav\tclip.txt\tcal\tcalibration=" + cal.string() + "\n");
  const auto summary = runBatch(collectInputs(manifest), fastOptions(dir / "out"), nullptr);  // --aligner energy
  const std::string& both = rec(summary, "both").error;
  EXPECT_EQ(both.rfind(manifest.string() + ": line 1: ", 0), 0u) << both;
  EXPECT_THAT(both, HasSubstr("calibration=" + cal.string() + " was measured for the acoustic aligner, and this line "
                      "uses energy (aligner=energy): set aligner=acoustic, calibrate again with --aligner "
                      "energy (speaku2 calibrate), or leave out calibration= on the line"))
      << both;
  // The aligner is the batch's own --aligner here: that is what to change, or the line's file.
  const std::string& calOnly = rec(summary, "cal").error;
  EXPECT_THAT(calOnly, HasSubstr("calibration=" + cal.string() + " was measured for the acoustic aligner, and this run "
                         "uses energy: run with --aligner acoustic"))
      << calOnly;
  EXPECT_THAT(calOnly, HasSubstr("or leave out calibration= on the line")) << calOnly;
  for (const auto* e : {&both, &calOnly}) EXPECT_EQ(e->find("--calibration"), std::string::npos) << *e;
  // A line's fps= at which a listed Maya format cannot be written: the line's fps= is the fix.
  writeText(manifest, "clip.wav\tclip.txt\tmaya\tfps=27\n");
  auto opts = fastOptions(dir / "out");
  opts.sync.formats = {"mel"};
  opts.sync.formatsListed = true;
  const auto mayaRun = runBatch(collectInputs(manifest), opts, nullptr);
  const std::string& maya = rec(mayaRun, "maya").error;
  EXPECT_THAT(maya, HasSubstr("set the line's fps= to one of them, or leave mel out of --format")) << maya;
}

TEST(BatchRun, AnEditedLexiconOrMapFileIsRedoneOnResume) {
  // A lexicon fixed for a character's name (or a map file edited) under the same file name must
  // redo the files: the resume hash covers those files' content, as it does the calibration's.
  const test::ScratchDir scratch("batch_run_option_files");
  const fs::path dir = scratch.path();
  addClip(dir / "in", "LJ001-0002", "a");
  writeText(dir / "lexicon.txt", "modern M AA D ER N\n");
  const std::string map =
      core::readTextFile(fs::path(SPEAKU2_SOURCE_DIR) / "core" / "data" / "maps" / "sixteen-mouth.tsv");
  writeText(dir / "map.tsv", map);
  auto opts = fastOptions(dir / "out");
  opts.sync.g2p.lexiconPath = dir / "lexicon.txt";
  opts.sync.mapPath = dir / "map.tsv";
  ASSERT_EQ(runBatch(collectInputs(dir / "in"), opts, nullptr).ok(), 1);
  opts.resume = true;
  EXPECT_TRUE(rec(runBatch(collectInputs(dir / "in"), opts, nullptr), "a").resumed);
  writeText(dir / "lexicon.txt", "modern M AO D ER N\n");
  EXPECT_FALSE(rec(runBatch(collectInputs(dir / "in"), opts, nullptr), "a").resumed);
  EXPECT_TRUE(rec(runBatch(collectInputs(dir / "in"), opts, nullptr), "a").resumed);
  writeText(dir / "map.tsv", map + "# edited\n");
  EXPECT_FALSE(rec(runBatch(collectInputs(dir / "in"), opts, nullptr), "a").resumed);
}

TEST(BatchRun, ASettingsRelativeFileIsTheManifestFoldersWhenItIsThere) {
  // batch m/l4.tsv from m's parent must find what cd m && batch l4.tsv finds; names that are no
  // file there (built-in maps and schemas, files of the folder batch runs in) are kept as given.
  const test::ScratchDir scratch("batch_run_setting_paths");
  const fs::path dir = scratch.path();
  addClip(dir / "m", "LJ001-0002", "clip");
  const fs::path data = fs::path(SPEAKU2_SOURCE_DIR) / "core" / "data";
  writeText(dir / "m" / "cal.tsv", "aligner\tenergy\nkind\tclass\toffset_ms\tboundaries\ninner\tall\t-10\t100\n"
                                   "start_after_pause\tall\t0\t20\nend_before_pause\tall\t0\t20\n");
  writeText(dir / "m" / "lex.txt", "modern M AA D ER N\n");
  writeText(dir / "m" / "map.tsv", core::readTextFile(data / "maps" / "ten-mouth.tsv"));
  writeText(dir / "m" / "ten.tsv", core::readTextFile(data / "schemas" / "ten.tsv"));
  const fs::path manifest = dir / "m" / "l4.tsv";
  writeText(manifest, "clip.wav\tclip.txt\tfiles\tcalibration=cal.tsv\tlexicon=lex.txt\tmap=map.tsv\tschema=ten.tsv\n"
                      "clip.wav\tclip.txt\tbuiltin\tmap=sixteen-mouth\tschema=16\n"
                      "clip.wav\tclip.txt\tgiven\tlexicon=elsewhere.txt\n");
  const auto in = collectInputs(manifest);
  const auto& files = in.items[1].settings;
  ASSERT_EQ(in.items[1].name, "files");
  for (const auto& [key, file] : {std::pair{"calibration", "cal.tsv"}, std::pair{"lexicon", "lex.txt"},
                                  std::pair{"map", "map.tsv"}, std::pair{"schema", "ten.tsv"}}) {
    EXPECT_EQ(files.at(key), (dir / "m" / file).string()) << key;
  }
  EXPECT_EQ(in.items[0].settings.at("map"), "sixteen-mouth");
  EXPECT_EQ(in.items[0].settings.at("schema"), "16");
  EXPECT_EQ(in.items[2].settings.at("lexicon"), "elsewhere.txt");  // not in m/: as given
  const auto summary = runBatch(in, fastOptions(dir / "out"), nullptr);
  EXPECT_EQ(rec(summary, "files").status, "ok") << rec(summary, "files").error;
  EXPECT_EQ(rec(summary, "builtin").status, "ok") << rec(summary, "builtin").error;
}

TEST(BatchRun, ShardsPartitionTheInputsAndTheirSummariesMerge) {
  const test::ScratchDir scratch("batch_run_shards");
  const fs::path dir = scratch.path();
  for (int i = 0; i < 7; ++i) addClip(dir / "in", "LJ001-0002", "take" + std::to_string(i));
  const auto inputs = collectInputs(dir / "in");
  std::vector<BatchSummary> parts;
  std::set<std::string> seen;
  for (int k = 1; k <= 3; ++k) {
    auto opts = fastOptions(dir / "out");
    opts.shard = parseShard(std::to_string(k) + "/3");
    parts.push_back(runBatch(inputs, opts, nullptr));
    EXPECT_TRUE(fs::exists(dir / "out" / ("batch-summary." + std::to_string(k) + "-of-3.tsv")));
    for (const auto& r : parts.back().records) {
      EXPECT_TRUE(seen.insert(r.name).second) << r.name << " in two shards";
      EXPECT_EQ(fnv1a64(r.name) % 3, std::uint64_t(k - 1));
    }
  }
  EXPECT_EQ(seen.size(), 7u);
  // Merging what the files say (TSV for one shard, JSON for the others) gives all seven.
  std::vector<BatchSummary> read;
  read.push_back(parseSummary(core::readTextFile(dir / "out" / "batch-summary.1-of-3.tsv"), "1.tsv"));
  read.push_back(parseSummary(core::readTextFile(dir / "out" / "batch-summary.2-of-3.json"), "2.json"));
  read.push_back(parseSummary(core::readTextFile(dir / "out" / "batch-summary.3-of-3.json"), "3.json"));
  const auto merged = mergeSummaries(read);
  ASSERT_EQ(merged.records.size(), 7u);
  EXPECT_EQ(merged.ok(), 7);
  EXPECT_EQ(merged.shard, "merged");
  EXPECT_NEAR(merged.audioSec(), 7 * 1.9, 0.2);
}

TEST(BatchRun, TwoRecordingsOfOneNameInAFolderAreBothRefused) {
  // a.wav and a.flac in one folder: which is the take is the user's call. The one listed first
  // used to be aligned and only the other failed, so a batch whose failures went unread kept
  // whichever came first; now neither is aligned, each naming the other, and --resume keeps
  // no record for either.
  const test::ScratchDir scratch("batch_run_folder_clash");
  const fs::path dir = scratch.path();
  addClip(dir / "in", "LJ001-0002", "a");
  fs::copy_file(testing::testAudio("LJ001-0002.wav"), dir / "in" / "a.flac");  // never decoded
  addClip(dir / "in", "LJ001-0002", "b");
  auto opts = fastOptions(dir / "out");
  opts.resume = true;
  const auto first = runBatch(collectInputs(dir / "in"), opts, nullptr);
  EXPECT_EQ(first.ok(), 1);  // b
  EXPECT_EQ(first.failed(), 2);
  for (const auto& r : first.records) {
    if (r.name != "a") continue;
    EXPECT_EQ(r.status, "failed");
    EXPECT_THAT(r.error, HasSubstr("another audio file has the same name")) << r.error;
  }
  EXPECT_FALSE(fs::exists(dir / "out" / "a.words.tsv"));
  EXPECT_FALSE(fs::exists(dir / "out" / ".speaku2-batch" / "a.json"));
  const auto second = runBatch(collectInputs(dir / "in"), opts, nullptr);
  EXPECT_EQ(second.ok(), 1);
  EXPECT_EQ(second.failed(), 2);
}

TEST(BatchRun, NamesDifferingOnlyInCaseInAFolderAreBothRefused) {
  // Case.wav and case.wav write Case.* and case.*, one file on macOS and Windows shares: like
  // a.wav and a.flac, neither is aligned (the first one used to be, and only the other failed).
  const test::ScratchDir scratch("batch_run_folder_case");
  const fs::path dir = scratch.path();
  addClip(dir / "in", "LJ001-0002", "Case");
  addClip(dir / "in", "LJ001-0002", "case");
  addClip(dir / "in", "LJ001-0002", "b");
  const auto inputs = collectInputs(dir / "in");
  ASSERT_EQ(inputs.items.size(), 3u);
  for (const auto& item : inputs.items) {
    if (item.name == "b") {
      EXPECT_TRUE(item.error.empty()) << item.error;
      continue;
    }
    EXPECT_THAT(item.error, HasSubstr("batch: ")) << item.error;
    EXPECT_THAT(item.error, HasSubstr("duplicate output name '" + item.name + "'")) << item.error;
  }
  const auto summary = runBatch(inputs, fastOptions(dir / "out"), nullptr);
  EXPECT_EQ(summary.ok(), 1);
  EXPECT_EQ(summary.failed(), 2);
  EXPECT_FALSE(fs::exists(dir / "out" / "Case.words.tsv"));
  EXPECT_FALSE(fs::exists(dir / "out" / "case.words.tsv"));
}

TEST(BatchRun, NotesOfEachRecordingReachTheSummaryAndReadBack) {
  BatchSummary s;
  BatchRecord r;
  r.name = "line_042";
  r.status = "ok";
  r.notes = {"1 of 9 words may not match the recording ('Zorg' at 1.20 s): listen there",
             "word 'Zorg' (line_042.txt line 1): letter rules (not in dictionary)"};
  BatchRecord quiet = r;
  quiet.name = "line_043";
  quiet.notes.clear();
  s.records = {r, quiet};
  for (const auto& [text, name] : {std::pair{formatSummaryTsv(s), "s.tsv"}, std::pair{formatSummaryJson(s), "s.json"}}) {
    const auto back = parseSummary(text, name);
    ASSERT_EQ(back.records.size(), 2u) << name;
    EXPECT_EQ(back.records[0].notes, r.notes) << name;
    EXPECT_TRUE(back.records[1].notes.empty()) << name;
  }
  // A summary written before the notes column reads with no notes.
  const auto old = parseSummary("name\tstatus\taudio_sec\tprocessing_sec\tmean_confidence\tflagged\twords\n"
                                "a\tok\t1\t0.1\t0.9\t0\t3\n", "old.tsv");
  ASSERT_EQ(old.records.size(), 1u);
  EXPECT_TRUE(old.records[0].notes.empty());
}

TEST(BatchRun, ShardSpecErrorsSayWhatIsExpected) {
  EXPECT_EQ(parseShard("2/8").index, 2);
  EXPECT_EQ(parseShard("2/8").count, 8);
  for (const char* bad : {"0/4", "5/4", "x", "1/", "/3", "1/0", "-1/2"}) {
    try {
      parseShard(bad);
      ADD_FAILURE() << bad;
    } catch (const InvalidArgument& e) {
      EXPECT_THAT(std::string(e.what()), HasSubstr("must be K/N")) << e.what();
    }
  }
  EXPECT_EQ(fnv1a64(""), 14695981039346656037ull);  // FNV-1a offset basis
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cull);   // published FNV-1a test vector
}

TEST(BatchRun, SummaryNamesCarryTheirShard) {
  const auto s = shardOfSummaryName("out/batch-summary.2-of-4.json");
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->index, 2);
  EXPECT_EQ(s->count, 4);
  EXPECT_EQ(shardOfSummaryName("/x/night.10-of-12.tsv")->index, 10);
  for (const char* none : {"batch-summary.tsv", "batch-summary.5-of-4.tsv", "batch-summary.0-of-4.tsv",
                           "batch-summary.2-of-.tsv", "take.x-of-4.json", "2-of-4.tsv"}) {
    EXPECT_FALSE(shardOfSummaryName(none).has_value()) << none;
  }
}

TEST(BatchRun, ShardCoverageNamesWhatIsMissingOrRepeated) {
  EXPECT_NO_THROW(checkShardCoverage({"a/batch-summary.2-of-2.json", "b/batch-summary.1-of-2.tsv"}));
  EXPECT_NO_THROW(checkShardCoverage({"monday.tsv", "tuesday.json"}));  // no shard names: not checked
  EXPECT_NO_THROW(checkShardCoverage({"s.1-of-1.tsv", "batch-summary.tsv"}));
  auto messageOf = [](const std::vector<fs::path>& files) -> std::string {
    try {
      checkShardCoverage(files);
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  };
  std::string m = messageOf({"o/batch-summary.1-of-4.json", "o/batch-summary.3-of-4.json"});
  EXPECT_THAT(m, HasSubstr("shards 2, 4 of 4 are missing (summaries given for shards 1, 3)")) << m;
  EXPECT_THAT(m, HasSubstr("run batch --shard 2/4, --shard 4/4 first")) << m;
  m = messageOf({"o/batch-summary.1-of-2.json", "p/batch-summary.1-of-2.json", "o/batch-summary.2-of-2.json"});
  EXPECT_THAT(m, HasSubstr("shard 1 of 2 is given twice (o/batch-summary.1-of-2.json, p/batch-summary.1-of-2.json)")) << m;
  // Each N is its own set: shards of a 2-way and a 3-way run.
  m = messageOf({"a.1-of-2.tsv", "a.2-of-2.tsv", "b.1-of-3.tsv"});
  EXPECT_THAT(m, HasSubstr("shards 2, 3 of 3 are missing")) << m;
  EXPECT_THAT(m, Not(HasSubstr("of 2"))) << m;
  // Named as shards no --shard K/N writes: not taken for plain summaries.
  for (const std::string name : {"x.0-of-2.tsv", "x.3-of-2.tsv"}) {
    m = messageOf({name});
    EXPECT_THAT(m, HasSubstr(name + " is named as shard")) << m;
  }
}

TEST(BatchRun, DamagedSummariesAreRefusedNamingTheLine) {
  const std::string header =
      "name\tstatus\tresumed\taudio_sec\tprocessing_sec\taligner\tmean_confidence\tflagged\twords\taudio\tinput_hash\toutputs\terror\tnotes\n";
  const std::string row = "a\tok\tno\t1.5\t0.2\tacoustic\t0.8\t0\t3\ta.wav\th\ta.words.tsv\t\t\n";
  EXPECT_EQ(parseSummary(header + row, "s.tsv").records.size(), 1u);
  auto messageOf = [](const std::string& text) -> std::string {
    try {
      parseSummary(text, "s.tsv");
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  };
  // Cut short inside its header (head -c 50): it merged as no recordings.
  EXPECT_THAT(messageOf(header.substr(0, 50)), HasSubstr("s.tsv: line 1: the file is cut short"));
  EXPECT_THAT(messageOf(header + row.substr(0, 20)), HasSubstr("s.tsv: line 2: the file is cut short"));
  for (const std::string bad : {"nan", "-5", "inf"}) {
    std::string damaged = row;
    damaged.replace(damaged.find("1.5"), 3, bad);
    const std::string m = messageOf(header + damaged);
    EXPECT_THAT(m, HasSubstr("s.tsv: line 2: column audio_sec '" + bad + "' is not a number")) << m;
  }
  EXPECT_THAT(messageOf(R"({"version": 1, "items": [{"name": "a", "status": "ok", "audio_sec": -5}]})"), HasSubstr("audio_sec"));
}

TEST(BatchRun, MergeKeepsOkOverFailedAndRejectsNonSummaries) {
  BatchSummary a, b;
  BatchRecord failed;
  failed.name = "x";
  failed.status = "failed";
  failed.error = "boom";
  BatchRecord ok = failed;
  ok.status = "ok";
  ok.error.clear();
  a.records = {ok};
  b.records = {failed};
  EXPECT_EQ(mergeSummaries({a, b}).records.at(0).status, "ok");
  EXPECT_EQ(mergeSummaries({b, a}).records.at(0).status, "ok");
  try {
    parseSummary("start\tend\tword\n0\t1\thi\n", "words.tsv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("words.tsv: line 1: not a batch summary"))
        << e.what();
  }
}

TEST(BatchRun, MergeKeepsTwoRowsOfOneNameFromOneSummary) {
  // a.wav and a.flac in one folder are both refused under the name "a": merging the shard's
  // summary kept one of them, so the merged counts differed from the unsharded run's.
  BatchRecord wav;
  wav.name = "a";
  wav.status = "failed";
  wav.audio = "in/a.wav";
  BatchRecord flac = wav;
  flac.audio = "in/a.flac";
  BatchSummary shard, other;
  shard.records = {wav, flac};
  BatchRecord b;
  b.name = "b";
  b.status = "ok";
  other.records = {b};
  const auto merged = mergeSummaries({shard, other});
  ASSERT_EQ(merged.records.size(), 3u);
  EXPECT_EQ(merged.failed(), 2);
  // A later run of the shard that fixed it (a.flac removed) replaces both rows.
  BatchRecord fixed = wav;
  fixed.status = "ok";
  BatchSummary rerun;
  rerun.records = {fixed};
  const auto again = mergeSummaries({shard, other, rerun});
  ASSERT_EQ(again.records.size(), 2u);
  EXPECT_EQ(again.failed(), 0);
}

TEST(BatchRun, AudioTotalCountsTheRecordingsThatWereLipSynced) {
  BatchRecord ok;
  ok.name = "a";
  ok.status = "ok";
  ok.audioSec = 2.0;
  BatchRecord failed = ok;
  failed.name = "b";
  failed.status = "failed";
  failed.audioSec = 3.0;
  BatchSummary s;
  s.records = {ok, failed};
  EXPECT_DOUBLE_EQ(s.audioSec(), 2.0);
  EXPECT_THAT(formatSummaryJson(s), HasSubstr("\"audio_sec\": 2.0")) << formatSummaryJson(s);
}

TEST(BatchRun, ProgressBarShowsFilesAudioHoursAndEta) {
  BatchProgress p;
  p.filesDone = 3;
  p.filesTotal = 12;
  p.filesFailed = 1;
  p.audioSecDone = 1800;
  p.audioSecTotal = 7200;
  p.elapsedSec = 600;
  EXPECT_DOUBLE_EQ(p.etaSec(), 1800.0);  // 600 s * (7200 - 1800) / 1800
  const std::string bar = formatProgressBar(p, 8);
  EXPECT_EQ(bar, "[##......]  25%  3/12 files  0.50/2.00 h audio  ETA 30m00s  1 failed");
}

TEST(BatchRun, ResumedFilesCountAsDoneButNotInTheEta) {
  // A resumed run used to end its bar at "61%  39/39 files  0.05/0.08 h audio": resumed files
  // added no audio, so the bar never filled and the ETA counted their audio as still to do.
  const test::ScratchDir scratch("batch_run_resume_progress");
  const fs::path dir = scratch.path();
  addClip(dir / "in", "LJ001-0002", "a");
  addClip(dir / "in", "LJ001-0001", "b");
  auto opts = fastOptions(dir / "out");
  ASSERT_EQ(runBatch(collectInputs(dir / "in"), opts, nullptr).ok(), 2);
  fs::remove(dir / "out" / "a.chart.txt");  // a is redone, b resumed
  opts.resume = true;
  opts.progress = ProgressMode::Json;
  std::ostringstream progress;
  runBatch(collectInputs(dir / "in"), opts, &progress);
  std::istringstream lines(progress.str());
  nlohmann::json last;
  for (std::string l; std::getline(lines, l);) last = nlohmann::json::parse(l);
  ASSERT_EQ(last["event"], "done");
  EXPECT_DOUBLE_EQ(last["audio_sec_done"].get<double>(), last["audio_sec_total"].get<double>());

  BatchProgress p;
  p.filesDone = 2;
  p.filesTotal = 4;
  p.audioSecDone = 3000;  // 2000 s of it resumed: 1000 s took the 600 s
  p.audioSecResumed = 2000;
  p.audioSecTotal = 5000;
  p.elapsedSec = 600;
  EXPECT_DOUBLE_EQ(p.etaSec(), 1200.0);  // 600 s * (5000 - 3000) / 1000
  p.audioSecResumed = 3000;  // nothing processed yet: unknown
  EXPECT_LT(p.etaSec(), 0.0);
}

}  // namespace
}  // namespace speaku2::pipeline

namespace speaku2::pipeline {
namespace {

TEST(BatchRun, RecordingsAreTakenShortestAndLongestInTurn) {
  const test::ScratchDir scratch("batch_run_order");
  const fs::path dir = scratch.path();
  testing::addClip(dir / "in", "LJ001-0002", "a_short");  // 1.9 s
  testing::addClip(dir / "in", "LJ001-0001", "b_long");   // 9.7 s
  testing::addClip(dir / "in", "LJ001-0002", "c_short");  // 1.9 s
  BatchOptions o;
  o.sync.aligner = "energy";
  o.sync.formats = {"words"};
  o.outDir = dir / "out";
  o.progress = ProgressMode::Json;
  std::ostringstream progress;
  const auto summary = runBatch(collectInputs(dir / "in"), o, &progress);
  std::istringstream lines(progress.str());
  std::vector<std::string> order;
  for (std::string l; std::getline(lines, l);) {
    const auto j = nlohmann::json::parse(l);
    if (j["event"] == "file") order.push_back(j["name"]);
    if (j["event"] == "start") {
      EXPECT_EQ(j.value("order", ""), "interleaved");
    }
  }
  // Shortest, longest, next shortest (ties in name order): a line is finished early.
  EXPECT_EQ(order, (std::vector<std::string>{"a_short", "b_long", "c_short"}));
  // The summary stays in name order.
  ASSERT_EQ(summary.records.size(), 3u);
  EXPECT_EQ(summary.records[0].name, "a_short");
}

}  // namespace
}  // namespace speaku2::pipeline

namespace speaku2::pipeline {
namespace {

TEST(BatchOversubscription, NoteOnlyWhenJobsTimesThreadsExceedTheCores) {
  EXPECT_EQ(oversubscriptionNote(2, 1, 2), "");
  EXPECT_EQ(oversubscriptionNote(8, 1, 2), "") << "--jobs alone is not this note's business";
  EXPECT_EQ(oversubscriptionNote(1, 2, 2), "");
  EXPECT_EQ(oversubscriptionNote(2, 2, 0), "") << "unknown core count";
  EXPECT_EQ(oversubscriptionNote(2, 2, 2),
            "batch: note: --jobs 2 x --threads 2 = 4 threads on 2 cores: they take turns, and each "
            "worker loads decoders for each of its threads; for many recordings --jobs 2 --threads 1 "
            "is faster (docs/batch.md, Parallel workers)");
}

}  // namespace
}  // namespace speaku2::pipeline
