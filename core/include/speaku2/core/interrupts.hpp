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

/// Blocks for good if an interrupt has arrived (the signal thread is ending the process by it);
/// returns at once otherwise. The command line calls it before it returns from main, so a run
/// whose work failed because the interrupt removed its scratch folder under it still ends by
/// the signal rather than with an error message and exit 1.
void waitIfInterrupted();

/// A scratch folder removed with everything in it when the process is interrupted (its owner
/// removes it otherwise, as before). Neither constructor returns once an interrupt has arrived
/// (the process is ending). The folder is never removed by this object's destructor.
class ScratchFolder {
 public:
  /// Registers a folder that already exists.
  explicit ScratchFolder(std::filesystem::path dir);
  /// Makes the folder (not its parents) and registers it in one step, so an interrupt either
  /// finds it registered or it is never made; `ec` says why it could not be made.
  ScratchFolder(std::filesystem::path dir, std::error_code& ec);
  ~ScratchFolder();
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;

 private:
  std::filesystem::path dir_;
  bool registered_ = false;
};

}  // namespace speaku2::core
