// Manual correction: what a plan says beyond which words are locked where (planCorrections,
// corrections.hpp): why a corrected word counts (a boundary it shares), which words must keep
// touching, and which phones of a locked word are locked. A kept word keeps the phones the run
// the file was made from wrote for it, and with them its pronunciation; the phone tier of the
// file is a correction too.
#include <algorithm>
#include <cmath>

#include "corrections_detail.hpp"
#include "speaku2/align/constrained.hpp"
#include "speaku2/core/phoneme.hpp"

namespace speaku2::pipeline::detail {
namespace {

std::vector<std::string> labelsOf(const std::vector<core::TimedPhone>& phones) {
  std::vector<std::string> out;
  for (const auto& p : phones) out.push_back(p.phone);
  return out;
}

std::vector<std::string> labelsOf(const std::vector<core::PhonemeSlot>& slots) {
  std::vector<std::string> out;
  for (const auto& s : slots) {
    if (!s.hold) out.emplace_back(core::toArpabet(s.phoneme));
  }
  return out;
}

// The labels are one of the word's pronunciations (any variant): its lexicon entry still says
// so. A word without phones, or without a pronunciation to compare with, passes.
bool stillPronounced(const std::vector<std::string>& labels, const core::Pronunciation* pron) {
  if (!pron || labels.empty() || (pron->slots.empty() && pron->variants.empty())) return true;
  // A phone no pronunciation has (the acoustic aligner's spoken noise for a hesitation): the
  // aligner's choice, not the lexicon's, so nothing to compare.
  if (std::any_of(labels.begin(), labels.end(), [](const std::string& l) { return !core::phonemeFromArpabet(l); })) {
    return true;
  }
  if (labelsOf(pron->slots) == labels) return true;
  return std::any_of(pron->variants.begin(), pron->variants.end(),
                     [&](const auto& v) { return labelsOf(v) == labels; });
}

// Every phone time of `phones` locked, clamped into the lock's times.
std::vector<align::PhoneLock> allLocked(const std::vector<core::TimedPhone>& phones, const align::WordLock& l) {
  std::vector<align::PhoneLock> out;
  for (const auto& p : phones) {
    const double s = std::clamp(p.startSec, l.startSec, l.endSec);
    out.push_back({p.phone, s, std::clamp(p.endSec, s, l.endSec)});
  }
  return out;
}

// A newly corrected word: the recorded phone times that still fit inside its new times, with
// kMinPhoneSec for each phone between them and a moved edge; the others are aligned again.
std::vector<align::PhoneLock> fitted(const std::vector<core::TimedPhone>& phones, const align::WordLock& l,
                                     bool startMoved, bool endMoved) {
  const std::size_t m = phones.size();
  std::vector<align::PhoneLock> out;
  const double minSec = align::kMinPhoneSec;
  // t fits as a time with `before` phones before it and `after` after it.
  const auto fits = [&](double t, std::size_t before, std::size_t after) -> std::optional<double> {
    if (t < l.startSec + minSec * double(before) || t > l.endSec - minSec * double(after)) return std::nullopt;
    return t;
  };
  for (std::size_t k = 0; k < m; ++k) {
    align::PhoneLock p{phones[k].phone, std::nullopt, std::nullopt};
    if (!(k == 0 && startMoved)) p.startSec = fits(phones[k].startSec, k, m - k);
    if (!(k + 1 == m && endMoved)) p.endSec = fits(phones[k].endSec, k + 1, m - 1 - k);
    out.push_back(std::move(p));
  }
  return out;
}

// Locked times that do not follow each other (a file's phones dragged across each other) are
// aligned instead: each locked time is at least the one before it.
void keepInOrder(std::vector<align::PhoneLock>& phones, double startSec) {
  double floor = startSec;
  for (auto& p : phones) {
    for (std::optional<double>* t : {&p.startSec, &p.endSec}) {
      if (!*t) continue;
      if (**t < floor) {
        t->reset();
      } else {
        floor = **t;
      }
    }
  }
}

}  // namespace

// Corrected words whose only moved edges are boundaries they share with a corrected
// neighbour that moved the same boundary (one drag in Praat moves the end of one word and the
// start of the next): WordReason::SharedBoundary, and how many such boundaries there are.
void markSharedBoundaries(CorrectionPlan& plan, const std::vector<BaseWord>& words,
                          const std::vector<core::TimedWord>& file, double toleranceSec) {
  const std::size_t n = words.size();
  const auto moved = [&](std::size_t i, bool end) {
    const auto& at = *words[i].at;
    const auto& f = file[*plan.fileWord[i]];
    return end ? std::abs(f.endSec - at.second) > toleranceSec : std::abs(f.startSec - at.first) > toleranceSec;
  };
  const auto isMoved = [&](std::size_t i) {
    return i < n && plan.reasons[i] == WordReason::Moved && words[i].at && plan.fileWord[i];
  };
  // The boundary after word i: both words moved it, to the same time, from a shared time.
  std::vector<bool> shared(n, false);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    if (!isMoved(i) || !isMoved(i + 1) || !moved(i, true) || !moved(i + 1, false)) continue;
    const bool sameNow = std::abs(file[*plan.fileWord[i]].endSec - file[*plan.fileWord[i + 1]].startSec) <= toleranceSec;
    const bool sameBefore = std::abs(words[i].at->second - words[i + 1].at->first) <= toleranceSec;
    if (sameNow && sameBefore) {
      shared[i] = true;
      ++plan.sharedBoundaries;
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!isMoved(i)) continue;
    const bool startOk = !moved(i, false) || (i > 0 && shared[i - 1]);
    const bool endOk = !moved(i, true) || shared[i];
    if (startOk && endOk) plan.reasons[i] = WordReason::SharedBoundary;
  }
}

// Words that touched in the base run, next to each other there, whose shared boundary the file
// did not move: they must touch after re-alignment too (CorrectionPlan::joinedAfter).
void findJoins(CorrectionPlan& plan, const std::vector<BaseWord>& words,
               const std::vector<core::TimedWord>& file, double toleranceSec) {
  for (std::size_t i = 0; i + 1 < words.size(); ++i) {
    const BaseWord& a = words[i];
    const BaseWord& b = words[i + 1];
    if (!a.at || !b.at || !a.word || !b.word || *b.word != *a.word + 1) continue;
    if (!plan.fileWord[i] || !plan.fileWord[i + 1]) continue;
    if (std::abs(a.at->second - b.at->first) > toleranceSec) continue;  // a pause between them
    const auto& fa = file[*plan.fileWord[i]];
    const auto& fb = file[*plan.fileWord[i + 1]];
    if (std::abs(fa.endSec - a.at->second) > toleranceSec || std::abs(fb.startSec - b.at->first) > toleranceSec) {
      continue;  // the file moved the boundary
    }
    plan.joinedAfter.push_back(i);
  }
}

std::vector<std::vector<core::TimedPhone>> phonesByWord(const std::vector<core::TimedPhone>& phones,
                                                        const std::vector<core::TimedWord>& words) {
  std::vector<std::vector<core::TimedPhone>> out(words.size());
  for (const auto& p : phones) {
    int wi = p.wordIndex;
    if (wi < 0 || std::size_t(wi) >= words.size()) {
      const double mid = (p.startSec + p.endSec) / 2;
      wi = -1;
      for (std::size_t i = 0; i < words.size() && wi < 0; ++i) {
        if (mid >= words[i].startSec && mid <= words[i].endSec) wi = int(i);
      }
      if (wi < 0) continue;
    }
    out[std::size_t(wi)].push_back(p);
  }
  for (auto& ps : out) {
    std::stable_sort(ps.begin(), ps.end(), [](const auto& a, const auto& b) { return a.startSec < b.startSec; });
  }
  return out;
}

PhoneChanges phoneChanges(const core::TimingChart& file, const TimingRecord& run,
                          const std::vector<std::optional<std::size_t>>& runWord, double toleranceSec) {
  PhoneChanges changed;
  if (file.phones.empty() || run.phones.empty()) return changed;
  const auto filePhones = phonesByWord(file.phones, file.words);
  const auto runPhones = phonesByWord(run.phones, run.words);
  for (std::size_t j = 0; j < file.words.size() && j < runWord.size(); ++j) {
    if (!runWord[j] || *runWord[j] >= runPhones.size()) continue;
    const auto& f = filePhones[j];
    const auto& r = runPhones[*runWord[j]];
    if (labelsOf(f) != labelsOf(r)) continue;
    for (std::size_t k = 0; k < f.size(); ++k) {
      for (const double d : {std::abs(f[k].startSec - r[k].startSec), std::abs(f[k].endSec - r[k].endSec)}) {
        if (d > toleranceSec) {
          ++changed.count;
        } else {
          changed.offSec += d;
        }
      }
    }
  }
  return changed;
}

void lockPhones(CorrectionPlan& plan, const core::TimingChart& file, const TimingRecord* base,
                const std::vector<BaseWord>& bases, const std::vector<core::Pronunciation>& pronunciations,
                double toleranceSec) {
  const auto filePhones = phonesByWord(file.phones, file.words);
  const auto basePhones = base ? phonesByWord(base->phones, base->words)
                               : std::vector<std::vector<core::TimedPhone>>{};
  for (auto& l : plan.locks) {
    const std::size_t i = l.wordIndex;
    const core::Pronunciation* pron = i < pronunciations.size() ? &pronunciations[i] : nullptr;
    const std::vector<core::TimedPhone>* fromFile =
        plan.fileWord[i] && *plan.fileWord[i] < filePhones.size() ? &filePhones[*plan.fileWord[i]] : nullptr;
    if (!base) {
      // Every word is the file's: so are its phones, when it has them and they say the word.
      if (fromFile && !fromFile->empty() && stillPronounced(labelsOf(*fromFile), pron)) {
        l.phones = allLocked(*fromFile, l);
        keepInOrder(*l.phones, l.startSec);
      }
      continue;
    }
    // A history from before phones were recorded, a word the base run lacks, or a correction
    // undone (its times are another run's): its phones are aligned inside its times.
    const auto& baseWord = bases[i].word;
    if (base->phones.empty() || !baseWord || *baseWord >= basePhones.size() ||
        plan.reasons[i] == WordReason::Undone) {
      continue;
    }
    const auto& was = basePhones[*baseWord];
    if (!stillPronounced(labelsOf(was), pron)) continue;  // pronunciation edited in the lexicon
    const auto& bw = base->words[*baseWord];
    const WordReason why = plan.reasons[i];
    std::vector<align::PhoneLock> phones;
    if (why == WordReason::Moved || why == WordReason::SharedBoundary) {
      phones = fitted(was, l, std::abs(l.startSec - bw.startSec) > toleranceSec,
                      std::abs(l.endSec - bw.endSec) > toleranceSec);
    } else {
      phones = allLocked(was, l);
    }
    // The file's phones, where they are the recorded ones with boundaries moved: the phones on
    // both sides of a moved boundary are locked at the file's times, the word's other phones
    // are aligned again between them. The word's own edges stay the word tier's.
    if (fromFile && labelsOf(*fromFile) == labelsOf(was)) {
      const auto& f = *fromFile;
      const std::size_t m = f.size();
      std::vector<bool> edited(m, false);
      int movedEdges = 0;
      for (std::size_t k = 0; k + 1 < m; ++k) {
        const bool moved = std::abs(f[k].endSec - was[k].endSec) > toleranceSec ||
                           std::abs(f[k + 1].startSec - was[k + 1].startSec) > toleranceSec;
        if (!moved) continue;
        ++movedEdges;
        edited[k] = true;
        edited[k + 1] = true;
      }
      if (movedEdges > 0) {
        plan.movedPhoneEdges[i] = movedEdges;
        for (std::size_t k = 0; k < m; ++k) {
          auto& p = phones[k];
          const auto inWord = [&](double t) { return std::clamp(t, l.startSec, l.endSec); };
          if (!edited[k]) {
            if (k > 0) p.startSec.reset();
            if (k + 1 < m) p.endSec.reset();
            continue;
          }
          if (k > 0) p.startSec = inWord(f[k].startSec);
          if (k + 1 < m) p.endSec = inWord(f[k].endSec);
        }
      }
    }
    keepInOrder(phones, l.startSec);
    l.phones = std::move(phones);
  }
}

}  // namespace speaku2::pipeline::detail
