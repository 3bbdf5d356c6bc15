// speaku2 phonemes: text to phonemes, one line per spoken word.
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/phonemizer.hpp"
#include "sync_options.hpp"
#include "speaku2/core/script.hpp"

namespace speaku2::apps {
namespace {

struct PhonemesArgs {
  std::string mode = "auto";
  bool arpabet = false;
  std::string dictPath = SPEAKU2_DEFAULT_CMUDICT;
  std::string lexiconPath;
  std::string language = "en";
  std::string rulesPath;
  std::vector<std::string> words;
};

void runPhonemes(const PhonemesArgs& args) {
  core::PhonemizerOptions options;
  options.mode = core::g2pModeFromString(args.mode);
  options.dictionaryPath = args.dictPath;
  if (!args.lexiconPath.empty()) options.lexiconPath = args.lexiconPath;
  options.language = args.language;
  if (!args.rulesPath.empty()) options.rulesPath = args.rulesPath;
  std::string text;
  for (const auto& w : args.words) {
    if (!text.empty()) text.push_back(' ');
    text += w;
  }
  // --language auto: the words given decide (docs/languages.md); the note says which won.
  if (const auto chosen = apps::resolveAutoLanguage(options, text); !chosen.empty()) {
    std::cerr << "speaku2: note: " << chosen << "\n";
  }
  std::vector<std::string> directions;
  const auto words = core::tokenizeScript(text, "command line", &directions, options.language);
  if (words.empty()) {
    throw speaku2::InputError("phonemes: no words to pronounce in \"" + text + "\"" +
                              (directions.empty() ? "" : " ([brackets] are stage directions, not spoken)"));
  }
  const core::Phonemizer phonemizer(options);
  for (const auto& note : phonemizer.lexiconNotes()) std::cerr << "speaku2: note: " << note << "\n";
  // Everything is computed before anything is printed: an error leaves no partial output.
  std::string out;
  for (const auto& w : words) {
    const auto p = phonemizer.pronounce(w.text);
    out += w.text + "\t" +
           core::formatSlots(p.slots, args.arpabet ? core::SymbolSet::Arpabet : core::SymbolSet::Nrl, p.stress) +
           "\t" + std::string(core::toString(p.source)) + "\n";
  }
  std::cout << out << std::flush;
  // Tokens with more than one common reading: sync and align hear which one was said
  // (docs/g2p.md, Spoken readings); the lines above are the first reading.
  for (const auto& w : words) {
    if (w.otherReadings.empty()) continue;
    std::string others;
    for (std::size_t r = 0; r < w.otherReadings.size(); ++r) {
      std::string reading;
      for (const auto& t : w.otherReadings[r]) reading += (reading.empty() ? "" : " ") + t;
      others += (r == 0 ? "" : r + 1 == w.otherReadings.size() ? " or " : ", ") + ("\"" + reading + "\"");
    }
    std::cerr << "speaku2: note: \"" << w.typed << "\" may also be said " << others
              << "; the acoustic aligner (sync, align) uses the one it hears\n";
  }
  for (const auto& d : directions) std::cerr << "speaku2: note: " << d << " left out: a stage direction, not spoken\n";
}

}  // namespace

SPEAKU2_COMMAND(20, [](CLI::App& app) {
  auto args = std::make_shared<PhonemesArgs>();
  auto* sub = app.add_subcommand(
      "phonemes",
      "Print the phonemes of typed words, one line per spoken word: "
      "WORD<TAB>PHONEMES<TAB>SOURCE. Numbers, ordinals and abbreviations are expanded first "
      "(\"1999\" -> nineteen ninety nine). SOURCE is lexicon, dict or rules. A hold (the "
      "thesis' apostrophe trick: \"ev'ry\") is printed as ' and keeps the previous mouth shape "
      "for one slot.");
  sub->add_option("--g2p", args->mode,
                  "Where pronunciations come from: rules = NRL letter-to-sound rules only (the "
                  "2002 plug-in); dict = lexicon and dictionary only, an unknown word is an "
                  "error; auto = lexicon, then dictionary, then rules")
      ->check(CLI::IsMember({"rules", "dict", "auto"}))
      ->capture_default_str();
  sub->add_flag("--arpabet", args->arpabet,
                "Print CMU ARPAbet symbols (AH, HH, JH, no stress digits) instead of the thesis' "
                "NRL symbols (AX, h, j); default: NRL");
  sub->add_option("--dict", args->dictPath,
                  "Pronunciation dictionary in CMUdict format (word PH PH..., variants "
                  "word(2))")
      ->capture_default_str();
  sub->add_option("--language", args->language, speaku2::apps::languageHelp(true))->capture_default_str();
  sub->add_option("--lexicon", args->lexiconPath,
                  "User lexicon overriding the dictionary and the rules: one 'word PH PH...' per "
                  "line, ARPAbet or NRL symbols, ' for a hold, # comments; default: none");
  sub->add_option("--rules", args->rulesPath,
                  "NRL rule table replacing the built-in one (format of core/data/lang/en/letter_rules.tsv); "
                  "default: built-in");
  sub->add_option("words", args->words, "Words or a whole sentence (quote it)")->required();
  sub->callback([args] { runPhonemes(*args); });
});

}  // namespace speaku2::apps
