// PocketSphinx 5prealpha decoder wrapper (see pocketsphinx_decoder.hpp).
#include "pocketsphinx_decoder.hpp"

#include <pocketsphinx.h>
#include <sphinxbase/cmd_ln.h>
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

std::vector<PsSegment> PsDecoder::decode(const std::string& jsgf,
                                         const std::vector<std::int16_t>& pcm) {
  if (ps_set_jsgf_string(ps_.get(), "align", jsgf.c_str()) < 0) {
    throw Error("acoustic: PocketSphinx rejected the alignment grammar:\n" + jsgf);
  }
  if (ps_set_search(ps_.get(), "align") < 0) throw Error("acoustic: cannot activate the grammar");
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
