// The distributed pipeline as real processes on the loopback configuration (run through
// scripts/with-loopback-dds: a private network namespace when root): decomposer,
// candidates, ranker and sim workers started from the build tree, a client in this
// process publishing JobRequests and reading GraspSets. The GraspSet must equal
// planner::Plan's result in this process, bit for bit, whatever the workers do.

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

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
    system_->AddWorker("w" + std::to_string(workers));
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
  }
  // Every worker took work.
  const auto counts = client_->WorkerCounts();
  for (int w = 1; w <= 3; ++w) {
    const auto it = counts.find("w" + std::to_string(w));
    ASSERT_NE(it, counts.end()) << "w" << w;
    EXPECT_GT(it->second, 0u) << "w" << w;
  }
}

}  // namespace
}  // namespace dtgrasp::testing
