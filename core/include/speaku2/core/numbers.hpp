#pragma once
// Numbers written with digits, as an American English speaker reads them aloud.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace speaku2::core {

/// 0 -> {"zero"}, 21 -> {"twenty", "one"}, 1000 -> {"one", "thousand"}, 2001 -> {"two",
/// "thousand", "one"}; American style, no "and". Any uint64_t.
std::vector<std::string> cardinalWords(std::uint64_t n);

/// 1 -> {"first"}, 3 -> {"third"}, 22 -> {"twenty", "second"}, 100 -> {"one", "hundredth"}.
std::vector<std::string> ordinalWords(std::uint64_t n);

/// A year as read aloud: 1999 -> nineteen ninety nine, 1905 -> nineteen oh five,
/// 1900 -> nineteen hundred, 2001 -> two thousand one, 2024 -> twenty twenty four.
/// Precondition: 1000 <= year <= 9999.
std::vector<std::string> yearWords(unsigned year);

/// Expands a token made only of digits and number punctuation, or nullopt if it is not one:
///   "4" -> four; "1999" -> nineteen ninety nine (4-digit numbers 1100-1999 and 2010-2099 are
///   read as years; 2000-2009 as two thousand N); "1,000" -> one thousand (commas must group
///   by three); "3.5" -> three point five; "3rd", "21st", "4TH" -> third, twenty first, fourth;
///   "007" (leading zero) -> zero zero seven; more than 18 digits -> digit by digit; "1990s",
///   "'80s", "1900's", "10s" -> nineteen nineties, eighties, nineteen hundreds, tens; a time
///   "2:30", "12:05", "4:00" -> two thirty, twelve oh five, four o'clock.
std::optional<std::vector<std::string>> numberTokenWords(std::string_view token);

/// Every common reading of a number token, the numberTokenWords() one first (empty if it is no
/// number). The others, in this order, duplicates left out:
///   cardinals with a hundreds or thousands part: with "and" ("150" -> one hundred and fifty);
///   years: as a quantity, plain and with "and" ("2024" -> two thousand twenty four, two thousand
///   and twenty four; "1999" -> one thousand nine hundred ninety nine, ...), and 2001-2009 as
///   "twenty oh one" (after "two thousand and one");
///   ordinals: with "and" ("101st" -> one hundred and first);
///   a leading zero read "oh" ("007" -> oh oh seven);
///   times: on a 12-hour clock ("15:30" -> three thirty), the hour alone ("4:00" -> four),
///   "15:00" -> fifteen hundred, and quarter past / half past / quarter to ("3:45" -> quarter
///   to four).
std::vector<std::vector<std::string>> numberTokenReadings(std::string_view token);

/// `n` read with "and" before its last part below a hundred, as in British and much American
/// speech: 150 -> one hundred and fifty, 2024 -> two thousand and twenty four. Numbers with no
/// such part (below 100, or a multiple of 100) -> cardinalWords(n).
std::vector<std::string> cardinalWordsWithAnd(std::uint64_t n);

}  // namespace speaku2::core
