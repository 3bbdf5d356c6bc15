#pragma once
// Script words that spell a hesitation ("uh", "um"), from core/data/lang/<language>/hesitations.tsv.
// (Private to speaku2::align; owner: acoustic aligner work.)

#include <string_view>

namespace speaku2::align::detail {

/// True when `word` (as typed; case and anything but letters ignored) is a hesitation
/// spelling of `language`'s table. A language without a table has none. Throws Error naming
/// the embedded file and line for a malformed table (a build defect, not the user's input).
bool isHesitationSpelling(std::string_view language, std::string_view word);

}  // namespace speaku2::align::detail
