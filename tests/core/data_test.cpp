// Reading text inputs as UTF-8; writing outputs: atomically into files, through symbolic links to the file they point to,
// and as they are into devices and pipes (a user's --words /dev/null must not replace the
// device with a regular file, which breaks every program on the machine that writes there).
#include "speaku2/core/data.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>

#include "speaku2/core/error.hpp"
#include "scratch_dir.hpp"

using ::testing::HasSubstr;

namespace speaku2::core {
namespace {
namespace fs = std::filesystem;

class WriteFileAtomically : public ::testing::Test {
 protected:
  static std::string read(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
  const test::ScratchDir scratch_{"data-test"};
  const fs::path dir_ = scratch_.path();
};

TEST_F(WriteFileAtomically, ReplacesAFileAndLeavesNoTemporaryFile) {
  const auto f = dir_ / "out.tsv";
  writeFileAtomically(f, "old\n");
  writeFileAtomically(f, "new\n");
  EXPECT_EQ(read(f), "new\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(WriteFileAtomically, ADeviceStaysTheDevice) {
  // A null device of its own (the one in /dev would be broken for the whole machine if this
  // regressed); making one needs root.
  const auto dev = dir_ / "null";
  if (::mknod(dev.c_str(), S_IFCHR | 0666, makedev(1, 3)) != 0) GTEST_SKIP() << "mknod needs root";
  writeFileAtomically(dev, "0.1\t0.2\tword\n");
  EXPECT_TRUE(fs::is_character_file(dev));
  EXPECT_EQ(read(dev), "");
}

TEST_F(WriteFileAtomically, ANamedPipeIsWrittenNotReplaced) {
  const auto fifo = dir_ / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // A reader in a child process: the writer's open waits until the pipe has one.
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::alarm(10);  // never outlive the test, whatever the writer does
    std::ifstream in(fifo, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    std::ofstream(dir_ / "read.txt", std::ios::binary) << s.str();
    ::_exit(0);
  }
  writeFileAtomically(fifo, "through the pipe\n");
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_EQ(read(dir_ / "read.txt"), "through the pipe\n");
}

TEST_F(WriteFileAtomically, ASymbolicLinkKeepsPointingAtTheReplacedFile) {
  fs::create_directories(dir_ / "real");
  const auto target = dir_ / "real" / "take1.words.tsv";
  writeFileAtomically(target, "old\n");
  const auto link = dir_ / "take1.words.tsv";
  fs::create_symlink(target, link);
  writeFileAtomically(link, "new\n");
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(link)));
  EXPECT_EQ(read(target), "new\n");
}

TEST_F(WriteFileAtomically, AFolderIsAnInputErrorNamingIt) {
  try {
    writeFileAtomically(dir_, "x");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr(dir_.string())) << e.what();
    EXPECT_THAT(std::string(e.what()), HasSubstr("is a folder")) << e.what();
  }
}

TEST_F(WriteFileAtomically, FoldersASetNeedsAreMadeWithItAndNoneIsLeftWhenItFails) {
  // sync made OUTDIR/.speaku2 before writing its set: Ctrl-C in between left it empty. Now the
  // folders are made inside the set (an interrupt waits for it) and taken away if it fails.
  writeFilesAtomically({{dir_ / "a" / "b" / "one.tsv", "1\n"}, {dir_ / ".hist" / "h.tsv", "2\n"}}, true);
  EXPECT_EQ(read(dir_ / "a" / "b" / "one.tsv"), "1\n");
  EXPECT_EQ(read(dir_ / ".hist" / "h.tsv"), "2\n");
  fs::create_directories(dir_ / "taken.tsv");  // a folder where the set's last file should go
  EXPECT_THAT([&] { (void)writeFilesAtomically({{dir_ / "new" / "deep" / "one.tsv", "1\n"}, {dir_ / "taken.tsv", "2\n"}}, true); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("taken.tsv")));
  EXPECT_FALSE(fs::exists(dir_ / "new"));
  // Without the flag a missing folder is an error, as before.
  EXPECT_THAT([&] { (void)writeFilesAtomically({{dir_ / "missing" / "one.tsv", "1\n"}}); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("missing")));
  EXPECT_FALSE(fs::exists(dir_ / "missing"));
}

// Reading: every text input (manifest, lexicon, chart, schema) may be Notepad's "Unicode".
using ReadTextFile = WriteFileAtomically;  // the same scratch folder

TEST_F(ReadTextFile, Utf16AndAUtf8ByteOrderMarkReadAsUtf8) {
  const std::string want = "caf\xc3\xa9\tK AE F EY\n";  // "café<TAB>K AE F EY"
  const std::string utf16le = std::string("\xff\xfe", 2) + std::string("c\0a\0f\0\xe9\0\t\0K\0 \0A\0E\0 \0F\0 \0E\0Y\0\n\0", 30);
  std::string utf16be = "\xfe\xff";
  for (std::size_t i = 2; i < utf16le.size(); i += 2) utf16be += std::string{utf16le[i + 1], utf16le[i]};
  for (const auto& [name, bytes] : {std::pair<std::string, std::string>{"le.tsv", utf16le},
                                    {"be.tsv", utf16be},
                                    {"bom8.tsv", "\xef\xbb\xbf" + want},
                                    {"plain.tsv", want}}) {
    std::ofstream(dir_ / name, std::ios::binary) << bytes;
    EXPECT_EQ(readTextFile(dir_ / name), want) << name;
  }
  std::ofstream(dir_ / "odd.tsv", std::ios::binary) << std::string("\xff\xfe" "a", 3);
  try {
    readTextFile(dir_ / "odd.tsv");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr((dir_ / "odd.tsv").string() + ": UTF-16 file has an odd number of bytes")) << e.what();
    EXPECT_THAT(std::string(e.what()), HasSubstr("save it as UTF-8")) << e.what();
  }
}

}  // namespace
}  // namespace speaku2::core
