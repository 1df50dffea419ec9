// The pipeline commands as a user runs them, on the loopback DDS configuration (ctest
// runs this binary through scripts/with-loopback-dds): clear errors with no pipeline
// running, and `dtgrasp up` + `dtgrasp submit --wait` giving plan's grasps, then every
// child of up gone after SIGTERM.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "archive.pb.h"
#include "archive/archive.h"
#include "fixture/fixture.h"
#include "fixture/run.h"

extern char** environ;

namespace dtgrasp {
namespace {

namespace fs = std::filesystem;
using testing::Quote;
using testing::RunCommand;
using testing::TempDir;

const std::string kCli = DTGRASP_CLI;

// A domain of this binary's own (another test binary running at the same time uses
// another), unless the run is in a private network namespace anyway.
int TestDomain() { return 1 + static_cast<int>(getpid() % 200); }

std::string Domain() { return " --domain " + std::to_string(TestDomain()); }

std::size_t Lines(const std::string& s) { return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n')); }

TEST(CliDdsTest, NoPipelineRunningGivesClearErrors) {
  ASSERT_NE(std::getenv("CYCLONEDDS_URI"), nullptr) << "run through scripts/with-loopback-dds (ctest does)";
  for (const char* sub : {"status", "result", "cancel"}) {
    const auto r = RunCommand(kCli + " " + sub + " no-such-job" + Domain());
    EXPECT_EQ(r.exit_code, 1) << sub << ": " << r.err;
    EXPECT_EQ(Lines(r.err), 1u) << sub << ": " << r.err;
    EXPECT_EQ(r.err.rfind("dtgrasp: error: no job 'no-such-job': no dtgrasp service answered within 2 s: is the "
                          "pipeline running (dtgrasp up)?",
                          0),
              0u)
        << sub << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << sub << ": " << r.out;
  }
  const auto status = RunCommand(kCli + " status" + Domain());
  EXPECT_EQ(status.exit_code, 0) << status.err;
  EXPECT_NE(status.out.find("no jobs"), std::string::npos) << status.out;
  const auto workers = RunCommand(kCli + " workers --json" + Domain());
  EXPECT_EQ(workers.exit_code, 0) << workers.err;
  EXPECT_EQ(workers.out, "[]\n");
  const auto monitor = RunCommand(kCli + " monitor --once" + Domain());
  EXPECT_EQ(monitor.exit_code, 0) << monitor.err;
  EXPECT_NE(monitor.out.find("no dtgrasp service seen"), std::string::npos) << monitor.out;

  TempDir dir;
  const fs::path mesh = dir / "box.stl";
  ASSERT_EQ(RunCommand(kCli + " make-object box -o " + Quote(mesh.string())).exit_code, 0);
  const auto submit = RunCommand(kCli + " submit " + Quote(mesh.string()) + " --timeout 1" + Domain());
  EXPECT_EQ(submit.exit_code, 1) << submit.err;
  EXPECT_EQ(submit.err, "dtgrasp: error: no dtgrasp decomposer answered within 1 s: is the pipeline running "
                        "(dtgrasp up)?\n");
  EXPECT_TRUE(submit.out.empty()) << submit.out;
}

// A dtgrasp command as a child (`up`, `submit --wait`): its stdout through a pipe (read
// line by line, blocking), its stderr in a log file. Stopped by PID when the test ends,
// also on failure, and so are the children it reported (up's).
class Spawned {
 public:
  Spawned(const std::vector<std::string>& argv, const fs::path& log) {
    int fds[2];
    if (pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed");
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[1], 1);  // fd 1 without O_CLOEXEC; the pipe's own fds close
    posix_spawn_file_actions_addopen(&actions, 2, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    std::vector<std::string> copy = argv;
    std::vector<char*> args;
    for (std::string& a : copy) args.push_back(a.data());
    args.push_back(nullptr);
    const int rc = posix_spawn(&pid_, args[0], &actions, nullptr, args.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    close(fds[1]);
    if (rc != 0) {
      close(fds[0]);
      pid_ = 0;
      throw std::runtime_error("cannot start " + argv[0] + ": " + std::strerror(rc));
    }
    out_ = fds[0];
  }
  ~Spawned() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      // Cleanup only: up gives its children --grace to stop, then kills them.
      for (int i = 0; i < 1000 && waitpid(pid_, &status_, WNOHANG) == 0; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      if (waitpid(pid_, &status_, WNOHANG) == 0) {
        kill(pid_, SIGKILL);
        waitpid(pid_, &status_, 0);
      }
    }
    for (pid_t child : children_) {
      if (kill(child, 0) == 0) kill(child, SIGKILL);  // orphaned if up did not stop them
    }
    if (out_ >= 0) close(out_);
  }
  Spawned(const Spawned&) = delete;
  Spawned& operator=(const Spawned&) = delete;

  /// The next line of up's stdout (without the newline); empty at end of file.
  std::string ReadLine() {
    std::string line;
    char c;
    while (read(out_, &c, 1) == 1) {
      if (c == '\n') return line;
      line += c;
    }
    return line;
  }
  void AddChildren(const std::vector<pid_t>& children) { children_ = children; }
  /// Sends `sig`, then waits for the process to exit; its wait status.
  int Stop(int sig) {
    kill(pid_, sig);
    waitpid(pid_, &status_, 0);
    pid_ = 0;
    return status_;
  }

 private:
  pid_t pid_ = 0;
  int status_ = -1;
  int out_ = -1;
  std::vector<pid_t> children_;
};

// "<name> <pid>" lines.
std::map<std::string, pid_t> ReadPidFile(const fs::path& file) {
  std::map<std::string, pid_t> pids;
  std::ifstream in(file);
  std::string name;
  pid_t pid;
  while (in >> name >> pid) pids[name] = pid;
  return pids;
}

// The rows of the grasp table (after its header), the line before the table, and
// refinement's line.
std::vector<std::string> GraspRows(const std::string& out) {
  std::vector<std::string> rows;
  std::istringstream in(out);
  bool table = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("rank  epsilon", 0) == 0) {
      table = true;
    } else if (line.find("distinct force-closure grasps") != std::string::npos ||
               line.rfind("refined the best", 0) == 0) {
      rows.push_back(line);
    } else if (table && line.rfind("wrote", 0) != 0) {
      rows.push_back(line);
    }
  }
  return rows;
}

std::string ReadFile(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(CliDdsTest, UpAndSubmitGivePlansGraspsAndUpStopsEveryChild) {
  ASSERT_NE(std::getenv("CYCLONEDDS_URI"), nullptr) << "run through scripts/with-loopback-dds (ctest does)";
  TempDir dir;
  const fs::path mesh = dir / "mug.stl", pid_file = dir / "up.pids", logs = dir / "logs";
  ASSERT_EQ(RunCommand(kCli + " make-object mug -o " + Quote(mesh.string())).exit_code, 0);
  // With refinement: its tasks go to the workers as one more round.
  const std::string options = " --leaves 3 --points 1000 --spacing 0.04 --mode full --top 5 --refine 3 --refine-sims 10";
  const auto plan = RunCommand(kCli + " plan " + Quote(mesh.string()) + options + " --no-cache -o " +
                               Quote((dir / "plan").string()));
  ASSERT_EQ(plan.exit_code, 0) << plan.err;
  const std::vector<std::string> plan_rows = GraspRows(plan.out);
  ASSERT_GE(plan_rows.size(), 3u) << plan.out;
  ASSERT_NE(plan.out.find("refined the best 3 distinct grasps"), std::string::npos) << plan.out;
  ASSERT_NE(plan.out.find("refined from"), std::string::npos) << "no refined grasp to compare:\n" << plan.out;

  Spawned up({kCli, "up", "--workers", "2", "--domain", std::to_string(TestDomain()), "--pid-file",
                pid_file.string(), "--log-dir", logs.string(), "--cache", (dir / "cache").string(), "--results",
                (dir / "results").string()},
               dir / "up.log");
  const std::string started = up.ReadLine();
  ASSERT_EQ(started, "dtgrasp up: decomposer, candidates, ranker, 2 sim workers on domain " +
                         std::to_string(TestDomain()) + "; Ctrl-C stops them")
      << ReadFile(dir / "up.log");
  const std::map<std::string, pid_t> pids = ReadPidFile(pid_file);
  std::vector<pid_t> children;
  for (const auto& [name, pid] : pids) children.push_back(pid);
  up.AddChildren(children);
  ASSERT_EQ(pids.size(), 5u) << ReadFile(pid_file);
  for (const char* name : {"decomposer", "candidates", "ranker", "sim-worker-1", "sim-worker-2"}) {
    EXPECT_EQ(pids.count(name), 1u) << name;
  }

  const fs::path out = dir / "submitted";
  const auto submit = RunCommand(kCli + " submit " + Quote(mesh.string()) + options + " --wait --timeout 600 -o " +
                                 Quote(out.string()) + Domain());
  ASSERT_EQ(submit.exit_code, 0) << submit.err << "\n" << ReadFile(dir / "up.log");
  const std::string job = submit.out.substr(0, submit.out.find('\n'));
  EXPECT_FALSE(job.empty());
  EXPECT_EQ(GraspRows(submit.out), plan_rows) << "plan:\n" << plan.out << "submit:\n" << submit.out;
  // The same files as plan -o: the same grasps, bit for bit.
  archive::GraspPlan planned, submitted;
  archive::FromJson(ReadFile(dir / "plan" / "grasps.json"), &planned);
  archive::FromJson(ReadFile(out / "grasps.json"), &submitted);
  ASSERT_EQ(submitted.grasps_size(), planned.grasps_size());
  for (int i = 0; i < planned.grasps_size(); ++i) {
    EXPECT_EQ(submitted.grasps(i).SerializeAsString(), planned.grasps(i).SerializeAsString()) << i;
  }
  EXPECT_EQ(submitted.tree().SerializeAsString(), planned.tree().SerializeAsString());
  EXPECT_EQ(submitted.input_hash(), planned.input_hash());
  EXPECT_TRUE(fs::exists(out / "grasps.pb"));
  EXPECT_TRUE(fs::exists(out / "scene.glb"));

  const auto status = RunCommand(kCli + " status " + job + Domain());
  EXPECT_EQ(status.exit_code, 0) << status.err;
  EXPECT_NE(status.out.find(" done"), std::string::npos) << status.out;
  const fs::path copied = dir / "result";
  const auto result = RunCommand(kCli + " result " + job + " -o " + Quote(copied.string()) + Domain());
  EXPECT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(GraspRows(result.out), plan_rows) << result.out;
  // The ranker's archive, copied: plan's grasps too.
  archive::GraspPlan ranked;
  archive::FromJson(ReadFile(copied / "grasps.json"), &ranked);
  ASSERT_EQ(ranked.grasps_size(), planned.grasps_size());
  for (int i = 0; i < planned.grasps_size(); ++i) {
    EXPECT_EQ(ranked.grasps(i).SerializeAsString(), planned.grasps(i).SerializeAsString()) << i;
  }
  const auto workers = RunCommand(kCli + " workers" + Domain());
  EXPECT_EQ(workers.exit_code, 0) << workers.err;
  EXPECT_EQ(Lines(workers.out), 3u) << workers.out;  // header and two workers
  const auto monitor = RunCommand(kCli + " monitor --once" + Domain());
  EXPECT_EQ(monitor.exit_code, 0) << monitor.err;
  EXPECT_NE(monitor.out.find("2 workers"), std::string::npos) << monitor.out;
  const auto cancel = RunCommand(kCli + " cancel " + job + Domain());
  EXPECT_EQ(cancel.exit_code, 1) << cancel.err;
  EXPECT_NE(cancel.err.find("is already done: nothing to cancel"), std::string::npos) << cancel.err;

  // A job followed with --wait: Ctrl-C stops the waiting, not the job, which cancel stops.
  Spawned waiting({kCli, "submit", mesh.string(), "--mode", "full", "--spacing", "0.008", "--wait", "--timeout",
                   "600", "--domain", std::to_string(TestDomain())},
                  dir / "waiting.log");
  const std::string big_job = waiting.ReadLine();  // printed once the decomposer accepted it
  ASSERT_FALSE(big_job.empty()) << ReadFile(dir / "waiting.log");
  const int waiting_status = waiting.Stop(SIGINT);
  EXPECT_TRUE(WIFEXITED(waiting_status) && WEXITSTATUS(waiting_status) == 130) << waiting_status;
  EXPECT_EQ(ReadFile(dir / "waiting.log"), "dtgrasp: stopped waiting; job " + big_job +
                                               " goes on in the pipeline: `dtgrasp status " + big_job +
                                               "` follows it, `dtgrasp cancel " + big_job + "` stops it\n");
  const auto cancelled = RunCommand(kCli + " cancel " + big_job + " --timeout 600" + Domain());
  EXPECT_EQ(cancelled.exit_code, 0) << cancelled.err;
  EXPECT_EQ(cancelled.out, "job " + big_job + " cancelled: cancelled: requested with dtgrasp cancel\n");
  const auto after = RunCommand(kCli + " status " + big_job + " --json" + Domain());
  EXPECT_NE(after.out.find("\"state\":\"cancelled\""), std::string::npos) << after.out;

  const int up_status = up.Stop(SIGTERM);
  EXPECT_TRUE(WIFEXITED(up_status) && WEXITSTATUS(up_status) == 0) << up_status << "\n" << ReadFile(dir / "up.log");
  for (const auto& [name, pid] : pids) {
    EXPECT_EQ(kill(pid, 0), -1) << name << " (pid " << pid << ") is still there";
    EXPECT_EQ(errno, ESRCH) << name;
  }
  EXPECT_FALSE(fs::exists(pid_file));
}

}  // namespace
}  // namespace dtgrasp
