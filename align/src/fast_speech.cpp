// "auto"'s second try for fast speech (fast_speech.hpp).
#include "speaku2/align/fast_speech.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "speaku2/align/segmenter.hpp"
#include "speaku2/core/durations.hpp"

namespace speaku2::align {
namespace {

std::string fmt(double v, int digits) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

/// Mean over words of the mean |difference| of their starts and ends, s.
double meanApartSec(const core::TimingChart& a, const core::TimingChart& b) {
  const std::size_t n = std::min(a.words.size(), b.words.size());
  if (n == 0) return 0.0;
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sum += 0.5 * (std::abs(a.words[i].startSec - b.words[i].startSec) +
                  std::abs(a.words[i].endSec - b.words[i].endSec));
  }
  return sum / double(n);
}

std::size_t fallbackWords(const core::TimingChart& chart) {
  return std::size_t(std::count_if(chart.words.begin(), chart.words.end(), [](const core::TimedWord& w) {
    return w.source == core::TimingSource::Fallback || w.endSec <= w.startSec;
  }));
}

}  // namespace

double speechRateRatio(const AlignInput& input) {
  SegmenterOptions seg;
  seg.lowSnr = true;  // as the energy aligner finds its islands
  const double rs = input.rangeStartSec;
  const double re = input.rangeEndSec < 0.0 ? input.signal->durationSec() : input.rangeEndSec;
  double speechSec = 0.0;
  for (const auto& isl : findSpeechIslands(*input.signal, seg)) {
    speechSec += std::max(0.0, std::min(isl.endSec, re) - std::max(isl.startSec, rs));
  }
  const core::DurationModel model(input.language);  // the script's language's durations
  double expectedSec = 0.0;
  for (const auto& p : input.pronunciations) expectedSec += model.expectedWordSec(p);
  if (speechSec <= 0.0 || expectedSec <= 0.0) {
    throw InputError("align: " + input.sourceName + ": no speech to measure the speech rate of");
  }
  return speechSec / expectedSec;
}

FastSpeechRetry::FastSpeechRetry(std::unique_ptr<Aligner> primary, std::unique_ptr<Aligner> lenient,
                                 std::unique_ptr<Aligner> energy, FastSpeechOptions options)
    : primary_(std::move(primary)), lenient_(std::move(lenient)), energy_(std::move(energy)),
      options_(options) {
  if (!primary_ || !lenient_ || !energy_) {
    throw InvalidArgument("align: FastSpeechRetry needs a primary, a lenient and an energy aligner");
  }
}

std::string FastSpeechRetry::name() const { return primary_->name(); }

std::string FastSpeechRetry::lastNote() const {
  std::lock_guard lock(mutex_);
  return note_;
}

core::TimingChart FastSpeechRetry::align(const AlignInput& input) const {
  {
    std::lock_guard lock(mutex_);
    note_.clear();
  }
  try {
    return primary_->align(input);
  } catch (const ScriptFitError& rejected) {
    // Corrections choose their own spans; only a whole take is judged as fast speech.
    if (!input.locks.empty() || input.betweenLocks) throw;
    const double ratio = speechRateRatio(input);
    const std::string why = std::string(rejected.what()) + "; ";
    if (ratio >= options_.fastBelowRatio) throw;
    core::TimingChart lenient, energy;
    try {
      lenient = lenient_->align(input);
      energy = energy_->align(input);
    } catch (const InputError& e) {
      throw ScriptFitError(why + "aligning it again as fast speech failed too: " + e.what());
    }
    // Words the acoustic pass left to its energy fallback are not a second opinion.
    if (const std::size_t n = fallbackWords(lenient); n > 0) {
      throw ScriptFitError(why + "aligned again as fast speech, the acoustic pass could not place " +
                           std::to_string(n) + " of " + std::to_string(lenient.words.size()) + " words");
    }
    const double apart = meanApartSec(lenient, energy);
    if (apart > options_.agreeWithinSec) {
      throw ScriptFitError(why + "aligned again as fast speech (" + fmt(1.0 / ratio, 1) +
                           " times the usual rate), the acoustic and energy passes disagree by " +
                           fmt(apart * 1000.0, 0) + " ms per word");
    }
    core::TimingChart chart = std::move(lenient);
    const core::TimingChart& other = energy;
    std::size_t flagged = 0;
    for (std::size_t i = 0; i < chart.words.size() && i < other.words.size(); ++i) {
      auto& w = chart.words[i];
      if (w.source == core::TimingSource::Locked) continue;
      const double apartSec = std::max(std::abs(w.startSec - other.words[i].startSec),
                                       std::abs(w.endSec - other.words[i].endSec));
      w.flagged = apartSec > options_.flagApartSec;
      flagged += w.flagged;
      // The acoustic score of a voice faster than the model is low on every word, right or not;
      // two independent passes agreeing on the word is the better evidence: 1 when they agree
      // exactly, 0.5 at flagApartSec apart.
      if (!w.flagged) w.confidence = std::max(w.confidence, 1.0 - 0.5 * apartSec / options_.flagApartSec);
    }
    std::lock_guard lock(mutex_);
    note_ = "fast speech: the speech is " + fmt(1.0 / ratio, 1) + " times as fast as usual for its script, "
            "which the acoustic model's fit checks rejected; aligned again as fast speech, where the "
            "acoustic and energy passes agree within " + fmt(apart * 1000.0, 0) + " ms per word; kept the " +
            lenient_->name() + " result, " + std::to_string(flagged) +
            " word(s) flagged where the two differ by more than " + fmt(options_.flagApartSec * 1000.0, 0) + " ms";
    return chart;
  }
}

}  // namespace speaku2::align
