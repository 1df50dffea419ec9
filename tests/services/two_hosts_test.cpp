// The pipeline beyond one host: two network namespaces ("hosts") joined by a veth pair,
// each with its own address on a private /24 and no other interface but lo. Host A runs
// the decomposer, candidates, ranker, one sim worker and the client (this process);
// host B runs two sim workers. Every process uses config/cyclonedds-network.xml, the
// configuration for real networks, with DTGRASP_DDS_INTERFACE naming its veth only and
// DTGRASP_DDS_PEERS both addresses: unicast discovery, no multicast, nothing else.
//
// While a job is simulating, with B's workers producing results, B's link goes down:
// the candidates service loses their liveliness and gives their batches to A's worker,
// so the job goes on; the link comes up: B's workers rejoin and take new work. The
// job's GraspSet must equal planner::Plan's in this process, statistics included, so
// nothing a lost worker sent late is counted twice.
//
// Needs root (ip netns, veth); skipped otherwise. Namespaces are named
// dtgrasp-test-<pid>-a/-b and deleted at the end, also on failure.

#include <fcntl.h>
#include <sched.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "pipeline.h"

namespace dtgrasp::testing {
namespace {

// A private /24 no interface of the development machine uses; it exists only inside
// the two namespaces, which have no route anywhere else.
constexpr const char* kAddressA = "10.213.7.1";
constexpr const char* kAddressB = "10.213.7.2";
constexpr const char* kPrefixLength = "/24";
constexpr auto kStepTimeout = 120s;  // a hang becomes a failure

std::string IpBinary() {
  for (const char* p : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"}) {
    if (::access(p, X_OK) == 0) return p;
  }
  return "";
}

std::size_t Count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + what.size())) ++n;
  return n;
}

// The two namespaces and the veth pair between them; deleted with the object.
class TwoHosts {
 public:
  struct Host {
    std::string netns, interface, address;
  };

  explicit TwoHosts(const TempDir& dir) : dir_(dir), ip_(IpBinary()) {
    const std::string prefix = "dtgrasp-test-" + std::to_string(getpid()) + "-";
    a_ = {prefix + "a", "veth-dtg-a", kAddressA};
    b_ = {prefix + "b", "veth-dtg-b", kAddressB};
  }
  ~TwoHosts() {
    for (const std::string& ns : created_) Ip({"netns", "del", ns});
  }
  TwoHosts(const TwoHosts&) = delete;
  TwoHosts& operator=(const TwoHosts&) = delete;

  /// Creates both hosts; nullopt, or what failed.
  std::optional<std::string> Create() {
    if (ip_.empty()) return "no ip binary (iproute2)";
    for (const Host* h : {&a_, &b_}) {
      if (const auto e = Ip({"netns", "add", h->netns})) return e;
      created_.push_back(h->netns);
      if (const auto e = Ip({"-n", h->netns, "link", "set", "dev", "lo", "up"})) return e;
    }
    if (const auto e = Ip({"-n", a_.netns, "link", "add", a_.interface, "type", "veth", "peer", "name", b_.interface,
                           "netns", b_.netns})) {
      return e;
    }
    for (const Host* h : {&a_, &b_}) {
      if (const auto e = Ip({"-n", h->netns, "addr", "add", h->address + kPrefixLength, "dev", h->interface})) return e;
      if (const auto e = Ip({"-n", h->netns, "link", "set", "dev", h->interface, "up"})) return e;
    }
    return std::nullopt;
  }

  /// Sets host B's end of the link down or up.
  std::optional<std::string> SetLinkB(bool up) {
    return Ip({"-n", b_.netns, "link", "set", "dev", b_.interface, up ? "up" : "down"});
  }

  const Host& a() const { return a_; }
  const Host& b() const { return b_; }

  /// What runs a command on `host` with the network configuration: env, then ip netns
  /// exec (both exec the command, so its PID is the service's).
  std::vector<std::string> Prefix(const Host& host) const {
    return {"/usr/bin/env",
            "CYCLONEDDS_URI=file://" + NetworkConfig(),
            "DTGRASP_DDS_INTERFACE=" + host.interface,
            std::string("DTGRASP_DDS_PEERS=") + kAddressA + "," + kAddressB,
            ip_,
            "netns",
            "exec",
            host.netns};
  }

  static std::string NetworkConfig() { return std::string(DTGRASP_SOURCE_DIR) + "/config/cyclonedds-network.xml"; }

 private:
  std::optional<std::string> Ip(std::vector<std::string> args) {
    args.insert(args.begin(), ip_);
    std::string command;
    for (const std::string& a : args) command += (command.empty() ? "" : " ") + a;
    const auto log = dir_ / "ip.log";
    Process p(args, log);
    if (p.Wait() == 0) return std::nullopt;
    return "`" + command + "` failed: " + p.LogText();
  }

  const TempDir& dir_;
  std::string ip_;
  Host a_, b_;
  std::vector<std::string> created_;
};

// This thread (and the threads it starts, Cyclone's) in a named network namespace until
// the object goes.
class InNetns {
 public:
  explicit InNetns(const std::string& name) {
    original_ = ::open("/proc/thread-self/ns/net", O_RDONLY | O_CLOEXEC);
    const int fd = ::open(("/run/netns/" + name).c_str(), O_RDONLY | O_CLOEXEC);
    const bool ok = original_ >= 0 && fd >= 0 && ::setns(fd, CLONE_NEWNET) == 0;
    if (fd >= 0) ::close(fd);
    if (!ok) throw std::runtime_error("cannot enter network namespace " + name);
  }
  ~InNetns() {
    if (original_ >= 0) {
      ::setns(original_, CLONE_NEWNET);
      ::close(original_);
    }
  }
  InNetns(const InNetns&) = delete;
  InNetns& operator=(const InNetns&) = delete;

 private:
  int original_ = -1;
};

class TwoHostsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::geteuid() != 0) GTEST_SKIP() << "needs root: it creates network namespaces and a veth pair";
    hosts_ = std::make_unique<TwoHosts>(dir_);
    if (const auto failure = hosts_->Create()) GTEST_SKIP() << "cannot create the two hosts: " << *failure;
    // The client (this process) is on host A, with A's configuration. No thread of ours
    // runs yet, so setenv is safe.
    ::setenv("CYCLONEDDS_URI", ("file://" + TwoHosts::NetworkConfig()).c_str(), 1);
    ::setenv("DTGRASP_DDS_INTERFACE", hosts_->a().interface.c_str(), 1);
    ::setenv("DTGRASP_DDS_PEERS", (std::string(kAddressA) + "," + kAddressB).c_str(), 1);
    in_a_ = std::make_unique<InNetns>(hosts_->a().netns);
    system_ = std::make_unique<System>(domain_, dir_, hosts_->Prefix(hosts_->a()));
    system_->AddWorker("a1");
    for (const char* id : {"b1", "b2"}) system_->AddWorker(id, hosts_->Prefix(hosts_->b()));
    client_ = std::make_unique<Client>(domain_);
  }
  void TearDown() override {
    if (HasFailure() && system_) std::cerr << system_->Logs();
    client_.reset();
    system_.reset();  // stops every process it started
    in_a_.reset();
    hosts_.reset();  // deletes the namespaces (and the veth pair with them)
  }

  void Outage(std::chrono::seconds hold);
  std::string CandidatesLog() { return system_->Service("candidates").LogText(); }
  // The candidates log has a line "<before_id><worker><after_id>" for each of B's
  // workers that it did not have in `before` (an earlier copy of it).
  bool LoggedForBothB(const std::string& before, const std::string& before_id, const std::string& after_id) {
    const std::string log = CandidatesLog();
    for (const char* worker : {"b1", "b2"}) {
      const std::string line = before_id + worker + after_id;
      if (Count(log, line) <= Count(before, line)) return false;
    }
    return true;
  }

  // Waits for `done` (polled while the client's waitset runs), or fails after kStepTimeout.
  template <typename Done>
  ::testing::AssertionResult WaitFor(const std::string& what, Done done) {
    const auto until = Clock::now() + kStepTimeout;
    while (!done()) {
      if (Clock::now() >= until) return ::testing::AssertionFailure() << "timed out waiting for " << what;
      std::this_thread::sleep_for(50ms);
    }
    return ::testing::AssertionSuccess();
  }

  std::uint64_t Done(const std::string& worker) {
    const auto counts = client_->WorkerCounts();
    const auto it = counts.find(worker);
    return it == counts.end() ? 0 : it->second;
  }

  const int domain_ = TestDomain();
  TempDir dir_;
  std::unique_ptr<TwoHosts> hosts_;
  std::unique_ptr<InNetns> in_a_;
  std::unique_ptr<System> system_;
  std::unique_ptr<Client> client_;
};

// The scenario; the link stays down `hold` after B's workers are lost.
void TwoHostsTest::Outage(std::chrono::seconds hold) {
  const std::string object = "mug";
  planner::PlannerConfig config = Config(planner::Mode::kFull);
  config.candidates.spacing = 0.008;  // about 10 times the default's 700 candidates: a job of several seconds
  const std::string id = "two-hosts";
  client_->Submit(MakeJob(id, object, config));

  // Simulating, with results from both of B's workers.
  ASSERT_TRUE(WaitFor("B's workers to simulate", [&] {
    const auto s = client_->Status(id);
    return s && s->state == messages::JobState::kSimulating && Done("b1") > 0 && Done("b2") > 0;
  })) << CandidatesLog();
  const std::uint64_t a1_before = Done("a1");

  const std::string before_down = CandidatesLog();
  ASSERT_FALSE(hosts_->SetLinkB(false));
  const auto t_down = Clock::now();
  ASSERT_TRUE(WaitFor("the candidates service to lose B's workers",
                      [&] { return LoggedForBothB(before_down, "worker lost: ", ""); }))
      << CandidatesLog();
  const std::uint64_t b1_down = Done("b1"), b2_down = Done("b2");
  // The job goes on with A's worker alone (unless it had finished already).
  ASSERT_TRUE(WaitFor("A's worker to go on", [&] {
    const auto s = client_->Status(id);
    return Done("a1") > a1_before || (s && s->state != messages::JobState::kSimulating);
  })) << CandidatesLog();
  const bool finished_during_outage = client_->Status(id)->state != messages::JobState::kSimulating;
  std::cout << "[          ] link down, B's workers lost after "
            << std::chrono::duration<double>(Clock::now() - t_down).count() << " s\n";
  std::this_thread::sleep_for(hold);

  const std::string before_up = CandidatesLog();
  ASSERT_FALSE(hosts_->SetLinkB(true));
  const auto t_up = Clock::now();
  ASSERT_TRUE(WaitFor("B's workers to join again", [&] { return LoggedForBothB(before_up, "worker ", " joined"); }))
      << CandidatesLog();
  std::cout << "[          ] link up, B's workers joined again after "
            << std::chrono::duration<double>(Clock::now() - t_up).count() << " s\n";

  std::string failure;
  const auto set = client_->Wait(id, &failure);
  ASSERT_TRUE(set) << failure;
  ExpectEqualsPlan(*set, object, config);
  // Batches were taken back from B's workers and given to another worker.
  EXPECT_GE(Count(CandidatesLog(), " reassigned to "), 1u) << CandidatesLog();

  // B's workers take new work after rejoining: in the rest of the first job or, when it
  // ended first, in a second one.
  const auto took_new_work = [&] { return Done("b1") > b1_down && Done("b2") > b2_down; };
  if (!took_new_work()) {
    std::cout << "[          ] the first job ended " << (finished_during_outage ? "during" : "after")
              << " the outage before B's workers took new work: a second job\n";
    const planner::PlannerConfig second = Config(planner::Mode::kFull);
    client_->Submit(MakeJob(id + "-2", object, second));
    const auto set2 = client_->Wait(id + "-2", &failure);
    ASSERT_TRUE(set2) << failure;
    ExpectEqualsPlan(*set2, object, second);
  }
  ASSERT_TRUE(WaitFor("B's workers to report new work", took_new_work)) << CandidatesLog();
}

// Up again as soon as B's workers are lost: their liveliness comes back, Cyclone's
// participants never expired.
TEST_F(TwoHostsTest, WorkersOnTheOtherHostAreLostWhenItsLinkGoesDownAndRejoinWhenItComesUp) {
  Outage(std::chrono::seconds(0));
}

// Down longer than Cyclone's participant lease (10 s): each side forgets the other's
// participants, and they must discover each other again (unicast, from the peers and
// the addresses each has heard from) once the link is up.
TEST_F(TwoHostsTest, WorkersOnTheOtherHostRejoinAfterAnOutageLongerThanTheParticipantLease) {
  Outage(std::chrono::seconds(12));
}

}  // namespace
}  // namespace dtgrasp::testing
