// PocketSphinx 5prealpha decoder wrapper (see pocketsphinx_decoder.hpp).
#include "pocketsphinx_decoder.hpp"

#include <pocketsphinx.h>
#include <sphinxbase/cmd_ln.h>
#include <sphinxbase/cmn.h>
#include <sphinxbase/fe.h>
#include <sphinxbase/feat.h>
#include <sphinxbase/logmath.h>

#include <cstdio>
#include <sstream>

#include "speaku2/core/error.hpp"

namespace speaku2::align::detail {

bool PsSegment::filler() const {
  return word.empty() || word.front() == '<' || word.front() == '[' || word.front() == '(';
}

void PsDecoder::Closer::operator()(ps_decoder_s* ps) const { ps_free(ps); }
void PsDecoder::Closer::operator()(cmd_ln_s* config) const { cmd_ln_free_r(config); }

namespace {
/// PocketSphinx keeps senone scores shifted right by 10 bits (SENSCR_SHIFT in acmod.h, a
/// private header); segment scores are in those units.
constexpr int kSenscrShift = 10;

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}
}  // namespace

PsDecoder::PsDecoder(const std::filesystem::path& modelDir, const PsSettings& settings)
    : modelDir_(modelDir) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(modelDir / "mdef", ec)) {
    throw InputError("acoustic: model folder " + modelDir.string() +
                     " has no PocketSphinx model (mdef missing); install the Debian package "
                     "pocketsphinx-en-us or use --aligner energy");
  }
  // The dictionary starts empty (/dev/null): only the words of the script being aligned are
  // added, so loading costs nothing and names outside CMUdict need no special case.
  // -remove_silence no: with silence removal on, every time after a pause shifts early by up
  // to ~180 ms (the decoder never sees the removed frames).
  const std::string hmm = modelDir.string();
  const std::vector<std::string> args = {
      "-hmm", hmm, "-dict", "/dev/null", "-remove_silence", "no", "-logfn", "/dev/null",
      "-frate", "100", "-beam", number(settings.beam), "-wbeam", number(settings.wbeam),
      "-pbeam", number(settings.pbeam), "-silprob", number(settings.silprob), "-topn", std::to_string(settings.topn),
      "-ds", std::to_string(settings.ds), "-fsgusefiller", settings.fillers ? "yes" : "no"};
  std::vector<char*> argv;
  static char program[] = "speaku2";
  argv.push_back(program);
  std::vector<std::string> storage(args);
  for (auto& a : storage) argv.push_back(a.data());
  config_.reset(cmd_ln_parse_r(nullptr, ps_args(), static_cast<int>(argv.size()), argv.data(), TRUE));
  if (!config_) throw Error("acoustic: PocketSphinx rejected its configuration (model " + hmm + ")");
  ps_.reset(ps_init(config_.get()));
  if (!ps_) {
    throw InputError("acoustic: PocketSphinx could not load the model in " + hmm +
                     "; reinstall pocketsphinx-en-us or use --aligner energy");
  }
}

PsDecoder::~PsDecoder() = default;

void PsDecoder::addWord(const std::string& name, const std::vector<std::string>& phones) {
  if (hasWord(name)) return;
  if (phones.empty()) throw InvalidArgument("acoustic: word '" + name + "' has no phones");
  std::string pron;
  for (const auto& ph : phones) pron += (pron.empty() ? "" : " ") + ph;
  if (ps_add_word(ps_.get(), name.c_str(), pron.c_str(), FALSE) < 0) {
    throw InvalidArgument("acoustic: the model in " + modelDir_.string() +
                          " cannot take the pronunciation '" + pron + "' (word '" + name +
                          "'): a phone is not in its phone set");
  }
  words_.insert(name);
}

std::vector<float> PsDecoder::cepstralMean(const std::vector<std::int16_t>& pcm) {
  fe_t* fe = ps_get_fe(ps_.get());
  const int n = fe_get_output_size(fe);
  std::vector<double> sum(std::size_t(n), 0.0);
  std::size_t frames = 0;
  constexpr int kBlock = 256;  // frames per fe_process_frames call
  std::vector<mfcc_t> buf(std::size_t(kBlock) * std::size_t(n));
  std::vector<mfcc_t*> rows(kBlock);
  for (int i = 0; i < kBlock; ++i) rows[std::size_t(i)] = buf.data() + std::size_t(i) * std::size_t(n);
  auto add = [&](const mfcc_t* row) {
    for (int k = 0; k < n; ++k) sum[std::size_t(k)] += double(row[k]);
    ++frames;
  };
  if (fe_start_utt(fe) < 0) throw Error("acoustic: the PocketSphinx front end would not start");
  const std::int16_t* p = pcm.data();
  std::size_t left = pcm.size();
  while (left > 0) {
    int32 got = kBlock;
    if (fe_process_frames(fe, &p, &left, rows.data(), &got, nullptr) < 0) {
      throw Error("acoustic: the PocketSphinx front end could not process the audio");
    }
    for (int i = 0; i < got; ++i) add(rows[std::size_t(i)]);
    if (got == 0) break;  // the rest is shorter than a frame (kept for fe_end_utt)
  }
  int32 tail = 0;
  fe_end_utt(fe, rows[0], &tail);
  if (tail > 0) add(rows[0]);
  std::vector<float> mean(std::size_t(n), 0.0f);
  if (frames > 0) {
    for (int k = 0; k < n; ++k) mean[std::size_t(k)] = float(sum[std::size_t(k)] / double(frames));
  }
  return mean;
}

std::vector<PsSegment> PsDecoder::decode(const std::string& jsgf,
                                         const std::vector<std::int16_t>& pcm,
                                         const std::vector<float>* cmnPrior) {
  if (ps_set_jsgf_string(ps_.get(), "align", jsgf.c_str()) < 0) {
    throw Error("acoustic: PocketSphinx rejected the alignment grammar:\n" + jsgf);
  }
  if (ps_set_search(ps_.get(), "align") < 0) throw Error("acoustic: cannot activate the grammar");
  // With a prior, this utterance uses live CMN started from the prior mean (the model's batch
  // CMN would take the mean of a short chunk alone); the decoder's own mode is restored after.
  feat_t* feat = ps_get_feat(ps_.get());
  const cmn_type_t cmnMode = feat->cmn;
  struct Restore {
    feat_t* f;
    cmn_type_t mode;
    ~Restore() { f->cmn = mode; }
  } restore{feat, cmnMode};
  if (cmnPrior != nullptr && cmnMode != CMN_NONE &&
      cmnPrior->size() == std::size_t(fe_get_output_size(ps_get_fe(ps_.get())))) {
    std::vector<mfcc_t> prior(cmnPrior->begin(), cmnPrior->end());
    feat->cmn = CMN_LIVE;
    cmn_live_set(feat->cmn_struct, prior.data());
  }
  if (ps_start_utt(ps_.get()) < 0) throw Error("acoustic: ps_start_utt failed");
  if (ps_process_raw(ps_.get(), pcm.data(), pcm.size(), FALSE, TRUE) < 0) {
    ps_end_utt(ps_.get());
    throw Error("acoustic: PocketSphinx could not process " + std::to_string(pcm.size()) +
                " samples");
  }
  if (ps_end_utt(ps_.get()) < 0) throw Error("acoustic: ps_end_utt failed");

  std::vector<PsSegment> segments;
  int32 score = 0;
  if (ps_get_hyp(ps_.get(), &score) == nullptr) return segments;
  logmath_t* lmath = ps_get_logmath(ps_.get());
  for (ps_seg_t* seg = ps_seg_iter(ps_.get()); seg != nullptr; seg = ps_seg_next(seg)) {
    PsSegment s;
    const char* w = ps_seg_word(seg);
    s.word = w ? w : "";
    ps_seg_frames(seg, &s.startFrame, &s.endFrame);
    int32 ascr = 0, lscr = 0, lback = 0;
    ps_seg_prob(seg, &ascr, &lscr, &lback);
    // Segment scores come scaled down by the decoder's SENSCR_SHIFT (acmod.h, not installed).
    s.acousticLn = logmath_log_to_ln(lmath, ascr) * double(1 << kSenscrShift);
    segments.push_back(std::move(s));
  }
  return segments;
}

}  // namespace speaku2::align::detail
