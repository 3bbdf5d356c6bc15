#pragma once
// A script for a recording that has none: its speech recognised (align::SpeechRecogniser,
// PocketSphinx with the en-us language model), for `sync AUDIO -o OUT` without --script and
// `eval --no-script`. The transcript is then force-aligned like a typed script.

#include <filesystem>
#include <string>
#include <string_view>

namespace speaku2::pipeline {

/// The words recognised in `audio`, joined by spaces, with the PocketSphinx model its
/// language's language.tsv names (`recogniser`: en-us for English). Each recogniser (en-us's
/// 27 MB language model) is loaded once per process and shared. Throws InputError naming the
/// file when the audio cannot be read, when the language has no recogniser or its model is not
/// installed, or when no word is recognised (saying to give the script with --script).
std::string recogniseScript(const std::filesystem::path& audio, std::string_view languageCode = "en");

/// Where sync writes the recognised transcript: OUTDIR/NAME.transcript.txt.
std::filesystem::path transcriptPath(const std::filesystem::path& outDir, const std::string& name);

}  // namespace speaku2::pipeline
