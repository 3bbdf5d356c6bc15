#pragma once
// Shared by the aligner tests: bundled clips (test_audio/), their word labels, a prepared
// AlignInput, and the invariants every aligner output keeps (script order, no overlaps, times
// inside the range, confidences in [0, 1], phones inside their words).
#include <gtest/gtest.h>

#include <cctype>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "speaku2/align/aligner.hpp"
#include "speaku2/audio/signal.hpp"
#include "speaku2/core/phonemizer.hpp"
#include "speaku2/core/script.hpp"

namespace speaku2::align::testing {

inline std::string testAudio(const std::string& name) {
  return std::string(SPEAKU2_SOURCE_DIR) + "/test_audio/" + name;
}

inline std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Label {
  double startSec, endSec;
  std::string word;
};

/// `start<TAB>end<TAB>word` lines (a words.tsv label file).
inline std::vector<Label> readLabels(const std::string& path) {
  std::vector<Label> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    Label l;
    std::string a, b;
    if (std::getline(row, a, '\t') && std::getline(row, b, '\t') && std::getline(row, l.word)) {
      l.startSec = std::stod(a);
      l.endSec = std::stod(b);
      out.push_back(l);
    }
  }
  return out;
}

/// A word as the labels spell it: lower case letters, digits and apostrophes only.
inline std::string labelSpelling(const std::string& s) {
  std::string o;
  for (unsigned char c : s) {
    if (std::isalnum(c) || c == '\'') o.push_back(char(std::tolower(c)));
  }
  return o;
}

inline const core::Phonemizer& phonemizer() {
  static const core::Phonemizer p;
  return p;
}

struct Prepared {
  audio::Signal signal;
  AlignInput input;
};

/// test_audio/<stem><audioExt> with its script (test_audio/<stem>.txt, or `script` when given).
inline Prepared prepare(const std::string& stem, const std::string& script = "",
                        const std::string& audioExt = ".wav") {
  Prepared p;
  p.signal = audio::loadAudio(testAudio(stem + audioExt));
  p.input.signal = &p.signal;
  p.input.words = core::tokenizeScript(script.empty() ? readText(testAudio(stem + ".txt")) : script,
                                       stem + ".txt");
  for (const auto& w : p.input.words) p.input.pronunciations.push_back(phonemizer().pronounce(w.text));
  p.input.sourceName = stem + audioExt;
  return p;
}
/// The bundled clips of several speakers joined with 0.4 s of digital silence between them,
/// with their joined scripts: a take of about 40 s, several chunks.
inline Prepared speakersTake() {
  Prepared p;
  p.signal.sampleRateHz = audio::kAnalysisRateHz;
  std::string script;
  for (const std::string stem : {"LJ001-0001", "mfa_acoustic_um", "LJ001-0002", "mfa_cold_um", "LJ001-0003", "demo"}) {
    const auto clip = audio::loadAudio(testAudio(stem + ".wav"));
    p.signal.samples.insert(p.signal.samples.end(), clip.samples.begin(), clip.samples.end());
    p.signal.samples.insert(p.signal.samples.end(), std::size_t(0.4 * audio::kAnalysisRateHz), 0.0f);
    script += readText(testAudio(stem + ".txt")) + "\n";
  }
  p.input.signal = &p.signal;
  p.input.words = core::tokenizeScript(script, "speakers.txt");
  for (const auto& w : p.input.words) p.input.pronunciations.push_back(phonemizer().pronounce(w.text));
  p.input.sourceName = "speakers.wav";
  return p;
}


/// Two charts the same to the bit: every word's times, confidence, flag and source, and the
/// phones. `context` goes into each failure's message.
inline void expectSameChart(const core::TimingChart& a, const core::TimingChart& b, const std::string& context = "") {
  ASSERT_EQ(a.words.size(), b.words.size()) << context;
  for (std::size_t i = 0; i < a.words.size(); ++i) {
    EXPECT_EQ(a.words[i].startSec, b.words[i].startSec) << context << " " << a.words[i].text;
    EXPECT_EQ(a.words[i].endSec, b.words[i].endSec) << context << " " << a.words[i].text;
    EXPECT_EQ(a.words[i].confidence, b.words[i].confidence) << context << " " << a.words[i].text;
    EXPECT_EQ(a.words[i].flagged, b.words[i].flagged) << context << " " << a.words[i].text;
    EXPECT_EQ(a.words[i].source, b.words[i].source) << context << " " << a.words[i].text;
  }
  EXPECT_EQ(a.phones, b.phones) << context;
}

inline void expectInvariants(const core::TimingChart& chart, std::size_t words, double startSec,
                             double endSec) {
  ASSERT_EQ(chart.words.size(), words);
  for (std::size_t i = 0; i < chart.words.size(); ++i) {
    const auto& w = chart.words[i];
    EXPECT_GE(w.startSec, startSec - 1e-9) << w.text;
    EXPECT_LE(w.endSec, endSec + 1e-9) << w.text;
    EXPECT_LE(w.startSec, w.endSec) << w.text;
    EXPECT_GE(w.confidence, 0.0) << w.text;
    EXPECT_LE(w.confidence, 1.0) << w.text;
    if (i > 0) {
      EXPECT_GE(w.startSec, chart.words[i - 1].endSec - 1e-9) << "overlap at " << w.text;
    }
  }
  for (std::size_t i = 0; i < chart.phones.size(); ++i) {
    const auto& ph = chart.phones[i];
    ASSERT_GE(ph.wordIndex, 0);
    ASSERT_LT(ph.wordIndex, int(words));
    const auto& w = chart.words[std::size_t(ph.wordIndex)];
    EXPECT_LE(ph.startSec, ph.endSec);
    EXPECT_GE(ph.startSec, w.startSec - 1e-9) << ph.phone << " of " << w.text;
    EXPECT_LE(ph.endSec, w.endSec + 1e-9) << ph.phone << " of " << w.text;
    EXPECT_GE(ph.confidence, 0.0);
    EXPECT_LE(ph.confidence, 1.0);
    if (i > 0) {
      EXPECT_GE(ph.startSec, chart.phones[i - 1].endSec - 1e-9)
          << "phone overlap: " << chart.phones[i - 1].phone << " of word "
          << chart.phones[i - 1].wordIndex << " and " << ph.phone << " of word " << ph.wordIndex;
    }
  }
}

}  // namespace speaku2::align::testing
