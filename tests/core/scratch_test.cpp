// Writes that fail say why (a full disk is not bad input), and the temporary files a killed
// run leaves behind are removed by the next run that writes the same folder.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>

#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/interrupts.hpp"
#include "speaku2/core/scratch.hpp"

namespace speaku2::core {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

fs::path freshDir(const std::string& tag) {
  const auto dir = fs::temp_directory_path() /
                   ("speaku2-scratch-test-" + tag + "-" + std::to_string(getpid()) + "-" + std::to_string(std::random_device{}()));
  fs::create_directories(dir);
  return dir;
}

/// The id of a process that has ended (a child that exited and was reaped).
long deadPid() {
  const pid_t pid = fork();
  if (pid == 0) _exit(0);
  int status = 0;
  waitpid(pid, &status, 0);
  return pid;
}

TEST(WriteErrors, AFullDiskIsAFailureNamingTheFileAndTheSystemsReason) {
  // /dev/full answers every write with ENOSPC, as a full disk does.
  try {
    writeFileAtomically("/dev/full", "0.1\t0.2\tword\n");
    FAIL() << "no error";
  } catch (const InputError& e) {
    FAIL() << "a full disk is not bad input: " << e.what();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("/dev/full"));
    EXPECT_THAT(e.what(), HasSubstr("No space left on device"));
    EXPECT_THAT(e.what(), HasSubstr("free some space"));
  }
}

TEST(WriteErrors, ANameTooLongSaysSoNotPermissionsAndWritesNothing) {
  const auto dir = freshDir("long");
  const std::string name(300, 'a');
  try {
    writeFilesAtomically({{dir / "short.txt", "x"}, {dir / (name + ".txt"), "y"}});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("File name too long"));
    EXPECT_THAT(e.what(), HasSubstr("304 bytes"));
    EXPECT_THAT(e.what(), HasSubstr("choose a shorter name"));
    EXPECT_THAT(e.what(), Not(HasSubstr("permissions")));
  }
  EXPECT_TRUE(fs::is_empty(dir)) << "the set is written whole or not at all";
  fs::remove_all(dir);
}

TEST(StaleTemporaries, ADeadProcesssFilesGoALiveOnesStay) {
  const auto dir = freshDir("stale");
  // This tool's name for a file on its way, with this process's id, then a dead process's.
  const fs::path mine = temporaryName(dir, "tmp");
  const std::string name = mine.filename().string();
  const std::string self = "-" + std::to_string(getpid()) + "-";
  const auto at = name.find(self);
  ASSERT_NE(at, std::string::npos) << name;
  const fs::path dead = dir / (name.substr(0, at) + "-" + std::to_string(deadPid()) + "-42.tmp");
  std::ofstream(mine) << "being written";
  std::ofstream(dead) << std::string(1 << 20, 'x');  // a SIGKILLed run's 1 MiB keys file
  // An earlier version's name (.NAME.tmpDIGITS): removed once it is an hour old.
  const fs::path oldStyle = dir / ".take.keys.json.tmp123456";
  const fs::path fresh = dir / ".take.mel.tmp99";
  std::ofstream(oldStyle) << "x";
  std::ofstream(fresh) << "x";
  fs::last_write_time(oldStyle, fs::file_time_type::clock::now() - std::chrono::hours(2));
  const fs::path other = dir / ".notes.tmp";  // not a name of this tool's
  std::ofstream(other) << "x";
  EXPECT_EQ(removeStaleTemporaries(dir), 2);
  EXPECT_TRUE(fs::exists(mine));
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_FALSE(fs::exists(oldStyle));
  EXPECT_TRUE(fs::exists(fresh));
  EXPECT_TRUE(fs::exists(other));
  fs::remove_all(dir);
}

TEST(StaleTemporaries, TheFirstWriteIntoAFolderRemovesThem) {
  const auto dir = freshDir("first");
  const std::string name = temporaryName(fs::temp_directory_path(), "tmp").filename().string();
  const auto at = name.find("-" + std::to_string(getpid()) + "-");
  const fs::path dead = dir / (name.substr(0, at) + "-" + std::to_string(deadPid()) + "-7.tmp");
  std::ofstream(dead) << "left by a kill";
  writeFileAtomically(dir / "take.words.tsv", "0\t1\tword\n");
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(dir / "take.words.tsv"));
  fs::remove_all(dir);
}

TEST(ProcessScratch, OneFolderPerProcessAndADeadProcesssIsRemoved) {
  const fs::path base = fs::temp_directory_path();
  const std::string self = "-" + std::to_string(getpid());
  // A dead process's scratch folder of this host, made before this process's first.
  const std::string host = temporaryName(base, "tmp").filename().string();  // .speaku2-HOST-PID-R.tmp
  const std::string hostTag = host.substr(9, host.find(self) - 9);
  const fs::path dead = base / ("speaku2-" + hostTag + "-" + std::to_string(deadPid()));
  fs::create_directories(dead / "speaku2-senones-abc123");
  const fs::path& mine = processScratchFolder();
  EXPECT_EQ(mine.filename().string(), "speaku2-" + hostTag + self);
  EXPECT_TRUE(fs::is_directory(mine));
  EXPECT_EQ(&processScratchFolder(), &mine);
  EXPECT_FALSE(fs::exists(dead));
}

TEST(ProcessScratch, AFolderIsMadeAndRegisteredInOneStepOrSaysWhyNot) {
  const fs::path base = freshDir("register");
  std::error_code ec;
  {
    const ScratchFolder made(base / "made", ec);
    EXPECT_FALSE(ec) << ec.message();
    EXPECT_TRUE(fs::is_directory(base / "made"));
  }
  EXPECT_TRUE(fs::is_directory(base / "made"));  // registration only: its owner removes it
  const ScratchFolder again(base / "made", ec);   // there already: no error
  EXPECT_FALSE(ec) << ec.message();
  const ScratchFolder orphan(base / "no-parent" / "child", ec);
  EXPECT_TRUE(ec);
  EXPECT_FALSE(fs::exists(base / "no-parent"));
  waitIfInterrupted();  // no interrupt: returns at once
  fs::remove_all(base);
}

}  // namespace
}  // namespace speaku2::core
