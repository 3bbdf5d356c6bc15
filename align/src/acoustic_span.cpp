// One span of the acoustic aligner, chunk by chunk (acoustic_run.hpp): plan a chunk, decode
// it, or hand it to the fallback; keep the words before its tail and place them.
#include <algorithm>
#include <cmath>
#include <future>
#include <optional>
#include <string>
#include <vector>

#include "acoustic_run.hpp"
#include "speaku2/core/error.hpp"

namespace speaku2::align::detail {
namespace {

/// Short chunks (AcousticOptions::contextCmnBelowSec) decode with the cepstral mean of the
/// audio kCmnContextSec either side of them, when that adds at least kMinCmnContextSec, s.
constexpr double kCmnContextSec = 5.0;
constexpr double kMinCmnContextSec = 1.0;

/// The optional-word retry of a final chunk must find at least this share of its words.
constexpr double kMinFoundShare = 0.5;
/// A silence of the decoder's path this long (s) whose frames are mostly loud is suspicious.
constexpr double kSuspectSilenceSec = 0.4;
constexpr double kSuspectLoudFraction = 0.1;

/// A non-final chunk's prefix grammar offers this many times the expected words, plus a margin.
constexpr double kPrefixWordFactor = 2.0;
constexpr std::size_t kPrefixWordMargin = 10;
/// Words of a non-final chunk that end this close to its end are decoded again with the next
/// chunk (the decoder's choice of where a prefix stops is least reliable at the tail), s.
constexpr double kTailSec = 1.0;
/// Frames a phone takes at least: the model's HMMs have three emitting states, no skips.
constexpr std::size_t kMinPhoneFrames = 3;
/// A last chunk offered more than this many times the words the span's earlier chunks placed
/// per second of its length (plus kPrefixWordMargin) is not decoded.
constexpr double kOverloadFactor = 3.0;
/// The next chunk starts in the middle of a pause of the path at least this long (s) between
/// two words, when one ends at most kResumeBackSec before the last word kept by kTailSec.
constexpr double kResumePauseSec = 0.2;
constexpr double kResumeBackSec = 3.0;
/// A chunk after the first whose kept words (at least kLagMinWords) have a mean confidence
/// below this may lag the script: lost-place recovery is tried. Chunks that lagged in the long
/// takes of bench/long_takes.sh: 0.12-0.27; other chunks of the mfa_ files and those takes:
/// 0.46 and up (docs/dev/acoustic-aligner-experiments.md, Long takes).
constexpr double kLagMeanConfidence = 0.3;
constexpr std::size_t kLagMinWords = 8;
/// The en-us model's spoken-noise filler (+SPN+) as the decoder names it, and the shortest one
/// that flags its neighbours.
constexpr const char* kSpokenNoiseWord = "[SPEECH]";
constexpr double kSpokenNoiseMinSec = 0.2;

/// PocketSphinx's default -fillprob.
constexpr double kPsDefaultFillProb = 1e-8;

/// Silence kept before the first and after the last speech island of a span, and how much more
/// there must be before any is cut off.
constexpr double kEdgeSilenceKeepSec = 1.0;
constexpr double kEdgeSilenceTrimMinSec = 1.0;

/// JSGF of words[first, first+count): exact sequence, or (prefix) any non-empty prefix.
std::string wordGrammar(const std::vector<WordPlan>& words, std::size_t first, std::size_t count,
                        bool prefix) {
  std::string g = "#JSGF V1.0;\ngrammar align;\npublic <utt> =";
  for (std::size_t i = 0; i < count; ++i) {
    g += (prefix && i > 0) ? " [" : " ";
    g += words[first + i].name;
  }
  if (prefix) g += std::string(count > 0 ? count - 1 : 0, ']');
  return g + ";\n";
}

/// True when a filler segment between two words of the path is long and mostly loud.
bool silenceOverSpeech(const std::vector<PsSegment>& segs, double chunkStartSec,
                       const detail::EdgeEnergy& e) {
  std::size_t firstWord = segs.size(), lastWord = 0;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    if (segs[i].filler()) continue;
    firstWord = std::min(firstWord, i);
    lastWord = i;
  }
  for (std::size_t i = firstWord + 1; i < lastWord && i < segs.size(); ++i) {
    const auto& s = segs[i];
    if (!s.filler()) continue;
    const double a = chunkStartSec + s.startFrame * kPsFrameSec;
    const double b = chunkStartSec + (s.endFrame + 1) * kPsFrameSec;
    if (b - a >= kSuspectSilenceSec && e.loudFraction(a, b) >= kSuspectLoudFraction) return true;
  }
  return false;
}

/// Matches the decoder's words against words[first...]; nullopt-like empty result when the
/// path is not the expected (prefix of the) sequence.
std::vector<DecodedWord> matchWords(const std::vector<PsSegment>& segs,
                                    const std::vector<WordPlan>& words, std::size_t first,
                                    std::size_t count, bool prefix, bool* ok) {
  std::vector<DecodedWord> out;
  *ok = false;
  for (const auto& s : segs) {
    if (s.filler()) continue;
    if (out.size() >= count) return {};
    int variant = 0;
    if (baseName(s.word, &variant) != words[first + out.size()].name) return {};
    out.push_back({variant, s, out.size()});
  }
  *ok = prefix ? !out.empty() : out.size() == count;
  return out;
}

/// JSGF of words[first, first+count), every word optional: the words the recording does not
/// contain (a skipped line, a word the actor dropped) are left out of the path.
std::string optionalGrammar(const std::vector<WordPlan>& words, std::size_t first, std::size_t count) {
  std::string g = "#JSGF V1.0;\ngrammar align;\npublic <utt> =";
  for (std::size_t i = 0; i < count; ++i) g += " [" + words[first + i].name + "]";
  return g + ";\n";
}

/// Matches the path of optionalGrammar(): the decoded words, in order, as a subsequence of the
/// offered ones. Empty when the path is not such a subsequence.
std::vector<DecodedWord> matchSubsequence(const std::vector<PsSegment>& segs,
                                          const std::vector<WordPlan>& words, std::size_t first,
                                          std::size_t count) {
  std::vector<DecodedWord> out;
  std::size_t at = 0;
  for (const auto& s : segs) {
    if (s.filler()) continue;
    int variant = 0;
    const std::string base = baseName(s.word, &variant);
    while (at < count && words[first + at].name != base) ++at;
    if (at == count) return {};
    out.push_back({variant, s, at++});
  }
  return out;
}

}  // namespace

/// Flags the words on both sides of a spoken-noise filler of at least kSpokenNoiseMinSec in
/// the accepted path (speech the script lacks: an unscripted "um", an ad-lib); `got` are the
/// path's kept words of chart.words[first...]. A filler after the last kept word of a chunk
/// that is not the last is left to the next chunk, which decodes that audio again. Locked
/// words stay as they are. Returns how many words it flagged.
std::size_t flagSpokenNoise(core::TimingChart& chart, const std::vector<PsSegment>& segs,
                            const std::vector<DecodedWord>& got, std::size_t first, bool lastChunk,
                            std::vector<bool>& nextToUnscripted) {
  if (got.empty()) return 0;
  std::size_t flagged = 0;
  auto flag = [&](std::size_t i) {
    auto& w = chart.words[i];
    if (w.source == core::TimingSource::Locked || w.flagged) return;
    w.flagged = true;
    nextToUnscripted[i] = true;
    ++flagged;
  };
  for (const auto& s : segs) {
    if (s.word != kSpokenNoiseWord || (s.endFrame - s.startFrame + 1) * kPsFrameSec < kSpokenNoiseMinSec)
      continue;
    std::size_t after = 0;  // first kept word after the filler
    while (after < got.size() && got[after].seg.startFrame <= s.endFrame) ++after;
    if (after == got.size() && !lastChunk) continue;
    if (after < got.size()) flag(first + got[after].offset);
    if (after > 0) {
      flag(first + got[after - 1].offset);
    } else if (first > 0) {
      flag(first - 1);  // the chunk starts where the word before it ended
    }
  }
  return flagged;
}

void checkSpanHasAudio(const AlignRun& run, const Span& span) {
  if (span.endSec - span.startSec < kPsFrameSec * 3) {
    throw InputError("acoustic: " + run.src + ": " + std::to_string(span.count) + " words (from '" +
                     run.input.words[span.first].text + "') have no audio between " +
                     fmt(span.startSec, 3) + " and " + fmt(span.endSec, 3) +
                     " s; check the locked words");
  }
}

void trimEdgeSilence(const std::vector<SpeechIsland>& islands, Span& span) {
  // Long silence before the first or after the last speech island of the span is not
  // decoded: it holds no word, and a batch cepstral mean over it is the silence's, not the
  // speech's (20 s of digital silence each side of LJ001-0002: boundaries 39 ms off on average
  // and up to 122 ms, against 29 and 75 ms trimmed; the decoder also had 40 s of frames more).
  // Keeping 0.5 s instead of 1 s changed mfa_ (40.4 -> 40.6 ms); 1 s leaves every dev file's
  // alignment as it was.
  double speechStart = -1.0, speechEnd = -1.0;
  for (const auto& isl : islands) {
    if (isl.endSec <= span.startSec || isl.startSec >= span.endSec) continue;
    if (speechStart < 0) speechStart = isl.startSec;
    speechEnd = isl.endSec;
  }
  if (speechStart >= 0) {
    constexpr double kCut = kEdgeSilenceKeepSec + kEdgeSilenceTrimMinSec;
    if (speechStart - span.startSec > kCut) span.startSec = speechStart - kEdgeSilenceKeepSec;
    if (span.endSec - speechEnd > kCut) span.endSec = speechEnd + kEdgeSilenceKeepSec;
  }
}

ChunkPlan planChunk(AlignRun& run, const SpanState& st) {
  const AcousticOptions& options = run.options;
  const Span& span = st.span;
  const std::size_t next = st.next;
  ChunkPlan cp;
  auto& ch = cp.ch;
  ch = {st.chunkStart, nextChunkEnd(run.cuts, st.chunkStart, span.endSec, options.chunkTargetSec,
                                    options.chunkMaxSec)};
  cp.last = ch.endSec >= span.endSec;
  cp.remaining = st.end() - next;
  const double rest = span.endSec - ch.startSec;
  cp.expected = double(cp.remaining) * (ch.endSec - ch.startSec) / rest;
  cp.offer = cp.last ? cp.remaining
                     : std::min(cp.remaining,
                                static_cast<std::size_t>(std::ceil(cp.expected * kPrefixWordFactor)) +
                                    kPrefixWordMargin);
  cp.prefix = !cp.last && cp.offer > 1;
  cp.pcm = toPcm(run.signal, ch.startSec, ch.endSec);
  // A short chunk (the span between two corrected words, the tail of a long recording)
  // has too few frames for a cepstral mean of its own: the mean of the audio around it
  // is used instead.
  if (ch.endSec - ch.startSec < options.contextCmnBelowSec) {
    const double a = std::max(0.0, ch.startSec - kCmnContextSec);
    const double b = std::min(run.duration, ch.endSec + kCmnContextSec);
    if ((b - a) - (ch.endSec - ch.startSec) >= kMinCmnContextSec) {
      cp.cmnPrior = run.impl.decoder.cepstralMean(toPcm(run.signal, a, b));
    }
  }
  cp.grammar = wordGrammar(run.plan, next, cp.offer, cp.prefix);
  // Fillers for unscripted speech, unless the script spells a hesitation among these
  // words: then that is the word to place, and a filler beside it would take its frames.
  cp.fillProb = options.unscriptedFillProb > 0 ? options.unscriptedFillProb : kPsDefaultFillProb;
  for (std::size_t i = next; i < next + cp.offer && cp.fillProb != kPsDefaultFillProb; ++i) {
    if (run.plan[i].hesitation) cp.fillProb = kPsDefaultFillProb;
  }
  const std::size_t chunk = run.chunkCounter++;
  cp.forced = std::find(options.forceFailChunks.begin(), options.forceFailChunks.end(), chunk) !=
              options.forceFailChunks.end();
  ++run.impl.stats.chunks;
  // A last chunk offered more words than its frames can hold (every phone takes at least
  // three 10 ms frames), or many times the words the span's earlier chunks placed per
  // second, is a place lost earlier or a script longer than the recording: the decodes
  // are skipped (the fallback and lost-place recovery take it from there). They would
  // fill the search's tables: 190 words left to a 12 s last chunk of a 4-minute take made
  // the every-word-optional retry take 1.4 GB and 26 s of CPU.
  std::size_t minFrames = 0;
  for (std::size_t i = next; i < next + cp.offer && cp.last; ++i) {
    std::size_t shortest = run.plan[i].prons.front().size();
    for (const auto& pr : run.plan[i].prons) shortest = std::min(shortest, pr.size());
    minFrames += kMinPhoneFrames * shortest;
  }
  const double chunkSec = ch.endSec - ch.startSec;
  const double placedPerSec =
      st.kept > 0 ? double(next - span.first) / std::max(ch.startSec - span.startSec, 1.0) : 0.0;
  cp.cannotFit = cp.last && (double(minFrames) * kPsFrameSec > chunkSec ||
                             (st.kept > 0 && double(cp.remaining) > kOverloadFactor * placedPerSec * chunkSec +
                                                                         double(kPrefixWordMargin)));
  run.impl.stats.overloadedChunks += cp.cannotFit;
  return cp;
}

namespace {

/// A decode of the strict retry: its path and scores.
struct StrictDecode {
  std::vector<PsSegment> segs;
  PsScores scores;
};

/// The senone table of a chunk (AcousticOptions::scoreSenones): the top Gaussians of every
/// codebook on every frame, scored once; every decode of the chunk mixes from it the senones
/// its search has active on each frame (PsDecoder::decodeFrames) instead of scoring the frames
/// again, and so finds the path and the scores a decode of the audio finds (the confidences,
/// the flags, the script-mismatch check and the phone path read those).
struct ChunkTable {
  SenoneTable table;
  const SenoneScorer* scorer = nullptr;
};

/// One grammar decode of a chunk: from its senone table when there is one, else from audio.
std::vector<PsSegment> decodeWith(PsDecoder& dec, const std::string& grammar, const ChunkPlan& cp,
                                  const ChunkTable* table) {
  if (!table) return dec.decode(grammar, cp.pcm, cp.prior());
  // Mixed over the decoder's own -topn (the word pass's first decoder takes 3, the table keeps
  // each codebook's best 4, best first).
  const int topn = dec.topn();
  return dec.decodeFrames(grammar, table->table.frames,
                          [table, topn](int t, const std::uint16_t* ids, std::size_t n, std::int16_t* out) {
                            table->scorer->frameScores(table->table, t, ids, n, out, topn);
                          });
}

/// The scores of the decode just run: the decoder's own, or none yet with a table (taken
/// from the accepted decoder once the path is accepted).
PsScores scoresOf(PsDecoder& dec, const ChunkTable* table) { return table ? PsScores{} : dec.takeScores(); }

/// The strict retry of a chunk (rarer silence between words): it decodes the chunk's own
/// grammar whichever attempt matched, so it may run before that is known.
StrictDecode decodeStrict(PsDecoder& strict, const ChunkPlan& cp, const ChunkTable* table) {
  StrictDecode r;
  r.segs = decodeWith(strict, cp.grammar, cp, table);
  r.scores = scoresOf(strict, table);
  return r;
}

}  // namespace

std::vector<int> reachableSenones(const PsModel& model, const std::vector<WordPlan>& words, std::size_t first,
                                  std::size_t count, bool anyOrder) {
  std::vector<char> mark(std::size_t(model.senoneCount()), 0);
  model.markFillerSenones(mark);
  auto edgePhones = [&](std::size_t i, bool last) {
    std::vector<int> out = {model.silence()};
    if (anyOrder) {
      out = {-1};
    } else if (i >= first && i < first + count) {
      for (const auto& pron : words[i].prons) out.push_back(model.ciPhone(last ? pron.back() : pron.front()));
    }
    return out;
  };
  for (std::size_t i = first; i < first + count; ++i) {
    const std::vector<int> before = edgePhones(i - 1, true);  // i - 1 wraps below first: silence only
    const std::vector<int> after = edgePhones(i + 1, false);
    for (const auto& pron : words[i].prons) {
      std::vector<int> ph;
      for (const auto& p : pron) ph.push_back(model.ciPhone(p));
      const int n = int(ph.size());
      for (int k = 0; k < n; ++k) {
        const int b = ph[std::size_t(k)];
        const std::vector<int> ls = k > 0 ? std::vector<int>{ph[std::size_t(k - 1)]} : before;
        std::vector<int> rs = k + 1 < n ? std::vector<int>{ph[std::size_t(k + 1)]} : after;
        if (n == 1) rs.push_back(model.silence());  // a one-phone word is scored as if before silence
        // The positions the grammar search may give the phone (a one-phone word as a word
        // start too, fsg_lextree.c).
        std::vector<WordPos> poss = {k == 0 ? WordPos::Begin : k + 1 == n ? WordPos::End : WordPos::Internal};
        if (n == 1) poss = {WordPos::Single, WordPos::Begin, WordPos::End};
        for (int l : ls)
          for (int r : rs)
            for (auto pos : poss) model.markSenones(b, l, r, pos, mark);
      }
    }
  }
  std::vector<int> ids;
  for (std::size_t s = 0; s < mark.size(); ++s)
    if (mark[s]) ids.push_back(int(s));
  return ids;
}

ChunkDecode decodeChunk(AlignRun& run, const ChunkPlan& cp, std::size_t next) {
  auto& impl = run.impl;
  const auto& plan = run.plan;
  const std::size_t offer = cp.offer;
  const std::vector<float>* prior = cp.prior();
  // With AcousticOptions::threads > 1 the strict retry is decoded on another core while the
  // word pass's decoder runs, and used only if the accepted path asks for it: the same decode
  // of the same input on a decoder of its own, so the result is the one-thread result
  // (AcousticAlignerThreads tests). It costs a strict decode per chunk that needs none.
  // The chunk's senone table, scored once for all its decodes (AcousticOptions::scoreSenones).
  std::optional<ChunkTable> chunkTable;
  if (run.options.scoreSenones && impl.decoder.tracksActiveSenones() && !cp.forced && !cp.cannotFit) {
    auto f = impl.decoder.features(cp.pcm, prior);
    chunkTable.emplace();
    chunkTable->scorer = &impl.senoneScorer(run.options);
    chunkTable->table = chunkTable->scorer->score(PsFeatures{f.frames, f.dims, std::move(f.value)}, {});
  }
  const ChunkTable* table = chunkTable ? &*chunkTable : nullptr;
  std::future<StrictDecode> early;
  if (run.options.threads > 1 && run.edges && !cp.forced && !cp.cannotFit) {
    auto& strict = impl.strictDecoder(run.options);
    for (std::size_t i = next; i < next + offer; ++i) addToDecoder(strict, plan[i]);
    strict.setFillerProb(cp.fillProb);
    early = std::async(std::launch::async, [&strict, &cp, table] { return decodeStrict(strict, cp, table); });
  }
  PsDecoder* accepted = nullptr;  // the decoder whose path was accepted (its -silprob)
  ChunkDecode d;
  bool& ok = d.ok;
  auto& got = d.got;
  std::vector<PsSegment> segs;  // the last grammar decode's path (the strict check reads it)
  if (!cp.forced && !cp.cannotFit) {
    impl.decoder.setFillerProb(cp.fillProb);
    segs = decodeWith(impl.decoder, cp.grammar, cp, table);
    d.scores = scoresOf(impl.decoder, table);
    got = matchWords(segs, plan, next, offer, cp.prefix, &ok);
    d.pathSegs = segs;
    if (ok) {
      d.winner = ChunkAttempt::Default;
      accepted = &impl.decoder;
    }
  }
  if (!ok) {
    ++impl.stats.retriedChunks;
    auto& wide = impl.wideDecoder(run.options);
    for (std::size_t i = next; i < next + offer; ++i) addToDecoder(wide, plan[i]);
    wide.setFillerProb(cp.fillProb);
    if (!cp.forced && !cp.cannotFit) {
      segs = decodeWith(wide, cp.grammar, cp, table);
      d.scores = scoresOf(wide, table);
      got = matchWords(segs, plan, next, offer, cp.prefix, &ok);
      d.pathSegs = segs;
      if (ok) {
        d.winner = ChunkAttempt::Wide;
        accepted = &wide;
      }
    }
  }
  if (!ok && !cp.forced && !cp.cannotFit) {
    // Every word optional: finds the words the recording does not say. Accepted when most
    // of the offered (last chunk) or at least one (prefix) word is found.
    auto& wide = impl.wideDecoder(run.options);
    wide.setFillerProb(cp.fillProb);
    d.pathSegs = decodeWith(wide, optionalGrammar(plan, next, offer), cp, table);
    got = matchSubsequence(d.pathSegs, plan, next, offer);
    d.scores = scoresOf(wide, table);
    const std::size_t need =
        cp.last ? std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(kMinFoundShare * double(offer))))
                : 1;
    ok = got.size() >= need;
    if (ok) {
      ++impl.stats.optionalChunks;
      d.optionalUsed = true;
      d.winner = ChunkAttempt::Optional;
      accepted = &wide;
    } else {
      got.clear();
    }
  }
  if (ok && run.edges && silenceOverSpeech(segs, cp.ch.startSec, *run.edges)) {
    // The path hides speech in a silence between words (seen on hoarse, quiet speech:
    // mfa_cold_corpus loses 2 s of words that way). Decode again with silence between
    // words made rarer; keep that path if it matches.
    ++impl.stats.strictChunks;
    StrictDecode sd;
    if (early.valid()) {
      sd = early.get();
    } else {
      auto& strict = impl.strictDecoder(run.options);
      for (std::size_t i = next; i < next + offer; ++i) addToDecoder(strict, plan[i]);
      strict.setFillerProb(cp.fillProb);
      sd = decodeStrict(strict, cp, table);
    }
    bool strictOk = false;
    auto strictGot = matchWords(sd.segs, plan, next, offer, cp.prefix, &strictOk);
    if (strictOk) {
      d.pathSegs = std::move(sd.segs);
      got = std::move(strictGot);
      d.scores = std::move(sd.scores);
      d.winner = ChunkAttempt::Strict;
      accepted = &impl.strictDecoder(run.options);
    }
  }
  // With a table, the phones are aligned on the scores the accepted decode's search computed
  // (what its senone log would hold).
  if (ok && table && accepted && run.options.phones && run.options.phonesFromWordScores) {
    d.scores = accepted->activeScores();
  }
  // Not needed: waited for (the decoder is used again), its result and any error dropped, as
  // one thread would not have decoded it.
  if (early.valid()) early.wait();
  return d;
}

std::size_t fallBackChunk(AlignRun& run, SpanState& st, const ChunkPlan& cp) {
  // Fallback for this chunk only: the energy aligner on the chunk's range, with the
  // words the chunk is expected to hold. (The failed paths' scores say nothing about
  // where those words are: their phones get a decode of their own.)
  const AlignInput& input = run.input;
  const AcousticOptions& options = run.options;
  const auto& ch = cp.ch;
  const std::size_t next = st.next;
  const std::size_t take =
      cp.last ? cp.remaining
              : std::clamp<std::size_t>(static_cast<std::size_t>(std::lround(cp.expected)), 1, cp.remaining);
  if (!options.fallback) {
    throw InputError("acoustic: " + run.src + ": " + fmt(ch.startSec) + "-" + fmt(ch.endSec) +
                     " s: the recording does not match the script there (words " +
                     std::to_string(next + 1) + "-" + std::to_string(next + take) +
                     ", from '" + input.words[next].text +
                     "'); check the script or use --aligner energy");
  }
  ++run.impl.stats.fallbackChunks;
  st.lateTrouble = st.lateTrouble || st.kept > 0;
  AlignInput sub;
  sub.signal = input.signal;
  sub.sourceName = input.sourceName;
  sub.rangeStartSec = ch.startSec;
  sub.rangeEndSec = ch.endSec;
  sub.words.assign(input.words.begin() + long(next), input.words.begin() + long(next + take));
  sub.pronunciations.assign(input.pronunciations.begin() + long(next),
                            input.pronunciations.begin() + long(next + take));
  core::TimingChart fb;
  try {
    fb = options.fallback->align(sub);
  } catch (const InputError& e) {
    // After earlier chunks, a script that fits nowhere here is as likely a place lost
    // earlier (a prefix chunk that stopped short on quiet, hoarse speech leaves its words
    // to this one) as a script longer than the recording: the message says both. It does
    // not suggest --aligner energy: on long takes of such speech it is 7-14 s off
    // (bench/long_takes.sh), worse than a failure with a place to look.
    const std::string earlier =
        next > st.span.first
            ? "; if the script is right, the aligner may have lost its place before " +
                  fmt(ch.startSec) + " s (quiet or hoarse speech): listen there, lock a "
                  "few words with sync --corrections, or cut the recording there into two "
                  "takes with their own scripts"
            : "";
    throw InputError("acoustic: " + run.src + ": " + fmt(ch.startSec) + "-" + fmt(ch.endSec) +
                     " s: the decoder could not match words " + std::to_string(next + 1) +
                     "-" + std::to_string(next + take) + " (from '" + input.words[next].text +
                     "') and the energy fallback failed too: " + e.what() + earlier);
  }
  auto& chart = run.chart;
  for (std::size_t k = 0; k < take && k < fb.words.size(); ++k) {
    auto& w = chart.words[next + k];
    w.startSec = fb.words[k].startSec;
    w.endSec = fb.words[k].endSec;
    w.confidence = std::min(fb.words[k].confidence, 0.5);
    w.source = core::TimingSource::Fallback;
    w.flagged = fb.words[k].flagged;
  }
  for (auto p : fb.phones) {
    if (p.wordIndex >= 0) p.wordIndex += int(next);
    chart.phones.push_back(p);
  }
  return take;
}

double trimChunkTail(std::vector<DecodedWord>& got, const TimeSpan& ch) {
  double resumeSec = -1.0;
  // Keep the words that end before the chunk's tail (at least one); the rest go again.
  std::size_t keep = got.size();
  while (keep > 1 && ch.startSec + (got[keep - 1].seg.endFrame + 1) * kPsFrameSec > ch.endSec - kTailSec)
    --keep;
  // Stop at a pause between two of the path's words when one lies shortly before: the
  // next chunk then starts in silence. At a word's end it starts wherever this path
  // put that end, and a last word stretched over the start of the next one leaves the
  // next chunk without it (which lost the place in long takes of hard speech).
  const int keepEnd = got[keep - 1].seg.endFrame;
  for (std::size_t k = keep; k >= 1 && k < got.size(); --k) {
    if (keepEnd - got[k - 1].seg.endFrame > int(kResumeBackSec / kPsFrameSec)) break;
    const int gap = got[k].seg.startFrame - got[k - 1].seg.endFrame - 1;
    if (gap >= int(std::lround(kResumePauseSec / kPsFrameSec))) {
      keep = k;
      resumeSec = ch.startSec + (got[k - 1].seg.endFrame + 1 + 0.5 * gap) * kPsFrameSec;
      break;
    }
  }
  got.resize(keep);
  return resumeSec;
}

void placeWords(AlignRun& run, std::size_t next, const TimeSpan& ch, const std::vector<DecodedWord>& got) {
  // Word times from the decoder's frames (10 ms): segment [sf, ef] covers
  // [sf·10 ms, (ef+1)·10 ms) of the chunk.
  const double offsetSec = run.options.boundaryOffsetSec;
  for (std::size_t k = 0; k < got.size(); ++k) {
    const std::size_t wi = next + got[k].offset;
    auto& w = run.chart.words[wi];
    const auto& s = got[k].seg;
    w.startSec = std::min(ch.endSec, ch.startSec + s.startFrame * kPsFrameSec + offsetSec);
    w.endSec = std::min(ch.endSec, ch.startSec + (s.endFrame + 1) * kPsFrameSec + offsetSec);
    w.confidence = confidenceFromScore(s.acousticLn, s.endFrame - s.startFrame + 1);
    w.source = core::TimingSource::Acoustic;
    run.flags.chosenVariant[wi] = got[k].variant;
    const auto& prs = run.plan[wi].prons;
    run.flags.asSpokenNoise[wi] =
        std::size_t(got[k].variant) < prs.size() && isSpokenNoise(prs[std::size_t(got[k].variant)]);
    run.flags.decoded[wi] = true;
  }
}

bool hardlyFits(const core::TimingChart& chart, std::size_t next, const std::vector<DecodedWord>& got) {
  if (got.size() < kLagMinWords) return false;
  double sum = 0.0;
  for (const auto& g : got) sum += chart.words[next + g.offset].confidence;
  return sum < kLagMeanConfidence * double(got.size());
}

void placeLeftOut(AlignRun& run, const SpanState& st, const TimeSpan& ch,
                  const std::vector<DecodedWord>& got, std::size_t consumed) {
  // Not in the recording: zero length at the end of the word before, flagged, confidence 0.
  auto& words = run.chart.words;
  const std::size_t next = st.next;
  std::size_t k = 0;
  for (std::size_t o = 0; o < consumed; ++o) {
    if (k < got.size() && got[k].offset == o) {
      ++k;
      continue;
    }
    auto& w = words[next + o];
    const double at = o == 0 ? (next > st.span.first ? words[next - 1].endSec : ch.startSec)
                             : words[next + o - 1].endSec;
    w.startSec = w.endSec = at;
    w.confidence = 0.0;
    w.flagged = true;
    w.source = core::TimingSource::Acoustic;
  }
}

void alignSpan(AlignRun& run, SpanState& st) {
  st.kept = 0;
  st.lateTrouble = false;
  checkSpanHasAudio(run, st.span);
  trimEdgeSilence(run.islands, st.span);
  // Chunks are planned as we go: a non-final chunk keeps only the words that end well
  // before its end, and the next chunk starts where the last kept word ends, so a decoder
  // that stopped early or late at a chunk's tail corrects itself in the next chunk.
  st.next = st.span.first;
  st.chunkStart = st.span.startSec;
  while (st.next < st.end()) {
    const ChunkPlan cp = planChunk(run, st);
    ChunkDecode d = decodeChunk(run, cp, st.next);
    if (d.optionalUsed) st.lateTrouble = st.lateTrouble || st.kept > 0;
    if (!d.ok) {
      st.next += fallBackChunk(run, st, cp);
      st.chunkStart = cp.ch.endSec;
      continue;
    }
    // Where the next chunk starts, when not at the last kept word's end.
    const double resumeSec = cp.last ? -1.0 : trimChunkTail(d.got, cp.ch);
    const std::size_t consumed = cp.last && st.piece ? cp.remaining : d.got.back().offset + 1;
    placeWords(run, st.next, cp.ch, d.got);
    // A later chunk whose words hardly fit their frames: its words may lag their audio.
    if (st.kept > 0 && hardlyFits(run.chart, st.next, d.got)) st.lateTrouble = true;
    run.impl.stats.unscriptedFlags +=
        flagSpokenNoise(run.chart, d.pathSegs, d.got, st.next, cp.last, run.flags.nextToUnscripted);
    // Words the path left out (optional-word retry) are placed again after the phones, which
    // may move the end of the word before.
    placeLeftOut(run, st, cp.ch, d.got, consumed);
    if (run.options.phones) {
      alignChunkPhones(run, cp.ch, cp.prior(), st.next, d.got, d.scores);
      placeLeftOut(run, st, cp.ch, d.got, consumed);
    }
    st.next += consumed;
    ++st.kept;
    st.chunkStart = cp.last ? st.span.endSec : resumeSec >= 0 ? resumeSec : run.chart.words[st.next - 1].endSec;
    if (cp.last) break;
  }
  if (st.next < st.end()) {
    throw InputError("acoustic: " + run.src + ": " + std::to_string(st.end() - st.next) +
                     " words (from '" + run.input.words[st.next].text +
                     "') could not be placed before " + fmt(st.span.endSec) +
                     " s; the script seems longer than the recording");
  }
}

}  // namespace speaku2::align::detail
