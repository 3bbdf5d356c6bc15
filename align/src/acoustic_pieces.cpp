// Long spans of the acoustic aligner in independent pieces (acoustic_run.hpp,
// alignSpanInPieces): cut where recognition pins the script to the audio near a pause every
// AcousticOptions::pieceSec, then each piece aligned on its own, on as many cores as
// AcousticOptions::threads allows. Every step depends on the audio and the script only, so
// the chart is the same for any thread count (docs/dev/energy-aligner-speed.md, `--threads 2`
// on long takes).
#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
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
/// 70-90% of script words); each second recognised cost about 0.05 s of CPU from the audio, so
/// 5 s (every cut of the 12-minute take the same) cost 2 s more there; from the senone table
/// (recogniseScript) about 0.01 s.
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
  for (const auto& seg : recogniseScript(run, scriptLanguageModel(names), toPcm(run.signal, a, b))) {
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

/// The work of one pieced span for its workers, in this order of preference: the cut
/// recognitions in anchor order; the pieces whose cuts are known, longest first (a long one
/// left for last would keep one worker busy while the others wait); then AlignRun::spareWork.
/// A piece is known once every cut before its end is: whether a cut is kept depends on the
/// cuts kept before it (keepCut). Nothing here depends on which worker runs what, or when.
class PieceSchedule {
 public:
  PieceSchedule(const Span& span, std::size_t cuts, double pieceSec)
      : span_(span), pieceSec_(pieceSec), found_(cuts), cutDone_(cuts, false), cutErrors_(cuts),
        first_(span.first), from_(span.startSec) {
    // Never reallocated while workers read them: at most one piece per cut, and the last.
    pieces_.reserve(cuts + 1);
    taken_.reserve(cuts + 1);
  }

  struct Task {
    enum Kind { None, Cut, Piece, Spare } kind = None;
    std::size_t index = 0;
  };

  /// The next task, or None once there is none and none running could make one.
  Task take(std::unique_lock<std::mutex>& lock, bool spareLeft) {
    for (;;) {
      if (nextCut_ < found_.size() && !cutFailed_) return started({Task::Cut, nextCut_++});
      if (!cutFailed_) {
        std::size_t best = pieces_.size();
        for (std::size_t t = 0; t < pieces_.size(); ++t) {
          if (taken_[t] || (allFolded_ && pieces_.size() == 1)) continue;  // no cut: the span as one
          const double len = pieces_[t].endSec - pieces_[t].startSec;
          if (best == pieces_.size() || len > pieces_[best].endSec - pieces_[best].startSec) best = t;
        }
        if (best < pieces_.size()) {
          taken_[best] = true;
          return started({Task::Piece, best});
        }
      }
      if (spareLeft && !spareTaken_) {
        spareTaken_ = true;
        return started({Task::Spare, 0});
      }
      if (running_ == 0) return {};
      changed_.wait(lock);
    }
  }

  /// Records a finished cut (or its error) and the pieces it completes.
  void cutFound(std::size_t t, const AnchorCut& c, std::exception_ptr error) {
    found_[t] = c;
    cutDone_[t] = true;
    cutErrors_[t] = std::move(error);
    while (folded_ < found_.size() && cutDone_[folded_] && !cutErrors_[folded_]) keepCut(found_[folded_++]);
    if (folded_ < found_.size() && cutDone_[folded_] && cutErrors_[folded_]) cutFailed_ = true;
    if (folded_ == found_.size() && !allFolded_) {
      pieces_.push_back({first_, span_.first + span_.count - first_, from_, span_.endSec});
      taken_.push_back(false);
      allFolded_ = true;
    }
  }

  void finished() {
    --running_;
    changed_.notify_all();
  }

  const Span& piece(std::size_t t) const { return pieces_[t]; }
  const std::vector<Span>& pieces() const { return pieces_; }
  /// The first cut's error, in anchor order.
  std::exception_ptr cutError() const {
    for (const auto& e : cutErrors_) {
      if (e) return e;
    }
    return nullptr;
  }

 private:
  Task started(Task t) {
    ++running_;
    return t;
  }
  /// A cut is kept when it goes forward in both words and time from the last kept one.
  void keepCut(const AnchorCut& c) {
    if (c.word <= first_ || c.word >= span_.first + span_.count || c.sec <= from_ + 0.5 * pieceSec_ ||
        c.sec >= span_.endSec)
      return;
    pieces_.push_back({first_, c.word - first_, from_, c.sec});
    taken_.push_back(false);
    first_ = c.word;
    from_ = c.sec;
  }

  Span span_;
  double pieceSec_;
  std::vector<AnchorCut> found_;
  std::vector<bool> cutDone_;
  std::vector<std::exception_ptr> cutErrors_;
  std::size_t nextCut_ = 0, folded_ = 0, running_ = 0;
  bool cutFailed_ = false, allFolded_ = false, spareTaken_ = false;
  std::size_t first_;
  double from_;
  std::vector<Span> pieces_;
  std::vector<bool> taken_;
  std::condition_variable changed_;
};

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

/// The pieces' words, flags and phones into `run`, in piece order, whichever worker aligned which.
void mergePieces(AlignRun& run, const std::vector<Span>& pieces, const std::vector<PieceResult>& results) {
  for (std::size_t t = 0; t < pieces.size(); ++t) {
    const Span& piece = pieces[t];
    const auto& res = results[t];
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
}

/// The helper workers' decoder statistics added to the aligner's.
void addHelperStats(AlignRun& run) {
  for (const auto& h : run.impl.helpers) {
    if (h) addStats(run.impl.stats, h->stats);
  }
}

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
  // (each loads its own: PocketSphinx decoders are not thread-safe; the model tables and the
  // senone scorer, read-only, are the aligner's).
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
    if (!h) {
      h = std::make_unique<AcousticDecoders>(options);
      h->shared = &run.impl;
    }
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

  // The cuts, one per anchor where recognition finds one, and the pieces between the kept
  // ones, on `most` workers (worker 0 the caller's).
  PieceSchedule schedule(span, anchors.size(), options.pieceSec);
  std::vector<PieceResult> results(anchors.size() + 1);
  std::vector<std::exception_ptr> pieceErrors(anchors.size() + 1);
  // Only the worker the schedule gives it to touches `spare` before the pool ends.
  std::function<void()> spare = std::move(run.spareWork);
  run.spareWork = nullptr;
  const bool hasSpare = bool(spare);
  std::mutex mutex;
  auto cut = [&](std::size_t t, std::size_t worker) {
    AlignRun r = runOf(decodersOf(worker));
    return cutNear(r, span, anchors[t]);
  };
  auto alignPiece = [&](const Span& piece, std::size_t worker, PieceResult& out) {
    AcousticDecoders& dec = decodersOf(worker);
    if (worker != 0) {
      for (std::size_t i = piece.first; i < piece.first + piece.count; ++i) addToDecoder(dec.decoder, run.plan[i]);
    }
    AlignRun r = runOf(dec);
    alignSpanRecovering(r, piece);
    out.words.assign(r.chart.words.begin() + long(piece.first),
                     r.chart.words.begin() + long(piece.first + piece.count));
    out.phones = std::move(r.chart.phones);
    out.flaggedBefore = piece.first > span.first && r.flags.nextToUnscripted[piece.first - 1] &&
                        !run.flags.nextToUnscripted[piece.first - 1];
    out.flags = std::move(r.flags);
  };
  auto work = [&](std::size_t worker) {
    std::unique_lock<std::mutex> lock(mutex);
    for (PieceSchedule::Task task; (task = schedule.take(lock, hasSpare)).kind != PieceSchedule::Task::None;) {
      if (task.kind == PieceSchedule::Task::Cut) {
        lock.unlock();
        AnchorCut c;
        std::exception_ptr error;
        try {
          c = cut(task.index, worker);
        } catch (...) {
          error = std::current_exception();
        }
        lock.lock();
        schedule.cutFound(task.index, c, std::move(error));
      } else if (task.kind == PieceSchedule::Task::Piece) {
        const Span piece = schedule.piece(task.index);
        lock.unlock();
        try {
          alignPiece(piece, worker, results[task.index]);
        } catch (...) {
          pieceErrors[task.index] = std::current_exception();
        }
        lock.lock();
      } else {
        lock.unlock();
        try {
          spare();
          spare = nullptr;
        } catch (...) {
          // Thrown where align() would have run it, after the spans.
          spare = [e = std::current_exception()] { std::rethrow_exception(e); };
        }
        lock.lock();
      }
      schedule.finished();
    }
  };
  {
    std::vector<std::thread> pool;
    for (std::size_t w = 1; w < std::min(most, anchors.size() + 1); ++w) pool.emplace_back(work, w);
    work(0);
    for (auto& th : pool) th.join();
  }
  run.spareWork = std::move(spare);  // not taken, or what it threw
  if (const auto e = schedule.cutError()) std::rethrow_exception(e);
  const std::vector<Span>& pieces = schedule.pieces();
  if (pieces.size() == 1) {
    alignSpanRecovering(run, span);
    return;
  }
  try {
    for (const auto& e : pieceErrors) {
      if (e) std::rethrow_exception(e);
    }
  } catch (const InputError&) {
    // A piece that cannot be aligned (a cut in the wrong place hands it words of the next):
    // the span as one, as without pieces, so no take fails for being cut. (The first error in
    // piece order decides, whichever thread ran it.)
    addHelperStats(run);
    ++run.impl.stats.failedPieceSpans;
    alignSpanRecovering(run, span);
    return;
  }
  mergePieces(run, pieces, results);
  addHelperStats(run);
  run.impl.stats.pieces += pieces.size();
}

}  // namespace speaku2::align::detail
