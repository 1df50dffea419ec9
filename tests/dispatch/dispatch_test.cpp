#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "dispatch/dispatcher.h"
#include "fixture/fixture.h"

namespace dtgrasp::dispatch {
namespace {

using namespace std::chrono_literals;

/// The simulated clock: `t` after its epoch.
Time At(Duration t) { return Time{} + t; }

std::vector<ItemIndex> Range(ItemIndex begin, ItemIndex end) {
  std::vector<ItemIndex> items;
  for (ItemIndex i = begin; i < end; ++i) items.push_back(i);
  return items;
}

/// At `t0`, worker "a" announces `slots` and job "job" adds round 1 of `items`: the first
/// Assign.
std::vector<Assignment> OneWorkerOneJob(Dispatcher& d, std::uint32_t slots, std::uint32_t items, Time t0) {
  d.WorkerStatus("a", slots, t0);
  d.AddRound("job", 1, items, t0);
  return d.Assign(t0);
}

std::vector<WorkerId> WorkersOf(const std::vector<Assignment>& assignments) {
  std::vector<WorkerId> out;
  for (const Assignment& a : assignments) out.push_back(a.worker);
  return out;
}

std::size_t OutstandingOf(const Dispatcher& d, const WorkerId& worker) {
  for (const WorkerInfo& w : d.Workers()) {
    if (w.worker == worker) return w.outstanding;
  }
  ADD_FAILURE() << "no worker " << worker;
  return 0;
}

/// What WorkerLost(worker) says when the worker held `batches` of job "job", (round, batch)
/// by batch id, each at epoch 1.
std::vector<Event> LostHolding(const WorkerId& worker,
                               const std::vector<std::pair<RoundId, BatchId>>& batches) {
  std::vector<Event> events = {{Event::Kind::kWorkerLost, worker, "", 0, 0, 0}};
  for (const auto& [round, batch] : batches) {
    events.push_back({Event::Kind::kBatchReturned, worker, "job", round, batch, 1});
  }
  return events;
}

/// What the service would keep: every kNew item, which must be new to it too, and how
/// often each round was reported complete.
class Ledger {
 public:
  /// `from` answers `items` of assignment `a` (its job, round, batch, epoch) at `now`.
  BatchResultsOutcome Send(Dispatcher& d, const WorkerId& from, const Assignment& a,
                           const std::vector<ItemIndex>& items, Time now) {
    const BatchResultsOutcome out = d.OnBatchResults(from, a.job, a.round, a.batch, a.epoch, items, now);
    EXPECT_EQ(out.status.size(), items.size());
    const auto key = std::make_pair(a.job, a.round);
    std::size_t fresh = 0;
    for (std::size_t i = 0; i < out.status.size(); ++i) {
      if (out.status[i] == ResultStatus::kNew) {
        ++fresh;
        EXPECT_TRUE(counted_[key].insert(items[i]).second)
            << "item " << items[i] << " of " << a.job << " round " << a.round << " counted twice";
      } else if (out.status[i] == ResultStatus::kDuplicate) {
        EXPECT_TRUE(counted_[key].count(items[i])) << "a duplicate of an item never counted: " << items[i];
      }
    }
    EXPECT_EQ(out.new_items, fresh);
    if (out.round_complete) ++completions_[key];
    return out;
  }
  /// The assigned worker answers all of `a`.
  BatchResultsOutcome Answer(Dispatcher& d, const Assignment& a, Time now) {
    return Send(d, a.worker, a, a.items, now);
  }
  std::size_t Counted(const JobId& job, RoundId round) const {
    const auto it = counted_.find({job, round});
    return it == counted_.end() ? 0 : it->second.size();
  }
  int Completions(const JobId& job, RoundId round) const {
    const auto it = completions_.find({job, round});
    return it == completions_.end() ? 0 : it->second;
  }

 private:
  std::map<std::pair<JobId, RoundId>, std::set<ItemIndex>> counted_;
  std::map<std::pair<JobId, RoundId>, int> completions_;
};

/// Expire, Assign and answer everything at once, a second apart, until nothing is left to
/// assign; returns the assignments made.
std::vector<Assignment> Drain(Dispatcher& d, Ledger& ledger, Time& now) {
  std::vector<Assignment> all;
  while (true) {
    d.Expire(now);
    const std::vector<Assignment> assignments = d.Assign(now);
    if (assignments.empty()) return all;
    for (const Assignment& a : assignments) {
      d.WorkerStatus(a.worker, 100, now);  // its heartbeat: the lease stays fresh
      ledger.Answer(d, a, now);
    }
    all.insert(all.end(), assignments.begin(), assignments.end());
    now += 1s;
  }
}

// A round of heavy items (refinements: tens of simulations each) is cut into batches of
// its own size and given deadlines that count each item as its weight; the next round
// of the same job is cut as the config says again.
TEST(DispatcherTest, ARoundsShapeSetsItsBatchSizeAndItsDeadlinesWeight) {
  DispatchConfig config;
  config.batch_size = 16;
  config.deadline_base = 2s;
  config.deadline_per_item = 100ms;
  config.worker_timeout = 100s;  // slow, not lost
  config.max_batches_per_worker = 100;
  Dispatcher d(config);
  Ledger ledger;
  const Time t0 = At(1s);
  d.WorkerStatus("a", 100, t0);
  d.WorkerStatus("b", 100, t0);
  d.AddRound("job", 1, 3, t0, RoundShape{1, 40});
  std::vector<Assignment> as = d.Assign(t0);
  ASSERT_EQ(as.size(), 3u);
  for (std::size_t i = 0; i < as.size(); ++i) {
    EXPECT_EQ(as[i].items, std::vector<ItemIndex>{static_cast<ItemIndex>(i)});
    EXPECT_EQ(as[i].deadline, t0 + 2s + 40 * 100ms);  // 1 item weighing 40
  }
  EXPECT_EQ(WorkersOf(as), (std::vector<WorkerId>{"a", "b", "a"}));  // spread over the workers
  // Its deadlines pass as weighed: not at 5.9 s, at 6 s.
  EXPECT_TRUE(d.Expire(t0 + 5900ms).empty());
  EXPECT_EQ(d.Expire(t0 + 6s).size(), 3u);
  Time now = t0 + 6s;
  Drain(d, ledger, now);
  EXPECT_EQ(ledger.Completions("job", 1), 1);

  d.AddRound("job", 2, 20, now);
  as = d.Assign(now);
  ASSERT_EQ(as.size(), 2u);
  EXPECT_EQ(as[0].items, Range(0, 16));
  EXPECT_EQ(as[0].deadline, now + 2s + 16 * 100ms);
  EXPECT_EQ(as[1].items, Range(16, 20));

  DTGRASP_EXPECT_THROWS_MESSAGE(d.AddRound("job", 3, 1, now, RoundShape{10001, 1}), std::invalid_argument,
                                "RoundShape.batch_size = 10001 is out of range");
  DTGRASP_EXPECT_THROWS_MESSAGE(d.AddRound("job", 3, 1, now, RoundShape{1, 0}), std::invalid_argument,
                                "RoundShape.item_weight = 0 is out of range [1, 100000]");
}

TEST(DispatcherTest, OneWorkerGetsEveryItemOnceInBatches) {
  DispatchConfig config;
  config.max_batches_per_worker = 100;
  Dispatcher d(config);
  Ledger ledger;
  const Time t0 = At(5s);
  EXPECT_TRUE(d.WorkerStatus("w", 100, t0));
  EXPECT_FALSE(d.WorkerStatus("w", 100, t0));
  d.AddRound("job", 1, 100, t0);

  const std::vector<Assignment> as = d.Assign(t0);
  ASSERT_EQ(as.size(), 7u);  // 6 x 16 + 4
  std::set<BatchId> ids;
  for (std::size_t k = 0; k < as.size(); ++k) {
    const ItemIndex begin = static_cast<ItemIndex>(16 * k);
    EXPECT_EQ(as[k].worker, "w");
    EXPECT_EQ(as[k].job, "job");
    EXPECT_EQ(as[k].round, 1u);
    EXPECT_EQ(as[k].epoch, 1u);
    EXPECT_EQ(as[k].items, Range(begin, std::min<ItemIndex>(begin + 16, 100)));
    EXPECT_EQ(as[k].deadline, t0 + 10s + 2s * as[k].items.size());
    ids.insert(as[k].batch);
  }
  EXPECT_EQ(ids.size(), as.size());
  EXPECT_TRUE(d.Assign(t0).empty());
  std::optional<JobProgress> p = d.Progress("job");
  ASSERT_TRUE(p);
  EXPECT_EQ(p->items, 100u);
  EXPECT_EQ(p->batches, 7u);
  EXPECT_EQ(p->batches_outstanding, 7u);
  EXPECT_EQ(p->batches_pending, 0u);
  EXPECT_EQ(p->started, t0);

  for (std::size_t k = 0; k + 1 < as.size(); ++k) {
    const BatchResultsOutcome r = ledger.Answer(d, as[k], t0 + 1s);
    EXPECT_EQ(r.new_items, 16u);
    EXPECT_TRUE(r.batch_done);
    EXPECT_FALSE(r.round_complete);
    EXPECT_FALSE(r.other_epoch);
  }
  EXPECT_FALSE(d.RoundComplete("job"));
  EXPECT_EQ(d.Progress("job")->items_done, 96u);
  const BatchResultsOutcome last = ledger.Answer(d, as.back(), t0 + 2s);
  EXPECT_EQ(last.new_items, 4u);
  EXPECT_TRUE(last.round_complete);
  EXPECT_TRUE(d.RoundComplete("job"));
  EXPECT_EQ(ledger.Counted("job", 1), 100u);
  EXPECT_EQ(ledger.Completions("job", 1), 1);
  EXPECT_TRUE(d.Outstanding().empty());
  ASSERT_EQ(d.Workers().size(), 1u);
  EXPECT_EQ(d.Workers()[0].items_done, 100u);
  EXPECT_EQ(d.Workers()[0].outstanding, 0u);
  EXPECT_EQ(d.Workers()[0].last_heard, t0 + 2s);
}

TEST(DispatcherTest, LostWorkersBatchesGoToTheOtherWithANewEpoch) {
  Dispatcher d;  // batches of 16, at most 4 per worker
  Ledger ledger;
  Time now = At(0s);
  d.WorkerStatus("a", 2, now);
  d.WorkerStatus("b", 2, now);
  d.AddRound("job", 1, 16 * 6, now);
  const std::vector<Assignment> first = d.Assign(now);
  ASSERT_EQ(first.size(), 4u);
  EXPECT_EQ(WorkersOf(first), (std::vector<WorkerId>{"a", "b", "a", "b"}));  // spread, not piled

  // a answers half of its first batch, then DDS reports it lost.
  ledger.Send(d, "a", first[0], Range(0, 8), now);
  const std::vector<Event> events = d.WorkerLost("a");
  EXPECT_EQ(events, LostHolding("a", {{1, first[0].batch}, {1, first[2].batch}}));
  EXPECT_EQ(ToString(events[1]),
            "batch returned: worker a job job round 1 batch " + std::to_string(first[0].batch) + " epoch 1");
  EXPECT_TRUE(d.WorkerLost("a").empty());
  EXPECT_EQ(d.Workers()[0].state, WorkerState::kLost);
  EXPECT_TRUE(d.Assign(now).empty());  // b is full, a is lost

  // b finishes its own and gets a's batches first (ahead of never-assigned ones), epoch 2,
  // only the items without a result.
  now += 1s;
  ledger.Answer(d, first[1], now);
  ledger.Answer(d, first[3], now);
  const std::vector<Assignment> second = d.Assign(now);
  ASSERT_EQ(second.size(), 2u);
  EXPECT_EQ(WorkersOf(second), (std::vector<WorkerId>{"b", "b"}));
  EXPECT_EQ(second[0].batch, first[0].batch);
  EXPECT_EQ(second[0].epoch, 2u);
  EXPECT_EQ(second[0].items, Range(8, 16));
  EXPECT_EQ(second[0].deadline, now + 10s + 2s * 8);
  EXPECT_EQ(second[1].batch, first[2].batch);
  EXPECT_EQ(second[1].epoch, 2u);
  for (const Assignment& a : second) ledger.Answer(d, a, now);
  Drain(d, ledger, now);
  EXPECT_TRUE(d.RoundComplete("job"));
  EXPECT_EQ(ledger.Counted("job", 1), 96u);
  EXPECT_EQ(ledger.Completions("job", 1), 1);
}

TEST(DispatcherTest, SilentWorkerIsLostAfterTheTimeout) {
  Dispatcher d;  // worker_timeout 3 s
  Ledger ledger;
  Time now = At(0s);
  d.WorkerStatus("a", 1, now);
  d.WorkerStatus("b", 1, now);
  d.AddRound("job", 1, 64, now);
  const std::vector<Assignment> first = d.Assign(now);
  ASSERT_EQ(WorkersOf(first), (std::vector<WorkerId>{"a", "b"}));
  EXPECT_EQ(d.NextDeadline(), now + 3s);  // both leases

  // b keeps sending heartbeats; a is silent.
  d.WorkerStatus("b", 1, now + 2s);
  EXPECT_EQ(d.NextDeadline(), now + 3s);  // a's lease
  EXPECT_TRUE(d.Expire(now + 2999ms).empty());
  ledger.Answer(d, first[1], now + 3s);

  const std::vector<Event> events = d.Expire(now + 3s);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].kind, Event::Kind::kWorkerLost);
  EXPECT_EQ(events[0].worker, "a");
  EXPECT_EQ(ToString(events[0]), "worker lost: a");
  EXPECT_EQ(events[1].kind, Event::Kind::kBatchReturned);
  EXPECT_EQ(events[1].batch, first[0].batch);

  now += 3s;
  const std::vector<Assignment> next = d.Assign(now);
  ASSERT_EQ(next.size(), 1u);
  EXPECT_EQ(next[0].worker, "b");
  EXPECT_EQ(next[0].batch, first[0].batch);  // a's batch before the never-assigned ones
  EXPECT_EQ(next[0].epoch, 2u);
  ledger.Answer(d, next[0], now);
  Drain(d, ledger, now);
  EXPECT_TRUE(d.RoundComplete("job"));
  EXPECT_EQ(ledger.Counted("job", 1), 64u);
  EXPECT_EQ(ledger.Completions("job", 1), 1);
  EXPECT_EQ(OutstandingOf(d, "a"), 0u);
}

TEST(DispatcherTest, AssignSkipsAWorkerWhoseLeaseRanOutBeforeExpire) {
  Dispatcher d;  // worker_timeout 3 s
  d.WorkerStatus("a", 1, At(0s));
  d.WorkerStatus("b", 1, At(2s));
  d.AddRound("job", 1, 32, At(3s));
  EXPECT_EQ(WorkersOf(d.Assign(At(3s))), (std::vector<WorkerId>{"b"}));
  EXPECT_EQ(d.Progress("job")->batches_pending, 1u);
  EXPECT_EQ(d.Workers()[0].state, WorkerState::kAlive);  // lost only at the next Expire
  EXPECT_EQ(d.Expire(At(3s)).size(), 1u);
  EXPECT_EQ(d.Workers()[0].state, WorkerState::kLost);
}

TEST(DispatcherTest, StalledWorkerPastItsDeadlineIsRelievedAndItsLateResultsCountOnce) {
  DispatchConfig config;
  config.worker_timeout = 600s;  // a lease longer than the deadline: the deadline acts first
  Dispatcher d(config);
  Ledger ledger;
  const Time t0 = At(0s);
  d.WorkerStatus("a", 1, t0);
  d.WorkerStatus("b", 1, t0);
  d.AddRound("job", 1, 32, t0);
  const std::vector<Assignment> first = d.Assign(t0);
  ASSERT_EQ(WorkersOf(first), (std::vector<WorkerId>{"a", "b"}));
  const Time due = t0 + 10s + 2s * 16;
  EXPECT_EQ(first[0].deadline, due);
  ledger.Answer(d, first[1], t0 + 1s);  // b is done; a stalls (SIGSTOP)
  EXPECT_EQ(d.NextDeadline(), due);

  EXPECT_TRUE(d.Expire(due - 1ns).empty());
  const std::vector<Event> events = d.Expire(due);
  const std::vector<Event> expected = {{Event::Kind::kDeadlinePassed, "a", "job", 1, first[0].batch, 1}};
  EXPECT_EQ(events, expected);
  EXPECT_EQ(ToString(events[0]),
            "deadline passed: worker a job job round 1 batch " + std::to_string(first[0].batch) + " epoch 1");
  EXPECT_EQ(d.Workers()[0].state, WorkerState::kAlive);  // only slow, not lost
  EXPECT_EQ(d.Workers()[0].deadlines_missed, 1u);

  // Both have credit; the batch goes to b, not back to a.
  const std::vector<Assignment> second = d.Assign(due);
  ASSERT_EQ(second.size(), 1u);
  EXPECT_EQ(second[0].worker, "b");
  EXPECT_EQ(second[0].epoch, 2u);
  EXPECT_EQ(second[0].items, first[0].items);
  EXPECT_EQ(d.Progress("job")->batches_outstanding, 1u);

  // b answers half; a resumes and answers its old batch: half duplicates, half new.
  ledger.Send(d, "b", second[0], Range(0, 8), due + 1s);
  const BatchResultsOutcome late = ledger.Send(d, "a", first[0], first[0].items, due + 2s);
  EXPECT_EQ(late.new_items, 8u);
  EXPECT_TRUE(late.other_epoch);
  EXPECT_TRUE(late.batch_done);
  EXPECT_TRUE(late.round_complete);
  EXPECT_EQ(std::count(late.status.begin(), late.status.end(), ResultStatus::kDuplicate), 8);
  EXPECT_EQ(OutstandingOf(d, "b"), 0u);  // the credit went back to the holder, b
  // b's own answer now comes too late to count.
  const BatchResultsOutcome rest = ledger.Send(d, "b", second[0], Range(8, 16), due + 3s);
  EXPECT_EQ(rest.new_items, 0u);
  EXPECT_FALSE(rest.round_complete);
  EXPECT_FALSE(rest.other_epoch);
  EXPECT_EQ(ledger.Counted("job", 1), 32u);
  EXPECT_EQ(ledger.Completions("job", 1), 1);
}

TEST(DispatcherTest, OnlyWorkerGetsItsLateBatchAgainWithANewEpoch) {
  Dispatcher d;
  const Time t0 = At(0s);
  const std::vector<Assignment> first = OneWorkerOneJob(d, 1, 10, t0);
  ASSERT_EQ(first.size(), 1u);
  d.WorkerStatus("a", 1, first[0].deadline);
  EXPECT_EQ(d.Expire(first[0].deadline).size(), 1u);
  const std::vector<Assignment> again = d.Assign(first[0].deadline);
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].worker, "a");
  EXPECT_EQ(again[0].batch, first[0].batch);
  EXPECT_EQ(again[0].epoch, 2u);
}

TEST(DispatcherTest, BatchAnsweredTwiceGivesDuplicates) {
  Dispatcher d;
  Ledger ledger;
  const Time t0 = At(0s);
  const std::vector<Assignment> as = OneWorkerOneJob(d, 4, 40, t0);
  ASSERT_EQ(as.size(), 3u);
  EXPECT_EQ(ledger.Answer(d, as[0], t0).new_items, 16u);
  const BatchResultsOutcome again = ledger.Answer(d, as[0], t0);
  EXPECT_EQ(again.new_items, 0u);
  EXPECT_FALSE(again.batch_done);
  EXPECT_EQ(again.status, std::vector<ResultStatus>(16, ResultStatus::kDuplicate));
  const ResultOutcome one = d.OnResult("a", "job", 1, as[0].batch, as[0].epoch, 3, t0);
  EXPECT_EQ(one.status, ResultStatus::kDuplicate);
  EXPECT_FALSE(one.other_epoch);
  EXPECT_EQ(d.Progress("job")->items_done, 16u);
  EXPECT_EQ(OutstandingOf(d, "a"), 2u);
}

TEST(DispatcherTest, WorkerStartedAfterTheJobBeganTakesWork) {
  Dispatcher d;
  Ledger ledger;
  Time now = At(0s);
  const std::vector<Assignment> first = OneWorkerOneJob(d, 1, 16 * 5, now);
  EXPECT_EQ(WorkersOf(first), (std::vector<WorkerId>{"a"}));
  now += 1s;
  EXPECT_TRUE(d.WorkerStatus("late", 3, now));
  const std::vector<Assignment> second = d.Assign(now);
  EXPECT_EQ(WorkersOf(second), (std::vector<WorkerId>{"late", "late", "late"}));
  ledger.Answer(d, first[0], now);
  for (const Assignment& a : second) ledger.Answer(d, a, now);
  Drain(d, ledger, now);
  EXPECT_TRUE(d.RoundComplete("job"));
  EXPECT_EQ(ledger.Counted("job", 1), 80u);
}

TEST(DispatcherTest, BadResultsAreOutcomes) {
  Dispatcher d;
  const Time t0 = At(0s);
  d.WorkerStatus("a", 4, t0);
  d.AddRound("job", 1, 20, t0);  // batches: items 0-15 and 16-19
  d.AddRound("other", 7, 16, t0);
  const std::vector<Assignment> as = d.Assign(t0);
  ASSERT_EQ(as.size(), 3u);
  const BatchId b0 = as[0].job == "job" ? as[0].batch : as[1].batch;
  const auto status = [&](const WorkerId& w, const JobId& j, RoundId r, BatchId b, ItemIndex i) {
    return d.OnResult(w, j, r, b, 1, i, t0).status;
  };
  EXPECT_EQ(status("a", "nope", 1, b0, 0), ResultStatus::kUnknownJob);
  EXPECT_EQ(status("a", "job", 0, b0, 0), ResultStatus::kUnknownRound);
  EXPECT_EQ(status("a", "job", 2, b0, 0), ResultStatus::kUnknownRound);
  EXPECT_EQ(status("a", "job", 1, 0, 0), ResultStatus::kUnknownBatch);
  EXPECT_EQ(status("a", "job", 1, ~BatchId{0}, 0), ResultStatus::kUnknownBatch);
  for (const Assignment& a : as) {
    if (a.job == "other") {
      EXPECT_EQ(status("a", "job", 1, a.batch, 0), ResultStatus::kUnknownBatch);
    }
  }
  EXPECT_EQ(status("a", "job", 1, b0, 16), ResultStatus::kUnknownItem);      // another batch's item
  EXPECT_EQ(status("a", "job", 1, b0 + 1, 20), ResultStatus::kUnknownItem);  // beyond the round
  EXPECT_EQ(status("a", "job", 1, b0 + 1, ~ItemIndex{0}), ResultStatus::kUnknownItem);
  EXPECT_EQ(d.Progress("job")->items_done, 0u);

  // A worker never seen: judged like any other, flagged, not admitted.
  const ResultOutcome stranger = d.OnResult("stranger", "job", 1, b0, 9, 0, t0);
  EXPECT_EQ(stranger.status, ResultStatus::kNew);
  EXPECT_TRUE(stranger.unknown_worker);
  EXPECT_TRUE(stranger.other_epoch);
  EXPECT_EQ(d.Workers().size(), 1u);
  EXPECT_STREQ(ToString(ResultStatus::kUnknownItem), "unknown item");

  // Unknown workers and jobs in the other calls: nothing happens.
  EXPECT_TRUE(d.WorkerLost("stranger").empty());
  EXPECT_TRUE(d.WorkerGone("stranger").empty());
  EXPECT_FALSE(d.CancelJob("nope"));
  EXPECT_FALSE(d.RemoveJob("nope"));
  EXPECT_FALSE(d.RoundComplete("nope"));
  EXPECT_FALSE(d.Progress("nope"));
}

TEST(DispatcherTest, SmallJobIsNotStarvedByABigOne) {
  Dispatcher d;  // 4 batches per worker at most
  Ledger ledger;
  Time now = At(0s);
  d.WorkerStatus("w", 4, now);
  d.AddRound("big", 1, 1000, now);
  std::vector<Assignment> held = d.Assign(now);
  ASSERT_EQ(held.size(), 4u);
  d.AddRound("small", 1, 20, now);  // submitted later: 2 batches

  std::vector<JobId> order;
  while (!d.RoundComplete("small")) {
    ASSERT_LT(order.size(), 10u) << "the small job is starved";
    now += 1s;
    ledger.Answer(d, held.front(), now);  // the oldest batch is done, one credit back
    held.erase(held.begin());
    for (const Assignment& a : d.Assign(now)) {
      order.push_back(a.job);
      held.push_back(a);
    }
  }
  // One batch each in turn, starting after the job served last.
  ASSERT_GE(order.size(), 3u);
  EXPECT_EQ(std::vector<JobId>(order.begin(), order.begin() + 3),
            (std::vector<JobId>{"small", "big", "small"}));
  const std::vector<JobProgress> jobs = d.Jobs();
  ASSERT_EQ(jobs.size(), 2u);
  EXPECT_EQ(jobs[0].job, "big");  // submission order
  EXPECT_FALSE(jobs[0].complete());
  EXPECT_TRUE(jobs[1].complete());
}

TEST(DispatcherTest, WorkerNeverHoldsMoreThanItsSlotsOrTheCap) {
  Dispatcher d;  // cap 4
  Ledger ledger;
  const Time t0 = At(0s);
  d.WorkerStatus("two", 2, t0);
  d.WorkerStatus("many", 100, t0);
  d.WorkerStatus("none", 0, t0);
  d.AddRound("job", 1, 16 * 50, t0);
  const std::vector<Assignment> as = d.Assign(t0);
  EXPECT_EQ(as.size(), 6u);
  // The most free credit first: many (4), then many/two alternate as credit evens out.
  EXPECT_EQ(WorkersOf(as), (std::vector<WorkerId>{"many", "many", "many", "two", "many", "two"}));
  EXPECT_EQ(OutstandingOf(d, "two"), 2u);
  EXPECT_EQ(OutstandingOf(d, "many"), 4u);
  EXPECT_EQ(OutstandingOf(d, "none"), 0u);
  EXPECT_TRUE(d.Assign(t0).empty());

  // "two" lowers its slots to 1: it keeps its 2 and gets more only below the new limit.
  d.WorkerStatus("two", 1, t0);
  std::vector<Assignment> of_two;
  for (const Assignment& a : as) {
    if (a.worker == "two") of_two.push_back(a);
  }
  ledger.Answer(d, of_two[0], t0);
  EXPECT_TRUE(d.Assign(t0).empty());
  ledger.Answer(d, of_two[1], t0);
  EXPECT_EQ(WorkersOf(d.Assign(t0)), (std::vector<WorkerId>{"two"}));
  EXPECT_EQ(OutstandingOf(d, "two"), 1u);
}

TEST(DispatcherTest, NextDeadlineIsTheEarliestDeadlineOrLease) {
  DispatchConfig config;
  config.worker_timeout = 20s;
  config.deadline_base = 5s;
  config.deadline_per_item = 1s;
  config.batch_size = 4;
  Dispatcher d(config);
  EXPECT_FALSE(d.NextDeadline());
  d.AddRound("job", 1, 6, At(0s));
  EXPECT_FALSE(d.NextDeadline());  // pending work but no worker: nothing will expire
  d.WorkerStatus("a", 2, At(0s));
  EXPECT_EQ(d.NextDeadline(), At(20s));
  const std::vector<Assignment> as = d.Assign(At(1s));
  ASSERT_EQ(as.size(), 2u);
  EXPECT_EQ(as[1].items.size(), 2u);
  EXPECT_EQ(d.NextDeadline(), At(1s + 5s + 2s));  // the smaller batch is due first
  d.OnBatchResults("a", "job", 1, as[1].batch, as[1].epoch, as[1].items, At(2s));
  EXPECT_EQ(d.NextDeadline(), At(1s + 5s + 4s));
  d.OnBatchResults("a", "job", 1, as[0].batch, as[0].epoch, as[0].items, At(3s));
  EXPECT_EQ(d.NextDeadline(), At(3s + 20s));  // the lease, renewed by the last result
  EXPECT_EQ(d.WorkerLost("a").size(), 1u);
  EXPECT_FALSE(d.NextDeadline());
}

TEST(DispatcherTest, CancelJobDropsItsWork) {
  Dispatcher d;
  const Time t0 = At(0s);
  d.WorkerStatus("a", 4, t0);
  d.AddRound("gone", 1, 16 * 10, t0);
  d.AddRound("kept", 1, 16 * 10, t0);
  const std::vector<Assignment> as = d.Assign(t0);
  ASSERT_EQ(as.size(), 4u);
  EXPECT_TRUE(d.CancelJob("gone"));
  EXPECT_FALSE(d.CancelJob("gone"));
  EXPECT_FALSE(d.Progress("gone"));
  EXPECT_EQ(OutstandingOf(d, "a"), 2u);  // the credit of its batches is back
  for (const OutstandingBatch& o : d.Outstanding()) EXPECT_EQ(o.job, "kept");
  for (const Assignment& a : d.Assign(t0)) EXPECT_EQ(a.job, "kept");
  EXPECT_EQ(OutstandingOf(d, "a"), 4u);
  for (const Assignment& a : as) {
    const ResultOutcome r = d.OnResult("a", a.job, a.round, a.batch, a.epoch, a.items[0], t0);
    EXPECT_EQ(r.status, a.job == "gone" ? ResultStatus::kUnknownJob : ResultStatus::kNew);
  }
}

TEST(DispatcherTest, RoundsFollowEachOther) {
  Dispatcher d;
  Ledger ledger;
  Time now = At(0s);
  d.WorkerStatus("a", 4, now);
  d.AddRound("job", 3, 0, now);  // nothing to do: complete at once
  EXPECT_TRUE(d.RoundComplete("job"));
  EXPECT_TRUE(d.Assign(now).empty());
  DTGRASP_EXPECT_THROWS_MESSAGE(d.AddRound("job", 3, 5, now), std::logic_error, "rounds must increase");
  d.AddRound("job", 4, 5, now);
  DTGRASP_EXPECT_THROWS_MESSAGE(d.AddRound("job", 4, 5, now), std::logic_error,
                                "rounds must increase, and its last round is 4");
  DTGRASP_EXPECT_THROWS_MESSAGE(d.RemoveJob("job"), std::logic_error,
                                "its round 4 is not complete (0 of 5 items): CancelJob a running job");
  Drain(d, ledger, now);
  EXPECT_EQ(ledger.Completions("job", 4), 1);
  d.AddRound("job", 5, 5, now);
  Drain(d, ledger, now);
  EXPECT_EQ(ledger.Completions("job", 5), 1);
  // A late result of the finished round 4 is not counted against round 5.
  EXPECT_EQ(d.OnResult("a", "job", 4, 1, 1, 0, now).status, ResultStatus::kUnknownRound);
  EXPECT_TRUE(d.RemoveJob("job"));
  EXPECT_EQ(d.OnResult("a", "job", 5, 2, 1, 0, now).status, ResultStatus::kUnknownJob);
}

// --- Rounds ahead (outside greedy mode the candidates service adds every round at once) ---

TEST(DispatcherTest, TwoRoundsOutstandingGoOutInRoundOrder) {
  Dispatcher d;  // batches of 16, at most 4 per worker
  const Time t0 = At(0s);
  d.WorkerStatus("a", 4, t0);
  d.AddRound("job", 1, 20, t0);  // 2 batches
  d.AddRound("job", 2, 40, t0);  // 3 batches, before round 1 is complete
  JobProgress p = *d.Progress("job");
  EXPECT_EQ(p.round, 1u);
  EXPECT_EQ(p.open_rounds, 2u);
  EXPECT_FALSE(d.RoundComplete("job"));
  const std::vector<Assignment> as = d.Assign(t0);
  ASSERT_EQ(as.size(), 4u);
  const std::vector<std::pair<RoundId, std::vector<ItemIndex>>> expected = {
      {1, Range(0, 16)}, {1, Range(16, 20)}, {2, Range(0, 16)}, {2, Range(16, 32)}};
  for (std::size_t k = 0; k < as.size(); ++k) {
    EXPECT_EQ(as[k].round, expected[k].first) << k;
    EXPECT_EQ(as[k].items, expected[k].second) << k;
    EXPECT_EQ(as[k].epoch, 1u);
  }
  EXPECT_EQ(as[1].batch + 1, as[2].batch);  // batch ids go on across rounds
  std::vector<RoundId> rounds;
  for (const OutstandingBatch& o : d.Outstanding()) rounds.push_back(o.round);
  EXPECT_EQ(rounds, (std::vector<RoundId>{1, 1, 2, 2}));
  p = *d.Progress("job");
  EXPECT_EQ(p.batches_outstanding, 2u);  // of round 1
  EXPECT_EQ(p.batches_pending, 0u);
}

TEST(DispatcherTest, ResultsOfALaterRoundCountBeforeTheEarlierRoundCompletes) {
  DispatchConfig config;
  config.max_batches_per_worker = 100;
  Dispatcher d(config);
  Ledger ledger;
  Time now = At(0s);
  d.WorkerStatus("a", 100, now);
  d.AddRound("job", 1, 32, now);
  d.AddRound("job", 2, 20, now);
  d.AddRound("job", 3, 0, now);  // nothing to do: complete at once, behind the open rounds
  EXPECT_EQ(d.Progress("job")->open_rounds, 2u);
  const std::vector<Assignment> as = d.Assign(now);
  ASSERT_EQ(as.size(), 4u);  // round 1: 2 batches, round 2: 2

  // Round 2 completes first; round 1 is still the job's earliest open round.
  now += 1s;
  ledger.Answer(d, as[3], now);
  const BatchResultsOutcome two = ledger.Answer(d, as[2], now);
  EXPECT_EQ(two.new_items, 16u);
  EXPECT_TRUE(two.round_complete);
  EXPECT_EQ(ledger.Completions("job", 2), 1);
  JobProgress p = *d.Progress("job");
  EXPECT_EQ(p.round, 1u);
  EXPECT_EQ(p.items_done, 0u);
  EXPECT_EQ(p.open_rounds, 1u);
  EXPECT_FALSE(d.RoundComplete("job"));
  DTGRASP_EXPECT_THROWS_MESSAGE(d.RemoveJob("job"), std::logic_error,
                                "its round 1 is not complete (0 of 32 items)");
  // Round 2 waits for round 1 and is not forgotten: a late copy is a duplicate.
  EXPECT_EQ(ledger.Answer(d, as[2], now).status, std::vector<ResultStatus>(16, ResultStatus::kDuplicate));

  ledger.Answer(d, as[0], now);
  const BatchResultsOutcome one = ledger.Answer(d, as[1], now);
  EXPECT_TRUE(one.round_complete);
  EXPECT_EQ(ledger.Completions("job", 1), 1);
  EXPECT_EQ(ledger.Completions("job", 2), 1);
  p = *d.Progress("job");
  EXPECT_EQ(p.round, 3u);  // every round complete: the last one
  EXPECT_EQ(p.open_rounds, 0u);
  EXPECT_TRUE(d.RoundComplete("job"));
  // Rounds 1 and 2 are forgotten now.
  EXPECT_EQ(d.OnResult("a", "job", 1, as[0].batch, 1, 0, now).status, ResultStatus::kUnknownRound);
  EXPECT_EQ(d.OnResult("a", "job", 2, as[2].batch, 1, 0, now).status, ResultStatus::kUnknownRound);
  EXPECT_TRUE(d.Outstanding().empty());
  EXPECT_EQ(OutstandingOf(d, "a"), 0u);
  EXPECT_TRUE(d.RemoveJob("job"));
}

TEST(DispatcherTest, DedupeIsPerRound) {
  Dispatcher d;
  const Time t0 = At(0s);
  d.WorkerStatus("a", 4, t0);
  d.AddRound("job", 1, 16, t0);
  d.AddRound("job", 2, 16, t0);
  const std::vector<Assignment> as = d.Assign(t0);
  ASSERT_EQ(as.size(), 2u);
  // Item 0 of round 1 and item 0 of round 2 are different items: both new.
  EXPECT_EQ(d.OnResult("a", "job", 1, as[0].batch, 1, 0, t0).status, ResultStatus::kNew);
  EXPECT_EQ(d.OnResult("a", "job", 2, as[1].batch, 1, 0, t0).status, ResultStatus::kNew);
  EXPECT_EQ(d.OnResult("a", "job", 2, as[1].batch, 1, 0, t0).status, ResultStatus::kDuplicate);
  // A batch belongs to its own round only.
  EXPECT_EQ(d.OnResult("a", "job", 2, as[0].batch, 1, 1, t0).status, ResultStatus::kUnknownBatch);
  EXPECT_EQ(d.OnResult("a", "job", 1, as[1].batch, 1, 1, t0).status, ResultStatus::kUnknownBatch);
  EXPECT_EQ(d.OnResult("a", "job", 3, as[1].batch, 1, 1, t0).status, ResultStatus::kUnknownRound);
  EXPECT_EQ(d.Progress("job")->items_done, 1u);
  const BatchResultsOutcome rest = d.OnBatchResults("a", "job", 2, as[1].batch, 1, as[1].items, t0);
  EXPECT_EQ(rest.new_items, 15u);
  EXPECT_EQ(rest.status[0], ResultStatus::kDuplicate);
  EXPECT_TRUE(rest.round_complete);
  EXPECT_EQ(OutstandingOf(d, "a"), 1u);  // round 2's batch is done, round 1's is not
}

TEST(DispatcherTest, LostWorkerHoldingBatchesOfTwoRoundsReturnsThemEarlierRoundFirst) {
  Dispatcher d;
  Ledger ledger;
  Time now = At(0s);
  d.WorkerStatus("a", 2, now);
  d.WorkerStatus("b", 1, now);
  d.AddRound("job", 1, 16, now);  // 1 batch
  d.AddRound("job", 2, 48, now);  // 3 batches
  const std::vector<Assignment> first = d.Assign(now);
  ASSERT_EQ(first.size(), 3u);
  EXPECT_EQ(WorkersOf(first), (std::vector<WorkerId>{"a", "a", "b"}));
  EXPECT_EQ(first[0].round, 1u);
  EXPECT_EQ(first[1].round, 2u);

  ledger.Send(d, "a", first[1], Range(0, 4), now);  // a little of round 2, then a is lost
  EXPECT_EQ(d.WorkerLost("a"), LostHolding("a", {{1, first[0].batch}, {2, first[1].batch}}));
  EXPECT_EQ(d.Progress("job")->batches_pending, 1u);

  // b, one slot, finishes its batch: round 1's returned batch comes first, then round 2's
  // returned one (what is left of it), then round 2's never-assigned last batch.
  std::vector<Assignment> next;
  for (const Assignment* held = &first[2]; next.size() < 3;) {
    now += 1s;
    ledger.Answer(d, *held, now);
    const std::vector<Assignment> as = d.Assign(now);
    ASSERT_EQ(as.size(), 1u);
    next.push_back(as[0]);
    held = &next.back();
  }
  EXPECT_EQ(next[0].round, 1u);
  EXPECT_EQ(next[0].batch, first[0].batch);
  EXPECT_EQ(next[0].epoch, 2u);
  EXPECT_EQ(next[1].round, 2u);
  EXPECT_EQ(next[1].batch, first[1].batch);
  EXPECT_EQ(next[1].epoch, 2u);
  EXPECT_EQ(next[1].items, Range(4, 16));
  EXPECT_EQ(next[2].round, 2u);
  EXPECT_EQ(next[2].epoch, 1u);
  EXPECT_EQ(next[2].items, Range(32, 48));
  ledger.Answer(d, next[2], now);
  EXPECT_TRUE(d.RoundComplete("job"));
  EXPECT_EQ(ledger.Counted("job", 1), 16u);
  EXPECT_EQ(ledger.Counted("job", 2), 48u);
  EXPECT_EQ(ledger.Completions("job", 1), 1);
  EXPECT_EQ(ledger.Completions("job", 2), 1);
}

TEST(DispatcherTest, EarlierRoundsReturnedBatchGoesBeforeALaterRoundsNewOnes) {
  DispatchConfig config;
  config.worker_timeout = 600s;  // the deadline acts, not the lease
  Dispatcher d(config);
  const Time t0 = At(0s);
  d.WorkerStatus("a", 2, t0);
  d.AddRound("job", 1, 20, t0);  // 2 batches
  d.AddRound("job", 2, 32, t0);  // 2 batches
  const std::vector<Assignment> first = d.Assign(t0);
  ASSERT_EQ(first.size(), 2u);
  EXPECT_EQ(first[0].round, 1u);
  EXPECT_EQ(first[1].round, 1u);
  // Round 1's second batch is done; its first passes its deadline.
  d.OnBatchResults("a", "job", 1, first[1].batch, 1, first[1].items, t0 + 1s);
  const std::vector<Assignment> second = d.Assign(t0 + 1s);
  ASSERT_EQ(second.size(), 1u);
  EXPECT_EQ(second[0].round, 2u);  // round 1 has nothing pending: round 2 starts
  EXPECT_EQ(d.Expire(first[0].deadline).size(), 1u);
  const std::vector<Assignment> third = d.Assign(first[0].deadline);
  ASSERT_EQ(third.size(), 1u);
  EXPECT_EQ(third[0].round, 1u);  // before round 2's second, never-assigned batch
  EXPECT_EQ(third[0].batch, first[0].batch);
  EXPECT_EQ(third[0].epoch, 2u);
}

TEST(DispatcherTest, JobsTakeTurnsWhateverRoundsTheyHaveAhead) {
  DispatchConfig config;
  config.max_batches_per_worker = 100;
  Dispatcher d(config);
  const Time t0 = At(0s);
  d.WorkerStatus("a", 100, t0);
  d.AddRound("ahead", 1, 32, t0);  // 2 batches
  d.AddRound("ahead", 2, 32, t0);  // 2 batches
  d.AddRound("other", 1, 48, t0);  // 3 batches
  std::vector<std::pair<JobId, RoundId>> order;
  for (const Assignment& a : d.Assign(t0)) order.emplace_back(a.job, a.round);
  const std::vector<std::pair<JobId, RoundId>> expected = {
      {"ahead", 1}, {"other", 1}, {"ahead", 1}, {"other", 1}, {"ahead", 2}, {"other", 1}, {"ahead", 2}};
  EXPECT_EQ(order, expected);
}

TEST(DispatcherTest, LostWorkerComesBackFreshAndGoneWorkerIsForgotten) {
  Dispatcher d;
  Ledger ledger;
  const Time t0 = At(0s);
  const std::vector<Assignment> first = OneWorkerOneJob(d, 1, 32, t0);
  ASSERT_EQ(first.size(), 1u);
  EXPECT_EQ(d.Expire(t0 + 3s).size(), 2u);  // lost, batch returned
  // It comes back (its first result counts as hearing from it): re-admitted, holding nothing.
  const BatchResultsOutcome r = ledger.Answer(d, first[0], t0 + 4s);
  EXPECT_EQ(r.new_items, 16u);
  EXPECT_TRUE(r.batch_done);
  EXPECT_EQ(d.Workers()[0].state, WorkerState::kAlive);
  EXPECT_EQ(d.Workers()[0].outstanding, 0u);
  EXPECT_FALSE(d.WorkerStatus("a", 1, t0 + 4s));  // already back
  const std::vector<Assignment> second = d.Assign(t0 + 4s);
  ASSERT_EQ(second.size(), 1u);
  EXPECT_NE(second[0].batch, first[0].batch);  // the done batch is not handed out again
  const std::vector<Event> gone = d.WorkerGone("a");
  ASSERT_EQ(gone.size(), 2u);
  EXPECT_EQ(gone[0].kind, Event::Kind::kWorkerGone);
  EXPECT_TRUE(d.Workers().empty());
  EXPECT_TRUE(d.WorkerStatus("a", 1, t0 + 5s));  // a new worker
  const std::vector<Assignment> third = d.Assign(t0 + 5s);
  ASSERT_EQ(third.size(), 1u);
  EXPECT_EQ(third[0].batch, second[0].batch);
  EXPECT_EQ(third[0].epoch, 2u);
}

TEST(DispatcherTest, BadConfigNamesTheField) {
  DispatchConfig c;
  EXPECT_NO_THROW(c.Validate());
  c.batch_size = 0;
  DTGRASP_EXPECT_THROWS_MESSAGE(Dispatcher{c}, std::invalid_argument,
                                "DispatchConfig.batch_size = 0 is out of range [1, 10000]");
  c = {};
  c.deadline_base = 0s;
  DTGRASP_EXPECT_THROWS_MESSAGE(c.Validate(), std::invalid_argument, "DispatchConfig.deadline_base = 0");
  c = {};
  c.deadline_per_item = -1s;
  DTGRASP_EXPECT_THROWS_MESSAGE(c.Validate(), std::invalid_argument, "DispatchConfig.deadline_per_item = -1");
  c = {};
  c.worker_timeout = 25h;
  DTGRASP_EXPECT_THROWS_MESSAGE(c.Validate(), std::invalid_argument, "DispatchConfig.worker_timeout = 90000");
  c = {};
  c.max_batches_per_worker = 0;
  DTGRASP_EXPECT_THROWS_MESSAGE(c.Validate(), std::invalid_argument,
                                "DispatchConfig.max_batches_per_worker = 0");
}

// --- Random events ---

/// A simulated worker process as the test drives it.
struct SimWorker {
  enum class State { kDown, kRunning, kStopped } state = State::kDown;
  std::uint32_t slots = 1;
  std::vector<Assignment> received;  ///< assignments it has, oldest first
  std::vector<Assignment> answered;  ///< kept to answer again (duplicates)
};

struct RandomRun {
  std::vector<Assignment> assignments;
  std::vector<Event> events;
  std::size_t rounds_ahead = 0;  ///< rounds added while the job had an open round
};

/// `steps` random events on a Dispatcher, then a quiet end in which every worker runs;
/// checks the invariants throughout.
RandomRun RunRandom(std::uint32_t seed, int steps) {
  DispatchConfig config;
  config.batch_size = 5;
  config.deadline_base = 4s;
  config.deadline_per_item = 500ms;
  config.worker_timeout = 3s;
  config.max_batches_per_worker = 3;
  Dispatcher d(config);
  Ledger ledger;
  RandomRun run;
  std::mt19937 rng(seed);
  const auto chance = [&rng](double p) { return std::uniform_real_distribution<double>(0.0, 1.0)(rng) < p; };
  const auto pick = [&rng](std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng);
  };

  const std::vector<WorkerId> worker_ids = {"w0", "w1", "w2", "w3"};
  const std::vector<JobId> job_ids = {"j0", "j1", "j2"};
  std::map<WorkerId, SimWorker> workers;
  std::map<JobId, RoundId> last_round;   // the round each job added last (0: none)
  std::map<JobId, RoundId> first_round;  // its first round since it was last cancelled
  std::map<std::pair<JobId, RoundId>, std::uint32_t> round_items;  // their item counts
  Time now = At(0s);

  const auto answer = [&](SimWorker& w, const WorkerId& id) {
    if (w.received.empty()) return;
    Assignment a = w.received.front();
    w.received.erase(w.received.begin());
    // Now and then only a part (the rest is never sent: the batch must come back).
    std::vector<ItemIndex> items = a.items;
    if (chance(0.1)) items.resize(pick(items.size()));
    ledger.Send(d, id, a, items, now);
    a.items = items;
    w.answered.push_back(a);
  };

  const auto step = [&](bool quiet) {
    now += std::chrono::milliseconds(pick(1200));
    if (!quiet) {
      for (const JobId& job : job_ids) {
        const std::optional<JobProgress> p = d.Progress(job);
        // A new round when the job has none open, and now and then one ahead (up to 3 open).
        if (!p || p->complete() ? chance(0.2) : p->open_rounds < 3 && chance(0.02)) {
          const std::uint32_t items = static_cast<std::uint32_t>(pick(40));
          if (!p) first_round[job] = last_round[job] + 1;
          if (p && !p->complete()) ++run.rounds_ahead;
          d.AddRound(job, ++last_round[job], items, now);
          round_items[{job, last_round[job]}] = items;
          if (items == 0 && (!p || p->complete())) {
            EXPECT_TRUE(d.RoundComplete(job));
          }
        } else if (p && !p->complete() && chance(0.005)) {
          EXPECT_TRUE(d.CancelJob(job));
        }
      }
    }
    for (const WorkerId& id : worker_ids) {
      SimWorker& w = workers[id];
      if (quiet && (w.state != SimWorker::State::kRunning || w.slots == 0)) {
        w.state = SimWorker::State::kRunning;
        w.slots = 1 + static_cast<std::uint32_t>(pick(5));
      } else if (!quiet && chance(0.03)) {
        // Something happens to it.
        switch (pick(4)) {
          case 0:  // killed; DDS may or may not say so
            if (w.state != SimWorker::State::kDown) {
              w = SimWorker{};
              if (chance(0.5)) {
                const std::vector<Event> e = d.WorkerLost(id);
                run.events.insert(run.events.end(), e.begin(), e.end());
              }
            }
            break;
          case 1:  // clean exit
            if (w.state != SimWorker::State::kDown) {
              w = SimWorker{};
              const std::vector<Event> e = d.WorkerGone(id);
              run.events.insert(run.events.end(), e.begin(), e.end());
            }
            break;
          case 2:  // SIGSTOP / SIGCONT
            if (w.state == SimWorker::State::kRunning) {
              w.state = SimWorker::State::kStopped;
            } else if (w.state == SimWorker::State::kStopped) {
              w.state = SimWorker::State::kRunning;
            }
            break;
          default:  // (re)started
            if (w.state == SimWorker::State::kDown) {
              w.state = SimWorker::State::kRunning;
              w.slots = static_cast<std::uint32_t>(pick(6));
            }
        }
      }
      if (w.state != SimWorker::State::kRunning) continue;
      if (chance(quiet ? 1.0 : 0.7)) d.WorkerStatus(id, w.slots, now);
      if (chance(quiet ? 1.0 : 0.5)) answer(w, id);
      if (!w.answered.empty() && chance(0.05)) {  // an answer arrives twice
        const Assignment& again = w.answered[pick(w.answered.size())];
        ledger.Send(d, id, again, again.items, now);
      }
    }

    const std::vector<Event> expired = d.Expire(now);
    run.events.insert(run.events.end(), expired.begin(), expired.end());
    const std::vector<Assignment> assigned = d.Assign(now);
    std::map<WorkerId, std::size_t> held;
    for (const WorkerInfo& info : d.Workers()) {
      held[info.worker] = info.outstanding;
      EXPECT_TRUE(info.outstanding <= std::min<std::size_t>(info.slots, config.max_batches_per_worker) ||
                  std::none_of(assigned.begin(), assigned.end(),
                               [&](const Assignment& a) { return a.worker == info.worker; }))
          << info.worker << " holds " << info.outstanding << " with " << info.slots << " slots";
    }
    std::map<WorkerId, std::size_t> outstanding;
    for (const OutstandingBatch& o : d.Outstanding()) ++outstanding[o.worker];
    for (const auto& [id, n] : outstanding) EXPECT_EQ(held[id], n) << id;
    for (const Assignment& a : assigned) {
      EXPECT_FALSE(a.items.empty());
      EXPECT_TRUE(std::is_sorted(a.items.begin(), a.items.end()));
      EXPECT_GE(a.round, first_round[a.job]);
      EXPECT_LE(a.round, last_round[a.job]);
      EXPECT_LT(a.items.back(), (round_items[{a.job, a.round}]));
      SimWorker& w = workers[a.worker];
      if (w.state != SimWorker::State::kDown) w.received.push_back(a);  // a dead one never sees it
    }
    run.assignments.insert(run.assignments.end(), assigned.begin(), assigned.end());
  };

  for (int i = 0; i < steps; ++i) step(false);
  // The quiet end: every worker runs and answers; every open round must complete.
  int quiet_steps = 0;
  const auto all_complete = [&] {
    return std::all_of(job_ids.begin(), job_ids.end(),
                       [&](const JobId& j) { return !d.Progress(j) || d.RoundComplete(j); });
  };
  while (!all_complete()) {
    if (++quiet_steps > 2000) {
      ADD_FAILURE() << "seed " << seed << ": rounds did not complete with every worker running";
      break;
    }
    step(true);
  }
  for (const JobId& job : job_ids) {
    for (RoundId r = 1; r <= last_round[job]; ++r) {
      EXPECT_LE(ledger.Completions(job, r), 1) << job << " round " << r << " completed twice";
    }
    if (const std::optional<JobProgress> p = d.Progress(job)) {
      EXPECT_EQ(p->round, last_round[job]);
      EXPECT_EQ(p->open_rounds, 0u);
      for (RoundId r = first_round[job]; r <= last_round[job]; ++r) {  // since its last cancel
        const std::uint32_t items = round_items[{job, r}];
        EXPECT_EQ(ledger.Counted(job, r), items) << job << " round " << r;
        EXPECT_EQ(ledger.Completions(job, r), items > 0 ? 1 : 0) << job << " round " << r;
      }
    }
  }
  EXPECT_TRUE(d.Outstanding().empty());
  return run;
}

TEST(DispatcherTest, RandomEventsKeepTheInvariants) {
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    const RandomRun run = RunRandom(seed, 3000);
    EXPECT_GT(run.assignments.size(), 100u);
    EXPECT_TRUE(std::any_of(run.assignments.begin(), run.assignments.end(),
                            [](const Assignment& a) { return a.epoch > 1; }))
        << "seed " << seed << ": no reassignment happened; the test exercises too little";
    EXPECT_GT(run.rounds_ahead, 10u) << "seed " << seed;
  }
}

TEST(DispatcherTest, SameCallsGiveTheSameAssignments) {
  const RandomRun a = RunRandom(42, 800);
  const RandomRun b = RunRandom(42, 800);
  EXPECT_EQ(a.assignments, b.assignments);
  EXPECT_EQ(a.events, b.events);
  EXPECT_NE(a.assignments, RunRandom(43, 800).assignments);
}

}  // namespace
}  // namespace dtgrasp::dispatch
