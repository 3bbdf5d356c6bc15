#include "speaku2/core/timing.hpp"

#include <cmath>

namespace speaku2::core {

const std::vector<std::string>& knownEmotions() {
  // "None" is the thesis interface's default (§5.3); the others are the basic expressions an
  // emotion layer keys on expression targets.
  static const std::vector<std::string> kEmotions = {
      "", "none", "neutral", "happy", "sad", "angry", "surprised", "afraid", "disgusted",
      "questioning"};
  return kEmotions;
}

int secondsToFrame(double seconds, double fps) {
  return static_cast<int>(std::lround(seconds * fps));
}

double frameToSeconds(double frame, double fps) { return frame / fps; }

}  // namespace speaku2::core
