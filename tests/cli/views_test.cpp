// What the pipeline commands show and decide, without DDS or processes: the monitor's
// frame in 80 columns, truncated ids, the ETA, the tables and JSON, the progress line,
// and `up`'s restart policy.

#include <sys/wait.h>

#include <signal.h>

#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "supervise.h"
#include "views.h"

namespace dtgrasp::cli {
namespace {

constexpr std::int64_t kNow = 1'800'000'000'000'000;  // 2027-01-15T08:00:00Z

messages::JobStatus Simulating(const std::string& id) {
  messages::JobStatus s;
  s.job_id = id;
  s.state = messages::JobState::kSimulating;
  s.level = 2;
  s.round = 2;
  s.level_count = 6;
  s.candidates_generated = 1500;
  s.candidates_simulated = 500;
  s.grasps_stable = 12;
  s.best_quality = 0.23456;
  s.levels = {{1, 300, 300, 10, 0.2}, {2, 1200, 200, 2, 0.23456}};
  s.rate = 10.0;
  s.stamp_us = kNow - 1'000'000;
  return s;
}

messages::WorkerStatus Worker(const std::string& id, const std::string& job) {
  messages::WorkerStatus w;
  w.worker_id = id;
  w.host = "host";
  w.pid = 4242;
  w.slots = 2;
  w.busy = job.empty() ? 0 : 1;
  w.state = job.empty() ? messages::WorkerState::kIdle : messages::WorkerState::kBusy;
  w.job_id = job;
  w.candidates_done = 777;
  w.rate = 12.5;
  w.stamp_us = kNow - 300'000;
  return w;
}

std::vector<std::string> LinesOf(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(ViewsTest, TruncateKeepsBothEndsOfAnId) {
  EXPECT_EQ(Truncate("short", 10), "short");
  const std::string id = "a-very-long-hostname-12345-20270115T080000-beef";
  const std::string t = Truncate(id, 20);
  EXPECT_EQ(DisplayWidth(t), 20u);
  EXPECT_EQ(t.rfind("a-very-long-", 0), 0u) << t;
  EXPECT_EQ(t.substr(t.size() - 4), "beef") << t;
  EXPECT_NE(t.find("…"), std::string::npos) << t;
}

TEST(ViewsTest, DurationsAndEta) {
  EXPECT_EQ(FormatDuration(-1), "-");
  EXPECT_EQ(FormatDuration(42), "42s");
  EXPECT_EQ(FormatDuration(184), "3m04s");
  EXPECT_EQ(FormatDuration(2 * 3600 + 5 * 60), "2h05m");
  EXPECT_EQ(FormatDuration(3 * 86400 + 4 * 3600), "3d04h");
  messages::JobStatus s = Simulating("j");
  EXPECT_DOUBLE_EQ(EtaSeconds(s), 100.0);  // 1000 candidates left at 10/s
  s.rate = 0;
  EXPECT_LT(EtaSeconds(s), 0);  // no rate: unknown
  s = Simulating("j");
  s.state = messages::JobState::kDone;
  EXPECT_LT(EtaSeconds(s), 0);
}

TEST(ViewsTest, MonitorFitsEightyColumnsAndTruncatesIds) {
  MonitorSnapshot snap;
  snap.now_us = kNow;
  snap.services_seen = true;
  const std::string long_id = "a-very-long-hostname-of-some-machine-12345-20270115T080000-beef";
  snap.jobs.push_back(Simulating(long_id));
  messages::JobStatus done = Simulating("done-job");
  done.state = messages::JobState::kDone;
  snap.jobs.push_back(done);
  snap.workers.push_back(Worker("a-very-long-hostname-of-some-machine-4242", long_id));
  snap.workers.push_back(Worker("w2", ""));
  const std::string frame = RenderMonitor(snap, 80);
  const auto lines = LinesOf(frame);
  for (const std::string& line : lines) EXPECT_LE(DisplayWidth(line), 80u) << line;
  EXPECT_EQ(frame.find(long_id), std::string::npos) << frame;  // truncated
  EXPECT_NE(frame.find("beef"), std::string::npos) << frame;   // its tail kept
  EXPECT_NE(frame.find("1m40s"), std::string::npos) << frame;  // the ETA
  EXPECT_NE(frame.find("500/1500"), std::string::npos) << frame;
  EXPECT_NE(frame.find("0.2346"), std::string::npos) << frame;
  EXPECT_NE(frame.find("1 running, 1 finished, 2 workers"), std::string::npos) << frame;
  // Running jobs first, then finished ones.
  EXPECT_LT(frame.find("simulating"), frame.find("done-job")) << frame;
  EXPECT_NE(frame.find("idle"), std::string::npos) << frame;
  EXPECT_EQ(frame.find("no dtgrasp service seen"), std::string::npos) << frame;
  // A short worker id leaves its room to the job column: a 29-character job id fits.
  MonitorSnapshot room;
  room.now_us = kNow;
  room.services_seen = true;
  room.workers.push_back(Worker("w1", "vm-16758-20261216T222147-100f"));
  EXPECT_NE(RenderMonitor(room, 80).find("vm-16758-20261216T222147-100f"), std::string::npos)
      << RenderMonitor(room, 80);

  MonitorSnapshot empty;
  empty.now_us = kNow;
  const std::string nothing = RenderMonitor(empty, 80);
  EXPECT_NE(nothing.find("no dtgrasp service seen: is the pipeline running (dtgrasp up)?"), std::string::npos)
      << nothing;
  EXPECT_NE(nothing.find("no jobs"), std::string::npos) << nothing;
  EXPECT_NE(nothing.find("no workers"), std::string::npos) << nothing;
}

TEST(ViewsTest, MonitorHidesOldFinishedJobs) {
  MonitorSnapshot snap;
  snap.now_us = kNow;
  snap.services_seen = true;
  for (int i = 0; i < 8; ++i) {
    messages::JobStatus s = Simulating("job-" + std::to_string(i));
    s.state = messages::JobState::kDone;
    s.stamp_us = kNow - 1000 * (10 - i);
    snap.jobs.push_back(s);
  }
  const std::string frame = RenderMonitor(snap, 80, 5);
  EXPECT_NE(frame.find("job-7"), std::string::npos) << frame;  // the latest shown
  EXPECT_EQ(frame.find("job-0"), std::string::npos) << frame;  // the oldest not
  EXPECT_NE(frame.find("(3 older finished jobs not shown; dtgrasp status)"), std::string::npos) << frame;
}

TEST(ViewsTest, TablesAndJson) {
  const std::string table = JobTable({Simulating("job-1")}, 0);
  const auto lines = LinesOf(table);
  ASSERT_EQ(lines.size(), 2u) << table;
  EXPECT_EQ(lines[0].rfind("JOB", 0), 0u);
  EXPECT_NE(lines[1].find("simulating"), std::string::npos);
  EXPECT_NE(lines[1].find("2/6"), std::string::npos);
  const std::string json = JobJson(Simulating("job \"1\""));
  EXPECT_NE(json.find("\"job_id\":\"job \\\"1\\\"\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"state\":\"simulating\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"eta_s\":100"), std::string::npos) << json;
  EXPECT_EQ(JobsJson({}), "[]");
  const std::string workers = WorkerTable({Worker("w1", "job-1")}, kNow);
  EXPECT_NE(workers.find("4242"), std::string::npos) << workers;
  EXPECT_NE(workers.find("1/2"), std::string::npos) << workers;
  EXPECT_NE(workers.find("12.5"), std::string::npos) << workers;
  EXPECT_NE(workers.find("777"), std::string::npos) << workers;
  const std::string frame = MonitorJson({kNow, {Simulating("j")}, {Worker("w1", "j")}, true});
  EXPECT_EQ(frame.find('\n'), std::string::npos) << frame;  // one line per frame
  EXPECT_EQ(frame.rfind("{\"now_us\":1800000000000000,\"services_seen\":true,\"jobs\":[{", 0), 0u) << frame;
}

TEST(ViewsTest, ProgressLine) {
  EXPECT_EQ(ProgressLine(Simulating("j")), "simulating level 2 (2/6): 200/1200 candidates, best ε 0.235, 10 sim/s");
  messages::JobStatus refining = Simulating("j");
  refining.refine_tasks = 10;
  refining.refined = 3;
  refining.refinement_simulations = 117;
  EXPECT_EQ(ProgressLine(refining),
            "simulating, refining the best grasps: 3/10 refined in 117 simulations, best ε 0.235, 10 sim/s");
  messages::JobStatus s;
  s.state = messages::JobState::kDecomposing;
  EXPECT_EQ(ProgressLine(s), "decomposing");
}

TEST(SuperviseTest, RestartsWithBackOffAndGivesUpAfterQuickCrashes) {
  RestartTracker t(RestartPolicy{10.0, 0.5, 4.0, 5});
  EXPECT_EQ(t.OnExit(100).delay, 0.5);  // a long run: restart at once, after the first delay
  RestartDecision d = t.OnExit(1);
  EXPECT_TRUE(d.restart);
  EXPECT_EQ(d.quick_crashes, 1);
  EXPECT_EQ(d.delay, 0.5);
  EXPECT_EQ(t.OnExit(1).delay, 1.0);
  EXPECT_EQ(t.OnExit(1).delay, 2.0);
  EXPECT_EQ(t.OnExit(1).delay, 4.0);
  d = t.OnExit(1);
  EXPECT_FALSE(d.restart);  // the fifth quick crash in a row
  EXPECT_EQ(d.quick_crashes, 5);
  RestartTracker u(RestartPolicy{10.0, 0.5, 4.0, 5});
  for (int i = 0; i < 4; ++i) u.OnExit(1);
  EXPECT_TRUE(u.OnExit(60).restart);  // a long run starts the count afresh
  EXPECT_TRUE(u.OnExit(1).restart);
}

TEST(SuperviseTest, DescribesExits) {
  EXPECT_EQ(DescribeExit(SIGKILL), "status 9 (signal KILL)");  // killed: the low bits are the signal
  EXPECT_EQ(DescribeExit(3 << 8), "status 3");                 // exit(3)
}

}  // namespace
}  // namespace dtgrasp::cli
