#pragma once
// What the pipeline commands show, as pure functions of what was read (no DDS, no
// terminal): the job and worker tables of `status`, `workers` and `monitor`, their JSON,
// and the monitor's frame, sized for an 80-column terminal. Tested without DDS
// (tests/cli/views_test.cpp).

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "messages/job.h"
#include "messages/results.h"
#include "messages/work.h"

namespace dtgrasp::cli {

/// Characters on the screen of a UTF-8 string (code points; dtgrasp's text has no wide
/// characters).
std::size_t DisplayWidth(std::string_view text);

/// `text` shortened to at most `width` (>= 3) columns: the head and the tail around a
/// "…", so that the two ends of a job id (host, random suffix) both stay visible.
std::string Truncate(std::string_view text, std::size_t width);

/// "-" for a negative or non-finite time; else "42s", "3m04s", "2h05m", "3d04h".
std::string FormatDuration(double seconds);

/// A job's expected remaining time: the candidates generated and not yet simulated at its
/// current rate, while it is simulating with a rate > 0 (greedy may stop earlier, and
/// later levels' candidates are not generated yet: a lower bound); else negative.
double EtaSeconds(const messages::JobStatus& status);

/// One line of a job's progress, as `submit --wait` shows it: the stage, and while
/// simulating "level L (round/levels): done/total candidates, best ε E, R sim/s" for the
/// current round.
std::string ProgressLine(const messages::JobStatus& status);

/// A JSON string literal (quotes, backslash and control characters escaped).
std::string JsonString(std::string_view text);

/// Jobs as a table: id, stage, level (level/level_count), done/total candidates, best ε,
/// rate (simulations/s), ETA. Ids longer than `id_width` are truncated (0: full width).
std::string JobTable(const std::vector<messages::JobStatus>& jobs, std::size_t id_width);
/// One job in detail: the table row, its levels and its message.
std::string JobDetail(const messages::JobStatus& status);
std::string JobJson(const messages::JobStatus& status);
/// A JSON array of JobJson.
std::string JobsJson(const std::vector<messages::JobStatus>& jobs);

/// Workers as `dtgrasp workers` shows them: id, host, pid, state, job, busy/slots,
/// evaluations/s, candidates done, last seen (now_us minus the worker's stamp_us).
std::string WorkerTable(const std::vector<messages::WorkerStatus>& workers, std::int64_t now_us);
std::string WorkerJson(const messages::WorkerStatus& worker, std::int64_t now_us);
std::string WorkersJson(const std::vector<messages::WorkerStatus>& workers, std::int64_t now_us);

/// A job's GraspSet as JSON: state, message, the totals, the mesh hash, the ranker's
/// archive path, and each grasp (rank, candidate id, level, node, ε, volume or null,
/// stable, cluster size, start and final X_OH as {"rotation": 9 row-major, "translation":
/// 3}, joint values, contacts {p_OC, nhat_OC (outward), link}).
std::string GraspSetJson(const messages::GraspSet& set);

/// "idle", "busy", "starting", "stopping".
std::string_view ToString(messages::WorkerState state);

/// What the monitor shows in one frame.
struct MonitorSnapshot {
  std::int64_t now_us = 0;
  std::vector<messages::JobStatus> jobs;        ///< each job's latest status
  std::vector<messages::WorkerStatus> workers;  ///< the live workers
  bool services_seen = false;                   ///< some dtgrasp writer is matched
};

/// The monitor's frame: a header line, the jobs (running first, in id order, then up to
/// `max_finished` finished ones, latest first) and the workers, every line at most
/// `width` (>= 60) columns (the id columns take the room the others leave, long ids
/// truncated), ending in a newline.
std::string RenderMonitor(const MonitorSnapshot& snapshot, std::size_t width = 80, std::size_t max_finished = 5);
/// One JSON document (one line) for a frame: {"now_us":..,"jobs":[..],"workers":[..]}.
std::string MonitorJson(const MonitorSnapshot& snapshot);

}  // namespace dtgrasp::cli
