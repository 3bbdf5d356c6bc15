// Script values: a file or the words themselves; see script_source.hpp.
#include "speaku2/pipeline/script_source.hpp"

namespace speaku2::pipeline {
namespace fs = std::filesystem;
namespace {

bool isAsciiLetter(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }
bool isAsciiDigit(char c) { return c >= '0' && c <= '9'; }

/// "take1.txt", "x.TextGrid": a dot, then letters and digits to the end, at least one a letter
/// (so a sum like "3.50" at the end of typed words is not taken for an extension).
bool endsInExtension(std::string_view value) {
  const std::size_t dot = value.rfind('.');
  if (dot == std::string_view::npos || dot == 0 || dot + 1 == value.size()) return false;
  bool letter = false;
  for (const char c : value.substr(dot + 1)) {
    if (!isAsciiLetter(c) && !isAsciiDigit(c)) return false;
    letter = letter || isAsciiLetter(c);
  }
  return letter;
}

fs::path under(const fs::path& base, std::string_view value) {
  return base.empty() ? fs::path(value) : base / fs::path(value);
}

}  // namespace

bool looksLikeScriptPath(std::string_view value, const fs::path& base) {
  if (value.find('/') != std::string_view::npos || value.find('\\') != std::string_view::npos) {
    return true;
  }
  if (endsInExtension(value)) return true;
  std::error_code ec;
  return !value.empty() && fs::is_directory(under(base, value), ec);
}

ScriptSource resolveScriptValue(std::string_view value, const fs::path& base,
                                std::string_view inlineHint) {
  ScriptSource out;
  const fs::path p = under(base, value);
  std::error_code ec;
  if (fs::is_regular_file(p, ec)) {
    out.isFile = true;
    out.path = p;
    return out;
  }
  if (!looksLikeScriptPath(value, base)) return out;  // the words themselves
  const std::string hint = " (" + std::string(inlineHint) + ")";
  if (fs::is_directory(p, ec)) {
    out.error = "script " + p.string() +
                " is a folder, not a text file; give the script's .txt file inside it" + hint;
  } else if (fs::exists(p, ec)) {
    out.error = "script " + p.string() + " is not a regular file; save the script as a .txt file" + hint;
  } else {
    out.error = "script file " + p.string() + " not found; check the path" + hint;
  }
  return out;
}

}  // namespace speaku2::pipeline
