// speaku2 align AUDIO --script TEXT --words OUT.words.tsv [--phones …] [--chart …]
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <random>
#include <utility>

#include "commands.hpp"
#include "number_options.hpp"
#include "speaku2/core/timing.hpp"
#include "output_paths.hpp"
#include "script_arg.hpp"
#include "sync_options.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/timing_io.hpp"
#include "speaku2/pipeline/sync.hpp"

namespace {

struct AlignArgs {
  std::string audio;
  speaku2::apps::ScriptArg script;
  std::string words, phones, chart, lexicon, calibration;
  std::string language = "en";
  double fps = 24.0;
  std::string aligner = "auto";
  int threads = 1;
  bool quiet = false;
};

}  // namespace

SPEAKU2_COMMAND(15, [](CLI::App& app) {
  auto args = std::make_shared<AlignArgs>();
  auto* sub = app.add_subcommand("align", "Find every script word's start and end in a recording "
                                          "(no keyframes): words/phones TSV, thesis chart");
  sub->add_option("audio", args->audio, "Recording (WAV, FLAC, OGG)")->required();
  sub->add_option("--script", args->script.script,
                  "Script: a text file, or the words themselves (a value with a '/' or a file "
                  "extension such as .txt must name an existing file)");
  sub->add_option("--script-text", args->script.scriptText, "Script words given inline")
      ->excludes(sub->get_option("--script"));
  sub->add_option("--words", args->words, "Write start<TAB>end<TAB>word (seconds) here")->required();
  sub->add_option("--phones", args->phones, "Write start<TAB>end<TAB>PHONE (ARPAbet) here");
  sub->add_option("--chart", args->chart, "Write the thesis' frame chart here");
  sub->add_option("--fps", args->fps, "Frames per second (1 to 1000) of the chart")
      ->capture_default_str()
      ->check(speaku2::apps::numberBetween(speaku2::core::kMinFps, speaku2::core::kMaxFps));
  sub->add_option("--aligner", args->aligner, speaku2::apps::alignerHelp())->capture_default_str();
  speaku2::apps::addThreadsOption(sub, args->threads);
  sub->add_option("--calibration", args->calibration, speaku2::apps::calibrationHelp());
  sub->add_option("--lexicon", args->lexicon, "User pronunciation lexicon file");
  sub->add_option("--language", args->language, speaku2::apps::languageHelp(true))->capture_default_str();
  sub->add_flag("-q,--quiet", args->quiet, "No progress on stderr");
  sub->callback([args] {
    using namespace speaku2;
    // Every output folder is checked before any work, and no output may be an input.
    for (const auto& [option, file] : {std::pair{"--words", &args->words}, std::pair{"--phones", &args->phones},
                                       std::pair{"--chart", &args->chart}}) {
      if (!file->empty()) apps::checkOutputFile("align", option, *file);
    }
    const auto scriptFile = args->script.scriptText.empty() && !args->script.script.empty()
                                ? pipeline::resolveScriptValue(args->script.script, {}, "")
                                : pipeline::ScriptSource{};
    apps::checkOutputsAreNew("align",
                             {{"--words", args->words}, {"--phones", args->phones}, {"--chart", args->chart}},
                             {{"audio", args->audio},
                              {"--script", scriptFile.isFile ? scriptFile.path : std::filesystem::path()},
                              {"--lexicon", args->lexicon},
                              {"--calibration", args->calibration}});
    const auto [text, name] = apps::resolveScript(args->script);  // before loading any model
    pipeline::SyncOptions options;
    options.aligner = args->aligner;
    options.threads = args->threads;
    options.fps = args->fps;
    options.progress = !args->quiet;
    if (!args->lexicon.empty()) options.g2p.lexiconPath = args->lexicon;
    options.g2p.language = args->language;
    const std::string chosen = apps::resolveAutoLanguage(options.g2p, text);  // --language auto
    if (!chosen.empty() && !args->quiet) std::cerr << "speaku2: note: " << chosen << "\n";
    if (!args->calibration.empty()) options.calibrationPath = args->calibration;
    pipeline::Session session(options);
    const auto out = session.align(args->audio, text, name);
    // Render all first, then write: an error leaves no file behind.
    const std::string words = core::formatWordsTsv(out.chart);
    const std::string phones = args->phones.empty() ? "" : core::formatPhonesTsv(out.chart);
    const std::string chart = args->chart.empty() ? "" : core::formatThesisChart(out.chart, args->fps);
    core::writeFileAtomically(args->words, words);
    if (!args->phones.empty()) core::writeFileAtomically(args->phones, phones);
    if (!args->chart.empty()) core::writeFileAtomically(args->chart, chart);
    if (!args->quiet) {
      for (const auto& d : out.diagnostics) std::cerr << "speaku2: note: " << d << "\n";
    }
  });
});
