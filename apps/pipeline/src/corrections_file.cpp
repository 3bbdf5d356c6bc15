// Manual correction: reading the corrections file (any timing format sync writes), checking it
// against the recording and the recorded runs, and aligning the script around its locks.
// Deciding which words are locked: corrections.cpp.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

#include "speaku2/align/constrained.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/timing_io.hpp"
#include "speaku2/formats/textgrid_reader.hpp"
#include "speaku2/pipeline/corrections.hpp"
#include "speaku2/pipeline/timing_history.hpp"

namespace speaku2::pipeline {
namespace fs = std::filesystem;
namespace {

// Files other than the thesis chart keep at least milliseconds; half of one is below anything
// an animator can drag by hand and above the 6-decimal rounding of Audacity and TextGrid files.
constexpr double kMillisecondFormatToleranceSec = 0.0005;

std::string sec(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", s);
  return buf;
}

std::string lowerExt(const fs::path& p) {
  std::string e = p.extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

}  // namespace

double correctionToleranceSec(std::string_view formatName, double fps) {
  if (formatName == "thesis") return 0.5 / fps + 1e-9;
  return kMillisecondFormatToleranceSec;
}

void checkWordOrder(const core::TimingChart& chart, const std::vector<std::string>& places,
                    double toleranceSec, std::optional<double> fps, bool overlapsAllowed,
                    std::string_view who, std::string_view sourceName) {
  const auto& words = chart.words;
  const auto fail = [&](std::size_t later, const std::string& what) {
    return InputError(std::string(who) + ": " + std::string(sourceName) + ": " +
                      (later < places.size() ? places[later] + ": " : std::string()) + what);
  };
  for (std::size_t i = 1; i < words.size(); ++i) {
    const auto& a = words[i - 1];
    const auto& b = words[i];
    if (b.startSec < a.startSec - toleranceSec) {
      throw fail(i, core::describeWord(a, fps) + " and " + core::describeWord(b, fps) +
                        " are out of order: '" + b.text + "' starts before '" + a.text +
                        "' on the line before it; put the lines in the order the words are said");
    }
  }
  if (overlapsAllowed) return;
  if (const auto o = core::firstOverlap(words, toleranceSec)) {
    const auto& a = words[o->earlier];
    const auto& b = words[o->later];
    throw fail(o->later, core::describeOverlap(a, b, fps) + "; move one boundary so that '" + a.text +
                             "' ends before '" + b.text +
                             "' starts (each word's frames are shared by its own phonemes)");
  }
}

core::TimingChart readCorrections(const fs::path& path, double fps, std::string* formatName) {
  const std::string content = core::readTextFile(path, "timing", "save the chart as UTF-8");
  const std::string name = path.string();
  core::TimingChart chart;
  std::string format;
  if (lowerExt(path) == ".textgrid" || formats::looksLikeTextGrid(content)) {
    // The TextGrid reader refuses intervals out of order or overlapping itself, with the line.
    chart = formats::textGridToChart(formats::parseTextGrid(content, name), name);
    format = "textgrid";
  } else {
    const core::ChartFormat f = core::detectChartFormat(path, content);
    std::vector<std::string> places;
    chart = core::parseChart(content, f, fps, name, &places);
    format = f == core::ChartFormat::Thesis ? "thesis" : f == core::ChartFormat::Json ? "json" : "tsv";
    checkWordOrder(chart, places, correctionToleranceSec(format, fps),
                   f == core::ChartFormat::Thesis ? std::optional<double>(fps) : std::nullopt,
                   /*overlapsAllowed=*/true, "corrections", name);
  }
  if (chart.words.empty()) {
    throw InputError("corrections: " + name + ": the file has no words; export the timing from "
                     "speaku2 (NAME.words.tsv, NAME.TextGrid, NAME.chart.txt) and edit that");
  }
  if (formatName) *formatName = format;
  return chart;
}

namespace {

// A thesis chart that ends after the audio at `fps` but not at a higher common rate was most
// likely written at that rate: say so instead of "outside the audio".
void checkChartEndsInAudio(const core::TimingChart& chart, double fps, double audioSec,
                           const std::string& source) {
  const double endSec = chart.words.back().endSec;
  if (audioSec <= 0.0 || endSec <= audioSec + 0.5 / fps) return;
  for (const double c : kCommonFps) {
    if (c <= fps || endSec * fps / c > audioSec + 0.5 / c) continue;
    throw InputError("corrections: " + source + ": its last word '" + chart.words.back().text +
                     "' ends at frame " + std::to_string(core::secondsToFrame(endSec, fps)) + ", " +
                     sec(endSec) + " s at --fps " + detail::fpsText(fps) + ", after the end of the recording (" +
                     sec(audioSec) + " s); a thesis chart does not store its frame rate: if it was "
                     "written at a higher one, pass that with --fps (from --fps " + detail::fpsText(c) +
                     " up the chart ends inside the recording)");
  }
}

// A time within the file's resolution after the end of the audio is the end of the audio: a
// thesis chart stores whole frames, so the last word sync wrote ending at 9.6478 s of a
// 9.655 s recording comes back as frame 232, 9.667 s, and would be refused as outside the
// audio as soon as the word is touched. A time later than that stays outside (validateLocks).
void clampToAudioEnd(core::TimingChart& chart, double audioSec, double toleranceSec) {
  if (audioSec <= 0.0) return;
  for (auto& w : chart.words) {
    for (double* t : {&w.startSec, &w.endSec}) {
      if (*t > audioSec && *t <= audioSec + toleranceSec) *t = audioSec;
    }
  }
}

}  // namespace

CorrectedAlignment alignWithCorrections(const align::Aligner& aligner, const align::AlignInput& input,
                                        const fs::path& correctionsPath, const fs::path& historyPath,
                                        double fps) {
  CorrectedAlignment out;
  std::string format;
  core::TimingChart file = readCorrections(correctionsPath, fps, &format);
  const TimingHistory history = historyPath.empty() ? TimingHistory{} : readTimingHistory(historyPath);
  if (format == "thesis") {
    checkChartFrameRate(core::readTextFile(correctionsPath), fps, history, correctionsPath.string(),
                        "corrections");
    if (input.signal) checkChartEndsInAudio(file, fps, input.signal->durationSec(), correctionsPath.string());
  }
  if (input.signal) clampToAudioEnd(file, input.signal->durationSec(), correctionToleranceSec(format, fps));
  if (history.empty()) {
    out.diagnostics.push_back("corrections: no earlier sync output of this name is recorded in the "
                              "output folder, so every word of " + correctionsPath.string() +
                              " is locked at its times");
  }
  out.plan = planCorrections(input.words, file, history, correctionToleranceSec(format, fps),
                             correctionsPath.string(), input.pronunciations);
  out.plan.correctionsPath = correctionsPath;
  out.plan.formatName = format;
  if (out.plan.baseRun) out.plan.historyPath = historyPath;
  align::AlignInput locked = input;
  locked.locks = out.plan.locks;
  locked.joinedAfter = out.plan.joinedAfter;
  auto res = align::alignWithLocks(aligner, locked);
  out.chart = std::move(res.chart);
  // At the precision every timing file and the history keep, so that a word kept in the next
  // round (read back from the history) is the same number, and its keys the same bytes.
  core::roundTimesToMicrosecond(out.chart);
  for (const auto& note : res.notes) {
    for (std::size_t i = note.first; i < note.last && i < out.plan.alignNotes.size(); ++i) {
      out.plan.alignNotes[i] = note.reason;
    }
  }
  // Dominance and emotion are the file's for every word it has, kept or not: an animator who
  // only types "Happy\0.9" after a word changes how it is keyed, not when.
  for (std::size_t i = 0; i < out.plan.fileWord.size() && i < out.chart.words.size(); ++i) {
    if (const auto j = out.plan.fileWord[i]) {
      out.chart.words[i].dominance = file.words[*j].dominance;
      out.chart.words[i].emotion = file.words[*j].emotion;
      out.chart.words[i].emotionIntensity = file.words[*j].emotionIntensity;
    }
  }
  for (std::size_t i = 0; i < out.plan.edits.size() && i < out.chart.words.size(); ++i) {
    const WordEdit e = out.plan.edits[i];
    if (e == WordEdit::Added || e == WordEdit::Retyped) {
      out.diagnostics.push_back("corrections: script word " + std::to_string(i + 1) + " '" +
                                out.chart.words[i].text + "' " + std::string(toString(e)) +
                                (e == WordEdit::Retyped ? " (file: '" + out.plan.fileText[i] + "')" : "") +
                                ": aligned at " + sec(out.chart.words[i].startSec) + "-" +
                                sec(out.chart.words[i].endSec) + " s");
    }
  }
  for (const auto& d : out.plan.dropped) {
    out.diagnostics.push_back("corrections: '" + d.text + "' (" + sec(d.startSec) + "-" +
                              sec(d.endSec) + " s) is not in the script; not animated");
  }
  for (auto& d : res.diagnostics) out.diagnostics.push_back("corrections: " + d);
  return out;
}

}  // namespace speaku2::pipeline
