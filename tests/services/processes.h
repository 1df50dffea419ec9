#pragma once
// Real service processes for the integration tests: started with posix_spawn, their
// stderr in a log file, stopped by PID (SIGTERM, then SIGKILL) when the test ends —
// also when it fails. Nothing else is ever signalled.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace dtgrasp::testing {

/// The build tree's service binary `name` (e.g. "decomposer" -> .../dtgrasp-decomposer).
inline std::filesystem::path ServiceBinary(const std::string& name) {
  return std::filesystem::path(DTGRASP_BINARY_DIR) / "services" / name / ("dtgrasp-" + name);
}

/// A build-tree binary outside services/<name>/: BuildBinary({"examples", "submit_job"}).
inline std::filesystem::path BuildBinary(std::initializer_list<const char*> parts) {
  std::filesystem::path path(DTGRASP_BINARY_DIR);
  for (const char* part : parts) path /= part;
  return path;
}

class Process {
 public:
  /// Starts `argv[0]` with `argv`, stdout and stderr appended to `log`. Throws
  /// std::runtime_error when it cannot be started.
  Process(std::vector<std::string> argv, std::filesystem::path log) : argv_(std::move(argv)), log_(std::move(log)) {
    Start();
  }
  ~Process() { Stop(); }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  pid_t pid() const { return pid_; }
  bool running() {
    Reap(false);
    return pid_ > 0;
  }
  const std::filesystem::path& log() const { return log_; }
  std::string LogText() const {
    std::ifstream in(log_);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }

  void Signal(int sig) {
    if (pid_ > 0) ::kill(pid_, sig);
  }
  /// SIGTERM, up to `grace` to exit, then SIGKILL; returns the wait status (-1 if none ran).
  int Stop(std::chrono::milliseconds grace = std::chrono::milliseconds(5000)) {
    if (pid_ <= 0) return status_;
    ::kill(pid_, SIGCONT);  // a stopped process cannot handle SIGTERM
    ::kill(pid_, SIGTERM);
    const auto until = std::chrono::steady_clock::now() + grace;
    while (std::chrono::steady_clock::now() < until) {
      if (!Reap(false)) return status_;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ::kill(pid_, SIGKILL);
    Reap(true);
    return status_;
  }
  /// Waits up to `timeout` for the process to exit; its wait status, or -1 if it still runs.
  int WaitExit(std::chrono::milliseconds timeout) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (Reap(false)) {
      if (std::chrono::steady_clock::now() >= until) return -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return status_;
  }
  /// Waits for the process to end by itself; returns its exit code (128 + the signal when
  /// a signal ended it, -1 when it never ran).
  int Wait() {
    Reap(true);
    if (status_ == -1) return -1;
    return WIFEXITED(status_) ? WEXITSTATUS(status_) : 128 + WTERMSIG(status_);
  }
  /// kill -9 and reap.
  void Kill() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    Reap(true);
  }
  /// Starts the same command again (after Kill or Stop).
  void Restart() {
    if (pid_ > 0) Kill();
    Start();
  }

 private:
  void Start() {
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, log_.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    std::vector<char*> args;
    for (std::string& a : argv_) args.push_back(a.data());
    args.push_back(nullptr);
    const int rc = posix_spawn(&pid_, args[0], &actions, nullptr, args.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) {
      pid_ = 0;
      throw std::runtime_error("cannot start " + argv_[0] + ": " + std::strerror(rc));
    }
  }
  // True while the process runs.
  bool Reap(bool block) {
    if (pid_ <= 0) return false;
    int status = 0;
    const pid_t r = ::waitpid(pid_, &status, block ? 0 : WNOHANG);
    if (r == pid_) {
      status_ = status;
      pid_ = 0;
      return false;
    }
    return true;
  }

  std::vector<std::string> argv_;
  std::filesystem::path log_;
  pid_t pid_ = 0;
  int status_ = -1;
};

}  // namespace dtgrasp::testing
