#pragma once
// Ctrl-C (SIGINT), SIGTERM and SIGHUP without half-written results or leftover scratch files.
//
// A command line run calls installInterruptHandling() first thing: the three signals are then
// held back in every thread and taken by one thread of their own, which waits for any output
// set being written (WriteInProgress) to be complete, removes the scratch folders registered
// with ScratchFolder, and ends the process by the same signal (a shell still sees "killed by
// SIGINT", exit status 130). Without it (a library user, a unit test) nothing changes: the
// classes below only count.

#include <filesystem>

namespace speaku2::core {

/// Starts the signal thread. Call once, before any other thread is started (threads inherit
/// the held-back signals). Later calls do nothing.
void installInterruptHandling();

/// Held while a set of files is being written (core::writeFilesAtomically): an interrupt
/// waits until it ends. Once an interrupt has arrived, a new one blocks (the process is ending).
class WriteInProgress {
 public:
  WriteInProgress();
  ~WriteInProgress();
  WriteInProgress(const WriteInProgress&) = delete;
  WriteInProgress& operator=(const WriteInProgress&) = delete;
};

/// A scratch folder removed with everything in it when the process is interrupted (its owner
/// removes it otherwise, as before). Registration only: the folder is neither made nor removed
/// by this object's destructor.
class ScratchFolder {
 public:
  explicit ScratchFolder(std::filesystem::path dir);
  ~ScratchFolder();
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;

 private:
  std::filesystem::path dir_;
};

}  // namespace speaku2::core
