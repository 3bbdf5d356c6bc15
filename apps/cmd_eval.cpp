// speaku2 eval --data DIR [--prefix P …] [--aligner A] [--calibration F | --calibrate-folds N]
// [--per-file] [--motion [--strategy S] [--fps F] [--dominance D]]: the accuracy harness, and
// the motion quality of the keys made from each alignment.
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "number_options.hpp"
#include "sync_options.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/keyframe.hpp"
#include "speaku2/core/text.hpp"
#include "speaku2/pipeline/eval.hpp"

namespace {
struct EvalArgs {
  std::string data;
  std::vector<std::string> prefixes;
  std::string aligner = "auto";
  int threads = 1;
  std::string schema = "16";
  std::string out;
  std::string calibration;
  std::string language = "en";
  std::size_t calibrationFolds = 0;
  std::vector<std::string> exclude;
  bool perFile = false;
  bool boundaryKinds = false;
  bool flags = false;
  std::string flagEvidence;
  bool noScript = false;
  bool quiet = false;
  bool motion = false;
  // Keyframing for --motion: sync's defaults, so eval follows them when they change.
  std::string strategy = speaku2::pipeline::SyncOptions{}.strategy;
  double fps = 24.0;
  std::optional<double> dominance;  ///< default: the strategy's
  std::optional<double> leadMs;     ///< default: the strategy's
};
}  // namespace

SPEAKU2_COMMAND(80, [](CLI::App& app) {
  auto args = std::make_shared<EvalArgs>();
  auto* sub = app.add_subcommand(
      "eval", "Score aligned word boundaries against labels (NAME.wav + NAME.txt + NAME.words.tsv "
              "[+ NAME.phones.tsv], or a Praat/MFA NAME.TextGrid); prints a Markdown table "
              "(docs/accuracy.md); exit code 4 when some files could not be aligned (in the table's failed column)");
  sub->add_option("--data", args->data, "Folder of labelled recordings")->required();
  sub->add_option("--prefix", args->prefixes, "File name prefix of a set (repeat for several sets)");
  sub->add_option("--aligner", args->aligner, speaku2::apps::alignerHelp())->capture_default_str();
  speaku2::apps::addThreadsOption(sub, args->threads);
  sub->add_option("--language", args->language,
                  speaku2::apps::languageHelp(true) + " (judged on every script of the folder's sets together)")
      ->capture_default_str();
  sub->add_option("--calibration", args->calibration, speaku2::apps::calibrationHelp());
  sub->add_option("--calibrate-folds", args->calibrationFolds,
                  "Also score each set calibrated to its own labels, out of sample: N-fold "
                  "(N >= 2), each file with offsets measured on the set's other folds")
      ->check(CLI::Range(std::size_t(2), std::size_t(1000)));
  sub->add_option("--exclude", args->exclude,
                  "Leave out this file (name without .wav; repeat for several), e.g. a "
                  "recording whose reference labels are wrong (bench/reference_errors.tsv)");
  sub->add_option("--schema", args->schema, "Viseme schema for frame agreement")->capture_default_str();
  sub->add_option("--out", args->out, "Also write the table to this file");
  sub->add_flag("--per-file", args->perFile, "One row per file as well");
  sub->add_flag("--boundary-kinds", args->boundaryKinds,
                "Also print the errors by boundary kind in the labels: first word's start, last "
                "word's end, next to an inner pause, connected speech (count, share, MAE, signed "
                "median, within 50 ms; docs/accuracy.md)");
  sub->add_flag("--no-script", args->noScript,
                "Align each file to its recognised speech instead of NAME.txt, as sync without "
                "--script does (the words the recognition gets wrong count as missed; the viseme "
                "agreement compares the mouth)");
  sub->add_flag("--flags", args->flags,
                "Also print how well the flagged words predict errors: words more than 50 ms off "
                "at the start or end, flagged words, precision and recall (docs/accuracy.md, Flags)");
  sub->add_option("--flag-evidence", args->flagEvidence,
                  "Also write each matched word's flag evidence and whether it is off to this TSV file "
                  "(what bench/fit_flags.py fits the flag's weights on; docs/accuracy.md, Flags)");
  sub->add_flag("-q,--quiet", args->quiet, "No progress bar on stderr");
  auto* motion = sub->add_flag("--motion", args->motion,
                               "Also keyframe each aligned file as sync does and print a second table of "
                               "motion figures against its phone labels (docs/motion-qc.md)");
  sub->add_option("--strategy", args->strategy,
                  "With --motion: keyframe strategy; default: sync's")
      ->check(CLI::IsMember(speaku2::core::keyframeStrategyNames()))
      ->capture_default_str()
      ->needs(motion);
  sub->add_option("--fps", args->fps, "With --motion: animation frames per second")
      ->check(speaku2::apps::numberBetween(speaku2::core::kMinFps, speaku2::core::kMaxFps))
      ->capture_default_str()
      ->needs(motion);
  sub->add_option("--dominance", args->dominance,
                  "With --motion: peak weight in [0, 1] of a word's visemes; default: the strategy's "
                  "(1.0 natural, 0.6 classic)")
      ->check(speaku2::apps::numberBetween(0.0, 1.0))
      ->needs(motion);
  sub->add_option("--lead-ms", args->leadMs,
                  "With --motion: natural's shapes ahead of the sound by this many ms; default: "
                  "the strategy's (docs/keyframes.md, Lead)")
      ->check(speaku2::apps::numberBetween(0.0, speaku2::core::kMaxLeadMs))
      ->needs(motion);
  sub->callback([args] {
    using namespace speaku2;
    pipeline::SyncOptions options;
    options.aligner = args->aligner;
    options.threads = args->threads;
    if (!args->calibration.empty()) options.calibrationPath = args->calibration;
    options.g2p.language = args->language;
    if (const std::string chosen = apps::resolveAutoLanguageOfFolder(options.g2p, args->data, args->prefixes,
                                                                     args->exclude, args->noScript);
        !chosen.empty() && !args->quiet) {
      std::cerr << "speaku2: note: " << chosen << "\n";
    }
    if (args->motion) {  // the keys are made as sync makes them, with the schema scored
      options.strategy = args->strategy;
      options.fps = args->fps;
      if (args->dominance) options.dominance = *args->dominance;
      options.leadMs = args->leadMs;
      options.schema = args->schema;
    }
    pipeline::Session session(options);
    pipeline::EvalOptions eo;
    eo.dataDir = args->data;
    eo.prefixes = args->prefixes;
    eo.schema = args->schema;
    eo.progress = !args->quiet;
    eo.exclude = args->exclude;
    eo.calibrationFolds = args->calibrationFolds;
    eo.motion = args->motion;
    eo.recognise = args->noScript;
    if (const std::string note = pipeline::unlabelledNote(eo); !note.empty() && !args->quiet) {
      std::cerr << "speaku2: note: " << note << "\n";
    }
    const auto sets = pipeline::evaluate(session, eo);
    if (const std::string note = pipeline::mismatchedLabelsNote(sets, "eval"); !note.empty() && !args->quiet) {
      std::cerr << "speaku2: note: " << note << "\n";
    }
    // A calibrated run says so in the aligner column: its rows are not the aligner's own.
    const std::string aligner =
        session.alignerName() + (args->calibration.empty() ? "" : " + " + args->calibration);
    std::string table = pipeline::formatScores(sets, aligner, args->perFile);
    if (args->flags) table += "\nFlags against errors:\n\n" + pipeline::formatFlagScores(sets, aligner);
    if (args->boundaryKinds) table += "\nBy boundary kind (signed = aligned - label):\n\n" + pipeline::formatBoundaryKinds(sets, aligner);
    if (args->motion) {
      table += "\nMotion: " + options.strategy + " keys at dominance " + core::fixedDecimals(options.dominance.value_or(core::keyframeStrategyInfo(options.strategy).defaultDominance), 2) +
               ", " + core::fixedDecimals(options.fps, options.fps == std::round(options.fps) ? 0 : 3) + " fps, schema " + session.schema().name +
               " (docs/motion-qc.md)\n\n" + pipeline::formatMotionScores(sets, args->perFile);
    }
    std::cout << table;
    if (!args->out.empty()) core::writeFileAtomically(args->out, table);
    if (!args->flagEvidence.empty()) core::writeFileAtomically(args->flagEvidence, pipeline::formatFlagEvidence(sets));
    // Files that could not be aligned are in the table's failed column; a script running eval
    // learns of them by the exit code, as from batch.
    std::size_t failed = 0;
    for (const auto& set : sets) {
      for (const auto& f : set.files) {
        if (f.error.empty()) continue;
        if (!args->quiet) std::cerr << "speaku2: note: " << f.name << " could not be aligned: " << f.error << "\n";
        ++failed;
      }
    }
    if (failed > 0) apps::requestedExitCode() = apps::kExitPartialFailure;
  });
});
