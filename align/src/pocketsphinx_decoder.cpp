// PocketSphinx 5prealpha decoder wrapper (see pocketsphinx_decoder.hpp).
#include "pocketsphinx_decoder.hpp"

#include <pocketsphinx.h>
#include <sphinxbase/cmd_ln.h>
#include <sphinxbase/cmn.h>
#include <sphinxbase/err.h>
#include <sphinxbase/fe.h>
#include <sphinxbase/fsg_model.h>
#include <sphinxbase/jsgf.h>
#include <sphinxbase/feat.h>
#include <sphinxbase/logmath.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <mutex>
#include <sstream>

#include "speaku2/core/error.hpp"
#include "speaku2/core/scratch.hpp"
#include "speaku2/core/text.hpp"

// PocketSphinx's acoustic model object (acmod.h, not installed) and the one call of it used
// here: acmod_set_grow, exported by libpocketsphinx.
extern "C" {
struct acmod_s;
typedef struct acmod_s acmod_t;
int acmod_set_grow(acmod_t* acmod, int grow_feat);
}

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

/// A private scratch folder for senone logs in the temp folder (TMPDIR). A log is read back
/// and deleted right after its decode: 3 bytes per scored senone and frame, about 12 KB per
/// second of read speech (some 40 senones a frame are active).
std::filesystem::path makeScoreDir(const char* prefix = "speaku2-senones-") {
  // Under the process's own scratch folder, so a killed run's leftovers are one folder that
  // the next run removes (core/scratch.hpp).
  std::string pattern = (core::processScratchFolder() / (std::string(prefix) + "XXXXXX")).string();
  if (mkdtemp(pattern.data()) == nullptr) {
    throw Error("acoustic: cannot create a scratch folder " + pattern + ": " + std::strerror(errno) +
                "; set TMPDIR to a writable folder");
  }
  return pattern;
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

/// PocketSphinx logs to one process-wide FILE. Given `-logfn`, every ps_init reopens it and
/// closes the one before, which another thread's decoder may be writing to at that moment (a
/// use-after-free AddressSanitizer found when `--threads` workers load their decoders at the
/// same time). So the log is turned off once for the process (sphinxbase's err.h: "call
/// err_set_logfp(NULL)"), before the first decoder, and no decoder names a log file.
void silencePocketSphinxLog() {
  static std::once_flag once;
  std::call_once(once, [] { err_set_logfp(nullptr); });
}
}  // namespace

PsDecoder::PsDecoder(const std::filesystem::path& modelDir, const PsSettings& settings)
    : modelDir_(modelDir), silprob_(settings.silprob), topn_(settings.topn) {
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
  std::vector<std::string> args = {
      "-hmm", hmm, "-dict", settings.dictionary.empty() ? "/dev/null" : settings.dictionary.string(),
      "-remove_silence", "no",
      "-frate", "100", "-beam", number(settings.beam), "-wbeam", number(settings.wbeam),
      "-pbeam", number(settings.pbeam), "-silprob", number(settings.silprob), "-topn", std::to_string(settings.topn),
      "-ds", std::to_string(settings.ds), "-fsgusefiller", settings.fillers ? "yes" : "no"};
  if (settings.allSenones) args.insert(args.end(), {"-compallsen", "yes"});
  if (settings.languageWeight > 0.0) {
    // One weight for the n-gram search's three passes, each scaled as PocketSphinx's own
    // defaults are (-lw 6.5, -fwdflatlw 8.5, -bestpathlw 9.5): -lw alone would leave the
    // later passes, which choose the words, at the defaults (docs/accuracy.md, Without a script).
    const double w = settings.languageWeight;
    args.insert(args.end(), {"-lw", number(w), "-fwdflatlw", number(w * kPsFlatWeightRatio), "-bestpathlw",
                             number(w * kPsBestPathWeightRatio)});
  }
  if (settings.keepScores) {
    scoreDir_ = makeScoreDir();
    scoreDirOnInterrupt_ = std::make_unique<core::ScratchFolder>(scoreDir_);
    args.insert(args.end(), {"-senlogdir", scoreDir_.string()});
  }
  // All fillers (PsSettings::allFillers): the model's filler dictionary and an entry after it
  // that takes the place PocketSphinx leaves out, in a scratch file read once, by ps_init.
  struct RemoveAfterInit {
    std::filesystem::path dir;
    std::unique_ptr<core::ScratchFolder> onInterrupt;
    ~RemoveAfterInit() {
      std::error_code e;
      if (!dir.empty()) std::filesystem::remove_all(dir, e);
    }
  } fillerDir;
  if (settings.fillers && settings.allFillers) {
    std::ifstream in(modelDir / "noisedict");
    std::stringstream dict;
    dict << in.rdbuf();
    if (!in || dict.str().empty()) {
      throw InputError("acoustic: model folder " + modelDir.string() +
                       " has no filler dictionary (noisedict); reinstall pocketsphinx-en-us "
                       "or use --aligner energy");
    }
    fillerDir.dir = makeScoreDir("speaku2-fillers-");
    fillerDir.onInterrupt = std::make_unique<core::ScratchFolder>(fillerDir.dir);
    const auto file = fillerDir.dir / "noisedict";
    std::ofstream out(file);
    out << dict.str() << (dict.str().back() == '\n' ? "" : "\n") << "[SPEAKU2-UNUSED] SIL\n";
    out.close();
    if (!out) throw Error("acoustic: cannot write " + file.string() + "; set TMPDIR to a writable folder");
    args.insert(args.end(), {"-fdict", file.string()});
  }
  silencePocketSphinxLog();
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

PsDecoder::~PsDecoder() {
  ps_.reset();
  if (!scoreDir_.empty()) {
    std::error_code ec;
    std::filesystem::remove_all(scoreDir_, ec);  // nothing to report from a destructor
  }
}

void PsDecoder::addWord(const std::string& name, const std::vector<std::string>& phones) {
  if (hasWord(name)) return;
  if (phones.empty()) throw InvalidArgument("acoustic: word '" + name + "' has no phones");
  const std::string pron = core::joined(phones, " ");
  if (ps_add_word(ps_.get(), name.c_str(), pron.c_str(), FALSE) < 0) {
    throw InvalidArgument("acoustic: the model in " + modelDir_.string() +
                          " cannot take the pronunciation '" + pron + "' (word '" + name +
                          "'): a phone is not in its phone set");
  }
  words_.insert(name);
}

namespace {

/// Runs `pcm` through the front end as one utterance and hands each cepstral frame to `f`.
template <class F>
void forEachFrame(fe_t* fe, const std::vector<std::int16_t>& pcm, F&& f) {
  const int n = fe_get_output_size(fe);
  constexpr int kBlock = 256;  // frames per fe_process_frames call
  std::vector<mfcc_t> buf(std::size_t(kBlock) * std::size_t(n));
  std::vector<mfcc_t*> rows(kBlock);
  for (int i = 0; i < kBlock; ++i) rows[std::size_t(i)] = buf.data() + std::size_t(i) * std::size_t(n);
  if (fe_start_utt(fe) < 0) throw Error("acoustic: the PocketSphinx front end would not start");
  const std::int16_t* p = pcm.data();
  std::size_t left = pcm.size();
  while (left > 0) {
    int32 got = kBlock;
    if (fe_process_frames(fe, &p, &left, rows.data(), &got, nullptr) < 0) {
      throw Error("acoustic: the PocketSphinx front end could not process the audio");
    }
    for (int i = 0; i < got; ++i) f(rows[std::size_t(i)]);
    if (got == 0) break;  // the rest is shorter than a frame (kept for fe_end_utt)
  }
  int32 tail = 0;
  fe_end_utt(fe, rows[0], &tail);
  if (tail > 0) f(rows[0]);
}

}  // namespace

std::vector<float> PsDecoder::cepstralMean(const std::vector<std::int16_t>& pcm) {
  fe_t* fe = ps_get_fe(ps_.get());
  // A stream of its own, as every decode (run()): fe_start_utt keeps the spectral noise
  // estimate of whatever the front end processed last, so without this the mean, and the
  // short chunk decoded with it, depended on the decode before (a second align() of the same
  // take on one aligner moved phone times by about 0.01 ms).
  fe_start_stream(fe);
  const int n = fe_get_output_size(fe);
  std::vector<double> sum(std::size_t(n), 0.0);
  std::size_t frames = 0;
  forEachFrame(fe, pcm, [&](const mfcc_t* row) {
    for (int k = 0; k < n; ++k) sum[std::size_t(k)] += double(row[k]);
    ++frames;
  });
  std::vector<float> mean(std::size_t(n), 0.0f);
  if (frames > 0) {
    for (int k = 0; k < n; ++k) mean[std::size_t(k)] = float(sum[std::size_t(k)] / double(frames));
  }
  return mean;
}

void PsDecoder::setFillerProb(double p) {
  cmd_ln_set_float_r(config_.get(), "-fillprob", p);
}

void PsDecoder::setGrammar(const std::string& jsgf) {
  // What ps_set_jsgf_string does (public rule, the decoder's -lw), but freeing the parsed
  // grammar: Debian's 0.8+5prealpha frees only the FSG it builds, so every grammar set that
  // way stayed allocated until exit (LeakSanitizer, docs/reliability.md).
  const auto rejected = [&] {
    return Error("acoustic: PocketSphinx rejected the alignment grammar:\n" + jsgf);
  };
  std::unique_ptr<jsgf_t, void (*)(jsgf_t*)> parsed(jsgf_parse_string(jsgf.c_str(), nullptr),
                                                    &jsgf_grammar_free);
  if (!parsed) throw rejected();
  jsgf_rule_t* rule = jsgf_get_public_rule(parsed.get());
  if (rule == nullptr) throw rejected();
  const float lw = float(cmd_ln_float32_r(config_.get(), "-lw"));
  fsg_model_t* fsg = jsgf_build_fsg(parsed.get(), rule, ps_get_logmath(ps_.get()), lw);
  if (fsg == nullptr) throw rejected();
  const int set = ps_set_fsg(ps_.get(), "align", fsg);  // the search keeps its own reference
  fsg_model_free(fsg);
  if (set < 0) throw rejected();
  if (ps_set_search(ps_.get(), "align") < 0) throw Error("acoustic: cannot activate the grammar");
}

std::vector<PsSegment> PsDecoder::segments() {
  std::vector<PsSegment> out;
  int32 score = 0;
  if (ps_get_hyp(ps_.get(), &score) == nullptr) return out;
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
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<PsSegment> PsDecoder::decode(const std::string& jsgf,
                                         const std::vector<std::int16_t>& pcm,
                                         const std::vector<float>* cmnPrior) {
  setGrammar(jsgf);
  return run(pcm, cmnPrior);
}

std::vector<PsSegment> PsDecoder::recognise(const std::string& arpaModel,
                                            const std::vector<std::int16_t>& pcm) {
  useLanguageModel(arpaModel);
  return run(pcm, nullptr);
}

void PsDecoder::useLanguageModel(const std::string& arpaModel) {
  // PocketSphinx reads a language model from a file only: a scratch file, read at once.
  const auto dir = makeScoreDir("speaku2-lm-");
  struct Remove {
    std::filesystem::path dir;
    ~Remove() {
      std::error_code e;
      std::filesystem::remove_all(dir, e);
    }
  } remove{dir};
  const core::ScratchFolder onInterrupt(dir);
  const auto file = dir / "script.lm";
  {
    std::ofstream out(file, std::ios::binary);
    out << arpaModel;
    out.close();
    if (!out) throw Error("acoustic: cannot write " + file.string() + "; set TMPDIR to a writable folder");
  }
  if (ps_set_lm_file(ps_.get(), "script", file.string().c_str()) < 0) {
    throw Error("acoustic: PocketSphinx rejected the script's language model (" + file.string() + ")");
  }
  if (ps_set_search(ps_.get(), "script") < 0) throw Error("acoustic: cannot activate the language model");
}

void PsDecoder::useLanguageModelFile(const std::filesystem::path& lmFile) {
  // Loaded once (the en-us model's is 27 MB): later calls only switch to it.
  if (lmFile_ != lmFile) {
    if (ps_set_lm_file(ps_.get(), "model", lmFile.string().c_str()) < 0) {
      throw Error("acoustic: PocketSphinx could not load the language model " + lmFile.string() +
                  "; reinstall pocketsphinx-en-us");
    }
    lmFile_ = lmFile;
  }
  if (ps_set_search(ps_.get(), "model") < 0) throw Error("acoustic: cannot activate the language model");
}

std::vector<PsSegment> PsDecoder::recogniseWithModelFile(const std::filesystem::path& lmFile,
                                                         const std::vector<std::int16_t>& pcm) {
  useLanguageModelFile(lmFile);
  return run(pcm, nullptr);
}

std::vector<PsSegment> PsDecoder::recogniseFramesWithModelFile(const std::filesystem::path& lmFile, int frames,
                                                               const FrameScorer& score) {
  requireScoreInput();
  useLanguageModelFile(lmFile);
  return decodeScored(frames, score, true);
}

std::vector<PsSegment> PsDecoder::run(const std::vector<std::int16_t>& pcm,
                                      const std::vector<float>* cmnPrior) {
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
  // Every decode is a stream of its own, its noise estimate warmed on its own audio. The front
  // end's spectral noise subtraction (-remove_noise, on by default; off, mfa_ goes from 40 to
  // 67 ms) keeps its estimate across utterances until the stream restarts, so a chunk's
  // alignment depended on what the decoder had heard before: in a batch or an eval, on the
  // other files and their order (10 of 39 dev files moved by 10-50 ms against aligning each
  // alone). Warming it with one front-end pass over the chunk (about 4% more CPU on the
  // one-minute benchmark) starts the utterance with the noise this recording has instead of
  // none: praatio_ 21.0 -> 20.1 ms, the other sets the same.
  decodedAudio_ = true;
  if (ps_start_stream(ps_.get()) < 0) throw Error("acoustic: PocketSphinx could not start a stream");
  forEachFrame(ps_get_fe(ps_.get()), pcm, [](const mfcc_t*) {});
  if (ps_start_utt(ps_.get()) < 0) {
    throw Error("acoustic: PocketSphinx could not start an utterance" +
                (scoreDir_.empty() ? std::string() : " (senone log in " + scoreDir_.string() + ")"));
  }
  if (ps_process_raw(ps_.get(), pcm.data(), pcm.size(), FALSE, TRUE) < 0) {
    ps_end_utt(ps_.get());
    throw Error("acoustic: PocketSphinx could not process " + std::to_string(pcm.size()) +
                " samples" +
                (scoreDir_.empty() ? std::string()
                                   : " (is the scratch folder " + scoreDir_.parent_path().string() +
                                         " full? set TMPDIR to another)"));
  }
  if (ps_end_utt(ps_.get()) < 0) throw Error("acoustic: ps_end_utt failed");
  return segments();
}

std::array<double, 3> PsDecoder::languageWeights() const {
  return {double(cmd_ln_float32_r(config_.get(), "-lw")), double(cmd_ln_float32_r(config_.get(), "-fwdflatlw")),
          double(cmd_ln_float32_r(config_.get(), "-bestpathlw"))};
}

double PsDecoder::logBase() const { return logmath_get_base(ps_get_logmath(ps_.get())); }

PsDecoder::Features PsDecoder::features(const std::vector<std::int16_t>& pcm, const std::vector<float>* cmnPrior) {
  // The steps of run() that reach the features, as PocketSphinx 5prealpha takes them:
  // ps_start_stream (fe_start_stream), the warming pass, then ps_process_raw of the whole
  // utterance (acmod_process_full_raw: fe_start_utt, one fe_process_frames call over all
  // samples, fe_end_utt, and feat_s2mfc2feat_live over all frames with begin and end of
  // utterance), with the same cepstral mean set-up.
  feat_t* feat = ps_get_feat(ps_.get());
  fe_t* fe = ps_get_fe(ps_.get());
  const cmn_type_t cmnMode = feat->cmn;
  struct Restore {
    feat_t* f;
    cmn_type_t mode;
    ~Restore() { f->cmn = mode; }
  } restore{feat, cmnMode};
  if (cmnPrior != nullptr && cmnMode != CMN_NONE && cmnPrior->size() == std::size_t(fe_get_output_size(fe))) {
    std::vector<mfcc_t> prior(cmnPrior->begin(), cmnPrior->end());
    feat->cmn = CMN_LIVE;
    cmn_live_set(feat->cmn_struct, prior.data());
  }
  if (ps_start_stream(ps_.get()) < 0) throw Error("acoustic: PocketSphinx could not start a stream");
  forEachFrame(fe, pcm, [](const mfcc_t*) {});
  const int ncep = fe_get_output_size(fe);
  const std::int16_t* p = pcm.data();
  std::size_t left = pcm.size();
  int32 nfr = 0;
  if (fe_process_frames(fe, nullptr, &left, nullptr, &nfr, nullptr) < 0) {
    throw Error("acoustic: the PocketSphinx front end could not process the audio");
  }
  std::vector<mfcc_t> cep(std::size_t(nfr + 1) * std::size_t(ncep), 0);
  std::vector<mfcc_t*> rows(std::size_t(nfr + 1));
  for (std::size_t i = 0; i < rows.size(); ++i) rows[i] = cep.data() + i * std::size_t(ncep);
  if (fe_start_utt(fe) < 0) throw Error("acoustic: the PocketSphinx front end would not start");
  left = pcm.size();
  int32 got = nfr;
  if (fe_process_frames(fe, &p, &left, rows.data(), &got, nullptr) < 0) {
    throw Error("acoustic: the PocketSphinx front end could not process the audio");
  }
  int32 tail = 0;
  fe_end_utt(fe, rows[std::size_t(got)], &tail);
  got += tail;
  Features out;
  for (int k = 0; k < int(feat_dimension1(feat)); ++k) out.dims += int(feat_dimension2(feat, k));
  if (got <= 0) return out;
  mfcc_t*** buf = feat_array_alloc(feat, got);
  struct Free {
    mfcc_t*** b;
    ~Free() { feat_array_free(b); }
  } freeBuf{buf};
  int32 n = got;
  const int32 frames = feat_s2mfc2feat_live(feat, rows.data(), &n, TRUE, TRUE, buf);
  const int streams = int(feat_dimension1(feat));
  out.frames = frames;
  out.value.resize(std::size_t(std::max(frames, 0)) * std::size_t(out.dims));
  float* dst = out.value.data();
  for (int t = 0; t < frames; ++t) {
    for (int k = 0; k < streams; ++k) {
      const int len = int(feat_dimension2(feat, k));
      for (int j = 0; j < len; ++j) *dst++ = float(buf[t][k][j]);
    }
  }
  return out;
}

namespace {

// PocketSphinx 0.8+5prealpha (Debian's libpocketsphinx3) keeps the senones its search has
// active in its acoustic model object (acmod_t, private acmod.h): a bit vector that the grammar
// search fills each frame (fsg_search_sen_active) just before it asks for the frame's scores
// (acmod_score). The offsets are that build's (its disassembly: ps_get_fe reads ps->acmod at
// 0x10, then ->fe at 0x18; acmod_clear_active tests compallsen at 0xb9 and clears the vector at
// 0x50 for mdef->n_sen bits, mdef at 0x28, n_sen at 0x14; acmod_read_scores stores
// senscr_frame at 0x60 just before its ftell; acmod_set_insenfh stores insenfh at 0x98).
// tracksActiveSenones() and the first read check them against pointers this decoder knows.
constexpr std::size_t kPsAcmod = 0x10;
constexpr std::size_t kAcmodConfig = 0x00, kAcmodLmath = 0x08, kAcmodMdef = 0x28, kAcmodActiveVec = 0x50,
                      kAcmodSenscrFrame = 0x60, kAcmodInsenfh = 0x98, kAcmodCompallsen = 0xb9;
constexpr std::size_t kMdefNSen = 0x14;
constexpr std::int16_t kDummyScore = PsScores::kUnscored;

template <class T>
T peek(const unsigned char* base, std::size_t at) {
  T v;
  std::memcpy(&v, base + at, sizeof v);
  return v;
}

unsigned char* acmodOf(ps_decoder_s* ps) { return peek<unsigned char*>(reinterpret_cast<unsigned char*>(ps), kPsAcmod); }

/// A senone file whose frames are scored when the search asks for them, with the senones it
/// has active then: a glibc fopencookie stream that ps_decode_senscr reads. Its loop reads frame t (acmod_read_scores:
/// the bytes served then are placeholders), then searches it: fsg_search_sen_active marks the
/// active senones, acmod_score finds the frame not cached (senscr_frame is reset at
/// acmod_read_scores' ftell), seeks and reads it again, and gets the active senones' scores,
/// computed then as PocketSphinx's own scoring computes them. A senone file decode sets
/// compallsen (acmod_set_insenfh), which would skip the marking: it is turned off again.
struct FrameReader {
  std::string header;
  std::size_t pos = 0, perFrame = 0, frames = 0;
  int senones = 0;
  unsigned char* acmod = nullptr;
  FILE* fh = nullptr;
  const PsDecoder::FrameScorer* score = nullptr;
  PsActiveSenones* out = nullptr;
  bool checked = false, layoutOk = false;
  std::size_t current = 0;      ///< the frame acmod_read_scores read last
  /// An n-gram search's decode (PsDecoder::recogniseFrames): after the last frame its second
  /// pass (fwdflat) rewinds and asks for every frame again, by seeking to it.
  bool rewindable = false;
  std::size_t serving = 0;      ///< the frame acmod_score reads
  bool again = false;           ///< serving acmod_score's read of `current`
  std::size_t againAt = 0, resumeAt = 0;
  std::vector<std::int16_t> buf;  ///< n_active, then the scores of every senone
  std::vector<std::uint16_t> ids;
  std::vector<std::int16_t> scores;
  std::vector<std::uint16_t> served;  ///< the senones `buf` holds scores of
  std::size_t scored = 0;       ///< frames scored (each once)

  std::size_t size() const { return header.size() + perFrame * frames; }
  void scoreCurrent() {
    std::uint32_t* vec = peek<std::uint32_t*>(acmod, kAcmodActiveVec);
    const std::size_t words = (std::size_t(senones) + 31) / 32;
    // As acmod_flags2list lists them for scoring: as 8-bit steps from the one before (from
    // 0), a gap of more than 255 bridged by the senones 255 apart in it, which are scored too
    // (and take part in the frame's normalisation).
    ids.clear();
    std::size_t last = 0;
    for (std::size_t w = 0; w < words; ++w) {
      for (std::uint32_t bits = vec[w]; bits != 0; bits &= bits - 1) {
        const std::size_t s = w * 32 + std::size_t(__builtin_ctz(bits));
        if (s >= std::size_t(senones)) break;
        for (; s - last > 255; last += 255) ids.push_back(std::uint16_t(last + 255));
        ids.push_back(std::uint16_t(s));
        last = s;
      }
    }
    scores.assign(ids.size(), kDummyScore);
    (*score)(int(serving), ids.data(), ids.size(), scores.data());
    // Only the senones the last frame served are reset (the rest of `buf` stays unscored).
    for (std::uint16_t id : served) buf[1 + std::size_t(id)] = kDummyScore;
    for (std::size_t i = 0; i < ids.size(); ++i) buf[1 + ids[i]] = scores[i];
    served.assign(ids.begin(), ids.end());
    if (serving == scored) {
      out->ids.insert(out->ids.end(), ids.begin(), ids.end());
      out->score.insert(out->score.end(), scores.begin(), scores.end());
      out->first.push_back(std::uint32_t(out->ids.size()));
      ++scored;
    }
  }
  static ssize_t read(void* cookie, char* dst, std::size_t n) {
    auto& r = *static_cast<FrameReader*>(cookie);
    if (!r.checked) {
      // Called first from acmod_set_insenfh's header read, after it set insenfh and compallsen.
      r.checked = true;
      r.layoutOk = peek<FILE*>(r.acmod, kAcmodInsenfh) == r.fh && r.acmod[kAcmodCompallsen] == 1;
    }
    if (!r.layoutOk) return -1;
    r.acmod[kAcmodCompallsen] = 0;
    const std::size_t head = r.header.size();
    if (r.again) {
      const std::size_t in = r.pos - r.againAt;
      if (in == 0) r.scoreCurrent();
      const std::size_t k = std::min(n, r.perFrame - in);
      std::memcpy(dst, reinterpret_cast<const char*>(r.buf.data()) + in, k);
      r.pos += k;
      if (r.pos - r.againAt == r.perFrame) {
        r.again = false;
        r.pos = r.resumeAt;
      }
      return ssize_t(k);
    }
    if (r.pos < head) {
      const std::size_t k = std::min(n, head - r.pos);
      std::memcpy(dst, r.header.data() + r.pos, k);
      r.pos += k;
      return ssize_t(k);
    }
    // The end of the frames. For an n-gram search, an error rather than the end of the file:
    // glibc's end of file is sticky (C99), and its second pass reads on after it (an error is
    // not; acmod_read_scores takes either as the end, fread having read nothing).
    if (r.pos >= r.size()) return r.rewindable ? -1 : 0;
    const std::size_t in = (r.pos - head) % r.perFrame;
    if (in == 0) r.current = (r.pos - head) / r.perFrame;
    // Placeholders: the frame is scored when acmod_score reads it again.
    const std::size_t k = std::min(n, r.perFrame - in);
    std::memset(dst, 0, k);
    if (in == 0 && k >= 2) std::memcpy(dst, r.buf.data(), 2);  // n_active: every senone
    r.pos += k;
    return ssize_t(k);
  }
  static int seek(void* cookie, off64_t* off, int whence) {
    auto& r = *static_cast<FrameReader*>(cookie);
    if (whence == SEEK_CUR && *off == 0) {
      // acmod_read_scores' ftell, right after it marked the frame's scores as read.
      if (r.layoutOk && !r.again && r.pos > r.header.size()) {
        const int none = -1;
        std::memcpy(r.acmod + kAcmodSenscrFrame, &none, sizeof none);
      }
      *off = off64_t(r.pos);
      return 0;
    }
    if (whence != SEEK_SET || *off < off64_t(r.header.size()) || *off > off64_t(r.size())) return -1;
    // acmod_score's seek to the frame it scores (framepos: where acmod_read_scores' ftell
    // left off, the frame after it): serve `current` again, then go on from there. The seek
    // is reported as failed (acmod_score does not look) so that the stream never learns an
    // offset and every ftell reaches this function. An n-gram search asks for earlier frames
    // too (its main search runs -pl_window frames behind the phone loop's lookahead, and its
    // second pass reads every frame again): the frame its framepos names, the frame's start
    // as the stream reported it.
    r.again = true;
    r.serving = r.rewindable ? (std::size_t(*off) - r.header.size()) / r.perFrame : r.current;
    r.againAt = r.pos;
    r.resumeAt = r.pos;
    return -1;
  }
};

}  // namespace

bool PsDecoder::tracksActiveSenones() const {
  const unsigned char* acmod = acmodOf(ps_.get());
  if (acmod == nullptr) return false;
  const auto* mdef = peek<const unsigned char*>(acmod, kAcmodMdef);
  return peek<cmd_ln_s*>(acmod, kAcmodConfig) == config_.get() &&
         peek<logmath_t*>(acmod, kAcmodLmath) == ps_get_logmath(ps_.get()) && mdef != nullptr &&
         peek<std::int32_t>(mdef, kMdefNSen) > 0;
}

int PsDecoder::senones() const {
  if (!tracksActiveSenones()) return 0;
  return int(peek<std::int32_t>(peek<const unsigned char*>(acmodOf(ps_.get()), kAcmodMdef), kMdefNSen));
}

void PsDecoder::requireScoreInput() const {
  if (decodedAudio_) {
    throw Error("acoustic: internal error: a decoder that decoded audio cannot read a senone table");
  }
  if (!tracksActiveSenones()) {
    throw Error("acoustic: internal error: this PocketSphinx build keeps its acoustic model's state "
                "where 0.8+5prealpha does not; the senone table cannot be used with it");
  }
}

std::vector<PsSegment> PsDecoder::decodeFrames(const std::string& jsgf, int frames, const FrameScorer& score) {
  requireScoreInput();
  setGrammar(jsgf);
  return decodeScored(frames, score, false);
}

std::vector<PsSegment> PsDecoder::recogniseFrames(const std::string& arpaModel, int frames,
                                                  const FrameScorer& score) {
  requireScoreInput();
  useLanguageModel(arpaModel);
  return decodeScored(frames, score, true);
}

std::vector<PsSegment> PsDecoder::decodeScored(int frames, const FrameScorer& score, bool rewindable) {
  FrameReader r;
  r.rewindable = rewindable;
  r.senones = senones();
  char logbase[64];
  std::snprintf(logbase, sizeof logbase, "%f", logBase());
  r.header = "s3\nversion 0.1\nn_sen " + std::to_string(r.senones) + "\nlogbase " + logbase + "\nendhdr\n";
  const std::uint32_t magic = 0x11223344;  // sphinxbase bio.h BYTE_ORDER_MAGIC
  r.header.append(reinterpret_cast<const char*>(&magic), 4);
  r.perFrame = 2 + 2 * std::size_t(r.senones);
  r.frames = std::size_t(std::max(frames, 0));
  r.buf.assign(1 + std::size_t(r.senones), kDummyScore);
  r.buf[0] = std::int16_t(r.senones);
  r.acmod = acmodOf(ps_.get());
  r.score = &score;
  active_ = PsActiveSenones{};
  active_.first.push_back(0);
  r.out = &active_;
  const cookie_io_functions_t io = {FrameReader::read, nullptr, FrameReader::seek, nullptr};
  FILE* fh = fopencookie(&r, "r", io);
  if (fh == nullptr) throw Error(std::string("acoustic: cannot open the senone table: ") + std::strerror(errno));
  r.fh = fh;
  // Buffered by frames: read() never hands over more than the rest of the header or of one
  // frame, so the buffer is empty at every frame's start.
  setvbuf(fh, nullptr, _IOFBF, r.perFrame + 64);
  // The n-gram search's second pass rewinds the acoustic model (acmod_rewind), which its
  // circular buffer of frame positions cannot do: grown instead, for this decode.
  acmod_t* acmod = reinterpret_cast<acmod_t*>(r.acmod);
  const int grew = rewindable ? acmod_set_grow(acmod, TRUE) : 0;
  const int decoded = ps_decode_senscr(ps_.get(), fh);
  if (rewindable) acmod_set_grow(acmod, grew);
  std::fclose(fh);
  if (!r.layoutOk || r.scored != r.frames) {
    throw Error("acoustic: internal error: the search's frames were not scored as it went (" +
                std::to_string(r.scored) + " of " + std::to_string(r.frames) + " frames)");
  }
  if (decoded < 0) throw Error("acoustic: PocketSphinx could not decode the senone table");
  return segments();
}

PsScores PsDecoder::activeScores() const {
  PsScores s;
  s.unitLn = std::log(logBase()) * double(1 << kSenscrShift);
  s.silprob = silprob_;
  s.senones = senones();
  s.frames = active_.frames();
  // Columns for the senones scored on some frame only (a fifth of the model's on a chunk of
  // the dev data): a dense table of every senone cost 7% of the process, most of it filling
  // and first touching memory for senones no frame scored.
  s.column.assign(std::size_t(s.senones), -1);
  for (std::uint16_t id : active_.ids) s.column[id] = 0;
  int cols = 0;
  for (int& c : s.column)
    if (c == 0) c = cols++;
  s.widthCols = cols;
  s.score.assign(std::size_t(s.frames) * std::size_t(cols), PsScores::kUnscored);
  for (int t = 0; t < s.frames; ++t) {
    std::int16_t* dst = s.score.data() + std::size_t(t) * std::size_t(cols);
    for (std::uint32_t i = active_.first[std::size_t(t)]; i < active_.first[std::size_t(t) + 1]; ++i)
      dst[s.column[active_.ids[i]]] = active_.score[i];
  }
  return s;
}

PsScores PsDecoder::takeScores(int maxFrames) {
  PsScores out;
  if (scoreDir_.empty()) return out;
  std::error_code ec;
  std::vector<std::filesystem::path> logs;
  for (const auto& e : std::filesystem::directory_iterator(scoreDir_, ec)) logs.push_back(e.path());
  if (ec) throw Error("acoustic: cannot list the senone log folder " + scoreDir_.string() + ": " + ec.message());
  std::sort(logs.begin(), logs.end());  // named by utterance number; only the newest is wanted
  std::string bytes;
  for (const auto& log : logs) {
    if (log == logs.back()) {
      std::ifstream in(log, std::ios::binary);
      bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
      if (in.bad()) throw Error("acoustic: cannot read the senone log " + log.string());
    }
    std::filesystem::remove(log, ec);
  }
  if (logs.empty()) return out;
  const std::string where = "acoustic: the senone log " + logs.back().string();
  // Header: "s3\n", "name value\n" lines, "endhdr\n", a 4-byte byte-order mark (sphinxbase
  // bio_writehdr). Then per frame (acmod_write_scores): int16 n_active; all n_sen scores if
  // n_active == n_sen, else n_active uint8 deltas to the active senones and their int16 scores.
  const std::string end = "endhdr\n";
  const auto at = bytes.find(end);
  if (bytes.rfind("s3\n", 0) != 0 || at == std::string::npos || at + end.size() + 4 > bytes.size()) {
    throw Error(where + " has no valid header");
  }
  std::istringstream hdr(bytes.substr(3, at - 3));
  std::string key, value;
  double logbase = 0.0;
  while (hdr >> key >> value) {
    if (key == "n_sen") out.senones = std::atoi(value.c_str());
    if (key == "logbase") logbase = std::atof(value.c_str());
  }
  if (out.senones <= 0) throw Error(where + " has no n_sen");
  if (!(logbase > 1.0)) throw Error(where + " has no logbase");
  out.unitLn = std::log(logbase) * double(1 << kSenscrShift);
  out.silprob = silprob_;
  std::size_t o = 0;
  auto read16 = [&](std::size_t pos) {
    std::int16_t v;
    std::memcpy(&v, bytes.data() + pos, 2);
    return v;
  };
  const std::size_t n = std::size_t(out.senones);
  // Two sweeps: the frames are counted first, so the dense table is allocated once (growing it
  // frame by frame copied it over and over: a sixth of the aligner's CPU on a 2-minute take).
  const std::size_t first = at + end.size() + 4;
  std::size_t frames = 0;
  for (o = first; o + 2 <= bytes.size(); ++frames) {
    const int active = read16(o);
    if (active < 0 || active > out.senones) throw Error(where + " has a bad frame");
    o += 2 + (std::size_t(active) == n ? 2 * n : 3 * std::size_t(active));
  }
  if (o != bytes.size()) throw Error(where + " ends inside a frame");
  if (frames > std::size_t(std::max(maxFrames, 0))) return {};
  out.score.assign(frames * n, PsScores::kUnscored);
  o = first;
  while (o + 2 <= bytes.size()) {
    const int active = read16(o);
    o += 2;
    std::int16_t* dst = out.score.data() + std::size_t(out.frames) * n;
    if (std::size_t(active) == n) {
      std::memcpy(dst, bytes.data() + o, 2 * n);
      o += 2 * n;
    } else {
      const std::size_t ua = std::size_t(active);
      std::size_t sen = 0;
      for (std::size_t i = 0; i < ua; ++i) {
        sen += static_cast<unsigned char>(bytes[o + i]);
        if (sen >= n) throw Error(where + " names a senone out of range");
        dst[sen] = read16(o + ua + 2 * i);
      }
      o += 3 * ua;
    }
    ++out.frames;
  }
  if (o != bytes.size()) throw Error(where + " ends inside a frame");
  return out;
}

}  // namespace speaku2::align::detail
