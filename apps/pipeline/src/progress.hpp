#pragma once
// Progress of one recording (sync, align) on stderr: a one-line bar redrawn in place when stderr
// is a terminal, nothing at all otherwise (logs and pipes stay clean). Batch progress (bar or
// JSON lines over many files) is in batch.hpp.

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>

namespace speaku2::pipeline::detail {

/// The bar's text: "NAME [#########...........]  45%  aligning  12s". fraction is clamped to
/// [0, 1]; elapsedSec < 0 leaves the time out. barWidth >= 1 characters between the brackets.
std::string formatFileProgress(std::string_view label, double fraction, std::string_view stage,
                               double elapsedSec, int barWidth = 30);

class FileProgress {
 public:
  /// Draws only when `enabled` and `fd` is a terminal (isatty).
  FileProgress(bool enabled, std::string label, int fd = 2);
  /// Ends the line if the bar was drawn and not finished (e.g. an error is about to be printed).
  ~FileProgress();
  FileProgress(const FileProgress&) = delete;
  FileProgress& operator=(const FileProgress&) = delete;

  bool active() const { return on_; }
  /// Sets the overall fraction done, in [0, 1], and the current stage. Redraws only when the
  /// visible text changes, so it can be called for every block of a long file.
  void update(double fraction, std::string_view stage);
  /// While a step with no progress of its own runs (an aligner on a long file), redraws the bar
  /// with the elapsed time every quarter second, from a helper thread, until stopTicking().
  void startTicking();
  void stopTicking();
  /// Draws 100 % with `stage` and ends the line. Later calls do nothing.
  void finish(std::string_view stage);

 private:
  void drawLocked(bool force);

  bool on_ = false;
  int fd_ = 2;
  std::string label_;
  double fraction_ = 0.0;
  std::string stage_;
  std::string shown_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point t0_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool ticking_ = false;
  std::thread ticker_;
};

}  // namespace speaku2::pipeline::detail
