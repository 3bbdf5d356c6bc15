#include "speaku2/core/data.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>

#include "speaku2/core/error.hpp"
#include "speaku2/core/text.hpp"

namespace speaku2::core {

std::optional<std::string_view> embeddedData(std::string_view relativePath) {
  for (const auto& file : detail::embeddedFiles()) {
    if (file.path == relativePath) return file.content;
  }
  return std::nullopt;
}

std::vector<std::string> embeddedDataList(std::string_view prefix) {
  std::vector<std::string> out;
  for (const auto& file : detail::embeddedFiles()) {
    if (file.path.substr(0, prefix.size()) == prefix) out.emplace_back(file.path);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string readTextFile(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw InputError(path.string() + ": is a folder, not a file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(path.string() + ": cannot open for reading: " + std::strerror(errno));
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path.string() + ": read error");
  // Every text the user gives (scripts, charts, lexicons, manifests, schemas) may come from
  // Windows Notepad's "Unicode" (UTF-16 with a byte order mark) or with a UTF-8 one.
  return utf8FromFileBytes(ss.str(), path.string(), "save it as UTF-8 text");
}

void writeFileAtomically(const std::filesystem::path& requested, std::string_view content) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto st = fs::status(requested, ec);  // follows symbolic links
  if (fs::is_directory(st)) {
    throw InputError(requested.string() + ": is a folder; give a file name to write to");
  }
  if (fs::exists(st) && !fs::is_regular_file(st)) {
    // /dev/null, /dev/stdout, a named pipe: written as it is. Renaming a file over it would
    // replace the device (or pipe) with a regular file.
    std::ofstream out(requested, std::ios::binary);
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) throw InputError(requested.string() + ": write failed: " + std::strerror(errno));
    return;
  }
  // Through a symbolic link, the file it points to is replaced, not the link.
  fs::path path = requested;
  if (fs::exists(st) && fs::is_symlink(fs::symlink_status(requested, ec))) {
    if (auto target = fs::canonical(requested, ec); !ec) path = target;
  }
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  if (!fs::is_directory(dir, ec)) {
    throw InputError(path.string() + ": output folder " + dir.string() +
                     " does not exist; create it or choose another with -o");
  }
  std::random_device rd;
  const fs::path tmp = dir / ("." + path.filename().string() + ".tmp" + std::to_string(rd()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) {
      throw InputError(path.string() + ": cannot write in " + dir.string() + ": " +
                       std::strerror(errno) + "; check the folder's permissions");
    }
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      out.close();
      fs::remove(tmp, ec);
      throw InputError(path.string() + ": write failed (disk full?)");
    }
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw InputError(path.string() + ": cannot replace the file: " + ec.message());
  }
}

}  // namespace speaku2::core
