#pragma once
// Private helpers for the line-based data and chart readers (schemas, maps, timing charts):
// line splitting with 1-based numbers, field splitting, trimming, number parsing, UTF-8 checks.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "speaku2/core/text.hpp"

namespace speaku2::core::detail {

// TextLine and splitLines are public (speaku2/core/text.hpp): the other modules' readers use them.
using core::splitLines;
using core::TextLine;

/// Splits on every `sep` (empty fields kept).
std::vector<std::string_view> splitFields(std::string_view line, char sep);

std::string_view trim(std::string_view s);

/// A finite decimal number covering the whole of `s` ("12", "0.5", "-3", "1e2"), else nullopt.
std::optional<double> parseNumber(std::string_view s);

/// Offset of the first byte that breaks UTF-8 (overlong forms and surrogates included), or
/// nullopt when `text` is valid.
std::optional<std::size_t> firstInvalidUtf8(std::string_view text);

/// 1-based line number of byte `offset` in `text`.
std::size_t lineOfOffset(std::string_view text, std::size_t offset);

/// Shortest decimal text that reads back as exactly `value`, with at least `minDecimals`
/// digits after the point ("0.5" -> "0.500" for 3).
std::string formatDecimal(double value, int minDecimals);

/// Seconds rounded to the microsecond, printed with at least 3 and at most 6 decimals
/// (trailing zeros beyond the third trimmed): 0.0075000000000001 -> "0.0075", 1 -> "1.000",
/// 0.3333333 -> "0.333333". Text written this way reads back (parseNumber) as a double that
/// prints to the same text again, so write -> read -> write is byte-identical.
std::string formatSeconds(double seconds);

/// `seconds` rounded to the nearest microsecond (the precision formatSeconds() writes).
double roundToMicrosecond(double seconds);

}  // namespace speaku2::core::detail
