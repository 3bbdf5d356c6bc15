// The pronunciation of a chart's words: each goes through the script tokenizer and the
// phonemizer, its parts' slots joined.
#include "speaku2/core/chart_pronunciation.hpp"

#include "speaku2/core/script.hpp"

namespace speaku2::core {

std::vector<Pronunciation> pronounceChart(const TimingChart& chart, const Phonemizer& phonemizer) {
  // Lower rank = less reliable; the joined word reports its least reliable part.
  const auto rank = [](PronunciationSource s) {
    return s == PronunciationSource::Rules ? 0 : s == PronunciationSource::Dictionary ? 1 : 2;
  };
  std::vector<Pronunciation> out;
  out.reserve(chart.words.size());
  for (std::size_t i = 0; i < chart.words.size(); ++i) {
    const TimedWord& w = chart.words[i];
    Pronunciation joined;
    joined.source = PronunciationSource::Lexicon;
    const auto parts = tokenizeScript(w.text, "chart word " + std::to_string(i + 1), nullptr,
                                      phonemizer.languageCode());
    for (const auto& part : parts) {
      Pronunciation p = phonemizer.pronounce(part.text);
      joined.slots.insert(joined.slots.end(), p.slots.begin(), p.slots.end());
      if (rank(p.source) < rank(joined.source)) joined.source = p.source;
    }
    if (parts.empty()) joined.source = PronunciationSource::Rules;
    out.push_back(std::move(joined));
  }
  return out;
}

}  // namespace speaku2::core
