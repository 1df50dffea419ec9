#include "planner/worker_pool.h"

#include <stdexcept>
#include <string>
#include <utility>

namespace dtgrasp::planner::internal {

WorkerPool::WorkerPool(const sim::SimModel& model, int threads, const ThreadStarter& start) : model_(model) {
  if (threads <= 1) return;
  workers_.reserve(static_cast<std::size_t>(threads));
  for (int t = 0; t < threads; ++t) {
    try {
      std::function<void()> body = [this] { Work(); };
      workers_.push_back(start ? start(std::move(body)) : std::thread(std::move(body)));
    } catch (const std::exception& e) {
      // A vector of joinable threads must not be destroyed (std::terminate): stop the
      // threads already running first.
      StopAndJoin();
      throw std::runtime_error("cannot start simulation thread " + std::to_string(t + 1) + " of " +
                               std::to_string(threads) + " (PlannerConfig.threads): " + e.what());
    }
  }
}

WorkerPool::~WorkerPool() { StopAndJoin(); }

void WorkerPool::StopAndJoin() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  work_.notify_all();
  for (std::thread& t : workers_) {
    if (t.joinable()) t.join();
  }
  workers_.clear();
}

void WorkerPool::Run(std::size_t count, const Job& job) { RunBatch(count, &job, nullptr); }

void WorkerPool::Run(std::size_t count, const PlainJob& job) { RunBatch(count, nullptr, &job); }

void WorkerPool::RunOne(std::optional<sim::SimData>& data, const Job* job, const PlainJob* plain, std::size_t i) {
  if (plain != nullptr) {
    (*plain)(i);
    return;
  }
  if (!data) {
    data.emplace(model_);
    ++data_built_;
  }
  (*job)(*data, i);
}

void WorkerPool::RunBatch(std::size_t count, const Job* job, const PlainJob* plain) {
  if (workers_.empty()) {
    for (std::size_t i = 0; i < count; ++i) RunOne(local_, job, plain, i);
    return;
  }
  std::unique_lock<std::mutex> lock(mutex_);
  job_ = job;
  plain_ = plain;
  count_ = count;
  next_.store(0);
  abort_.store(false);
  error_ = nullptr;
  busy_ = workers_.size();
  ++generation_;
  work_.notify_all();
  done_.wait(lock, [this] { return busy_ == 0; });
  job_ = nullptr;
  plain_ = nullptr;
  if (error_) std::rethrow_exception(error_);
}

void WorkerPool::Work() {
  std::optional<sim::SimData> data;
  std::size_t seen = 0;
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    work_.wait(lock, [&] { return stop_ || generation_ != seen; });
    if (stop_) return;
    seen = generation_;
    const Job* job = job_;
    const PlainJob* plain = plain_;
    lock.unlock();
    std::exception_ptr error;
    try {
      for (std::size_t i; !abort_.load() && (i = next_.fetch_add(1)) < count_;) RunOne(data, job, plain, i);
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    if (error) {
      abort_.store(true);
      if (!error_) error_ = error;
    }
    if (--busy_ == 0) done_.notify_all();
  }
}

}  // namespace dtgrasp::planner::internal
