#pragma once
// The thesis' American English phoneme set (table 4.4 of the Speak U2 thesis, the NRL set of
// Elovitz et al. 1976) plus the three symbols that only its viseme schemas name (YU, WW, AN).
// Internally everything is in this set; every output other tools read uses CMU ARPAbet
// through toArpabet() (see docs/phonemes.md for the table).

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace speaku2::core {

enum class Phoneme {
  // Vowels (NRL table 4.4)
  IY,  ///< bEEt
  IH,  ///< bIt
  EY,  ///< gAte
  EH,  ///< gEt
  AE,  ///< fAt
  AA,  ///< fAther
  AO,  ///< lAWn
  OW,  ///< lOne
  UH,  ///< fUll
  UW,  ///< fOOl
  ER,  ///< mURdER
  AX,  ///< About (unstressed schwa; ARPAbet AH0)
  AH,  ///< bUt
  AY,  ///< hIde
  AW,  ///< hOW
  OY,  ///< tOY
  // Symbols named only by the thesis' viseme schemas (§4.1.1); neither the rules nor CMUdict
  // produce them, they are accepted so the schemas load exactly as printed.
  YU,  ///< cUte (as one unit; the rules write y UW)
  WW,  ///< Wool (a rounded w; thesis schema only)
  AN,  ///< cAN't (nasalised AE; thesis schema only)
  // Consonants (NRL table 4.4)
  p,   ///< Pack
  b,   ///< Back
  t,   ///< Time
  d,   ///< Dime
  k,   ///< Coat
  g,   ///< Goat
  f,   ///< Fault
  v,   ///< Vault
  TH,  ///< eTHer
  DH,  ///< eiTHer
  s,   ///< Sue
  z,   ///< Zoo
  SH,  ///< leaSH
  ZH,  ///< leiSure
  HH,  ///< How (the rules write it h; the table HH; one phoneme)
  m,   ///< suM
  n,   ///< suN
  NG,  ///< suNG
  l,   ///< Laugh
  w,   ///< Wear
  y,   ///< Young
  r,   ///< Rate
  CH,  ///< CHar
  j,   ///< Jar
  WH,  ///< WHere
};

inline constexpr int kPhonemeCount = 44;

/// All 44 phonemes in enum order.
const std::vector<Phoneme>& allPhonemes();

/// The NRL symbol as the thesis' rules and worked examples print it ("IY", "p", "h", "NG"):
/// HH is written "h" (HELLO -> h EH l OW, §4.3.1), as the rule table writes it.
std::string_view symbol(Phoneme ph);

/// Parses an NRL symbol, case-sensitive as in the thesis ("p" is a consonant, "AX" a vowel);
/// both "h" (rules) and "HH" (table 4.4) give HH. nullopt if unknown.
std::optional<Phoneme> phonemeFromSymbol(std::string_view sym);

/// CMU ARPAbet without stress digits. One-to-one for every phoneme the rules or CMUdict produce:
/// AX->AH, HH->HH, j->JH, WH->W, others upper-cased. The schema-only symbols map to their
/// nearest ARPAbet phone: YU->UW, WW->W, AN->AE.
std::string_view toArpabet(Phoneme ph);

/// Parses an ARPAbet phone with or without a stress digit ("AH0", "jh" not accepted: upper case).
/// AH with stress 0 becomes AX (the NRL schwa); AH without a digit or stressed stays AH.
/// nullopt if unknown.
std::optional<Phoneme> phonemeFromArpabet(std::string_view phone);

bool isVowel(Phoneme ph);

/// A word's pronunciation slot: a phoneme, or a hold (the thesis' apostrophe trick, §5.4: an
/// apostrophe that replaces letters inside a word keeps the previous viseme for one slot).
struct PhonemeSlot {
  Phoneme phoneme = Phoneme::AX;
  bool hold = false;  ///< true: no phoneme of its own, the previous viseme is held

  friend bool operator==(const PhonemeSlot&, const PhonemeSlot&) = default;
};

}  // namespace speaku2::core
