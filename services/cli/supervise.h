#pragma once
// `dtgrasp up`'s decisions, without processes: when a child that exited is restarted, and
// how its exit is described. Tested without processes (tests/cli/views_test.cpp).

#include <string>

namespace dtgrasp::cli {

/// When a child that exited unexpectedly is started again. A run shorter than
/// `quick_run` seconds is a quick crash; each quick crash in a row doubles the delay
/// before the restart, from `first_delay` up to `max_delay` seconds; after
/// `max_quick_crashes` in a row the child is given up. A longer run starts the count
/// afresh.
struct RestartPolicy {
  double quick_run = 10.0;
  double first_delay = 0.5;
  double max_delay = 30.0;
  int max_quick_crashes = 5;
};

struct RestartDecision {
  bool restart = true;
  double delay = 0.0;    ///< seconds to wait before restarting
  int quick_crashes = 0;  ///< quick crashes in a row, this exit included
};

/// One child's restart state.
class RestartTracker {
 public:
  explicit RestartTracker(RestartPolicy policy = {}) : policy_(policy) {}
  /// The child exited after running `run_seconds`.
  RestartDecision OnExit(double run_seconds);

 private:
  RestartPolicy policy_;
  int quick_crashes_ = 0;
};

/// A waitpid status in words: "status 3" (exited with code 3), "status 9 (signal KILL)"
/// (killed by signal 9), for "ranker exited with status 9 (signal KILL)".
std::string DescribeExit(int wait_status);

}  // namespace dtgrasp::cli
