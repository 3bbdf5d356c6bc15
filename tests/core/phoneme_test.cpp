// The 44-phoneme NRL set (thesis table 4.4) and its mapping to CMU ARPAbet (docs/phonemes.md).
#include "speaku2/core/phoneme.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace speaku2::core {
namespace {

TEST(Phoneme, FortyFourDistinctSymbolsThatParseBack) {
  ASSERT_EQ(allPhonemes().size(), static_cast<std::size_t>(kPhonemeCount));
  std::set<std::string> seen;
  for (const Phoneme ph : allPhonemes()) {
    const std::string sym(symbol(ph));
    EXPECT_TRUE(seen.insert(sym).second) << "duplicate symbol " << sym;
    const auto back = phonemeFromSymbol(sym);
    ASSERT_TRUE(back.has_value()) << sym;
    EXPECT_EQ(*back, ph) << sym;
  }
}

TEST(Phoneme, HhIsWrittenAsTheRulesAndTheThesisWriteIt) {
  EXPECT_EQ(symbol(Phoneme::HH), "h");  // HELLO -> h EH l OW (§4.3.1)
  EXPECT_EQ(phonemeFromSymbol("HH"), Phoneme::HH);  // table 4.4 spelling
  EXPECT_EQ(phonemeFromSymbol("h"), Phoneme::HH);
  EXPECT_EQ(toArpabet(Phoneme::HH), "HH");
}

TEST(Phoneme, SymbolsAreCaseSensitive) {
  EXPECT_EQ(phonemeFromSymbol("p"), Phoneme::p);
  EXPECT_FALSE(phonemeFromSymbol("P").has_value());  // ARPAbet spelling, not NRL
  EXPECT_FALSE(phonemeFromSymbol("ax").has_value());
  EXPECT_FALSE(phonemeFromSymbol("").has_value());
}

struct ArpabetCase {
  Phoneme phoneme;
  const char* arpabet;
};

class ToArpabetTest : public ::testing::TestWithParam<ArpabetCase> {};

TEST_P(ToArpabetTest, Maps) { EXPECT_EQ(toArpabet(GetParam().phoneme), GetParam().arpabet); }

INSTANTIATE_TEST_SUITE_P(
    Table, ToArpabetTest,
    ::testing::Values(ArpabetCase{Phoneme::AX, "AH"}, ArpabetCase{Phoneme::AH, "AH"},
                      ArpabetCase{Phoneme::HH, "HH"}, ArpabetCase{Phoneme::j, "JH"},
                      ArpabetCase{Phoneme::WH, "W"}, ArpabetCase{Phoneme::w, "W"},
                      ArpabetCase{Phoneme::IY, "IY"}, ArpabetCase{Phoneme::p, "P"},
                      ArpabetCase{Phoneme::NG, "NG"}, ArpabetCase{Phoneme::DH, "DH"},
                      ArpabetCase{Phoneme::y, "Y"}, ArpabetCase{Phoneme::ER, "ER"},
                      ArpabetCase{Phoneme::YU, "UW"}, ArpabetCase{Phoneme::WW, "W"},
                      ArpabetCase{Phoneme::AN, "AE"}));

struct FromArpabetCase {
  const char* arpabet;
  std::optional<Phoneme> phoneme;
};

class FromArpabetTest : public ::testing::TestWithParam<FromArpabetCase> {};

TEST_P(FromArpabetTest, Parses) {
  EXPECT_EQ(phonemeFromArpabet(GetParam().arpabet), GetParam().phoneme) << GetParam().arpabet;
}

INSTANTIATE_TEST_SUITE_P(
    Table, FromArpabetTest,
    ::testing::Values(FromArpabetCase{"AH0", Phoneme::AX}, FromArpabetCase{"AH1", Phoneme::AH},
                      FromArpabetCase{"AH2", Phoneme::AH}, FromArpabetCase{"AH", Phoneme::AH},
                      FromArpabetCase{"ER0", Phoneme::ER}, FromArpabetCase{"IY1", Phoneme::IY},
                      FromArpabetCase{"HH", Phoneme::HH}, FromArpabetCase{"JH", Phoneme::j},
                      FromArpabetCase{"W", Phoneme::w}, FromArpabetCase{"UW", Phoneme::UW},
                      FromArpabetCase{"AE", Phoneme::AE}, FromArpabetCase{"ZH", Phoneme::ZH},
                      FromArpabetCase{"XX", std::nullopt}, FromArpabetCase{"jh", std::nullopt},
                      FromArpabetCase{"AX", std::nullopt}, FromArpabetCase{"", std::nullopt}));

TEST(Phoneme, ArpabetRoundTripForEveryPhonemeTheRulesOrCmudictProduce) {
  // AX and WH share ARPAbet symbols with AH and w (AX comes back through the stress digit 0);
  // YU, WW, AN are schema-only and map to their nearest phone.
  for (const Phoneme ph : allPhonemes()) {
    if (ph == Phoneme::AX || ph == Phoneme::WH || ph == Phoneme::YU || ph == Phoneme::WW ||
        ph == Phoneme::AN) {
      continue;
    }
    EXPECT_EQ(phonemeFromArpabet(toArpabet(ph)), ph) << symbol(ph);
  }
  EXPECT_EQ(phonemeFromArpabet(std::string(toArpabet(Phoneme::AX)) + "0"), Phoneme::AX);
}

TEST(Phoneme, VowelsAreTheSixteenOfTable44PlusYuAndAn) {
  int vowels = 0;
  for (const Phoneme ph : allPhonemes()) vowels += isVowel(ph) ? 1 : 0;
  EXPECT_EQ(vowels, 18);
  EXPECT_TRUE(isVowel(Phoneme::AX));
  EXPECT_FALSE(isVowel(Phoneme::WW));
  EXPECT_FALSE(isVowel(Phoneme::HH));
}

}  // namespace
}  // namespace speaku2::core
