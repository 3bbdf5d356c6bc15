#pragma once
// A per-test scratch folder with a unique name, removed with its contents at scope exit (also
// when the test fails), so no test leaves files behind or finds another run's. Shared by every
// suite: include "scratch_dir.hpp".
#include <unistd.h>

#include <filesystem>
#include <random>
#include <string>

namespace speaku2::test {

/// A fresh, empty folder under the temp dir, removed with its contents at scope exit.
/// `tag` only makes the name readable; the pid and a random number make it unique.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& tag) {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("speaku2-" + tag + "-" + std::to_string(getpid()) + "-" + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::permissions(path_, std::filesystem::perms::owner_all,
                                 std::filesystem::perm_options::add, ec);
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

}  // namespace speaku2::test
