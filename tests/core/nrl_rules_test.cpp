// The NRL letter-to-sound rule engine (thesis §4.3.1; Wasser's english.c).
#include <algorithm>
#include "speaku2/core/nrl_rules.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "speaku2/core/error.hpp"
#include "speaku2/core/phonemizer.hpp"

namespace speaku2::core {
namespace {

using ::testing::HasSubstr;

std::string nrl(const std::vector<Phoneme>& phonemes) {
  std::vector<PhonemeSlot> slots;
  for (const Phoneme ph : phonemes) slots.push_back(PhonemeSlot{ph, false});
  return formatSlots(slots);
}

// ---- The built-in table on known words --------------------------------------------------

struct WordCase {
  const char* word;
  const char* expected;  // NRL symbols
  const char* why;
};

class BuiltinRulesTest : public ::testing::TestWithParam<WordCase> {};

TEST_P(BuiltinRulesTest, TranslatesWord) {
  const auto& c = GetParam();
  EXPECT_EQ(nrl(NrlRules::builtin().translate(c.word)), c.expected) << c.why;
}

INSTANTIATE_TEST_SUITE_P(
    Words, BuiltinRulesTest,
    ::testing::Values(
        WordCase{"IN", "IH n", "thesis §4.3.1: Nothing[IN]Anything = IHn"},
        WordCase{"HELLO", "h EH l OW", "thesis §4.3.1: H before a vowel is h; LL -> l"},
        WordCase{"hello", "h EH l OW", "input is upper-cased"},
        WordCase{"CAT", "k AE t", "plain letters"},
        WordCase{"SHIP", "SH IH p", "digraph SH"},
        WordCase{"THING", "TH IH NG", "TH and NG"},
        WordCase{"PHONE", "f OW n", "PH -> f; O^% (consonant + suffix E) -> OW; final E silent"},
        WordCase{"KNIGHT", "n AY t", "Nothing[K]N silent; IGH -> AY"},
        WordCase{"WHO", "h UW", "[WHO] -> h UW"},
        WordCase{"WHERE", "WH EH r", "[WHERE] -> WH EH r"},
        WordCase{"ONE", "w AH n", "Nothing[ONE] -> w AH n"},
        WordCase{"THE", "DH AX", "Nothing[THE]Nothing"},
        WordCase{"OF", "AX v", "[OF]Nothing"},
        WordCase{"NATION", "n EY SH AX n", "A^+# -> EY; TI before O -> SH; I[ON] -> AX n"},
        WordCase{"MUSIC", "m y UW z IH k", "U -> y UW; #[S]# -> z"},
        WordCase{"BABY", "b EY b IY", "#:^[Y]Nothing -> IY"},
        WordCase{"HOPED", "h OW p t", "#:^E[D]Nothing -> t after a voiceless consonant"},
        WordCase{"BOXES", "b OW k s IH z", "O^% (X + ES) -> OW; #:X[ES]Nothing -> IH z"},
        WordCase{"PLAYED", "p l EY IH t",
                 "english.c counts Y as a consonant: A^% (Y + ED) -> EY, then Y -> IH"},
        WordCase{"DON'T", "d OW n t", "the [ON'T] rule reads the apostrophe"},
        WordCase{"JOHN'S", "j AA n z", "punct .['S] after a voiced consonant -> z"},
        WordCase{"WELL-KNOWN", "w EH l k n OW n",
                 "'-' is silent but not a blank, so Nothing[K]N does not fire (the tokenizer "
                 "splits hyphenated words before they reach the rules)"}));

TEST(NrlRules, BuiltinTableHasAllRulesOfTheReference) {
  // core/data/lang/en/letter_rules.tsv header: 355 rules = 10 punctuation + 345 letter rules.
  const auto& rules = NrlRules::builtin().rules();
  EXPECT_EQ(rules.size(), 355u);
  std::size_t punct = 0;
  for (const auto& r : rules) punct += r.group == 0 ? 1 : 0;
  EXPECT_EQ(punct, 10u);
}

TEST(NrlRules, StepsRecordWhichLettersEachRuleConsumed) {
  const auto steps = NrlRules::builtin().apply("HELLO");
  ASSERT_EQ(steps.size(), 5u);
  EXPECT_EQ(steps[2].begin, 2u);
  EXPECT_EQ(steps[2].end, 3u);
  EXPECT_EQ(steps[3].rule->left, "L");  // L[L] = (silent)
  EXPECT_TRUE(steps[3].rule->output.empty());
  const auto in = NrlRules::builtin().apply("IN");
  ASSERT_EQ(in.size(), 1u);  // one rule consumed both letters
  EXPECT_EQ(in[0].end, 2u);
}

TEST(NrlRules, NoStepStraddlesABarrier) {
  // "faily" reads "ai" as one vowel; with a barrier after "fa" (the apostrophe of fa'ily) the
  // a and the i are translated apart, each still seeing the other as its context.
  const auto& rules = NrlRules::builtin();
  const auto plain = rules.apply("faily");
  EXPECT_TRUE(std::any_of(plain.begin(), plain.end(), [](const NrlStep& s) { return s.begin < 2 && s.end > 2; }));
  const auto split = rules.apply("faily", {2});
  for (const auto& s : split) EXPECT_FALSE(s.begin < 2 && s.end > 2) << s.begin << "-" << s.end;
  // A whole-word rule ("THIS") cannot span it either; a barrier at a word's edge changes nothing.
  for (const auto& s : rules.apply("this", {2})) EXPECT_FALSE(s.begin < 2 && s.end > 2);
  EXPECT_EQ(rules.apply("hello", {0}).size(), rules.apply("hello").size());
  EXPECT_EQ(rules.apply("hello", {5}).size(), rules.apply("hello").size());
}

TEST(NrlRules, NoMatchingRuleNamesTheCharacterAndWord) {
  try {
    NrlRules::builtin().translate("R2D2");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'2' at position 2 of \"R2D2\""));
    EXPECT_THAT(e.what(), HasSubstr("--lexicon"));
  }
}

// ---- Every context symbol, on a tiny table ------------------------------------------------
// The table has a rule "B" with the context under test that outputs p, then a catch-all B -> b,
// and a catch-all rule for every other letter. The B's phoneme tells whether the context matched.

std::string tableWith(const std::string& left, const std::string& right) {
  std::string t = "B\t" + left + "\tB\t" + right + "\tp\nB\t\tB\t\tb\n";
  for (char c = 'A'; c <= 'Z'; ++c) {
    if (c == 'B') continue;
    t += std::string(1, c) + "\t\t" + std::string(1, c) + "\t\t" +
         (c == 'A' || c == 'E' || c == 'I' || c == 'O' || c == 'U' ? "AX" : "t") + "\n";
  }
  t += "punct\t\t'\t\t(silent)\n";
  return t;
}

struct ContextCase {
  const char* left;
  const char* right;
  const char* word;
  bool matches;
  const char* what;
};

class ContextSymbolTest : public ::testing::TestWithParam<ContextCase> {};

TEST_P(ContextSymbolTest, MatchesAsEnglishC) {
  const auto& c = GetParam();
  const auto rules = NrlRules::parse(tableWith(c.left, c.right), "test table");
  const std::string word = c.word;
  const auto steps = rules.apply(word);
  const NrlStep* bStep = nullptr;
  for (const auto& s : steps) {
    if (word[s.begin] == 'B') bStep = &s;
  }
  ASSERT_NE(bStep, nullptr);
  ASSERT_EQ(bStep->rule->output.size(), 1u);
  EXPECT_EQ(bStep->rule->output[0] == Phoneme::p, c.matches)
      << c.what << ": " << c.left << "[B]" << c.right << " on " << c.word;
}

INSTANTIATE_TEST_SUITE_P(
    Symbols, ContextSymbolTest,
    ::testing::Values(
        ContextCase{"", "", "ABA", true, "Anything"},
        ContextCase{"_", "", "BA", true, "Nothing on the left: word start"},
        ContextCase{"_", "", "AB", false, "Nothing on the left: not at word start"},
        ContextCase{"", "_", "AB", true, "Nothing on the right: word end"},
        ContextCase{"", "_", "BA", false, "Nothing on the right: not at word end"},
        ContextCase{"T", "", "TB", true, "literal letter"},
        ContextCase{"T", "", "SB", false, "literal letter, other letter"},
        ContextCase{"'", "", "'B", true, "literal apostrophe"},
        ContextCase{"#", "", "AB", true, "# one vowel"},
        ContextCase{"_#", "", "AEIB", true, "# is greedy over several vowels"},
        ContextCase{"_#", "", "TAB", false, "# then word start fails after a consonant"},
        ContextCase{"#", "", "TB", false, "# needs a vowel"},
        ContextCase{"#", "", "YB", false, "# : Y is not a vowel in english.c"},
        ContextCase{"_:", "", "B", true, ": zero consonants"},
        ContextCase{"_:", "", "TSB", true, ": several consonants"},
        ContextCase{"_:", "", "ATB", false, ": stops at a vowel"},
        ContextCase{"^", "", "TB", true, "^ one consonant"},
        ContextCase{"^", "", "YB", true, "^ : Y is a consonant"},
        ContextCase{"_^", "", "TTB", false, "^ exactly one consonant"},
        ContextCase{"^", "", "AB", false, "^ not a vowel"},
        ContextCase{".", "", "DB", true, ". voiced consonant D"},
        ContextCase{".", "", "ZB", true, ". voiced consonant Z"},
        ContextCase{".", "", "TB", false, ". T is voiceless"},
        ContextCase{"+", "", "EB", true, "+ front vowel E"},
        ContextCase{"+", "", "YB", true, "+ front vowel Y"},
        ContextCase{"+", "", "AB", false, "+ A is not a front vowel"},
        ContextCase{"", "#", "BA", true, "right #"},
        ContextCase{"", "#_", "BAA", true, "right # greedy"},
        ContextCase{"", "#", "BT", false, "right # needs a vowel"},
        ContextCase{"", ":#", "BTTA", true, "right : then #"},
        ContextCase{"", ":#", "BA", true, "right : zero consonants"},
        ContextCase{"", "^_", "BT", true, "right ^"},
        ContextCase{"", "^", "BA", false, "right ^ needs a consonant"},
        ContextCase{"", ".", "BN", true, "right . voiced"},
        ContextCase{"", ".", "BK", false, "right . K voiceless"},
        ContextCase{"", "+", "BI", true, "right + I"},
        ContextCase{"", "+", "BO", false, "right + O"},
        ContextCase{"", "%", "BE", true, "% suffix E"},
        ContextCase{"", "%_", "BER", true, "% suffix ER"},
        ContextCase{"", "%_", "BES", true, "% suffix ES"},
        ContextCase{"", "%_", "BED", true, "% suffix ED"},
        ContextCase{"", "%_", "BING", true, "% suffix ING"},
        ContextCase{"", "%_", "BELY", true, "% suffix ELY"},
        ContextCase{"", "%_", "BEL", false, "% : E then L is E alone, L not gobbled"},
        ContextCase{"", "%", "BIN", false, "% : IN is not ING"},
        ContextCase{"", "%", "BA", false, "% : no suffix"}));

// ---- Malformed tables -----------------------------------------------------------------

struct BadTableCase {
  const char* text;
  const char* message;
};

class BadTableTest : public ::testing::TestWithParam<BadTableCase> {};

TEST_P(BadTableTest, ThrowsInputErrorWithLine) {
  try {
    NrlRules::parse(GetParam().text, "my_rules.tsv");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(GetParam().message));
  }
}

INSTANTIATE_TEST_SUITE_P(
    Errors, BadTableTest,
    ::testing::Values(
        BadTableCase{"A\t\tA\tAE\n", "g2p: my_rules.tsv: line 1: expected 5 tab-separated columns"},
        BadTableCase{"# comment\n\nAB\t\tA\t\tAE\n", "line 3: group \"AB\""},
        BadTableCase{"A\t\tB\t\tb\n", "line 1: MATCH \"B\" does not start with its group's letter A"},
        BadTableCase{"A\t%\tA\t\tAE\n", "line 1: left context \"%\": symbol '%' is not allowed"},
        BadTableCase{"A\t\tA\t*\tAE\n", "right context \"*\": symbol '*'"},
        BadTableCase{"A\t\tA\t\tAE\nA\t\tA\t\tQQ\n", "line 2: unknown phoneme \"QQ\""},
        BadTableCase{"A\t\ta\t\tAE\n", "must be upper case"},
        BadTableCase{"punct\t\tA\t\tAE\n", "starts with a letter but is in the punct group"},
        BadTableCase{"A\t\tA\t\t\n", "OUTPUT is empty"},
        BadTableCase{"# only comments\n", "my_rules.tsv: no rules found"}));

TEST(NrlRules, FromFileNamesAMissingFile) {
  try {
    NrlRules::fromFile("/nonexistent/rules.tsv");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/rules.tsv"));
  }
}

TEST(NrlRules, UnmatchedLetterInUserTable) {
  const auto rules = NrlRules::parse("A\t\tA\t\tAE\n", "tiny.tsv");
  EXPECT_EQ(nrl(rules.translate("AA")), "AE AE");
  try {
    rules.translate("AB");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'B' at position 2 of \"AB\""));
  }
}

}  // namespace
}  // namespace speaku2::core
