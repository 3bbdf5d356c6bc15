#include "speaku2/core/phoneme.hpp"

#include <array>
#include <cctype>

namespace speaku2::core {
namespace {

struct PhonemeInfo {
  Phoneme phoneme;
  std::string_view nrl;
  std::string_view arpabet;
  bool vowel;
};

constexpr std::array<PhonemeInfo, kPhonemeCount> kTable = {{
    {Phoneme::IY, "IY", "IY", true}, {Phoneme::IH, "IH", "IH", true},
    {Phoneme::EY, "EY", "EY", true}, {Phoneme::EH, "EH", "EH", true},
    {Phoneme::AE, "AE", "AE", true}, {Phoneme::AA, "AA", "AA", true},
    {Phoneme::AO, "AO", "AO", true}, {Phoneme::OW, "OW", "OW", true},
    {Phoneme::UH, "UH", "UH", true}, {Phoneme::UW, "UW", "UW", true},
    {Phoneme::ER, "ER", "ER", true}, {Phoneme::AX, "AX", "AH", true},
    {Phoneme::AH, "AH", "AH", true}, {Phoneme::AY, "AY", "AY", true},
    {Phoneme::AW, "AW", "AW", true}, {Phoneme::OY, "OY", "OY", true},
    {Phoneme::YU, "YU", "UW", true}, {Phoneme::WW, "WW", "W", false},
    {Phoneme::AN, "AN", "AE", true}, {Phoneme::p, "p", "P", false},
    {Phoneme::b, "b", "B", false},   {Phoneme::t, "t", "T", false},
    {Phoneme::d, "d", "D", false},   {Phoneme::k, "k", "K", false},
    {Phoneme::g, "g", "G", false},   {Phoneme::f, "f", "F", false},
    {Phoneme::v, "v", "V", false},   {Phoneme::TH, "TH", "TH", false},
    {Phoneme::DH, "DH", "DH", false}, {Phoneme::s, "s", "S", false},
    {Phoneme::z, "z", "Z", false},   {Phoneme::SH, "SH", "SH", false},
    {Phoneme::ZH, "ZH", "ZH", false}, {Phoneme::HH, "h", "HH", false},
    {Phoneme::m, "m", "M", false},   {Phoneme::n, "n", "N", false},
    {Phoneme::NG, "NG", "NG", false}, {Phoneme::l, "l", "L", false},
    {Phoneme::w, "w", "W", false},   {Phoneme::y, "y", "Y", false},
    {Phoneme::r, "r", "R", false},   {Phoneme::CH, "CH", "CH", false},
    {Phoneme::j, "j", "JH", false},  {Phoneme::WH, "WH", "W", false},
}};

const PhonemeInfo& info(Phoneme ph) { return kTable[static_cast<std::size_t>(ph)]; }

}  // namespace

const std::vector<Phoneme>& allPhonemes() {
  static const std::vector<Phoneme> kAll = [] {
    std::vector<Phoneme> v;
    for (const auto& e : kTable) v.push_back(e.phoneme);
    return v;
  }();
  return kAll;
}

std::string_view symbol(Phoneme ph) { return info(ph).nrl; }

std::optional<Phoneme> phonemeFromSymbol(std::string_view sym) {
  if (sym == "HH") return Phoneme::HH;  // table 4.4 spelling; the rules write "h"
  for (const auto& e : kTable) {
    if (e.nrl == sym) return e.phoneme;
  }
  return std::nullopt;
}

std::string_view toArpabet(Phoneme ph) { return info(ph).arpabet; }

std::optional<Phoneme> phonemeFromArpabet(std::string_view phone) {
  char stress = 0;
  if (!phone.empty() && std::isdigit(static_cast<unsigned char>(phone.back()))) {
    stress = phone.back();
    phone.remove_suffix(1);
  }
  if (phone == "AH") return stress == '0' ? Phoneme::AX : Phoneme::AH;
  if (phone == "W") return Phoneme::w;
  if (phone == "UW") return Phoneme::UW;
  if (phone == "AE") return Phoneme::AE;
  for (const auto& e : kTable) {
    if (e.arpabet == phone && e.phoneme != Phoneme::WH && e.phoneme != Phoneme::WW &&
        e.phoneme != Phoneme::YU && e.phoneme != Phoneme::AN) {
      return e.phoneme;
    }
  }
  return std::nullopt;
}

bool isVowel(Phoneme ph) { return info(ph).vowel; }

}  // namespace speaku2::core
