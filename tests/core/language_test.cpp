// Languages as data (core/data/lang/): the registry, Italian letter rules, numbers and text.
#include "speaku2/core/language.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <string>

#include "speaku2/core/chart_pronunciation.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/dictionary.hpp"
#include "speaku2/core/durations.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/number_readers.hpp"
#include "speaku2/core/phoneme.hpp"
#include "speaku2/core/phonemizer.hpp"
#include "speaku2/core/script.hpp"
#include "speaku2/core/stress.hpp"

namespace speaku2::core {
namespace {

using ::testing::HasSubstr;

const Phonemizer& italian() {
  static const Phonemizer p{[] {
    PhonemizerOptions o;
    o.language = "it";
    return o;
  }()};
  return p;
}

std::string say(const std::string& word) { return formatSlots(italian().pronounce(word).slots); }

std::string spoken(const std::string& text, const std::string& lang = "it") {
  std::string out;
  for (const auto& w : tokenizeScript(text, "test", nullptr, lang)) out += (out.empty() ? "" : " ") + w.text;
  return out;
}

TEST(Languages, EveryFolderLoadsAndAnUnknownCodeListsThem) {
  EXPECT_EQ(languageCodes(), (std::vector<std::string>{"en", "it"}));
  for (const auto& code : languageCodes()) EXPECT_FALSE(language(code).name.empty()) << code;
  EXPECT_EQ(language("it-IT").code, "it");
  EXPECT_EQ(language("EN").name, "English");
  try {
    language("xx");
    FAIL() << "no throw";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("language 'xx' is not known (known: en, it)"));
  }
}

TEST(Languages, ALanguageFileNamesItsMistakes) {
  EXPECT_THAT([] {
    try {
      parseLanguage("name\tX\nfoo\tbar\n", "xx", "lang/xx/language.tsv");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  }(), HasSubstr("language: lang/xx/language.tsv: line 2: unknown key 'foo'"));
}

TEST(Languages, EnglishInventoryListsEveryPhonemeAsItself) {
  // lang/en/phonemes.tsv: each NRL phoneme once, written as itself, with its IPA. Read as no
  // inventory (the rules and lexicons write NRL symbols directly), so English reads as before.
  const Language& en = language("en");
  EXPECT_EQ(en.phonemes, "lang/en/phonemes.tsv");
  EXPECT_TRUE(en.inventory.empty());
  const auto text = embeddedData(en.phonemes);
  ASSERT_TRUE(text);
  std::vector<Phoneme> seen;
  std::size_t start = 0;
  while (start < text->size()) {
    std::size_t nl = text->find('\n', start);
    if (nl == std::string_view::npos) nl = text->size();
    const std::string line(text->substr(start, nl - start));
    start = nl + 1;
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cols;
    std::size_t p = 0;
    for (std::size_t tab; (tab = line.find('\t', p)) != std::string::npos; p = tab + 1) cols.push_back(line.substr(p, tab - p));
    cols.push_back(line.substr(p));
    ASSERT_EQ(cols.size(), 4u) << line;
    const auto ph = phonemeFromSymbol(cols[0]);
    ASSERT_TRUE(ph) << line;
    EXPECT_EQ(phonemeFromSymbol(cols[2]), ph) << line;
    EXPECT_FALSE(cols[1].empty()) << line;
    seen.push_back(*ph);
  }
  auto all = allPhonemes();
  std::sort(seen.begin(), seen.end());
  std::sort(all.begin(), all.end());
  EXPECT_EQ(seen, all);
}

TEST(Languages, ScriptCheckIsALanguageSetting) {
  // The acoustic aligner's "script does not match" check: on for English, off for Italian,
  // which the English model scores low even when its script is right.
  EXPECT_TRUE(language("en").scriptCheck);
  EXPECT_FALSE(language("it").scriptCheck);
  const std::string base = "name\tX\nletter_rules\tlang/it/letter_rules.tsv\ndurations\tlang/it/durations.tsv\n"
                           "numbers\tit\n";
  EXPECT_TRUE(parseLanguage(base, "xx", "lang/xx/language.tsv").scriptCheck);  // the default
  EXPECT_FALSE(parseLanguage(base + "script_check\tno\n", "xx", "lang/xx/language.tsv").scriptCheck);
  try {
    parseLanguage(base + "script_check\tmaybe\n", "xx", "lang/xx/language.tsv");
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("line 5: script_check must be yes or no, not 'maybe'"));
  }
}

TEST(Languages, TheRecogniserIsALanguageSetting) {
  // Speech without a script: English through PocketSphinx's en-us model, Italian not at all.
  EXPECT_EQ(language("en").recogniser, "en-us");
  EXPECT_EQ(language("it").recogniser, "");
  EXPECT_EQ(recognisedLanguageNames(), "English");
  const std::string base = "name\tX\nletter_rules\tlang/it/letter_rules.tsv\ndurations\tlang/it/durations.tsv\n"
                           "numbers\tit\n";
  EXPECT_EQ(parseLanguage(base, "xx", "lang/xx/language.tsv").recogniser, "");  // the default: none
  EXPECT_EQ(parseLanguage(base + "recogniser\tfr-fr\n", "xx", "lang/xx/language.tsv").recogniser, "fr-fr");
  EXPECT_EQ(parseLanguage(base + "recogniser\tnone\n", "xx", "lang/xx/language.tsv").recogniser, "");
  try {
    parseLanguage(base + "recogniser\t../fr\n", "xx", "lang/xx/language.tsv");
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("line 5: recogniser must name a PocketSphinx model folder (en-us) or be none"));
  }
  // Its language weight: English's 5 (measured on the dev sets), PocketSphinx's default (0)
  // unless given, and a number above 0 or the line is named.
  EXPECT_EQ(language("en").recogniserWeight, 5.0);
  EXPECT_EQ(parseLanguage(base, "xx", "lang/xx/language.tsv").recogniserWeight, 0.0);
  EXPECT_EQ(parseLanguage(base + "recogniser_weight\t4.5\n", "xx", "lang/xx/language.tsv").recogniserWeight, 4.5);
  for (const char* bad : {"0", "-2", "3x", "", "nan", "1e9"}) {
    try {
      parseLanguage(base + "recogniser_weight\t" + bad + "\n", "xx", "lang/xx/language.tsv");
      FAIL() << "no throw for '" << bad << "'";
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr("line 5: recogniser_weight must be a number above 0 and at most 100")) << bad;
    }
  }
}

TEST(Languages, AutoChoosesByTheScriptsWords) {
  if (!std::filesystem::exists(SPEAKU2_DEFAULT_CMUDICT)) GTEST_SKIP() << "cmudict not installed";
  static const auto english =
      PronunciationDictionary::load(SPEAKU2_DEFAULT_CMUDICT, PronunciationDictionary::Symbols::Arpabet);
  // English words are in CMUdict; Italian ones end in vowels (and some are in CMUdict too).
  const auto en = chooseLanguage("The quick brown fox jumps over the lazy dog, doesn't it?", english);
  EXPECT_EQ(en.code, "en");
  EXPECT_EQ(en.words, 11u);
  EXPECT_EQ(en.fits.at("en"), 11u);
  const auto it = chooseLanguage("L'amico di Marco \xC3\xA8 arrivato in citt\xC3\xA0 con il treno delle 15:30.", english);
  EXPECT_EQ(it.code, "it");
  EXPECT_EQ(it.words, 11u) << "15:30 is no word to judge by";
  EXPECT_EQ(it.fits.at("it"), 11u);
  EXPECT_LT(it.fits.at("en"), 11u);
  // \xC2\xAB quotes \xC2\xBB are no letters; a tie, or nothing to judge by, is English.
  EXPECT_EQ(chooseLanguage("\xC2\xAB" "Buongiorno, signora!\xC2\xBB", english).code, "it");
  EXPECT_EQ(chooseLanguage("I see a tree", english).code, "en");
  EXPECT_EQ(chooseLanguage("1999 ... !", english).code, "en");
  EXPECT_EQ(chooseLanguage("", english).words, 0u);
}

struct Case {
  const char* word;
  const char* nrl;
};

class ItalianRules : public ::testing::TestWithParam<Case> {};

TEST_P(ItalianRules, Pronounce) { EXPECT_EQ(say(GetParam().word), GetParam().nrl) << GetParam().word; }

INSTANTIATE_TEST_SUITE_P(
    Spelling, ItalianRules,
    ::testing::Values(
        Case{"cena", "CH EH n AA"}, Case{"casa", "k AA s AA"}, Case{"viso", "v IY z OW"}, Case{"chiesa", "k y EH z AA"},
        Case{"ciao", "CH AA OW"}, Case{"gelato", "j EH l AA t OW"}, Case{"ghiro", "g IY r OW"},
        Case{"gatto", "g AA t t OW"}, Case{"giorno", "j OW r n OW"}, Case{"bagno", "b AA n y n y OW"},
        Case{"figlio", "f IY l y l y OW"}, Case{"gli", "l y IY"}, Case{"scena", "SH EH n AA"},
        Case{"sciarpa", "SH AA r p AA"}, Case{"pesce", "p EH SH SH EH"}, Case{"scuola", "s k w OW l AA"},
        Case{"quando", "k w AA n d OW"}, Case{"acqua", "AA k k w AA"}, Case{"pizza", "p IY t s t s AA"},
        Case{"zero", "d z EH r OW"}, Case{"rosa", "r OW z AA"}, Case{"sbaglio", "z b AA l y l y OW"},
        // Geminates: the closure twice as long (two slots), which the lips show.
        Case{"mamma", "m AA m m AA"}, Case{"babbo", "b AA b b OW"}, Case{"appena", "AA p p EH n AA"},
        Case{"anche", "AA NG k EH"}, Case{"uomo", "w OW m OW"},
        // Accented final vowels are read as their vowel (stress is not represented).
        Case{"città", "CH IY t t AA"}, Case{"perché", "p EH r k EH"}, Case{"più", "p y UW"},
        // Elision: the apostrophe joins, it holds nothing.
        Case{"l'amico", "l AA m IY k OW"}, Case{"dell'anno", "d EH l l AA n n OW"},
        Case{"un'altra", "UW n AA l t r AA"}, Case{"c'è", "CH EH"},
        // s between vowels: voiced or not as festival's lexicon reads the letter context (the
        // generated blocks of letter_rules.tsv), the exception lexicon over both.
        Case{"chiuso", "k y UW s OW"}, Case{"paese", "p AA EH z EH"}, Case{"mio", "m IY OW"},
        Case{"risalire", "r IY s AA l IY r EH"}, Case{"famosissimo", "f AA m OW s IY s s IY m OW"},
        Case{"presidente", "p r EH s IY d EH n t EH"},
        // z as ts or dz, i before a vowel as the vowel or the glide, by the same contexts.
        Case{"organizzare", "OW r g AA n IY d z d z AA r EH"}, Case{"romanzo", "r OW m AA n d z OW"},
        Case{"zucchero", "t s UW k k EH r OW"}, Case{"avviamo", "AA v v IY AA m OW"},
        Case{"desiderio", "d EH s IY d EH r y OW"}, Case{"categoria", "k AA t EH g OW r IY AA"},
        Case{"pranzo", "p r AA n d z OW"},
        // The i of -iamo, -iate, -ii: a vowel after an -ire verb's stem, the glide after others.
        Case{"dormiamo", "d OW r m IY AA m OW"}, Case{"studiamo", "s t UW d y AA m OW"},
        Case{"capiate", "k AA p IY AA t EH"}, Case{"pulii", "p UW l IY IY"},
        // -cii, -gii, -scii: the first i is said; gli after n, before f and word-initially
        // before a consonant is g l.
        Case{"bacii", "b AA CH IY IY"}, Case{"leggii", "l EH j j IY IY"}, Case{"uscii", "UW SH SH IY IY"},
        Case{"anglicano", "AA NG g l IY k AA n OW"}, Case{"glicine", "g l IY CH IY n EH"},
        Case{"geroglifico", "j EH r OW g l IY f IY k OW"}),
    [](const ::testing::TestParamInfo<Case>& param) {
      std::string name;
      for (const char c : std::string(param.param.word)) name += std::isalpha(static_cast<unsigned char>(c)) ? c : '_';
      return name + "_" + std::to_string(param.index);
    });

/// The word with its stressed vowel marked 1 (formatSlots with the stress).
std::string stressed(const std::string& word) {
  const auto p = italian().pronounce(word);
  return formatSlots(p.slots, SymbolSet::Nrl, p.stress);
}

TEST(ItalianStress, TheTableTheAccentsTheLexiconAndElision) {
  EXPECT_EQ(stressed("casa"), "k AA1 s AA");               // the last vowel but one, by default
  EXPECT_EQ(stressed("citt\xC3\xA0"), "CH IY t t AA1");    // a final accent: that vowel
  EXPECT_EQ(stressed("CITT\xC3\x80"), "CH IY t t AA1");    // in capitals too
  EXPECT_EQ(stressed("perch\xC3\xA9"), "p EH r k EH1");
  EXPECT_EQ(stressed("pi\xC3\xB9"), "p y UW1");            // the glide is no vowel
  EXPECT_EQ(stressed("telefono"), "t EH l EH1 f OW n OW");  // by its ending (-fono)
  EXPECT_EQ(stressed("parlano"), "p AA1 r l AA n OW");      // -ano of a verb
  EXPECT_EQ(stressed("milano"), "m IY l AA1 n OW");         // the lexicon's mark
  EXPECT_EQ(stressed("farmacia"), "f AA r m AA CH IY1 AA"); // a lexicon word without a mark: the table
  EXPECT_EQ(stressed("l'amico"), "l AA m IY1 k OW");        // as amico
  EXPECT_EQ(stressed("e"), "EH1");                          // one vowel: that one
  // A chart word read as several (keys of a chart): the stress of the last part that has one.
  TimingChart chart;
  chart.words = {TimedWord{.text = "citt\xC3\xA0", .startSec = 0.0, .endSec = 0.5}};
  const auto prons = pronounceChart(chart, italian());
  ASSERT_EQ(prons.size(), 1u);
  EXPECT_EQ(formatSlots(prons[0].slots, SymbolSet::Nrl, prons[0].stress), "CH IY t t AA1");
  // English marks no stress.
  EXPECT_FALSE(Phonemizer{}.pronounce("hello").stress);
}

TEST(ItalianStress, AStressedVowelLastsLongerInTheDurationTable) {
  // Italian's table has rows of its own for the stressed vowels (AA1); English's has none, so a
  // stressed vowel there is the plain row.
  const DurationModel it("it");
  EXPECT_GT(it.of(Phoneme::AA, true).meanSec, it.of(Phoneme::AA).meanSec + 0.02);
  const DurationModel en("en");
  EXPECT_EQ(en.of(Phoneme::AA, true).meanSec, en.of(Phoneme::AA).meanSec);
  // A word's expected time counts its stressed vowel as stressed.
  const auto casa = italian().pronounce("casa");
  auto unstressed = casa;
  unstressed.stress.reset();
  EXPECT_GT(it.expectedWordSec(casa), it.expectedWordSec(unstressed) + 0.02);
}

TEST(ItalianStress, AStressTableNamesItsMistakes) {
  const auto what = [](const std::string& text) {
    try {
      StressTable::parse(text, "lang/xx/stress.tsv");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  EXPECT_THAT(what("*\t2\nico\tthree\n"), HasSubstr("stress: lang/xx/stress.tsv: line 2: expected ENDING<TAB>VOWEL"));
  EXPECT_THAT(what("*\t2\nico\t3\nico\t2\n"), HasSubstr("line 3: ending 'ico' is listed twice"));
  EXPECT_THAT(what("ico\t3\n"), HasSubstr("no * row"));
  const auto t = StressTable::parse("# c\n*\t2\nico\t3\namico\t2\n\xC3\xA0\t1\n", "t");
  EXPECT_EQ(t.vowelFromEnd("politico"), 3);
  EXPECT_EQ(t.vowelFromEnd("amico"), 2);  // the longest ending wins
  EXPECT_EQ(t.vowelFromEnd("citt\xC3\xA0"), 1);
  EXPECT_EQ(t.vowelFromEnd("cane"), 2);
}

TEST(ItalianStress, WholeWordAndAnyLastLetterRows) {
  // ^ makes a row the whole word; ? stands for any last letter (the forms of one stem).
  const auto t = StressTable::parse("*\t2\nito\t2\n^accolit?\t3\n^accoliti\t1\n^milano\t2\nano\t3\n", "t");
  EXPECT_EQ(t.vowelFromEnd("accolito"), 3);
  EXPECT_EQ(t.vowelFromEnd("accolita"), 3);
  EXPECT_EQ(t.vowelFromEnd("accoliti"), 1);      // at one length the letter wins over ?
  EXPECT_EQ(t.vowelFromEnd("raccolito"), 2);     // ^: not an ending of a longer word
  EXPECT_EQ(t.vowelFromEnd("accolitone"), 2);
  EXPECT_EQ(t.vowelFromEnd("milano"), 2);
  EXPECT_EQ(t.vowelFromEnd("parlano"), 3);
  const auto what = [](const std::string& row) {
    try {
      StressTable::parse("*\t2\n" + row + "\t3\n", "lang/xx/stress.tsv");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  for (const char* bad : {"acc?lito", "?", "^", "^?", "ab^c", "?ito"}) {
    EXPECT_THAT(what(bad), HasSubstr("line 2: an ending is letters, ^ first for a whole word")) << bad;
  }
}

TEST(ItalianNumbers, CardinalsOrdinalsAndTimes) {
  EXPECT_EQ(italianCardinal(23), "ventitr\xC3\xA9");
  EXPECT_EQ(italianCardinal(21), "ventuno");
  EXPECT_EQ(italianCardinal(28), "ventotto");
  EXPECT_EQ(italianCardinal(3), "tre");
  EXPECT_EQ(italianCardinal(103), "centotr\xC3\xA9");
  EXPECT_EQ(italianCardinal(180), "centottanta");
  EXPECT_EQ(italianCardinal(1990), "millenovecentonovanta");
  EXPECT_EQ(italianCardinal(2024), "duemilaventiquattro");
  EXPECT_EQ(italianCardinal(2000000), "due milioni");
  EXPECT_EQ(italianCardinal(1200000), "un milione e duecentomila");
  EXPECT_EQ(italianOrdinal(1, false), "primo");
  EXPECT_EQ(italianOrdinal(2, true), "seconda");
  EXPECT_EQ(italianOrdinal(11, false), "undicesimo");
  EXPECT_EQ(italianOrdinal(23, false), "ventitreesimo");
  EXPECT_EQ(italianOrdinal(26, false), "ventiseiesimo");
  EXPECT_EQ(italianOrdinal(1000, false), "millesimo");
  EXPECT_EQ(spoken("alle 15:30 e alle 15:00"), "alle quindici e trenta e alle quindici");
  EXPECT_EQ(spoken("il 1\xC2\xBA e la 2\xC2\xAA"), "il primo e la seconda");
  EXPECT_EQ(spoken("nel 1990"), "nel millenovecentonovanta");
  EXPECT_EQ(spoken("1.000 persone"), "mille persone");
  EXPECT_EQ(spoken("23"), "ventitr\xC3\xA9");
  // English is unchanged: the same digits, its own reading.
  EXPECT_EQ(spoken("23", "en"), "twenty three");
}

TEST(ItalianText, AbbreviationsAndQuotes) {
  EXPECT_EQ(spoken("Il sig. Rossi e la dott.ssa Bianchi, ecc."),
            "Il signor Rossi e la dottoressa Bianchi eccetera");
  EXPECT_EQ(spoken("\xC2\xAB" "Ciao\xC2\xBB, disse."), "Ciao disse");
  const auto words = tokenizeScript("Ciao, \xC2\xAB" "amico\xC2\xBB", "test", nullptr, "it");
  ASSERT_EQ(words.size(), 2u);
  EXPECT_TRUE(words[1].pauseBefore);
}

TEST(RobustText, InvertedMarksArePausesAndUncoveredLettersAreNamed) {
  // A Spanish line: ¿ and ¡ are pauses, not letters the rules must read.
  const auto words = tokenizeScript("Hola. \xC2\xBF" "Qu\xC3\xA9 tal? \xC2\xA1" "Bien!", "test");
  ASSERT_EQ(words.size(), 4u);
  EXPECT_EQ(words[1].text, "Qu\xC3\xA9");
  EXPECT_TRUE(words[1].pauseBefore);
  // A Cyrillic letter in an English word is left out and named; a word of nothing else is
  // one neutral vowel.
  const Phonemizer english{PhonemizerOptions{}};
  const auto mixed = english.pronounce("ca\xD0\xBAt");
  EXPECT_EQ(mixed.skippedLetters, "\xD0\xBA");
  EXPECT_EQ(formatSlots(mixed.slots), "k AE t");
  const auto cyrillic = english.pronounce("\xD0\x9F\xD1\x80\xD0\xB8");
  EXPECT_EQ(cyrillic.skippedLetters, "\xD0\x9F \xD1\x80 \xD0\xB8");
  EXPECT_EQ(formatSlots(cyrillic.slots), "AX");
}

}  // namespace
}  // namespace speaku2::core
