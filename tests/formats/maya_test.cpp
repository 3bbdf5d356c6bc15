// Maya exports cannot be run here (no Maya), so they are checked against the documented grammar:
// the .anim file against Autodesk's "ANIM file format" description (animImportExport plug-in,
// Maya 2016+ help "ANIM file format"), the MEL script against setKeyframe's documented flags.
// The parsers below accept only what those documents allow and give back the keys, which must
// equal the animation's keys.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "export_fixture.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/keyframe.hpp"
#include "speaku2/core/keys_output.hpp"
#include "speaku2/formats/rig_scripts.hpp"

using ::testing::HasSubstr;

namespace speaku2::formats {
namespace {

struct ParsedCurve {
  std::string attribute, leaf, node;
  std::vector<core::Key> keys;
};

struct ParsedAnim {
  std::map<std::string, std::string> header;
  std::vector<ParsedCurve> curves;
};

double number(const std::string& s, const std::string& where) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0') throw std::runtime_error(where + ": '" + s + "' is not a number");
  return v;
}

bool isInt(const std::string& s) { return std::regex_match(s, std::regex("-?[0-9]+")); }

// Statements of the .anim grammar: every line without a brace ends in ';', tokens are
// whitespace separated; "//" and "#" start comments.
ParsedAnim parseAnim(const std::string& text) {
  static const std::set<std::string> kTimeUnits = {"game", "film", "pal", "ntsc", "show", "palf",
                                                   "ntscf", "hour", "min", "sec", "millisec"};
  static const std::set<std::string> kLinearUnits = {"mm", "cm", "m", "km", "in", "ft", "yd", "mi"};
  static const std::set<std::string> kAngularUnits = {"rad", "deg", "min", "sec"};
  static const std::set<std::string> kInfinity = {"constant", "linear", "cycle", "cycleRelative", "oscillate"};
  static const std::set<std::string> kTangents = {"spline", "linear", "fast", "slow", "flat", "step",
                                                  "stepnext", "fixed", "clamped", "plateau", "auto"};
  ParsedAnim out;
  enum class State { Header, Curve, AnimData, Keys } state = State::Header;
  int lineNo = 0;
  for (std::string line : testing::lines(text)) {
    ++lineNo;
    const std::string where = "line " + std::to_string(lineNo);
    for (const char* c : {"//", "#"}) {
      const auto at = line.find(c);
      if (at != std::string::npos) line.erase(at);
    }
    std::istringstream in(line);
    std::vector<std::string> tok;
    for (std::string t; in >> t;) tok.push_back(t);
    if (tok.empty()) continue;
    const bool brace = line.find('{') != std::string::npos || line.find('}') != std::string::npos;
    if (!brace) {
      if (tok.back().back() != ';') throw std::runtime_error(where + ": statement without ';'");
      tok.back().pop_back();
      if (tok.back().empty()) tok.pop_back();
    }
    if (tok == std::vector<std::string>{"}"}) {
      if (state == State::Keys) state = State::AnimData;
      else if (state == State::AnimData) state = State::Header;
      else throw std::runtime_error(where + ": unbalanced '}'");
      continue;
    }
    if (state == State::Header) {
      if (tok[0] == "anim") {
        // anim attrName leafAttrName nodeName depth childCount attrIndex;
        if (tok.size() != 7 || !isInt(tok[4]) || !isInt(tok[5]) || !isInt(tok[6])) {
          throw std::runtime_error(where + ": anim needs attr leaf node and three integers");
        }
        out.curves.push_back({tok[1], tok[2], tok[3], {}});
        state = State::Curve;
        continue;
      }
      if (tok.size() != 2) throw std::runtime_error(where + ": header keyword takes one value");
      const std::string& k = tok[0];
      const std::string& v = tok[1];
      if (k == "timeUnit") {
        if (!kTimeUnits.count(v) && !std::regex_match(v, std::regex("[0-9.]+fps"))) {
          throw std::runtime_error(where + ": timeUnit " + v);
        }
      } else if (k == "linearUnit") {
        if (!kLinearUnits.count(v)) throw std::runtime_error(where + ": linearUnit " + v);
      } else if (k == "angularUnit") {
        if (!kAngularUnits.count(v)) throw std::runtime_error(where + ": angularUnit " + v);
      } else if (k == "startTime" || k == "endTime" || k == "startUnitless" || k == "endUnitless") {
        number(v, where);
      } else if (k != "animVersion" && k != "mayaVersion") {
        throw std::runtime_error(where + ": unknown header keyword " + k);
      }
      out.header[k] = v;
    } else if (state == State::Curve) {
      if (tok != std::vector<std::string>{"animData", "{"}) throw std::runtime_error(where + ": expected animData {");
      state = State::AnimData;
    } else if (state == State::AnimData) {
      if (tok == std::vector<std::string>{"keys", "{"}) {
        state = State::Keys;
        continue;
      }
      if (tok.size() != 2) throw std::runtime_error(where + ": animData keyword takes one value");
      const std::string& k = tok[0];
      const std::string& v = tok[1];
      const bool ok = (k == "input" && (v == "time" || v == "unitless")) ||
                      (k == "output" && (v == "time" || v == "linear" || v == "angular" || v == "unitless")) ||
                      (k == "weighted" && (v == "0" || v == "1")) ||
                      ((k == "preInfinity" || k == "postInfinity") && kInfinity.count(v)) ||
                      ((k == "inputUnit" || k == "outputUnit") && !v.empty()) ||
                      (k == "tangentType" && kTangents.count(v));
      if (!ok) throw std::runtime_error(where + ": animData " + k + " " + v);
    } else {
      // time value inTangent outTangent tanLocked weightLocked [breakdown] (+ angle/weight pairs
      // after a fixed tangent).
      if (tok.size() < 6) throw std::runtime_error(where + ": key needs at least 6 fields");
      if (!kTangents.count(tok[2]) || !kTangents.count(tok[3])) throw std::runtime_error(where + ": tangent type");
      size_t expected = 6 + (tok.size() >= 7 ? 1 : 0);
      if (tok[2] == "fixed") expected += 2;
      if (tok[3] == "fixed") expected += 2;
      if (tok.size() != expected) throw std::runtime_error(where + ": key has " + std::to_string(tok.size()) + " fields");
      for (size_t i = 4; i < 7 && i < tok.size(); ++i) {
        if (tok[i] != "0" && tok[i] != "1") throw std::runtime_error(where + ": flag " + tok[i]);
      }
      out.curves.back().keys.push_back({number(tok[0], where), number(tok[1], where)});
    }
  }
  if (state != State::Header) throw std::runtime_error("unterminated animData block");
  for (const char* required : {"animVersion", "mayaVersion"}) {
    if (!out.header.count(required)) throw std::runtime_error(std::string("missing ") + required);
  }
  return out;
}

TEST(MayaAnim, FollowsTheDocumentedGrammarAndCarriesEveryKey) {
  const auto context = testing::ljContext();
  const std::string text = formatMayaAnim(context.animation);
  const ParsedAnim anim = parseAnim(text);
  EXPECT_EQ(anim.header.at("animVersion"), "1.1");
  EXPECT_EQ(anim.header.at("timeUnit"), "film");  // 24 fps
  EXPECT_DOUBLE_EQ(number(anim.header.at("startTime"), "startTime"), context.animation.firstFrame);
  EXPECT_DOUBLE_EQ(number(anim.header.at("endTime"), "endTime"), context.animation.lastFrame);
  size_t t = 0;
  for (const auto& track : context.animation.tracks) {
    if (track.keys.empty()) continue;
    ASSERT_LT(t, anim.curves.size());
    const auto& curve = anim.curves[t++];
    EXPECT_EQ(curve.leaf, track.target);
    EXPECT_EQ(curve.attribute, "weight." + track.target);
    EXPECT_EQ(curve.node, "visemes");
    ASSERT_EQ(curve.keys.size(), track.keys.size()) << track.target;
    for (size_t k = 0; k < track.keys.size(); ++k) {
      EXPECT_DOUBLE_EQ(curve.keys[k].frame, track.keys[k].frame);
      EXPECT_NEAR(curve.keys[k].value, track.keys[k].value, 5e-7);
    }
  }
  EXPECT_EQ(t, anim.curves.size());
  EXPECT_GT(anim.curves.size(), 5u);
}

TEST(MayaAnim, ParserRejectsWhatTheGrammarForbids) {
  const std::string good = formatMayaAnim(testing::ljContext().animation);
  auto broken = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    const auto at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    s.replace(at, from.size(), to);
    return s;
  };
  EXPECT_THAT([&] { (void)parseAnim(broken("output unitless;", "output weights;")); },
              ::testing::ThrowsMessage<std::runtime_error>(::testing::HasSubstr(": animData output weights")));
  EXPECT_THAT([&] { (void)parseAnim(broken(" linear linear 1 1 0;", " linear bezier 1 1 0;")); },
              ::testing::ThrowsMessage<std::runtime_error>(::testing::HasSubstr(": tangent type")));
  EXPECT_THAT([&] { (void)parseAnim(broken("timeUnit film;", "timeUnit film")); },
              ::testing::ThrowsMessage<std::runtime_error>(::testing::HasSubstr("statement without ';'")));
}

// The time unit table is core::mayaTimeUnit's (tests/core/keys_output_test.cpp); the .anim file
// writes it, and refuses a rate Maya has none for instead of writing a unit Maya cannot read.
TEST(MayaAnim, TimeUnitIsMayasNameForTheRate) {
  auto animation = testing::ljContext().animation;
  for (const auto& [fps, unit] : std::vector<std::pair<double, std::string>>{
           {25, "pal"}, {29.97, "29.97fps"}, {12, "12fps"}}) {
    animation.fps = fps;
    EXPECT_EQ(parseAnim(formatMayaAnim(animation)).header.at("timeUnit"), unit) << fps;
  }
}

TEST(MayaAnim, RateMayaHasNoUnitForIsRejected) {
  auto animation = testing::ljContext().animation;
  animation.fps = 27;
  EXPECT_THAT([&] { (void)formatMayaAnim(animation); },
              ::testing::ThrowsMessage<InvalidArgument>(::testing::HasSubstr("no time unit for 27 fps")));
}

TEST(MayaAnim, NodeNameMayaCannotHaveIsRejected) {
  auto animation = testing::ljContext().animation;
  animation.blendshapeNode = "1node";  // Maya would rename it _1node: no curve would connect
  EXPECT_THAT([&] { (void)formatMayaAnim(animation); },
              ::testing::ThrowsMessage<InvalidArgument>(::testing::HasSubstr("'1node' is not a Maya node name")));
  animation.blendshapeNode = "char1:visemes";
  EXPECT_NO_THROW(formatMayaAnim(animation));
}

// MEL: the documented setKeyframe flags (-time, -value, -inTangentType, -outTangentType,
// -attribute) on the blendShape node, linear tangents, one key per animation key.
TEST(MayaMel, SetKeyframeStatementsCarryEveryKeyWithDocumentedFlags) {
  const auto context = testing::ljContext();
  const std::string mel = core::formatMel(context.animation);
  int depth = 0;
  for (char c : mel) {
    if (c == '{') ++depth;
    if (c == '}') --depth;
    ASSERT_GE(depth, 0);
  }
  EXPECT_EQ(depth, 0);
  const std::regex setKey(
      R"re(^\s*setKeyframe -time (-?[0-9.]+) -value (-?[0-9.eE+-]+) -inTangentType linear -outTangentType linear -attribute "([A-Za-z_][A-Za-z0-9_]*)" \$node;$)re");
  std::map<std::string, std::vector<core::Key>> keys;
  for (const auto& line : testing::lines(mel)) {
    std::smatch m;
    if (line.find("setKeyframe") != std::string::npos) {
      ASSERT_TRUE(std::regex_match(line, m, setKey)) << line;
      keys[m[3]].push_back({std::stod(m[1]), std::stod(m[2])});
    }
  }
  EXPECT_THAT(mel, HasSubstr("currentUnit -time film;"));
  EXPECT_THAT(mel, HasSubstr("string $node = \"visemes\";"));
  size_t total = 0;
  for (const auto& track : context.animation.tracks) {
    const auto& got = keys[track.target];
    ASSERT_EQ(got.size(), track.keys.size()) << track.target;
    for (size_t k = 0; k < got.size(); ++k) {
      EXPECT_DOUBLE_EQ(got[k].frame, track.keys[k].frame);
      EXPECT_NEAR(got[k].value, track.keys[k].value, 5e-7);
    }
    total += got.size();
  }
  EXPECT_EQ(total, context.animation.keyCount());
}

}  // namespace
}  // namespace speaku2::formats
