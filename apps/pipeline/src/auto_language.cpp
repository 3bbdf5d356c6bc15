#include "speaku2/pipeline/auto_language.hpp"

#include <optional>

#include "speaku2/core/dictionary.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/language.hpp"
#include "speaku2/core/text.hpp"

namespace speaku2::pipeline {

std::string resolveAutoLanguage(core::PhonemizerOptions& g2p, std::string_view scriptText) {
  if (core::asciiLower(g2p.language) != "auto") return "";
  std::optional<core::PronunciationDictionary> english;
  try {
    english = core::PronunciationDictionary::load(g2p.dictionaryPath, core::PronunciationDictionary::Symbols::Arpabet);
  } catch (const speaku2::Error& e) {
    throw InvalidArgument(std::string("--language auto judges the script by the English dictionary, and ") + e.what() +
                          "; install cmudict or choose the language (--language en, --language it)");
  }
  const auto choice = core::chooseLanguage(scriptText, *english);
  g2p.language = choice.code;
  std::string fits;
  for (const auto& [code, n] : choice.fits) {
    fits += (fits.empty() ? "" : ", ") + std::to_string(n) + " " + core::language(code).name;
  }
  return "--language auto chose " + core::language(choice.code).name + ": of the script's " +
         std::to_string(choice.words) + " words, " + fits + " (docs/languages.md)";
}

}  // namespace speaku2::pipeline
