// The classic keyframe engine: the Speak U2 thesis' makeKeyframes (§4.3.2), with the corner
// cases the thesis leaves open decided as docs/keyframes.md explains.
#include "speaku2/core/keyframe.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>

#include "keyframe_natural.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/text.hpp"
#include "text_lines.hpp"

namespace speaku2::core {
namespace {

constexpr std::string_view kClassicName = "classic";
/// The thesis' correction key: "half of the blendshape value set for the animation" (§4.3.2).
constexpr double kCorrectionFactor = 0.5;
/// The thesis demo's dominance (§5), classic's default peak weight.
constexpr double kClassicDominance = 0.6;

/// Every key frame holds a value for some targets: all of them for the thesis' full keys (the
/// active viseme at dominance, every other at 0), one for the half-dominance correction key.
/// One map entry per frame makes "at most one key per frame and track" hold by construction,
/// and a later write to a frame replaces the earlier one (the later word wins).
class PoseTimeline {
 public:
  explicit PoseTimeline(std::size_t targetCount) : targetCount_(targetCount) {}

  /// All targets at 0 except `active` (-1: none) at `value`.
  void setFull(int frame, int active, double value) {
    std::vector<std::optional<double>> pose(targetCount_, 0.0);
    if (active >= 0) pose[static_cast<std::size_t>(active)] = value;
    poses_[frame] = std::move(pose);
  }
  /// Only `target` keyed at `frame`; requires no pose at that frame yet.
  void setOne(int frame, int target, double value) {
    auto& pose = poses_[frame];
    if (pose.empty()) pose.assign(targetCount_, std::nullopt);
    pose[static_cast<std::size_t>(target)] = value;
  }
  /// Removes every key at frames in [first, last].
  void erase(int first, int last) {
    poses_.erase(poses_.lower_bound(first), poses_.upper_bound(last));
  }
  /// The latest key frame before `frame`, if any.
  std::optional<int> lastBefore(int frame) const {
    auto it = poses_.lower_bound(frame);
    if (it == poses_.begin()) return std::nullopt;
    return std::prev(it)->first;
  }
  const std::map<int, std::vector<std::optional<double>>>& poses() const { return poses_; }

 private:
  std::size_t targetCount_;
  std::map<int, std::vector<std::optional<double>>> poses_;
};

bool isNasal(Phoneme ph) { return ph == Phoneme::m || ph == Phoneme::n || ph == Phoneme::NG; }

struct Slot {
  int viseme = 0;     ///< schema group
  Phoneme phoneme = Phoneme::AX;
  bool hold = false;  ///< the apostrophe trick: repeats the previous viseme
};

std::string slotText(const Slot& s) { return s.hold ? "'" : std::string(symbol(s.phoneme)); }

/// Which slot to drop first when a word has fewer frames than slots (thesis §3.5.5: never the
/// first phoneme of a word; end consonants and nasals first). Lower class = dropped earlier:
///   0 a hold or a repeat of the previous slot's viseme (dropping it changes no mouth shape),
///   1 a consonant in the word's final consonant run, 2 a nasal, 3 another consonant, 4 a vowel.
/// Within a class the latest slot goes first.
std::size_t pickSlotToDrop(const std::vector<Slot>& slots) {
  std::size_t finalRunStart = slots.size();
  while (finalRunStart > 1 && !slots[finalRunStart - 1].hold &&
         !isVowel(slots[finalRunStart - 1].phoneme)) {
    --finalRunStart;
  }
  std::size_t best = 1;
  int bestClass = 99;
  for (std::size_t i = 1; i < slots.size(); ++i) {
    const Slot& s = slots[i];
    int cls = 4;
    if (s.hold || s.viseme == slots[i - 1].viseme) cls = 0;
    else if (i >= finalRunStart) cls = 1;
    else if (isNasal(s.phoneme)) cls = 2;
    else if (!isVowel(s.phoneme)) cls = 3;
    if (cls <= bestClass) {  // '<=': a later slot of the same class wins
      bestClass = cls;
      best = i;
    }
  }
  return best;
}

std::string wordLabel(std::size_t index, const TimedWord& w, int s, int e) {
  return "word " + std::to_string(index + 1) + " '" + w.text + "' (frames " + std::to_string(s) +
         "-" + std::to_string(e) + ")";
}

class ClassicStrategy final : public KeyframeStrategy {
 public:
  std::string name() const override { return std::string(kClassicName); }

  Animation animate(const TimingChart& chart, const std::vector<Pronunciation>& pronunciations,
                    const VisemeSchema& schema, const TargetMap& map,
                    const KeyframeOptions& options) const override {
    detail::checkKeyframeInput(chart, pronunciations, schema, map, options);
    Animation anim;
    anim.fps = options.fps;
    anim.blendshapeNode = options.blendshapeNode;
    anim.schema = schema.name;
    anim.strategy = name();
    PoseTimeline timeline(schema.groups.size());

    std::optional<int> last;         // the thesis' `last`: end frame of the previous word
    std::optional<int> lastViseme;   // viseme of the previous word's last slot
    for (std::size_t i = 0; i < chart.words.size(); ++i) {
      const TimedWord& word = chart.words[i];
      int s = secondsToFrame(word.startSec, options.fps);
      int e = secondsToFrame(word.endSec, options.fps);
      const int typedS = s, typedE = e;
      const auto report = [&](const std::string& what) {
        anim.diagnostics.push_back({static_cast<int>(i), wordLabel(i, word, typedS, typedE) + ": " + what});
      };
      // The next word that will be keyed starts where this one must end: words a chart accepts
      // as touching (within its tolerance) can overlap by a frame once rounded, and the later
      // word's first key would silently take this one's last phoneme.
      std::optional<int> nextStart;
      for (std::size_t j = i + 1; j < chart.words.size() && !nextStart; ++j) {
        if (!pronunciations[j].slots.empty()) nextStart = secondsToFrame(chart.words[j].startSec, options.fps);
      }
      if (nextStart && *nextStart > s && *nextStart < e) e = *nextStart;
      if (e <= s) {
        // Shorter than one frame: it gets one, its own when the next word leaves it free, else
        // the one before, when no earlier word has a key there.
        const auto prevKey = timeline.lastBefore(s);
        const std::string fpsText = detail::formatDecimal(options.fps, 0);
        if (!nextStart || *nextStart > s) {
          report("shorter than one frame at " + fpsText + " fps; keyed as one frame");
        } else if (s > 0 && (!prevKey || *prevKey < s - 1)) {
          --s;
          report("shorter than one frame at " + fpsText + " fps; keyed as one frame, at frame " + std::to_string(s) +
                 " before the next word");
        } else {
          report("shorter than one frame at " + fpsText +
                 " fps, with no frame left between the words around it; not keyed (give it a frame of its own)");
          continue;
        }
        e = s + 1;
      }
      const bool touchesPrevious = last && *last >= s;

      std::vector<Slot> slots;
      for (const PhonemeSlot& ps : pronunciations[i].slots) {
        if (!ps.hold) {
          slots.push_back({schema.groupOf(ps.phoneme), ps.phoneme, false});
        } else if (!slots.empty()) {
          slots.push_back({slots.back().viseme, slots.back().phoneme, true});
        } else if (touchesPrevious && lastViseme) {
          // A leading apostrophe ("'aguage") holds the previous word's last viseme (§5.4).
          slots.push_back({*lastViseme, Phoneme::AX, true});
        } else {
          report("leading apostrophe, but no word ends where this one starts, so there is no viseme to hold; ignored");
        }
      }
      if (slots.empty()) {
        report("no phonemes; word not keyed");
        continue;
      }
      const int duration = e - s;  // the thesis' `durata`
      if (static_cast<std::size_t>(duration) < slots.size()) {
        std::string dropped;
        const std::size_t before = slots.size();
        while (slots.size() > static_cast<std::size_t>(duration)) {
          const std::size_t k = pickSlotToDrop(slots);
          dropped += (dropped.empty() ? "" : " ") + slotText(slots[k]);
          slots.erase(slots.begin() + static_cast<std::ptrdiff_t>(k));
        }
        report(std::to_string(before) + " slots in " + std::to_string(duration) +
               " frames: dropped " + dropped + " (thesis §3.5.5)");
      }
      const int n = static_cast<int>(slots.size());  // the thesis' `total`
      const int parity = duration / n;               // parity.quot: frames per slot
      const int remainder = duration % n;            // to the first slot
      const int forcing = s - parity;
      const double dominance = word.dominance.value_or(options.dominance.value_or(kClassicDominance));

      // Overlapping words: the later word wins the frames it covers. The chart is in speaking
      // order, so an earlier word still open at `s` is cut off there (its keys from `s` on go),
      // which keeps every key at or before the latest word's end and the final rest key last.
      timeline.erase(s, std::numeric_limits<int>::max());
      if (!last) {
        // First word: the rest key one slot before it, clamped to frame 0; a word starting at
        // frame 0 has none (nothing comes before it to interpolate from).
        const int rest = std::max(forcing, 0);
        if (rest < s) timeline.setFull(rest, -1, 0.0);
      } else if (forcing >= *last) {
        // A pause before the word: the previous phrase returns to rest at its end, and every
        // target is keyed 0 one slot before this word (`if (forcing > last || forcing == last)`).
        timeline.setFull(*last, -1, 0.0);
        timeline.setFull(forcing, -1, 0.0);
      } else if (*lastViseme != slots.front().viseme) {
        // Too close to the previous word for a rest key: only the first viseme is keyed, at
        // half the dominance, at `forcing` or, if the previous word has a key there or later,
        // at the first free frame after that key, so that none of its keys is overwritten.
        int c = forcing;
        if (const auto prevKey = timeline.lastBefore(s); prevKey && c <= *prevKey) c = *prevKey + 1;
        if (c < s) timeline.setOne(c, slots.front().viseme, dominance * kCorrectionFactor);
      }
      int frame = s;
      for (int h = 0; h < n; ++h) {
        timeline.setFull(frame, slots[static_cast<std::size_t>(h)].viseme, dominance);
        frame += parity + (h == 0 ? remainder : 0);
      }
      last = e;
      lastViseme = slots.back().viseme;
    }
    if (last) timeline.setFull(*last, -1, 0.0);  // the last phrase returns to rest

    for (std::size_t g = 0; g < schema.groups.size(); ++g) {
      Track track;
      track.target = map.targets[g];
      track.group = schema.groups[g].name;
      for (const auto& [frame, pose] : timeline.poses()) {
        if (pose[g]) track.keys.push_back({static_cast<double>(frame), *pose[g]});
      }
      anim.tracks.push_back(std::move(track));
    }
    if (!timeline.poses().empty()) {
      anim.firstFrame = timeline.poses().begin()->first;
      anim.lastFrame = timeline.poses().rbegin()->first;
    }
    return anim;
  }
};

}  // namespace

namespace detail {

void checkKeyframeInput(const TimingChart& chart, const std::vector<Pronunciation>& pronunciations,
                     const VisemeSchema& schema, const TargetMap& map,
                     const KeyframeOptions& options) {
  if (!(options.fps > 0.0) || !std::isfinite(options.fps)) {
    throw InvalidArgument("keyframe: fps must be > 0 frames per second, got " +
                          detail::formatDecimal(options.fps, 0));
  }
  if (options.dominance && !(*options.dominance >= 0.0 && *options.dominance <= 1.0)) {
    throw InvalidArgument("keyframe: dominance must be in [0, 1], got " +
                          detail::formatDecimal(*options.dominance, 0));
  }
  if (pronunciations.size() != chart.words.size()) {
    throw InvalidArgument("keyframe: " + std::to_string(pronunciations.size()) +
                          " pronunciations for " + std::to_string(chart.words.size()) + " words");
  }
  if (map.targets.size() != schema.groups.size()) {
    throw InvalidArgument("keyframe: the target map has " + std::to_string(map.targets.size()) +
                          " targets but schema " + schema.name + " has " +
                          std::to_string(schema.groups.size()) + " groups");
  }
  for (std::size_t i = 0; i < chart.words.size(); ++i) {
    const auto& d = chart.words[i].dominance;
    if (d && !(*d >= 0.0 && *d <= 1.0)) {
      throw InvalidArgument("keyframe: word " + std::to_string(i + 1) + " '" +
                            chart.words[i].text + "': dominance must be in [0, 1], got " +
                            detail::formatDecimal(*d, 0));
    }
  }
}

}  // namespace detail

const std::vector<KeyframeStrategyInfo>& keyframeStrategies() {
  static const std::vector<KeyframeStrategyInfo> table = [] {
    std::vector<KeyframeStrategyInfo> t;
    t.push_back({std::string(detail::kNaturalStrategyName),
                 "coarticulated motion from the aligned phones: shapes blend and anticipate, lips "
                 "close on every p, b, m, no one-frame flicker (the default of sync and batch)",
                 detail::kNaturalDominance, detail::naturalParams().leadMs,
                 [] { return detail::makeNaturalStrategy(); }});
    t.push_back({std::string(kClassicName),
                 "the 2002 thesis' algorithm: each word's phonemes spread evenly over its frames, "
                 "leftover frames to the first (the default of keys)",
                 kClassicDominance, 0.0,
                 []() -> std::unique_ptr<KeyframeStrategy> { return std::make_unique<ClassicStrategy>(); }});
    return t;
  }();
  return table;
}

std::vector<std::string> keyframeStrategyNames() {
  std::vector<std::string> names;
  for (const auto& s : keyframeStrategies()) names.push_back(s.name);
  return names;
}

const KeyframeStrategyInfo& keyframeStrategyInfo(std::string_view name) {
  for (const auto& s : keyframeStrategies()) {
    if (s.name == name) return s;
  }
  throw InvalidArgument("keyframe: unknown strategy '" + std::string(name) + "' (known: " +
                        joined(keyframeStrategyNames(), ", ") + ")");
}

std::unique_ptr<KeyframeStrategy> makeKeyframeStrategy(std::string_view name) {
  return keyframeStrategyInfo(name).make();
}

std::string keyframeStrategyHelp() {
  std::string out;
  for (const auto& s : keyframeStrategies()) out += (out.empty() ? "" : "; ") + s.name + " = " + s.description;
  return out;
}

}  // namespace speaku2::core
