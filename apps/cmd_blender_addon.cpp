// speaku2 blender-addon -o DIR: write the Blender add-on that matches this binary.
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <string_view>

#include "commands.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"

namespace speaku2::apps {

/// The add-on's zip (formats/blender/speaku2_addon), embedded at build time
/// (cmake/BlenderAddon.cmake).
std::string_view blenderAddonZip();

namespace {

constexpr const char* kZipName = "speaku2_addon.zip";

void runBlenderAddon(const std::string& outDir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(outDir, ec)) {
    throw InputError("blender-addon: " + outDir + " is not a folder; give an existing folder with -o");
  }
  const fs::path path = fs::path(outDir) / kZipName;
  core::writeFileAtomically(path, blenderAddonZip());
  std::cout << path.string() << "\n";
}

}  // namespace

SPEAKU2_COMMAND(90, [](CLI::App& app) {
  auto outDir = std::make_shared<std::string>();
  auto* sub = app.add_subcommand(
      "blender-addon",
      std::string("Write the Blender add-on of this speaku2 as OUTDIR/") + kZipName +
          " and print its path; install it with Blender's Edit > Preferences > Add-ons > "
          "Install (docs/blender.md)");
  sub->add_option("-o,--out", *outDir, "Folder to write the zip into (it must exist)")->required();
  sub->callback([outDir] { runBlenderAddon(*outDir); });
});

}  // namespace speaku2::apps
