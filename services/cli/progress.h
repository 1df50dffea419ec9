#pragma once
// A progress line on the terminal for long work: shown on stderr only when stderr is a
// terminal and the work has taken over a second; quiet in a pipe or a log file.

#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <string>
#include <thread>

namespace dtgrasp::cli {

class Progress {
 public:
  explicit Progress(std::string label) : label_(std::move(label)), start_(std::chrono::steady_clock::now()) {
    if (isatty(STDERR_FILENO) == 1) ticker_ = std::thread([this] { Tick(); });
  }
  ~Progress() { Finish(); }
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// Replaces the status text (e.g. "level 2: 120/300 candidates, best ε 0.12").
  void Update(std::string status) {
    std::lock_guard<std::mutex> lock(mutex_);
    status_ = std::move(status);
  }

  /// Stops the ticker and clears the line. Idempotent.
  void Finish() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (done_) return;
      done_ = true;
    }
    wake_.notify_all();
    if (ticker_.joinable()) ticker_.join();
  }

  double Seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  void Tick() {
    bool shown = false;
    std::unique_lock<std::mutex> lock(mutex_);
    while (!done_) {
      wake_.wait_for(lock, std::chrono::milliseconds(200));
      if (done_) break;
      const double s = Seconds();
      if (s < 1.0) continue;
      std::fprintf(stderr, "\r\033[K%s %s (%.1f s)", label_.c_str(), status_.c_str(), s);
      std::fflush(stderr);
      shown = true;
    }
    if (shown) {
      std::fprintf(stderr, "\r\033[K");
      std::fflush(stderr);
    }
  }

  std::string label_;
  std::chrono::steady_clock::time_point start_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::string status_;
  bool done_ = false;
  std::thread ticker_;
};

}  // namespace dtgrasp::cli
