#include "assets.hpp"

namespace speaku2::editor {

const Asset* findAsset(std::string_view path) {
  for (const auto& a : webAssets()) {
    if (a.path == path) return &a;
  }
  return nullptr;
}

std::string_view contentType(std::string_view path) {
  const auto ends = [&](std::string_view ext) {
    return path.size() >= ext.size() && path.substr(path.size() - ext.size()) == ext;
  };
  if (ends(".html")) return "text/html; charset=utf-8";
  // Not "text/javascript": httplib compresses text/* with brotli at its slowest quality, which
  // took seconds for three.js on every load; nothing is gained by compressing on loopback.
  if (ends(".js") || ends(".mjs")) return "application/javascript; charset=utf-8";
  if (ends(".css")) return "text/css; charset=utf-8";
  if (ends(".svg")) return "image/svg+xml";
  if (ends(".png")) return "image/png";
  return "application/octet-stream";
}

}  // namespace speaku2::editor
