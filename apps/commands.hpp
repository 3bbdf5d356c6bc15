#pragma once
// Subcommand registry: each cmd_*.cpp registers its subcommand with a static SPEAKU2_COMMAND,
// so adding a command touches one new file and no shared list.

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "exit_codes.hpp"

namespace speaku2::apps {

struct Command {
  int order;                                   ///< position in --help
  std::function<void(CLI::App& app)> install;  ///< adds the subcommand and its callback
};

std::vector<Command>& commandRegistry();

struct CommandRegistrar {
  explicit CommandRegistrar(Command c) { commandRegistry().push_back(std::move(c)); }
};

/// Exit code a subcommand callback asks for (batch with failures sets kExitPartialFailure).
int& requestedExitCode();

}  // namespace speaku2::apps

#define SPEAKU2_CONCAT_INNER(a, b) a##b
#define SPEAKU2_CONCAT(a, b) SPEAKU2_CONCAT_INNER(a, b)
/// SPEAKU2_COMMAND(order, [](CLI::App& app) { auto* sub = app.add_subcommand(...); ... });
#define SPEAKU2_COMMAND(order, ...)                                                    \
  static const ::speaku2::apps::CommandRegistrar SPEAKU2_CONCAT(speaku2_cmd_, __LINE__)( \
      ::speaku2::apps::Command{order, __VA_ARGS__})
