// Edge refinement next to silence (edge_refine.hpp). The decoders place a word's edge at a
// pause on 10 ms frames and, next to silence, tend to stretch the word over part of it (the
// acoustic aligner's ends are about 25 ms late and its starts 7-45 ms early against exact and
// hand labels, docs/accuracy.md). Where speech begins and ends is a signal question: a 2 ms hop
// answers it from the energy of the word itself. The rules are per phone class, in
// core/data/edges/en.tsv: a final stop's release and a final fricative's tail are found in the
// high band and count with a short hold; breath and lip smacks, far below the word's own peak,
// do not.
#include "edge_refine.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "speaku2/audio/features.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/text.hpp"

namespace speaku2::align::detail {
namespace {

/// Mean square of silence, as audio::analyze keeps log energies finite.
constexpr double kEnergyEpsilon = 1e-10;
/// The noise floor of a track: this percentile of its frames (the segmenter's, segmenter.cpp).
constexpr double kFloorPercentile = 0.10;

std::string lineError(const std::string& name, std::size_t lineNo, const std::string& what) {
  return "edges: " + name + ": line " + std::to_string(lineNo) + ": " + what;
}

double number(const std::string& s, const std::string& name, std::size_t lineNo, double lo, double hi) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != s.size() || s.empty()) throw InputError(lineError(name, lineNo, "'" + s + "' is not a number"));
  if (!(v >= lo && v <= hi)) {
    throw InputError(lineError(name, lineNo, "value " + s + " outside [" + core::fixedDecimals(lo, 1) + ", " +
                                                 core::fixedDecimals(hi, 1) + "]"));
  }
  return v;
}

std::vector<std::string> words(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == ' ') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur.push_back(c);
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

float percentile(std::vector<float> v, double p) {
  if (v.empty()) return float(audio::kEnergyFloorDb);
  const auto k = std::size_t(p * double(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
  return v[k];
}

}  // namespace

const EdgeRule* EdgeRules::rule(std::string_view phone, bool start) const {
  const auto& m = byPhone[start ? 0 : 1];
  const auto it = m.find(phone);
  return it == m.end() ? nullptr : &rules[it->second];
}

EdgeRules parseEdgeRules(std::string_view text, const std::string& name) {
  EdgeRules r;
  for (const core::TextLine& numbered : core::splitLines(text)) {
    // Not a structured binding: clang 14 (the fuzz build) cannot capture one in a lambda.
    const std::size_t lineNo = numbered.number;
    const std::string_view line = numbered.text;
    if (line.empty() || line.front() == '#') continue;
    const auto f = core::splitTabs(line);
    if (f[0] == "param") {
      if (f.size() != 3) throw InputError(lineError(name, lineNo, "expected param<TAB>NAME<TAB>VALUE"));
      const std::string& p = f[1];
      if (p == "hop_ms") r.hopMs = number(f[2], name, lineNo, 0.5, 10);
      else if (p == "frame_ms") r.frameMs = number(f[2], name, lineNo, 1, 30);
      else if (p == "full_high_pass_hz") r.fullHighPassHz = number(f[2], name, lineNo, 0, 1000);
      else if (p == "high_band_hz") r.highBandHz = number(f[2], name, lineNo, 500, 7000);
      else if (p == "pause_ms") r.pauseMs = number(f[2], name, lineNo, 0, 1000);
      else if (p == "min_word_ms") r.minWordMs = number(f[2], name, lineNo, 0, 500);
      else if (p == "core_db") r.coreDb = number(f[2], name, lineNo, 0, 60);
      else if (p == "slope_ms") r.slopeMs = number(f[2], name, lineNo, 0, 100);
      else if (p == "slope_span_ms") r.slopeSpanMs = number(f[2], name, lineNo, 2, 40);
      else if (p == "slope_starts") r.slopeStarts = number(f[2], name, lineNo, 0, 1) != 0.0;
      else if (p == "slope_db") r.slopeDb = number(f[2], name, lineNo, 0, 60);
      else if (p == "burst_rise_db") r.burstRiseDb = number(f[2], name, lineNo, 0, 60);
      else if (p == "burst_span_ms") r.burstSpanMs = number(f[2], name, lineNo, 2, 40);
      else if (p == "burst_floor_db") r.burstFloorDb = number(f[2], name, lineNo, 0, 60);
      else if (p == "burst_search_ms") r.burstSearchMs = number(f[2], name, lineNo, 0, 500);
      else if (p == "extrapolate_ms") r.extrapolateMs = number(f[2], name, lineNo, 0, 100);
      else if (p == "extrapolate_db") r.extrapolateDb = number(f[2], name, lineNo, 1, 60);
      else if (p == "extrapolate_span_ms") r.extrapolateSpanMs = number(f[2], name, lineNo, 2, 100);
      else if (p == "hidden_gap_ms") r.hiddenGapMs = number(f[2], name, lineNo, 0, 1000);
      else if (p == "hidden_gap_db") r.hiddenGapDb = number(f[2], name, lineNo, 0, 30);
      else if (p == "hidden_near_ms") r.hiddenNearMs = number(f[2], name, lineNo, 0, 200);
      else if (p == "hidden_peak_db") r.hiddenPeakDb = number(f[2], name, lineNo, 0, 100);
      else if (p == "hidden_closure_gap_ms") r.hiddenClosureGapMs = number(f[2], name, lineNo, 0, 1000);
      else if (p == "hidden_closure_phones") r.hiddenClosurePhones = words(f[2]);
      else throw InputError(lineError(name, lineNo, "unknown parameter '" + p + "'"));
      continue;
    }
    if (f[0] != "rule" || f.size() != 13) {
      throw InputError(lineError(name, lineNo,
                                 "expected param<TAB>NAME<TAB>VALUE or rule<TAB>CLASS<TAB>EDGE<TAB>PHONES<TAB>TRACK"
                                 "<TAB>FLOOR_DB<TAB>PEAK_DB<TAB>HIGH_PEAK_DB<TAB>HOLD_MS<TAB>BRIDGE_MS<TAB>INWARD_MS<TAB>OUTWARD_MS<TAB>OFFSET_MS"));
    }
    EdgeRule e;
    e.phoneClass = f[1];
    if (f[2] != "start" && f[2] != "end") throw InputError(lineError(name, lineNo, "edge '" + f[2] + "' is neither start nor end"));
    e.start = f[2] == "start";
    if (f[4] != "full" && f[4] != "full+high" && f[4] != "burst") {
      throw InputError(lineError(name, lineNo, "track '" + f[4] + "' is not full, full+high or burst"));
    }
    e.highBand = f[4] != "full";
    e.burst = f[4] == "burst";
    if (e.burst && !e.start) throw InputError(lineError(name, lineNo, "track burst is for starts only"));
    e.floorDb = number(f[5], name, lineNo, 0, 60);
    e.peakDb = number(f[6], name, lineNo, 0, 100);
    if (e.highBand) e.highPeakDb = number(f[7], name, lineNo, 0, 100);
    else if (f[7] != "-") throw InputError(lineError(name, lineNo, "HIGH_PEAK_DB of a full-band rule is '-'"));
    e.holdMs = number(f[8], name, lineNo, 0, 200);
    e.bridgeMs = number(f[9], name, lineNo, 0, 300);
    e.inwardMs = number(f[10], name, lineNo, 0, 1000);
    e.outwardMs = number(f[11], name, lineNo, 0, 1000);
    e.offsetMs = number(f[12], name, lineNo, -100, 100);
    r.rules.push_back(e);
    for (const auto& ph : words(f[3])) {
      if (!r.byPhone[e.start ? 0 : 1].emplace(ph, r.rules.size() - 1).second) {
        throw InputError(lineError(name, lineNo, "phone " + ph + " has a " + f[2] + " rule already"));
      }
    }
  }
  return r;
}

const EdgeRules& defaultEdgeRules() {
  static const EdgeRules kRules = [] {
    const auto text = core::embeddedData("edges/en.tsv");
    if (!text) throw Error("edges: the embedded edges/en.tsv is missing from the build");
    return parseEdgeRules(*text, "edges/en.tsv");
  }();
  return kRules;
}

EdgeTracks EdgeTracks::of(const audio::Signal& signal, const EdgeRules& rules) {
  EdgeTracks t;
  const int rate = signal.sampleRateHz;
  const auto frame = std::max<std::size_t>(1, std::size_t(std::llround(rules.frameMs * rate / 1000.0)));
  const auto hop = std::max<std::size_t>(1, std::size_t(std::llround(rules.hopMs * rate / 1000.0)));
  t.hopSec = double(hop) / rate;
  t.firstCentreSec = 0.5 * double(frame) / rate;
  if (signal.samples.empty()) return t;
  // One pass of the three filters over the samples, keeping only the filtered samples of the
  // frames still to come: no filtered copies of the recording (on a long take their zeroed
  // pages cost more than the filters). Each frame's energy is summed in sample order, four
  // frames side by side.
  const std::vector<float>& x = signal.samples;
  const std::size_t n = x.size();
  std::optional<audio::HighPass> fullPass;
  if (rules.fullHighPassHz > 0.0) fullPass.emplace(rate, rules.fullHighPassHz);
  audio::HighPass high1(rate, rules.highBandHz), high2(rate, rules.highBandHz);  // twice: 24 dB per octave
  const std::size_t frames = n <= frame ? 1 : 1 + (n - frame) / hop;
  t.fullDb.resize(frames);
  t.highDb.resize(frames);
  constexpr std::size_t kGroup = 4, kBlock = 1 << 13, kDropBatch = 1 << 16;
  std::vector<float> full, high;  // filtered samples [base, done)
  full.reserve(kDropBatch + kBlock + frame + kGroup * hop);
  high.reserve(full.capacity());
  std::size_t base = 0, done = 0;
  auto toDb = [&](double sum) {
    const double ms = sum / double(frame);
    return float(std::max(audio::kEnergyFloorDb, 10.0 * std::log10(ms + kEnergyEpsilon)));
  };
  for (std::size_t f0 = 0; f0 < frames; f0 += kGroup) {
    const std::size_t group = std::min(kGroup, frames - f0);
    const std::size_t need = std::min(n, (f0 + group - 1) * hop + frame);
    if (need > done) {
      const std::size_t first = f0 * hop;  // no frame from f0 on starts before it
      if (first - base >= kDropBatch) {
        full.erase(full.begin(), full.begin() + std::ptrdiff_t(first - base));
        high.erase(high.begin(), high.begin() + std::ptrdiff_t(first - base));
        base = first;
      }
      for (const std::size_t upto = std::max(need, std::min(n, done + kBlock)); done < upto; ++done) {
        const float v = x[done];
        full.push_back(fullPass ? (*fullPass)(v) : v);
        high.push_back(high2(high1(v)));
      }
    }
    if (group == kGroup && (f0 + kGroup - 1) * hop + frame <= n) {
      double sf[kGroup] = {}, sh[kGroup] = {};
      const std::size_t o = f0 * hop - base;
      for (std::size_t i = 0; i < frame; ++i) {
        for (std::size_t k = 0; k < kGroup; ++k) {
          const float a = full[o + k * hop + i], h = high[o + k * hop + i];
          sf[k] += double(a) * a;
          sh[k] += double(h) * h;
        }
      }
      for (std::size_t k = 0; k < kGroup; ++k) {
        t.fullDb[f0 + k] = toDb(sf[k]);
        t.highDb[f0 + k] = toDb(sh[k]);
      }
      continue;
    }
    for (std::size_t k = 0; k < group; ++k) {
      const std::size_t a = std::min(n, (f0 + k) * hop), b = std::min(n, (f0 + k) * hop + frame);
      double sf = 0.0, sh = 0.0;
      for (std::size_t i = a; i < b; ++i) {
        const float v = full[i - base], h = high[i - base];
        sf += double(v) * v;
        sh += double(h) * h;
      }
      t.fullDb[f0 + k] = toDb(sf);
      t.highDb[f0 + k] = toDb(sh);
    }
  }
  t.fullFloorDb = percentile(t.fullDb, kFloorPercentile);
  t.highFloorDb = percentile(t.highDb, kFloorPercentile);
  return t;
}

namespace {

/// The rule's speech test over frames [a, b) of a word: its thresholds from the word's peaks.
struct SpeechTest {
  const EdgeTracks& t;
  const EdgeRule& rule;
  float fullThr = 0.0f, highThr = 0.0f;
  float fullPeak = float(audio::kEnergyFloorDb), highPeak = float(audio::kEnergyFloorDb);
  SpeechTest(const EdgeTracks& tracks, const EdgeRule& r, std::size_t a, std::size_t b) : t(tracks), rule(r) {
    for (std::size_t i = a; i < b && i < t.fullDb.size(); ++i) {
      fullPeak = std::max(fullPeak, t.fullDb[i]);
      highPeak = std::max(highPeak, t.highDb[i]);
    }
    fullThr = std::max(t.fullFloorDb + float(r.floorDb), fullPeak - float(r.peakDb));
    highThr = std::max(t.highFloorDb + float(r.floorDb), highPeak - float(r.highPeakDb));
  }
  bool speech(std::size_t i) const {
    return t.fullDb[i] > fullThr || (rule.highBand && t.highDb[i] > highThr);
  }
  /// Frames [i, i + n) (dir +1) or (i - n, i] (dir -1) are all speech.
  bool held(std::size_t i, int dir, std::size_t n) const {
    for (std::size_t k = 0; k < n; ++k) {
      const long j = long(i) + dir * long(k);
      if (j < 0 || std::size_t(j) >= t.fullDb.size() || !speech(std::size_t(j))) return false;
    }
    return true;
  }
};

/// The first burst in frames [a, b]: a frame where the high band rises at least burstRiseDb
/// over burstSpanMs, to burstFloorDb above its floor. An initial stop's release is where its
/// sound begins: its closure is silent, and a voiced stop's voice bar before it has no high
/// band (the walk over the full band starts the word there).
std::optional<std::size_t> firstBurst(const EdgeTracks& t, const EdgeRules& rules, std::size_t a, std::size_t b) {
  const auto half = std::size_t(std::max<long>(1, std::lround(rules.burstSpanMs / 2000.0 / t.hopSec)));
  const float floorDb = t.highFloorDb + float(rules.burstFloorDb);
  for (std::size_t i = std::max(a, half); i <= b && i + half < t.highDb.size(); ++i) {
    const float after = t.highDb[i + half];
    if (after > floorDb && after - t.highDb[i - half] >= float(rules.burstRiseDb)) return i;
  }
  return std::nullopt;
}

std::size_t frameNear(const EdgeTracks& t, double sec) {
  const double k = std::round((sec - t.firstCentreSec) / t.hopSec);
  return std::size_t(std::clamp(k, 0.0, double(t.fullDb.size() - 1)));
}

/// Where the word [startSec, endSec] starts (start) or ends by `rule`, searched in [lo, hi]:
/// from the first (last) frame of the word's core (within coreDb of its peak) outward over the
/// contiguous speech, across gaps of at most bridgeMs followed by at least holdMs of speech.
/// nullopt when no core frame lies there. A burst rule's start is the first burst after that
/// speech's outer edge instead, when it has one (firstBurst).
struct Edge {
  double sec = 0.0;
  double beyondSec = 0.0;  ///< how far outward the sound goes on below a noise-set threshold (extrapolated)
};

/// Where a floor-limited threshold (the take's noise above the word's own peak - PEAK_DB) cut
/// the word's rise or decay short at frame `e`: the time, s, its slope just inside (over
/// extrapolateDb) takes to fall the rest of the way to peak - PEAK_DB, at most extrapolateMs.
/// 0 where the threshold is the word's own (a quiet take) or the slope is not found.
double beyondNoise(const EdgeTracks& t, const EdgeRules& rules, const SpeechTest& test, std::size_t e, int dir) {
  if (rules.extrapolateMs <= 0.0) return 0.0;
  const bool full = t.fullDb[e] > test.fullThr;
  const auto& track = full ? t.fullDb : t.highDb;
  const float clean = full ? test.fullPeak - float(test.rule.peakDb) : test.highPeak - float(test.rule.highPeakDb);
  const float missingDb = (full ? test.fullThr : test.highThr) - clean;
  if (missingDb <= 0.0f) return 0.0;
  const auto span = std::size_t(std::lround(rules.extrapolateSpanMs / 1000.0 / t.hopSec));
  for (std::size_t k = 1; k <= span; ++k) {
    const long j = long(e) - dir * long(k);  // inward
    if (j < 0 || std::size_t(j) >= track.size()) break;
    const float rise = track[std::size_t(j)] - track[e];
    if (rise >= float(rules.extrapolateDb)) {
      const double dbPerSec = rise / (double(k) * t.hopSec);
      return std::min(missingDb / dbPerSec, rules.extrapolateMs / 1000.0);
    }
  }
  return 0.0;
}

std::optional<Edge> findEdge(const EdgeTracks& t, const EdgeRule& rule, const EdgeRules& rules, double startSec,
                             double endSec, double lo, double hi, bool start) {
  const double coreDb = rules.coreDb;
  if (hi <= lo) return std::nullopt;
  const SpeechTest test(t, rule, frameNear(t, startSec), frameNear(t, endSec) + 1);
  const auto frames = [&](double ms) { return std::size_t(std::lround(ms / 1000.0 / t.hopSec)); };
  const std::size_t hold = std::max<std::size_t>(1, frames(rule.holdMs)), bridge = frames(rule.bridgeMs);
  const std::size_t a = frameNear(t, lo), b = frameNear(t, hi);
  // A word that hardly stands out of the noise has no edge to find.
  if (test.fullPeak - t.fullFloorDb < float(2 * rule.floorDb)) return std::nullopt;
  const float coreFull = std::max(test.fullPeak - float(coreDb), t.fullFloorDb + float(rule.floorDb));
  const float coreHigh = std::max(test.highPeak - float(coreDb), t.highFloorDb + float(rule.floorDb));
  auto core = [&](std::size_t i) { return t.fullDb[i] > coreFull || (rule.highBand && t.highDb[i] > coreHigh); };
  // The core must hold too: a click within coreDb of the peak is no word.
  auto coreHeld = [&](std::size_t i, int dir) {
    for (std::size_t k = 0; k < hold; ++k) {
      const long j = long(i) + dir * long(k);
      if (j < 0 || std::size_t(j) >= t.fullDb.size() || !core(std::size_t(j))) return false;
    }
    return true;
  };
  const int dir = start ? -1 : +1;  // outward
  std::optional<std::size_t> c;
  if (start) {
    for (std::size_t i = a; i <= b && !c; ++i) if (coreHeld(i, +1)) c = i;
  } else {
    for (std::size_t i = b + 1; i-- > a && !c;) if (coreHeld(i, -1)) c = i;
  }
  if (!c) return std::nullopt;
  // Outward limit: the window's far side.
  const long limit = start ? long(a) : long(b);
  long edge = long(*c);
  for (long i = edge + dir; start ? i >= limit : i <= limit;) {
    if (test.speech(std::size_t(i))) {
      edge = i;
      i += dir;
      continue;
    }
    // A gap: bridged when speech that holds follows within `bridge` frames.
    long k = i;
    std::size_t gap = 0;
    while ((start ? k >= limit : k <= limit) && !test.speech(std::size_t(k)) && gap <= bridge) {
      k += dir;
      ++gap;
    }
    if (gap > bridge || (start ? k < limit : k > limit) || !test.held(std::size_t(k), dir, hold)) break;
    i = k;
  }
  // A burst rule's start: the first burst within burstSearchMs of the speech's outer edge (a
  // voice bar or breath noise before it are not where the stop's sound begins).
  if (start && rule.burst) {
    const auto last = std::min(std::size_t(edge) + frames(rules.burstSearchMs), frameNear(t, hi));
    if (const auto burst = firstBurst(t, rules, std::size_t(edge), last)) return Edge{t.timeSec(*burst), 0.0};
  }
  return Edge{t.timeSec(std::size_t(edge)), beyondNoise(t, rules, test, std::size_t(edge), dir)};
}

/// The steepest full-band rise (start) or fall (end) up to `slopeMs` inside `edgeSec`, when it
/// is at least slopeDb over slopeSpanMs; else edgeSec.
double steepestNear(const EdgeTracks& t, const EdgeRules& rules, double edgeSec, double limitSec, bool start) {
  if (rules.slopeMs <= 0.0) return edgeSec;
  const auto half = std::max<long>(1, std::lround(rules.slopeSpanMs / 2000.0 / t.hopSec));
  const long e = long(frameNear(t, edgeSec)), n = long(t.fullDb.size());
  const long w = std::lround(rules.slopeMs / 1000.0 / t.hopSec), lim = long(frameNear(t, limitSec));
  double best = rules.slopeDb;
  long at = -1;
  for (long k = 0; k <= w; ++k) {
    const long i = start ? e + k : e - k;
    if ((start && i > lim) || (!start && i < lim)) break;
    if (i - half < 0 || i + half >= n) continue;
    const double d = start ? t.fullDb[std::size_t(i + half)] - t.fullDb[std::size_t(i - half)]
                           : t.fullDb[std::size_t(i - half)] - t.fullDb[std::size_t(i + half)];
    if (d > best) {
      best = d;
      at = i;
    }
  }
  return at < 0 ? edgeSec : t.timeSec(std::size_t(at));
}

}  // namespace

std::optional<HiddenGap> hiddenGap(const EdgeTracks& t, const EdgeRules& rules, const core::TimedWord& before,
                                   const core::TimedWord& after, std::string_view beforeLastPhone,
                                   std::string_view afterFirstPhone) {
  const auto& cp = rules.hiddenClosurePhones;
  const bool closure = std::find(cp.begin(), cp.end(), afterFirstPhone) != cp.end() ||
                       std::find(cp.begin(), cp.end(), beforeLastPhone) != cp.end();
  const double minGapMs = closure ? std::max(rules.hiddenGapMs, rules.hiddenClosureGapMs) : rules.hiddenGapMs;
  if (rules.hiddenGapMs <= 0.0 || t.fullDb.size() < 4) return std::nullopt;
  if (after.startSec - before.endSec >= rules.pauseMs / 1000.0) return std::nullopt;
  const double boundary = 0.5 * (before.endSec + after.startSec), near = rules.hiddenNearMs / 1000.0;
  // Quiet: near the take's floor and far below both words' peaks (a take with little silence
  // has its 10th percentile inside the speech).
  float fullPeak = float(audio::kEnergyFloorDb), highPeak = float(audio::kEnergyFloorDb);
  for (std::size_t i = frameNear(t, before.startSec); i <= frameNear(t, after.endSec); ++i) {
    fullPeak = std::max(fullPeak, t.fullDb[i]);
    highPeak = std::max(highPeak, t.highDb[i]);
  }
  // A track the words do not rise hiddenPeakDb above its floor in says nothing (a vowel's high
  // band in a quiet take): every frame of it is quiet.
  auto threshold = [&](float floorDb, float peakDb) {
    if (peakDb - floorDb < float(rules.hiddenPeakDb)) return std::numeric_limits<float>::infinity();
    return std::min(floorDb + float(rules.hiddenGapDb), peakDb - float(rules.hiddenPeakDb));
  };
  const float fullThr = threshold(t.fullFloorDb, fullPeak), highThr = threshold(t.highFloorDb, highPeak);
  if (std::isinf(fullThr)) return std::nullopt;
  auto quiet = [&](std::size_t i) { return t.fullDb[i] <= fullThr && t.highDb[i] <= highThr; };
  // The quiet run nearest the boundary, inside the two words (each keeps minWordMs).
  const double minWord = rules.minWordMs / 1000.0;
  const std::size_t lo = frameNear(t, before.startSec + minWord), hi = frameNear(t, after.endSec - minWord);
  const std::size_t b = frameNear(t, boundary);
  if (hi <= lo || b < lo || b > hi) return std::nullopt;
  const auto nearFrames = std::size_t(std::lround(near / t.hopSec));
  for (std::size_t d = 0; d <= nearFrames; ++d) {
    for (int sgn : {-1, +1}) {
      if (d == 0 && sgn > 0) continue;
      const long c = long(b) + sgn * long(d);
      if (c < long(lo) || c > long(hi) || !quiet(std::size_t(c))) continue;
      std::size_t a = std::size_t(c), e = std::size_t(c);
      while (a > lo && quiet(a - 1)) --a;
      while (e < hi && quiet(e + 1)) ++e;
      // Frame centres a..e are quiet: the stretch runs from a's centre to e's.
      const double s0 = t.timeSec(a), s1 = t.timeSec(e);
      if ((s1 - s0) * 1000.0 >= minGapMs) return HiddenGap{s0, s1};
      return std::nullopt;
    }
  }
  return std::nullopt;
}

void refineSilenceEdges(const EdgeTracks& t, const EdgeRules& rules, std::vector<core::TimedWord>& words,
                        const std::vector<core::TimedPhone>& phones, const std::vector<bool>& movable) {
  if (words.empty() || t.fullDb.size() < 4) return;
  // Each word's first and last phone, in chart order.
  std::vector<const core::TimedPhone*> firstPh(words.size(), nullptr), lastPh(words.size(), nullptr);
  for (const auto& p : phones) {
    if (p.wordIndex < 0 || std::size_t(p.wordIndex) >= words.size()) continue;
    const auto w = std::size_t(p.wordIndex);
    if (!firstPh[w] || p.startSec < firstPh[w]->startSec) firstPh[w] = &p;
    if (!lastPh[w] || p.endSec >= lastPh[w]->endSec) lastPh[w] = &p;
  }
  const double pause = rules.pauseMs / 1000.0, minWord = rules.minWordMs / 1000.0;
  const double audioEnd = t.timeSec(t.fullDb.size() - 1) + t.firstCentreSec;
  // Decisions are made on the decoder's times (the neighbours' edges as they were), so a
  // word's refinement does not depend on the order the words are visited in.
  std::vector<core::TimedWord> before = words;
  // A pause the decoder ran across counts as one: each side of it gets its edge at the quiet
  // stretch's side (as a decoder that had seen it would put it), refined from there.
  for (std::size_t w = 1; w < words.size(); ++w) {
    if (!movable[w - 1] || !movable[w] || !firstPh[w] || !lastPh[w - 1]) continue;
    if (const auto g = hiddenGap(t, rules, words[w - 1], words[w], lastPh[w - 1]->phone, firstPh[w]->phone)) {
      before[w - 1].endSec = words[w - 1].endSec = std::max(before[w - 1].startSec + minWord, g->startSec);
      before[w].startSec = words[w].startSec = std::min(before[w].endSec - minWord, g->endSec);
    }
  }

  for (std::size_t w = 0; w < words.size(); ++w) {
    if (!movable[w] || !firstPh[w]) continue;
    const auto& orig = before[w];
    if (orig.endSec - orig.startSec < minWord) continue;
    const double prevEnd = w == 0 ? 0.0 : before[w - 1].endSec;
    const double nextStart = w + 1 == words.size() ? audioEnd : before[w + 1].startSec;
    auto& cur = words[w];
    if (w == 0 || orig.startSec - prevEnd >= pause) {
      if (const EdgeRule* r = rules.rule(firstPh[w]->phone, true)) {
        const double lo = std::max(prevEnd, orig.startSec - r->outwardMs / 1000.0);
        const double hi = std::min(orig.startSec + r->inwardMs / 1000.0, orig.endSec - minWord);
        if (const auto s = findEdge(t, *r, rules, orig.startSec, orig.endSec, lo, hi, true)) {
          double sec = s->sec;
          if (!r->highBand && rules.slopeStarts) sec = steepestNear(t, rules, sec, hi, true);
          cur.startSec = std::clamp(sec - s->beyondSec + r->offsetMs / 1000.0, lo, hi);
        }
      }
    }
    if (w + 1 == words.size() || nextStart - orig.endSec >= pause) {
      if (const EdgeRule* r = rules.rule(lastPh[w]->phone, false)) {
        const double lo = std::max(orig.endSec - r->inwardMs / 1000.0, cur.startSec + minWord);
        const double hi = std::min(nextStart, orig.endSec + r->outwardMs / 1000.0);
        if (const auto e = findEdge(t, *r, rules, orig.startSec, orig.endSec, lo, hi, false)) {
          double sec = e->sec;
          if (!r->highBand) sec = steepestNear(t, rules, sec, lo, false);
          cur.endSec = std::clamp(sec + e->beyondSec + r->offsetMs / 1000.0, lo, hi);
        }
      }
    }
    if (cur.endSec < cur.startSec + minWord) cur.endSec = std::max(cur.endSec, cur.startSec);
  }
  // A refined edge never crosses its neighbour's.
  for (std::size_t w = 1; w < words.size(); ++w) {
    if (words[w].startSec < words[w - 1].endSec) {
      if (movable[w]) words[w].startSec = std::min(words[w - 1].endSec, words[w].endSec);
      else if (movable[w - 1]) words[w - 1].endSec = std::max(words[w].startSec, words[w - 1].startSec);
    }
  }
}

void fitPhonesToWords(const std::vector<core::TimedWord>& words, std::vector<core::TimedPhone>& phones,
                      const std::vector<bool>& movable) {
  std::vector<std::size_t> first(words.size(), phones.size()), last(words.size(), phones.size());
  for (std::size_t i = 0; i < phones.size(); ++i) {
    const int wi = phones[i].wordIndex;
    if (wi < 0 || std::size_t(wi) >= words.size() || !movable[std::size_t(wi)]) continue;
    const auto w = std::size_t(wi);
    if (first[w] == phones.size()) first[w] = i;
    last[w] = i;
    auto& p = phones[i];
    p.startSec = std::clamp(p.startSec, words[w].startSec, words[w].endSec);
    p.endSec = std::clamp(p.endSec, p.startSec, words[w].endSec);
  }
  for (std::size_t w = 0; w < words.size(); ++w) {
    if (first[w] == phones.size()) continue;
    phones[first[w]].startSec = words[w].startSec;
    phones[last[w]].endSec = words[w].endSec;
    if (phones[first[w]].endSec < phones[first[w]].startSec) phones[first[w]].endSec = phones[first[w]].startSec;
  }
}

}  // namespace speaku2::align::detail
