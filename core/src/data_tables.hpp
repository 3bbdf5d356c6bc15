#pragma once
// Private helpers for the script tokenizer's data tables (abbreviations, units, dates, Roman
// numerals: core/data/lang/<code>/): an embedded file read once per file and kept, and its
// lines walked as tab-separated fields with comments and blank lines skipped.

#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "text_lines.hpp"

namespace speaku2::core::detail {

/// The table `parse(text)` makes of the embedded file `file`, made on first use and kept for
/// the process; "" gives an empty Table (the language has none). Throws Error when the file is
/// not in the build.
template <class Table, class Parse>
const Table& embeddedTable(const std::string& file, Parse parse) {
  static std::mutex mutex;
  static std::map<std::string, Table> cache;
  std::lock_guard<std::mutex> lock(mutex);
  if (const auto it = cache.find(file); it != cache.end()) return it->second;
  Table table;
  if (!file.empty()) {
    const auto text = embeddedData(file);
    if (!text) throw Error("script: the embedded " + file + " is missing from the build");
    table = parse(*text);
  }
  return cache.emplace(file, std::move(table)).first->second;
}

/// Calls `row(fields, where)` for every line of `text` that is neither blank nor a # comment:
/// its tab-separated fields, and "script: FILE: line N: " for messages.
inline void forEachRow(std::string_view text, const std::string& file,
                       const std::function<void(const std::vector<std::string_view>&, const std::string&)>& row) {
  for (const auto& line : splitLines(text)) {
    if (line.text.empty() || line.text.front() == '#') continue;
    row(splitFields(line.text, '\t'), "script: " + file + ": line " + std::to_string(line.number) + ": ");
  }
}

}  // namespace speaku2::core::detail
