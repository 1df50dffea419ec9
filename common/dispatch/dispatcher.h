#pragma once
// The distributed planner's work bookkeeping (docs/conventions.md §1: the logic lives here,
// the candidates service only wires it to DDS topics). A Dispatcher hands the candidate
// grasps of each job's planning rounds (one tree level each) to simulation workers in
// batches and counts their results, while workers come and go (killed, stopped and
// resumed, cut off) and results arrive twice or late. No threads, no DDS, no clock of its
// own: the caller passes the time into every call (tests use a simulated clock).
//
// Items and batches. AddRound registers items 0..item_count-1 of a job's round and cuts
// them into batches of DispatchConfig::batch_size consecutive items (the last may be
// smaller), or of the round's own RoundShape::batch_size. A batch keeps its id and its items for the whole round; what changes is who
// holds it. A batch is pending (waiting for a worker), outstanding (held by one worker,
// with a deadline) or done (every one of its items has a result). Results are
// deterministic and valid whoever computed them: the first result for (job, round, item)
// counts (ResultStatus::kNew), from any worker and any epoch; every later one is a
// kDuplicate. A batch is done when all its items are in, however they arrived.
//
// Rounds. A job's rounds increase from one AddRound to the next, and a round may be added
// while earlier ones are still open (incomplete): outside greedy mode no decision waits
// for results, so the candidates service adds every round of such a job at once and the
// workers never idle at the end of a round; in greedy mode it adds the next round only
// when the last one is complete. Each open round counts its own items (item 3 of round 1
// and item 3 of round 2 are different items) and completes on its own, in whatever order
// results arrive. A complete round is forgotten once every earlier round is complete too
// and a later one exists (late results for it are then kUnknownRound); until then, and
// for the job's last round until the job is removed, late results are kDuplicate.
//
// Epochs. A batch's epoch is 0 until it is first assigned and grows by one each time it
// is (re)assigned; an Assignment names (batch, epoch). A result from another epoch than
// the batch's latest still counts (ResultOutcome::other_epoch only says so, for the log).
// A reassignment lists only the batch's items that have no result yet (ascending), and its
// deadline is for those: now + deadline_base + deadline_per_item × their number.
//
// Credit. Each worker announces its capacity `slots` (batches it works on at once; a
// constant of the worker, not its free slots, so the announcement cannot lag behind
// assignments it has not received yet). The dispatcher counts what it assigned itself:
// a worker's outstanding batches are the batches it currently holds, and Assign never
// gives a worker a batch that would raise them above min(slots,
// DispatchConfig::max_batches_per_worker). A worker that announces fewer slots keeps what
// it holds (nothing is taken back) and gets nothing until it is below the new limit.
// A batch stops counting against its holder when it is done, when its deadline passes,
// when the worker is lost or when its job is cancelled; the credit goes back to the
// batch's current holder only. (So a worker may still be computing a batch that no longer
// counts against it: the price of never leaking credit to a lost message.)
//
// Lost workers. A worker is heard from when a status or a result of it arrives. One not
// heard from for worker_timeout (like a DDS liveliness lease) is lost at the next Expire,
// as it is at once by WorkerLost (DDS reported lost liveliness) or WorkerGone (a clean
// exit, after which it is forgotten). A lost worker's batches go back to pending and it
// gets nothing more. Assign never gives work to a worker whose lease has run out even if
// Expire has not been called since. A lost worker heard from again is re-admitted as
// fresh, holding nothing: its old batches were returned; results it still sends for them
// count if their items are new, else they are duplicates.
//
// Deadlines. A batch not done by its deadline is taken back by Expire (its worker stays
// alive: it may merely be slow) and goes back to pending, remembering the worker it was
// taken from. When it is assigned again, any other worker with credit is preferred; the
// same worker gets it (with a new epoch) only when no other worker has credit then.
//
// Order and fairness. Assign hands out one batch at a time until no batch is pending or
// no worker has credit. The batch comes from the jobs round-robin, in the order the jobs
// were first submitted (their first AddRound): after a batch of job A, the next is the
// next job after A with pending work, so a big job does not starve a small one. Within a
// job, the batch comes from its earliest round with pending work, and within a round
// returned batches (taken back from lost or late workers, lowest batch id first) come
// before batches never assigned (in item order): so the rounds finish in planning order
// as far as the workers allow, and a returned batch of an earlier round goes out before
// any new batch of a later one. Each batch goes to the eligible worker with the most free credit (ties: the
// smallest id), which spreads work across workers. All containers are ordered: the same
// calls give the same assignments and events.
//
// Time. `now` is the caller's steady clock and must not decrease from call to call. A
// deadline or lease at exactly `now` has passed.
//
// Errors (docs/conventions.md §5). Whatever comes from other processes — worker ids,
// job ids, rounds, batch ids, epochs, item indices in results, slot counts — is never an
// exception: unknown or out-of-range values are outcomes (ResultStatus::kUnknown…,
// `false` returns). Misuse by the caller (rounds not increasing, removing a job that
// still has an open round) throws
// std::logic_error; a bad config throws std::invalid_argument; a broken invariant of the
// Dispatcher itself aborts with file and line.
//
// Not thread-safe: one thread owns a Dispatcher (the service's DDS loop).

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace dtgrasp::dispatch {

using Clock = std::chrono::steady_clock;
using Time = Clock::time_point;
using Duration = Clock::duration;

using JobId = std::string;
using WorkerId = std::string;
/// Unique within a Dispatcher (never reused, also across jobs and rounds).
using BatchId = std::uint64_t;
/// 0 = never assigned; grows by one on each (re)assignment of the batch.
using Epoch = std::uint32_t;
/// A job's planning round; increases from one AddRound of the job to the next.
using RoundId = std::uint32_t;
/// An item (candidate) of a round, in [0, item_count).
using ItemIndex = std::uint32_t;

/// Configuration of a Dispatcher. Plain data with defaults (docs/conventions.md §8).
struct DispatchConfig {
  /// Items (candidates) per batch, [1, 10000].
  std::size_t batch_size = 16;
  /// A batch of n items is due deadline_base + deadline_per_item × n after it is assigned;
  /// deadline_base in (0, 86400] s, deadline_per_item in [0, 3600] s.
  Duration deadline_base = std::chrono::seconds(10);
  Duration deadline_per_item = std::chrono::seconds(2);
  /// A worker not heard from (no status, no result) for this long is lost, (0, 86400] s.
  Duration worker_timeout = std::chrono::seconds(3);
  /// Most batches one worker holds at once, whatever slots it announces, [1, 1000].
  std::size_t max_batches_per_worker = 4;

  /// Throws std::invalid_argument naming the first field out of range, e.g.
  /// "DispatchConfig.batch_size = 0 is out of range [1, 10000]".
  void Validate() const;
  /// deadline_base + deadline_per_item × items.
  Duration Deadline(std::size_t items) const { return deadline_base + deadline_per_item * items; }
};

/// How a round is cut into batches, when not as DispatchConfig says: a round of items
/// that each stand for many simulations (the refinement of a grasp: a local search of up
/// to tens of simulations, one after the other) is cut finer, so that its few items spread
/// over the workers, and its deadlines count each item as `item_weight` items.
struct RoundShape {
  /// Items per batch, [1, 10000]; 0: DispatchConfig::batch_size.
  std::size_t batch_size = 0;
  /// What one item counts for in a batch's deadline (deadline_base + deadline_per_item ×
  /// items × item_weight), [1, 100000].
  std::size_t item_weight = 1;
};

/// One batch handed to one worker: publish it to the worker.
struct Assignment {
  WorkerId worker;
  JobId job;
  RoundId round = 0;
  BatchId batch = 0;
  Epoch epoch = 0;               ///< >= 1; > 1 for a reassignment
  std::vector<ItemIndex> items;  ///< ascending; the batch's items that have no result yet
  Time deadline;                 ///< taken back by Expire at or after this time
  bool operator==(const Assignment&) const = default;
};

/// Something Expire, WorkerLost or WorkerGone did, one log line each (ToString).
struct Event {
  enum class Kind {
    kWorkerLost,      ///< lease ran out or WorkerLost: the worker gets nothing until heard again
    kWorkerGone,      ///< WorkerGone: the worker is forgotten
    kBatchReturned,   ///< a lost or gone worker's batch went back to pending
    kDeadlinePassed,  ///< a batch not done by its deadline was taken back (its worker stays)
  };
  Kind kind = Kind::kWorkerLost;
  WorkerId worker;
  /// The batch, for kBatchReturned and kDeadlinePassed (empty / 0 otherwise).
  JobId job;
  RoundId round = 0;
  BatchId batch = 0;
  Epoch epoch = 0;  ///< the epoch the worker held
  bool operator==(const Event&) const = default;
};

/// One line, e.g. "deadline passed: worker w1 job j round 2 batch 7 epoch 1".
std::string ToString(const Event& event);

enum class ResultStatus {
  kNew,           ///< the first result for (job, round, item): counted; forward and store it
  kDuplicate,     ///< the item already has a result: ignore this one
  kUnknownJob,    ///< no such job (never added, cancelled or removed)
  kUnknownRound,  ///< not a round of the job the Dispatcher has (never added, or complete and forgotten)
  kUnknownBatch,  ///< no such batch in that round
  kUnknownItem,   ///< the item is not one of that batch's
};

/// "new", "duplicate", "unknown job", "unknown round", "unknown batch", "unknown item".
const char* ToString(ResultStatus status);

/// What one result did.
struct ResultOutcome {
  ResultStatus status = ResultStatus::kUnknownJob;
  /// The worker is not known (never sent a status, or gone). Its result is judged like
  /// any other (results are valid whoever computed them), but it is not admitted.
  bool unknown_worker = false;
  /// The epoch is not the batch's latest (a late answer to an earlier assignment, or an
  /// epoch never assigned). Set only for the statuses kNew and kDuplicate.
  bool other_epoch = false;
  /// This result completed its batch (its holder, if any, has the credit back).
  bool batch_done = false;
  /// This result completed its round (`round`; earlier rounds may still be open): true
  /// for exactly one result of each round with items (a round of 0 items is complete at
  /// AddRound).
  bool round_complete = false;
};

/// What the results of one batch did (OnBatchResults).
struct BatchResultsOutcome {
  std::vector<ResultStatus> status;  ///< per item, in the order given
  std::size_t new_items = 0;         ///< how many are kNew
  bool unknown_worker = false;       ///< as ResultOutcome
  bool other_epoch = false;          ///< as ResultOutcome, for any item
  bool batch_done = false;           ///< one of them completed the batch
  bool round_complete = false;       ///< one of them completed the round
};

/// A job's earliest open round; when no round is open, its last round (complete).
struct JobProgress {
  JobId job;
  RoundId round = 0;
  std::size_t items = 0;       ///< item_count of the round
  std::size_t items_done = 0;  ///< items with a result
  std::size_t batches = 0;
  std::size_t batches_done = 0;
  std::size_t batches_outstanding = 0;  ///< held by a worker
  std::size_t batches_pending = 0;      ///< waiting for a worker (never assigned or taken back)
  Time started;                         ///< the `now` of its AddRound
  std::size_t open_rounds = 0;          ///< rounds of the job not complete, this one included
  bool complete() const { return items_done == items; }
};

enum class WorkerState {
  kAlive,  ///< heard from within worker_timeout: may get work
  kLost,   ///< lease ran out or WorkerLost: gets nothing until heard again
};

struct WorkerInfo {
  WorkerId worker;
  WorkerState state = WorkerState::kAlive;
  std::uint32_t slots = 0;           ///< last announced capacity
  std::size_t outstanding = 0;       ///< batches it holds now
  std::size_t items_done = 0;        ///< kNew results it sent, since it was first seen
  std::size_t deadlines_missed = 0;  ///< batches taken back from it at their deadline
  Time last_heard;
  bool operator==(const WorkerInfo&) const = default;
};

/// An outstanding batch, for monitoring.
struct OutstandingBatch {
  BatchId batch = 0;
  WorkerId worker;
  JobId job;
  RoundId round = 0;
  Epoch epoch = 0;
  std::size_t items_left = 0;  ///< its items without a result
  Time deadline;
  bool operator==(const OutstandingBatch&) const = default;
};

class Dispatcher {
 public:
  /// Throws std::invalid_argument for a bad config (DispatchConfig::Validate).
  explicit Dispatcher(const DispatchConfig& config = {});

  const DispatchConfig& config() const { return config_; }

  // --- Jobs (calls of the service itself: misuse throws std::logic_error) ---

  /// Registers items 0..item_count-1 of `job`'s round `round` and makes them pending,
  /// after the pending batches of the job's earlier open rounds. A new job joins the
  /// round-robin order at its end. A round of 0 items is complete at once. Throws
  /// std::logic_error, changing nothing, when `round` is not greater than the job's last
  /// round, and std::invalid_argument for a shape out of its ranges.
  void AddRound(const JobId& job, RoundId round, std::uint32_t item_count, Time now, const RoundShape& shape = {});

  /// Drops the job's pending and outstanding work and forgets it: its workers have their
  /// credit back, and late results for it are kUnknownJob. Returns false (and does
  /// nothing) for an unknown job (a cancel request is network input).
  bool CancelJob(const JobId& job);

  /// Forgets a job whose rounds are all complete. Returns false for an unknown job;
  /// throws std::logic_error for a job with an open round (CancelJob that).
  bool RemoveJob(const JobId& job);

  // --- Workers (network input: never throws) ---

  /// A heartbeat: `worker` can hold `slots` batches at once (its capacity; 0 = send it
  /// nothing for now). Admits an unknown worker and re-admits a lost one, holding
  /// nothing. Returns true when it did either (the worker joined), false for a worker
  /// already alive.
  bool WorkerStatus(const WorkerId& worker, std::uint32_t slots, Time now);

  /// DDS reported lost liveliness: the worker's batches go back to pending (events
  /// kWorkerLost, then kBatchReturned per batch by batch id). No events for an unknown
  /// or already lost worker. (No `now`: nothing of it depends on the time.)
  std::vector<Event> WorkerLost(const WorkerId& worker);

  /// A clean exit: as WorkerLost (kWorkerGone instead of kWorkerLost), and the worker is
  /// forgotten (a later status admits it as new). No events for an unknown worker.
  std::vector<Event> WorkerGone(const WorkerId& worker);

  // --- The dispatch loop ---

  /// Takes back what is due at `now`: workers not heard from for worker_timeout are lost
  /// (by worker id: kWorkerLost, kBatchReturned...), then batches whose deadline is at or
  /// before `now` go back to pending (by batch id: kDeadlinePassed).
  std::vector<Event> Expire(Time now);

  /// Hands pending batches to workers with credit, by the rules above, until none is
  /// pending or no alive worker (lease not run out at `now`) has credit. Publish each.
  std::vector<Assignment> Assign(Time now);

  /// A result for one item. Counts as hearing from `worker` (re-admits it if lost). See
  /// ResultStatus: anything unknown or out of range is a status, never an exception.
  /// `epoch` only sets other_epoch.
  ResultOutcome OnResult(const WorkerId& worker, const JobId& job, RoundId round, BatchId batch, Epoch epoch,
                         ItemIndex item, Time now);

  /// OnResult for each of `items`, in order.
  BatchResultsOutcome OnBatchResults(const WorkerId& worker, const JobId& job, RoundId round, BatchId batch,
                                     Epoch epoch, const std::vector<ItemIndex>& items, Time now);

  // --- Queries ---

  /// Whether every round of `job` added so far has every result (false for an unknown
  /// job): Progress(job)->complete().
  bool RoundComplete(const JobId& job) const;
  /// The job's earliest open round (or its last, complete), or nullopt for an unknown job.
  std::optional<JobProgress> Progress(const JobId& job) const;
  /// Progress of every job, in round-robin (submission) order.
  std::vector<JobProgress> Jobs() const;
  /// The earliest time at which Expire has something to do: the first deadline of an
  /// outstanding batch or the first lease of an alive worker to run out; nullopt when
  /// there is neither (the service may wait for messages alone).
  std::optional<Time> NextDeadline() const;
  /// Every known worker, by id.
  std::vector<WorkerInfo> Workers() const;
  /// Every outstanding batch, by batch id.
  std::vector<OutstandingBatch> Outstanding() const;

 private:
  enum class BatchState { kPending, kOutstanding, kDone };
  struct Batch {
    ItemIndex begin = 0, end = 0;  ///< its items [begin, end)
    std::size_t done = 0;          ///< of them with a result
    BatchState state = BatchState::kPending;
    Epoch epoch = 0;
    WorkerId holder;    ///< when outstanding
    WorkerId previous;  ///< the worker it was last taken from ("" = none)
    Time deadline;      ///< when outstanding
  };
  struct Round {
    std::vector<bool> item_done;
    std::size_t items_done = 0;
    BatchId first_batch = 0;  ///< the round's batches are ids first_batch + index
    std::vector<Batch> batches;
    std::size_t batches_done = 0;
    std::size_t batches_outstanding = 0;
    std::set<std::size_t> returned;  ///< pending batches taken back, by index
    std::size_t next_fresh = 0;      ///< batches from here on were never assigned
    std::size_t item_weight = 1;     ///< RoundShape::item_weight
    Time started;
    bool complete() const { return items_done == item_done.size(); }
  };
  struct Job {
    std::uint64_t order = 0;  ///< position in the round-robin (submission order)
    RoundId last = 0;         ///< the round added last
    /// By round: the earliest open one and every later one (the last is kept when complete).
    std::map<RoundId, Round> rounds;
  };
  /// Where an outstanding batch is.
  struct Place {
    JobId job;
    RoundId round = 0;
  };
  struct Worker {
    std::uint32_t slots = 0;
    WorkerState state = WorkerState::kAlive;
    std::set<BatchId> held;
    std::size_t items_done = 0;
    std::size_t deadlines_missed = 0;
    Time last_heard;
  };

  /// The job's next pending batch (its earliest round with one; there returned first,
  /// then fresh) as (round, index), if any.
  static std::optional<std::pair<RoundId, std::size_t>> NextPending(Job& job);
  /// The worker a batch goes to now, or nullptr when no alive worker has credit.
  const WorkerId* PickWorker(const Batch& batch, Time now) const;
  std::size_t Credit(const Worker& worker) const;
  bool LeaseRunOut(const Worker& worker, Time now) const;
  void HearFrom(Worker& worker, Time now);
  /// Takes the outstanding batch `index` of `round` from its holder back to pending.
  void TakeBack(Round& round, std::size_t index);
  /// Drops the outstanding batch `index` of `round` from its holder's books and the index
  /// outstanding_ (it is done, taken back or cancelled); returns the holder.
  WorkerId Release(Round& round, std::size_t index);
  /// Forgets the job's complete rounds that have no open round before them, but the last.
  static void Forget(Job& job);
  /// The round of an outstanding batch.
  Round& RoundOf(const Place& place) { return jobs_.at(place.job).rounds.at(place.round); }
  const Round& RoundOf(const Place& place) const { return jobs_.at(place.job).rounds.at(place.round); }
  /// The worker's batches back to pending; kWorkerLost or kWorkerGone, then kBatchReturned.
  std::vector<Event> Lose(const WorkerId& id, Worker& worker, Event::Kind kind);
  JobProgress MakeProgress(const JobId& id, const Job& job) const;

  DispatchConfig config_;
  std::map<JobId, Job> jobs_;
  std::map<std::uint64_t, JobId> order_;  ///< round-robin order -> job
  std::uint64_t next_order_ = 0;
  std::optional<std::uint64_t> last_served_;  ///< order of the job that got the last batch
  std::map<WorkerId, Worker> workers_;
  std::map<BatchId, Place> outstanding_;  ///< outstanding batch -> its job and round
  BatchId next_batch_ = 1;
};

}  // namespace dtgrasp::dispatch
