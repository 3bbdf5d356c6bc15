// The expression layer's rules, one test each: onset, hold and decay, intensity, cross-fade,
// clipped transitions, the line's emotion, the question cue, blinks, the closure rule, and
// nothing at all for a chart without emotions.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>

#include "speaku2/core/error.hpp"
#include "speaku2/core/expression_layer.hpp"
#include "speaku2/core/keys_json.hpp"
#include "speaku2/core/keys_output.hpp"
#include "speaku2/core/phoneme.hpp"

namespace speaku2::core {
namespace {

using ::testing::HasSubstr;

std::size_t indexOf(std::string_view target) {
  const auto& t = expressionTargets();
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i].name == target) return i;
  }
  ADD_FAILURE() << "no expression target " << target;
  return 0;
}

TimedWord word(const char* text, double s, double e, const char* emotion = "", std::optional<double> intensity = {}) {
  TimedWord w;
  w.text = text;
  w.startSec = s;
  w.endSec = e;
  w.emotion = emotion;
  w.emotionIntensity = intensity;
  return w;
}

ExpressionOptions noCueNoBlinks() {
  ExpressionOptions o;
  o.blinks = false;
  o.questionCue = false;
  return o;
}

const ExpressionParams& params() { return expressionParams(); }
double happySmile() { return findEmotion("happy")->weights[indexOf("mouthSmileLeft")]; }
double sadFrown() { return findEmotion("sad")->weights[indexOf("mouthFrownLeft")]; }

TEST(EmotionEnvelope, RisesBeforeTheWordHoldsAndDecaysAfterIt) {
  TimingChart chart;
  chart.words = {word("so", 0.5, 1.0), word("glad", 1.0, 1.5, "happy"), word("now", 1.5, 3.0, "neutral")};
  const EmotionCurve curve(chart, noCueNoBlinks(), params());
  const std::size_t smile = indexOf("mouthSmileLeft");
  const double onset = params().onsetSec, decay = params().decaySec;
  EXPECT_EQ(curve.at(1.0 - onset - 0.01)[smile], 0.0);
  EXPECT_NEAR(curve.at(1.0 - onset / 2)[smile], happySmile() / 2, 1e-9);  // smoothstep(0.5) = 0.5
  EXPECT_NEAR(curve.at(1.0)[smile], happySmile(), 1e-9);
  EXPECT_NEAR(curve.at(1.3)[smile], happySmile(), 1e-9);
  EXPECT_NEAR(curve.at(1.5)[smile], happySmile(), 1e-9);
  EXPECT_NEAR(curve.at(1.5 + decay / 2)[smile], happySmile() / 2, 1e-9);
  EXPECT_EQ(curve.at(1.5 + decay + 0.01)[smile], 0.0);
  EXPECT_NEAR(curve.endSec(), 1.5 + decay, 1e-9);
  // The onset is about 0.2-0.3 s and the decay about 0.3-0.5 s (issue 24).
  EXPECT_GE(onset, 0.2);
  EXPECT_LE(onset, 0.3);
  EXPECT_GE(decay, 0.3);
  EXPECT_LE(decay, 0.5);
}

TEST(EmotionEnvelope, IntensityScalesThePose) {
  TimingChart chart;
  chart.words = {word("glad", 1.0, 1.5, "happy", 0.5)};
  const EmotionCurve curve(chart, noCueNoBlinks(), params());
  EXPECT_NEAR(curve.at(1.2)[indexOf("mouthSmileLeft")], happySmile() * 0.5, 1e-9);
}

TEST(EmotionEnvelope, ConsecutiveEmotionsCrossFadeIntoTheNextWord) {
  TimingChart chart;
  chart.words = {word("glad", 1.0, 1.5, "happy"), word("sorry", 1.5, 2.0, "sad")};
  const EmotionCurve curve(chart, noCueNoBlinks(), params());
  const std::size_t smile = indexOf("mouthSmileLeft"), frown = indexOf("mouthFrownLeft");
  const double start = 1.5 - params().crossfadeSec;
  EXPECT_NEAR(curve.at(start)[smile], happySmile(), 1e-9);
  EXPECT_EQ(curve.at(start)[frown], 0.0);
  const double mid = 1.5 - params().crossfadeSec / 2;
  EXPECT_NEAR(curve.at(mid)[smile], happySmile() / 2, 1e-9);
  EXPECT_NEAR(curve.at(mid)[frown], sadFrown() / 2, 1e-9);
  EXPECT_NEAR(curve.at(1.5)[smile], 0.0, 1e-9);
  EXPECT_NEAR(curve.at(1.5)[frown], sadFrown(), 1e-9);
  // A target both poses use never overshoots them: a cross-fade blends, it does not add.
  const std::size_t inner = indexOf("browInnerUp");
  const double sadInner = findEmotion("sad")->weights[inner];
  for (double t = start; t <= 1.5; t += 0.01) EXPECT_LE(curve.at(t)[inner], sadInner + 1e-12);
}

TEST(EmotionEnvelope, ATransitionNeverStartsBeforeThePreviousEnds) {
  // "oh" is sad for 0.1 s: its decay would begin before its onset ended.
  TimingChart chart;
  chart.words = {word("oh", 0.3, 0.4, "sad"), word("well", 0.4, 1.0, "happy")};
  const EmotionCurve curve(chart, noCueNoBlinks(), params());
  double previous = -1.0;
  // The curve is continuous: no 5 ms step changes it by more than a smooth transition allows
  // (under 8.5% of the pose's weight; an eased 0.25 s onset peaks at about 7.5%).
  for (double t = 0.0; t <= 2.0; t += 0.005) {
    const double v = curve.at(t)[indexOf("mouthSmileLeft")];
    if (previous >= 0.0) {
      EXPECT_LT(std::abs(v - previous), 0.085 * happySmile()) << "at " << t;
    }
    previous = v;
  }
}

TEST(EmotionEnvelope, TheLineEmotionFillsUntaggedWordsAndNeutralStaysNeutral) {
  TimingChart chart;
  chart.words = {word("one", 0.5, 1.0), word("two", 1.0, 1.5, "neutral"), word("three", 1.5, 4.0)};
  ExpressionOptions o = noCueNoBlinks();
  o.lineEmotion = "sad";
  const EmotionCurve curve(chart, o, params());
  const std::size_t frown = indexOf("mouthFrownLeft");
  EXPECT_NEAR(curve.at(0.7)[frown], sadFrown(), 1e-9);
  // "two" is neutral: the decay after "one" ends, and only then does "three" rise again.
  EXPECT_NEAR(curve.at(1.0 + params().decaySec)[frown], 0.0, 1e-9);
  EXPECT_LT(curve.at(1.0 + params().decaySec / 2)[frown], sadFrown());
  EXPECT_NEAR(curve.at(3.0)[frown], sadFrown(), 1e-9);
}

TEST(QuestionCue, RaisesTheBrowsOverTheLastWordsOfAQuestion) {
  TimingChart chart;
  chart.words = {word("are", 0.5, 0.8), word("you", 0.8, 1.1), word("there", 1.1, 1.6), word("now", 3.0, 3.4)};
  ExpressionOptions o = noCueNoBlinks();
  o.questionCue = true;
  o.questionEnds = {false, false, true, false};
  const EmotionCurve curve(chart, o, params());
  const std::size_t brow = indexOf("browOuterUpLeft");
  const double full = findEmotion("interrogative")->weights[brow] * params().questionIntensity;
  EXPECT_EQ(curve.at(0.5)[brow], 0.0);                 // "are" is not among the last 2 words
  EXPECT_NEAR(curve.at(0.9)[brow], full, 1e-9);        // "you"
  EXPECT_NEAR(curve.at(1.6)[brow], full, 1e-9);        // to the end of "there"
  EXPECT_EQ(curve.at(3.2)[brow], 0.0);                 // decayed before "now"
  o.questionCue = false;
  EXPECT_TRUE(EmotionCurve(chart, o, params()).empty());
  // Without script information, a chart word ending in '?' ends a question.
  chart.words[2].text = "there?";
  ExpressionOptions fromText = noCueNoBlinks();
  fromText.questionCue = true;
  EXPECT_NEAR(EmotionCurve(chart, fromText, params()).at(0.9)[brow], full, 1e-9);
}

TEST(Blinks, AreSeededAtNaturalRatesAndLengths) {
  TimingChart chart;
  for (int i = 0; i < 60; ++i) chart.words.push_back(word("la", i * 0.5, i * 0.5 + 0.5));  // 30 s, no pause
  const auto a = scheduleBlinks(chart, 30.0, 7, params());
  EXPECT_EQ(a.size(), scheduleBlinks(chart, 30.0, 7, params()).size());
  const auto b = scheduleBlinks(chart, 30.0, 7, params());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].startSec, b[i].startSec);
  ASSERT_GE(a.size(), 5u);  // 30 s at one per 2-6 s
  ASSERT_LE(a.size(), 16u);
  EXPECT_LE(a.front().startSec, params().blinkMaxSec);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_GE(a[i].durationSec, 0.10);
    EXPECT_LE(a[i].durationSec, 0.15);
    EXPECT_LE(a[i].startSec + a[i].durationSec, 30.0);
    if (i > 0) {
      EXPECT_GE(a[i].startSec - a[i - 1].startSec, params().blinkMinSec - 1e-9);
      EXPECT_LE(a[i].startSec - a[i - 1].startSec, params().blinkMaxSec + 1e-9);
    }
  }
  // Another line (other words) blinks elsewhere.
  TimingChart other = chart;
  other.words[0].text = "lo";
  EXPECT_NE(scheduleBlinks(other, 30.0, 7, params()).front().startSec, a.front().startSec);
}

TEST(Blinks, MoveIntoPauses) {
  // A word every 0.6 s with a 0.3 s pause after each: every blink finds a pause within reach.
  TimingChart chart;
  for (int i = 0; i < 40; ++i) chart.words.push_back(word("la", i * 0.6, i * 0.6 + 0.3));
  for (const auto& b : scheduleBlinks(chart, 24.0, 3, params())) {
    const double inWord = std::fmod(b.startSec, 0.6);
    EXPECT_GE(inWord, 0.3 - 1e-9) << "blink at " << b.startSec << " starts inside a word";
    EXPECT_LE(inWord + b.durationSec, 0.6 + 1e-9) << "blink at " << b.startSec << " runs into the next word";
  }
}

/// A "ten" schema animation whose lip-closure track is fully closed at frames 40-44.
Animation closedLipsAt40(const VisemeSchema& schema) {
  Animation anim;
  anim.fps = 25.0;
  for (const auto& g : schema.groups) anim.tracks.push_back({g.name, g.name, {}});
  const auto closure = static_cast<std::size_t>(schema.groupOf(Phoneme::p));
  anim.tracks[closure].keys = {{36, 0.0}, {40, 1.0}, {44, 1.0}, {48, 0.0}};
  anim.firstFrame = 36;
  anim.lastFrame = 48;
  return anim;
}

TEST(ExpressionLayer, MouthCornersGiveWayToALipClosure) {
  const VisemeSchema schema = loadSchema("ten");
  Animation anim = closedLipsAt40(schema);
  TimingChart chart;
  chart.words = {word("happy", 1.0, 2.5, "happy")};
  addExpressionLayer(anim, chart, schema, defaultExpressionMap(), noCueNoBlinks());
  const auto track = [&](std::string_view name) -> const Track& {
    for (const auto& t : anim.expressionTracks) {
      if (t.group == name) return t;
    }
    throw std::runtime_error("no track " + std::string(name));
  };
  EXPECT_NEAR(track("mouthSmileLeft").valueAt(42), 0.0, 1e-9);  // closed: the smile gives way
  EXPECT_NEAR(track("mouthSmileLeft").valueAt(55), happySmile(), 0.005);
  EXPECT_NEAR(track("cheekSquintLeft").valueAt(42), findEmotion("happy")->weights[indexOf("cheekSquintLeft")], 0.005);
  EXPECT_EQ(track("mouthSmileLeft").target, "mouthSmileLeft");
  for (const auto& t : anim.expressionTracks) {
    for (const auto& k : t.keys) {
      EXPECT_EQ(k.frame, std::round(k.frame));
      EXPECT_GE(k.value, 0.0);
      EXPECT_LE(k.value, 1.0);
    }
  }
  EXPECT_GE(anim.lastFrame, (2.5 + params().decaySec) * 25.0 - 1.0);
}

TEST(ExpressionLayer, KeysFollowThePerFrameCurveWithinTolerance) {
  const VisemeSchema schema = loadSchema("ten");
  Animation anim = closedLipsAt40(schema);
  TimingChart chart;
  chart.words = {word("oh", 0.5, 1.5, "surprised"), word("no", 1.5, 2.5, "afraid")};
  addExpressionLayer(anim, chart, schema, defaultExpressionMap(), noCueNoBlinks());
  const EmotionCurve curve(chart, noCueNoBlinks(), params());
  for (const auto& t : anim.expressionTracks) {
    const std::size_t i = indexOf(t.group);
    for (int f = 0; f <= static_cast<int>(anim.lastFrame); ++f) {
      if (expressionTargets()[i].role == ExpressionRole::Mouth) continue;  // the closure rule
      EXPECT_NEAR(t.valueAt(f), curve.at(f / 25.0)[i], 0.0041) << t.group << " frame " << f;
    }
  }
}

TEST(ExpressionLayer, BlinksCloseTheLidsFully) {
  const VisemeSchema schema = loadSchema("ten");
  Animation anim = closedLipsAt40(schema);
  TimingChart chart;
  chart.words = {word("hello", 0.5, 9.5)};
  ExpressionOptions o;
  o.questionCue = false;
  addExpressionLayer(anim, chart, schema, defaultExpressionMap(), o);
  ASSERT_EQ(anim.expressionTracks.size(), 2u);  // eyeBlinkLeft, eyeBlinkRight
  double peak = 0.0;
  for (const auto& k : anim.expressionTracks[0].keys) peak = std::max(peak, k.value);
  EXPECT_EQ(peak, 1.0);
  EXPECT_EQ(anim.expressionTracks[0].group, "eyeBlinkLeft");
}

TEST(ExpressionLayer, NoEmotionNoQuestionNoBlinksAddsNothing) {
  const VisemeSchema schema = loadSchema("ten");
  Animation anim = closedLipsAt40(schema);
  const Animation before = anim;
  TimingChart chart;
  chart.words = {word("hello", 1.0, 1.5), word("there", 1.5, 2.0, "neutral")};
  addExpressionLayer(anim, chart, schema, defaultExpressionMap(), noCueNoBlinks());
  EXPECT_TRUE(anim.expressionTracks.empty());
  EXPECT_EQ(anim.firstFrame, before.firstFrame);
  EXPECT_EQ(anim.lastFrame, before.lastFrame);
  EXPECT_EQ(formatKeysJson(anim), formatKeysJson(before));
}

TEST(ExpressionLayer, TargetsTheMapLeavesOutAreListed) {
  const VisemeSchema schema = loadSchema("ten");
  Animation anim = closedLipsAt40(schema);
  TimingChart chart;
  chart.words = {word("glad", 1.0, 2.0, "happy")};
  const ExpressionMap map = parseExpressionMap("cheekSquintLeft\t-\ncheekSquintRight\t-\nmouthSmileLeft\tsmile_L\n", "m.tsv");
  addExpressionLayer(anim, chart, schema, map, noCueNoBlinks());
  EXPECT_EQ(anim.expressionMissing, (std::vector<std::string>{"cheekSquintLeft", "cheekSquintRight"}));
  bool renamed = false;
  for (const auto& t : anim.expressionTracks) renamed = renamed || (t.target == "smile_L" && t.group == "mouthSmileLeft");
  EXPECT_TRUE(renamed);
  const EmotionPose& happy = *findEmotion("happy");
  EXPECT_EQ(missingExpressionTargets(happy, {"mouthSmileLeft", "mouthSmileRight", "cheekSquintLeft",
                                             "cheekSquintRight", "eyeSquintLeft", "eyeSquintRight",
                                             "browOuterUpLeft"}),
            (std::vector<std::string>{"browOuterUpRight"}));
}

TEST(ExpressionLayer, KeysJsonAndMelCarryTheExpressions) {
  const VisemeSchema schema = loadSchema("ten");
  Animation anim = closedLipsAt40(schema);
  anim.expressionNode = "face_expressions";
  TimingChart chart;
  chart.words = {word("glad", 1.0, 2.0, "happy")};
  addExpressionLayer(anim, chart, schema, defaultExpressionMap(), noCueNoBlinks());
  const std::string json = formatKeysJson(anim);
  EXPECT_THAT(json, HasSubstr("\"expression_blendshape\": \"face_expressions\""));
  EXPECT_THAT(json, HasSubstr("\"mouthSmileLeft\": [[0, 0.0], "));
  const Animation back = parseKeysJson(json, "a.keys.json");
  ASSERT_EQ(back.expressionTracks.size(), anim.expressionTracks.size());
  for (std::size_t t = 0; t < back.expressionTracks.size(); ++t) {
    EXPECT_EQ(back.expressionTracks[t].target, anim.expressionTracks[t].target);
    EXPECT_EQ(back.expressionTracks[t].group, anim.expressionTracks[t].group);
    ASSERT_EQ(back.expressionTracks[t].keys.size(), anim.expressionTracks[t].keys.size());
    for (std::size_t k = 0; k < back.expressionTracks[t].keys.size(); ++k) {
      EXPECT_EQ(back.expressionTracks[t].keys[k].value, anim.expressionTracks[t].keys[k].value);
    }
  }
  EXPECT_EQ(back.expressionNode, "face_expressions");
  const std::string mel = formatMel(anim);
  EXPECT_THAT(mel, HasSubstr("string $expressionNode = \"face_expressions\";"));
  EXPECT_THAT(mel, HasSubstr("if (`attributeExists \"mouthSmileLeft\" $expressionNode`) {"));
  EXPECT_THAT(mel, HasSubstr("-attribute \"mouthSmileLeft\" $expressionNode;"));
  EXPECT_THAT(mel, HasSubstr("has no expression target \" + stringArrayToString($missing, \", \")"));
  anim.expressionNode = "1bad";
  EXPECT_THAT([&] { (void)formatMel(anim); },
              ::testing::ThrowsMessage<InvalidArgument>(HasSubstr("mel: '1bad' is not a Maya node name")));
}

// --brows prosody: the words that stand out by pitch and loudness raise the brows, the
// strongest first and not two within prosody_min_gap_sec; short words and the rest do not.
TEST(ProsodyBrows, TheProminentWordsAreChosenStrongestFirstAndApart) {
  TimingChart chart;
  chart.words = {word("one", 0.0, 0.4), word("two", 0.5, 0.9), word("three", 1.0, 1.4),
                 word("a", 1.5, 1.55), word("five", 3.0, 3.5), word("six", 3.6, 4.0)};
  const ExpressionParams& p = params();
  std::vector<WordProsody> prosody(chart.words.size());
  prosody[1] = {p.prosodySemitones * 2.0, 0.0};              // score 2: chosen
  prosody[2] = {p.prosodySemitones * 1.6, 0.0};              // 1.6, but 0.5 s after "two"
  prosody[3] = {p.prosodySemitones * 5.0, p.prosodyDb * 5};  // too short to raise the brows
  prosody[4] = {std::nullopt, p.prosodyDb * 1.5};            // unvoiced, loud enough: 1.5
  prosody[5] = {p.prosodySemitones * 1.0, 0.0};              // 1.0: under the threshold
  EXPECT_EQ(prominentWords(chart, prosody, p), (std::vector<std::size_t>{1, 4}));
  EXPECT_TRUE(prominentWords(chart, {}, p).empty());
  EXPECT_THAT([&] { (void)prominentWords(chart, {WordProsody{}}, p); },
              ::testing::ThrowsMessage<InvalidArgument>(HasSubstr("1 prosody values for 6 words")));
}

TEST(ProsodyBrows, ARaiseRisesBeforeTheWordHoldsOverItAndFallsAfter) {
  TimingChart chart;
  chart.words = {word("so", 0.5, 1.0), word("really", 1.0, 1.6), word("now", 3.0, 3.4)};
  const ExpressionParams& p = params();
  ExpressionOptions o = noCueNoBlinks();
  o.prosody = {WordProsody{0.0, 0.0}, WordProsody{p.prosodySemitones * 2.0, 0.0}, WordProsody{0.0, 0.0}};
  const EmotionCurve curve(chart, o, p);
  for (const char* target : {"browInnerUp", "browOuterUpLeft", "browOuterUpRight"}) {
    const std::size_t t = indexOf(target);
    EXPECT_EQ(curve.at(1.0 - p.prosodyOnsetSec - 0.01)[t], 0.0) << target;
    EXPECT_GT(curve.at(1.0 - p.prosodyOnsetSec / 2)[t], 0.0) << target;
    EXPECT_NEAR(curve.at(1.3)[t], p.prosodyBrow, 1e-9) << target;
    EXPECT_GT(curve.at(1.6 + p.prosodyDecaySec / 2)[t], 0.0) << target;
    EXPECT_EQ(curve.at(1.6 + p.prosodyDecaySec + 0.01)[t], 0.0) << target;
    EXPECT_EQ(curve.at(3.2)[t], 0.0) << target;  // "now" does not stand out
  }
  EXPECT_EQ(curve.at(1.3)[indexOf("mouthSmileLeft")], 0.0);  // only the brows
  // Without prosody values (the default), no raise.
  EXPECT_EQ(EmotionCurve(chart, noCueNoBlinks(), p).at(1.3)[indexOf("browInnerUp")], 0.0);
}

}  // namespace
}  // namespace speaku2::core
