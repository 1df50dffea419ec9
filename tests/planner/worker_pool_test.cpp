// The planner's simulation threads: per-thread data built only when used, a thread that
// cannot be started is a clear error (not std::terminate), errors in jobs propagate.

#include "planner/worker_pool.h"

#include <gtest/gtest.h>

#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "fixture/fixture.h"
#include "objects/procedural.h"

namespace dtgrasp::planner::internal {
namespace {

const sim::SimModel& BoxModel() {
  static const sim::SimModel model(
      std::make_shared<const hand::HandModel>(hand::HandModel::Load(hand::HandConfigPath("barrett"))),
      objects::MakeObject("box"));
  return model;
}

TEST(WorkerPoolTest, RunsEveryJobOnceWithTheThreadsOwnData) {
  for (int threads : {1, 3}) {
    WorkerPool pool(BoxModel(), threads);
    EXPECT_EQ(pool.threads(), threads == 1 ? 0u : 3u);
    std::vector<int> runs(50, 0);
    std::vector<const sim::SimData*> data(50, nullptr);
    pool.Run(50, [&](sim::SimData& d, std::size_t i) {
      ++runs[i];
      data[i] = &d;
    });
    EXPECT_EQ(runs, std::vector<int>(50, 1)) << threads;
    for (const sim::SimData* d : data) EXPECT_EQ(d->model(), &BoxModel());
    EXPECT_LE(std::set<const sim::SimData*>(data.begin(), data.end()).size(), pool.data_built());
  }
}

// 300 threads for 17 simulations used to build 300 SimData (each the mesh's collision
// tree) before the first simulation.
TEST(WorkerPoolTest, BuildsPerThreadDataOnlyForThreadsThatSimulate) {
  WorkerPool pool(BoxModel(), 8);
  EXPECT_EQ(pool.data_built(), 0u);
  pool.Run(std::size_t{5}, [](std::size_t) {});  // jobs without data build none
  EXPECT_EQ(pool.data_built(), 0u);
  pool.Run(2, [](sim::SimData&, std::size_t) {});
  EXPECT_GE(pool.data_built(), 1u);
  EXPECT_LE(pool.data_built(), 2u);
  pool.Run(0, [](sim::SimData&, std::size_t) {});
  EXPECT_LE(pool.data_built(), 2u);
  WorkerPool one(BoxModel(), 1);
  one.Run(std::size_t{3}, [](std::size_t) {});
  EXPECT_EQ(one.data_built(), 0u);
  one.Run(3, [](sim::SimData&, std::size_t) {});
  EXPECT_EQ(one.data_built(), 1u);
}

// std::thread's constructor throws std::system_error when the system refuses a thread
// (EAGAIN: thread or memory limits). The pool used to let the exception unwind a vector
// of joinable threads: std::terminate.
TEST(WorkerPoolTest, AThreadThatCannotStartIsAClearErrorAndTheOthersAreJoined) {
  int started = 0;
  const WorkerPool::ThreadStarter fail_third = [&](std::function<void()> body) {
    if (started == 2)
      throw std::system_error(std::make_error_code(std::errc::resource_unavailable_try_again));
    ++started;
    return std::thread(std::move(body));
  };
  DTGRASP_EXPECT_THROWS_MESSAGE(WorkerPool(BoxModel(), 5, fail_third), std::runtime_error,
                                "cannot start simulation thread 3 of 5 (PlannerConfig.threads): ");
  EXPECT_EQ(started, 2);
  started = 0;
  DTGRASP_EXPECT_THROWS_MESSAGE(WorkerPool(BoxModel(), 5, fail_third), std::runtime_error,
                                std::make_error_code(std::errc::resource_unavailable_try_again).message());
}

TEST(WorkerPoolTest, TheFirstErrorOfABatchIsRethrownAndThePoolRunsOn) {
  WorkerPool pool(BoxModel(), 2);
  DTGRASP_EXPECT_THROWS_MESSAGE(pool.Run(100,
                                         [](sim::SimData&, std::size_t i) {
                                           if (i == 7) throw std::invalid_argument("job 7 failed");
                                         }),
                                std::invalid_argument, "job 7 failed");
  std::vector<int> runs(10, 0);
  pool.Run(std::size_t{10}, [&](std::size_t i) { ++runs[i]; });
  EXPECT_EQ(runs, std::vector<int>(10, 1));
}

}  // namespace
}  // namespace dtgrasp::planner::internal
