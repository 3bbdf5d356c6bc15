// Hesitation spellings (see hesitations.hpp).
#include "hesitations.hpp"

#include <cctype>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <string>

#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/language.hpp"
#include "speaku2/core/text.hpp"

namespace speaku2::align::detail {
namespace {

/// Lower-case letters only: "Um," -> "um".
std::string letters(std::string_view s) {
  std::string r;
  for (char c : core::asciiLower(s)) {
    if (std::isalpha(static_cast<unsigned char>(c))) r += c;
  }
  return r;
}

std::set<std::string, std::less<>> load(std::string_view language) {
  const std::string file = core::language(language).hesitations;
  std::set<std::string, std::less<>> table;
  if (file.empty()) return table;
  const auto content = core::embeddedData(file);
  if (!content) return table;
  std::istringstream in{std::string(*content)};
  std::string line;
  int lineNo = 0;
  while (std::getline(in, line)) {
    ++lineNo;
    if (line.empty() || line[0] == '#') continue;
    if (letters(line) != line) {
      throw Error("align: core/data/" + file + ": line " + std::to_string(lineNo) +
                  ": expected one lower-case spelling (letters only), got '" + line + "'");
    }
    table.insert(line);
  }
  return table;
}

}  // namespace

bool isHesitationSpelling(std::string_view language, std::string_view word) {
  static std::mutex mutex;
  static std::map<std::string, std::set<std::string, std::less<>>, std::less<>> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(language);
  if (it == cache.end()) it = cache.emplace(std::string(language), load(language)).first;
  const std::string w = letters(word);
  return !w.empty() && it->second.count(w) > 0;
}

}  // namespace speaku2::align::detail
