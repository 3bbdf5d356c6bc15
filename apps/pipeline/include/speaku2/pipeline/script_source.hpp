#pragma once
// Where a script comes from: `--script VALUE` and a manifest's script column are either a file
// or the words themselves. One rule for both, so a typo in a path is never aligned as words.

#include <filesystem>
#include <string>
#include <string_view>

namespace speaku2::pipeline {

/// Whether a script value that is not an existing file was meant as one: it contains a path
/// separator ('/' or '\'), or ends in a dot-extension of ASCII letters and digits with at least
/// one letter (".txt", ".TXT", ".lab", ".txtx"; "costs 3.50" stays words), or names an existing
/// folder. `base` is the folder relative paths are resolved against (a manifest's folder).
bool looksLikeScriptPath(std::string_view value, const std::filesystem::path& base = {});

/// What resolveScriptValue found.
struct ScriptSource {
  bool isFile = false;            ///< `path` is an existing regular file
  std::filesystem::path path;     ///< base / value when isFile
  std::string error;              ///< non-empty: a path that cannot be the script (see below)
};

/// `value` as a script file (an existing regular file base / value), as the words themselves
/// (it does not look like a path), or an error: "script file X not found" or "script X is a
/// folder, not a text file" or "script X is not a regular file", each followed by
/// `inlineHint` (what to do to give the words themselves, e.g. "use --script-text for the
/// words themselves"). Does not read the file.
ScriptSource resolveScriptValue(std::string_view value, const std::filesystem::path& base,
                                std::string_view inlineHint);

}  // namespace speaku2::pipeline
