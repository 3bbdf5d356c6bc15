// Scripts (`sync --script FILE` or typed text, batch manifests' script column): tokenized in
// each built-in language, every other spoken reading put in place (withReadings, as the
// acoustic aligner's choice does), and each English word pronounced as sync pronounces it.
#include <string>
#include <vector>

#include "fuzz_common.hpp"
#include "speaku2/core/phonemizer.hpp"
#include "speaku2/core/script.hpp"

namespace core = speaku2::core;

SPEAKU2_FUZZ_TARGET({
  static const core::Phonemizer english;  // the dictionary, loaded once
  for (const char* language : {"en", "it"}) {
    try {
      std::vector<std::string> directions;
      const auto words = core::tokenizeScript(input, "fuzz", &directions, language);
      for (std::size_t i = 0; i < words.size(); ++i) {
        for (std::size_t r = 1; r <= words[i].otherReadings.size(); ++r) (void)core::withReadings(words, {{i, r}});
      }
      if (std::string_view(language) != "en") continue;
      for (const auto& w : words) {
        try {
          (void)english.pronounce(w.text);
        } catch (const speaku2::Error&) {
        }
      }
    } catch (const speaku2::Error&) {
    }
  }
})
