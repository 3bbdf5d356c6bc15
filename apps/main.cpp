// speaku2: lip-sync keyframes for blendshape rigs from a recording and its script.
#include <algorithm>
#include <exception>
#include <iostream>

#include "commands.hpp"
#include "speaku2/core/interrupts.hpp"
#include "speaku2/core/error.hpp"

namespace speaku2::apps {

std::vector<Command>& commandRegistry() {
  static std::vector<Command> commands;
  return commands;
}

int& requestedExitCode() {
  static int code = kExitOk;
  return code;
}

}  // namespace speaku2::apps

int main(int argc, char** argv) {
  using namespace speaku2::apps;
  // Before any thread starts: Ctrl-C or a kill waits for a set of outputs being written and
  // removes the scratch folders (core/interrupts.hpp), then ends the process as before.
  speaku2::core::installInterruptHandling();
  CLI::App app{
      "Speak U2: lip-sync keyframes for a face rig's mouth blendshapes from a speech recording "
      "and its script.",
      "speaku2"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "speaku2 0.1.0");
  auto& commands = commandRegistry();
  std::sort(commands.begin(), commands.end(),
            [](const Command& a, const Command& b) { return a.order < b.order; });
  for (const auto& c : commands) c.install(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are ParseErrors with code 0; every real CLI11 error (unknown
    // option, missing value, failed validator, missing file argument) is a usage error.
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  } catch (const speaku2::InvalidArgument& e) {
    std::cerr << "speaku2: error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const speaku2::InputError& e) {
    std::cerr << "speaku2: error: " << e.what() << "\n";
    return kExitInputError;
  } catch (const speaku2::Error& e) {
    std::cerr << "speaku2: error: " << e.what() << "\n";
    return kExitFailure;
  } catch (const std::exception& e) {
    std::cerr << "speaku2: internal error: " << e.what()
              << "\nPlease report this with the command line and input files.\n";
    return kExitFailure;
  }
  return requestedExitCode();
}
