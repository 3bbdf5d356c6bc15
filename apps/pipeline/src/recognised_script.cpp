// A script for a recording that has none (recognised_script.hpp).
#include "speaku2/pipeline/recognised_script.hpp"

#include <map>
#include <memory>
#include <mutex>

#include "speaku2/align/recogniser.hpp"
#include "speaku2/audio/signal.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/language.hpp"

namespace speaku2::pipeline {

std::string recogniseScript(const std::filesystem::path& audio, std::string_view languageCode) {
  const auto& lang = core::language(languageCode);
  if (lang.recogniser.empty()) {
    throw InputError("recognise: " + audio.string() + ": without a script the speech is recognised in " +
                     core::recognisedLanguageNames() + " only, and the language is " + lang.code + " (" +
                     lang.name + "); give the script with --script");
  }
  // The model folder beside the default one in Debian's layout: MODELS/NAME/NAME.
  align::RecogniserOptions options;
  if (options.modelDir.filename() != lang.recogniser) {
    options.modelDir = options.modelDir.parent_path().parent_path() / lang.recogniser / lang.recogniser;
  }
  options.languageWeight = lang.recogniserWeight;
  static std::mutex mutex;
  static std::map<std::string, std::unique_ptr<align::SpeechRecogniser>> recognisers;
  const audio::Signal signal = audio::loadAudio(audio);
  std::lock_guard lock(mutex);
  auto& recogniser = recognisers[lang.recogniser + "@" + std::to_string(lang.recogniserWeight)];
  if (!recogniser) recogniser = std::make_unique<align::SpeechRecogniser>(options);
  const std::string text = align::transcriptOf(recogniser->recognise(signal));
  if (text.empty()) {
    throw InputError("recognise: " + audio.string() +
                     ": no words recognised (silence, noise, or speech in a language other than " +
                     lang.name + "?); give the script with --script");
  }
  return text;
}

std::filesystem::path transcriptPath(const std::filesystem::path& outDir, const std::string& name) {
  return outDir / (name + ".transcript.txt");
}

}  // namespace speaku2::pipeline
