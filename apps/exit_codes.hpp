#pragma once
// Exit codes of the speaku2 binary (documented in README.md); the CLI tests check them by name.

namespace speaku2::apps {

enum ExitCode : int {
  kExitOk = 0,
  kExitInputError = 1,      ///< bad input file or text (speaku2::InputError)
  kExitUsage = 2,           ///< bad option values (CLI11 errors, speaku2::InvalidArgument)
  kExitFailure = 3,         ///< any other speaku2::Error
  kExitPartialFailure = 4,  ///< batch: some items failed, the others were written
};

}  // namespace speaku2::apps
