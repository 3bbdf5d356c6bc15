// Speech recognition without a script (recogniser.hpp).
#include "speaku2/align/recogniser.hpp"

#include <algorithm>
#include <mutex>

#include "acoustic_run.hpp"
#include "pocketsphinx_decoder.hpp"
#include "ps_model.hpp"
#include "senone_scorer.hpp"
#include "speaku2/align/segmenter.hpp"
#include "speaku2/core/error.hpp"

namespace speaku2::align {
namespace {

RecogniserOptions withDefaults(RecogniserOptions o) {
  if (o.languageModel.empty()) o.languageModel = o.modelDir.string() + ".lm.bin";
  if (o.dictionary.empty()) {
    o.dictionary = o.modelDir.parent_path() / ("cmudict-" + o.modelDir.filename().string() + ".dict");
  }
  return o;
}

void requireFile(const std::filesystem::path& p, const char* what) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(p, ec)) {
    throw InputError(std::string("recognise: no ") + what + " at " + p.string() +
                     "; install the Debian package pocketsphinx-en-us (scripts/setup.sh), or give "
                     "the script with --script");
  }
}

/// Pieces of at most maxSec, cut in the middle of pauses between speech islands.
std::vector<std::pair<double, double>> pieces(const audio::Signal& signal, double maxSec) {
  const auto islands = findSpeechIslands(signal);
  std::vector<std::pair<double, double>> out;
  if (islands.empty()) return out;
  double start = 0.0;
  for (std::size_t i = 0; i + 1 < islands.size(); ++i) {
    if (islands[i + 1].endSec - start > maxSec) {
      const double cut = 0.5 * (islands[i].endSec + islands[i + 1].startSec);
      out.emplace_back(start, cut);
      start = cut;
    }
  }
  out.emplace_back(start, signal.durationSec());
  return out;
}

}  // namespace

struct SpeechRecogniser::Impl {
  explicit Impl(const RecogniserOptions& o) : decoder(o.modelDir, settings(o)) {
    if (o.scoreSenones && decoder.tracksActiveSenones()) {
      scorer = std::make_unique<detail::SenoneScorer>(o.modelDir, detail::PsModel(o.modelDir).senoneCodebooks(),
                                                      decoder.logBase(), detail::kSenoneTableTopN);
    }
  }
  /// A piece's words: from a senone table of its frames where there is a scorer (the decoder
  /// then never decodes audio, which would keep it from reading scores), else from the audio.
  std::vector<detail::PsSegment> recognise(const std::filesystem::path& lm, const std::vector<std::int16_t>& pcm) {
    if (!scorer) return decoder.recogniseWithModelFile(lm, pcm);
    auto f = decoder.features(pcm);
    if (f.frames <= 0) return {};  // no frame to recognise (the audio's search finds nothing either)
    const detail::SenoneTable table = scorer->score(detail::PsFeatures{f.frames, f.dims, std::move(f.value)}, {});
    const int topn = decoder.topn();
    return decoder.recogniseFramesWithModelFile(lm, table.frames,
                                                [&](int t, const std::uint16_t* ids, std::size_t n, std::int16_t* out) {
                                                  scorer->frameScores(table, t, ids, n, out, topn);
                                                });
  }
  static detail::PsSettings settings(const RecogniserOptions& o) {
    detail::PsSettings s;
    // PocketSphinx's own beams for n-gram search: the aligner's wide ones make a 10-second
    // piece take seconds.
    s.beam = 1e-48;
    s.wbeam = 7e-29;
    s.pbeam = 1e-48;
    s.dictionary = o.dictionary;
    s.languageWeight = o.languageWeight;
    return s;
  }
  std::mutex mutex;
  detail::PsDecoder decoder;
  std::unique_ptr<detail::SenoneScorer> scorer;  ///< RecogniserOptions::scoreSenones, where it works
};

SpeechRecogniser::SpeechRecogniser(RecogniserOptions options) : options_(withDefaults(std::move(options))) {
  requireFile(options_.modelDir / "mdef", "PocketSphinx acoustic model");
  requireFile(options_.languageModel, "PocketSphinx language model");
  requireFile(options_.dictionary, "PocketSphinx dictionary");
  impl_ = std::make_unique<Impl>(options_);
}

SpeechRecogniser::~SpeechRecogniser() = default;

bool SpeechRecogniser::available(const RecogniserOptions& options) {
  const RecogniserOptions o = withDefaults(options);
  std::error_code ec;
  return std::filesystem::is_regular_file(o.modelDir / "mdef", ec) &&
         std::filesystem::is_regular_file(o.languageModel, ec) && std::filesystem::is_regular_file(o.dictionary, ec);
}

std::vector<RecognisedSpeechWord> SpeechRecogniser::recognise(const audio::Signal& signal) const {
  if (signal.sampleRateHz != audio::kAnalysisRateHz) {
    throw InvalidArgument("recognise: signal at " + std::to_string(signal.sampleRateHz) + " Hz, the model needs " +
                          std::to_string(audio::kAnalysisRateHz) + " Hz (use loadAudio)");
  }
  std::lock_guard lock(impl_->mutex);
  std::vector<RecognisedSpeechWord> out;
  for (const auto& [from, to] : pieces(signal, options_.pieceMaxSec)) {
    const auto segs = impl_->recognise(options_.languageModel, detail::toPcm(signal, from, to));
    for (const auto& s : segs) {
      if (s.filler()) continue;
      std::string text = s.word.substr(0, s.word.find('('));  // "read(2)" is a variant of "read"
      if (text.empty()) continue;
      out.push_back({std::move(text), from + double(s.startFrame) * detail::kPsFrameSec,
                     from + double(s.endFrame + 1) * detail::kPsFrameSec});
    }
  }
  return out;
}

std::string transcriptOf(const std::vector<RecognisedSpeechWord>& words) {
  std::string out;
  for (const auto& w : words) out += (out.empty() ? "" : " ") + w.text;
  return out;
}

}  // namespace speaku2::align
