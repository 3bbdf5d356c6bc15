#include "speaku2/core/data.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>

#include "speaku2/core/error.hpp"
#include "speaku2/core/interrupts.hpp"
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
  // Every text the user gives (scripts, charts, lexicons, manifests, schemas) may come from
  // Windows Notepad's "Unicode" (UTF-16 with a byte order mark) or with a UTF-8 one.
  return utf8FromFileBytes(readBinaryFile(path), path.string(), "save it as UTF-8 text");
}

std::string readTextFile(const std::filesystem::path& path, std::string_view kind, std::string_view fix) {
  return utf8FromFileBytes(readBinaryFile(path), std::string(kind) + ": " + path.string(), fix);
}

std::string readBinaryFile(const std::filesystem::path& path) {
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
  return ss.str();
}

namespace {

/// One file of a set on its way: written to `tmp` in the target's folder, renamed over
/// `target` on commit. A device or a pipe (/dev/null, /dev/stdout) has no temporary: it is
/// written as it is on commit (renaming a file over it would replace the device).
struct PendingFile {
  std::filesystem::path target;
  std::filesystem::path tmp;  ///< empty for a device or a pipe
  std::string_view content;
};

/// Checks `requested` and writes its temporary file. Throws InputError naming the path.
PendingFile prepare(const std::filesystem::path& requested, std::string_view content) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto st = fs::status(requested, ec);  // follows symbolic links
  if (fs::is_directory(st)) {
    throw InputError(requested.string() + ": is a folder; give a file name to write to");
  }
  if (fs::exists(st) && !fs::is_regular_file(st)) return {requested, {}, content};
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
  return {path, tmp, content};
}

void commit(const PendingFile& f) {
  namespace fs = std::filesystem;
  if (f.tmp.empty()) {
    std::ofstream out(f.target, std::ios::binary);
    out.write(f.content.data(), static_cast<std::streamsize>(f.content.size()));
    out.flush();
    if (!out) throw InputError(f.target.string() + ": write failed: " + std::strerror(errno));
    return;
  }
  std::error_code ec;
  fs::rename(f.tmp, f.target, ec);
  if (ec) {
    fs::remove(f.tmp, ec);
    throw InputError(f.target.string() + ": cannot replace the file: " + ec.message());
  }
}

using FileView = std::pair<std::filesystem::path, std::string_view>;

void writeSet(const std::vector<FileView>& files, bool createFolders);

}  // namespace

void writeFileAtomically(const std::filesystem::path& path, std::string_view content) {
  writeSet({{path, content}}, false);  // the content is not copied
}

void writeFilesAtomically(const std::vector<std::pair<std::filesystem::path, std::string>>& files,
                          bool createFolders) {
  std::vector<FileView> views;
  views.reserve(files.size());
  for (const auto& [path, content] : files) views.emplace_back(path, content);
  writeSet(views, createFolders);
}

namespace {

void writeSet(const std::vector<FileView>& files, bool createFolders) {
  namespace fs = std::filesystem;
  std::vector<PendingFile> pending;
  {
    const WriteInProgress writing;  // an interrupt waits until the set is complete
    pending.reserve(files.size());
    auto removeTemporaries = [&](std::size_t from) {
      std::error_code ec;
      for (std::size_t j = from; j < pending.size(); ++j) {
        if (!pending[j].tmp.empty()) fs::remove(pending[j].tmp, ec);
      }
    };
    std::vector<fs::path> created;  // outermost first
    auto removeCreated = [&] {
      std::error_code ec;
      for (auto it = created.rbegin(); it != created.rend(); ++it) fs::remove(*it, ec);  // only if empty
    };
    try {
      for (const auto& [path, content] : files) {
        if (createFolders && path.has_parent_path()) {
          std::vector<fs::path> missing;
          std::error_code ec;
          for (fs::path p = path.parent_path(); !p.empty() && !fs::exists(p, ec); p = p.parent_path()) missing.push_back(p);
          for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
            if (fs::create_directory(*it, ec)) {
              created.push_back(*it);
            } else if (ec) {
              throw InputError(it->string() + ": cannot create the folder: " + ec.message() +
                               "; check the path and its permissions or choose another with -o");
            }
          }
        }
        pending.push_back(prepare(path, content));
      }
    } catch (...) {
      removeTemporaries(0);
      removeCreated();
      throw;
    }
    for (std::size_t i = 0; i < pending.size(); ++i) {
      if (pending[i].tmp.empty()) continue;
      try {
        commit(pending[i]);
      } catch (...) {
        removeTemporaries(i + 1);
        throw;
      }
    }
  }
  // Devices and pipes last, outside the set: a pipe nobody reads blocks its writer, and Ctrl-C
  // must still end that.
  for (const auto& f : pending) {
    if (f.tmp.empty()) commit(f);
  }
}

}  // namespace

}  // namespace speaku2::core
