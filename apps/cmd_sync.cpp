// speaku2 sync AUDIO [--script TEXT] -o OUTDIR: align, keyframe, write timings and keys;
// without a script, the speech is recognised first and its transcript written beside them.
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "script_arg.hpp"
#include "sync_options.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/language.hpp"
#include "speaku2/core/text.hpp"
#include "speaku2/pipeline/recognised_script.hpp"
#include "speaku2/pipeline/sync.hpp"

namespace {

struct SyncArgs {
  std::string audio;
  speaku2::apps::ScriptArg script;
  std::string outDir;
  std::string name;
  std::string corrections;  ///< --corrections FILE (docs/corrections.md)
  bool quiet = false;
  speaku2::apps::SyncOptionArgs shared;
};

}  // namespace

SPEAKU2_COMMAND(20, [](CLI::App& app) {
  auto args = std::make_shared<SyncArgs>();
  auto* sub = app.add_subcommand(
      "sync", "Align a recording with its script, then keyframe it: writes the --format files "
              "(default NAME.words.tsv, NAME.phones.tsv, NAME.chart.txt, NAME.keys.json and "
              "NAME.mel) into OUTDIR. Without --script the speech is recognised (PocketSphinx, "
              "English) and its words written to NAME.transcript.txt: correct it and give it "
              "back with --script");
  sub->add_option("audio", args->audio, "Recording (WAV, FLAC, OGG; any rate, mono or stereo)")
      ->required();
  sub->add_option("--script", args->script.script,
                  "Script: a text file, or the words themselves (a value with a '/' or a file "
                  "extension such as .txt must name an existing file); default: recognise the "
                  "speech (less accurate: docs/accuracy.md, Without a script)");
  sub->add_option("--script-text", args->script.scriptText, "Script words given inline")
      ->excludes(sub->get_option("--script"));
  sub->add_option("-o,--out", args->outDir, "Output folder (created with its parents if missing)")->required();
  sub->add_option("--name", args->name,
                  "NAME of the output files (default: the audio file's stem); may name a "
                  "sub-folder of OUTDIR (scene1/take2) but must stay inside it (no '..', not "
                  "absolute)");
  sub->add_option("--corrections", args->corrections,
                  "Corrected timing (Audacity labels/words TSV, Praat TextGrid, thesis chart or "
                  "JSON chart): corrected words keep their times exactly, the spans between them "
                  "are re-aligned (docs/corrections.md)");
  sub->add_flag("-q,--quiet", args->quiet, "No progress bar and no diagnostics on stderr");
  speaku2::apps::addSyncOptions(sub, args->shared, "the recording", true);
  sub->callback([args] {
    using namespace speaku2;
    auto options = apps::resolveSyncOptions(args->shared);
    options.progress = !args->quiet;
    pipeline::SyncRequest req;
    req.audioPath = args->audio;
    const bool recognise = args->script.script.empty() && args->script.scriptText.empty();
    if (!recognise) std::tie(req.scriptText, req.scriptName) = apps::resolveScript(args->script);
    // --language auto: from the script's words; without a script the recogniser hears English.
    const std::string chosen = recognise ? "" : apps::resolveAutoLanguage(options.g2p, req.scriptText);
    if (recognise && core::asciiLower(options.g2p.language) == "auto") options.g2p.language = "en";
    if (!chosen.empty() && !args->quiet) std::cerr << "speaku2: note: " << chosen << "\n";
    req.outDir = args->outDir;
    req.outputName = args->name;
    if (!args->corrections.empty()) req.correctionsPath = args->corrections;
    pipeline::checkOutputName(req.outputName);
    pipeline::checkOutputDir(req.outDir);  // before loading any model
    // The settings are checked before the (slow) recognition, and no transcript is written
    // for a run its settings refuse.
    pipeline::Session session(options);
    std::filesystem::path transcript;
    if (recognise) {
      // Only a language with a recogniser (language.tsv recogniser) is recognised: another
      // language's speech would come back as words of the model's, a silently wrong script.
      if (const auto& lang = core::language(options.g2p.language); lang.recogniser.empty()) {
        throw InvalidArgument("sync: without a script the speech is recognised in " + core::recognisedLanguageNames() +
                              " only, and --language is " + lang.code + " (" + lang.name +
                              "); give the script with --script or --script-text");
      }
      const std::string name = req.outputName.empty() ? req.audioPath.stem().string() : req.outputName;
      transcript = pipeline::transcriptPath(req.outDir, name);
      req.scriptText = pipeline::recogniseScript(req.audioPath, options.g2p.language);
      req.scriptName = transcript.filename().string() + " (recognised)";
      std::filesystem::create_directories(transcript.parent_path());
      core::writeFileAtomically(transcript, req.scriptText + "\n");
    }
    const auto result = session.run(req);
    if (!args->quiet) {
      if (!transcript.empty()) {
        std::cerr << "speaku2: note: no script given: aligned the recognised words, written to " << transcript.string()
                  << "; correct it and sync again with --script " << transcript.string() << "\n";
      }
      for (const auto& d : result.diagnostics) std::cerr << "speaku2: note: " << d << "\n";
      // The language is named when it is not the default (English runs print what they did).
      const std::string lang = result.chart.language.empty() ? "" : " of " + core::language(result.chart.language).name;
      std::cerr << "speaku2: " << result.chart.words.size() << " words" << lang << " aligned with '"
                << result.alignerUsed << "' (mean confidence "
                << speaku2::core::fixedDecimals(result.meanConfidence, 2) << ")\n";
    }
    if (!transcript.empty()) std::cout << transcript.string() << "\n";
    for (const auto& p : result.written) std::cout << p.string() << "\n";
  });
});
