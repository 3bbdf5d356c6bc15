#pragma once
// Data files (rules, schemas, maps, duration tables) embedded in the binary at build time
// from core/data/ (cmake/EmbedData.cmake), plus plain file reading with Speak U2 errors.

#include <filesystem>
#include <utility>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace speaku2::core {

namespace detail {
struct EmbeddedFile {
  std::string_view path;     ///< relative to core/data/, '/'-separated: "schemas/ten.tsv"
  std::string_view content;  ///< the file's bytes
};
const std::vector<EmbeddedFile>& embeddedFiles();
}  // namespace detail

/// The content of core/data/<relativePath> as embedded at build time, or nullopt.
std::optional<std::string_view> embeddedData(std::string_view relativePath);

/// Relative paths of embedded files that start with `prefix` ("schemas/"), sorted.
std::vector<std::string> embeddedDataList(std::string_view prefix);

/// Reads a whole text file as UTF-8 (utf8FromFileBytes: a UTF-8 byte order mark dropped, UTF-16
/// with one converted). Throws InputError naming `path` if it cannot be opened or read, and
/// "PATH: line L, byte B: invalid UTF-8 byte 0xE9; save it as UTF-8 text" (or a control
/// character) for text that is not UTF-8.
std::string readTextFile(const std::filesystem::path& path);

/// readTextFile() with its text errors named as a kind of file's: "KIND: PATH: line L, byte
/// B: ...; FIX" (e.g. "script", "save the script as UTF-8 text").
std::string readTextFile(const std::filesystem::path& path, std::string_view kind, std::string_view fix);

/// The bytes of a file as they are (a .glb): readTextFile() without the text handling.
std::string readBinaryFile(const std::filesystem::path& path);

/// Writes `content` to `path` atomically: a temporary file in the same folder, flushed, then
/// renamed over the target, so an error never leaves a half-written file. Through a symbolic
/// link the file it points to is replaced; a path that is a device or a pipe (/dev/null,
/// /dev/stdout) is written as it is, not replaced by a file.
/// Throws InputError naming the path if the folder is missing or not writable, or if the
/// path is a folder.
void writeFileAtomically(const std::filesystem::path& path, std::string_view content);

/// Writes several files as one set (a run's outputs): every target is checked and every
/// temporary file written first, then all are renamed over their targets. An error before the
/// renames leaves none of them changed and no temporary file behind; SIGINT, SIGTERM and SIGHUP
/// wait until the set is complete (the calling thread holds them back). Throws as
/// writeFileAtomically().
/// With `createFolders`, missing parent folders are created as part of the set: after an error
/// before the renames, or an interrupt, none of them is left (a run's OUTDIR/.speaku2 made
/// just before Ctrl-C was left empty).
void writeFilesAtomically(const std::vector<std::pair<std::filesystem::path, std::string>>& files,
                          bool createFolders = false);

}  // namespace speaku2::core
