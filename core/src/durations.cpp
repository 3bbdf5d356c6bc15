// The duration model of durations.hpp.
#include "speaku2/core/durations.hpp"

#include <sstream>
#include <string>

#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/language.hpp"

namespace speaku2::core {
namespace {
/// Used for phones missing from the table until the overall mean is known, seconds.
constexpr double kDefaultPhoneSec = 0.08;
constexpr double kDefaultPhoneSdSec = 0.04;
}  // namespace

DurationModel::DurationModel(std::string_view language) {
  const std::string file = core::language(language).durations;
  const auto content = embeddedData(file);
  if (!content) {
    throw InvalidArgument("durations: no duration table for language '" + std::string(language) +
                          "' (core/data/" + file + ")");
  }
  std::vector<bool> have(kPhonemeCount, false);
  table_.assign(kPhonemeCount, PhoneDuration{kDefaultPhoneSec, kDefaultPhoneSdSec});
  stressed_.assign(kPhonemeCount, std::nullopt);
  std::istringstream in{std::string(*content)};
  std::string line;
  int lineNo = 0;
  double sum = 0.0;
  int n = 0;
  while (std::getline(in, line)) {
    ++lineNo;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream row(line);
    std::string ph;
    double mean = 0, sd = 0;
    if (!(row >> ph >> mean >> sd) || mean <= 0 || sd <= 0) {
      throw InputError("durations: core/data/" + file + ": line " + std::to_string(lineNo) +
                       ": expected PHONE<TAB>mean_ms<TAB>sd_ms with positive numbers, got '" +
                       line + "'");
    }
    const auto p = phonemeFromArpabet(ph);
    if (!p) {
      throw InputError("durations: core/data/" + file + ": line " + std::to_string(lineNo) +
                       ": unknown ARPAbet phone '" + ph + "'");
    }
    if (ph.back() == '1') {  // a stressed vowel's row ("AA1"); the plain row is every other
      if (!isVowel(*p)) {
        throw InputError("durations: core/data/" + file + ": line " + std::to_string(lineNo) +
                         ": only a vowel has a stressed row, not '" + ph + "'");
      }
      stressed_[std::size_t(*p)] = PhoneDuration{mean / 1000.0, sd / 1000.0};
      continue;
    }
    table_[std::size_t(*p)] = {mean / 1000.0, sd / 1000.0};
    have[std::size_t(*p)] = true;
    sum += mean / 1000.0;
    ++n;
  }
  // Phones the table lacks: AX shares ARPAbet AH; the schema-only ones take their ARPAbet twin.
  for (Phoneme ph : allPhonemes()) {
    if (have[std::size_t(ph)]) continue;
    const auto twin = phonemeFromArpabet(toArpabet(ph));
    if (twin && have[std::size_t(*twin)]) {
      table_[std::size_t(ph)] = table_[std::size_t(*twin)];
    } else if (n > 0) {
      table_[std::size_t(ph)] = {sum / n, sum / n / 2};
    }
  }
}

PhoneDuration DurationModel::of(Phoneme ph, bool stressed) const {
  if (stressed && stressed_[std::size_t(ph)]) return *stressed_[std::size_t(ph)];
  return table_[std::size_t(ph)];
}

double DurationModel::expectedWordSec(const Pronunciation& pron) const {
  double s = 0.0;
  for (std::size_t i = 0; i < pron.slots.size(); ++i) {
    if (!pron.slots[i].hold) s += of(pron.slots[i].phoneme, pron.stress == i).meanSec;
  }
  return s > 0.0 ? s : kDefaultPhoneSec;
}

}  // namespace speaku2::core
