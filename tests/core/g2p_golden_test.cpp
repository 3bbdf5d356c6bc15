// Golden words through the NRL rules and through dictionary+rules (tests/golden/g2p/words.tsv):
// word<TAB>rules<TAB>auto<TAB>auto_source, NRL symbols, ' = hold, strings compared exactly.
// The rules column pins the output of the reference rule table (core/data/lang/en/letter_rules.tsv, the
// thesis' worked examples IN and HELLO among them); the auto column is CMUdict's entry as
// Debian ships it (no stress digits) or, for words it lacks, the rules with the apostrophe trick.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "speaku2/core/data.hpp"
#include "speaku2/core/phonemizer.hpp"

namespace speaku2::core {
namespace {

const std::filesystem::path kGolden =
    std::filesystem::path(SPEAKU2_SOURCE_DIR) / "tests/golden/g2p/words.tsv";

struct Row {
  std::string word, rules, autoSlots, autoSource;
};

std::vector<Row> readRows() {
  std::vector<Row> rows;
  std::istringstream in(readTextFile(kGolden));
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<std::string> f;
    std::istringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, '\t')) f.push_back(cell);
    if (f.size() != 4) throw std::runtime_error("words.tsv: bad line: " + line);
    rows.push_back({f[0], f[1], f[2], f[3]});
  }
  return rows;
}

TEST(G2pGolden, RulesAndDictionaryGiveTheGoldenPronunciations) {
  PhonemizerOptions rulesOptions;
  rulesOptions.mode = G2pMode::Rules;
  rulesOptions.dictionaryPath.clear();
  const Phonemizer rules(rulesOptions);
  const Phonemizer autoMode{PhonemizerOptions{}};
  if (autoMode.dictionarySize() == 0) GTEST_SKIP() << "CMUdict (pocketsphinx-en-us) not installed";
  const auto rows = readRows();
  ASSERT_GE(rows.size(), 30u);
  std::string regenerated = "word\trules\tauto\tauto_source\n";
  for (const auto& r : rows) {
    const auto viaRules = rules.pronounce(r.word);
    const auto viaAuto = autoMode.pronounce(r.word);
    EXPECT_EQ(formatSlots(viaRules.slots), r.rules) << r.word << " (rules)";
    EXPECT_EQ(formatSlots(viaAuto.slots), r.autoSlots) << r.word << " (auto)";
    EXPECT_EQ(toString(viaAuto.source), r.autoSource) << r.word;
    regenerated += r.word + "\t" + formatSlots(viaRules.slots) + "\t" + formatSlots(viaAuto.slots) +
                   "\t" + std::string(toString(viaAuto.source)) + "\n";
  }
  if (const char* update = std::getenv("SPEAKU2_UPDATE_GOLDEN"); update && std::string(update) == "1") {
    writeFileAtomically(kGolden, regenerated);
  }
}

}  // namespace
}  // namespace speaku2::core
