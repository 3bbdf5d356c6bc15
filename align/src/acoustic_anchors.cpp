// Lost-place recovery for the acoustic aligner (see acoustic_anchors.hpp).
#include "acoustic_anchors.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <tuple>

namespace speaku2::align::detail {
namespace {

/// Share of each history's probability that goes to what followed it in the script; the
/// rest backs off to the shorter history. Recognition only has to get runs of words right, so
/// the split is not tuned: with 0.7 / 0.3 the dev set's long takes recognise 70-90% of their
/// script words.
constexpr double kSeenShare = 0.7;
constexpr double kBackoffShare = 1.0 - kSeenShare;

/// A silence at least this long between two recognised words that both match the script is
/// a safe place for a cut (its centre), seconds.
constexpr double kCutInPauseSec = 0.15;

std::string log10Text(double p) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4f", std::log10(p));
  return buf;
}

}  // namespace

std::string scriptLanguageModel(const std::vector<std::string>& words) {
  if (words.empty()) return {};
  std::vector<std::string> seq;
  seq.reserve(words.size() + 2);
  seq.push_back("<s>");
  seq.insert(seq.end(), words.begin(), words.end());
  seq.push_back("</s>");
  std::map<std::string, std::size_t> uni;
  std::map<std::pair<std::string, std::string>, std::size_t> bi;
  std::map<std::tuple<std::string, std::string, std::string>, std::size_t> tri;
  for (std::size_t i = 0; i < seq.size(); ++i) {
    ++uni[seq[i]];
    if (i + 1 < seq.size()) ++bi[{seq[i], seq[i + 1]}];
    if (i + 2 < seq.size()) ++tri[{seq[i], seq[i + 1], seq[i + 2]}];
  }
  const double n = double(seq.size());
  const std::string backoff = log10Text(kBackoffShare);
  std::string out = "\\data\\\nngram 1=" + std::to_string(uni.size()) +
                    "\nngram 2=" + std::to_string(bi.size()) +
                    "\nngram 3=" + std::to_string(tri.size()) + "\n\n\\1-grams:\n";
  for (const auto& [w, c] : uni) out += log10Text(double(c) / n) + " " + w + " " + backoff + "\n";
  out += "\n\\2-grams:\n";
  for (const auto& [ab, c] : bi) {
    out += log10Text(kSeenShare * double(c) / double(uni[ab.first])) + " " + ab.first + " " +
           ab.second + " " + backoff + "\n";
  }
  out += "\n\\3-grams:\n";
  for (const auto& [abc, c] : tri) {
    const auto& [a, b, w] = abc;
    out += log10Text(kSeenShare * double(c) / double(bi[{a, b}])) + " " + a + " " + b + " " + w + "\n";
  }
  out += "\n\\end\\\n";
  return out;
}

std::vector<AnchorCut> anchorCuts(const std::vector<RecognisedWord>& recognised,
                                  const std::vector<std::string>& script, std::size_t minRun,
                                  double minSpacingSec, double spanStartSec, double spanEndSec) {
  const std::size_t n = script.size(), m = recognised.size();
  if (n == 0 || m == 0 || n * m > kMaxAnchorCells) return {};
  // Edit distance, one row of costs at a time; the moves are kept (one byte a cell) to trace
  // the matched pairs back.
  enum : std::uint8_t { kDiag = 0, kUp = 1, kLeft = 2 };  // up: a script word not recognised
  std::vector<std::uint8_t> move((n + 1) * (m + 1), kDiag);
  std::vector<std::uint32_t> prev(m + 1), cur(m + 1);
  for (std::size_t j = 0; j <= m; ++j) {
    prev[j] = std::uint32_t(j);
    move[j] = kLeft;
  }
  for (std::size_t i = 1; i <= n; ++i) {
    cur[0] = std::uint32_t(i);
    move[i * (m + 1)] = kUp;
    for (std::size_t j = 1; j <= m; ++j) {
      const std::uint32_t diag = prev[j - 1] + (script[i - 1] == recognised[j - 1].name ? 0u : 1u);
      const std::uint32_t up = prev[j] + 1, left = cur[j - 1] + 1;
      std::uint8_t mv = kDiag;
      std::uint32_t best = diag;
      if (up < best) best = up, mv = kUp;
      if (left < best) best = left, mv = kLeft;
      cur[j] = best;
      move[i * (m + 1) + j] = mv;
    }
    std::swap(prev, cur);
  }
  // matchOf[i]: the recognised word script word i matched, or m.
  std::vector<std::size_t> matchOf(n, m);
  for (std::size_t i = n, j = m; i > 0 || j > 0;) {
    const std::uint8_t mv = move[i * (m + 1) + j];
    if (i > 0 && j > 0 && mv == kDiag) {
      if (script[i - 1] == recognised[j - 1].name) matchOf[i - 1] = j - 1;
      --i, --j;
    } else if (i > 0 && (j == 0 || mv == kUp)) {
      --i;
    } else {
      --j;
    }
  }
  // Runs: script words matched to consecutive recognised words. runStart[i] is the first
  // script word of i's run, runEnd[i] one past its last (for unmatched words, i and i).
  std::vector<std::size_t> runStart(n), runEnd(n);
  for (std::size_t i = 0; i < n; ++i) {
    const bool joins = i > 0 && matchOf[i] != m && matchOf[i - 1] != m && matchOf[i - 1] + 1 == matchOf[i];
    runStart[i] = joins ? runStart[i - 1] : i;
  }
  for (std::size_t i = n; i-- > 0;) {
    const bool joins = i + 1 < n && matchOf[i] != m && matchOf[i + 1] != m && matchOf[i] + 1 == matchOf[i + 1];
    runEnd[i] = joins ? runEnd[i + 1] : (matchOf[i] == m ? i : i + 1);
  }
  std::vector<AnchorCut> cuts;
  double lastSec = spanStartSec;
  for (std::size_t i = 1; i < n; ++i) {
    const std::size_t j = matchOf[i];
    if (j == m || runEnd[i] - runStart[i] < minRun) continue;
    const auto& w = recognised[j];
    double sec = w.startSec;
    if (runStart[i] == i) {
      // The run's first word: the word before it may lie anywhere before, so the cut is where
      // this word starts.
    } else {
      // Inside a run, only at a pause: nothing of the script lies in it.
      if (w.startSec - recognised[j - 1].endSec < kCutInPauseSec) continue;
      sec = 0.5 * (recognised[j - 1].endSec + w.startSec);
    }
    if (sec - lastSec < minSpacingSec || spanEndSec - sec < minSpacingSec) continue;
    cuts.push_back({i, sec});
    lastSec = sec;
  }
  return cuts;
}

}  // namespace speaku2::align::detail
