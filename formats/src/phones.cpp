#include "speaku2/formats/phones.hpp"

#include <algorithm>

#include "speaku2/core/error.hpp"

namespace speaku2::formats {

std::vector<core::TimedPhone> exportPhones(const ExportContext& context) {
  const auto& chart = context.chart;
  if (!chart.phones.empty()) {
    auto phones = chart.phones;
    std::stable_sort(phones.begin(), phones.end(), [](const auto& a, const auto& b) {
      return a.startSec < b.startSec;
    });
    return phones;
  }
  if (context.pronunciations.empty()) return {};
  if (context.pronunciations.size() != chart.words.size()) {
    throw InvalidArgument("formats: " + std::to_string(context.pronunciations.size()) +
                          " pronunciations for " + std::to_string(chart.words.size()) +
                          " words; give one per word");
  }
  std::vector<core::TimedPhone> phones;
  for (size_t w = 0; w < chart.words.size(); ++w) {
    const auto& word = chart.words[w];
    const auto& slots = context.pronunciations[w].slots;
    if (slots.empty()) continue;
    // Even split, as the classic engine divides a word's frames over its slots (§4.3.2).
    const double slotSec = (word.endSec - word.startSec) / static_cast<double>(slots.size());
    const size_t firstPhone = phones.size();
    for (size_t i = 0; i < slots.size(); ++i) {
      const double start = word.startSec + slotSec * static_cast<double>(i);
      const double end = (i + 1 == slots.size()) ? word.endSec : start + slotSec;
      if (slots[i].hold) {
        // The apostrophe trick holds the previous viseme: extend the previous phone of this word
        // (a hold at the start of a word is merged into the word's next phone below).
        if (phones.size() > firstPhone) phones.back().endSec = end;
        continue;
      }
      core::TimedPhone phone;
      phone.phone = std::string(core::toArpabet(slots[i].phoneme));
      phone.startSec = (phones.size() == firstPhone) ? word.startSec : start;
      phone.endSec = end;
      phone.wordIndex = static_cast<int>(w);
      phone.confidence = word.confidence;
      phones.push_back(std::move(phone));
    }
  }
  return phones;
}

double exportDurationSec(const ExportContext& context) {
  if (context.audioSec > 0.0) return context.audioSec;
  double end = 0.0;
  for (const auto& w : context.chart.words) end = std::max(end, w.endSec);
  for (const auto& p : context.chart.phones) end = std::max(end, p.endSec);
  return end;
}

int groupOfPhone(const core::VisemeSchema& schema, const std::string& phone) {
  if (phone.empty() || phone == "sil" || phone == "SIL" || phone == "sp" || phone == "spn" ||
      phone == "<sil>") {
    return schema.restGroup;
  }
  const auto ph = core::phonemeFromArpabet(phone);
  if (!ph) {
    throw InputError("formats: phone '" + phone +
                     "' is not a CMU ARPAbet phone (expected e.g. AH, JH, sil)");
  }
  return schema.groupOf(*ph);
}

}  // namespace speaku2::formats
