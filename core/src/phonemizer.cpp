#include "speaku2/core/phonemizer.hpp"

#include <algorithm>
#include <filesystem>
#include <unordered_map>

#include "speaku2/core/dictionary.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/language.hpp"
#include "speaku2/core/nrl_rules.hpp"
#include "speaku2/core/stress.hpp"
#include "text_lines.hpp"

namespace speaku2::core {

std::string_view toString(PronunciationSource source) {
  switch (source) {
    case PronunciationSource::Lexicon: return "lexicon";
    case PronunciationSource::Dictionary: return "dict";
    case PronunciationSource::Rules: return "rules";
  }
  return "rules";
}

std::string_view toString(G2pMode mode) {
  switch (mode) {
    case G2pMode::Rules: return "rules";
    case G2pMode::Dict: return "dict";
    case G2pMode::Auto: return "auto";
  }
  return "auto";
}

G2pMode g2pModeFromString(std::string_view name) {
  if (name == "rules") return G2pMode::Rules;
  if (name == "dict") return G2pMode::Dict;
  if (name == "auto") return G2pMode::Auto;
  throw InvalidArgument("g2p: unknown mode \"" + std::string(name) +
                        "\" (expected rules, dict or auto)");
}

std::string formatSlots(const std::vector<PhonemeSlot>& slots, SymbolSet symbols, std::optional<std::size_t> stressed) {
  std::string out;
  for (std::size_t i = 0; i < slots.size(); ++i) {
    const auto& slot = slots[i];
    if (!out.empty()) out.push_back(' ');
    if (slot.hold) {
      out.push_back('\'');
    } else {
      out += symbols == SymbolSet::Arpabet ? toArpabet(slot.phoneme) : symbol(slot.phoneme);
      if (stressed == i) out.push_back('1');
    }
  }
  return out;
}

namespace {

/// The english.c punctuation rule that makes an apostrophe silent: MATCH "'" with no output.
/// Apostrophes it consumes replace letters (the thesis' trick); those inside ON'T or 'S rules
/// are pronounced as part of a contraction.
bool isSilentApostrophe(const NrlStep& step) {
  return step.rule->match == "'" && step.rule->output.empty() && !step.rule->pause;
}

/// Possessive ending after a known stem: s after a voiceless non-sibilant, IH z after a
/// sibilant, z otherwise (English morphophonology; the NRL punct rules only tell s from z).
std::vector<PhonemeSlot> possessiveSuffix(const std::vector<PhonemeSlot>& stem) {
  Phoneme last = Phoneme::AX;
  for (auto it = stem.rbegin(); it != stem.rend(); ++it) {
    if (!it->hold) {
      last = it->phoneme;
      break;
    }
  }
  switch (last) {
    case Phoneme::s: case Phoneme::z: case Phoneme::SH: case Phoneme::ZH: case Phoneme::CH:
    case Phoneme::j:
      return {PhonemeSlot{Phoneme::IH, false}, PhonemeSlot{Phoneme::z, false}};
    case Phoneme::p: case Phoneme::t: case Phoneme::k: case Phoneme::f: case Phoneme::TH:
      return {PhonemeSlot{Phoneme::s, false}};
    default:
      return {PhonemeSlot{Phoneme::z, false}};
  }
}

/// An entry of a language's exception lexicon: its phonemes and, when a symbol of it carries
/// the stress mark 1 ("m i1 o"), the index of that vowel.
struct LexiconEntry {
  std::vector<PhonemeSlot> slots;
  std::optional<std::size_t> stress;
};

/// A language's exception lexicon (lang/<code>/lexicon.tsv): WORD<TAB>SYMBOLS of its inventory.
std::unordered_map<std::string, LexiconEntry> parseLanguageLexicon(const Language& lang) {
  std::unordered_map<std::string, LexiconEntry> out;
  if (lang.lexicon.empty()) return out;
  for (const auto& line : detail::splitLines(*embeddedData(lang.lexicon))) {
    if (line.text.empty() || line.text.front() == '#') continue;
    const auto fields = detail::splitFields(line.text, '\t');
    const std::string where = "g2p: " + lang.lexicon + ": line " + std::to_string(line.number) + ": ";
    if (fields.size() < 2) throw Error(where + "expected WORD<TAB>PHONES");
    LexiconEntry entry;
    std::size_t p = 0;
    const std::string_view list = fields[1];
    while (p < list.size()) {
      while (p < list.size() && list[p] == ' ') ++p;
      std::size_t e = p;
      while (e < list.size() && list[e] != ' ') ++e;
      if (e > p) {
        auto sym = list.substr(p, e - p);
        auto it = lang.inventory.find(sym);
        if (it == lang.inventory.end() && sym.size() > 1 && sym.back() == '1') {
          sym.remove_suffix(1);
          it = lang.inventory.find(sym);
          if (it != lang.inventory.end()) {
            if (it->second.size() != 1 || !isVowel(it->second.front()) || entry.stress) {
              throw Error(where + "the stress mark 1 goes after one vowel ('" + std::string(list.substr(p, e - p)) + "')");
            }
            entry.stress = entry.slots.size();
          }
        }
        if (it == lang.inventory.end()) throw Error(where + "unknown phone '" + std::string(sym) + "'");
        for (const Phoneme ph : it->second) entry.slots.push_back(PhonemeSlot{ph, false});
      }
      p = e;
    }
    out[dictionaryKey(fields[0])] = std::move(entry);
  }
  return out;
}

/// Removes the UTF-8 letters of `key` at or above U+0080 (after folding, those no rule of an
/// ASCII table can read) and returns them space-separated.
std::string takeUncoveredLetters(std::string& key) {
  std::string kept, skipped;
  for (std::size_t i = 0; i < key.size();) {
    const auto b = static_cast<unsigned char>(key[i]);
    const std::size_t len = b >= 0xF0 ? 4 : b >= 0xE0 ? 3 : b >= 0xC0 ? 2 : 1;
    if (b < 0x80) {
      kept.push_back(key[i]);
    } else {
      if (!skipped.empty()) skipped.push_back(' ');
      skipped.append(key, i, len);
    }
    i += len;
  }
  key = std::move(kept);
  return skipped;
}

}  // namespace

struct Phonemizer::Impl {
  PhonemizerOptions options;
  const Language* lang = nullptr;
  std::unordered_map<std::string, LexiconEntry> languageLexicon;
  std::optional<StressTable> stressTable;
  NrlRules ownRules;
  const NrlRules* rules = nullptr;
  PronunciationDictionary dictionary;
  PronunciationDictionary lexicon;
  std::string dictionaryName;

  /// Lexicon, then (unless in Rules mode) dictionary; empty if in neither.
  std::vector<std::vector<PhonemeSlot>> lookup(std::string_view key,
                                               PronunciationSource& source) const {
    std::optional<std::size_t> ignored;
    return lookup(key, source, ignored);
  }

  /// lookup(), and the stress mark of an exception-lexicon entry that has one.
  std::vector<std::vector<PhonemeSlot>> lookup(std::string_view key, PronunciationSource& source,
                                               std::optional<std::size_t>& stressMark) const {
    if (auto e = lexicon.find(key); !e.empty()) {
      source = PronunciationSource::Lexicon;
      stressMark = lexicon.stressOf(key);
      return e;
    }
    if (const auto it = languageLexicon.find(std::string(key)); it != languageLexicon.end()) {
      source = PronunciationSource::Dictionary;
      stressMark = it->second.stress;
      return {it->second.slots};
    }
    if (options.mode != G2pMode::Rules) {
      if (auto e = dictionary.find(key); !e.empty()) {
        source = PronunciationSource::Dictionary;
        return e;
      }
    }
    return {};
  }

  /// The NRL rules with the apostrophe trick (thesis §5.4): a letter-replacing apostrophe
  /// becomes a hold slot where it stood, and the letters around it are translated as if it
  /// were not there ("ev'ry" -> EV|RY -> EH v ' r IY), so it does not break the contexts; but
  /// no rule may take letters from both sides of it, so that "fa'ily" is not the "ai" of
  /// "faily" and the hold stays where it was typed.
  std::vector<PhonemeSlot> byRules(const std::string& key) const {
    const auto steps = rules->apply(key);
    std::vector<std::size_t> holdsAt;  // positions in the stripped word
    std::string stripped;
    std::size_t next = 0;
    for (const auto& step : steps) {
      stripped.append(key, next, step.begin - next);
      // A final 's ("Zorblax's") or a final apostrophe after s ("dogs'") marks a possessive,
      // not a dropped letter: no hold, and the NRL punct rules pronounce it.
      const bool possessive =
          (step.end + 1 == key.size() && key[step.end] == 's') ||
          (step.end == key.size() && step.begin > 0 && key[step.begin - 1] == 's');
      if (isSilentApostrophe(step) && !possessive) {
        holdsAt.push_back(stripped.size());
      } else {
        stripped.append(key, step.begin, step.end - step.begin);
      }
      next = step.end;
    }
    stripped.append(key, next, std::string::npos);
    if (holdsAt.empty() && stripped == key) {
      std::vector<PhonemeSlot> out;
      for (const auto& step : steps) {
        for (const Phoneme ph : step.rule->output) out.push_back(PhonemeSlot{ph, false});
      }
      return out;
    }
    if (stripped.empty()) return {};  // only apostrophes: nothing to pronounce
    std::vector<PhonemeSlot> out;
    std::size_t h = 0;
    {
      for (const auto& step : rules->apply(stripped, holdsAt)) {
        while (h < holdsAt.size() && holdsAt[h] <= step.begin) {
          out.push_back(PhonemeSlot{Phoneme::AX, true});
          ++h;
        }
        for (const Phoneme ph : step.rule->output) out.push_back(PhonemeSlot{ph, false});
      }
    }
    for (; h < holdsAt.size(); ++h) out.push_back(PhonemeSlot{Phoneme::AX, true});
    return out;
  }
};

Phonemizer::Phonemizer(PhonemizerOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
  impl_->lang = &language(impl_->options.language);
  const Language& lang = *impl_->lang;
  if (impl_->options.rulesPath) {
    const auto& rulesPath = *impl_->options.rulesPath;
    if (rulesPath.filename() == "nrl_rules.tsv" && !std::filesystem::exists(rulesPath)) {
      throw InputError("g2p: --rules " + rulesPath.string() +
                       ": no such file; the English rule table core/data/nrl_rules.tsv is now "
                       "core/data/lang/en/letter_rules.tsv (and built in: leave out --rules to use it)");
    }
    impl_->ownRules = lang.inventory.empty()
                          ? NrlRules::fromFile(*impl_->options.rulesPath)
                          : NrlRules::parse(readTextFile(*impl_->options.rulesPath),
                                            impl_->options.rulesPath->string(), lang.inventory);
    impl_->rules = &impl_->ownRules;
  } else if (lang.letterRules == "lang/en/letter_rules.tsv") {
    impl_->rules = &NrlRules::builtin();
  } else {
    const auto text = embeddedData(lang.letterRules);
    impl_->ownRules = lang.inventory.empty() ? NrlRules::parse(*text, lang.letterRules + " (embedded)")
                                             : NrlRules::parse(*text, lang.letterRules + " (embedded)", lang.inventory);
    impl_->rules = &impl_->ownRules;
  }
  impl_->languageLexicon = parseLanguageLexicon(lang);
  if (!lang.stress.empty()) impl_->stressTable = StressTable::parse(*embeddedData(lang.stress), lang.stress);
  const auto& dictPath = impl_->options.dictionaryPath;
  if (!dictPath.empty() && impl_->options.mode != G2pMode::Rules && lang.cmudict) {
    // The bundled CMUdict is indexed, not parsed (tests/core validates its every line); any
    // other dictionary is parsed whole, so its malformed lines are reported at once.
    impl_->dictionary =
        dictPath == SPEAKU2_DEFAULT_CMUDICT
            ? PronunciationDictionary::loadIndexed(dictPath)
            : PronunciationDictionary::load(dictPath, PronunciationDictionary::Symbols::Arpabet);
    impl_->dictionaryName = dictPath.string();
  }
  if (impl_->options.lexiconPath) {
    // A language that marks stress reads a user lexicon's marks, and its own symbols
    // (lexicon.tsv's format); English reads ARPAbet and NRL symbols, its digits as CMUdict's.
    PronunciationDictionary::LanguageSymbols symbols;
    symbols.inventory = &lang.inventory;
    symbols.inventoryName = lang.phonemes;
    symbols.stress = impl_->stressTable.has_value();
    impl_->lexicon = PronunciationDictionary::load(*impl_->options.lexiconPath,
                                                   PronunciationDictionary::Symbols::Lexicon, &symbols);
  }
}

Phonemizer::~Phonemizer() = default;
Phonemizer::Phonemizer(Phonemizer&&) noexcept = default;
Phonemizer& Phonemizer::operator=(Phonemizer&&) noexcept = default;

const std::string& Phonemizer::languageCode() const { return impl_->lang->code; }
std::size_t Phonemizer::dictionarySize() const { return impl_->dictionary.size(); }
std::size_t Phonemizer::lexiconSize() const { return impl_->lexicon.size(); }
const std::vector<std::string>& Phonemizer::lexiconNotes() const { return impl_->lexicon.notes(); }

namespace {
/// The longest word pronounce() takes, in bytes of UTF-8.
constexpr std::size_t kMaxWordBytes = 100;
}  // namespace

Pronunciation Phonemizer::pronounce(std::string_view word) const {
  Pronunciation result = pronounceUnstressed(word);
  if (!impl_->stressTable || result.stress) return result;
  // An elided word (l'amico) is stressed where the word after the apostrophe is (amico, which
  // the exception lexicon may list): the same vowel counted from the end.
  const std::string key = dictionaryKey(word);
  if (const auto apostrophe = key.rfind('\''); !impl_->lang->apostropheHolds && apostrophe != std::string::npos &&
                                               key.find_first_not_of('\'', apostrophe) != std::string::npos) {
    Pronunciation tail;
    try {
      tail = pronounce(std::string_view(key).substr(apostrophe + 1));
    } catch (const InputError&) {  // nothing after it to say: the whole word's ending decides
    }
    const auto vowelsOf = [](const std::vector<PhonemeSlot>& slots) {
      std::vector<std::size_t> v;
      for (std::size_t i = 0; i < slots.size(); ++i) {
        if (!slots[i].hold && isVowel(slots[i].phoneme)) v.push_back(i);
      }
      return v;
    };
    const auto mine = vowelsOf(result.slots);
    const auto theirs = vowelsOf(tail.slots);
    if (tail.stress && !theirs.empty()) {
      const auto k = static_cast<std::size_t>(theirs.end() - std::find(theirs.begin(), theirs.end(), *tail.stress));
      if (k >= 1 && k <= mine.size()) {
        result.stress = mine[mine.size() - k];
        return result;
      }
    }
  }
  result.stress = impl_->stressTable->stressedSlot(word, result.slots);
  return result;
}

Pronunciation Phonemizer::pronounceUnstressed(std::string_view word) const {
  std::string key = dictionaryKey(word);
  if (key.empty()) throw InputError("g2p: empty word: nothing to pronounce");
  // The longest words of the dictionaries have about 30 letters, German compounds about 80; a
  // "word" of thousands is text without spaces (it took the keyframer minutes to spread).
  if (key.size() > kMaxWordBytes) {
    std::size_t cut = std::min<std::size_t>(20, word.size());
    while (cut > 0 && cut < word.size() && (static_cast<unsigned char>(word[cut]) & 0xC0) == 0x80) --cut;  // whole UTF-8 letters
    throw InputError("g2p: a word of " + std::to_string(key.size()) + " characters (\"" + std::string(word.substr(0, cut)) +
                     "...\") is longer than any word (at most " + std::to_string(kMaxWordBytes) +
                     "); put spaces between the words");
  }
  Pronunciation result;
  auto fromEntries = [&](const std::vector<std::vector<PhonemeSlot>>& entries) {
    result.slots = entries.front();
    result.variants.assign(entries.begin() + 1, entries.end());
  };
  if (const auto e = impl_->lookup(key, result.source, result.stress); !e.empty()) {
    fromEntries(e);
    return result;
  }
  // A language that elides with the apostrophe (Italian l'amico, c'è) says the letters around
  // it as one word: no hold.
  if (!impl_->lang->apostropheHolds && key.find('\'') != std::string::npos) {
    key.erase(std::remove(key.begin(), key.end(), '\''), key.end());
    if (key.empty()) throw InputError("g2p: \"" + std::string(word) + "\" has no letters to pronounce");
    if (const auto e = impl_->lookup(key, result.source, result.stress); !e.empty()) {
      fromEntries(e);
      return result;
    }
  }
  // Accented letters as plain ones ("café" -> cafe): after the lexicon had its chance at the
  // word as typed, the dictionary, the possessive and the letter rules read the folded word.
  if (std::string folded = impl_->lang->foldLatinLetters ? foldLatinLetters(key) : key; folded != key) {
    key = std::move(folded);
    if (const auto e = impl_->lookup(key, result.source, result.stress); !e.empty()) {
      fromEntries(e);
      return result;
    }
  }
  // An unknown possessive of a known word: the word, then its ending ("Zorblax's" aside).
  const bool singularPossessive = key.size() > 2 && key.compare(key.size() - 2, 2, "'s") == 0;
  const bool pluralPossessive = key.size() > 2 && key.compare(key.size() - 2, 2, "s'") == 0;
  if (singularPossessive || pluralPossessive) {
    const std::string stem = key.substr(0, key.size() - (singularPossessive ? 2 : 1));
    if (const auto e = impl_->lookup(stem, result.source); !e.empty()) {
      fromEntries(e);
      if (singularPossessive) {
        const auto suffix = possessiveSuffix(result.slots);
        result.slots.insert(result.slots.end(), suffix.begin(), suffix.end());
        for (auto& v : result.variants) {
          const auto vs = possessiveSuffix(v);
          v.insert(v.end(), vs.begin(), vs.end());
        }
      }
      return result;
    }
  }
  // Single quotes around a word ("'Hello,' she said", curly ones normalised to '): a known
  // word without its final, then its first apostrophe ("'n'" -> 'n, "'there'" -> there) is
  // that word, not a hold for dropped letters.
  for (std::string quoted = key; quoted.size() > 1;) {
    if (quoted.back() == '\'') {
      quoted.pop_back();
    } else if (quoted.front() == '\'') {
      quoted.erase(0, 1);
    } else {
      break;
    }
    if (const auto e = impl_->lookup(quoted, result.source); !e.empty()) {
      fromEntries(e);
      return result;
    }
  }
  if (impl_->options.mode == G2pMode::Dict) {
    throw InputError("g2p: word \"" + std::string(word) + "\" is not in the " +
                     (impl_->dictionaryName.empty() ? std::string("lexicon (no dictionary loaded)")
                                                    : "dictionary " + impl_->dictionaryName +
                                                          (impl_->lexicon.empty() ? "" : " or the lexicon")) +
                     "; " + impl_->options.unknownWordAdvice);
  }
  result.source = PronunciationSource::Rules;
  // Letters outside every rule (Greek, Cyrillic, CJK in a Latin-script language) are left out
  // and named; a word of only such letters is one neutral vowel, so the mouth still moves.
  result.skippedLetters = takeUncoveredLetters(key);
  if (!result.skippedLetters.empty() && key.find_first_not_of("'-") == std::string::npos) {
    result.slots = {PhonemeSlot{Phoneme::AX, false}};
    return result;
  }
  result.slots = impl_->byRules(key);
  if (result.slots.empty()) {
    throw InputError("g2p: \"" + std::string(word) + "\" has no letters to pronounce");
  }
  return result;
}

}  // namespace speaku2::core
