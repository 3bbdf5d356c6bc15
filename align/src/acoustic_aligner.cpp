// The acoustic aligner: PocketSphinx forced alignment per chunk (see acoustic_aligner.hpp).
// align() checks its input and plans the words, then aligns each span between locked words
// (acoustic_span.cpp, acoustic_phones.cpp), with lost-place recovery for long spans, and
// judges the whole chart at the end; acoustic_run.hpp names the phases.
#include "speaku2/align/acoustic_aligner.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <future>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <tuple>
#include <utility>

#include "acoustic_anchors.hpp"
#include "acoustic_detail.hpp"
#include "acoustic_run.hpp"
#include "edge_refine.hpp"
#include "align_input.hpp"
#include "hesitations.hpp"
#include "pocketsphinx_decoder.hpp"
#include "ps_model.hpp"
#include "speaku2/align/energy_aligner.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/language.hpp"

namespace speaku2::align {
namespace {

using detail::kPsFrameSec;
using detail::PsSegment;
using detail::WordPlan;

/// Retry settings for a chunk the default beams cannot match: much wider beams (smaller
/// values keep more hypotheses), PocketSphinx's own suggestion for hard alignments.
constexpr double kWideBeam = 1e-120;
constexpr double kWideWordBeam = 1e-100;
/// -silprob of the word pass (PocketSphinx default 0.005). The default makes a pause between
/// words so expensive that the decoder stretches the word before or after over it; measured on
/// the dev sets (docs/dev/acoustic-aligner-experiments.md, Silence probability and pause
/// edges), 0.3 took lj_ 24.3 -> 23.2 ms, mfa_ 42.8 -> 41.8,
/// synth 17.5 -> 14.7, praatio_ unchanged; 1.0 and 3.0 were worse on lj_.
constexpr double kWordSilProb = 0.3;
/// -topn of the word-pass decoders (PocketSphinx default 4): 3 scores a quarter fewer Gaussians
/// per codebook, about 5% less CPU, with the same accuracy (lj_ +0.1 ms, mfa_ -0.4, synth and
/// praatio_ unchanged); 2 loses 1-2 ms on lj_, mfa_ and praatio_.
constexpr int kWordTopN = 3;
/// Unscripted speech (flagUnscriptedSpeech): a gap between words at least this long, s, with
/// at least this share of its frames above the speech level.
constexpr double kUnscriptedGapSec = 0.25;
constexpr double kUnscriptedLoudFraction = 0.5;
/// ... and at least this much speech (s) before the first or after the last word.
constexpr double kUnscriptedEdgeSec = 0.5;
/// -silprob of the strict retry (PocketSphinx default 0.005): measured on the dev sets, 1e-4
/// recovers mfa_cold_corpus (550 -> 53 ms mean) but costs LJ about 1 ms when used everywhere,
/// so it is used only for paths that hide speech in a pause.
constexpr double kStrictSilProb = 1e-4;
/// Speech the script does not cover: loud frames (EdgeEnergy) further than kCoverMarginSec
/// from every word. At least kUncoveredMinSec of it, and at least kUncoveredShare of all loud
/// time, means the script is much shorter than the recording (the decoder put the rest in its
/// silence and noise loops).
constexpr double kCoverMarginSec = 0.15;
constexpr double kUncoveredMinSec = 2.0;
constexpr double kUncoveredShare = 0.5;
/// Average spoken word length used to say how many words are missing, s.
constexpr double kTypicalWordSec = 0.3;
/// The script-mismatch error (AcousticOptions::mismatchErrorShare) needs this many aligned
/// words, and names this many of the flagged ones. Two, not one: one-word lines cut from the dev
/// set with their own script are flagged too often (2 of 15; bench/short_lines.sh), two- to
/// four-word ones never at 60% (0 of 23) while 12 of 23 with another line's script are
/// (docs/dev/acoustic-aligner-experiments.md, Method in detail). With locked words (corrections) the few words
/// left to align are those the user did not settle, often the hard ones: five, as before.
constexpr std::size_t kMismatchMinWords = 2;
constexpr std::size_t kMismatchMinWordsWithLocks = 5;
constexpr std::size_t kMismatchListed = 3;
/// The squeezed-script error (AcousticOptions::squeezedErrorShare): phones this short count
/// as squeezed (the model's minimum is 30 ms), and it needs this many phones.
constexpr double kSqueezedPhoneSec = 0.0405;
constexpr std::size_t kSqueezedMinPhones = 20;

std::vector<std::string> arpabet(const std::vector<core::PhonemeSlot>& slots) {
  std::vector<std::string> out;
  for (const auto& s : slots) {
    if (!s.hold) out.emplace_back(core::toArpabet(s.phoneme));  // holds have no phone
  }
  if (out.empty()) out.emplace_back("AH");  // a word we cannot pronounce: one schwa
  return out;
}

/// The dictionary name for a word's pronunciations, shared by equal pronunciations.
std::string nameFor(std::map<std::string, std::string>& names,
                    const std::vector<std::vector<std::string>>& prons) {
  std::string key;
  for (const auto& p : prons) {
    for (const auto& ph : p) key += ph + " ";
    key += "|";
  }
  auto it = names.find(key);
  if (it != names.end()) return it->second;
  const std::string name = "w" + std::to_string(names.size());
  names.emplace(key, name);
  return name;
}

/// Flags the words on both sides of speech the script does not have (an ad-lib, a script
/// word missing): a gap between two words of at least kUnscriptedGapSec that is mostly speech
/// (EdgeEnergy), which the decoder filled with its silence and noise loops; and the first or
/// last word when at least kUnscriptedEdgeSec of speech lies before or after it, within
/// [rangeStartSec, rangeEndSec). Locked words stay as they are. Returns how many words it
/// flagged. (Measured on the dev and synthetic data with their correct scripts: no word
/// flagged in 179 files. Without the 0.5 s minimum, speech before the first or after the last
/// word flagged 4 synthetic and praatio_ files' decaying ends; a word much longer than its
/// phones' mean durations at the recording's pace, dropped, flags every drawn-out "um", "uh"
/// and "and" of mfa_, 11 words.)
std::size_t flagUnscriptedSpeech(core::TimingChart& chart, const detail::EdgeEnergy& e,
                                 double rangeStartSec, double rangeEndSec,
                                 std::vector<bool>& nextToUnscripted) {
  auto& w = chart.words;
  std::size_t flagged = 0;
  auto flag = [&](std::size_t i) {
    if (w[i].source == core::TimingSource::Locked || w[i].flagged) return;
    w[i].flagged = true;
    nextToUnscripted[i] = true;
    ++flagged;
  };
  for (std::size_t i = 0; i + 1 < w.size(); ++i) {
    const double a = w[i].endSec, b = w[i + 1].startSec;
    if (b - a >= kUnscriptedGapSec && e.loudFraction(a, b) >= kUnscriptedLoudFraction) {
      flag(i);
      flag(i + 1);
    }
  }
  // Before the first and after the last word: speech there (a line said twice, scripted once)
  // flags that word when it lasts kUnscriptedEdgeSec, longer than the decaying ends of
  // synthetic speech that a shorter rule flagged.
  if (!w.empty()) {
    const auto loudSec = [&](double a, double b) { return b > a ? e.loudFraction(a, b) * (b - a) : 0.0; };
    if (loudSec(rangeStartSec, w.front().startSec - kCoverMarginSec) >= kUnscriptedEdgeSec) flag(0);
    if (loudSec(w.back().endSec + kCoverMarginSec, rangeEndSec) >= kUnscriptedEdgeSec) flag(w.size() - 1);
  }
  return flagged;
}

/// The word pass's decoders keep their senone scores for the phone alignment.
/// (Not with scoreSenones: the phones then read the aligner's own table.)
bool keepScores(const AcousticOptions& o) { return o.phones && o.phonesFromWordScores && !o.scoreSenones; }

/// Settings of the word pass's first decoder. (The retries keep PocketSphinx's -topn and
/// their own -silprob: the strict retry with -topn 3 loses mfa_cold_corpus, 57 -> 815 ms.)
detail::PsSettings wordSettings(const AcousticOptions& o) {
  detail::PsSettings s;
  s.allFillers = o.unscriptedFillProb > 0;
  s.silprob = kWordSilProb;
  s.topn = kWordTopN;
  s.ds = o.wordPassDownsample;
  s.keepScores = keepScores(o);
  return s;
}

}  // namespace

namespace detail {

bool isSpokenNoise(const std::vector<std::string>& pron) {
  return pron.size() == 1 && pron[0] == kSpokenNoisePhone;
}

std::string fmt(double v, int decimals) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(decimals);
  os << v;
  return os.str();
}

std::string baseName(const std::string& decoded, int* variant) {
  const auto p = decoded.find('(');
  if (p == std::string::npos) {
    *variant = 0;
    return decoded;
  }
  *variant = std::max(0, std::atoi(decoded.c_str() + p + 1) - 1);
  return decoded.substr(0, p);
}

std::vector<std::int16_t> toPcm(const audio::Signal& signal, double startSec, double endSec) {
  const auto n = static_cast<std::int64_t>(signal.samples.size());
  const auto a = std::clamp<std::int64_t>(std::llround(startSec * signal.sampleRateHz), 0, n);
  const auto b = std::clamp<std::int64_t>(std::llround(endSec * signal.sampleRateHz), a, n);
  std::vector<std::int16_t> pcm(static_cast<std::size_t>(b - a));
  for (std::int64_t i = a; i < b; ++i) {
    const float v = std::clamp(signal.samples[static_cast<std::size_t>(i)], -1.0f, 1.0f);
    pcm[static_cast<std::size_t>(i - a)] = static_cast<std::int16_t>(std::lround(v * 32767.0f));
  }
  return pcm;
}

void addToDecoder(PsDecoder& dec, const WordPlan& w) {
  dec.addWord(w.name, w.prons[0]);
  for (std::size_t v = 1; v < w.prons.size(); ++v) {
    dec.addWord(w.name + "(" + std::to_string(v + 1) + ")", w.prons[v]);
  }
}

AcousticDecoders::AcousticDecoders(const AcousticOptions& o) : decoder(o.modelDir, wordSettings(o)) {}

/// The phone pass has a decoder of its own: no filler loops (its grammar has explicit
/// silence and noise words between words), PocketSphinx's default -topn and -silprob, and
/// AcousticOptions::phonePassDownsample as -ds.
PsDecoder& AcousticDecoders::phoneDecoder(const AcousticOptions& o) {
  if (!phone) {
    PsSettings s;
    s.ds = o.phonePassDownsample;
    s.fillers = false;
    phone = std::make_unique<PsDecoder>(o.modelDir, s);
  }
  return *phone;
}

const PsModel& AcousticDecoders::model(const std::filesystem::path& dir) {
  if (shared) return shared->model(dir);
  std::call_once(modelLoaded, [&] { psModel = std::make_unique<PsModel>(dir); });
  return *psModel;
}

const SenoneScorer& AcousticDecoders::senoneScorer(const AcousticOptions& o) {
  if (shared) return shared->senoneScorer(o);
  std::call_once(scorerLoaded, [&] {
    scorer = std::make_unique<SenoneScorer>(o.modelDir, model(o.modelDir).senoneCodebooks(), decoder.logBase(),
                                            kSenoneTableTopN);
  });
  return *scorer;
}

PsDecoder& AcousticDecoders::strictDecoder(const AcousticOptions& o) {
  if (!strict) {
    PsSettings s;
    s.keepScores = keepScores(o);
    s.allFillers = o.unscriptedFillProb > 0;
    s.silprob = kStrictSilProb;
    strict = std::make_unique<PsDecoder>(o.modelDir, s);
  }
  return *strict;
}

/// The recognition of lost-place recovery and of the cuts between pieces (n-gram search of a
/// language model of the script's words): PocketSphinx's own beams for n-gram search (the
/// word pass's wide ones let a few-second window take as long as aligning a minute), its
/// -topn and -silprob, no scores kept.
PsDecoder& AcousticDecoders::recogniserDecoder(const AcousticOptions& o) {
  if (!recogniser) {
    PsSettings s;
    s.beam = 1e-48;
    s.wbeam = 7e-29;
    s.pbeam = 1e-48;
    recogniser = std::make_unique<PsDecoder>(o.modelDir, s);
  }
  return *recogniser;
}

PsDecoder& AcousticDecoders::wideDecoder(const AcousticOptions& o) {
  if (!wide) {
    PsSettings s;
    s.keepScores = keepScores(o);
    s.allFillers = o.unscriptedFillProb > 0;
    s.beam = kWideBeam;
    s.pbeam = kWideBeam;
    s.wbeam = kWideWordBeam;
    wide = std::make_unique<PsDecoder>(o.modelDir, s);
  }
  return *wide;
}

std::vector<WordPlan> planWords(const AlignInput& input, const AcousticOptions& options,
                                AcousticDecoders& impl) {
  std::vector<WordPlan> plan(input.words.size());
  for (std::size_t i = 0; i < plan.size(); ++i) {
    plan[i].index = i;
    plan[i].prons.push_back(arpabet(input.pronunciations[i].slots));
    if (options.variants) {
      for (const auto& v : input.pronunciations[i].variants) {
        auto p = arpabet(v);
        if (std::find(plan[i].prons.begin(), plan[i].prons.end(), p) == plan[i].prons.end())
          plan[i].prons.push_back(std::move(p));
      }
    }
    plan[i].hesitation = isHesitationSpelling(input.language, input.words[i].text);
    if (options.hesitationAsSpokenNoise && plan[i].hesitation) {
      plan[i].prons.push_back({kSpokenNoisePhone});
    }
    plan[i].name = nameFor(impl.nameByPron, plan[i].prons);
    addToDecoder(impl.decoder, plan[i]);
  }
  return plan;
}

std::vector<Span> spansBetweenLocks(AlignRun& run) {
  // Locked words split the work into spans, each aligned on its own.
  std::vector<WordLock> locks = run.input.locks;
  std::sort(locks.begin(), locks.end(),
            [](const WordLock& a, const WordLock& b) { return a.wordIndex < b.wordIndex; });
  std::vector<Span> spans;
  std::size_t next = 0;
  double t = run.rangeStart;
  for (const auto& l : locks) {
    if (l.wordIndex >= run.plan.size() || l.wordIndex < next || l.endSec < l.startSec ||
        l.startSec < t - 1e-9) {
      throw InputError("acoustic: " + run.src + ": locked word " + std::to_string(l.wordIndex + 1) +
                       " at " + fmt(l.startSec, 3) + "-" + fmt(l.endSec, 3) +
                       " s is out of order or outside the audio; fix the corrections file");
    }
    if (l.wordIndex > next) spans.push_back({next, l.wordIndex - next, t, l.startSec});
    auto& w = run.chart.words[l.wordIndex];
    w.startSec = l.startSec;
    w.endSec = l.endSec;
    w.source = core::TimingSource::Locked;
    w.confidence = 1.0;
    next = l.wordIndex + 1;
    t = l.endSec;
  }
  if (next < run.plan.size()) spans.push_back({next, run.plan.size() - next, t, run.rangeEnd});
  return spans;
}

void checkSpeechInRange(const AlignRun& run) {
  auto noneInRange = [&](const std::vector<SpeechIsland>& found) {
    return std::none_of(found.begin(), found.end(), [&](const SpeechIsland& isl) {
      return isl.endSec > run.rangeStart && isl.startSec < run.rangeEnd;
    });
  };
  // None by the energy track: ask the segmenter's low-SNR mode too (the energy aligner's
  // islands; full analysis, so only here), which still finds speech clipped so hard that its
  // level hardly changes (LJ001-0002 with 30 dB of gain).
  if (noneInRange(run.islands) &&
      noneInRange(findSpeechIslands(run.signal, SegmenterOptions{.lowSnr = true}))) {
    // The decoder would force the words onto the silence or noise, at confidences that mean
    // nothing there (0.0 for one word and 0.9 for the other on digital silence); as with the
    // energy aligner, that is no alignment.
    const bool whole = run.rangeStart <= 0.0 && run.rangeEnd >= run.duration;
    throw InputError("acoustic: " + run.src + ": no speech found" +
                     (whole ? std::string() : " between " + fmt(run.rangeStart) + " and " + fmt(run.rangeEnd) + " s") +
                     noSpeechReason(run.signal, run.rangeStart, run.rangeEnd));
  }
}

std::vector<PsSegment> recogniseScript(AlignRun& run, const std::string& model, const std::vector<std::int16_t>& pcm) {
  auto& rec = run.impl.recogniserDecoder(run.options);
  if (!run.options.scoreSenones || rec.decodedAudio() || !rec.tracksActiveSenones()) return rec.recognise(model, pcm);
  auto f = rec.features(pcm);
  if (f.frames <= 0) return {};  // no frame to recognise (the audio's search finds nothing either)
  const SenoneScorer& scorer = run.impl.senoneScorer(run.options);
  const SenoneTable table = scorer.score(PsFeatures{f.frames, f.dims, std::move(f.value)}, {});
  const int topn = rec.topn();
  return rec.recogniseFrames(model, table.frames,
                             [&](int t, const std::uint16_t* ids, std::size_t n, std::int16_t* out) {
                               scorer.frameScores(table, t, ids, n, out, topn);
                             });
}

std::vector<AnchorCut> anchorCutsOf(AlignRun& run, const Span& span) {
  const AcousticOptions& options = run.options;
  std::vector<std::string> names;
  names.reserve(span.count);
  auto& rec = run.impl.recogniserDecoder(options);
  for (std::size_t i = span.first; i < span.first + span.count; ++i) {
    names.push_back(run.plan[i].name);
    addToDecoder(rec, run.plan[i]);
  }
  const std::string model = scriptLanguageModel(names);
  std::vector<RecognisedWord> heard;
  for (double t = span.startSec; t < span.endSec;) {
    const double e = nextChunkEnd(run.cuts, t, span.endSec, options.chunkTargetSec, options.chunkMaxSec);
    for (const auto& seg : recogniseScript(run, model, toPcm(run.signal, t, e))) {
      if (seg.filler()) continue;
      int variant = 0;
      heard.push_back({baseName(seg.word, &variant),
                       t + seg.startFrame * kPsFrameSec + options.boundaryOffsetSec,
                       t + (seg.endFrame + 1) * kPsFrameSec + options.boundaryOffsetSec});
    }
    t = e;
  }
  return anchorCuts(heard, names, options.anchorRun, options.anchorSpacingSec, span.startSec, span.endSec);
}

void clearSpan(AlignRun& run, const Span& span) {
  auto& chart = run.chart;
  auto& flags = run.flags;
  const std::size_t end = span.first + span.count;
  for (std::size_t i = span.first; i < end; ++i) {
    auto& w = chart.words[i];
    w = core::TimedWord{};
    w.text = run.input.words[i].text;
    flags.chosenVariant[i] = 0;
    flags.decoded[i] = flags.nextToUnscripted[i] = flags.asSpokenNoise[i] = false;
  }
  std::erase_if(chart.phones, [&](const core::TimedPhone& p) {
    return p.wordIndex >= 0 ? std::size_t(p.wordIndex) >= span.first && std::size_t(p.wordIndex) < end
                            : p.startSec >= span.startSec && p.endSec <= span.endSec;
  });
}

void alignSpanRecovering(AlignRun& run, const Span& span) {
  auto& chart = run.chart;
  const bool chunked = span.endSec - span.startSec > run.options.chunkMaxSec;
  if (!chunked || run.options.anchorRun == 0) {
    SpanState st{span, false};
    alignSpan(run, st);
    return;
  }
  // In a long span, a chunk after the first that fits nowhere, words left over at the end,
  // or a later chunk that needed the energy fallback, left words out or placed words that
  // hardly fit (lateTrouble) are as often a place lost earlier (a chunk took hard speech
  // for silence and the words after it lagged their audio) as a script that does not fit.
  std::exception_ptr failure;
  SpanState st{span, false};
  try {
    alignSpan(run, st);
  } catch (const InputError&) {
    if (st.kept == 0) throw;
    failure = std::current_exception();
  }
  if (!failure && !st.lateTrouble) return;
  // A failure that recovery could not mend keeps its message, which says what was tried.
  auto rethrowFailure = [&](const char* tried) {
    try {
      std::rethrow_exception(failure);
    } catch (const InputError& e) {
      throw InputError(std::string(e.what()) + "; " + tried);
    }
  };
  const auto found = anchorCutsOf(run, span);
  if (found.empty()) {
    if (failure) rethrowFailure("recognising the speech found no run of script words to find the place again by");
    return;
  }
  const std::size_t end = span.first + span.count;
  // How well an attempt did: words the decoder could not place (left out, or the energy
  // fallback's), then the words' mean confidence.
  auto quality = [&]() {
    std::size_t unplaced = 0;
    double confidence = 0.0;
    for (std::size_t i = span.first; i < end; ++i) {
      const auto& w = chart.words[i];
      unplaced += w.source == core::TimingSource::Fallback || w.endSec <= w.startSec;
      confidence += w.confidence;
    }
    return std::pair(unplaced, -confidence / double(span.count));
  };
  // What the first attempt gave, when it gave anything: kept unless the new one leaves fewer
  // words unplaced, or as many with a higher mean confidence.
  const auto firstWords = chart.words;
  const auto firstPhones = chart.phones;
  const WordFlags firstFlags = run.flags;
  const auto firstQuality = quality();
  auto restoreFirst = [&]() {
    chart.words = firstWords;
    chart.phones = firstPhones;
    run.flags = firstFlags;
  };
  clearSpan(run, span);
  try {
    std::size_t first = span.first;
    double from = span.startSec;
    for (std::size_t k = 0; k <= found.size(); ++k) {
      const std::size_t upTo = k < found.size() ? span.first + found[k].word : end;
      const double to = k < found.size() ? found[k].sec : span.endSec;
      SpanState piece{{first, upTo - first, from, to}, true};
      alignSpan(run, piece);
      first = upTo;
      from = to;
    }
  } catch (const InputError&) {
    if (failure) {
      rethrowFailure("aligning it again in pieces cut where recognised words match the script did not help either");
    }
    restoreFirst();
    return;
  }
  if (!failure && !(quality() < firstQuality)) {
    restoreFirst();
    return;
  }
  ++run.impl.stats.anchoredSpans;
  run.impl.stats.anchorCuts += found.size();
}

void refineWordEdges(AlignRun& run, const EdgeTracks& tracks) {
  refineSilenceEdges(tracks, defaultEdgeRules(), run.chart.words, run.chart.phones, run.flags.decoded);
  fitPhonesToWords(run.chart.words, run.chart.phones, run.flags.decoded);
}

void checkScriptCoversSpeech(const AlignRun& run) {
  const auto& edges = *run.edges;
  const auto& words = run.chart.words;
  // Speech outside every word, within the aligned range.
  std::size_t loud = 0, uncovered = 0, w = 0;
  for (std::size_t i = 0; i < edges.energyDb.size(); ++i) {
    const double t = edges.firstCentreSec + double(i) * edges.hopSec;
    if (t < run.rangeStart || t >= run.rangeEnd || edges.energyDb[i] <= edges.speechDb) continue;
    ++loud;
    while (w < words.size() && words[w].endSec + kCoverMarginSec < t) ++w;
    const bool covered = w < words.size() && words[w].startSec - kCoverMarginSec <= t;
    if (!covered) ++uncovered;
  }
  const double uncoveredSec = double(uncovered) * edges.hopSec;
  if (uncoveredSec >= kUncoveredMinSec && double(uncovered) >= kUncoveredShare * double(loud)) {
    const double loudSec = double(loud) * edges.hopSec;
    throw InputError("acoustic: " + run.src + ": the script is much shorter than the speech: " +
                     fmt(uncoveredSec, 1) + " of " + fmt(loudSec, 1) +
                     " s of speech lie outside its " + std::to_string(run.input.words.size()) +
                     " words; about " +
                     std::to_string(std::max(1L, std::lround(uncoveredSec / kTypicalWordSec))) +
                     " spoken words have no script word; check that the script is complete");
  }
}

namespace {

/// The squeezed-script error (AcousticOptions::squeezedErrorShare).
void checkSqueezed(const AlignRun& run) {
  const auto& chart = run.chart;
  const double sq = run.options.squeezedErrorShare;
  // A script longer than the recording holds: the decoder fits every word in anyway, its
  // phones at the model's minimum (few are flagged: each fits its frames well enough).
  std::size_t phones = 0, squeezed = 0;
  double spoken = 0.0;
  for (const auto& p : chart.phones) {
    // Words of the energy fallback count too: a chunk the decoder could not match at all is
    // where a script too long for the recording usually ends up.
    if (p.wordIndex < 0 || chart.words[std::size_t(p.wordIndex)].source == core::TimingSource::Locked) continue;
    ++phones;
    squeezed += p.endSec - p.startSec <= kSqueezedPhoneSec;
    spoken += p.endSec - p.startSec;
  }
  if (phones >= kSqueezedMinPhones && double(squeezed) >= sq * double(phones)) {
    throw ScriptFitError("acoustic: " + run.src + ": the script seems longer than the recording: " +
                     std::to_string(squeezed) + " of " + std::to_string(phones) +
                     " phones had to be squeezed to the shortest the model allows (" +
                     fmt(double(phones) / std::max(spoken, 1e-9), 1) +
                     " phones per second of speech; fast speech has about 15-20); check that "
                     "the recording is complete and that this is its script (if both are, "
                     "try --aligner energy)");
  }
}

}  // namespace

void flagAndCheckFit(AlignRun& run) {
  auto& chart = run.chart;
  const AcousticOptions& options = run.options;
  std::size_t aligned = 0, misfits = 0;
  std::vector<bool> misfit(chart.words.size(), false);
  for (std::size_t i = 0; i < chart.words.size(); ++i) {
    auto& w = chart.words[i];
    if (w.source == core::TimingSource::Locked) continue;
    const bool lowConfidence = w.confidence < options.flagBelowConfidence;
    if (lowConfidence) w.flagged = true;
    if (w.flagged) ++run.impl.stats.flaggedWords;
    // The script-mismatch share: a hesitation decoded as spoken noise says nothing either way
    // (spoken noise fits any speech), and a word flagged only for the unscripted speech beside
    // it fits the recording itself.
    if (run.flags.asSpokenNoise[i]) continue;
    ++aligned;
    misfit[i] = w.flagged && (lowConfidence || !run.flags.nextToUnscripted[i]);
    misfits += misfit[i];
  }
  const bool constrained = !run.input.locks.empty() || run.input.betweenLocks;
  if (!run.input.judgeFit) return;
  if (const double sq = options.squeezedErrorShare; sq > 0.0 && sq <= 1.0 && !constrained) checkSqueezed(run);
  const double share = options.mismatchErrorShare;
  if (share > 0.0 && share <= 1.0 &&
      aligned >= (constrained ? kMismatchMinWordsWithLocks : kMismatchMinWords) &&
      double(misfits) >= share * double(aligned)) {
    std::string first;
    std::size_t listed = 0;
    for (std::size_t i = 0; i < chart.words.size() && listed < kMismatchListed; ++i) {
      if (!misfit[i]) continue;
      const auto& w = chart.words[i];
      first += (listed++ ? ", '" : "'") + w.text + "' at " + fmt(w.startSec) + " s";
    }
    throw ScriptFitError("acoustic: " + run.src + ": the recording does not seem to match the script: " +
                     std::to_string(misfits) + " of " + std::to_string(aligned) +
                     " words do not fit the speech (" + first +
                     (misfits > listed ? ", ..." : "") +
                     "); check that this is the script of this recording (if it is, the speech "
                     "may be too noisy for the acoustic model: try --aligner energy)");
  }
}

}  // namespace detail

struct AcousticAligner::Impl : detail::AcousticDecoders {
  using AcousticDecoders::AcousticDecoders;
};

namespace {
/// Options checked before the model loads.
AcousticOptions validated(AcousticOptions o) {
  if (o.phonePassDownsample < 1) {
    throw InvalidArgument("acoustic: phonePassDownsample must be at least 1, got " +
                          std::to_string(o.phonePassDownsample));
  }
  if (o.threads < 1) {
    throw InvalidArgument("acoustic: threads must be at least 1, got " + std::to_string(o.threads));
  }
  if (o.wordPassDownsample < 1) {
    throw InvalidArgument("acoustic: wordPassDownsample must be at least 1, got " +
                          std::to_string(o.wordPassDownsample));
  }
  return o;
}
}  // namespace

AcousticAligner::AcousticAligner(AcousticOptions options)
    : options_(validated(std::move(options))), impl_(std::make_unique<Impl>(options_)) {}

AcousticAligner::~AcousticAligner() = default;

std::string AcousticAligner::name() const { return options_.name; }

AcousticStats AcousticAligner::lastStats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return impl_->stats;
}

bool AcousticAligner::modelInstalled(const std::filesystem::path& modelDir) {
  std::error_code ec;
  for (const char* f : {"mdef", "means", "variances", "transition_matrices"}) {
    if (!std::filesystem::is_regular_file(modelDir / f, ec)) return false;
  }
  return true;
}

core::TimingChart AcousticAligner::align(const AlignInput& input) const {
  const detail::CheckedInput checked = detail::checkAlignInput(input, "acoustic");
  const std::string& src = checked.src;
  const audio::Signal& signal = *input.signal;
  if (signal.sampleRateHz != audio::kAnalysisRateHz) {
    throw InvalidArgument("acoustic: " + src + ": signal at " +
                          std::to_string(signal.sampleRateHz) + " Hz, the model needs " +
                          std::to_string(audio::kAnalysisRateHz) + " Hz (use loadAudio)");
  }
  if (checked.rangeEndSec - checked.rangeStartSec <= 0.0) {
    throw InputError("acoustic: " + src + ": no audio in " + detail::fmt(checked.rangeStartSec) + "-" +
                     detail::fmt(checked.rangeEndSec) + " s to align " + std::to_string(input.words.size()) +
                     " words");
  }

  std::lock_guard<std::mutex> lock(mutex_);
  Impl& impl = *impl_;
  impl.stats = {};

  detail::AlignRun run{input, options_, impl, signal};
  run.src = src;
  run.duration = checked.durationSec;
  run.rangeStart = checked.rangeStartSec;
  run.rangeEnd = checked.rangeEndSec;
  run.plan = detail::planWords(input, options_, impl);
  run.chart.words.resize(input.words.size());
  run.flags = detail::WordFlags(input.words.size());
  for (std::size_t i = 0; i < input.words.size(); ++i) run.chart.words[i].text = input.words[i].text;

  const std::vector<detail::Span> spans = detail::spansBetweenLocks(run);
  // With more than one thread, the frame energy of the checks on another core while the
  // speech islands are found (each reads the whole signal).
  std::future<std::optional<detail::EdgeEnergy>> edges;
  if (options_.threads > 1) edges = std::async(std::launch::async, [&signal] { return detail::EdgeEnergy::of(signal); });
  run.islands = detail::speechIslands(signal);
  if (!spans.empty()) detail::checkSpeechInRange(run);
  run.cuts = detail::pauseCentres(run.islands);
  run.edges = edges.valid() ? edges.get() : detail::EdgeEnergy::of(signal);
  // Edge refinement's tracks, on a worker of the pieces that would otherwise wait.
  std::optional<detail::EdgeTracks> tracks;
  if (options_.refineEdges) {
    run.spareWork = [&tracks, &signal] { tracks = detail::EdgeTracks::of(signal, detail::defaultEdgeRules()); };
  }

  for (const detail::Span& span : spans) detail::alignSpanInPieces(run, span);

  if (run.spareWork) std::exchange(run.spareWork, nullptr)();
  if (tracks) detail::refineWordEdges(run, *tracks);
  if (run.edges && run.input.judgeFit) detail::checkScriptCoversSpeech(run);
  auto& chart = run.chart;
  std::sort(chart.phones.begin(), chart.phones.end(),
            [](const core::TimedPhone& a, const core::TimedPhone& b) {
              return a.startSec != b.startSec ? a.startSec < b.startSec : a.wordIndex < b.wordIndex;
            });
  if (run.edges) {
    impl.stats.unscriptedFlags +=
        flagUnscriptedSpeech(chart, *run.edges, run.rangeStart, run.rangeEnd, run.flags.nextToUnscripted);
  }
  detail::flagAndCheckFit(run);
  // Posterior means are not on the decoder's frame grid: round to what the files hold.
  core::roundTimesToMicrosecond(chart);
  return std::move(chart);
}

namespace {
/// The language of `code`, or nullptr when no language has that code (a caller asking about
/// French gets "not available", not an error).
const core::Language* knownLanguage(const std::string& code) {
  try {
    return &core::language(code);
  } catch (const InvalidArgument&) {
    return nullptr;
  }
}
}  // namespace

std::unique_ptr<Aligner> makeAcousticAligner(const AlignerConfig& config) {
  return makeAcousticAligner(config, AcousticOptions{});
}

std::unique_ptr<Aligner> makeAcousticAligner(const AlignerConfig& config, AcousticOptions o) {
  if (!config.acousticModel.empty()) o.modelDir = config.acousticModel;
  o.threads = config.threads;
  // language.tsv script_check no: a language through the English model (lang/<code>/phonemes.tsv)
  // fits the model's phones less well than English words do, so low scores are no sign of a
  // script that is not the recording's (Italian: 11 of 60 synthetic takes were rejected).
  if (const auto* lang = knownLanguage(config.language); lang && !lang->scriptCheck) {
    o.mismatchErrorShare = 0.0;
  }
  if (!o.fallback) {
    // The fallback's words get the acoustic aligner's own edge treatment (refineWordEdges
    // leaves them alone): its edge refinement stays off.
    EnergyAlignerOptions fallback;
    fallback.refineEdges = false;
    o.fallback = std::make_shared<EnergyAligner>(fallback);
  }
  return std::make_unique<AcousticAligner>(std::move(o));
}

bool acousticAvailable(const AlignerConfig& config) {
  // The English model serves every language whose phonemes are written as English ones
  // (language.tsv acoustic_model en; Italian through lang/it/phonemes.tsv).
  const auto* lang = knownLanguage(config.language);
  const bool english = lang && lang->acousticModel == "en";
  return english && AcousticAligner::modelInstalled(
                        config.acousticModel.empty() ? std::filesystem::path(SPEAKU2_DEFAULT_PS_MODEL)
                                                     : config.acousticModel);
}

}  // namespace speaku2::align

