// Round trips of every message through its C sample (no DDS): encode, decode, compare bit
// for bit; and decodes of bad samples, whose messages name the field.

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "archive.pb.h"
#include "archive/archive.h"
#include "archive/plan.h"
#include "fixture/eval_result.h"
#include "fixture/fixture.h"
#include "fixture/grasp_set.h"
#include "hand/hand_model.h"
#include "messages/job.h"
#include "messages/results.h"
#include "messages/tree.h"
#include "messages/work.h"
#include "objects/procedural.h"
#include "planner/planner.h"
#include "superquadric/small_config.h"
#include "transport/sequence.h"

namespace dtgrasp::messages {
namespace {

const double kNan = std::numeric_limits<double>::quiet_NaN();

void ExpectSame(const planner::Candidate& a, const planner::Candidate& b) {
  testing::ExpectBitwiseEqual(a, b);
}

void ExpectSame(const sim::EvalResult& a, const sim::EvalResult& b) { testing::ExpectBitwiseEqual(a, b); }

// Every field PlanParams carries.
void ExpectSameCarried(const planner::PlannerConfig& a, const planner::PlannerConfig& b) {
  EXPECT_EQ(a.decomposition.leaves, b.decomposition.leaves);
  EXPECT_EQ(a.decomposition.sample_points, b.decomposition.sample_points);
  EXPECT_EQ(a.decomposition.seed, b.decomposition.seed);
  EXPECT_EQ(a.mode, b.mode);
  EXPECT_EQ(a.level, b.level);
  EXPECT_EQ(a.threshold, b.threshold);
  EXPECT_EQ(a.top, b.top);
  EXPECT_EQ(a.candidates.spacing, b.candidates.spacing);
  EXPECT_EQ(a.candidates.standoff, b.candidates.standoff);
  EXPECT_EQ(a.candidates.spread, b.candidates.spread);
  EXPECT_EQ(a.candidates.aim, b.candidates.aim);
  EXPECT_EQ(a.simulation.mu, b.simulation.mu);
  EXPECT_EQ(a.max_simulations, b.max_simulations);
  EXPECT_EQ(a.max_candidates, b.max_candidates);
  EXPECT_EQ(a.distinct.position_tolerance, b.distinct.position_tolerance);
  EXPECT_EQ(a.distinct.angle_tolerance_deg, b.distinct.angle_tolerance_deg);
  EXPECT_EQ(a.distinct.joint_tolerance_deg, b.distinct.joint_tolerance_deg);
  EXPECT_EQ(a.compute_volume, b.compute_volume);
  EXPECT_EQ(a.refine.top, b.refine.top);
  EXPECT_EQ(a.refine.per_grasp, b.refine.per_grasp);
  EXPECT_EQ(a.refine.budget_share, b.refine.budget_share);
  EXPECT_EQ(a.refine.algorithm, b.refine.algorithm);
  EXPECT_EQ(a.threads, 0);
}

planner::PlannerConfig UnusualConfig() {
  planner::PlannerConfig c;
  c.decomposition.leaves = 5;
  c.decomposition.sample_points = 1234;
  c.decomposition.seed = 0xfedcba9876543210ULL;
  c.mode = planner::Mode::kLevel;
  c.level = 3;
  c.threshold = 0.1 + 1e-17 * 3;  // not a round number
  c.top = 7;
  c.candidates.spacing = 0.0254 / 3;
  c.candidates.standoff = 0.07;
  c.candidates.spread = 0.9;
  c.candidates.aim = 0.3 + 1e-17;
  c.simulation.mu = 0.7;
  c.max_simulations = 55;
  c.max_candidates = 0;
  c.distinct.position_tolerance = 0.02;
  c.distinct.angle_tolerance_deg = 12.5;
  c.distinct.joint_tolerance_deg = 7.0;
  c.compute_volume = false;
  c.refine.top = 3;
  c.refine.per_grasp = 17;
  c.refine.budget_share = 0.45;
  c.refine.algorithm = planner::RefineAlgorithm::kCobyla;
  return c;
}

TEST(PlanParamsTest, DefaultsAreThePlannersDefaults) {
  ExpectSameCarried(ToPlannerConfig(DefaultPlanParams()), planner::PlannerConfig{});
  EXPECT_EQ(DefaultPlanParams().leaves, dtgrasp_msg_DEFAULT_LEAVES);
  EXPECT_EQ(DefaultPlanParams().max_candidates, dtgrasp_msg_DEFAULT_MAX_CANDIDATES);
  EXPECT_FALSE(DefaultPlanParams().has_spread);
  EXPECT_FALSE(DefaultPlanParams().has_aim);  // the hand's approach_aim
  EXPECT_EQ(DefaultPlanParams().aim, 0.0);
}

TEST(PlanParamsTest, EveryCarriedFieldRoundTrips) {
  const planner::PlannerConfig c = UnusualConfig();
  ExpectSameCarried(ToPlannerConfig(ToPlanParams(c)), c);
}

TEST(PlanParamsTest, OutOfRangeFieldsAreNamed) {
  dtgrasp_msg_PlanParams p = DefaultPlanParams();
  p.leaves = 0;
  DTGRASP_EXPECT_THROWS_MESSAGE(ToPlannerConfig(p, "JobRequest.params"), BadSample,
                                "JobRequest.params.leaves = 0 is out of range [1, 64]");
  p = DefaultPlanParams();
  p.mode = dtgrasp_msg_PLAN_SINGLE_LEVEL;
  p.single_level = 7;
  DTGRASP_EXPECT_THROWS_MESSAGE(ToPlannerConfig(p), BadSample, "PlanParams.single_level = 7 is out of range [1, leaves = 6]");
  p = DefaultPlanParams();
  p.mode = static_cast<dtgrasp_msg_PlanMode>(9);
  DTGRASP_EXPECT_THROWS_MESSAGE(ToPlannerConfig(p), BadSample, "PlanParams.mode = 9 is not one of the 3 enumerators");
  p = DefaultPlanParams();
  p.quality_threshold = kNan;
  DTGRASP_EXPECT_THROWS_MESSAGE(ToPlannerConfig(p), BadSample, "PlanParams.quality_threshold = nan is out of range [0, inf)");
  p = DefaultPlanParams();
  p.spacing = 0;
  DTGRASP_EXPECT_THROWS_MESSAGE(ToPlannerConfig(p), BadSample, "PlanParams.spacing = 0 is out of range (0, inf)");
  p = DefaultPlanParams();
  p.has_spread = true;
  p.spread = std::numeric_limits<double>::infinity();
  DTGRASP_EXPECT_THROWS_MESSAGE(ToPlannerConfig(p), BadSample, "PlanParams.spread = inf is not finite");
  p = DefaultPlanParams();
  p.has_aim = true;
  p.aim = 1.5;
  DTGRASP_EXPECT_THROWS_MESSAGE(ToPlannerConfig(p), BadSample, "PlanParams.aim = 1.5 is out of range [0, 1]");
  p.aim = 0.0;  // set: the paper's normal approach, whatever the hand's
  EXPECT_EQ(ToPlannerConfig(p).candidates.aim, 0.0);
  p.has_aim = false;
  p.aim = 0.5;
  DTGRASP_EXPECT_THROWS_MESSAGE(ToPlannerConfig(p), BadSample, "PlanParams.aim = 0.5 is set but has_aim is false");
  p = DefaultPlanParams();
  p.sample_points = 99;
  DTGRASP_EXPECT_THROWS_MESSAGE(ToPlannerConfig(p), BadSample, "PlanParams.sample_points = 99 is out of range [100, 1000000]");
  p = DefaultPlanParams();
  p.angle_tolerance_deg = 200;
  DTGRASP_EXPECT_THROWS_MESSAGE(ToPlannerConfig(p), BadSample, "PlanParams.angle_tolerance_deg = 200 is out of range [0, 180]");
  p = DefaultPlanParams();
  p.refine_top = 101;
  DTGRASP_EXPECT_THROWS_MESSAGE(ToPlannerConfig(p), BadSample, "PlanParams.refine_top = 101 is out of range [0, 100]");
  p.refine_top = 2;
  p.refine_per_grasp = 0;
  DTGRASP_EXPECT_THROWS_MESSAGE(ToPlannerConfig(p), BadSample, "PlanParams.refine_per_grasp = 0 is out of range [1, 10000]");
  p.refine_per_grasp = 40;
  p.refine_budget_share = 1.5;
  DTGRASP_EXPECT_THROWS_MESSAGE(ToPlannerConfig(p), BadSample, "PlanParams.refine_budget_share = 1.5 is out of range [0, 1]");
  p.refine_budget_share = 0.3;
  p.refine_algorithm = static_cast<dtgrasp_msg_RefineAlgorithm>(4);
  DTGRASP_EXPECT_THROWS_MESSAGE(ToPlannerConfig(p), BadSample, "PlanParams.refine_algorithm = 4 is not one of the 4 enumerators");
}

// A publisher of the PlanParams before refinement sends zeros for its fields: no
// refinement, and the zeros of the fields refinement alone reads are not an error.
TEST(PlanParamsTest, ZeroRefinementFieldsOfAnOlderPublisherMeanNoRefinement) {
  dtgrasp_msg_PlanParams p = DefaultPlanParams();
  p.refine_top = 0;
  p.refine_per_grasp = 0;
  p.refine_budget_share = 0;
  p.refine_algorithm = static_cast<dtgrasp_msg_RefineAlgorithm>(0);
  const planner::PlannerConfig c = ToPlannerConfig(p);
  EXPECT_EQ(c.refine.top, 0);
  EXPECT_EQ(c.refine.per_grasp, planner::RefineConfig{}.per_grasp);
}

Job BoxJob() {
  Job job;
  job.job_id = "job-1";
  job.source = "procedural/box";
  job.hand = "barrett";
  job.mesh = objects::MakeObject("box");
  job.config = UnusualConfig();
  job.stamp_us = 1'700'000'000'000'001;
  return job;
}

TEST(JobRequestTest, RoundTripsBitForBit) {
  const Job job = BoxJob();
  const JobRequestOut out(job);
  const Job back = DecodeJobRequest(out.sample());
  EXPECT_EQ(back.job_id, job.job_id);
  EXPECT_EQ(back.source, job.source);
  EXPECT_EQ(back.hand, job.hand);
  EXPECT_EQ(back.mesh.vertices, job.mesh.vertices);
  EXPECT_EQ(back.mesh.triangles, job.mesh.triangles);
  ExpectSameCarried(back.config, job.config);
  EXPECT_EQ(back.stamp_us, job.stamp_us);
}

// A mutable copy of a request sample's mesh, to break.
struct BrokenRequest {
  explicit BrokenRequest(const Job& job) : out(job), sample(out.sample()) {
    vertices = transport::ToVector(sample.mesh.vertices);
    triangles = transport::ToVector(sample.mesh.triangles);
  }
  const dtgrasp_msg_JobRequest& Get() {
    sample.mesh.vertices = transport::Borrow<dds_sequence_double>(vertices);
    sample.mesh.triangles = transport::Borrow<dds_sequence_unsigned_long>(triangles);
    return sample;
  }
  JobRequestOut out;
  dtgrasp_msg_JobRequest sample;
  std::vector<double> vertices;
  std::vector<std::uint32_t> triangles;
};

TEST(JobRequestTest, BadSamplesAreRefusedNamingTheField) {
  const Job job = BoxJob();
  const std::size_t nv = job.mesh.vertices.size();
  {
    BrokenRequest r(job);
    r.vertices[17] = kNan;
    DTGRASP_EXPECT_THROWS_MESSAGE(DecodeJobRequest(r.Get()), BadSample, "JobRequest.mesh.vertices[17] = nan is not finite");
  }
  {
    BrokenRequest r(job);
    r.triangles[5] = 99999;
    DTGRASP_EXPECT_THROWS_MESSAGE(DecodeJobRequest(r.Get()), BadSample,
                                  "JobRequest.mesh.triangles[5] = 99999 is out of range for " + std::to_string(nv) +
                                      " vertices");
  }
  {
    BrokenRequest r(job);
    r.vertices[4] = 2e4;
    DTGRASP_EXPECT_THROWS_MESSAGE(DecodeJobRequest(r.Get()), BadSample, "JobRequest.mesh.vertices[4] = 20000 m is beyond 10 km");
  }
  {
    BrokenRequest r(job);
    r.triangles.clear();
    DTGRASP_EXPECT_THROWS_MESSAGE(DecodeJobRequest(r.Get()), BadSample, "JobRequest.mesh has 0 triangles");
  }
  {
    BrokenRequest r(job);
    r.vertices.pop_back();
    DTGRASP_EXPECT_THROWS_MESSAGE(DecodeJobRequest(r.Get()), BadSample, "JobRequest.mesh.vertices length");
  }
  {
    BrokenRequest r(job);
    MeshLimits limits;
    limits.max_triangles = 3;
    DTGRASP_EXPECT_THROWS_MESSAGE(DecodeJobRequest(r.Get(), limits), BadSample,
                                  "JobRequest.mesh has " + std::to_string(job.mesh.triangles.size()) +
                                      " triangles, more than the limit of 3");
    limits = {};
    limits.max_vertices = 2;
    DTGRASP_EXPECT_THROWS_MESSAGE(DecodeJobRequest(r.Get(), limits), BadSample, "vertices, more than the limit of 2");
  }
  {
    BrokenRequest r(job);
    r.sample.hand[0] = '\0';
    DTGRASP_EXPECT_THROWS_MESSAGE(DecodeJobRequest(r.Get()), BadSample, "JobRequest.hand = '' is empty");
    r.sample.hand[0] = 'b';
    r.sample.params.leaves = 0;
    DTGRASP_EXPECT_THROWS_MESSAGE(DecodeJobRequest(r.Get()), BadSample,
                                  "JobRequest.params.leaves = 0 is out of range [1, 64]");
  }
}

TEST(JobStatusTest, RoundTripsAndTheHighestStateWins) {
  JobStatus s;
  s.job_id = "job-2";
  s.state = JobState::kSimulating;
  s.level = 2;
  s.round = 2;
  s.level_count = 6;
  s.candidates_generated = 100;
  s.candidates_simulated = 50;
  s.grasps_stable = 3;
  s.best_quality = 0.123456789;
  s.levels = {{1, 40, 40, 1, 0.11}, {2, 60, 10, 2, 0.123456789}};
  s.rate = 33.3;
  s.message = "level 2 of 6";
  s.stamp_us = 42;
  s.refine_tasks = 10;
  s.refined = 4;
  s.refinement_simulations = 155;
  const JobStatusOut out(s);
  const JobStatus back = DecodeJobStatus(out.sample());
  EXPECT_EQ(back.job_id, s.job_id);
  EXPECT_EQ(back.state, s.state);
  EXPECT_EQ(back.round, 2);
  ASSERT_EQ(back.levels.size(), 2u);
  EXPECT_EQ(back.levels[1].best_epsilon, 0.123456789);
  EXPECT_EQ(back.levels[0].generated, 40u);
  EXPECT_EQ(back.message, s.message);
  EXPECT_EQ(back.refine_tasks, 10u);
  EXPECT_EQ(back.refined, 4u);
  EXPECT_EQ(back.refinement_simulations, 155u);

  JobStatus done = s, late = s;
  done.state = JobState::kDone;
  late.stamp_us = 100;  // a late SIMULATING
  EXPECT_TRUE(Supersedes(done, late));
  EXPECT_FALSE(Supersedes(late, done));
  EXPECT_TRUE(Supersedes(late, s));

  dtgrasp_msg_JobStatus bad = out.sample();
  bad.state = static_cast<dtgrasp_msg_JobState>(7);
  DTGRASP_EXPECT_THROWS_MESSAGE(DecodeJobStatus(bad), BadSample, "JobStatus.state = 7 is not one of the 7 enumerators");
}

TEST(JobControlTest, RoundTrips) {
  const JobControl c{"job-3", JobCommand::kCancel, "cancelled by the user", 9};
  const JobControl back = DecodeJobControl(Encode(c));
  EXPECT_EQ(back.job_id, c.job_id);
  EXPECT_EQ(back.command, c.command);
  EXPECT_EQ(back.reason, c.reason);
  EXPECT_EQ(back.stamp_us, c.stamp_us);
  const JobControl replay{"job-3", JobCommand::kReplay, "results lost", 10};
  EXPECT_EQ(DecodeJobControl(Encode(replay)).command, JobCommand::kReplay);
  dtgrasp_msg_JobControl bad = Encode(c);
  bad.job_id[0] = '\0';
  DTGRASP_EXPECT_THROWS_MESSAGE(DecodeJobControl(bad), BadSample, "JobControl.job_id = '' is empty");
  bad = Encode(c);
  bad.command = static_cast<dtgrasp_msg_JobCommand>(2);
  DTGRASP_EXPECT_THROWS_MESSAGE(DecodeJobControl(bad), BadSample, "JobControl.command = 2");
}

// One real plan on the box, shared by the tests below: a tree, candidates, simulated
// results with contacts, ranked grasps.
struct BoxPlan {
  BoxPlan() {
    geometry::TriangleMesh mesh = objects::MakeObject("box");
    tree = superquadric::DecomposeMesh(mesh, testing::SmallDecompositionConfig());
    const auto hand = std::make_shared<const hand::HandModel>(hand::HandModel::Load(hand::HandConfigPath("barrett")));
    model = std::make_unique<sim::SimModel>(hand, std::move(mesh));
    config.decomposition = testing::SmallDecompositionConfig();
    config.mode = planner::Mode::kLevel;
    config.level = 1;
    config.threads = 1;
    config.refine.top = 2;  // refined grasps and refinement's counters to carry
    config.refine.per_grasp = 10;
    result = planner::Plan(*model, tree, config);
  }
  superquadric::DecompositionTree tree;
  std::unique_ptr<sim::SimModel> model;
  planner::PlannerConfig config;
  planner::PlanResult result;
};

const BoxPlan& Box() {
  static const BoxPlan plan;
  return plan;
}

TEST(TreeTest, RoundTripsIntoATreeThatValidatesAndPlansTheSame) {
  TreeMessage m{"job-4", "0123456789abcdef0123456789abcdef", true, Box().tree, 0.25};
  const TreeOut out(m);
  const TreeMessage back = DecodeTree(out.sample());
  EXPECT_EQ(back.job_id, m.job_id);
  EXPECT_EQ(back.mesh_hash, m.mesh_hash);
  EXPECT_TRUE(back.from_cache);
  EXPECT_EQ(back.decompose_seconds, 0.25);
  const superquadric::DecompositionTree& a = m.tree;
  const superquadric::DecompositionTree& b = back.tree;
  EXPECT_NO_THROW(b.Validate());
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.object_diagonal, b.object_diagonal);
  EXPECT_EQ(a.leaves, b.leaves);
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    EXPECT_EQ(a.nodes[i].id, b.nodes[i].id);
    EXPECT_EQ(a.nodes[i].parent, b.nodes[i].parent);
    EXPECT_EQ(a.nodes[i].children, b.nodes[i].children);
    EXPECT_EQ(a.nodes[i].level, b.nodes[i].level);
    EXPECT_TRUE(a.nodes[i].superquadric.a == b.nodes[i].superquadric.a);
    EXPECT_EQ(a.nodes[i].superquadric.e1, b.nodes[i].superquadric.e1);
    EXPECT_EQ(a.nodes[i].superquadric.e2, b.nodes[i].superquadric.e2);
    EXPECT_TRUE(a.nodes[i].superquadric.X_OS.matrix() == b.nodes[i].superquadric.X_OS.matrix());
    EXPECT_EQ(a.nodes[i].fit_error, b.nodes[i].fit_error);
    EXPECT_EQ(a.nodes[i].rms_distance, b.nodes[i].rms_distance);
    EXPECT_EQ(a.nodes[i].fit_status, b.nodes[i].fit_status);
    EXPECT_EQ(a.nodes[i].point_indices, b.nodes[i].point_indices);
  }
  EXPECT_EQ(a.stats.fits, b.stats.fits);
  EXPECT_EQ(a.stats.fit_iterations, b.stats.fit_iterations);
  // Plans identically.
  const planner::PlanResult replanned = planner::Plan(*Box().model, b, Box().config);
  ASSERT_EQ(replanned.evaluations.size(), Box().result.evaluations.size());
  for (std::size_t i = 0; i < replanned.evaluations.size(); ++i) {
    ExpectSame(replanned.evaluations[i].candidate, Box().result.evaluations[i].candidate);
    ExpectSame(replanned.evaluations[i].result, Box().result.evaluations[i].result);
  }
}

TEST(TreeTest, BadTreesAreRefusedNamingTheField) {
  TreeMessage m{"job-4", "", false, Box().tree, 0.0};
  const TreeOut out(m);
  dtgrasp_msg_DecompositionTree s = out.sample();
  std::vector<dtgrasp_msg_DecompositionNode> nodes(s.nodes._buffer, s.nodes._buffer + s.nodes._length);
  nodes[1].superquadric.X_OS.rotation[0] = 2.0;
  s.nodes = transport::Borrow<dds_sequence_dtgrasp_msg_DecompositionNode>(nodes);
  DTGRASP_EXPECT_THROWS_MESSAGE(DecodeTree(s), BadSample, "DecompositionTree.nodes[1].superquadric.X_OS.rotation: |R^T R - I| = ");
  nodes[1] = out.sample().nodes._buffer[1];
  nodes[2].fit_status = static_cast<dtgrasp_msg_FitStatus>(5);
  DTGRASP_EXPECT_THROWS_MESSAGE(DecodeTree(s), BadSample, "DecompositionTree.nodes[2].fit_status = 5 is not one of the 3");
  nodes[2] = out.sample().nodes._buffer[2];
  nodes.pop_back();
  s.nodes = transport::Borrow<dds_sequence_dtgrasp_msg_DecompositionNode>(nodes);
  DTGRASP_EXPECT_THROWS_MESSAGE(DecodeTree(s), BadSample, "DecompositionTree: ");
}

TEST(WorkTest, AssignmentsWorkerStatusAndRoundsRoundTrip) {
  WorkAssignment w{"w1", "job-5", 1, 1, 77, 2, 30000, {}, {}};
  for (const planner::Evaluation& e : Box().result.evaluations) w.candidates.push_back(e.candidate);
  const WorkAssignmentOut out(w);
  const WorkAssignment back = DecodeWorkAssignment(out.sample());
  EXPECT_EQ(back.worker_id, "w1");
  EXPECT_EQ(back.batch_id, 77u);
  EXPECT_EQ(back.epoch, 2u);
  EXPECT_EQ(back.deadline_ms, 30000u);
  ASSERT_EQ(back.candidates.size(), w.candidates.size());
  for (std::size_t i = 0; i < w.candidates.size(); ++i) ExpectSame(back.candidates[i], w.candidates[i]);

  dtgrasp_msg_WorkAssignment bad = out.sample();
  std::vector<dtgrasp_msg_Candidate> candidates(bad.candidates._buffer, bad.candidates._buffer + bad.candidates._length);
  candidates[3].p_OA[1] = kNan;
  bad.candidates = transport::Borrow<dds_sequence_dtgrasp_msg_Candidate>(candidates);
  DTGRASP_EXPECT_THROWS_MESSAGE(DecodeWorkAssignment(bad), BadSample, "WorkAssignment.candidates[3].p_OA[1] = nan is not finite");

  WorkerStatus status{"w1", "host", 1234, 4, 2, 3, WorkerState::kBusy, "job-5", 10, 1000, 25.5, 1, 2};
  const WorkerStatus sback = DecodeWorkerStatus(Encode(status));
  EXPECT_EQ(sback.worker_id, "w1");
  EXPECT_EQ(sback.state, WorkerState::kBusy);
  EXPECT_EQ(sback.rate, 25.5);
  EXPECT_EQ(sback.candidates_done, 1000u);
  dtgrasp_msg_WorkerStatus sbad = Encode(status);
  sbad.busy = 5;
  DTGRASP_EXPECT_THROWS_MESSAGE(DecodeWorkerStatus(sbad), BadSample, "WorkerStatus.busy = 5 is more than slots = 4");

  PlanRounds r;
  r.job_id = "job-5";
  r.rounds = Box().result.stats.levels;
  r.planned_rounds = 1;
  r.complete = true;
  r.current = {0, 0, 0, 0, 0};
  r.generated_ahead = 7;
  const PlanRoundsOut rout(r);
  const PlanRounds rback = DecodePlanRounds(rout.sample());
  ASSERT_EQ(rback.rounds.size(), r.rounds.size());
  const planner::LevelStats &a = r.rounds[0], &b = rback.rounds[0];
  EXPECT_EQ(a.level, b.level);
  EXPECT_EQ(a.nodes, b.nodes);
  EXPECT_EQ(a.generated, b.generated);
  EXPECT_EQ(a.simulated, b.simulated);
  EXPECT_EQ(a.start_in_collision, b.start_in_collision);
  EXPECT_EQ(a.missed, b.missed);
  EXPECT_EQ(a.not_force_closure, b.not_force_closure);
  EXPECT_EQ(a.quality_failed, b.quality_failed);
  EXPECT_EQ(a.force_closure, b.force_closure);
  EXPECT_EQ(a.stable, b.stable);
  EXPECT_EQ(a.quality_fallbacks, b.quality_fallbacks);
  EXPECT_EQ(a.flat_nodes, b.flat_nodes);
  EXPECT_EQ(a.best_epsilon, b.best_epsilon);
  EXPECT_EQ(a.seconds, b.seconds);
  EXPECT_TRUE(rback.complete);
  EXPECT_EQ(rback.generated_ahead, 7u);
}

// A refinement batch: its tasks (the grasps' candidates and start results, bit for bit)
// out, and their refinements back; a refined candidate keeps its mark.
TEST(WorkTest, RefinementBatchesAndTheirRefinementsRoundTripBitForBit) {
  const BoxPlan& box = Box();
  const std::vector<planner::RefineTask> tasks = planner::RefineTasks(box.result, box.config);
  ASSERT_EQ(tasks.size(), 2u);
  WorkAssignment w{"w1", "job-5", 2, 0, 78, 1, 30000, {}, tasks};
  const WorkAssignmentOut out(w);
  const WorkAssignment back = DecodeWorkAssignment(out.sample());
  EXPECT_TRUE(back.candidates.empty());
  ASSERT_EQ(back.refinements.size(), tasks.size());
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    EXPECT_EQ(back.refinements[i].grasp, tasks[i].grasp);
    EXPECT_EQ(back.refinements[i].budget, tasks[i].budget);
    ExpectSame(back.refinements[i].candidate, tasks[i].candidate);
    ExpectSame(back.refinements[i].start, tasks[i].start);
  }
  dtgrasp_msg_WorkAssignment bad = out.sample();
  std::vector<dtgrasp_msg_RefineItem> items(bad.refinements._buffer, bad.refinements._buffer + bad.refinements._length);
  items[1].budget = 0;  // a total budget that left the task nothing
  bad.refinements = transport::Borrow<dds_sequence_dtgrasp_msg_RefineItem>(items);
  EXPECT_EQ(DecodeWorkAssignment(bad).refinements[1].budget, 0u);
  items[1].budget = 10001;
  DTGRASP_EXPECT_THROWS_MESSAGE(DecodeWorkAssignment(bad), BadSample,
                                "WorkAssignment.refinements[1].budget = 10001 is out of range [0, 10000]");
  bad.refinements._length = 0;
  DTGRASP_EXPECT_THROWS_MESSAGE(DecodeWorkAssignment(bad), BadSample, "WorkAssignment has no candidate and no refinement");
  WorkAssignment both = w;
  both.candidates.push_back(tasks[0].candidate);
  DTGRASP_EXPECT_THROWS_MESSAGE(DecodeWorkAssignment(WorkAssignmentOut(both).sample()), BadSample,
                                "WorkAssignment has both candidates and refinements");

  SimResults r{"job-5", "w1", 78, 1, 2, {}, 0.5, {}};
  for (const planner::RefineTask& t : tasks) {
    sim::SimData data(*box.model);
    r.refinements.push_back({t.grasp, planner::RunRefineTask(*box.model, data, t, box.config)});
  }
  ASSERT_TRUE(std::any_of(r.refinements.begin(), r.refinements.end(),
                          [](const pipeline::RefineResult& x) { return x.refinement.improved; }));
  const SimResultsOut rout(r);
  const SimResults rback = DecodeSimResults(rout.sample());
  EXPECT_TRUE(rback.results.empty());
  ASSERT_EQ(rback.refinements.size(), r.refinements.size());
  for (std::size_t i = 0; i < r.refinements.size(); ++i) {
    const planner::Refinement &a = r.refinements[i].refinement, &b = rback.refinements[i].refinement;
    EXPECT_EQ(rback.refinements[i].grasp, r.refinements[i].grasp);
    EXPECT_EQ(b.improved, a.improved);
    EXPECT_EQ(b.simulations, a.simulations);
    // Refined when improved, or when the task started from a grasp refined already (the
    // box's plan refines: its best grasps may be refined ones).
    EXPECT_TRUE(!a.improved || a.candidate.refined);
    EXPECT_EQ(b.candidate.refined, a.candidate.refined);
    ExpectSame(b.candidate, a.candidate);
    ExpectSame(b.result, a.result);
    // The grasps its search found, in order, bit for bit.
    ASSERT_EQ(b.found.size(), a.found.size());
    for (std::size_t k = 0; k < a.found.size(); ++k) {
      ExpectSame(b.found[k].candidate, a.found[k].candidate);
      ExpectSame(b.found[k].result, a.found[k].result);
    }
  }
  // A refinement that found two or more, and where its grasps start in SimResults.found.
  std::size_t q = 0, at = 0;
  while (q < r.refinements.size() && r.refinements[q].refinement.found.size() < 2) at += r.refinements[q++].refinement.found.size();
  ASSERT_LT(q, r.refinements.size()) << "no search of the box found two grasps to test on";
  {
    // A found grasp of no refinement, out of order, unmarked, or not force closure.
    const auto bad_found = [&](const std::function<void(std::vector<dtgrasp_msg_FoundGrasp>&)>& change) {
      dtgrasp_msg_SimResults sample = rout.sample();
      std::vector<dtgrasp_msg_FoundGrasp> found(sample.found._buffer, sample.found._buffer + sample.found._length);
      change(found);
      sample.found = transport::Borrow<dds_sequence_dtgrasp_msg_FoundGrasp>(found);
      return DecodeSimResults(sample);
    };
    const std::string first = "SimResults.found[" + std::to_string(at) + "]";
    const std::string second = "SimResults.found[" + std::to_string(at + 1) + "]";
    DTGRASP_EXPECT_THROWS_MESSAGE(bad_found([&](auto& f) { f[at].refinement = 7; }), BadSample,
                                  first + ".refinement = 7 is not one of the 2 refinements");
    DTGRASP_EXPECT_THROWS_MESSAGE(bad_found([&](auto& f) { std::swap(f[at], f[at + 1]); }), BadSample,
                                  second + " is out of order");
    DTGRASP_EXPECT_THROWS_MESSAGE(bad_found([&](auto& f) { f[at + 1].candidate.refined = false; }), BadSample,
                                  second + ".candidate is not marked refined");
    DTGRASP_EXPECT_THROWS_MESSAGE(bad_found([&](auto& f) { f[at + 1].result.force_closure = false; }), BadSample,
                                  second + ".result is not a force-closure grasp");
    SimResults many = r;
    many.refinements[q].refinement.found.resize(planner::kMaxRefinementFound + 1, r.refinements[q].refinement.found[0]);
    EXPECT_THROW(SimResultsOut{many}, std::length_error);
  }
  dtgrasp_msg_SimResults rbad = rout.sample();
  std::vector<dtgrasp_msg_RefinedGrasp> refined(rbad.refinements._buffer,
                                                rbad.refinements._buffer + rbad.refinements._length);
  for (dtgrasp_msg_RefinedGrasp& g : refined) g.candidate.refined = false;
  rbad.refinements = transport::Borrow<dds_sequence_dtgrasp_msg_RefinedGrasp>(refined);
  DTGRASP_EXPECT_THROWS_MESSAGE(DecodeSimResults(rbad), BadSample, "is improved but not marked refined");
  SimResults mixed = r;
  mixed.results.push_back(box.result.evaluations.front());
  DTGRASP_EXPECT_THROWS_MESSAGE(DecodeSimResults(SimResultsOut(mixed).sample()), BadSample,
                                "SimResults has both results and refinements");
}

TEST(ResultsTest, RealSimulationResultsRoundTripBitForBit) {
  const auto& evaluations = Box().result.evaluations;
  std::size_t with_contacts = 0;
  for (const auto& e : evaluations) with_contacts += e.result.contacts.empty() ? 0 : 1;
  ASSERT_GT(with_contacts, 0u) << "the plan has no grasp with contacts to test on";
  SimResults r{"job-6", "w2", 5, 1, 1, evaluations, 1.5, {}};
  const SimResultsOut out(r);
  const SimResults back = DecodeSimResults(out.sample());
  EXPECT_EQ(back.worker_id, "w2");
  EXPECT_EQ(back.evaluation_seconds, 1.5);
  ASSERT_EQ(back.results.size(), evaluations.size());
  for (std::size_t i = 0; i < evaluations.size(); ++i) {
    ExpectSame(back.results[i].candidate, evaluations[i].candidate);
    ExpectSame(back.results[i].result, evaluations[i].result);
  }
}

TEST(ResultsTest, GraspSetRoundTripsBitForBit) {
  const planner::PlanResult& plan = Box().result;
  ASSERT_FALSE(plan.grasps.empty());
  ASSERT_GT(plan.stats.refined_improved, 0u);
  ASSERT_TRUE(std::any_of(plan.grasps.begin(), plan.grasps.end(),
                          [](const planner::Grasp& x) { return x.candidate.refined; }))
      << "the plan has no refined grasp to test on";
  GraspSet g{"job-7", JobState::kDone, "", plan.stats, "hash", plan.grasps, "/var/dtgrasp/job-7", 3};
  const GraspSetOut out(g);
  const GraspSet back = DecodeGraspSet(out.sample());
  testing::ExpectBitwiseEqual(back, g);
  EXPECT_EQ(back.stamp_us, 3);
  dtgrasp_msg_GraspSet bad = out.sample();
  bad.state = dtgrasp_msg_JOB_RANKING;
  DTGRASP_EXPECT_THROWS_MESSAGE(DecodeGraspSet(bad), BadSample, "GraspSet.state = ranking is neither done nor failed");
}

// What a restarted ranker republishes: the GraspSet and JobStatus DONE it published when
// the job finished, from the archive it wrote then.
TEST(ResultsTest, AFinishedJobsArchiveGivesItsGraspSetAndStatusBitForBit) {
  const BoxPlan& box = Box();
  ASSERT_FALSE(box.result.grasps.empty());
  ASSERT_TRUE(box.result.grasps[0].volume) << "the plan computes no volumes to test on";
  ASSERT_FALSE(box.result.grasps[0].result.fingers.empty());
  ASSERT_FALSE(box.result.grasps[0].result.contacts.empty());
  const std::string path = "/var/dtgrasp/results/job-8";
  const GraspSet published = DoneGraspSet("job-8", box.result, "0123456789abcdef", path);
  EXPECT_EQ(published.message, std::to_string(box.result.stats.distinct) + " distinct grasps, " +
                                   std::to_string(box.result.stats.distinct_stable) + " stable");
  archive::GraspPlan plan =
      archive::ToProto(*box.model, box.tree, box.config, box.result, "0123456789abcdef", "box");
  plan.set_job_id("job-8");
  const testing::TempDir dir;
  archive::WriteBinary(dir / "grasps.pb", plan);
  archive::GraspPlan read;
  archive::ReadBinary(dir / "grasps.pb", &read);
  const GraspSet republished = DoneGraspSet(read, path);
  testing::ExpectBitwiseEqual(republished, published);
  // And as every reader decodes them.
  testing::ExpectBitwiseEqual(DecodeGraspSet(GraspSetOut(republished).sample()),
                              DecodeGraspSet(GraspSetOut(published).sample()));

  EXPECT_EQ(archive::PlannedRounds(read), 1);  // mode level=1
  const JobStatus status = DoneStatus(published, 1);
  EXPECT_EQ(status.job_id, "job-8");
  EXPECT_EQ(status.level_count, 1);
  EXPECT_EQ(status.candidates_simulated, box.result.stats.simulated);
  EXPECT_EQ(status.message, published.message + "; archive " + path);
  EXPECT_EQ(status.levels.size(), box.result.stats.levels.size());
  testing::ExpectEqualDone(DoneStatus(republished, archive::PlannedRounds(read)), status);
}

}  // namespace
}  // namespace dtgrasp::messages
