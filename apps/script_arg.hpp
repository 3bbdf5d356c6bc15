#pragma once
// Shared handling of --script / --script-text for align and sync.

#include <string>
#include <utility>

#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/script.hpp"
#include "speaku2/pipeline/script_source.hpp"

namespace speaku2::apps {

struct ScriptArg {
  std::string script;      ///< --script: a file path, or the words themselves
  std::string scriptText;  ///< --script-text: always the words themselves
};

/// Text and a name for messages. --script names a file when such a file exists; a value that
/// looks like a path (pipeline::looksLikeScriptPath: a '/', an extension such as .txt, a
/// folder) but is no readable file is an InputError, so a typo in a path is never aligned as
/// words; anything else is the script itself.
inline std::pair<std::string, std::string> resolveScript(const ScriptArg& a) {
  if (!a.scriptText.empty()) return {a.scriptText, "--script-text"};
  if (a.script.empty()) {
    throw InvalidArgument("give the script with --script FILE or --script-text \"words\"");
  }
  const auto source = pipeline::resolveScriptValue(a.script, {}, "use --script-text for the words themselves");
  if (!source.error.empty()) throw InputError(source.error);
  if (source.isFile) return {core::readScriptFile(source.path), source.path.string()};
  return {a.script, "--script"};
}

}  // namespace speaku2::apps
