// Round trip for every corrections format on a real recording (test_audio/LJ001-0003):
// sync -> export the timing in the format -> edit ONE boundary in the file's text, as a user
// would in Audacity, Praat or a text editor -> sync --corrections: the edited boundary comes
// back exactly, and the chart is consistent (script order, no overlaps, inside the audio),
// words far from the edit keep their times, and the review report says what happened.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "scratch_dir.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/timing_io.hpp"
#include "speaku2/formats/text_formats.hpp"
#include "speaku2/pipeline/sync.hpp"

namespace speaku2::pipeline {
namespace {
using ::testing::HasSubstr;
namespace fs = std::filesystem;

const fs::path kClip = fs::path(SPEAKU2_SOURCE_DIR) / "test_audio" / "LJ001-0003.wav";
const fs::path kScript = fs::path(SPEAKU2_SOURCE_DIR) / "test_audio" / "LJ001-0003.txt";
constexpr double kFps = 24.0;

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}
std::string join(const std::vector<std::string>& ls) {
  std::string s;
  for (const auto& l : ls) s += l + "\n";
  return s;
}
std::vector<std::string> splitOn(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (const char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6f", v);
  return buf;
}

struct Case {
  const char* name;       ///< test name
  const char* format;     ///< words_tsv, audacity, textgrid, thesis, json
  const char* extension;  ///< of the exported file
  const char* aligner = "energy";  ///< "energy": deterministic and fast; "auto": the default
};

// Exports `chart` in the case's format, then edits word `k`'s end to `newEnd` in the text.
// Returns the edited end as the format stores it (whole frames for the thesis chart).
double exportAndEdit(const Case& c, const core::TimingChart& chart, double audioSec, std::size_t k,
                     double newEnd, const fs::path& file) {
  const std::string format = c.format;
  std::string text;
  double stored = newEnd;
  if (format == "words_tsv" || format == "audacity") {
    text = format == "audacity" ? formats::formatAudacityLabels(chart) : core::formatWordsTsv(chart);
    auto ls = lines(text);
    auto cols = splitOn(ls[k], '\t');
    cols[1] = num(newEnd);
    std::string l;
    for (std::size_t i = 0; i < cols.size(); ++i) l += (i ? "\t" : "") + cols[i];
    ls[k] = l;
    text = join(ls);
  } else if (format == "thesis") {
    text = core::formatThesisChart(chart, kFps);
    auto ls = lines(text);
    std::size_t row = 0;  // k-th word line (the chart may start with comments)
    for (std::size_t seen = 0; row < ls.size(); ++row) {
      if (ls[row].empty() || ls[row][0] == '#') continue;
      if (seen++ == k) break;
    }
    auto fields = splitOn(ls[row], '\\');
    const int frame = int(std::lround(newEnd * kFps));
    fields[2] = std::to_string(frame);
    std::string l;
    for (std::size_t i = 0; i < fields.size(); ++i) l += (i ? "\\" : "") + fields[i];
    ls[row] = l;
    text = join(ls);
    stored = frame / kFps;
  } else if (format == "json") {
    auto j = nlohmann::json::parse(core::formatJsonChart(chart));
    j["words"][k]["end"] = newEnd;
    text = j.dump(2);
  } else if (format == "textgrid") {
    formats::ExportContext ctx;
    ctx.chart = chart;
    ctx.audioSec = audioSec;
    ctx.fps = kFps;
    text = formats::formatTextGrid(ctx);
    // Praat moves a boundary: the word's xmax and the next interval's xmin, in the words tier.
    auto ls = lines(text);
    std::size_t i = 0;
    while (i < ls.size() && ls[i].find("name = \"words\"") == std::string::npos) ++i;
    std::size_t seen = 0, textLine = 0;
    for (; i < ls.size(); ++i) {
      if (ls[i].find("text = \"") != std::string::npos && ls[i].find("text = \"\"") == std::string::npos &&
          seen++ == k) {
        textLine = i;
        break;
      }
    }
    EXPECT_GT(textLine, 0u);
    EXPECT_THAT(ls[textLine], HasSubstr(chart.words[k].text)) << ls[textLine];
    ls[textLine - 1] = "            xmax = " + num(newEnd) + " ";
    ls[textLine + 2] = "            xmin = " + num(newEnd) + " ";
    EXPECT_THAT(ls[textLine + 1], HasSubstr("intervals ["));
    text = join(ls);
  }
  std::ofstream(file, std::ios::binary) << text;
  return stored;
}

class CorrectionsRoundTrip : public ::testing::TestWithParam<Case> {};

TEST_P(CorrectionsRoundTrip, OneEditedBoundaryComesBackExactlyAndTheChartStaysConsistent) {
  const Case c = GetParam();
  const test::ScratchDir scratch(std::string("roundtrip_") + c.name);
  const fs::path& dir = scratch.path();
  SyncOptions opts;
  opts.aligner = c.aligner;
  opts.fps = kFps;
  opts.formats = {"words", "phones"};
  Session session(opts);
  SyncRequest req;
  req.audioPath = kClip;
  req.scriptText = core::readTextFile(kScript);
  req.scriptName = kScript.string();
  req.outDir = dir;
  req.outputName = "take";
  const SyncResult first = session.run(req);
  const auto& before = first.chart.words;
  ASSERT_GT(before.size(), 10u);

  // The edit: word k ends 0.15 s later than aligned, past its neighbour's start.
  const std::size_t k = before.size() / 2;
  const double newEnd = std::min(before[k].endSec + 0.15, before[k + 1].endSec - 0.01);
  const fs::path file = dir / (std::string("take.fixed") + c.extension);
  const double edited = exportAndEdit(c, first.chart, first.audioSec, k, newEnd, file);

  req.correctionsPath = file;
  const SyncResult second = session.run(req);
  const auto& after = second.chart.words;
  ASSERT_TRUE(second.corrections.has_value());
  const CorrectionPlan& plan = *second.corrections;
  ASSERT_TRUE(plan.baseRun.has_value()) << "compared with the first run's recorded timing";
  EXPECT_EQ(*plan.baseRun, 1);

  // Exactly the edited boundary.
  ASSERT_EQ(after.size(), before.size());
  EXPECT_EQ(plan.edits[k], WordEdit::Corrected);
  EXPECT_NEAR(after[k].endSec, edited, 1e-6);
  EXPECT_EQ(after[k].source, core::TimingSource::Locked);
  if (std::string(c.format) != "thesis") {
    EXPECT_NEAR(after[k].startSec, before[k].startSec, 1e-6);
  }
  // Consistent: script order, no overlaps, inside the audio; the neighbour follows.
  for (std::size_t i = 0; i < after.size(); ++i) {
    EXPECT_EQ(after[i].text, before[i].text);
    EXPECT_LE(after[i].startSec, after[i].endSec);
    EXPECT_GE(after[i].startSec, 0.0);
    EXPECT_LE(after[i].endSec, second.audioSec + 1e-9);
    if (i > 0) {
      EXPECT_GE(after[i].startSec, after[i - 1].endSec - 1e-9) << "overlap at word " << i;
    }
  }
  EXPECT_GE(after[k + 1].startSec, edited - 1e-9);
  // Phones: in time order without overlaps, each inside its word.
  ASSERT_FALSE(second.chart.phones.empty());
  for (std::size_t i = 0; i < second.chart.phones.size(); ++i) {
    const auto& p = second.chart.phones[i];
    if (i > 0) {
      EXPECT_GE(p.startSec, second.chart.phones[i - 1].endSec - 1e-9) << "phone " << i;
    }
    ASSERT_GE(p.wordIndex, 0);
    const auto& w = after[std::size_t(p.wordIndex)];
    EXPECT_GE(p.startSec, w.startSec - 1e-9) << p.phone << " of " << w.text;
    EXPECT_LE(p.endSec, w.endSec + 1e-9) << p.phone << " of " << w.text;
  }
  // Only the edit (and, for a TextGrid, the interval after it, which Praat moves too) counts as
  // corrected; words two or more away keep their previous times exactly.
  const int corrected = plan.count(WordEdit::Corrected);
  EXPECT_GE(corrected, 1);
  EXPECT_LE(corrected, std::string(c.format) == "textgrid" ? 2 : 1);
  for (std::size_t i = 0; i < after.size(); ++i) {
    if (plan.edits[i] != WordEdit::Kept) continue;
    EXPECT_DOUBLE_EQ(after[i].startSec, before[i].startSec) << i;
    EXPECT_DOUBLE_EQ(after[i].endSec, before[i].endSec) << i;
  }
  EXPECT_GE(plan.count(WordEdit::Kept), int(before.size()) - 5);

  // Review written, naming the corrections file and the counts.
  const std::string review = core::readTextFile(dir / "take.review.txt");
  EXPECT_THAT(review, HasSubstr(file.string())) << review;
  EXPECT_THAT(review, HasSubstr(std::to_string(corrected) + " corrected")) << review;

  // Re-importing the corrected output again changes nothing: corrections are idempotent.
  fs::copy_file(dir / "take.words.tsv", dir / "take.again.tsv");
  req.correctionsPath = dir / "take.again.tsv";
  const SyncResult third = session.run(req);
  for (std::size_t i = 0; i < after.size(); ++i) {
    EXPECT_NEAR(third.chart.words[i].startSec, after[i].startSec, 0.0005) << i;
    EXPECT_NEAR(third.chart.words[i].endSec, after[i].endSec, 0.0005) << i;
  }
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Formats, CorrectionsRoundTrip,
                         ::testing::Values(Case{"words_tsv", "words_tsv", ".tsv"},
                                           Case{"audacity", "audacity", ".txt"},
                                           Case{"textgrid", "textgrid", ".TextGrid"},
                                           Case{"thesis", "thesis", ".chart.txt"},
                                           Case{"json", "json", ".json"},
                                           // The default aligner (acoustic when its model is
                                           // installed): the rules do not depend on it.
                                           Case{"textgrid_default_aligner", "textgrid", ".TextGrid", "auto"},
                                           Case{"thesis_default_aligner", "thesis", ".chart.txt", "auto"}),
                         [](const auto& param) { return std::string(param.param.name); });

}  // namespace
}  // namespace speaku2::pipeline
