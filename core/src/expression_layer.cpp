// The expression layer: emotion envelopes, the question cue, blinks and the closure rule, keyed
// on the expression targets (docs/emotions.md).
#include "speaku2/core/expression_layer.hpp"

#include <algorithm>
#include <cmath>

#include "speaku2/core/error.hpp"
#include "speaku2/core/phoneme.hpp"

namespace speaku2::core {
namespace {

/// A track below this weight everywhere is at rest and not keyed.
constexpr double kRestWeight = 0.003;
/// How far the sparse linear keys may stray from the per-frame weights.
constexpr double kKeyToleranceWeight = 0.004;
/// A transition lasts at least this long, so a clipped one is not a one-frame pop.
constexpr double kMinTransitionSec = 0.08;

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

/// splitmix64 (Steele, Lea & Flood 2014): the same numbers on every platform, unlike
/// std::uniform_real_distribution.
struct Random {
  std::uint64_t state;
  double uniform(double lo, double hi) {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    z ^= z >> 31;
    return lo + (hi - lo) * static_cast<double>(z >> 11) * 0x1.0p-53;
  }
};

/// FNV-1a of the chart's words: reruns of a line blink alike, different lines differently.
std::uint64_t chartHash(const TimingChart& chart, std::uint64_t seed) {
  std::uint64_t h = 0xcbf29ce484222325ULL ^ seed;
  for (const auto& w : chart.words) {
    for (const char c : w.text + " ") h = (h ^ static_cast<unsigned char>(c)) * 0x100000001b3ULL;
  }
  return h;
}

std::vector<double> scaled(const EmotionPose* pose, double intensity) {
  std::vector<double> v(expressionTargets().size(), 0.0);
  if (pose) {
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = pose->weights[i] * intensity;
  }
  return v;
}

/// Douglas-Peucker on per-frame weights: the frames to key so that linear interpolation stays
/// within kKeyToleranceWeight of every frame.
void simplify(const std::vector<double>& v, std::size_t a, std::size_t b, std::vector<bool>& keep) {
  if (b <= a + 1) return;
  double worst = 0.0;
  std::size_t at = a;
  for (std::size_t i = a + 1; i < b; ++i) {
    const double t = static_cast<double>(i - a) / static_cast<double>(b - a);
    const double d = std::abs(v[i] - (v[a] + t * (v[b] - v[a])));
    if (d > worst) worst = d, at = i;
  }
  if (worst <= kKeyToleranceWeight) return;
  keep[at] = true;
  simplify(v, a, at, keep);
  simplify(v, at, b, keep);
}

}  // namespace

EmotionCurve::EmotionCurve(const TimingChart& chart, const ExpressionOptions& options,
                           const ExpressionParams& params) {
  const std::size_t n = chart.words.size();
  // Each word's state: its own tag, else the line's emotion.
  struct State {
    const EmotionPose* pose;
    double intensity;
    bool operator==(const State& o) const { return pose == o.pose && intensity == o.intensity; }
  };
  const EmotionPose* linePose = options.lineEmotion.empty() ? nullptr : findEmotion(options.lineEmotion);
  std::vector<State> states;
  for (const auto& w : chart.words) {
    State s{linePose, options.lineIntensity.value_or(1.0)};
    if (!w.emotion.empty()) s = {findEmotion(w.emotion), w.emotionIntensity.value_or(1.0)};
    if (s.pose && s.pose->name == "neutral") s.pose = nullptr;
    if (!s.pose || s.intensity <= 0.0) s = {nullptr, 0.0};
    states.push_back(s);
  }
  double lastEnd = 0.0;
  State current{nullptr, 0.0};
  for (std::size_t i = 0; i <= n; ++i) {
    const State next = i < n ? states[i] : State{nullptr, 0.0};
    if (!(next == current)) {
      double start, end;
      if (!current.pose) {  // rising from neutral into the word's emotion
        start = chart.words[i].startSec - params.onsetSec;
        end = chart.words[i].startSec;
      } else if (!next.pose) {  // decaying after the last word of the emotion
        start = chart.words[i - 1].endSec;
        end = start + params.decaySec;
      } else {  // one emotion into another
        start = chart.words[i].startSec - params.crossfadeSec;
        end = chart.words[i].startSec;
      }
      start = std::max({start, lastEnd, 0.0});
      end = std::max(end, start + kMinTransitionSec);
      keys_.push_back({start, end, scaled(current.pose, current.intensity), scaled(next.pose, next.intensity)});
      lastEnd = end;
      current = next;
    }
  }
  if (options.questionCue) {
    const EmotionPose* pose = findEmotion(params.questionEmotion);
    std::size_t firstFree = 0;  // a cue starts after the previous question
    for (std::size_t q = 0; q < n && pose; ++q) {
      const bool ends = options.questionEnds.empty() ? (!chart.words[q].text.empty() && chart.words[q].text.back() == '?')
                                                     : (q < options.questionEnds.size() && options.questionEnds[q]);
      if (!ends) continue;
      const std::size_t words = static_cast<std::size_t>(std::max(params.questionWords, 1));
      const std::size_t first = std::max(firstFree, q + 1 >= words ? q + 1 - words : 0);
      const double full = chart.words[first].startSec;
      const double fall = chart.words[q].endSec;
      cues_.push_back({std::max(0.0, full - params.onsetSec), full, fall, fall + params.decaySec,
                       scaled(pose, params.questionIntensity)});
      firstFree = q + 1;
    }
  }
  if (!options.prosody.empty()) {
    std::vector<double> brow(expressionTargets().size(), 0.0);
    for (std::size_t t = 0; t < brow.size(); ++t) {
      const std::string& name = expressionTargets()[t].name;
      if (name == "browInnerUp" || name == "browOuterUpLeft" || name == "browOuterUpRight") brow[t] = params.prosodyBrow;
    }
    for (const std::size_t w : prominentWords(chart, options.prosody, params)) {
      const auto& word = chart.words[w];
      cues_.push_back({std::max(0.0, word.startSec - params.prosodyOnsetSec), word.startSec, word.endSec,
                       word.endSec + params.prosodyDecaySec, brow});
    }
  }
  for (const auto& k : keys_) {
    bool moves = false;
    for (const double x : k.to) moves = moves || x > 0.0;
    for (const double x : k.from) moves = moves || x > 0.0;
    if (moves) endSec_ = std::max(endSec_, k.endSec);
  }
  for (const auto& c : cues_) endSec_ = std::max(endSec_, c.goneSec);
  // Keys that only move from rest to rest (no emotion anywhere) are not an envelope.
  if (endSec_ == 0.0) keys_.clear();
}

std::vector<double> EmotionCurve::at(double sec) const {
  std::vector<double> v(expressionTargets().size(), 0.0);
  for (const auto& k : keys_) {
    if (sec < k.startSec) break;
    const double x = sec >= k.endSec ? 1.0 : smoothstep((sec - k.startSec) / (k.endSec - k.startSec));
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = k.from[i] + x * (k.to[i] - k.from[i]);
  }
  for (const auto& c : cues_) {
    double x = 0.0;
    if (sec >= c.goneSec || sec <= c.riseSec) continue;
    if (sec < c.fullSec) x = smoothstep((sec - c.riseSec) / std::max(c.fullSec - c.riseSec, 1e-9));
    else if (sec <= c.fallSec) x = 1.0;
    else x = 1.0 - smoothstep((sec - c.fallSec) / (c.goneSec - c.fallSec));
    for (std::size_t i = 0; i < v.size(); ++i) v[i] += x * c.pose[i];
  }
  for (double& x : v) x = std::clamp(x, 0.0, 1.0);
  return v;
}

std::vector<std::size_t> prominentWords(const TimingChart& chart, const std::vector<WordProsody>& prosody,
                                        const ExpressionParams& params) {
  if (prosody.empty()) return {};
  if (prosody.size() != chart.words.size()) {
    throw InvalidArgument("expressions: " + std::to_string(prosody.size()) + " prosody values for " +
                          std::to_string(chart.words.size()) + " words");
  }
  std::vector<std::pair<double, std::size_t>> scored;
  for (std::size_t i = 0; i < prosody.size(); ++i) {
    const auto& w = chart.words[i];
    if (w.endSec - w.startSec < params.prosodyMinWordSec) continue;
    const double score = std::max(prosody[i].pitchSt.value_or(0.0), 0.0) / params.prosodySemitones +
                         std::max(prosody[i].levelDb, 0.0) / params.prosodyDb;
    if (score >= params.prosodyThreshold) scored.emplace_back(score, i);
  }
  // Strongest first; a tie goes to the earlier word, so the choice does not depend on sorting.
  std::sort(scored.begin(), scored.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });
  std::vector<std::size_t> chosen;
  for (const auto& [score, i] : scored) {
    bool nearOther = false;
    for (const std::size_t c : chosen) {
      nearOther = nearOther || std::abs(chart.words[c].startSec - chart.words[i].startSec) < params.prosodyMinGapSec;
    }
    if (!nearOther) chosen.push_back(i);
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

std::vector<Blink> scheduleBlinks(const TimingChart& chart, double endSec, std::uint64_t seed,
                                  const ExpressionParams& params) {
  // Places a blink may move to: the start of every pause (before the first word, and every gap
  // between words of at least blinkPauseSec), each with the room it has.
  struct Pause {
    double startSec, endSec;
  };
  std::vector<Pause> pauses;
  double prevEnd = 0.0;
  for (const auto& w : chart.words) {
    if (w.startSec - prevEnd >= params.blinkPauseSec) pauses.push_back({prevEnd, w.startSec});
    prevEnd = std::max(prevEnd, w.endSec);
  }
  if (endSec - prevEnd >= params.blinkPauseSec) pauses.push_back({prevEnd, endSec});
  Random rng{chartHash(chart, seed)};
  std::vector<Blink> out;
  // The first blink comes sooner than a full interval: a face that does not blink for the
  // first 6 s of a line stares.
  double t = 0.5 * rng.uniform(params.blinkMinSec, params.blinkMaxSec);
  while (true) {
    const double dur = rng.uniform(params.blinkMinDurSec, params.blinkMaxDurSec);
    double best = t;
    double bestDistance = params.blinkSnapSec;
    for (const auto& p : pauses) {
      // In a pause, the blink starts a little in, or ends just before the next phrase starts.
      const double at = std::max(p.startSec + 0.25 * (p.endSec - p.startSec - dur), p.startSec);
      if (p.endSec - p.startSec < dur) continue;
      const double d = std::abs(at - t);
      if (d < bestDistance) bestDistance = d, best = at;
    }
    if (!out.empty()) best = std::max(best, out.back().startSec + params.blinkMinSec);
    if (best + dur > endSec) break;
    out.push_back({best, dur});
    t = best + rng.uniform(params.blinkMinSec, params.blinkMaxSec);
  }
  return out;
}

std::vector<std::string> missingExpressionTargets(const EmotionPose& emotion,
                                                  const std::vector<std::string>& available) {
  std::vector<std::string> out;
  const auto& targets = expressionTargets();
  for (std::size_t i = 0; i < targets.size(); ++i) {
    if (emotion.weights[i] > 0.0 && std::find(available.begin(), available.end(), targets[i].name) == available.end()) {
      out.push_back(targets[i].name);
    }
  }
  return out;
}

void addExpressionLayer(Animation& animation, const TimingChart& chart, const VisemeSchema& schema,
                        const ExpressionMap& map, const ExpressionOptions& options) {
  const auto& targets = expressionTargets();
  if (map.targets.size() != targets.size()) {
    throw InvalidArgument("expressions: the map has " + std::to_string(map.targets.size()) + " targets, expected " +
                          std::to_string(targets.size()));
  }
  const ExpressionParams& params = expressionParams();
  const EmotionCurve curve(chart, options, params);
  const double fps = animation.fps;
  double endSec = curve.endSec();
  if (options.maxEndSec) endSec = std::min(endSec, *options.maxEndSec);
  endSec = std::max(endSec, animation.lastFrame / fps);
  const std::vector<Blink> blinks =
      options.blinks && !chart.words.empty() ? scheduleBlinks(chart, endSec, options.seed, params) : std::vector<Blink>{};
  if (curve.empty() && blinks.empty()) return;
  const int lastFrame = static_cast<int>(std::ceil(endSec * fps - 1e-9));
  const auto frames = static_cast<std::size_t>(lastFrame) + 1;

  // Blink closure per frame: 0 open, 1 shut, linear in frames between a blink's three keys.
  std::vector<double> shut(frames, 0.0);
  for (const auto& b : blinks) {
    const int f0 = secondsToFrame(b.startSec, fps);
    const int fc = std::max(f0 + 1, secondsToFrame(b.startSec + params.blinkCloseShare * b.durationSec, fps));
    const int f1 = std::max(fc + 1, secondsToFrame(b.startSec + b.durationSec, fps));
    for (int f = f0; f <= f1 && f <= lastFrame; ++f) {
      const double x = f <= fc ? double(f - f0) / double(fc - f0) : double(f1 - f) / double(f1 - fc);
      shut[std::size_t(f)] = std::max(shut[std::size_t(f)], x);
    }
  }
  // The lip closure (p, b, m): mouth corners give way to it.
  const Track* closure = nullptr;
  try {
    const auto g = static_cast<std::size_t>(schema.groupOf(Phoneme::p));
    if (g < animation.tracks.size()) closure = &animation.tracks[g];
  } catch (const InvalidArgument&) {
  }
  double closurePeak = 0.0;
  if (closure) {
    for (const auto& k : closure->keys) closurePeak = std::max(closurePeak, k.value);
  }

  std::vector<std::vector<double>> weights(targets.size(), std::vector<double>(frames, 0.0));
  for (std::size_t f = 0; f < frames; ++f) {
    const std::vector<double> v = curve.at(static_cast<double>(f) / fps);
    const double c = closure && closurePeak > 0.0 ? std::clamp(closure->valueAt(double(f)) / closurePeak, 0.0, 1.0) : 0.0;
    for (std::size_t t = 0; t < targets.size(); ++t) {
      double x = v[t];
      switch (targets[t].role) {
        case ExpressionRole::Blink: x = x + shut[f] * (1.0 - x); break;
        case ExpressionRole::Mouth: x *= 1.0 - c; break;
        default: break;
      }
      // Wide-open eyes close on a blink too (the lids cannot be wide and shut at once).
      if (targets[t].name.rfind("eyeWide", 0) == 0) x *= 1.0 - shut[f];
      weights[t][f] = x;
    }
  }
  animation.firstFrame = std::min(animation.firstFrame, 0.0);
  animation.lastFrame = std::max(animation.lastFrame, static_cast<double>(lastFrame));
  for (std::size_t t = 0; t < targets.size(); ++t) {
    const auto& v = weights[t];
    if (*std::max_element(v.begin(), v.end()) < kRestWeight) continue;
    if (map.targets[t].empty()) {
      animation.expressionMissing.push_back(targets[t].name);
      continue;
    }
    std::vector<bool> keep(frames, false);
    keep.front() = keep.back() = true;
    simplify(v, 0, frames - 1, keep);
    Track track;
    track.target = map.targets[t];
    track.group = targets[t].name;
    for (std::size_t f = 0; f < frames; ++f) {
      if (keep[f]) track.keys.push_back({static_cast<double>(f), std::round(v[f] * 1e6) / 1e6});
    }
    animation.expressionTracks.push_back(std::move(track));
  }
}

}  // namespace speaku2::core
