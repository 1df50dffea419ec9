#pragma once
// The planner's simulation threads (docs/conventions.md §6: immutable model, per-thread data). Not part
// of the planner's interface; in a header of its own so that tests can reach it.

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "sim/sim.h"

namespace dtgrasp::planner::internal {

/// A fixed set of threads running one batch of jobs at a time. Each thread builds its own
/// sim::SimData lazily, on the first job of a batch that needs one, so a pool with more
/// threads than jobs builds only as many as it uses (building one is O(n log n) in the
/// mesh's triangles; serialised where ODE serialises the mesh queries). With threads <= 1 the jobs run
/// on the caller's thread.
class WorkerPool {
 public:
  using Job = std::function<void(sim::SimData&, std::size_t)>;
  using PlainJob = std::function<void(std::size_t)>;
  /// Starts one thread running `body` (std::thread by default; tests inject failures).
  using ThreadStarter = std::function<std::thread(std::function<void()> body)>;

  /// Starts `threads` threads (none when threads <= 1). When one cannot be started, the
  /// ones already running are stopped and joined and std::runtime_error is thrown:
  /// "cannot start simulation thread K of N (PlannerConfig.threads): <reason>".
  WorkerPool(const sim::SimModel& model, int threads, const ThreadStarter& start = {});
  ~WorkerPool();

  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  /// Runs job(data, i) for every i in [0, count), data the running thread's own; returns
  /// when all are done. The first exception a job (or building a SimData) throws stops
  /// the batch (jobs not yet started are skipped) and is rethrown here.
  void Run(std::size_t count, const Job& job);
  /// The same for jobs that need no SimData (none is built for them).
  void Run(std::size_t count, const PlainJob& job);

  /// Threads running (0 when the jobs run on the caller's thread).
  std::size_t threads() const { return workers_.size(); }
  /// SimData built so far, over all threads.
  std::size_t data_built() const { return data_built_.load(); }

 private:
  void RunBatch(std::size_t count, const Job* job, const PlainJob* plain);
  /// Job i: the plain job, or the job on `data` (the running thread's; built on first use).
  void RunOne(std::optional<sim::SimData>& data, const Job* job, const PlainJob* plain, std::size_t i);
  void Work();
  void StopAndJoin();

  const sim::SimModel& model_;
  std::optional<sim::SimData> local_;
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable work_, done_;
  std::size_t generation_ = 0;
  const Job* job_ = nullptr;
  const PlainJob* plain_ = nullptr;
  std::size_t count_ = 0;
  std::atomic<std::size_t> next_{0};
  std::atomic<bool> abort_{false};
  std::atomic<std::size_t> data_built_{0};
  std::size_t busy_ = 0;
  std::exception_ptr error_;
  bool stop_ = false;
};

}  // namespace dtgrasp::planner::internal
