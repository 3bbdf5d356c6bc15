#pragma once
// Shared handling of --script / --script-text for align and sync.

#include <filesystem>
#include <string>

#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"

namespace speaku2::apps {

struct ScriptArg {
  std::string script;      ///< --script: a file path, or the words themselves
  std::string scriptText;  ///< --script-text: always the words themselves
};

/// Text and a name for messages. --script names a file when such a file exists; a value ending
/// in .txt/.lab that does not exist is an error (a typo in a path should not be aligned as text);
/// otherwise the value itself is the script.
inline std::pair<std::string, std::string> resolveScript(const ScriptArg& a) {
  if (!a.scriptText.empty()) return {a.scriptText, "--script-text"};
  if (a.script.empty()) {
    throw InvalidArgument("give the script with --script FILE or --script-text \"words\"");
  }
  std::error_code ec;
  const std::filesystem::path p(a.script);
  if (std::filesystem::is_regular_file(p, ec)) return {core::readTextFile(p), p.string()};
  const std::string ext = p.extension().string();
  if (ext == ".txt" || ext == ".lab" || ext == ".text") {
    throw InputError("script file " + a.script + " not found; check the path (or pass the "
                     "words with --script-text)");
  }
  return {a.script, "--script"};
}

}  // namespace speaku2::apps
