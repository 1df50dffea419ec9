#pragma once
// What every dtgrasp service does the same way: stop cleanly on SIGINT/SIGTERM (waking
// its waitset, never from a signal handler), log one line per event with the job id,
// read the time as the messages carry it, and turn any error at the top into one line
// and exit code 1.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "transport/waitset.h"

namespace dtgrasp::service {

/// Blocks SIGINT and SIGTERM in the process and waits for them on a thread of its own
/// (sigwait), so no Cyclone call ever runs in a signal handler. Make it first in main,
/// before the participant: threads started later (Cyclone's) inherit the blocked mask.
/// One per process.
class StopSignal {
 public:
  StopSignal();
  ~StopSignal();
  StopSignal(const StopSignal&) = delete;
  StopSignal& operator=(const StopSignal&) = delete;

  /// Triggers `guard` on a signal (at once if one came already). `guard` must outlive
  /// the StopSignal or be detached by Attach(nullptr).
  void Attach(transport::GuardCondition* guard);
  /// A signal came: the service should stop.
  bool requested() const { return requested_.load(); }
  /// The signal's number (0 before one came).
  int signal() const { return signal_.load(); }

 private:
  void Wait();

  std::atomic<bool> requested_{false};
  std::atomic<int> signal_{0};
  std::atomic<bool> closing_{false};
  std::atomic<transport::GuardCondition*> guard_{nullptr};
  std::thread thread_;
};

/// The Cyclone DDS configuration every dtgrasp process uses: the one CYCLONEDDS_URI
/// names, or, when it is unset, dtgrasp's loopback-only configuration
/// (cyclonedds-local.xml: interface lo, no multicast, peers on 127.0.0.1), which this
/// sets CYCLONEDDS_URI to, so that no dtgrasp process ever falls back on Cyclone's default
/// (multicast on every interface). The file is found in $DTGRASP_CONFIG_DIR, else next to
/// the executable where `cmake --install` puts it (bin/../share/dtgrasp/config), else in
/// the source tree. Call before creating the participant. Returns the URI in force.
/// Throws std::runtime_error when CYCLONEDDS_URI is unset and no such file is found.
std::string UseLoopbackConfigUnlessSet();

/// Resolves a host name to its IPv4 addresses (dotted quads, each once, in the
/// resolver's order); none when it does not resolve.
using Resolver = std::function<std::vector<std::string>(const std::string& host)>;
std::vector<std::string> ResolveIPv4(const std::string& host);

/// `uri` followed by a Cyclone configuration fragment with every address that the
/// comma-separated host `names` resolve to as a unicast discovery peer (Cyclone adds the
/// Peer elements of every part of a CYCLONEDDS_URI list to one peer list). `uri` itself
/// when no name resolves. A name that resolves to nothing is reported in `unresolved`.
///
/// Why: Cyclone resolves a Peer host name once, at start, to its FIRST address only, and
/// a scaled compose service (sim-worker with N replicas) is one name for N addresses.
std::string WithPeersResolved(const std::string& uri, const std::string& names, const Resolver& resolve,
                              std::vector<std::string>* unresolved = nullptr);

/// The configuration every dtgrasp process joins DDS with: UseLoopbackConfigUnlessSet(),
/// then, when DTGRASP_DDS_PEER_HOSTS names hosts (comma-separated; compose.yaml sets it to
/// its scaled service), every IPv4 address they resolve to now added as peers
/// (WithPeersResolved), which CYCLONEDDS_URI is set to. A name that does not resolve is
/// logged and skipped. Call before creating the participant; returns the URI in force.
std::string ConfigureDds(std::string_view process);

/// What every service's main runs around its work: the DDS configuration
/// (ConfigureDds), the participant, one waitset that a guard condition
/// triggered by `stop` also wakes, and the "started" and "stopping" log lines.
class Loop {
 public:
  /// Joins `domain` (< 0: the configuration's default). Throws transport::DdsError,
  /// std::runtime_error (no configuration).
  Loop(std::string_view service, StopSignal& stop, int domain);
  /// Detaches the guard from `stop`; logs "stopping on signal N" when a signal came.
  ~Loop();
  Loop(const Loop&) = delete;
  Loop& operator=(const Loop&) = delete;

  const transport::Participant& participant() const { return participant_; }
  /// Attach the service's readers here.
  transport::Waitset& waitset() { return waitset_; }
  /// Logs "started (<configuration URI>)" followed by `what`.
  void Started(const std::string& what = "");
  /// Waits until a reader has data, `timeout` passes or a stop is requested; false once a
  /// stop is requested (then the service ends its loop).
  bool Wait(std::chrono::nanoseconds timeout);

 private:
  std::string service_;
  StopSignal& stop_;
  std::string uri_;
  transport::Participant participant_;
  transport::GuardCondition guard_;
  transport::Waitset waitset_;
};

/// Microseconds since the Unix epoch (UTC), as the messages' stamp_us.
std::int64_t NowMicros();

/// One line on stderr: "<UTC time> <service> [job=<job>] <message>".
void Log(std::string_view service, std::string_view job, std::string_view message);

/// Runs `body` and returns its exit code; an exception escaping it is logged as
/// "<service> error: <what>" and gives exit code 1.
int Run(std::string_view service, const std::function<int()>& body);

}  // namespace dtgrasp::service
