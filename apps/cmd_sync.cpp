// speaku2 sync AUDIO --script TEXT -o OUTDIR: align, keyframe, write timings and keys.
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "script_arg.hpp"
#include "speaku2/formats/format.hpp"
#include "speaku2/pipeline/sync.hpp"

namespace {

struct SyncArgs {
  std::string audio;
  speaku2::apps::ScriptArg script;
  std::string outDir;
  std::string name;
  std::string map;
  std::string lexicon;
  std::string corrections;  ///< --corrections FILE (docs/corrections.md)
  std::string formats;  ///< --format LIST (empty: SyncOptions' default)
  std::string rig;      ///< --rig FILE.glb
  std::string g2p = "auto";
  bool quiet = false;
  speaku2::pipeline::SyncOptions options;
};

}  // namespace

SPEAKU2_COMMAND(20, [](CLI::App& app) {
  auto args = std::make_shared<SyncArgs>();
  auto* sub = app.add_subcommand(
      "sync", "Align a recording with its script, then keyframe it: writes the --format files "
              "(default NAME.words.tsv, NAME.phones.tsv, NAME.chart.txt, NAME.keys.json and "
              "NAME.mel) into OUTDIR");
  sub->add_option("audio", args->audio, "Recording (WAV, FLAC, OGG; any rate, mono or stereo)")
      ->required();
  sub->add_option("--script", args->script.script,
                  "Script: a text file, or the words themselves");
  sub->add_option("--script-text", args->script.scriptText, "Script words given inline");
  sub->add_option("-o,--out", args->outDir, "Output folder (must exist)")->required();
  sub->add_option("--name", args->name, "NAME of the output files (default: the audio file's stem)");
  sub->add_option("--fps", args->options.fps, "Animation frames per second")->capture_default_str();
  sub->add_option("--schema", args->options.schema, "Viseme schema name or file")->capture_default_str();
  sub->add_option("--map", args->map, "Schema group -> blendshape target map file");
  sub->add_option("--dominance", args->options.dominance, "Viseme weight in [0, 1]")->capture_default_str();
  sub->add_option("--blendshape", args->options.blendshapeNode, "Maya blendShape node name")
      ->capture_default_str();
  sub->add_option("--aligner", args->options.aligner, "auto | acoustic | energy")->capture_default_str();
  sub->add_option("--strategy", args->options.strategy, "Keyframe strategy")->capture_default_str();
  sub->add_option("--lexicon", args->lexicon, "User pronunciation lexicon file");
  sub->add_option("--corrections", args->corrections,
                  "Corrected timing (Audacity labels/words TSV, Praat TextGrid, thesis chart or "
                  "JSON chart): corrected words keep their times exactly, the spans between them "
                  "are re-aligned (docs/corrections.md)");
  {
    std::string names;
    for (const auto& n : speaku2::formats::formatNames()) names += (names.empty() ? "" : ",") + n;
    sub->add_option("--format", args->formats,
                    "Comma-separated output formats, or all (docs/formats.md): " + names +
                        " (default: words,phones,chart,json,mel)");
  }
  sub->add_option("--rig", args->rig,
                  "Your glTF binary (.glb) with morph targets: the glb format animates it instead "
                  "of the demo head (target names through --map, docs/rigs.md)");
  sub->add_flag("-q,--quiet", args->quiet, "No progress bar and no diagnostics on stderr");
  sub->add_flag("--review", args->options.review,
                "Also write NAME.review.tsv and NAME.review.txt: suspected script mismatches and "
                "low-confidence words first, with times (always written with --corrections)");
  sub->callback([args] {
    using namespace speaku2;
    auto options = args->options;
    if (!args->map.empty()) options.mapPath = args->map;
    if (!args->lexicon.empty()) options.g2p.lexiconPath = args->lexicon;
    if (!args->formats.empty()) {
      options.formats.clear();
      for (const auto* f : formats::selectFormats(args->formats)) options.formats.push_back(f->name);
    }
    if (!args->rig.empty()) options.rigGlb = args->rig;
    options.progress = !args->quiet;
    pipeline::SyncRequest req;
    req.audioPath = args->audio;
    std::tie(req.scriptText, req.scriptName) = apps::resolveScript(args->script);
    req.outDir = args->outDir;
    req.outputName = args->name;
    if (!args->corrections.empty()) req.correctionsPath = args->corrections;
    pipeline::checkOutputDir(req.outDir);  // before loading any model
    pipeline::Session session(options);
    const auto result = session.run(req);
    if (!args->quiet) {
      for (const auto& d : result.diagnostics) std::cerr << "speaku2: note: " << d << "\n";
      std::cerr << "speaku2: " << result.chart.words.size() << " words aligned with '"
                << result.alignerUsed << "' (mean confidence " << result.meanConfidence << ")\n";
    }
    for (const auto& p : result.written) std::cout << p.string() << "\n";
  });
});
