// speaku2 keys: a timing chart (thesis frames, TSV seconds or JSON) -> blendshape keyframes as
// JSON and as a Maya MEL script, with the thesis' classic keyframe engine (§4.3.2).
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "number_options.hpp"
#include "sync_options.hpp"
#include "speaku2/core/timing.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/expression_layer.hpp"
#include "speaku2/core/chart_pronunciation.hpp"
#include "speaku2/core/keyframe.hpp"
#include "speaku2/core/language.hpp"
#include "speaku2/core/keys_output.hpp"
#include "speaku2/core/phonemizer.hpp"
#include "speaku2/core/text.hpp"
#include "speaku2/core/timing_io.hpp"
#include "speaku2/core/viseme_schema.hpp"
#include "speaku2/pipeline/corrections.hpp"
#include "speaku2/pipeline/timing_history.hpp"

namespace speaku2::apps {
namespace {

namespace fs = std::filesystem;

struct KeysArgs {
  std::string chart;
  std::string chartFormat = "auto";
  double fps = 24.0;
  std::string schema = "10";
  std::string map;
  std::optional<double> dominance;
  std::string blendshape = "visemes";
  std::string strategy = "classic";
  std::optional<double> leadMs;
  double articulation = 1.0;
  std::string g2p = "auto";
  std::string dictPath = SPEAKU2_DEFAULT_CMUDICT;
  std::string lexiconPath;
  std::string language;  ///< empty: the chart's own (a JSON chart names it), else en
  std::string outDir;
  std::string emotion;
  std::string blinks = "off";  // the thesis workflow keys what the chart says; sync blinks by default
  std::string questionCue = "on";
  std::string expressionMap;
  std::string expressionBlendshape;
};

/// "demo.chart.txt" -> "demo", "take1.words.tsv" -> "take1", "a.json" -> "a".
std::string outputStem(const fs::path& chart) {
  static const std::vector<std::string> kSuffixes = {".txt", ".tsv", ".json", ".words",
                                                     ".chart", ".labels", ".timing"};
  fs::path name = chart.filename();
  while (name.has_extension()) {
    const std::string ext = name.extension().string();
    if (std::find(kSuffixes.begin(), kSuffixes.end(), ext) == kSuffixes.end()) break;
    name = name.stem();
  }
  return name.empty() ? std::string("keys") : name.string();
}

std::string formatFps(double fps) {
  std::ostringstream ss;
  ss << fps;
  return ss.str();
}

/// The chart. Rejects lines out of time order, as sync --corrections does (same check, same
/// tolerance and wording), and words that overlap: the engine shares a word's frames among its
/// phonemes, so an overlap would silently cut the earlier word's.
core::TimingChart readChart(const KeysArgs& args) {
  const std::string text = core::readTextFile(args.chart, "timing", "save the chart as UTF-8");
  const core::ChartFormat format = args.chartFormat == "auto"     ? core::detectChartFormat(args.chart, text)
                                   : args.chartFormat == "thesis" ? core::ChartFormat::Thesis
                                   : args.chartFormat == "tsv"    ? core::ChartFormat::Tsv
                                                                  : core::ChartFormat::Json;
  std::vector<std::string> places;
  core::TimingChart chart = core::parseChart(text, format, args.fps, args.chart, &places);
  const bool thesis = format == core::ChartFormat::Thesis;
  if (thesis) {
    // A chart sync wrote (OUTDIR/NAME.chart.txt) has NAME's timing history next to it: read at
    // another --fps than it was written at, every key would land at the wrong time.
    const fs::path chartPath(args.chart);
    pipeline::TimingHistory history;
    try {
      history = pipeline::readTimingHistory(
          pipeline::timingHistoryPath(chartPath.parent_path(), outputStem(chartPath)));
    } catch (const InputError&) {
      // A damaged history only means there is nothing to check against.
    }
    pipeline::checkChartFrameRate(text, args.fps, history, args.chart, "keys");
  }
  const std::string formatName = thesis ? "thesis" : format == core::ChartFormat::Tsv ? "tsv" : "json";
  pipeline::checkWordOrder(chart, places, pipeline::correctionToleranceSec(formatName, args.fps),
                           thesis ? std::optional<double>(args.fps) : std::nullopt,
                           /*overlapsAllowed=*/false, "keys", args.chart);
  return chart;
}

void runKeys(const KeysArgs& args) {
  const fs::path outDir(args.outDir);
  std::error_code ec;
  // A missing folder is created, as sync and batch do, once the keys are made (bad input leaves
  // no new folder); the nearest one that exists must be a folder.
  fs::path existing = outDir;
  while (!existing.empty() && !fs::exists(existing, ec)) existing = existing.parent_path();
  if (!existing.empty() && !fs::is_directory(existing, ec)) {
    throw InputError(existing == outDir
                         ? "keys: -o " + args.outDir + " is a file, not a folder; give the folder to write NAME.keys.json and NAME.mel into"
                         : "keys: cannot create output folder " + args.outDir + ": " + existing.string() +
                               " is a file, not a folder; choose another path with -o");
  }
  // A missing chart is bad input (exit 1), like a missing recording or script; not CLI11's
  // ExistingFile check, which makes it a usage error (exit 2).
  if (!fs::exists(args.chart, ec)) {
    throw InputError("keys: chart " + args.chart + " not found; check the path");
  }
  const core::TimingChart chart = readChart(args);
  if (chart.words.empty()) {
    throw InputError("keys: " + args.chart + ": the chart has no words");
  }
  const core::VisemeSchema schema = core::loadSchema(args.schema);
  const core::TargetMap map =
      args.map.empty() ? core::defaultTargetMap(schema) : core::loadTargetMap(args.map, schema);
  core::PhonemizerOptions phonemizerOptions;
  phonemizerOptions.mode = core::g2pModeFromString(args.g2p);
  phonemizerOptions.dictionaryPath = args.dictPath;
  if (!args.lexiconPath.empty()) phonemizerOptions.lexiconPath = args.lexiconPath;
  // A chart sync wrote for another language names it (NAME.chart.json): keys reads its words in
  // that language unless --language says otherwise.
  const bool autoLanguage = core::asciiLower(args.language) == "auto";
  if ((args.language.empty() || autoLanguage) && !chart.language.empty()) {
    try {
      phonemizerOptions.language = core::language(chart.language).code;
    } catch (const InvalidArgument& e) {  // the file is at fault, not an option: exit 1
      throw InputError("keys: " + args.chart + ": the chart's \"language\": " + e.what() +
                       "; fix the chart or choose with --language");
    }
  } else if (autoLanguage) {  // a chart that names no language: judged by its words
    std::string words;
    for (const auto& w : chart.words) words += w.text + " ";
    phonemizerOptions.language = "auto";
    std::cerr << "speaku2: note: " << apps::resolveAutoLanguage(phonemizerOptions, words) << "\n";
  } else {
    phonemizerOptions.language = args.language.empty() ? std::string("en") : args.language;
  }
  const core::Phonemizer phonemizer(phonemizerOptions);
  const auto pronunciations = core::pronounceChart(chart, phonemizer);

  core::KeyframeOptions options;
  options.fps = args.fps;
  options.dominance = args.dominance;
  options.leadMs = args.leadMs;
  options.articulation = args.articulation;
  options.blendshapeNode = args.blendshape;
  const auto strategy = core::makeKeyframeStrategy(args.strategy);
  core::Animation animation = strategy->animate(chart, pronunciations, schema, map, options);
  // The chart's fourth field, keyed on the expression targets (docs/emotions.md).
  core::ExpressionOptions expression;
  if (!args.emotion.empty()) {
    const auto tag = parseEmotionOption(args.emotion, "keys");
    expression.lineEmotion = tag.emotion;
    expression.lineIntensity = tag.intensity;
  }
  expression.blinks = args.blinks == "on";
  expression.questionCue = args.questionCue == "on";
  if (!args.expressionBlendshape.empty() && !core::isValidMayaNodeName(args.expressionBlendshape)) {
    throw InvalidArgument("keys: --expression-blendshape " +
                          core::invalidMayaNodeNameMessage(args.expressionBlendshape, "--expression-blendshape"));
  }
  animation.expressionNode = args.expressionBlendshape;
  const core::ExpressionMap expressionMap =
      args.expressionMap.empty() ? core::defaultExpressionMap() : core::loadExpressionMap(args.expressionMap);
  core::addExpressionLayer(animation, chart, schema, expressionMap, expression);

  // Both files are formatted before either is written: an error leaves no output at all. At a
  // rate Maya has no time unit for (27 fps) there is no MEL script, as sync leaves it out.
  const std::string stem = outputStem(args.chart);
  const fs::path jsonPath = outDir / (stem + ".keys.json");
  const fs::path melPath = outDir / (stem + ".mel");
  const bool withMel = !core::mayaTimeUnit(args.fps).empty();
  std::vector<std::pair<fs::path, std::string>> files = {{jsonPath, core::formatKeysJson(animation)}};
  if (withMel) files.emplace_back(melPath, core::formatMel(animation));
  if (!fs::is_directory(outDir, ec)) {
    fs::create_directories(outDir, ec);
    if (ec) throw InputError("keys: cannot create output folder " + args.outDir + ": " + ec.message());
  }
  core::writeFilesAtomically(files);  // all new, or none

  std::size_t bySource[3] = {0, 0, 0};
  for (const auto& p : pronunciations) ++bySource[static_cast<int>(p.source)];
  std::string out;
  out += "keys: " + std::to_string(chart.words.size()) + " words (" +
         std::to_string(bySource[static_cast<int>(core::PronunciationSource::Lexicon)]) +
         " lexicon, " +
         std::to_string(bySource[static_cast<int>(core::PronunciationSource::Dictionary)]) +
         " dict, " + std::to_string(bySource[static_cast<int>(core::PronunciationSource::Rules)]) +
         " rules), schema " + schema.name + " (" + std::to_string(schema.groups.size()) +
         " targets), " + std::to_string(animation.keyCount()) + " keys, frames " +
         std::to_string(static_cast<long long>(animation.firstFrame)) + "-" +
         std::to_string(static_cast<long long>(animation.lastFrame)) + " at " +
         formatFps(args.fps) + " fps\n";
  if (!animation.expressionTracks.empty()) {
    std::size_t keys = 0;
    for (const auto& t : animation.expressionTracks) keys += t.keys.size();
    out += "expressions: " + std::to_string(keys) + " keys on " + std::to_string(animation.expressionTracks.size()) +
           " expression targets\n";
  }
  for (const auto& d : animation.diagnostics) out += "note: " + d.message + "\n";
  if (!animation.expressionMissing.empty()) {
    out += "note: expression map: no rig target for " + core::joined(animation.expressionMissing, ", ") +
           "; those expressions are not keyed\n";
  }
  if (!withMel) out += "note: " + melPath.filename().string() + " not written: " + core::noMayaTimeUnitMessage(args.fps) + "\n";
  for (const auto& f : files) out += "wrote " + f.first.string() + "\n";
  std::cout << out;
}

}  // namespace

SPEAKU2_COMMAND(30, [](CLI::App& app) {
  auto args = std::make_shared<KeysArgs>();
  auto* sub = app.add_subcommand(
      "keys",
      "Turn a timing chart into blendshape keyframes, by default with the thesis' classic "
      "engine: each word's frames are split evenly over its phonemes (leftover frames to the "
      "first), the active viseme is keyed at the dominance and every other at 0, with rest keys "
      "around pauses; --strategy natural gives coarticulated motion from the chart's phone "
      "times (a JSON chart's phones; without them, phones placed by typical durations). Writes OUTDIR/NAME.keys.json (per-target key lists) and OUTDIR/NAME.mel (a Maya "
      "script that keys the blendShape node), NAME being the chart's file name without "
      ".txt/.tsv/.json/.chart/.words. Chart formats: docs/charts.md.");
  sub->add_option("chart", args->chart,
                  "Timing chart: the thesis' word\\start\\end\\emotion lines (frames), "
                  "start<TAB>end<TAB>word (seconds; an Audacity label track) or JSON")
      ->required();
  sub->add_option("--chart-format", args->chartFormat,
                  "Chart format: auto = from the extension (.json, .tsv) and content, or thesis, "
                  "tsv, json")
      ->check(CLI::IsMember({"auto", "thesis", "tsv", "json"}))
      ->capture_default_str();
  sub->add_option("--fps", args->fps,
                  "Frames per second (1 to 1000) of the animation, and of a thesis chart's frame "
                  "numbers; e.g. 24, 25, 29.97, 30, 48, 50, 60")
      ->check(numberBetween(speaku2::core::kMinFps, speaku2::core::kMaxFps))
      ->capture_default_str();
  sub->add_option("--schema", args->schema, schemaHelp())->capture_default_str();
  sub->add_option("--map", args->map, mapHelp());
  sub->add_option("--dominance", args->dominance, dominanceHelp("a chart's"))
      ->check(numberBetween(0.0, 1.0));
  sub->add_option("--blendshape", args->blendshape,
                  "Name of the Maya blendShape node holding the viseme targets (used by the MEL "
                  "script)")
      ->capture_default_str();
  sub->add_option("--strategy", args->strategy, strategyHelp())
      ->check(CLI::IsMember(core::keyframeStrategyNames()))
      ->capture_default_str();
  addMotionOptions(sub, args->leadMs, args->articulation);
  sub->add_option("--g2p", args->g2p,
                  "Where pronunciations come from: rules = NRL letter-to-sound rules only (the "
                  "2002 plug-in); dict = lexicon and dictionary only, an unknown word is an "
                  "error; auto = lexicon, then dictionary, then rules")
      ->check(CLI::IsMember({"rules", "dict", "auto"}))
      ->capture_default_str();
  sub->add_option("--dict", args->dictPath, "Pronunciation dictionary in CMUdict format")
      ->capture_default_str();
  sub->add_option("--language", args->language,
                  speaku2::apps::languageHelp(true) + " (a chart naming its language: that one; else judged by "
                  "the chart's words); default: the language a JSON chart names, else en");
  sub->add_option("--lexicon", args->lexiconPath,
                  "User lexicon overriding the dictionary and the rules ('word PH PH...' "
                  "lines); default: none");
  addExpressionOptions(sub, args->emotion, args->blinks, args->questionCue, args->expressionMap,
                       args->expressionBlendshape);
  sub->add_option("-o,--output-dir", args->outDir,
                  "Folder to write NAME.keys.json and NAME.mel into (created if missing)")
      ->required();
  sub->callback([args] { runKeys(*args); });
});

}  // namespace speaku2::apps
