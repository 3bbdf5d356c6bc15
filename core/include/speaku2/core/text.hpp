#pragma once
// Small text helpers shared by the readers and report writers of every module (manifests,
// TextGrids, summaries, review reports), so each does not keep its own copy.

#include <string>
#include <string_view>
#include <vector>

namespace speaku2::core {

/// ASCII lower case ("Hello.WAV" -> "hello.wav"); bytes outside A-Z (UTF-8 included) unchanged.
std::string asciiLower(std::string_view s);

/// `s` without leading and trailing ASCII white space.
std::string trimmed(std::string_view s);

/// `value` with exactly `decimals` digits after the point ("%.*f"), for reports.
std::string fixedDecimals(double value, int decimals);

/// `s` with TAB, CR and LF replaced by spaces, so it fits in one TSV cell.
std::string tsvCell(std::string s);

/// The items with `sep` between them ({"a", "b"}, " | " -> "a | b"), for help texts.
std::string joined(const std::vector<std::string>& items, std::string_view sep);

}  // namespace speaku2::core
