// The environment family (messages/environment.h) and a job's environment fields:
// round trips, and what a peer could get wrong refused naming it.

#include "messages/environment.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "environment/octree_io.h"
#include "environment/scene.h"
#include "environment/voxelise.h"
#include "fixture/fixture.h"
#include "objects/procedural.h"
#include "sim/sim.h"

namespace dtgrasp::messages {
namespace {

std::shared_ptr<const octomap::OcTree> Table() {
  environment::Scene scene;
  environment::Table t;
  t.size_x = t.size_y = 0.4;
  t.top_z = -0.07;
  scene.table = t;
  return environment::MakeScene(scene, 0.01);
}

TEST(EnvironmentTest, RoundTripsTheOctreeAndItsHash) {
  const Environment e = MakeEnvironment("cell-3", "map", Table(), 42);
  EXPECT_EQ(e.hash.size(), 32u);
  EXPECT_EQ(e.hash, OctreeHash(e.bytes));
  const EnvironmentOut out(e);
  const Environment back = DecodeEnvironment(out.sample());
  EXPECT_EQ(back.environment_id, "cell-3");
  EXPECT_EQ(back.frame_id, "map");
  EXPECT_EQ(back.stamp_us, 42);
  EXPECT_EQ(back.bytes, e.bytes);
  EXPECT_EQ(back.hash, e.hash);
  EXPECT_EQ(back.occupied->getResolution(), 0.01);
  EXPECT_EQ(environment::BinaryBytes(*back.occupied), e.bytes);
  // Other bytes, another hash.
  EXPECT_NE(MakeEnvironment("x", "", environment::MakeScene(environment::Scene{}, 0.01), 0).hash, e.hash);
}

TEST(EnvironmentTest, BadSamplesAreRefusedNamingTheProblem) {
  const Environment e = MakeEnvironment("cell-3", "map", Table(), 42);
  {
    dtgrasp_msg_Environment s = EnvironmentOut(e).sample();
    s.environment_id[0] = '\0';
    DTGRASP_EXPECT_THROWS_MESSAGE(DecodeEnvironment(s), BadSample, "environment_id = '' is empty");
  }
  {
    dtgrasp_msg_Environment s = EnvironmentOut(e).sample();
    s.resolution = 0.02;
    DTGRASP_EXPECT_THROWS_MESSAGE(DecodeEnvironment(s), BadSample, "is not the octree's own");
    s.resolution = std::nan("");
    DTGRASP_EXPECT_THROWS_MESSAGE(DecodeEnvironment(s), BadSample, "resolution = nan is not finite");
    s.resolution = 5.0;
    DTGRASP_EXPECT_THROWS_MESSAGE(DecodeEnvironment(s), BadSample, "out of range");
  }
  {
    // Cut short: OctoMap would read past the end; the check refuses it.
    std::string cut = e.bytes.substr(0, e.bytes.size() - 3);
    dtgrasp_msg_Environment s = EnvironmentOut(e).sample();
    s.octree._buffer = reinterpret_cast<std::uint8_t*>(cut.data());
    s.octree._length = s.octree._maximum = static_cast<std::uint32_t>(cut.size());
    DTGRASP_EXPECT_THROWS_MESSAGE(DecodeEnvironment(s), BadSample, "Environment 'cell-3'.octree");
  }
  DTGRASP_EXPECT_THROWS_MESSAGE(MakeEnvironment("", "", Table(), 0), std::invalid_argument, "empty");
  DTGRASP_EXPECT_THROWS_MESSAGE(MakeEnvironment("a", "", nullptr, 0), std::invalid_argument, "no octree");
}

Job BoxJobOn(const Environment& e) {
  Job job;
  job.job_id = "on-env";
  job.hand = "barrett";
  job.mesh = objects::MakeObject("box");
  job.environment_id = e.environment_id;
  job.environment_hash = e.hash;
  job.X_WO.translation() = Eigen::Vector3d(0.1, -0.2, 0.3);
  job.X_WO.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  job.clearance = 0.004;
  return job;
}

TEST(EnvironmentTest, AJobsEnvironmentFieldsRoundTripAndAreChecked) {
  const Environment e = MakeEnvironment("cell-3", "map", Table(), 42);
  const Job job = BoxJobOn(e);
  const Job back = DecodeJobRequest(JobRequestOut(job).sample());
  EXPECT_EQ(back.environment_id, job.environment_id);
  EXPECT_EQ(back.environment_hash, job.environment_hash);
  EXPECT_EQ(back.X_WO.matrix(), job.X_WO.matrix());
  EXPECT_EQ(back.clearance, 0.004);
  {
    Job j = job;
    j.environment_hash.clear();
    DTGRASP_EXPECT_THROWS_MESSAGE(DecodeJobRequest(JobRequestOut(j).sample()), BadSample, "environment_hash is empty");
  }
  {
    Job j = job;
    j.environment_id.clear();
    DTGRASP_EXPECT_THROWS_MESSAGE(DecodeJobRequest(JobRequestOut(j).sample()), BadSample, "without an environment_id");
  }
  {
    Job j = job;
    j.clearance = 0.06;
    DTGRASP_EXPECT_THROWS_MESSAGE(DecodeJobRequest(JobRequestOut(j).sample()), BadSample,
                                  "JobRequest.clearance = 0.06 m is out of range [0, 0.05]");
  }
  {
    Job j = job;
    j.X_WO.linear() *= 1.1;
    DTGRASP_EXPECT_THROWS_MESSAGE(DecodeJobRequest(JobRequestOut(j).sample()), BadSample, "JobRequest.X_WO");
  }
  {
    // Without an environment, a publisher that predates the fields (zeros) is fine.
    Job j = job;
    j.environment_id.clear();
    j.environment_hash.clear();
    dtgrasp_msg_JobRequest s = JobRequestOut(j).sample();
    s.X_WO = dtgrasp_msg_Pose{};
    s.clearance = 0.0;
    const Job plain = DecodeJobRequest(s);
    EXPECT_TRUE(plain.environment_id.empty());
    EXPECT_EQ(plain.X_WO.matrix(), Eigen::Matrix4d::Identity());
  }
}

TEST(EnvironmentTest, AJobTakesOnlyTheEnvironmentItNames) {
  const Environment e = MakeEnvironment("cell-3", "map", Table(), 42);
  const Job job = BoxJobOn(e);
  const auto hand = std::make_shared<const hand::HandModel>(hand::HandModel::Load(hand::HandConfigPath("barrett")));
  const Eigen::AlignedBox3d region(Eigen::Vector3d::Constant(-1.0), Eigen::Vector3d::Constant(1.0));
  planner::PlannerConfig config;
  UseJobEnvironment(config, job, e, hand, region);
  ASSERT_TRUE(config.culler);
  ASSERT_TRUE(config.simulation.obstacles);
  EXPECT_EQ(config.culler->X_WO().matrix(), job.X_WO.matrix());
  EXPECT_EQ(config.simulation.obstacles->margin(), 0.004);
  EXPECT_GT(config.simulation.obstacles->size(), 0u);
  Job other = job;
  other.environment_id = "cell-4";
  DTGRASP_EXPECT_THROWS_MESSAGE(UseJobEnvironment(config, other, e, hand, region), BadSample, "names environment 'cell-4'");
  other = job;
  other.environment_hash = std::string(32, 'f');
  DTGRASP_EXPECT_THROWS_MESSAGE(UseJobEnvironment(config, other, e, hand, region), BadSample, "changed since");
}

}  // namespace
}  // namespace dtgrasp::messages
