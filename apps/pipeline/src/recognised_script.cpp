// A script for a recording that has none (recognised_script.hpp).
#include "speaku2/pipeline/recognised_script.hpp"

#include <memory>
#include <mutex>

#include "speaku2/align/recogniser.hpp"
#include "speaku2/audio/signal.hpp"
#include "speaku2/core/error.hpp"

namespace speaku2::pipeline {

std::string recogniseScript(const std::filesystem::path& audio) {
  static std::mutex mutex;
  static std::unique_ptr<align::SpeechRecogniser> recogniser;
  const audio::Signal signal = audio::loadAudio(audio);
  std::lock_guard lock(mutex);
  if (!recogniser) recogniser = std::make_unique<align::SpeechRecogniser>();
  const std::string text = align::transcriptOf(recogniser->recognise(signal));
  if (text.empty()) {
    throw InputError("recognise: " + audio.string() +
                     ": no words recognised (silence, noise, or speech in a language other than "
                     "English?); give the script with --script");
  }
  return text;
}

std::filesystem::path transcriptPath(const std::filesystem::path& outDir, const std::string& name) {
  return outDir / (name + ".transcript.txt");
}

}  // namespace speaku2::pipeline
