// The distributed pipeline as real processes on the loopback configuration (run through
// scripts/with-loopback-dds: a private network namespace when root): decomposer,
// candidates, ranker and sim workers started from the build tree, a client in this
// process publishing JobRequests and reading GraspSets. The GraspSet must equal
// planner::Plan's result in this process, bit for bit, whatever the workers do.

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "archive.pb.h"
#include "archive/archive.h"
#include "fixture/grasp_set.h"
#include "environment/scene.h"
#include "environment/voxelise.h"
#include "pipeline.h"

namespace dtgrasp::testing {
namespace {

class PipelineProcessesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    service::UseLoopbackConfigUnlessSet();
    system_ = std::make_unique<System>(domain_, dir_);
    client_ = std::make_unique<Client>(domain_);
  }
  void TearDown() override {
    if (HasFailure()) std::cerr << system_->Logs();
    client_.reset();
    system_.reset();  // stops every process it started
  }

  const int domain_ = TestDomain();
  TempDir dir_;
  std::unique_ptr<System> system_;
  std::unique_ptr<Client> client_;
};

TEST_F(PipelineProcessesTest, GraspSetEqualsPlanWithOneTwoAndThreeWorkers) {
  const std::vector<std::string> objects = {"mug", "l_bracket", "cylinder"};
  const std::vector<planner::Mode> modes = {planner::Mode::kGreedy, planner::Mode::kFull};
  for (int workers = 1; workers <= 3; ++workers) {
    // w2 simulates its batches on two threads.
    system_->AddWorker("w" + std::to_string(workers), system_->prefix(),
                       workers == 2 ? std::vector<std::string>{"--threads", "2"} : std::vector<std::string>{});
    for (const std::string& object : objects) {
      for (planner::Mode mode : modes) {
        const std::string id = object + "-" + planner::ModeString(mode, 0) + "-" + std::to_string(workers);
        SCOPED_TRACE(id);
        const planner::PlannerConfig config = Config(mode);
        client_->Submit(MakeJob(id, object, config));
        std::string failure;
        const auto set = client_->Wait(id, &failure);
        ASSERT_TRUE(set) << failure;
        ExpectEqualsPlan(*set, object, config);
      }
    }
    // Refinement: its tasks go to the workers as one more round, one task a batch.
    const std::string id = "mug-refine-" + std::to_string(workers);
    SCOPED_TRACE(id);
    planner::PlannerConfig config = Config(planner::Mode::kFull);
    config.refine.top = 4;
    config.refine.per_grasp = 15;
    client_->Submit(MakeJob(id, "mug", config));
    std::string failure;
    const auto set = client_->Wait(id, &failure);
    ASSERT_TRUE(set) << failure;
    EXPECT_EQ(set->stats.refined, 4u);
    EXPECT_GT(set->stats.refined_improved, 0u);
    ExpectEqualsPlan(*set, "mug", config);
  }
  // A budget that leaves refinement no simulation: its one task goes out and comes back
  // all the same (its refinement is the start).
  planner::PlannerConfig tiny = Config(planner::Mode::kFull);
  tiny.top = 10;
  tiny.max_simulations = 3;
  tiny.refine.top = 8;
  client_->Submit(MakeJob("mug-tiny-budget-refine", "mug", tiny));
  std::string failure;
  const auto set = client_->Wait("mug-tiny-budget-refine", &failure);
  ASSERT_TRUE(set) << failure;
  EXPECT_EQ(set->stats.refined, 1u);
  EXPECT_EQ(set->stats.refinement_simulations, 0u);
  ExpectEqualsPlan(*set, "mug", tiny);
  // Every worker took work.
  const auto counts = client_->WorkerCounts();
  for (int w = 1; w <= 3; ++w) {
    const auto it = counts.find("w" + std::to_string(w));
    ASSERT_NE(it, counts.end()) << "w" << w;
    EXPECT_GT(it->second, 0u) << "w" << w;
  }
}

// Waits until the job's status shows at least `simulated` results in; false on timeout
// or when it finished first.
bool WaitForProgress(Client& client, const std::string& id, std::size_t simulated,
                     std::chrono::seconds timeout = 120s) {
  const auto until = Clock::now() + timeout;
  while (Clock::now() < until) {
    if (const auto s = client.Status(id)) {
      if (s->state == messages::JobState::kSimulating && s->candidates_simulated >= simulated) return true;
      if (s->state >= messages::JobState::kRanking) return false;
    }
    std::this_thread::sleep_for(50ms);
  }
  return false;
}

// A job long enough (several seconds on two workers) to be hit mid-way.
planner::PlannerConfig LongConfig() {
  planner::PlannerConfig c = Config(planner::Mode::kFull);
  c.candidates.spacing = 0.012;
  return c;
}

TEST_F(PipelineProcessesTest, KilledStoppedAndLateWorkersLeaveTheResultUnchanged) {
  Process& w1 = system_->AddWorker("w1");
  Process& w2 = system_->AddWorker("w2");
  const planner::PlannerConfig config = LongConfig();
  const std::string id = "mug-faults";
  client_->Submit(MakeJob(id, "mug", config));
  ASSERT_TRUE(WaitForProgress(*client_, id, 300)) << "the job never got going";
  w1.Kill();  // kill -9 mid-job: its batches in hand are lost
  system_->AddWorker("w3");  // starts after the job began
  w2.Signal(SIGSTOP);  // frozen past its lease (1 s), the worker timeout (3 s) and its deadlines
  std::this_thread::sleep_for(7s);
  w2.Signal(SIGCONT);  // comes back and answers its old batches late: duplicates
  std::string failure;
  const auto set = client_->Wait(id, &failure);
  ASSERT_TRUE(set) << failure;
  ExpectEqualsPlan(*set, "mug", config);
  const auto counts = client_->WorkerCounts();
  ASSERT_EQ(counts.count("w3"), 1u);
  EXPECT_GT(counts.at("w3"), 0u) << "the late worker took no work";
  const std::string log = system_->Service("candidates").LogText();
  EXPECT_NE(log.find("reassigned"), std::string::npos) << "no batch was reassigned";
}

// The same with refinement after the rounds: a replay or a restart plans the rounds and
// the refinement round again.
planner::PlannerConfig LongRefinedConfig() {
  planner::PlannerConfig c = LongConfig();
  c.refine.top = 5;
  c.refine.per_grasp = 20;
  return c;
}

TEST_F(PipelineProcessesTest, CandidatesAndDecomposerKilledAndRestartedMidJobLeaveTheResultUnchanged) {
  system_->AddWorker("w1");
  system_->AddWorker("w2");
  const planner::PlannerConfig config = LongRefinedConfig();
  const std::string id = "mug-restarts";
  client_->Submit(MakeJob(id, "mug", config));
  ASSERT_TRUE(WaitForProgress(*client_, id, 300)) << "the job never got going";
  system_->Service("candidates").Restart();  // kill -9, then a fresh process: the plan starts over
  system_->Service("decomposer").Restart();
  std::string failure;
  const auto set = client_->Wait(id, &failure);
  ASSERT_TRUE(set) << failure;
  ExpectEqualsPlan(*set, "mug", config);
}

TEST_F(PipelineProcessesTest, RankerKilledMidJobAsksAReplayAndTheResultIsUnchanged) {
  system_->AddWorker("w1");
  system_->AddWorker("w2");
  const planner::PlannerConfig config = LongRefinedConfig();
  const std::string id = "mug-ranker";
  client_->Submit(MakeJob(id, "mug", config));
  ASSERT_TRUE(WaitForProgress(*client_, id, 300)) << "the job never got going";
  system_->Service("ranker").Restart();  // kill -9: the results it had are lost
  std::string failure;
  const auto set = client_->Wait(id, &failure);
  ASSERT_TRUE(set) << failure;
  ExpectEqualsPlan(*set, "mug", config);
  EXPECT_NE(system_->Service("ranker").LogText().find("asked a replay"), std::string::npos);
  EXPECT_NE(system_->Service("candidates").LogText().find("replaying from round 1"), std::string::npos);
}

// Waits until `process`'s log contains `text`; false on timeout.
bool WaitForLog(const Process& process, const std::string& text, std::chrono::seconds timeout = 120s) {
  const auto until = Clock::now() + timeout;
  while (process.LogText().find(text) == std::string::npos) {
    if (Clock::now() >= until) return false;
    std::this_thread::sleep_for(100ms);
  }
  return true;
}

std::size_t Count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

// Waits for the job's JobStatus DONE; nullopt on timeout.
std::optional<messages::JobStatus> WaitForDone(Client& client, const std::string& id,
                                               std::chrono::seconds timeout = 120s) {
  const auto until = Clock::now() + timeout;
  while (Clock::now() < until) {
    if (const auto s = client.Status(id); s && s->state == messages::JobState::kDone) return s;
    std::this_thread::sleep_for(50ms);
  }
  return std::nullopt;
}

// A greedy job on the box, submitted now, ends with planner::Plan's grasps.
void ExpectABoxJobPlans(Client& client, const std::string& id) {
  const planner::PlannerConfig config = Config(planner::Mode::kGreedy);
  client.Submit(MakeJob(id, "box", config));
  std::string failure;
  const auto set = client.Wait(id, &failure);
  ASSERT_TRUE(set) << failure;
  ExpectEqualsPlan(*set, "box", config);
}

TEST_F(PipelineProcessesTest, ARestartedRankerRepublishesWhatItFinishedAndDoesNotPlanItAgain) {
  system_->AddWorker("w1");
  const planner::PlannerConfig config = Config(planner::Mode::kGreedy);
  const std::string id = "box-finished";
  client_->Submit(MakeJob(id, "box", config));
  std::string failure;
  const auto original = client_->Wait(id, &failure);
  ASSERT_TRUE(original) << failure;
  const auto original_status = WaitForDone(*client_, id);
  ASSERT_TRUE(original_status);
  Process& ranker = system_->Service("ranker");
  // The ranker logs "done" just after it publishes the status: wait for the line, or the
  // kill can come between the two and the count below would miss it.
  ASSERT_TRUE(WaitForLog(ranker, "job=" + id + " done: ")) << ranker.LogText();
  ranker.Restart();  // kill -9: the GraspSet it published is gone with its writer
  Client late(domain_);  // a fresh participant that joins after the restart
  const auto set = late.Wait(id, &failure);
  ASSERT_TRUE(set) << failure;
  testing::ExpectBitwiseEqual(*set, *original);
  ExpectEqualsPlan(*set, "box", config);
  EXPECT_GT(set->stamp_us, original->stamp_us);
  const auto status = WaitForDone(late, id);
  ASSERT_TRUE(status) << "no JobStatus DONE republished";
  testing::ExpectEqualDone(*status, *original_status);
  // The request, still published by the submitter, reaches the restarted ranker, which
  // takes the job as finished: it is not planned again (no replay, one "done").
  ASSERT_TRUE(WaitForLog(ranker, "job=" + id + " request ignored: the job is finished")) << ranker.LogText();
  const std::string log = ranker.LogText();
  EXPECT_EQ(Count(log, "job=" + id + " done: "), 1u) << log;
  EXPECT_EQ(Count(log, "job=" + id + " republished: "), 1u) << log;
  EXPECT_EQ(log.find("asked a replay"), std::string::npos) << log;
  EXPECT_EQ(system_->Service("candidates").LogText().find("replaying"), std::string::npos);
}

TEST_F(PipelineProcessesTest, ARestartedRankerSkipsDamagedAndForeignArchivesAndGoesOn) {
  const std::filesystem::path results = dir_ / "results";
  std::filesystem::create_directories(results / "no-archive");
  std::filesystem::create_directories(results / "garbage");
  std::ofstream(results / "garbage" / "grasps.pb") << "not a GraspPlan";
  std::filesystem::create_directories(results / "foreign");
  archive::GraspPlan other;
  other.set_job_id("someone-else");
  archive::WriteBinary(results / "foreign" / "grasps.pb", other);
  Process& ranker = system_->Service("ranker");
  ranker.Restart();
  for (const char* job : {"no-archive", "garbage", "foreign"}) {
    EXPECT_TRUE(WaitForLog(ranker, std::string("job=") + job + " not republished: ")) << ranker.LogText();
  }
  const std::string log = ranker.LogText();
  EXPECT_NE(log.find("job=foreign not republished: " + (results / "foreign").string() +
                     ": the archive of job 'someone-else'"),
            std::string::npos)
      << log;
  system_->AddWorker("w1");
  ExpectABoxJobPlans(*client_, "after-damage");
  EXPECT_TRUE(ranker.running());
}

// A request built as any DDS application could, with one thing wrong.
struct BadRequest {
  std::string name;
  std::function<void(messages::Job&)> spoil;
  std::string expected;  // in the FAILED message
};

TEST_F(PipelineProcessesTest, BadRequestsFailNamingTheFieldAndTheNextJobSucceeds) {
  system_->AddWorker("w1");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<BadRequest> bad = {
      {"nan", [&](messages::Job& j) { j.mesh.vertices[3].y() = nan; }, "JobRequest.mesh.vertices"},
      {"huge", [](messages::Job& j) { j.mesh.vertices[0].x() = 1e9; }, "JobRequest.mesh.vertices"},
      {"index", [](messages::Job& j) { j.mesh.triangles[2][1] = 1u << 30; }, "JobRequest.mesh.triangles"},
      {"empty", [](messages::Job& j) { j.mesh.triangles.clear(); }, "triangle"},
      {"hand", [](messages::Job& j) { j.hand = "no-such-hand"; }, "JobRequest.hand"},
      {"leaves", [](messages::Job& j) { j.config.decomposition.leaves = 0; }, "leaves"},
      {"threshold", [](messages::Job& j) { j.config.threshold = -1.0; }, "threshold"},
  };
  for (const BadRequest& b : bad) {
    messages::Job job = MakeJob("bad-" + b.name, "box", Config(planner::Mode::kGreedy));
    b.spoil(job);
    client_->Submit(job);
  }
  for (const BadRequest& b : bad) {
    SCOPED_TRACE(b.name);
    std::string failure;
    EXPECT_FALSE(client_->Wait("bad-" + b.name, &failure, 60s));
    EXPECT_NE(failure.find(b.expected), std::string::npos) << failure;
  }
  ExpectABoxJobPlans(*client_, "good");
  for (const char* service : {"decomposer", "candidates", "ranker"}) {
    EXPECT_TRUE(system_->Service(service).running()) << service << " died";
  }
}

// The mug on a table: the Environment published by the client, then jobs that name it.
// The result equals `dtgrasp plan --table`'s (culling and obstacles in the simulation);
// an environment that is corrupt, changed since, or never comes fails the job naming it.
TEST_F(PipelineProcessesTest, AJobOnATableEqualsPlanWithTheTableAndBadEnvironmentsFailIt) {
  system_->AddWorker("w1");
  system_->AddWorker("w2");
  environment::Scene scene;
  scene.table = environment::TableUnder(fixture::GetPlannedScene("mug").model->mesh());
  const messages::Environment table =
      messages::MakeEnvironment("mug-table", "world", environment::MakeScene(scene, 0.005), service::NowMicros());
  client_->Publish(table);
  const planner::PlannerConfig config = Config(planner::Mode::kFull);
  messages::Job job = MakeJob("on-table", "mug", config);
  job.environment_id = table.environment_id;
  job.environment_hash = table.hash;
  client_->Submit(job);
  std::string failure;
  const auto set = client_->Wait("on-table", &failure);
  ASSERT_TRUE(set) << failure;
  EXPECT_GT(set->stats.start_blocked, 0u);
  ExpectEqualsPlan(*set, "mug", config, &table);

  // Another hash than the environment's bytes (as after a change): refused.
  messages::Job changed = MakeJob("env-changed", "box", Config(planner::Mode::kGreedy));
  changed.environment_id = table.environment_id;
  changed.environment_hash = std::string(32, '0');
  client_->Submit(changed);
  EXPECT_FALSE(client_->Wait("env-changed", &failure, 60s));
  EXPECT_NE(failure.find("hash"), std::string::npos) << failure;
  // Bytes that are not an octree.
  dtgrasp_msg_Environment corrupt{};
  transport::SetString(corrupt.environment_id, "corrupt", "id");
  corrupt.resolution = 0.005;
  std::string junk = "# Octomap OcTree binary file\nid OcTree\nsize 5\nres 0.005\ndata\n\xff\xff\xff";
  corrupt.octree._buffer = reinterpret_cast<std::uint8_t*>(junk.data());
  corrupt.octree._length = corrupt.octree._maximum = static_cast<std::uint32_t>(junk.size());
  client_->PublishRaw(corrupt);
  messages::Job bad = MakeJob("env-corrupt", "box", Config(planner::Mode::kGreedy));
  bad.environment_id = "corrupt";
  bad.environment_hash = messages::OctreeHash(junk);
  client_->Submit(bad);
  EXPECT_FALSE(client_->Wait("env-corrupt", &failure, 60s));
  EXPECT_NE(failure.find("not a valid octree"), std::string::npos) << failure;
  // One that never comes (the decomposer waits 5 s in this test).
  messages::Job missing = MakeJob("env-missing", "box", Config(planner::Mode::kGreedy));
  missing.environment_id = "nowhere";
  missing.environment_hash = table.hash;
  client_->Submit(missing);
  EXPECT_FALSE(client_->Wait("env-missing", &failure, 60s));
  EXPECT_NE(failure.find("no Environment of that id came"), std::string::npos) << failure;
  ExpectABoxJobPlans(*client_, "after-bad-environments");
  for (const char* service : {"decomposer", "candidates", "ranker"}) {
    EXPECT_TRUE(system_->Service(service).running()) << service << " died";
  }
}

// Resident memory of a process, kB (VmRSS), 0 if unknown.
std::size_t RssKb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string key;
  while (in >> key) {
    if (key == "VmRSS:") {
      std::size_t kb = 0;
      in >> kb;
      return kb;
    }
    in.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
  }
  return 0;
}

TEST_F(PipelineProcessesTest, TwentyJobsSubmittedAtOnceAllFinish) {
  system_->AddWorker("w1");
  system_->AddWorker("w2");
  const std::vector<std::string> objects = {"box", "sphere", "cylinder", "mug"};
  std::vector<std::string> ids;
  for (int k = 0; k < 20; ++k) {
    const std::string object = objects[static_cast<std::size_t>(k) % objects.size()];
    ids.push_back("many-" + std::to_string(k) + "-" + object);
    client_->Submit(MakeJob(ids.back(), object, Config(planner::Mode::kGreedy)));
  }
  for (std::size_t k = 0; k < ids.size(); ++k) {
    SCOPED_TRACE(ids[k]);
    std::string failure;
    const auto set = client_->Wait(ids[k], &failure);
    ASSERT_TRUE(set) << failure;
    if (k < objects.size()) ExpectEqualsPlan(*set, objects[k], Config(planner::Mode::kGreedy));
  }
  // Finished jobs are let go: no service holds hundreds of MB after twenty of them.
  for (const char* service : {"decomposer", "candidates", "ranker", "w1", "w2"}) {
    const std::size_t rss = RssKb(system_->Service(service).pid());
    std::cerr << service << " VmRSS " << rss << " kB\n";
    EXPECT_LT(rss, 400u * 1024u) << service;
  }
}

// examples/submit_job.c: a C program built on the generated types and Cyclone's C API
// alone submits a mesh file and prints the GraspSet, which this process receives too.
TEST_F(PipelineProcessesTest, TheCExampleRoundTrips) {
  system_->AddWorker("w1");
  const std::filesystem::path obj = dir_ / "box.obj";
  Process make({BuildBinary({"services", "cli", "dtgrasp"}).string(), "make-object", "box",
                "-o", obj.string()},
               dir_ / "make-object.log");
  ASSERT_EQ(make.WaitExit(60s), 0) << make.LogText();
  Process example({BuildBinary({"examples", "submit_job"}).string(), obj.string(),
                   "c-example", "240", std::to_string(domain_)},
                  dir_ / "submit_job.log");
  const int status = example.WaitExit(300s);
  const std::string out = example.LogText();
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find("submitted c-example"), std::string::npos) << out;
  EXPECT_NE(out.find("grasp set: done"), std::string::npos) << out;
  std::string failure;
  const auto set = client_->Wait("c-example", &failure, 10s);
  ASSERT_TRUE(set) << failure;
  ASSERT_FALSE(set->grasps.empty());
  char line[128];
  std::snprintf(line, sizeof line, "grasp 1: epsilon %.6f candidate %d/%d/%d", set->grasps[0].epsilon,
                set->grasps[0].id.node, set->grasps[0].id.point, set->grasps[0].id.orientation);
  EXPECT_NE(out.find(line), std::string::npos) << "expected \"" << line << "\" in\n" << out;
}

TEST_F(PipelineProcessesTest, EveryServiceExitsCleanlyOnSigtermAndSigint) {
  system_->AddWorker("w1");
  system_->AddWorker("w2");
  const planner::PlannerConfig config = Config(planner::Mode::kGreedy);
  client_->Submit(MakeJob("before-stop", "box", config));
  std::string failure;
  ASSERT_TRUE(client_->Wait("before-stop", &failure)) << failure;
  system_->Service("w2").Signal(SIGINT);
  EXPECT_EQ(system_->Service("w2").WaitExit(10s), 0) << system_->Service("w2").LogText();
  for (const char* name : {"decomposer", "candidates", "ranker", "w1"}) {
    SCOPED_TRACE(name);
    Process& p = system_->Service(name);
    const int status = p.Stop(10000ms);  // SIGTERM; SIGKILL only after 10 s
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "wait status " << status << "\n" << p.LogText();
    EXPECT_NE(p.LogText().find("stopping on signal"), std::string::npos) << p.LogText();
  }
}

}  // namespace
}  // namespace dtgrasp::testing
