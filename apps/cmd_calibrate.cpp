// speaku2 calibrate --data DIR [--prefix P …] [--aligner A] -o FILE: measures the aligner's
// boundary offsets against a folder of labelled lines (core/calibration.hpp).
#include <filesystem>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "output_paths.hpp"
#include "sync_options.hpp"
#include "speaku2/core/calibration.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/text.hpp"
#include "speaku2/pipeline/eval.hpp"

namespace {
struct CalibrateArgs {
  std::string data;
  std::vector<std::string> prefixes;
  std::vector<std::string> exclude;
  std::string aligner = "auto";
  int threads = 1;
  std::string lexicon;
  std::string language = "en";
  std::string out;
  bool quiet = false;
};
}  // namespace

SPEAKU2_COMMAND(82, [](CLI::App& app) {
  auto args = std::make_shared<CalibrateArgs>();
  auto* sub = app.add_subcommand(
      "calibrate",
      "Measure how far the aligner's word boundaries sit from your own labels (NAME.wav + "
      "NAME.txt + NAME.words.tsv or NAME.TextGrid: hand-labelled or corrected lines, e.g. "
      "Audacity label tracks or Praat TextGrids) and write the offsets to FILE for "
      "--calibration (docs/calibration.md)");
  sub->add_option("--data", args->data, "Folder of labelled recordings")->required();
  sub->add_option("--prefix", args->prefixes, "Only files whose names start with this (repeatable)");
  sub->add_option("--exclude", args->exclude, "Leave out this file (name without .wav; repeatable)");
  sub->add_option("--aligner", args->aligner, speaku2::apps::alignerHelp())->capture_default_str();
  speaku2::apps::addThreadsOption(sub, args->threads);
  sub->add_option("--lexicon", args->lexicon, "User pronunciation lexicon file");
  sub->add_option("--language", args->language,
                  speaku2::apps::languageHelp(true) + " (judged on every script of the folder's sets together)")
      ->capture_default_str();
  sub->add_option("-o,--out", args->out, "Calibration file to write")->required();
  sub->add_flag("-q,--quiet", args->quiet, "No progress bar or summary on stderr");
  sub->callback([args] {
    using namespace speaku2;
    // Before any work: -o can be written, and it is not one of the files calibrate reads.
    apps::checkOutputFile("calibrate", "-o", args->out);
    if (pipeline::isLabelSetFile(args->out)) {
      std::error_code ec;
      const auto dir = std::filesystem::weakly_canonical(apps::folderOf(args->out), ec);
      const auto data = std::filesystem::weakly_canonical(args->data, ec);
      if (!ec && dir == data) {
        throw InputError("calibrate: -o " + args->out + " is one of the labelled recordings' files in " +
                         args->data + ": writing it would replace your input; give the calibration "
                         "a name such as calibration.tsv");
      }
    }
    pipeline::SyncOptions options;
    options.aligner = args->aligner;
    options.threads = args->threads;
    if (!args->lexicon.empty()) options.g2p.lexiconPath = args->lexicon;
    options.g2p.language = args->language;
    if (const std::string chosen =
            apps::resolveAutoLanguageOfFolder(options.g2p, args->data, args->prefixes, args->exclude, false);
        !chosen.empty() && !args->quiet) {
      std::cerr << "speaku2: note: " << chosen << "\n";
    }
    pipeline::Session session(options);
    pipeline::EvalOptions eo;
    eo.dataDir = args->data;
    eo.prefixes = args->prefixes;
    eo.exclude = args->exclude;
    eo.progress = !args->quiet;
    eo.command = "calibrate";
    if (const std::string note = pipeline::unlabelledNote(eo); !note.empty() && !args->quiet) {
      std::cerr << "speaku2: note: " << note << "\n";
    }
    const auto sets = pipeline::evaluate(session, eo);
    if (const std::string note = pipeline::mismatchedLabelsNote(sets, "calibrate"); !note.empty() && !args->quiet) {
      std::cerr << "speaku2: note: " << note << "\n";
    }
    const core::Calibration c = pipeline::measureCalibration(sets, session.alignerName());
    std::size_t files = 0;
    std::size_t failed = 0;
    for (const auto& s : sets) {
      for (const auto& f : s.files) {
        if (f.error.empty()) {
          ++files;
          continue;
        }
        ++failed;
        if (!args->quiet) std::cerr << "speaku2: note: " << f.name << " left out, it could not be aligned or its labels read: " << f.error << "\n";
      }
    }
    // The calibration of the others is written; a script learns of the failed files by the
    // exit code, as from batch and eval.
    if (failed > 0) apps::requestedExitCode() = apps::kExitPartialFailure;
    std::string from = "measured on " + std::to_string(files) + " labelled recordings of " + args->data;
    if (!args->prefixes.empty()) from += " (prefixes " + core::joined(args->prefixes, ", ") + ")";
    core::writeFileAtomically(args->out, core::formatCalibration(c, from));
    if (!args->quiet) {
      std::string check = "speaku2 eval --data " + args->data;
      for (const auto& p : args->prefixes) check += " --prefix " + p;
      check += " --aligner " + session.alignerName() + " --calibrate-folds 2";
      std::cerr << pipeline::formatCalibrationSummary(sets, c) << "wrote " << args->out
                << "; check it on lines it was not measured on: " << check << "\n";
    }
  });
});
