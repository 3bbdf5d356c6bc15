#pragma once
// The page's files, embedded in the binary at build time (editor/CMakeLists.txt): editor/web/
// and the pinned npm libraries (three.js). Nothing is read from disk or the network at run time.

#include <string_view>
#include <vector>

namespace speaku2::editor {

struct Asset {
  std::string_view path;  ///< as the page asks for it: "index.html", "vendor/three.module.js"
  std::string_view bytes;
};

/// Every embedded file (generated source).
const std::vector<Asset>& webAssets();

/// The file at `path`, or nullptr.
const Asset* findAsset(std::string_view path);

/// "text/html; charset=utf-8", "text/javascript; charset=utf-8", ... by extension.
std::string_view contentType(std::string_view path);

}  // namespace speaku2::editor
