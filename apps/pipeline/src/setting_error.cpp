#include "speaku2/pipeline/setting_error.hpp"

#include "speaku2/core/text.hpp"

namespace speaku2::pipeline {

std::string settingMessage(const SettingProblem& p, const SettingWords& words) {
  const auto onLine = [&](const char* key) { return words.lineSettings.count(key) > 0; };
  // How the user gave setting `key`: the manifest line's "calibration=c.tsv" when the line set
  // it, else the command-line option "--calibration c.tsv".
  const auto given = [&](const char* key) {
    return onLine(key) ? std::string(key) + "=" + p.value : "--" + std::string(key) + " " + p.value;
  };
  using Kind = SettingProblem::Kind;
  switch (p.kind) {
    case Kind::CalibrationUnknownAligner:
      return words.command + ": " + given("calibration") + " names the aligner '" + p.measured +
             "', which is none of this program's (" + core::joined(p.names, ", ") +
             "): the file is damaged or not a Speak U2 calibration; make it again with speaku2 calibrate";
    case Kind::CalibrationOtherAligner: {
      // A manifest line's own settings are changed on the line, the batch-wide ones with flags.
      const bool lineAligner = onLine("aligner");
      return words.command + ": " + given("calibration") + " was measured for the " + p.measured +
             " aligner, and this " + (lineAligner ? "line" : "run") + " uses " + p.used +
             (lineAligner ? " (aligner=" + p.aligner + ")" : "") + ": " +
             (lineAligner ? "set aligner=" : "run with --aligner ") + p.measured +
             ", calibrate again with --aligner " + p.used + " (speaku2 calibrate), or leave out " +
             (onLine("calibration") ? "calibration= on the line" : "--calibration");
    }
    // These three name the module whose option it is ("sync: "), whichever command ran it.
    case Kind::UnknownEmotion:
      return "sync: " + given("emotion") + " is not an emotion (" + core::joined(p.names, ", ") +
             "; docs/emotions.md)";
    case Kind::EmotionNotOnRig:
      return "sync: " + given("emotion") + ": " + p.rig + " has none of the expression targets " + p.emotion +
             " uses (" + core::joined(p.names, ", ") +
             "); add them to the rig, map them with --expression-map FILE, or leave out the emotion";
    case Kind::FormatAtFps:
      return "sync: --format " + p.value + ": " + p.why + "; " +
             (onLine("fps") ? "set the line's fps= to one of them, " : "") + "or leave " + p.value +
             " out of --format";
  }
  return "sync: setting " + p.value + " refused";  // not reached: every Kind is worded above
}

}  // namespace speaku2::pipeline
