// Script tokenizer: numbers, ordinals, abbreviations, hyphens, apostrophes, pauses (docs/g2p.md,
// "Text to phonemes"), and the tokens' pronunciations through the Phonemizer.
#include "speaku2/core/script.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "speaku2/core/error.hpp"
#include "speaku2/core/numbers.hpp"
#include "speaku2/core/phonemizer.hpp"

namespace speaku2::core {
namespace {

using ::testing::HasSubstr;

/// The spoken words, space separated, a "|" before each word that follows a pause.
std::string spoken(const std::vector<ScriptWord>& words) {
  std::string out;
  for (const auto& w : words) {
    if (!out.empty()) out += ' ';
    if (w.pauseBefore) out += "| ";
    out += w.text;
  }
  return out;
}

struct TokenCase {
  const char* name;
  const char* script;
  const char* expected;  // spoken(), "|" = pause before the next word
};

void PrintTo(const TokenCase& c, std::ostream* os) { *os << c.script; }

class TokenizeTest : public ::testing::TestWithParam<TokenCase> {};

TEST_P(TokenizeTest, SpeaksTheScript) {
  EXPECT_EQ(spoken(tokenizeScript(GetParam().script)), GetParam().expected);
}

INSTANTIATE_TEST_SUITE_P(
    Scripts, TokenizeTest,
    ::testing::Values(
        TokenCase{"year", "In 1999 we met", "In nineteen ninety nine we met"},
        TokenCase{"year_oh", "since 1905", "since nineteen oh five"},
        TokenCase{"year_2001", "in 2001", "in two thousand one"},
        TokenCase{"ordinal", "the 3rd time", "the third time"},
        TokenCase{"ordinals", "21st and 4TH and 12th", "twenty first and fourth and twelfth"},
        TokenCase{"digit", "4 cats", "four cats"},
        TokenCase{"thousands", "1,000 ships", "one thousand ships"},
        TokenCase{"decimal", "3.5 metres", "three point five metres"},
        TokenCase{"leading_zero", "agent 007", "agent zero zero seven"},
        TokenCase{"letters_and_digits", "mp3 player", "mp three player"},
        TokenCase{"doctor", "Dr. Smith is here", "doctor Smith is here"},
        TokenCase{"mister", "Mr. Jones, Mrs. Jones", "mister Jones | missus Jones"},
        TokenCase{"abbreviation_without_period", "Mr Bean", "mister Bean"},
        TokenCase{"abbreviation_ends_sentence", "Ask Dr. Then go.", "Ask doctor Then go"},
        TokenCase{"initialism", "the U.S. army", "the you ess army"},
        TokenCase{"e_g", "fruit, e.g. apples", "fruit | for example apples"},
        TokenCase{"symbols", "salt & pepper 5 %", "salt and pepper five percent"},
        TokenCase{"dollars", "it cost $5,000.", "it cost five thousand dollars"},
        TokenCase{"one_dollar", "$1 each", "one dollar each"},
        TokenCase{"dollars_and_cents", "$2.50, $1.01", "two dollars and fifty cents | one dollar and one cent"},
        TokenCase{"cents_only", "only $0.99", "only ninety nine cents"},
        TokenCase{"amount_is_no_year", "\xC2\xA3" "1999 for it", "one thousand nine hundred ninety nine pounds for it"},
        TokenCase{"euros_decimal", "\xE2\x82\xAC" "2.5 million in 2024", "two point five million euros in twenty twenty four"},
        TokenCase{"dollar_million", "$1 Million", "one Million dollars"},
        TokenCase{"lone_currency_symbol", "the $ sign", "the sign"},
        TokenCase{"hyphenated", "a well-known jack-in-the-box", "a well known jack in the box"},
        TokenCase{"dash_is_a_pause", "wait -- now", "wait | now"},
        TokenCase{"em_dash_is_a_pause", "wait\xE2\x80\x94now", "wait | now"},
        TokenCase{"apostrophe_kept", "ev'ry 'aguage", "ev'ry 'aguage"},
        TokenCase{"contractions_kept", "isn't my name's", "isn't my name's"},
        TokenCase{"curly_apostrophe", "isn\xE2\x80\x99t it", "isn't it"},
        TokenCase{"decades", "the '80s and the 1990s", "the eighties and the nineteen nineties"},
        TokenCase{"negative", "It was -4, then -3.5 (-2)", "It was minus four | then minus three point five | minus two"},
        TokenCase{"minus_is_no_hyphen", "5-10 and 5 - 3", "five to ten and five | three"},
        TokenCase{"time_of_day", "At 2:30, 12:05 or 4:00.", "At two thirty | twelve oh five or four o'clock"},
        TokenCase{"ratio_is_no_time", "3:1", "three | one"},
        TokenCase{"emoji_not_spoken", "hi \xF0\x9F\x98\x80 there \xE2\x9D\xA4\xEF\xB8\x8F!", "hi there"},
        TokenCase{"lone_apostrophes_dropped", "rock ' n ' roll", "rock n roll"},
        TokenCase{"comma_period", "Hello, world. Yes!", "Hello | world | Yes"},
        TokenCase{"semicolon_colon_question", "a; b: c? d", "a | b | c | d"},
        TokenCase{"ellipsis", "well\xE2\x80\xA6 no", "well | no"},
        TokenCase{"parentheses", "one (two) three", "one | two | three"},
        TokenCase{"line_break", "first line\nsecond line", "first line | second line"},
        TokenCase{"leading_punctuation_is_no_pause", "... \"Hi,\" she said", "Hi | she said"},
        TokenCase{"quotes_are_no_pause", "say \"cheese\" now", "say cheese now"},
        TokenCase{"empty", " .,;\n ", ""}),
    [](const auto& paramInfo) { return std::string(paramInfo.param.name); });

TEST(Tokenize, StageDirectionsInBracketsAreNotSpoken) {
  // "[laughs]" is what the actor does, not says: before, it was pronounced and aligned, and
  // squeezed the next word ("Printing" of the demo 0.23 s late).
  std::vector<std::string> directions;
  const auto words = tokenizeScript("[laughs] Hello, [door slams] there (quietly) now", "s", &directions);
  EXPECT_EQ(spoken(words), "Hello | there | quietly | now");
  EXPECT_THAT(directions, ::testing::ElementsAre("[laughs]", "[door slams]"));
  // Not a direction: a bracket that does not close on its line only marks a pause, as before.
  EXPECT_EQ(spoken(tokenizeScript("one [two\nthree] four", "s", &directions)), "one | two | three | four");
  EXPECT_TRUE(directions.empty());
  EXPECT_TRUE(tokenizeScript("[sighs]", "s", &directions).empty());
  EXPECT_THAT(directions, ::testing::ElementsAre("[sighs]"));
}

TEST(Tokenize, TokensWithNothingToSayAreListedWithTheirLines) {
  // An emoji or "!!!" gives no word (not said, as keys keys nothing for such a chart word); the
  // caller notes each. Pause marks between words and stage directions are not listed.
  const std::string script = "Hello \U0001F600 there !!!\nwell - ... \u2014 \"so\" [sighs] # (yes) \u2026 ?!";
  const auto unsaid = unsaidTokens(script, "s");
  std::vector<std::string> typed;
  for (const auto& t : unsaid) typed.push_back(t.typed + "@" + std::to_string(t.line));
  EXPECT_THAT(typed, ::testing::ElementsAre("\U0001F600@1", "!!!@1", "#@2", "?!@2"));
  EXPECT_EQ(spoken(tokenizeScript(script, "s")), "Hello there | well | so | yes");
  EXPECT_TRUE(unsaidTokens("in being comparatively modern.", "s").empty());
}

TEST(Tokenize, KeepsTheTypedTokenLineAndTokenIndex) {
  const auto words = tokenizeScript("Dr. Who\nin 1999, well-known");
  ASSERT_EQ(words.size(), 8u);
  EXPECT_EQ(words[0].text, "doctor");
  EXPECT_EQ(words[0].typed, "Dr.");
  EXPECT_EQ(words[0].tokenIndex, 0u);
  EXPECT_FALSE(words[1].pauseBefore) << "the period of Dr. is not a pause";
  EXPECT_EQ(words[1].line, 1u);
  EXPECT_EQ(words[2].text, "in");
  EXPECT_EQ(words[2].line, 2u);
  EXPECT_TRUE(words[2].pauseBefore);
  for (std::size_t i = 3; i <= 5; ++i) {
    EXPECT_EQ(words[i].typed, "1999");
    EXPECT_EQ(words[i].tokenIndex, 3u) << "the expansions of one token share its index";
  }
  EXPECT_EQ(words[6].text, "well");
  EXPECT_EQ(words[6].typed, "well-known");
  EXPECT_TRUE(words[6].pauseBefore);
  EXPECT_EQ(words[7].text, "known");
  EXPECT_FALSE(words[7].pauseBefore) << "a hyphen inside a word is not a pause";
  EXPECT_EQ(words[7].tokenIndex, 4u);
}

TEST(Tokenize, NonUtf8NamesTheFileLineAndByte) {
  try {
    tokenizeScript("fine\ncaf\xE9 au lait", "scene1.txt");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("script: scene1.txt: line 2, byte 4: invalid UTF-8 byte 0xE9"));
    EXPECT_THAT(e.what(), HasSubstr("save the script as UTF-8"));
  }
}

/// `text` as a UTF-16 file: byte order mark, then the code units, little or big endian.
std::string utf16File(std::u16string_view text, bool bigEndian) {
  std::string bytes;
  for (const char16_t unit : std::u16string(u"\uFEFF") + std::u16string(text)) {
    const char lo = static_cast<char>(unit & 0xFF);
    const char hi = static_cast<char>(unit >> 8);
    bytes += bigEndian ? std::string{hi, lo} : std::string{lo, hi};
  }
  return bytes;
}

class Utf16ScriptTest : public ::testing::TestWithParam<bool> {};

TEST_P(Utf16ScriptTest, IsReadLikeTheSameScriptInUtf8) {
  // Notepad's "Unicode": UTF-16 LE with FF FE; "Unicode big endian": FE FF.
  const std::string bytes = utf16File(u"Caf\u00E9 at 1999,\r\nwell-known \U0001F600 ok.\r\n", GetParam());
  const auto words = tokenizeScript(bytes, "take1.txt");
  EXPECT_EQ(spoken(words), spoken(tokenizeScript("Caf\xC3\xA9 at 1999,\r\nwell-known \xF0\x9F\x98\x80 ok.\r\n")));
  ASSERT_GE(words.size(), 6u);
  EXPECT_EQ(words[0].text, "Caf\xC3\xA9");
  EXPECT_EQ(words.back().line, 2u);
}

INSTANTIATE_TEST_SUITE_P(ByteOrders, Utf16ScriptTest, ::testing::Values(false, true),
                         [](const auto& tp) { return tp.param ? "big_endian" : "little_endian"; });

TEST(Tokenize, Utf16WithAnOddNumberOfBytesNamesTheFile) {
  try {
    tokenizeScript(utf16File(u"hello", false) + "x", "cut.txt");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("script: cut.txt: UTF-16 file has an odd number of bytes (truncated?)"));
    EXPECT_THAT(e.what(), HasSubstr("save the script as UTF-8"));
  }
}

TEST(Tokenize, AccentedLettersStayInTheWord) {
  EXPECT_EQ(spoken(tokenizeScript("na\xC3\xAFve caf\xC3\xA9")), "na\xC3\xAFve caf\xC3\xA9");
}

// ---- Numbers as read aloud ---------------------------------------------------------------

struct NumberCase {
  const char* token;
  const char* words;  // "" = not a number token
};

void PrintTo(const NumberCase& c, std::ostream* os) { *os << c.token; }

class NumberTokenTest : public ::testing::TestWithParam<NumberCase> {};

TEST_P(NumberTokenTest, ReadsAloud) {
  const auto words = numberTokenWords(GetParam().token);
  std::string joined;
  if (words) {
    for (const auto& w : *words) joined += (joined.empty() ? "" : " ") + w;
  }
  EXPECT_EQ(joined, GetParam().words);
}

INSTANTIATE_TEST_SUITE_P(
    Tokens, NumberTokenTest,
    ::testing::Values(NumberCase{"0", "zero"}, NumberCase{"4", "four"}, NumberCase{"13", "thirteen"},
                      NumberCase{"21", "twenty one"}, NumberCase{"100", "one hundred"},
                      NumberCase{"999", "nine hundred ninety nine"},
                      NumberCase{"1000", "one thousand"}, NumberCase{"1999", "nineteen ninety nine"},
                      NumberCase{"1900", "nineteen hundred"}, NumberCase{"2000", "two thousand"},
                      NumberCase{"2007", "two thousand seven"},
                      NumberCase{"2024", "twenty twenty four"},
                      NumberCase{"12345", "twelve thousand three hundred forty five"},
                      NumberCase{"1,000,000", "one million"}, NumberCase{"3.14", "three point one four"},
                      NumberCase{"1st", "first"}, NumberCase{"2nd", "second"}, NumberCase{"3rd", "third"},
                      NumberCase{"11th", "eleventh"}, NumberCase{"22nd", "twenty second"},
                      NumberCase{"100th", "one hundredth"}, NumberCase{"007", "zero zero seven"},
                      NumberCase{"abc", ""}, NumberCase{"1,00", ""},
                      NumberCase{"1990s", "nineteen nineties"}, NumberCase{"80s", "eighties"},
                      NumberCase{"'90s", "nineties"}, NumberCase{"1900's", "nineteen hundreds"},
                      NumberCase{"9:05", "nine oh five"}, NumberCase{"11:45", "eleven forty five"},
                      NumberCase{"6s", "sixes"}, NumberCase{"10S", "tens"}, NumberCase{"'s", ""}));

// ---- Tokens through the pronouncer: contractions are words, the trick's apostrophes holds --

TEST(TokenizeAndPronounce, ContractionsAreNormalWordsAndTrickApostrophesHold) {
  const Phonemizer phonemizer{PhonemizerOptions{}};
  if (phonemizer.dictionarySize() == 0) GTEST_SKIP() << "CMUdict (pocketsphinx-en-us) not installed";
  std::vector<std::string> out;
  for (const auto& w : tokenizeScript("Isn't my name's ev'ry 'aguage, Dr. 3rd?")) {
    const auto p = phonemizer.pronounce(w.text);
    out.push_back(w.text + "=" + formatSlots(p.slots) + "/" + std::string(toString(p.source)));
  }
  EXPECT_THAT(out, ::testing::ElementsAre("Isn't=IH z AH n t/dict", "my=m AY/dict",
                                          "name's=n EY m z/dict", "ev'ry=EH v ' r IY/rules",
                                          "'aguage=' AE g w IH j/rules", "doctor=d AA k t ER/dict",
                                          "third=TH ER d/dict"));
}

}  // namespace
}  // namespace speaku2::core
