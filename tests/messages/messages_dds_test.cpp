// One sample of each topic type of idl/ written by a Cyclone writer and read back by a
// reader on the loopback configuration, with the topic names ("rt/dtgrasp/...") and QoS
// profiles of docs/dds.md, then decoded; and a partitioned writer reaching only the reader
// of its partition.

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <functional>
#include <memory>
#include <string>

#include "dtgrasp.h"
#include "messages/job.h"
#include "messages/results.h"
#include "messages/tree.h"
#include "messages/work.h"
#include "transport/dds.h"
#include "transport/qos.h"

namespace dtgrasp::messages {
namespace {

using namespace std::chrono_literals;
using transport::Loan;
using transport::Participant;
using transport::Qos;
using transport::Reader;
using transport::Topic;
using transport::Writer;

constexpr auto kTimeout = 20s;

class MessagesDdsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_NE(std::getenv("CYCLONEDDS_URI"), nullptr) << "run through scripts/with-loopback-dds (ctest does)";
    static unsigned next = 0;
    // Domains of their own, apart from dds_roundtrip_test's (1 .. 228).
    participant_ = std::make_unique<Participant>(static_cast<dds_domainid_t>(229 + (next++ % 2)));
  }

  // Writes `sample` on topic `name` with `qos` and hands the first valid sample read back
  // to `check` while it is on loan.
  template <typename T>
  void RoundTrip(const dds_topic_descriptor_t& desc, const char* name, const Qos& qos, const T& sample,
                 const std::function<void(const T&)>& check) {
    Topic<T> topic(*participant_, desc, name);
    Writer<T> writer(*participant_, topic, qos);
    Reader<T> reader(*participant_, topic, qos);
    ASSERT_TRUE(writer.WaitForReaders(1, kTimeout)) << name;
    writer.Write(sample);
    ASSERT_TRUE(reader.WaitForData(kTimeout)) << name;
    const Loan<T> loan = reader.Take();
    ASSERT_EQ(loan.size(), 1u) << name;
    ASSERT_TRUE(loan.info(0).valid_data) << name;
    check(loan[0]);
  }

  std::unique_ptr<Participant> participant_;
};

planner::Candidate SomeCandidate() {
  planner::Candidate c;
  c.id = {3, 17, 1};
  c.level = 3;
  c.p_OA = {0.01, 0.02, 0.03};
  c.X_OH.translation() = Eigen::Vector3d(0.1, 0.2, 1.0 / 3);
  c.X_OH.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  c.spread = 1.0471975511965976;
  return c;
}

sim::EvalResult SomeResult() {
  sim::EvalResult r;
  r.status = sim::EvalStatus::kGrasped;
  r.X_OH = SomeCandidate().X_OH;
  r.approach_distance = 0.0123;
  r.joint_values = {0.1, 0.2, 0.3};
  r.fingers = {{sim::FingerStop::kContact, 0.5, true, true}};
  sim::Contact contact;
  contact.p_OC = {0.0, 0.01, 0.02};
  contact.link = 4;
  contact.link_name = "finger_1_dist";
  contact.triangle = 12;
  contact.merged = 2;
  r.contacts = {contact};
  r.quality_computed = true;
  r.epsilon = 0.1875;
  r.volume = 1e-3;
  r.force_closure = true;
  r.quality_status = quality::QualityStatus::kForceClosure;
  r.steps.collision_queries = 123456789;
  return r;
}

TEST_F(MessagesDdsTest, OneOfEachTypeRoundTrips) {
  Job job;
  job.job_id = "job-" + std::to_string(::getpid());
  job.hand = "barrett";
  job.mesh.vertices = {{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}};
  job.mesh.triangles = {{0, 1, 2}};
  const JobRequestOut request(job);
  RoundTrip<dtgrasp_msg_JobRequest>(dtgrasp_msg_JobRequest_desc, dtgrasp_msg_JOB_REQUEST_TOPIC, transport::qos::Jobs(),
                                    request.sample(), [&](const dtgrasp_msg_JobRequest& s) {
                                      EXPECT_EQ(DecodeJobRequest(s).mesh.vertices, job.mesh.vertices);
                                    });
  JobStatus status;
  status.job_id = job.job_id;
  status.state = JobState::kRanking;
  status.levels = {{1, 2, 3, 4, 0.5}};
  const JobStatusOut status_out(status);
  RoundTrip<dtgrasp_msg_JobStatus>(dtgrasp_msg_JobStatus_desc, dtgrasp_msg_JOB_STATUS_TOPIC, transport::qos::Status(),
                                   status_out.sample(), [&](const dtgrasp_msg_JobStatus& s) {
                                     EXPECT_EQ(DecodeJobStatus(s).levels.at(0).best_epsilon, 0.5);
                                   });
  RoundTrip<dtgrasp_msg_JobControl>(dtgrasp_msg_JobControl_desc, dtgrasp_msg_JOB_CONTROL_TOPIC, transport::qos::State(),
                                    Encode(JobControl{job.job_id, JobCommand::kCancel, "test", 1}),
                                    [&](const dtgrasp_msg_JobControl& s) {
                                      EXPECT_EQ(DecodeJobControl(s).reason, "test");
                                    });
  TreeMessage tree;
  tree.job_id = job.job_id;
  tree.tree.leaves = 1;
  tree.tree.object_diagonal = 0.2;
  tree.tree.points = {{0, 0, 0}, {0.1, 0, 0}};
  superquadric::DecompositionNode root;
  root.point_indices = {0, 1};
  tree.tree.nodes = {root};
  const TreeOut tree_out(tree);
  RoundTrip<dtgrasp_msg_DecompositionTree>(dtgrasp_msg_DecompositionTree_desc, dtgrasp_msg_TREE_TOPIC,
                                           transport::qos::State(), tree_out.sample(),
                                           [&](const dtgrasp_msg_DecompositionTree& s) {
                                             EXPECT_EQ(s.nodes._length, 1u);
                                             EXPECT_EQ(s.points._buffer[3], 0.1);
                                           });
  const WorkAssignmentOut work(WorkAssignment{"w1", job.job_id, 1, 1, 9, 0, 1000, {SomeCandidate()}, {}});
  RoundTrip<dtgrasp_msg_WorkAssignment>(dtgrasp_msg_WorkAssignment_desc, dtgrasp_msg_WORK_ASSIGNMENT_TOPIC,
                                        transport::qos::Work(), work.sample(),
                                        [&](const dtgrasp_msg_WorkAssignment& s) {
                                          const WorkAssignment w = DecodeWorkAssignment(s);
                                          EXPECT_TRUE(w.candidates.at(0).X_OH.matrix() == SomeCandidate().X_OH.matrix());
                                        });
  const SimResultsOut results(SimResults{job.job_id, "w1", 9, 0, 1, {{SomeCandidate(), SomeResult()}}, 0.5, {}});
  RoundTrip<dtgrasp_msg_SimResults>(dtgrasp_msg_SimResults_desc, dtgrasp_msg_SIM_RESULTS_TOPIC,
                                    transport::qos::Results(), results.sample(),
                                    [&](const dtgrasp_msg_SimResults& s) {
                                      const SimResults r = DecodeSimResults(s);
                                      EXPECT_EQ(r.results.at(0).result.contacts.at(0).link_name, "finger_1_dist");
                                      EXPECT_EQ(r.results.at(0).result.volume, 1e-3);
                                    });
  // A refinement batch and its outcome: the appended sequences on the wire.
  planner::Candidate refined = SomeCandidate();
  refined.refined = true;
  const WorkAssignmentOut refine(WorkAssignment{"w1", job.job_id, 7, 0, 10, 1, 1000, {},
                                                {planner::RefineTask{3, SomeCandidate(), SomeResult(), 25}}});
  RoundTrip<dtgrasp_msg_WorkAssignment>(dtgrasp_msg_WorkAssignment_desc, dtgrasp_msg_WORK_ASSIGNMENT_TOPIC,
                                        transport::qos::Work(), refine.sample(),
                                        [&](const dtgrasp_msg_WorkAssignment& s) {
                                          const WorkAssignment w = DecodeWorkAssignment(s);
                                          ASSERT_EQ(w.refinements.size(), 1u);
                                          EXPECT_EQ(w.refinements[0].grasp, 3u);
                                          EXPECT_EQ(w.refinements[0].budget, 25u);
                                          EXPECT_EQ(w.refinements[0].start.volume, 1e-3);
                                        });
  sim::EvalResult closure = SomeResult();
  closure.force_closure = true;
  closure.epsilon = 0.375;
  const SimResultsOut refinements(
      SimResults{job.job_id, "w1", 10, 1, 7, {}, 0.5,
                 {pipeline::RefineResult{3, {true, refined, SomeResult(), 25, {{refined, closure}}}}}});
  RoundTrip<dtgrasp_msg_SimResults>(dtgrasp_msg_SimResults_desc, dtgrasp_msg_SIM_RESULTS_TOPIC,
                                    transport::qos::Results(), refinements.sample(),
                                    [&](const dtgrasp_msg_SimResults& s) {
                                      const SimResults r = DecodeSimResults(s);
                                      ASSERT_EQ(r.refinements.size(), 1u);
                                      EXPECT_TRUE(r.refinements[0].refinement.candidate.refined);
                                      EXPECT_EQ(r.refinements[0].refinement.simulations, 25u);
                                      ASSERT_EQ(r.refinements[0].refinement.found.size(), 1u);
                                      EXPECT_EQ(r.refinements[0].refinement.found[0].result.epsilon, 0.375);
                                      EXPECT_EQ(r.refinements[0].refinement.found[0].result.contacts.at(0).link_name,
                                                "finger_1_dist");
                                    });
  const WorkerStatus worker{"w1", "localhost", ::getpid(), 2, 1, 1, WorkerState::kBusy, job.job_id, 1, 2, 3.5, 4, 5};
  RoundTrip<dtgrasp_msg_WorkerStatus>(dtgrasp_msg_WorkerStatus_desc, dtgrasp_msg_WORKER_STATUS_TOPIC,
                                      transport::qos::Heartbeat(), Encode(worker),
                                      [&](const dtgrasp_msg_WorkerStatus& s) {
                                        EXPECT_EQ(DecodeWorkerStatus(s).rate, 3.5);
                                      });
  PlanRounds rounds;
  rounds.job_id = job.job_id;
  planner::LevelStats level;
  level.nodes = {0};
  level.best_epsilon = 0.25;
  rounds.rounds = {level};
  const PlanRoundsOut rounds_out(rounds);
  RoundTrip<dtgrasp_msg_PlanRounds>(dtgrasp_msg_PlanRounds_desc, dtgrasp_msg_ROUNDS_TOPIC, transport::qos::State(),
                                    rounds_out.sample(), [&](const dtgrasp_msg_PlanRounds& s) {
                                      EXPECT_EQ(DecodePlanRounds(s).rounds.at(0).best_epsilon, 0.25);
                                    });
  planner::Grasp grasp;
  grasp.candidate = SomeCandidate();
  grasp.id = grasp.candidate.id;
  grasp.result = SomeResult();
  grasp.volume = 2e-3;
  const GraspSetOut set(GraspSet{job.job_id, JobState::kDone, "", {}, "hash", {grasp}, "", 6});
  RoundTrip<dtgrasp_msg_GraspSet>(dtgrasp_msg_GraspSet_desc, dtgrasp_msg_GRASP_SET_TOPIC, transport::qos::State(),
                                  set.sample(), [&](const dtgrasp_msg_GraspSet& s) {
                                    const GraspSet g = DecodeGraspSet(s);
                                    EXPECT_EQ(g.grasps.at(0).volume, 2e-3);
                                    EXPECT_EQ(g.grasps.at(0).result.epsilon, 0.1875);
                                  });
}

TEST_F(MessagesDdsTest, APartitionedWriterReachesOnlyItsPartitionsReader) {
  Topic<dtgrasp_msg_WorkAssignment> topic(*participant_, dtgrasp_msg_WorkAssignment_desc,
                                          dtgrasp_msg_WORK_ASSIGNMENT_TOPIC);
  EXPECT_EQ(transport::WorkerPartition("1"), "worker-1");
  Reader<dtgrasp_msg_WorkAssignment> one(*participant_, topic, transport::qos::Work(), transport::WorkerPartition("1"));
  Reader<dtgrasp_msg_WorkAssignment> two(*participant_, topic, transport::qos::Work(), transport::WorkerPartition("2"));
  Reader<dtgrasp_msg_WorkAssignment> none(*participant_, topic, transport::qos::Work());
  Writer<dtgrasp_msg_WorkAssignment> writer(*participant_, topic, transport::qos::Work(),
                                            transport::WorkerPartition("1"));
  ASSERT_TRUE(writer.WaitForReaders(1, kTimeout));
  ASSERT_TRUE(one.WaitForWriters(1, kTimeout));
  EXPECT_EQ(writer.MatchedReaders(), 1u);  // only worker-1's
  const WorkAssignmentOut work(WorkAssignment{"1", "job", 1, 1, 1, 0, 1000, {SomeCandidate()}, {}});
  writer.Write(work.sample());
  ASSERT_TRUE(one.WaitForData(kTimeout));
  EXPECT_EQ(one.Take().size(), 1u);
  EXPECT_FALSE(two.WaitForData(200ms));
  EXPECT_FALSE(none.WaitForData(1ms));
  EXPECT_EQ(two.MatchedWriters(), 0u);
  EXPECT_EQ(none.MatchedWriters(), 0u);
}

}  // namespace
}  // namespace dtgrasp::messages
