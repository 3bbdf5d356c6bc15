// speaku2 edit AUDIO --script TEXT [-o OUTDIR] | speaku2 edit OUTDIR: the browser editor
// (docs/editor.md). Parses arguments, opens the takes and serves them until Ctrl-C.
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "number_options.hpp"
#include "script_arg.hpp"
#include "sync_options.hpp"
#include "speaku2/core/text.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/editor/server.hpp"

namespace {

struct EditArgs {
  std::string input;
  speaku2::apps::ScriptArg script;
  std::string outDir;
  std::string name;
  int port = speaku2::editor::kDefaultPort;
  speaku2::apps::SyncOptionArgs shared;
};

}  // namespace

SPEAKU2_COMMAND(25, [](CLI::App& app) {
  auto args = std::make_shared<EditArgs>();
  auto* sub = app.add_subcommand(
      "edit", "Review and correct in the browser: waveform, word and phone tiers, the 3D head in sync "
              "with the sound; Save re-aligns around your corrections and writes the --format files "
              "(docs/editor.md). AUDIO --script TEXT aligns a take (or loads it when OUTDIR holds "
              "it); OUTDIR opens a finished sync or batch folder as a review queue");
  sub->add_option("input", args->input,
                  "A recording (with --script), or the output folder of a sync or batch run")
      ->required();
  sub->add_option("--script", args->script.script,
                  "Script of the recording: a text file, or the words themselves");
  sub->add_option("--script-text", args->script.scriptText, "Script words given inline")
      ->excludes(sub->get_option("--script"));
  sub->add_option("-o,--out", args->outDir,
                  "Output folder of the take (default: out); it holds the outputs, the corrections "
                  "file NAME.edit.json and the recovery file");
  sub->add_option("--name", args->name, "NAME of the output files (default: the audio file's stem)");
  sub->add_option("--port", args->port,
                  "Port on 127.0.0.1 to serve the editor on (0: any free one)")
      ->capture_default_str()
      ->check(speaku2::apps::numberBetween(0, 65535));
  speaku2::apps::addSyncOptions(sub, args->shared, "the recording", true);
  sub->callback([args] {
    using namespace speaku2;
    namespace fs = std::filesystem;
    editor::requireServerModule();  // before any take is aligned: a missing module says so at once
    auto options = apps::resolveSyncOptions(args->shared);
    options.review = true;  // the review report is what the queue and the flags come from
    std::vector<editor::TakeSource> sources;
    std::error_code ec;
    const bool folder = fs::is_directory(args->input, ec);
    if (folder) {
      if (!args->script.script.empty() || !args->script.scriptText.empty() || !args->outDir.empty()) {
        throw InvalidArgument("edit: " + args->input +
                              " is a folder: it is opened as a review queue, and --script and -o are for a "
                              "recording (speaku2 edit AUDIO --script TEXT -o OUTDIR)");
      }
      sources = editor::findTakes(args->input);
    } else {
      editor::TakeSource s;
      s.audioPath = args->input;
      std::tie(s.scriptText, s.scriptName) = apps::resolveScript(args->script);
      s.outDir = args->outDir.empty() ? "out" : args->outDir;
      s.name = args->name.empty() ? s.audioPath.stem().string() : args->name;
      pipeline::checkOutputName(s.name);
      pipeline::checkOutputDir(s.outDir, "edit");
      if (!fs::is_regular_file(s.audioPath, ec)) {
        throw InputError("edit: " + args->input + " is neither a recording nor a folder; give a WAV, FLAC or "
                         "OGG with --script, or the -o folder of a sync or batch run");
      }
      sources.push_back(std::move(s));
    }
    if (core::asciiLower(options.g2p.language) == "auto") {  // judged on every take's script together
      std::string text;
      for (const auto& s : sources) text += s.scriptText + "\n";
      std::cerr << "speaku2: note: " << apps::resolveAutoLanguage(options.g2p, text) << "\n";
    }
    pipeline::Session session = [&] {
      try {
        return pipeline::Session(options);
      } catch (const pipeline::SettingRefused& e) {  // "edit: --calibration c.tsv ..."
        e.rethrowIn(pipeline::SettingWords{"edit", {}});
      }
    }();
    std::vector<std::unique_ptr<editor::Take>> takes;
    for (auto& s : sources) takes.push_back(std::make_unique<editor::Take>(session, std::move(s)));
    editor::Server server(takes, args->port);
    server.bind();  // a busy port fails before any alignment
    if (!folder) {
      std::cerr << "speaku2: opening " << takes[0]->source().audioPath.string() << "\n";
      takes[0]->open();
    }
    std::cout << "speaku2: editor at " << server.url() << "  (open it in a browser; Ctrl-C stops)" << std::endl;
    server.run();
  });
});
