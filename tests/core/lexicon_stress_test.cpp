// Stress marks in a user --lexicon: read in a language that marks stress (Italian), in its own
// symbols (lexicon.tsv's format) or in ARPAbet; English reads the digits as CMUdict's.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "speaku2/core/error.hpp"
#include "speaku2/core/phonemizer.hpp"

namespace speaku2::core {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path writeLexicon(const std::string& name, const std::string& text) {
  const fs::path path = fs::temp_directory_path() / ("speaku2_lexicon_stress_" + name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

Phonemizer withLexicon(const fs::path& path, const std::string& language) {
  PhonemizerOptions o;
  o.language = language;
  o.lexiconPath = path;
  o.dictionaryPath.clear();
  return Phonemizer(o);
}

std::string marked(const Phonemizer& p, const std::string& word) {
  const auto pron = p.pronounce(word);
  return formatSlots(pron.slots, SymbolSet::Nrl, pron.stress) + " (" + std::string(toString(pron.source)) + ")";
}

TEST(LexiconStress, AnItalianLexiconMarksTheStressedVowel) {
  const fs::path path = writeLexicon("it.txt",
                                     "# own symbols, as lang/it/lexicon.tsv\n"
                                     "milano m i1 l a n o\n"
                                     "pizza p i ts ts a1\n"
                                     "# ARPAbet with CMUdict's digits\n"
                                     "casa K AA0 S AA1\n"
                                     "# no mark: the stress table's vowel\n"
                                     "roma r o m a\n");
  const Phonemizer it = withLexicon(path, "it");
  EXPECT_EQ(marked(it, "milano"), "m IY1 l AA n OW (lexicon)");  // the table says m IY l AA1 n OW
  EXPECT_EQ(marked(it, "Pizza"), "p IY t s t s AA1 (lexicon)");  // ts: one symbol, two phonemes
  EXPECT_EQ(marked(it, "casa"), "k AA s AA1 (lexicon)");
  EXPECT_EQ(marked(it, "roma"), "r OW1 m AA (lexicon)");
  EXPECT_EQ(marked(it, "l'amico"), "l AA m IY1 k OW (rules)");  // other words as before
  fs::remove(path);
}

TEST(LexiconStress, EnglishReadsTheDigitsAsCmudictDoesAndMarksNone) {
  const fs::path path = writeLexicon("en.txt", "hello HH AH0 L OW1\n");
  const Phonemizer en = withLexicon(path, "en");
  const auto pron = en.pronounce("hello");
  EXPECT_EQ(formatSlots(pron.slots), "h AX l OW");  // AH0 is the schwa
  EXPECT_FALSE(pron.stress);
  fs::remove(path);
}

struct BadMark {
  const char* name;  ///< the test's name, and its lexicon file's
  const char* line;
  const char* message;
};

class LexiconStressError : public ::testing::TestWithParam<BadMark> {};

TEST_P(LexiconStressError, NamesTheFileTheLineAndTheMark) {
  const fs::path path = writeLexicon(std::string(GetParam().name) + ".txt", std::string("# a comment\nroma r o1 m a\n") + GetParam().line + "\n");
  std::string message = "no throw";
  try {
    withLexicon(path, "it");
  } catch (const InputError& e) {
    message = e.what();
  }
  EXPECT_THAT(message, HasSubstr("g2p: " + path.string() + ": line 3: " + GetParam().message));
  fs::remove(path);
}

const BadMark kBadMarks[] = {
    BadMark{"markOnAConsonant", "milano m i l1 a n o", "\"milano\": 'l1' is not a vowel; the stress mark 1 goes after the stressed vowel"},
    BadMark{"twoMarks", "milano m i1 l a1 n o", "\"milano\": two vowels are marked stressed (1); a word has one"},
    BadMark{"markTwo", "milano m i l a2 n o", "\"milano\": the stress mark in 'a2' is 1, after the stressed vowel (a1)"},
    BadMark{"twoArpabetMarks", "casa K AA1 S AA1", "\"casa\": two vowels are marked stressed (1); a word has one"},
    BadMark{"arpabetMarkOnAConsonant", "casa K AA S1 AA", "\"casa\": 'S1' is not a vowel"},
    BadMark{"arpabetDigitSeven", "casa K AA7 S AA", "\"casa\": 'AA7': the stress digit is 1 for the stressed vowel"},
    BadMark{"mixedSymbols", "milano m i l AA1 n o",
            "unknown phoneme \"i\" for \"milano\" (use the symbols of lang/it/phonemes.tsv like a tS, with 1 after "
            "the stressed vowel, on the whole line; or ARPAbet like AA1 JH"},
};

INSTANTIATE_TEST_SUITE_P(Marks, LexiconStressError, ::testing::ValuesIn(kBadMarks),
                         [](const ::testing::TestParamInfo<BadMark>& param) { return std::string(param.param.name); });

}  // namespace
}  // namespace speaku2::core
