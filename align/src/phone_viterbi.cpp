// State-level forced alignment on the word pass's senone scores (see phone_viterbi.hpp).
#include "phone_viterbi.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

namespace speaku2::align::detail {
namespace {

constexpr float kNone = -std::numeric_limits<float>::infinity();
constexpr double kMaxUnscoredShare = 0.1;
/// Backpointers are 4 bytes per state and frame: beyond this (about 120 MB; a 12 s chunk of
/// read speech needs about 1.2 million) the caller's phone decode takes over.
constexpr std::size_t kMaxCells = 30'000'000;

struct Inst {
  std::array<int, 3> sen{};
  const std::array<std::array<float, 4>, 3>* tp = nullptr;
  int word = -1;   ///< -1: silence or noise
  int phone = -1;  ///< index inside the word
  float enterLn = 0.0f;
  bool start = false;
  bool final = false;
  /// Frames it may occupy (inclusive): its word's band, or for a gap the bands around it.
  int lo = std::numeric_limits<int>::min(), hi = std::numeric_limits<int>::max();
  /// Its segment in path order: the gap before word k is base[k], the word's phone i base[k]+1+i.
  int seg = 0;
  int gapBefore = -1;  ///< for a gap: the word it precedes (K: after the last)
  std::vector<int> preds;  ///< instances whose exit enters this one
};

/// Forward-backward over the same graph with the emission log-likelihoods scaled by `kappa`
/// (linear domain, every frame's forward and backward vectors rescaled to a maximum of 1).
/// Returns, per segment in path order (segment j: see Inst::seg), the expected number of
/// frames up to and including it, i.e. the posterior mean of the boundary after it, then (the
/// second half of the vector, in the same order) that boundary's posterior standard deviation
/// in frames; or an empty vector when the scaled probabilities underflow somewhere.
std::vector<double> meanBoundaries(const std::vector<Inst>& inst, const PsScores& scores, int first,
                                   std::size_t T, double kappa, int segments) {
  const std::size_t N = inst.size(), S = N * 3;
  // The instances each frame may hold (a word's band, the gaps next to it): a few dozen of
  // the chunk's hundreds, so every loop below runs over these only.
  std::vector<std::vector<std::size_t>> active(T);
  for (std::size_t v = 0; v < N; ++v) {
    const long long lo = std::max(inst[v].lo, 0), hi = std::min<long long>(inst[v].hi, (long long)T - 1);
    for (long long t = lo; t <= hi; ++t) active[std::size_t(t)].push_back(v);
  }
  auto on = [&](std::size_t v, std::size_t t) { return int(t) >= inst[v].lo && int(t) <= inst[v].hi; };
  std::vector<std::vector<int>> succ(N);
  for (std::size_t v = 0; v < N; ++v)
    for (int u : inst[v].preds) succ[std::size_t(u)].push_back(int(v));
  std::vector<std::array<std::array<double, 4>, 3>> P(N);
  std::vector<double> enter(N);
  for (std::size_t v = 0; v < N; ++v) {
    for (std::size_t i = 0; i < 3; ++i)
      for (std::size_t j = 0; j < 4; ++j) P[v][i][j] = std::exp(double((*inst[v].tp)[i][j]));
    enter[v] = std::exp(double(inst[v].enterLn));
  }
  // One frame's scaled emission likelihoods on its active states, relative to the best of
  // them (in double: far below the best is still not zero). A senone the decoder did not score
  // counts as the worst scored one among them (alignPhones' phone scores take the worst of the
  // whole frame instead; scanning all senones here cost 4% of the process): its search cost
  // would leave nothing of a path through it in range.
  std::vector<double> E(S, 0.0);
  auto emissions = [&](std::size_t t) {
    const int f = first + int(t);
    std::int16_t best = PsScores::kUnscored, worst = 0;
    for (std::size_t v : active[t])
      for (std::size_t s = 0; s < 3; ++s) {
        const std::int16_t x = scores.at(f, inst[v].sen[s]);
        if (x == PsScores::kUnscored) continue;
        best = std::min(best, x);
        worst = std::max(worst, x);
      }
    const double unit = -kappa * scores.unitLn;  // score units are negated log-likelihoods
    for (std::size_t v : active[t])
      for (std::size_t s = 0; s < 3; ++s) {
        const std::int16_t x = scores.at(f, inst[v].sen[s]);
        E[v * 3 + s] = std::exp(unit * double((x == PsScores::kUnscored ? worst : x) - (best == PsScores::kUnscored ? worst : best)));
      }
  };
  auto rescale = [&](double* x, std::size_t t) {
    double m = 0;
    for (std::size_t v : active[t])
      for (std::size_t s = 0; s < 3; ++s) m = std::max(m, x[v * 3 + s]);
    if (!(m > 0) || !std::isfinite(m)) return false;
    for (std::size_t v : active[t])
      for (std::size_t s = 0; s < 3; ++s) x[v * 3 + s] /= m;
    return true;
  };
  // Forward over two full-size vectors; A keeps each frame's values on its active states, in
  // the order of active[t], for the backward pass. A state's frames are one interval, so an
  // entry of fa off frame t-1's states is either still zero (its interval has not begun) or
  // never read again (it has ended).
  std::vector<std::size_t> offset(T + 1, 0);
  for (std::size_t t = 0; t < T; ++t) offset[t + 1] = offset[t] + 3 * active[t].size();
  std::vector<double> A(offset[T]), ex(N, 0.0), fa(S, 0.0), fb(S, 0.0);
  auto keep = [&](const double* x, std::size_t t) {
    double* dst = A.data() + offset[t];
    for (std::size_t v : active[t])
      for (std::size_t s = 0; s < 3; ++s) *dst++ = x[v * 3 + s];
  };
  emissions(0);
  for (std::size_t v : active[0])
    if (inst[v].start) fa[v * 3] = enter[v] * E[v * 3];
  if (!rescale(fa.data(), 0)) return {};
  keep(fa.data(), 0);
  for (std::size_t t = 1; t < T; ++t) {
    const double* a = fa.data();
    double* b = fb.data();
    for (std::size_t u : active[t - 1])
      ex[u] = a[u * 3] * P[u][0][3] + a[u * 3 + 1] * P[u][1][3] + a[u * 3 + 2] * P[u][2][3];
    emissions(t);
    for (std::size_t v : active[t]) {
      double in0 = 0;
      for (int u : inst[v].preds)
        if (on(std::size_t(u), t - 1)) in0 += ex[std::size_t(u)];
      const double* av = a + v * 3;
      const auto& p = P[v];
      b[v * 3] = (enter[v] * in0 + av[0] * p[0][0]) * E[v * 3];
      b[v * 3 + 1] = (av[0] * p[0][1] + av[1] * p[1][1]) * E[v * 3 + 1];
      b[v * 3 + 2] = (av[0] * p[0][2] + av[1] * p[1][2] + av[2] * p[2][2]) * E[v * 3 + 2];
    }
    if (!rescale(b, t)) return {};
    keep(b, t);
    std::swap(fa, fb);
  }
  // Backward, summing each frame's state posteriors by segment. beta, w and ex hold stale
  // values off the current frame's active states; those are never read.
  // The boundary after segment j lies after the frames whose segment is j or earlier: its
  // posterior mean is the sum over frames of that probability (bound[j]).
  const auto nSeg = std::size_t(segments);
  std::vector<double> occ(nSeg, 0.0), bound(nSeg, 0.0), bound2(nSeg, 0.0);
  std::vector<double> beta(S, 0.0), prev(S, 0.0), w(S, 0.0);
  for (std::size_t v : active[T - 1])
    if (inst[v].final)
      for (std::size_t s = 0; s < 3; ++s) beta[v * 3 + s] = P[v][s][3];
  if (!rescale(beta.data(), T - 1)) return {};
  for (std::size_t t = T; t-- > 0;) {
    const double* a = A.data() + offset[t];  // in the order of active[t]
    double z = 0;
    for (std::size_t i = 0; i < active[t].size(); ++i)
      for (std::size_t s = 0; s < 3; ++s) z += a[i * 3 + s] * beta[active[t][i] * 3 + s];
    if (!(z > 0) || !std::isfinite(z)) return {};
    std::fill(occ.begin(), occ.end(), 0.0);
    for (std::size_t i = 0; i < active[t].size(); ++i) {
      const std::size_t v = active[t][i];
      const double g = a[i * 3] * beta[v * 3] + a[i * 3 + 1] * beta[v * 3 + 1] + a[i * 3 + 2] * beta[v * 3 + 2];
      occ[std::size_t(inst[v].seg)] += g / z;
    }
    double c = 0;
    const double tw = 2.0 * double(t) + 1.0;  // E[B^2] = sum over t of (2t + 1) P(B > t)
    for (std::size_t j = 0; j < nSeg; ++j) {
      c += occ[j];
      bound[j] += c;
      bound2[j] += tw * c;
    }
    if (t == 0) break;
    emissions(t);
    for (std::size_t v : active[t])
      for (std::size_t s = 0; s < 3; ++s) w[v * 3 + s] = beta[v * 3 + s] * E[v * 3 + s];
    for (std::size_t u : active[t - 1]) {
      double out = 0;
      for (int v : succ[u])
        if (on(std::size_t(v), t)) out += enter[std::size_t(v)] * w[std::size_t(v) * 3];
      const bool here = on(u, t);
      const double w0 = here ? w[u * 3] : 0, w1 = here ? w[u * 3 + 1] : 0, w2 = here ? w[u * 3 + 2] : 0;
      const auto& p = P[u];
      prev[u * 3] = p[0][3] * out + p[0][0] * w0 + p[0][1] * w1 + p[0][2] * w2;
      prev[u * 3 + 1] = p[1][3] * out + p[1][1] * w1 + p[1][2] * w2;
      prev[u * 3 + 2] = p[2][3] * out + p[2][2] * w2;
    }
    if (!rescale(prev.data(), t - 1)) return {};
    std::swap(beta, prev);
  }
  std::vector<double> out(2 * nSeg);
  for (std::size_t j = 0; j < nSeg; ++j) {
    out[j] = bound[j];
    out[nSeg + j] = std::sqrt(std::max(0.0, bound2[j] - bound[j] * bound[j]));
  }
  return out;
}


/// The alignment graph of alignPhones: phone and gap instances, and where each word's
/// segments start in path order.
struct PhoneGraph {
  std::vector<Inst> inst;
  std::vector<int> base;  ///< segment order of the gap before each word (base[K]: after the last)
  std::size_t totalPhones = 0;
};

/// Emission log-likelihood of senone `sen` at frame t of the range (natural log, <= 0).
float emitLn(const PsScores& scores, int first, std::size_t t, int sen) {
  return -float(double(scores.at(first + int(t), sen)) * scores.unitLn);
}

/// Checks alignPhones' input and builds its graph; nullopt-like empty inst when no path can fit.
PhoneGraph buildGraph(const PsModel& model, const PsScores& scores, int first, int count,
                      const std::vector<std::vector<int>>& words, const ViterbiOptions& options) {
  PhoneGraph none;
  const int K = int(words.size());
  if (K == 0 || count <= 0 || first < 0 || first + count > scores.frames ||
      scores.senones != model.senoneCount()) {
    return none;
  }
  PhoneGraph graph;
  std::size_t& totalPhones = graph.totalPhones;
  for (const auto& w : words) {
    if (w.empty()) return none;
    for (int ci : w)
      if (ci < 0) return none;
    totalPhones += w.size();
  }
  if (std::size_t(count) < 3 * totalPhones) return none;
  std::vector<int>& base = graph.base;
  base.assign(words.size() + 1, 0);
  for (std::size_t k = 0; k < words.size(); ++k) base[k + 1] = base[k] + 1 + int(words[k].size());
  if (!options.wordFrames.empty() && options.wordFrames.size() != words.size()) return none;

  const int sil = model.silence();
  const int noise = model.ciPhone("+NSN+");
  std::vector<Inst>& inst = graph.inst;
  auto add = [&](int pid, int word, int phone, float enter) {
    Inst v;
    v.sen = model.senones(pid);
    v.tp = &model.transitions(pid);
    v.word = word;
    v.phone = phone;
    v.enterLn = enter;
    v.seg = word >= 0 ? base[std::size_t(word)] + 1 + phone : 0;
    inst.push_back(std::move(v));
    return int(inst.size()) - 1;
  };
  const auto gapEnter = float(options.gapEnterLn);
  auto addGaps = [&](int seg) {
    std::vector<int> g;
    g.push_back(add(sil, -1, -1, gapEnter));
    if (noise >= 0) g.push_back(add(noise, -1, -1, gapEnter));
    for (int a : g)
      for (int b : g)
        if (a != b) inst[std::size_t(b)].preds.push_back(a);
    for (int a : g) inst[std::size_t(a)].seg = base[std::size_t(seg)], inst[std::size_t(a)].gapBefore = seg;
    return g;
  };
  auto link = [&](const std::vector<int>& from, const std::vector<int>& to) {
    for (int t : to)
      for (int f : from) inst[std::size_t(t)].preds.push_back(f);
  };

  // Entry instances by left context (P: previous word's last phone, S: silence) and exit
  // instances by right context (N: next word's first phone, S: silence), per word.
  const auto nWords = std::size_t(K);
  std::vector<std::vector<int>> entryP(nWords), entryS(nWords), exitN(nWords), exitS(nWords);
  for (int k = 0; k < K; ++k) {
    const auto& ph = words[std::size_t(k)];
    const int n = int(ph.size());
    const bool hasP = k > 0, hasN = k + 1 < K;
    const int prevLast = hasP ? words[std::size_t(k - 1)].back() : sil;
    const int nextFirst = hasN ? words[std::size_t(k + 1)].front() : sil;
    if (n == 1) {
      for (int lv = hasP ? 0 : 1; lv < 2; ++lv) {
        for (int rv = hasN ? 0 : 1; rv < 2; ++rv) {
          const int pid = model.phone(ph[0], lv == 0 ? prevLast : sil, rv == 0 ? nextFirst : sil, WordPos::Single);
          const int id = add(pid, k, 0, 0.0f);
          (lv == 0 ? entryP : entryS)[std::size_t(k)].push_back(id);
          (rv == 0 ? exitN : exitS)[std::size_t(k)].push_back(id);
        }
      }
      continue;
    }
    std::vector<int> firsts;
    for (int lv = hasP ? 0 : 1; lv < 2; ++lv) {
      const int id = add(model.phone(ph[0], lv == 0 ? prevLast : sil, ph[1], WordPos::Begin), k, 0, 0.0f);
      (lv == 0 ? entryP : entryS)[std::size_t(k)].push_back(id);
      firsts.push_back(id);
    }
    std::vector<int> prev = firsts;
    for (int i = 1; i + 1 < n; ++i) {
      const int id = add(model.phone(ph[std::size_t(i)], ph[std::size_t(i - 1)], ph[std::size_t(i + 1)], WordPos::Internal), k, i, 0.0f);
      link(prev, {id});
      prev = {id};
    }
    for (int rv = hasN ? 0 : 1; rv < 2; ++rv) {
      const int id = add(model.phone(ph[std::size_t(n - 1)], ph[std::size_t(n - 2)], rv == 0 ? nextFirst : sil, WordPos::End), k, n - 1, 0.0f);
      link(prev, {id});
      (rv == 0 ? exitN : exitS)[std::size_t(k)].push_back(id);
    }
  }
  {
    const auto g0 = addGaps(0);
    for (int g : g0) inst[std::size_t(g)].start = true;
    for (int e : entryS[0]) inst[std::size_t(e)].start = true;
    link(g0, entryS[0]);
  }
  // Every exit variant of a word may go to every entry variant of the next, directly or
  // through silence: the models the word pass actually scored decide (its grammar search does
  // not always give a word-initial phone the previous word's last phone as left context, and
  // senones it never scored cannot be used here).
  auto both = [](const std::vector<int>& a, const std::vector<int>& b) {
    std::vector<int> r = a;
    r.insert(r.end(), b.begin(), b.end());
    return r;
  };
  for (int k = 0; k + 1 < K; ++k) {
    const auto exits = both(exitN[std::size_t(k)], exitS[std::size_t(k)]);
    const auto entries = both(entryP[std::size_t(k + 1)], entryS[std::size_t(k + 1)]);
    link(exits, entries);
    const auto g = addGaps(k + 1);
    link(exits, g);
    link(g, entries);
  }
  {
    const auto gK = addGaps(K);
    link(both(exitN[std::size_t(K - 1)], exitS[std::size_t(K - 1)]), gK);
    for (int g : gK) inst[std::size_t(g)].final = true;
    for (int e : exitS[std::size_t(K - 1)]) inst[std::size_t(e)].final = true;
  }

  // Frames each instance may occupy: a word's band; a gap between words k-1 and k lies after
  // the start of k-1's band and before the end of k's (no path reaches it elsewhere, so this
  // only saves work).
  if (!options.wordFrames.empty()) {
    for (auto& in : inst) {
      if (in.word >= 0) {
        in.lo = options.wordFrames[std::size_t(in.word)].first;
        in.hi = options.wordFrames[std::size_t(in.word)].second;
      } else {
        const int k = in.gapBefore;
        in.lo = k > 0 ? options.wordFrames[std::size_t(k - 1)].first : std::numeric_limits<int>::min();
        in.hi = k < K ? options.wordFrames[std::size_t(k)].second : std::numeric_limits<int>::max();
      }
    }
  }
  return graph;
}

/// Viterbi over states (instance * 3 + state) on frames [first, first + T) and the
/// backtrace: the best path's state per frame, or empty when no path fits or the range is too
/// long for the backpointer table.
std::vector<std::int32_t> viterbiPath(const std::vector<Inst>& inst, const PsScores& scores, int first,
                                      std::size_t T) {
  auto allowed = [&](std::size_t v, std::size_t t) { return int(t) >= inst[v].lo && int(t) <= inst[v].hi; };
  const std::size_t S = inst.size() * 3;
  if (T * S > kMaxCells) return {};
  std::vector<std::int32_t> bp(T * S, -1);
  std::vector<float> cur(S, kNone), nxt(S, kNone);
  std::vector<float> exitScore(inst.size(), kNone);
  std::vector<std::int32_t> exitFrom(inst.size(), -1);
  auto emit = [&](std::size_t t, int sen) { return emitLn(scores, first, t, sen); };
  for (std::size_t v = 0; v < inst.size(); ++v) {
    if (inst[v].start && allowed(v, 0)) cur[v * 3] = inst[v].enterLn + emit(0, inst[v].sen[0]);
  }
  for (std::size_t t = 1; t < T; ++t) {
    for (std::size_t u = 0; u < inst.size(); ++u) {
      const auto& tp = *inst[u].tp;
      float best = kNone;
      std::int32_t from = -1;
      for (int s = 0; s < 3; ++s) {
        const float c = cur[u * 3 + std::size_t(s)] + tp[std::size_t(s)][3];
        if (c > best) best = c, from = std::int32_t(u * 3 + std::size_t(s));
      }
      exitScore[u] = best;
      exitFrom[u] = from;
    }
    std::int32_t* bpt = bp.data() + t * S;
    for (std::size_t v = 0; v < inst.size(); ++v) {
      const auto& in = inst[v];
      const auto& tp = *in.tp;
      if (!allowed(v, t)) {
        for (int s = 0; s < 3; ++s) nxt[v * 3 + std::size_t(s)] = kNone;
        continue;
      }
      for (int s = 0; s < 3; ++s) {
        float best = kNone;
        std::int32_t from = -1;
        for (int q = std::max(0, s - 2); q <= s; ++q) {
          const float c = cur[v * 3 + std::size_t(q)] + tp[std::size_t(q)][std::size_t(s)];
          if (c > best) best = c, from = std::int32_t(v * 3 + std::size_t(q));
        }
        if (s == 0) {
          for (int u : in.preds) {
            const float c = exitScore[std::size_t(u)] + in.enterLn;
            if (c > best) best = c, from = exitFrom[std::size_t(u)];
          }
        }
        const std::size_t st = v * 3 + std::size_t(s);
        nxt[st] = best == kNone ? kNone : best + emit(t, in.sen[std::size_t(s)]);
        bpt[st] = from;
      }
    }
    std::swap(cur, nxt);
  }
  float best = kNone;
  std::int32_t last = -1;
  for (std::size_t v = 0; v < inst.size(); ++v) {
    if (!inst[v].final) continue;
    const auto& tp = *inst[v].tp;
    for (int s = 0; s < 3; ++s) {
      const float c = cur[v * 3 + std::size_t(s)] + tp[std::size_t(s)][3];
      if (c > best) best = c, last = std::int32_t(v * 3 + std::size_t(s));
    }
  }
  if (last < 0 || best == kNone) return {};

  std::vector<std::int32_t> path(T);
  path[T - 1] = last;
  for (std::size_t t = T - 1; t > 0; --t) {
    path[t - 1] = bp[t * S + std::size_t(path[t])];
    if (path[t - 1] < 0) return {};
  }
  return path;
}

/// The phones of a Viterbi path, or empty when it runs over too many unscored senones or does
/// not hold every phone.
std::vector<AlignedPhone> phonesOnPath(const PhoneGraph& graph, const PsScores& scores, int first,
                                       const std::vector<std::int32_t>& path) {
  const std::vector<Inst>& inst = graph.inst;
  const std::size_t T = path.size();
  auto emit = [&](std::size_t t, int sen) { return emitLn(scores, first, t, sen); };
  std::size_t unscored = 0;
  for (std::size_t t = 0; t < T; ++t) {
    const auto& in = inst[std::size_t(path[t] / 3)];
    unscored += scores.at(first + int(t), in.sen[std::size_t(path[t] % 3)]) == PsScores::kUnscored;
  }
  // A few frames next to the range's ends may fall on senones the decoder never scored (seen on
  // about one chunk in six of the dev data, two frames each); many mean the path left the word
  // pass's, where the scores say nothing.
  if (double(unscored) > kMaxUnscoredShare * double(T)) return {};
  std::vector<AlignedPhone> out;
  out.reserve(graph.totalPhones);
  int curInst = -1;
  for (std::size_t t = 0; t < T; ++t) {
    const int v = path[t] / 3, s = path[t] % 3;
    const auto& in = inst[std::size_t(v)];
    // A frame on a senone the decoder did not score counts, for the phone's score, as the
    // frame's worst scored senone (its search cost, ~3000 nats, would say nothing).
    const int sen = in.sen[std::size_t(s)];
    double gain = emit(t, sen);
    if (scores.at(first + int(t), sen) == PsScores::kUnscored) {
      const auto* row = scores.frame(first + int(t));
      std::int16_t worst = 0;
      for (int k = 0; k < scores.width(); ++k)
        if (row[k] != PsScores::kUnscored) worst = std::max(worst, row[k]);
      gain = -double(worst) * scores.unitLn;
    }
    if (v == curInst && t > 0) gain += (*in.tp)[std::size_t(path[t - 1] % 3)][std::size_t(s)];
    if (v != curInst && curInst >= 0 && !out.empty() && inst[std::size_t(curInst)].word >= 0) {
      out.back().acousticLn += (*inst[std::size_t(curInst)].tp)[std::size_t(path[t - 1] % 3)][3];
    }
    if (v != curInst) {
      curInst = v;
      if (in.word >= 0) out.push_back({int(t), int(t), 0.0, double(t), double(t)});
    }
    if (in.word >= 0) {
      out.back().endFrame = int(t);
      out.back().meanEnd = double(t + 1);
      out.back().acousticLn += gain;
    }
  }
  if (out.size() != graph.totalPhones) return {};
  return out;
}

}  // namespace

std::vector<AlignedPhone> alignPhones(const PsModel& model, const PsScores& scores, int first,
                                      int count, const std::vector<std::vector<int>>& words,
                                      const ViterbiOptions& options) {
  const PhoneGraph graph = buildGraph(model, scores, first, count, words, options);
  if (graph.inst.empty()) return {};
  const std::size_t T = std::size_t(count);
  const auto path = viterbiPath(graph.inst, scores, first, T);
  if (path.empty()) return {};
  auto out = phonesOnPath(graph, scores, first, path);
  if (out.empty()) return {};
  if (options.posteriorScale > 0) {
    // Boundaries: the posterior means of the same graph's segments.
    const auto& base = graph.base;
    const auto bound = meanBoundaries(graph.inst, scores, first, T, options.posteriorScale, base.back() + 1);
    if (!bound.empty()) {
      const std::size_t nSeg = bound.size() / 2;  // means, then standard deviations
      std::size_t q = 0;
      for (std::size_t k = 0; k < words.size(); ++k)
        for (std::size_t i = 0; i < words[k].size(); ++i, ++q) {
          const auto j = std::size_t(base[k]) + 1 + i;  // this phone's segment
          out[q].meanStart = bound[j - 1];
          out[q].meanEnd = bound[j];
          out[q].sdStart = bound[nSeg + j - 1];
          out[q].sdEnd = bound[nSeg + j];
          out[q].posterior = true;
        }
    }
  }
  return out;
}

}  // namespace speaku2::align::detail
