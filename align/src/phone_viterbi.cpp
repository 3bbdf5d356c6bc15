// State-level forced alignment on the word pass's senone scores (see phone_viterbi.hpp).
#include "phone_viterbi.hpp"

#include <algorithm>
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
  std::vector<int> preds;  ///< instances whose exit enters this one
};

}  // namespace

std::vector<AlignedPhone> alignPhones(const PsModel& model, const PsScores& scores, int first,
                                      int count, const std::vector<std::vector<int>>& words,
                                      const ViterbiOptions& options) {
  std::vector<AlignedPhone> none;
  const int K = int(words.size());
  if (K == 0 || count <= 0 || first < 0 || first + count > scores.frames ||
      scores.senones != model.senoneCount()) {
    return none;
  }
  std::size_t totalPhones = 0;
  for (const auto& w : words) {
    if (w.empty()) return none;
    for (int ci : w)
      if (ci < 0) return none;
    totalPhones += w.size();
  }
  if (std::size_t(count) < 3 * totalPhones) return none;
  if (!options.wordFrames.empty() && options.wordFrames.size() != words.size()) return none;
  auto allowed = [&](int word, std::size_t t) {
    if (word < 0 || options.wordFrames.empty()) return true;
    const auto& r = options.wordFrames[std::size_t(word)];
    return int(t) >= r.first && int(t) <= r.second;
  };

  const int sil = model.silence();
  const int noise = model.ciPhone("+NSN+");
  std::vector<Inst> inst;
  auto add = [&](int pid, int word, int phone, float enter) {
    Inst v;
    v.sen = model.senones(pid);
    v.tp = &model.transitions(pid);
    v.word = word;
    v.phone = phone;
    v.enterLn = enter;
    inst.push_back(std::move(v));
    return int(inst.size()) - 1;
  };
  const auto gapEnter = float(options.gapEnterLn);
  auto addGaps = [&]() {
    std::vector<int> g;
    g.push_back(add(sil, -1, -1, gapEnter));
    if (noise >= 0) g.push_back(add(noise, -1, -1, gapEnter));
    for (int a : g)
      for (int b : g)
        if (a != b) inst[std::size_t(b)].preds.push_back(a);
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
    const auto g0 = addGaps();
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
    const auto g = addGaps();
    link(exits, g);
    link(g, entries);
  }
  {
    const auto gK = addGaps();
    link(both(exitN[std::size_t(K - 1)], exitS[std::size_t(K - 1)]), gK);
    for (int g : gK) inst[std::size_t(g)].final = true;
    for (int e : exitS[std::size_t(K - 1)]) inst[std::size_t(e)].final = true;
  }

  // Viterbi over states (instance * 3 + state), backpointers per frame.
  const std::size_t S = inst.size() * 3;
  const std::size_t T = std::size_t(count);
  if (T * S > kMaxCells) return none;
  std::vector<std::int32_t> bp(T * S, -1);
  std::vector<float> cur(S, kNone), nxt(S, kNone);
  std::vector<float> exitScore(inst.size(), kNone);
  std::vector<std::int32_t> exitFrom(inst.size(), -1);
  auto emit = [&](std::size_t t, int sen) {
    return -float(double(scores.frame(first + int(t))[sen]) * scores.unitLn);
  };
  for (std::size_t v = 0; v < inst.size(); ++v) {
    if (inst[v].start && allowed(inst[v].word, 0)) cur[v * 3] = inst[v].enterLn + emit(0, inst[v].sen[0]);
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
      if (!allowed(in.word, t)) {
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
  if (last < 0 || best == kNone) return none;

  std::vector<std::int32_t> path(T);
  path[T - 1] = last;
  for (std::size_t t = T - 1; t > 0; --t) {
    path[t - 1] = bp[t * S + std::size_t(path[t])];
    if (path[t - 1] < 0) return none;
  }
  std::size_t unscored = 0;
  for (std::size_t t = 0; t < T; ++t) {
    const auto& in = inst[std::size_t(path[t] / 3)];
    unscored += scores.frame(first + int(t))[in.sen[std::size_t(path[t] % 3)]] == PsScores::kUnscored;
  }
  // A few frames next to the range's ends may fall on senones the decoder never scored (seen on
  // about one chunk in six of the dev data, two frames each); many mean the path left the word
  // pass's, where the scores say nothing.
  if (double(unscored) > kMaxUnscoredShare * double(T)) return none;
  std::vector<AlignedPhone> out;
  out.reserve(totalPhones);
  int curInst = -1;
  for (std::size_t t = 0; t < T; ++t) {
    const int v = path[t] / 3, s = path[t] % 3;
    const auto& in = inst[std::size_t(v)];
    // A frame on a senone the decoder did not score counts, for the phone's score, as the
    // frame's worst scored senone (its search cost, ~3000 nats, would say nothing).
    const int sen = in.sen[std::size_t(s)];
    double gain = emit(t, sen);
    if (scores.frame(first + int(t))[sen] == PsScores::kUnscored) {
      const auto* row = scores.frame(first + int(t));
      std::int16_t worst = 0;
      for (int k = 0; k < scores.senones; ++k)
        if (row[k] != PsScores::kUnscored) worst = std::max(worst, row[k]);
      gain = -double(worst) * scores.unitLn;
    }
    if (v == curInst && t > 0) gain += (*in.tp)[std::size_t(path[t - 1] % 3)][std::size_t(s)];
    if (v != curInst && curInst >= 0 && !out.empty() && inst[std::size_t(curInst)].word >= 0) {
      out.back().acousticLn += (*inst[std::size_t(curInst)].tp)[std::size_t(path[t - 1] % 3)][3];
    }
    if (v != curInst) {
      curInst = v;
      if (in.word >= 0) out.push_back({int(t), int(t), 0.0});
    }
    if (in.word >= 0) {
      out.back().endFrame = int(t);
      out.back().acousticLn += gain;
    }
  }
  if (out.size() != totalPhones) return none;
  return out;
}

}  // namespace speaku2::align::detail
