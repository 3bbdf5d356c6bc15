#pragma once
// Number reading per language: a registry of readers by name (a language's language.tsv names
// its reader with `numbers`). The composition of number words is grammar, not a table (Italian
// writes 23 as one word with an accent, ventitré, and drops a vowel in ventuno), so each reader
// is code; English is numbers.hpp, unchanged.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace speaku2::core {

/// Names of the number readers, sorted: "en", "it".
std::vector<std::string> numberReaderNames();

/// The words of a token made of digits and number punctuation in `reader`'s language, or
/// nullopt if it is not one (numberTokenWords() for "en"). Throws InvalidArgument for an
/// unknown reader.
std::optional<std::vector<std::string>> readNumberToken(std::string_view reader, std::string_view token);

/// Every common reading of a number token in `reader`'s language, readNumberToken()'s first;
/// empty if it is no number. English has alternatives (numberTokenReadings()); Italian one.
/// Throws InvalidArgument for an unknown reader.
std::vector<std::vector<std::string>> readNumberReadings(std::string_view reader, std::string_view token);

/// A cardinal in `reader`'s language (cardinalWords() for "en"). Throws as readNumberToken().
std::vector<std::string> readCardinal(std::string_view reader, std::uint64_t n);

/// Italian cardinal as written in words: 23 -> "ventitré", 1990 -> "millenovecentonovanta",
/// 21 -> "ventuno", 2000000 -> "due milioni" (millions and above are separate words).
std::string italianCardinal(std::uint64_t n);

/// Italian ordinal, masculine or feminine: 1 -> primo/prima, 11 -> undicesimo, 23 ->
/// ventitreesimo.
std::string italianOrdinal(std::uint64_t n, bool feminine);

/// Italian reading of a number token, or nullopt:
///   "23" -> ventitré; "1990" -> millenovecentonovanta (years are cardinals); "1.000" ->
///   mille (a period groups thousands); "3,5" -> tre virgola cinque; "15:30" -> quindici e
///   trenta, "15:00" -> quindici; "1°", "1º", "2ª", "3o", "3a" -> primo, seconda, terzo, terza;
///   "007" -> zero zero sette; "anni '80" -> ottanta.
std::optional<std::vector<std::string>> italianNumberTokenWords(std::string_view token);

}  // namespace speaku2::core
