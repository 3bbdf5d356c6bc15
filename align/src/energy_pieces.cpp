// Long recordings for the energy aligner: cuts at pauses, coarse word-to-piece assignment, the
// fine programme per piece. See energy_pieces.hpp.
#include "energy_pieces.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "speaku2/core/error.hpp"

namespace speaku2::align::detail {
namespace {

/// Spread of a piece's speaking rate around the recording's, as a fraction of its speech time:
/// the per-file rate (speech seconds / table seconds) of the lj_ dev clips has an SD of about
/// 12 % around its mean, the mfa_ files' about 20 %; 0.15 sits between.
constexpr double kRateSd = 0.15;
/// Fixed part of a piece's duration mismatch, seconds: island padding and the edges of words
/// next to a cut (a few frames each) plus a breath or a click counted as speech.
constexpr double kBaseSdSec = 0.5;
/// A piece's words are searched up to this many SDs beyond its speech time (the cost there,
/// 18 nats, is far beyond any plausible alternative).
constexpr double kSearchSds = 6.0;
/// Cost of a cut (a long pause) between two words that no punctuation separates, in the same
/// units as the duration mismatch (nats): pauses long enough to cut at are mostly at
/// punctuation in read and spontaneous speech alike.
constexpr double kUnpunctuatedCutCost = 3.0;
/// Boundary candidates worse than the best by more than this are dropped, nats (a piece 7.7 SDs
/// off its duration).
constexpr double kBeamNats = 30.0;
/// Half-width of the band the fine programme searches around the coarse placement, seconds: the
/// coarse assignment's worst error on the dev-built recordings (a sentence missing from the
/// script spreads up to its length over the following pieces; the cold mfa_ speech drifts up to
/// about 25 s) with a margin. The programme's memory is one byte per phone per frame of band.
constexpr double kBandSec = 30.0;

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string fmtSec(double v) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(2);
  os << v;
  return os.str();
}

}  // namespace

std::vector<int> cutAtPauses(const audio::Features& f, const std::vector<SpeechIsland>& islands,
                             double maxPieceSec) {
  const int frames = int(f.size());
  const double hop = f.hopSec;
  // Boundary b lies between frames b-1 and b; its time is where the aligner reports it.
  auto boundaryAt = [&](double sec) {
    return std::clamp(int(std::lround((sec - f.startSec - f.frameSec / 2 + hop / 2) / hop)), 0, frames);
  };
  const int maxFrames = std::max(2, int(maxPieceSec / hop));
  std::vector<int> cuts{0};
  std::size_t gap = 0;  // pause between islands[gap] and islands[gap + 1]
  while (frames - cuts.back() > maxFrames) {
    const int lo = cuts.back() + maxFrames / 2;
    const int hi = cuts.back() + maxFrames;
    auto centre = [&](std::size_t g) {
      return boundaryAt((islands[g].endSec + islands[g + 1].startSec) / 2);
    };
    while (gap + 1 < islands.size() && centre(gap) < lo) ++gap;
    int best = -1;
    double bestLen = -1.0;
    for (std::size_t g = gap; g + 1 < islands.size() && centre(g) <= hi; ++g) {
      const double len = islands[g + 1].startSec - islands[g].endSec;
      if (len > bestLen) {
        bestLen = len;
        best = centre(g);
      }
    }
    if (best < 0) {
      // No pause in the second half of the stretch (a minute-long run of speech): cut at its
      // quietest 30 ms, where a word boundary is most likely.
      double quietest = kInf;
      for (int b = lo; b < hi; ++b) {
        const double e = double(f.energyDb[std::size_t(b - 1)]) + f.energyDb[std::size_t(b)] +
                         f.energyDb[std::size_t(std::min(b + 1, frames - 1))];
        if (e < quietest) {
          quietest = e;
          best = b;
        }
      }
    }
    cuts.push_back(std::clamp(best, lo, hi));
  }
  cuts.push_back(frames);
  return cuts;
}

std::vector<int> assignWordsToPieces(const std::vector<double>& pieceSpeechSec,
                                     const std::vector<double>& expectedWordSec,
                                     const std::vector<bool>& pauseBefore) {
  const int pieces = int(pieceSpeechSec.size());
  const int words = int(expectedWordSec.size());
  std::vector<int> b(std::size_t(pieces) + 1, 0);
  b.back() = words;
  if (pieces <= 1) return b;
  std::vector<double> cum(std::size_t(words) + 1, 0.0);
  for (int w = 0; w < words; ++w) cum[std::size_t(w) + 1] = cum[std::size_t(w)] + expectedWordSec[std::size_t(w)];
  double speech = 0.0;
  for (double s : pieceSpeechSec) speech += s;
  const double rate = cum.back() > 0.0 ? speech / cum.back() : 1.0;
  auto cutCost = [&](int k) {
    return (k > 0 && k < words && !pauseBefore[std::size_t(k)]) ? kUnpunctuatedCutCost : 0.0;
  };
  // Row m: boundaries k = b_{m+1} in [lo, lo + cost.size()), best cost and the b_m it came from.
  struct Row {
    int lo = 0;
    std::vector<double> cost;
    std::vector<int> back;
  };
  std::vector<Row> rows(static_cast<std::size_t>(pieces));
  Row start;
  start.cost = {0.0};
  start.back = {0};
  const Row* prev = &start;
  for (int m = 0; m < pieces; ++m) {
    const double s = pieceSpeechSec[std::size_t(m)];
    const double var = (kRateSd * s) * (kRateSd * s) + kBaseSdSec * kBaseSdSec;
    const double reachSec = (s + kSearchSds * std::sqrt(var)) / rate;
    auto pieceCost = [&](int k0, int k1) {
      const double d = rate * (cum[std::size_t(k1)] - cum[std::size_t(k0)]) - s;
      return d * d / (2.0 * var);
    };
    auto reach = [&](int k0) {  // last boundary whose words still fit within kSearchSds
      const auto it = std::upper_bound(cum.begin() + k0, cum.end(), cum[std::size_t(k0)] + reachSec);
      return std::max(k0, int(it - cum.begin()) - 1);
    };
    double best = kInf;
    for (double c : prev->cost) best = std::min(best, c);
    int firstKept = -1, lastKept = -1;
    for (std::size_t i = 0; i < prev->cost.size(); ++i) {
      if (prev->cost[i] <= best + kBeamNats) {
        if (firstKept < 0) firstKept = prev->lo + int(i);
        lastKept = prev->lo + int(i);
      }
    }
    Row& row = rows[std::size_t(m)];
    const bool last = m + 1 == pieces;
    row.lo = last ? words : firstKept;
    const int hi = last ? words : reach(lastKept);
    row.cost.assign(std::size_t(hi - row.lo) + 1, kInf);
    row.back.assign(row.cost.size(), firstKept);
    for (int k0 = firstKept; k0 <= lastKept; ++k0) {
      const double c0 = prev->cost[std::size_t(k0 - prev->lo)];
      if (c0 > best + kBeamNats) continue;
      // The last piece takes all remaining words, however badly they fit.
      const int k1Hi = last ? words : reach(k0);
      for (int k1 = last ? words : k0; k1 <= k1Hi; ++k1) {
        const double v = c0 + pieceCost(k0, k1) + (last ? 0.0 : cutCost(k1));
        auto& slot = row.cost[std::size_t(k1 - row.lo)];
        if (v < slot) {
          slot = v;
          row.back[std::size_t(k1 - row.lo)] = k0;
        }
      }
    }
    prev = &row;
  }
  for (int m = pieces - 1; m >= 1; --m) {
    const Row& row = rows[std::size_t(m)];
    b[std::size_t(m)] = row.back[std::size_t(b[std::size_t(m) + 1] - row.lo)];
  }
  return b;
}

DpResult segmentalAlignInPieces(const FrameScores& scores, const audio::Features& f,
                                const std::vector<SpeechIsland>& islands, const PieceScript& script,
                                double maxPieceSec, const std::string& sourceName) {
  const int frames = scores.frames();
  const std::vector<int> cuts = cutAtPauses(f, islands, maxPieceSec);
  const int pieces = int(cuts.size()) - 1;
  const int words = int(script.expectedWordSec.size());
  auto boundaryTime = [&](int b) { return f.startSec + b * f.hopSec + f.frameSec / 2 - f.hopSec / 2; };

  // Speech seconds per piece: island time between its cuts.
  std::vector<double> speech(static_cast<std::size_t>(pieces), 0.0);
  for (std::size_t k = 0, m = 0; k < islands.size() && m < speech.size();) {
    const double a = boundaryTime(cuts[m]), z = boundaryTime(cuts[m + 1]);
    speech[m] += std::max(0.0, std::min(z, islands[k].endSec) - std::max(a, islands[k].startSec));
    if (islands[k].endSec <= z) {
      ++k;
    } else {
      ++m;
    }
  }
  const std::vector<int> coarse = assignWordsToPieces(speech, script.expectedWordSec, script.pauseBefore);

  // The band's centre: each piece's phones spread over its speech frames (the island frames
  // between its cuts; all its frames when it has none) in proportion to their expected
  // durations. Unit j ends within kBandSec of its centre.
  const int units = int(script.units.size());
  std::vector<int> centre(static_cast<std::size_t>(units), frames);
  for (int m = 0; m < pieces; ++m) {
    const int u0 = script.firstUnit[std::size_t(coarse[std::size_t(m)])];
    const int u1 = script.firstUnit[std::size_t(coarse[std::size_t(m) + 1])];
    if (u1 == u0) continue;
    std::vector<int> speechFrames;
    for (int t = cuts[std::size_t(m)]; t < cuts[std::size_t(m) + 1]; ++t) {
      const double c = f.timeSec(std::size_t(t));
      const auto it = std::upper_bound(islands.begin(), islands.end(), c,
                                       [](double x, const SpeechIsland& isl) { return x < isl.endSec; });
      if (it != islands.end() && c >= it->startSec) speechFrames.push_back(t);
    }
    if (speechFrames.empty()) {
      for (int t = cuts[std::size_t(m)]; t < cuts[std::size_t(m) + 1]; ++t) speechFrames.push_back(t);
    }
    double total = 0.0;
    for (int j = u0; j < u1; ++j) total += script.units[std::size_t(j)].meanSec;
    double acc = 0.0;
    for (int j = u0; j < u1; ++j) {
      acc += script.units[std::size_t(j)].meanSec;
      const auto k = std::min(speechFrames.size() - 1, std::size_t(acc / total * double(speechFrames.size())));
      centre[std::size_t(j)] = speechFrames[k] + 1;
    }
  }
  const int band = int(std::lround(kBandSec / f.hopSec));
  std::vector<int> lo(static_cast<std::size_t>(units)), hi(static_cast<std::size_t>(units));
  for (int j = 0; j < units; ++j) {
    lo[std::size_t(j)] = std::max({j + 1, centre[std::size_t(j)] - band, j > 0 ? lo[std::size_t(j) - 1] : 0});
  }
  for (int j = units - 1; j >= 0; --j) {
    const int cap = j + 1 < units ? hi[std::size_t(j) + 1] : frames;
    hi[std::size_t(j)] = std::min({frames - (units - 1 - j), centre[std::size_t(j)] + band, cap});
    if (j + 1 == units) hi[std::size_t(j)] = frames;
    hi[std::size_t(j)] = std::max(hi[std::size_t(j)], lo[std::size_t(j)]);
  }
  try {
    return segmentalAlignBanded(scores, script.units, f.hopSec, lo, hi);
  } catch (const InputError&) {
    throw InputError("align: " + sourceName + ": no placement of the " + std::to_string(words) +
                     " words between " + fmtSec(boundaryTime(0)) + " and " + fmtSec(boundaryTime(frames)) +
                     " s keeps each within " + fmtSec(kBandSec) + " s of where its piece's speech puts it; "
                     "check that the script matches the recording, or split it at a long pause");
  }
}

}  // namespace speaku2::align::detail

