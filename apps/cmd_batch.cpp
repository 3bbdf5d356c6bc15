// speaku2 batch INPUT -o OUTDIR: many recordings in parallel, resumable, shardable.
// speaku2 batch-merge SUMMARY... -o DIR: one summary from the shards' summaries.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <thread>

#include "commands.hpp"
#include "number_options.hpp"
#include "sync_options.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/text.hpp"
#include "speaku2/pipeline/batch.hpp"

namespace {

struct BatchArgs {
  std::string input;
  std::string outDir;
  int jobs = 1;
  bool resume = false;
  std::string shard = "1/1";
  std::string progress = "auto";
  bool quiet = false;
  speaku2::apps::SyncOptionArgs shared;
};

struct MergeArgs {
  std::vector<std::string> summaries;
  std::string outDir;
};

std::string hours(double sec) { return speaku2::core::fixedDecimals(sec / 3600.0, 3) + " h"; }

}  // namespace

SPEAKU2_COMMAND(60, [](CLI::App& app) {
  auto args = std::make_shared<BatchArgs>();
  auto* sub = app.add_subcommand(
      "batch", "Sync many recordings: INPUT is a folder (NAME.wav + NAME.txt, recursively) or a "
               "manifest TSV (audio<TAB>script[<TAB>name][<TAB>key=value...]). Writes each "
               "recording's outputs into OUTDIR plus OUTDIR/batch-summary.tsv and .json. Exit code "
               "4 when some recordings failed (the others are written)");
  sub->add_option("input", args->input, "Folder of recordings with scripts, or a manifest TSV")->required();
  sub->add_option("-o,--out", args->outDir, "Output folder (created if missing)")->required();
  sub->add_option("-j,--jobs", args->jobs, "Worker threads, each loading its own models")
      ->capture_default_str()->check(speaku2::apps::positiveWholeNumber());
  sub->add_flag("--resume", args->resume,
                "Skip recordings whose audio, script and settings hash matches a finished record "
                "in OUTDIR/.speaku2-batch/");
  sub->add_option("--shard", args->shard,
                  "Process only shard K of N (1 <= K <= N), chosen by a stable hash of each "
                  "output name; the summary becomes batch-summary.K-of-N.*")
      ->capture_default_str();
  sub->add_option("--progress", args->progress,
                  "bar (a line on stderr), json (JSON lines on stderr), none; auto = bar on a "
                  "terminal, else json")
      ->capture_default_str()->check(CLI::IsMember({"auto", "bar", "json", "none"}));
  // As in sync, align and eval; the line of totals on stdout stays.
  sub->add_flag("-q,--quiet", args->quiet, "No progress on stderr (--progress none)")
      ->excludes(sub->get_option("--progress"));
  speaku2::apps::addSyncOptions(sub, args->shared, "each recording", true);
  sub->callback([args] {
    using namespace speaku2;
    pipeline::BatchOptions opts;
    opts.sync = apps::resolveSyncOptions(args->shared);
    opts.jobs = args->jobs;
    opts.resume = args->resume;
    opts.shard = pipeline::parseShard(args->shard);
    opts.progress = pipeline::parseProgressMode(args->quiet ? "none" : args->progress);
    if (opts.progress == pipeline::ProgressMode::Auto) {
      opts.progress = isatty(2) ? pipeline::ProgressMode::Bar : pipeline::ProgressMode::Json;
    }
    opts.outDir = args->outDir;
    if (const std::string note =
            pipeline::oversubscriptionNote(opts.jobs, opts.sync.threads, std::thread::hardware_concurrency());
        !note.empty() && !args->quiet) {
      std::cerr << note << "\n";
    }
    const auto t0 = std::chrono::steady_clock::now();
    const auto inputs = pipeline::collectInputs(args->input, opts.outDir);
    const auto summary = pipeline::runBatch(inputs, opts, &std::cerr);
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    int resumed = 0;
    for (const auto& r : summary.records) resumed += r.resumed ? 1 : 0;
    std::cout << "batch: " << summary.ok() << " ok (" << resumed << " resumed), " << summary.failed()
              << " failed, " << hours(summary.audioSec()) << " of audio in " << speaku2::core::fixedDecimals(sec, 2) << " s; summary: "
              << (opts.outDir / (pipeline::summaryStem(opts.shard) + ".tsv")).string() << "\n";
    if (summary.failed() > 0) apps::requestedExitCode() = apps::kExitPartialFailure;
  });
});

SPEAKU2_COMMAND(61, [](CLI::App& app) {
  auto args = std::make_shared<MergeArgs>();
  auto* sub = app.add_subcommand(
      "batch-merge", "Merge batch summaries of shards (batch-summary.K-of-N.tsv or .json) into "
                     "DIR/batch-summary.tsv and .json; exit code 4 if any recording failed");
  sub->add_option("summaries", args->summaries,
                  "Summary files (.tsv or .json); those named NAME.K-of-N.* must cover shards 1 to "
                  "N once each")
      ->required();
  sub->add_option("-o,--out", args->outDir, "Folder for the merged summary (created if missing)")->required();
  sub->callback([args] {
    using namespace speaku2;
    pipeline::checkShardCoverage({args->summaries.begin(), args->summaries.end()});
    std::vector<pipeline::BatchSummary> parts;
    for (const auto& s : args->summaries) parts.push_back(pipeline::parseSummary(core::readTextFile(s), s));
    const auto merged = pipeline::mergeSummaries(parts);
    const std::filesystem::path dir(args->outDir);
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) {  // created as batch creates its OUTDIR
      std::filesystem::create_directories(dir, ec);
      if (ec) throw InputError("batch-merge: cannot create output folder " + dir.string() + ": " + ec.message());
    }
    core::writeFilesAtomically({{dir / "batch-summary.tsv", pipeline::formatSummaryTsv(merged)},
                                {dir / "batch-summary.json", pipeline::formatSummaryJson(merged)}});
    std::cout << "batch-merge: " << parts.size() << " summaries, " << merged.records.size()
              << " recordings: " << merged.ok() << " ok, " << merged.failed() << " failed, "
              << hours(merged.audioSec()) << " of audio\n";
    if (merged.failed() > 0) apps::requestedExitCode() = apps::kExitPartialFailure;
  });
});
