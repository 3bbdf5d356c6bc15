// g2p_accuracy: how well the text-to-phoneme paths reproduce CMUdict (docs/g2p.md).
//
// For every word of the reference dictionary, and for its most frequent words, compares
//   rules       the NRL letter-to-sound rules alone (Phonemizer in Rules mode, the 2002 plug-in)
//   dict+rules  the Phonemizer in Auto mode with the same dictionary loaded (what `speaku2`
//               does by default; measures that nothing is lost between CMUdict and the output)
// against the dictionary's pronunciations, as ARPAbet without stress digits (AH0 and AH are
// both AH, so the NRL schwa AX counts as right where CMUdict has AH0). Holds do not occur in
// dictionary words' output except for an apostrophe the rules read as the thesis' trick; they
// are dropped before comparing (a hold adds no phoneme).
//
//   word accuracy       = words whose output equals one of the word's variants / words
//   phoneme error rate  = sum over words of min over variants of edit distance(output, variant)
//                         / sum of that variant's length  (substitutions, insertions, deletions)
//
// Word frequency: the unigram probabilities of the English language model that Debian's
// pocketsphinx-en-us installs next to CMUdict (en-us.lm.bin, read with sphinxbase). The "top N"
// set is the N most probable unigrams that are dictionary words made of letters and apostrophes.
//
// Usage: g2p_accuracy [--dict FILE] [--lm FILE] [--top N] [--errors FILE] [--labels DIR]
// Prints a Markdown table on stdout. Exit 1 when a file cannot be read.

#include <sphinxbase/err.h>
#include <sphinxbase/logmath.h>
#include <sphinxbase/ngram_model.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_set>
#include <utility>
#include <vector>

#include "speaku2/core/data.hpp"
#include "speaku2/core/dictionary.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/phonemizer.hpp"
#include "speaku2/core/timing_io.hpp"

namespace {

using speaku2::core::G2pMode;
using speaku2::core::Phonemizer;
using speaku2::core::PhonemizerOptions;
using speaku2::core::PhonemeSlot;
using speaku2::core::PronunciationDictionary;

using Phones = std::vector<std::string_view>;

Phones arpabet(const std::vector<PhonemeSlot>& slots) {
  Phones out;
  for (const auto& s : slots) {
    if (!s.hold) out.push_back(speaku2::core::toArpabet(s.phoneme));
  }
  return out;
}

std::size_t editDistance(const Phones& a, const Phones& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

struct Score {
  std::size_t words = 0;
  std::size_t correct = 0;
  std::size_t errors = 0;     ///< edit operations
  std::size_t refPhones = 0;  ///< phones of the closest variant
  std::size_t failed = 0;     ///< the system threw (counted wrong, all phones in error)

  void add(const Phones& output, const std::vector<Phones>& variants) {
    ++words;
    std::size_t best = static_cast<std::size_t>(-1);
    std::size_t bestLen = 0;
    for (const auto& v : variants) {
      const std::size_t d = editDistance(output, v);
      if (d < best) {
        best = d;
        bestLen = v.size();
      }
    }
    if (best == 0) ++correct;
    errors += best;
    refPhones += bestLen;
  }
  void addFailure(const std::vector<Phones>& variants) {
    ++words;
    ++failed;
    errors += variants.front().size();
    refPhones += variants.front().size();
  }
  double accuracy() const { return words ? 100.0 * static_cast<double>(correct) / static_cast<double>(words) : 0.0; }
  double per() const { return refPhones ? 100.0 * static_cast<double>(errors) / static_cast<double>(refPhones) : 0.0; }
};

std::string join(const Phones& p) {
  std::string out;
  for (const auto& s : p) out += (out.empty() ? "" : " ") + std::string(s);
  return out;
}

/// Scores `system` on `words`; when `errors` is given, appends "word<TAB>output<TAB>reference"
/// for each word that is not exactly right.
Score evaluate(const Phonemizer& system, const PronunciationDictionary& dict,
               const std::vector<std::string>& words, std::string* errors = nullptr) {
  Score score;
  for (const auto& w : words) {
    std::vector<Phones> variants;
    for (const auto& v : dict.find(w)) variants.push_back(arpabet(v));
    const std::size_t before = score.correct;
    std::string output;
    try {
      const Phones out = arpabet(system.pronounce(w).slots);
      output = join(out);
      score.add(out, variants);
    } catch (const speaku2::Error& e) {
      output = std::string("(error: ") + e.what() + ")";
      score.addFailure(variants);
    }
    if (errors && score.correct == before) *errors += w + "\t" + output + "\t" + join(variants.front()) + "\n";
  }
  return score;
}

bool isPlainWord(std::string_view w) {
  if (w.empty()) return false;
  bool letter = false;
  for (const char c : w) {
    if (c >= 'a' && c <= 'z') letter = true;
    else if (c != '\'') return false;
  }
  return letter;
}

/// Dictionary words ranked by unigram probability in the language model, most probable first.
std::vector<std::string> wordsByFrequency(const std::string& lmPath, const PronunciationDictionary& dict,
                                          std::size_t count) {
  err_set_logfp(nullptr);  // sphinxbase logs every step of loading to stderr otherwise
  std::unique_ptr<logmath_t, int (*)(logmath_t*)> lmath(logmath_init(1.0001, 0, 0), logmath_free);
  std::unique_ptr<ngram_model_t, int (*)(ngram_model_t*)> lm(
      ngram_model_read(nullptr, lmPath.c_str(), NGRAM_AUTO, lmath.get()), ngram_model_free);
  if (!lm) throw speaku2::InputError("g2p_accuracy: " + lmPath + ": cannot read the language model");
  std::vector<std::pair<int, std::string>> ranked;
  std::unordered_set<std::string> seen;
  // Debian's libsphinxbase3 does not export the m-gram iterator: walk the word ids instead.
  const int unigrams = static_cast<int>(ngram_model_get_counts(lm.get())[0]);
  for (int wid = 0; wid < unigrams; ++wid) {
    const char* text = ngram_word(lm.get(), wid);
    if (!text) continue;
    const std::string word = speaku2::core::dictionaryKey(text);
    if (!isPlainWord(word) || !dict.contains(word) || !seen.insert(word).second) continue;
    const char* const words[] = {text};
    ranked.emplace_back(ngram_prob(lm.get(), words, 1), word);  // raw unigram log-probability
  }
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<std::string> out;
  for (std::size_t i = 0; i < ranked.size() && i < count; ++i) out.push_back(ranked[i].second);
  return out;
}

struct LabelledWord {
  std::string word;
  std::vector<std::string> phones;  ///< ARPAbet, no stress
};

/// Words with the phones labelled inside them, from every NAME.words.tsv + NAME.phones.tsv in
/// `dir` (the format of ../shared/data: seconds, ARPAbet without stress, `sil`, `spn`, `X+Y`).
/// A phone belongs to the word its midpoint falls in; words holding `spn` are left out.
std::vector<LabelledWord> labelledWords(const std::filesystem::path& dir) {
  constexpr std::string_view kWordsSuffix = ".words.tsv";
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.size() > kWordsSuffix.size() &&
        name.compare(name.size() - kWordsSuffix.size(), kWordsSuffix.size(), kWordsSuffix) == 0) {
      files.push_back(e.path());
    }
  }
  std::sort(files.begin(), files.end());
  std::vector<LabelledWord> out;
  for (const auto& wordsPath : files) {
    std::string stem = wordsPath.string();
    stem.resize(stem.size() - kWordsSuffix.size());
    const std::filesystem::path phonesPath = stem + ".phones.tsv";
    if (!std::filesystem::exists(phonesPath)) continue;
    const auto words = speaku2::core::readChart(wordsPath, 1.0).words;
    const auto phones = speaku2::core::readChart(phonesPath, 1.0).words;
    for (const auto& w : words) {
      LabelledWord lw{w.text, {}};
      bool noise = false;
      for (const auto& p : phones) {
        const double mid = 0.5 * (p.startSec + p.endSec);
        if (mid < w.startSec || mid >= w.endSec || p.text == "sil") continue;
        if (p.text == "spn") noise = true;
        std::size_t from = 0;
        while (from <= p.text.size()) {
          const std::size_t plus = std::min(p.text.find('+', from), p.text.size());
          lw.phones.push_back(p.text.substr(from, plus - from));
          from = plus + 1;
        }
      }
      if (!noise && !lw.phones.empty()) out.push_back(std::move(lw));
    }
  }
  return out;
}

/// Scores `system`'s pronunciation of each labelled word against the labels: its first
/// pronunciation, or with `anyVariant` the closest of it and its dictionary variants (what an
/// aligner that is offered the variants can pick from).
Score evaluateLabelled(const Phonemizer& system, const std::vector<LabelledWord>& words,
                       bool anyVariant) {
  Score score;
  for (const auto& lw : words) {
    const Phones ref(lw.phones.begin(), lw.phones.end());
    try {
      const auto p = system.pronounce(lw.word);
      Phones best = arpabet(p.slots);
      if (anyVariant) {
        for (const auto& v : p.variants) {
          Phones candidate = arpabet(v);
          if (editDistance(candidate, ref) < editDistance(best, ref)) best = std::move(candidate);
        }
      }
      score.add(best, {ref});
    } catch (const speaku2::Error&) {
      score.addFailure({ref});
    }
  }
  return score;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Word accuracy and phoneme error rate of the NRL rules and of dictionary+rules "
               "against CMUdict, overall and on the most frequent words (docs/g2p.md)."};
  std::string dictPath = SPEAKU2_DEFAULT_CMUDICT;
  std::string lmPath = "/usr/share/pocketsphinx/model/en-us/en-us.lm.bin";
  std::size_t top = 1000;
  std::string errorsPath;
  std::string labelsDir;
  app.add_option("--dict", dictPath, "reference dictionary, CMUdict format")->capture_default_str();
  app.add_option("--lm", lmPath, "language model whose unigram probabilities rank the words by "
                                 "frequency (ARPA or sphinx binary)")->capture_default_str();
  app.add_option("--top", top, "size of the most-frequent-words set")->capture_default_str();
  app.add_option("--errors", errorsPath,
                 "write the rules' wrong words in the most-frequent set to this file as "
                 "word<TAB>rules<TAB>CMUdict (ARPAbet); default: none");
  app.add_option("--labels", labelsDir,
                 "also score against the phones labelled inside each word of the NAME.words.tsv + "
                 "NAME.phones.tsv pairs in this folder (e.g. ../shared/data/dev); default: none");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    const auto dict = PronunciationDictionary::load(dictPath, PronunciationDictionary::Symbols::Arpabet);
    PhonemizerOptions rulesOptions;
    rulesOptions.mode = G2pMode::Rules;
    rulesOptions.dictionaryPath.clear();
    const Phonemizer rules(rulesOptions);
    PhonemizerOptions autoOptions;
    autoOptions.dictionaryPath = dictPath;
    const Phonemizer dictRules(autoOptions);

    const std::vector<std::string> all = dict.words();
    const std::vector<std::string> frequent = wordsByFrequency(lmPath, dict, top);
    const std::string topName = "top " + std::to_string(frequent.size());

    std::printf("| words | system | words | word accuracy | phoneme error rate | rule failures |\n");
    std::printf("|---|---|---:|---:|---:|---:|\n");
    for (const auto& [setName, words] :
         {std::pair<std::string, const std::vector<std::string>*>{"all CMUdict", &all},
          {topName, &frequent}}) {
      for (const auto& [systemName, system] :
           {std::pair<const char*, const Phonemizer*>{"rules", &rules}, {"dict+rules", &dictRules}}) {
        std::string errors;
        const bool keep = !errorsPath.empty() && system == &rules && words == &frequent;
        const Score s = evaluate(*system, dict, *words, keep ? &errors : nullptr);
        if (keep) speaku2::core::writeFileAtomically(errorsPath, errors);
        std::printf("| %s | %s | %zu | %.1f%% | %.1f%% | %zu |\n", setName.c_str(), systemName,
                    s.words, s.accuracy(), s.per(), s.failed);
      }
    }
    if (!labelsDir.empty()) {
      const auto labelled = labelledWords(labelsDir);
      const std::string setName = "labelled in " + std::filesystem::path(labelsDir).filename().string();
      struct Row {
        const char* name;
        const Phonemizer* system;
        bool anyVariant;
      };
      for (const Row& row : {Row{"rules", &rules, false}, Row{"dict+rules", &dictRules, false},
                             Row{"dict+rules, any variant", &dictRules, true}}) {
        const char* systemName = row.name;
        const Score s = evaluateLabelled(*row.system, labelled, row.anyVariant);
        std::printf("| %s | %s | %zu | %.1f%% | %.1f%% | %zu |\n", setName.c_str(), systemName,
                    s.words, s.accuracy(), s.per(), s.failed);
      }
    }
    std::printf("\nreference: %s (%zu words); frequency: unigram probabilities of %s\n",
                dictPath.c_str(), dict.size(), lmPath.c_str());
  } catch (const speaku2::Error& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
  return 0;
}
