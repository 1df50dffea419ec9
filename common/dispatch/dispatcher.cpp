#include "dispatch/dispatcher.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <utility>

#include "math/errors.h"

/// Aborts with file:line when `ok` is false: a broken invariant of the Dispatcher (our bug).
#define DTGRASP_DISPATCH_CHECK(ok) ::dtgrasp::dispatch::internal::Check((ok), #ok, __FILE__, __LINE__)

namespace dtgrasp::dispatch {
namespace internal {

void Check(bool ok, const char* condition, const char* file, int line) {
  if (ok) return;
  std::fprintf(stderr, "%s:%d: dtgrasp_dispatch invariant failed: %s\n", file, line, condition);
  std::abort();
}

}  // namespace internal

namespace {

constexpr std::string_view kConfig = "DispatchConfig";  // the struct Validate() names in its errors

double Seconds(Duration d) { return std::chrono::duration<double>(d).count(); }

bool Within(Duration d, Duration max, bool zero_allowed) {
  return (zero_allowed ? d >= Duration::zero() : d > Duration::zero()) && d <= max;
}

}  // namespace

void DispatchConfig::Validate() const {
  using std::chrono::hours;
  if (batch_size < 1 || batch_size > 10000) {
    math::ThrowOutOfRange(kConfig, "batch_size", static_cast<double>(batch_size), "[1, 10000]");
  }
  if (!Within(deadline_base, hours(24), false)) {
    math::ThrowOutOfRange(kConfig, "deadline_base", Seconds(deadline_base), "(0, 86400] s");
  }
  if (!Within(deadline_per_item, hours(1), true)) {
    math::ThrowOutOfRange(kConfig, "deadline_per_item", Seconds(deadline_per_item), "[0, 3600] s");
  }
  if (!Within(worker_timeout, hours(24), false)) {
    math::ThrowOutOfRange(kConfig, "worker_timeout", Seconds(worker_timeout), "(0, 86400] s");
  }
  if (max_batches_per_worker < 1 || max_batches_per_worker > 1000) {
    math::ThrowOutOfRange(kConfig, "max_batches_per_worker", static_cast<double>(max_batches_per_worker),
                          "[1, 1000]");
  }
}

std::string ToString(const Event& event) {
  switch (event.kind) {
    case Event::Kind::kWorkerLost:
      return "worker lost: " + event.worker;
    case Event::Kind::kWorkerGone:
      return "worker gone: " + event.worker;
    case Event::Kind::kBatchReturned:
    case Event::Kind::kDeadlinePassed:
      break;
  }
  return std::string(event.kind == Event::Kind::kBatchReturned ? "batch returned" : "deadline passed") +
         ": worker " + event.worker + " job " + event.job + " round " + std::to_string(event.round) +
         " batch " + std::to_string(event.batch) + " epoch " + std::to_string(event.epoch);
}

const char* ToString(ResultStatus status) {
  switch (status) {
    case ResultStatus::kNew:
      return "new";
    case ResultStatus::kDuplicate:
      return "duplicate";
    case ResultStatus::kUnknownJob:
      return "unknown job";
    case ResultStatus::kUnknownRound:
      return "unknown round";
    case ResultStatus::kUnknownBatch:
      return "unknown batch";
    case ResultStatus::kUnknownItem:
      return "unknown item";
  }
  return "?";
}

Dispatcher::Dispatcher(const DispatchConfig& config) : config_(config) { config_.Validate(); }

// --- Jobs ---

void Dispatcher::AddRound(const JobId& id, RoundId round, std::uint32_t item_count, Time now,
                          const RoundShape& shape) {
  if (shape.batch_size > 10000) {
    math::ThrowOutOfRange("RoundShape", "batch_size", static_cast<double>(shape.batch_size), "[1, 10000] or 0");
  }
  if (shape.item_weight < 1 || shape.item_weight > 100000) {
    math::ThrowOutOfRange("RoundShape", "item_weight", static_cast<double>(shape.item_weight), "[1, 100000]");
  }
  if (const auto it = jobs_.find(id); it != jobs_.end() && round <= it->second.last) {
    throw std::logic_error("Dispatcher::AddRound(job " + id + ", round " + std::to_string(round) +
                           "): rounds must increase, and its last round is " +
                           std::to_string(it->second.last));
  }
  auto [it, inserted] = jobs_.try_emplace(id);
  Job& job = it->second;
  if (inserted) {
    job.order = next_order_++;
    order_[job.order] = id;
  }
  job.last = round;
  Round& r = job.rounds[round];
  r.item_done.assign(item_count, false);
  r.item_weight = shape.item_weight;
  const std::size_t batch_size = shape.batch_size > 0 ? shape.batch_size : config_.batch_size;
  const std::size_t batches = (item_count + batch_size - 1) / batch_size;
  r.first_batch = next_batch_;
  next_batch_ += batches;
  r.batches.assign(batches, Batch{});
  for (std::size_t i = 0; i < batches; ++i) {
    r.batches[i].begin = static_cast<ItemIndex>(i * batch_size);
    r.batches[i].end = static_cast<ItemIndex>(std::min<std::size_t>((i + 1) * batch_size, item_count));
  }
  r.started = now;
  Forget(job);
}

bool Dispatcher::CancelJob(const JobId& id) {
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return false;
  for (auto& [round_id, round] : it->second.rounds) {
    for (std::size_t i = 0; i < round.batches.size(); ++i) {
      if (round.batches[i].state == BatchState::kOutstanding) Release(round, i);
    }
  }
  order_.erase(it->second.order);
  jobs_.erase(it);
  return true;
}

bool Dispatcher::RemoveJob(const JobId& id) {
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return false;
  const Job& job = it->second;
  // Complete rounds before the first open one are forgotten: the first round kept is it.
  const auto& [round_id, round] = *job.rounds.begin();
  if (!round.complete()) {
    throw std::logic_error("Dispatcher::RemoveJob(job " + id + "): its round " + std::to_string(round_id) +
                           " is not complete (" + std::to_string(round.items_done) + " of " +
                           std::to_string(round.item_done.size()) + " items): CancelJob a running job");
  }
  order_.erase(job.order);
  jobs_.erase(it);
  return true;
}

// --- Workers ---

bool Dispatcher::WorkerStatus(const WorkerId& id, std::uint32_t slots, Time now) {
  auto [it, inserted] = workers_.try_emplace(id);
  Worker& worker = it->second;
  const bool joined = inserted || worker.state == WorkerState::kLost;
  if (inserted) worker.last_heard = now;
  HearFrom(worker, now);
  worker.slots = slots;
  return joined;
}

std::vector<Event> Dispatcher::WorkerLost(const WorkerId& id) {
  const auto it = workers_.find(id);
  if (it == workers_.end() || it->second.state == WorkerState::kLost) return {};
  return Lose(id, it->second, Event::Kind::kWorkerLost);
}

std::vector<Event> Dispatcher::WorkerGone(const WorkerId& id) {
  const auto it = workers_.find(id);
  if (it == workers_.end()) return {};
  std::vector<Event> events = Lose(id, it->second, Event::Kind::kWorkerGone);
  workers_.erase(it);
  return events;
}

// --- The dispatch loop ---

std::vector<Event> Dispatcher::Expire(Time now) {
  std::vector<Event> events;
  for (auto& [id, worker] : workers_) {
    if (worker.state == WorkerState::kAlive && LeaseRunOut(worker, now)) {
      std::vector<Event> lost = Lose(id, worker, Event::Kind::kWorkerLost);
      events.insert(events.end(), lost.begin(), lost.end());
    }
  }
  std::vector<std::pair<BatchId, Place>> due;
  for (const auto& [batch_id, place] : outstanding_) {
    const Round& round = RoundOf(place);
    if (round.batches[batch_id - round.first_batch].deadline <= now) due.emplace_back(batch_id, place);
  }
  for (const auto& [batch_id, place] : due) {
    Round& round = RoundOf(place);
    const std::size_t index = batch_id - round.first_batch;
    const Batch& batch = round.batches[index];
    events.push_back(
        {Event::Kind::kDeadlinePassed, batch.holder, place.job, place.round, batch_id, batch.epoch});
    ++workers_.at(batch.holder).deadlines_missed;
    TakeBack(round, index);
  }
  return events;
}

std::vector<Assignment> Dispatcher::Assign(Time now) {
  std::vector<Assignment> assignments;
  while (true) {
    // The next job after the last one served, round-robin, that has a pending batch.
    const JobId* job_id = nullptr;
    std::optional<std::pair<RoundId, std::size_t>> next;
    auto it = last_served_ ? order_.upper_bound(*last_served_) : order_.begin();
    for (std::size_t k = 0; k < order_.size() && !next; ++k, ++it) {
      if (it == order_.end()) it = order_.begin();
      next = NextPending(jobs_.at(it->second));
      job_id = &it->second;
    }
    if (!next) break;
    const auto [round_id, index] = *next;
    Job& job = jobs_.at(*job_id);
    Round& round = job.rounds.at(round_id);
    Batch& batch = round.batches[index];
    const WorkerId* worker_id = PickWorker(batch, now);
    if (worker_id == nullptr) break;
    Worker& worker = workers_.at(*worker_id);

    Assignment a;
    a.worker = *worker_id;
    a.job = *job_id;
    a.round = round_id;
    a.batch = round.first_batch + index;
    for (ItemIndex item = batch.begin; item < batch.end; ++item) {
      if (!round.item_done[item]) a.items.push_back(item);
    }
    DTGRASP_DISPATCH_CHECK(!a.items.empty() && batch.state == BatchState::kPending);
    a.epoch = ++batch.epoch;
    a.deadline = now + config_.Deadline(a.items.size() * round.item_weight);

    if (index >= round.next_fresh) {
      DTGRASP_DISPATCH_CHECK(index == round.next_fresh);
      ++round.next_fresh;
    } else {
      DTGRASP_DISPATCH_CHECK(round.returned.erase(index) == 1);
    }
    batch.state = BatchState::kOutstanding;
    batch.holder = *worker_id;
    batch.deadline = a.deadline;
    ++round.batches_outstanding;
    worker.held.insert(a.batch);
    outstanding_.emplace(a.batch, Place{*job_id, round_id});
    last_served_ = job.order;
    assignments.push_back(std::move(a));
  }
  return assignments;
}

ResultOutcome Dispatcher::OnResult(const WorkerId& worker_id, const JobId& job_id, RoundId round,
                                   BatchId batch_id, Epoch epoch, ItemIndex item, Time now) {
  ResultOutcome out;
  Worker* worker = nullptr;
  if (const auto it = workers_.find(worker_id); it != workers_.end()) {
    worker = &it->second;
    HearFrom(*worker, now);
  } else {
    out.unknown_worker = true;
  }
  const auto job_it = jobs_.find(job_id);
  if (job_it == jobs_.end()) {
    out.status = ResultStatus::kUnknownJob;
    return out;
  }
  Job& job = job_it->second;
  const auto round_it = job.rounds.find(round);
  if (round_it == job.rounds.end()) {
    out.status = ResultStatus::kUnknownRound;
    return out;
  }
  Round& r = round_it->second;
  if (batch_id < r.first_batch || batch_id - r.first_batch >= r.batches.size()) {
    out.status = ResultStatus::kUnknownBatch;
    return out;
  }
  const std::size_t index = batch_id - r.first_batch;
  Batch& batch = r.batches[index];
  if (item < batch.begin || item >= batch.end) {
    out.status = ResultStatus::kUnknownItem;
    return out;
  }
  out.other_epoch = epoch != batch.epoch;
  if (r.item_done[item]) {
    out.status = ResultStatus::kDuplicate;
    return out;
  }
  out.status = ResultStatus::kNew;
  r.item_done[item] = true;
  ++r.items_done;
  ++batch.done;
  if (worker != nullptr) ++worker->items_done;
  if (batch.done == batch.end - batch.begin) {
    if (batch.state == BatchState::kOutstanding) {
      Release(r, index);
    } else {
      r.returned.erase(index);  // pending: taken back, or never assigned (then not in the set)
    }
    batch.state = BatchState::kDone;
    ++r.batches_done;
    out.batch_done = true;
  }
  out.round_complete = r.complete();
  if (out.round_complete) Forget(job);  // `r` may be gone from here on
  return out;
}

BatchResultsOutcome Dispatcher::OnBatchResults(const WorkerId& worker, const JobId& job, RoundId round,
                                               BatchId batch, Epoch epoch,
                                               const std::vector<ItemIndex>& items, Time now) {
  BatchResultsOutcome out;
  out.status.reserve(items.size());
  for (const ItemIndex item : items) {
    const ResultOutcome one = OnResult(worker, job, round, batch, epoch, item, now);
    out.status.push_back(one.status);
    if (one.status == ResultStatus::kNew) ++out.new_items;
    out.unknown_worker = one.unknown_worker;
    out.other_epoch = out.other_epoch || one.other_epoch;
    out.batch_done = out.batch_done || one.batch_done;
    out.round_complete = out.round_complete || one.round_complete;
  }
  return out;
}

// --- Queries ---

bool Dispatcher::RoundComplete(const JobId& id) const {
  const auto it = jobs_.find(id);
  return it != jobs_.end() && it->second.rounds.begin()->second.complete();
}

std::optional<JobProgress> Dispatcher::Progress(const JobId& id) const {
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return std::nullopt;
  return MakeProgress(id, it->second);
}

std::vector<JobProgress> Dispatcher::Jobs() const {
  std::vector<JobProgress> out;
  for (const auto& [order, id] : order_) out.push_back(MakeProgress(id, jobs_.at(id)));
  return out;
}

std::optional<Time> Dispatcher::NextDeadline() const {
  std::optional<Time> next;
  const auto consider = [&next](Time t) {
    if (!next || t < *next) next = t;
  };
  for (const auto& [batch_id, place] : outstanding_) {
    const Round& round = RoundOf(place);
    consider(round.batches[batch_id - round.first_batch].deadline);
  }
  for (const auto& [id, worker] : workers_) {
    if (worker.state == WorkerState::kAlive) consider(worker.last_heard + config_.worker_timeout);
  }
  return next;
}

std::vector<WorkerInfo> Dispatcher::Workers() const {
  std::vector<WorkerInfo> out;
  for (const auto& [id, w] : workers_) {
    out.push_back({id, w.state, w.slots, w.held.size(), w.items_done, w.deadlines_missed, w.last_heard});
  }
  return out;
}

std::vector<OutstandingBatch> Dispatcher::Outstanding() const {
  std::vector<OutstandingBatch> out;
  for (const auto& [batch_id, place] : outstanding_) {
    const Round& round = RoundOf(place);
    const Batch& batch = round.batches[batch_id - round.first_batch];
    out.push_back({batch_id, batch.holder, place.job, place.round, batch.epoch,
                   static_cast<std::size_t>(batch.end - batch.begin) - batch.done, batch.deadline});
  }
  return out;
}

// --- Private ---

std::optional<std::pair<RoundId, std::size_t>> Dispatcher::NextPending(Job& job) {
  for (auto& [id, round] : job.rounds) {
    if (!round.returned.empty()) return std::make_pair(id, *round.returned.begin());
    // Batches never assigned may be done already (results sent without an assignment).
    while (round.next_fresh < round.batches.size() &&
           round.batches[round.next_fresh].state == BatchState::kDone) {
      ++round.next_fresh;
    }
    if (round.next_fresh < round.batches.size()) return std::make_pair(id, round.next_fresh);
  }
  return std::nullopt;
}

const WorkerId* Dispatcher::PickWorker(const Batch& batch, Time now) const {
  const WorkerId* best = nullptr;
  std::size_t best_credit = 0;
  bool best_is_previous = false;
  for (const auto& [id, worker] : workers_) {
    if (worker.state != WorkerState::kAlive || LeaseRunOut(worker, now)) continue;
    const std::size_t credit = Credit(worker);
    if (credit == 0) continue;
    const bool is_previous = id == batch.previous;
    // Anyone but the worker the batch was taken from first, then the most credit; the
    // first (smallest) id among equals, as the map is ordered.
    const bool better = best == nullptr || (best_is_previous && !is_previous) ||
                        (is_previous == best_is_previous && credit > best_credit);
    if (better) {
      best = &id;
      best_credit = credit;
      best_is_previous = is_previous;
    }
  }
  return best;
}

std::size_t Dispatcher::Credit(const Worker& worker) const {
  const std::size_t limit = std::min<std::size_t>(worker.slots, config_.max_batches_per_worker);
  return worker.held.size() < limit ? limit - worker.held.size() : 0;
}

bool Dispatcher::LeaseRunOut(const Worker& worker, Time now) const {
  return worker.last_heard + config_.worker_timeout <= now;
}

void Dispatcher::HearFrom(Worker& worker, Time now) {
  worker.last_heard = std::max(worker.last_heard, now);
  if (worker.state == WorkerState::kLost) {
    DTGRASP_DISPATCH_CHECK(worker.held.empty());
    worker.state = WorkerState::kAlive;
  }
}

WorkerId Dispatcher::Release(Round& round, std::size_t index) {
  Batch& batch = round.batches[index];
  DTGRASP_DISPATCH_CHECK(batch.state == BatchState::kOutstanding);
  const BatchId id = round.first_batch + index;
  const auto worker = workers_.find(batch.holder);
  DTGRASP_DISPATCH_CHECK(worker != workers_.end() && worker->second.held.erase(id) == 1);
  DTGRASP_DISPATCH_CHECK(outstanding_.erase(id) == 1);
  DTGRASP_DISPATCH_CHECK(round.batches_outstanding > 0);
  --round.batches_outstanding;
  return std::exchange(batch.holder, WorkerId());
}

void Dispatcher::TakeBack(Round& round, std::size_t index) {
  Batch& batch = round.batches[index];
  batch.previous = Release(round, index);
  batch.state = BatchState::kPending;
  round.returned.insert(index);
}

void Dispatcher::Forget(Job& job) {
  while (job.rounds.size() > 1 && job.rounds.begin()->second.complete()) {
    // Complete: none of its batches is outstanding or pending.
    DTGRASP_DISPATCH_CHECK(job.rounds.begin()->second.batches_outstanding == 0);
    job.rounds.erase(job.rounds.begin());
  }
}

std::vector<Event> Dispatcher::Lose(const WorkerId& id, Worker& worker, Event::Kind kind) {
  std::vector<Event> events(1);
  events[0].kind = kind;
  events[0].worker = id;
  const std::set<BatchId> held = worker.held;  // TakeBack erases from worker.held
  for (const BatchId batch_id : held) {
    const Place place = outstanding_.at(batch_id);
    Round& round = RoundOf(place);
    const std::size_t index = batch_id - round.first_batch;
    events.push_back(
        {Event::Kind::kBatchReturned, id, place.job, place.round, batch_id, round.batches[index].epoch});
    TakeBack(round, index);
  }
  worker.state = WorkerState::kLost;
  return events;
}

JobProgress Dispatcher::MakeProgress(const JobId& id, const Job& job) const {
  const auto& [round_id, round] = *job.rounds.begin();  // the earliest open round, or the last
  JobProgress p;
  p.job = id;
  p.round = round_id;
  p.items = round.item_done.size();
  p.items_done = round.items_done;
  p.batches = round.batches.size();
  p.batches_done = round.batches_done;
  p.batches_outstanding = round.batches_outstanding;
  p.batches_pending = p.batches - p.batches_done - p.batches_outstanding;
  p.started = round.started;
  for (const auto& [later_id, later] : job.rounds) p.open_rounds += later.complete() ? 0 : 1;
  return p;
}

}  // namespace dtgrasp::dispatch
