// dtgrasp monitor [--once] [--json] [--interval S] [--domain N]

#include <sys/ioctl.h>
#include <unistd.h>

#include <chrono>
#include <iostream>
#include <memory>
#include <optional>

#include "commands.h"
#include "pipeline_client.h"
#include "service.h"
#include "transport/qos.h"
#include "transport/waitset.h"
#include "views.h"

namespace dtgrasp::cli {

namespace {

struct MonitorOptions {
  bool once = false;
  bool json = false;
  double interval = 1.0;
  int domain = -1;
};

/// The terminal's width when stdout is one (at least 60), else 80.
std::size_t Width() {
  winsize size{};
  if (isatty(STDOUT_FILENO) == 1 && ioctl(STDOUT_FILENO, TIOCGWINSZ, &size) == 0 && size.ws_col > 0) {
    return std::max<std::size_t>(60, size.ws_col);
  }
  return 80;
}

void Show(const MonitorSnapshot& snapshot, const MonitorOptions& opts, bool terminal) {
  if (opts.json) {
    std::cout << MonitorJson(snapshot) << std::endl;
  } else if (terminal) {
    // Home, clear, the frame: redrawn in place.
    std::cout << "\033[H\033[2J" << RenderMonitor(snapshot, Width()) << std::flush;
  } else {
    std::cout << RenderMonitor(snapshot, Width()) << "\n" << std::flush;
  }
}

}  // namespace

void RegisterMonitor(CLI::App& app) {
  auto opts = std::make_shared<MonitorOptions>();
  CLI::App* cmd = app.add_subcommand("monitor", "A live view of the pipeline's jobs and workers");
  cmd->footer(
      "A live view of the jobs (stage, level, done/total candidates, best ε, rate, ETA) and the workers (state, "
      "job, load, evaluations/s, last seen), refreshed every --interval seconds: redrawn in place on a terminal, "
      "frames appended otherwise; Ctrl-C ends it. ETA: the candidates generated and not yet simulated at the "
      "current rate (later levels are not counted).");
  cmd->add_flag("--once", opts->once, "Print one frame (after the samples settle, at most 2 s) and exit");
  cmd->add_flag("--json", opts->json, "One JSON document (one line) per frame");
  cmd->add_option("--interval", opts->interval, "Seconds between frames")
      ->check(CLI::Range(0.1, 3600.0))
      ->default_val(1.0);
  AddDomainOption(cmd, &opts->domain);
  cmd->callback([opts]() {
    const bool terminal = !opts->json && isatty(STDOUT_FILENO) == 1;
    if (opts->once) {
      PipelineClient client(opts->domain);
      MonitorSnapshot snapshot;
      bool jobs_seen = false, workers_seen = false;
      snapshot.jobs = ReadStatuses(client, &jobs_seen).ByStamp();
      snapshot.workers = ReadWorkers(client, &workers_seen);
      snapshot.services_seen = jobs_seen || workers_seen;
      snapshot.now_us = service::NowMicros();
      Show(snapshot, *opts, false);
      return;
    }
    // Before the participant: Cyclone's threads inherit the blocked signals.
    service::StopSignal stop;
    PipelineClient client(opts->domain);
    transport::Reader<dtgrasp_msg_JobStatus> statuses(client.participant, client.topics.job_status,
                                                      transport::qos::StatusReader());
    transport::Reader<dtgrasp_msg_WorkerStatus> heartbeats(client.participant, client.topics.worker_status,
                                                           transport::qos::Heartbeat());
    transport::GuardCondition guard(client.participant);
    transport::Waitset waitset(client.participant);
    waitset.Attach(statuses);
    waitset.Attach(heartbeats);
    waitset.Attach(guard);
    stop.Attach(&guard);
    JobStatuses jobs;
    LiveWorkers workers;
    using Clock = std::chrono::steady_clock;
    const auto interval =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(opts->interval));
    auto next = Clock::now() + std::min<Clock::duration>(interval, std::chrono::milliseconds(500));
    while (!stop.requested()) {
      const auto left = next - Clock::now();
      if (left > Clock::duration::zero()) {
        waitset.Wait(left);
        if (stop.requested()) break;
        const auto s = statuses.Take(64);
        for (std::size_t i = 0; i < s.size(); ++i) jobs.Add(s[i], s.info(i));
        const auto w = heartbeats.Take(64);
        for (std::size_t i = 0; i < w.size(); ++i) workers.Add(w[i], w.info(i));
        continue;
      }
      MonitorSnapshot snapshot;
      snapshot.now_us = service::NowMicros();
      snapshot.jobs = jobs.ByStamp();
      snapshot.workers = workers.List();
      snapshot.services_seen = statuses.MatchedWriters() > 0 || heartbeats.MatchedWriters() > 0;
      Show(snapshot, *opts, terminal);
      next += interval;
      if (next < Clock::now()) next = Clock::now() + interval;
    }
    stop.Attach(nullptr);
  });
}

}  // namespace dtgrasp::cli
