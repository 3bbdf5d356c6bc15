// Letter-to-sound rule tables (`phonemes --rules FILE`, format of core/data/lang/en/letter_rules.tsv):
// parsed, then applied to words that reach every group, digraphs, apostrophes and hyphens.
#include "fuzz_common.hpp"
#include "speaku2/core/nrl_rules.hpp"

SPEAKU2_FUZZ_TARGET({
  const auto rules = speaku2::core::NrlRules::parse(input, "fuzz");
  for (const char* word : {"hello", "Phonemes", "don't", "x-ray", "quickly", "AZURE", "rhythm", "e"}) {
    try {
      (void)rules.apply(word, {2});
    } catch (const speaku2::Error&) {
    }
  }
})
