// Lost-place recovery's pieces (align/src/acoustic_anchors.hpp): the script's language model
// (checked by PocketSphinx itself: it must load it and recognise a bundled clip's words with
// it) and the cuts before runs of words recognised right.
#include "acoustic_anchors.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "align_fixture.hpp"
#include "pocketsphinx_decoder.hpp"
#include "speaku2/align/acoustic_aligner.hpp"
#include "speaku2/core/phoneme.hpp"

using ::testing::HasSubstr;

namespace speaku2::align::detail {
namespace {

/// Words recognised one after another, `sec` each, no pauses, from startSec.
std::vector<RecognisedWord> heardInARow(const std::vector<std::string>& names, double startSec, double sec) {
  std::vector<RecognisedWord> out;
  for (const auto& n : names) {
    out.push_back({n, startSec, startSec + sec});
    startSec += sec;
  }
  return out;
}

std::vector<std::string> split(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

TEST(AnchorCuts, OneRunWithoutPausesHasNoCut) {
  const auto script = split("a b c d e f g h i j k l");
  const auto heard = heardInARow(script, 0.0, 0.5);  // 6 s
  const auto cuts = anchorCuts(heard, script, 3, 2.0, 0.0, 6.0);
  // One long run: cuts inside a run only at pauses, and there are none; the run starts at
  // word 0, which is no cut (nothing before it).
  EXPECT_TRUE(cuts.empty());
}

TEST(AnchorCuts, CutsBeforeARunAfterMisrecognisedWords) {
  // Script words 3-5 recognised as something else: the run from word 6 on is a cut, at the
  // start of its first recognised word.
  const auto script = split("a b c d e f g h i j k l");
  auto names = script;
  names[3] = "x";
  names[4] = "y";
  names[5] = "z";
  const auto heard = heardInARow(names, 0.0, 0.5);
  const auto cuts = anchorCuts(heard, script, 3, 2.0, 0.0, 6.0);
  ASSERT_EQ(cuts.size(), 1u);
  EXPECT_EQ(cuts[0].word, 6u);
  EXPECT_DOUBLE_EQ(cuts[0].sec, 3.0);
}

TEST(AnchorCuts, ARunShorterThanTheMinimumIsNoCut) {
  const auto script = split("a b c d e f g h i j k l");
  auto names = script;
  names[3] = "x";
  names[6] = "y";  // words 4-5 recognised right: a run of 2
  names[7] = "z";
  const auto heard = heardInARow(names, 0.0, 0.5);
  const auto cuts = anchorCuts(heard, script, 3, 1.0, 0.0, 6.0);
  ASSERT_EQ(cuts.size(), 1u) << "only the run from word 8 on";
  EXPECT_EQ(cuts[0].word, 8u);
}

TEST(AnchorCuts, InsideARunOnlyAtAPauseAndThenAtItsCentre) {
  const auto script = split("a b c d e f g h");
  auto heard = heardInARow(script, 0.0, 0.5);
  for (std::size_t k = 4; k < heard.size(); ++k) {  // 0.4 s of silence before word 4
    heard[k].startSec += 0.4;
    heard[k].endSec += 0.4;
  }
  const auto cuts = anchorCuts(heard, script, 3, 1.0, 0.0, heard.back().endSec);
  ASSERT_EQ(cuts.size(), 1u);
  EXPECT_EQ(cuts[0].word, 4u);
  EXPECT_NEAR(cuts[0].sec, 2.2, 1e-9);
}

TEST(AnchorCuts, WordsLeftOutOrAddedShiftTheMatchNotTheCuts) {
  // Recognition skips script word 2 and adds a word after word 8: the runs still line up with
  // the script's own positions.
  const auto script = split("a b c d e f g h i j k l m n");
  std::vector<std::string> names = {"a", "b", "d", "e", "f", "g", "h", "i", "extra", "j", "k", "l", "m", "n"};
  names[5] = "q";  // "g" misrecognised: the run d e f ends, a new one starts at h
  const auto heard = heardInARow(names, 0.0, 0.5);
  const auto cuts = anchorCuts(heard, script, 3, 1.0, 0.0, 7.0);
  ASSERT_FALSE(cuts.empty());
  std::size_t last = 0;
  for (const auto& c : cuts) {
    EXPECT_GT(c.word, last);
    last = c.word;
    // The cut is where the recognised script word starts.
    bool found = false;
    for (const auto& h : heard) found = found || (h.name == script[c.word] && h.startSec == c.sec);
    EXPECT_TRUE(found) << c.word;
  }
  EXPECT_EQ(cuts[0].word, 3u) << "the run d e f after the skipped c";
}

TEST(AnchorCuts, SpacingFromEachOtherAndFromTheEnds) {
  const auto script = split("a b c d e f g h i j k l m n o p");
  auto names = script;
  names[1] = names[5] = names[9] = names[13] = "x";  // runs c-e, g-i, k-m: cuts before 2, 6, 10
  const auto heard = heardInARow(names, 0.0, 0.5);  // 8 s
  EXPECT_EQ(anchorCuts(heard, script, 3, 0.5, 0.0, 8.0).size(), 3u);
  const auto spaced = anchorCuts(heard, script, 3, 2.5, 0.0, 8.0);
  ASSERT_EQ(spaced.size(), 1u) << "cuts at 1, 3 and 5 s: only 3 s keeps 2.5 s from the start, the last cut and the end";
  EXPECT_EQ(spaced[0].word, 6u);
}

TEST(AnchorCuts, NothingToMatch) {
  EXPECT_TRUE(anchorCuts({}, split("a b c"), 3, 1.0, 0.0, 5.0).empty());
  EXPECT_TRUE(anchorCuts(heardInARow(split("a b c"), 0, 1), {}, 3, 1.0, 0.0, 5.0).empty());
}

TEST(ScriptLanguageModel, CountsItsNGrams) {
  const std::string lm = scriptLanguageModel(split("the cat saw the dog"));
  // <s> </s> the cat saw dog; bigrams <s>-the the-cat cat-saw saw-the the-dog dog-</s>;
  // trigrams: 5.
  EXPECT_THAT(lm, HasSubstr("ngram 1=6\n")) << lm;
  EXPECT_THAT(lm, HasSubstr("ngram 2=6\n")) << lm;
  EXPECT_THAT(lm, HasSubstr("ngram 3=5\n")) << lm;
  EXPECT_THAT(lm, HasSubstr("\\end\\"));
  EXPECT_TRUE(scriptLanguageModel({}).empty());
}

TEST(ScriptLanguageModel, PocketSphinxRecognisesAClipsWordsWithIt) {
  if (!AcousticAligner::modelInstalled()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // LJ001-0001's own words, under their spellings as decoder names: most of them come back
  // from the n-gram search in the script's order.
  const auto p = testing::prepare("LJ001-0001");
  PsDecoder dec(SPEAKU2_DEFAULT_PS_MODEL, PsSettings{});
  std::vector<std::string> names;
  for (std::size_t i = 0; i < p.input.words.size(); ++i) {
    std::string name = "w" + std::to_string(i);
    std::vector<std::string> phones;
    for (const auto& s : p.input.pronunciations[i].slots) {
      if (!s.hold) phones.emplace_back(core::toArpabet(s.phoneme));
    }
    // The same spelling twice is one decoder word.
    for (std::size_t k = 0; k < i; ++k) {
      if (p.input.words[k].text == p.input.words[i].text) name = names[k];
    }
    dec.addWord(name, phones);
    names.push_back(name);
  }
  std::vector<std::int16_t> pcm;
  for (float x : p.signal.samples) pcm.push_back(std::int16_t(std::lround(std::clamp(x, -1.0f, 1.0f) * 32767.0f)));
  std::vector<RecognisedWord> heard;
  for (const auto& s : dec.recognise(scriptLanguageModel(names), pcm)) {
    if (!s.filler()) heard.push_back({s.word.substr(0, s.word.find('(')), 0.0, 0.0});
  }
  std::size_t inOrder = 0, k = 0;
  for (const auto& h : heard) {
    while (k < names.size() && names[k] != h.name) ++k;
    if (k < names.size()) ++inOrder, ++k;
  }
  EXPECT_GE(double(inOrder), 0.8 * double(names.size())) << inOrder << " of " << names.size();
}

}  // namespace
}  // namespace speaku2::align::detail
