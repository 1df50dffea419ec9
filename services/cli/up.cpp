// dtgrasp up [--workers N] [--results DIR] [--cache DIR] [--log-dir DIR] [--pid-file FILE]
//            [--grace S] [--domain N]
//
// Starts the pipeline locally as child processes and supervises them: restarts a child
// that exits (with a back-off, giving up after repeated quick crashes), stops them all on
// SIGINT/SIGTERM. Signals are taken synchronously (sigtimedwait on SIGINT, SIGTERM and
// SIGCHLD, blocked), so nothing runs in a signal handler.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "commands.h"
#include "service.h"
#include "supervise.h"

extern char** environ;

namespace dtgrasp::cli {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct UpOptions {
  int workers = 0;
  std::string results;
  std::string cache;
  std::string log_dir;
  std::string pid_file;
  double grace = 5.0;
  int domain = -1;
};

struct Child {
  std::string name;  // "decomposer", "sim-worker-2": the log label and the --log-dir file
  fs::path binary;
  std::vector<std::string> args;  // after the binary
  pid_t pid = 0;
  Clock::time_point started;
  RestartTracker restarts;
  std::optional<Clock::time_point> restart_at;  // pending restart
  bool given_up = false;
};

/// The service binary dtgrasp-<service>: in $DTGRASP_BIN_DIR alone if that is set, else
/// next to this executable (the installed layout), else in the build tree
/// (build/services/cli/../<service>/). Throws naming every path looked at.
fs::path FindService(const std::string& service) {
  const std::string file = "dtgrasp-" + service;
  std::vector<fs::path> candidates;
  if (const char* dir = std::getenv("DTGRASP_BIN_DIR"); dir != nullptr && *dir != '\0') {
    candidates.push_back(fs::path(dir) / file);
  } else {
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
      candidates.push_back(exe.parent_path() / file);
      candidates.push_back((exe.parent_path() / ".." / service / file).lexically_normal());
    }
  }
  std::string looked;
  for (const fs::path& c : candidates) {
    std::error_code ec;
    if (fs::is_regular_file(c, ec) && access(c.c_str(), X_OK) == 0) return c;
    if (!looked.empty()) looked += ", ";
    looked += c.string();
  }
  throw std::runtime_error("cannot find the service " + file + " (looked for " + looked +
                           "): set DTGRASP_BIN_DIR to the folder that holds it");
}

timespec ToTimespec(Clock::duration d) {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(std::max(Clock::duration::zero(), d)).count();
  return timespec{static_cast<time_t>(ns / 1000000000), static_cast<long>(ns % 1000000000)};
}

sigset_t SupervisedSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGCHLD);
  return set;
}

class Supervisor {
 public:
  Supervisor(std::vector<Child> children, const UpOptions& opts) : children_(std::move(children)), opts_(opts) {}

  /// Starts every child; throws when one cannot be started (the others are stopped).
  void StartAll() {
    for (Child& c : children_) {
      try {
        Start(c);
      } catch (...) {
        StopAll();
        throw;
      }
    }
    WritePidFile();
  }

  /// Supervises until SIGINT or SIGTERM; returns the signal, or 0 when every child was
  /// given up.
  int Run() {
    const sigset_t set = SupervisedSignals();
    for (;;) {
      std::optional<Clock::time_point> next;
      for (const Child& c : children_) {
        if (c.restart_at && (!next || *c.restart_at < *next)) next = c.restart_at;
      }
      siginfo_t info{};
      int sig;
      if (next) {
        const timespec timeout = ToTimespec(*next - Clock::now());
        sig = sigtimedwait(&set, &info, &timeout);
      } else {
        sig = sigwaitinfo(&set, &info);
      }
      if (sig == SIGINT || sig == SIGTERM) return sig;
      if (sig == SIGCHLD) Reap(true);
      bool started = false;
      for (Child& c : children_) {
        if (c.restart_at && *c.restart_at <= Clock::now()) {
          c.restart_at.reset();
          try {
            Start(c);
            started = true;
          } catch (const std::exception& e) {
            service::Log("up", "", std::string("cannot restart ") + c.name + ": " + e.what() + "; giving up on it");
            c.given_up = true;
          }
        }
      }
      if (started) WritePidFile();
      if (std::all_of(children_.begin(), children_.end(), [](const Child& c) { return c.given_up; })) return 0;
    }
  }

  /// SIGTERM to every child, SIGKILL to those still running after the grace period (or
  /// at once on a second SIGINT/SIGTERM), and waits for them all.
  void StopAll() {
    for (Child& c : children_) {
      c.restart_at.reset();
      if (c.pid > 0) kill(c.pid, SIGTERM);
    }
    const sigset_t set = SupervisedSignals();
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                             std::chrono::duration<double>(opts_.grace));
    while (Running() > 0) {
      const auto left = deadline - Clock::now();
      if (left <= Clock::duration::zero()) break;
      const timespec timeout = ToTimespec(left);
      siginfo_t info{};
      const int sig = sigtimedwait(&set, &info, &timeout);
      if (sig == SIGINT || sig == SIGTERM) break;
      Reap(false);
    }
    for (Child& c : children_) {
      if (c.pid > 0) {
        service::Log("up", "", c.name + " (pid " + std::to_string(c.pid) + ") did not stop: SIGKILL");
        kill(c.pid, SIGKILL);
      }
    }
    while (Running() > 0) {
      int status = 0;
      const pid_t pid = waitpid(-1, &status, 0);
      if (pid < 0 && errno != EINTR) break;
      for (Child& c : children_) {
        if (c.pid == pid) c.pid = 0;
      }
    }
    if (!opts_.pid_file.empty()) {
      std::error_code ec;
      fs::remove(opts_.pid_file, ec);
    }
  }

 private:
  std::size_t Running() const {
    return static_cast<std::size_t>(
        std::count_if(children_.begin(), children_.end(), [](const Child& c) { return c.pid > 0; }));
  }

  void Start(Child& c) {
    std::vector<std::string> argv{c.binary.string()};
    argv.insert(argv.end(), c.args.begin(), c.args.end());
    std::vector<char*> args;
    for (std::string& a : argv) args.push_back(a.data());
    args.push_back(nullptr);

    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    if (!opts_.log_dir.empty()) {
      const std::string log = (fs::path(opts_.log_dir) / (c.name + ".log")).string();
      posix_spawn_file_actions_addopen(&actions, 2, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    }
    posix_spawn_file_actions_adddup2(&actions, 2, 1);  // stdout to the same place: up's stdout is its own
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    // Its own process group: a Ctrl-C on the terminal reaches up alone, which stops the
    // children in order. Signals unblocked and at their defaults, as a service expects.
    sigset_t none, defaults = SupervisedSignals();
    sigemptyset(&none);
    posix_spawnattr_setsigmask(&attr, &none);
    posix_spawnattr_setsigdefault(&attr, &defaults);
    posix_spawnattr_setpgroup(&attr, 0);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
    pid_t pid = 0;
    const int rc = posix_spawn(&pid, args[0], &actions, &attr, args.data(), environ);
    posix_spawnattr_destroy(&attr);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) throw std::runtime_error("cannot start " + c.binary.string() + ": " + std::strerror(rc));
    c.pid = pid;
    c.started = Clock::now();
    service::Log("up", "", "started " + c.name + " (pid " + std::to_string(pid) + ")");
  }

  void Reap(bool restart) {
    for (;;) {
      int status = 0;
      const pid_t pid = waitpid(-1, &status, WNOHANG);
      if (pid <= 0) return;
      for (Child& c : children_) {
        if (c.pid != pid) continue;
        c.pid = 0;
        if (!restart) break;
        const double ran = std::chrono::duration<double>(Clock::now() - c.started).count();
        const RestartDecision d = c.restarts.OnExit(ran);
        std::ostringstream line;
        line << c.name << " exited with " << DescribeExit(status);
        if (d.restart) {
          line << "; restarting in " << d.delay << " s";
          c.restart_at = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(d.delay));
        } else {
          line << "; it crashed " << d.quick_crashes << " times in a row within " << RestartPolicy{}.quick_run
               << " s of starting: giving up on it";
          c.given_up = true;
        }
        service::Log("up", "", line.str());
        break;
      }
    }
  }

  // "<name> <pid>" per running child, replaced whole (written aside, then renamed).
  void WritePidFile() const {
    if (opts_.pid_file.empty()) return;
    const std::string tmp = opts_.pid_file + ".tmp";
    {
      std::ofstream out(tmp);
      for (const Child& c : children_) {
        if (c.pid > 0) out << c.name << " " << c.pid << "\n";
      }
      if (!out) throw std::runtime_error("--pid-file " + opts_.pid_file + ": cannot write " + tmp);
    }
    fs::rename(tmp, opts_.pid_file);
  }

  std::vector<Child> children_;
  const UpOptions& opts_;
};

}  // namespace

void RegisterUp(CLI::App& app) {
  auto opts = std::make_shared<UpOptions>();
  CLI::App* cmd = app.add_subcommand("up", "Start the pipeline's services on this machine and supervise them");
  cmd->footer(
      "Start the pipeline on this machine: the decomposer, candidates, ranker and N sim workers as child "
      "processes on the loopback DDS configuration (unless CYCLONEDDS_URI names another), restarted when they "
      "exit (with a back-off; given up after 5 quick crashes in a row); Ctrl-C or SIGTERM stops them all "
      "(SIGTERM, then SIGKILL after --grace). The services are dtgrasp-<name> in $DTGRASP_BIN_DIR, else next "
      "to this executable, else in the build tree.");
  cmd->add_option("--workers", opts->workers, "Simulation workers (0: one per core)")
      ->check(CLI::Range(0, 32))
      ->default_val(0);
  cmd->add_option("--results", opts->results, "The ranker's archive directory (DIR/<job>/grasps.json, grasps.pb)");
  cmd->add_option("--cache", opts->cache, "The decomposer's decomposition cache directory");
  cmd->add_option("--log-dir", opts->log_dir, "Write each child's stdout and stderr to DIR/<name>.log (default: "
                                              "up's stderr; their lines carry the service name)");
  cmd->add_option("--pid-file", opts->pid_file,
                  "Keep FILE listing the running children, one '<name> <pid>' line each (rewritten on every "
                  "restart, removed on exit)");
  cmd->add_option("--grace", opts->grace, "Seconds the children have to exit on SIGTERM before SIGKILL")
      ->check(CLI::Range(0.0, 600.0))
      ->default_val(5);
  cmd->add_option("--domain", opts->domain, "DDS domain id passed to every service (default: the configuration's)")
      ->check(CLI::Range(0, 230));
  cmd->callback([opts]() {
    const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
    const int workers = opts->workers > 0 ? opts->workers : static_cast<int>(std::min(cores, 32u));
    if (!opts->log_dir.empty()) fs::create_directories(opts->log_dir);
    // The children inherit CYCLONEDDS_URI from here.
    service::UseLoopbackConfigUnlessSet();
    std::vector<std::string> domain;
    if (opts->domain >= 0) domain = {"--domain", std::to_string(opts->domain)};
    const auto with = [&](std::vector<std::string> args) {
      args.insert(args.end(), domain.begin(), domain.end());
      return args;
    };
    std::vector<Child> children;
    const auto add = [&](const std::string& name, const std::string& service, std::vector<std::string> args) {
      Child c;
      c.name = name;
      c.binary = FindService(service);
      c.args = with(std::move(args));
      children.push_back(std::move(c));
    };
    add("decomposer", "decomposer", opts->cache.empty() ? std::vector<std::string>{}
                                                        : std::vector<std::string>{"--cache", opts->cache});
    add("candidates", "candidates", {});
    add("ranker", "ranker", opts->results.empty() ? std::vector<std::string>{}
                                                  : std::vector<std::string>{"--results", opts->results});
    for (int i = 1; i <= workers; ++i) add("sim-worker-" + std::to_string(i), "sim-worker", {});

    // Blocked before the first child: a signal or an exit is taken by Run, never lost.
    const sigset_t set = SupervisedSignals();
    sigset_t previous;
    pthread_sigmask(SIG_BLOCK, &set, &previous);
    Supervisor supervisor(std::move(children), *opts);
    supervisor.StartAll();
    std::cout << "dtgrasp up: decomposer, candidates, ranker, " << workers
              << (workers == 1 ? " sim worker" : " sim workers") << " on "
              << (opts->domain >= 0 ? "domain " + std::to_string(opts->domain) : std::string("the default domain"))
              << "; Ctrl-C stops them" << std::endl;
    const int sig = supervisor.Run();
    if (sig != 0) service::Log("up", "", std::string("stopping (") + sigabbrev_np(sig) + ")");
    supervisor.StopAll();
    pthread_sigmask(SIG_SETMASK, &previous, nullptr);
    if (sig == 0) throw std::runtime_error("every child was given up: see the log lines above");
    service::Log("up", "", "stopped");
  });
}

}  // namespace dtgrasp::cli
