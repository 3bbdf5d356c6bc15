// The pronunciation of a chart's words: each goes through the script tokenizer and the
// phonemizer, its parts' slots joined.
#include "speaku2/core/chart_pronunciation.hpp"

#include <algorithm>
#include <string>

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
      if (p.stress) joined.stress = joined.slots.size() + *p.stress;  // the last stressed part's
      joined.slots.insert(joined.slots.end(), p.slots.begin(), p.slots.end());
      if (rank(p.source) < rank(joined.source)) joined.source = p.source;
    }
    if (parts.empty()) joined.source = PronunciationSource::Rules;
    if (parts.size() == 1) joined.variants = phonemizer.pronounce(parts.front().text).variants;
    out.push_back(std::move(joined));
  }
  useChartVariants(chart, out);
  return out;
}

namespace {

/// ARPAbet of the slots, holds left out (as the aligners' dictionaries spell a word).
std::vector<std::string> arpabetOf(const std::vector<PhonemeSlot>& slots) {
  std::vector<std::string> out;
  for (const auto& s : slots) {
    if (!s.hold) out.emplace_back(toArpabet(s.phoneme));
  }
  return out;
}

}  // namespace

void useChartVariants(const TimingChart& chart, std::vector<Pronunciation>& prons) {
  std::vector<std::vector<const TimedPhone*>> phonesOf(prons.size());
  for (const auto& p : chart.phones) {
    if (p.wordIndex >= 0 && std::size_t(p.wordIndex) < prons.size()) phonesOf[std::size_t(p.wordIndex)].push_back(&p);
  }
  for (std::size_t i = 0; i < prons.size(); ++i) {
    auto& pron = prons[i];
    if (pron.variants.empty() || phonesOf[i].empty()) continue;
    auto& phones = phonesOf[i];
    std::stable_sort(phones.begin(), phones.end(),
                     [](const TimedPhone* a, const TimedPhone* b) { return a->startSec < b->startSec; });
    std::vector<std::string> labels;
    for (const auto* p : phones) labels.push_back(p->phone);
    if (arpabetOf(pron.slots) == labels) continue;
    for (auto& v : pron.variants) {
      if (arpabetOf(v) == labels) {
        std::swap(pron.slots, v);
        break;
      }
    }
  }
}

}  // namespace speaku2::core
