// A results directory as a restarted ranker reads it: which archives are the newest, what
// is skipped, and archives that cannot be read back into a plan's result. (The round trip
// of a real plan through its archive: tests/messages, ResultsTest.)

#include "archive/plan.h"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include "archive.pb.h"
#include "archive/archive.h"
#include "fixture/fixture.h"

namespace dtgrasp::archive {
namespace {

namespace fs = std::filesystem;

// DIR/<job>/grasps.pb with a job id, its mtime `age` before now.
void WriteArchive(const fs::path& results, const std::string& job, std::chrono::seconds age) {
  fs::create_directories(results / job);
  GraspPlan plan;
  plan.set_job_id(job);
  WriteBinary(results / job / "grasps.pb", plan);
  fs::last_write_time(results / job / "grasps.pb", fs::file_time_type::clock::now() - age);
}

TEST(ScanArchivesTest, TheNewestFirstAtMostMaxAndWhatHasNoArchiveSkipped) {
  const testing::TempDir dir;
  const fs::path results = dir / "results";
  WriteArchive(results, "old", std::chrono::seconds(300));
  WriteArchive(results, "newest", std::chrono::seconds(1));
  WriteArchive(results, "middle", std::chrono::seconds(100));
  fs::create_directories(results / "empty");
  std::ofstream(results / "stray.txt") << "not a job\n";

  const ArchiveScan all = ScanArchives(results, 10);
  ASSERT_EQ(all.newest.size(), 3u);
  EXPECT_EQ(all.newest[0], results / "newest");
  EXPECT_EQ(all.newest[1], results / "middle");
  EXPECT_EQ(all.newest[2], results / "old");
  EXPECT_EQ(all.older, 0u);
  ASSERT_EQ(all.skipped.size(), 2u);
  for (const auto& [path, why] : all.skipped) {
    EXPECT_TRUE(path == results / "empty" || path == results / "stray.txt") << path;
    EXPECT_EQ(why.rfind("grasps.pb: ", 0), 0u) << why;
  }

  const ArchiveScan two = ScanArchives(results, 2);
  ASSERT_EQ(two.newest.size(), 2u);
  EXPECT_EQ(two.newest[0], results / "newest");
  EXPECT_EQ(two.newest[1], results / "middle");
  EXPECT_EQ(two.older, 1u);

  EXPECT_TRUE(ScanArchives(results, 0).newest.empty());
  EXPECT_EQ(ScanArchives(results, 0).older, 3u);
  const ArchiveScan none = ScanArchives(dir / "not-yet", 10);
  EXPECT_TRUE(none.newest.empty() && none.skipped.empty() && none.older == 0);
}

// A grasp as ToProto writes one, with as little as FromProto needs.
GraspPlan OneGrasp() {
  GraspPlan plan;
  plan.mutable_params()->set_mode("full");
  plan.mutable_tree()->set_leaves(6);
  PlannedGrasp* g = plan.add_grasps();
  g->set_candidate("3/17/1");
  g->set_level(3);
  g->set_node(3);
  g->set_cluster_size(1);
  g->mutable_p_oa()->set_x(0.01);
  g->mutable_nhat_oa()->set_z(1.0);
  g->mutable_approach_o()->set_z(-1.0);
  g->mutable_thumb_o()->set_x(1.0);
  GraspResult* r = g->mutable_result();
  r->set_status("grasped");
  r->set_quality_status("force_closure");
  for (Pose* pose : {r->mutable_x_oh_start(), r->mutable_x_oh()}) pose->mutable_orientation()->set_w(1.0);
  FingerOutcome* f = r->add_fingers();
  f->set_stop("contact");
  f->set_value(0.5);
  Contact* c = r->add_contacts();
  c->set_link("finger_1_tip");
  c->set_link_index(4);
  c->set_triangle(9);
  c->set_merged(2);
  return plan;
}

TEST(PlanFromProtoTest, ReadsTheGraspsAndTheRounds) {
  const planner::PlanResult result = FromProto(OneGrasp());
  ASSERT_EQ(result.grasps.size(), 1u);
  const planner::Grasp& g = result.grasps[0];
  EXPECT_EQ(g.id.ToString(), "3/17/1");
  EXPECT_EQ(g.candidate.id, g.id);
  EXPECT_EQ(g.candidate.level, 3);
  EXPECT_EQ(g.candidate.p_OA.x(), 0.01);
  EXPECT_EQ(g.result.status, sim::EvalStatus::kGrasped);
  EXPECT_TRUE(g.result.quality_computed);
  ASSERT_EQ(g.result.fingers.size(), 1u);
  EXPECT_EQ(g.result.fingers[0].stop, sim::FingerStop::kContact);
  ASSERT_EQ(g.result.contacts.size(), 1u);
  EXPECT_EQ(g.result.contacts[0].link, 4);
  EXPECT_EQ(g.result.contacts[0].triangle, 9u);
  EXPECT_EQ(PlannedRounds(OneGrasp()), 6);
  GraspPlan level = OneGrasp();
  level.mutable_params()->set_mode("level=3");
  EXPECT_EQ(PlannedRounds(level), 1);
}

TEST(PlanFromProtoTest, AMalformedOrOlderArchiveIsRefusedNamingTheField) {
  GraspPlan plan = OneGrasp();
  plan.mutable_grasps(0)->set_candidate("3/17");
  DTGRASP_EXPECT_THROWS_MESSAGE(FromProto(plan), std::invalid_argument,
                                "grasps[0].candidate = '3/17' is not a candidate id");
  plan = OneGrasp();
  plan.mutable_grasps(0)->mutable_result()->set_status("flew away");
  DTGRASP_EXPECT_THROWS_MESSAGE(FromProto(plan), std::invalid_argument,
                                "grasps[0].result.status = 'flew away' is not one of the 4");
  plan = OneGrasp();
  plan.mutable_grasps(0)->mutable_result()->mutable_fingers(0)->set_stop("stuck");
  DTGRASP_EXPECT_THROWS_MESSAGE(FromProto(plan), std::invalid_argument,
                                "grasps[0].result.fingers[0].stop = 'stuck'");
  plan = OneGrasp();
  plan.mutable_grasps(0)->mutable_result()->mutable_x_oh()->mutable_orientation()->set_w(2.0);
  DTGRASP_EXPECT_THROWS_MESSAGE(FromProto(plan), std::invalid_argument, "grasps[0].result.X_OH: pose: ");
  plan = OneGrasp();
  plan.mutable_grasps(0)->set_cluster_size(0);
  DTGRASP_EXPECT_THROWS_MESSAGE(FromProto(plan), std::invalid_argument, "grasps[0].cluster_size = 0");
  plan = OneGrasp();
  plan.mutable_grasps(0)->clear_p_oa();  // as written before the candidate was archived
  DTGRASP_EXPECT_THROWS_MESSAGE(FromProto(plan), std::invalid_argument, "archived by an older dtgrasp");
  plan = OneGrasp();
  plan.mutable_params()->set_mode("sideways");
  EXPECT_THROW(PlannedRounds(plan), std::invalid_argument);
}

}  // namespace
}  // namespace dtgrasp::archive
