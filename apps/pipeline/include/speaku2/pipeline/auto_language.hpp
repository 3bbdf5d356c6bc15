#pragma once
// --language auto: the language a script's words fit best (core::chooseLanguage), for every
// command that takes a script (sync, align, phonemes, batch and its manifest, eval, calibrate,
// keys, edit).

#include <string>
#include <string_view>

#include "speaku2/core/phonemizer.hpp"

namespace speaku2::pipeline {

/// When `g2p.language` is "auto" (any case): it becomes the language the words of
/// `scriptText` fit best, judged by the English dictionary at `g2p.dictionaryPath`, and the note
/// naming it and why is returned ("--language auto chose Italian: of the script's 10 words,
/// 5 English, 10 Italian (docs/languages.md)"). Any other value is left alone and "" returned.
/// Throws InvalidArgument when the English dictionary cannot be read.
std::string resolveAutoLanguage(core::PhonemizerOptions& g2p, std::string_view scriptText);

}  // namespace speaku2::pipeline
