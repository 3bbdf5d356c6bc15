// Text to phonemes: lexicon, CMUdict (Debian's pocketsphinx-en-us copy), NRL rules, holds.
#include "speaku2/core/phonemizer.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "speaku2/core/dictionary.hpp"
#include "speaku2/core/error.hpp"
#include "scratch_dir.hpp"

namespace speaku2::core {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

const fs::path kData = fs::path(SPEAKU2_SOURCE_DIR) / "tests/core/data/g2p";

/// One Phonemizer per configuration for the whole suite: CMUdict loads once.
const Phonemizer& autoPhonemizer() {
  static const Phonemizer p{PhonemizerOptions{}};
  return p;
}
const Phonemizer& rulesPhonemizer() {
  static const Phonemizer p{[] {
    PhonemizerOptions o;
    o.mode = G2pMode::Rules;
    return o;
  }()};
  return p;
}
const Phonemizer& lexiconPhonemizer() {
  static const Phonemizer p{[] {
    PhonemizerOptions o;
    o.lexiconPath = kData / "lexicon.txt";
    return o;
  }()};
  return p;
}

/// Writes `text` to a fresh file in this test program's scratch folder (removed at exit) and
/// returns its path.
fs::path writeTemp(const std::string& name, const std::string& text) {
  static const test::ScratchDir scratch("g2p-test");
  const fs::path p = scratch.path() / name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

template <typename F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError thrown)";
}

struct PronounceCase {
  const char* word;
  const char* expected;  // NRL symbols, ' = hold
  const char* source;
  const char* why;
};

void PrintTo(const PronounceCase& c, std::ostream* os) { *os << c.word; }

// ---- Rules only: the 2002 behaviour ----------------------------------------------------

class RulesModeTest : public ::testing::TestWithParam<PronounceCase> {};

TEST_P(RulesModeTest, Pronounces) {
  const auto& c = GetParam();
  const auto p = rulesPhonemizer().pronounce(c.word);
  EXPECT_EQ(formatSlots(p.slots), c.expected) << c.why;
  EXPECT_EQ(toString(p.source), c.source);
  EXPECT_TRUE(p.variants.empty());
}

INSTANTIATE_TEST_SUITE_P(
    Words, RulesModeTest,
    ::testing::Values(
        PronounceCase{"IN", "IH n", "rules", "thesis §4.3.1 worked example"},
        PronounceCase{"HELLO", "h EH l OW", "rules", "thesis §4.3.1 worked example"},
        PronounceCase{"hello", "h EH l OW", "rules", "rules mode ignores CMUdict's h AH l OW"},
        PronounceCase{"don't", "d OW n t", "rules", "the [ON'T] rule reads the apostrophe"},
        PronounceCase{"ev'ry", "EH v ' r IY", "rules",
                      "§5.4 trick: hold where the apostrophe stands; EVRY's Y after #:^ -> IY"},
        PronounceCase{"'aguage", "' AE g w IH j", "rules", "§5.4 trick: leading apostrophe"},
        PronounceCase{"Zorblax's", "z AO r b l AE k s s", "rules",
                      "final 's is a possessive, not a hold: punct ['] silent, then S -> s"}));

// ---- Auto: lexicon, then CMUdict, then rules ---------------------------------------------

class AutoModeTest : public ::testing::TestWithParam<PronounceCase> {};

TEST_P(AutoModeTest, Pronounces) {
  const auto& c = GetParam();
  const auto p = autoPhonemizer().pronounce(c.word);
  EXPECT_EQ(formatSlots(p.slots), c.expected) << c.why;
  EXPECT_EQ(toString(p.source), c.source) << c.why;
}

INSTANTIATE_TEST_SUITE_P(
    Words, AutoModeTest,
    ::testing::Values(
        PronounceCase{"hello", "h AH l OW", "dict", "CMUdict entry, HH -> h"},
        PronounceCase{"HeLLo", "h AH l OW", "dict", "lookup ignores case"},
        PronounceCase{"judge", "j AH j", "dict", "JH -> j"},
        PronounceCase{"where", "w EH r", "dict", "CMUdict has W, not WH"},
        PronounceCase{"every", "EH v ER IY", "dict", "first of two variants"},
        PronounceCase{"isn't", "IH z AH n t", "dict", "a real contraction is not a hold"},
        PronounceCase{"isn\xE2\x80\x99t", "IH z AH n t", "dict", "curly apostrophe U+2019"},
        PronounceCase{"name's", "n EY m z", "dict", "possessive listed in CMUdict"},
        PronounceCase{"'cause", "k AH z", "dict", "leading apostrophe listed in CMUdict"},
        PronounceCase{"hobbit's", "h AA b IH t s", "dict", "unlisted possessive: stem + s"},
        PronounceCase{"fish's", "f IH SH IH z", "dict", "listed possessive after a sibilant"},
        PronounceCase{"hobbits'", "h AO b IH t s", "dict", "plural possessive: the plural"},
        PronounceCase{"ev'ry", "EH v ' r IY", "rules", "not in CMUdict: the apostrophe trick"},
        PronounceCase{"fa'ily", "f AE ' AY l IY", "rules", "the thesis demo's fa'ily (§5.5): not the 'ai' of faily"},
        PronounceCase{"Da'ie'a", "d AE ' IY EH ' AX", "rules", "the demo's Da'ie'a: each hold where it was typed"},
        PronounceCase{"zorblax", "z AO r b l AE k s", "rules", "unknown word: letter rules"},
        PronounceCase{"'Morning", "m AO r n IH NG", "dict", "opening single quote: the word, no hold"},
        PronounceCase{"'there'", "DH EH r", "dict", "single-quoted word: the word, no holds"},
        PronounceCase{"'n'", "AH n", "dict", "rock 'n' roll: CMUdict's 'n, no final hold"}));

TEST(Phonemizer, DictionaryVariantsAreKept) {
  const auto p = autoPhonemizer().pronounce("read");
  EXPECT_EQ(formatSlots(p.slots), "r EH d");
  ASSERT_EQ(p.variants.size(), 1u);
  EXPECT_EQ(formatSlots(p.variants[0]), "r IY d");
  EXPECT_GT(autoPhonemizer().dictionarySize(), 120000u);  // 134k lines, 126k distinct words
}

TEST(Phonemizer, StressDigitsAreAcceptedAndUnstressedAhIsTheSchwa) {
  PhonemizerOptions o;
  o.dictionaryPath = kData / "mini.dict";
  const Phonemizer p(o);
  EXPECT_EQ(formatSlots(p.pronounce("hello").slots), "h AX l OW");  // AH0 -> AX
  EXPECT_EQ(formatSlots(p.pronounce("bus").slots), "b AH s");        // no digit: AH
  EXPECT_EQ(formatSlots(p.pronounce("hello").slots, SymbolSet::Arpabet), "HH AH L OW");
  EXPECT_EQ(p.pronounce("read").variants.size(), 1u);
  EXPECT_EQ(p.dictionarySize(), 6u);
}

// ---- Dict mode -----------------------------------------------------------------------

TEST(Phonemizer, DictModeNamesAnUnknownWordAndTheFix) {
  PhonemizerOptions o;
  o.mode = G2pMode::Dict;
  o.dictionaryPath = kData / "mini.dict";
  const Phonemizer p(o);
  EXPECT_EQ(toString(p.pronounce("cat").source), "dict");
  const std::string msg = errorOf([&] { p.pronounce("Zorblax"); });
  EXPECT_THAT(msg, HasSubstr("g2p: word \"Zorblax\" is not in the dictionary"));
  EXPECT_THAT(msg, HasSubstr("mini.dict"));
  EXPECT_THAT(msg, HasSubstr("--lexicon"));
  EXPECT_THAT(errorOf([&] { p.pronounce("ev'ry"); }), HasSubstr("\"ev'ry\" is not in"));
}

TEST(Phonemizer, TextWithoutSpacesIsNotAWord) {
  // A 100,000-letter "word" took the keyframer seconds per run (quadratic in its phonemes).
  PhonemizerOptions o;
  o.mode = G2pMode::Rules;
  const Phonemizer p(o);
  EXPECT_NO_THROW(p.pronounce(std::string(100, 'a')));
  EXPECT_THAT(errorOf([&] { p.pronounce(std::string(101, 'a')); }),
              HasSubstr("g2p: a word of 101 characters (\"aaaaaaaaaaaaaaaaaaaa...\") is longer than any word"));
  EXPECT_THAT(errorOf([&] { p.pronounce(std::string(100000, 'b')); }), HasSubstr("put spaces between the words"));
}

// ---- User lexicon --------------------------------------------------------------------

TEST_P(AutoModeTest, LexiconDoesNotChangeWordsItDoesNotList) {
  const auto& c = GetParam();
  if (std::string(c.word) == "zorblax" || std::string(c.word) == "hello" ||
      std::string(c.word) == "HeLLo") {
    GTEST_SKIP() << "listed in the test lexicon";
  }
  EXPECT_EQ(formatSlots(lexiconPhonemizer().pronounce(c.word).slots), c.expected);
}

class LexiconTest : public ::testing::TestWithParam<PronounceCase> {};

TEST_P(LexiconTest, OverridesDictionaryAndRules) {
  const auto& c = GetParam();
  const auto p = lexiconPhonemizer().pronounce(c.word);
  EXPECT_EQ(formatSlots(p.slots), c.expected) << c.why;
  EXPECT_EQ(toString(p.source), c.source) << c.why;
}

INSTANTIATE_TEST_SUITE_P(
    Words, LexiconTest,
    ::testing::Values(
        PronounceCase{"hello", "h EH l OW", "lexicon", "overrides CMUdict's h AH l OW"},
        PronounceCase{"gandalf", "g AE n d AO l f", "lexicon", "ARPAbet with stress digits"},
        PronounceCase{"Zorblax", "z AO r b l AE k s", "lexicon", "NRL symbols, any case"},
        PronounceCase{"zorblax's", "z AO r b l AE k s IH z", "lexicon",
                      "possessive of a lexicon word: IH z after s"},
        PronounceCase{"n'kai", "n ' k AY", "lexicon", "a hold written as '"},
        PronounceCase{"cat", "k AE t", "dict", "unlisted word: the dictionary"}));

struct LexiconErrorCase {
  const char* name;
  const char* text;
  const char* message;
};

class LexiconErrorTest : public ::testing::TestWithParam<LexiconErrorCase> {};

TEST_P(LexiconErrorTest, NamesFileAndLine) {
  const auto& c = GetParam();
  const fs::path path = writeTemp(c.name, c.text);
  PhonemizerOptions o;
  o.lexiconPath = path;
  o.dictionaryPath.clear();
  const std::string msg = errorOf([&] { Phonemizer p(o); });
  EXPECT_THAT(msg, HasSubstr("g2p: " + path.string() + ": " + c.message));
  fs::remove(path);
}

INSTANTIATE_TEST_SUITE_P(
    Errors, LexiconErrorTest,
    ::testing::Values(
        LexiconErrorCase{"badphone.txt", "# names\nbob B AA B\nalice AE L QQ S\n",
                         "line 3: unknown phoneme \"QQ\" for \"alice\""},
        LexiconErrorCase{"nophones.txt", "bob B AA B\n\nlonely\n",
                         "line 3: word \"lonely\" has no phonemes"},
        LexiconErrorCase{"lowercase.txt", "bob b aa b\n", "line 1: unknown phoneme \"aa\""}));

TEST(Phonemizer, LexiconThatIsNotUtf8IsRefused) {
  const fs::path path = writeTemp("latin1.txt", "bob B AA B\ncaf\xe9 K AE F EY\n");
  PhonemizerOptions o;
  o.lexiconPath = path;
  o.dictionaryPath.clear();
  EXPECT_THAT(errorOf([&] { Phonemizer p(o); }),
              HasSubstr(path.string() + ": line 2, byte 4: invalid UTF-8 byte 0xE9; save it as UTF-8 text"));
  fs::remove(path);
}

TEST(Phonemizer, MissingDictionaryFileIsNamed) {
  PhonemizerOptions o;
  o.dictionaryPath = "/nonexistent/cmudict.dict";
  EXPECT_THAT(errorOf([&] { Phonemizer p(o); }), HasSubstr("/nonexistent/cmudict.dict"));
}

TEST(Phonemizer, CmudictErrorsNameTheLine) {
  const std::string msg = errorOf([] {
    PronunciationDictionary::parse("a AH\nb B IY1\nc S IY X\n", "x.dict",
                                   PronunciationDictionary::Symbols::Arpabet);
  });
  EXPECT_THAT(msg, HasSubstr("g2p: x.dict: line 3: unknown phoneme \"X\" for \"c\""));
  // NRL symbols are not ARPAbet: only a lexicon accepts them.
  EXPECT_THAT(errorOf([] {
                PronunciationDictionary::parse("cat k AE t\n", "y.dict",
                                               PronunciationDictionary::Symbols::Arpabet);
              }),
              HasSubstr("line 1: unknown phoneme \"k\""));
}

TEST(Phonemizer, WithoutDictionaryAutoFallsBackToRules) {
  PhonemizerOptions o;
  o.dictionaryPath.clear();
  const Phonemizer p(o);
  const auto r = p.pronounce("hello");
  EXPECT_EQ(formatSlots(r.slots), "h EH l OW");
  EXPECT_EQ(r.source, PronunciationSource::Rules);
  EXPECT_EQ(p.dictionarySize(), 0u);
}

TEST(Phonemizer, UserRuleTableReplacesTheBuiltinOne) {
  const fs::path path = writeTemp("rules.tsv", "# two rules\nH\t\tH\t\th\nI\t\tI\t\tAY\n");
  PhonemizerOptions o;
  o.mode = G2pMode::Rules;
  o.rulesPath = path;
  const Phonemizer p(o);
  EXPECT_EQ(formatSlots(p.pronounce("hi").slots), "h AY");
  EXPECT_THAT(errorOf([&] { p.pronounce("ho"); }), HasSubstr("'o' at position 2 of \"ho\""));
  fs::remove(path);
}

TEST(Phonemizer, BadWordsGetClearErrors) {
  EXPECT_THAT(errorOf([] { autoPhonemizer().pronounce(""); }), HasSubstr("empty word"));
  // A letter no rule reads (Cyrillic "к" in "caкt") no longer fails: it is left out and named
  // in skippedLetters (language_test.cpp, RobustText).
  EXPECT_THAT(errorOf([] { autoPhonemizer().pronounce("'"); }), HasSubstr("no letters"));
}

TEST(Phonemizer, AccentedLettersReadAsPlainOnes) {
  // core/data/g2p/latin_letters.tsv: the dictionary and the rules see the plain letters.
  EXPECT_EQ(foldLatinLetters("caf\xC3\xA9"), "cafe");
  EXPECT_EQ(foldLatinLetters("stra\xC3\x9F" "e"), "strasse");
  EXPECT_EQ(foldLatinLetters("\xC3\x86sop"), "aesop");  // capital AE ligature
  EXPECT_EQ(foldLatinLetters("dvo\xC5\x99\xC3\xA1k"), "dvorak");
  EXPECT_EQ(foldLatinLetters("\xD0\xBA\xE5\x8C\x97"), "\xD0\xBA\xE5\x8C\x97") << "not Latin: kept";
  const auto cafe = autoPhonemizer().pronounce("Caf\xC3\xA9");
  EXPECT_EQ(formatSlots(cafe.slots), formatSlots(autoPhonemizer().pronounce("cafe").slots));
  EXPECT_EQ(cafe.source, PronunciationSource::Dictionary);
  EXPECT_EQ(formatSlots(autoPhonemizer().pronounce("Zo\xC3\xAB's").slots),
            formatSlots(autoPhonemizer().pronounce("zoe's").slots));
  // Not in CMUdict: the rules read the folded word.
  EXPECT_EQ(formatSlots(autoPhonemizer().pronounce("Br\xC3\xBC" "ckzorb").slots),
            formatSlots(autoPhonemizer().pronounce("bruckzorb").slots));
  // A lexicon entry for the word as typed wins over the folded dictionary word.
  const fs::path path = writeTemp("accent_lexicon.txt", "jos\xC3\xA9 HH OW S EY\n");
  PhonemizerOptions o;
  o.lexiconPath = path;
  const Phonemizer p(o);
  const auto jose = p.pronounce("Jos\xC3\xA9");
  EXPECT_EQ(jose.source, PronunciationSource::Lexicon);
  EXPECT_EQ(formatSlots(jose.slots), "h OW s EY");
  EXPECT_EQ(p.pronounce("jose").source, PronunciationSource::Dictionary);
  fs::remove(path);
}

TEST(Phonemizer, ModeNamesAndFormatting) {
  EXPECT_EQ(g2pModeFromString("rules"), G2pMode::Rules);
  EXPECT_EQ(g2pModeFromString("dict"), G2pMode::Dict);
  EXPECT_EQ(toString(G2pMode::Auto), "auto");
  try {
    g2pModeFromString("neural");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("unknown mode \"neural\""));
  }
  const std::vector<PhonemeSlot> slots = {{Phoneme::EH, false}, {Phoneme::v, false},
                                          {Phoneme::AX, true}, {Phoneme::j, false}};
  EXPECT_EQ(formatSlots(slots), "EH v ' j");
  EXPECT_EQ(formatSlots(slots, SymbolSet::Arpabet), "EH V ' JH");
}

// The bundled CMUdict is indexed, not parsed, when a Phonemizer loads it: here every line of it
// is parsed (load() throws on a malformed line), and the index gives every word the same
// pronunciations in the same order.
TEST(Phonemizer, BundledDictionaryParsesAndItsIndexAgrees) {
  if (!std::filesystem::exists(SPEAKU2_DEFAULT_CMUDICT)) GTEST_SKIP() << "cmudict not installed";
  const auto parsed = PronunciationDictionary::load(SPEAKU2_DEFAULT_CMUDICT, PronunciationDictionary::Symbols::Arpabet);
  const auto indexed = PronunciationDictionary::loadIndexed(SPEAKU2_DEFAULT_CMUDICT);
  EXPECT_EQ(indexed.size(), parsed.size());
  const auto words = parsed.words();
  ASSERT_EQ(indexed.words(), words);
  for (const auto& w : words) {
    ASSERT_EQ(indexed.find(w), parsed.find(w)) << w;
  }
  EXPECT_TRUE(indexed.contains("Read"));
  EXPECT_TRUE(indexed.find("zorblaxian").empty());
  EXPECT_FALSE(indexed.contains("zorblaxian"));
}

// loadIndexed() keeps a file in CMUdict's order (words sorted, variants after their main line,
// a few lines out of order) as samples for a binary search, any other file in a hash table:
// both answer as load() does, for every word, in file order, with the same size() and words().
TEST(Phonemizer, IndexedDictionaryInAnyOrderAgreesWithLoad) {
  std::vector<std::string> texts = {
      // sorted, with a variant after another word that extends its main word, "one(2)" before
      // "one's" as in CMUdict, a comment, a blank line and a line out of order at the end
      "# comment\na AH0\na's EY1 Z\na(2) EY1\naa EY2 EY1\n\none W AH1 N\none(2) HH W AH1 N\n"
      "one's W AH1 N Z\nones W AH1 N Z\nzz Z IY1\nb B IY1\nb(2) B AH0\n",
      "b B IY1\na AH0\na(2) EY1\n",      // two lines out of order
      "a AH0\na(2) EY1\na(2) EY2\n",    // a repeated line (out of order)
      "a AH0\nBee B IY1\nc S IY1\n",    // upper case: the table
      "a(2) EY1\nb B IY1\n",             // a variant without its main line: the table
  };
  std::string reversed;  // too many lines out of order: the table
  for (int i = 99; i >= 0; --i) reversed += "w" + std::to_string(i) + " W AH1\n";
  texts.push_back(reversed);
  for (const auto& text : texts) {
    const auto path = writeTemp("order.dict", text);
    const auto parsed = PronunciationDictionary::load(path, PronunciationDictionary::Symbols::Arpabet);
    const auto indexed = PronunciationDictionary::loadIndexed(path);
    EXPECT_EQ(indexed.size(), parsed.size()) << text;
    ASSERT_EQ(indexed.words(), parsed.words()) << text;
    for (const auto& w : parsed.words()) EXPECT_EQ(indexed.find(w), parsed.find(w)) << w << " in " << text;
    for (const std::string w : {"", "0", "a(2)", "on", "one'", "onex", "zzz", "c"}) {
      EXPECT_EQ(indexed.find(w), parsed.find(w)) << w << " in " << text;
    }
  }
}

TEST(Phonemizer, IndexedDictionaryReportsMalformedLinesAsLoad) {
  const auto dict = PronunciationDictionary::loadIndexed(writeTemp("bad.dict", "a AH\nb B IY1\nc S IY X\n"));
  EXPECT_EQ(dict.size(), 3u);
  EXPECT_EQ(dict.find("b").size(), 1u);
  EXPECT_THAT(errorOf([&] { (void)dict.find("c"); }),
              HasSubstr("bad.dict: line 3: unknown phoneme \"X\" for \"c\""));
  // Not plain ASCII: load() reads it, with its checks.
  EXPECT_THAT(errorOf([&] { (void)PronunciationDictionary::loadIndexed(writeTemp("utf16.dict", std::string("\xFF\xFE" "a\0 \0", 6))); }),
              HasSubstr("has no phonemes"));
}

}  // namespace
}  // namespace speaku2::core
