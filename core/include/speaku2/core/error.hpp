#pragma once
// The one exception hierarchy every Speak U2 library throws.

#include <stdexcept>
#include <string>

namespace speaku2 {

/// Root of every error a Speak U2 library throws. The message names the module, the file and
/// line or time, the rule broken and the actual value, e.g.
/// "timing: chart.txt: line 7: end frame 120 is before start frame 130".
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Bad files and bad text given by the user (corrupt audio, malformed chart, empty script).
class InputError : public Error {
 public:
  using Error::Error;
};

/// Bad parameters (an unknown schema name, fps <= 0, dominance outside [0, 1]).
class InvalidArgument : public Error {
 public:
  using Error::Error;
};

}  // namespace speaku2
