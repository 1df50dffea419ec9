#include "supervise.h"

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace dtgrasp::cli {

RestartDecision RestartTracker::OnExit(double run_seconds) {
  quick_crashes_ = run_seconds < policy_.quick_run ? quick_crashes_ + 1 : 0;
  RestartDecision d;
  d.quick_crashes = quick_crashes_;
  d.restart = quick_crashes_ < policy_.max_quick_crashes;
  d.delay = quick_crashes_ == 0 ? policy_.first_delay
                                : std::min(policy_.max_delay, policy_.first_delay * std::pow(2.0, quick_crashes_ - 1));
  return d;
}

std::string DescribeExit(int wait_status) {
  if (WIFEXITED(wait_status)) return "status " + std::to_string(WEXITSTATUS(wait_status));
  if (WIFSIGNALED(wait_status)) {
    const int sig = WTERMSIG(wait_status);
    const char* name = sigabbrev_np(sig);
    return "status " + std::to_string(sig) + " (signal " + (name != nullptr ? name : std::to_string(sig)) + ")";
  }
  return "status " + std::to_string(wait_status);
}

}  // namespace dtgrasp::cli
