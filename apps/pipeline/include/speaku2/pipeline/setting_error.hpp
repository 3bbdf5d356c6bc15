#pragma once
// Why a Session refused a setting or a script word, as fields, so that each caller says it in
// the terms its user gave it in: `speaku2 sync`'s options ("--calibration c.tsv", "this run"),
// a batch manifest line's settings ("calibration=c.tsv", "this line"), its own command's name.
// The errors' what() is the wording of `speaku2 sync`.

#include <exception>
#include <set>
#include <string>
#include <vector>

#include "speaku2/core/error.hpp"

namespace speaku2::pipeline {

/// How the user of a caller gave its settings, for settingMessage().
struct SettingWords {
  std::string command = "sync";  ///< the command the user ran: "sync", "batch", "edit"
  /// Settings a batch manifest line set ("aligner", "calibration", "fps"...): named as the
  /// line's key=value and "this line", not as the command-line option.
  std::set<std::string> lineSettings;
};

/// A setting Session refused, with the facts a message needs.
struct SettingProblem {
  enum class Kind {
    CalibrationUnknownAligner,  ///< calibration file `value` names aligner `measured`, none of `names`
    CalibrationOtherAligner,    ///< file `value` was measured for `measured`; the run uses `used` (`aligner` as given)
    UnknownEmotion,             ///< emotion `value` is none of `names`
    EmotionNotOnRig,            ///< `rig` has none of the targets `names` that `emotion` (`value`) uses
    FormatAtFps,                ///< format `value` cannot be written at the run's frame rate: `why`
  };
  Kind kind = Kind::UnknownEmotion;
  std::string value;               ///< the setting's value as given: a file, an emotion, a format
  std::string measured;            ///< the calibration file's aligner
  std::string used;                ///< the aligner the run uses ("auto" resolved)
  std::string aligner;             ///< the aligner setting as given ("auto", "energy")
  std::string emotion;             ///< EmotionNotOnRig: the emotion's own name
  std::string rig;                 ///< what lacks the targets ("the demo head", "--rig r.glb")
  std::vector<std::string> names;  ///< known aligners or emotions, or the targets missing
  std::string why;                 ///< FormatAtFps: the format's reason
};

/// The message for `problem`, in the terms of `words`. With the default SettingWords it is
/// what `speaku2 sync` says, e.g. "sync: --calibration c.tsv was measured for the acoustic
/// aligner, and this run uses energy: run with --aligner acoustic, calibrate again with
/// --aligner energy (speaku2 calibrate), or leave out --calibration".
std::string settingMessage(const SettingProblem& problem, const SettingWords& words);

/// What SettingError<Base> shares, to catch either kind in one place.
class SettingRefused {
 public:
  virtual ~SettingRefused() = default;
  virtual const SettingProblem& problem() const = 0;
  /// The same kind of error (InvalidArgument or InputError), worded in `words`' terms.
  virtual std::exception_ptr wordedIn(const SettingWords& words) const = 0;
  /// Throws wordedIn(words).
  [[noreturn]] void rethrowIn(const SettingWords& words) const { std::rethrow_exception(wordedIn(words)); }
};

/// Thrown by Session for a SettingProblem: Base is InvalidArgument for a setting to change
/// (exit 2), InputError for a file to make again (exit 1). what(): settingMessage() with the
/// default SettingWords.
template <class Base>
class SettingError final : public Base, public SettingRefused {
 public:
  explicit SettingError(SettingProblem problem)
      : Base(settingMessage(problem, SettingWords{})), problem_(std::move(problem)) {}
  const SettingProblem& problem() const override { return problem_; }
  std::exception_ptr wordedIn(const SettingWords& words) const override {
    return std::make_exception_ptr(Base(settingMessage(problem_, words)));
  }

 private:
  SettingProblem problem_;
};

/// A script word the phonemizer cannot pronounce. `place` names the script and line
/// ("take1.txt line 3", a manifest line), `problem` is the phonemizer's message; what() is
/// "sync: PLACE: PROBLEM", message() the same with another command's name.
class ScriptWordError : public InputError {
 public:
  ScriptWordError(std::string place, std::string problem)
      : InputError(message("sync", place, problem)), place_(std::move(place)), problem_(std::move(problem)) {}
  std::string message(const std::string& command) const { return message(command, place_, problem_); }

 private:
  static std::string message(const std::string& command, const std::string& place, const std::string& problem) {
    return command + ": " + place + ": " + problem;
  }
  std::string place_;
  std::string problem_;
};

}  // namespace speaku2::pipeline
