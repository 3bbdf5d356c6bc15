// The natural keyframe strategy: each hard constraint of docs/keyframes.md checked on the
// curves as exported (Track::valueAt of the sparse smooth keys), on hand-made and seeded random
// phone charts; the parameter file's errors; the registry.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

#include "../../core/src/keyframe_natural.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/keyframe.hpp"
#include "speaku2/core/keys_output.hpp"

namespace speaku2::core {
namespace {

using ::testing::HasSubstr;

/// A chart whose words carry ARPAbet phones: {"word", {{"M", 0.10, 0.18}, ...}}.
struct PhoneSpec {
  std::string phone;
  double startSec, endSec;
};
struct WordSpec {
  std::string text;
  std::vector<PhoneSpec> phones;
};

struct Built {
  TimingChart chart;
  std::vector<Pronunciation> prons;
};

Built build(const std::vector<WordSpec>& words) {
  Built b;
  for (const auto& w : words) {
    TimedWord tw;
    tw.text = w.text;
    tw.startSec = w.phones.front().startSec;
    tw.endSec = w.phones.back().endSec;
    Pronunciation p;
    for (const auto& ph : w.phones) {
      b.chart.phones.push_back({ph.phone, ph.startSec, ph.endSec, int(b.chart.words.size()), 1.0});
      p.slots.push_back({*phonemeFromArpabet(ph.phone), false});
    }
    b.chart.words.push_back(tw);
    b.prons.push_back(p);
  }
  return b;
}

class NaturalTest : public ::testing::Test {
 protected:
  NaturalTest() : schema_(loadSchema("sixteen")), map_(defaultTargetMap(schema_)) {}

  Animation animate(const Built& b, KeyframeOptions o = {}) const {
    return makeKeyframeStrategy("natural")->animate(b.chart, b.prons, schema_, map_, o);
  }
  const Track& track(const Animation& a, const std::string& group) const {
    for (const auto& t : a.tracks) {
      if (t.group == group) return t;
    }
    throw std::runtime_error("no group " + group);
  }
  /// The strongest target's group at whole frame f ("" when none is at 0.1 or more).
  static std::string strongest(const Animation& a, int f) {
    std::string best;
    double bv = 0.1;
    for (const auto& t : a.tracks) {
      if (t.valueAt(f) >= bv) {
        bv = t.valueAt(f);
        best = t.group;
      }
    }
    return best;
  }
  static double othersAt(const Animation& a, const std::string& group, int f) {
    double s = 0.0;
    for (const auto& t : a.tracks) {
      if (t.group != group) s += t.valueAt(f);
    }
    return s;
  }
  /// Whether `group` reaches `share` of `peak` on a whole frame inside [start, end] (the nearest
  /// frame for a phone shorter than a frame), with the other targets together under 0.1.
  bool reached(const Animation& a, const std::string& group, double startSec, double endSec, double peak,
               double share = 0.95) const {
    const double fps = a.fps;
    int lo = int(std::ceil(startSec * fps - 1e-9)), hi = int(std::floor(endSec * fps + 1e-9));
    if (lo > hi) lo = hi = int(std::lround((startSec + endSec) / 2 * fps));
    for (int f = lo - 1; f <= hi + 1; ++f) {  // the lead may move it by a frame
      if (track(a, group).valueAt(f) >= share * peak && othersAt(a, group, f) < 0.1) return true;
    }
    return false;
  }
  VisemeSchema schema_;
  TargetMap map_;
};

// "remember": R IH M EH M B ER, the bilabials inside a long word that classic keyed away from
// the sound.
TEST_F(NaturalTest, EveryBilabialClosesInsideItsPhone) {
  const Built b = build({{"remember",
                          {{"R", 0.20, 0.26}, {"IH", 0.26, 0.31}, {"M", 0.31, 0.38}, {"EH", 0.38, 0.47},
                           {"M", 0.47, 0.52}, {"B", 0.52, 0.58}, {"ER", 0.58, 0.75}}}});
  KeyframeOptions o;
  o.leadMs = 0.0;
  const Animation a = animate(b, o);
  EXPECT_TRUE(reached(a, "MPB", 0.31, 0.38, 1.0));
  EXPECT_TRUE(reached(a, "MPB", 0.47, 0.58, 1.0));
  // The vowel between the closures opens: MPB is not held through EH.
  EXPECT_EQ(strongest(a, int(std::lround(0.425 * 24))), "EH");
}

TEST_F(NaturalTest, ShortBilabialGetsTheNearestFrame) {
  // A 25 ms P between two vowels, shorter than a 41.7 ms frame at 24 fps.
  const Built b = build({{"upon", {{"AH", 0.30, 0.40}, {"P", 0.40, 0.425}, {"AA", 0.425, 0.55}, {"N", 0.55, 0.62}}}});
  KeyframeOptions o;
  o.leadMs = 0.0;
  EXPECT_TRUE(reached(animate(b, o), "MPB", 0.40, 0.425, 1.0));
}

TEST_F(NaturalTest, LabiodentalsReachTheirShape) {
  const Built b = build({{"fever", {{"F", 0.30, 0.40}, {"IY", 0.40, 0.52}, {"V", 0.52, 0.57}, {"ER", 0.57, 0.70}}}});
  KeyframeOptions o;
  o.leadMs = 0.0;
  const Animation a = animate(b, o);
  EXPECT_TRUE(reached(a, "FV", 0.30, 0.40, 1.0));
  EXPECT_TRUE(reached(a, "FV", 0.52, 0.57, 1.0));
}

TEST_F(NaturalTest, ClosuresReachTheWordsOwnPeak) {
  Built b = build({{"map", {{"M", 0.30, 0.38}, {"AE", 0.38, 0.50}, {"P", 0.50, 0.58}}}});
  b.chart.words[0].dominance = 0.5;
  KeyframeOptions o;
  o.leadMs = 0.0;
  const Animation a = animate(b, o);
  EXPECT_TRUE(reached(a, "MPB", 0.30, 0.38, 0.5));
  for (const auto& t : a.tracks) {
    for (int f = int(a.firstFrame); f <= int(a.lastFrame); ++f) EXPECT_LE(t.valueAt(f), 0.5 + 1e-3) << t.group;
  }
}

/// Random fast speech: phones of 30-90 ms (about 250-300 words a minute), seeded.
Built randomSpeech(unsigned seed, int phones, bool withPauses) {
  std::mt19937 rng(seed);
  static const char* kPhones[] = {"P", "B", "M", "F", "V", "AA", "IY", "UW", "EH", "T", "D", "N",
                                  "S", "Z", "K", "G", "L", "R", "W", "SH", "TH", "OW", "AE", "ER"};
  std::uniform_int_distribution<int> pick(0, int(std::size(kPhones)) - 1);
  std::uniform_real_distribution<double> dur(0.03, 0.09);
  std::uniform_int_distribution<int> wordLen(1, 6);
  std::bernoulli_distribution pause(withPauses ? 0.2 : 0.0);
  std::vector<WordSpec> words;
  double t = 0.3;
  while (phones > 0) {
    WordSpec w;
    w.text = "w" + std::to_string(words.size());
    for (int n = wordLen(rng); n > 0 && phones > 0; --n, --phones) {
      const double d = dur(rng);
      w.phones.push_back({kPhones[pick(rng)], t, t + d});
      t += d;
    }
    words.push_back(w);
    if (pause(rng)) t += std::uniform_real_distribution<double>(0.05, 0.8)(rng);
  }
  return build(words);
}

TEST_F(NaturalTest, FastSpeechKeepsEveryClosureAndDoesNotFlicker) {
  for (unsigned seed = 1; seed <= 40; ++seed) {
    const Built b = randomSpeech(seed, 60, seed % 2 == 0);
    KeyframeOptions o;
    const Animation a = animate(b, o);
    const double lead = 0.02;  // the default lead
    for (const auto& p : b.chart.phones) {
      const auto ph = *phonemeFromArpabet(p.phone);
      const int g = schema_.groupOf(ph);
      const std::string& group = schema_.groups[std::size_t(g)].name;
      if (group == "MPB" || group == "FV") {
        EXPECT_TRUE(reached(a, group, p.startSec - lead, p.endSec - lead, 1.0))
            << "seed " << seed << " " << p.phone << " at " << p.startSec;
      }
    }
    // No target is the strongest for a single frame, except a closure that the shapes around it
    // squeeze into one frame (the constraint needs it).
    int single = 0, runs = 0;
    std::string singles;
    std::string prev = "#";
    int len = 0;
    for (int f = int(a.firstFrame); f <= int(a.lastFrame) + 1; ++f) {
      const std::string s = f <= int(a.lastFrame) ? strongest(a, f) : "#end";
      if (s == prev) {
        ++len;
        continue;
      }
      if (prev != "#" && !prev.empty()) {
        ++runs;
        if (len < 2 && prev != "MPB" && prev != "FV") {
          ++single;
          singles += " " + prev + "@" + std::to_string(f - 1);
        }
      }
      prev = s;
      len = 1;
    }
    EXPECT_EQ(single, 0) << "seed " << seed << ": " << single << " of " << runs << ":" << singles;
  }
}

TEST_F(NaturalTest, ShortPausesHoldTheMouthLongPausesRest) {
  // "see you" with a 0.15 s pause, then "now" after a 0.8 s pause.
  const Built b = build({{"see", {{"S", 0.30, 0.40}, {"IY", 0.40, 0.60}}},
                         {"you", {{"Y", 0.75, 0.82}, {"UW", 0.82, 1.00}}},
                         {"now", {{"N", 1.80, 1.88}, {"AW", 1.88, 2.10}}}});
  KeyframeOptions o;
  o.leadMs = 0.0;
  const Animation a = animate(b, o);
  const auto maxAt = [&](int f) {
    double m = 0.0;
    for (const auto& t : a.tracks) m = std::max(m, t.valueAt(f));
    return m;
  };
  for (int f = int(std::ceil(0.60 * 24)); f <= int(std::floor(0.75 * 24)); ++f) {
    EXPECT_GT(maxAt(f), 0.2) << "frame " << f << " snapped to rest inside a 0.15 s pause";
  }
  for (int f = int(std::ceil(1.15 * 24)); f <= int(std::floor(1.65 * 24)); ++f) {
    EXPECT_LT(maxAt(f), 0.01) << "frame " << f << " of a 0.8 s pause is not at rest";
  }
  // The line starts and ends at rest, every target keyed.
  for (const auto& t : a.tracks) {
    ASSERT_FALSE(t.keys.empty()) << t.group;
    EXPECT_EQ(t.keys.front().value, 0.0) << t.group;
    EXPECT_EQ(t.keys.back().value, 0.0) << t.group;
    EXPECT_EQ(t.keys.front().frame, a.firstFrame);
    EXPECT_EQ(t.keys.back().frame, a.lastFrame);
  }
}

TEST_F(NaturalTest, RoundingAnticipatesAcrossConsonants) {
  // "stew": S T UW; the lips start rounding during S T, before the vowel.
  const Built b = build({{"stew", {{"S", 0.40, 0.52}, {"T", 0.52, 0.58}, {"UW", 0.58, 0.80}}}});
  KeyframeOptions o;
  o.leadMs = 0.0;
  const Animation a = animate(b, o);
  const Track& ow = track(a, "OW");  // UW's group in the sixteen schema
  EXPECT_GT(ow.valueAt(0.55 * 24), 0.15);
  EXPECT_GT(ow.valueAt(0.55 * 24), ow.valueAt(0.45 * 24));
}

TEST_F(NaturalTest, LoudnessAndArticulationScaleTheOpening) {
  const Built b = build({{"ah", {{"AA", 0.30, 0.60}}}});
  const auto peak = [&](double articulation, double levelDb) {
    KeyframeOptions o;
    o.articulation = articulation;
    o.phoneLevelDb = {levelDb};
    const Animation a = animate(b, o);
    double m = 0.0;
    for (int f = int(a.firstFrame); f <= int(a.lastFrame); ++f) m = std::max(m, track(a, "AA").valueAt(f));
    return m;
  };
  EXPECT_LT(peak(0.0, 0.0), peak(1.0, 0.0));
  EXPECT_LT(peak(1.0, 0.0), peak(1.5, 0.0));
  EXPECT_LT(peak(1.0, -10.0), peak(1.0, 0.0));
  EXPECT_LT(peak(1.0, 0.0), peak(1.0, 6.0));
  EXPECT_LE(peak(2.0, 20.0), 1.0);
}

TEST_F(NaturalTest, LeadMovesShapesAheadOfTheSound) {
  const Built b = build({{"a", {{"AA", 0.30, 0.60}}}, {"map", {{"M", 0.90, 1.00}, {"AE", 1.00, 1.20}}}});
  const auto firstClosedFrame = [&](double leadMs) {
    KeyframeOptions o;
    o.leadMs = leadMs;
    const Animation a = animate(b, o);
    for (int f = int(a.firstFrame); f <= int(a.lastFrame); ++f) {
      if (f > 15 && track(a, "MPB").valueAt(f) >= 0.95) return f;
    }
    return -1;
  };
  EXPECT_EQ(firstClosedFrame(0.0) - firstClosedFrame(84.0), 2);  // 84 ms is two frames at 24 fps
}

TEST_F(NaturalTest, WordTimesOnlyPlacePhonesByDuration) {
  // No phone times: "remember" 0.2-0.75 s; its phonemes share the word by typical durations.
  Built b;
  TimedWord w;
  w.text = "remember";
  w.startSec = 0.20;
  w.endSec = 0.75;
  b.chart.words.push_back(w);
  Pronunciation p;
  for (const char* s : {"r", "IH", "m", "EH", "m", "b", "ER"}) p.slots.push_back({*phonemeFromSymbol(s), false});
  b.prons.push_back(p);
  const Animation a = animate(b);
  int closures = 0;
  bool inClosure = false;
  for (int f = int(a.firstFrame); f <= int(a.lastFrame); ++f) {
    const bool closed = track(a, "MPB").valueAt(f) >= 0.95;
    if (closed && !inClosure) ++closures;
    inClosure = closed;
  }
  EXPECT_EQ(closures, 2);  // the m, and the m b together
  EXPECT_EQ(a.strategy, "natural");
}

TEST_F(NaturalTest, KeysAreSparseSmoothAndInRange) {
  const Built b = randomSpeech(7, 120, true);
  const Animation a = animate(b);
  const double frames = a.lastFrame - a.firstFrame + 1;
  EXPECT_LT(double(a.keyCount()), 0.6 * frames * double(a.tracks.size()));
  for (const auto& t : a.tracks) {
    for (std::size_t k = 1; k < t.keys.size(); ++k) EXPECT_LT(t.keys[k - 1].frame, t.keys[k].frame);
    for (const auto& k : t.keys) EXPECT_TRUE(k.smooth);
    for (double f = a.firstFrame; f <= a.lastFrame; f += 0.25) {
      EXPECT_GE(t.valueAt(f), -0.01) << t.group << " at " << f;
      EXPECT_LE(t.valueAt(f), 1.01) << t.group << " at " << f;
    }
  }
}

TEST_F(NaturalTest, SameInputSameKeys) {
  const Built b = randomSpeech(3, 50, true);
  EXPECT_EQ(formatKeysJson(animate(b)), formatKeysJson(animate(b)));
}

TEST_F(NaturalTest, BadOptionsNameTheValue) {
  const Built b = build({{"a", {{"AA", 0.3, 0.5}}}});
  KeyframeOptions o;
  o.articulation = 2.5;
  EXPECT_THAT([&] { animate(b, o); }, ::testing::ThrowsMessage<InvalidArgument>(HasSubstr("articulation must be in [0, 2], got 2.5")));
  o.articulation = 1.0;
  o.leadMs = -5.0;
  EXPECT_THAT([&] { animate(b, o); }, ::testing::ThrowsMessage<InvalidArgument>(HasSubstr("lead must be in [0, 200] ms, got -5")));
}

TEST(NaturalParams, EmbeddedTableCoversEveryPhoneme) {
  const auto& p = detail::naturalParams();
  for (const Phoneme ph : allPhonemes()) EXPECT_GE(p.classOf[std::size_t(ph)], 0) << symbol(ph);
  EXPECT_TRUE(p.of(Phoneme::p).reach);
  EXPECT_TRUE(p.of(Phoneme::f).reach);
  EXPECT_FALSE(p.of(Phoneme::t).reach);
}

struct BadParams {
  const char* name;
  std::string text;
  const char* message;
};
class NaturalParamsErrors : public ::testing::TestWithParam<BadParams> {};

TEST_P(NaturalParamsErrors, NameFileLineAndRule) {
  EXPECT_THAT([&] { detail::parseNaturalParams(GetParam().text, "my.tsv"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr(GetParam().message)));
}

std::string fullTable() { return std::string(*embeddedData("keyframes/natural.tsv")); }

INSTANTIATE_TEST_SUITE_P(
    Cases, NaturalParamsErrors,
    ::testing::Values(
        BadParams{"columns", "bilabial\tp,b,m\t1\t4\t15\t15\tyes\n", "my.tsv: line 1: expected 8 tab-separated columns"},
        BadParams{"phoneme", "x\tp,QQ\t1\t1\t15\t15\tno\tno\n", "line 1: unknown phoneme 'QQ'"},
        BadParams{"twice", fullTable() + "again\tp\t1\t1\t15\t15\tno\tno\n", "phoneme p is already in class bilabial"},
        BadParams{"missing", "bilabial\tp,b,m\t1\t4\t15\t15\tyes\tno\n", "my.tsv: no class for phonemes IY IH"},
        BadParams{"range", "bilabial\tp,b,m\t1.5\t4\t15\t15\tyes\tno\n", "strength of class bilabial must be a number in [0, 1], got '1.5'"},
        BadParams{"yesno", "bilabial\tp,b,m\t1\t4\t15\t15\tmaybe\tno\n", "line 1: reach must be yes or no"},
        BadParams{"setting", fullTable() + "@speed\t3\n", "unknown setting @speed"}),
    [](const auto& param) { return std::string(param.param.name); });

TEST(KeyframeRegistry, ListsEveryStrategyWithItsDefaults) {
  EXPECT_EQ(keyframeStrategyNames(), (std::vector<std::string>{"natural", "classic"}));
  EXPECT_EQ(keyframeStrategyInfo("classic").defaultDominance, 0.6);
  EXPECT_EQ(keyframeStrategyInfo("natural").defaultDominance, 1.0);
  EXPECT_THAT(keyframeStrategyHelp(), HasSubstr("classic = the 2002 thesis' algorithm"));
  EXPECT_THAT([] { makeKeyframeStrategy("smooth"); },
              ::testing::ThrowsMessage<InvalidArgument>(HasSubstr("unknown strategy 'smooth' (known: natural, classic)")));
}

}  // namespace
}  // namespace speaku2::core
