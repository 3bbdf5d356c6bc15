// pipeline::Session: phonemizer, aligner and keyframe strategy loaded once, run per recording.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <random>

#include "outputs.hpp"
#include "speaku2/align/factory.hpp"
#include "speaku2/audio/signal.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/keyframe.hpp"
#include "speaku2/core/script.hpp"
#include "speaku2/core/viseme_schema.hpp"
#include "speaku2/pipeline/sync.hpp"

namespace speaku2::pipeline {
namespace {

/// Progress on stderr: a bar when stderr is a terminal, nothing otherwise.
class Progress {
 public:
  Progress(bool enabled, std::string label) : on_(enabled && isatty(2) != 0), label_(std::move(label)) {}
  void step(double fraction, const std::string& what) const {
    if (!on_) return;
    constexpr int kWidth = 30;
    const int filled = int(fraction * kWidth + 0.5);
    std::cerr << "\r" << label_ << " [" << std::string(std::size_t(filled), '#')
              << std::string(std::size_t(kWidth - filled), ' ') << "] " << what << "        ";
    if (fraction >= 1.0) std::cerr << "\n";
    std::cerr.flush();
  }

 private:
  bool on_;
  std::string label_;
};

}  // namespace

void checkOutputDir(const std::filesystem::path& outDir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(outDir, ec)) {
    throw InputError("sync: output folder " + outDir.string() +
                     " does not exist; create it (mkdir -p) or choose another with -o");
  }
  if (!fs::is_directory(outDir, ec)) {
    throw InputError("sync: output path " + outDir.string() + " is not a folder; give a folder with -o");
  }
  std::random_device rd;
  const fs::path probe = outDir / (".speaku2-probe-" + std::to_string(rd()));
  {
    std::ofstream out(probe);
    if (!out) {
      throw InputError("sync: cannot write in output folder " + outDir.string() +
                       "; check its permissions or choose another with -o");
    }
  }
  fs::remove(probe, ec);
}

struct Session::Impl {
  SyncOptions options;
  core::Phonemizer phonemizer;
  std::unique_ptr<align::Aligner> aligner;
  std::unique_ptr<core::KeyframeStrategy> strategy;
  core::VisemeSchema schema;
  core::TargetMap targets;

  explicit Impl(SyncOptions o) : options(std::move(o)), phonemizer(options.g2p) {
    if (!(options.fps > 0.0)) {
      throw InvalidArgument("sync: --fps must be positive, got " + std::to_string(options.fps));
    }
    if (!(options.dominance >= 0.0 && options.dominance <= 1.0)) {
      throw InvalidArgument("sync: --dominance must be in [0, 1], got " + std::to_string(options.dominance));
    }
    aligner = align::makeAligner(options.aligner);
    strategy = core::makeKeyframeStrategy(options.strategy);
    schema = core::loadSchema(options.schema);
    targets = options.mapPath ? core::loadTargetMap(*options.mapPath, schema) : core::defaultTargetMap(schema);
  }
};

Session::Session(SyncOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {}
Session::~Session() = default;
const SyncOptions& Session::options() const { return impl_->options; }
std::string Session::alignerName() const { return impl_->aligner->name(); }

AlignOutcome Session::align(const std::filesystem::path& audioPath, const std::string& scriptText,
                            const std::string& scriptName) const {
  Progress progress(impl_->options.progress, audioPath.filename().string());
  progress.step(0.0, "reading audio");
  const audio::Signal signal = audio::loadAudio(audioPath);
  progress.step(0.2, "reading script");
  const auto words = core::tokenizeScript(scriptText, scriptName);
  if (words.empty()) {
    throw InputError("sync: " + scriptName + ": the script has no words; type the dialogue's words");
  }
  AlignOutcome out;
  out.audioSec = signal.durationSec();
  align::AlignInput input;
  input.signal = &signal;
  input.words = words;
  input.sourceName = audioPath.string();
  for (const auto& w : words) {
    input.pronunciations.push_back(impl_->phonemizer.pronounce(w.text));
    if (input.pronunciations.back().source == core::PronunciationSource::Rules) {
      out.diagnostics.push_back("word '" + w.text + "' (" + scriptName + " line " +
                                std::to_string(w.line) + "): letter rules (not in dictionary)");
    }
  }
  progress.step(0.3, "aligning");
  out.chart = impl_->aligner->align(input);
  out.pronunciations = std::move(input.pronunciations);
  out.alignerUsed = impl_->aligner->name();
  progress.step(0.8, "aligned");
  return out;
}

SyncResult Session::run(const SyncRequest& request) const {
  checkOutputDir(request.outDir);
  if (request.correctionsPath) {
    throw InvalidArgument("sync: --corrections is not supported yet by this build");
  }
  AlignOutcome aligned = align(request.audioPath, request.scriptText, request.scriptName);
  core::KeyframeOptions kopts;
  kopts.fps = impl_->options.fps;
  kopts.dominance = impl_->options.dominance;
  kopts.blendshapeNode = impl_->options.blendshapeNode;
  const core::Animation animation =
      impl_->strategy->animate(aligned.chart, aligned.pronunciations, impl_->schema, impl_->targets, kopts);

  SyncResult result;
  result.chart = aligned.chart;
  result.alignerUsed = aligned.alignerUsed;
  result.audioSec = aligned.audioSec;
  result.diagnostics = aligned.diagnostics;
  double conf = 0.0;
  for (const auto& w : result.chart.words) {
    conf += w.confidence;
    if (w.flagged) ++result.flaggedWords;
  }
  result.meanConfidence = result.chart.words.empty() ? 0.0 : conf / double(result.chart.words.size());
  const std::string name = request.outputName.empty() ? request.audioPath.stem().string() : request.outputName;
  detail::OutputSet outs;
  outs.chart = &result.chart;
  outs.animation = &animation;
  outs.schema = &impl_->schema;
  outs.targets = &impl_->targets;
  outs.pronunciations = &aligned.pronunciations;
  outs.audioPath = request.audioPath;
  outs.audioSec = aligned.audioSec;
  outs.fps = impl_->options.fps;
  result.written = detail::writeOutputs(outs, impl_->options.formats, request.outDir, name);
  Progress(impl_->options.progress, request.audioPath.filename().string()).step(1.0, "written");
  return result;
}

}  // namespace speaku2::pipeline
