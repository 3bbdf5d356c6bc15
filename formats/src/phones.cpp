#include "speaku2/formats/phones.hpp"

#include <algorithm>

#include "speaku2/core/error.hpp"

namespace speaku2::formats {

namespace {

/// Word `w`'s pronunciation spread evenly over it, as the classic engine divides a word's
/// frames over its slots (§4.3.2), appended to `phones`.
void appendSpreadPhones(const core::TimedWord& word, std::size_t w, const std::vector<core::PhonemeSlot>& slots,
                        std::vector<core::TimedPhone>& phones) {
  if (slots.empty()) return;
  const double slotSec = (word.endSec - word.startSec) / static_cast<double>(slots.size());
  const size_t firstPhone = phones.size();
  for (size_t i = 0; i < slots.size(); ++i) {
    const double start = word.startSec + slotSec * static_cast<double>(i);
    // The next slot's start, computed the same way, so that neighbours touch exactly.
    const double end = (i + 1 == slots.size()) ? word.endSec : word.startSec + slotSec * static_cast<double>(i + 1);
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

}  // namespace

std::vector<core::TimedPhone> exportPhones(const ExportContext& context) {
  const auto& chart = context.chart;
  if (!context.pronunciations.empty() && context.pronunciations.size() != chart.words.size()) {
    throw InvalidArgument("formats: " + std::to_string(context.pronunciations.size()) +
                          " pronunciations for " + std::to_string(chart.words.size()) +
                          " words; give one per word");
  }
  auto phones = chart.phones;
  // Words the aligner gave no phones (all of them for a words-only aligner; in a corrections
  // run, the words spread by phoneme count between locks) get their pronunciation spread over
  // them, so the phone formats show what the keys animate.
  if (!context.pronunciations.empty()) {
    // A phone is the word's by its index, or (phones read from a file carry none) by where its
    // middle lies.
    std::vector<bool> hasPhones(chart.words.size(), false);
    for (const auto& p : chart.phones) {
      if (p.wordIndex >= 0) {
        if (std::size_t(p.wordIndex) < hasPhones.size()) hasPhones[std::size_t(p.wordIndex)] = true;
        continue;
      }
      // Words are in speaking order: the one that may hold `mid` is the last starting at or before it.
      const double mid = 0.5 * (p.startSec + p.endSec);
      const auto after = std::upper_bound(chart.words.begin(), chart.words.end(), mid,
                                          [](double t, const core::TimedWord& w) { return t < w.startSec; });
      if (after != chart.words.begin() && mid < std::prev(after)->endSec) {
        hasPhones[std::size_t(std::prev(after) - chart.words.begin())] = true;
      }
    }
    for (size_t w = 0; w < chart.words.size(); ++w) {
      if (!hasPhones[w] && chart.words[w].endSec > chart.words[w].startSec) {
        appendSpreadPhones(chart.words[w], w, context.pronunciations[w].slots, phones);
      }
    }
  }
  std::stable_sort(phones.begin(), phones.end(), [](const auto& a, const auto& b) { return a.startSec < b.startSec; });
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
