// Choosing a script's spoken readings (readings.hpp).
#include "speaku2/align/readings.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "acoustic_run.hpp"
#include "pocketsphinx_decoder.hpp"
#include "speaku2/core/error.hpp"

namespace speaku2::align {
namespace {

/// -silprob of the word pass (acoustic_aligner.cpp, kWordSilProb): pauses inside a number
/// ("two thousand ... and five") cost as little as in the alignment itself.
constexpr double kReadingSilProb = 0.3;

std::vector<std::string> arpabetOf(const std::vector<core::PhonemeSlot>& slots) {
  std::vector<std::string> out;
  for (const auto& s : slots) {
    if (!s.hold) out.emplace_back(core::toArpabet(s.phoneme));
  }
  if (out.empty()) out.emplace_back("AH");
  return out;
}

/// Adds `text` as dictionary word `name`, its dictionary variants as name(2), ...
void addWord(detail::PsDecoder& dec, const std::string& name, const std::string& text,
             const std::function<core::Pronunciation(const std::string&)>& pronounce) {
  const core::Pronunciation p = pronounce(text);
  dec.addWord(name, arpabetOf(p.slots));
  for (std::size_t v = 0; v < p.variants.size(); ++v) {
    dec.addWord(name + "(" + std::to_string(v + 2) + ")", arpabetOf(p.variants[v]));
  }
}

}  // namespace

std::vector<ReadingChoice> chooseReadings(const audio::Signal& signal, const std::vector<core::ScriptWord>& words,
                                          const core::TimingChart& chart,
                                          const std::function<core::Pronunciation(const std::string&)>& pronounce,
                                          const ReadingOptions& options) {
  if (chart.words.size() != words.size()) {
    throw InvalidArgument("readings: a chart of " + std::to_string(chart.words.size()) + " words for " +
                          std::to_string(words.size()) + " script words");
  }
  if (signal.sampleRateHz != audio::kAnalysisRateHz) {
    throw InvalidArgument("readings: the signal is at " + std::to_string(signal.sampleRateHz) + " Hz, not " +
                          std::to_string(audio::kAnalysisRateHz));
  }
  std::vector<ReadingChoice> out;
  std::unique_ptr<detail::PsDecoder> dec;  // loaded for the first group
  const double duration = signal.durationSec();
  for (std::size_t g = 0; g < words.size(); ++g) {
    const auto& head = words[g];
    if (head.otherReadings.empty() || head.readingLength == 0 || g + head.readingLength > words.size()) continue;
    if (!dec) {
      detail::PsSettings s;
      s.silprob = kReadingSilProb;
      dec = std::make_unique<detail::PsDecoder>(options.modelDir, s);
    }
    const std::size_t end = g + head.readingLength;  // one past the group
    const std::string tag = "g" + std::to_string(g);
    std::string grammar = "#JSGF V1.0;\ngrammar readings;\npublic <utt> =";
    double t0 = chart.words[g].startSec, t1 = chart.words[end - 1].endSec;
    if (g > 0) {
      addWord(*dec, tag + "p", words[g - 1].text, pronounce);
      grammar += " " + tag + "p";
      t0 = std::min(t0, chart.words[g - 1].startSec);
    }
    grammar += " (";
    for (std::size_t r = 0; r <= head.otherReadings.size(); ++r) {
      std::vector<std::string> reading;
      if (r == 0) {
        for (std::size_t k = g; k < end; ++k) reading.push_back(words[k].text);
      } else {
        reading = head.otherReadings[r - 1];
      }
      grammar += r == 0 ? " " : " | ";
      for (std::size_t k = 0; k < reading.size(); ++k) {
        const std::string name = tag + "r" + std::to_string(r) + "w" + std::to_string(k);
        addWord(*dec, name, reading[k], pronounce);
        grammar += name + " ";
      }
    }
    grammar += ")";
    if (end < words.size()) {
      addWord(*dec, tag + "n", words[end].text, pronounce);
      grammar += " " + tag + "n";
      t1 = std::max(t1, chart.words[end].endSec);
    }
    grammar += ";\n";
    t0 = std::clamp(t0 - options.marginSec, 0.0, duration);
    t1 = std::clamp(t1 + options.marginSec, t0, duration);
    ReadingChoice choice{g, 0};
    for (const auto& seg : dec->decode(grammar, detail::toPcm(signal, t0, t1))) {
      const std::string prefix = tag + "r";
      if (seg.filler() || seg.word.compare(0, prefix.size(), prefix) != 0) continue;
      choice.reading = std::size_t(std::atoi(seg.word.c_str() + prefix.size()));
      break;
    }
    out.push_back(choice);
    g = end - 1;
  }
  return out;
}

}  // namespace speaku2::align
