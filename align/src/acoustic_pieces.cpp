// Long spans of the acoustic aligner in independent pieces (acoustic_run.hpp,
// alignSpanInPieces): cut where recognition pins the script to the audio near a pause every
// AcousticOptions::pieceSec, then each piece aligned on its own, on as many cores as
// AcousticOptions::threads allows. Every step depends on the audio and the script only, so
// the chart is the same for any thread count (docs/dev/energy-aligner-speed.md, `--threads 2`
// on long takes).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <thread>
#include <vector>

#include "acoustic_anchors.hpp"
#include "acoustic_run.hpp"

namespace speaku2::align::detail {
namespace {

/// A piece boundary is looked for at a gap between speech islands at least this long, s (a
/// sentence or clause break, where no word is likely to be split).
constexpr double kAnchorGapSec = 0.3;
/// Recognition around each such gap: this much audio either side of it, s. 3 s hold 6-10
/// words, enough for a run of kPieceCutRun recognised right (the dev takes' recognition gets
/// 70-90% of script words); each second recognised costs about 0.05 s of CPU, so 5 s (every
/// cut of the 12-minute take the same) cost 2 s more there.
constexpr double kAnchorWindowSec = 3.0;
/// Words running that recognition must get right for a cut (lost-place recovery needs 3;
/// a piece boundary is never checked against a first attempt, so one more).
constexpr std::size_t kPieceCutRun = 4;
/// The script searched for an anchor's words: the words expected before it (the span's words
/// in proportion to the speech before it) plus or minus this share of the span's words, and
/// at least kMinSearchWords. On the 12-minute take of bench/speed.sh (TAKES=long) that
/// estimate is within 7 words of the aligned split at every minute; narrow, because a script
/// that repeats itself (the same line said in several takes) must not be matched at another
/// copy. Within the range, a cut whose kPieceCutRun words occur twice is not taken.
constexpr double kSearchShare = 0.05;
constexpr std::size_t kMinSearchWords = 60;
/// Spans up to this many times AcousticOptions::pieceSec stay one piece (today's chunk loop).
constexpr double kPieceMinMultiple = 1.5;

/// Centres of gaps of at least kAnchorGapSec between speech islands nearest span.startSec +
/// k * pieceSec, each at least pieceSec / 2 after the one before and before the span's end.
std::vector<double> pieceAnchors(const std::vector<SpeechIsland>& islands, const Span& span, double pieceSec) {
  std::vector<double> gaps;
  for (std::size_t i = 1; i < islands.size(); ++i) {
    const double a = islands[i - 1].endSec, b = islands[i].startSec;
    const double c = 0.5 * (a + b);
    if (b - a >= kAnchorGapSec && c > span.startSec && c < span.endSec) gaps.push_back(c);
  }
  std::vector<double> anchors;
  double last = span.startSec;
  for (double target = span.startSec + pieceSec; span.endSec - target >= 0.5 * pieceSec; target += pieceSec) {
    double best = -1.0;
    for (double g : gaps) {
      if (g - last < 0.5 * pieceSec || span.endSec - g < 0.5 * pieceSec) continue;
      if (best < 0 || std::fabs(g - target) < std::fabs(best - target)) best = g;
    }
    if (best < 0 || (!anchors.empty() && best <= anchors.back())) continue;
    anchors.push_back(best);
    last = best;
  }
  return anchors;
}

/// Speech-island time in [a, b), s.
double speechSec(const std::vector<SpeechIsland>& islands, double a, double b) {
  double s = 0.0;
  for (const auto& isl : islands) s += std::max(0.0, std::min(b, isl.endSec) - std::max(a, isl.startSec));
  return s;
}

bool inPause(const std::vector<SpeechIsland>& islands, double sec) {
  return std::none_of(islands.begin(), islands.end(),
                      [&](const SpeechIsland& isl) { return isl.startSec <= sec && sec < isl.endSec; });
}

/// The cut near `anchorSec`: the window around it recognised with a language model of the
/// words expected there, and of anchorCuts' cuts the nearest one in a pause (else the nearest).
/// No cut: word 0.
AnchorCut cutNear(AlignRun& run, const Span& span, double anchorSec) {
  const double total = speechSec(run.islands, span.startSec, span.endSec);
  const double before = speechSec(run.islands, span.startSec, anchorSec);
  const double expected = total > 0 ? double(span.count) * before / total : 0.0;
  const double reach = std::max(double(kMinSearchWords), kSearchShare * double(span.count));
  const auto lo = std::size_t(std::clamp(expected - reach, 0.0, double(span.count)));
  const auto hi = std::size_t(std::clamp(expected + reach, 0.0, double(span.count)));
  if (hi <= lo) return {};
  auto& rec = run.impl.recogniserDecoder(run.options);
  std::vector<std::string> names;
  for (std::size_t i = span.first + lo; i < span.first + hi; ++i) {
    names.push_back(run.plan[i].name);
    addToDecoder(rec, run.plan[i]);
  }
  const double a = std::max(span.startSec, anchorSec - kAnchorWindowSec);
  const double b = std::min(span.endSec, anchorSec + kAnchorWindowSec);
  std::vector<RecognisedWord> heard;
  for (const auto& seg : rec.recognise(scriptLanguageModel(names), toPcm(run.signal, a, b))) {
    if (seg.filler()) continue;
    int variant = 0;
    heard.push_back({baseName(seg.word, &variant), a + seg.startFrame * kPsFrameSec + run.options.boundaryOffsetSec,
                     a + (seg.endFrame + 1) * kPsFrameSec + run.options.boundaryOffsetSec});
  }
  // The words of a cut occur nowhere else in the range (a repeated line could be matched at
  // the wrong copy).
  auto unique = [&](std::size_t at) {
    if (at + kPieceCutRun > names.size()) return false;
    for (std::size_t j = 0; j + kPieceCutRun <= names.size(); ++j) {
      if (j != at && std::equal(names.begin() + long(j), names.begin() + long(j + kPieceCutRun),
                                names.begin() + long(at)))
        return false;
    }
    return true;
  };
  AnchorCut best;
  bool bestInPause = false;
  for (const AnchorCut& c : anchorCuts(heard, names, kPieceCutRun, 0.0, a, b)) {
    if (!unique(c.word)) continue;
    const bool pause = inPause(run.islands, c.sec);
    const bool better = best.word == 0 || (pause && !bestInPause) ||
                        (pause == bestInPause && std::fabs(c.sec - anchorSec) < std::fabs(best.sec - anchorSec));
    if (better) best = {span.first + lo + c.word, c.sec}, bestInPause = pause;
  }
  return best;
}

/// Runs task(t, worker) for t in [0, tasks) on `workers` threads (worker 0 the caller's),
/// each task once; the first error (in task order) is thrown after all have run.
template <class Task>
void runTasks(std::size_t tasks, std::size_t workers, const Task& task) {
  std::vector<std::exception_ptr> errors(tasks);
  std::atomic<std::size_t> next{0};
  auto work = [&](std::size_t worker) {
    for (std::size_t t; (t = next++) < tasks;) {
      try {
        task(t, worker);
      } catch (...) {
        errors[t] = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t w = 1; w < workers; ++w) pool.emplace_back(work, w);
  work(0);
  for (auto& th : pool) th.join();
  for (const auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

void addStats(AcousticStats& to, const AcousticStats& s) {
  to.chunks += s.chunks;
  to.retriedChunks += s.retriedChunks;
  to.fallbackChunks += s.fallbackChunks;
  to.optionalChunks += s.optionalChunks;
  to.strictChunks += s.strictChunks;
  to.flaggedWords += s.flaggedWords;
  to.phoneDecodes += s.phoneDecodes;
  to.unscriptedFlags += s.unscriptedFlags;
  to.overloadedChunks += s.overloadedChunks;
  to.anchoredSpans += s.anchoredSpans;
  to.anchorCuts += s.anchorCuts;
}

/// What a piece's own run wrote.
struct PieceResult {
  std::vector<core::TimedWord> words;  ///< of the piece's words only
  std::vector<core::TimedPhone> phones;
  WordFlags flags;
  /// The word before the piece flagged by it (a spoken-noise filler at the piece's start).
  bool flaggedBefore = false;
};

}  // namespace

void alignSpanInPieces(AlignRun& run, const Span& span) {
  const AcousticOptions& options = run.options;
  if (options.pieceSec <= 0 || span.endSec - span.startSec <= kPieceMinMultiple * options.pieceSec) {
    alignSpanRecovering(run, span);
    return;
  }
  const std::vector<double> anchors = pieceAnchors(run.islands, span, options.pieceSec);
  if (anchors.empty()) {
    alignSpanRecovering(run, span);
    return;
  }
  // The decoders of each worker: the aligner's own for worker 0, kept helpers for the others
  // (each loads its own: PocketSphinx decoders are not thread-safe).
  auto& helpers = run.impl.helpers;
  const std::size_t most = std::max<std::size_t>(1, std::size_t(options.threads));
  if (helpers.size() < most - 1) helpers.resize(most - 1);
  for (auto& h : helpers) {
    if (h) h->stats = {};
  }
  // A worker's run: the same script, flags and chart, its own decoders; one thread each (the
  // strict retry's early decode would compete with the other pieces for the cores).
  AcousticOptions pieceOptions = options;
  pieceOptions.threads = 1;
  auto decodersOf = [&](std::size_t worker) -> AcousticDecoders& {
    if (worker == 0) return run.impl;
    auto& h = helpers[worker - 1];
    if (!h) h = std::make_unique<AcousticDecoders>(options);
    return *h;
  };
  auto runOf = [&](AcousticDecoders& dec) {
    AlignRun r{run.input, pieceOptions, dec, run.signal};
    r.src = run.src;
    r.duration = run.duration;
    r.rangeStart = run.rangeStart;
    r.rangeEnd = run.rangeEnd;
    r.plan = run.plan;
    r.chart.words = run.chart.words;
    r.flags = run.flags;
    r.islands = run.islands;
    r.cuts = run.cuts;
    r.edges = run.edges;
    return r;
  };

  // The cuts, one per anchor where recognition finds one; kept when they go forward in both
  // words and time.
  std::vector<AnchorCut> found(anchors.size());
  runTasks(anchors.size(), std::min(most, anchors.size()), [&](std::size_t t, std::size_t worker) {
    AlignRun r = runOf(decodersOf(worker));
    found[t] = cutNear(r, span, anchors[t]);
  });
  std::vector<Span> pieces;
  std::size_t first = span.first;
  double from = span.startSec;
  for (const AnchorCut& c : found) {
    if (c.word <= first || c.word >= span.first + span.count || c.sec <= from + 0.5 * options.pieceSec ||
        c.sec >= span.endSec)
      continue;
    pieces.push_back({first, c.word - first, from, c.sec});
    first = c.word;
    from = c.sec;
  }
  pieces.push_back({first, span.first + span.count - first, from, span.endSec});
  if (pieces.size() == 1) {
    alignSpanRecovering(run, span);
    return;
  }

  std::vector<PieceResult> results(pieces.size());
  try {
    runTasks(pieces.size(), std::min(most, pieces.size()), [&](std::size_t t, std::size_t worker) {
      AcousticDecoders& dec = decodersOf(worker);
      const Span& piece = pieces[t];
      if (worker != 0) {
        for (std::size_t i = piece.first; i < piece.first + piece.count; ++i) addToDecoder(dec.decoder, run.plan[i]);
      }
      AlignRun r = runOf(dec);
      alignSpanRecovering(r, piece);
      auto& out = results[t];
      out.words.assign(r.chart.words.begin() + long(piece.first),
                       r.chart.words.begin() + long(piece.first + piece.count));
      out.phones = std::move(r.chart.phones);
      out.flaggedBefore = piece.first > span.first && r.flags.nextToUnscripted[piece.first - 1] &&
                          !run.flags.nextToUnscripted[piece.first - 1];
      out.flags = std::move(r.flags);
    });
  } catch (const InputError&) {
    // A piece that cannot be aligned (a cut in the wrong place hands it words of the next):
    // the span as one, as without pieces, so no take fails for being cut. (The first error in
    // piece order decides, whichever thread ran it.)
    for (const auto& h : helpers) {
      if (h) addStats(run.impl.stats, h->stats);
    }
    ++run.impl.stats.failedPieceSpans;
    alignSpanRecovering(run, span);
    return;
  }
  // Merged in piece order, whichever worker aligned which.
  for (std::size_t t = 0; t < pieces.size(); ++t) {
    const Span& piece = pieces[t];
    auto& res = results[t];
    for (std::size_t k = 0; k < piece.count; ++k) {
      const std::size_t i = piece.first + k;
      run.chart.words[i] = res.words[k];
      run.flags.chosenVariant[i] = res.flags.chosenVariant[i];
      run.flags.decoded[i] = res.flags.decoded[i];
      run.flags.nextToUnscripted[i] = res.flags.nextToUnscripted[i];
      run.flags.asSpokenNoise[i] = res.flags.asSpokenNoise[i];
    }
    if (res.flaggedBefore && !run.chart.words[piece.first - 1].flagged) {
      run.chart.words[piece.first - 1].flagged = true;
      run.flags.nextToUnscripted[piece.first - 1] = true;
    }
    run.chart.phones.insert(run.chart.phones.end(), res.phones.begin(), res.phones.end());
  }
  for (const auto& h : helpers) {
    if (h) addStats(run.impl.stats, h->stats);
  }
  run.impl.stats.pieces += pieces.size();
}

}  // namespace speaku2::align::detail
